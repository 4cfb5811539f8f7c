//! [`Dem`]: a grid of terrain heights with its georeference, and how heights are sampled.

use std::path::Path;

use super::{GeoError, Result, frame::lonlat_error};
use crate::formats::footprints::TransverseMercator;

/// The most pixels a DEM may declare (2³⁰, 4 GiB of `f32` heights): a larger declaration is
/// refused before anything is allocated.
pub const MAX_DEM_PIXELS: u64 = 1 << 30;

/// UTM's scale on the central meridian.
const UTM_K0: f64 = 0.9996;
/// UTM's false easting, metres.
const UTM_FALSE_EASTING: f64 = 500_000.0;
/// UTM's false northing in the southern hemisphere, metres.
const UTM_FALSE_NORTHING_SOUTH: f64 = 10_000_000.0;

/// The horizontal coordinates a DEM's pixels are laid out in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DemCrs {
    /// WGS84 longitude and latitude, degrees (EPSG:4326).
    Wgs84,
    /// A UTM zone on WGS84, easting and northing in metres (EPSG:326zz north, 327zz south).
    Utm {
        /// The zone, 1 to 60.
        zone: u8,
        /// Northern hemisphere (false northing 0) or southern (10 000 km).
        north: bool,
    },
}

impl DemCrs {
    /// The EPSG code: 4326, 326zz or 327zz.
    pub fn epsg(self) -> u32 {
        match self {
            Self::Wgs84 => 4326,
            Self::Utm { zone, north: true } => 32600 + u32::from(zone),
            Self::Utm { zone, north: false } => 32700 + u32::from(zone),
        }
    }

    /// The coordinate system of an EPSG code this module supports.
    pub fn from_epsg(code: u32) -> Option<Self> {
        match code {
            4326 => Some(Self::Wgs84),
            32601..=32660 => Some(Self::Utm {
                zone: (code - 32600) as u8,
                north: true,
            }),
            32701..=32760 => Some(Self::Utm {
                zone: (code - 32700) as u8,
                north: false,
            }),
            _ => None,
        }
    }
}

/// Settings for reading a DEM.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DemOptions {
    /// The height, metres, that replaces every void (no-data pixel). Default `None`: voids are
    /// kept, and sampling a height that needs one is [`GeoError::Void`], so a hole in the data
    /// never becomes flat ground at sea level without the caller saying so.
    pub void_fill_m: Option<f64>,
}

/// A digital elevation model: heights on a regular grid of pixels, row 0 the northern edge.
///
/// Heights are held as `f32` (0.5 mm steps at 8 km; DEM sources are 16-bit integers or `f32`).
/// Pixel `(column, row)` has its height at its centre, `first_centre + (column · dx, −row · dy)`
/// in the DEM's [`DemCrs`]. Between centres the surface is the bilinear interpolation of the four
/// surrounding heights, so a sample at a centre returns that pixel's height exactly. Within the
/// outer half pixel of a raster whose pixels are areas (GeoTIFF's default `PixelIsArea`) the
/// surface keeps the edge heights; beyond it is [`GeoError::OutsideDem`]. Voids are `NaN`
/// (unless [`DemOptions::void_fill_m`] filled them) and any sample that needs one is
/// [`GeoError::Void`].
///
/// ```
/// use dastar_grid::geo::{Dem, DemCrs};
///
/// // 3 × 2 pixels of 0.001°, the north-west centre at (8.0, 47.001).
/// let dem = Dem::from_heights(3, 2, vec![400.0, 410.0, 420.0, 500.0, 510.0, 520.0],
///     DemCrs::Wgs84, [8.0, 47.001], [0.001, 0.001], false)?;
/// approx::assert_relative_eq!(dem.height_at_lonlat(8.001, 47.001)?, 410.0, epsilon = 1e-6);
/// approx::assert_relative_eq!(dem.height_at_lonlat(8.0005, 47.0005)?, 455.0, epsilon = 1e-6);
/// assert!(dem.height_at_lonlat(8.01, 47.0).is_err());
/// # Ok::<(), dastar_grid::geo::GeoError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Dem {
    width: u32,
    height: u32,
    heights: Vec<f32>,
    crs: DemCrs,
    first_centre: [f64; 2],
    pixel_size: [f64; 2],
    /// Whether pixels are areas (a half-pixel border beyond the outer centres is covered).
    area: bool,
    /// The UTM projection (scale 1, origin on the zone's meridian at the equator).
    utm: Option<TransverseMercator>,
}

