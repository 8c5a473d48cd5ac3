//! The close-cameras study (docs/close-cameras.md): trains maps on a body and a camera pair
//! under a recipe and tests them on the fixed test protocol, writing one CSV row per seed,
//! checkpoint and number of corrections.
//!
//! The test protocol: [`TEST_TARGETS`] targets drawn uniformly from the work space from their
//! own stream ([`TEST_SEED`], the same for every learner and seed), each reached with learning
//! and exploration off and nothing written back ([`Network::reach_corrected`] with
//! `Corrections::up_to(3)`), the error `|x - x_k| / D` after the gross move (k = 0) and after
//! k = 1, 2, 3 corrections.
//!
//! ```sh
//! cargo run --release -p experiments --no-default-features --example close_cameras -- \
//!     --body five --cameras close --recipe robust --whiten --seeds 100..119 \
//!     --checkpoints 200,500,1000,5000,10000 --label white > white.csv
//! ```
//!
//! Options: `--body five|links-equal|links-reversed|seven|ur5|panda`, `--cameras
//! default|close|far`, `--recipe robust|paper`, `--whiten`, `--explore SIGMA:UNTIL[:FINAL]`
//! (replaces the recipe's exploration), `--from-targets N` (the transform from the images of N
//! targets observed before training instead of the initial `w`), `--adapt EVERY:WINDOW`
//! (re-estimate the transform every EVERY trials from the last WINDOW targets' images),
//! `--seeds A..B` (inclusive), `--checkpoints T1,T2,..`, `--label NAME`, `--configs DIR`, and
//! variants of the whitening studied and not chosen: `--equal-spreads` (the three directions
//! whitened to equal spreads instead of the lattice's proportions), `--gain4-widest` (the
//! fourth, off-manifold direction at the widest direction's gain instead of the third's), both
//! re-expressing the map drawn for the chosen transform before its first trial, `--init-raw`
//! (the initial `A` drawn in retina units and re-expressed, instead of drawn in whitened units)
//! and `--a-init S` (another `learning.a_init_scale`).
//!
//! Columns: label, body, cameras, seed, trial, k, the median, 90th percentile and worst test
//! error (% of D), the targets whose error after k corrections exceeds their gross move's and
//! their error after one correction, and the targets above 1% of D (counts), the mean training
//! error (% of D) over the 1000 and the 10 000 trials before the checkpoint, and the number of
//! test targets reached.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::path::{Path, PathBuf};

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use runs::config::{Config, Setup};
use runs::traced::Traced;
use runs::training as run;
use simulated_world::Eyes;
use visuomotor::{Corrections, Exploration, Network, ReachTrace, TrialRecord, Whitening};

/// The number of test targets.
const TEST_TARGETS: usize = 500;
/// The key of the test targets' stream (stream 0), the same for every learner and seed.
const TEST_SEED: u64 = 0x7e57_7a26;
/// The most corrections tested.
const K: usize = 3;
/// The stream of a seed's pre-training observed targets (`--from-targets`).
const OBSERVED_STREAM: u64 = 4;

struct Args {
    body: String,
    cameras: String,
    recipe: String,
    whiten: bool,
    explore: Option<Exploration>,
    from_targets: Option<usize>,
    adapt: Option<(u64, usize)>,
    seeds: (u64, u64),
    checkpoints: Vec<u64>,
    label: String,
    configs: PathBuf,
    gain4_widest: bool,
    equal_spreads: bool,
    a_init: Option<f64>,
    init_raw: bool,
}

