//! Benchmarks of the learning trial: one trial early and late in training, the winner
//! search (plain, and the learner's index), the neighbourhood update, a whole 10 000-trial run, and scaling with the lattice and
//! the joint count; and the test reach with up to 3 corrections. `docs/performance.md` gives the figures and the commands.
//!
//! Learning mutates the map, so every per-trial benchmark restores a snapshot of the network
//! (untimed) every `BLOCK` trials: the timed trials start from the state the benchmark names
//! (at most `BLOCK` trials of drift, which moves the schedules by `BLOCK / t_max`).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Eyes, SimWorld, WorkSpace, images_of_targets};
use visuomotor::Neighbourhood;
use visuomotor::{
    Corrections, Init, LatticeTopology, LearningParams, Network, ReachTrace, TrialRecord,
};

type Sim = SimWorld<kinematics::Arm, stereo_vision::StereoPair>;

/// Trials timed between two restores of the snapshot.
const BLOCK: u64 = 64;
/// Targets cycled through by the per-trial benchmarks (pre-drawn: the RNG is not timed there).
const TARGETS: usize = 1024;

struct World {
    arm: kinematics::Arm,
    eyes: stereo_vision::StereoPair,
    work_space: WorkSpace,
}

impl World {
    /// The simulated world the learner drives (its own targets are never drawn here).
    fn sim(&self) -> Sim {
        SimWorld::new(
            self.arm.clone(),
            self.eyes.clone(),
            self.work_space,
            ChaCha8Rng::seed_from_u64(0),
        )
    }
}

fn world(joints: usize) -> World {
    // Link lengths summing to 0.9 m, as the paper's 5-joint arm (0.30 + 0.25 + 0.20 + 0.15).
    let arm = match joints {
        5 => kinematics::Arm::paper_five_joint(),
        n => kinematics::Arm::new(kinematics::YawPitchDescription {
            base_height: 0.3,
            link_lengths: vec![0.9 / (n - 1) as f64; n - 1],
            joint_limits: None,
        })
        .expect("valid arm"),
    };
    World {
        arm,
        eyes: stereo_vision::StereoPair::paper_default(),
        work_space: WorkSpace::paper_default(),
    }
}

fn network(w: &World, shape: &[usize], joints: usize, rng: &mut ChaCha8Rng) -> Network {
    network_with(w, shape, joints, LearningParams::paper_default(), rng)
}

/// The truncated-neighbourhood parameters compared in `docs/performance.md`.
fn truncated(cutoff: f64) -> LearningParams {
    LearningParams {
        neighbourhood: Neighbourhood::Truncated { cutoff },
        ..LearningParams::paper_default()
    }
}

fn network_with(
    w: &World,
    shape: &[usize],
    joints: usize,
    params: LearningParams,
    rng: &mut ChaCha8Rng,
) -> Network {
    let lattice = som_lattice::Lattice::new(shape).expect("valid lattice");
    let postures = kinematics::PostureSampler::default();
    let images = images_of_targets(&w.eyes, &w.work_space, lattice.len(), rng).expect("in view");
    let init = Init {
        images: &images,
        image_scale: w.eyes.image_scale(),
        postures: &postures,
    };
    Network::random(LatticeTopology::new(lattice), joints, params, init, rng).expect("valid setup")
}

/// `trials` learning trials on random targets (skipped trials count as trials, as in a run).
fn train(net: &mut Network, w: &World, trials: u64, rng: &mut ChaCha8Rng) {
    let mut rec = TrialRecord::default();
    let mut sim = w.sim();
    for _ in 0..trials {
        let u = w.eyes.see(w.work_space.sample(rng));
        let _ = net.learn(&mut sim, u, &mut rec);
    }
}

/// Times `iters` learning trials, each block of `BLOCK` starting from `snapshot`: each trial
/// the target's image, the two moves through the simulated world, and the learning step.
fn time_trials(snapshot: &Network, w: &World, targets: &[glam::DVec3], iters: u64) -> Duration {
    let mut net = snapshot.clone();
    let mut rec = TrialRecord::default();
    let mut sim = w.sim();
    // Warm the record's buffers so that the timed trials allocate nothing.
    let _ = net
        .clone()
        .learn(&mut sim, w.eyes.see(targets[0]), &mut rec);
    let mut total = Duration::ZERO;
    let mut done = 0;
    let mut k = 0;
    while done < iters {
        net.clone_from(snapshot);
        let n = BLOCK.min(iters - done);
        let start = Instant::now();
        for _ in 0..n {
            let u = w.eyes.see(targets[k % targets.len()]);
            let _ = black_box(net.learn(&mut sim, u, &mut rec));
            k += 1;
        }
        total += start.elapsed();
        done += n;
    }
    total
}

