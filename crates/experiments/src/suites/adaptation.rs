//! The adaptation suite: the changes a robot meets long after it learnt, and whether the map
//! follows them. Each change (the paper's tool pickup, the slow camera pan, a sudden camera bump,
//! a joint's zero shifted, a late pickup, a tool twice as long) runs with four recipes: the
//! paper's rule, the robust recipe, the adaptive recipe (the robust recipe with
//! `[learning.remedies.adapt]` of `configs/adaptive-5dof.toml`) and a frozen map (the robust
//! recipe with learning off from the change on). Each seed is tested on the held-out targets
//! through the change. Three long runs of an unchanging world (the robust recipe, the adaptive
//! one, and the adaptive one under 0.3 px of pixel noise) count the detector's false alarms and
//! what the remedy costs where nothing changes.

use std::fmt::Write;
use std::path::Path;

use figures::{Band, CurvePanel};
use runs::config::{Config, Drift, Eye, JointOffset, Setup};
use runs::stats::Spread;
use stereo_vision::Retina;
use visuomotor::{LearningParams, Remedies};

use super::{Context, Figure, Parts, Suite};
use crate::Error;
use crate::catalogue::{
    ADAPTIVE_CONFIG, CAMERA_DRIFT_CONFIG, LONG_FACTOR, LONG_SEEDS, RECOVERED, ROBUST_CONFIG,
    TOOL_CONFIG, load,
};
use crate::claims::{Claim, Direction, Row, claim};
use crate::format::{band_of, pct_sig as pct, trials};
use crate::measures::{drift_errors, pickup};
use crate::study::{Results, SeedSet, Variant, VariantId, VariantResult};

/// The suite's name in output files.
pub const NAME: &str = "adaptation";

/// The corrections the test errors are read after.
const K: usize = 3;
/// The camera bump: degrees about the camera's vertical axis, at once.
const BUMP_DEG: f64 = 3.0;
/// The joint whose zero shifts (the shoulder's elevation) and by how much, radians.
const OFFSET_JOINT: usize = 1;
const OFFSET_RAD: f64 = 0.05;
/// The late pickup, in multiples of the tool config's run length.
const LATE_FACTOR: u64 = 5;
/// The pixels and noise of the noisy unchanging run.
const PIXELS: u32 = 640;
const NOISE_PX: f64 = 0.3;
/// Test recovery: the test error back within this factor of its level before the change.
const BACK_WITHIN: f64 = 1.2;

/// The changes, in table order: `(key, what changes)`.
const CHANGES: [(&str, &str); 6] = [
    ("pickup", "the tool pickup (C4)"),
    ("pan", "the slow camera pan (C10a)"),
    ("bump", "a sudden camera bump"),
    ("offset", "a joint's zero shifted"),
    ("late", "a late tool pickup"),
    ("tool10", "a tool twice as long"),
];
/// The recipes of each change, in table order.
const RECIPES: [&str; 4] = ["paper", "robust", "adaptive", "frozen"];
/// The unchanging long runs: `(key, what)`.
const QUIET: [(&str, &str); 3] = [
    ("robust", "the robust recipe"),
    ("adaptive", "the adaptive recipe"),
    (
        "adaptive-noisy",
        "the adaptive recipe, 0.3 px of pixel noise",
    ),
];

fn change_id(change: &str, recipe: &str) -> VariantId {
    VariantId::made(format!("adapt-{change}-{recipe}"))
}

fn quiet_id(key: &str) -> VariantId {
    VariantId::made(format!("adapt-quiet-{key}"))
}

/// Every variant the suite reads.
fn ids() -> Vec<VariantId> {
    let mut ids: Vec<VariantId> = CHANGES
        .iter()
        .flat_map(|(c, _)| RECIPES.iter().map(move |r| change_id(c, r)))
        .collect();
    ids.extend(QUIET.iter().map(|(q, _)| quiet_id(q)));
    ids
}

