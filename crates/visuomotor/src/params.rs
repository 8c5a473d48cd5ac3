//! Learning parameters: the rule, the reading of eq. (5), the schedules and the initial scale of `A`.

use serde::{Deserialize, Serialize};
use som_lattice::Schedule;

use crate::VisuomotorError;

/// Which learning rule drives the trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// The paper's improved rule: fine move `A_s (u - v_i)` (eq. 1), eqs. (3)-(6).
    New,
    /// The predecessors' rule (\[9,10,13\]; `docs/method.md`): fine move `A_s (u - w_s)`, blind to `v_i`.
    Old,
}

/// The three readings of eq. (5) (`docs/method.md`, *The equations*).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Eq5Reading {
    /// `theta* = theta_s + A_s_new (w_s - v_i)`: what the sentence before eq. (5) derives (default).
    Derived,
    /// `theta* = theta_s + A_s_new (w_s - u)`: eq. (5) as printed; never looks at what the cameras saw.
    Printed,
    /// `theta* = theta_s + A_s_new (u - v_i) + A_s_new (w_s - v_f)`: the same estimate without assuming `v_f = u`.
    Full,
}

/// How far a trial's learning step reaches over the lattice.
///
/// Serialised as `{ mode = "exact" }` or `{ mode = "truncated", cutoff = 1e-3 }`; a config or map
/// file without the field means [`Neighbourhood::Exact`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Neighbourhood {
    /// Every neuron learns with its `h_rs` and `h'_rs`, as in the paper (the default). Neurons are
    /// skipped only where skipping provably changes no bit, so results are exactly those of the
    /// plain update.
    #[default]
    Exact,
    /// Neurons whose `h'_rs` is below `cutoff` skip eqs. (4) and (6), and neurons whose `h_rs` is
    /// below it skip the Kohonen step (`h` is relative to the winner's, `h_ss = 1`). Faster while
    /// the neighbourhoods are wide; not the paper's update. `docs/performance.md` measures both
    /// effects.
    Truncated {
        /// The smallest `h` that is still applied, in `(0, 1)`.
        cutoff: f64,
    },
}

impl Neighbourhood {
    /// Whether this is [`Neighbourhood::Exact`].
    pub fn is_exact(&self) -> bool {
        matches!(self, Neighbourhood::Exact)
    }

    /// The cutoff below which `h` is skipped: 0 for the exact mode.
    pub fn cutoff(&self) -> f64 {
        match *self {
            Neighbourhood::Exact => 0.0,
            Neighbourhood::Truncated { cutoff } => cutoff,
        }
    }
}

/// Everything that steers learning. Schedules follow `x(t) = x_i (x_f / x_i)^(t / t_max)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningParams {
    /// The learning rule.
    pub rule: Rule,
    /// The reading of eq. (5) (new rule only).
    pub eq5: Eq5Reading,
    /// `eps` of the Kohonen step for the inputs `w`.
    pub eps: Schedule,
    /// `sigma` of the neighbourhood `h_rs` for the inputs `w`.
    pub sigma: Schedule,
    /// `eps'` of eqs. (4) and (6), for the outputs `A` and `theta`.
    pub eps_out: Schedule,
    /// `sigma'` of the neighbourhood `h'_rs` of eqs. (4) and (6).
    pub sigma_out: Schedule,
    /// The trial at which every schedule reaches its final value (and stays there).
    pub t_max: f64,
    /// Whether `A*` is shared over the neighbourhood (eq. 4) or given to the winner alone.
    pub share_a: bool,
    /// Half width of the uniform distribution of the initial entries of `A` (radians per retina unit).
    pub a_init_scale: f64,
    /// `|dv|` below which eq. (3) is skipped (retina units): it would divide by (near) zero.
    pub dv_min: f64,
    /// Exact (every neuron, the default) or truncated neighbourhood. Absent from a file means
    /// exact, and the exact mode is not written, so older files and outputs keep their bytes.
    #[serde(default, skip_serializing_if = "Neighbourhood::is_exact")]
    pub neighbourhood: Neighbourhood,
    /// Remedies for seeds that stay unconverged under the paper's rule ([`Remedies`]); none by
    /// default. Absent from a file means none, and none is not written, so older files and
    /// outputs keep their bytes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remedies: Option<Remedies>,
}

