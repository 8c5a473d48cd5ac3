//! No lost or torn results, and the same bytes every time: `vmc reproduce` killed partway never
//! leaves a half-written file under a final name, a rerun overwrites cleanly, and two runs (on 1
//! or 2 threads) write byte-identical files.
#![allow(clippy::print_stderr)]

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use experiments::suites::{baselines, remedies, robustness};
use rand::{RngExt, SeedableRng};

/// Trials per run in the shortened configs.
const TRIALS: u64 = 500;
/// Variants in `learning_curve.csv` (and `learning_curve_robust.csv`), each written once: 4
/// redundancy + 2 tool pickup + 27 ablation variants (the two shipped robots among them), 3 of
/// which are redundancy's; the robustness suite's bodies are theirs, its long run and the remedy
/// candidates write their own files.
const VARIANTS: u64 = 30;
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

/// A whole, parseable file: CSVs with every row, JSON that parses, SVGs that close.
fn assert_whole(name: &str, bytes: &[u8]) {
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
            assert_eq!(rows(text), VARIANTS * SEEDS * TRIALS, "{name}")
        }
        "long_runs.csv" => {
            let blocks = robustness::LONG_FACTOR * TRIALS / robustness::LONG_BLOCK as u64;
            assert_eq!(rows(text), 2 * SEEDS * blocks, "{name}: both recipes")
        }
        "candidates.csv" => assert_eq!(
            rows(text),
            remedies::candidates().len() as u64 * SEEDS,
            "{name}"
        ),
        "postures.csv" => assert_eq!(rows(text), SEEDS * 3 * 50, "{name}"),
        "baselines.csv" => {
            // Per body, learner and seed: 4 measures (+3 of the pickup on the 5-joint arm) and
            // the curve points; the SOM's every 50 trials and the last, Goal Babbling's at its
            // checkpoints, and the pickup curves.
            let som = TRIALS.div_ceil(50) + 1;
            let budget = 2 * TRIALS;
            let regular: Vec<u64> = (0..=budget)
                .step_by(baselines::CHECKPOINT_EVERY as usize)
                .chain([budget])
                .collect::<std::collections::BTreeSet<u64>>()
                .into_iter()
                .collect();
            let gb = regular.len() as u64;
            let at = budget / 2;
            let dense = (at..(at + baselines::DENSE_FOR).min(budget + 1))
                .step_by(baselines::DENSE_EVERY as usize);
            let tool_after: std::collections::BTreeSet<u64> = regular
                .iter()
                .copied()
                .filter(|&m| m >= at)
                .chain(dense)
                .collect();
            let gb_pickup =
                regular.iter().filter(|&&m| m < at).count() as u64 + tool_after.len() as u64;
            let five = 2 * (7 + som + som) + 2 * (7 + gb + gb_pickup);
            let seven = 2 * (4 + som) + 2 * (4 + gb);
            assert_eq!(rows(text), SEEDS * (five + seven), "{name}")
        }
        "summary.json" => {
            let v: serde_json::Value = serde_json::from_str(text).expect("summary.json parses");
            assert!(v["claims"].is_array() && v["commit"].is_string(), "{name}");
        }
        "report.md" => {
            assert!(text.starts_with('#') && text.ends_with('\n'), "{name}");
            assert!(
                text.contains("**A smoke run:**"),
                "--quick says it is a smoke run"
            );
            assert!(!text.contains("**FAIL**"), "a smoke run judges no verdict");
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
    assert_eq!(whole.len(), 18, "{:?}", whole.keys());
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
    assert_eq!(one.len(), 18);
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
        ["learning_curve.csv", "map.json"]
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
