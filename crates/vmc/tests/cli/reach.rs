//! `vmc reach` for programs: a map trained by `vmc train` carries its setup, so `--map` alone
//! reaches in the right world; `--config` must match it; `--json` and `--targets` give
//! machine-readable output with warnings for targets outside the trained work space.

use super::common;
use std::path::Path;

fn train(dir: &Path, config: &str) -> std::path::PathBuf {
    let out = dir.join(config.trim_end_matches(".toml"));
    let cfg = common::root().join("configs").join(config);
    let o = common::vmc_ok_or_message(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--trials",
        "300",
        "--seed",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out.join("map.json")
}

#[test]
fn maps_describe_themselves_and_reach_speaks_json() {
    let dir = common::scratch("reach-json");
    let five = train(&dir, "redundant-5dof.toml");
    let three = train(&dir, "three-link.toml");
    let map: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&five).unwrap()).unwrap();
    assert_eq!(map["origin"]["seed"], 2);
    assert_eq!(map["origin"]["trials"], 300);
    assert!(
        map["origin"]["setup"]
            .as_str()
            .unwrap()
            .contains("[work_space]")
    );

    // The 3-joint map alone: its own arm, no config needed, from anywhere.
    let o = common::vmc_ok_or_message(&[
        "reach",
        "--map",
        three.to_str().unwrap(),
        "--target",
        "0.5,0.0,0.1",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["final_posture"].as_array().unwrap().len(), 3);
    assert_eq!(r["gross_posture"].as_array().unwrap().len(), 3);
    let (e, f) = (
        r["error_m"].as_f64().unwrap(),
        r["error_fraction_of_d"].as_f64().unwrap(),
    );
    assert!((e / 0.6 - f).abs() < 1e-12, "D = 0.6 m");
    // A map trained for 300 trials did not converge, and every reach says so.
    assert_eq!(map["verdict"]["converged"], false);
    let warnings = r["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].as_str().unwrap().contains("did not converge"));
    assert_eq!(r["status"], "reached");
    assert_eq!(
        r["errors_m"].as_array().unwrap().len(),
        r["corrections"].as_u64().unwrap() as usize
            + 1
            + usize::from(r["stop"] == "no_progress" || r["stop"] == "lost")
    );

    // Another arm's config is refused with the reason.
    let other = common::root().join("configs/redundant-5dof.toml");
    let o = common::vmc_ok_or_message(&[
        "reach",
        "--map",
        three.to_str().unwrap(),
        "--config",
        other.to_str().unwrap(),
        "--target",
        "0.5,0.0,0.1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("has another arm than the map"));

    // A batch, JSON lines and CSV; a target outside the work space and below the table warns.
    let targets = dir.join("targets.csv");
    std::fs::write(&targets, "x,y,z\n0.5,0.0,0.1\n-0.5,0,-0.1\n").unwrap();
    let batch = |json: bool| {
        let mut args = vec![
            "reach",
            "--map",
            five.to_str().unwrap(),
            "--targets",
            targets.to_str().unwrap(),
        ];
        if json {
            args.push("--json");
        }
        let o = common::vmc_ok_or_message(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let lines: Vec<serde_json::Value> = batch(true)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    let own = lines[0]["warnings"].as_array().unwrap().len();
    assert!(
        own <= 1,
        "at most the map's own warning inside the work space"
    );
    let warned = lines[1]["warnings"].to_string();
    assert!(warned.contains("below the table") && warned.contains("outside the work space"));
    let csv = batch(false);
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    assert_eq!(rows.headers().unwrap().len(), 3 + 6 + 3 + 5 + 1);
    assert_eq!(rows.records().count(), 2);

    // A map that holds no setup needs --config, and says so.
    let mut old = map.clone();
    old.as_object_mut().unwrap().remove("origin");
    let old_path = dir.join("old.json");
    std::fs::write(&old_path, old.to_string()).unwrap();
    let o = common::vmc_ok_or_message(&[
        "reach",
        "--map",
        old_path.to_str().unwrap(),
        "--target",
        "0.5,0,0.1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("pass the config it was trained on with --config")
    );

    // A bad targets file names the row and the column.
    std::fs::write(&targets, "x,y,z\n0.5,zero,0.1\n").unwrap();
    let o = common::vmc_ok_or_message(&[
        "reach",
        "--map",
        five.to_str().unwrap(),
        "--targets",
        targets.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("row 1 (y)") && stderr.contains("targets.csv"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn check_plots_any_setup() {
    let dir = common::scratch("check-plot");
    let cfg = common::root().join("configs/three-link.toml");
    let o = common::vmc_ok_or_message(&[
        "check",
        "--config",
        cfg.to_str().unwrap(),
        "--plot",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(dir.join("fig1_setup.svg")).unwrap();
    assert!(svg.contains("side view") && svg.trim_end().ends_with("</svg>"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A batch gives one result per row, whatever becomes of a target: an unseen one in the middle
/// does not stop it; the exit code says that not every target was reached.
#[test]
fn a_batch_with_an_unseen_target_gives_every_row() {
    let dir = common::scratch("reach-unseen");
    let five = train(&dir, "redundant-5dof.toml");
    let targets = dir.join("targets.csv");
    std::fs::write(
        &targets,
        "x,y,z\n0.525,0.0,0.1\n1.5,0.0,0.3\n0.4,-0.2,0.15\n",
    )
    .unwrap();
    let o = common::vmc_ok_or_message(&[
        "reach",
        "--map",
        five.to_str().unwrap(),
        "--targets",
        targets.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(3), "some target not reached");
    let rows: Vec<serde_json::Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str().unwrap()).collect();
    assert_eq!(status, ["reached", "target_unseen", "reached"]);
    assert!(rows[1]["error_m"].is_null() && rows[1]["winner"].is_null());
    assert!(
        rows[1]["warnings"]
            .to_string()
            .contains("cannot see the target")
    );
    assert!(rows[2]["error_m"].as_f64().unwrap().is_finite());
    // The same batch as CSV: three rows too.
    let o = common::vmc_ok_or_message(&[
        "reach",
        "--map",
        five.to_str().unwrap(),
        "--targets",
        targets.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let csv = String::from_utf8(o.stdout).unwrap();
    assert_eq!(
        csv::Reader::from_reader(csv.as_bytes()).records().count(),
        3
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// More corrections help a map, and a target beyond the arm's proven reach is flagged and not
/// counted as reached.
#[test]
fn corrections_and_the_reach_warning() {
    let dir = common::scratch("reach-corrections");
    let five = train(&dir, "redundant-5dof.toml");
    let reach_exiting = |target: &str, k: &str, code: i32| {
        let o = common::vmc_ok_or_message(&[
            "reach",
            "--map",
            five.to_str().unwrap(),
            "--target",
            target,
            "--corrections",
            k,
            "--json",
        ]);
        assert_eq!(
            o.status.code(),
            Some(code),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let reach = |target: &str, k: &str| reach_exiting(target, k, 0);
    let none = reach("0.5,0.1,0.1", "0");
    assert_eq!(none["corrections"], 0);
    assert_eq!(none["final_posture"], none["gross_posture"]);
    let three = reach("0.5,0.1,0.1", "3");
    assert!(three["error_m"].as_f64() <= none["error_m"].as_f64());
    // The paper's arm reaches 0.9 m from its shoulder at (0, 0, 0.3): 1.2 m away is beyond.
    let far = reach_exiting("1.2,0.0,0.3", "1", 3);
    assert_eq!(far["status"], "out_of_reach", "{far}");
    assert!(far["error_m"].as_f64().unwrap() > 0.1, "{far}");
    assert!(
        far["warnings"]
            .to_string()
            .contains("out of the arm's reach"),
        "{far}"
    );
    let near = reach("0.6,0.0,0.1", "1");
    assert_eq!(near["status"], "reached");
    assert!(
        !near["warnings"]
            .to_string()
            .contains("out of the arm's reach")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
