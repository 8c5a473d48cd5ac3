//! The robustness suite: does every seed learn, on the paper's body
//! and on others, and does a learnt map stay learnt? Its claims (R1, R3, R4) carry the project's
//! targets, fixed before the robust recipe was first run on the reported seeds; like every
//! claim they are judged twice, for the paper's rule and for the robust recipe
//! (`configs/robust-5dof.toml`: the same `[learning]` plus `[learning.remedies]`).
//!
//! Variants: the 5-joint arm, the 3-joint arm, the ablation suite's other bodies, and a long run
//! of the 5-joint arm (20 times the config's trials, 200 000, on the first ten seeds).

use std::fmt::Write;
use std::path::Path;

use visuomotor::Rule;

use super::{Context, Figure, Parts, Suite, band};
use crate::Error;
use crate::catalogue::{
    self, FIVE_JOINT_CONFIG, LONG_FACTOR, LONG_SEEDS, NEW_3DOF, NEW_5DOF, ROBUST_CONFIG,
    THREE_JOINT_CONFIG, load,
};
use crate::claims::{Claim, Direction, Row, claim};
use crate::format::{band_of, level, pct, thousands};
use crate::study::{Results, SeedResult, SeedSet, Variant, VariantId, VariantResult};
use figures::{Band, CurvePanel};
use runs::diagnose;
use runs::files::write_atomic;
use runs::measure::{FINAL_WINDOW, LEVEL, mean_over};
use runs::stats::Spread;
use runs::test_protocol::TARGETS;

/// The suite's name in output files.
pub const NAME: &str = "robustness";

/// The 5-joint arm trained [`LONG_FACTOR`] times as long as the config says.
pub const LONG: VariantId = VariantId::fixed("new-5dof-long");
/// The early window of a long run: the `LONG_WINDOW` trials before the end of a normal run
/// (9 000..9 999). The late window is as long as a normal run: its last 10 000 trials
/// (190 000..199 999), as the targets were fixed before the first run.
pub(crate) const LONG_WINDOW: usize = 1000;
/// The block length of the long runs' curves (Fig. 7, `long_runs.csv`).
pub const LONG_BLOCK: usize = 1000;

/// The share of seeds that must converge on the paper's body (R1: 49 of 50).
pub(crate) const SHARE_PAPER_BODY: f64 = 0.98;
/// The share of seeds that must converge on every other body (R3: 47 of 50).
pub(crate) const SHARE_OTHER_BODIES: f64 = 0.94;

/// The bodies of R1 and R3: the 5-joint arm, the 3-joint arm and the ablation suite's others.
fn bodies() -> Vec<VariantId> {
    let mut ids = vec![NEW_5DOF, NEW_3DOF];
    ids.extend(catalogue::BODIES.map(|b| b.0));
    ids
}

/// The suite's variants.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    let three = load(configs, THREE_JOINT_CONFIG)?;
    let mut v = vec![
        Variant::with_rule(NAME, NEW_5DOF, &five, Rule::New),
        Variant::with_rule(NAME, NEW_3DOF, &three, Rule::New),
    ];
    for mut body in catalogue::body_variants(NAME, &five)? {
        body.suites = vec![NAME];
        v.push(body);
    }
    for body in &mut v {
        body.diagnose = true;
        body.test_at = vec![body.setup.config.trials];
    }
    let mut long = Variant::with_rule(NAME, LONG, &five, Rule::New);
    long.setup.config.trials *= LONG_FACTOR;
    long.change = format!(
        "trials = {} ({LONG_FACTOR}x), seeds 0..{} only",
        long.setup.config.trials,
        LONG_SEEDS - 1
    );
    long.seeds = SeedSet::FirstReported(LONG_SEEDS);
    long.curves = false;
    let long = long.tested_at([five.config.trials, five.config.trials * LONG_FACTOR]);
    v.push(long);
    Ok(v)
}

/// The variants the suite reads: all of its own.
pub fn needs() -> Vec<VariantId> {
    let mut ids = bodies();
    ids.push(LONG);
    ids
}

/// The trial a long run's early window ends at: the end of a normal run.
fn early_end(long: &VariantResult) -> usize {
    (long.variant.setup.config.trials / LONG_FACTOR) as usize
}

/// A long run's mean error over its early window (the `LONG_WINDOW` trials ending at
/// `early_end`) and its late window (the last `early_end` trials).
fn long_windows(s: &SeedResult, early_end: usize) -> (f64, f64) {
    let n = s.errors.len();
    (
        mean_over(&s.errors, early_end.saturating_sub(LONG_WINDOW), early_end),
        mean_over(&s.errors, n.saturating_sub(early_end), n),
    )
}

