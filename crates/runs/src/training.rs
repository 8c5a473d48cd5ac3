//! One seeded training run of a setup: the random streams, the initial map and the one trial
//! loop ([`drive`]) that `vmc train`, the suites and `vmc soak` share. The measures made on a
//! run are in [`crate::measure`].

use std::convert::Infallible;
use std::ops::ControlFlow;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Eyes, images_of_targets};
use visuomotor::{Init, LatticeTopology, LearningParams, Network, Skip, TrialRecord};
use world::{Corrections, GroundTruth, ReachTrace, Target, World};

use crate::config::Setup;
use crate::setup_world::SetupWorld;
use crate::test_protocol::infallible_world;
use crate::traced::Traced;

/// The random streams of a run: the initial network and the targets come from separate streams
/// of one seed, so that two rules run with the same seed start from the same map and see the
/// same targets (a paired comparison).
pub fn rngs(seed: u64) -> (ChaCha8Rng, ChaCha8Rng) {
    let init = ChaCha8Rng::seed_from_u64(seed);
    let mut targets = ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    (init, targets)
}

/// `params` for the run of `seed`: the noise of the remedies (if any) is keyed by the run's seed
/// plus the config's `learning.remedies.seed` (0 by default), so that seeds get independent
/// noise and the same seed the same noise.
pub fn seeded(mut params: LearningParams, seed: u64) -> LearningParams {
    if let Some(r) = &mut params.remedies {
        r.seed = r.seed.wrapping_add(seed);
    }
    params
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

/// A fresh network for `setup` with `params`, drawn from `rng`: its `w` the images of targets
/// of the work space drawn from `rng` as the setup's cameras see them, then its postures and
/// `A` ([`Network::random`]).
pub fn initial_network(
    setup: &Setup,
    params: LearningParams,
    rng: &mut ChaCha8Rng,
) -> Result<Network, visuomotor::VisuomotorError> {
    let nodes = setup.lattice.len();
    let images =
        images_of_targets(&setup.eyes, &setup.config.work_space, nodes, rng).map_err(|e| {
            visuomotor::VisuomotorError::Invalid {
                field: "work_space".into(),
                expected: "a box the cameras see".into(),
                got: format!("{} targets in a row unseen", e.tries),
            }
        })?;
    let init = Init {
        images: &images,
        image_scale: setup.eyes.image_scale(),
        postures: &setup.postures,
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

/// Runs `trials` trials of `net` in `setup`'s world, drawing targets from `targets` (the noise of
/// cameras with retinas of pixels keyed by the run's `seed`), and calls `each` after every
/// trial; a `Break` stops the run after that trial. The world changes as the config says (the
/// tool picked up at its trial, the drift over its trials); a frozen drift run only reaches from
/// the drift's start on. This is the one trial loop: a fresh run ([`train_with`]) and `vmc soak`
/// drive it.
pub fn drive<B>(
    setup: &Setup,
    net: &mut Network,
    (targets, seed): (&mut ChaCha8Rng, u64),
    trials: u64,
    mut each: impl FnMut(Step<'_>) -> ControlFlow<B>,
) -> ControlFlow<B> {
    let d = setup.config.work_space.linear_dimension();
    let mut world = Traced::new(SetupWorld::new(setup, targets, seed));
    let mut rec = TrialRecord::default();
    let mut out = ReachTrace::default();
    for t in 0..trials {
        let u = infallible(world.target(Target::Training));
        let target_seen = if setup.frozen_at(t) {
            paper_reach(net, &mut world, u, &mut out)
        } else {
            let outcome = infallible_world(net.learn(&mut world, u, &mut rec));
            outcome != Err(Skip::TargetUnseen)
        };
        let (error, error_gross) = errors_of(&world, d);
        each(Step {
            t,
            net,
            error,
            error_gross,
            target_seen,
        })?;
    }
    ControlFlow::Continue(())
}

/// The errors after the fine and the gross move of the trial `world` just saw, fractions of
/// `d`: the first move is the gross move, the second the fine move (a probe after it is not the
/// trial's). A trial the cameras could not follow still left the arm somewhere, so its error
/// counts; only an unseen target (no move) has none.
pub(crate) fn errors_of<W: World + GroundTruth>(world: &Traced<W>, d: f64) -> (f64, f64) {
    let moves = world.moves();
    let (Some(x), Some(gross)) = (world.target_position(), moves.first()) else {
        return (f64::NAN, f64::NAN);
    };
    let fine = moves.get(1).unwrap_or(gross);
    let error = |m: &crate::traced::Move| m.position.map_or(f64::NAN, |p| (x - p).length() / d);
    (error(fine), error(gross))
}

/// The paper's reach with learning off (the gross move and eq. (1)'s fine move, kept whatever it
/// gives: [`Corrections::PAPER`]) for a target the cameras see at `u` in `world`, which traces
/// its moves; whether the target was seen (else the arm did not move).
pub(crate) fn paper_reach<W: World + GroundTruth>(
    net: &Network,
    world: &mut Traced<W>,
    u: Option<world::Image>,
    out: &mut ReachTrace,
) -> bool {
    let Some(u) = u else {
        return false;
    };
    infallible_world(net.reach_corrected(world, &u, &Corrections::PAPER, out));
    true
}

/// The answer of a world that cannot fail.
pub(crate) fn infallible<T>(r: Result<T, std::convert::Infallible>) -> T {
    match r {
        Ok(t) => t,
        Err(never) => match never {},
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
    let run = train_with(setup, params, seed, trials, |step, _, _| {
        report_progress(step, trials, progress);
        ControlFlow::<Infallible>::Continue(())
    })?;
    match run {
        ControlFlow::Continue(run) => Ok(run),
    }
}

/// Calls `progress(k)` with the trials done since its last call after every [`PROGRESS_EVERY`]
/// trials of a run of `trials` and after its last: what an observer of [`train_with`] calls to
/// report a run's progress as [`train`] does.
pub fn report_progress(step: &Step<'_>, trials: u64, progress: &(dyn Fn(u64) + Sync)) {
    let done = step.t + 1;
    if done.is_multiple_of(PROGRESS_EVERY) {
        progress(PROGRESS_EVERY);
    } else if done == trials {
        progress(trials % PROGRESS_EVERY);
    }
}

/// A fresh seeded run of `setup` (the initial map from stream 0, the targets from stream 1):
/// `each(step, errors, errors_gross)` after every trial with the per-trial errors so far; a
/// `Break` stops the run there. Every run goes through it ([`train`] with progress, the trainer
/// with what it keeps, the suites with their testers).
pub fn train_with<B>(
    setup: &Setup,
    params: LearningParams,
    seed: u64,
    trials: u64,
    mut each: impl FnMut(&Step<'_>, &[f64], &[f64]) -> ControlFlow<B>,
) -> Result<ControlFlow<B, Run>, visuomotor::VisuomotorError> {
    let (mut init_rng, mut target_rng) = rngs(seed);
    let initial = initial_network(setup, seeded(params, seed), &mut init_rng)?;
    let mut net = initial.clone();
    let mut errors = Vec::with_capacity(trials as usize);
    let mut errors_gross = Vec::with_capacity(trials as usize);
    let flow = drive(setup, &mut net, (&mut target_rng, seed), trials, |step| {
        errors.push(step.error);
        errors_gross.push(step.error_gross);
        each(&step, &errors, &errors_gross)
    });
    Ok(match flow {
        ControlFlow::Break(b) => ControlFlow::Break(b),
        ControlFlow::Continue(()) => ControlFlow::Continue(Run {
            seed,
            errors,
            errors_gross,
            initial,
            trained: net,
        }),
    })
}
