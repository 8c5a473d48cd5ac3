//! Integration tests of the public API: forward kinematics, Jacobian, reach, sampler, reference.

use kinematics::reference::{self, DlsParams};
use kinematics::{
    Arm, ArmDescription, DVec3, KinematicsError, PostureSampler, YawPitchDescription, is_convex,
};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

fn arm(base_height: f64, links: &[f64]) -> Arm {
    Arm::new(YawPitchDescription {
        base_height,
        link_lengths: links.to_vec(),
        joint_limits: None,
    })
    .unwrap()
}

fn random_arm(n: usize, rng: &mut ChaCha8Rng) -> Arm {
    let links: Vec<f64> = (0..n - 1).map(|_| rng.random_range(0.05..0.6)).collect();
    arm(rng.random_range(0.0..0.5), &links)
}

fn random_theta(n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-PI..PI)).collect()
}

fn assert_close(a: DVec3, b: DVec3, tol: f64) {
    assert!((a - b).length() < tol, "{a} != {b}");
}

#[test]
fn presets_match_their_descriptions() {
    let five = Arm::paper_five_joint();
    assert_eq!(five.joint_count(), 5);
    assert_eq!(five.link_lengths(), &[0.30, 0.25, 0.20, 0.15]);
    assert_eq!(five.base_height(), 0.30);
    assert!((five.total_length() - 0.90).abs() < 1e-12);
    assert_eq!(five.shoulder(), DVec3::new(0.0, 0.0, 0.30));
    assert_eq!(five.joint_limits(), None);
    let three = Arm::three_joint();
    assert_eq!(three.joint_count(), 3);
    assert_eq!(three.link_lengths(), &[0.45, 0.45]);
    assert_eq!(three.base_height(), 0.30);
}

#[test]
fn forward_kinematics_hand_points_five_joint() {
    let a = Arm::paper_five_joint();
    // Straight out along +x.
    assert_close(
        a.end_effector(&[0.0; 5]),
        DVec3::new(0.90, 0.0, 0.30),
        1e-12,
    );
    // Straight up.
    assert_close(
        a.end_effector(&[0.0, FRAC_PI_2, 0.0, 0.0, 0.0]),
        DVec3::new(0.0, 0.0, 1.20),
        1e-12,
    );
    // Yaw 90 degrees: along +y.
    assert_close(
        a.end_effector(&[FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]),
        DVec3::new(0.0, 0.90, 0.30),
        1e-12,
    );
    // Yaw 180 degrees: along -x.
    assert_close(
        a.end_effector(&[PI, 0.0, 0.0, 0.0, 0.0]),
        DVec3::new(-0.90, 0.0, 0.30),
        1e-12,
    );
    // Folded up like a zigzag: 0.30 out, 0.25 back, 0.20 out, 0.15 back = 0.10 along +x.
    assert_close(
        a.end_effector(&[0.0, 0.0, PI, -PI, PI]),
        DVec3::new(0.10, 0.0, 0.30),
        1e-12,
    );
    // Each joint bends -90 degrees: right, down, left, up => (0.30 - 0.20, -0.25 + 0.15).
    assert_close(
        a.end_effector(&[0.0, 0.0, -FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2]),
        DVec3::new(0.10, 0.0, 0.30 - 0.10),
        1e-12,
    );
    // Shoulder at 45 degrees, rest straight, yaw 90: r = z - h = 0.9 / sqrt 2 along +y.
    let d = 0.90 / 2f64.sqrt();
    assert_close(
        a.end_effector(&[FRAC_PI_2, PI / 4.0, 0.0, 0.0, 0.0]),
        DVec3::new(0.0, d, 0.30 + d),
        1e-12,
    );
}

#[test]
fn forward_kinematics_three_joint_elbow_down() {
    // Shoulder up 90, elbow -90: the forearm points horizontally forward at shoulder + 0.45.
    let a = Arm::three_joint();
    assert_close(
        a.end_effector(&[0.0, FRAC_PI_2, -FRAC_PI_2]),
        DVec3::new(0.45, 0.0, 0.75),
        1e-12,
    );
}

