//! Project automation. `cargo xtask --help` lists the tasks.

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
    /// Run the reproduction suites of the paper and write figures, CSVs and the claims table.
    Reproduce,
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().task {
        Task::Reproduce => anyhow::bail!("`reproduce` is not implemented yet (see the experiments issue)"),
    }
}
