//! Keeping a map: a trained network saved as JSON and loaded back, exactly to the bit.

use serde::{Deserialize, Serialize};
use som_lattice::Lattice;

use crate::VisuomotorError;
use crate::network::{Network, Stats};
use crate::params::LearningParams;
use crate::topology::LatticeTopology;
use crate::whitening::Whitening;

/// The version of the map file format this crate writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// The on-disk form of a [`Network`] on a lattice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// Always [`FORMAT_VERSION`] when written by this crate.
    pub format_version: u32,
    /// The lattice's side lengths.
    pub lattice_shape: Vec<usize>,
    /// The number of joints `n`.
    pub joints: usize,
    /// The learning parameters, schedules included.
    pub params: LearningParams,
    /// The counters; `stats.trials` is the schedules' position.
    pub stats: Stats,
    /// `w_s` per neuron.
    pub w: Vec<[f64; 4]>,
    /// `theta_s` per neuron (`n` angles each).
    pub theta: Vec<Vec<f64>>,
    /// `A_s` per neuron, row-major `n x 4` (`4 n` numbers each).
    pub a: Vec<Vec<f64>>,
    /// The world's image units per unit tangent that the map divides every image by
    /// ([`world::World::image_scale`]). Absent: 1 (the simulated cameras of focal length 1),
    /// and not written when 1.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub image_scale: f64,
    /// The transform the learner sees its images through, when it learns with whitening
    /// (`learning.remedies.whiten`); `w` and `a` are in its coordinates. Absent: none (and not
    /// written, so maps without it keep their bytes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whitening: Option<Whitening>,
    /// The adaptation detector's state (the remedy `learning.remedies.adapt`), so that a resumed
    /// run keeps its baseline and any episode under way. Absent: no detector has run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptation: Option<crate::Adaptation>,
    /// Whether training converged, as its trainer judged it (absent: not judged). The network
    /// itself cannot know: the error is measured by whoever simulates the world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
    /// Where the map comes from, so that it can be used without its trainer's files (absent:
    /// its trainer kept none, e.g. a map saved by a program of its own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<Origin>,
}

/// What a map was trained on and how: kept with it by its trainer. The network cannot read the
/// setup (it knows no geometry); the trainer that wrote it can.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    /// The whole setup the map was trained on (arm, cameras, work space, lattice, learning), in
    /// the trainer's own format (for `vmc`, the resolved TOML config).
    pub setup: String,
    /// The seed of the run.
    pub seed: u64,
    /// The trials it was trained for.
    pub trials: u64,
    /// The trainer's name and version, and its commit where known (`vmc 0.1.0 (abc123)`).
    pub trainer: String,
}

/// A trainer's verdict on a map, kept with it so that its users are warned.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Verdict {
    /// Whether the final error is at most `level`.
    pub converged: bool,
    /// The error at the end of training (a fraction of the work space's size `D`), as
    /// `measured_as` says.
    pub final_error: f64,
    /// The level it was judged against (a fraction of `D`).
    pub level: f64,
    /// What a diagnosis found, when it did not converge.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cause: Option<String>,
    /// What `final_error` is, in words (absent in maps written before it was said: the mean
    /// training error of the last 100 trials).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_as: Option<String>,
}

impl MapFile {
    /// The map file of `json`, checked as JSON only ([`Network::from_map_file`] checks the rest).
    pub fn from_json(json: &str) -> Result<Self, VisuomotorError> {
        serde_json::from_str(json).map_err(|e| describe_json_error(json, &e))
    }

    /// The file as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a finite network serialises")
    }
}

impl MapFile {
    /// The neurons and the numbers each holds agree with the lattice (`nodes` neurons) and the
    /// joints: checked before anything is sized by them, so that a corrupted file cannot
    /// make the reader allocate.
    fn check_sizes(&self, nodes: usize) -> Result<(), String> {
        for (field, len) in [
            ("w", self.w.len()),
            ("theta", self.theta.len()),
            ("a", self.a.len()),
        ] {
            if len != nodes {
                return Err(format!(
                    "{field} has {len} neurons, expected {nodes} for lattice_shape {:?}",
                    self.lattice_shape
                ));
            }
        }
        let n = self.joints;
        if n < 2 {
            return Err(format!("joints is {n}, expected at least 2"));
        }
        // theta first: once its rows hold n numbers each, 4 n cannot overflow.
        for (field, rows, per_joint) in [("theta", &self.theta, 1), ("a", &self.a, 4)] {
            let width = per_joint * n;
            if let Some(i) = rows.iter().position(|r| r.len() != width) {
                return Err(format!(
                    "{field}[{i}] has {} numbers, expected {width} for {n} joints",
                    rows[i].len()
                ));
            }
        }
        Ok(())
    }
}

