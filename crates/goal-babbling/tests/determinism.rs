//! The same seed gives the same learner to the bit; another seed gives another.

use goal_babbling::{GoalBabblingParams, Learner, StepRecord};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use world::PaperWorld;

fn run(seed: u64, movements: usize) -> (Learner, Vec<StepRecord>) {
    let setup = PaperWorld::new();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut learner = Learner::new(
        GoalBabblingParams::five_joint_default(),
        &setup.arm,
        &setup.eyes,
        &mut rng,
    )
    .unwrap();
    let records = (0..movements)
        .map(|_| {
            learner
                .step(&setup.arm, &setup.eyes, &setup.work_space, &mut rng)
                .unwrap()
        })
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
    let (ga, gb) = (a.reach(goal), b.reach(goal));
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
}
