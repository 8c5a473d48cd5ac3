//! The n-dimensional lattice of neurons and its Gaussian neighbourhood `h_rs`.

use serde::{Deserialize, Serialize};

use crate::LatticeError;

/// A regular n-dimensional lattice of nodes (neurons), indexed row-major: the last axis varies
/// fastest, so node `(c_0, .., c_{n-1})` has index `sum_a c_a * stride_a` with `stride_{n-1} = 1`.
///
/// Serialised as `{ shape = [..] }`; deserialising validates the shape like [`Lattice::new`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "LatticeRepr", into = "LatticeRepr")]
pub struct Lattice {
    shape: Vec<usize>,
    strides: Vec<usize>,
    len: usize,
}

/// The serialised form of a [`Lattice`]: only the shape, so a file cannot hold inconsistent strides.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeRepr {
    shape: Vec<usize>,
}

impl TryFrom<LatticeRepr> for Lattice {
    type Error = LatticeError;
    fn try_from(repr: LatticeRepr) -> Result<Self, Self::Error> {
        Lattice::new(&repr.shape)
    }
}

impl From<Lattice> for LatticeRepr {
    fn from(lattice: Lattice) -> Self {
        LatticeRepr {
            shape: lattice.shape,
        }
    }
}

impl Lattice {
    /// A lattice of the given shape (side lengths per axis), e.g. `&[7, 12, 4]` for the paper's 336 neurons.
    ///
    /// # Errors
    /// [`LatticeError::NoAxes`] for an empty shape, [`LatticeError::ZeroSide`] for a side of 0,
    /// [`LatticeError::TooManyNodes`] if the node count overflows `usize`.
    pub fn new(shape: &[usize]) -> Result<Lattice, LatticeError> {
        if shape.is_empty() {
            return Err(LatticeError::NoAxes);
        }
        if let Some(axis) = shape.iter().position(|&side| side == 0) {
            return Err(LatticeError::ZeroSide {
                axis,
                shape: shape.to_vec(),
            });
        }
        let mut strides = vec![0; shape.len()];
        let mut len: usize = 1;
        for (stride, &side) in strides.iter_mut().zip(shape).rev() {
            *stride = len;
            len = len
                .checked_mul(side)
                .ok_or_else(|| LatticeError::TooManyNodes {
                    shape: shape.to_vec(),
                })?;
        }
        Ok(Lattice {
            shape: shape.to_vec(),
            strides,
            len,
        })
    }

    /// The side length of every axis.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// The index step of one unit along every axis (the last axis has stride 1).
    pub fn strides(&self) -> &[usize] {
        &self.strides
    }

    /// The number of axes.
    pub fn dims(&self) -> usize {
        self.shape.len()
    }

    /// The number of nodes (the product of the sides).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: a lattice has at least one node. Present for API symmetry with `len`.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The coordinate of `index` along `axis`.
    #[inline]
    fn coord(&self, index: usize, axis: usize) -> usize {
        (index / self.strides[axis]) % self.shape[axis]
    }

    #[inline]
    fn check_index(&self, index: usize) {
        assert!(
            index < self.len,
            "lattice index {index} out of range (len {})",
            self.len
        );
    }

