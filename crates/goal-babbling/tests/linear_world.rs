//! A linear world, where the inverse kinematics is one linear map: an arm whose end effector is
//! `p0 + P theta` (3 joints, `P` invertible) and eyes that see `x = C (p - p_ref)` (`C` 4 x 3 of
//! rank 3). On the image of the work space the inverse is `g*(x) = P^-1 (C^+ x + p_ref - p0)` and
//! its Jacobian along the image is `P^-1` (`M C = P^-1`). The learner must find it. The arm and
//! the eyes are a simulated [`Body`] and [`Eyes`], driven through a [`SimWorld`] whose training
//! targets come from the target stream of the learner's seed.

use glam::{DMat3, DVec3};
use goal_babbling::{GoalBabblingError, GoalBabblingParams, Learner, MoveKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Body, Eyes, SimWorld, WorkSpace};
use world::{Corrections, GroundTruth, ReachTrace};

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

#[derive(Clone)]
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
    fn image_scale(&self) -> f64 {
        1.0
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

/// The linear world as a [`World`](world::World).
type Linear = SimWorld<LinearArm, LinearEyes>;

/// `arm` seen by `eyes`, its training targets drawn from `ws` on the target stream of `seed`
/// (ChaCha8 of the seed, stream 1; the learner's own stream is the seed's stream 0).
fn sim<B: Body, E: Eyes>(arm: B, eyes: E, ws: WorkSpace, seed: u64) -> SimWorld<B, E> {
    let mut targets = ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    SimWorld::new(arm, eyes, ws, targets)
}

fn linear(seed: u64) -> Linear {
    let (arm, eyes, ws) = world();
    sim(arm, eyes, ws, seed)
}

/// A learner of `params` in `world`, its own stream ChaCha8 of `seed` (stream 0).
fn learner<W: world::World>(params: GoalBabblingParams, world: &mut W, seed: u64) -> Learner {
    Learner::new(params, world, ChaCha8Rng::seed_from_u64(seed)).unwrap()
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
/// (The eyes' image scale is 1: the learner's coordinates are the eyes' images.)
fn worst_posture_error(learner: &Learner, world: &Linear) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..100)
        .map(|_| {
            let p = world.work_space().sample(&mut rng);
            let g = learner.estimate(world.eyes().see(p).unwrap());
            (DVec3::new(g[0], g[1], g[2]) - true_inverse(world.body(), p)).length()
        })
        .fold(0.0, f64::max)
}

#[test]
fn one_linear_model_finds_the_inverse() {
    let mut world = linear(100);
    let params = GoalBabblingParams {
        max_prototypes: 1,
        radius: 0.2,
        ..params()
    };
    let mut learner = learner(params, &mut world, 100);
    let before = worst_posture_error(&learner, &world);
    learner.babble(&mut world, 20_000).unwrap();
    assert_eq!(learner.map().len(), 1);
    let after = worst_posture_error(&learner, &world);
    assert!(before > 0.1, "{before}");
    assert!(after < 1e-12, "worst posture error {after} rad");
    // The slope along the image of the work space is P^-1: M C = P^-1.
    let (arm, eyes) = (world.body(), world.eyes());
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
    let mut world = linear(101);
    let mut learner = learner(params(), &mut world, 101);
    // Slower than one model: the corners of the work space are seldom visited, and their local
    // models converge last (1.2e-3 rad at 40 000 movements, 2.8e-4 at 120 000 on this seed).
    learner.babble(&mut world, 120_000).unwrap();
    assert!(learner.map().len() > 10, "{}", learner.map().len());
    let after = worst_posture_error(&learner, &world);
    assert!(after < 1e-3, "worst posture error {after} rad");
}

