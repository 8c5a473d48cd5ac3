//! The legend strips under the figures: entries flowed into centred rows.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::style::{ARM_COLOUR, BAND_EDGE_MARK, BAND_EDGE_WIDTH, CAMERA_COLOUR, FONT, LEGEND_SIZE};
use crate::{Area, DrawError};

/// Height of one row of a legend strip, and the strip's padding.
const LEGEND_ROW: u32 = 24;
const LEGEND_PAD: u32 = 10;

/// Legend symbols for the strips under the figures.
#[derive(Clone, Copy)]
pub(crate) enum Glyph {
    Line(RGBColor),
    Dashed(RGBColor),
    Box(RGBColor),
    /// A translucent band (of this fill opacity), edged, with its median line.
    Band(RGBColor, f64),
    /// A translucent band (of this fill opacity), edged, without a median line.
    Spread(RGBColor, f64),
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

pub(crate) fn legend_height(entries: &[(Glyph, &str)], width: u32) -> u32 {
    legend_rows(entries, width).len() as u32 * LEGEND_ROW + 2 * LEGEND_PAD
}

/// A legend centred in `area`, row by row.
pub(crate) fn draw_legend(area: &Area<'_>, entries: &[(Glyph, &str)]) -> Result<(), DrawError> {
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
        Glyph::Band(c, fill) => {
            draw_spread(area, c, fill, x, y)?;
            area.draw(&PathElement::new([(x, y), (end, y)], c.stroke_width(2)))
        }
        Glyph::Spread(c, fill) => draw_spread(area, c, fill, x, y),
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

/// A band's glyph as the learning curves draw a band: light fill, thin dashed edges above and
/// below (dashed by [`crate::style::dash_band_edges`], as the bands' edges).
fn draw_spread(area: &Area<'_>, c: RGBColor, fill: f64, x: i32, y: i32) -> Result<(), DrawError> {
    let end = x + GLYPH_WIDTH;
    area.draw(&Rectangle::new(
        [(x, y - 7), (end, y + 7)],
        c.mix(fill).filled(),
    ))?;
    let edge = c.mix(BAND_EDGE_MARK).stroke_width(BAND_EDGE_WIDTH);
    for dy in [-7, 7] {
        area.draw(&PathElement::new([(x, y + dy), (end, y + dy)], edge))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn an_over_long_entry_gets_a_row_of_its_own_and_rows_set_the_height() {
        let long = "an entry far too long for the strip it is meant to fit into";
        let entries = [(Glyph::Base, "a"), (Glyph::Base, long), (Glyph::Base, "b")];
        let rows = legend_rows(&entries, 200);
        assert_eq!(rows.iter().map(|r| r.len()).collect::<Vec<_>>(), [1, 1, 1]);
        assert_eq!(
            legend_height(&entries, 200),
            3 * LEGEND_ROW + 2 * LEGEND_PAD
        );
        assert_eq!(legend_height(&[], 200), 2 * LEGEND_PAD);
    }
}
