//! Meshes and building footprints: argument conversion for `VoxelGrid.from_mesh` (files of both
//! come in through `VoxelGrid.load`), and the private `_project_lonlat` that the tests compare
//! with pyproj.

use dastar::grid::formats::MeshFill;
use dastar::grid::formats::footprints::TransverseMercator;
use dastar::grid::{GridError, VoxelGrid};
use numpy::{PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray};
use numpy::{PyUntypedArrayMethods, dtype};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::convert::Int;
use crate::detach;
use crate::errors::invalid_input;

/// The rows of an `(M, 3)` integer array-like of vertex indices; an empty sequence is no faces.
///
/// # Errors
/// `TypeError` unless the values are integers; `InvalidInputError` for another shape or an
/// index that is negative or past `u32` (the grid names indices past the vertices).
pub(crate) fn faces_from(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u32; 3]>> {
    let py = obj.py();
    let array = py
        .import("numpy")?
        .getattr("asarray")?
        .call1((obj,))
        .map_err(|e| invalid_input(py, format!("faces must be a rectangular array: {e}")))?;
    let array = array.cast_into::<PyUntypedArray>()?;
    let shape = array.shape().to_vec();
    if shape == [0] {
        return Ok(Vec::new());
    }
    if !matches!(array.dtype().kind(), b'i' | b'u') {
        return Err(PyTypeError::new_err(format!(
            "faces must hold integer vertex indices, got dtype {}",
            array.dtype()
        )));
    }
    if shape.len() != 2 || shape[1] != 3 {
        return Err(invalid_input(
            py,
            format!("faces must have shape (M, 3) (vertex indices), got shape {shape:?}"),
        ));
    }
    // int64 holds every uint32 and every negative index, so out-of-range values stay visible.
    let ints = array.call_method1("astype", (dtype::<i64>(py),))?;
    let ints = ints.cast_into::<PyArrayDyn<i64>>()?;
    let readonly = ints.try_readonly()?;
    let view = readonly.as_array();
    let mut faces = Vec::with_capacity(shape[0]);
    for (n, row) in view.rows().into_iter().enumerate() {
        let mut f = [0u32; 3];
        for (slot, &v) in f.iter_mut().zip(row.iter()) {
            *slot = u32::try_from(v).map_err(|_| {
                invalid_input(
                    py,
                    format!("face {n} has vertex index {v}; indices are 0 ≤ index < 2^32"),
                )
            })?;
        }
        faces.push(f);
    }
    Ok(faces)
}

/// An `(x, y, z)` origin or `None`.
pub(crate) fn origin_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<[f64; 3]>> {
    obj.map(|o| crate::convert::point3(o, "origin").map(|p| [p.x, p.y, p.z]))
        .transpose()
}

/// An `(nx, ny, nz)` shape or `None`.
pub(crate) fn shape_from(
    py: Python<'_>,
    obj: Option<(Int, Int, Int)>,
) -> PyResult<Option<[u32; 3]>> {
    obj.map(|(a, b, c)| -> PyResult<[u32; 3]> {
        Ok([
            crate::convert::whole(py, "shape[0]", a)?,
            crate::convert::whole(py, "shape[1]", b)?,
            crate::convert::whole(py, "shape[2]", c)?,
        ])
    })
    .transpose()
}

/// Local `(east, north)` metres of WGS84 `(lon, lat)` degrees under the transverse Mercator
/// centred on `origin_lonlat`, as footprints are projected. Private: for tests against pyproj.
#[pyfunction]
#[pyo3(name = "_project_lonlat")]
pub fn project_lonlat(lon: f64, lat: f64, origin_lonlat: (f64, f64)) -> PyResult<(f64, f64)> {
    let tm = TransverseMercator::new(origin_lonlat.0, origin_lonlat.1).map_err(GridError::from);
    let [x, y] = tm
        .and_then(|tm| tm.project(lon, lat).map_err(GridError::from))
        .map_err(|e| PyErr::from(crate::errors::PyDastarError::from(e)))?;
    Ok((x, y))
}

/// `VoxelGrid.from_mesh`'s work, with the GIL released.
pub(crate) fn from_mesh(
    py: Python<'_>,
    vertices: Vec<[f64; 3]>,
    faces: Vec<[u32; 3]>,
    resolution: f64,
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
    fill: MeshFill,
) -> PyResult<VoxelGrid> {
    detach(py, move || {
        dastar::grid::formats::mesh::voxelize_mesh(
            &vertices, &faces, resolution, origin, shape, fill,
        )
    })
}
