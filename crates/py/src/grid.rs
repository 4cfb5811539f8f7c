//! `VoxelGrid` and `Scene`: occupancy grids and box scenes, numpy arrays in and out.

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use dastar::grid::formats::octomap::save_octomap;
use dastar::grid::{
    Aabb, CityConfig, GridError, MapOptions, OutsideCells, Scene, UrbanSceneConfig, VoxelGrid,
    load_map_with_report, read_3dmap,
};
use dastar::nalgebra::Point3;
use dastar::sensing::ScanIndex;
use numpy::ndarray::{ArrayView1, ArrayView3, s};
use numpy::{PyArray2, PyArray3, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray};
use numpy::{PyUntypedArrayMethods, dtype};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::convert::{
    Int, Xyz, box6, cell3, float_rows, grid_array, point3, rows_array, tuple3, whole,
};
use crate::errors::invalid_input;
use crate::mover::{
    MoverKeywords, PyMover, boxes_at, default_altitude_m, default_size_m, default_speed_mps,
    mover_from_python, movers_list,
};
use crate::{detach, maps};

/// A 3D occupancy grid, one bit per cell (set = occupied). Copies share their bits; compare
/// grids with `==`.
#[pyclass(name = "VoxelGrid", module = "dastar_rs", frozen, eq)]
#[derive(Clone, Debug)]
pub struct PyVoxelGrid {
    /// The grid; clones share its bits.
    pub inner: VoxelGrid,
    /// The index sensors cast rays through, built by the first scan of this grid (or of a copy:
    /// copies share it, as they share the bits, which never change).
    pub scan_index: Arc<OnceLock<ScanIndex>>,
}

impl From<VoxelGrid> for PyVoxelGrid {
    fn from(inner: VoxelGrid) -> Self {
        Self {
            inner,
            scan_index: Arc::default(),
        }
    }
}

