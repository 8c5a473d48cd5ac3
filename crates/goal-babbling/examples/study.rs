//! Goal Babbling on the project's paper setup: median reach error over development seeds.
//!
//! Trains a [`Learner`] in `simulated_world::PaperWorld` (the 5-joint arm, the two cameras, the
//! work space of `configs/redundant-5dof.toml`, as a `SimWorld` whose training targets come from
//! the seed's stream 1; the learner's own stream is the seed's stream 0) with the parameters of
//! `configs/goal-babbling-5dof.toml`, one seed after another, and measures at a few movement
//! counts the mean reach error over 200 test targets of the work space (drawn from their own
//! stream), `|end effector - target| / D` with `D = 0.6 m`, without and with the one
//! visual-feedback fine move. Movements are arm movements of babbling; the test reaches are not
//! counted (each is 1 movement, 2 with the fine move).
//!
//! ```text
//! cargo run --release -p goal-babbling --example study                # the table below
//! cargo run --release -p goal-babbling --example study -- seeds=100..110 movements=10000 eta=0.5
//! ```
//!
//! Measured (one thread; 4.5 s of CPU for the 20 seeds on an AMD EPYC, Zen 2), dev seeds
//! 100..119, median [p10, p90] over seeds of the per-seed mean error, as a fraction of `D`:
//!
//! | movements | without fine move | with fine move |
//! |---:|---:|---:|
//! | 0 | 0.3353 [0.3250, 0.3466] | 0.3353 [0.3250, 0.3466] |
//! | 500 | 0.0467 [0.0336, 0.0589] | 0.0211 [0.0130, 0.0345] |
//! | 1000 | 0.0266 [0.0197, 0.0361] | 0.0087 [0.0061, 0.0301] |
//! | 2000 | 0.0146 [0.0122, 0.0217] | 0.0044 [0.0031, 0.0089] |
//! | 5000 | 0.0068 [0.0061, 0.0120] | 0.0021 [0.0013, 0.0067] |
//! | 10000 | 0.0049 [0.0044, 0.0077] | 0.0014 [0.0009, 0.0035] |
//! | 20000 | 0.0035 [0.0030, 0.0043] | 0.0008 [0.0006, 0.0011] |
//!
//! The map then has a median 335 prototypes. Two of our choices, switched back, on the same seeds
//! (error without / with the fine move):
//!
//! | variant | 5000 movements | 20000 movements |
//! |---|---:|---:|
//! | `eta_slope=0.0016` (the plain gradient, `eta d^2`) | 0.1166 / 0.1162 | 0.0391 / 0.0389 |
//! | `prototype_site=goal` (prototypes at the goals) | 0.2114 / 0.3750 | 0.0889 / 0.1810 (p90 1.20 / 1.24: diverging seeds) |
//!
//! The parameters were chosen by a coordinate search over the values named in the config's
//! comments on seeds 100..109 at 10 000 movements (score: the median errors at 5000 and 10 000
//! added), two rounds, then confirmed here; seeds 0..49 were never used. The search saw these
//! seeds' training targets drawn from the learner's own stream; the tables were measured again
//! when the targets moved into the world's stream 1 (other runs of the same seeds).

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::time::Instant;

use goal_babbling::{GoalBabblingParams, Learner, PrototypeSite};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Eyes, PaperWorld, SimWorld};
use world::{Corrections, ReachTrace};

/// The paper's setup as a world.
type World = SimWorld<kinematics::Arm, stereo_vision::StereoPair>;

/// Movement counts at which the reach is measured.
const CHECKPOINTS: [u64; 7] = [0, 500, 1000, 2000, 5000, 10_000, 20_000];
/// Test targets per seed, drawn from their own stream.
const TEST_TARGETS: usize = 200;

struct Options {
    params: GoalBabblingParams,
    seeds: std::ops::Range<u64>,
    movements: u64,
}

fn usage() -> ! {
    eprintln!(
        "usage: study [seeds=100..120] [movements=20000] [FIELD=VALUE ...]\n\
         FIELD is a scalar field of GoalBabblingParams (radius, eta, eta_slope, \
         prototype_site=outcome|goal, sigma, sigma_delta, steps_per_line, p_home, home_steps, \
         w_eff_max, max_prototypes, weight_cutoff)"
    );
    std::process::exit(2)
}

