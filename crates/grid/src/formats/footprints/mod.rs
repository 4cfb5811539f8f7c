//! Building footprints from `GeoJSON`: `Polygon` and `MultiPolygon` features (holes included)
//! extruded from the ground `z = 0` to a height, rasterised conservatively.
//!
//! A feature's height is its `height_key` property (default `height`, metres), else its
//! `building:levels` × [`METRES_PER_LEVEL`], else the caller's default; numbers and numeric
//! strings (`"12"`, `"12.5 m"`) are accepted. Coordinates are local metres (x east, y north),
//! or WGS84 longitude/latitude when the caller gives an origin: they are then projected to
//! metres by a transverse Mercator centred on the origin ([`TransverseMercator`]).
//!
//! Every cell whose open box meets a prism's interior is occupied: a ring edge passing through
//! the cell's square, or the cell's centre inside the polygon, marks it (see `raster`), and a
//! hole frees exactly the cells that lie wholly inside it. As in [`crate::Scene::voxelize`], a
//! coordinate within 10⁻⁹ cells (relative) of a cell boundary is taken to lie on it. Certify against the prisms or this
//! grid, never against anything smaller.
//!
//! The grid's min corner is the caller's `origin`, else the footprints' min x and y at z = 0;
//! its size the caller's `shape`, else enough cells to hold every footprint and the tallest
//! height.
//!
//! ```
//! use dastar_grid::formats::footprints::{Footprint, rasterize_footprints};
//!
//! // A 10 m × 6 m building, 9 m tall, with a 2 m × 2 m courtyard, at 1 m cells.
//! let outer = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0], [0.0, 0.0]];
//! let hole = vec![[4.0, 2.0], [4.0, 4.0], [6.0, 4.0], [6.0, 2.0], [4.0, 2.0]];
//! let building = Footprint { rings: vec![outer, hole], height_m: 9.0 };
//! let grid = rasterize_footprints(&[building], 1.0, None, None)?;
//! assert_eq!(grid.dims(), [10, 6, 9]);
//! assert_eq!(grid.occupied_count(), (60 - 4) * 9);
//! # Ok::<(), dastar_grid::GridError>(())
//! ```

mod raster;
mod tmerc;

use std::io::BufReader;
use std::path::Path;

pub use tmerc::TransverseMercator;

use crate::formats::MapOptions;
use crate::{GridError, Result, VoxelGrid};

/// Height of one storey, metres, for `building:levels`.
pub const METRES_PER_LEVEL: f64 = 3.0;

