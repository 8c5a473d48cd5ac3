//! `report.md` and `summary.json`: the claims table, the figures, the error of every variant,
//! the suites' own sections, the counters and the parameters.

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::Serialize;
use visuomotor::Rule;

use crate::catalogue::landmarks::{LATE, REPORT};
use crate::claims::Claim;
use crate::format::{level, num, pct, trials};
use crate::study::Results;
use runs::config::Config;
use runs::measure::LEVEL;
use runs::stats::{Spread, median};

/// What a variant is, in `summary.json`.
#[derive(Serialize)]
pub struct VariantInfo {
    /// Its suites (one run serves all).
    pub suites: Vec<&'static str>,
    /// Its name (the `variant` column of the learning-curve files).
    pub name: String,
    /// The config file it comes from.
    pub config: String,
    /// The learning rule.
    pub rule: Rule,
    /// What differs from the config file (empty: nothing but the rule).
    pub change: String,
    /// The seeds it ran on.
    pub seeds: Vec<u64>,
    /// The trials of each run.
    pub trials: u64,
    /// Whether its per-trial errors are in the learning-curve files.
    pub curves: bool,
}

/// The per-trial learning-curve files, in `summary.json`.
#[derive(Serialize)]
pub struct CurvesInfo {
    /// The files: the paper's rule's, then the robust recipe's (if run).
    pub files: Vec<&'static str>,
    /// Their columns, in order: one row per variant, seed and trial; errors are fractions of
    /// `D`, NaN where the target was not seen.
    pub columns: [&'static str; 5],
    /// How the two error columns are stored: `float32` (Parquet) or float64 (CSV).
    pub errors: &'static str,
}

/// `summary.json`.
#[derive(Serialize)]
pub struct Summary {
    /// The claims table, the paper's rule (`learning_curve.parquet`).
    pub claims: Vec<Claim>,
    /// The same claims for the robust recipe (`learning_curve_robust.parquet`).
    pub claims_robust: Vec<Claim>,
    /// Claims for the adaptive recipe (`configs/adaptive-5dof.toml`), where a suite runs it.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub claims_adaptive: Vec<Claim>,
    /// The robust recipe's remedies (`configs/robust-5dof.toml`), added to every variant of
    /// the suites judged twice.
    pub robust_remedies: Option<visuomotor::Remedies>,
    /// The variants run, in the order of the learning-curve files.
    pub variants: Vec<VariantInfo>,
    /// The config files used, by file name, as parsed (variants' changes are in `variants`).
    pub config: BTreeMap<String, Config>,
    /// The per-trial learning-curve files, if written.
    pub curves: Option<CurvesInfo>,
    /// The seeds, `0 .. N`.
    pub seeds: u64,
    /// Whether the verdicts are judged: a run of fewer than [`JUDGED_FROM`] seeds is a smoke
    /// test, whose numbers are shown but whose verdicts are not.
    pub judged: bool,
    /// The commit of the code that produced the files (`git rev-parse HEAD`), or `unknown`.
    pub commit: String,
}

impl Summary {
    /// The claims table's rows: every claim id once, in table order, with its claim for the
    /// paper's rule, the robust recipe and the adaptive recipe (`None`: not run for it).
    pub fn claim_rows(&self) -> Vec<[Option<&Claim>; 3]> {
        let recipes = [&self.claims, &self.claims_robust, &self.claims_adaptive];
        let mut ids: Vec<&str> = recipes
            .iter()
            .flat_map(|claims| claims.iter().map(|c| c.id.as_str()))
            .collect();
        ids.sort_by_key(|id| crate::claims::table_order(id));
        ids.dedup();
        ids.into_iter()
            .map(|id| recipes.map(|claims| claims.iter().find(|c| c.id == id)))
            .collect()
    }
}

/// The fewest seeds whose verdicts are judged (a run of 2 seeds is a smoke test).
pub const JUDGED_FROM: u64 = 10;

/// A claim's numbers in the claims table: median, 10-90%, seeds passing, verdict (in a smoke
/// run, the verdict the median would get, marked as not judged).
fn claim_cells(c: &Claim, judged: bool) -> String {
    let measured = match &c.reading {
        Some(words) => format!("{} ({words})", num(c.measured)),
        None => num(c.measured),
    };
    // A share of seeds, or a value over all seeds at once, has no band over seeds.
    let values = c.per_seed.is_empty() || c.per_seed.iter().any(|x| !x.is_nan());
    let band = if c.p10.is_nan() && c.p90.is_nan() && values {
        "none: one value over the seeds".to_owned()
    } else {
        format!("{} .. {}", num(c.p10), num(c.p90))
    };
    format!(
        "{measured} | {band} | {} | **{}**",
        c.seeds_passing.map_or_else(
            || format!("one value over {}", c.seeds),
            |n| format!("{n}/{}", c.seeds)
        ),
        match (judged, c.pass) {
            (true, true) => "pass",
            (true, false) => "FAIL",
            (false, true) => "not judged (pass)",
            (false, false) => "not judged (fail)",
        }
    )
}

/// Renders the report: the claims (for the paper's rule and the robust recipe), the `figures`
/// written (file, caption), the error of every variant, the suites' `sections`, the counters
/// and the configs.
pub fn render(
    summary: &Summary,
    results: &Results,
    robust: &Results,
    figures: &[(&str, String)],
    sections: &[String],
) -> String {
    let mut s = String::new();
    preamble(&mut s, summary);
    claims_section(&mut s, summary);
    let _ = writeln!(s, "\n## Figures\n");
    for (f, caption) in figures {
        let _ = writeln!(s, "![{caption}]({f})\n\n{caption}\n");
    }
    errors_section(&mut s, results, robust);
    for section in sections {
        let _ = writeln!(s);
        s.push_str(section);
    }
    counters_section(&mut s, results, robust);
    parameters_section(&mut s, summary);
    s
}

/// The title, where the numbers come from and, in a smoke run, that its verdicts are not judged.
fn preamble(s: &mut String, summary: &Summary) {
    let seeds = summary.seeds;
    let _ = writeln!(s, "# Reproduction report\n");
    let _ = writeln!(
        s,
        "Martinetz, Ritter & Schulten, *Learning of Visuomotor-Coordination of a Robot Arm with \
         Redundant Degrees of Freedom*. Produced by `cargo xtask reproduce` at commit `{}`, \
         seeds 0..{} ({} seeds). Every number below is measured in this run; every threshold \
         was fixed before the first run that tested it and is judged on the median over seeds.\n",
        summary.commit,
        seeds.saturating_sub(1),
        seeds
    );
    if !summary.judged {
        let _ = writeln!(
            s,
            "**A smoke run:** {seeds} seeds are too few to judge a claim on (at least \
             {JUDGED_FROM}); the numbers are shown, the verdicts are not judged. The committed \
             analysis (`docs/reproduction/README.md`) is of the default 20-seed run, not of this one.\n"
        );
    }
}

/// The claims table for each recipe, the failing ids and where the learning curves are.
fn claims_section(s: &mut String, summary: &Summary) {
    let adaptive = !summary.claims_adaptive.is_empty();
    claims_intro(s, adaptive);
    claims_rows(s, summary, adaptive);
    failing_notes(s, summary);
    if let Some(c) = &summary.curves {
        let files: Vec<String> = c.files.iter().map(|f| format!("`{f}`")).collect();
        let _ = writeln!(
            s,
            "\nThe per-trial learning curves: {} (the paper's rule, then the robust recipe), \
             one row per variant, seed and trial, columns `{}` (errors as fractions of `D`, \
             NaN where the target was not seen; stored as {}).",
            files.join(" and "),
            c.columns.join("`, `"),
            c.errors
        );
    }
}

/// The claims section's heading, what it judges, and the table's header (with a third group of
/// columns when the adaptive recipe ran).
fn claims_intro(s: &mut String, adaptive: bool) {
    let _ = writeln!(s, "## Claims\n");
    let _ = writeln!(
        s,
        "Each claim is judged twice: for the paper's rule (the default of every config) and for \
         the robust recipe, every variant learnt with `[learning.remedies]` of \
         `configs/robust-5dof.toml` added. Median, 10-90% over seeds, seeds passing (the mean \
         and every seed's value are in `summary.json`). R1, R3 and R4 (each also as `-t`, on \
         the test protocol) and the T-rows are the project's own targets; a share is the share of seeds, a worst value the worst seed's.\n"
    );
    if adaptive {
        let _ = writeln!(
            s,
            "The A-rows are judged a third time, for the adaptive recipe (`configs/adaptive-5dof.toml`: the robust recipe with `[learning.remedies.adapt]`), where the adaptation suite runs it.\n"
        );
    }
    let _ = writeln!(
        s,
        "| id | the paper | measured as | threshold | paper's rule: median | 10-90% | seeds passing | verdict | robust recipe: median | 10-90% | seeds passing | verdict |{}",
        if adaptive {
            " adaptive recipe: median | 10-90% | seeds passing | verdict |"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|{}",
        if adaptive { "---|---|---|---|" } else { "" }
    );
}

/// One row per claim id, in table order, with each recipe's cells ("not run" where it was not).
fn claims_rows(s: &mut String, summary: &Summary, adaptive: bool) {
    for [paper, robust, adapted] in summary.claim_rows() {
        let Some(c) = paper.or(robust).or(adapted) else {
            continue;
        };
        let cells = |twin: Option<&Claim>| {
            twin.map_or_else(
                || "not run | | |".to_owned(),
                |t| claim_cells(t, summary.judged),
            )
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} {} | {} | {} |{}",
            c.id,
            c.statement,
            c.metric,
            c.direction.symbol(),
            num(c.threshold),
            cells(paper),
            cells(robust),
            if adaptive {
                format!(" {} |", cells(adapted))
            } else {
                String::new()
            }
        );
    }
}

/// Which claims fail for each recipe, and where the analysis is.
fn failing_notes(s: &mut String, summary: &Summary) {
    for (recipe, claims) in [
        ("the paper's rule", &summary.claims),
        ("the robust recipe", &summary.claims_robust),
        ("the adaptive recipe", &summary.claims_adaptive),
    ] {
        let failing: Vec<&str> = claims
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.id.as_str())
            .collect();
        if summary.judged && !failing.is_empty() {
            let _ = writeln!(
                s,
                "\nFailing for {recipe} ({}): {}.",
                failing.len(),
                failing.join(", ")
            );
        }
    }
    if summary.judged && summary.claims.iter().any(|c| !c.pass) {
        let _ = writeln!(
            s,
            "\nThe analysis of the committed run's failures is in `docs/reproduction/README.md`; \
             the seed-by-seed values are in `summary.json` (`per_seed`)."
        );
    }
}