/// The robust recipe's remedies and the adaptive recipe's, from their configs; the adaptive
/// config must be the robust one but for its name and `[learning.remedies.adapt]`.
fn recipes(configs: &Path) -> Result<(Remedies, Remedies), Error> {
    let robust = load(configs, ROBUST_CONFIG)?.config;
    let mut adaptive = load(configs, ADAPTIVE_CONFIG)?.config;
    let missing = || Error::MissingTable {
        file: ADAPTIVE_CONFIG.into(),
        table: "learning.remedies.adapt",
    };
    let adaptive_remedies = adaptive.learning.remedies.clone().ok_or_else(missing)?;
    adaptive_remedies.adapt.ok_or_else(missing)?;
    if let Some(r) = adaptive.learning.remedies.as_mut() {
        r.adapt = None;
    }
    adaptive.name.clone_from(&robust.name);
    if adaptive != robust {
        return Err(Error::Recipe {
            file: ADAPTIVE_CONFIG.into(),
            paper: ROBUST_CONFIG,
        });
    }
    let robust_remedies = robust.learning.remedies.ok_or(Error::MissingTable {
        file: ROBUST_CONFIG.into(),
        table: "learning.remedies",
    })?;
    Ok((robust_remedies, adaptive_remedies))
}

/// A change's world: its config and the trial it happens on.
fn change_config(configs: &Path, change: &str) -> Result<(Config, u64), Error> {
    let tool = load(configs, TOOL_CONFIG)?.config;
    let pan = load(configs, CAMERA_DRIFT_CONFIG)?.config;
    let tool_at = |c: &Config| c.tool.map(|t| t.at_trial);
    let drift_at = |c: &Config| c.drift.map(|d| d.from_trial);
    let missing = |file: &str, table| Error::MissingTable {
        file: file.into(),
        table,
    };
    let (mut c, at) = match change {
        "pickup" | "late" | "tool10" => {
            let at = tool_at(&tool).ok_or_else(|| missing(TOOL_CONFIG, "tool"))?;
            (tool, at)
        }
        _ => {
            let at = drift_at(&pan).ok_or_else(|| missing(CAMERA_DRIFT_CONFIG, "drift"))?;
            (pan, at)
        }
    };
    let at = match change {
        "bump" => {
            let d = c.drift.as_mut().expect("read above");
            d.over_trials = 1;
            d.camera_turn_deg = BUMP_DEG;
            at
        }
        "offset" => {
            c.drift = None;
            c.joint_offset = Some(JointOffset {
                at_trial: at,
                joint: OFFSET_JOINT,
                radians: OFFSET_RAD,
            });
            at
        }
        "late" => {
            let t = c.tool.as_mut().expect("read above");
            let after = c.trials - at;
            t.at_trial = LATE_FACTOR * c.trials;
            c.trials = t.at_trial + after;
            t.at_trial
        }
        "tool10" => {
            let t = c.tool.as_mut().expect("read above");
            t.extra_fraction *= 2.0;
            at
        }
        _ => at,
    };
    Ok((c, at))
}

/// The checkpoints of a change at trial `at` in a run of `trials`: just before it, then
/// densely after it.
fn checkpoints(at: u64, trials: u64) -> Vec<u64> {
    [
        0, 1, 20, 50, 100, 200, 300, 500, 750, 1000, 1500, 2000, 3000, 5000,
    ]
    .iter()
    .map(|d| at + d)
    .filter(|&t| t <= trials)
    .collect()
}

fn validated(config: Config, id: &VariantId) -> Result<Setup, Error> {
    Ok(config.validate(Path::new(&format!("{id}")))?)
}

/// A variant of the suite from its validated setup.
fn variant(id: VariantId, setup: Setup, params: LearningParams, change: String) -> Variant {
    Variant {
        suites: vec![NAME],
        id,
        setup,
        params,
        posture_paths: false,
        change,
        seeds: SeedSet::Reported,
        diagnose: false,
        curves: false,
        test_at: Vec::new(),
    }
}