/// What can be wrong with a footprint file or footprint.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FootprintError {
    /// The file is not valid `GeoJSON`.
    #[error("{path}: invalid GeoJSON: {message}")]
    Json {
        /// The file.
        path: String,
        /// The parser's message.
        message: String,
    },
    /// A feature's geometry is not a polygon or multipolygon.
    #[error("{path}: feature {feature} is a {geometry}, not a Polygon or MultiPolygon")]
    NotPolygon {
        /// The file, or `<memory>`.
        path: String,
        /// The feature, 0-based.
        feature: usize,
        /// Its geometry type (`Point`, `LineString`, `null`…).
        geometry: String,
    },
    /// A ring has fewer than 3 distinct points or a non-finite coordinate.
    #[error("{path}: feature {feature}, ring {ring}: {reason}")]
    BadRing {
        /// The file, or `<memory>`.
        path: String,
        /// The feature, 0-based.
        feature: usize,
        /// The ring of the feature, 0-based over its polygons (outer rings and holes).
        ring: usize,
        /// What was wrong, with the value.
        reason: String,
    },
    /// A ring crosses or touches itself.
    #[error("{path}: feature {feature}, ring {ring} intersects itself at ({x}, {y}) m")]
    SelfIntersecting {
        /// The file, or `<memory>`.
        path: String,
        /// The feature, 0-based.
        feature: usize,
        /// The ring of the feature, 0-based over its polygons.
        ring: usize,
        /// Where, local x in metres.
        x: f64,
        /// Where, local y in metres.
        y: f64,
    },
    /// A feature has no height and the caller set no default.
    #[error(
        "{path}: feature {feature} has neither a {key:?} nor a \"building:levels\" property, and no default height was given"
    )]
    MissingHeight {
        /// The file, or `<memory>`.
        path: String,
        /// The feature, 0-based.
        feature: usize,
        /// The height property looked for.
        key: String,
    },
    /// A height is not a positive finite number of metres.
    #[error("{path}: feature {feature}: {key} must be a positive finite number, got {value}")]
    BadHeight {
        /// The file, or `<memory>`.
        path: String,
        /// The feature, 0-based (`None` for the caller's default).
        feature: String,
        /// The property (or `default_height_m`).
        key: String,
        /// The value as written.
        value: String,
    },
    /// A longitude/latitude is not valid WGS84 degrees, or too far from the origin.
    #[error("{what} (lon {lon}, lat {lat}) is outside the valid range (|lon| ≤ 180°, |lat| ≤ 90°)")]
    LonLatOutOfRange {
        /// Which coordinate.
        what: String,
        /// Longitude, degrees.
        lon: f64,
        /// Latitude, degrees.
        lat: f64,
    },
    /// The file holds no footprints and no `origin` and `shape` say where the grid is.
    #[error("{path}: no footprints, so no extent (give origin and shape)")]
    NoFootprints {
        /// The file, or `<memory>`.
        path: String,
    },
    /// No resolution was given; footprints have none of their own.
    #[error("{path}: footprints need a resolution (metres per cell)")]
    NoResolution {
        /// The file.
        path: String,
    },
}

impl FootprintError {
    /// Whether the error is in the data (the file's content), not in the caller's settings.
    pub fn is_format_error(&self) -> bool {
        match self {
            Self::NoResolution { .. } => false,
            Self::BadHeight { feature, .. } => feature != "default",
            Self::LonLatOutOfRange { what, .. } => what != "origin_lonlat",
            _ => true,
        }
    }
}

/// One building: its polygon (outer ring, then holes; each ring closed, local metres) and its
/// height above `z = 0`, metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    /// The outer ring, then its holes: `[x, y]` metres, first point repeated last.
    pub rings: Vec<Vec<[f64; 2]>>,
    /// Height of the roof above the ground `z = 0`, metres.
    pub height_m: f64,
}

/// Rasterises `footprints` (extruded from `z = 0` to their heights) at `resolution_m` onto the
/// grid at `origin` of `shape` cells, each defaulting to the footprints' extent (see the
/// [module docs](self)). The rings are used as given (see [`read_footprints`] for the checks).
///
/// # Errors
/// [`FootprintError::NoFootprints`] with neither footprints nor origin and shape;
/// [`GridError::InvalidResolution`], [`GridError::NonFinitePoint`] and
/// [`GridError::TooManyCells`] (checked before allocating).
pub fn rasterize_footprints(
    footprints: &[Footprint],
    resolution_m: f64,
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
) -> Result<VoxelGrid> {
    rasterize_in("<memory>", footprints, resolution_m, origin, shape)
}