/// Grids are equal by their cells; the scan index is a cache.
impl PartialEq for PyVoxelGrid {
    fn eq(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

/// The dimensions and a `uint8` view, sharing the memory, of a `(nx, ny, nz)` numpy bool array
/// of any memory order or strides.
fn occupancy_from_numpy<'py>(
    obj: &Bound<'py, PyAny>,
) -> PyResult<([u32; 3], Bound<'py, PyArray3<u8>>)> {
    let py = obj.py();
    let array = obj.cast::<PyUntypedArray>().map_err(|_| {
        let type_name = obj
            .get_type()
            .name()
            .map_or_else(|_| "?".to_owned(), |n| n.to_string());
        PyTypeError::new_err(format!(
            "occupancy must be a numpy array of dtype bool, got {type_name}"
        ))
    })?;
    let descr = array.dtype();
    if !descr.is_equiv_to(&dtype::<bool>(py)) {
        return Err(PyTypeError::new_err(format!(
            "occupancy must have dtype bool, got {descr}"
        )));
    }
    let shape = array.shape();
    if shape.len() != 3 {
        return Err(invalid_input(
            py,
            format!("occupancy must be a 3-D array of shape (nx, ny, nz), got shape {shape:?}"),
        ));
    }
    let mut dims = [0u32; 3];
    for (d, &s) in dims.iter_mut().zip(shape) {
        *d = u32::try_from(s).map_err(|_| {
            invalid_input(
                py,
                format!(
                    "occupancy shape {shape:?} is too large: at most {} cells per axis",
                    u32::MAX
                ),
            )
        })?;
    }
    // The bytes as `u8`, not `bool`: a byte other than 0 or 1 (from `.view(bool)` on other data)
    // then reads as occupied instead of being an invalid Rust `bool`. Same item size, so numpy
    // makes this view for any strides without copying.
    let bytes = array
        .call_method1("view", (dtype::<u8>(py),))?
        .cast_into::<PyArray3<u8>>()?;
    Ok((dims, bytes))
}

/// Marks occupied in `grid` (all free, of the same dims) the nonzero cells of `cells`, an
/// `(nx, ny, nz)` array of any memory layout, without an intermediate copy: bits are packed 64
/// at a time along `i` (the grid's fastest axis) and the memory is read in close to address
/// order, so a C-ordered array costs about what a Fortran-ordered one does.
fn pack_occupancy(grid: &mut VoxelGrid, cells: &ArrayView3<'_, u8>) {
    if let Some(flat) = cells.t().to_slice() {
        // Fortran-contiguous: the memory is the grid's flat order.
        for (n, bytes) in flat.chunks(64).enumerate() {
            grid.or_bits_at(64 * n, pack_bytes(bytes));
        }
        return;
    }
    let strides = cells.strides();
    let [si, sj, sk] = [0, 1, 2].map(|axis| strides[axis].unsigned_abs());
    if si <= sj.min(sk) {
        pack_lanes(grid, cells, sk >= sj);
    } else {
        pack_blocks(grid, cells, sk <= sj);
    }
}

/// [`pack_occupancy`] for an array whose `i` axis is the fastest in memory (Fortran order): each
/// `(j, k)` lane along `i` is `nx` consecutive flat indices. `k_outer` walks the lanes with `j`
/// inner, the faster of the two in memory.
fn pack_lanes(grid: &mut VoxelGrid, cells: &ArrayView3<'_, u8>, k_outer: bool) {
    let &[nx, ny, nz] = cells.shape() else {
        return;
    };
    let pack_lane = |grid: &mut VoxelGrid, j: usize, k: usize| {
        let base = nx * (j + ny * k);
        let lane = cells.slice(s![.., j, k]);
        for start in (0..nx).step_by(64) {
            let word = pack_bits(&lane.slice(s![start..(start + 64).min(nx)]));
            grid.or_bits_at(base + start, word);
        }
    };
    if k_outer {
        for k in 0..nz {
            for j in 0..ny {
                pack_lane(grid, j, k);
            }
        }
    } else {
        for j in 0..ny {
            for k in 0..nz {
                pack_lane(grid, j, k);
            }
        }
    }
}

/// [`pack_occupancy`] for an array whose `i` axis is not the fastest in memory (C order): for 64
/// values of `i` at a time, the rows along the fastest of `j` and `k` are read in address order
/// and their bits gathered into one word per cell of the row, each word 64 consecutive flat
/// indices.
fn pack_blocks(grid: &mut VoxelGrid, cells: &ArrayView3<'_, u8>, k_inner: bool) {
    let &[nx, ny, nz] = cells.shape() else {
        return;
    };
    let (outer_len, inner_len) = if k_inner { (ny, nz) } else { (nz, ny) };
    let mut words = vec![0u64; inner_len];
    for i0 in (0..nx).step_by(64) {
        for outer in 0..outer_len {
            words.fill(0);
            for i in i0..(i0 + 64).min(nx) {
                let row = if k_inner {
                    cells.slice(s![i, outer, ..])
                } else {
                    cells.slice(s![i, .., outer])
                };
                // The same loop either way; over a slice (the usual C-ordered row) it compiles to
                // a much faster one than over ndarray's strided iterator.
                match row.as_slice() {
                    Some(bytes) => or_row(&mut words, bytes, i - i0),
                    None => or_row(&mut words, row.iter(), i - i0),
                }
            }
            for (inner, &word) in words.iter().enumerate() {
                let (j, k) = if k_inner {
                    (outer, inner)
                } else {
                    (inner, outer)
                };
                grid.or_bits_at(i0 + nx * (j + ny * k), word);
            }
        }
    }
}

/// Sets bit `shift` of `words[n]` where byte `n` of `row` is nonzero.
fn or_row<'a>(words: &mut [u64], row: impl IntoIterator<Item = &'a u8>, shift: usize) {
    for (word, &byte) in words.iter_mut().zip(row) {
        *word |= u64::from(byte != 0) << shift;
    }
}

