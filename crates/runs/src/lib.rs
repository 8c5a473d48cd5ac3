//! One run of the visuomotor controller of Martinetz, Ritter & Schulten: a TOML config turned
//! into a world ([`config`]), a seeded training run ([`training`]) with its measures
//! ([`measure`]) and its diagnosis against the model it learns ([`diagnose`]), written into a
//! directory ([`files`], [`snapshots`], [`plots`], [`viewer`]), and a saved map used to reach
//! ([`maps`]). The `vmc` command line and the Python module are thin faces over this crate; the
//! reproduction's suites (crate `experiments`) run many of its runs.
//!
//! Configs and maps are parsed from text, so files stay yours to read:
//!
//! ```
//! use std::path::Path;
//! use runs::{config::Config, maps, reaching, training};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let toml = include_str!("../../../configs/redundant-5dof.toml");
//! let setup = Config::parse(toml, Path::new("redundant-5dof.toml"))?;
//! let seed = 7;
//! let r = training::train(&setup, setup.config.learning.clone(), seed, 3000, &|_| ())?;
//!
//! // The map file holds the network, its setup, the seed and the verdict.
//! let json = maps::map_file(&setup, &r, None, "example")?.to_json();
//! let map = maps::from_json(&json, Path::new("map.json"), None)?;
//! // Three visual corrections (the default); 1 is the paper's reach.
//! let options = reaching::ReachOptions::default();
//! let out = &reaching::reach_all(&map, &[[0.5, 0.1, 0.1]], &options)?[0];
//! assert_eq!(out.final_posture.len(), setup.arm.joint_count());
//! assert!(out.error_fraction_of_d.unwrap() < 0.05, "{out:?}");
//! # Ok(())
//! # }
//! ```
//!
//! This crate and the crates above it are the only ones that do I/O; below it everything
//! computes and returns values. It logs through `tracing` and never prints.

pub mod config;
pub mod diagnose;
pub mod driver;
mod error;
pub mod files;
pub mod format;
pub mod job;
pub mod maps;
pub mod measure;
pub mod plots;
pub mod reaching;
pub mod setup_world;
pub mod snapshots;
pub mod stats;
pub mod test_protocol;
pub mod traced;
pub mod training;
pub mod viewer;

pub use error::Error;
