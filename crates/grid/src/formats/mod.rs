//! Real-world map files, one module per format family, and [`load_map`], the one way in.
//!
//! | extension | reader | cargo feature |
//! |---|---|---|
//! | `.bt` | [`octomap`]: OctoMap binary trees | `octomap` |
//! | `.ply` (vertices only), `.pcd`, `.las`, `.laz` | [`pointcloud`] | `pointcloud` |
//! | `.ply` with faces, `.obj`, `.stl`, `.gltf`, `.glb` | `mesh` | `mesh` |
//! | `.geojson`, `.json` | `footprints`: building footprints | `footprints` |
//! | `.3dmap` | [`crate::read_3dmap`] (MovingAI, 1 m cells) | always |
//! | `.scene`, `.txt` | [`crate::read_scene`] (boxes), voxelised at the resolution | always |
//!
//! Each family is behind a cargo feature that is on by default, so a user who needs only the grid
//! compiles none of their dependencies. Without a format's feature, [`load_map`] says which
//! feature it needs. A `.ply` file with a non-empty `face` element is a mesh, otherwise a point
//! cloud.
//!
//! ```
//! use dastar_grid::{MapOptions, load_map};
//!
//! let dir = std::env::temp_dir().join("dastar-formats-doc");
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("two.ply");
//! std::fs::write(&path, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n\
//!     property float y\nproperty float z\nend_header\n0.2 0.2 0.2\n2.7 1.2 0.4\n")?;
//! let options = MapOptions { resolution: Some(0.5), ..MapOptions::default() };
//! let grid = load_map(&path, &options)?;
//! assert_eq!(grid.dims(), [6, 3, 1]);
//! assert_eq!(grid.occupied_count(), 2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};

use nalgebra::Point3;

use crate::{GridError, VoxelGrid};

pub use ground::GroundSurface;
pub use scalar::Scalar;

#[cfg(feature = "footprints")]
pub mod footprints;
mod ground;
#[cfg(feature = "mesh")]
pub mod mesh;
#[cfg(feature = "octomap")]
pub mod octomap;
#[cfg(any(feature = "mesh", feature = "pointcloud"))]
pub mod ply;
#[cfg(feature = "pointcloud")]
pub mod pointcloud;
mod scalar;

/// What a cell of unknown occupancy becomes (OctoMap cells no sensor ray reached).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum UnknownSpace {
    /// Unknown cells are free: plan through space nobody has observed.
    Free,
    /// Unknown cells are occupied (the default): a path only crosses space a sensor saw free,
    /// the conservative choice, as outside the map is blocked.
    #[default]
    Occupied,
}

/// How a mesh becomes cells.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MeshFill {
    /// Fill the inside when the mesh is closed (watertight), otherwise only its surface (the
    /// default).
    #[default]
    Auto,
    /// Only the cells the triangles touch.
    Surface,
    /// The surface and everything it encloses.
    Solid,
}

/// Which axis of a mesh file points up; the grid's is +z.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum UpAxis {
    /// The format's own convention (the default): +y for glTF, whose specification says so,
    /// +z for the others, whose coordinates are taken as they are.
    #[default]
    Auto,
    /// +y is up: `(x, y, z)` becomes `(x, -z, y)`, a right-handed turn about x.
    Y,
    /// +z is up: coordinates as they are.
    Z,
}

/// What fills the space under the data of a point cloud or mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Ground {
    /// The format's convention (the default): [`Ground::Lowest`] for LAS/LAZ, whose airborne
    /// surveys see the ground from above, [`Ground::None`] for the others.
    #[default]
    Auto,
    /// Nothing: cells under a scanned surface stay free.
    None,
    /// Each column is occupied from the bottom of the grid up to its lowest occupied cell (its
    /// lowest return or surface). Columns with no data follow [`MapOptions::unobserved`].
    Lowest,
    /// Every cell that reaches below this height, metres, is occupied.
    BelowZ(f64),
}

