//! The paper's map in one value, for examples, tests and a first experiment: its 7 x 12 x 4
//! lattice and the initial postures of `configs/redundant-5dof.toml` (the `experiments` crate
//! checks that the two agree).

use rand::Rng;
use world::World;

use crate::{InitError, LatticeTopology, LearningParams, Network};

/// The map of the paper's experiment as this project chose it where the paper is silent: the
/// 7 x 12 x 4 lattice of 336 neurons and convex initial postures
/// ([`LearningParams::paper_postures`]).
#[derive(Clone, Debug)]
pub struct PaperMap {
    /// [`LearningParams::paper_postures`].
    pub postures: kinematics::PostureSampler,
    /// The paper's 7 x 12 x 4 lattice of 336 neurons.
    pub lattice: som_lattice::Lattice,
}

impl Default for PaperMap {
    fn default() -> Self {
        Self::new()
    }
}

impl PaperMap {
    /// The map's lattice and postures.
    pub fn new() -> Self {
        Self {
            postures: LearningParams::paper_postures(),
            lattice: som_lattice::Lattice::new(&[7, 12, 4]).expect("a valid lattice"),
        }
    }

    /// A fresh map learning with `params` in `world`, its `w` the images of the first targets
    /// the world shows ([`Network::from_world`]).
    ///
    /// # Errors
    /// As [`Network::from_world`].
    pub fn network<W: World + ?Sized, R: Rng + ?Sized>(
        &self,
        params: LearningParams,
        world: &mut W,
        rng: &mut R,
    ) -> Result<Network, InitError> {
        Network::from_world(
            LatticeTopology::new(self.lattice.clone()),
            params,
            &self.postures,
            world,
            rng,
        )
    }
}
