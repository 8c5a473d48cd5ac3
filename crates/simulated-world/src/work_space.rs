//! The box of targets and the project's setup of the paper's experiment.

use glam::DVec3;
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// A work space that cannot be: its corners are not finite, or not ordered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "work_space.min[{axis}] / max[{axis}]: expected finite numbers with min < max, got {min} / {max}"
)]
pub struct WorkSpaceError {
    /// The axis (0 = x, 1 = y, 2 = z).
    pub axis: usize,
    /// The corner's smaller coordinate on that axis.
    pub min: f64,
    /// The corner's larger coordinate on that axis.
    pub max: f64,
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
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Result<Self, WorkSpaceError> {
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
    pub fn validate(&self) -> Result<(), WorkSpaceError> {
        for axis in 0..3 {
            let (min, max) = (self.min[axis], self.max[axis]);
            if !(min.is_finite() && max.is_finite() && min < max) {
                return Err(WorkSpaceError { axis, min, max });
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

    /// The centre of the box.
    pub fn centre(&self) -> DVec3 {
        self.min_corner().lerp(self.max_corner(), 0.5)
    }

    /// The linear dimension `D`: the longest edge of the box. Errors are reported as fractions
    /// of it.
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

/// The world of the paper's experiment as this project chose it where the paper is silent: the
/// 5-joint arm ([`kinematics::Arm::paper_five_joint`]), the camera pair
/// ([`stereo_vision::StereoPair::paper_default`]) and the work space
/// ([`WorkSpace::paper_default`]); `configs/redundant-5dof.toml` restates it.
#[derive(Clone, Debug)]
pub struct PaperWorld {
    /// The arm.
    pub arm: kinematics::Arm,
    /// The cameras.
    pub eyes: stereo_vision::StereoPair,
    /// The box of targets.
    pub work_space: WorkSpace,
}

impl Default for PaperWorld {
    fn default() -> Self {
        Self::new()
    }
}

impl PaperWorld {
    /// The world.
    pub fn new() -> Self {
        Self {
            arm: kinematics::Arm::paper_five_joint(),
            eyes: stereo_vision::StereoPair::paper_default(),
            work_space: WorkSpace::paper_default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Eyes;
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
    fn rejects_empty_or_nan_box_naming_the_axis() {
        let e = WorkSpace::new([0.0; 3], [1.0, 0.0, 1.0]).unwrap_err();
        assert_eq!(e.axis, 1);
        assert_eq!(
            e.to_string(),
            "work_space.min[1] / max[1]: expected finite numbers with min < max, got 0 / 0"
        );
        assert_eq!(
            WorkSpace::new([f64::NAN, 0.0, 0.0], [1.0; 3])
                .unwrap_err()
                .axis,
            0
        );
    }

    #[test]
    fn the_paper_world_sees_its_work_space() {
        let w = PaperWorld::new();
        for c in w.work_space.corners() {
            assert!(w.eyes.see(c).is_some(), "{c}");
        }
        assert_eq!(w.arm.joint_count(), 5);
    }
}
