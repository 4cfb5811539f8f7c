//! Geographical zones: ED-269 UAS zones and plain GeoJSON polygons with height limits, read
//! from JSON ([`Zones`]) and built into a voxel grid as blocked cells ([`add_zones`]), or, for
//! zones that allow flight under conditions, into a layer of cells to cost
//! ([`conditional_cells`]).
//!
//! Two file forms are read, told apart by their features:
//! - ED-269 (EUROCAE's UAS geographical zone format): a top-level object whose `features` are
//!   `UASZoneVersion` objects with `identifier`, `restriction` (`PROHIBITED`,
//!   `REQ_AUTHORISATION`, `CONDITIONAL`, `NO_RESTRICTION`), `geometry` (a list of volumes, each
//!   with `uomDimensions` `M` or `FT`, `lowerLimit`/`upperLimit`,
//!   `lowerVerticalReference`/`upperVerticalReference` `AGL`, `AMSL` or `WGS84`, and a
//!   `horizontalProjection` of `type` `Polygon` (GeoJSON lon/lat rings) or `Circle` (`center`
//!   `[lon, lat]`, `radius` in metres)), and an optional `applicability`: one object or a list,
//!   each with optional `startDateTime`/`endDateTime` (ISO 8601, see [`parse_datetime`]).
//!   A missing `lowerLimit` or `upperLimit` is unbounded (below the ground counts as inside).
//! - A GeoJSON `FeatureCollection` of `Polygon` or `MultiPolygon` features: every one is
//!   `PROHIBITED`, its optional properties `lower_m`/`upper_m` are metres in the frame's
//!   vertical datum (AMSL for the default frame), missing meaning unbounded, and its
//!   `identifier` (or `id`, or `name`) property names it (else `feature-N`).
//!
//! Polygon edges are straight in longitude and latitude, as GeoJSON defines them (RFC 7946,
//! § 3.1.1); their images in the local frame are curves, followed to within one cell (see
//! [`add_zones`]).

mod parse;
mod raster;
#[cfg(test)]
mod tests;
mod time;

use std::path::Path;

pub use raster::{ConditionalCells, ZoneOptions, ZonesReport, add_zones, conditional_cells};
pub use time::parse_datetime;

use super::{GeoError, Result};

/// Files larger than this are refused before they are read, bytes (64 MiB).
pub const MAX_ZONE_FILE_BYTES: u64 = 64 << 20;
/// The most vertices a zones file may hold, over all its zones.
pub const MAX_ZONE_VERTICES: u64 = 4_000_000;

/// The default extra cost of a metre flown inside a `CONDITIONAL` zone, metres: a metre
/// inside counts as two outside, so a route goes around when the detour adds less than the
/// length it would fly inside (`docs/design.md`, decision 23).
pub const DEFAULT_CONDITIONAL_WEIGHT: f64 = 1.0;

/// What a zone restricts, in ED-269's terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Restriction {
    /// No flight: always blocked.
    Prohibited,
    /// Flight needs an authorisation: blocked unless the caller holds one for the zone.
    ReqAuthorisation,
    /// Flight under conditions: not blocked; a cost ([`conditional_cells`]).
    Conditional,
    /// No restriction: not blocked.
    NoRestriction,
}

impl Restriction {
    /// ED-269's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Prohibited => "PROHIBITED",
            Self::ReqAuthorisation => "REQ_AUTHORISATION",
            Self::Conditional => "CONDITIONAL",
            Self::NoRestriction => "NO_RESTRICTION",
        }
    }
}

/// What a height limit is measured from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VerticalReference {
    /// Above the ground (needs a DEM).
    Agl,
    /// Above mean sea level.
    Amsl,
    /// Above the WGS84 ellipsoid.
    Wgs84,
}

impl VerticalReference {
    /// ED-269's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Agl => "AGL",
            Self::Amsl => "AMSL",
            Self::Wgs84 => "WGS84",
        }
    }
}

/// A height limit of a zone volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// Metres (feet already converted).
    pub value_m: f64,
    /// What it is measured from.
    pub reference: VerticalReference,
}

/// The horizontal shape of a zone volume, in WGS84 degrees.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The outer ring, then its holes; each ring closed (first point repeated last), as
    /// `[lon, lat]`.
    Polygon(Vec<Vec<[f64; 2]>>),
    /// A disc on the ground.
    Circle {
        /// `[lon, lat]` of the centre.
        center: [f64; 2],
        /// Radius on the ground, metres.
        radius_m: f64,
    },
}

