//! Geographical zones: `Zones` (ED-269 or GeoJSON files) and `add_zones`.

use std::path::PathBuf;
use std::sync::Arc;

use dastar::grid::GridError;
use dastar::grid::geo::{self, GeoError, ZoneOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::detach;
use crate::errors::PyDastarError;
use crate::geoframe::{PyDem, PyGeoFrame};
use crate::grid::PyVoxelGrid;

fn geo_err(e: GeoError) -> PyErr {
    PyErr::from(PyDastarError::from(GridError::from(e)))
}

/// The geographical zones of an ED-269 JSON file or a GeoJSON `FeatureCollection` of polygons
/// with `lower_m` / `upper_m` properties (metres in the frame's vertical datum).
#[pyclass(name = "Zones", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyZones {
    /// The zones.
    pub inner: Arc<geo::Zones>,
}

#[pymethods]
impl PyZones {
    /// Reads a zones file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let zones = detach(py, move || geo::Zones::load(&path).map_err(GridError::from))?;
        Ok(Self {
            inner: Arc::new(zones),
        })
    }

    /// The zones' identifiers, in file order.
    #[getter]
    fn identifiers(&self) -> Vec<String> {
        self.inner
            .zones
            .iter()
            .map(|z| z.identifier.clone())
            .collect()
    }

    /// Each zone's restriction (`PROHIBITED`, `REQ_AUTHORISATION`, `CONDITIONAL`,
    /// `NO_RESTRICTION`), in file order.
    #[getter]
    fn restrictions(&self) -> Vec<&'static str> {
        self.inner
            .zones
            .iter()
            .map(|z| z.restriction.name())
            .collect()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        let blocked = self
            .inner
            .zones
            .iter()
            .filter(|z| z.restriction == geo::Restriction::Prohibited)
            .count();
        format!("Zones(len={}, prohibited={blocked})", self.inner.len())
    }
}

/// One end of a time window: seconds since the Unix epoch, or an ISO 8601 string.
fn instant(value: &Bound<'_, PyAny>) -> PyResult<f64> {
    if let Ok(s) = value.cast::<PyString>() {
        return geo::parse_datetime(&s.to_cow()?).map_err(geo_err);
    }
    value.extract::<f64>().map_err(|_| {
        geo_err(GeoError::BadTime {
            value: value.repr().map_or_else(|_| "?".into(), |r| r.to_string()),
            reason: "a window end needs seconds since the Unix epoch or an ISO 8601 string",
        })
    })
}

/// A time window `(start, end)` as seconds since the Unix epoch; each end is seconds or an ISO
/// 8601 string.
pub(crate) fn window_seconds(
    window: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
) -> PyResult<Option<[f64; 2]>> {
    let Some((start, end)) = window else {
        return Ok(None);
    };
    let window = [instant(&start)?, instant(&end)?];
    if !(window[0].is_finite() && window[1].is_finite() && window[0] <= window[1]) {
        return Err(geo_err(GeoError::BadTime {
            value: format!("{window:?}"),
            reason: "a window needs finite start ≤ end, seconds since the Unix epoch",
        }));
    }
    Ok(Some(window))
}

/// A copy of `grid` (local metres of `frame`) with the zones that block flight built in as
/// occupied cells, and a report dict; the report's `conditional` is a grid of `grid`'s shape
/// whose occupied cells meet an active `CONDITIONAL` zone (`conditional_zones` names them),
/// for `Pipeline(..., conditional=...)`.
#[pyfunction]
#[pyo3(signature = (grid, zones, frame, *, authorised=Vec::new(), window=None, dem=None),
    text_signature = "(grid, zones, frame, *, authorised=(), window=None, dem=None)")]
pub fn add_zones<'py>(
    py: Python<'py>,
    grid: &PyVoxelGrid,
    zones: &PyZones,
    frame: &PyGeoFrame,
    authorised: Vec<String>,
    window: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    dem: Option<&PyDem>,
) -> PyResult<(PyVoxelGrid, Bound<'py, PyDict>)> {
    let window = window_seconds(window)?;
    let options = ZoneOptions { authorised, window };
    let (mut out, zones, frame) = (grid.inner.clone(), Arc::clone(&zones.inner), frame.inner);
    let dem = dem.map(|d| d.inner.clone());
    let (out, report) = detach(py, move || {
        let conditional = geo::conditional_cells(&out, &frame, &zones, &options, dem.as_ref())?;
        geo::add_zones(&mut out, &frame, &zones, &options, dem.as_ref())
            .map(|r| (out, (r, conditional)))
            .map_err(GridError::from)
    })?;
    let (report, conditional) = report;
    let d = PyDict::new(py);
    d.set_item("blocking", report.blocking)?;
    d.set_item("not_blocking", report.not_blocking)?;
    d.set_item("cells", report.cells)?;
    d.set_item("conditional", PyVoxelGrid::from(conditional.cells))?;
    d.set_item("conditional_zones", conditional.zones)?;
    Ok((PyVoxelGrid::from(out), d))
}
