//! A fixed workload for profilers and instruction counters: Goal Babbling on the paper's setup
//! (the 5-joint arm, or with `COUNT_JOINTS=7` the baselines suite's 7-joint arm), seed
//! `COUNT_SEED` (default 100: the learner's stream ChaCha8 of the seed, the world's training
//! targets its stream 1), with `COUNT_CUTOFF=1e-6` the weight cutoff
//! (`GoalBabblingParams::weight_cutoff`, default 0: every prototype weighs). Each phase is a function of its own, so that callgrind gives its
//! inclusive cost:
//!
//! - `early_movements`: the first 1000 movements of a fresh learner;
//! - `late_movements`: 1000 movements after 10 000 (run untimed in `warm_up`);
//! - `eval_reaches`: 1000 reaches with the fine move (10 x the suite's 100 test targets) with the
//!   map of 11 000 movements;
//! - `part_weights`, `part_output`, `part_slope`, `part_learn`, `part_nearest`: 1000 calls each of
//!   the map's `normalised_weights`, `output`, `weighted_slope`, `learn` and `nearest_distance` on
//!   that map (at the seen outcomes of 1000 more movements), and `part_noise`, `part_body`: 1000
//!   steps of the exploration noise's walk and 1000 postures through the arm and the eyes;
//! - `suite_seed` (only with `COUNT_SUITE=1`): one seed as the baselines suite runs it, 20 000
//!   movements with 100 test reaches with the fine move every 200, and on the 5-joint arm the
//!   tool fork at 14 000 (last link +45 mm) measured every 20 movements for 1000, then every 200.
//!
//! ```sh
//! cargo bench -p goal-babbling --bench count --no-run
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/gb.cg target/release/deps/count-*
//! callgrind_annotate --inclusive=yes /tmp/gb.cg | grep -E 'movements|reaches|suite_seed'
//! ```
//!
//! Its only output: each phase's wall time per movement or reach and a hash of every bit of the
//! final learner (equal before and after an optimisation means bit-exact).
//!
//! What it measured, round by round: `docs/performance.md` (Goal Babbling).
#![allow(clippy::print_stdout, missing_docs)]

use std::hint::black_box;
use std::time::Instant;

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

fn setup(joints: usize) -> Setup {
    let world = PaperWorld::new();
    let mut params = GoalBabblingParams::five_joint_default();
    let arm = match joints {
        5 => world.arm,
        7 => {
            params.q_home = vec![0.0, 0.6, -0.54, -0.54, -0.54, -0.54, -0.54];
            kinematics::Arm::new(kinematics::YawPitchDescription {
                base_height: 0.30,
                link_lengths: vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07],
                joint_limits: None,
            })
            .expect("valid arm")
        }
        n => panic!("COUNT_JOINTS: 5 or 7, got {n}"),
    };
    if let Some(cutoff) = std::env::var("COUNT_CUTOFF")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.weight_cutoff = cutoff;
    }
    Setup {
        arm,
        eyes: world.eyes,
        work_space: world.work_space,
        params,
    }
}

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A fresh learner of `seed` (its own stream ChaCha8 of the seed) in the world of `s`, whose
/// training targets come from the seed's stream 1.
fn fresh(s: &Setup, seed: u64) -> (Learner, World) {
    let mut targets = ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    let mut w = SimWorld::new(s.arm.clone(), s.eyes.clone(), s.work_space, targets);
    let rng = ChaCha8Rng::seed_from_u64(seed);
    let l = Learner::new(s.params.clone(), &mut w, rng).expect("learner");
    (l, w)
}

fn babble(l: &mut Learner, w: &mut World, n: u64) {
    l.babble(w, n).expect("babbling runs");
}

// The phases return different counters, so that the linker does not fold them into one symbol.
#[inline(never)]
fn early_movements(l: &mut Learner, w: &mut World) -> usize {
    babble(l, w, 1000);
    l.map().len()
}

#[inline(never)]
fn warm_up(l: &mut Learner, w: &mut World) {
    babble(l, w, 9000);
}

#[inline(never)]
fn late_movements(l: &mut Learner, w: &mut World) -> u64 {
    babble(l, w, 1000);
    l.stats().learned
}

/// The suite's error measure: the mean distance to the targets, without and with the fine move.
fn test_error(l: &Learner, w: &mut World, targets: &[(glam::DVec3, [f64; 4])]) -> f64 {
    let mut sum = 0.0;
    let mut r = ReachTrace::default();
    for (x, goal) in targets {
        l.reach_corrected(w, goal, &Corrections::PAPER, &mut r)
            .expect("reach");
        let arm = w.body();
        sum += (arm.end_effector(r.posture(0)) - *x).length();
        sum += (arm.end_effector(r.final_posture()) - *x).length();
    }
    sum
}

#[inline(never)]
fn eval_reaches(l: &Learner, w: &mut World, targets: &[(glam::DVec3, [f64; 4])]) -> f64 {
    (0..10).map(|_| test_error(l, w, targets)).sum()
}

#[inline(never)]
fn suite_seed(s: &Setup, seed: u64, targets: &[(glam::DVec3, [f64; 4])]) -> (Learner, f64) {
    const BUDGET: u64 = 20_000;
    const PICKUP: u64 = 14_000;
    let (mut l, mut w) = fresh(s, seed);
    let mut sum = test_error(&l, &mut w, targets);
    let mut fork = None;
    for _ in 0..BUDGET / 200 {
        babble(&mut l, &mut w, 200);
        if l.stats().movements == PICKUP && s.arm.joint_count() == 5 {
            fork = Some((l.clone(), w.clone()));
        }
        sum += test_error(&l, &mut w, targets);
    }
    if let Some((mut tooled, mut w)) = fork {
        w.set_body(s.arm.with_tool(0.045).expect("tool arm"));
        while tooled.stats().movements < BUDGET {
            let m = tooled.stats().movements;
            let every = if m < PICKUP + 1000 { 20 } else { 200 };
            sum += test_error(&tooled, &mut w, targets);
            babble(&mut tooled, &mut w, every);
        }
        sum += test_error(&tooled, &mut w, targets);
    }
    (l, sum)
}

