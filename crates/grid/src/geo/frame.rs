//! [`GeoFrame`]: WGS84 longitude, latitude and altitude to local ENU metres and back.

use nalgebra::Point3;

use super::{GeoError, Result};
use crate::formats::footprints::{FootprintError, TransverseMercator};

/// Which surface an altitude is measured from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum VerticalDatum {
    /// Above mean sea level (the geoid), as SRTM and most DEMs give heights (SRTM: EGM96).
    #[default]
    Amsl,
    /// Above the WGS84 ellipsoid, as GNSS receivers report.
    Ellipsoidal,
}

/// A geographic frame: an origin in WGS84 longitude, latitude and altitude, and the local
/// metric frame the planner works in.
///
/// The local frame is the transverse Mercator projection centred on the origin (the projection
/// of PROJ's `+proj=tmerc +lat_0=LAT +lon_0=LON +k=1 +x_0=0 +y_0=0 +ellps=WGS84`, see
/// [`TransverseMercator`]): `x` east and `y` north in metres, exact distances along the
/// origin's meridian and a scale error under 1.3·10⁻⁶ within 10 km of it. `z` is the altitude
/// minus the origin's altitude, in the origin's [`VerticalDatum`]: it is *height*, not the `z`
/// of a plane tangent at the origin, so a level flight is level at any distance and heights
/// above ground read straight off a DEM. (A tangent plane drops away from the surface by
/// `d²/2R`, 7.8 m at 10 km, which would bend every height rule.) Horizontal positions agree with
/// PROJ's `tmerc` to well under a millimetre.
///
/// ```
/// use dastar_grid::geo::GeoFrame;
/// use nalgebra::Point3;
///
/// let frame = GeoFrame::new(8.5, 47.4, 400.0)?;
/// let p = frame.to_local(8.51, 47.41, 450.0)?;
/// assert!((p.x - 755.0).abs() < 5.0 && (p.y - 1112.0).abs() < 5.0);
/// approx::assert_relative_eq!(p.z, 50.0);
/// let [lon, lat, alt] = frame.to_geodetic(p)?;
/// approx::assert_relative_eq!(lon, 8.51, epsilon = 1e-12);
/// approx::assert_relative_eq!(lat, 47.41, epsilon = 1e-12);
/// approx::assert_relative_eq!(alt, 450.0);
/// # Ok::<(), dastar_grid::geo::GeoError>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct GeoFrame {
    lon_deg: f64,
    lat_deg: f64,
    alt_m: f64,
    datum: VerticalDatum,
    tm: TransverseMercator,
}

/// Newton steps of the inverse projection stop when the position is this close, metres.
const INVERSE_TOLERANCE_M: f64 = 1e-7;
/// The inverse projection gives up after this many Newton steps.
const INVERSE_STEPS: usize = 12;
/// Finite-difference step of the inverse projection's Jacobian, degrees (about 1 cm).
const JACOBIAN_STEP_DEG: f64 = 1e-7;

impl GeoFrame {
    /// The frame whose local origin is `(lon_deg, lat_deg)` at `alt_m` metres above mean sea
    /// level.
    ///
    /// # Errors
    /// [`GeoError::LonLatOutOfRange`] for an origin that is not WGS84 degrees;
    /// [`GeoError::NonFinite`] for a NaN or infinite altitude.
    pub fn new(lon_deg: f64, lat_deg: f64, alt_m: f64) -> Result<Self> {
        let tm = TransverseMercator::new(lon_deg, lat_deg).map_err(lonlat_error)?;
        if !alt_m.is_finite() {
            return Err(GeoError::NonFinite {
                what: "origin (lon, lat, alt)",
                x: lon_deg,
                y: lat_deg,
                z: alt_m,
            });
        }
        Ok(Self {
            lon_deg,
            lat_deg,
            alt_m,
            datum: VerticalDatum::Amsl,
            tm,
        })
    }

    /// The same frame with its altitudes measured from `datum`.
    #[must_use]
    pub fn with_datum(mut self, datum: VerticalDatum) -> Self {
        self.datum = datum;
        self
    }

    /// The origin's longitude, degrees.
    pub fn lon_deg(&self) -> f64 {
        self.lon_deg
    }

    /// The origin's latitude, degrees.
    pub fn lat_deg(&self) -> f64 {
        self.lat_deg
    }

    /// The origin's altitude, metres in [`Self::datum`]: local `z = 0`.
    pub fn alt_m(&self) -> f64 {
        self.alt_m
    }

    /// The surface altitudes are measured from.
    pub fn datum(&self) -> VerticalDatum {
        self.datum
    }

    /// The projection of the horizontal axes.
    pub fn projection(&self) -> &TransverseMercator {
        &self.tm
    }

    /// Local `(x east, y north)` metres of `(lon, lat)` degrees.
    ///
    /// # Errors
    /// [`GeoError::LonLatOutOfRange`] for a point that is not WGS84 degrees or lies more than 90°
    /// of longitude from the origin.
    pub fn to_local_xy(&self, lon_deg: f64, lat_deg: f64) -> Result<[f64; 2]> {
        self.tm.project(lon_deg, lat_deg).map_err(lonlat_error)
    }

