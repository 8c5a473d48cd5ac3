//! A row of the claims table (method.md, "The claims"): a claim of the paper, a per-seed measure, a threshold
//! fixed before the run that tests it, and the verdict on the median over seeds. Each suite
//! declares its rows ([`Row`]: id, threshold, direction, how the seeds are judged) as data, and
//! makes its claims by measuring each row.

use serde::Serialize;

use runs::stats::Spread;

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

/// How a row's per-seed values become its verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Judged {
    /// On the median over seeds ([`Claim::new`]).
    Median,
    /// Every seed must pass; the worst seed is shown ([`Claim::every_seed`]).
    EverySeed,
    /// The share of seeds below `level`, at least the row's threshold ([`Claim::share_below`]).
    ShareBelow(f64),
    /// One value over all seeds at once ([`Claim::across_seeds`]).
    Once,
}

/// A row of a suite's claims table, declared before anything is measured: the claim's id, its
/// pass threshold, the side that passes and how seeds are judged.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// The claim's id (`C1`, `T4k3`).
    pub id: &'static str,
    /// The pass threshold (for [`Judged::ShareBelow`], the share of seeds).
    pub threshold: f64,
    /// The side of the threshold that passes.
    pub direction: Direction,
    /// How the seeds are judged.
    pub judged: Judged,
}

impl Row {
    /// A row judged on the median over seeds.
    pub const fn median(id: &'static str, threshold: f64, direction: Direction) -> Row {
        Row {
            id,
            threshold,
            direction,
            judged: Judged::Median,
        }
    }

    /// A row every seed must pass.
    pub const fn every_seed(id: &'static str, threshold: f64, direction: Direction) -> Row {
        Row {
            id,
            threshold,
            direction,
            judged: Judged::EverySeed,
        }
    }

    /// A row on the share of seeds below `level`, passing at `share` or more.
    pub const fn share_below(id: &'static str, level: f64, share: f64) -> Row {
        Row {
            id,
            threshold: share,
            direction: Direction::AtLeast,
            judged: Judged::ShareBelow(level),
        }
    }

    /// A row measured once over all seeds.
    pub const fn once(id: &'static str, threshold: f64, direction: Direction) -> Row {
        Row {
            id,
            threshold,
            direction,
            judged: Judged::Once,
        }
    }

    /// The row `id` of `rows`.
    pub fn of(rows: &[Row], id: &str) -> Result<Row, crate::Error> {
        rows.iter()
            .find(|r| r.id == id)
            .copied()
            .ok_or_else(|| crate::Error::NoRow(id.to_owned()))
    }

    /// The claim of this row on per-seed values (a [`Judged::Once`] row, whose value is measured
    /// over all seeds at once, takes the first entry as that value: see [`Row::claim_once`]).
    pub fn claim(&self, statement: &str, metric: &str, per_seed: Vec<f64>) -> Claim {
        let (id, t, d) = (self.id, self.threshold, self.direction);
        match self.judged {
            Judged::Median => Claim::new(id, statement, metric, t, d, per_seed),
            Judged::EverySeed => Claim::every_seed(id, statement, metric, t, d, per_seed),
            Judged::ShareBelow(level) => {
                Claim::share_below(id, statement, metric, level, t, per_seed)
            }
            Judged::Once => {
                let measured = per_seed.first().copied().unwrap_or(f64::NAN);
                Claim::across_seeds(id, statement, metric, t, d, measured, per_seed.len())
            }
        }
    }

    /// The claim of a [`Judged::Once`] row: one value measured over `seeds` seeds.
    pub fn claim_once(&self, statement: &str, metric: &str, measured: f64, seeds: usize) -> Claim {
        Claim::across_seeds(
            self.id,
            statement,
            metric,
            self.threshold,
            self.direction,
            measured,
            seeds,
        )
    }
}

/// The claim of the row `id` of `rows` on per-seed values ([`Row::claim`]).
pub fn claim(
    rows: &[Row],
    id: &str,
    statement: &str,
    metric: &str,
    per_seed: Vec<f64>,
) -> Result<Claim, crate::Error> {
    Ok(Row::of(rows, id)?.claim(statement, metric, per_seed))
}

/// The claim of the row `id` of `rows` on one value over `seeds` seeds ([`Row::claim_once`]).
pub fn claim_once(
    rows: &[Row],
    id: &str,
    statement: &str,
    metric: &str,
    measured: f64,
    seeds: usize,
) -> Result<Claim, crate::Error> {
    Ok(Row::of(rows, id)?.claim_once(statement, metric, measured, seeds))
}

/// The order of claim ids in the claims table: letters, then the number, then the rest (`C2`
/// before `C10a`).
pub(crate) fn table_order(id: &str) -> (String, u32, String) {
    let letters: String = id.chars().take_while(|c| !c.is_ascii_digit()).collect();
    let digits: String = id
        .chars()
        .skip(letters.len())
        .take_while(char::is_ascii_digit)
        .collect();
    (letters, digits.parse().unwrap_or(u32::MAX), id.to_owned())
}

