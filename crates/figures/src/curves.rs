//! Fig. 2 and the learning-curve figures of the ablations: error against trial, median and
//! 10-90% band over seeds, on a logarithmic error axis.

use std::ops::Range;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::axes::{fmt_number, log_ticks, positive_runs};
use crate::error::{FigureError, check_curve, check_value, empty};
use crate::legend::Glyph;
use crate::style::{
    BAND_EDGE_MARK, BAND_EDGE_WIDTH, FONT, LEGEND_SIZE, NOTE_GREY, TITLE_SIZE, band_fill_opacity,
    colours_by_label, dash_band_edges, house_mesh,
};
use crate::{Area, DrawError, side_by_side};

/// One curve over seeds: x = trial numbers; median with a shaded 10-90% band, its edges
/// dashed in the curve's colour.
///
/// Errors are fractions of the work space's size (`|x - x_f| / D`); the figure shows them in
/// percent. Non-positive values cannot be drawn on the logarithmic axis and are skipped.
#[derive(Debug, Clone, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePanel {
    /// Panel title.
    pub title: String,
    /// The curves of this panel; at least one.
    pub bands: Vec<Band>,
    /// Vertical marker lines at a trial, with a label, e.g. `(7000.0, "tool pickup")`.
    pub markers: Vec<(f64, String)>,
}

/// Fig. 2: error (fraction of the work space's size, shown in percent) vs trial, log y axis,
/// one panel per [`CurvePanel`] side by side (600 x 500 pixels each). Each band is its median
/// (solid) and its 10-90% range: a light fill, lighter the more bands a panel has, between
/// dashed lines in the band's colour, so overlapping bands stay apart; the legend names them.
///
/// Non-positive values are skipped (the band and the median line break there).
///
/// # Errors
/// [`FigureError::Empty`] for no panels, a panel without bands or a band without trials;
/// [`FigureError::LengthMismatch`] when a band's median or percentiles do not have one value
/// per trial; [`FigureError::NonFinite`] for NaN or infinite values (markers included);
/// [`FigureError::NothingPositive`] for a panel without any positive error;
/// [`FigureError::Draw`] when plotters fails.
pub fn learning_curves(panels: &[CurvePanel]) -> Result<String, FigureError> {
    learning_curves_against(panels, "trial")
}

/// [`learning_curves`] with another x axis: `x_desc` names what the bands' `trials` count
/// (`"arm movement"`).
///
/// # Errors
/// As [`learning_curves`].
pub fn learning_curves_against(panels: &[CurvePanel], x_desc: &str) -> Result<String, FigureError> {
    if panels.is_empty() {
        return Err(empty("panels"));
    }
    let ranges = panels
        .iter()
        .enumerate()
        .map(|(i, panel)| panel_ranges(i, panel))
        .collect::<Result<Vec<_>, _>>()?;
    let colour_of = colours_by_label(&labels(panels));
    let legends: Vec<Vec<(Glyph, &str)>> = panels
        .iter()
        .map(|panel| {
            let fill = band_fill_opacity(panel.bands.len());
            let mut entries: Vec<_> = panel
                .bands
                .iter()
                .map(|b| (Glyph::Band(colour_of(&b.label), fill), b.label.as_str()))
                .collect();
            entries.extend(band_key(fill));
            entries
        })
        .collect();
    let svg = side_by_side("the learning curves", &legends, |i, plot| {
        draw_curve_panel(plot, &panels[i], &ranges[i], &colour_of, x_desc)
    })?;
    Ok(dash_band_edges(&svg))
}

