//! The fused, bit-exact last step of a trial: eq. (4) (when shared), eq. (6) and the Kohonen step
//! for every neuron, each neuron by [`equations::step_toward`] and [`equations::kohonen_move`],
//! skipping the neurons whose update provably changes no bit. On a lattice [`BoxPass`] does it:
//! the neurons of a box around the winner outside which no update changes a bit (the whole
//! lattice while the neighbourhood is wide), in runs whose `h` are products of per-axis factors in
//! the order of `som_lattice::Lattice::neighbourhood_into`; [`Pass`], neuron by neuron over
//! given `h` and `h'`, is the pass of other topologies and the fallback without a box proof.
//! `super::reference` is the same update without the skipping, and the tests hold them equal.

use crate::equations;

/// `2^-k` for `0 <= k <= 1022`, exactly.
const fn pow2_neg(k: u64) -> f64 {
    f64::from_bits((1023 - k) << 52)
}

/// Factors below this (`eps h < 2^-57`) leave `1 - eps h` exactly 1 and move a number `y` by less
/// than half its ulp unless the update's other operand is large relative to `y`: the test of
/// [`Pass::still`].
const TINY: f64 = pow2_neg(57);
/// Below this `h` the Kohonen step's products approach the subnormal range.
const W_TINY: f64 = pow2_neg(900);
/// `2^-56`, the margin of [`Pass::still`].
const MARGIN: f64 = pow2_neg(56);
/// Numbers smaller than this in magnitude (zeros included) are never proven still: near the
/// subnormal range the absolute rounding error of a product is no longer negligible.
const Y_MIN: f64 = pow2_neg(1000);

/// The shared update of every neuron `r` after a trial, in one pass over the neurons:
/// eq. (4) `A_r += eps' h'_rs (A* - A_r)` (if `a_star`), eq. (6) `theta_r += eps' h'_rs
/// (theta* - theta_r)` (if `theta_star`) and the Kohonen step `w_r = (1 - a) w_r + a u` with
/// `a = eps h_rs`: the same expressions as [`equations::share_output`] and
/// [`som_lattice::kohonen_step`], so the same numbers to the bit.
///
/// Exact mode (`cut = cut_out = 0`) skips only neurons whose update provably leaves every bit in
/// place: a factor that is exactly 0 (adding `0 * x` is the identity; the one bit it could change
/// is the sign of a stored `-0.0`, which no trial produces), or one so small that every product
/// rounds away ([`Pass::still`]). That second test is what keeps subnormal `h` (about 70 ns per
/// operation on this CPU) out of the late trials. The truncated mode also skips neurons whose
/// `h'` (for `A`, `theta`) or `h` (for `w`) is below its cutoff.
pub(super) struct Pass<'a> {
    pub(super) a_star: Option<&'a [f64]>,
    pub(super) theta_star: Option<&'a [f64]>,
    pub(super) eps_out: f64,
    pub(super) h_out: &'a [f64],
    pub(super) eps: f64,
    pub(super) h: &'a [f64],
    pub(super) u: &'a [f64; 4],
    /// `h'` below this is skipped (0 in the exact mode).
    pub(super) cut_out: f64,
    /// `h` below this is skipped (0 in the exact mode).
    pub(super) cut: f64,
}

/// The smallest `|y|` of `ys` (NaN never occurs: the network is finite). Two independent lanes
/// (`a < b ? a : b`, the form of `minpd`) so the compiler vectorises instead of chaining.
#[inline(always)]
fn min_abs(ys: &[f64]) -> f64 {
    let mut m = [f64::INFINITY; 2];
    let mut pairs = ys.chunks_exact(2);
    for p in &mut pairs {
        for j in 0..2 {
            let y = p[j].abs();
            m[j] = if y < m[j] { y } else { m[j] };
        }
    }
    for &y in pairs.remainder() {
        let y = y.abs();
        m[0] = if y < m[0] { y } else { m[0] };
    }
    if m[0] < m[1] { m[0] } else { m[1] }
}

/// Lowers `lanes[k]` to `|y|` for every `y` of `ys` at `k` modulo 4: element by element, the form
/// of `minpd` on two pairs of lanes, so that a run of neurons folds into four running minima
/// without a reduction per neuron ([`least_lane`] at the end).
#[inline(always)]
fn fold_abs(lanes: &mut [f64; 4], ys: &[f64]) {
    let (quads, rest) = ys.as_chunks::<4>();
    for q in quads {
        for k in 0..4 {
            lanes[k] = lesser(q[k].abs(), lanes[k]);
        }
    }
    for (lane, y) in lanes.iter_mut().zip(rest) {
        *lane = lesser(y.abs(), *lane);
    }
}

/// [`fold_abs`] on two lanes, a last odd `y` into `odd`.
#[inline(always)]
fn fold_abs2(lanes: &mut [f64; 2], odd: &mut f64, ys: &[f64]) {
    let (pairs, rest) = ys.as_chunks::<2>();
    for p in pairs {
        for k in 0..2 {
            lanes[k] = lesser(p[k].abs(), lanes[k]);
        }
    }
    for y in rest {
        *odd = lesser(y.abs(), *odd);
    }
}

