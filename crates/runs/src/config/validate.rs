//! Whole-config validation: each value in range, then the parts fitting together, one step per
//! function. Every step answers with the field at fault and what is accepted.

use glam::DVec3;
use kinematics::{Arm, PostureSampler};
use som_lattice::Lattice;
use stereo_vision::{StereoDescription, StereoPair};

use super::{
    Config, DRIFT_CHECKS, Drift, JointOffset, MAX_A_INIT_SCALE, MAX_CAMERA_TURN_DEG,
    MAX_JOINT_OFFSET, MAX_JOINTS, MAX_MAP_NUMBERS, MAX_NEURONS, MAX_TRIALS, Setup, ToolPickup,
    VIEW_SAMPLES_PER_AXIS, offset_arm,
};

/// A field at fault and what is wrong with it (the file is added by [`Config::validate`]).
pub(super) type Invalid = (String, String);

fn invalid(field: &str, message: impl Into<String>) -> Invalid {
    (field.to_owned(), message.into())
}

/// Every check of [`Config::validate`], in the order a reader fixes a config: values, then fits.
pub(super) fn setup(config: Config) -> Result<Setup, Invalid> {
    check_run(&config)?;
    let arm = arm(&config)?;
    config.work_space.validate().map_err(|e| {
        invalid(
            &format!("work_space.min[{0}] / max[{0}]", e.axis),
            format!(
                "expected finite numbers with min < max, got {} / {}",
                e.min, e.max
            ),
        )
    })?;
    let postures: PostureSampler = config.postures.sampler(&arm, config.work_space.centre())?;
    let eyes = eyes(&config.cameras)?;
    let lattice = lattice(&config, &arm)?;
    check_learning(&config)?;
    let corners = (
        config.work_space.min_corner(),
        config.work_space.max_corner(),
    );
    check_in_reach(&arm, corners, "work_space", "")?;
    check_cameras(&eyes, corners)?;
    if let Some(tool) = &config.tool {
        check_tool(tool, config.trials, &arm, corners)?;
    }
    let setup = Setup {
        config,
        arm,
        postures,
        eyes,
        lattice,
    };
    if let Some(drift) = &setup.config.drift {
        check_drift(&setup, drift)?;
    }
    if let Some(offset) = &setup.config.joint_offset {
        check_joint_offset(&setup, offset)?;
    }
    Ok(setup)
}

/// The run's name and length.
fn check_run(config: &Config) -> Result<(), Invalid> {
    if config.name.trim().is_empty() {
        return Err(invalid(
            "name",
            "must not be empty (a short name such as \"redundant-5dof\")",
        ));
    }
    if config.name.chars().any(char::is_control) {
        return Err(invalid("name", "must be one line of printable characters"));
    }
    if config.trials == 0 || config.trials > MAX_TRIALS {
        return Err(invalid(
            "trials",
            format!("must be 1 ..= {MAX_TRIALS}, got {}", config.trials),
        ));
    }
    Ok(())
}

