//! A general serial chain of revolute joints with arbitrary axes and origins (URDF-like).

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

use crate::KinematicsError;

/// A rigid transform written the URDF way: a translation `xyz` (metres) and fixed-axis
/// roll-pitch-yaw angles `rpy` (radians), so that the rotation is
/// `R = Rz(yaw) * Ry(pitch) * Rx(roll)` and a point `q` of the child frame sits at
/// `xyz + R q` in the parent frame. `Default` is the identity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Translation, metres; each finite.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw about the parent's fixed x, y, z axes, radians; each finite. Zeros when
    /// left out.
    #[serde(default)]
    pub rpy: [f64; 3],
}

impl Frame {
    /// A pure translation.
    pub fn at(xyz: [f64; 3]) -> Frame {
        Frame { xyz, rpy: [0.0; 3] }
    }

    /// The rotation `Rz(yaw) * Ry(pitch) * Rx(roll)`.
    pub fn rotation(&self) -> DMat3 {
        let [r, p, y] = self.rpy;
        DMat3::from_rotation_z(y) * DMat3::from_rotation_y(p) * DMat3::from_rotation_x(r)
    }

    /// The translation as a vector.
    pub fn translation(&self) -> DVec3 {
        DVec3::from_array(self.xyz)
    }

    /// The frame of a rotation matrix and translation: the inverse of [`Frame::rotation`] (at
    /// pitch `+-pi/2`, where roll and yaw are one angle, roll takes all of it).
    pub(crate) fn from_parts(rot: DMat3, xyz: DVec3) -> Frame {
        // R = Rz(y) Ry(p) Rx(r): its first column is (cy cp, sy cp, -sp), its last row
        // (-sp, cp sr, cp cr).
        let (c0, c1, c2) = (rot.x_axis, rot.y_axis, rot.z_axis);
        let cp = c0.x.hypot(c0.y);
        let pitch = (-c0.z).atan2(cp);
        let (roll, yaw) = if cp > 1e-12 {
            (c1.z.atan2(c2.z), c0.y.atan2(c0.x))
        } else {
            // Gimbal lock: with yaw = 0 the second column is (sp sr, cr, cp sr) = (sp sr, cr, 0).
            ((c1.x * (-c0.z).signum()).atan2(c1.y), 0.0)
        };
        Frame {
            xyz: xyz.to_array(),
            rpy: [roll, pitch, yaw],
        }
    }

    fn validate(&self, field: &str) -> Result<(), KinematicsError> {
        for (name, v) in [("xyz", self.xyz), ("rpy", self.rpy)] {
            if let Some(k) = v.iter().position(|c| !c.is_finite()) {
                return Err(KinematicsError::invalid(
                    format!("{field}.{name}[{k}]"),
                    "finite",
                    v[k],
                ));
            }
        }
        // Finite components can still overflow the length (1e308 twice).
        let len = self.translation().length();
        if !len.is_finite() {
            return Err(KinematicsError::invalid(
                format!("{field}.xyz"),
                "a vector of finite length",
                format!("{:?}", self.xyz),
            ));
        }
        Ok(())
    }
}

/// One revolute joint of a [`ChainDescription`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDescription {
    /// A name, non-empty and unique in the chain (URDF joint names are kept).
    pub name: String,
    /// Where the joint sits relative to the previous joint's (rotated) frame, or to the chain's
    /// base frame for joint 0.
    #[serde(default)]
    pub origin: Frame,
    /// The rotation axis in the joint's own frame (after `origin`); any finite non-zero length,
    /// normalised on validation. Positive angles turn counter-clockwise about it.
    pub axis: [f64; 3],
    /// `[lo, hi]`, radians, finite with `lo <= hi`. Every chain joint has limits: the learner's
    /// initial postures and the reach check need them.
    pub limits: [f64; 2],
}

