//! How numbers read in a run's messages and files: claim values, lengths, trial counts, levels.

use crate::measure::LEVEL;

/// A claim's number: three decimals, none from 100 on; `inf` (a ratio over 0, a trial count
/// never reached) and `n/a` (not measurable) where not finite.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "n/a".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else if x.abs() >= 1.0 || x == 0.0 {
        format!("{x:.3}")
    } else {
        // Three significant digits: 0.0039 must not print as 0.004 next to a median of 0.0038.
        let digits = (2 - x.abs().log10().floor() as i32) as usize;
        format!("{x:.digits$}")
    }
}

/// A length of `m` metres in millimetres and as a percentage of `d` metres (the work space's
/// linear dimension), each as [`num`]: `3.473 mm (0.579% of D)`.
pub fn mm_and_d(m: f64, d: f64) -> String {
    format!("{} mm ({}% of D)", num(1000.0 * m), num(100.0 * m / d))
}

/// `k` corrections in words: `1 correction`, `3 corrections`.
pub fn corrections(k: usize) -> String {
    if k == 1 {
        "1 correction".into()
    } else {
        format!("{k} corrections")
    }
}

/// A length in metres to the tenth of a millimetre: `0.9010 m`.
pub fn metres(m: f64) -> String {
    format!("{m:.4} m")
}

/// The level of "trials to ...", in words: `1%`.
pub fn level() -> String {
    format!("{}%", 100.0 * LEVEL)
}

/// A trial count with a space between thousands: `10 000`.
pub fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claim_numbers_keep_three_significant_digits() {
        assert_eq!(num(0.0039), "0.00390");
        assert_eq!(num(0.00380), "0.00380");
        assert_eq!(num(0.114), "0.114");
        assert_eq!(num(0.0), "0.000");
        assert_eq!(num(2.449), "2.449");
        assert_eq!(num(1141.0), "1141");
        assert_eq!(num(f64::INFINITY), "inf");
        assert_eq!(num(f64::NAN), "n/a");
        assert_eq!(num(-1.878), "-1.878");
        assert_eq!(num(-0.05), "-0.0500");
    }

    #[test]
    fn words() {
        assert_eq!(level(), "1%");
        assert_eq!(thousands(10_000), "10 000");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1_234_567), "1 234 567");
    }
}
