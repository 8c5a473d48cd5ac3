//! `vmc diagnose`: many seeds of a setup diagnosed against the model they learn, in parallel,
//! with a verdict per seed (converged, or why not), a table and a figure.

use crate::measures::landmarks::{EARLY, LATE};
use rayon::prelude::*;
use runs::config::Setup;
use runs::diagnose::{COLLAPSED, Diagnosis, trace, write_csv};

/// One seed of a diagnosis study: its trace, whether it converged and why not.
#[derive(Clone, Debug)]
pub struct SeedVerdict {
    /// The seed.
    pub seed: u64,
    /// Whether the final error (the mean of the last 100 trials) is at most [`LEVEL`](runs::measure::LEVEL).
    pub converged: bool,
    /// The first diagnosed trial at which the median neuron's third singular value reached
    /// [`COLLAPSED`]: when the map gained its third direction (None: never).
    pub acquired: Option<u64>,
    /// The diagnoses, every [`EVERY`](runs::diagnose::EVERY) trials.
    pub trace: Vec<Diagnosis>,
    /// The error (the windowed error of method.md) at the paper's landmark trials 200 and 6000.
    pub at_landmarks: [f64; 2],
}

impl SeedVerdict {
    /// The last diagnosis.
    pub fn last(&self) -> &Diagnosis {
        self.trace.last().expect("at least one trial")
    }

    /// Why the seed did not converge, in a few words (None if it did).
    pub fn mechanism(&self) -> Option<&'static str> {
        match (self.converged, self.acquired) {
            (true, _) => None,
            (false, None) => Some("never gains a third direction"),
            (false, Some(_)) if self.last().collapsed >= 0.1 => {
                Some("loses the third direction on part of the lattice")
            }
            (false, Some(_)) => Some("other (no collapse)"),
        }
    }
}

/// Diagnoses every seed of `seeds` ([`trace`], in parallel, in seed order).
pub fn study(
    setup: &Setup,
    seeds: &[u64],
) -> Result<Vec<SeedVerdict>, visuomotor::VisuomotorError> {
    use runs::measure::{LEVEL, error_at};
    seeds
        .par_iter()
        .map(|&seed| {
            let (trace, run) = trace(
                setup,
                setup.config.learning.clone(),
                seed,
                setup.config.trials,
                &|_| (),
            )?;
            let last = trace
                .last()
                .copied()
                .expect("a config has at least one trial");
            let at_landmarks = [EARLY, LATE].map(|t| error_at(&run.errors, t));
            Ok(SeedVerdict {
                seed,
                converged: last.error <= LEVEL,
                acquired: trace
                    .iter()
                    .find(|d| d.sigma3_median >= COLLAPSED)
                    .map(|d| d.trial),
                trace,
                at_landmarks,
            })
        })
        .collect()
}

/// The study as a Markdown table, a row per seed, then a count per mechanism.
pub fn verdict_table(verdicts: &[SeedVerdict]) -> String {
    use std::fmt::Write;
    let mut s = String::from(
        "| seed | final error | converged | third direction from trial | collapsed neurons | median sigma3 | topographic error | why not |\n|---|---|---|---|---|---|---|---|\n",
    );
    for v in verdicts {
        let d = v.last();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.0}% | {:.3} | {:.3} | {} |",
            v.seed,
            crate::format::pct(d.error),
            if v.converged { "yes" } else { "**no**" },
            v.acquired.map_or("never".into(), |t| t.to_string()),
            100.0 * d.collapsed,
            d.sigma3_median,
            d.topographic_error,
            v.mechanism().unwrap_or("")
        );
    }
    let converged = verdicts.iter().filter(|v| v.converged).count();
    let _ = writeln!(s, "\n{converged} of {} seeds converge.", verdicts.len());
    let finals: Vec<f64> = verdicts.iter().map(|v| v.last().error).collect();
    let at = |k: usize| {
        runs::stats::median(
            &verdicts
                .iter()
                .map(|v| v.at_landmarks[k])
                .collect::<Vec<_>>(),
        )
    };
    let _ = writeln!(
        s,
        "Median final error {}; median error at t={EARLY} {} and at t={LATE} {} (the windowed error of method.md).\n",
        crate::format::pct(runs::stats::median(&finals)),
        crate::format::pct(at(0)),
        crate::format::pct(at(1))
    );
    for m in [
        "never gains a third direction",
        "loses the third direction on part of the lattice",
        "other (no collapse)",
    ] {
        let n = verdicts.iter().filter(|v| v.mechanism() == Some(m)).count();
        if n > 0 {
            let seeds: Vec<String> = verdicts
                .iter()
                .filter(|v| v.mechanism() == Some(m))
                .map(|v| v.seed.to_string())
                .collect();
            let _ = writeln!(s, "- {m}: {n} (seeds {})", seeds.join(", "));
        }
    }
    s
}

