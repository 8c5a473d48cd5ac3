//! General chains: the paper's arm as a chain, the shipped URDFs against hand-computed DH
//! kinematics (the robots' published parameters, written here independently of the URDF files),
//! reach, tools, serde and property tests of validation.

use glam::{DMat4, DVec3};
use kinematics::urdf::chain_from_urdf;
use kinematics::{
    Arm, ArmDescription, ChainDescription, Frame, HomePostures, JointDescription, KinematicsError,
    PostureSampler,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::PathBuf;

fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../configs/robots")
}

fn urdf_arm(file: &str, base: &str, tip: &str) -> Arm {
    let text = std::fs::read_to_string(robots().join(file)).unwrap();
    Arm::new(chain_from_urdf(&text, base, tip).unwrap()).unwrap()
}

/// The paper's yaw-pitch arm written as a chain: a yaw about z at the origin, then pitch
/// joints about -y (positive lifts +x toward +z), each `link` further along the rotated x.
fn paper_as_chain() -> ChainDescription {
    let limits = [-10.0, 10.0];
    let links = [0.30, 0.25, 0.20, 0.15];
    let mut joints = vec![
        JointDescription {
            name: "yaw".into(),
            origin: Frame::default(),
            axis: [0.0, 0.0, 1.0],
            limits,
        },
        JointDescription {
            name: "pitch1".into(),
            origin: Frame::at([0.0, 0.0, 0.30]),
            axis: [0.0, -1.0, 0.0],
            limits,
        },
    ];
    for (k, &l) in links[..3].iter().enumerate() {
        joints.push(JointDescription {
            name: format!("pitch{}", k + 2),
            origin: Frame::at([l, 0.0, 0.0]),
            axis: [0.0, -1.0, 0.0],
            limits,
        });
    }
    ChainDescription {
        base: Frame::default(),
        joints,
        tip: Frame::at([links[3], 0.0, 0.0]),
    }
}

fn random_within(limits: &[[f64; 2]], rng: &mut ChaCha8Rng) -> Vec<f64> {
    limits
        .iter()
        .map(|&[lo, hi]| rng.random_range(lo..=hi))
        .collect()
}

#[test]
fn paper_arm_as_a_chain_matches_the_yaw_pitch_arm() {
    let yp = Arm::paper_five_joint();
    let chain = Arm::new(paper_as_chain()).unwrap();
    assert!(chain.is_chain() && !yp.is_chain());
    // A chain's shoulder is joint 0 (here the yaw at the origin), the yaw-pitch arm's the
    // first pitch joint.
    assert_eq!(chain.shoulder(), DVec3::ZERO);
    assert_eq!(yp.shoulder(), DVec3::new(0.0, 0.0, 0.30));
    // Its first "link" is the 0.30 m from the yaw joint up to the first pitch joint.
    assert_eq!(chain.link_lengths(), &[0.30, 0.30, 0.25, 0.20, 0.15]);
    assert!((chain.total_length() - (0.30 + yp.total_length())).abs() < 1e-15);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..500 {
        let theta: Vec<f64> = (0..5).map(|_| rng.random_range(-PI..PI)).collect();
        let (a, b) = (yp.end_effector(&theta), chain.end_effector(&theta));
        assert!((a - b).length() < 1e-12, "{theta:?}: {a} vs {b}");
        for (ja, jb) in yp.jacobian(&theta).iter().zip(chain.jacobian(&theta)) {
            assert!((*ja - jb).length() < 1e-12, "{theta:?}: {ja} vs {jb}");
        }
        // The chain has the base frame's origin as an extra point (here the yaw joint's too).
        let (pa, pb) = (yp.joint_positions(&theta), chain.joint_positions(&theta));
        assert_eq!(pb.len(), pa.len() + 1);
        for (x, y) in pa[1..].iter().zip(&pb[2..]) {
            assert!((*x - *y).length() < 1e-12);
        }
    }
}

/// Standard DH: `Rz(theta) Tz(d) Tx(a) Rx(alpha)` per row, as Universal Robots writes it.
fn ur5_dh(theta: &[f64]) -> DVec3 {
    let d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let mut t = DMat4::IDENTITY;
    for i in 0..6 {
        t = t
            * DMat4::from_rotation_z(theta[i])
            * DMat4::from_translation(DVec3::new(a[i], 0.0, d[i]))
            * DMat4::from_rotation_x(alpha[i]);
    }
    t.transform_point3(DVec3::ZERO)
}

