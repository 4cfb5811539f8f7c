//! The error type of `dastar-grid`.

use std::path::PathBuf;

use crate::GridIndex;

/// Everything that can go wrong while building, converting, transforming or loading a grid.
///
/// Every variant carries the offending values, and its message prints them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// A grid dimension is zero.
    #[error("grid dimensions must all be at least 1, got {nx}×{ny}×{nz}")]
    EmptyGrid {
        /// Cells along x.
        nx: u64,
        /// Cells along y.
        ny: u64,
        /// Cells along z.
        nz: u64,
    },
    /// The grid would have more cells than dastar addresses (see [`crate::MAX_CELLS`]).
    #[error("a {nx}×{ny}×{nz} grid has {cells} cells, more than the limit of {max}")]
    TooManyCells {
        /// Cells along x.
        nx: u64,
        /// Cells along y.
        ny: u64,
        /// Cells along z.
        nz: u64,
        /// Their product.
        cells: u128,
        /// The limit.
        max: u64,
    },
    /// The resolution is not a positive finite number of metres.
    #[error("resolution must be a positive finite number of metres per cell, got {value}")]
    InvalidResolution {
        /// The rejected value.
        value: f64,
    },
    /// A world coordinate (origin, point, box corner) is NaN or infinite.
    #[error("{what} must be finite, got ({x}, {y}, {z})")]
    NonFinitePoint {
        /// What the point is for.
        what: &'static str,
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
    /// A world point lies outside the map.
    #[error("point ({x}, {y}, {z}) m lies outside the map [{min:?}, {max:?}) m")]
    PointOutsideMap {
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
        /// The map's min corner.
        min: [f64; 3],
        /// The map's max corner.
        max: [f64; 3],
    },
    /// A cell index lies outside the grid.
    #[error("cell {cell} lies outside the {nx}×{ny}×{nz} grid")]
    CellOutsideGrid {
        /// The cell.
        cell: GridIndex,
        /// Cells along x.
        nx: u32,
        /// Cells along y.
        ny: u32,
        /// Cells along z.
        nz: u32,
    },
    /// A flat occupancy buffer has the wrong length for the dimensions.
    #[error("occupancy has {actual} values but a {nx}×{ny}×{nz} grid needs {expected}")]
    OccupancyLength {
        /// Cells the dimensions need.
        expected: usize,
        /// Values given.
        actual: usize,
        /// Cells along x.
        nx: u32,
        /// Cells along y.
        ny: u32,
        /// Cells along z.
        nz: u32,
    },
    /// An inflation radius is negative or not finite.
    #[error("inflation radius must be a finite number of metres ≥ 0, got {value}")]
    InvalidRadius {
        /// The rejected value.
        value: f64,
    },
    /// A box obstacle or scene bound is malformed (non-finite, or min > max).
    #[error("invalid box {what}: min {min:?}, max {max:?}")]
    InvalidBox {
        /// Which box (for example "obstacle 3" or "scene bounds").
        what: String,
        /// Its min corner.
        min: [f64; 3],
        /// Its max corner.
        max: [f64; 3],
    },
    /// A scene-generator parameter is out of range.
    #[error("invalid scene parameter {name}: {reason}")]
    InvalidSceneParameter {
        /// The parameter.
        name: &'static str,
        /// What was wrong, with the value.
        reason: String,
    },
    /// The random scene generator could not place the obstacles it was asked for.
    #[error(
        "could not generate a scene with {obstacles} obstacles keeping start and goal free and connected after {attempts} attempts (seed {seed})"
    )]
    SceneGenerationFailed {
        /// Obstacles requested.
        obstacles: usize,
        /// Attempts made.
        attempts: usize,
        /// The seed.
        seed: u64,
    },
    /// A map or scenario file is malformed.
    #[error("{path}:{line}: {message}")]
    MapFormat {
        /// The file (or `<memory>` when parsed from a string).
        path: String,
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// A file could not be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// [`crate::ObstacleWorld::certify`] was given no sample points.
    #[error("certification needs at least one sample point, got none")]
    NoSamples,
    /// A sample point of a curve to certify is NaN or infinite.
    #[error("sample {index} must be finite, got ({x}, {y}, {z})")]
    NonFiniteSample {
        /// Position of the sample in the slice.
        index: usize,
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
    /// The radius of the swept sphere is negative, NaN or infinite.
    #[error("sweep radius must be a finite number of metres ≥ 0, got {value}")]
    InvalidSweepRadius {
        /// The rejected value.
        value: f64,
    },
    /// A box, sample or sweep radius of an obstacle world lies beyond
    /// [`crate::MAX_COORDINATE_M`] (where the swept-sphere query's squared distances would
    /// overflow).
    #[error("{what}: {value} m lies beyond the ±{max} m an obstacle world holds")]
    CoordinateOutOfRange {
        /// What: "obstacle 3", "sample 7" or "sweep radius".
        what: String,
        /// The first value out of range.
        value: f64,
        /// The limit, [`crate::MAX_COORDINATE_M`].
        max: f64,
    },
    /// An obstacle world would hold more boxes than its hierarchy can index.
    #[error("an obstacle world holds at most {max} boxes, got {count}")]
    TooManyObstacles {
        /// Boxes given.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A map file (OctoMap, point cloud, mesh, footprints) could not be loaded or written, or
    /// the options given for it are wrong; see [`crate::MapError`].
    #[error(transparent)]
    Map(Box<crate::MapError>),
    /// A mesh file or in-memory mesh is malformed, or a mesh read lacks a setting.
    #[cfg(feature = "mesh")]
    #[error(transparent)]
    Mesh(#[from] crate::formats::mesh::MeshError),
    /// A building-footprint file is malformed, or a footprint read lacks a setting.
    #[cfg(feature = "footprints")]
    #[error(transparent)]
    Footprint(#[from] crate::formats::footprints::FootprintError),
    /// A geographic frame, DEM or terrain setting is wrong; see [`crate::geo::GeoError`].
    #[cfg(feature = "geo")]
    #[error(transparent)]
    Geo(#[from] crate::geo::GeoError),
    /// A ray's start and end coincide, so it has no direction to cast along.
    #[error("the ray from ({x}, {y}, {z}) has zero length: its end is its start")]
    ZeroLengthRay {
        /// Start x.
        x: f64,
        /// Start y.
        y: f64,
        /// Start z.
        z: f64,
    },
    /// An occupancy-map sensor-model setting is out of range.
    #[error("occupancy map setting {name} = {value} is invalid: {reason}")]
    InvalidSensorModel {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// A moving obstacle's box is not finite and positive along every axis.
    #[error("a mover's size must be finite and > 0 m on every axis, got {size_m:?}")]
    InvalidMoverSize {
        /// The size given, metres.
        size_m: [f64; 3],
    },
    /// A moving obstacle's path has no knots.
    #[error("a mover's path needs at least one knot (t, x, y, z), got none")]
    EmptyMoverPath,
    /// A knot of a moving obstacle's path is NaN or infinite.
    #[error("mover knot {index} (t, x, y, z) must be finite, got {knot:?}")]
    NonFiniteMoverKnot {
        /// Position of the knot in the path.
        index: usize,
        /// The knot, `[t_s, x, y, z]`.
        knot: [f64; 4],
    },
    /// The knot times of a moving obstacle's path do not strictly increase.
    #[error("mover knot {index} is at t = {t_s} s, not after the previous knot's {previous_t_s} s")]
    NonIncreasingMoverTime {
        /// Position of the knot in the path.
        index: usize,
        /// Its time, seconds.
        t_s: f64,
        /// The previous knot's time, seconds.
        previous_t_s: f64,
    },
    /// A looped path does not end where it starts, so the mover would jump at each period.
    #[error(
        "a looped mover path must end at its first knot's position {first:?}, got {last:?} (append the first position at the end of the period)"
    )]
    OpenMoverLoop {
        /// The first knot's position, metres.
        first: [f64; 3],
        /// The last knot's position, metres.
        last: [f64; 3],
    },
    /// A query time is NaN or infinite.
    #[error("time must be a finite number of seconds, got {t_s}")]
    NonFiniteTime {
        /// The time given.
        t_s: f64,
    },
    /// The random mover generator could not place the movers it was asked for.
    #[error(
        "could not place mover {index} of {movers} clear of the buildings after {attempts} attempts (mover seed {seed})"
    )]
    MoverGenerationFailed {
        /// Movers requested.
        movers: usize,
        /// The mover that could not be placed (0-based).
        index: usize,
        /// Start positions drawn for it.
        attempts: usize,
        /// The mover seed.
        seed: u64,
    },
}

impl From<crate::MapError> for GridError {
    fn from(e: crate::MapError) -> Self {
        match e {
            crate::MapError::Grid(inner) => *inner,
            other => Self::Map(Box::new(other)),
        }
    }
}

/// `Result` with [`GridError`].
pub type Result<T, E = GridError> = std::result::Result<T, E>;

/// [`GridError::NonFiniteSample`] for the first point of `points` with a NaN or infinite
/// coordinate, if any.
pub(crate) fn check_finite_samples(points: &[nalgebra::Point3<f64>]) -> Result<()> {
    match points
        .iter()
        .enumerate()
        .find(|(_, p)| !p.iter().all(|v| v.is_finite()))
    {
        Some((index, p)) => Err(GridError::NonFiniteSample {
            index,
            x: p.x,
            y: p.y,
            z: p.z,
        }),
        None => Ok(()),
    }
}
