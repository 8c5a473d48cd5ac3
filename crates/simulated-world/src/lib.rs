//! The project's simulated world: an arm ([`kinematics::Arm`]) and a pair of cameras
//! ([`stereo_vision::StereoPair`]) that a learner drives through the images of [`world::World`]
//! alone, while this crate keeps the ground truth for measuring ([`world::GroundTruth`]).
//!
//! The simulator's own view is geometric: a [`Body`] takes a posture and puts its end effector
//! at a 3-D point, a pair of [`Eyes`] sees a point as a 4-D retinal image, and targets are drawn
//! from a [`WorkSpace`] box. [`SimWorld`] joins the three into a world: it shows training
//! targets from its own seeded stream and the test protocol's held-out targets from one fixed
//! stream, answers every posture with what the eyes see of the end effector, and remembers
//! where the target and the end effector truly were. A tool pickup or a camera drift is another
//! body or another pair of eyes from some trial on ([`SimWorld::set_body`],
//! [`SimWorld::set_eyes`]).
//!
//! ```
//! use rand::SeedableRng;
//! use simulated_world::{PaperWorld, SimWorld};
//! use world::{GroundTruth, Target, World};
//!
//! let PaperWorld { arm, eyes, work_space } = PaperWorld::new();
//! let mut sim = SimWorld::new(arm, eyes, work_space, rand_chacha::ChaCha8Rng::seed_from_u64(7));
//! let u = sim.target(Target::Training).unwrap().expect("the box is in view");
//! let v = sim.move_to(&[0.0, 0.6, -0.9, -0.6, -0.3]).unwrap().expect("the tip is in view");
//! let miss = sim.target_position().unwrap() - sim.effector_position().unwrap();
//! assert!(miss.length() > 0.0 && u != v);
//! ```
//!
//! No I/O, printing or clock; randomness only from the seeded streams it is given.

use glam::DVec3;
use world::Image;

mod sim;
mod work_space;

pub use sim::{
    HELD_OUT_SEED, HELD_OUT_STREAM, SimWorld, UnseenBox, held_out_targets, images_of_targets,
};
pub use work_space::{PaperWorld, WorkSpace, WorkSpaceError};

/// A simulated body: joint angles in, end-effector position out.
pub trait Body {
    /// The number of joints `n` (the length of every posture).
    fn joint_count(&self) -> usize;
    /// Where the end effector is when the joints are at `theta` (`theta.len() == joint_count()`).
    fn end_effector(&self, theta: &[f64]) -> DVec3;
    /// The `[lo, hi]` range of every joint, radians, if the body has limits.
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        None
    }
    /// The body's links at `theta` as a polyline, base to end effector (for eyes that model
    /// a marker the links can hide); none by default.
    fn links(&self, _theta: &[f64]) -> Vec<DVec3> {
        Vec::new()
    }
}

/// A simulated pair of eyes: a 3-D point in, the 4-D retinal image `(u1, v1, u2, v2)` out.
pub trait Eyes {
    /// The retinal image of `point`, or `None` when either eye cannot see it (behind a camera,
    /// off a retina). Must never return a non-finite number.
    fn see(&self, point: DVec3) -> Option<Image>;
    /// The image units per unit tangent of the view angle ([`world::World::image_scale`]).
    fn image_scale(&self) -> f64;
    /// Whether the eyes are ideal: an image is the point's exact projection, never hidden.
    /// Eyes that are not ([`Eyes::observe`], [`Eyes::hidden`]) get a noise stream from the
    /// world.
    fn is_ideal(&self) -> bool {
        true
    }
    /// What the eyes make of the exact image `u` (pixels, noise), drawing from `rng`; `u`
    /// itself by default.
    fn observe(&self, u: Image, _rng: &mut dyn rand::Rng) -> Image {
        u
    }
    /// Whether the links `chain` hide the end effector at `point` from either eye; never by
    /// default.
    fn hidden(&self, _point: DVec3, _chain: &[DVec3]) -> bool {
        false
    }
}

impl Body for kinematics::Arm {
    fn joint_count(&self) -> usize {
        kinematics::Arm::joint_count(self)
    }
    fn end_effector(&self, theta: &[f64]) -> DVec3 {
        kinematics::Arm::end_effector(self, theta)
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        kinematics::Arm::joint_limits(self)
    }
    fn links(&self, theta: &[f64]) -> Vec<DVec3> {
        self.joint_positions(theta)
    }
}

impl Eyes for stereo_vision::StereoPair {
    fn see(&self, point: DVec3) -> Option<Image> {
        self.project(point).ok()
    }
    /// The mean of the two cameras' focal lengths (retina coordinates are the focal length
    /// times the tangents of the view angles).
    fn image_scale(&self) -> f64 {
        0.5 * (self.left.focal_length() + self.right.focal_length())
    }
    fn is_ideal(&self) -> bool {
        self.retina.is_none()
    }
    fn observe(&self, u: Image, rng: &mut dyn rand::Rng) -> Image {
        stereo_vision::StereoPair::observe(self, u, rng)
    }
    fn hidden(&self, point: DVec3, chain: &[DVec3]) -> bool {
        stereo_vision::StereoPair::hidden(self, point, chain)
    }
}

impl<T: Body + ?Sized> Body for &T {
    fn joint_count(&self) -> usize {
        (**self).joint_count()
    }
    fn end_effector(&self, theta: &[f64]) -> DVec3 {
        (**self).end_effector(theta)
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        (**self).joint_limits()
    }
    fn links(&self, theta: &[f64]) -> Vec<DVec3> {
        (**self).links(theta)
    }
}

impl<T: Eyes + ?Sized> Eyes for &T {
    fn see(&self, point: DVec3) -> Option<Image> {
        (**self).see(point)
    }
    fn image_scale(&self) -> f64 {
        (**self).image_scale()
    }
    fn is_ideal(&self) -> bool {
        (**self).is_ideal()
    }
    fn observe(&self, u: Image, rng: &mut dyn rand::Rng) -> Image {
        (**self).observe(u, rng)
    }
    fn hidden(&self, point: DVec3, chain: &[DVec3]) -> bool {
        (**self).hidden(point, chain)
    }
}
