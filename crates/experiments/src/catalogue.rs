//! The catalogue every suite shares and no suite owns: the config files, the names of the
//! variants that several suites read, the builders of those variants (so that two suites that
//! run one variant build it alike), and the checkpoints and schedules they read. A suite imports
//! this module and the suite trait, never another suite; the driver (`reproduce`) names no suite.

use std::path::Path;

use runs::config::{Config, Setup};
use visuomotor::Rule;

use crate::Error;
use crate::study::{SeedSet, Variant, VariantId};

pub(crate) use crate::measures::landmarks;
pub(crate) use crate::measures::pickup_windows::RECOVERED;

/// Loads `configs/name`.
pub fn load(configs: &Path, name: &str) -> Result<Setup, Error> {
    Ok(Config::load(&configs.join(name))?)
}

/// The paper's setup, 5 joints.
pub(crate) const FIVE_JOINT_CONFIG: &str = "redundant-5dof.toml";
/// The 3-joint arm of the comparison.
pub(crate) const THREE_JOINT_CONFIG: &str = "three-link.toml";

/// 5 joints, new rule (with posture paths: Fig. 3).
pub(crate) const NEW_5DOF: VariantId = VariantId::fixed("new-5dof");
/// 5 joints, the predecessors' (old) rule.
pub(crate) const OLD_5DOF: VariantId = VariantId::fixed("old-5dof");
/// 3 joints, new rule.
pub(crate) const NEW_3DOF: VariantId = VariantId::fixed("new-3dof");
/// 3 joints, old rule.
pub(crate) const OLD_3DOF: VariantId = VariantId::fixed("old-3dof");

/// The robust recipe's config: `redundant-5dof.toml` with `[learning.remedies]`.
pub(crate) const ROBUST_CONFIG: &str = "robust-5dof.toml";

/// The adaptive recipe's config: `robust-5dof.toml` with `[learning.remedies.adapt]`.
pub(crate) const ADAPTIVE_CONFIG: &str = "adaptive-5dof.toml";

/// The camera pan's config (C10a).
pub(crate) const CAMERA_DRIFT_CONFIG: &str = "camera-drift.toml";

/// The length of the long runs, in multiples of the config's `trials` (10 000: 200 000).
pub const LONG_FACTOR: u64 = 20;
/// The long runs use the first seeds only (`0 .. 10`).
pub(crate) const LONG_SEEDS: u64 = 10;

/// The setup with a `[tool]` table.
pub(crate) const TOOL_CONFIG: &str = "tool-pickup.toml";

/// New rule, with the tool.
pub(crate) const NEW_TOOL: VariantId = VariantId::fixed("new-5dof-tool");
/// Old rule, with the tool.
pub(crate) const OLD_TOOL: VariantId = VariantId::fixed("old-5dof-tool");

/// Another body of the 5-joint setup: `(name, change, edit)`.
pub(crate) type BodyChange = (VariantId, &'static str, fn(&mut Config));

/// Two other link-length ratios (the same 0.9 m in total), a 7-joint arm and a second camera
/// placement.
pub(crate) const BODIES: [BodyChange; 4] = [
    (
        VariantId::fixed("new-5dof-links-equal"),
        "arm.link_lengths = [0.225, 0.225, 0.225, 0.225]",
        |c| c.arm.link_lengths = Some(vec![0.225; 4]),
    ),
    (
        VariantId::fixed("new-5dof-links-reversed"),
        "arm.link_lengths = [0.15, 0.20, 0.25, 0.30] (growing outward)",
        |c| c.arm.link_lengths = Some(vec![0.15, 0.20, 0.25, 0.30]),
    ),
    (
        VariantId::fixed("new-7dof"),
        "arm.link_lengths = [0.24, 0.20, 0.16, 0.13, 0.10, 0.07] (7 joints, 4 redundant)",
        |c| c.arm.link_lengths = Some(vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07]),
    ),
    (
        VariantId::fixed("new-5dof-cameras-orthogonal"),
        "cameras.left.position = [1.6, 0, 0.75] (in front), cameras.right.position = \
         [0.525, 1.4, 0.75] (to the side): views 90 degrees apart",
        |c| {
            c.cameras.left.position = [1.6, 0.0, 0.75];
            c.cameras.right.position = [0.525, 1.4, 0.75];
        },
    ),
];

