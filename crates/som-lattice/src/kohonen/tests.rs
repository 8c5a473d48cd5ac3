use super::*;

/// An ordered map, as training leaves one (neighbours close), moved Kohonen-like toward the
/// queries: the pruned search is the full one on every query, across many widenings and
/// re-tightenings of the boxes, with and without super-blocks, with exact ties (a weight
/// copied to another block, queries exactly on a weight) and with more super-blocks than one
/// chunk.
#[test]
fn winner_index_prunes_to_the_same_winner_on_an_ordered_map() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for shape in [[7usize, 12, 4], [3, 5, 2], [9, 16, 5], [16, 24, 12]] {
        let n = shape.iter().product::<usize>();
        let mut w: Vec<[f64; 4]> = (0..n)
            .map(|r| {
                let (i0, i1, i2) = (
                    r / (shape[1] * shape[2]),
                    r / shape[2] % shape[1],
                    r % shape[2],
                );
                let c = [i0 as f64 * 0.1, i1 as f64 * 0.07, i2 as f64 * 0.13];
                let e = 1e-3 * rng.random_range(-1.0..1.0);
                [c[0] + e, c[1] - e, c[2], c[0] + c[1] - c[2] + e]
            })
            .collect();
        let mut index = WinnerIndex::new(&w);
        for round in 0..3000 {
            let u: [f64; 4] = match round % 5 {
                // Exactly on a weight.
                0 => w[rng.random_range(0..n)],
                _ => std::array::from_fn(|k| rng.random_range(-0.1..1.2) * [1.0, 1.0, 0.5, 1.0][k]),
            };
            let s = winner(&w, &u);
            assert_eq!(index.winner(&u), s, "{shape:?}, round {round}");
            if round % 7 == 3 {
                // A tie: a copy of the winner in another block, above or below it.
                let r = (s + rng.random_range(9..n)) % n;
                w[r] = w[s];
                index.set(r, &w[r]);
                assert_eq!(index.winner(&u), winner(&w, &u), "tie, round {round}");
                assert_eq!(index.winner(&u), s.min(r), "tie, round {round}");
            }
            // The Kohonen step on a run of nodes around the winner, the index kept in step
            // node by node or (every other round) by refilling the blocks that hold them.
            let eps = rng.random_range(0.0..0.5);
            let first = s.saturating_sub(6);
            let by_blocks = round % 2 == 1;
            for (r, wr) in w.iter_mut().enumerate().take(s + 6).skip(first) {
                for (x, &uk) in wr.iter_mut().zip(&u) {
                    *x += eps * (uk - *x);
                }
                if !by_blocks {
                    index.set(r, wr);
                }
            }
            if by_blocks {
                let b = WinnerIndex::<4>::BLOCK;
                index.refill_blocks(&w, first / b..(s + 6).min(n).div_ceil(b));
            }
        }
    }
}

#[test]
fn winner_index_on_a_non_finite_input_is_winner() {
    let w: Vec<[f64; 2]> = (0..20).map(|r| [r as f64, -(r as f64)]).collect();
    let index = WinnerIndex::new(&w);
    for u in [
        [f64::NAN, 0.0],
        [f64::INFINITY, 3.0],
        [f64::NEG_INFINITY, f64::INFINITY],
        [1e308, -1e308],
    ] {
        assert_eq!(index.winner(&u), winner(&w, &u), "{u:?}");
    }
}

#[test]
fn winner_index_is_winner() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for len in [1usize, 2, 7, 8, 9, 17, 336] {
        for round in 0..200 {
            // Few distinct values: many exact ties; sometimes a NaN or an infinity.
            let x = |rng: &mut rand_chacha::ChaCha8Rng| match rng.random_range(0..40) {
                0 if round % 5 == 0 => f64::NAN,
                1 if round % 7 == 0 => f64::INFINITY,
                _ => rng.random_range(0..5) as f64 * 0.25,
            };
            let mut w: Vec<[f64; 4]> = (0..len)
                .map(|_| [x(&mut rng), x(&mut rng), x(&mut rng), x(&mut rng)])
                .collect();
            let mut index = WinnerIndex::new(&w);
            for _ in 0..5 {
                let r = rng.random_range(0..len);
                w[r] = [x(&mut rng), 0.5, x(&mut rng), 0.25];
                index.set(r, &w[r]);
                let u = [x(&mut rng), x(&mut rng), 0.5, x(&mut rng)];
                assert_eq!(
                    index.winner(&u),
                    winner(&w, &u),
                    "{len} nodes, {w:?}, {u:?}"
                );
            }
            // Padding lanes of a refilled index never win.
            let mut refilled = WinnerIndex::new(&w[..len.div_ceil(2)]);
            refilled.refill(&w);
            let u = [0.5, 0.25, 0.5, 0.75];
            assert_eq!(refilled.winner(&u), winner(&w, &u), "refilled: {len} nodes");
            // And shrunk: the lanes past the new end are padding again.
            let half = &w[..len.div_ceil(3)];
            refilled.refill(half);
            assert_eq!(refilled.winner(&u), winner(half, &u), "shrunk: {len} nodes");
        }
    }
}
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_weights<const D: usize>(n: usize, seed: u64) -> Vec<[f64; D]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| std::array::from_fn(|_| rng.random::<f64>()))
        .collect()
}

