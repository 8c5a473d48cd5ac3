//! The lattice unfolding (fig. 9): a Kohonen map's lattice drawn where its neurons point, at a
//! few moments of a run: in both camera images (the neurons' `w`) and in space (the end points
//! of their gross moves), one column per moment.

use std::ops::Range;

use glam::DVec3;
use plotters::prelude::*;

use crate::axes::fmt_number;
use crate::error::{FigureError, check_value, empty};
use crate::legend::{Glyph, draw_legend, legend_height};
use crate::render;
use crate::style::{BOX_COLOUR, FONT, GRID_LIGHT, PALETTE, TICK_SIZE, TITLE_SIZE};
use crate::views::{Bounds, draw_box, equal_aspect, geo_chart, geo_layout, plot_size};
use crate::{Area, DrawError};

/// One moment of a run for [`unfolding`].
#[derive(Debug, Clone, PartialEq)]
pub struct UnfoldingStage {
    /// The column's title, e.g. `after 200 trials`.
    pub title: String,
    /// Per neuron, its `w = (u1, v1, u2, v2)`: where it points in camera 1 and camera 2.
    pub w: Vec<[f64; 4]>,
    /// Per neuron, the end point of its gross move (metres).
    pub gross_end: Vec<DVec3>,
}

/// A line of the lattice: the neurons along one lattice axis, the others fixed, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeLine {
    /// The lattice axis the line runs along (an index into [`Unfolding::axis_labels`]).
    pub axis: usize,
    /// The neurons on the line, in lattice order (indices into the stages' lists).
    pub nodes: Vec<usize>,
}

/// What fig. 9 shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Unfolding {
    /// The moments, one column each, in the order given.
    pub stages: Vec<UnfoldingStage>,
    /// The lattice's lines (drawn as polylines through the neurons' points).
    pub lines: Vec<LatticeLine>,
    /// The legend entry of each lattice axis, e.g. `lattice axis 1 (7 neurons)`.
    pub axis_labels: Vec<String>,
    /// The work-space box as (min corner, max corner), metres.
    pub work_space: (DVec3, DVec3),
    /// The work space's outline in camera 1 and camera 2: segments `[(u, v), (u, v)]`.
    pub outlines: [Vec<[(f64, f64); 2]>; 2],
}

/// Pixels of one panel.
const CELL: (u32, u32) = (400, 350);

/// The colour of lattice axis `axis` (never the work space's green).
fn axis_colour(axis: usize) -> RGBColor {
    const AXES: [usize; 6] = [0, 1, 3, 4, 5, 6];
    PALETTE[AXES[axis % AXES.len()]]
}

/// Fig. 9: the lattice unfolding. One column per stage; the rows are camera 1's image (`u1`,
/// `v1`), camera 2's image (`u2`, `v2`), each with the work space's outline, then the gross
/// moves' end points in a side view (x-z) and a top view (x-y) with the work-space box. Lattice
/// lines are coloured by their axis. Every column shares the axis ranges of its row; camera
/// images and the two views keep one unit the same length on both axes. 400 x 350 pixels per
/// panel and a legend strip.
///
/// # Errors
/// [`FigureError::Empty`] for no stages, no lines, a line without nodes or no neurons;
/// [`FigureError::WrongCount`] when a stage's `w` or `gross_end` has not one element per neuron
/// (the first stage's `w` sets the count); [`FigureError::OutOfRange`] for a line's neuron or
/// axis that does not exist; [`FigureError::NonFinite`] for a NaN or infinite number;
/// [`FigureError::InvertedBox`] when `work_space` is not (min, max); [`FigureError::Draw`]
/// when plotters fails.
pub fn unfolding(u: &Unfolding) -> Result<String, FigureError> {
    let (space, images) = checked_extents(u)?;
    let n = u.stages.len() as u32;
    let width = CELL.0 * n;
    let legend = legend_entries(u);
    let strip = legend_height(&legend, width);
    let size = (width, 4 * CELL.1 + strip);
    render("the lattice unfolding", size, |root| {
        let (body, strip) = root.split_vertically(4 * CELL.1);
        let areas = panels(u, &body)?;
        let [x, z, y] = equal_aspect(&space, &areas[2][0], &areas[3][0])?;
        draw_cameras(u, &areas, &images)?;
        draw_views(u, (&areas[2], &areas[3]), [&x, &z, &y])?;
        draw_legend(&strip, &legend)
    })
}