/// The suite's rows of the claims table, in the order it makes them: the thresholds were fixed
/// before the first run that tested them.
pub(crate) const CLAIMS: &[Row] = &[
    Row::share_below("R1a", LEVEL, SHARE_PAPER_BODY),
    Row::median("R1b", 0.0030, Direction::AtMost),
    Row::share_below("R3a", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3b", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3c", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3d", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3e", LEVEL, SHARE_OTHER_BODIES),
    Row::every_seed("R4a", 1.5, Direction::AtMost),
    Row::every_seed("R4b", LEVEL, Direction::Below),
    Row::share_below("R1a-t", LEVEL, SHARE_PAPER_BODY),
    Row::share_below("R3a-t", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3b-t", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3c-t", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3d-t", LEVEL, SHARE_OTHER_BODIES),
    Row::share_below("R3e-t", LEVEL, SHARE_OTHER_BODIES),
    Row::every_seed("R4a-t", 1.5, Direction::AtMost),
    Row::every_seed("R4b-t", LEVEL, Direction::Below),
];

/// R1, R3 and R4. C1 and C10a, the other targets, are the claims of those numbers.
pub fn claims(results: &Results) -> Result<Vec<Claim>, Error> {
    let level = level();
    let finals = |id: &VariantId| results.get(id).map(VariantResult::final_errors);
    let new5 = results.get(&NEW_5DOF)?;
    let trials = new5.variant.setup.config.trials;
    let below = |what: &str| {
        format!(
            "share of seeds whose final error (mean of the last {FINAL_WINDOW} trials of {}) is below {level} of D, {what}",
            thousands(trials)
        )
    };
    let mut claims = vec![
        claim(
            CLAIMS,
            "R1a",
            "every seed learns (target: 49 of 50 seeds)",
            &below("5 joints"),
            finals(&NEW_5DOF)?,
        )?,
        claim(
            CLAIMS,
            "R1b",
            "... and as accurately as the paper (target: median at most 0.30%)",
            "error at t=6000 (mean of trials 5950..6049, fraction of D), 5 joints",
            new5.errors_at(6000),
        )?,
    ];
    let letters = ["a", "b", "c", "d", "e", "f"];
    for (id, letter) in bodies().iter().skip(1).zip(letters) {
        claims.push(claim(
            CLAIMS,
            &format!("R3{letter}"),
            &format!("every seed learns on another body: {id} (target: 47 of 50)"),
            &below(&id.to_string()),
            finals(id)?,
        )?);
    }
    let long = results.get(&LONG)?;
    let end_early = early_end(long);
    let (early, late): (Vec<f64>, Vec<f64>) = long
        .seeds
        .iter()
        .map(|s| long_windows(s, end_early))
        .unzip();
    let end = long.variant.setup.config.trials as usize;
    let late_words = format!("trials {}..{}", end.saturating_sub(end_early), end - 1);
    claims.push(claim(
        CLAIMS,
        "R4a",
        "a learnt map stays learnt (target: at most 1.5x on every seed of 0..9)",
        &format!(
            "mean error over {late_words} / over trials {}..{}, worst seed",
            end_early.saturating_sub(LONG_WINDOW),
            end_early - 1
        ),
        late.iter().zip(&early).map(|(l, e)| l / e).collect(),
    )?);
    claims.push(claim(
        CLAIMS,
        "R4b",
        "... and below 1% on every seed",
        &format!("mean error over {late_words} (fraction of D), worst seed"),
        late,
    )?);
    claims.extend(test_claims(results)?);
    Ok(claims)
}

/// R1, R3 and R4 judged on what the maps do: the median test error after one correction (the
/// paper's reach) on the held-out targets, learning off, at the end of the run.
fn test_claims(results: &Results) -> Result<Vec<Claim>, Error> {
    let k = 1;
    let end = |r: &VariantResult| r.test_errors_at(r.variant.setup.config.trials, k);
    let how = |what: &str| {
        format!(
            "share of seeds whose median test error after one correction ({TARGETS} held-out \
             targets, learning off) at the end is below {} of D, {what}",
            level()
        )
    };
    let mut claims = vec![claim(
        CLAIMS,
        "R1a-t",
        "every seed learns, on the test protocol (target: 49 of 50 seeds)",
        &how("5 joints"),
        end(results.get(&NEW_5DOF)?),
    )?];
    let letters = ["a", "b", "c", "d", "e", "f"];
    for (id, letter) in bodies().iter().skip(1).zip(letters) {
        claims.push(claim(
            CLAIMS,
            &format!("R3{letter}-t"),
            &format!("every seed learns on {id}, on the test protocol (target: 47 of 50)"),
            &how(&id.to_string()),
            end(results.get(id)?),
        )?);
    }
    let long = results.get(&LONG)?;
    let (early, last) = (early_end(long) as u64, long.variant.setup.config.trials);
    let (at_early, at_last) = (long.test_errors_at(early, k), long.test_errors_at(last, k));
    claims.push(claim(
        CLAIMS,
        "R4a-t",
        "a learnt map stays learnt, on the test protocol (target: at most 1.5x on every seed of 0..9)",
        &format!("median test error after one correction at t={last} / at t={early}, worst seed"),
        at_last.iter().zip(&at_early).map(|(l, e)| l / e).collect(),
    )?);
    claims.push(claim(
        CLAIMS,
        "R4b-t",
        "... and below 1% on every seed, on the test protocol",
        &format!("median test error after one correction at t={last} (fraction of D), worst seed"),
        at_last,
    )?);
    Ok(claims)
}

/// A long run's curve: the mean of each block of [`LONG_BLOCK`] trials, median and 10-90% over
/// seeds, at the block's middle.
pub(crate) fn long_band(r: &VariantResult, label: String) -> Band {
    let n = r.variant.setup.config.trials as usize;
    let starts: Vec<usize> = (0..n).step_by(LONG_BLOCK).collect();
    let spreads: Vec<Spread> = starts
        .iter()
        .map(|&b| Spread::of(&r.per_seed(|s| mean_over(&s.errors, b, b + LONG_BLOCK))))
        .collect();
    Band {
        label,
        trials: starts
            .iter()
            .map(|&b| (b + LONG_BLOCK / 2) as f64)
            .collect(),
        median: spreads.iter().map(|s| s.median).collect(),
        p10: spreads.iter().map(|s| s.p10).collect(),
        p90: spreads.iter().map(|s| s.p90).collect(),
    }
}

/// Fig. 7: the paper's rule against the robust recipe, on the 5-joint arm, on the worst-served
/// other body, and over the long runs.
pub fn figures(paper: &Results, robust: &Results) -> Result<Vec<Figure>, Error> {
    let both =
        |id: &VariantId, f: &dyn Fn(&VariantResult, String) -> Band| -> Result<Vec<Band>, Error> {
            Ok(vec![
                f(paper.get(id)?, "paper's rule".into()),
                f(robust.get(id)?, "robust recipe".into()),
            ])
        };
    let curve = |r: &VariantResult, label: String| Band {
        label,
        ..band(r, 0)
    };
    let seven = catalogue::BODIES[2].0.clone();
    // Where the recipe's exploration noise (which is counted in the error) stops.
    let noise_ends: Vec<(f64, String)> = robust
        .get(&NEW_5DOF)?
        .variant
        .params
        .remedies
        .as_ref()
        .and_then(|r| r.exploration)
        .map(|e| (e.until as f64, "exploration ends".into()))
        .into_iter()
        .collect();
    let panels = vec![
        CurvePanel {
            title: format!("{NEW_5DOF}"),
            bands: both(&NEW_5DOF, &curve)?,
            markers: noise_ends.clone(),
        },
        CurvePanel {
            title: format!("{seven}"),
            bands: both(&seven, &curve)?,
            markers: noise_ends,
        },
        CurvePanel {
            title: format!("{LONG}: {LONG_BLOCK}-trial means"),
            bands: both(&LONG, &long_band)?,
            markers: vec![(
                early_end(paper.get(&LONG)?) as f64,
                "paper's run ends".into(),
            )],
        },
    ];
    const FILE: &str = "fig7_robustness.svg";
    Ok(vec![Figure {
        file: FILE,
        caption: "Fig. 7: the paper's rule vs the robust recipe (configs/robust-5dof.toml), \
                  error vs trial, median and 10-90% band over seeds: the 5-joint arm, the \
                  7-joint arm, and the long runs."
            .into(),
        svg: figures::learning_curves(&panels)
            .map_err(|source| runs::Error::Figure { file: FILE, source })?,
    }])
}

/// The suite's section of `report.md`: per body, the share of seeds below 1% and the errors at
/// landmarks, for both recipes; the long runs seed by seed.
pub fn report(paper: &Results, robust: &Results) -> Result<String, Error> {
    let mut s = String::new();
    let level = level();
    let _ = writeln!(s, "## Robustness: the paper's rule and the robust recipe\n");
    let _ = writeln!(
        s,
        "The robust recipe is `{ROBUST_CONFIG}`: the paper's `[learning]` plus \
         `[learning.remedies]`, applied to every variant of the suites judged above (the claims \
         table's second verdict). Final error: the mean of a seed's last {FINAL_WINDOW} trials; \
         median [10%, 90%] over seeds.\n"
    );
    let _ = writeln!(
        s,
        "| body | paper's rule: seeds below {level} | final error | error at 200 | robust recipe: seeds below {level} | final error | error at 200 |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for id in bodies() {
        let mut row = format!("| {id} |");
        for results in [paper, robust] {
            let r = results.get(&id)?;
            let f = r.final_errors();
            let _ = write!(
                row,
                " {}/{} | {} | {} |",
                f.iter().filter(|&&e| e < LEVEL).count(),
                f.len(),
                band_of(&Spread::of(&f), pct),
                band_of(&Spread::of(&r.errors_at(200)), pct),
            );
        }
        let _ = writeln!(s, "{row}");
    }
    let (p, r) = (paper.get(&LONG)?, robust.get(&LONG)?);
    let end_early = early_end(p);
    diagnosis_table(&mut s, paper, robust)?;
    let _ = writeln!(
        s,
        "\n### Long runs ({} trials)\n\nMean error over trials {}..{} and over the last {} trials, per seed.\n",
        thousands(p.variant.setup.config.trials),
        end_early.saturating_sub(LONG_WINDOW),
        end_early - 1,
        thousands(end_early as u64)
    );
    let _ = writeln!(
        s,
        "| seed | paper's rule: early | last | ratio | robust recipe: early | last | ratio |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for (a, b) in p.seeds.iter().zip(&r.seeds) {
        let mut row = format!("| {} |", a.seed);
        for x in [a, b] {
            let (early, late) = long_windows(x, end_early);
            let _ = write!(
                row,
                " {} | {} | {:.2} |",
                pct(early),
                pct(late),
                late / early
            );
        }
        let _ = writeln!(s, "{row}");
    }
    Ok(s)
}

/// Every seed that did not converge, on any body, with either recipe: its final error and what
/// the diagnosis of its trained map points at ([`runs::diagnose::cause`]).
fn diagnosis_table(s: &mut String, paper: &Results, robust: &Results) -> Result<(), Error> {
    let level = level();
    let _ = writeln!(
        s,
        "\n### The seeds that do not converge, diagnosed\n\nEvery seed whose final error is \
         {level} of D or more, and its trained map against the model (`vmc diagnose` measures \
         the same, every {} trials): the share of neurons whose third singular value of \
         `J_v(theta_s) A_s` is below {} (a lost direction of space; at most a few percent on \
         converged seeds; 10% or more is called a lost direction) and the map's topographic \
         error (about the same on converged seeds).\n",
        diagnose::EVERY,
        diagnose::COLLAPSED
    );
    let _ = writeln!(
        s,
        "| recipe | body | seed | final error | collapsed neurons | topographic error | cause |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    let mut none = true;
    for (recipe, results) in [("paper's rule", paper), ("robust recipe", robust)] {
        for id in bodies() {
            let r = results.get(&id)?;
            for x in &r.seeds {
                let e = runs::measure::final_error(&x.errors);
                if e < LEVEL {
                    continue;
                }
                none = false;
                let _ = match &x.diagnosis {
                    Some(d) => writeln!(
                        s,
                        "| {recipe} | {id} | {} | {} | {:.0}% | {:.0}% | {} |",
                        x.seed,
                        pct(e),
                        100.0 * d.collapsed,
                        100.0 * d.topographic_error,
                        if d.collapsed >= 0.1 {
                            "a lost direction of A".to_string()
                        } else {
                            format!("no collapse; gross-move error {}", pct(d.error_gross))
                        }
                    ),
                    None => writeln!(
                        s,
                        "| {recipe} | {id} | {} | {} | | | not diagnosed |",
                        x.seed,
                        pct(e)
                    ),
                };
            }
        }
    }
    if none {
        let _ = writeln!(s, "| (none) | | | | | | |");
    }
    Ok(())
}

/// The robustness suite.
pub(crate) struct Robustness;

impl Suite for Robustness {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "robustness"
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
        write_long_runs(
            &ctx.out.join("long_runs.csv"),
            ctx.paper.get(&LONG)?,
            ctx.robust.get(&LONG)?,
        )?;
        Ok(parts)
    }
}

/// `long_runs.csv`: the long runs' mean error per block of [`LONG_BLOCK`] trials (what the
/// claims R4 and Fig. 7's long panel are computed from), for both recipes.
pub(crate) fn write_long_runs(
    path: &Path,
    paper: &VariantResult,
    robust: &VariantResult,
) -> Result<(), Error> {
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(["recipe", "seed", "from_trial", "to_trial", "mean_error"])?;
        for (recipe, r) in [("paper", paper), ("robust", robust)] {
            for s in &r.seeds {
                for from in (0..s.errors.len()).step_by(LONG_BLOCK) {
                    let to = (from + LONG_BLOCK).min(s.errors.len());
                    csv.write_record([
                        recipe,
                        &s.seed.to_string(),
                        &from.to_string(),
                        &(to - 1).to_string(),
                        &mean_over(&s.errors, from, to).to_string(),
                    ])?;
                }
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}