/// The suite's variants: each change with each recipe, and the unchanging long runs.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let (robust, adaptive) = recipes(configs)?;
    let mut v = Vec::new();
    for (change, what) in CHANGES {
        let (base, at) = change_config(configs, change)?;
        for recipe in RECIPES {
            let id = change_id(change, recipe);
            let mut config = base.clone();
            config.learning.remedies = match recipe {
                "paper" => None,
                "adaptive" => Some(adaptive.clone()),
                _ => Some(robust.clone()),
            };
            if recipe == "frozen" {
                match config.drift.as_mut() {
                    Some(d) => d.freeze = true,
                    None => {
                        config.drift = Some(Drift {
                            from_trial: at,
                            over_trials: 1,
                            camera: Eye::Left,
                            camera_turn_deg: 0.0,
                            base_height_fraction: 0.0,
                            freeze: true,
                        });
                    }
                }
            }
            let trials = config.trials;
            let params = config.learning.clone();
            let setup = validated(config, &id)?;
            let change = format!("{what} at trial {at}, {recipe}");
            v.push(variant(id, setup, params, change).tested_at(checkpoints(at, trials)));
        }
    }
    let quiet = load(configs, ROBUST_CONFIG)?.config;
    for (key, what) in QUIET {
        let id = quiet_id(key);
        let mut config = quiet.clone();
        config.trials *= LONG_FACTOR;
        if key != "robust" {
            config.learning.remedies = Some(adaptive.clone());
        }
        if key == "adaptive-noisy" {
            config.cameras.retina = Some(Retina {
                pixels: PIXELS,
                noise_px: NOISE_PX,
                marker_radius: None,
            });
        }
        let (short, long) = (quiet.trials, config.trials);
        let params = config.learning.clone();
        let setup = validated(config, &id)?;
        let change = format!("{what}, an unchanging world, {long} trials");
        let mut q = variant(id, setup, params, change);
        q.seeds = SeedSet::FirstReported(LONG_SEEDS);
        v.push(q.tested_at([short, long]));
    }
    Ok(v)
}

/// The trial of a variant's change.
fn change_at(r: &VariantResult) -> u64 {
    let c = &r.variant.setup.config;
    c.tool
        .map(|t| t.at_trial)
        .or(c.joint_offset.map(|o| o.at_trial))
        .or(c.drift.map(|d| d.from_trial))
        .expect("a change")
}

/// Per seed, trials from the change until the 100-trial mean training error is back within
/// 1.2x the 500 trials before it (C4b's measure).
fn recovery(r: &VariantResult) -> Vec<f64> {
    let at = change_at(r) as usize;
    r.per_seed(|s| pickup(&s.errors, at).recovery)
}

/// Per seed, the pan's error ratio: its last 1000 trials over the 1000 before it (C10a).
fn pan_ratio(r: &VariantResult) -> Vec<f64> {
    let d = r.variant.setup.config.drift.expect("a drift run");
    r.per_seed(|s| {
        let (before, last) = drift_errors(&s.errors, &d);
        last / before
    })
}

/// Per seed, the test error after `k` corrections at `after` over just before the change.
fn test_ratio(r: &VariantResult, after: u64, k: usize) -> Vec<f64> {
    let at = change_at(r);
    let (a, b) = (r.test_errors_at(after, k), r.test_errors_at(at, k));
    a.iter().zip(&b).map(|(x, y)| x / y).collect()
}

/// The checkpoint a change's test ratio is read at: one trial after a sudden change (T4), the
/// end of a slow one (T10).
fn ratio_at(r: &VariantResult) -> u64 {
    match r.variant.setup.config.drift {
        Some(d) if d.over_trials > 1 => d.from_trial + d.over_trials,
        _ => change_at(r) + 1,
    }
}

/// Per seed, trials from the change to the first checkpoint whose test error after
/// [`K`] corrections is back within [`BACK_WITHIN`] x its level just before (infinite: never).
fn test_recovery(r: &VariantResult) -> Vec<f64> {
    let at = change_at(r);
    let d = r.variant.setup.config.work_space.linear_dimension();
    r.seeds
        .iter()
        .map(|s| {
            let Some(t) = &s.test else {
                return f64::NAN;
            };
            let Some(before) = t.at(at).map(|c| c.at(K).median_m / d) else {
                return f64::NAN;
            };
            t.checkpoints
                .iter()
                .filter(|c| c.trial > at)
                .find(|c| c.at(K).median_m / d <= BACK_WITHIN * before)
                .map_or(f64::INFINITY, |c| (c.trial - at) as f64)
        })
        .collect()
}

/// Per seed, the adaptation episodes begun.
fn episodes(r: &VariantResult) -> Vec<f64> {
    r.per_seed(|s| s.adaptation.map_or(0.0, |a| a.episodes as f64))
}

