//! The baselines suite: the paper's controller against Online Goal Babbling (Rolf,
//! Steil & Gienger 2010, 2011; crate `goal-babbling`) on the same arm, cameras, work space and
//! seeds (the run's reported seeds `0 .. N`), on the 5-joint arm and on the ablation suite's
//! 7-joint arm. No claims: a table, a figure (`fig8_baselines.svg`) and `baselines.csv`.
//!
//! The four learners, per body:
//! - **paper's rule**: the study's `new-5dof` / `new-7dof` results (and `new-5dof-tool` for the
//!   pickup), reused, not rerun;
//! - **robust recipe**: the same variants' robust-recipe results;
//! - **Goal Babbling**: the learner's reach `g(x*)` alone;
//! - **Goal Babbling + correction**: the same learner's reach plus one visual-feedback fine move.
//!
//! **Arm movements.** One SOM trial moves the arm twice (gross and fine; three with a probe, which
//! the robust recipe does not use: [`som_movements`] counts them where a recipe has one). One
//! Goal Babbling babbling step is one movement. Goal Babbling gets the SOM's training budget in
//! movements: `2 x trials` of `redundant-5dof.toml` (20 000).
//!
//! **How Goal Babbling's error is measured.** A SOM trial is learning and test at once: its error
//! is that of the trial's own reach. Goal Babbling learns from noisy exploratory movements, whose
//! outcomes are not reaches, so its error is measured apart: every [`CHECKPOINT_EVERY`] = 200
//! training movements (the SOM's 100-trial error window), the mean of `|x - target| / D` over
//! [`TEST_TARGETS`] fixed test targets drawn uniformly from the work space (per seed, its own
//! stream), reached with learning off, without and with the correction, by the same learner.
//! The test reaches (1 movement each, 2 with the correction) are not learned from and are not
//! counted as training movements; the x axis is training movements. The SOM's error at a trial
//! is the spec's window (the mean of 100 trials, i.e. 200 movements, each on a fresh random
//! target), the Goal Babbling error the mean over 100 targets at one instant: both are means of
//! the reach error over targets drawn uniformly from the same box.
//!
//! **Random streams** (ChaCha8 keyed by the seed): the SOM uses streams 0 and 1
//! ([`runs::training::rngs`]); Goal Babbling's learner (initial noise, goals, returns home) uses
//! stream [`GB_STREAM`], its test targets stream [`TEST_STREAM`]. Runs are parallel over seeds
//! and collected in seed order: the same bytes on any number of threads.
//!
//! **The tool pickup** (5-joint arm): the SOM's `new-5dof-tool` (last link +5% at trial 7000).
//! Goal Babbling's run is forked at movement `2 x 7000` = 14 000: the fork continues with the
//! lengthened arm to the end of the budget, measured every [`DENSE_EVERY`] = 20 movements for
//! the first [`DENSE_FOR`] = 1000 movements with the tool, then every 200. The jump and the recovery are those of
//! [`runs::measure::pickup`] with its windows doubled into movements (a baseline of 1000
//! movements before, the jump over the first 40 after, recovered when the mean over 200
//! movements is within 1.2 x the baseline).
//!
//! **The 7-joint body**: Goal Babbling needs a home posture of 7 angles; ours,
//! [`home_for`]: the 5-joint home's yaw and shoulder, and its total bend spread evenly over the
//! six pitch joints after the shoulder.

mod config;

use std::fmt::Write;
use std::path::Path;

use glam::DVec3;
use goal_babbling::{GoalBabblingParams, Learner};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use visuomotor::{LearningParams, Remedies, Rule};
use world::Eyes;

use super::redundancy::{FIVE_JOINT_CONFIG, NEW_5DOF};
use super::tool_pickup::{self, NEW_TOOL};
use super::{Context, Parts, Suite};
use super::{Figure, ablations, load};
use crate::Error;
use crate::study::{Results, SeedResult, Variant, VariantId, VariantResult};
use figures::{Band, CurvePanel};
use runs::config::Setup;
use runs::files::write_atomic;
use runs::format::{band_of, pct, trials as count};
use runs::measure::{self, PATH_POINTS, PosturePath, mean_over, pickup_windows};
use runs::stats::Spread;

