//! The remedies for unconverged seeds (issue "Every seed learns") against the paper's rule:
//! trains on each seed of a range with each candidate (the list below, fixed before any result
//! of this study was seen) and prints one row per candidate: seeds whose final error is below
//! 1% of D, the median and the 90% quantile of the final error over the seeds, the median error
//! at trials 6000 and 200, and the probe moves per trial.
//!
//! Errors are `|x - x_f| / D` per trial (D the work space's longest edge; the probe's error is
//! never counted); the final error is the mean of the last 100 trials, the error at `t` the mean
//! of trials `t-50 .. t+49` (spec §4). Seeds and streams as `train`: stream 0 of the seed builds
//! the map, stream 1 draws the targets; the remedies' noise is keyed by the same seed (on its
//! own streams, see `visuomotor::Remedies`). Use development seeds (100..150), never the
//! reported ones (0..50).
//!
//! ```sh
//! cargo run --release -p visuomotor --example remedies -- --seeds 100..150 [--trials 10000]
//!     [--only baseline,probe-0.03] [--body paper|links-equal|7dof] [--threads 2] [--trace]
//! ```
//!
//! `--trace` prints, instead of the table, each run's 500-trial mean errors and end state.
//!
//! Measured (Intel Xeon @ 2.00GHz, 2 cores shared; development seeds 100..150, 10 000 trials,
//! `cargo run --release -p visuomotor --example remedies -- --seeds 100..150 --threads 1`;
//! final error median / mean, % of D):
//!
//! | candidate | paper body <1% | links-equal <1% | 7-joint <1% |
//! |---|---|---|---|
//! | baseline (the paper's rule) | 39/50 (0.313 / 1.169) | 44/50 | 29/50 |
//! | explore-0.03-off5000-damp-0.01 | 49/50 (0.304 / 0.427) | 49/50 (one seed at 61%) | 49/50 |
//! | explore-0.03-off5000-damp-0.01-trust-0.3 | 49/50 (0.297 / 0.316) | 50/50 | 48/50 (1.49, 1.56) |
//!
//! At 30 000 trials on seeds 100..120 both remedies keep 20/20 below 1% on the paper body and
//! on the 7-joint arm (baseline 17/20 and 11/20); on seeds 120..150 the trust-region one keeps
//! 29/30 (seed 145 stays at 1.13%; baseline 23/30). Every other candidate listed below did worse
//! on the paper body (the full table is printed by the command above): a Widrow-Hoff step 0.5
//! alone 38/50; undamped exploration 49/50 but one seed blown up (92%); decaying exploration
//! 48/50 with a median of 0.57%; the probe 44/50 with 4 seeds blown up (probe noise 0: 21/50);
//! trust regions 0.1 / 0.3 rad alone 26/50 / 42/50; damping alone 41/50; exploration from
//! trial 1000 only 45/50 (48/50 damped), from trial 250 (damped, trust 0.3) 47/50 with one seed
//! at 26%. Noise 0.015 / 0.06 rad: 47/50 / 48/50; noise off at 3000 / 8000: 49/50 / 49/50.
//! The price: the median error at trial 200 rises from 3.7% to 6.0-6.6% while the noise is on.
//!
//! Runs are spread over `--threads` scoped threads by seed; every run is independent and the
//! table is assembled in seed order, so the output does not depend on the thread count.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::ops::Range;

use rand::SeedableRng;
use visuomotor::{Exploration, LearningParams, PaperSetup, Probe, Remedies, TrialRecord};

