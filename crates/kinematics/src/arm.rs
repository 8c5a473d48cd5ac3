//! The arm: its description, validation, forward kinematics, Jacobian and reach, for both
//! kinds: the paper's yaw-pitch arm and a general [`ChainDescription`].

use std::f64::consts::PI;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::chain::{Chain, ChainDescription, Frame, JointDescription};
use crate::reference::{self, DlsParams};
use crate::starts::Starts;
use crate::yaw_pitch::YawPitch;
use crate::{KinematicsError, ReachableSphere};

/// The paper's kind of arm: a yaw joint at the base followed by pitch joints in a vertical
/// plane. Turn it into an [`Arm`] with [`Arm::new`], which validates it.
///
/// The arm has `n = link_lengths.len() + 1` joints: a yaw joint at the base and `n - 1` pitch
/// joints (see the crate docs for the angle conventions).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct YawPitchDescription {
    /// Height of the shoulder (the first pitch joint) above the base, metres; finite and `>= 0`.
    pub base_height: f64,
    /// Length of each link, metres, shoulder first; at least one, each finite and `> 0`.
    pub link_lengths: Vec<f64>,
    /// Optional `[lo, hi]` per joint (radians), one entry per joint (`n` entries), finite with
    /// `lo <= hi`. Only [`Arm::within_limits`] and the reference solver look at them.
    #[serde(default)]
    pub joint_limits: Option<Vec<[f64; 2]>>,
}

/// The data that describes an arm, of either kind: what a config file holds.
///
/// It (de)serializes as the inner description, without a tag: a table with `joints` is a
/// chain, one without a yaw-pitch arm. Unknown fields and a mix of the two kinds' fields are
/// errors naming the field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "RawArmDescription")]
pub enum ArmDescription {
    /// The paper's yaw-pitch arm.
    YawPitch(YawPitchDescription),
    /// A general serial chain of revolute joints.
    Chain(ChainDescription),
}

impl From<YawPitchDescription> for ArmDescription {
    fn from(d: YawPitchDescription) -> Self {
        ArmDescription::YawPitch(d)
    }
}

impl From<ChainDescription> for ArmDescription {
    fn from(d: ChainDescription) -> Self {
        ArmDescription::Chain(d)
    }
}

/// Every field of either kind, so that serde names an unknown or mistyped field by its path
/// (an untagged enum would only say that no variant matched).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArmDescription {
    #[serde(default, deserialize_with = "crate::present")]
    base_height: Option<f64>,
    #[serde(default, deserialize_with = "crate::present")]
    link_lengths: Option<Vec<f64>>,
    #[serde(default)]
    joint_limits: Option<Vec<[f64; 2]>>,
    #[serde(default, deserialize_with = "crate::present")]
    base: Option<Frame>,
    #[serde(default, deserialize_with = "crate::present")]
    joints: Option<Vec<JointDescription>>,
    #[serde(default, deserialize_with = "crate::present")]
    tip: Option<Frame>,
    /// An [`Arm`]'s joint offsets: read by `Arm`'s own deserializer, refused in a description.
    #[serde(default, deserialize_with = "crate::present")]
    joint_offsets: Option<Vec<f64>>,
}

impl TryFrom<RawArmDescription> for ArmDescription {
    type Error = String;
    fn try_from(r: RawArmDescription) -> Result<Self, String> {
        if r.joint_offsets.is_some() {
            return Err("`joint_offsets` belong to an `Arm`, not to an arm's description".into());
        }
        let chain = r.joints.is_some() || r.tip.is_some() || r.base.is_some();
        let yaw_pitch =
            r.base_height.is_some() || r.link_lengths.is_some() || r.joint_limits.is_some();
        if chain && yaw_pitch {
            return Err(
                "an arm is either a yaw-pitch arm (`base_height`, `link_lengths`, \
                 `joint_limits`) or a chain (`base`, `joints`, `tip`), not both"
                    .into(),
            );
        }
        let missing = |f: &str| format!("missing field `{f}`");
        if chain {
            Ok(ArmDescription::Chain(ChainDescription {
                base: r.base.unwrap_or_default(),
                joints: r.joints.ok_or_else(|| missing("joints"))?,
                tip: r.tip.ok_or_else(|| missing("tip"))?,
            }))
        } else {
            Ok(ArmDescription::YawPitch(YawPitchDescription {
                base_height: r.base_height.ok_or_else(|| missing("base_height"))?,
                link_lengths: r.link_lengths.ok_or_else(|| missing("link_lengths"))?,
                joint_limits: r.joint_limits,
            }))
        }
    }
}