/// What a column with no data becomes when the ground is filled from the data
/// ([`Ground::Lowest`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Unobserved {
    /// Free (the default): sparse surveys leave many single columns without a return, and
    /// blocking those would close the sky over them.
    #[default]
    Free,
    /// Occupied, bottom to top: fly only over columns a sensor saw.
    Occupied,
}

/// The unit of a LAS file's coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Units {
    /// From the file's coordinate reference system (the default): metres, international feet
    /// or US survey feet, converted to metres; a file that names another unit, or none the
    /// reader understands, is refused. A file with no CRS is taken as metres.
    #[default]
    Auto,
    /// Metres, whatever the file says.
    Metres,
    /// International feet (0.3048 m), whatever the file says.
    Feet,
    /// US survey feet (1200/3937 m), whatever the file says.
    UsSurveyFeet,
}

impl Units {
    /// Metres per unit, for the units that are one.
    pub fn metres(self) -> Option<f64> {
        match self {
            Self::Auto => None,
            Self::Metres => Some(1.0),
            Self::Feet => Some(0.3048),
            Self::UsSurveyFeet => Some(1200.0 / 3937.0),
        }
    }

    /// The unit's name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Metres => "metres",
            Self::Feet => "international feet",
            Self::UsSurveyFeet => "US survey feet",
        }
    }
}

/// The headroom above airborne data (LAS/LAZ) by default, metres: room to fly over the highest
/// return.
pub const AIRBORNE_HEADROOM_M: f64 = 20.0;

/// How [`load_map`] turns a file into a [`VoxelGrid`]. Every field has a default; each format
/// uses the fields that apply to it and refuses those that contradict the file.
#[derive(Clone, Debug, PartialEq)]
pub struct MapOptions {
    /// Cell size in metres. Needed by point clouds, meshes, footprints and box scenes; OctoMap
    /// and `.3dmap` files carry their own and refuse a different one. Default `None`.
    pub resolution: Option<f64>,
    /// The grid's min corner, metres, with [`MapOptions::shape`]: the caller's bounds instead of
    /// the data's. Default `None` (bounds from the data).
    pub origin: Option<Point3<f64>>,
    /// Cells along x, y and z, with [`MapOptions::origin`]. Default `None`.
    pub shape: Option<[u32; 3]>,
    /// What unknown OctoMap cells become. Default [`UnknownSpace::Occupied`] (see there why).
    pub unknown: UnknownSpace,
    /// A point-cloud cell is occupied when it holds at least this many points (1..=255), the
    /// noise filter. Default 1.
    pub min_points: u32,
    /// How meshes are filled. Default [`MeshFill::Auto`].
    pub fill: MeshFill,
    /// `(longitude, latitude)` in degrees (WGS84) of the local origin, for footprints given in
    /// lon/lat; `None` (the default) means their coordinates are local metres.
    pub origin_lonlat: Option<(f64, f64)>,
    /// The footprint property holding a building's height in metres. Default `"height"`.
    pub height_key: String,
    /// The height of a footprint that has neither [`MapOptions::height_key`] nor
    /// `building:levels`, metres. Default `None` (such a footprint is skipped, or an error
    /// under [`MapOptions::strict`]).
    pub default_height_m: Option<f64>,
    /// The height of one storey of `building:levels`, metres. Default 3.
    pub levels_height_m: f64,
    /// Refuse a footprint feature that cannot be used (instead of skipping and counting it).
    /// Default `false`.
    pub strict: bool,
    /// Which axis of a mesh file points up. Default [`UpAxis::Auto`].
    pub up_axis: UpAxis,
    /// What fills the space under point clouds and meshes. Default [`Ground::Auto`].
    pub ground: Ground,
    /// What a column without data becomes under [`Ground::Lowest`]. Default
    /// [`Unobserved::Free`].
    pub unobserved: Unobserved,
    /// Free space kept above the data's highest point, metres, when the grid takes its bounds
    /// from the data (point clouds, meshes, footprints). Default `None`: 20 m for LAS/LAZ
    /// ([`AIRBORNE_HEADROOM_M`]), 0 for the others.
    pub headroom_m: Option<f64>,
    /// The unit of LAS coordinates. Default [`Units::Auto`] (the file's CRS).
    pub units: Units,
}

