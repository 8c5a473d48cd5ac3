//! `vmc reproduce`: the suites, their output files, the figures and the claims table.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde::Serialize;

use crate::ablations;
use crate::claims::{self, Claim};
use crate::config::{Config, Setup};
use crate::output::{write_atomic, write_bytes};
use crate::report;
use crate::run::error_at;
use crate::stats::{median, quantile};
use crate::suites::{self, Variant, VariantResult, find};
use figures::{Band, CurvePanel, PostureStage};
use visuomotor::Rule;

/// A suite of the reproduction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Suite {
    /// The 5-joint arm vs the 3-joint arm, new vs old rule: C1, C2, C3, C6, C7, C11.
    Redundancy,
    /// The tool pickup at trial 7000, new vs old rule: C4, C5.
    ToolPickup,
    /// Old vs new rule, sharing A, slow drift (C8, C9, C10), eq. (5) readings, output rates,
    /// sensitivity and other bodies.
    Ablations,
}

impl Suite {
    /// The suite's name in output files.
    pub fn name(self) -> &'static str {
        match self {
            Suite::Redundancy => "redundancy",
            Suite::ToolPickup => "tool_pickup",
            Suite::Ablations => ablations::SUITE,
        }
    }

    /// Every suite, in the order they run.
    pub const ALL: [Suite; 3] = [Suite::Redundancy, Suite::ToolPickup, Suite::Ablations];
}

/// What to reproduce and where.
#[derive(Clone, Debug)]
pub struct Options {
    /// The output directory.
    pub out: PathBuf,
    /// The directory holding `redundant-5dof.toml`, `three-link.toml`, `tool-pickup.toml`,
    /// `camera-drift.toml` and `base-drift.toml`.
    pub configs: PathBuf,
    /// Seeds `0 .. seeds`.
    pub seeds: u64,
    /// The suites to run.
    pub suites: Vec<Suite>,
}

/// What a variant is, in `summary.json`.
#[derive(Serialize)]
pub struct VariantInfo {
    /// Its suites (one run serves all).
    pub suites: Vec<&'static str>,
    /// Its name (the `variant` column of `learning_curve.csv`).
    pub name: String,
    /// The config file it comes from.
    pub config: String,
    /// The learning rule.
    pub rule: Rule,
    /// What differs from the config file (empty: nothing but the rule).
    pub change: String,
}

/// `summary.json`.
#[derive(Serialize)]
pub struct Summary {
    /// The claims table.
    pub claims: Vec<Claim>,
    /// The variants run, in the order of `learning_curve.csv`.
    pub variants: Vec<VariantInfo>,
    /// The config files used, by file name, as parsed (variants' changes are in `variants`).
    pub config: std::collections::BTreeMap<String, Config>,
    /// The seeds, `0 .. N`.
    pub seeds: u64,
    /// The commit of the code that produced the files (`git rev-parse HEAD`), or `unknown`.
    pub commit: String,
}

fn load(configs: &Path, name: &str) -> anyhow::Result<Setup> {
    Ok(Config::load(&configs.join(name))?)
}

/// The variants of a suite.
pub fn variants(suite: Suite, configs: &Path) -> anyhow::Result<Vec<Variant>> {
    Ok(match suite {
        Suite::Redundancy => {
            let five = load(configs, "redundant-5dof.toml")?;
            let three = load(configs, "three-link.toml")?;
            let s = suite.name();
            let mut new5 = Variant::with_rule(s, "new-5dof", &five, Rule::New);
            new5.posture_paths = true;
            vec![
                new5,
                Variant::with_rule(s, "old-5dof", &five, Rule::Old),
                Variant::with_rule(s, "new-3dof", &three, Rule::New),
                Variant::with_rule(s, "old-3dof", &three, Rule::Old),
            ]
        }
        Suite::ToolPickup => {
            let tool = load(configs, "tool-pickup.toml")?;
            if tool.config.tool.is_none() {
                bail!("tool-pickup.toml has no [tool] table");
            }
            let s = suite.name();
            vec![
                Variant::with_rule(s, "new-5dof-tool", &tool, Rule::New),
                Variant::with_rule(s, "old-5dof-tool", &tool, Rule::Old),
            ]
        }
        Suite::Ablations => ablations::variants(configs)?,
    })
}

