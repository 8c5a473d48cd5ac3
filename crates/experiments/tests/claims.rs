//! Every row of every suite's claims table, judged on small fixtures of per-seed values: seeds
//! that pass, seeds that fail, a tie at the threshold, infinities and NaN. What each fixture
//! must give follows from the row's direction and how its seeds are judged, so that a row
//! declared with the wrong side, a threshold that is not a number or a share outside (0, 1]
//! fails here rather than in a report.

use experiments::claims::{Claim, Direction, Judged, Row};
use experiments::suites::ALL;

const SEEDS: usize = 5;

/// A value on the passing side of the row's threshold, and one on the failing side.
fn sides(row: &Row) -> (f64, f64) {
    let t = row.threshold;
    let margin = (t.abs() / 2.0).max(1e-6);
    match row.direction {
        Direction::AtMost => (t - margin, t + margin),
        Direction::AtLeast => (t + margin, t - margin),
        Direction::Below => (t - margin, t),
    }
}

/// The row judged on `values` (a row measured once over all seeds takes the first as its one
/// value).
fn judge(row: &Row, values: &[f64]) -> Claim {
    if row.judged == Judged::Once {
        let one = values.first().copied().unwrap_or(f64::NAN);
        row.claim_once("fixture", "fixture", one, values.len())
    } else {
        row.claim("fixture", "fixture", values.to_vec())
    }
}

fn every_row() -> Vec<(&'static str, Row)> {
    ALL.iter()
        .flat_map(|s| s.claim_rows().iter().map(move |r| (s.name(), *r)))
        .collect()
}

#[test]
fn rows_are_declared_whole() {
    let rows = every_row();
    assert!(rows.len() >= 60, "{} rows", rows.len());
    let mut ids: Vec<&str> = rows.iter().map(|(_, r)| r.id).collect();
    ids.sort_unstable();
    let n = ids.len();
    ids.dedup();
    assert_eq!(ids.len(), n, "a claim id is declared twice");
    for (suite, row) in &rows {
        assert!(row.threshold.is_finite(), "{suite} {}: threshold", row.id);
        if let Judged::ShareBelow(level) = row.judged {
            assert!(
                level.is_finite() && level > 0.0,
                "{suite} {}: level",
                row.id
            );
            assert!(
                row.threshold > 0.0 && row.threshold <= 1.0,
                "{suite} {}: a share of seeds",
                row.id
            );
            assert_eq!(row.direction, Direction::AtLeast, "{}", row.id);
        }
    }
}

#[test]
fn seeds_that_pass_pass_and_seeds_that_fail_fail() {
    for (suite, row) in every_row() {
        let (pass, fail) = match row.judged {
            // A share's seeds pass below the level.
            Judged::ShareBelow(level) => (level / 2.0, level * 2.0),
            _ => sides(&row),
        };
        let c = judge(&row, &[pass; SEEDS]);
        assert!(c.pass, "{suite} {}: passing seeds {pass}: {c:?}", row.id);
        assert_eq!(c.id, row.id);
        assert_eq!(c.threshold, row.threshold, "{}", row.id);
        let c = judge(&row, &[fail; SEEDS]);
        assert!(!c.pass, "{suite} {}: failing seeds {fail}: {c:?}", row.id);
    }
}

#[test]
fn a_tie_passes_only_a_row_that_accepts_its_threshold() {
    for (suite, row) in every_row() {
        match row.judged {
            Judged::ShareBelow(level) => {
                // A seed at the level is not below it.
                assert!(!judge(&row, &[level; SEEDS]).pass, "{suite} {}", row.id);
                // Exactly the share asked for passes: k of n seeds below, k / n the threshold.
                let n = (1..=100)
                    .find(|&n| {
                        let k = (row.threshold * n as f64).round();
                        k / n as f64 == row.threshold
                    })
                    .expect("a share of at most 100 seeds");
                let k = (row.threshold * n as f64).round() as usize;
                let mut values = vec![level * 2.0; n];
                values[..k].fill(level / 2.0);
                let c = judge(&row, &values);
                assert!(c.pass, "{suite} {}: {k} of {n} below: {c:?}", row.id);
                assert_eq!(c.seeds_passing, Some(k));
                values[k - 1] = level;
                assert!(!judge(&row, &values).pass, "{suite} {}: one fewer", row.id);
            }
            _ => {
                let c = judge(&row, &[row.threshold; SEEDS]);
                let expected = row.direction != Direction::Below;
                assert_eq!(c.pass, expected, "{suite} {}: a tie", row.id);
            }
        }
    }
}

#[test]
fn infinities_pass_only_a_row_that_asks_for_more() {
    for (suite, row) in every_row() {
        let c = judge(&row, &[f64::INFINITY; SEEDS]);
        // An infinite value is below no level.
        let share = matches!(row.judged, Judged::ShareBelow(_));
        let expected = row.direction == Direction::AtLeast && !share;
        assert_eq!(c.pass, expected, "{suite} {}: +inf", row.id);
        let c = judge(&row, &[f64::NEG_INFINITY; SEEDS]);
        let expected = row.direction != Direction::AtLeast || share;
        assert_eq!(c.pass, expected, "{suite} {}: -inf", row.id);
    }
}

#[test]
fn values_that_cannot_be_measured_fail() {
    for (suite, row) in every_row() {
        let c = judge(&row, &[f64::NAN; SEEDS]);
        assert!(!c.pass, "{suite} {}: NaN", row.id);
        let c = judge(&row, &[]);
        assert!(!c.pass, "{suite} {}: no seeds", row.id);
    }
}

#[test]
fn the_median_judges_a_mixed_run_and_every_seed_rows_do_not_forgive() {
    for (suite, row) in every_row() {
        let (pass, fail) = match row.judged {
            Judged::ShareBelow(level) => (level / 2.0, level * 2.0),
            _ => sides(&row),
        };
        let mixed = [pass, fail, pass, fail, pass];
        let c = judge(&row, &mixed);
        let expected = match row.judged {
            Judged::Median => true,
            Judged::EverySeed => false,
            Judged::ShareBelow(_) => 0.6 >= row.threshold,
            // One value over all seeds: the first.
            Judged::Once => true,
        };
        assert_eq!(c.pass, expected, "{suite} {}: 3 of 5 seeds pass", row.id);
        if row.judged != Judged::Once {
            assert_eq!(c.seeds_passing, Some(3), "{suite} {}", row.id);
        }
    }
}

/// The thresholds table of `docs/method.md`, as the rows declare it.
fn thresholds_table() -> String {
    let mut s = String::from("| id | suite | passes when | seeds judged by |\n|---|---|---|---|\n");
    for (suite, row) in every_row() {
        let (passes, judged) = match row.judged {
            Judged::ShareBelow(level) => (
                format!("share of seeds below {level} >= {}", row.threshold),
                "the share".to_owned(),
            ),
            j => (
                format!("value {} {}", row.direction.symbol(), row.threshold),
                match j {
                    Judged::Median => "the median",
                    Judged::EverySeed => "the worst seed",
                    _ => "one value over all seeds",
                }
                .to_owned(),
            ),
        };
        s.push_str(&format!("| {} | {suite} | {passes} | {judged} |\n", row.id));
    }
    s
}

#[test]
fn the_method_documents_every_threshold() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/method.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let expected = thresholds_table();
    assert!(
        doc.contains(&expected),
        "docs/method.md must hold the claims' thresholds exactly as the suites declare them:\n\n{expected}"
    );
}
