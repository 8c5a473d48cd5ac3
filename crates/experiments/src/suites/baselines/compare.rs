//! The comparison at equal footing: every learner's test curves in arm movements, and what the
//! table, Fig. 8 and `baselines.csv` read from them.

use std::fmt::Write;
use std::path::Path;

use crate::format::{band_of, corrections, num, pct_sig as pct, trials as count};
use figures::{Band, CurvePanel};
use runs::files::write_atomic;
use runs::stats::Spread;
use runs::test_protocol::{CORRECTIONS, TARGETS, TestCurve};

use super::babbling::{GbResults, GbSeed};
use super::{GB_CONFIG, GbRuns, LEARNERS, MOVEMENTS_PER_TRIAL, NEW_TOOL, home_for, som_movements};
use crate::Error;
use crate::catalogue::{NEW_5DOF, RECOVERED};
use crate::study::{Results, VariantId, VariantResult};
use crate::suites::Figure;

/// The corrections the table compares the learners at.
pub(crate) const AT_K: [usize; 3] = [0, 1, CORRECTIONS];
/// The levels of "movements to": 5% and 1% of D.
pub(crate) const LEVELS: [f64; 2] = [0.05, 0.01];

/// One learner on one body: its seeds' test curves, in movements.
#[derive(Clone, Debug)]
pub(crate) struct Comparison {
    /// The body (`new-5dof`, `new-7dof`).
    pub body: VariantId,
    /// One of [`LEARNERS`].
    pub learner: &'static str,
    /// The work space's linear dimension `D`, metres.
    pub d: f64,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Per seed, the test curve; a checkpoint's `trial` is the movements trained.
    pub curves: Vec<TestCurve>,
    /// Per seed, the test curve from the pickup on (5-joint arm); the first checkpoint is the
    /// baseline at the pickup.
    pub pickups: Option<Vec<TestCurve>>,
    /// Per seed, the posture path's `J` after training (one correction).
    pub path_j: Vec<f64>,
}

impl Comparison {
    /// Per seed, the first checkpoint (movements) at which the median test error after `k`
    /// corrections is at most `level` of `D` (infinite if none).
    pub fn to(&self, k: usize, level: f64) -> Vec<f64> {
        (self.curves.iter())
            .map(|c| {
                c.first_at_most(k, level * self.d)
                    .map_or(f64::INFINITY, |m| m as f64)
            })
            .collect()
    }

    /// Per seed, the median test error after `k` corrections at the end, a fraction of `D`.
    pub fn final_error(&self, k: usize) -> Vec<f64> {
        (self.curves.iter())
            .map(|c| c.last().map_or(f64::NAN, |c| c.at(k).median_m / self.d))
            .collect()
    }

    /// Per seed, the pickup's jump after `k` corrections: the test error at the first checkpoint
    /// with the tool over the baseline at the pickup.
    pub fn jump(&self, k: usize) -> Option<Vec<f64>> {
        let pickups = self.pickups.as_ref()?;
        Some(
            pickups
                .iter()
                .map(|c| match &c.checkpoints[..] {
                    [base, first, ..] => first.at(k).median_m / base.at(k).median_m,
                    _ => f64::NAN,
                })
                .collect(),
        )
    }

    /// Per seed, movements from the pickup until the test error after `k` corrections is back
    /// within `RECOVERED` (1.2) times the baseline (infinite if never).
    pub fn recovery(&self, k: usize) -> Option<Vec<f64>> {
        let pickups = self.pickups.as_ref()?;
        Some(
            pickups
                .iter()
                .map(|c| {
                    let (base, rest) = c.checkpoints.split_first()?;
                    let limit = RECOVERED * base.at(k).median_m;
                    rest.iter()
                        .find(|p| p.at(k).median_m <= limit)
                        .map(|p| (p.trial - base.trial) as f64)
                })
                .map(|r| r.unwrap_or(f64::INFINITY))
                .collect(),
        )
    }