/// The suite's name in output files.
pub const NAME: &str = "baselines";
/// Goal Babbling's parameters.
pub const GB_CONFIG: &str = "goal-babbling-5dof.toml";
/// The second body: the ablation suite's 7-joint arm.
pub const SEVEN: VariantId = VariantId::fixed("new-7dof");
/// Arm movements of one SOM trial without a probe: gross and fine.
pub const MOVEMENTS_PER_TRIAL: u64 = 2;
/// Goal Babbling's test error is measured every this many training movements (and at the end
/// of the budget): 200, the movements of the SOM's error window (100 trials). A fixed interval,
/// so that short test runs measure less.
pub const CHECKPOINT_EVERY: u64 = 200;
/// After the pickup, the test error is measured every this many movements ...
pub const DENSE_EVERY: u64 = 20;
/// ... for this many movements (the SOM's 500-trial peak window).
pub const DENSE_FOR: u64 = 1000;
/// Goal Babbling's fixed test targets per seed.
pub const TEST_TARGETS: usize = 100;
/// Goal Babbling's learner's random stream.
pub const GB_STREAM: u64 = 10;
/// Goal Babbling's test targets' random stream.
pub const TEST_STREAM: u64 = 11;
/// The error levels of "movements to": 5% and 1% of D.
pub const LEVELS: [f64; 2] = [0.05, 0.01];
/// Draws of unseen test targets allowed in a row.
const MAX_DRAWS: usize = 1000;

/// The learners compared, in table order.
pub const LEARNERS: [&str; 4] = [
    "paper's rule",
    "robust recipe",
    "Goal Babbling",
    "Goal Babbling + correction",
];

/// The suite's variants: those whose results it reads (their owners run them once).
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    let tool = load(configs, tool_pickup::CONFIG)?;
    let mut new5 = Variant::with_rule(NAME, NEW_5DOF, &five, Rule::New);
    new5.posture_paths = true;
    let mut seven = ablations::body_variants(&five)?
        .into_iter()
        .find(|v| v.id == SEVEN)
        .expect("the ablation suite has a 7-joint body");
    seven.suites = vec![NAME];
    seven.posture_paths = true;
    Ok(vec![
        new5,
        seven,
        Variant::with_rule(NAME, NEW_TOOL, &tool, Rule::New),
    ])
}

/// The variants the suite reads.
pub fn needs() -> Vec<VariantId> {
    vec![NEW_5DOF, SEVEN, NEW_TOOL]
}

/// A home posture for `joints` joints from the 5-joint one (ours): the same yaw and shoulder,
/// the same total bend spread evenly over the remaining pitch joints.
pub fn home_for(five: &[f64], joints: usize) -> Vec<f64> {
    if joints == five.len() || joints < 3 || five.len() < 3 {
        return five.to_vec();
    }
    let bend: f64 = five[2..].iter().sum::<f64>() / (joints - 2) as f64;
    let mut q = five[..2].to_vec();
    q.resize(joints, bend);
    q
}

/// Everything Goal Babbling's runs need, read and checked before any run.
#[derive(Clone, Debug)]
pub struct GbSetup {
    /// The 5-joint parameters (`goal-babbling-5dof.toml`).
    pub params: GoalBabblingParams,
    /// The bodies: the 5-joint setup and the 7-joint one, with their names.
    pub bodies: Vec<(VariantId, Setup)>,
    /// The training budget in movements: `2 x trials` of `redundant-5dof.toml`.
    pub budget: u64,
    /// The movement the tool is picked up at: `2 x tool.at_trial`.
    pub pickup_at: u64,
    /// The lengthened arm.
    pub tool_arm: kinematics::Arm,
    /// The trial the robust recipe's exploration noise stops at, if it has one (for the report).
    pub robust_exploration_until: Option<u64>,
}

impl GbSetup {
    /// Reads `goal-babbling-5dof.toml`, `redundant-5dof.toml` and `tool-pickup.toml`; `robust`
    /// are the robust recipe's remedies, if it runs (for the report).
    pub fn load(configs: &Path, robust: Option<&Remedies>) -> Result<Self, Error> {
        let params = config::load(&configs.join(GB_CONFIG))?;
        let five = load(configs, FIVE_JOINT_CONFIG)?;
        let tool = load(configs, tool_pickup::CONFIG)?;
        let at = tool
            .config
            .tool
            .ok_or(Error::MissingTable {
                file: tool_pickup::CONFIG.into(),
                table: "tool",
            })?
            .at_trial;
        let seven = ablations::body_variants(&five)?
            .into_iter()
            .find(|v| v.id == SEVEN)
            .expect("the ablation suite has a 7-joint body")
            .setup;
        Ok(Self {
            params,
            budget: MOVEMENTS_PER_TRIAL * five.config.trials,
            pickup_at: MOVEMENTS_PER_TRIAL * at,
            tool_arm: tool.arm_at(at),
            robust_exploration_until: robust.and_then(|r| r.exploration).map(|e| e.until),
            bodies: vec![(NEW_5DOF, five), (SEVEN, seven)],
        })
    }

