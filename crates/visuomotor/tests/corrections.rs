//! ReachTrace with iterated corrections on trained maps: the paper's reach is one of them, to the
//! bit; a reach with many corrections answers for every smaller number; the undo rule never
//! ends a reach where the eyes see it worse than an earlier step; and corrections help.

mod support;

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::{PaperWorld, WorkSpace};
use support::Recorded;
use visuomotor::{
    Corrections, LearningParams, Network, PaperMap, ReachTrace, Rule, Stop, TrialRecord,
};

type Paper = Recorded<kinematics::Arm, stereo_vision::StereoPair>;

fn trained(rule: Rule, trials: usize, seed: u64) -> (Paper, Network) {
    let PaperWorld {
        arm,
        eyes,
        work_space: ws,
    } = PaperWorld::new();
    let map = PaperMap::new();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let params = LearningParams {
        rule,
        ..LearningParams::paper_default()
    };
    let mut net = support::network(&eyes, &ws, &map.postures, map.lattice, 5, params, &mut rng);
    let mut world = Recorded::new(arm, eyes, ws);
    let mut rec = TrialRecord::default();
    for _ in 0..trials {
        let x = ws.sample(&mut rng);
        let _ = support::learn(&mut net, &mut world, x, &mut rec);
    }
    (world, net)
}

fn targets(count: usize) -> Vec<DVec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let ws = WorkSpace::paper_default();
    (0..count).map(|_| ws.sample(&mut rng)).collect()
}

/// A reach in `world` for the target at `x` (the paper's work space is in view).
fn reach(net: &Network, world: &mut Paper, x: DVec3, c: &Corrections, out: &mut ReachTrace) {
    support::reach(net, world, x, c, out)
        .expect("the target is seen")
        .unwrap();
}

fn observed_error(r: &ReachTrace, k: usize) -> f64 {
    let v = r.seen(k).expect("seen");
    r.u.iter()
        .zip(&v)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt()
}

/// The paper's reach (one correction, kept whatever it gives) makes the moves of a learning
/// trial without remedies, to the bit: the same winner, gross and fine postures.
#[test]
fn the_papers_reach_is_a_trials_moves_to_the_bit() {
    for rule in [Rule::New, Rule::Old] {
        let (mut world, net) = trained(rule, 1500, 3);
        let (mut rec, mut out) = (TrialRecord::default(), ReachTrace::default());
        for x in targets(200) {
            reach(&net, &mut world, x, &Corrections::PAPER, &mut out);
            let reached = world.positions[out.kept()];
            let mut learner = net.clone();
            let _ = support::learn(&mut learner, &mut world, x, &mut rec);
            assert_eq!(out.winner, Some(rec.winner));
            assert_eq!(out.posture(0), &rec.theta_gross[..]);
            assert_eq!(out.final_posture(), &rec.theta_fine[..], "{rule:?} {x}");
            assert_eq!(reached, world.positions[1.min(world.positions.len() - 1)]);
        }
    }
}

#[test]
fn a_reach_with_many_corrections_answers_for_fewer() {
    let (mut world, net) = trained(Rule::New, 800, 4);
    let (mut many, mut few) = (ReachTrace::default(), ReachTrace::default());
    for x in targets(200) {
        for tolerance in [None, Some(2e-4)] {
            let up_to = |max| Corrections {
                tolerance,
                ..Corrections::up_to(max)
            };
            reach(&net, &mut world, x, &up_to(6), &mut many);
            for max in 0..=6 {
                reach(&net, &mut world, x, &up_to(max), &mut few);
                assert_eq!(many.kept_within(max), few.kept(), "{x} max {max}");
                assert_eq!(many.posture(few.kept()), few.final_posture());
            }
        }
    }
}

#[test]
fn the_undo_rule_never_ends_worse_than_an_earlier_step_as_seen() {
    // A poorly learnt map, where iterated corrections can diverge.
    let (mut world, net) = trained(Rule::New, 150, 5);
    let mut out = ReachTrace::default();
    let (mut undone, mut reaches) = (0, 0);
    for x in targets(300) {
        reach(&net, &mut world, x, &Corrections::up_to(8), &mut out);
        reaches += 1;
        if out.seen(0).is_none() {
            assert_eq!((out.kept(), out.stop), (0, Stop::Unseen));
            continue;
        }
        let kept = observed_error(&out, out.kept());
        for k in 0..=out.kept() {
            assert!(kept <= observed_error(&out, k), "{x}: step {k}");
        }
        // Each kept step saw the target closer than the one before it.
        for k in 1..=out.kept() {
            assert!(observed_error(&out, k) < observed_error(&out, k - 1));
        }
        if matches!(out.stop, Stop::NoProgress | Stop::Unseen) {
            undone += 1;
            assert_eq!(out.steps(), out.kept() + 2, "the undone step was executed");
        }
    }
    assert!(reaches > 250);
    // The check above is not empty: on this map some corrections are undone.
    assert!(undone > 0);
}

#[test]
fn three_corrections_beat_one_on_a_trained_map() {
    let (mut world, net) = trained(Rule::New, 3000, 6);
    let mut out = ReachTrace::default();
    let mut errors = [Vec::new(), Vec::new()];
    for x in targets(300) {
        reach(&net, &mut world, x, &Corrections::up_to(3), &mut out);
        for (e, k) in errors.iter_mut().zip([1, 3]) {
            e.push((world.positions[out.kept_within(k)] - x).length());
        }
    }
    for e in &mut errors {
        e.sort_by(f64::total_cmp);
    }
    let (one, three) = (errors[0][150], errors[1][150]);
    assert!(
        three < 0.3 * one,
        "median {one} m after one, {three} m after three"
    );
}

#[test]
fn a_tolerance_stops_as_soon_as_the_eyes_see_the_target_reached() {
    let (mut world, net) = trained(Rule::New, 2000, 7);
    let mut out = ReachTrace::default();
    let tolerance = 1e-3;
    let c = Corrections {
        tolerance: Some(tolerance),
        ..Corrections::up_to(10)
    };
    for x in targets(100) {
        reach(&net, &mut world, x, &c, &mut out);
        if out.stop == Stop::Tolerance {
            assert!(observed_error(&out, out.kept()) <= tolerance);
            for k in 0..out.kept() {
                assert!(observed_error(&out, k) > tolerance);
            }
            assert_eq!(out.steps(), out.kept() + 1);
        }
    }
}