/// The error of every variant at the landmarks (both recipes), and in metres.
fn errors_section(s: &mut String, results: &Results, robust: &Results) {
    let _ = writeln!(s, "## Error by variant\n");
    let _ = writeln!(
        s,
        "Error at trial t: the mean of the per-trial error `|x - x_f| / D` over trials t-50 .. t+49 (`docs/method.md`, *Measures*), per seed; then median [10%, 90%] over seeds. `D` is the work space's longest edge.\n"
    );
    error_table(s, results);
    if !robust.0.is_empty() {
        let _ = writeln!(s, "\n### The same variants, robust recipe\n");
        error_table(s, robust);
    }
    let _ = writeln!(
        s,
        "\nIn metres, multiply by D; as a fraction of the arm's total link length, multiply by D / L:\n"
    );
    for r in results.iter() {
        let c = &r.variant.setup.config;
        let d = c.work_space.linear_dimension();
        let l = r.variant.setup.arm.total_length();
        let m = median(&r.errors_at(LATE));
        let _ = writeln!(
            s,
            "- {}: D = {d:.4} m, L = {l:.4} m; median error at {LATE} = {:.2} mm = {} of L",
            r.variant.id,
            1000.0 * d * m,
            pct(m * d / l)
        );
    }
}

/// The learner's counters summed over seeds, for both recipes.
fn counters_section(s: &mut String, results: &Results, robust: &Results) {
    let _ = writeln!(s, "\n## Counters (summed over seeds)\n");
    let _ = writeln!(
        s,
        "Trials of a frozen drift run after the drift's start only reach (the gross and the fine move, learning off: `Corrections::PAPER`): they \
         are neither learning trials nor counted here.\n"
    );
    counters(s, results);
    if !robust.0.is_empty() {
        let _ = writeln!(
            s,
            "\nThe robust recipe (a probe move is a second arm movement):\n"
        );
        counters(s, robust);
    }
}

