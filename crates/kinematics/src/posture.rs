//! Random initial postures: the joint angles every neuron starts from. The paper's convex
//! postures for the yaw-pitch arm, or postures around a home posture for a general arm.

use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};

use crate::KinematicsError;

/// How initial postures are drawn: the paper's convex postures of a yaw-pitch arm, or
/// postures around a home posture within a general arm's limits.
///
/// It (de)serializes as the inner kind without a tag: a table with `yaw`, `shoulder` and
/// `bend` is convex, one with `home`, `spread` and `limits` the home kind; both validate on
/// the way in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "RawSampler")]
pub enum PostureSampler {
    /// The paper's convex postures ([`ConvexPostures`]).
    Convex(ConvexPostures),
    /// Postures around a home posture ([`HomePostures`]).
    Home(HomePostures),
}

/// Draws postures uniformly from one interval for the yaw `theta[0]`, one for the shoulder
/// `theta[1]` and one shared by every relative bend `theta[2..]` (radians).
///
/// The bend interval may not straddle zero, so every sample is convex ([`crate::is_convex`]),
/// as the paper requires of its initial postures. [`ConvexPostures::new`] and deserialization
/// both validate; if you build one by struct literal, call [`ConvexPostures::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvexPostures {
    /// `[lo, hi]` for the base yaw.
    pub yaw: [f64; 2],
    /// `[lo, hi]` for the shoulder's elevation.
    pub shoulder: [f64; 2],
    /// `[lo, hi]` for every relative bend; `hi <= 0` or `lo >= 0`.
    pub bend: [f64; 2],
}

/// Draws each joint `j` uniformly from `[max(lo_j, home_j - spread), min(hi_j, home_j +
/// spread)]`: postures scattered around a home posture, inside a general arm's limits
/// (radians). [`HomePostures::new`], [`HomePostures::within`] and deserialization validate; if
/// you build one by struct literal, call [`HomePostures::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomePostures {
    /// The home posture, one angle per joint, each within its limits.
    pub home: Vec<f64>,
    /// How far each joint may stray from home, radians; finite and `> 0`.
    pub spread: f64,
    /// `[lo, hi]` per joint, finite with `lo <= hi`: the arm's joint limits.
    pub limits: Vec<[f64; 2]>,
}

/// Every field of either kind, so that serde names an unknown or mistyped field by its path
/// (an untagged enum would only say that no variant matched).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSampler {
    #[serde(default, deserialize_with = "crate::present")]
    yaw: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "crate::present")]
    shoulder: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "crate::present")]
    bend: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "crate::present")]
    home: Option<Vec<f64>>,
    #[serde(default, deserialize_with = "crate::present")]
    spread: Option<f64>,
    #[serde(default, deserialize_with = "crate::present")]
    limits: Option<Vec<[f64; 2]>>,
}

impl TryFrom<RawSampler> for PostureSampler {
    type Error = String;
    fn try_from(r: RawSampler) -> Result<Self, String> {
        let home = r.home.is_some() || r.spread.is_some() || r.limits.is_some();
        let convex = r.yaw.is_some() || r.shoulder.is_some() || r.bend.is_some();
        if home && convex {
            return Err(
                "postures are either convex (`yaw`, `shoulder`, `bend`) or around a \
                 home posture (`home`, `spread`, `limits`), not both"
                    .into(),
            );
        }
        let missing = |f: &str| format!("missing field `{f}`");
        let sampler = if home {
            HomePostures::new(
                r.home.ok_or_else(|| missing("home"))?,
                r.spread.ok_or_else(|| missing("spread"))?,
                r.limits.ok_or_else(|| missing("limits"))?,
            )
            .map(PostureSampler::Home)
        } else {
            ConvexPostures::new(
                r.yaw.ok_or_else(|| missing("yaw"))?,
                r.shoulder.ok_or_else(|| missing("shoulder"))?,
                r.bend.ok_or_else(|| missing("bend"))?,
            )
            .map(PostureSampler::Convex)
        };
        sampler.map_err(|e| e.to_string())
    }
}

impl Default for PostureSampler {
    /// The convex kind's default ([`ConvexPostures::default`]).
    fn default() -> Self {
        PostureSampler::Convex(ConvexPostures::default())
    }
}

impl From<ConvexPostures> for PostureSampler {
    fn from(c: ConvexPostures) -> Self {
        PostureSampler::Convex(c)
    }
}