/// Up to 64 cells as bits, bit `b` = `values[b]` nonzero.
fn pack_bits(values: &ArrayView1<'_, u8>) -> u64 {
    match values.as_slice() {
        Some(bytes) => pack_bytes(bytes),
        None => values
            .iter()
            .enumerate()
            .fold(0, |word, (b, &byte)| word | (u64::from(byte != 0) << b)),
    }
}

/// Up to 64 bytes as bits, bit `b` = `bytes[b]` nonzero, eight bytes at a time.
fn pack_bytes(bytes: &[u8]) -> u64 {
    let mut word = 0;
    for (n, group) in bytes.chunks(8).enumerate() {
        let mut raw = [0u8; 8];
        raw[..group.len()].copy_from_slice(group);
        let mut x = u64::from_le_bytes(raw);
        // Bit 0 of each byte becomes the OR of its 8 bits: shifts of 4 + 2 + 1 < 8 never carry
        // a neighbouring byte's bits down to bit 0.
        x |= x >> 4;
        x |= x >> 2;
        x |= x >> 1;
        // The multiply moves bit 0 of byte `b` to bit `56 + b`, with no two partial products on
        // the same bit (so no carries).
        let bits = ((x & 0x0101_0101_0101_0101).wrapping_mul(0x0102_0408_1020_4080)) >> 56;
        word |= bits << (8 * n);
    }
    word
}

/// `OutsideCells` from its Python name.
fn outside_cells(py: Python<'_>, name: &str) -> PyResult<OutsideCells> {
    match name {
        "free" => Ok(OutsideCells::Free),
        "occupied" => Ok(OutsideCells::Occupied),
        other => Err(invalid_input(
            py,
            format!("outside must be 'free' or 'occupied', got '{other}'"),
        )),
    }
}

