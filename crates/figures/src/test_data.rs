//! Input data shared by the tests of the figures.

use glam::DVec3;
use plotters::style::RGBColor;

use crate::{Band, CurvePanel, PostureStage, Scene};

/// A whole SVG document.
pub(crate) fn check_svg(svg: &str) {
    assert!(
        svg.starts_with("<svg"),
        "not an SVG: {}",
        &svg[..svg.len().min(80)]
    );
    assert!(svg.trim_end().ends_with("</svg>"));
}

pub(crate) fn band(label: &str, scale: f64) -> Band {
    let trials: Vec<f64> = (0..40).map(|k| 250.0 * k as f64).collect();
    let median: Vec<f64> = trials
        .iter()
        .map(|t| scale * (0.3 * (-t / 800.0).exp() + 0.003))
        .collect();
    Band {
        label: label.into(),
        p10: median.iter().map(|m| 0.7 * m).collect(),
        p90: median.iter().map(|m| 1.5 * m).collect(),
        trials,
        median,
    }
}

pub(crate) fn panels() -> Vec<CurvePanel> {
    vec![
        CurvePanel {
            title: "Error, tool pickup".into(),
            bands: vec![band("new rule", 1.0), band("old rule", 3.0)],
            markers: vec![(7000.0, "tool pickup".into())],
        },
        CurvePanel {
            title: "5 vs 3 links".into(),
            bands: vec![band("3 links", 2.0)],
            markers: vec![],
        },
    ]
}

/// A two-segment planar arm bending towards `t`, for posture tests.
pub(crate) fn posture(t: f64) -> Vec<DVec3> {
    vec![
        DVec3::ZERO,
        DVec3::new(0.0, 0.0, 0.3),
        DVec3::new(0.2, 0.1 * t, 0.45),
        DVec3::new(0.4 + 0.3 * t, -0.2 + 0.4 * t, 0.1 + 0.2 * t),
    ]
}

pub(crate) fn work_space() -> (DVec3, DVec3) {
    (DVec3::new(0.4, -0.2, 0.1), DVec3::new(0.7, 0.2, 0.3))
}

pub(crate) fn stages() -> Vec<PostureStage> {
    let path: Vec<_> = (0..10).map(|k| posture(k as f64 / 9.0)).collect();
    vec![
        PostureStage {
            title: "initial".into(),
            postures: path.clone(),
        },
        PostureStage {
            title: "trained".into(),
            postures: path.clone(),
        },
        PostureStage {
            title: "pseudo-inverse".into(),
            postures: path,
        },
    ]
}

pub(crate) fn the_scene() -> Scene {
    Scene {
        arm: posture(0.5),
        cameras: vec![
            (
                "left".into(),
                DVec3::new(0.1, 0.8, 1.0),
                DVec3::new(0.55, 0.0, 0.2),
            ),
            (
                "right".into(),
                DVec3::new(0.1, -0.8, 1.0),
                DVec3::new(0.55, 0.0, 0.2),
            ),
        ],
        work_space: work_space(),
    }
}

/// A colour as the SVG backend writes it.
pub(crate) fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}
