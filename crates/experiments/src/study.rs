//! A study: named variants (a setup and a learning rule) run over many seeds in parallel.
//!
//! Jobs are independent and collected in a fixed order, so the results are the same bytes on
//! any number of threads.

use std::borrow::Cow;
use std::fmt;

use rayon::prelude::*;
use visuomotor::{LearningParams, Remedies, Rule, Stats};

use crate::Error;
use runs::config::Setup;
use runs::diagnose::{self, Diagnosis};
use runs::measure::{self, LEVEL, Paths, paths_of};
use runs::test_protocol::{Checkpoint, Plan, TestCurve, Tester};
use runs::training;

/// A variant's name: declared once, as a constant or by one function, by the suite that owns
/// the variant, and used by every measure that reads its results, so that a misspelt name
/// cannot compile; a suite that reads another suite's variant is checked before any run
/// ([`check_needs`]).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantId(Cow<'static, str>);

impl VariantId {
    /// A fixed name.
    pub const fn fixed(name: &'static str) -> Self {
        Self(Cow::Borrowed(name))
    }
    /// A name made at run time (e.g. one per sensitivity factor).
    pub fn made(name: String) -> Self {
        Self(Cow::Owned(name))
    }
    /// The name in output files (the `variant` column of the learning-curve files).
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for VariantId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// A setup learnt with one set of parameters, under a name used in every output file.
#[derive(Clone, Debug)]
pub struct Variant {
    /// The suites the variant belongs to (`redundancy`, `tool_pickup`, ...): one run serves all
    /// of them, and its rows are written once per suite.
    pub suites: Vec<&'static str>,
    /// The variant's name (`new-5dof`, `old-5dof`, ...).
    pub id: VariantId,
    /// The world and the map.
    pub setup: Setup,
    /// How it learns.
    pub params: LearningParams,
    /// Whether to measure posture paths (Fig. 3) on this variant.
    pub posture_paths: bool,
    /// What differs from the config file the variant was loaded from (empty: nothing but the
    /// rule, which the name says).
    pub change: String,
    /// The seeds it runs on.
    pub seeds: SeedSet,
    /// Whether to diagnose each seed's trained map ([`runs::diagnose`]: the collapsed share of
    /// `J_v A_s`, the map's order) against the model.
    pub diagnose: bool,
    /// Whether its per-trial errors go into the learning-curve file (the long runs and the
    /// remedy candidates write their own, smaller files).
    pub curves: bool,
    /// The checkpoints at which each seed's map is tested on the held-out targets
    /// ([`runs::test_protocol`]); empty: not tested.
    pub test_at: Vec<u64>,
}

/// The seeds a variant runs on, given the run's seed count `N` (`--seeds N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeedSet {
    /// The reported seeds `0 .. N`.
    Reported,
    /// The first reported seeds, `0 .. min(N, k)` (the long runs).
    FirstReported(u64),
    /// The development seeds `100 .. 100 + N`, never reported as a claim (remedy candidates).
    Development,
}

/// The first development seed: parameters and remedies are chosen on seeds from here on.
pub const FIRST_DEVELOPMENT_SEED: u64 = 100;

impl SeedSet {
    /// The seeds, for a run of `n` seeds.
    pub fn seeds(self, n: u64) -> Vec<u64> {
        match self {
            SeedSet::Reported => (0..n).collect(),
            SeedSet::FirstReported(k) => (0..n.min(k)).collect(),
            SeedSet::Development => (FIRST_DEVELOPMENT_SEED..FIRST_DEVELOPMENT_SEED + n).collect(),
        }
    }
}

impl Variant {
    /// The variant of `setup` with its config's learning parameters and `rule`.
    pub fn with_rule(suite: &'static str, id: VariantId, setup: &Setup, rule: Rule) -> Self {
        let params = LearningParams {
            rule,
            ..setup.config.learning.clone()
        };
        Self {
            suites: vec![suite],
            id,
            setup: setup.clone(),
            params,
            posture_paths: false,
            change: String::new(),
            seeds: SeedSet::Reported,
            diagnose: false,
            curves: true,
            test_at: Vec::new(),
        }
    }

    /// The same variant, also tested at `at` (merged with the checkpoints it has).
    pub fn tested_at(mut self, at: impl IntoIterator<Item = u64>) -> Self {
        self.test_at.extend(at);
        self.test_at.sort_unstable();
        self.test_at.dedup();
        self
    }