    /// The lattice coordinates of node `index`.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn coords(&self, index: usize) -> Vec<usize> {
        let mut out = vec![0; self.dims()];
        self.coords_into(index, &mut out);
        out
    }

    /// Writes the lattice coordinates of node `index` into `out`, without allocating.
    ///
    /// # Panics
    /// If `index >= self.len()` or `out.len() != self.dims()`.
    pub fn coords_into(&self, index: usize, out: &mut [usize]) {
        self.check_index(index);
        assert_eq!(
            out.len(),
            self.dims(),
            "coords_into: out.len() must equal dims()"
        );
        let mut rest = index;
        for (c, &stride) in out.iter_mut().zip(&self.strides) {
            *c = rest / stride;
            rest %= stride;
        }
    }

    /// The index of the node at `coords`, or `None` if `coords` has the wrong length or lies outside.
    pub fn index(&self, coords: &[usize]) -> Option<usize> {
        if coords.len() != self.dims() {
            return None;
        }
        let mut index = 0;
        for ((&c, &side), &stride) in coords.iter().zip(&self.shape).zip(&self.strides) {
            if c >= side {
                return None;
            }
            // No overflow: c * stride + (the rest) < side * stride <= len.
            index += c * stride;
        }
        Some(index)
    }

    /// The squared Euclidean lattice distance `|r - s|^2` between nodes `a` and `b`.
    ///
    /// # Panics
    /// If either index is out of range.
    pub fn distance_sq(&self, a: usize, b: usize) -> f64 {
        self.check_index(a);
        self.check_index(b);
        (0..self.dims())
            .map(|axis| {
                let d = self.coord(a, axis).abs_diff(self.coord(b, axis)) as f64;
                d * d
            })
            .sum()
    }

    /// The axis neighbours of `index` inside the lattice (up to `2 * dims`, fewer at faces):
    /// for each axis in order, the node one step lower, then the one step higher.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn neighbours(&self, index: usize) -> impl Iterator<Item = usize> + '_ {
        self.check_index(index);
        (0..self.dims()).flat_map(move |axis| {
            let c = self.coord(index, axis);
            let stride = self.strides[axis];
            let lower = (c > 0).then(|| index - stride);
            let upper = (c + 1 < self.shape[axis]).then(|| index + stride);
            lower.into_iter().chain(upper)
        })
    }

    /// Every unordered pair of adjacent nodes exactly once, as `(lower index, higher index)`,
    /// ordered by the lower index, then by axis.
    pub fn neighbour_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.len).flat_map(move |index| {
            (0..self.dims())
                .filter(move |&axis| self.coord(index, axis) + 1 < self.shape[axis])
                .map(move |axis| (index, index + self.strides[axis]))
        })
    }

    /// Writes `h_rs = exp(-|r - s|^2 / (2 sigma^2))` for every node `r` into `out`, winner `s = winner`.
    ///
    /// Because the Gaussian of a squared Euclidean distance factorises over the axes, this takes
    /// one exponential per distinct offset from the winner over all axes (at most the longest side
    /// minus 1: 11 for the paper's 7 x 12 x 4) and then only products; it allocates nothing. The
    /// result equals [`Lattice::neighbourhood_direct`] to rounding (a few ulp; relative accuracy is
    /// lost only where values fall below `f64::MIN_POSITIVE`). `h` at the winner is exactly 1.
    ///
    /// The values are deterministic to the bit: each is `t_0 * (t_1 * (.. * t_{n-1}))` of the
    /// per-axis factors `t_a = exp(-d_a^2 / (2 sigma^2))` (exactly 1 at `d_a = 0`), in IEEE
    /// round-to-nearest. Products whose operands or result fall below the normal range (a narrow
    /// neighbourhood's far tail) are computed with integers to the same bits: the hardware takes a
    /// ~70 ns microcode assist for each of those.
    ///
    /// # Panics
    /// If `winner >= self.len()`, `out.len() != self.len()`, `scratch` was made for a lattice of a
    /// different shape, or `sigma` is not `> 0` (NaN included). `sigma = +inf` gives all ones.
    pub fn neighbourhood_into(
        &self,
        winner: usize,
        sigma: f64,
        scratch: &mut NeighbourhoodScratch,
        out: &mut [f64],
    ) {
        self.check_index(winner);
        assert!(sigma > 0.0, "neighbourhood sigma must be > 0, got {sigma}");
        assert_eq!(
            out.len(),
            self.len,
            "neighbourhood_into: out.len() must equal the lattice's len()"
        );
        assert!(
            scratch.shape == self.shape,
            "neighbourhood_into: scratch was made for shape {:?}, lattice has {:?}",
            scratch.shape,
            self.shape
        );
        // May be +inf for tiny sigma (then every offset but 0 gives exp(-inf) = 0) or 0 for sigma = inf.
        let inv = 1.0 / (2.0 * sigma * sigma);

        // One table of exp(-d^2 / (2 sigma^2)) for every offset d that occurs on any axis: the
        // per-axis tables below are copies of it, so each distinct offset costs one exp.
        let dims = self.dims();
        let reach = (0..dims)
            .map(|axis| {
                let s = self.coord(winner, axis);
                s.max(self.shape[axis] - 1 - s)
            })
            .max()
            .unwrap_or(0);
        let gauss = &mut scratch.gauss[..=reach];
        gauss[0] = 1.0; // exact at the winner, and no 0 * inf for tiny sigma
        for (d, g) in gauss.iter_mut().enumerate().skip(1) {
            let d = d as f64;
            *g = gauss_exp(-(d * d) * inv);
        }

        // Per-axis tables t_a[c] = exp(-(c - s_a)^2 / (2 sigma^2)).
        for axis in 0..dims {
            let s = self.coord(winner, axis);
            let table = &mut scratch.tables[scratch.offsets[axis]..scratch.offsets[axis + 1]];
            for (c, t) in table.iter_mut().enumerate() {
                *t = scratch.gauss[c.abs_diff(s)];
            }
        }

        // Outer product, built from the last axis backwards in the front of `out`: after axis a,
        // out[..block] holds the product over axes a..n (block = n_a * .. * n_{n-1}), and the next
        // axis writes n_{a-1} scaled copies of it. Long contiguous loops without aliasing vectorise.
        let last = &scratch.tables[scratch.offsets[dims - 1]..scratch.offsets[dims]];
        out[..last.len()].copy_from_slice(last);
        let mut filled = last.len();
        for axis in (0..dims - 1).rev() {
            let table = &scratch.tables[scratch.offsets[axis]..scratch.offsets[axis + 1]];
            let (block, rest) = out.split_at_mut(filled);
            let low = min_positive(block);
            for (dst, &g) in rest[..filled * (table.len() - 1)]
                .chunks_exact_mut(filled)
                .zip(&table[1..])
            {
                scale_into(dst, block, low, g);
            }
            scale_in_place(block, low, table[0]);
            filled *= table.len();
        }
        debug_assert_eq!(filled, self.len);
    }

    /// `h_rs` by the direct formula `exp(-|r - s|^2 / (2 sigma^2))`, node by node (allocates;
    /// for tests and as the definition [`Lattice::neighbourhood_into`] is checked against).
    ///
    /// # Panics
    /// If `winner >= self.len()` or `sigma` is not `> 0`.
    pub fn neighbourhood_direct(&self, winner: usize, sigma: f64) -> Vec<f64> {
        self.check_index(winner);
        (0..self.len)
            .map(|r| gaussian(self.distance_sq(r, winner), sigma))
            .collect()
    }
}

