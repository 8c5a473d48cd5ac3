//! Benchmarks of Goal Babbling's arm movement (babbling and learning) early and late in
//! training, and of the evaluation reach, on the paper's 5-joint arm and the baselines suite's
//! 7-joint arm (seed 100: the learner's stream ChaCha8 of the seed, the world's training targets
//! its stream 1):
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
use simulated_world::{Eyes, PaperWorld, SimWorld, WorkSpace};
use world::{Corrections, ReachTrace};

/// The world the learner babbles in: an arm seen by the paper's cameras.
type World = SimWorld<kinematics::Arm, stereo_vision::StereoPair>;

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

fn fresh(s: &Setup) -> (Learner, World) {
    let mut targets = ChaCha8Rng::seed_from_u64(100);
    targets.set_stream(1);
    let mut w = SimWorld::new(s.arm.clone(), s.eyes.clone(), s.work_space, targets);
    let rng = ChaCha8Rng::seed_from_u64(100);
    let l = Learner::new(s.params.clone(), &mut w, rng).expect("learner");
    (l, w)
}

fn trained(s: &Setup, movements: u64) -> (Learner, World) {
    let (mut l, mut w) = fresh(s);
    l.babble(&mut w, movements).expect("babbling runs");
    (l, w)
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
                |(mut l, mut w)| {
                    l.babble(&mut w, 1000).expect("babbling runs");
                    (l, w)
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
                    |(mut l, mut w)| {
                        l.babble(&mut w, 100).expect("babbling runs");
                        (l, w)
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
        let (l, mut w) = trained(&s, 10_000);
        let mut rng = ChaCha8Rng::seed_from_u64(100 ^ 0x7e57);
        let goals: Vec<[f64; 4]> = (0..100)
            .filter_map(|_| s.eyes.see(s.work_space.sample(&mut rng)))
            .collect();
        group.throughput(Throughput::Elements(goals.len() as u64));
        let cut = with_cutoff(setup(joints));
        let (lc, _) = trained(&cut, 10_000);
        // The gross move alone, and the paper's reach: one fine move.
        let gross = Corrections {
            max: 0,
            ..Corrections::PAPER
        };
        let mut r = ReachTrace::default();
        for (name, l, corrections) in [
            ("gross", &l, gross),
            ("corrected", &l, Corrections::PAPER),
            ("corrected-cutoff", &lc, Corrections::PAPER),
        ] {
            group.bench_function(BenchmarkId::new(name, joints), |b| {
                b.iter(|| {
                    for goal in &goals {
                        l.reach_corrected(&mut w, goal, &corrections, &mut r)
                            .expect("reach");
                        black_box(r.final_posture());
                    }
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, movements, reaches);
criterion_main!(benches);
