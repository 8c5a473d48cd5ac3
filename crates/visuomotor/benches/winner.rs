//! The winner search alone, for instruction counts and its growth with the lattice: `w` an
//! ordered map (`WINNER_MAP=grid`, the default: the images of a regular grid over the work
//! space, one node per lattice node, the lattice's axes along x, y, z) or a trained one
//! (`WINNER_MAP=trained`: the paper's trial run `WINNER_TRAIN` times, default 10 000, on
//! seed 1), then `WINNER_QUERIES` (default 10 000) targets' images searched in
//! `timed_queries`, by the pruned index (`WINNER_SEARCH=index`, the default), by the index
//! without its boxes (`blocks`: every block of 8 nodes, `WinnerIndex::winner_scan`) or by the
//! plain scan (`scan`, `som_lattice::winner`). `WINNER_SHAPE` is the lattice (default
//! 7x12x4). Under callgrind:
//!
//! ```sh
//! valgrind --tool=callgrind --toggle-collect='*timed_queries*' target/release/deps/winner-*
//! ```
//!
//! Its only output is one line: the shape, the mean wall time of a search and a checksum of the
//! winners (the same for both searches).
#![allow(clippy::print_stdout)]

use std::hint::black_box;
use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{Eyes, SimWorld, WorkSpace, images_of_targets};
use visuomotor::{Init, LatticeTopology, LearningParams, Network, TrialRecord};

fn env(name: &str, default: &str) -> String {
    std::env::var(name).unwrap_or_else(|_| default.into())
}

fn number(name: &str, default: u64) -> u64 {
    env(name, &default.to_string())
        .parse()
        .unwrap_or_else(|_| panic!("{name}: a whole number"))
}

#[inline(never)]
fn timed_queries(search: &dyn Fn(&[f64; 4]) -> usize, us: &[[f64; 4]]) -> usize {
    us.iter().fold(0, |sum, u| {
        sum.wrapping_mul(31).wrapping_add(black_box(search(u)))
    })
}

fn main() {
    // `cargo bench` passes `--bench`; a filter that excludes this target skips it.
    if std::env::args()
        .skip(1)
        .any(|a| !a.starts_with('-') && a != "winner")
    {
        return;
    }
    let eyes = stereo_vision::StereoPair::paper_default();
    let work_space = WorkSpace::paper_default();
    let shape_name = env("WINNER_SHAPE", "7x12x4");
    let shape: Vec<usize> = shape_name
        .split('x')
        .map(|side| side.parse().expect("WINNER_SHAPE: sides like 7x12x4"))
        .collect();
    let lattice = som_lattice::Lattice::new(&shape).expect("valid lattice");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let w: Vec<[f64; 4]> = match env("WINNER_MAP", "grid").as_str() {
        "grid" => {
            assert_eq!(shape.len(), 3, "a grid map needs three axes");
            let mut c = vec![0; 3];
            (0..lattice.len())
                .map(|r| {
                    lattice.coords_into(r, &mut c);
                    let x: [f64; 3] = std::array::from_fn(|a| {
                        let f = (c[a] as f64 + 0.5) / shape[a] as f64;
                        work_space.min[a] + f * (work_space.max[a] - work_space.min[a])
                    });
                    eyes.see(glam::DVec3::from(x))
                        .expect("the work space is seen")
                })
                .collect()
        }
        "trained" => {
            let arm = kinematics::Arm::paper_five_joint();
            let postures = kinematics::PostureSampler::default();
            let images =
                images_of_targets(&eyes, &work_space, lattice.len(), &mut rng).expect("in view");
            let init = Init {
                images: &images,
                image_scale: eyes.image_scale(),
                postures: &postures,
            };
            let params = LearningParams::paper_default();
            let topology = LatticeTopology::new(lattice.clone());
            let mut net =
                Network::random(topology, 5, params, init, &mut rng).expect("valid setup");
            let mut sim =
                SimWorld::new(arm, eyes.clone(), work_space, ChaCha8Rng::seed_from_u64(0));
            let mut rec = TrialRecord::default();
            for _ in 0..number("WINNER_TRAIN", 10_000) {
                let u = eyes.see(work_space.sample(&mut rng));
                let _ = net.learn(&mut sim, u, &mut rec);
            }
            net.ws().to_vec()
        }
        other => panic!("WINNER_MAP: grid or trained, not {other}"),
    };
    let us: Vec<[f64; 4]> = (0..number("WINNER_QUERIES", 10_000))
        .filter_map(|_| eyes.see(work_space.sample(&mut rng)))
        .collect();
    let index = som_lattice::WinnerIndex::new(&w);
    let by_index = |u: &[f64; 4]| index.winner(u);
    let by_blocks = |u: &[f64; 4]| index.winner_scan(u);
    let by_scan = |u: &[f64; 4]| som_lattice::winner(&w, u);
    let search: &dyn Fn(&[f64; 4]) -> usize = match env("WINNER_SEARCH", "index").as_str() {
        "index" => &by_index,
        "blocks" => &by_blocks,
        "scan" => &by_scan,
        other => panic!("WINNER_SEARCH: index, blocks or scan, not {other}"),
    };
    let start = Instant::now();
    let sum = timed_queries(search, &us);
    let per = start.elapsed().as_secs_f64() / us.len().max(1) as f64;
    println!(
        "winner: {shape_name} ({} nodes), {:.1} ns per search (checksum {sum:016x})",
        w.len(),
        per * 1e9,
    );
}
