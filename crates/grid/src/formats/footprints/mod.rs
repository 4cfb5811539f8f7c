//! Building footprints from `GeoJSON`: `Polygon` and `MultiPolygon` features (holes included)
//! extruded from the ground `z = 0` to a height, rasterised conservatively.
//!
//! A feature's height is its `height_key` property (default `height`, metres), else its
//! `building:levels` × [`MapOptions::levels_height_m`] (default [`METRES_PER_LEVEL`]), else the
//! caller's default; numbers and numeric strings (`"12"`, `"12.5 m"`) are accepted.
//!
//! A feature that cannot be used (not a polygon, a degenerate or self-intersecting ring, a
//! height that is zero, negative or not a number, no height and no default) is skipped and
//! counted in a [`FootprintReport`], by kind with the first such feature named, unless
//! [`MapOptions::strict`] is set: then it is an error, as is malformed JSON in any case.
//!
//! Coordinates are local metres (x east, y north), or WGS84 longitude/latitude, projected to
//! metres by a transverse Mercator centred on an origin ([`TransverseMercator`]): the caller's
//! [`MapOptions::origin_lonlat`], else, for a file whose coordinates can only be degrees (it
//! spans less than a unit inside the longitude/latitude ranges), the centre of their box,
//! reported in [`FootprintReport::chosen_origin_lonlat`].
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

pub(crate) mod raster;
mod tmerc;

use std::io::BufReader;
use std::path::Path;

pub use tmerc::TransverseMercator;

use crate::formats::MapOptions;
use crate::formats::cell_size::{CellSize, CellSizeBasis, SCENE_CELL_M};
use crate::{GridError, Result, VoxelGrid};

/// Height of one storey, metres, for `building:levels`: the default of
/// [`MapOptions::levels_height_m`].
pub const METRES_PER_LEVEL: f64 = 3.0;

/// Why a feature was skipped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SkipReason {
    /// Its geometry is not a polygon or multipolygon.
    NotPolygon,
    /// A ring has fewer than 3 distinct points or a non-finite coordinate.
    DegenerateRing,
    /// A ring crosses or touches itself.
    SelfIntersecting,
    /// Neither its height property nor `building:levels`, and no default height.
    MissingHeight,
    /// A height or `building:levels` that is zero, negative or not a number.
    BadHeight,
}

impl SkipReason {
    /// A short phrase for messages, plural.
    pub fn describe(self) -> &'static str {
        match self {
            Self::NotPolygon => "features that are not polygons",
            Self::DegenerateRing => "features with a degenerate ring",
            Self::SelfIntersecting => "features with a self-intersecting ring",
            Self::MissingHeight => "features without a height (give a default height)",
            Self::BadHeight => "features whose height or building:levels is not positive",
        }
    }
}

/// Features of one [`SkipReason`] that were skipped.
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    /// Why.
    pub reason: SkipReason,
    /// How many features.
    pub count: u64,
    /// The first of them: its `id` (the `GeoJSON` member, else an `@id` or `id` property) or
    /// its 0-based number in the file.
    pub first_feature: String,
    /// The error the first of them would have raised under [`MapOptions::strict`].
    pub first_error: String,
}

/// What a footprint load did with the features.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FootprintReport {
    /// Features in the file.
    pub features: u64,
    /// Features rasterised.
    pub used: u64,
    /// Features skipped, one entry per reason, in [`SkipReason`] order.
    pub skipped: Vec<Skipped>,
    /// `(longitude, latitude)`, degrees: the local origin the reader chose, the centre of the
    /// footprints' box, for a file in degrees read without [`MapOptions::origin_lonlat`].
    pub chosen_origin_lonlat: Option<(f64, f64)>,
    /// `(longitude, latitude)`, degrees: the origin the footprints were projected about,
    /// given ([`MapOptions::origin_lonlat`]) or chosen; `None` for a file in metres.
    pub origin_lonlat: Option<(f64, f64)>,
}

impl FootprintReport {
    /// One line per skip reason, for a user of the file `path`: how many, why, and the first
    /// feature.
    pub fn warnings(&self, path: &str) -> Vec<String> {
        self.lines()
            .map(|line| format!("{path}: {line}; strict refuses them"))
            .collect()
    }

    /// The line saying which lon/lat origin the reader chose and how to give it, for a user of
    /// the file `path`; `None` when the caller gave it, or the file is in metres.
    pub fn origin_note(&self, path: &str) -> Option<String> {
        self.chosen_origin_lonlat.map(|(lon, lat)| {
            format!(
                "{path}: coordinates in longitude/latitude, local origin at their centre; --origin-lonlat {lon},{lat} (Python origin_lonlat=) gives the same"
            )
        })
    }

