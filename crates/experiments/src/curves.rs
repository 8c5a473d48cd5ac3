//! The per-trial learning curves of `vmc reproduce`: one row per variant, seed and trial,
//! `variant,seed,trial,error,error_gross` (errors are fractions of the work space's size `D`,
//! NaN where the target was not seen), as Apache Parquet (the default) or CSV.
//!
//! The Parquet file ([`write_parquet`]) has one row group per variant, written seed by seed from
//! the runs' own error vectors (no row is held twice), and these columns, every one `REQUIRED`
//! and zstd-compressed:
//!
//! | column | physical type | encoding |
//! |---|---|---|
//! | `variant` | `BYTE_ARRAY` (`STRING`, converted type `UTF8`) | dictionary |
//! | `seed` | `INT64` | `DELTA_BINARY_PACKED` |
//! | `trial` | `INT64` | `DELTA_BINARY_PACKED` |
//! | `error`, `error_gross` | `FLOAT` (f32, [`CurveFloats::F32`]) | `BYTE_STREAM_SPLIT` |
//!
//! The errors are stored as float32: rounded to nearest, a relative change of at most 2^-24
//! (about 6e-8), NaN kept. On the default run (6.4 M rows a file) that is 6.7 bytes per row; as
//! f64 they would take 13.8 (the mantissas are noise that neither the byte split nor zstd can shrink:
//! float32 errors compress by only 16%), over the 10 bytes a row the project allowed. `examples/curve_sizes.rs` measures
//! both from a CSV file.
//! The bytes depend only on the runs: no time stamp, a fixed `created_by`.

use std::io::{self, Write};
use std::path::Path;

use rayon::prelude::*;
use runs::files::write_atomic;

use crate::Error;
use crate::study::{Results, SeedResult, VariantResult};

use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, FloatType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::properties::{WriterProperties, WriterVersion};
use parquet::file::writer::{
    SerializedColumnWriter, SerializedFileWriter, SerializedRowGroupWriter,
};
use parquet::schema::parser::parse_message_type;
use parquet::schema::types::ColumnPath;

/// The learning-curve files' columns, in order.
pub const COLUMNS: [&str; 5] = ["variant", "seed", "trial", "error", "error_gross"];

/// The file format of the per-trial learning curves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveFormat {
    /// `learning_curve.parquet`: see the module docs.
    Parquet,
    /// `learning_curve.csv`: full f64 precision (Rust's shortest round-trip digits), about 66
    /// bytes per row.
    Csv,
}

impl CurveFormat {
    /// The file name of the paper's rule's curves; the robust recipe's add `_robust`.
    pub fn file_name(self, robust: bool) -> &'static str {
        match (self, robust) {
            (Self::Parquet, false) => "learning_curve.parquet",
            (Self::Parquet, true) => "learning_curve_robust.parquet",
            (Self::Csv, false) => "learning_curve.csv",
            (Self::Csv, true) => "learning_curve_robust.csv",
        }
    }

    /// How the errors are stored, in words (for `summary.json` and the report).
    pub fn errors_stored_as(self) -> &'static str {
        match self {
            Self::Parquet => "float32",
            Self::Csv => "float64 (shortest round-trip decimal)",
        }
    }
}

/// The physical type of the Parquet file's two error columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveFloats {
    /// `FLOAT`: what `vmc reproduce` writes.
    F32,
    /// `DOUBLE`: the runs' numbers to the bit; kept to measure what float32 saves.
    F64,
}

/// How a Parquet learning-curve file is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParquetOptions {
    /// The error columns' type.
    pub floats: CurveFloats,
    /// The zstd level (1 ..= 22) of every column.
    pub zstd_level: i32,
}

impl ParquetOptions {
    /// What `vmc reproduce` writes: float32 errors, zstd level 3 (zstd's own default: on the
    /// default run 1.1% smaller than level 1 at the same speed; level 9 saves 0.25% more in
    /// three times the time; see the README).
    pub const REPRODUCE: Self = Self {
        floats: CurveFloats::F32,
        zstd_level: 3,
    };
}

