//! Project automation: `cargo xtask --help` lists the tasks. xtask only orchestrates: the work
//! itself is done by the `vmc` binary of the experiments crate, built in release mode.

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
    /// Reproduce the paper: run the suites (seeds in parallel) and write learning_curve.csv,
    /// postures.csv, summary.json, report.md and the figures to DIR.
    Reproduce {
        /// The output directory.
        #[arg(long, default_value = "target/reproduce")]
        out: PathBuf,
        /// Run seeds 0 .. N (at least 10 for the claims; the default is 20).
        #[arg(long, default_value_t = 20)]
        seeds: u64,
        /// Run one suite only: redundancy, tool-pickup or ablations.
        #[arg(long)]
        suite: Option<String>,
        /// A smoke run of every suite with 2 seeds (a few seconds).
        #[arg(long)]
        quick: bool,
    },
    /// A long run of one map: every number stays finite and the error bounded (see
    /// docs/reliability.md). Exits non-zero when it does not.
    Soak {
        /// The setup.
        #[arg(long, default_value = "configs/redundant-5dof.toml")]
        config: PathBuf,
        /// Trials to run.
        #[arg(long, default_value_t = 1_000_000)]
        trials: u64,
        /// The seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
}

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_owned()
}

/// Runs `vmc ARGS` from the workspace root, built in release mode.
fn vmc(args: &[String]) -> anyhow::Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(workspace_root())
        .args([
            "run",
            "--release",
            "--quiet",
            "--package",
            "experiments",
            "--bin",
            "vmc",
            "--",
        ])
        .args(args)
        .status()
        .context("cannot start cargo")?;
    if !status.success() {
        bail!("vmc {} failed ({status})", args.join(" "));
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().task {
        Task::Reproduce {
            out,
            seeds,
            suite,
            quick,
        } => {
            let mut args = vec![
                "reproduce".to_owned(),
                "--out".into(),
                out.display().to_string(),
                "--seeds".into(),
                seeds.to_string(),
            ];
            if let Some(s) = suite {
                args.extend(["--suite".into(), s]);
            }
            if quick {
                args.push("--quick".into());
            }
            vmc(&args)
        }
        Task::Soak {
            config,
            trials,
            seed,
        } => vmc(&[
            "soak".into(),
            "--config".into(),
            config.display().to_string(),
            "--trials".into(),
            trials.to_string(),
            "--seed".into(),
            seed.to_string(),
        ]),
    }
}
