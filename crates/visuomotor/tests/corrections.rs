//! Reaching with iterated corrections on trained maps: the paper's reach is one of them, to the
//! bit; a reach with many corrections answers for every smaller number; the undo rule never
//! ends a reach where the eyes see it worse than an earlier step; and corrections help.

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::{
    Corrections, LearningParams, Network, PaperSetup, Reaching, Rule, Stop, TrialRecord,
};
use world::Eyes;

fn trained(rule: Rule, trials: usize, seed: u64) -> (PaperSetup, Network) {
    let setup = PaperSetup::new();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let params = LearningParams {
        rule,
        ..LearningParams::paper_default()
    };
    let mut net = setup.network(params, &mut rng).unwrap();
    let mut rec = TrialRecord::default();
    for _ in 0..trials {
        let x = setup.work_space.sample(&mut rng);
        let _ = net.learn(&setup.arm, &setup.eyes, x, &mut rec);
    }
    (setup, net)
}

fn targets(setup: &PaperSetup, count: usize) -> Vec<DVec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    (0..count)
        .map(|_| setup.work_space.sample(&mut rng))
        .collect()
}

fn observed_error(r: &Reaching, k: usize) -> f64 {
    let v = r.seen(k).expect("seen");
    r.u.iter()
        .zip(&v)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn the_papers_reach_is_one_correction_to_the_bit() {
    for rule in [Rule::New, Rule::Old] {
        let (setup, net) = trained(rule, 1500, 3);
        let (mut rec, mut out) = (TrialRecord::default(), Reaching::default());
        for x in targets(&setup, 200) {
            let plain = net.reach(&setup.arm, &setup.eyes, x, &mut rec);
            let corrected =
                net.reach_corrected(&setup.arm, &setup.eyes, x, &Corrections::PAPER, &mut out);
            match plain {
                Err(visuomotor::Skip::TargetUnseen) => assert!(corrected.is_err()),
                _ => {
                    assert_eq!(out.winner, rec.winner);
                    assert_eq!(out.posture(0), &rec.theta_gross[..]);
                    assert_eq!(out.final_posture(), &rec.theta_fine[..], "{rule:?} {x}");
                    assert_eq!(out.final_position(), rec.x_fine);
                }
            }
        }
    }
}

#[test]
fn a_reach_with_many_corrections_answers_for_fewer() {
    let (setup, net) = trained(Rule::New, 800, 4);
    let (mut many, mut few) = (Reaching::default(), Reaching::default());
    for x in targets(&setup, 200) {
        for tolerance in [None, Some(2e-4)] {
            let up_to = |max| Corrections {
                tolerance,
                ..Corrections::up_to(max)
            };
            net.reach_corrected(&setup.arm, &setup.eyes, x, &up_to(6), &mut many)
                .unwrap();
            for max in 0..=6 {
                net.reach_corrected(&setup.arm, &setup.eyes, x, &up_to(max), &mut few)
                    .unwrap();
                assert_eq!(many.kept_within(max), few.kept(), "{x} max {max}");
                assert_eq!(many.posture(few.kept()), few.final_posture());
            }
        }
    }
}

#[test]
fn the_undo_rule_never_ends_worse_than_an_earlier_step_as_seen() {
    // A poorly learnt map, where iterated corrections can diverge.
    let (setup, net) = trained(Rule::New, 150, 5);
    let mut out = Reaching::default();
    let (mut undone, mut reaches) = (0, 0);
    for x in targets(&setup, 300) {
        if net
            .reach_corrected(&setup.arm, &setup.eyes, x, &Corrections::up_to(8), &mut out)
            .is_err()
        {
            continue;
        }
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
    let (setup, net) = trained(Rule::New, 3000, 6);
    let mut out = Reaching::default();
    let mut errors = [Vec::new(), Vec::new()];
    for x in targets(&setup, 300) {
        net.reach_corrected(&setup.arm, &setup.eyes, x, &Corrections::up_to(3), &mut out)
            .unwrap();
        for (e, k) in errors.iter_mut().zip([1, 3]) {
            e.push((out.position(out.kept_within(k)) - x).length());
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
    let (setup, net) = trained(Rule::New, 2000, 7);
    let mut out = Reaching::default();
    let tolerance = 1e-3;
    let c = Corrections {
        tolerance: Some(tolerance),
        ..Corrections::up_to(10)
    };
    for x in targets(&setup, 100) {
        net.reach_corrected(&setup.arm, &setup.eyes, x, &c, &mut out)
            .unwrap();
        if out.stop == Stop::Tolerance {
            assert!(observed_error(&out, out.kept()) <= tolerance);
            for k in 0..out.kept() {
                assert!(observed_error(&out, k) > tolerance);
            }
            assert_eq!(out.steps(), out.kept() + 1);
        }
    }
}

#[test]
fn an_unseen_target_does_not_move_the_arm() {
    let (setup, net) = trained(Rule::New, 10, 8);
    let mut out = Reaching::default();
    let aside = DVec3::new(0.5, 100.0, 0.1);
    assert!(setup.eyes.see(aside).is_none());
    let r = net.reach_corrected(
        &setup.arm,
        &setup.eyes,
        aside,
        &Corrections::up_to(3),
        &mut out,
    );
    assert_eq!(r, Err(visuomotor::Skip::TargetUnseen));
}