#[test]
fn winner_matches_brute_force() {
    let w = random_weights::<4>(336, 1);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..200 {
        let u: [f64; 4] = std::array::from_fn(|_| rng.random::<f64>());
        let s = winner(&w, &u);
        let ds: Vec<f64> = w.iter().map(|w| dist_sq(w, &u)).collect();
        assert!(ds.iter().all(|&d| d >= ds[s]));
    }
    // Exactly on a weight.
    assert_eq!(winner(&w, &w[123]), 123);
}

/// The plain definition: first index of the smallest distance, NaN never smaller.
fn winner_reference<const D: usize>(w: &[[f64; D]], u: &[f64; D]) -> usize {
    let mut best = 0;
    let mut best_d = f64::INFINITY;
    for (r, w) in w.iter().enumerate() {
        let d = dist_sq(w, u);
        if d < best_d {
            (best, best_d) = (r, d);
        }
    }
    best
}

#[test]
fn winner_equals_reference_for_every_length_with_ties_and_nan() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for n in 1..=13 {
        for _ in 0..300 {
            // Few distinct values so that ties are common; some NaN and inf.
            let w: Vec<[f64; 2]> = (0..n)
                .map(|_| {
                    std::array::from_fn(|_| match rng.random_range(0..12) {
                        0 => f64::NAN,
                        1 => f64::INFINITY,
                        k => (k % 4) as f64,
                    })
                })
                .collect();
            let u = [rng.random_range(0..4) as f64, rng.random_range(0..4) as f64];
            assert_eq!(winner(&w, &u), winner_reference(&w, &u), "{w:?} {u:?}");
        }
    }
}

#[test]
fn winner_ties_to_lowest_and_skips_nan() {
    let w = [[1.0], [0.0], [2.0], [0.0]];
    assert_eq!(winner(&w, &[0.0]), 1);
    assert_eq!(winner(&w, &[1.5]), 0); // 1.0 and 2.0 are equally far
    let w = [[f64::NAN], [5.0], [3.0]];
    assert_eq!(winner(&w, &[0.0]), 2);
    assert_eq!(winner(&w, &[f64::NAN]), 0);
}

#[test]
#[should_panic(expected = "must not be empty")]
fn winner_panics_on_empty() {
    winner::<2>(&[], &[0.0, 0.0]);
}

#[test]
fn best_two_distinct_and_ordered() {
    let w = [[0.0], [10.0], [1.0], [3.0]];
    assert_eq!(best_two(&w, &[0.2]), (0, 2));
    assert_eq!(best_two(&w, &[2.9]), (3, 2));
    assert_eq!(best_two(&w, &[50.0]), (1, 3));
    let tie = [[1.0], [1.0]];
    assert_eq!(best_two(&tie, &[0.0]), (0, 1));
    let w = random_weights::<3>(64, 5);
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for _ in 0..100 {
        let u: [f64; 3] = std::array::from_fn(|_| rng.random::<f64>());
        let (a, b) = best_two(&w, &u);
        assert_eq!(a, winner(&w, &u));
        assert_ne!(a, b);
        let mut rest = w.clone();
        rest[a] = [f64::INFINITY; 3];
        assert_eq!(b, winner(&rest, &u));
    }
}

#[test]
fn zero_h_changes_nothing() {
    let w0 = random_weights::<4>(50, 3);
    let mut w = w0.clone();
    kohonen_step(&mut w, &[9.0, -9.0, 0.5, 1e6], 0.7, &[0.0; 50]);
    assert_eq!(w, w0);
    kohonen_step_truncated(&mut w, &[9.0, -9.0, 0.5, 1e6], 0.7, &[0.0; 50], 0.0);
    assert_eq!(w, w0);
}

