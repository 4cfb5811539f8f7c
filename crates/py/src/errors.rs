//! The exception tree of `dastar_rs` and the bridge from the dastar error types to it.
//!
//! ```text
//! Exception
//! └── DastarError
//!     ├── InvalidInputError (also a ValueError)  bad arguments: shapes, NaN, config, endpoints
//!     ├── NoPathError                             the goal is not reachable from the start
//!     ├── BudgetExhaustedError                    `max_expansions` ran out first (a path may
//!     │                                           still exist, so it is not a NoPathError)
//!     ├── MapFormatError                          a malformed map file (`.3dmap`, `.bt`, point
//!     │                                           cloud…): names the file and what is wrong
//!     ├── SceneGenerationError                    `Scene.random_urban` could not place its boxes
//!     └── CertificationError                      no curve through the path could be certified
//!                                                 collision-free
//! ```
//!
//! NURBS errors are all `InvalidInputError` (a bad curve, parameter, waypoint list or speed
//! limit) except a failed speed-profile solve, which is a plain `DastarError`. Simulation errors
//! (bad step, NaN state, empty reference) are `InvalidInputError`; a diverged flight or a log that
//! cannot be encoded is a plain `DastarError`.
//!
//! A file that cannot be opened or read raises the built-in `OSError` subclass for its errno
//! (`FileNotFoundError`, `PermissionError`, …) with `filename` set, as `open()` would; a wrong
//! argument type raises `TypeError`.
//!
//! The orphan rule forbids `impl From<dastar::Error> for PyErr` here, so errors travel as the
//! local [`PyDastarError`], which converts into a [`PyErr`] (the `?` operator does it).

use dastar::Error;
use dastar::grid::{GridError, MapError};
use dastar::nurbs::NurbsError;
use dastar::planner::PlanError;
use dastar::quadsim::SimError;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};

create_exception!(
    dastar_rs,
    DastarError,
    PyException,
    "Base class of the errors dastar_rs raises.\n\nA wrong argument type raises TypeError and an \
     unreadable file the built-in OSError subclass instead."
);
create_exception!(
    dastar_rs,
    NoPathError,
    DastarError,
    "No path joins start and goal: they lie in different free components of the grid."
);
create_exception!(
    dastar_rs,
    BudgetExhaustedError,
    DastarError,
    "The search expanded `max_expansions` nodes without reaching the goal. A path may still \
     exist (a larger budget may find it), so this is not a NoPathError."
);
create_exception!(
    dastar_rs,
    MapFormatError,
    DastarError,
    "A map file is malformed (a .3dmap, OctoMap .bt, point cloud or other map file), or its \
     format is unknown; the message names the file and what is wrong (the line, where there is \
     one)."
);
create_exception!(
    dastar_rs,
    SceneGenerationError,
    DastarError,
    "Scene.random_urban could not place the requested obstacles within max_attempts draws."
);

create_exception!(
    dastar_rs,
    CertificationError,
    DastarError,
    "No collision-free curve was found: the smoothed curve still touched an obstacle after \
     raising the mobility setting alpha to 1 and inserting control points. An uncertified curve \
     is never returned."
);

/// The docstring of `InvalidInputError`.
const INVALID_INPUT_DOC: &str = "An argument is out of range: a wrong array shape, an empty \
    grid, a NaN or infinite value, an invalid configuration, or a start or goal outside the map \
    or inside an obstacle. Also a ValueError.";

/// `InvalidInputError(DastarError, ValueError)`, made once per interpreter.
static INVALID_INPUT: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// The class `dastar_rs.InvalidInputError`, a subclass of both `DastarError` and `ValueError`.
///
/// `create_exception!` takes one base, so the class is made by calling `type(name, bases,
/// namespace)`, as a `class` statement would.
///
/// # Errors
/// Only if Python cannot create the class.
pub fn invalid_input_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    INVALID_INPUT
        .get_or_try_init(py, || {
            let bases = (py.get_type::<DastarError>(), py.get_type::<PyValueError>());
            let namespace = PyDict::new(py);
            namespace.set_item("__doc__", INVALID_INPUT_DOC)?;
            namespace.set_item("__module__", "dastar_rs")?;
            let class = py
                .get_type::<PyType>()
                .call1(("InvalidInputError", bases, namespace))?;
            Ok::<_, PyErr>(class.cast_into::<PyType>()?.unbind())
        })
        .map(|class| class.bind(py))
}

/// An `InvalidInputError` with `message`.
pub fn invalid_input(py: Python<'_>, message: impl Into<String>) -> PyErr {
    match invalid_input_type(py) {
        Ok(class) => PyErr::from_type(class.clone(), message.into()),
        Err(e) => e,
    }
}

