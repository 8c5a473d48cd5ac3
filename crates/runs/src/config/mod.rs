//! Configs: one TOML file per setup (`configs/*.toml`), parsed strictly and validated whole.

use std::path::{Path, PathBuf};

use glam::DVec3;
use kinematics::{Arm, PostureSampler};
use serde::{Deserialize, Serialize};
use simulated_world::WorkSpace;
use som_lattice::Lattice;
use stereo_vision::{StereoDescription, StereoPair};
use visuomotor::LearningParams;

mod body;
mod parse;

pub use body::{ArmConfig, PostureConfig};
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
    /// inside both cameras' views, no camera inside the work space, the tool pickup inside the run.
    pub fn validate(self, path: &Path) -> Result<Setup, ConfigError> {
        let invalid = |field: &str, message: String| ConfigError::Invalid {
            path: path.to_owned(),
            field: field.to_owned(),
            message,
        };
        if self.name.trim().is_empty() {
            return Err(invalid(
                "name",
                "must not be empty (a short name such as \"redundant-5dof\")".into(),
            ));
        }
        if self.name.chars().any(char::is_control) {
            return Err(invalid(
                "name",
                "must be one line of printable characters".into(),
            ));
        }
        if self.trials == 0 || self.trials > MAX_TRIALS {
            return Err(invalid(
                "trials",
                format!("must be 1 ..= {MAX_TRIALS}, got {}", self.trials),
            ));
        }
        let description = self
            .arm
            .description()
            .map_err(|(field, message)| invalid(&field, message))?;
        let arm = Arm::new(description).map_err(|e| {
            let (field, message) = kinematics_field("arm", &e);
            invalid(&field, message)
        })?;
        let lengths_field = if arm.is_chain() {
            "arm.joints"
        } else {
            "arm.link_lengths"
        };
        if !arm.total_length().is_finite() {
            return Err(invalid(
                lengths_field,
                "the links must add up to a finite length".into(),
            ));
        }
        if arm.joint_count() > MAX_JOINTS {
            return Err(invalid(
                lengths_field,
                format!(
                    "at most {} links ({MAX_JOINTS} joints), got {}",
                    MAX_JOINTS - 1,
                    arm.joint_count() - 1
                ),
            ));
        }
        self.work_space.validate().map_err(|e| {
            invalid(
                &format!("work_space.min[{0}] / max[{0}]", e.axis),
                format!(
                    "expected finite numbers with min < max, got {} / {}",
                    e.min, e.max
                ),
            )
        })?;
        let centre = self.work_space.centre();
        let postures = self
            .postures
            .sampler(&arm, centre)
            .map_err(|(field, message)| invalid(&field, message))?;
        let eyes = StereoPair::from_description(&self.cameras).map_err(|e| match e {
            stereo_vision::VisionError::Camera { side, source } => {
                invalid(&format!("cameras.{side}"), source.to_string())
            }
            stereo_vision::VisionError::Retina { field, message } => invalid(&field, message),
            e => invalid("cameras", e.to_string()),
        })?;
        let lattice = Lattice::new(&self.lattice.shape)
            .map_err(|e| invalid("lattice.shape", e.to_string()))?;
        if lattice.len() > MAX_NEURONS {
            return Err(invalid(
                "lattice.shape",
                format!(
                    "at most {MAX_NEURONS} neurons, got {:?} = {}",
                    self.lattice.shape,
                    lattice.len()
                ),
            ));
        }
        let numbers = lattice.len() * (4 + 5 * arm.joint_count());
        if numbers > MAX_MAP_NUMBERS {
            return Err(invalid(
                "lattice.shape",
                format!(
                    "the map would hold {numbers} numbers ({} neurons x (4 + 5 x {} joints)); at most {MAX_MAP_NUMBERS}",
                    lattice.len(),
                    arm.joint_count()
                ),
            ));
        }
        self.learning.validate().map_err(|e| {
            let (field, message) = visuomotor_field("learning", e);
            invalid(&field, message)
        })?;
        if self.learning.a_init_scale > MAX_A_INIT_SCALE {
            return Err(invalid(
                "learning.a_init_scale",
                format!(
                    "a finite number in (0, {MAX_A_INIT_SCALE:e}], got {:?}",
                    self.learning.a_init_scale
                ),
            ));
        }

        let (lo, hi) = (self.work_space.min_corner(), self.work_space.max_corner());
        let in_reach = |arm: &Arm, field: &str, what: &str| {
            if arm.is_chain() {
                return match arm.unreachable_point(lo, hi) {
                    None => Ok(()),
                    Some(p) => Err(invalid(
                        field,
                        format!(
                            "the point {p:.4} of the box {lo} .. {hi} is out of the reach of the \
                             arm{what} within its joint limits (no posture found that puts the \
                             end effector there); accepted: a box whose every point the arm \
                             reaches"
                        ),
                    )),
                };
            }
            if arm.box_in_reach(lo, hi) {
                return Ok(());
            }
            let (r_min, r_max) = arm.reach_shell();
            Err(invalid(
                field,
                format!(
                    "the box {lo} .. {hi} is not inside the reach of the arm{what} \
                     ({r_min:.3} .. {r_max:.3} m from the shoulder at {:.4}); accepted: a box \
                     whose every point is within that distance",
                    arm.shoulder()
                ),
            ))
        };
        in_reach(&arm, "work_space", "")?;
        let (pl, pr) = (eyes.left.position(), eyes.right.position());
        if pl == pr {
            return Err(invalid(
                "cameras.right.position",
                format!(
                    "the two cameras must stand apart (a stereo baseline > 0), both are at {pl}"
                ),
            ));
        }
        for (name, p) in [
            ("cameras.left.position", pl),
            ("cameras.right.position", pr),
        ] {
            if p.cmpge(lo).all() && p.cmple(hi).all() {
                return Err(invalid(
                    name,
                    format!(
                        "the camera at {p} is inside the work space {lo} .. {hi}; accepted: \
                         a position outside it"
                    ),
                ));
            }
        }
        if let Err((point, err)) = eyes.sees_box(lo, hi, VIEW_SAMPLES_PER_AXIS) {
            return Err(invalid(
                "work_space",
                format!(
                    "the point {point:.4} of the work space is not seen by both cameras: {err}; \
                     accepted: a box every corner and sampled interior point of which images \
                     on both retinas"
                ),
            ));
        }
        if let Some(tool) = &self.tool {
            if tool.at_trial >= self.trials {
                return Err(invalid(
                    "tool.at_trial",
                    format!(
                        "must be inside the run (0 ..= trials - 1 = {}), got {}",
                        self.trials - 1,
                        tool.at_trial
                    ),
                ));
            }
            if !tool.extra_fraction.is_finite() {
                return Err(invalid(
                    "tool.extra_fraction",
                    format!("must be a finite number, got {:?}", tool.extra_fraction),
                ));
            }
            let tooled = arm
                .with_tool(tool.extra_fraction * arm.total_length())
                .map_err(|e| invalid("tool.extra_fraction", e.to_string()))?;
            in_reach(&tooled, "tool.extra_fraction", " with the tool")?;
        }
        let setup = Setup {
            config: self,
            arm,
            postures,
            eyes,
            lattice,
        };
        if let Some(drift) = &setup.config.drift {
            setup.validate_drift(drift, &invalid, &in_reach)?;
        }
        Ok(setup)
    }
}

