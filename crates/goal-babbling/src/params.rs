//! The learner's parameters, each named after the papers, and their validation.

use serde::{Deserialize, Serialize};

use crate::GoalBabblingError;

/// Where a new prototype `c_k` of the local linear map is put.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PrototypeSite {
    /// At the observed outcome `x_t` of a movement, before the example `(x_t, q_t)` is learned,
    /// when no prototype lies within `d` of it: the training inputs are then always within `d`
    /// of a prototype.
    Outcome,
    /// At the goal `x*_t`, before the movement, when no prototype lies within `d` of it.
    Goal,
}

/// Everything that steers online Goal Babbling. Symbols are those of Rolf, Steil & Gienger
/// (ICDL 2011); the crate docs say which values come from the papers and which are ours.
///
/// Read from a config table with unknown fields rejected; [`GoalBabblingParams::validate`] (called
/// by [`crate::Learner::new`]) checks every field and names the first bad one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalBabblingParams {
    /// `q^home`, the home posture (radians, one angle per joint): the initial inverse estimate is
    /// the constant `g(x*) = q^home`, and the arm returns here now and then.
    pub q_home: Vec<f64>,
    /// `d`, the radius of the local linear map in retina units: an outcome (or goal, as
    /// `prototype_site` says) farther than `d` from every prototype `c_k` gets a new one, and the
    /// Gaussian weights are `exp(-|x* - c_k|^2 / (2 d^2))`. Finite and `> 0`.
    pub radius: f64,
    /// `eta`, the learning rate of the weighted gradient step of the offsets `o_k`:
    /// `o_k += eta w psi_k e`. Finite, in `(0, 1]`.
    pub eta: f64,
    /// The learning rate of the slopes `M_k`, in coordinates scaled by the radius:
    /// `M_k += eta_slope w psi_k e (x - c_k)^T / d^2` ([`crate::LocalLinearMap::learn`]).
    /// Finite and `> 0`.
    pub eta_slope: f64,
    /// Where new prototypes are put.
    pub prototype_site: PrototypeSite,
    /// `sigma`, the standard deviation of every entry of the exploration noise `A_t`, `b_t`
    /// (radians per retina unit for `A_t`, radians for `b_t`). Finite and `>= 0`.
    pub sigma: f64,
    /// `sigma_Delta`, the standard deviation of the random-walk increment of each entry per arm
    /// movement, before the walk is renormalised to variance `sigma^2`. Finite and `>= 0`.
    pub sigma_delta: f64,
    /// The number of goals (and arm movements) on each straight line between two targets:
    /// the line from `x^_a` to `x^_b` is `x*_j = x^_a + (j / L) (x^_b - x^_a)`, `j = 1..=L`. `>= 1`.
    pub steps_per_line: usize,
    /// `p_home`, the probability of returning to `q^home` after a line. Finite, in `[0, 1]`.
    pub p_home: f64,
    /// The number of arm movements of a return: a straight line in joint space from the last
    /// posture to `q^home`, the last movement exactly at `q^home`. `>= 1`.
    pub home_steps: usize,
    /// The cap on `w_eff = |x_t - x_{t-1}| / |q_t - q_{t-1}|` (retina units per radian);
    /// the weight is `min(w_eff, w_eff_max)`. Finite and `> 0`.
    pub w_eff_max: f64,
    /// The most prototypes the map may hold; once full, no more are inserted (a bound on memory
    /// and time, not the papers'). `>= 1`.
    pub max_prototypes: usize,
    /// `epsilon`, a cutoff of the Gaussian weights (ours, for speed): a prototype whose weight is
    /// below `epsilon` times the nearest prototype's, `exp(-(|x - c_k|^2 - min_j |x - c_j|^2) /
    /// (2 d^2)) < epsilon`, weighs zero in the estimate, its slope and the learning step, which
    /// then visit only the prototypes near `x` ([`crate::LocalLinearMap::with_weight_cutoff`]).
    /// It changes the numbers; `0` (when a file leaves it out) weighs every prototype. Finite,
    /// in `[0, 1)`.
    #[serde(default)]
    pub weight_cutoff: f64,
}