    /// The parameters for a body: the 5-joint ones with [`home_for`] its joint count.
    pub fn params_for(&self, setup: &Setup) -> GoalBabblingParams {
        let mut p = self.params.clone();
        p.q_home = home_for(&p.q_home, setup.arm.joint_count());
        p
    }

    /// The regular checkpoints: every [`CHECKPOINT_EVERY`] movements from 0, and the budget.
    pub fn checkpoints(&self) -> Vec<u64> {
        let mut c: Vec<u64> = (0..=self.budget)
            .step_by(CHECKPOINT_EVERY as usize)
            .chain([self.budget])
            .collect();
        c.dedup();
        c
    }

    /// The tool run's checkpoints from the pickup on: the regular ones and, for the first
    /// [`DENSE_FOR`] movements, every [`DENSE_EVERY`].
    pub fn tool_checkpoints(&self) -> Vec<u64> {
        let dense_end = (self.pickup_at + DENSE_FOR).min(self.budget + 1);
        let mut c: Vec<u64> = self
            .checkpoints()
            .into_iter()
            .filter(|&m| m >= self.pickup_at)
            .chain((self.pickup_at..dense_end).step_by(DENSE_EVERY as usize))
            .collect();
        c.sort_unstable();
        c.dedup();
        c
    }
}

/// Goal Babbling's test error at checkpoints: training movements, mean error without and with
/// the correction (fractions of D).
#[derive(Clone, Debug, Default)]
pub struct GbCurve {
    /// Training movements done.
    pub movements: Vec<u64>,
    /// Mean test error of the reach `g(x*)`.
    pub gross: Vec<f64>,
    /// Mean test error after the fine move.
    pub corrected: Vec<f64>,
}

/// One seed of Goal Babbling on one body.
#[derive(Clone, Debug)]
pub struct GbSeed {
    /// The seed.
    pub seed: u64,
    /// The test error over the budget.
    pub curve: GbCurve,
    /// The posture path's `J` along the diagonal: reach alone, with the correction.
    pub path_j: (f64, f64),
    /// The pickup run's curve (5-joint arm): the run's up to the pickup, then the fork's.
    pub pickup: Option<GbCurve>,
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

/// Test targets: `TEST_TARGETS` points of the work space the eyes see, with their retina goals.
fn test_targets(setup: &Setup, rng: &mut ChaCha8Rng) -> Vec<(DVec3, [f64; 4])> {
    let mut out = Vec::with_capacity(TEST_TARGETS);
    let mut misses = 0;
    while out.len() < TEST_TARGETS && misses < MAX_DRAWS {
        let x = setup.config.work_space.sample(rng);
        match setup.eyes.see(x) {
            Some(goal) => out.push((x, goal)),
            None => misses += 1,
        }
    }
    out
}

/// The learner's mean test error with `arm`: reach alone, and with the correction.
fn test_error(
    learner: &Learner,
    arm: &kinematics::Arm,
    setup: &Setup,
    targets: &[(DVec3, [f64; 4])],
) -> Result<(f64, f64), goal_babbling::GoalBabblingError> {
    let d = setup.config.work_space.linear_dimension();
    let (mut gross, mut fine) = (0.0, 0.0);
    for (x, goal) in targets {
        let r = learner.reach_corrected(arm, &setup.eyes, *goal, true)?;
        gross += (arm.end_effector(&r.gross) - *x).length() / d;
        fine += (arm.end_effector(r.final_posture()) - *x).length() / d;
    }
    let k = targets.len().max(1) as f64;
    Ok((gross / k, fine / k))
}

/// `J` of the learner's postures along the work space's diagonal: reach alone, corrected.
fn path_j(
    learner: &Learner,
    setup: &Setup,
) -> Result<(f64, f64), goal_babbling::GoalBabblingError> {
    let targets = setup.config.work_space.diagonal(PATH_POINTS);
    let n = setup.arm.joint_count();
    let (mut gross, mut fine) = (Vec::new(), Vec::new());
    for &x in &targets {
        match setup.eyes.see(x) {
            Some(goal) => {
                let r = learner.reach_corrected(&setup.arm, &setup.eyes, goal, true)?;
                fine.push(r.final_posture().to_vec());
                gross.push(r.gross);
            }
            None => {
                gross.push(vec![f64::NAN; n]);
                fine.push(vec![f64::NAN; n]);
            }
        }
    }
    let j = |postures: Vec<Vec<f64>>| {
        PosturePath {
            targets: targets.clone(),
            errors: vec![f64::NAN; postures.len()],
            postures,
        }
        .total_variation()
    };
    Ok((j(gross), j(fine)))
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
    let mut test_rng = ChaCha8Rng::seed_from_u64(seed);
    test_rng.set_stream(TEST_STREAM);
    let targets = test_targets(setup, &mut test_rng);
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
    let mut curve = GbCurve::default();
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
            let (g, f) = test_error(&learner, arm, setup, &targets).map_err(wrap)?;
            curve.movements.push(m);
            curve.gross.push(g);
            curve.corrected.push(f);
        }
    }
    let path = path_j(&learner, setup).map_err(wrap)?;
    let pickup = match fork {
        None => None,
        Some((mut tooled, mut rng)) => {
            let arm = &gb.tool_arm;
            let mut c = GbCurve::default();
            for k in 0..curve.movements.len() {
                if curve.movements[k] < gb.pickup_at {
                    c.movements.push(curve.movements[k]);
                    c.gross.push(curve.gross[k]);
                    c.corrected.push(curve.corrected[k]);
                }
            }
            let mut done = gb.pickup_at;
            for m in gb.tool_checkpoints() {
                tooled
                    .babble(arm, eyes, ws, m - done, &mut rng)
                    .map_err(wrap)?;
                done = m;
                let (g, f) = test_error(&tooled, arm, setup, &targets).map_err(wrap)?;
                c.movements.push(m);
                c.gross.push(g);
                c.corrected.push(f);
            }
            Some(c)
        }
    };
    Ok(GbSeed {
        seed,
        curve,
        path_j: path,
        pickup,
        prototypes: learner.map().len(),
    })
}

