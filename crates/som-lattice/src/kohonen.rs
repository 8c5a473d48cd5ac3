//! Winner search and the Kohonen step `w_r += eps h_rs (u - w_r)`, plus a self-contained map.

use crate::{Lattice, LatticeError, NeighbourhoodScratch};

#[inline(always)]
fn dist_sq<const D: usize>(w: &[f64; D], u: &[f64; D]) -> f64 {
    let mut d = 0.0;
    for k in 0..D {
        let x = w[k] - u[k];
        d += x * x;
    }
    d
}

/// The winner `s = argmin_r |u - w_r|^2`; ties go to the lowest index.
///
/// A node whose distance is NaN is never preferred to another; if every distance is NaN (e.g. `u`
/// contains NaN) the result is 0. Check inputs upstream: this is the hot path.
///
/// # Panics
/// If `weights` is empty.
#[inline]
pub fn winner<const D: usize>(weights: &[[f64; D]], u: &[f64; D]) -> usize {
    assert!(!weights.is_empty(), "winner: weights must not be empty");
    // LANES independent running minima (node r in lane r % LANES) break the loop-carried
    // dependency of a single minimum and let the compiler vectorise across nodes; each lane keeps
    // its lowest index on ties (`<`, false for NaN), and the merge below keeps the lowest overall.
    const LANES: usize = 4;
    let mut lane_d = [f64::INFINITY; LANES];
    let mut lane_r = [usize::MAX; LANES];
    let mut chunks = weights.chunks_exact(LANES);
    let mut base = 0;
    for chunk in &mut chunks {
        for j in 0..LANES {
            let d = dist_sq(&chunk[j], u);
            let better = d < lane_d[j];
            lane_r[j] = if better { base + j } else { lane_r[j] };
            lane_d[j] = if better { d } else { lane_d[j] };
        }
        base += LANES;
    }
    let (mut best, mut best_d) = (usize::MAX, f64::INFINITY);
    for j in 0..LANES {
        if lane_d[j] < best_d || (lane_d[j] == best_d && lane_r[j] < best) {
            (best, best_d) = (lane_r[j], lane_d[j]);
        }
    }
    // The tail has higher indices than every lane, so strict `<` keeps ties with the lanes.
    for (j, w) in chunks.remainder().iter().enumerate() {
        let d = dist_sq(w, u);
        if d < best_d {
            (best, best_d) = (base + j, d);
        }
    }
    // usize::MAX only if no distance compared below +inf (all NaN or infinite): the first node.
    if best == usize::MAX { 0 } else { best }
}

/// Nodes per block of a [`WinnerIndex`].
const BLOCK: usize = 8;

/// Blocks up to which the search has one level (on ordered maps one level is the faster up to
/// about 100 blocks).
const FLAT: usize = 96;

/// Blocks per super-block, the search's first level.
const SUPER: usize = 8;

/// Blocks, or super-blocks, whose bounds are computed and searched together (a stack buffer of
/// bounds).
const CHUNK: usize = 64;

/// Changes to a block after which its box is recomputed from its nodes; in between every change
/// only widens it.
const REBOX: u32 = 64;

/// The weights transposed in blocks of 8 nodes (coordinate `k` of node `8 b + j` at
/// `blocks[b][k][j]`), so that distances are computed over contiguous lanes that the compiler
/// vectorises, and for every block a box (per coordinate a least and a greatest weight of its
/// nodes), and (beyond 64 blocks) for every 8 blocks a box of their boxes, that let
/// [`WinnerIndex::winner`] skip the blocks that cannot hold the winner.
///
/// [`WinnerIndex::winner`] returns what [`winner`] returns on the same weights: the same
/// distances (the same operations in the same order), the lowest index on ties, a NaN distance
/// never preferred, 0 if no distance is below `+inf`. The caller keeps it in step with the
/// weights ([`WinnerIndex::set`]).
#[derive(Clone, Debug, Default)]
pub struct WinnerIndex<const D: usize> {
    blocks: Vec<[[f64; BLOCK]; D]>,
    /// Per block a box holding each of its weights that is not NaN, coordinate by coordinate.
    boxes: Vec<Aabb<D>>,
    /// Per super-block (blocks `SUPER sb ..`) a box holding its blocks' boxes; none up to
    /// `FLAT` blocks.
    supers: Vec<Aabb<D>>,
    len: usize,
}

