//! Experiments for the reproduction of Martinetz, Ritter & Schulten: configs, seeded suites,
//! measurements, the claims table, figures and reports. The `vmc` binary is its command line;
//! `cargo xtask reproduce` runs `vmc reproduce`.
//!
//! This is the only crate of the workspace that does I/O: below it, `visuomotor`, `kinematics`,
//! `stereo-vision`, `som-lattice` and `figures` compute and return values.

pub mod ablations;
pub mod claims;
pub mod config;
pub mod output;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod stats;
pub mod suites;
