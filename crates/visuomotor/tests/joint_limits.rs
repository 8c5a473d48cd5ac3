//! Joint limits: no posture outside them is ever executed, eq. (3) learns the move the arm
//! made when a limit cut it, and the map still learns to reach.

mod support;

use glam::DVec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use simulated_world::WorkSpace;
use visuomotor::{LearningParams, TrialRecord};

/// The paper's arm with limits that the initial postures press against (the convex sampler
/// draws yaws in `[-pi/3, pi/3]` and bends down to `-pi/2`) but that leave the work space
/// reachable (it spans yaws of about +-0.71 rad).
fn limited_arm() -> kinematics::Arm {
    let kinematics::ArmDescription::YawPitch(mut desc) =
        kinematics::Arm::paper_five_joint().description().clone()
    else {
        unreachable!("the paper's arm is a yaw-and-pitch arm")
    };
    desc.joint_limits = Some(vec![
        [-0.9, 0.9],
        [-0.3, 1.4],
        [-1.3, 0.3],
        [-1.3, 0.3],
        [-1.3, 0.3],
    ]);
    kinematics::Arm::new(desc).unwrap()
}

fn within(theta: &[f64], limits: &[[f64; 2]]) -> bool {
    theta
        .iter()
        .zip(limits)
        .all(|(&t, &[lo, hi])| lo <= t && t <= hi)
}

#[test]
fn every_executed_posture_lies_within_the_limits_and_the_map_learns() {
    let arm = limited_arm();
    let limits = arm.joint_limits().unwrap().to_vec();
    let eyes = stereo_vision::StereoPair::paper_default();
    let ws = WorkSpace::paper_default();
    let postures = kinematics::PostureSampler::default();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let lattice = som_lattice::Lattice::new(&[5, 6, 3]).unwrap();
    let params = LearningParams::paper_default();
    let mut net = support::network(&eyes, &ws, &postures, lattice, 5, params, &mut rng);
    let mut world = support::Recorded::new(arm, eyes, ws);
    let mut rec = TrialRecord::default();
    let (mut clamped, mut late_error, trials) = (0, 0.0, 4000);
    for t in 0..trials {
        let target = ws.sample(&mut rng);
        let (outcome, error) = support::learn(&mut net, &mut world, target, &mut rec);
        if outcome.is_ok() {
            assert!(
                within(&rec.theta_gross, &limits),
                "trial {t}: gross {:?}",
                rec.theta_gross
            );
            assert!(
                within(&rec.theta_fine, &limits),
                "trial {t}: fine {:?}",
                rec.theta_fine
            );
            clamped += usize::from(rec.clamped);
            if t >= trials - 500 {
                late_error += error / ws.linear_dimension() / 500.0;
            }
        }
    }
    // The limits must have cut moves, or the test shows nothing.
    assert!(clamped > 10, "only {clamped} clamped fine moves");
    // Eq. (6) steps toward a clamped theta*: the learnt postures end up within the limits
    // (the initial ones of the convex sampler are not).
    let outside = (0..net.node_count())
        .filter(|&s| !within(net.theta(s), &limits))
        .count();
    assert!(
        outside < net.node_count() / 10,
        "{outside} neurons outside the limits"
    );
    assert!(late_error < 0.05, "late error {late_error} of D");
}

#[test]
fn eq3_learns_the_executed_move_when_a_limit_cuts_it() {
    let arm = limited_arm();
    let limits = arm.joint_limits().unwrap().to_vec();
    let eyes = stereo_vision::StereoPair::paper_default();
    let ws = WorkSpace::paper_default();
    let postures = kinematics::PostureSampler::default();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let lattice = som_lattice::Lattice::new(&[4, 3, 2]).unwrap();
    // No sharing and eps' = 1 at the winner: A_s becomes A* itself, which eq. (3) makes map
    // the seen move dv onto the executed dtheta.
    let mut params = LearningParams::paper_default();
    params.share_a = false;
    params.eps_out = som_lattice::Schedule::constant(1.0).unwrap();
    let mut net = support::network(&eyes, &ws, &postures, lattice, 5, params, &mut rng);
    let mut world = support::Recorded::new(arm, eyes, ws);
    let mut rec = TrialRecord::default();
    for _ in 0..2000 {
        let target = DVec3::new(0.7, 0.3, 0.0).lerp(ws.sample(&mut rng), 0.5);
        let (outcome, _) = support::learn(&mut net, &mut world, target, &mut rec);
        if outcome.is_ok() && rec.clamped && !rec.a_update_skipped {
            let dtheta: Vec<f64> = rec
                .theta_fine
                .iter()
                .zip(&rec.theta_gross)
                .map(|(f, g)| f - g)
                .collect();
            let dv: Vec<f64> = (0..4).map(|k| rec.v_f[k] - rec.v_i[k]).collect();
            let a = net.a(rec.winner);
            for (j, d) in dtheta.iter().enumerate() {
                let mapped: f64 = (0..4).map(|k| a[4 * j + k] * dv[k]).sum();
                assert!(
                    (mapped - d).abs() < 1e-9 * (1.0 + d.abs()),
                    "joint {j}: A dv = {mapped}, dtheta = {d}"
                );
            }
            assert!(within(&rec.theta_fine, &limits));
            return;
        }
    }
    panic!("no clamped trial with an eq. (3) update in 2000 trials");
}
