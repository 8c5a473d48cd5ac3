//! One pinhole camera: pose, focal length, optional finite retina.

use glam::{DQuat, DVec2, DVec3};
use serde::{Deserialize, Serialize};

use crate::error::{ProjectionError, VisionError};

/// Largest admissible focal length. The focal-plane test bounds
/// `|q.x / q.z|` below about `1e9`, so with `f <= 1e100` an image coordinate
/// can never overflow to infinity.
pub const MAX_FOCAL_LENGTH: f64 = 1e100;

/// Smallest admissible sine of the angle between `up` and the optical axis.
/// Below it the camera's `right` direction would be numerically meaningless.
pub const MIN_UP_AXIS_SINE: f64 = 1e-6;

/// Relative tolerance of the focal-plane test: a point with
/// `|depth| < FOCAL_PLANE_TOLERANCE * (1 + |p - position|)` is
/// [`ProjectionError::OnFocalPlane`].
pub const FOCAL_PLANE_TOLERANCE: f64 = 1e-9;

/// Serializable parameters of a [`Camera`] (as found in a config file).
///
/// Lengths are in world units; `focal_length` and `retina_half_size` are in
/// retina units (an image coordinate is `focal_length * tan(angle off axis)`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDescription {
    /// Camera centre (world frame).
    pub position: [f64; 3],
    /// A point on the optical axis, in front of the camera.
    pub look_at: [f64; 3],
    /// Any vector not parallel to the axis; the image's `v` direction is its
    /// projection onto the image plane.
    pub up: [f64; 3],
    /// Distance from centre to image plane, in retina units; finite and > 0.
    pub focal_length: f64,
    /// Half width and half height of the retina, in retina units; `None`
    /// means an unbounded image plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retina_half_size: Option<[f64; 2]>,
}

/// A validated pinhole camera.
///
/// Camera frame: `x_c` = [`right`](Camera::right), `y_c` = [`up`](Camera::up)
/// (the projection of the given `up` onto the image plane), `z_c` =
/// [`forward`](Camera::forward) along the optical axis. (This frame is
/// left-handed: `right × up = -forward`.) A point `p` maps to
/// `q = R (p - position)` and images at `(u, v) = f (q.x / q.z, q.y / q.z)`.
///
/// The camera keeps the `look_at` and `up` it was built from, so
/// [`description`](Camera::description) round-trips exactly through
/// [`new`](Camera::new).
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    position: DVec3,
    look_at: DVec3,
    up_hint: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    focal_length: f64,
    retina_half_size: Option<[f64; 2]>,
}

/// `v / |v|` computed without overflow or underflow; `None` for a zero or
/// non-finite `v`.
fn robust_normalize(v: DVec3) -> Option<DVec3> {
    let m = v.abs().max_element();
    if !(m.is_finite() && m > 0.0) {
        return None;
    }
    let w = v / m; // max |component| is 1, so the length cannot overflow
    Some(w / w.length())
}

/// `|v|` without spurious overflow of the squared length; `v` must be finite.
fn robust_length(v: DVec3) -> f64 {
    let l2 = v.length_squared();
    if l2.is_finite() {
        return l2.sqrt();
    }
    let m = v.abs().max_element();
    m * (v / m).length()
}

fn check_vector(field: &'static str, v: DVec3) -> Result<(), VisionError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(VisionError::InvalidVector {
            field,
            expected: "finite",
            got: v.to_array(),
        })
    }
}

fn check_positive(field: &'static str, x: f64) -> Result<(), VisionError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(VisionError::InvalidScalar {
            field,
            expected: "finite and > 0",
            got: x,
        })
    }
}

fn check_retina(half_width: f64, half_height: f64) -> Result<[f64; 2], VisionError> {
    check_positive("retina_half_size[0] (half width)", half_width)?;
    check_positive("retina_half_size[1] (half height)", half_height)?;
    Ok([half_width, half_height])
}