impl Default for MapOptions {
    fn default() -> Self {
        Self {
            resolution: None,
            origin: None,
            shape: None,
            unknown: UnknownSpace::Occupied,
            min_points: 1,
            fill: MeshFill::Auto,
            origin_lonlat: None,
            height_key: "height".to_owned(),
            default_height_m: None,
            levels_height_m: 3.0,
            strict: false,
            up_axis: UpAxis::Auto,
            ground: Ground::Auto,
            unobserved: Unobserved::Free,
            headroom_m: None,
            units: Units::Auto,
        }
    }
}

impl MapOptions {
    /// Checks every field on its own, before any file is read.
    ///
    /// # Errors
    /// [`MapError::InvalidOption`] naming the field and its value: a resolution that is not a
    /// positive finite number, a non-finite origin, a zero in `shape`, `origin` without `shape`
    /// or the reverse, `min_points` outside 1..=255, a longitude outside [-180, 180] or a
    /// latitude outside [-90, 90] (or either not finite), a default height that is not a
    /// positive finite number, an empty height key, a storey height that is not a positive
    /// finite number, a ground height that is not finite, a headroom that is negative or not
    /// finite, or a headroom together with `origin` and `shape`.
    pub fn validate(&self) -> Result<(), MapError> {
        let invalid = |name, reason: String| Err(MapError::InvalidOption { name, reason });
        if let Some(r) = self.resolution
            && !(r.is_finite() && r > 0.0)
        {
            return invalid(
                "resolution",
                format!("must be a positive finite number of metres, got {r}"),
            );
        }
        if let Some(o) = self.origin
            && !o.iter().all(|v| v.is_finite())
        {
            return invalid(
                "origin",
                format!("must be finite, got ({}, {}, {})", o.x, o.y, o.z),
            );
        }
        if let Some(s) = self.shape
            && s.contains(&0)
        {
            return invalid(
                "shape",
                format!("needs at least 1 cell per axis, got {s:?}"),
            );
        }
        match (self.origin, self.shape) {
            (Some(_), None) => return invalid("origin", "needs shape too".to_owned()),
            (None, Some(_)) => return invalid("shape", "needs origin too".to_owned()),
            _ => {}
        }
        if !(1..=255).contains(&self.min_points) {
            return invalid(
                "min_points",
                format!("must be in 1..=255, got {}", self.min_points),
            );
        }
        if let Some((lon, lat)) = self.origin_lonlat
            && !(lon.is_finite()
                && lat.is_finite()
                && (-180.0..=180.0).contains(&lon)
                && (-90.0..=90.0).contains(&lat))
        {
            return invalid(
                "origin_lonlat",
                format!(
                    "needs longitude in [-180, 180] and latitude in [-90, 90] degrees, got ({lon}, {lat})"
                ),
            );
        }
        if let Some(h) = self.default_height_m
            && !(h.is_finite() && h > 0.0)
        {
            return invalid(
                "default_height_m",
                format!("must be a positive finite number of metres, got {h}"),
            );
        }
        if self.height_key.is_empty() {
            return invalid("height_key", "must not be empty".to_owned());
        }
        let h = self.levels_height_m;
        if !(h.is_finite() && h > 0.0) {
            return invalid(
                "levels_height_m",
                format!("must be a positive finite number of metres, got {h}"),
            );
        }
        if let Ground::BelowZ(z) = self.ground
            && !z.is_finite()
        {
            return invalid(
                "ground",
                format!("the ground height must be finite, got {z}"),
            );
        }
        if let Some(h) = self.headroom_m {
            if !(h.is_finite() && h >= 0.0) {
                return invalid(
                    "headroom_m",
                    format!("must be a finite number of metres, 0 or more, got {h}"),
                );
            }
            if self.bounds().is_some() {
                return invalid(
                    "headroom_m",
                    "applies to bounds taken from the data; origin and shape give them here"
                        .to_owned(),
                );
            }
        }
        Ok(())
    }

