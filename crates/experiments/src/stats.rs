//! Statistics over seeds.

/// The `q`-quantile (0..=1) of the finite values, linear interpolation; NaN if there are none.
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let f = pos - lo as f64;
    // Equal neighbours (two infinities among them) need no interpolation: inf - inf is NaN.
    if v[lo] == v[hi] {
        v[lo]
    } else {
        v[lo] + f * (v[hi] - v[lo])
    }
}

/// The median.
pub fn median(xs: &[f64]) -> f64 {
    quantile(xs, 0.5)
}

/// The mean of the non-NaN values; NaN if there are none.
pub fn mean(xs: &[f64]) -> f64 {
    let v: Vec<f64> = xs.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_by_hand() {
        let xs = [3.0, 1.0, 2.0, f64::NAN, 4.0];
        assert_eq!(median(&xs), 2.5);
        assert_eq!(quantile(&xs, 0.0), 1.0);
        assert_eq!(quantile(&xs, 1.0), 4.0);
        assert_eq!(mean(&xs), 2.5);
        assert!(median(&[]).is_nan());
        assert_eq!(median(&[f64::INFINITY, 1.0, 2.0]), 2.0);
        assert_eq!(
            median(&[f64::INFINITY, f64::INFINITY, 1.0, 2.0]),
            f64::INFINITY
        );
        // Every seed "never": the median is never, not NaN.
        assert_eq!(median(&[f64::INFINITY; 4]), f64::INFINITY);
        assert_eq!(
            quantile(&[1.0, f64::INFINITY, f64::INFINITY], 0.75),
            f64::INFINITY
        );
    }
}
