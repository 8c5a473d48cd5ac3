//! The slow drift of claim C10: its schedule, the world it makes at each trial, and a frozen
//! run that never changes the map after the drift starts.

use super::common;
use std::convert::Infallible;
use std::ops::ControlFlow;
use std::path::Path;

use runs::config::{Config, Drift, Eye, Setup};
use runs::training::{self, drive};

fn setup(name: &str, edit: impl FnOnce(&mut Config)) -> Setup {
    let mut config: Config = toml::from_str(&common::config_text(name)).unwrap();
    edit(&mut config);
    config.validate(Path::new(name)).unwrap()
}

#[test]
fn the_drift_moves_linearly_between_its_end_points() {
    let d = Drift {
        from_trial: 10,
        over_trials: 4,
        camera: Eye::Left,
        camera_turn_deg: 5.0,
        base_height_fraction: 0.02,
        freeze: true,
    };
    let f: Vec<f64> = (8..16).map(|t| d.fraction_at(t)).collect();
    assert_eq!(f, [0.0, 0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 1.0]);
    let moves: Vec<bool> = (8..16).map(|t| d.moves_at(t)).collect();
    assert_eq!(moves, [false, false, true, true, true, true, false, false]);
    assert!(!d.frozen_at(9) && d.frozen_at(10) && d.frozen_at(1000));
}

/// The angle (degrees) from `a` to `b`, signed by the right-hand rule about `axis`.
fn turn_about(axis: glam::DVec3, a: glam::DVec3, b: glam::DVec3) -> f64 {
    a.cross(b).dot(axis).atan2(a.dot(b)).to_degrees()
}

#[test]
fn the_camera_turns_about_its_vertical_and_the_base_rises() {
    let s = setup("camera-drift.toml", |c| {
        let d = c.drift.as_mut().unwrap();
        d.base_height_fraction = 0.02;
    });
    let d = s.config.drift.unwrap();
    let end = d.from_trial + d.over_trials - 1;
    let (before, after) = (s.eyes_at(d.from_trial - 1), s.eyes_at(end));
    assert_eq!(before.left.position(), after.left.position());
    // A pan about the camera's own up axis: the up axis stays, the view turns by 5 degrees.
    let up = before.left.up();
    assert!(
        (after.left.up() - up).length() < 1e-12,
        "the camera rolled or tilted"
    );
    let turned = turn_about(up, before.left.forward(), after.left.forward());
    assert!((turned - 5.0).abs() < 1e-9, "turned {turned} degrees");
    // The image centre moves sideways by tan(5 degrees) on the retina, not up or down.
    let centre = before.left.position() + before.left.forward();
    let seen = after.left.project(centre).unwrap();
    assert!(
        (seen.x.abs() - 5f64.to_radians().tan()).abs() < 1e-9,
        "{seen}"
    );
    assert!(seen.y.abs() < 1e-9, "{seen}");
    assert_eq!(before.right.forward(), after.right.forward());
    let halfway = s.eyes_at(d.from_trial + d.over_trials / 2 - 1);
    let turned = turn_about(up, before.left.forward(), halfway.left.forward());
    assert!((turned - 2.5).abs() < 1e-9, "halfway: {turned} degrees");

    let rise = s.arm_at(end).base_height() - s.arm_at(0).base_height();
    let want = 0.02 * s.arm.total_length();
    assert!((rise - want).abs() < 1e-12, "rose {rise} m, want {want}");
    assert_eq!(s.arm_at(d.from_trial - 1), s.arm);
}

#[test]
fn a_frozen_map_never_changes_after_the_drift_starts() {
    let trials = 300;
    let make = |freeze: bool| {
        setup("camera-drift.toml", |c| {
            c.trials = trials;
            let d = c.drift.as_mut().unwrap();
            (d.from_trial, d.over_trials, d.freeze) = (150, 100, freeze);
        })
    };
    let (frozen, learning) = (make(true), make(false));
    let params = frozen.config.learning.clone();
    let errors_of = |s: &Setup| {
        let (mut init, mut targets) = training::rngs(3);
        let mut net = training::initial_network(s, params.clone(), &mut init).unwrap();
        let mut at_start = None;
        let mut errors = Vec::new();
        drive(s, &mut net, (&mut targets, 3), trials, |step| {
            errors.push(step.error);
            if step.t == 149 {
                at_start = Some(step.net.clone());
            }
            ControlFlow::<Infallible>::Continue(())
        });
        let at_start = at_start.unwrap();
        let same = net
            .numbers()
            .map(f64::to_bits)
            .eq(at_start.numbers().map(f64::to_bits));
        (errors, same)
    };
    let (e_frozen, unchanged) = errors_of(&frozen);
    let (e_learning, changed) = errors_of(&learning);
    assert!(unchanged, "the frozen map changed after the drift started");
    assert!(!changed, "the learning map did not change during the drift");
    // Paired: the same map and targets up to the drift, so the same errors.
    let same_prefix = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
    };
    assert!(same_prefix(&e_frozen[..150], &e_learning[..150]));
    assert!(!same_prefix(&e_frozen[150..], &e_learning[150..]));
}
