//! Output files: every file is written under a temporary name beside its final one and renamed
//! into place, so an interrupted run never leaves a half-written file that looks whole. The
//! CSV files of a study are written here too.

use std::io::{self, Write};
use std::path::Path;

use rayon::prelude::*;

use parquet::errors::ParquetError;

use runs::files::write_atomic;

use crate::Error;
use crate::curves::{self, CurveFormat, CurveRun, ParquetOptions};
use crate::study::{Results, SeedResult, VariantId, VariantResult};
use crate::suites::redundancy::landmarks;
use crate::suites::robustness::LONG_BLOCK;
use runs::measure::{error_at, final_error, mean_over};

/// Seeds whose rows are formatted at once, in parallel, before they are written in order:
/// bounds the memory held (about 0.5 MB per seed of 10 000 trials).
const CSV_BATCH: usize = 16;

/// The learning curves (`learning_curve.parquet` or `.csv`, see [`crate::curves`]): one row per
/// variant, seed and trial, for the variants that write curves
/// ([`crate::study::Variant::curves`]); which suites use a variant is in `summary.json`.
pub fn write_learning_curves(
    path: &Path,
    results: &Results,
    format: CurveFormat,
) -> Result<(), Error> {
    // Variant by variant, seed by seed.
    let runs: Vec<(&VariantResult, &SeedResult)> = results
        .iter()
        .filter(|r| r.variant.curves)
        .flat_map(|r| r.seeds.iter().map(move |s| (r, s)))
        .collect();
    match format {
        CurveFormat::Csv => write_learning_curves_csv(path, &runs),
        CurveFormat::Parquet => {
            let runs: Vec<CurveRun<'_>> = runs
                .iter()
                .map(|&(r, s)| CurveRun {
                    variant: r.variant.id.as_str(),
                    seed: s.seed,
                    errors: &s.errors,
                    errors_gross: &s.errors_gross,
                })
                .collect();
            write_atomic(path, |w| {
                curves::write_parquet(w, &runs, ParquetOptions::REPRODUCE).map_err(|e| match e {
                    ParquetError::External(e) => match e.downcast::<io::Error>() {
                        Ok(e) => *e,
                        Err(e) => io::Error::other(e),
                    },
                    e => io::Error::other(e),
                })
            })
            .map_err(Error::from)
        }
    }
}

/// `learning_curve.csv`: the rows of `runs`, formatted in parallel a batch of seeds at a time.
fn write_learning_curves_csv(
    path: &Path,
    runs: &[(&VariantResult, &SeedResult)],
) -> Result<(), Error> {
    write_atomic(path, |w| {
        let mut header = csv::Writer::from_writer(Vec::new());
        header.write_record(["variant", "seed", "trial", "error", "error_gross"])?;
        w.write_all(&header.into_inner().map_err(|e| e.into_error())?)?;
        for batch in runs.chunks(CSV_BATCH) {
            let parts = batch
                .par_iter()
                .map(|&(r, s)| learning_curve_rows(r, s))
                .collect::<io::Result<Vec<_>>>()?;
            for part in parts {
                w.write_all(&part)?;
            }
        }
        Ok(())
    })
    .map_err(Error::from)
}

/// One seed's rows of `learning_curve.csv`.
fn learning_curve_rows(r: &VariantResult, s: &SeedResult) -> io::Result<Vec<u8>> {
    let mut csv = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::with_capacity(40 * s.errors.len()));
    let seed = s.seed.to_string();
    for (t, (e, g)) in s.errors.iter().zip(&s.errors_gross).enumerate() {
        csv.write_record([
            r.variant.id.as_str(),
            &seed,
            &t.to_string(),
            &e.to_string(),
            &g.to_string(),
        ])?;
    }
    csv.into_inner().map_err(|e| e.into_error())
}

/// `long_runs.csv`: the long runs' mean error per block of [`LONG_BLOCK`] trials (what the
/// claims R4 and Fig. 7's long panel are computed from), for both recipes.
pub fn write_long_runs(
    path: &Path,
    paper: &VariantResult,
    robust: &VariantResult,
) -> Result<(), Error> {
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record(["recipe", "seed", "from_trial", "to_trial", "mean_error"])?;
        for (recipe, r) in [("paper", paper), ("robust", robust)] {
            for s in &r.seeds {
                for from in (0..s.errors.len()).step_by(LONG_BLOCK) {
                    let to = (from + LONG_BLOCK).min(s.errors.len());
                    csv.write_record([
                        recipe,
                        &s.seed.to_string(),
                        &from.to_string(),
                        &(to - 1).to_string(),
                        &mean_over(&s.errors, from, to).to_string(),
                    ])?;
                }
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}

/// `candidates.csv`: per remedy candidate and development seed, the numbers of the report's
/// candidate table.
pub fn write_candidates(path: &Path, results: &Results, ids: &[VariantId]) -> Result<(), Error> {
    let rows = ids
        .iter()
        .map(|id| results.get(id))
        .collect::<Result<Vec<_>, _>>()?;
    let (early, late) = (landmarks::EARLY, landmarks::LATE);
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record([
            "variant".to_string(),
            "seed".into(),
            "final_error".into(),
            format!("error_{late}"),
            format!("error_{early}"),
            "trials".into(),
            "probe_moves".into(),
        ])?;
        for r in rows {
            for s in &r.seeds {
                csv.write_record([
                    r.variant.id.to_string(),
                    s.seed.to_string(),
                    final_error(&s.errors).to_string(),
                    error_at(&s.errors, late).to_string(),
                    error_at(&s.errors, early).to_string(),
                    s.stats.trials.to_string(),
                    s.stats.probe_moves.to_string(),
                ])?;
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}

/// `postures.csv`: the posture paths (Fig. 3) of every seed of a variant that measured them.
pub fn write_postures(path: &Path, v: &VariantResult) -> Result<(), Error> {
    let n = v.variant.setup.arm.joint_count();
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        let mut header: Vec<String> = ["seed", "stage", "k", "x", "y", "z", "error"]
            .map(String::from)
            .to_vec();
        header.extend((0..n).map(|j| format!("theta_{j}")));
        csv.write_record(&header)?;
        for s in &v.seeds {
            let Some(paths) = &s.paths else { continue };
            for (stage, p) in [
                ("initial", &paths.initial),
                ("trained", &paths.trained),
                ("pseudo_inverse", &paths.pseudo_inverse),
            ] {
                for (k, ((x, e), theta)) in
                    p.targets.iter().zip(&p.errors).zip(&p.postures).enumerate()
                {
                    let mut row = vec![
                        s.seed.to_string(),
                        stage.into(),
                        k.to_string(),
                        x.x.to_string(),
                        x.y.to_string(),
                        x.z.to_string(),
                        e.to_string(),
                    ];
                    row.extend(theta.iter().map(f64::to_string));
                    csv.write_record(&row)?;
                }
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}
