//! `vmc check` on good, bad and randomly damaged configs: exit 0 or 1 with a message that names
//! the file.

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

use super::common;
use super::damage::{BASES, mutate, plan};

#[test]
fn vmc_check_exits_0_or_1_on_damaged_configs() {
    let dir = common::scratch("fuzz-check");
    let mut runner = TestRunner::deterministic();
    let (mut ok, mut bad) = (0, 0);
    for k in 0..24 {
        let (base, mutations) = plan().new_tree(&mut runner).unwrap().current();
        let Some(bytes) = mutate(BASES[base], &mutations) else {
            continue;
        };
        let path = dir.join(format!("damaged-{k}.toml"));
        std::fs::write(&path, &bytes).unwrap();
        let out = common::vmc_ok_or_message(&["check", "--config", path.to_str().unwrap()]);
        if out.status.success() {
            ok += 1;
        } else {
            bad += 1;
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(stderr.starts_with(path.to_str().unwrap()), "{stderr}");
        }
    }
    assert!(
        bad > 0,
        "the damage was rejected at least once ({ok} accepted)"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn vmc_check_reports_and_exits_1() {
    let dir = common::scratch("check");
    let good = common::root().join("configs/redundant-5dof.toml");
    let out = common::vmc_ok_or_message(&["check", "--config", good.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("ok"));

    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        common::config_text("redundant-5dof.toml").replacen("trials =", "trails =", 1),
    )
    .unwrap();
    let binary = dir.join("binary.toml");
    std::fs::write(&binary, [0xff, 0xfe, 0x00, 0x80, b'\n']).unwrap();
    let cases = [
        (bad.clone(), "did you mean `trials`?"),
        (dir.join("missing.toml"), "cannot read"),
        (dir.clone(), "cannot read"),
        (binary, "cannot read"),
    ];
    for (path, want) in cases {
        let out = common::vmc_ok_or_message(&["check", "--config", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{}", path.display());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(want) && stderr.contains(path.to_str().unwrap()),
            "{stderr}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A URDF arm's home posture may be left out: `vmc check` computes and prints it, the config
/// trains, and `vmc fk` says where a posture puts the tip and whether the cameras see it.
#[test]
fn a_chain_without_a_home_posture_checks_trains_and_has_a_tip() {
    let dir = common::scratch("no-home");
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    std::fs::copy(
        common::root().join("configs/robots/panda.urdf"),
        dir.join("robots/panda.urdf"),
    )
    .unwrap();
    let text: String = common::config_text("panda.toml")
        .lines()
        .filter(|l| !l.starts_with("home ="))
        .map(|l| format!("{l}\n"))
        .collect();
    let config = dir.join("panda.toml");
    std::fs::write(&config, text).unwrap();
    let path = config.to_str().unwrap();
    let o = common::vmc_ok_or_message(&["check", "--config", path]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("computed: the tip at the work space's centre"),
        "{stdout}"
    );
    let out = dir.join("run");
    let o = common::vmc_ok_or_message(&[
        "train",
        "--config",
        path,
        "--trials",
        "200",
        "--no-test",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("map.json").exists());
    let o = common::vmc_ok_or_message(&["fk", "--config", path, "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fk: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The computed home puts the tip at the box's centre, seen by both cameras.
    let tip: Vec<f64> = fk["tip"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (got, want) in tip.iter().zip([0.475, 0.0, 0.2]) {
        assert!((got - want).abs() < 1e-5, "{tip:?}");
    }
    assert_eq!(fk["cameras"][0]["sees"], true);
    assert_eq!(fk["within_limits"], true);
    let o = common::vmc_ok_or_message(&["fk", "--config", path, "--posture", "0,0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the arm has 7 joints, got 2 angles"));
    std::fs::remove_dir_all(&dir).unwrap();
}