/// The least of four lanes ([`fold_abs`]).
#[inline(always)]
fn least_lane(lanes: &[f64; 4]) -> f64 {
    lesser(lesser(lanes[0], lanes[2]), lesser(lanes[1], lanes[3]))
}

/// `a < b ? a : b` (the form of `minsd`).
#[inline(always)]
fn lesser(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// The smallest `|y|` of four (as [`min_abs`]).
#[inline(always)]
fn min_abs4(y: &[f64; 4]) -> f64 {
    let m = [
        lesser(y[0].abs(), y[2].abs()),
        lesser(y[1].abs(), y[3].abs()),
    ];
    lesser(m[0], m[1])
}

/// The largest `|y|` of `ys`.
#[inline(always)]
fn max_abs(ys: &[f64]) -> f64 {
    // `y > m ? y : m`, the form of `maxsd` (NaN never occurs: the targets are finite).
    ys.iter()
        .fold(0.0, |m: f64, y| if y.abs() > m { y.abs() } else { m })
}

impl Pass<'_> {
    /// Whether an update with factor `f = fl(eps h) <= h` (as `h < TINY`) provably leaves every `y`
    /// of a row unchanged, to the bit, given `y_min = min |y|` and `scale = fl(2^-56 / T)`, where
    /// `T` bounds the other operand (`|y* |` for eqs. 4 and 6, `|u|` for the Kohonen step).
    ///
    /// Kohonen step `y = fl(fl(1 - f) y + fl(f u))`: `1 - f` rounds to 1 as `f < 2^-54`, so `y` is
    /// unchanged if `p = fl(f u)` is below half of `y`'s ulp, i.e. if `|p| < |y| 2^-54`. Eqs. (4)
    /// and (6), `y + fl(f fl(y* - y))`: `|p| <= h (T + |y|)(1 + 2^-53)^2 + 2^-1075` (the last term
    /// the absolute error of a subnormal product). With `h < fl(y_min scale)` and `h < 2^-57` this
    /// is below `|y| (2^-56 + 2^-57)(1 + 2^-50) + 2^-1075 < |y| 2^-54` for `|y| >= 2^-1000`.
    #[inline(always)]
    fn still(h: f64, y_min: f64, scale: f64) -> bool {
        // Only compares and one product of normal numbers: a subnormal `h` is never multiplied.
        y_min >= Y_MIN && h < y_min * scale
    }

    /// `fl(2^-56 / t)` (`+inf` for `t = 0`: then the products are exact zeros).
    #[inline(always)]
    fn scale(t: f64) -> f64 {
        MARGIN / t
    }

    /// One neuron: eqs. (4) and (6) on its rows `ar`, `tr` with factor `h'` = `ho`, the Kohonen
    /// step on `wr` with `h` = `hr`. `TRUNC` adds the cutoffs (a constant, so the exact mode
    /// carries no extra compare). Called with rows of a fixed length, it unrolls and vectorises.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn node<const TRUNC: bool>(
        &self,
        (ar, tr, wr): (&mut [f64], &mut [f64], &mut [f64; 4]),
        (ho, hr): (f64, f64),
        (a_star, t_star): (Option<&[f64]>, Option<&[f64]>),
        u: &[f64; 4],
        (out_scale, w_scale): (f64, f64),
    ) {
        let outputs = a_star.is_some() || t_star.is_some();
        // Usually `h' >= 2^-57` (a wide neighbourhood) or exactly 0 (a narrow one).
        let out_live = if ho >= TINY {
            !TRUNC || ho >= self.cut_out
        } else {
            ho != 0.0 && (!TRUNC || ho >= self.cut_out) && {
                let ya = if a_star.is_some() {
                    min_abs(ar)
                } else {
                    f64::INFINITY
                };
                let yt = if t_star.is_some() {
                    min_abs(tr)
                } else {
                    f64::INFINITY
                };
                !Self::still(ho, ya.min(yt), out_scale)
            }
        };
        if outputs && out_live {
            // Only now `eps' h'`: for a subnormal `h'` it would itself cost ~70 ns.
            let g = self.eps_out * ho;
            if g != 0.0 {
                if let Some(t) = a_star {
                    equations::step_toward(ar, t, g);
                }
                if let Some(t) = t_star {
                    equations::step_toward(tr, t, g);
                }
            }
        }
        // For `w` the test costs about what the update does: only worth it where the update would
        // take subnormal operands (`eps h`, `eps h u`) at ~70 ns each.
        let w_live = if hr >= W_TINY {
            !TRUNC || hr >= self.cut
        } else {
            hr != 0.0 && (!TRUNC || hr >= self.cut) && !Self::still(hr, min_abs(wr), w_scale)
        };
        if w_live {
            let ak = self.eps * hr;
            if ak != 0.0 {
                equations::kohonen_move(wr, u, ak);
            }
        }
    }

    /// `(out_scale, w_scale)` of [`Pass::still`] for this trial's targets and input.
    fn scales(&self) -> (f64, f64) {
        let t = max_abs(self.a_star.unwrap_or(&[])).max(max_abs(self.theta_star.unwrap_or(&[])));
        (Self::scale(t), Self::scale(max_abs(self.u)))
    }

    /// The pass over all neurons, exact or truncated.
    pub(super) fn run(&self, n: usize, a: &mut [f64], theta: &mut [f64], w: &mut [[f64; 4]]) {
        match (n, self.cut > 0.0 || self.cut_out > 0.0) {
            (3, false) => self.run_fixed::<3, 12, false>(a, theta, w),
            (5, false) => self.run_fixed::<5, 20, false>(a, theta, w),
            (6, false) => self.run_fixed::<6, 24, false>(a, theta, w),
            (7, false) => self.run_fixed::<7, 28, false>(a, theta, w),
            (3, true) => self.run_fixed::<3, 12, true>(a, theta, w),
            (5, true) => self.run_fixed::<5, 20, true>(a, theta, w),
            (6, true) => self.run_fixed::<6, 24, true>(a, theta, w),
            (7, true) => self.run_fixed::<7, 28, true>(a, theta, w),
            (_, false) => self.run_dyn::<false>(n, a, theta, w),
            (_, true) => self.run_dyn::<true>(n, a, theta, w),
        }
    }

    /// The pass for `N` joints (`M = 4 N`): fixed-size rows unroll and vectorise.
    fn run_fixed<const N: usize, const M: usize, const TRUNC: bool>(
        &self,
        a: &mut [f64],
        theta: &mut [f64],
        w: &mut [[f64; 4]],
    ) {
        let nodes = w.len();
        assert!(a.len() == nodes * M && theta.len() == nodes * N && self.h.len() == nodes);
        assert!(self.h_out.len() == nodes);
        // Local copies: provably not aliased with the rows, so the row loops vectorise.
        let a_star: Option<[f64; M]> = self.a_star.map(|x| x.try_into().expect("4 n entries"));
        let t_star: Option<[f64; N]> = self.theta_star.map(|x| x.try_into().expect("n entries"));
        let u = *self.u;
        let scales = self.scales();
        let rows = a
            .chunks_exact_mut(M)
            .zip(theta.chunks_exact_mut(N))
            .zip(w.iter_mut())
            .zip(self.h_out.iter().zip(self.h));
        for (((ar, tr), wr), (&ho, &hr)) in rows {
            let ar: &mut [f64; M] = ar.try_into().expect("rows of M");
            let tr: &mut [f64; N] = tr.try_into().expect("rows of N");
            let stars = (
                a_star.as_ref().map(|x| &x[..]),
                t_star.as_ref().map(|x| &x[..]),
            );
            self.node::<TRUNC>((ar, tr, wr), (ho, hr), stars, &u, scales);
        }
    }

    /// The same pass for any joint count.
    fn run_dyn<const TRUNC: bool>(
        &self,
        n: usize,
        a: &mut [f64],
        theta: &mut [f64],
        w: &mut [[f64; 4]],
    ) {
        let scales = self.scales();
        let rows = a
            .chunks_exact_mut(4 * n)
            .zip(theta.chunks_exact_mut(n))
            .zip(w.iter_mut())
            .zip(self.h_out.iter().zip(self.h));
        for (((ar, tr), wr), (&ho, &hr)) in rows {
            let stars = (self.a_star, self.theta_star);
            self.node::<TRUNC>((ar, tr, wr), (ho, hr), stars, self.u, scales);
        }
    }
}