/// Remedies for the seeds the paper's rule leaves unconverged: each
/// a named switch, off when absent. None of them is the paper's; with all of them off (or the
/// table absent) a trial is the paper's trial to the bit.
///
/// In a config, `[learning.remedies]` with `seed` and any of `step`, `damping`, `max_fine_move`,
/// `whiten`, `[learning.remedies.exploration]` and `[learning.remedies.probe]`.
///
/// **Randomness.** Exploration and probe noise of trial `t` come from ChaCha8 keyed by
/// `seed` ([`rand::SeedableRng::seed_from_u64`]) on stream `2^63 + t` (so never the streams 0
/// and 1 that the examples and `vmc` use for the initial map and the targets, even when `seed`
/// is the run's seed): no RNG state besides `seed` and
/// the trial counter, so a saved map resumes with exactly the noise it would have drawn, and the
/// caller's RNG (targets, initial map) is never touched. Per trial, the exploration noise is
/// drawn first (n normals), then the probe's (n normals), each normal by Box-Muller from two
/// uniform draws.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Remedies {
    /// The key of the noise streams.
    #[serde(default)]
    pub seed: u64,
    /// (a) Gaussian joint-space noise added to the executed fine move; eq. (3) is then written
    /// for the executed move ([`crate::equations::jacobian_update_executed`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exploration: Option<Exploration>,
    /// (b) A second, learning-only arm movement after the fine move, whose observation feeds
    /// eq. (3) in place of the fine move's; its error is not the trial's error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe: Option<Probe>,
    /// (c) The Widrow-Hoff step of eq. (3), in `(0, 1]` (the paper's optimal step is 1):
    /// `A* = A_s + step (dtheta - A_s dv) dv^T / |dv|^2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// (e) A damping `d` of eq. (3) (retina units):
    /// `A* = A_s + step (dtheta - A_s dv) dv^T / (|dv|^2 + d^2)`; see
    /// [`crate::equations::jacobian_update_executed`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// (d) A trust region on the fine move (radians): `dtheta` is scaled down to this length
    /// when longer (Jägersand-style), and eq. (3) is written for the executed move.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_fine_move: Option<f64>,
    /// (f) Whitening of the retinal input: the learner sees `u' = T (u - m)` in place of every
    /// image `u` (target, end effector, initial `w`), with `T` and `m` estimated from the images
    /// of the map's initial `w` ([`crate::Whitening::estimate`], to the proportions of the
    /// lattice: [`crate::Whitening::lattice_spreads`]) and kept with the map, so that the winner
    /// search and eq. (3) see a poorly observed direction (depth, for cameras close together)
    /// at the scale of the others. Retina-unit values (`damping`, `dv_min`, a correction's
    /// tolerance) and `a_init_scale` are then in whitened units, of about the same size.
    #[serde(default, skip_serializing_if = "is_false")]
    pub whiten: bool,
    /// (g) Lifelong adaptation: a change detector on what the learner observes re-opens, for an
    /// episode, the rates that let the map follow a change of its body or its cameras
    /// ([`Adapt`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adapt: Option<Adapt>,
}