/// Checks the data (the errors of [`unfolding`]) and returns what the panels must hold,
/// padded: the work space with the gross moves' end points, and each camera's image of the
/// lattice and the outline.
fn checked_extents(u: &Unfolding) -> Result<(Bounds, [Bounds2; 2]), FigureError> {
    let first = u.stages.first().ok_or_else(|| empty("stages"))?;
    let neurons = first.w.len();
    if neurons == 0 {
        return Err(empty("stages[0].w"));
    }
    let mut space = crate::geometry::check_box("work_space", u.work_space)?;
    let mut images = [Bounds2::EMPTY; 2];
    for (s, stage) in u.stages.iter().enumerate() {
        check_stage(s, stage, neurons, &mut images)?;
        for (k, p) in stage.gross_end.iter().enumerate() {
            let what = format!("stages[{s}].gross_end[{k}]");
            let point = crate::geometry::check_points(&what, &[*p])?;
            // The initial map's end points spread over the arm's whole reach: its panels are
            // cut to the later maps' extent (all stages' when there is one).
            if s > 0 || u.stages.len() == 1 {
                space = space.union(&point);
            }
        }
    }
    check_outlines(&u.outlines, &mut images)?;
    check_lines(u, neurons)?;
    Ok((space.padded(0.05), images.map(|b| b.padded(0.05))))
}

/// Checks stage `s`: one `w` and one gross move per neuron, every `w` finite. Its `w` widen
/// the camera images.
fn check_stage(
    s: usize,
    stage: &UnfoldingStage,
    neurons: usize,
    images: &mut [Bounds2; 2],
) -> Result<(), FigureError> {
    for (field, found) in [("w", stage.w.len()), ("gross_end", stage.gross_end.len())] {
        if found != neurons {
            return Err(FigureError::WrongCount {
                what: format!("stages[{s}].{field}"),
                expected: neurons,
                found,
                per: "neuron",
            });
        }
    }
    for (k, w) in stage.w.iter().enumerate() {
        for (i, v) in w.iter().enumerate() {
            check_value(|| format!("stages[{s}].w[{k}][{i}]"), *v)?;
        }
        images[0].add((w[0], w[1]));
        images[1].add((w[2], w[3]));
    }
    Ok(())
}

/// Checks the work space's outline in each camera; it widens that camera's image.
fn check_outlines(
    outlines: &[Vec<[(f64, f64); 2]>; 2],
    images: &mut [Bounds2; 2],
) -> Result<(), FigureError> {
    for (c, outline) in outlines.iter().enumerate() {
        for (k, seg) in outline.iter().enumerate() {
            for (e, (a, b)) in seg.iter().enumerate() {
                check_value(|| format!("outlines[{c}][{k}][{e}].0"), *a)?;
                check_value(|| format!("outlines[{c}][{k}][{e}].1"), *b)?;
                images[c].add((*a, *b));
            }
        }
    }
    Ok(())
}

/// Checks the lattice's lines: at least one, each with neurons that exist and an axis that
/// has a label.
fn check_lines(u: &Unfolding, neurons: usize) -> Result<(), FigureError> {
    if u.lines.is_empty() {
        return Err(empty("lines"));
    }
    for (l, line) in u.lines.iter().enumerate() {
        if line.nodes.is_empty() {
            return Err(empty(format!("lines[{l}].nodes")));
        }
        if line.axis >= u.axis_labels.len() {
            return Err(FigureError::OutOfRange {
                what: format!("lines[{l}].axis"),
                value: line.axis as f64,
                expected: format!("below {} (one label per axis)", u.axis_labels.len()),
            });
        }
        if let Some((k, &n)) = line.nodes.iter().enumerate().find(|(_, n)| **n >= neurons) {
            return Err(FigureError::OutOfRange {
                what: format!("lines[{l}].nodes[{k}]"),
                value: n as f64,
                expected: format!("below {neurons} (one per neuron)"),
            });
        }
    }
    Ok(())
}

/// The legend: each lattice axis's colour, then the work space.
fn legend_entries(u: &Unfolding) -> Vec<(Glyph, &str)> {
    let mut legend: Vec<(Glyph, &str)> = u
        .axis_labels
        .iter()
        .enumerate()
        .map(|(a, label)| (Glyph::Line(axis_colour(a)), label.as_str()))
        .collect();
    legend.push((
        Glyph::Box(BOX_COLOUR),
        "work space (its outline in the camera images)",
    ));
    legend
}

