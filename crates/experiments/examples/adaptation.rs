//! A study of lifelong adaptation (the development seeds): the robust recipe with and without
//! `[learning.remedies.adapt]`, through the tool pickup (`configs/tool-pickup.toml`), the slow
//! camera pan (`configs/camera-drift.toml`), a 3-degree camera bump and an unchanging world.
//! Prints one CSV row per variant, world and seed: the recovery after the pickup (trials until
//! the 100-trial mean is within 1.2x the 500 trials before it), the pan's error ratio (its last
//! 1000 trials over the 1000 before it), the test recovery (trials after a change to the first
//! checkpoint whose median held-out error after 3 corrections is within 1.2x its level just
//! before), the final error, the episodes begun and the trials spent in them. The
//! detector is that of `configs/adaptive-5dof.toml`, with `--adapt` overriding its fields.
//!
//! ```sh
//! cargo run --release -p experiments --example adaptation -- [--seeds 100..116]
//!     [--quiet 50000] [--worlds pickup,pan,bump,quiet,noisy] [--adapt fire=1.8,calm=1.3,...]
//! ```
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::path::Path;

use rayon::prelude::*;
use runs::config::{Config, Setup};
use runs::test_protocol::{Plan, Tester};
use runs::training;
use visuomotor::{Adapt, LearningParams, Remedies};

fn set(a: &mut Adapt, kv: &str) {
    let (k, v) = kv
        .split_once('=')
        .unwrap_or_else(|| usage("--adapt k=v,..."));
    let f: f64 = v
        .parse()
        .unwrap_or_else(|_| usage(&format!("{k}: {v} is no number")));
    match k {
        "from" => a.from = f as u64,
        "fast" => a.fast = f,
        "baseline_fall" => a.baseline_fall = f,
        "baseline_rise" => a.baseline_rise = f,
        "fire" => a.fire = f,
        "calm" => a.calm = f,
        "eyes" => a.eyes = f,
        "reopen_at" => a.reopen_at = f as u64,
        "reopen_inputs_at" => a.reopen_inputs_at = f as u64,
        "hold" => a.hold = f as u64,
        "anneal" => a.anneal = f as u64,
        _ => usage(&format!("unknown adapt field {k}")),
    }
}

fn usage(why: &str) -> ! {
    eprintln!(
        "{why}\nusage: adaptation [--seeds A..B] [--quiet TRIALS] [--worlds W,...] [--adapt k=v,...]"
    );
    std::process::exit(2)
}

