//! The truncated neighbourhood against the exact one (`docs/performance.md`): trains
//! the paper's 5-joint arm on seeds `0..SEEDS` in the exact mode and with the cutoffs 1e-3 and
//! 1e-6 (fixed before any result was seen), and prints, per mode, the median and the mean over
//! the seeds of the 100-trial mean error at trials 200, 1000, 6000 and 10 000 (as `train`
//! computes it: docs/method.md, *Measures*; percent of the work space's linear dimension D), and the wall time of a
//! run.
//!
//! ```sh
//! cargo run --release -p visuomotor --example truncation -- [--seeds N]
//! ```
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::time::Instant;

use rand::SeedableRng;
use simulated_world::{PaperWorld, SimWorld};
use visuomotor::{LearningParams, Neighbourhood, PaperMap, TrialRecord};
use world::{GroundTruth, Target, World};

const TRIALS: usize = 10_000;
const CHECKPOINTS: [usize; 4] = [200, 1000, 6000, 10_000];

/// One run as `examples/train.rs` does it: the 100-trial mean error at each checkpoint (% of D)
/// and the run's wall time (seconds, learning only).
fn run(seed: u64, neighbourhood: Neighbourhood) -> ([f64; 4], f64) {
    let PaperWorld {
        arm,
        eyes,
        work_space,
    } = PaperWorld::new();
    let d = work_space.linear_dimension();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut targets = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    let mut world = SimWorld::new(arm, eyes, work_space, targets);
    let params = LearningParams {
        neighbourhood,
        ..LearningParams::paper_default()
    };
    let mut net = PaperMap::new()
        .network(params, &mut world, &mut rng)
        .expect("the paper's world is valid");
    let mut errors = Vec::with_capacity(TRIALS);
    let mut rec = TrialRecord::default();
    let start = Instant::now();
    for _ in 0..TRIALS {
        let Ok(u) = world.target(Target::Training);
        let Ok(outcome) = net.learn(&mut world, u, &mut rec) else {
            unreachable!("the simulated world never fails")
        };
        let error =
            (world.target_position().unwrap() - world.effector_position().unwrap()).length() / d;
        errors.push(match outcome {
            Err(skip) if !skip.arm_moved() => f64::NAN,
            _ => error,
        });
    }
    let seconds = start.elapsed().as_secs_f64();
    let at = CHECKPOINTS.map(|t| {
        let window: Vec<f64> = errors[t.saturating_sub(50)..(t + 50).min(TRIALS)]
            .iter()
            .copied()
            .filter(|e| e.is_finite())
            .collect();
        100.0 * window.iter().sum::<f64>() / window.len().max(1) as f64
    });
    (at, seconds)
}

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

fn main() {
    let mut seeds = 10u64;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match (arg.as_str(), args.next().and_then(|v| v.parse().ok())) {
            ("--seeds", Some(n)) if n > 0 => seeds = n,
            _ => {
                eprintln!("usage: truncation [--seeds N]");
                std::process::exit(2);
            }
        }
    }
    let modes = [
        ("exact", Neighbourhood::Exact),
        ("truncated 1e-3", Neighbourhood::Truncated { cutoff: 1e-3 }),
        ("truncated 1e-6", Neighbourhood::Truncated { cutoff: 1e-6 }),
    ];
    println!(
        "{seeds} seeds, {TRIALS} trials, error = 100-trial mean, % of D; median (mean) over seeds"
    );
    println!(
        "{:<16} {:>16} {:>16} {:>16} {:>16} {:>14}",
        "mode", "t=200", "t=1000", "t=6000", "t=10000", "ms/run (med)"
    );
    for (name, mode) in modes {
        let runs: Vec<([f64; 4], f64)> = (0..seeds).map(|seed| run(seed, mode)).collect();
        let mut line = format!("{name:<16}");
        for k in 0..CHECKPOINTS.len() {
            let mut xs: Vec<f64> = runs.iter().map(|r| r.0[k]).collect();
            let mean = xs.iter().sum::<f64>() / xs.len() as f64;
            line += &format!(" {:>16}", format!("{:.3} ({:.3})", median(&mut xs), mean));
        }
        let mut ms: Vec<f64> = runs.iter().map(|r| 1e3 * r.1).collect();
        line += &format!(" {:>14.1}", median(&mut ms));
        println!("{line}");
    }
}
