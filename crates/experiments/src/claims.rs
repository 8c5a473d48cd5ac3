//! The claims table (spec §5): each claim of the paper, a per-seed measure, a threshold fixed
//! before the run (issue "experiments"), and the verdict on the median over seeds.

use serde::Serialize;

use crate::run::{error_at, mean_over};
use crate::stats::{mean, median, quantile};
use crate::suites::{SeedResult, VariantResult};

/// Which side of the threshold passes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Direction {
    /// `measured <= threshold` passes.
    #[serde(rename = "<=")]
    AtMost,
    /// `measured >= threshold` passes.
    #[serde(rename = ">=")]
    AtLeast,
    /// `measured < threshold` passes ("fewer", "faster": a tie fails).
    #[serde(rename = "<")]
    Below,
}

impl Direction {
    /// Whether `x` passes against `threshold`.
    pub fn passes(self, x: f64, threshold: f64) -> bool {
        match self {
            Direction::AtMost => x <= threshold,
            Direction::AtLeast => x >= threshold,
            Direction::Below => x < threshold,
        }
    }
    /// `<=` or `>=`.
    pub fn symbol(self) -> &'static str {
        match self {
            Direction::AtMost => "<=",
            Direction::AtLeast => ">=",
            Direction::Below => "<",
        }
    }
}

/// One row of the claims table.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    /// `C1` .. `C11` (a letter suffix where one claim has two measures).
    pub id: String,
    /// What the paper says.
    pub statement: String,
    /// How it is measured here.
    pub metric: String,
    /// The pass threshold.
    pub threshold: f64,
    /// The side of the threshold that passes.
    pub direction: Direction,
    /// The median over seeds of the per-seed measure (the verdict is judged on it).
    #[serde(serialize_with = "number_or_word")]
    pub measured: f64,
    /// The mean over seeds.
    #[serde(serialize_with = "number_or_word")]
    pub mean: f64,
    /// The 10% quantile over seeds.
    #[serde(serialize_with = "number_or_word")]
    pub p10: f64,
    /// The 90% quantile over seeds.
    #[serde(serialize_with = "number_or_word")]
    pub p90: f64,
    /// The number of seeds.
    pub seeds: usize,
    /// The number of seeds whose own measure passes (none for a measure over all seeds at once,
    /// such as a spread).
    pub seeds_passing: Option<usize>,
    /// The verdict: the median passes.
    pub pass: bool,
    /// The per-seed values, in seed order (in JSON an infinity is `"inf"`, NaN `null`).
    #[serde(serialize_with = "numbers_or_words")]
    pub per_seed: Vec<f64>,
}

/// JSON has no infinities: a finite value is a number, an infinite one the string `"inf"` or
/// `"-inf"` (a ratio over 0, a level never reached), NaN (not measurable) `null`.
fn number_or_word<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_none()
    } else {
        s.serialize_str(if *x > 0.0 { "inf" } else { "-inf" })
    }
}

fn numbers_or_words<S: serde::Serializer>(xs: &[f64], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    struct One(f64);
    impl Serialize for One {
        fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            number_or_word(&self.0, s)
        }
    }
    let mut seq = s.serialize_seq(Some(xs.len()))?;
    for &x in xs {
        seq.serialize_element(&One(x))?;
    }
    seq.end()
}

impl Claim {
    /// A claim from per-seed values; NaN per-seed values (not measurable) fail.
    pub fn new(
        id: &str,
        statement: &str,
        metric: &str,
        threshold: f64,
        direction: Direction,
        per_seed: Vec<f64>,
    ) -> Self {
        let all = Self::across_seeds(
            id,
            statement,
            metric,
            threshold,
            direction,
            median(&per_seed),
            per_seed.len(),
        );
        Self {
            mean: mean(&per_seed),
            p10: quantile(&per_seed, 0.1),
            p90: quantile(&per_seed, 0.9),
            seeds_passing: Some(
                per_seed
                    .iter()
                    .filter(|&&x| direction.passes(x, threshold))
                    .count(),
            ),
            per_seed,
            ..all
        }
    }

    /// A claim measured once over all `seeds` (e.g. a ratio of spreads): no per-seed values, no
    /// mean or band; NaN (not measurable) fails.
    pub fn across_seeds(
        id: &str,
        statement: &str,
        metric: &str,
        threshold: f64,
        direction: Direction,
        measured: f64,
        seeds: usize,
    ) -> Self {
        Self {
            id: id.into(),
            statement: statement.into(),
            metric: metric.into(),
            threshold,
            direction,
            measured,
            mean: f64::NAN,
            p10: f64::NAN,
            p90: f64::NAN,
            seeds,
            seeds_passing: None,
            pass: direction.passes(measured, threshold),
            per_seed: Vec::new(),
        }
    }
}