/// The panels, titled: one row per view (camera 1, camera 2, side, top), one column per stage.
fn panels<'b>(u: &Unfolding, body: &Area<'b>) -> Result<[Vec<Area<'b>>; 4], DrawError> {
    const VIEWS: [&str; 4] = ["camera 1", "camera 2", "side (x-z)", "top (x-y)"];
    let n = u.stages.len();
    let cells = body.split_evenly((4, n));
    let mut areas: [Vec<Area<'b>>; 4] = Default::default();
    for (s, stage) in u.stages.iter().enumerate() {
        for (row, what) in VIEWS.into_iter().enumerate() {
            let title = format!("{}: {what}", stage.title);
            areas[row].push(cells[row * n + s].titled(&title, (FONT, TITLE_SIZE))?);
        }
    }
    Ok(areas)
}

/// The two camera rows: the work space's outline and the lattice where the neurons' `w`
/// point, every column at its row's ranges.
fn draw_cameras(
    u: &Unfolding,
    areas: &[Vec<Area<'_>>; 4],
    images: &[Bounds2; 2],
) -> Result<(), DrawError> {
    for c in 0..2 {
        let (ur, vr) = images[c].equal_aspect(plot_size(&areas[c][0])?);
        for (s, stage) in u.stages.iter().enumerate() {
            let mut chart = image_chart(&areas[c][s], ur.clone(), vr.clone(), c + 1)?;
            chart.draw_series(
                u.outlines[c]
                    .iter()
                    .map(|seg| PathElement::new(seg.to_vec(), BOX_COLOUR.stroke_width(2))),
            )?;
            draw_lines(&mut chart, &u.lines, |k| {
                let w = stage.w[k];
                (w[2 * c], w[2 * c + 1])
            })?;
        }
    }
    Ok(())
}

/// The side and top rows: the work-space box and the lattice at the gross moves' end points,
/// cut at the panels' edges (the ranges `[x, z, y]`).
fn draw_views(
    u: &Unfolding,
    (side, top): (&[Area<'_>], &[Area<'_>]),
    [x, z, y]: [&Range<f64>; 3],
) -> Result<(), DrawError> {
    for (s, stage) in u.stages.iter().enumerate() {
        let mut chart = geo_chart(&side[s], x.clone(), z.clone(), "z (m)")?;
        draw_box(&mut chart, u.work_space, |p| (p.x, p.z))?;
        let at = |k: usize| (stage.gross_end[k].x, stage.gross_end[k].z);
        draw_clipped(&mut chart, &u.lines, at, (x, z))?;
        let mut chart = geo_chart(&top[s], x.clone(), y.clone(), "y (m)")?;
        draw_box(&mut chart, u.work_space, |p| (p.x, p.y))?;
        let at = |k: usize| (stage.gross_end[k].x, stage.gross_end[k].y);
        draw_clipped(&mut chart, &u.lines, at, (x, y))?;
    }
    Ok(())
}

type Chart2d<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A camera image's chart: `u` to the right, `v` up, in retina units.
fn image_chart<'a, 'b>(
    area: &'a Area<'b>,
    u: Range<f64>,
    v: Range<f64>,
    camera: usize,
) -> Result<Chart2d<'a, 'b>, DrawError> {
    let mut chart = geo_layout(area).build_cartesian_2d(u, v)?;
    chart
        .configure_mesh()
        .x_desc(format!("u{camera}"))
        .y_desc(format!("v{camera}"))
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, TICK_SIZE))
        .axis_desc_style((FONT, crate::style::DESC_SIZE))
        .bold_line_style(GRID_LIGHT)
        .light_line_style(TRANSPARENT)
        .draw()?;
    Ok(chart)
}

/// A tick label: a value within rounding of 0 is 0.
fn tick(v: f64) -> String {
    fmt_number(if v.abs() < 1e-9 { 0.0 } else { v })
}

/// The lattice's lines through the neurons' points `at(k)`, the axis with most neurons last
/// (on top).
fn draw_lines(
    chart: &mut Chart2d<'_, '_>,
    lines: &[LatticeLine],
    at: impl Fn(usize) -> (f64, f64),
) -> Result<(), DrawError> {
    chart.draw_series(lines.iter().map(|line| {
        PathElement::new(
            line.nodes.iter().map(|&k| at(k)).collect::<Vec<_>>(),
            axis_colour(line.axis).stroke_width(1),
        )
    }))?;
    Ok(())
}

