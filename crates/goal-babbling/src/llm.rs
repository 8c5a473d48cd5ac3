//! The inverse estimate: a locally linear map from the 4-D retina space to joint space.
//!
//! ```text
//! g(x) = sum_k w_k(x) (M_k (x - c_k) + o_k) / sum_k w_k(x),   w_k(x) = exp(-|x - c_k|^2 / (2 d^2))
//! ```
//!
//! with prototypes `c_k` (retina), offsets `o_k` (n joint angles) and slopes `M_k` (n x 4).
//! `psi_k = w_k / sum_k w_k` are the normalised weights. The weights are computed relative to the
//! nearest prototype (`exp(-(|x - c_k|^2 - min_j |x - c_j|^2) / (2 d^2))`), which leaves every
//! `psi_k` unchanged and keeps the sum `>= 1`, so `g` is finite everywhere, however far `x` lies
//! from every prototype.
//!
//! With a weight cutoff `epsilon > 0` ([`LocalLinearMap::with_weight_cutoff`]) the prototypes
//! whose weight relative to the nearest one is below it, `w_k / w_nearest < epsilon`, weigh zero:
//! they are left out of `g`, its slope and the learning step, which then cost an exponential and
//! a local model only for the prototypes near `x`. That changes the numbers (by less than
//! `epsilon` in every normalised weight); the default, `epsilon = 0`, weighs every prototype.
//! The squared distances are still computed to every prototype (a few operations each, against
//! an exponential and a local model): with the few hundred prototypes the map grows, a spatial
//! index over the centres would save little.

use std::cell::RefCell;

thread_local! {
    /// The buffers of the map's public queries (a reach's output and slope, a single learning
    /// step), one set a thread: refilled before every use, so they carry nothing from call to call.
    static QUERY: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// `f` with this thread's query buffers.
fn with_query<T>(f: impl FnOnce(&mut Scratch) -> T) -> T {
    QUERY.with_borrow_mut(f)
}

/// A locally linear map `g: R^4 -> R^n` (see the module docs). Slopes are stored row-major,
/// `n x 4` per prototype.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalLinearMap {
    joints: usize,
    radius: f64,
    /// `ln(1 / epsilon)`: weights `exp(-a)` with `a` above it are zero (`inf`: none).
    cutoff_exponent: f64,
    centres: Vec<[f64; 4]>,
    /// `o_k`, `n` a prototype.
    offsets: Vec<f64>,
    /// The rows of `M_k`, `n` a prototype.
    slopes: Vec<[f64; 4]>,
}

fn dist2(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let d = sub4(a, b);
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + d[3] * d[3]
}

fn sub4(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

/// The squared distances from one point `x` to every prototype, in prototype order, and the
/// smallest of them: one pass shared by the nearest-prototype test, an insertion at `x` and a
/// learning step at `x`. Refilled in place ([`LocalLinearMap::distances_into`]), so that the
/// movement loop reuses one buffer.
#[derive(Clone, Debug)]
pub(crate) struct Distances {
    x: [f64; 4],
    d2: Vec<f64>,
    /// The smallest of `d2` (`inf` if empty), folded in prototype order with `f64::min`.
    nearest2: f64,
}

impl Default for Distances {
    fn default() -> Self {
        Self {
            x: [0.0; 4],
            d2: Vec::new(),
            nearest2: f64::INFINITY,
        }
    }
}

impl Distances {
    /// The distance from `x` to the nearest prototype.
    pub(crate) fn nearest(&self) -> f64 {
        self.nearest2.sqrt()
    }
}

/// `$fixed::<n>(args)` for a joint count `n` of 1 to 8, `$general(n, args)` for any other.
macro_rules! by_joints {
    ($n:expr, $fixed:ident, $general:ident, $($arg:expr),* $(,)?) => {
        match $n {
            1 => $fixed::<1>($($arg),*),
            2 => $fixed::<2>($($arg),*),
            3 => $fixed::<3>($($arg),*),
            4 => $fixed::<4>($($arg),*),
            5 => $fixed::<5>($($arg),*),
            6 => $fixed::<6>($($arg),*),
            7 => $fixed::<7>($($arg),*),
            8 => $fixed::<8>($($arg),*),
            n => $general(n, $($arg),*),
        }
    };
}

/// The normalised weights `psi_k` at one point: of every prototype, in prototype order, or with
/// a weight cutoff of the prototypes above it (`index`, in prototype order). The buffers only
/// grow: the first `len` entries are this point's, so that refilling them allocates nothing.
#[derive(Clone, Debug, Default)]
pub(crate) struct Weights {
    psi: Vec<f64>,
    index: Vec<usize>,
    len: usize,
    cut: bool,
}

impl Weights {
    fn psi(&self) -> &[f64] {
        &self.psi[..self.len]
    }

    /// The prototypes weighed, when a cutoff left some out (`None`: every prototype).
    fn kept(&self) -> Option<&[usize]> {
        self.cut.then(|| &self.index[..self.len])
    }
}

/// The buffers of one learning step at one point: its distances, its weights, the map's output
/// there and the error. The learner keeps one, so that its movements allocate none of them.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    pub(crate) d: Distances,
    w: Weights,
    g: Vec<f64>,
    e: Vec<f64>,
}

