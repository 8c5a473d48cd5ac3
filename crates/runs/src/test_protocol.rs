//! The test protocol: how the field judges a learned reacher, and how this project judges every
//! learner (`docs/method.md`, *Measures*). A fixed set of held-out targets, uniform in the work
//! space from a stream of their own (the same targets for every learner and every seed), reached
//! at checkpoints with learning and exploration off and nothing written back into the map; per
//! checkpoint and per number of corrections `k = 0..K` (0: the gross move alone) the median, the
//! 90th percentile and the worst error, and the share of targets within 1 mm. Test reaches are
//! not training movements: they touch neither the map nor its counters.

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use visuomotor::{Corrections, Network, Reaching};
use world::{Body, Eyes, WorkSpace};

use crate::config::Setup;
use crate::stats::quantile;
use crate::training::{Run, Step};

/// Held-out targets per checkpoint.
pub const TARGETS: usize = 500;
/// The corrections a test reach makes at most (and the `k` it reports up to).
pub const CORRECTIONS: usize = 3;
/// The seed of the held-out targets' stream: one seed for every run, so that every learner and
/// every seed is tested on the same targets.
pub const TARGET_SEED: u64 = 0x7e57;
/// The stream of the held-out targets (the runs' own streams are 0, 1 and 2).
pub const TARGET_STREAM: u64 = 3;
/// "Within 1 mm".
pub const NEAR_M: f64 = 0.001;

/// The held-out targets of a work space: `count` points uniform in the box, the same for every
/// run of that box.
pub fn targets(work_space: &WorkSpace, count: usize) -> Vec<DVec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(TARGET_SEED);
    rng.set_stream(TARGET_STREAM);
    (0..count).map(|_| work_space.sample(&mut rng)).collect()
}

/// The default checkpoints of a run of `trials` trials: the initial map, then 100, 200, 500,
/// 1000, 2000, 5000, ... below `trials`, and the last trial.
pub fn checkpoints(trials: u64) -> Vec<u64> {
    crate::measure::one_two_five(100, trials)
}

/// The test errors after `k` corrections at one checkpoint, over the targets the eyes saw.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Errors {
    /// The median error, metres.
    pub median_m: f64,
    /// The 90th percentile, metres.
    pub p90_m: f64,
    /// The worst error, metres.
    pub worst_m: f64,
    /// The share of targets within [`NEAR_M`].
    pub within_1mm: f64,
    /// Targets that ended farther from the target than their gross move left them (0 for the
    /// gross move itself).
    pub worse_than_gross: usize,
    /// Targets that ended farther than after one correction (0 for `k < 2`).
    pub worse_than_one: usize,
}

impl Errors {
    /// The errors after `k` corrections, given those after the gross move and after one.
    fn of(k: usize, errors: &[f64], gross: &[f64], one: &[f64]) -> Errors {
        let worse = |than: &[f64], from: usize| {
            if k < from {
                0
            } else {
                errors.iter().zip(than).filter(|(e, t)| e > t).count()
            }
        };
        let within = errors.iter().filter(|&&e| e <= NEAR_M).count();
        // Sorted once, so that each quantile's own sort meets sorted numbers (one pass). Errors
        // are never below 0, where the bits sort as the numbers do; the quantiles leave NaN out
        // and sort again, so the order given them decides nothing.
        let mut sorted = errors.to_vec();
        sorted.sort_unstable_by_key(|e| e.to_bits());
        Errors {
            median_m: quantile(&sorted, 0.5),
            p90_m: quantile(&sorted, 0.9),
            worst_m: quantile(&sorted, 1.0),
            within_1mm: within as f64 / errors.len().max(1) as f64,
            worse_than_gross: worse(gross, 1),
            worse_than_one: worse(one, 2),
        }
    }
}

/// One checkpoint of the test protocol.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Checkpoint {
    /// Trials learnt before the test (0: the initial map).
    pub trial: u64,
    /// `by_k[k]`: the errors after `k` corrections (0: the gross move alone).
    pub by_k: Vec<Errors>,
    /// Targets the eyes did not see (not reached, not in the errors).
    pub unseen: usize,
}

impl Checkpoint {
    /// The errors after `k` corrections (at most the protocol's).
    pub fn at(&self, k: usize) -> &Errors {
        &self.by_k[k.min(self.by_k.len() - 1)]
    }
}

