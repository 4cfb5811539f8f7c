//! `fly` (plan and fly in one call), the `FlyResult` it returns, and `write_mcap`.

use std::path::PathBuf;

use dastar::fly::{FlyConfig, OneFlight, fly_once};
use dastar::grid::{Aabb, Mover};
use dastar::nalgebra::Point3;
use dastar::quadsim::{
    Box3, Flight, LineStyle, McapLog, PathTopic, STATE_PITCH, STATE_ROLL, STATE_YAW, SimError,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{Int, point3};
use crate::detach;
use crate::errors::{PyDastarError, invalid_input};
use crate::geoframe::{PyDem, PyGeoFrame};
use crate::mission::ExportKeywords;
use crate::nurbs::{PyNurbsCurve, PyTrajectory};
use crate::pipeline::{PyPipeline, PyPipelineResult};
use crate::planner::{PyPath, PyWaypoints};
use crate::reach::ReachKeywords;
use crate::sim::{
    Follower, PyFlight, SIM_KEYS, Waypoints, check_follower, outcome_name, python_option,
    sim_config,
};
use crate::world::PyCertificate;
use crate::zones::PyZones;

/// A planned and flown run: the stages of `plan_path` (None where `smooth=False` skipped them)
/// plus the `Flight`.
#[pyclass(name = "FlyResult", module = "dastar_rs", frozen)]
pub struct PyFlyResult {
    /// The search path.
    raw: Py<PyPath>,
    /// The pipeline result when smoothed.
    stages: Option<Py<PyPipelineResult>>,
    /// The flight.
    flight: Py<PyFlight>,
    /// The obstacles the run was planned and measured against.
    obstacles: Vec<Aabb>,
    /// The scene's moving boxes, logged at their pose over the flight by `write_mcap`.
    movers: Vec<Mover>,
}

#[pymethods]
impl PyFlyResult {
    /// The search path (flown node by node when `smooth=False`).
    #[getter]
    fn raw(&self, py: Python<'_>) -> Py<PyPath> {
        self.raw.clone_ref(py)
    }

    /// The curve's control points (None when `smooth=False`).
    #[getter]
    fn waypoints(&self, py: Python<'_>) -> Option<Py<PyWaypoints>> {
        self.stages.as_ref().map(|s| s.get().waypoints(py))
    }

    /// The certified curve (None when `smooth=False`).
    #[getter]
    fn curve(&self, py: Python<'_>) -> Option<Py<PyNurbsCurve>> {
        self.stages.as_ref().map(|s| s.get().curve(py))
    }

    /// The curve's certificate (None when `smooth=False`).
    #[getter]
    fn certificate(&self, py: Python<'_>) -> Option<Py<PyCertificate>> {
        self.stages.as_ref().map(|s| s.get().certificate(py))
    }

    /// The time-optimal speed profile (None when `smooth=False`).
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> Option<Py<PyTrajectory>> {
        self.stages.as_ref().map(|s| s.get().trajectory(py))
    }

    /// The whole `PipelineResult` (None when `smooth=False`).
    #[getter]
    fn pipeline(&self, py: Python<'_>) -> Option<Py<PyPipelineResult>> {
        self.stages.as_ref().map(|s| s.clone_ref(py))
    }

    /// The simulated flight, with metrics including the clearance to the obstacles.
    #[getter]
    fn flight(&self, py: Python<'_>) -> Py<PyFlight> {
        self.flight.clone_ref(py)
    }

    /// Writes the certified curve as a mission, as `self.pipeline.export(path, frame, ...)`; an
    /// error when `smooth=False` left no certified curve.
    #[pyo3(signature = (path, frame, *, dem=None, max_items=Int::Fits(500), tolerance=1.0,
        acceptance_radius=1.0, speed_step=0.5, alt_frame="relative", end="hold", zones=None,
        authorised=Vec::new(), window=None),
        text_signature = "($self, path, frame, *, dem=None, max_items=500, tolerance=1.0, \
        acceptance_radius=1.0, speed_step=0.5, alt_frame='relative', end='hold', zones=None, \
        authorised=(), window=None)")]
    #[expect(clippy::too_many_arguments, reason = "keyword-only export settings")]
    #[expect(
        clippy::needless_pass_by_value,
        reason = "pyo3 converts the path argument to an owned PathBuf"
    )]
    fn export<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        frame: &PyGeoFrame,
        dem: Option<&PyDem>,
        max_items: Int,
        tolerance: f64,
        acceptance_radius: f64,
        speed_step: f64,
        alt_frame: &str,
        end: &str,
        zones: Option<&PyZones>,
        authorised: Vec<String>,
        window: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let Some(stages) = &self.stages else {
            return Err(invalid_input(
                py,
                "a run with smooth=False has no certified curve to export",
            ));
        };
        let keywords = ExportKeywords {
            dem,
            max_items,
            tolerance,
            acceptance_radius,
            speed_step,
            alt_frame,
            end,
            zones,
            authorised,
            window,
        };
        stages.get().export_with(py, &path, frame, keywords)
    }

    fn __repr__(&self) -> String {
        let f = self.flight.get();
        let raw = self.raw.get().path();
        // The planned length: the certified curve's when smoothed, else the raw path's.
        let length = self
            .stages
            .as_ref()
            .map_or(raw.length_m, |s| s.get().curve_length_m());
        format!(
            "FlyResult(smooth={}, raw_nodes={}, length_m={length:.3}, outcome='{}', \
             reach_time_s={}, max_tracking_error_m={:.3}, min_clearance_m={})",
            if self.stages.is_some() {
                "True"
            } else {
                "False"
            },
            raw.len(),
            outcome_name(f.flight.outcome),
            python_option(f.flight.reach_time_s),
            f.metrics.max_tracking_error_m,
            python_option(f.metrics.min_clearance_m)
        )
    }
}

