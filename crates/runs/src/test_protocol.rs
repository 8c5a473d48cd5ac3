//! The test protocol: how the field judges a learned reacher, and how this project judges every
//! learner (`docs/method.md`, *Measures*). A fixed set of held-out targets, uniform in the work
//! space from a stream of their own (the same targets for every learner and every seed), reached
//! at checkpoints with learning and exploration off and nothing written back into the map; per
//! checkpoint and per number of corrections `k = 0..K` (0: the gross move alone) the median, the
//! 90th percentile and the worst error, and the share of targets within 1 mm. Test reaches are
//! not training movements: they touch neither the map nor its counters.
//!
//! Any learner ([`world::Learner`]) is tested in any world: the world shows its own held-out
//! targets ([`world::Target::HeldOut`]); the error in the images (world units) is always
//! measured, the error in metres where the world says where things truly are
//! ([`world::GroundTruth`]; NaN where it does not).

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use simulated_world::{SimWorld, WorkSpace, held_out_targets};
use visuomotor::Network;
use world::{Corrections, GroundTruth, Learner, ReachTrace, Target, World, WorldError};

use crate::config::Setup;
use crate::setup_world::Sim;
use crate::stats::quantile;
use crate::traced::Traced;
use crate::training::{Run, Step, infallible};

/// Held-out targets per checkpoint.
pub const TARGETS: usize = 500;
/// The corrections a test reach makes at most (and the `k` it reports up to).
pub const CORRECTIONS: usize = 3;
/// "Within 1 mm".
pub(crate) const NEAR_M: f64 = 0.001;

/// The held-out targets of a work space: `count` points uniform in the box, the same for every
/// run of that box (the simulated world's [`held_out_targets`]).
pub fn targets(work_space: &WorkSpace, count: usize) -> Vec<DVec3> {
    held_out_targets(work_space, count)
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
    /// The share of targets within `NEAR_M`.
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

/// The test errors in the images after `k` corrections at one checkpoint: `|u - v|` between
/// the target's image and the end effector's, in the world's image units, over the targets the
/// cameras saw (a reach that lost sight of the end effector counts where it was last seen).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImageErrors {
    /// The median.
    pub median: f64,
    /// The 90th percentile.
    pub p90: f64,
    /// The worst.
    pub worst: f64,
}

impl ImageErrors {
    fn of(errors: &[f64]) -> ImageErrors {
        let mut sorted = errors.to_vec();
        sorted.sort_unstable_by_key(|e| e.to_bits());
        ImageErrors {
            median: quantile(&sorted, 0.5),
            p90: quantile(&sorted, 0.9),
            worst: quantile(&sorted, 1.0),
        }
    }
}

/// One checkpoint of the test protocol.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Checkpoint {
    /// Trials learnt before the test (0: the initial map).
    pub trial: u64,
    /// `by_k[k]`: the errors after `k` corrections (0: the gross move alone), metres (NaN in a
    /// world that does not say where things truly are).
    pub by_k: Vec<Errors>,
    /// `image[k]`: the errors in the images after `k` corrections (empty where not measured).
    pub image: Vec<ImageErrors>,
    /// Targets the cameras did not see (not reached, not in the errors).
    pub unseen: usize,
    /// Targets seen whose end effector the cameras lost after the gross move (no correction
    /// could be made; in the errors where the gross move left the arm).
    pub lost: usize,
}

impl Checkpoint {
    /// The errors after `k` corrections (at most the protocol's).
    pub fn at(&self, k: usize) -> &Errors {
        &self.by_k[k.min(self.by_k.len() - 1)]
    }
}

/// Tests `net` in `world` on its first `targets` held-out targets with up to `corrections`
/// corrections (the undo rule on: [`Corrections::up_to`]), after `trial` trials; a map whose
/// winner index lags is brought up to date first (on a copy), which changes no result.
///
/// # Errors
/// When the world fails or answers a non-finite image.
pub fn test_map<W: World + GroundTruth>(
    net: &Network,
    world: &mut W,
    targets: usize,
    corrections: usize,
    trial: u64,
) -> Result<Checkpoint, WorldError> {
    // A map fresh from a trial with a wide neighbourhood: its winner index brought up to date
    // once, rather than every reach scanning `w`.
    if net.winner_index_lags() {
        let mut synced = net.clone();
        synced.sync_winner_index();
        return test(&synced, world, targets, corrections, trial);
    }
    test(net, world, targets, corrections, trial)
}

