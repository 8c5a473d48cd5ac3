//! Helpers shared by the integration tests: the repository's configs, edited copies of them, a
//! scratch directory per test and the `vmc` binary cargo built for the tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The text of `configs/NAME`.
pub fn config_text(name: &str) -> String {
    std::fs::read_to_string(root().join("configs").join(name)).expect("config in the repository")
}

/// `configs/NAME` as a TOML table.
pub fn config_table(name: &str) -> toml::Table {
    toml::from_str(&config_text(name)).expect("the repository's configs parse")
}

/// A fresh, empty directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vmc-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a scratch directory");
    dir
}

/// The configs of `vmc reproduce`.
pub const REPRODUCE_CONFIGS: [&str; 9] = [
    "robust-5dof.toml",
    "goal-babbling-5dof.toml",
    "redundant-5dof.toml",
    "three-link.toml",
    "ur5.toml",
    "panda.toml",
    "tool-pickup.toml",
    "camera-drift.toml",
    "base-drift.toml",
];

/// The configs of `vmc reproduce`, shortened to `trials` trials (the tool pickup and the drift
/// at half), written into `dir`: a reproduce run of a second or so. Goal Babbling's parameters
/// (which have no `trials`: its budget is twice the SOM's trials) are copied as they are, and
/// so are the robots' URDF files.
pub fn short_configs(dir: &Path, trials: u64) {
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    let robots = root().join("configs").join("robots");
    for entry in std::fs::read_dir(robots).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "urdf") {
            std::fs::copy(&path, dir.join("robots").join(path.file_name().unwrap())).unwrap();
        }
    }
    let half = toml::Value::Integer(trials as i64 / 2);
    for name in REPRODUCE_CONFIGS {
        let mut t = config_table(name);
        if t.contains_key("trials") {
            t.insert("trials".into(), toml::Value::Integer(trials as i64));
        }
        if let Some(tool) = t.get_mut("tool").and_then(toml::Value::as_table_mut) {
            tool.insert("at_trial".into(), half.clone());
        }
        if let Some(drift) = t.get_mut("drift").and_then(toml::Value::as_table_mut) {
            drift.insert("from_trial".into(), half.clone());
            drift.insert("over_trials".into(), half.clone());
        }
        std::fs::write(dir.join(name), toml::to_string(&t).unwrap()).unwrap();
    }
}

/// `vmc` (the binary cargo builds for integration tests), run from the workspace root.
pub fn vmc() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vmc"));
    c.current_dir(root()).env("RUST_LOG", "warn");
    c
}

/// Runs `vmc ARGS` and checks the contract for bad input: exit 0 or 1, never a panic (101) or a
/// signal, and a message on stderr when it fails.
pub fn vmc_ok_or_message(args: &[&str]) -> Output {
    let out = vmc().args(args).output().expect("start vmc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    assert!(
        matches!(code, Some(0 | 1)),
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
