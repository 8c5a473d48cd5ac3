//! How numbers read in `report.md`: percentages, trial counts over seeds and bands (the numbers
//! of a run's own messages are `runs::format`'s).

pub use runs::format::{corrections, level, num, thousands};
use runs::stats::Spread;

/// A fraction in percent with three decimals, `n/a` if not finite.
pub fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.3}%", 100.0 * x)
    } else {
        "n/a".into()
    }
}

/// A fraction in percent to three significant digits (`0.000831%`, `4.36%`), `n/a` if not
/// finite: for errors that span several decades, where [`pct`]'s three decimals would round
/// the smallest to `0.001%`.
pub(crate) fn pct_sig(x: f64) -> String {
    if x.is_finite() {
        format!("{}%", num(100.0 * x))
    } else {
        "n/a".into()
    }
}

/// A trial count over seeds: `never` where infinite (a level never reached), `n/a` where NaN.
pub fn trials(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.0}")
    } else if x.is_nan() {
        "n/a".into()
    } else {
        "never".into()
    }
}

/// `median [p10, p90]`, each number formatted by `f`.
pub(crate) fn band_of(s: &Spread, f: impl Fn(f64) -> String) -> String {
    format!("{} [{}, {}]", f(s.median), f(s.p10), f(s.p90))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words() {
        assert_eq!(trials(f64::INFINITY), "never");
        assert_eq!(trials(f64::NAN), "n/a");
        assert_eq!(pct(0.0123), "1.230%");
        assert_eq!(pct_sig(0.00000831), "0.000831%");
        let s = Spread::of(&[1.0, 2.0, 3.0]);
        assert_eq!(band_of(&s, |x| format!("{x:.1}")), "2.0 [1.2, 2.8]");
    }
}
