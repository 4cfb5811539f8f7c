//! The run picture: plotters draws frames, rectangles and lines; text is rasterised with
//! `ab_glyph` from the Ubuntu Light font embedded in `epaint_default_fonts` (the approach of
//! `reproduce`'s Figure 11: plotters is built without a font backend, so nothing here asks
//! plotters to draw text).
use std::path::Path;

use dastar_grid::Aabb;
use nalgebra::Point3;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::text::{Align, Area, Outcome, Text, decimals, nice_step};
use crate::fly::{Comparison, Variant};

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
/// A filled rectangle, two opposite corners in panel coordinates (m).
type Rect = ((f64, f64), (f64, f64));

/// Image width, pixels.
const WIDTH: u32 = 1000;
/// Left, right margins of both panels, pixels.
const SIDE: (u32, u32) = (60, 24);
/// Space above each panel for its title, and below it for the tick labels, pixels.
const TITLE: u32 = 64;
const BELOW: u32 = 34;

#[expect(
    clippy::needless_pass_by_value,
    reason = "a `map_err` adaptor takes the error by value"
)]
fn area_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// A plotted line: label, colour, width, points (already projected to the panel).
struct Line {
    label: &'static str,
    colour: RGBColor,
    width: u32,
    points: Vec<(f64, f64)>,
}

fn lines(c: &Comparison, project: fn(&Point3<f64>) -> (f64, f64)) -> Vec<Line> {
    let flown = |v: Variant| -> Vec<(f64, f64)> {
        c.row(v)
            .map(|r| r.flight.positions().map(|p| project(&p)).collect())
            .unwrap_or_default()
    };
    let path = |ps: &[Point3<f64>]| ps.iter().map(project).collect::<Vec<_>>();
    vec![
        Line {
            label: "A* path (Euclidean)",
            colour: RGBColor(120, 120, 220),
            width: 1,
            points: path(&c.astar_raw.points),
        },
        Line {
            label: "DA* raw path",
            colour: RGBColor(230, 150, 40),
            width: 1,
            points: path(c.dastar.as_ref().map_or(&[], |d| &d.raw.points)),
        },
        Line {
            label: "DA* smoothed curve",
            colour: RGBColor(200, 30, 30),
            width: 2,
            points: path(c.dastar.as_ref().map_or(&[], |d| &d.samples)),
        },
        Line {
            label: "flown: Original A*",
            colour: RGBColor(20, 40, 160),
            width: 2,
            points: flown(Variant::OriginalAStar),
        },
        Line {
            label: "flown: DA* triplet",
            colour: RGBColor(20, 150, 60),
            width: 2,
            points: flown(Variant::DaStarTriplet),
        },
        Line {
            label: "flown: DA* trajectory",
            colour: RGBColor(160, 30, 160),
            width: 1,
            points: flown(Variant::DaStarTrajectory),
        },
    ]
}

/// The obstacles of one panel, split by where they lie along the axis the panel projects away,
/// against the slab the paths fly in.
struct Rects {
    /// Boxes that overlap the slab, drawn dark.
    near: Vec<Rect>,
    /// In the top view, every box not wholly above the slab, with its top, drawn coloured by
    /// height from light (low) to dark (high), the lower first: seen from above, an aerial scan
    /// or a city is a relief map of its surface rather than one grey sheet, and the tallest
    /// obstacles stand out. Empty in the side view.
    relief: Vec<(Rect, f64)>,
    /// The others, drawn light underneath: on a many-storey voxel map the floors and ceilings
    /// above and below the flight would otherwise cover the whole top view.
    far: Vec<Rect>,
}

