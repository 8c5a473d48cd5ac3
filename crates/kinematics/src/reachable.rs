//! A proven bound on where the end effector can be: a sphere that holds the tip at every
//! posture within the joint limits ([`ReachableSphere`], from [`crate::Arm::reachable_sphere`]).

use glam::{DMat3, DVec3};

use crate::chain::Chain;

/// A sphere that holds the end effector at every posture within the joint limits: no posture
/// puts the tip farther than `radius` from `centre`. Proven, not sampled; made by
/// [`crate::Arm::reachable_sphere`]. A yaw-pitch arm's is its exact outer reach shell.
///
/// # A chain's sphere, and why it holds
/// A joint whose limits are one angle (`lo == hi`) is rigid there: it joins the links on either
/// side into one. Call the others the *moving* joints `0..m` (in chain order) and the rigid
/// bodies between them *links*: link `-1` is the base (with the world), link `k` runs from
/// moving joint `k` to moving joint `k + 1`, link `m - 1` carries the tip.
///
/// 1. Pick a point `c_k` on each moving joint's axis. Turning about an axis moves no point on
///    it, so `c_k` is fixed in both links that joint `k` joins, `k - 1` and `k`.
/// 2. Hence `c_0` is fixed in the world, and `c_k`, `c_{k+1}` are both fixed in link `k`: their
///    distance `L_k` is the same at every posture, as is `L_{m-1} = |tip - c_{m-1}|`.
/// 3. By the triangle inequality over `c_0, c_1, ..., c_{m-1}, tip`, every tip position lies
///    within `L_0 + ... + L_{m-1}` of `c_0`, whatever the angles (a translation along the first
///    moving joint's axis, say, costs nothing: choose `c_0` on it accordingly).
/// 4. With `c_k = p_k + s_k a_k` (joint `k`'s origin and unit axis), each `L_k` is the norm of
///    an affine function of `(s_k, s_{k+1})`, so the sum is convex in `s`. It is minimised by
///    Newton's method on a smoothed sum (a tridiagonal solve per step), keeping the best
///    iterate; any `s` gives a valid bound, so an inexact minimum costs tightness, not truth.
/// 5. Two consecutive terms through a joint `k >= 1` can be bounded together, using its limits.
///    Take `w = c_k - c_{k-1}` in joint `k`'s frame before its turn (both points are fixed in
///    link `k - 1`) and `v = c_{k+1} - c_k` in its frame after the turn (fixed in link `k`):
///    then `c_{k+1} - c_{k-1} = w + R(theta_k) v`, `R` turning about the axis `a`. Split along
///    `a`: `|w + R v|^2 = |w|^2 + |v|^2 + 2 (w_a v_a + rho cos(theta_k - phi))`, `rho` and
///    `phi` from the parts of `w` and `v` across the axis. Its largest value over `theta_k` in
///    `[lo, hi]` takes `cos = 1` if `phi + 2 pi j` lies in the limits for some integer `j`,
///    else the larger of the two ends. This pair bound is at most `L_{k-1} + L_k`,
///    and smaller when the parts along the axis differ or the limits keep `w` and `v` from
///    lining up (an elbow that cannot straighten).
/// 6. At the `s` of step 4, the path `c_0, ..., tip` is split into single terms and such pairs
///    (no two sharing a term) by a dynamic programme picking the split with the least sum; the
///    triangle inequality over the split bounds `|tip - c_0|` as in step 3.
///
/// The sphere's centre is `c_0` and its radius that least sum, widened by a rounding-level
/// slack so that tips computed by [`crate::Arm::end_effector`] on the boundary stay inside.
/// Joint 0's own limits are not used (the sphere is round about its axis), nor is any more than
/// a pair at a time, so an arm whose limits cut its reach in other ways gets a looser bound.
///
/// # Example
/// ```
/// use kinematics::{Arm, DVec3};
///
/// let arm = Arm::paper_five_joint();
/// let sphere = arm.reachable_sphere();
/// assert!(sphere.contains(arm.end_effector(&[0.3, 0.2, -0.4, 0.1, 0.0])));
/// assert!(!sphere.contains(DVec3::new(1.0, 0.0, 0.3)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachableSphere {
    /// The centre, in the world, metres.
    pub centre: DVec3,
    /// The radius, metres; finite and `>= 0`.
    pub radius: f64,
}