fn parse_args() -> Args {
    let mut a = Args {
        body: "five".into(),
        cameras: "default".into(),
        recipe: "robust".into(),
        whiten: false,
        explore: None,
        from_targets: None,
        adapt: None,
        seeds: (100, 109),
        checkpoints: vec![200, 500, 1000, 5000, 10_000],
        label: String::new(),
        configs: PathBuf::from("configs"),
        gain4_widest: false,
        equal_spreads: false,
        a_init: None,
        init_raw: false,
    };
    let mut it = std::env::args().skip(1);
    let fail = |m: String| -> ! {
        eprintln!("close_cameras: {m}");
        std::process::exit(2)
    };
    let num = |s: &str| -> f64 {
        s.parse()
            .unwrap_or_else(|_| fail(format!("not a number: {s}")))
    };
    while let Some(arg) = it.next() {
        let mut value = || {
            it.next()
                .unwrap_or_else(|| fail(format!("{arg} needs a value")))
        };
        match arg.as_str() {
            "--body" => a.body = value(),
            "--cameras" => a.cameras = value(),
            "--recipe" => a.recipe = value(),
            "--whiten" => a.whiten = true,
            "--explore" => {
                let v = value();
                let p: Vec<f64> = v.split(':').map(num).collect();
                if p.len() < 2 {
                    fail(format!("--explore SIGMA:UNTIL[:FINAL], got {v}"));
                }
                a.explore = Some(Exploration {
                    sigma: p[0],
                    from: 0,
                    until: p[1] as u64,
                    sigma_final: p.get(2).copied(),
                });
            }
            "--from-targets" => a.from_targets = Some(num(&value()) as usize),
            "--adapt" => {
                let v = value();
                let p: Vec<f64> = v.split(':').map(num).collect();
                if p.len() != 2 {
                    fail(format!("--adapt EVERY:WINDOW, got {v}"));
                }
                a.adapt = Some((p[0] as u64, p[1] as usize));
            }
            "--seeds" => {
                let v = value();
                let (lo, hi) = v
                    .split_once("..")
                    .unwrap_or_else(|| fail(format!("--seeds A..B, got {v}")));
                a.seeds = (num(lo) as u64, num(hi) as u64);
            }
            "--checkpoints" => a.checkpoints = value().split(',').map(|s| num(s) as u64).collect(),
            "--label" => a.label = value(),
            "--configs" => a.configs = PathBuf::from(value()),
            "--gain4-widest" => a.gain4_widest = true,
            "--equal-spreads" => a.equal_spreads = true,
            "--a-init" => a.a_init = Some(num(&value())),
            "--init-raw" => a.init_raw = true,
            other => fail(format!("unknown argument {other}")),
        }
    }
    a.checkpoints.sort_unstable();
    if a.label.is_empty() {
        a.label = a.recipe.clone();
    }
    a
}

/// The setup of `body` with `cameras`, learning by `recipe`.
fn setup(a: &Args) -> Setup {
    let load = |name: &str| -> Setup {
        Config::load(&a.configs.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let recipe = match a.recipe.as_str() {
        "robust" => load("robust-5dof.toml").config.learning,
        "paper" => load("redundant-5dof.toml").config.learning,
        r => panic!("unknown recipe {r}"),
    };
    let mut config = match a.body.as_str() {
        "ur5" => load("ur5.toml").config,
        "panda" => load("panda.toml").config,
        _ => load("robust-5dof.toml").config,
    };
    match a.body.as_str() {
        "five" | "ur5" | "panda" => {}
        "links-equal" => config.arm.link_lengths = Some(vec![0.225; 4]),
        "links-reversed" => config.arm.link_lengths = Some(vec![0.15, 0.20, 0.25, 0.30]),
        "seven" => config.arm.link_lengths = Some(vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07]),
        b => panic!("unknown body {b}"),
    }
    let (l, r) = (&mut config.cameras.left, &mut config.cameras.right);
    match a.cameras.as_str() {
        "default" => {}
        // A third of the 0.9 m baseline, everything else as it was.
        "close" => {
            l.position[1] /= 3.0;
            r.position[1] /= 3.0;
        }
        // The pair's midpoint twice as far from the point it looks at, the baseline kept.
        "far" => {
            let look = DVec3::from_array(l.look_at);
            let mid = (DVec3::from_array(l.position) + DVec3::from_array(r.position)) / 2.0;
            let shift = mid - look;
            for p in [&mut l.position, &mut r.position] {
                *p = (DVec3::from_array(*p) + shift).to_array();
            }
        }
        c => panic!("unknown cameras {c}"),
    }
    config.learning = recipe;
    if let Some(s) = a.a_init {
        config.learning.a_init_scale = s;
    }
    if let Some(r) = &mut config.learning.remedies {
        r.whiten = a.whiten;
        if a.explore.is_some() {
            r.exploration = a.explore;
        }
    } else if a.whiten {
        config.learning.remedies = Some(visuomotor::Remedies {
            whiten: true,
            ..Default::default()
        });
    }
    config
        .validate(Path::new("close_cameras"))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// [`Whitening::estimate`] with other gains: the three manifold directions' spreads in the
/// ratios `spreads` (widest first; `[1, 1, 1]` is the estimate's), keeping their total variance,
/// and the fourth direction at the widest's gain (`gain4_widest`) or the third's.
fn whitening_with(images: &[[f64; 4]], spreads: [f64; 3], gain4_widest: bool) -> Whitening {
    let n = images.len() as f64;
    let m: [f64; 4] = std::array::from_fn(|k| images.iter().map(|u| u[k]).sum::<f64>() / n);
    let c = nalgebra::Matrix4::from_fn(|i, j| {
        images
            .iter()
            .map(|u| (u[i] - m[i]) * (u[j] - m[j]))
            .sum::<f64>()
            / n
    });
    let e = c.symmetric_eigen();
    let mut idx = [0, 1, 2, 3];
    idx.sort_by(|&i, &j| e.eigenvalues[j].total_cmp(&e.eigenvalues[i]));
    let l: Vec<f64> = idx.iter().map(|&i| e.eigenvalues[i]).collect();
    let total: f64 = l[..3].iter().sum();
    let norm: f64 = spreads.iter().map(|x| x * x).sum();
    let g3: [f64; 3] =
        std::array::from_fn(|i| (spreads[i] * spreads[i] * total / norm / l[i]).sqrt());
    let g = [
        g3[0],
        g3[1],
        g3[2],
        if gain4_widest { g3[0] } else { g3[2] },
    ];
    let t = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            (0..4)
                .map(|k| e.eigenvectors[(i, idx[k])] * g[k] * e.eigenvectors[(j, idx[k])])
                .sum()
        })
    });
    Whitening::new(t, m).expect("invertible")
}

