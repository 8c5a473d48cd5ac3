//! Two pinhole cameras that turn a 3-D point into the learner's 4-D
//! "retinal" input `u = (u1, v1, u2, v2)` (Martinetz, Ritter & Schulten,
//! section 2: "each target ... corresponds to a pair of two-dimensional
//! vectors, namely the locations of the images of the object on the two
//! camera retinas").
//!
//! Conventions: world `z` is up. A [`Camera`] has a position, a look-at
//! point and an up vector; its frame is `x_c` right, `y_c` up (the projection
//! of `up` onto the image plane), `z_c` forward along the optical axis. A
//! point `p` maps to `q = R (p - position)` and images at
//! `(u, v) = f (q.x / q.z, q.y / q.z)`. [`Camera::project`] never returns a
//! non-finite number: points behind the camera, on its focal plane, off its
//! retina or non-finite are typed [`ProjectionError`]s.
//!
//! ```
//! use stereo_vision::{Camera, DVec3, StereoPair};
//!
//! // Looking along +x with z up, the camera's right is -y.
//! let cam = Camera::look_at(DVec3::ZERO, DVec3::X, DVec3::Z, 1.0).unwrap();
//! let uv = cam.project(DVec3::new(2.0, -1.0, 0.5)).unwrap();
//! assert!((uv.x - 0.5).abs() < 1e-12 && (uv.y - 0.25).abs() < 1e-12);
//!
//! let pair = StereoPair::paper_default();
//! let u = pair.project(DVec3::new(0.525, 0.0, 0.1)).unwrap(); // work-space centre
//! assert!(u.iter().all(|c| c.abs() < 1e-9)); // both cameras look right at it
//! assert!(pair.sees_box(DVec3::new(0.35, -0.3, 0.0), DVec3::new(0.7, 0.3, 0.2), 5).is_ok());
//! ```
//!
//! What this crate deliberately does not know: the arm, its joints and the
//! work space (callers pass points and boxes); the learner (it only consumes
//! `u`). The cameras' parameters are used only to *simulate* what is seen;
//! the learner never reads them. Camera drift (claim C10) is expressed with
//! [`Camera::perturbed`]; noise with [`add_retina_noise`]; retinas of pixels, with
//! their noise, and a marker the arm's links can hide with [`Retina`] (the
//! caller passes the links). Lens distortion is not modelled.

mod camera;
mod error;
mod retina;
mod stereo;

pub use camera::{
    Camera, CameraDescription, FOCAL_PLANE_TOLERANCE, MAX_FOCAL_LENGTH, MIN_UP_AXIS_SINE,
};
pub use error::{ProjectionError, Side, StereoError, VisionError};
pub use glam::{DVec2, DVec3};
pub use retina::{Retina, hidden_from};
pub use stereo::{StereoDescription, StereoPair, add_retina_noise};
