//! `OccupancyMap`: a three-state log-odds map updated by range scans, numpy arrays in and out.

use std::path::PathBuf;

use dastar::grid::occupancy::{CellState, OccupancyMap, SensorModel};
use dastar::nalgebra::Point3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::convert::{box6, point3, points_from, rows_array, tuple3};
use crate::grid::PyVoxelGrid;
use crate::{detach, maps};

/// A probabilistic occupancy map (OctoMap's sensor model), sparse, updated by range scans.
#[pyclass(name = "OccupancyMap", module = "dastar_rs")]
#[derive(Clone, Debug)]
pub struct PyOccupancyMap {
    pub(crate) inner: OccupancyMap,
}

/// Cell centres `(M, 3)` and their classes `(M,)`, as `observed` returns them.
type Observed<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i8>>);

/// The class of a cell as `classify` returns it.
fn state_code(state: CellState) -> i8 {
    match state {
        CellState::Unknown => -1,
        CellState::Free => 0,
        CellState::Occupied => 1,
    }
}

#[pymethods]
impl PyOccupancyMap {
    #[new]
    #[pyo3(signature = (
        bounds, resolution, *, prob_hit = 0.7, prob_miss = 0.4, clamp_min = 0.1192,
        clamp_max = 0.971, threshold = 0.5, max_range_m = None, decay_per_s = 0.0,
    ))]
    #[expect(
        clippy::too_many_arguments,
        reason = "OctoMap's settings, keyword-only in Python"
    )]
    fn new(
        py: Python<'_>,
        bounds: &Bound<'_, PyAny>,
        resolution: f64,
        prob_hit: f64,
        prob_miss: f64,
        clamp_min: f64,
        clamp_max: f64,
        threshold: f64,
        max_range_m: Option<f64>,
        decay_per_s: f64,
    ) -> PyResult<Self> {
        let b = box6(bounds, "bounds")?;
        let model = SensorModel {
            prob_hit,
            prob_miss,
            clamp_min,
            clamp_max,
            threshold,
            max_range_m,
            decay_per_s,
        };
        let (min, max) = (Point3::new(b[0], b[1], b[2]), Point3::new(b[3], b[4], b[5]));
        let inner = detach(py, || OccupancyMap::new(min, max, resolution, model))?;
        Ok(Self { inner })
    }

    /// Reads an OctoMap `.bt` file; the map spans its known leaves, at its resolution.
    #[staticmethod]
    fn load_octomap(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = detach(py, || {
            OccupancyMap::from_octomap(path, SensorModel::default())
        })?;
        Ok(Self { inner })
    }

    /// Inserts one scan from sensor position `origin`, with the GIL released.
    #[pyo3(signature = (origin, points, *, time_s = None))]
    fn insert_scan(
        &mut self,
        py: Python<'_>,
        origin: &Bound<'_, PyAny>,
        points: &Bound<'_, PyAny>,
        time_s: Option<f64>,
    ) -> PyResult<()> {
        let origin = point3(origin, "origin")?;
        let points = points_from(points, "points")?;
        let map = &mut self.inner;
        let time_s = time_s.unwrap_or_else(|| map.time_s());
        detach(py, || map.insert_scan_at(time_s, origin, &points))
    }

    /// The class of the cell holding each point: -1 unknown, 0 free, 1 occupied.
    fn classify<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<i8>>> {
        let points = points_from(points, "points")?;
        let map = &self.inner;
        let codes = py.detach(|| {
            points
                .iter()
                .map(|&p| state_code(map.state_at(p)))
                .collect::<Vec<_>>()
        });
        Ok(PyArray1::from_vec(py, codes))
    }

    /// The log-odds of the cell holding each point, NaN where unknown.
    fn log_odds<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let points = points_from(points, "points")?;
        let map = &self.inner;
        let values = py.detach(|| {
            points
                .iter()
                .map(|&p| map.log_odds_at(p).unwrap_or(f32::NAN))
                .collect::<Vec<_>>()
        });
        Ok(PyArray1::from_vec(py, values))
    }

    /// The map as a `VoxelGrid`, unknown cells `"occupied"` or `"free"`.
    #[pyo3(signature = (unknown = "occupied"))]
    fn to_grid(&self, py: Python<'_>, unknown: &str) -> PyResult<PyVoxelGrid> {
        let unknown = maps::unknown_space(py, unknown)?;
        let map = &self.inner;
        Ok(detach(py, || map.to_voxel_grid(unknown))?.into())
    }

    /// Writes the observed cells as an OctoMap `.bt` file, with the GIL released.
    fn save_octomap(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let map = &self.inner;
        detach(py, move || map.save_octomap(&path))
    }

    /// The centres of the observed cells, `(M, 3)`, and their classes, `(M,)` int8.
    fn observed<'py>(&self, py: Python<'py>) -> PyResult<Observed<'py>> {
        let map = &self.inner;
        let (centres, codes) = py.detach(|| {
            let (mut centres, mut codes) = (Vec::new(), Vec::new());
            map.for_each_observed(|cell, state| {
                centres.push(map.cell_center(cell).coords.into());
                codes.push(state_code(state));
            });
            (centres, codes)
        });
        Ok((
            rows_array::<f64, 3>(py, &centres)?,
            PyArray1::from_vec(py, codes),
        ))
    }

    /// Cells observed at least once (and not forgotten by decay).
    #[getter]
    fn observed_cells(&self) -> u64 {
        self.inner.observed_cells()
    }

    /// Bytes the map holds.
    #[getter]
    fn memory_bytes(&self) -> usize {
        self.inner.memory_bytes()
    }

    /// Cell edge, metres.
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.resolution_m()
    }

    /// Cells along x, y and z.
    #[getter]
    fn shape(&self) -> (u32, u32, u32) {
        let [x, y, z] = self.inner.dims();
        (x, y, z)
    }

    /// World position of the min corner (on OctoMap's lattice), metres.
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        tuple3(self.inner.origin())
    }

    fn __repr__(&self) -> String {
        let [x, y, z] = self.inner.dims();
        format!(
            "OccupancyMap(shape=({x}, {y}, {z}), resolution={}, observed_cells={})",
            self.inner.resolution_m(),
            self.inner.observed_cells()
        )
    }
}