#[pymethods]
impl PyVoxelGrid {
    /// A grid from a numpy bool array of shape `(nx, ny, nz)`, `True` = occupied.
    #[new]
    #[pyo3(
        signature = (occupancy, *, resolution = 1.0, origin = Xyz::new([0.0; 3])),
        text_signature = "(occupancy, *, resolution=1.0, origin=(0.0, 0.0, 0.0))"
    )]
    fn new(
        py: Python<'_>,
        occupancy: &Bound<'_, PyAny>,
        resolution: f64,
        origin: Xyz,
    ) -> PyResult<Self> {
        let (dims, bytes) = occupancy_from_numpy(occupancy)?;
        let readonly = bytes.try_readonly()?;
        let cells = readonly.as_array();
        // Packed straight from numpy's memory with the GIL released (the readonly borrow keeps
        // other Rust code from writing it; a Python thread writing it meanwhile races, as with
        // any numpy routine that releases the GIL). The grid checks the dims, resolution and
        // origin before allocating anything.
        detach(py, move || {
            let mut grid = VoxelGrid::new(dims, resolution, origin.0)?;
            pack_occupancy(&mut grid, &cells);
            Ok::<_, GridError>(grid)
        })
        .map(Self::from)
    }

    /// Loads a MovingAI `.3dmap` file (1 m cells, origin at 0).
    #[staticmethod]
    fn load_3dmap(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        detach(py, move || read_3dmap(&path)).map(Self::from)
    }

    /// Loads a map file of any format `dastar_grid::load_map` reads (OctoMap `.bt`, PLY / PCD /
    /// LAS point clouds, meshes, GeoJSON footprints, `.3dmap`, box scenes), with the GIL
    /// released. Without `resolution`, formats without a cell size of their own get one from
    /// the data. With `return_report=True` returns `(grid, report)`, the report a dict (point
    /// counts for point clouds, features for footprints, and the `cell_size` chosen for every
    /// format without one of its own), or `None` for `.bt` and `.3dmap`.
    #[staticmethod]
    #[pyo3(signature = (
        path, *, resolution = None, origin = None, shape = None, unknown = "occupied",
        min_points = Int::Fits(1), fill = "auto", origin_lonlat = None, height_key = "height".to_owned(),
        default_height_m = None, levels_height_m = 3.0, strict = false, up_axis = "auto",
        ground = None, unobserved = "free", headroom_m = None, units = "auto",
        return_report = false
    ), text_signature = "(path, *, resolution=None, origin=None, shape=None, unknown='occupied', \
        min_points=1, fill='auto', origin_lonlat=None, height_key='height', default_height_m=None, \
        levels_height_m=3.0, strict=False, up_axis='auto', ground=None, unobserved='free', \
        headroom_m=None, units='auto', return_report=False)")]
    #[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
    fn load(
        py: Python<'_>,
        path: PathBuf,
        resolution: Option<f64>,
        origin: Option<Xyz>,
        shape: Option<(Int, Int, Int)>,
        unknown: &str,
        min_points: Int,
        fill: &str,
        origin_lonlat: Option<(f64, f64)>,
        height_key: String,
        default_height_m: Option<f64>,
        levels_height_m: f64,
        strict: bool,
        up_axis: &str,
        ground: Option<&Bound<'_, PyAny>>,
        unobserved: &str,
        headroom_m: Option<f64>,
        units: &str,
        return_report: bool,
    ) -> PyResult<Py<PyAny>> {
        let options = MapOptions {
            resolution,
            origin: origin.map(|o| o.0),
            shape: maps::shape3(py, shape)?,
            unknown: maps::unknown_space(py, unknown)?,
            min_points: maps::min_points(py, min_points)?,
            fill: maps::mesh_fill(py, fill)?,
            origin_lonlat,
            height_key,
            default_height_m,
            levels_height_m,
            strict,
            up_axis: maps::up_axis(py, up_axis)?,
            ground: maps::ground(py, ground)?,
            unobserved: maps::unobserved(py, unobserved)?,
            headroom_m,
            units: maps::units(py, units)?,
        };
        let loaded = detach(py, move || load_map_with_report(&path, &options))?;
        maps::warn_loaded(py, &loaded)?;
        let report = if return_report {
            Some(maps::loaded_report(py, &loaded)?)
        } else {
            None
        };
        let grid = Py::new(py, Self::from(loaded.grid))?.into_any();
        match report {
            Some(report) => Ok((grid, report).into_pyobject(py)?.into_any().unbind()),
            None => Ok(grid),
        }
    }

    /// A grid from an `(N, 3)` float64 or float32 array of points: each point falls in cell
    /// `floor((p - origin) / resolution)`, and a cell holding at least `min_points` points is
    /// occupied. Bounds are `origin` and `shape`, or the points' own. The array is read in place
    /// with the GIL released.
    #[staticmethod]
    #[pyo3(
        signature = (points, resolution, *, origin = None, shape = None, min_points = Int::Fits(1),
                     return_report = false),
        text_signature = "(points, resolution, *, origin=None, shape=None, min_points=1, \
                          return_report=False)"
    )]
    fn from_points(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        resolution: f64,
        origin: Option<Xyz>,
        shape: Option<(Int, Int, Int)>,
        min_points: Int,
        return_report: bool,
    ) -> PyResult<Py<PyAny>> {
        let options = maps::point_options(
            origin.map(|o| o.0),
            maps::shape3(py, shape)?,
            maps::min_points(py, min_points)?,
        );
        let (grid, report) = maps::grid_from_array(py, points, resolution, &options)?;
        let grid = Py::new(py, Self::from(grid))?.into_any();
        if !return_report {
            return Ok(grid);
        }
        let report = maps::report_dict(py, &report)?.into_any().unbind();
        Ok((grid, report).into_pyobject(py)?.into_any().unbind())
    }

    /// Writes the grid as an OctoMap `.bt` file (cells free or occupied, outside unknown),
    /// readable by the OctoMap library, with the GIL released.
    fn save_octomap(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        detach(py, move || save_octomap(&self.inner, &path))
    }

    /// A grid from a triangle mesh: `vertices` an `(N, 3)` array of metres, `faces` an `(M, 3)`
    /// array of vertex indices. Every cell a triangle touches is occupied; `fill="solid"` adds
    /// the cells whose centre is inside, `"auto"` does so when the mesh is closed.
    #[staticmethod]
    #[pyo3(
        signature = (vertices, faces, resolution, *, origin = None, shape = None, fill = "auto"),
        text_signature = "(vertices, faces, resolution, *, origin=None, shape=None, fill='auto')"
    )]
    fn from_mesh(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        resolution: f64,
        origin: Option<&Bound<'_, PyAny>>,
        shape: Option<(Int, Int, Int)>,
        fill: &str,
    ) -> PyResult<Self> {
        let fill = maps::mesh_fill(py, fill)?;
        let vertices = float_rows::<3>(vertices, "vertices", "(N, 3) (x, y, z)")?;
        let faces = crate::geo::faces_from(faces)?;
        let origin = crate::geo::origin_from(origin)?;
        let shape = crate::geo::shape_from(py, shape)?;
        crate::geo::from_mesh(py, vertices, faces, resolution, origin, shape, fill).map(Self::from)
    }

    /// `(nx, ny, nz)`.
    #[getter]
    fn shape(&self) -> (u32, u32, u32) {
        let [nx, ny, nz] = self.inner.dims();
        (nx, ny, nz)
    }

    /// Edge length of one cell, metres.
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.resolution_m()
    }

    /// World position of the min corner, metres.
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        tuple3(self.inner.origin())
    }

    /// Number of occupied cells.
    #[getter]
    fn occupied_count(&self) -> usize {
        self.inner.occupied_count()
    }

    /// A new `(nx, ny, nz)` bool array of the occupancy.
    #[getter]
    fn occupancy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<bool>>> {
        let bools = detach(py, || {
            Ok::<_, std::convert::Infallible>(self.inner.to_bools())
        })?;
        grid_array(py, self.inner.dims(), bools)
    }

    /// A copy with the ground of `dem` occupied and the height rules above it blocked, the grid
    /// being in local metres of `frame`: `add_terrain`'s grid without its report.
    #[pyo3(signature = (dem, frame, *, max_agl=None, min_agl=None, exempt=None, exempt_radius=20.0))]
    #[expect(clippy::too_many_arguments, reason = "keyword-only rule settings")]
    fn with_terrain<'py>(
        &self,
        py: Python<'py>,
        dem: &crate::geoframe::PyDem,
        frame: &crate::geoframe::PyGeoFrame,
        max_agl: Option<f64>,
        min_agl: Option<f64>,
        exempt: Option<&Bound<'py, PyAny>>,
        exempt_radius: f64,
    ) -> PyResult<Self> {
        crate::geoframe::add_terrain(
            py,
            self,
            dem,
            frame,
            max_agl,
            min_agl,
            exempt,
            exempt_radius,
        )
        .map(|(grid, _)| grid)
    }

    /// The grid grown by a safety zone of `radius_m` metres.
    fn inflate(&self, py: Python<'_>, radius_m: f64) -> PyResult<Self> {
        detach(py, || self.inner.inflate(radius_m)).map(Self::from)
    }

    /// The local obstacle density `d_obs` of every cell.
    #[pyo3(signature = (*, outside = "free"))]
    fn density<'py>(&self, py: Python<'py>, outside: &str) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let outside = outside_cells(py, outside)?;
        let values = detach(py, || {
            Ok::<_, std::convert::Infallible>(self.inner.density_map(outside).to_f32())
        })?;
        grid_array(py, self.inner.dims(), values)
    }

    /// Distance from every cell centre to the nearest occupied cell, metres.
    fn distance_field<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let values = detach(py, || {
            Ok::<_, std::convert::Infallible>(self.inner.distance_field().into_values())
        })?;
        grid_array(py, self.inner.dims(), values)
    }

    /// The cell `(i, j, k)` containing world point `point`.
    fn world_to_cell(&self, point: &Bound<'_, PyAny>) -> PyResult<(u32, u32, u32)> {
        let cell = self
            .inner
            .world_to_cell(point3(point, "point")?)
            .map_err(to_py)?;
        Ok((cell.i, cell.j, cell.k))
    }

    /// World position of the centre of `cell`, metres.
    fn cell_center(&self, cell: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
        let cell = cell3(cell, "cell", self.inner.dims())?;
        self.inner.cell_center(cell).map(tuple3).map_err(to_py)
    }

    fn __repr__(&self) -> String {
        let [nx, ny, nz] = self.inner.dims();
        let o = self.inner.origin();
        format!(
            "VoxelGrid(shape=({nx}, {ny}, {nz}), resolution={:?}, origin=({:?}, {:?}, {:?}), \
             occupied_count={})",
            self.inner.resolution_m(),
            o.x,
            o.y,
            o.z,
            self.inner.occupied_count()
        )
    }
}