impl ReachableSphere {
    /// Whether `p` lies in the closed ball. False for a non-finite `p`.
    pub fn contains(&self, p: DVec3) -> bool {
        p.is_finite() && p.distance(self.centre) <= self.radius
    }
}

/// Relative rounding slack added to a radius, as the yaw-pitch arm's reach shell has.
pub(crate) const SLACK: f64 = 1e-12;

/// Newton steps of the axis-point search per smoothing level; it usually settles in a few.
const NEWTON_STEPS: usize = 50;

/// A moving joint, relative to the previous moving joint's turned frame (or, for the first,
/// to the world): the fixed rotation and translation to its own frame, its unit axis there,
/// and its limits.
struct Moving {
    rot: DMat3,
    trans: DVec3,
    axis: DVec3,
    limits: [f64; 2],
}

/// The chain with its rigid joints folded into the fixed transforms: the moving joints and the
/// tip in the last one's turned frame (in the world when no joint moves).
fn moving_joints(chain: &Chain) -> (Vec<Moving>, DVec3) {
    let (mut rot, mut trans) = (chain.base_rot, chain.base_trans);
    let mut out = Vec::with_capacity(chain.links.len());
    for (link, &[lo, hi]) in chain.links.iter().zip(&chain.limits) {
        trans += rot * link.trans;
        rot *= link.rot;
        if lo < hi {
            out.push(Moving {
                rot,
                trans,
                axis: link.axis,
                limits: [lo, hi],
            });
            (rot, trans) = (DMat3::IDENTITY, DVec3::ZERO);
        } else {
            rot *= DMat3::from_axis_angle(link.axis, lo);
        }
    }
    (out, trans + rot * chain.tip)
}

/// The gaps `c_{k+1} - c_k` (and `tip - c_{m-1}` last), each in moving joint `k`'s turned
/// frame, as affine functions of the axis offsets `s` (`c_k = p_k + s_k a_k`):
/// `gap_k = base[k] - s_k axis[k] + s_{k+1} next[k]`, `next[m - 1]` being zero.
struct Gaps {
    base: Vec<DVec3>,
    axis: Vec<DVec3>,
    next: Vec<DVec3>,
}

impl Gaps {
    fn new(joints: &[Moving], tip: DVec3) -> Gaps {
        let after = |k: usize| joints.get(k + 1);
        let m = joints.len();
        Gaps {
            base: (0..m).map(|k| after(k).map_or(tip, |n| n.trans)).collect(),
            axis: joints.iter().map(|j| j.axis).collect(),
            next: (0..m)
                .map(|k| after(k).map_or(DVec3::ZERO, |n| n.rot * n.axis))
                .collect(),
        }
    }

    fn at(&self, s: &[f64], out: &mut [DVec3]) {
        for (k, d) in out.iter_mut().enumerate() {
            let next = s.get(k + 1).map_or(DVec3::ZERO, |&t| t * self.next[k]);
            *d = self.base[k] - s[k] * self.axis[k] + next;
        }
    }
}

fn path_length(gaps: &[DVec3]) -> f64 {
    gaps.iter().map(|d| d.length()).sum()
}

