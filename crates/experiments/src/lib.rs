//! Experiments for the reproduction of Martinetz, Ritter & Schulten: configs, seeded runs,
//! measurements, the suites and their claims, figures and reports. The `vmc` binary is its
//! command line; `cargo xtask reproduce` runs `vmc reproduce`.
//!
//! This is the only crate of the workspace that does I/O: below it, `visuomotor`, `kinematics`,
//! `stereo-vision`, `som-lattice` and `figures` compute and return values.
//!
//! Its modules depend one way: [`config`] and [`run`] (one seeded run, the trial loop), then
//! [`measure`] and [`stats`] (error measures, spreads over seeds), [`study`] (variants over
//! seeds in parallel), [`claims`] and [`suites`] (each suite's variants, claims, figures and
//! report section), then [`output`] and [`report`] (files), then [`reproduce`], which puts
//! the suites together.

pub mod claims;
pub mod config;
pub mod diagnose;
mod error;
pub mod format;
pub mod measure;
pub mod output;
pub mod plots;
pub mod reach;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod snapshots;
pub mod stats;
pub mod study;
pub mod suites;
pub mod viewer;

pub use error::Error;
pub use suites::Suite;
