//! Measures of a map's order: topographic error, monotonicity of a chain, neighbour smoothness.

use crate::{Lattice, best_two, winner};

/// Topographic error (Kiviluoto 1996): the fraction of `samples` whose best and second-best
/// nodes are not axis neighbours on the lattice. 0 for a perfectly ordered map; a random map on
/// a lattice with few neighbours per node scores close to 1.
///
/// Returns NaN for no samples (the fraction is undefined).
///
/// # Panics
/// If `weights.len() != lattice.len()` or the lattice has fewer than 2 nodes.
pub fn topographic_error<const D: usize>(
    lattice: &Lattice,
    weights: &[[f64; D]],
    samples: &[[f64; D]],
) -> f64 {
    assert_eq!(
        weights.len(),
        lattice.len(),
        "topographic_error: one weight per lattice node"
    );
    let errors = samples
        .iter()
        .filter(|u| {
            let (a, b) = best_two(weights, u);
            lattice.distance_sq(a, b) != 1.0
        })
        .count();
    errors as f64 / samples.len() as f64
}

/// Quantisation error: the mean Euclidean distance from each sample to its winner's weight.
///
/// Returns NaN for no samples.
///
/// # Panics
/// If `weights` is empty.
pub fn quantization_error<const D: usize>(weights: &[[f64; D]], samples: &[[f64; D]]) -> f64 {
    let total: f64 = samples
        .iter()
        .map(|u| {
            let w = &weights[winner(weights, u)];
            (0..D).map(|k| (w[k] - u[k]).powi(2)).sum::<f64>().sqrt()
        })
        .sum();
    total / samples.len() as f64
}

/// For a 1-D map (a chain): whether the weights are strictly increasing or strictly decreasing
/// along the chain, i.e. the map is ordered. Equal neighbours (a collapsed chain) or NaN count as
/// not ordered; chains of 0 or 1 node are trivially ordered.
pub fn is_monotone_1d(weights: &[[f64; 1]]) -> bool {
    let up = weights.windows(2).all(|p| p[0][0] < p[1][0]);
    let down = weights.windows(2).all(|p| p[0][0] > p[1][0]);
    up || down
}

/// Lattice smoothness of any per-node vector field (input weights, or outputs such as joint
/// angles): the mean Euclidean distance `|v_r - v_r'|` over all adjacent pairs `(r, r')`.
///
/// Returns NaN for a lattice without adjacent pairs (a single node).
///
/// # Panics
/// If `values.len() != lattice.len()`.
pub fn mean_neighbour_distance<const D: usize>(lattice: &Lattice, values: &[[f64; D]]) -> f64 {
    assert_eq!(
        values.len(),
        lattice.len(),
        "mean_neighbour_distance: one value per lattice node"
    );
    let (sum, count) = lattice
        .neighbour_pairs()
        .fold((0.0, 0usize), |(sum, count), (a, b)| {
            let d = (0..D)
                .map(|k| (values[a][k] - values[b][k]).powi(2))
                .sum::<f64>()
                .sqrt();
            (sum + d, count + 1)
        });
    sum / count as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotone_cases() {
        assert!(is_monotone_1d(&[]));
        assert!(is_monotone_1d(&[[3.0]]));
        assert!(is_monotone_1d(&[[0.0], [0.1], [0.5], [0.9]]));
        assert!(is_monotone_1d(&[[0.9], [0.5], [0.1], [0.0]]));
        assert!(!is_monotone_1d(&[[0.0], [0.5], [0.4], [0.9]]));
        assert!(!is_monotone_1d(&[[0.0], [0.5], [0.5], [0.9]]));
        assert!(!is_monotone_1d(&[[0.0], [f64::NAN], [0.9]]));
    }

    #[test]
    fn topographic_error_of_a_grid_and_of_a_twisted_one() {
        // Weights on the lattice's own grid: best and second best are always neighbours.
        let l = Lattice::new(&[3, 4]).unwrap();
        let grid: Vec<[f64; 2]> = (0..l.len())
            .map(|i| l.coords(i))
            .map(|c| [c[0] as f64, c[1] as f64])
            .collect();
        let samples: Vec<[f64; 2]> = (0..=20)
            .flat_map(|i| (0..=30).map(move |j| [0.1 * i as f64, 0.1 * j as f64]))
            .collect();
        assert_eq!(topographic_error(&l, &grid, &samples), 0.0);
        // Swap two distant nodes' weights: samples near them now find non-neighbours.
        let mut twisted = grid.clone();
        twisted.swap(0, l.len() - 1);
        let te = topographic_error(&l, &twisted, &samples);
        assert!(te > 0.05, "{te}");
        assert!(topographic_error(&l, &grid, &[]).is_nan());
    }

    #[test]
    fn quantization_error_hand_example() {
        let w = [[0.0, 0.0], [10.0, 0.0]];
        assert_eq!(quantization_error(&w, &[[3.0, 4.0], [10.0, 1.0]]), 3.0);
    }

    #[test]
    fn mean_neighbour_distance_hand_example() {
        let l = Lattice::new(&[2, 2]).unwrap();
        // Pairs: (0,1) (0,2) (1,3) (2,3).
        let v = [[0.0], [1.0], [3.0], [7.0]];
        assert_eq!(
            mean_neighbour_distance(&l, &v),
            (1.0 + 3.0 + 6.0 + 4.0) / 4.0
        );
        assert!(mean_neighbour_distance(&Lattice::new(&[1]).unwrap(), &[[1.0]]).is_nan());
    }
}