/// Step 4: the axis offsets `s` minimising the sum of the gaps' lengths, from `s = 0` (the
/// joints' origins), keeping the best iterate. Damped Newton steps on the smoothed sum
/// `sum_k sqrt(|gap_k|^2 + eps^2)` (its Hessian is tridiagonal: gap `k` involves only `s_k` and
/// `s_{k+1}`), `eps` shrinking from 1e-3 to 1e-9 of the arm's size, since the true sum has kinks
/// where a gap closes (axes that meet) and Newton converges fast only on smooth functions.
fn axis_offsets(gaps: &Gaps) -> Vec<f64> {
    let m = gaps.base.len();
    let mut s = vec![0.0; m];
    let mut d = vec![DVec3::ZERO; m];
    gaps.at(&s, &mut d);
    let scale = path_length(&d);
    let mut best = (scale, s.clone());
    if scale == 0.0 {
        return s;
    }
    let smoothed = |d: &[DVec3], eps: f64| -> f64 {
        d.iter()
            .map(|g| (g.length_squared() + eps * eps).sqrt())
            .sum()
    };
    let (mut diag, mut off, mut step) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let mut grad = vec![0.0; m];
    let (mut trial, mut trial_gaps) = (vec![0.0; m], vec![DVec3::ZERO; m]);
    let mut eps = 1e-3 * scale;
    while eps >= 1e-9 * scale {
        for _ in 0..NEWTON_STEPS {
            diag.fill(0.0);
            off.fill(0.0);
            grad.fill(0.0);
            for k in 0..m {
                let g = d[k];
                let f = (g.length_squared() + eps * eps).sqrt();
                // The Hessian of sqrt(|g|^2 + eps^2) in g is (I - g g^T / f^2) / f; the
                // coefficients of s_k and s_{k+1} in gap k are u = -a_k and v.
                let (u, v) = (-gaps.axis[k], gaps.next[k]);
                let hess = |x: DVec3, y: DVec3| (x.dot(y) - x.dot(g) * y.dot(g) / (f * f)) / f;
                diag[k] += hess(u, u);
                grad[k] += u.dot(g) / f;
                if k + 1 < m {
                    diag[k + 1] += hess(v, v);
                    off[k] += hess(u, v);
                    grad[k + 1] += v.dot(g) / f;
                }
            }
            for (x, g) in step.iter_mut().zip(&grad) {
                *x = -g;
            }
            if !solve_tridiagonal(&diag, &off, &mut step) {
                break;
            }
            let slope: f64 = grad.iter().zip(&step).map(|(g, x)| g * x).sum();
            // Newton's decrement: -slope / 2 estimates how far the smoothed sum is from its
            // minimum.
            if slope.is_nan() || slope >= -1e-13 * scale {
                break;
            }
            let now = smoothed(&d, eps);
            let mut t = 1.0;
            let accepted = loop {
                for ((x, s), dx) in trial.iter_mut().zip(&s).zip(&step) {
                    *x = s + t * dx;
                }
                gaps.at(&trial, &mut trial_gaps);
                if smoothed(&trial_gaps, eps) <= now + 1e-4 * t * slope {
                    break true;
                }
                t *= 0.5;
                if t < 1e-10 {
                    break false;
                }
            };
            if !accepted {
                break;
            }
            s.copy_from_slice(&trial);
            d.copy_from_slice(&trial_gaps);
            let length = path_length(&d);
            if length < best.0 {
                best = (length, s.clone());
            }
        }
        eps *= 1e-3;
    }
    best.1
}

/// Solves the symmetric tridiagonal system with diagonal `diag` and off-diagonal `off[k]`
/// (between `k` and `k + 1`) in place of `rhs` (Thomas' algorithm, stable for the positive
/// definite systems here). False if a pivot is not positive.
fn solve_tridiagonal(diag: &[f64], off: &[f64], rhs: &mut [f64]) -> bool {
    let m = diag.len();
    let mut c = vec![0.0; m];
    let mut pivot = diag[0];
    for k in 0..m {
        if k > 0 {
            pivot = diag[k] - off[k - 1] * c[k - 1];
            rhs[k] -= off[k - 1] * rhs[k - 1];
        }
        if !(pivot.is_finite() && pivot > 0.0) {
            return false;
        }
        c[k] = off[k] / pivot;
        rhs[k] /= pivot;
    }
    for k in (0..m.saturating_sub(1)).rev() {
        rhs[k] -= c[k] * rhs[k + 1];
    }
    true
}

