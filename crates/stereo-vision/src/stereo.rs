//! Two cameras together: the 4-D retinal input `u = (u1, v1, u2, v2)`.

use glam::DVec3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::camera::{Camera, CameraDescription};
use crate::error::{Side, StereoError, VisionError};
use crate::retina::{Retina, hidden_from};

/// Serializable parameters of a [`StereoPair`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StereoDescription {
    /// The left camera (gives `u1, v1`).
    pub left: CameraDescription,
    /// The right camera (gives `u2, v2`).
    pub right: CameraDescription,
    /// The retinas as pixels, with their noise and a marker the arm can hide (absent: ideal
    /// cameras, which see every point exactly). Both cameras need a `retina_half_size`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retina: Option<Retina>,
}

/// The pair of cameras whose images of a point form the network's input.
#[derive(Clone, Debug, PartialEq)]
pub struct StereoPair {
    /// Gives `(u1, v1)`.
    pub left: Camera,
    /// Gives `(u2, v2)`.
    pub right: Camera,
    /// The retinas as pixels (`None`: ideal cameras).
    pub retina: Option<Retina>,
}

impl StereoPair {
    /// Pairs two ideal cameras.
    pub fn new(left: Camera, right: Camera) -> StereoPair {
        StereoPair {
            left,
            right,
            retina: None,
        }
    }

    /// Builds both cameras; an error says which one is bad.
    pub fn from_description(desc: &StereoDescription) -> Result<StereoPair, VisionError> {
        let wrap = |side| {
            move |e| VisionError::Camera {
                side,
                source: Box::new(e),
            }
        };
        let pair = StereoPair {
            left: Camera::new(&desc.left).map_err(wrap(Side::Left))?,
            right: Camera::new(&desc.right).map_err(wrap(Side::Right))?,
            retina: desc.retina,
        };
        if let Some(r) = &desc.retina {
            r.validate()
                .map_err(|(field, message)| VisionError::Retina { field, message })?;
            if pair.left.retina_half_size().is_none() || pair.right.retina_half_size().is_none() {
                return Err(VisionError::Retina {
                    field: "cameras.retina".into(),
                    message: "pixels need a retina of a size: give both cameras a \
                              retina_half_size"
                        .into(),
                });
            }
        }
        Ok(pair)
    }

    /// The parameters of both cameras; round-trips through
    /// [`from_description`](StereoPair::from_description).
    pub fn description(&self) -> StereoDescription {
        StereoDescription {
            left: self.left.description(),
            right: self.right.description(),
            retina: self.retina,
        }
    }

    /// What the retinas make of the ideal image `u` ([`Retina::observe`], each camera on its
    /// own retina), drawing four standard normals from `rng`; `u` itself for ideal cameras
    /// (nothing drawn).
    pub fn observe(&self, u: [f64; 4], rng: &mut dyn rand::Rng) -> [f64; 4] {
        let Some(r) = &self.retina else {
            return u;
        };
        let half = |c: &Camera| c.retina_half_size().expect("checked: pixels need a retina");
        let l = r.observe([u[0], u[1]], half(&self.left), rng);
        let q = r.observe([u[2], u[3]], half(&self.right), rng);
        [l[0], l[1], q[0], q[1]]
    }

    /// Whether the polyline `chain` (the arm's links) hides the marker at `point` from either
    /// camera ([`hidden_from`] with the retina's marker radius); never without one.
    pub fn hidden(&self, point: DVec3, chain: &[DVec3]) -> bool {
        let Some(radius) = self.retina.and_then(|r| r.marker_radius) else {
            return false;
        };
        [&self.left, &self.right]
            .iter()
            .any(|c| hidden_from(c.position(), point, radius, chain))
    }

    /// The project's default setup. **Our choice: the paper gives no camera
    /// poses**, focal length or retina size.
    ///
    /// Both cameras stand 1.075 behind the work-space centre, 0.9 apart, 0.65
    /// above it, and look at `(0.525, 0.0, 0.1)`, the centre of the work
    /// space `x ∈ [0.35, 0.70], y ∈ [-0.30, 0.30], z ∈ [0.0, 0.20]` in front
    /// of an arm based at the origin: left at `(1.6, -0.45, 0.75)`, right at
    /// `(1.6, 0.45, 0.75)`, up `(0, 0, 1)`, `focal_length = 1.0`,
    /// `retina_half_size = [0.6, 0.6]` (a field of view of about ±31°). Looking
    /// back along -x, each camera's right is roughly +y, so the camera at
    /// `y = -0.45` is the left one. The whole work space images inside both
    /// retinas (checked in the tests).
    pub fn paper_default() -> StereoPair {
        StereoPair::from_description(&StereoDescription::paper_default())
            .expect("the default stereo description is valid (tested)")
    }

    /// `(u1, v1, u2, v2)`: the images of `p` in the left and right camera.
    /// The left camera is tried first; an error names the failing camera.
    pub fn project(&self, p: DVec3) -> Result<[f64; 4], StereoError> {
        let l = self.left.project(p).map_err(StereoError::Left)?;
        let r = self.right.project(p).map_err(StereoError::Right)?;
        Ok([l.x, l.y, r.x, r.y])
    }

