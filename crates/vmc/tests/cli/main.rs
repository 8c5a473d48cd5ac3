//! The integration tests of the `vmc` command line, one binary: every command run as a user runs
//! it, its files, its messages and its exit codes.

mod check;
mod common;
#[path = "../../../runs/tests/it/damage.rs"]
mod damage;
mod diagnostics;
mod maps;
mod outputs;
mod reach;
mod snapshots;
mod soak;