    /// The headroom above the data for `format`, metres (see [`MapOptions::headroom_m`]).
    pub fn headroom_for(&self, format: MapFormat) -> f64 {
        self.headroom_m.unwrap_or(if format == MapFormat::Las {
            AIRBORNE_HEADROOM_M
        } else {
            0.0
        })
    }

    /// The ground for `format`, [`Ground::Auto`] resolved (see [`MapOptions::ground`]).
    pub fn ground_for(&self, format: MapFormat) -> Ground {
        match self.ground {
            Ground::Auto if format == MapFormat::Las => Ground::Lowest,
            Ground::Auto => Ground::None,
            other => other,
        }
    }

    /// The caller's bounds, `(origin, shape)`, when both are set.
    pub fn bounds(&self) -> Option<(Point3<f64>, [u32; 3])> {
        self.origin.zip(self.shape)
    }
}

/// The map formats [`load_map`] knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MapFormat {
    /// OctoMap binary tree, `.bt`.
    Octomap,
    /// PLY point cloud (no faces).
    PlyPoints,
    /// PCD point cloud.
    Pcd,
    /// LAS or LAZ point cloud.
    Las,
    /// A triangle mesh: OBJ, STL, glTF/GLB, PLY with faces.
    Mesh,
    /// GeoJSON building footprints.
    Footprints,
    /// MovingAI `.3dmap`.
    MovingAi,
    /// The box-scene text format of `dastar fly --scene`.
    BoxScene,
}

impl MapFormat {
    /// A short name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Octomap => "OctoMap",
            Self::PlyPoints => "PLY point cloud",
            Self::Pcd => "PCD point cloud",
            Self::Las => "LAS point cloud",
            Self::Mesh => "mesh",
            Self::Footprints => "GeoJSON footprint",
            Self::MovingAi => "MovingAI .3dmap",
            Self::BoxScene => "box scene",
        }
    }

    /// Whether the format needs [`MapOptions::resolution`] (it has no cell size of its own).
    pub fn needs_resolution(self) -> bool {
        !matches!(self, Self::Octomap | Self::MovingAi)
    }

    /// The format of `path`, from its extension (case-insensitive) and, for `.ply`, its header.
    ///
    /// # Errors
    /// [`MapError::UnknownFormat`] for an extension no reader knows; for `.ply`, the errors of
    /// reading its header.
    pub fn detect(path: &Path) -> Result<Self, MapError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        Ok(match extension.as_str() {
            "bt" => Self::Octomap,
            "ply" => ply_format(path)?,
            "pcd" => Self::Pcd,
            "las" | "laz" => Self::Las,
            "obj" | "stl" | "gltf" | "glb" => Self::Mesh,
            "geojson" | "json" => Self::Footprints,
            "3dmap" => Self::MovingAi,
            "scene" | "txt" => Self::BoxScene,
            _ => {
                return Err(MapError::UnknownFormat {
                    path: path.to_path_buf(),
                    extension,
                });
            }
        })
    }
}

/// A `.ply` file is a mesh when its header declares a non-empty `face` element.
#[cfg(feature = "pointcloud")]
fn ply_format(path: &Path) -> Result<MapFormat, MapError> {
    let header = pointcloud::ply::read_header_of(path)?;
    Ok(if header.face_count() > 0 {
        MapFormat::Mesh
    } else {
        MapFormat::PlyPoints
    })
}

/// Without the point-cloud reader the header cannot be read; the point-cloud error names the
/// missing feature.
#[cfg(not(feature = "pointcloud"))]
fn ply_format(_path: &Path) -> Result<MapFormat, MapError> {
    Ok(MapFormat::PlyPoints)
}

