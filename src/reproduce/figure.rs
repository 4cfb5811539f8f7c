//! Figure 11 as a PNG: plotters draws the frame, grid, lines, points and error bars; text (title,
//! tick labels, axis titles, legend) is rasterised here with `ab_glyph` from the Ubuntu Light font
//! embedded in `epaint_default_fonts`, so the figure looks the same on a machine without fonts.
//!
//! plotters is built without a font backend (see the root `Cargo.toml`), so nothing below may ask
//! plotters itself to draw text: no captions, label areas, mesh labels or series legends.

use std::path::Path;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{Stats, SummaryRow, Table2};

/// Image size in pixels.
const SIZE: (u32, u32) = (900, 600);
/// Plot area margins in pixels: top, bottom, left, right.
const MARGINS: (u32, u32, u32, u32) = (84, 70, 86, 24);

pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
pub(crate) type Outcome = std::result::Result<(), String>;

/// How a label sits on its anchor point.
#[derive(Clone, Copy)]
pub(crate) enum Align {
    /// Anchor at the label's left end, vertically centred.
    Left,
    /// Anchor at the label's centre.
    Centre,
    /// Anchor at the label's right end, vertically centred.
    Right,
}

/// Text drawn pixel by pixel with `ab_glyph` (also used by `dastar::fly`'s run picture).
pub(crate) struct Text {
    font: FontRef<'static>,
}

impl Text {
    pub(crate) fn new() -> std::result::Result<Self, String> {
        FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT)
            .map(|font| Self { font })
            .map_err(|e| format!("the embedded font does not load: {e}"))
    }

    /// Draws `text` in black at `size_px`, anchored at `at` (backend pixels) as `align` says;
    /// `vertical` turns it 90° counter-clockwise (reading upwards).
    pub(crate) fn draw(
        &self,
        area: &Area<'_>,
        text: &str,
        size_px: f32,
        at: (i32, i32),
        align: Align,
        vertical: bool,
    ) -> Outcome {
        let scale = PxScale::from(size_px);
        let scaled = self.font.as_scaled(scale);
        let ascent = scaled.ascent();
        let height = ascent - scaled.descent();
        // Lay the glyphs out along a baseline at y = ascent, x from 0.
        let mut glyphs = Vec::with_capacity(text.len());
        let mut caret = 0.0f32;
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                caret += scaled.kern(p, id);
            }
            glyphs.push(id.with_scale_and_position(scale, point(caret, ascent)));
            caret += scaled.h_advance(id);
            previous = Some(id);
        }
        let width = caret;
        // Offset of the text box's top-left corner from the anchor, in the text's own frame.
        let dx = match align {
            Align::Left => 0.0,
            Align::Centre => -width / 2.0,
            Align::Right => -width,
        };
        let dy = -height / 2.0;
        let mut failure = None;
        for glyph in glyphs {
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue; // a space
            };
            let bounds = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                if coverage <= 0.0 || failure.is_some() {
                    return;
                }
                let (lx, ly) = (bounds.min.x + gx as f32 + dx, bounds.min.y + gy as f32 + dy);
                let (px, py) = if vertical {
                    // Rotate the text frame 90° counter-clockwise about the anchor.
                    (at.0 + ly.round() as i32, at.1 - lx.round() as i32)
                } else {
                    (at.0 + lx.round() as i32, at.1 + ly.round() as i32)
                };
                let ink = BLACK.mix(f64::from(coverage.min(1.0)));
                if let Err(e) = area.draw_pixel((px, py), &ink) {
                    failure = Some(e.to_string());
                }
            });
        }
        failure.map_or(Ok(()), Err)
    }
}

/// A round step giving about `target` intervals over `span`: 1, 2 or 5 times a power of ten.
pub(crate) fn nice_step(span: f64, target: f64) -> f64 {
    let raw = (span / target).max(f64::MIN_POSITIVE);
    let magnitude = 10f64.powf(raw.log10().floor());
    let mantissa = raw / magnitude;
    let nice = if mantissa <= 1.0 {
        1.0
    } else if mantissa <= 2.0 {
        2.0
    } else if mantissa <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * magnitude
}

/// Digits after the decimal point that show multiples of `step` exactly enough.
fn decimals(step: f64) -> usize {
    (-step.log10().floor()).max(0.0) as usize
}

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One plotted series: its legend label, `(obstacles, stats)` points, sideways offset, colour.
type Series<'a> = (&'static str, &'a [(f64, Stats)], f64, RGBColor);

#[expect(
    clippy::needless_pass_by_value,
    reason = "a `map_err` adaptor takes the error by value"
)]
fn area_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// Draws Figure 11 of `table` into the PNG at `path`.
pub(super) fn draw(table: &Table2, path: &Path) -> Outcome {
    let text = Text::new()?;
    let summary = table.summary();
    let series = |pick: fn(&SummaryRow) -> Option<Stats>| -> Vec<(f64, Stats)> {
        summary
            .iter()
            .filter_map(|r| pick(r).map(|s| (r.obstacles as f64, s)))
            .collect()
    };
    let astar = series(|r| r.astar_ms);
    let dastar = series(|r| r.dastar_ms);

    let top = astar
        .iter()
        .chain(&dastar)
        .map(|(_, s)| s.max)
        .fold(0.0, f64::max)
        .max(1e-3);
    let y_step = nice_step(top, 6.0);
    let y_max = (top * 1.08 / y_step).ceil() * y_step;
    let counts: Vec<f64> = summary.iter().map(|r| r.obstacles as f64).collect();
    let lowest = counts.iter().copied().fold(f64::INFINITY, f64::min);
    let highest = counts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((highest - lowest) * 0.25).max(2.5);
    let (x_lo, x_hi) = if lowest.is_finite() {
        (lowest - pad, highest + pad)
    } else {
        (0.0, 1.0)
    };
    // The two series sit either side of each count so their bars do not overlap.
    let offset = 0.04 * (x_hi - x_lo);
    let styled: [Series<'_>; 2] = [
        ("A* (search)", &astar, -offset, BLUE),
        ("DA* (search + path generation)", &dastar, offset, RED),
    ];

    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(area_error)?;
    let (mt, mb, ml, mr) = MARGINS;
    let plot_area = root.margin(mt, mb, ml, mr);
    let mut chart = ChartBuilder::on(&plot_area)
        .build_cartesian_2d(x_lo..x_hi, 0.0..y_max)
        .map_err(area_error)?;
    draw_grid(&root, &mut chart, &text, &counts, y_step)?;
    draw_data(&mut chart, &styled)?;
    draw_titles(&root, &text, table.config.maps, &styled)?;
    root.present().map_err(area_error)?;
    Ok(())
}