/// One seed's curve: the rows `(variant, seed, t, errors[t], errors_gross[t])`.
#[derive(Clone, Copy, Debug)]
pub struct CurveRun<'a> {
    /// The variant's name.
    pub variant: &'a str,
    /// The seed.
    pub seed: u64,
    /// Per-trial error after the fine move, fraction of `D`.
    pub errors: &'a [f64],
    /// Per-trial error after the gross move, fraction of `D` (as long as `errors`).
    pub errors_gross: &'a [f64],
}

/// Values handed to a column writer at once: bounds the memory of the conversions.
const CHUNK: usize = 8192;

/// The Parquet schema, with the error columns' type.
fn schema(floats: CurveFloats) -> String {
    let float = match floats {
        CurveFloats::F32 => "FLOAT",
        CurveFloats::F64 => "DOUBLE",
    };
    format!(
        "message learning_curve {{
            REQUIRED BYTE_ARRAY variant (STRING);
            REQUIRED INT64 seed;
            REQUIRED INT64 trial;
            REQUIRED {float} error;
            REQUIRED {float} error_gross;
        }}"
    )
}

/// The writer's properties: see the module docs.
fn properties(options: ParquetOptions) -> Result<WriterProperties, ParquetError> {
    let mut b = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_created_by(concat!("vmc ", env!("CARGO_PKG_VERSION"), " (parquet-rs)").into())
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(options.zstd_level)?))
        .set_dictionary_enabled(false);
    for (column, encoding) in [
        ("seed", Encoding::DELTA_BINARY_PACKED),
        ("trial", Encoding::DELTA_BINARY_PACKED),
        ("error", Encoding::BYTE_STREAM_SPLIT),
        ("error_gross", Encoding::BYTE_STREAM_SPLIT),
    ] {
        b = b.set_column_encoding(ColumnPath::from(column), encoding);
    }
    Ok(
        b.set_column_dictionary_enabled(ColumnPath::from("variant"), true)
            .build(),
    )
}

/// Writes `runs` as a Parquet file into `w`: one row group per variant (consecutive runs of one
/// name), seed by seed, in the order given.
///
/// # Errors
/// The writer's (an I/O error of `w` among them), or a seed or trial past `i64::MAX`.
pub fn write_parquet<W: Write + Send>(
    w: W,
    runs: &[CurveRun<'_>],
    options: ParquetOptions,
) -> Result<(), ParquetError> {
    if let Some(r) = runs.iter().find(|r| r.errors.len() != r.errors_gross.len()) {
        return Err(ParquetError::General(format!(
            "{} seed {}: {} errors but {} gross errors",
            r.variant,
            r.seed,
            r.errors.len(),
            r.errors_gross.len()
        )));
    }
    let schema = parse_message_type(&schema(options.floats))?;
    let mut file = SerializedFileWriter::new(w, schema.into(), properties(options)?.into())?;
    for group in runs.chunk_by(|a, b| a.variant == b.variant) {
        let mut rows = file.next_row_group()?;
        // The schema's five columns, in order.
        write_names(next_column(&mut rows)?, group)?;
        write_int64(next_column(&mut rows)?, group, |r, _| to_i64(r.seed))?;
        write_int64(next_column(&mut rows)?, group, |_, t| to_i64(t as u64))?;
        for gross in [false, true] {
            let parts = group
                .iter()
                .map(|r| if gross { r.errors_gross } else { r.errors });
            write_floats(next_column(&mut rows)?, parts, options.floats)?;
        }
        rows.close()?;
    }
    file.close()?;
    Ok(())
}

/// The row group's next column; the writer's error if the schema has no more.
fn next_column<'a, W: Write + Send>(
    rows: &'a mut SerializedRowGroupWriter<'_, W>,
) -> Result<SerializedColumnWriter<'a>, ParquetError> {
    rows.next_column()?
        .ok_or_else(|| ParquetError::General("the schema has fewer columns than written".into()))
}