fn mean(xs: &[f64]) -> f64 {
    let v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// Trials from `at` until the 100-trial mean starting there is within 1.2x the 500 before.
fn recovery(errors: &[f64], at: usize) -> f64 {
    let base = mean(&errors[at - 500..at]);
    (at..errors.len() - 100)
        .find(|&t| mean(&errors[t..t + 100]) <= 1.2 * base)
        .map_or(f64::INFINITY, |t| (t - at) as f64)
}

fn main() {
    let mut seeds = (100, 116);
    let mut quiet = 50_000;
    let mut only: Option<String> = None;
    let load = |f: &str| Config::load(&Path::new("configs").join(f)).unwrap();
    // The shipped detector, before any override.
    let mut adapt = load("adaptive-5dof.toml")
        .config
        .learning
        .remedies
        .and_then(|r| r.adapt)
        .expect("configs/adaptive-5dof.toml has [learning.remedies.adapt]");
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args
            .next()
            .unwrap_or_else(|| usage(&format!("{flag} needs a value")));
        match flag.as_str() {
            "--seeds" => {
                let (lo, hi) = value
                    .split_once("..")
                    .unwrap_or_else(|| usage("--seeds A..B"));
                seeds = (lo.parse().unwrap(), hi.parse().unwrap());
            }
            "--quiet" => quiet = value.parse().unwrap(),
            "--worlds" => only = Some(value),
            "--adapt" => value.split(',').for_each(|kv| set(&mut adapt, kv)),
            _ => usage(&format!("unknown flag {flag}")),
        }
    }
    adapt.validate().unwrap_or_else(|e| usage(&e.to_string()));
    let robust = load("robust-5dof.toml").config.learning.remedies.unwrap();
    let mut noisy = load("robust-5dof.toml").config;
    noisy.cameras.retina = Some(stereo_vision::Retina {
        pixels: 640,
        noise_px: 0.3,
        marker_radius: None,
    });
    let noisy = noisy.validate(Path::new("noisy")).unwrap();
    let mut bump = load("camera-drift.toml").config;
    if let Some(d) = bump.drift.as_mut() {
        d.over_trials = 1;
        d.camera_turn_deg = 3.0;
    }
    let bump = bump.validate(Path::new("bump")).unwrap();
    let worlds: Vec<(&str, Setup, u64)> = [
        ("pickup", load("tool-pickup.toml"), 10_000),
        ("pan", load("camera-drift.toml"), 15_000),
        ("bump", bump, 15_000),
        ("quiet", load("robust-5dof.toml"), quiet),
        ("noisy", noisy, quiet),
    ]
    .into_iter()
    .filter(|(w, _, _)| only.as_ref().is_none_or(|o| o.split(',').any(|x| x == *w)))
    .collect();
    let variants = [
        ("robust", robust.clone()),
        (
            "adaptive",
            Remedies {
                adapt: Some(adapt),
                ..robust
            },
        ),
    ];
    let jobs: Vec<_> = variants
        .iter()
        .flat_map(|v| worlds.iter().map(move |w| (v, w)))
        .flat_map(|job| (seeds.0..seeds.1).map(move |seed| (job, seed)))
        .collect();
    eprintln!("{adapt:?}");
    println!(
        "variant,world,seed,recovery,pan_ratio,test_recovery,final_error,episodes,episode_trials,began"
    );
    let rows: Vec<String> = jobs
        .par_iter()
        .map(|(((variant, remedies), (world, setup, trials)), seed)| {
            let params = LearningParams {
                remedies: Some(remedies.clone()),
                ..setup.config.learning.clone()
            };
            let mut began = Vec::new();
            let change = match *world {
                "pickup" => Some(7000),
                "pan" | "bump" => Some(10_000),
                _ => None,
            };
            let plan = Plan {
                at: change.map_or_else(Vec::new, |c| {
                    [0, 100, 200, 500, 1000, 1500, 2000, 3000, 5000]
                        .iter()
                        .map(|d| c + d)
                        .filter(|t| t <= trials)
                        .collect()
                }),
                ..Plan::default_for(*trials)
            };
            let mut tester = Tester::new(setup, plan, *seed);
            let flow = training::train_with(setup, params, *seed, *trials, |step, _, _| {
                tester.observe(step);
                if let Some(e) = step.net.adaptation().and_then(|a| a.episode)
                    && e.began == step.t
                {
                    began.push(step.t);
                }
                std::ops::ControlFlow::<std::convert::Infallible>::Continue(())
            });
            let std::ops::ControlFlow::Continue(run) = flow.unwrap();
            let curve = tester.finish(&run);
            let k3 = |c: &runs::test_protocol::Checkpoint| c.at(3).median_m;
            let test_recovery = curve.checkpoints.first().map_or(f64::NAN, |before| {
                let c = before.trial;
                curve.checkpoints[1..]
                    .iter()
                    .find(|x| k3(x) <= 1.2 * k3(before))
                    .map_or(f64::INFINITY, |x| (x.trial - c) as f64)
            });
            let e = &run.errors;
            let (rec, pan) = match *world {
                "pickup" => (recovery(e, 7000), f64::NAN),
                "pan" => (f64::NAN, mean(&e[14_000..15_000]) / mean(&e[9000..10_000])),
                _ => (f64::NAN, f64::NAN),
            };
            let a = run.trained.adaptation();
            format!(
                "{variant},{world},{seed},{rec},{pan:.3},{test_recovery},{:.6},{},{},{}",
                mean(&e[e.len() - 1000..]),
                a.map_or(0, |a| a.episodes),
                a.map_or(0, |a| a.episode_trials),
                began
                    .iter()
                    .map(u64::to_string)
                    .collect::<Vec<_>>()
                    .join(" ")
            )
        })
        .collect();
    for r in rows {
        println!("{r}");
    }
}
