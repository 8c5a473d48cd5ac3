//! The errors of a study. Each names what it was doing; the cause is its `source`, so that a
//! binary printing the chain (`{:#}` of `anyhow`) shows each part once.

use runs::config::ConfigError;

/// What can go wrong in a study: a run (its config, the learner, the model-based reference, a
/// figure or an output file: [`runs::Error`]), a config, the learner, or a suite that reads a
/// variant no suite declares.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// One run failed (its config, its files, ...).
    #[error(transparent)]
    Run(#[from] runs::Error),
    /// A config file cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A config file lacks a table its suite needs.
    #[error("{file} has no [{table}] table")]
    MissingTable {
        /// The config file.
        file: String,
        /// The table (`tool`, `drift`).
        table: &'static str,
    },
    /// The learner refused a setup.
    #[error("{context}")]
    Learner {
        /// The variant and seed.
        context: String,
        /// Why.
        source: visuomotor::VisuomotorError,
    },
    /// The Goal Babbling learner refused a setup (the baselines suite).
    #[error("{context}")]
    GoalBabbling {
        /// The body and seed.
        context: String,
        /// Why.
        source: goal_babbling::GoalBabblingError,
    },
    /// `summary.json` cannot be serialised.
    #[error("cannot serialise summary.json")]
    Json(#[from] serde_json::Error),
    /// A suite reads a variant that no suite of the run declares (a programming error, caught
    /// before any trial runs).
    #[error("the {suite} suite needs the variant {variant}, which no suite of this run declares")]
    MissingVariant {
        /// The suite.
        suite: &'static str,
        /// The variant's name.
        variant: String,
    },
    /// A measure asked for a variant that did not run.
    #[error("the variant {0} did not run")]
    NotRun(String),
    /// Two suites declare different variants under one name.
    #[error("two different variants are both named {0}")]
    DuplicateVariant(String),
    /// The robust recipe's config differs from the paper's in more than its name and remedies.
    #[error(
        "{file} must be {paper} with another name and a [learning.remedies] table, nothing else changed: the robust recipe is applied to every variant as the paper's rule plus remedies"
    )]
    Recipe {
        /// The robust recipe's config file.
        file: String,
        /// The paper's config file.
        paper: &'static str,
    },
    /// A suite made a claim its table of rows does not hold, or left a row unmade (a
    /// programming error).
    #[error("the {suite} suite's claims {made:?} are not its rows {rows:?}")]
    ClaimRows {
        /// The suite.
        suite: &'static str,
        /// The ids of the claims it made.
        made: Vec<String>,
        /// The ids of its rows.
        rows: Vec<&'static str>,
    },
    /// A suite measured a claim that is not among its rows (a programming error).
    #[error("no claims row is named {0}")]
    NoRow(String),
    /// The study's options are out of range.
    #[error("{0}")]
    Options(String),
}
