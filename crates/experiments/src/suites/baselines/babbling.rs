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
use runs::test_protocol::{self, CORRECTIONS, Checkpoint, TARGETS, TestCurve};
use world::Eyes;

use super::{GB_STREAM, GbSetup};
use crate::Error;
use crate::study::VariantId;

/// One seed of Goal Babbling on one body.
#[derive(Clone, Debug)]
pub struct GbSeed {
    /// The seed.
    pub seed: u64,
    /// The test curve over the budget; a checkpoint's `trial` is the movements trained.
    pub curve: TestCurve,
    /// The posture path's `J` along the diagonal after training (one correction).
    pub path_j: f64,
    /// The pickup fork's test curve from the pickup on (5-joint arm), in movements.
    pub pickup: Option<TestCurve>,
    /// Prototypes of the trained map.
    pub prototypes: usize,
}

/// Every seed of Goal Babbling on every body, in body then seed order.
#[derive(Clone, Debug)]
pub struct GbResults {
    /// Per body (`new-5dof`, `new-7dof`), its seeds.
    pub bodies: Vec<(VariantId, Vec<GbSeed>)>,
}

/// Runs Goal Babbling on every body and seed `0 .. n`, in parallel; results in seed order.
/// `progress(k)` is told the movements of each seed as it ends.
pub fn run(gb: &GbSetup, n: u64, progress: &(dyn Fn(u64) + Sync)) -> Result<GbResults, Error> {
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

/// The learner tested on the held-out targets with `arm`, after `movements` movements.
fn test(
    learner: &Learner,
    arm: &kinematics::Arm,
    setup: &Setup,
    targets: &[glam::DVec3],
    movements: u64,
) -> Result<Checkpoint, goal_babbling::GoalBabblingError> {
    let mut errors: Vec<Vec<f64>> = (0..=CORRECTIONS)
        .map(|_| Vec::with_capacity(targets.len()))
        .collect();
    let mut unseen = 0;
    for &x in targets {
        let Some(goal) = setup.eyes.see(x) else {
            unseen += 1;
            continue;
        };
        let r = learner.reach_iterated(arm, &setup.eyes, goal, CORRECTIONS)?;
        for (k, e) in errors.iter_mut().enumerate() {
            e.push(arm.end_effector(&r.postures[r.kept_within(k)]).distance(x));
        }
    }
    Ok(test_protocol::checkpoint(movements, &errors, unseen))
}

/// `J` of the learner's postures along the work space's diagonal, with one correction.
fn path_j(learner: &Learner, setup: &Setup) -> Result<f64, goal_babbling::GoalBabblingError> {
    let targets = setup.config.work_space.diagonal(PATH_POINTS);
    let n = setup.arm.joint_count();
    let mut postures = Vec::new();
    for &x in &targets {
        postures.push(match setup.eyes.see(x) {
            Some(goal) => learner
                .reach_corrected(&setup.arm, &setup.eyes, goal, true)?
                .final_posture()
                .to_vec(),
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

fn run_seed(gb: &GbSetup, body: usize, seed: u64) -> Result<GbSeed, Error> {
    let (id, setup) = &gb.bodies[body];
    let context = || format!("Goal Babbling, {id}: seed {seed}");
    let wrap = |source| Error::GoalBabbling {
        context: context(),
        source,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(GB_STREAM);
    let targets = test_protocol::targets(&setup.config.work_space, TARGETS);
    let (arm, eyes, ws) = (&setup.arm, &setup.eyes, &setup.config.work_space);
    let mut learner = Learner::new(gb.params_for(setup), arm, eyes, &mut rng).map_err(wrap)?;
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
        learner
            .babble(arm, eyes, ws, m - done, &mut rng)
            .map_err(wrap)?;
        done = m;
        if with_tool && m == gb.pickup_at {
            fork = Some((learner.clone(), rng.clone()));
        }
        if regular.contains(&m) {
            let c = test(&learner, arm, setup, &targets, m).map_err(wrap)?;
            curve.checkpoints.push(c);
        }
    }
    let path_j = path_j(&learner, setup).map_err(wrap)?;
    let pickup = match fork {
        None => None,
        Some((mut tooled, mut rng)) => {
            let mut c = TestCurve::default();
            // The baseline: the map at the pickup, with the arm it learnt.
            c.checkpoints
                .push(test(&tooled, arm, setup, &targets, gb.pickup_at).map_err(wrap)?);
            let tool = &gb.tool_arm;
            let mut done = gb.pickup_at;
            for m in gb.tool_checkpoints() {
                tooled
                    .babble(tool, eyes, ws, m - done, &mut rng)
                    .map_err(wrap)?;
                done = m;
                c.checkpoints
                    .push(test(&tooled, tool, setup, &targets, m).map_err(wrap)?);
            }
            Some(c)
        }
    };
    Ok(GbSeed {
        seed,
        curve,
        path_j,
        pickup,
        prototypes: learner.map().len(),
    })
}
