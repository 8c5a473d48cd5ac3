//! The held-out suite: the controller judged as the field judges a learned reacher, on the test
//! protocol (`runs::test_protocol`: 500 held-out targets, learning and exploration off, after
//! the gross move and after `k = 1..3` corrections), beside the paper's own measure, the
//! training error. Its claims are the paper's C1-C4 and C10 asked of the test protocol at `k = 1`
//! (the paper's reach) and `k = 3`, and the project's targets for a learned reacher; its body is
//! a camera pair that sees depth poorly (the cameras a third as far apart); its section holds
//! the corrections table.

use std::fmt::Write;
use std::path::Path;

use visuomotor::Rule;

use super::{Context, Figure, Parts, Suite, band};
use crate::Error;
use crate::catalogue::{
    self, BODY_AT, CAMERA_DRIFT, CURVE_AT, DRIFTS, END, FIVE_JOINT_CONFIG, LONG_FACTOR, LONG_SEEDS,
    NEW_5DOF, NEW_TOOL, TOOL_CONFIG, edited, load, tool_at,
};
use crate::claims::{Claim, Direction, Row, claim};
use crate::format::{corrections, pct_sig as pct, thousands, trials};
use crate::study::{Results, SeedSet, Variant, VariantId, VariantResult};
use figures::{Band, CurvePanel};
use runs::stats::{Spread, median};
use runs::test_protocol::{CORRECTIONS, TARGETS};

/// The suite's name in output files.
pub const NAME: &str = "held_out";

/// The 5-joint setup with the cameras a third as far apart: depth seen poorly.
pub(crate) const CLOSE: VariantId = VariantId::fixed("new-5dof-close-cameras");
/// The same over a long run (seeds 0..9).
pub(crate) const CLOSE_LONG: VariantId = VariantId::fixed("new-5dof-close-cameras-long");
/// The close cameras' `y`: at `+-0.15` m, 0.3 m apart (the default pair is 0.9 m apart).
const CLOSE_Y: f64 = 0.15;

/// The other bodies of the targets: the ablation suite's 7-joint arm and link ratios, and the
/// shipped robots.
fn bodies() -> Vec<VariantId> {
    let mut ids: Vec<VariantId> = catalogue::BODIES[..3].iter().map(|b| b.0.clone()).collect();
    ids.extend(catalogue::ROBOTS.map(|r| r.0));
    ids
}

/// The suite's variants: its own (the close cameras) and those of other suites it tests.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    let mine = |mut v: Variant, at: &[u64]| {
        v.suites = vec![NAME];
        v.tested_at(at.iter().copied())
    };
    let mut v = vec![mine(
        Variant::with_rule(NAME, NEW_5DOF, &five, Rule::New),
        &CURVE_AT,
    )];
    let ids = bodies();
    for body in catalogue::body_variants(NAME, &five)? {
        if ids.contains(&body.id) {
            v.push(mine(body, &BODY_AT));
        }
    }
    for robot in catalogue::robot_variants(NAME, configs)? {
        v.push(mine(robot, &BODY_AT));
    }
    let tool = load(configs, TOOL_CONFIG)?;
    let at = tool
        .config
        .tool
        .map(|t| t.at_trial)
        .ok_or(Error::MissingTable {
            file: TOOL_CONFIG.into(),
            table: "tool",
        })?;
    let trials = tool.config.trials;
    v.push(mine(
        Variant::with_rule(NAME, NEW_TOOL, &tool, Rule::New),
        &tool_at(at, trials),
    ));
    let (_, drift_file, _) = DRIFTS[0];
    let drift_setup = load(configs, drift_file)?;
    let drift = drift_setup.config.drift.ok_or(Error::MissingTable {
        file: drift_file.into(),
        table: "drift",
    })?;
    v.push(mine(
        Variant::with_rule(NAME, CAMERA_DRIFT, &drift_setup, Rule::New),
        &[drift.from_trial, drift.from_trial + drift.over_trials],
    ));
    let close = edited(
        NAME,
        &five,
        CLOSE,
        format!(
            "cameras at y = -{CLOSE_Y} and {CLOSE_Y} m (0.3 m apart, a third of the default): \
             depth seen poorly"
        ),
        |c| {
            c.cameras.left.position[1] = -CLOSE_Y;
            c.cameras.right.position[1] = CLOSE_Y;
        },
    )?;
    let mut long = close.clone();
    long.id = CLOSE_LONG;
    long.setup.config.trials *= LONG_FACTOR;
    long.change = format!(
        "{}; trials = {} ({LONG_FACTOR}x), seeds 0..{} only",
        close.change,
        long.setup.config.trials,
        LONG_SEEDS - 1
    );
    long.seeds = SeedSet::FirstReported(LONG_SEEDS);
    long.curves = false;
    let long_end = long.setup.config.trials;
    v.push(mine(close, &BODY_AT));
    v.push(mine(long, &[END, long_end]));
    Ok(v)
}