/// Step 5: the largest `|w + R(theta) v|` over `theta` in `limits`, `R` turning about the unit
/// `axis`.
fn pair_bound(w: DVec3, v: DVec3, axis: DVec3, [lo, hi]: [f64; 2]) -> f64 {
    let (wa, va) = (w.dot(axis), v.dot(axis));
    // w . R(theta) v = wa va + x cos(theta) + y sin(theta) = wa va + rho cos(theta - phi).
    let x = w.dot(v) - wa * va;
    let y = w.dot(axis.cross(v));
    let (rho, phi) = (x.hypot(y), y.atan2(x));
    let tau = std::f64::consts::TAU;
    let aligned = hi - lo >= tau || phi + tau * ((lo - phi) / tau).ceil() <= hi;
    let best_cos = if aligned {
        1.0
    } else {
        (lo - phi).cos().max((hi - phi).cos())
    };
    let sq = w.length_squared() + v.length_squared() + 2.0 * (wa * va + rho * best_cos);
    sq.max(0.0).sqrt()
}

/// Step 6: the least sum over splits of the gaps into singles and pairs through a joint.
fn split_bound(joints: &[Moving], d: &[DVec3]) -> f64 {
    let m = d.len();
    // best[k]: the least bound on the first k gaps.
    let mut best = vec![0.0; m + 1];
    for k in 0..m {
        let single = best[k] + d[k].length();
        best[k + 1] = if k == 0 {
            single
        } else {
            let j = &joints[k];
            // Gap k - 1 is in the previous joint's turned frame; j.rot takes it to joint k's.
            let w = j.rot.transpose() * d[k - 1];
            single.min(best[k - 1] + pair_bound(w, d[k], j.axis, j.limits))
        };
    }
    best[m]
}

/// The chain's reach sphere (the proof is in [`ReachableSphere`]'s docs).
pub(crate) fn chain_reachable_sphere(chain: &Chain) -> ReachableSphere {
    let (joints, tip) = moving_joints(chain);
    let Some(first) = joints.first() else {
        // Nothing moves: the tip is where it is.
        return ReachableSphere {
            centre: tip,
            radius: SLACK * tip.length(),
        };
    };
    let gaps = Gaps::new(&joints, tip);
    let s = axis_offsets(&gaps);
    let mut d = vec![DVec3::ZERO; joints.len()];
    gaps.at(&s, &mut d);
    let radius = split_bound(&joints, &d);
    let centre = first.trans + s[0] * (first.rot * first.axis);
    // Rounding in the forward kinematics grows with the coordinates' size, not only the arm's.
    let size = chain.total_length() + radius + centre.length() + chain.base_trans.length();
    ReachableSphere {
        centre,
        radius: radius + SLACK * size,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn pair_bound_by_hand() {
        let z = DVec3::Z;
        // Two unit arms about z: straight when unlimited (2), folded at most to 90 degrees when
        // the joint may only turn in [pi/2, pi] from straight: sqrt 2.
        let (w, v) = (DVec3::X, DVec3::X);
        assert!((pair_bound(w, v, z, [-PI, PI]) - 2.0).abs() < 1e-15);
        let folded = pair_bound(w, v, z, [FRAC_PI_2, PI]);
        assert!((folded - 2f64.sqrt()).abs() < 1e-15, "{folded}");
        // Parts along the axis in opposite directions cancel: (0,0,1) then (1,0,-1).
        let b = pair_bound(z, DVec3::new(1.0, 0.0, -1.0), z, [-PI, PI]);
        assert!((b - 1.0).abs() < 1e-15, "{b}");
        // Alignment found at another turn: phi = 0 lies in [2 pi - 0.1, 2 pi + 0.1].
        let b = pair_bound(w, v, z, [2.0 * PI - 0.1, 2.0 * PI + 0.1]);
        assert!((b - 2.0).abs() < 1e-15, "{b}");
    }

    #[test]
    fn tridiagonal_solve() {
        // [[2, 1, 0], [1, 3, 1], [0, 1, 2]] x = [3, 5, 3] has x = 1.
        let mut rhs = [3.0, 5.0, 3.0];
        assert!(solve_tridiagonal(
            &[2.0, 3.0, 2.0],
            &[1.0, 1.0, 0.0],
            &mut rhs
        ));
        for x in rhs {
            assert!((x - 1.0).abs() < 1e-14, "{rhs:?}");
        }
    }
}