/// The test targets: the same for every learner and seed.
fn test_targets(setup: &Setup) -> Vec<DVec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(TEST_SEED);
    (0..TEST_TARGETS)
        .map(|_| setup.config.work_space.sample(&mut rng))
        .collect()
}

/// The images of `count` targets drawn from `rng` (unseen ones skipped).
fn images(setup: &Setup, rng: &mut ChaCha8Rng, count: usize) -> Vec<[f64; 4]> {
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        if let Some(u) = setup.eyes.see(setup.config.work_space.sample(rng)) {
            out.push(u);
        }
    }
    out
}

/// The mean of the finite numbers of `xs`.
fn mean(xs: &[f64]) -> f64 {
    let seen: Vec<f64> = xs.iter().copied().filter(|e| e.is_finite()).collect();
    seen.iter().sum::<f64>() / seen.len().max(1) as f64
}

/// `q`-quantile (nearest rank) of sorted `xs`.
fn quantile(xs: &[f64], q: f64) -> f64 {
    let i = ((q * xs.len() as f64).ceil() as usize).clamp(1, xs.len()) - 1;
    xs[i]
}

/// Tests `net` on `targets` and writes one row per k.
fn test(
    a: &Args,
    setup: &Setup,
    net: &Network,
    targets: &[DVec3],
    (seed, trial, train_error): (u64, u64, [f64; 2]),
) {
    let d = setup.config.work_space.linear_dimension();
    let corrections = Corrections::up_to(K);
    let mut out = ReachTrace::default();
    // errors[k][i]: target i after k corrections, fraction of D.
    let mut errors: Vec<Vec<f64>> = (0..=K).map(|_| Vec::with_capacity(targets.len())).collect();
    let mut world = Traced::new(setup.world_at(0, ChaCha8Rng::seed_from_u64(0), 0));
    for &x in targets {
        let Some(u) = setup.eyes.see(x) else {
            continue;
        };
        world.clear_moves();
        net.reach_corrected(&mut world, &u, &corrections, &mut out)
            .expect("the simulated world never fails");
        for (k, e) in errors.iter_mut().enumerate() {
            let step = out.kept_within(k);
            let p = world.moves()[step].position.expect("a simulated move");
            e.push((x - p).length() / d);
        }
    }
    let reached = errors[0].len();
    for k in 0..=K {
        let worse_gross = (0..reached)
            .filter(|&i| errors[k][i] > errors[0][i])
            .count();
        let worse_k1 = (0..reached)
            .filter(|&i| errors[k][i] > errors[1][i])
            .count();
        let over = errors[k].iter().filter(|&&e| e > 0.01).count();
        let mut sorted = errors[k].clone();
        sorted.sort_by(f64::total_cmp);
        println!(
            "{},{},{},{seed},{trial},{k},{:.6},{:.6},{:.6},{worse_gross},{worse_k1},{over},{:.6},{:.6},{reached}",
            a.label,
            a.body,
            a.cameras,
            100.0 * quantile(&sorted, 0.5),
            100.0 * quantile(&sorted, 0.9),
            100.0 * sorted[sorted.len() - 1],
            100.0 * train_error[0],
            100.0 * train_error[1],
        );
    }
}