impl Stats {
    /// No counter exceeds the trials, and the trials still count as an `f64`.
    fn check(&self) -> Result<(), String> {
        let st = self;
        // The schedules read `trials` as an f64: beyond 2^53 it would no longer count.
        if st.trials > 1 << 53 {
            return Err(format!(
                "stats.trials is {}, expected at most 2^53",
                st.trials
            ));
        }
        let skipped = [st.unseen_target, st.unseen_gross, st.unseen_fine]
            .iter()
            .try_fold(0u64, |acc, &x| acc.checked_add(x));
        for (field, count) in [
            ("unseen_target + unseen_gross + unseen_fine", skipped),
            ("a_updates_skipped", Some(st.a_updates_skipped)),
            ("theta_updates_skipped", Some(st.theta_updates_skipped)),
            ("probe_moves", Some(st.probe_moves)),
            ("unseen_probe", Some(st.unseen_probe)),
        ] {
            if count.is_none_or(|c| c > st.trials) {
                return Err(format!(
                    "stats.{field} exceeds stats.trials = {}",
                    st.trials
                ));
            }
        }
        Ok(())
    }
}

impl Network<LatticeTopology> {
    /// The network in its on-disk form.
    pub fn to_map_file(&self) -> MapFile {
        let n = self.joints;
        MapFile {
            format_version: FORMAT_VERSION,
            lattice_shape: self.topology.lattice().shape().to_vec(),
            joints: n,
            params: self.params.clone(),
            stats: self.stats,
            w: self.w.clone(),
            theta: self.theta.chunks_exact(n).map(<[f64]>::to_vec).collect(),
            a: self.a.chunks_exact(4 * n).map(<[f64]>::to_vec).collect(),
            image_scale: self.image_scale,
            whitening: self.whitening.clone(),
            adaptation: self.adaptation,
            verdict: None,
            origin: None,
        }
    }

    /// Rebuilds a network, checking the version, the dimensions and that every number is finite.
    pub fn from_map_file(file: MapFile) -> Result<Self, VisuomotorError> {
        if file.format_version != FORMAT_VERSION {
            return Err(VisuomotorError::MapFormat(format!(
                "format_version is {}, this build reads version {FORMAT_VERSION}",
                file.format_version
            )));
        }
        let lattice = Lattice::new(&file.lattice_shape)
            .map_err(|e| VisuomotorError::MapFormat(format!("lattice_shape: {e}")))?;
        file.check_sizes(lattice.len())
            .map_err(VisuomotorError::MapFormat)?;
        file.stats.check().map_err(VisuomotorError::MapFormat)?;
        let n = file.joints;
        let theta = file.theta.concat();
        let a = file.a.concat();
        let mut net = Network::assemble(
            LatticeTopology::new(lattice),
            n,
            file.w,
            theta,
            a,
            file.params,
            file.whitening,
        )
        .map_err(|e| VisuomotorError::MapFormat(e.to_string()))?;
        crate::network::check_scale(file.image_scale)
            .map_err(|e| VisuomotorError::MapFormat(e.to_string()))?;
        net.image_scale = file.image_scale;
        net.stats = file.stats;
        net.adaptation = file.adaptation;
        Ok(net)
    }

    /// The network as JSON.
    pub fn to_json(&self) -> String {
        self.to_map_file().to_json()
    }

    /// A network from JSON written by [`Network::to_json`]. Non-finite numbers (written by other
    /// tools as `null`, or too large to be an `f64`) are rejected with the field that holds them.
    pub fn from_json(json: &str) -> Result<Self, VisuomotorError> {
        Self::from_map_file(MapFile::from_json(json)?)
    }
}

fn one() -> f64 {
    1.0
}

#[allow(clippy::trivially_copy_pass_by_ref, clippy::float_cmp)]
fn is_one(x: &f64) -> bool {
    *x == 1.0
}

/// serde_json's message, with what it most likely means: a truncated file, or a `null` where a
/// number belongs (another tool's NaN or infinity), named by its path.
fn describe_json_error(json: &str, e: &serde_json::Error) -> VisuomotorError {
    if e.classify() == serde_json::error::Category::Eof {
        return VisuomotorError::MapFormat(format!("the file ends early (truncated?): {e}"));
    }
    if let Ok(value) = serde_json::from_str::<serde_json::Value>(json)
        && let Some(path) = first_null(&value, String::new())
    {
        return VisuomotorError::MapFormat(format!(
            "{path} is null where a finite number belongs (a NaN or infinity written by \
             another tool?): {e}"
        ));
    }
    if e.to_string().starts_with("number out of range") {
        return VisuomotorError::MapFormat(format!(
            "{e} (a number beyond the range of f64: an infinity written as 1e999?)"
        ));
    }
    VisuomotorError::MapFormat(e.to_string())
}

/// The path (`w[3][1]`) of the first `null` in `value`, depth first.
fn first_null(value: &serde_json::Value, path: String) -> Option<String> {
    match value {
        serde_json::Value::Null => Some(path),
        serde_json::Value::Array(xs) => xs
            .iter()
            .enumerate()
            .find_map(|(i, x)| first_null(x, format!("{path}[{i}]"))),
        serde_json::Value::Object(m) => m.iter().find_map(|(k, x)| {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            first_null(x, p)
        }),
        _ => None,
    }
}