/// The variants the suite reads: all of its own.
pub fn needs() -> Vec<VariantId> {
    let mut ids = vec![NEW_5DOF];
    ids.extend(bodies());
    ids.extend([NEW_TOOL, CAMERA_DRIFT, CLOSE, CLOSE_LONG]);
    ids
}

/// Per seed, `a / b`.
fn ratio(a: Vec<f64>, b: Vec<f64>) -> Vec<f64> {
    a.iter().zip(&b).map(|(x, y)| x / y).collect()
}

/// The checkpoint tested just before the pickup and the first after it.
fn pickup_checkpoints(r: &VariantResult) -> (u64, u64) {
    let at = r.variant.setup.config.tool.expect("a tool run").at_trial;
    (at, at + 1)
}

/// The checkpoints at the drift's start and end.
fn drift_checkpoints(r: &VariantResult) -> (u64, u64) {
    let d = r.variant.setup.config.drift.expect("a drift run");
    (d.from_trial, d.from_trial + d.over_trials)
}

/// The suite's rows of the claims table, in the order it makes them: the thresholds were fixed
/// before the first run that tested them.
pub(crate) const CLAIMS: &[Row] = &[
    Row::median("T1k1", 0.065, Direction::AtMost),
    Row::median("T2k1", 0.0039, Direction::AtMost),
    Row::median("T3k1", 0.01, Direction::AtMost),
    Row::median("T4k1", 3.0, Direction::AtMost),
    Row::median("T10k1", 2.0, Direction::AtMost),
    Row::median("T1k3", 0.065, Direction::AtMost),
    Row::median("T2k3", 0.0039, Direction::AtMost),
    Row::median("T3k3", 0.01, Direction::AtMost),
    Row::median("T4k3", 2.0, Direction::AtMost),
    Row::median("T10k3", 2.0, Direction::AtMost),
    Row::median("T20", 0.00002, Direction::AtMost),
    Row::every_seed("T21", 0.0001, Direction::Below),
    Row::share_below("T22", 0.01, 0.98),
    Row::median("T23", 200.0, Direction::AtMost),
    Row::median("T24", 500.0, Direction::AtMost),
    Row::every_seed("T25", 0.0, Direction::AtMost),
    Row::every_seed("T26", 0.001, Direction::AtMost),
    Row::median("T27a", 0.00004, Direction::AtMost),
    Row::median("T27b", 0.00004, Direction::AtMost),
    Row::median("T27c", 0.00004, Direction::AtMost),
    Row::median("T27d", 0.00004, Direction::AtMost),
    Row::median("T27e", 0.00004, Direction::AtMost),
    Row::median("T28", 0.0001, Direction::AtMost),
    Row::share_below("T29", 0.0005, 0.94),
    Row::every_seed("T30", 1.0, Direction::AtMost),
];

