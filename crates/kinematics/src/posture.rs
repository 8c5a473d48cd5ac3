//! Random convex postures: the paper's initial joint angles of every neuron.

use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};

use crate::KinematicsError;

/// Draws postures uniformly from one interval for the yaw `theta[0]`, one for the shoulder
/// `theta[1]` and one shared by every relative bend `theta[2..]` (radians).
///
/// The bend interval may not straddle zero, so every sample is convex ([`crate::is_convex`]),
/// as the paper requires of its initial postures. [`PostureSampler::new`] and deserialization
/// both validate; if you build one by struct literal, call [`PostureSampler::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, try_from = "RawSampler")]
pub struct PostureSampler {
    /// `[lo, hi]` for the base yaw.
    pub yaw: [f64; 2],
    /// `[lo, hi]` for the shoulder's elevation.
    pub shoulder: [f64; 2],
    /// `[lo, hi]` for every relative bend; `hi <= 0` or `lo >= 0`.
    pub bend: [f64; 2],
}

/// What deserialization reads before [`PostureSampler::new`] validates it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSampler {
    yaw: [f64; 2],
    shoulder: [f64; 2],
    bend: [f64; 2],
}

impl TryFrom<RawSampler> for PostureSampler {
    type Error = KinematicsError;
    fn try_from(r: RawSampler) -> Result<Self, Self::Error> {
        PostureSampler::new(r.yaw, r.shoulder, r.bend)
    }
}

impl Default for PostureSampler {
    /// Yaw `[-pi/3, pi/3]`, shoulder `[0, pi/2]`, bend `[-pi/2, 0]`: the arm rises from the
    /// shoulder and curls down toward a table in front of it.
    fn default() -> Self {
        PostureSampler {
            yaw: [-FRAC_PI_3, FRAC_PI_3],
            shoulder: [0.0, FRAC_PI_2],
            bend: [-FRAC_PI_2, 0.0],
        }
    }
}

fn check_interval(field: &str, [lo, hi]: [f64; 2]) -> Result<(), KinematicsError> {
    if lo.is_finite() && hi.is_finite() && lo <= hi {
        Ok(())
    } else {
        Err(KinematicsError::invalid(
            field,
            "[lo, hi] with both finite and lo <= hi",
            format!("[{lo}, {hi}]"),
        ))
    }
}

/// Uniform in `[lo, hi]`; the clamp keeps rounding from leaving the interval (and so from
/// flipping a bend's sign).
fn uniform<R: rand::Rng + ?Sized>([lo, hi]: [f64; 2], rng: &mut R) -> f64 {
    (lo + rng.random::<f64>() * (hi - lo)).clamp(lo, hi)
}

impl PostureSampler {
    /// A validated sampler.
    ///
    /// # Errors
    /// An interval is not finite with `lo <= hi`, or `bend` straddles zero (`lo < 0 < hi`).
    pub fn new(
        yaw: [f64; 2],
        shoulder: [f64; 2],
        bend: [f64; 2],
    ) -> Result<PostureSampler, KinematicsError> {
        let s = PostureSampler {
            yaw,
            shoulder,
            bend,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks what [`PostureSampler::new`] checks.
    ///
    /// # Errors
    /// As [`PostureSampler::new`].
    pub fn validate(&self) -> Result<(), KinematicsError> {
        check_interval("yaw", self.yaw)?;
        check_interval("shoulder", self.shoulder)?;
        check_interval("bend", self.bend)?;
        let [lo, hi] = self.bend;
        if lo < 0.0 && hi > 0.0 {
            return Err(KinematicsError::invalid(
                "bend",
                "an interval on one side of zero (hi <= 0 or lo >= 0), so every posture is convex",
                format!("[{lo}, {hi}]"),
            ));
        }
        Ok(())
    }

    /// A fresh posture of `joint_count` angles (see [`PostureSampler::sample_into`]).
    pub fn sample<R: rand::Rng + ?Sized>(&self, joint_count: usize, rng: &mut R) -> Vec<f64> {
        let mut theta = vec![0.0; joint_count];
        self.sample_into(&mut theta, rng);
        theta
    }

    /// Fills `theta` with a posture: `theta[0]` from `yaw`, `theta[1]` from `shoulder`, every
    /// later angle from `bend`. Any length works; a short slice takes only the first draws.
    pub fn sample_into<R: rand::Rng + ?Sized>(&self, theta: &mut [f64], rng: &mut R) {
        for (j, t) in theta.iter_mut().enumerate() {
            let interval = match j {
                0 => self.yaw,
                1 => self.shoulder,
                _ => self.bend,
            };
            *t = uniform(interval, rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::is_convex;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn default_samples_are_convex_and_in_range() {
        let s = PostureSampler::default();
        s.validate().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for n in 2..8 {
            for _ in 0..200 {
                let t = s.sample(n, &mut rng);
                assert_eq!(t.len(), n);
                assert!(is_convex(&t));
                assert!(t[0].abs() <= FRAC_PI_3);
                assert!((0.0..=FRAC_PI_2).contains(&t[1]));
                assert!(t[2..].iter().all(|&b| (-FRAC_PI_2..=0.0).contains(&b)));
            }
        }
    }

    #[test]
    fn positive_bends_are_allowed_and_convex() {
        let s = PostureSampler::new([0.0, 0.0], [0.0, 1.0], [0.0, 1.0]).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..100 {
            let t = s.sample(6, &mut rng);
            assert_eq!(t[0], 0.0);
            assert!(t[2..].iter().all(|&b| b >= 0.0));
        }
    }

    #[test]
    fn rejects_bad_intervals_naming_the_field() {
        let e = PostureSampler::new([0.0, 0.0], [0.0, 1.0], [-0.1, 0.1]).unwrap_err();
        assert!(e.to_string().starts_with("bend must be"), "{e}");
        let e = PostureSampler::new([1.0, 0.0], [0.0, 1.0], [-0.1, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("yaw must be"), "{e}");
        let e = PostureSampler::new([0.0, 0.0], [0.0, f64::NAN], [-0.1, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("shoulder must be"), "{e}");
    }
}
