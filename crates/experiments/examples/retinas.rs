//! A study of retinas of pixels (the development seeds): a config (default the robust recipe)
//! with `[cameras.retina]` of 640 pixels and each noise level asked, trained and tested on the
//! test protocol's held-out targets at 1000 trials and at the end, the cameras' limit (the
//! true-Jacobian servo from the map's gross postures, the same images) beside it. Prints one CSV
//! row per level, seed, checkpoint and `k`: the learner's and the limit's median and 90th
//! percentile (mm), the guard's undone steps, the targets lost.
//!
//! ```sh
//! cargo run --release -p experiments --example retinas -- [--config configs/robust-5dof.toml]
//!     [--seeds 100..108] [--noise 0,0.1,0.3,1] [--marker 0.01] [--trials 10000] [--pixels 640]
//! ```
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::path::PathBuf;

use rayon::prelude::*;
use runs::config::Config;
use runs::job::{self, Keep};
use runs::test_protocol::Plan;

struct Args {
    config: PathBuf,
    seeds: (u64, u64),
    noise: Vec<f64>,
    marker: Option<f64>,
    trials: u64,
    pixels: u32,
}

fn parse() -> Args {
    let mut a = Args {
        config: "configs/robust-5dof.toml".into(),
        seeds: (100, 108),
        noise: vec![0.0, 0.1, 0.3, 1.0],
        marker: None,
        trials: 10_000,
        pixels: 640,
    };
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args
            .next()
            .unwrap_or_else(|| usage(&format!("{flag} needs a value")));
        match flag.as_str() {
            "--config" => a.config = value.clone().into(),
            "--seeds" => {
                let (lo, hi) = value
                    .split_once("..")
                    .unwrap_or_else(|| usage("--seeds A..B"));
                a.seeds = (num(&flag, lo), num(&flag, hi));
            }
            "--noise" => a.noise = value.split(',').map(|x| num(&flag, x)).collect(),
            "--marker" => a.marker = Some(num(&flag, &value)),
            "--trials" => a.trials = num(&flag, &value),
            "--pixels" => a.pixels = num(&flag, &value),
            _ => usage(&format!("unknown flag {flag}")),
        }
    }
    a
}

fn num<T: std::str::FromStr>(flag: &str, value: &str) -> T {
    value
        .parse()
        .unwrap_or_else(|_| usage(&format!("{flag}: cannot read {value}")))
}

fn usage(msg: &str) -> ! {
    eprintln!("retinas: {msg}");
    std::process::exit(2)
}

fn main() {
    let a = parse();
    let text = std::fs::read_to_string(&a.config).unwrap_or_else(|e| usage(&e.to_string()));
    println!(
        "noise_px,seed,trial,k,median_mm,p90_mm,limit_median_mm,limit_p90_mm,worse_than_one,lost"
    );
    let jobs: Vec<(f64, u64)> = a
        .noise
        .iter()
        .flat_map(|&n| (a.seeds.0..a.seeds.1).map(move |s| (n, s)))
        .collect();
    let rows: Vec<String> = jobs
        .par_iter()
        .map(|&(noise, seed)| {
            let marker = a
                .marker
                .map_or(String::new(), |r| format!("marker_radius = {r}\n"));
            let retina = format!(
                "\n[cameras.retina]\npixels = {}\nnoise_px = {noise}\n{marker}",
                a.pixels
            );
            let setup = Config::parse(&(text.clone() + &retina), &a.config).expect("a config");
            let keep = Keep {
                test: Some(Plan::default_for(a.trials)),
                ..Keep::default()
            };
            let trained = job::train(&setup, seed, a.trials, &keep, "retinas", a.trials, |_| {
                std::ops::ControlFlow::<()>::Continue(())
            })
            .expect("a run");
            let std::ops::ControlFlow::Continue(t) = trained else {
                unreachable!("never stopped")
            };
            let curve = t.test.expect("tested");
            let mut out = String::new();
            for (c, l) in curve.checkpoints.iter().zip(&curve.limits) {
                for k in 0..c.by_k.len() {
                    let (e, le) = (c.at(k), l.at(k));
                    out += &format!(
                        "{noise},{seed},{},{k},{:.4},{:.4},{:.4},{:.4},{},{}\n",
                        c.trial,
                        1e3 * e.median_m,
                        1e3 * e.p90_m,
                        1e3 * le.median_m,
                        1e3 * le.p90_m,
                        e.worse_than_one,
                        c.lost
                    );
                }
            }
            out
        })
        .collect();
    for r in rows {
        print!("{r}");
    }
}