/// Everything that can go wrong while loading a map file with [`load_map`] (or writing one).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// The file could not be opened or read.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// No reader knows the file's extension.
    #[error(
        "{path}: unknown map format {extension:?} (known: .bt, .ply, .pcd, .las, .laz, .obj, .stl, .gltf, .glb, .geojson, .json, .3dmap, .scene, .txt)"
    )]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// Its extension, lower case (empty when it has none).
        extension: String,
    },
    /// The format's reader is behind a cargo feature this build was compiled without.
    #[error(
        "{path}: reading {format} files needs the dastar-grid cargo feature `{feature}`, which this build lacks"
    )]
    MissingFeature {
        /// The file.
        path: PathBuf,
        /// The format.
        format: &'static str,
        /// The feature to enable.
        feature: &'static str,
    },
    /// The format has no cell size of its own and none was given.
    #[error(
        "{path}: a {format} map needs a resolution (cell size in metres): give --resolution or resolution="
    )]
    NeedsResolution {
        /// The file.
        path: PathBuf,
        /// The format.
        format: &'static str,
    },
    /// A [`MapOptions`] field is out of range, or does not fit the file.
    #[error("invalid map option {name}: {reason}")]
    InvalidOption {
        /// The field.
        name: &'static str,
        /// What was wrong, with the value.
        reason: String,
    },
    /// A malformed OctoMap file.
    #[cfg(feature = "octomap")]
    #[error("{path}: {source}")]
    Octomap {
        /// The file.
        path: PathBuf,
        /// What was wrong (boxed: it is the largest variant, and errors travel by value).
        #[source]
        source: Box<octomap::OctomapError>,
    },
    /// A malformed point-cloud file.
    #[cfg(feature = "pointcloud")]
    #[error("{path}: {source}")]
    PointCloud {
        /// The file.
        path: PathBuf,
        /// What was wrong (boxed, as for `Octomap`).
        #[source]
        source: Box<pointcloud::PointCloudError>,
    },
    /// A start or goal lies inside the ground filled under a point cloud or mesh
    /// ([`MapOptions::ground`]).
    #[error(
        "the {which} ({x}, {y}, {z}) m is inside the filled ground, whose top there is at z = {ground_z} m: raise it above the ground, or load with ground none"
    )]
    BelowGround {
        /// "start" or "goal".
        which: &'static str,
        /// x, metres.
        x: f64,
        /// y, metres.
        y: f64,
        /// z, metres.
        z: f64,
        /// The top of the filled ground in that column, metres.
        ground_z: f64,
    },
    /// The grid the file describes cannot be built (too many cells, bad bounds), or a `.3dmap`
    /// or scene file is malformed.
    #[error(transparent)]
    Grid(Box<GridError>),
}

impl From<GridError> for MapError {
    fn from(e: GridError) -> Self {
        match e {
            GridError::Map(inner) => *inner,
            other => Self::Grid(Box::new(other)),
        }
    }
}

impl MapError {
    /// Whether the caller's arguments are at fault (a bad option, a missing resolution), not the
    /// file: such errors are `InvalidInputError` in Python.
    pub fn is_invalid_input(&self) -> bool {
        match self {
            Self::InvalidOption { .. } | Self::NeedsResolution { .. } => true,
            Self::Grid(g) => matches!(
                **g,
                GridError::InvalidResolution { .. }
                    | GridError::NonFinitePoint { .. }
                    | GridError::EmptyGrid { .. }
            ),
            _ => false,
        }
    }
}

/// Loads the map at `path` into a [`VoxelGrid`], picking the reader from the extension (and, for
/// `.ply`, from whether the file has faces); see the [module docs](self) for the formats.
///
/// ```
/// use dastar_grid::{MapError, MapOptions, load_map};
///
/// let err = load_map("city.xyz", &MapOptions::default()).unwrap_err();
/// assert!(matches!(err, MapError::UnknownFormat { .. }));
/// ```
///
/// # Errors
/// [`MapError::InvalidOption`] when `options` fail [`MapOptions::validate`] or contradict the
/// file, [`MapError::NeedsResolution`] for a format without a cell size of its own and no
/// [`MapOptions::resolution`], [`MapError::UnknownFormat`], [`MapError::MissingFeature`], and
/// each reader's own errors (a malformed file names what is wrong and where).
pub fn load_map(path: impl AsRef<Path>, options: &MapOptions) -> Result<VoxelGrid, MapError> {
    load_map_with_report(path, options).map(|loaded| loaded.grid)
}

