//! Self-organisation end to end: maps trained with decaying `eps` and `sigma` become ordered.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use som_lattice::order::{is_monotone_1d, mean_neighbour_distance, topographic_error};
use som_lattice::{Lattice, Schedule, Som};

fn random_points<const D: usize>(rng: &mut ChaCha8Rng, n: usize) -> Vec<[f64; D]> {
    (0..n)
        .map(|_| std::array::from_fn(|_| rng.random::<f64>()))
        .collect()
}

/// Trains `som` on uniform samples from the unit cube for `t_max` steps.
fn train<const D: usize>(
    som: &mut Som<D>,
    rng: &mut ChaCha8Rng,
    eps: Schedule,
    sigma: Schedule,
    t_max: usize,
) {
    for t in 0..t_max {
        let u: [f64; D] = std::array::from_fn(|_| rng.random::<f64>());
        let t = t as f64;
        som.step(&u, eps.at(t, t_max as f64), sigma.at(t, t_max as f64));
    }
}

#[test]
fn chain_of_20_orders_itself_on_the_unit_interval() {
    let eps = Schedule::new(0.5, 0.01).unwrap();
    let sigma = Schedule::new(6.0, 0.5).unwrap();
    for seed in 0..6 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let lattice = Lattice::new(&[20]).unwrap();
        let weights: Vec<[f64; 1]> = random_points(&mut rng, 20);
        // The random start is not ordered (else the test would prove nothing).
        assert!(
            !is_monotone_1d(&weights),
            "seed {seed}: start already ordered"
        );
        let mut som = Som::new(lattice, weights).unwrap();
        train(&mut som, &mut rng, eps, sigma, 3000);
        assert!(
            is_monotone_1d(&som.weights),
            "seed {seed}: not ordered: {:?}",
            som.weights
        );
        // Spread over the interval, not collapsed in the middle.
        let (lo, hi) = (
            som.weights[0][0].min(som.weights[19][0]),
            som.weights[0][0].max(som.weights[19][0]),
        );
        assert!(lo < 0.1 && hi > 0.9, "seed {seed}: ends at {lo}, {hi}");
    }
}

#[test]
fn grid_8x8_reaches_low_topographic_error_and_a_random_map_does_not() {
    let eps = Schedule::new(0.5, 0.02).unwrap();
    let sigma = Schedule::new(4.0, 0.5).unwrap();
    for seed in [11, 12, 13] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let lattice = Lattice::new(&[8, 8]).unwrap();
        let samples: Vec<[f64; 2]> = random_points(&mut rng, 1000);
        let start: Vec<[f64; 2]> = random_points(&mut rng, 64);

        let te_random = topographic_error(&lattice, &start, &samples);
        let rough_start = mean_neighbour_distance(&lattice, &start);
        assert!(
            te_random > 0.5,
            "seed {seed}: random map TE only {te_random}"
        );

        let mut som = Som::new(lattice.clone(), start).unwrap();
        train(&mut som, &mut rng, eps, sigma, 8000);
        let te = topographic_error(&lattice, &som.weights, &samples);
        assert!(
            te < 0.1,
            "seed {seed}: trained TE {te} (random {te_random})"
        );
        // Neighbours end up close: about one grid spacing (1/8) apart, far less than at random.
        let rough_end = mean_neighbour_distance(&lattice, &som.weights);
        assert!(
            rough_end < 0.2 && rough_end < 0.5 * rough_start,
            "seed {seed}: {rough_start} -> {rough_end}"
        );
    }
}