/// Per-axis tables for [`Lattice::neighbourhood_into`], allocated once per lattice (the sum of the
/// sides, 23 values for 7 x 12 x 4) so the per-trial call allocates nothing.
#[derive(Clone, Debug)]
pub struct NeighbourhoodScratch {
    shape: Vec<usize>,
    /// `offsets[a]..offsets[a + 1]` is axis `a`'s table in `tables`.
    offsets: Vec<usize>,
    tables: Vec<f64>,
    /// `exp(-d^2 / (2 sigma^2))` for `d = 0 .. max side`, shared by the axes.
    gauss: Vec<f64>,
}

impl NeighbourhoodScratch {
    /// Scratch space sized for `lattice`.
    pub fn new(lattice: &Lattice) -> NeighbourhoodScratch {
        let mut offsets = Vec::with_capacity(lattice.dims() + 1);
        offsets.push(0);
        let mut total = 0usize;
        for &side in lattice.shape() {
            total += side;
            offsets.push(total);
        }
        let longest = lattice.shape().iter().copied().max().unwrap_or(1);
        NeighbourhoodScratch {
            shape: lattice.shape().to_vec(),
            offsets,
            tables: vec![0.0; total],
            gauss: vec![0.0; longest],
        }
    }

    /// Whether this scratch fits `lattice` (was made for a lattice of the same shape).
    pub fn fits(&self, lattice: &Lattice) -> bool {
        self.shape == lattice.shape()
    }
}

/// The per-axis factors `g(d) = exp(-d^2 / (2 sigma^2))` of the factorised neighbourhood, for
/// offsets `d = 0, 1, ..`, cached per `sigma` and computed lazily (an offset's `exp` is taken the
/// first time it is asked for). The values are those [`Lattice::neighbourhood_into`] multiplies,
/// to the bit: `h_rs` is `g(d_0) * (g(d_1) * (.. * g(d_{n-1})))` of the offsets `d_a = |r_a - s_a|`.
///
/// With `sigma` fixed (a schedule after its end) no `exp` is taken again; a changing `sigma`
/// costs one `exp` per offset asked for.
#[derive(Clone, Debug, Default)]
pub struct AxisGauss {
    /// The bits of the `sigma` the table holds (`None`: no table yet).
    sigma: Option<u64>,
    inv: f64,
    values: Vec<f64>,
}

impl AxisGauss {
    /// An empty table.
    pub fn new() -> AxisGauss {
        AxisGauss::default()
    }