    fn lines(&self) -> impl Iterator<Item = String> + '_ {
        self.skipped.iter().map(|s| {
            format!(
                "skipped {} of {} {}, the first {} ({})",
                s.count,
                self.features,
                s.reason.describe(),
                s.first_feature,
                s.first_error
            )
        })
    }

    fn skip(&mut self, reason: SkipReason, feature: String, error: &GridError) {
        if let Some(s) = self.skipped.iter_mut().find(|s| s.reason == reason) {
            s.count += 1;
        } else {
            self.skipped.push(Skipped {
                reason,
                count: 1,
                first_feature: feature,
                first_error: error.to_string(),
            });
            self.skipped.sort_by_key(|s| s.reason);
        }
    }
}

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
    #[error("{path}: no footprints, so no extent (give origin and shape){skipped}")]
    NoFootprints {
        /// The file, or `<memory>`.
        path: String,
        /// Empty, or why the features there were skipped: `"; skipped ..."`.
        skipped: String,
    },
    /// The caller's origin and shape (which count cells) came without a resolution.
    #[error("{path}: footprints with origin and shape need a resolution (metres per cell)")]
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
    rasterize_in("<memory>", footprints, resolution_m, origin, shape, 0.0)
}

fn rasterize_in(
    path: &str,
    footprints: &[Footprint],
    resolution_m: f64,
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
    headroom_m: f64,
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
            skipped: String::new(),
        }
        .into());
    }
    let mut grid = crate::formats::grid_over_data(origin, shape, lo, hi, resolution_m, headroom_m)?;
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
/// `opts.shape`, `opts.headroom_m`, `opts.origin_lonlat`, `opts.height_key`,
/// `opts.default_height_m`, `opts.levels_height_m` and `opts.strict`, and says what it skipped.
/// Without a resolution the cells are [`SCENE_CELL_M`] (coarser if the grid would pass the
/// cell cap; see [`read_footprints_sized`]).
///
/// # Errors
/// [`FootprintError::NoResolution`] (origin and shape without a resolution),
/// [`FootprintError::Json`], [`FootprintError::NotPolygon`], [`FootprintError::BadRing`],
/// [`FootprintError::SelfIntersecting`], [`FootprintError::MissingHeight`],
/// [`FootprintError::BadHeight`], [`FootprintError::LonLatOutOfRange`], and as
/// [`rasterize_footprints`]; [`GridError::Io`] when the file cannot be read.
pub fn read_footprints(path: &Path, opts: &MapOptions) -> Result<(VoxelGrid, FootprintReport)> {
    read_footprints_sized(path, opts).map(|(grid, report, _)| (grid, report))
}

/// [`read_footprints`], also returning the cell size chosen when `opts.resolution` is `None`.
///
/// # Errors
/// As [`read_footprints`].
pub fn read_footprints_sized(
    path: &Path,
    opts: &MapOptions,
) -> Result<(VoxelGrid, FootprintReport, Option<CellSize>)> {
    let name = path.display().to_string();
    if opts.resolution.is_none() && opts.bounds().is_some() {
        return Err(FootprintError::NoResolution { path: name }.into());
    }
    let (footprints, report) = load_footprints(path, opts)?;
    if footprints.is_empty() && opts.bounds().is_none() && !report.skipped.is_empty() {
        return Err(FootprintError::NoFootprints {
            skipped: format!("; {}", report.lines().collect::<Vec<_>>().join("; ")),
            path: name,
        }
        .into());
    }
    let (origin, shape) = (opts.origin.map(Into::into), opts.shape);
    let headroom = opts.headroom_m.unwrap_or(0.0);
    let chosen = opts.resolution.is_none().then(|| {
        let (lo, hi) = extent(&footprints);
        let (lo, hi) = ([lo[0], lo[1], 0.0], [hi[0], hi[1], tallest(&footprints)]);
        CellSize::choose(SCENE_CELL_M, CellSizeBasis::Scene, lo, hi, headroom)
    });
    let resolution = opts
        .resolution
        .or(chosen.map(|c| c.resolution_m))
        .unwrap_or(SCENE_CELL_M);
    let grid = rasterize_in(&name, &footprints, resolution, origin, shape, headroom)?;
    Ok((grid, report, chosen))
}

/// The tallest footprint's height, metres (0 for none).
fn tallest(footprints: &[Footprint]) -> f64 {
    footprints.iter().map(|f| f.height_m).fold(0.0, f64::max)
}

