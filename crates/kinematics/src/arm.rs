//! The arm: its description, validation, forward kinematics, Jacobian and reach.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::KinematicsError;

/// The data that describes an arm: what a config file holds. Turn it into an [`Arm`] with
/// [`Arm::new`], which validates it.
///
/// The arm has `n = link_lengths.len() + 1` joints: a yaw joint at the base and `n - 1` pitch
/// joints (see the crate docs for the angle conventions).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmDescription {
    /// Height of the shoulder (the first pitch joint) above the base, metres; finite and `>= 0`.
    pub base_height: f64,
    /// Length of each link, metres, shoulder first; at least one, each finite and `> 0`.
    pub link_lengths: Vec<f64>,
    /// Optional `[lo, hi]` per joint (radians), one entry per joint (`n` entries), finite with
    /// `lo <= hi`. Only [`Arm::within_limits`] and the reference solver look at them.
    #[serde(default)]
    pub joint_limits: Option<Vec<[f64; 2]>>,
}

/// A validated, immutable arm. Build it with [`Arm::new`] or one of the presets.
///
/// It (de)serializes as its [`ArmDescription`], validating on the way in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ArmDescription", into = "ArmDescription")]
pub struct Arm {
    desc: ArmDescription,
    total_length: f64,
}

impl TryFrom<ArmDescription> for Arm {
    type Error = KinematicsError;
    fn try_from(desc: ArmDescription) -> Result<Self, Self::Error> {
        Arm::new(desc)
    }
}

impl From<Arm> for ArmDescription {
    fn from(arm: Arm) -> Self {
        arm.desc
    }
}

impl Arm {
    /// Validates a description.
    ///
    /// # Errors
    /// [`KinematicsError`] naming the first offending field when `base_height` is not finite and
    /// `>= 0`, `link_lengths` is empty or has an entry that is not finite and `> 0`, or
    /// `joint_limits` does not have one finite `[lo, hi]` with `lo <= hi` per joint.
    pub fn new(desc: ArmDescription) -> Result<Arm, KinematicsError> {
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
        Ok(Arm { desc, total_length })
    }

    /// The project's five-joint arm (yaw + four pitch joints, two of them redundant for a
    /// position-only task): `base_height` 0.30 m, links `[0.30, 0.25, 0.20, 0.15]` m, no limits.
    pub fn paper_five_joint() -> Arm {
        Self::preset(0.30, &[0.30, 0.25, 0.20, 0.15])
    }

    /// The predecessors' non-redundant three-joint arm: `base_height` 0.30 m, links
    /// `[0.45, 0.45]` m, no limits.
    pub fn three_joint() -> Arm {
        Self::preset(0.30, &[0.45, 0.45])
    }

    fn preset(base_height: f64, links: &[f64]) -> Arm {
        Arm::new(ArmDescription {
            base_height,
            link_lengths: links.to_vec(),
            joint_limits: None,
        })
        .expect("presets are valid")
    }

    /// The description this arm was built from.
    pub fn description(&self) -> &ArmDescription {
        &self.desc
    }

    /// Number of joints `n` (= number of links + 1).
    pub fn joint_count(&self) -> usize {
        self.desc.link_lengths.len() + 1
    }

    /// Link lengths, shoulder first (`n - 1` entries).
    pub fn link_lengths(&self) -> &[f64] {
        &self.desc.link_lengths
    }

