//! The box pass: on a lattice, the neurons of a box around the winner in runs of per-axis
//! factors (see the parent module).

use super::{
    Pass, TINY, Winners, Y_MIN, fold_abs, fold_abs2, least_lane, lesser, min_abs, min_abs4,
    pow2_neg,
};
use crate::equations;

/// The most lattice axes the box pass handles (a lattice with more takes [`Pass`]).
pub(in crate::network) const MAX_DIMS: usize = 8;

/// `2^-60`: a learning rate below this takes [`Pass`] (so `eps h` stays normal in the box).
const EPS_MIN: f64 = pow2_neg(60);

/// Whether the products of `dims` factors `>= thr` (and a rate `>= 2^-60`) stay normal: the box
/// pass multiplies in hardware, where a subnormal operand costs a microcode assist.
fn normal_products(thr: f64, dims: usize) -> bool {
    // thr >= 2^e with e the unbiased exponent of thr (thr normal).
    let e = (thr.to_bits() >> 52) as i64 - 1023;
    thr >= f64::MIN_POSITIVE && e * dims as i64 >= -960
}

/// A lower bound on `min |y|` over the numbers of one quantity of every neuron (`w`, or `A` and
/// `theta` together), kept while the neighbourhood is narrow: refreshed by a full scan when it was
/// not kept or every [`Floor::REFRESH`] trials, lowered by every neuron the box pass updates.
#[derive(Clone, Copy, Debug, Default)]
pub(in crate::network) struct Floor {
    /// Whether `value` bounds the current state.
    valid: bool,
    value: f64,
    /// The trial of the last full scan.
    at: u64,
}

impl Floor {
    /// Trials between full scans: the bound only falls between them, so a number that passed
    /// near 0 and moved on stops shrinking the box at the next scan.
    const REFRESH: u64 = 256;

    /// The bound for trial `t`, scanning `all` (every number of the quantity) if needed.
    fn get(&mut self, t: u64, all: &[&[f64]]) -> f64 {
        if !self.valid || t.wrapping_sub(self.at) >= Self::REFRESH {
            self.value = all
                .iter()
                .map(|ys| min_abs(ys))
                .fold(f64::INFINITY, f64::min);
            self.valid = true;
            self.at = t;
        }
        self.value
    }

    /// Lowers the bound by `ys`, numbers just written (when the bound is kept).
    #[inline(always)]
    pub(in crate::network) fn lower(&mut self, ys: &[f64]) {
        if self.valid {
            self.value = self.value.min(min_abs(ys));
        }
    }

    /// Lowers the bound to `y` (the least `|y|` of numbers just written) when it is kept.
    #[inline(always)]
    fn lower_to(&mut self, y: f64) {
        if self.valid {
            self.value = self.value.min(y);
        }
    }

    /// Forgets the bound (the state changed without [`Floor::lower`]).
    fn forget(&mut self) {
        self.valid = false;
    }
}

/// The per-trial state of the box pass that outlives a trial: the per-axis factor tables (per
/// `sigma`), the floors, and the buffers of [`LatticeBox::runs`].
#[derive(Clone, Debug, Default)]
pub(in crate::network) struct BoxScratch {
    pub(in crate::network) gauss_w: som_lattice::AxisGauss,
    pub(in crate::network) gauss_out: som_lattice::AxisGauss,
    pub(in crate::network) floor_w: Floor,
    pub(in crate::network) floor_out: Floor,
    inner: Vec<f64>,
    runs: Vec<Run>,
}

impl BoxScratch {
    /// Forgets both floors: the state changed outside the box pass.
    pub(in crate::network) fn forget_floors(&mut self) {
        self.floor_w.forget();
        self.floor_out.forget();
    }
}

/// Neurons `r .. r + len` of the lattice, neuron `r + i` with `h_rs = inner[at + i] * outer`
/// ([`LatticeBox::runs`]).
#[derive(Clone, Copy, Debug)]
struct Run {
    r: usize,
    at: usize,
    len: usize,
    outer: f64,
}

