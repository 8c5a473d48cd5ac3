//! Diagnostics of a map against the world it learns: how well ordered its input lattice is, and
//! how well each neuron's `A_s` inverts the true visuomotor Jacobian `J_v(theta_s) = du/dtheta`.
//! Only `experiments` computes them: the learner never sees the model.
//!
//! A neuron whose `A_s` is right maps a retinal error back to the joint move that undoes it, so
//! `J_v(theta_s) A_s` is the projector onto the 3-D image of space in the 4-D retinal input: its
//! singular values are (1, 1, 1, 0). Eq. (3) never grows the column space of `A_s`; a third
//! singular value near 0 means the neuron has lost a direction of space, which no later eq. (3)
//! step can bring back.

use kinematics::Arm;
use nalgebra::Matrix4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stereo_vision::StereoPair;
use visuomotor::{LearningParams, Network};

use crate::config::Setup;
use crate::measure::landmarks::{EARLY, LATE};
use crate::measure::mean_over;
use crate::run;
use crate::stats::{Spread, quantile};

/// Diagnostics are taken every this many trials.
pub const EVERY: u64 = 100;

/// A neuron's third singular value below this counts as a collapsed direction.
pub const COLLAPSED: f64 = 0.5;

/// The targets the topographic error is measured on (drawn once per run).
pub const ORDER_SAMPLES: usize = 1000;

/// The joint step of the central differences of `J_v`, radians.
const STEP: f64 = 1e-6;

/// `J_v(theta) = du/dtheta` (4 x n, as n columns), by central differences of what the cameras
/// see of the end effector; `None` where a perturbed posture is not seen.
pub fn visuomotor_jacobian(arm: &Arm, eyes: &StereoPair, theta: &[f64]) -> Option<Vec<[f64; 4]>> {
    let mut t = theta.to_vec();
    (0..theta.len())
        .map(|j| {
            t[j] = theta[j] + STEP;
            let plus = eyes.project(arm.end_effector(&t)).ok();
            t[j] = theta[j] - STEP;
            let minus = eyes.project(arm.end_effector(&t)).ok();
            t[j] = theta[j];
            let (p, m) = (plus?, minus?);
            Some(std::array::from_fn(|k| (p[k] - m[k]) / (2.0 * STEP)))
        })
        .collect()
}

/// The singular values of `J_v A_s`, largest first; `a_s` is row-major `n x 4`.
pub fn singular_values(j_v: &[[f64; 4]], a_s: &[f64]) -> [f64; 4] {
    let m = Matrix4::from_fn(|r, c| {
        j_v.iter()
            .zip(a_s.chunks_exact(4))
            .map(|(col, row)| col[r] * row[c])
            .sum::<f64>()
    });
    let mut sv: [f64; 4] = m.singular_values().into();
    sv.sort_by(|a, b| b.total_cmp(a));
    sv
}

/// One sample of a run's diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnosis {
    /// Trials run so far.
    pub trial: u64,
    /// The share of sample inputs whose best and second-best neurons are not lattice neighbours.
    pub topographic_error: f64,
    /// The medians over neurons of the first and second singular values of `J_v(theta_s) A_s`
    /// (ideally 1).
    pub sigma12_median: [f64; 2],
    /// The median over neurons of the third singular value of `J_v(theta_s) A_s` (ideally 1).
    pub sigma3_median: f64,
    /// The 10% quantile of the same.
    pub sigma3_p10: f64,
    /// The share of neurons whose third singular value is below [`COLLAPSED`] (unseen postures
    /// count as collapsed: their `A_s` is of no use).
    pub collapsed: f64,
    /// The mean error after the fine move over the last [`EVERY`] trials, fraction of D.
    pub error: f64,
    /// The mean error after the gross move over the same trials.
    pub error_gross: f64,
}

/// The map's order (topographic error on `samples`) and, per neuron, the singular values of
/// `J_v(theta_s) A_s` against `arm` and `eyes` (all 0 where `theta_s` is not seen).
pub fn diagnose(
    arm: &Arm,
    eyes: &StereoPair,
    lattice: &som_lattice::Lattice,
    net: &Network,
    samples: &[[f64; 4]],
) -> (f64, Vec<[f64; 4]>) {
    let order = som_lattice::order::topographic_error(lattice, net.ws(), samples);
    let sv = (0..net.node_count())
        .map(|s| {
            visuomotor_jacobian(arm, eyes, net.theta(s))
                .map_or([0.0; 4], |j| singular_values(&j, net.a(s)))
        })
        .collect();
    (order, sv)
}

/// The images of [`ORDER_SAMPLES`] targets, the same for every diagnosis of a seed's run: a
/// stream of their own (2), so that they draw nothing from the run's streams.
pub fn order_samples(setup: &Setup, seed: u64, eyes: &StereoPair) -> Vec<[f64; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(2);
    (0..ORDER_SAMPLES)
        .filter_map(|_| eyes.project(setup.config.work_space.sample(&mut rng)).ok())
        .collect()
}

