//! Text for the pictures, rasterised with `ab_glyph` from the Ubuntu Light font embedded in
//! `epaint_default_fonts`, so a picture looks the same on a machine without fonts, and the tick
//! steps of their axes.
//!
//! plotters is built without a font backend (see the root `Cargo.toml`), so no picture may ask
//! plotters itself to draw text: no captions, label areas, mesh labels or series legends.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters::coord::Shift;
use plotters::prelude::*;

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

/// Text drawn pixel by pixel with `ab_glyph`.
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
pub(crate) fn decimals(step: f64) -> usize {
    (-step.log10().floor()).max(0.0) as usize
}

impl Text {
    /// The width of `text` at `size_px`, pixels.
    pub(crate) fn width(&self, text: &str, size_px: f32) -> f32 {
        let scaled = self.font.as_scaled(PxScale::from(size_px));
        let mut width = 0.0;
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                width += scaled.kern(p, id);
            }
            width += scaled.h_advance(id);
            previous = Some(id);
        }
        width
    }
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