/// The `variant` column of a row group: each run's name, once per trial.
fn write_names(
    mut col: SerializedColumnWriter<'_>,
    group: &[CurveRun<'_>],
) -> Result<(), ParquetError> {
    let name = ByteArray::from(group[0].variant);
    let typed = col.typed::<ByteArrayType>();
    for r in group {
        let n = r.errors.len();
        let names = vec![name.clone(); n.min(CHUNK)];
        for from in (0..n).step_by(CHUNK) {
            typed.write_batch(&names[..CHUNK.min(n - from)], None, None)?;
        }
    }
    col.close()
}

/// An INT64 column of a row group: `value(run, trial)` for every trial of every run.
fn write_int64(
    mut col: SerializedColumnWriter<'_>,
    group: &[CurveRun<'_>],
    value: impl Fn(&CurveRun<'_>, usize) -> Result<i64, ParquetError>,
) -> Result<(), ParquetError> {
    let typed = col.typed::<Int64Type>();
    let mut values = Vec::with_capacity(CHUNK);
    for r in group {
        for from in (0..r.errors.len()).step_by(CHUNK) {
            let to = (from + CHUNK).min(r.errors.len());
            values.clear();
            for t in from..to {
                values.push(value(r, t)?);
            }
            typed.write_batch(&values, None, None)?;
        }
    }
    col.close()
}

/// One error column of a row group.
fn write_floats<'a>(
    mut col: SerializedColumnWriter<'_>,
    parts: impl Iterator<Item = &'a [f64]>,
    floats: CurveFloats,
) -> Result<(), ParquetError> {
    match floats {
        CurveFloats::F64 => {
            let typed = col.typed::<DoubleType>();
            for part in parts {
                for chunk in part.chunks(CHUNK) {
                    typed.write_batch(chunk, None, None)?;
                }
            }
        }
        CurveFloats::F32 => {
            let typed = col.typed::<FloatType>();
            let mut values = Vec::with_capacity(CHUNK);
            for part in parts {
                for chunk in part.chunks(CHUNK) {
                    values.clear();
                    // Round to nearest; NaN stays NaN.
                    values.extend(chunk.iter().map(|&e| e as f32));
                    typed.write_batch(&values, None, None)?;
                }
            }
        }
    }
    col.close()
}

fn to_i64(v: u64) -> Result<i64, ParquetError> {
    i64::try_from(v).map_err(|_| ParquetError::General(format!("{v} does not fit an INT64")))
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
                write_parquet(w, &runs, ParquetOptions::REPRODUCE).map_err(|e| match e {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn run<'a>(variant: &'a str, seed: u64, e: &'a [f64], g: &'a [f64]) -> CurveRun<'a> {
        CurveRun {
            variant,
            seed,
            errors: e,
            errors_gross: g,
        }
    }

    #[test]
    fn the_same_runs_give_the_same_bytes_and_float32_about_half_of_float64() {
        let e: Vec<f64> = (0..30_000)
            .map(|t| 0.5 / (1.0 + t as f64) * (1.0 + (t as f64 * 0.7).sin() * 0.3))
            .collect();
        let g: Vec<f64> = e.iter().map(|x| 3.0 * x).collect();
        let runs = [
            run("a", 0, &e, &g),
            run("a", 1, &g, &e),
            run("b", 0, &e, &e),
        ];
        let write = |options| {
            let mut bytes = Vec::new();
            write_parquet(&mut bytes, &runs, options).unwrap();
            bytes
        };
        let f32 = write(ParquetOptions::REPRODUCE);
        assert_eq!(f32, write(ParquetOptions::REPRODUCE));
        let f64 = write(ParquetOptions {
            floats: CurveFloats::F64,
            ..ParquetOptions::REPRODUCE
        });
        assert!(f32.starts_with(b"PAR1") && f32.ends_with(b"PAR1"));
        assert!(
            f32.len() * 3 < f64.len() * 2,
            "{} vs {}",
            f32.len(),
            f64.len()
        );
    }

    #[test]
    fn mismatched_lengths_and_bad_levels_are_errors() {
        let (e, g) = ([0.1, 0.2], [0.3]);
        let err = write_parquet(
            Vec::new(),
            &[run("a", 7, &e, &g)],
            ParquetOptions::REPRODUCE,
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("a seed 7: 2 errors but 1"),
            "{err}"
        );
        let bad = ParquetOptions {
            zstd_level: 99,
            ..ParquetOptions::REPRODUCE
        };
        assert!(write_parquet(Vec::new(), &[run("a", 7, &e, &e)], bad).is_err());
    }
}
