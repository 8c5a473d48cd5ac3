//! Seeded end-to-end runs on the paper's setup (5-joint arm, two cameras, 7 x 12 x 4 lattice).

mod support;

use rand::SeedableRng;
use simulated_world::PaperWorld;
use visuomotor::{LearningParams, PaperMap, TrialRecord};

/// The per-trial errors (fraction of D) of `trials` trials, seed `seed`.
fn run(params: LearningParams, seed: u64, trials: usize) -> Vec<f64> {
    let PaperWorld {
        arm,
        eyes,
        work_space: ws,
    } = PaperWorld::new();
    let map = PaperMap::new();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut net = support::network(&eyes, &ws, &map.postures, map.lattice, 5, params, &mut rng);
    let mut world = support::Recorded::new(arm, eyes, ws);
    let mut rec = TrialRecord::default();
    let d = ws.linear_dimension();
    (0..trials)
        .map(|_| {
            let x = ws.sample(&mut rng);
            support::learn(&mut net, &mut world, x, &mut rec).1 / d
        })
        .collect()
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// The first and the last 100-trial mean error of 3000 trials, for seeds 1..=5.
fn start_and_end(params: &LearningParams) -> (Vec<f64>, Vec<f64>) {
    (1..=5)
        .map(|seed| {
            let e = run(params.clone(), seed, 3000);
            (mean(&e[..100]), mean(&e[2900..]))
        })
        .unzip()
}

#[test]
fn new_rule_lowers_the_error_tenfold_in_3000_trials() {
    let (start, end) = start_and_end(&LearningParams::paper_default());
    let ratios: Vec<f64> = start.iter().zip(&end).map(|(s, e)| s / e).collect();
    // Judged on the median of 5 seeds, as the claims are: single seeds can fail (see report.md).
    assert!(
        median(ratios.clone()) >= 10.0,
        "start/end ratios {ratios:?}"
    );
}

#[test]
fn old_rule_learns_more_slowly() {
    // Same seeds, same initial maps and targets for both rules.
    let curves = |p: &LearningParams| -> Vec<Vec<f64>> {
        (1..=5).map(|s| run(p.clone(), s, 3000)).collect()
    };
    let (new, old) = (
        curves(&LearningParams::paper_default()),
        curves(&LearningParams::old_rule()),
    );
    let whole = |c: &[Vec<f64>]| median(c.iter().map(|e| mean(e)).collect());
    let old_ratio = median(
        old.iter()
            .map(|e| mean(&e[..100]) / mean(&e[2900..]))
            .collect(),
    );
    // The old rule learns (its error falls severalfold) ...
    assert!(old_ratio > 3.0, "old rule start/end {old_ratio}");
    // ... but over the first 3000 trials its mean error is far above the new rule's, whose
    // fine move corrects with what the cameras saw (v_i) from the first trial on.
    let (n, o) = (whole(&new), whole(&old));
    assert!(o > 2.0 * n, "mean error over 3000 trials: old {o}, new {n}");
}