/// The key after a panel's bands (of fill opacity `fill`): what the line and the band of each
/// colour are.
fn band_key(fill: f64) -> [(Glyph, &'static str); 2] {
    [
        (Glyph::Line(NOTE_GREY), "median over seeds"),
        (Glyph::Spread(NOTE_GREY, fill), "10-90% of seeds"),
    ]
}

/// Each panel's band labels.
fn labels(panels: &[CurvePanel]) -> Vec<Vec<&str>> {
    panels
        .iter()
        .map(|p| p.bands.iter().map(|b| b.label.as_str()).collect())
        .collect()
}

/// A colour index per label, by [`label_colours`] over the panels' bands.
#[cfg(test)]
fn colour_indices(panels: &[CurvePanel]) -> Vec<(&str, usize)> {
    crate::style::label_colours(&labels(panels))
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

fn draw_curve_panel(
    area: &Area<'_>,
    panel: &CurvePanel,
    ranges: &PanelRanges,
    colour_of: &dyn Fn(&str) -> RGBColor,
    x_desc: &str,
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
    house_mesh(
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("error (% of work-space size)")
            .x_labels(6)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{}%", fmt_number(*v))),
    )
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

    // The bands' fills first, then their edges, medians on top: no fill tints another band's
    // edge, and no band hides a median.
    let band_runs = |band: &Band| {
        positive_runs(band.trials.len(), |k| {
            band.p10[k] > 0.0 && band.p90[k] > 0.0
        })
    };
    let fill = band_fill_opacity(panel.bands.len());
    for band in &panel.bands {
        let fill = colour_of(&band.label).mix(fill).filled();
        for run in band_runs(band) {
            let upper = run.clone().map(|k| (band.trials[k], 100.0 * band.p90[k]));
            let lower = run.rev().map(|k| (band.trials[k], 100.0 * band.p10[k]));
            let outline: Vec<_> = upper.chain(lower).collect();
            chart.draw_series(std::iter::once(Polygon::new(outline, fill)))?;
        }
    }
    for band in &panel.bands {
        let edge = colour_of(&band.label)
            .mix(BAND_EDGE_MARK)
            .stroke_width(BAND_EDGE_WIDTH);
        for run in band_runs(band) {
            for quantile in [&band.p10, &band.p90] {
                let line = run.clone().map(|k| (band.trials[k], 100.0 * quantile[k]));
                chart.draw_series(LineSeries::new(line, edge))?;
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::style::PALETTE;
    use crate::test_data::{band, check_svg, hex, panels};

    #[test]
    fn learning_curves_draw_an_svg_with_titles_labels_and_markers() {
        let svg = learning_curves(&panels()).unwrap();
        check_svg(&svg);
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
        // A tick label is its own text element (plotters writes it on a line of its own).
        let tick = |label: &str| svg.lines().any(|l| l.trim() == label);
        assert!(tick("50%") && tick("1%"), "the 1% and 50% ticks");
    }

    #[test]
    fn learning_curves_skip_non_positive_values_on_the_log_axis() {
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
        let svg = learning_curves(&[CurvePanel {
            title: "zeros".into(),
            bands: vec![b, never_positive],
            markers: vec![],
        }])
        .unwrap();
        check_svg(&svg);
        assert!(svg.contains("with zeros") && svg.contains("nothing"));
        // The band breaks at p10[3] into two polygons, the median into runs 1..10 and 15..40
        // (plus the legend's line); the never-positive band draws nothing but its legend entry.
        let (first, second) = (hex(PALETTE[0]), hex(PALETTE[1]));
        assert_eq!(
            svg.matches(&format!(r#"<polygon opacity="0.1" fill="{first}""#))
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
        // Edges: p10 and p90 of each of the two runs, and the legend glyph's two; the
        // never-positive band has only its glyph's.
        assert_eq!(edges(&svg, &first).len(), 2 * 2 + 2);
        assert_eq!(edges(&svg, &second).len(), 2);
    }

    /// The points of each of the bands' dashed edges in `colour`, in document order.
    fn edges(svg: &str, colour: &str) -> Vec<Vec<(f64, f64)>> {
        let tag = format!(
            r#"<polyline fill="none" stroke-dasharray="5 3" opacity="0.9" stroke="{colour}" stroke-width="1" points=""#
        );
        svg.lines()
            .filter_map(|l| l.strip_prefix(tag.as_str()))
            .map(|rest| {
                rest.split('"')
                    .next()
                    .unwrap_or("")
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn band_edges_are_dashed_lines_at_p10_and_p90_in_the_band_colour() {
        // Constant quantiles a factor of 4 either side of the median: on the log axis the edges
        // are two horizontal lines, equally far above and below the median.
        let trials: Vec<f64> = (0..40).map(|k| 250.0 * k as f64).collect();
        let flat = Band {
            label: "flat".into(),
            median: vec![0.02; 40],
            p10: vec![0.005; 40],
            p90: vec![0.08; 40],
            trials,
        };
        let svg = learning_curves(&[CurvePanel {
            title: "flat".into(),
            bands: vec![flat],
            markers: vec![],
        }])
        .unwrap();
        let colour = hex(PALETTE[0]);
        let median_at = svg
            .find(&format!(r#"stroke="{colour}" stroke-width="2""#))
            .unwrap();
        // The plot's edges come before its median, which is drawn on top; the legend's after.
        let plot_edges = edges(&svg[..median_at], &colour);
        assert_eq!(plot_edges.len(), 2);
        assert!(
            plot_edges.iter().all(|e| e.len() == 40),
            "a point per trial"
        );
        assert!(
            !svg.contains(&format!("{BAND_EDGE_MARK}")),
            "every edge dashed"
        );
        let median_y: f64 = svg[median_at..]
            .split("points=\"")
            .nth(1)
            .and_then(|p| p.split(',').nth(1))
            .and_then(|y| y.split_whitespace().next())
            .unwrap()
            .parse()
            .unwrap();
        let mut ys: Vec<f64> = plot_edges.iter().flatten().map(|p| p.1).collect();
        ys.sort_by(f64::total_cmp);
        ys.dedup();
        assert_eq!(ys.len(), 2, "two horizontal edges: {ys:?}");
        let (above, below) = (median_y - ys[0], ys[1] - median_y);
        assert!(
            above > 20.0 && (above - below).abs() <= 1.0,
            "{ys:?} around {median_y}"
        );
    }

    #[test]
    fn the_legend_names_the_median_and_the_band() {
        let svg = learning_curves(&panels()).unwrap();
        for text in ["median over seeds", "10-90% of seeds"] {
            assert_eq!(svg.matches(&format!(">\n{text}\n<")).count(), 2, "{text:?}");
        }
        // The key's band glyph: the band's light fill and its dashed edges, in grey.
        let grey = hex(NOTE_GREY);
        assert!(svg.contains(&format!(
            r#"opacity="{}" fill="{grey}" stroke="none""#,
            band_fill_opacity(2)
        )));
        assert_eq!(edges(&svg, &grey).len(), 2 * 2);
        assert_eq!(
            svg,
            learning_curves(&panels()).unwrap(),
            "same input, same bytes"
        );
    }

    #[test]
    fn learning_curves_reject_bad_input() {
        let with = |edit: &dyn Fn(&mut Vec<CurvePanel>)| {
            let mut p = panels();
            edit(&mut p);
            learning_curves(&p).unwrap_err()
        };
        assert!(
            matches!(learning_curves(&[]), Err(FigureError::Empty { what }) if what == "panels")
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