/// Arm movements a SOM run has made before trial `t`: 2 a trial, plus one a probed trial.
pub fn som_movements(params: &LearningParams, t: u64) -> u64 {
    let probes = params
        .remedies
        .as_ref()
        .and_then(|r| r.probe)
        .map_or(0, |p| {
            let until = p.until.unwrap_or(u64::MAX).min(t);
            until.saturating_sub(p.from)
        });
    MOVEMENTS_PER_TRIAL * t + probes
}

/// The tool-pickup measures of one seed, in movements: jump / baseline and the recovery.
#[derive(Clone, Copy, Debug)]
pub struct PickupMeasure {
    /// Mean error over the baseline window.
    pub baseline: f64,
    /// Mean error over the jump window.
    pub jump: f64,
    /// Movements from the pickup until recovered (infinite if never).
    pub recovery: f64,
}

/// One seed's measures for one learner.
#[derive(Clone, Copy, Debug)]
pub struct Measures {
    /// Training movements to 5% and to 1% of D (infinite if never).
    pub to: [f64; 2],
    /// The final error.
    pub final_error: f64,
    /// The posture path's `J` along the diagonal.
    pub path_j: f64,
    /// The pickup, on the 5-joint arm.
    pub pickup: Option<PickupMeasure>,
}

/// A learner's learning curve: x (training movements), and per seed the error at each x.
#[derive(Clone, Debug)]
pub struct Curve {
    /// Training movements.
    pub movements: Vec<f64>,
    /// Trials (SOM) or babbling steps (Goal Babbling) at each x.
    pub steps: Vec<f64>,
    /// Per seed, the error at each x.
    pub per_seed: Vec<Vec<f64>>,
}

impl Curve {
    fn band(&self, label: &str) -> Band {
        let spreads: Vec<Spread> = (0..self.movements.len())
            .map(|k| Spread::of(&self.per_seed.iter().map(|s| s[k]).collect::<Vec<_>>()))
            .collect();
        Band {
            label: label.into(),
            trials: self.movements.clone(),
            median: spreads.iter().map(|s| s.median).collect(),
            p10: spreads.iter().map(|s| s.p10).collect(),
            p90: spreads.iter().map(|s| s.p90).collect(),
        }
    }
}

/// One learner on one body.
#[derive(Clone, Debug)]
pub struct Row {
    /// The body (`new-5dof`, `new-7dof`).
    pub body: VariantId,
    /// One of [`LEARNERS`].
    pub learner: &'static str,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Per seed.
    pub measures: Vec<Measures>,
    /// The learning curve.
    pub curve: Curve,
    /// The learning curve through the pickup (5-joint arm).
    pub pickup_curve: Option<Curve>,
}

/// The SOM's curve: the spec's window error every 50 trials, at its movement count.
fn som_curve(r: &VariantResult) -> Curve {
    let trials = r.variant.setup.config.trials as usize;
    let ts: Vec<usize> = (0..trials).step_by(50).chain([trials - 1]).collect();
    Curve {
        movements: ts
            .iter()
            .map(|&t| som_movements(&r.variant.params, t as u64) as f64)
            .collect(),
        steps: ts.iter().map(|&t| t as f64).collect(),
        per_seed: r
            .seeds
            .iter()
            .map(|s| {
                ts.iter()
                    .map(|&t| measure::error_at(&s.errors, t))
                    .collect()
            })
            .collect(),
    }
}

