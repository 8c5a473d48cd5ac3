//! `vmc reproduce`: the suites' variants run once each, then every suite's parts (claims,
//! figures, report section, files) put together with the learning curves, `summary.json` and
//! `report.md`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use runs::config::Config;
use runs::files::write_bytes;
use visuomotor::Remedies;

use crate::Error;
use crate::catalogue::{FIVE_JOINT_CONFIG, ROBUST_CONFIG};
use crate::claims::{check_rows, check_rows_covered, table_order};
use crate::curves::{self, CurveFormat, write_learning_curves};
use crate::report::{self, Summary, VariantInfo};
use crate::study::{self, Results, Variant};
use crate::suites::{Context, Figure, Parts, Suite};

/// What to reproduce and where.
#[derive(Clone)]
pub struct Options {
    /// The output directory.
    pub out: PathBuf,
    /// The directory holding the suites' config files (`redundant-5dof.toml`, ...).
    pub configs: PathBuf,
    /// Seeds `0 .. seeds`.
    pub seeds: u64,
    /// The suites to run.
    pub suites: Vec<&'static dyn Suite>,
    /// The per-trial learning curves' format, if they are written (`learning_curve.parquet`
    /// and `learning_curve_robust.parquet`, about 43 MB each for 20 seeds; as CSV about 400 MB
    /// each).
    pub curves: Option<CurveFormat>,
}

/// The variants of `suites`, each run once: a variant two suites need (`new-5dof` is in the
/// redundancy and the ablation suite) belongs to both. Two variants of one name must be the same
/// variant. Checks that every variant a suite reads is among them.
pub fn variants_of(suites: &[&dyn Suite], configs: &Path) -> Result<Vec<Variant>, Error> {
    let mut all: Vec<Variant> = Vec::new();
    for suite in suites {
        for v in suite.variants(configs)? {
            match all.iter_mut().find(|x| x.id == v.id) {
                None => all.push(v),
                Some(x) => {
                    if x.setup.config != v.setup.config || x.params != v.params {
                        return Err(Error::DuplicateVariant(v.id.to_string()));
                    }
                    let (at, suites) = (v.test_at, v.suites);
                    *x = x.clone().tested_at(at);
                    x.suites.extend(suites);
                    x.posture_paths |= v.posture_paths;
                    x.diagnose |= v.diagnose;
                }
            }
        }
    }
    for suite in suites {
        study::check_needs(suite.name(), &suite.needs(), &all)?;
    }
    Ok(all)
}

/// The robust recipe's remedies, from `configs/robust-5dof.toml`, which must be the paper's
/// setup (`redundant-5dof.toml`) but for its name and `[learning.remedies]`.
pub fn robust_remedies(configs: &Path) -> Result<Remedies, Error> {
    let file = ROBUST_CONFIG;
    let paper = Config::load(&configs.join(FIVE_JOINT_CONFIG))?.config;
    let mut robust = Config::load(&configs.join(file))?.config;
    let remedies = robust.learning.remedies.take().ok_or(Error::MissingTable {
        file: file.into(),
        table: "learning.remedies",
    })?;
    robust.name.clone_from(&paper.name);
    if robust != paper {
        return Err(Error::Recipe {
            file: file.into(),
            paper: FIVE_JOINT_CONFIG,
        });
    }
    Ok(remedies)
}

