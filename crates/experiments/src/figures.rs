//! The figures of the reproduction, drawn as SVG from plain data.
//!
//! * Fig. 1, [`setup`]: the arm, the two cameras and the work space, side and top view.
//! * Fig. 2, [`learning_curves`]: positioning error versus trial, median over seeds with a
//!   shaded 10-90% band, logarithmic error axis, one panel per [`CurvePanel`].
//! * Fig. 3, [`posture_paths`]: stroboscopic postures along a work-space diagonal, one column
//!   per [`PostureStage`].
//! * [`sensitivity`]: a summary over seeds against multiples of parameters' defaults, one line
//!   per [`SensitivityRow`] (the ablation suite's sensitivity study).
//!
//! The module knows nothing about how the data was made: it draws numbers.
//!
//! Text is written as SVG `<text>` elements (plotters' SVG backend without its `ttf` or
//! `ab_glyph` feature), so neither building nor drawing needs a font file or a system font
//! library; whoever views the SVG supplies a sans-serif font. Label sizes are laid out from a
//! character-count estimate, with room to spare.
//!
//! Every figure is rendered in memory, written to `<path>.tmp` and renamed into place, so an
//! interrupted run never leaves a half-written figure under the final name.

use std::fs;
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::DVec3;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

/// One curve over seeds: x = trial numbers; median with a shaded 10-90% band.
///
/// Errors are fractions of the work space's size (`|x - x_f| / D`); the figure shows them in
/// percent. Non-positive values cannot be drawn on the logarithmic axis and are skipped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Band {
    /// Legend entry; bands with the same label get the same colour in every panel, and the bands
    /// of one panel differ in colour.
    pub label: String,
    /// Trial numbers (x values).
    pub trials: Vec<f64>,
    /// Median error over seeds at each trial (fraction, not percent).
    pub median: Vec<f64>,
    /// 10th percentile over seeds at each trial (fraction).
    pub p10: Vec<f64>,
    /// 90th percentile over seeds at each trial (fraction).
    pub p90: Vec<f64>,
}

/// One panel of Fig. 2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurvePanel {
    /// Panel title.
    pub title: String,
    /// The curves of this panel; at least one.
    pub bands: Vec<Band>,
    /// Vertical marker lines at a trial, with a label, e.g. `(7000.0, "tool pickup")`.
    pub markers: Vec<(f64, String)>,
}

/// One parameter of a sensitivity study: a summary over seeds (e.g. the final error) at each
/// multiple of the parameter's default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivityRow {
    /// The parameter, e.g. `eps_f`.
    pub label: String,
    /// The multiples of the default, e.g. `[0.5, 1, 2]` (> 0; drawn on a logarithmic axis).
    pub factors: Vec<f64>,
    /// The median over seeds at each factor, as a fraction (shown in percent).
    pub median: Vec<f64>,
    /// The 10% quantile over seeds at each factor.
    pub p10: Vec<f64>,
    /// The 90% quantile over seeds at each factor.
    pub p90: Vec<f64>,
}

/// One stage of a stroboscopic posture path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureStage {
    /// Column title, e.g. "initial", "trained", "pseudo-inverse".
    pub title: String,
    /// For each target along the path, the arm's points `[base, shoulder, joints..., end effector]`
    /// in metres.
    pub postures: Vec<Vec<DVec3>>,
}