impl Camera {
    /// Builds a camera from its description, checking every field: all
    /// finite; `focal_length` in `(0, MAX_FOCAL_LENGTH]`; `look_at != position`;
    /// `up` nonzero and not parallel to the axis; retina half sizes `> 0`.
    pub fn new(desc: &CameraDescription) -> Result<Camera, VisionError> {
        let retina = desc
            .retina_half_size
            .map(|[w, h]| check_retina(w, h))
            .transpose()?;
        Self::build(
            DVec3::from_array(desc.position),
            DVec3::from_array(desc.look_at),
            DVec3::from_array(desc.up),
            desc.focal_length,
            retina,
        )
    }

    /// A camera at `position` looking at `look_at`, with an unbounded retina.
    pub fn look_at(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        focal_length: f64,
    ) -> Result<Camera, VisionError> {
        Self::build(position, look_at, up, focal_length, None)
    }

    /// The same camera with a finite retina `[-half_width, half_width] ×
    /// [-half_height, half_height]` (both finite and > 0); images outside it
    /// are [`ProjectionError::OutsideRetina`]. The boundary counts as inside.
    pub fn with_retina(self, half_width: f64, half_height: f64) -> Result<Camera, VisionError> {
        let retina = check_retina(half_width, half_height)?;
        Ok(Camera {
            retina_half_size: Some(retina),
            ..self
        })
    }

    /// The same camera with an unbounded image plane.
    pub fn without_retina(self) -> Camera {
        Camera {
            retina_half_size: None,
            ..self
        }
    }

    fn build(
        position: DVec3,
        look_at: DVec3,
        up_hint: DVec3,
        focal_length: f64,
        retina_half_size: Option<[f64; 2]>,
    ) -> Result<Camera, VisionError> {
        check_vector("position", position)?;
        check_vector("look_at", look_at)?;
        check_vector("up", up_hint)?;
        check_positive("focal_length", focal_length)?;
        if focal_length > MAX_FOCAL_LENGTH {
            return Err(VisionError::InvalidScalar {
                field: "focal_length",
                expected: "<= 1e100",
                got: focal_length,
            });
        }
        let axis = look_at - position;
        let forward = robust_normalize(axis).ok_or(VisionError::DegenerateAxis {
            position: position.to_array(),
            look_at: look_at.to_array(),
        })?;
        let parallel = || VisionError::UpParallelToAxis {
            up: up_hint.to_array(),
            axis: axis.to_array(),
            min_sine: MIN_UP_AXIS_SINE,
        };
        let up_unit = robust_normalize(up_hint).ok_or_else(parallel)?;
        // x right, z forward, y up: right = forward × up (e.g. looking along +x
        // with z up, right is -y).
        let r = forward.cross(up_unit);
        let sine = r.length();
        if sine < MIN_UP_AXIS_SINE {
            return Err(parallel());
        }
        let right = r / sine;
        let up = right.cross(forward).normalize();
        Ok(Camera {
            position,
            look_at,
            up_hint,
            forward,
            right,
            up,
            focal_length,
            retina_half_size,
        })
    }

    /// Camera centre (world frame).
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// Unit optical axis, `z_c` (world frame).
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// Unit image-right direction, `x_c` (world frame).
    pub fn right(&self) -> DVec3 {
        self.right
    }

    /// Unit image-up direction, `y_c` (world frame): the given `up`
    /// orthogonalised against the axis.
    pub fn up(&self) -> DVec3 {
        self.up
    }

    /// Focal length in retina units.
    pub fn focal_length(&self) -> f64 {
        self.focal_length
    }

    /// `[half width, half height]` of the retina, or `None` if unbounded.
    pub fn retina_half_size(&self) -> Option<[f64; 2]> {
        self.retina_half_size
    }

    /// `q = R (p - position)`: the point in the camera frame
    /// `(right, up, forward)`. No checks; non-finite in, non-finite out.
    pub fn to_camera_frame(&self, p: DVec3) -> DVec3 {
        let d = p - self.position;
        DVec3::new(self.right.dot(d), self.up.dot(d), self.forward.dot(d))
    }

