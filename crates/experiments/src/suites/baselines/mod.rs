//! The baselines suite: the paper's controller against Online Goal Babbling (Rolf, Steil &
//! Gienger 2010, 2011; crate `goal-babbling`) on the same arm, cameras, work space and seeds (the
//! run's reported seeds `0 .. N`), on the 5-joint arm and on the ablation suite's 7-joint arm,
//! judged by one test. No claims: a table, a figure (`fig8_baselines.svg`) and `baselines.csv`.
//!
//! The three learners, per body:
//! - **paper's rule**: the study's `new-5dof` / `new-7dof` results (and `new-5dof-tool` for the
//!   pickup), reused, not rerun;
//! - **robust recipe**: the same variants' robust-recipe results;
//! - **Goal Babbling**.
//!
//! **The same footing.** Every learner is tested as the test protocol tests it
//! (`runs::test_protocol`): the same held-out targets, learning off, after the gross move and
//! after `k` corrections (the SOM through its winner's `A_s`, Goal Babbling through its own
//! slope `J_g`; each undone when it does not bring what the cameras see closer), at the same
//! checkpoints in training arm movements. One SOM trial moves the arm twice (gross and fine; a
//! probe, which the robust recipe does not use, is a third: `som_movements`); one babbling step
//! moves it once. Goal Babbling gets the SOM's training budget in movements: `2 x trials` of
//! `redundant-5dof.toml`. Test reaches are not training movements and are never counted.
//!
//! **Random streams** (ChaCha8 keyed by the seed): the SOM uses streams 0 and 1
//! ([`runs::training::rngs`]); Goal Babbling's learner (initial noise, goals, returns home) uses
//! stream `GB_STREAM`; the held-out targets are the test protocol's. Runs are parallel over
//! seeds and collected in seed order: the same bytes on any number of threads.
//!
//! **The tool pickup** (5-joint arm): the SOM's `new-5dof-tool` (last link +5% at trial 7000).
//! Goal Babbling's run is forked at movement `2 x 7000`: the fork continues with the lengthened
//! arm to the end of the budget, tested at the SOM's pickup checkpoints (in movements).
//!
//! **The 7-joint body**: Goal Babbling needs a home posture of 7 angles; ours, `home_for`: the
//! 5-joint home's yaw and shoulder, and its total bend spread evenly over the six pitch joints
//! after the shoulder.

mod babbling;
mod compare;
mod config;

use std::path::Path;

use goal_babbling::GoalBabblingParams;
use visuomotor::{LearningParams, Remedies, Rule};

use super::{Context, Parts, Suite};
use crate::Error;
use crate::catalogue::{self, FIVE_JOINT_CONFIG, NEW_5DOF, NEW_TOOL, TOOL_CONFIG, load, tool_at};
use crate::study::{Variant, VariantId};
use runs::config::Setup;

use babbling::run;
use compare::{figure, report, rows, write_csv};

/// The suite's name in output files.
pub const NAME: &str = "baselines";
/// Goal Babbling's parameters.
pub(crate) const GB_CONFIG: &str = "goal-babbling-5dof.toml";
/// The second body: the ablation suite's 7-joint arm.
pub(crate) const SEVEN: VariantId = VariantId::fixed("new-7dof");
/// Arm movements of one SOM trial without a probe: gross and fine.
pub(crate) const MOVEMENTS_PER_TRIAL: u64 = 2;
/// The checkpoints (SOM trials; Goal Babbling is tested at twice as many movements).
pub const GRID: [u64; 9] = [0, 50, 100, 200, 500, 1000, 2000, 5000, 10_000];
/// Goal Babbling's learner's random stream.
pub(crate) const GB_STREAM: u64 = 10;

/// The learners compared, in table order.
pub const LEARNERS: [&str; 3] = ["paper's rule", "robust recipe", "Goal Babbling"];