    /// [`project`](StereoPair::project) plus independent `N(0, sigma²)` noise
    /// on each of the four coordinates, drawn from the caller's `rng` (see
    /// [`add_retina_noise`]). `sigma` must be finite and `>= 0`; `sigma = 0`
    /// gives exactly `project(p)`. The noisy image may lie slightly outside
    /// the retina. On success exactly four standard normals are drawn, whatever
    /// `sigma`; on error none.
    pub fn project_noisy<R: Rng + ?Sized>(
        &self,
        p: DVec3,
        sigma: f64,
        rng: &mut R,
    ) -> Result<[f64; 4], StereoError> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(StereoError::InvalidSigma { sigma });
        }
        Ok(add_retina_noise(self.project(p)?, sigma, rng))
    }

    /// Whether both cameras image `p` (on their retinas).
    pub fn sees(&self, p: DVec3) -> bool {
        self.project(p).is_ok()
    }

    /// Checks that both cameras image the whole box `[min, max]`: first its
    /// eight corners, then a regular grid of `n = max(samples_per_axis, 2)`
    /// points per axis spanning the box (faces included), in lexicographic
    /// order. Returns the first point that fails and why.
    ///
    /// (For a box wholly in front of a camera the corners alone would settle
    /// it, as a perspective map sends the convex box onto the convex hull of
    /// the corner images; the grid is a cheap second check.) Cost: `8 + n³`
    /// stereo projections.
    pub fn sees_box(
        &self,
        min: DVec3,
        max: DVec3,
        samples_per_axis: usize,
    ) -> Result<(), (DVec3, StereoError)> {
        let check = |p: DVec3| self.project(p).map(|_| ()).map_err(|e| (p, e));
        for i in 0..8 {
            let pick = |bit: usize, lo: f64, hi: f64| if i & bit == 0 { lo } else { hi };
            check(DVec3::new(
                pick(1, min.x, max.x),
                pick(2, min.y, max.y),
                pick(4, min.z, max.z),
            ))?;
        }
        let n = samples_per_axis.max(2);
        let at = |k: usize| k as f64 / (n - 1) as f64;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let t = DVec3::new(at(i), at(j), at(k));
                    check(min + (max - min) * t)?;
                }
            }
        }
        Ok(())
    }
}

impl StereoDescription {
    /// The description of [`StereoPair::paper_default`].
    pub fn paper_default() -> StereoDescription {
        let camera = |y: f64| CameraDescription {
            position: [1.6, y, 0.75],
            look_at: [0.525, 0.0, 0.1],
            up: [0.0, 0.0, 1.0],
            focal_length: 1.0,
            retina_half_size: Some([0.6, 0.6]),
        };
        StereoDescription {
            left: camera(-0.45),
            right: camera(0.45),
            retina: None,
        }
    }
}

/// `u` plus independent `N(0, sigma²)` noise on each coordinate, from the
/// caller's `rng`. Always draws exactly four standard normals, so the `rng`
/// stream advances the same whatever `sigma` (noise ablations stay aligned
/// with noise-free runs); `sigma = 0` returns `u` unchanged.
///
/// # Panics
///
/// If `sigma` is negative or not finite (validate config values up front,
/// or use [`StereoPair::project_noisy`], which returns an error instead).
pub fn add_retina_noise<R: Rng + ?Sized>(u: [f64; 4], sigma: f64, rng: &mut R) -> [f64; 4] {
    assert!(
        sigma.is_finite() && sigma >= 0.0,
        "sigma must be finite and >= 0, got {sigma}"
    );
    u.map(|x| {
        let z: f64 = StandardNormal.sample(rng);
        x + sigma * z
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn errors_name_the_camera() {
        let pair = StereoPair::paper_default();
        // Behind the left camera only: far out on the left camera's side.
        let left_pos = pair.left.position();
        let behind_left = left_pos - pair.left.forward() * 0.5;
        match pair.project(behind_left) {
            Err(e @ StereoError::Left(_)) => assert!(e.to_string().starts_with("left camera")),
            other => panic!("expected a left-camera error, got {other:?}"),
        }
        // On the left's retina but off the right's: near the left camera's axis,
        // close in front of it, the right camera sees it at a wide angle.
        let near_left = left_pos + pair.left.forward() * 0.05;
        assert!(pair.left.project(near_left).is_ok());
        match pair.project(near_left) {
            Err(StereoError::Right(e)) => assert!(
                matches!(e, crate::ProjectionError::OutsideRetina { .. }),
                "{e:?}"
            ),
            other => panic!("expected a right-camera error, got {other:?}"),
        }
    }

    #[test]
    fn noise_rejects_bad_sigma() {
        let pair = StereoPair::paper_default();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let p = DVec3::new(0.5, 0.0, 0.1);
        for sigma in [-1e-3, f64::NAN, f64::INFINITY] {
            let e = pair.project_noisy(p, sigma, &mut rng).unwrap_err();
            assert!(matches!(e, StereoError::InvalidSigma { .. }));
            assert_eq!(e.side(), None);
        }
    }

    #[test]
    #[should_panic(expected = "sigma must be finite")]
    fn add_noise_panics_on_nan_sigma() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let _ = add_retina_noise([0.0; 4], f64::NAN, &mut rng);
    }

    #[test]
    fn description_round_trip_and_side_in_errors() {
        let pair = StereoPair::paper_default();
        assert_eq!(
            StereoPair::from_description(&pair.description()).unwrap(),
            pair
        );
        let mut d = StereoDescription::paper_default();
        d.right.focal_length = -1.0;
        let msg = StereoPair::from_description(&d).unwrap_err().to_string();
        assert_eq!(
            msg,
            "right camera: focal_length must be finite and > 0, got -1"
        );
    }

    #[test]
    fn sees_box_reports_first_failing_corner() {
        let pair = StereoPair::paper_default();
        // A box reaching behind both cameras: corner (min) is fine, the
        // x = 2.0 corner (i = 1) is behind the cameras.
        let min = DVec3::new(0.5, -0.05, 0.05);
        let max = DVec3::new(2.0, 0.05, 0.1);
        let (p, e) = pair.sees_box(min, max, 3).unwrap_err();
        assert_eq!(p, DVec3::new(2.0, -0.05, 0.05));
        assert!(matches!(e, StereoError::Left(_)), "{e:?}");
    }
}