    /// The joint limits, if any (`n` entries).
    pub fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        self.desc.joint_limits.as_deref()
    }

    /// Height of the shoulder above the base.
    pub fn base_height(&self) -> f64 {
        self.desc.base_height
    }

    /// Sum of the link lengths.
    pub fn total_length(&self) -> f64 {
        self.total_length
    }

    /// World position of the shoulder, `(0, 0, base_height)`.
    pub fn shoulder(&self) -> DVec3 {
        DVec3::new(0.0, 0.0, self.desc.base_height)
    }

    fn check_len(&self, theta: &[f64]) {
        assert_eq!(
            theta.len(),
            self.joint_count(),
            "theta must have one angle per joint"
        );
    }

    /// Forward kinematics: the end effector's world position. Does not allocate.
    ///
    /// Angles outside the joint limits are not rejected (see [`Arm::within_limits`]); a NaN
    /// angle gives a NaN position.
    ///
    /// # Panics
    /// If `theta.len() != self.joint_count()`.
    pub fn end_effector(&self, theta: &[f64]) -> DVec3 {
        self.check_len(theta);
        let (mut phi, mut r, mut z) = (0.0, 0.0, self.desc.base_height);
        for (&l, &t) in self.desc.link_lengths.iter().zip(&theta[1..]) {
            phi += t;
            let (s, c) = phi.sin_cos();
            r += l * c;
            z += l * s;
        }
        let (s0, c0) = theta[0].sin_cos();
        DVec3::new(r * c0, r * s0, z)
    }

    /// Every joint's world position: `[base, shoulder, joint 2, ..., joint n-1, end effector]`,
    /// `n + 1` points. The last equals [`Arm::end_effector`].
    ///
    /// # Panics
    /// If `theta.len() != self.joint_count()`.
    pub fn joint_positions(&self, theta: &[f64]) -> Vec<DVec3> {
        self.check_len(theta);
        let (s0, c0) = theta[0].sin_cos();
        let mut points = Vec::with_capacity(self.joint_count() + 1);
        points.push(DVec3::ZERO);
        let (mut phi, mut r, mut z) = (0.0, 0.0, self.desc.base_height);
        points.push(DVec3::new(0.0, 0.0, z));
        for (&l, &t) in self.desc.link_lengths.iter().zip(&theta[1..]) {
            phi += t;
            let (s, c) = phi.sin_cos();
            r += l * c;
            z += l * s;
            points.push(DVec3::new(r * c0, r * s0, z));
        }
        points
    }

    /// The analytic 3 x n position Jacobian; column `j` is `d end_effector / d theta[j]`.
    ///
    /// # Panics
    /// If `theta.len() != self.joint_count()`.
    pub fn jacobian(&self, theta: &[f64]) -> Vec<DVec3> {
        let mut out = vec![DVec3::ZERO; self.joint_count()];
        self.jacobian_into(theta, &mut out);
        out
    }

    /// [`Arm::jacobian`] into a caller's buffer, without allocating.
    ///
    /// # Panics
    /// If `theta.len()` or `out.len()` differs from `self.joint_count()`.
    pub fn jacobian_into(&self, theta: &[f64], out: &mut [DVec3]) {
        self.check_len(theta);
        let n = self.joint_count();
        assert_eq!(out.len(), n, "out must have one column per joint");
        // First pass: out[k + 1] temporarily holds link k's in-plane vector (l cos phi, l sin phi).
        let mut phi = 0.0;
        for (k, &l) in self.desc.link_lengths.iter().enumerate() {
            phi += theta[k + 1];
            let (s, c) = phi.sin_cos();
            out[k + 1] = DVec3::new(l * c, l * s, 0.0);
        }
        // Pitch joint j moves every link from j - 1 on: rotating their in-plane sum by 90 degrees.
        let (s0, c0) = theta[0].sin_cos();
        let (mut acc_r, mut acc_z) = (0.0, 0.0);
        for col in out[1..].iter_mut().rev() {
            acc_r += col.x;
            acc_z += col.y;
            *col = DVec3::new(-acc_z * c0, -acc_z * s0, acc_r);
        }
        // Now acc_r is the in-plane reach r; yaw sweeps it around z.
        out[0] = DVec3::new(-acc_r * s0, acc_r * c0, 0.0);
    }

    /// Whether every angle lies within its `[lo, hi]` (inclusive). Always true when the arm has
    /// no limits; false for a NaN angle when it has.
    ///
    /// # Panics
    /// If `theta.len() != self.joint_count()`.
    pub fn within_limits(&self, theta: &[f64]) -> bool {
        self.check_len(theta);
        match &self.desc.joint_limits {
            None => true,
            Some(limits) => limits
                .iter()
                .zip(theta)
                .all(|(&[lo, hi], &t)| lo <= t && t <= hi),
        }
    }

    /// A copy whose last link is `extra_length` longer (the paper's tool pickup at trial 7000).
    /// `extra_length` may be negative as long as the last link stays `> 0`.
    ///
    /// # Errors
    /// `extra_length` is not finite, or would make the last link `<= 0`.
    pub fn with_tool(&self, extra_length: f64) -> Result<Arm, KinematicsError> {
        if !extra_length.is_finite() {
            return Err(KinematicsError::invalid(
                "extra_length",
                "finite",
                extra_length,
            ));
        }
        let mut desc = self.desc.clone();
        let last = desc
            .link_lengths
            .last_mut()
            .expect("a valid arm has a link");
        let new = *last + extra_length;
        if !(new.is_finite() && new > 0.0) {
            return Err(KinematicsError::invalid(
                "extra_length",
                "finite and > -(last link length), so the last link stays > 0",
                format!("{extra_length} (last link would be {new})"),
            ));
        }
        *last = new;
        Arm::new(desc)
    }

    /// A copy with another shoulder height.
    ///
    /// # Errors
    /// `base_height` is not finite and `>= 0`.
    pub fn with_base_height(&self, base_height: f64) -> Result<Arm, KinematicsError> {
        Arm::new(ArmDescription {
            base_height,
            ..self.desc.clone()
        })
    }

    /// `(r_min, r_max)`: the shell of distances from the shoulder the end effector can reach
    /// when joints are unlimited. `r_max` is the sum of the links; `r_min` is
    /// `max(0, longest link - sum of the others)`.
    pub fn reach_shell(&self) -> (f64, f64) {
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

    /// The shell widened by a rounding-level slack (1e-12 of the total length), so that points
    /// computed by [`Arm::end_effector`] on the shell's boundary still count as reachable.
    fn slack_shell(&self) -> (f64, f64) {
        let (r_min, r_max) = self.reach_shell();
        let slack = 1e-12 * self.total_length;
        (r_min - slack, r_max + slack)
    }

    /// Whether `p` lies in the reach shell around the shoulder (boundaries included, with a
    /// rounding-level slack of 1e-12 of the total length). **Joint limits are not considered.**
    /// False for a non-finite `p`.
    pub fn can_reach(&self, p: DVec3) -> bool {
        if !p.is_finite() {
            return false;
        }
        let (r_min, r_max) = self.slack_shell();
        let d = p.distance(self.shoulder());
        r_min <= d && d <= r_max
    }

    /// Whether the whole axis-aligned box `[min, max]` lies in the reach shell. Exact when the
    /// joints are unlimited: the distance to the shoulder takes every value between that of
    /// the box's nearest and farthest points, so it checks those two (with the slack of
    /// [`Arm::can_reach`]). **Joint limits are not considered.** False when the box is not
    /// finite or `min > max` on some axis.
    pub fn box_in_reach(&self, min: DVec3, max: DVec3) -> bool {
        if !(min.is_finite() && max.is_finite() && min.cmple(max).all()) {
            return false;
        }
        let s = self.shoulder();
        let nearest = s.clamp(min, max);
        // Farthest corner: on each axis, the face farther from the shoulder.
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
        let (r_min, r_max) = self.slack_shell();
        nearest.distance(s) >= r_min && farthest.distance(s) <= r_max
    }
}