/// A [`Diagnosis`] after `trial` trials from [`diagnose`]'s results and the run's per-trial
/// errors so far.
pub fn summarise(
    trial: u64,
    order: f64,
    sv: &[[f64; 4]],
    errors: &[f64],
    errors_gross: &[f64],
) -> Diagnosis {
    let lo = errors.len().saturating_sub(EVERY as usize);
    let nth = |k: usize| sv.iter().map(|s| s[k]).collect::<Vec<f64>>();
    let sigma3 = nth(2);
    let sigma3 = &sigma3[..];
    let sigma3_spread = Spread::of(sigma3);
    Diagnosis {
        trial,
        topographic_error: order,
        sigma12_median: [quantile(&nth(0), 0.5), quantile(&nth(1), 0.5)],
        sigma3_median: sigma3_spread.median,
        sigma3_p10: sigma3_spread.p10,
        collapsed: sigma3.iter().filter(|&&x| x < COLLAPSED).count() as f64 / sigma3.len() as f64,
        error: mean_over(errors, lo, errors.len()),
        error_gross: mean_over(errors_gross, lo, errors_gross.len()),
    }
}

/// The diagnosis of a finished run's trained map, in the world of its last trial (what `vmc
/// train` reports for an unconverged map and the robustness suite tables).
pub fn of_run(setup: &Setup, run: &run::Run) -> Diagnosis {
    let trials = run.errors.len() as u64;
    let t = trials.saturating_sub(1);
    let (arm, eyes) = (setup.arm_at(t), setup.eyes_at(t));
    let samples = order_samples(setup, run.seed, &eyes);
    let (order, sv) = diagnose(&arm, &eyes, &setup.lattice, &run.trained, &samples);
    summarise(trials, order, &sv, &run.errors, &run.errors_gross)
}

/// Trains a fresh network with [`run::train_observed`] (the same map, targets and errors as
/// [`run::train`]) and diagnoses it every [`EVERY`] trials and after the last, in the world of
/// that trial. Returns the diagnoses and the run.
pub fn trace(
    setup: &Setup,
    params: LearningParams,
    seed: u64,
    trials: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<Diagnosis>, run::Run), visuomotor::VisuomotorError> {
    trace_observed(setup, params, seed, trials, progress, |_| {})
}

/// [`trace`], also calling `also(step)` after every trial (`vmc train --diagnostics
/// --snapshots` takes its snapshots so).
pub fn trace_observed(
    setup: &Setup,
    params: LearningParams,
    seed: u64,
    trials: u64,
    progress: &(dyn Fn(u64) + Sync),
    mut also: impl FnMut(&run::Step<'_>),
) -> Result<(Vec<Diagnosis>, run::Run), visuomotor::VisuomotorError> {
    let mut out = Vec::new();
    let mut samples = order_samples(setup, seed, &setup.eyes);
    let observe = |step: &run::Step<'_>, errors: &[f64], gross: &[f64]| {
        if setup.world_changes_at(step.t) {
            samples = order_samples(setup, seed, &setup.eyes_at(step.t));
        }
        let done = step.t + 1;
        if done.is_multiple_of(EVERY) || done == trials {
            let (arm, eyes) = (setup.arm_at(step.t), setup.eyes_at(step.t));
            let (order, sv) = diagnose(&arm, &eyes, &setup.lattice, step.net, &samples);
            out.push(summarise(done, order, &sv, errors, gross));
        }
        also(step);
    };
    let run = run::train_observed(setup, params, seed, trials, progress, observe)?;
    Ok((out, run))
}

