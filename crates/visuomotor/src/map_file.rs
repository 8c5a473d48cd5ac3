//! Keeping a map: a trained network saved as JSON and loaded back, exactly to the bit.

use serde::{Deserialize, Serialize};
use som_lattice::Lattice;

use crate::VisuomotorError;
use crate::network::{Network, Stats};
use crate::params::LearningParams;
use crate::topology::LatticeTopology;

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
        let n = file.joints;
        for (field, rows, width) in [("theta", &file.theta, n), ("a", &file.a, 4 * n)] {
            if let Some(i) = rows.iter().position(|r| r.len() != width) {
                return Err(VisuomotorError::MapFormat(format!(
                    "{field}[{i}] has {} numbers, expected {width} for {n} joints",
                    rows[i].len()
                )));
            }
        }
        let theta = file.theta.concat();
        let a = file.a.concat();
        let mut net = Network::from_parts(
            LatticeTopology::new(lattice),
            n,
            file.w,
            theta,
            a,
            file.params,
        )
        .map_err(|e| VisuomotorError::MapFormat(e.to_string()))?;
        net.stats = file.stats;
        Ok(net)
    }

    /// The network as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(&self.to_map_file()).expect("a finite network serialises")
    }

    /// A network from JSON written by [`Network::to_json`]. Non-finite numbers (written by other
    /// tools as `null`, or too large to be an `f64`) are rejected with the field that holds them.
    pub fn from_json(json: &str) -> Result<Self, VisuomotorError> {
        let file: MapFile =
            serde_json::from_str(json).map_err(|e| VisuomotorError::MapFormat(e.to_string()))?;
        Self::from_map_file(file)
    }
}
