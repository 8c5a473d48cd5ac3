//! Draws the three figures from synthetic data into the directory given as the first argument:
//!
//! ```text
//! cargo run -p figures --example figures_demo -- /tmp/figures
//! ```
//!
//! The data only looks like the paper's: learning curves from a formula with per-seed noise,
//! postures from a damped-least-squares solver for a yaw + four-pitch arm.
#![allow(clippy::print_stdout)]

use std::path::PathBuf;

use anyhow::Context;
use figures::{Band, CurvePanel, PostureStage, Scene};
use glam::DVec3;

/// Height of the shoulder above the base, and the four link lengths (metres).
const SHOULDER: f64 = 0.3;
const LINKS: [f64; 4] = [0.3, 0.25, 0.2, 0.15];

fn main() -> anyhow::Result<()> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .context("usage: figures_demo <output directory>")?,
    );
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let work_space = (DVec3::new(0.35, -0.25, 0.0), DVec3::new(0.75, 0.25, 0.3));

    let path = dir.join("fig1_setup.svg");
    let arm = forward_angles(solve(DVec3::new(0.6, 0.1, 0.15), [0.2, 0.8, 0.5, 0.4, 0.3]));
    let centre = 0.5 * (work_space.0 + work_space.1);
    let svg = figures::scene(&Scene {
        arm,
        cameras: vec![
            ("left camera".into(), DVec3::new(0.1, 0.9, 1.0), centre),
            ("right camera".into(), DVec3::new(0.1, -0.9, 1.0), centre),
        ],
        work_space,
    })?;
    std::fs::write(&path, svg.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    println!("{}", path.display());

    let path = dir.join("fig2_learning_curves.svg");
    let new_rule = band("new rule, 5 links", 0.004, 150.0, 0.3);
    let old_rule = band("old rule, 5 links", 0.015, 600.0, 3.0);
    let three = band("old rule, 3 links", 0.01, 400.0, 0.0);
    let svg = figures::learning_curves(&[
        CurvePanel {
            title: "Positioning error, tool pickup at trial 7000".into(),
            bands: vec![new_rule.clone(), old_rule],
            markers: vec![(7000.0, "tool pickup".into())],
        },
        CurvePanel {
            title: "Redundancy: 5 links vs 3 links".into(),
            bands: vec![new_rule, three],
            markers: vec![],
        },
    ])?;
    std::fs::write(&path, svg.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    println!("{}", path.display());

    let path = dir.join("fig3_posture_paths.svg");
    let targets: Vec<DVec3> = (0..50)
        .map(|k| work_space.0.lerp(work_space.1, k as f64 / 49.0))
        .collect();
    let mut q = [0.0, 0.9, 0.5, 0.4, 0.3];
    let trained: Vec<_> = targets
        .iter()
        .map(|t| {
            q = solve(*t, q);
            forward_angles(q)
        })
        .collect();
    // "Initial": the same solver from a jittered start for every target, so neighbours disagree.
    let initial: Vec<_> = targets
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let j = |i: usize| 0.6 * noise(k * 7 + i);
            forward_angles(solve(
                *t,
                [0.0, 0.9 + j(1), 0.5 + j(2), 0.4 + j(3), 0.3 + j(4)],
            ))
        })
        .collect();
    // "Pseudo-inverse": a straighter arm preferred.
    let mut q = [0.0, 0.5, 0.3, 0.2, 0.1];
    let pseudo: Vec<_> = targets
        .iter()
        .map(|t| {
            q = solve(*t, q);
            forward_angles(q)
        })
        .collect();
    let svg = figures::posture_paths(
        &[
            PostureStage {
                title: "initial".into(),
                postures: initial,
            },
            PostureStage {
                title: "trained".into(),
                postures: trained,
            },
            PostureStage {
                title: "pseudo-inverse".into(),
                postures: pseudo,
            },
        ],
        work_space,
    )?;
    std::fs::write(&path, svg.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    println!("{}", path.display());
    Ok(())
}

/// Deterministic noise in [-1, 1].
fn noise(i: usize) -> f64 {
    let x = (i as f64 * 12.9898).sin() * 43_758.545_3;
    2.0 * (x - x.floor()) - 1.0
}

/// A learning curve over ten synthetic seeds: exponential decay to `floor`, a bump at trial 7000.
fn band(label: &str, floor: f64, tau: f64, bump: f64) -> Band {
    let trials: Vec<f64> = (0..=200).map(|k| 50.0 * k as f64).collect();
    let (mut median, mut p10, mut p90) = (vec![], vec![], vec![]);
    for (k, &t) in trials.iter().enumerate() {
        let mut seeds: Vec<f64> = (0..10)
            .map(|s| {
                let spread = (0.5 * noise(1000 * s + 3)).exp() * (1.0 + 0.2 * noise(1000 * s + k));
                let after = if t >= 7000.0 {
                    bump * floor * (-(t - 7000.0) / 120.0).exp()
                } else {
                    0.0
                };
                (0.3 * (-t / tau).exp() + floor + after) * spread
            })
            .collect();
        seeds.sort_by(f64::total_cmp);
        median.push(0.5 * (seeds[4] + seeds[5]));
        p10.push(seeds[1]);
        p90.push(seeds[8]);
    }
    Band {
        label: label.into(),
        trials,
        median,
        p10,
        p90,
    }
}

/// Points [base, shoulder, 4 joints/end effector] for angles [yaw, 4 pitch bends].
fn forward_angles(q: [f64; 5]) -> Vec<DVec3> {
    let mut points = vec![DVec3::ZERO, DVec3::new(0.0, 0.0, SHOULDER)];
    let (mut r, mut z, mut elevation) = (0.0, SHOULDER, std::f64::consts::FRAC_PI_2);
    for (link, bend) in LINKS.iter().zip(&q[1..]) {
        elevation -= bend;
        r += link * elevation.cos();
        z += link * elevation.sin();
        points.push(DVec3::new(r * q[0].cos(), r * q[0].sin(), z));
    }
    points
}

/// Damped least squares from `q` towards `target`, numeric Jacobian.
fn solve(target: DVec3, mut q: [f64; 5]) -> [f64; 5] {
    let tip = |q: [f64; 5]| *forward_angles(q).last().expect("points");
    for _ in 0..200 {
        let e = target - tip(q);
        if e.length() < 1e-5 {
            break;
        }
        let mut jac = [DVec3::ZERO; 5];
        for (i, col) in jac.iter_mut().enumerate() {
            let mut dq = q;
            dq[i] += 1e-6;
            *col = (tip(dq) - tip(q)) / 1e-6;
        }
        // dq = J^T (J J^T + lambda I)^-1 e
        let jjt = glam::DMat3::from_cols(
            DVec3::new(
                jac.iter().map(|c| c.x * c.x).sum(),
                jac.iter().map(|c| c.y * c.x).sum(),
                jac.iter().map(|c| c.z * c.x).sum(),
            ),
            DVec3::new(
                jac.iter().map(|c| c.x * c.y).sum(),
                jac.iter().map(|c| c.y * c.y).sum(),
                jac.iter().map(|c| c.z * c.y).sum(),
            ),
            DVec3::new(
                jac.iter().map(|c| c.x * c.z).sum(),
                jac.iter().map(|c| c.y * c.z).sum(),
                jac.iter().map(|c| c.z * c.z).sum(),
            ),
        ) + glam::DMat3::from_diagonal(DVec3::splat(1e-3));
        let w = jjt.inverse() * e;
        for (qi, col) in q.iter_mut().zip(&jac) {
            *qi += col.dot(w);
        }
    }
    q
}