impl Rects {
    /// Projects `boxes` with `project` and clips them to the panel's `window` (x range,
    /// y range), dropping those outside it; a box is near when its extent along `axis`
    /// overlaps `slab`; with `relief`, every box not wholly above the slab goes to `relief`
    /// instead.
    fn split(
        boxes: &[Aabb],
        axis: usize,
        slab: (f64, f64),
        project: fn(&Point3<f64>) -> (f64, f64),
        window: ((f64, f64), (f64, f64)),
        relief: bool,
    ) -> Self {
        let (mut near, mut heights, mut far) = (Vec::new(), Vec::new(), Vec::new());
        let ((wx0, wx1), (wy0, wy1)) = window;
        for b in boxes {
            let ((x0, y0), (x1, y1)) = (project(&b.min), project(&b.max));
            let (x0, x1, y0, y1) = (x0.max(wx0), x1.min(wx1), y0.max(wy0), y1.min(wy1));
            if x0 > x1 || y0 > y1 {
                continue;
            }
            let rect = ((x0, y0), (x1, y1));
            if relief && b.min[axis] <= slab.1 {
                heights.push((rect, b.max[axis]));
            } else if b.max[axis] >= slab.0 && b.min[axis] <= slab.1 {
                near.push(rect);
            } else {
                far.push(rect);
            }
        }
        heights.sort_by(|a, b| a.1.total_cmp(&b.1));
        Self {
            near,
            relief: heights,
            far,
        }
    }

    /// The lowest and highest top of the relief boxes, or `None` when there are none.
    fn relief_range(&self) -> Option<(f64, f64)> {
        let (lo, hi) = self
            .relief
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, z)| {
                (lo.min(z), hi.max(z))
            });
        (lo <= hi).then_some((lo, hi))
    }
}

/// The relief colour of height `z` in `range`: pale sand at the bottom to dark umber at the top,
/// away from the hues of the paths.
fn relief_colour(z: f64, range: (f64, f64)) -> RGBColor {
    const LOW: [f64; 3] = [244.0, 238.0, 214.0];
    const HIGH: [f64; 3] = [96.0, 78.0, 58.0];
    let t = if range.1 > range.0 {
        ((z - range.0) / (range.1 - range.0)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let mix = |a: f64, b: f64| (a + t * (b - a)).round() as u8;
    RGBColor(
        mix(LOW[0], HIGH[0]),
        mix(LOW[1], HIGH[1]),
        mix(LOW[2], HIGH[2]),
    )
}

#[cfg(test)]
#[test]
fn relief_colours_darken_with_height_and_tops_are_drawn_last() {
    let dark = |c: RGBColor| u32::from(c.0) + u32::from(c.1) + u32::from(c.2);
    let range = (100.0, 140.0);
    assert!(dark(relief_colour(100.0, range)) > dark(relief_colour(120.0, range)));
    assert!(dark(relief_colour(120.0, range)) > dark(relief_colour(140.0, range)));
    // Out of range clamps; a flat relief takes the middle colour.
    assert_eq!(relief_colour(90.0, range), relief_colour(100.0, range));
    assert_eq!(relief_colour(5.0, (5.0, 5.0)), relief_colour(120.0, range));
    // Seen from above, ground columns under the flight and one reaching into it are coloured,
    // sorted by their tops; one wholly above the flight is far.
    let boxes = [
        Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 130.0)).unwrap(),
        Aabb::new(Point3::new(1.0, 0.0, 0.0), Point3::new(2.0, 1.0, 110.0)).unwrap(),
        Aabb::new(Point3::new(2.0, 0.0, 0.0), Point3::new(3.0, 1.0, 150.0)).unwrap(),
        Aabb::new(Point3::new(3.0, 0.0, 170.0), Point3::new(4.0, 1.0, 171.0)).unwrap(),
    ];
    let window = ((0.0, 10.0), (0.0, 10.0));
    let rects = Rects::split(&boxes, 2, (145.0, 160.0), |p| (p.x, p.y), window, true);
    let tops: Vec<f64> = rects.relief.iter().map(|&(_, z)| z).collect();
    assert_eq!(tops, [110.0, 130.0, 150.0]);
    assert_eq!((rects.near.len(), rects.far.len()), (0, 1));
    assert_eq!(rects.relief_range(), Some((110.0, 150.0)));
    // The side view keeps the near/far split.
    let side = Rects::split(&boxes, 2, (145.0, 160.0), |p| (p.x, p.y), window, false);
    assert!(side.relief.is_empty() && (side.near.len(), side.far.len()) == (1, 3));
}