/// The paper's claims on the test protocol at `k = 1` and `k = 3`, and the targets of a learned
/// reacher (the thresholds fixed before the first run of this suite).
pub fn claims(results: &Results) -> Result<Vec<Claim>, Error> {
    let new5 = results.get(&NEW_5DOF)?;
    let k3 = CORRECTIONS;
    let mut c = Vec::new();
    for k in [1, k3] {
        let ks = corrections(k);
        let how = |t: u64| {
            format!(
                "median test error on {TARGETS} held-out targets after {ks}, learning off, at t={t} (fraction of D)"
            )
        };
        c.push(claim(
            CLAIMS,
            &format!("T1k{k}"),
            "C1 on the test protocol: about 5% after 200 trials",
            &how(200),
            new5.test_errors_at(200, k),
        )?);
        c.push(claim(
            CLAIMS,
            &format!("T2k{k}"),
            "C2 on the test protocol: about 0.3% after 6000 trials",
            &how(6000),
            new5.test_errors_at(6000, k),
        )?);
        c.push(claim(
            CLAIMS,
            &format!("T3k{k}"),
            "C3 on the test protocol: the error falls below 1% of its initial value",
            &format!("test error after {ks} at t=6000 / at t=50"),
            ratio(new5.test_errors_at(6000, k), new5.test_errors_at(50, k)),
        )?);
        let tool = results.get(&NEW_TOOL)?;
        let (before, after) = pickup_checkpoints(tool);
        c.push(claim(
            CLAIMS,
            &format!("T4k{k}"),
            "C4 on the test protocol: picking up a tool raises the error only a little",
            &format!(
                "test error after {ks} one trial after the pickup (t={after}, the \
                tool in place) / just before it (t={before})"
            ),
            ratio(
                tool.test_errors_at(after, k),
                tool.test_errors_at(before, k),
            ),
        )?);
        let drift = results.get(&CAMERA_DRIFT)?;
        let (from, to) = drift_checkpoints(drift);
        c.push(claim(
            CLAIMS,
            &format!("T10k{k}"),
            "C10a on the test protocol: a slowly panning camera is followed",
            &format!(
                "test error after {ks} at the pan's end (t={to}) / at its start \
                (t={from}), learning on"
            ),
            ratio(drift.test_errors_at(to, k), drift.test_errors_at(from, k)),
        )?);
    }
    let end = |r: &VariantResult| r.test_errors_at(END, k3);
    let at_end = format!("at t={END}, after {k3} corrections");
    c.push(claim(
        CLAIMS,
        "T20",
        "a learned reacher: three corrections reach the held-out targets within 0.002% of D",
        &format!("median test error {at_end} (fraction of D)"),
        end(new5),
    )?);
    c.push(claim(
        CLAIMS,
        "T21",
        "... on every seed below 0.01% of D",
        &format!("each seed's median test error {at_end}; the worst seed"),
        end(new5),
    )?);
    c.push(claim(
        CLAIMS,
        "T22",
        "... and 99% of the targets within 1 mm on 49 of 50 seeds",
        &format!("the share of seeds with at most 1% of targets farther than 1 mm, {at_end}"),
        new5.at_checkpoint(END, |c| 1.0 - c.at(k3).within_1mm),
    )?);
    c.push(claim(
        CLAIMS,
        "T23",
        "... 1% of D reached by trial 200",
        &format!("the first checkpoint with a median test error at most 1% after {k3} corrections"),
        new5.test_trials_to(k3, 0.01),
    )?);
    c.push(claim(
        CLAIMS,
        "T24",
        "... and 0.1% by trial 500",
        &format!(
            "the first checkpoint with a median test error at most 0.1% after {k3} corrections"
        ),
        new5.test_trials_to(k3, 0.001),
    )?);
    c.push(claim(
        CLAIMS,
        "T25",
        "corrections never leave a target worse than its gross move",
        &format!("targets ending farther than after the gross move, {at_end}; the worst seed"),
        new5.at_checkpoint(END, |c| c.at(k3).worse_than_gross as f64),
    )?);
    c.push(claim(
        CLAIMS,
        "T26",
        "... and at most 0.1% of targets worse than after one",
        &format!("the share of targets ending farther than after one correction, {at_end}; the worst seed"),
        new5.at_checkpoint(END, |c| c.at(k3).worse_than_one as f64 / TARGETS as f64),
    )?);
    for (i, id) in bodies().iter().enumerate() {
        let letter = char::from(b'a' + i as u8);
        c.push(claim(
            CLAIMS,
            &format!("T27{letter}"),
            &format!("the same on another body, {id}, within 2x (0.004% of D)"),
            &format!("median test error {at_end} (fraction of D)"),
            end(results.get(id)?),
        )?);
    }
    let close = results.get(&CLOSE)?;
    c.push(claim(
        CLAIMS,
        "T28",
        "cameras that see depth poorly (a third as far apart) learn as the default does",
        &format!("median test error {at_end}, {CLOSE} (fraction of D)"),
        end(close),
    )?);
    c.push(claim(
        CLAIMS,
        "T29",
        "... on 47 of 50 seeds below 0.05% of D",
        &format!("the share of seeds with a median test error below 0.05% {at_end}, {CLOSE}"),
        end(close),
    )?);
    let long = results.get(&CLOSE_LONG)?;
    let long_end = long.variant.setup.config.trials;
    c.push(claim(
        CLAIMS,
        "T30",
        "... and stay learnt once exploration ends: no rise over 200 000 trials",
        &format!(
            "median test error after {k3} corrections at t={long_end} / at t={END}, {CLOSE_LONG}; the worst seed"
        ),
        ratio(
            long.test_errors_at(long_end, k3),
            long.test_errors_at(END, k3),
        ),
    )?);
    Ok(c)
}