impl LocalLinearMap {
    /// The constant map `g(x) = output` with one prototype at `centre` (slope zero): the papers'
    /// initial estimate `g(x*) = q^home`. `radius` is `d` (the caller validates it: finite, `> 0`).
    pub fn constant(centre: [f64; 4], output: &[f64], radius: f64) -> Self {
        let joints = output.len();
        Self {
            joints,
            radius,
            cutoff_exponent: f64::INFINITY,
            centres: vec![centre],
            offsets: output.to_vec(),
            slopes: vec![[0.0; 4]; joints],
        }
    }

    /// The map with the weight cutoff `epsilon` (see the module docs): weights below `epsilon`
    /// times the nearest prototype's are zero. `0` (the default) weighs every prototype. The
    /// caller validates `epsilon` (finite, in `[0, 1)`).
    pub fn with_weight_cutoff(mut self, epsilon: f64) -> Self {
        self.cutoff_exponent = if epsilon > 0.0 {
            -epsilon.ln()
        } else {
            f64::INFINITY
        };
        self
    }

    /// Whether some weights may be cut to zero.
    fn has_cutoff(&self) -> bool {
        self.cutoff_exponent.is_finite()
    }

    /// The number of prototypes `K`.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Whether the map has no prototype (never: it starts with one).
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// The output dimension `n` (joints).
    pub fn joint_count(&self) -> usize {
        self.joints
    }

    /// The radius `d`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The prototype `c_k`.
    ///
    /// # Panics
    /// If `k >= len()`.
    pub fn centre(&self, k: usize) -> [f64; 4] {
        self.centres[k]
    }

    /// The offset `o_k` (n entries).
    ///
    /// # Panics
    /// If `k >= len()`.
    pub fn offset(&self, k: usize) -> &[f64] {
        &self.offsets[k * self.joints..(k + 1) * self.joints]
    }

    /// The slope `M_k`, n x 4 row-major.
    ///
    /// # Panics
    /// If `k >= len()`.
    pub fn slope(&self, k: usize) -> &[f64] {
        self.slopes[k * self.joints..(k + 1) * self.joints].as_flattened()
    }

    /// The squared distances from `x` to every prototype into `d`'s buffer.
    pub(crate) fn distances_into(&self, x: &[f64; 4], d: &mut Distances) {
        let mut nearest2 = f64::INFINITY;
        d.x = *x;
        d.d2.clear();
        d.d2.extend(self.centres.iter().map(|c| {
            let d2 = dist2(x, c);
            // `nearest2.min(d2)`: a sum of squares is never -0, and the running minimum never
            // NaN, so the plain comparison picks the same number (one instruction, not five).
            if d2 < nearest2 {
                nearest2 = d2;
            }
            d2
        }));
        d.nearest2 = nearest2;
    }

    /// The distance from `x` to the nearest prototype.
    pub fn nearest_distance(&self, x: &[f64; 4]) -> f64 {
        with_query(|s| {
            self.distances_into(x, &mut s.d);
            s.d.nearest()
        })
    }

    /// The normalised weights `psi_k(x)` into `psi` (resized to `K`).
    pub fn normalised_weights(&self, x: &[f64; 4], psi: &mut Vec<f64>) {
        with_query(|s| {
            self.point_weights(x, s);
            psi.clear();
            match s.w.kept() {
                None => psi.extend_from_slice(s.w.psi()),
                Some(index) => {
                    psi.resize(self.len(), 0.0);
                    for (&k, &p) in index.iter().zip(s.w.psi()) {
                        psi[k] = p;
                    }
                }
            }
        });
    }