/// The whole reproduction: runs, files, figures and the claims. `total(n)` is told the number
/// of steps to run (trials, then more when a suite starts work of its own), `progress(k)` the
/// steps done, in batches ([`runs::training::PROGRESS_EVERY`]).
///
/// The variants of every suite but the remedy candidates run twice: with the paper's rule, and
/// with the robust recipe ([`robust_remedies`]); each claim is judged for both.
pub fn reproduce(
    opts: &Options,
    more_work: &(dyn Fn(u64) + Sync),
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Summary, Error> {
    if opts.seeds == 0 {
        return Err(Error::Options("--seeds must be at least 1".into()));
    }
    runs::files::create_dir(&opts.out)?;
    let plan = Plan::of(opts)?;
    let _span = tracing::info_span!("reproduce", seeds = opts.seeds).entered();
    let (results, robust_results) = plan.run(opts, more_work, progress)?;
    let started = std::time::Instant::now();
    let ctx = Context {
        paper: &results,
        robust: &robust_results,
        robust_remedies: plan.robust.as_ref(),
        seeds: opts.seeds,
        configs: &opts.configs,
        out: &opts.out,
        more_work,
        progress,
    };
    // The curve files need only the runs: they are written while the suites measure (Goal
    // Babbling trains there), so that neither waits for the other.
    let robust_run = plan.robust.is_some();
    let (measured, curve_files) = rayon::join(
        || measure_suites(&ctx, &opts.suites),
        || write_curve_files(opts, &results, robust_run.then_some(&robust_results)),
    );
    let measured = measured?;
    let curve_files = curve_files?;
    let captions: Vec<(&str, String)> = measured
        .figures
        .iter()
        .map(|f| (f.file, f.caption.clone()))
        .collect();
    let sections = measured.sections.clone();
    let summary = summary_of(opts, plan, measured, curve_files);
    write_bytes(
        &opts.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    write_bytes(
        &opts.out.join("report.md"),
        report::render(&summary, &results, &robust_results, &captions, &sections).as_bytes(),
    )?;
    tracing::info!(
        seconds = started.elapsed().as_secs_f64(),
        out = %opts.out.display(),
        "measured and wrote every file"
    );
    Ok(summary)
}

/// The variants to run: every suite's, then the robust recipe's copies of those judged twice.
struct Plan {
    variants: Vec<Variant>,
    twice: Vec<Variant>,
    robust: Option<Remedies>,
}

impl Plan {
    fn of(opts: &Options) -> Result<Plan, Error> {
        let variants = variants_of(&opts.suites, &opts.configs)?;
        let robust = if opts.suites.iter().any(|s| s.judged_twice()) {
            Some(robust_remedies(&opts.configs)?)
        } else {
            None
        };
        let twice: Vec<Variant> = match &robust {
            None => Vec::new(),
            Some(r) => variants
                .iter()
                .filter(|v| {
                    opts.suites
                        .iter()
                        .any(|s| s.judged_twice() && v.suites.contains(&s.name()))
                })
                .map(|v| v.with_remedies(Some(r.clone())))
                .collect(),
        };
        for suite in &opts.suites {
            suite.check(&opts.configs)?;
        }
        Ok(Plan {
            variants,
            twice,
            robust,
        })
    }

    /// Every run of the plan: the paper's rule's results, then the robust recipe's.
    fn run(
        &self,
        opts: &Options,
        more_work: &(dyn Fn(u64) + Sync),
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<(Results, Results), Error> {
        let all: Vec<Variant> = self.variants.iter().chain(&self.twice).cloned().collect();
        let trials = study::total_trials(&all, opts.seeds);
        tracing::info!(
            suites = ?opts.suites.iter().map(|s| s.cli_name()).collect::<Vec<_>>(),
            variants = self.variants.len(),
            robust_variants = self.twice.len(),
            trials,
            configs = %opts.configs.display(),
            "planned"
        );
        more_work(trials);
        let started = std::time::Instant::now();
        let Results(mut ran) = study::run_all(&all, opts.seeds, progress)?;
        tracing::info!(
            seconds = started.elapsed().as_secs_f64(),
            "trained every variant"
        );
        let robust = Results(ran.split_off(self.variants.len()));
        let paper = Results(ran);
        for (recipe, rs) in [("paper", &paper), ("robust", &robust)] {
            for r in rs.iter() {
                let finals = r.final_errors();
                tracing::debug!(
                    recipe,
                    variant = %r.variant.id,
                    seeds = r.seeds.len(),
                    median_final_error = runs::stats::median(&finals),
                    below_level = finals.iter().filter(|&&e| e < runs::measure::LEVEL).count(),
                    "variant done"
                );
            }
        }
        Ok((paper, robust))
    }
}

/// `summary.json`: the claims, the variants and the configs they came from.
fn summary_of(
    opts: &Options,
    plan: Plan,
    measured: Measured,
    curve_files: Vec<&'static str>,
) -> Summary {
    let variants = &plan.variants;
    let mut config = BTreeMap::new();
    for v in variants.iter().filter(|v| v.change.is_empty()) {
        config
            .entry(config_file(v))
            .or_insert(v.setup.config.clone());
    }
    Summary {
        claims: measured.claims,
        claims_robust: measured.claims_robust,
        claims_adaptive: measured.claims_adaptive,
        robust_remedies: plan.robust,
        variants: variants
            .iter()
            .map(|v| VariantInfo {
                suites: v.suites.clone(),
                name: v.id.to_string(),
                config: config_file(v),
                rule: v.params.rule,
                change: v.change.clone(),
                seeds: v.seeds.seeds(opts.seeds),
                trials: v.setup.config.trials,
                curves: v.curves,
            })
            .collect(),
        config,
        curves: opts.curves.map(|format| report::CurvesInfo {
            files: curve_files,
            columns: curves::COLUMNS,
            errors: format.errors_stored_as(),
        }),
        seeds: opts.seeds,
        judged: opts.seeds >= report::JUDGED_FROM,
        commit: runs::maps::commit(),
    }
}

/// What the suites measured: the claims (sorted), the figures (written, in the report's order)
/// and the report's sections.
struct Measured {
    claims: Vec<crate::claims::Claim>,
    claims_robust: Vec<crate::claims::Claim>,
    claims_adaptive: Vec<crate::claims::Claim>,
    figures: Vec<Figure>,
    sections: Vec<String>,
}

/// Each suite's claims, figures, report section and files; the figures written.
fn measure_suites(ctx: &Context<'_>, suites: &[&'static dyn Suite]) -> Result<Measured, Error> {
    let (mut claims, mut claims_robust, mut claims_adaptive) = (Vec::new(), Vec::new(), Vec::new());
    let (mut figures, mut sections, mut fig2) = (Vec::<Figure>::new(), Vec::new(), Vec::new());
    for suite in suites {
        let started = std::time::Instant::now();
        let parts: Parts = suite.parts(ctx)?;
        if suite.judged_twice() {
            check_rows(suite.name(), suite.claim_rows(), &parts.claims)?;
            check_rows(suite.name(), suite.claim_rows(), &parts.claims_robust)?;
        } else {
            let made = [
                &parts.claims[..],
                &parts.claims_robust,
                &parts.claims_adaptive,
            ];
            check_rows_covered(suite.name(), suite.claim_rows(), &made)?;
        }
        tracing::info!(
            suite = suite.cli_name(),
            seconds = format_args!("{:.2}", started.elapsed().as_secs_f64()),
            "measured: claims, figures, report section and files"
        );
        claims.extend(parts.claims);
        claims_robust.extend(parts.claims_robust);
        claims_adaptive.extend(parts.claims_adaptive);
        figures.extend(parts.figures);
        sections.extend(parts.section);
        fig2.extend(parts.fig2_panel);
    }
    if !fig2.is_empty() {
        const FILE: &str = "fig2_learning_curve.svg";
        figures.push(Figure {
            file: FILE,
            caption: "Fig. 2: error vs trial, median and 10-90% band over seeds.".into(),
            svg: figures::learning_curves(&fig2)
                .map_err(|source| runs::Error::Figure { file: FILE, source })?,
        });
    }
    // Figures are numbered in the order the report shows them.
    figures.sort_by_key(|f| f.file);
    let drawn = std::time::Instant::now();
    for f in &figures {
        write_bytes(&ctx.out.join(f.file), f.svg.as_bytes())?;
    }
    tracing::info!(
        figures = figures.len(),
        seconds = format_args!("{:.2}", drawn.elapsed().as_secs_f64()),
        "wrote the figures"
    );
    claims.sort_by_key(|c| table_order(&c.id));
    claims_robust.sort_by_key(|c| table_order(&c.id));
    claims_adaptive.sort_by_key(|c| table_order(&c.id));
    Ok(Measured {
        claims,
        claims_robust,
        claims_adaptive,
        figures,
        sections,
    })
}

/// The learning-curve files of the paper's runs and, if they ran, of the robust recipe's, written
/// side by side; their names, in that order.
fn write_curve_files(
    opts: &Options,
    results: &Results,
    robust: Option<&Results>,
) -> Result<Vec<&'static str>, Error> {
    let Some(format) = opts.curves else {
        return Ok(Vec::new());
    };
    let write = |(robust_file, r): (bool, &Results)| {
        let file = format.file_name(robust_file);
        let started = std::time::Instant::now();
        tracing::info!(file, "writing the learning curves");
        write_learning_curves(&opts.out.join(file), r, format)?;
        tracing::info!(
            file,
            seconds = format_args!("{:.2}", started.elapsed().as_secs_f64()),
            "wrote the learning curves"
        );
        Ok::<_, Error>(file)
    };
    match robust {
        None => Ok(vec![write((false, results))?]),
        Some(robust) => {
            let (paper, robust) = rayon::join(|| write((false, results)), || write((true, robust)));
            Ok(vec![paper?, robust?])
        }
    }
}

/// The config file a variant was loaded from.
fn config_file(v: &Variant) -> String {
    format!("{}.toml", v.setup.config.name)
}