impl GoalBabblingParams {
    /// The values of `configs/goal-babbling-5dof.toml` for the project's 5-joint arm and cameras
    /// (a test checks that the two agree).
    pub fn five_joint_default() -> Self {
        Self {
            q_home: vec![0.0, 0.6, -0.9, -0.9, -0.9],
            radius: 0.04,
            eta: 1.0,
            eta_slope: 4.0,
            prototype_site: PrototypeSite::Outcome,
            sigma: 0.05,
            sigma_delta: 0.02,
            steps_per_line: 5,
            p_home: 0.05,
            home_steps: 10,
            w_eff_max: 1.0,
            max_prototypes: 5000,
            weight_cutoff: 1e-6,
        }
    }

    /// The number of joints `n` these parameters are for (the length of `q_home`).
    pub fn joint_count(&self) -> usize {
        self.q_home.len()
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`GoalBabblingError::Invalid`] naming the first field that is out of its range (see each
    /// field) or not finite.
    pub fn validate(&self) -> Result<(), GoalBabblingError> {
        if self.q_home.is_empty() {
            return Err(invalid("q_home", "at least one joint angle", "[]"));
        }
        for (j, &q) in self.q_home.iter().enumerate() {
            if !q.is_finite() {
                return Err(invalid(
                    format!("q_home[{j}]"),
                    "a finite angle (radians)",
                    q,
                ));
            }
        }
        positive("radius", self.radius)?;
        if !(self.eta.is_finite() && self.eta > 0.0 && self.eta <= 1.0) {
            return Err(invalid("eta", "finite, in (0, 1]", self.eta));
        }
        positive("eta_slope", self.eta_slope)?;
        non_negative("sigma", self.sigma)?;
        non_negative("sigma_delta", self.sigma_delta)?;
        at_least_one("steps_per_line", self.steps_per_line)?;
        if !(self.p_home.is_finite() && (0.0..=1.0).contains(&self.p_home)) {
            return Err(invalid("p_home", "finite, in [0, 1]", self.p_home));
        }
        at_least_one("home_steps", self.home_steps)?;
        positive("w_eff_max", self.w_eff_max)?;
        at_least_one("max_prototypes", self.max_prototypes)?;
        if !(self.weight_cutoff.is_finite() && (0.0..1.0).contains(&self.weight_cutoff)) {
            return Err(invalid(
                "weight_cutoff",
                "finite, in [0, 1)",
                self.weight_cutoff,
            ));
        }
        Ok(())
    }
}

fn invalid(
    field: impl Into<String>,
    expected: impl Into<String>,
    got: impl ToString,
) -> GoalBabblingError {
    GoalBabblingError::Invalid {
        field: field.into(),
        expected: expected.into(),
        got: got.to_string(),
    }
}

fn positive(field: &str, x: f64) -> Result<(), GoalBabblingError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, "finite and > 0", x))
    }
}

fn non_negative(field: &str, x: f64) -> Result<(), GoalBabblingError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, "finite and >= 0", x))
    }
}

