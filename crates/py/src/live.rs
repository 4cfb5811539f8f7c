//! `LivePlanner`: a planner on a raw grid with a safety zone whose layers follow map updates.

use std::sync::Mutex;

use dastar::grid::{CellBox, GridIndex, VoxelGrid};
use dastar::planner::{LivePlanner, PlanError, PlannerConfig};
use numpy::PyReadonlyArray2;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::convert::{Int, cell3, point3};
use crate::detach;
use crate::errors::{PyDastarError, invalid_input};
use crate::grid::PyVoxelGrid;
use crate::maps;
use crate::occupancy::PyOccupancyMap;
use crate::planner::{
    ALGORITHMS, HEURISTICS, OUTSIDE, PENALTIES, PyPath, lookup, name_of, planner_config,
};

/// A box of cells as Python returns it: `(first_cell, dims)`.
type PyBox = ((u32, u32, u32), (u32, u32, u32));

fn py_box(bx: Option<CellBox>) -> Option<PyBox> {
    bx.map(|b| {
        let [i, j, k] = b.first.to_array();
        let [x, y, z] = b.dims;
        ((i, j, k), (x, y, z))
    })
}

/// A planner on a raw occupancy grid inflated by a safety radius, whose layers (safety zone,
/// free-space components, jump layouts) are updated in the changed box only, equal to a fresh
/// build. Every call releases the GIL; calls on one planner run one at a time.
#[pyclass(name = "LivePlanner", module = "dastar_rs", frozen)]
pub struct PyLivePlanner {
    live: Mutex<LivePlanner>,
    config: PlannerConfig,
}

impl PyLivePlanner {
    /// Runs `work` on the locked planner; call it inside [`detach`].
    fn with_live<T>(
        &self,
        work: impl FnOnce(&mut LivePlanner) -> Result<T, PlanError>,
    ) -> Result<T, PyDastarError> {
        let mut live = self.live.lock().map_err(|_| PyDastarError::Poisoned)?;
        work(&mut live).map_err(PyDastarError::from)
    }

    /// The planner's (inflated) grid, a cheap shared copy.
    fn planned_grid(&self) -> Result<VoxelGrid, PyDastarError> {
        self.with_live(|l| Ok(l.planner().grid().clone()))
    }
}

