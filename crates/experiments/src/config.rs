//! Configs: one TOML file per setup (`configs/*.toml`), parsed strictly and validated whole.

use std::path::{Path, PathBuf};

use glam::DVec3;
use kinematics::{Arm, ArmDescription, PostureSampler};
use serde::{Deserialize, Serialize};
use som_lattice::Lattice;
use stereo_vision::{StereoDescription, StereoPair};
use visuomotor::{LearningParams, WorkSpace};

/// A whole experimental setup: the world, the map and how it learns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// A short name, used in output file rows.
    pub name: String,
    /// Learning trials per run.
    pub trials: u64,
    /// The arm (kinematics conventions: a yaw joint, then pitch joints).
    pub arm: ArmDescription,
    /// The random convex postures the neurons start from.
    pub postures: PostureSampler,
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

/// A config that cannot be used, with the file and the field at fault.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{path}: cannot read: {source}")]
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
        /// What the parser said, with the field.
        message: String,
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
    /// The camera pair.
    pub eyes: StereoPair,
    /// The lattice.
    pub lattice: Lattice,
}

impl Config {
    /// Reads, parses and validates a config file.
    pub fn load(path: &Path) -> Result<Setup, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates a config from text; `path` only names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Setup, ConfigError> {
        let config: Config = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        config.validate(path)
    }

    /// Checks every value and that the parts fit: the work space inside the arm's reach and
    /// inside both cameras' views, no camera inside the work space, the tool pickup inside the run.
    pub fn validate(self, path: &Path) -> Result<Setup, ConfigError> {
        let invalid = |field: &str, message: String| ConfigError::Invalid {
            path: path.to_owned(),
            field: field.to_owned(),
            message,
        };
        if self.name.trim().is_empty() {
            return Err(invalid("name", "must not be empty".into()));
        }
        if self.trials == 0 {
            return Err(invalid("trials", "must be > 0".into()));
        }
        let arm = Arm::new(self.arm.clone()).map_err(|e| invalid("arm", e.to_string()))?;
        self.postures
            .validate()
            .map_err(|e| invalid("postures", e.to_string()))?;
        let eyes = StereoPair::from_description(&self.cameras)
            .map_err(|e| invalid("cameras", e.to_string()))?;
        self.work_space
            .validate()
            .map_err(|e| invalid("work_space", e.to_string()))?;
        let lattice = Lattice::new(&self.lattice.shape)
            .map_err(|e| invalid("lattice.shape", e.to_string()))?;
        self.learning
            .validate()
            .map_err(|e| invalid("learning", e.to_string()))?;

        let (lo, hi) = (self.work_space.min_corner(), self.work_space.max_corner());
        if !arm.box_in_reach(lo, hi) {
            let (r_min, r_max) = arm.reach_shell();
            return Err(invalid(
                "work_space",
                format!(
                    "the box {lo} .. {hi} is not inside the arm's reach \
                     ({r_min:.3} .. {r_max:.3} m from the shoulder at {})",
                    arm.shoulder()
                ),
            ));
        }
        for (name, cam) in [("cameras.left", &eyes.left), ("cameras.right", &eyes.right)] {
            let p = cam.position();
            if p.cmpge(lo).all() && p.cmple(hi).all() {
                return Err(invalid(
                    name,
                    format!("the camera at {p} is inside the work space"),
                ));
            }
        }
        if let Err((point, err)) = eyes.sees_box(lo, hi, 5) {
            return Err(invalid(
                "work_space",
                format!("the point {point} of the work space is not seen by both cameras: {err}"),
            ));
        }
        if let Some(tool) = &self.tool {
            if tool.at_trial >= self.trials {
                return Err(invalid(
                    "tool.at_trial",
                    format!(
                        "must be inside the run (< trials = {}), got {}",
                        self.trials, tool.at_trial
                    ),
                ));
            }
            if !tool.extra_fraction.is_finite() {
                return Err(invalid("tool.extra_fraction", "must be finite".into()));
            }
            arm.with_tool(tool.extra_fraction * arm.total_length())
                .map_err(|e| invalid("tool.extra_fraction", e.to_string()))?;
        }
        Ok(Setup {
            config: self,
            arm,
            eyes,
            lattice,
        })
    }
}

impl Setup {
    /// The arm as it is before trial `t` runs (with the tool from `tool.at_trial` on).
    pub fn arm_at(&self, t: u64) -> Arm {
        match &self.config.tool {
            Some(tool) if t >= tool.at_trial => self
                .arm
                .with_tool(tool.extra_fraction * self.arm.total_length())
                .expect("validated"),
            _ => self.arm.clone(),
        }
    }

    /// The work space's corners.
    pub fn work_space_corners(&self) -> (DVec3, DVec3) {
        (
            self.config.work_space.min_corner(),
            self.config.work_space.max_corner(),
        )
    }
}
