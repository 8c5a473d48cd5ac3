use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::TrialRecord;
use crate::{Eq5Reading, LearningParams, Neighbourhood, PaperSetup, Rule};

/// [`super::Network::learn`] (the fused pass) against `learn_reference` (the plain update) over
/// whole seeded runs on the paper's setup: the same outcome, record, counters and every bit of
/// the state after every trial. `t_max` is short so that the runs reach the narrow
/// neighbourhoods (tiny and subnormal `h`) whose neurons the fused pass skips.
#[test]
fn fused_trial_is_the_reference_trial_to_the_bit() {
    let setup = PaperSetup::new();
    let mut cases = Vec::new();
    for rule in [Rule::New, Rule::Old] {
        for neighbourhood in [
            Neighbourhood::Exact,
            Neighbourhood::Truncated { cutoff: 1e-3 },
        ] {
            for share_a in [true, false] {
                cases.push((rule, Eq5Reading::Derived, neighbourhood, share_a));
            }
        }
    }
    for eq5 in [Eq5Reading::Printed, Eq5Reading::Full] {
        cases.push((Rule::New, eq5, Neighbourhood::Exact, true));
    }
    for (seed, (rule, eq5, neighbourhood, share_a)) in (1..).zip(cases) {
        let case = format!("{rule:?} {eq5:?} {neighbourhood:?} share_a {share_a}");
        let params = LearningParams {
            rule,
            eq5,
            neighbourhood,
            share_a,
            t_max: 1500.0,
            ..LearningParams::paper_default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut fused = setup.network(params, &mut rng).unwrap();
        let mut reference = fused.clone();
        let (mut rec_f, mut rec_r) = (TrialRecord::default(), TrialRecord::default());
        for t in 0..2500 {
            let x = setup.work_space.sample(&mut rng);
            let outcome = fused.learn(&setup.arm, &setup.eyes, x, &mut rec_f);
            let expected = reference.learn_reference(&setup.arm, &setup.eyes, x, &mut rec_r);
            assert_eq!(outcome, expected, "{case}, trial {t}");
            assert_eq!(rec_f, rec_r, "{case}, trial {t}");
            assert_eq!(fused.stats, reference.stats, "{case}, trial {t}");
            let differs = fused
                .numbers()
                .zip(reference.numbers())
                .position(|(a, b)| a.to_bits() != b.to_bits());
            assert_eq!(
                differs, None,
                "{case}, trial {t}: the first number that differs"
            );
        }
        assert!(fused.stats.trials == 2500 && fused.is_finite(), "{case}");
    }
}
