//! Benchmarks of Goal Babbling's arm movement (babbling and learning) early and late in
//! training, and of the evaluation reach, on the paper's 5-joint arm and the baselines suite's
//! 7-joint arm (seed 100):
//!
//! - `movement/early/N`: the first 1000 movements of a fresh learner (per element: one movement);
//! - `movement/late/N`: 100 movements from the learner of 10 000 movements (restored, untimed,
//!   before every 100);
//! - `reach/gross/N`, `reach/corrected/N`: the suite's 100 test reaches with the map of 10 000
//!   movements, without and with the fine move;
//! - `movement/late-cutoff/N`, `reach/corrected-cutoff/N`: the same with a weight cutoff of 1e-6
//!   (`GoalBabblingParams::weight_cutoff`).
//!
//! ```sh
//! cargo bench -p goal-babbling --features bench --bench movement
//! ```

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use goal_babbling::{GoalBabblingParams, Learner};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use world::{Eyes, PaperWorld, WorkSpace};

struct Setup {
    arm: kinematics::Arm,
    eyes: stereo_vision::StereoPair,
    work_space: WorkSpace,
    params: GoalBabblingParams,
}

/// The weight cutoff of the `-cutoff` benchmarks.
const CUTOFF: f64 = 1e-6;

fn with_cutoff(mut s: Setup) -> Setup {
    s.params.weight_cutoff = CUTOFF;
    s
}

fn setup(joints: usize) -> Setup {
    let world = PaperWorld::new();
    let mut params = GoalBabblingParams::five_joint_default();
    let arm = if joints == 5 {
        world.arm
    } else {
        // The baselines suite's 7-joint body and home posture.
        params.q_home = vec![0.0, 0.6, -0.54, -0.54, -0.54, -0.54, -0.54];
        kinematics::Arm::new(kinematics::YawPitchDescription {
            base_height: 0.30,
            link_lengths: vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07],
            joint_limits: None,
        })
        .expect("valid arm")
    };
    Setup {
        arm,
        eyes: world.eyes,
        work_space: world.work_space,
        params,
    }
}

fn fresh(s: &Setup) -> (Learner, ChaCha8Rng) {
    let mut rng = ChaCha8Rng::seed_from_u64(100);
    let l = Learner::new(s.params.clone(), &s.arm, &s.eyes, &mut rng).expect("learner");
    (l, rng)
}

fn trained(s: &Setup, movements: u64) -> (Learner, ChaCha8Rng) {
    let (mut l, mut rng) = fresh(s);
    l.babble(&s.arm, &s.eyes, &s.work_space, movements, &mut rng)
        .expect("babbling runs");
    (l, rng)
}

fn movements(c: &mut Criterion) {
    let mut group = c.benchmark_group("movement");
    for joints in [5, 7] {
        let s = setup(joints);
        let start = fresh(&s);
        group.throughput(Throughput::Elements(1000));
        group.bench_function(BenchmarkId::new("early", joints), |b| {
            b.iter_batched(
                || start.clone(),
                |(mut l, mut rng)| {
                    l.babble(&s.arm, &s.eyes, &s.work_space, 1000, &mut rng)
                        .expect("babbling runs");
                    (l, rng)
                },
                BatchSize::SmallInput,
            )
        });
        group.throughput(Throughput::Elements(100));
        for (name, s) in [("late", s), ("late-cutoff", with_cutoff(setup(joints)))] {
            let late = trained(&s, 10_000);
            group.bench_function(BenchmarkId::new(name, joints), |b| {
                b.iter_batched(
                    || late.clone(),
                    |(mut l, mut rng)| {
                        l.babble(&s.arm, &s.eyes, &s.work_space, 100, &mut rng)
                            .expect("babbling runs");
                        (l, rng)
                    },
                    BatchSize::SmallInput,
                )
            });
        }
    }
    group.finish();
}

fn reaches(c: &mut Criterion) {
    let mut group = c.benchmark_group("reach");
    for joints in [5, 7] {
        let s = setup(joints);
        let (l, _) = trained(&s, 10_000);
        let mut rng = ChaCha8Rng::seed_from_u64(100 ^ 0x7e57);
        let goals: Vec<[f64; 4]> = (0..100)
            .filter_map(|_| s.eyes.see(s.work_space.sample(&mut rng)))
            .collect();
        group.throughput(Throughput::Elements(goals.len() as u64));
        let cut = with_cutoff(setup(joints));
        let (lc, _) = trained(&cut, 10_000);
        for (name, l, correct) in [
            ("gross", &l, false),
            ("corrected", &l, true),
            ("corrected-cutoff", &lc, true),
        ] {
            group.bench_function(BenchmarkId::new(name, joints), |b| {
                b.iter(|| {
                    for &goal in &goals {
                        black_box(
                            l.reach_corrected(&s.arm, &s.eyes, goal, correct)
                                .expect("reach"),
                        );
                    }
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, movements, reaches);
criterion_main!(benches);
