//! The suites: named variants (a setup and a learning rule) run over many seeds in parallel.
//!
//! Jobs are independent and collected in a fixed order, so the results are the same bytes on
//! any number of threads.

use rayon::prelude::*;
use visuomotor::{LearningParams, Rule, Stats};

use crate::config::Setup;
use crate::run::{self, PosturePath};

/// The number of targets on the diagonal posture path (spec §4).
pub const PATH_POINTS: usize = 50;

/// The error level of "trials to 1%" (claims C8, C9 and the report).
pub const LEVEL: f64 = 0.01;

/// A setup learnt with one set of parameters, under a name used in every output file.
#[derive(Clone, Debug)]
pub struct Variant {
    /// The suites the variant belongs to (`redundancy`, `tool_pickup`, ...): one run serves all
    /// of them, and its rows are written once per suite.
    pub suites: Vec<&'static str>,
    /// The variant's name (`new-5dof`, `old-5dof`, ...).
    pub name: String,
    /// The world and the map.
    pub setup: Setup,
    /// How it learns.
    pub params: LearningParams,
    /// Whether to measure posture paths (Fig. 3) on this variant.
    pub posture_paths: bool,
    /// What differs from the config file the variant was loaded from (empty: nothing but the
    /// rule, which the name says).
    pub change: String,
}

impl Variant {
    /// The variant of `setup` with its config's learning parameters and `rule`.
    pub fn with_rule(suite: &'static str, name: &str, setup: &Setup, rule: Rule) -> Self {
        let params = LearningParams {
            rule,
            ..setup.config.learning.clone()
        };
        Self {
            suites: vec![suite],
            name: name.into(),
            setup: setup.clone(),
            params,
            posture_paths: false,
            change: String::new(),
        }
    }
}

/// The three posture paths of a run (Fig. 3).
#[derive(Clone, Debug)]
pub struct Paths {
    /// The network at initialisation.
    pub initial: PosturePath,
    /// The trained network.
    pub trained: PosturePath,
    /// The model-based reference (resolved-rate IK from the trained network's first posture).
    pub pseudo_inverse: PosturePath,
}

/// What one seed of a variant produced.
#[derive(Clone, Debug)]
pub struct SeedResult {
    /// The seed.
    pub seed: u64,
    /// Per-trial error after the fine move, fraction of `D`.
    pub errors: Vec<f64>,
    /// Per-trial error after the gross move, fraction of `D`.
    pub errors_gross: Vec<f64>,
    /// The first trial whose error (spec §4 window) is at most [`LEVEL`], if any (measured in
    /// the seed's parallel job: it reads the whole run).
    pub trials_to_level: Option<usize>,
    /// Lattice smoothness (mean `|theta_r - theta_r'|` over neighbours) at start.
    pub smoothness_start: f64,
    /// The same at the end.
    pub smoothness_end: f64,
    /// The network's counters at the end.
    pub stats: Stats,
    /// Posture paths, where the variant asks for them.
    pub paths: Option<Paths>,
}

/// All seeds of one variant.
#[derive(Clone, Debug)]
pub struct VariantResult {
    /// The variant.
    pub variant: Variant,
    /// One result per seed, in seed order.
    pub seeds: Vec<SeedResult>,
}

/// Runs one seed of a variant.
pub fn run_seed(
    variant: &Variant,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<SeedResult> {
    let setup = &variant.setup;
    let trials = setup.config.trials;
    let run = run::train(setup, variant.params.clone(), seed, trials, progress)?;
    let paths = if variant.posture_paths {
        let initial = run::network_path(setup, &run.initial, PATH_POINTS);
        let trained = run::network_path(setup, &run.trained, PATH_POINTS);
        // The reference starts where the trained map starts (or, if the map cannot reach the
        // first target, where it first can), so that the two paths are comparable.
        let finite = |p: &&Vec<f64>| p.iter().all(|x| x.is_finite());
        let start = trained
            .postures
            .iter()
            .chain(&initial.postures)
            .find(finite)
            .cloned()
            .unwrap_or_else(|| vec![0.0; setup.arm.joint_count()]);
        let pseudo_inverse = run::pseudo_inverse_path(setup, &start, PATH_POINTS).map_err(|e| {
            anyhow::anyhow!("{}: seed {seed}: pseudo-inverse path: {e}", variant.name)
        })?;
        Some(Paths {
            initial,
            trained,
            pseudo_inverse,
        })
    } else {
        None
    };
    Ok(SeedResult {
        seed,
        smoothness_start: run.initial.lattice_smoothness(),
        smoothness_end: run.trained.lattice_smoothness(),
        stats: *run.trained.stats(),
        trials_to_level: run::trials_to(&run.errors, LEVEL),
        errors: run.errors,
        errors_gross: run.errors_gross,
        paths,
    })
}

/// Runs every variant on every seed, in parallel; results in the order given.
pub fn run_all(
    variants: &[Variant],
    seeds: &[u64],
    progress: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<Vec<VariantResult>> {
    let jobs: Vec<(usize, u64)> = (0..variants.len())
        .flat_map(|v| seeds.iter().map(move |&s| (v, s)))
        .collect();
    let results: Vec<SeedResult> = jobs
        .par_iter()
        .map(|&(v, s)| run_seed(&variants[v], s, progress))
        .collect::<anyhow::Result<_>>()?;
    // Jobs are variant-major, so each variant's seeds are one consecutive run of results.
    let mut results = results.into_iter();
    Ok(variants
        .iter()
        .map(|variant| VariantResult {
            variant: variant.clone(),
            seeds: results.by_ref().take(seeds.len()).collect(),
        })
        .collect())
}

/// The results of the variant named `name`.
pub fn find<'a>(results: &'a [VariantResult], name: &str) -> anyhow::Result<&'a VariantResult> {
    results
        .iter()
        .find(|r| r.variant.name == name)
        .ok_or_else(|| anyhow::anyhow!("variant {name} missing"))
}

/// The total number of trials `run_all` will run (for a progress bar).
pub fn total_trials(variants: &[Variant], seeds: &[u64]) -> u64 {
    variants.iter().map(|v| v.setup.config.trials).sum::<u64>() * seeds.len() as u64
}