/// A box of the lattice around the winner, `lo[a] ..= hi[a]` on every axis `a`.
#[derive(Clone, Copy, Debug)]
struct LatticeBox {
    dims: usize,
    s: [usize; MAX_DIMS],
    lo: [usize; MAX_DIMS],
    hi: [usize; MAX_DIMS],
    shape: [usize; MAX_DIMS],
    strides: [usize; MAX_DIMS],
}

impl LatticeBox {
    /// The box of offsets `<= reach` from the winner at `s` on every axis.
    fn new(lattice: &som_lattice::Lattice, s: &[usize; MAX_DIMS], reach: usize) -> Self {
        let dims = lattice.dims();
        let mut b = LatticeBox {
            dims,
            s: *s,
            lo: [0; MAX_DIMS],
            hi: [0; MAX_DIMS],
            shape: [1; MAX_DIMS],
            strides: [0; MAX_DIMS],
        };
        let axes = s
            .iter()
            .zip(lattice.shape())
            .zip(lattice.strides())
            .enumerate();
        for (a, ((&sa, &side), &stride)) in axes {
            b.lo[a] = sa.saturating_sub(reach);
            b.hi[a] = (sa + reach).min(side - 1);
            b.shape[a] = side;
            b.strides[a] = stride;
        }
        b
    }

    /// Whether the box is the winner alone.
    fn is_winner_only(&self) -> bool {
        (0..self.dims).all(|a| self.lo[a] == self.hi[a])
    }

    /// The box's side along axis `a`.
    fn side(&self, a: usize) -> usize {
        self.hi[a] + 1 - self.lo[a]
    }

    /// The number of neurons in the box.
    fn volume(&self) -> usize {
        (0..self.dims).map(|a| self.side(a)).product()
    }

    /// The box as runs of neurons in increasing order (into `runs`, with their factors in
    /// `inner`): neuron `r + i` of a run has `h_rs = inner[at + i] * outer`, the product of
    /// [`som_lattice::Lattice::neighbourhood_into`] in its order, `g(d_0) * (g(d_1) * (.. *
    /// g(d_last)))`, so the same bits: `inner` holds the products over axes `1..` of the box,
    /// built from the last axis backwards as there, and `outer = g(d_0)`; on a lattice of one
    /// axis `inner` holds its factors and `outer = 1` (an exact product).
    ///
    /// A run is a row of the box along the last axis, or rows of one `c_0` that follow each other
    /// in the lattice (every axis after the second whole). Rows whose every `h` is below `skip`
    /// are left out (the greatest is where `c_last = s_last`: the product is monotone in each
    /// factor, and `g(0) = 1`).
    fn runs(&self, g: &[f64], inner: &mut Vec<f64>, runs: &mut Vec<Run>, skip: f64) {
        if self.dims == 3 {
            self.runs3(g, inner, runs, skip);
        } else {
            self.runs_any(g, inner, runs, skip);
        }
    }

    /// Adds a kept row to `runs`: to the last run if `joins` (the row before it, of the same
    /// `c_0`, was kept and the rows lie next to each other in the lattice and in `inner`).
    #[inline(always)]
    fn add_row(runs: &mut Vec<Run>, joins: bool, row: Run) {
        match runs.last_mut() {
            Some(last) if joins => last.len += row.len,
            _ => runs.push(row),
        }
    }