/// The checked footprints of the `GeoJSON` file `path`, in local metres, and what was skipped
/// (see the [module docs](self)).
///
/// # Errors
/// As [`read_footprints`], less the resolution.
pub fn load_footprints(
    path: &Path,
    opts: &MapOptions,
) -> Result<(Vec<Footprint>, FootprintReport)> {
    let (footprints, mut report) = load_footprints_as(path, opts)?;
    if opts.origin_lonlat.is_some() {
        report.origin_lonlat = opts.origin_lonlat;
        return Ok((footprints, report));
    }
    let Some(centre) = lonlat_centre(&footprints) else {
        return Ok((footprints, report));
    };
    // In degrees: read again, projected about their centre, exactly as with that origin given.
    let centred = MapOptions {
        origin_lonlat: Some(centre),
        ..opts.clone()
    };
    let (footprints, mut report) = load_footprints_as(path, &centred)?;
    report.chosen_origin_lonlat = Some(centre);
    report.origin_lonlat = Some(centre);
    Ok((footprints, report))
}

/// [`load_footprints`] with `opts.origin_lonlat` as given: without it, coordinates are taken
/// as they are.
fn load_footprints_as(path: &Path, opts: &MapOptions) -> Result<(Vec<Footprint>, FootprintReport)> {
    let name = path.display().to_string();
    let mut ctx = Context::new(&name, opts)?;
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
    Ok((out, ctx.report))
}

/// The centre of `footprints`' box, `(lon, lat)`, when they (read as local metres) all fit in
/// less than a unit on each axis inside the longitude/latitude ranges: degrees, `GeoJSON`'s own
/// convention and every OpenStreetMap export's. No real map of buildings is under a metre
/// across, and a city in degrees is.
fn lonlat_centre(footprints: &[Footprint]) -> Option<(f64, f64)> {
    if footprints.is_empty() {
        return None;
    }
    let (lo, hi) = extent(footprints);
    let (span_x, span_y) = (hi[0] - lo[0], hi[1] - lo[1]);
    let in_range = lo[0] >= -180.0 && hi[0] <= 180.0 && lo[1] >= -90.0 && hi[1] <= 90.0;
    (in_range && span_x < 1.0 && span_y < 1.0)
        .then(|| (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])))
}

/// The min and max corners of every ring point of `footprints`.
fn extent(footprints: &[Footprint]) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in footprints.iter().flat_map(|f| f.rings.iter().flatten()) {
        for axis in 0..2 {
            lo[axis] = lo[axis].min(p[axis]);
            hi[axis] = hi[axis].max(p[axis]);
        }
    }
    (lo, hi)
}

/// How features become footprints.
struct Context<'a> {
    path: &'a str,
    opts: &'a MapOptions,
    projection: Option<TransverseMercator>,
    report: FootprintReport,
}

/// Why `error` makes its feature unusable, or `None` when it must stop the load.
fn skip_reason(error: &GridError) -> Option<SkipReason> {
    match error {
        GridError::Footprint(e) => match e {
            FootprintError::NotPolygon { .. } => Some(SkipReason::NotPolygon),
            FootprintError::BadRing { .. } => Some(SkipReason::DegenerateRing),
            FootprintError::SelfIntersecting { .. } => Some(SkipReason::SelfIntersecting),
            FootprintError::MissingHeight { .. } => Some(SkipReason::MissingHeight),
            FootprintError::BadHeight { feature, .. } if feature != "default" => {
                Some(SkipReason::BadHeight)
            }
            _ => None,
        },
        _ => None,
    }
}

/// How messages name feature `n`: with its `id` when it has one.
fn feature_name(n: usize, f: &geojson::Feature) -> String {
    let id = match &f.id {
        Some(geojson::feature::Id::String(s)) => Some(s.clone()),
        Some(geojson::feature::Id::Number(x)) => Some(x.to_string()),
        None => f.properties.as_ref().and_then(|p| {
            ["@id", "id"]
                .iter()
                .find_map(|k| p.get(*k).filter(|v| !v.is_null()))
                .map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_owned))
        }),
    };
    match id {
        Some(id) => format!("feature {n} (id {id})"),
        None => format!("feature {n}"),
    }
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
            report: FootprintReport::default(),
        })
    }

    /// Appends the footprints of feature `n`, or counts it skipped (see the
    /// [module docs](self)).
    fn add(&mut self, out: &mut Vec<Footprint>, n: usize, f: &geojson::Feature) -> Result<()> {
        self.report.features += 1;
        let before = out.len();
        match self.add_feature(out, n, f) {
            Ok(()) => {
                self.report.used += 1;
                Ok(())
            }
            Err(e) => {
                out.truncate(before);
                match skip_reason(&e) {
                    Some(reason) if !self.opts.strict => {
                        self.report.skip(reason, feature_name(n, f), &e);
                        Ok(())
                    }
                    _ => Err(e),
                }
            }
        }
    }

    /// Appends the footprints of feature `n`, or the first reason it cannot be used.
    fn add_feature(&self, out: &mut Vec<Footprint>, n: usize, f: &geojson::Feature) -> Result<()> {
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

    /// The feature's height: `height_key`, else `building:levels` × the storey height, else
    /// the default.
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
            return Ok(parse("building:levels", v)? * self.opts.levels_height_m);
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
mod tests;
