//! Meshes and building footprints: argument conversion for `VoxelGrid.from_mesh`, and the
//! private file readers `_read_mesh` / `_read_footprints` / `_project_lonlat` that the tests use
//! until `VoxelGrid.load` takes these formats.

use std::path::PathBuf;

use dastar::grid::formats::footprints::{TransverseMercator, read_footprints};
use dastar::grid::formats::mesh::read_mesh;
use dastar::grid::formats::{MapOptions, MeshFill};
use dastar::grid::{GridError, VoxelGrid};
use numpy::{PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray};
use numpy::{PyUntypedArrayMethods, dtype};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::convert::Int;
use crate::detach;
use crate::errors::invalid_input;
use crate::grid::PyVoxelGrid;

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

/// Reads a mesh file (`.obj`, `.stl`, `.gltf`, `.glb`, `.ply` with faces) into a grid. Private:
/// `VoxelGrid.load` takes these files.
#[pyfunction]
// `Into` takes `MapOptions`' own field types (arrays or points) as they are.
#[allow(clippy::useless_conversion)]
#[pyo3(name = "_read_mesh", signature = (path, resolution, *, origin = None, shape = None, fill = "auto"))]
pub fn read_mesh_py(
    py: Python<'_>,
    path: PathBuf,
    resolution: f64,
    origin: Option<&Bound<'_, PyAny>>,
    shape: Option<(Int, Int, Int)>,
    fill: &str,
) -> PyResult<PyVoxelGrid> {
    let opts = MapOptions {
        resolution: Some(resolution),
        origin: origin_from(origin)?.map(Into::into),
        shape: shape_from(py, shape)?.map(Into::into),
        fill: crate::maps::mesh_fill(py, fill)?,
        ..MapOptions::default()
    };
    detach(py, move || read_mesh(&path, &opts)).map(PyVoxelGrid::from)
}

/// Reads a `GeoJSON` file of building footprints into a grid. Private: `VoxelGrid.load` takes
/// these files.
#[pyfunction]
#[pyo3(
    name = "_read_footprints",
    signature = (path, resolution, *, origin = None, shape = None, origin_lonlat = None,
                 height_key = "height".to_owned(), default_height_m = None)
)]
#[allow(clippy::too_many_arguments)] // Python keyword arguments
#[allow(clippy::useless_conversion)] // as in `read_mesh_py`
pub fn read_footprints_py(
    py: Python<'_>,
    path: PathBuf,
    resolution: f64,
    origin: Option<&Bound<'_, PyAny>>,
    shape: Option<(Int, Int, Int)>,
    origin_lonlat: Option<(f64, f64)>,
    height_key: String,
    default_height_m: Option<f64>,
) -> PyResult<PyVoxelGrid> {
    let opts = MapOptions {
        resolution: Some(resolution),
        origin: origin_from(origin)?.map(Into::into),
        shape: shape_from(py, shape)?.map(Into::into),
        origin_lonlat,
        height_key,
        default_height_m,
        ..MapOptions::default()
    };
    detach(py, move || read_footprints(&path, &opts)).map(PyVoxelGrid::from)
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