    /// `x`'s distances and weights into `s`.
    fn point_weights(&self, x: &[f64; 4], s: &mut Scratch) {
        self.distances_into(x, &mut s.d);
        self.weights_into(&s.d, &mut s.w);
    }

    /// The normalised weights at the point of `d` into `w`'s buffers.
    fn weights_into(&self, d: &Distances, w: &mut Weights) {
        debug_assert_eq!(d.d2.len(), self.len(), "distances to another map");
        let n = d.d2.len();
        if w.psi.len() < n {
            w.psi.resize(n, 0.0);
            w.index.resize(n, 0);
        }
        let nearest = d.nearest2;
        let scale = 1.0 / (2.0 * self.radius * self.radius);
        if self.has_cutoff() {
            // The prototypes above the cutoff and their exponents, gathered without a branch on
            // each: which pass follows no pattern, and a mispredicted branch a prototype costs
            // about what the cutoff saves.
            let (psi, index) = (&mut w.psi[..n], &mut w.index[..n]);
            let mut kept = 0;
            for (k, &d2) in d.d2.iter().enumerate() {
                let a = (d2 - nearest) * scale;
                index[kept] = k;
                psi[kept] = a;
                // `a <= cutoff` or NaN in one comparison: a NaN weighs (and spoils the sum), as
                // without a cutoff.
                #[allow(clippy::neg_cmp_op_on_partial_ord)]
                let keep = !(a > self.cutoff_exponent);
                kept += usize::from(keep);
            }
            for p in &mut psi[..kept] {
                *p = (-*p).exp();
            }
            (w.len, w.cut) = (kept, true);
        } else {
            for (p, &d2) in w.psi.iter_mut().zip(&d.d2) {
                *p = (-(d2 - nearest) * scale).exp();
            }
            (w.len, w.cut) = (n, false);
        }
        // Summed apart from the exponentials: across their calls the sum would live in memory.
        let mut sum = 0.0;
        for p in &w.psi[..w.len] {
            sum += p;
        }
        for p in &mut w.psi[..w.len] {
            *p /= sum;
        }
    }

    /// `g(x) = sum_k psi_k (o_k + M_k (x - c_k))` with the weights `w` of `x`.
    fn output_with(&self, x: &[f64; 4], w: &Weights) -> Vec<f64> {
        let mut out = vec![0.0; self.joints];
        self.output_into(x, w, &mut out);
        out
    }

    /// [`LocalLinearMap::output_with`] into `out` (`n` entries, overwritten).
    fn output_into(&self, x: &[f64; 4], w: &Weights, out: &mut [f64]) {
        out.fill(0.0);
        let (c, o, m) = (&self.centres[..], &self.offsets[..], &self.slopes[..]);
        by_joints!(
            self.joints,
            output_fixed,
            output_general,
            c,
            o,
            m,
            x,
            w,
            out
        );
    }

    /// `sum_k psi_k M_k` with the weights `w`, n x 4 row-major.
    fn slope_with(&self, w: &Weights) -> Vec<f64> {
        let mut out = vec![[0.0; 4]; self.joints];
        by_joints!(
            self.joints,
            slope_fixed,
            slope_general,
            &self.slopes,
            w,
            &mut out
        );
        out.into_flattened()
    }

    /// `g(x)`, the estimate's posture for the goal `x`.
    pub fn output(&self, x: &[f64; 4]) -> Vec<f64> {
        with_query(|s| self.output_in(x, s))
    }

    /// [`LocalLinearMap::output`] with `s`'s buffers (which it leaves holding `x`'s distances).
    pub(crate) fn output_in(&self, x: &[f64; 4], s: &mut Scratch) -> Vec<f64> {
        self.point_weights(x, s);
        self.output_with(x, &s.w)
    }

    /// `sum_k psi_k(x) M_k`, the weighted slope at `x` (n x 4 row-major): the map's own estimate of
    /// `d theta / d x*`, used for the visual-feedback fine move and to initialise a new prototype.
    ///
    /// It leaves out the terms of `dg/dx` that come from the weights' gradients
    /// (`sum_k (o_k + M_k (x - c_k)) d psi_k / dx`), which vanish where the local models agree.
    pub fn weighted_slope(&self, x: &[f64; 4]) -> Vec<f64> {
        with_query(|s| {
            self.point_weights(x, s);
            self.slope_with(&s.w)
        })
    }

