//! The suites of the reproduction. Each owns its variants, its claims, its figures and its
//! section of the report; [`crate::reproduce`] runs the variants of the suites asked for and
//! puts their parts together.

use std::path::Path;

use crate::Error;
use crate::claims::Claim;
use crate::study::{Results, Variant, VariantId, VariantResult};
use figures::{Band, CurvePanel};
use runs::config::{Config, Setup};
use runs::stats::Spread;
use visuomotor::Remedies;

pub mod ablations;
pub mod baselines;
pub mod redundancy;
pub mod remedies;
pub mod robustness;
pub mod tool_pickup;

/// A suite of the reproduction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Suite {
    /// The 5-joint arm vs the 3-joint arm, new vs old rule: C1, C2, C3, C6, C7, C11.
    Redundancy,
    /// The tool pickup, new vs old rule: C4, C5.
    ToolPickup,
    /// Old vs new rule, sharing A, slow drift (C8, C9, C10), eq. (5) readings, output rates,
    /// sensitivity and other bodies.
    Ablations,
    /// Every seed learns, on every body, and stays learnt: R1-R4.
    Robustness,
    /// The remedy candidates on the development seeds: a table, no claims.
    Remedies,
    /// The paper's controller vs Goal Babbling on the same arm, cameras and seeds: a table and
    /// a figure, no claims.
    Baselines,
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

impl Suite {
    /// Every suite, in the order they run.
    pub const ALL: [Suite; 6] = [
        Suite::Redundancy,
        Suite::ToolPickup,
        Suite::Ablations,
        Suite::Robustness,
        Suite::Remedies,
        Suite::Baselines,
    ];

    /// The suite's name in output files.
    pub fn name(self) -> &'static str {
        match self {
            Suite::Redundancy => redundancy::NAME,
            Suite::ToolPickup => tool_pickup::NAME,
            Suite::Ablations => ablations::NAME,
            Suite::Robustness => robustness::NAME,
            Suite::Remedies => remedies::NAME,
            Suite::Baselines => baselines::NAME,
        }
    }

    /// The suite's name on the command line (`tool-pickup`).
    pub fn cli_name(self) -> &'static str {
        match self {
            Suite::Redundancy => "redundancy",
            Suite::ToolPickup => "tool-pickup",
            Suite::Ablations => "ablations",
            Suite::Robustness => "robustness",
            Suite::Remedies => "remedies",
            Suite::Baselines => "baselines",
        }
    }

    /// The suite of a command-line name.
    pub fn from_cli_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.cli_name() == name)
    }

    /// The suite's variants, from the config files in `configs`.
    pub fn variants(self, configs: &Path) -> Result<Vec<Variant>, Error> {
        match self {
            Suite::Redundancy => redundancy::variants(configs),
            Suite::ToolPickup => tool_pickup::variants(configs),
            Suite::Ablations => ablations::variants(configs),
            Suite::Robustness => robustness::variants(configs),
            Suite::Remedies => remedies::variants(configs),
            Suite::Baselines => baselines::variants(configs),
        }
    }

    /// The variants the suite's measures read (its own and any it shares with another suite).
    pub fn needs(self) -> Vec<VariantId> {
        match self {
            Suite::Redundancy => redundancy::needs(),
            Suite::ToolPickup => tool_pickup::needs(),
            Suite::Ablations => ablations::needs(),
            Suite::Robustness => robustness::needs(),
            Suite::Remedies => remedies::needs(),
            Suite::Baselines => baselines::needs(),
        }
    }

    /// The suite's rows of the claims table.
    pub fn claims(self, results: &Results) -> Result<Vec<Claim>, Error> {
        match self {
            Suite::Redundancy => redundancy::claims(results),
            Suite::ToolPickup => tool_pickup::claims(results),
            Suite::Ablations => ablations::claims(results),
            Suite::Robustness => robustness::claims(results),
            Suite::Remedies | Suite::Baselines => Ok(Vec::new()),
        }
    }

    /// The suite's panel of Fig. 2 (the learning curves of the paper's experiments), if any.
    pub fn fig2_panel(self, results: &Results) -> Result<Option<CurvePanel>, Error> {
        match self {
            Suite::Redundancy => redundancy::fig2_panel(results).map(Some),
            Suite::ToolPickup => tool_pickup::fig2_panel(results).map(Some),
            Suite::Ablations | Suite::Robustness | Suite::Remedies | Suite::Baselines => Ok(None),
        }
    }

    /// Whether the suite's variants are also run with the robust recipe and its claims judged
    /// for it (every suite but the remedy candidates, which bring their own remedies).
    pub fn judged_twice(self) -> bool {
        self != Suite::Remedies
    }

    /// The suite's own figures, from the paper's rule's results and the robust recipe's (the
    /// baselines suite's, which need its own Goal Babbling runs, are drawn by
    /// [`crate::reproduce`]).
    pub fn figures(self, paper: &Results, robust: &Results) -> Result<Vec<Figure>, Error> {
        match self {
            Suite::Redundancy => redundancy::figures(paper),
            Suite::Ablations => ablations::figures(paper),
            Suite::Robustness => robustness::figures(paper, robust),
            Suite::ToolPickup | Suite::Remedies | Suite::Baselines => Ok(Vec::new()),
        }
    }

    /// The suite's section of `report.md`, if it has one; `robust` are the robust recipe's
    /// remedies (the baselines suite's section is written by [`crate::reproduce`]).
    pub fn report_section(
        self,
        paper: &Results,
        robust_results: &Results,
        robust: Option<&Remedies>,
    ) -> Result<Option<String>, Error> {
        match self {
            Suite::Ablations => ablations::report(paper).map(Some),
            Suite::Robustness => robustness::report(paper, robust_results).map(Some),
            Suite::Remedies => remedies::report(paper, robust).map(Some),
            Suite::Redundancy | Suite::ToolPickup | Suite::Baselines => Ok(None),
        }
    }
}

/// Loads `configs/name`.
fn load(configs: &Path, name: &str) -> Result<Setup, Error> {
    Ok(Config::load(&configs.join(name))?)
}

/// A variant's learning curve from trial `from` on: the spec's windowed error every 50 trials,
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
pub fn curve_panel(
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
