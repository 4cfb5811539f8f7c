//! Mission export: `export_mission`, `PipelineResult.export` and `FlyResult.export` write a
//! pipeline result as a QGroundControl plan, a "QGC WPL 110" file, a KML or a `GeoJSON` line.

use std::path::{Path, PathBuf};

use dastar::Error;
use dastar::export::{AltitudeFrame, Mission, MissionConfig, MissionEnd};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{Int, whole};
use crate::detach;
use crate::errors::{PyDastarError, invalid_input};
use crate::geoframe::{PyDem, PyGeoFrame};
use crate::pipeline::{PyPipeline, PyPipelineResult};
use crate::zones::{PyZones, window_seconds};

/// The keyword arguments every mission export takes, as Python passed them.
pub(crate) struct ExportKeywords<'a, 'py> {
    /// The DEM, for `amsl` / `terrain` altitudes over it.
    pub dem: Option<&'a PyDem>,
    /// The most items the autopilot holds.
    pub max_items: Int,
    /// The largest distance of the curve from the legs, metres.
    pub tolerance: f64,
    /// The largest acceptance radius, metres.
    pub acceptance_radius: f64,
    /// The change of a leg's top speed that gets a speed item, m/s.
    pub speed_step: f64,
    /// `relative`, `amsl` or `terrain`.
    pub alt_frame: &'a str,
    /// `hold` or `land`.
    pub end: &'a str,
    /// Zones whose blocking ones become exclusion geofences.
    pub zones: Option<&'a PyZones>,
    /// The authorisations the flight holds.
    pub authorised: Vec<String>,
    /// The flight's time window (its two ends as Python gave them).
    pub window: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
}

/// Writes `result` (a run of `pipeline`) as a mission in `path`'s format and returns a report
/// dict: `items`, `waypoints`, `max_deviation` and `min_clearance` (metres), `tight_turns`.
#[pyfunction]
#[pyo3(signature = (path, pipeline, result, frame, *, dem=None, max_items=Int::Fits(500), tolerance=1.0,
    acceptance_radius=1.0, speed_step=0.5, alt_frame="relative", end="hold", zones=None,
    authorised=Vec::new(), window=None),
    text_signature = "(path, pipeline, result, frame, *, dem=None, max_items=500, tolerance=1.0, \
    acceptance_radius=1.0, speed_step=0.5, alt_frame='relative', end='hold', zones=None, \
    authorised=(), window=None)")]
#[expect(clippy::too_many_arguments, reason = "keyword-only export settings")]
#[expect(
    clippy::needless_pass_by_value,
    reason = "pyo3 converts the path argument to an owned PathBuf"
)]
pub fn export_mission<'py>(
    py: Python<'py>,
    path: PathBuf,
    pipeline: &PyPipeline,
    result: &PyPipelineResult,
    frame: &PyGeoFrame,
    dem: Option<&PyDem>,
    max_items: Int,
    tolerance: f64,
    acceptance_radius: f64,
    speed_step: f64,
    alt_frame: &str,
    end: &str,
    zones: Option<&PyZones>,
    authorised: Vec<String>,
    window: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let keywords = ExportKeywords {
        dem,
        max_items,
        tolerance,
        acceptance_radius,
        speed_step,
        alt_frame,
        end,
        zones,
        authorised,
        window,
    };
    export(py, &path, pipeline, result, frame, keywords)
}

/// The one mission writer behind every Python export: checks the keywords, builds the mission
/// with the GIL released and writes it.
pub(crate) fn export<'py>(
    py: Python<'py>,
    path: &Path,
    pipeline: &PyPipeline,
    result: &PyPipelineResult,
    frame: &PyGeoFrame,
    keywords: ExportKeywords<'_, 'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let ExportKeywords {
        dem,
        max_items,
        tolerance,
        acceptance_radius,
        speed_step,
        alt_frame,
        end,
        zones,
        authorised,
        window,
    } = keywords;
    let altitude_frame = AltitudeFrame::from_name(alt_frame).ok_or_else(|| {
        invalid_input(
            py,
            format!("alt_frame must be \"relative\", \"amsl\" or \"terrain\", got {alt_frame:?}"),
        )
    })?;
    let end = match end {
        "hold" => MissionEnd::Hold,
        "land" => MissionEnd::Land,
        other => {
            return Err(invalid_input(
                py,
                format!("end must be \"hold\" or \"land\", got {other:?}"),
            ));
        }
    };
    let max_items: usize = whole(py, "max_items", max_items)?;
    let window = window_seconds(window)?;
    let config = MissionConfig {
        max_items,
        tolerance_m: tolerance,
        acceptance_radius_m: acceptance_radius,
        speed_step_mps: speed_step,
        altitude_frame,
        end,
    };
    let curve = result.curve(py).get().inner.clone();
    let trajectory = result.trajectory(py).get().inner.clone();
    let frame = frame.inner;
    let dem = dem.map(|d| d.inner.clone());
    let zones = zones.map(|z| std::sync::Arc::clone(&z.inner));
    let mission = detach(py, || {
        pipeline.with_pipeline(|p| {
            let mission = Mission::new(
                &curve,
                Some(&trajectory),
                p.world(),
                p.config().uav_radius_m,
                &frame,
                dem.as_ref(),
                &config,
            )?;
            let mission = match &zones {
                Some(z) => mission.with_geofence(z.blocking(&authorised, window)),
                None => mission,
            };
            mission.write(path)?;
            Ok::<_, PyDastarError>(mission)
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("items", mission.items().len())?;
    d.set_item("waypoints", mission.legs().vertices.len() - 1)?;
    d.set_item("max_deviation", mission.max_deviation_m())?;
    d.set_item("min_clearance", mission.legs().min_clearance_m)?;
    d.set_item("tight_turns", mission.tight_turns())?;
    Ok(d)
}

impl From<dastar::export::ExportError> for PyDastarError {
    fn from(e: dastar::export::ExportError) -> Self {
        Self::Dastar(Error::Export(e))
    }
}
