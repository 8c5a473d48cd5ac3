//! Forward kinematics and the Jacobian: the paper's arm as the yaw-pitch kind and the same arm
//! written as a general chain, and the shipped UR5 and Panda chains. Postures are pre-drawn
//! within the limits (the RNG is not timed); each iteration does one posture. Then the reach
//! sphere of each arm, and the posture search for a work space's centre.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use kinematics::urdf::chain_from_urdf;
use kinematics::{Arm, ChainDescription, DVec3, Frame, JointDescription};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Postures cycled through.
const POSTURES: usize = 256;

/// The paper's five-joint arm as a chain (yaw about z, pitches about -y).
fn paper_as_chain() -> Arm {
    let joint = |name: &str, xyz: [f64; 3], axis: [f64; 3]| JointDescription {
        name: name.into(),
        origin: Frame::at(xyz),
        axis,
        limits: [-3.0, 3.0],
    };
    let pitch = [0.0, -1.0, 0.0];
    Arm::new(ChainDescription {
        base: Frame::default(),
        joints: vec![
            joint("yaw", [0.0; 3], [0.0, 0.0, 1.0]),
            joint("p1", [0.0, 0.0, 0.30], pitch),
            joint("p2", [0.30, 0.0, 0.0], pitch),
            joint("p3", [0.25, 0.0, 0.0], pitch),
            joint("p4", [0.20, 0.0, 0.0], pitch),
        ],
        tip: Frame::at([0.15, 0.0, 0.0]),
    })
    .expect("a valid chain")
}

fn urdf(file: &str, base: &str, tip: &str) -> Arm {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/robots")
        .join(file);
    let text = std::fs::read_to_string(path).expect("the shipped URDF");
    Arm::new(chain_from_urdf(&text, base, tip).expect("a chain")).expect("a valid arm")
}

fn postures(arm: &Arm) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let limits = arm
        .joint_limits()
        .map(<[_]>::to_vec)
        .unwrap_or_else(|| vec![[-3.0, 3.0]; arm.joint_count()]);
    (0..POSTURES)
        .map(|_| {
            limits
                .iter()
                .map(|&[lo, hi]| rng.random_range(lo..=hi))
                .collect()
        })
        .collect()
}

fn arms() -> Vec<(&'static str, Arm)> {
    vec![
        ("paper-yaw-pitch", Arm::paper_five_joint()),
        ("paper-chain", paper_as_chain()),
        ("ur5-chain", urdf("ur5.urdf", "base_link", "tool0")),
        (
            "panda-chain",
            urdf("panda.urdf", "panda_link0", "panda_hand_tcp"),
        ),
    ]
}

fn kinematics(c: &mut Criterion) {
    let arms = arms();
    let mut group = c.benchmark_group("end_effector");
    for (name, arm) in &arms {
        let thetas = postures(arm);
        let mut k = 0;
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                k = (k + 1) % POSTURES;
                black_box(arm.end_effector(black_box(&thetas[k])))
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("jacobian_into");
    for (name, arm) in &arms {
        let thetas = postures(arm);
        let mut out = vec![DVec3::ZERO; arm.joint_count()];
        let mut k = 0;
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                k = (k + 1) % POSTURES;
                arm.jacobian_into(black_box(&thetas[k]), &mut out);
                black_box(&out);
            })
        });
    }
    group.finish();
}

/// The proven reach sphere, and the posture search at the shipped configs' work-space centres
/// (the UR5's tool flange, the Panda's hand).
fn reach(c: &mut Criterion) {
    let arms = arms();
    let mut group = c.benchmark_group("reachable_sphere");
    for (name, arm) in &arms {
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| black_box(black_box(arm).reachable_sphere()))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("posture_at");
    group.sample_size(20);
    for (name, arm, centre) in [
        (
            "ur5-chain",
            urdf("ur5.urdf", "base_link", "tool0"),
            DVec3::new(0.525, 0.0, 0.15),
        ),
        (
            "panda-chain",
            urdf("panda.urdf", "panda_link0", "panda_hand_tcp"),
            DVec3::new(0.475, 0.0, 0.2),
        ),
    ] {
        group.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| black_box(arm.posture_at(black_box(centre), 1e-6)))
        });
    }
    group.finish();
}

criterion_group!(benches, kinematics, reach);
criterion_main!(benches);