/// The tool-pickup measures of one seed (spec §5, C4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pickup {
    /// Mean error over trials 6500 .. 6999 (the 500 trials before the pickup).
    pub baseline: f64,
    /// Mean error over the first 20 trials with the tool.
    pub jump: f64,
    /// The largest 20-trial mean over the first 500 trials with the tool.
    pub peak: f64,
    /// Trials from the pickup until the 100-trial mean starting there is within 1.2 x baseline
    /// (infinite if it never is).
    pub recovery: f64,
}

/// C4's measures for a run whose tool is picked up at `at`.
pub fn pickup(errors: &[f64], at: usize) -> Pickup {
    let baseline = mean_over(errors, at.saturating_sub(500), at);
    let jump = mean_over(errors, at, at + 20);
    let peak = (at..at + 481)
        .map(|k| mean_over(errors, k, k + 20))
        .filter(|x| x.is_finite())
        .fold(f64::NAN, f64::max);
    let recovery = (at..errors.len().saturating_sub(99))
        .find(|&k| mean_over(errors, k, k + 100) <= 1.2 * baseline)
        .map_or(f64::INFINITY, |k| (k - at) as f64);
    Pickup {
        baseline,
        jump,
        peak,
        recovery,
    }
}

fn per_seed(v: &VariantResult, f: impl Fn(&SeedResult) -> f64) -> Vec<f64> {
    v.seeds.iter().map(f).collect()
}

fn paired(
    a: &VariantResult,
    b: &VariantResult,
    f: impl Fn(&SeedResult, &SeedResult) -> f64,
) -> Vec<f64> {
    a.seeds.iter().zip(&b.seeds).map(|(x, y)| f(x, y)).collect()
}

/// The redundancy suite's claims: C1, C2, C3, C6, C7, C11, from its variants `new-5dof` (with
/// posture paths) and `new-3dof`.
pub fn redundancy(new5: &VariantResult, new3: &VariantResult) -> Vec<Claim> {
    let e = |t: usize| move |s: &SeedResult| error_at(&s.errors, t);
    let path = |s: &SeedResult| {
        s.paths
            .as_ref()
            .expect("new-5dof measures posture paths")
            .clone()
    };
    vec![
        Claim::new(
            "C1",
            "about 5% error after 200 trials",
            "error at t=200 (mean of trials 150..249, fraction of D), new rule, 5 joints",
            0.065,
            Direction::AtMost,
            per_seed(new5, e(200)),
        ),
        Claim::new(
            "C2",
            "about 0.3% error after 6000 trials",
            "error at t=6000 (mean of trials 5950..6049, fraction of D), new rule, 5 joints",
            0.0039,
            Direction::AtMost,
            per_seed(new5, e(6000)),
        ),
        Claim::new(
            "C3",
            "the error decays to below 1% of its initial value",
            "error at t=6000 / error at t=50, new rule, 5 joints",
            0.01,
            Direction::AtMost,
            per_seed(new5, |s| {
                error_at(&s.errors, 6000) / error_at(&s.errors, 50)
            }),
        ),
        Claim::new(
            "C6a",
            "smooth postures along a diagonal after learning (Fig. 3)",
            "posture path J = sum |theta_k+1 - theta_k| over 50 diagonal targets: trained / initial",
            0.3,
            Direction::AtMost,
            per_seed(new5, |s| {
                let p = path(s);
                p.trained.total_variation() / p.initial.total_variation()
            }),
        ),
        Claim::new(
            "C6b",
            "smooth postures along a diagonal after learning (Fig. 3): no jumps",
            "trained posture path: largest step / mean step",
            4.0,
            Direction::AtMost,
            per_seed(new5, |s| {
                let p = path(s);
                p.trained.largest_step() / p.trained.mean_step()
            }),
        ),
        Claim::new(
            "C7",
            "the map minimises joint-angle variation over the work space",
            "lattice smoothness (mean |theta_r - theta_r'| over lattice neighbours): end / start",
            0.5,
            Direction::AtMost,
            per_seed(new5, |s| s.smoothness_end / s.smoothness_start),
        ),
        Claim::new(
            "C11",
            "redundancy does not hurt learning",
            "error at t=6000, new rule: 5 joints / 3 joints (paired by seed)",
            2.0,
            Direction::AtMost,
            paired(new5, new3, |a, b| {
                error_at(&a.errors, 6000) / error_at(&b.errors, 6000)
            }),
        ),
    ]
}

