//! A linear world, where the inverse kinematics is one linear map: an arm whose end effector is
//! `p0 + P theta` (3 joints, `P` invertible) and eyes that see `x = C (p - p_ref)` (`C` 4 x 3 of
//! rank 3). On the image of the work space the inverse is `g*(x) = P^-1 (C^+ x + p_ref - p0)` and
//! its Jacobian along the image is `P^-1` (`M C = P^-1`). The learner must find it.

use glam::{DMat3, DVec3};
use goal_babbling::{GoalBabblingError, GoalBabblingParams, Learner, MoveKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use world::{Body, Eyes, WorkSpace};

#[derive(Clone)]
struct LinearArm {
    p0: DVec3,
    /// Columns: the end effector's velocity per joint.
    p: DMat3,
}

impl Body for LinearArm {
    fn joint_count(&self) -> usize {
        3
    }
    fn end_effector(&self, theta: &[f64]) -> DVec3 {
        self.p0 + self.p * DVec3::new(theta[0], theta[1], theta[2])
    }
}

struct LinearEyes {
    p_ref: DVec3,
    /// Rows of `C`.
    c: [DVec3; 4],
}

impl Eyes for LinearEyes {
    fn see(&self, point: DVec3) -> Option<[f64; 4]> {
        let d = point - self.p_ref;
        Some(self.c.map(|row| row.dot(d)))
    }
}

fn world() -> (LinearArm, LinearEyes, WorkSpace) {
    let arm = LinearArm {
        p0: DVec3::new(0.5, 0.0, 0.1),
        p: DMat3::from_cols(
            DVec3::new(0.5, 0.0, 0.1),
            DVec3::new(0.1, 0.4, 0.0),
            DVec3::new(0.0, 0.1, 0.3),
        ),
    };
    let eyes = LinearEyes {
        p_ref: DVec3::new(0.5, 0.0, 0.1),
        c: [
            DVec3::new(0.9, 0.0, 0.0),
            DVec3::new(0.0, 0.9, 0.0),
            DVec3::new(0.0, 0.0, 0.9),
            DVec3::new(0.4, 0.4, 0.4),
        ],
    };
    let ws = WorkSpace::new([0.4, -0.1, 0.0], [0.6, 0.1, 0.2]).unwrap();
    (arm, eyes, ws)
}

/// The true inverse at a point of the work space.
fn true_inverse(arm: &LinearArm, p: DVec3) -> DVec3 {
    arm.p.inverse() * (p - arm.p0)
}

fn params() -> GoalBabblingParams {
    GoalBabblingParams {
        q_home: vec![0.0; 3],
        ..GoalBabblingParams::five_joint_default()
    }
}

/// The largest distance (m) between the true and the learned inverse over 100 work-space points.
fn worst_posture_error(
    learner: &Learner,
    arm: &LinearArm,
    eyes: &LinearEyes,
    ws: &WorkSpace,
) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..100)
        .map(|_| {
            let p = ws.sample(&mut rng);
            let g = learner.reach(eyes.see(p).unwrap());
            (DVec3::new(g[0], g[1], g[2]) - true_inverse(arm, p)).length()
        })
        .fold(0.0, f64::max)
}

