//! Exponential parameter schedules `x(t) = x_i (x_f / x_i)^(t / t_max)` for `eps` and `sigma`.

use serde::{Deserialize, Serialize};

use crate::LatticeError;

/// An exponential decay (or growth) from `initial` at `t = 0` to `final` at `t = t_max`, constant
/// after; the schedule of Ritter, Martinetz & Schulten for the learning rate `eps` and the
/// neighbourhood width `sigma`.
///
/// Serialised as `{ initial = .., final = .. }`. Deserialising rejects unknown fields and
/// validates like [`Schedule::new`]; values built by hand can be checked with [`Schedule::validate`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ScheduleRepr")]
pub struct Schedule {
    /// `x_i`, the value at `t = 0`.
    pub initial: f64,
    /// `x_f`, the value at `t = t_max` and after (serde name `final`).
    pub r#final: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScheduleRepr {
    initial: f64,
    r#final: f64,
}

impl TryFrom<ScheduleRepr> for Schedule {
    type Error = LatticeError;
    fn try_from(repr: ScheduleRepr) -> Result<Self, Self::Error> {
        Schedule::new(repr.initial, repr.r#final)
    }
}

fn check(field: &'static str, value: f64) -> Result<(), LatticeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(LatticeError::InvalidSchedule { field, value })
    }
}

impl Schedule {
    /// A schedule from `initial` to `final_value`.
    ///
    /// # Errors
    /// [`LatticeError::InvalidSchedule`] if either is NaN, infinite or `<= 0`
    /// (the exponential form needs a positive ratio).
    pub fn new(initial: f64, final_value: f64) -> Result<Schedule, LatticeError> {
        let s = Schedule {
            initial,
            r#final: final_value,
        };
        s.validate()?;
        Ok(s)
    }

    /// A schedule that stays at `value`.
    ///
    /// # Errors
    /// As [`Schedule::new`].
    pub fn constant(value: f64) -> Result<Schedule, LatticeError> {
        Schedule::new(value, value)
    }

    /// `x_f`, the same as the field `r#final`.
    pub fn final_value(&self) -> f64 {
        self.r#final
    }