    /// [`LocalLinearMap::output`] and [`LocalLinearMap::weighted_slope`] at `x` (the same
    /// numbers), the weights computed once.
    pub fn output_and_slope(&self, x: &[f64; 4]) -> (Vec<f64>, Vec<f64>) {
        with_query(|s| {
            self.point_weights(x, s);
            (self.output_with(x, &s.w), self.slope_with(&s.w))
        })
    }

    /// Adds a prototype at `x`, initialised with `o = g(x)` and `M = sum_k psi_k(x) M_k` so that
    /// the map's output at `x` is unchanged (to rounding) and its slope there too. Returns its index.
    ///
    /// Why the output is unchanged: with `W = sum_k w_k(x)` and the new weight `w_new(x) = 1`
    /// (its centre is `x`), the new output is `(W g(x) + 1 * g(x)) / (W + 1) = g(x)`.
    pub fn insert(&mut self, x: [f64; 4]) -> usize {
        with_query(|s| {
            self.distances_into(&x, &mut s.d);
            self.insert_at(s)
        })
    }

    /// [`LocalLinearMap::insert`] at the point of `s`'s distances, which then hold the distance
    /// to the new prototype too (zero).
    pub(crate) fn insert_at(&mut self, s: &mut Scratch) -> usize {
        let d = &mut s.d;
        self.weights_into(d, &mut s.w);
        let o = self.output_with(&d.x, &s.w);
        let m = self.slope_with(&s.w);
        self.centres.push(d.x);
        self.offsets.extend_from_slice(&o);
        self.slopes.extend(
            m.chunks_exact(4)
                .map(|row| [row[0], row[1], row[2], row[3]]),
        );
        d.d2.push(0.0);
        d.nearest2 = d.nearest2.min(0.0);
        self.centres.len() - 1
    }

    /// One weighted online gradient step toward `g(x) = q`, `e = q - g(x)`:
    ///
    /// ```text
    /// o_k += rate       psi_k e
    /// M_k += slope_rate psi_k e (x - c_k)^T / d^2
    /// ```
    ///
    /// The first is the gradient step on `1/2 rate |e|^2` for the offsets. The second is the
    /// gradient step for the slopes in coordinates scaled by the radius, `(x - c_k) / d` (the
    /// local model `o_k + (d M_k) (x - c_k) / d`), with its own rate: in raw retina units the
    /// slopes would learn `d^-2` times slower than the offsets (400 times at `d = 0.05`).
    ///
    /// Returns `|e|` before the step, or `None` (and changes nothing) when `q`, `rate`,
    /// `slope_rate` or the error are not finite.
    pub fn learn(&mut self, x: &[f64; 4], q: &[f64], rate: f64, slope_rate: f64) -> Option<f64> {
        with_query(|s| {
            self.distances_into(x, &mut s.d);
            self.learn_at(s, q, rate, slope_rate)
        })
    }

    /// [`LocalLinearMap::learn`] at the point of `s`'s distances.
    pub(crate) fn learn_at(
        &mut self,
        s: &mut Scratch,
        q: &[f64],
        rate: f64,
        slope_rate: f64,
    ) -> Option<f64> {
        debug_assert_eq!(q.len(), self.joints);
        let x = &s.d.x;
        let w = &mut s.w;
        self.weights_into(&s.d, w);
        let g = &mut s.g;
        g.resize(self.joints, 0.0);
        self.output_into(x, w, g);
        let e = &mut s.e;
        e.clear();
        e.extend(q.iter().zip(g.iter()).map(|(qi, gi)| qi - gi));
        let err = e.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(err.is_finite() && rate.is_finite() && slope_rate.is_finite()) {
            return None;
        }
        let step = Step {
            x: *x,
            e,
            rate,
            slope_scale: slope_rate / (self.radius * self.radius),
        };
        let (c, o, m) = (
            &self.centres[..],
            &mut self.offsets[..],
            &mut self.slopes[..],
        );
        by_joints!(self.joints, step_fixed, step_general, c, o, m, w, &step);
        Some(err)
    }

    /// Whether every number in the map is finite.
    pub fn is_finite(&self) -> bool {
        self.centres.iter().flatten().all(|v| v.is_finite())
            && self.offsets.iter().all(|v| v.is_finite())
            && self.slopes.iter().flatten().all(|v| v.is_finite())
    }
}

// The kernels: one pass over the weighted prototypes each. Every number is computed by the
// same expression in the same order in either form; the fixed form, compiled for the joint
// counts `by_joints!` lists, has the joint loops unrolled and the sums in registers.

