//! Configs: one TOML file per setup (`configs/*.toml`), parsed strictly and validated whole.

use std::path::{Path, PathBuf};

use glam::DVec3;
use kinematics::{Arm, PostureSampler};
use serde::{Deserialize, Serialize};
use simulated_world::WorkSpace;
use som_lattice::Lattice;
use stereo_vision::{StereoDescription, StereoPair};
use visuomotor::LearningParams;

mod arm;
mod parse;
mod validate;

pub use arm::{ArmConfig, PostureConfig};
pub use parse::{ParseProblem, edit_distance, nearest};

/// A whole experimental setup: the world, the map and how it learns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// A short name, used in output file rows.
    pub name: String,
    /// Learning trials per run.
    pub trials: u64,
    /// The arm: the paper's yaw-and-pitch arm, a URDF file's chain or a chain written out.
    pub arm: ArmConfig,
    /// The random postures the neurons start from: convex ones, or around a home posture.
    pub postures: PostureConfig,
    /// The two cameras.
    pub cameras: StereoDescription,
    /// The box of targets.
    pub work_space: WorkSpace,
    /// The Kohonen lattice.
    pub lattice: LatticeConfig,
    /// The learning rule and its schedules.
    pub learning: LearningParams,
    /// A sudden tool pickup during the run (the paper's trial-7000 perturbation).
    #[serde(default)]
    pub tool: Option<ToolPickup>,
    /// A slow change of the world after training (claim C10).
    #[serde(default)]
    pub drift: Option<Drift>,
    /// A joint's zero shifted during the run: the body changes under the learner. Left out of
    /// a serialized config when there is none, so that a config without it writes as before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_offset: Option<JointOffset>,
}

/// The lattice of neurons.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeConfig {
    /// Side lengths, e.g. `[7, 12, 4]`.
    pub shape: Vec<usize>,
}

/// The last link grows by `extra_length` metres before trial `at_trial` runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolPickup {
    /// The first trial run with the tool.
    pub at_trial: u64,
    /// How much longer the last link gets, as a fraction of the arm's total link length.
    pub extra_fraction: f64,
}

/// A slow miscalibration (claim C10): from trial `from_trial` on, over `over_trials` trials, one
/// camera turns linearly about its own vertical axis (a pan: the rotation axis is the camera's up
/// direction through its centre) and the arm's base moves up or down; after that the world stays
/// as the drift left it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drift {
    /// The first trial run in a drifted world.
    pub from_trial: u64,
    /// The trials the drift takes (at least 1); trial `from_trial + over_trials - 1` sees all of it.
    pub over_trials: u64,
    /// The camera that turns.
    #[serde(default)]
    pub camera: Eye,
    /// Its total turn about its own vertical axis (its up direction), degrees (right-hand rule).
    #[serde(default)]
    pub camera_turn_deg: f64,
    /// The total change of the base height, as a fraction of the arm's total link length.
    #[serde(default)]
    pub base_height_fraction: f64,
    /// Learning is switched off from `from_trial` on: the map only reaches (the control run).
    #[serde(default)]
    pub freeze: bool,
}

/// A joint whose zero is shifted: from trial `at_trial` on, the commanded angle `theta` of joint
/// `joint` turns it to `theta + radians` ([`kinematics::Arm::with_joint_offset`]). The joint
/// limits are commanded angles and stay as they are; the cameras do not change.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointOffset {
    /// The first trial run with the shifted joint.
    pub at_trial: u64,
    /// The joint, 0-based in the config's joint order: for the yaw-and-pitch arm 0 is the yaw,
    /// 1 the shoulder's elevation and 2.. the bends; for a chain, `[[arm.joints]]` in order (a
    /// URDF's from `base_link` to `tip_link`).
    pub joint: usize,
    /// The shift of its zero, radians, positive in the sense of the joint's angle; at most
    /// [`MAX_JOINT_OFFSET`] either way.
    pub radians: f64,
}

/// One camera of the pair.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Eye {
    /// `cameras.left`.
    #[default]
    Left,
    /// `cameras.right`.
    Right,
}

/// The fractions of a drift at which validation checks reach and views (the end included).
const DRIFT_CHECKS: [f64; 4] = [0.25, 0.5, 0.75, 1.0];

/// The largest `drift.camera_turn_deg` accepted, degrees.
pub const MAX_CAMERA_TURN_DEG: f64 = 90.0;

