//! The ablation suite: the paper's claims beyond its figures (C8, C9, C10, spec §5) and the
//! studies of what the result depends on (no verdict): the three readings of eq. (5), shared vs
//! separate output rates, a sensitivity study of five parameters, and other bodies.
//!
//! Every variant is the project's setup (`redundant-5dof.toml`, or the drift configs built on
//! it) with one change, named in [`Variant::change`].

use std::fmt::Write;
use std::path::Path;

use anyhow::Context;
use figures::{CurvePanel, SensitivityRow};
use visuomotor::{Eq5Reading, LearningParams, Rule};

use crate::claims::{Claim, Direction};
use crate::config::{Config, Drift, Setup};
use crate::report::pct;
use crate::run::mean_over;
use crate::stats::{median, quantile};
use crate::suites::{LEVEL, Variant, VariantResult, find};

/// The suite's name in output files.
pub const SUITE: &str = "ablations";

/// The multiples of each default in the sensitivity study (1x is `new-5dof` itself).
pub const FACTORS: [f64; 2] = [0.5, 2.0];

/// A parameter of the sensitivity study: its name and how to scale it.
pub struct Knob {
    /// The name used in variant names and the figure (`eps_f`, ...).
    pub name: &'static str,
    /// The config field it scales.
    pub field: &'static str,
    scale: fn(&mut LearningParams, f64) -> f64,
}

/// The five parameters of the sensitivity study: each scaled by [`FACTORS`], the rest kept.
pub const KNOBS: [Knob; 5] = [
    Knob {
        name: "eps_f",
        field: "learning.eps.final",
        scale: |p, k| {
            p.eps.r#final *= k;
            p.eps.r#final
        },
    },
    Knob {
        name: "sigma_i",
        field: "learning.sigma.initial",
        scale: |p, k| {
            p.sigma.initial *= k;
            p.sigma.initial
        },
    },
    Knob {
        name: "sigma_f",
        field: "learning.sigma.final",
        scale: |p, k| {
            p.sigma.r#final *= k;
            p.sigma.r#final
        },
    },
    Knob {
        name: "sigma_out_f",
        field: "learning.sigma_out.final",
        scale: |p, k| {
            p.sigma_out.r#final *= k;
            p.sigma_out.r#final
        },
    },
    Knob {
        name: "a_init",
        field: "learning.a_init_scale",
        scale: |p, k| {
            p.a_init_scale *= k;
            p.a_init_scale
        },
    },
];

/// The name of a sensitivity variant, e.g. `new-5dof-eps_f-x0.5`.
pub fn knob_variant(knob: &Knob, factor: f64) -> String {
    format!("new-5dof-{}-x{factor}", knob.name)
}

/// Other bodies: `(name, change, edit)`.
type Body = (&'static str, &'static str, fn(&mut Config));

/// Two other link-length ratios (the same 0.9 m in total), a 7-joint arm and a second camera
/// placement.
pub const BODIES: [Body; 4] = [
    (
        "new-5dof-links-equal",
        "arm.link_lengths = [0.225, 0.225, 0.225, 0.225]",
        |c| c.arm.link_lengths = vec![0.225; 4],
    ),
    (
        "new-5dof-links-reversed",
        "arm.link_lengths = [0.15, 0.20, 0.25, 0.30] (growing outward)",
        |c| c.arm.link_lengths = vec![0.15, 0.20, 0.25, 0.30],
    ),
    (
        "new-7dof",
        "arm.link_lengths = [0.24, 0.20, 0.16, 0.13, 0.10, 0.07] (7 joints, 4 redundant)",
        |c| c.arm.link_lengths = vec![0.24, 0.20, 0.16, 0.13, 0.10, 0.07],
    ),
    (
        "new-5dof-cameras-orthogonal",
        "cameras.left.position = [1.6, 0, 0.75] (in front), cameras.right.position = \
         [0.525, 1.4, 0.75] (to the side): views 90 degrees apart",
        |c| {
            c.cameras.left.position = [1.6, 0.0, 0.75];
            c.cameras.right.position = [0.525, 1.4, 0.75];
        },
    ),
];

