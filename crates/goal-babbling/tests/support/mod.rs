//! The tests' world: the project's simulated arm and cameras (crate `simulated-world`), its
//! training targets from a seed's target stream.

#![allow(dead_code)]

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{PaperWorld, SimWorld, WorkSpace};

/// The paper's setup as a world: the 5-joint arm, the two cameras and the work space.
pub type Paper = SimWorld<kinematics::Arm, stereo_vision::StereoPair>;

/// The training targets' stream of `seed`: ChaCha8 of the seed on stream 1, the stream the
/// SOM's runs draw their targets from (the learner's own stream is the seed's stream 0).
pub fn training_stream(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    rng
}

/// `arm` seen by the paper's cameras, its training targets from the paper's work space on the
/// target stream of `seed`.
pub fn world_of(arm: kinematics::Arm, seed: u64) -> Paper {
    let PaperWorld {
        eyes, work_space, ..
    } = PaperWorld::new();
    SimWorld::new(arm, eyes, work_space, training_stream(seed))
}

/// The paper's setup, its training targets on the target stream of `seed`.
pub fn paper_world(seed: u64) -> Paper {
    world_of(kinematics::Arm::paper_five_joint(), seed)
}

/// `count` test targets of `work_space` from their own stream (ChaCha8 of `seed ^ 0x7e57`).
pub fn test_targets(work_space: &WorkSpace, seed: u64, count: usize) -> Vec<glam::DVec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7e57);
    (0..count).map(|_| work_space.sample(&mut rng)).collect()
}