/// A serial chain of revolute joints: what a config file holds for a general arm, or what
/// [`crate::urdf::chain_from_urdf`] reads. Turn it into an [`crate::Arm`] with
/// [`crate::Arm::new`], which validates it.
///
/// ```toml
/// [arm]
/// base = { xyz = [0.0, 0.0, 0.0] }
/// tip = { xyz = [0.2, 0.0, 0.0] }
/// [[arm.joints]]
/// name = "yaw"
/// axis = [0.0, 0.0, 1.0]
/// limits = [-3.0, 3.0]
/// [[arm.joints]]
/// name = "pitch"
/// origin = { xyz = [0.0, 0.0, 0.3] }
/// axis = [0.0, -1.0, 0.0]
/// limits = [-1.5, 1.5]
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainDescription {
    /// Where the chain's root sits in the world (z up). Identity when left out.
    #[serde(default)]
    pub base: Frame,
    /// The joints from the root outward; at least one.
    pub joints: Vec<JointDescription>,
    /// The end effector point's frame relative to the last joint's (rotated) frame. Only its
    /// position matters to this crate (positions only), but `rpy` is kept for round trips.
    pub tip: Frame,
}

impl ChainDescription {
    /// Checks everything [`crate::Arm::new`] checks of a chain.
    ///
    /// # Errors
    /// [`KinematicsError`] naming the first offending field: no joints (`joints`), a
    /// non-finite number (`base.xyz[1]`, `joints[2].origin.rpy[0]`, `tip.xyz[1]`), an empty
    /// or repeated name (`joints[3].name`), an axis of zero or non-finite length
    /// (`joints[2].axis`), or limits not finite with `lo <= hi` (`joints[0].limits`).
    pub fn validate(&self) -> Result<(), KinematicsError> {
        self.base.validate("base")?;
        if self.joints.is_empty() {
            return Err(KinematicsError::wrong_length("joints", "at least 1", 0));
        }
        for (i, j) in self.joints.iter().enumerate() {
            if j.name.is_empty() {
                return Err(KinematicsError::invalid(
                    format!("joints[{i}].name"),
                    "non-empty",
                    "\"\"",
                ));
            }
            if let Some(first) = self.joints[..i].iter().position(|o| o.name == j.name) {
                return Err(KinematicsError::invalid(
                    format!("joints[{i}].name"),
                    "unique among the joints",
                    format!("{:?} (also joints[{first}].name)", j.name),
                ));
            }
            j.origin.validate(&format!("joints[{i}].origin"))?;
            if let Some(k) = j.axis.iter().position(|c| !c.is_finite()) {
                return Err(KinematicsError::invalid(
                    format!("joints[{i}].axis[{k}]"),
                    "finite",
                    j.axis[k],
                ));
            }
            let len = DVec3::from_array(j.axis).length();
            // Below ~1e-150 the square underflows and normalising would divide by zero.
            if !(len.is_finite() && len > 1e-150) {
                return Err(KinematicsError::invalid(
                    format!("joints[{i}].axis"),
                    "a vector of finite, non-zero length",
                    format!("{:?}", j.axis),
                ));
            }
            let [lo, hi] = j.limits;
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(KinematicsError::invalid(
                    format!("joints[{i}].limits"),
                    "[lo, hi] with both finite and lo <= hi",
                    format!("[{lo}, {hi}]"),
                ));
            }
        }
        self.tip.validate("tip")?;
        Ok(())
    }
}

/// One joint's precomputed fixed part.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Link {
    /// `origin`'s translation and rotation.
    pub(crate) trans: DVec3,
    pub(crate) rot: DMat3,
    /// The unit axis in the joint's frame.
    pub(crate) axis: DVec3,
}

/// A validated chain with its fixed transforms precomputed, so that forward kinematics costs
/// one rotation about a known unit axis per joint plus the fixed transform.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Chain {
    pub(crate) base_rot: DMat3,
    pub(crate) base_trans: DVec3,
    pub(crate) links: Vec<Link>,
    pub(crate) tip: DVec3,
    pub(crate) limits: Vec<[f64; 2]>,
    link_lengths: Vec<f64>,
    total_length: f64,
}