fn targets(w: &World, rng: &mut ChaCha8Rng) -> Vec<glam::DVec3> {
    (0..TARGETS).map(|_| w.work_space.sample(rng)).collect()
}

/// The paper's setup at trial 0 and after `late` trials.
fn paper_snapshots(late: u64) -> (World, Network, Network, Vec<glam::DVec3>) {
    let w = world(5);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let early = network(&w, &[7, 12, 4], 5, &mut rng);
    let mut trained = early.clone();
    train(&mut trained, &w, late, &mut rng);
    let t = targets(&w, &mut rng);
    (w, early, trained, t)
}

fn trial(c: &mut Criterion) {
    let (w, early, late, targets) = paper_snapshots(9000);
    let mut mid = early.clone();
    train(&mut mid, &w, 5000, &mut ChaCha8Rng::seed_from_u64(2));
    let mut g = c.benchmark_group("trial");
    g.throughput(Throughput::Elements(1));
    for (name, snap) in [("early", &early), ("mid_5000", &mid), ("late_9000", &late)] {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| time_trials(snap, &w, &targets, iters))
        });
    }
    // The late state trained with the adaptation detector of configs/adaptive-5dof.toml
    // watching from trial 0 (an unchanging world: no episode, so the same map as `late`), its
    // averages warm as in a run.
    let watched = {
        let params = LearningParams {
            remedies: Some(visuomotor::Remedies {
                adapt: Some(visuomotor::Adapt {
                    from: 2000,
                    fast: 50.0,
                    baseline_fall: 200.0,
                    baseline_rise: 2000.0,
                    fire: 2.0,
                    calm: 1.3,
                    eyes: 1.2,
                    reopen_at: 1000,
                    reopen_inputs_at: 2000,
                    hold: 1000,
                    anneal: 1,
                }),
                ..visuomotor::Remedies::default()
            }),
            ..LearningParams::paper_default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut net = network_with(&w, &[7, 12, 4], 5, params, &mut rng);
        train(&mut net, &w, 9000, &mut rng);
        assert_eq!(net.adaptation().map(|a| a.episodes), Some(0), "no episode");
        net
    };
    g.bench_function("late_9000_adapt_watching", |b| {
        b.iter_custom(|iters| time_trials(&watched, &w, &targets, iters))
    });
    // The same states in the truncated mode (the parameters are switched, the neurons kept).
    for cutoff in [1e-3, 1e-6] {
        for (name, snap) in [("early", &early), ("mid_5000", &mid), ("late_9000", &late)] {
            let mut snap = snap.clone();
            snap.set_params(truncated(cutoff)).expect("valid cutoff");
            g.bench_function(format!("{name}_truncated_{cutoff:e}"), |b| {
                b.iter_custom(|iters| time_trials(&snap, &w, &targets, iters))
            });
        }
    }
    g.finish();
}

fn parts(c: &mut Criterion) {
    let (w, _, late, targets) = paper_snapshots(9000);
    let us: Vec<[f64; 4]> = targets
        .iter()
        .filter_map(|&x| w.eyes.project(x).ok())
        .collect();
    let mut g = c.benchmark_group("parts");
    let mut k = 0;
    g.bench_function("winner", |b| {
        b.iter(|| {
            k = (k + 1) % us.len();
            som_lattice::winner(black_box(late.ws()), &us[k])
        })
    });
    // The learner's search: the blocks of 8 nodes and their boxes (and, for comparison, every
    // block without the boxes).
    let index = som_lattice::WinnerIndex::new(late.ws());
    g.bench_function("winner_index", |b| {
        b.iter(|| {
            k = (k + 1) % us.len();
            black_box(&index).winner(&us[k])
        })
    });
    g.bench_function("winner_blocks", |b| {
        b.iter(|| {
            k = (k + 1) % us.len();
            black_box(&index).winner_scan(&us[k])
        })
    });

    // The neighbourhood update alone: both neighbourhoods, eqs. (4) and (6) shared over every
    // neuron, and the Kohonen step, on the network's arrays (copied out: the network keeps its
    // own private). Early widths (sigma' = 2.5, sigma = 3): every h is normal.
    let lattice = som_lattice::Lattice::new(&[7, 12, 4]).unwrap();
    let nodes = lattice.len();
    let mut scratch = som_lattice::NeighbourhoodScratch::new(&lattice);
    let (mut h, mut h_out) = (vec![0.0; nodes], vec![0.0; nodes]);
    let mut a: Vec<f64> = (0..nodes).flat_map(|s| late.a(s).to_vec()).collect();
    let mut theta: Vec<f64> = (0..nodes).flat_map(|s| late.theta(s).to_vec()).collect();
    let mut ws = late.ws().to_vec();
    let a_star: Vec<f64> = late.a(100).to_vec();
    let theta_star: Vec<f64> = late.theta(100).to_vec();
    for (name, sigma, sigma_out) in [("early", 3.0, 2.5), ("late", 0.1, 0.01)] {
        g.bench_function(format!("neighbourhood_update_{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % us.len();
                let s = (k * 37) % nodes;
                lattice.neighbourhood_into(s, sigma_out, &mut scratch, &mut h_out);
                visuomotor::equations::share_output(&mut a, &a_star, 0.9, &h_out);
                visuomotor::equations::share_output(&mut theta, &theta_star, 0.9, &h_out);
                lattice.neighbourhood_into(s, sigma, &mut scratch, &mut h);
                som_lattice::kohonen_step(&mut ws, &us[k], 0.05, &h);
            })
        });
    }
    g.bench_function("neighbourhood_h", |b| {
        b.iter(|| {
            k = (k + 1) % nodes;
            lattice.neighbourhood_into(k, black_box(2.5), &mut scratch, &mut h_out);
        })
    });
    g.finish();
}