    /// Makes the table that of `sigma`, keeping the cached values if `sigma` is the same.
    ///
    /// # Panics
    /// If `sigma` is not `> 0` (NaN included).
    #[inline]
    pub fn set_sigma(&mut self, sigma: f64) {
        assert!(sigma > 0.0, "neighbourhood sigma must be > 0, got {sigma}");
        if self.sigma != Some(sigma.to_bits()) {
            self.sigma = Some(sigma.to_bits());
            // The expression of `neighbourhood_into`.
            self.inv = 1.0 / (2.0 * sigma * sigma);
            self.values.clear();
            self.values.push(1.0);
        }
    }

    /// `g(d)`, exactly 1 at `d = 0`.
    ///
    /// # Panics
    /// If no `sigma` was set.
    #[inline]
    pub fn get(&mut self, d: usize) -> f64 {
        assert!(self.sigma.is_some(), "AxisGauss: no sigma set");
        while self.values.len() <= d {
            let k = self.values.len() as f64;
            self.values.push(gauss_exp(-(k * k) * self.inv));
        }
        self.values[d]
    }

    /// The largest `d <= max_d` with `g(d) >= thr`, for `0 < thr <= 1/2` (`g(0) = 1` always
    /// qualifies), and makes sure `g(0..=d)` are cached ([`AxisGauss::values`]). Every offset
    /// `d < d' <= max_d` has `g(d') < thr`: once a computed `g` is below 1/2 the exact values
    /// decrease by a factor `exp(-(2d + 1) / (2 sigma^2)) < 1 - 2^-30` per step (for any `d` below
    /// `2^28`), far more than the ulp `exp` may be off, so the computed ones decrease too (and 0
    /// stays 0).
    ///
    /// # Panics
    /// If no `sigma` was set, or `thr` is not in `(0, 1/2]`.
    #[inline]
    pub fn extent(&mut self, thr: f64, max_d: usize) -> usize {
        assert!(
            thr > 0.0 && thr <= 0.5,
            "AxisGauss::extent: threshold {thr} outside (0, 1/2]"
        );
        assert!(self.sigma.is_some(), "AxisGauss: no sigma set");
        // The cached values first, then one `exp` per further offset.
        let cached = self.values.len().min(max_d.saturating_add(1));
        match self.values[1..cached].iter().position(|&g| g < thr) {
            Some(d) => d,
            None => {
                let mut d = cached - 1;
                while d < max_d && self.get(d + 1) >= thr {
                    d += 1;
                }
                d
            }
        }
    }

