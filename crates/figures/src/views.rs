//! The side and top views of Figs. 1 and 3, in metres: bounds, the equal-aspect axis ranges,
//! and drawing the work-space box, the arm and the cameras.

use std::ops::Range;

use glam::DVec3;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::axes::fmt_metres;
use crate::style::{
    ARM_COLOUR, BOX_COLOUR, CAMERA_COLOUR, DESC_SIZE, FONT, GRID_LIGHT, LEGEND_SIZE, POSTURE_FIRST,
    POSTURE_LAST, TICK_SIZE, TRAIL_COLOUR, mix,
};
use crate::{Area, DrawError};

/// What Fig. 1 shows: the arm, its cameras and the work space, as drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// One posture's points `[base, shoulder, joints..., end effector]` in metres.
    pub arm: Vec<DVec3>,
    /// Cameras: name, position and the point the optical axis goes through (metres).
    pub cameras: Vec<(String, DVec3, DVec3)>,
    /// The work-space box as (min corner, max corner), metres.
    pub work_space: (DVec3, DVec3),
}

pub(crate) type GeoChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// An axis-aligned box in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bounds {
    pub(crate) min: DVec3,
    pub(crate) max: DVec3,
}

impl Bounds {
    pub(crate) fn point(p: DVec3) -> Self {
        Self { min: p, max: p }
    }

    pub(crate) fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Grown on every side by `fraction` of the largest extent (never by less than 1 cm).
    pub(crate) fn padded(&self, fraction: f64) -> Self {
        let pad = (fraction * (self.max - self.min).max_element()).max(0.01);
        Self {
            min: self.min - DVec3::splat(pad),
            max: self.max + DVec3::splat(pad),
        }
    }
}

/// Margins and label areas of every geometric chart (the equal-aspect ranges depend on them).
pub(crate) fn geo_layout<'a, 'b>(area: &'a Area<'b>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(10)
        .margin_right(22)
        .x_label_area_size(54)
        .y_label_area_size(72);
    builder
}

pub(crate) fn geo_chart<'a, 'b>(
    area: &'a Area<'b>,
    x: Range<f64>,
    y: Range<f64>,
    y_desc: &str,
) -> Result<GeoChart<'a, 'b>, DrawError> {
    let mut chart = geo_layout(area).build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc(y_desc)
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| fmt_metres(*v))
        .y_label_formatter(&|v| fmt_metres(*v))
        .label_style((FONT, TICK_SIZE))
        .axis_desc_style((FONT, DESC_SIZE))
        .bold_line_style(GRID_LIGHT)
        .light_line_style(TRANSPARENT)
        .draw()?;
    Ok(chart)
}

/// The pixel size of a geometric chart's plot in `area`: it depends only on the area and the
/// label layout, so a throw-away chart tells it.
pub(crate) fn plot_size(area: &Area<'_>) -> Result<(f64, f64), DrawError> {
    let probe = geo_layout(area).build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    let (w, h) = probe.plotting_area().dim_in_pixel();
    Ok((f64::from(w.max(1)), f64::from(h.max(1))))
}

/// Axis ranges `[x, z, y]` holding `bounds`, with one metre the same number of pixels on every
/// axis of both views (`side` shows x-z, `top` shows x-y; x is shared).
pub(crate) fn equal_aspect(
    bounds: &Bounds,
    side: &Area<'_>,
    top: &Area<'_>,
) -> Result<[Range<f64>; 3], DrawError> {
    let ((w_side, h_side), (w_top, h_top)) = (plot_size(side)?, plot_size(top)?);
    let span = bounds.max - bounds.min;
    let width = w_side.min(w_top);
    let metres_per_pixel = (span.x / width).max(span.z / h_side).max(span.y / h_top);
    let centred = |lo: f64, hi: f64, pixels: f64| {
        let (mid, half) = (0.5 * (lo + hi), 0.5 * metres_per_pixel * pixels);
        mid - half..mid + half
    };
    Ok([
        centred(bounds.min.x, bounds.max.x, width),
        centred(bounds.min.z, bounds.max.z, h_side),
        centred(bounds.min.y, bounds.max.y, h_top),
    ])
}

pub(crate) fn draw_box(
    chart: &mut GeoChart<'_, '_>,
    (min, max): (DVec3, DVec3),
    project: impl Fn(DVec3) -> (f64, f64),
) -> Result<(), DrawError> {
    let (a, b) = (project(min), project(max));
    chart.draw_series([
        Rectangle::new([a, b], BOX_COLOUR.mix(0.08).filled()),
        Rectangle::new([a, b], BOX_COLOUR.stroke_width(2)),
    ])?;
    Ok(())
}

