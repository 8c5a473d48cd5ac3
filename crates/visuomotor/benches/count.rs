//! A fixed workload for profilers and instruction counters: the paper's setup,
//! `COUNT_WARM` trials (default 9000) untimed, then `COUNT_TRIALS` (default 1000) timed trials
//! in `timed_trials`. Under callgrind:
//!
//! ```sh
//! valgrind --tool=callgrind --toggle-collect='*timed_trials*' target/release/deps/count-*
//! ```
//!
//! `COUNT_CUTOFF=1e-3` runs the truncated neighbourhood mode instead of the exact one;
//! `COUNT_SHAPE=28x48x16` another lattice (default the paper's 7x12x4); `COUNT_RESTORE=64`
//! restores the state after every 64 timed trials (untimed), as the criterion trial benchmarks
//! do (the hash is then that of the last block's end).
//!
//! `COUNT_REACHES=500` instead times the test reach after the `COUNT_WARM` trials: that many
//! held-out targets (a stream of their own) reached with up to 3 corrections
//! (`Corrections::up_to(3)`, as the test protocol does) in `timed_reaches`:
//!
//! ```sh
//! COUNT_REACHES=500 valgrind --tool=callgrind --toggle-collect='*timed_reaches*' target/release/deps/count-*
//! ```
//!
//! Its only output is one line: the mean wall time of a timed trial (or reach) and a hash of the
//! final state (or of every reach's steps).
#![allow(clippy::print_stdout)]

use std::hint::black_box;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Eyes, SimWorld, WorkSpace, images_of_targets};
use visuomotor::{
    Corrections, Init, LatticeTopology, LearningParams, Network, ReachTrace, TrialRecord,
};

type Sim = SimWorld<kinematics::Arm, stereo_vision::StereoPair>;

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[inline(never)]
fn timed_trials(
    net: &mut Network,
    world: &mut Sim,
    targets: &[glam::DVec3],
    rec: &mut TrialRecord,
) {
    for &t in targets {
        let u = world.eyes().see(t);
        let _ = black_box(net.learn(world, u, rec));
    }
}

/// Every reach's steps, folded into a hash (so that none is optimised away, and a change to any
/// reach shows).
#[inline(never)]
fn timed_reaches(
    net: &Network,
    world: &mut Sim,
    targets: &[glam::DVec3],
    out: &mut ReachTrace,
) -> u64 {
    let policy = Corrections::up_to(3);
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for &t in targets {
        let Some(u) = world.eyes().see(t) else {
            continue;
        };
        net.reach_corrected(world, &u, &policy, out)
            .expect("a simulated world");
        for k in 0..=3 {
            let x = world.body().end_effector(out.posture(out.kept_within(k)));
            for c in [x.x, x.y, x.z] {
                hash = (hash ^ c.to_bits()).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    hash
}

fn main() {
    // `cargo bench` passes `--bench`; a filter that excludes this target skips it.
    if std::env::args()
        .skip(1)
        .any(|a| !a.starts_with('-') && a != "count")
    {
        return;
    }
    let arm = kinematics::Arm::paper_five_joint();
    let eyes = stereo_vision::StereoPair::paper_default();
    let work_space = WorkSpace::paper_default();
    let mut rng = ChaCha8Rng::seed_from_u64(env("COUNT_SEED", 1));
    let postures = kinematics::PostureSampler::default();
    let shape: Vec<usize> = std::env::var("COUNT_SHAPE")
        .unwrap_or_else(|_| "7x12x4".into())
        .split('x')
        .map(|side| side.parse().expect("COUNT_SHAPE: sides like 7x12x4"))
        .collect();
    let lattice = som_lattice::Lattice::new(&shape).expect("valid lattice");
    let mut params = LearningParams::paper_default();
    if let Some(cutoff) = std::env::var("COUNT_CUTOFF")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.neighbourhood = visuomotor::Neighbourhood::Truncated { cutoff };
    }
    let images = images_of_targets(&eyes, &work_space, lattice.len(), &mut rng).expect("in view");
    let init = Init {
        images: &images,
        image_scale: eyes.image_scale(),
        postures: &postures,
    };
    let mut net = Network::random(LatticeTopology::new(lattice), 5, params, init, &mut rng)
        .expect("valid setup");
    let mut world = SimWorld::new(arm, eyes, work_space, ChaCha8Rng::seed_from_u64(0));
    let mut rec = TrialRecord::default();
    for _ in 0..env("COUNT_WARM", 9000) {
        let u = world.eyes().see(work_space.sample(&mut rng));
        let _ = net.learn(&mut world, u, &mut rec);
    }
    let reaches = env("COUNT_REACHES", 0) as usize;
    if reaches > 0 {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let targets: Vec<_> = (0..reaches).map(|_| work_space.sample(&mut rng)).collect();
        let mut out = ReachTrace::default();
        // As the test protocol does: a map fresh from a wide-neighbourhood trial has its winner
        // index brought up to date first.
        net.sync_winner_index();
        // Warm the buffers: the timed reaches allocate nothing.
        let _ = timed_reaches(&net, &mut world, &targets[..1], &mut out);
        let start = Instant::now();
        let hash = timed_reaches(&net, &mut world, &targets, &mut out);
        let per = start.elapsed().as_secs_f64() / reaches as f64;
        println!(
            "count: {:.3} us per reach with up to 3 corrections after {} trials (hash {hash:016x})",
            per * 1e6,
            net.stats().trials,
        );
        return;
    }
    let targets: Vec<_> = (0..env("COUNT_TRIALS", 1000))
        .map(|_| work_space.sample(&mut rng))
        .collect();
    let restore = env("COUNT_RESTORE", 0) as usize;
    let per = if restore == 0 {
        let start = Instant::now();
        timed_trials(&mut net, &mut world, &targets, &mut rec);
        start.elapsed().as_secs_f64() / targets.len().max(1) as f64
    } else {
        // As the criterion trial benchmarks: the state restored (untimed) every `restore` trials.
        let snapshot = net.clone();
        let mut total = 0.0;
        for block in targets.chunks(restore) {
            net.clone_from(&snapshot);
            let start = Instant::now();
            timed_trials(&mut net, &mut world, block, &mut rec);
            total += start.elapsed().as_secs_f64();
        }
        total / targets.len().max(1) as f64
    };
    // A hash of every bit of the state: equal before and after an optimisation means bit-exact.
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let all = (0..net.node_count()).flat_map(|s| {
        net.w(s)
            .iter()
            .chain(net.theta(s))
            .chain(net.a(s))
            .copied()
            .collect::<Vec<_>>()
    });
    for x in all {
        hash = (hash ^ x.to_bits()).wrapping_mul(0x0100_0000_01b3);
    }
    println!(
        "count: {:.3} us per trial after {} trials (state hash {hash:016x})",
        per * 1e6,
        net.stats().trials - targets.len() as u64,
    );
}