/// A grid error as a Python exception.
fn to_py(e: dastar::grid::GridError) -> PyErr {
    crate::errors::PyDastarError::from(e).into()
}

/// A map: its bounds, axis-aligned box obstacles and moving boxes (world frame, metres).
/// Compare scenes with `==`. Not frozen: `add_mover` adds to it in place.
#[pyclass(name = "Scene", module = "dastar_rs", eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct PyScene {
    /// The scene.
    pub inner: Scene,
}

/// The box `[min, max]` from `(min_x, min_y, min_z, max_x, max_y, max_z)`, not yet checked.
pub(crate) fn aabb([x0, y0, z0, x1, y1, z1]: [f64; 6]) -> Aabb {
    Aabb {
        min: Point3::new(x0, y0, z0),
        max: Point3::new(x1, y1, z1),
    }
}

/// The boxes of an `(n, 6)` array-like of real numbers; an empty sequence is no boxes.
pub(crate) fn boxes_from_python(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 6]>> {
    float_rows::<6>(
        obj,
        "boxes",
        "(n, 6) (min_x, min_y, min_z, max_x, max_y, max_z)",
    )
}

#[pymethods]
impl PyScene {
    /// A scene from its bounds `(min_x, min_y, min_z, max_x, max_y, max_z)` and an `(n, 6)`
    /// array of boxes.
    #[new]
    fn new(bounds: &Bound<'_, PyAny>, boxes: &Bound<'_, PyAny>) -> PyResult<Self> {
        // Unchecked boxes: `Scene::new` checks them and names the bad one ("obstacle 3").
        let bounds = aabb(box6(bounds, "bounds")?);
        let obstacles = boxes_from_python(boxes)?.into_iter().map(aabb).collect();
        let inner = Scene::new(bounds, obstacles).map_err(to_py)?;
        Ok(Self { inner })
    }

