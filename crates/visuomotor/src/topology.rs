//! The map's topology, behind a small trait so another neighbourhood structure can be plugged in.

use som_lattice::{Lattice, NeighbourhoodScratch};

/// The neighbourhood structure of the neurons: how many there are and how strongly the winner's
/// learning step is shared with each (`h_rs`, 1 at the winner).
pub trait Topology {
    /// The number of neurons.
    fn node_count(&self) -> usize;
    /// Writes `h_rs` for every neuron `r` into `out` (`out.len() == node_count()`), winner `s`.
    fn neighbourhood(&mut self, winner: usize, sigma: f64, out: &mut [f64]);
    /// Every unordered pair of adjacent neurons, for the lattice-smoothness measure (`docs/method.md`, *Measures*).
    fn adjacent_pairs(&self) -> Vec<(usize, usize)>;
    /// The lattice, if `neighbourhood` is [`Lattice::neighbourhood_into`] on it: then a trial
    /// computes `h` only in the box of neurons its update can change (`None`: every `h`).
    fn lattice(&self) -> Option<&Lattice> {
        None
    }
}

/// The paper's topology: a regular lattice with a Gaussian neighbourhood, factorised per axis.
#[derive(Clone, Debug)]
pub struct LatticeTopology {
    lattice: Lattice,
    scratch: NeighbourhoodScratch,
}

impl LatticeTopology {
    /// Wraps a lattice.
    pub fn new(lattice: Lattice) -> Self {
        let scratch = NeighbourhoodScratch::new(&lattice);
        Self { lattice, scratch }
    }

    /// The lattice.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
}

impl Topology for LatticeTopology {
    fn node_count(&self) -> usize {
        self.lattice.len()
    }
    fn neighbourhood(&mut self, winner: usize, sigma: f64, out: &mut [f64]) {
        self.lattice
            .neighbourhood_into(winner, sigma, &mut self.scratch, out);
    }
    fn adjacent_pairs(&self) -> Vec<(usize, usize)> {
        self.lattice.neighbour_pairs().collect()
    }
    fn lattice(&self) -> Option<&Lattice> {
        Some(&self.lattice)
    }
}
