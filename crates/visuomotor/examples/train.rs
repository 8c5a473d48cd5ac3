//! Trains the paper's 5-joint arm in the project's simulated world and prints the 100-trial mean
//! error at trials 200, 1000, 6000 and 10 000 (the windowed error of docs/method.md: the mean over
//! trials t-50 .. t+49, clipped to the run). The map's initial `w` are the images of the first
//! targets the world shows; the learner sees nothing but images, the error is the world's truth.
//!
//! ```sh
//! cargo run --release -p visuomotor --example train -- [--seed N] [--trials N] [--old]
//! ```
#![allow(clippy::print_stdout, clippy::print_stderr)]

use rand::SeedableRng;
use simulated_world::{PaperWorld, SimWorld};
use visuomotor::{LearningParams, PaperMap, TrialRecord};
use world::{GroundTruth, Target, World};

fn main() {
    let mut seed = 0u64;
    let mut trials = 10_000usize;
    let mut params = LearningParams::paper_default();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| -> u64 {
            let v = args
                .next()
                .unwrap_or_else(|| usage(&format!("{name} needs a value")));
            v.parse()
                .unwrap_or_else(|_| usage(&format!("{name}: not a whole number: {v}")))
        };
        match arg.as_str() {
            "--seed" => seed = value("--seed"),
            "--trials" => trials = value("--trials") as usize,
            "--old" => params = LearningParams::old_rule(),
            "--help" | "-h" => usage(""),
            other => usage(&format!("unknown argument {other}")),
        }
    }

    let PaperWorld {
        arm,
        eyes,
        work_space,
    } = PaperWorld::new();
    let d = work_space.linear_dimension();
    // Two streams of one seed: stream 0 the initial map's own draws, stream 1 the world's targets.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut targets = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    let mut world = SimWorld::new(arm, eyes, work_space, targets);
    let mut net = PaperMap::new()
        .network(params, &mut world, &mut rng)
        .expect("the paper's world is valid");

    let mut errors = Vec::with_capacity(trials);
    let mut rec = TrialRecord::default();
    for _ in 0..trials {
        let Ok(u) = world.target(Target::Training);
        let Ok(outcome) = net.learn(&mut world, u, &mut rec) else {
            unreachable!("the simulated world never fails")
        };
        // A skipped trial still counts where the arm moved (as `vmc` counts it).
        let error = |w: &SimWorld<_, _, _>| {
            (w.target_position().unwrap() - w.effector_position().unwrap()).length() / d
        };
        match outcome {
            Ok(()) => errors.push(error(&world)),
            Err(skip) => {
                eprintln!("trial {}: skipped ({skip})", rec.trial);
                errors.push(if skip.arm_moved() {
                    error(&world)
                } else {
                    f64::NAN
                });
            }
        }
    }
    println!(
        "seed {seed}, rule {:?}, {trials} trials, D = {d} m",
        net.params().rule
    );
    for t in [200usize, 1000, 6000, 10_000] {
        let lo = t.saturating_sub(50).min(trials);
        let hi = (t + 50).min(trials);
        let window: Vec<f64> = errors[lo..hi]
            .iter()
            .copied()
            .filter(|e| e.is_finite())
            .collect();
        if window.is_empty() {
            continue;
        }
        let mean = window.iter().sum::<f64>() / window.len() as f64;
        println!("trial {t:>6}: mean error {:.3}% of D", 100.0 * mean);
    }
    println!("stats: {:?}", net.stats());
}

fn usage(msg: &str) -> ! {
    if !msg.is_empty() {
        eprintln!("error: {msg}");
    }
    eprintln!("usage: train [--seed N] [--trials N] [--old]");
    std::process::exit(if msg.is_empty() { 0 } else { 2 })
}