fn som_pickup(s: &SeedResult, params: &LearningParams, at: usize) -> PickupMeasure {
    let p = measure::pickup(&s.errors, at);
    let recovery = if p.recovery.is_finite() {
        let r = p.recovery as u64;
        (som_movements(params, at as u64 + r) - som_movements(params, at as u64)) as f64
    } else {
        f64::INFINITY
    };
    PickupMeasure {
        baseline: p.baseline,
        jump: p.jump,
        recovery,
    }
}

fn som_row(learner: &'static str, body: &VariantResult, tool: Option<&VariantResult>) -> Row {
    let params = &body.variant.params;
    let at = tool.map(|t| {
        t.variant
            .setup
            .config
            .tool
            .expect("the tool-pickup suite checks its [tool]")
            .at_trial as usize
    });
    let measures = body
        .seeds
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let to = LEVELS.map(|l| {
                measure::trials_to(&s.errors, l)
                    .map_or(f64::INFINITY, |t| som_movements(params, t as u64) as f64)
            });
            Measures {
                to,
                final_error: measure::final_error(&s.errors),
                path_j: s
                    .paths
                    .as_ref()
                    .map_or(f64::NAN, |p| p.trained.total_variation()),
                pickup: tool
                    .zip(at)
                    .map(|(t, at)| som_pickup(&t.seeds[k], &t.variant.params, at)),
            }
        })
        .collect();
    Row {
        body: body.variant.id.clone(),
        learner,
        seeds: body.seeds.iter().map(|s| s.seed).collect(),
        measures,
        curve: som_curve(body),
        pickup_curve: tool.map(som_curve),
    }
}

/// Goal Babbling's pickup measures on a pickup curve (windows of [`measure::pickup`] in
/// movements).
fn gb_pickup(movements: &[u64], errors: &[f64], at: u64) -> PickupMeasure {
    use pickup_windows::{BASELINE, JUMP, RECOVERED, RECOVERY};
    let m = MOVEMENTS_PER_TRIAL;
    let over = |lo: u64, hi: u64| {
        let xs: Vec<f64> = movements
            .iter()
            .zip(errors)
            .filter(|(x, _)| (lo..hi).contains(*x))
            .map(|(_, e)| *e)
            .collect();
        mean_over(&xs, 0, xs.len())
    };
    let baseline = over(at.saturating_sub(m * BASELINE as u64), at);
    let jump = over(at, at + m * JUMP as u64);
    let last = *movements.last().unwrap_or(&0);
    let recovery = movements
        .iter()
        .filter(|&&x| x >= at && x + m * RECOVERY as u64 <= last + 1)
        .find(|&&x| over(x, x + m * RECOVERY as u64) <= RECOVERED * baseline)
        .map_or(f64::INFINITY, |&x| (x - at) as f64);
    PickupMeasure {
        baseline,
        jump,
        recovery,
    }
}

fn gb_rows(gb: &GbSetup, body: &VariantId, seeds: &[GbSeed]) -> [Row; 2] {
    let side = |corrected: bool| -> Row {
        let pick = |c: &GbCurve| -> Vec<f64> {
            if corrected {
                c.corrected.clone()
            } else {
                c.gross.clone()
            }
        };
        let curve_of = |cs: Vec<&GbCurve>| -> Curve {
            let movements: Vec<f64> = cs.first().map_or(Vec::new(), |c| {
                c.movements.iter().map(|&m| m as f64).collect()
            });
            Curve {
                steps: movements.clone(),
                movements,
                per_seed: cs.iter().map(|c| pick(c)).collect(),
            }
        };
        let measures = seeds
            .iter()
            .map(|s| {
                let e = pick(&s.curve);
                let to = LEVELS.map(|l| {
                    s.curve
                        .movements
                        .iter()
                        .zip(&e)
                        .find(|(_, x)| **x <= l)
                        .map_or(f64::INFINITY, |(m, _)| *m as f64)
                });
                Measures {
                    to,
                    final_error: e.last().copied().unwrap_or(f64::NAN),
                    path_j: if corrected { s.path_j.1 } else { s.path_j.0 },
                    pickup: s
                        .pickup
                        .as_ref()
                        .map(|p| gb_pickup(&p.movements, &pick(p), gb.pickup_at)),
                }
            })
            .collect();
        let pickups: Option<Vec<&GbCurve>> = seeds.iter().map(|s| s.pickup.as_ref()).collect();
        Row {
            body: body.clone(),
            learner: LEARNERS[if corrected { 3 } else { 2 }],
            seeds: seeds.iter().map(|s| s.seed).collect(),
            measures,
            curve: curve_of(seeds.iter().map(|s| &s.curve).collect()),
            pickup_curve: pickups.filter(|p| !p.is_empty()).map(curve_of),
        }
    };
    [side(false), side(true)]
}