/// Modified (Craig) DH: `Rx(alpha) Tx(a) Rz(theta) Tz(d)` per row, as Franka writes it, for
/// the rows (joints) from `first` (0-based) on, then a point `tip_z` along the last z axis (the
/// flange is at 0.107, the hand's TCP 0.1034 further). Franka's link frames are its DH frames,
/// so the chain from link `first` starts with row `first`.
fn panda_dh(first: usize, theta: &[f64], tip_z: f64) -> DVec3 {
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
    let alpha = [
        0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2,
    ];
    assert_eq!(first + theta.len(), 7);
    let mut t = DMat4::IDENTITY;
    for (i, &q) in (first..7).zip(theta) {
        t = t
            * DMat4::from_rotation_x(alpha[i])
            * DMat4::from_translation(DVec3::new(a[i], 0.0, 0.0))
            * DMat4::from_rotation_z(q)
            * DMat4::from_translation(DVec3::new(0.0, 0.0, d[i]));
    }
    t.transform_point3(DVec3::new(0.0, 0.0, tip_z))
}

#[test]
fn ur5_home_and_dh() {
    let arm = urdf_arm("ur5.urdf", "base_link", "tool0");
    assert_eq!(arm.joint_count(), 6);
    let home = arm.end_effector(&[0.0; 6]);
    let by_hand = DVec3::new(-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465);
    assert!((home - by_hand).length() < 1e-12, "{home}");
    assert_eq!(arm.joint_limits().unwrap(), &[[-2.0 * PI, 2.0 * PI]; 6]);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..200 {
        let theta = random_within(arm.joint_limits().unwrap(), &mut rng);
        let (a, b) = (arm.end_effector(&theta), ur5_dh(&theta));
        assert!((a - b).length() < 1e-12, "{theta:?}: {a} vs {b}");
    }
}

#[test]
fn panda_zero_posture_and_dh() {
    let flange = urdf_arm("panda.urdf", "panda_link0", "panda_link8");
    let tcp = urdf_arm("panda.urdf", "panda_link0", "panda_hand_tcp");
    assert_eq!(flange.joint_count(), 7);
    let p = flange.end_effector(&[0.0; 7]);
    assert!((p - DVec3::new(0.088, 0.0, 0.926)).length() < 1e-12, "{p}");
    let p = tcp.end_effector(&[0.0; 7]);
    assert!((p - DVec3::new(0.088, 0.0, 0.8226)).length() < 1e-12, "{p}");
    assert_eq!(flange.joint_limits().unwrap()[3], [-3.0718, -0.0698]);
    assert_eq!(flange.joint_limits().unwrap()[5], [-0.0175, 3.7525]);
    // The flange, the hand's TCP (a fixed joint folded into the tip) and a chain that starts
    // below the robot's root (the joints above it are not part of the arm).
    let from_link2 = urdf_arm("panda.urdf", "panda_link2", "panda_hand_tcp");
    assert_eq!(from_link2.joint_count(), 5);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for (arm, first, tip_z) in [
        (&flange, 0, 0.107),
        (&tcp, 0, 0.2104),
        (&from_link2, 2, 0.2104),
    ] {
        for _ in 0..200 {
            let theta = random_within(arm.joint_limits().unwrap(), &mut rng);
            let (a, b) = (arm.end_effector(&theta), panda_dh(first, &theta, tip_z));
            assert!((a - b).length() < 1e-12, "{theta:?}: {a} vs {b}");
        }
    }
}

