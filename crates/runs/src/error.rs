//! The errors of one run. Each names what it was doing; the cause is its `source`, so that a
//! binary printing the chain (`{:#}` of `anyhow`) shows each part once.

use std::path::PathBuf;

use crate::config::ConfigError;

/// What can go wrong in a run: a config, the learner, the model-based reference, a figure, a
/// map or targets file, or an output file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A config file cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The learner refused a setup.
    #[error("{context}")]
    Learner {
        /// The variant and seed.
        context: String,
        /// Why.
        source: visuomotor::VisuomotorError,
    },
    /// The model-based reference path (Fig. 3) failed.
    #[error("{context}: pseudo-inverse path")]
    Reference {
        /// The variant and seed.
        context: String,
        /// Why.
        source: kinematics::KinematicsError,
    },
    /// A figure cannot be drawn from its data.
    #[error("{file}: cannot draw")]
    Figure {
        /// The figure's file name.
        file: &'static str,
        /// Why.
        source: figures::FigureError,
    },
    /// A file or directory cannot be read or written.
    #[error("cannot {action} {}", path.display())]
    Io {
        /// `create`, `write`, ...
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A JSON file cannot be written.
    #[error("cannot serialise JSON")]
    Json(#[from] serde_json::Error),
    /// A map file (or a targets file) cannot be used.
    #[error("{}: {message}", path.display())]
    Map {
        /// The file.
        path: PathBuf,
        /// What is wrong, and what to do.
        message: String,
    },
    /// The options of a run are out of range.
    #[error("{0}")]
    Options(String),
}
