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

mod joint_offset {
    use super::*;
    use crate::chain::{ChainDescription, Frame, JointDescription};
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A skewed chain: a rotated base, tilted origins (one at pitch pi/2, where roll and yaw
    /// are one angle), unnormalised oblique axes.
    fn skewed() -> Arm {
        let joint = |name: &str, xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3]| JointDescription {
            name: name.into(),
            origin: Frame { xyz, rpy },
            axis,
            limits: [-2.5, 2.5],
        };
        Arm::new(ChainDescription {
            base: Frame {
                xyz: [0.1, -0.2, 0.3],
                rpy: [0.2, -0.3, 0.4],
            },
            joints: vec![
                joint("a", [0.0, 0.0, 0.1], [0.0, 0.0, 0.0], [0.0, 0.0, 2.0]),
                joint("b", [0.05, 0.0, 0.2], [0.5, 0.1, -0.7], [0.3, 1.0, -0.2]),
                joint(
                    "c",
                    [0.3, 0.02, 0.0],
                    [0.4, FRAC_PI_2, 0.9],
                    [1.0, 1.0, 1.0],
                ),
                joint(
                    "d",
                    [0.0, 0.25, -0.1],
                    [FRAC_PI_2, 0.0, 0.0],
                    [0.0, -1.0, 0.0],
                ),
                joint("e", [0.1, 0.1, 0.1], [0.0, 0.3, 0.3], [1.0, 0.0, 0.0]),
            ],
            tip: Frame::at([0.05, -0.03, 0.12]),
        })
        .unwrap()
    }

    /// Both kinds: the paper's arm, the same with limits, and the skewed chain.
    fn arms() -> Vec<Arm> {
        let limited = Arm::new(YawPitchDescription {
            joint_limits: Some(vec![
                [-1.0, 1.0],
                [-0.5, 1.5],
                [-2.0, 0.0],
                [-2.0, 0.0],
                [-2.0, 0.0],
            ]),
            ..yaw_pitch(&Arm::paper_five_joint())
        })
        .unwrap();
        vec![Arm::paper_five_joint(), limited, skewed()]
    }

    fn random_theta(n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
        (0..n).map(|_| rng.random_range(-2.5..2.5)).collect()
    }

    /// `theta` with `radians` added to joint `joint`.
    fn shifted(theta: &[f64], joint: usize, radians: f64) -> Vec<f64> {
        let mut t = theta.to_vec();
        t[joint] += radians;
        t
    }