fn main() {
    let a = parse_args();
    let setup = setup(&a);
    let targets = test_targets(&setup);
    let d = setup.config.work_space.linear_dimension();
    let last = *a.checkpoints.last().expect("a checkpoint");
    println!(
        "label,body,cameras,seed,trial,k,median,p90,worst,worse_than_gross,worse_than_k1,over_1pct,train_1k,train_10k,reached"
    );
    let spreads = Whitening::lattice_spreads(setup.lattice.shape());
    for seed in a.seeds.0..=a.seeds.1 {
        let (mut init, mut stream) = run::rngs(seed);
        let params = run::seeded(setup.config.learning.clone(), seed);
        let mut net = if a.init_raw {
            // The raw map's initial A, re-expressed in whitened coordinates.
            let mut raw = params.clone();
            raw.remedies.as_mut().expect("remedies").whiten = false;
            let mut net = run::initial_network(&setup, raw, &mut init).expect("a valid network");
            net.set_params(params).expect("whitening");
            net
        } else {
            run::initial_network(&setup, params, &mut init).expect("a valid network")
        };
        if let Some(count) = a.from_targets {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(OBSERVED_STREAM);
            let by =
                Whitening::estimate(&images(&setup, &mut rng, count), spreads).expect("whitening");
            net.rewhiten(by).expect("whitening on");
        }
        if a.equal_spreads || a.gain4_widest {
            let w = net.whitening().expect("--whiten");
            let raw: Vec<[f64; 4]> = net.ws().iter().map(|u| w.to_retina(u)).collect();
            let spreads = if a.equal_spreads { [1.0; 3] } else { spreads };
            net.rewhiten(whitening_with(&raw, spreads, a.gain4_widest))
                .expect("whitening on");
        }
        let mut window: Vec<[f64; 4]> = Vec::new();
        let mut errors = Vec::with_capacity(last as usize);
        let mut rec = TrialRecord::default();
        let mut world = Traced::new(setup.world_at(0, ChaCha8Rng::seed_from_u64(0), seed));
        let mut next = 0;
        for t in 0..last {
            let target = setup.config.work_space.sample(&mut stream);
            if let Some((every, size)) = a.adapt {
                if let Some(u) = setup.eyes.see(target) {
                    if window.len() == size {
                        window.remove(0);
                    }
                    window.push(u);
                }
                if t > 0 && t % every == 0 && window.len() == size {
                    let by = Whitening::estimate(&window, spreads).expect("whitening");
                    net.rewhiten(by).expect("whitening on");
                }
            }
            world.clear_moves();
            let u = setup.eyes.see(target);
            let _skipped = net
                .learn(&mut world, u, &mut rec)
                .expect("the simulated world never fails");
            // The error after the fine move (the gross move's when the cameras lost sight).
            let moves = world.moves();
            let fine = moves.get(1).or(moves.first()).and_then(|m| m.position);
            errors.push(fine.map_or(f64::NAN, |p| (target - p).length() / d));
            if t + 1 == a.checkpoints[next] {
                let train = [1000, 10_000].map(|w| mean(&errors[errors.len().saturating_sub(w)..]));
                test(&a, &setup, &net, &targets, (seed, t + 1, train));
                next += 1;
            }
        }
    }
}
