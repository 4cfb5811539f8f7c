//! Geographic frames, DEMs and terrain: `GeoFrame`, `Dem` and `add_terrain`.

use std::path::PathBuf;

use dastar::grid::GridError;
use dastar::grid::geo::{self, AltitudeRules, DemOptions, GeoFrame};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{float_rows, points_array, points_from, shaped_array};
use crate::detach;
use crate::grid::PyVoxelGrid;

/// A geographic frame: WGS84 longitude, latitude and altitude of the local origin. Local `x` is
/// east and `y` north in metres of the transverse Mercator centred on the origin (PROJ's
/// `+proj=tmerc +lat_0 +lon_0 +k=1 +ellps=WGS84`); local `z` is the altitude minus the origin's.
#[pyclass(name = "GeoFrame", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyGeoFrame {
    /// The frame.
    pub inner: GeoFrame,
}

impl PyGeoFrame {
    /// The frame at altitude 0 over a map whose geographic origin is `lonlat`, if it has one.
    ///
    /// # Errors
    /// A `dastar_rs` error for an origin out of range.
    pub fn of_lonlat(lonlat: Option<(f64, f64)>) -> PyResult<Option<Self>> {
        lonlat
            .map(|(lon, lat)| Self::new(lon, lat, 0.0))
            .transpose()
    }
}

#[pymethods]
impl PyGeoFrame {
    #[new]
    #[pyo3(signature = (lon, lat, alt=0.0))]
    fn new(lon: f64, lat: f64, alt: f64) -> PyResult<Self> {
        GeoFrame::new(lon, lat, alt)
            .map(|inner| Self { inner })
            .map_err(|e| PyErr::from(crate::errors::PyDastarError::from(GridError::from(e))))
    }

    /// The origin's longitude, degrees.
    #[getter]
    fn lon(&self) -> f64 {
        self.inner.lon_deg()
    }

    /// The origin's latitude, degrees.
    #[getter]
    fn lat(&self) -> f64 {
        self.inner.lat_deg()
    }

    /// The origin's altitude, metres.
    #[getter]
    fn alt(&self) -> f64 {
        self.inner.alt_m()
    }

    /// The same longitude and latitude at another altitude `alt`, metres.
    fn with_alt(&self, alt: f64) -> PyResult<Self> {
        Self::new(self.inner.lon_deg(), self.inner.lat_deg(), alt)
    }

    /// Local points `(N, 3)` of `(N, 3)` rows `(lon, lat, alt)`.
    fn to_local<'py>(
        &self,
        py: Python<'py>,
        lonlatalt: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let rows = float_rows::<3>(lonlatalt, "lonlatalt", "(N, 3) (lon, lat, alt)")?;
        let frame = self.inner;
        let points = detach(py, move || {
            frame.to_local_many(&rows).map_err(GridError::from)
        })?;
        points_array(py, &points)
    }

    /// `(N, 3)` rows `(lon, lat, alt)` of `(N, 3)` local points.
    fn to_geodetic<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let points = points_from(points, "points")?;
        let frame = self.inner;
        let rows = detach(py, move || {
            frame.to_geodetic_many(&points).map_err(GridError::from)
        })?;
        let n = rows.len();
        shaped_array(py, &[n, 3], rows.into_iter().flatten().collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "GeoFrame(lon={}, lat={}, alt={})",
            self.inner.lon_deg(),
            self.inner.lat_deg(),
            self.inner.alt_m()
        )
    }
}

/// A digital elevation model read from a single-band GeoTIFF (WGS84 or a UTM zone) or an SRTM
/// `.hgt` tile. Heights are bilinear between pixel centres and exact at them.
#[pyclass(name = "Dem", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyDem {
    /// The DEM.
    pub inner: geo::Dem,
}