/// An axis-aligned box `lo <= w <= hi`, and the changes since it was made tight.
#[derive(Clone, Copy, Debug)]
struct Aabb<const D: usize> {
    lo: [f64; D],
    hi: [f64; D],
    changes: u32,
}

/// `a < b ? a : b`, the form of `minpd` (a NaN `a` is never taken).
#[inline(always)]
fn lesser(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// `a > b ? a : b`, the form of `maxpd` (a NaN `a` is never taken).
#[inline(always)]
fn greater(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The greatest of `xs` leaving NaN out, `-inf` if none: two running lanes, so it vectorises.
#[inline(always)]
fn greatest(xs: &[f64]) -> f64 {
    let mut m = [f64::NEG_INFINITY; 2];
    let mut pairs = xs.chunks_exact(2);
    for p in &mut pairs {
        for i in 0..2 {
            m[i] = greater(p[i], m[i]);
        }
    }
    for &x in pairs.remainder() {
        m[0] = greater(x, m[0]);
    }
    greater(m[0], m[1])
}

/// The least of `xs` leaving NaN out (a running `lesser(x, acc)` never takes a NaN `x`), `+inf`
/// if none: two running lanes, so it vectorises.
#[inline(always)]
fn least(xs: &[f64]) -> f64 {
    let mut m = [f64::INFINITY; 2];
    let mut pairs = xs.chunks_exact(2);
    for p in &mut pairs {
        for i in 0..2 {
            m[i] = lesser(p[i], m[i]);
        }
    }
    for &x in pairs.remainder() {
        m[0] = lesser(x, m[0]);
    }
    lesser(m[0], m[1])
}

/// Bit `i` set for every `xs[i] <= limit` (`xs.len() <= 64`).
#[inline(always)]
fn at_most(xs: &[f64], limit: f64) -> u64 {
    let mut mask = 0;
    let mut pairs = xs.chunks_exact(2);
    for (i, p) in (&mut pairs).enumerate() {
        let two = u64::from(p[0] <= limit) | u64::from(p[1] <= limit) << 1;
        mask |= two << (2 * i);
    }
    if let [x] = pairs.remainder() {
        mask |= u64::from(*x <= limit) << (xs.len() - 1);
    }
    mask
}

/// The least distance below `+inf` found so far and the lowest node with it (`usize::MAX`: none).
struct Best {
    d: f64,
    r: usize,
}

impl Best {
    /// Takes block `b`'s node of least distance `d` if it is better (a lower index on a tie).
    #[inline(always)]
    fn offer(&mut self, d: &[f64; BLOCK], b: usize) {
        let m = least(d);
        if m < self.d || (m == self.d && m < f64::INFINITY && b * BLOCK < self.r) {
            let j = d.iter().position(|&x| x == m).expect("m is one of d");
            if m < self.d || b * BLOCK + j < self.r {
                (self.d, self.r) = (m, b * BLOCK + j);
            }
        }
    }
}

/// Visits the entries of `bounds` (one level of the search, `bounds.len() <= 64`) that may hold
/// a node better than `best`: the least bound first, then every other whose bound is not above
/// the best distance found so far (which only falls).
#[inline(always)]
fn least_first(bounds: &[f64], best: &mut Best, mut visit: impl FnMut(usize, &mut Best)) {
    let least = least(bounds);
    let at = bounds.iter().position(|&x| x == least).unwrap_or(0);
    if bounds[at] <= best.d {
        visit(at, best);
    }
    let mut candidates = at_most(bounds, best.d) & !(1 << at);
    while candidates != 0 {
        let i = candidates.trailing_zeros() as usize;
        candidates &= candidates - 1;
        if bounds[i] <= best.d {
            visit(i, best);
        }
    }
}

impl<const D: usize> Aabb<D> {
    /// The box that holds nothing.
    const EMPTY: Self = Aabb {
        lo: [f64::INFINITY; D],
        hi: [f64::NEG_INFINITY; D],
        changes: 0,
    };

    /// Widens the box to hold `w` (a NaN coordinate is left out).
    #[inline(always)]
    fn widen(&mut self, w: &[f64; D]) {
        for ((lo, hi), &x) in self.lo.iter_mut().zip(&mut self.hi).zip(w) {
            *lo = lesser(x, *lo);
            *hi = greater(x, *hi);
        }
    }

    /// The box of boxes.
    fn union(boxes: &[Aabb<D>]) -> Self {
        let mut u = Aabb::EMPTY;
        for bx in boxes {
            for k in 0..D {
                u.lo[k] = lesser(bx.lo[k], u.lo[k]);
                u.hi[k] = greater(bx.hi[k], u.hi[k]);
            }
        }
        u
    }

    /// The tight box of a block's nodes (NaN lanes, padding included, left out).
    fn of(block: &[[f64; BLOCK]; D]) -> Self {
        Aabb {
            lo: std::array::from_fn(|k| least(&block[k])),
            hi: std::array::from_fn(|k| greatest(&block[k])),
            changes: 0,
        }
    }

    /// A lower bound on the squared distance [`WinnerIndex::distances`] computes from a finite
    /// `u` to any finite `w` in the box.
    ///
    /// Per coordinate the gap `g = max(lo - u, u - hi, 0)` is at most `|fl(w - u)|` (rounding is
    /// monotone: `w >= lo` gives `fl(w - u) >= fl(lo - u)`, and likewise for `hi`), so
    /// `fl(g g) <= fl(x x)`, and the sum taken in the same order keeps the inequality term by
    /// term.
    #[inline(always)]
    fn bound(&self, u: &[f64; D]) -> f64 {
        let mut sum = 0.0;
        for ((&lo, &hi), &u) in self.lo.iter().zip(&self.hi).zip(u) {
            let g = greater(greater(lo - u, u - hi), 0.0);
            sum += g * g;
        }
        sum
    }
}

/// Writes the weights `ws` (at most [`BLOCK`]) into `block` and returns their box. Padding lanes
/// (of the last block) are NaN: their distance is NaN, never preferred, and no box includes them.
#[inline]
fn fill_block<const D: usize>(block: &mut [[f64; BLOCK]; D], ws: &[[f64; D]]) -> Aabb<D> {
    if let Ok(ws) = <&[[f64; D]; BLOCK]>::try_from(ws) {
        // A whole block: two nodes at a time, each coordinate's pair of lanes written and
        // folded into two running lanes of the box (so that it all stays in vector registers).
        let mut lo = [[f64::INFINITY; 2]; D];
        let mut hi = [[f64::NEG_INFINITY; 2]; D];
        for (j, pair) in ws.chunks_exact(2).enumerate() {
            for k in 0..D {
                for i in 0..2 {
                    let x = pair[i][k];
                    block[k][2 * j + i] = x;
                    lo[k][i] = lesser(x, lo[k][i]);
                    hi[k][i] = greater(x, hi[k][i]);
                }
            }
        }
        return Aabb {
            lo: std::array::from_fn(|k| lesser(lo[k][0], lo[k][1])),
            hi: std::array::from_fn(|k| greater(hi[k][0], hi[k][1])),
            changes: 0,
        };
    }
    let mut bx = Aabb::EMPTY;
    for (j, w) in ws.iter().enumerate() {
        for k in 0..D {
            block[k][j] = w[k];
        }
        bx.widen(w);
    }
    for lanes in block.iter_mut() {
        lanes[ws.len()..].fill(f64::NAN);
    }
    bx
}

impl<const D: usize> WinnerIndex<D> {
    /// The index of `weights`.
    pub fn new(weights: &[[f64; D]]) -> Self {
        let mut index = WinnerIndex::default();
        index.refill(weights);
        index
    }

    /// Sets every node's weight (`weights.len()` nodes, as [`WinnerIndex::new`]), reusing the
    /// storage.
    pub fn refill(&mut self, weights: &[[f64; D]]) {
        let nb = weights.len().div_ceil(BLOCK);
        self.blocks.resize(nb, [[f64::NAN; BLOCK]; D]);
        self.len = weights.len();
        self.boxes.clear();
        for (block, ws) in self.blocks.iter_mut().zip(weights.chunks(BLOCK)) {
            self.boxes.push(fill_block(block, ws));
        }
        // Up to one chunk of blocks the search is faster without the first level.
        self.supers.clear();
        if nb > FLAT {
            self.supers
                .extend(self.boxes.chunks(SUPER).map(Aabb::union));
        }
    }

    /// Nodes per block: node `r` is in block `r / BLOCK` ([`WinnerIndex::refill_blocks`]).
    pub const BLOCK: usize = BLOCK;

    /// Sets the weights of the nodes of blocks `blocks` (nodes `BLOCK * blocks.start ..`, up to
    /// `weights.len()`) from `weights`, the same weights as [`WinnerIndex::refill`] was given but
    /// for those nodes; their boxes are made tight again. After many changes to a block this is
    /// cheaper than [`WinnerIndex::set`] node by node.
    ///
    /// # Panics
    /// If `weights.len() != self.len()` or a block is out of range.
    pub fn refill_blocks(&mut self, weights: &[[f64; D]], blocks: std::ops::Range<usize>) {
        assert_eq!(
            weights.len(),
            self.len,
            "WinnerIndex::refill_blocks: weights"
        );
        let ws = weights.chunks(BLOCK).skip(blocks.start);
        for ((block, bx), ws) in self.blocks[blocks.clone()]
            .iter_mut()
            .zip(&mut self.boxes[blocks.clone()])
            .zip(ws)
        {
            *bx = fill_block(block, ws);
        }
        if !self.supers.is_empty() {
            for b in blocks {
                let sup = &mut self.supers[b / SUPER];
                *sup = Aabb::union(&[*sup, self.boxes[b]]);
            }
        }
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Sets node `r`'s weight.
    ///
    /// # Panics
    /// If `r >= self.len()`.
    #[inline(always)]
    pub fn set(&mut self, r: usize, w: &[f64; D]) {
        assert!(r < self.len, "WinnerIndex::set: node {r} of {}", self.len);
        // Local copies: known apart from the stores, so the box is widened in vectors.
        let w = *w;
        let (b, j) = (r / BLOCK, r % BLOCK);
        let block = &mut self.blocks[b];
        for k in 0..D {
            block[k][j] = w[k];
        }
        let bx = &mut self.boxes[b];
        bx.changes += 1;
        if bx.changes < REBOX {
            let mut wider = *bx;
            wider.widen(&w);
            *bx = wider;
            if let Some(sup) = self.supers.get_mut(b / SUPER) {
                sup.widen(&w);
            }
        } else {
            // Tight again: a weight that moved away from a face no longer holds it out.
            *bx = Aabb::of(block);
            let sb = b / SUPER;
            if sb < self.supers.len() {
                let end = self.boxes.len().min((sb + 1) * SUPER);
                self.supers[sb] = Aabb::union(&self.boxes[sb * SUPER..end]);
            }
        }
    }

    /// The squared distances from `u` of block `b`'s nodes, each as [`winner`] computes it.
    #[inline(always)]
    fn distances(&self, b: usize, u: &[f64; D]) -> [f64; BLOCK] {
        let block = &self.blocks[b];
        let mut d = [0.0f64; BLOCK];
        for k in 0..D {
            for j in 0..BLOCK {
                let x = block[k][j] - u[k];
                d[j] += x * x;
            }
        }
        d
    }

    /// The winner `s = argmin_r |u - w_r|^2`, exactly as [`winner`].
    ///
    /// First the super-blocks (if any), then in each the blocks, are visited least bound first,
    /// then every one whose bound is not above the best distance found so far (a bound below every
    /// distance the box can hold, as computed). A skipped block has every distance above the best
    /// (or NaN), so it holds neither the winner nor a tie.
    ///
    /// # Panics
    /// If there are no nodes.
    #[inline]
    pub fn winner(&self, u: &[f64; D]) -> usize {
        assert!(self.len > 0, "winner: weights must not be empty");
        if !u.iter().all(|x| x.is_finite()) {
            // The bounds assume a finite `u`.
            return self.winner_scan(u);
        }
        let mut best = Best {
            d: f64::INFINITY,
            r: usize::MAX,
        };
        if self.supers.is_empty() {
            // One level: every block's bound, a chunk at a time.
            for first in (0..self.boxes.len()).step_by(CHUNK) {
                self.search_blocks::<CHUNK>(first, u, &mut best);
            }
        }
        let mut bounds = [0.0f64; CHUNK];
        for first in (0..self.supers.len()).step_by(CHUNK) {
            let bounds = &mut bounds[..CHUNK.min(self.supers.len() - first)];
            for (lb, bx) in bounds.iter_mut().zip(&self.supers[first..]) {
                *lb = bx.bound(u);
            }
            least_first(bounds, &mut best, |i, best| {
                self.search_blocks::<SUPER>((first + i) * SUPER, u, best)
            });
        }
        if best.r == usize::MAX { 0 } else { best.r }
    }

    /// Offers `best` every block of `first..first + N` (those that exist) that may hold a better
    /// node.
    #[inline(never)]
    fn search_blocks<const N: usize>(&self, first: usize, u: &[f64; D], best: &mut Best) {
        let boxes = &self.boxes[first..self.boxes.len().min(first + N)];
        let mut bounds = [0.0f64; N];
        let bounds = &mut bounds[..boxes.len()];
        for (lb, bx) in bounds.iter_mut().zip(boxes) {
            *lb = bx.bound(u);
        }
        least_first(bounds, best, |i, best| {
            best.offer(&self.distances(first + i, u), first + i)
        });
    }

    /// [`WinnerIndex::winner`] without the boxes: every block's distances, one minimum per lane
    /// (the search for a non-finite `u`; public for comparisons).
    ///
    /// # Panics
    /// If there are no nodes.
    pub fn winner_scan(&self, u: &[f64; D]) -> usize {
        assert!(self.len > 0, "winner: weights must not be empty");
        let mut lane_d = [f64::INFINITY; BLOCK];
        // Block numbers as f64 (exact below 2^53), so that the selects stay in vector registers.
        let mut lane_b = [0.0f64; BLOCK];
        for b in 0..self.blocks.len() {
            let d = self.distances(b, u);
            let bf = b as f64;
            for j in 0..BLOCK {
                // `<`: false for NaN, and a lane keeps its first (lowest) block on ties.
                let better = d[j] < lane_d[j];
                lane_b[j] = if better { bf } else { lane_b[j] };
                lane_d[j] = if better { d[j] } else { lane_d[j] };
            }
        }
        let (mut best, mut best_d) = (usize::MAX, f64::INFINITY);
        for j in 0..BLOCK {
            let r = lane_b[j] as usize * BLOCK + j;
            if lane_d[j] < best_d || (lane_d[j] == best_d && lane_d[j] < f64::INFINITY && r < best)
            {
                (best, best_d) = (r, lane_d[j]);
            }
        }
        if best == usize::MAX { 0 } else { best }
    }
}

/// The best and the second-best node (distinct; ties to the lower index), for topographic measures.
///
/// # Panics
/// If `weights` has fewer than 2 entries.
pub fn best_two<const D: usize>(weights: &[[f64; D]], u: &[f64; D]) -> (usize, usize) {
    assert!(
        weights.len() >= 2,
        "best_two: needs at least 2 weights, got {}",
        weights.len()
    );
    let (mut b1, mut d1) = (usize::MAX, f64::INFINITY);
    let (mut b2, mut d2) = (usize::MAX, f64::INFINITY);
    for (r, w) in weights.iter().enumerate() {
        let d = dist_sq(w, u);
        if d < d1 || b1 == usize::MAX {
            (b2, d2) = (b1, d1);
            (b1, d1) = (r, d);
        } else if d < d2 || b2 == usize::MAX {
            (b2, d2) = (r, d);
        }
    }
    (b1, b2)
}

/// The Kohonen step for every node: `w_r += eps h_r (u - w_r)`.
///
/// Computed as `w_r = (1 - a) w_r + a u` with `a = eps h_r`, the same map but exact at both ends:
/// `a = 0` leaves `w_r` unchanged and `a = 1` puts it exactly on `u`.
///
/// # Panics
/// If `h.len() != weights.len()`.
#[inline]
pub fn kohonen_step<const D: usize>(weights: &mut [[f64; D]], u: &[f64; D], eps: f64, h: &[f64]) {
    assert_eq!(
        h.len(),
        weights.len(),
        "kohonen_step: h.len() must equal weights.len()"
    );
    for (w, &hr) in weights.iter_mut().zip(h) {
        let a = eps * hr;
        let b = 1.0 - a;
        for k in 0..D {
            w[k] = b * w[k] + a * u[k];
        }
    }
}

/// [`kohonen_step`] that skips every node with `h_r < cutoff` (worth it for large lattices and a
/// narrow neighbourhood). With `cutoff <= 0` it is identical to [`kohonen_step`], bit for bit.
///
/// # Panics
/// If `h.len() != weights.len()`.
#[inline]
pub fn kohonen_step_truncated<const D: usize>(
    weights: &mut [[f64; D]],
    u: &[f64; D],
    eps: f64,
    h: &[f64],
    cutoff: f64,
) {
    assert_eq!(
        h.len(),
        weights.len(),
        "kohonen_step_truncated: h.len() must equal weights.len()"
    );
    for (w, &hr) in weights.iter_mut().zip(h) {
        if hr < cutoff {
            continue;
        }
        let a = eps * hr;
        let b = 1.0 - a;
        for k in 0..D {
            w[k] = b * w[k] + a * u[k];
        }
    }
}

/// A self-contained Kohonen map: a lattice, one `D`-dimensional weight vector per node, and the
/// scratch space for allocation-free steps. (The visuomotor controller keeps its own arrays and
/// calls the free functions instead.)
#[derive(Clone, Debug)]
pub struct Som<const D: usize> {
    /// The lattice of the nodes.
    pub lattice: Lattice,
    /// `w_r` for every node `r`, in lattice index order.
    pub weights: Vec<[f64; D]>,
    scratch: NeighbourhoodScratch,
    h: Vec<f64>,
}

impl<const D: usize> Som<D> {
    /// A map over `lattice` with initial weights `weights` (one per node, all finite).
    ///
    /// # Errors
    /// [`LatticeError::WeightCount`] if the counts differ, [`LatticeError::NonFiniteWeight`] for
    /// a NaN or infinite component.
    pub fn new(lattice: Lattice, weights: Vec<[f64; D]>) -> Result<Som<D>, LatticeError> {
        if weights.len() != lattice.len() {
            return Err(LatticeError::WeightCount {
                expected: lattice.len(),
                got: weights.len(),
            });
        }
        for (index, w) in weights.iter().enumerate() {
            if let Some((component, &value)) = w.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(LatticeError::NonFiniteWeight {
                    index,
                    component,
                    value,
                });
            }
        }
        let scratch = NeighbourhoodScratch::new(&lattice);
        let h = vec![0.0; lattice.len()];
        Ok(Som {
            lattice,
            weights,
            scratch,
            h,
        })
    }

    /// The winner for `u` (see [`winner`]).
    pub fn winner(&self, u: &[f64; D]) -> usize {
        winner(&self.weights, u)
    }

    /// The neighbourhood `h_rs` of the last [`Som::step`] (all 0 before the first).
    pub fn last_neighbourhood(&self) -> &[f64] {
        &self.h
    }

    /// One learning step on input `u`: finds the winner `s`, computes `h_rs` of width `sigma`, and
    /// moves every `w_r` by `eps h_rs (u - w_r)`. Returns `s`. Allocates nothing unless the public
    /// `lattice` was replaced by one of another shape since the last step.
    ///
    /// # Panics
    /// If `sigma` is not `> 0`, or `weights.len()` no longer equals `lattice.len()`.
    pub fn step(&mut self, u: &[f64; D], eps: f64, sigma: f64) -> usize {
        assert_eq!(
            self.weights.len(),
            self.lattice.len(),
            "Som::step: one weight per lattice node"
        );
        if !self.scratch.fits(&self.lattice) {
            self.scratch = NeighbourhoodScratch::new(&self.lattice);
            self.h = vec![0.0; self.lattice.len()];
        }
        let s = winner(&self.weights, u);
        self.lattice
            .neighbourhood_into(s, sigma, &mut self.scratch, &mut self.h);
        kohonen_step(&mut self.weights, u, eps, &self.h);
        s
    }
}

#[cfg(test)]
mod tests;
