//! The proven reach sphere and the posture search: property tests on random chains, the
//! shipped robots and a KUKA iiwa against their reach found by sampling, and postures at the
//! shipped configs' work-space centres.

use kinematics::urdf::chain_from_urdf;
use kinematics::{
    Arm, ChainDescription, DVec3, Frame, JointDescription, KinematicsError, YawPitchDescription,
    reference,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::path::PathBuf;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn urdf_arm(file: &str, base: &str, tip: &str) -> Arm {
    let text = std::fs::read_to_string(repo().join("configs/robots").join(file)).unwrap();
    Arm::new(chain_from_urdf(&text, base, tip).unwrap()).unwrap()
}

/// A KUKA LBR iiwa 14 R820 from its published joint offsets (metres, from each joint to the
/// next, as in the bullet3 project's `kuka_iiwa/model.urdf`): the base 0.1575 below joint 1,
/// then 0.2025, 0.2045, 0.2155, 0.1845, 0.2155 and 0.081 to joint 7, whose origin is the tip.
/// The joints alternate between turning about the arm (1, 3, 5, 7) and across it (2, 4, 6).
const IIWA: &str = r#"<robot name="iiwa">
  <link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="l4"/><link name="l5"/><link name="l6"/><link name="l7"/>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>
    <origin xyz="0 0 0.1575"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-2.094" upper="2.094" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="1" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.094" upper="2.094" effort="1" velocity="1"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/>
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="1" velocity="1"/></joint>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/>
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.094" upper="2.094" effort="1" velocity="1"/></joint>
  <joint name="j7" type="revolute"><parent link="l6"/><child link="l7"/>
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.054" upper="3.054" effort="1" velocity="1"/></joint>
</robot>"#;

fn iiwa() -> Arm {
    Arm::new(chain_from_urdf(IIWA, "l0", "l7").unwrap()).unwrap()
}

/// The largest distance from `centre` found over postures within the limits: the farthest of
/// `count` uniform samples, then a coordinate-wise climb from it with halving steps.
fn sampled_reach(arm: &Arm, centre: DVec3, count: usize, seed: u64) -> f64 {
    let limits = arm.joint_limits().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut best = (f64::NEG_INFINITY, vec![]);
    for _ in 0..count {
        let theta: Vec<f64> = limits
            .iter()
            .map(|&[lo, hi]| rng.random_range(lo..=hi))
            .collect();
        let d = arm.end_effector(&theta).distance(centre);
        if d > best.0 {
            best = (d, theta);
        }
    }
    let (mut far, mut theta) = best;
    let mut step = 0.1;
    while step > 1e-9 {
        let mut moved = false;
        for j in 0..theta.len() {
            for sign in [1.0, -1.0] {
                let mut t = theta.clone();
                t[j] = (t[j] + sign * step).clamp(limits[j][0], limits[j][1]);
                let d = arm.end_effector(&t).distance(centre);
                if d > far {
                    (far, theta, moved) = (d, t, true);
                }
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    far
}

#[test]
fn shipped_robots_bound_is_proven_and_tight() {
    let arms = [
        ("ur5 tool0", urdf_arm("ur5.urdf", "base_link", "tool0")),
        (
            "panda link8",
            urdf_arm("panda.urdf", "panda_link0", "panda_link8"),
        ),
        (
            "panda hand_tcp",
            urdf_arm("panda.urdf", "panda_link0", "panda_hand_tcp"),
        ),
        ("iiwa", iiwa()),
    ];
    for (name, arm) in arms {
        let sphere = arm.reachable_sphere();
        let sampled = sampled_reach(&arm, sphere.centre, 20_000, 5);
        assert!(sampled <= sphere.radius, "{name}: {sampled} > {sphere:?}");
        // Tight: within 0.1% of a posture actually found.
        assert!(
            sphere.radius <= sampled * (1.0 + 1e-3),
            "{name}: {sphere:?} vs {sampled}"
        );
        assert!(sphere.radius < arm.total_length(), "{name}");
    }
}

#[test]
fn iiwa_flags_a_point_the_links_total_did_not() {
    let arm = iiwa();
    let shoulder = arm.shoulder();
    assert!((shoulder - DVec3::new(0.0, 0.0, 0.1575)).length() < 1e-15);
    assert!((arm.total_length() - 1.1035).abs() < 1e-12);
    // Joint 1's 0.2025 m runs along its own axis: the sphere is about joint 2, and stretched
    // straight up the tip is 0.901 m above it, so the bound is attained.
    let sphere = arm.reachable_sphere();
    assert!(
        (sphere.centre - DVec3::new(0.0, 0.0, 0.36)).length() < 1e-9,
        "{sphere:?}"
    );
    assert!((sphere.radius - 0.901).abs() < 1e-9, "{sphere:?}");
    let up = arm.end_effector(&[0.0; 7]);
    assert!((up.distance(sphere.centre) - 0.901).abs() < 1e-12, "{up}");

    let far = DVec3::new(1.1, 0.0, 0.2);
    assert!(
        far.distance(shoulder) < arm.total_length(),
        "within the links' total"
    );
    assert!(arm.certainly_unreachable(far));
    assert!(!arm.is_reachable(far));
    // 0.8 m out from the shoulder, level with it: neither flagged nor out of reach.
    let near = shoulder + DVec3::new(0.8, 0.0, 0.0);
    assert!(!arm.certainly_unreachable(near));
    assert!(arm.is_reachable(near));
}

#[test]
fn yaw_pitch_sphere_is_the_shell() {
    let arm = Arm::paper_five_joint();
    let sphere = arm.reachable_sphere();
    assert_eq!(sphere.centre, arm.shoulder());
    assert!((sphere.radius - arm.total_length()).abs() < 1e-12);
    assert!(sphere.radius >= arm.total_length());
    let stretched = arm.end_effector(&[0.7, 0.2, 0.0, 0.0, 0.0]);
    assert!(!arm.certainly_unreachable(stretched));
    assert!(arm.certainly_unreachable(arm.shoulder() + DVec3::new(0.0, 0.901, 0.0)));
    assert!(arm.certainly_unreachable(DVec3::NAN));
    assert!(arm.certainly_unreachable(DVec3::INFINITY));
    // A 0.5 m link then a 0.2 m one leave a 0.3 m hole about the shoulder.
    let holed = Arm::new(YawPitchDescription {
        base_height: 0.3,
        link_lengths: vec![0.5, 0.2],
        joint_limits: None,
    })
    .unwrap();
    assert!(holed.certainly_unreachable(holed.shoulder() + DVec3::new(0.1, 0.0, 0.0)));
    assert!(!holed.certainly_unreachable(holed.shoulder() + DVec3::new(0.0, 0.4, 0.0)));
}

#[test]
fn rigid_joints_fold_into_their_links() {
    let joint = |name: &str, xyz: [f64; 3], axis: [f64; 3], limits: [f64; 2]| JointDescription {
        name: name.into(),
        origin: Frame::at(xyz),
        axis,
        limits,
    };
    // Joint 0 is held at a quarter turn about z: the 0.5 m offset after it points along +y,
    // and the first moving joint (a yaw about z at (0, 0.5, 0.2)) is the sphere's centre.
    let desc = ChainDescription {
        base: Frame::default(),
        joints: vec![
            joint(
                "held",
                [0.0, 0.0, 0.2],
                [0.0, 0.0, 1.0],
                [PI / 2.0, PI / 2.0],
            ),
            joint("yaw", [0.5, 0.0, 0.0], [0.0, 0.0, 1.0], [-3.0, 3.0]),
        ],
        tip: Frame::at([0.3, 0.0, 0.0]),
    };
    let arm = Arm::new(desc.clone()).unwrap();
    let sphere = arm.reachable_sphere();
    assert!(
        (sphere.centre - DVec3::new(0.0, 0.5, 0.2)).length() < 1e-12,
        "{sphere:?}"
    );
    assert!((sphere.radius - 0.3).abs() < 1e-9, "{sphere:?}");
    // Nothing moves: the sphere is the tip's one position.
    let mut frozen = desc;
    frozen.joints[1].limits = [1.0, 1.0];
    let arm = Arm::new(frozen).unwrap();
    let sphere = arm.reachable_sphere();
    let tip = arm.end_effector(&[PI / 2.0, 1.0]);
    assert!(
        sphere.centre.distance(tip) < 1e-12 && sphere.radius < 1e-9,
        "{sphere:?}"
    );
    assert!(sphere.contains(tip));
}

#[test]
fn an_elbow_that_cannot_straighten_shortens_the_bound() {
    // Two 0.5 m links, the elbow bent at least a quarter turn: the tip is at most
    // 0.5 sqrt 2 from the shoulder, not 1.
    let joint = |name: &str, xyz: [f64; 3], limits: [f64; 2]| JointDescription {
        name: name.into(),
        origin: Frame::at(xyz),
        axis: [0.0, 0.0, 1.0],
        limits,
    };
    let arm = Arm::new(ChainDescription {
        base: Frame::default(),
        joints: vec![
            joint("shoulder", [0.0; 3], [-3.0, 3.0]),
            joint("elbow", [0.5, 0.0, 0.0], [PI / 2.0, 2.5]),
        ],
        tip: Frame::at([0.5, 0.0, 0.0]),
    })
    .unwrap();
    let sphere = arm.reachable_sphere();
    assert!(sphere.centre.length() < 1e-12, "{sphere:?}");
    assert!(
        (sphere.radius - 0.5 * 2f64.sqrt()).abs() < 1e-9,
        "{sphere:?}"
    );
}

/// A unit axis along a coordinate axis (parallel and intersecting axes are common in real
/// arms), or a random direction.
fn axis() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        Just([1.0, 0.0, 0.0]),
        Just([0.0, 1.0, 0.0]),
        Just([0.0, 0.0, -1.0]),
        [-1.0..1.0f64, -1.0..1.0f64, 0.1..1.0f64],
    ]
}

/// An offset along a coordinate axis, zero, or anywhere.
fn offset() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        Just([0.0; 3]),
        (-1.0..1.0f64).prop_map(|x| [x, 0.0, 0.0]),
        (-1.0..1.0f64).prop_map(|z| [0.0, 0.0, z]),
        [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    ]
}

fn rotation() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        Just([0.0; 3]),
        Just([PI / 2.0, 0.0, 0.0]),
        Just([-PI / 2.0, 0.0, PI]),
        [-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64],
    ]
}