/// The suite's rows: per body, the four learners.
pub fn rows(
    gb: &GbSetup,
    gb_results: &GbResults,
    paper: &Results,
    robust: &Results,
) -> Result<Vec<Row>, Error> {
    let mut rows = Vec::new();
    for (id, seeds) in &gb_results.bodies {
        let tool = |r: &Results| -> Result<Option<VariantResult>, Error> {
            if *id == NEW_5DOF {
                Ok(Some(r.get(&NEW_TOOL)?.clone()))
            } else {
                Ok(None)
            }
        };
        let (tp, tr) = (tool(paper)?, tool(robust)?);
        rows.push(som_row(LEARNERS[0], paper.get(id)?, tp.as_ref()));
        rows.push(som_row(LEARNERS[1], robust.get(id)?, tr.as_ref()));
        rows.extend(gb_rows(gb, id, seeds));
    }
    Ok(rows)
}

/// `fig8_baselines.svg`: error vs training arm movements on both bodies and through the pickup.
pub fn figure(gb: &GbSetup, rows: &[Row]) -> Result<Figure, Error> {
    const FILE: &str = "fig8_baselines.svg";
    let mut panels: Vec<CurvePanel> = gb
        .bodies
        .iter()
        .map(|(id, _)| CurvePanel {
            title: format!("{id}: the SOM vs Goal Babbling"),
            bands: rows
                .iter()
                .filter(|r| r.body == *id)
                .map(|r| r.curve.band(r.learner))
                .collect(),
            markers: Vec::new(),
        })
        .collect();
    panels.push(CurvePanel {
        title: format!("{NEW_5DOF}: tool pickup"),
        bands: rows
            .iter()
            .filter_map(|r| r.pickup_curve.as_ref().map(|c| c.band(r.learner)))
            .collect(),
        markers: vec![(gb.pickup_at as f64, "tool pickup".into())],
    });
    Ok(Figure {
        file: FILE,
        caption: format!(
            "Fig. 8: the paper's controller vs Goal Babbling, error vs training arm movements \
             (a SOM trial is 2, a babbling step 1), median and 10-90% band over seeds: the \
             5-joint arm, the 7-joint arm, and the tool pickup at movement {} (the SOM's \
             trial {}). The SOM's error is its trials' own (100-trial windows), Goal Babbling's \
             the mean over {TEST_TARGETS} fixed test targets.",
            gb.pickup_at,
            gb.pickup_at / MOVEMENTS_PER_TRIAL
        ),
        svg: figures::learning_curves_against(&panels, "arm movement")
            .map_err(|source| Error::Figure { file: FILE, source })?,
    })
}

/// A seed's jump / baseline of the pickup.
fn jump_ratio(p: &PickupMeasure) -> f64 {
    p.jump / p.baseline
}

fn spread_of(r: &Row, f: impl Fn(&Measures) -> Option<f64>) -> Option<Spread> {
    let xs: Vec<f64> = r.measures.iter().filter_map(f).collect();
    (!xs.is_empty()).then(|| Spread::of(&xs))
}

/// The learner of `rows` with the lowest median of `f`, and the medians of all, in words.
fn lowest(
    rows: &[&Row],
    f: &dyn Fn(&Measures) -> Option<f64>,
    show: &dyn Fn(f64) -> String,
) -> String {
    let medians: Vec<(&str, f64)> = rows
        .iter()
        .filter_map(|r| spread_of(r, f).map(|s| (r.learner, s.median)))
        .collect();
    let best = medians
        .iter()
        .filter(|(_, m)| !m.is_nan())
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let all: Vec<String> = medians
        .iter()
        .map(|(l, m)| format!("{l} {}", show(*m)))
        .collect();
    match best {
        Some((l, _)) => format!("**{l}** (medians: {})", all.join(", ")),
        None => format!("none measurable (medians: {})", all.join(", ")),
    }
}

