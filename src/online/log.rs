//! Files of an exploration for people: a Foxglove MCAP of the loop over time ([`ExploreLog`])
//! and a top view ([`plot_explore`]).

use std::path::{Path, PathBuf};

use nalgebra::Point3;
use plotters::prelude::*;
use serde_json::json;

use super::{ExploreOutcome, ExploreResult, Observation, TrueWorld};
use crate::fly::write_movers;
use crate::grid::occupancy::{CellState, OccupancyMap};
use crate::quadsim::{
    Box3, LineStyle, McapLog, Rgba, STATE_PITCH, STATE_ROLL, STATE_YAW, TOPIC_OCCUPIED_CELLS,
};
use crate::{Error, Result};

/// The MCAP topic of the sensor's returns (`foxglove.PointCloud`).
pub const TOPIC_SCAN: &str = "/explore/scan";
/// The MCAP topic of the committed trajectory (a line strip, replaced at every replan logged).
pub const TOPIC_COMMITTED: &str = "/explore/committed";
/// The MCAP topic of the global route on the belief (a line strip).
pub const TOPIC_ROUTE: &str = "/explore/route";

/// Pixels along the longer side of the top view.
const TOP_VIEW_PX: f64 = 1600.0;

/// How often [`ExploreLog`] logs each kind of content, in simulated seconds or replans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExploreLogOptions {
    /// Seconds between two snapshots of the belief's occupied cells (on
    /// [`TOPIC_OCCUPIED_CELLS`]); the final belief is always logged. Default 1.
    pub map_period_s: f64,
    /// Seconds between two logged scans (on [`TOPIC_SCAN`]). Default 1 (a 16 × 1024 lidar
    /// scan is up to 200 kB).
    pub scan_period_s: f64,
    /// The committed trajectory and the global route are logged at every `plan_every`-th
    /// replan (and whenever a replan extends the trajectory). Default 1.
    pub plan_every: usize,
}

impl Default for ExploreLogOptions {
    fn default() -> Self {
        Self {
            map_period_s: 1.0,
            scan_period_s: 1.0,
            plan_every: 1,
        }
    }
}

impl ExploreLogOptions {
    /// Checks the options.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for a period that is not finite and positive, or `plan_every`
    /// of 0.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [
            ("map_period_s", self.map_period_s),
            ("scan_period_s", self.scan_period_s),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidConfig {
                    field,
                    reason: format!("must be finite and positive, got {value}"),
                });
            }
        }
        if self.plan_every == 0 {
            return Err(Error::InvalidConfig {
                field: "plan_every",
                reason: "must be at least 1, got 0".to_owned(),
            });
        }
        Ok(())
    }
}

/// A Foxglove MCAP log of an exploration, written while it runs: the true buildings at `t = 0`,
/// then, as [`observe`](Self::observe) is called after each replan (pass it to
/// [`explore_watched`](super::explore_watched)), the belief's occupied cells filling in, the
/// scans, the committed trajectory and the global route; [`finish`](Self::finish) adds the
/// movers' boxes over time, the drone's flown pose and the metrics.
///
/// ```no_run
/// # use dastar::grid::{Aabb, Scene};
/// # use dastar::nalgebra::Point3;
/// # use dastar::nurbs::SpeedLimits;
/// use dastar::online::{ExploreConfig, ExploreLog, ExploreLogOptions, ExploreSensor, TrueWorld, explore_watched};
/// # let bounds = Aabb::new(Point3::origin(), Point3::new(40.0, 20.0, 6.0))?;
/// # let world = TrueWorld::from_scene(&Scene::new(bounds, vec![])?, 1.0)?;
/// # let (start, goal) = (Point3::new(5.5, 5.5, 3.5), Point3::new(35.5, 5.5, 3.5));
/// let mut log = ExploreLog::create("explore.mcap", &world, ExploreLogOptions::default())?;
/// let sensor = ExploreSensor::default_lidar()?;
/// let result = explore_watched(&world, start, goal, &sensor, &SpeedLimits::default(),
///     &ExploreConfig::default(), |o| log.observe(o))?;
/// log.finish(&world, &result)?;
/// # Ok::<(), dastar::Error>(())
/// ```
pub struct ExploreLog {
    log: McapLog,
    options: ExploreLogOptions,
    next_map_s: f64,
    next_scan_s: f64,
    replans: usize,
    /// The first error met while observing, returned by `finish`.
    error: Option<Error>,
    /// Reused list of occupied cell centres.
    cells: Vec<Point3<f64>>,
}