#[pymethods]
impl PyLivePlanner {
    /// A live planner for raw grid `grid` with a safety zone of `radius_m`; the other
    /// arguments are those of `Planner`.
    #[new]
    #[pyo3(
        signature = (
            grid,
            radius_m,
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
        text_signature = "(grid, radius_m, *, heuristic='octile', connectivity=26, \
            corner_cutting=False, w_alt=1.2, w_obs=3.0, penalty='edge_cost', \
            max_expansions=None, density_outside='free', weight=None, algorithm='auto')"
    )]
    #[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
    #[expect(
        clippy::needless_pass_by_value,
        reason = "pyo3 hands arguments over by value"
    )]
    fn new(
        py: Python<'_>,
        grid: &Bound<'_, PyVoxelGrid>,
        radius_m: f64,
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
        let live = detach(py, || LivePlanner::new(&grid, radius_m, config))?;
        Ok(Self {
            live: Mutex::new(live),
            config,
        })
    }

    /// Brings the planner in step with `occupancy_map` (same bounds and resolution), unknown
    /// cells `"free"` or `"occupied"`. With `first_cell` and `dims`, only that box of cells is
    /// read (the box a scan touched: the update then costs what the box costs); without them,
    /// the whole map. Returns the box of the planner's grid that changed as
    /// `(first_cell, dims)`, or `None`.
    #[pyo3(signature = (occupancy_map, *, unknown = "free", first_cell = None, dims = None))]
    fn update(
        &self,
        py: Python<'_>,
        occupancy_map: &Bound<'_, PyOccupancyMap>,
        unknown: &str,
        first_cell: Option<&Bound<'_, PyAny>>,
        dims: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<PyBox>> {
        let unknown = maps::unknown_space(py, unknown)?;
        let map = occupancy_map.borrow();
        let map_dims = map.inner.dims();
        let bx = match (first_cell, dims) {
            (None, None) => CellBox::whole(map_dims),
            (Some(first), Some(dims)) => {
                let first = cell3(first, "first_cell", map_dims)?;
                let size = cell3(dims, "dims", [u32::MAX; 3])?.to_array();
                let bx = CellBox::new(first, size);
                if !bx.fits(map_dims) || bx.is_empty() {
                    return Err(invalid_input(
                        py,
                        format!(
                            "the box of {size:?} cells from {first} must be non-empty and lie inside the map's {map_dims:?} cells"
                        ),
                    ));
                }
                bx
            }
            _ => {
                return Err(invalid_input(
                    py,
                    "first_cell and dims are given together or not at all",
                ));
            }
        };
        let map = &map.inner;
        let changed = detach(py, || {
            self.with_live(|l| l.update_from_map(map, unknown, bx))
        })?;
        Ok(py_box(changed))
    }

    /// Sets (`occupied=True`) or clears raw cells: `cells` is an `(N, 3)` `int64` array of cell
    /// indices. Returns the box of the planner's grid that changed, or `None`.
    fn update_cells(
        &self,
        py: Python<'_>,
        cells: &Bound<'_, PyAny>,
        occupied: bool,
    ) -> PyResult<Option<PyBox>> {
        let array: PyReadonlyArray2<'_, i64> = cells.extract().map_err(|_| {
            PyTypeError::new_err("cells must be an (N, 3) numpy array of int64 cell indices")
        })?;
        let view = array.as_array();
        if view.ncols() != 3 {
            return Err(invalid_input(
                py,
                format!("cells must have 3 columns, got {}", view.ncols()),
            ));
        }
        let mut list = Vec::with_capacity(view.nrows());
        for row in view.rows() {
            let index = |a: usize| u32::try_from(row[a]).ok();
            let (Some(i), Some(j), Some(k)) = (index(0), index(1), index(2)) else {
                return Err(invalid_input(
                    py,
                    format!(
                        "cell ({}, {}, {}) is not a cell index of the map",
                        row[0], row[1], row[2]
                    ),
                ));
            };
            list.push((GridIndex::new(i, j, k), occupied));
        }
        let changed = detach(py, || self.with_live(|l| l.update_cells(&list)))?;
        Ok(py_box(changed))
    }

    /// Plans from the cell containing world point `start` to the one containing `goal`
    /// (metres) on the current map.
    fn plan(
        &self,
        py: Python<'_>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
    ) -> PyResult<PyPath> {
        let (start, goal) = (point3(start, "start")?, point3(goal, "goal")?);
        let (path, grid) = detach(py, || {
            self.with_live(|l| {
                let path = l.planner_mut().plan_world(start, goal)?;
                Ok((path, l.planner().grid().clone()))
            })
        })?;
        Ok(PyPath::new(path, grid))
    }

    /// Plans from cell `start_cell` to cell `goal_cell` on the current map.
    fn plan_cells(
        &self,
        py: Python<'_>,
        start_cell: &Bound<'_, PyAny>,
        goal_cell: &Bound<'_, PyAny>,
    ) -> PyResult<PyPath> {
        let grid = self.planned_grid()?;
        let start = cell3(start_cell, "start cell", grid.dims())?;
        let goal = cell3(goal_cell, "goal cell", grid.dims())?;
        drop(grid);
        let (path, grid) = detach(py, || {
            self.with_live(|l| {
                let path = l.plan(start, goal)?;
                Ok((path, l.planner().grid().clone()))
            })
        })?;
        Ok(PyPath::new(path, grid))
    }

    /// The grid searched: the raw grid inflated by the radius, as of now (a copy that shares
    /// bits until the next update).
    #[getter]
    fn grid(&self) -> PyResult<PyVoxelGrid> {
        Ok(PyVoxelGrid::from(self.planned_grid()?))
    }

    /// The raw grid, as of now.
    #[getter]
    fn raw_grid(&self) -> PyResult<PyVoxelGrid> {
        Ok(PyVoxelGrid::from(self.with_live(|l| Ok(l.raw().clone()))?))
    }

    /// The safety radius, metres.
    #[getter]
    fn radius_m(&self) -> PyResult<f64> {
        Ok(self.with_live(|l| Ok(l.radius_m()))?)
    }

    /// The search run: `"astar"` or `"jps"`.
    #[getter]
    fn algorithm(&self) -> PyResult<&'static str> {
        let algorithm = self.with_live(|l| Ok(l.planner().algorithm()))?;
        Ok(name_of(&ALGORITHMS, algorithm))
    }

    fn __repr__(&self) -> String {
        format!(
            "LivePlanner(heuristic='{}', connectivity={})",
            name_of(&HEURISTICS, self.config.heuristic),
            self.config.connectivity.neighbours()
        )
    }
}
