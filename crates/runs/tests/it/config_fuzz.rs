//! Random damage to valid configs ([`super::damage`]): `Config::parse` never panics and either
//! accepts or explains; an accepted config trains.

use super::damage::{BASES, mutate, plan};

use std::path::Path;

use proptest::prelude::*;
use runs::config::Config;
use runs::training;

/// An accepted config must be usable: a small map trains a few trials without a fault.
fn trains(text: &str) {
    let setup = Config::parse(text, Path::new("f.toml")).unwrap();
    if setup.lattice.len() > 2_000 {
        return; // valid but slow to build here
    }
    let params = setup.config.learning.clone();
    let r = training::train(&setup, params, 1, 20, &|_| ()).expect("a valid config builds a map");
    assert!(r.trained.is_finite());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, ..ProptestConfig::default() })]

    #[test]
    fn parse_never_panics((base, mutations) in plan()) {
        let Some(bytes) = mutate(BASES[base], &mutations) else { return Ok(()) };
        let text = String::from_utf8_lossy(&bytes);
        match Config::parse(&text, Path::new("fuzzed.toml")) {
            Ok(_) => trains(&text),
            Err(e) => {
                let e = e.to_string();
                prop_assert!(e.starts_with("fuzzed.toml: ") && e.len() > "fuzzed.toml: ".len(), "{}", e);
            }
        }
    }
}