/// Grid lines, tick labels (y every `y_step`, x at each obstacle count) and the frame.
fn draw_grid(
    root: &Area<'_>,
    chart: &mut Chart<'_, '_>,
    text: &Text,
    counts: &[f64],
    y_step: f64,
) -> Outcome {
    let (x_range, y_range) = (chart.x_range(), chart.y_range());
    let (x_lo, x_hi, y_max) = (x_range.start, x_range.end, y_range.end);
    let grid = RGBColor(225, 225, 225);
    let y_digits = decimals(y_step);
    let mut k = 0.0;
    while k * y_step <= y_max + 1e-9 * y_step {
        let y = k * y_step;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x_lo, y), (x_hi, y)],
                grid.stroke_width(1),
            )))
            .map_err(area_error)?;
        let (px, py) = chart.backend_coord(&(x_lo, y));
        let label = format!("{y:.y_digits$}");
        text.draw(root, &label, 15.0, (px - 8, py), Align::Right, false)?;
        k += 1.0;
    }
    for &x in counts {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x, 0.0), (x, y_max)],
                grid.stroke_width(1),
            )))
            .map_err(area_error)?;
        let (px, py) = chart.backend_coord(&(x, 0.0));
        let label = format!("{x:.0}");
        text.draw(root, &label, 15.0, (px, py + 16), Align::Centre, false)?;
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x_lo, 0.0), (x_hi, y_max)],
            BLACK.stroke_width(1),
        )))
        .map_err(area_error)?;
    Ok(())
}

/// Each series: the means joined by a line, min–max error bars, a dot at each mean.
fn draw_data(chart: &mut Chart<'_, '_>, styled: &[Series<'_>]) -> Outcome {
    for &(_, points, dx, colour) in styled {
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|(x, s)| (x + dx, s.mean)),
                colour.stroke_width(2),
            ))
            .map_err(area_error)?;
        chart
            .draw_series(points.iter().map(|(x, s)| {
                ErrorBar::new_vertical(x + dx, s.min, s.mean, s.max, colour.stroke_width(2), 12)
            }))
            .map_err(area_error)?;
        chart
            .draw_series(
                points
                    .iter()
                    .map(|(x, s)| Circle::new((x + dx, s.mean), 5, colour.filled())),
            )
            .map_err(area_error)?;
    }
    Ok(())
}

/// The title, the axis titles and the legend (one row between the title and the frame).
fn draw_titles(root: &Area<'_>, text: &Text, maps: usize, styled: &[Series<'_>]) -> Outcome {
    let (width, height) = (SIZE.0 as i32, SIZE.1 as i32);
    let (mt, mb, ml, mr) = MARGINS;
    let (mt, mb, ml, mr) = (mt as i32, mb as i32, ml as i32, mr as i32);
    let title = format!("Plan time vs number of obstacles ({maps} maps each; mean, min–max bars)");
    text.draw(root, &title, 21.0, (width / 2, 24), Align::Centre, false)?;
    let centre_x = (ml + width - mr) / 2;
    let below = (centre_x, height - mb / 3);
    text.draw(
        root,
        "Number of obstacles",
        17.0,
        below,
        Align::Centre,
        false,
    )?;
    let left = (ml / 4, (mt + height - mb) / 2);
    text.draw(root, "Time (ms)", 17.0, left, Align::Centre, true)?;

    let entry_w = [150, 290];
    let legend_w: i32 = entry_w.iter().sum();
    let (mut x, y) = ((width - legend_w) / 2, mt - 22);
    for (&(label, _, _, colour), w) in styled.iter().zip(entry_w) {
        root.draw(&PathElement::new(
            vec![(x, y), (x + 26, y)],
            colour.stroke_width(2),
        ))
        .map_err(area_error)?;
        root.draw(&Circle::new((x + 13, y), 4, colour.filled()))
            .map_err(area_error)?;
        text.draw(root, label, 15.0, (x + 34, y), Align::Left, false)?;
        x += w;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn nice_steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_relative_eq!(nice_step(12.0, 6.0), 2.0);
        assert_relative_eq!(nice_step(0.9, 6.0), 0.2);
        assert_relative_eq!(nice_step(25.0, 6.0), 5.0);
        assert_relative_eq!(nice_step(60.0, 6.0), 10.0);
        assert_eq!(decimals(2.0), 0);
        assert_eq!(decimals(0.2), 1);
        assert_eq!(decimals(0.05), 2);
    }

    #[test]
    fn the_embedded_font_loads() {
        let text = Text::new().unwrap();
        assert!(text.font.glyph_count() > 100);
    }
}
