//! The suites of the reproduction, each a value of one trait, [`Suite`]: it owns its variants,
//! its claims, its figures, its section of the report and its files. [`crate::reproduce`] runs
//! the variants of the suites asked for, each once, then asks every suite for its [`Parts`].
//! Adding a suite is a file with a `Suite` and a line in the `suites!` list below.

use std::path::Path;

use crate::Error;
use crate::claims::{Claim, Row};
use crate::study::{Results, Variant, VariantId, VariantResult};
use figures::{Band, CurvePanel};
use runs::stats::Spread;
use visuomotor::Remedies;

/// Declares each suite's module and lists its [`Suite`] in [`ALL`]: one line a suite.
macro_rules! suites {
    ($($module:ident::$suite:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// Every suite, in the order they run and report.
        pub static ALL: &[&'static dyn Suite] = &[$(&$module::$suite),*];
    };
}

suites! {
    redundancy::Redundancy,
    tool_pickup::ToolPickup,
    ablations::Ablations,
    robustness::Robustness,
    held_out::HeldOut,
    retinas::Retinas,
    adaptation::Adaptation,
    remedies::RemedyCandidates,
    baselines::Baselines,
}

/// The suite of a command-line name.
pub fn by_cli_name(name: &str) -> Option<&'static dyn Suite> {
    ALL.iter().copied().find(|s| s.cli_name() == name)
}

/// A suite of the reproduction.
pub trait Suite: Sync {
    /// The suite's name in output files (`tool_pickup`).
    fn name(&self) -> &'static str;

    /// The suite's name on the command line (`tool-pickup`).
    fn cli_name(&self) -> &'static str;

    /// The suite's variants, from the config files in `configs`.
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error>;

    /// The variants the suite's measures read (its own and any it shares with another suite),
    /// checked to be planned before any trial runs.
    fn needs(&self) -> Vec<VariantId>;

    /// Whether the suite's variants are also run with the robust recipe and its claims judged
    /// for it (the remedy candidates bring their own remedies).
    fn judged_twice(&self) -> bool {
        true
    }

    /// Reads what the suite needs besides its variants, before any trial runs, so that a bad
    /// file fails fast.
    fn check(&self, _configs: &Path) -> Result<(), Error> {
        Ok(())
    }

    /// The suite's rows of the claims table, in the order its parts make the claims (none for a
    /// suite that only reports).
    fn claim_rows(&self) -> &'static [Row] {
        &[]
    }

    /// The suite's parts, from every variant's results; its files go into `ctx.out`.
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error>;
}

/// What a suite is given to make its parts.
pub struct Context<'a> {
    /// Every variant's results under the paper's rule.
    pub paper: &'a Results,
    /// The same variants' under the robust recipe (empty when no suite judged twice ran).
    pub robust: &'a Results,
    /// The robust recipe's remedies, when it ran.
    pub robust_remedies: Option<&'a Remedies>,
    /// The seeds, `0 .. seeds`.
    pub seeds: u64,
    /// The directory of the config files.
    pub configs: &'a Path,
    /// The output directory, for the suite's own files.
    pub out: &'a Path,
    /// Called with the number of steps of a suite's own long work before it starts, then
    /// `progress(k)` as `k` more are done (the progress bar's length grows by the first).
    pub more_work: &'a (dyn Fn(u64) + Sync),
    /// See [`Context::more_work`].
    pub progress: &'a (dyn Fn(u64) + Sync),
}

/// What a suite contributes to the reproduction.
#[derive(Default)]
pub struct Parts {
    /// Its rows of the claims table, the paper's rule.
    pub claims: Vec<Claim>,
    /// The same claims for the robust recipe.
    pub claims_robust: Vec<Claim>,
    /// Claims for the adaptive recipe (a suite that brings its own recipes).
    pub claims_adaptive: Vec<Claim>,
    /// Its panel of Fig. 2 (the learning curves of the paper's experiments), drawn with the
    /// other suites' panels.
    pub fig2_panel: Option<CurvePanel>,
    /// Its own figures.
    pub figures: Vec<Figure>,
    /// Its section of `report.md`.
    pub section: Option<String>,
}

/// A figure drawn by a suite: its file name, its caption in `report.md` and its SVG text.
pub struct Figure {
    /// The file name (`fig1_setup.svg`); figures are listed in the report in this order.
    pub file: &'static str,
    /// The caption.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

impl Parts {
    /// Parts with the claims `of` the paper's rule's results and the robust recipe's.
    fn with_claims(
        ctx: &Context<'_>,
        of: impl Fn(&Results) -> Result<Vec<Claim>, Error>,
    ) -> Result<Parts, Error> {
        Ok(Parts {
            claims: of(ctx.paper)?,
            claims_robust: of(ctx.robust)?,
            ..Parts::default()
        })
    }
}

/// A variant's learning curve from trial `from` on: the windowed error every 50 trials,
/// median and 10-90% over seeds.
pub fn band(r: &VariantResult, from: usize) -> Band {
    let trials = r.variant.setup.config.trials as usize;
    let from = from.min(trials - 1);
    let ts: Vec<usize> = (from..trials).step_by(50).chain([trials - 1]).collect();
    let spreads: Vec<Spread> = ts.iter().map(|&t| Spread::of(&r.errors_at(t))).collect();
    let at = |q: fn(&Spread) -> f64| -> Vec<f64> { spreads.iter().map(q).collect() };
    Band {
        label: r.variant.id.to_string(),
        trials: ts.iter().map(|&t| t as f64).collect(),
        median: at(|s| s.median),
        p10: at(|s| s.p10),
        p90: at(|s| s.p90),
    }
}

/// A panel of learning curves, one per variant of `ids`, from trial `from` on.
pub(crate) fn curve_panel(
    title: &str,
    results: &Results,
    ids: &[VariantId],
    from: usize,
    markers: Vec<(f64, String)>,
) -> Result<CurvePanel, Error> {
    Ok(CurvePanel {
        title: title.into(),
        bands: ids
            .iter()
            .map(|id| results.get(id).map(|r| band(r, from)))
            .collect::<Result<_, _>>()?,
        markers,
    })
}
