//! No lost or torn results, and the same bytes every time: `vmc reproduce` killed partway never
//! leaves a half-written file under a final name, a rerun overwrites cleanly, and two runs (on 1
//! or 2 threads) write byte-identical files.
#![allow(clippy::print_stderr)]

use super::common;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use experiments::catalogue;
use experiments::suites::{baselines, remedies, robustness};
use rand::{RngExt, SeedableRng};

/// Trials per run in the shortened configs.
const TRIALS: u64 = 500;
/// Variants in `learning_curve.parquet` (and `learning_curve_robust.parquet`), each written once:
/// every suite's variants that keep curves (the long runs and the remedy candidates write files
/// of their own).
fn curve_variants() -> u64 {
    let configs = common::root().join("configs");
    let all = experiments::reproduce::variants_of(experiments::suites::ALL, &configs).unwrap();
    all.iter().filter(|v| v.curves).count() as u64
}
/// The files a whole `vmc reproduce` writes: the figures, tables, curves, report and summary.
const OUTPUT_FILES: usize = 20;
/// Seeds of `--quick`.
const SEEDS: u64 = 2;

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect()
}

fn reproduce(configs: &Path, out: &Path) -> std::process::Command {
    let mut c = common::vmc();
    c.args(["reproduce", "--quick", "--configs"])
        .arg(configs)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

/// A whole, parseable file: Parquet and CSVs with every row, JSON that parses, SVGs that close.
fn assert_whole(name: &str, bytes: &[u8]) {
    if name.ends_with(".parquet") {
        assert!(
            matches!(
                name,
                "learning_curve.parquet" | "learning_curve_robust.parquet"
            ),
            "unexpected output file {name}"
        );
        let curves = common::read_parquet_curves(bytes);
        let variants = curve_variants();
        assert!(variants >= 30, "{variants} variants keep curves");
        assert_eq!(
            curves.row_groups as u64, variants,
            "{name}: one per variant"
        );
        assert_eq!(
            curves.rows.len() as u64,
            variants * SEEDS * TRIALS,
            "{name}"
        );
        return;
    }
    let text = std::str::from_utf8(bytes).unwrap_or_else(|_| panic!("{name} is not UTF-8"));
    let rows = |text: &str| {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let width = r.headers().unwrap().len();
        r.records()
            .map(|rec| assert_eq!(rec.expect("a whole CSV row").len(), width, "{name}"))
            .count() as u64
    };
    match name {
        "learning_curve.csv" | "learning_curve_robust.csv" => {
            assert_eq!(rows(text), curve_variants() * SEEDS * TRIALS, "{name}")
        }
        "long_runs.csv" => {
            let blocks = catalogue::LONG_FACTOR * TRIALS / robustness::LONG_BLOCK as u64;
            assert_eq!(rows(text), 2 * SEEDS * blocks, "{name}: both recipes")
        }
        "candidates.csv" => assert_eq!(
            rows(text),
            remedies::candidates().len() as u64 * SEEDS,
            "{name}"
        ),
        "postures.csv" => assert_eq!(rows(text), SEEDS * 3 * 50, "{name}"),
        "baselines.csv" => {
            // Per body, learner, seed, curve and checkpoint: one row per k = 0..3. Goal
            // Babbling is tested at twice the SOM's trials of the grid, in movements; the tool
            // fork (5-joint arm, all three learners) at the pickup and after it.
            let mut r = csv::Reader::from_reader(text.as_bytes());
            let mut groups: BTreeMap<(String, String, String, String, u64), usize> =
                BTreeMap::new();
            for rec in r.records() {
                let rec = rec.expect("a whole CSV row");
                assert_eq!(rec.len(), 10, "{name}");
                let key = |i: usize| rec[i].to_string();
                let movement: u64 = rec[4].parse().expect("a movement count");
                *groups
                    .entry((key(0), key(1), key(2), key(3), movement))
                    .or_default() += 1;
            }
            assert!(
                groups.values().all(|&n| n == 4),
                "{name}: k = 0..3 everywhere"
            );
            let gb_run: Vec<u64> = groups
                .keys()
                .filter(|(b, l, s, c, _)| {
                    b == "new-5dof" && l == "Goal Babbling" && s == "0" && c == "run"
                })
                .map(|k| k.4)
                .collect();
            let grid: Vec<u64> = baselines::GRID
                .into_iter()
                .filter(|&t| t < TRIALS)
                .chain([TRIALS])
                .map(|t| 2 * t)
                .collect();
            assert_eq!(gb_run, grid, "{name}: Goal Babbling's checkpoints");
            for body in ["new-5dof", "new-7dof"] {
                for learner in baselines::LEARNERS {
                    for curve in ["run", "pickup"] {
                        let n = groups
                            .keys()
                            .filter(|(b, l, _, c, _)| b == body && l == learner && c == curve)
                            .count();
                        let want_pickup = body == "new-5dof";
                        assert_eq!(
                            n > 0,
                            curve == "run" || want_pickup,
                            "{name}: {body} {learner} {curve}"
                        );
                    }
                }
            }
        }
        "summary.json" => {
            let v: serde_json::Value = serde_json::from_str(text).expect("summary.json parses");
            assert!(v["claims"].is_array() && v["commit"].is_string(), "{name}");
            assert_eq!(
                v["curves"],
                serde_json::json!({
                    "files": ["learning_curve.parquet", "learning_curve_robust.parquet"],
                    "columns": ["variant", "seed", "trial", "error", "error_gross"],
                    "errors": "float32",
                }),
                "{name}: the default curves"
            );
        }
        "report.md" => {
            assert!(text.starts_with('#') && text.ends_with('\n'), "{name}");
            assert!(
                text.contains("**A smoke run:**"),
                "--quick says it is a smoke run"
            );
            assert!(!text.contains("**FAIL**"), "a smoke run judges no verdict");
            assert!(
                text.contains("`learning_curve.parquet` and `learning_curve_robust.parquet`"),
                "{name} names the curve files"
            );
        }
        n if n.ends_with(".svg") => assert!(text.trim_end().ends_with("</svg>"), "{name}"),
        "viewer.html" => {
            assert!(text.starts_with("<!DOCTYPE html>"), "{name}");
            assert!(text.trim_end().ends_with("</html>"), "{name}");
            assert!(
                text.contains("const DATA = {\"title\""),
                "{name}: data embedded"
            );
        }
        n => panic!("unexpected output file {n}"),
    }
}

#[test]
fn killed_runs_leave_no_torn_files_and_reruns_overwrite_cleanly() {
    let dir = common::scratch("torn");
    let configs = dir.join("configs");
    common::short_configs(&configs, TRIALS);
    let base = dir.join("whole");
    let started = Instant::now();
    assert!(reproduce(&configs, &base).status().unwrap().success());
    let whole_time = started.elapsed();
    let whole = files(&base);
    assert_eq!(whole.len(), OUTPUT_FILES, "{:?}", whole.keys());
    for (name, bytes) in &whole {
        assert_whole(name, bytes);
    }

    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
    let (mut partial, mut temporaries) = (0, 0);
    let mut last = PathBuf::new();
    for k in 0..8 {
        let out = dir.join(format!("killed-{k}"));
        std::fs::create_dir_all(&out).unwrap();
        let mut child = reproduce(&configs, &out).spawn().unwrap();
        if k % 2 == 0 {
            // Anywhere in the run.
            std::thread::sleep(whole_time.mul_f64(rng.random_range(0.1..1.0)));
        } else {
            // In the writing phase: as soon as the first file appears, then a little later.
            let t0 = Instant::now();
            while std::fs::read_dir(&out).unwrap().next().is_none() && t0.elapsed() < whole_time * 3
            {
                std::thread::sleep(Duration::from_micros(200));
            }
            std::thread::sleep(Duration::from_micros(rng.random_range(0..20_000)));
        }
        let _ = child.kill(); // SIGKILL: no destructor, no flush
        child.wait().unwrap();
        let found = files(&out);
        for (name, bytes) in &found {
            if name.ends_with(".tmp") {
                temporaries += 1;
                continue;
            }
            assert_whole(name, bytes);
            assert_eq!(
                bytes, &whole[name],
                "kill {k}: {name} differs from a whole run's"
            );
        }
        if found.keys().filter(|n| !n.ends_with(".tmp")).count() < whole.len() {
            partial += 1;
        }
        last = out;
    }
    // What the kills hit, seen with --nocapture.
    eprintln!("{partial} of 8 kills left an unfinished directory; {temporaries} temporary files");

    // A rerun into the last killed directory replaces whatever it left.
    assert!(reproduce(&configs, &last).status().unwrap().success());
    assert_eq!(
        files(&last),
        whole,
        "the rerun writes the whole run's files, no temporaries"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn same_seed_same_bytes_on_one_or_two_threads() {
    let dir = common::scratch("determinism");
    let configs = dir.join("configs");
    common::short_configs(&configs, TRIALS);
    let run = |name: &str, threads: &str| {
        let out = dir.join(name);
        let status = reproduce(&configs, &out)
            .env("RAYON_NUM_THREADS", threads)
            .status()
            .unwrap();
        assert!(status.success());
        files(&out)
    };
    let one = run("one-thread", "1");
    let two = run("two-threads", "2");
    let again = run("two-threads-again", "2");
    assert_eq!(one.len(), OUTPUT_FILES);
    for curves in ["learning_curve.parquet", "learning_curve_robust.parquet"] {
        assert!(one.contains_key(curves), "{curves} is compared too");
    }
    for (name, bytes) in &one {
        assert_eq!(Some(bytes), two.get(name), "{name}: 1 vs 2 threads");
        assert_eq!(
            Some(bytes),
            again.get(name),
            "{name}: two runs on 2 threads"
        );
    }
    assert_eq!(
        one.keys().collect::<Vec<_>>(),
        two.keys().collect::<Vec<_>>()
    );

    // `vmc train`: the same map and curve to the byte.
    let config = common::root().join("configs/redundant-5dof.toml");
    let train = |name: &str| {
        let out = dir.join(name);
        let o = common::vmc_ok_or_message(&[
            "train",
            "--config",
            config.to_str().unwrap(),
            "--trials",
            "2000",
            "--seed",
            "5",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success());
        files(&out)
    };
    let (a, b) = (train("train-a"), train("train-b"));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        ["learning_curve.csv", "map.json", "test_error.csv"]
    );
    assert_eq!(a, b);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn curves_none_skips_the_per_trial_files() {
    let dir = common::scratch("curves-none");
    let configs = dir.join("configs");
    common::short_configs(&configs, TRIALS);
    let out = dir.join("out");
    let status = reproduce(&configs, &out)
        .args(["--suite", "tool-pickup", "--curves", "none"])
        .status()
        .unwrap();
    assert!(status.success());
    let written = files(&out);
    assert!(written.contains_key("summary.json") && written.contains_key("report.md"));
    assert!(
        !written.keys().any(|k| k.starts_with("learning_curve")),
        "{:?}",
        written.keys()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The default curves (Parquet) hold the CSV's rows: the same variants, seeds and trials, the
/// errors rounded to float32 and nothing else; the claims' measures computed from them agree
/// with the run's own f64 errors; and the format changes no other file.
#[test]
fn parquet_curves_are_the_csv_rows_as_float32() {
    use runs::measure::final_error;
    use runs::stats::median;

    let dir = common::scratch("curves-parquet");
    let configs = dir.join("configs");
    common::short_configs(&configs, TRIALS);
    let run = |name: &str, curves: &[&str]| {
        let out = dir.join(name);
        let status = reproduce(&configs, &out)
            .args(["--suite", "tool-pickup"])
            .args(curves)
            .status()
            .unwrap();
        assert!(status.success());
        files(&out)
    };
    let pq = run("parquet", &[]);
    let csv = run("csv", &["--curves", "csv"]);

    for (file, robust) in [("learning_curve", false), ("learning_curve_robust", true)] {
        let want = common::read_csv_curves(&csv[&format!("{file}.csv")]);
        let got = common::read_parquet_curves(&pq[&format!("{file}.parquet")]);
        let columns: Vec<(&str, &str, &str)> = got
            .columns
            .iter()
            .map(|(n, p, l)| (n.as_str(), p.as_str(), l.as_str()))
            .collect();
        assert_eq!(
            columns,
            [
                ("variant", "BYTE_ARRAY", "Some(String) UTF8"),
                ("seed", "INT64", "None NONE"),
                ("trial", "INT64", "None NONE"),
                ("error", "FLOAT", "None NONE"),
                ("error_gross", "FLOAT", "None NONE"),
            ]
        );
        // The tool-pickup suite: new-5dof-tool and old-5dof-tool.
        assert_eq!(got.row_groups, 2, "{file}: one row group per variant");
        assert_eq!(got.rows.len() as u64, 2 * SEEDS * TRIALS, "{file}");
        assert_eq!(got.rows.len(), want.len(), "{file}");
        let mut nan = 0;
        for (g, w) in got.rows.iter().zip(&want) {
            assert_eq!((&g.0, g.1, g.2), (&w.0, w.1, w.2), "{file}");
            for (pq, f64) in [(g.3, w.3), (g.4, w.4)] {
                // Round to nearest float32; NaN where the target was not seen stays NaN.
                let float32 = f64 as f32;
                assert!(
                    pq.to_bits() == f64::from(float32).to_bits() || (pq.is_nan() && f64.is_nan()),
                    "{file} {w:?}: {pq} is not {f64} as float32"
                );
                nan += usize::from(f64.is_nan());
            }
        }
        // A claim-like statistic: per variant, the median over seeds of the final error (the
        // mean of the last 100 trials), from the file and from the run's f64 errors.
        let mut by_run: BTreeMap<(String, u64), (Vec<f64>, Vec<f64>)> = BTreeMap::new();
        for (g, w) in got.rows.iter().zip(&want) {
            let e = by_run.entry((g.0.clone(), g.1)).or_default();
            e.0.push(g.3);
            e.1.push(w.3);
        }
        let mut variants: BTreeMap<&str, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
        for ((variant, _), (pq, f64)) in &by_run {
            let v = variants.entry(variant.as_str()).or_default();
            v.0.push(final_error(pq));
            v.1.push(final_error(f64));
        }
        assert_eq!(variants.len(), 2);
        for (variant, (pq, f64)) in &variants {
            let (a, b) = (median(pq), median(f64));
            assert!(b.is_finite() && b > 0.0, "{variant}: {b}");
            let relative = (a - b).abs() / b;
            assert!(
                relative <= 1e-6,
                "{file} {variant}: median final error {a} from the Parquet file vs {b}: {relative:e}"
            );
            eprintln!("{file} {variant}: relative difference {relative:e}");
        }
        eprintln!("{file}: {nan} NaN errors kept; robust: {robust}");
    }
    // Everything else is the same, but for the report and summary naming the curve files.
    let others = |f: &BTreeMap<String, Vec<u8>>| -> BTreeMap<String, Vec<u8>> {
        f.iter()
            .filter(|(n, _)| {
                !n.starts_with("learning_curve") && *n != "summary.json" && *n != "report.md"
            })
            .map(|(n, b)| (n.clone(), b.clone()))
            .collect()
    };
    assert!(!others(&pq).is_empty());
    assert!(
        others(&pq) == others(&csv),
        "the curve format changes no other file"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
