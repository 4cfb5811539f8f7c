//! `Planner`, the `PlannedPath` it returns, and the `Waypoints` that `PlannedPath.simplify` keeps.

use std::sync::Mutex;

use dastar::grid::{OutsideCells, VoxelGrid};
use dastar::planner::{
    Algorithm, Connectivity, Heuristic, PenaltyPlacement, PlanError, PlannedPath, Planner,
    PlannerConfig, SimplifyConfig, Waypoints, simplify,
};
use numpy::{PyArray1, PyArray2, PyArrayDyn};
use pyo3::prelude::*;

use crate::convert::{Int, cell3, point3, points_array, points_from, rows_array};
use crate::detach;
use crate::errors::{PyDastarError, invalid_input};
use crate::grid::PyVoxelGrid;

/// The Python names of the heuristics, in the order of the `Heuristic` docs.
pub(crate) const HEURISTICS: [(&str, Heuristic); 5] = [
    ("euclidean", Heuristic::Euclidean),
    ("manhattan", Heuristic::Manhattan),
    ("chebyshev", Heuristic::Chebyshev),
    ("octile", Heuristic::Octile),
    ("density", Heuristic::Density),
];

/// The Python names of the penalty placements.
pub(crate) const PENALTIES: [(&str, PenaltyPlacement); 2] = [
    ("heuristic", PenaltyPlacement::Heuristic),
    ("edge_cost", PenaltyPlacement::EdgeCost),
];

/// The Python names of the search algorithms.
pub(crate) const ALGORITHMS: [(&str, Algorithm); 3] = [
    ("astar", Algorithm::AStar),
    ("jps", Algorithm::Jps),
    ("auto", Algorithm::Auto),
];

/// The Python names of the ways cells outside the map count in the density.
pub(crate) const OUTSIDE: [(&str, OutsideCells); 2] = [
    ("free", OutsideCells::Free),
    ("occupied", OutsideCells::Occupied),
];

/// The value called `name` in `table`, or the planner's `InvalidConfig` error for `field`.
pub(crate) fn lookup<T: Copy>(
    table: &[(&str, T)],
    field: &'static str,
    name: &str,
) -> Result<T, PlanError> {
    table
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, v)| v)
        .ok_or_else(|| {
            let names: Vec<String> = table.iter().map(|(n, _)| format!("'{n}'")).collect();
            PlanError::InvalidConfig {
                field,
                reason: format!("must be one of {}, got '{name}'", names.join(", ")),
            }
        })
}

