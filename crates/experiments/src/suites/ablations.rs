//! The ablation suite: the paper's claims beyond its figures (C8, C9, C10) and the
//! studies of what the result depends on (no verdict): the three readings of eq. (5), shared vs
//! separate output rates, a sensitivity study of five parameters, and other bodies.
//!
//! Every variant is the project's setup (`redundant-5dof.toml`, or the drift configs built on
//! it) with one change, named in [`Variant::change`].

use std::fmt::Write;
use std::path::Path;

use visuomotor::{Eq5Reading, LearningParams, Rule};

use super::{Context, Figure, Parts, Suite, curve_panel};
use crate::Error;
use crate::catalogue::{
    self, BASE_DRIFT, BASE_DRIFT_FROZEN, BODIES, CAMERA_DRIFT, CAMERA_DRIFT_FROZEN, DRIFTS,
    FIVE_JOINT_CONFIG, NEW_5DOF, OLD_3DOF, OLD_5DOF, ROBOTS, THREE_JOINT_CONFIG, edited, load,
};
use crate::claims::{Claim, Direction, Row, claim, claim_once};
use crate::format::{band_of, level, pct, thousands, trials};
use crate::measures::{DRIFT_WINDOW, drift_errors, drift_window, spread_ratio, trials_ratio};
use crate::study::{Results, Variant, VariantId, VariantResult};
use figures::{self, CurvePanel, SensitivityRow};
use runs::config::Drift;
use runs::measure::{FINAL_WINDOW, LEVEL};
use runs::stats::Spread;

/// The suite's name in output files.
pub const NAME: &str = "ablations";

/// `new-5dof` with `A*` to the winner alone (eq. 4 off).
pub(crate) const WINNER_ONLY: VariantId = VariantId::fixed("new-5dof-a-winner-only");
/// `new-5dof` with eq. (5) as printed.
pub(crate) const EQ5_PRINTED: VariantId = VariantId::fixed("new-5dof-eq5-printed");
/// `new-5dof` with eq. (5)'s full reading.
pub(crate) const EQ5_FULL: VariantId = VariantId::fixed("new-5dof-eq5-full");
/// `new-5dof` with one `eps` and one `h` for input and outputs.
pub(crate) const SHARED_RATES: VariantId = VariantId::fixed("new-5dof-shared-rates");

/// The multiples of each default in the sensitivity study (1x is `new-5dof` itself).
pub(crate) const FACTORS: [f64; 2] = [0.5, 2.0];

/// A parameter of the sensitivity study: its name and the field it scales.
pub(crate) struct Knob {
    /// The name used in variant names and the figure (`eps_f`, ...).
    pub name: &'static str,
    /// The config field it scales.
    pub field: &'static str,
    value: fn(&mut LearningParams) -> &mut f64,
}

impl Knob {
    /// Scales the knob's field of `p` by `k`; returns the new value.
    pub fn scale(&self, p: &mut LearningParams, k: f64) -> f64 {
        let x = (self.value)(p);
        *x *= k;
        *x
    }
}

/// The five parameters of the sensitivity study: each scaled by [`FACTORS`], the rest kept.
pub(crate) const KNOBS: [Knob; 5] = [
    Knob {
        name: "eps_f",
        field: "learning.eps.final",
        value: |p| &mut p.eps.r#final,
    },
    Knob {
        name: "sigma_i",
        field: "learning.sigma.initial",
        value: |p| &mut p.sigma.initial,
    },
    Knob {
        name: "sigma_f",
        field: "learning.sigma.final",
        value: |p| &mut p.sigma.r#final,
    },
    Knob {
        name: "sigma_out_f",
        field: "learning.sigma_out.final",
        value: |p| &mut p.sigma_out.r#final,
    },
    Knob {
        name: "a_init",
        field: "learning.a_init_scale",
        value: |p| &mut p.a_init_scale,
    },
];