/// The range of coordinate `axis` over every drawn path and flight, grown by `margin_m`.
fn slab(c: &Comparison, axis: usize, margin_m: f64) -> (f64, f64) {
    let none = Vec::new();
    let paths = [
        &c.astar_raw.points,
        c.dastar.as_ref().map_or(&none, |d| &d.raw.points),
        c.dastar.as_ref().map_or(&none, |d| &d.samples),
    ];
    let flights = c.rows.iter().flat_map(|r| r.flight.positions());
    let (lo, hi) = paths
        .iter()
        .flat_map(|ps| ps.iter().copied())
        .chain(flights)
        .map(|p| p[axis])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    (lo - margin_m, hi + margin_m)
}

/// The least margin shown around the paths on a map larger than them, m.
const VIEW_PAD_M: f64 = 20.0;
/// The tallest panel at the common scale, pixels.
const MAX_PANEL_H: f64 = 2000.0;

/// The range of `axis` drawn: the paths' range grown by a quarter of itself (at least
/// [`VIEW_PAD_M`]) and cut to the map's `bounds`, so a flight across a small part of a large
/// voxel map is not a few pixels wide. On the paper scene it is the whole map.
fn window(c: &Comparison, axis: usize, bounds: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = slab(c, axis, 0.0);
    if lo > hi {
        return bounds;
    }
    let pad = (0.25 * (hi - lo)).max(VIEW_PAD_M);
    // Never cut off a flight that strays past the bounds.
    (
        (lo - pad).max(bounds.0.min(lo)),
        (hi + pad).min(bounds.1.max(hi)),
    )
}

/// `range` widened to at least `span`, about its centre, inside `limits` where they allow.
fn widen(range: (f64, f64), span: f64, limits: (f64, f64)) -> (f64, f64) {
    if range.1 - range.0 >= span {
        return range;
    }
    let span = span.min(limits.1 - limits.0).max(range.1 - range.0);
    let lo = (0.5 * (range.0 + range.1) - 0.5 * span)
        .min(limits.1 - span)
        .max(limits.0)
        // …but never so far inside the limits that a flight straying past them is cut off.
        .min(range.0)
        .max(range.1 - span);
    (lo, lo + span)
}

#[cfg(test)]
#[test]
fn widen_keeps_a_range_that_strays_past_the_limits() {
    // Inside the limits: centred, then pushed inside.
    assert_eq!(widen((4.0, 6.0), 4.0, (0.0, 100.0)), (3.0, 7.0));
    assert_eq!(widen((0.0, 2.0), 4.0, (0.0, 100.0)), (0.0, 4.0));
    // A flight 1 m past the lower limit stays in view.
    let (lo, hi) = widen((-1.0, 1.0), 4.0, (0.0, 100.0));
    assert!(
        lo <= -1.0 && hi >= 1.0 && (hi - lo - 4.0).abs() < 1e-12,
        "{lo}..{hi}"
    );
}

/// Pixels each tick label of a vertical axis needs (13 px text and a gap).
const TICK_ROW_PX: f64 = 18.0;
/// Pixels between two tick labels of a horizontal axis.
const TICK_GAP_PX: f64 = 12.0;

/// The tick step of an axis spanning `range` (m) over `pixels`: about eight ticks, fewer where
/// neighbouring labels (each `room(label)` pixels wide along the axis) would overlap, down to
/// one tick per axis on a very thin one.
fn tick_step(range: (f64, f64), pixels: f64, room: impl Fn(&str) -> f64) -> f64 {
    let span = (range.1 - range.0).max(f64::MIN_POSITIVE);
    let mut step = nice_step(span, 8.0);
    while step < span {
        let digits = decimals(step);
        let widest = [range.0, range.1]
            .iter()
            .map(|v| room(&format!("{:.digits$}", (v / step).round() * step)))
            .fold(0.0, f64::max);
        if pixels * step / span >= widest {
            break;
        }
        // The next round step: 1 → 2 → 5 → 10.
        step = nice_step(1.5 * step, 1.0);
    }
    step
}