/// What Fig. 1 shows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setup {
    /// One posture's points `[base, shoulder, joints..., end effector]` in metres.
    pub arm: Vec<DVec3>,
    /// Cameras: name, position and the point the optical axis goes through (metres).
    pub cameras: Vec<(String, DVec3, DVec3)>,
    /// The work-space box as (min corner, max corner), metres.
    pub work_space: (DVec3, DVec3),
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// An input that must hold at least one element holds none.
    #[error("{what} is empty; expected at least one element")]
    Empty {
        /// The input, e.g. `panels[0].bands`.
        what: String,
    },
    /// A number is NaN or infinite.
    #[error("{what} is {value}; expected a finite number")]
    NonFinite {
        /// The input, e.g. `panels[0].bands[1].median[17]`.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A per-trial series does not have one value per trial.
    #[error("{what} has {found} values; expected {expected}, one per trial")]
    LengthMismatch {
        /// The input, e.g. `panels[0].bands[1].p90`.
        what: String,
        /// Number of trials.
        expected: usize,
        /// Number of values found.
        found: usize,
    },
    /// Nothing of a panel can be drawn on the logarithmic error axis.
    #[error("{what} has no positive error; a logarithmic axis needs at least one value > 0")]
    NothingPositive {
        /// The panel, e.g. `panels[1]`.
        what: String,
    },
    /// The work-space box's min corner exceeds its max corner.
    #[error("{what}: min.{axis} = {min} exceeds max.{axis} = {max}; expected (min, max) corners")]
    InvertedBox {
        /// The input, e.g. `work_space`.
        what: String,
        /// `x`, `y` or `z`.
        axis: char,
        /// The min corner's coordinate.
        min: f64,
        /// The max corner's coordinate.
        max: f64,
    },
    /// Plotters failed while drawing the figure.
    #[error("drawing {}", path.display())]
    Draw {
        /// The figure's target path.
        path: PathBuf,
        /// What plotters reported.
        #[source]
        source: DrawingAreaErrorKind<std::io::Error>,
    },
    /// Writing the temporary file or renaming it into place failed.
    #[error("writing {}", path.display())]
    Io {
        /// The file that could not be written or renamed into.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawError = DrawingAreaErrorKind<std::io::Error>;
type GeoChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

const FONT: &str = "sans-serif";
// Plotters writes `font-size` as these sizes / 1.24, so 17 is about 13.7 px in the SVG.
const TITLE_SIZE: u32 = 24;
const DESC_SIZE: u32 = 19;
const TICK_SIZE: u32 = 17;
const LEGEND_SIZE: u32 = 17;
/// Height of one row of a legend strip, and the strip's padding.
const LEGEND_ROW: u32 = 24;
const LEGEND_PAD: u32 = 10;

/// Okabe-Ito colours (distinguishable with the common colour-vision deficiencies), yellow left out.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];
const ARM_COLOUR: RGBColor = RGBColor(0, 114, 178);
const CAMERA_COLOUR: RGBColor = RGBColor(213, 94, 0);
const BOX_COLOUR: RGBColor = RGBColor(0, 158, 115);
const TRAIL_COLOUR: RGBColor = RGBColor(213, 94, 0);
const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
const NOTE_GREY: RGBColor = RGBColor(110, 110, 110);
/// Posture colours run from light (first target) to dark (last target).
const POSTURE_FIRST: RGBColor = RGBColor(160, 190, 235);
const POSTURE_LAST: RGBColor = RGBColor(10, 35, 110);

/// Fig. 2: error (fraction of the work space's size, shown in percent) vs trial, log y axis,
/// one panel per [`CurvePanel`] side by side (600 x 500 pixels each).
///
/// Non-positive values are skipped (the band and the median line break there).
///
/// # Errors
/// [`FigureError::Empty`] for no panels, a panel without bands or a band without trials;
/// [`FigureError::LengthMismatch`] when a band's median or percentiles do not have one value
/// per trial; [`FigureError::NonFinite`] for NaN or infinite values (markers included);
/// [`FigureError::NothingPositive`] for a panel without any positive error;
/// [`FigureError::Draw`] and [`FigureError::Io`] when drawing or writing fails.
pub fn learning_curves(panels: &[CurvePanel]) -> Result<String, FigureError> {
    if panels.is_empty() {
        return Err(empty("panels"));
    }
    let ranges = panels
        .iter()
        .enumerate()
        .map(|(i, panel)| panel_ranges(i, panel))
        .collect::<Result<Vec<_>, _>>()?;
    let assigned = colour_indices(panels);
    let colour_of = |label: &str| {
        colour(
            assigned
                .iter()
                .find(|(l, _)| *l == label)
                .map_or(0, |&(_, c)| c),
        )
    };

    let size = (600 * panels.len() as u32, 500);
    let legends: Vec<Vec<(Glyph, &str)>> = panels
        .iter()
        .map(|panel| {
            let mut entries: Vec<_> = panel
                .bands
                .iter()
                .map(|b| (Glyph::Band(colour_of(&b.label)), b.label.as_str()))
                .collect();
            entries.push((
                Glyph::Band(NOTE_GREY),
                "line: median, band: 10-90% of seeds",
            ));
            entries
        })
        .collect();
    // One strip height for all panels, so the plots line up.
    let strip = legends
        .iter()
        .map(|l| legend_height(l, size.0 / panels.len() as u32))
        .max()
        .unwrap_or(0);
    render(size, |root| {
        let cells = root.split_evenly((1, panels.len()));
        for (((panel, range), legend), cell) in panels.iter().zip(&ranges).zip(&legends).zip(&cells)
        {
            let (plot, legend_area) = cell.split_vertically(size.1 - strip);
            draw_curve_panel(&plot, panel, range, &colour_of)?;
            draw_legend(&legend_area, legend)?;
        }
        Ok(())
    })
}

/// Fig. 3: stroboscopic postures along a work-space diagonal, a column per stage (e.g. initial,
/// trained, pseudo-inverse), side view (x-z) on top, top view (x-y) below, the work-space box
/// outline in each. All columns share the axis ranges, and metres have the same length on both
/// axes. 400 x 800 pixels per column.
///
/// # Errors
/// [`FigureError::Empty`] for no stages, a stage without postures or an empty posture;
/// [`FigureError::NonFinite`] for a NaN or infinite coordinate; [`FigureError::InvertedBox`]
/// when `work_space` is not (min, max); [`FigureError::Draw`] and [`FigureError::Io`].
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
    render(size, |root| {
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
/// (min, max); [`FigureError::Draw`] and [`FigureError::Io`].
pub fn setup(setup: &Setup) -> Result<String, FigureError> {
    let mut bounds = check_points("setup.arm", &setup.arm)?;
    if setup.cameras.is_empty() {
        return Err(empty("setup.cameras"));
    }
    for (c, (_, position, look_at)) in setup.cameras.iter().enumerate() {
        check_point(&format!("setup.cameras[{c}].position"), *position)?;
        check_point(&format!("setup.cameras[{c}].look_at"), *look_at)?;
        bounds = bounds.union(&Bounds::point(*position).union(&Bounds::point(*look_at)));
    }
    bounds = bounds.union(&check_box("setup.work_space", setup.work_space)?);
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
    render(size, |root| {
        let (body, strip) = root.split_vertically(size.1 - strip);
        let cells = body.split_evenly((1, 2));
        let side = cells[0].titled("side view (x-z)", (FONT, TITLE_SIZE))?;
        let top = cells[1].titled("top view (x-y)", (FONT, TITLE_SIZE))?;
        let [x, z, y] = equal_aspect(&bounds, &side, &top)?;

        let mut chart = geo_chart(&side, x.clone(), z, "z (m)")?;
        draw_setup_view(&mut chart, setup, |p| (p.x, p.z))?;
        let mut chart = geo_chart(&top, x, y, "y (m)")?;
        draw_setup_view(&mut chart, setup, |p| (p.x, p.y))?;

        draw_legend(&strip, &legend)
    })
}

// ---------------------------------------------------------------------------------------------
// Validation

fn empty(what: impl Into<String>) -> FigureError {
    FigureError::Empty { what: what.into() }
}

fn check_value(what: impl FnOnce() -> String, value: f64) -> Result<(), FigureError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(FigureError::NonFinite {
            what: what(),
            value,
        })
    }
}

fn check_point(what: &str, p: DVec3) -> Result<(), FigureError> {
    for (axis, v) in ['x', 'y', 'z'].into_iter().zip(p.to_array()) {
        check_value(|| format!("{what}.{axis}"), v)?;
    }
    Ok(())
}

/// Checks a non-empty list of finite points and returns their bounds.
fn check_points(what: &str, points: &[DVec3]) -> Result<Bounds, FigureError> {
    let first = *points.first().ok_or_else(|| empty(what))?;
    let mut bounds = Bounds::point(first);
    for (j, p) in points.iter().enumerate() {
        check_point(&format!("{what}[{j}]"), *p)?;
        bounds = bounds.union(&Bounds::point(*p));
    }
    Ok(bounds)
}

fn check_box(what: &str, (min, max): (DVec3, DVec3)) -> Result<Bounds, FigureError> {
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

/// A colour index per label: one curve keeps its colour from panel to panel, and a label takes
/// the first colour none of the labels it shares a panel with has (greedy graph colouring, in
/// order of first appearance), so a panel's curves always differ.
fn colour_indices(panels: &[CurvePanel]) -> Vec<(&str, usize)> {
    let mut assigned: Vec<(&str, usize)> = Vec::new();
    for band in panels.iter().flat_map(|p| &p.bands) {
        let label = band.label.as_str();
        if assigned.iter().any(|(l, _)| *l == label) {
            continue;
        }
        let taken: Vec<usize> = panels
            .iter()
            .filter(|p| p.bands.iter().any(|b| b.label == label))
            .flat_map(|p| &p.bands)
            .filter_map(|b| assigned.iter().find(|(l, _)| *l == b.label))
            .map(|&(_, c)| c)
            .collect();
        let free = (0..).find(|c| !taken.contains(c)).expect("unbounded");
        assigned.push((label, free));
    }
    assigned
}

/// Checks one curve: `x` not empty, every column one value per `x` and finite. Widens the `x`
/// range by `x` and the `y` range by the positive values of the other columns.
fn check_curve(
    what: &dyn Fn(&str) -> String,
    x: (&str, &[f64]),
    ys: [(&str, &[f64]); 3],
    (x_lo, x_hi): (&mut f64, &mut f64),
    (y_lo, y_hi): (&mut f64, &mut f64),
) -> Result<(), FigureError> {
    if x.1.is_empty() {
        return Err(empty(what(x.0)));
    }
    for (field, values) in std::iter::once(x).chain(ys) {
        if values.len() != x.1.len() {
            return Err(FigureError::LengthMismatch {
                what: what(field),
                expected: x.1.len(),
                found: values.len(),
            });
        }
        for (k, &v) in values.iter().enumerate() {
            check_value(|| format!("{}[{k}]", what(field)), v)?;
            if field == x.0 {
                (*x_lo, *x_hi) = (x_lo.min(v), x_hi.max(v));
            } else if v > 0.0 {
                (*y_lo, *y_hi) = (y_lo.min(v), y_hi.max(v));
            }
        }
    }
    Ok(())
}

/// Axis ranges of one learning-curve panel: trials, and error in percent (positive values only).
struct PanelRanges {
    x: Range<f64>,
    y: Range<f64>,
}

fn panel_ranges(i: usize, panel: &CurvePanel) -> Result<PanelRanges, FigureError> {
    if panel.bands.is_empty() {
        return Err(empty(format!("panels[{i}].bands")));
    }
    let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (b, band) in panel.bands.iter().enumerate() {
        check_curve(
            &|field| format!("panels[{i}].bands[{b}].{field}"),
            ("trials", &band.trials),
            [
                ("median", &band.median),
                ("p10", &band.p10),
                ("p90", &band.p90),
            ],
            (&mut x_lo, &mut x_hi),
            (&mut y_lo, &mut y_hi),
        )?;
    }
    for (m, (x, _)) in panel.markers.iter().enumerate() {
        check_value(|| format!("panels[{i}].markers[{m}].0"), *x)?;
        (x_lo, x_hi) = (x_lo.min(*x), x_hi.max(*x));
    }
    if y_lo > y_hi {
        return Err(FigureError::NothingPositive {
            what: format!("panels[{i}]"),
        });
    }
    let x_pad = if x_hi > x_lo {
        0.01 * (x_hi - x_lo)
    } else {
        1.0
    };
    // A factor of 1.3 either side on the log axis; percent from here on.
    Ok(PanelRanges {
        x: x_lo - x_pad..x_hi + x_pad,
        y: 100.0 * y_lo / 1.3..100.0 * y_hi * 1.3,
    })
}

// ---------------------------------------------------------------------------------------------
// Rendering and writing

/// Draws into memory, then writes `path.tmp` and renames it to `path`.
fn render(
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), DrawError>,
) -> Result<String, FigureError> {
    let path = Path::new("figure");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)
            .and_then(|()| draw(&root))
            .and_then(|()| root.present())
            .map_err(|source| FigureError::Draw {
                path: path.to_path_buf(),
                source,
            })?;
    }
    Ok(svg)
}

fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let written = fs::File::create(&tmp).and_then(|mut file| {
        file.write_all(bytes)?;
        file.sync_all()
    });
    if let Err(source) = written {
        // Best effort: the write error is what matters.
        let _ = fs::remove_file(&tmp);
        return Err(FigureError::Io { path: tmp, source });
    }
    fs::rename(&tmp, path).map_err(|source| {
        let _ = fs::remove_file(&tmp);
        FigureError::Io {
            path: path.to_path_buf(),
            source,
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Fig. 2

fn draw_curve_panel(
    area: &Area<'_>,
    panel: &CurvePanel,
    ranges: &PanelRanges,
    colour_of: &dyn Fn(&str) -> RGBColor,
) -> Result<(), DrawError> {
    let (bold, light) = log_ticks(ranges.y.start, ranges.y.end);
    let y_spec = ranges
        .y
        .clone()
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, TITLE_SIZE))
        .margin(12)
        .margin_right(30)
        .x_label_area_size(56)
        .y_label_area_size(88)
        .build_cartesian_2d(ranges.x.clone(), y_spec)?;
    chart
        .configure_mesh()
        .x_desc("trial")
        .y_desc("error (% of work-space size)")
        .x_labels(6)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{}%", fmt_number(*v)))
        .label_style((FONT, TICK_SIZE))
        .axis_desc_style((FONT, DESC_SIZE))
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .max_light_lines(1)
        .draw()?;

    let y_top = ranges.y.end;
    let x_mid = 0.5 * (ranges.x.start + ranges.x.end);
    for (x, label) in &panel.markers {
        chart.draw_series(DashedLineSeries::new(
            [(*x, ranges.y.start), (*x, y_top)],
            6,
            4,
            BLACK.mix(0.55).stroke_width(1),
        ))?;
        // Label inside the plot, on the side of the line with more room.
        let (dx, anchor) = if *x > x_mid {
            (-5, HPos::Right)
        } else {
            (5, HPos::Left)
        };
        let style = (FONT, LEGEND_SIZE)
            .into_font()
            .color(&BLACK.mix(0.8))
            .pos(Pos::new(anchor, VPos::Top));
        chart.draw_series(std::iter::once(
            EmptyElement::at((*x, y_top)) + Text::new(label.clone(), (dx, 6), style),
        ))?;
    }

    // Bands first, medians on top, so no band hides another curve's median.
    for band in &panel.bands {
        let colour = colour_of(&band.label);
        let band_positive = |k: usize| band.p10[k] > 0.0 && band.p90[k] > 0.0;
        for run in positive_runs(band.trials.len(), band_positive) {
            let upper = run.clone().map(|k| (band.trials[k], 100.0 * band.p90[k]));
            let lower = run.rev().map(|k| (band.trials[k], 100.0 * band.p10[k]));
            let outline: Vec<_> = upper.chain(lower).collect();
            chart.draw_series(std::iter::once(Polygon::new(
                outline,
                colour.mix(0.2).filled(),
            )))?;
        }
    }
    for band in &panel.bands {
        let colour = colour_of(&band.label);
        for run in positive_runs(band.trials.len(), |k| band.median[k] > 0.0) {
            let line = run.map(|k| (band.trials[k], 100.0 * band.median[k]));
            chart.draw_series(LineSeries::new(line, colour.stroke_width(2)))?;
        }
    }
    Ok(())
}

/// Maximal runs of consecutive indices where `keep` holds.
fn positive_runs(len: usize, keep: impl Fn(usize) -> bool) -> Vec<Range<usize>> {
    let mut runs = Vec::new();
    let mut start = None;
    for k in 0..=len {
        match (start, k < len && keep(k)) {
            (None, true) => start = Some(k),
            (Some(s), false) => {
                runs.push(s..k);
                start = None;
            }
            _ => {}
        }
    }
    runs
}

/// Tick values (bold, with labels) and light grid values for a log axis over `lo..hi`, `lo > 0`.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let decades = (hi / lo).log10();
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let within = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let series = |mantissas: &[f64], every: i32| -> Vec<f64> {
        (k0..=k1)
            .filter(|k| k.rem_euclid(every) == 0)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(within)
            .collect()
    };
    // From coarse to fine; the one closest to seven labels wins, the coarser on a tie.
    let every = (decades / 7.0).ceil().max(1.0) as i32;
    let candidates = [
        series(&[1.0], every),
        series(&[1.0, 3.0], 1),
        series(&[1.0, 2.0, 5.0], 1),
        series(&[1.0, 2.0, 3.0, 5.0], 1),
        series(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1),
        series(&[1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1),
    ];
    let bold = candidates
        .into_iter()
        .filter(|c| c.len() >= 2)
        .min_by_key(|c| c.len().abs_diff(7))
        .unwrap_or_else(|| vec![lo, hi]);
    let light = if decades <= 6.0 {
        series(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1)
    } else {
        Vec::new()
    };
    (bold, light)
}

/// At most three significant digits, no trailing zeros: 0.3, 0.05, 1.5, 20.
fn fmt_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{}", if v == 0.0 { 0.0 } else { v });
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    trim_zeros(format!("{v:.decimals$}"))
}

