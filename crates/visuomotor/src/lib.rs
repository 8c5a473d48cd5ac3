//! TODO
#[cfg(test)]
mod t {
    use rand::{RngExt, SeedableRng};
    #[test]
    fn r() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let x: f64 = r.random();
        let y = r.random_range(0.0..1.0);
        let n: f64 = rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut r);
        assert!(x + y + n < 100.0);
    }
}
