//! How big a learning-curve file is as Parquet, per error type and zstd level: reads a
//! `learning_curve.csv` of `vmc reproduce --curves csv` and writes it again as Parquet in
//! memory, printing bytes and bytes per row. The README's sizes come from this.
//!
//! `cargo run --release -p experiments --example curve_sizes -- DIR/learning_curve.csv [LEVEL...]`
#![allow(clippy::print_stdout)]

use anyhow::{Context, Result};
use experiments::curves::{CurveFloats, CurveRun, ParquetOptions, write_parquet};

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .context("usage: curve_sizes FILE.csv [LEVEL...]")?;
    let levels: Vec<i32> = args.map(|a| a.parse()).collect::<Result<_, _>>()?;
    let levels = if levels.is_empty() {
        vec![1, 3, 9, 19]
    } else {
        levels
    };
    // (variant, seed) -> errors, gross errors, in file order.
    let mut runs: Vec<(String, u64, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut csv = csv::Reader::from_path(&path).with_context(|| format!("cannot read {path}"))?;
    let mut rows = 0u64;
    for rec in csv.records() {
        let rec = rec?;
        let (variant, seed) = (&rec[0], rec[1].parse::<u64>()?);
        let (e, g) = (rec[3].parse::<f64>()?, rec[4].parse::<f64>()?);
        match runs.last_mut() {
            Some(r) if r.0 == variant && r.1 == seed => {
                r.2.push(e);
                r.3.push(g);
            }
            _ => runs.push((variant.to_owned(), seed, vec![e], vec![g])),
        }
        rows += 1;
    }
    let csv_bytes = std::fs::metadata(&path)?.len();
    println!(
        "{path}: {rows} rows, CSV {csv_bytes} bytes ({:.2} bytes/row)",
        csv_bytes as f64 / rows as f64
    );
    let runs: Vec<CurveRun<'_>> = runs
        .iter()
        .map(|(v, s, e, g)| CurveRun {
            variant: v,
            seed: *s,
            errors: e,
            errors_gross: g,
        })
        .collect();
    for floats in [CurveFloats::F64, CurveFloats::F32] {
        for &zstd_level in &levels {
            let started = std::time::Instant::now();
            let mut bytes = Vec::new();
            write_parquet(&mut bytes, &runs, ParquetOptions { floats, zstd_level })?;
            println!(
                "{floats:?} zstd {zstd_level:>2}: {:>10} bytes, {:.3} bytes/row, {:.1} s",
                bytes.len(),
                bytes.len() as f64 / rows as f64,
                started.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