/// Lifelong adaptation: a map that notices that its body or its cameras changed and relearns.
///
/// **The detector** reads only what the learner observes: the miss of the fine move `e = |u -
/// v_f|` and the input map's miss `|u - w_s|` (in the coordinates the learner sees). A fast
/// average of `ln e` (time constant `fast` trials) is compared with a baseline that follows it,
/// falling fast (`baseline_fall` trials) and rising slowly (`baseline_rise`): an episode begins
/// when `exp(fast - baseline)` exceeds `fire` (from trial `from` on, and only once the ratio has
/// been below `calm` since the last episode); a trial's miss counts at most a factor of 10 from
/// the baseline either way, so that one wild reach, or a miss of 0 on a retina of pixels, cannot
/// fire it. The averages start as plain means of the trials seen (up to their time constants),
/// and no episode begins before `baseline_fall` trials and a calm ratio, so a detector switched
/// on for a map trained without it does not fire on its own cold start. It is an eyes episode
/// as well when the fast
/// average of `ln |u - w_s|` rises above its own slow baseline by `eyes`: the targets appear
/// elsewhere, so the input map must move too.
///
/// **An episode** re-opens the output rates `eps'`, `sigma'` to those of trial `reopen_at`
/// (and, for the eyes, the input rates `eps`, `sigma` to those of `reopen_inputs_at`) and
/// spreads the winner's corrections rather than its targets over the neighbourhood:
/// `theta_r += eps' h'_rs (theta* - theta_s)` and `A_r += eps' h'_rs (A* - A_s)`, each `theta_r`
/// clamped into the joint limits. Eq. (6)'s pull toward the winner's absolute `theta*` would blur
/// the map under a wide neighbourhood; a correction moves each neuron as the winner moves. The
/// episode is held open while the ratio stays above `calm`, for at most `hold` trials; then its
/// effective trial advances `anneal` trials a trial until the schedules are back where the real
/// trial has them. The detector's state is kept with the map ([`crate::MapFile`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Adapt {
    /// The first trial the detector may fire on (first learning comes before it).
    pub from: u64,
    /// The time constant of the fast averages, trials.
    pub fast: f64,
    /// The baseline's time constant while the fast average is below it, trials.
    pub baseline_fall: f64,
    /// The baseline's time constant while the fast average is above it, trials.
    pub baseline_rise: f64,
    /// The ratio of the fast average to the baseline that begins an episode (> `calm`).
    pub fire: f64,
    /// The ratio below which an episode calms and the detector re-arms (>= 1).
    pub calm: f64,
    /// The rise of the input map's miss over its baseline that makes an episode an eyes
    /// episode (> 1).
    pub eyes: f64,
    /// The trial whose output rates an episode re-opens.
    pub reopen_at: u64,
    /// The trial whose input rates an eyes episode re-opens.
    pub reopen_inputs_at: u64,
    /// The most trials an episode is held open (>= 1).
    pub hold: u64,
    /// Trials of schedule an episode anneals back per trial once calm (>= 1).
    pub anneal: u64,
}

/// Exploration noise on the fine move: `N(0, sigma(t)^2)` per joint for trials
/// `from <= t < until`, none otherwise. `sigma(t) = sigma` or, with `sigma_final`, the geometric
/// decay `sigma (sigma_final / sigma)^(t / until)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Exploration {
    /// The noise's standard deviation, radians per joint.
    pub sigma: f64,
    /// The first trial with noise (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub from: u64,
    /// The first trial without noise (after `from`).
    pub until: u64,
    /// The standard deviation reached at `until` when the noise decays.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_final: Option<f64>,
}

/// The probe: after the fine move (seen at `v_f`), a second correction
/// `dtheta_p = A_s (u - v_f) + xi`, `xi ~ N(0, sigma^2)` per joint, seen at `v_p`; eq. (3) learns
/// from `(dtheta_p, v_p - v_f)`. Counted in [`crate::Stats::probe_moves`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// The probe's noise, radians per joint (0: the plain second correction).
    pub sigma: f64,
    /// The first trial with a probe (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub from: u64,
    /// The first trial without a probe (absent: probe forever).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<u64>,
}

/// What the remedies do on one trial (`None` from [`Remedies::at`]: nothing, the paper's trial).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ActiveRemedies {
    pub(crate) seed: u64,
    /// Exploration noise of this trial (`> 0`).
    pub(crate) explore: Option<f64>,
    /// The probe's noise (`>= 0`), when it probes.
    pub(crate) probe: Option<f64>,
    /// Eq. (3)'s step (1 when absent).
    pub(crate) step: f64,
    /// Eq. (3)'s damping (0 when absent).
    pub(crate) damping: f64,
    pub(crate) max_fine_move: Option<f64>,
}

