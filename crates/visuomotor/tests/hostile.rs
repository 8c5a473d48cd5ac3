//! Numerical faults: a world that does not move, eyes that lose sight, an arm that reports
//! garbage. Skipped work is counted, a skipped trial leaves the map untouched, and nothing
//! non-finite ever enters the map.

use std::cell::{Cell, RefCell};

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::{Init, LatticeTopology, LearningParams, Network, Skip, TrialRecord};
use world::{Body, Eyes, WorkSpace};

fn network(rng: &mut ChaCha8Rng) -> Network {
    network_with(rng, LearningParams::paper_default())
}

fn network_with(rng: &mut ChaCha8Rng, params: LearningParams) -> Network {
    let eyes = stereo_vision::StereoPair::paper_default();
    let postures = kinematics::PostureSampler::default();
    let init = Init {
        eyes: &eyes,
        work_space: &WorkSpace::paper_default(),
        postures: &postures,
    };
    let lattice = som_lattice::Lattice::new(&[4, 3, 2]).unwrap();
    Network::random(LatticeTopology::new(lattice), 5, params, init, rng).unwrap()
}

/// Every number of the map, as bits.
fn bits(net: &Network) -> Vec<u64> {
    net.numbers().map(f64::to_bits).collect()
}

fn a_bits(net: &Network) -> Vec<u64> {
    (0..net.node_count())
        .flat_map(|s| net.a(s).iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        .collect()
}

/// An arm frozen in place: whatever the posture, the end effector stays at one seen point.
struct Frozen(DVec3);
impl Body for Frozen {
    fn joint_count(&self) -> usize {
        5
    }
    fn end_effector(&self, _: &[f64]) -> DVec3 {
        self.0
    }
}

#[test]
fn a_world_that_does_not_move_skips_eq3_and_counts_it() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut net = network(&mut rng);
    let eyes = stereo_vision::StereoPair::paper_default();
    let ws = WorkSpace::paper_default();
    let arm = Frozen(DVec3::new(0.5, 0.0, 0.1));
    let a_before = a_bits(&net);
    let mut rec = TrialRecord::default();
    for t in 0..200 {
        net.learn(&arm, &eyes, ws.sample(&mut rng), &mut rec)
            .unwrap();
        assert!(
            rec.a_update_skipped,
            "trial {t}: |dv| = 0 must skip eq. (3)"
        );
        assert!(net.is_finite());
    }
    assert_eq!(net.stats().a_updates_skipped, 200);
    assert_eq!(net.stats().trials, 200);
    assert_eq!(
        a_bits(&net),
        a_before,
        "no A_s changed: eq. (4) has no A* to share"
    );
}

/// Eyes that lose sight: `None` for non-finite points (the trait's contract: never a non-finite
/// image), for points the cameras cannot see, and at random one look in `1 / p`.
struct Flaky {
    inner: stereo_vision::StereoPair,
    rng: RefCell<ChaCha8Rng>,
    p: u32,
}
impl Eyes for Flaky {
    fn see(&self, point: DVec3) -> Option<[f64; 4]> {
        if !point.is_finite() || self.rng.borrow_mut().random_range(0..self.p) == 0 {
            return None;
        }
        let u = self.inner.see(point)?;
        assert!(u.iter().all(|x| x.is_finite()));
        Some(u)
    }
}

/// An arm that sometimes reports garbage: NaN, infinite, huge (far away, possibly right in front
/// of a camera) or merely wrong positions, on top of the real kinematics.
struct Hostile {
    inner: kinematics::Arm,
    rng: RefCell<ChaCha8Rng>,
    calls: Cell<u64>,
}
impl Body for Hostile {
    fn joint_count(&self) -> usize {
        self.inner.joint_count()
    }
    fn end_effector(&self, theta: &[f64]) -> DVec3 {
        self.calls.set(self.calls.get() + 1);
        let real = self.inner.end_effector(theta);
        let mut rng = self.rng.borrow_mut();
        match rng.random_range(0..10) {
            0 => DVec3::new(f64::NAN, 0.0, 0.0),
            1 => DVec3::splat(f64::INFINITY),
            2 => DVec3::new(-1e300, 0.0, 1e300),
            // Far along the left camera's axis: seen, at a huge but finite distance.
            3 => {
                DVec3::new(1.6, -0.45, 0.75)
                    + (DVec3::new(0.525, 0.0, 0.1) - DVec3::new(1.6, -0.45, 0.75)) * 1e12
            }
            4 => real + DVec3::splat(rng.random_range(-1.0..1.0)),
            _ => real,
        }
    }
}