/// The paper's convexity of a posture: every relative bend `theta[2..]` has the same sign
/// (all `<= 0` or all `>= 0`; zeros fit either). Trivially true with fewer than two bends
/// (`theta.len() < 4`), since one bend alone cannot disagree with itself; false if a bend is
/// NaN.
pub fn is_convex(theta: &[f64]) -> bool {
    let bends = theta.get(2..).unwrap_or(&[]);
    bends.iter().all(|&b| b <= 0.0) || bends.iter().all(|&b| b >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    fn two_link() -> Arm {
        Arm::new(ArmDescription {
            base_height: 0.5,
            link_lengths: vec![1.0, 2.0],
            joint_limits: None,
        })
        .unwrap()
    }

    #[test]
    fn straight_arm_along_x() {
        let arm = two_link();
        assert!(close(
            arm.end_effector(&[0.0, 0.0, 0.0]),
            DVec3::new(3.0, 0.0, 0.5)
        ));
    }

    #[test]
    fn shoulder_up_then_elbow_folds_back_forward() {
        // Link 0 straight up, link 1 bent +90 deg: counter-clockwise from up is toward -x.
        let arm = two_link();
        let p = arm.end_effector(&[0.0, FRAC_PI_2, FRAC_PI_2]);
        assert!(close(p, DVec3::new(-2.0, 0.0, 1.5)), "{p}");
        // Bent -90 deg instead: toward +x.
        let p = arm.end_effector(&[0.0, FRAC_PI_2, -FRAC_PI_2]);
        assert!(close(p, DVec3::new(2.0, 0.0, 1.5)), "{p}");
    }

    #[test]
    fn folded_arm_returns_along_the_first_link() {
        let arm = two_link();
        let p = arm.end_effector(&[0.0, 0.0, PI]);
        assert!(close(p, DVec3::new(-1.0, 0.0, 0.5)), "{p}");
    }

    #[test]
    fn yaw_turns_toward_plus_y() {
        let arm = two_link();
        let p = arm.end_effector(&[FRAC_PI_2, 0.0, 0.0]);
        assert!(close(p, DVec3::new(0.0, 3.0, 0.5)), "{p}");
    }

    #[test]
    fn jacobian_of_straight_arm_by_hand() {
        let arm = two_link();
        let j = arm.jacobian(&[0.0, 0.0, 0.0]);
        assert!(close(j[0], DVec3::new(0.0, 3.0, 0.0)));
        assert!(close(j[1], DVec3::new(0.0, 0.0, 3.0)));
        assert!(close(j[2], DVec3::new(0.0, 0.0, 2.0)));
    }

    #[test]
    #[should_panic(expected = "one angle per joint")]
    fn end_effector_panics_on_wrong_length() {
        two_link().end_effector(&[0.0, 0.0]);
    }

    #[test]
    fn reach_shell_of_unequal_links() {
        let arm = two_link();
        assert_eq!(arm.reach_shell(), (1.0, 3.0));
        assert_eq!(Arm::three_joint().reach_shell(), (0.0, 0.9));
    }

    #[test]
    fn convexity_examples() {
        assert!(is_convex(&[]));
        assert!(is_convex(&[1.0, -1.0, 0.3]));
        assert!(is_convex(&[0.0, 0.0, -0.1, -0.2, 0.0]));
        assert!(is_convex(&[0.0, 0.0, 0.1, 0.2, 0.0]));
        assert!(!is_convex(&[0.0, 0.0, 0.1, -0.2, 0.0]));
        assert!(!is_convex(&[0.0, 0.0, -0.1, 0.0, 0.3]));
        assert!(!is_convex(&[0.0, 0.0, f64::NAN]));
    }

    #[test]
    fn limits_checked_inclusively() {
        let arm = Arm::new(ArmDescription {
            joint_limits: Some(vec![[-1.0, 1.0], [0.0, 1.0], [-1.0, 0.0]]),
            ..two_link().desc
        })
        .unwrap();
        assert!(arm.within_limits(&[1.0, 0.0, -1.0]));
        assert!(!arm.within_limits(&[0.0, -0.01, 0.0]));
        assert!(!arm.within_limits(&[0.0, 0.5, f64::NAN]));
        assert!(two_link().within_limits(&[9.0, 9.0, 9.0]));
    }
}