/// [`draw_lines`], each line cut where it leaves the panel's `ranges`.
fn draw_clipped(
    chart: &mut Chart2d<'_, '_>,
    lines: &[LatticeLine],
    at: impl Fn(usize) -> (f64, f64),
    ranges: (&Range<f64>, &Range<f64>),
) -> Result<(), DrawError> {
    for line in lines {
        let points: Vec<_> = line.nodes.iter().map(|&k| at(k)).collect();
        let colour = axis_colour(line.axis).stroke_width(1);
        chart.draw_series(
            clip_polyline(&points, ranges)
                .into_iter()
                .map(|run| PathElement::new(run, colour)),
        )?;
    }
    Ok(())
}

/// The parts of a polyline inside the rectangle `x` by `y` (Liang-Barsky, segment by segment).
fn clip_polyline(
    points: &[(f64, f64)],
    (x, y): (&Range<f64>, &Range<f64>),
) -> Vec<Vec<(f64, f64)>> {
    let clip = |a: (f64, f64), b: (f64, f64)| -> Option<((f64, f64), (f64, f64))> {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - x.start),
            (dx, x.end - a.0),
            (-dy, a.1 - y.start),
            (dy, y.end - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        (t0 <= t1).then(|| {
            let lerp = |t: f64| (a.0 + t * dx, a.1 + t * dy);
            (lerp(t0), lerp(t1))
        })
    };
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for pair in points.windows(2) {
        match clip(pair[0], pair[1]) {
            Some((p, q)) => {
                if current.last() != Some(&p) {
                    if current.len() > 1 {
                        runs.push(std::mem::take(&mut current));
                    }
                    current = vec![p];
                }
                current.push(q);
            }
            None => {
                if current.len() > 1 {
                    runs.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() > 1 {
        runs.push(current);
    }
    runs
}

/// A 2-D box in a camera image.
#[derive(Clone, Copy)]
struct Bounds2 {
    lo: (f64, f64),
    hi: (f64, f64),
}

impl Bounds2 {
    const EMPTY: Bounds2 = Bounds2 {
        lo: (f64::INFINITY, f64::INFINITY),
        hi: (f64::NEG_INFINITY, f64::NEG_INFINITY),
    };

    fn add(&mut self, (a, b): (f64, f64)) {
        self.lo = (self.lo.0.min(a), self.lo.1.min(b));
        self.hi = (self.hi.0.max(a), self.hi.1.max(b));
    }

    /// Grown on every side by `fraction` of the larger extent (a box of no extent by 1).
    fn padded(self, fraction: f64) -> Bounds2 {
        let extent = (self.hi.0 - self.lo.0).max(self.hi.1 - self.lo.1);
        let pad = if extent > 0.0 { fraction * extent } else { 1.0 };
        Bounds2 {
            lo: (self.lo.0 - pad, self.lo.1 - pad),
            hi: (self.hi.0 + pad, self.hi.1 + pad),
        }
    }

    /// Ranges holding the box with one unit the same number of pixels on both axes of a plot
    /// of `(width, height)` pixels.
    fn equal_aspect(&self, (w, h): (f64, f64)) -> (Range<f64>, Range<f64>) {
        let per_pixel = ((self.hi.0 - self.lo.0) / w).max((self.hi.1 - self.lo.1) / h);
        let centred = |lo: f64, hi: f64, pixels: f64| {
            let (mid, half) = (0.5 * (lo + hi), 0.5 * per_pixel * pixels);
            mid - half..mid + half
        };
        (
            centred(self.lo.0, self.hi.0, w),
            centred(self.lo.1, self.hi.1, h),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_data::check_svg;

    /// A 3 x 2 lattice, at two moments: tangled, then ordered.
    fn data() -> Unfolding {
        let ordered: Vec<(f64, f64)> = (0..6)
            .map(|k| ((k % 3) as f64 * 0.1, (k / 3) as f64 * 0.1))
            .collect();
        let stage = |title: &str, tangle: f64| UnfoldingStage {
            title: title.into(),
            w: ordered
                .iter()
                .enumerate()
                .map(|(k, &(a, b))| {
                    let t = tangle * ((k * 7 % 6) as f64 * 0.05);
                    [a + t, b - t, a - 0.5, b + t]
                })
                .collect(),
            gross_end: ordered
                .iter()
                .map(|&(a, b)| DVec3::new(0.4 + a, b - 0.1, 0.1 + tangle * a))
                .collect(),
        };
        Unfolding {
            stages: vec![stage("initial", 1.0), stage("after 200 trials", 0.0)],
            lines: vec![
                LatticeLine {
                    axis: 0,
                    nodes: vec![0, 1, 2],
                },
                LatticeLine {
                    axis: 0,
                    nodes: vec![3, 4, 5],
                },
                LatticeLine {
                    axis: 1,
                    nodes: vec![0, 3],
                },
            ],
            axis_labels: vec!["axis 1 (3 neurons)".into(), "axis 2 (2 neurons)".into()],
            work_space: (DVec3::new(0.35, -0.2, 0.0), DVec3::new(0.7, 0.2, 0.2)),
            outlines: [
                vec![[(0.0, 0.0), (0.3, 0.0)], [(0.3, 0.0), (0.3, 0.2)]],
                vec![[(-0.5, 0.0), (-0.2, 0.1)]],
            ],
        }
    }

    #[test]
    fn unfolding_draws_a_column_per_stage_and_four_rows() {
        let svg = unfolding(&data()).unwrap();
        check_svg(&svg);
        for text in [
            "initial: camera 1",
            "after 200 trials: camera 2",
            "initial: side (x-z)",
            "after 200 trials: top (x-y)",
            "axis 2 (2 neurons)",
            "work space",
            "u2",
            "v1",
        ] {
            assert!(svg.contains(text), "missing {text:?}");
        }
        assert!(svg.contains(r#"width="800""#));
        // One polyline per lattice line in each of the 8 panels, besides the outlines.
        let blue = format!(
            "stroke=\"#{:02X}{:02X}{:02X}\"",
            PALETTE[0].0, PALETTE[0].1, PALETTE[0].2
        );
        assert_eq!(
            svg.matches(&blue).count(),
            2 * 8 + 1,
            "two axis-1 lines per panel"
        );
        assert_eq!(unfolding(&data()).unwrap(), svg, "same data, same bytes");
    }

    #[test]
    fn polylines_are_cut_at_the_panel_edges() {
        let (x, y) = (0.0..1.0, 0.0..1.0);
        let runs = clip_polyline(
            &[(0.5, 0.5), (1.5, 0.5), (1.5, 0.7), (0.5, 0.7), (0.2, 0.2)],
            (&x, &y),
        );
        assert_eq!(
            runs,
            vec![
                vec![(0.5, 0.5), (1.0, 0.5)],
                vec![(1.0, 0.7), (0.5, 0.7), (0.2, 0.2)]
            ]
        );
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 2.0)], (&x, &y)).is_empty());
    }

    #[test]
    fn unfolding_rejects_bad_input() {
        let with = |edit: &dyn Fn(&mut Unfolding)| {
            let mut u = data();
            edit(&mut u);
            unfolding(&u).unwrap_err()
        };
        let e = with(&|u| u.stages.clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "stages"),
            "{e}"
        );
        let e = with(&|u| {
            u.stages[1].gross_end.pop();
        });
        assert!(
            matches!(&e, FigureError::WrongCount { what, expected: 6, found: 5, .. } if what == "stages[1].gross_end"),
            "{e}"
        );
        let e = with(&|u| u.stages[1].w[2][3] = f64::NAN);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "stages[1].w[2][3]"),
            "{e}"
        );
        let e = with(&|u| u.lines[2].nodes[1] = 6);
        assert!(
            matches!(&e, FigureError::OutOfRange { what, .. } if what == "lines[2].nodes[1]"),
            "{e}"
        );
        let e = with(&|u| u.lines[0].axis = 2);
        assert!(
            matches!(&e, FigureError::OutOfRange { what, .. } if what == "lines[0].axis"),
            "{e}"
        );
        let e = with(&|u| u.outlines[1][0][1].0 = f64::INFINITY);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "outlines[1][0][1].0"),
            "{e}"
        );
        let e = with(&|u| std::mem::swap(&mut u.work_space.0, &mut u.work_space.1));
        assert!(matches!(&e, FigureError::InvertedBox { .. }), "{e}");
    }
}
