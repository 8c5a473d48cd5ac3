//! A trained map: its file with the setup it was trained on, origin and verdict (`map.json`),
//! loaded with the warnings a user needs (a map that did not converge), and a targets file.
//! ReachTrace with it is [`crate::reaching`].

use std::path::{Path, PathBuf};

use visuomotor::{LatticeTopology, MapFile, Network, Origin, Verdict};

use crate::Error;
use crate::config::{Config, Setup};
use crate::test_protocol::TestCurve;
use crate::training::Run;

/// A map's file name in a run directory.
pub const FILE: &str = "map.json";

/// A map and the world it reaches in.
pub struct Map {
    /// The trained network.
    pub network: Network<LatticeTopology>,
    /// The setup: the map's own, or the `--config` given instead (checked to have the same arm
    /// and cameras).
    pub setup: Setup,
    /// Warnings about the map itself (it did not converge).
    pub warnings: Vec<String>,
    /// Where the map comes from, as its file says (absent: its trainer kept none).
    pub origin: Option<Origin>,
    /// Its trainer's verdict, as its file says (absent: not judged).
    pub verdict: Option<Verdict>,
    /// The sphere no posture of the arm leaves (kept: it takes a moment to compute).
    pub reachable: kinematics::ReachableSphere,
}

impl Map {
    /// A map of `network` in the world of `setup`, with its origin and verdict (and the warnings
    /// of that verdict).
    pub fn new(
        network: Network<LatticeTopology>,
        setup: Setup,
        origin: Option<Origin>,
        verdict: Option<Verdict>,
    ) -> Map {
        Map {
            warnings: map_warnings(verdict.as_ref()),
            reachable: setup.arm.reachable_sphere(),
            network,
            setup,
            origin,
            verdict,
        }
    }
}

/// The map file's [`Origin`] for a run of `setup`: the resolved config, seed, trials, and the
/// trainer's name (`vmc`'s is [`vmc_trainer`]).
pub fn origin(setup: &Setup, seed: u64, trials: u64, trainer: &str) -> Result<Origin, Error> {
    Ok(Origin {
        setup: toml::to_string(&setup.config).map_err(|e| Error::Map {
            path: PathBuf::from(FILE),
            message: format!("cannot write the setup as TOML: {e}"),
        })?,
        seed,
        trials,
        trainer: trainer.to_owned(),
    })
}

/// `vmc`'s name in a map's [`Origin`]: `vmc VERSION (COMMIT)`.
pub fn vmc_trainer(commit: &str) -> String {
    format!("vmc {} ({commit})", env!("CARGO_PKG_VERSION"))
}

/// The commit of the working tree (`git rev-parse HEAD`), or `unknown`.
pub fn commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".into())
}

/// The map file of a finished run: the trained network, its [`Origin`] and its
/// [`diagnose::verdict`](crate::diagnose::verdict), as `vmc train` writes it (`trainer`: the
/// trainer's name in the origin, `vmc`'s is [`vmc_trainer`]).
pub fn map_file(
    setup: &Setup,
    run: &Run,
    test: Option<&TestCurve>,
    trainer: &str,
) -> Result<MapFile, Error> {
    let mut file = run.trained.to_map_file();
    file.origin = Some(origin(setup, run.seed, run.errors.len() as u64, trainer)?);
    file.verdict = crate::diagnose::verdict(setup, run, test);
    Ok(file)
}

/// Loads `map` and the world it reaches in: its own setup, or `config` if given, which must
/// have the same arm and cameras as the map's. A map without a setup (written before maps
/// described themselves) needs `config`.
pub fn load(map: &Path, config: Option<&Path>) -> Result<Map, Error> {
    let text = std::fs::read_to_string(map).map_err(|source| Error::Io {
        action: "read",
        path: map.to_owned(),
        source,
    })?;
    let given = match config {
        Some(path) => Some((path, Config::load(path)?)),
        None => None,
    };
    from_json(&text, map, given)
}

