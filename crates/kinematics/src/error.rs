//! The crate's single error type.

use glam::DVec3;

/// Everything that can go wrong in this crate. Every variant about bad input names the field and
/// the form it was expected to have.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// A field holds a value outside its allowed range (NaN, infinite, non-positive, ...).
    #[error("{field} must be {expected}, got {got}")]
    InvalidValue {
        /// The field, with its index where it is one of many, e.g. `link_lengths[2]`.
        field: String,
        /// The allowed form, e.g. `finite and > 0`.
        expected: &'static str,
        /// The offending value, as text.
        got: String,
    },
    /// A list has the wrong number of entries.
    #[error("{field} must have {expected} entries, got {got}")]
    WrongLength {
        /// The list, e.g. `joint_limits` or `start`.
        field: String,
        /// The required number of entries, as text (e.g. `5` or `at least 1`).
        expected: String,
        /// The number of entries it had.
        got: usize,
    },
    /// The reference solver ran out of iterations (or stalled) before the residual fell below
    /// the tolerance, e.g. because the target is out of reach.
    #[error(
        "reference solver did not converge: residual {residual:.4e} m after {iterations} iterations (tolerance {tolerance:.1e} m)"
    )]
    DidNotConverge {
        /// Iterations spent.
        iterations: usize,
        /// The distance from the end effector to the target when it gave up, in metres.
        residual: f64,
        /// The tolerance it was asked for, in metres.
        tolerance: f64,
    },
    /// A point that no posture puts the end effector at, for certain: it lies outside the arm's
    /// proven reach ([`crate::Arm::certainly_unreachable`]).
    #[error(
        "the point {point:.4} is out of the arm's reach: it is {distance:.4} m from {centre:.4}, and every posture puts the end effector between {r_min:.4} and {r_max:.4} m from there",
        distance = point.distance(*centre)
    )]
    Unreachable {
        /// The point asked for, metres.
        point: DVec3,
        /// The centre of the proven bound it lies outside: a chain's reach sphere
        /// ([`crate::Arm::reachable_sphere`]) or the shoulder ([`crate::Arm::reachable_shell`]).
        centre: DVec3,
        /// The least distance from `centre` that a posture can put the end effector at, metres.
        r_min: f64,
        /// The greatest, metres.
        r_max: f64,
    },
    /// No posture within the joint limits was found that puts the end effector at a point:
    /// the reference solver converged from none of its starts ([`crate::Arm::posture_at`]).
    #[error(
        "no posture within the joint limits was found that puts the end effector within {tolerance:.1e} m of the point {point:.4}: the reference solver from {starts} deterministic starts ended {closest:.4} m away at best"
    )]
    NoPosture {
        /// The point asked for, metres.
        point: DVec3,
        /// The tolerance asked for, metres.
        tolerance: f64,
        /// The smallest distance to the point at which an attempt ended, metres.
        closest: f64,
        /// The number of starts tried.
        starts: usize,
    },
    /// One target of a tracked path could not be reached.
    #[error("path target {index} failed: {source}")]
    PathTarget {
        /// Index of the failing target in the path.
        index: usize,
        /// Why it failed.
        #[source]
        source: Box<KinematicsError>,
    },
    /// A URDF text could not be parsed (malformed XML, a missing required element).
    #[error("the URDF could not be read: {message}")]
    Urdf {
        /// The parser's message.
        message: String,
    },
    /// A link named to [`crate::urdf::chain_from_urdf`] is not in the URDF.
    #[error("{role} `{link}` is not a link of the URDF; its links are: {known}")]
    UnknownLink {
        /// Which argument: `base_link` or `tip_link`.
        role: &'static str,
        /// The name given.
        link: String,
        /// The URDF's link names, comma-separated.
        known: String,
    },
    /// The tip link is not below the base link in the URDF's tree.
    #[error(
        "tip_link `{tip_link}` is not below base_link `{base_link}` in the URDF's tree (walking up from the tip never meets the base)"
    )]
    NotBelow {
        /// The base link given.
        base_link: String,
        /// The tip link given.
        tip_link: String,
    },
    /// A URDF joint between the base and the tip cannot become a chain joint.
    #[error("URDF joint `{joint}` {problem}")]
    UrdfJoint {
        /// The joint's name in the URDF.
        joint: String,
        /// What is wrong with it, and what to do.
        problem: String,
    },
}

impl KinematicsError {
    pub(crate) fn invalid(
        field: impl Into<String>,
        expected: &'static str,
        got: impl std::fmt::Display,
    ) -> Self {
        KinematicsError::InvalidValue {
            field: field.into(),
            expected,
            got: got.to_string(),
        }
    }

    pub(crate) fn wrong_length(
        field: impl Into<String>,
        expected: impl std::fmt::Display,
        got: usize,
    ) -> Self {
        KinematicsError::WrongLength {
            field: field.into(),
            expected: expected.to_string(),
            got,
        }
    }
}
