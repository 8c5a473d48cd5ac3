//! Does the weight cutoff (`GoalBabblingParams::weight_cutoff`) change anything that matters?
//! Goal Babbling run as the baselines suite runs it, with and without the cutoff, judged by the
//! suite's own measures on development seeds.
//!
//! Per seed and body (the 5-joint arm, the suite's 7-joint arm), as the suite does: the learner's
//! stream is ChaCha8 of the seed, stream 10, the world's training targets its stream 1 (the
//! SOM's targets); 100 test targets from stream 11; the mean test error `|x - target| / D`
//! without and with the fine move every 200 movements up to 20 000; on the 5-joint arm a fork
//! at movement 14 000 with the last link 45 mm longer (the world's body replaced), measured every
//! 20 movements for 1000, then every 200. The measures: movements to 5% and to 1% of `D` (the
//! first checkpoint at or below), the final error, and for the pickup the jump (the mean over the
//! first 40 movements with the tool over the mean of the 1000 before) and the recovery (movements
//! until a 200-movement mean is within 1.2 x that baseline).
//!
//! ```text
//! cargo run --release -p goal-babbling --example cutoff                 # seeds 100..120; 0, 1e-9, 1e-6, 1e-4
//! cargo run --release -p goal-babbling --example cutoff -- seeds=100..105 cutoffs=0,1e-6
//! ```
//!
//! Measured on development seeds 100..119 (AMD EPYC family 23 model 49, Zen 2; 75 s of CPU for
//! the four cutoffs). The medians [p10, p90] over seeds of every measure are the same to the
//! printed digits for cutoffs 0, 1e-9 and 1e-6 (5-joint: to 1% in 3400 movements [2400, 8400],
//! 1000 [600, 1800] with the correction, final error 0.0035 / 0.0008 D; 7-joint: 3800
//! [2600, 5200], 1000 [600, 1400], 0.0036 / 0.0008 D). Per seed, against the exact map:
//!
//! | cutoff | seeds with another "to 5%" / "to 1%" (of 20, per body and side) | final error, largest relative change |
//! |---:|---:|---:|
//! | 1e-9 | 0 / 0 | 1.1e-7 |
//! | 1e-6 | 0 / 0 | 2.1e-4 |
//! | 1e-4 | up to 1 / 3 (5-joint with the correction; by up to 800 movements) | 7.8e-1 |
//!
//! The pickup's recovery is the same for every seed up to 1e-6 (at 1e-4 it moves by up to 1200
//! movements); the median jump (18.02 x the baseline without the correction, 17.56 x with) is the
//! same to four digits up to 1e-6. (Measured again when the training targets moved into the
//! world's stream 1: other runs of the same seeds.)
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::time::Instant;

use glam::DVec3;
use goal_babbling::{GoalBabblingParams, Learner};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Eyes, PaperWorld, SimWorld, WorkSpace};
use world::{Corrections, ReachTrace};

/// A body seen by the paper's cameras.
type World = SimWorld<kinematics::Arm, stereo_vision::StereoPair>;

const BUDGET: u64 = 20_000;
const EVERY: u64 = 200;
const PICKUP: u64 = 14_000;
const DENSE_EVERY: u64 = 20;
const DENSE_FOR: u64 = 1000;
const TOOL: f64 = 0.045;
const TARGETS: usize = 100;
const LEVELS: [f64; 2] = [0.05, 0.01];

struct Body {
    name: &'static str,
    arm: kinematics::Arm,
    params: GoalBabblingParams,
    tool: bool,
}

fn bodies() -> Vec<Body> {
    let five = GoalBabblingParams::five_joint_default();
    let mut seven = five.clone();
    // The suite's home for 7 joints: the same yaw and shoulder, the bend spread evenly.
    seven.q_home = vec![0.0, 0.6, -0.54, -0.54, -0.54, -0.54, -0.54];
    vec![
        Body {
            name: "5-joint",
            arm: kinematics::Arm::paper_five_joint(),
            params: five,
            tool: true,
        },
        Body {
            name: "7-joint",
            arm: kinematics::Arm::new(kinematics::YawPitchDescription {
                base_height: 0.30,
                link_lengths: vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07],
                joint_limits: None,
            })
            .expect("valid arm"),
            params: seven,
            tool: false,
        },
    ]
}

/// Test error curves: movements, without and with the fine move.
#[derive(Default)]
struct Curve {
    at: Vec<u64>,
    gross: Vec<f64>,
    fine: Vec<f64>,
}

