//! A short soak: `vmc soak` on the paper's setup ends with every number finite and the error
//! bounded; a setup that cannot learn fails it.

use super::common;

#[test]
fn a_short_soak_passes() {
    let config = common::root().join("configs/redundant-5dof.toml");
    let out = common::vmc_ok_or_message(&[
        "soak",
        "--config",
        config.to_str().unwrap(),
        "--trials",
        "20000",
        "--seed",
        "3",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("every number of the map finite: true"),
        "{stdout}"
    );
    // The reported error is a number well under the bound.
    let line = stdout
        .lines()
        .find(|l| l.starts_with("mean error of the last 10000"))
        .unwrap();
    let pct: f64 = line
        .split(": ")
        .nth(1)
        .unwrap()
        .split('%')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(pct.is_finite() && pct < 5.0, "{line}");
}

#[test]
fn a_soak_that_does_not_learn_fails() {
    // A learning rate that is all but zero: the error stays at its random start.
    let dir = common::scratch("soak");
    let mut t = common::config_table("redundant-5dof.toml");
    let eps_out = t["learning"]["eps_out"].as_table_mut().unwrap();
    eps_out.insert("initial".into(), toml::Value::Float(1e-12));
    eps_out.insert("final".into(), toml::Value::Float(1e-12));
    t["learning"]["a_init_scale"] = toml::Value::Float(1e6);
    let path = dir.join("frozen.toml");
    std::fs::write(&path, toml::to_string(&t).unwrap()).unwrap();
    let out = common::vmc_ok_or_message(&[
        "soak",
        "--config",
        path.to_str().unwrap(),
        "--trials",
        "2000",
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("soak failed"));
    let out =
        common::vmc_ok_or_message(&["soak", "--config", path.to_str().unwrap(), "--trials", "0"]);
    assert_eq!(out.status.code(), Some(1));
    std::fs::remove_dir_all(&dir).unwrap();
}