/// The largest `|joint_offset.radians|` accepted, radians (about 29 degrees): a slipped or
/// miscalibrated joint, a change of the body for the learner to notice and follow, not a new
/// body to learn from scratch.
pub const MAX_JOINT_OFFSET: f64 = 0.5;

impl Drift {
    /// How much of the drift is in place when trial `t` runs: 0 before `from_trial`, then
    /// `(t - from_trial + 1) / over_trials` up to 1.
    pub fn fraction_at(&self, t: u64) -> f64 {
        if t < self.from_trial {
            0.0
        } else {
            ((t - self.from_trial + 1) as f64 / self.over_trials as f64).min(1.0)
        }
    }

    /// Whether the world changes when trial `t` runs (the drift moves on).
    pub fn moves_at(&self, t: u64) -> bool {
        t >= self.from_trial && t - self.from_trial < self.over_trials
    }

    /// Whether learning is off when trial `t` runs.
    pub fn frozen_at(&self, t: u64) -> bool {
        self.freeze && t >= self.from_trial
    }
}

/// A config that cannot be used, with the file and the field at fault.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{path}: cannot read")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not valid TOML for a config (syntax, types, unknown or missing fields).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The line, the field, what is wrong and the nearest accepted name, in one line.
        message: String,
        /// The parser's error itself.
        problem: Box<ParseProblem>,
    },
    /// A value is out of range or the parts do not fit together.
    #[error("{path}: {field}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field at fault.
        field: String,
        /// What is wrong and what is accepted.
        message: String,
    },
}

/// A validated config and the world objects built from it.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The config as read.
    pub config: Config,
    /// The arm.
    pub arm: Arm,
    /// The sampler of the neurons' initial postures.
    pub postures: PostureSampler,
    /// The camera pair.
    pub eyes: StereoPair,
    /// The lattice.
    pub lattice: Lattice,
}

/// At most this many trials in a config: `vmc train` and `vmc reproduce` keep two numbers per
/// trial in memory (1.6 GB at the cap). Longer runs: `vmc soak`, which keeps none.
pub const MAX_TRIALS: u64 = 100_000_000;
/// At most this many neurons (lattice nodes).
pub const MAX_NEURONS: usize = 1_000_000;
/// At most this many numbers in the map (`neurons * (4 + 5 n)`, 800 MB as `f64`).
pub const MAX_MAP_NUMBERS: usize = 100_000_000;
/// At most this many joints (links + 1).
pub const MAX_JOINTS: usize = 64;
/// Posture bounds lie in `[-MAX_ANGLE, MAX_ANGLE]` radians (one turn either way).
pub const MAX_ANGLE: f64 = std::f64::consts::TAU;
/// `learning.a_init_scale` at most this (radians per retina unit): larger initial `A` make the
/// first fine moves meaningless and risk overflow.
pub const MAX_A_INIT_SCALE: f64 = 1e6;
/// Interior sample points per axis of the work space checked against both cameras' views
/// (besides its eight corners).
pub const VIEW_SAMPLES_PER_AXIS: usize = 5;

impl Config {
    /// Reads, parses and validates a config file (and the URDF file it names, relative to it).
    pub fn load(path: &Path) -> Result<Setup, ConfigError> {
        Self::parse(&read_file(path)?, path)
    }

    /// Parses and validates a config from text; `path` names it in errors, and a URDF file it
    /// names is read relative to `path`'s directory.
    pub fn parse(text: &str, path: &Path) -> Result<Setup, ConfigError> {
        let dir = path.parent().unwrap_or(Path::new("")).to_owned();
        Self::parse_with(text, path, &|file| std::fs::read_to_string(dir.join(file)))
    }

    /// [`Config::parse`] with the files a config names (its URDF) read by `read`, which gets the
    /// path as written in the config.
    pub fn parse_with(
        text: &str,
        path: &Path,
        read: &dyn Fn(&Path) -> std::io::Result<String>,
    ) -> Result<Setup, ConfigError> {
        let mut config: Config = parse_file(text, path)?;
        config
            .arm
            .resolve_urdf(read)
            .map_err(|(field, message)| ConfigError::Invalid {
                path: path.to_owned(),
                field,
                message,
            })?;
        config.validate(path)
    }

