//! A simulated serial robot arm of revolute joints, described by data: the "world" side of
//! Martinetz, Ritter & Schulten, *Learning of Visuomotor-Coordination of a Robot Arm with
//! Redundant Degrees of Freedom*.
//!
//! The paper's arm has five joints, two of them redundant for a position-only task; we read it
//! as one yaw joint at the base and four pitch joints in the arm's vertical plane
//! ([`Arm::paper_five_joint`]). Its predecessors used a three-joint arm ([`Arm::three_joint`]).
//! This crate gives the end effector's position for given joint angles (what the cameras will
//! look at), the analytic Jacobian, the reach of the arm (to place a work space inside it), the
//! paper's tool pickup ([`Arm::with_tool`]), random *convex* initial postures
//! ([`PostureSampler`], [`is_convex`]) and, kept apart in [`mod@reference`], a damped-least-squares
//! solver to compare the learner against.
//!
//! # Conventions
//! - `n >= 2` joints. Joint 0 is a yaw about the world z axis (z up): `theta[0] = 0` puts the
//!   arm's plane along +x, positive turns toward +y. Joints `1..n` pitch about horizontal axes
//!   perpendicular to that plane.
//! - The base is at the origin; the shoulder (joint 1) at `(0, 0, base_height)`.
//! - Link `k` (`k = 0..n-1`, `n - 1` links) follows joint `k + 1`. `theta[1]` is link 0's
//!   elevation above the horizontal; `theta[k]` for `k >= 2` is link `k - 1`'s bend against link
//!   `k - 2`; positive is up (counter-clockwise with +x right, +z up). Link `k`'s absolute
//!   elevation is `phi_k = theta[1] + ... + theta[k + 1]`.
//! - In the plane `r = sum l_k cos phi_k`, `z = base_height + sum l_k sin phi_k`; in the world
//!   `x = r cos theta[0]`, `y = r sin theta[0]`. Angles in radians, lengths in metres.
//!
//! # Example
//! ```
//! use kinematics::{Arm, DVec3, is_convex, reference};
//!
//! let arm = Arm::paper_five_joint();
//! assert_eq!(arm.joint_count(), 5);
//! // Stretched out horizontally along +x.
//! let p = arm.end_effector(&[0.0; 5]);
//! assert!((p - DVec3::new(0.90, 0.0, 0.30)).length() < 1e-12);
//!
//! // Reach a point in front of the arm with the model-based reference.
//! let target = DVec3::new(0.45, 0.10, 0.10);
//! assert!(arm.can_reach(target));
//! let start = [0.0, 0.8, -0.6, -0.6, -0.6];
//! assert!(is_convex(&start));
//! let theta = reference::solve(&arm, &start, target, &Default::default()).unwrap();
//! assert!(arm.end_effector(&theta).distance(target) < 1e-6);
//! ```
//!
//! # What this crate does not know
//! Cameras, images, the work space, the learning network and its rules: those belong to other
//! crates. It models positions only (no orientation, dynamics, collisions or self-collision);
//! joint limits are optional and only [`Arm::within_limits`] and the reference solver look at
//! them ([`Arm::can_reach`] and [`Arm::box_in_reach`] ignore them). It prints, reads and times
//! nothing.

mod arm;
mod chain;
mod error;
mod posture;
pub mod reference;
pub mod urdf;

pub use arm::{Arm, ArmDescription, YawPitchDescription, is_convex};
pub use chain::{ChainDescription, Frame, JointDescription};
pub use error::KinematicsError;
pub use glam::DVec3;
pub use posture::{ConvexPostures, HomePostures, PostureSampler};

/// Deserializes a field that is there as `Some`, for the raw forms whose fields are all
/// optional: unlike `Option`'s own impl it asks no `deserialize_option` of the format, which
/// some (serde's value deserializers) do not offer.
fn present<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    T::deserialize(d).map(Some)
}