fn at_least_one(field: &str, k: usize) -> Result<(), GoalBabblingError> {
    if k >= 1 {
        Ok(())
    } else {
        Err(invalid(field, "an integer >= 1", k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(p: &GoalBabblingParams) -> String {
        match p.validate() {
            Err(GoalBabblingError::Invalid { field, .. }) => field,
            other => panic!("expected an invalid field, got {other:?}"),
        }
    }

    #[test]
    fn the_default_is_valid() {
        GoalBabblingParams::five_joint_default().validate().unwrap();
    }

    #[test]
    fn every_bad_field_is_named() {
        let ok = GoalBabblingParams::five_joint_default();
        type Spoil = Box<dyn Fn(&mut GoalBabblingParams)>;
        let cases: Vec<(&str, Spoil)> = vec![
            ("q_home", Box::new(|p| p.q_home.clear())),
            ("q_home[2]", Box::new(|p| p.q_home[2] = f64::NAN)),
            ("q_home[0]", Box::new(|p| p.q_home[0] = f64::INFINITY)),
            ("radius", Box::new(|p| p.radius = 0.0)),
            ("radius", Box::new(|p| p.radius = f64::NAN)),
            ("radius", Box::new(|p| p.radius = f64::INFINITY)),
            ("eta", Box::new(|p| p.eta = 0.0)),
            ("eta", Box::new(|p| p.eta = 1.5)),
            ("eta", Box::new(|p| p.eta = f64::NAN)),
            ("eta_slope", Box::new(|p| p.eta_slope = 0.0)),
            ("eta_slope", Box::new(|p| p.eta_slope = f64::INFINITY)),
            ("sigma", Box::new(|p| p.sigma = -0.1)),
            ("sigma", Box::new(|p| p.sigma = f64::NAN)),
            (
                "sigma_delta",
                Box::new(|p| p.sigma_delta = f64::NEG_INFINITY),
            ),
            ("steps_per_line", Box::new(|p| p.steps_per_line = 0)),
            ("p_home", Box::new(|p| p.p_home = 1.01)),
            ("p_home", Box::new(|p| p.p_home = f64::NAN)),
            ("home_steps", Box::new(|p| p.home_steps = 0)),
            ("w_eff_max", Box::new(|p| p.w_eff_max = 0.0)),
            ("w_eff_max", Box::new(|p| p.w_eff_max = f64::INFINITY)),
            ("max_prototypes", Box::new(|p| p.max_prototypes = 0)),
            ("weight_cutoff", Box::new(|p| p.weight_cutoff = -1e-6)),
            ("weight_cutoff", Box::new(|p| p.weight_cutoff = 1.0)),
            ("weight_cutoff", Box::new(|p| p.weight_cutoff = f64::NAN)),
        ];
        for (field, spoil) in cases {
            let mut p = ok.clone();
            spoil(&mut p);
            assert_eq!(field_of(&p), field);
        }
    }

    #[test]
    fn the_message_names_field_and_form() {
        let mut p = GoalBabblingParams::five_joint_default();
        p.eta = f64::NAN;
        let msg = p.validate().unwrap_err().to_string();
        assert_eq!(msg, "eta: expected finite, in (0, 1], got NaN");
    }

    #[test]
    fn edges_are_accepted() {
        let mut p = GoalBabblingParams::five_joint_default();
        p.eta = 1.0;
        p.sigma = 0.0;
        p.sigma_delta = 0.0;
        p.p_home = 0.0;
        p.validate().unwrap();
        p.p_home = 1.0;
        p.weight_cutoff = 0.5;
        p.validate().unwrap();
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let text = toml::to_string(&GoalBabblingParams::five_joint_default()).unwrap();
        let back: GoalBabblingParams = toml::from_str(&text).unwrap();
        assert_eq!(back, GoalBabblingParams::five_joint_default());
        let err = toml::from_str::<GoalBabblingParams>(&format!("{text}\nlearning_rate = 0.1\n"))
            .unwrap_err();
        assert!(err.to_string().contains("learning_rate"), "{err}");
        let bad_site = text.replace(
            "prototype_site = \"outcome\"",
            "prototype_site = \"nowhere\"",
        );
        assert_ne!(bad_site, text);
        let err = toml::from_str::<GoalBabblingParams>(&bad_site).unwrap_err();
        assert!(err.to_string().contains("nowhere"), "{err}");
        let goal_site = text.replace("prototype_site = \"outcome\"", "prototype_site = \"goal\"");
        let p: GoalBabblingParams = toml::from_str(&goal_site).unwrap();
        assert_eq!(p.prototype_site, PrototypeSite::Goal);
    }
}