    /// Signed distance of `p` along the optical axis (`q.z`).
    pub fn depth(&self, p: DVec3) -> f64 {
        self.forward.dot(p - self.position)
    }

    /// Image of `p`: `(u, v) = f (q.x / q.z, q.y / q.z)`.
    ///
    /// Checks, in order: `p` finite (else `NonFinitePoint`); not on the focal
    /// plane, `|depth| >= 1e-9 (1 + |p - position|)` (else `OnFocalPlane`); in
    /// front, `depth > 0` (else `BehindCamera`); inside the retina if it is
    /// finite (else `OutsideRetina`). An `Ok` is always finite. No allocation.
    pub fn project(&self, p: DVec3) -> Result<DVec2, ProjectionError> {
        if !p.is_finite() {
            return Err(ProjectionError::NonFinitePoint);
        }
        let d = p - self.position;
        let q = DVec3::new(self.right.dot(d), self.up.dot(d), self.forward.dot(d));
        // Finite p can still overflow here (p and position near ±f64::MAX).
        if !q.is_finite() {
            return Err(ProjectionError::NonFinitePoint);
        }
        let depth = q.z;
        if depth.abs() < FOCAL_PLANE_TOLERANCE * (1.0 + robust_length(d)) {
            return Err(ProjectionError::OnFocalPlane { depth });
        }
        if depth < 0.0 {
            return Err(ProjectionError::BehindCamera { depth });
        }
        // |q.x / depth| < ~1e9 by the focal-plane test and f <= 1e100: finite.
        let u = self.focal_length * (q.x / depth);
        let v = self.focal_length * (q.y / depth);
        if let Some([hw, hh]) = self.retina_half_size
            && (u.abs() > hw || v.abs() > hh)
        {
            return Err(ProjectionError::OutsideRetina { u, v });
        }
        Ok(DVec2::new(u, v))
    }

    /// The camera after a pose change: rotated by `angle` radians (right-hand
    /// rule) about `axis` (world frame, through the camera centre), then
    /// translated by `translation`. Focal length and retina are kept.
    ///
    /// `axis` must be finite and nonzero (any length), `angle` and
    /// `translation` finite. With `angle == 0` and zero translation the result
    /// equals `self` exactly.
    pub fn perturbed(
        &self,
        axis: DVec3,
        angle: f64,
        translation: DVec3,
    ) -> Result<Camera, VisionError> {
        let axis_unit = robust_normalize(axis).ok_or(VisionError::InvalidVector {
            field: "axis",
            expected: "finite and nonzero",
            got: axis.to_array(),
        })?;
        if !angle.is_finite() {
            return Err(VisionError::InvalidScalar {
                field: "angle",
                expected: "finite (radians)",
                got: angle,
            });
        }
        check_vector("translation", translation)?;
        let position = self.position + translation;
        // Rotate the stored look_at/up rather than the frame, so the result is
        // again a pure function of its description (exact round-trip).
        let (look_at, up_hint) = if angle == 0.0 {
            (self.look_at + translation, self.up_hint)
        } else {
            let rot = DQuat::from_axis_angle(axis_unit, angle);
            (
                position + rot * (self.look_at - self.position),
                rot * self.up_hint,
            )
        };
        Self::build(
            position,
            look_at,
            up_hint,
            self.focal_length,
            self.retina_half_size,
        )
    }

