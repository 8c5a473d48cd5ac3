//! Error types: bad camera parameters ([`VisionError`]), points a camera cannot
//! image ([`ProjectionError`]) and which camera of a pair failed ([`StereoError`]).

use std::fmt;

/// Which camera of a [`StereoPair`](crate::StereoPair).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The left camera (image coordinates `u1, v1`).
    Left,
    /// The right camera (image coordinates `u2, v2`).
    Right,
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Side::Left => "left",
            Side::Right => "right",
        })
    }
}

/// Invalid camera parameters. Every message names the offending field and the
/// expected form, e.g. `focal_length must be finite and > 0, got 0`.
#[derive(Debug, thiserror::Error)]
pub enum VisionError {
    /// A scalar parameter is out of its admissible range (or not finite).
    #[error("{field} must be {expected}, got {got}")]
    InvalidScalar {
        /// The parameter's name, e.g. `"focal_length"`.
        field: &'static str,
        /// The admissible form, e.g. `"finite and > 0"`.
        expected: &'static str,
        /// The value that was given.
        got: f64,
    },
    /// A vector parameter is not finite, or zero where a direction is needed.
    #[error("{field} must be {expected}, got {got:?}")]
    InvalidVector {
        /// The parameter's name, e.g. `"position"`.
        field: &'static str,
        /// The admissible form, e.g. `"finite"`.
        expected: &'static str,
        /// The value that was given.
        got: [f64; 3],
    },
    /// `look_at` coincides with `position` (or their difference overflows), so
    /// there is no optical axis.
    #[error(
        "look_at must differ from position by a finite, nonzero offset, \
         got position {position:?}, look_at {look_at:?}"
    )]
    DegenerateAxis {
        /// The camera position given.
        position: [f64; 3],
        /// The look-at point given.
        look_at: [f64; 3],
    },
    /// `up` is zero or (nearly) parallel to the optical axis, so the image's
    /// horizontal direction is undefined.
    #[error(
        "up must be nonzero and not parallel to the optical axis (look_at - position), \
         got up {up:?}, axis {axis:?} (sine of their angle must be >= {min_sine})"
    )]
    UpParallelToAxis {
        /// The up vector given.
        up: [f64; 3],
        /// The optical axis direction, `look_at - position`.
        axis: [f64; 3],
        /// The smallest admissible sine of the angle between `up` and the axis.
        min_sine: f64,
    },
    /// One camera of a stereo description is invalid.
    #[error("{side} camera: {source}")]
    Camera {
        /// Which camera.
        side: Side,
        /// What is wrong with it.
        #[source]
        source: Box<VisionError>,
    },
    /// The retinas' pixels, noise or marker cannot be used.
    #[error("{message}")]
    Retina {
        /// The field at fault, from the config's top (`cameras.retina.noise_px`).
        field: String,
        /// What is wrong and what is accepted.
        message: String,
    },
}

/// Why a camera cannot image a point. Never carries a non-finite number.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ProjectionError {
    /// The point has a NaN or infinite coordinate, or its offset from the
    /// camera overflows `f64`.
    #[error("point is not finite (or its offset from the camera overflows f64)")]
    NonFinitePoint,
    /// The point lies behind the camera (`depth < 0` along the optical axis).
    #[error("point is behind the camera (depth {depth})")]
    BehindCamera {
        /// Signed distance along the optical axis (negative).
        depth: f64,
    },
    /// The point lies (numerically) on the focal plane, the plane through the
    /// camera centre perpendicular to the axis, where the image is at infinity.
    #[error("point lies on the camera's focal plane (depth {depth})")]
    OnFocalPlane {
        /// Signed distance along the optical axis (tiny).
        depth: f64,
    },
    /// The image falls outside the camera's retina.
    #[error("image ({u}, {v}) falls outside the retina")]
    OutsideRetina {
        /// Horizontal image coordinate.
        u: f64,
        /// Vertical image coordinate.
        v: f64,
    },
}

/// A stereo projection failed: which camera and why, or the noise level was bad.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum StereoError {
    /// The left camera cannot image the point.
    #[error("left camera: {0}")]
    Left(ProjectionError),
    /// The right camera cannot image the point.
    #[error("right camera: {0}")]
    Right(ProjectionError),
    /// The retinal noise level given to
    /// [`StereoPair::project_noisy`](crate::StereoPair::project_noisy) is
    /// negative or not finite.
    #[error("sigma must be finite and >= 0, got {sigma}")]
    InvalidSigma {
        /// The value that was given.
        sigma: f64,
    },
}

impl StereoError {
    /// The failing camera, if the error is a projection failure.
    pub fn side(&self) -> Option<Side> {
        match self {
            StereoError::Left(_) => Some(Side::Left),
            StereoError::Right(_) => Some(Side::Right),
            StereoError::InvalidSigma { .. } => None,
        }
    }

    /// The underlying projection failure, if any.
    pub fn projection_error(&self) -> Option<ProjectionError> {
        match *self {
            StereoError::Left(e) | StereoError::Right(e) => Some(e),
            StereoError::InvalidSigma { .. } => None,
        }
    }
}
