//! Cameras close together see depth as a thin direction of the retinal input: the map learns it
//! badly unless it whitens its input (`learning.remedies.whiten`). A short seeded run on the
//! paper's setup with the two cameras 0.3 m apart (a third of the default baseline), with and
//! without whitening, the rest of the robust recipe the same.

mod support;

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::PaperWorld;
use stereo_vision::{StereoDescription, StereoPair};
use support::Recorded;
use visuomotor::{
    Corrections, Exploration, LearningParams, Network, PaperMap, ReachTrace, Remedies, TrialRecord,
};

const TRIALS: usize = 3000;

/// The paper's world with the cameras 0.3 m apart, looking at the same point.
fn close_setup() -> PaperWorld {
    let mut setup = PaperWorld::new();
    let mut cameras = StereoDescription::paper_default();
    cameras.left.position[1] = -0.15;
    cameras.right.position[1] = 0.15;
    setup.eyes = StereoPair::from_description(&cameras).unwrap();
    setup
}

fn world(setup: &PaperWorld) -> Recorded<kinematics::Arm, StereoPair> {
    Recorded::new(setup.arm.clone(), setup.eyes.clone(), setup.work_space)
}

/// The robust recipe's remedies (configs/robust-5dof.toml), exploration for the whole run.
fn params(whiten: bool, seed: u64) -> LearningParams {
    LearningParams {
        remedies: Some(Remedies {
            seed,
            damping: Some(0.01),
            max_fine_move: Some(0.3),
            exploration: Some(Exploration {
                sigma: 0.03,
                from: 0,
                until: TRIALS as u64,
                sigma_final: None,
            }),
            whiten,
            ..Remedies::default()
        }),
        ..LearningParams::paper_default()
    }
}

fn trained(setup: &PaperWorld, whiten: bool, seed: u64) -> Network {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut targets = ChaCha8Rng::seed_from_u64(seed);
    targets.set_stream(1);
    let map = PaperMap::new();
    let (eyes, ws) = (&setup.eyes, &setup.work_space);
    let params = params(whiten, seed);
    let mut net = support::network(eyes, ws, &map.postures, map.lattice, 5, params, &mut rng);
    let mut world = world(setup);
    let mut rec = TrialRecord::default();
    for _ in 0..TRIALS {
        let x = setup.work_space.sample(&mut targets);
        let _ = support::learn(&mut net, &mut world, x, &mut rec);
    }
    assert_eq!(net.whitening().is_some(), whiten);
    net
}

/// The median error after three corrections over held-out targets, a fraction of D.
fn median_error(setup: &PaperWorld, net: &Network, targets: &[DVec3]) -> f64 {
    let d = setup.work_space.linear_dimension();
    let mut out = ReachTrace::default();
    let mut world = world(setup);
    let mut errors: Vec<f64> = targets
        .iter()
        .filter_map(|&x| {
            support::reach(net, &mut world, x, &Corrections::up_to(3), &mut out)?.unwrap();
            Some((x - world.positions[out.kept()]).length() / d)
        })
        .collect();
    errors.sort_by(f64::total_cmp);
    errors[errors.len() / 2]
}

#[test]
fn whitening_learns_close_cameras_better() {
    let setup = close_setup();
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let targets: Vec<DVec3> = (0..200)
        .map(|_| setup.work_space.sample(&mut rng))
        .collect();
    let (mut raw_sum, mut white_sum) = (0.0, 0.0);
    for seed in 1..=3 {
        let raw = median_error(&setup, &trained(&setup, false, seed), &targets);
        let white = median_error(&setup, &trained(&setup, true, seed), &targets);
        assert!(white < raw, "seed {seed}: whitened {white} vs raw {raw}");
        raw_sum += raw;
        white_sum += white;
    }
    assert!(
        white_sum < 0.5 * raw_sum,
        "mean median error: whitened {} vs raw {}",
        white_sum / 3.0,
        raw_sum / 3.0
    );
}

#[test]
fn the_same_seed_gives_the_same_whitened_map() {
    let setup = close_setup();
    let a = trained(&setup, true, 5);
    let b = trained(&setup, true, 5);
    assert_eq!(a.to_json(), b.to_json());
}