    /// The cached values `g(0), g(1), ..` (at least `g(0..=d)` after [`AxisGauss::extent`]
    /// returned `d`).
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// `exp(x)` for the neighbourhood's exponents `x <= 0`. Below `-1024` the result is 0 (the true
/// value is below 1e-444, far under half the smallest subnormal; glibc's `exp` returns exactly 0
/// there too, through a slower underflow path), so it is returned without the call.
#[inline]
fn gauss_exp(x: f64) -> f64 {
    if x <= -1024.0 { 0.0 } else { x.exp() }
}

/// `2^-1021`: a product of normal numbers `g * b` with `b >= 2^-1021 / g` is normal.
const SAFE_PRODUCT: f64 = f64::from_bits(2 << 52);

/// The smallest non-zero value of `xs` (all `>= 0`), `+inf` if there is none. Two lanes in the
/// `a < b ? a : b` form of `minpd`, so it vectorises.
#[inline]
fn min_positive(xs: &[f64]) -> f64 {
    let mut m = [f64::INFINITY; 2];
    let mut pairs = xs.chunks_exact(2);
    for p in &mut pairs {
        for j in 0..2 {
            let x = if p[j] == 0.0 { f64::INFINITY } else { p[j] };
            m[j] = if x < m[j] { x } else { m[j] };
        }
    }
    for &x in pairs.remainder() {
        if x != 0.0 && x < m[0] {
            m[0] = x;
        }
    }
    if m[0] < m[1] { m[0] } else { m[1] }
}

/// Whether some `g * b`, `b` a value `>= low` (the smallest non-zero one) or 0, could take an
/// operand or a result below the normal range, where the hardware multiply is exact but about 50
/// times slower (a microcode assist). Zeros are harmless: `0 * x = +0` at full speed.
#[inline]
fn needs_soft(low: f64, g: f64) -> bool {
    // Biased exponents: both normal and e_g + e_low >= 1024 make every g * b >= 2^-1022.
    let (eg, el) = (g.to_bits() >> 52, low.to_bits() >> 52);
    g != 0.0 && low.is_finite() && (eg == 0 || el == 0 || eg + el < 1024)
}

/// `dst[i] = g * src[i]` (`low` the smallest non-zero `src[i]`), bit for bit the hardware
/// product, without subnormal assists.
#[inline]
fn scale_into(dst: &mut [f64], src: &[f64], low: f64, g: f64) {
    if !needs_soft(low, g) {
        for (o, &b) in dst.iter_mut().zip(src) {
            *o = g * b;
        }
    } else if g < f64::MIN_POSITIVE {
        for (o, &b) in dst.iter_mut().zip(src) {
            *o = mul_soft(g, b);
        }
    } else {
        // Vector products of the safe lanes (the others multiply 0), then the few others.
        let thr = SAFE_PRODUCT / g;
        for (o, &b) in dst.iter_mut().zip(src) {
            *o = g * if b >= thr { b } else { 0.0 };
        }
        for (o, &b) in dst.iter_mut().zip(src) {
            if b < thr && b != 0.0 {
                *o = mul_nonneg(g, b);
            }
        }
    }
}

/// `block[i] *= g`, as [`scale_into`].
#[inline]
fn scale_in_place(block: &mut [f64], low: f64, g: f64) {
    if !needs_soft(low, g) {
        for o in block.iter_mut() {
            *o *= g;
        }
    } else {
        for o in block.iter_mut() {
            *o = mul_nonneg(g, *o);
        }
    }
}

/// `a * b` for finite `a, b >= 0` whose product is finite: the hardware product where no operand
/// or result can be subnormal, otherwise [`mul_soft`].
#[inline]
fn mul_nonneg(a: f64, b: f64) -> f64 {
    let (ea, eb) = (a.to_bits() >> 52, b.to_bits() >> 52);
    if ea != 0 && eb != 0 {
        // Both normal: a * b is in [2^(ea + eb - 2046), 2^(ea + eb - 2044)).
        if ea + eb >= 1024 {
            return a * b; // >= 2^-1022: the hardware is fast and exact
        }
        if ea + eb <= 968 {
            return 0.0; // < 2^-1076, below half the smallest subnormal: rounds to +0
        }
    }
    mul_soft(a, b)
}

/// `a * b` rounded to nearest, ties to even, computed with integers: the same bits as the hardware
/// product, subnormal and underflowing results included. For finite `a, b >= 0` whose product is
/// finite (`+inf` is returned on overflow).
fn mul_soft(a: f64, b: f64) -> f64 {
    // value = m 2^e with an integer significand m (no hidden bit for subnormals)
    fn split(x: f64) -> (u128, i32) {
        let bits = x.to_bits();
        let (field, frac) = ((bits >> 52) as i32, bits & ((1 << 52) - 1));
        if field == 0 {
            (u128::from(frac), -1074)
        } else {
            (u128::from(frac | (1 << 52)), field - 1075)
        }
    }
    debug_assert!(a >= 0.0 && b >= 0.0 && a.is_finite() && b.is_finite());
    let ((ma, ea), (mb, eb)) = (split(a), split(b));
    let p = ma * mb; // < 2^106
    if p == 0 {
        return 0.0;
    }
    let e = ea + eb;
    let len = 128 - p.leading_zeros() as i32;
    // The exponent of the result's last significand bit: 53 bits, but not below the subnormal grid.
    let lsb = (e + len - 53).max(-1074);
    let shift = lsb - e;
    let q = if shift <= 0 {
        p << -shift
    } else if shift >= 128 {
        0
    } else {
        let q = p >> shift;
        let rem = p & ((1u128 << shift) - 1);
        let half = 1u128 << (shift - 1);
        if rem > half || (rem == half && q & 1 == 1) {
            q + 1
        } else {
            q
        }
    };
    // q <= 2^53 carries into the exponent field on its own: bits = (lsb + 1074) << 52 + q.
    let bits = (((lsb + 1074) as u64) << 52) + q as u64;
    if bits >= f64::INFINITY.to_bits() {
        f64::INFINITY
    } else {
        f64::from_bits(bits)
    }
}

/// The Gaussian neighbourhood function `exp(-d2 / (2 sigma^2))` of a squared distance `d2`;
/// exactly 1 at `d2 = 0` (even when `2 sigma^2` underflows to 0).
///
/// # Panics
/// If `sigma` is not `> 0` (NaN included).
#[inline]
pub fn gaussian(distance_sq: f64, sigma: f64) -> f64 {
    assert!(sigma > 0.0, "gaussian sigma must be > 0, got {sigma}");
    if distance_sq == 0.0 {
        return 1.0;
    }
    (-distance_sq / (2.0 * sigma * sigma)).exp()
}

#[cfg(test)]
mod tests;