    /// Checks that both end points are finite and `> 0` (for values built or edited by hand).
    ///
    /// # Errors
    /// [`LatticeError::InvalidSchedule`] naming the first bad end point.
    pub fn validate(&self) -> Result<(), LatticeError> {
        check("initial", self.initial)?;
        check("final", self.r#final)
    }

    /// `x(t) = x_i (x_f / x_i)^(t / t_max)`, with `t` clamped to `[0, t_max]`.
    ///
    /// Exactly `initial` for `t <= 0` and exactly `final` for `t >= t_max`; in between the value
    /// is kept within `[min, max]` of the end points, so rounding cannot overshoot them.
    /// `t_max = +inf` means the schedule never leaves `initial`.
    ///
    /// # Panics
    /// If `t` is NaN or `t_max` is not `> 0` (NaN included): both would give a meaningless value.
    #[inline]
    pub fn at(&self, t: f64, t_max: f64) -> f64 {
        assert!(!t.is_nan(), "schedule time t must not be NaN");
        assert!(t_max > 0.0, "schedule t_max must be > 0, got {t_max}");
        if t <= 0.0 {
            return self.initial;
        }
        if t >= t_max {
            return self.r#final;
        }
        let (lo, hi) = if self.initial <= self.r#final {
            (self.initial, self.r#final)
        } else {
            (self.r#final, self.initial)
        };
        let tau = t / t_max;
        let ratio = self.r#final / self.initial;
        let x = if ratio.is_normal() {
            self.initial * ratio.powf(tau)
        } else {
            // The ratio of extreme end points (e.g. 1e-300 and 1e300) overflows or underflows:
            // interpolate the logarithms instead (both are finite for positive finite values).
            let (li, lf) = (self.initial.ln(), self.r#final.ln());
            (li + tau * (lf - li)).exp()
        };
        x.clamp(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_points_exact() {
        for (i, f) in [
            (1.0, 0.05),
            (3.0, 0.1),
            (0.9, 0.9),
            (2.5, 0.01),
            (0.1, 7.0),
            (0.3, 0.007),
        ] {
            let s = Schedule::new(i, f).unwrap();
            for t_max in [1.0, 3.0, 10_000.0, 12_345.678] {
                assert_eq!(s.at(0.0, t_max), i);
                assert_eq!(s.at(t_max, t_max), f);
            }
        }
    }

    #[test]
    fn clamped_outside() {
        let s = Schedule::new(1.0, 0.05).unwrap();
        assert_eq!(s.at(-5.0, 100.0), 1.0);
        assert_eq!(s.at(f64::NEG_INFINITY, 100.0), 1.0);
        assert_eq!(s.at(100.5, 100.0), 0.05);
        assert_eq!(s.at(f64::INFINITY, 100.0), 0.05);
        assert_eq!(s.at(1e9, f64::INFINITY), 1.0);
    }

    #[test]
    fn monotone_in_between_and_geometric() {
        let t_max = 10_000.0;
        for (i, f) in [(1.0, 0.05), (3.0, 0.1), (0.01, 2.0)] {
            let s = Schedule::new(i, f).unwrap();
            let mut prev = s.at(0.0, t_max);
            for k in 1..=10_000 {
                let x = s.at(k as f64, t_max);
                if f < i {
                    assert!(x <= prev, "not decreasing at {k}: {x} > {prev}");
                } else {
                    assert!(x >= prev, "not increasing at {k}: {x} < {prev}");
                }
                prev = x;
            }
            // Halfway is the geometric mean.
            let mid = s.at(t_max / 2.0, t_max);
            assert!((mid - (i * f).sqrt()).abs() <= 1e-14 * mid, "{mid}");
        }
    }

    #[test]
    fn extreme_end_points_stay_geometric() {
        for (i, f) in [
            (1e-300, 1e300),
            (1e300, 1e-300),
            (5e-324, 1.0),
            (f64::MAX, f64::MIN_POSITIVE),
        ] {
            let s = Schedule::new(i, f).unwrap();
            let mid = s.at(0.5, 1.0);
            let expected = ((i.ln() + f.ln()) / 2.0).exp();
            assert!(
                (mid - expected).abs() <= 1e-12 * expected,
                "{i} -> {f}: {mid} vs {expected}"
            );
            assert_eq!(s.at(1.0, 1.0), f);
        }
    }

    #[test]
    fn constant_when_equal() {
        let s = Schedule::constant(0.9).unwrap();
        for k in 0..=100 {
            assert_eq!(s.at(k as f64 * 13.0, 1000.0), 0.9);
        }
        assert_eq!(s, Schedule::new(0.9, 0.9).unwrap());
    }

    #[test]
    fn rejects_bad_end_points() {
        let e = Schedule::new(1.0, 0.0).unwrap_err();
        assert_eq!(
            e,
            LatticeError::InvalidSchedule {
                field: "final",
                value: 0.0
            }
        );
        assert_eq!(
            e.to_string(),
            "schedule final must be finite and > 0, got 0"
        );
        assert!(matches!(
            Schedule::new(f64::NAN, 1.0),
            Err(LatticeError::InvalidSchedule {
                field: "initial",
                ..
            })
        ));
        assert!(Schedule::constant(-1.0).is_err());
        let hand = Schedule {
            initial: 1.0,
            r#final: f64::INFINITY,
        };
        assert!(hand.validate().is_err());
    }

    #[test]
    #[should_panic(expected = "t_max must be > 0")]
    fn at_rejects_zero_t_max() {
        Schedule::constant(1.0).unwrap().at(0.0, 0.0);
    }

    fn from_map(entries: Vec<(&'static str, f64)>) -> Result<Schedule, String> {
        use serde::de::value::{Error, MapDeserializer};
        Schedule::deserialize(MapDeserializer::<_, Error>::new(entries.into_iter()))
            .map_err(|e| e.to_string())
    }

    #[test]
    fn deserialise_uses_final_and_validates() {
        assert_eq!(
            from_map(vec![("initial", 1.0), ("final", 0.05)]),
            Ok(Schedule {
                initial: 1.0,
                r#final: 0.05
            })
        );
        let e = from_map(vec![("initial", 1.0), ("final", -0.05)]).unwrap_err();
        assert!(e.contains("schedule final must be finite and > 0"), "{e}");
        let e = from_map(vec![("initial", 1.0), ("final", 0.05), ("extra", 1.0)]).unwrap_err();
        assert!(e.contains("unknown field"), "{e}");
        let e = from_map(vec![("initial", 1.0), ("final_value", 0.05)]).unwrap_err();
        assert!(e.contains("unknown field"), "{e}");
    }
}