/// Per seed, the worst of the adaptive long run's median, 90th percentile and worst held-out
/// target over the robust long run's, at the end.
fn quiet_cost(adaptive: &VariantResult, robust: &VariantResult) -> Vec<f64> {
    let end = adaptive.variant.setup.config.trials;
    let of = |r: &VariantResult, f: fn(&runs::test_protocol::Errors) -> f64| {
        r.at_checkpoint(end, |c| f(c.at(K)))
    };
    let fs: [fn(&runs::test_protocol::Errors) -> f64; 3] =
        [|e| e.median_m, |e| e.p90_m, |e| e.worst_m];
    let ratios: Vec<Vec<f64>> = fs
        .iter()
        .map(|&f| {
            let (a, b) = (of(adaptive, f), of(robust, f));
            a.iter().zip(&b).map(|(x, y)| x / y).collect()
        })
        .collect();
    // A seed with a ratio that cannot be measured is NaN, and fails.
    (0..ratios[0].len())
        .map(|i| {
            let all: Vec<f64> = ratios.iter().map(|r| r[i]).collect();
            if all.iter().any(|x| x.is_nan()) {
                f64::NAN
            } else {
                all.into_iter().fold(f64::NEG_INFINITY, f64::max)
            }
        })
        .collect()
}

/// The suite's rows of the claims table, in the order it makes them: the project's targets for
/// the adaptive recipe, fixed before its first run on the reported seeds.
pub(crate) const CLAIMS: &[Row] = &[
    Row::median("A1", 300.0, Direction::AtMost),
    Row::share_below("A2", 1001.0, 0.9),
    Row::median("A3", 1.5, Direction::AtMost),
    Row::median("A4k1", 2.0, Direction::AtMost),
    Row::median("A4k3", 2.0, Direction::AtMost),
    Row::median("A10k1", 1.5, Direction::AtMost),
    Row::median("A10k3", 1.5, Direction::AtMost),
    Row::median("A5", 500.0, Direction::AtMost),
    Row::share_below("A6", 2001.0, 0.94),
    Row::median("A7", 500.0, Direction::AtMost),
    Row::share_below("A8", 2001.0, 0.94),
    Row::median("A9", 500.0, Direction::AtMost),
    Row::median("A11", 1000.0, Direction::AtMost),
    Row::median("A12", 0.00002, Direction::AtMost),
    Row::every_seed("A13", 1.5, Direction::AtMost),
    Row::every_seed("A14", 1.2, Direction::AtMost),
    Row::every_seed("A15", 0.0, Direction::AtMost),
    Row::every_seed("A16", 0.0, Direction::AtMost),
];