/// Every config file used, as parsed.
fn parameters_section(s: &mut String, summary: &Summary) {
    let _ = writeln!(s, "\n## Parameters\n");
    for (name, config) in &summary.config {
        let _ = writeln!(
            s,
            "`{name}`, as parsed (the file itself says where each value comes from):\n"
        );
        let _ = writeln!(
            s,
            "```toml\n{}```\n",
            toml::to_string(config).unwrap_or_default()
        );
    }
}

/// The error of every variant at the report's landmarks.
fn error_table(s: &mut String, results: &Results) {
    let level = level();
    let mut header = String::from("| variant | seeds |");
    for t in REPORT {
        let _ = write!(header, " t={t} |");
    }
    let _ = writeln!(
        s,
        "{header} mean at {LATE} | trials to {level} (median) | seeds below {level} at {LATE} |"
    );
    let _ = writeln!(s, "|---|---{}|---|---|---|", "|---".repeat(REPORT.len()));
    for r in results.iter() {
        let mut row = format!("| {} | {} |", r.variant.id, seed_range(r));
        for &t in &REPORT {
            let e = Spread::of(&r.errors_at(t));
            let _ = write!(row, " {} [{}, {}] |", pct(e.median), pct(e.p10), pct(e.p90));
        }
        let late = r.errors_at(LATE);
        let below = late.iter().filter(|&&e| e < LEVEL).count();
        let _ = writeln!(
            row,
            " {} | {} | {}/{} |",
            pct(Spread::of(&late).mean),
            trials(median(&r.trials_to_level())),
            below,
            r.seeds.len()
        );
        s.push_str(&row);
    }
}

/// `0..19`: the seeds of a variant (consecutive by construction).
fn seed_range(r: &crate::study::VariantResult) -> String {
    match (r.seeds.first(), r.seeds.last()) {
        (Some(a), Some(b)) => format!("{}..{}", a.seed, b.seed),
        _ => "none".into(),
    }
}

/// The learner's counters, summed over seeds.
fn counters(s: &mut String, results: &Results) {
    let _ = writeln!(
        s,
        "| variant | learning trials | eq. (3) skipped | target unseen | gross move unseen | fine move unseen | eq. (5) non-finite | probe moves |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for r in results.iter() {
        let sum =
            |f: fn(&visuomotor::Stats) -> u64| r.seeds.iter().map(|x| f(&x.stats)).sum::<u64>();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.variant.id,
            sum(|x| x.trials),
            sum(|x| x.a_updates_skipped),
            sum(|x| x.unseen_target),
            sum(|x| x.unseen_gross),
            sum(|x| x.unseen_fine),
            sum(|x| x.theta_updates_skipped),
            sum(|x| x.probe_moves)
        );
    }
}
