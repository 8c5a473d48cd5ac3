//! Integration tests: projections computed by hand, error variants, pose
//! perturbations, noise statistics, the default setup, and properties over
//! random poses.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stereo_vision::{
    Camera, CameraDescription, DVec2, DVec3, ProjectionError, StereoError, StereoPair, VisionError,
    add_retina_noise,
};

const EPS: f64 = 1e-12;

/// Work space of the default setup (see `StereoPair::paper_default`).
const WS_MIN: DVec3 = DVec3::new(0.35, -0.30, 0.0);
const WS_MAX: DVec3 = DVec3::new(0.70, 0.30, 0.20);

/// Convention: a camera at the origin looking along +x with up +z has
/// right = -y, up = +z, forward = +x, so (u, v) = f (-p.y / p.x, p.z / p.x).
fn along_x(f: f64) -> Camera {
    Camera::look_at(DVec3::ZERO, DVec3::X, DVec3::Z, f).unwrap()
}

fn close2(a: DVec2, b: DVec2, tol: f64) -> bool {
    (a - b).length() <= tol
}

#[test]
fn hand_computed_projections() {
    let c = along_x(1.0);
    // (2, -1, 0.5): q = (1, 0.5, 2) -> (0.5, 0.25).
    assert!(close2(
        c.project(DVec3::new(2.0, -1.0, 0.5)).unwrap(),
        DVec2::new(0.5, 0.25),
        EPS
    ));
    // (4, 2, -1): q = (-2, -1, 4) -> (-0.5, -0.25): +y is to the left, -z below.
    assert!(close2(
        c.project(DVec3::new(4.0, 2.0, -1.0)).unwrap(),
        DVec2::new(-0.5, -0.25),
        EPS
    ));
    // Camera at (0, 0, 1) looking down at the origin with up +x: forward = -z,
    // right = forward × up = (-z) × x = -y, image up = +x.
    let down = Camera::look_at(DVec3::Z, DVec3::ZERO, DVec3::X, 2.0).unwrap();
    // (0.25, 0.5, 0): q = (-0.5, 0.25, 1) -> 2 * (-0.5, 0.25) = (-1, 0.5).
    assert!(close2(
        down.project(DVec3::new(0.25, 0.5, 0.0)).unwrap(),
        DVec2::new(-1.0, 0.5),
        EPS
    ));
}

#[test]
fn optical_axis_images_at_origin_and_focal_length_scales() {
    let c = Camera::look_at(
        DVec3::new(1.6, -0.45, 0.75),
        DVec3::new(0.525, 0.0, 0.1),
        DVec3::Z,
        1.0,
    )
    .unwrap();
    for t in [0.1, 1.0, 7.5] {
        let uv = c.project(c.position() + c.forward() * t).unwrap();
        assert!(uv.length() < 1e-12, "t = {t}: {uv}");
    }
    let p = DVec3::new(0.4, 0.2, 0.05);
    let base = c.project(p).unwrap();
    assert!(base.length() > 0.05, "test point should be off axis");
    for f in [0.5, 2.0, 13.0] {
        let cf = Camera::look_at(c.position(), DVec3::new(0.525, 0.0, 0.1), DVec3::Z, f).unwrap();
        assert!(close2(cf.project(p).unwrap(), base * f, 1e-12 * f));
    }
}

