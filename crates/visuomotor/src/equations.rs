//! The paper's equations as plain functions on slices, each named by its number.
//!
//! A trial calls them in this order (`docs/method.md`, *The trial*): [`fine_move`] (eq. 1), [`jacobian_residual`] and
//! [`jacobian_update`] (eq. 3), [`step_toward`] (eq. 4 for the winner), [`posture_error`] and
//! [`posture_target`] (eq. 5), then [`step_toward`] (eqs. 4 and 6) and [`kohonen_move`] (the
//! Kohonen step) for every neuron. [`share_output`] is eqs. (4) and (6) over the whole lattice at
//! once, the plain form the fused pass of `Network::learn` is tested against. Eq. (2) is the
//! quadratic error whose optimal-step descent eq. (3) is; it needs no function.
//!
//! Layout: a Jacobian estimate `A` (n joints x 4 retina coordinates) is stored row-major,
//! `a[j * 4 + k]`; postures are `n` contiguous angles.

use crate::params::{Eq5Reading, Rule};

/// `x - y` for retina vectors: the retinal errors of eqs. (1), (3) and (5).
#[inline]
pub fn sub4(x: &[f64; 4], y: &[f64; 4]) -> [f64; 4] {
    [x[0] - y[0], x[1] - y[1], x[2] - y[2], x[3] - y[3]]
}

/// `A e` for a row-major `n x 4` matrix, written into `out` (`out.len() == n`): the products of
/// eqs. (1) and (5).
#[inline]
pub fn mat_vec(a: &[f64], e: &[f64; 4], out: &mut [f64]) {
    debug_assert_eq!(a.len(), out.len() * 4);
    for (row, o) in a.chunks_exact(4).zip(out.iter_mut()) {
        *o = row[0] * e[0] + row[1] * e[1] + row[2] * e[2] + row[3] * e[3];
    }
}

/// Eq. (1), the fine move: `dtheta = A_s (u - v_i)` (the old rule passes `w_s` for `v_i`).
#[inline]
pub fn fine_move(a_s: &[f64], u: &[f64; 4], v_i: &[f64; 4], dtheta: &mut [f64]) {
    mat_vec(a_s, &sub4(u, v_i), dtheta);
}

/// Eq. (3)'s residual `r`, the retinal error the executed fine move left, given `dv = v_f - v_i`:
/// `u - v_f` for the new rule. The old rule moved by `dtheta = A_s (u - w_s)`, so
/// `dtheta - A_s dv = A_s (u - w_s - dv)` (the predecessors' rule, `docs/method.md`).
#[inline]
pub fn jacobian_residual(
    rule: Rule,
    u: &[f64; 4],
    v_f: &[f64; 4],
    w_s: &[f64; 4],
    dv: &[f64; 4],
) -> [f64; 4] {
    match rule {
        Rule::New => sub4(u, v_f),
        Rule::Old => sub4(&sub4(u, w_s), dv),
    }
}

/// Eq. (3), the optimal-step Widrow-Hoff estimate of the winner's Jacobian:
/// `A* = A_s + |dv|^-2 A_s r dv^T`, where `r` is the retinal residual of the executed fine move
/// (`u - v_f` for the new rule, so that `A* dv = A_s (u - v_i) = dtheta`).
///
/// Writes `A*` into `a_star` and returns `false`, leaving `a_star` untouched, when
/// `|dv| < dv_min` (the update would divide by (near) zero) or the result is not finite.
#[inline]
pub fn jacobian_update(
    a_s: &[f64],
    residual: &[f64; 4],
    dv: &[f64; 4],
    dv_min: f64,
    a_star: &mut [f64],
) -> bool {
    let Some(dv2) = dv_squared(dv, dv_min) else {
        return false;
    };
    let inv = 1.0 / dv2;
    let mut ok = true;
    for (row, out) in a_s.chunks_exact(4).zip(a_star.chunks_exact_mut(4)) {
        let ar = (row[0] * residual[0]
            + row[1] * residual[1]
            + row[2] * residual[2]
            + row[3] * residual[3])
            * inv;
        ok &= add_outer_row(row, ar, dv, out);
    }
    ok
}

/// `|dv|^2` for eq. (3), or None when `|dv| < dv_min` (NaN included: a non-finite observation
/// never divides).
#[inline]
fn dv_squared(dv: &[f64; 4], dv_min: f64) -> Option<f64> {
    let dv2 = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2] + dv[3] * dv[3];
    (dv2.sqrt() >= dv_min).then_some(dv2)
}

/// One row of eq. (3)'s rank-one step, `out = row + ar dv^T`; whether every entry is finite.
#[inline]
fn add_outer_row(row: &[f64], ar: f64, dv: &[f64; 4], out: &mut [f64]) -> bool {
    let mut ok = true;
    for k in 0..4 {
        let x = row[k] + ar * dv[k];
        ok &= x.is_finite();
        out[k] = x;
    }
    ok
}