/// A loaded map and what its reader noticed on the way.
#[derive(Clone, Debug)]
pub struct LoadedMap {
    /// The grid.
    pub grid: VoxelGrid,
    /// The file's format.
    pub format: MapFormat,
    /// For point clouds: how many points were read, binned, NaN or outside the bounds.
    #[cfg(feature = "pointcloud")]
    pub points: Option<pointcloud::PointCloudReport>,
    /// For footprints: how many features were used and which were skipped.
    #[cfg(feature = "footprints")]
    pub footprints: Option<footprints::FootprintReport>,
    /// The ground filled under a point cloud or mesh, if any ([`MapOptions::ground`]).
    pub ground: Option<GroundSurface>,
    /// One line for the user per thing the reader decided on the file's behalf (a unit
    /// conversion).
    pub notes: Vec<String>,
    /// One line per kind of data the reader skipped (footprint features that cannot be used).
    pub warnings: Vec<String>,
}

impl LoadedMap {
    /// Refuses a start or goal (`which`) inside the filled ground.
    ///
    /// # Errors
    /// [`MapError::BelowGround`].
    pub fn refuse_below_ground(&self, which: &'static str, p: Point3<f64>) -> Result<(), MapError> {
        self.ground
            .as_ref()
            .map_or(Ok(()), |g| g.refuse_below(which, p))
    }
}

/// [`load_map`], also returning the format and, for point clouds, the
/// [`pointcloud::PointCloudReport`] of skipped points.
///
/// # Errors
/// As [`load_map`].
pub fn load_map_with_report(
    path: impl AsRef<Path>,
    options: &MapOptions,
) -> Result<LoadedMap, MapError> {
    let path = path.as_ref();
    options.validate()?;
    let format = MapFormat::detect(path)?;
    if format.needs_resolution() && options.resolution.is_none() {
        return Err(MapError::NeedsResolution {
            path: path.to_path_buf(),
            format: format.name(),
        });
    }
    #[cfg(feature = "pointcloud")]
    let mut points = None;
    #[cfg(feature = "footprints")]
    let mut footprint_report = None;
    let (mut notes, mut warnings) = (Vec::new(), Vec::new());
    let mut grid = match format {
        MapFormat::Octomap => read_octomap_file(path, options)?,
        MapFormat::PlyPoints | MapFormat::Pcd | MapFormat::Las => {
            #[cfg(feature = "pointcloud")]
            {
                let read = pointcloud::read_point_cloud(path, format, options)?;
                points = Some(read.report);
                // The caller's own unit needs no note; one read from the file does.
                let read_from_file = options.units == Units::Auto;
                if let Some(units) = read.units.filter(|u| read_from_file && !u.is_metres()) {
                    notes.push(format!(
                        "{}: coordinates in {}, converted to metres",
                        path.display(),
                        units.description
                    ));
                }
                read.grid
            }
            #[cfg(not(feature = "pointcloud"))]
            return Err(missing(path, format, "pointcloud"));
        }
        MapFormat::Mesh => read_mesh_file(path, options)?,
        MapFormat::Footprints => {
            #[cfg(feature = "footprints")]
            {
                let (grid, report) = footprints::read_footprints(path, options)?;
                warnings = report.warnings(&path.display().to_string());
                footprint_report = Some(report);
                grid
            }
            #[cfg(not(feature = "footprints"))]
            return Err(missing(path, format, "footprints"));
        }
        MapFormat::MovingAi => {
            refuse_resolution(format, 1.0, options)?;
            if options.bounds().is_some() {
                return Err(MapError::InvalidOption {
                    name: "origin",
                    reason: "a .3dmap file has its own bounds (origin 0, 1 m cells)".to_owned(),
                });
            }
            crate::read_3dmap(path)?
        }
        MapFormat::BoxScene => {
            if options.bounds().is_some() {
                return Err(MapError::InvalidOption {
                    name: "origin",
                    reason: "a box scene has its own bounds line".to_owned(),
                });
            }
            let scene = crate::read_scene(path)?;
            // `needs_resolution` was checked above.
            let resolution = options.resolution.unwrap_or(1.0);
            scene.voxelize(resolution)?
        }
    };
    let ground = match format {
        MapFormat::PlyPoints | MapFormat::Pcd | MapFormat::Las | MapFormat::Mesh => {
            ground::fill_ground(&mut grid, options.ground_for(format), options.unobserved)
        }
        _ => None,
    };
    Ok(LoadedMap {
        grid,
        format,
        #[cfg(feature = "pointcloud")]
        points,
        #[cfg(feature = "footprints")]
        footprints: footprint_report,
        ground,
        notes,
        warnings,
    })
}