fn rasterize_in(
    path: &str,
    footprints: &[Footprint],
    resolution_m: f64,
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
) -> Result<VoxelGrid> {
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(GridError::InvalidResolution {
            value: resolution_m,
        });
    }
    let mut lo = [f64::INFINITY, f64::INFINITY, 0.0];
    let mut hi = [f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0];
    for f in footprints {
        for p in f.rings.iter().take(1).flatten() {
            for a in 0..2 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        hi[2] = hi[2].max(f.height_m);
    }
    // Without caller bounds the data give them, so there must be some.
    if footprints.is_empty() && (origin.is_none() || shape.is_none()) {
        return Err(FootprintError::NoFootprints {
            path: path.to_owned(),
        }
        .into());
    }
    let mut grid = crate::formats::grid_over_data(origin, shape, lo, hi, resolution_m)?;
    let o = grid.origin();
    let [nx, ny, nz] = grid.dims();
    for f in footprints {
        let Some((k0, k1)) = height_cells(
            (0.0 - o.z) / resolution_m,
            (f.height_m - o.z) / resolution_m,
            nz,
        ) else {
            continue;
        };
        let rings: Vec<Vec<[f64; 2]>> = f
            .rings
            .iter()
            .map(|r| {
                r.iter()
                    // Snapped as box faces are: an edge on a cell boundary, give or take a
                    // rounding of the projection, marks no cell beyond it.
                    .map(|p| {
                        [
                            snap((p[0] - o.x) / resolution_m),
                            snap((p[1] - o.y) / resolution_m),
                        ]
                    })
                    .collect()
            })
            .collect();
        raster::rasterize(&rings, nx, ny, |j, i0, i1| {
            for k in k0..=k1 {
                let row = nx as usize * (j as usize + ny as usize * k as usize);
                grid.fill_flat_range(row + i0 as usize, (i1 - i0) as usize + 1, true);
            }
        });
    }
    Ok(grid)
}

/// `x`, or the whole number it lies within 10⁻⁹ cells (relative) of, as [`crate::Scene`] snaps
/// box faces: a 9 m roof at 0.3 m cells is 30 cells, not 30.000000000000004.
fn snap(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() <= 1e-9 * x.abs().max(1.0) {
        r
    } else {
        x
    }
}

/// Layers `k < nz` whose open interval `(k, k+1)` meets `(lo, hi)` (cells).
fn height_cells(lo: f64, hi: f64, nz: u32) -> Option<(u32, u32)> {
    let (lo, hi) = (snap(lo), snap(hi));
    let first = lo.floor().max(0.0);
    let last = (hi.ceil() - 1.0).min(f64::from(nz) - 1.0);
    (lo < hi && first <= last).then_some((first as u32, last as u32))
}

/// Reads the `GeoJSON` file `path` (a `FeatureCollection`, streamed feature by feature, or one
/// `Feature`) and rasterises its footprints with `opts.resolution`, `opts.origin`,
/// `opts.shape`, `opts.origin_lonlat`, `opts.height_key` and `opts.default_height_m`.
///
/// # Errors
/// [`FootprintError::NoResolution`], [`FootprintError::Json`], [`FootprintError::NotPolygon`],
/// [`FootprintError::BadRing`], [`FootprintError::SelfIntersecting`],
/// [`FootprintError::MissingHeight`], [`FootprintError::BadHeight`],
/// [`FootprintError::LonLatOutOfRange`], and as [`rasterize_footprints`]; [`GridError::Io`] when
/// the file cannot be read.
pub fn read_footprints(path: &Path, opts: &MapOptions) -> Result<VoxelGrid> {
    let name = path.display().to_string();
    let Some(resolution) = opts.resolution else {
        return Err(FootprintError::NoResolution { path: name }.into());
    };
    let footprints = load_footprints(path, opts)?;
    // `Into` takes `MapOptions`' own field types (arrays or points) as they are.
    #[allow(clippy::useless_conversion)]
    let (origin, shape) = (opts.origin.map(Into::into), opts.shape.map(Into::into));
    rasterize_in(&name, &footprints, resolution, origin, shape)
}