/// Eq. (3) written for an executed move `dtheta` that need not be `A_s (u - v_i)` (remedies:
/// exploration noise, a probe, a trust region; the predecessors' rule as `docs/method.md` gives it), with a
/// Widrow-Hoff `step` in `(0, 1]` and a `damping` `d >= 0` (retina units):
/// `A* = A_s + step (dtheta - A_s dv) dv^T / (|dv|^2 + d^2)`, so that with `step = 1` and
/// `d = 0`, `A* dv = dtheta`. The damping keeps a move the cameras barely see (a redundant arm's
/// null-space noise: `|dv|` tiny for a sizeable `dtheta`) from making `A*` huge.
///
/// Writes `A*` into `a_star` and returns `false`, leaving `a_star` untouched, when
/// `|dv| < dv_min` or the result is not finite, as [`jacobian_update`].
#[inline]
pub fn jacobian_update_executed(
    a_s: &[f64],
    dtheta: &[f64],
    dv: &[f64; 4],
    step: f64,
    damping: f64,
    dv_min: f64,
    a_star: &mut [f64],
) -> bool {
    let Some(dv2) = dv_squared(dv, dv_min) else {
        return false;
    };
    let g = step / (dv2 + damping * damping);
    let mut ok = true;
    for ((row, out), &dt) in a_s
        .chunks_exact(4)
        .zip(a_star.chunks_exact_mut(4))
        .zip(dtheta)
    {
        let ar = (dt - (row[0] * dv[0] + row[1] * dv[1] + row[2] * dv[2] + row[3] * dv[3])) * g;
        ok &= add_outer_row(row, ar, dv, out);
    }
    ok
}

/// A trust region on eq. (1)'s fine move (a remedy, not the paper's): `dtheta` scaled down to
/// length `max` (radians) when longer. Returns whether it was scaled.
#[inline]
pub fn trust_region(dtheta: &mut [f64], max: f64) -> bool {
    let len = dtheta.iter().map(|x| x * x).sum::<f64>().sqrt();
    if len > max {
        let k = max / len;
        for x in dtheta.iter_mut() {
            *x *= k;
        }
        true
    } else {
        false
    }
}

/// Eq. (4) or (6) for one neuron with factor `g = eps' h'_rs` (`eps'` alone for the winner
/// without sharing): `y += g (y* - y)`.
#[inline]
pub fn step_toward(y: &mut [f64], target: &[f64], g: f64) {
    for (yk, &tk) in y.iter_mut().zip(target) {
        *yk += g * (tk - *yk);
    }
}

/// A neuron's share of the winner's correction `d = y* - y_s` during an adaptation episode
/// ([`crate::Adapt`]), with factor `g = eps' h'_rs`: `y += g d`.
#[inline]
pub fn step_by(y: &mut [f64], d: &[f64], g: f64) {
    for (yk, &dk) in y.iter_mut().zip(d) {
        *yk += g * dk;
    }
}

/// Eqs. (4) and (6) for every neuron `r`: `y_r += eps' h'_rs (y* - y_r)`, where neuron `r`'s
/// output is `outputs[r * m .. (r + 1) * m]` and `m = target.len()`.
#[inline]
pub fn share_output(outputs: &mut [f64], target: &[f64], eps: f64, h: &[f64]) {
    let m = target.len();
    debug_assert_eq!(outputs.len(), h.len() * m);
    for (y, &hr) in outputs.chunks_exact_mut(m).zip(h) {
        step_toward(y, target, eps * hr);
    }
}