/// The winner index of `w` ([`som_lattice::WinnerIndex`]), which may lag behind `w`.
#[derive(Clone, Debug, Default)]
pub(super) struct Winners {
    index: som_lattice::WinnerIndex<4>,
    /// Whether `index` lags behind `w`: left so by a pass that moved most of the lattice (a wide
    /// neighbourhood), after which scanning `w` once costs less than refilling every block.
    stale: bool,
}

impl Winners {
    /// The index of `w`.
    pub(super) fn new(w: &[[f64; 4]]) -> Self {
        Winners {
            index: som_lattice::WinnerIndex::new(w),
            stale: false,
        }
    }

    /// Whether the index lags behind `w`.
    pub(super) fn lags(&self) -> bool {
        self.stale
    }

    /// Makes the index that of `w`.
    pub(super) fn refill(&mut self, w: &[[f64; 4]]) {
        self.index.refill(w);
        self.stale = false;
    }

    /// The winner for `u` among `w` (the weights the index follows): [`som_lattice::winner`],
    /// by the index unless it lags behind.
    pub(super) fn winner(&self, w: &[[f64; 4]], u: &[f64; 4]) -> usize {
        if self.stale {
            som_lattice::winner(w, u)
        } else {
            self.index.winner(u)
        }
    }
}

mod boxed;
pub(super) use boxed::{BoxPass, BoxScratch};
#[cfg(test)]
mod tests;
