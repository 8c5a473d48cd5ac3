//! Figs. 1 and 3: the setup, and the posture paths, in side and top view.

use glam::DVec3;

use crate::error::{FigureError, check_value, empty};
use crate::legend::{Glyph, draw_legend, legend_height};
use crate::render;
use crate::style::{
    BOX_COLOUR, CAMERA_COLOUR, FONT, POSTURE_FIRST, POSTURE_LAST, TITLE_SIZE, TRAIL_COLOUR,
};
use crate::views::{
    Bounds, Scene, draw_box, draw_postures, draw_scene_view, equal_aspect, geo_chart,
};

/// One stage of a stroboscopic posture path.
#[derive(Debug, Clone, PartialEq)]
pub struct PostureStage {
    /// Column title, e.g. "initial", "trained", "pseudo-inverse".
    pub title: String,
    /// For each target along the path, the arm's points `[base, shoulder, joints..., end effector]`
    /// in metres.
    pub postures: Vec<Vec<DVec3>>,
}

/// Fig. 3: stroboscopic postures along a work-space diagonal, a column per stage (e.g. initial,
/// trained, pseudo-inverse), side view (x-z) on top, top view (x-y) below, the work-space box
/// outline in each. All columns share the axis ranges, and metres have the same length on both
/// axes. 400 x 800 pixels per column.
///
/// # Errors
/// [`FigureError::Empty`] for no stages, a stage without postures or an empty posture;
/// [`FigureError::NonFinite`] for a NaN or infinite coordinate; [`FigureError::InvertedBox`]
/// when `work_space` is not (min, max); [`FigureError::Draw`] when plotters fails.
pub fn posture_paths(
    stages: &[PostureStage],
    work_space: (DVec3, DVec3),
) -> Result<String, FigureError> {
    if stages.is_empty() {
        return Err(empty("stages"));
    }
    let mut bounds = check_box("work_space", work_space)?;
    for (s, stage) in stages.iter().enumerate() {
        if stage.postures.is_empty() {
            return Err(empty(format!("stages[{s}].postures")));
        }
        for (k, posture) in stage.postures.iter().enumerate() {
            let what = format!("stages[{s}].postures[{k}]");
            bounds = bounds.union(&check_points(&what, posture)?);
        }
    }
    let bounds = bounds.padded(0.05);
    let n = stages.len();
    let size = (400 * n as u32, 800);
    let legend = [
        (Glyph::Line(POSTURE_FIRST), "first posture"),
        (Glyph::Line(POSTURE_LAST), "last posture"),
        (Glyph::Line(TRAIL_COLOUR), "end-effector path"),
        (Glyph::Base, "base"),
        (Glyph::Box(BOX_COLOUR), "work space"),
    ];
    let strip = legend_height(&legend, size.0);
    render("the posture paths", size, |root| {
        let (body, strip) = root.split_vertically(size.1 - strip);
        let cells = body.split_evenly((2, n));
        let mut side = Vec::with_capacity(n);
        let mut top = Vec::with_capacity(n);
        for (s, stage) in stages.iter().enumerate() {
            let title = |view| format!("{}: {view}", stage.title);
            side.push(cells[s].titled(&title("side view (x-z)"), (FONT, TITLE_SIZE))?);
            top.push(cells[n + s].titled(&title("top view (x-y)"), (FONT, TITLE_SIZE))?);
        }
        let [x, z, y] = equal_aspect(&bounds, &side[0], &top[0])?;
        for (s, stage) in stages.iter().enumerate() {
            let mut chart = geo_chart(&side[s], x.clone(), z.clone(), "z (m)")?;
            draw_box(&mut chart, work_space, |p| (p.x, p.z))?;
            draw_postures(&mut chart, &stage.postures, |p| (p.x, p.z))?;
            let mut chart = geo_chart(&top[s], x.clone(), y.clone(), "y (m)")?;
            draw_box(&mut chart, work_space, |p| (p.x, p.y))?;
            draw_postures(&mut chart, &stage.postures, |p| (p.x, p.y))?;
        }
        draw_legend(&strip, &legend)
    })
}

/// Fig. 1: the arm, the cameras (a marker and the optical axis to the look-at point) and the
/// work-space box, side view (x-z) and top view (x-y), 1000 x 450 pixels, equal aspect ratio.
///
/// # Errors
/// [`FigureError::Empty`] for an arm without points or no cameras; [`FigureError::NonFinite`]
/// for a NaN or infinite coordinate; [`FigureError::InvertedBox`] when `work_space` is not
/// (min, max); [`FigureError::Draw`] when plotters fails.
pub fn scene(scene: &Scene) -> Result<String, FigureError> {
    let mut bounds = check_points("scene.arm", &scene.arm)?;
    if scene.cameras.is_empty() {
        return Err(empty("scene.cameras"));
    }
    for (c, (_, position, look_at)) in scene.cameras.iter().enumerate() {
        check_point(&format!("scene.cameras[{c}].position"), *position)?;
        check_point(&format!("scene.cameras[{c}].look_at"), *look_at)?;
        bounds = bounds.union(&Bounds::point(*position).union(&Bounds::point(*look_at)));
    }
    bounds = bounds.union(&check_box("scene.work_space", scene.work_space)?);
    let bounds = bounds.padded(0.06);
    let size = (1000, 450);
    let legend = [
        (Glyph::Arm, "arm (base, joints, end effector)"),
        (Glyph::Camera, "camera"),
        (
            Glyph::Dashed(CAMERA_COLOUR),
            "optical axis to look-at point",
        ),
        (Glyph::Box(BOX_COLOUR), "work space"),
    ];
    let strip = legend_height(&legend, size.0);
    render("the scene", size, |root| {
        let (body, strip) = root.split_vertically(size.1 - strip);
        let cells = body.split_evenly((1, 2));
        let side = cells[0].titled("side view (x-z)", (FONT, TITLE_SIZE))?;
        let top = cells[1].titled("top view (x-y)", (FONT, TITLE_SIZE))?;
        let [x, z, y] = equal_aspect(&bounds, &side, &top)?;

        let mut chart = geo_chart(&side, x.clone(), z, "z (m)")?;
        draw_scene_view(&mut chart, scene, |p| (p.x, p.z))?;
        let mut chart = geo_chart(&top, x, y, "y (m)")?;
        draw_scene_view(&mut chart, scene, |p| (p.x, p.y))?;

        draw_legend(&strip, &legend)
    })
}