/// The checkpoints of a run of `trials` trials: [`GRID`] below it, and its end.
fn grid(trials: u64) -> Vec<u64> {
    let mut at: Vec<u64> = GRID.into_iter().filter(|&t| t < trials).collect();
    at.push(trials);
    at
}

/// The suite's variants: those whose results it reads (their owners run them once), tested
/// at its checkpoints.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    let tool = load(configs, TOOL_CONFIG)?;
    let at = grid(five.config.trials);
    let mut new5 = Variant::with_rule(NAME, NEW_5DOF, &five, Rule::New).tested_at(at.clone());
    new5.posture_paths = true;
    let mut seven = catalogue::body_variants(NAME, &five)?
        .into_iter()
        .find(|v| v.id == SEVEN)
        .expect("the ablation suite has a 7-joint body")
        .tested_at(at);
    seven.suites = vec![NAME];
    seven.posture_paths = true;
    let pickup = tool
        .config
        .tool
        .map(|t| t.at_trial)
        .ok_or(Error::MissingTable {
            file: TOOL_CONFIG.into(),
            table: "tool",
        })?;
    let trials = tool.config.trials;
    let tool = Variant::with_rule(NAME, NEW_TOOL, &tool, Rule::New)
        .tested_at(grid(trials).into_iter().chain(tool_at(pickup, trials)));
    Ok(vec![new5, seven, tool])
}

/// The variants the suite reads.
pub fn needs() -> Vec<VariantId> {
    vec![NEW_5DOF, SEVEN, NEW_TOOL]
}

/// A home posture for `joints` joints from the 5-joint one (ours): the same yaw and shoulder,
/// the same total bend spread evenly over the remaining pitch joints.
pub(crate) fn home_for(five: &[f64], joints: usize) -> Vec<f64> {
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
pub(crate) struct GbRuns {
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

impl GbRuns {
    /// Reads `goal-babbling-5dof.toml`, `redundant-5dof.toml` and `tool-pickup.toml`; `robust`
    /// are the robust recipe's remedies, if it runs (for the report).
    pub fn load(configs: &Path, robust: Option<&Remedies>) -> Result<Self, Error> {
        let params = config::load(&configs.join(GB_CONFIG))?;
        let five = load(configs, FIVE_JOINT_CONFIG)?;
        let tool = load(configs, TOOL_CONFIG)?;
        let at = tool
            .config
            .tool
            .ok_or(Error::MissingTable {
                file: TOOL_CONFIG.into(),
                table: "tool",
            })?
            .at_trial;
        let seven = catalogue::body_variants(NAME, &five)?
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
    pub(crate) fn params_for(&self, setup: &Setup) -> GoalBabblingParams {
        let mut p = self.params.clone();
        p.q_home = home_for(&p.q_home, setup.arm.joint_count());
        p
    }

    /// The regular checkpoints in movements: twice the SOM's trials of [`GRID`].
    pub fn checkpoints(&self) -> Vec<u64> {
        grid(self.budget / MOVEMENTS_PER_TRIAL)
            .into_iter()
            .map(|t| MOVEMENTS_PER_TRIAL * t)
            .collect()
    }

    /// The tool fork's checkpoints after the pickup, in movements: twice the SOM's.
    pub(crate) fn tool_checkpoints(&self) -> Vec<u64> {
        let (at, trials) = (
            self.pickup_at / MOVEMENTS_PER_TRIAL,
            self.budget / MOVEMENTS_PER_TRIAL,
        );
        tool_at(at, trials)
            .into_iter()
            .filter(|&t| t > at)
            .map(|t| MOVEMENTS_PER_TRIAL * t)
            .collect()
    }
}

/// Arm movements a SOM run has made before trial `t`: 2 a trial, plus one a probed trial.
pub(crate) fn som_movements(params: &LearningParams, t: u64) -> u64 {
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

/// The baselines suite: the paper's controller against Goal Babbling.
pub(crate) struct Baselines;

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
        GbRuns::load(configs, None).map(|_| ())
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        let gb = GbRuns::load(ctx.configs, ctx.robust_remedies)?;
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
}