    /// [`LatticeBox::runs`] on the paper's three axes, in plain loops.
    fn runs3(&self, g: &[f64], inner: &mut Vec<f64>, runs: &mut Vec<Run>, skip: f64) {
        let factor = |a: usize, c: usize| g[c.abs_diff(self.s[a])];
        let (lo, hi) = (&self.lo, &self.hi);
        let len = self.side(2);
        inner.resize(self.side(1) * len, 0.0);
        let (first, rest) = inner.split_at_mut(len);
        // The last axis's factors along the box, `g(s - lo) .. g(1)` then `g(0) .. g(hi - s)`.
        let below = self.s[2] - lo[2];
        for (x, &gd) in first[..below].iter_mut().rev().zip(&g[1..=below]) {
            *x = gd;
        }
        first[below..].copy_from_slice(&g[..len - below]);
        for (row, c1) in rest.chunks_exact_mut(len).zip(lo[1] + 1..) {
            let g1 = factor(1, c1);
            for (x, &g2) in row.iter_mut().zip(first.iter()) {
                *x = g1 * g2;
            }
        }
        let g1 = factor(1, lo[1]);
        for x in first {
            *x *= g1;
        }
        runs.clear();
        let peak = self.s[2] - lo[2];
        let whole = lo[2] == 0 && hi[2] + 1 == self.shape[2];
        // The least of the rows' greatest factors: where it keeps a row, every row is kept.
        let low = inner[peak..]
            .iter()
            .step_by(len)
            .fold(1.0, |m, &p| lesser(p, m));
        for c0 in lo[0]..=hi[0] {
            let outer = factor(0, c0);
            let base = c0 * self.strides[0] + lo[2];
            if whole && low * outer >= skip {
                // Every row, one after the other in the lattice: one run.
                let r = base + lo[1] * self.strides[1];
                let len = inner.len();
                runs.push(Run {
                    r,
                    at: 0,
                    len,
                    outer,
                });
                continue;
            }
            let mut joins = false;
            for (k, c1) in (lo[1]..=hi[1]).enumerate() {
                let at = k * len;
                let keep = inner[at + peak] * outer >= skip;
                if keep {
                    let r = base + c1 * self.strides[1];
                    Self::add_row(runs, joins, Run { r, at, len, outer });
                }
                joins = keep && whole;
            }
        }
    }

    /// [`LatticeBox::runs`] on any number of axes.
    fn runs_any(&self, g: &[f64], inner: &mut Vec<f64>, runs: &mut Vec<Run>, skip: f64) {
        let (dims, last) = (self.dims, self.dims - 1);
        let factor = |a: usize, c: usize| g[c.abs_diff(self.s[a])];
        let len = self.side(last);
        let count: usize = (1.min(last)..dims).map(|a| self.side(a)).product();
        inner.resize(count, 0.0);
        for (x, c) in inner[..len].iter_mut().zip(self.lo[last]..) {
            *x = factor(last, c);
        }
        // Each axis before the last scales copies of the block of the axes after it, the copy
        // for its lowest coordinate in place (`g_a * p`: the same bits as `p * g_a`).
        let mut block = len;
        for a in (1..last).rev() {
            let (head, tail) = inner.split_at_mut(block);
            for (k, dst) in tail[..block * (self.side(a) - 1)]
                .chunks_exact_mut(block)
                .enumerate()
            {
                let ga = factor(a, self.lo[a] + k + 1);
                for (d, &p) in dst.iter_mut().zip(head.iter()) {
                    *d = ga * p;
                }
            }
            let ga = factor(a, self.lo[a]);
            for p in head.iter_mut() {
                *p *= ga;
            }
            block *= self.side(a);
        }
        runs.clear();
        if dims == 1 {
            runs.push(Run {
                r: self.lo[0],
                at: 0,
                len,
                outer: 1.0,
            });
            return;
        }
        let peak = self.s[last] - self.lo[last];
        let whole = (2..dims).all(|a| self.lo[a] == 0 && self.hi[a] + 1 == self.shape[a]);
        let low = inner[peak..]
            .iter()
            .step_by(len)
            .fold(1.0, |m, &p| lesser(p, m));
        for c0 in self.lo[0]..=self.hi[0] {
            let outer = factor(0, c0);
            let base = c0 * self.strides[0];
            if whole && low * outer >= skip {
                let r = base + self.lo[1] * self.strides[1];
                runs.push(Run {
                    r,
                    at: 0,
                    len: count,
                    outer,
                });
                continue;
            }
            // The rows of the inner box: an odometer over axes 1 .. last - 1.
            let mut c = self.lo;
            let mut r = base + (1..dims).map(|a| c[a] * self.strides[a]).sum::<usize>();
            let mut joins = false;
            for at in (0..count).step_by(len) {
                let keep = inner[at + peak] * outer >= skip;
                if keep {
                    Self::add_row(runs, joins, Run { r, at, len, outer });
                }
                joins = keep && whole;
                let mut a = last;
                while a > 1 {
                    a -= 1;
                    if c[a] < self.hi[a] {
                        c[a] += 1;
                        r += self.strides[a];
                        break;
                    }
                    r -= (c[a] - self.lo[a]) * self.strides[a];
                    c[a] = self.lo[a];
                }
            }
        }
    }
}