#[test]
fn error_variants_and_never_nan() {
    let c = along_x(1.0).with_retina(1.0, 1.0).unwrap();
    assert!(matches!(
        c.project(DVec3::new(-1.0, 0.0, 0.0)),
        Err(ProjectionError::BehindCamera { depth }) if depth == -1.0
    ));
    assert!(matches!(
        c.project(DVec3::new(0.0, 3.0, -2.0)),
        Err(ProjectionError::OnFocalPlane { .. })
    ));
    assert!(matches!(
        c.project(DVec3::new(1.0, 0.0, 1.5)),
        Err(ProjectionError::OutsideRetina { u, v }) if u.abs() < EPS && (v - 1.5).abs() < EPS
    ));
    assert_eq!(
        c.project(DVec3::new(1.0, f64::NAN, 0.0)),
        Err(ProjectionError::NonFinitePoint)
    );
    // A grid of awkward inputs: every Ok is finite, every Err payload finite.
    let vals = [
        0.0,
        -0.0,
        1e-300,
        -1e-12,
        1.0,
        -1.0,
        1e300,
        -1e300,
        f64::MAX,
        f64::MIN,
        f64::NAN,
        f64::INFINITY,
    ];
    for cam in [c.clone(), c.clone().without_retina()] {
        for &x in &vals {
            for &y in &vals {
                for &z in &vals {
                    match cam.project(DVec3::new(x, y, z)) {
                        Ok(uv) => assert!(uv.is_finite(), "({x}, {y}, {z}) -> {uv}"),
                        Err(ProjectionError::BehindCamera { depth })
                        | Err(ProjectionError::OnFocalPlane { depth }) => {
                            assert!(depth.is_finite())
                        }
                        Err(ProjectionError::OutsideRetina { u, v }) => {
                            assert!(u.is_finite() && v.is_finite())
                        }
                        Err(ProjectionError::NonFinitePoint) => {}
                    }
                }
            }
        }
    }
}

#[test]
fn constructor_errors_name_the_field() {
    let good = CameraDescription {
        position: [0.0; 3],
        look_at: [1.0, 0.0, 0.0],
        up: [0.0, 0.0, 1.0],
        focal_length: 1.0,
        retina_half_size: None,
    };
    let err = |d: CameraDescription| Camera::new(&d).unwrap_err();
    let e = err(CameraDescription {
        focal_length: 0.0,
        ..good.clone()
    });
    assert_eq!(e.to_string(), "focal_length must be finite and > 0, got 0");
    assert!(matches!(
        e,
        VisionError::InvalidScalar {
            field: "focal_length",
            ..
        }
    ));
    assert!(matches!(
        err(CameraDescription {
            up: [2.0, 0.0, 0.0],
            ..good.clone()
        }),
        VisionError::UpParallelToAxis { .. }
    ));
    assert!(matches!(
        err(CameraDescription {
            look_at: [0.0; 3],
            ..good.clone()
        }),
        VisionError::DegenerateAxis { .. }
    ));
    let e = along_x(1.0).with_retina(f64::INFINITY, 1.0).unwrap_err();
    assert!(e.to_string().starts_with("retina_half_size[0]"), "{e}");
    assert!(Camera::new(&good).is_ok());
}

#[test]
fn perturbed_identity_and_rotation_about_up() {
    let c = Camera::look_at(
        DVec3::new(1.6, -0.45, 0.75),
        DVec3::new(0.525, 0.0, 0.1),
        DVec3::Z,
        1.5,
    )
    .unwrap()
    .with_retina(0.6, 0.6)
    .unwrap();
    assert_eq!(c.perturbed(DVec3::X, 0.0, DVec3::ZERO).unwrap(), c);

    // Sign convention: a positive (right-hand) rotation about the camera's own
    // up axis turns the view to the left, so a point that was on the axis now
    // images to the right: u = +f tan(angle), v = 0.
    let principal = c.position() + c.forward() * 1.3;
    for angle in [1e-3, 0.02, -0.05] {
        let r = c.perturbed(c.up(), angle, DVec3::ZERO).unwrap();
        assert_eq!(r.focal_length(), 1.5);
        assert_eq!(r.retina_half_size(), Some([0.6, 0.6]));
        assert!((r.position() - c.position()).length() < EPS);
        let uv = r.project(principal).unwrap();
        let want = 1.5 * f64::tan(angle);
        assert!((uv.x - want).abs() < 1e-9, "angle {angle}: {uv} vs {want}");
        assert!(uv.y.abs() < 1e-9, "angle {angle}: {uv}");
    }
}

#[test]
fn translation_along_axis_changes_depth() {
    let c = along_x(1.0);
    let p = DVec3::new(4.0, -1.0, 0.5);
    let moved = c
        .perturbed(DVec3::Z, 0.0, DVec3::new(1.0, 0.0, 0.0))
        .unwrap();
    assert!((moved.depth(p) - (c.depth(p) - 1.0)).abs() < EPS);
    // Closer camera, same direction: the image grows by 4/3.
    let a = c.project(p).unwrap();
    let b = moved.project(p).unwrap();
    assert!(close2(b, a * (4.0 / 3.0), EPS), "{a} {b}");
    assert!((moved.forward() - c.forward()).length() < EPS);
}