impl Chain {
    pub(crate) fn new(desc: &ChainDescription) -> Result<Chain, KinematicsError> {
        desc.validate()?;
        let links: Vec<Link> = desc
            .joints
            .iter()
            .map(|j| Link {
                trans: j.origin.translation(),
                rot: j.origin.rotation(),
                axis: DVec3::from_array(j.axis).normalize(),
            })
            .collect();
        let tip = desc.tip.translation();
        // The distance between successive joint origins is that of the next origin's
        // translation, whatever the posture; the last "link" runs to the tip.
        let link_lengths: Vec<f64> = links[1..]
            .iter()
            .map(|l| l.trans.length())
            .chain(std::iter::once(tip.length()))
            .collect();
        let total_length: f64 = link_lengths.iter().sum();
        if !total_length.is_finite() {
            return Err(KinematicsError::invalid(
                "joints",
                "origins and tip that add up to a finite length",
                total_length,
            ));
        }
        Ok(Chain {
            base_rot: desc.base.rotation(),
            base_trans: desc.base.translation(),
            links,
            tip,
            limits: desc.joints.iter().map(|j| j.limits).collect(),
            link_lengths,
            total_length,
        })
    }

    pub(crate) fn joint_count(&self) -> usize {
        self.links.len()
    }

    pub(crate) fn limits(&self) -> &[[f64; 2]] {
        &self.limits
    }

    pub(crate) fn link_lengths(&self) -> &[f64] {
        &self.link_lengths
    }

    pub(crate) fn total_length(&self) -> f64 {
        self.total_length
    }

    /// Joint 0's world position (it does not depend on the posture).
    pub(crate) fn shoulder(&self) -> DVec3 {
        self.base_trans + self.base_rot * self.links[0].trans
    }

    /// Walks the chain at `theta`, calling `visit(i, p_i, a_i)` with joint `i`'s world position
    /// and unit world axis, and returns the tip's world position.
    #[inline]
    fn walk(&self, theta: &[f64], mut visit: impl FnMut(usize, DVec3, DVec3)) -> DVec3 {
        let (mut rot, mut p) = (self.base_rot, self.base_trans);
        for (i, (link, &t)) in self.links.iter().zip(theta).enumerate() {
            p += rot * link.trans;
            rot *= link.rot;
            visit(i, p, rot * link.axis);
            rot *= DMat3::from_axis_angle(link.axis, t);
        }
        p + rot * self.tip
    }

    pub(crate) fn end_effector(&self, theta: &[f64]) -> DVec3 {
        self.walk(theta, |_, _, _| {})
    }

    pub(crate) fn joint_positions(&self, theta: &[f64]) -> Vec<DVec3> {
        let mut points = Vec::with_capacity(self.links.len() + 2);
        points.push(self.base_trans);
        let tip = self.walk(theta, |_, p, _| points.push(p));
        points.push(tip);
        points
    }

    /// Column `i` is `a_i x (p_tip - p_i)`. Two walks (the tip first, then the columns) keep
    /// it free of allocation with only `out` as storage.
    pub(crate) fn jacobian_into(&self, theta: &[f64], out: &mut [DVec3]) {
        let tip = self.end_effector(theta);
        self.walk(theta, |i, p, a| out[i] = a.cross(tip - p));
    }

    /// Shifts each joint's zero by its entry of `offsets` (one per joint): joint `j` at the
    /// commanded angle `t` then turns by `t + offsets[j]`. The turn by the offset is folded into
    /// the joint's fixed rotation, `R(origin) R(axis, offset)`, so the walks cost what they did
    /// and every other computation on the chain (its reach sphere among them) sees the shifted
    /// joint; a zero offset leaves the rotation untouched, to the bit. Call it once, on a chain
    /// fresh from [`Chain::new`], with the offsets in total.
    pub(crate) fn shift_zeros(&mut self, offsets: &[f64]) {
        for (link, &offset) in self.links.iter_mut().zip(offsets) {
            if offset != 0.0 {
                link.rot *= DMat3::from_axis_angle(link.axis, offset);
            }
        }
    }

