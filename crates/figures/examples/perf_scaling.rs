//! Draws `docs/figures/perf-scaling.svg`: on the left the cost of one learning trial against the
//! lattice size, early (trials 0..200) and late (trials 9000..10000), this round's code solid and
//! the code before it dashed; on the right the winner search alone, instructions per search, for
//! the plain scan, the blocks of 8 nodes without boxes and the pruned index. The numbers are those
//! measured for `docs/performance.md` ("Round 3"), passed as arguments:
//!
//! `OUT trial:N,EARLY,LATE,EARLY_BEFORE,LATE_BEFORE .. winner:N,SCAN,BLOCKS,INDEX ..`
//!
//! (neurons, microseconds per trial; neurons, instructions per search).

use plotters::prelude::*;

/// One curve: label, points, colour, dashed.
type Series = (&'static str, Vec<(f64, f64)>, RGBColor, bool);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = &args[0];
    let rows = |prefix: &str| -> Vec<Vec<f64>> {
        args[1..]
            .iter()
            .filter_map(|a| a.strip_prefix(prefix))
            .map(|a| a.split(',').map(|x| x.parse().expect("a number")).collect())
            .collect()
    };
    let (trial, winner) = (rows("trial:"), rows("winner:"));
    let column = |rows: &[Vec<f64>], k: usize| rows.iter().map(|r| (r[0], r[k])).collect();
    let root = SVGBackend::new(out, (1200, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(600);
    let trial_series: Vec<Series> = vec![
        ("early (trials 0..200)", column(&trial, 1), RED, false),
        ("late (trials 9000..10000)", column(&trial, 2), BLUE, false),
        ("early, before (dashed)", column(&trial, 3), RED, true),
        ("late, before (dashed)", column(&trial, 4), BLUE, true),
    ];
    panel(
        &left,
        "one learning trial vs lattice size (5 joints)",
        "us per trial",
        0.5..1000.0,
        &trial_series,
    )?;
    let winner_series: Vec<Series> = vec![
        ("plain scan (dashed)", column(&winner, 1), BLACK, true),
        (
            "blocks of 8, no boxes (dashed)",
            column(&winner, 2),
            RED,
            true,
        ),
        ("pruned index", column(&winner, 3), BLUE, false),
    ];
    panel(
        &right,
        "winner search alone (ordered map)",
        "instructions per search",
        500.0..1e6,
        &winner_series,
    )?;
    root.present()?;
    Ok(())
}

fn panel(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    caption: &str,
    y_desc: &str,
    y: std::ops::Range<f64>,
    series: &[Series],
) -> Result<(), Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((30f64..40000f64).log_scale(), y.log_scale())?;
    chart
        .configure_mesh()
        .x_desc("neurons (4x7x2, 7x12x4, 14x24x8, 28x48x16)")
        .y_desc(y_desc)
        .draw()?;
    for (label, pts, colour, dashed) in series {
        let colour = *colour;
        let style = colour.stroke_width(2);
        if *dashed {
            chart
                .draw_series(DashedLineSeries::new(pts.clone(), 6, 4, style))?
                .label(*label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
        } else {
            chart
                .draw_series(LineSeries::new(pts.clone(), style))?
                .label(*label)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()?;
    Ok(())
}