/// The field of a kinematics error under `table` (`arm.link_lengths[1]`) and what it says.
fn kinematics_field(table: &str, e: &kinematics::KinematicsError) -> (String, String) {
    use kinematics::KinematicsError as K;
    match e {
        K::InvalidValue {
            field,
            expected,
            got,
        } => (
            format!("{table}.{field}"),
            format!("must be {expected}, got {got}"),
        ),
        K::WrongLength {
            field,
            expected,
            got,
        } => (
            format!("{table}.{field}"),
            format!("must have {expected} entries, got {got}"),
        ),
        e => (table.to_owned(), e.to_string()),
    }
}

/// The field of a visuomotor error (it names it from the top: `learning.t_max`) and what it says.
fn visuomotor_field(table: &str, e: visuomotor::VisuomotorError) -> (String, String) {
    match e {
        visuomotor::VisuomotorError::Invalid {
            field,
            expected,
            got,
        } => {
            let field = if field.starts_with(table) {
                field
            } else {
                format!("{table}.{field}")
            };
            (field, format!("expected {expected}, got {got}"))
        }
        e => (table.to_owned(), e.to_string()),
    }
}

impl Setup {
    fn validate_drift(
        &self,
        drift: &Drift,
        invalid: &dyn Fn(&str, String) -> ConfigError,
        in_reach: &dyn Fn(&Arm, &str, &str) -> Result<(), ConfigError>,
    ) -> Result<(), ConfigError> {
        let trials = self.config.trials;
        if drift.from_trial >= trials {
            return Err(invalid(
                "drift.from_trial",
                format!(
                    "must be inside the run (0 ..= trials - 1 = {}), got {}",
                    trials - 1,
                    drift.from_trial
                ),
            ));
        }
        if drift.over_trials == 0 || drift.over_trials > trials - drift.from_trial {
            return Err(invalid(
                "drift.over_trials",
                format!(
                    "must be 1 ..= trials - from_trial = {}, got {}",
                    trials - drift.from_trial,
                    drift.over_trials
                ),
            ));
        }
        let turn = drift.camera_turn_deg;
        if !turn.is_finite() || turn.abs() > MAX_CAMERA_TURN_DEG {
            return Err(invalid(
                "drift.camera_turn_deg",
                format!(
                    "must be a number in [-{MAX_CAMERA_TURN_DEG}, {MAX_CAMERA_TURN_DEG}] degrees, got {turn:?}"
                ),
            ));
        }
        let rise = drift.base_height_fraction;
        if !rise.is_finite() {
            return Err(invalid(
                "drift.base_height_fraction",
                format!("must be a finite number, got {rise:?}"),
            ));
        }
        // The world at the drift's end and on the way there (with the tool, if any).
        let (lo, hi) = self.work_space_corners();
        for fraction in DRIFT_CHECKS {
            let mut arm = self
                .drifted_arm(drift, fraction)
                .map_err(|e| invalid("drift.base_height_fraction", e.to_string()))?;
            if let Some(tool) = &self.config.tool {
                arm = arm
                    .with_tool(tool.extra_fraction * self.arm.total_length())
                    .map_err(|e| invalid("drift.base_height_fraction", e.to_string()))?;
            }
            in_reach(&arm, "drift.base_height_fraction", " during the drift")?;
            let eyes = self
                .drifted_eyes(drift, fraction)
                .map_err(|e| invalid("drift.camera_turn_deg", e.to_string()))?;
            if let Err((point, err)) = eyes.sees_box(lo, hi, VIEW_SAMPLES_PER_AXIS) {
                return Err(invalid(
                    "drift.camera_turn_deg",
                    format!(
                        "after {:.0}% of the turn, the point {point} of the work space is not \
                         seen by both cameras: {err}; accepted: a turn that keeps the whole box \
                         in view",
                        100.0 * fraction
                    ),
                ));
            }
        }
        Ok(())
    }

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

    /// The arm as it is when trial `t` runs: the base moved by the drift so far, and the tool
    /// from `tool.at_trial` on.
    pub fn arm_at(&self, t: u64) -> Arm {
        let arm = match &self.config.drift {
            Some(drift) if t >= drift.from_trial => self
                .drifted_arm(drift, drift.fraction_at(t))
                .expect("validated at the drift's end; the base height moves linearly"),
            _ => self.arm.clone(),
        };
        match &self.config.tool {
            Some(tool) if t >= tool.at_trial => arm
                .with_tool(tool.extra_fraction * self.arm.total_length())
                .expect("validated"),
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