#[test]
fn urdf_errors_name_the_problem() {
    let text = std::fs::read_to_string(robots().join("panda.urdf")).unwrap();
    let e = chain_from_urdf(&text, "panda_link0", "panda_hand_tpc").unwrap_err();
    assert!(
        matches!(
            e,
            KinematicsError::UnknownLink {
                role: "tip_link",
                ..
            }
        ),
        "{e}"
    );
    let e = chain_from_urdf(&text, "panda_link8", "panda_link0").unwrap_err();
    assert!(matches!(e, KinematicsError::NotBelow { .. }), "{e}");
    let e = chain_from_urdf(&text, "panda_link7", "panda_hand_tcp").unwrap_err();
    assert!(e.to_string().contains("no revolute joint"), "{e}");
    let continuous = text.replacen(
        r#"<joint name="panda_joint7" type="revolute">"#,
        r#"<joint name="panda_joint7" type="continuous">"#,
        1,
    );
    let e = chain_from_urdf(&continuous, "panda_link0", "panda_link8").unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("`panda_joint7`") && m.contains("continuous"),
        "{m}"
    );
    assert!(
        m.contains("needs joint limits") && m.contains("revolute"),
        "{m}"
    );
    for kind in ["prismatic", "floating", "planar"] {
        let t = text.replacen(
            r#"<joint name="panda_joint3" type="revolute">"#,
            &format!(r#"<joint name="panda_joint3" type="{kind}">"#),
            1,
        );
        let m = chain_from_urdf(&t, "panda_link0", "panda_link8")
            .unwrap_err()
            .to_string();
        assert!(
            m.contains("`panda_joint3`") && m.contains(kind),
            "{kind}: {m}"
        );
    }
}

#[test]
fn chain_methods() {
    let arm = urdf_arm("ur5.urdf", "base_link", "tool0");
    assert_eq!(arm.shoulder(), DVec3::ZERO);
    let lengths = arm.link_lengths();
    assert_eq!(lengths.len(), 6);
    assert!((lengths[0] - 0.089159).abs() < 1e-15 && (lengths[5] - 0.0823).abs() < 1e-15);
    assert_eq!(arm.reachable_shell(), (0.0, arm.total_length()));
    let theta = [0.1, -0.5, 1.0, 0.3, -0.2, 0.7];
    assert_eq!(arm.joint_positions(&theta).len(), 8);
    // A tool 0.1 m long: the tip moves 0.1 m along the flange's axis.
    let tooled = arm.with_tool(0.1).unwrap();
    let j = arm.joint_positions(&theta);
    let (wrist, tip) = (j[6], j[7]);
    let expected = tip + (tip - wrist).normalize() * 0.1;
    assert!((tooled.end_effector(&theta) - expected).length() < 1e-12);
    assert!(arm.with_tool(-0.0823).is_err());
    assert!(arm.with_tool(f64::NAN).is_err());
    // Raising the base moves everything up.
    let raised = arm.with_base_height(0.5).unwrap();
    assert!((raised.base_height() - 0.5).abs() < 1e-15);
    let d = raised.end_effector(&theta) - arm.end_effector(&theta);
    assert!((d - DVec3::new(0.0, 0.0, 0.5)).length() < 1e-12);
    assert!(arm.with_base_height(f64::INFINITY).is_err());
    // A zero tip offset has no direction to lengthen.
    let mut desc = paper_as_chain();
    desc.tip = Frame::default();
    assert!(Arm::new(desc).unwrap().with_tool(0.1).is_err());
}

#[test]
fn chain_reach_honours_limits() {
    let ur5 = urdf_arm("ur5.urdf", "base_link", "tool0");
    // A box in front of the UR5, inside its reach.
    let (lo, hi) = (DVec3::new(0.3, -0.2, 0.1), DVec3::new(0.5, 0.2, 0.3));
    assert!(ur5.box_reachable(lo, hi));
    assert_eq!(ur5.unreachable_point(lo, hi), None);
    assert!(ur5.is_reachable(DVec3::new(0.4, 0.0, 0.2)));
    // Beyond the sum of the links.
    let far = (DVec3::new(0.3, -0.2, 0.1), DVec3::new(1.5, 0.2, 0.3));
    assert!(!ur5.box_reachable(far.0, far.1));
    assert!(ur5.unreachable_point(far.0, far.1).is_some());
    assert!(!ur5.box_reachable(hi, lo));
    assert!(!ur5.is_reachable(DVec3::NAN));

    // The paper's arm as a chain, the yaw limited to +-0.5 rad, the shoulder to [-0.3, 1.2]
    // and the bends to +-1.5: in front is in reach; a box behind, inside the shell, is not
    // (the first link always leans forward, the other 0.6 m cannot reach 0.7 m back), and
    // names a point.
    let mut desc = paper_as_chain();
    desc.joints[0].limits = [-0.5, 0.5];
    desc.joints[1].limits = [-0.3, 1.2];
    for j in &mut desc.joints[2..] {
        j.limits = [-1.5, 1.5];
    }
    let arm = Arm::new(desc).unwrap();
    let (lo, hi) = (DVec3::new(0.4, -0.1, 0.1), DVec3::new(0.6, 0.1, 0.3));
    assert!(arm.box_reachable(lo, hi));
    let (lo, hi) = (DVec3::new(-0.8, -0.05, 0.2), DVec3::new(-0.7, 0.05, 0.4));
    assert!(Arm::paper_five_joint().box_reachable(lo, hi));
    assert!(!arm.box_reachable(lo, hi));
    let p = arm.unreachable_point(lo, hi).unwrap();
    assert!(p.cmpge(lo).all() && p.cmple(hi).all(), "{p}");
    assert!(!arm.is_reachable(p));
}

