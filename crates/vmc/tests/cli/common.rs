//! The helpers of the `runs` tests (configs, scratch directories) and the `vmc` binary cargo
//! built for the tests.
#![allow(dead_code)]

use std::process::{Command, Output};

#[path = "../../../runs/tests/it/common.rs"]
mod files;
pub use files::*;

/// `vmc` (the binary cargo builds for integration tests), run from the workspace root.
pub fn vmc() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vmc"));
    c.current_dir(root()).env("RUST_LOG", "warn");
    c
}

/// Runs `vmc ARGS` and checks the contract for bad input: one of the documented exit codes (0
/// success, 1 bad input or a failed check, 2 a usage error, 3 some target not reached), never a
/// panic (101) or a signal, and a message on stderr when it fails.
pub fn vmc_ok_or_message(args: &[&str]) -> Output {
    let out = vmc().args(args).output().expect("start vmc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    assert!(
        matches!(code, Some(0..=3)),
        "vmc {args:?} exited with {:?}: {stderr}",
        out.status
    );
    assert!(
        !stderr.contains("panicked"),
        "vmc {args:?} panicked: {stderr}"
    );
    if code == Some(1) {
        assert!(!stderr.trim().is_empty(), "vmc {args:?} failed silently");
    }
    out
}

/// One row of a learning-curve file: variant, seed, trial, error, gross error.
pub type CurveRow = (String, u64, u64, f64, f64);

/// A learning-curve Parquet file read back with the `parquet` crate's row iterator: its
/// columns (name, physical type, logical and converted type), row groups, and rows (the float32 errors
/// widened to f64, which is exact).
pub struct ParquetCurves {
    pub columns: Vec<(String, String, String)>,
    pub row_groups: usize,
    pub rows: Vec<CurveRow>,
}

/// Reads a learning-curve Parquet file's bytes; panics on anything that is not one.
pub fn read_parquet_curves(bytes: &[u8]) -> ParquetCurves {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::RowAccessor;
    let reader = SerializedFileReader::new(bytes::Bytes::copy_from_slice(bytes))
        .expect("a whole Parquet file");
    let meta = reader.metadata();
    let columns = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| {
            (
                c.name().to_owned(),
                c.physical_type().to_string(),
                format!("{:?} {}", c.logical_type_ref(), c.converted_type()),
            )
        })
        .collect();
    let row_groups = meta.num_row_groups();
    let declared = meta.file_metadata().num_rows();
    let rows: Vec<CurveRow> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|row| {
            let row = row.expect("a whole row");
            (
                row.get_string(0).unwrap().clone(),
                row.get_long(1).unwrap() as u64,
                row.get_long(2).unwrap() as u64,
                f64::from(row.get_float(3).unwrap()),
                f64::from(row.get_float(4).unwrap()),
            )
        })
        .collect();
    assert_eq!(rows.len() as i64, declared, "the footer's row count");
    ParquetCurves {
        columns,
        row_groups,
        rows,
    }
}

/// Reads a learning-curve CSV file's rows.
pub fn read_csv_curves(bytes: &[u8]) -> Vec<CurveRow> {
    let mut r = csv::Reader::from_reader(bytes);
    assert_eq!(
        r.headers().unwrap(),
        vec!["variant", "seed", "trial", "error", "error_gross"]
    );
    r.records()
        .map(|rec| {
            let rec = rec.expect("a whole CSV row");
            (
                rec[0].to_owned(),
                rec[1].parse().unwrap(),
                rec[2].parse().unwrap(),
                rec[3].parse().unwrap(),
                rec[4].parse().unwrap(),
            )
        })
        .collect()
}
