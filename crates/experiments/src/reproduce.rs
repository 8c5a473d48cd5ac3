//! `vmc reproduce`: the suites' variants run once each, then their claims, figures and report
//! sections put together into `learning_curve.csv`, `postures.csv`, `summary.json`, `report.md`
//! and the figures.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::Error;
use crate::output::{write_bytes, write_learning_curves, write_postures};
use crate::report::{self, Summary, VariantInfo};
use crate::study::{self, Variant};
use crate::suites::{Figure, Suite, redundancy};

/// What to reproduce and where.
#[derive(Clone, Debug)]
pub struct Options {
    /// The output directory.
    pub out: PathBuf,
    /// The directory holding the suites' config files (`redundant-5dof.toml`, ...).
    pub configs: PathBuf,
    /// Seeds `0 .. seeds`.
    pub seeds: u64,
    /// The suites to run.
    pub suites: Vec<Suite>,
}

/// The variants of `suites`, each run once: a variant two suites need (`new-5dof` is in the
/// redundancy and the ablation suite) belongs to both. Two variants of one name must be the same
/// variant. Checks that every variant a suite reads is among them.
pub fn variants_of(suites: &[Suite], configs: &Path) -> Result<Vec<Variant>, Error> {
    let mut all: Vec<Variant> = Vec::new();
    for &suite in suites {
        for v in suite.variants(configs)? {
            match all.iter_mut().find(|x| x.id == v.id) {
                None => all.push(v),
                Some(x) => {
                    if x.setup.config != v.setup.config || x.params != v.params {
                        return Err(Error::DuplicateVariant(v.id.to_string()));
                    }
                    x.suites.extend(v.suites);
                    x.posture_paths |= v.posture_paths;
                }
            }
        }
    }
    for &suite in suites {
        study::check_needs(suite.name(), &suite.needs(), &all)?;
    }
    Ok(all)
}

/// The whole reproduction: runs, files, figures and the claims. `total` is told the number of
/// trials to run, then `progress(k)` the trials done, in batches ([`crate::run::PROGRESS_EVERY`]).
pub fn reproduce(
    opts: &Options,
    total: &dyn Fn(u64),
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Summary, Error> {
    if opts.seeds == 0 {
        return Err(Error::Options("--seeds must be at least 1".into()));
    }
    std::fs::create_dir_all(&opts.out).map_err(|source| Error::Io {
        action: "create",
        path: opts.out.clone(),
        source,
    })?;
    let seeds: Vec<u64> = (0..opts.seeds).collect();
    let variants = variants_of(&opts.suites, &opts.configs)?;
    total(study::total_trials(&variants, &seeds));
    let results = study::run_all(&variants, &seeds, progress)?;

    let mut claims = Vec::new();
    let mut figures: Vec<Figure> = Vec::new();
    let mut fig2 = Vec::new();
    let mut sections = Vec::new();
    for &suite in &opts.suites {
        claims.extend(suite.claims(&results)?);
        fig2.extend(suite.fig2_panel(&results)?);
        figures.extend(suite.figures(&results)?);
        sections.extend(suite.report_section(&results)?);
    }
    if opts.suites.contains(&Suite::Redundancy) {
        write_postures(
            &opts.out.join("postures.csv"),
            results.get(&redundancy::NEW_5DOF)?,
        )?;
    }
    if !fig2.is_empty() {
        const FILE: &str = "fig2_learning_curve.svg";
        figures.push(Figure {
            file: FILE,
            caption: "Fig. 2: error vs trial, median and 10-90% band over seeds.".into(),
            svg: figures::learning_curves(&fig2)
                .map_err(|source| Error::Figure { file: FILE, source })?,
        });
    }
    // Figures are numbered in the order the report shows them.
    figures.sort_by_key(|f| f.file);
    for f in &figures {
        write_bytes(&opts.out.join(f.file), f.svg.as_bytes())?;
    }
    claims.sort_by_key(|c| claim_order(&c.id));
    write_learning_curves(&opts.out.join("learning_curve.csv"), &results)?;

    let mut config = BTreeMap::new();
    for v in variants.iter().filter(|v| v.change.is_empty()) {
        config
            .entry(config_file(v))
            .or_insert(v.setup.config.clone());
    }
    let summary = Summary {
        claims,
        variants: variants
            .iter()
            .map(|v| VariantInfo {
                suites: v.suites.clone(),
                name: v.id.to_string(),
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
    let captions: Vec<(&str, String)> = figures.into_iter().map(|f| (f.file, f.caption)).collect();
    write_bytes(
        &opts.out.join("report.md"),
        report::render(&summary, &results, &captions, &sections).as_bytes(),
    )?;
    Ok(summary)
}

/// The config file a variant was loaded from.
fn config_file(v: &Variant) -> String {
    format!("{}.toml", v.setup.config.name)
}

/// `C2` < `C4a` < `C10a`: by number, then by the whole id.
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
