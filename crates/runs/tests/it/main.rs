//! The integration tests of `runs`, one binary: configs (every field validated, random damage),
//! the world changing during a run (drift), and progress reporting.

mod common;
mod config_fuzz;
mod config_validation;
mod damage;
mod drift;
mod progress;
