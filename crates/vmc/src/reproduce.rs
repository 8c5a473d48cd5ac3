//! `vmc reproduce`: the reproduction suites, their files and the claims table.

use std::path::PathBuf;
use std::process::ExitCode;

use experiments::curves::CurveFormat;
use experiments::reproduce;
use experiments::suites::{self, Suite};

/// `vmc reproduce`'s arguments.
#[derive(clap::Args)]
pub struct Args {
    /// The output directory.
    #[arg(long, default_value = "target/reproduce")]
    pub out: PathBuf,
    /// Run seeds 0 .. N.
    #[arg(long, default_value_t = 20)]
    pub seeds: u64,
    /// Run only this suite (default: all).
    #[arg(long, value_parser = suite_parser())]
    pub suite: Option<&'static dyn Suite>,
    /// A smoke run: 2 seeds.
    #[arg(long)]
    pub quick: bool,
    /// The per-trial learning curves (columns variant, seed, trial, error, error_gross):
    /// `parquet` (learning_curve.parquet and learning_curve_robust.parquet, zstd, errors
    /// stored as float32, about 43 MB each for 20 seeds), `csv` (learning_curve.csv and
    /// learning_curve_robust.csv, full f64 precision, about 400 MB each) or `none`.
    #[arg(long, default_value = "parquet", value_parser = ["parquet", "csv", "none"])]
    pub curves: String,
    /// The directory holding the configs.
    #[arg(long, default_value = "configs")]
    pub configs: PathBuf,
}

/// Runs the suites, writes their files, prints the claims table.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let Args {
        out,
        seeds,
        suite,
        quick,
        curves,
        configs,
    } = args;
    let opts = reproduce::Options {
        curves: match curves.as_str() {
            "parquet" => Some(CurveFormat::Parquet),
            "csv" => Some(CurveFormat::Csv),
            _ => None,
        },
        out,
        configs,
        seeds: if quick { 2 } else { seeds },
        suites: suite.map_or_else(|| suites::ALL.to_vec(), |s| vec![s]),
    };
    // SOM trials, then the Goal Babbling movements when the baselines suite starts them.
    let pb = crate::progress::bar(0, "trials and movements");
    let summary = reproduce::reproduce(&opts, &|n| pb.inc_length(n), &|k| pb.inc(k))?;
    pb.finish_and_clear();
    let adaptive = !summary.claims_adaptive.is_empty();
    println!(
        "{:<5} {:>10}  {:<18} {:<27} {:<27}{}",
        "claim",
        "threshold",
        "",
        "paper's rule",
        "robust recipe",
        if adaptive { " adaptive recipe" } else { "" }
    );
    for [paper, robust, adapted] in summary.claim_rows() {
        let Some(c) = paper.or(robust).or(adapted) else {
            continue;
        };
        let words = |c: Option<&experiments::claims::Claim>| {
            c.map_or_else(|| "not run".into(), |c| verdict_words(c, summary.judged))
        };
        println!(
            "{:<5} {:>2} {:<8} {:<27}  {:<27}{}",
            c.id,
            c.direction.symbol(),
            c.threshold,
            words(paper),
            words(robust),
            if adaptive {
                format!(" {}", words(adapted))
            } else {
                String::new()
            }
        );
    }
    if !summary.judged {
        println!(
            "a smoke run: {} seeds are too few to judge (at least {}); verdicts in parentheses are not judged",
            summary.seeds,
            experiments::report::JUDGED_FROM
        );
    }
    println!("wrote {}", opts.out.display());
    Ok(ExitCode::SUCCESS)
}

/// A claim's median (or share, or worst seed), seeds passing and verdict, for the terminal.
fn verdict_words(c: &experiments::claims::Claim, judged: bool) -> String {
    let passing = c
        .seeds_passing
        .map_or_else(|| "all seeds".into(), |n| format!("{n}/{}", c.seeds));
    let verdict = match (judged, c.pass) {
        (true, true) => "pass",
        (true, false) => "FAIL",
        (false, true) => "(pass)",
        (false, false) => "(fail)",
    };
    format!("{:>10.5} {:<8} {:<6}", c.measured, passing, verdict)
}

/// The suites by their command-line names (`--help` lists them).
fn suite_parser() -> impl clap::builder::TypedValueParser<Value = &'static dyn Suite> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(suites::ALL.iter().map(|s| s.cli_name()))
        .map(|name: String| suites::by_cli_name(&name).expect("one of the possible values"))
}
