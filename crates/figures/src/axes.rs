//! Axis ticks and tick labels, and which values a logarithmic axis can show.

use std::ops::Range;

/// Maximal runs of consecutive indices where `keep` holds.
pub(crate) fn positive_runs(len: usize, keep: impl Fn(usize) -> bool) -> Vec<Range<usize>> {
    let mut runs = Vec::new();
    let mut start = None;
    for k in 0..=len {
        match (start, k < len && keep(k)) {
            (None, true) => start = Some(k),
            (Some(s), false) => {
                runs.push(s..k);
                start = None;
            }
            _ => {}
        }
    }
    runs
}

/// Tick values (bold, with labels) and light grid values for a log axis over `lo..hi`, `lo > 0`.
pub(crate) fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let decades = (hi / lo).log10();
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let within = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let series = |mantissas: &[f64], every: i32| -> Vec<f64> {
        (k0..=k1)
            .filter(|k| k.rem_euclid(every) == 0)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(within)
            .collect()
    };
    // From coarse to fine; the one closest to seven labels wins, the coarser on a tie.
    let every = (decades / 7.0).ceil().max(1.0) as i32;
    let candidates = [
        series(&[1.0], every),
        series(&[1.0, 3.0], 1),
        series(&[1.0, 2.0, 5.0], 1),
        series(&[1.0, 2.0, 3.0, 5.0], 1),
        series(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1),
        series(&[1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1),
    ];
    let bold = candidates
        .into_iter()
        .filter(|c| c.len() >= 2)
        .min_by_key(|c| c.len().abs_diff(7))
        .unwrap_or_else(|| vec![lo, hi]);
    let light = if decades <= 6.0 {
        series(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1)
    } else {
        Vec::new()
    };
    (bold, light)
}

/// At most three significant digits, no trailing zeros: 0.3, 0.05, 1.5, 20.
pub(crate) fn fmt_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{}", if v == 0.0 { 0.0 } else { v });
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    trim_zeros(format!("{v:.decimals$}"))
}

/// Metres on a geometric axis: up to three decimals, no trailing zeros, no "-0".
pub(crate) fn fmt_metres(v: f64) -> String {
    let s = trim_zeros(format!("{v:.3}"));
    if s == "-0" { "0".into() } else { s }
}

fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_are_one_two_five_over_a_few_decades() {
        let (bold, light) = log_ticks(0.37, 65.0);
        assert_eq!(
            bold.iter().map(|v| fmt_number(*v)).collect::<Vec<_>>(),
            ["0.5", "1", "2", "5", "10", "20", "50"]
        );
        assert!(light.len() > bold.len() && light.iter().all(|v| (0.37..=65.0).contains(v)));
    }

    #[test]
    fn log_ticks_adapt_to_narrow_and_wide_ranges() {
        for (lo, hi) in [
            (0.19, 0.44),
            (0.3, 0.31),
            (0.03, 130.0),
            (1e-6, 1e3),
            (2.0, 2000.0),
        ] {
            let (bold, _) = log_ticks(lo, hi);
            assert!((2..=12).contains(&bold.len()), "{lo}..{hi}: {bold:?}");
            assert!(
                bold.iter().all(|v| *v >= lo * 0.999 && *v <= hi * 1.001),
                "{lo}..{hi}: {bold:?}"
            );
            assert!(bold.windows(2).all(|w| w[0] < w[1]));
        }
        assert_eq!(
            log_ticks(0.19, 0.44)
                .0
                .iter()
                .map(|v| fmt_number(*v))
                .collect::<Vec<_>>(),
            ["0.2", "0.25", "0.3", "0.4"]
        );
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(fmt_number(0.1 * 3.0), "0.3");
        assert_eq!(fmt_number(20.0), "20");
        assert_eq!(fmt_number(0.05), "0.05");
        assert_eq!(fmt_number(1.5), "1.5");
        assert_eq!(fmt_metres(-0.0), "0");
        assert_eq!(fmt_metres(-1e-12), "0");
        assert_eq!(fmt_metres(0.25), "0.25");
    }

    #[test]
    fn runs_split_at_skipped_values() {
        let v = [1.0, 0.0, 1.0, 1.0, -1.0, 1.0];
        assert_eq!(
            positive_runs(v.len(), |k| v[k] > 0.0),
            vec![0..1, 2..4, 5..6]
        );
        assert!(positive_runs(0, |_| true).is_empty());
    }
}