/// The claims of `recipe`: the changes' rows for each recipe, and for the adaptive one the rows
/// of the unchanging world too.
pub fn claims(results: &Results, recipe: &str) -> Result<Vec<Claim>, Error> {
    let get = |change: &str| results.get(&change_id(change, recipe));
    let (pick, pan) = (get("pickup")?, get("pan")?);
    let recovered = format!(
        "trials from the change until the 100-trial mean error is within {RECOVERED} x the 500 before it (C4b's measure)"
    );
    let back = format!(
        "trials from the change to the first checkpoint whose test error after {K} corrections is within {BACK_WITHIN} x its level just before"
    );
    let c =
        |id, statement: &str, metric: &str, values| claim(CLAIMS, id, statement, metric, values);
    let mut claims = vec![
        c(
            "A1",
            "the map recovers from the tool pickup in at most 300 trials",
            &recovered,
            recovery(pick),
        )?,
        c(
            "A2",
            "... and in at most 1000 on 45 of 50 seeds",
            &format!("share of seeds with {recovered} at most 1000"),
            recovery(pick),
        )?,
        c(
            "A3",
            "it follows the slow camera pan within 1.5x (C10a)",
            "mean error over the pan's last 1000 trials / the 1000 before it",
            pan_ratio(pan),
        )?,
        c(
            "A4k1",
            "the test error one trial after the pickup within 2x of before (T4, k = 1)",
            "median test error after 1 correction one trial after the pickup / just before",
            test_ratio(pick, ratio_at(pick), 1),
        )?,
        c(
            "A4k3",
            "... after 3 corrections (T4, k = 3)",
            "the same after 3 corrections",
            test_ratio(pick, ratio_at(pick), K),
        )?,
        c(
            "A10k1",
            "the test error at the pan's end within 1.5x of its start (T10, k = 1)",
            "median test error after 1 correction at the pan's end / at its start",
            test_ratio(pan, ratio_at(pan), 1),
        )?,
        c(
            "A10k3",
            "... after 3 corrections (T10, k = 3)",
            "the same after 3 corrections",
            test_ratio(pan, ratio_at(pan), K),
        )?,
        c(
            "A5",
            &format!(
                "after a sudden {BUMP_DEG}-degree camera bump the test error is back within 500 trials"
            ),
            &back,
            test_recovery(get("bump")?),
        )?,
        c(
            "A6",
            "... within 2000 on 47 of 50 seeds",
            &format!("share of seeds with {back} at most 2000"),
            test_recovery(get("bump")?),
        )?,
        c(
            "A7",
            &format!(
                "after a joint's zero shifts by {OFFSET_RAD} rad the test error is back within 500 trials"
            ),
            &back,
            test_recovery(get("offset")?),
        )?,
        c(
            "A8",
            "... within 2000 on 47 of 50 seeds",
            &format!("share of seeds with {back} at most 2000"),
            test_recovery(get("offset")?),
        )?,
        c(
            "A9",
            "a late tool pickup recovered within 500 trials",
            &recovered,
            recovery(get("late")?),
        )?,
        c(
            "A11",
            "a tool twice as long recovered within 1000 trials",
            &recovered,
            recovery(get("tool10")?),
        )?,
    ];
    if recipe != "adaptive" {
        return Ok(claims);
    }
    let (quiet, quiet_robust) = (
        results.get(&quiet_id("adaptive"))?,
        results.get(&quiet_id("robust"))?,
    );
    let short = quiet.variant.setup.config.trials / LONG_FACTOR;
    let long = quiet.variant.setup.config.trials;
    claims.extend([
        c(
            "A12",
            "nothing lost where nothing changes: three corrections still reach within 0.002% of D (T20)",
            &format!(
                "median test error after {K} corrections at t={short} (fraction of D), an unchanging world"
            ),
            quiet.test_errors_at(short, K),
        )?,
        c(
            "A13",
            &format!("... and the map stays learnt over {long} trials (R4)"),
            &format!(
                "median test error after {K} corrections at t={long} / at t={short}, the worst seed"
            ),
            {
                let (a, b) = (
                    quiet.test_errors_at(long, K),
                    quiet.test_errors_at(short, K),
                );
                a.iter().zip(&b).map(|(x, y)| x / y).collect()
            },
        )?,
        c(
            "A14",
            "... its median, 90th percentile and worst held-out target within 1.2x of the robust recipe's",
            &format!(
                "the largest of the three ratios adaptive / robust at t={long}, after {K} corrections, the worst seed"
            ),
            quiet_cost(quiet, quiet_robust),
        )?,
        c(
            "A15",
            &format!("no false alarm in {long} trials of an unchanging world"),
            "adaptation episodes begun, the worst seed",
            episodes(quiet),
        )?,
        c(
            "A16",
            &format!("... nor under {NOISE_PX} px of pixel noise ({PIXELS} px retinas)"),
            "the same, noisy cameras",
            episodes(results.get(&quiet_id("adaptive-noisy"))?),
        )?,
    ]);
    Ok(claims)
}

/// The median [10%, 90%] of `xs` over seeds, as `show` writes a value.
fn band(xs: &[f64], show: fn(f64) -> String) -> String {
    band_of(&Spread::of(xs), show)
}

fn ratio_words(x: f64) -> String {
    format!("{x:.2}")
}

