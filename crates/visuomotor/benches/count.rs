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
//! Its only output is one line: the mean wall time of a timed trial and a hash of the final state.
#![allow(clippy::print_stdout)]

use std::hint::black_box;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::{Init, LatticeTopology, LearningParams, Network, TrialRecord};
use world::WorkSpace;

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[inline(never)]
fn timed_trials(
    net: &mut Network,
    arm: &kinematics::Arm,
    eyes: &stereo_vision::StereoPair,
    targets: &[glam::DVec3],
    rec: &mut TrialRecord,
) {
    for &t in targets {
        let _ = black_box(net.learn(arm, eyes, t, rec));
    }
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
    let init = Init {
        eyes: &eyes,
        work_space: &work_space,
        postures: &postures,
    };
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
    let mut net = Network::random(LatticeTopology::new(lattice), 5, params, init, &mut rng)
        .expect("valid setup");
    let mut rec = TrialRecord::default();
    for _ in 0..env("COUNT_WARM", 9000) {
        let _ = net.learn(&arm, &eyes, work_space.sample(&mut rng), &mut rec);
    }
    let targets: Vec<_> = (0..env("COUNT_TRIALS", 1000))
        .map(|_| work_space.sample(&mut rng))
        .collect();
    let restore = env("COUNT_RESTORE", 0) as usize;
    let per = if restore == 0 {
        let start = Instant::now();
        timed_trials(&mut net, &arm, &eyes, &targets, &mut rec);
        start.elapsed().as_secs_f64() / targets.len().max(1) as f64
    } else {
        // As the criterion trial benchmarks: the state restored (untimed) every `restore` trials.
        let snapshot = net.clone();
        let mut total = 0.0;
        for block in targets.chunks(restore) {
            net.clone_from(&snapshot);
            let start = Instant::now();
            timed_trials(&mut net, &arm, &eyes, block, &mut rec);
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