/// The candidates: a name and the remedies (`None` is the paper's rule). The first eight were
/// fixed a priori from the prototype's leads; the rest were added after their table (on the
/// development seeds 100..150): the noisy remedies blew `A` up on some seeds within the first
/// 500 trials (null-space noise of the redundant arm: `|dv|` tiny for a sizeable `dtheta`), hence
/// the damping of eq. (3); and the trust region of 0.1 rad cut needed corrections, hence 0.3.
fn candidates() -> Vec<(&'static str, Option<Remedies>)> {
    let explore = |sigma, until, sigma_final| Remedies {
        exploration: Some(Exploration {
            from: 0,
            sigma,
            until,
            sigma_final,
        }),
        ..Remedies::default()
    };
    let probe = |sigma, until| Remedies {
        probe: Some(Probe {
            from: 0,
            sigma,
            until,
        }),
        ..Remedies::default()
    };
    let damped = |r: Remedies, d| Remedies {
        damping: Some(d),
        ..r
    };
    let late = |mut r: Remedies, from| {
        if let Some(e) = &mut r.exploration {
            e.from = from;
        }
        if let Some(p) = &mut r.probe {
            p.from = from;
        }
        r
    };
    vec![
        ("baseline", None),
        (
            "step-0.5",
            Some(Remedies {
                step: Some(0.5),
                ..Remedies::default()
            }),
        ),
        ("explore-0.03-off5000", Some(explore(0.03, 5000, None))),
        (
            "explore-0.03-decay0.003",
            Some(explore(0.03, 10_000, Some(0.003))),
        ),
        ("probe-0.03", Some(probe(0.03, None))),
        ("probe-0.03-off5000", Some(probe(0.03, Some(5000)))),
        ("probe-0", Some(probe(0.0, None))),
        (
            "trust-0.1",
            Some(Remedies {
                max_fine_move: Some(0.1),
                ..Remedies::default()
            }),
        ),
        // Added after the first table (see above).
        (
            "trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..Remedies::default()
            }),
        ),
        ("damp-0.01", Some(damped(Remedies::default(), 0.01))),
        (
            "explore-0.03-off5000-damp-0.003",
            Some(damped(explore(0.03, 5000, None), 0.003)),
        ),
        (
            "explore-0.03-off5000-damp-0.01",
            Some(damped(explore(0.03, 5000, None), 0.01)),
        ),
        (
            "probe-0.03-damp-0.003",
            Some(damped(probe(0.03, None), 0.003)),
        ),
        (
            "probe-0.03-damp-0.01",
            Some(damped(probe(0.03, None), 0.01)),
        ),
        // Added after the second table: noise only once the map has unfolded.
        (
            "explore-0.03-1000..5000",
            Some(late(explore(0.03, 5000, None), 1000)),
        ),
        (
            "explore-0.03-1000..5000-damp-0.01",
            Some(late(damped(explore(0.03, 5000, None), 0.01), 1000)),
        ),
        (
            "probe-0.03-from1000-damp-0.01",
            Some(late(damped(probe(0.03, None), 0.01), 1000)),
        ), // Added after the third table: around the best so far.
        (
            "explore-0.03-off5000-damp-0.03",
            Some(damped(explore(0.03, 5000, None), 0.03)),
        ),
        (
            "explore-0.03-off5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.03, 5000, None), 0.01)
            }),
        ), // Sensitivity of the last one: half and double the noise, noise off at 3000 or 8000.
        (
            "explore-0.015-off5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.015, 5000, None), 0.01)
            }),
        ),
        (
            "explore-0.06-off5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.06, 5000, None), 0.01)
            }),
        ),
        (
            "explore-0.03-off3000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.03, 3000, None), 0.01)
            }),
        ),
        (
            "explore-0.03-off8000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..damped(explore(0.03, 8000, None), 0.01)
            }),
        ), // Noise only after trial 250, so that the error at 200 is the paper's rule's (claim C1).
        (
            "explore-0.03-250..5000-damp-0.01-trust-0.3",
            Some(Remedies {
                max_fine_move: Some(0.3),
                ..late(damped(explore(0.03, 5000, None), 0.01), 250)
            }),
        ),
    ]
}

/// The setup of `body`: the paper's, or one of its bodies of `crates/experiments` ablations.
fn setup(body: &str) -> PaperSetup {
    let mut s = PaperSetup::new();
    let links: Vec<f64> = match body {
        "paper" => return s,
        "links-equal" => vec![0.225; 4],
        "7dof" => vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07],
        other => usage(&format!("unknown body {other}")),
    };
    s.arm = kinematics::Arm::new(kinematics::ArmDescription {
        base_height: s.arm.base_height(),
        link_lengths: links,
        joint_limits: None,
    })
    .expect("a valid arm");
    s
}