    /// The offset arm at `theta` is `arm` at `theta + radians e_joint`: the end effector, every
    /// joint's position and every Jacobian column.
    fn assert_shifted(arm: &Arm, joint: usize, radians: f64, theta: &[f64]) {
        let moved = arm.with_joint_offset(joint, radians).unwrap();
        let physical = shifted(theta, joint, radians);
        let tip = moved.end_effector(theta);
        assert!(
            tip.distance(arm.end_effector(&physical)) < 1e-12,
            "joint {joint} by {radians} at {theta:?}: {tip} vs {}",
            arm.end_effector(&physical)
        );
        let (got, want) = (moved.joint_positions(theta), arm.joint_positions(&physical));
        assert_eq!(got.len(), want.len());
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(g.distance(*w) < 1e-12, "point {k}: {g} vs {w}");
        }
        let (got, want) = (moved.jacobian(theta), arm.jacobian(&physical));
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(g.distance(*w) < 1e-12, "column {k}: {g} vs {w}");
        }
    }

    #[test]
    fn an_offset_arm_is_the_arm_at_the_shifted_posture() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for arm in arms() {
            let n = arm.joint_count();
            for _ in 0..200 {
                let theta = random_theta(n, &mut rng);
                let joint = rng.random_range(0..n);
                let radians = rng.random_range(-0.5..0.5);
                assert_shifted(&arm, joint, radians, &theta);
            }
            // Each joint in turn, by a quarter turn either way.
            let theta = random_theta(n, &mut rng);
            for joint in 0..n {
                for radians in [FRAC_PI_2, -FRAC_PI_2] {
                    assert_shifted(&arm, joint, radians, &theta);
                }
            }
        }
    }

    #[test]
    fn an_offset_arms_jacobian_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let h = 1e-6;
        for arm in arms() {
            let n = arm.joint_count();
            let moved = arm
                .with_joint_offset(1, 0.3)
                .unwrap()
                .with_joint_offset(n - 1, -0.4)
                .unwrap();
            for _ in 0..100 {
                let theta = random_theta(n, &mut rng);
                let jac = moved.jacobian(&theta);
                for (j, column) in jac.iter().enumerate() {
                    let fd = (moved.end_effector(&shifted(&theta, j, h))
                        - moved.end_effector(&shifted(&theta, j, -h)))
                        / (2.0 * h);
                    assert!(
                        (fd - *column).length() < 1e-8,
                        "joint {j}: {fd} vs {column}"
                    );
                }
            }
        }
    }

    #[test]
    fn offsets_add_up_and_the_rest_of_the_arm_stays() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        for arm in arms() {
            let n = arm.joint_count();
            let twice = arm
                .with_joint_offset(2, 0.25)
                .unwrap()
                .with_joint_offset(2, 0.125)
                .unwrap();
            let once = arm.with_joint_offset(2, 0.375).unwrap();
            assert_eq!(twice.joint_offsets(), once.joint_offsets());
            assert_eq!(twice.joint_offsets().unwrap()[2], 0.375);
            let theta = random_theta(n, &mut rng);
            assert!(
                twice
                    .end_effector(&theta)
                    .distance(once.end_effector(&theta))
                    < 1e-12
            );
            // Two joints at once.
            let both = arm
                .with_joint_offset(0, 0.2)
                .unwrap()
                .with_joint_offset(3, -0.1)
                .unwrap();
            let mut physical = shifted(&theta, 0, 0.2);
            physical[3] -= 0.1;
            assert!(
                both.end_effector(&theta)
                    .distance(arm.end_effector(&physical))
                    < 1e-12
            );
            // Shifting back, or by nothing, gives the arm itself.
            assert_eq!(once.with_joint_offset(2, -0.375).unwrap(), arm);
            assert_eq!(arm.with_joint_offset(4, 0.0).unwrap(), arm);
            assert_eq!(arm.joint_offsets(), None);
            // The description, the commanded limits and the posture-free geometry stay.
            assert_eq!(once.description(), arm.description());
            assert_eq!(once.joint_limits(), arm.joint_limits());
            assert_eq!(once.link_lengths(), arm.link_lengths());
            assert_eq!(once.shoulder(), arm.shoulder());
            assert_ne!(once, arm);
            // The tool and a new base height keep the offsets.
            let tooled = once.with_tool(0.05).unwrap();
            assert_eq!(tooled.joint_offsets(), once.joint_offsets());
            let want = arm
                .with_tool(0.05)
                .unwrap()
                .end_effector(&shifted(&theta, 2, 0.375));
            assert!(tooled.end_effector(&theta).distance(want) < 1e-12);
            let raised = once.with_base_height(0.5).unwrap();
            assert_eq!(raised.joint_offsets(), once.joint_offsets());
            let want = arm
                .with_base_height(0.5)
                .unwrap()
                .end_effector(&shifted(&theta, 2, 0.375));
            assert!(raised.end_effector(&theta).distance(want) < 1e-12);
        }
    }

    #[test]
    fn an_arm_without_offsets_computes_as_before_to_the_bit() {
        // A zero offset folds nothing in: the maths is the plain arm's, to the bit.
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        for arm in arms() {
            let undone = arm
                .with_joint_offset(1, 0.3)
                .unwrap()
                .with_joint_offset(1, -0.3)
                .unwrap();
            let theta = random_theta(arm.joint_count(), &mut rng);
            assert_eq!(undone.end_effector(&theta), arm.end_effector(&theta));
            assert_eq!(undone.jacobian(&theta), arm.jacobian(&theta));
        }
    }

    #[test]
    fn an_offset_chain_stays_inside_its_reach_sphere() {
        let mut rng = ChaCha8Rng::seed_from_u64(15);
        let arm = skewed()
            .with_joint_offset(1, 0.5)
            .unwrap()
            .with_joint_offset(3, -0.5)
            .unwrap();
        let sphere = arm.reachable_sphere();
        let limits = arm.joint_limits().unwrap().to_vec();
        for _ in 0..2000 {
            let theta: Vec<f64> = limits
                .iter()
                .map(|&[lo, hi]| rng.random_range(lo..=hi))
                .collect();
            let p = arm.end_effector(&theta);
            assert!(sphere.contains(p), "{p} outside {sphere:?}");
        }
        // A posture the offset arm finds puts its own tip on the target.
        let target = arm.end_effector(&[0.3, -0.2, 0.4, 0.1, -0.6]);
        let theta = arm.posture_at(target, 1e-6).unwrap();
        assert!(arm.within_limits(&theta));
        assert!(arm.end_effector(&theta).distance(target) < 1e-6);
    }

    #[test]
    fn errors_name_the_field() {
        for arm in arms() {
            let n = arm.joint_count();
            let e = arm.with_joint_offset(n, 0.1).unwrap_err();
            assert!(
                matches!(&e, KinematicsError::InvalidValue { field, .. } if field == "joint"),
                "{e:?}"
            );
            let m = e.to_string();
            assert!(m.starts_with("joint must be a joint index below"), "{m}");
            assert!(
                m.contains(&format!("got {n} (the arm has {n} joints")),
                "{m}"
            );
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let e = arm.with_joint_offset(0, bad).unwrap_err();
                assert!(
                    matches!(&e, KinematicsError::InvalidValue { field, .. } if field == "radians"),
                    "{e:?}"
                );
                assert!(e.to_string().starts_with("radians must be finite"), "{e}");
            }
            let e = arm
                .with_joint_offset(0, f64::MAX)
                .unwrap()
                .with_joint_offset(0, f64::MAX)
                .unwrap_err();
            assert!(
                e.to_string()
                    .starts_with("radians must be finite when added to the joint's offset"),
                "{e}"
            );
        }
    }

    #[test]
    fn offsets_serialize_with_the_arm_and_only_then() {
        for arm in arms() {
            // Without offsets, exactly the description.
            let plain = toml::to_string(&arm).unwrap();
            assert_eq!(plain, toml::to_string(arm.description()).unwrap());
            assert!(!plain.contains("joint_offsets"));
            let moved = arm.with_joint_offset(1, 0.25).unwrap();
            let text = toml::to_string(&moved).unwrap();
            assert!(text.contains("joint_offsets"), "{text}");
            let back: Arm = toml::from_str(&text).unwrap();
            assert_eq!(back, moved);
            // A description refuses them; an arm refuses the wrong number or a non-finite one.
            let e = toml::from_str::<ArmDescription>(&text)
                .unwrap_err()
                .to_string();
            assert!(e.contains("`joint_offsets` belong to an `Arm`"), "{e}");
            let short = format!("joint_offsets = [0.1]\n{plain}");
            let e = toml::from_str::<Arm>(&short).unwrap_err().to_string();
            assert!(e.contains("joint_offsets must have"), "{e}");
            let n = arm.joint_count();
            let nan = format!("joint_offsets = [{}nan]\n{plain}", "0.0, ".repeat(n - 1));
            let e = toml::from_str::<Arm>(&nan).unwrap_err().to_string();
            assert!(
                e.contains(&format!("joint_offsets[{}] must be finite", n - 1)),
                "{e}"
            );
        }
    }

    fn frame() -> impl Strategy<Value = Frame> {
        (
            [-0.4..0.4f64, -0.4..0.4, -0.4..0.4],
            [-PI..PI, -PI..PI, -PI..PI],
        )
            .prop_map(|(xyz, rpy)| Frame { xyz, rpy })
    }

    fn chain() -> impl Strategy<Value = Arm> {
        (
            frame(),
            prop::collection::vec((frame(), [-1.0..1.0f64, -1.0..1.0, -1.0..1.0]), 1..7),
            frame(),
        )
            .prop_filter_map("axes of some length", |(base, joints, tip)| {
                let joints = joints
                    .into_iter()
                    .enumerate()
                    .map(|(i, (origin, axis))| JointDescription {
                        name: format!("j{i}"),
                        origin,
                        axis,
                        limits: [-PI, PI],
                    })
                    .collect();
                Arm::new(ChainDescription { base, joints, tip }).ok()
            })
    }

    fn yaw_pitch_arm() -> impl Strategy<Value = Arm> {
        (0.0..1.0f64, prop::collection::vec(0.01..1.0f64, 1..7)).prop_map(|(base_height, links)| {
            Arm::new(YawPitchDescription {
                base_height,
                link_lengths: links,
                joint_limits: None,
            })
            .unwrap()
        })
    }

    proptest! {
        #[test]
        fn any_offset_arm_is_the_arm_at_the_shifted_posture(
            arm in prop_oneof![yaw_pitch_arm(), chain()],
            pick in any::<prop::sample::Index>(),
            radians in -3.0..3.0f64,
            seed in any::<u64>(),
        ) {
            let joint = pick.index(arm.joint_count());
            let theta = random_theta(arm.joint_count(), &mut ChaCha8Rng::seed_from_u64(seed));
            assert_shifted(&arm, joint, radians, &theta);
        }
    }
}