/// The sensitivity variant of `knob` at `factor`, e.g. `new-5dof-eps_f-x0.5`; at 1x, `new-5dof`.
pub(crate) fn knob_variant(knob: &Knob, factor: f64) -> VariantId {
    if factor == 1.0 {
        NEW_5DOF
    } else {
        VariantId::made(format!("{NEW_5DOF}-{}-x{factor}", knob.name))
    }
}

/// The suite's variants, from `redundant-5dof.toml`, `three-link.toml`, `ur5.toml`, `panda.toml`, `camera-drift.toml` and
/// `base-drift.toml` in `configs`.
pub fn variants(configs: &Path) -> Result<Vec<Variant>, Error> {
    let five = load(configs, FIVE_JOINT_CONFIG)?;
    let three = load(configs, THREE_JOINT_CONFIG)?;
    let mut v = vec![
        Variant::with_rule(NAME, NEW_5DOF, &five, Rule::New),
        Variant::with_rule(NAME, OLD_5DOF, &five, Rule::Old),
        Variant::with_rule(NAME, OLD_3DOF, &three, Rule::Old),
        edited(
            NAME,
            &five,
            WINNER_ONLY,
            "learning.share_a = false (eq. 4 off: A* goes to the winner alone)".into(),
            |c| c.learning.share_a = false,
        )?,
    ];
    for (id, reading, label) in [
        (EQ5_PRINTED, Eq5Reading::Printed, "printed"),
        (EQ5_FULL, Eq5Reading::Full, "full"),
    ] {
        v.push(edited(
            NAME,
            &five,
            id,
            format!("learning.eq5 = \"{label}\""),
            |c| c.learning.eq5 = reading,
        )?);
    }
    let l = &five.config.learning;
    v.push(edited(
                NAME,
                &five,
        SHARED_RATES,
        format!(
            "learning.eps_out = eps = {} -> {}, learning.sigma_out = sigma = {} -> {} (one eps and h, as printed)",
            l.eps.initial, l.eps.r#final, l.sigma.initial, l.sigma.r#final
        ),
        |c| {
            c.learning.eps_out = c.learning.eps;
            c.learning.sigma_out = c.learning.sigma;
        },
    )?);
    for knob in &KNOBS {
        for k in FACTORS {
            let mut scaled = five.config.learning.clone();
            let value = knob.scale(&mut scaled, k);
            v.push(edited(
                NAME,
                &five,
                knob_variant(knob, k),
                format!("{} = {value} ({k}x the default)", knob.field),
                |c| c.learning = scaled,
            )?);
        }
    }
    v.extend(catalogue::body_variants(NAME, &five)?);
    v.extend(catalogue::robot_variants(NAME, configs)?);
    for (id, file, frozen) in DRIFTS {
        let setup = load(configs, file)?;
        if setup.config.drift.is_none() {
            return Err(Error::MissingTable {
                file: file.into(),
                table: "drift",
            });
        }
        v.push(if frozen {
            edited(NAME, &setup, id, "drift.freeze = true".into(), |c| {
                if let Some(d) = &mut c.drift {
                    d.freeze = true;
                }
            })?
        } else {
            Variant::with_rule(NAME, id, &setup, Rule::New)
        });
    }
    Ok(v)
}

/// The baselines and the single-change variants of the rule, in the report's table (the other
/// bodies follow them there).
const TABLED: [VariantId; 7] = [
    NEW_5DOF,
    OLD_5DOF,
    OLD_3DOF,
    WINNER_ONLY,
    EQ5_PRINTED,
    EQ5_FULL,
    SHARED_RATES,
];

/// The variants the suite reads: all of its own.
pub fn needs() -> Vec<VariantId> {
    let mut ids = TABLED.to_vec();
    for knob in &KNOBS {
        ids.extend(FACTORS.map(|k| knob_variant(knob, k)));
    }
    ids.extend(BODIES.map(|b| b.0));
    ids.extend(ROBOTS.map(|r| r.0));
    ids.extend(DRIFTS.map(|d| d.0));
    ids
}

fn paired_ratio(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(&x, &y)| trials_ratio(x, y)).collect()
}

/// The drift of a variant of this suite's `DRIFTS` (checked when the variants are made).
fn drift_of(v: &VariantResult) -> Drift {
    v.variant.setup.config.drift.expect("a drift variant")
}