/// Eqs. (4) and (6) on the neurons of `runs` (factors in `inner`); the least `|y|` they leave
/// when `FLOOR` (else `+inf`).
#[inline(always)]
fn outputs_runs<const N: usize, const M: usize, const TRUNC: bool, const FLOOR: bool>(
    (a, theta): (&mut [[f64; M]], &mut [[f64; N]]),
    (runs, inner): (&[Run], &[f64]),
    stars: (Option<&[f64; M]>, Option<&[f64; N]>),
    rates: (f64, f64),
) -> f64 {
    let zero_a = [0.0; M];
    let zero_t = [0.0; N];
    let ab = (a, theta);
    match stars {
        (Some(sa), Some(st)) => {
            outputs_rows::<N, M, TRUNC, FLOOR, true, true>(ab, (runs, inner), (sa, st), rates)
        }
        (Some(sa), None) => {
            outputs_rows::<N, M, TRUNC, FLOOR, true, false>(ab, (runs, inner), (sa, &zero_t), rates)
        }
        (None, Some(st)) => {
            outputs_rows::<N, M, TRUNC, FLOOR, false, true>(ab, (runs, inner), (&zero_a, st), rates)
        }
        (None, None) => f64::INFINITY,
    }
}

/// [`outputs_runs`] with `A*` (if `HA`) and `theta*` (if `HT`). Not inlined: as a function of
/// its own the rows and the targets are known apart, so each neuron's rows vectorise.
#[inline(never)]
fn outputs_rows<
    const N: usize,
    const M: usize,
    const TRUNC: bool,
    const FLOOR: bool,
    const HA: bool,
    const HT: bool,
>(
    (a, theta): (&mut [[f64; M]], &mut [[f64; N]]),
    (runs, inner): (&[Run], &[f64]),
    (a_star, t_star): (&[f64; M], &[f64; N]),
    (eps_out, cut): (f64, f64),
) -> f64 {
    // `A`'s rows are whole quads; `theta`'s pairs and odd numbers in lanes of their own, so
    // that every pair read back is one the update stored (a read across two stores would wait
    // for both to retire instead of taking them from the store buffer).
    let mut lanes = [f64::INFINITY; 4];
    let (mut lanes_t, mut odd) = ([f64::INFINITY; 2], f64::INFINITY);
    for run in runs {
        let rows = a[run.r..run.r + run.len]
            .iter_mut()
            .zip(&mut theta[run.r..run.r + run.len])
            .zip(&inner[run.at..run.at + run.len]);
        for ((ar, tr), &p) in rows {
            let h = p * run.outer;
            if TRUNC && h < cut {
                continue;
            }
            if h.is_nan() {
                // Never (the factors are finite), but a loop with this exit is one the loop
                // vectoriser leaves alone: across neurons it would gather and scatter, where
                // each neuron's rows vectorise on their own (6 instructions a pair of numbers).
                break;
            }
            let g = eps_out * h;
            if HA {
                equations::step_toward(ar, a_star, g);
            }
            if HT {
                equations::step_toward(tr, t_star, g);
            }
            if FLOOR && HA {
                fold_abs(&mut lanes, ar);
            }
            if FLOOR && HT {
                fold_abs2(&mut lanes_t, &mut odd, tr);
            }
        }
    }
    lesser(
        least_lane(&lanes),
        lesser(lesser(lanes_t[0], lanes_t[1]), odd),
    )
}