impl Remedies {
    /// The remedies in force on trial `t`, or `None` when none is (then the trial is the paper's).
    pub(crate) fn at(&self, t: u64) -> Option<ActiveRemedies> {
        let explore = self.exploration.and_then(|e| {
            (e.from <= t && t < e.until).then(|| match e.sigma_final {
                None => e.sigma,
                Some(f) => e.sigma * (f / e.sigma).powf(t as f64 / e.until as f64),
            })
        });
        let probe = self
            .probe
            .and_then(|p| (p.from <= t && p.until.is_none_or(|u| t < u)).then_some(p.sigma));
        let active = ActiveRemedies {
            seed: self.seed,
            explore,
            probe,
            step: self.step.unwrap_or(1.0),
            damping: self.damping.unwrap_or(0.0),
            max_fine_move: self.max_fine_move,
        };
        (explore.is_some()
            || probe.is_some()
            || self.step.is_some()
            || self.damping.is_some()
            || self.max_fine_move.is_some())
        .then_some(active)
    }

    /// Checks every switch's values, naming the field (`learning.remedies.exploration.sigma`).
    pub fn validate(&self) -> Result<(), VisuomotorError> {
        let f = |name: &str| format!("learning.remedies.{name}");
        if let Some(e) = &self.exploration {
            positive(&f("exploration.sigma"), e.sigma)?;
            if e.until <= e.from {
                return Err(VisuomotorError::Invalid {
                    field: f("exploration.until"),
                    expected: format!("a trial > exploration.from = {}", e.from),
                    got: e.until.to_string(),
                });
            }
            if let Some(s) = e.sigma_final {
                positive(&f("exploration.sigma_final"), s)?;
            }
        }
        if let Some(p) = &self.probe
            && !(p.sigma.is_finite() && p.sigma >= 0.0)
        {
            return Err(VisuomotorError::Invalid {
                field: f("probe.sigma"),
                expected: "a finite number >= 0".into(),
                got: p.sigma.to_string(),
            });
        }
        if let Some(step) = self.step
            && !(step > 0.0 && step <= 1.0)
        {
            return Err(VisuomotorError::Invalid {
                field: f("step"),
                expected: "a number in (0, 1]".into(),
                got: step.to_string(),
            });
        }
        if let Some(d) = self.damping {
            positive(&f("damping"), d)?;
        }
        if let Some(m) = self.max_fine_move {
            positive(&f("max_fine_move"), m)?;
        }
        if let Some(a) = &self.adapt {
            a.validate()?;
        }
        Ok(())
    }
}

impl Adapt {
    /// Checks every value, naming the field (`learning.remedies.adapt.fire`).
    pub fn validate(&self) -> Result<(), VisuomotorError> {
        let f = |name: &str| format!("learning.remedies.adapt.{name}");
        let bad = |name: &str, expected: String, got: String| {
            Err(VisuomotorError::Invalid {
                field: f(name),
                expected,
                got,
            })
        };
        for (name, x) in [
            ("fast", self.fast),
            ("baseline_fall", self.baseline_fall),
            ("baseline_rise", self.baseline_rise),
        ] {
            if !(x.is_finite() && x >= 1.0) {
                return bad(name, "a finite number of trials >= 1".into(), x.to_string());
            }
        }
        if !(self.calm.is_finite() && self.calm >= 1.0) {
            return bad("calm", "a finite ratio >= 1".into(), self.calm.to_string());
        }
        if !(self.fire.is_finite() && self.fire > self.calm) {
            return bad(
                "fire",
                format!("a finite ratio > calm = {}", self.calm),
                self.fire.to_string(),
            );
        }
        if !(self.eyes.is_finite() && self.eyes > 1.0) {
            return bad("eyes", "a finite ratio > 1".into(), self.eyes.to_string());
        }
        for (name, x) in [("hold", self.hold), ("anneal", self.anneal)] {
            if x == 0 {
                return bad(name, "at least 1 trial".into(), x.to_string());
            }
        }
        Ok(())
    }
}

impl LearningParams {
    /// Whether the learner sees whitened images ([`Remedies::whiten`]).
    pub fn whitens(&self) -> bool {
        self.remedies.as_ref().is_some_and(|r| r.whiten)
    }

    /// The defaults of the project (`configs/redundant-5dof.toml` restates and justifies them).
    pub fn paper_default() -> Self {
        let s = |i, f| Schedule::new(i, f).expect("constant schedule is valid");
        Self {
            rule: Rule::New,
            eq5: Eq5Reading::Derived,
            eps: s(1.0, 0.05),
            sigma: s(2.0, 0.2),
            eps_out: s(0.9, 0.5),
            sigma_out: s(2.5, 0.01),
            t_max: 6_000.0,
            share_a: true,
            a_init_scale: 0.3,
            dv_min: 1e-9,
            neighbourhood: Neighbourhood::Exact,
            remedies: None,
        }
    }