#[test]
fn yaw_pitch_unreachable_point_agrees_with_box_in_reach() {
    let a = Arm::paper_five_joint();
    let inside = (DVec3::new(0.3, -0.2, 0.0), DVec3::new(0.6, 0.2, 0.3));
    assert_eq!(a.unreachable_point(inside.0, inside.1), None);
    let out = (DVec3::new(0.0, 0.0, -0.3), DVec3::new(0.6, 0.5, 0.3));
    assert_eq!(
        a.unreachable_point(out.0, out.1),
        Some(DVec3::new(0.6, 0.5, -0.3))
    );
}

#[test]
fn home_postures_for_the_panda() {
    let arm = urdf_arm("panda.urdf", "panda_link0", "panda_hand_tcp");
    let limits = arm.joint_limits().unwrap();
    let home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let s = PostureSampler::from(HomePostures::within(limits, &home, 0.3).unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..200 {
        let theta = s.sample(7, &mut rng);
        assert!(arm.within_limits(&theta));
        assert!(theta.iter().zip(&home).all(|(t, h)| (t - h).abs() <= 0.3));
    }
    assert!(
        HomePostures::within(limits, &[0.0; 7], 0.3).is_err(),
        "q4 = 0 is out"
    );
}

#[derive(serde::Deserialize, serde::Serialize, Debug, PartialEq)]
struct Wrapper {
    arm: ArmDescription,
    postures: PostureSampler,
}

#[test]
fn toml_forms() {
    let chain = r#"
        [arm]
        tip = { xyz = [0.15, 0.0, 0.0] }
        [[arm.joints]]
        name = "yaw"
        axis = [0.0, 0.0, 1.0]
        limits = [-3.0, 3.0]
        [[arm.joints]]
        name = "pitch"
        origin = { xyz = [0.0, 0.0, 0.3], rpy = [0.0, 0.0, 0.0] }
        axis = [0.0, -1.0, 0.0]
        limits = [-1.5, 1.5]
        [postures]
        home = [0.0, 0.5]
        spread = 0.2
        limits = [[-3.0, 3.0], [-1.5, 1.5]]
    "#;
    let w: Wrapper = toml::from_str(chain).unwrap();
    let ArmDescription::Chain(c) = &w.arm else {
        panic!("a chain: {:?}", w.arm)
    };
    assert_eq!(c.base, Frame::default());
    assert_eq!(c.joints[1].origin.xyz, [0.0, 0.0, 0.3]);
    assert!(matches!(w.postures, PostureSampler::Home(_)));
    let back: Wrapper = toml::from_str(&toml::to_string(&w).unwrap()).unwrap();
    assert_eq!(back, w);
    let arm: Arm = toml::from_str::<toml::Table>(chain).unwrap()["arm"]
        .clone()
        .try_into()
        .unwrap();
    assert_eq!(arm.joint_count(), 2);

    let yaw_pitch = r#"
        [arm]
        base_height = 0.3
        link_lengths = [0.3, 0.2]
        [postures]
        yaw = [-1.0, 1.0]
        shoulder = [0.0, 1.0]
        bend = [-0.5, 0.0]
    "#;
    let w: Wrapper = toml::from_str(yaw_pitch).unwrap();
    assert!(matches!(w.arm, ArmDescription::YawPitch(_)));
    let back: Wrapper = toml::from_str(&toml::to_string(&w).unwrap()).unwrap();
    assert_eq!(back, w);

    let err = |text: &str| toml::from_str::<Wrapper>(text).unwrap_err().to_string();
    let m = err(&chain.replace("axis = [0.0, 0.0, 1.0]", "axes = [0.0, 0.0, 1.0]"));
    assert!(m.contains("unknown field `axes`"), "{m}");
    let m = err(&chain.replace("[arm]", "[arm]\nbase_height = 0.3"));
    assert!(m.contains("not both"), "{m}");
    let m = err(&chain.replace("tip = { xyz = [0.15, 0.0, 0.0] }", ""));
    assert!(m.contains("missing field `tip`"), "{m}");
    let m = err(&yaw_pitch.replace("link_lengths", "link_length"));
    assert!(m.contains("unknown field `link_length`"), "{m}");
    let m = err(&yaw_pitch.replace("bend = [-0.5, 0.0]", "spread = 0.1"));
    assert!(m.contains("not both"), "{m}");
}

/// Mostly ordinary numbers, sometimes zero, huge, NaN or infinite.
fn wide() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -2.0..2.0f64,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e308),
    ]
}

