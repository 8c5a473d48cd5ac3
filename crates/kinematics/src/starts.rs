//! The deterministic starts of the reference solver within joint limits (reach checks, home
//! postures): the limits' midpoint, then a Halton sequence.

/// The deterministic starts within limits: start 0 is the limits' midpoint, start `k >= 1`
/// the `k`-th Halton point (one prime base per joint) scaled into them.
pub(crate) struct Starts<'a> {
    limits: &'a [[f64; 2]],
    primes: Vec<usize>,
    start: Vec<f64>,
}

impl<'a> Starts<'a> {
    pub(crate) fn new(limits: &'a [[f64; 2]]) -> Self {
        Starts {
            limits,
            primes: first_primes(limits.len()),
            start: vec![0.0; limits.len()],
        }
    }

    pub(crate) fn get(&mut self, k: usize) -> &[f64] {
        for ((t, &[lo, hi]), &b) in self.start.iter_mut().zip(self.limits).zip(&self.primes) {
            let u = if k == 0 { 0.5 } else { halton(k, b) };
            *t = lo + u * (hi - lo);
        }
        &self.start
    }
}

/// The radical inverse of `index` in base `base`: the Halton sequence's `index`-th value.
fn halton(mut index: usize, base: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while index > 0 {
        f /= base as f64;
        r += f * (index % base) as f64;
        index /= base;
    }
    r
}

/// The first `n` primes, one Halton base per joint.
fn first_primes(n: usize) -> Vec<usize> {
    let mut primes: Vec<usize> = Vec::with_capacity(n);
    let mut c = 2;
    while primes.len() < n {
        if primes.iter().all(|p| c % p != 0) {
            primes.push(c);
        }
        c += 1;
    }
    primes
}