#[test]
fn jacobian_matches_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let h = 1e-6;
    for n in [2, 3, 5, 7] {
        for _ in 0..50 {
            let a = random_arm(n, &mut rng);
            let theta = random_theta(n, &mut rng);
            let jac = a.jacobian(&theta);
            assert_eq!(jac.len(), n);
            let mut buf = vec![DVec3::splat(9.0); n];
            a.jacobian_into(&theta, &mut buf);
            assert_eq!(buf, jac);
            for j in 0..n {
                let (mut plus, mut minus) = (theta.clone(), theta.clone());
                plus[j] += h;
                minus[j] -= h;
                let fd = (a.end_effector(&plus) - a.end_effector(&minus)) / (2.0 * h);
                assert!(
                    (fd - jac[j]).length() < 1e-7,
                    "n={n} column {j}: analytic {} vs fd {fd}",
                    jac[j]
                );
            }
        }
    }
}

#[test]
fn joint_positions_chain_is_consistent() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for n in [2, 3, 5, 7] {
        for _ in 0..50 {
            let a = random_arm(n, &mut rng);
            let theta = random_theta(n, &mut rng);
            let pts = a.joint_positions(&theta);
            assert_eq!(pts.len(), n + 1);
            assert_eq!(pts[0], DVec3::ZERO);
            assert_eq!(pts[1], a.shoulder());
            assert_close(pts[n], a.end_effector(&theta), 1e-12);
            for (k, &l) in a.link_lengths().iter().enumerate() {
                let d = pts[k + 1].distance(pts[k + 2]);
                assert!((d - l).abs() < 1e-12, "link {k}: {d} vs {l}");
            }
            // Every joint lies in the arm's vertical plane at angle theta[0].
            let normal = DVec3::new(-theta[0].sin(), theta[0].cos(), 0.0);
            assert!(pts.iter().all(|p| p.dot(normal).abs() < 1e-12));
        }
    }
}

#[test]
fn convexity_and_sampler() {
    assert!(is_convex(&[0.3, 0.2, -0.1, -0.4, -0.2]));
    assert!(is_convex(&[0.3, 0.2, 0.1, 0.0, 0.2]));
    assert!(!is_convex(&[0.3, 0.2, -0.1, 0.4, -0.2]));
    assert!(is_convex(&[0.3, -5.0, 3.0])); // a single bend
    let s = PostureSampler::default();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut buf = [0.0; 5];
    for _ in 0..1000 {
        s.sample_into(&mut buf, &mut rng);
        assert!(is_convex(&buf), "{buf:?}");
    }
    let e = PostureSampler::new([-1.0, 1.0], [0.0, 1.0], [-0.5, 0.5]).unwrap_err();
    assert!(e.to_string().contains("bend"), "{e}");
}

#[test]
fn sampler_deserialization_validates() {
    use serde::Deserialize;
    use serde::de::value::{Error, MapDeserializer};
    let parse = |entries: Vec<(&'static str, Vec<f64>)>| {
        PostureSampler::deserialize(MapDeserializer::<_, Error>::new(entries.into_iter()))
    };
    let ok = parse(vec![
        ("yaw", vec![-1.0, 1.0]),
        ("shoulder", vec![0.0, 1.0]),
        ("bend", vec![0.0, 0.5]),
    ])
    .unwrap();
    assert!(matches!(ok, PostureSampler::Convex(c) if c.bend == [0.0, 0.5]));
    let straddle = parse(vec![
        ("yaw", vec![-1.0, 1.0]),
        ("shoulder", vec![0.0, 1.0]),
        ("bend", vec![-0.5, 0.5]),
    ])
    .unwrap_err();
    assert!(straddle.to_string().contains("bend must be"), "{straddle}");
    let unknown = parse(vec![
        ("yaw", vec![-1.0, 1.0]),
        ("shoulder", vec![0.0, 1.0]),
        ("bend", vec![0.0, 0.5]),
        ("elbow", vec![0.0, 0.5]),
    ])
    .unwrap_err();
    assert!(unknown.to_string().contains("elbow"), "{unknown}");
}

#[test]
fn with_tool_lengthens_only_the_last_link() {
    let a = Arm::paper_five_joint();
    let tool = a.with_tool(0.045).unwrap();
    assert_eq!(tool.link_lengths()[..3], a.link_lengths()[..3]);
    assert!((tool.link_lengths()[3] - 0.195).abs() < 1e-15);
    assert_eq!(tool.base_height(), a.base_height());
    // The straight arm reaches 4.5 cm farther.
    assert_close(
        tool.end_effector(&[0.0; 5]),
        DVec3::new(0.945, 0.0, 0.30),
        1e-12,
    );
    assert!((a.with_tool(-0.1).unwrap().link_lengths()[3] - 0.05).abs() < 1e-15);
    for bad in [-0.15, -1.0, f64::NAN, f64::INFINITY] {
        let e = a.with_tool(bad).unwrap_err();
        assert!(e.to_string().starts_with("extra_length must be"), "{e}");
    }
}

