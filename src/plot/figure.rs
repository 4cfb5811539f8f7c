//! Figure 11 as a PNG: plotters draws the frame, grid, lines, points and error bars; text (title,
//! tick labels, axis titles, legend) is drawn by [`Text`].

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::text::{Align, Area, Outcome, Text, decimals, nice_step};
use crate::reproduce::{Stats, SummaryRow, Table2};

/// Image size in pixels.
const SIZE: (u32, u32) = (900, 600);
/// Plot area margins in pixels: top, bottom, left, right.
const MARGINS: (u32, u32, u32, u32) = (84, 70, 86, 24);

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
