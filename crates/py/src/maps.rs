//! Map files and point arrays for `VoxelGrid.load`, `VoxelGrid.from_points` and
//! `VoxelGrid.save_octomap`: Python arguments into [`MapOptions`], reports into dicts, notes
//! into warnings.

use dastar::grid::formats::footprints::SkipReason;
use dastar::grid::formats::pointcloud::{PointCloudError, PointCloudReport, grid_from_points};
use dastar::grid::{
    Ground, LoadedMap, MapError, MapOptions, MeshFill, Units, UnknownSpace, Unobserved, UpAxis,
    VoxelGrid,
};
use dastar::nalgebra::Point3;
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::Int;
use crate::detach;
use crate::errors::invalid_input;

/// `unknown="free" | "occupied"`.
pub fn unknown_space(py: Python<'_>, name: &str) -> PyResult<UnknownSpace> {
    match name {
        "free" => Ok(UnknownSpace::Free),
        "occupied" => Ok(UnknownSpace::Occupied),
        other => Err(invalid_input(
            py,
            format!("unknown must be \"free\" or \"occupied\", got {other:?}"),
        )),
    }
}

/// `fill="auto" | "surface" | "solid"`.
pub fn mesh_fill(py: Python<'_>, name: &str) -> PyResult<MeshFill> {
    match name {
        "auto" => Ok(MeshFill::Auto),
        "surface" => Ok(MeshFill::Surface),
        "solid" => Ok(MeshFill::Solid),
        other => Err(invalid_input(
            py,
            format!("fill must be \"auto\", \"surface\" or \"solid\", got {other:?}"),
        )),
    }
}

/// `up_axis="auto" | "y" | "z"`.
pub fn up_axis(py: Python<'_>, name: &str) -> PyResult<UpAxis> {
    match name {
        "auto" => Ok(UpAxis::Auto),
        "y" => Ok(UpAxis::Y),
        "z" => Ok(UpAxis::Z),
        other => Err(invalid_input(
            py,
            format!("up_axis must be \"auto\", \"y\" or \"z\", got {other:?}"),
        )),
    }
}

/// `ground="auto" | "none" | "lowest" | "z=VALUE"` or a height in metres (`None` is `"auto"`).
pub fn ground(py: Python<'_>, value: Option<&Bound<'_, PyAny>>) -> PyResult<Ground> {
    let Some(value) = value else {
        return Ok(Ground::Auto);
    };
    if let Ok(name) = value.extract::<String>() {
        let below = name
            .strip_prefix("z=")
            .and_then(|v| v.trim().parse::<f64>().ok());
        return match (name.as_str(), below) {
            ("auto", _) => Ok(Ground::Auto),
            ("none", _) => Ok(Ground::None),
            ("lowest", _) => Ok(Ground::Lowest),
            (_, Some(z)) => Ok(Ground::BelowZ(z)),
            _ => Err(invalid_input(
                py,
                format!(
                    "ground must be \"auto\", \"none\", \"lowest\", \"z=VALUE\" or a height in metres, got {name:?}"
                ),
            )),
        };
    }
    if let Ok(z) = value.extract::<f64>() {
        return Ok(Ground::BelowZ(z));
    }
    Err(PyTypeError::new_err(format!(
        "ground must be a str or a float, got {}",
        value.get_type().name()?
    )))
}

/// `unobserved="free" | "occupied"`.
pub fn unobserved(py: Python<'_>, name: &str) -> PyResult<Unobserved> {
    match name {
        "free" => Ok(Unobserved::Free),
        "occupied" => Ok(Unobserved::Occupied),
        other => Err(invalid_input(
            py,
            format!("unobserved must be \"free\" or \"occupied\", got {other:?}"),
        )),
    }
}

/// `units="auto" | "metres" | "feet" | "us-feet"`.
pub fn units(py: Python<'_>, name: &str) -> PyResult<Units> {
    match name {
        "auto" => Ok(Units::Auto),
        "metres" => Ok(Units::Metres),
        "feet" => Ok(Units::Feet),
        "us-feet" => Ok(Units::UsSurveyFeet),
        other => Err(invalid_input(
            py,
            format!("units must be \"auto\", \"metres\", \"feet\" or \"us-feet\", got {other:?}"),
        )),
    }
}

/// Issues a `UserWarning` per note and per warning of a load (a unit conversion, skipped
/// footprint features), as the command line prints them.
pub fn warn_loaded(py: Python<'_>, loaded: &LoadedMap) -> PyResult<()> {
    let category = py.get_type::<PyUserWarning>();
    for line in loaded.notes.iter().chain(&loaded.warnings) {
        let message = std::ffi::CString::new(line.replace('\0', " "))?;
        PyErr::warn(py, &category, &message, 1)?;
    }
    Ok(())
}

