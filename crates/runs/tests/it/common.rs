//! Helpers shared by the integration tests of `runs` and `vmc`: the repository's configs, edited
//! copies of them and a scratch directory per test.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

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

/// The configs of `vmc reproduce`: every shipped config.
pub fn reproduce_configs() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("configs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 10, "{names:?}");
    names
}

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
    for name in reproduce_configs() {
        let mut t = config_table(&name);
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
        std::fs::write(dir.join(&name), toml::to_string(&t).unwrap()).unwrap();
    }
}