fn run(c: &mut Criterion) {
    let w = world(5);
    let mut g = c.benchmark_group("run");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(4));
    g.throughput(Throughput::Elements(10_000));
    let modes = [
        ("10000_trials", LearningParams::paper_default()),
        ("10000_trials_truncated_1e-3", truncated(1e-3)),
        ("10000_trials_truncated_1e-6", truncated(1e-6)),
    ];
    for (name, params) in modes {
        g.bench_function(name, |b| {
            let mut seed = 0;
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    seed += 1;
                    let mut rng = ChaCha8Rng::seed_from_u64(seed);
                    let mut net = network_with(&w, &[7, 12, 4], 5, params.clone(), &mut rng);
                    let start = Instant::now();
                    train(&mut net, &w, 10_000, &mut rng);
                    total += start.elapsed();
                    black_box(&net);
                }
                total
            })
        });
    }
    g.finish();
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    g.throughput(Throughput::Elements(1));
    g.measurement_time(Duration::from_secs(2));
    g.warm_up_time(Duration::from_millis(500));
    let cases: [(&[usize], usize); 6] = [
        (&[4, 7, 2], 5),
        (&[7, 12, 4], 5),
        (&[14, 24, 8], 5),
        (&[28, 48, 16], 5),
        (&[7, 12, 4], 3),
        (&[7, 12, 4], 7),
    ];
    for (shape, joints) in cases {
        let w = world(joints);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let early = network(&w, shape, joints, &mut rng);
        let t = targets(&w, &mut rng);
        let id = format!("{}x{}x{}_n{joints}", shape[0], shape[1], shape[2]);
        g.bench_with_input(BenchmarkId::new("early", &id), &early, |b, snap| {
            b.iter_custom(|iters| time_trials(snap, &w, &t, iters))
        });
        // Late (after 6000 trials, the schedules' end): the cost should follow the
        // neighbourhood's support, not the lattice.
        if joints == 5 {
            let mut late = early.clone();
            train(&mut late, &w, 6000, &mut rng);
            g.bench_with_input(BenchmarkId::new("late_6000", &id), &late, |b, snap| {
                b.iter_custom(|iters| time_trials(snap, &w, &t, iters))
            });
        }
    }
    g.finish();
}

/// The test reach: 500 held-out targets on a map trained 10 000 trials, each reached with up to
/// 3 corrections (`Corrections::up_to(3)`, as the test protocol does); throughput in targets.
fn reach(c: &mut Criterion) {
    let (w, _, trained, _) = paper_snapshots(10_000);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let targets: Vec<_> = (0..500).map(|_| w.work_space.sample(&mut rng)).collect();
    let policy = Corrections::up_to(3);
    let mut out = ReachTrace::default();
    let mut sim = w.sim();
    let mut g = c.benchmark_group("reach");
    g.throughput(Throughput::Elements(targets.len() as u64));
    g.bench_function("corrected_3", |b| {
        b.iter(|| {
            for &x in &targets {
                if let Some(u) = w.eyes.see(x) {
                    let _ = black_box(trained.reach_corrected(&mut sim, &u, &policy, &mut out));
                }
            }
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = trial, parts, run, scaling, reach
}
criterion_main!(benches);