/// The diagnosis figure: the lowest converging and the lowest failing seed of a study (solid
/// and dashed), their singular values of `J_v A_s`, collapsed share and errors over trials.
/// None when the study has no seed of one kind.
pub fn figure(verdicts: &[SeedVerdict]) -> Option<Result<String, figures::FigureError>> {
    use figures::{Line, Scale, TracePanel};
    let good = verdicts.iter().find(|v| v.converged)?;
    let bad = verdicts.iter().find(|v| !v.converged)?;
    let lines = |label: &str, f: &dyn Fn(&Diagnosis) -> f64| {
        [(good, false), (bad, true)].map(|(v, dashed)| Line {
            label: label.into(),
            trials: v.trace.iter().map(|d| d.trial as f64).collect(),
            values: v.trace.iter().map(f).collect(),
            dashed,
        })
    };
    let kinds = Some((
        format!("seed {} (converges)", good.seed),
        format!("seed {} (fails)", bad.seed),
    ));
    let panels = [
        TracePanel {
            title: "singular values of J_v A_s (median neuron)".into(),
            y_desc: "singular value (ideally 1, 1, 1)".into(),
            scale: Scale::Linear { lo: 0.0, hi: 1.3 },
            lines: [
                lines("sigma1", &|d| d.sigma12_median[0]),
                lines("sigma2", &|d| d.sigma12_median[1]),
                lines("sigma3", &|d| d.sigma3_median),
            ]
            .concat(),
            references: vec![(COLLAPSED, "collapsed below".into())],
            kinds: kinds.clone(),
        },
        TracePanel {
            title: "neurons that lost a direction".into(),
            y_desc: format!("share with sigma3 < {COLLAPSED}"),
            scale: Scale::Linear { lo: 0.0, hi: 1.0 },
            lines: lines("collapsed", &|d| d.collapsed).to_vec(),
            references: Vec::new(),
            kinds: kinds.clone(),
        },
        TracePanel {
            title: "error over the last 100 trials".into(),
            y_desc: "error (% of D)".into(),
            scale: Scale::Log,
            lines: [
                lines("fine move", &|d| 100.0 * d.error),
                lines("gross move", &|d| 100.0 * d.error_gross),
            ]
            .concat(),
            references: vec![(
                100.0 * runs::measure::LEVEL,
                format!("{} of D", crate::format::level()),
            )],
            kinds,
        },
    ];
    Some(figures::traces(&panels))
}

/// [`write_csv`] for every seed of a study.
pub fn write_study_csv(w: impl std::io::Write, verdicts: &[SeedVerdict]) -> std::io::Result<()> {
    write_csv(
        w,
        verdicts
            .iter()
            .flat_map(|v| v.trace.iter().map(move |d| (v.seed, d))),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figure_shows_one_converging_and_one_failing_seed() {
        let d = |trial, s3: f64, error| Diagnosis {
            trial,
            topographic_error: 0.3,
            sigma12_median: [1.0, 1.0],
            sigma3_median: s3,
            sigma3_p10: s3 / 2.0,
            collapsed: if s3 < COLLAPSED { 1.0 } else { 0.0 },
            error,
            error_gross: 2.0 * error,
        };
        let v = |seed, converged, s3| SeedVerdict {
            seed,
            converged,
            acquired: None,
            trace: vec![
                d(100, s3, 0.2),
                d(200, s3, if converged { 0.005 } else { 0.1 }),
            ],
            at_landmarks: [0.05, 0.01],
        };
        assert!(figure(&[v(0, true, 0.9)]).is_none(), "no failing seed");
        let svg = figure(&[v(3, false, 0.05), v(4, true, 0.9)])
            .unwrap()
            .unwrap();
        assert!(svg.contains("seed 4 (converges)") && svg.contains("seed 3 (fails)"));
        assert!(svg.trim_end().ends_with("</svg>"));
        let table = verdict_table(&[v(3, false, 0.05), v(4, true, 0.9)]);
        assert!(table.contains("1 of 2 seeds converge."), "{table}");
        assert!(table.contains("median error at t=200 5.000%"), "{table}");
        assert!(
            table.contains("never gains a third direction: 1 (seeds 3)"),
            "{table}"
        );
    }
}