pub(crate) fn draw_postures(
    chart: &mut GeoChart<'_, '_>,
    postures: &[Vec<DVec3>],
    project: impl Fn(DVec3) -> (f64, f64),
) -> Result<(), DrawError> {
    let last = postures.len().saturating_sub(1).max(1) as f64;
    for (k, posture) in postures.iter().enumerate() {
        let colour = mix(POSTURE_FIRST, POSTURE_LAST, k as f64 / last);
        let points: Vec<_> = posture.iter().map(|p| project(*p)).collect();
        chart.draw_series(std::iter::once(PathElement::new(
            points.clone(),
            colour.stroke_width(1),
        )))?;
        chart.draw_series(points.iter().map(|p| Circle::new(*p, 2, colour.filled())))?;
    }
    let trail: Vec<_> = postures
        .iter()
        .filter_map(|p| p.last())
        .map(|p| project(*p))
        .collect();
    chart.draw_series(LineSeries::new(trail, TRAIL_COLOUR.stroke_width(2)))?;
    let bases = postures
        .iter()
        .filter_map(|p| p.first())
        .map(|p| project(*p));
    chart.draw_series(bases.map(|p| EmptyElement::at(p) + base_square()))?;
    Ok(())
}

/// The arm's base: a black square, the same size at any scale (pixel offsets).
fn base_square() -> Rectangle<(i32, i32)> {
    Rectangle::new([(-5, -5), (5, 5)], BLACK.filled())
}

pub(crate) fn draw_scene_view(
    chart: &mut GeoChart<'_, '_>,
    scene: &Scene,
    project: impl Fn(DVec3) -> (f64, f64),
) -> Result<(), DrawError> {
    draw_box(chart, scene.work_space, &project)?;
    for (_, position, look_at) in &scene.cameras {
        chart.draw_series(DashedLineSeries::new(
            [project(*position), project(*look_at)],
            8,
            5,
            CAMERA_COLOUR.stroke_width(2),
        ))?;
        chart.draw_series(std::iter::once(Cross::new(
            project(*look_at),
            5,
            CAMERA_COLOUR.stroke_width(2),
        )))?;
    }
    let arm: Vec<_> = scene.arm.iter().map(|p| project(*p)).collect();
    chart.draw_series(std::iter::once(PathElement::new(
        arm.clone(),
        ARM_COLOUR.stroke_width(4),
    )))?;
    chart.draw_series(arm.iter().map(|p| Circle::new(*p, 4, WHITE.filled())))?;
    chart.draw_series(
        arm.iter()
            .map(|p| Circle::new(*p, 4, ARM_COLOUR.stroke_width(2))),
    )?;
    if let Some(tip) = arm.last() {
        chart.draw_series(std::iter::once(Circle::new(*tip, 5, ARM_COLOUR.filled())))?;
    }
    chart.draw_series(arm.first().map(|p| EmptyElement::at(*p) + base_square()))?;

    // Camera markers with their names; a name that would land on an earlier one moves down.
    let mut placed: Vec<(i32, i32)> = Vec::new();
    for (name, position, _) in &scene.cameras {
        let at = project(*position);
        let (px, mut py) = chart.backend_coord(&at);
        let mut dy = 0;
        while placed
            .iter()
            .any(|(qx, qy)| (qx - px).abs() < 90 && (qy - py).abs() < 18)
        {
            dy += 18;
            py += 18;
        }
        placed.push((px, py));
        let style = (FONT, LEGEND_SIZE)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Right, VPos::Center));
        // Cameras stand at the edge of the scene: their names go to the left, inside the plot.
        chart.draw_series(std::iter::once(
            EmptyElement::at(at)
                + TriangleMarker::new((0, 0), 8, CAMERA_COLOUR.filled())
                + Text::new(name.clone(), (-12, dy - 14), style),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_gives_the_same_metres_per_pixel_on_every_axis() {
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (1000, 450)).into_drawing_area();
        let cells = root.split_evenly((1, 2));
        let bounds = Bounds {
            min: DVec3::new(0.0, -1.0, 0.0),
            max: DVec3::new(0.8, 1.0, 0.4),
        };
        let [x, z, y] = equal_aspect(&bounds, &cells[0], &cells[1]).unwrap();
        let chart = geo_layout(&cells[0])
            .build_cartesian_2d(x.clone(), z.clone())
            .unwrap();
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let (sx, sz) = (
            (x.end - x.start) / f64::from(w),
            (z.end - z.start) / f64::from(h),
        );
        let sy = (y.end - y.start) / f64::from(h);
        assert!(
            (sx - sz).abs() < 1e-12 && (sx - sy).abs() < 1e-12,
            "{sx} {sz} {sy}"
        );
        // The ranges hold the bounds.
        assert!(
            x.start <= 0.0
                && x.end >= 0.8
                && y.start <= -1.0
                && y.end >= 1.0
                && z.start <= 0.0
                && z.end >= 0.4
        );
    }
}