/// The variants of `suites`, each run once: a variant two suites need (`new-5dof` is in the
/// redundancy and the ablation suite) belongs to both. Two variants of one name must be the same
/// variant.
pub fn variants_of(suites: &[Suite], configs: &Path) -> anyhow::Result<Vec<Variant>> {
    let mut all: Vec<Variant> = Vec::new();
    for &suite in suites {
        for v in variants(suite, configs)? {
            match all.iter_mut().find(|x| x.name == v.name) {
                None => all.push(v),
                Some(x) => {
                    if x.setup.config != v.setup.config || x.params != v.params {
                        bail!("two different variants are both named {}", v.name);
                    }
                    x.suites.extend(v.suites);
                    x.posture_paths |= v.posture_paths;
                }
            }
        }
    }
    Ok(all)
}

/// The whole reproduction: runs, files, figures and the claims. `total` is told the number of
/// trials to run, then `progress(k)` the trials done, in batches ([`crate::run::PROGRESS_EVERY`]).
pub fn reproduce(
    opts: &Options,
    total: &dyn Fn(u64),
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<Summary> {
    if opts.seeds == 0 {
        bail!("--seeds must be at least 1");
    }
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("cannot create {}", opts.out.display()))?;
    let seeds: Vec<u64> = (0..opts.seeds).collect();
    let variants_all = variants_of(&opts.suites, &opts.configs)?;
    total(suites::total_trials(&variants_all, &seeds));
    let results = suites::run_all(&variants_all, &seeds, progress)?;

    let mut claims = Vec::new();
    let mut panels = Vec::new();
    let mut figures_written: Vec<(&str, &str)> = Vec::new();
    if opts.suites.contains(&Suite::Redundancy) {
        let new5 = find(&results, "new-5dof")?;
        claims.extend(claims::redundancy(new5, find(&results, "new-3dof")?));
        panels.push(curve_panel(
            "5 vs 3 joints, new vs old rule",
            &results,
            "redundancy",
            &[],
        ));
        write_postures(&opts.out.join("postures.csv"), new5)?;
        draw_postures(&opts.out.join("fig3_postures.svg"), new5)?;
        draw_setup(&opts.out.join("fig1_setup.svg"), new5)?;
        figures_written.push(FIG1);
    }
    if opts.suites.contains(&Suite::ToolPickup) {
        let new = find(&results, "new-5dof-tool")?;
        let at = new.variant.setup.config.tool.expect("checked").at_trial as usize;
        claims.extend(claims::tool_pickup(
            new,
            find(&results, "old-5dof-tool")?,
            at,
        ));
        panels.push(curve_panel(
            "tool pickup",
            &results,
            "tool_pickup",
            &[(at as f64, "tool pickup".into())],
        ));
    }
    if !panels.is_empty() {
        let svg = figures::learning_curves(&panels)?;
        write_bytes(&opts.out.join("fig2_learning_curve.svg"), svg.as_bytes())?;
        figures_written.push(FIG2);
    }
    if opts.suites.contains(&Suite::Redundancy) {
        figures_written.push(FIG3);
    }
    let mut ablation_report = None;
    if opts.suites.contains(&Suite::Ablations) {
        claims.extend(ablations::claims(&results)?);
        let panels = ablations::curve_panels(&results, &|r| band(r, 0))?;
        let svg = figures::learning_curves(&panels)?;
        write_bytes(&opts.out.join("fig4_ablations.svg"), svg.as_bytes())?;
        let panels = ablations::drift_panels(&results, &band)?;
        let svg = figures::learning_curves(&panels)?;
        write_bytes(&opts.out.join("fig5_drift.svg"), svg.as_bytes())?;
        let svg = figures::sensitivity(
            "sensitivity: final error of the 5-joint arm, new rule",
            "final error (% of work-space size)",
            &ablations::sensitivity_rows(&results)?,
        )?;
        write_bytes(&opts.out.join("fig6_sensitivity.svg"), svg.as_bytes())?;
        figures_written.extend([FIG4, FIG5, FIG6]);
        ablation_report = Some(ablations::report(&results)?);
    }
    claims.sort_by_key(|c| claim_order(&c.id));
    write_learning_curves(&opts.out.join("learning_curve.csv"), &results)?;

    let mut config = std::collections::BTreeMap::new();
    for v in variants_all.iter().filter(|v| v.change.is_empty()) {
        config
            .entry(config_file(v))
            .or_insert(v.setup.config.clone());
    }
    let summary = Summary {
        claims,
        variants: variants_all
            .iter()
            .map(|v| VariantInfo {
                suites: v.suites.clone(),
                name: v.name.clone(),
                config: config_file(v),
                rule: v.params.rule,
                change: v.change.clone(),
            })
            .collect(),
        config,
        seeds: opts.seeds,
        commit: commit(),
    };
    write_bytes(
        &opts.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    write_bytes(
        &opts.out.join("report.md"),
        report::render(
            &summary,
            &results,
            &figures_written,
            ablation_report.as_deref(),
        )
        .as_bytes(),
    )?;
    Ok(summary)
}

/// The figures, with their captions in `report.md`.
const FIG1: (&str, &str) = (
    "fig1_setup.svg",
    "Fig. 1: the arm, the cameras and the work space (side and top view).",
);
const FIG2: (&str, &str) = (
    "fig2_learning_curve.svg",
    "Fig. 2: error vs trial, median and 10-90% band over seeds.",
);
const FIG3: (&str, &str) = (
    "fig3_postures.svg",
    "Fig. 3: postures along the work-space diagonal, initial, trained and pseudo-inverse reference (the median seed by error at t=6000).",
);
const FIG4: (&str, &str) = (
    "fig4_ablations.svg",
    "Fig. 4: ablations, error vs trial: old vs new rule and A to the winner alone (C8, C9); the readings of eq. (5) and one shared eps/sigma; other bodies.",
);
const FIG5: (&str, &str) = (
    "fig5_drift.svg",
    "Fig. 5: slow miscalibration after 10 000 trials of training (C10): learning on vs frozen.",
);
const FIG6: (&str, &str) = (
    "fig6_sensitivity.svg",
    "Fig. 6: sensitivity: the final error (mean of the last 100 trials) with one parameter at 0.5x, 1x and 2x its default.",
);

/// The config file a variant was loaded from.
fn config_file(v: &Variant) -> String {
    format!("{}.toml", v.setup.config.name)
}

fn claim_order(id: &str) -> (u32, String) {
    let digits: String = id
        .chars()
        .skip(1)
        .take_while(char::is_ascii_digit)
        .collect();
    (digits.parse().unwrap_or(u32::MAX), id.to_owned())
}

fn commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".into())
}

