//! The project's setup of the paper's experiment in one value, for examples, tests and a first
//! experiment: the values of `configs/redundant-5dof.toml` (the `experiments` crate checks that
//! the two agree).

use rand::Rng;

use world::{PaperWorld, WorkSpace};

use crate::{Init, LatticeTopology, LearningParams, Network, VisuomotorError};

/// The world of the paper's experiment ([`PaperWorld`]: the 5-joint arm, the camera pair, the
/// work space) with the map's initial postures and its 7 x 12 x 4 lattice, as this project chose
/// them where the paper is silent.
#[derive(Clone, Debug)]
pub struct PaperSetup {
    /// [`kinematics::Arm::paper_five_joint`].
    pub arm: kinematics::Arm,
    /// [`stereo_vision::StereoPair::paper_default`].
    pub eyes: stereo_vision::StereoPair,
    /// [`WorkSpace::paper_default`].
    pub work_space: WorkSpace,
    /// [`LearningParams::paper_postures`].
    pub postures: kinematics::PostureSampler,
    /// The paper's 7 x 12 x 4 lattice of 336 neurons.
    pub lattice: som_lattice::Lattice,
}

impl Default for PaperSetup {
    fn default() -> Self {
        Self::new()
    }
}

impl PaperSetup {
    /// The setup.
    pub fn new() -> Self {
        let PaperWorld {
            arm,
            eyes,
            work_space,
        } = PaperWorld::new();
        Self {
            arm,
            eyes,
            work_space,
            postures: LearningParams::paper_postures(),
            lattice: som_lattice::Lattice::new(&[7, 12, 4]).expect("a valid lattice"),
        }
    }

    /// A fresh map for this setup learning with `params` ([`Network::random`]).
    ///
    /// # Errors
    /// As [`Network::random`]: invalid `params`, or a work space the eyes cannot see.
    pub fn network<R: Rng + ?Sized>(
        &self,
        params: LearningParams,
        rng: &mut R,
    ) -> Result<Network, VisuomotorError> {
        let init = Init {
            eyes: &self.eyes,
            work_space: &self.work_space,
            postures: &self.postures,
        };
        Network::random(
            LatticeTopology::new(self.lattice.clone()),
            self.arm.joint_count(),
            params,
            init,
            rng,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn a_fresh_map_fits_the_setup() {
        let setup = PaperSetup::new();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let net = setup
            .network(LearningParams::paper_default(), &mut rng)
            .unwrap();
        assert_eq!((net.node_count(), net.joints()), (336, 5));
        // Every neuron's w is an image of the work space, every posture convex.
        for r in 0..net.node_count() {
            assert!(net.w(r).iter().all(|x| x.abs() <= 0.6));
            assert!(kinematics::is_convex(net.theta(r)));
        }
    }
}