#[test]
fn one_linear_model_finds_the_inverse() {
    let (arm, eyes, ws) = world();
    let params = GoalBabblingParams {
        max_prototypes: 1,
        radius: 0.2,
        ..params()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(100);
    let mut learner = Learner::new(params, &arm, &eyes, &mut rng).unwrap();
    let before = worst_posture_error(&learner, &arm, &eyes, &ws);
    learner.babble(&arm, &eyes, &ws, 20_000, &mut rng).unwrap();
    assert_eq!(learner.map().len(), 1);
    let after = worst_posture_error(&learner, &arm, &eyes, &ws);
    assert!(before > 0.1, "{before}");
    assert!(after < 1e-12, "worst posture error {after} rad");
    // The slope along the image of the work space is P^-1: M C = P^-1.
    let m = learner.map().slope(0);
    let want = arm.p.inverse();
    for i in 0..3 {
        for j in 0..3 {
            let mc: f64 = (0..4).map(|k| m[i * 4 + k] * eyes.c[k][j]).sum();
            assert!((mc - want.col(j)[i]).abs() < 1e-6, "(M C)[{i}][{j}] = {mc}");
        }
    }
}

#[test]
fn a_map_of_many_local_models_finds_the_inverse() {
    let (arm, eyes, ws) = world();
    let mut rng = ChaCha8Rng::seed_from_u64(101);
    let mut learner = Learner::new(params(), &arm, &eyes, &mut rng).unwrap();
    // Slower than one model: the corners of the work space are seldom visited, and their local
    // models converge last (2.4e-3 rad at 40 000 movements, 4.7e-4 at 120 000 on this seed).
    learner.babble(&arm, &eyes, &ws, 120_000, &mut rng).unwrap();
    assert!(learner.map().len() > 10, "{}", learner.map().len());
    let after = worst_posture_error(&learner, &arm, &eyes, &ws);
    assert!(after < 1e-3, "worst posture error {after} rad");
}

#[test]
fn a_tool_pickup_is_a_new_arm_and_is_learned_again() {
    let (arm, eyes, ws) = world();
    let mut rng = ChaCha8Rng::seed_from_u64(102);
    let mut learner = Learner::new(params(), &arm, &eyes, &mut rng).unwrap();
    learner.babble(&arm, &eyes, &ws, 10_000, &mut rng).unwrap();
    // The tool: the end effector 2 cm further along x, whatever the posture.
    let tool = LinearArm {
        p0: arm.p0 + DVec3::new(0.02, 0.0, 0.0),
        ..arm.clone()
    };
    let reach_error = |learner: &Learner, arm: &LinearArm| {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        (0..100)
            .map(|_| {
                let p = ws.sample(&mut rng);
                (arm.end_effector(&learner.reach(eyes.see(p).unwrap())) - p).length()
            })
            .sum::<f64>()
            / 100.0
    };
    let just_after = reach_error(&learner, &tool);
    assert!(just_after > 0.015, "{just_after}");
    learner.babble(&tool, &eyes, &ws, 5_000, &mut rng).unwrap();
    let later = reach_error(&learner, &tool);
    assert!(later < 0.1 * just_after, "{later} m vs {just_after} m");
}

#[test]
fn the_fine_move_corrects_with_the_maps_own_slope() {
    // With one trained linear model, the fine move from any seen posture lands on the goal.
    let (arm, eyes, ws) = world();
    let params = GoalBabblingParams {
        max_prototypes: 1,
        radius: 0.2,
        ..params()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(103);
    let mut learner = Learner::new(params, &arm, &eyes, &mut rng).unwrap();
    learner.babble(&arm, &eyes, &ws, 20_000, &mut rng).unwrap();
    let p = DVec3::new(0.55, 0.05, 0.15);
    let goal = eyes.see(p).unwrap();
    // A deliberately wrong gross posture, and where it was seen.
    let gross = [0.1, -0.2, 0.05];
    let seen = eyes.see(arm.end_effector(&gross)).unwrap();
    let fine = learner.fine_move(goal, &gross, seen);
    assert!((arm.end_effector(&fine) - p).length() < 1e-6);
    let reach = learner.reach_corrected(&arm, &eyes, goal, true).unwrap();
    assert_eq!(reach.movements, 2);
    assert!((arm.end_effector(reach.final_posture()) - p).length() < 1e-6);
    let reach = learner.reach_corrected(&arm, &eyes, goal, false).unwrap();
    assert_eq!((reach.movements, reach.fine.is_none()), (1, true));
}

#[test]
fn movements_are_counted_one_a_step() {
    let (arm, eyes, ws) = world();
    let params = GoalBabblingParams {
        steps_per_line: 4,
        home_steps: 3,
        p_home: 1.0,
        ..params()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(104);
    let mut learner = Learner::new(params, &arm, &eyes, &mut rng).unwrap();
    // With p_home = 1: 4 goal movements, then 3 home movements, and again.
    let kinds: Vec<MoveKind> = (0..14)
        .map(|_| learner.step(&arm, &eyes, &ws, &mut rng).unwrap().kind)
        .collect();
    let (g, h) = (MoveKind::Goal, MoveKind::Home);
    assert_eq!(kinds, [g, g, g, g, h, h, h, g, g, g, g, h, h, h]);
    let s = learner.stats();
    assert_eq!(
        (s.movements, s.goal_movements, s.home_movements),
        (14, 8, 6)
    );
    assert_eq!((s.lines, s.home_returns), (2, 2));
    // The last home movement is exactly at q_home.
    let last = learner.step(&arm, &eyes, &ws, &mut rng).unwrap();
    assert_eq!(last.kind, MoveKind::Goal);
}

#[test]
fn the_last_movement_of_a_return_is_home_and_a_line_ends_at_its_target() {
    let (arm, eyes, ws) = world();
    let params = GoalBabblingParams {
        steps_per_line: 3,
        home_steps: 2,
        p_home: 1.0,
        ..params()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(105);
    let mut learner = Learner::new(params, &arm, &eyes, &mut rng).unwrap();
    let recs: Vec<_> = (0..5)
        .map(|_| learner.step(&arm, &eyes, &ws, &mut rng).unwrap())
        .collect();
    assert_eq!(recs[4].posture, vec![0.0; 3]);
    // Goals on a straight line from home: equal steps.
    let g: Vec<[f64; 4]> = recs[..3].iter().map(|r| r.goal.unwrap()).collect();
    let home = eyes.see(arm.end_effector(&[0.0; 3])).unwrap();
    for j in 0..4 {
        let step = g[0][j] - home[j];
        assert!((g[1][j] - g[0][j] - step).abs() < 1e-15);
        assert!((g[2][j] - g[1][j] - step).abs() < 1e-15);
    }
}

#[test]
fn an_arm_of_the_wrong_size_is_an_error() {
    let (arm, eyes, ws) = world();
    let mut rng = ChaCha8Rng::seed_from_u64(106);
    let five = GoalBabblingParams::five_joint_default();
    assert_eq!(
        Learner::new(five, &arm, &eyes, &mut rng).unwrap_err(),
        GoalBabblingError::JointCount { want: 5, got: 3 }
    );
    let mut learner = Learner::new(params(), &arm, &eyes, &mut rng).unwrap();
    struct TwoJoints;
    impl Body for TwoJoints {
        fn joint_count(&self) -> usize {
            2
        }
        fn end_effector(&self, _: &[f64]) -> DVec3 {
            unreachable!("never moved")
        }
    }
    let before = learner.clone();
    assert!(matches!(
        learner.step(&TwoJoints, &eyes, &ws, &mut rng),
        Err(GoalBabblingError::JointCount { want: 3, got: 2 })
    ));
    assert!(
        learner
            .reach_corrected(&TwoJoints, &eyes, [0.0; 4], true)
            .is_err()
    );
    assert_eq!(learner, before);
}

#[test]
fn blind_eyes_are_errors_not_panics() {
    let (arm, _, ws) = world();
    struct Blind;
    impl Eyes for Blind {
        fn see(&self, _: DVec3) -> Option<[f64; 4]> {
            None
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(107);
    assert_eq!(
        Learner::new(params(), &arm, &Blind, &mut rng).unwrap_err(),
        GoalBabblingError::HomeUnseen
    );
    // Eyes that see only the home position: no target can be drawn.
    struct OnlyHome(DVec3);
    impl Eyes for OnlyHome {
        fn see(&self, p: DVec3) -> Option<[f64; 4]> {
            (p == self.0).then_some([0.0; 4])
        }
    }
    let eyes = OnlyHome(arm.p0);
    let mut learner = Learner::new(params(), &arm, &eyes, &mut rng).unwrap();
    let err = learner.step(&arm, &eyes, &ws, &mut rng).unwrap_err();
    assert_eq!(err, GoalBabblingError::NoVisibleTarget { draws: 1000 });
    assert!(err.to_string().starts_with("work_space: expected"));
}

#[test]
fn unseen_outcomes_are_counted_and_not_learned() {
    // Eyes that cannot see past x = 0.56: targets there are drawn again, outcomes there are
    // not learned (nor the movement after one).
    struct Partial(LinearEyes);
    impl Eyes for Partial {
        fn see(&self, p: DVec3) -> Option<[f64; 4]> {
            if p.x > 0.56 { None } else { self.0.see(p) }
        }
    }
    let (arm, eyes, ws) = world();
    let eyes = Partial(eyes);
    let mut rng = ChaCha8Rng::seed_from_u64(108);
    let mut learner = Learner::new(params(), &arm, &eyes, &mut rng).unwrap();
    let records: Vec<_> = (0..3000)
        .map(|_| learner.step(&arm, &eyes, &ws, &mut rng).unwrap())
        .collect();
    let s = *learner.stats();
    assert!(s.unseen > 0 && s.unseen_targets > 0, "{s:?}");
    for (k, r) in records.iter().enumerate() {
        if r.seen.is_none() {
            assert!(r.weight.is_none() && r.error.is_none());
            if let Some(next) = records.get(k + 1) {
                assert!(next.weight.is_none());
            }
        }
    }
    let learned = records.iter().filter(|r| r.weight.is_some()).count() as u64;
    assert_eq!(s.learned, learned);
    assert!(learner.map().is_finite());
}

/// Iterated corrections through the map's own slope: the first is the one-correction reach's
/// fine move; on a partly learnt map more corrections bring the end effector closer, and a
/// reach allowed many corrections answers for every smaller number.
#[test]
fn iterated_corrections_continue_the_fine_move() {
    let (arm, eyes, ws) = world();
    let mut rng = ChaCha8Rng::seed_from_u64(103);
    let mut learner = Learner::new(params(), &arm, &eyes, &mut rng).unwrap();
    learner.babble(&arm, &eyes, &ws, 3000, &mut rng).unwrap();
    let (mut one, mut three) = (Vec::new(), Vec::new());
    for _ in 0..50 {
        let x = ws.sample(&mut rng);
        let goal = eyes.see(x).unwrap();
        let it = learner.reach_iterated(&arm, &eyes, goal, 5).unwrap();
        let single = learner.reach_corrected(&arm, &eyes, goal, true).unwrap();
        assert_eq!(it.postures[0], single.gross);
        if it.kept >= 1 {
            assert_eq!(Some(&it.postures[1]), single.fine.as_ref());
        }
        for max in 0..=5 {
            let fewer = learner.reach_iterated(&arm, &eyes, goal, max).unwrap();
            assert_eq!(it.kept_within(max), fewer.kept, "max {max}");
        }
        let miss = |k: usize| (arm.end_effector(&it.postures[it.kept_within(k)]) - x).length();
        one.push(miss(1));
        three.push(miss(3));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(
        mean(&three) < mean(&one),
        "{} vs {}",
        mean(&three),
        mean(&one)
    );
}