    /// The parameters this camera was built from; `Camera::new` of it gives
    /// back an equal camera.
    pub fn description(&self) -> CameraDescription {
        CameraDescription {
            position: self.position.to_array(),
            look_at: self.look_at.to_array(),
            up: self.up_hint.to_array(),
            focal_length: self.focal_length,
            retina_half_size: self.retina_half_size,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-12;

    /// Camera at the origin looking along +x with up +z: right = -y, up = +z.
    fn along_x(f: f64) -> Camera {
        Camera::look_at(DVec3::ZERO, DVec3::X, DVec3::Z, f).unwrap()
    }

    fn desc() -> CameraDescription {
        CameraDescription {
            position: [1.0, 2.0, 3.0],
            look_at: [0.0, 0.0, 0.0],
            up: [0.0, 0.0, 1.0],
            focal_length: 2.0,
            retina_half_size: Some([0.5, 0.4]),
        }
    }

    #[test]
    fn frame_of_camera_along_x() {
        let c = along_x(1.0);
        assert!((c.forward() - DVec3::X).length() < EPS);
        assert!((c.right() - DVec3::NEG_Y).length() < EPS);
        assert!((c.up() - DVec3::Z).length() < EPS);
    }

    #[test]
    fn hand_computed_projection() {
        // p = (2, -1, 0.5): q = (right·p, up·p, forward·p) = (1, 0.5, 2), since
        // right = -y. So (u, v) = f (1/2, 0.5/2) = (0.5 f, 0.25 f): y = -1 is to
        // the camera's right.
        let p = DVec3::new(2.0, -1.0, 0.5);
        let uv = along_x(1.0).project(p).unwrap();
        assert!((uv - DVec2::new(0.5, 0.25)).length() < EPS, "{uv}");
        let uv3 = along_x(3.0).project(p).unwrap();
        assert!((uv3 - DVec2::new(1.5, 0.75)).length() < EPS, "{uv3}");
    }

    #[test]
    fn image_up_is_projection_of_up_hint() {
        // A tilted up hint gives the same frame as its orthogonalised version.
        let a = Camera::look_at(DVec3::ZERO, DVec3::X, DVec3::new(0.7, 0.0, 2.0), 1.0).unwrap();
        assert!((a.up() - DVec3::Z).length() < EPS);
        assert!((a.right() - DVec3::NEG_Y).length() < EPS);
    }

    #[test]
    fn focal_plane_and_behind() {
        let c = along_x(1.0);
        assert!(matches!(
            c.project(DVec3::new(0.0, 1.0, 1.0)),
            Err(ProjectionError::OnFocalPlane { .. })
        ));
        assert!(matches!(
            c.project(DVec3::ZERO),
            Err(ProjectionError::OnFocalPlane { .. })
        ));
        match c.project(DVec3::new(-2.0, 0.1, 0.0)) {
            Err(ProjectionError::BehindCamera { depth }) => assert!((depth + 2.0).abs() < EPS),
            other => panic!("expected BehindCamera, got {other:?}"),
        }
        // Just beyond the tolerance is fine.
        assert!(c.project(DVec3::new(1e-6, 1.0, 0.0)).is_ok());
    }

    #[test]
    fn retina_bounds_inclusive() {
        let c = along_x(1.0).with_retina(0.5, 0.25).unwrap();
        assert!(c.project(DVec3::new(2.0, -1.0, 0.5)).is_ok()); // exactly on the corner
        match c.project(DVec3::new(2.0, -1.1, 0.0)) {
            Err(ProjectionError::OutsideRetina { u, v }) => {
                assert!((u - 0.55).abs() < EPS && v.abs() < EPS)
            }
            other => panic!("expected OutsideRetina, got {other:?}"),
        }
        assert!(matches!(
            c.project(DVec3::new(2.0, 0.0, -0.6)),
            Err(ProjectionError::OutsideRetina { .. })
        ));
        assert!(
            c.clone()
                .without_retina()
                .project(DVec3::new(2.0, 0.0, -0.6))
                .is_ok()
        );
    }

    #[test]
    fn non_finite_and_overflowing_points() {
        let c = along_x(1.0);
        for p in [
            DVec3::new(f64::NAN, 0.0, 0.0),
            DVec3::new(1.0, f64::INFINITY, 0.0),
            DVec3::new(1.0, 0.0, f64::NEG_INFINITY),
        ] {
            assert_eq!(c.project(p), Err(ProjectionError::NonFinitePoint));
        }
        // Finite point whose offset from the camera overflows.
        let far = Camera::look_at(
            DVec3::splat(-f64::MAX),
            DVec3::new(0.0, -f64::MAX, -f64::MAX),
            DVec3::Z,
            1.0,
        )
        .unwrap();
        assert_eq!(
            far.project(DVec3::splat(f64::MAX)),
            Err(ProjectionError::NonFinitePoint)
        );
        // Huge but representable: length_squared overflows, the test must not.
        let p = DVec3::new(1e200, 1e199, 0.0);
        let uv = c.project(p).unwrap();
        assert!((uv.x + 0.1).abs() < EPS && uv.y.abs() < EPS, "{uv}");
    }

    #[test]
    fn constructor_errors_name_the_field() {
        let cases: Vec<(CameraDescription, &str)> = vec![
            (
                CameraDescription {
                    focal_length: 0.0,
                    ..desc()
                },
                "focal_length must be finite and > 0, got 0",
            ),
            (
                CameraDescription {
                    focal_length: f64::NAN,
                    ..desc()
                },
                "focal_length must be finite and > 0, got NaN",
            ),
            (
                CameraDescription {
                    focal_length: 1e101,
                    ..desc()
                },
                "focal_length must be <= 1e100",
            ),
            (
                CameraDescription {
                    position: [0.0, f64::INFINITY, 0.0],
                    ..desc()
                },
                "position must be finite",
            ),
            (
                CameraDescription {
                    look_at: [f64::NAN, 0.0, 0.0],
                    ..desc()
                },
                "look_at must be finite",
            ),
            (
                CameraDescription {
                    up: [0.0, 0.0, f64::NAN],
                    ..desc()
                },
                "up must be finite",
            ),
            (
                CameraDescription {
                    look_at: [1.0, 2.0, 3.0],
                    ..desc()
                },
                "look_at must differ from position",
            ),
            (
                CameraDescription {
                    up: [-1.0, -2.0, -3.0],
                    ..desc()
                },
                "up must be nonzero and not parallel",
            ),
            (
                CameraDescription {
                    up: [0.0; 3],
                    ..desc()
                },
                "up must be nonzero and not parallel",
            ),
            (
                CameraDescription {
                    retina_half_size: Some([0.0, 1.0]),
                    ..desc()
                },
                "retina_half_size[0] (half width) must be finite and > 0, got 0",
            ),
            (
                CameraDescription {
                    retina_half_size: Some([1.0, -2.0]),
                    ..desc()
                },
                "retina_half_size[1] (half height) must be finite and > 0, got -2",
            ),
        ];
        for (d, want) in cases {
            let msg = Camera::new(&d).unwrap_err().to_string();
            assert!(msg.starts_with(want), "{msg:?} should start with {want:?}");
        }
        assert!(Camera::new(&desc()).is_ok());
    }

    #[test]
    fn description_round_trips_exactly() {
        let c = Camera::new(&desc()).unwrap();
        assert_eq!(c.description(), desc());
        assert_eq!(Camera::new(&c.description()).unwrap(), c);
        let p = c
            .perturbed(DVec3::new(1.0, 2.0, -0.5), 0.3, DVec3::new(0.1, 0.0, -0.2))
            .unwrap();
        assert_eq!(Camera::new(&p.description()).unwrap(), p);
    }

    #[test]
    fn perturbed_rejects_bad_input() {
        let c = along_x(1.0);
        let msg = |e: VisionError| e.to_string();
        assert!(msg(c.perturbed(DVec3::ZERO, 0.1, DVec3::ZERO).unwrap_err()).starts_with("axis"));
        assert!(
            msg(c.perturbed(DVec3::Z, f64::NAN, DVec3::ZERO).unwrap_err()).starts_with("angle")
        );
        assert!(
            msg(c
                .perturbed(DVec3::Z, 0.1, DVec3::splat(f64::INFINITY))
                .unwrap_err())
            .starts_with("translation")
        );
    }
}