#[test]
fn a_tool_pickup_is_a_new_arm_and_is_learned_again() {
    let mut world = linear(102);
    let mut learner = learner(params(), &mut world, 102);
    learner.babble(&mut world, 10_000).unwrap();
    // The tool: the end effector 2 cm further along x, whatever the posture.
    let arm = world.body().clone();
    let tool = LinearArm {
        p0: arm.p0 + DVec3::new(0.02, 0.0, 0.0),
        ..arm
    };
    world.set_body(tool);
    let reach_error = |learner: &Learner, world: &Linear| {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        (0..100)
            .map(|_| {
                let p = world.work_space().sample(&mut rng);
                let g = learner.estimate(world.eyes().see(p).unwrap());
                (world.body().end_effector(&g) - p).length()
            })
            .sum::<f64>()
            / 100.0
    };
    let just_after = reach_error(&learner, &world);
    assert!(just_after > 0.015, "{just_after}");
    learner.babble(&mut world, 5_000).unwrap();
    let later = reach_error(&learner, &world);
    assert!(later < 0.1 * just_after, "{later} m vs {just_after} m");
}

#[test]
fn the_fine_move_corrects_with_the_maps_own_slope() {
    // With one trained linear model, the fine move from any seen posture lands on the goal.
    let mut world = linear(103);
    let params = GoalBabblingParams {
        max_prototypes: 1,
        radius: 0.2,
        ..params()
    };
    let mut learner = learner(params, &mut world, 103);
    learner.babble(&mut world, 20_000).unwrap();
    let (arm, eyes) = (world.body().clone(), world.eyes().clone());
    let p = DVec3::new(0.55, 0.05, 0.15);
    let goal = eyes.see(p).unwrap();
    // A deliberately wrong gross posture, and where it was seen.
    let gross = [0.1, -0.2, 0.05];
    let seen = eyes.see(arm.end_effector(&gross)).unwrap();
    let fine = learner.fine_move(goal, &gross, seen);
    assert!((arm.end_effector(&fine) - p).length() < 1e-6);
    // The paper's reach: the gross move and one fine move, kept.
    let mut reach = ReachTrace::default();
    learner
        .reach_corrected(&mut world, &goal, &Corrections::PAPER, &mut reach)
        .unwrap();
    assert_eq!((reach.steps(), reach.kept()), (2, 1));
    assert!((arm.end_effector(reach.final_posture()) - p).length() < 1e-6);
    assert_eq!(
        world.effector_position(),
        Some(arm.end_effector(reach.posture(1)))
    );
    // No correction allowed: the gross move alone.
    let gross_only = Corrections {
        max: 0,
        ..Corrections::PAPER
    };
    learner
        .reach_corrected(&mut world, &goal, &gross_only, &mut reach)
        .unwrap();
    assert_eq!((reach.steps(), reach.kept()), (1, 0));
}

#[test]
fn movements_are_counted_one_a_step() {
    let mut world = linear(104);
    let params = GoalBabblingParams {
        steps_per_line: 4,
        home_steps: 3,
        p_home: 1.0,
        ..params()
    };
    let mut learner = learner(params, &mut world, 104);
    // With p_home = 1: 4 goal movements, then 3 home movements, and again.
    let kinds: Vec<MoveKind> = (0..14)
        .map(|_| learner.step(&mut world).unwrap().kind)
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
    let last = learner.step(&mut world).unwrap();
    assert_eq!(last.kind, MoveKind::Goal);
}

#[test]
fn the_last_movement_of_a_return_is_home_and_a_line_ends_at_its_target() {
    let mut world = linear(105);
    let params = GoalBabblingParams {
        steps_per_line: 3,
        home_steps: 2,
        p_home: 1.0,
        ..params()
    };
    let mut learner = learner(params, &mut world, 105);
    let recs: Vec<_> = (0..5).map(|_| learner.step(&mut world).unwrap()).collect();
    assert_eq!(recs[4].posture, vec![0.0; 3]);
    // Goals on a straight line from home: equal steps.
    let g: Vec<[f64; 4]> = recs[..3].iter().map(|r| r.goal.unwrap()).collect();
    let home = world
        .eyes()
        .see(world.body().end_effector(&[0.0; 3]))
        .unwrap();
    for j in 0..4 {
        let step = g[0][j] - home[j];
        assert!((g[1][j] - g[0][j] - step).abs() < 1e-15);
        assert!((g[2][j] - g[1][j] - step).abs() < 1e-15);
    }
}

