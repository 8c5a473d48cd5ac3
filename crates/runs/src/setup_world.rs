//! A config's simulated world as a run drives it: [`SetupWorld`], the arm and cameras of the
//! setup at every trial (the tool picked up at its trial, the drift over its trials, a joint's
//! zero shifted at its trial), training targets from the run's stream.

use glam::DVec3;
use kinematics::Arm;
use rand::Rng;
use simulated_world::SimWorld;
use stereo_vision::StereoPair;
use world::{GroundTruth, Image, Target, World};

use crate::config::Setup;

/// The simulated world of a setup: its arm and cameras as they are at the trial under way.
pub type Sim<R> = SimWorld<Arm, StereoPair, R>;

impl Setup {
    /// The world as it is when trial `t` runs (the arm and cameras of [`Setup::arm_at`] and
    /// [`Setup::eyes_at`]), its training targets drawn from `training`, the noise of cameras
    /// with retinas of pixels keyed by `seed` (the run's).
    pub fn world_at<R: Rng>(&self, t: u64, training: R, seed: u64) -> Sim<R> {
        SimWorld::new(
            self.arm_at(t),
            self.eyes_at(t),
            self.config.work_space,
            training,
        )
        .with_noise_seed(seed)
    }
}

/// A setup's world that follows the config's changes: the `t`-th training target it shows
/// begins trial `t`, and the arm and cameras are those of trial `t` from then on.
#[derive(Clone, Debug)]
pub struct SetupWorld<'s, R> {
    setup: &'s Setup,
    sim: Sim<R>,
    next: u64,
}

impl<'s, R: Rng> SetupWorld<'s, R> {
    /// The world before trial 0 of the run of `seed`, its training targets drawn from
    /// `training`.
    pub fn new(setup: &'s Setup, training: R, seed: u64) -> Self {
        Self {
            setup,
            sim: setup.world_at(0, training, seed),
            next: 0,
        }
    }

    /// The trials begun (training targets shown) so far.
    pub fn trials(&self) -> u64 {
        self.next
    }

    /// The simulated world as it is now.
    pub fn sim(&self) -> &Sim<R> {
        &self.sim
    }
}

impl<R: Rng> World for SetupWorld<'_, R> {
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

    #[inline]
    fn target(&mut self, which: Target) -> Result<Option<Image>, Self::Error> {
        if which == Target::Training {
            let t = self.next;
            if self.setup.world_changes_at(t) {
                self.sim.set_body(self.setup.arm_at(t));
                self.sim.set_eyes(self.setup.eyes_at(t));
            }
            self.next += 1;
        }
        self.sim.target(which)
    }

    #[inline]
    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Self::Error> {
        self.sim.move_to(posture)
    }
}

impl<R> GroundTruth for SetupWorld<'_, R> {
    fn target_position(&self) -> Option<DVec3> {
        self.sim.target_position()
    }
    fn effector_position(&self) -> Option<DVec3> {
        self.sim.effector_position()
    }
}
