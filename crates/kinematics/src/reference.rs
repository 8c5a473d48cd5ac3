//! A model-based reference that knows the arm's kinematics: damped-least-squares inverse
//! kinematics and resolved-rate path tracking.
//!
//! It exists to compare the learner against (the pseudo-inverse row of the posture-path
//! measure, `docs/method.md`) and to build test fixtures. **The learner never uses it**: the
//! paper's network learns without any model of the arm.

use glam::{DMat3, DVec3};

use crate::{Arm, KinematicsError};

/// Parameters of the damped-least-squares iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct DlsParams {
    /// The damping `lambda` (radians per metre scale), finite and `>= 0`. Larger is more robust
    /// near singular postures, slower to converge.
    pub damping: f64,
    /// Stop when the end effector is closer than this to the target, metres; finite and `> 0`.
    pub tolerance: f64,
    /// Give up after this many iterations; `>= 1`.
    pub max_iterations: usize,
    /// Largest norm of one iteration's joint step, radians; finite and `> 0`. Keeps a far target
    /// from throwing the arm around.
    pub max_step: f64,
}

impl Default for DlsParams {
    /// `damping` 0.01, `tolerance` 1e-6 m (well below the paper's 0.3% of a ~0.5 m work space),
    /// `max_iterations` 2000, `max_step` 0.2 rad.
    fn default() -> Self {
        DlsParams {
            damping: 0.01,
            tolerance: 1e-6,
            max_iterations: 2000,
            max_step: 0.2,
        }
    }
}

