use super::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn paper() -> Lattice {
    Lattice::new(&[7, 12, 4]).unwrap()
}

#[test]
fn new_computes_len_and_strides() {
    let l = paper();
    assert_eq!(l.len(), 336);
    assert_eq!(l.dims(), 3);
    assert_eq!(l.shape(), &[7, 12, 4]);
    assert_eq!(l.strides(), &[48, 4, 1]);
    assert!(!l.is_empty());
}

#[test]
fn new_rejects_bad_shapes_with_messages() {
    assert_eq!(Lattice::new(&[]), Err(LatticeError::NoAxes));
    let e = Lattice::new(&[7, 0, 4]).unwrap_err();
    assert_eq!(
        e,
        LatticeError::ZeroSide {
            axis: 1,
            shape: vec![7, 0, 4]
        }
    );
    assert!(
        e.to_string()
            .starts_with("lattice side 1 must be >= 1, got 0"),
        "{e}"
    );
    let e = Lattice::new(&[usize::MAX, 2]).unwrap_err();
    assert!(matches!(e, LatticeError::TooManyNodes { .. }));
}

#[test]
fn index_coords_round_trip() {
    for shape in [&[7usize, 12, 4][..], &[20], &[8, 8], &[1, 5, 1, 3]] {
        let l = Lattice::new(shape).unwrap();
        let mut buf = vec![0; l.dims()];
        let mut previous: Option<Vec<usize>> = None;
        for i in 0..l.len() {
            let c = l.coords(i);
            l.coords_into(i, &mut buf);
            assert_eq!(c, buf);
            assert!(c.iter().zip(shape).all(|(&c, &s)| c < s));
            assert_eq!(l.index(&c), Some(i));
            // Row-major order is lexicographic order of the coordinates.
            if let Some(p) = previous {
                assert!(p < c, "{p:?} !< {c:?}");
            }
            previous = Some(c);
        }
    }
    // Row-major: the last axis varies fastest.
    let l = paper();
    assert_eq!(l.coords(1), vec![0, 0, 1]);
    assert_eq!(l.coords(4), vec![0, 1, 0]);
    assert_eq!(l.coords(48), vec![1, 0, 0]);
    assert_eq!(l.coords(335), vec![6, 11, 3]);
}

#[test]
fn index_rejects_outside_and_wrong_length() {
    let l = paper();
    assert_eq!(l.index(&[7, 0, 0]), None);
    assert_eq!(l.index(&[0, 12, 0]), None);
    assert_eq!(l.index(&[0, 0, 4]), None);
    assert_eq!(l.index(&[0, 0]), None);
    assert_eq!(l.index(&[0, 0, 0, 0]), None);
}

#[test]
#[should_panic(expected = "out of range")]
fn coords_panics_out_of_range() {
    paper().coords(336);
}

#[test]
fn distance_sq_hand_examples() {
    let l = paper();
    let at = |c: &[usize]| l.index(c).unwrap();
    assert_eq!(l.distance_sq(at(&[0, 0, 0]), at(&[0, 0, 0])), 0.0);
    assert_eq!(l.distance_sq(at(&[0, 0, 0]), at(&[0, 0, 1])), 1.0);
    assert_eq!(l.distance_sq(at(&[1, 2, 3]), at(&[4, 6, 3])), 25.0);
    assert_eq!(
        l.distance_sq(at(&[6, 11, 3]), at(&[0, 0, 0])),
        36.0 + 121.0 + 9.0
    );
    assert_eq!(l.distance_sq(at(&[2, 5, 1]), at(&[3, 4, 0])), 3.0);
    // Symmetric.
    assert_eq!(l.distance_sq(at(&[3, 4, 0]), at(&[2, 5, 1])), 3.0);
    let line = Lattice::new(&[20]).unwrap();
    assert_eq!(line.distance_sq(3, 17), 196.0);
}

#[test]
fn neighbour_counts_corner_edge_face_interior() {
    let l = paper();
    let count = |c: &[usize]| l.neighbours(l.index(c).unwrap()).count();
    assert_eq!(count(&[0, 0, 0]), 3); // corner
    assert_eq!(count(&[6, 11, 3]), 3); // opposite corner
    assert_eq!(count(&[3, 0, 0]), 4); // edge
    assert_eq!(count(&[3, 5, 0]), 5); // face
    assert_eq!(count(&[3, 5, 2]), 6); // interior
    let line = Lattice::new(&[20]).unwrap();
    assert_eq!(line.neighbours(0).collect::<Vec<_>>(), vec![1]);
    assert_eq!(line.neighbours(19).collect::<Vec<_>>(), vec![18]);
    assert_eq!(line.neighbours(7).collect::<Vec<_>>(), vec![6, 8]);
    let single = Lattice::new(&[1]).unwrap();
    assert_eq!(single.neighbours(0).count(), 0);
    // Every neighbour is at lattice distance 1.
    for i in 0..l.len() {
        for j in l.neighbours(i) {
            assert_eq!(l.distance_sq(i, j), 1.0);
        }
    }
}