/// The tool-pickup suite's claims: C4 (jump, recovery) and C5, from the new and the old rule.
pub fn tool_pickup(new: &VariantResult, old: &VariantResult, at: usize) -> Vec<Claim> {
    let p = |s: &SeedResult| pickup(&s.errors, at);
    vec![
        Claim::new(
            "C4a",
            "tool pickup at trial 7000 (+5% of the arm's length): only a small increase in error",
            "mean error over trials 7000..7019 / mean over 6500..6999, new rule",
            3.0,
            Direction::AtMost,
            per_seed(new, |s| {
                let q = p(s);
                q.jump / q.baseline
            }),
        ),
        Claim::new(
            "C4b",
            "tool pickup: the error rapidly returns to its baseline",
            "trials from 7000 until the 100-trial mean starting there is <= 1.2 x baseline, new rule",
            1000.0,
            Direction::AtMost,
            per_seed(new, |s| p(s).recovery),
        ),
        Claim::new(
            "C5",
            "the new rule compensates the pickup, the old one cannot",
            "(jump - baseline) of the old rule / (jump - baseline) of the new rule (paired by seed)",
            2.0,
            Direction::AtLeast,
            paired(old, new, |o, n| {
                let (po, pn) = (p(o), p(n));
                let (jo, jn) = (po.jump - po.baseline, pn.jump - pn.baseline);
                if jn <= 0.0 {
                    if jo > 0.0 { f64::INFINITY } else { f64::NAN }
                } else {
                    jo / jn
                }
            }),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claim_verdict_is_on_the_median() {
        let c = Claim::new("X", "", "", 1.0, Direction::AtMost, vec![0.5, 0.9, 5.0]);
        assert!(c.pass);
        assert_eq!(c.seeds_passing, Some(2));
        let c = Claim::new("X", "", "", 1.0, Direction::AtMost, vec![0.5, 2.0, 5.0]);
        assert!(!c.pass);
        let c = Claim::new(
            "X",
            "",
            "",
            2.0,
            Direction::AtLeast,
            vec![f64::INFINITY, 3.0, 1.0],
        );
        assert!(c.pass);
        let c = Claim::new(
            "X",
            "",
            "",
            2.0,
            Direction::AtLeast,
            vec![f64::NAN, f64::NAN],
        );
        assert!(!c.pass, "an unmeasurable claim fails");
        let c = Claim::across_seeds("X", "", "", 1.0, Direction::AtMost, f64::NAN, 10);
        assert!(!c.pass && c.seeds_passing.is_none());
        assert!(Claim::across_seeds("X", "", "", 1.0, Direction::AtMost, 0.5, 10).pass);
    }

    #[test]
    fn json_keeps_infinities_apart_from_nan() {
        let c = Claim::new(
            "X",
            "",
            "",
            1.0,
            Direction::Below,
            vec![0.5, f64::INFINITY, f64::NAN, f64::NEG_INFINITY],
        );
        let v = serde_json::to_value(&c).unwrap();
        assert_eq!(v["per_seed"], serde_json::json!([0.5, "inf", null, "-inf"]));
        assert_eq!(v["direction"], "<");
        assert_eq!(v["mean"], serde_json::Value::Null, "inf + -inf is NaN");
    }

    #[test]
    fn pickup_by_hand() {
        // baseline 1.0 before 1000, a jump to 4.0 for 20 trials, 2.0 for 80 more, then 1.0.
        let mut e = vec![1.0; 3000];
        e[1000..1020].fill(4.0);
        e[1020..1100].fill(2.0);
        let q = pickup(&e, 1000);
        assert_eq!(q.baseline, 1.0);
        assert_eq!(q.jump, 4.0);
        assert_eq!(q.peak, 4.0);
        // The 100-trial mean from k has (1100 - k) elevated... first k with mean <= 1.2.
        let k = (1000..2900)
            .find(|&k| mean_over(&e, k, k + 100) <= 1.2)
            .unwrap();
        assert_eq!(q.recovery, (k - 1000) as f64);
        assert!(q.recovery > 0.0 && q.recovery < 100.0);
        let never = pickup(&[vec![1.0; 1000], vec![9.0; 1000]].concat(), 1000);
        assert!(never.recovery.is_infinite());
    }
}