/// Tests `net` in the world of `arm` and `eyes` on `targets` with up to `corrections`
/// corrections (the undo rule on: [`Corrections::up_to`]), after `trial` trials.
pub fn test<A: Body + ?Sized, E: Eyes + ?Sized>(
    net: &Network,
    arm: &A,
    eyes: &E,
    targets: &[DVec3],
    corrections: usize,
    trial: u64,
) -> Checkpoint {
    // A map fresh from a trial with a wide neighbourhood: its winner index brought up to date
    // once, rather than every reach scanning `w`.
    let synced;
    let net = if net.winner_index_lags() {
        let mut n = net.clone();
        n.sync_winner_index();
        synced = n;
        &synced
    } else {
        net
    };
    let policy = Corrections::up_to(corrections);
    let mut out = Reaching::default();
    // errors[k][i]: target i after k corrections.
    let mut errors: Vec<Vec<f64>> = (0..=corrections)
        .map(|_| Vec::with_capacity(targets.len()))
        .collect();
    let mut unseen = 0;
    for &x in targets {
        if net
            .reach_corrected(arm, eyes, x, &policy, &mut out)
            .is_err()
        {
            unseen += 1;
            continue;
        }
        for (k, e) in errors.iter_mut().enumerate() {
            e.push(out.position(out.kept_within(k)).distance(x));
        }
    }
    checkpoint(trial, &errors, unseen)
}

/// The checkpoint of any learner's test: `errors[k][i]` the error (metres) of target `i` after
/// `k` corrections (`errors[0]` after the gross move), `unseen` the targets not reached.
pub fn checkpoint(trial: u64, errors: &[Vec<f64>], unseen: usize) -> Checkpoint {
    let (gross, one) = (&errors[0], errors.get(1).unwrap_or(&errors[0]));
    Checkpoint {
        trial,
        by_k: (errors.iter().enumerate())
            .map(|(k, e)| Errors::of(k, e, gross, one))
            .collect(),
        unseen,
    }
}

/// A run's test curve: its checkpoints in order.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TestCurve {
    /// The checkpoints.
    pub checkpoints: Vec<Checkpoint>,
}

impl TestCurve {
    /// The checkpoint after `trial` trials, if it was tested.
    pub fn at(&self, trial: u64) -> Option<&Checkpoint> {
        self.checkpoints.iter().find(|c| c.trial == trial)
    }
    /// The last checkpoint.
    pub fn last(&self) -> Option<&Checkpoint> {
        self.checkpoints.last()
    }
    /// The first checkpoint at which the median error after `k` corrections is at most
    /// `level_m` metres, if any.
    pub fn first_at_most(&self, k: usize, level_m: f64) -> Option<u64> {
        self.checkpoints
            .iter()
            .find(|c| c.at(k).median_m <= level_m)
            .map(|c| c.trial)
    }
}

/// What to test a run on: the held-out targets, the corrections and the checkpoints.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Plan {
    /// Held-out targets per checkpoint.
    pub targets: usize,
    /// Corrections at most.
    pub corrections: usize,
    /// The checkpoints, ascending (0: the initial map).
    pub at: Vec<u64>,
}

impl Plan {
    /// The default plan of a run of `trials` trials: [`TARGETS`] targets, [`CORRECTIONS`]
    /// corrections, at [`checkpoints`].
    pub fn default_for(trials: u64) -> Plan {
        Plan {
            targets: TARGETS,
            corrections: CORRECTIONS,
            at: checkpoints(trials),
        }
    }
}

/// Tests a run as it goes: [`Tester::observe`] after every trial (from a training observer),
/// then [`Tester::finish`] with the run (which tests the initial map, checkpoint 0). The map
/// is tested in the world of the trial just learnt (a picked-up tool, a drifted camera).
pub struct Tester<'s> {
    setup: &'s Setup,
    plan: Plan,
    targets: Vec<DVec3>,
    taken: Vec<Checkpoint>,
}

impl<'s> Tester<'s> {
    /// A tester of a run of `setup` by `plan`.
    pub fn new(setup: &'s Setup, plan: Plan) -> Self {
        Tester {
            targets: targets(&setup.config.work_space, plan.targets),
            setup,
            plan,
            taken: Vec::new(),
        }
    }