/// `fly`'s `**config` split: the simulation settings ([`SIM_KEYS`]) go to the simulation,
/// everything else to the `Pipeline` (which refuses unknown keywords with a `TypeError`).
fn split_fly_config<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let pipeline_kwargs = PyDict::new(py);
    let sim_settings = PyDict::new(py);
    if let Some(config) = config {
        for (key, value) in config.iter() {
            let is_sim = SIM_KEYS.contains(&key.extract::<String>()?.as_str());
            let target = if is_sim {
                &sim_settings
            } else {
                &pipeline_kwargs
            };
            target.set_item(key, value)?;
        }
    }
    Ok((pipeline_kwargs, sim_settings))
}

/// Plans with the pipeline (`Pipeline(scene_or_grid, heuristic=…, uav_radius_m=…, **config)`),
/// then flies it (`dastar::fly::fly_once`): the certified curve (`smooth=True`) or every raw
/// path node as a waypoint (`smooth=False`, the paper's "Original A*"). The keys of `config`
/// that are simulation settings (`dt`, `max_time_s` and those of `simulate`) configure the
/// flight instead; without `max_time_s` the time limit is the larger of 600 s and four times
/// the reference's own duration.
///
/// Arguments:
///     `scene_or_grid`: a `Scene` (voxelized, clearances to its boxes) or a raw `VoxelGrid`.
///     `start`, `goal`: world points `(x, y, z)` in metres.
///     `heuristic`: the search's, as for `Planner` (`"density"`: the paper's DA*).
///     `smooth`: fly the certified curve (True) or the raw path nodes (False).
///     `uav_radius_m`: the safety zone and the certified sphere, metres.
///     `follower`: `"triplet"` (the paper's waypoint follower) or `"trajectory"` (the
///         time-optimal profile).
///     `triplet_reach`, `reach_gain`, `reach_min_m`, `slack_speed_gain`,
///         `slack_speed_min_mps`: the triplet follower's reach radius and slack supervisor, as
///         `dastar compare`'s `--triplet-reach` and the flags after it (`None`: their defaults).
///     `**config`: any other `Pipeline` keyword and any `simulate` setting.
///
/// Returns:
///     A `FlyResult`: every stage of the plan and the `Flight`, whose `metrics` hold the reach
///     time, speeds, tracking errors and the clearance to the obstacles.
///
/// Raises:
///     `InvalidInputError`: a bad point or setting (the message names it).
///     `NoPathError`, `BudgetExhaustedError`, `CertificationError`: the plan failed.
///     `TypeError`: an unknown keyword or a value of the wrong type.
#[pyfunction]
#[pyo3(
    signature = (
        scene_or_grid,
        start,
        goal,
        *,
        heuristic = "density",
        smooth = true,
        uav_radius_m = FlyConfig::default().pipeline.uav_radius_m,
        follower = None,
        triplet_reach = "clearance",
        reach_gain = None,
        reach_min_m = None,
        slack_speed_gain = None,
        slack_speed_min_mps = None,
        **config,
    ),
    text_signature = "(scene_or_grid, start, goal, *, heuristic='density', smooth=True, \
        uav_radius_m=0.5, follower=None, triplet_reach='clearance', reach_gain=None, \
        reach_min_m=None, slack_speed_gain=None, slack_speed_min_mps=None, **config)"
)]
#[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
pub fn fly(
    py: Python<'_>,
    scene_or_grid: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    heuristic: &str,
    smooth: bool,
    uav_radius_m: f64,
    follower: Option<&str>,
    triplet_reach: &str,
    reach_gain: Option<f64>,
    reach_min_m: Option<f64>,
    slack_speed_gain: Option<f64>,
    slack_speed_min_mps: Option<f64>,
    config: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyFlyResult> {
    // The trajectory follower on the time-optimal profile when there is one.
    let default = if smooth {
        Follower::Trajectory
    } else {
        Follower::Triplet
    };
    let follower = check_follower(py, follower, default)?;
    let trajectory = follower == Follower::Trajectory;
    if trajectory && !smooth {
        return Err(invalid_input(
            py,
            "follower='trajectory' needs smooth=True (the raw path has no speed profile)",
        ));
    }
    let triplet_reach = ReachKeywords {
        kind: triplet_reach,
        gain: reach_gain,
        min_m: reach_min_m,
        speed_gain: slack_speed_gain,
        speed_min_mps: slack_speed_min_mps,
    }
    .reach(py, !trajectory)?;
    let (pipeline_kwargs, sim_settings) = split_fly_config(py, config)?;
    let waypoints = if smooth {
        Waypoints::AlongCurve
    } else {
        Waypoints::Given("flies the raw path nodes (smooth=False)")
    };
    let settings = sim_config(
        py,
        &FlyConfig::default().sim,
        follower,
        waypoints,
        Some(&sim_settings),
    )?;
    // A time limit the caller gave is kept; otherwise each flight gets the larger of it and
    // a multiple of its reference's own duration.
    let fixed_limit = sim_settings.contains("max_time_s")?;
    let config = FlyConfig {
        sim: settings.sim,
        waypoint_spacing_m: settings.waypoint_spacing_m,
        triplet_reach,
        time_limit_factor: if fixed_limit {
            0.0
        } else {
            FlyConfig::default().time_limit_factor
        },
        ..FlyConfig::default()
    };
    pipeline_kwargs.set_item("heuristic", heuristic)?;
    pipeline_kwargs.set_item("uav_radius_m", uav_radius_m)?;
    let pipeline = py
        .get_type::<PyPipeline>()
        .call((scene_or_grid,), Some(&pipeline_kwargs))?;
    let pipeline_object = pipeline.cast::<PyPipeline>()?;
    let pipeline = pipeline_object.get();
    let (start, goal) = (point3(start, "start")?, point3(goal, "goal")?);
    let follower = if trajectory {
        dastar::fly::Follower::Trajectory
    } else {
        dastar::fly::Follower::Triplet
    };
    let (flown, obstacles, movers) = detach(py, || {
        pipeline.with_pipeline(|p| {
            let flown = fly_once(p, start, goal, smooth, follower, &config)?;
            let world = p.world();
            Ok::<_, PyDastarError>((flown, world.boxes().to_vec(), world.movers().to_vec()))
        })
    })?;
    let OneFlight {
        raw,
        path,
        flight,
        metrics,
        ..
    } = flown;
    let grid = pipeline.inflated_grid().clone();
    Ok(PyFlyResult {
        raw: Py::new(py, PyPath::new(raw, grid.clone()))?,
        stages: path
            .map(|path| {
                let result =
                    PyPipelineResult::new(py, path, grid, pipeline_object.clone().unbind())?;
                Py::new(py, result)
            })
            .transpose()?,
        flight: Py::new(py, PyFlight { flight, metrics })?,
        obstacles,
        movers,
    })
}

/// The yaw, pitch and roll of every logged state.
fn attitudes(flight: &Flight) -> Vec<[f64; 3]> {
    flight
        .states
        .iter()
        .map(|s| [s[STATE_YAW], s[STATE_PITCH], s[STATE_ROLL]])
        .collect()
}

/// Logs `movers` over `flight` (see `dastar::fly::write_movers`).
fn log_movers(log: &mut McapLog, movers: &[Mover], flight: &PyFlight) -> Result<(), PyDastarError> {
    let end_s = flight.flight.t_s.last().copied().unwrap_or(0.0);
    Ok(dastar::fly::write_movers(log, movers, end_s)?)
}

/// Writes `flight` and its metrics into `log`.
fn log_flight(log: &mut McapLog, flight: &PyFlight) -> Result<(), SimError> {
    let f = &flight.flight;
    let positions: Vec<Point3<f64>> = f.positions().collect();
    log.write_flight(&f.t_s, &positions, &attitudes(f))?;
    log.write_metrics(&flight.metrics_json())
}

/// Writes a Foxglove-ready MCAP log of a `fly` result (obstacles, raw path, waypoints, smoothed
/// curve, the flight and its metrics) or of a `Flight` (the flight and its metrics) to `path`,
/// written to a temporary file and renamed when complete. Returns the final path.
#[pyfunction]
#[pyo3(signature = (path, result), text_signature = "(path, result)")]
#[expect(
    clippy::needless_pass_by_value,
    reason = "pyo3 hands arguments over by value"
)]
pub fn write_mcap(py: Python<'_>, path: PathBuf, result: &Bound<'_, PyAny>) -> PyResult<String> {
    let written = if let Ok(run) = result.cast::<PyFlyResult>() {
        let run = run.get();
        let raw = run.raw.get().path().points.clone();
        let (waypoints, smoothed) = match &run.stages {
            Some(stages) => {
                let s = stages.get();
                let waypoints = s.waypoints(py).get().inner.points.clone();
                (Some(waypoints), Some(s.sample_points().to_vec()))
            }
            None => (None, None),
        };
        let flight = run.flight.get();
        let (obstacles, movers) = (&run.obstacles, &run.movers);
        detach(py, || {
            let boxes = obstacles
                .iter()
                .map(|b| Box3::new(b.min, b.max))
                .collect::<Result<Vec<_>, _>>()?;
            let mut log = McapLog::create(&path)?;
            log.write_obstacles(&boxes)?;
            let paths = [
                (PathTopic::Raw, Some(raw)),
                (PathTopic::Waypoints, waypoints),
                (PathTopic::Smoothed, smoothed),
            ];
            for (topic, points) in paths {
                if let Some(points) = points {
                    log.write_path(topic, &points, &LineStyle::for_topic(topic))?;
                }
            }
            log_movers(&mut log, movers, flight)?;
            log_flight(&mut log, flight)?;
            Ok::<_, PyDastarError>(log.finish()?)
        })?
    } else if let Ok(flight) = result.cast::<PyFlight>() {
        let flight = flight.get();
        detach(py, || {
            let mut log = McapLog::create(&path)?;
            log_flight(&mut log, flight)?;
            log.finish()
        })?
    } else {
        let type_name = result
            .get_type()
            .name()
            .map_or_else(|_| "?".to_owned(), |n| n.to_string());
        return Err(PyTypeError::new_err(format!(
            "result must be a FlyResult or a Flight, got {type_name}"
        )));
    };
    Ok(written.display().to_string())
}