impl DlsParams {
    fn validate(&self) -> Result<(), KinematicsError> {
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(KinematicsError::invalid(
                "damping",
                "finite and >= 0",
                self.damping,
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(KinematicsError::invalid(
                "tolerance",
                "finite and > 0",
                self.tolerance,
            ));
        }
        if self.max_iterations == 0 {
            return Err(KinematicsError::invalid("max_iterations", ">= 1", 0));
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return Err(KinematicsError::invalid(
                "max_step",
                "finite and > 0",
                self.max_step,
            ));
        }
        Ok(())
    }
}

/// Joint steps below this norm (radians) mean the iteration has stalled at a point where
/// `J^T e = 0`, typically the nearest point to an unreachable target.
const STALL_STEP: f64 = 1e-14;

/// Damped least squares from `start` toward `target`:
/// `dtheta = J^T (J J^T + lambda^2 I)^-1 e`, `e = target - end_effector(theta)`, the step scaled
/// down to `max_step` if longer, iterated until `|e| < tolerance`. If the arm has joint limits,
/// each iterate is clamped into them.
///
/// # Errors
/// `start` does not have one finite angle per joint, `target` is not finite, `params` is
/// invalid (naming the field), or the iteration stalls or runs out of iterations
/// ([`KinematicsError::DidNotConverge`]), as it does for an unreachable target.
pub fn solve(
    arm: &Arm,
    start: &[f64],
    target: DVec3,
    params: &DlsParams,
) -> Result<Vec<f64>, KinematicsError> {
    params.validate()?;
    let n = arm.joint_count();
    if start.len() != n {
        return Err(KinematicsError::wrong_length("start", n, start.len()));
    }
    if let Some(j) = start.iter().position(|t| !t.is_finite()) {
        return Err(KinematicsError::invalid(
            format!("start[{j}]"),
            "finite",
            start[j],
        ));
    }
    if !target.is_finite() {
        return Err(KinematicsError::invalid("target", "finite", target));
    }
    let mut theta = start.to_vec();
    clamp_to_limits(arm, &mut theta);
    let mut jac = vec![DVec3::ZERO; n];
    let lambda2 = params.damping * params.damping;
    let mut residual = f64::INFINITY;
    for iteration in 0..params.max_iterations {
        let e = target - arm.end_effector(&theta);
        residual = e.length();
        if residual < params.tolerance {
            return Ok(theta);
        }
        arm.jacobian_into(&theta, &mut jac);
        // J J^T + lambda^2 I, a 3 x 3 symmetric matrix: sum of outer products of the columns.
        let jjt = jac
            .iter()
            .fold(DMat3::from_diagonal(DVec3::splat(lambda2)), |m, c| {
                m + DMat3::from_cols(*c * c.x, *c * c.y, *c * c.z)
            });
        if jjt.determinant().abs() < 1e-300 {
            // Only possible with zero damping at a singular posture.
            return Err(not_converged(iteration, residual, params));
        }
        let y = jjt.inverse() * e;
        let step_norm = jac.iter().map(|c| c.dot(y).powi(2)).sum::<f64>().sqrt();
        if step_norm.is_nan() || step_norm <= STALL_STEP {
            return Err(not_converged(iteration, residual, params));
        }
        let scale = (params.max_step / step_norm).min(1.0);
        for (t, c) in theta.iter_mut().zip(&jac) {
            *t += scale * c.dot(y);
        }
        clamp_to_limits(arm, &mut theta);
    }
    let e = target - arm.end_effector(&theta);
    let last = e.length();
    if last < params.tolerance {
        return Ok(theta);
    }
    residual = residual.min(last);
    Err(not_converged(params.max_iterations, residual, params))
}

fn not_converged(iterations: usize, residual: f64, params: &DlsParams) -> KinematicsError {
    KinematicsError::DidNotConverge {
        iterations,
        residual,
        tolerance: params.tolerance,
    }
}

fn clamp_to_limits(arm: &Arm, theta: &mut [f64]) {
    if let Some(limits) = arm.joint_limits() {
        for (t, &[lo, hi]) in theta.iter_mut().zip(limits) {
            *t = t.clamp(lo, hi);
        }
    }
}

/// Resolved-rate tracking: solves each target in turn, starting from the previous solution
/// (the first from `start`), so consecutive postures stay close. Returns one posture per target.
///
/// # Errors
/// As [`solve`]; a failing target is reported as [`KinematicsError::PathTarget`] with its index.
pub fn track_path(
    arm: &Arm,
    start: &[f64],
    targets: &[DVec3],
    params: &DlsParams,
) -> Result<Vec<Vec<f64>>, KinematicsError> {
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(targets.len());
    for (index, &target) in targets.iter().enumerate() {
        let from = out.last().map_or(start, Vec::as_slice);
        let theta = solve(arm, from, target, params).map_err(|e| KinematicsError::PathTarget {
            index,
            source: Box::new(e),
        })?;
        out.push(theta);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaches_a_hand_picked_point() {
        let arm = Arm::three_joint();
        let target = DVec3::new(0.5, 0.2, 0.4);
        let theta = solve(&arm, &[0.0, 0.5, -0.5], target, &DlsParams::default()).unwrap();
        assert!(arm.end_effector(&theta).distance(target) < 1e-6);
    }

    #[test]
    fn rejects_bad_params_and_inputs() {
        let arm = Arm::three_joint();
        let t = DVec3::new(0.5, 0.0, 0.3);
        let bad = DlsParams {
            tolerance: 0.0,
            ..DlsParams::default()
        };
        let e = solve(&arm, &[0.0; 3], t, &bad).unwrap_err();
        assert!(e.to_string().starts_with("tolerance must be"), "{e}");
        let e = solve(&arm, &[0.0; 2], t, &DlsParams::default()).unwrap_err();
        assert!(e.to_string().starts_with("start must have 3"), "{e}");
        let e = solve(&arm, &[0.0, f64::NAN, 0.0], t, &DlsParams::default()).unwrap_err();
        assert!(e.to_string().starts_with("start[1] must be finite"), "{e}");
        let e = solve(&arm, &[0.0; 3], DVec3::NAN, &DlsParams::default()).unwrap_err();
        assert!(e.to_string().starts_with("target must be finite"), "{e}");
    }

    #[test]
    fn respects_joint_limits() {
        // The shoulder may not rise above 0.2 rad, so a point high above is out of reach.
        let arm = Arm::new(crate::YawPitchDescription {
            joint_limits: Some(vec![[-1.0, 1.0], [-0.5, 0.2], [-2.0, 2.0]]),
            ..match Arm::three_joint().description() {
                crate::ArmDescription::YawPitch(d) => d.clone(),
                crate::ArmDescription::Chain(_) => unreachable!(),
            }
        })
        .unwrap();
        let high = DVec3::new(0.1, 0.0, 1.1);
        assert!(arm.is_reachable(high));
        assert!(solve(&arm, &[0.0; 3], high, &DlsParams::default()).is_err());
        let low = arm.end_effector(&[0.3, 0.1, -1.0]);
        let theta = solve(&arm, &[0.0; 3], low, &DlsParams::default()).unwrap();
        assert!(arm.within_limits(&theta));
    }
}