/// `diagnostics.csv`: one row per seed and [`Diagnosis`].
pub fn write_csv<'a>(
    w: impl std::io::Write,
    rows: impl IntoIterator<Item = (u64, &'a Diagnosis)>,
) -> std::io::Result<()> {
    let mut csv = csv::Writer::from_writer(w);
    csv.write_record([
        "seed",
        "trial",
        "topographic_error",
        "sigma1_median",
        "sigma2_median",
        "sigma3_median",
        "sigma3_p10",
        "collapsed",
        "error",
        "error_gross",
    ])?;
    for (seed, d) in rows {
        csv.write_record([
            seed.to_string(),
            d.trial.to_string(),
            d.topographic_error.to_string(),
            d.sigma12_median[0].to_string(),
            d.sigma12_median[1].to_string(),
            d.sigma3_median.to_string(),
            d.sigma3_p10.to_string(),
            d.collapsed.to_string(),
            d.error.to_string(),
            d.error_gross.to_string(),
        ])?;
    }
    csv.flush()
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

/// The verdict `vmc train` keeps with a map: converged when the final error (the mean of the
/// last 100 trials) is at most [`LEVEL`](crate::measure::LEVEL), else with the [`cause`] of
/// its diagnosis. None when the final error is not a number (no target seen at the end).
pub fn verdict(setup: &Setup, run: &run::Run) -> Option<visuomotor::Verdict> {
    let level = crate::measure::LEVEL;
    let last = crate::measure::final_error(&run.errors);
    if !last.is_finite() {
        return None;
    }
    let converged = last <= level;
    Some(visuomotor::Verdict {
        converged,
        final_error: last,
        level,
        cause: (!converged).then(|| cause(&of_run(setup, run))),
    })
}

/// What the last diagnosis of a run that did not converge points at, in words. The map's order
/// is reported, not judged: the topographic error is 0.23-0.34 on converging and failing seeds
/// alike (seeds 0..49, docs/reproduction/README.md), so no level of it separates them.
pub fn cause(d: &Diagnosis) -> String {
    if d.collapsed >= 0.1 {
        format!(
            "A_s has lost a direction of space on {:.0}% of the neurons (third singular value of \
             J_v A_s below {COLLAPSED}; eq. (3) cannot restore it)",
            100.0 * d.collapsed
        )
    } else {
        format!(
            "no collapsed A_s ({:.0}% of neurons) explains it; gross-move error {:.2}% of D, \
             topographic error {:.0}%",
            100.0 * d.collapsed,
            100.0 * d.error_gross,
            100.0 * d.topographic_error
        )
    }
}

/// One seed of a diagnosis study: its trace, whether it converged and why not.
#[derive(Clone, Debug)]
pub struct SeedVerdict {
    /// The seed.
    pub seed: u64,
    /// Whether the final error (the mean of the last 100 trials) is at most [`LEVEL`](crate::measure::LEVEL).
    pub converged: bool,
    /// The first diagnosed trial at which the median neuron's third singular value reached
    /// [`COLLAPSED`]: when the map gained its third direction (None: never).
    pub acquired: Option<u64>,
    /// The diagnoses, every [`EVERY`] trials.
    pub trace: Vec<Diagnosis>,
    /// The error (spec §4 window) at the paper's landmark trials 200 and 6000.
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
#[cfg(feature = "cli")]
pub fn study(
    setup: &Setup,
    seeds: &[u64],
) -> Result<Vec<SeedVerdict>, visuomotor::VisuomotorError> {
    use crate::measure::{LEVEL, error_at};
    use rayon::prelude::*;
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
        crate::stats::median(
            &verdicts
                .iter()
                .map(|v| v.at_landmarks[k])
                .collect::<Vec<_>>(),
        )
    };
    let _ = writeln!(
        s,
        "Median final error {}; median error at t={EARLY} {} and at t={LATE} {} (spec §4 window).\n",
        crate::format::pct(crate::stats::median(&finals)),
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
#[cfg(feature = "cli")]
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
                100.0 * crate::measure::LEVEL,
                format!("{} of D", crate::format::level()),
            )],
            kinds,
        },
    ];
    Some(figures::traces(&panels))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn the_pseudo_inverse_of_j_v_is_the_ideal_a() {
        let arm = Arm::paper_five_joint();
        let eyes = StereoPair::paper_default();
        let theta = [0.1, 0.5, -0.4, -0.5, -0.3];
        let j = visuomotor_jacobian(&arm, &eyes, &theta).expect("seen");
        // Against the analytic arm Jacobian: each column is du/dx times dx/dtheta_j.
        let x = arm.end_effector(&theta);
        let cols = arm.jacobian(&theta);
        let h = 1e-6;
        let du_dx: Vec<[f64; 4]> = [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z]
            .iter()
            .map(|&e| {
                let (p, m) = (
                    eyes.project(x + h * e).unwrap(),
                    eyes.project(x - h * e).unwrap(),
                );
                std::array::from_fn(|k| (p[k] - m[k]) / (2.0 * h))
            })
            .collect();
        for (jc, c) in j.iter().zip(&cols) {
            for k in 0..4 {
                let want = du_dx[0][k] * c.x + du_dx[1][k] * c.y + du_dx[2][k] * c.z;
                assert!((jc[k] - want).abs() < 1e-5 * want.abs().max(1.0), "{k}");
            }
        }
        // A = J_v^+ (n x 4): J_v A is the projector onto J_v's 3-D column space.
        let jm = DMatrix::from_fn(4, 5, |r, c| j[c][r]);
        // J_v has rank 3 (a point has three coordinates); below 1e-6 is difference noise.
        let pinv = jm.pseudo_inverse(1e-6).unwrap();
        let a: Vec<f64> = (0..5)
            .flat_map(|r| (0..4).map(move |c| (r, c)))
            .map(|(r, c)| pinv[(r, c)])
            .collect();
        let sv = singular_values(&j, &a);
        for (got, want) in sv.iter().zip([1.0, 1.0, 1.0, 0.0]) {
            assert!((got - want).abs() < 1e-6, "{sv:?}");
        }
        // Scaling A by 0.1 scales every singular value.
        let small: Vec<f64> = a.iter().map(|x| 0.1 * x).collect();
        assert!((singular_values(&j, &small)[2] - 0.1).abs() < 1e-6);
    }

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