/// The shipped robots (URDF arms of the UR5 and Franka Panda families under
/// `configs/robots/`): `(name, config file, what it is)`, each with the paper's rule and the
/// project's learning values.
pub(crate) const ROBOTS: [(VariantId, &str, &str); 2] = [
    (
        VariantId::fixed("new-ur5"),
        "ur5.toml",
        "the UR5-family arm of robots/ur5.urdf (6 joints, 3 redundant), box 0.05 m higher",
    ),
    (
        VariantId::fixed("new-panda"),
        "panda.toml",
        "the Panda-family arm of robots/panda.urdf (7 joints, 4 redundant), box 0.1 m higher",
    ),
];

/// One camera pans (C10a).
pub(crate) const CAMERA_DRIFT: VariantId = VariantId::fixed("new-5dof-camera-drift");
/// The same, learning frozen (C10b).
pub(crate) const CAMERA_DRIFT_FROZEN: VariantId = VariantId::fixed("new-5dof-camera-drift-frozen");
/// The base rises (C10c).
pub(crate) const BASE_DRIFT: VariantId = VariantId::fixed("new-5dof-base-drift");
/// The same, learning frozen (C10d).
pub(crate) const BASE_DRIFT_FROZEN: VariantId = VariantId::fixed("new-5dof-base-drift-frozen");

/// The drift variants (C10): `(name, config file, frozen)`, learning on then frozen per drift.
pub(crate) const DRIFTS: [(VariantId, &str, bool); 4] = [
    (CAMERA_DRIFT, CAMERA_DRIFT_CONFIG, false),
    (CAMERA_DRIFT_FROZEN, CAMERA_DRIFT_CONFIG, true),
    (BASE_DRIFT, "base-drift.toml", false),
    (BASE_DRIFT_FROZEN, "base-drift.toml", true),
];

/// `base` with `edit` applied and validated again, as a variant named `id` of `suite`.
pub fn edited(
    suite: &'static str,
    base: &Setup,
    id: VariantId,
    change: String,
    edit: impl FnOnce(&mut Config),
) -> Result<Variant, Error> {
    let mut config = base.config.clone();
    edit(&mut config);
    // The error names the variant and its change in place of a file.
    let setup = config.validate(Path::new(&format!(
        "{}.toml, variant {id} ({change})",
        base.config.name
    )))?;
    Ok(Variant {
        suites: vec![suite],
        id,
        params: setup.config.learning.clone(),
        setup,
        posture_paths: false,
        change,
        seeds: SeedSet::Reported,
        diagnose: false,
        test_at: Vec::new(),
        curves: true,
    })
}

/// The shipped robots' variants, with the paper's rule: their configs' own
/// `[learning.remedies]` (the robust recipe, the own-arm default) left out; the reproduction
/// adds the robust recipe to them as to every variant.
pub(crate) fn robot_variants(suite: &'static str, configs: &Path) -> Result<Vec<Variant>, Error> {
    ROBOTS
        .into_iter()
        .map(|(id, file, what)| {
            let mut robot =
                Variant::with_rule(suite, id, &load(configs, file)?, Rule::New).with_remedies(None);
            robot.change = format!("`{file}`: {what}; the paper's rule (no remedies)");
            Ok(robot)
        })
        .collect()
}

/// The other bodies' variants of `suite`, from the 5-joint setup.
pub(crate) fn body_variants(suite: &'static str, five: &Setup) -> Result<Vec<Variant>, Error> {
    BODIES
        .into_iter()
        .map(|(id, change, edit)| edited(suite, five, id, change.into(), edit))
        .collect()
}

/// The tool run's checkpoints (within its `trials`): the baseline just before the pickup at
/// trial `at`, the first after it (one trial with the tool learnt; the map is tested with the
/// tool), and the recovery.
pub(crate) fn tool_at(at: u64, trials: u64) -> Vec<u64> {
    let mut c: Vec<u64> = [
        at.saturating_sub(1000),
        at,
        at + 1,
        at + 20,
        at + 100,
        at + 500,
        trials,
    ]
    .into_iter()
    .filter(|&t| t <= trials)
    .collect();
    c.sort_unstable();
    c.dedup();
    c
}

/// The learning curve's checkpoints on the 5-joint arm (C1-C3 read 50, 200 and 6000).
pub(crate) const CURVE_AT: [u64; 10] = [0, 50, 100, 200, 500, 1000, 2000, 5000, 6000, 10_000];
/// The other bodies' checkpoints.
pub(crate) const BODY_AT: [u64; 6] = [200, 500, 1000, 2000, 5000, 10_000];
/// The end of a normal run (the shipped configs' `trials`), where the targets are read.
pub(crate) const END: u64 = 10_000;