/// A dastar error on its way to Python: convert with `PyErr::from` or `?`.
#[derive(Debug)]
pub enum PyDastarError {
    /// An error of the dastar crates.
    Dastar(Error),
    /// A planner's mutex was poisoned: an earlier call panicked while holding it, so its search
    /// state is unknown.
    Poisoned,
}

impl From<Error> for PyDastarError {
    fn from(e: Error) -> Self {
        Self::Dastar(e)
    }
}

impl From<GridError> for PyDastarError {
    fn from(e: GridError) -> Self {
        Self::Dastar(Error::Grid(e))
    }
}

impl From<MapError> for PyDastarError {
    fn from(e: MapError) -> Self {
        Self::Dastar(Error::Grid(GridError::from(e)))
    }
}

impl From<PlanError> for PyDastarError {
    fn from(e: PlanError) -> Self {
        Self::Dastar(Error::Plan(e))
    }
}

impl From<NurbsError> for PyDastarError {
    fn from(e: NurbsError) -> Self {
        Self::Dastar(Error::Nurbs(e))
    }
}

impl From<SimError> for PyDastarError {
    fn from(e: SimError) -> Self {
        Self::Dastar(Error::Sim(e))
    }
}

impl From<std::convert::Infallible> for PyDastarError {
    fn from(e: std::convert::Infallible) -> Self {
        match e {}
    }
}

impl From<PyDastarError> for PyErr {
    fn from(e: PyDastarError) -> Self {
        Python::attach(|py| match e {
            PyDastarError::Dastar(Error::Grid(e)) => grid_error(py, e),
            PyDastarError::Dastar(Error::Plan(e)) => plan_error(py, e),
            PyDastarError::Dastar(Error::Nurbs(e)) => nurbs_error(py, e),
            PyDastarError::Dastar(Error::Sim(e)) => sim_error(py, e),
            PyDastarError::Dastar(
                e @ (Error::InvalidConfig { .. } | Error::StartIsGoal { .. }),
            ) => invalid_input(py, e.to_string()),
            PyDastarError::Dastar(
                e @ (Error::Uncertifiable { .. } | Error::PathTouches { .. }),
            ) => CertificationError::new_err(e.to_string()),
            PyDastarError::Dastar(Error::Io { path, source }) => os_error(&path, &source),
            PyDastarError::Dastar(Error::Export(
                e @ dastar::export::ExportError::LegTouches { .. },
            )) => CertificationError::new_err(e.to_string()),
            PyDastarError::Dastar(Error::Export(e)) => invalid_input(py, e.to_string()),
            PyDastarError::Dastar(other) => DastarError::new_err(other.to_string()),
            PyDastarError::Poisoned => DastarError::new_err(
                "this Planner is unusable: an earlier call panicked while planning; create a new \
                 Planner",
            ),
        })
    }
}

/// The exception for a grid error; see the module docs for the tree.
fn grid_error(py: Python<'_>, e: GridError) -> PyErr {
    match e {
        // A mesh or footprint file's content; their other errors are bad arguments (below).
        GridError::Mesh(ref m) if m.is_format_error() => MapFormatError::new_err(e.to_string()),
        GridError::Footprint(ref f) if f.is_format_error() => {
            MapFormatError::new_err(e.to_string())
        }
        GridError::EmptyGrid { .. }
        | GridError::Mesh(_)
        | GridError::Footprint(_)
        | GridError::TooManyCells { .. }
        | GridError::InvalidResolution { .. }
        | GridError::NonFinitePoint { .. }
        | GridError::PointOutsideMap { .. }
        | GridError::CellOutsideGrid { .. }
        | GridError::OccupancyLength { .. }
        | GridError::InvalidRadius { .. }
        | GridError::InvalidBox { .. }
        | GridError::InvalidSceneParameter { .. }
        | GridError::NoSamples
        | GridError::NonFiniteSample { .. }
        | GridError::InvalidSweepRadius { .. }
        | GridError::CoordinateOutOfRange { .. }
        | GridError::TooManyObstacles { .. }
        | GridError::ZeroLengthRay { .. }
        | GridError::InvalidSensorModel { .. }
        | GridError::InvalidMoverSize { .. }
        | GridError::EmptyMoverPath
        | GridError::NonFiniteMoverKnot { .. }
        | GridError::NonIncreasingMoverTime { .. }
        | GridError::OpenMoverLoop { .. }
        | GridError::NonFiniteTime { .. } => invalid_input(py, e.to_string()),
        GridError::MapFormat { .. } => MapFormatError::new_err(e.to_string()),
        GridError::SceneGenerationFailed { .. } | GridError::MoverGenerationFailed { .. } => {
            SceneGenerationError::new_err(e.to_string())
        }
        GridError::Io { path, source } => os_error(&path, &source),
        GridError::Map(e) => map_error(py, *e),
        GridError::Geo(e) => geo_error(py, e),
        other => DastarError::new_err(other.to_string()),
    }
}