/// Limits held at one angle, narrow, wide, or more than a full turn.
fn limits() -> impl Strategy<Value = [f64; 2]> {
    (
        -4.0..4.0f64,
        prop_oneof![Just(0.0), 0.0..0.5f64, 0.0..7.0f64, Just(4.0 * PI)],
    )
        .prop_map(|(lo, width)| [lo, lo + width])
}

proptest! {
    #[test]
    fn random_postures_stay_in_the_reach_sphere(
        base in (offset(), rotation()),
        joints in prop::collection::vec((offset(), rotation(), axis(), limits()), 1..8),
        tip in offset(),
        seed in any::<u64>(),
    ) {
        let joints: Vec<JointDescription> = joints
            .into_iter()
            .enumerate()
            .map(|(i, (xyz, rpy, axis, limits))| JointDescription {
                name: format!("j{i}"),
                origin: Frame { xyz, rpy },
                axis,
                limits,
            })
            .collect();
        let moves0 = joints[0].limits[0] < joints[0].limits[1];
        let arm = Arm::new(ChainDescription {
            base: Frame { xyz: base.0, rpy: base.1 },
            joints,
            tip: Frame::at(tip),
        })
        .unwrap();
        let sphere = arm.reachable_sphere();
        prop_assert!(sphere.radius.is_finite() && sphere.radius >= 0.0, "{:?}", sphere);
        if moves0 {
            // Never looser than the links' total about a point on joint 0's axis.
            prop_assert!(sphere.radius <= arm.total_length() * (1.0 + 1e-9) + 1e-9);
        }
        let limits = arm.joint_limits().unwrap().to_vec();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..64 {
            // The ends of the limits as often as between them: extremes live there.
            let theta: Vec<f64> = limits
                .iter()
                .map(|&[lo, hi]| match rng.random_range(0..4) {
                    0 => lo,
                    1 => hi,
                    _ => rng.random_range(lo..=hi),
                })
                .collect();
            let p = arm.end_effector(&theta);
            prop_assert!(
                sphere.contains(p),
                "{} is {} from {}, radius {}",
                p,
                p.distance(sphere.centre),
                sphere.centre,
                sphere.radius
            );
            prop_assert!(!arm.certainly_unreachable(p));
        }
    }
}

