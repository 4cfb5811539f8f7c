//! `explore`: the online loop (`dastar::online`) from Python, and its `ExploreResult`.

use std::path::PathBuf;

use dastar::nurbs::SpeedLimits;
use dastar::online::{
    ExploreConfig, ExploreLog, ExploreLogOptions, ExploreOutcome, ExploreResult, ExploreSensor,
    HoldReason, ReplanReason, ReplanRecord, TrueWorld, explore_watched,
};
use dastar::quadsim::FlightMetrics;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{point3, rows_array};
use crate::detach;
use crate::errors::invalid_input;
use crate::grid::{PyScene, PyVoxelGrid};
use crate::occupancy::PyOccupancyMap;
use crate::sensor::{PyDepthCamera, PyLidar};
use crate::sim::PyFlight;

/// What `explore` returns: the outcome, the flight, every replan and the final belief map.
#[pyclass(name = "ExploreResult", module = "dastar_rs", frozen)]
pub struct PyExploreResult {
    result: ExploreResult,
    flight_metrics: FlightMetrics,
}

#[pymethods]
impl PyExploreResult {
    /// `"reached"`, `"held"` or `"timed_out"`.
    #[getter]
    fn outcome(&self) -> &'static str {
        self.result.outcome.name()
    }

    /// Why the drone holds (`"goal enclosed"`, `"no route within budget"`, `"no safe
    /// extension"`), or `None`.
    #[getter]
    fn reason(&self) -> Option<&'static str> {
        match self.result.outcome {
            ExploreOutcome::Held(reason) => Some(reason.name()),
            _ => None,
        }
    }

    /// The states of the true vehicle, as a `Flight` (its metrics measure the tracking error
    /// against the committed trajectories as flown and the clearance to the true world).
    #[getter]
    fn flight(&self) -> PyFlight {
        PyFlight {
            flight: self.result.flight.clone(),
            metrics: self.flight_metrics,
        }
    }

    /// The loop's measures: distance flown, the known-map optimum's length and their ratio, the
    /// least clearance to the true world (dense between states), the least distance to each
    /// mover, time holding, simulated and wall time, the real-time factor.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.result.metrics;
        let d = PyDict::new(py);
        d.set_item("distance_m", m.distance_m)?;
        d.set_item("optimum_length_m", m.optimum_length_m)?;
        d.set_item("distance_ratio", m.distance_ratio())?;
        d.set_item("min_clearance_m", m.min_clearance_m)?;
        d.set_item("min_mover_distance_m", m.min_mover_distance_m.clone())?;
        d.set_item("holding_s", m.holding_s)?;
        d.set_item("flight_time_s", m.flight_time_s)?;
        d.set_item("wall_s", m.wall_s)?;
        d.set_item("real_time_factor", m.real_time_factor())?;
        Ok(d)
    }

    /// The known-map optimum as `(N, 3)` points (the path generator's curve on the true map),
    /// empty when it was not computed (`compute_optimum=False`) or no path exists.
    #[getter]
    fn optimum_path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 3]> = self
            .result
            .optimum_path
            .iter()
            .map(|p| p.coords.into())
            .collect();
        rows_array::<f64, 3>(py, &rows)
    }

    /// The final belief map.
    #[getter]
    fn belief(&self) -> PyOccupancyMap {
        PyOccupancyMap {
            inner: self.result.belief.clone(),
        }
    }

    /// Number of replans.
    fn __len__(&self) -> usize {
        self.result.replans.len()
    }

    /// The replans as a pandas `DataFrame`, one row each: `t_s`, `reason` (`"periodic"` or
    /// `"invalidated"`), `commit`, `hold`, the stage latencies `sense_s`,
    /// `map_update_s`, `layer_update_s`, `global_search_s`, `path_generator_s` and
    /// `total_s` (wall seconds), `committed_duration_s`, `committed_length_m`,
    /// `route_length_m` and `observed_cells`.
    fn replans_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let replans = &self.result.replans;
        let data = PyDict::new(py);
        let floats = |f: &dyn Fn(&ReplanRecord) -> f64| replans.iter().map(f).collect::<Vec<f64>>();
        data.set_item("t_s", floats(&|r| r.t_s))?;
        let reasons: Vec<&str> = replans
            .iter()
            .map(|r| match r.reason {
                ReplanReason::Periodic => "periodic",
                ReplanReason::Invalidated => "invalidated",
            })
            .collect();
        data.set_item("reason", reasons)?;
        let commits: Vec<String> = replans
            .iter()
            .map(|r| format!("{:?}", r.commit).to_lowercase())
            .collect();
        data.set_item("commit", commits)?;
        let holds: Vec<Option<&str>> = replans
            .iter()
            .map(|r| r.hold.map(HoldReason::name))
            .collect();
        data.set_item("hold", holds)?;
        data.set_item("sense_s", floats(&|r| r.latency.sense.as_secs_f64()))?;
        data.set_item(
            "map_update_s",
            floats(&|r| r.latency.map_update.as_secs_f64()),
        )?;
        data.set_item(
            "layer_update_s",
            floats(&|r| r.latency.layer_update.as_secs_f64()),
        )?;
        data.set_item(
            "global_search_s",
            floats(&|r| r.latency.global_search.as_secs_f64()),
        )?;
        data.set_item(
            "path_generator_s",
            floats(&|r| r.latency.path_generator.as_secs_f64()),
        )?;
        data.set_item("total_s", floats(&|r| r.latency.total().as_secs_f64()))?;
        data.set_item(
            "committed_duration_s",
            floats(&|r| r.committed.duration_s()),
        )?;
        data.set_item(
            "committed_length_m",
            floats(&|r| {
                r.committed
                    .position
                    .windows(2)
                    .map(|w| (w[1] - w[0]).norm())
                    .sum()
            }),
        )?;
        data.set_item("route_length_m", floats(&|r| r.route_length_m))?;
        let observed: Vec<u64> = replans.iter().map(|r| r.observed_cells).collect();
        data.set_item("observed_cells", observed)?;
        py.import("pandas")?.getattr("DataFrame")?.call1((data,))
    }

    fn __repr__(&self) -> String {
        let m = &self.result.metrics;
        format!(
            "ExploreResult(outcome={:?}, reason={:?}, replans={}, distance_m={:.1}, \
             min_clearance_m={:.3})",
            self.outcome(),
            self.reason(),
            self.result.replans.len(),
            m.distance_m,
            m.min_clearance_m
        )
    }
}