/// The exception for a geographic error: an unreadable DEM or zones file an `OSError`-like
/// `MapFormatError`, a malformed zones file or a DEM in a form that is not read a `MapFormatError`, anything else (bad
/// coordinates, a void or a point outside the DEM, a bad rule) `InvalidInputError`.
fn geo_error(py: Python<'_>, e: dastar::grid::geo::GeoError) -> PyErr {
    use dastar::grid::geo::GeoError;
    match e {
        GeoError::Io { .. }
        | GeoError::UnsupportedDem { .. }
        | GeoError::BadZone { .. }
        | GeoError::ZonesTooLarge { .. } => MapFormatError::new_err(e.to_string()),
        other => invalid_input(py, other.to_string()),
    }
}

/// The exception for a map-file error: bad options are `InvalidInputError`, an unreadable file
/// an `OSError`, anything wrong with the file a `MapFormatError`.
fn map_error(py: Python<'_>, e: MapError) -> PyErr {
    match e {
        MapError::Io { path, source } => os_error(&path, &source),
        MapError::Grid(e) => grid_error(py, *e),
        e if e.is_invalid_input() => invalid_input(py, e.to_string()),
        other => MapFormatError::new_err(other.to_string()),
    }
}

/// The exception for a planner error; see the module docs for the tree.
fn plan_error(py: Python<'_>, e: PlanError) -> PyErr {
    match e {
        PlanError::InvalidConfig { .. }
        | PlanError::InvalidPath { .. }
        | PlanError::OutsideGrid { .. }
        | PlanError::BadPoint { .. }
        | PlanError::Blocked { .. }
        | PlanError::PatchMismatch { .. } => invalid_input(py, e.to_string()),
        PlanError::Unreachable { .. } => NoPathError::new_err(e.to_string()),
        PlanError::BudgetExhausted { .. } => BudgetExhaustedError::new_err(e.to_string()),
        PlanError::Grid(e) => grid_error(py, e),
        other => DastarError::new_err(other.to_string()),
    }
}

/// The exception for a NURBS error; see the module docs for the tree.
fn nurbs_error(py: Python<'_>, e: NurbsError) -> PyErr {
    match e {
        NurbsError::InvalidInput { .. }
        | NurbsError::InvalidDegree { .. }
        | NurbsError::TooFewControlPoints { .. }
        | NurbsError::KnotCount { .. }
        | NurbsError::KnotsNotNondecreasing { .. }
        | NurbsError::NonPositiveWeight { .. }
        | NurbsError::NonFinite { .. }
        | NurbsError::NotClamped { .. }
        | NurbsError::KnotMultiplicity { .. }
        | NurbsError::DegenerateDomain { .. }
        | NurbsError::ParameterOutsideDomain { .. }
        | NurbsError::DerivativeOrder { .. }
        | NurbsError::LengthMismatch { .. }
        | NurbsError::TooFewWaypoints { .. }
        | NurbsError::DuplicatePoints { .. }
        | NurbsError::DensityOutOfRange { .. }
        | NurbsError::ArcLengthOutOfRange { .. }
        | NurbsError::TooFewSamples { .. }
        | NurbsError::TooManySamples { .. } => invalid_input(py, e.to_string()),
        // `SolverFailed` (clarabel did not converge) and any later variant.
        other => DastarError::new_err(other.to_string()),
    }
}

/// The exception for a simulation or log error; see the module docs for the tree.
fn sim_error(py: Python<'_>, e: SimError) -> PyErr {
    match e {
        SimError::InvalidInput { .. }
        | SimError::EmptyInput { .. }
        | SimError::LengthMismatch { .. }
        | SimError::NonFinite { .. } => invalid_input(py, e.to_string()),
        SimError::Io { path, source } => os_error(&path, &source),
        // `Diverged`, `Mcap`, `LogEncode` and any later variant.
        other => DastarError::new_err(other.to_string()),
    }
}

/// `OSError(errno, strerror, filename)`, which Python turns into the subclass for the errno
/// (`FileNotFoundError` for `ENOENT`), as `open()` raises it.
fn os_error(path: &std::path::Path, source: &std::io::Error) -> PyErr {
    let filename = path.display().to_string();
    match source.raw_os_error() {
        Some(errno) => {
            let text = source.to_string();
            let suffix = format!(" (os error {errno})");
            let strerror = text.strip_suffix(&suffix).unwrap_or(&text).to_owned();
            PyOSError::new_err((errno, strerror, filename))
        }
        None => PyOSError::new_err(format!("cannot access {filename}: {source}")),
    }
}
