//! Files of an airspace for people: a Foxglove MCAP of every drone over time and a top view.

use std::path::Path;

use dastar_quadsim::{Box3, McapLog, Rgba};
use plotters::prelude::*;

use super::airspace::Airspace;
use super::error::{FleetError, Result};

/// Edge of the cube each drone is drawn as in the MCAP log, m (larger than a drone, so a city
/// of them stays visible).
const DRONE_CUBE_M: f64 = 4.0;

/// The MCAP topic of the drones.
pub const TOPIC_FLEET: &str = "/fleet/drones";

/// Pixel size of the top view.
const TOP_VIEW_PX: u32 = 1600;

/// Writes a Foxglove MCAP log to `path`: the obstacles, then every `step_s` seconds of the
/// airspace's clock (from its first departure, or 0 if earlier) one cube per drone in the air
/// at its track's position on [`TOPIC_FLEET`]. Log time 0 is the clock's 0.
///
/// # Errors
/// [`FleetError::Invalid`] for a step that is not finite and positive or that would write more
/// than a million frames; [`FleetError::Dastar`] when the log cannot be written.
pub fn write_mcap(airspace: &Airspace, path: &Path, step_s: f64) -> Result<()> {
    let flights: Vec<_> = airspace.reservations().map(|r| &r.flight).collect();
    let start = flights
        .iter()
        .map(|f| f.window_s().0)
        .fold(f64::INFINITY, f64::min)
        .max(0.0);
    let end = flights.iter().map(|f| f.window_s().1).fold(0.0, f64::max);
    let frames = ((end - start) / step_s).ceil();
    if !(step_s.is_finite() && step_s > 0.0 && frames <= 1e6) {
        return Err(FleetError::Invalid {
            field: "step_s",
            reason: format!("must be finite, positive and give at most 1e6 frames, got {step_s}"),
        });
    }
    let mut log = McapLog::create(path)?;
    let boxes: Vec<Box3> = airspace
        .world()
        .boxes()
        .iter()
        .map(|b| Box3::new(b.min, b.max))
        .collect::<std::result::Result<_, _>>()?;
    log.write_obstacles(&boxes)?;
    let color = Rgba::new(0.9, 0.3, 0.1, 1.0);
    let half = nalgebra::Vector3::repeat(DRONE_CUBE_M / 2.0);
    let mut cubes = Vec::new();
    for k in 0..=frames as usize {
        let t = (start + k as f64 * step_s).min(end);
        cubes.clear();
        for f in &flights {
            let (lo, hi) = f.window_s();
            if (lo..=hi).contains(&t) {
                let p = f.position(t);
                cubes.push(Box3::new(p - half, p + half)?);
            }
        }
        log.write_boxes_at(TOPIC_FLEET, t, &cubes, color)?;
    }
    log.finish()?;
    Ok(())
}

/// A colour for `x ∈ [0, 1]` along blue → green → yellow (early to late departures).
fn ramp(x: f64) -> RGBColor {
    let stops = [
        (68.0, 1.0, 84.0),
        (33.0, 145.0, 140.0),
        (253.0, 231.0, 37.0),
    ];
    let x = x.clamp(0.0, 1.0) * 2.0;
    let i = (x.floor() as usize).min(1);
    let w = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * w).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Draws a top view of the map into a PNG at `path`: obstacle footprints in grey and every
/// reservation's route, coloured by departure from blue (first) to yellow (last). No text, so
/// no font is needed.
///
/// # Errors
/// [`FleetError::Invalid`] (`path`) when the image cannot be drawn or written.
pub fn plot_top_view(airspace: &Airspace, path: &Path) -> Result<()> {
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let (lo, hi) = airspace.bounds();
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        let scale = f64::from(TOP_VIEW_PX) / w.max(h);
        let size = ((w * scale).ceil() as u32, (h * scale).ceil() as u32);
        let px = |x: f64, y: f64| {
            (
                ((x - lo.x) * scale) as i32,
                (f64::from(size.1) - (y - lo.y) * scale) as i32,
            )
        };
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)?;
        for b in airspace.world().boxes() {
            root.draw(&Rectangle::new(
                [px(b.min.x, b.max.y), px(b.max.x, b.min.y)],
                RGBColor(200, 200, 200).filled(),
            ))?;
        }
        let rs: Vec<_> = airspace.reservations().collect();
        let first = rs
            .iter()
            .map(|r| r.departure_s())
            .fold(f64::INFINITY, f64::min);
        let last = rs
            .iter()
            .map(|r| r.departure_s())
            .fold(f64::NEG_INFINITY, f64::max);
        let span = (last - first).max(1e-9);
        for r in &rs {
            let points: Vec<(i32, i32)> = r.route.iter().map(|p| px(p.x, p.y)).collect();
            let color = ramp((r.departure_s() - first) / span);
            root.draw(&PathElement::new(points, color.stroke_width(1)))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| FleetError::Invalid {
        field: "path",
        reason: format!("{}: {e}", path.display()),
    })
}