impl Dem {
    /// A DEM of `width × height` heights, row-major from the north-west pixel, `NaN` for voids.
    ///
    /// `first_centre` is the centre of pixel `(0, 0)` and `pixel_size` the positive `(dx, dy)`
    /// spacing of centres, both in `crs` units (degrees or metres); rows go south. `area` says
    /// whether pixels are areas (the half-pixel border beyond the outer centres is part of the
    /// DEM) or points.
    ///
    /// # Errors
    /// [`GeoError::DemTooLarge`] past [`MAX_DEM_PIXELS`]; [`GeoError::UnsupportedDem`] for an
    /// empty raster, a `heights` of the wrong length, a spacing that is not positive and finite
    /// or a first centre that is not finite.
    pub fn from_heights(
        width: u32,
        height: u32,
        heights: Vec<f32>,
        crs: DemCrs,
        first_centre: [f64; 2],
        pixel_size: [f64; 2],
        area: bool,
    ) -> Result<Self> {
        check_size("<memory>", u64::from(width), u64::from(height))?;
        let bad = |reason: String| GeoError::UnsupportedDem {
            path: "<memory>".to_owned(),
            reason,
        };
        if heights.len() as u64 != u64::from(width) * u64::from(height) {
            return Err(bad(format!(
                "{} heights for {width} × {height} pixels",
                heights.len()
            )));
        }
        if !pixel_size.iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(bad(format!(
                "pixel size {pixel_size:?} is not positive and finite"
            )));
        }
        if !first_centre.iter().all(|c| c.is_finite()) {
            return Err(bad(format!(
                "first pixel centre {first_centre:?} is not finite"
            )));
        }
        let utm = match crs {
            DemCrs::Wgs84 => None,
            DemCrs::Utm { zone, .. } => {
                if !(1..=60).contains(&zone) {
                    return Err(bad(format!("UTM zone {zone} is not 1 to 60")));
                }
                let lon0 = -183.0 + 6.0 * f64::from(zone);
                Some(TransverseMercator::new(lon0, 0.0).map_err(lonlat_error)?)
            }
        };
        Ok(Self {
            width,
            height,
            heights,
            crs,
            first_centre,
            pixel_size,
            area,
            utm,
        })
    }

    /// Reads a GeoTIFF (`.tif`, `.tiff`) or SRTM (`.hgt`) DEM, by extension.
    ///
    /// # Errors
    /// As [`super::read_geotiff`] and [`super::read_hgt`]; [`GeoError::UnsupportedDem`] for
    /// another extension.
    pub fn read(path: &Path, options: &DemOptions) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("tif" | "tiff") => super::read_geotiff(path, options),
            Some("hgt") => super::read_hgt(path, options),
            _ => Err(GeoError::UnsupportedDem {
                path: path.display().to_string(),
                reason: "a DEM is a GeoTIFF (.tif, .tiff) or an SRTM tile (.hgt)".to_owned(),
            }),
        }
    }

    /// Columns.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The heights, row-major from the north-west pixel, metres (`NaN` for voids).
    pub fn heights(&self) -> &[f32] {
        &self.heights
    }

    /// The horizontal coordinate system.
    pub fn crs(&self) -> DemCrs {
        self.crs
    }

    /// The centre of pixel `(0, 0)`, in [`Self::crs`] units.
    pub fn first_centre(&self) -> [f64; 2] {
        self.first_centre
    }

    /// The spacing of pixel centres `(dx, dy)`, in [`Self::crs`] units; rows go south.
    pub fn pixel_size(&self) -> [f64; 2] {
        self.pixel_size
    }

    /// Replaces every void with `fill_m` metres.
    pub(super) fn fill_voids(&mut self, fill_m: f64) {
        for h in &mut self.heights {
            if h.is_nan() {
                *h = fill_m as f32;
            }
        }
    }

    /// The DEM coordinates (degrees, or UTM metres) of `(lon, lat)`.
    ///
    /// # Errors
    /// [`GeoError::LonLatOutOfRange`] for a point that is not WGS84 degrees (or more than 90°
    /// from a UTM zone's meridian).
    pub fn crs_of_lonlat(&self, lon_deg: f64, lat_deg: f64) -> Result<[f64; 2]> {
        match (&self.crs, &self.utm) {
            (DemCrs::Utm { north, .. }, Some(tm)) => {
                let [x, y] = tm.project(lon_deg, lat_deg).map_err(lonlat_error)?;
                let false_northing = if *north {
                    0.0
                } else {
                    UTM_FALSE_NORTHING_SOUTH
                };
                Ok([UTM_FALSE_EASTING + UTM_K0 * x, false_northing + UTM_K0 * y])
            }
            _ => {
                if lon_deg.is_finite()
                    && lat_deg.is_finite()
                    && lon_deg.abs() <= 180.0
                    && lat_deg.abs() <= 90.0
                {
                    Ok([lon_deg, lat_deg])
                } else {
                    Err(GeoError::LonLatOutOfRange {
                        what: "DEM query".to_owned(),
                        lon: lon_deg,
                        lat: lat_deg,
                    })
                }
            }
        }
    }

    /// Continuous pixel coordinates `(u, v)` of `(lon, lat)`: `u` columns east of pixel 0's
    /// centre, `v` rows south of it.
    ///
    /// # Errors
    /// As [`Self::crs_of_lonlat`].
    pub fn pixel_of_lonlat(&self, lon_deg: f64, lat_deg: f64) -> Result<[f64; 2]> {
        let [x, y] = self.crs_of_lonlat(lon_deg, lat_deg)?;
        Ok([
            (x - self.first_centre[0]) / self.pixel_size[0],
            (self.first_centre[1] - y) / self.pixel_size[1],
        ])
    }

    /// The terrain height at `(lon, lat)`, metres: the bilinear surface through the pixel
    /// centres (exactly a pixel's height at its centre).
    ///
    /// # Errors
    /// As [`Self::pixel_of_lonlat`]; [`GeoError::OutsideDem`] beyond the DEM;
    /// [`GeoError::Void`] where one of the surrounding pixels is a void.
    pub fn height_at_lonlat(&self, lon_deg: f64, lat_deg: f64) -> Result<f64> {
        let [u, v] = self.pixel_of_lonlat(lon_deg, lat_deg)?;
        self.height_at_pixel(u, v, [lon_deg, lat_deg])
    }

    /// The bilinear height at continuous pixel coordinates; `at` is the query's `(lon, lat)`,
    /// for errors.
    pub(super) fn height_at_pixel(&self, u: f64, v: f64, at: [f64; 2]) -> Result<f64> {
        let (u, v) = self.clamp(u, v, at)?;
        let (c0, r0) = (u.floor() as u32, v.floor() as u32);
        let (c1, r1) = ((c0 + 1).min(self.width - 1), (r0 + 1).min(self.height - 1));
        let (fu, fv) = (u - f64::from(c0), v - f64::from(r0));
        let h = |c: u32, r: u32| -> Result<f64> {
            let value = self.heights[(r as usize) * (self.width as usize) + c as usize];
            if value.is_nan() {
                Err(GeoError::Void {
                    column: c,
                    row: r,
                    lon: at[0],
                    lat: at[1],
                })
            } else {
                Ok(f64::from(value))
            }
        };
        // Nodes a zero weight does not need are not read, so a void next to an exact pixel-centre
        // sample does not spoil it.
        let mut sum = 0.0;
        for (c, r, w) in [
            (c0, r0, (1.0 - fu) * (1.0 - fv)),
            (c1, r0, fu * (1.0 - fv)),
            (c0, r1, (1.0 - fu) * fv),
            (c1, r1, fu * fv),
        ] {
            if w != 0.0 {
                sum += w * h(c, r)?;
            }
        }
        Ok(sum)
    }

    /// `(u, v)` clamped into the centres' rectangle, after checking that it lies in the DEM.
    fn clamp(&self, u: f64, v: f64, at: [f64; 2]) -> Result<(f64, f64)> {
        let border = if self.area { 0.5 } else { 0.0 };
        // Rounding of a point exactly on the edge is not "outside".
        let slack = border + 1e-9;
        let (w, h) = (f64::from(self.width - 1), f64::from(self.height - 1));
        let inside = u >= -slack && u <= w + slack && v >= -slack && v <= h + slack;
        if !inside {
            return Err(GeoError::OutsideDem {
                lon: at[0],
                lat: at[1],
                extent: self.extent(),
            });
        }
        Ok((u.clamp(0.0, w), v.clamp(0.0, h)))
    }

    /// The smallest and largest height of the surface over the pixel-coordinate box
    /// `[u0, u1] × [v0, v1]`: exact, because a bilinear surface is linear along each grid line
    /// and on each box edge between grid lines, so its extremes over the box lie at the box's
    /// corners, at the pixel centres inside it, or where its edges cross the grid lines. `at`
    /// gives the query's `(lon, lat)` for an error.
    pub(super) fn range_over_box(
        &self,
        u: [f64; 2],
        v: [f64; 2],
        at: impl Fn() -> [f64; 2],
    ) -> Result<(f64, f64)> {
        if let Some(range) = self.range_in_one_patch(u, v) {
            return Ok(range);
        }
        let at = at();
        let (u0, v0) = self.clamp(u[0], v[0], at)?;
        let (u1, v1) = self.clamp(u[1], v[1], at)?;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut take = |uu: f64, vv: f64| -> Result<()> {
            let h = self.height_at_pixel(uu, vv, at)?;
            lo = lo.min(h);
            hi = hi.max(h);
            Ok(())
        };
        for vv in lines_between(v0, v1) {
            for uu in lines_between(u0, u1) {
                take(uu, vv)?;
            }
        }
        Ok((lo, hi))
    }

    /// [`Self::range_over_box`] for a box inside the centres' rectangle and inside one patch of
    /// four void-free pixels, where the extremes are at the box's corners; `None` for any other.
    #[inline]
    fn range_in_one_patch(&self, u: [f64; 2], v: [f64; 2]) -> Option<(f64, f64)> {
        if !(u[0] >= 0.0 && v[0] >= 0.0) {
            return None;
        }
        // Non-negative, so the casts are the floors.
        let (c, r) = (u[0] as u32, v[0] as u32);
        let (cf, rf) = (f64::from(c), f64::from(r));
        if !(u[1] < cf + 1.0 && v[1] < rf + 1.0) {
            return None;
        }
        let patch = self.patch(c, r)?;
        let height = |fu: f64, fv: f64| {
            (1.0 - fu) * (1.0 - fv) * patch[0]
                + fu * (1.0 - fv) * patch[1]
                + (1.0 - fu) * fv * patch[2]
                + fu * fv * patch[3]
        };
        let (fu0, fu1, fv0, fv1) = (u[0] - cf, u[1] - cf, v[0] - rf, v[1] - rf);
        let h = [
            height(fu0, fv0),
            height(fu1, fv0),
            height(fu0, fv1),
            height(fu1, fv1),
        ];
        Some((
            h[0].min(h[1]).min(h[2]).min(h[3]),
            h[0].max(h[1]).max(h[2]).max(h[3]),
        ))
    }

    /// The heights of pixels `(c, r)`, `(c + 1, r)`, `(c, r + 1)` and `(c + 1, r + 1)`, or `None`
    /// when they reach past the raster or hold a void.
    fn patch(&self, c: u32, r: u32) -> Option<[f64; 4]> {
        if c + 1 >= self.width || r + 1 >= self.height {
            return None;
        }
        let w = self.width as usize;
        let at = r as usize * w + c as usize;
        let p = [
            self.heights[at],
            self.heights[at + 1],
            self.heights[at + w],
            self.heights[at + w + 1],
        ];
        (!p.iter().any(|h| h.is_nan())).then(|| p.map(f64::from))
    }

    /// The DEM's extent for messages.
    fn extent(&self) -> String {
        let border = if self.area { 0.5 } else { 0.0 };
        let [x0, y0] = self.first_centre;
        let [dx, dy] = self.pixel_size;
        let west = x0 - border * dx;
        let east = x0 + (f64::from(self.width - 1) + border) * dx;
        let north = y0 + border * dy;
        let south = y0 - (f64::from(self.height - 1) + border) * dy;
        match self.crs {
            DemCrs::Wgs84 => format!("longitude {west}..{east}, latitude {south}..{north}"),
            crs @ DemCrs::Utm { .. } => format!(
                "EPSG:{} easting {west}..{east} m, northing {south}..{north} m",
                crs.epsg()
            ),
        }
    }
}

/// `a`, `b` and the integers strictly between them (`a ≤ b`): the coordinates at which a
/// bilinear surface's extremes over `[a, b]` may lie.
fn lines_between(a: f64, b: f64) -> impl Iterator<Item = f64> {
    let first = a.floor() as i64 + 1;
    let inner = (first..).map(|k| k as f64).take_while(move |&k| k < b);
    std::iter::once(a).chain(inner).chain((b > a).then_some(b))
}

/// [`GeoError::DemTooLarge`] past [`MAX_DEM_PIXELS`], [`GeoError::UnsupportedDem`] for an empty
/// raster.
pub(super) fn check_size(path: &str, width: u64, height: u64) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(GeoError::UnsupportedDem {
            path: path.to_owned(),
            reason: format!("the raster is {width} × {height} pixels: empty"),
        });
    }
    if width.saturating_mul(height) > MAX_DEM_PIXELS {
        return Err(GeoError::DemTooLarge {
            path: path.to_owned(),
            width,
            height,
            max: MAX_DEM_PIXELS,
        });
    }
    Ok(())
}
