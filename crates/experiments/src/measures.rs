//! The measures the paper's claims are read with (method.md, "The claims"), on one seed's
//! per-trial errors (fractions of `D`, NaN where unseen): the trials they are read at, the
//! tool-pickup and drift windows, and ratios of trial counts and spreads.

use runs::config::Drift;
use runs::measure::{HALF_WINDOW, mean_over};
use serde::Serialize;

/// The trials the paper's claims are read at (method.md, "The claims").
pub(crate) mod landmarks {
    /// The first error of a run, for C3's decay ratio.
    pub(crate) const START: usize = 50;
    /// "about 5% after 200 trials" (C1).
    pub const EARLY: usize = 200;
    /// "about 0.3% after 6000 trials" (C2, C3, C11; Fig. 3's seed).
    pub const LATE: usize = 6000;
    /// The error table of the report: these trials, then the last window of a 10 000-trial run.
    pub(crate) const REPORT: [usize; 5] = [START, EARLY, 1000, LATE, 9950];
}

/// The windowed error of trial `t` in words: `mean of trials 5950..6049`.
pub(crate) fn window_words(t: usize) -> String {
    format!(
        "mean of trials {}..{}",
        t.saturating_sub(HALF_WINDOW),
        t + HALF_WINDOW - 1
    )
}

/// `a / b` of two trial counts of one seed, where both "never" (infinite) is a tie, 1: neither
/// got there faster. Every seed keeps a value, so a claim's median is over all its seeds.
pub(crate) fn trials_ratio(a: f64, b: f64) -> f64 {
    if a.is_infinite() && b.is_infinite() {
        1.0
    } else {
        a / b
    }
}

/// `a / b` of two spreads; two infinite spreads cannot be compared: NaN (not measurable).
pub(crate) fn spread_ratio(a: f64, b: f64) -> f64 {
    if a.is_infinite() && b.is_infinite() {
        f64::NAN
    } else {
        a / b
    }
}

/// The tool-pickup windows (C4, method.md), trials.
pub(crate) mod pickup_windows {
    /// The baseline: the trials before the pickup.
    pub(crate) const BASELINE: usize = 500;
    /// The jump: the first trials with the tool.
    pub(crate) const JUMP: usize = 20;
    /// The peak: the largest [`JUMP`]-trial mean over this many trials with the tool.
    pub(crate) const PEAK_OVER: usize = 500;
    /// The recovery: the window whose mean must come back to [`RECOVERED`] x baseline.
    pub(crate) const RECOVERY: usize = 100;
    /// Recovered: within this factor of the baseline.
    pub(crate) const RECOVERED: f64 = 1.2;
}

/// The tool-pickup measures of one seed (C4, method.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub(crate) struct Pickup {
    /// Mean error over the 500 trials before the pickup.
    pub baseline: f64,
    /// Mean error over the first 20 trials with the tool.
    pub jump: f64,
    /// The largest 20-trial mean over the first 500 trials with the tool.
    pub peak: f64,
    /// Trials from the pickup until the 100-trial mean starting there is within 1.2 x baseline
    /// (infinite if it never is).
    pub recovery: f64,
}

/// C4's measures for a run whose tool is picked up at `at`.
pub fn pickup(errors: &[f64], at: usize) -> Pickup {
    use pickup_windows::*;
    let baseline = mean_over(errors, at.saturating_sub(BASELINE), at);
    let jump = mean_over(errors, at, at + JUMP);
    let peak = (at..at + PEAK_OVER - JUMP + 1)
        .map(|k| mean_over(errors, k, k + JUMP))
        .filter(|x| x.is_finite())
        .fold(f64::NAN, f64::max);
    let recovery = (at..errors.len().saturating_sub(RECOVERY - 1))
        .find(|&k| mean_over(errors, k, k + RECOVERY) <= RECOVERED * baseline)
        .map_or(f64::INFINITY, |k| (k - at) as f64);
    Pickup {
        baseline,
        jump,
        peak,
        recovery,
    }
}

/// The longest of C10's two windows, trials.
pub(crate) const DRIFT_WINDOW: u64 = 1000;

/// The trials of C10's two windows: [`DRIFT_WINDOW`], or fewer where the drift or the training
/// before it is shorter (a window never reaches across the drift's start).
pub(crate) fn drift_window(drift: &Drift) -> u64 {
    DRIFT_WINDOW.min(drift.over_trials).min(drift.from_trial)
}

/// C10's measures of one seed: the mean error over the [`drift_window`] trials before the drift,
/// and over the drift's last ones.
pub(crate) fn drift_errors(errors: &[f64], drift: &Drift) -> (f64, f64) {
    let from = drift.from_trial as usize;
    let end = from + drift.over_trials as usize;
    let window = drift_window(drift) as usize;
    (
        mean_over(errors, from - window, from),
        mean_over(errors, end - window, end),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_in_words() {
        assert_eq!(window_words(6000), "mean of trials 5950..6049");
    }

    #[test]
    fn ratios_of_never() {
        let inf = f64::INFINITY;
        // Both never: a tie, which fails "fewer trials" (< 1) and "half the trials" (<= 0.5).
        assert_eq!(trials_ratio(inf, inf), 1.0);
        assert_eq!(trials_ratio(100.0, inf), 0.0);
        assert_eq!(trials_ratio(inf, 100.0), inf);
        assert_eq!(trials_ratio(50.0, 100.0), 0.5);
        // Two infinite spreads cannot be compared.
        assert!(spread_ratio(inf, inf).is_nan());
        assert_eq!(spread_ratio(10.0, inf), 0.0);
    }

    #[test]
    fn pickup_by_hand() {
        // baseline 1.0 before 1000, a jump to 4.0 for 20 trials, 2.0 for 80 more, then 1.0.
        let mut e = vec![1.0; 3000];
        e[1000..1020].fill(4.0);
        e[1020..1100].fill(2.0);
        let q = pickup(&e, 1000);
        assert_eq!(q.baseline, 1.0);
        assert_eq!(q.jump, 4.0);
        assert_eq!(q.peak, 4.0);
        // The 100-trial mean from k has (1100 - k) elevated... first k with mean <= 1.2.
        let k = (1000..2900)
            .find(|&k| mean_over(&e, k, k + 100) <= 1.2)
            .unwrap();
        assert_eq!(q.recovery, (k - 1000) as f64);
        assert!(q.recovery > 0.0 && q.recovery < 100.0);
        let never = pickup(&[vec![1.0; 1000], vec![9.0; 1000]].concat(), 1000);
        assert!(never.recovery.is_infinite());
    }

    #[test]
    fn drift_windows() {
        let drift = Drift {
            from_trial: 2000,
            over_trials: 1500,
            camera: runs::config::Eye::Left,
            camera_turn_deg: 5.0,
            base_height_fraction: 0.0,
            freeze: false,
        };
        let mut e = vec![1.0; 4000];
        e[2500..3500].fill(3.0);
        assert_eq!(drift_errors(&e, &drift), (1.0, 3.0));
        e[1000] = 7.0;
        assert_eq!(drift_errors(&e, &drift).0, 1.006);
    }
}