#[test]
fn eps_one_h_one_lands_on_u() {
    let mut w = random_weights::<4>(336, 4);
    let u = [0.1, 1e-20, -3.7, 0.3];
    let mut h = vec![0.0; 336];
    h[17] = 1.0;
    let before = w.clone();
    kohonen_step(&mut w, &u, 1.0, &h);
    assert_eq!(w[17], u);
    for r in (0..336).filter(|&r| r != 17) {
        assert_eq!(w[r], before[r]);
    }
}

#[test]
fn step_moves_towards_u_by_eps_h() {
    let mut w = vec![[0.0, 0.0], [1.0, 2.0]];
    kohonen_step(&mut w, &[2.0, 2.0], 0.5, &[1.0, 0.5]);
    assert_eq!(w, vec![[1.0, 1.0], [1.25, 2.0]]);
}

#[test]
fn truncated_cutoff_zero_equals_exact_and_cutoff_skips() {
    let lattice = Lattice::new(&[7, 12, 4]).unwrap();
    let mut scratch = NeighbourhoodScratch::new(&lattice);
    let mut h = vec![0.0; lattice.len()];
    lattice.neighbourhood_into(100, 1.7, &mut scratch, &mut h);
    let u = [0.3, 0.6, 0.1, 0.9];
    let mut exact = random_weights::<4>(336, 8);
    let mut trunc = exact.clone();
    let start = exact.clone();
    kohonen_step(&mut exact, &u, 0.37, &h);
    kohonen_step_truncated(&mut trunc, &u, 0.37, &h, 0.0);
    assert_eq!(exact, trunc);
    let mut cut = start.clone();
    kohonen_step_truncated(&mut cut, &u, 0.37, &h, 0.1);
    for r in 0..336 {
        if h[r] < 0.1 {
            assert_eq!(cut[r], start[r]);
        } else {
            assert_eq!(cut[r], exact[r]);
        }
    }
    assert!(h.iter().any(|&x| x < 0.1) && h.iter().any(|&x| x >= 0.1));
}

#[test]
#[should_panic(expected = "h.len() must equal weights.len()")]
fn step_length_mismatch_panics() {
    kohonen_step(&mut [[0.0; 2]; 3], &[0.0; 2], 0.1, &[1.0; 2]);
}

#[test]
fn som_new_validates() {
    let l = Lattice::new(&[2, 2]).unwrap();
    assert_eq!(
        Som::<1>::new(l.clone(), vec![[0.0]; 3]).unwrap_err(),
        LatticeError::WeightCount {
            expected: 4,
            got: 3
        }
    );
    let e = Som::new(
        l.clone(),
        vec![[0.0, 1.0], [0.0, f64::NAN], [0.0; 2], [0.0; 2]],
    )
    .unwrap_err();
    assert!(matches!(
        e,
        LatticeError::NonFiniteWeight {
            index: 1,
            component: 1,
            ..
        }
    ));
    assert_eq!(e.to_string(), "weights[1][1] must be finite, got NaN");
    assert!(Som::new(l, vec![[0.0; 2]; 4]).is_ok());
}

#[test]
fn som_step_equals_free_functions() {
    let l = Lattice::new(&[5, 6]).unwrap();
    let w0 = random_weights::<2>(30, 9);
    let mut som = Som::new(l.clone(), w0.clone()).unwrap();
    let u = [0.5, 0.5];
    let s = som.step(&u, 0.3, 1.2);
    let mut w = w0;
    assert_eq!(s, winner(&w, &u));
    let h = l.neighbourhood_direct(s, 1.2);
    kohonen_step(&mut w, &u, 0.3, &h);
    for (a, b) in som.weights.iter().zip(&w) {
        for k in 0..2 {
            assert!((a[k] - b[k]).abs() < 1e-15);
        }
    }
    assert_eq!(som.last_neighbourhood()[s], 1.0);
    // Replacing the public lattice (same node count, other shape) rebuilds the scratch.
    som.lattice = Lattice::new(&[6, 5]).unwrap();
    let s = som.step(&u, 0.3, 1.2);
    let direct = som.lattice.neighbourhood_direct(s, 1.2);
    for (a, b) in som.last_neighbourhood().iter().zip(&direct) {
        assert!((a - b).abs() <= 1e-12 * b);
    }
}
