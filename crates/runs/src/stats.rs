//! Statistics over seeds: every median, mean and 10-90% band of the project comes from
//! [`Spread::of`] or the quantile functions it is built on.

/// The `q`-quantile (0..=1) of the non-NaN values, linear interpolation; NaN if there are none.
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    quantile_sorted(&sorted(xs), q)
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

/// The non-NaN values, sorted.
fn sorted(xs: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| !x.is_nan()).collect();
    v.sort_by(f64::total_cmp);
    v
}

fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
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

/// How values spread over seeds: median, mean and the 10% and 90% quantiles (NaN values, the
/// not measurable ones, left out; all NaN where none is left).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// The median.
    pub median: f64,
    /// The mean.
    pub mean: f64,
    /// The 10% quantile.
    pub p10: f64,
    /// The 90% quantile.
    pub p90: f64,
}

impl Spread {
    /// The spread of `xs`, sorted once.
    pub fn of(xs: &[f64]) -> Self {
        let v = sorted(xs);
        Self {
            median: quantile_sorted(&v, 0.5),
            mean: mean(xs),
            p10: quantile_sorted(&v, 0.1),
            p90: quantile_sorted(&v, 0.9),
        }
    }

    /// The 10-90% width, `p90 - p10`; infinite when 10% of the values or more are infinite.
    pub fn width(&self) -> f64 {
        if self.p90.is_infinite() {
            self.p90
        } else {
            self.p90 - self.p10
        }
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

    #[test]
    fn spread_is_the_quantiles_and_the_mean() {
        let xs: Vec<f64> = (0..11).map(|k| f64::from(k) * 10.0).collect();
        let s = Spread::of(&xs);
        assert_eq!((s.median, s.mean, s.p10, s.p90), (50.0, 50.0, 10.0, 90.0));
        assert_eq!(s.width(), 80.0);
        let mut never = xs.clone();
        never[10] = f64::INFINITY;
        never[9] = f64::INFINITY;
        assert!(Spread::of(&never).width().is_infinite());
        let none = Spread::of(&[f64::NAN]);
        assert!(none.median.is_nan() && none.mean.is_nan() && none.p10.is_nan());
    }
}
