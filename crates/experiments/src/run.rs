//! One seeded training run of a setup, and the measurements made on it (spec §4).

use glam::DVec3;
use kinematics::reference::{self, DlsParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use visuomotor::{Init, LatticeTopology, LearningParams, Network, Skip, TrialRecord};

use crate::config::Setup;

/// The random streams of a run: the initial network and the targets come from separate streams
/// of one seed, so that two rules run with the same seed start from the same map and see the
/// same targets (a paired comparison).
pub fn rngs(seed: u64) -> (ChaCha8Rng, ChaCha8Rng) {
    let init = ChaCha8Rng::seed_from_u64(seed);
    let mut targets = ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    (init, targets)
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    /// The seed.
    pub seed: u64,
    /// Per trial, `|x - x_f| / D` after the fine move (NaN where the trial was skipped).
    pub errors: Vec<f64>,
    /// Per trial, `|x - x_i| / D` after the gross move (NaN where not reached).
    pub errors_gross: Vec<f64>,
    /// The network before its first trial.
    pub initial: Network,
    /// The network after the last trial.
    pub trained: Network,
}

/// A fresh network for `setup` with `params`, drawn from `rng`.
pub fn initial_network(
    setup: &Setup,
    params: LearningParams,
    rng: &mut ChaCha8Rng,
) -> Result<Network, visuomotor::VisuomotorError> {
    let init = Init {
        eyes: &setup.eyes,
        work_space: &setup.config.work_space,
        postures: &setup.config.postures,
    };
    Network::random(
        LatticeTopology::new(setup.lattice.clone()),
        setup.arm.joint_count(),
        params,
        init,
        rng,
    )
}

/// What [`drive`] reports after each trial.
pub struct Step<'a> {
    /// The trial's index.
    pub t: u64,
    /// The network after the trial.
    pub net: &'a Network,
    /// `|x - x_f| / D` (NaN where the target was not seen).
    pub error: f64,
    /// `|x - x_i| / D` (NaN where the target was not seen).
    pub error_gross: f64,
    /// Whether the cameras saw the target (else the arm did not move).
    pub target_seen: bool,
}

/// Runs `trials` trials of `net` in `setup`'s world, drawing targets from `targets`, and calls
/// `each` after every trial. The world changes as the config says (the tool picked up at its
/// trial, the drift over its trials); a frozen drift run only reaches from the drift's start on.
pub fn drive(
    setup: &Setup,
    net: &mut Network,
    targets: &mut ChaCha8Rng,
    trials: u64,
    mut each: impl FnMut(Step<'_>),
) {
    let d = setup.config.work_space.linear_dimension();
    let (mut arm, mut eyes) = (setup.arm_at(0), setup.eyes_at(0));
    let mut rec = TrialRecord::default();
    for t in 0..trials {
        if setup.world_changes_at(t) {
            (arm, eyes) = (setup.arm_at(t), setup.eyes_at(t));
        }
        let target = setup.config.work_space.sample(targets);
        let outcome = if setup.frozen_at(t) {
            net.reach(&arm, &eyes, target, &mut rec)
        } else {
            net.learn(&arm, &eyes, target, &mut rec)
        };
        let (error, error_gross) = errors_of(outcome, &rec, d);
        let target_seen = outcome != Err(Skip::TargetUnseen);
        each(Step {
            t,
            net,
            error,
            error_gross,
            target_seen,
        });
    }
}

/// The errors after the fine and the gross move, fractions of `d`. A trial the cameras could
/// not follow still left the arm somewhere, so its error counts; only an unseen target has none.
fn errors_of(outcome: Result<(), Skip>, rec: &TrialRecord, d: f64) -> (f64, f64) {
    if outcome.map_or_else(Skip::arm_moved, |()| true) {
        (rec.error() / d, rec.error_gross() / d)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// How many trials a run reports to its progress callback at once: a shared progress bar
/// updated every trial from every thread would serialise the threads on its lock.
pub const PROGRESS_EVERY: u64 = 1000;

/// Trains a fresh network for `trials` trials; `progress(k)` is called with the trials done
/// since its last call, every [`PROGRESS_EVERY`] trials and at the end.
pub fn train(
    setup: &Setup,
    params: LearningParams,
    seed: u64,
    trials: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Run, visuomotor::VisuomotorError> {
    let (mut init_rng, mut target_rng) = rngs(seed);
    let initial = initial_network(setup, params, &mut init_rng)?;
    let mut net = initial.clone();
    let mut errors = Vec::with_capacity(trials as usize);
    let mut errors_gross = Vec::with_capacity(trials as usize);
    drive(setup, &mut net, &mut target_rng, trials, |step| {
        errors.push(step.error);
        errors_gross.push(step.error_gross);
        if (step.t + 1).is_multiple_of(PROGRESS_EVERY) {
            progress(PROGRESS_EVERY);
        }
    });
    if !trials.is_multiple_of(PROGRESS_EVERY) {
        progress(trials % PROGRESS_EVERY);
    }
    Ok(Run {
        seed,
        errors,
        errors_gross,
        initial,
        trained: net,
    })
}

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

/// The error at trial `t` (spec §4): the mean over trials `t-50 .. t+49`, clipped to the run.
pub fn error_at(errors: &[f64], t: usize) -> f64 {
    mean_over(errors, t.saturating_sub(50), t + 50)
}

/// The first trial `t` whose error (spec §4 window) is at or below `level`, if any.
pub fn trials_to(errors: &[f64], level: f64) -> Option<usize> {
    (0..errors.len()).find(|&t| error_at(errors, t) <= level)
}

/// A posture path along the work space's diagonal (Fig. 3, spec §4).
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
pub fn network_path(setup: &Setup, net: &Network, count: usize) -> PosturePath {
    let arm = &setup.arm;
    let d = setup.config.work_space.linear_dimension();
    let targets = setup.config.work_space.diagonal(count);
    let mut postures = Vec::with_capacity(count);
    let mut errors = Vec::with_capacity(count);
    let mut rec = TrialRecord::default();
    for &x in &targets {
        let outcome = net.reach(arm, &setup.eyes, x, &mut rec);
        errors.push(errors_of(outcome, &rec, d).0);
        // An unseen move is still a posture the arm took: it belongs on the path.
        postures.push(if outcome.map_or_else(Skip::arm_moved, |()| true) {
            rec.theta_fine.clone()
        } else {
            vec![f64::NAN; arm.joint_count()]
        });
    }
    PosturePath {
        targets,
        postures,
        errors,
    }
}

/// The model-based reference: resolved-rate (damped least squares) tracking of the same targets,
/// starting from `start`. It knows the kinematics; the learner does not.
pub fn pseudo_inverse_path(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_clip_and_skip_nan() {
        let xs = [1.0, f64::NAN, 3.0];
        assert_eq!(mean_over(&xs, 0, 10), 2.0);
        assert!(mean_over(&xs, 5, 10).is_nan());
        let ramp: Vec<f64> = (0..200).map(f64::from).collect();
        // t = 100: mean of 50 ..= 149
        assert_eq!(error_at(&ramp, 100), 99.5);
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