/// One volume of a zone: a shape between two height limits (`None`: unbounded).
#[derive(Clone, Debug, PartialEq)]
pub struct Volume {
    /// The horizontal shape.
    pub shape: Shape,
    /// The bottom; `None` reaches down without limit.
    pub lower: Option<Limit>,
    /// The top; `None` reaches up without limit.
    pub upper: Option<Limit>,
}

/// One geographical zone.
#[derive(Clone, Debug, PartialEq)]
pub struct Zone {
    /// The zone's identifier.
    pub identifier: String,
    /// What it restricts.
    pub restriction: Restriction,
    /// Its volumes.
    pub volumes: Vec<Volume>,
    /// When it applies: `[start, end]` in seconds since the Unix epoch (infinite for an open
    /// end); empty means always.
    pub windows: Vec<[f64; 2]>,
}

impl Zone {
    /// Whether the zone is active at some instant of `window` (`[start, end]` seconds since the
    /// Unix epoch; `None`: the flight's time is unknown, so every time-limited zone counts).
    pub fn active_during(&self, window: Option<[f64; 2]>) -> bool {
        let Some([start, end]) = window else {
            return true;
        };
        self.windows.is_empty() || self.windows.iter().any(|w| w[0] <= end && start <= w[1])
    }

    /// Whether the zone is `CONDITIONAL` (flight allowed under conditions: a cost, not a block)
    /// and active during `window`.
    pub fn is_conditional(&self, window: Option<[f64; 2]>) -> bool {
        self.restriction == Restriction::Conditional && self.active_during(window)
    }

    /// Whether the zone blocks flight: `PROHIBITED`, or `REQ_AUTHORISATION` without an
    /// authorisation in `authorised`, and active during `window`.
    pub fn blocks(&self, authorised: &[String], window: Option<[f64; 2]>) -> bool {
        let restricted = match self.restriction {
            Restriction::Prohibited => true,
            Restriction::ReqAuthorisation => !authorised.contains(&self.identifier),
            Restriction::Conditional | Restriction::NoRestriction => false,
        };
        restricted && self.active_during(window)
    }
}

/// The zones of one file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Zones {
    /// The zones, in file order.
    pub zones: Vec<Zone>,
}

impl Zones {
    /// Reads an ED-269 or GeoJSON zones file, the two told apart by their features: ED-269's
    /// `UASZoneVersion` objects (restriction, volumes, optional applicability), or a GeoJSON
    /// `FeatureCollection` of `Polygon` or `MultiPolygon` features, every one `PROHIBITED`, with
    /// optional `lower_m`/`upper_m` heights in metres.
    ///
    /// # Errors
    /// [`GeoError::Io`]; [`GeoError::ZonesTooLarge`] for a file over [`MAX_ZONE_FILE_BYTES`]
    /// (checked before reading) or over [`MAX_ZONE_VERTICES`]; [`GeoError::BadZone`] naming the
    /// feature and field for malformed content.
    pub fn load(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let io = |e: std::io::Error| GeoError::Io {
            path: name.clone(),
            message: e.to_string(),
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_ZONE_FILE_BYTES {
            return Err(GeoError::ZonesTooLarge {
                path: name,
                what: "file size in bytes",
                count: size,
                max: MAX_ZONE_FILE_BYTES,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        parse::parse(&text, &name)
    }

    /// Parses the text of a zones file; `path` names it in errors.
    ///
    /// # Errors
    /// As [`Zones::load`].
    pub fn from_json_str(text: &str, path: &str) -> Result<Self> {
        if text.len() as u64 > MAX_ZONE_FILE_BYTES {
            return Err(GeoError::ZonesTooLarge {
                path: path.to_owned(),
                what: "text size in bytes",
                count: text.len() as u64,
                max: MAX_ZONE_FILE_BYTES,
            });
        }
        parse::parse(text, path)
    }

    /// The zones' identifiers, in file order.
    pub fn identifiers(&self) -> Vec<&str> {
        self.zones.iter().map(|z| z.identifier.as_str()).collect()
    }

    /// The number of zones.
    pub fn len(&self) -> usize {
        self.zones.len()
    }

    /// Whether there are no zones.
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    /// The zones that block flight (see [`Zone::blocks`]).
    pub fn blocking<'a>(
        &'a self,
        authorised: &'a [String],
        window: Option<[f64; 2]>,
    ) -> impl Iterator<Item = &'a Zone> + 'a {
        self.zones
            .iter()
            .filter(move |z| z.blocks(authorised, window))
    }
}