/// The checked footprints of the `GeoJSON` file `path`, in local metres.
pub fn load_footprints(path: &Path, opts: &MapOptions) -> Result<Vec<Footprint>> {
    let name = path.display().to_string();
    let ctx = Context::new(&name, opts)?;
    let json = |e: geojson::Error| FootprintError::Json {
        path: name.clone(),
        message: e.to_string(),
    };
    let open = || {
        std::fs::File::open(path).map_err(|source| GridError::Io {
            path: path.to_path_buf(),
            source,
        })
    };
    let mut out = Vec::new();
    let mut features = geojson::FeatureReader::from_reader(BufReader::new(open()?)).features();
    match features.next() {
        Some(Err(first)) => {
            // Not a FeatureCollection: a single Feature, or not GeoJSON at all.
            let whole = geojson::GeoJson::from_reader(BufReader::new(open()?));
            match whole {
                Ok(geojson::GeoJson::Feature(f)) => ctx.add(&mut out, 0, &f)?,
                Ok(geojson::GeoJson::Geometry(g)) => {
                    return Err(FootprintError::NotPolygon {
                        path: name,
                        feature: 0,
                        geometry: format!(
                            "bare {} geometry (no Feature, so no height)",
                            g.value.type_name()
                        ),
                    }
                    .into());
                }
                Ok(geojson::GeoJson::FeatureCollection(_)) | Err(_) => {
                    return Err(json(first).into());
                }
            }
        }
        Some(Ok(f)) => {
            ctx.add(&mut out, 0, &f)?;
            for (n, f) in features.enumerate() {
                ctx.add(&mut out, n + 1, &f.map_err(json)?)?;
            }
        }
        None => {}
    }
    Ok(out)
}

/// How features become footprints.
struct Context<'a> {
    path: &'a str,
    opts: &'a MapOptions,
    projection: Option<TransverseMercator>,
}

impl<'a> Context<'a> {
    fn new(path: &'a str, opts: &'a MapOptions) -> Result<Self> {
        let projection = opts
            .origin_lonlat
            .map(|(lon, lat)| TransverseMercator::new(lon, lat))
            .transpose()?;
        if let Some(h) = opts.default_height_m
            && !(h.is_finite() && h > 0.0)
        {
            return Err(FootprintError::BadHeight {
                path: path.to_owned(),
                feature: "default".to_owned(),
                key: "default_height_m".to_owned(),
                value: h.to_string(),
            }
            .into());
        }
        Ok(Self {
            path,
            opts,
            projection,
        })
    }

    /// Appends the footprints of feature `n`.
    fn add(&self, out: &mut Vec<Footprint>, n: usize, f: &geojson::Feature) -> Result<()> {
        let polygons: Vec<&geojson::PolygonType> = match f.geometry.as_ref().map(|g| &g.value) {
            Some(geojson::GeometryValue::Polygon { coordinates }) => vec![coordinates],
            Some(geojson::GeometryValue::MultiPolygon { coordinates }) => {
                coordinates.iter().collect()
            }
            other => {
                return Err(FootprintError::NotPolygon {
                    path: self.path.to_owned(),
                    feature: n,
                    geometry: other
                        .map_or_else(|| "null geometry".to_owned(), |v| v.type_name().to_owned()),
                }
                .into());
            }
        };
        let height_m = self.height(n, f)?;
        let mut ring_no = 0;
        for polygon in polygons {
            let mut rings = Vec::with_capacity(polygon.len());
            for ring in polygon {
                rings.push(self.ring(n, ring_no, ring)?);
                ring_no += 1;
            }
            if !rings.is_empty() {
                out.push(Footprint { rings, height_m });
            }
        }
        Ok(())
    }

    /// The closed ring in local metres, consecutive repeats dropped, checked.
    fn ring(
        &self,
        feature: usize,
        ring: usize,
        positions: &[geojson::Position],
    ) -> Result<Vec<[f64; 2]>> {
        let bad = |reason: String| FootprintError::BadRing {
            path: self.path.to_owned(),
            feature,
            ring,
            reason,
        };
        let mut pts: Vec<[f64; 2]> = Vec::with_capacity(positions.len() + 1);
        for p in positions {
            if p.len() < 2 {
                return Err(bad(format!("a position has {} coordinates, needs 2", p.len())).into());
            }
            let (x, y) = (p[0], p[1]);
            let q = match &self.projection {
                Some(tm) => tm.project(x, y)?,
                None if x.is_finite() && y.is_finite() => [x, y],
                None => return Err(bad(format!("coordinate ({x}, {y}) is not finite")).into()),
            };
            if pts.last() != Some(&q) {
                pts.push(q);
            }
        }
        if pts.len() > 1 && pts.first() == pts.last() {
            pts.pop();
        }
        if pts.len() < 3 {
            return Err(bad(format!(
                "{} distinct points; a ring needs at least 3",
                pts.len()
            ))
            .into());
        }
        pts.push(pts[0]);
        if let Some([x, y]) = raster::self_intersection(&pts) {
            return Err(FootprintError::SelfIntersecting {
                path: self.path.to_owned(),
                feature,
                ring,
                x,
                y,
            }
            .into());
        }
        Ok(pts)
    }