#[test]
fn with_base_height_moves_the_shoulder() {
    let a = Arm::three_joint().with_base_height(0.5).unwrap();
    assert_eq!(a.shoulder(), DVec3::new(0.0, 0.0, 0.5));
    assert_eq!(a.link_lengths(), Arm::three_joint().link_lengths());
    let e = a.with_base_height(-0.1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "base_height must be finite and >= 0, got -0.1"
    );
}

#[test]
fn errors_name_the_field() {
    let desc =
        |base_height: f64, links: Vec<f64>, limits: Option<Vec<[f64; 2]>>| YawPitchDescription {
            base_height,
            link_lengths: links,
            joint_limits: limits,
        };
    let msg = |d: YawPitchDescription| Arm::new(d).unwrap_err().to_string();
    assert_eq!(
        msg(desc(0.3, vec![0.3, 0.2, -1.0], None)),
        "link_lengths[2] must be finite and > 0, got -1"
    );
    assert_eq!(
        msg(desc(f64::NAN, vec![0.3], None)),
        "base_height must be finite and >= 0, got NaN"
    );
    assert_eq!(
        msg(desc(0.3, vec![], None)),
        "link_lengths must have at least 1 entries, got 0"
    );
    assert_eq!(
        msg(desc(0.3, vec![0.3, 0.2], Some(vec![[0.0, 1.0]; 2]))),
        "joint_limits must have 3 (one per joint) entries, got 2"
    );
    assert_eq!(
        msg(desc(0.3, vec![0.3], Some(vec![[0.0, 1.0], [1.0, 0.0]]))),
        "joint_limits[1] must be [lo, hi] with both finite and lo <= hi, got [1, 0]"
    );
    assert!(matches!(
        Arm::new(desc(0.3, vec![0.3, f64::INFINITY], None)),
        Err(KinematicsError::InvalidValue { field, .. }) if field == "link_lengths[1]"
    ));
}

#[test]
fn reach_queries() {
    let a = Arm::paper_five_joint();
    assert_eq!(a.reachable_shell(), (0.0, a.total_length()));
    assert!(a.is_reachable(DVec3::new(0.5, 0.0, 0.2)));
    assert!(a.is_reachable(a.end_effector(&[0.3, 0.0, 0.0, 0.0, 0.0])));
    assert!(!a.is_reachable(DVec3::new(1.0, 0.0, 0.3)));
    assert!(!a.is_reachable(DVec3::NAN));
    // A box in front of the arm, clearly inside; one far away; one straddling the outer shell.
    assert!(a.box_reachable(DVec3::new(0.3, -0.2, 0.0), DVec3::new(0.6, 0.2, 0.3)));
    assert!(!a.box_reachable(DVec3::new(2.0, 2.0, 0.0), DVec3::new(2.5, 2.5, 0.5)));
    assert!(!a.box_reachable(DVec3::new(0.3, -0.2, 0.0), DVec3::new(0.9, 0.2, 0.3)));
    // Only the far corner is out: (0.6, 0.5, -0.3) is 0.98 m from the shoulder.
    assert!(!a.box_reachable(DVec3::new(0.0, 0.0, -0.3), DVec3::new(0.6, 0.5, 0.3)));
    assert!(!a.box_reachable(DVec3::new(0.6, 0.0, 0.0), DVec3::new(0.3, 0.2, 0.3)));

    // Unequal links leave a hole around the shoulder: a box around it is not in reach.
    let b = arm(0.3, &[0.5, 0.2]);
    assert_eq!(b.reachable_shell(), (0.3, 0.7));
    assert!(!b.is_reachable(b.shoulder() + DVec3::new(0.1, 0.0, 0.0)));
    assert!(b.is_reachable(b.shoulder() + DVec3::new(0.0, 0.4, 0.0)));
    assert!(!b.box_reachable(DVec3::new(-0.1, -0.1, 0.2), DVec3::new(0.1, 0.1, 0.4)));
    assert!(b.box_reachable(DVec3::new(0.35, -0.05, 0.25), DVec3::new(0.45, 0.05, 0.35)));
}

fn solve_random_targets(a: &Arm, seed: u64, count: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let s = PostureSampler::default();
    let params = DlsParams::default();
    let n = a.joint_count();
    for _ in 0..count {
        let target = a.end_effector(&s.sample(n, &mut rng));
        let start = s.sample(n, &mut rng);
        let theta = reference::solve(a, &start, target, &params)
            .unwrap_or_else(|e| panic!("target {target} from {start:?}: {e}"));
        assert!(a.end_effector(&theta).distance(target) < params.tolerance);
    }
}

