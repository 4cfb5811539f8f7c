//! The statistics of the paper's tables, as `dastar reproduce` computes them, for
//! `dastar_rs.sweep`: the sweep runs the maps (on any backend, resumably) and summarises its rows
//! here, so Table 2 and Table 4 have one implementation, the facade's [`dastar::reproduce`].

use std::time::Duration;

use dastar::fly::{Table4Summary, Variant};
use dastar::quadsim::{FlightMetrics, Outcome};
use dastar::reproduce::{MapRun, Stats, Table2, Table2Config, Table2Planner};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::invalid_input;

/// `(min, max, mean, count)` of `values` as [`Stats::of`] computes them for `dastar reproduce`;
/// `None` when there are none.
#[pyfunction]
#[pyo3(name = "_stats", signature = (values))]
pub fn stats(values: Vec<f64>) -> Option<(f64, f64, f64, usize)> {
    Stats::of(values).map(|s| (s.min, s.max, s.mean, s.count))
}

/// The statistics as the tuple [`stats`] returns.
fn stats_tuple(s: Option<Stats>) -> Option<(f64, f64, f64, usize)> {
    s.map(|s| (s.min, s.max, s.mean, s.count))
}

/// One run of Table 2 from the sweep's row: `time_ms` is `None` when the run failed.
fn map_run(
    py: Python<'_>,
    obstacles: usize,
    algorithm: &str,
    time_ms: Option<f64>,
    reduction_pct: Option<f64>,
) -> PyResult<MapRun> {
    let algorithm = match algorithm {
        "astar" => Table2Planner::AStar,
        "dastar" => Table2Planner::DaStar,
        other => {
            return Err(invalid_input(
                py,
                format!("algorithm: expected 'astar' or 'dastar', got {other:?}"),
            ));
        }
    };
    let time = match time_ms {
        Some(ms) if ms.is_finite() && ms >= 0.0 => Duration::from_secs_f64(ms / 1e3),
        Some(ms) => {
            return Err(invalid_input(
                py,
                format!("time_ms: expected a finite time >= 0 ms, got {ms}"),
            ));
        }
        None => Duration::ZERO,
    };
    Ok(MapRun {
        obstacles,
        seed: 0,
        algorithm,
        time,
        search_time: time,
        raw_length_m: f64::NAN,
        raw_nodes: 0,
        expanded: 0,
        smoothed_length_m: None,
        reduction_pct,
        waypoints: None,
        alpha_used: None,
        refinements: None,
        error: time_ms.is_none().then(|| "failed".to_owned()),
    })
}

/// Table 2's rows from its runs, one per obstacle count in the order first seen, as
/// `dastar reproduce table2` summarises them ([`Table2::summary`]): `astar_ms`, `dastar_ms` and
/// `reduction_pct` as `(min, max, mean, count)` over the runs that succeeded (`None` if none did)
/// and the failure counts `astar_failures` and `dastar_failures`.
///
/// The runs are given as equally long lists: `obstacles`, `algorithm` (`"astar"` or
/// `"dastar"`), `time_ms` (`None` for a failed run) and `reduction_pct` (`None` for A\* and
/// failed runs).
///
/// # Errors
/// `InvalidInputError` for lists of different lengths, an unknown algorithm or a time that is
/// negative or not finite.
#[pyfunction]
#[pyo3(
    name = "_table2_summary",
    signature = (obstacles, algorithm, time_ms, reduction_pct)
)]
#[expect(
    clippy::needless_pass_by_value,
    reason = "pyo3 hands list arguments over as owned vectors"
)]
pub fn table2_summary(
    py: Python<'_>,
    obstacles: Vec<usize>,
    algorithm: Vec<String>,
    time_ms: Vec<Option<f64>>,
    reduction_pct: Vec<Option<f64>>,
) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let n = obstacles.len();
    if algorithm.len() != n || time_ms.len() != n || reduction_pct.len() != n {
        return Err(invalid_input(
            py,
            format!(
                "table2_summary: expected equally long lists, got {n} obstacles, {} algorithms, \
                 {} times and {} reductions",
                algorithm.len(),
                time_ms.len(),
                reduction_pct.len()
            ),
        ));
    }
    let mut counts = Vec::new();
    let mut runs = Vec::with_capacity(n);
    for (((&o, a), &t), &r) in obstacles
        .iter()
        .zip(&algorithm)
        .zip(&time_ms)
        .zip(&reduction_pct)
    {
        if !counts.contains(&o) {
            counts.push(o);
        }
        runs.push(map_run(py, o, a, t, r)?);
    }
    let table = Table2 {
        config: Table2Config {
            obstacle_counts: counts,
            ..Table2Config::default()
        },
        runs,
    };
    table
        .summary()
        .into_iter()
        .map(|row| {
            let dict = PyDict::new(py);
            dict.set_item("obstacles", row.obstacles)?;
            dict.set_item("astar_ms", stats_tuple(row.astar_ms))?;
            dict.set_item("dastar_ms", stats_tuple(row.dastar_ms))?;
            dict.set_item("reduction_pct", stats_tuple(row.reduction_pct))?;
            dict.set_item("astar_failures", row.astar_failures)?;
            dict.set_item("dastar_failures", row.dastar_failures)?;
            Ok(dict)
        })
        .collect()
}

