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
    /// The predecessors' rule (\[9,10,13\]; spec §2): fine move `A_s (u - w_s)`, blind to `v_i`.
    Old,
}

/// The three readings of eq. (5) (spec §2).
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
}

impl LearningParams {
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
    /// a truncation cutoff in `(0, 1)`.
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
        Ok(())
    }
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
