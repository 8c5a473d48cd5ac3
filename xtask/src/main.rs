//! Project automation: `cargo xtask --help` lists the tasks. xtask only orchestrates: the work
//! itself is done by the `vmc` binary (crate `vmc`), built in release mode, to which
//! each task forwards its arguments (`cargo xtask reproduce --help` is `vmc reproduce --help`).
#![allow(clippy::print_stderr)]

use std::path::PathBuf;
use std::process::Command;

use anyhow::{Context, bail};
use clap::{Parser, Subcommand};

/// Project automation for the visuomotor-som workspace.
#[derive(Parser)]
#[command(name = "cargo xtask", version, about)]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Reproduce the paper: `vmc reproduce` in release mode (every suite, 20 seeds, into
    /// target/reproduce unless told otherwise; `--help` lists its options).
    #[command(disable_help_flag = true)]
    Reproduce {
        /// Arguments for `vmc reproduce`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// A long run of one map: `vmc soak` in release mode (1 000 000 trials by default; see
    /// docs/reliability.md). Exits non-zero when a number goes non-finite or the error grows.
    #[command(disable_help_flag = true)]
    Soak {
        /// Arguments for `vmc soak`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_owned()
}

/// Runs `vmc ARGS` from the workspace root, built in release mode (cargo's progress shows: the
/// first build takes minutes).
fn vmc(args: &[String]) -> anyhow::Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = workspace_root().join("target/release/vmc").exists();
    eprintln!(
        "xtask: building `vmc` (crate crates/vmc) in release mode, then `vmc {}`{}",
        args.join(" "),
        if built {
            ""
        } else {
            ": the first build compiles about 140 crates, a few minutes on 2 cores; later \
             builds only what changed"
        }
    );
    let status = Command::new(cargo)
        .current_dir(workspace_root())
        .args(["run", "--release", "--package", "vmc", "--"])
        .args(args)
        .status()
        .context("cannot start cargo")?;
    if !status.success() {
        bail!("vmc {} failed ({status})", args.join(" "));
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let (task, args) = match Cli::parse().task {
        Task::Reproduce { args } => ("reproduce", args),
        Task::Soak { args } => ("soak", args),
    };
    vmc(&[vec![task.to_owned()], args].concat())
}