/// A validated, immutable arm of either kind. Build it with [`Arm::new`] or one of the presets.
///
/// It (de)serializes as its [`ArmDescription`], validating on the way in; an arm with joint
/// offsets ([`Arm::with_joint_offset`]) adds a field `joint_offsets`, one angle per joint in
/// radians, which only an `Arm` accepts (an [`ArmDescription`] rejects it).
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    desc: ArmDescription,
    /// Each joint's zero offset, `None` when every one is zero: see [`Arm::joint_offsets`].
    offsets: Option<Vec<f64>>,
    kind: Kind,
}

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    YawPitch(YawPitch),
    Chain(Chain),
}

impl TryFrom<ArmDescription> for Arm {
    type Error = KinematicsError;
    fn try_from(desc: ArmDescription) -> Result<Self, Self::Error> {
        Arm::new(desc)
    }
}

/// The description the arm was built from, without its joint offsets (as
/// [`Arm::description`]).
impl From<Arm> for ArmDescription {
    fn from(arm: Arm) -> Self {
        arm.desc
    }
}

impl Serialize for Arm {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        /// The description's fields and then the offsets, in one table.
        #[derive(Serialize)]
        struct WithOffsets<'a> {
            #[serde(flatten)]
            desc: &'a ArmDescription,
            joint_offsets: &'a [f64],
        }
        match &self.offsets {
            None => self.desc.serialize(s),
            Some(joint_offsets) => WithOffsets {
                desc: &self.desc,
                joint_offsets,
            }
            .serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Arm {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Arm, D::Error> {
        use serde::de::Error;
        let mut raw = RawArmDescription::deserialize(d)?;
        let offsets = raw.joint_offsets.take();
        let desc = ArmDescription::try_from(raw).map_err(D::Error::custom)?;
        let arm = Arm::new(desc).map_err(D::Error::custom)?;
        match offsets {
            None => Ok(arm),
            Some(offsets) => arm.with_joint_offsets(&offsets).map_err(D::Error::custom),
        }
    }
}

/// Points of a box sampled per axis by [`Arm::unreachable_point`] for a chain: the corners,
/// the centre and the midpoints of edges and faces.
const BOX_SAMPLES_PER_AXIS: usize = 3;
/// Deterministic starts per target for a chain's reach check: the limits' midpoint and this
/// many Halton points minus one.
const REACH_STARTS: usize = 8;
/// Deterministic starts tried by [`Arm::posture_at`]: more than the reach check's, since
/// it looks for the solution farthest from the limits rather than any solution.
const POSTURE_STARTS: usize = 16;

impl Arm {
    /// Validates a description of either kind.
    ///
    /// # Errors
    /// [`KinematicsError`] naming the first offending field. For a yaw-pitch arm: `base_height`
    /// is not finite and `>= 0`, `link_lengths` is empty or has an entry that is not finite and
    /// `> 0`, or `joint_limits` does not have one finite `[lo, hi]` with `lo <= hi` per joint.
    /// For a chain: see [`ChainDescription::validate`].
    pub fn new(desc: impl Into<ArmDescription>) -> Result<Arm, KinematicsError> {
        Arm::build(desc.into(), None)
    }

    /// The arm of `desc` with the joint offsets `offsets` (checked by the caller: one finite
    /// angle per joint, not all zero).
    fn build(desc: ArmDescription, offsets: Option<Vec<f64>>) -> Result<Arm, KinematicsError> {
        let kind = match &desc {
            ArmDescription::YawPitch(d) => {
                let mut arm = YawPitch::new(d.clone())?;
                arm.offsets.clone_from(&offsets);
                Kind::YawPitch(arm)
            }
            ArmDescription::Chain(d) => {
                let mut chain = Chain::new(d)?;
                if let Some(offsets) = &offsets {
                    chain.shift_zeros(offsets);
                }
                Kind::Chain(chain)
            }
        };
        Ok(Arm {
            desc,
            offsets,
            kind,
        })
    }

    /// The arm of another description with this arm's joint offsets.
    fn rebuilt(&self, desc: ArmDescription) -> Result<Arm, KinematicsError> {
        Arm::build(desc, self.offsets.clone())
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
        Arm::new(YawPitchDescription {
            base_height,
            link_lengths: links.to_vec(),
            joint_limits: None,
        })
        .expect("presets are valid")
    }

    /// The description this arm was built from, without its joint offsets
    /// ([`Arm::joint_offsets`]): `Arm::new` of it is this arm with every joint's zero where the
    /// description puts it.
    pub fn description(&self) -> &ArmDescription {
        &self.desc
    }

    /// Each joint's zero offset in radians, one per joint ([`Arm::with_joint_offset`]): the
    /// commanded angle `theta[j]` turns joint `j` to `theta[j] + offsets[j]` of the
    /// [`Arm::description`]'s arm. `None` when every offset is zero, as for an arm from
    /// [`Arm::new`].
    pub fn joint_offsets(&self) -> Option<&[f64]> {
        self.offsets.as_deref()
    }

    /// Whether this is a general chain (rather than the paper's yaw-pitch arm).
    pub fn is_chain(&self) -> bool {
        matches!(self.kind, Kind::Chain(_))
    }

    /// Number of joints `n` (for a yaw-pitch arm, the number of links + 1).
    pub fn joint_count(&self) -> usize {
        match &self.kind {
            Kind::YawPitch(a) => a.joint_count(),
            Kind::Chain(c) => c.joint_count(),
        }
    }

    /// Link lengths. Yaw-pitch arm: shoulder first, `n - 1` entries. Chain: `n` entries, the
    /// distances from joint 0's origin to joint 1's, ..., from joint `n - 2`'s to joint
    /// `n - 1`'s, and from joint `n - 1`'s to the tip (the offset from the base to joint 0 is
    /// not a link). Each is the same at every posture.
    pub fn link_lengths(&self) -> &[f64] {
        match &self.kind {
            Kind::YawPitch(a) => &a.desc.link_lengths,
            Kind::Chain(c) => c.link_lengths(),
        }
    }

    /// The joint limits (`n` entries): a yaw-pitch arm's if it has any, always `Some` for a
    /// chain.
    pub fn joint_limits(&self) -> Option<&[[f64; 2]]> {
        match &self.kind {
            Kind::YawPitch(a) => a.desc.joint_limits.as_deref(),
            Kind::Chain(c) => Some(c.limits()),
        }
    }

    /// Height of the shoulder: a yaw-pitch arm's `base_height`; for a chain, the world z of
    /// joint 0 (see [`Arm::shoulder`]).
    pub fn base_height(&self) -> f64 {
        match &self.kind {
            Kind::YawPitch(a) => a.desc.base_height,
            Kind::Chain(c) => c.shoulder().z,
        }
    }

    /// Sum of the [`Arm::link_lengths`]: the length of the arm stretched out, as a scale (a
    /// tool or a drift given as a fraction of the arm is a fraction of this).
    ///
    /// For a yaw-pitch arm it is also the exact reach from the shoulder. For a chain it is only
    /// a loose bound on the distance from the shoulder to the tip: it counts every offset in
    /// full, even one along joint 0's own axis or one that the joints can never line up with
    /// the rest. [`Arm::reachable_sphere`] is the proven, tighter bound to test a point against.
    ///
    /// ```
    /// use kinematics::Arm;
    ///
    /// assert!((Arm::paper_five_joint().total_length() - 0.90).abs() < 1e-15);
    /// ```
    pub fn total_length(&self) -> f64 {
        match &self.kind {
            Kind::YawPitch(a) => a.total_length,
            Kind::Chain(c) => c.total_length(),
        }
    }

    /// World position of the shoulder: `(0, 0, base_height)` for a yaw-pitch arm, joint 0's
    /// origin for a chain. Neither depends on the posture.
    pub fn shoulder(&self) -> DVec3 {
        match &self.kind {
            Kind::YawPitch(a) => a.shoulder(),
            Kind::Chain(c) => c.shoulder(),
        }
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
        match &self.kind {
            Kind::YawPitch(a) => a.end_effector(theta),
            Kind::Chain(c) => c.end_effector(theta),
        }
    }

    /// World positions along the arm; the last equals [`Arm::end_effector`].
    ///
    /// Yaw-pitch arm: `[base, shoulder, joint 2, ..., joint n-1, end effector]`, `n + 1`
    /// points (the yaw joint sits at the base). Chain: `[base, joint 0, ..., joint n-1, tip]`,
    /// `n + 2` points, the base being the base frame's origin and each joint its origin.
    ///
    /// # Panics
    /// If `theta.len() != self.joint_count()`.
    pub fn joint_positions(&self, theta: &[f64]) -> Vec<DVec3> {
        self.check_len(theta);
        match &self.kind {
            Kind::YawPitch(a) => a.joint_positions(theta),
            Kind::Chain(c) => c.joint_positions(theta),
        }
    }

    /// The analytic 3 x n position Jacobian; column `j` is `d end_effector / d theta[j]`. For
    /// a chain it is `a_j x (p_tip - p_j)` for joint `j`'s unit world axis `a_j` through its
    /// origin `p_j`.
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
        assert_eq!(
            out.len(),
            self.joint_count(),
            "out must have one column per joint"
        );
        match &self.kind {
            Kind::YawPitch(a) => a.jacobian_into(theta, out),
            Kind::Chain(c) => c.jacobian_into(theta, out),
        }
    }

    /// Whether every angle lies within its `[lo, hi]` (inclusive). Always true when the arm has
    /// no limits; false for a NaN angle when it has.
    ///
    /// # Panics
    /// If `theta.len() != self.joint_count()`.
    pub fn within_limits(&self, theta: &[f64]) -> bool {
        self.check_len(theta);
        match self.joint_limits() {
            None => true,
            Some(limits) => limits
                .iter()
                .zip(theta)
                .all(|(&[lo, hi], &t)| lo <= t && t <= hi),
        }
    }

    /// A copy with a tool: the paper's tool pickup at trial 7000. Yaw-pitch arm: the last link
    /// is `extra_length` longer. Chain: the tip offset (from the last joint) is `extra_length`
    /// longer along its own direction. `extra_length` may be negative as long as that length
    /// stays `> 0`.
    ///
    /// # Errors
    /// `extra_length` is not finite, or would make the last link (tip offset) `<= 0`; for a
    /// chain, also a tip offset of zero length (it has no direction to lengthen).
    pub fn with_tool(&self, extra_length: f64) -> Result<Arm, KinematicsError> {
        if !extra_length.is_finite() {
            return Err(KinematicsError::invalid(
                "extra_length",
                "finite",
                extra_length,
            ));
        }
        match &self.desc {
            ArmDescription::YawPitch(d) => {
                let mut desc = d.clone();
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
                self.rebuilt(desc.into())
            }
            ArmDescription::Chain(d) => {
                let mut desc = d.clone();
                desc.tip.xyz = Chain::tool_tip(desc.tip.xyz, extra_length)?;
                self.rebuilt(desc.into())
            }
        }
    }

    /// A copy with another shoulder height. Yaw-pitch arm: `base_height` replaced. Chain: the
    /// base frame moved along world z (nothing else changes) so that the shoulder's z
    /// ([`Arm::base_height`]) becomes `base_height`.
    ///
    /// # Errors
    /// `base_height` is not finite (for a yaw-pitch arm: not finite and `>= 0`).
    pub fn with_base_height(&self, base_height: f64) -> Result<Arm, KinematicsError> {
        match &self.desc {
            ArmDescription::YawPitch(d) => self.rebuilt(
                YawPitchDescription {
                    base_height,
                    ..d.clone()
                }
                .into(),
            ),
            ArmDescription::Chain(d) => {
                if !base_height.is_finite() {
                    return Err(KinematicsError::invalid(
                        "base_height",
                        "finite",
                        base_height,
                    ));
                }
                let mut desc = d.clone();
                desc.base.xyz[2] += base_height - self.shoulder().z;
                self.rebuilt(desc.into())
            }
        }
    }

    /// A copy with joint `joint`'s zero shifted by `radians`: the commanded angle `theta[joint]`
    /// turns the joint to `theta[joint] + radians` of this arm. Forward kinematics, the joint
    /// positions and the Jacobian of the copy at `theta` are this arm's at
    /// `theta + radians * e_joint` (to rounding); the joint limits are commanded angles and stay
    /// as they are, so they now bound the physical angle to `[lo + radians, hi + radians]`.
    /// Offsets add up: two calls on one joint shift it by the sum ([`Arm::joint_offsets`]), and
    /// [`Arm::with_tool`] and [`Arm::with_base_height`] keep them. Yaw-pitch arm: joint 0 turns
    /// the arm's plane about z, joint 1 tilts the shoulder's elevation, a later joint its bend.
    /// Chain: the turn is folded into the joint's fixed rotation (its origin's), the description
    /// untouched.
    ///
    /// ```
    /// use kinematics::Arm;
    ///
    /// let arm = Arm::paper_five_joint();
    /// let shifted = arm.with_joint_offset(2, 0.1).unwrap();
    /// let theta = [0.3, 0.5, -0.4, -0.3, -0.2];
    /// let physical = [0.3, 0.5, -0.3, -0.3, -0.2];
    /// assert!(shifted.end_effector(&theta).distance(arm.end_effector(&physical)) < 1e-12);
    /// assert_eq!(shifted.joint_offsets(), Some(&[0.0, 0.0, 0.1, 0.0, 0.0][..]));
    /// ```
    ///
    /// # Errors
    /// [`KinematicsError::InvalidValue`]: `joint` is not below [`Arm::joint_count`], or
    /// `radians` is not finite (or the joint's offset would overflow with it).
    pub fn with_joint_offset(&self, joint: usize, radians: f64) -> Result<Arm, KinematicsError> {
        let n = self.joint_count();
        if joint >= n {
            return Err(KinematicsError::invalid(
                "joint",
                "a joint index below the arm's joint count",
                format!("{joint} (the arm has {n} joints, 0 ..= {})", n - 1),
            ));
        }
        if !radians.is_finite() {
            return Err(KinematicsError::invalid("radians", "finite", radians));
        }
        let mut offsets = self.offsets.clone().unwrap_or_else(|| vec![0.0; n]);
        let total = offsets[joint] + radians;
        if !total.is_finite() {
            return Err(KinematicsError::invalid(
                "radians",
                "finite when added to the joint's offset so far",
                format!("{radians} (joint {joint}'s offset would be {total})"),
            ));
        }
        offsets[joint] = total;
        self.offset_to(offsets)
    }

    /// This arm's description with the joint offsets `offsets` in all (one per joint, each
    /// finite), replacing any it has: what an `Arm` deserialized with `joint_offsets` is.
    fn with_joint_offsets(&self, offsets: &[f64]) -> Result<Arm, KinematicsError> {
        let n = self.joint_count();
        if offsets.len() != n {
            return Err(KinematicsError::wrong_length(
                "joint_offsets",
                format!("{n} (one per joint)"),
                offsets.len(),
            ));
        }
        if let Some(j) = offsets.iter().position(|o| !o.is_finite()) {
            return Err(KinematicsError::invalid(
                format!("joint_offsets[{j}]"),
                "finite",
                offsets[j],
            ));
        }
        self.offset_to(offsets.to_vec())
    }

    /// The arm of this description with the offsets `offsets` (valid): none kept when all are
    /// zero, so that shifting a joint and shifting it back gives an equal arm.
    fn offset_to(&self, offsets: Vec<f64>) -> Result<Arm, KinematicsError> {
        let offsets = offsets.iter().any(|&o| o != 0.0).then_some(offsets);
        Arm::build(self.desc.clone(), offsets)
    }

    /// `(r_min, r_max)`: a shell of distances from the shoulder that holds every reachable
    /// end-effector position. Yaw-pitch arm (exact when joints are unlimited): `r_max` is the
    /// sum of the links, `r_min` is `max(0, longest link - sum of the others)`. Chain: only a
    /// loose upper bound, `(0, total_length)`; [`Arm::reachable_sphere`] is a tighter proven bound
    /// (about another centre), [`Arm::box_reachable`] a sampled check that honours the limits.
    pub fn reachable_shell(&self) -> (f64, f64) {
        match &self.kind {
            Kind::YawPitch(a) => a.reachable_shell(),
            Kind::Chain(c) => (0.0, c.total_length()),
        }
    }

    /// A sphere that holds the end effector at every posture within the joint limits: proven,
    /// not sampled, so a point outside it is out of reach for certain.
    ///
    /// Yaw-pitch arm: the shoulder and the outer radius of [`Arm::reachable_shell`] (the sum of
    /// the links; exact without limits, and limits only shrink the reach). Chain: a point on
    /// the first moving joint's axis and a bound by the triangle inequality over points chosen
    /// on the joint axes, each pair of neighbours a fixed distance apart, consecutive terms
    /// combined through a joint where its limits or geometry provably shorten them (the proof
    /// is in [`ReachableSphere`]'s docs). Both radii are widened by a rounding-level slack (1e-12
    /// of the arm's size). Computed on each call (tens of microseconds for a 6- or 7-joint
    /// chain): keep it to test many points against.
    ///
    /// ```
    /// use kinematics::{Arm, DVec3, urdf::chain_from_urdf};
    ///
    /// // A vertical 0.3 m post on a yaw joint, then a 0.4 m arm on a pitch joint: the post runs
    /// // along the yaw axis, so the reach is 0.4 m around the pitch joint, not 0.7 m.
    /// let urdf = r#"<robot name="post">
    ///   <link name="base"/><link name="post"/><link name="arm"/><link name="hand"/>
    ///   <joint name="yaw" type="revolute"><parent link="base"/><child link="post"/>
    ///     <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    ///   <joint name="pitch" type="revolute"><parent link="post"/><child link="arm"/>
    ///     <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    ///     <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    ///   <joint name="wrist" type="fixed"><parent link="arm"/><child link="hand"/>
    ///     <origin xyz="0.4 0 0"/></joint>
    /// </robot>"#;
    /// let arm = Arm::new(chain_from_urdf(urdf, "base", "hand").unwrap()).unwrap();
    /// assert!((arm.total_length() - 0.7).abs() < 1e-12);
    /// let sphere = arm.reachable_sphere();
    /// assert!(sphere.centre.distance(DVec3::new(0.0, 0.0, 0.3)) < 1e-9);
    /// assert!((sphere.radius - 0.4).abs() < 1e-9);
    /// ```
    pub fn reachable_sphere(&self) -> ReachableSphere {
        match &self.kind {
            Kind::YawPitch(a) => ReachableSphere {
                centre: a.shoulder(),
                radius: self.slack_shell().1,
            },
            Kind::Chain(c) => crate::reachable::chain_reachable_sphere(c),
        }
    }

    /// Whether no posture within the joint limits puts the end effector at `p`, for certain:
    /// true only when that is proven. False means "not ruled out", not "reachable" (see
    /// [`Arm::is_reachable`] for a search). True for a non-finite `p` (every posture's tip is
    /// finite).
    ///
    /// Yaw-pitch arm: `p` lies outside the reach shell ([`Arm::reachable_shell`], with its
    /// rounding slack), beyond the links' sum or inside the hole that a long link leaves around
    /// the shoulder. Chain: `p` lies outside [`Arm::reachable_sphere`], or farther from the
    /// shoulder than [`Arm::total_length`] (with the same slack): both bounds are proven, and
    /// for an odd chain the second can cut where the first does not.
    ///
    /// ```
    /// use kinematics::{Arm, DVec3};
    ///
    /// let arm = Arm::paper_five_joint(); // 0.90 m of links from the shoulder at z = 0.30
    /// assert!(arm.certainly_unreachable(DVec3::new(0.95, 0.0, 0.30)));
    /// assert!(!arm.certainly_unreachable(DVec3::new(0.85, 0.0, 0.30)));
    /// ```
    pub fn certainly_unreachable(&self, p: DVec3) -> bool {
        !p.is_finite() || self.excluded(&self.reachable_sphere(), p)
    }

    /// Whether the finite point `p` is proven out of reach (see [`Arm::exclusion`]).
    fn excluded(&self, sphere: &ReachableSphere, p: DVec3) -> bool {
        self.exclusion(sphere, p).is_some()
    }

    /// The proven bound that the finite point `p` lies outside, as `(centre, r_min, r_max)`:
    /// for a chain `sphere` (its [`Arm::reachable_sphere`], the tighter bound, so named first),
    /// then for both kinds the slack shell about the shoulder. Both bounds are proven, and
    /// neither holds the other for every chain, so a chain checks both.
    fn exclusion(&self, sphere: &ReachableSphere, p: DVec3) -> Option<(DVec3, f64, f64)> {
        if self.is_chain() && !sphere.contains(p) {
            return Some((sphere.centre, 0.0, sphere.radius));
        }
        let (r_min, r_max) = self.slack_shell();
        let s = self.shoulder();
        let d = p.distance(s);
        (!(r_min <= d && d <= r_max)).then_some((s, r_min.max(0.0), r_max))
    }

    /// The shell widened by a rounding-level slack (1e-12 of the total length), so that points
    /// computed by [`Arm::end_effector`] on the shell's boundary still count as reachable.
    fn slack_shell(&self) -> (f64, f64) {
        let (r_min, r_max) = self.reachable_shell();
        let slack = crate::reachable::SLACK * self.total_length();
        (r_min - slack, r_max + slack)
    }

    /// Whether the end effector can be put at `p`. False for a non-finite `p`.
    ///
    /// Yaw-pitch arm: whether `p` lies in the reach shell around the shoulder (boundaries
    /// included, with a rounding-level slack of 1e-12 of the total length); **joint limits are
    /// not considered.** Chain: whether `p` is not [`Arm::certainly_unreachable`] and the
    /// reference solver reaches it within the limits from one of a few deterministic starts (as
    /// [`Arm::box_reachable`] does for each of its points); a false answer may be a miss of the
    /// solver near the workspace's boundary.
    pub fn is_reachable(&self, p: DVec3) -> bool {
        if self.certainly_unreachable(p) {
            return false;
        }
        match &self.kind {
            Kind::YawPitch(_) => true,
            Kind::Chain(c) => self.solver_reaches(c, p),
        }
    }

    /// Whether the whole axis-aligned box `[min, max]` is in reach. False when the box is not
    /// finite or `min > max` on some axis.
    ///
    /// Yaw-pitch arm: whether the box lies in the reach shell. Exact when the joints are
    /// unlimited: the distance to the shoulder takes every value between that of the box's
    /// nearest and farthest points, so it checks those two (with the slack of
    /// [`Arm::is_reachable`]). **Joint limits are not considered.**
    ///
    /// Chain: a sampled check that honours the limits. Every point of a 3 x 3 x 3 grid over
    /// the box (its corners, centre and the midpoints of its edges and faces) must be reached
    /// by the damped-least-squares reference ([`reference::solve`], which clamps to the limits)
    /// from at least one of a few deterministic starts within the limits: the limits' midpoint
    /// and a Halton sequence. A point between the samples is not checked, and a false answer
    /// may be a miss of the solver; [`Arm::unreachable_point`] names the point that failed.
    pub fn box_reachable(&self, min: DVec3, max: DVec3) -> bool {
        match &self.kind {
            Kind::YawPitch(a) => a.box_reachable(min, max, self.slack_shell()),
            Kind::Chain(_) => self.unreachable_point(min, max).is_none(),
        }
    }

    /// A point of the box `[min, max]` that [`Arm::box_reachable`] found out of reach, or `None`
    /// when it found every point in reach. Yaw-pitch arm: the box's point nearest to the
    /// shoulder if it is inside the inner shell, else its farthest corner if it is outside the
    /// outer one. Chain: the first sampled point that is [`Arm::certainly_unreachable`], else
    /// the first that no start reached. A box that is not
    /// finite or has `min > max` on some axis has no point in reach: `Some(min)`.
    pub fn unreachable_point(&self, min: DVec3, max: DVec3) -> Option<DVec3> {
        if !(min.is_finite() && max.is_finite() && min.cmple(max).all()) {
            return Some(min);
        }
        match &self.kind {
            Kind::YawPitch(a) => a.unreachable_point(min, max, self.slack_shell()),
            Kind::Chain(c) => {
                let k = BOX_SAMPLES_PER_AXIS;
                let at = |i: usize, lo: f64, hi: f64| lo + (hi - lo) * i as f64 / (k - 1) as f64;
                // The proven bounds on every sample first: a cheap failure to find before any
                // solve.
                let sphere = self.reachable_sphere();
                for ix in 0..k {
                    for iy in 0..k {
                        for iz in 0..k {
                            let p = DVec3::new(
                                at(ix, min.x, max.x),
                                at(iy, min.y, max.y),
                                at(iz, min.z, max.z),
                            );
                            if self.excluded(&sphere, p) {
                                return Some(p);
                            }
                        }
                    }
                }
                for ix in 0..k {
                    for iy in 0..k {
                        for iz in 0..k {
                            let p = DVec3::new(
                                at(ix, min.x, max.x),
                                at(iy, min.y, max.y),
                                at(iz, min.z, max.z),
                            );
                            if !self.solver_reaches(c, p) {
                                return Some(p);
                            }
                        }
                    }
                }
                None
            }
        }
    }

    /// Whether the reference solver reaches `p` from one of the chain's deterministic starts.
    fn solver_reaches(&self, chain: &Chain, p: DVec3) -> bool {
        let params = DlsParams {
            tolerance: 1e-5,
            max_iterations: 500,
            ..DlsParams::default()
        };
        let mut starts = Starts::new(chain.limits());
        (0..REACH_STARTS).any(|k| reference::solve(self, starts.get(k), p, &params).is_ok())
    }

    /// A posture within the joint limits that puts the end effector within `tolerance` of
    /// `target`: for instance a home posture over the work space's centre, without writing
    /// forward kinematics by hand. Deterministic: the same arm, target and tolerance give the
    /// same angles, to the bit.
    ///
    /// The damped-least-squares reference ([`reference::solve`], which clamps every iterate to
    /// the limits, at most 500 iterations) runs from each of 16 deterministic starts: the
    /// limits' midpoint, then a Halton sequence over the limits (as [`Arm::box_reachable`]
    /// uses). A yaw-pitch arm without limits draws its starts from `[-pi, pi]` per joint.
    ///
    /// Of the solutions found, it returns the one farthest from the limits: the largest
    /// smallest margin `min(theta - lo, hi - theta)` over the joints that can move, in radians,
    /// ties going to the earlier start. The first success (from the midpoint) may well end
    /// pressed against a limit where the solver clamped it; a margin in radians is how far
    /// [`HomePostures`](crate::HomePostures) can spread around the posture before a limit
    /// clips it. Without limits every solution ties, and the first is returned.
    ///
    /// ```
    /// use kinematics::{Arm, DVec3};
    ///
    /// let arm = Arm::paper_five_joint();
    /// let target = DVec3::new(0.5, 0.1, 0.2);
    /// let theta = arm.posture_at(target, 1e-6).unwrap();
    /// assert!(arm.end_effector(&theta).distance(target) < 1e-6);
    /// assert!(arm.posture_at(DVec3::new(2.0, 0.0, 0.3), 1e-6).is_err());
    /// ```
    ///
    /// # Errors
    /// - [`KinematicsError::InvalidValue`]: `target` is not finite, or `tolerance` is not
    ///   finite and `> 0`.
    /// - [`KinematicsError::Unreachable`]: `target` is [`Arm::certainly_unreachable`] (no
    ///   solve is tried).
    /// - [`KinematicsError::NoPosture`]: no start converged to within `tolerance`; the error
    ///   names the point and how close the best attempt ended.
    pub fn posture_at(&self, target: DVec3, tolerance: f64) -> Result<Vec<f64>, KinematicsError> {
        if !target.is_finite() {
            return Err(KinematicsError::invalid("target", "finite", target));
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(KinematicsError::invalid(
                "tolerance",
                "finite and > 0",
                tolerance,
            ));
        }
        let sphere = self.reachable_sphere();
        if let Some((centre, r_min, r_max)) = self.exclusion(&sphere, target) {
            return Err(KinematicsError::Unreachable {
                point: target,
                centre,
                r_min,
                r_max,
            });
        }
        let params = DlsParams {
            tolerance,
            max_iterations: 500,
            ..DlsParams::default()
        };
        let unlimited;
        let limits = match self.joint_limits() {
            Some(l) => l,
            None => {
                unlimited = vec![[-PI, PI]; self.joint_count()];
                &unlimited
            }
        };
        let mut starts = Starts::new(limits);
        let mut best: Option<(f64, Vec<f64>)> = None;
        let mut closest = f64::INFINITY;
        for k in 0..POSTURE_STARTS {
            match reference::solve(self, starts.get(k), target, &params) {
                Ok(theta) => {
                    let margin = self.limit_margin(&theta);
                    if best.as_ref().is_none_or(|(m, _)| margin > *m) {
                        best = Some((margin, theta));
                    }
                }
                Err(KinematicsError::DidNotConverge { residual, .. }) => {
                    closest = closest.min(residual);
                }
                Err(e) => return Err(e),
            }
        }
        best.map(|(_, theta)| theta)
            .ok_or(KinematicsError::NoPosture {
                point: target,
                tolerance,
                closest,
                starts: POSTURE_STARTS,
            })
    }

    /// The smallest distance in radians from an angle to its limits over the joints that can
    /// move (`lo < hi`); infinite without limits or moving joints.
    fn limit_margin(&self, theta: &[f64]) -> f64 {
        self.joint_limits().map_or(f64::INFINITY, |limits| {
            limits
                .iter()
                .zip(theta)
                .filter(|(l, _)| l[0] < l[1])
                .map(|(&[lo, hi], &t)| (t - lo).min(hi - t))
                .fold(f64::INFINITY, f64::min)
        })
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
mod tests;
