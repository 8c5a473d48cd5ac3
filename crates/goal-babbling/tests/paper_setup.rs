//! Goal Babbling on the project's real setup (`simulated_world::PaperWorld`: the 5-joint arm, the
//! two cameras, the work space, as a `SimWorld`), judged on the median of three development
//! seeds.
//!
//! The thresholds were fixed before the first run of this test and are not to be loosened: after
//! 5000 arm movements the median over seeds of the mean reach error over 100 test targets is
//! below 5% of `D` (the work space's longest edge, 0.6 m) without the fine move, it is less than
//! half the error of the untrained (constant) estimate, and the visual-feedback fine move makes
//! it smaller still.

mod support;

use goal_babbling::{GoalBabblingParams, Learner};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::Eyes;
use world::{Corrections, ReachTrace};

const MOVEMENTS: u64 = 5000;
const SEEDS: [u64; 3] = [200, 201, 202];
const TEST_TARGETS: usize = 100;

/// The mean reach error over `targets` as a fraction of `D`: (without, with the fine move).
fn errors(learner: &Learner, world: &mut support::Paper, targets: &[glam::DVec3]) -> (f64, f64) {
    let d = world.work_space().linear_dimension();
    let (mut plain, mut corrected) = (0.0, 0.0);
    let mut reach = ReachTrace::default();
    for &p in targets {
        let goal = world.eyes().see(p).expect("test targets are seen");
        learner
            .reach_corrected(world, &goal, &Corrections::PAPER, &mut reach)
            .unwrap();
        let arm = world.body();
        plain += (arm.end_effector(reach.posture(0)) - p).length() / d;
        corrected += (arm.end_effector(reach.final_posture()) - p).length() / d;
    }
    let n = targets.len() as f64;
    (plain / n, corrected / n)
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

#[test]
fn the_reach_error_falls_below_five_percent_of_d() {
    let (mut before, mut after, mut after_fine) = (Vec::new(), Vec::new(), Vec::new());
    for seed in SEEDS {
        let mut world = support::paper_world(seed);
        let targets = support::test_targets(world.work_space(), seed, TEST_TARGETS);
        let mut learner = Learner::new(
            GoalBabblingParams::five_joint_default(),
            &mut world,
            ChaCha8Rng::seed_from_u64(seed),
        )
        .unwrap();
        before.push(errors(&learner, &mut world, &targets).0);
        learner.babble(&mut world, MOVEMENTS).unwrap();
        assert_eq!(learner.stats().movements, MOVEMENTS);
        assert!(learner.map().is_finite());
        let (plain, fine) = errors(&learner, &mut world, &targets);
        after.push(plain);
        after_fine.push(fine);
    }
    let (before, after, after_fine) = (median(before), median(after), median(after_fine));
    assert!(
        after < 0.05,
        "median mean error after {MOVEMENTS}: {after} D"
    );
    assert!(after < 0.5 * before, "{after} D after vs {before} D before");
    assert!(
        after_fine < after,
        "fine move {after_fine} D vs {after} D without"
    );
}