#[cfg(test)]
#[test]
fn tick_labels_never_overlap_on_thin_axes() {
    // 0..60 m over 40 px with labels 18 px apart: at most two labels fit, so the step is 50.
    let room = |_: &str| 18.0;
    let step = tick_step((0.0, 60.0), 40.0, room);
    assert!(40.0 * step / 60.0 >= 18.0, "step {step}");
    assert!((step - 50.0).abs() < 1e-9, "step {step}");
    // A wide axis keeps about eight ticks.
    assert!((tick_step((0.0, 60.0), 900.0, room) - 10.0).abs() < 1e-9);
    // Labels 40 px wide on 300 px of a 1000 m axis: 100 m steps would give 30 px apart.
    let step = tick_step((0.0, 1000.0), 300.0, |_| 40.0);
    assert!(300.0 * step / 1000.0 >= 40.0, "step {step}");
}

/// One panel: a frame with metre ticks, filled obstacle rectangles, then the lines.
#[expect(
    clippy::too_many_arguments,
    reason = "one call per panel, all positional data"
)]
fn panel(
    root: &Area<'_>,
    area: &Area<'_>,
    text: &Text,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
    rects: &Rects,
    lines: &[Line],
) -> Outcome {
    let mut chart: Chart<'_, '_> = ChartBuilder::on(&area.margin(TITLE, BELOW, SIDE.0, SIDE.1))
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(area_error)?;
    let grid = RGBColor(230, 230, 230);
    for (horizontal, (lo, hi)) in [(false, x), (true, y)] {
        // The axis's length on the image: x runs right, y up (backend y grows down).
        let pixels = if horizontal {
            f64::from(chart.backend_coord(&(x.0, y.0)).1 - chart.backend_coord(&(x.0, y.1)).1)
        } else {
            f64::from(chart.backend_coord(&(x.1, y.0)).0 - chart.backend_coord(&(x.0, y.0)).0)
        };
        let step = tick_step((lo, hi), pixels, |label| {
            if horizontal {
                TICK_ROW_PX
            } else {
                f64::from(text.width(label, 13.0)) + TICK_GAP_PX
            }
        });
        let digits = decimals(step);
        let mut v = (lo / step).ceil() * step;
        while v <= hi + 1e-9 {
            let ends = if horizontal {
                vec![(x.0, v), (x.1, v)]
            } else {
                vec![(v, y.0), (v, y.1)]
            };
            chart
                .draw_series(std::iter::once(PathElement::new(
                    ends,
                    grid.stroke_width(1),
                )))
                .map_err(area_error)?;
            // A tick at zero reached from below prints as "-0" unless snapped.
            let shown = if v.abs() < 1e-9 * step { 0.0 } else { v };
            let label = format!("{shown:.digits$}");
            if horizontal {
                let (px, py) = chart.backend_coord(&(x.0, v));
                // Right-aligned against the frame: a long label (UTM northings, "-1000")
                // grows into the margin, never over the frame.
                text.draw(root, &label, 13.0, (px - 5, py), Align::Right, false)?;
            } else {
                let (px, py) = chart.backend_coord(&(v, y.0));
                text.draw(root, &label, 13.0, (px, py + 12), Align::Centre, false)?;
            }
            v += step;
        }
    }
    chart
        .draw_series(
            rects
                .far
                .iter()
                .map(|&(a, b)| Rectangle::new([a, b], RGBColor(222, 224, 228).filled())),
        )
        .map_err(area_error)?;
    let relief = rects.relief_range();
    chart
        .draw_series(rects.relief.iter().map(|&(r, z)| {
            Rectangle::new(
                [r.0, r.1],
                relief_colour(z, relief.unwrap_or((z, z))).filled(),
            )
        }))
        .map_err(area_error)?;
    chart
        .draw_series(
            rects
                .near
                .iter()
                .map(|&(a, b)| Rectangle::new([a, b], RGBColor(150, 155, 165).mix(0.75).filled())),
        )
        .map_err(area_error)?;
    for line in lines {
        chart
            .draw_series(LineSeries::new(
                line.points.iter().copied(),
                line.colour.stroke_width(line.width),
            ))
            .map_err(area_error)?;
    }
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x.0, y.0), (x.1, y.1)],
            BLACK.stroke_width(1),
        )))
        .map_err(area_error)?;
    let (left, top) = chart.backend_coord(&(x.0, y.1));
    text.draw(root, title, 17.0, (left, top - 40), Align::Left, false)?;
    // Legend: one row above the frame.
    let mut lx = left;
    for line in lines {
        let ly = top - 16;
        root.draw(&PathElement::new(
            vec![(lx, ly), (lx + 20, ly)],
            line.colour.stroke_width(2),
        ))
        .map_err(area_error)?;
        text.draw(root, line.label, 12.0, (lx + 24, ly), Align::Left, false)?;
        lx += 24 + 8 * line.label.len() as i32 - 4;
    }
    Ok(())
}