    /// The same variant learnt with `remedies` in place of its own (none for the paper's rule).
    pub fn with_remedies(&self, remedies: Option<Remedies>) -> Self {
        let mut v = self.clone();
        v.params.remedies = remedies;
        v
    }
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
    /// The first trial whose error (the windowed error of method.md) is at most [`LEVEL`], if any (measured in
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
    /// The trained map's diagnosis, where the variant asks for it.
    pub diagnosis: Option<Diagnosis>,
    /// The map's test curve, where the variant asks for it.
    pub test: Option<TestCurve>,
    /// The adaptation detector's state at the end ([`visuomotor::Remedies::adapt`]), where the
    /// variant learns with it.
    pub adaptation: Option<visuomotor::Adaptation>,
}

/// All seeds of one variant.
#[derive(Clone, Debug)]
pub struct VariantResult {
    /// The variant.
    pub variant: Variant,
    /// One result per seed, in seed order.
    pub seeds: Vec<SeedResult>,
}

impl VariantResult {
    /// One number per seed, in seed order.
    pub fn per_seed(&self, f: impl Fn(&SeedResult) -> f64) -> Vec<f64> {
        self.seeds.iter().map(f).collect()
    }

    /// The error (the windowed error of method.md) at trial `t`, per seed.
    pub fn errors_at(&self, t: usize) -> Vec<f64> {
        self.per_seed(|s| measure::error_at(&s.errors, t))
    }

    /// The final error (mean of the last 100 trials), per seed.
    pub fn final_errors(&self) -> Vec<f64> {
        self.per_seed(|s| measure::final_error(&s.errors))
    }

    /// The test curve of every seed (the variant must be tested).
    fn tests(&self) -> impl Iterator<Item = &TestCurve> {
        self.seeds
            .iter()
            .map(|s| s.test.as_ref().expect("a tested variant"))
    }

    /// `f` of each seed's checkpoint after `trial` trials (NaN where it was not tested then).
    pub fn at_checkpoint(&self, trial: u64, f: impl Fn(&Checkpoint) -> f64) -> Vec<f64> {
        self.tests()
            .map(|t| t.at(trial).map_or(f64::NAN, &f))
            .collect()
    }

    /// Each seed's median test error after `k` corrections at checkpoint `trial`, a fraction of
    /// `D`.
    pub fn test_errors_at(&self, trial: u64, k: usize) -> Vec<f64> {
        let d = self.variant.setup.config.work_space.linear_dimension();
        self.at_checkpoint(trial, |c| c.at(k).median_m / d)
    }

    /// Each seed's first checkpoint whose median test error after `k` corrections is at most
    /// `level` (a fraction of `D`); infinite if none.
    pub fn test_trials_to(&self, k: usize, level: f64) -> Vec<f64> {
        let d = self.variant.setup.config.work_space.linear_dimension();
        self.tests()
            .map(|t| {
                t.first_at_most(k, level * d)
                    .map_or(f64::INFINITY, |t| t as f64)
            })
            .collect()
    }

    /// Trials until the error (the windowed error of method.md) is at most [`LEVEL`], per seed; infinite if never.
    pub fn trials_to_level(&self) -> Vec<f64> {
        self.per_seed(|s| s.trials_to_level.map_or(f64::INFINITY, |t| t as f64))
    }
}

/// Every variant's results, in the order the variants were given.
#[derive(Clone, Debug)]
pub struct Results(pub Vec<VariantResult>);

impl Results {
    /// The results of variant `id`.
    pub fn get(&self, id: &VariantId) -> Result<&VariantResult, Error> {
        self.0
            .iter()
            .find(|r| r.variant.id == *id)
            .ok_or_else(|| Error::NotRun(id.to_string()))
    }

    /// Every variant's results, in order.
    pub fn iter(&self) -> std::slice::Iter<'_, VariantResult> {
        self.0.iter()
    }
}

/// Checks, before any run, that every variant `suite` reads is among `variants`.
pub fn check_needs(
    suite: &'static str,
    needs: &[VariantId],
    variants: &[Variant],
) -> Result<(), Error> {
    match needs
        .iter()
        .find(|id| !variants.iter().any(|v| v.id == **id))
    {
        None => Ok(()),
        Some(id) => Err(Error::MissingVariant {
            suite,
            variant: id.to_string(),
        }),
    }
}