/// Tests `learner` in `world` on its first `targets` held-out targets ([`Target::HeldOut`] `0
/// .. targets`), learning off, with up to `corrections` corrections each undone when it does not
/// help ([`Corrections::up_to`]), after `trial` trials (or movements).
///
/// # Errors
/// When the world fails or answers a non-finite image.
pub fn test<L: Learner, W: World + GroundTruth>(
    learner: &L,
    world: &mut W,
    targets: usize,
    corrections: usize,
    trial: u64,
) -> Result<Checkpoint, WorldError> {
    let policy = Corrections::up_to(corrections);
    let mut out = ReachTrace::default();
    let mut world = Traced::new(world);
    // errors[k][i] and image[k][i]: target i after k corrections.
    let table = || -> Vec<Vec<f64>> {
        (0..=corrections)
            .map(|_| Vec::with_capacity(targets))
            .collect()
    };
    let (mut errors, mut image) = (table(), table());
    let (mut unseen, mut lost) = (0, 0);
    for i in 0..targets {
        let Some(u) = world::observe_target(&mut world, Target::HeldOut(i), trial)? else {
            unseen += 1;
            continue;
        };
        learner.reach_in(&mut world, u, &policy, &mut out)?;
        lost += usize::from(out.seen(0).is_none());
        let x = world.target_position();
        let moves = world.moves();
        for k in 0..=corrections {
            let m = &moves[out.kept_within(k)];
            errors[k].push(match (x, m.position) {
                (Some(x), Some(p)) => p.distance(x),
                _ => f64::NAN,
            });
            // Where the end effector was last seen, up to the step kept.
            let seen = moves[..=out.kept_within(k)]
                .iter()
                .rev()
                .find_map(|m| m.seen);
            image[k].push(seen.map_or(f64::NAN, |v| world::distance(&u, &v)));
        }
    }
    let mut c = checkpoint(trial, &errors, unseen);
    c.image = image.iter().map(|e| ImageErrors::of(e)).collect();
    c.lost = lost;
    Ok(c)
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
        image: Vec::new(),
        unseen,
        lost: 0,
    }
}

/// A run's test curve: its checkpoints in order.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TestCurve {
    /// The checkpoints.
    pub checkpoints: Vec<Checkpoint>,
    /// The cameras' limit at the same checkpoints ([`limit`]), for cameras with retinas of
    /// pixels (empty for ideal ones).
    pub limits: Vec<Checkpoint>,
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
    seed: u64,
    taken: Vec<Checkpoint>,
    limits: Vec<Checkpoint>,
}

impl<'s> Tester<'s> {
    /// A tester of the run of `seed` of `setup` by `plan`.
    pub fn new(setup: &'s Setup, plan: Plan, seed: u64) -> Self {
        Tester {
            setup,
            plan,
            seed,
            taken: Vec::new(),
            limits: Vec::new(),
        }
    }

    /// After a trial: tests the map of `step.t + 1` trials if it is a checkpoint.
    pub fn observe(&mut self, step: &Step<'_>) {
        let done = step.t + 1;
        if self.plan.at.binary_search(&done).is_ok() {
            let c = self.test_at(step.net, step.t, done);
            self.taken.push(c);
            if let Some(l) = self.limit_at(step.net, step.t, done) {
                self.limits.push(l);
            }
        }
    }

    /// The test curve, with the initial map's checkpoint if planned.
    pub fn finish(mut self, run: &Run) -> TestCurve {
        if self.plan.at.first() == Some(&0) {
            let c = self.test_at(&run.initial, 0, 0);
            self.taken.insert(0, c);
            if let Some(l) = self.limit_at(&run.initial, 0, 0) {
                self.limits.insert(0, l);
            }
        }
        TestCurve {
            checkpoints: self.taken,
            limits: self.limits,
        }
    }

    /// The world of a test at trial `t`: it shows held-out targets only, so its training stream
    /// is never drawn.
    fn world(&self, t: u64) -> Sim<ChaCha8Rng> {
        self.setup
            .world_at(t, ChaCha8Rng::seed_from_u64(0), self.seed)
    }

    /// The test of `net` in the world of trial `t`, as checkpoint `trial`.
    fn test_at(&self, net: &Network, t: u64, trial: u64) -> Checkpoint {
        let (targets, k) = (self.plan.targets, self.plan.corrections);
        infallible_world(test_map(net, &mut self.world(t), targets, k, trial))
    }

    /// The cameras' limit from `net`'s gross postures in the world of trial `t`, when the
    /// cameras have retinas of pixels.
    fn limit_at(&self, net: &Network, t: u64, trial: u64) -> Option<Checkpoint> {
        self.setup.eyes.retina?;
        let (targets, k) = (self.plan.targets, self.plan.corrections);
        Some(limit(net, &mut self.world(t), targets, k, trial))
    }
}