/// Draws the top view (x–y) above the side view (x–z).
pub(super) fn draw(c: &Comparison, path: &Path) -> Outcome {
    let text = Text::new()?;
    let b = &c.bounds;
    let bounds = |a: usize| (b.min[a], b.max[a]);
    let (x, y, z) = (
        window(c, 0, bounds(0)),
        window(c, 1, bounds(1)),
        window(c, 2, bounds(2)),
    );
    let plot_w = f64::from(WIDTH - SIDE.0 - SIDE.1);
    // Wide enough that neither panel passes MAX_PANEL_H at the common scale.
    let x = widen(
        x,
        (y.1 - y.0).max(z.1 - z.0) * plot_w / MAX_PANEL_H,
        bounds(0),
    );
    // Same metres per pixel in both panels and both axes.
    let scale = plot_w / (x.1 - x.0).max(1e-9);
    let height = |span: f64| (span * scale).round().clamp(50.0, MAX_PANEL_H) as u32 + TITLE + BELOW;
    let (top_h, side_h) = (height(y.1 - y.0), height(z.1 - z.0));
    let root = BitMapBackend::new(path, (WIDTH, top_h + side_h)).into_drawing_area();
    root.fill(&WHITE).map_err(area_error)?;
    let (upper, lower) = root.split_vertically(top_h);

    // An obstacle the UAV sphere could touch overlaps the paths' slab grown by its radius.
    let margin = c.dastar.as_ref().map_or_else(
        || {
            c.rows
                .first()
                .and_then(|r| r.metrics.uav_radius_m)
                .unwrap_or(0.0)
        },
        |d| d.certified_radius_m,
    );
    let top_rects = Rects::split(
        &c.obstacles,
        2,
        slab(c, 2, margin),
        |p| (p.x, p.y),
        (x, y),
        true,
    );
    let side_rects = Rects::split(
        &c.obstacles,
        1,
        slab(c, 1, margin),
        |p| (p.x, p.z),
        (x, z),
        false,
    );
    let title = |view: &str, rects: &Rects, slab_name: &str| {
        let relief = rects.relief_range().map(|(lo, hi)| {
            let digits = usize::from(hi - lo < 10.0);
            format!("; obstacle tops {lo:.digits$} m (light) to {hi:.digits$} m (dark)")
        });
        match (relief, rects.far.is_empty()) {
            (None, true) => view.to_owned(),
            (Some(relief), true) => format!("{view}{relief}"),
            (Some(relief), false) => format!("{view}{relief}; light grey: above the flight"),
            (None, false) => {
                format!("{view}; light grey: obstacles outside the flown {slab_name}")
            }
        }
    };
    panel(
        &root,
        &upper,
        &text,
        &title("Top view (x east, y north; m)", &top_rects, "heights"),
        x,
        y,
        &top_rects,
        &lines(c, |p| (p.x, p.y)),
    )?;
    panel(
        &root,
        &lower,
        &text,
        &title("Side view (x east, z up; m)", &side_rects, "y range"),
        x,
        z,
        &side_rects,
        &lines(c, |p| (p.x, p.z)),
    )?;
    root.present().map_err(area_error)?;
    Ok(())
}