#[test]
fn an_arm_of_the_wrong_size_is_an_error() {
    let (arm, eyes, ws) = world();
    let mut world = sim(arm, &eyes, ws, 106);
    let five = GoalBabblingParams::five_joint_default();
    assert_eq!(
        Learner::new(five, &mut world, ChaCha8Rng::seed_from_u64(106)).unwrap_err(),
        GoalBabblingError::JointCount { want: 5, got: 3 }
    );
    let mut learner = learner(params(), &mut world, 106);
    struct TwoJoints;
    impl Body for TwoJoints {
        fn joint_count(&self) -> usize {
            2
        }
        fn end_effector(&self, _: &[f64]) -> DVec3 {
            unreachable!("never moved")
        }
    }
    let mut two = sim(TwoJoints, &eyes, ws, 106);
    let before = learner.clone();
    assert!(matches!(
        learner.step(&mut two),
        Err(GoalBabblingError::JointCount { want: 3, got: 2 })
    ));
    let mut reach = ReachTrace::default();
    assert!(
        learner
            .reach_corrected(&mut two, &[0.0; 4], &Corrections::PAPER, &mut reach)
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
        fn image_scale(&self) -> f64 {
            1.0
        }
    }
    let mut blind = sim(&arm, Blind, ws, 107);
    assert_eq!(
        Learner::new(params(), &mut blind, ChaCha8Rng::seed_from_u64(107)).unwrap_err(),
        GoalBabblingError::HomeUnseen
    );
    // Eyes that see only the home position: no target can be drawn.
    struct OnlyHome(DVec3);
    impl Eyes for OnlyHome {
        fn see(&self, p: DVec3) -> Option<[f64; 4]> {
            (p == self.0).then_some([0.0; 4])
        }
        fn image_scale(&self) -> f64 {
            1.0
        }
    }
    let mut world = sim(&arm, OnlyHome(arm.p0), ws, 107);
    let mut learner = learner(params(), &mut world, 107);
    let err = learner.step(&mut world).unwrap_err();
    assert_eq!(err, GoalBabblingError::NoVisibleTarget { draws: 1000 });
    assert!(err.to_string().starts_with("the world's targets: expected"));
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
        fn image_scale(&self) -> f64 {
            self.0.image_scale()
        }
    }
    let (arm, eyes, ws) = world();
    let mut world = sim(arm, Partial(eyes), ws, 108);
    let mut learner = learner(params(), &mut world, 108);
    let records: Vec<_> = (0..3000)
        .map(|_| learner.step(&mut world).unwrap())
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
    let mut world = linear(103);
    let mut learner = learner(params(), &mut world, 103);
    learner.babble(&mut world, 3000).unwrap();
    let (arm, eyes, ws) = (
        world.body().clone(),
        world.eyes().clone(),
        *world.work_space(),
    );
    // The test targets, from a stream of their own (the learner and the world keep theirs).
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut it, mut single, mut fewer) = (
        ReachTrace::default(),
        ReachTrace::default(),
        ReachTrace::default(),
    );
    let (mut one, mut three) = (Vec::new(), Vec::new());
    for _ in 0..50 {
        let x = ws.sample(&mut rng);
        let goal = eyes.see(x).unwrap();
        learner
            .reach_corrected(&mut world, &goal, &Corrections::up_to(5), &mut it)
            .unwrap();
        learner
            .reach_corrected(&mut world, &goal, &Corrections::PAPER, &mut single)
            .unwrap();
        assert_eq!(it.posture(0), single.posture(0));
        if it.kept() >= 1 {
            assert_eq!(single.steps(), 2);
            assert_eq!(it.posture(1), single.posture(1));
        }
        for max in 0..=5 {
            learner
                .reach_corrected(&mut world, &goal, &Corrections::up_to(max), &mut fewer)
                .unwrap();
            assert_eq!(it.kept_within(max), fewer.kept(), "max {max}");
        }
        let miss = |k: usize| (arm.end_effector(it.posture(it.kept_within(k))) - x).length();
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