fn frame() -> impl Strategy<Value = Frame> {
    ([wide(), wide(), wide()], [wide(), wide(), wide()]).prop_map(|(xyz, rpy)| Frame { xyz, rpy })
}

fn joint() -> impl Strategy<Value = JointDescription> {
    (
        prop_oneof![Just(String::new()), "[ab]"],
        frame(),
        [wide(), wide(), wide()],
        [wide(), wide()],
    )
        .prop_map(|(name, origin, axis, limits)| JointDescription {
            name,
            origin,
            axis,
            limits,
        })
}

fn finite_frame(f: &Frame) -> bool {
    f.xyz.iter().chain(&f.rpy).all(|c| c.is_finite())
        && DVec3::from_array(f.xyz).length().is_finite()
}

fn chain_is_valid(d: &ChainDescription) -> bool {
    let names: std::collections::HashSet<_> = d.joints.iter().map(|j| &j.name).collect();
    let lengths: f64 = d.joints[1.min(d.joints.len())..]
        .iter()
        .map(|j| DVec3::from_array(j.origin.xyz).length())
        .sum::<f64>()
        + DVec3::from_array(d.tip.xyz).length();
    !d.joints.is_empty()
        && names.len() == d.joints.len()
        && d.joints.iter().all(|j| {
            let axis = DVec3::from_array(j.axis);
            !j.name.is_empty()
                && finite_frame(&j.origin)
                && axis.is_finite()
                && axis.length().is_finite()
                && axis.length() > 1e-150
                && j.limits[0].is_finite()
                && j.limits[1].is_finite()
                && j.limits[0] <= j.limits[1]
        })
        && finite_frame(&d.base)
        && finite_frame(&d.tip)
        && lengths.is_finite()
}

proptest! {
    #[test]
    fn chain_new_ok_iff_valid(
        base in frame(),
        joints in prop::collection::vec(joint(), 0..4),
        tip in frame(),
    ) {
        let d = ChainDescription { base, joints, tip };
        let valid = chain_is_valid(&d);
        let result = Arm::new(d.clone());
        prop_assert_eq!(result.is_ok(), valid, "{:?} -> {:?}", d, result);
    }

    #[test]
    fn chain_tip_stays_within_total_length_of_the_shoulder(
        origins in prop::collection::vec(([-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
            [-3.2..3.2f64, -3.2..3.2f64, -3.2..3.2f64]), 1..8),
        axes in prop::collection::vec([-1.0..1.0f64, -1.0..1.0f64, 0.1..1.0f64], 8),
        theta in prop::collection::vec(-10.0..10.0f64, 8),
    ) {
        let joints = origins
            .iter()
            .zip(&axes)
            .enumerate()
            .map(|(i, (&(xyz, rpy), &axis))| JointDescription {
                name: format!("j{i}"),
                origin: Frame { xyz, rpy },
                axis,
                limits: [-10.0, 10.0],
            })
            .collect::<Vec<_>>();
        let n = joints.len();
        let arm = Arm::new(ChainDescription {
            base: Frame::default(),
            joints,
            tip: Frame::at([0.1, 0.2, 0.3]),
        })
        .unwrap();
        let p = arm.end_effector(&theta[..n]);
        prop_assert!(p.is_finite());
        prop_assert!(p.distance(arm.shoulder()) <= arm.total_length() * (1.0 + 1e-12) + 1e-15);
        // The Jacobian is a velocity: no column is longer than the total length.
        for c in arm.jacobian(&theta[..n]) {
            prop_assert!(c.length() <= arm.total_length() * (1.0 + 1e-12) + 1e-12);
        }
    }
}