/// The map's parts, one function each so that callgrind counts them apart; each returns a
/// different number so that the linker keeps them apart.
mod parts {
    use super::*;
    use goal_babbling::{ExplorationNoise, LocalLinearMap, StepRecord};

    #[inline(never)]
    pub fn part_weights(m: &LocalLinearMap, r: &[StepRecord]) -> f64 {
        let mut psi = Vec::new();
        let mut sum = 0.0;
        for x in r.iter().filter_map(|r| r.seen) {
            m.normalised_weights(&x, &mut psi);
            sum += psi[0];
        }
        sum
    }

    #[inline(never)]
    pub fn part_output(m: &LocalLinearMap, r: &[StepRecord]) -> f64 {
        r.iter()
            .filter_map(|r| r.seen)
            .map(|x| m.output(&x)[0])
            .sum()
    }

    #[inline(never)]
    pub fn part_slope(m: &LocalLinearMap, r: &[StepRecord]) -> f64 {
        r.iter()
            .filter_map(|r| r.seen)
            .map(|x| m.weighted_slope(&x)[1])
            .sum()
    }

    #[inline(never)]
    pub fn part_nearest(m: &LocalLinearMap, r: &[StepRecord]) -> f64 {
        r.iter()
            .filter_map(|r| r.seen)
            .map(|x| m.nearest_distance(&x))
            .sum()
    }

    /// Learning the records' examples with a typical weight (0.3).
    #[inline(never)]
    pub fn part_learn(m: &mut LocalLinearMap, r: &[StepRecord]) -> f64 {
        let mut sum = 0.0;
        for r in r {
            if let Some(x) = r.seen {
                sum += m.learn(&x, &r.posture, 0.3, 1.2).unwrap_or(0.0);
            }
        }
        sum
    }

    #[inline(never)]
    pub fn part_noise(n: &mut ExplorationNoise, rng: &mut ChaCha8Rng) -> f64 {
        for _ in 0..1000 {
            n.drift(rng);
        }
        n.b()[0]
    }

    #[inline(never)]
    pub fn part_body(s: &Setup, r: &[StepRecord]) -> usize {
        r.iter()
            .filter(|r| s.eyes.see(s.arm.end_effector(&r.posture)).is_some())
            .count()
    }
}

fn hash(l: &Learner) -> u64 {
    let map = l.map();
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |xs: &[f64]| {
        for x in xs {
            h = (h ^ x.to_bits()).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for k in 0..map.len() {
        eat(&map.centre(k));
        eat(map.offset(k));
        eat(map.slope(k));
    }
    eat(l.noise().a());
    eat(l.noise().b());
    h
}

fn main() {
    // `cargo bench` passes `--bench`; a filter that excludes this target skips it.
    if std::env::args()
        .skip(1)
        .any(|a| !a.starts_with('-') && a != "count")
    {
        return;
    }
    let s = setup(env("COUNT_JOINTS", 5) as usize);
    let seed = env("COUNT_SEED", 100);
    let mut test_rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7e57);
    let targets: Vec<_> = (0..100)
        .filter_map(|_| {
            let x = s.work_space.sample(&mut test_rng);
            s.eyes.see(x).map(|goal| (x, goal))
        })
        .collect();
    if env("COUNT_SUITE", 0) == 1 {
        let start = Instant::now();
        let (l, sum) = black_box(suite_seed(&s, seed, &targets));
        println!(
            "suite seed: {:.3} s, {} prototypes (state hash {:016x}, errors {sum:.6})",
            start.elapsed().as_secs_f64(),
            l.map().len(),
            hash(&l)
        );
        return;
    }
    let (mut l, mut w) = fresh(&s, seed);
    let t = Instant::now();
    let k_early = black_box(early_movements(&mut l, &mut w));
    let early = t.elapsed().as_secs_f64() / 1000.0;
    warm_up(&mut l, &mut w);
    let t = Instant::now();
    black_box(late_movements(&mut l, &mut w));
    let late = t.elapsed().as_secs_f64() / 1000.0;
    let t = Instant::now();
    let sum = black_box(eval_reaches(&l, &mut w, &targets));
    let reach = t.elapsed().as_secs_f64() / (10 * targets.len()) as f64;
    {
        use parts::*;
        let (mut l2, mut w2) = (l.clone(), w.clone());
        let records: Vec<_> = (0..1000).map(|_| l2.step(&mut w2).expect("step")).collect();
        // The walk's own stream (the learner keeps its stream to itself).
        let mut rng2 = ChaCha8Rng::seed_from_u64(seed);
        rng2.set_stream(2);
        let m = l.map();
        black_box(part_weights(m, &records));
        black_box(part_output(m, &records));
        black_box(part_slope(m, &records));
        black_box(part_nearest(m, &records));
        black_box(part_learn(&mut m.clone(), &records));
        black_box(part_noise(&mut l.noise().clone(), &mut rng2));
        black_box(part_body(&s, &records));
    }
    println!(
        "count: {:.3} us per early movement ({k_early} prototypes at 1000), {:.3} us per late \
         movement ({} prototypes at 11 000), {:.3} us per corrected reach (state hash {:016x}, \
         errors {sum:.6})",
        early * 1e6,
        late * 1e6,
        l.map().len(),
        reach * 1e6,
        hash(&l)
    );
}