    /// The band of the median test error after `k` corrections over seeds, at each checkpoint.
    fn band(&self, curves: &[TestCurve], k: usize) -> Band {
        let at: Vec<u64> = curves
            .first()
            .map(|c| c.checkpoints.iter().map(|p| p.trial).collect())
            .unwrap_or_default();
        let spreads: Vec<Spread> = at
            .iter()
            .map(|&m| {
                let e: Vec<f64> = curves
                    .iter()
                    .map(|c| c.at(m).map_or(f64::NAN, |p| p.at(k).median_m / self.d))
                    .collect();
                Spread::of(&e)
            })
            .collect();
        Band {
            label: self.learner.into(),
            trials: at.iter().map(|&m| m as f64).collect(),
            median: spreads.iter().map(|s| s.median).collect(),
            p10: spreads.iter().map(|s| s.p10).collect(),
            p90: spreads.iter().map(|s| s.p90).collect(),
        }
    }
}

/// A SOM variant's test curve of one seed in movements.
fn in_movements(r: &VariantResult, curve: &TestCurve, from: u64) -> TestCurve {
    let mut c = curve.clone();
    c.checkpoints.retain(|p| p.trial >= from);
    for p in &mut c.checkpoints {
        p.trial = som_movements(&r.variant.params, p.trial);
    }
    c
}

fn som_row(
    learner: &'static str,
    body: &VariantResult,
    tool: Option<&VariantResult>,
) -> Comparison {
    let test = |s: &crate::study::SeedResult| s.test.clone().expect("the suite tests its variants");
    let curves = body
        .seeds
        .iter()
        .map(|s| in_movements(body, &test(s), 0))
        .collect();
    let pickups = tool.map(|t| {
        let at = t.variant.setup.config.tool.expect("a tool run").at_trial;
        t.seeds
            .iter()
            .map(|s| in_movements(t, &test(s), at))
            .collect()
    });
    Comparison {
        body: body.variant.id.clone(),
        learner,
        d: body.variant.setup.config.work_space.linear_dimension(),
        seeds: body.seeds.iter().map(|s| s.seed).collect(),
        curves,
        pickups,
        path_j: body.per_seed(|s| {
            s.paths
                .as_ref()
                .map_or(f64::NAN, |p| p.trained.total_variation())
        }),
    }
}

fn gb_row(gb: &GbRuns, body: &VariantId, seeds: &[GbSeed]) -> Comparison {
    let d = gb
        .bodies
        .iter()
        .find(|(id, _)| id == body)
        .map_or(f64::NAN, |(_, s)| s.config.work_space.linear_dimension());
    let pickups: Option<Vec<TestCurve>> = seeds.iter().map(|s| s.pickup.clone()).collect();
    Comparison {
        body: body.clone(),
        learner: LEARNERS[2],
        d,
        seeds: seeds.iter().map(|s| s.seed).collect(),
        curves: seeds.iter().map(|s| s.curve.clone()).collect(),
        pickups: pickups.filter(|p| !p.is_empty()),
        path_j: seeds.iter().map(|s| s.path_j).collect(),
    }
}

/// The suite's rows: per body, the three learners.
pub(crate) fn rows(
    gb: &GbRuns,
    gb_results: &GbResults,
    paper: &Results,
    robust: &Results,
) -> Result<Vec<Comparison>, Error> {
    let mut rows = Vec::new();
    for (id, seeds) in &gb_results.bodies {
        let tool = |r: &Results| -> Result<Option<VariantResult>, Error> {
            if *id == NEW_5DOF {
                Ok(Some(r.get(&NEW_TOOL)?.clone()))
            } else {
                Ok(None)
            }
        };
        let (tp, tr) = (tool(paper)?, tool(robust)?);
        rows.push(som_row(LEARNERS[0], paper.get(id)?, tp.as_ref()));
        rows.push(som_row(LEARNERS[1], robust.get(id)?, tr.as_ref()));
        rows.push(gb_row(gb, id, seeds));
    }
    Ok(rows)
}

