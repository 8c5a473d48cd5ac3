//! `vmc diagnose`: many seeds of a setup diagnosed against the model they learn.

use std::path::PathBuf;
use std::process::ExitCode;

use experiments::convergence;
use runs::config::Config;
use runs::files::{write_atomic, write_bytes};

/// `vmc diagnose`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The setup (a TOML file).
    #[arg(long)]
    pub config: PathBuf,
    /// The seeds, A..B (B excluded).
    #[arg(long, value_parser = parse_seeds, default_value = "0..20")]
    pub seeds: std::ops::Range<u64>,
    /// The output directory.
    #[arg(long, default_value = "target/vmc-diagnose")]
    pub out: PathBuf,
}

/// Diagnoses every seed, writes the files, prints the verdicts.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Args { config, seeds, out } = args;
    let setup = Config::load(&config)?;
    runs::files::create_dir(&out)?;
    let seeds: Vec<u64> = seeds.collect();
    let verdicts = convergence::study(&setup, &seeds)?;
    write_atomic(&out.join("diagnostics.csv"), |w| {
        convergence::write_study_csv(w, &verdicts)
    })?;
    let table = convergence::verdict_table(&verdicts);
    write_bytes(&out.join("verdicts.md"), table.as_bytes())?;
    if let Some(svg) = convergence::figure(&verdicts) {
        write_bytes(&out.join("fig_diagnosis.svg"), svg?.as_bytes())?;
    }
    println!("{table}");
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

fn parse_seeds(s: &str) -> Result<std::ops::Range<u64>, String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("expected A..B (e.g. 0..50), got {s:?}"))?;
    let num = |x: &str| {
        x.trim()
            .parse::<u64>()
            .map_err(|_| format!("{x:?} is not a seed (a whole number)"))
    };
    let (a, b) = (num(a)?, num(b)?);
    if a >= b {
        return Err(format!("{s:?} holds no seed: A must be below B"));
    }
    Ok(a..b)
}
