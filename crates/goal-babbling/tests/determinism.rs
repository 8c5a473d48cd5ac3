//! The same seed gives the same learner to the bit; another seed gives another.

mod support;

use goal_babbling::{GoalBabblingParams, Learner, StepRecord};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// `movements` steps of a learner of `seed` (its own stream) in the paper's world (its training
/// targets from the target stream of `seed`).
fn run(seed: u64, movements: usize) -> (Learner, Vec<StepRecord>) {
    run_with(seed, seed, movements)
}

/// `movements` steps of a learner whose own stream is of `learner_seed`, in the paper's world
/// whose training targets are on the target stream of `world_seed`.
fn run_with(learner_seed: u64, world_seed: u64, movements: usize) -> (Learner, Vec<StepRecord>) {
    let mut world = support::paper_world(world_seed);
    let mut learner = Learner::new(
        GoalBabblingParams::five_joint_default(),
        &mut world,
        ChaCha8Rng::seed_from_u64(learner_seed),
    )
    .unwrap();
    let records = (0..movements)
        .map(|_| learner.step(&mut world).unwrap())
        .collect();
    (learner, records)
}

/// Every number of the map, as bits.
fn bits(learner: &Learner) -> Vec<u64> {
    let map = learner.map();
    let mut out = Vec::new();
    for k in 0..map.len() {
        out.extend(map.centre(k).iter().map(|v| v.to_bits()));
        out.extend(map.offset(k).iter().map(|v| v.to_bits()));
        out.extend(map.slope(k).iter().map(|v| v.to_bits()));
    }
    out.extend(learner.noise().a().iter().map(|v| v.to_bits()));
    out.extend(learner.noise().b().iter().map(|v| v.to_bits()));
    out
}

#[test]
fn same_seed_same_bits() {
    let (a, ra) = run(110, 1500);
    let (b, rb) = run(110, 1500);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(ra, rb);
    assert_eq!(a, b);
    let goal = ra[700].goal.unwrap();
    let (ga, gb) = (a.estimate(goal), b.estimate(goal));
    assert_eq!(
        ga.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        gb.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn another_seed_other_bits() {
    let (a, _) = run(110, 300);
    let (b, _) = run(111, 300);
    assert_ne!(bits(&a), bits(&b));
    // Either stream alone: the learner's (its noise, its returns home) or the world's targets.
    let (c, _) = run_with(111, 110, 300);
    let (d, _) = run_with(110, 111, 300);
    assert_ne!(bits(&a), bits(&c));
    assert_ne!(bits(&a), bits(&d));
}