#[test]
fn neighbour_pairs_each_once() {
    let l = paper();
    let pairs: Vec<_> = l.neighbour_pairs().collect();
    // (n_a - 1) * prod of the other sides, summed over axes.
    assert_eq!(pairs.len(), 6 * 12 * 4 + 7 * 11 * 4 + 7 * 12 * 3);
    let mut sorted = pairs.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), pairs.len());
    for &(a, b) in &pairs {
        assert!(a < b);
        assert_eq!(l.distance_sq(a, b), 1.0);
    }
    // Twice the pair count is the total neighbour count.
    let total: usize = (0..l.len()).map(|i| l.neighbours(i).count()).sum();
    assert_eq!(total, 2 * pairs.len());
}

fn assert_close(a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    for (r, (&x, &y)) in a.iter().zip(b).enumerate() {
        // Relative 1e-12; below the normal range relative accuracy is impossible.
        let tol = 1e-12 * x.abs().max(y.abs()) + f64::MIN_POSITIVE;
        assert!(
            (x - y).abs() <= tol,
            "node {r}: factorised {x} vs direct {y}"
        );
    }
}

#[test]
fn factorised_equals_direct() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for shape in [&[7usize, 12, 4][..], &[20], &[8, 8], &[3, 1, 5, 2]] {
        let l = Lattice::new(shape).unwrap();
        let mut scratch = NeighbourhoodScratch::new(&l);
        let mut out = vec![f64::NAN; l.len()];
        let sigmas = [
            0.01,
            0.1,
            0.5,
            1.0,
            2.5,
            3.0,
            10.0,
            100.0,
            1e-200,
            f64::INFINITY,
        ];
        for _ in 0..20 {
            let s = rng.random_range(0..l.len());
            for sigma in sigmas.into_iter().chain([rng.random_range(0.05..20.0)]) {
                l.neighbourhood_into(s, sigma, &mut scratch, &mut out);
                assert_eq!(out[s], 1.0, "h at the winner must be exactly 1");
                assert_close(&out, &l.neighbourhood_direct(s, sigma));
            }
        }
    }
}

/// The implementation before the shared exp table and the soft products: per-axis tables
/// with mirrored offsets, hardware products. The current one must match it to the bit.
fn neighbourhood_reference(l: &Lattice, winner: usize, sigma: f64) -> Vec<f64> {
    let inv = 1.0 / (2.0 * sigma * sigma);
    let axis_gauss = |d: usize| {
        let d = d as f64;
        (-(d * d) * inv).exp()
    };
    let tables: Vec<Vec<f64>> = (0..l.dims())
        .map(|axis| {
            let s = l.coord(winner, axis);
            (0..l.shape[axis])
                .map(|c| {
                    if c == s {
                        1.0
                    } else {
                        axis_gauss(c.abs_diff(s))
                    }
                })
                .collect()
        })
        .collect();
    (0..l.len())
        .map(|r| {
            let mut h = tables[l.dims() - 1][l.coord(r, l.dims() - 1)];
            for axis in (0..l.dims() - 1).rev() {
                h *= tables[axis][l.coord(r, axis)];
            }
            h
        })
        .collect()
}

#[test]
fn neighbourhood_is_bit_identical_to_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for shape in [
        &[7usize, 12, 4][..],
        &[14, 24, 8],
        &[20],
        &[8, 8],
        &[3, 1, 5, 2],
    ] {
        let l = Lattice::new(shape).unwrap();
        let mut scratch = NeighbourhoodScratch::new(&l);
        let mut out = vec![f64::NAN; l.len()];
        let mut subnormal = 0;
        for _ in 0..30 {
            let s = rng.random_range(0..l.len());
            // 0.15 .. 0.4 put the far tail into the subnormal range.
            for sigma in [
                0.01,
                0.15,
                0.2,
                0.25,
                0.3,
                0.4,
                1.0,
                2.5,
                1e-200,
                f64::INFINITY,
            ]
            .into_iter()
            .chain([rng.random_range(0.1..0.5), rng.random_range(0.05..20.0)])
            {
                l.neighbourhood_into(s, sigma, &mut scratch, &mut out);
                let want = neighbourhood_reference(&l, s, sigma);
                for (r, (x, y)) in out.iter().zip(&want).enumerate() {
                    assert_eq!(
                        x.to_bits(),
                        y.to_bits(),
                        "{shape:?} s {s} sigma {sigma} node {r}"
                    );
                }
                subnormal += out.iter().filter(|x| x.is_subnormal()).count();
            }
        }
        if l.len() > 100 {
            assert!(
                subnormal > 0,
                "{shape:?}: the subnormal path was not exercised"
            );
        }
    }
}