    /// A copy whose tip offset is `extra` longer along its own direction.
    pub(crate) fn tool_tip(tip: [f64; 3], extra: f64) -> Result<[f64; 3], KinematicsError> {
        let v = DVec3::from_array(tip);
        let len = v.length();
        if len == 0.0 {
            return Err(KinematicsError::invalid(
                "tip.xyz",
                "a non-zero offset, so a tool has a direction to lengthen",
                format!("{tip:?}"),
            ));
        }
        let new = len + extra;
        if !(new.is_finite() && new > 0.0) {
            return Err(KinematicsError::invalid(
                "extra_length",
                "finite and > -(tip offset length), so the tip offset stays > 0",
                format!("{extra} (tip offset would be {new})"),
            ));
        }
        Ok((v * (new / len)).to_array())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::FRAC_PI_2;

    fn joint(name: &str, xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3]) -> JointDescription {
        JointDescription {
            name: name.into(),
            origin: Frame { xyz, rpy },
            axis,
            limits: [-3.0, 3.0],
        }
    }

    /// A skewed chain: tilted origins, unnormalised oblique axes, a rotated base.
    fn skewed() -> ChainDescription {
        ChainDescription {
            base: Frame {
                xyz: [0.1, -0.2, 0.3],
                rpy: [0.2, -0.3, 0.4],
            },
            joints: vec![
                joint("a", [0.0, 0.0, 0.1], [0.0, 0.0, 0.0], [0.0, 0.0, 2.0]),
                joint("b", [0.05, 0.0, 0.2], [0.5, 0.1, -0.7], [0.3, 1.0, -0.2]),
                joint("c", [0.3, 0.02, 0.0], [-1.2, 0.4, 0.9], [1.0, 1.0, 1.0]),
                joint(
                    "d",
                    [0.0, 0.25, -0.1],
                    [FRAC_PI_2, 0.0, 0.0],
                    [0.0, -1.0, 0.0],
                ),
                joint("e", [0.1, 0.1, 0.1], [0.0, FRAC_PI_2, 0.3], [1.0, 0.0, 0.0]),
            ],
            tip: Frame::at([0.05, -0.03, 0.12]),
        }
    }

    #[test]
    fn rotation_follows_urdf_convention() {
        // Roll alone turns y into z; yaw alone turns x into y; rpy applies roll first.
        let r = Frame {
            xyz: [0.0; 3],
            rpy: [FRAC_PI_2, 0.0, 0.0],
        };
        assert!((r.rotation() * DVec3::Y - DVec3::Z).length() < 1e-15);
        let both = Frame {
            xyz: [0.0; 3],
            rpy: [FRAC_PI_2, 0.0, FRAC_PI_2],
        };
        // Roll sends y to z, then yaw leaves z alone; x goes to y by the yaw.
        assert!((both.rotation() * DVec3::Y - DVec3::Z).length() < 1e-15);
        assert!((both.rotation() * DVec3::X - DVec3::Y).length() < 1e-15);
    }

    #[test]
    fn frame_from_parts_inverts_rotation() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for k in 0..500 {
            let mut rpy = [
                rng.random_range(-3.1..3.1),
                rng.random_range(-1.5..1.5),
                rng.random_range(-3.1..3.1),
            ];
            if k % 50 == 0 {
                rpy[1] = if k % 100 == 0 { FRAC_PI_2 } else { -FRAC_PI_2 };
            }
            let f = Frame {
                xyz: [1.0, 2.0, 3.0],
                rpy,
            };
            let back = Frame::from_parts(f.rotation(), f.translation());
            let d = back.rotation() - f.rotation();
            let err = d.x_axis.length() + d.y_axis.length() + d.z_axis.length();
            assert!(err < 1e-9, "{rpy:?} -> {:?}: {err}", back.rpy);
            assert_eq!(back.xyz, f.xyz);
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let chain = Chain::new(&skewed()).unwrap();
        let n = chain.joint_count();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut jac = vec![DVec3::ZERO; n];
        for _ in 0..200 {
            let theta: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
            chain.jacobian_into(&theta, &mut jac);
            let h = 1e-6;
            for j in 0..n {
                let (mut plus, mut minus) = (theta.clone(), theta.clone());
                plus[j] += h;
                minus[j] -= h;
                let fd = (chain.end_effector(&plus) - chain.end_effector(&minus)) / (2.0 * h);
                assert!(
                    (fd - jac[j]).length() < 1e-8,
                    "joint {j}: {fd} vs {}",
                    jac[j]
                );
            }
        }
    }