    /// The feature's height: `height_key`, else `building:levels` × 3 m, else the default.
    fn height(&self, n: usize, f: &geojson::Feature) -> Result<f64> {
        let key = &self.opts.height_key;
        let value = |k: &str| {
            f.properties
                .as_ref()
                .and_then(|p| p.get(k))
                .filter(|v| !v.is_null())
        };
        let parse = |k: &str, v: &geojson::JsonValue| -> Result<f64> {
            let number = match v {
                geojson::JsonValue::Number(x) => x.as_f64(),
                geojson::JsonValue::String(s) => {
                    let s = s.trim();
                    s.strip_suffix('m').unwrap_or(s).trim().parse::<f64>().ok()
                }
                _ => None,
            };
            match number {
                Some(h) if h.is_finite() && h > 0.0 => Ok(h),
                _ => Err(FootprintError::BadHeight {
                    path: self.path.to_owned(),
                    feature: n.to_string(),
                    key: k.to_owned(),
                    value: v.to_string(),
                }
                .into()),
            }
        };
        if let Some(v) = value(key) {
            return parse(key, v);
        }
        if let Some(v) = value("building:levels") {
            return Ok(parse("building:levels", v)? * METRES_PER_LEVEL);
        }
        self.opts.default_height_m.ok_or_else(|| {
            FootprintError::MissingHeight {
                path: self.path.to_owned(),
                feature: n,
                key: key.clone(),
            }
            .into()
        })
    }
}