/// `acc += p (o + M dx)`, one prototype's term of `g(x)`.
#[inline(always)]
fn add_model(acc: &mut [f64], o: &[f64], m: &[[f64; 4]], p: f64, dx: &[f64; 4]) {
    for ((a, o), row) in acc.iter_mut().zip(o).zip(m) {
        let local = o + row[0] * dx[0] + row[1] * dx[1] + row[2] * dx[2] + row[3] * dx[3];
        *a += p * local;
    }
}

fn output_fixed<const N: usize>(
    centres: &[[f64; 4]],
    offsets: &[f64],
    slopes: &[[f64; 4]],
    x: &[f64; 4],
    w: &Weights,
    out: &mut [f64],
) {
    // Cut to the prototype count, so that one bounds check a prototype covers all three.
    let (o, m) = (offsets.as_chunks::<N>().0, slopes.as_chunks::<N>().0);
    let (o, m) = (&o[..centres.len()], &m[..centres.len()]);
    let mut acc = [0.0; N];
    match w.kept() {
        None => {
            for ((c, (o, m)), &p) in centres.iter().zip(o.iter().zip(m)).zip(w.psi()) {
                add_model(&mut acc, o, m, p, &sub4(x, c));
            }
        }
        Some(index) => {
            for (&k, &p) in index.iter().zip(w.psi()) {
                add_model(&mut acc, &o[k], &m[k], p, &sub4(x, &centres[k]));
            }
        }
    }
    out.copy_from_slice(&acc);
}

#[allow(clippy::too_many_arguments)]
fn output_general(
    n: usize,
    centres: &[[f64; 4]],
    offsets: &[f64],
    slopes: &[[f64; 4]],
    x: &[f64; 4],
    w: &Weights,
    out: &mut [f64],
) {
    match w.kept() {
        None => {
            let models = offsets.chunks_exact(n).zip(slopes.chunks_exact(n));
            for ((c, (o, m)), &p) in centres.iter().zip(models).zip(w.psi()) {
                add_model(out, o, m, p, &sub4(x, c));
            }
        }
        Some(index) => {
            for (&k, &p) in index.iter().zip(w.psi()) {
                let (o, m) = (&offsets[k * n..(k + 1) * n], &slopes[k * n..(k + 1) * n]);
                add_model(out, o, m, p, &sub4(x, &centres[k]));
            }
        }
    }
}

/// `acc += p M`.
#[inline(always)]
fn add_slope(acc: &mut [[f64; 4]], m: &[[f64; 4]], p: f64) {
    for (a, row) in acc.iter_mut().zip(m) {
        for (a, m) in a.iter_mut().zip(row) {
            *a += p * m;
        }
    }
}

fn slope_fixed<const N: usize>(slopes: &[[f64; 4]], w: &Weights, out: &mut [[f64; 4]]) {
    let m = slopes.as_chunks::<N>().0;
    let mut acc = [[0.0; 4]; N];
    match w.kept() {
        None => {
            for (m, &p) in m.iter().zip(w.psi()) {
                add_slope(&mut acc, m, p);
            }
        }
        Some(index) => {
            for (&k, &p) in index.iter().zip(w.psi()) {
                add_slope(&mut acc, &m[k], p);
            }
        }
    }
    out.copy_from_slice(&acc);
}

fn slope_general(n: usize, slopes: &[[f64; 4]], w: &Weights, out: &mut [[f64; 4]]) {
    match w.kept() {
        None => {
            for (m, &p) in slopes.chunks_exact(n).zip(w.psi()) {
                add_slope(out, m, p);
            }
        }
        Some(index) => {
            for (&k, &p) in index.iter().zip(w.psi()) {
                add_slope(out, &slopes[k * n..(k + 1) * n], p);
            }
        }
    }
}

/// One learning step's numbers: the point, the error `e = q - g(x)`, the offsets' rate and the
/// slopes' rate over `d^2`.
struct Step<'a> {
    x: [f64; 4],
    e: &'a [f64],
    rate: f64,
    slope_scale: f64,
}