/// The `[arm]` link names and the work space's centre of a shipped config.
fn config(file: &str) -> (Arm, DVec3) {
    let text = std::fs::read_to_string(repo().join("configs").join(file)).unwrap();
    let t: toml::Table = toml::from_str(&text).unwrap();
    let s = |v: &toml::Value| v.as_str().unwrap().to_owned();
    let arm = &t["arm"];
    let urdf = s(&arm["urdf"]);
    let file = urdf.strip_prefix("robots/").unwrap();
    let arm = urdf_arm(file, &s(&arm["base_link"]), &s(&arm["tip_link"]));
    let corner = |k: &str| {
        let v: Vec<f64> = t["work_space"][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect();
        DVec3::from_slice(&v)
    };
    (arm, (corner("min") + corner("max")) / 2.0)
}

/// The smallest distance to the limits over the joints, radians.
fn margin(arm: &Arm, theta: &[f64]) -> f64 {
    arm.joint_limits()
        .unwrap()
        .iter()
        .zip(theta)
        .map(|(&[lo, hi], &t)| (t - lo).min(hi - t))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn postures_at_the_configs_work_space_centres() {
    for file in ["ur5.toml", "panda.toml"] {
        let (arm, centre) = config(file);
        let tolerance = 1e-6;
        let theta = arm.posture_at(centre, tolerance).unwrap();
        assert!(arm.within_limits(&theta), "{file}: {theta:?}");
        let tip = arm.end_effector(&theta);
        assert!(
            tip.distance(centre) < tolerance,
            "{file}: {tip} vs {centre}"
        );
        // Same input, same bits.
        let again = arm.clone().posture_at(centre, tolerance).unwrap();
        let bits = |t: &[f64]| t.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&theta), bits(&again), "{file}");
        // At least as far from the limits as the midpoint start's solution, when it has one.
        let mid: Vec<f64> = arm
            .joint_limits()
            .unwrap()
            .iter()
            .map(|&[lo, hi]| lo + 0.5 * (hi - lo))
            .collect();
        let params = reference::DlsParams {
            tolerance,
            max_iterations: 500,
            ..Default::default()
        };
        if let Ok(first) = reference::solve(&arm, &mid, centre, &params) {
            assert!(margin(&arm, &theta) >= margin(&arm, &first), "{file}");
        }
    }
}