/// The drift variants (C10): `(name, config file, frozen)`.
pub const DRIFTS: [(&str, &str, bool); 4] = [
    ("new-5dof-camera-drift", "camera-drift.toml", false),
    ("new-5dof-camera-drift-frozen", "camera-drift.toml", true),
    ("new-5dof-base-drift", "base-drift.toml", false),
    ("new-5dof-base-drift-frozen", "base-drift.toml", true),
];

fn load(configs: &Path, name: &str) -> anyhow::Result<Setup> {
    Ok(Config::load(&configs.join(name))?)
}

/// `base` with `edit` applied and validated again, as a variant named `name`.
fn edited(
    base: &Setup,
    name: &str,
    change: String,
    edit: impl FnOnce(&mut Config),
) -> anyhow::Result<Variant> {
    let mut config = base.config.clone();
    edit(&mut config);
    let setup = config
        .validate(Path::new(&format!(
            "{}.toml, variant {name}",
            base.config.name
        )))
        .with_context(|| format!("ablation {name}: {change}"))?;
    Ok(Variant {
        suites: vec![SUITE],
        name: name.into(),
        params: setup.config.learning.clone(),
        setup,
        posture_paths: false,
        change,
    })
}

/// The suite's variants, from `redundant-5dof.toml`, `three-link.toml`, `camera-drift.toml` and
/// `base-drift.toml` in `configs`.
pub fn variants(configs: &Path) -> anyhow::Result<Vec<Variant>> {
    let five = load(configs, "redundant-5dof.toml")?;
    let three = load(configs, "three-link.toml")?;
    let mut v = vec![
        Variant::with_rule(SUITE, "new-5dof", &five, Rule::New),
        Variant::with_rule(SUITE, "old-5dof", &five, Rule::Old),
        Variant::with_rule(SUITE, "old-3dof", &three, Rule::Old),
        edited(
            &five,
            "new-5dof-a-winner-only",
            "learning.share_a = false (eq. 4 off: A* goes to the winner alone)".into(),
            |c| c.learning.share_a = false,
        )?,
    ];
    for (name, reading, label) in [
        ("new-5dof-eq5-printed", Eq5Reading::Printed, "printed"),
        ("new-5dof-eq5-full", Eq5Reading::Full, "full"),
    ] {
        v.push(edited(
            &five,
            name,
            format!("learning.eq5 = \"{label}\""),
            |c| c.learning.eq5 = reading,
        )?);
    }
    let l = &five.config.learning;
    v.push(edited(
        &five,
        "new-5dof-shared-rates",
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
            let value = (knob.scale)(&mut scaled, k);
            v.push(edited(
                &five,
                &knob_variant(knob, k),
                format!("{} = {value} ({k}x the default)", knob.field),
                |c| c.learning = scaled,
            )?);
        }
    }
    for (name, change, edit) in BODIES {
        v.push(edited(&five, name, change.into(), edit)?);
    }
    for (name, file, frozen) in DRIFTS {
        let setup = load(configs, file)?;
        if setup.config.drift.is_none() {
            anyhow::bail!("{file} has no [drift] table");
        }
        v.push(if frozen {
            edited(&setup, name, "drift.freeze = true".into(), |c| {
                if let Some(d) = &mut c.drift {
                    d.freeze = true;
                }
            })?
        } else {
            Variant::with_rule(SUITE, name, &setup, Rule::New)
        });
    }
    Ok(v)
}

/// Trials until the error (spec §4 window) is at most 1%, per seed; infinite if never.
pub fn trials_to_level_per_seed(v: &VariantResult) -> Vec<f64> {
    v.seeds
        .iter()
        .map(|s| s.trials_to_level.map_or(f64::INFINITY, |t| t as f64))
        .collect()
}