fn check_point(what: &str, p: DVec3) -> Result<(), FigureError> {
    for (axis, v) in ['x', 'y', 'z'].into_iter().zip(p.to_array()) {
        check_value(|| format!("{what}.{axis}"), v)?;
    }
    Ok(())
}

/// Checks a non-empty list of finite points and returns their bounds.
pub(crate) fn check_points(what: &str, points: &[DVec3]) -> Result<Bounds, FigureError> {
    let first = *points.first().ok_or_else(|| empty(what))?;
    let mut bounds = Bounds::point(first);
    for (j, p) in points.iter().enumerate() {
        check_point(&format!("{what}[{j}]"), *p)?;
        bounds = bounds.union(&Bounds::point(*p));
    }
    Ok(bounds)
}

pub(crate) fn check_box(what: &str, (min, max): (DVec3, DVec3)) -> Result<Bounds, FigureError> {
    check_point(&format!("{what}.min"), min)?;
    check_point(&format!("{what}.max"), max)?;
    for ((axis, lo), hi) in ['x', 'y', 'z']
        .into_iter()
        .zip(min.to_array())
        .zip(max.to_array())
    {
        if lo > hi {
            return Err(FigureError::InvertedBox {
                what: what.into(),
                axis,
                min: lo,
                max: hi,
            });
        }
    }
    Ok(Bounds { min, max })
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_data::{check_svg, stages, the_scene, work_space};

    #[test]
    fn posture_paths_draw_an_svg_with_a_column_per_stage() {
        let svg = posture_paths(&stages(), work_space()).unwrap();
        check_svg(&svg);
        for text in [
            "initial: side view (x-z)",
            "trained: top view (x-y)",
            "pseudo-inverse: side view",
            "work space",
        ] {
            assert!(svg.contains(text), "missing {text:?}");
        }
        assert!(svg.contains(r#"width="1200""#) && svg.contains(r#"height="800""#));
    }

    #[test]
    fn posture_paths_reject_bad_input() {
        let with = |edit: &dyn Fn(&mut Vec<PostureStage>)| {
            let mut s = stages();
            edit(&mut s);
            posture_paths(&s, work_space()).unwrap_err()
        };
        assert!(
            matches!(posture_paths(&[], work_space()), Err(FigureError::Empty { what }) if what == "stages")
        );
        let e = with(&|s| s[2].postures.clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "stages[2].postures"),
            "{e}"
        );
        let e = with(&|s| s[0].postures[4].clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "stages[0].postures[4]"),
            "{e}"
        );
        let e = with(&|s| s[1].postures[2][0].y = f64::NAN);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "stages[1].postures[2][0].y"),
            "{e}"
        );
        let (lo, hi) = work_space();
        let e = posture_paths(&stages(), (hi, lo)).unwrap_err();
        assert!(
            matches!(&e, FigureError::InvertedBox { what, axis: 'x', .. } if what == "work_space"),
            "{e}"
        );
        let e = posture_paths(&stages(), (lo, DVec3::new(1.0, f64::NAN, 1.0))).unwrap_err();
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "work_space.max.y"),
            "{e}"
        );
    }

    #[test]
    fn setup_draws_an_svg_with_cameras_and_views() {
        let svg = scene(&the_scene()).unwrap();
        check_svg(&svg);
        for text in [
            "side view (x-z)",
            "top view (x-y)",
            "left",
            "right",
            "optical axis",
        ] {
            assert!(svg.contains(text), "missing {text:?}");
        }
        assert!(svg.contains(r#"width="1000""#) && svg.contains(r#"height="450""#));
    }

    #[test]
    fn setup_rejects_bad_input() {
        let with = |edit: &dyn Fn(&mut Scene)| {
            let mut s = the_scene();
            edit(&mut s);
            scene(&s).unwrap_err()
        };
        let e = with(&|s| s.arm[1].z = f64::NAN);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "scene.arm[1].z"),
            "{e}"
        );
        let e = with(&|s| s.arm.clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "scene.arm"),
            "{e}"
        );
        let e = with(&|s| s.cameras.clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "scene.cameras"),
            "{e}"
        );
        let e = with(&|s| s.cameras[1].2.x = f64::NEG_INFINITY);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "scene.cameras[1].look_at.x"),
            "{e}"
        );
    }
}