#[test]
fn soft_product_equals_the_hardware() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let edge = [
        0.0,
        f64::MIN_POSITIVE,
        f64::from_bits(1),
        f64::from_bits((1 << 52) - 1),
        1.0,
        0.5,
        f64::EPSILON,
    ];
    let mut checked = 0;
    for _ in 0..200_000 {
        // Random exponents over the whole range below 1 and random significands.
        let mut x = || {
            if rng.random_range(0..10) == 0 {
                edge[rng.random_range(0..edge.len())]
            } else {
                let field: u64 = rng.random_range(0..1024);
                f64::from_bits((field << 52) | (rng.random::<u64>() >> 12))
            }
        };
        let (a, b) = (x(), x());
        assert_eq!(mul_soft(a, b).to_bits(), (a * b).to_bits(), "{a:e} * {b:e}");
        assert_eq!(
            mul_nonneg(a, b).to_bits(),
            (a * b).to_bits(),
            "{a:e} * {b:e}"
        );
        checked += usize::from((a * b).is_subnormal());
    }
    assert!(checked > 1000, "only {checked} subnormal products");
    // Ties at the subnormal grid: 3 * 2^-1075 rounds to 2 * 2^-1074 (even), 2^-1075 to 0.
    let (a, b) = (f64::from_bits(3), 0.5);
    assert_eq!(mul_soft(a, b).to_bits(), (a * b).to_bits());
    assert_eq!(mul_soft(a, b).to_bits(), 2);
    assert_eq!(mul_soft(f64::from_bits(1), 0.5).to_bits(), 0);
    assert_eq!(mul_soft(1.5, 1.5), 2.25);
    assert_eq!(mul_soft(f64::MAX, 2.0), f64::INFINITY);
}

#[test]
fn neighbourhood_hand_values() {
    let l = Lattice::new(&[3, 3]).unwrap();
    let mut scratch = NeighbourhoodScratch::new(&l);
    let mut out = vec![0.0; 9];
    l.neighbourhood_into(0, 1.0, &mut scratch, &mut out);
    let e = |d2: f64| (-d2 / 2.0).exp();
    let expected = [
        1.0,
        e(1.0),
        e(4.0),
        e(1.0),
        e(2.0),
        e(5.0),
        e(4.0),
        e(5.0),
        e(8.0),
    ];
    assert_close(&out, &expected);
    // Tiny sigma: only the winner.
    l.neighbourhood_into(4, 0.01, &mut scratch, &mut out);
    assert_eq!(out, [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
}

#[test]
#[should_panic(expected = "sigma must be > 0")]
fn neighbourhood_rejects_zero_sigma() {
    let l = paper();
    let mut scratch = NeighbourhoodScratch::new(&l);
    l.neighbourhood_into(0, 0.0, &mut scratch, &mut [0.0; 336]);
}

#[test]
#[should_panic(expected = "scratch was made for shape")]
fn neighbourhood_rejects_foreign_scratch() {
    let l = paper();
    let mut scratch = NeighbourhoodScratch::new(&Lattice::new(&[4, 12, 7]).unwrap());
    l.neighbourhood_into(0, 1.0, &mut scratch, &mut [0.0; 336]);
}

#[test]
fn gaussian_values() {
    assert_eq!(gaussian(0.0, 1e-300), 1.0);
    assert_eq!(gaussian(0.0, 3.0), 1.0);
    assert_eq!(gaussian(2.0, 1.0), (-1.0f64).exp());
    assert_eq!(gaussian(1.0, 1e-300), 0.0);
    assert_eq!(gaussian(1e6, f64::INFINITY), 1.0);
}

#[test]
#[should_panic(expected = "sigma must be > 0")]
fn gaussian_rejects_nan_sigma() {
    gaussian(1.0, f64::NAN);
}

fn from_map(entries: Vec<(&'static str, Vec<usize>)>) -> Result<Lattice, String> {
    use serde::de::value::{Error, MapDeserializer};
    Lattice::deserialize(MapDeserializer::<_, Error>::new(entries.into_iter()))
        .map_err(|e| e.to_string())
}

#[test]
fn deserialise_validates() {
    assert_eq!(from_map(vec![("shape", vec![7, 12, 4])]), Ok(paper()));
    let e = from_map(vec![("shape", vec![7, 0, 4])]).unwrap_err();
    assert!(e.contains("lattice side 1 must be >= 1"), "{e}");
    let e = from_map(vec![("shape", vec![7]), ("strides", vec![1])]).unwrap_err();
    assert!(e.contains("unknown field"), "{e}");
}
