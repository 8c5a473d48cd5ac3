//! A linear world (the arm and the eyes are linear maps): there eq. (3) and eq. (5) are exact,
//! so the new rule must reach near-zero error within a few hundred trials.

mod support;

use glam::DVec3;
use rand::SeedableRng;
use simulated_world::{Body, Eyes, WorkSpace};
use visuomotor::{Eq5Reading, LearningParams, Network, TrialRecord};

/// `x = x0 + M theta`, with 3 joints (not redundant) or 5 (redundant).
struct LinearArm {
    m: Vec<DVec3>,
}

impl Body for LinearArm {
    fn joint_count(&self) -> usize {
        self.m.len()
    }
    fn end_effector(&self, theta: &[f64]) -> DVec3 {
        DVec3::new(0.5, 0.0, 0.1)
            + self
                .m
                .iter()
                .zip(theta)
                .map(|(c, t)| *c * *t)
                .sum::<DVec3>()
    }
}

/// `u = P x`: two "orthographic cameras".
struct LinearEyes;

impl Eyes for LinearEyes {
    fn see(&self, p: DVec3) -> Option<[f64; 4]> {
        Some([p.y + 0.3 * p.x, p.z, p.y - 0.3 * p.x, p.z + 0.1 * p.x])
    }
    fn image_scale(&self) -> f64 {
        1.0
    }
}

fn arm(n: usize) -> LinearArm {
    let cols = [
        DVec3::new(0.3, 0.1, 0.0),
        DVec3::new(0.0, 0.3, 0.05),
        DVec3::new(0.05, 0.0, 0.25),
        DVec3::new(0.1, 0.1, 0.1),
        DVec3::new(-0.1, 0.05, 0.1),
    ];
    LinearArm {
        m: cols[..n].to_vec(),
    }
}

fn train(n: usize, params: LearningParams, trials: usize) -> (Vec<f64>, Network) {
    train_seed(n, params, trials, 11)
}

fn train_seed(n: usize, params: LearningParams, trials: usize, seed: u64) -> (Vec<f64>, Network) {
    let ws = WorkSpace::paper_default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let postures = kinematics::PostureSampler::default();
    let lattice = som_lattice::Lattice::new(&[4, 6, 2]).unwrap();
    let mut net = support::network(&LinearEyes, &ws, &postures, lattice, n, params, &mut rng);
    let mut world = support::Recorded::new(arm(n), LinearEyes, ws);
    let mut rec = TrialRecord::default();
    let errors = (0..trials)
        .map(|_| {
            let x = ws.sample(&mut rng);
            let (outcome, error) = support::learn(&mut net, &mut world, x, &mut rec);
            outcome.unwrap();
            error
        })
        .collect();
    (errors, net)
}

fn mean_last(e: &[f64], k: usize) -> f64 {
    e[e.len() - k..].iter().sum::<f64>() / k as f64
}

/// Mean over neurons of `|image(theta_s) - w_s|`: how far the gross move alone misses `w_s`.
fn mean_gross_miss(net: &Network, n: usize) -> f64 {
    let arm = arm(n);
    (0..net.node_count())
        .map(|s| {
            let v = LinearEyes.see(arm.end_effector(net.theta(s))).unwrap();
            let w = net.w(s);
            (0..4).map(|k| (v[k] - w[k]).powi(2)).sum::<f64>().sqrt()
        })
        .sum::<f64>()
        / net.node_count() as f64
}

/// The predecessors' schedules (eps' = 0.9 throughout, t_max 10 000) and A entries in [-1, 1].
///
/// With the project's defaults (A in [-0.3, 0.3], eps' 0.9 -> 0.5) some seeds of this world
/// stall instead (on seeds 0..9: 6 of 10 with 3 joints): eq. (3) gives `A* = A_s M`, so a
/// direction `A_s` loses is never regained, and eq. (4) copies it to the neighbours. See
/// docs/reproduction/README.md.
fn predecessors() -> LearningParams {
    let s = |i, f| som_lattice::Schedule::new(i, f).unwrap();
    LearningParams {
        sigma: s(3.0, 0.1),
        eps_out: s(0.9, 0.9),
        t_max: 10_000.0,
        a_init_scale: 1.0,
        ..LearningParams::paper_default()
    }
}

#[test]
fn new_rule_reaches_near_zero_error_on_a_linear_world() {
    for n in [3, 5] {
        let (e, net) = train(n, predecessors(), 400);
        let late = mean_last(&e, 100);
        // 1e-4 of the 0.6 m work space, thirty times below the paper's 0.3%; the first
        // trials miss by about 0.2 m. Convergence is geometric (eps' = 0.9), not one-shot.
        let first = e[..20].iter().sum::<f64>() / 20.0;
        assert!(
            first > 0.05,
            "{n} joints: the start is not already solved ({first} m)"
        );
        assert!(
            late < 6e-5,
            "{n} joints: mean error of the last 100 trials {late} m"
        );
        assert!(net.is_finite());
    }
}

#[test]
fn derived_eq5_teaches_the_gross_move_and_printed_does_not() {
    // eq. (5) as printed, theta* = theta_s + A (w_s - u), never looks at v_i, so theta_s does
    // not learn to land on w_s; the derived reading (w_s - v_i) does. Same seed, same targets.
    let (_, derived) = train(5, LearningParams::paper_default(), 2000);
    let printed = LearningParams {
        eq5: Eq5Reading::Printed,
        ..LearningParams::paper_default()
    };
    let (_, printed) = train(5, printed, 2000);
    let (d, p) = (mean_gross_miss(&derived, 5), mean_gross_miss(&printed, 5));
    assert!(d < 0.2 * p, "mean gross miss: derived {d}, printed {p}");
}