/// The Kohonen step on the neurons of `run` (factors in `inner`); the least `|w|` they leave
/// when `FLOOR` (else `+inf`). With `winners`, each neuron updated is set there.
#[inline(always)]
fn kohonen_rows<const TRUNC: bool, const FLOOR: bool>(
    w: &mut [[f64; 4]],
    (run, inner): (&Run, &[f64]),
    (u, eps, cut): (&[f64; 4], f64, f64),
    mut winners: Option<&mut som_lattice::WinnerIndex<4>>,
) -> f64 {
    let mut w_min = f64::INFINITY;
    let rows = w[run.r..run.r + run.len]
        .iter_mut()
        .zip(&inner[run.at..run.at + run.len]);
    for (i, (wr, &p)) in rows.enumerate() {
        let h = p * run.outer;
        if TRUNC && h < cut {
            continue;
        }
        equations::kohonen_move(wr, u, eps * h);
        if FLOOR {
            w_min = lesser(min_abs4(wr), w_min);
        }
        if let Some(winners) = &mut winners {
            winners.set(run.r + i, wr);
        }
    }
    w_min
}

/// What the pass does to one quantity (`w`, or `A` and `theta`) beyond the winner's box.
#[derive(Clone, Copy, Debug)]
struct Bound {
    /// The threshold that bounds the box: outside it every `h` is below this.
    thr: f64,
    /// Neurons with `h` below this are skipped: their update provably changes no bit, or the
    /// cutoff drops it (0: none, in a wide neighbourhood).
    skip: f64,
    /// Whether the floor is kept: then every neuron updated lowers it.
    floor: bool,
}

/// What the box pass needs of a trial: [`Pass`]'s operands, without `h` (the pass computes it in
/// the box), and the lattice and winner.
pub(in crate::network) struct BoxPass<'a> {
    pub(in crate::network) pass: Pass<'a>,
    pub(in crate::network) lattice: &'a som_lattice::Lattice,
    pub(in crate::network) winner: usize,
    pub(in crate::network) sigma: f64,
    pub(in crate::network) sigma_out: f64,
    pub(in crate::network) trial: u64,
}

/// Boxes of at most this many neurons keep the winner index in step neuron by neuron
/// ([`som_lattice::WinnerIndex::set`]); larger ones refill its blocks.
const SET_MAX: usize = 64;