/// The suite's section of `report.md`.
pub fn report(gb: &GbSetup, rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Baselines: the paper's controller vs Goal Babbling\n");
    let _ = writeln!(
        s,
        "The same arm, cameras, work space and seeds; Goal Babbling (`configs/{GB_CONFIG}`, \
         crate `goal-babbling`) gets the SOM's budget of {} training arm movements ({} trials \
         of 2 movements: gross and fine). Goal Babbling's error is the mean `|x - target| / D` \
         over {TEST_TARGETS} fixed test targets per seed, measured every {} movements with \
         learning off (test reaches are not counted as training movements), without and with \
         one visual-feedback correction by the same learner; the SOM's is its own trials' \
         (the spec's 100-trial window). Movements to a level: the first checkpoint (SOM: every \
         trial's window; Goal Babbling: every {} movements) at or below it. Final error: the \
         SOM's last 100 trials, Goal Babbling's last checkpoint. J: C6's posture-path measure \
         along the work space's diagonal ({PATH_POINTS} targets) after training. Pickup (5-joint \
         arm, +5% on the last link at movement {}): the mean error over the first {} movements \
         with the tool / over the {} before, and the movements until the {}-movement mean is \
         within {} x that baseline. The 7-joint arm's Goal Babbling home posture is ours \
         (`{:?}` rad: the 5-joint home's yaw and shoulder, its bend spread over six joints). \
         Median [10%, 90%] over seeds; `never`: not within the run.\n",
        gb.budget,
        gb.budget / MOVEMENTS_PER_TRIAL,
        CHECKPOINT_EVERY,
        CHECKPOINT_EVERY,
        gb.pickup_at,
        MOVEMENTS_PER_TRIAL as usize * pickup_windows::JUMP,
        MOVEMENTS_PER_TRIAL as usize * pickup_windows::BASELINE,
        MOVEMENTS_PER_TRIAL as usize * pickup_windows::RECOVERY,
        pickup_windows::RECOVERED,
        home_for(&gb.params.q_home, 7)
            .iter()
            .map(|x| (x * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>(),
    );
    let _ = writeln!(
        s,
        "| body | learner | seeds | movements to 5% | movements to 1% | final error | J (rad) | pickup: jump / baseline | pickup: recovery (movements) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let cell = |f: &dyn Fn(&Measures) -> Option<f64>, show: fn(f64) -> String| {
            spread_of(r, f).map_or_else(|| "-".into(), |sp| band_of(&sp, show))
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.body,
            r.learner,
            r.seeds.len(),
            cell(&|m| Some(m.to[0]), count),
            cell(&|m| Some(m.to[1]), count),
            cell(&|m| Some(m.final_error), pct),
            cell(&|m| Some(m.path_j), |x| format!("{x:.2}")),
            cell(&|m| m.pickup.as_ref().map(jump_ratio), |x| format!(
                "{x:.2}"
            )),
            cell(&|m| m.pickup.map(|p| p.recovery), count),
        );
    }
    let exploration = rows
        .iter()
        .find(|r| r.learner == LEARNERS[1])
        .and(gb.robust_exploration_until);
    if let Some(until) = exploration {
        let _ = writeln!(
            s,
            "\nThe robust recipe's exploration noise on the fine move (trials 0..{}, movements 0..{}) is part of its error, as in Fig. 7, and holds its curve up until then.",
            until - 1,
            MOVEMENTS_PER_TRIAL * until - 1
        );
    }
    let _ = writeln!(
        s,
        "\nPer trial or babbling step: a SOM trial is 2 movements, so its trials to a level are \
         half its movements; a Goal Babbling step is 1 (`baselines.csv` has both).\n"
    );
    let _ = writeln!(s, "From the medians above (lowest is best):\n");
    for (id, _) in &gb.bodies {
        let body: Vec<&Row> = rows.iter().filter(|r| r.body == *id).collect();
        let _ = writeln!(
            s,
            "- {id}: learns fastest (movements to 5%): {}; to 1%: {}; ends most accurate \
             (final error): {}; chooses the smoothest postures (J): {}.",
            lowest(&body, &|m| Some(m.to[0]), &count),
            lowest(&body, &|m| Some(m.to[1]), &count),
            lowest(&body, &|m| Some(m.final_error), &pct),
            lowest(&body, &|m| Some(m.path_j), &|x| format!("{x:.2}")),
        );
        if body
            .iter()
            .any(|r| r.measures.iter().any(|m| m.pickup.is_some()))
        {
            let _ = writeln!(
                s,
                "- {id}, tool pickup: the smallest jump: {}; recovers fastest: {}.",
                lowest(&body, &|m| m.pickup.as_ref().map(jump_ratio), &|x| format!(
                    "{x:.2}"
                )),
                lowest(&body, &|m| m.pickup.map(|p| p.recovery), &count),
            );
        }
    }
    s
}

/// `baselines.csv`: what the table and Fig. 8 are computed from. One row per body, learner,
/// seed and quantity: `error` at each curve point (`movement`, `step`: trial or babbling step,
/// `curve`: `run` or `pickup`), and the per-seed measures (`movements_to_5pct`, ...).
pub fn write_csv(path: &Path, rows: &[Row]) -> Result<(), Error> {
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record([
            "body", "learner", "seed", "quantity", "curve", "movement", "step", "value",
        ])?;
        for r in rows {
            let body = r.body.to_string();
            for (k, seed) in r.seeds.iter().enumerate() {
                let seed = seed.to_string();
                let m = &r.measures[k];
                let mut measures = vec![
                    ("movements_to_5pct", m.to[0]),
                    ("movements_to_1pct", m.to[1]),
                    ("final_error", m.final_error),
                    ("path_j", m.path_j),
                ];
                if let Some(p) = m.pickup {
                    measures.extend([
                        ("pickup_baseline", p.baseline),
                        ("pickup_jump", p.jump),
                        ("pickup_recovery_movements", p.recovery),
                    ]);
                }
                for (q, v) in measures {
                    csv.write_record([&body, r.learner, &seed, q, "", "", "", &v.to_string()])?;
                }
                for (name, c) in [("run", Some(&r.curve)), ("pickup", r.pickup_curve.as_ref())] {
                    let Some(c) = c else { continue };
                    for i in 0..c.movements.len() {
                        csv.write_record([
                            &body,
                            r.learner,
                            &seed,
                            "error",
                            name,
                            &c.movements[i].to_string(),
                            &c.steps[i].to_string(),
                            &c.per_seed[k][i].to_string(),
                        ])?;
                    }
                }
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}

/// The baselines suite: the paper's controller against Goal Babbling.
pub struct Baselines;

impl Suite for Baselines {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "baselines"
    }
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error> {
        variants(configs)
    }
    fn needs(&self) -> Vec<VariantId> {
        needs()
    }
    fn check(&self, configs: &Path) -> Result<(), Error> {
        GbSetup::load(configs, None).map(|_| ())
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        let gb = GbSetup::load(ctx.configs, ctx.robust_remedies)?;
        // Not a variant of the SOM study: its own runner, after the SOM's runs.
        let started = std::time::Instant::now();
        (ctx.more_work)(gb.budget * ctx.seeds * gb.bodies.len() as u64);
        let ran = run(&gb, ctx.seeds, ctx.progress)?;
        tracing::info!(
            "Goal Babbling: {} seeds x {} bodies in {:.1} s",
            ctx.seeds,
            gb.bodies.len(),
            started.elapsed().as_secs_f64()
        );
        let rows = rows(&gb, &ran, ctx.paper, ctx.robust)?;
        write_csv(&ctx.out.join("baselines.csv"), &rows)?;
        Ok(Parts {
            figures: vec![figure(&gb, &rows)?],
            section: Some(report(&gb, &rows)),
            ..Parts::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seven_joint_home_spreads_the_bend() {
        let five = [0.0, 0.6, -0.9, -0.9, -0.9];
        let seven = home_for(&five, 7);
        assert_eq!(seven.len(), 7);
        assert_eq!(&seven[..2], &five[..2]);
        let total: f64 = seven[2..].iter().sum();
        assert!((total + 2.7).abs() < 1e-12, "{total}");
        assert_eq!(home_for(&five, 5), five);
    }

    #[test]
    fn som_movements_count_two_a_trial_and_probes() {
        let mut p = LearningParams::paper_default();
        assert_eq!(som_movements(&p, 7000), 14_000);
        p.remedies = Some(visuomotor::Remedies {
            probe: Some(visuomotor::Probe {
                sigma: 0.0,
                from: 100,
                until: Some(200),
            }),
            ..visuomotor::Remedies::default()
        });
        assert_eq!(som_movements(&p, 50), 100);
        assert_eq!(som_movements(&p, 150), 350);
        assert_eq!(som_movements(&p, 1000), 2100);
    }

    #[test]
    fn gb_pickup_by_hand() {
        // Checkpoints every 20 movements; error 1.0, then 4.0 for 40 movements after 2000, 2.0
        // for 160 more, then 1.0.
        let movements: Vec<u64> = (0..200).map(|k| 20 * k).collect();
        let errors: Vec<f64> = movements
            .iter()
            .map(|&m| match m {
                2000..2040 => 4.0,
                2040..2200 => 2.0,
                _ => 1.0,
            })
            .collect();
        let p = gb_pickup(&movements, &errors, 2000);
        assert_eq!(p.baseline, 1.0);
        assert_eq!(p.jump, 4.0);
        // The 200-movement mean from m (ten checkpoints) is within 1.2 once at most two of them
        // are at 2.0: from m = 2160 (2160 and 2180).
        assert_eq!(p.recovery, 160.0);
        let stays: Vec<f64> = movements
            .iter()
            .map(|&m| if m < 2000 { 1.0 } else { 9.0 })
            .collect();
        assert!(gb_pickup(&movements, &stays, 2000).recovery.is_infinite());
    }
}
