//! WGS84 longitude/latitude to local metres: a transverse Mercator projection centred on an
//! origin (scale 1 on its meridian, the origin at `(0, 0)`), by Krüger's series in the third
//! flattening to order n⁶ (Karney 2011, "Transverse Mercator with an accuracy of a few
//! nanometers", eqs. 6–11 and 35). It is the projection of PROJ's
//! `+proj=tmerc +lat_0=LAT +lon_0=LON +ellps=WGS84`, to well under a millimetre within
//! thousands of kilometres of the central meridian.

use super::FootprintError;

/// WGS84 semi-major axis, metres.
const A: f64 = 6_378_137.0;
/// WGS84 flattening.
const F: f64 = 1.0 / 298.257_223_563;

/// The projection centred on one origin.
#[derive(Clone, Copy, Debug)]
pub struct TransverseMercator {
    lon0: f64,
    /// Northing of the origin's latitude on the central meridian, metres.
    y0: f64,
    /// Rectifying radius `A` of Karney's eq. 14, metres.
    rect: f64,
    alpha: [f64; 6],
    e: f64,
}

/// Checks that `(lon, lat)` are WGS84 degrees: finite, `|lon| ≤ 180`, `|lat| ≤ 90`.
pub(crate) fn check_lonlat(lon: f64, lat: f64, what: &str) -> Result<(), FootprintError> {
    if lon.is_finite() && lat.is_finite() && lon.abs() <= 180.0 && lat.abs() <= 90.0 {
        Ok(())
    } else {
        Err(FootprintError::LonLatOutOfRange {
            what: what.to_owned(),
            lon,
            lat,
        })
    }
}

impl TransverseMercator {
    /// The projection whose origin `(0, 0)` is at `(lon0, lat0)` degrees.
    ///
    /// # Errors
    /// [`FootprintError::LonLatOutOfRange`] unless the origin is valid WGS84 degrees.
    pub fn new(lon0: f64, lat0: f64) -> Result<Self, FootprintError> {
        check_lonlat(lon0, lat0, "origin_lonlat")?;
        let n = F / (2.0 - F);
        let (n2, n3) = (n * n, n * n * n);
        let (n4, n5, n6) = (n2 * n2, n2 * n3, n3 * n3);
        let rect = A / (1.0 + n) * (1.0 + n2 / 4.0 + n4 / 64.0 + n6 / 256.0);
        let alpha = [
            n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0 + 41.0 * n4 / 180.0 - 127.0 * n5 / 288.0
                + 7891.0 * n6 / 37800.0,
            13.0 * n2 / 48.0 - 3.0 * n3 / 5.0 + 557.0 * n4 / 1440.0 + 281.0 * n5 / 630.0
                - 1_983_433.0 * n6 / 1_935_360.0,
            61.0 * n3 / 240.0 - 103.0 * n4 / 140.0
                + 15061.0 * n5 / 26880.0
                + 167_603.0 * n6 / 181_440.0,
            49561.0 * n4 / 161_280.0 - 179.0 * n5 / 168.0 + 6_601_661.0 * n6 / 7_257_600.0,
            34729.0 * n5 / 80640.0 - 3_418_889.0 * n6 / 1_995_840.0,
            212_378_941.0 * n6 / 319_334_400.0,
        ];
        let mut tm = Self {
            lon0,
            y0: 0.0,
            rect,
            alpha,
            e: (F * (2.0 - F)).sqrt(),
        };
        tm.y0 = tm.raw(lon0, lat0)[1];
        Ok(tm)
    }

    /// Local `(east, north)` metres of `(lon, lat)` degrees.
    ///
    /// # Errors
    /// [`FootprintError::LonLatOutOfRange`] unless the point is valid WGS84 degrees no more
    /// than 90° of longitude from the origin (the projection's limit).
    pub fn project(&self, lon: f64, lat: f64) -> Result<[f64; 2], FootprintError> {
        check_lonlat(lon, lat, "coordinate")?;
        let dlon = wrap180(lon - self.lon0);
        if dlon.abs() >= 90.0 {
            return Err(FootprintError::LonLatOutOfRange {
                what: format!(
                    "coordinate (more than 90° of longitude from origin {})",
                    self.lon0
                ),
                lon,
                lat,
            });
        }
        let [x, y] = self.raw(lon, lat);
        Ok([x, y - self.y0])
    }

    /// Easting and northing from the equator on the central meridian, metres.
    fn raw(&self, lon: f64, lat: f64) -> [f64; 2] {
        let lam = wrap180(lon - self.lon0).to_radians();
        let phi = lat.to_radians();
        // Conformal latitude through its tangent (eq. 7–9); at the poles tan φ is huge but finite.
        let tau = phi.tan();
        let sigma = (self.e * (self.e * tau / tau.hypot(1.0)).atanh()).sinh();
        let tau_c = tau * sigma.hypot(1.0) - sigma * tau.hypot(1.0);
        let xi_p = tau_c.atan2(lam.cos());
        let eta_p = (lam.sin() / tau_c.hypot(lam.cos())).asinh();
        let (mut xi, mut eta) = (xi_p, eta_p);
        for (j, a) in self.alpha.iter().enumerate() {
            let k = 2.0 * (j as f64 + 1.0);
            xi += a * (k * xi_p).sin() * (k * eta_p).cosh();
            eta += a * (k * xi_p).cos() * (k * eta_p).sinh();
        }
        [self.rect * eta, self.rect * xi]
    }
}

/// `d` in degrees, wrapped into `(-180, 180]`.
fn wrap180(d: f64) -> f64 {
    let w = d.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn origin_is_zero_and_axes_point_east_and_north() {
        let tm = TransverseMercator::new(13.4, 52.5).unwrap();
        let [x, y] = tm.project(13.4, 52.5).unwrap();
        assert!(x.abs() < 1e-9 && y.abs() < 1e-9);
        let [x, y] = tm.project(13.41, 52.5).unwrap();
        assert!(x > 600.0 && x < 700.0 && y.abs() < 1.0, "{x} {y}");
        let [x, y] = tm.project(13.4, 52.51).unwrap();
        assert!(x.abs() < 1e-9 && y > 1100.0 && y < 1120.0, "{x} {y}");
    }

    #[test]
    fn one_degree_of_latitude_is_the_meridian_arc() {
        // Meridian arc from the equator to 1° N on WGS84: 110 574.389 m (Karney's series, and
        // every geodesy table).
        let tm = TransverseMercator::new(0.0, 0.0).unwrap();
        let [_, y] = tm.project(0.0, 1.0).unwrap();
        assert!((y - 110_574.389).abs() < 0.01, "{y}");
    }

    #[test]
    fn out_of_range_is_an_error() {
        assert!(TransverseMercator::new(181.0, 0.0).is_err());
        assert!(TransverseMercator::new(0.0, f64::NAN).is_err());
        let tm = TransverseMercator::new(0.0, 0.0).unwrap();
        assert!(tm.project(0.0, 91.0).is_err());
        assert!(tm.project(120.0, 10.0).is_err());
        assert!(tm.project(f64::INFINITY, 0.0).is_err());
    }
}
