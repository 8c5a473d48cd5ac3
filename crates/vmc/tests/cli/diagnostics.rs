//! The diagnostics follow the very run `vmc train` makes, and `vmc train` ends with a verdict.

use super::common;
use std::path::Path;

use runs::config::Config;
use runs::diagnose::{self, EVERY};
use runs::measure::mean_over;
use runs::training;

#[test]
fn a_trace_diagnoses_the_run_train_makes() {
    let text = common::config_text("redundant-5dof.toml");
    let setup = Config::parse(&text, Path::new("redundant-5dof.toml")).unwrap();
    let trials = 350;
    let params = setup.config.learning.clone();
    let run = training::train(&setup, params.clone(), 4, trials, &|_| ()).unwrap();
    let (trace, traced) = diagnose::trace(&setup, params, 4, trials, &|_| ()).unwrap();
    assert_eq!(traced.errors, run.errors);
    assert_eq!(
        traced
            .trained
            .numbers()
            .map(f64::to_bits)
            .collect::<Vec<_>>(),
        run.trained.numbers().map(f64::to_bits).collect::<Vec<_>>()
    );
    let at: Vec<u64> = trace.iter().map(|d| d.trial).collect();
    assert_eq!(at, [100, 200, 300, 350]);
    for d in &trace {
        let hi = d.trial as usize;
        let lo = hi.saturating_sub(EVERY as usize);
        assert_eq!(d.error, mean_over(&run.errors, lo, hi), "trial {hi}");
        assert_eq!(d.error_gross, mean_over(&run.errors_gross, lo, hi));
        assert!((0.0..=1.0).contains(&d.collapsed) && (0.0..=1.0).contains(&d.topographic_error));
        assert!(d.sigma3_p10 <= d.sigma3_median && d.sigma3_median.is_finite());
    }
}

#[test]
fn train_says_whether_the_map_converged() {
    let dir = common::scratch("verdict");
    let out = common::vmc()
        .args([
            "train",
            "--config",
            "configs/redundant-5dof.toml",
            "--trials",
            "300",
        ])
        .args(["--diagnostics", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    // 300 trials are far from 1%: a warning that names the level and a cause.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("not converged") && stderr.contains("above 1%"),
        "{stderr}"
    );
    assert!(
        !stderr.contains('\u{1b}'),
        "no colour codes in a pipe: {stderr}"
    );
    let csv = std::fs::read_to_string(dir.join("diagnostics.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
    assert!(csv.starts_with("seed,trial,"), "{csv}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_verdict_travels_with_the_map_and_reach_warns() {
    let dir = common::scratch("reach-verdict");
    let train = common::vmc()
        .args([
            "train",
            "--config",
            "configs/redundant-5dof.toml",
            "--trials",
            "200",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(train.status.success());
    let map = dir.join("map.json");
    let file = visuomotor::MapFile::from_json(&std::fs::read_to_string(&map).unwrap()).unwrap();
    let verdict = file.verdict.expect("vmc train writes its verdict");
    assert!(!verdict.converged && verdict.final_error > verdict.level);
    assert!(verdict.cause.is_some_and(|c| !c.is_empty()));
    let reach = common::vmc()
        .args([
            "reach",
            "--config",
            "configs/redundant-5dof.toml",
            "--target",
            "0.5,0,0.1",
        ])
        .arg("--map")
        .arg(&map)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&reach.stderr);
    assert!(reach.status.success(), "{stderr}");
    assert!(stderr.contains("did not converge"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}