/// `a / b` of two trial counts of one seed, where both "never" (infinite) is a tie, 1: neither
/// got there faster. Every seed keeps a value, so a claim's median is over all its seeds.
fn trials_ratio(a: f64, b: f64) -> f64 {
    if a.is_infinite() && b.is_infinite() {
        1.0
    } else {
        a / b
    }
}

fn paired_ratio(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(&x, &y)| trials_ratio(x, y)).collect()
}

/// `a / b` of two spreads; two infinite spreads cannot be compared: NaN (not measurable).
fn spread_ratio(a: f64, b: f64) -> f64 {
    if a.is_infinite() && b.is_infinite() {
        f64::NAN
    } else {
        a / b
    }
}

/// The 10-90% spread over seeds (infinite when 10% of the seeds or more never get there).
pub fn spread(xs: &[f64]) -> f64 {
    let (lo, hi) = (quantile(xs, 0.1), quantile(xs, 0.9));
    if hi.is_infinite() { hi } else { hi - lo }
}

/// The trials of C10's two windows: 1000, or fewer where the drift or the training before it
/// is shorter (a window never reaches across the drift's start).
pub fn drift_window(drift: &Drift) -> u64 {
    1000.min(drift.over_trials).min(drift.from_trial)
}

/// C10's measures of one seed: the mean error over the [`drift_window`] trials before the drift,
/// and over the drift's last ones.
pub fn drift_errors(errors: &[f64], drift: &Drift) -> (f64, f64) {
    let from = drift.from_trial as usize;
    let end = from + drift.over_trials as usize;
    let window = drift_window(drift) as usize;
    (
        mean_over(errors, from - window, from),
        mean_over(errors, end - window, end),
    )
}

fn drift_ratios(v: &VariantResult) -> Vec<f64> {
    let drift = v.variant.setup.config.drift.expect("a drift variant");
    v.seeds
        .iter()
        .map(|s| {
            let (before, last) = drift_errors(&s.errors, &drift);
            last / before
        })
        .collect()
}

/// The suite's claims: C8 (new vs old rule), C9 (sharing A), C10 (slow miscalibration).
pub fn claims(results: &[VariantResult]) -> anyhow::Result<Vec<Claim>> {
    let to = |name: &str| find(results, name).map(trials_to_level_per_seed);
    let (new5, old5, old3) = (to("new-5dof")?, to("old-5dof")?, to("old-3dof")?);
    let winner_only = to("new-5dof-a-winner-only")?;
    let seeds = new5.len();
    let drift = |name: &str| find(results, name).map(drift_ratios);
    let drift_of = |name: &str| -> anyhow::Result<Drift> {
        find(results, name)?
            .variant
            .setup
            .config
            .drift
            .with_context(|| format!("{name} has no drift"))
    };
    let (camera, base) = (
        drift_of("new-5dof-camera-drift")?,
        drift_of("new-5dof-base-drift")?,
    );
    let window = |d: &Drift| {
        format!(
            "mean error over the drift's last {n} trials / over the {n} before it",
            n = drift_window(d)
        )
    };
    Ok(vec![
        Claim::new(
            "C8a",
            "the new rule learns faster than the old one",
            "trials to 1% error (spec §4 window; never = infinite, both never = 1): new rule / old rule, 5 joints (paired by seed)",
            1.0,
            Direction::Below,
            paired_ratio(&new5, &old5),
        ),
        Claim::new(
            "C8b",
            "the new rule learns faster even with 5 links vs 3",
            "trials to 1% error: new rule with 5 joints / old rule with 3 joints (paired by seed)",
            1.0,
            Direction::Below,
            paired_ratio(&new5, &old3),
        ),
        Claim::new(
            "C9a",
            "sharing A over the neighbourhood (eq. 4) speeds up learning",
            "trials to 1% error: A shared (eq. 4) / A* to the winner alone (paired by seed)",
            0.5,
            Direction::AtMost,
            paired_ratio(&new5, &winner_only),
        ),
        Claim::across_seeds(
            "C9b",
            "sharing A over the neighbourhood (eq. 4) stabilises learning",
            "10-90% spread over seeds of the trials to 1%: A shared / winner alone",
            1.0,
            Direction::AtMost,
            spread_ratio(spread(&new5), spread(&winner_only)),
            seeds,
        ),
        Claim::new(
            "C10a",
            &format!(
                "adapts to slowly occurring miscalibrations (one camera turns {} degrees about its vertical axis over {} trials)",
                camera.camera_turn_deg, camera.over_trials
            ),
            &format!("{}, learning on", window(&camera)),
            2.0,
            Direction::AtMost,
            drift("new-5dof-camera-drift")?,
        ),
        Claim::new(
            "C10b",
            "... which a frozen map does not (camera turn)",
            "the same ratio with learning frozen at the drift's start",
            3.0,
            Direction::AtLeast,
            drift("new-5dof-camera-drift-frozen")?,
        ),
        Claim::new(
            "C10c",
            &format!(
                "adapts to slowly occurring miscalibrations (the base moves by {}% of the arm's length over {} trials)",
                100.0 * base.base_height_fraction,
                base.over_trials
            ),
            &format!("{}, learning on", window(&base)),
            2.0,
            Direction::AtMost,
            drift("new-5dof-base-drift")?,
        ),
        Claim::new(
            "C10d",
            "... which a frozen map does not (base drift)",
            "the same ratio with learning frozen at the drift's start",
            3.0,
            Direction::AtLeast,
            drift("new-5dof-base-drift-frozen")?,
        ),
    ])
}