impl From<HomePostures> for PostureSampler {
    fn from(h: HomePostures) -> Self {
        PostureSampler::Home(h)
    }
}

impl PostureSampler {
    /// A validated convex sampler ([`ConvexPostures::new`]).
    ///
    /// # Errors
    /// As [`ConvexPostures::new`].
    pub fn new(
        yaw: [f64; 2],
        shoulder: [f64; 2],
        bend: [f64; 2],
    ) -> Result<PostureSampler, KinematicsError> {
        ConvexPostures::new(yaw, shoulder, bend).map(PostureSampler::Convex)
    }

    /// Checks what the kind's constructor checks.
    ///
    /// # Errors
    /// As [`ConvexPostures::validate`] or [`HomePostures::validate`].
    pub fn validate(&self) -> Result<(), KinematicsError> {
        match self {
            PostureSampler::Convex(c) => c.validate(),
            PostureSampler::Home(h) => h.validate(),
        }
    }

    /// The number of joints the postures are for: `None` for the convex kind (any number),
    /// the home posture's length for the home kind.
    pub fn joint_count(&self) -> Option<usize> {
        match self {
            PostureSampler::Convex(_) => None,
            PostureSampler::Home(h) => Some(h.home.len()),
        }
    }

    /// A fresh posture of `joint_count` angles (see [`PostureSampler::sample_into`]).
    pub fn sample<R: rand::Rng + ?Sized>(&self, joint_count: usize, rng: &mut R) -> Vec<f64> {
        let mut theta = vec![0.0; joint_count];
        self.sample_into(&mut theta, rng);
        theta
    }

    /// Fills `theta` with a posture, one `f64` draw per filled angle in joint order:
    /// [`ConvexPostures::sample_into`] or [`HomePostures::sample_into`].
    pub fn sample_into<R: rand::Rng + ?Sized>(&self, theta: &mut [f64], rng: &mut R) {
        match self {
            PostureSampler::Convex(c) => c.sample_into(theta, rng),
            PostureSampler::Home(h) => h.sample_into(theta, rng),
        }
    }
}