/// The learning curves of a suite's variants: the spec's windowed error every 50 trials.
fn curve_panel(
    title: &str,
    results: &[VariantResult],
    suite: &str,
    markers: &[(f64, String)],
) -> CurvePanel {
    let bands = results
        .iter()
        .filter(|r| r.variant.suites.contains(&suite))
        .map(|r| band(r, 0))
        .collect();
    CurvePanel {
        title: title.into(),
        bands,
        markers: markers.to_vec(),
    }
}

/// A variant's learning curve from trial `from` on: the spec's windowed error every 50 trials,
/// median and 10-90% over seeds.
fn band(r: &VariantResult, from: usize) -> Band {
    let trials = r.variant.setup.config.trials as usize;
    let from = from.min(trials - 1);
    let ts: Vec<usize> = (from..trials).step_by(50).chain([trials - 1]).collect();
    // Per t, the seeds' windowed errors, computed once for all three quantiles.
    let per_t: Vec<Vec<f64>> = ts
        .iter()
        .map(|&t| r.seeds.iter().map(|s| error_at(&s.errors, t)).collect())
        .collect();
    let at = |q: f64| -> Vec<f64> { per_t.iter().map(|xs| quantile(xs, q)).collect() };
    Band {
        label: r.variant.name.clone(),
        trials: ts.iter().map(|&t| t as f64).collect(),
        median: at(0.5),
        p10: at(0.1),
        p90: at(0.9),
    }
}

/// Seeds whose rows are formatted at once, in parallel, before they are written in order:
/// bounds the memory held (about 0.5 MB per seed of 10 000 trials).
const CSV_BATCH: usize = 16;

fn write_learning_curves(path: &Path, results: &[VariantResult]) -> anyhow::Result<()> {
    use rayon::prelude::*;
    use std::io::Write;
    // Variant by variant, suite by suite, seed by seed.
    let runs: Vec<(&str, &VariantResult, &suites::SeedResult)> = results
        .iter()
        .flat_map(|r| {
            r.variant
                .suites
                .iter()
                .flat_map(move |&suite| r.seeds.iter().map(move |s| (suite, r, s)))
        })
        .collect();
    write_atomic(path, |w| {
        let mut header = csv::Writer::from_writer(Vec::new());
        header.write_record(["suite", "variant", "seed", "trial", "error", "error_gross"])?;
        w.write_all(&header.into_inner()?)?;
        for batch in runs.chunks(CSV_BATCH) {
            let parts = batch
                .par_iter()
                .map(|&(suite, r, s)| learning_curve_rows(suite, r, s))
                .collect::<anyhow::Result<Vec<_>>>()?;
            for part in parts {
                w.write_all(&part)?;
            }
        }
        Ok(())
    })
}

