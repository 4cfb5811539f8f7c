//! The comparison as a Markdown table, JSON, an MCAP log and a picture.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use dastar_grid::Mover;
use dastar_quadsim::{
    Box3, FlightMetrics, LineStyle, MOVER_COLOR, McapLog, Outcome, PathTopic, STATE_PITCH,
    STATE_ROLL, STATE_YAW, TOPIC_MOVERS,
};
use nalgebra::Point3;
use serde_json::json;

use super::{Comparison, FlyRow, Variant};
use crate::pipeline::PathForm;
use crate::plot::plot_run;
use crate::reproduce::table4::paper_table4_markdown;
use crate::{Error, Result};

pub(crate) fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_owned(), |v| format!("{v:.digits$}"))
}

impl Comparison {
    /// The comparison as a Markdown table (one row per variant, a failed one marked
    /// `failed`), a line per failed or timed-out variant saying why and what to raise, then the
    /// paper's Table 4.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        s.push_str(TABLE_HEADER);
        let mut notes = String::new();
        for variant in Variant::ALL {
            if let Some(reason) = self.failure(variant) {
                let _ = writeln!(
                    s,
                    "| {} | failed | — | — | — | — | — | — | — | — |",
                    variant.label()
                );
                let _ = writeln!(notes, "- {} failed: {reason}", variant.label());
                continue;
            }
            let Some(r) = self.row(variant) else {
                continue;
            };
            let m = &r.metrics;
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {} | {:.2} | {:.2} | {:.3} | {:.3} | {} | {:.3} |",
                r.variant.label(),
                outcome_name(r.outcome),
                m.distance_m,
                fmt_opt(m.reach_time_s, 2),
                m.max_speed_mps,
                m.mean_speed_mps,
                m.max_tracking_error_m,
                m.rms_tracking_error_m,
                fmt_opt(m.min_clearance_m, 3),
                m.time_inside_radius_s,
            );
            if r.outcome == Outcome::TimedOut {
                let _ = writeln!(
                    notes,
                    "- {} timed out at its {:.0} s limit: raise the time limit (time_limit_factor, `--time-factor`; or max_time_s, `--max-time`)",
                    r.variant.label(),
                    r.time_limit_s,
                );
            }
        }
        for (label, form) in [
            (
                "A* + smoothing",
                self.astar_smoothed.as_ref().map(|p| p.form),
            ),
            ("DA*", self.dastar.as_ref().map(|p| p.form)),
        ] {
            if form == Some(PathForm::StraightLegs) {
                let _ = writeln!(
                    notes,
                    "- {label} flies the certified straight legs between its waypoints (the time-optimal profile comes to rest at every corner): no smooth curve kept the UAV radius"
                );
            }
        }
        if !notes.is_empty() {
            s.push('\n');
            s.push_str(&notes);
        }
        s.push('\n');
        s.push_str(&paper_table4_markdown());
        s
    }

    /// Every variant's metrics as one JSON object keyed by [`Variant::key`]: a flown row's
    /// [`FlightMetrics`] with its outcome and plan, or
    /// `{"outcome": "failed", "error": …}`.
    pub fn metrics_json(&self) -> serde_json::Value {
        let mut map = serde_json::Map::new();
        for r in &self.rows {
            map.insert(r.variant.key().to_owned(), row_json(r));
        }
        for f in &self.failed {
            map.insert(
                f.variant.key().to_owned(),
                json!({ "outcome": "failed", "error": f.reason }),
            );
        }
        serde_json::Value::Object(map)
    }

    /// Writes a Foxglove-ready MCAP log: the [`obstacles`](Self::obstacles), the DA\* raw path,
    /// waypoints and smoothed curve (the Original A\* path when DA\* failed), the flight's pose
    /// of the default follower (the trajectory follower on the time-optimal profile,
    /// [`Variant::DaStarTrajectory`]), and [`metrics_json`](Self::metrics_json). Returns the
    /// final path (the file is renamed into place when complete).
    ///
    /// # Errors
    /// [`Error::Sim`] when the log cannot be written or a box is degenerate.
    pub fn write_mcap(&self, path: &Path) -> Result<PathBuf> {
        self.write_mcap_variant(path, Variant::DaStarTrajectory)
    }

    /// As [`write_mcap`](Self::write_mcap), with the flight of `variant` (of
    /// [`Variant::OriginalAStar`] when `variant` did not fly).
    ///
    /// # Errors
    /// As [`write_mcap`](Self::write_mcap).
    pub fn write_mcap_variant(&self, path: &Path, variant: Variant) -> Result<PathBuf> {
        let boxes = self
            .obstacles
            .iter()
            .map(|b| Box3::new(b.min, b.max))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let mut log = McapLog::create(path)?;
        log.write_obstacles(&boxes)?;
        let paths = match &self.dastar {
            Some(d) => vec![
                (PathTopic::Raw, &d.raw.points),
                (PathTopic::Waypoints, &d.waypoints.points),
                (PathTopic::Smoothed, &d.samples),
            ],
            None => vec![(PathTopic::Raw, &self.astar_raw.points)],
        };
        for (topic, points) in paths {
            log.write_path(topic, points, &LineStyle::for_topic(topic))?;
        }
        if let Some(row) = self
            .row(variant)
            .or_else(|| self.row(Variant::OriginalAStar))
        {
            let f = &row.flight;
            let positions: Vec<Point3<f64>> = f.positions().collect();
            let ypr: Vec<[f64; 3]> = f
                .states
                .iter()
                .map(|s| [s[STATE_YAW], s[STATE_PITCH], s[STATE_ROLL]])
                .collect();
            write_movers(&mut log, &self.movers, f.t_s.last().copied().unwrap_or(0.0))?;
            log.write_flight(&f.t_s, &positions, &ypr)?;
        }
        log.write_metrics(&self.metrics_json())?;
        Ok(log.finish()?)
    }
}