/// Runs one seed of a variant.
pub fn run_seed(
    variant: &Variant,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<SeedResult, Error> {
    let setup = &variant.setup;
    let trials = setup.config.trials;
    let context = || format!("{}: seed {seed}", variant.id);
    let mut tester = (!variant.test_at.is_empty()).then(|| {
        let plan = Plan {
            at: variant.test_at.clone(),
            ..Plan::default_for(trials)
        };
        Tester::new(setup, plan, seed)
    });
    let run = training::train_with(setup, variant.params.clone(), seed, trials, |step, _, _| {
        if let Some(t) = &mut tester {
            t.observe(step);
        }
        training::report_progress(step, trials, progress);
        std::ops::ControlFlow::<std::convert::Infallible>::Continue(())
    })
    .map_err(|source| Error::Learner {
        context: context(),
        source,
    })?;
    let std::ops::ControlFlow::Continue(run) = run;
    let paths = if variant.posture_paths {
        Some(
            paths_of(setup, &run).map_err(|source| runs::Error::Reference {
                context: context(),
                source,
            })?,
        )
    } else {
        None
    };
    let diagnosis = variant.diagnose.then(|| diagnose::of_run(setup, &run));
    let test = tester.map(|t| t.finish(&run));
    Ok(SeedResult {
        seed,
        diagnosis,
        smoothness_start: run.initial.lattice_smoothness(),
        smoothness_end: run.trained.lattice_smoothness(),
        stats: *run.trained.stats(),
        adaptation: run.trained.adaptation().copied(),
        trials_to_level: measure::trials_to(&run.errors, LEVEL),
        errors: run.errors,
        errors_gross: run.errors_gross,
        paths,
        test,
    })
}

/// Runs every variant on its seeds of a run of `n` seeds, in parallel; results in the order
/// given. The longest jobs start first (a long run last would leave a core idle at the end);
/// the order they run in changes no result.
pub fn run_all(
    variants: &[Variant],
    n: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Results, Error> {
    let mut jobs: Vec<(usize, u64)> = (0..variants.len())
        .flat_map(|v| variants[v].seeds.seeds(n).into_iter().map(move |s| (v, s)))
        .collect();
    let order: Vec<(usize, u64)> = jobs.clone();
    jobs.sort_by_key(|&(v, _)| std::cmp::Reverse(variants[v].setup.config.trials));
    let done: Vec<((usize, u64), SeedResult, f64)> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&(v, s)| {
            let started = std::time::Instant::now();
            let r = run_seed(&variants[v], s, progress)?;
            Ok(((v, s), r, started.elapsed().as_secs_f64()))
        })
        .collect::<Result<_, Error>>()?;
    log_cpu_seconds(variants, &done);
    let mut by_job: std::collections::HashMap<(usize, u64), SeedResult> =
        done.into_iter().map(|(job, r, _)| (job, r)).collect();
    let mut results = order
        .iter()
        .map(|job| by_job.remove(job).expect("every job ran"));
    Ok(Results(
        variants
            .iter()
            .map(|variant| VariantResult {
                variant: variant.clone(),
                seeds: results
                    .by_ref()
                    .take(variant.seeds.seeds(n).len())
                    .collect(),
            })
            .collect(),
    ))
}

/// The CPU seconds of the runs, by the suite each variant belongs to first (a variant two
/// suites share is counted once, with its first): where a reproduction's time goes.
fn log_cpu_seconds(variants: &[Variant], done: &[((usize, u64), SeedResult, f64)]) {
    let mut by_suite: Vec<(&str, f64, u64)> = Vec::new();
    for ((v, _), _, seconds) in done {
        let variant = &variants[*v];
        let suite = variant.suites.first().copied().unwrap_or("none");
        match by_suite.iter_mut().find(|(s, _, _)| *s == suite) {
            Some(entry) => {
                entry.1 += seconds;
                entry.2 += variant.setup.config.trials;
            }
            None => by_suite.push((suite, *seconds, variant.setup.config.trials)),
        }
    }
    for (suite, seconds, trials) in by_suite {
        tracing::info!(
            suite,
            cpu_seconds = format_args!("{seconds:.1}"),
            trials,
            us_per_trial = format_args!("{:.2}", 1e6 * seconds / trials as f64),
            "SOM runs"
        );
    }
}

/// The total number of trials `run_all` will run for `n` seeds (for a progress bar).
pub fn total_trials(variants: &[Variant], n: u64) -> u64 {
    variants
        .iter()
        .map(|v| v.setup.config.trials * v.seeds.seeds(n).len() as u64)
        .sum()
}