/// `o += rate p e`, `M += slope_scale p e (x - c)^T` for one prototype.
#[inline(always)]
fn step_model(o: &mut [f64], m: &mut [[f64; 4]], c: &[f64; 4], p: f64, e: &[f64], s: &Step<'_>) {
    let f = s.rate * p;
    let fm = s.slope_scale * p;
    if f == 0.0 && fm == 0.0 {
        return;
    }
    let dx = sub4(&s.x, c);
    for (oi, ei) in o.iter_mut().zip(e) {
        *oi += f * ei;
    }
    for (row, ei) in m.iter_mut().zip(e) {
        let fe = fm * ei;
        *row = [
            row[0] + fe * dx[0],
            row[1] + fe * dx[1],
            row[2] + fe * dx[2],
            row[3] + fe * dx[3],
        ];
    }
}

fn step_fixed<const N: usize>(
    centres: &[[f64; 4]],
    offsets: &mut [f64],
    slopes: &mut [[f64; 4]],
    w: &Weights,
    s: &Step<'_>,
) {
    let e: &[f64; N] = s.e.try_into().expect("one error per joint");
    let (o, m) = (
        offsets.as_chunks_mut::<N>().0,
        slopes.as_chunks_mut::<N>().0,
    );
    let (o, m) = (&mut o[..centres.len()], &mut m[..centres.len()]);
    match w.kept() {
        None => {
            for ((c, (o, m)), &p) in centres.iter().zip(o.iter_mut().zip(m)).zip(w.psi()) {
                step_model(o, m, c, p, e, s);
            }
        }
        Some(index) => {
            for (&k, &p) in index.iter().zip(w.psi()) {
                step_model(&mut o[k], &mut m[k], &centres[k], p, e, s);
            }
        }
    }
}