/// The cameras' limit on the first `targets` held-out targets: what a model-based controller
/// gets from these cameras. A visual servo with the true Jacobian of the image map (central
/// differences of the exact projection of the end effector, `J = d v / d theta`, 4 x n) from the
/// map's own gross posture for each target, `theta_k = theta_{k-1} + J^+ (u - v_{k-1})` with
/// `J^+` the pseudo-inverse of `J`'s three largest singular values (two images of a point have
/// three degrees of freedom), each step clamped into the limits, `corrections` plain steps
/// (none undone); the images `u` and `v` are the world's own (pixels, noise: the streams the
/// map's test reaches draw, step for step). Errors in metres (truth); the checkpoint of `trial`.
pub fn limit<B, E, R>(
    net: &Network,
    world: &mut SimWorld<B, E, R>,
    targets: usize,
    corrections: usize,
    trial: u64,
) -> Checkpoint
where
    B: simulated_world::Body,
    E: simulated_world::Eyes,
    R: rand::Rng,
{
    let mut errors: Vec<Vec<f64>> = (0..=corrections)
        .map(|_| Vec::with_capacity(targets))
        .collect();
    let (mut unseen, mut lost) = (0, 0);
    let limits = world.joint_limits().map(<[_]>::to_vec);
    for i in 0..targets {
        let Some(u) = infallible(world.target(Target::HeldOut(i))) else {
            unseen += 1;
            continue;
        };
        let x = world.target_position().expect("a target shown");
        let mut theta = net.theta(net.winner(&net.as_seen(&u))).to_vec();
        world::clamp_into(&mut theta, limits.as_deref());
        let mut v = infallible(world.move_to(&theta));
        lost += usize::from(v.is_none());
        let error = |w: &SimWorld<B, E, R>| (w.effector_position().expect("moved") - x).length();
        errors[0].push(error(world));
        for e in errors.iter_mut().skip(1) {
            if let Some(seen) = v {
                let step = servo_step(world.body(), world.eyes(), &theta, &u, &seen);
                for (t, d) in theta.iter_mut().zip(step) {
                    *t += d;
                }
                world::clamp_into(&mut theta, limits.as_deref());
                v = infallible(world.move_to(&theta));
            }
            e.push(error(world));
        }
    }
    let mut c = checkpoint(trial, &errors, unseen);
    c.lost = lost;
    c
}

/// One step of the true-Jacobian servo at `theta`: `J^+ (u - v)`, `J` by central differences of
/// the exact projection (a zero column where the eyes do not see both sides), `J^+` of its
/// three largest singular values.
fn servo_step<B: simulated_world::Body, E: simulated_world::Eyes>(
    body: &B,
    eyes: &E,
    theta: &[f64],
    u: &[f64; 4],
    v: &[f64; 4],
) -> Vec<f64> {
    const H: f64 = 1e-6;
    let n = theta.len();
    let mut j = nalgebra::DMatrix::<f64>::zeros(4, n);
    let mut q = theta.to_vec();
    for c in 0..n {
        q[c] = theta[c] + H;
        let plus = eyes.see(body.end_effector(&q));
        q[c] = theta[c] - H;
        let minus = eyes.see(body.end_effector(&q));
        q[c] = theta[c];
        if let (Some(p), Some(m)) = (plus, minus) {
            for r in 0..4 {
                j[(r, c)] = (p[r] - m[r]) / (2.0 * H);
            }
        }
    }
    let svd = j.svd(true, true);
    let (left, right) = (svd.u.expect("asked for"), svd.v_t.expect("asked for"));
    let e =
        nalgebra::DVector::from_column_slice(&[u[0] - v[0], u[1] - v[1], u[2] - v[2], u[3] - v[3]]);
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let mut step = nalgebra::DVector::<f64>::zeros(n);
    for &k in order.iter().take(3) {
        let s = svd.singular_values[k];
        if s > 1e-12 {
            step += right.row(k).transpose() * (left.column(k).dot(&e) / s);
        }
    }
    step.iter().copied().collect()
}

/// The answer of the simulated world, which never fails and whose cameras see only finite
/// images.
pub fn infallible_world<T>(r: Result<T, WorldError>) -> T {
    r.expect("the simulated world never fails, and its cameras see only finite images")
}

/// `test_error.csv`: one row per checkpoint and `k`; errors in millimetres and in % of `d`
/// (the work space's linear dimension, metres). Cameras with pixels add the cameras' limit
/// ([`limit`]) and the targets lost behind the arm: `limit_median_mm`, `limit_p90_mm`, `lost`.
pub fn write_csv(w: impl std::io::Write, curve: &TestCurve, d: f64) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(w);
    let limits = !curve.limits.is_empty();
    let extra: &[&str] = if limits {
        &["limit_median_mm", "limit_p90_mm", "lost"]
    } else {
        &[]
    };
    let header = [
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
    ];
    csv.write_record(header.iter().chain(extra))?;
    for (i, c) in curve.checkpoints.iter().enumerate() {
        for (k, e) in c.by_k.iter().enumerate() {
            let mut row = vec![c.trial.to_string(), k.to_string()];
            row.extend([e.median_m, e.p90_m, e.worst_m].map(|m| (1000.0 * m).to_string()));
            row.extend([e.median_m, e.p90_m, e.worst_m].map(|m| (100.0 * m / d).to_string()));
            row.push(e.within_1mm.to_string());
            row.push(e.worse_than_gross.to_string());
            row.push(e.worse_than_one.to_string());
            row.push(c.unseen.to_string());
            if let Some(l) = limits.then(|| &curve.limits[i]) {
                let le = l.at(k);
                row.extend([le.median_m, le.p90_m].map(|m| (1000.0 * m).to_string()));
                row.push(c.lost.to_string());
            }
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