fn drift_ratios(v: &VariantResult) -> Vec<f64> {
    let drift = drift_of(v);
    v.seeds
        .iter()
        .map(|s| {
            let (before, last) = drift_errors(&s.errors, &drift);
            last / before
        })
        .collect()
}

/// The suite's rows of the claims table, in the order it makes them: the thresholds were fixed
/// before the first run that tested them.
pub(crate) const CLAIMS: &[Row] = &[
    Row::median("C8a", 1.0, Direction::Below),
    Row::median("C8b", 1.0, Direction::Below),
    Row::median("C9a", 0.5, Direction::AtMost),
    Row::once("C9b", 1.0, Direction::AtMost),
    Row::median("C10a", 2.0, Direction::AtMost),
    Row::median("C10b", 3.0, Direction::AtLeast),
    Row::median("C10c", 2.0, Direction::AtMost),
    Row::median("C10d", 3.0, Direction::AtLeast),
];

/// The suite's claims: C8 (new vs old rule), C9 (sharing A), C10 (slow miscalibration).
pub fn claims(results: &Results) -> Result<Vec<Claim>, Error> {
    let to = |id: &VariantId| results.get(id).map(VariantResult::trials_to_level);
    let (new5, old5, old3) = (to(&NEW_5DOF)?, to(&OLD_5DOF)?, to(&OLD_3DOF)?);
    let winner_only = to(&WINNER_ONLY)?;
    let seeds = new5.len();
    let drift = |id: &VariantId| results.get(id).map(drift_ratios);
    let camera = drift_of(results.get(&CAMERA_DRIFT)?);
    let base = drift_of(results.get(&BASE_DRIFT)?);
    let window = |d: &Drift| {
        format!(
            "mean error over the drift's last {n} trials / over the {n} before it",
            n = drift_window(d)
        )
    };
    let level = level();
    Ok(vec![
        claim(
            CLAIMS,
            "C8a",
            "the new rule learns faster than the old one",
            &format!(
                "trials to {level} error (the windowed error, method.md; never = infinite, both never = 1): new rule / old rule, 5 joints (paired by seed)"
            ),
            paired_ratio(&new5, &old5),
        )?
        .read_as(
            "on the median seed the new rule reaches the level and the old never does",
            "on the median seed the new rule never reaches the level and the old does",
            "not measurable",
        ),
        claim(
            CLAIMS,
            "C8b",
            "the new rule learns faster even with 5 links vs 3",
            &format!(
                "trials to {level} error: new rule with 5 joints / old rule with 3 joints (paired by seed)"
            ),
            paired_ratio(&new5, &old3),
        )?
        .read_as(
            "on the median seed the new rule with 5 joints reaches the level and the old with 3 never does",
            "on the median seed the new rule with 5 joints never reaches the level and the old with 3 does",
            "not measurable",
        ),
        claim(
            CLAIMS,
            "C9a",
            "sharing A over the neighbourhood (eq. 4) speeds up learning",
            &format!(
                "trials to {level} error: A shared (eq. 4) / A* to the winner alone (paired by seed)"
            ),
            paired_ratio(&new5, &winner_only),
        )?
        .read_as(
            "on the median seed the shared A reaches the level and the winner-alone variant never does",
            "on the median seed the shared A never reaches the level and the winner-alone variant does",
            "not measurable",
        ),
        claim_once(
            CLAIMS,
            "C9b",
            "sharing A over the neighbourhood (eq. 4) stabilises learning",
            &format!("10-90% spread over seeds of the trials to {level}: A shared / winner alone"),
            spread_ratio(Spread::of(&new5).width(), Spread::of(&winner_only).width()),
            seeds,
        )?
        .read_as(
            "the shared A's seeds all reach the level within a finite spread, the winner-alone variant's 10-90% spread is infinite",
            "the shared A's 10-90% spread is infinite (some seeds never reach the level), the winner-alone variant's is finite",
            "not measurable: both 10-90% spreads are infinite (on both variants some seeds never reach the level)",
        ),
        claim(
            CLAIMS,
            "C10a",
            &format!(
                "adapts to slowly occurring miscalibrations (one camera turns {} degrees about its vertical axis over {} trials)",
                camera.camera_turn_deg, camera.over_trials
            ),
            &format!("{}, learning on", window(&camera)),
            drift(&CAMERA_DRIFT)?,
        )?,
        claim(
            CLAIMS,
            "C10b",
            "... which a frozen map does not (camera turn)",
            "the same ratio with learning frozen at the drift's start",
            drift(&CAMERA_DRIFT_FROZEN)?,
        )?,
        claim(
            CLAIMS,
            "C10c",
            &format!(
                "adapts to slowly occurring miscalibrations (the base moves by {}% of the arm's length over {} trials)",
                100.0 * base.base_height_fraction,
                base.over_trials
            ),
            &format!("{}, learning on", window(&base)),
            drift(&BASE_DRIFT)?,
        )?,
        claim(
            CLAIMS,
            "C10d",
            "... which a frozen map does not (base drift)",
            "the same ratio with learning frozen at the drift's start",
            drift(&BASE_DRIFT_FROZEN)?,
        )?,
    ])
}

