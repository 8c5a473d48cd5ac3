//! The `[arm]` and `[postures]` tables: which arm, and where its neurons' postures start.
//!
//! An arm is written in one of three forms, and every form ends as a [`kinematics::Arm`]:
//! - the paper's yaw-and-pitch arm: `base_height`, `link_lengths`, optional `joint_limits`;
//! - a URDF file: `urdf` (a path relative to the config's directory), `base_link`, `tip_link`;
//!   when the config is read, the file's chain between the two links is written out in the
//!   third form (with `source` naming the file and its SHA-256), so that a config, and a map's
//!   copy of it, never needs the file again;
//! - a serial chain written out: `joints` (`[[arm.joints]]` with `name`, `origin`, `axis`,
//!   `limits`), `tip`, optional `base` (see [`kinematics::ChainDescription`]).
//!
//! Initial postures are either convex ones of the yaw-and-pitch arm (`yaw`, `shoulder`, `bend`:
//! the paper's) or, for any arm with limits, uniform within `spread` radians of a `home` posture
//! and within the limits (`home` defaults to a posture whose tip is at the work space's centre:
//! [`default_home`]).

use std::path::Path;

use kinematics::{
    ArmDescription, ChainDescription, Frame, HomePostures, JointDescription, PostureSampler,
    YawPitchDescription,
};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The `[arm]` table, in one of three forms: a yaw-and-pitch arm (`base_height`,
/// `link_lengths`), a URDF chain (`urdf`, `base_link`, `tip_link`) or joints written out
/// (`[[arm.joints]]`, `[arm.tip]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// Yaw-and-pitch arm: the shoulder's height above the base, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_height: Option<f64>,
    /// Yaw-and-pitch arm: the link lengths, shoulder first, metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_lengths: Option<Vec<f64>>,
    /// Yaw-and-pitch arm: optional `[lo, hi]` per joint, radians.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_limits: Option<Vec<[f64; 2]>>,
    /// URDF: the file, relative to the config's directory (read once, when the config is).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub urdf: Option<String>,
    /// URDF: the link the chain starts from (placed at the world's origin, or at `base`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_link: Option<String>,
    /// URDF: the link whose origin is the end effector.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
    /// Chain (or URDF): where the chain's root sits in the world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<Frame>,
    /// Chain: the revolute joints, root first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<Vec<JointDescription>>,
    /// Chain: the end effector's frame relative to the last joint's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<Frame>,
    /// Chain: where it was read from (written when a URDF is resolved; informative only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// The `[postures]` table: convex postures (`yaw`, `shoulder`, `bend`) or a home posture and a
/// spread (`home`, `spread`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureConfig {
    /// Convex: `[lo, hi]` of the base yaw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw: Option<[f64; 2]>,
    /// Convex: `[lo, hi]` of the shoulder's elevation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shoulder: Option<[f64; 2]>,
    /// Convex: `[lo, hi]` of every relative bend, on one side of zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend: Option<[f64; 2]>,
    /// Home: the posture the starts spread around (default: a posture within the limits whose
    /// tip is at the work space's centre, computed when the config is loaded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub home: Option<Vec<f64>>,
    /// Home: how far each joint may start from `home`, radians (clipped to the limits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spread: Option<f64>,
}

/// A field at fault and what is wrong with it.
pub(super) type Problem = (String, String);

fn problem(field: &str, message: impl Into<String>) -> Problem {
    (field.to_owned(), message.into())
}

const FORMS: &str = "write the arm in one form: `base_height` and `link_lengths` (the paper's \
                     yaw-and-pitch arm), `urdf` with `base_link` and `tip_link`, or `joints` \
                     with `tip` (a serial chain)";