/// Eq. (5)'s retinal error `e`, so that `theta* = theta_s + A_s_new e` (`docs/method.md`, *The equations*; the paper's
/// eq. (5) is misprinted). New rule, by [`Eq5Reading`]: `w_s - v_i` (derived, the default),
/// `w_s - u` (as printed), `(u - v_i) + (w_s - v_f)` (full). Old rule: `u - v_f`.
#[inline]
pub fn posture_error(
    rule: Rule,
    reading: Eq5Reading,
    u: &[f64; 4],
    v_i: &[f64; 4],
    v_f: &[f64; 4],
    w_s: &[f64; 4],
) -> [f64; 4] {
    match (rule, reading) {
        (Rule::Old, _) => sub4(u, v_f),
        (Rule::New, Eq5Reading::Derived) => sub4(w_s, v_i),
        (Rule::New, Eq5Reading::Printed) => sub4(w_s, u),
        // A (u - v_i) + A (w_s - v_f) = A (u - v_i + w_s - v_f)
        (Rule::New, Eq5Reading::Full) => {
            let a = sub4(u, v_i);
            let b = sub4(w_s, v_f);
            [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
        }
    }
}

/// Eq. (5), the posture target: `theta* = theta_s + A_s_new e`, `e` from [`posture_error`].
/// Returns whether every angle is finite (eq. (6) is skipped otherwise).
#[inline]
pub fn posture_target(
    theta_s: &[f64],
    a_new: &[f64],
    e: &[f64; 4],
    theta_star: &mut [f64],
) -> bool {
    mat_vec(a_new, e, theta_star);
    let mut finite = true;
    for (ts, &th) in theta_star.iter_mut().zip(theta_s) {
        *ts += th;
        finite &= ts.is_finite();
    }
    finite
}

/// The Kohonen step for one neuron with factor `a = eps h_rs` (unnumbered in the paper, which
/// takes it from \[9,10\]; `docs/method.md`, *The trial*): `w_r = (1 - a) w_r + a u`, the expression of
/// [`som_lattice::kohonen_step`].
#[inline]
pub fn kohonen_move(w: &mut [f64; 4], u: &[f64; 4], a: f64) {
    let b = 1.0 - a;
    for k in 0..4 {
        w[k] = b * w[k] + a * u[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq3_makes_a_star_map_dv_onto_the_executed_move() {
        // A (5 x 4), a gross and a fine observation: after eq. (3), A* dv == A (u - v_i) = dtheta.
        let a: Vec<f64> = (0..20).map(|i| ((i * 7 % 11) as f64 - 5.0) / 3.0).collect();
        let u = [0.1, -0.2, 0.3, 0.05];
        let v_i = [0.4, 0.1, -0.1, 0.2];
        let v_f = [0.12, -0.15, 0.25, 0.07];
        let mut dtheta = [0.0; 5];
        fine_move(&a, &u, &v_i, &mut dtheta);
        let dv = sub4(&v_f, &v_i);
        let mut a_star = vec![0.0; 20];
        assert!(jacobian_update(
            &a,
            &sub4(&u, &v_f),
            &dv,
            1e-12,
            &mut a_star
        ));
        let mut back = [0.0; 5];
        mat_vec(&a_star, &dv, &mut back);
        for j in 0..5 {
            assert!(
                (back[j] - dtheta[j]).abs() < 1e-12,
                "{j}: {} vs {}",
                back[j],
                dtheta[j]
            );
        }
    }

    #[test]
    fn executed_eq3_maps_dv_onto_the_executed_move_and_agrees_with_eq3() {
        let a: Vec<f64> = (0..20).map(|i| ((i * 7 % 11) as f64 - 5.0) / 3.0).collect();
        let (u, v_i, v_f) = (
            [0.1, -0.2, 0.3, 0.05],
            [0.4, 0.1, -0.1, 0.2],
            [0.12, -0.15, 0.25, 0.07],
        );
        let dv = sub4(&v_f, &v_i);
        let dtheta = [0.3, -0.1, 0.05, 0.2, -0.4];
        let mut a_star = vec![0.0; 20];
        assert!(jacobian_update_executed(
            &a,
            &dtheta,
            &dv,
            1.0,
            0.0,
            1e-12,
            &mut a_star
        ));
        let mut back = [0.0; 5];
        mat_vec(&a_star, &dv, &mut back);
        for j in 0..5 {
            assert!((back[j] - dtheta[j]).abs() < 1e-12, "{j}");
        }
        // With dtheta = A_s (u - v_i) it is eq. (3) (up to rounding); a half step goes half way.
        let mut planned = [0.0; 5];
        fine_move(&a, &u, &v_i, &mut planned);
        let mut paper = vec![0.0; 20];
        assert!(jacobian_update(&a, &sub4(&u, &v_f), &dv, 1e-12, &mut paper));
        let mut half = vec![0.0; 20];
        assert!(jacobian_update_executed(
            &a,
            &planned,
            &dv,
            0.5,
            0.0,
            1e-12,
            &mut a_star
        ));
        assert!(jacobian_update_executed(
            &a, &planned, &dv, 0.5, 0.0, 1e-12, &mut half
        ));
        for k in 0..20 {
            assert!(
                (a_star[k] - a[k] - 0.5 * (paper[k] - a[k])).abs() < 1e-12,
                "{k}"
            );
        }
        assert!(!jacobian_update_executed(
            &a, &dtheta, &[0.0; 4], 1.0, 0.0, 1e-9, &mut half
        ));
    }

    #[test]
    fn trust_region_clamps_only_long_moves() {
        let mut d = [3.0, 4.0];
        assert!(trust_region(&mut d, 1.0));
        assert!((d[0] - 0.6).abs() < 1e-15 && (d[1] - 0.8).abs() < 1e-15);
        let mut d = [0.3, 0.4];
        assert!(!trust_region(&mut d, 1.0));
        assert_eq!(d, [0.3, 0.4]);
    }

    #[test]
    fn eq3_skips_a_vanishing_dv() {
        let a = vec![1.0; 8];
        let mut a_star = vec![7.0; 8];
        assert!(!jacobian_update(
            &a,
            &[1.0; 4],
            &[0.0; 4],
            1e-9,
            &mut a_star
        ));
        assert!(!jacobian_update(
            &a,
            &[1.0; 4],
            &[f64::NAN; 4],
            1e-9,
            &mut a_star
        ));
        assert_eq!(a_star, vec![7.0; 8]);
    }

    #[test]
    fn share_output_moves_each_neuron_by_its_h() {
        let mut y = vec![0.0, 0.0, 10.0, 10.0];
        share_output(&mut y, &[2.0, 4.0], 0.5, &[1.0, 0.0]);
        assert_eq!(y, vec![1.0, 2.0, 10.0, 10.0]);
        step_toward(&mut y[2..], &[0.0, 0.0], 1.0);
        assert_eq!(y, vec![1.0, 2.0, 0.0, 0.0]);
    }
}
