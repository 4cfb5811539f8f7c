//! The geographic module's error type.

use thiserror::Error;

/// What can go wrong converting coordinates, reading a DEM or building terrain.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum GeoError {
    /// A longitude or latitude is not finite WGS84 degrees (`|lon| ≤ 180`, `|lat| ≤ 90`), or
    /// lies more than 90° of longitude from the frame's origin.
    #[error("{what}: ({lon}, {lat}) is not a valid WGS84 longitude, latitude in degrees")]
    LonLatOutOfRange {
        /// Which coordinate.
        what: String,
        /// Longitude, degrees.
        lon: f64,
        /// Latitude, degrees.
        lat: f64,
    },
    /// An altitude or a local coordinate is NaN or infinite.
    #[error("{what} is not finite: ({x}, {y}, {z})")]
    NonFinite {
        /// Which value.
        what: &'static str,
        /// First component.
        x: f64,
        /// Second component.
        y: f64,
        /// Third component.
        z: f64,
    },
    /// A local point lies too far from the frame's origin to be mapped back to longitude and
    /// latitude (the inverse projection did not converge).
    #[error(
        "local point ({x}, {y}) m is too far from the frame's origin to convert to longitude, latitude"
    )]
    TooFarFromOrigin {
        /// East, metres.
        x: f64,
        /// North, metres.
        y: f64,
    },
    /// A DEM file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's or the TIFF decoder's message.
        message: String,
    },
    /// A DEM file is not in a supported form (not a single band, no georeference, a rotated
    /// raster, a coordinate system other than WGS84 or UTM on WGS84, a bad `.hgt` name or size).
    #[error("{path}: {reason}")]
    UnsupportedDem {
        /// The file, or `<memory>`.
        path: String,
        /// What is missing or unsupported, with the values found.
        reason: String,
    },
    /// A DEM declares more pixels than [`super::MAX_DEM_PIXELS`]; refused before allocating.
    #[error("{path}: the DEM declares {width} × {height} pixels, more than the {max} allowed")]
    DemTooLarge {
        /// The file, or `<memory>`.
        path: String,
        /// Declared width, pixels.
        width: u64,
        /// Declared height, pixels.
        height: u64,
        /// The limit, pixels.
        max: u64,
    },
    /// A height was needed where the DEM has a void (no-data pixel) and no fill value was given.
    #[error(
        "the DEM has a void (no data) at pixel (column {column}, row {row}), near ({lon:.6}, {lat:.6}); give a void fill height to use it"
    )]
    Void {
        /// Pixel column.
        column: u32,
        /// Pixel row (0 is the north edge).
        row: u32,
        /// Longitude of the query, degrees.
        lon: f64,
        /// Latitude of the query, degrees.
        lat: f64,
    },
    /// A height was asked for outside the DEM's extent.
    #[error("({lon:.6}, {lat:.6}) lies outside the DEM, which covers {extent}")]
    OutsideDem {
        /// Longitude of the query, degrees.
        lon: f64,
        /// Latitude of the query, degrees.
        lat: f64,
        /// The DEM's extent in its own coordinates.
        extent: String,
    },
    /// An altitude rule or terrain setting is out of range.
    #[error("{name} = {value} is invalid: {reason}")]
    InvalidSetting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// A zones file is malformed: a field is missing or holds a bad value.
    #[error("{path}: feature {feature}: {field}: {reason}")]
    BadZone {
        /// The file, or `<memory>`.
        path: String,
        /// The feature's index in the file's `features`.
        feature: usize,
        /// The field, as a JSON path inside the feature.
        field: String,
        /// What is wrong, with the value found.
        reason: String,
    },
    /// A zones file, or the zones' boundaries at the grid's resolution, exceed a limit; refused
    /// before allocating.
    #[error("{path}: {what}: {count} is more than the {max} allowed")]
    ZonesTooLarge {
        /// The file, or `<memory>`.
        path: String,
        /// What was counted.
        what: &'static str,
        /// The count.
        count: u64,
        /// The limit.
        max: u64,
    },
    /// A blocking zone has a limit above the ground (AGL) and no DEM was given.
    #[error("zone {identifier}: its {limit} limit is above the ground (AGL); give a DEM to use it")]
    AglZoneNeedsDem {
        /// The zone's identifier.
        identifier: String,
        /// `lower` or `upper`.
        limit: &'static str,
    },
    /// A blocking zone's limit is in a vertical datum other than the frame's (no geoid model is
    /// applied).
    #[error(
        "zone {identifier}: its {limit} limit is {reference} but the frame's altitudes are {datum}; no geoid model is applied"
    )]
    ZoneDatumMismatch {
        /// The zone's identifier.
        identifier: String,
        /// `lower` or `upper`.
        limit: &'static str,
        /// The zone's reference (`AMSL` or `WGS84`).
        reference: &'static str,
        /// The frame's datum.
        datum: &'static str,
    },
    /// A date and time is not in the accepted ISO 8601 form, or a time window is empty or not
    /// finite.
    #[error("time {value:?}: {reason}")]
    BadTime {
        /// The text or number found.
        value: String,
        /// What is wrong.
        reason: &'static str,
    },
}

/// `Result` with [`GeoError`].
pub type Result<T, E = GeoError> = std::result::Result<T, E>;