    /// The paper's seeded random urban scene; defaults are `UrbanSceneConfig::default()`.
    #[staticmethod]
    #[pyo3(
        signature = (
            *,
            size_m = Xyz::new(UrbanSceneConfig::default().size_m),
            obstacles = Int::Fits(UrbanSceneConfig::default().obstacles as i128),
            seed = Int::Fits(0),
            start = Xyz(UrbanSceneConfig::default().start),
            goal = Xyz(UrbanSceneConfig::default().goal),
            min_footprint_m = UrbanSceneConfig::default().min_footprint_m,
            max_footprint_m = UrbanSceneConfig::default().max_footprint_m,
            min_height_m = UrbanSceneConfig::default().min_height_m,
            max_height_m = UrbanSceneConfig::default().max_height_m,
            keep_clear_m = UrbanSceneConfig::default().keep_clear_m,
            uav_radius_m = UrbanSceneConfig::default().uav_radius_m,
            resolution_m = UrbanSceneConfig::default().resolution_m,
            max_attempts = Int::Fits(UrbanSceneConfig::default().max_attempts as i128),
            movers = Int::Fits(0),
            mover_speed_mps = default_speed_mps(),
            mover_seed = Int::Fits(0),
            mover_altitude_m = default_altitude_m(),
            mover_size_m = default_size_m(),
        ),
        text_signature = "(*, size_m=(60.0, 50.0, 20.0), obstacles=10, seed=0, \
            start=(2.5, 2.5, 1.5), goal=(57.5, 47.5, 1.5), min_footprint_m=5.0, \
            max_footprint_m=15.0, min_height_m=12.0, max_height_m=20.0, keep_clear_m=1.5, \
            uav_radius_m=0.5, resolution_m=1.0, max_attempts=1000, movers=0, \
            mover_speed_mps=(0.2, 1.0), mover_seed=0, mover_altitude_m=(3.0, 15.0), \
            mover_size_m=(2.0, 2.0, 2.0))"
    )]
    #[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
    fn random_urban(
        py: Python<'_>,
        size_m: Xyz,
        obstacles: Int,
        seed: Int,
        start: Xyz,
        goal: Xyz,
        min_footprint_m: f64,
        max_footprint_m: f64,
        min_height_m: f64,
        max_height_m: f64,
        keep_clear_m: f64,
        uav_radius_m: f64,
        resolution_m: f64,
        max_attempts: Int,
        movers: Int,
        mover_speed_mps: (f64, f64),
        mover_seed: Int,
        mover_altitude_m: (f64, f64),
        mover_size_m: (f64, f64, f64),
    ) -> PyResult<Self> {
        let config = UrbanSceneConfig {
            size_m: size_m.0.coords.into(),
            obstacles: whole(py, "obstacles", obstacles)?,
            min_footprint_m,
            max_footprint_m,
            min_height_m,
            max_height_m,
            start: start.0,
            goal: goal.0,
            keep_clear_m,
            uav_radius_m,
            resolution_m,
            max_attempts: whole(py, "max_attempts", max_attempts)?,
        };
        let seed: u64 = whole(py, "seed", seed)?;
        let scene = detach(py, || Scene::random_urban(&config, seed))?;
        let movers = MoverKeywords {
            count: movers,
            speed_mps: mover_speed_mps,
            altitude_m: mover_altitude_m,
            size_m: mover_size_m,
            seed: mover_seed,
        };
        Ok(Self {
            inner: movers.add_to(py, scene)?,
        })
    }

    /// A seeded procedural city: blocks and streets, log-normal building heights; defaults are
    /// `CityConfig::default()` (1 km × 1 km × 150 m).
    #[staticmethod]
    #[pyo3(
        signature = (
            *,
            size_m = Xyz::new(CityConfig::default().size_m),
            seed = Int::Fits(0),
            block_m = CityConfig::default().block_m,
            street_m = CityConfig::default().street_m,
            median_height_m = CityConfig::default().median_height_m,
            height_sigma = CityConfig::default().height_sigma,
            min_height_m = CityConfig::default().min_height_m,
            max_height_m = CityConfig::default().max_height_m,
            empty_lot_share = CityConfig::default().empty_lot_share,
            max_setback_m = CityConfig::default().max_setback_m,
            movers = Int::Fits(0),
            mover_speed_mps = default_speed_mps(),
            mover_seed = Int::Fits(0),
            mover_altitude_m = default_altitude_m(),
            mover_size_m = default_size_m(),
        ),
        text_signature = "(*, size_m=(1000.0, 1000.0, 150.0), seed=0, block_m=80.0, \
            street_m=20.0, median_height_m=20.0, height_sigma=0.6, min_height_m=3.0, \
            max_height_m=120.0, empty_lot_share=0.1, max_setback_m=4.0, movers=0, \
            mover_speed_mps=(0.2, 1.0), mover_seed=0, mover_altitude_m=(3.0, 15.0), \
            mover_size_m=(2.0, 2.0, 2.0))"
    )]
    #[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
    fn city(
        py: Python<'_>,
        size_m: Xyz,
        seed: Int,
        block_m: f64,
        street_m: f64,
        median_height_m: f64,
        height_sigma: f64,
        min_height_m: f64,
        max_height_m: f64,
        empty_lot_share: f64,
        max_setback_m: f64,
        movers: Int,
        mover_speed_mps: (f64, f64),
        mover_seed: Int,
        mover_altitude_m: (f64, f64),
        mover_size_m: (f64, f64, f64),
    ) -> PyResult<Self> {
        let config = CityConfig {
            size_m: size_m.0.coords.into(),
            block_m,
            street_m,
            median_height_m,
            height_sigma,
            min_height_m,
            max_height_m,
            empty_lot_share,
            max_setback_m,
        };
        let seed: u64 = whole(py, "seed", seed)?;
        let scene = detach(py, || Scene::city(&config, seed))?;
        let movers = MoverKeywords {
            count: movers,
            speed_mps: mover_speed_mps,
            altitude_m: mover_altitude_m,
            size_m: mover_size_m,
            seed: mover_seed,
        };
        Ok(Self {
            inner: movers.add_to(py, scene)?,
        })
    }

    /// `(min_x, min_y, min_z, max_x, max_y, max_z)` of the map, metres.
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64, f64, f64) {
        let [a, b, c, d, e, f] = self.inner.bounds().to_array();
        (a, b, c, d, e, f)
    }

    /// The `(n, 6)` float64 array of box corners `(min_x, min_y, min_z, max_x, max_y, max_z)`.
    #[getter]
    fn boxes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 6]> = self.inner.obstacles().iter().map(Aabb::to_array).collect();
        rows_array(py, &rows)
    }

    /// Rasterises the scene onto a grid of `resolution`-metre cells, conservatively.
    #[pyo3(signature = (resolution = 1.0))]
    fn voxelize(&self, py: Python<'_>, resolution: f64) -> PyResult<PyVoxelGrid> {
        detach(py, || self.inner.voxelize(resolution)).map(PyVoxelGrid::from)
    }

    /// Adds a moving box of `size_m` `(x, y, z)` whose centre follows `path`, a `(K, 4)` array
    /// of `t, x, y, z` rows; `loop=True` repeats it. Not voxelised.
    #[pyo3(signature = (size_m, path, r#loop = false))]
    fn add_mover(
        &mut self,
        size_m: &Bound<'_, PyAny>,
        path: &Bound<'_, PyAny>,
        r#loop: bool,
    ) -> PyResult<()> {
        let mover = mover_from_python(size_m, path, r#loop)?;
        self.inner.add_mover(mover);
        Ok(())
    }

    /// The movers, in the order they were added.
    #[getter]
    fn movers(&self) -> Vec<PyMover> {
        movers_list(self.inner.movers())
    }

    /// The `(M, 6)` float64 array of every mover's box at time `t_s`.
    fn movers_at<'py>(&self, py: Python<'py>, t_s: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        boxes_at(py, self.inner.movers(), t_s)
    }

    fn __len__(&self) -> usize {
        self.inner.obstacles().len()
    }

    fn __repr__(&self) -> String {
        let [a, b, c, d, e, f] = self.inner.bounds().to_array();
        let movers = match self.inner.movers().len() {
            0 => String::new(),
            n => format!(", movers={n}"),
        };
        format!(
            "Scene(bounds=({a:?}, {b:?}, {c:?}, {d:?}, {e:?}, {f:?}), boxes={}{movers})",
            self.inner.obstacles().len()
        )
    }
}