/// [`load`] from the map file's text; `map` only names it in errors, and `config` is the
/// overriding setup with the file it came from.
pub fn from_json(text: &str, map: &Path, config: Option<(&Path, Setup)>) -> Result<Map, Error> {
    let problem = |message: String| Error::Map {
        path: map.to_owned(),
        message,
    };
    let first = text.trim_start().chars().next();
    if first.is_some_and(|c| c != '{') {
        return Err(problem(
            "this is not a map file: a map is the JSON file `vmc train` writes (DIR/map.json); \
             a TOML config is given with --config, or trained into a map with `vmc train \
             --config FILE`"
                .into(),
        ));
    }
    let file = MapFile::from_json(text).map_err(|e| problem(e.to_string()))?;
    let setup = world_of(&file, map, config).map_err(problem)?;
    let (origin, verdict) = (file.origin.clone(), file.verdict.clone());
    let network = Network::from_map_file(file).map_err(|e| problem(e.to_string()))?;
    if network.joints() != setup.arm.joint_count() {
        return Err(problem(format!(
            "the map has {} joints, the arm of {} has {}",
            network.joints(),
            setup.config.name,
            setup.arm.joint_count()
        )));
    }
    Ok(Map::new(network, setup, origin, verdict))
}

/// The setup a map reaches in: its own (from its origin), or `config`, which must then have the
/// same arm and cameras as the map's own.
fn world_of(file: &MapFile, map: &Path, config: Option<(&Path, Setup)>) -> Result<Setup, String> {
    let own = match &file.origin {
        Some(o) => Some(
            Config::parse(&o.setup, &map.join("origin.setup"))
                .map_err(|e| format!("its setup does not load: {e}"))?,
        ),
        None => None,
    };
    match (own, config) {
        (Some(own), None) => Ok(own),
        (None, Some((_, given))) => Ok(given),
        (None, None) => Err(
            "this map holds no setup (its trainer kept none): pass the config it was trained \
             on with --config FILE, or train it again with `vmc train`"
                .into(),
        ),
        (Some(own), Some((path, given))) => {
            for (what, same) in [
                ("arm", given.config.arm == own.config.arm),
                ("cameras", given.config.cameras == own.config.cameras),
            ] {
                if !same {
                    return Err(format!(
                        "--config {} has another {what} than the map was trained on ({}): a \
                         map only reaches in its own world; leave --config out to use the \
                         map's setup",
                        path.display(),
                        own.config.name
                    ));
                }
            }
            Ok(given)
        }
    }
}

/// The warnings about a map with this verdict: one if it did not converge (with the cause its
/// trainer found), none if it did or was not judged.
pub fn map_warnings(verdict: Option<&Verdict>) -> Vec<String> {
    verdict
        .filter(|v| !v.converged)
        .map(|v| {
            format!(
                "this map did not converge in training: its {} is {}% of D, above {}{}; its \
                 reaches may be far off",
                v.measured_as
                    .as_deref()
                    .unwrap_or("mean training error of the last 100 trials"),
                crate::format::num(100.0 * v.final_error),
                crate::format::level(),
                v.cause
                    .as_ref()
                    .map(|c| format!("; {c}"))
                    .unwrap_or_default()
            )
        })
        .into_iter()
        .collect()
}

/// The targets of a CSV file with a header `x,y,z` (metres), one per row.
pub fn read_targets(path: &Path) -> Result<Vec<[f64; 3]>, Error> {
    let bad = |message: String| Error::Map {
        path: path.to_owned(),
        message,
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
    let header: Vec<String> = r
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(|h| h.trim().to_owned())
        .collect();
    if header != ["x", "y", "z"] {
        return Err(bad(format!(
            "the header is {header:?}, expected x,y,z (metres)"
        )));
    }
    r.records()
        .enumerate()
        .map(|(i, rec)| {
            let rec = rec.map_err(|e| bad(e.to_string()))?;
            let mut p = [0.0; 3];
            for (k, field) in rec.iter().enumerate().take(3) {
                p[k] = field
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        bad(format!(
                            "row {} ({}): {:?} is not a finite number",
                            i + 1,
                            ["x", "y", "z"][k],
                            field
                        ))
                    })?;
            }
            Ok(p)
        })
        .collect()
}