#[test]
fn posture_search_errors_name_the_point() {
    let (ur5, _) = config("ur5.toml");
    let far = DVec3::new(1.1, 0.0, 0.2);
    let e = ur5.posture_at(far, 1e-6).unwrap_err();
    assert!(
        matches!(e, KinematicsError::Unreachable { point, r_max, .. }
            if point == far && r_max < 1.0),
        "{e:?}"
    );
    assert!(e.to_string().contains("[1.1000, 0.0000, 0.2000]"), "{e}");

    // A yaw limited to +-0.5 rad then a 0.5 m pitch arm: a point behind the base is inside the
    // reach sphere but no posture gets there.
    let joint = |name: &str, xyz: [f64; 3], axis: [f64; 3], limits: [f64; 2]| JointDescription {
        name: name.into(),
        origin: Frame::at(xyz),
        axis,
        limits,
    };
    let arm = Arm::new(ChainDescription {
        base: Frame::default(),
        joints: vec![
            joint("yaw", [0.0; 3], [0.0, 0.0, 1.0], [-0.5, 0.5]),
            joint("pitch", [0.0, 0.0, 0.3], [0.0, -1.0, 0.0], [-1.0, 1.0]),
        ],
        tip: Frame::at([0.5, 0.0, 0.0]),
    })
    .unwrap();
    let behind = DVec3::new(-0.4, 0.0, 0.3);
    assert!(!arm.certainly_unreachable(behind));
    let e = arm.posture_at(behind, 1e-6).unwrap_err();
    assert!(
        matches!(e, KinematicsError::NoPosture { point, starts: 16, closest, .. }
            if point == behind && closest > 0.5),
        "{e:?}"
    );
    assert!(e.to_string().contains("[-0.4000, 0.0000, 0.3000]"), "{e}");
    // In front it finds one, within the limits.
    let front = arm.end_effector(&[0.2, 0.3]);
    let theta = arm.posture_at(front, 1e-6).unwrap();
    assert!(arm.within_limits(&theta) && arm.end_effector(&theta).distance(front) < 1e-6);

    let e = arm.posture_at(DVec3::NAN, 1e-6).unwrap_err();
    assert!(e.to_string().starts_with("target must be finite"), "{e}");
    let e = arm.posture_at(front, 0.0).unwrap_err();
    assert!(e.to_string().starts_with("tolerance must be"), "{e}");
}