#[test]
fn reference_solves_reachable_targets_five_joint() {
    solve_random_targets(&Arm::paper_five_joint(), 10, 200);
}

#[test]
fn reference_solves_reachable_targets_three_joint() {
    solve_random_targets(&Arm::three_joint(), 11, 200);
}

#[test]
fn track_path_along_a_line_has_small_steps() {
    let a = Arm::paper_five_joint();
    let (from, to) = (DVec3::new(0.3, -0.2, 0.05), DVec3::new(0.6, 0.2, 0.35));
    let targets: Vec<DVec3> = (0..50).map(|k| from.lerp(to, k as f64 / 49.0)).collect();
    let start = [0.0, 0.8, -0.6, -0.6, -0.6];
    let params = DlsParams::default();
    let path = reference::track_path(&a, &start, &targets, &params).unwrap();
    assert_eq!(path.len(), 50);
    for (theta, &t) in path.iter().zip(&targets) {
        assert!(a.end_effector(theta).distance(t) < params.tolerance);
    }
    // Targets are 1.2 cm apart; resolved-rate tracking keeps each joint step well under 0.1 rad.
    let largest = path
        .windows(2)
        .flat_map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max);
    assert!(largest < 0.1, "largest step {largest}");
}

#[test]
fn unreachable_targets_are_errors() {
    let a = Arm::paper_five_joint();
    let start = [0.0, 0.8, -0.6, -0.6, -0.6];
    let far = DVec3::new(2.0, 0.0, 0.3);
    let e = reference::solve(&a, &start, far, &DlsParams::default()).unwrap_err();
    match e {
        KinematicsError::DidNotConverge { residual, .. } => {
            assert!((residual - 1.1).abs() < 1e-3, "residual {residual}")
        }
        other => panic!("unexpected {other}"),
    }
    let targets = [DVec3::new(0.5, 0.0, 0.2), far];
    let e = reference::track_path(&a, &start, &targets, &DlsParams::default()).unwrap_err();
    assert!(
        matches!(e, KinematicsError::PathTarget { index: 1, .. }),
        "{e}"
    );
}

fn wide_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -1.0..2.0f64,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => any::<f64>(),
    ]
}

fn description() -> impl Strategy<Value = YawPitchDescription> {
    (
        wide_f64(),
        prop::collection::vec(wide_f64(), 0..7),
        prop::option::of(prop::collection::vec([wide_f64(), wide_f64()], 0..8)),
    )
        .prop_map(
            |(base_height, link_lengths, joint_limits)| YawPitchDescription {
                base_height,
                link_lengths,
                joint_limits,
            },
        )
}

fn is_valid(d: &YawPitchDescription) -> bool {
    let finite_nonneg = d.base_height.is_finite() && d.base_height >= 0.0;
    let links =
        !d.link_lengths.is_empty() && d.link_lengths.iter().all(|l| l.is_finite() && *l > 0.0);
    let limits = d.joint_limits.as_ref().is_none_or(|lim| {
        lim.len() == d.link_lengths.len() + 1
            && lim
                .iter()
                .all(|[lo, hi]| lo.is_finite() && hi.is_finite() && lo <= hi)
    });
    finite_nonneg && links && limits
}

proptest! {
    #[test]
    fn arm_new_ok_iff_valid(d in description()) {
        let valid = is_valid(&d);
        let result = Arm::new(d.clone());
        prop_assert_eq!(result.is_ok(), valid, "{:?} -> {:?}", d, result);
        if let Ok(a) = result {
            prop_assert_eq!(a.description(), &ArmDescription::from(d.clone()));
            prop_assert_eq!(a.joint_count(), d.link_lengths.len() + 1);
        }
    }

    #[test]
    fn end_effector_lies_within_the_shell(
        links in prop::collection::vec(0.01..1.0f64, 1..7),
        h in 0.0..1.0f64,
        seed in any::<u64>(),
    ) {
        let a = arm(h, &links);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let theta = random_theta(a.joint_count(), &mut rng);
        let p = a.end_effector(&theta);
        let (r_min, r_max) = a.reachable_shell();
        let d = p.distance(a.shoulder());
        let inside = d <= r_max + 1e-12 && d >= r_min - 1e-12;
        prop_assert!(inside, "{} not in [{}, {}]", d, r_min, r_max);
    }
}