impl ExploreLog {
    /// Starts a log that will be committed to `path` and logs `world`'s static obstacles.
    ///
    /// # Errors
    /// As [`ExploreLogOptions::validate`]; [`Error::Sim`] when the file cannot be created
    /// beside `path` or a box is degenerate.
    pub fn create(
        path: impl AsRef<Path>,
        world: &TrueWorld,
        options: ExploreLogOptions,
    ) -> Result<Self> {
        options.validate()?;
        let mut log = McapLog::create(path)?;
        let boxes = world
            .boxes()
            .boxes()
            .iter()
            .map(|b| Box3::new(b.min, b.max))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        log.write_obstacles(&boxes)?;
        Ok(Self {
            log,
            options,
            next_map_s: 0.0,
            next_scan_s: 0.0,
            replans: 0,
            error: None,
            cells: Vec::new(),
        })
    }

    /// Logs what is due of one replan's observation. An error is kept and returned by
    /// [`finish`](Self::finish); nothing more is logged after it.
    pub fn observe(&mut self, o: &Observation<'_>) {
        if self.error.is_none()
            && let Err(e) = self.try_observe(o)
        {
            self.error = Some(e);
        }
    }

    fn try_observe(&mut self, o: &Observation<'_>) -> Result<()> {
        let t = o.record.t_s;
        if t + 1e-9 >= self.next_map_s {
            self.write_belief(o.belief.map, t)?;
            self.next_map_s = t + self.options.map_period_s;
        }
        if t + 1e-9 >= self.next_scan_s {
            self.log.write_point_cloud(TOPIC_SCAN, t, &o.scan_hits())?;
            self.next_scan_s = t + self.options.scan_period_s;
        }
        let extended = o.record.commit == super::Commit::Extended;
        if extended || self.replans.is_multiple_of(self.options.plan_every) {
            let c = &o.record.committed;
            let ahead: Vec<Point3<f64>> = c
                .t_s
                .iter()
                .zip(&c.position)
                .filter(|(s, _)| **s >= t)
                .map(|(_, p)| *p)
                .collect();
            let committed = LineStyle {
                color: Rgba::new(0.1, 0.8, 0.2, 1.0),
                thickness_m: 0.3,
            };
            self.log
                .write_line_at(TOPIC_COMMITTED, t, &ahead, &committed)?;
            let route = LineStyle {
                color: Rgba::new(0.6, 0.2, 0.8, 0.8),
                thickness_m: 0.15,
            };
            self.log.write_line_at(TOPIC_ROUTE, t, o.route, &route)?;
        }
        self.replans += 1;
        Ok(())
    }

    fn write_belief(&mut self, map: &OccupancyMap, t_s: f64) -> Result<()> {
        self.cells.clear();
        let cells = &mut self.cells;
        map.for_each_observed(|cell, state| {
            if state == CellState::Occupied {
                cells.push(map.cell_center(cell));
            }
        });
        self.log.write_occupied_cells(
            TOPIC_OCCUPIED_CELLS,
            t_s,
            &self.cells,
            map.resolution_m(),
        )?;
        Ok(())
    }