/// Metres on a geometric axis: up to three decimals, no trailing zeros, no "-0".
fn fmt_metres(v: f64) -> String {
    let s = trim_zeros(format!("{v:.3}"));
    if s == "-0" { "0".into() } else { s }
}

fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn colour(index: usize) -> RGBColor {
    if let Some(c) = PALETTE.get(index) {
        return *c;
    }
    // Beyond the palette: spread hues by the golden angle.
    let hue = (index as f64 * 0.618_033_988_75).fract();
    let (r, g, b) = HSLColor(hue, 0.7, 0.42).rgb();
    RGBColor(r, g, b)
}

// ---------------------------------------------------------------------------------------------
// Sensitivity

/// A sensitivity study: for each [`SensitivityRow`], the median (marker, joined by a line) and
/// the 10-90% range over seeds (a vertical bar) against the parameter's multiple of its default,
/// both axes logarithmic; rows are set slightly apart sideways so their bars do not overlap.
/// 900 x 560 pixels. `y_desc` names the quantity (shown in percent).
///
/// # Errors
/// [`FigureError::Empty`] for no rows or a row without factors; [`FigureError::LengthMismatch`]
/// when a row's median or quantiles do not have one value per factor; [`FigureError::NonFinite`]
/// for NaN or infinite values, or a factor that is not > 0; [`FigureError::NothingPositive`]
/// when no value is positive; [`FigureError::Draw`] and [`FigureError::Io`].
pub fn sensitivity(
    title: &str,
    y_desc: &str,
    rows: &[SensitivityRow],
) -> Result<String, FigureError> {
    if rows.is_empty() {
        return Err(empty("rows"));
    }
    let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, row) in rows.iter().enumerate() {
        if let Some(k) = row.factors.iter().position(|&f| f <= 0.0) {
            return Err(FigureError::NonFinite {
                what: format!("rows[{i}].factors[{k}] (a factor must be > 0)"),
                value: row.factors[k],
            });
        }
        check_curve(
            &|field| format!("rows[{i}].{field}"),
            ("factors", &row.factors),
            [
                ("median", &row.median),
                ("p10", &row.p10),
                ("p90", &row.p90),
            ],
            (&mut x_lo, &mut x_hi),
            (&mut y_lo, &mut y_hi),
        )?;
    }
    if y_lo > y_hi {
        return Err(FigureError::NothingPositive {
            what: "rows".into(),
        });
    }
    let (y_lo, y_hi) = (100.0 * y_lo / 1.3, 100.0 * y_hi * 1.3);
    // Rows spread over a factor of 2^0.2 around each factor.
    let spread = 2f64.powf(0.2);
    let shift = |i: usize| -> f64 {
        if rows.len() == 1 {
            1.0
        } else {
            spread.powf(i as f64 / (rows.len() - 1) as f64 - 0.5)
        }
    };
    let (x_lo, x_hi) = (x_lo / 1.25, x_hi * 1.25);
    let colours: Vec<RGBColor> = (0..rows.len()).map(colour).collect();
    let legend: Vec<(Glyph, &str)> = rows
        .iter()
        .zip(&colours)
        .map(|(r, &c)| (Glyph::Line(c), r.label.as_str()))
        .chain(std::iter::once((
            Glyph::Line(NOTE_GREY),
            "marker: median, bar: 10-90% of seeds",
        )))
        .collect();
    let size = (900u32, 560u32);
    let strip = legend_height(&legend, size.0);
    let mut factors: Vec<f64> = rows.iter().flat_map(|r| r.factors.clone()).collect();
    factors.sort_by(f64::total_cmp);
    factors.dedup();
    render(size, |root| {
        let (plot, legend_area) = root.split_vertically(size.1 - strip);
        let (bold, light) = log_ticks(y_lo, y_hi);
        let y_spec = (y_lo..y_hi)
            .log_scale()
            .with_key_points(bold)
            .with_light_points(light);
        let x_spec = (x_lo..x_hi).log_scale().with_key_points(factors);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, (FONT, TITLE_SIZE))
            .margin(12)
            .margin_right(30)
            .x_label_area_size(56)
            .y_label_area_size(88)
            .build_cartesian_2d(x_spec, y_spec)?;
        chart
            .configure_mesh()
            .x_desc("multiple of the default value")
            .y_desc(y_desc)
            .x_label_formatter(&|v| format!("{}x", fmt_number(*v)))
            .y_label_formatter(&|v| format!("{}%", fmt_number(*v)))
            .label_style((FONT, TICK_SIZE))
            .axis_desc_style((FONT, DESC_SIZE))
            .bold_line_style(GRID_BOLD)
            .light_line_style(GRID_LIGHT)
            .max_light_lines(1)
            .draw()?;
        for (i, (row, &c)) in rows.iter().zip(&colours).enumerate() {
            let x = |k: usize| row.factors[k] * shift(i);
            for k in 0..row.factors.len() {
                if row.p10[k] > 0.0 && row.p90[k] > 0.0 {
                    chart.draw_series(std::iter::once(PathElement::new(
                        [(x(k), 100.0 * row.p10[k]), (x(k), 100.0 * row.p90[k])],
                        c.mix(0.6).stroke_width(3),
                    )))?;
                }
            }
            for run in positive_runs(row.factors.len(), |k| row.median[k] > 0.0) {
                let line: Vec<(f64, f64)> = run.map(|k| (x(k), 100.0 * row.median[k])).collect();
                chart.draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?;
                chart.draw_series(line.into_iter().map(|p| Circle::new(p, 5, c.filled())))?;
            }
        }
        draw_legend(&legend_area, &legend)
    })
}

