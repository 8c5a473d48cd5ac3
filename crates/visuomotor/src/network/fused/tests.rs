use super::*;
use crate::equations::share_output;
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A value of every magnitude the pass can meet: normal, tiny, subnormal, exactly 0.
fn wild<R: Rng>(rng: &mut R) -> f64 {
    let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
    match rng.random_range(0..10) {
        0 => 0.0,
        1 => sign * f64::from_bits(rng.random_range(1..1u64 << 52)), // subnormal
        2 => sign * 10f64.powi(-rng.random_range(290..308)),
        _ => sign * rng.random_range(1e-3..2.0),
    }
}

/// A neighbourhood value: 1, wide, tiny, subnormal or 0.
fn wild_h<R: Rng>(rng: &mut R) -> f64 {
    match rng.random_range(0..6) {
        0 => 0.0,
        1 => f64::from_bits(rng.random_range(1..1u64 << 52)),
        2 => 10f64.powi(-rng.random_range(17..320)),
        3 => 1.0,
        _ => rng.random_range(0.0..1.0),
    }
}

/// The exact pass against the plain update of every neuron (eqs. 4 and 6 by `share_output`,
/// the Kohonen step by `kohonen_step`): the same bits, on hostile values and for every joint
/// count path (fixed 3, 5, 6, 7 and the generic one).
#[test]
fn exact_pass_is_the_plain_update_to_the_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for n in [2, 3, 5, 6, 7] {
        for round in 0..60 {
            let nodes = 40;
            let values = |len: usize, rng: &mut ChaCha8Rng| -> Vec<f64> {
                (0..len)
                    .map(|_| {
                        let x = wild(rng);
                        if x == 0.0 { 0.0 } else { x } // no -0.0 (see `Pass`)
                    })
                    .collect()
            };
            let a = values(nodes * 4 * n, &mut rng);
            let theta = values(nodes * n, &mut rng);
            let w: Vec<[f64; 4]> = values(nodes * 4, &mut rng)
                .chunks_exact(4)
                .map(|c| c.try_into().unwrap())
                .collect();
            let a_star: Vec<f64> = (0..4 * n).map(|_| rng.random_range(-3.0..3.0)).collect();
            let theta_star: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let h: Vec<f64> = (0..nodes).map(|_| wild_h(&mut rng)).collect();
            let h_out: Vec<f64> = (0..nodes).map(|_| wild_h(&mut rng)).collect();
            let u = [0.3, -0.01, 1e-3, rng.random_range(-1.0..1.0)];
            let (eps, eps_out) = (rng.random_range(0.01..1.0), rng.random_range(0.01..1.0));
            let share = round % 3 != 0;
            let pass = Pass {
                a_star: share.then_some(&a_star[..]),
                theta_star: (round % 4 != 1).then_some(&theta_star[..]),
                eps_out,
                h_out: &h_out,
                eps,
                h: &h,
                u: &u,
                cut_out: 0.0,
                cut: 0.0,
            };
            let (mut a1, mut t1, mut w1) = (a.clone(), theta.clone(), w.clone());
            pass.run(n, &mut a1, &mut t1, &mut w1);
            let (mut a2, mut t2, mut w2) = (a, theta, w);
            if let Some(s) = pass.a_star {
                share_output(&mut a2, s, eps_out, &h_out);
            }
            if let Some(s) = pass.theta_star {
                share_output(&mut t2, s, eps_out, &h_out);
            }
            som_lattice::kohonen_step(&mut w2, &u, eps, &h);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a1), bits(&a2), "A, {n} joints, round {round}");
            assert_eq!(bits(&t1), bits(&t2), "theta, {n} joints, round {round}");
            assert_eq!(
                bits(w1.as_flattened()),
                bits(w2.as_flattened()),
                "w, {n} joints, round {round}"
            );
        }
    }
}

#[test]
fn truncated_pass_skips_exactly_the_neurons_below_the_cutoff() {
    let (n, nodes) = (5, 6);
    let a: Vec<f64> = (0..nodes * 4 * n).map(|i| i as f64 * 0.01).collect();
    let theta: Vec<f64> = (0..nodes * n).map(|i| 1.0 - i as f64 * 0.01).collect();
    let w = vec![[0.5, -0.5, 0.25, 0.0]; nodes];
    let (a_star, theta_star) = (vec![1.0; 4 * n], vec![-1.0; n]);
    let h = [1.0, 0.5, 2e-3, 5e-4, 1e-9, 0.0];
    let h_out = [1.0, 0.1, 5e-4, 2e-3, 1e-9, 0.0];
    let u = [0.1, 0.2, 0.3, 0.4];
    let pass = Pass {
        a_star: Some(&a_star),
        theta_star: Some(&theta_star),
        eps_out: 0.5,
        h_out: &h_out,
        eps: 0.5,
        h: &h,
        u: &u,
        cut_out: 1e-3,
        cut: 1e-3,
    };
    let (mut a1, mut t1, mut w1) = (a.clone(), theta.clone(), w.clone());
    pass.run(n, &mut a1, &mut t1, &mut w1);
    for r in 0..nodes {
        let out_moved = a1[r * 4 * n..(r + 1) * 4 * n] != a[r * 4 * n..(r + 1) * 4 * n];
        let theta_moved = t1[r * n..(r + 1) * n] != theta[r * n..(r + 1) * n];
        assert_eq!(out_moved, h_out[r] >= 1e-3, "A of neuron {r}");
        assert_eq!(theta_moved, h_out[r] >= 1e-3, "theta of neuron {r}");
        assert_eq!(w1[r] != w[r], h[r] >= 1e-3, "w of neuron {r}");
    }
}