/// The sensitivity study's rows: final error over seeds at 0.5x, 1x and 2x each default.
pub(crate) fn sensitivity_rows(results: &Results) -> Result<Vec<SensitivityRow>, Error> {
    KNOBS
        .iter()
        .map(|knob| {
            let mut columns = vec![(1.0, Spread::of(&results.get(&NEW_5DOF)?.final_errors()))];
            for k in FACTORS {
                let r = results.get(&knob_variant(knob, k))?;
                columns.push((k, Spread::of(&r.final_errors())));
            }
            columns.sort_by(|a, b| a.0.total_cmp(&b.0));
            Ok(SensitivityRow {
                label: knob.name.into(),
                factors: columns.iter().map(|c| c.0).collect(),
                median: columns.iter().map(|c| c.1.median).collect(),
                p10: columns.iter().map(|c| c.1.p10).collect(),
                p90: columns.iter().map(|c| c.1.p90).collect(),
            })
        })
        .collect()
}

/// Fig. 4's panels: rules and sharing, eq. (5) and the output rates, other bodies.
fn curve_panels(results: &Results) -> Result<Vec<CurvePanel>, Error> {
    let mut bodies = vec![NEW_5DOF];
    bodies.extend(BODIES.map(|b| b.0));
    let panel = |title: &str, ids: &[VariantId]| curve_panel(title, results, ids, 0, Vec::new());
    Ok(vec![
        panel(
            "rules and sharing (C8, C9)",
            &[NEW_5DOF, OLD_5DOF, OLD_3DOF, WINNER_ONLY],
        )?,
        panel(
            "eq. (5) readings, output rates",
            &[NEW_5DOF, EQ5_PRINTED, EQ5_FULL, SHARED_RATES],
        )?,
        panel("other bodies", &bodies)?,
        panel(
            "shipped robots (URDF)",
            &[NEW_5DOF, ROBOTS[0].0.clone(), ROBOTS[1].0.clone()],
        )?,
    ])
}

/// The trials of training shown before a drift starts (Fig. 5).
const SHOWN_BEFORE_DRIFT: usize = 2000;

/// Fig. 5's panels, one per drift, learning on vs frozen.
fn drift_panels(results: &Results) -> Result<Vec<CurvePanel>, Error> {
    DRIFTS
        .chunks(2)
        .map(|pair| {
            let drift = drift_of(results.get(&pair[0].0)?);
            let title = if drift.camera_turn_deg != 0.0 {
                format!("camera turns {} degrees (C10a, b)", drift.camera_turn_deg)
            } else {
                format!(
                    "base rises {}% of L (C10c, d)",
                    100.0 * drift.base_height_fraction
                )
            };
            let from = drift.from_trial as usize;
            curve_panel(
                &title,
                results,
                &[pair[0].0.clone(), pair[1].0.clone()],
                from.saturating_sub(SHOWN_BEFORE_DRIFT),
                vec![
                    (from as f64, "drift starts".into()),
                    ((from + drift.over_trials as usize) as f64, "ends".into()),
                ],
            )
        })
        .collect()
}

