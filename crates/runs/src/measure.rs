//! The measures of one run (method.md, "Measures"), on its per-trial errors (fractions of `D`,
//! NaN where the target was unseen): the windowed error at a trial, trials to a level, the final
//! error, the trials a run is looked at, and the posture paths of Fig. 3. The measures the
//! claims are read with (their trials, the pickup and drift windows) are the reproduction's
//! (crate `experiments`).

use glam::DVec3;
use kinematics::reference::{self, DlsParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use simulated_world::{Eyes, SimWorld};
use visuomotor::Network;
use world::ReachTrace;

use crate::config::Setup;
use crate::traced::Traced;
use crate::training::paper_reach;

/// The error level of "trials to 1%" (claims C8, C9 and the report).
pub const LEVEL: f64 = 0.01;

/// The half width of the windowed error: the error at `t` is the mean over `t - 50 .. t + 49`.
pub const HALF_WINDOW: usize = 50;

/// The trials the final error is the mean of: a seed's last 100.
pub const FINAL_WINDOW: usize = 100;

/// The mean of the finite values of `xs[lo..hi]` (clipped to `xs`), NaN if there are none.
pub fn mean_over(xs: &[f64], lo: usize, hi: usize) -> f64 {
    let hi = hi.min(xs.len());
    let lo = lo.min(hi);
    let (sum, n) = xs[lo..hi]
        .iter()
        .filter(|x| x.is_finite())
        .fold((0.0, 0usize), |(s, n), &x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { sum / n as f64 }
}

/// The error at trial `t` (method.md, "Measures"): the mean over trials `t-50 .. t+49`, clipped to the run.
pub fn error_at(errors: &[f64], t: usize) -> f64 {
    mean_over(errors, t.saturating_sub(HALF_WINDOW), t + HALF_WINDOW)
}

/// The first trial `t` whose error (the windowed error of method.md) is at or below `level`, if any.
///
/// The answer is that of [`error_at`] trial by trial; a running sum of the window only screens
/// out the trials whose mean is certainly above `level` (by far more than the running sum's
/// rounding can account for), so that a run which never gets there costs one pass, not a window
/// a trial.
pub fn trials_to(errors: &[f64], level: f64) -> Option<usize> {
    // The running sum is recomputed from scratch every `RESTART` trials; between restarts its
    // rounding is below `2 RESTART eps` times the absolute sum of the values it has seen.
    const RESTART: usize = 128;
    let n = errors.len();
    let window = |t: usize| (t.saturating_sub(HALF_WINDOW), (t + HALF_WINDOW).min(n));
    let (mut sum, mut count, mut slack) = (0.0, 0usize, 0.0);
    for t in 0..n {
        let (lo, hi) = window(t);
        if t % RESTART == 0 {
            let values = errors[lo..hi].iter().filter(|x| x.is_finite());
            (sum, count) = values.fold((0.0, 0), |(s, c), &x| (s + x, c + 1));
            // Every value this stretch of running sums touches, to bound their rounding.
            let (span_lo, span_hi) = (lo, window(t + RESTART - 1).1);
            let touched: f64 = errors[span_lo..span_hi]
                .iter()
                .filter(|x| x.is_finite())
                .map(|x| x.abs())
                .sum();
            slack = 1e-9 * (touched + level.abs() * (hi - lo) as f64);
        } else {
            // The window moved by one: its last trial came in (unless it was past the end),
            // the one before its first left (once the window no longer starts at 0).
            let (last_lo, last_hi) = window(t - 1);
            if hi > last_hi && errors[hi - 1].is_finite() {
                sum += errors[hi - 1];
                count += 1;
            }
            if lo > last_lo && errors[lo - 1].is_finite() {
                sum -= errors[lo - 1];
                count -= 1;
            }
        }
        let may_be_below = count > 0 && sum <= level * count as f64 + slack;
        if may_be_below && error_at(errors, t) <= level {
            return Some(t);
        }
    }
    None
}

/// `0`, then `first`, `2 first`, `5 first`, `10 first`, ... below `trials`, then `trials`
/// (once): the trials at which a run is looked at (test checkpoints, viewer snapshots).
pub(crate) fn one_two_five(first: u64, trials: u64) -> Vec<u64> {
    let mut at = vec![0];
    let mut decade = first;
    'grow: loop {
        for m in [1, 2, 5] {
            let t = m * decade;
            if t >= trials {
                break 'grow;
            }
            at.push(t);
        }
        decade *= 10;
    }
    at.push(trials);
    at.dedup();
    at
}

/// The final error of a seed: the mean over its last [`FINAL_WINDOW`] trials.
pub fn final_error(errors: &[f64]) -> f64 {
    mean_over(
        errors,
        errors.len().saturating_sub(FINAL_WINDOW),
        errors.len(),
    )
}

/// The number of targets on the diagonal posture path (method.md, "Measures").
pub const PATH_POINTS: usize = 50;

/// A posture path along the work space's diagonal (Fig. 3; method.md, "Measures").
#[derive(Clone, Debug, Serialize)]
pub struct PosturePath {
    /// The targets.
    pub targets: Vec<DVec3>,
    /// The final posture for each target.
    pub postures: Vec<Vec<f64>>,
    /// `|x - x_f| / D` for each target.
    pub errors: Vec<f64>,
}

impl PosturePath {
    /// `J = sum_k |theta_{k+1} - theta_k|`, radians.
    pub fn total_variation(&self) -> f64 {
        self.steps().iter().sum()
    }
    /// The largest single step `|theta_{k+1} - theta_k|`.
    pub fn largest_step(&self) -> f64 {
        self.steps().iter().copied().fold(0.0, f64::max)
    }
    /// The mean step.
    pub fn mean_step(&self) -> f64 {
        let s = self.steps();
        if s.is_empty() {
            0.0
        } else {
            s.iter().sum::<f64>() / s.len() as f64
        }
    }
    fn steps(&self) -> Vec<f64> {
        self.postures
            .windows(2)
            .map(|p| {
                p[0].iter()
                    .zip(&p[1])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect()
    }
}

/// The network, learning off, reaches each of `count` diagonal targets.
pub(crate) fn network_path(setup: &Setup, net: &Network, count: usize) -> PosturePath {
    let d = setup.config.work_space.linear_dimension();
    let targets = setup.config.work_space.diagonal(count);
    let mut postures = Vec::with_capacity(count);
    let mut errors = Vec::with_capacity(count);
    let sim = SimWorld::new(
        setup.arm.clone(),
        setup.eyes.clone(),
        setup.config.work_space,
        ChaCha8Rng::seed_from_u64(0),
    );
    let mut world = Traced::new(sim);
    let mut out = ReachTrace::default();
    for &x in &targets {
        world.clear_moves();
        let u = setup.eyes.see(x);
        // An unseen move is still a posture the arm took: it belongs on the path.
        if paper_reach(net, &mut world, u, &mut out) {
            let fine = world.moves()[out.kept()]
                .position
                .expect("a simulated move");
            errors.push((x - fine).length() / d);
            postures.push(out.final_posture().to_vec());
        } else {
            errors.push(f64::NAN);
            postures.push(vec![f64::NAN; setup.arm.joint_count()]);
        }
    }
    PosturePath {
        targets,
        postures,
        errors,
    }
}

/// The model-based reference: resolved-rate (damped least squares) tracking of the same targets,
/// starting from `start`. It knows the kinematics; the learner does not.
pub(crate) fn pseudo_inverse_path(
    setup: &Setup,
    start: &[f64],
    count: usize,
) -> Result<PosturePath, kinematics::KinematicsError> {
    let arm = &setup.arm;
    let d = setup.config.work_space.linear_dimension();
    let targets = setup.config.work_space.diagonal(count);
    let postures = reference::track_path(arm, start, &targets, &DlsParams::default())?;
    let errors = targets
        .iter()
        .zip(&postures)
        .map(|(x, p)| (*x - arm.end_effector(p)).length() / d)
        .collect();
    Ok(PosturePath {
        targets,
        postures,
        errors,
    })
}

/// The three posture paths of a run (Fig. 3).
#[derive(Clone, Debug)]
pub struct Paths {
    /// The network at initialisation.
    pub initial: PosturePath,
    /// The trained network.
    pub trained: PosturePath,
    /// The model-based reference (resolved-rate IK from the trained network's first posture).
    pub pseudo_inverse: PosturePath,
}

/// A run's posture paths along the work-space diagonal (Fig. 3): the initial and the trained
/// map's, and the pseudo-inverse reference's.
pub fn paths_of(
    setup: &Setup,
    run: &crate::training::Run,
) -> Result<Paths, kinematics::KinematicsError> {
    let initial = network_path(setup, &run.initial, PATH_POINTS);
    let trained = network_path(setup, &run.trained, PATH_POINTS);
    // The reference starts where the trained map starts (or, if the map cannot reach the
    // first target, where it first can), so that the two paths are comparable.
    let finite = |p: &&Vec<f64>| p.iter().all(|x| x.is_finite());
    let start = trained
        .postures
        .iter()
        .chain(&initial.postures)
        .find(finite)
        .cloned()
        .unwrap_or_else(|| vec![0.0; setup.arm.joint_count()]);
    let pseudo_inverse = pseudo_inverse_path(setup, &start, PATH_POINTS)?;
    Ok(Paths {
        initial,
        trained,
        pseudo_inverse,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `trials_to` as defined: the first trial whose windowed error is at or below the level.
    fn trials_to_by_definition(errors: &[f64], level: f64) -> Option<usize> {
        (0..errors.len()).find(|&t| error_at(errors, t) <= level)
    }

    proptest::proptest! {
        #[test]
        fn the_screened_search_is_the_definition(
            errors in proptest::collection::vec(
                proptest::prop_oneof![
                    8 => 0.0..0.05f64,
                    1 => 0.0..1e6f64,
                    1 => proptest::strategy::Just(f64::NAN),
                    1 => proptest::strategy::Just(f64::INFINITY),
                ],
                0..900,
            ),
            level in proptest::prop_oneof![0.0..0.03f64, proptest::strategy::Just(0.01)],
        ) {
            proptest::prop_assert_eq!(
                trials_to(&errors, level),
                trials_to_by_definition(&errors, level)
            );
        }
    }

    #[test]
    fn the_screened_search_meets_the_level_exactly() {
        // Every window from trial 350 on holds only the level (a sum without rounding): ties
        // count as reached, however the running sum rounds.
        let mut errors: Vec<f64> = (0..1000)
            .map(|t| if t < 300 { 0.5 } else { 0.25 })
            .collect();
        assert_eq!(trials_to(&errors, 0.25), Some(350));
        // One huge value long before leaves the answer alone.
        errors[10] = 1e12;
        assert_eq!(trials_to(&errors, 0.25), Some(350));
        assert_eq!(
            trials_to(&errors, 0.25),
            trials_to_by_definition(&errors, 0.25)
        );
        assert_eq!(trials_to(&[], 0.01), None);
        assert_eq!(trials_to(&[f64::NAN; 300], 0.01), None);
    }

    #[test]
    fn windows_clip_and_skip_nan() {
        let xs = [1.0, f64::NAN, 3.0];
        assert_eq!(mean_over(&xs, 0, 10), 2.0);
        assert!(mean_over(&xs, 5, 10).is_nan());
        let ramp: Vec<f64> = (0..200).map(f64::from).collect();
        // t = 100: mean of 50 ..= 149
        assert_eq!(error_at(&ramp, 100), 99.5);
        assert_eq!(final_error(&ramp), 149.5);
    }

    #[test]
    fn path_measures() {
        let p = PosturePath {
            targets: vec![DVec3::ZERO; 3],
            postures: vec![vec![0.0, 0.0], vec![3.0, 4.0], vec![3.0, 5.0]],
            errors: vec![0.0; 3],
        };
        assert_eq!(p.total_variation(), 6.0);
        assert_eq!(p.largest_step(), 5.0);
        assert_eq!(p.mean_step(), 3.0);
    }
}
