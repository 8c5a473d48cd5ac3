//! Diagnostics of a map against the world it learns: how well ordered its input lattice is, and
//! how well each neuron's `A_s` inverts the true visuomotor Jacobian `J_v(theta_s) = du/dtheta`.
//! Only `experiments` computes them: the learner never sees the model.
//!
//! A neuron whose `A_s` is right maps a retinal error back to the joint move that undoes it, so
//! `J_v(theta_s) A_s` is the projector onto the 3-D image of space in the 4-D retinal input: its
//! singular values are (1, 1, 1, 0). Eq. (3) never grows the column space of `A_s`; a third
//! singular value near 0 means the neuron has lost a direction of space, which no later eq. (3)
//! step can bring back.

use std::convert::Infallible;
use std::ops::ControlFlow;

use kinematics::Arm;
use nalgebra::Matrix4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stereo_vision::StereoPair;
use visuomotor::{LearningParams, Network};

use crate::config::Setup;
use crate::measure::mean_over;
use crate::stats::{Spread, quantile};
use crate::test_protocol::TestCurve;
use crate::training;

/// Diagnostics are taken every this many trials.
pub const EVERY: u64 = 100;

/// A neuron's third singular value below this counts as a collapsed direction.
pub const COLLAPSED: f64 = 0.5;

/// The targets the topographic error is measured on (drawn once per run).
pub(crate) const ORDER_SAMPLES: usize = 1000;

/// The joint step of the central differences of `J_v`, radians.
const STEP: f64 = 1e-6;

