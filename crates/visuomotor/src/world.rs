//! The world the controller acts in, seen only through two small traits.
//!
//! The controller never touches geometry: it asks an [`Arm`] to take a posture and an [`Eyes`]
//! to say where a point appears on the two retinas. The true 3-D positions pass through the
//! trial record only so that an experiment can measure the error; the learner never reads them.

use glam::DVec3;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::VisuomotorError;

/// A body that takes a posture: joint angles in, end-effector position out.
pub trait Arm {
    /// The number of joints `n` (the length of every posture).
    fn joint_count(&self) -> usize;
    /// Where the end effector is when the joints are at `theta` (`theta.len() == joint_count()`).
    fn end_effector(&self, theta: &[f64]) -> DVec3;
    /// The `[lo, hi]` range of every joint, radians, if the arm has limits. The controller
    /// never sends a posture outside them (see [`crate::Network::learn`] for the rule).
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        None
    }
}

/// A pair of eyes: a 3-D point in, the 4-D retinal input `u = (u1, v1, u2, v2)` out.
pub trait Eyes {
    /// The retinal image of `point`, or `None` when either eye cannot see it (behind a camera,
    /// off a retina). Must never return a non-finite number.
    fn see(&self, point: DVec3) -> Option<[f64; 4]>;
}

impl Arm for kinematics::Arm {
    fn joint_count(&self) -> usize {
        kinematics::Arm::joint_count(self)
    }
    fn end_effector(&self, theta: &[f64]) -> DVec3 {
        kinematics::Arm::end_effector(self, theta)
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        kinematics::Arm::joint_limits(self)
    }
}

impl Eyes for stereo_vision::StereoPair {
    fn see(&self, point: DVec3) -> Option<[f64; 4]> {
        self.project(point).ok()
    }
}

impl<T: Arm + ?Sized> Arm for &T {
    fn joint_count(&self) -> usize {
        (**self).joint_count()
    }
    fn end_effector(&self, theta: &[f64]) -> DVec3 {
        (**self).end_effector(theta)
    }
    fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        (**self).joint_limits()
    }
}

impl<T: Eyes + ?Sized> Eyes for &T {
    fn see(&self, point: DVec3) -> Option<[f64; 4]> {
        (**self).see(point)
    }
}

/// The work space: an axis-aligned box of targets in front of the arm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkSpace {
    /// The corner with the smallest coordinates, metres.
    pub min: [f64; 3],
    /// The corner with the largest coordinates, metres.
    pub max: [f64; 3],
}

impl WorkSpace {
    /// A box from its two corners; every coordinate finite and `min < max` on every axis.
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Result<Self, VisuomotorError> {
        let ws = Self { min, max };
        ws.validate()?;
        Ok(ws)
    }

    /// The box of the project's default setup (`configs/redundant-5dof.toml` restates it).
    pub fn paper_default() -> Self {
        Self {
            min: [0.35, -0.30, 0.0],
            max: [0.70, 0.30, 0.20],
        }
    }

    /// Checks that the corners are finite and ordered.
    pub fn validate(&self) -> Result<(), VisuomotorError> {
        for axis in 0..3 {
            let (lo, hi) = (self.min[axis], self.max[axis]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(VisuomotorError::Invalid {
                    field: format!("work_space.min[{axis}] / max[{axis}]"),
                    expected: "finite numbers with min < max".into(),
                    got: format!("{lo} / {hi}"),
                });
            }
        }
        Ok(())
    }

    /// The corner with the smallest coordinates.
    pub fn min_corner(&self) -> DVec3 {
        DVec3::from_array(self.min)
    }

    /// The corner with the largest coordinates.
    pub fn max_corner(&self) -> DVec3 {
        DVec3::from_array(self.max)
    }

    /// The linear dimension `D` of the spec (§4): the longest edge of the box.
    pub fn linear_dimension(&self) -> f64 {
        let e = self.max_corner() - self.min_corner();
        e.max_element()
    }

    /// A target drawn uniformly from the box.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> DVec3 {
        let t = DVec3::new(rng.random(), rng.random(), rng.random());
        self.min_corner() + t * (self.max_corner() - self.min_corner())
    }

    /// `count` equally spaced points on the main diagonal, `min` to `max` inclusive (Fig. 3's path).
    pub fn diagonal(&self, count: usize) -> Vec<DVec3> {
        let (a, b) = (self.min_corner(), self.max_corner());
        match count {
            0 => Vec::new(),
            1 => vec![a.lerp(b, 0.5)],
            _ => (0..count)
                .map(|k| a.lerp(b, k as f64 / (count - 1) as f64))
                .collect(),
        }
    }

    /// The eight corners.
    pub fn corners(&self) -> [DVec3; 8] {
        std::array::from_fn(|i| {
            DVec3::new(
                if i & 1 == 0 { self.min[0] } else { self.max[0] },
                if i & 2 == 0 { self.min[1] } else { self.max[1] },
                if i & 4 == 0 { self.min[2] } else { self.max[2] },
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn linear_dimension_is_longest_edge() {
        let ws = WorkSpace::new([0.0, -1.0, 0.0], [0.5, 1.0, 0.1]).unwrap();
        assert_eq!(ws.linear_dimension(), 2.0);
    }

    #[test]
    fn diagonal_end_points_and_spacing() {
        let ws = WorkSpace::paper_default();
        let d = ws.diagonal(50);
        assert_eq!(d.len(), 50);
        assert_eq!(d[0], ws.min_corner());
        assert!((d[49] - ws.max_corner()).length() < 1e-15);
        let step = (d[1] - d[0]).length();
        for k in 1..50 {
            assert!(((d[k] - d[k - 1]).length() - step).abs() < 1e-12);
        }
    }

    #[test]
    fn samples_stay_inside() {
        let ws = WorkSpace::paper_default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..1000 {
            let p = ws.sample(&mut rng);
            assert!(p.cmpge(ws.min_corner()).all() && p.cmple(ws.max_corner()).all());
        }
    }

    #[test]
    fn rejects_empty_or_nan_box() {
        assert!(WorkSpace::new([0.0; 3], [1.0, 0.0, 1.0]).is_err());
        assert!(WorkSpace::new([f64::NAN, 0.0, 0.0], [1.0; 3]).is_err());
    }
}
