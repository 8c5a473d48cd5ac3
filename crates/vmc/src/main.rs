//! `vmc`: train, use and check visuomotor maps, and run the reproduction suites. A thin face over
//! the `runs` crate (one run) and the `experiments` crate (the reproduction): each command parses
//! its arguments, calls them, shows progress and prints what they return.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod check;
mod diagnose;
mod fk;
mod progress;
mod reach;
mod reproduce;
mod soak;
mod train;
mod view;

/// Self-organising visuomotor learning (Martinetz, Ritter & Schulten): train a Kohonen-map
/// controller that teaches a simulated arm to reach what two cameras see.
#[derive(Parser)]
#[command(
    name = "vmc",
    version,
    about,
    long_about = None,
    after_help = "Logs go to stderr; RUST_LOG sets their level (default info; RUST_LOG=debug adds \
                  per-variant results to reproduce, RUST_LOG=warn keeps only warnings). Exit \
                  codes: 0 success; 1 bad input (a file or value that cannot be used) or a \
                  failed check, the reason on stderr; 2 a usage error (an unknown, missing or \
                  malformed option); 3 `vmc reach`: some target was not reached (its row says \
                  why)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train one map; write DIR/learning_curve.csv and DIR/map.json (and, if asked,
    /// snapshots.json, viewer.html and the run's figures).
    Train(train::Args),
    /// Write a self-contained viewer.html of a run written by `vmc train --snapshots` (or
    /// --view): its snapshots with a slider and a play button, the arm's gross and final
    /// postures for five fixed targets (side and top view), the lattice in both camera images
    /// and the learning curve. It needs no network.
    View(view::Args),
    /// Reach a target with a trained map (learning off); print the posture and the error.
    Reach(reach::Args),
    /// Validate a config: exit 0, or print what is wrong and exit 1.
    Check(check::Args),
    /// Where a posture puts the arm's tip, and whether each camera sees it (to choose a home
    /// posture).
    Fk(fk::Args),
    /// Run the reproduction suites and write CSVs, figures, summary.json and report.md.
    Reproduce(reproduce::Args),
    /// Diagnose many seeds of a setup: every 100 trials, the map's order and the singular values
    /// of J_v A_s (the true visuomotor Jacobian times the learnt one); write DIR/diagnostics.csv
    /// and DIR/verdicts.md (per seed: converged or not, and why), draw DIR/fig_diagnosis.svg (the
    /// lowest converging and the lowest failing seed) and print the verdicts.
    Diagnose(diagnose::Args),
    /// A long run of one map (nothing kept per trial): log progress every 100 000 trials, then
    /// check that every number of the map is finite and the error of the last 10 000 trials is
    /// below 50% of D; exit 1 otherwise.
    Soak(soak::Args),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let done = match Cli::parse().command {
        Command::Train(args) => train::run(args),
        Command::View(args) => view::run(args),
        Command::Reach(args) => reach::run(args),
        Command::Check(args) => check::run(args),
        Command::Fk(args) => fk::run(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Diagnose(args) => diagnose::run(args),
        Command::Soak(args) => soak::run(args),
    };
    match done {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