/// The final error of a seed: the mean over its last 100 trials.
pub fn final_error(errors: &[f64]) -> f64 {
    mean_over(errors, errors.len().saturating_sub(100), errors.len())
}

fn finals(v: &VariantResult) -> Vec<f64> {
    v.seeds.iter().map(|s| final_error(&s.errors)).collect()
}

/// The sensitivity study's rows: final error over seeds at 0.5x, 1x and 2x each default.
pub fn sensitivity_rows(results: &[VariantResult]) -> anyhow::Result<Vec<SensitivityRow>> {
    let base = finals(find(results, "new-5dof")?);
    KNOBS
        .iter()
        .map(|knob| {
            let mut columns = vec![(1.0, base.clone())];
            for k in FACTORS {
                columns.push((k, finals(find(results, &knob_variant(knob, k))?)));
            }
            columns.sort_by(|a, b| a.0.total_cmp(&b.0));
            let q = |p: f64| columns.iter().map(|(_, e)| quantile(e, p)).collect();
            Ok(SensitivityRow {
                label: knob.name.into(),
                factors: columns.iter().map(|c| c.0).collect(),
                median: q(0.5),
                p10: q(0.1),
                p90: q(0.9),
            })
        })
        .collect()
}

/// The learning-curve panels of the suite (fig. 4): rules and sharing, eq. (5) and the output
/// rates, other bodies. `band` makes one curve of a variant.
pub fn curve_panels(
    results: &[VariantResult],
    band: &dyn Fn(&VariantResult) -> figures::Band,
) -> anyhow::Result<Vec<CurvePanel>> {
    let panel = |title: &str, names: &[&str]| -> anyhow::Result<CurvePanel> {
        Ok(CurvePanel {
            title: title.into(),
            bands: names
                .iter()
                .map(|n| find(results, n).map(band))
                .collect::<anyhow::Result<_>>()?,
            markers: Vec::new(),
        })
    };
    let mut bodies = vec!["new-5dof"];
    bodies.extend(BODIES.iter().map(|b| b.0));
    Ok(vec![
        panel(
            "rules and sharing (C8, C9)",
            &["new-5dof", "old-5dof", "old-3dof", "new-5dof-a-winner-only"],
        )?,
        panel(
            "eq. (5) readings, output rates",
            &[
                "new-5dof",
                "new-5dof-eq5-printed",
                "new-5dof-eq5-full",
                "new-5dof-shared-rates",
            ],
        )?,
        panel("other bodies", &bodies)?,
    ])
}