impl Curve {
    fn push(&mut self, l: &Learner, world: &mut World, d: f64, t: &[(DVec3, [f64; 4])]) {
        let (mut g, mut f) = (0.0, 0.0);
        let mut r = ReachTrace::default();
        for (x, goal) in t {
            l.reach_corrected(world, goal, &Corrections::PAPER, &mut r)
                .expect("reach");
            let arm = world.body();
            g += (arm.end_effector(r.posture(0)) - *x).length() / d;
            f += (arm.end_effector(r.final_posture()) - *x).length() / d;
        }
        self.at.push(l.stats().movements);
        self.gross.push(g / t.len() as f64);
        self.fine.push(f / t.len() as f64);
    }
}

/// One seed's measures, per side (without, with the fine move): to 5%, to 1%, final, and for the
/// pickup jump / baseline and recovery.
#[derive(Clone, Copy, Debug, Default)]
struct Measures {
    to: [f64; 2],
    last: f64,
    jump: f64,
    recovery: f64,
}

fn measures(c: &Curve, pickup: Option<&Curve>, fine: bool) -> Measures {
    let e = if fine { &c.fine } else { &c.gross };
    let to = LEVELS.map(|l| {
        c.at.iter()
            .zip(e)
            .find(|(_, x)| **x <= l)
            .map_or(f64::INFINITY, |(m, _)| *m as f64)
    });
    let (mut jump, mut recovery) = (f64::NAN, f64::NAN);
    if let Some(p) = pickup {
        let pe = if fine { &p.fine } else { &p.gross };
        let over = |lo: u64, hi: u64| {
            let xs: Vec<f64> =
                p.at.iter()
                    .zip(pe)
                    .filter(|(m, _)| (lo..hi).contains(*m))
                    .map(|(_, e)| *e)
                    .collect();
            xs.iter().sum::<f64>() / xs.len() as f64
        };
        let base = over(PICKUP - 1000, PICKUP);
        jump = over(PICKUP, PICKUP + 40) / base;
        let last = *p.at.last().expect("a pickup curve");
        recovery =
            p.at.iter()
                .filter(|&&m| m >= PICKUP && m + 200 <= last + 1)
                .find(|&&m| over(m, m + 200) <= 1.2 * base)
                .map_or(f64::INFINITY, |&m| (m - PICKUP) as f64);
    }
    Measures {
        to,
        last: *e.last().expect("a curve"),
        jump,
        recovery,
    }
}

fn run(
    body: &Body,
    eyes: &stereo_vision::StereoPair,
    ws: &WorkSpace,
    seed: u64,
    cutoff: f64,
) -> [Measures; 2] {
    let d = ws.linear_dimension();
    let mut test_rng = ChaCha8Rng::seed_from_u64(seed);
    test_rng.set_stream(11);
    let mut targets = Vec::new();
    while targets.len() < TARGETS {
        let x = ws.sample(&mut test_rng);
        if let Some(goal) = eyes.see(x) {
            targets.push((x, goal));
        }
    }
    let mut training = ChaCha8Rng::seed_from_u64(seed);
    training.set_stream(1);
    let mut world = SimWorld::new(body.arm.clone(), eyes.clone(), *ws, training);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(10);
    let mut params = body.params.clone();
    params.weight_cutoff = cutoff;
    let mut l = Learner::new(params, &mut world, rng).expect("learner");
    let mut curve = Curve::default();
    let mut fork = None;
    curve.push(&l, &mut world, d, &targets);
    while l.stats().movements < BUDGET {
        l.babble(&mut world, EVERY).expect("babbling");
        if body.tool && l.stats().movements == PICKUP {
            fork = Some((l.clone(), world.clone()));
        }
        curve.push(&l, &mut world, d, &targets);
    }
    let pickup = fork.map(|(mut t, mut world)| {
        world.set_body(body.arm.with_tool(TOOL).expect("tool arm"));
        let mut p = Curve::default();
        for k in 0..curve.at.len() {
            if curve.at[k] < PICKUP {
                p.at.push(curve.at[k]);
                p.gross.push(curve.gross[k]);
                p.fine.push(curve.fine[k]);
            }
        }
        loop {
            p.push(&t, &mut world, d, &targets);
            let m = t.stats().movements;
            if m >= BUDGET {
                break p;
            }
            let step = if m < PICKUP + DENSE_FOR {
                DENSE_EVERY
            } else {
                EVERY
            };
            t.babble(&mut world, step).expect("babbling");
        }
    });
    [false, true].map(|fine| measures(&curve, pickup.as_ref(), fine))
}