/// `J_v(theta) = du/dtheta` (4 x n, as n columns), by central differences of what the cameras
/// see of the end effector; `None` where a perturbed posture is not seen.
pub(crate) fn visuomotor_jacobian(
    arm: &Arm,
    eyes: &StereoPair,
    theta: &[f64],
) -> Option<Vec<[f64; 4]>> {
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
pub(crate) fn singular_values(j_v: &[[f64; 4]], a_s: &[f64]) -> [f64; 4] {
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
    // A whitening map sees `T (u - m)`: its order is measured, and its `A_s` multiplied, in
    // those coordinates (`T J_v`: the mean drops out of a derivative).
    let seen: Vec<[f64; 4]> = samples.iter().map(|u| net.as_seen(u)).collect();
    let order = som_lattice::order::topographic_error(lattice, net.ws(), &seen);
    let origin = net.as_seen(&[0.0; 4]);
    let linear = |col: [f64; 4]| {
        let x = net.as_seen(&col);
        std::array::from_fn(|k| x[k] - origin[k])
    };
    let sv = (0..net.node_count())
        .map(|s| {
            visuomotor_jacobian(arm, eyes, net.theta(s)).map_or([0.0; 4], |j| {
                let j: Vec<[f64; 4]> = j.into_iter().map(linear).collect();
                singular_values(&j, net.a(s))
            })
        })
        .collect();
    (order, sv)
}

/// The images of [`ORDER_SAMPLES`] targets, the same for every diagnosis of a seed's run: a
/// stream of their own (2), so that they draw nothing from the run's streams.
pub(crate) fn order_samples(setup: &Setup, seed: u64, eyes: &StereoPair) -> Vec<[f64; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(2);
    (0..ORDER_SAMPLES)
        .filter_map(|_| eyes.project(setup.config.work_space.sample(&mut rng)).ok())
        .collect()
}

/// A [`Diagnosis`] after `trial` trials from [`diagnose`]'s results and the run's per-trial
/// errors so far.
pub(crate) fn summarise(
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
pub fn of_run(setup: &Setup, run: &training::Run) -> Diagnosis {
    let trials = run.errors.len() as u64;
    let t = trials.saturating_sub(1);
    let (arm, eyes) = (setup.arm_at(t), setup.eyes_at(t));
    let samples = order_samples(setup, run.seed, &eyes);
    let (order, sv) = diagnose(&arm, &eyes, &setup.lattice, &run.trained, &samples);
    summarise(trials, order, &sv, &run.errors, &run.errors_gross)
}

/// Diagnoses a run as it goes: [`Tracer::observe`] after every trial (from a training
/// observer), every [`EVERY`] trials and after the last, in the world of that trial.
pub(crate) struct Tracer<'s> {
    setup: &'s Setup,
    seed: u64,
    trials: u64,
    samples: Vec<[f64; 4]>,
    out: Vec<Diagnosis>,
}

impl<'s> Tracer<'s> {
    /// A tracer of the run of `seed` over `trials` trials.
    pub fn new(setup: &'s Setup, seed: u64, trials: u64) -> Self {
        Tracer {
            samples: order_samples(setup, seed, &setup.eyes),
            setup,
            seed,
            trials,
            out: Vec::new(),
        }
    }

    /// After a trial, with the run's per-trial errors so far.
    pub fn observe(&mut self, step: &training::Step<'_>, errors: &[f64], gross: &[f64]) {
        let setup = self.setup;
        if setup.world_changes_at(step.t) {
            self.samples = order_samples(setup, self.seed, &setup.eyes_at(step.t));
        }
        let done = step.t + 1;
        if done.is_multiple_of(EVERY) || done == self.trials {
            let (arm, eyes) = (setup.arm_at(step.t), setup.eyes_at(step.t));
            let (order, sv) = diagnose(&arm, &eyes, &setup.lattice, step.net, &self.samples);
            self.out.push(summarise(done, order, &sv, errors, gross));
        }
    }

    /// The diagnoses taken.
    pub fn finish(self) -> Vec<Diagnosis> {
        self.out
    }
}

/// Trains a fresh network with [`training::train_with`] (the same map, targets and errors as
/// [`training::train`]), diagnosed by a `Tracer`. Returns the diagnoses and the run.
pub fn trace(
    setup: &Setup,
    params: LearningParams,
    seed: u64,
    trials: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<Diagnosis>, training::Run), visuomotor::VisuomotorError> {
    let mut tracer = Tracer::new(setup, seed, trials);
    let run = training::train_with(setup, params, seed, trials, |step, e, g| {
        tracer.observe(step, e, g);
        training::report_progress(step, trials, progress);
        ControlFlow::<Infallible>::Continue(())
    })?;
    let ControlFlow::Continue(run) = run;
    Ok((tracer.finish(), run))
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

/// The verdict `vmc train` keeps with a map, judged on what the map does: converged when its
/// median test error after one correction at the last checkpoint (held-out targets, learning
/// off: [`crate::test_protocol`]) is at most [`LEVEL`](crate::measure::LEVEL) of `D`, else with
/// the [`cause`] of its diagnosis. Without a test curve, judged on the training error (the mean
/// of the last 100 trials), which under exploration noise overstates the map's error. None when
/// the error is not a number (no target seen).
pub fn verdict(
    setup: &Setup,
    run: &training::Run,
    test: Option<&TestCurve>,
) -> Option<visuomotor::Verdict> {
    let d = setup.config.work_space.linear_dimension();
    let mut level = crate::measure::LEVEL;
    let (error, measured_as) = match test.and_then(TestCurve::last) {
        Some(c) => (
            c.at(1).median_m / d,
            format!(
                "median test error after one correction ({} held-out targets, learning off)",
                crate::test_protocol::TARGETS
            ),
        ),
        None => (
            crate::measure::final_error(&run.errors),
            "mean training error of the last 100 trials".to_owned(),
        ),
    };
    if !error.is_finite() {
        return None;
    }
    // Cameras with pixels cannot do better than their limit: a map within 1.5 x of what the
    // true-Jacobian servo gets from them (one step) has learnt what they allow.
    if let Some(limit) = test.and_then(|t| t.limits.last()) {
        level = level.max(NOISE_MARGIN * limit.at(1).median_m / d);
    }
    let converged = error <= level;
    Some(visuomotor::Verdict {
        converged,
        final_error: error,
        level,
        cause: (!converged).then(|| cause(&of_run(setup, run))),
        measured_as: Some(measured_as),
    })
}

/// How far above the cameras' limit (after one step) a map of cameras with pixels still counts
/// as converged.
pub const NOISE_MARGIN: f64 = 1.5;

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
}
