//! Output files: every file is written under a temporary name beside its final one and renamed
//! into place, so an interrupted run never leaves a half-written file that looks whole. The
//! CSV files of a study are written here too.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use parquet::errors::ParquetError;

use crate::Error;
use crate::curves::{self, CurveFormat, CurveRun, ParquetOptions};
use crate::measure::{error_at, final_error, mean_over};
use crate::study::{Results, SeedResult, VariantId, VariantResult};
use crate::suites::redundancy::landmarks;
use crate::suites::robustness::LONG_BLOCK;

/// The temporary name `path` is written under before it is renamed into place.
pub fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Writes `vmc train`'s learning curve, `trial,error,error_gross` and one row per trial: the
/// bytes the `csv` writer wrote from `to_string()` fields (no field needs quoting), through one
/// reused buffer. The floats go through `Display` itself: `ryu`'s shortest digits differ from it
/// where two shortest forms are equally close (`-1149636667324797.2` vs `.3`), so it would not keep
/// the bytes.
pub fn write_learning_curve(
    w: &mut impl Write,
    errors: &[f64],
    errors_gross: &[f64],
) -> io::Result<()> {
    w.write_all(b"trial,error,error_gross\n")?;
    let (mut line, mut ib) = (Vec::with_capacity(64), itoa::Buffer::new());
    for (t, (&e, &g)) in errors.iter().zip(errors_gross).enumerate() {
        line.clear();
        line.extend_from_slice(ib.format(t).as_bytes());
        line.push(b',');
        write!(line, "{e},{g}")?;
        line.push(b'\n');
        w.write_all(&line)?;
    }
    Ok(())
}

/// Writes a file through `write`, atomically (temporary file, flush, sync, rename).
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<(), Error> {
    let tmp = temporary_path(path);
    let io = |action, path: &Path| {
        let path = path.to_owned();
        move |source| Error::Io {
            action,
            path,
            source,
        }
    };
    let file = File::create(&tmp).map_err(io("create", &tmp))?;
    let mut w = BufWriter::new(file);
    write(&mut w)
        .and_then(|()| w.flush())
        .map_err(io("write", &tmp))?;
    w.into_inner()
        .map_err(|e| e.into_error())
        .and_then(|f| f.sync_all())
        .map_err(io("write", &tmp))?;
    std::fs::rename(&tmp, path).map_err(io("move into place", path))
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic(path, |w| w.write_all(bytes))
}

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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The learning-curve writer writes the bytes of the `csv` writer it replaced.
    #[test]
    fn learning_curve_bytes_are_the_csv_writers() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            match state % 4 {
                0 => f64::from_bits(state),
                1 => f64::NAN,
                _ => (state >> 11) as f64 / (1u64 << 53) as f64 * 0.1,
            }
        };
        let errors: Vec<f64> = (0..5000).map(|_| next()).collect();
        let gross: Vec<f64> = (0..5000).map(|_| next()).collect();
        let mut csv = csv::Writer::from_writer(Vec::new());
        csv.write_record(["trial", "error", "error_gross"]).unwrap();
        for (t, (e, g)) in errors.iter().zip(&gross).enumerate() {
            csv.write_record([t.to_string(), e.to_string(), g.to_string()])
                .unwrap();
        }
        let want = csv.into_inner().unwrap();
        let mut got = Vec::new();
        write_learning_curve(&mut got, &errors, &gross).unwrap();
        assert!(got == want);
    }

    #[test]
    fn writes_and_overwrites_without_leaving_the_temporary() {
        let dir = std::env::temp_dir().join(format!("vmc-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.csv");
        write_bytes(&p, b"one").unwrap();
        write_bytes(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(!temporary_path(&p).exists());
        let failed = write_atomic(&p, |_| Err(io::Error::other("interrupted")));
        assert!(matches!(
            failed,
            Err(Error::Io {
                action: "write",
                ..
            })
        ));
        assert_eq!(
            std::fs::read(&p).unwrap(),
            b"two",
            "a failed write keeps the old file"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_path_is_an_error_naming_the_temporary_file() {
        let dir = std::env::temp_dir().join(format!("vmc-output-missing-{}", std::process::id()));
        let e = write_bytes(&dir.join("fig1.svg"), b"<svg/>").unwrap_err();
        assert!(e.to_string().contains("fig1.svg.tmp"), "{e}");
        assert!(!dir.exists());
    }
}