fn quantile(xs: &[f64], q: f64) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn spread(xs: &[f64]) -> String {
    format!(
        "{:.4} [{:.4}, {:.4}]",
        quantile(xs, 0.5),
        quantile(xs, 0.1),
        quantile(xs, 0.9)
    )
}

fn usage() -> ! {
    eprintln!("usage: cutoff [seeds=100..120] [cutoffs=0,1e-9,1e-6,1e-4]");
    std::process::exit(2)
}

fn main() {
    let (mut seeds, mut cutoffs) = (100..120u64, vec![0.0, 1e-9, 1e-6, 1e-4]);
    for arg in std::env::args().skip(1) {
        match arg.split_once('=') {
            Some(("seeds", v)) => {
                let (a, b) = v.split_once("..").unwrap_or_else(|| usage());
                seeds =
                    a.parse().unwrap_or_else(|_| usage())..b.parse().unwrap_or_else(|_| usage());
            }
            Some(("cutoffs", v)) => {
                cutoffs = v
                    .split(',')
                    .map(|c| c.parse().unwrap_or_else(|_| usage()))
                    .collect();
            }
            _ => usage(),
        }
    }
    let world = PaperWorld::new();
    let bodies = bodies();
    // results[cutoff][body][seed] = [without, with the fine move]
    let mut results = Vec::new();
    for &cutoff in &cutoffs {
        let start = Instant::now();
        let per_body: Vec<Vec<[Measures; 2]>> = bodies
            .iter()
            .map(|b| {
                seeds
                    .clone()
                    .map(|s| run(b, &world.eyes, &world.work_space, s, cutoff))
                    .collect()
            })
            .collect();
        println!(
            "cutoff {cutoff:e}: {:.1} s for {} seeds x {} bodies",
            start.elapsed().as_secs_f64(),
            seeds.clone().count(),
            bodies.len()
        );
        results.push(per_body);
    }
    println!(
        "\nmedian [p10, p90] over seeds {}..{}; to 5% / to 1%: movements; final: fraction of D",
        seeds.start, seeds.end
    );
    println!(
        "| body | side | cutoff | to 5% | to 1% | final error | pickup jump | pickup recovery |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for (b, body) in bodies.iter().enumerate() {
        for (side, name) in ["reach", "+ correction"].iter().enumerate() {
            for (c, &cutoff) in cutoffs.iter().enumerate() {
                let m: Vec<Measures> = results[c][b].iter().map(|r| r[side]).collect();
                let col = |f: fn(&Measures) -> f64| spread(&m.iter().map(f).collect::<Vec<_>>());
                println!(
                    "| {} | {name} | {cutoff:e} | {} | {} | {} | {} | {} |",
                    body.name,
                    col(|m| m.to[0]),
                    col(|m| m.to[1]),
                    col(|m| m.last),
                    if body.tool {
                        col(|m| m.jump)
                    } else {
                        "-".into()
                    },
                    if body.tool {
                        col(|m| m.recovery)
                    } else {
                        "-".into()
                    },
                );
            }
        }
    }
    println!("\nper-seed differences from the exact map (cutoff 0, the first column's run):");
    println!(
        "| body | side | cutoff | seeds with another to 5% / to 1% | max |to 1% change| | final error: median / max |relative change| | max |recovery change| |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|");
    for (b, body) in bodies.iter().enumerate() {
        for (side, name) in ["reach", "+ correction"].iter().enumerate() {
            for (c, &cutoff) in cutoffs.iter().enumerate().skip(1) {
                let pairs: Vec<(Measures, Measures)> = results[0][b]
                    .iter()
                    .zip(&results[c][b])
                    .map(|(e, x)| (e[side], x[side]))
                    .collect();
                let differ = |i: usize| pairs.iter().filter(|(e, x)| e.to[i] != x.to[i]).count();
                let max_to1 = pairs
                    .iter()
                    .map(|(e, x)| (e.to[1] - x.to[1]).abs())
                    .fold(0.0, f64::max);
                let rel: Vec<f64> = pairs
                    .iter()
                    .map(|(e, x)| ((x.last - e.last) / e.last).abs())
                    .collect();
                let rec = pairs
                    .iter()
                    .map(|(e, x)| (e.recovery - x.recovery).abs())
                    .fold(0.0, f64::max);
                println!(
                    "| {} | {name} | {cutoff:e} | {} / {} | {max_to1} | {:.2e} / {:.2e} | {} |",
                    body.name,
                    differ(0),
                    differ(1),
                    quantile(&rel, 0.5),
                    rel.iter().copied().fold(0.0, f64::max),
                    if body.tool {
                        format!("{rec}")
                    } else {
                        "-".into()
                    },
                );
            }
        }
    }
}