/// Refuses a [`MapOptions::resolution`] other than the file's own `file_resolution`.
///
/// # Errors
/// [`MapError::InvalidOption`] naming both.
pub fn refuse_resolution(
    format: MapFormat,
    file_resolution: f64,
    options: &MapOptions,
) -> Result<(), MapError> {
    match options.resolution {
        Some(r) if (r - file_resolution).abs() > 1e-9 * file_resolution => {
            Err(MapError::InvalidOption {
                name: "resolution",
                reason: format!(
                    "a {} file has its own resolution, {file_resolution} m; got {r} m (leave it unset)",
                    format.name()
                ),
            })
        }
        _ => Ok(()),
    }
}

#[allow(dead_code, reason = "used only when some format feature is off")]
fn missing(path: &Path, format: MapFormat, feature: &'static str) -> MapError {
    MapError::MissingFeature {
        path: path.to_path_buf(),
        format: format.name(),
        feature,
    }
}

#[cfg(feature = "octomap")]
fn read_octomap_file(path: &Path, options: &MapOptions) -> Result<VoxelGrid, MapError> {
    octomap::read_octomap(path, options)
}

#[cfg(not(feature = "octomap"))]
fn read_octomap_file(path: &Path, _options: &MapOptions) -> Result<VoxelGrid, MapError> {
    Err(missing(path, MapFormat::Octomap, "octomap"))
}

#[cfg(feature = "mesh")]
fn read_mesh_file(path: &Path, options: &MapOptions) -> Result<VoxelGrid, MapError> {
    crate::formats::mesh::read_mesh(path, options).map_err(MapError::from)
}

#[cfg(not(feature = "mesh"))]
fn read_mesh_file(path: &Path, _options: &MapOptions) -> Result<VoxelGrid, MapError> {
    Err(missing(path, MapFormat::Mesh, "mesh"))
}

/// The grid a mesh or footprint read fills: the caller's `origin` and `shape` when both are
/// given; otherwise from `origin` (default: the data's min corner `lo`) to the data's max corner
/// `hi` (and `headroom_m` above it), or `shape` cells from there.
pub(crate) fn grid_over_data(
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
    lo: [f64; 3],
    hi: [f64; 3],
    resolution_m: f64,
    headroom_m: f64,
) -> crate::Result<VoxelGrid> {
    if let (Some(o), Some(dims)) = (origin, shape) {
        return VoxelGrid::new(dims, resolution_m, Point3::from(o));
    }
    let min = Point3::from(origin.unwrap_or(lo));
    crate::voxel::check_finite("grid origin", &min)?;
    let mut max = Point3::from([0, 1, 2].map(|a| hi[a].max(min[a])));
    max.z += headroom_m;
    let dims = match shape {
        Some(d) => d,
        None => crate::scene::grid_dims(&crate::Aabb { min, max }, resolution_m)?,
    };
    VoxelGrid::new(dims, resolution_m, min)
}

#[cfg(test)]
mod tests;