    /// The local point of `(lon, lat)` degrees at `alt_m` metres in the frame's datum.
    ///
    /// # Errors
    /// As [`Self::to_local_xy`], and [`GeoError::NonFinite`] for a NaN or infinite altitude.
    pub fn to_local(&self, lon_deg: f64, lat_deg: f64, alt_m: f64) -> Result<Point3<f64>> {
        let [x, y] = self.to_local_xy(lon_deg, lat_deg)?;
        if !alt_m.is_finite() {
            return Err(GeoError::NonFinite {
                what: "altitude of (lon, lat, alt)",
                x: lon_deg,
                y: lat_deg,
                z: alt_m,
            });
        }
        Ok(Point3::new(x, y, alt_m - self.alt_m))
    }

    /// `(lon, lat)` degrees of the local `(x, y)` metres: the inverse projection, by Newton's
    /// method on the forward one (so both directions are the same projection), to 10⁻⁷ m.
    ///
    /// # Errors
    /// [`GeoError::NonFinite`] for a NaN or infinite coordinate; [`GeoError::TooFarFromOrigin`]
    /// when the point is beyond the projection's reach (thousands of kilometres away).
    pub fn to_lonlat(&self, x_m: f64, y_m: f64) -> Result<[f64; 2]> {
        if !(x_m.is_finite() && y_m.is_finite()) {
            return Err(GeoError::NonFinite {
                what: "local point",
                x: x_m,
                y: y_m,
                z: 0.0,
            });
        }
        let far = GeoError::TooFarFromOrigin { x: x_m, y: y_m };
        // First guess from a sphere of the mean radius, then Newton with a forward-difference
        // Jacobian: the projection is smooth, so a few steps reach rounding.
        let mut lat = (self.lat_deg + (y_m / 111_132.0)).clamp(-89.999, 89.999);
        let mut lon = self.lon_deg + x_m / (111_320.0 * lat.to_radians().cos());
        for _ in 0..INVERSE_STEPS {
            let [px, py] = self.tm.project(wrap(lon), lat).map_err(|_| far.clone())?;
            let (rx, ry) = (px - x_m, py - y_m);
            if rx.hypot(ry) < INVERSE_TOLERANCE_M {
                return Ok([wrap(lon), lat]);
            }
            let h = JACOBIAN_STEP_DEG;
            let [ax, ay] = self
                .tm
                .project(wrap(lon + h), lat)
                .map_err(|_| far.clone())?;
            let lat_h = if lat + h > 90.0 { lat - h } else { lat + h };
            let [bx, by] = self.tm.project(wrap(lon), lat_h).map_err(|_| far.clone())?;
            let (j11, j21) = ((ax - px) / h, (ay - py) / h);
            let (j12, j22) = ((bx - px) / (lat_h - lat), (by - py) / (lat_h - lat));
            let det = j11 * j22 - j12 * j21;
            if !det.is_finite() || det.abs() < 1e-12 {
                return Err(far);
            }
            lon -= (j22 * rx - j12 * ry) / det;
            lat = (lat - (j11 * ry - j21 * rx) / det).clamp(-90.0, 90.0);
        }
        Err(far)
    }

    /// `[lon, lat, alt]` (degrees, degrees, metres in the frame's datum) of a local point.
    ///
    /// # Errors
    /// As [`Self::to_lonlat`], and [`GeoError::NonFinite`] for a NaN or infinite `z`.
    pub fn to_geodetic(&self, p: Point3<f64>) -> Result<[f64; 3]> {
        if !p.z.is_finite() {
            return Err(GeoError::NonFinite {
                what: "local point",
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
        let [lon, lat] = self.to_lonlat(p.x, p.y)?;
        Ok([lon, lat, p.z + self.alt_m])
    }

    /// [`Self::to_local`] of every `[lon, lat, alt]`.
    ///
    /// # Errors
    /// The first point's error, as [`Self::to_local`].
    pub fn to_local_many(&self, lonlatalt: &[[f64; 3]]) -> Result<Vec<Point3<f64>>> {
        lonlatalt
            .iter()
            .map(|&[lon, lat, alt]| self.to_local(lon, lat, alt))
            .collect()
    }

    /// [`Self::to_geodetic`] of every local point.
    ///
    /// # Errors
    /// The first point's error, as [`Self::to_geodetic`].
    pub fn to_geodetic_many(&self, points: &[Point3<f64>]) -> Result<Vec<[f64; 3]>> {
        points.iter().map(|&p| self.to_geodetic(p)).collect()
    }
}

/// `d` degrees of longitude wrapped into `[-180, 180]`.
fn wrap(d: f64) -> f64 {
    if d > 180.0 {
        d - 360.0
    } else if d < -180.0 {
        d + 360.0
    } else {
        d
    }
}

/// The projection's range error as a [`GeoError`].
pub(super) fn lonlat_error(e: FootprintError) -> GeoError {
    match e {
        FootprintError::LonLatOutOfRange { what, lon, lat } => {
            GeoError::LonLatOutOfRange { what, lon, lat }
        }
        other => GeoError::UnsupportedDem {
            path: String::new(),
            reason: other.to_string(),
        },
    }
}