/// The Python name of `value` in `table`.
pub(crate) fn name_of<T: Copy + PartialEq>(table: &[(&'static str, T)], value: T) -> &'static str {
    table
        .iter()
        .find(|(_, v)| *v == value)
        .map_or("?", |&(n, _)| n)
}

/// A planner configuration from the Python arguments of `Planner` (and `Pipeline`), errors
/// naming the argument.
#[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
pub(crate) fn planner_config(
    heuristic: &str,
    connectivity: &Int,
    corner_cutting: bool,
    w_alt: f64,
    w_obs: f64,
    penalty: &str,
    max_expansions: Option<&Int>,
    density_outside: &str,
    weight: Option<f64>,
) -> Result<PlannerConfig, PyDastarError> {
    // Python integers of any size: one past `u32` (or `u64`) is out of range like any other.
    let connectivity = connectivity
        .to::<u32>()
        .ok_or_else(|| PlanError::InvalidConfig {
            field: "connectivity",
            reason: format!("must be 6, 18 or 26, got {connectivity}"),
        })
        .and_then(Connectivity::from_neighbours)
        .map_err(PyDastarError::from)?;
    let max_expansions = match max_expansions {
        None => None,
        Some(n) => Some(n.to::<u64>().ok_or_else(|| {
            let negative = match n {
                Int::Fits(value) => *value < 0,
                // Either printed digits or int_text's "a negative integer of N bits".
                Int::Huge(text) => text.starts_with('-') || text.starts_with("a negative"),
            };
            let bound = if negative {
                "at least 1".to_owned()
            } else {
                format!("at most {}", u64::MAX)
            };
            PyDastarError::from(PlanError::InvalidConfig {
                field: "max_expansions",
                reason: format!("must be {bound} when set, got {n}"),
            })
        })?),
    };
    let heuristic = lookup(&HEURISTICS, "heuristic", heuristic).map_err(PyDastarError::from)?;
    let penalty = lookup(&PENALTIES, "penalty", penalty).map_err(PyDastarError::from)?;
    Ok(PlannerConfig {
        connectivity,
        corner_cutting,
        heuristic,
        w_alt,
        w_obs,
        penalty,
        max_expansions,
        density_outside: lookup(&OUTSIDE, "density_outside", density_outside)
            .map_err(PyDastarError::from)?,
        // `None`: the mode's own default (1.5 for DA* with edge costs, 1 otherwise).
        weight: weight.unwrap_or_else(|| PlannerConfig::default_weight(heuristic, penalty)),
        ..PlannerConfig::default()
    })
}

/// A* and Density-A* over one grid (plan on the inflated grid). Every query releases the GIL;
/// concurrent queries on one planner run one at a time.
// The Rust planner reuses its search workspace, so queries take `&mut`: it lives in a mutex that
// is locked with the GIL released (inside `detach`), so a thread waiting for it never holds the
// GIL that the thread holding it needs to return.
#[pyclass(name = "Planner", module = "dastar_rs", frozen)]
pub struct PyPlanner {
    /// The planner.
    planner: Mutex<Planner>,
    /// Its configuration (also inside the planner; kept here to read without the lock).
    config: PlannerConfig,
    /// Its grid (a cheap shared copy).
    grid: VoxelGrid,
}

impl PyPlanner {
    /// Runs `query` on the locked planner; call it inside [`detach`].
    fn with_planner<T>(
        &self,
        query: impl FnOnce(&mut Planner) -> Result<T, PlanError>,
    ) -> Result<T, PyDastarError> {
        let mut planner = self.planner.lock().map_err(|_| PyDastarError::Poisoned)?;
        query(&mut planner).map_err(PyDastarError::from)
    }
}

#[pymethods]
impl PyPlanner {
    /// A planner for `grid`; defaults are `PlannerConfig::default()`.
    #[new]
    #[pyo3(
        signature = (
            grid,
            *,
            heuristic = name_of(&HEURISTICS, PlannerConfig::default().heuristic),
            connectivity = Int::from(i128::from(PlannerConfig::default().connectivity.neighbours())),
            corner_cutting = PlannerConfig::default().corner_cutting,
            w_alt = PlannerConfig::default().w_alt,
            w_obs = PlannerConfig::default().w_obs,
            penalty = name_of(&PENALTIES, PlannerConfig::default().penalty),
            max_expansions = None,
            density_outside = name_of(&OUTSIDE, PlannerConfig::default().density_outside),
            weight = None,
            algorithm = name_of(&ALGORITHMS, PlannerConfig::default().algorithm),
        ),
        text_signature = "(grid, *, heuristic='octile', connectivity=26, corner_cutting=False, \
            w_alt=1.2, w_obs=3.0, penalty='edge_cost', max_expansions=None, \
            density_outside='free', weight=None, algorithm='auto')"
    )]
    #[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
    #[expect(
        clippy::needless_pass_by_value,
        reason = "pyo3 hands arguments over by value"
    )]
    fn new(
        py: Python<'_>,
        grid: &Bound<'_, PyVoxelGrid>,
        heuristic: &str,
        connectivity: Int,
        corner_cutting: bool,
        w_alt: f64,
        w_obs: f64,
        penalty: &str,
        max_expansions: Option<Int>,
        density_outside: &str,
        weight: Option<f64>,
        algorithm: &str,
    ) -> PyResult<Self> {
        let mut config = planner_config(
            heuristic,
            &connectivity,
            corner_cutting,
            w_alt,
            w_obs,
            penalty,
            max_expansions.as_ref(),
            density_outside,
            weight,
        )?;
        config.algorithm =
            lookup(&ALGORITHMS, "algorithm", algorithm).map_err(PyDastarError::from)?;
        let grid = grid.get().inner.clone();
        let planner = detach(py, || Planner::new(&grid, config))?;
        Ok(Self {
            planner: Mutex::new(planner),
            config,
            grid,
        })
    }

    /// Plans from the cell containing world point `start` to the one containing `goal` (metres).
    fn plan(
        &self,
        py: Python<'_>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
    ) -> PyResult<PyPath> {
        let (start, goal) = (point3(start, "start")?, point3(goal, "goal")?);
        let path = detach(py, || self.with_planner(|p| p.plan_world(start, goal)))?;
        Ok(PyPath::new(path, self.grid.clone()))
    }

    /// Plans from each row of `starts` to the same row of `goals` (`(Q, 3)` world points, metres)
    /// on `threads` threads (`None`: every core), one search workspace per thread, with the GIL
    /// released. Returns a list in input order holding a `PlannedPath`, or for a query that failed the
    /// exception instance `plan` would have raised (returned, not raised).
    #[pyo3(signature = (starts, goals, *, threads = None))]
    fn plan_many(
        &self,
        py: Python<'_>,
        starts: &Bound<'_, PyAny>,
        goals: &Bound<'_, PyAny>,
        threads: Option<Int>,
    ) -> PyResult<Vec<Py<PyAny>>> {
        let starts = points_from(starts, "starts")?;
        let goals = points_from(goals, "goals")?;
        if starts.len() != goals.len() {
            return Err(invalid_input(
                py,
                format!(
                    "starts and goals must have the same number of rows, got {} and {}",
                    starts.len(),
                    goals.len()
                ),
            ));
        }
        let threads = match threads {
            None => 0,
            Some(n) => match n.to::<usize>() {
                Some(t) if t >= 1 => t,
                _ => {
                    return Err(invalid_input(
                        py,
                        format!("threads must be at least 1 or None, got {n}"),
                    ));
                }
            },
        };
        let queries: Vec<_> = starts.into_iter().zip(goals).collect();
        let results = detach(py, || {
            self.with_planner(|p| Ok(p.plan_many_world(&queries, threads)))
        })?;
        results
            .into_iter()
            .map(|result| match result {
                Ok(path) => Ok(Py::new(py, PyPath::new(path, self.grid.clone()))?.into_any()),
                Err(e) => Ok(PyErr::from(PyDastarError::from(e))
                    .into_value(py)
                    .into_any()),
            })
            .collect()
    }

    /// Plans from cell `start_cell` to cell `goal_cell`.
    fn plan_cells(
        &self,
        py: Python<'_>,
        start_cell: &Bound<'_, PyAny>,
        goal_cell: &Bound<'_, PyAny>,
    ) -> PyResult<PyPath> {
        let dims = self.grid.dims();
        let start = cell3(start_cell, "start cell", dims)?;
        let goal = cell3(goal_cell, "goal cell", dims)?;
        let path = detach(py, || self.with_planner(|p| p.plan(start, goal)))?;
        Ok(PyPath::new(path, self.grid.clone()))
    }

    /// The grid searched (sharing its bits with the planner's copy).
    #[getter]
    fn grid(&self) -> PyVoxelGrid {
        PyVoxelGrid::from(self.grid.clone())
    }

    /// The heuristic's name.
    #[getter]
    fn heuristic(&self) -> &'static str {
        name_of(&HEURISTICS, self.config.heuristic)
    }

    /// Neighbours per step: 6, 18 or 26.
    #[getter]
    fn connectivity(&self) -> u32 {
        self.config.connectivity.neighbours()
    }

    /// Whether diagonal steps may cut the corners and edges of occupied cells.
    #[getter]
    fn corner_cutting(&self) -> bool {
        self.config.corner_cutting
    }

    /// Altitude-change weight of Density-A*.
    #[getter]
    fn w_alt(&self) -> f64 {
        self.config.w_alt
    }

    /// Obstacle-density weight of Density-A*.
    #[getter]
    fn w_obs(&self) -> f64 {
        self.config.w_obs
    }

    /// Where Density-A* charges its penalties: `"heuristic"` or `"edge_cost"`.
    #[getter]
    fn penalty(&self) -> &'static str {
        name_of(&PENALTIES, self.config.penalty)
    }

    /// The weighted-A* weight: the cost found is at most this many times the optimum.
    #[getter]
    fn weight(&self) -> f64 {
        self.config.weight
    }

    /// The expansion budget, or `None`.
    #[getter]
    fn max_expansions(&self) -> Option<u64> {
        self.config.max_expansions
    }

    /// How cells outside the map count in `d_obs`: `"free"` or `"occupied"`.
    #[getter]
    fn density_outside(&self) -> &'static str {
        name_of(&OUTSIDE, self.config.density_outside)
    }

    /// The algorithm asked for: `"astar"`, `"jps"` or `"auto"`.
    #[getter]
    fn algorithm(&self) -> &'static str {
        name_of(&ALGORITHMS, self.config.algorithm)
    }

    /// The search that runs: `"astar"` or `"jps"` (what `"auto"` picked).
    #[getter]
    fn resolved_algorithm(&self) -> &'static str {
        name_of(&ALGORITHMS, self.config.resolved_algorithm())
    }

    fn __repr__(&self) -> String {
        let [nx, ny, nz] = self.grid.dims();
        let c = &self.config;
        let budget = c
            .max_expansions
            .map_or_else(|| "None".to_owned(), |b| b.to_string());
        format!(
            "Planner(shape=({nx}, {ny}, {nz}), heuristic='{}', connectivity={}, \
             corner_cutting={}, w_alt={:?}, w_obs={:?}, penalty='{}', max_expansions={budget}, \
             density_outside='{}', weight={:?}, algorithm='{}')",
            self.heuristic(),
            c.connectivity.neighbours(),
            if c.corner_cutting { "True" } else { "False" },
            c.w_alt,
            c.w_obs,
            self.penalty(),
            self.density_outside(),
            c.weight,
            self.algorithm(),
        )
    }
}

