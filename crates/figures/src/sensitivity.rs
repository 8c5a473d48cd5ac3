//! The ablation suite's sensitivity study: a summary over seeds against multiples of each
//! parameter's default.

use std::ops::Range;

use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::prelude::*;

use crate::axes::{fmt_number, log_ticks, positive_runs};
use crate::error::{FigureError, check_curve, empty};
use crate::legend::{Glyph, draw_legend, legend_height};
use crate::style::{FONT, NOTE_GREY, TITLE_SIZE, colour, house_mesh};
use crate::{Area, DrawError, render};

/// One parameter of a sensitivity study: a summary over seeds (e.g. the final error) at each
/// multiple of the parameter's default.
#[derive(Debug, Clone, PartialEq)]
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

/// A sensitivity study: for each [`SensitivityRow`], the median (marker, joined by a line) and
/// the 10-90% range over seeds (a vertical bar) against the parameter's multiple of its default,
/// both axes logarithmic; rows are set slightly apart sideways so their bars do not overlap.
/// 900 x 560 pixels. `y_desc` names the quantity (shown in percent).
///
/// # Errors
/// [`FigureError::Empty`] for no rows or a row without factors; [`FigureError::LengthMismatch`]
/// when a row's median or quantiles do not have one value per factor; [`FigureError::NonFinite`]
/// for NaN or infinite values, or a factor that is not > 0; [`FigureError::NothingPositive`]
/// when no value is positive; [`FigureError::Draw`] when plotters fails.
pub fn sensitivity(
    title: &str,
    y_desc: &str,
    rows: &[SensitivityRow],
) -> Result<String, FigureError> {
    let (x, y) = checked_ranges(rows)?;
    let (y_lo, y_hi) = (100.0 * y.start / 1.3, 100.0 * y.end * 1.3);
    let (x_lo, x_hi) = (x.start / 1.25, x.end * 1.25);
    let colours: Vec<RGBColor> = (0..rows.len()).map(colour).collect();
    let legend = legend_entries(rows, &colours);
    let size = (900u32, 560u32);
    let strip = legend_height(&legend, size.0);
    let mut factors: Vec<f64> = rows.iter().flat_map(|r| r.factors.clone()).collect();
    factors.sort_by(f64::total_cmp);
    factors.dedup();
    render("the sensitivity study", size, |root| {
        let (plot, legend_area) = root.split_vertically(size.1 - strip);
        let mut chart = log_chart(&plot, (title, y_desc), x_lo..x_hi, y_lo..y_hi, factors)?;
        draw_rows(&mut chart, rows, &colours)?;
        draw_legend(&legend_area, &legend)
    })
}

/// The study's chart: both axes logarithmic, every factor a tick, the quantity in percent.
type LogChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<WithKeyPoints<LogCoord<f64>>, WithKeyPoints<LogCoord<f64>>>,
>;

/// Checks the rows (the errors of [`sensitivity`]) and returns the ranges `(x, y)` of their
/// factors and positive values.
fn checked_ranges(rows: &[SensitivityRow]) -> Result<(Range<f64>, Range<f64>), FigureError> {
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
    Ok((x_lo..x_hi, y_lo..y_hi))
}

/// The legend: each row's colour, then how to read a marker and a bar.
fn legend_entries<'r>(rows: &'r [SensitivityRow], colours: &[RGBColor]) -> Vec<(Glyph, &'r str)> {
    rows.iter()
        .zip(colours)
        .map(|(r, &c)| (Glyph::Line(c), r.label.as_str()))
        .chain(std::iter::once((
            Glyph::Line(NOTE_GREY),
            "marker: median, bar: 10-90% of seeds",
        )))
        .collect()
}

/// The chart with its caption `title`, its mesh and its axes' names, over `x` by `y` (percent).
fn log_chart<'a, 'b>(
    plot: &'a Area<'b>,
    (title, y_desc): (&str, &str),
    x: Range<f64>,
    y: Range<f64>,
    factors: Vec<f64>,
) -> Result<LogChart<'a, 'b>, DrawError> {
    let (bold, light) = log_ticks(y.start, y.end);
    let y_spec = y.log_scale().with_key_points(bold).with_light_points(light);
    let x_spec = x.log_scale().with_key_points(factors);
    let mut chart = ChartBuilder::on(plot)
        .caption(title, (FONT, TITLE_SIZE))
        .margin(12)
        .margin_right(30)
        .x_label_area_size(56)
        .y_label_area_size(88)
        .build_cartesian_2d(x_spec, y_spec)?;
    house_mesh(
        chart
            .configure_mesh()
            .x_desc("multiple of the default value")
            .y_desc(y_desc)
            .x_label_formatter(&|v| format!("{}x", fmt_number(*v)))
            .y_label_formatter(&|v| format!("{}%", fmt_number(*v))),
    )
    .draw()?;
    Ok(chart)
}

/// Each row's 10-90% bars and its medians, set a little sideways from the others.
fn draw_rows(
    chart: &mut LogChart<'_, '_>,
    rows: &[SensitivityRow],
    colours: &[RGBColor],
) -> Result<(), DrawError> {
    // Rows spread over a factor of 2^0.2 around each factor.
    let spread = 2f64.powf(0.2);
    let shift = |i: usize| -> f64 {
        if rows.len() == 1 {
            1.0
        } else {
            spread.powf(i as f64 / (rows.len() - 1) as f64 - 0.5)
        }
    };
    for (i, (row, &c)) in rows.iter().zip(colours).enumerate() {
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_data::check_svg;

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
        let svg = sensitivity("sensitivity", "final error", &rows()).unwrap();
        check_svg(&svg);
        for text in ["eps_f", "sigma_i", "0.5x", "2x", "final error"] {
            assert!(svg.contains(text), "{text} missing");
        }
        let with = |edit: &dyn Fn(&mut Vec<SensitivityRow>)| {
            let mut r = rows();
            edit(&mut r);
            sensitivity("", "", &r).unwrap_err()
        };
        assert!(matches!(
            sensitivity("", "", &[]),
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
}