/// Figs. 4 (learning curves), 5 (drift) and 6 (sensitivity).
pub fn figures(results: &Results) -> Result<Vec<Figure>, Error> {
    let draw = |file, svg: Result<String, figures::FigureError>| {
        svg.map_err(|source| runs::Error::Figure { file, source })
    };
    let training = drift_of(results.get(&CAMERA_DRIFT)?).from_trial;
    let factors = {
        let mut f = vec![1.0];
        f.extend(FACTORS);
        f.sort_by(f64::total_cmp);
        let words: Vec<String> = f.iter().map(|k| format!("{k}x")).collect();
        let (last, rest) = words.split_last().expect("three factors");
        format!("{} and {last}", rest.join(", "))
    };
    Ok(vec![
        Figure {
            file: "fig4_ablations.svg",
            caption: "Fig. 4: ablations, error vs trial: old vs new rule and A to the winner \
                      alone (C8, C9); the readings of eq. (5) and one shared eps/sigma; other \
                      bodies."
                .into(),
            svg: draw(
                "fig4_ablations.svg",
                figures::learning_curves(&curve_panels(results)?),
            )?,
        },
        Figure {
            file: "fig5_drift.svg",
            caption: format!(
                "Fig. 5: slow miscalibration after {} trials of training (C10): learning on vs frozen.",
                thousands(training)
            ),
            svg: draw(
                "fig5_drift.svg",
                figures::learning_curves(&drift_panels(results)?),
            )?,
        },
        Figure {
            file: "fig6_sensitivity.svg",
            caption: format!(
                "Fig. 6: sensitivity: the final error (mean of the last {FINAL_WINDOW} trials) \
                 with one parameter at {factors} its default."
            ),
            svg: draw(
                "fig6_sensitivity.svg",
                figures::sensitivity(
                    "sensitivity: final error of the 5-joint arm, new rule",
                    "final error (% of work-space size)",
                    &sensitivity_rows(results)?,
                ),
            )?,
        },
    ])
}

/// The suite's section of `report.md`: what each variant changes, its final error and trials to
/// 1%, the sensitivity table and the drift measures.
pub fn report(results: &Results) -> Result<String, Error> {
    let mut s = String::new();
    variants_table(&mut s, results)?;
    sensitivity_table(&mut s, results)?;
    drift_table(&mut s, results)?;
    Ok(s)
}