fn step_general(
    n: usize,
    centres: &[[f64; 4]],
    offsets: &mut [f64],
    slopes: &mut [[f64; 4]],
    w: &Weights,
    s: &Step<'_>,
) {
    match w.kept() {
        None => {
            let models = offsets.chunks_exact_mut(n).zip(slopes.chunks_exact_mut(n));
            for ((c, (o, m)), &p) in centres.iter().zip(models).zip(w.psi()) {
                step_model(o, m, c, p, s.e, s);
            }
        }
        Some(index) => {
            for (&k, &p) in index.iter().zip(w.psi()) {
                let (o, m) = (
                    &mut offsets[k * n..(k + 1) * n],
                    &mut slopes[k * n..(k + 1) * n],
                );
                step_model(o, m, &centres[k], p, s.e, s);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    /// A map with a few prototypes and non-trivial models, built by insertion and learning.
    fn busy_map() -> LocalLinearMap {
        let mut map = LocalLinearMap::constant([0.0; 4], &[0.1, -0.2, 0.3], 0.1);
        let points = [
            [0.05, 0.02, -0.03, 0.01],
            [0.12, -0.04, 0.08, 0.02],
            [-0.09, 0.11, 0.0, -0.05],
            [0.2, 0.2, -0.1, 0.1],
        ];
        for (i, x) in points.iter().enumerate() {
            map.insert(*x);
            let q = [x[0] + x[1], 2.0 * x[2] - 0.3, (i as f64) * 0.1 - x[3]];
            for _ in 0..5 {
                map.learn(x, &q, 0.3, 0.3);
                map.learn(&points[(i + 1) % points.len()], &[0.4, 0.1, -0.2], 0.2, 0.2);
            }
        }
        map
    }

    fn weights_at(map: &LocalLinearMap, x: &[f64; 4]) -> Weights {
        let mut s = Scratch::default();
        map.point_weights(x, &mut s);
        s.w
    }

    fn bits(xs: &[f64]) -> Vec<u64> {
        xs.iter().map(|v| v.to_bits()).collect()
    }

    /// The fixed and the general kernels on `map` at `x` give the same bits.
    fn kernels_agree(map: &LocalLinearMap, x: [f64; 4]) {
        let (c, n) = (&map.centres[..], map.joints);
        let w = weights_at(map, &x);
        let (mut fixed, mut general) = (vec![0.0; n], vec![0.0; n]);
        output_fixed::<3>(c, &map.offsets, &map.slopes, &x, &w, &mut fixed);
        output_general(n, c, &map.offsets, &map.slopes, &x, &w, &mut general);
        assert_eq!(bits(&fixed), bits(&general));
        let (mut fixed, mut general) = (vec![[0.0; 4]; n], vec![[0.0; 4]; n]);
        slope_fixed::<3>(&map.slopes, &w, &mut fixed);
        slope_general(n, &map.slopes, &w, &mut general);
        assert_eq!(bits(fixed.as_flattened()), bits(general.as_flattened()));
        let step = Step {
            x,
            e: &[0.3, -0.1, 0.02],
            rate: 0.7,
            slope_scale: 40.0,
        };
        let (mut a, mut b) = (map.clone(), map.clone());
        step_fixed::<3>(c, &mut a.offsets, &mut a.slopes, &w, &step);
        step_general(n, c, &mut b.offsets, &mut b.slopes, &w, &step);
        assert_eq!(bits(&a.offsets), bits(&b.offsets));
        assert_eq!(bits(a.slopes.as_flattened()), bits(b.slopes.as_flattened()));
        assert_ne!(&a, map, "the step moved something");
    }

    #[test]
    fn the_fixed_kernels_are_the_general_ones_to_the_bit() {
        let map = busy_map();
        // The busy map spans about 4 radii: a cutoff of 0.05 drops some weights.
        let cut = map.clone().with_weight_cutoff(0.05);
        for x in [[0.07, 0.01, 0.02, -0.01], [0.3, -0.2, 0.1, 0.0]] {
            kernels_agree(&map, x);
            let w = weights_at(&cut, &x);
            assert!(w.kept().is_some_and(|k| k.len() < cut.len()), "{w:?}");
            kernels_agree(&cut, x);
        }
    }

    #[test]
    fn many_joints_take_the_general_kernels() {
        // Nine joints: beyond the fixed kernels. The map still learns and inserts as with few.
        let q: Vec<f64> = (0..9).map(|i| 0.1 * i as f64).collect();
        let mut map = LocalLinearMap::constant([0.0; 4], &q, 0.1);
        let x = [0.05, 0.0, 0.0, 0.0];
        let target: Vec<f64> = q.iter().map(|v| v + 0.5).collect();
        let e0 = map.learn(&x, &target, 0.5, 0.5).unwrap();
        let e1 = map.learn(&x, &target, 0.5, 0.5).unwrap();
        assert!(e1 < e0, "{e1} >= {e0}");
        let g = map.output(&x);
        map.insert(x);
        assert!(close(&g, &map.output(&x), 1e-14));
        assert_eq!(map.weighted_slope(&x).len(), 36);
    }

    #[test]
    fn a_cutoff_drops_only_the_far_weights() {
        // Prototypes 0, 1 and 6 radii from x = 0 (radius 0.1): relative weights 1, exp(-1/2),
        // exp(-18). A cutoff of 1e-6 (exp(-13.8)) drops the third and leaves the others.
        let mut exact = LocalLinearMap::constant([0.0; 4], &[1.0], 0.1);
        for (c, o) in [(0.1, 2.0), (0.6, 5.0)] {
            exact.centres.push([c, 0.0, 0.0, 0.0]);
            exact.offsets.push(o);
            exact.slopes.push([1.0, 0.0, 0.0, 0.0]);
        }
        let cut = exact.clone().with_weight_cutoff(1e-6);
        let x = [0.0; 4];
        let (mut psi, mut psi_cut) = (Vec::new(), Vec::new());
        exact.normalised_weights(&x, &mut psi);
        cut.normalised_weights(&x, &mut psi_cut);
        let w1 = (-0.5f64).exp();
        assert_eq!(psi_cut, vec![1.0 / (1.0 + w1), w1 / (1.0 + w1), 0.0]);
        assert!(psi[2] > 0.0 && psi[2] < 1e-7, "{psi:?}");
        // The far model is left out of the output and the slope, and is not learned.
        let g = (1.0 + w1 * (2.0 - 0.1)) / (1.0 + w1);
        assert_eq!(cut.output(&x), vec![g]);
        assert_eq!(cut.weighted_slope(&x), vec![w1 / (1.0 + w1), 0.0, 0.0, 0.0]);
        let mut learned = cut.clone();
        learned.learn(&x, &[0.0], 0.5, 0.5).unwrap();
        assert_eq!(
            (learned.offset(2), learned.slope(2)),
            (cut.offset(2), cut.slope(2))
        );
        assert_ne!(learned.offset(1), cut.offset(1));
        // A cutoff of zero is the exact map.
        assert_eq!(exact.clone().with_weight_cutoff(0.0), exact);
    }

    #[test]
    fn the_initial_map_is_constant() {
        let map = LocalLinearMap::constant([0.1, 0.2, 0.3, 0.4], &[1.0, -2.0], 0.05);
        for x in [[0.0; 4], [5.0, -3.0, 1e3, 2.0], [0.1, 0.2, 0.3, 0.4]] {
            assert_eq!(map.output(&x), vec![1.0, -2.0]);
            assert_eq!(map.weighted_slope(&x), vec![0.0; 8]);
        }
    }

    #[test]
    fn insertion_keeps_the_output_and_slope_unchanged() {
        let mut map = busy_map();
        for x in [
            [0.3, -0.1, 0.05, 0.0],
            [0.07, 0.07, 0.07, 0.07],
            [1.5, 1.0, -1.0, 0.5], // far from every prototype
        ] {
            let (g0, m0) = (map.output(&x), map.weighted_slope(&x));
            let k = map.insert(x);
            assert_eq!(map.centre(k), x);
            let (g1, m1) = (map.output(&x), map.weighted_slope(&x));
            assert!(close(&g0, &g1, 1e-14), "{g0:?} vs {g1:?}");
            assert!(close(&m0, &m1, 1e-14), "{m0:?} vs {m1:?}");
            assert_eq!(map.nearest_distance(&x), 0.0);
        }
    }

    #[test]
    fn the_output_is_the_weighted_local_models() {
        // Two prototypes 0.1 apart, radius 0.1, evaluated at the first: w = (1, exp(-1/2)).
        let mut map = LocalLinearMap::constant([0.0; 4], &[1.0], 0.1);
        map.centres.push([0.1, 0.0, 0.0, 0.0]);
        map.offsets.push(3.0);
        map.slopes.push([10.0, 0.0, 0.0, 0.0]);
        let w1 = (-0.5f64).exp();
        // Local model 2 at x = 0: 3 + 10 * (0 - 0.1) = 2.
        let expect = (1.0 + w1 * 2.0) / (1.0 + w1);
        let got = map.output(&[0.0; 4])[0];
        assert!((got - expect).abs() < 1e-15, "{got} vs {expect}");
        let slope = map.weighted_slope(&[0.0; 4]);
        assert!((slope[0] - 10.0 * w1 / (1.0 + w1)).abs() < 1e-14);
    }

    #[test]
    fn far_away_goals_stay_finite() {
        let map = busy_map();
        let g = map.output(&[1e6, -1e6, 0.0, 3.0]);
        assert!(g.iter().all(|v| v.is_finite()), "{g:?}");
    }

    #[test]
    fn a_step_reduces_the_error_and_bad_input_changes_nothing() {
        let mut map = busy_map();
        let x = [0.1, 0.0, 0.02, 0.01];
        let q = [0.5, 0.5, 0.5];
        let e0 = map.learn(&x, &q, 0.5, 0.5).unwrap();
        let e1 = map.learn(&x, &q, 0.0, 0.0).unwrap();
        assert!(e1 < e0, "{e1} >= {e0}");
        let before = map.clone();
        assert_eq!(map.learn(&x, &[f64::NAN, 0.0, 0.0], 0.5, 0.5), None);
        assert_eq!(map.learn(&x, &q, f64::INFINITY, 0.5), None);
        assert_eq!(map.learn(&x, &q, 0.5, f64::NAN), None);
        assert_eq!(map, before);
    }

    #[test]
    fn a_full_step_on_one_prototype_fits_the_point() {
        // One prototype: psi = 1, so o += 1 * e at x = c gives g(c) = q exactly.
        let mut map = LocalLinearMap::constant([0.2; 4], &[0.0, 0.0], 0.1);
        map.learn(&[0.2; 4], &[1.0, -1.0], 1.0, 1.0);
        assert_eq!(map.output(&[0.2; 4]), vec![1.0, -1.0]);
        // At the centre the slope's lever x - c is zero: the slope did not move.
        assert_eq!(map.slope(0), &[0.0; 8]);
    }

    #[test]
    fn the_slope_step_by_hand() {
        // One prototype at 0, radius 0.1, x = (0.05, 0, 0, 0), q = 1, g = 0: e = 1.
        // o += 0.5 * 1 = 0.5; M[0] += 2 * 1 * 0.05 / 0.01 = 10.
        let mut map = LocalLinearMap::constant([0.0; 4], &[0.0], 0.1);
        let e = map.learn(&[0.05, 0.0, 0.0, 0.0], &[1.0], 0.5, 2.0).unwrap();
        assert_eq!(e, 1.0);
        assert_eq!(map.offset(0), &[0.5]);
        let m = map.slope(0);
        assert!((m[0] - 10.0).abs() < 1e-12 && m[1..] == [0.0; 3], "{m:?}");
    }
}