/// Whether a suite that brings its own recipes made, for each recipe, claims of its rows in
/// their order, and every row for one recipe at least.
pub fn check_rows_covered(
    suite: &'static str,
    rows: &[Row],
    made: &[&[Claim]],
) -> Result<(), crate::Error> {
    let in_order = |claims: &[Claim]| {
        let mut ids = rows.iter().map(|r| r.id);
        claims.iter().all(|c| ids.any(|id| id == c.id))
    };
    let covered = rows
        .iter()
        .all(|r| made.iter().any(|m| m.iter().any(|c| c.id == r.id)));
    if made.iter().all(|m| in_order(m)) && covered {
        return Ok(());
    }
    Err(crate::Error::ClaimRows {
        suite,
        made: made
            .iter()
            .flat_map(|m| m.iter().map(|c| c.id.clone()))
            .collect(),
        rows: rows.iter().map(|r| r.id).collect(),
    })
}

/// Whether a suite made exactly the claims of its rows, in their order.
pub fn check_rows(suite: &'static str, rows: &[Row], made: &[Claim]) -> Result<(), crate::Error> {
    if made
        .iter()
        .map(|c| c.id.as_str())
        .eq(rows.iter().map(|r| r.id))
    {
        Ok(())
    } else {
        Err(crate::Error::ClaimRows {
            suite,
            made: made.iter().map(|c| c.id.clone()).collect(),
            rows: rows.iter().map(|r| r.id).collect(),
        })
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
    /// What the measured value means in words where the number alone does not say it (a ratio
    /// of 0 or infinity, a value that cannot be measured).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reading: Option<String>,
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
        let spread = Spread::of(&per_seed);
        let all = Self::across_seeds(
            id,
            statement,
            metric,
            threshold,
            direction,
            spread.median,
            per_seed.len(),
        );
        Self {
            mean: spread.mean,
            p10: spread.p10,
            p90: spread.p90,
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

    /// A claim on the share of seeds whose value is below `level` (e.g. "49 of 50 seeds below
    /// 1%"): `measured` is that share, judged against `share`; `per_seed` are the values.
    pub fn share_below(
        id: &str,
        statement: &str,
        metric: &str,
        level: f64,
        share: f64,
        per_seed: Vec<f64>,
    ) -> Self {
        let below = per_seed.iter().filter(|&&x| x < level).count();
        let measured = if per_seed.is_empty() {
            f64::NAN
        } else {
            below as f64 / per_seed.len() as f64
        };
        Self {
            seeds_passing: Some(below),
            per_seed,
            ..Self::across_seeds(
                id,
                statement,
                metric,
                share,
                Direction::AtLeast,
                measured,
                0,
            )
        }
        .with_seed_count()
    }

    /// A claim every seed must meet: `measured` is the worst seed's value, and the verdict
    /// passes only if every seed passes (NaN fails).
    pub fn every_seed(
        id: &str,
        statement: &str,
        metric: &str,
        threshold: f64,
        direction: Direction,
        per_seed: Vec<f64>,
    ) -> Self {
        let mut claim = Self::new(id, statement, metric, threshold, direction, per_seed);
        let worst = |a: f64, b: f64| match direction {
            _ if a.is_nan() || b.is_nan() => f64::NAN,
            Direction::AtLeast => a.min(b),
            Direction::AtMost | Direction::Below => a.max(b),
        };
        claim.measured = claim
            .per_seed
            .iter()
            .copied()
            .reduce(worst)
            .unwrap_or(f64::NAN);
        claim.pass =
            claim.seeds_passing == Some(claim.per_seed.len()) && !claim.per_seed.is_empty();
        claim
    }

    fn with_seed_count(mut self) -> Self {
        self.seeds = self.per_seed.len();
        self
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
            reading: None,
        }
    }

    /// The claim with its measured value read in words when it is 0 (`zero`), infinite
    /// (`infinite`) or not a number (`nan`): a ratio of trial counts is 0 when only its
    /// numerator reached the level and infinite when only its denominator did.
    pub fn read_as(mut self, zero: &str, infinite: &str, nan: &str) -> Self {
        let m = self.measured;
        self.reading = if m == 0.0 {
            Some(zero.into())
        } else if m.is_infinite() {
            Some(infinite.into())
        } else if m.is_nan() {
            Some(nan.into())
        } else {
            None
        };
        self
    }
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
    fn shares_and_every_seed() {
        let c = Claim::share_below("X", "", "", 1.0, 0.75, vec![0.5, 0.9, 5.0, 0.1]);
        assert_eq!((c.measured, c.seeds_passing, c.seeds), (0.75, Some(3), 4));
        assert!(c.pass);
        let c = Claim::share_below("X", "", "", 1.0, 0.8, vec![0.5, 0.9, 5.0, 0.1]);
        assert!(!c.pass);
        assert!(!Claim::share_below("X", "", "", 1.0, 0.5, vec![]).pass);
        let c = Claim::every_seed("X", "", "", 1.5, Direction::AtMost, vec![1.0, 1.4, 0.9]);
        assert!(c.pass);
        assert_eq!(c.measured, 1.4, "the worst seed");
        let c = Claim::every_seed("X", "", "", 1.5, Direction::AtMost, vec![1.0, 1.6, 0.9]);
        assert!(!c.pass && c.measured == 1.6);
        let c = Claim::every_seed("X", "", "", 1.5, Direction::AtMost, vec![1.0, f64::NAN]);
        assert!(!c.pass && c.measured.is_nan());
        let c = Claim::every_seed("X", "", "", 2.0, Direction::AtLeast, vec![3.0, 2.5]);
        assert!(c.pass && c.measured == 2.5);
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
}