impl BoxPass<'_> {
    /// The bound of one quantity's box: outside the box every `h < thr`, and then every update
    /// there provably changes no bit ([`Pass::still`] with the floor, which bounds every neuron's
    /// `min |y|`) or is skipped by the cutoff `cut`; or the neighbourhood is wide, every factor
    /// at least [`TINY`], and the box is the lattice. `None`: no box proof (the floor is below
    /// `Y_MIN`); then [`Pass`] decides neuron by neuron.
    fn threshold(
        gauss: &mut som_lattice::AxisGauss,
        floor: &mut Floor,
        max_d: usize,
        (cut, scale, t): (f64, f64, u64),
        all: &[&[f64]],
    ) -> Option<Bound> {
        if cut >= TINY {
            // Every still-provable h is below the cutoff anyway.
            floor.forget();
            let thr = cut.min(0.5);
            return Some(Bound {
                thr,
                skip: cut,
                floor: false,
            });
        }
        if gauss.extent(TINY, max_d) == max_d {
            // A wide neighbourhood: the box is the whole lattice whatever the floor, and every
            // neuron but those below the cutoff is updated.
            floor.forget();
            return Some(Bound {
                thr: TINY,
                skip: cut,
                floor: false,
            });
        }
        let y_min = floor.get(t, all);
        if y_min < Y_MIN {
            // No proof that far-tail updates are still: only the cutoff (if any) bounds the box.
            return (cut > 0.0).then_some(Bound {
                thr: cut,
                skip: cut,
                floor: true,
            });
        }
        let thr = TINY.min(y_min * scale).max(cut);
        Some(Bound {
            thr,
            skip: thr,
            floor: true,
        })
    }

    /// Runs the pass; `false` if it did not (no box proof, or products that could leave the
    /// normal range): then the caller runs [`Pass`] with the full `h` and `h'`.
    pub(in crate::network) fn run(
        &self,
        bs: &mut BoxScratch,
        winners: &mut Winners,
        n: usize,
        (a, theta, w): (&mut [f64], &mut [f64], &mut [[f64; 4]]),
    ) -> bool {
        let p = &self.pass;
        let dims = self.lattice.dims();
        if dims > MAX_DIMS || p.eps < EPS_MIN || p.eps_out < EPS_MIN {
            bs.floor_w.forget();
            bs.floor_out.forget();
            return false;
        }
        let mut s = [0; MAX_DIMS];
        self.lattice.coords_into(self.winner, &mut s[..dims]);
        let max_d = (0..dims)
            .map(|k| s[k].max(self.lattice.shape()[k] - 1 - s[k]))
            .max()
            .unwrap_or(0);
        let (out_scale, w_scale) = p.scales();
        let outputs = p.a_star.is_some() || p.theta_star.is_some();
        bs.gauss_w.set_sigma(self.sigma);
        bs.gauss_out.set_sigma(self.sigma_out);
        let bound_out = if outputs {
            let all: [&[f64]; 2] = [a, theta];
            Self::threshold(
                &mut bs.gauss_out,
                &mut bs.floor_out,
                max_d,
                (p.cut_out, out_scale, self.trial),
                &all,
            )
        } else {
            Some(Bound {
                thr: 0.5,
                skip: 0.5,
                floor: true,
            })
        };
        let bound_w = Self::threshold(
            &mut bs.gauss_w,
            &mut bs.floor_w,
            max_d,
            (p.cut, w_scale, self.trial),
            &[w.as_flattened()],
        );
        let (Some(bound_out), Some(bound_w)) = (bound_out, bound_w) else {
            bs.floor_w.forget();
            bs.floor_out.forget();
            return false;
        };
        if !(normal_products(bound_out.thr, dims) && normal_products(bound_w.thr, dims)) {
            bs.floor_w.forget();
            bs.floor_out.forget();
            return false;
        }
        let trunc = p.cut > 0.0 || p.cut_out > 0.0;
        if outputs {
            let extent = bs.gauss_out.extent(bound_out.thr, max_d);
            let bx = LatticeBox::new(self.lattice, &s, extent);
            match (n, trunc) {
                _ if bx.is_winner_only() => self.outputs_winner(bs, n, a, theta),
                (3, false) => self.outputs::<3, 12, false>(bs, &bx, bound_out, a, theta),
                (5, false) => self.outputs::<5, 20, false>(bs, &bx, bound_out, a, theta),
                (6, false) => self.outputs::<6, 24, false>(bs, &bx, bound_out, a, theta),
                (7, false) => self.outputs::<7, 28, false>(bs, &bx, bound_out, a, theta),
                (3, true) => self.outputs::<3, 12, true>(bs, &bx, bound_out, a, theta),
                (5, true) => self.outputs::<5, 20, true>(bs, &bx, bound_out, a, theta),
                (6, true) => self.outputs::<6, 24, true>(bs, &bx, bound_out, a, theta),
                (7, true) => self.outputs::<7, 28, true>(bs, &bx, bound_out, a, theta),
                (_, false) => self.outputs_dyn::<false>(bs, &bx, bound_out, n, a, theta),
                (_, true) => self.outputs_dyn::<true>(bs, &bx, bound_out, n, a, theta),
            }
        }
        let bx = LatticeBox::new(self.lattice, &s, bs.gauss_w.extent(bound_w.thr, max_d));
        match (trunc, bound_w.floor) {
            (false, false) => self.kohonen::<false, false>(bs, &bx, bound_w, w, winners),
            (false, true) => self.kohonen::<false, true>(bs, &bx, bound_w, w, winners),
            (true, false) => self.kohonen::<true, false>(bs, &bx, bound_w, w, winners),
            (true, true) => self.kohonen::<true, true>(bs, &bx, bound_w, w, winners),
        }
        true
    }

    /// The Kohonen step on the box; `FLOOR`: lowering the floor by every neuron updated.
    fn kohonen<const TRUNC: bool, const FLOOR: bool>(
        &self,
        bs: &mut BoxScratch,
        bx: &LatticeBox,
        bound: Bound,
        w: &mut [[f64; 4]],
        winners: &mut Winners,
    ) {
        let p = &self.pass;
        let u = *p.u;
        let step = (&u, p.eps, p.cut);
        let g = bs.gauss_w.values();
        let volume = bx.volume();
        // Most of the lattice moves: the next search scans `w` for less than refilling the
        // index's blocks would cost, so the index is left behind.
        let lazy = volume * 5 > w.len() * 3;
        let was_stale = winners.stale;
        winners.stale |= lazy;
        let set = volume <= SET_MAX;
        if !winners.stale && set && bx.dims == 3 {
            let rows = (g, &mut bs.inner);
            let index = &mut winners.index;
            let w_min = self.kohonen_small3::<TRUNC, FLOOR>(bx, bound.skip, rows, w, index);
            if FLOOR {
                bs.floor_w.lower_to(w_min);
            }
            return;
        }
        bx.runs(g, &mut bs.inner, &mut bs.runs, bound.skip);
        let mut w_min = f64::INFINITY;
        // Otherwise the index's blocks are refilled after the pass, each range of blocks the
        // runs touch at once (`pending`: blocks touched and not yet refilled).
        const B: usize = som_lattice::WinnerIndex::<4>::BLOCK;
        let mut pending = 0..0;
        for run in &bs.runs {
            if winners.stale {
                let y = kohonen_rows::<TRUNC, FLOOR>(w, (run, &bs.inner), step, None);
                w_min = lesser(y, w_min);
                continue;
            }
            if set {
                let index = Some(&mut winners.index);
                let y = kohonen_rows::<TRUNC, FLOOR>(w, (run, &bs.inner), step, index);
                w_min = lesser(y, w_min);
                continue;
            }
            let y = kohonen_rows::<TRUNC, FLOOR>(w, (run, &bs.inner), step, None);
            w_min = lesser(y, w_min);
            let first = run.r / B;
            if first > pending.end {
                winners.index.refill_blocks(w, pending.clone());
                pending.start = first;
            }
            pending.end = (run.r + run.len).div_ceil(B);
        }
        if !winners.stale {
            winners.index.refill_blocks(w, pending);
        } else if was_stale && !lazy {
            // Left behind by an earlier pass, and this one moved too little to leave it again.
            winners.refill(w);
        }
        if FLOOR {
            bs.floor_w.lower_to(w_min);
        }
    }

    /// [`BoxPass::kohonen`] on a small box of the paper's three axes (late in training): plain
    /// loops, `h = (g(d_2) g(d_1)) g(d_0)` neuron by neuron (the product of
    /// [`LatticeBox::runs`], the same bits), each neuron set in the winner index as it moves.
    /// The least `|w|` left when `FLOOR`.
    fn kohonen_small3<const TRUNC: bool, const FLOOR: bool>(
        &self,
        bx: &LatticeBox,
        skip: f64,
        (g, row): (&[f64], &mut Vec<f64>),
        w: &mut [[f64; 4]],
        winners: &mut som_lattice::WinnerIndex<4>,
    ) -> f64 {
        let p = &self.pass;
        let (u, eps, cut) = (*p.u, p.eps, p.cut);
        let (lo, hi, s) = (&bx.lo, &bx.hi, &bx.s);
        // The last axis's factors along the box.
        row.clear();
        row.extend((lo[2]..=hi[2]).map(|c2| g[c2.abs_diff(s[2])]));
        let mut w_min = f64::INFINITY;
        for c0 in lo[0]..=hi[0] {
            let g0 = g[c0.abs_diff(s[0])];
            for c1 in lo[1]..=hi[1] {
                let g1 = g[c1.abs_diff(s[1])];
                // The row's greatest h, at c_2 = s_2: `(1 g_1) g_0`.
                if g1 * g0 < skip {
                    continue;
                }
                let r = c0 * bx.strides[0] + c1 * bx.strides[1] + lo[2];
                for (i, (wr, &g2)) in w[r..r + row.len()].iter_mut().zip(&*row).enumerate() {
                    let h = g2 * g1 * g0;
                    if TRUNC && h < cut {
                        continue;
                    }
                    equations::kohonen_move(wr, &u, eps * h);
                    if FLOOR {
                        w_min = lesser(min_abs4(wr), w_min);
                    }
                    winners.set(r + i, wr);
                }
            }
        }
        w_min
    }

    /// Eqs. (4) and (6) on the box, `N` joints (`M = 4 N`).
    fn outputs<const N: usize, const M: usize, const TRUNC: bool>(
        &self,
        bs: &mut BoxScratch,
        bx: &LatticeBox,
        bound: Bound,
        a: &mut [f64],
        theta: &mut [f64],
    ) {
        let p = &self.pass;
        let a_star: Option<[f64; M]> = p.a_star.map(|x| x.try_into().expect("4 n entries"));
        let t_star: Option<[f64; N]> = p.theta_star.map(|x| x.try_into().expect("n entries"));
        let stars = (a_star.as_ref(), t_star.as_ref());
        let rates = (p.eps_out, p.cut_out);
        let (a, theta) = (a.as_chunks_mut::<M>().0, theta.as_chunks_mut::<N>().0);
        let g = bs.gauss_out.values();
        bx.runs(g, &mut bs.inner, &mut bs.runs, bound.skip);
        let runs = (&bs.runs[..], &bs.inner[..]);
        let y_min = if bound.floor {
            outputs_runs::<N, M, TRUNC, true>((a, theta), runs, stars, rates)
        } else {
            outputs_runs::<N, M, TRUNC, false>((a, theta), runs, stars, rates)
        };
        if bound.floor {
            bs.floor_out.lower_to(y_min);
        }
    }

    /// Eqs. (4) and (6) on the winner alone (a narrow `h'`, late in training): `h_ss = 1`
    /// exactly, which the cutoff (below 1) never drops.
    fn outputs_winner(&self, bs: &mut BoxScratch, n: usize, a: &mut [f64], theta: &mut [f64]) {
        let (p, s) = (&self.pass, self.winner);
        let g = p.eps_out * 1.0;
        let mut y_min = f64::INFINITY;
        if let Some(t) = p.a_star {
            let ar = &mut a[s * 4 * n..(s + 1) * 4 * n];
            equations::step_toward(ar, t, g);
            y_min = min_abs(ar);
        }
        if let Some(t) = p.theta_star {
            let tr = &mut theta[s * n..(s + 1) * n];
            equations::step_toward(tr, t, g);
            y_min = lesser(min_abs(tr), y_min);
        }
        bs.floor_out.lower_to(y_min);
    }

    /// Eqs. (4) and (6) on the box, any joint count.
    fn outputs_dyn<const TRUNC: bool>(
        &self,
        bs: &mut BoxScratch,
        bx: &LatticeBox,
        bound: Bound,
        n: usize,
        a: &mut [f64],
        theta: &mut [f64],
    ) {
        let p = &self.pass;
        let (eps_out, cut, m) = (p.eps_out, p.cut_out, 4 * n);
        let mut y_min = f64::INFINITY;
        bx.runs(
            bs.gauss_out.values(),
            &mut bs.inner,
            &mut bs.runs,
            bound.skip,
        );
        for run in &bs.runs {
            let rows = a[run.r * m..(run.r + run.len) * m]
                .chunks_exact_mut(m)
                .zip(theta[run.r * n..(run.r + run.len) * n].chunks_exact_mut(n))
                .zip(&bs.inner[run.at..run.at + run.len]);
            for ((ar, tr), &pi) in rows {
                let h = pi * run.outer;
                if TRUNC && h < cut {
                    continue;
                }
                let g = eps_out * h;
                if let Some(t) = p.a_star {
                    equations::step_toward(ar, t, g);
                }
                if let Some(t) = p.theta_star {
                    equations::step_toward(tr, t, g);
                }
                y_min = lesser(lesser(min_abs(ar), min_abs(tr)), y_min);
            }
        }
        if bound.floor {
            bs.floor_out.lower_to(y_min);
        }
    }
}