/// The section: per change, each recipe's recovery and test ratios; the unchanging runs.
fn section(results: &Results) -> Result<String, Error> {
    let mut s = String::from("## Lifelong adaptation\n\n");
    let _ = writeln!(
        s,
        "Each change with the paper's rule, the robust recipe, the adaptive recipe \
         (`{ADAPTIVE_CONFIG}`) and a frozen map (the robust recipe, learning off from the \
         change on). Training recovery: C4b's measure (trials until the 100-trial mean is within \
         {RECOVERED}x the 500 trials before the change); the test ratio: the median test error \
         after {K} corrections one trial after a sudden change, or at the end of the pan, over \
         just before; test recovery: trials to the first checkpoint within {BACK_WITHIN}x of \
         before (for the sudden changes; the pan has its ratio instead). Median [10%, 90%] over \
         seeds.\n"
    );
    let _ = writeln!(
        s,
        "| change | recipe | training recovery | test ratio, k = 1 | test ratio, k = {K} | test recovery, k = {K} | pan ratio | episodes |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for (change, what) in CHANGES {
        for recipe in RECIPES {
            let r = results.get(&change_id(change, recipe))?;
            // A slow change has no moment to recover from: its ratio over the pan instead.
            let (recovered, back, pan) = if change == "pan" {
                (String::new(), String::new(), band(&pan_ratio(r), ratio_words))
            } else {
                (
                    band(&recovery(r), trials),
                    band(&test_recovery(r), trials),
                    String::new(),
                )
            };
            let _ = writeln!(
                s,
                "| {what} | {recipe} | {recovered} | {} | {} | {back} | {pan} | {} |",
                band(&test_ratio(r, ratio_at(r), 1), ratio_words),
                band(&test_ratio(r, ratio_at(r), K), ratio_words),
                band(&episodes(r), |x| format!("{x:.0}")),
            );
        }
    }
    let _ = writeln!(
        s,
        "\nUnchanging world, seeds 0..{}: the held-out targets after {K} corrections at the end, \
         and the episodes each seed began.\n",
        LONG_SEEDS - 1
    );
    let _ = writeln!(
        s,
        "| run | median | 90th percentile | worst | episodes per seed |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (key, what) in QUIET {
        let r = results.get(&quiet_id(key))?;
        let end = r.variant.setup.config.trials;
        let d = r.variant.setup.config.work_space.linear_dimension();
        let at = |f: fn(&runs::test_protocol::Errors) -> f64| {
            band(&r.at_checkpoint(end, |c| f(c.at(K)) / d), pct)
        };
        let counts: Vec<String> = episodes(r).iter().map(|e| format!("{e:.0}")).collect();
        let _ = writeln!(
            s,
            "| {what} | {} | {} | {} | {} |",
            at(|e| e.median_m),
            at(|e| e.p90_m),
            at(|e| e.worst_m),
            counts.join(", ")
        );
    }
    Ok(s)
}

/// Fig. 11: each change's test error after [`K`] corrections through the change, per recipe.
fn figure(results: &Results) -> Result<Figure, Error> {
    const FILE: &str = "fig11_adaptation.svg";
    let mut panels = Vec::new();
    for (change, what) in CHANGES {
        let mut bands = Vec::new();
        for recipe in RECIPES {
            let r = results.get(&change_id(change, recipe))?;
            let at = change_at(r);
            let spreads: Vec<(f64, Spread)> = r
                .variant
                .test_at
                .iter()
                .map(|&t| ((t - at) as f64, Spread::of(&r.test_errors_at(t, K))))
                .collect();
            bands.push(Band {
                label: recipe.into(),
                trials: spreads.iter().map(|(t, _)| *t).collect(),
                median: spreads.iter().map(|(_, s)| s.median).collect(),
                p10: spreads.iter().map(|(_, s)| s.p10).collect(),
                p90: spreads.iter().map(|(_, s)| s.p90).collect(),
            });
        }
        panels.push(CurvePanel {
            title: what.into(),
            bands,
            markers: Vec::new(),
        });
    }
    Ok(Figure {
        file: FILE,
        caption: format!(
            "Fig. 11: the held-out test error after {K} corrections through each change (0: just before it), per recipe; median and 10-90% band over seeds."
        ),
        svg: figures::learning_curves_against(&panels, "trials since the change")
            .map_err(|source| runs::Error::Figure { file: FILE, source })?,
    })
}

/// The adaptation suite.
pub struct Adaptation;

impl Suite for Adaptation {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "adaptation"
    }
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error> {
        variants(configs)
    }
    fn needs(&self) -> Vec<VariantId> {
        ids()
    }
    /// The suite brings its own recipes.
    fn judged_twice(&self) -> bool {
        false
    }
    fn claim_rows(&self) -> &'static [Row] {
        CLAIMS
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        Ok(Parts {
            claims: claims(ctx.paper, "paper")?,
            claims_robust: claims(ctx.paper, "robust")?,
            claims_adaptive: claims(ctx.paper, "adaptive")?,
            section: Some(section(ctx.paper)?),
            figures: vec![figure(ctx.paper)?],
            ..Parts::default()
        })
    }
}