// ---------------------------------------------------------------------------------------------
// Geometric figures (Figs. 1 and 3)

/// An axis-aligned box in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bounds {
    min: DVec3,
    max: DVec3,
}

impl Bounds {
    fn point(p: DVec3) -> Self {
        Self { min: p, max: p }
    }

    fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Grown on every side by `fraction` of the largest extent (never by less than 1 cm).
    fn padded(&self, fraction: f64) -> Self {
        let pad = (fraction * (self.max - self.min).max_element()).max(0.01);
        Self {
            min: self.min - DVec3::splat(pad),
            max: self.max + DVec3::splat(pad),
        }
    }
}

/// Margins and label areas of every geometric chart (the equal-aspect ranges depend on them).
fn geo_layout<'a, 'b>(area: &'a Area<'b>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(10)
        .margin_right(22)
        .x_label_area_size(54)
        .y_label_area_size(72);
    builder
}

fn geo_chart<'a, 'b>(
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

/// Axis ranges `[x, z, y]` holding `bounds`, with one metre the same number of pixels on every
/// axis of both views (`side` shows x-z, `top` shows x-y; x is shared).
fn equal_aspect(
    bounds: &Bounds,
    side: &Area<'_>,
    top: &Area<'_>,
) -> Result<[Range<f64>; 3], DrawError> {
    // The plot size depends only on the area and the label layout, so a throw-away chart tells it.
    let plot_size = |area: &Area<'_>| -> Result<(f64, f64), DrawError> {
        let probe = geo_layout(area).build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
        let (w, h) = probe.plotting_area().dim_in_pixel();
        Ok((f64::from(w.max(1)), f64::from(h.max(1))))
    };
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

fn draw_box(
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

fn draw_postures(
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

fn draw_setup_view(
    chart: &mut GeoChart<'_, '_>,
    setup: &Setup,
    project: impl Fn(DVec3) -> (f64, f64),
) -> Result<(), DrawError> {
    draw_box(chart, setup.work_space, &project)?;
    for (_, position, look_at) in &setup.cameras {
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
    let arm: Vec<_> = setup.arm.iter().map(|p| project(*p)).collect();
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
    for (name, position, _) in &setup.cameras {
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

fn mix(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let lerp = |x: u8, y: u8| {
        (f64::from(x) + t.clamp(0.0, 1.0) * (f64::from(y) - f64::from(x))).round() as u8
    };
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Legend symbols for the strips under the figures.
#[derive(Clone, Copy)]
enum Glyph {
    Line(RGBColor),
    Dashed(RGBColor),
    Box(RGBColor),
    /// A translucent band with its median line.
    Band(RGBColor),
    Arm,
    Camera,
    Base,
}

const GLYPH_WIDTH: i32 = 28;
const GLYPH_GAP: i32 = 8;
const ENTRY_SPACING: i32 = 28;

/// Pixel width of an entry; text width from a per-character estimate that errs on the wide side
/// (the SVG's viewer picks the font, so the real width is unknown here).
fn entry_width(text: &str) -> i32 {
    let text = (0.47 * f64::from(LEGEND_SIZE) * text.chars().count() as f64).ceil() as i32;
    GLYPH_WIDTH + GLYPH_GAP + text
}

/// Entries flowed into rows of at most `width` pixels (an over-long entry gets a row of its own).
fn legend_rows<'e, 's>(entries: &'e [(Glyph, &'s str)], width: u32) -> Vec<&'e [(Glyph, &'s str)]> {
    let width = width as i32 - 2 * LEGEND_PAD as i32;
    let mut rows = Vec::new();
    let (mut start, mut used) = (0, 0);
    for (i, (_, text)) in entries.iter().enumerate() {
        let w = entry_width(text);
        if i > start && used + ENTRY_SPACING + w > width {
            rows.push(&entries[start..i]);
            (start, used) = (i, w);
        } else {
            used += if i > start { ENTRY_SPACING + w } else { w };
        }
    }
    if start < entries.len() {
        rows.push(&entries[start..]);
    }
    rows
}

fn legend_height(entries: &[(Glyph, &str)], width: u32) -> u32 {
    legend_rows(entries, width).len() as u32 * LEGEND_ROW + 2 * LEGEND_PAD
}

/// A legend centred in `area`, row by row.
fn draw_legend(area: &Area<'_>, entries: &[(Glyph, &str)]) -> Result<(), DrawError> {
    let (w, _) = area.dim_in_pixel();
    let style = (FONT, LEGEND_SIZE)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in legend_rows(entries, w).iter().enumerate() {
        let total = row.iter().map(|(_, t)| entry_width(t)).sum::<i32>()
            + ENTRY_SPACING * (row.len() as i32 - 1);
        let mut x = ((w as i32 - total) / 2).max(LEGEND_PAD as i32);
        let y = (LEGEND_PAD + LEGEND_ROW * r as u32 + LEGEND_ROW / 2) as i32;
        for (glyph, text) in row.iter() {
            draw_glyph(area, *glyph, x, y)?;
            area.draw(&Text::new(
                text.to_string(),
                (x + GLYPH_WIDTH + GLYPH_GAP, y),
                style.clone(),
            ))?;
            x += entry_width(text) + ENTRY_SPACING;
        }
    }
    Ok(())
}

fn draw_glyph(area: &Area<'_>, glyph: Glyph, x: i32, y: i32) -> Result<(), DrawError> {
    let (mid, end) = (x + GLYPH_WIDTH / 2, x + GLYPH_WIDTH);
    match glyph {
        Glyph::Line(c) => area.draw(&PathElement::new([(x, y), (end, y)], c.stroke_width(3))),
        Glyph::Dashed(c) => {
            for s in (0..GLYPH_WIDTH).step_by(10) {
                area.draw(&PathElement::new(
                    [(x + s, y), (x + (s + 6).min(GLYPH_WIDTH), y)],
                    c.stroke_width(2),
                ))?;
            }
            Ok(())
        }
        Glyph::Box(c) => {
            area.draw(&Rectangle::new(
                [(x, y - 7), (end, y + 7)],
                c.mix(0.08).filled(),
            ))?;
            area.draw(&Rectangle::new(
                [(x, y - 7), (end, y + 7)],
                c.stroke_width(2),
            ))
        }
        Glyph::Band(c) => {
            area.draw(&Rectangle::new(
                [(x, y - 7), (end, y + 7)],
                c.mix(0.2).filled(),
            ))?;
            area.draw(&PathElement::new([(x, y), (end, y)], c.stroke_width(2)))
        }
        Glyph::Arm => {
            area.draw(&PathElement::new(
                [(x, y), (end, y)],
                ARM_COLOUR.stroke_width(4),
            ))?;
            area.draw(&Circle::new((mid, y), 4, WHITE.filled()))?;
            area.draw(&Circle::new((mid, y), 4, ARM_COLOUR.stroke_width(2)))
        }
        Glyph::Camera => area.draw(&TriangleMarker::new((mid, y), 8, CAMERA_COLOUR.filled())),
        Glyph::Base => area.draw(&Rectangle::new(
            [(mid - 5, y - 5), (mid + 5, y + 5)],
            BLACK.filled(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory per test, so tests running in parallel never share files.
    fn scratch_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("figures-test-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create scratch dir");
        dir
    }

    fn read_svg(path: &Path) -> String {
        let svg = fs::read_to_string(path).expect("figure written");
        assert!(
            svg.starts_with("<svg"),
            "not an SVG: {}",
            &svg[..svg.len().min(80)]
        );
        assert!(svg.trim_end().ends_with("</svg>"));
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        assert!(!Path::new(&tmp).exists(), "temporary file left behind");
        svg
    }

    fn band(label: &str, scale: f64) -> Band {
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

    fn panels() -> Vec<CurvePanel> {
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
    fn posture(t: f64) -> Vec<DVec3> {
        vec![
            DVec3::ZERO,
            DVec3::new(0.0, 0.0, 0.3),
            DVec3::new(0.2, 0.1 * t, 0.45),
            DVec3::new(0.4 + 0.3 * t, -0.2 + 0.4 * t, 0.1 + 0.2 * t),
        ]
    }

    fn work_space() -> (DVec3, DVec3) {
        (DVec3::new(0.4, -0.2, 0.1), DVec3::new(0.7, 0.2, 0.3))
    }

    fn stages() -> Vec<PostureStage> {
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

    fn the_setup() -> Setup {
        Setup {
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
    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    #[test]
    fn learning_curves_writes_an_svg_with_titles_labels_and_markers() {
        let dir = scratch_dir("curves");
        let path = dir.join("fig2.svg");
        learning_curves(&path, &panels()).unwrap();
        let svg = read_svg(&path);
        for text in [
            "Error, tool pickup",
            "5 vs 3 links",
            "new rule",
            "old rule",
            "3 links",
            "tool pickup",
            "trial",
        ] {
            assert!(svg.contains(text), "missing {text:?}");
        }
        assert!(svg.contains(r#"width="1200""#) && svg.contains(r#"height="500""#));
        // Errors are shown in percent: 0.3 + 0.003 at trial 0 lies between the 20% and 50% ticks.
        assert!(svg.contains("50%") && svg.contains("1%"));
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn learning_curves_skip_non_positive_values_on_the_log_axis() {
        let dir = scratch_dir("curves-nonpositive");
        let path = dir.join("fig2.svg");
        let mut b = band("with zeros", 1.0);
        b.median[0] = 0.0;
        b.p10[3] = -0.01;
        b.median[10..15].fill(0.0);
        let never_positive = Band {
            median: vec![0.0; 40],
            p10: vec![-1.0; 40],
            p90: vec![0.0; 40],
            ..band("nothing", 1.0)
        };
        learning_curves(
            &path,
            &[CurvePanel {
                title: "zeros".into(),
                bands: vec![b, never_positive],
                markers: vec![],
            }],
        )
        .unwrap();
        let svg = read_svg(&path);
        assert!(svg.contains("with zeros") && svg.contains("nothing"));
        // The band breaks at p10[3] into two polygons, the median into runs 1..10 and 15..40
        // (plus the legend's line); the never-positive band draws nothing but its legend entry.
        let (first, second) = (hex(PALETTE[0]), hex(PALETTE[1]));
        assert_eq!(
            svg.matches(&format!(r#"<polygon opacity="0.2" fill="{first}""#))
                .count(),
            2
        );
        assert_eq!(
            svg.matches(&format!(r#"stroke="{first}" stroke-width="2""#))
                .count(),
            2 + 1
        );
        assert_eq!(
            svg.matches(&format!(r#"fill="{second}" points"#)).count(),
            0
        );
        assert_eq!(
            svg.matches(&format!(r#"stroke="{second}" stroke-width="2""#))
                .count(),
            1
        );
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn learning_curves_reject_bad_input_and_write_nothing() {
        let dir = scratch_dir("curves-bad");
        let path = dir.join("fig2.svg");
        let with = |edit: &dyn Fn(&mut Vec<CurvePanel>)| {
            let mut p = panels();
            edit(&mut p);
            learning_curves(&path, &p).unwrap_err()
        };
        assert!(
            matches!(learning_curves(&path, &[]), Err(FigureError::Empty { what }) if what == "panels")
        );
        let e = with(&|p| p[1].bands.clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "panels[1].bands"),
            "{e}"
        );
        let e = with(&|p| p[0].bands[1].median[3] = f64::NAN);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "panels[0].bands[1].median[3]"),
            "{e}"
        );
        let e = with(&|p| p[0].bands[0].p90.pop().map(drop).unwrap_or(()));
        assert!(
            matches!(&e, FigureError::LengthMismatch { what, expected: 40, found: 39 } if what == "panels[0].bands[0].p90"),
            "{e}"
        );
        let e = with(&|p| p[0].bands[0].trials[0] = f64::INFINITY);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "panels[0].bands[0].trials[0]"),
            "{e}"
        );
        let e = with(&|p| p[0].markers[0].0 = f64::NAN);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "panels[0].markers[0].0"),
            "{e}"
        );
        let e = with(&|p| {
            p[1].bands[0] = Band {
                median: vec![0.0; 40],
                p10: vec![0.0; 40],
                p90: vec![-0.5; 40],
                ..band("x", 1.0)
            }
        });
        assert!(
            matches!(&e, FigureError::NothingPositive { what } if what == "panels[1]"),
            "{e}"
        );
        let e = with(&|p| {
            p[0].bands[0] = Band {
                trials: vec![],
                median: vec![],
                p10: vec![],
                p90: vec![],
                ..band("x", 1.0)
            }
        });
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "panels[0].bands[0].trials"),
            "{e}"
        );
        assert!(e.to_string().contains("panels[0].bands[0].trials"));
        assert!(
            fs::read_dir(&dir).unwrap().next().is_none(),
            "bad input left a file"
        );
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn posture_paths_writes_an_svg_with_a_column_per_stage() {
        let dir = scratch_dir("postures");
        let path = dir.join("fig3.svg");
        posture_paths(&path, &stages(), work_space()).unwrap();
        let svg = read_svg(&path);
        for text in [
            "initial: side view (x-z)",
            "trained: top view (x-y)",
            "pseudo-inverse: side view",
            "work space",
        ] {
            assert!(svg.contains(text), "missing {text:?}");
        }
        assert!(svg.contains(r#"width="1200""#) && svg.contains(r#"height="800""#));
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn posture_paths_reject_bad_input() {
        let dir = scratch_dir("postures-bad");
        let path = dir.join("fig3.svg");
        let with = |edit: &dyn Fn(&mut Vec<PostureStage>)| {
            let mut s = stages();
            edit(&mut s);
            posture_paths(&path, &s, work_space()).unwrap_err()
        };
        assert!(
            matches!(posture_paths(&path, &[], work_space()), Err(FigureError::Empty { what }) if what == "stages")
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
        let e = posture_paths(&path, &stages(), (hi, lo)).unwrap_err();
        assert!(
            matches!(&e, FigureError::InvertedBox { what, axis: 'x', .. } if what == "work_space"),
            "{e}"
        );
        let e = posture_paths(&path, &stages(), (lo, DVec3::new(1.0, f64::NAN, 1.0))).unwrap_err();
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "work_space.max.y"),
            "{e}"
        );
        assert!(!path.exists());
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn setup_writes_an_svg_with_cameras_and_views() {
        let dir = scratch_dir("setup");
        let path = dir.join("fig1.svg");
        setup(&path, &the_setup()).unwrap();
        let svg = read_svg(&path);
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
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn setup_rejects_bad_input() {
        let dir = scratch_dir("setup-bad");
        let path = dir.join("fig1.svg");
        let with = |edit: &dyn Fn(&mut Setup)| {
            let mut s = the_setup();
            edit(&mut s);
            setup(&path, &s).unwrap_err()
        };
        let e = with(&|s| s.arm[1].z = f64::NAN);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "setup.arm[1].z"),
            "{e}"
        );
        let e = with(&|s| s.arm.clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "setup.arm"),
            "{e}"
        );
        let e = with(&|s| s.cameras.clear());
        assert!(
            matches!(&e, FigureError::Empty { what } if what == "setup.cameras"),
            "{e}"
        );
        let e = with(&|s| s.cameras[1].2.x = f64::NEG_INFINITY);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "setup.cameras[1].look_at.x"),
            "{e}"
        );
        assert!(!path.exists());
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn an_existing_figure_is_replaced_whole() {
        let dir = scratch_dir("replace");
        let path = dir.join("fig1.svg");
        fs::write(&path, "old contents").unwrap();
        setup(&path, &the_setup()).unwrap();
        read_svg(&path);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn an_unwritable_path_is_an_io_error_naming_the_temporary_file() {
        let dir = scratch_dir("io");
        let path = dir.join("missing-dir").join("fig1.svg");
        let e = setup(&path, &the_setup()).unwrap_err();
        assert!(
            matches!(&e, FigureError::Io { path: p, .. } if p.ends_with("fig1.svg.tmp")),
            "{e}"
        );
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn log_ticks_are_one_two_five_over_a_few_decades() {
        let (bold, light) = log_ticks(0.37, 65.0);
        assert_eq!(
            bold.iter().map(|v| fmt_number(*v)).collect::<Vec<_>>(),
            ["0.5", "1", "2", "5", "10", "20", "50"]
        );
        assert!(light.len() > bold.len() && light.iter().all(|v| (0.37..=65.0).contains(v)));
    }

    #[test]
    fn log_ticks_adapt_to_narrow_and_wide_ranges() {
        for (lo, hi) in [
            (0.19, 0.44),
            (0.3, 0.31),
            (0.03, 130.0),
            (1e-6, 1e3),
            (2.0, 2000.0),
        ] {
            let (bold, _) = log_ticks(lo, hi);
            assert!((2..=12).contains(&bold.len()), "{lo}..{hi}: {bold:?}");
            assert!(
                bold.iter().all(|v| *v >= lo * 0.999 && *v <= hi * 1.001),
                "{lo}..{hi}: {bold:?}"
            );
            assert!(bold.windows(2).all(|w| w[0] < w[1]));
        }
        assert_eq!(
            log_ticks(0.19, 0.44)
                .0
                .iter()
                .map(|v| fmt_number(*v))
                .collect::<Vec<_>>(),
            ["0.2", "0.25", "0.3", "0.4"]
        );
    }

    #[test]
    fn numbers_are_short() {
        assert_eq!(fmt_number(0.1 * 3.0), "0.3");
        assert_eq!(fmt_number(20.0), "20");
        assert_eq!(fmt_number(0.05), "0.05");
        assert_eq!(fmt_number(1.5), "1.5");
        assert_eq!(fmt_metres(-0.0), "0");
        assert_eq!(fmt_metres(-1e-12), "0");
        assert_eq!(fmt_metres(0.25), "0.25");
    }

    #[test]
    fn runs_split_at_skipped_values() {
        let v = [1.0, 0.0, 1.0, 1.0, -1.0, 1.0];
        assert_eq!(
            positive_runs(v.len(), |k| v[k] > 0.0),
            vec![0..1, 2..4, 5..6]
        );
        assert!(positive_runs(0, |_| true).is_empty());
    }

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

    #[test]
    fn legend_entries_wrap_into_rows_that_fit() {
        let entries = [
            (Glyph::Base, "a fairly long legend entry"),
            (Glyph::Base, "another long one"),
            (Glyph::Base, "x"),
        ];
        assert_eq!(legend_rows(&entries, 2000).len(), 1);
        let rows = legend_rows(&entries, 400);
        assert!(rows.len() >= 2);
        assert_eq!(rows.iter().map(|r| r.len()).sum::<usize>(), 3);
        for row in &rows[..] {
            let total = row.iter().map(|(_, t)| entry_width(t)).sum::<i32>()
                + ENTRY_SPACING * (row.len() as i32 - 1);
            assert!(total <= 400 - 2 * LEGEND_PAD as i32 || row.len() == 1);
        }
    }

    #[test]
    fn bands_keep_their_colour_and_colours_stay_distinct() {
        let colours: Vec<_> = (0..12).map(colour).collect();
        for (i, a) in colours.iter().enumerate() {
            for b in &colours[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    fn rows() -> Vec<SensitivityRow> {
        ["eps_f", "sigma_i"]
            .iter()
            .enumerate()
            .map(|(i, name)| SensitivityRow {
                label: (*name).into(),
                factors: vec![0.5, 1.0, 2.0],
                median: vec![0.004, 0.0035 + 0.001 * i as f64, 0.005],
                p10: vec![0.003; 3],
                p90: vec![0.05, 0.02, 0.2],
            })
            .collect()
    }

    #[test]
    fn sensitivity_draws_every_row_and_rejects_bad_input() {
        let dir = scratch_dir("sensitivity");
        let path = dir.join("s.svg");
        sensitivity(&path, "sensitivity", "final error", &rows()).unwrap();
        let svg = read_svg(&path);
        for text in ["eps_f", "sigma_i", "0.5x", "2x", "final error"] {
            assert!(svg.contains(text), "{text} missing");
        }
        let with = |edit: &dyn Fn(&mut Vec<SensitivityRow>)| {
            let mut r = rows();
            edit(&mut r);
            sensitivity(&path, "", "", &r).unwrap_err()
        };
        assert!(matches!(
            sensitivity(&path, "", "", &[]),
            Err(FigureError::Empty { what }) if what == "rows"
        ));
        let e = with(&|r| r[1].factors[0] = 0.0);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what.starts_with("rows[1].factors[0]")),
            "{e}"
        );
        let e = with(&|r| r[0].p90[2] = f64::NAN);
        assert!(
            matches!(&e, FigureError::NonFinite { what, .. } if what == "rows[0].p90[2]"),
            "{e}"
        );
        let e = with(&|r| {
            r[1].median.pop();
        });
        assert!(
            matches!(&e, FigureError::LengthMismatch { what, expected: 3, found: 2 } if what == "rows[1].median"),
            "{e}"
        );
        let e = with(&|r| {
            for row in r.iter_mut() {
                row.median = vec![0.0; 3];
                row.p10 = vec![0.0; 3];
                row.p90 = vec![0.0; 3];
            }
        });
        assert!(matches!(e, FigureError::NothingPositive { .. }), "{e}");
    }

    #[test]
    fn colours_follow_labels_and_differ_within_a_panel() {
        let panel = |labels: &[&str]| CurvePanel {
            title: String::new(),
            bands: labels.iter().map(|l| band(l, 1.0)).collect(),
            markers: Vec::new(),
        };
        let panels = [
            panel(&["a", "b", "c"]),
            panel(&["a", "d", "e"]),
            panel(&["d", "b"]),
        ];
        let c = colour_indices(&panels);
        let of = |l: &str| c.iter().find(|(x, _)| *x == l).unwrap().1;
        assert_eq!((of("a"), of("b"), of("c")), (0, 1, 2));
        // Five labels, but no panel has more than three: three colours are enough.
        assert!(c.iter().all(|&(_, k)| k < 3), "{c:?}");
        for p in &panels {
            for (i, x) in p.bands.iter().enumerate() {
                for y in &p.bands[i + 1..] {
                    assert_ne!(of(&x.label), of(&y.label), "{c:?}");
                }
            }
        }
    }
}