    /// Logs the final belief, the movers' boxes every
    /// [`MOVER_PERIOD_S`](crate::fly::MOVER_PERIOD_S) over the flight, the drone's flown pose and
    /// the metrics, and commits the file. Returns its path.
    ///
    /// # Errors
    /// The first error met by [`observe`](Self::observe); [`Error::Sim`] when the log cannot be
    /// written.
    pub fn finish(mut self, world: &TrueWorld, result: &ExploreResult) -> Result<PathBuf> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let f = &result.flight;
        let end_s = f.t_s.last().copied().unwrap_or(0.0);
        self.write_belief(&result.belief, end_s)?;
        write_movers(&mut self.log, world.movers(), end_s)?;
        let positions: Vec<Point3<f64>> = f.positions().collect();
        let ypr: Vec<[f64; 3]> = f
            .states
            .iter()
            .map(|s| [s[STATE_YAW], s[STATE_PITCH], s[STATE_ROLL]])
            .collect();
        self.log.write_flight(&f.t_s, &positions, &ypr)?;
        let m = &result.metrics;
        let reason = match result.outcome {
            ExploreOutcome::Held(r) => Some(r.name()),
            _ => None,
        };
        self.log.write_metrics(&json!({
            "outcome": result.outcome.name(),
            "hold_reason": reason,
            "distance_m": m.distance_m,
            "optimum_length_m": m.optimum_length_m,
            "min_clearance_m": m.min_clearance_m,
            "min_mover_distance_m": m.min_mover_distance_m,
            "holding_s": m.holding_s,
            "flight_time_s": m.flight_time_s,
            "replans": result.replans.len(),
        }))?;
        Ok(self.log.finish()?)
    }
}

/// Draws a top view of an exploration into a PNG at `path`: in light blue the columns where
/// the drone saw free cells, in grey the true buildings' footprints, in dark blue the columns
/// where it saw occupied cells, the known-map optimum in green, the flown track in red, the
/// start as a black dot and where the flight ended as a red one. No text, so no font is needed.
///
/// # Errors
/// [`Error::Plot`] when the image cannot be drawn or written.
pub fn plot_explore(world: &TrueWorld, result: &ExploreResult, path: &Path) -> Result<()> {
    let draw = || -> std::result::Result<(), Box<dyn std::error::Error>> {
        let grid = world.grid();
        let (lo, hi) = (grid.origin(), grid.max_corner());
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        let scale = TOP_VIEW_PX / w.max(h);
        let size = (
            (w * scale).ceil().max(1.0) as u32,
            (h * scale).ceil().max(1.0) as u32,
        );
        let px = |x: f64, y: f64| {
            (
                ((x - lo.x) * scale) as i32,
                (f64::from(size.1) - (y - lo.y) * scale) as i32,
            )
        };
        // What the drone saw in each column: 1 free only, 2 something occupied.
        let map = &result.belief;
        let dims = map.dims();
        let mut seen = vec![0u8; dims[0] as usize * dims[1] as usize];
        map.for_each_observed(|cell, state| {
            let s = &mut seen[cell.j as usize * dims[0] as usize + cell.i as usize];
            *s = (*s).max(if state == CellState::Occupied { 2 } else { 1 });
        });
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)?;
        let res = map.resolution_m();
        let column = |i: u32, j: u32| {
            let (x, y) = (lo.x + f64::from(i) * res, lo.y + f64::from(j) * res);
            [px(x, y + res), px(x + res, y)]
        };
        let free = RGBColor(190, 220, 245).filled();
        let occupied = RGBColor(30, 60, 150).filled();
        for pass in [1u8, 2] {
            if pass == 2 {
                for b in world.boxes().boxes() {
                    root.draw(&Rectangle::new(
                        [px(b.min.x, b.max.y), px(b.max.x, b.min.y)],
                        RGBColor(170, 170, 170).filled(),
                    ))?;
                }
            }
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    if seen[j as usize * dims[0] as usize + i as usize] == pass {
                        let style = if pass == 1 { free } else { occupied };
                        root.draw(&Rectangle::new(column(i, j), style))?;
                    }
                }
            }
        }
        let optimum: Vec<(i32, i32)> = result.optimum_path.iter().map(|p| px(p.x, p.y)).collect();
        root.draw(&PathElement::new(
            optimum,
            RGBColor(20, 160, 60).stroke_width(5),
        ))?;
        let flown: Vec<(i32, i32)> = result.flight.positions().map(|p| px(p.x, p.y)).collect();
        if let (Some(&first), Some(&last)) = (flown.first(), flown.last()) {
            root.draw(&Circle::new(first, 6, BLACK.filled()))?;
            root.draw(&PathElement::new(
                flown,
                RGBColor(220, 30, 30).stroke_width(2),
            ))?;
            root.draw(&Circle::new(last, 4, RGBColor(220, 30, 30).filled()))?;
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| Error::Plot {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}