/// One run's per-trial errors (`|x - x_f| / D`; NaN where the target was unseen) and its
/// probe moves.
fn run(
    setup: &PaperSetup,
    seed: u64,
    remedies: Option<Remedies>,
    trials: usize,
) -> (Vec<f64>, u64) {
    let (errors, net) = run_net(setup, seed, remedies, trials);
    (errors, net.stats().probe_moves)
}

/// [`run`], returning the trained network.
fn run_net(
    setup: &PaperSetup,
    seed: u64,
    remedies: Option<Remedies>,
    trials: usize,
) -> (Vec<f64>, visuomotor::Network) {
    let (arm, eyes, work_space) = (&setup.arm, &setup.eyes, &setup.work_space);
    let d = work_space.linear_dimension();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut targets = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    let params = LearningParams {
        remedies: remedies.map(|r| Remedies { seed, ..r }),
        ..LearningParams::paper_default()
    };
    let mut net = setup.network(params, &mut rng).expect("a valid setup");
    let mut rec = TrialRecord::default();
    let errors = (0..trials)
        .map(|_| {
            let target = work_space.sample(&mut targets);
            match net.learn(arm, eyes, target, &mut rec) {
                Ok(()) => rec.error() / d,
                Err(skip) if skip.arm_moved() => rec.error() / d,
                Err(_) => f64::NAN,
            }
        })
        .collect();
    (errors, net)
}

/// `--trace`: per candidate and seed, the 500-trial mean errors (% of D), the largest `|A_r|`
/// (Frobenius) over the neurons at the end and the counters.
fn trace(setup: &PaperSetup, list: &[(&str, Option<Remedies>)], seeds: &[u64], trials: usize) {
    for (name, remedies) in list {
        for &seed in seeds {
            let (e, net) = run_net(setup, seed, remedies.clone(), trials);
            let curve: Vec<String> = (0..trials / 500)
                .map(|k| format!("{:.2}", 100.0 * window(&e, k * 500..(k + 1) * 500)))
                .collect();
            let a_max = (0..net.node_count())
                .map(|r| net.a(r).iter().map(|x| x * x).sum::<f64>().sqrt())
                .fold(0.0, f64::max);
            let worst = e
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .fold(0.0, f64::max);
            println!(
                "{name} seed {seed}: per 500 trials {}; max |A_r| {a_max:.3}; worst trial {:.1}; {:?}",
                curve.join(" "),
                100.0 * worst,
                net.stats()
            );
        }
    }
}

/// The mean of the finite errors of trials `range` (clipped to the run).
fn window(errors: &[f64], range: Range<usize>) -> f64 {
    let xs: Vec<f64> = errors[range.start.min(errors.len())..range.end.min(errors.len())]
        .iter()
        .copied()
        .filter(|e| e.is_finite())
        .collect();
    xs.iter().sum::<f64>() / xs.len().max(1) as f64
}

/// The `q` quantile (linear interpolation between order statistics).
fn quantile(xs: &[f64], q: f64) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (pos - lo as f64) * (v[hi] - v[lo])
}

fn usage(msg: &str) -> ! {
    if !msg.is_empty() {
        eprintln!("remedies: {msg}");
    }
    eprintln!(
        "usage: remedies [--seeds A..B] [--trials N] [--only NAME,..] [--body paper|links-equal|7dof] [--threads N]"
    );
    std::process::exit(2)
}

