//! Python bindings of dastar: the native module `dastar_rs._dastar_rs`.
//!
//! Users import the package `dastar_rs`, whose `__init__.py` re-exports this module's names. Each
//! binding file is thin: it converts Python values, calls the dastar crates and converts back.
//!
//! - [`grid`]: `VoxelGrid` and `Scene`, numpy arrays in and out.
//! - [`planner`]: `Planner`, the `PlannedPath` it returns and the `Waypoints`
//!   `PlannedPath.simplify` keeps.
//! - [`nurbs`]: `NurbsCurve`, the speed profiles `time_optimal` and `trapezoidal`, `Trajectory`.
//! - [`mover`]: `Mover`, a moving box obstacle of a `Scene` or `ObstacleWorld`.
//! - [`world`]: `ObstacleWorld` and the `Certificate` of a swept-sphere check.
//! - [`occupancy`]: `OccupancyMap`, the log-odds map scans update.
//! - [`sensor`]: `Lidar` and `DepthCamera`, and the `Scan` they return.
//! - [`pipeline`]: `Pipeline`, `plan_path` and the `PipelineResult` of every stage.
//! - [`sim`]: `GuidanceModel` (MATLAB's, NED), the `Flight` and the simulation settings.
//! - [`simulate`]: `simulate`, which flies a waypoint array, a curve or a trajectory.
//! - [`fly`]: `fly` and its `FlyResult`, `write_mcap`.
//! - [`fleet`]: `Airspace`, `Intent`, `Reservation`, `conflicts` and `RefusedError`.
//! - [`explore`]: `explore`, the online loop, and its `ExploreResult`.
//! - [`reproduce`]: the statistics of the paper's tables, for `dastar_rs.sweep`.
//! - [`geoframe`]: `GeoFrame`, `Dem` and `add_terrain` (terrain and height rules).
//! - [`zones`]: `Zones` and `add_zones` (geographical zones as blocked cells).
//! - [`mission`]: `export_mission`, a pipeline result as a mission file.
//! - [`errors`]: the `DastarError` exception tree and the bridge from the Rust error types.
//!
//! Every call that may take long (planning, building a planner, inflating, distance fields,
//! density maps, voxelising, generating scenes and loading maps, simplifying, fitting and
//! evaluating curves, certifying, speed profiles, simulating, writing logs) releases the GIL through one helper,
//! `detach`.

mod convert;
pub mod errors;
pub mod explore;
pub mod fleet;
pub mod fly;
pub mod geo;
pub mod geoframe;
pub mod grid;
pub mod live;
pub mod maps;
pub mod mission;
pub mod mover;
pub mod nurbs;
pub mod occupancy;
pub mod pipeline;
pub mod planner;
mod reach;
pub mod reproduce;
pub mod sensor;
pub mod sim;
pub mod simulate;
pub mod world;
pub mod zones;

use pyo3::prelude::*;
use pyo3::types::PyType;

use crate::errors::PyDastarError;

/// Runs `work` with the GIL released (so other Python threads run meanwhile) and turns its error
/// into the matching Python exception.
///
/// # Errors
/// The exception [`errors`] maps `work`'s error to.
pub(crate) fn detach<T, E, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    F: Send + FnOnce() -> Result<T, E>,
    T: Send,
    E: Send + Into<PyDastarError>,
{
    py.detach(work).map_err(|e| PyErr::from(e.into()))
}

/// The native module: classes, exceptions and `__version__`.
#[pymodule]
fn _dastar_rs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<grid::PyVoxelGrid>()?;
    m.add_class::<grid::PyScene>()?;
    m.add_class::<mover::PyMover>()?;
    m.add_class::<occupancy::PyOccupancyMap>()?;
    m.add_class::<sensor::PyLidar>()?;
    m.add_class::<sensor::PyDepthCamera>()?;
    m.add_class::<sensor::PyScan>()?;
    m.add_class::<planner::PyPlanner>()?;
    m.add_class::<live::PyLivePlanner>()?;
    m.add_class::<planner::PyPath>()?;
    m.add_class::<planner::PyWaypoints>()?;
    m.add_class::<nurbs::PyNurbsCurve>()?;
    m.add_class::<nurbs::PyTrajectory>()?;
    m.add_class::<world::PyObstacleWorld>()?;
    m.add_class::<world::PyCertificate>()?;
    m.add_function(wrap_pyfunction!(nurbs::py_time_optimal, m)?)?;
    m.add_function(wrap_pyfunction!(nurbs::py_trapezoidal, m)?)?;
    m.add_class::<pipeline::PyPipeline>()?;
    m.add_class::<pipeline::PyPipelineResult>()?;
    m.add_function(wrap_pyfunction!(pipeline::plan_path, m)?)?;
    m.add_class::<sim::PyGuidanceModel>()?;
    m.add_class::<sim::PyFlight>()?;
    m.add_class::<fly::PyFlyResult>()?;
    m.add_function(wrap_pyfunction!(simulate::py_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(fly::fly, m)?)?;
    m.add_class::<explore::PyExploreResult>()?;
    m.add_function(wrap_pyfunction!(explore::explore, m)?)?;
    m.add_function(wrap_pyfunction!(fly::write_mcap, m)?)?;
    m.add_class::<fleet::PyAirspace>()?;
    m.add_class::<fleet::PyIntent>()?;
    m.add_class::<fleet::PyReservation>()?;
    m.add_function(wrap_pyfunction!(fleet::py_conflicts, m)?)?;
    m.add("RefusedError", py.get_type::<fleet::RefusedError>())?;
    m.add_function(wrap_pyfunction!(geo::project_lonlat, m)?)?;
    m.add_class::<geoframe::PyGeoFrame>()?;
    m.add_class::<geoframe::PyDem>()?;
    m.add_function(wrap_pyfunction!(geoframe::add_terrain, m)?)?;
    m.add_class::<zones::PyZones>()?;
    m.add_function(wrap_pyfunction!(zones::add_zones, m)?)?;
    m.add_function(wrap_pyfunction!(mission::export_mission, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce::stats, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce::table2_summary, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce::table4_summary, m)?)?;
    m.add("DastarError", py.get_type::<errors::DastarError>())?;
    let invalid_input: &Bound<'_, PyType> = errors::invalid_input_type(py)?;
    m.add("InvalidInputError", invalid_input)?;
    m.add("NoPathError", py.get_type::<errors::NoPathError>())?;
    m.add(
        "BudgetExhaustedError",
        py.get_type::<errors::BudgetExhaustedError>(),
    )?;
    m.add("MapFormatError", py.get_type::<errors::MapFormatError>())?;
    m.add(
        "SceneGenerationError",
        py.get_type::<errors::SceneGenerationError>(),
    )?;
    m.add(
        "CertificationError",
        py.get_type::<errors::CertificationError>(),
    )?;
    Ok(())
}