/// A path through cell centres, start first, as a planner returns it.
#[pyclass(name = "PlannedPath", module = "dastar_rs", frozen)]
pub struct PyPath {
    /// The path.
    path: PlannedPath,
    /// The grid it was planned on (a cheap shared copy), for `simplify`'s line-of-sight check.
    grid: VoxelGrid,
}

impl PyPath {
    /// A path and the grid it was planned on.
    pub(crate) fn new(path: PlannedPath, grid: VoxelGrid) -> Self {
        Self { path, grid }
    }

    /// The path.
    pub(crate) fn path(&self) -> &PlannedPath {
        &self.path
    }
}

#[pymethods]
impl PyPath {
    /// The paper's simplification (§2.2.1) with the line-of-sight repair on the planning grid;
    /// defaults are `SimplifyConfig::default()` with the angle in degrees.
    #[pyo3(
        signature = (
            *,
            density_threshold = SimplifyConfig::default().density_threshold,
            angle_threshold_deg = SimplifyConfig::default().angle_threshold_rad.to_degrees(),
            uav_radius_m = SimplifyConfig::default().uav_radius_m,
            check_line_of_sight = SimplifyConfig::default().check_line_of_sight,
        ),
        text_signature = "(self, *, density_threshold=0.3, angle_threshold_deg=20.0, \
            uav_radius_m=0.0, check_line_of_sight=True)"
    )]
    fn simplify(
        &self,
        py: Python<'_>,
        density_threshold: f64,
        angle_threshold_deg: f64,
        uav_radius_m: f64,
        check_line_of_sight: bool,
    ) -> PyResult<PyWaypoints> {
        let config = SimplifyConfig {
            density_threshold,
            angle_threshold_rad: angle_threshold_deg.to_radians(),
            uav_radius_m,
            check_line_of_sight,
        };
        let waypoints = detach(py, || simplify(&self.path, &self.grid, &config))?;
        Ok(PyWaypoints::from(waypoints))
    }

    /// The grid the path was planned on.
    #[getter]
    fn grid(&self) -> PyVoxelGrid {
        PyVoxelGrid::from(self.grid.clone())
    }

    /// The paper's `(N, 4)` output: one `(x, y, z, d_obs)` row per node.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_array(py, &self.path.rows())
    }

    /// `(N, 3)` int64 cells `(i, j, k)`, start first.
    #[getter]
    fn cells<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let rows: Vec<[i64; 3]> = self
            .path
            .cells
            .iter()
            .map(|c| c.to_array().map(i64::from))
            .collect();
        rows_array(py, &rows)
    }

    /// `(N, 3)` float64 cell centres, metres.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 3]> = self.path.points.iter().map(|p| p.coords.into()).collect();
        rows_array(py, &rows)
    }

    /// `(N,)` obstacle density at each node.
    #[getter]
    fn d_obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.path.d_obs)
    }

    /// Cost as the search charged it (length, plus penalties when charged on edges).
    #[getter]
    fn cost(&self) -> f64 {
        self.path.cost
    }

    /// Length of the polyline, metres.
    #[getter]
    fn length_m(&self) -> f64 {
        self.path.length_m
    }

    /// Nodes expanded.
    #[getter]
    fn expanded(&self) -> u64 {
        self.path.stats.expanded
    }

    /// Nodes pushed onto the open list.
    #[getter]
    fn generated(&self) -> u64 {
        self.path.stats.generated
    }

    /// Wall time of the query, seconds.
    #[getter]
    fn elapsed_s(&self) -> f64 {
        self.path.stats.elapsed.as_secs_f64()
    }

    fn __len__(&self) -> usize {
        self.path.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "PlannedPath(nodes={}, cost={:?}, length_m={:?}, expanded={})",
            self.path.len(),
            self.path.cost,
            self.path.length_m,
            self.path.stats.expanded
        )
    }
}

/// The simplified path: the path nodes `PlannedPath.simplify` kept, start and goal included, each with
/// its `d_obs`.
#[pyclass(name = "Waypoints", module = "dastar_rs", frozen)]
pub struct PyWaypoints {
    /// The waypoints.
    pub(crate) inner: Waypoints,
}

impl From<Waypoints> for PyWaypoints {
    fn from(inner: Waypoints) -> Self {
        Self { inner }
    }
}

#[pymethods]
impl PyWaypoints {
    /// `(K, 3)` float64 world positions, metres.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        points_array(py, &self.inner.points)
    }

    /// `(K,)` obstacle density of each waypoint.
    #[getter]
    fn d_obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.d_obs)
    }

    /// `(K,)` int64 index of each waypoint in the path's nodes, strictly increasing.
    #[getter]
    fn source_index<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let index: Vec<i64> = self
            .inner
            .source_index
            .iter()
            .map(|&i| i64::try_from(i).unwrap_or(i64::MAX))
            .collect();
        PyArray1::from_vec(py, index)
    }

    /// `(K, 4)` rows `(x, y, z, d_obs)`, like `Path.nodes`.
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_array(py, &self.inner.rows())
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!("Waypoints(len={})", self.inner.len())
    }
}