/// A variant's test error after `k` corrections over its checkpoints: the median over seeds of
/// each seed's median, and the 10-90% band.
pub(crate) fn test_band(r: &VariantResult, k: usize, label: String) -> Band {
    // The checkpoints within the run (the initial map's is off a log axis).
    let trials = r.variant.setup.config.trials;
    let at: Vec<u64> = (r.variant.test_at.iter().copied())
        .filter(|&t| t > 0 && t <= trials)
        .collect();
    let spreads: Vec<Spread> = at
        .iter()
        .map(|&t| Spread::of(&r.test_errors_at(t, k)))
        .collect();
    Band {
        label,
        trials: at.iter().map(|&t| t as f64).collect(),
        median: spreads.iter().map(|s| s.median).collect(),
        p10: spreads.iter().map(|s| s.p10).collect(),
        p90: spreads.iter().map(|s| s.p90).collect(),
    }
}

/// Fig. 10: the training error against the test error after 1 and 3 corrections, for both
/// recipes, on the 5-joint arm and on the close cameras.
pub fn figures(paper: &Results, robust: &Results) -> Result<Vec<Figure>, Error> {
    let panel = |results: &Results, id: &VariantId, recipe: &str| -> Result<CurvePanel, Error> {
        let r = results.get(id)?;
        Ok(CurvePanel {
            title: format!("{id}, {recipe}"),
            bands: vec![
                Band {
                    label: "training error".into(),
                    ..band(r, 0)
                },
                test_band(r, 1, "test error, 1 correction".into()),
                test_band(
                    r,
                    CORRECTIONS,
                    format!("test error, {CORRECTIONS} corrections"),
                ),
            ],
            markers: Vec::new(),
        })
    };
    let mut panels = Vec::new();
    for id in [NEW_5DOF, CLOSE] {
        panels.push(panel(paper, &id, "paper's rule")?);
        if !robust.0.is_empty() {
            panels.push(panel(robust, &id, "robust recipe")?);
        }
    }
    const FILE: &str = "fig10_test_protocol.svg";
    Ok(vec![Figure {
        file: FILE,
        caption: format!(
            "Fig. 10: the training error (what the paper measures: the learning trials' own \
             error, exploration noise included) against the test error ({TARGETS} held-out \
             targets, learning off) after 1 and {CORRECTIONS} corrections, median and 10-90% \
             band over seeds, on the 5-joint arm and with the cameras a third as far apart."
        ),
        svg: figures::learning_curves(&panels)
            .map_err(|source| runs::Error::Figure { file: FILE, source })?,
    }])
}