    /// Checks every value and that the parts fit: the work space inside the arm's reach and
    /// inside both cameras' views, no camera inside the work space, the tool pickup, the drift
    /// and the joint offset inside the run (and the work space still in reach after them).
    pub fn validate(self, path: &Path) -> Result<Setup, ConfigError> {
        validate::setup(self).map_err(|(field, message)| ConfigError::Invalid {
            path: path.to_owned(),
            field,
            message,
        })
    }
}

impl Setup {
    fn drifted_arm(
        &self,
        drift: &Drift,
        fraction: f64,
    ) -> Result<Arm, kinematics::KinematicsError> {
        let rise = fraction * drift.base_height_fraction * self.arm.total_length();
        self.arm.with_base_height(self.arm.base_height() + rise)
    }

    fn drifted_eyes(
        &self,
        drift: &Drift,
        fraction: f64,
    ) -> Result<StereoPair, stereo_vision::VisionError> {
        let angle = (fraction * drift.camera_turn_deg).to_radians();
        // A pan: about the camera's own up axis, so the camera keeps its up direction and roll.
        let turn = |c: &stereo_vision::Camera| c.perturbed(c.up(), angle, DVec3::ZERO);
        let (left, right) = match drift.camera {
            Eye::Left => (turn(&self.eyes.left)?, self.eyes.right.clone()),
            Eye::Right => (self.eyes.left.clone(), turn(&self.eyes.right)?),
        };
        Ok(StereoPair {
            left,
            right,
            retina: self.eyes.retina,
        })
    }

    /// The arm as it is when trial `t` runs: the base moved by the drift so far, the tool from
    /// `tool.at_trial` on, and the joint's zero shifted from `joint_offset.at_trial` on.
    pub fn arm_at(&self, t: u64) -> Arm {
        let arm = match &self.config.drift {
            Some(drift) if t >= drift.from_trial => self
                .drifted_arm(drift, drift.fraction_at(t))
                .expect("validated at the drift's end; the base height moves linearly"),
            _ => self.arm.clone(),
        };
        let arm = match &self.config.tool {
            Some(tool) if t >= tool.at_trial => arm
                .with_tool(tool.extra_fraction * self.arm.total_length())
                .expect("validated"),
            _ => arm,
        };
        match &self.config.joint_offset {
            Some(offset) if t >= offset.at_trial => offset_arm(&arm, offset).expect("validated"),
            _ => arm,
        }
    }

    /// The cameras as they are when trial `t` runs (one turned by the drift so far).
    pub fn eyes_at(&self, t: u64) -> StereoPair {
        match &self.config.drift {
            Some(drift) if t >= drift.from_trial => self
                .drifted_eyes(drift, drift.fraction_at(t))
                .expect("a finite turn of a valid camera is valid"),
            _ => self.eyes.clone(),
        }
    }

    /// Whether the world (arm or cameras) changes when trial `t` runs.
    pub fn world_changes_at(&self, t: u64) -> bool {
        self.config.tool.is_some_and(|tool| tool.at_trial == t)
            || self.config.drift.is_some_and(|d| d.moves_at(t))
            || self.config.joint_offset.is_some_and(|o| o.at_trial == t)
    }

    /// Whether learning is switched off when trial `t` runs (a frozen drift run).
    pub fn frozen_at(&self, t: u64) -> bool {
        self.config.drift.is_some_and(|d| d.frozen_at(t))
    }

    /// The work space's corners.
    pub fn work_space_corners(&self) -> (DVec3, DVec3) {
        (
            self.config.work_space.min_corner(),
            self.config.work_space.max_corner(),
        )
    }
}

/// `arm` with the joint offset's joint shifted.
fn offset_arm(arm: &Arm, offset: &JointOffset) -> Result<Arm, kinematics::KinematicsError> {
    arm.with_joint_offset(offset.joint, offset.radians)
}

/// Parses a TOML file's `text` into any strict serde type `T`, with the errors of a config: the
/// line, the field path and the nearest accepted name; `path` only names the file in errors.
/// Other config files (a baseline learner's) are read with it.
pub fn parse_file<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
) -> Result<T, ConfigError> {
    parse::parse(text).map_err(|(message, problem)| ConfigError::Parse {
        path: path.to_owned(),
        message,
        problem: Box::new(problem),
    })
}

/// Reads a file for [`parse_file`]; an error names it.
pub fn read_file(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_owned(),
        source,
    })
}
