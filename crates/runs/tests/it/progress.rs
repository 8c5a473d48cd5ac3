//! `training::train` reports its progress in batches that add up to the run.

use super::common;
use std::path::Path;
use std::sync::Mutex;

use runs::config::Config;
use runs::training::{self, PROGRESS_EVERY};

#[test]
fn progress_batches_add_up_to_the_trials() {
    let setup = Config::parse(
        &common::config_text("three-link.toml"),
        Path::new("three-link.toml"),
    )
    .unwrap();
    for trials in [1, PROGRESS_EVERY, 2 * PROGRESS_EVERY + 7] {
        let calls = Mutex::new(Vec::new());
        let params = setup.config.learning.clone();
        training::train(&setup, params, 0, trials, &|k| {
            calls.lock().unwrap().push(k)
        })
        .unwrap();
        let calls = calls.into_inner().unwrap();
        assert_eq!(calls.iter().sum::<u64>(), trials, "{calls:?}");
        assert_eq!(
            calls.len() as u64,
            trials.div_ceil(PROGRESS_EVERY),
            "{calls:?}"
        );
    }
}