/// Table 4's summary of one variant's flights, [`Table4Summary::of_rows`], for
/// `sweep.table4`: `variant` is the flights' variant key (`"dastar_trajectory"`, ...), `outcomes` are the flights' `"reached"` or `"timed_out"`, and `metrics_json`
/// is a JSON list of their `Flight.metrics` objects (other keys are ignored; a missing value is
/// `null`). Returns `flown`, `reached`, `maps_with_violations`, `time_inside_radius_s`, and per
/// metric `(min, max, mean, count)` or `None`.
///
/// # Errors
/// `InvalidInputError` for an unknown variant, lists of different lengths, an unknown outcome or
/// metrics that do not
/// read as flight metrics (the reason names the field).
#[pyfunction]
#[pyo3(name = "_table4_summary", signature = (variant, outcomes, metrics_json))]
#[expect(
    clippy::needless_pass_by_value,
    reason = "pyo3 hands list arguments over as owned vectors"
)]
pub fn table4_summary<'py>(
    py: Python<'py>,
    variant: &str,
    outcomes: Vec<String>,
    metrics_json: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let variant = Variant::ALL
        .into_iter()
        .find(|v| v.key() == variant)
        .ok_or_else(|| {
            let keys: Vec<&str> = Variant::ALL.iter().map(|v| v.key()).collect();
            invalid_input(
                py,
                format!("table4_summary: variant must be one of {keys:?}, got '{variant}'"),
            )
        })?;
    let metrics: Vec<FlightMetrics> = serde_json::from_str(metrics_json)
        .map_err(|e| invalid_input(py, format!("table4_summary: flight metrics: {e}")))?;
    if metrics.len() != outcomes.len() {
        return Err(invalid_input(
            py,
            format!(
                "table4_summary: expected as many outcomes as metrics, got {} and {}",
                outcomes.len(),
                metrics.len()
            ),
        ));
    }
    let outcomes = outcomes
        .iter()
        .map(|o| match o.as_str() {
            "reached" => Ok(Outcome::Reached),
            "timed_out" => Ok(Outcome::TimedOut),
            other => Err(invalid_input(
                py,
                format!("table4_summary: outcome must be 'reached' or 'timed_out', got '{other}'"),
            )),
        })
        .collect::<PyResult<Vec<_>>>()?;
    let s = Table4Summary::of_rows(variant, outcomes.into_iter().zip(&metrics));
    let dict = PyDict::new(py);
    dict.set_item("flown", s.flown)?;
    dict.set_item("reached", s.reached)?;
    for (name, stats) in [
        ("distance_m", s.distance_m),
        ("reach_time_s", s.reach_time_s),
        ("max_speed_mps", s.max_speed_mps),
        ("mean_speed_mps", s.mean_speed_mps),
        ("max_tracking_error_m", s.max_tracking_error_m),
        ("rms_tracking_error_m", s.rms_tracking_error_m),
        ("min_clearance_m", s.min_clearance_m),
    ] {
        dict.set_item(name, stats_tuple(stats))?;
    }
    dict.set_item("maps_with_violations", s.maps_with_violations)?;
    dict.set_item("time_inside_radius_s", s.time_inside_radius_s)?;
    Ok(dict)
}