    /// The initial postures of the project's setup: yaw within +-60 degrees, shoulder between
    /// horizontal and vertical, every bend downward by at most 0.3 rad (so every posture is convex).
    pub fn paper_postures() -> kinematics::PostureSampler {
        kinematics::PostureSampler::new(
            [-std::f64::consts::FRAC_PI_3, std::f64::consts::FRAC_PI_3],
            [0.0, std::f64::consts::FRAC_PI_2],
            [-0.3, 0.0],
        )
        .expect("valid intervals")
    }

    /// The rates of trial `t`: `(eps, sigma, eps', sigma')`.
    pub(crate) fn rates(&self, t: u64) -> (f64, f64, f64, f64) {
        let (t, t_max) = (t as f64, self.t_max);
        (
            self.eps.at(t, t_max),
            self.sigma.at(t, t_max),
            self.eps_out.at(t, t_max),
            self.sigma_out.at(t, t_max),
        )
    }

    /// The predecessors' rule with the same schedules.
    pub fn old_rule() -> Self {
        Self {
            rule: Rule::Old,
            ..Self::paper_default()
        }
    }

    /// Checks every value: schedules positive and finite, `t_max > 0`, scales finite and positive,
    /// a truncation cutoff in `(0, 1)`, the remedies' values ([`Remedies::validate`]).
    pub fn validate(&self) -> Result<(), VisuomotorError> {
        for (name, s) in [
            ("eps", &self.eps),
            ("sigma", &self.sigma),
            ("eps_out", &self.eps_out),
            ("sigma_out", &self.sigma_out),
        ] {
            s.validate().map_err(|e| VisuomotorError::Invalid {
                field: format!("learning.{name}"),
                expected: "initial and final finite and > 0".into(),
                got: e.to_string(),
            })?;
        }
        for (name, eps) in [("eps", &self.eps), ("eps_out", &self.eps_out)] {
            if eps.initial > 1.0 || eps.r#final > 1.0 {
                return Err(VisuomotorError::Invalid {
                    field: format!("learning.{name}"),
                    expected: "learning rates in (0, 1]".into(),
                    got: format!("{} -> {}", eps.initial, eps.r#final),
                });
            }
        }
        positive("learning.t_max", self.t_max)?;
        positive("learning.a_init_scale", self.a_init_scale)?;
        positive("learning.dv_min", self.dv_min)?;
        if let Neighbourhood::Truncated { cutoff } = self.neighbourhood {
            // Written so that NaN fails too.
            if !(cutoff > 0.0 && cutoff < 1.0) {
                return Err(VisuomotorError::Invalid {
                    field: "learning.neighbourhood.cutoff".into(),
                    expected: "a finite number in (0, 1)".into(),
                    got: cutoff.to_string(),
                });
            }
        }
        if let Some(r) = &self.remedies {
            r.validate()?;
        }
        Ok(())
    }
}

fn is_zero(x: &u64) -> bool {
    *x == 0
}

fn is_false(x: &bool) -> bool {
    !*x
}