/// The drift panels (fig. 5), one per drift, learning on vs frozen; `band` makes one curve of a
/// variant from a trial on.
pub fn drift_panels(
    results: &[VariantResult],
    band: &dyn Fn(&VariantResult, usize) -> figures::Band,
) -> anyhow::Result<Vec<CurvePanel>> {
    DRIFTS
        .chunks(2)
        .zip([
            "camera turns 5 degrees (C10a, b)",
            "base rises 2% of L (C10c, d)",
        ])
        .map(|(pair, title)| {
            let first = find(results, pair[0].0)?;
            let drift = first.variant.setup.config.drift.expect("a drift variant");
            let from = drift.from_trial as usize;
            let shown = from.saturating_sub(2000);
            Ok(CurvePanel {
                title: title.into(),
                bands: pair
                    .iter()
                    .map(|(n, _, _)| find(results, n).map(|r| band(r, shown)))
                    .collect::<anyhow::Result<_>>()?,
                markers: vec![
                    (from as f64, "drift starts".into()),
                    ((from + drift.over_trials as usize) as f64, "ends".into()),
                ],
            })
        })
        .collect()
}

/// The suite's section of `report.md`: what each variant changes, its final error and trials to
/// 1%, the sensitivity table and the drift measures.
pub fn report(results: &[VariantResult]) -> anyhow::Result<String> {
    let mut s = String::new();
    let _ = writeln!(s, "## Ablations\n");
    let _ = writeln!(
        s,
        "The baselines are `new-5dof` and `old-5dof` (`redundant-5dof.toml`, new and old rule) \
         and `old-3dof` (`three-link.toml`, old rule); every other variant is `new-5dof` with the \
         one change named. No verdicts except the claims above. Final error: the mean over a seed's last 100 trials; median \
         [10%, 90%] over seeds. Trials to 1%: the first trial whose spec §4 window is at most 1%.\n"
    );
    let _ = writeln!(
        s,
        "| variant | change | final error | trials to 1%: median [10%, 90%] | seeds reaching 1% |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    let mut names = vec![
        "new-5dof",
        "old-5dof",
        "old-3dof",
        "new-5dof-a-winner-only",
        "new-5dof-eq5-printed",
        "new-5dof-eq5-full",
        "new-5dof-shared-rates",
    ];
    names.extend(BODIES.iter().map(|b| b.0));
    for name in names {
        let r = find(results, name)?;
        let f = finals(r);
        let to = trials_to_level_per_seed(r);
        let _ = writeln!(
            s,
            "| {name} | {} | {} [{}, {}] | {} [{}, {}] | {}/{} |",
            if r.variant.change.is_empty() {
                "(the rule named)"
            } else {
                &r.variant.change
            },
            pct(median(&f)),
            pct(quantile(&f, 0.1)),
            pct(quantile(&f, 0.9)),
            crate::report::trials(median(&to)),
            crate::report::trials(quantile(&to, 0.1)),
            crate::report::trials(quantile(&to, 0.9)),
            to.iter().filter(|t| t.is_finite()).count(),
            to.len()
        );
    }

    let _ = writeln!(s, "\n### Sensitivity\n");
    let _ = writeln!(
        s,
        "Final error, median [10%, 90%] over seeds, and the seeds whose final error is below 1%; \
         each parameter scaled alone (1x = `new-5dof`).\n"
    );
    let _ = writeln!(s, "| parameter | 0.5x | 1x | 2x |");
    let _ = writeln!(s, "|---|---|---|---|");
    let below = |name: &str| -> anyhow::Result<String> {
        let f = finals(find(results, name)?);
        let n = f.iter().filter(|&&e| e < LEVEL).count();
        Ok(format!("{n}/{}", f.len()))
    };
    for (knob, row) in KNOBS.iter().zip(sensitivity_rows(results)?) {
        let _ = write!(s, "| `{}` |", knob.field);
        for (k, &factor) in row.factors.iter().enumerate() {
            let name = if factor == 1.0 {
                "new-5dof".to_owned()
            } else {
                knob_variant(knob, factor)
            };
            let _ = write!(
                s,
                " {} [{}, {}], {} below 1% |",
                pct(row.median[k]),
                pct(row.p10[k]),
                pct(row.p90[k]),
                below(&name)?
            );
        }
        let _ = writeln!(s);
    }

    let _ = writeln!(s, "\n### Slow miscalibration (C10)\n");
    let _ = writeln!(
        s,
        "Mean error over the 1000 trials before the drift and over the drift's last 1000 trials \
         (fewer where the drift is shorter), median [10%, 90%] over seeds. A frozen map only \
         reaches from the drift's start on (the counters below do not count those trials).\n"
    );
    let _ = writeln!(s, "| variant | change | before | last 1000 | ratio |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (name, file, _) in DRIFTS {
        let r = find(results, name)?;
        let drift = r.variant.setup.config.drift.expect("a drift variant");
        let (before, last): (Vec<f64>, Vec<f64>) = r
            .seeds
            .iter()
            .map(|x| drift_errors(&x.errors, &drift))
            .unzip();
        let ratios: Vec<f64> = last.iter().zip(&before).map(|(l, b)| l / b).collect();
        let band = |xs: &[f64], f: &dyn Fn(f64) -> String| {
            format!(
                "{} [{}, {}]",
                f(median(xs)),
                f(quantile(xs, 0.1)),
                f(quantile(xs, 0.9))
            )
        };
        let _ = writeln!(
            s,
            "| {name} | `{file}`{} | {} | {} | {} |",
            if r.variant.change.is_empty() {
                String::new()
            } else {
                format!(", {}", r.variant.change)
            },
            band(&before, &pct),
            band(&last, &pct),
            band(&ratios, &|x| format!("{x:.2}"))
        );
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_of_never() {
        let inf = f64::INFINITY;
        // Both never: a tie, which fails "fewer trials" (< 1) and "half the trials" (<= 0.5).
        assert_eq!(trials_ratio(inf, inf), 1.0);
        assert!(!Direction::Below.passes(trials_ratio(inf, inf), 1.0));
        assert_eq!(trials_ratio(100.0, inf), 0.0);
        assert_eq!(trials_ratio(inf, 100.0), inf);
        assert_eq!(trials_ratio(50.0, 100.0), 0.5);
        // Two infinite spreads cannot be compared.
        assert!(spread_ratio(inf, inf).is_nan());
        assert_eq!(spread_ratio(10.0, inf), 0.0);
    }

    #[test]
    fn spread_by_hand() {
        let xs: Vec<f64> = (0..11).map(|k| f64::from(k) * 10.0).collect();
        assert_eq!(spread(&xs), 80.0);
        let mut never = xs.clone();
        never[10] = f64::INFINITY;
        never[9] = f64::INFINITY;
        assert!(spread(&never).is_infinite());
    }

    #[test]
    fn drift_windows() {
        let drift = Drift {
            from_trial: 2000,
            over_trials: 1500,
            camera: crate::config::Eye::Left,
            camera_turn_deg: 5.0,
            base_height_fraction: 0.0,
            freeze: false,
        };
        let mut e = vec![1.0; 4000];
        e[2500..3500].fill(3.0);
        assert_eq!(drift_errors(&e, &drift), (1.0, 3.0));
        e[1000] = 7.0;
        assert_eq!(drift_errors(&e, &drift).0, 1.006);
    }

    #[test]
    fn knobs_scale_one_field() {
        let base = LearningParams::paper_default();
        for knob in &KNOBS {
            let mut p = base.clone();
            let v = (knob.scale)(&mut p, 2.0);
            assert_ne!(p, base, "{}", knob.name);
            let mut back = p.clone();
            assert_eq!((knob.scale)(&mut back, 0.5) * 2.0, v);
            assert_eq!(back, base, "{} scales exactly one field", knob.name);
        }
    }
}