    #[test]
    fn joint_positions_are_base_joints_tip() {
        let chain = Chain::new(&skewed()).unwrap();
        let theta = [0.3, -0.2, 1.0, 0.5, -1.1];
        let pts = chain.joint_positions(&theta);
        assert_eq!(pts.len(), chain.joint_count() + 2);
        assert_eq!(pts[0], DVec3::new(0.1, -0.2, 0.3));
        assert_eq!(pts[1], chain.shoulder());
        assert_eq!(*pts.last().unwrap(), chain.end_effector(&theta));
        // Successive joint origins are the link lengths apart, whatever the posture.
        for (k, w) in pts[1..].windows(2).enumerate() {
            assert!((w[0].distance(w[1]) - chain.link_lengths()[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn validation_names_the_field() {
        let msg = |f: &dyn Fn(&mut ChainDescription)| {
            let mut d = skewed();
            f(&mut d);
            Chain::new(&d).unwrap_err().to_string()
        };
        let m = msg(&|d| d.joints[2].axis = [0.0; 3]);
        assert!(m.starts_with("joints[2].axis must be"), "{m}");
        let m = msg(&|d| d.joints[2].axis[1] = f64::NAN);
        assert!(m.starts_with("joints[2].axis[1] must be finite"), "{m}");
        let m = msg(&|d| d.joints[0].limits = [1.0, -1.0]);
        assert!(m.starts_with("joints[0].limits must be"), "{m}");
        let m = msg(&|d| d.joints[0].limits = [f64::NEG_INFINITY, 1.0]);
        assert!(m.starts_with("joints[0].limits must be"), "{m}");
        let m = msg(&|d| d.tip.xyz[1] = f64::INFINITY);
        assert!(m.starts_with("tip.xyz[1] must be finite"), "{m}");
        let m = msg(&|d| d.base.rpy[2] = f64::NAN);
        assert!(m.starts_with("base.rpy[2] must be finite"), "{m}");
        let m = msg(&|d| d.joints[1].origin.xyz[0] = f64::NAN);
        assert!(
            m.starts_with("joints[1].origin.xyz[0] must be finite"),
            "{m}"
        );
        let m = msg(&|d| d.joints[3].name = "b".into());
        assert!(m.starts_with("joints[3].name must be unique"), "{m}");
        assert!(m.contains("joints[1].name"), "{m}");
        let m = msg(&|d| d.joints[4].name.clear());
        assert!(m.starts_with("joints[4].name must be non-empty"), "{m}");
        let m = msg(&|d| d.joints.clear());
        assert!(m.starts_with("joints must have at least 1"), "{m}");
        let m = msg(&|d| d.tip.xyz = [1e308, 1e308, 0.0]);
        assert!(m.starts_with("tip.xyz must be"), "{m}");
    }

    #[test]
    fn tool_lengthens_along_the_tip() {
        let t = Chain::tool_tip([0.3, 0.0, 0.4], 0.5).unwrap();
        assert!((DVec3::from_array(t) - DVec3::new(0.6, 0.0, 0.8)).length() < 1e-15);
        assert!(Chain::tool_tip([0.0; 3], 0.1).is_err());
        assert!(Chain::tool_tip([0.3, 0.0, 0.4], -0.5).is_err());
        assert!(Chain::tool_tip([0.3, 0.0, 0.4], f64::NAN).is_err());
    }
}
