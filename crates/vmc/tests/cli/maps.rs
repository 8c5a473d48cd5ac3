//! Saved maps (`map.json`): a round trip exact to the bit, a clear error from `vmc reach` for
//! every kind of damage, and random byte damage never panics `Network::from_json`.

use super::common;
use std::path::Path;

use proptest::prelude::*;
use runs::config::{Config, Setup};
use runs::training;
use visuomotor::{MapFile, Network};

fn setup(name: &str, shape: Option<&[i64]>) -> Setup {
    let mut t = common::config_table(name);
    if let Some(shape) = shape {
        t["lattice"]["shape"] = toml::Value::Array(shape.iter().map(|&s| s.into()).collect());
    }
    Config::parse(&toml::to_string(&t).unwrap(), Path::new(name)).unwrap()
}

fn trained(setup: &Setup, trials: u64) -> Network {
    training::train(setup, setup.config.learning.clone(), 3, trials, &|_| ())
        .unwrap()
        .trained
}

fn all_bits(net: &Network) -> Vec<u64> {
    let mut bits: Vec<u64> = net.numbers().map(f64::to_bits).collect();
    let p = net.params();
    for s in [p.eps, p.sigma, p.eps_out, p.sigma_out] {
        bits.extend([s.initial.to_bits(), s.r#final.to_bits()]);
    }
    bits.extend([p.t_max, p.a_init_scale, p.dv_min].map(f64::to_bits));
    bits
}

#[test]
fn save_and_load_is_exact_to_the_bit() {
    let s = setup("redundant-5dof.toml", None);
    let net = trained(&s, 500);
    let json = net.to_json();
    let back = Network::from_json(&json).unwrap();
    assert_eq!(all_bits(&net), all_bits(&back));
    assert_eq!(net.stats(), back.stats());
    assert_eq!(net.params(), back.params());
    assert_eq!(
        net.topology().lattice().shape(),
        back.topology().lattice().shape()
    );
    assert_eq!(back.to_json(), json, "a second save writes the same bytes");
    // Awkward numbers survive too: subnormals, -0.0, the extremes of f64.
    let mut file = net.to_map_file();
    file.w[0] = [f64::MIN_POSITIVE / 3.0, -0.0, f64::MAX, -f64::MAX];
    file.theta[1][2] = 0.1 + 0.2;
    file.a[2][3] = std::f64::consts::PI * 1e-300;
    let json = serde_json::to_string(&file).unwrap();
    let back = Network::from_json(&json).unwrap().to_map_file();
    for (x, y) in file.w[0].iter().zip(&back.w[0]) {
        assert_eq!(x.to_bits(), y.to_bits());
    }
    assert_eq!(file.theta[1][2].to_bits(), back.theta[1][2].to_bits());
    assert_eq!(file.a[2][3].to_bits(), back.a[2][3].to_bits());
}

/// Edits the map as JSON.
fn edited(json: &str, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(json).unwrap();
    edit(&mut v);
    serde_json::to_string(&v).unwrap()
}

#[test]
fn vmc_reach_explains_every_damaged_map() {
    let dir = common::scratch("maps");
    let five = setup("redundant-5dof.toml", None);
    let json = trained(&five, 200).to_json();
    let three = trained(&setup("three-link.toml", None), 50).to_json();
    let number = json.find("\"theta\":[[").unwrap() + "\"theta\":[[".len();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("good", json.clone().into_bytes(), ""),
        ("empty", Vec::new(), "ends early (truncated?)"),
        (
            "truncated",
            json.as_bytes()[..json.len() / 2].to_vec(),
            "ends early (truncated?)",
        ),
        (
            "one-byte-short",
            json.as_bytes()[..json.len() - 1].to_vec(),
            "ends early",
        ),
        (
            "corrupted",
            {
                let mut b = json.clone().into_bytes();
                b[number] = b'x';
                b
            },
            "expected value",
        ),
        (
            "not-utf8",
            {
                let mut b = json.clone().into_bytes();
                b[number] = 0xff;
                b
            },
            "cannot read",
        ),
        (
            "a-config",
            common::config_text("redundant-5dof.toml").into_bytes(),
            "map file",
        ),
        (
            "version-2",
            edited(&json, |v| v["format_version"] = 2.into()).into_bytes(),
            "format_version is 2, this build reads version 1",
        ),
        (
            "lattice-bigger",
            edited(&json, |v| {
                v["lattice_shape"] = serde_json::json!([7, 12, 5])
            })
            .into_bytes(),
            "w has 336 neurons, expected 420 for lattice_shape [7, 12, 5]",
        ),
        (
            "lattice-zero",
            edited(&json, |v| v["lattice_shape"] = serde_json::json!([7, 0, 4])).into_bytes(),
            "lattice_shape: lattice side 1 must be >= 1",
        ),
        (
            "lattice-huge",
            edited(&json, |v| {
                v["lattice_shape"] = serde_json::json!([1u64 << 40, 1u64 << 20])
            })
            .into_bytes(),
            "expected 1152921504606846976",
        ),
        (
            "joints-4",
            edited(&json, |v| v["joints"] = 4.into()).into_bytes(),
            "theta[0] has 5 numbers, expected 4 for 4 joints",
        ),
        (
            "joints-huge",
            edited(&json, |v| v["joints"] = (usize::MAX / 2).into()).into_bytes(),
            "theta[0] has 5 numbers, expected 9223372036854775807",
        ),
        (
            "joints-1",
            edited(&json, |v| v["joints"] = 1.into()).into_bytes(),
            "joints is 1, expected at least 2",
        ),
        (
            "row-missing",
            edited(&json, |v| {
                v["a"].as_array_mut().unwrap().pop();
            })
            .into_bytes(),
            "a has 335 neurons, expected 336",
        ),
        (
            "null-in-w",
            edited(&json, |v| v["w"][3][1] = serde_json::Value::Null).into_bytes(),
            "w[3][1] is null where a finite number belongs",
        ),
        (
            "nan-string",
            edited(&json, |v| v["theta"][0][0] = "NaN".into()).into_bytes(),
            "invalid type: string \"NaN\", expected f64",
        ),
        (
            "infinity",
            json.replacen(
                &json[number..number + json[number..].find(',').unwrap()],
                "1e999",
                1,
            )
            .into_bytes(),
            "number out of range at line 1 column",
        ),
        (
            "params-bad",
            edited(&json, |v| v["params"]["t_max"] = (-1.0).into()).into_bytes(),
            "learning.t_max: expected a finite number > 0, got -1",
        ),
        (
            "stats-inconsistent",
            edited(&json, |v| v["stats"]["unseen_target"] = (u64::MAX).into()).into_bytes(),
            "exceeds stats.trials",
        ),
        (
            "extra-field",
            edited(&json, |v| v["comment"] = "hi".into()).into_bytes(),
            "unknown field `comment`",
        ),
        (
            "three-joint-map",
            three.into_bytes(),
            "the map has 3 joints, the arm of",
        ),
    ];
    let config = common::root().join("configs/redundant-5dof.toml");
    for (name, bytes, want) in cases {
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, &bytes).unwrap();
        let out = common::vmc_ok_or_message(&[
            "reach",
            "--map",
            path.to_str().unwrap(),
            "--config",
            config.to_str().unwrap(),
            "--target",
            "0.5,0.0,0.1",
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if want.is_empty() {
            assert!(out.status.success(), "{name}: {stderr}");
            assert!(String::from_utf8_lossy(&out.stdout).contains("error:"));
        } else {
            assert_eq!(out.status.code(), Some(1), "{name} was accepted");
            assert!(
                stderr.contains(want),
                "{name}: expected {want:?} in: {stderr}"
            );
            assert!(
                stderr.contains(path.to_str().unwrap()),
                "{name}: the file is named: {stderr}"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Damage aimed at the numbers: a token swapped for one of these.
const TOKENS: [&str; 12] = [
    "null",
    "NaN",
    "1e999",
    "-1e999",
    "-0",
    "18446744073709551615",
    "99999999999999999999",
    "\"\"",
    "[]",
    "{}",
    "0",
    "4294967296",
];

fn small_map() -> String {
    trained(&setup("redundant-5dof.toml", Some(&[3, 2, 2])), 30).to_json()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn random_byte_damage_never_panics(
        ops in prop::collection::vec((any::<usize>(), 0u8..4, any::<u8>(), 0..TOKENS.len()), 1..8)
    ) {
        thread_local!(static MAP: String = small_map());
        let mut bytes = MAP.with(|m| m.clone().into_bytes());
        for (pos, op, b, tok) in ops {
            let at = pos % (bytes.len() + 1);
            match op {
                0 => bytes.insert(at, b),
                1 if at < bytes.len() => { bytes.remove(at); }
                2 if at < bytes.len() => bytes[at] = b,
                _ => {
                    // Replace the number (or other token) around `at`.
                    let is_tok = |c: u8| c.is_ascii_alphanumeric() || b"-+.".contains(&c);
                    let mut lo = at.min(bytes.len());
                    while lo > 0 && is_tok(bytes[lo - 1]) { lo -= 1; }
                    let mut hi = lo;
                    while hi < bytes.len() && is_tok(bytes[hi]) { hi += 1; }
                    bytes.splice(lo..hi, TOKENS[tok].bytes());
                }
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(net) = Network::from_json(&text) {
            prop_assert!(net.is_finite());
        }
        // The same through the typed file, as another tool would build it.
        if let Ok(file) = serde_json::from_str::<MapFile>(&text) {
            let _ = Network::from_map_file(file);
        }
    }
}

#[test]
fn train_rejects_a_trial_count_it_cannot_hold() {
    // Past the config's bound the run would not fit in memory: an error, not a capacity panic.
    let out = common::vmc_ok_or_message(&[
        "train",
        "--config",
        "configs/redundant-5dof.toml",
        "--trials",
        "18000000000000000000",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--trials must be 1 ..="), "{stderr}");
}
