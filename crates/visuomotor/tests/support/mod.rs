//! The tests' world: a simulated body and eyes (crate `simulated-world`) shown chosen targets,
//! which remembers where the end effector truly was after every move since.

#![allow(dead_code)]

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Body, Eyes, SimWorld, WorkSpace, images_of_targets};
use visuomotor::{Init, LatticeTopology, LearningParams, Network, Skip, TrialRecord};
use world::{Corrections, Image, ReachTrace, Target, World, WorldError};

/// A simulated world that remembers the true positions of the moves since its last target.
pub struct Recorded<B, E> {
    pub sim: SimWorld<B, E>,
    pub positions: Vec<DVec3>,
}

impl<B: Body, E: Eyes> Recorded<B, E> {
    pub fn new(body: B, eyes: E, ws: WorkSpace) -> Self {
        Self {
            sim: SimWorld::new(body, eyes, ws, ChaCha8Rng::seed_from_u64(0)),
            positions: Vec::new(),
        }
    }

    /// Shows the point `x` as the target: its image (the moves forgotten).
    pub fn show(&mut self, x: DVec3) -> Option<Image> {
        self.positions.clear();
        self.sim.eyes().see(x)
    }
}

impl<B: Body, E: Eyes> World for Recorded<B, E> {
    type Error = std::convert::Infallible;
    fn joint_count(&self) -> usize {
        self.sim.joint_count()
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        self.sim.joint_limits()
    }
    fn image_scale(&self) -> f64 {
        self.sim.image_scale()
    }
    fn target(&mut self, which: Target) -> Result<Option<Image>, Self::Error> {
        self.positions.clear();
        self.sim.target(which)
    }
    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Self::Error> {
        let v = self.sim.move_to(posture)?;
        self.positions.push(self.sim.body().end_effector(posture));
        Ok(v)
    }
}

/// A fresh map on `lattice`: its `w` the images of targets drawn from `rng`, then
/// [`Network::random`].
pub fn network<E: Eyes>(
    eyes: &E,
    ws: &WorkSpace,
    postures: &kinematics::PostureSampler,
    lattice: som_lattice::Lattice,
    joints: usize,
    params: LearningParams,
    rng: &mut ChaCha8Rng,
) -> Network {
    let images = images_of_targets(eyes, ws, lattice.len(), rng).unwrap();
    let init = Init {
        images: &images,
        image_scale: eyes.image_scale(),
        postures,
    };
    Network::random(LatticeTopology::new(lattice), joints, params, init, rng).unwrap()
}

/// A learning trial for the target at `x`; its error after the fine move (metres; NaN when the
/// target was unseen).
pub fn learn<B: Body, E: Eyes>(
    net: &mut Network,
    world: &mut Recorded<B, E>,
    x: DVec3,
    rec: &mut TrialRecord,
) -> (Result<(), Skip>, f64) {
    let u = world.show(x);
    let outcome = net.learn(world, u, rec).unwrap();
    let fine = world.positions.get(1).or(world.positions.first());
    (outcome, fine.map_or(f64::NAN, |p| (x - *p).length()))
}

/// A reach for the target at `x` with `corrections`; `None` when the target is unseen.
pub fn reach<B: Body, E: Eyes>(
    net: &Network,
    world: &mut Recorded<B, E>,
    x: DVec3,
    corrections: &Corrections,
    out: &mut ReachTrace,
) -> Option<Result<(), WorldError>> {
    let u = world.show(x)?;
    Some(net.reach_corrected(world, &u, corrections, out))
}