    /// After a trial: tests the map of `step.t + 1` trials if it is a checkpoint.
    pub fn observe(&mut self, step: &Step<'_>) {
        let done = step.t + 1;
        if self.plan.at.binary_search(&done).is_ok() {
            let (arm, eyes) = (self.setup.arm_at(step.t), self.setup.eyes_at(step.t));
            let c = test(
                step.net,
                &arm,
                &eyes,
                &self.targets,
                self.plan.corrections,
                done,
            );
            self.taken.push(c);
        }
    }

    /// The test curve, with the initial map's checkpoint if planned.
    pub fn finish(mut self, run: &Run) -> TestCurve {
        if self.plan.at.first() == Some(&0) {
            let (arm, eyes) = (self.setup.arm_at(0), self.setup.eyes_at(0));
            let c = test(
                &run.initial,
                &arm,
                &eyes,
                &self.targets,
                self.plan.corrections,
                0,
            );
            self.taken.insert(0, c);
        }
        TestCurve {
            checkpoints: self.taken,
        }
    }
}

/// `test_error.csv`: one row per checkpoint and `k`; errors in millimetres and in % of `d`
/// (the work space's linear dimension, metres).
pub fn write_csv(w: impl std::io::Write, curve: &TestCurve, d: f64) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(w);
    csv.write_record([
        "trial",
        "corrections",
        "median_mm",
        "p90_mm",
        "worst_mm",
        "median_pct_d",
        "p90_pct_d",
        "worst_pct_d",
        "within_1mm",
        "worse_than_gross",
        "worse_than_one",
        "unseen",
    ])?;
    for c in &curve.checkpoints {
        for (k, e) in c.by_k.iter().enumerate() {
            let mut row = vec![c.trial.to_string(), k.to_string()];
            row.extend([e.median_m, e.p90_m, e.worst_m].map(|m| (1000.0 * m).to_string()));
            row.extend([e.median_m, e.p90_m, e.worst_m].map(|m| (100.0 * m / d).to_string()));
            row.push(e.within_1mm.to_string());
            row.push(e.worse_than_gross.to_string());
            row.push(e.worse_than_one.to_string());
            row.push(c.unseen.to_string());
            csv.write_record(&row)?;
        }
    }
    csv.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_run_one_two_five_and_end_with_the_run() {
        assert_eq!(
            checkpoints(10_000),
            [0, 100, 200, 500, 1000, 2000, 5000, 10_000]
        );
        assert_eq!(checkpoints(300), [0, 100, 200, 300]);
        assert_eq!(checkpoints(50), [0, 50]);
        assert_eq!(checkpoints(200_000).last(), Some(&200_000));
        assert!(checkpoints(200_000).contains(&100_000));
    }

    #[test]
    fn the_targets_are_the_same_for_every_run_and_inside_the_box() {
        let ws = WorkSpace::paper_default();
        let a = targets(&ws, 50);
        assert_eq!(a, targets(&ws, 50));
        assert!(
            a.iter()
                .all(|p| p.cmpge(ws.min_corner()).all() && p.cmple(ws.max_corner()).all())
        );
        // Not the targets of a training run of seed 0 (stream 1).
        let (_, mut train) = crate::training::rngs(0);
        assert_ne!(a[0], ws.sample(&mut train));
    }

    #[test]
    fn errors_by_hand() {
        let e = [0.0005, 0.004, 0.002, 0.003, 0.001];
        let gross = [0.1, 0.001, 0.2, 0.3, 0.4];
        let one = [0.0005, 0.005, 0.001, 0.003, 0.002];
        let s = Errors::of(2, &e, &gross, &one);
        assert_eq!(s.median_m, 0.002);
        assert_eq!(s.worst_m, 0.004);
        assert_eq!(s.within_1mm, 0.4);
        assert_eq!(s.worse_than_gross, 1, "0.004 > 0.001");
        assert_eq!(s.worse_than_one, 1, "0.002 > 0.001");
        assert_eq!(Errors::of(1, &e, &gross, &one).worse_than_one, 0);
        assert_eq!(Errors::of(0, &gross, &gross, &one).worse_than_gross, 0);
    }
}