#[test]
fn a_hostile_world_skips_and_counts_and_never_poisons_the_map() {
    hostile_run(LearningParams::paper_default());
}

#[test]
fn the_old_rule_survives_the_hostile_world_too() {
    hostile_run(LearningParams::old_rule());
}

fn hostile_run(params: LearningParams) {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut net = network_with(&mut rng, params);
    let eyes = Flaky {
        inner: stereo_vision::StereoPair::paper_default(),
        rng: RefCell::new(ChaCha8Rng::seed_from_u64(3)),
        p: 5,
    };
    let arm = Hostile {
        inner: kinematics::Arm::paper_five_joint(),
        rng: RefCell::new(ChaCha8Rng::seed_from_u64(4)),
        calls: Cell::new(0),
    };
    let ws = WorkSpace::paper_default();
    let mut rec = TrialRecord::default();
    let (mut ok, mut skipped) = (0u64, [0u64; 3]);
    for t in 0..3000 {
        // A few targets no camera can see, or that are not numbers at all.
        let target = match t % 97 {
            0 => DVec3::new(f64::NAN, 0.0, 0.0),
            1 => DVec3::new(-5.0, 0.0, 0.0),
            _ => ws.sample(&mut rng),
        };
        let before = bits(&net);
        let stats_before = *net.stats();
        match net.learn(&arm, &eyes, target, &mut rec) {
            Ok(()) => ok += 1,
            Err(skip) => {
                skipped[skip as usize] += 1;
                assert_eq!(
                    bits(&net),
                    before,
                    "trial {t}: a skipped trial ({skip}) changed the map"
                );
                let st = *net.stats();
                assert_eq!(
                    st.trials,
                    stats_before.trials + 1,
                    "skipped trials still count as trials"
                );
                let counter = |s: &visuomotor::Stats| match skip {
                    Skip::TargetUnseen => s.unseen_target,
                    Skip::GrossUnseen => s.unseen_gross,
                    Skip::FineUnseen => s.unseen_fine,
                };
                assert_eq!(counter(&st), counter(&stats_before) + 1);
            }
        }
        assert!(
            net.is_finite(),
            "trial {t}: a non-finite number entered the map"
        );
    }
    let st = *net.stats();
    assert_eq!(st.trials, 3000);
    assert_eq!(
        [st.unseen_target, st.unseen_gross, st.unseen_fine],
        skipped,
        "every skip is counted under its reason"
    );
    assert_eq!(ok + skipped.iter().sum::<u64>(), 3000);
    // The hostility was real: every kind of skip happened, and so did learning.
    assert!(skipped.iter().all(|&n| n > 50), "{skipped:?}");
    assert!(ok > 300, "{ok} trials learnt");
    assert!(arm.calls.get() > 3000);
}

#[test]
fn a_map_that_sees_nothing_stays_as_it_was() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut net = network(&mut rng);
    let before = bits(&net);
    let blind = Flaky {
        inner: stereo_vision::StereoPair::paper_default(),
        rng: RefCell::new(ChaCha8Rng::seed_from_u64(6)),
        p: 1, // never sees
    };
    let mut rec = TrialRecord::default();
    let arm = kinematics::Arm::paper_five_joint();
    for _ in 0..100 {
        let target = WorkSpace::paper_default().sample(&mut rng);
        assert_eq!(
            net.learn(&arm, &blind, target, &mut rec),
            Err(Skip::TargetUnseen)
        );
    }
    assert_eq!(bits(&net), before);
    assert_eq!(net.stats().unseen_target, 100);
}