/// One seed's rows of `learning_curve.csv`, for `suite`.
fn learning_curve_rows(
    suite: &str,
    r: &VariantResult,
    s: &suites::SeedResult,
) -> anyhow::Result<Vec<u8>> {
    let mut csv = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::with_capacity(48 * s.errors.len()));
    let seed = s.seed.to_string();
    for (t, (e, g)) in s.errors.iter().zip(&s.errors_gross).enumerate() {
        csv.write_record([
            suite,
            &r.variant.name,
            &seed,
            &t.to_string(),
            &e.to_string(),
            &g.to_string(),
        ])?;
    }
    Ok(csv.into_inner()?)
}

fn write_postures(path: &Path, v: &VariantResult) -> anyhow::Result<()> {
    let n = v.variant.setup.arm.joint_count();
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        let mut header: Vec<String> = ["seed", "stage", "k", "x", "y", "z", "error"]
            .map(String::from)
            .to_vec();
        header.extend((0..n).map(|j| format!("theta_{j}")));
        csv.write_record(&header)?;
        for s in &v.seeds {
            let paths = s.paths.as_ref().expect("posture paths measured");
            for (stage, p) in [
                ("initial", &paths.initial),
                ("trained", &paths.trained),
                ("pseudo_inverse", &paths.pseudo_inverse),
            ] {
                for (k, ((x, e), theta)) in
                    p.targets.iter().zip(&p.errors).zip(&p.postures).enumerate()
                {
                    let mut row = vec![
                        s.seed.to_string(),
                        stage.into(),
                        k.to_string(),
                        x.x.to_string(),
                        x.y.to_string(),
                        x.z.to_string(),
                        e.to_string(),
                    ];
                    row.extend(theta.iter().map(f64::to_string));
                    csv.write_record(&row)?;
                }
            }
        }
        csv.flush()?;
        Ok(())
    })
}

/// The seed whose error at t=6000 is the median one (ties to the lower seed): the run the
/// posture figures show, so that they are neither the best nor the worst case.
pub fn representative_seed(v: &VariantResult) -> usize {
    let e: Vec<f64> = v.seeds.iter().map(|s| error_at(&s.errors, 6000)).collect();
    let m = median(&e);
    (0..e.len())
        .min_by(|&a, &b| (e[a] - m).abs().total_cmp(&(e[b] - m).abs()))
        .unwrap_or(0)
}

fn draw_postures(path: &Path, v: &VariantResult) -> anyhow::Result<()> {
    let s = &v.seeds[representative_seed(v)];
    let paths = s.paths.as_ref().expect("posture paths measured");
    let arm = &v.variant.setup.arm;
    let stage = |title: String, p: &crate::run::PosturePath| PostureStage {
        title,
        // A target the map could not reach (unseen) has no posture to draw.
        postures: p
            .postures
            .iter()
            .filter(|t| t.iter().all(|x| x.is_finite()))
            .map(|t| arm.joint_positions(t))
            .collect(),
    };
    let stages = [
        stage(format!("initial (seed {})", s.seed), &paths.initial),
        stage(
            format!("trained, {} trials", v.variant.setup.config.trials),
            &paths.trained,
        ),
        stage("pseudo-inverse reference".into(), &paths.pseudo_inverse),
    ];
    let svg = figures::posture_paths(&stages, v.variant.setup.work_space_corners())?;
    write_bytes(path, svg.as_bytes())?;
    Ok(())
}

fn draw_setup(path: &Path, v: &VariantResult) -> anyhow::Result<()> {
    let setup = &v.variant.setup;
    let s = &v.seeds[representative_seed(v)];
    let paths = s.paths.as_ref().expect("posture paths measured");
    let mid = paths.trained.postures.len() / 2;
    let eyes = &setup.eyes;
    let look = |d: &stereo_vision::CameraDescription| glam::DVec3::from_array(d.look_at);
    let desc = eyes.description();
    let fig = figures::Setup {
        arm: setup.arm.joint_positions(&paths.trained.postures[mid]),
        cameras: vec![
            ("camera 1".into(), eyes.left.position(), look(&desc.left)),
            ("camera 2".into(), eyes.right.position(), look(&desc.right)),
        ],
        work_space: setup.work_space_corners(),
    };
    write_bytes(path, figures::setup(&fig)?.as_bytes())?;
    Ok(())
}