impl ArmConfig {
    /// Replaces a `urdf` reference by the chain it names, read with `read` (a path relative to
    /// the config's directory in, the file's text out).
    pub(super) fn resolve_urdf(
        &mut self,
        read: &dyn Fn(&Path) -> std::io::Result<String>,
    ) -> Result<(), Problem> {
        let Some(file) = self.urdf.take() else {
            for (name, given) in [
                ("arm.base_link", self.base_link.is_some()),
                ("arm.tip_link", self.tip_link.is_some()),
            ] {
                if given {
                    return Err(problem(name, "only goes with `urdf` (the file to read)"));
                }
            }
            return Ok(());
        };
        if self.joints.is_some() || self.tip.is_some() {
            return Err(problem(
                "arm.urdf",
                format!("{FORMS}; got `urdf` and `joints`"),
            ));
        }
        let (Some(base_link), Some(tip_link)) = (self.base_link.take(), self.tip_link.take())
        else {
            return Err(problem(
                "arm.urdf",
                "needs `base_link` and `tip_link`: the links the chain runs between",
            ));
        };
        let text = read(Path::new(&file))
            .map_err(|e| problem("arm.urdf", format!("cannot read {file}: {e}")))?;
        let chain = kinematics::urdf::chain_from_urdf(&text, &base_link, &tip_link)
            .map_err(|e| problem("arm.urdf", format!("{file}: {e}")))?;
        let digest = Sha256::digest(text.as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        let base = self.base.take();
        self.joints = Some(chain.joints);
        self.tip = Some(chain.tip);
        self.base = base.or((chain.base != Frame::default()).then_some(chain.base));
        self.source = Some(format!("{file} ({base_link} -> {tip_link}), sha256 {hex}"));
        Ok(())
    }

    /// The description of the arm this table writes (after [`ArmConfig::resolve_urdf`]).
    pub(super) fn description(&self) -> Result<ArmDescription, Problem> {
        let yaw_pitch = self.base_height.is_some() || self.link_lengths.is_some();
        let chain = self.joints.is_some() || self.tip.is_some();
        match (yaw_pitch, chain) {
            (true, true) => Err(problem(
                "arm",
                format!("{FORMS}; got both `link_lengths` and `joints`"),
            )),
            (false, false) => Err(problem("arm", format!("{FORMS}; got none of them"))),
            (true, false) => {
                if self.base.is_some() || self.source.is_some() {
                    return Err(problem(
                        "arm.base",
                        "only goes with a chain (`joints`); a yaw-and-pitch arm stands at the origin",
                    ));
                }
                let (Some(base_height), Some(link_lengths)) =
                    (self.base_height, self.link_lengths.clone())
                else {
                    let missing = if self.base_height.is_none() {
                        "base_height"
                    } else {
                        "link_lengths"
                    };
                    return Err(problem(
                        &format!("arm.{missing}"),
                        "missing: a yaw-and-pitch arm needs `base_height` and `link_lengths`",
                    ));
                };
                Ok(ArmDescription::YawPitch(YawPitchDescription {
                    base_height,
                    link_lengths,
                    joint_limits: self.joint_limits.clone(),
                }))
            }
            (false, true) => {
                if self.joint_limits.is_some() {
                    return Err(problem(
                        "arm.joint_limits",
                        "a chain's limits are each joint's `limits`",
                    ));
                }
                let (Some(joints), Some(tip)) = (self.joints.clone(), self.tip) else {
                    let missing = if self.joints.is_none() {
                        "joints"
                    } else {
                        "tip"
                    };
                    return Err(problem(
                        &format!("arm.{missing}"),
                        "missing: a chain needs `joints` and `tip`",
                    ));
                };
                Ok(ArmDescription::Chain(ChainDescription {
                    base: self.base.unwrap_or_default(),
                    joints,
                    tip,
                }))
            }
        }
    }
}

impl PostureConfig {
    /// The sampler for `arm` (its joint count and limits), validated. A home posture that is
    /// not given is [`default_home`]'s, for the work space's `centre`.
    pub(super) fn sampler(
        &self,
        arm: &kinematics::Arm,
        centre: glam::DVec3,
    ) -> Result<PostureSampler, Problem> {
        let convex = self.yaw.is_some() || self.shoulder.is_some() || self.bend.is_some();
        let home = self.home.is_some() || self.spread.is_some();
        match (convex, home) {
            (true, true) => Err(problem(
                "postures",
                "give either `yaw`, `shoulder` and `bend` (convex postures of a yaw-and-pitch \
                 arm) or `spread` with an optional `home`, not both",
            )),
            (false, false) => Err(problem(
                "postures",
                "give `yaw`, `shoulder` and `bend` (convex postures of a yaw-and-pitch arm) or \
                 `spread` with an optional `home` (postures around a home posture)",
            )),
            (true, false) => {
                if arm.is_chain() {
                    return Err(problem(
                        "postures",
                        "convex postures (`yaw`, `shoulder`, `bend`) are for the yaw-and-pitch \
                         arm; a chain starts around a home posture: give `spread` (and `home`)",
                    ));
                }
                let (Some(yaw), Some(shoulder), Some(bend)) = (self.yaw, self.shoulder, self.bend)
                else {
                    let missing = ["yaw", "shoulder", "bend"]
                        .into_iter()
                        .zip([self.yaw, self.shoulder, self.bend])
                        .find(|(_, v)| v.is_none())
                        .map_or("yaw", |(name, _)| name);
                    return Err(problem(
                        &format!("postures.{missing}"),
                        "missing: convex postures need `yaw`, `shoulder` and `bend`",
                    ));
                };
                let sampler = PostureSampler::new(yaw, shoulder, bend)
                    .map_err(|e| super::validate::kinematics_field("postures", &e))?;
                for (name, [lo, hi]) in [("yaw", yaw), ("shoulder", shoulder), ("bend", bend)] {
                    if lo.abs() > super::MAX_ANGLE || hi.abs() > super::MAX_ANGLE {
                        return Err(problem(
                            &format!("postures.{name}"),
                            format!(
                                "angles in [-{m:.4}, {m:.4}] rad (one turn), got [{lo:?}, {hi:?}]",
                                m = super::MAX_ANGLE
                            ),
                        ));
                    }
                }
                Ok(sampler)
            }
            (false, true) => {
                let Some(limits) = arm.joint_limits() else {
                    return Err(problem(
                        "postures.spread",
                        "postures around a home posture need joint limits: give \
                         `arm.joint_limits`, or convex postures (`yaw`, `shoulder`, `bend`)",
                    ));
                };
                let Some(spread) = self.spread else {
                    return Err(problem(
                        "postures.spread",
                        "missing: how far (radians) each joint may start from `home`",
                    ));
                };
                let home = match &self.home {
                    Some(home) => home.clone(),
                    None => default_home(arm, centre)?,
                };
                HomePostures::within(limits, &home, spread)
                    .map(PostureSampler::Home)
                    .map_err(|e| super::validate::kinematics_field("postures", &e))
            }
        }
    }
}

/// The tolerance of a computed home posture: the tip within this of the work space's centre.
pub const HOME_TOLERANCE_M: f64 = 1e-6;

/// The home posture of an arm whose `[postures]` table gives none: a posture within the limits
/// whose tip is at the work space's `centre`, found by the damped-least-squares reference from
/// deterministic starts, the one farthest from the limits
/// ([`kinematics::Arm::posture_at`]): the same config gives the same home, to the bit.
pub(crate) fn default_home(
    arm: &kinematics::Arm,
    centre: glam::DVec3,
) -> Result<Vec<f64>, Problem> {
    arm.posture_at(centre, HOME_TOLERANCE_M).map_err(|e| {
        problem(
            "postures.home",
            format!(
                "missing, and none could be computed: {e}; give the posture the neurons start \
                 around (one angle per joint, radians, within the limits)"
            ),
        )
    })
}