/// The arm the config describes, finite and with at most [`MAX_JOINTS`] joints.
fn arm(config: &Config) -> Result<Arm, Invalid> {
    let arm = Arm::new(config.arm.description()?).map_err(|e| kinematics_field("arm", &e))?;
    let lengths_field = if arm.is_chain() {
        "arm.joints"
    } else {
        "arm.link_lengths"
    };
    if !arm.total_length().is_finite() {
        return Err(invalid(
            lengths_field,
            "the links must add up to a finite length",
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
    Ok(arm)
}

/// The camera pair, with a camera's or the retina's error under its own field.
fn eyes(cameras: &StereoDescription) -> Result<StereoPair, Invalid> {
    StereoPair::from_description(cameras).map_err(|e| match e {
        stereo_vision::VisionError::Camera { side, source } => {
            invalid(&format!("cameras.{side}"), source.to_string())
        }
        stereo_vision::VisionError::Retina { field, message } => (field, message),
        e => invalid("cameras", e.to_string()),
    })
}

/// The lattice, small enough that the map fits in memory.
fn lattice(config: &Config, arm: &Arm) -> Result<Lattice, Invalid> {
    let shape = &config.lattice.shape;
    let lattice = Lattice::new(shape).map_err(|e| invalid("lattice.shape", e.to_string()))?;
    if lattice.len() > MAX_NEURONS {
        return Err(invalid(
            "lattice.shape",
            format!(
                "at most {MAX_NEURONS} neurons, got {shape:?} = {}",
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
    Ok(lattice)
}

/// The learning rule's own checks, and an initial `A` small enough to mean something.
fn check_learning(config: &Config) -> Result<(), Invalid> {
    let learning = &config.learning;
    learning
        .validate()
        .map_err(|e| visuomotor_field("learning", e))?;
    if learning.a_init_scale > MAX_A_INIT_SCALE {
        return Err(invalid(
            "learning.a_init_scale",
            format!(
                "a finite number in (0, {MAX_A_INIT_SCALE:e}], got {:?}",
                learning.a_init_scale
            ),
        ));
    }
    Ok(())
}

/// Every point of the box `(lo, hi)` within the reach of `arm` (`what` says which arm, in words).
fn check_in_reach(
    arm: &Arm,
    (lo, hi): (DVec3, DVec3),
    field: &str,
    what: &str,
) -> Result<(), Invalid> {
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
    if arm.box_reachable(lo, hi) {
        return Ok(());
    }
    let (r_min, r_max) = arm.reachable_shell();
    Err(invalid(
        field,
        format!(
            "the box {lo} .. {hi} is not inside the reach of the arm{what} \
             ({r_min:.3} .. {r_max:.3} m from the shoulder at {:.4}); accepted: a box \
             whose every point is within that distance",
            arm.shoulder()
        ),
    ))
}

/// Two cameras apart, both outside the work space, both seeing all of it.
fn check_cameras(eyes: &StereoPair, (lo, hi): (DVec3, DVec3)) -> Result<(), Invalid> {
    let (pl, pr) = (eyes.left.position(), eyes.right.position());
    if pl == pr {
        return Err(invalid(
            "cameras.right.position",
            format!("the two cameras must stand apart (a stereo baseline > 0), both are at {pl}"),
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
    Ok(())
}

/// The tool pickup inside the run, and the work space still in reach with the tool.
fn check_tool(
    tool: &ToolPickup,
    trials: u64,
    arm: &Arm,
    corners: (DVec3, DVec3),
) -> Result<(), Invalid> {
    if tool.at_trial >= trials {
        return Err(invalid(
            "tool.at_trial",
            format!(
                "must be inside the run (0 ..= trials - 1 = {}), got {}",
                trials - 1,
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
    check_in_reach(&tooled, corners, "tool.extra_fraction", " with the tool")
}

/// The drift inside the run, and the world on the way and at its end still a world the arm
/// reaches and the cameras see (with the tool, if any).
fn check_drift(setup: &Setup, drift: &Drift) -> Result<(), Invalid> {
    check_drift_values(drift, setup.config.trials)?;
    let corners = setup.work_space_corners();
    for fraction in DRIFT_CHECKS {
        let mut arm = setup
            .drifted_arm(drift, fraction)
            .map_err(|e| invalid("drift.base_height_fraction", e.to_string()))?;
        if let Some(tool) = &setup.config.tool {
            arm = arm
                .with_tool(tool.extra_fraction * setup.arm.total_length())
                .map_err(|e| invalid("drift.base_height_fraction", e.to_string()))?;
        }
        check_in_reach(
            &arm,
            corners,
            "drift.base_height_fraction",
            " during the drift",
        )?;
        let eyes = setup
            .drifted_eyes(drift, fraction)
            .map_err(|e| invalid("drift.camera_turn_deg", e.to_string()))?;
        if let Err((point, err)) = eyes.sees_box(corners.0, corners.1, VIEW_SAMPLES_PER_AXIS) {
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

/// The drift's own numbers: its trials inside the run, a finite turn and rise.
fn check_drift_values(drift: &Drift, trials: u64) -> Result<(), Invalid> {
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
    Ok(())
}

/// The joint offset inside the run and on a joint of the arm, and the work space still in reach
/// of the arm with the joint shifted: alone, with the tool (if any), and on the way through the
/// drift and at its end (if any). A yaw-pitch arm's reach ignores its angles, so only a
/// chain's limits can fail it.
fn check_joint_offset(setup: &Setup, offset: &JointOffset) -> Result<(), Invalid> {
    check_joint_offset_values(offset, setup.config.trials, setup.arm.joint_count())?;
    let field = "joint_offset.radians";
    let corners = setup.work_space_corners();
    let mut arms = vec![(setup.arm.clone(), "")];
    if let Some(drift) = &setup.config.drift {
        for fraction in DRIFT_CHECKS {
            let drifted = setup
                .drifted_arm(drift, fraction)
                .map_err(|e| invalid("drift.base_height_fraction", e.to_string()))?;
            arms.push((drifted, " during the drift"));
        }
    }
    for (arm, when) in arms {
        let shifted = offset_arm(&arm, offset).map_err(|e| invalid(field, e.to_string()))?;
        check_in_reach(
            &shifted,
            corners,
            field,
            &format!(" with the joint offset{when}"),
        )?;
        if let Some(tool) = &setup.config.tool {
            let tooled = shifted
                .with_tool(tool.extra_fraction * setup.arm.total_length())
                .map_err(|e| invalid(field, e.to_string()))?;
            check_in_reach(
                &tooled,
                corners,
                field,
                &format!(" with the joint offset and the tool{when}"),
            )?;
        }
    }
    Ok(())
}

/// The joint offset's own numbers: its trial inside the run, a joint of the arm, a finite shift
/// of at most [`MAX_JOINT_OFFSET`] either way.
fn check_joint_offset_values(
    offset: &JointOffset,
    trials: u64,
    joints: usize,
) -> Result<(), Invalid> {
    if offset.at_trial >= trials {
        return Err(invalid(
            "joint_offset.at_trial",
            format!(
                "must be inside the run (0 ..= trials - 1 = {}), got {}",
                trials - 1,
                offset.at_trial
            ),
        ));
    }
    if offset.joint >= joints {
        return Err(invalid(
            "joint_offset.joint",
            format!(
                "must be a joint of the arm, 0 ..= {} (0-based, in the config's joint order), \
                 got {}",
                joints - 1,
                offset.joint
            ),
        ));
    }
    let radians = offset.radians;
    if !radians.is_finite() || radians.abs() > MAX_JOINT_OFFSET {
        return Err(invalid(
            "joint_offset.radians",
            format!(
                "must be a number in [-{MAX_JOINT_OFFSET}, {MAX_JOINT_OFFSET}] radians, got \
                 {radians:?}"
            ),
        ));
    }
    Ok(())
}

/// The field of a kinematics error under `table` (`arm.link_lengths[1]`) and what it says.
pub(super) fn kinematics_field(table: &str, e: &kinematics::KinematicsError) -> (String, String) {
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