/// `fig8_baselines.svg`: the test error vs training arm movements after 1 and 3 corrections, on
/// both bodies, and through the pickup.
pub(crate) fn figure(gb: &GbRuns, rows: &[Comparison]) -> Result<Figure, Error> {
    const FILE: &str = "fig8_baselines.svg";
    let mut panels = Vec::new();
    for (id, _) in &gb.bodies {
        for k in [1, CORRECTIONS] {
            panels.push(CurvePanel {
                title: format!("{id}, {}", corrections(k)),
                bands: rows
                    .iter()
                    .filter(|r| r.body == *id)
                    .map(|r| r.band(&r.curves, k))
                    .collect(),
                markers: Vec::new(),
            });
        }
    }
    panels.push(CurvePanel {
        title: format!("{NEW_5DOF}: tool pickup, {CORRECTIONS} corrections"),
        bands: rows
            .iter()
            .filter_map(|r| r.pickups.as_ref().map(|p| r.band(p, CORRECTIONS)))
            .collect(),
        markers: vec![(gb.pickup_at as f64, "tool pickup".into())],
    });
    Ok(Figure {
        file: FILE,
        caption: format!(
            "Fig. 8: the paper's controller vs Goal Babbling on the same footing: the median test \
             error on {TARGETS} held-out targets (learning off) after 1 and {CORRECTIONS} \
             corrections vs training arm movements (a SOM trial is 2, a babbling step 1), median \
             and 10-90% band over seeds: the 5-joint arm, the 7-joint arm, and the tool pickup \
             at movement {} (the SOM's trial {}).",
            gb.pickup_at,
            gb.pickup_at / MOVEMENTS_PER_TRIAL
        ),
        svg: figures::learning_curves_against(&panels, "arm movement")
            .map_err(|source| runs::Error::Figure { file: FILE, source })?,
    })
}

/// `median [p10, p90]` of `xs` in `show`, or `-` where there are none.
fn cell(xs: Option<Vec<f64>>, show: fn(f64) -> String) -> String {
    xs.filter(|x| !x.is_empty())
        .map_or_else(|| "-".into(), |x| band_of(&Spread::of(&x), show))
}

/// The suite's section of `report.md`.
pub(crate) fn report(gb: &GbRuns, rows: &[Comparison]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "## Baselines: the paper's controller vs Goal Babbling\n");
    let _ = writeln!(
        s,
        "The same arm, cameras, work space and seeds, and the same test: every learner is \
         tested on the same {TARGETS} held-out targets with learning off, after the gross move \
         and after k corrections (the SOM with its winner's `A_s`, Goal Babbling through its \
         own slope `J_g`; each correction undone when it does not bring what the cameras see \
         closer), at the same checkpoints in training arm movements (a SOM trial is 2, a \
         babbling step 1; test reaches are not counted). Goal Babbling (`configs/{GB_CONFIG}`, \
         crate `goal-babbling`) gets the SOM's budget of {} movements. Movements to a level: \
         the first checkpoint at which the median test error is at or below it. Final error: \
         at the end of the budget. J: C6's posture-path measure along the diagonal after \
         training (one correction). Pickup (5-joint arm, +5% on the last link at movement {}): \
         the test error one trial (2 movements) after the pickup over the error at it, and the \
         movements until it is back within {RECOVERED} x. The 7-joint arm's Goal Babbling home \
         posture is ours (`{:?}` rad: the 5-joint home's yaw and shoulder, its bend spread \
         over six joints). Median [10%, 90%] over seeds; `never`: not within the run.\n",
        gb.budget,
        gb.pickup_at,
        home_for(&gb.params.q_home, 7)
            .iter()
            .map(|x| (x * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>(),
    );
    let _ = writeln!(
        s,
        "| body | learner | k | movements to 5% | movements to 1% | final error | J (rad) | pickup: jump | pickup: recovery (movements) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        for k in AT_K {
            let _ = writeln!(
                s,
                "| {} | {} | {k} | {} | {} | {} | {} | {} | {} |",
                r.body,
                r.learner,
                cell(Some(r.to(k, LEVELS[0])), count),
                cell(Some(r.to(k, LEVELS[1])), count),
                cell(Some(r.final_error(k)), pct),
                if k == 1 {
                    cell(Some(r.path_j.clone()), |x| format!("{x:.2}"))
                } else {
                    String::new()
                },
                cell(r.jump(k), num),
                cell(r.recovery(k), count),
            );
        }
    }
    if let Some(until) = gb.robust_exploration_until {
        let _ = writeln!(
            s,
            "\nThe robust recipe's exploration noise (trials 0..{}) is on its training moves \
             only; the test reaches are without it.",
            until - 1
        );
    }
    let _ = writeln!(
        s,
        "\nFrom the medians above, at equal k (lowest is best):\n"
    );
    for (id, _) in &gb.bodies {
        let body: Vec<&Comparison> = rows.iter().filter(|r| r.body == *id).collect();
        for k in AT_K {
            let _ = writeln!(
                s,
                "- {id}, k={k}: fastest to 1%: {}; most accurate at the end: {}.",
                lowest(&body, &|r| Some(r.to(k, LEVELS[1])), count),
                lowest(&body, &|r| Some(r.final_error(k)), pct),
            );
        }
    }
    s
}