#[pymethods]
impl PyDem {
    /// Reads a DEM file; voids raise where a height needs them unless `void_fill` is given.
    #[staticmethod]
    #[pyo3(signature = (path, *, void_fill=None))]
    fn load(py: Python<'_>, path: PathBuf, void_fill: Option<f64>) -> PyResult<Self> {
        let options = DemOptions {
            void_fill_m: void_fill,
        };
        let inner = detach(py, move || {
            geo::Dem::read(&path, &options).map_err(GridError::from)
        })?;
        Ok(Self { inner })
    }

    /// Columns.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.width()
    }

    /// Rows.
    #[getter]
    fn height(&self) -> u32 {
        self.inner.height()
    }

    /// The EPSG code of the horizontal coordinates: 4326, 326zz or 327zz.
    #[getter]
    fn epsg(&self) -> u32 {
        self.inner.crs().epsg()
    }

    /// Terrain heights (metres) at `(N, 2)` rows `(lon, lat)`.
    fn heights_at<'py>(
        &self,
        py: Python<'py>,
        lonlat: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let rows = float_rows::<2>(lonlat, "lonlat", "(N, 2) (lon, lat)")?;
        let dem = self.inner.clone();
        let heights = detach(py, move || {
            rows.iter()
                .map(|&[lon, lat]| dem.height_at_lonlat(lon, lat))
                .collect::<Result<Vec<f64>, _>>()
                .map_err(GridError::from)
        })?;
        let n = heights.len();
        shaped_array(py, &[n], heights)
    }

    /// Local ground `z` (metres) under `(N, 2)` local `(x, y)` points of `frame`.
    fn ground_z<'py>(
        &self,
        py: Python<'py>,
        frame: &PyGeoFrame,
        xy: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let rows = float_rows::<2>(xy, "xy", "(N, 2) (x, y)")?;
        let (dem, frame) = (self.inner.clone(), frame.inner);
        let z = detach(py, move || {
            rows.iter()
                .map(|&[x, y]| geo::ground_z(&frame, &dem, x, y))
                .collect::<Result<Vec<f64>, _>>()
                .map_err(GridError::from)
        })?;
        let n = z.len();
        shaped_array(py, &[n], z)
    }

    fn __repr__(&self) -> String {
        format!(
            "Dem(width={}, height={}, epsg={})",
            self.inner.width(),
            self.inner.height(),
            self.inner.crs().epsg()
        )
    }
}

/// A copy of `grid` (local metres of `frame`) with the ground of `dem` and the height rules
/// built in as occupied cells, and a report dict of what was marked.
#[pyfunction]
#[pyo3(signature = (grid, dem, frame, *, max_agl=None, min_agl=None, exempt=None, exempt_radius=20.0))]
#[expect(clippy::too_many_arguments, reason = "keyword-only rule settings")]
pub fn add_terrain<'py>(
    py: Python<'py>,
    grid: &PyVoxelGrid,
    dem: &PyDem,
    frame: &PyGeoFrame,
    max_agl: Option<f64>,
    min_agl: Option<f64>,
    exempt: Option<&Bound<'py, PyAny>>,
    exempt_radius: f64,
) -> PyResult<(PyVoxelGrid, Bound<'py, PyDict>)> {
    let exempt_xy_m = match exempt {
        Some(obj) => float_rows::<2>(obj, "exempt", "(N, 2) (x, y)")?,
        None => Vec::new(),
    };
    let rules = AltitudeRules {
        max_agl_m: max_agl,
        min_agl_m: min_agl,
        exempt_xy_m,
        exempt_radius_m: exempt_radius,
    };
    let (mut out, dem, frame) = (grid.inner.clone(), dem.inner.clone(), frame.inner);
    let (out, report) = detach(py, move || {
        geo::add_terrain(&mut out, &frame, &dem, &rules)
            .map(|r| (out, r))
            .map_err(GridError::from)
    })?;
    let d = PyDict::new(py);
    d.set_item("ground_min", report.ground_min_m)?;
    d.set_item("ground_max", report.ground_max_m)?;
    d.set_item("ground_cells", report.ground_cells)?;
    d.set_item("floor_cells", report.floor_cells)?;
    d.set_item("ceiling_cells", report.ceiling_cells)?;
    Ok((PyVoxelGrid::from(out), d))
}
