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
//!
//! # The library path
//! Loading a setup, training, keeping and using a map needs none of the command line's,
//! plotting, progress or parallelism crates: depend on `experiments` with
//! `default-features = false` (the default feature `cli` adds the `vmc` binary, the suites,
//! figures and reports). Configs and maps are parsed from text, so files stay yours to read:
//!
//! ```
//! use std::path::Path;
//! use experiments::{config::Config, reach, run};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let toml = include_str!("../../../configs/redundant-5dof.toml");
//! let setup = Config::parse(toml, Path::new("redundant-5dof.toml"))?;
//! let seed = 7;
//! let r = run::train(&setup, setup.config.learning.clone(), seed, 3000, &|_| ())?;
//!
//! // The map file holds the network, its setup, the seed and the verdict.
//! let json = reach::map_file(&setup, &r, "example")?.to_json();
//! let map = reach::from_json(&json, Path::new("map.json"), None)?;
//! let out = reach::reach(&map, [0.5, 0.1, 0.1])?;
//! assert_eq!(out.final_posture.len(), setup.arm.joint_count());
//! assert!(out.error_fraction_of_d < 0.05, "{out:?}");
//! # Ok(())
//! # }
//! ```

#[cfg(feature = "cli")]
pub mod claims;
pub mod config;
#[cfg(feature = "cli")]
pub mod curves;
pub mod diagnose;
mod error;
pub mod format;
pub mod measure;
#[cfg(feature = "cli")]
pub mod output;
#[cfg(feature = "cli")]
pub mod plots;
pub mod reach;
#[cfg(feature = "cli")]
pub mod report;
#[cfg(feature = "cli")]
pub mod reproduce;
pub mod run;
#[cfg(feature = "cli")]
pub mod snapshots;
pub mod stats;
#[cfg(feature = "cli")]
pub mod study;
#[cfg(feature = "cli")]
pub mod suites;
#[cfg(feature = "cli")]
pub mod viewer;

pub use error::Error;
#[cfg(feature = "cli")]
pub use suites::Suite;
