//! Numerical faults: a world that does not move, eyes that lose sight, an arm that reports
//! garbage, a world that fails or answers what is not an image. Skipped work is counted, a
//! skipped trial leaves the map untouched, a failed one leaves it and its counters as they were,
//! and nothing non-finite ever enters the map.

mod support;

use std::cell::{Cell, RefCell};

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use simulated_world::{Body, Eyes, WorkSpace};
use support::Recorded;
use visuomotor::{LearningParams, Network, Skip, TrialRecord};
use world::{Call, Image, Problem, Target, World};

fn network(rng: &mut ChaCha8Rng) -> Network {
    network_with(rng, LearningParams::paper_default())
}

fn network_with(rng: &mut ChaCha8Rng, params: LearningParams) -> Network {
    let eyes = stereo_vision::StereoPair::paper_default();
    let postures = kinematics::PostureSampler::default();
    let lattice = som_lattice::Lattice::new(&[4, 3, 2]).unwrap();
    let ws = WorkSpace::paper_default();
    support::network(&eyes, &ws, &postures, lattice, 5, params, rng)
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
    let mut world = Recorded::new(Frozen(DVec3::new(0.5, 0.0, 0.1)), eyes, ws);
    let a_before = a_bits(&net);
    let mut rec = TrialRecord::default();
    for t in 0..200 {
        let (outcome, _) = support::learn(&mut net, &mut world, ws.sample(&mut rng), &mut rec);
        outcome.unwrap();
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
    fn image_scale(&self) -> f64 {
        1.0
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
    let mut world = Recorded::new(arm, eyes, ws);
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
        match support::learn(&mut net, &mut world, target, &mut rec).0 {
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
    assert!(world.sim.body().calls.get() > 3000);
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
    let ws = WorkSpace::paper_default();
    let mut world = Recorded::new(kinematics::Arm::paper_five_joint(), blind, ws);
    for _ in 0..100 {
        let target = ws.sample(&mut rng);
        assert_eq!(
            support::learn(&mut net, &mut world, target, &mut rec).0,
            Err(Skip::TargetUnseen)
        );
    }
    assert_eq!(bits(&net), before);
    assert_eq!(net.stats().unseen_target, 100);
}

/// A world that fails, or answers what is not an image, on the `at`-th call of `move_to`:
/// otherwise the paper's simulated world.
struct Faulty {
    inner: Recorded<kinematics::Arm, stereo_vision::StereoPair>,
    moves: usize,
    at: usize,
    answer: Result<Image, ()>,
}

#[derive(Debug, thiserror::Error)]
#[error("the robot's controller dropped the connection")]
struct Dropped;

impl World for Faulty {
    type Error = Dropped;
    fn joint_count(&self) -> usize {
        5
    }
    fn image_scale(&self) -> f64 {
        1.0
    }
    fn target(&mut self, which: Target) -> Result<Option<Image>, Dropped> {
        Ok(self.inner.target(which).unwrap())
    }
    fn move_to(&mut self, posture: &[f64]) -> Result<Option<Image>, Dropped> {
        self.moves += 1;
        if self.moves == self.at {
            return self.answer.map(Some).map_err(|()| Dropped);
        }
        Ok(self.inner.move_to(posture).unwrap())
    }
}

/// A world that fails (or answers a non-finite image) in a trial's gross or fine move: the
/// learner says which call of which trial, and the map and its counters are as they were
/// before that trial; the next trials learn as if it had never begun.
#[test]
fn a_failing_world_is_named_and_leaves_the_map_as_it_was() {
    let ws = WorkSpace::paper_default();
    let nan = [0.1, f64::NAN, 0.0, 0.2];
    for (at, answer, call) in [
        (21, Err(()), Call::Gross),
        (22, Err(()), Call::Fine),
        (22, Ok(nan), Call::Fine),
        (21, Ok([f64::INFINITY; 4]), Call::Gross),
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut net = network(&mut rng);
        let eyes = stereo_vision::StereoPair::paper_default();
        let inner = Recorded::new(kinematics::Arm::paper_five_joint(), eyes, ws);
        let mut world = Faulty {
            inner,
            moves: 0,
            at,
            answer,
        };
        let mut rec = TrialRecord::default();
        // Ten trials of two moves each, then the failing one (the 21st or 22nd move).
        for _ in 0..10 {
            let u = world.target(Target::Training).unwrap();
            net.learn(&mut world, u, &mut rec).unwrap().unwrap();
        }
        let (before, stats) = (bits(&net), *net.stats());
        let mut clean = net.clone();
        let u = world.target(Target::Training).unwrap();
        let e = net.learn(&mut world, u, &mut rec).unwrap_err();
        assert_eq!((e.trial, e.call), (10, call), "{e}");
        match answer {
            Err(()) => {
                assert!(matches!(e.problem, Problem::Failed(_)));
                assert!(e.to_string().contains("dropped the connection"), "{e}");
                assert!(
                    e.source_error()
                        .unwrap()
                        .downcast_ref::<Dropped>()
                        .is_some()
                );
            }
            Ok(image) => assert_eq!(e.problem, Problem::NotFinite(image)),
        }
        assert_eq!(
            bits(&net),
            before,
            "{call:?}: the failed trial changed the map"
        );
        assert_eq!(
            *net.stats(),
            stats,
            "{call:?}: the failed trial was counted"
        );
        // The map goes on as if the failed trial had not begun: the same as a clean copy.
        let mut rec_clean = TrialRecord::default();
        let mut again = Recorded::new(
            kinematics::Arm::paper_five_joint(),
            stereo_vision::StereoPair::paper_default(),
            ws,
        );
        for _ in 0..20 {
            let x = ws.sample(&mut rng);
            let a = support::learn(&mut net, &mut again, x, &mut rec).0;
            let b = support::learn(&mut clean, &mut again, x, &mut rec_clean).0;
            assert_eq!((a, &rec), (b, &rec_clean));
        }
        assert_eq!(bits(&net), bits(&clean));
    }
}
