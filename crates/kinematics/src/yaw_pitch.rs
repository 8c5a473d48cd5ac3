//! The paper's yaw-and-pitch arm: a yaw joint at the base, then pitch joints in a vertical
//! plane; its own code path, the one the learner's regression hashes were recorded on.

use glam::DVec3;

use crate::{KinematicsError, YawPitchDescription};

/// The validated yaw-pitch arm; its maths is the original `Arm`'s, unchanged to the bit (an arm
/// without joint offsets never adds one).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct YawPitch {
    pub(crate) desc: YawPitchDescription,
    pub(crate) total_length: f64,
    /// Each joint's zero offset, added to its commanded angle (`crate::Arm::with_joint_offset`);
    /// `None` when there is none. One per joint, each finite (checked by `Arm`).
    pub(crate) offsets: Option<Vec<f64>>,
}

impl YawPitch {
    pub(crate) fn new(desc: YawPitchDescription) -> Result<YawPitch, KinematicsError> {
        if !(desc.base_height.is_finite() && desc.base_height >= 0.0) {
            return Err(KinematicsError::invalid(
                "base_height",
                "finite and >= 0",
                desc.base_height,
            ));
        }
        if desc.link_lengths.is_empty() {
            return Err(KinematicsError::wrong_length(
                "link_lengths",
                "at least 1",
                0,
            ));
        }
        for (k, &l) in desc.link_lengths.iter().enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(KinematicsError::invalid(
                    format!("link_lengths[{k}]"),
                    "finite and > 0",
                    l,
                ));
            }
        }
        let n = desc.link_lengths.len() + 1;
        if let Some(limits) = &desc.joint_limits {
            if limits.len() != n {
                return Err(KinematicsError::wrong_length(
                    "joint_limits",
                    format!("{n} (one per joint)"),
                    limits.len(),
                ));
            }
            for (j, &[lo, hi]) in limits.iter().enumerate() {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    return Err(KinematicsError::invalid(
                        format!("joint_limits[{j}]"),
                        "[lo, hi] with both finite and lo <= hi",
                        format!("[{lo}, {hi}]"),
                    ));
                }
            }
        }
        let total_length = desc.link_lengths.iter().sum();
        Ok(YawPitch {
            desc,
            total_length,
            offsets: None,
        })
    }

    /// Joint `j`'s physical angle at the commanded `t`: `t` plus its offset, if it has one.
    #[inline]
    fn angle(&self, j: usize, t: f64) -> f64 {
        match &self.offsets {
            None => t,
            Some(offsets) => t + offsets[j],
        }
    }

    pub(crate) fn joint_count(&self) -> usize {
        self.desc.link_lengths.len() + 1
    }

    pub(crate) fn shoulder(&self) -> DVec3 {
        DVec3::new(0.0, 0.0, self.desc.base_height)
    }

    pub(crate) fn end_effector(&self, theta: &[f64]) -> DVec3 {
        let (mut phi, mut r, mut z) = (0.0, 0.0, self.desc.base_height);
        for (k, (&l, &t)) in self.desc.link_lengths.iter().zip(&theta[1..]).enumerate() {
            phi += self.angle(k + 1, t);
            let (s, c) = phi.sin_cos();
            r += l * c;
            z += l * s;
        }
        let (s0, c0) = self.angle(0, theta[0]).sin_cos();
        DVec3::new(r * c0, r * s0, z)
    }

    pub(crate) fn joint_positions(&self, theta: &[f64]) -> Vec<DVec3> {
        let (s0, c0) = self.angle(0, theta[0]).sin_cos();
        let mut points = Vec::with_capacity(self.joint_count() + 1);
        points.push(DVec3::ZERO);
        let (mut phi, mut r, mut z) = (0.0, 0.0, self.desc.base_height);
        points.push(DVec3::new(0.0, 0.0, z));
        for (k, (&l, &t)) in self.desc.link_lengths.iter().zip(&theta[1..]).enumerate() {
            phi += self.angle(k + 1, t);
            let (s, c) = phi.sin_cos();
            r += l * c;
            z += l * s;
            points.push(DVec3::new(r * c0, r * s0, z));
        }
        points
    }

    pub(crate) fn jacobian_into(&self, theta: &[f64], out: &mut [DVec3]) {
        // First pass: out[k + 1] temporarily holds link k's in-plane vector (l cos phi, l sin phi).
        let mut phi = 0.0;
        for (k, &l) in self.desc.link_lengths.iter().enumerate() {
            phi += self.angle(k + 1, theta[k + 1]);
            let (s, c) = phi.sin_cos();
            out[k + 1] = DVec3::new(l * c, l * s, 0.0);
        }
        // Pitch joint j moves every link from j - 1 on: rotating their in-plane sum by 90 degrees.
        let (s0, c0) = self.angle(0, theta[0]).sin_cos();
        let (mut acc_r, mut acc_z) = (0.0, 0.0);
        for col in out[1..].iter_mut().rev() {
            acc_r += col.x;
            acc_z += col.y;
            *col = DVec3::new(-acc_z * c0, -acc_z * s0, acc_r);
        }
        // Now acc_r is the in-plane reach r; yaw sweeps it around z.
        out[0] = DVec3::new(-acc_r * s0, acc_r * c0, 0.0);
    }

    pub(crate) fn reachable_shell(&self) -> (f64, f64) {
        let links = &self.desc.link_lengths;
        let (longest_at, &longest) = links
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("a valid arm has a link");
        // Summing the others directly (rather than total - longest) keeps e.g. 0.5 - 0.2 exact.
        let others: f64 = links
            .iter()
            .enumerate()
            .filter(|&(k, _)| k != longest_at)
            .map(|(_, l)| l)
            .sum();
        ((longest - others).max(0.0), self.total_length)
    }

    pub(crate) fn box_reachable(&self, min: DVec3, max: DVec3, shell: (f64, f64)) -> bool {
        min.is_finite()
            && max.is_finite()
            && min.cmple(max).all()
            && self.unreachable_point(min, max, shell).is_none()
    }

    /// What [`YawPitch::box_reachable`] checks, naming the failing point (the box is valid).
    pub(crate) fn unreachable_point(
        &self,
        min: DVec3,
        max: DVec3,
        (r_min, r_max): (f64, f64),
    ) -> Option<DVec3> {
        let s = self.shoulder();
        let nearest = s.clamp(min, max);
        let far = |lo: f64, hi: f64, c: f64| {
            if (c - lo).abs() >= (hi - c).abs() {
                lo
            } else {
                hi
            }
        };
        let farthest = DVec3::new(
            far(min.x, max.x, s.x),
            far(min.y, max.y, s.y),
            far(min.z, max.z, s.z),
        );
        if nearest.distance(s) < r_min {
            Some(nearest)
        } else if farthest.distance(s) > r_max {
            Some(farthest)
        } else {
            None
        }
    }
}