/// The true world `explore` was given.
enum World {
    Scene(dastar::grid::Scene),
    Grid(dastar::grid::VoxelGrid),
}

/// Flies from `start` to `goal` through `world`, seeing it only through `sensor`: at
/// every scan the belief map and the planner's layers are updated, a global route is planned on
/// the belief with unknown space free, and a trajectory that ends at rest and stays in
/// known-free space (unknown space occupied) is committed (`docs/design.md`, decision 18).
///
/// Args:
///     world: the true world, a `Scene` (voxelized at `resolution_m`; its movers move) or a
///         `VoxelGrid`.
///     `start`, `goal`: `(x, y, z)` metres, inside the world.
///     sensor: a `Lidar` or a `DepthCamera`; `None`: the default 16-beam `Lidar`.
///     `resolution_m`: the belief map's cells for a `Scene` (a grid's own are used).
///     `replan_rate_hz`, `horizon_m`, `uav_radius_m`, `tracking_margin_m`, `map_range_m`,
///     `mover_speed_mps`, `mover_horizon_s`, `hold_patience_s`, `max_time_s`,
///     `goal_tolerance_m`: as `dastar::online::ExploreConfig`.
///     `v_max_mps`, `a_max_mps2`: the speed limits.
///     `compute_optimum`: also plan on the true map for `metrics["distance_ratio"]`.
///     mcap: a path: the flight is also logged there as an MCAP file for Foxglove (the true
///         buildings, the belief filling in, the scans, the committed trajectory and the global
///         route at every replan, the movers and the drone), as `dastar explore --out` writes it.
///
/// Returns:
///     `ExploreResult`.
///
/// Raises:
///     `InvalidInputError`: a bad point or setting (the message names it).
///     `TypeError`: a world or sensor of the wrong type.
///     `OSError`: the MCAP file cannot be created.
#[pyfunction]
#[pyo3(
    signature = (
        world, start, goal, *, sensor = None, resolution_m = 1.0,
        replan_rate_hz = 10.0, horizon_m = 30.0, uav_radius_m = 0.5, tracking_margin_m = 0.3,
        map_range_m = 50.0, mover_speed_mps = 1.0, mover_horizon_s = 3.0,
        hold_patience_s = 10.0, max_time_s = 1200.0, goal_tolerance_m = 0.5,
        v_max_mps = 5.0, a_max_mps2 = 2.0, compute_optimum = true, mcap = None,
    ),
    text_signature = "(world, start, goal, *, sensor=None, resolution_m=1.0, \
        replan_rate_hz=10.0, horizon_m=30.0, uav_radius_m=0.5, tracking_margin_m=0.3, \
        map_range_m=50.0, mover_speed_mps=1.0, mover_horizon_s=3.0, hold_patience_s=10.0, \
        max_time_s=1200.0, goal_tolerance_m=0.5, v_max_mps=5.0, a_max_mps2=2.0, \
        compute_optimum=True, mcap=None)"
)]
#[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
pub fn explore(
    py: Python<'_>,
    world: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    sensor: Option<&Bound<'_, PyAny>>,
    resolution_m: f64,
    replan_rate_hz: f64,
    horizon_m: f64,
    uav_radius_m: f64,
    tracking_margin_m: f64,
    map_range_m: f64,
    mover_speed_mps: f64,
    mover_horizon_s: f64,
    hold_patience_s: f64,
    max_time_s: f64,
    goal_tolerance_m: f64,
    v_max_mps: f64,
    a_max_mps2: f64,
    compute_optimum: bool,
    mcap: Option<PathBuf>,
) -> PyResult<PyExploreResult> {
    let start = point3(start, "start")?;
    let goal = point3(goal, "goal")?;
    let sensor = match sensor {
        None => detach(py, ExploreSensor::default_lidar)?,
        Some(s) => {
            if let Ok(l) = s.cast::<PyLidar>() {
                ExploreSensor::Lidar(l.get().inner.clone())
            } else if let Ok(c) = s.cast::<PyDepthCamera>() {
                ExploreSensor::Depth(c.get().inner.clone())
            } else {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "sensor must be a Lidar, a DepthCamera or None",
                ));
            }
        }
    };
    let world = if let Ok(scene) = world.cast::<PyScene>() {
        World::Scene(scene.borrow().inner.clone())
    } else if let Ok(grid) = world.cast::<PyVoxelGrid>() {
        World::Grid(grid.get().inner.clone())
    } else {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "world must be a Scene or a VoxelGrid",
        ));
    };
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(invalid_input(
            py,
            format!("resolution_m must be finite and positive, got {resolution_m}"),
        ));
    }
    let config = ExploreConfig {
        replan_rate_hz,
        horizon_m,
        uav_radius_m,
        tracking_margin_m,
        map_range_m,
        mover_speed_mps,
        mover_horizon_s,
        hold_patience_s,
        max_time_s,
        goal_tolerance_m,
        compute_optimum,
        ..ExploreConfig::default()
    };
    let limits = SpeedLimits {
        v_max_mps,
        a_max_mps2,
        ..SpeedLimits::default()
    };
    detach(py, move || {
        let truth = match &world {
            World::Scene(scene) => TrueWorld::from_scene(scene, resolution_m)?,
            World::Grid(grid) => TrueWorld::from_grid(grid)?,
        };
        let mut log = mcap
            .map(|path| ExploreLog::create(path, &truth, ExploreLogOptions::default()))
            .transpose()?;
        let result = explore_watched(&truth, start, goal, &sensor, &limits, &config, |o| {
            if let Some(log) = log.as_mut() {
                log.observe(o);
            }
        })?;
        if let Some(log) = log {
            log.finish(&truth, &result)?;
        }
        let reference = result.flown_reference();
        let clearance = |p| truth.static_distance_m(&p);
        let flight_metrics = FlightMetrics::compute_with_radius(
            &result.flight,
            &reference,
            Some(&clearance),
            uav_radius_m,
        )?;
        Ok::<_, dastar::Error>(PyExploreResult {
            result,
            flight_metrics,
        })
    })
}
