//! Goal Babbling's runs for the baselines suite: one learner per body and seed, trained for the
//! SOM's budget in arm movements and tested at the SOM's checkpoints (in movements) on the test
//! protocol's held-out targets, with `k = 0..3` corrections through its own slope; on the 5-joint
//! arm a fork picks up the tool.

use goal_babbling::Learner;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use runs::config::Setup;
use runs::measure::{PATH_POINTS, PosturePath};
use runs::test_protocol::{self, CORRECTIONS, Checkpoint, TARGETS, TestCurve, infallible_world};
use simulated_world::{Eyes, SimWorld};
use world::{Corrections, ReachTrace};

use super::{GB_STREAM, GbRuns};
use crate::Error;
use crate::study::VariantId;

/// One seed of Goal Babbling on one body.
#[derive(Clone, Debug)]
pub(crate) struct GbSeed {
    /// The seed.
    pub seed: u64,
    /// The test curve over the budget; a checkpoint's `trial` is the movements trained.
    pub curve: TestCurve,
    /// The posture path's `J` along the diagonal after training (one correction).
    pub path_j: f64,
    /// The pickup fork's test curve from the pickup on (5-joint arm), in movements.
    pub pickup: Option<TestCurve>,
}

/// Every seed of Goal Babbling on every body, in body then seed order.
#[derive(Clone, Debug)]
pub(crate) struct GbResults {
    /// Per body (`new-5dof`, `new-7dof`), its seeds.
    pub bodies: Vec<(VariantId, Vec<GbSeed>)>,
}

/// Runs Goal Babbling on every body and seed `0 .. n`, in parallel; results in seed order.
/// `progress(k)` is told the movements of each seed as it ends.
pub(crate) fn run(
    gb: &GbRuns,
    n: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<GbResults, Error> {
    let jobs: Vec<(usize, u64)> = (0..gb.bodies.len())
        .flat_map(|b| (0..n).map(move |s| (b, s)))
        .collect();
    let mut seeds: Vec<GbSeed> = jobs
        .par_iter()
        .map(|&(b, s)| {
            let seed = run_seed(gb, b, s);
            progress(gb.budget);
            seed
        })
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .rev()
        .collect();
    Ok(GbResults {
        bodies: gb
            .bodies
            .iter()
            .map(|(id, _)| {
                let take: Vec<GbSeed> = (0..n).filter_map(|_| seeds.pop()).collect();
                (id.clone(), take)
            })
            .collect(),
    })
}

/// The world Goal Babbling learns in: the setup's arm and cameras (or `arm` instead), its
/// training targets from the run's target stream of `seed` (the SOM's targets, a paired
/// comparison).
type GbWorld = SimWorld<kinematics::Arm, stereo_vision::StereoPair>;

/// The learner tested on the world's held-out targets, after `movements` movements.
fn test(learner: &Learner, world: &mut GbWorld, movements: u64) -> Result<Checkpoint, Error> {
    Ok(infallible_world(test_protocol::test(
        learner,
        world,
        TARGETS,
        CORRECTIONS,
        movements,
    )))
}

/// `J` of the learner's postures along the work space's diagonal, with one correction.
fn path_j(learner: &Learner, setup: &Setup, world: &mut GbWorld) -> Result<f64, Error> {
    let targets = setup.config.work_space.diagonal(PATH_POINTS);
    let n = setup.arm.joint_count();
    let mut postures = Vec::new();
    let mut out = ReachTrace::default();
    for &x in &targets {
        postures.push(match setup.eyes.see(x) {
            Some(goal) => {
                infallible_gb(learner.reach_corrected(world, &goal, &Corrections::PAPER, &mut out));
                out.final_posture().to_vec()
            }
            None => vec![f64::NAN; n],
        });
    }
    Ok(PosturePath {
        errors: vec![f64::NAN; postures.len()],
        targets,
        postures,
    }
    .total_variation())
}

/// The answer of Goal Babbling in the simulated world, where only the learner itself can fail.
fn infallible_gb(r: Result<(), goal_babbling::GoalBabblingError>) {
    if let Err(e) = r {
        unreachable!("a reach of a learner of the world's joint count: {e}")
    }
}

fn run_seed(gb: &GbRuns, body: usize, seed: u64) -> Result<GbSeed, Error> {
    let (id, setup) = &gb.bodies[body];
    let context = || format!("Goal Babbling, {id}: seed {seed}");
    let wrap = |source| Error::GoalBabbling {
        context: context(),
        source,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(GB_STREAM);
    let (_, targets) = runs::training::rngs(seed);
    let ws = setup.config.work_space;
    let mut world = SimWorld::new(setup.arm.clone(), setup.eyes.clone(), ws, targets);
    let mut learner = Learner::new(gb.params_for(setup), &mut world, rng).map_err(wrap)?;
    let with_tool = body == 0;
    let regular = gb.checkpoints();
    let mut stops = regular.clone();
    if with_tool {
        stops.push(gb.pickup_at.min(gb.budget));
        stops.sort_unstable();
        stops.dedup();
    }
    let mut curve = TestCurve::default();
    let mut fork = None;
    let mut done = 0;
    for &m in &stops {
        learner.babble(&mut world, m - done).map_err(wrap)?;
        done = m;
        if with_tool && m == gb.pickup_at {
            fork = Some((learner.clone(), world.clone()));
        }
        if regular.contains(&m) {
            curve.checkpoints.push(test(&learner, &mut world, m)?);
        }
    }
    let path_j = path_j(&learner, setup, &mut world)?;
    let pickup = match fork {
        None => None,
        Some((mut tooled, mut world)) => {
            let mut c = TestCurve::default();
            // The baseline: the map at the pickup, with the arm it learnt.
            c.checkpoints.push(test(&tooled, &mut world, gb.pickup_at)?);
            world.set_body(gb.tool_arm.clone());
            let mut done = gb.pickup_at;
            for m in gb.tool_checkpoints() {
                tooled.babble(&mut world, m - done).map_err(wrap)?;
                done = m;
                c.checkpoints.push(test(&tooled, &mut world, m)?);
            }
            Some(c)
        }
    };
    Ok(GbSeed {
        seed,
        curve,
        path_j,
        pickup,
    })
}