fn main() {
    let (mut seeds, mut trials, mut threads) = (100u64..150, 10_000usize, 2usize);
    let (mut only, mut body) = (None::<Vec<String>>, "paper".to_string());
    let mut trace_mode = false;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| usage(&format!("{arg} needs a value")))
        };
        match arg.as_str() {
            "--seeds" => {
                let v = value();
                let (a, b) = v.split_once("..").unwrap_or_else(|| usage("--seeds A..B"));
                match (a.parse(), b.parse()) {
                    (Ok(a), Ok(b)) if a < b => seeds = a..b,
                    _ => usage("--seeds A..B with A < B"),
                }
            }
            "--trials" => {
                trials = value().parse().unwrap_or_else(|_| usage("--trials N"));
                if trials < 250 {
                    usage("--trials at least 250");
                }
            }
            "--threads" => {
                threads = value().parse().unwrap_or_else(|_| usage("--threads N"));
                threads = threads.max(1);
            }
            "--only" => only = Some(value().split(',').map(String::from).collect()),
            "--body" => body = value(),
            "--trace" => trace_mode = true,
            "--help" | "-h" => usage(""),
            other => usage(&format!("unknown argument {other}")),
        }
    }
    let setup = setup(&body);
    let mut list = candidates();
    if let Some(only) = &only {
        for name in only {
            if !list.iter().any(|(n, _)| n == name) {
                usage(&format!("unknown candidate {name}"));
            }
        }
        list.retain(|(n, _)| only.iter().any(|o| o == n));
    }
    let seed_list: Vec<u64> = seeds.clone().collect();
    if trace_mode {
        return trace(&setup, &list, &seed_list, trials);
    }
    // e(t) at 6000 and 200 (and at 10 000 in longer runs).
    let checkpoints: Vec<usize> = [10_000, 6000, 200]
        .into_iter()
        .filter(|&t| t + 50 <= trials)
        .collect();
    println!(
        "body {body} ({} joints), seeds {}..{} ({}), {trials} trials; error = |x - x_f| / D, %; \
         final = mean of the last 100 trials; e(t) = mean of trials t-50..t+49; median over seeds",
        setup.arm.joint_count(),
        seeds.start,
        seeds.end,
        seed_list.len()
    );
    let mut head = format!(
        "{:<24} {:>8} {:>10} {:>10} {:>10}",
        "candidate", "<1%", "final med", "final q90", "final mean"
    );
    for t in &checkpoints {
        head += &format!(" {:>10}", format!("e({t}) med"));
    }
    println!("{head} {:>8}  seeds >= 1% (seed:final)", "probe/t");
    for (name, remedies) in list {
        let chunk = seed_list.len().div_ceil(threads);
        let runs: Vec<(u64, Vec<f64>, u64)> = std::thread::scope(|scope| {
            let handles: Vec<_> = seed_list
                .chunks(chunk)
                .map(|part| {
                    let (setup, remedies) = (&setup, remedies.clone());
                    scope.spawn(move || {
                        part.iter()
                            .map(|&seed| {
                                let (e, probes) = run(setup, seed, remedies.clone(), trials);
                                (seed, e, probes)
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("a run panicked"))
                .collect()
        });
        let finals: Vec<f64> = runs
            .iter()
            .map(|(_, e, _)| 100.0 * window(e, trials - 100..trials))
            .collect();
        let at = |t: usize| -> f64 {
            let xs: Vec<f64> = runs
                .iter()
                .map(|(_, e, _)| 100.0 * window(e, t.saturating_sub(50)..t + 50))
                .collect();
            quantile(&xs, 0.5)
        };
        let bad: Vec<String> = runs
            .iter()
            .zip(&finals)
            .filter(|(_, f)| **f >= 1.0)
            .map(|((seed, _, _), f)| format!("{seed}:{f:.2}"))
            .collect();
        let probes: u64 = runs.iter().map(|r| r.2).sum();
        let mut line = format!(
            "{:<24} {:>8} {:>10.3} {:>10.3} {:>10.3}",
            name,
            format!("{}/{}", finals.len() - bad.len(), finals.len()),
            quantile(&finals, 0.5),
            quantile(&finals, 0.9),
            finals.iter().sum::<f64>() / finals.len() as f64,
        );
        for &t in &checkpoints {
            line += &format!(" {:>10.3}", at(t));
        }
        let per_trial = probes as f64 / (trials * runs.len()) as f64;
        println!("{line} {per_trial:>8.2}  {}", bad.join(" "));
    }
}