#[test]
fn noisy_projection() {
    let pair = StereoPair::paper_default();
    let p = DVec3::new(0.6, 0.1, 0.05);
    let clean = pair.project(p).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    assert_eq!(pair.project_noisy(p, 0.0, &mut rng).unwrap(), clean);

    let draw = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        pair.project_noisy(p, 0.01, &mut rng).unwrap()
    };
    assert_eq!(draw(3), draw(3));
    assert_ne!(draw(3), draw(4));

    // Mean and std over n draws. Standard error of the mean is sigma/sqrt(n)
    // = 1e-4; of the std about sigma/sqrt(2n) = 7e-5. Bounds are ~5 of those.
    let (sigma, n) = (0.01, 5000);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut sum = [0.0; 4];
    let mut sq = [0.0; 4];
    for _ in 0..n {
        let u = pair.project_noisy(p, sigma, &mut rng).unwrap();
        for k in 0..4 {
            let d = u[k] - clean[k];
            sum[k] += d;
            sq[k] += d * d;
        }
    }
    for k in 0..4 {
        let mean = sum[k] / n as f64;
        let std = (sq[k] / n as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 5e-4, "coordinate {k}: mean {mean}");
        assert!((std - sigma).abs() < 4e-4, "coordinate {k}: std {std}");
    }
    // Coordinates are independent: correlation of u1 and u2 noise is small.
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut cross = 0.0;
    for _ in 0..n {
        let d = add_retina_noise([0.0; 4], 1.0, &mut rng);
        cross += d[0] * d[2];
    }
    assert!(
        (cross / n as f64).abs() < 0.08,
        "correlation {}",
        cross / n as f64
    );
    // An invisible point errs before noise: no sampling, no NaN.
    assert!(matches!(
        pair.project_noisy(DVec3::new(5.0, 0.0, 0.0), 0.1, &mut rng),
        Err(StereoError::Left(ProjectionError::BehindCamera { .. }))
    ));
}

#[test]
fn default_pair_sees_the_work_space() {
    let pair = StereoPair::paper_default();
    assert_eq!(pair.sees_box(WS_MIN, WS_MAX, 11), Ok(()));
    // The box's image extent on each retina (grid of 21^3 points): it must
    // fill a fair part of the retina (resolution) but stay inside it.
    let n = 21;
    let mut lo = [f64::INFINITY; 4];
    let mut hi = [f64::NEG_INFINITY; 4];
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let t = DVec3::new(i as f64, j as f64, k as f64) / (n - 1) as f64;
                let u = pair.project(WS_MIN + (WS_MAX - WS_MIN) * t).unwrap();
                for c in 0..4 {
                    lo[c] = lo[c].min(u[c]);
                    hi[c] = hi[c].max(u[c]);
                }
            }
        }
    }
    for c in 0..4 {
        assert!(
            lo[c] > -0.6 && hi[c] < 0.6,
            "coordinate {c}: [{}, {}]",
            lo[c],
            hi[c]
        );
        assert!(
            hi[c] - lo[c] > 0.2,
            "coordinate {c}: [{}, {}]",
            lo[c],
            hi[c]
        );
    }
    // Mirror symmetry about y = 0: u1(x, y, z) = -u2(x, -y, z), v1 = v2.
    let p = DVec3::new(0.4, 0.2, 0.15);
    let a = pair.project(p).unwrap();
    let b = pair.project(DVec3::new(p.x, -p.y, p.z)).unwrap();
    assert!(
        (a[0] + b[2]).abs() < EPS && (a[1] - b[3]).abs() < EPS,
        "{a:?} {b:?}"
    );
    // The left camera is at y < 0 and sees +y to its right.
    assert!(pair.left.position().y < 0.0 && pair.left.right().y > 0.0);
    // A box that sticks out of the view fails, naming a point.
    let big = WS_MAX + DVec3::new(0.0, 1.0, 0.0);
    assert!(pair.sees_box(WS_MIN, big, 3).is_err());
    assert!(!pair.sees(DVec3::new(0.5, 1.5, 0.1)));
    assert!(pair.sees(DVec3::new(0.5, 0.0, 0.1)));
}