/// The learner of `rows` with the lowest median of `f`, and every learner's median, in words:
/// what "behind" means is then there to read.
fn lowest(
    rows: &[&Comparison],
    f: &dyn Fn(&Comparison) -> Option<Vec<f64>>,
    show: fn(f64) -> String,
) -> String {
    let medians: Vec<(&str, f64)> = rows
        .iter()
        .filter_map(|r| f(r).map(|x| (r.learner, Spread::of(&x).median)))
        .collect();
    let best = medians
        .iter()
        .map(|(_, m)| *m)
        .filter(|m| !m.is_nan())
        .min_by(f64::total_cmp);
    let all: Vec<String> = medians
        .iter()
        .map(|(l, m)| format!("{l} {}", show(*m)))
        .collect();
    match best {
        Some(b) => {
            let tied: Vec<&str> = (medians.iter())
                .filter(|(_, m)| *m == b)
                .map(|(l, _)| *l)
                .collect();
            let who = tied.join("** and **");
            let tie = if tied.len() > 1 { ", tied" } else { "" };
            format!("**{who}**{tie} ({})", all.join(", "))
        }
        None => format!("none measurable ({})", all.join(", ")),
    }
}

/// `baselines.csv`: what the table and Fig. 8 are computed from: per body, learner, seed, curve
/// (`run` or `pickup`), checkpoint (training movements) and `k`, the test errors (% of D).
pub(crate) fn write_csv(path: &Path, rows: &[Comparison]) -> Result<(), Error> {
    write_atomic(path, |w| {
        let mut csv = csv::Writer::from_writer(w);
        csv.write_record([
            "body",
            "learner",
            "seed",
            "curve",
            "movement",
            "corrections",
            "median_pct_d",
            "p90_pct_d",
            "worst_pct_d",
            "within_1mm",
        ])?;
        for r in rows {
            let body = r.body.to_string();
            for (i, seed) in r.seeds.iter().enumerate() {
                let seed = seed.to_string();
                let pickup = r.pickups.as_ref().map(|p| &p[i]);
                for (name, curve) in [("run", Some(&r.curves[i])), ("pickup", pickup)] {
                    let Some(curve) = curve else { continue };
                    for p in &curve.checkpoints {
                        for (k, e) in p.by_k.iter().enumerate() {
                            let pct = |m: f64| (100.0 * m / r.d).to_string();
                            csv.write_record([
                                &body,
                                r.learner,
                                &seed,
                                name,
                                &p.trial.to_string(),
                                &k.to_string(),
                                &pct(e.median_m),
                                &pct(e.p90_m),
                                &pct(e.worst_m),
                                &e.within_1mm.to_string(),
                            ])?;
                        }
                    }
                }
            }
        }
        csv.flush()
    })
    .map_err(Error::from)
}
