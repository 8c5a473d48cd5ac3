use super::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

fn yaw_pitch(arm: &Arm) -> YawPitchDescription {
    match arm.description() {
        ArmDescription::YawPitch(d) => d.clone(),
        ArmDescription::Chain(_) => panic!("a yaw-pitch arm"),
    }
}

fn two_link() -> Arm {
    Arm::new(YawPitchDescription {
        base_height: 0.5,
        link_lengths: vec![1.0, 2.0],
        joint_limits: None,
    })
    .unwrap()
}

#[test]
fn straight_arm_along_x() {
    let arm = two_link();
    assert!(close(
        arm.end_effector(&[0.0, 0.0, 0.0]),
        DVec3::new(3.0, 0.0, 0.5)
    ));
}

#[test]
fn shoulder_up_then_elbow_folds_back_forward() {
    // Link 0 straight up, link 1 bent +90 deg: counter-clockwise from up is toward -x.
    let arm = two_link();
    let p = arm.end_effector(&[0.0, FRAC_PI_2, FRAC_PI_2]);
    assert!(close(p, DVec3::new(-2.0, 0.0, 1.5)), "{p}");
    // Bent -90 deg instead: toward +x.
    let p = arm.end_effector(&[0.0, FRAC_PI_2, -FRAC_PI_2]);
    assert!(close(p, DVec3::new(2.0, 0.0, 1.5)), "{p}");
}

#[test]
fn folded_arm_returns_along_the_first_link() {
    let arm = two_link();
    let p = arm.end_effector(&[0.0, 0.0, PI]);
    assert!(close(p, DVec3::new(-1.0, 0.0, 0.5)), "{p}");
}

#[test]
fn yaw_turns_toward_plus_y() {
    let arm = two_link();
    let p = arm.end_effector(&[FRAC_PI_2, 0.0, 0.0]);
    assert!(close(p, DVec3::new(0.0, 3.0, 0.5)), "{p}");
}

#[test]
fn jacobian_of_straight_arm_by_hand() {
    let arm = two_link();
    let j = arm.jacobian(&[0.0, 0.0, 0.0]);
    assert!(close(j[0], DVec3::new(0.0, 3.0, 0.0)));
    assert!(close(j[1], DVec3::new(0.0, 0.0, 3.0)));
    assert!(close(j[2], DVec3::new(0.0, 0.0, 2.0)));
}

#[test]
#[should_panic(expected = "one angle per joint")]
fn end_effector_panics_on_wrong_length() {
    two_link().end_effector(&[0.0, 0.0]);
}

#[test]
fn reachable_shell_of_unequal_links() {
    let arm = two_link();
    assert_eq!(arm.reachable_shell(), (1.0, 3.0));
    assert_eq!(Arm::three_joint().reachable_shell(), (0.0, 0.9));
}

#[test]
fn convexity_examples() {
    assert!(is_convex(&[]));
    assert!(is_convex(&[1.0, -1.0, 0.3]));
    assert!(is_convex(&[0.0, 0.0, -0.1, -0.2, 0.0]));
    assert!(is_convex(&[0.0, 0.0, 0.1, 0.2, 0.0]));
    assert!(!is_convex(&[0.0, 0.0, 0.1, -0.2, 0.0]));
    assert!(!is_convex(&[0.0, 0.0, -0.1, 0.0, 0.3]));
    assert!(!is_convex(&[0.0, 0.0, f64::NAN]));
}

#[test]
fn limits_checked_inclusively() {
    let arm = Arm::new(YawPitchDescription {
        joint_limits: Some(vec![[-1.0, 1.0], [0.0, 1.0], [-1.0, 0.0]]),
        ..yaw_pitch(&two_link())
    })
    .unwrap();
    assert!(arm.within_limits(&[1.0, 0.0, -1.0]));
    assert!(!arm.within_limits(&[0.0, -0.01, 0.0]));
    assert!(!arm.within_limits(&[0.0, 0.5, f64::NAN]));
    assert!(two_link().within_limits(&[9.0, 9.0, 9.0]));
}