/// The report of a load: for point clouds [`report_dict`]; for footprints `{"features",
/// "used", "skipped"}`, `skipped` a dict from reason to count, `origin_lonlat` when the
/// reader chose the origin of a file in degrees, and `frame`, the `GeoFrame` (altitude 0) of
/// the grid's local metres, for a file in degrees; for meshes and box scenes a dict; for `.bt`
/// and `.3dmap` `None`. A dict has `cell_size`, `{"resolution_m", "reason"}`, when the size
/// was chosen from the data.
pub fn loaded_report(py: Python<'_>, loaded: &LoadedMap) -> PyResult<Py<PyAny>> {
    let dict = if let Some(r) = &loaded.points {
        report_dict(py, r)?
    } else if let Some(r) = &loaded.footprints {
        let dict = PyDict::new(py);
        dict.set_item("features", r.features)?;
        dict.set_item("used", r.used)?;
        let skipped = PyDict::new(py);
        for s in &r.skipped {
            skipped.set_item(skip_name(s.reason), s.count)?;
        }
        dict.set_item("skipped", skipped)?;
        if let Some(origin) = r.chosen_origin_lonlat {
            dict.set_item("origin_lonlat", origin)?;
        }
        if let Some(frame) = crate::geoframe::PyGeoFrame::of_lonlat(r.origin_lonlat)? {
            dict.set_item("frame", frame)?;
        }
        dict
    } else if loaded.format.needs_resolution() {
        PyDict::new(py)
    } else {
        return Ok(py.None());
    };
    if let Some(c) = &loaded.cell_size {
        let d = PyDict::new(py);
        d.set_item("resolution_m", c.resolution_m)?;
        d.set_item("reason", c.to_string())?;
        dict.set_item("cell_size", d)?;
    }
    Ok(dict.into_any().unbind())
}

/// The report key of a skip reason.
fn skip_name(reason: SkipReason) -> &'static str {
    match reason {
        SkipReason::NotPolygon => "not_polygon",
        SkipReason::DegenerateRing => "degenerate_ring",
        SkipReason::SelfIntersecting => "self_intersecting",
        SkipReason::MissingHeight => "missing_height",
        SkipReason::BadHeight => "bad_height",
    }
}

/// `shape=(nx, ny, nz)` of positive cell counts. Integers of any size, so a count past `i64`
/// is an `InvalidInputError` naming `shape` rather than Python's bare `OverflowError`.
pub fn shape3(py: Python<'_>, shape: Option<(Int, Int, Int)>) -> PyResult<Option<[u32; 3]>> {
    let Some((x, y, z)) = shape else {
        return Ok(None);
    };
    let mut out = [0u32; 3];
    for (slot, v) in out.iter_mut().zip([&x, &y, &z]) {
        *slot = v.to::<u32>().filter(|&c| c > 0).ok_or_else(|| {
            invalid_input(
                py,
                format!(
                    "shape needs 1..={} cells per axis, got ({x}, {y}, {z})",
                    u32::MAX
                ),
            )
        })?;
    }
    Ok(Some(out))
}

/// `min_points` as the options' `u32` (range-checked by [`MapOptions::validate`]); any size of
/// integer, as [`shape3`].
pub fn min_points(py: Python<'_>, value: Int) -> PyResult<u32> {
    value.to::<u32>().ok_or_else(move || {
        invalid_input(py, format!("min_points must be in 1..=255, got {value}"))
    })
}

/// The report of a point-cloud load as a dict.
pub fn report_dict<'py>(
    py: Python<'py>,
    report: &PointCloudReport,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("points", report.points)?;
    dict.set_item("binned", report.binned)?;
    dict.set_item("non_finite", report.non_finite)?;
    dict.set_item("outside", report.outside)?;
    Ok(dict)
}

/// Bins an `(N, 3)` float64 or float32 array, read in place with the GIL released.
pub fn grid_from_array(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    resolution: f64,
    options: &MapOptions,
) -> PyResult<(VoxelGrid, PointCloudReport)> {
    let bin = |e: PointCloudError| MapError::PointCloud {
        path: "<points>".into(),
        source: Box::new(e),
    };
    options
        .validate()
        .map_err(|e| invalid_input(py, e.to_string()))?;
    let check = |shape: &[usize]| {
        if shape.len() == 2 && shape[1] == 3 {
            Ok(())
        } else {
            Err(invalid_input(
                py,
                format!("points must have shape (N, 3), got {shape:?}"),
            ))
        }
    };
    if let Ok(array) = points.extract::<PyReadonlyArray2<'_, f64>>() {
        check(array.shape())?;
        let view = array.as_array();
        let n = view.nrows();
        let rows = (0..n).map(move |i| [view[[i, 0]], view[[i, 1]], view[[i, 2]]]);
        return detach(py, move || {
            grid_from_points(&rows, resolution, options).map_err(bin)
        })
        .map_err(|e| reclassify(py, e));
    }
    if let Ok(array) = points.extract::<PyReadonlyArray2<'_, f32>>() {
        check(array.shape())?;
        let view = array.as_array();
        let n = view.nrows();
        let rows = (0..n).map(move |i| [view[[i, 0]], view[[i, 1]], view[[i, 2]]].map(f64::from));
        return detach(py, move || {
            grid_from_points(&rows, resolution, options).map_err(bin)
        })
        .map_err(|e| reclassify(py, e));
    }
    Err(PyTypeError::new_err(
        "points must be a 2-D numpy array of dtype float64 or float32, shape (N, 3)",
    ))
}

/// Bad values in an array the caller passed are bad arguments (`InvalidInputError`), not a
/// malformed file.
fn reclassify(py: Python<'_>, e: PyErr) -> PyErr {
    if e.is_instance_of::<crate::errors::MapFormatError>(py) {
        let message = e.value(py).to_string();
        let message = message
            .strip_prefix("<points>: ")
            .unwrap_or(&message)
            .to_owned();
        invalid_input(py, message)
    } else {
        e
    }
}

/// The options of `VoxelGrid.from_points`.
pub fn point_options(
    origin: Option<Point3<f64>>,
    shape: Option<[u32; 3]>,
    min_points: u32,
) -> MapOptions {
    MapOptions {
        origin,
        shape,
        min_points,
        ..MapOptions::default()
    }
}