pub(crate) fn positive(field: &str, x: f64) -> Result<(), VisuomotorError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(VisuomotorError::Invalid {
            field: field.into(),
            expected: "a finite number > 0".into(),
            got: x.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adaptation_values_are_checked_by_field() {
        let good = Adapt {
            from: 2000,
            fast: 20.0,
            baseline_fall: 200.0,
            baseline_rise: 2000.0,
            fire: 1.8,
            calm: 1.3,
            eyes: 1.2,
            reopen_at: 1000,
            reopen_inputs_at: 2000,
            hold: 200,
            anneal: 2,
        };
        good.validate().unwrap();
        let field = |a: Adapt| match a.validate() {
            Err(VisuomotorError::Invalid { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let f = |name: &str| format!("learning.remedies.adapt.{name}");
        assert_eq!(field(Adapt { fire: 1.3, ..good }), f("fire"), "fire > calm");
        assert_eq!(field(Adapt { calm: 0.9, ..good }), f("calm"));
        assert_eq!(field(Adapt { eyes: 1.0, ..good }), f("eyes"));
        assert_eq!(
            field(Adapt {
                fast: f64::NAN,
                ..good
            }),
            f("fast")
        );
        assert_eq!(
            field(Adapt {
                baseline_rise: 0.5,
                ..good
            }),
            f("baseline_rise")
        );
        assert_eq!(field(Adapt { hold: 0, ..good }), f("hold"));
        assert_eq!(field(Adapt { anneal: 0, ..good }), f("anneal"));
        let r = Remedies {
            adapt: Some(Adapt {
                fire: f64::INFINITY,
                ..good
            }),
            ..Remedies::default()
        };
        assert!(r.validate().is_err());
        assert!(r.at(5000).is_none(), "adaptation alone changes no move");
    }

    #[test]
    fn defaults_are_valid() {
        LearningParams::paper_default().validate().unwrap();
        LearningParams::old_rule().validate().unwrap();
    }

    #[test]
    fn neighbourhood_defaults_to_exact_and_round_trips() {
        let p = LearningParams::paper_default();
        let json = serde_json::to_string(&p).unwrap();
        assert!(
            !json.contains("neighbourhood"),
            "the exact mode is not written: {json}"
        );
        let back: LearningParams = serde_json::from_str(&json).unwrap();
        assert_eq!(back.neighbourhood, Neighbourhood::Exact);
        let t = LearningParams {
            neighbourhood: Neighbourhood::Truncated { cutoff: 1e-3 },
            ..p
        };
        let json = serde_json::to_string(&t).unwrap();
        assert!(
            json.contains(r#""neighbourhood":{"mode":"truncated","cutoff":0.001}"#),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<LearningParams>(&json).unwrap(), t);
        let exact: Neighbourhood = serde_json::from_str(r#"{"mode":"exact"}"#).unwrap();
        assert_eq!(exact, Neighbourhood::Exact);
        assert!(serde_json::from_str::<Neighbourhood>(r#"{"mode":"truncated"}"#).is_err());
        assert!(
            serde_json::from_str::<Neighbourhood>(r#"{"mode":"truncated","cutoff":0.1,"x":1}"#)
                .is_err()
        );
        assert_eq!(t.neighbourhood.cutoff(), 1e-3);
        assert_eq!(Neighbourhood::Exact.cutoff(), 0.0);
    }

    #[test]
    fn bad_cutoffs_name_the_field() {
        for cutoff in [0.0, 1.0, -0.5, 2.0, f64::NAN, f64::INFINITY] {
            let p = LearningParams {
                neighbourhood: Neighbourhood::Truncated { cutoff },
                ..LearningParams::paper_default()
            };
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains("learning.neighbourhood.cutoff"), "{cutoff}: {e}");
        }
        let ok = LearningParams {
            neighbourhood: Neighbourhood::Truncated { cutoff: 1e-6 },
            ..LearningParams::paper_default()
        };
        ok.validate().unwrap();
    }

    #[test]
    fn remedies_default_to_none_and_round_trip() {
        let p = LearningParams::paper_default();
        let json = serde_json::to_string(&p).unwrap();
        assert!(!json.contains("remedies"), "none is not written: {json}");
        assert_eq!(
            serde_json::from_str::<LearningParams>(&json)
                .unwrap()
                .remedies,
            None
        );
        let r = Remedies {
            seed: 3,
            exploration: Some(Exploration {
                from: 0,
                sigma: 0.03,
                until: 5000,
                sigma_final: None,
            }),
            ..Remedies::default()
        };
        let with = LearningParams {
            remedies: Some(r.clone()),
            ..p
        };
        let json = serde_json::to_string(&with).unwrap();
        assert!(
            json.ends_with(r#""remedies":{"seed":3,"exploration":{"sigma":0.03,"until":5000}}}"#),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<LearningParams>(&json).unwrap(), with);
        assert!(!json.contains("whiten"), "off is not written: {json}");
        let white: Remedies = serde_json::from_str(r#"{"whiten":true}"#).unwrap();
        assert!(white.whiten && white.at(0).is_none(), "{white:?}");
        assert!(
            LearningParams {
                remedies: Some(white.clone()),
                ..LearningParams::paper_default()
            }
            .whitens()
        );
        assert_eq!(
            serde_json::to_string(&white).unwrap(),
            r#"{"seed":0,"whiten":true}"#
        );
        let probe: Remedies = serde_json::from_str(r#"{"probe":{"sigma":0.03}}"#).unwrap();
        assert_eq!(probe.seed, 0);
        assert_eq!(probe.probe.unwrap().until, None);
        assert!(serde_json::from_str::<Remedies>(r#"{"noise":1}"#).is_err());
        // The schedule: noise until `until`, then the paper's trial (`at` is None).
        assert_eq!(r.at(4999).unwrap().explore, Some(0.03));
        assert_eq!(r.at(5000), None);
        assert_eq!(Remedies::default().at(0), None);
        let decaying = Remedies {
            exploration: Some(Exploration {
                sigma_final: Some(0.003),
                ..r.exploration.unwrap()
            }),
            ..r
        };
        let mid = decaying.at(2500).unwrap().explore.unwrap();
        assert!((mid - 0.03 * 0.1f64.sqrt()).abs() < 1e-12, "{mid}");
    }

    #[test]
    fn bad_remedies_name_the_field() {
        let e = Exploration {
            from: 0,
            sigma: 0.03,
            until: 10,
            sigma_final: None,
        };
        let bad = [
            (
                "exploration.sigma",
                Remedies {
                    exploration: Some(Exploration {
                        sigma: f64::NAN,
                        ..e
                    }),
                    ..Remedies::default()
                },
            ),
            (
                "exploration.sigma",
                Remedies {
                    exploration: Some(Exploration { sigma: 0.0, ..e }),
                    ..Remedies::default()
                },
            ),
            (
                "exploration.until",
                Remedies {
                    exploration: Some(Exploration { until: 0, ..e }),
                    ..Remedies::default()
                },
            ),
            (
                "exploration.sigma_final",
                Remedies {
                    exploration: Some(Exploration {
                        sigma_final: Some(-1.0),
                        ..e
                    }),
                    ..Remedies::default()
                },
            ),
            (
                "probe.sigma",
                Remedies {
                    probe: Some(Probe {
                        from: 0,
                        sigma: -0.1,
                        until: None,
                    }),
                    ..Remedies::default()
                },
            ),
            (
                "probe.sigma",
                Remedies {
                    probe: Some(Probe {
                        from: 0,
                        sigma: f64::INFINITY,
                        until: None,
                    }),
                    ..Remedies::default()
                },
            ),
            (
                "step",
                Remedies {
                    step: Some(0.0),
                    ..Remedies::default()
                },
            ),
            (
                "step",
                Remedies {
                    step: Some(1.5),
                    ..Remedies::default()
                },
            ),
            (
                "step",
                Remedies {
                    step: Some(f64::NAN),
                    ..Remedies::default()
                },
            ),
            (
                "max_fine_move",
                Remedies {
                    max_fine_move: Some(0.0),
                    ..Remedies::default()
                },
            ),
            (
                "damping",
                Remedies {
                    damping: Some(-1.0),
                    ..Remedies::default()
                },
            ),
        ];
        for (field, r) in bad {
            let p = LearningParams {
                remedies: Some(r),
                ..LearningParams::paper_default()
            };
            let msg = p.validate().unwrap_err().to_string();
            assert!(
                msg.contains(&format!("learning.remedies.{field}")),
                "{field}: {msg}"
            );
        }
        let ok = LearningParams {
            remedies: Some(Remedies {
                probe: Some(Probe {
                    from: 0,
                    sigma: 0.0,
                    until: Some(1),
                }),
                step: Some(1.0),
                ..Remedies::default()
            }),
            ..LearningParams::paper_default()
        };
        ok.validate().unwrap();
    }

    #[test]
    fn bad_values_name_the_field() {
        let mut p = LearningParams::paper_default();
        p.t_max = f64::NAN;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("learning.t_max"), "{e}");
        let mut p = LearningParams::paper_default();
        p.a_init_scale = 0.0;
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("a_init_scale")
        );
    }
}