/// Each variant's change, final error and trials to the level.
fn variants_table(s: &mut String, results: &Results) -> Result<(), Error> {
    let level = level();
    let _ = writeln!(s, "## Ablations\n");
    let _ = writeln!(
        s,
        "The baselines are `{NEW_5DOF}` and `{OLD_5DOF}` (`{FIVE_JOINT_CONFIG}`, new and old rule) \
         and `{OLD_3DOF}` (`{THREE_JOINT_CONFIG}`, old rule); every other variant is `{NEW_5DOF}` with the \
         one change named. No verdicts except the claims above. Final error: the mean over a seed's last {FINAL_WINDOW} trials; median \
         [10%, 90%] over seeds. Trials to {level}: the first trial whose windowed error is at most {level}.\n"
    );
    let _ = writeln!(
        s,
        "| variant | change | final error | trials to {level}: median [10%, 90%] | seeds reaching {level} |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    let mut ids = TABLED.to_vec();
    ids.extend(BODIES.map(|b| b.0));
    ids.extend(ROBOTS.map(|r| r.0));
    for id in ids {
        let r = results.get(&id)?;
        let to = r.trials_to_level();
        let _ = writeln!(
            s,
            "| {id} | {} | {} | {} | {}/{} |",
            if r.variant.change.is_empty() {
                "(the rule named)"
            } else {
                &r.variant.change
            },
            band_of(&Spread::of(&r.final_errors()), pct),
            band_of(&Spread::of(&to), trials),
            to.iter().filter(|t| t.is_finite()).count(),
            to.len()
        );
    }
    Ok(())
}

/// The final error with each parameter halved, as is and doubled.
fn sensitivity_table(s: &mut String, results: &Results) -> Result<(), Error> {
    let level = level();
    let _ = writeln!(s, "\n### Sensitivity\n");
    let _ = writeln!(
        s,
        "Final error, median [10%, 90%] over seeds, and the seeds whose final error is below {level}; \
         each parameter scaled alone (1x = `{NEW_5DOF}`).\n"
    );
    let _ = writeln!(s, "| parameter | 0.5x | 1x | 2x |");
    let _ = writeln!(s, "|---|---|---|---|");
    for (knob, row) in KNOBS.iter().zip(sensitivity_rows(results)?) {
        let _ = write!(s, "| `{}` |", knob.field);
        for (k, &factor) in row.factors.iter().enumerate() {
            let f = results.get(&knob_variant(knob, factor))?.final_errors();
            let _ = write!(
                s,
                " {} [{}, {}], {}/{} below {level} |",
                pct(row.median[k]),
                pct(row.p10[k]),
                pct(row.p90[k]),
                f.iter().filter(|&&e| e < LEVEL).count(),
                f.len()
            );
        }
        let _ = writeln!(s);
    }
    Ok(())
}

/// The error before and at the end of each drift.
fn drift_table(s: &mut String, results: &Results) -> Result<(), Error> {
    let _ = writeln!(s, "\n### Slow miscalibration (C10)\n");
    let _ = writeln!(
        s,
        "Mean error over the {DRIFT_WINDOW} trials before the drift and over the drift's last {DRIFT_WINDOW} trials \
         (fewer where the drift is shorter), median [10%, 90%] over seeds. A frozen map only \
         reaches from the drift's start on (the counters below do not count those trials).\n"
    );
    let _ = writeln!(
        s,
        "| variant | change | before | last {DRIFT_WINDOW} | ratio |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (id, file, _) in DRIFTS {
        let r = results.get(&id)?;
        let drift = drift_of(r);
        let (before, last): (Vec<f64>, Vec<f64>) = r
            .seeds
            .iter()
            .map(|x| drift_errors(&x.errors, &drift))
            .unzip();
        let ratios: Vec<f64> = last.iter().zip(&before).map(|(l, b)| l / b).collect();
        let _ = writeln!(
            s,
            "| {id} | `{file}`{} | {} | {} | {} |",
            if r.variant.change.is_empty() {
                String::new()
            } else {
                format!(", {}", r.variant.change)
            },
            band_of(&Spread::of(&before), pct),
            band_of(&Spread::of(&last), pct),
            band_of(&Spread::of(&ratios), |x| format!("{x:.2}"))
        );
    }
    Ok(())
}

/// The ablation suite.
pub struct Ablations;

impl Suite for Ablations {
    fn name(&self) -> &'static str {
        NAME
    }
    fn cli_name(&self) -> &'static str {
        "ablations"
    }
    fn variants(&self, configs: &Path) -> Result<Vec<Variant>, Error> {
        variants(configs)
    }
    fn needs(&self) -> Vec<VariantId> {
        needs()
    }
    fn claim_rows(&self) -> &'static [Row] {
        CLAIMS
    }
    fn parts(&self, ctx: &Context<'_>) -> Result<Parts, Error> {
        let mut parts = Parts::with_claims(ctx, claims)?;
        parts.figures = figures(ctx.paper)?;
        parts.section = Some(report(ctx.paper)?);
        Ok(parts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn knobs_scale_one_field() {
        let base = LearningParams::paper_default();
        for knob in &KNOBS {
            let mut p = base.clone();
            let v = knob.scale(&mut p, 2.0);
            assert_ne!(p, base, "{}", knob.name);
            let mut back = p.clone();
            assert_eq!(knob.scale(&mut back, 0.5) * 2.0, v);
            assert_eq!(back, base, "{} scales exactly one field", knob.name);
        }
    }
}