impl Default for ConvexPostures {
    /// Yaw `[-pi/3, pi/3]`, shoulder `[0, pi/2]`, bend `[-pi/2, 0]`: the arm rises from the
    /// shoulder and curls down toward a table in front of it.
    fn default() -> Self {
        ConvexPostures {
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

impl ConvexPostures {
    /// A validated sampler.
    ///
    /// # Errors
    /// An interval is not finite with `lo <= hi`, or `bend` straddles zero (`lo < 0 < hi`).
    pub fn new(
        yaw: [f64; 2],
        shoulder: [f64; 2],
        bend: [f64; 2],
    ) -> Result<ConvexPostures, KinematicsError> {
        let s = ConvexPostures {
            yaw,
            shoulder,
            bend,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks what [`ConvexPostures::new`] checks.
    ///
    /// # Errors
    /// As [`ConvexPostures::new`].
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

impl HomePostures {
    /// A validated sampler.
    ///
    /// # Errors
    /// `limits` has an entry not finite with `lo <= hi` (`limits[j]`), `home` has not one
    /// angle per limit (`home`) or an angle outside its limits (`home[j]`), or `spread` is not
    /// finite and `> 0`.
    pub fn new(
        home: Vec<f64>,
        spread: f64,
        limits: Vec<[f64; 2]>,
    ) -> Result<HomePostures, KinematicsError> {
        let h = HomePostures {
            home,
            spread,
            limits,
        };
        h.validate()?;
        Ok(h)
    }

    /// Postures around `home` within an arm's joint limits ([`crate::Arm::joint_limits`]).
    ///
    /// # Errors
    /// As [`HomePostures::new`].
    pub fn within(
        limits: &[[f64; 2]],
        home: &[f64],
        spread: f64,
    ) -> Result<HomePostures, KinematicsError> {
        HomePostures::new(home.to_vec(), spread, limits.to_vec())
    }

    /// Checks what [`HomePostures::new`] checks.
    ///
    /// # Errors
    /// As [`HomePostures::new`].
    pub fn validate(&self) -> Result<(), KinematicsError> {
        for (j, &l) in self.limits.iter().enumerate() {
            check_interval(&format!("limits[{j}]"), l)?;
        }
        if self.home.len() != self.limits.len() {
            return Err(KinematicsError::wrong_length(
                "home",
                format!("{} (one per joint limit)", self.limits.len()),
                self.home.len(),
            ));
        }
        for (j, (&h, &[lo, hi])) in self.home.iter().zip(&self.limits).enumerate() {
            if !(lo <= h && h <= hi) {
                return Err(KinematicsError::invalid(
                    format!("home[{j}]"),
                    "within the joint's limits",
                    format!("{h} (limits [{lo}, {hi}])"),
                ));
            }
        }
        if !(self.spread.is_finite() && self.spread > 0.0) {
            return Err(KinematicsError::invalid(
                "spread",
                "finite and > 0",
                self.spread,
            ));
        }
        Ok(())
    }

    /// Fills `theta[j]` uniformly from `[max(lo_j, home_j - spread), min(hi_j, home_j +
    /// spread)]`, one `f64` draw per joint in order. A short slice takes only the first draws;
    /// entries past the home posture's length are left as they are, without a draw.
    pub fn sample_into<R: rand::Rng + ?Sized>(&self, theta: &mut [f64], rng: &mut R) {
        for ((t, &h), &[lo, hi]) in theta.iter_mut().zip(&self.home).zip(&self.limits) {
            *t = uniform([lo.max(h - self.spread), hi.min(h + self.spread)], rng);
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
        let e = ConvexPostures::new([0.0, 0.0], [0.0, 1.0], [-0.1, 0.1]).unwrap_err();
        assert!(e.to_string().starts_with("bend must be"), "{e}");
        let e = ConvexPostures::new([1.0, 0.0], [0.0, 1.0], [-0.1, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("yaw must be"), "{e}");
        let e = ConvexPostures::new([0.0, 0.0], [0.0, f64::NAN], [-0.1, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("shoulder must be"), "{e}");
    }
}

#[cfg(test)]
mod home_tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn home_samples_stay_near_home_and_within_limits() {
        let limits = vec![[-1.0, 1.0], [0.0, 2.0], [-3.0, -0.1]];
        let h = HomePostures::within(&limits, &[0.9, 0.0, -1.0], 0.5).unwrap();
        let s = PostureSampler::from(h);
        assert_eq!(s.joint_count(), Some(3));
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for _ in 0..500 {
            let t = s.sample(3, &mut rng);
            assert!((0.4..=1.0).contains(&t[0]), "{t:?}");
            assert!((0.0..=0.5).contains(&t[1]), "{t:?}");
            assert!((-1.5..=-0.5).contains(&t[2]), "{t:?}");
        }
    }

    #[test]
    fn home_kind_draws_one_f64_per_joint() {
        use rand::RngExt;
        let s = PostureSampler::from(
            HomePostures::new(vec![0.0; 4], 0.3, vec![[-1.0, 1.0]; 4]).unwrap(),
        );
        let mut a = ChaCha8Rng::seed_from_u64(9);
        let mut b = a.clone();
        s.sample(4, &mut a);
        for _ in 0..4 {
            b.random::<f64>();
        }
        assert_eq!(a.random::<u64>(), b.random::<u64>());
    }

    #[test]
    fn home_validation_names_the_field() {
        let e = |home: Vec<f64>, spread: f64, limits: Vec<[f64; 2]>| {
            HomePostures::new(home, spread, limits)
                .unwrap_err()
                .to_string()
        };
        let m = e(vec![0.0, 2.0], 0.1, vec![[-1.0, 1.0]; 2]);
        assert!(m.starts_with("home[1] must be within"), "{m}");
        let m = e(vec![0.0], 0.1, vec![[-1.0, 1.0]; 2]);
        assert!(m.starts_with("home must have 2"), "{m}");
        let m = e(vec![0.0; 2], 0.0, vec![[-1.0, 1.0]; 2]);
        assert!(m.starts_with("spread must be"), "{m}");
        let m = e(vec![0.0; 2], f64::INFINITY, vec![[-1.0, 1.0]; 2]);
        assert!(m.starts_with("spread must be"), "{m}");
        let m = e(vec![0.0; 2], 0.1, vec![[-1.0, 1.0], [1.0, -1.0]]);
        assert!(m.starts_with("limits[1] must be"), "{m}");
        let m = e(vec![f64::NAN; 2], 0.1, vec![[-1.0, 1.0]; 2]);
        assert!(m.starts_with("home[0] must be"), "{m}");
    }
}
