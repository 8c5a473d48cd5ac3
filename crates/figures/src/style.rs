//! The one chart style of every figure: font, text sizes and colours.

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::Ranged;
use plotters::prelude::DrawingBackend;
use plotters::style::{Color, HSLColor, RGBColor};

pub(crate) const FONT: &str = "sans-serif";
// Plotters writes `font-size` as these sizes / 1.24, so 17 is about 13.7 px in the SVG.
pub(crate) const TITLE_SIZE: u32 = 24;
pub(crate) const DESC_SIZE: u32 = 19;
pub(crate) const TICK_SIZE: u32 = 17;
pub(crate) const LEGEND_SIZE: u32 = 17;

/// Okabe-Ito colours (distinguishable with the common colour-vision deficiencies), yellow left out.
pub(crate) const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];
pub(crate) const ARM_COLOUR: RGBColor = RGBColor(0, 114, 178);
pub(crate) const CAMERA_COLOUR: RGBColor = RGBColor(213, 94, 0);
pub(crate) const BOX_COLOUR: RGBColor = RGBColor(0, 158, 115);
pub(crate) const TRAIL_COLOUR: RGBColor = RGBColor(213, 94, 0);
pub(crate) const GRID_BOLD: RGBColor = RGBColor(205, 205, 205);
pub(crate) const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
pub(crate) const NOTE_GREY: RGBColor = RGBColor(110, 110, 110);
/// A learning curve's 10-90% band: a light fill (see [`band_fill_opacity`]), so that where
/// bands overlap the blend stays pale, and thin dashed edges at p10 and p90 in the band's colour,
/// which tell the bands apart there (and from the solid medians).
pub(crate) const BAND_EDGE_OPACITY: f64 = 0.9;
pub(crate) const BAND_EDGE_WIDTH: u32 = 1;
/// The edges' SVG dash pattern (dash, gap; pixels).
const BAND_EDGE_DASH: &str = "5 3";
/// Plotters' SVG backend has no dash pattern (its dashed series write one element per dash,
/// which made the learning-curve figures four times larger), so band edges are drawn solid at
/// this opacity, which nothing else uses, and [`dash_band_edges`] turns it into the edges' own
/// opacity and dash pattern: one dashed polyline per edge.
pub(crate) const BAND_EDGE_MARK: f64 = 0.900_123;

/// `svg` with every polyline drawn at [`BAND_EDGE_MARK`] dashed, at [`BAND_EDGE_OPACITY`].
pub(crate) fn dash_band_edges(svg: &str) -> String {
    svg.replace(
        &format!(r#"<polyline fill="none" opacity="{BAND_EDGE_MARK}" "#),
        &format!(
            r#"<polyline fill="none" stroke-dasharray="{BAND_EDGE_DASH}" opacity="{BAND_EDGE_OPACITY}" "#
        ),
    )
}

/// The fill opacity of each of a panel's `bands` bands: 0.1 for one or two, less for more, so
/// that all of them over one another cover at most a quarter (`1 - (1 - a)^n <= 1/4`) and do
/// not add up to a dark grey. Three decimals, for the SVG's text.
pub(crate) fn band_fill_opacity(bands: usize) -> f64 {
    let n = bands.max(1) as f64;
    let a = (1.0 - 0.75f64.powf(1.0 / n)).min(0.1);
    (a * 1000.0).floor() / 1000.0
}

/// Posture colours run from light (first target) to dark (last target).
pub(crate) const POSTURE_FIRST: RGBColor = RGBColor(160, 190, 235);
pub(crate) const POSTURE_LAST: RGBColor = RGBColor(10, 35, 110);

/// The mesh of every chart: the tick and axis-label fonts, the two grid greys, one light line
/// between bold ones.
pub(crate) fn house_mesh<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.label_style((FONT, TICK_SIZE))
        .axis_desc_style((FONT, DESC_SIZE))
        .bold_line_style(GRID_BOLD)
        .light_line_style(GRID_LIGHT)
        .max_light_lines(1)
}

/// The colour of the `index`th curve: the palette, then hues spread around the wheel.
pub(crate) fn colour(index: usize) -> RGBColor {
    if let Some(c) = PALETTE.get(index) {
        return *c;
    }
    // Beyond the palette: spread hues by the golden angle.
    let hue = (index as f64 * 0.618_033_988_75).fract();
    let (r, g, b) = HSLColor(hue, 0.7, 0.42).rgb();
    RGBColor(r, g, b)
}

/// The colour of each label of `panels` (see [`label_colours`]): the lookup both chart kinds use.
pub(crate) fn colours_by_label<'a>(panels: &[Vec<&'a str>]) -> impl Fn(&str) -> RGBColor + 'a {
    let assigned = label_colours(panels);
    move |label: &str| {
        colour(
            assigned
                .iter()
                .find(|(l, _)| *l == label)
                .map_or(0, |&(_, c)| c),
        )
    }
}

/// A colour index per label, given each panel's labels: one curve keeps its colour from panel to
/// panel, and a label takes the first colour none of the labels it shares a panel with has
/// (greedy graph colouring, in order of first appearance), so a panel's labels always differ.
pub(crate) fn label_colours<'a>(panels: &[Vec<&'a str>]) -> Vec<(&'a str, usize)> {
    let mut assigned: Vec<(&str, usize)> = Vec::new();
    for &label in panels.iter().flatten() {
        if assigned.iter().any(|(l, _)| *l == label) {
            continue;
        }
        let taken: Vec<usize> = panels
            .iter()
            .filter(|p| p.contains(&label))
            .flatten()
            .filter_map(|b| assigned.iter().find(|(l, _)| l == b))
            .map(|&(_, c)| c)
            .collect();
        let free = (0..).find(|c| !taken.contains(c)).expect("unbounded");
        assigned.push((label, free));
    }
    assigned
}

/// `a` at `t = 0` to `b` at `t = 1` (clamped), channel by channel.
pub(crate) fn mix(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let lerp = |x: u8, y: u8| {
        (f64::from(x) + t.clamp(0.0, 1.0) * (f64::from(y) - f64::from(x))).round() as u8
    };
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_keep_their_colour_and_colours_stay_distinct() {
        let colours: Vec<_> = (0..12).map(colour).collect();
        for (i, a) in colours.iter().enumerate() {
            for b in &colours[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn overlapping_band_fills_stay_light() {
        assert_eq!(band_fill_opacity(0), 0.1);
        assert_eq!(band_fill_opacity(1), 0.1);
        assert_eq!(band_fill_opacity(2), 0.1);
        assert!(band_fill_opacity(3) < 0.1);
        for n in 1..12 {
            let a = band_fill_opacity(n);
            assert!(a > 0.02 && a <= 0.1, "{n}: {a}");
            assert!(1.0 - (1.0 - a).powi(n as i32) <= 0.25, "{n}: {a}");
            assert!(band_fill_opacity(n + 1) <= a);
        }
        assert!(band_fill_opacity(5) < 0.06);
    }

    #[test]
    fn mix_runs_from_one_colour_to_the_other_and_clamps() {
        let (a, b) = (RGBColor(0, 100, 200), RGBColor(100, 200, 0));
        assert_eq!(mix(a, b, 0.0), a);
        assert_eq!(mix(a, b, 1.0), b);
        assert_eq!(mix(a, b, 0.5), RGBColor(50, 150, 100));
        assert_eq!(mix(a, b, -1.0), a);
        assert_eq!(mix(a, b, 2.0), b);
        assert_eq!(colour(0), PALETTE[0]);
    }
}
