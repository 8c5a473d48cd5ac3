//! The reproduction of Martinetz, Ritter & Schulten: the suites of seeded runs, their claims,
//! figures and report. `vmc reproduce` (and `cargo xtask reproduce`) runs [`reproduce::reproduce`].
//!
//! A [`Suite`] owns its variants (a setup and a learning rule run over many seeds), its rows of
//! the claims table, its figures, its section of the report and its files; [`reproduce`] runs
//! the variants of the suites asked for, each once, in parallel ([`study`]), then asks each suite
//! for its parts and writes them with the learning curves ([`curves`]), `summary.json` and
//! `report.md` ([`report`]). One run of the learner is the `runs` crate's; this crate only
//! runs many of them.

pub mod catalogue;
pub mod claims;
pub mod convergence;
pub mod curves;
mod error;
mod format;
mod measures;
pub mod report;
pub mod reproduce;
pub mod study;
pub mod suites;

pub use error::Error;
pub use suites::Suite;
