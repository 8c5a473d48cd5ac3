//! The figures of the reproduction, drawn as SVG text from plain data.
//!
//! * Fig. 1, [`scene`]: the arm, the two cameras and the work space, side and top view.
//! * Fig. 2, [`learning_curves`]: positioning error versus trial, median over seeds with a
//!   lightly shaded 10-90% band edged by dashed lines, logarithmic error axis, one panel per
//!   [`CurvePanel`].
//! * Fig. 3, [`posture_paths`]: stroboscopic postures along a work-space diagonal, one column
//!   per [`PostureStage`].
//! * [`sensitivity()`]: a summary over seeds against multiples of parameters' defaults, one line
//!   per [`SensitivityRow`] (the ablation suite's sensitivity study).
//! * [`traces()`]: quantities against trial (e.g. a run's diagnostics), one [`Line`] per series,
//!   solid or dashed, on a fixed linear or a fitted logarithmic [`Scale`], with reference lines;
//!   one panel per [`TracePanel`].
//! * Fig. 9, [`unfolding()`]: a Kohonen map's lattice where its neurons point, in both camera
//!   images and (their gross moves' end points) in side and top view, one column per
//!   [`UnfoldingStage`] of a run.
//!
//! The crate knows nothing about how the data was made (no learner, no arm model): it draws
//! numbers. It does no I/O either: every figure is returned as the SVG document's text, and the
//! caller decides where, and how safely, to write it.
//!
//! Text is written as SVG `<text>` elements (plotters' SVG backend without its `ttf` or
//! `ab_glyph` feature), so neither building nor drawing needs a font file or a system font
//! library; whoever views the SVG supplies a sans-serif font. Label sizes are laid out from a
//! character-count estimate, with room to spare.
//!
//! ```
//! use figures::{Band, CurvePanel, learning_curves};
//!
//! let trials = vec![0.0, 1000.0, 2000.0];
//! let median = vec![0.3, 0.02, 0.005];
//! let panel = CurvePanel {
//!     title: "new rule".into(),
//!     bands: vec![Band {
//!         label: "5 joints".into(),
//!         p10: median.iter().map(|m| 0.7 * m).collect(),
//!         p90: median.iter().map(|m| 1.5 * m).collect(),
//!         trials,
//!         median,
//!     }],
//!     markers: vec![],
//! };
//! let svg = learning_curves(&[panel])?;
//! assert!(svg.starts_with("<svg") && svg.contains("5 joints"));
//! # Ok::<(), figures::FigureError>(())
//! ```

mod axes;
mod curves;
mod error;
mod geometry;
mod legend;
mod sensitivity;
mod style;
#[cfg(test)]
mod test_data;
mod traces;
mod unfolding;
mod views;

pub use curves::{Band, CurvePanel, learning_curves, learning_curves_against};
pub use error::FigureError;
pub use geometry::{PostureStage, posture_paths, scene};
pub use sensitivity::{SensitivityRow, sensitivity};
pub use traces::{Line, Scale, TracePanel, traces};
pub use unfolding::{LatticeLine, Unfolding, UnfoldingStage, unfolding};
pub use views::Scene;

use plotters::coord::Shift;
use plotters::prelude::*;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawError = DrawingAreaErrorKind<std::io::Error>;

/// Panels of 600 x 500 pixels side by side, at most [`ROW`] to a row (rows as even as they can
/// be: four panels are two rows of two), each with its legend strip below it (one strip height
/// for all, so the plots line up); `draw(i, area)` draws panel `i` into its plot area.
pub(crate) fn side_by_side(
    figure: &'static str,
    legends: &[Vec<(legend::Glyph, &str)>],
    draw: impl Fn(usize, &Area<'_>) -> Result<(), DrawError>,
) -> Result<String, FigureError> {
    let (cols, rows) = grid(legends.len());
    let cell = (600, 500);
    let size = (cell.0 * cols as u32, cell.1 * rows as u32);
    let strip = legends
        .iter()
        .map(|l| legend::legend_height(l, cell.0))
        .max()
        .unwrap_or(0);
    render(figure, size, |root| {
        let cells = root.split_evenly((rows, cols));
        for (i, (legend, cell_area)) in legends.iter().zip(&cells).enumerate() {
            let (plot, legend_area) = cell_area.split_vertically(cell.1 - strip);
            draw(i, &plot)?;
            legend::draw_legend(&legend_area, legend)?;
        }
        Ok(())
    })
}

/// The most panels in a row of [`side_by_side`]: a wider figure shrinks past reading on a page.
const ROW: usize = 3;

/// `(columns, rows)` for `n` panels: the fewest rows of at most [`ROW`], filled evenly.
fn grid(n: usize) -> (usize, usize) {
    let rows = n.div_ceil(ROW).max(1);
    (n.div_ceil(rows).max(1), rows)
}

/// Draws a `size` figure on white and returns the SVG text; `figure` names it in errors.
fn render(
    figure: &'static str,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), DrawError>,
) -> Result<String, FigureError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)
            .and_then(|()| draw(&root))
            .and_then(|()| root.present())
            .map_err(|source| FigureError::Draw { figure, source })?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::grid;

    #[test]
    fn panels_wrap_into_even_rows_of_at_most_three() {
        let got: Vec<_> = (1..=7).map(grid).collect();
        assert_eq!(
            got,
            [(1, 1), (2, 1), (3, 1), (2, 2), (3, 2), (3, 2), (3, 3)]
        );
    }
}