#[cfg(test)]
// Tests may unwrap: a panic is the failure report (house rules).
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use std::io::Write;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("dastar-footprints-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::File::create(&path)
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
        path
    }

    fn opts(resolution: f64) -> MapOptions {
        MapOptions {
            resolution: Some(resolution),
            ..MapOptions::default()
        }
    }

    const SQUARE: &str = r#"{"type":"Polygon","coordinates":[[[0,0],[4,0],[4,4],[0,4],[0,0]]]}"#;

    fn collection(features: &[(&str, &str)]) -> String {
        let f: Vec<String> = features
            .iter()
            .map(|(g, p)| format!(r#"{{"type":"Feature","geometry":{g},"properties":{p}}}"#))
            .collect();
        format!(
            r#"{{"type":"FeatureCollection","features":[{}]}}"#,
            f.join(",")
        )
    }

    #[test]
    fn heights_from_height_levels_or_default() {
        let text = collection(&[
            (SQUARE, r#"{"height": 6}"#),
            (
                r#"{"type":"Polygon","coordinates":[[[10,0],[12,0],[12,2],[10,2],[10,0]]]}"#,
                r#"{"building:levels": "4"}"#,
            ),
        ]);
        let grid = read_footprints(&write("h.geojson", &text), &opts(1.0)).unwrap();
        assert_eq!(grid.dims(), [12, 4, 12]);
        assert_eq!(grid.occupied_count(), 16 * 6 + 4 * 12);
        let text = collection(&[(SQUARE, r#"{"name": "x"}"#)]);
        let path = write("d.geojson", &text);
        let err = read_footprints(&path, &opts(1.0)).unwrap_err();
        assert!(
            matches!(
                err,
                GridError::Footprint(FootprintError::MissingHeight { feature: 0, .. })
            ),
            "{err}"
        );
        let with_default = MapOptions {
            default_height_m: Some(2.5),
            ..opts(0.5)
        };
        let grid = read_footprints(&path, &with_default).unwrap();
        assert_eq!(grid.occupied_count(), 8 * 8 * 5);
    }

    #[test]
    fn bad_features_are_typed_errors() {
        let cases = [
            (
                collection(&[(r#"{"type":"Point","coordinates":[1,2]}"#, r#"{"height":3}"#)]),
                "NotPolygon",
            ),
            (collection(&[("null", r#"{"height":3}"#)]), "NotPolygon"),
            (
                collection(&[(
                    r#"{"type":"Polygon","coordinates":[[[0,0],[2,2],[2,0],[0,2],[0,0]]]}"#,
                    r#"{"height":3}"#,
                )]),
                "SelfIntersecting",
            ),
            (collection(&[(SQUARE, r#"{"height":-3}"#)]), "BadHeight"),
            (collection(&[(SQUARE, r#"{"height":"tall"}"#)]), "BadHeight"),
            (
                collection(&[(
                    r#"{"type":"Polygon","coordinates":[[[0,0],[2,2],[0,0]]]}"#,
                    r#"{"height":3}"#,
                )]),
                "BadRing",
            ),
            (
                r#"{"type":"FeatureCollection","features":[{"type":"Feat"#.to_owned(),
                "Json",
            ),
            ("not json at all".to_owned(), "Json"),
        ];
        for (n, (text, want)) in cases.iter().enumerate() {
            let err =
                read_footprints(&write(&format!("bad{n}.geojson"), text), &opts(1.0)).unwrap_err();
            assert!(format!("{err:?}").contains(want), "case {n}: {err:?}");
        }
        let lonlat = MapOptions {
            origin_lonlat: Some((13.4, 52.5)),
            ..opts(1.0)
        };
        let far = collection(&[(
            r#"{"type":"Polygon","coordinates":[[[13.4,52.5],[13.5,52.5],[13.5,95.0],[13.4,52.5]]]}"#,
            r#"{"height":3}"#,
        )]);
        let err = read_footprints(&write("far.geojson", &far), &lonlat).unwrap_err();
        assert!(
            matches!(
                err,
                GridError::Footprint(FootprintError::LonLatOutOfRange { .. })
            ),
            "{err}"
        );
        let bad_origin = MapOptions {
            origin_lonlat: Some((200.0, 0.0)),
            ..opts(1.0)
        };
        let err = read_footprints(
            &write("ok.geojson", &collection(&[(SQUARE, r#"{"height":3}"#)])),
            &bad_origin,
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                GridError::Footprint(FootprintError::LonLatOutOfRange { .. })
            ),
            "{err}"
        );
        let err =
            read_footprints(&write("ok2.geojson", SQUARE), &MapOptions::default()).unwrap_err();
        assert!(
            matches!(
                err,
                GridError::Footprint(FootprintError::NoResolution { .. })
            ),
            "{err}"
        );
    }

    #[test]
    fn single_feature_and_multipolygon_with_hole() {
        let text = r#"{"type":"Feature","properties":{"height":2},"geometry":{"type":"MultiPolygon",
            "coordinates":[[[[0,0],[6,0],[6,6],[0,6],[0,0]],[[2,2],[2,4],[4,4],[4,2],[2,2]]],
                           [[[8,0],[9,0],[9,1],[8,1],[8,0]]]]}}"#;
        let grid = read_footprints(&write("one.geojson", text), &opts(1.0)).unwrap();
        assert_eq!(grid.dims(), [9, 6, 2]);
        assert_eq!(grid.occupied_count(), (36 - 4 + 1) * 2);
        assert!(!grid.is_occupied(crate::GridIndex::new(2, 2, 0)));
        assert!(!grid.is_occupied(crate::GridIndex::new(3, 3, 1)));
    }
}
