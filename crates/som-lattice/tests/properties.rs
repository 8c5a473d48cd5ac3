//! Property tests over wide inputs: constructors never panic, and reject exactly what they should.

use proptest::prelude::*;
use som_lattice::{Lattice, LatticeError, NeighbourhoodScratch, Schedule};

fn side() -> impl Strategy<Value = usize> {
    prop_oneof![
        0usize..=12,
        Just(0),
        Just(1),
        Just(usize::MAX),
        any::<usize>(),
        1usize..=1 << 20
    ]
}

proptest! {
    #[test]
    fn lattice_new_never_panics(shape in prop::collection::vec(side(), 0..6)) {
        let product = shape.iter().try_fold(1usize, |acc, &s| acc.checked_mul(s));
        match Lattice::new(&shape) {
            Ok(l) => {
                prop_assert!(!shape.is_empty() && shape.iter().all(|&s| s >= 1));
                prop_assert_eq!(Some(l.len()), product);
                prop_assert_eq!(l.shape(), &shape[..]);
                prop_assert_eq!(l.index(&vec![0; shape.len()]), Some(0));
                let last: Vec<usize> = shape.iter().map(|s| s - 1).collect();
                prop_assert_eq!(l.index(&last), Some(l.len() - 1));
                prop_assert_eq!(l.coords(l.len() - 1), last);
            }
            Err(LatticeError::NoAxes) => prop_assert!(shape.is_empty()),
            Err(LatticeError::ZeroSide { axis, .. }) => prop_assert_eq!(shape[axis], 0),
            Err(LatticeError::TooManyNodes { .. }) => {
                prop_assert!(product.is_none() && shape.iter().all(|&s| s >= 1));
            }
            Err(e) => prop_assert!(false, "unexpected error {}", e),
        }
    }

    #[test]
    fn schedule_new_accepts_exactly_finite_positive(
        initial in prop_oneof![any::<f64>(), Just(0.0), Just(-0.0), Just(f64::NAN), Just(f64::INFINITY), 1e-300..1e300],
        final_value in prop_oneof![any::<f64>(), Just(0.0), Just(f64::NEG_INFINITY), 1e-300..1e300],
    ) {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        match Schedule::new(initial, final_value) {
            Ok(s) => {
                prop_assert!(ok(initial) && ok(final_value));
                prop_assert_eq!(s.at(0.0, 1.0), initial);
                prop_assert_eq!(s.at(1.0, 1.0), final_value);
                let mid = s.at(0.37, 1.0);
                prop_assert!(mid >= initial.min(final_value) && mid <= initial.max(final_value));
            }
            Err(LatticeError::InvalidSchedule { field, value }) => {
                let bad = if field == "initial" { initial } else { final_value };
                prop_assert!(!ok(bad));
                prop_assert!(value.to_bits() == bad.to_bits());
            }
            Err(e) => prop_assert!(false, "unexpected error {}", e),
        }
    }

    #[test]
    fn neighbourhood_is_bounded_and_one_at_winner(
        shape in prop::collection::vec(1usize..=9, 1..4),
        pick in any::<prop::sample::Index>(),
        sigma in 1e-3f64..1e3,
    ) {
        let l = Lattice::new(&shape).unwrap();
        let s = pick.index(l.len());
        let mut scratch = NeighbourhoodScratch::new(&l);
        let mut h = vec![f64::NAN; l.len()];
        l.neighbourhood_into(s, sigma, &mut scratch, &mut h);
        prop_assert_eq!(h[s], 1.0);
        for (r, &x) in h.iter().enumerate() {
            prop_assert!((0.0..=1.0).contains(&x));
            // Closer nodes never have a smaller h.
            for n in l.neighbours(r) {
                if l.distance_sq(n, s) < l.distance_sq(r, s) {
                    prop_assert!(h[n] >= x);
                }
            }
        }
    }
}