/// The report's section: the corrections table and the test learning curve in numbers.
pub fn report(paper: &Results, robust: &Results) -> Result<String, Error> {
    let mut s = String::new();
    let _ = writeln!(s, "## The test protocol: held-out targets, learning off\n");
    let _ = writeln!(
        s,
        "Every number here is of {TARGETS} held-out targets (uniform in the work space from a \
         stream of their own, the same for every seed and learner), reached with learning and \
         exploration off after the gross move and after k corrections `theta_k = theta_(k-1) + \
         A_s (u - v_(k-1))`, each undone when it does not bring what the cameras see closer. Per \
         seed the median over targets; then the median [10%, 90%] over seeds.\n"
    );
    let _ = writeln!(s, "### The corrections table, at t={}\n", thousands(END));
    let mut header = String::from("| variant | recipe |");
    for k in 0..=CORRECTIONS {
        let _ = write!(header, " k={k} |");
    }
    let _ = writeln!(
        s,
        "{header} worst seed's p90 at k={CORRECTIONS} | seeds with 99% within 1 mm | targets worse than gross | worse than k=1 |"
    );
    let _ = writeln!(
        s,
        "|---|---|{}---|---|---|---|",
        "---|".repeat(CORRECTIONS + 1)
    );
    let mut ids = vec![NEW_5DOF];
    ids.extend(bodies());
    ids.push(CLOSE);
    for id in &ids {
        for (recipe, results) in [("paper's rule", paper), ("robust recipe", robust)] {
            let Ok(r) = results.get(id) else { continue };
            s.push_str(&corrections_row(id, recipe, r));
        }
    }
    trials_to_table(&mut s, paper, robust);
    Ok(s)
}

/// The trials each learner takes to a level on the test protocol.
fn trials_to_table(s: &mut String, paper: &Results, robust: &Results) {
    let _ = writeln!(
        s,
        "\n### Trials to a level on the test protocol (median seed)\n\n| variant | recipe | to 1%, k=1 | to 1%, k={CORRECTIONS} | to 0.1%, k=1 | to 0.1%, k={CORRECTIONS} |\n|---|---|---|---|---|---|"
    );
    for (recipe, results) in [("paper's rule", paper), ("robust recipe", robust)] {
        for id in [NEW_5DOF, CLOSE] {
            let Ok(r) = results.get(&id) else { continue };
            let to = |k, level| trials(median(&r.test_trials_to(k, level)));
            let _ = writeln!(
                s,
                "| {id} | {recipe} | {} | {} | {} | {} |",
                to(1, 0.01),
                to(CORRECTIONS, 0.01),
                to(1, 0.001),
                to(CORRECTIONS, 0.001)
            );
        }
    }
    let _ = writeln!(
        s,
        "\nA trial count is the first checkpoint (of {}) at which the median test error is at \
         most the level; `never` where no checkpoint reaches it.",
        CURVE_AT
            .iter()
            .map(|&t| thousands(t))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// One row of the corrections table: a variant's test error after each correction, its worst
/// seed and the targets a correction made worse.
fn corrections_row(id: &VariantId, recipe: &str, r: &VariantResult) -> String {
    let d = r.variant.setup.config.work_space.linear_dimension();
    let mut row = format!("| {id} | {recipe} |");
    for k in 0..=CORRECTIONS {
        let e = Spread::of(&r.test_errors_at(END, k));
        let _ = write!(row, " {} [{}, {}] |", pct(e.median), pct(e.p10), pct(e.p90));
    }
    let worst_p90 = r
        .at_checkpoint(END, |c| c.at(CORRECTIONS).p90_m / d)
        .into_iter()
        .fold(f64::NAN, f64::max);
    let near = r
        .at_checkpoint(END, |c| c.at(CORRECTIONS).within_1mm)
        .iter()
        .filter(|&&w| w >= 0.99)
        .count();
    let sum = |f: fn(&runs::test_protocol::Errors) -> usize| -> usize {
        r.seeds
            .iter()
            .filter_map(|s| s.test.as_ref()?.at(END))
            .map(|c| f(c.at(CORRECTIONS)))
            .sum()
    };
    let targets = TARGETS * r.seeds.len();
    let _ = writeln!(
        row,
        " {} | {near}/{} | {} | {} of {targets} |",
        pct(worst_p90),
        r.seeds.len(),
        sum(|e| e.worse_than_gross),
        sum(|e| e.worse_than_one),
    );
    row
}

/// The held-out suite.
pub struct HeldOut;

impl Suite for HeldOut {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "held-out"
    }
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error> {
        variants(configs)
    }
    fn needs(&self) -> Vec<VariantId> {
        needs()
    }
    fn claim_rows(&self) -> &'static [Row] {
        CLAIMS
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        let mut parts = Parts::with_claims(ctx, claims)?;
        parts.figures = figures(ctx.paper, ctx.robust)?;
        parts.section = Some(report(ctx.paper, ctx.robust)?);
        Ok(parts)
    }
}
