//! A simulated serial robot arm of revolute joints, described by data: the "world" side of
//! Martinetz, Ritter & Schulten, *Learning of Visuomotor-Coordination of a Robot Arm with
//! Redundant Degrees of Freedom*.
//!
//! An [`Arm`] is of one of two kinds ([`ArmDescription`]):
//! - the paper's **yaw-pitch arm** ([`YawPitchDescription`]): the paper's arm has five joints,
//!   two of them redundant for a position-only task; we read it as one yaw joint at the base
//!   and four pitch joints in the arm's vertical plane ([`Arm::paper_five_joint`]). Its
//!   predecessors used a three-joint arm ([`Arm::three_joint`]).
//! - a general **chain** of revolute joints with arbitrary axes and origins
//!   ([`ChainDescription`]), written by hand or read from a URDF ([`urdf::chain_from_urdf`]).
//!
//! This crate gives the end effector's position for given joint angles (what the cameras will
//! look at), the analytic Jacobian, the points the arm can reach (to place a work space inside it: a
//! proven bound, [`Arm::reachable_sphere`] and [`Arm::certainly_unreachable`], and a sampled check
//! that honours the limits, [`Arm::box_reachable`]), a posture that puts the end effector at a
//! given point ([`Arm::posture_at`], e.g. a home posture over the work space), the
//! paper's tool pickup ([`Arm::with_tool`]), a joint's zero shifted
//! ([`Arm::with_joint_offset`]), random initial postures ([`PostureSampler`]: the paper's
//! *convex* ones, [`ConvexPostures`] and [`is_convex`], or ones around a home posture,
//! [`HomePostures`]) and, kept apart in [`mod@reference`], a damped-least-squares solver to
//! compare the learner against.
//!
//! # Conventions of the yaw-pitch arm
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
//! # Conventions of a chain
//! - URDF's: each joint has an `origin` [`Frame`] relative to the previous joint's frame
//!   (rotated by that joint's angle) or, for joint 0, to the `base` frame in the world (z up);
//!   `rpy` is fixed-axis roll-pitch-yaw, `R = Rz(yaw) Ry(pitch) Rx(roll)`. Joint `i` turns by
//!   `theta[i]` counter-clockwise about its unit `axis` (in its own frame, after the origin).
//!   The end effector is the `tip` frame's origin, relative to the last joint's frame.
//! - Every joint has limits; the shoulder is joint 0's origin, [`Arm::base_height`] its z,
//!   [`Arm::link_lengths`] the (posture-independent) distances from joint to joint and to the
//!   tip, [`Arm::reachable_sphere`] a proven bound on where the tip can be, about a point on the first
//!   moving joint's axis, and [`Arm::box_reachable`] a sampled check that honours the limits.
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
//! assert!(arm.is_reachable(target));
//! let start = [0.0, 0.8, -0.6, -0.6, -0.6];
//! assert!(is_convex(&start));
//! let theta = reference::solve(&arm, &start, target, &Default::default()).unwrap();
//! assert!(arm.end_effector(&theta).distance(target) < 1e-6);
//! ```
//!
//! # Example: a chain from URDF
//! ```
//! use kinematics::{Arm, DVec3, urdf::chain_from_urdf};
//!
//! let urdf = r#"<robot name="two">
//!   <link name="base"/><link name="upper"/><link name="lower"/><link name="hand"/>
//!   <joint name="yaw" type="revolute">
//!     <parent link="base"/><child link="upper"/>
//!     <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
//!     <limit lower="-3" upper="3" effort="1" velocity="1"/>
//!   </joint>
//!   <joint name="pitch" type="revolute">
//!     <parent link="upper"/><child link="lower"/>
//!     <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
//!     <limit lower="-1.5" upper="1.5" effort="1" velocity="1"/>
//!   </joint>
//!   <joint name="wrist" type="fixed">
//!     <parent link="lower"/><child link="hand"/><origin xyz="0 0 0.4"/>
//!   </joint>
//! </robot>"#;
//! let arm = Arm::new(chain_from_urdf(urdf, "base", "hand").unwrap()).unwrap();
//! assert_eq!(arm.joint_count(), 2);
//! // Upright: 0.3 + 0.2 + 0.4 above the base.
//! assert!((arm.end_effector(&[0.0, 0.0]) - DVec3::new(0.0, 0.0, 0.9)).length() < 1e-12);
//! // Pitched a quarter turn about +y: the last 0.4 m point along +x.
//! let p = arm.end_effector(&[0.0, std::f64::consts::FRAC_PI_2]);
//! assert!((p - DVec3::new(0.4, 0.0, 0.5)).length() < 1e-12);
//! ```
//!
//! The repository ships `configs/robots/ur5.urdf` (`base_link` to `tool0`) and
//! `configs/robots/panda.urdf` (`panda_link0` to `panda_link8` or `panda_hand_tcp`).
//!
//! # What this crate does not know
//! Cameras, images, the work space, the learning network and its rules: those belong to other
//! crates. It models positions only (no orientation, dynamics, collisions or self-collision).
//! A yaw-pitch arm's joint limits are optional and only [`Arm::within_limits`] and the
//! reference solver look at them ([`Arm::is_reachable`] and [`Arm::box_reachable`] ignore them); a
//! chain's are required and its reachability checks honour them. It reads no files (URDF comes in as
//! text), and prints and times nothing.

mod arm;
mod chain;
mod error;
mod posture;
mod reachable;
pub mod reference;
mod starts;
pub mod urdf;
mod yaw_pitch;

pub use arm::{Arm, ArmDescription, YawPitchDescription, is_convex};
pub use chain::{ChainDescription, Frame, JointDescription};
pub use error::KinematicsError;
pub use glam::DVec3;
pub use posture::{ConvexPostures, HomePostures, PostureSampler};
pub use reachable::ReachableSphere;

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