fn parse_args() -> Options {
    let mut params = GoalBabblingParams::five_joint_default();
    let (mut seeds, mut movements) = (100..120, 20_000);
    for arg in std::env::args().skip(1) {
        let Some((key, value)) = arg.split_once('=') else {
            usage()
        };
        let float = || value.parse::<f64>().unwrap_or_else(|_| usage());
        let int = || value.parse::<usize>().unwrap_or_else(|_| usage());
        match key {
            "seeds" => {
                let (a, b) = value.split_once("..").unwrap_or_else(|| usage());
                seeds =
                    a.parse().unwrap_or_else(|_| usage())..b.parse().unwrap_or_else(|_| usage());
            }
            "movements" => movements = int() as u64,
            "radius" => params.radius = float(),
            "eta" => params.eta = float(),
            "eta_slope" => params.eta_slope = float(),
            "prototype_site" => {
                params.prototype_site = match value {
                    "outcome" => PrototypeSite::Outcome,
                    "goal" => PrototypeSite::Goal,
                    _ => usage(),
                }
            }
            "sigma" => params.sigma = float(),
            "sigma_delta" => params.sigma_delta = float(),
            "steps_per_line" => params.steps_per_line = int(),
            "p_home" => params.p_home = float(),
            "home_steps" => params.home_steps = int(),
            "w_eff_max" => params.w_eff_max = float(),
            "max_prototypes" => params.max_prototypes = int(),
            "weight_cutoff" => params.weight_cutoff = float(),
            _ => usage(),
        }
    }
    if let Err(e) = params.validate() {
        eprintln!("{e}");
        std::process::exit(2)
    }
    Options {
        params,
        seeds,
        movements,
    }
}

/// Mean reach error over `targets` as a fraction of `D`: (without, with the fine move).
fn errors(learner: &Learner, world: &mut World, targets: &[glam::DVec3]) -> (f64, f64) {
    let d = world.work_space().linear_dimension();
    let (mut plain, mut fine) = (0.0, 0.0);
    let mut reach = ReachTrace::default();
    for &p in targets {
        let goal = world.eyes().see(p).expect("work-space targets are seen");
        learner
            .reach_corrected(world, &goal, &Corrections::PAPER, &mut reach)
            .expect("the setup's arm fits the learner");
        let arm = world.body();
        plain += (arm.end_effector(reach.posture(0)) - p).length() / d;
        fine += (arm.end_effector(reach.final_posture()) - p).length() / d;
    }
    let n = targets.len() as f64;
    (plain / n, fine / n)
}

fn quantile(xs: &[f64], q: f64) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let i = ((v.len() - 1) as f64 * q).round() as usize;
    v[i]
}

fn main() {
    let opts = parse_args();
    let checkpoints: Vec<u64> = CHECKPOINTS
        .iter()
        .copied()
        .filter(|&c| c <= opts.movements)
        .collect();
    // rows[checkpoint] = per-seed (plain, fine)
    let mut rows: Vec<Vec<(f64, f64)>> = vec![Vec::new(); checkpoints.len()];
    let mut prototypes = Vec::new();
    let start = Instant::now();
    for seed in opts.seeds.clone() {
        let PaperWorld {
            arm,
            eyes,
            work_space,
        } = PaperWorld::new();
        let mut test_rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7e57);
        let targets: Vec<_> = (0..TEST_TARGETS)
            .map(|_| work_space.sample(&mut test_rng))
            .collect();
        let mut training = ChaCha8Rng::seed_from_u64(seed);
        training.set_stream(1);
        let mut world = SimWorld::new(arm, eyes, work_space, training);
        let rng = ChaCha8Rng::seed_from_u64(seed);
        let mut learner = Learner::new(opts.params.clone(), &mut world, rng)
            .expect("valid parameters for the setup");
        let mut done = 0;
        for (row, &c) in rows.iter_mut().zip(&checkpoints) {
            learner
                .babble(&mut world, c - done)
                .expect("babbling on the setup");
            done = c;
            row.push(errors(&learner, &mut world, &targets));
        }
        prototypes.push(learner.map().len() as f64);
    }
    let secs = start.elapsed().as_secs_f64();
    println!("{:?}", opts.params);
    println!(
        "seeds {}..{}, {TEST_TARGETS} test targets each; error = mean over targets, |x - target| / D; \
         median [p10, p90] over seeds",
        opts.seeds.start, opts.seeds.end
    );
    println!("| movements | without fine move | with fine move |");
    println!("|---:|---:|---:|");
    for (row, c) in rows.iter().zip(&checkpoints) {
        let plain: Vec<f64> = row.iter().map(|r| r.0).collect();
        let fine: Vec<f64> = row.iter().map(|r| r.1).collect();
        println!(
            "| {c} | {:.4} [{:.4}, {:.4}] | {:.4} [{:.4}, {:.4}] |",
            quantile(&plain, 0.5),
            quantile(&plain, 0.1),
            quantile(&plain, 0.9),
            quantile(&fine, 0.5),
            quantile(&fine, 0.1),
            quantile(&fine, 0.9),
        );
    }
    println!(
        "prototypes at the end: median {:.0}; {:.1} s in all ({:.2} s a seed)",
        quantile(&prototypes, 0.5),
        secs,
        secs / opts.seeds.clone().count() as f64
    );
}