/// Interval between two logged poses of the moving obstacles in a flight log, seconds (10 Hz).
pub const MOVER_PERIOD_S: f64 = 0.1;

/// Logs `movers` at their pose on [`TOPIC_MOVERS`] every [`MOVER_PERIOD_S`] from 0 to `end_s`
/// (and at `end_s`), one cube per mover in [`MOVER_COLOR`]; nothing when there are none.
///
/// # Errors
/// [`Error::Sim`] when the log cannot be written or `end_s` is not a valid log time.
pub fn write_movers(log: &mut McapLog, movers: &[Mover], end_s: f64) -> Result<()> {
    if movers.is_empty() {
        return Ok(());
    }
    let steps = (end_s / MOVER_PERIOD_S).ceil().max(0.0) as u64;
    for k in 0..=steps {
        let t = (k as f64 * MOVER_PERIOD_S).min(end_s);
        let mut boxes = Vec::with_capacity(movers.len());
        for m in movers {
            let b = m.aabb_at(t)?;
            boxes.push(Box3::new(b.min, b.max)?);
        }
        log.write_boxes_at(TOPIC_MOVERS, t, &boxes, MOVER_COLOR)?;
    }
    Ok(())
}

const TABLE_HEADER: &str = "| Variant | Outcome | Distance (m) | Reach time (s) | Max speed (m/s) | Mean speed (m/s) | Max track err (m) | RMS track err (m) | Min clearance (m) | Inside radius (s) |\n|---|---|---|---|---|---|---|---|---|---|\n";

pub(crate) fn outcome_name(o: Outcome) -> &'static str {
    match o {
        Outcome::Reached => "reached",
        Outcome::TimedOut => "timed out",
    }
}

/// A flight's metrics as one JSON object: every field of [`FlightMetrics`] under its own name,
/// and `outcome`. This is the one JSON form of a flight's metrics: the rows of `dastar compare`, the
/// MCAP logs' metrics and Python's `Flight.metrics` are all built from it. A non-finite number
/// is `null`, as JSON has no NaN.
///
/// ```
/// use dastar::fly::flight_metrics_json;
/// use dastar::nalgebra::Point3;
/// use dastar::quadsim::{Flight, FlightMetrics, Outcome};
///
/// let flight = Flight {
///     t_s: vec![0.0, 1.0],
///     states: vec![[0.0; 13], { let mut s = [0.0; 13]; s[0] = 1.0; s[3] = 1.0; s }],
///     outcome: Outcome::Reached,
///     reach_time_s: Some(1.0),
///     dt_s: 1.0,
///     steps: 1,
/// };
/// let reference = [Point3::origin(), Point3::new(1.0, 0.0, 0.0)];
/// let metrics = FlightMetrics::compute(&flight, &reference, None)?;
/// let json = flight_metrics_json(&metrics, "reached");
/// assert_eq!(json["outcome"], "reached");
/// assert_eq!(json["distance_m"], 1.0);
/// assert!(json["min_clearance_m"].is_null());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn flight_metrics_json(metrics: &FlightMetrics, outcome: &str) -> serde_json::Value {
    let mut value = serde_json::to_value(metrics).unwrap_or_else(|_| json!({}));
    if let Some(map) = value.as_object_mut() {
        map.insert("outcome".to_owned(), json!(outcome));
    }
    value
}

/// A flown row as JSON: its [`FlightMetrics`](dastar_quadsim::FlightMetrics) (the form
/// Python's `Flight.metrics` shares) with the outcome, the plan's length and waypoints, the
/// profile's duration and the time limit.
fn row_json(r: &FlyRow) -> serde_json::Value {
    let mut value = flight_metrics_json(&r.metrics, outcome_name(r.outcome));
    if let Some(map) = value.as_object_mut() {
        for (key, v) in [
            ("plan_length_m", json!(r.plan_length_m)),
            ("waypoints", json!(r.waypoints.len())),
            ("profile_duration_s", json!(r.profile_duration_s)),
            ("time_limit_s", json!(r.time_limit_s)),
        ] {
            map.insert(key.to_owned(), v);
        }
    }
    value
}

/// The files [`write_fly`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FlyFiles {
    /// The MCAP log.
    pub mcap: PathBuf,
    /// The picture.
    pub png: PathBuf,
}

/// Writes `flight.mcap` and `flight.png` for `comparison` into `dir` (created if missing); the
/// log holds the flight of the default follower ([`Comparison::write_mcap`]).
///
/// # Errors
/// [`Error::Io`] when `dir` cannot be created; as [`Comparison::write_mcap`] and [`plot_run`].
pub fn write_fly(comparison: &Comparison, dir: &Path) -> Result<FlyFiles> {
    write_fly_variant(comparison, dir, Variant::DaStarTrajectory)
}

/// As [`write_fly`], with the flight of `variant` in the log.
///
/// # Errors
/// As [`write_fly`].
pub fn write_fly_variant(
    comparison: &Comparison,
    dir: &Path,
    variant: Variant,
) -> Result<FlyFiles> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mcap = comparison.write_mcap_variant(&dir.join("flight.mcap"), variant)?;
    let png = dir.join("flight.png");
    plot_run(comparison, &png)?;
    Ok(FlyFiles { mcap, png })
}