fn unit_vector() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("not too short", |(x, y, z)| x * x + y * y + z * z > 0.01)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z).normalize())
}

fn point(range: f64) -> impl Strategy<Value = DVec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// A random valid camera: position, direction, up hint, focal length.
fn camera() -> impl Strategy<Value = Camera> {
    (
        point(10.0),
        unit_vector(),
        unit_vector(),
        0.05..20.0f64,
        0.01..5.0f64,
    )
        .prop_filter_map("up parallel to axis", |(pos, dir, up, f, dist)| {
            if dir.cross(up).length() < 1e-3 {
                return None;
            }
            Camera::look_at(pos, pos + dir * dist, up, f).ok()
        })
}

fn orthonormal(c: &Camera) -> bool {
    let (f, r, u) = (c.forward(), c.right(), c.up());
    let tol = 1e-12;
    (f.length() - 1.0).abs() < tol
        && (r.length() - 1.0).abs() < tol
        && (u.length() - 1.0).abs() < tol
        && f.dot(r).abs() < tol
        && f.dot(u).abs() < tol
        && r.dot(u).abs() < tol
        // x right, y up, z forward: right × up = -forward.
        && (r.cross(u) + f).length() < tol
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn project_errs_or_is_finite(c in camera(), p in point(1e3), scale in -300i32..300) {
        let p = p * 10f64.powi(scale);
        match c.project(p) {
            Ok(uv) => prop_assert!(uv.is_finite()),
            Err(ProjectionError::OutsideRetina { u, v }) => prop_assert!(u.is_finite() && v.is_finite()),
            Err(_) => {}
        }
    }

    #[test]
    fn point_in_camera_frame_projects_to_f_a_over_depth(
        c in camera(), depth in 0.01..50.0f64, a in -20.0..20.0f64, b in -20.0..20.0f64,
    ) {
        let p = c.position() + c.forward() * depth + c.right() * a + c.up() * b;
        let uv = c.project(p).unwrap();
        let f = c.focal_length();
        let want = DVec2::new(f * a / depth, f * b / depth);
        let tol = 1e-9 * (1.0 + want.length()) * (1.0 + c.position().length());
        prop_assert!(close2(uv, want, tol), "{uv} vs {want}");
        // And the camera frame is exactly (a, b, depth).
        let q = c.to_camera_frame(p);
        prop_assert!((q - DVec3::new(a, b, depth)).length() < 1e-9 * (1.0 + p.length()));
    }

    #[test]
    fn small_random_rotations_keep_the_frame_orthonormal(
        c in camera(), axis in unit_vector(), angle in -0.2..0.2f64, t in point(0.1),
        steps in 1usize..20,
    ) {
        prop_assert!(orthonormal(&c));
        let mut cam = c.clone();
        for _ in 0..steps {
            cam = cam.perturbed(axis, angle, t).unwrap();
            prop_assert!(orthonormal(&cam));
        }
        prop_assert_eq!(cam.focal_length(), c.focal_length());
        prop_assert_eq!(Camera::new(&cam.description()).unwrap(), cam.clone());
        // The centre moved by exactly the summed translations (rotation is about it).
        let moved = c.position() + t * steps as f64;
        prop_assert!((cam.position() - moved).length() < 1e-9 * (1.0 + moved.length()));
    }

    #[test]
    fn rotation_preserves_relative_geometry(c in camera(), axis in unit_vector(), angle in -3.0..3.0f64) {
        // Rotating the camera and the world point together leaves the image unchanged.
        let r = c.perturbed(axis, angle, DVec3::ZERO).unwrap();
        let rot = glam::DQuat::from_axis_angle(axis, angle);
        let p = c.position() + c.forward() * 2.0 + c.right() * 0.3 - c.up() * 0.2;
        let p_rot = c.position() + rot * (p - c.position());
        let (a, b) = (c.project(p).unwrap(), r.project(p_rot).unwrap());
        prop_assert!(close2(a, b, 1e-9 * (1.0 + a.length()) * (1.0 + c.position().length())), "{a} vs {b}");
    }
}
