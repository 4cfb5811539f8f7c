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

pub use cell_size::{CellSize, CellSizeBasis, DEFAULT_CELL_CAP};
pub use ground::GroundSurface;
pub use options::{
    AIRBORNE_HEADROOM_M, Ground, MapOptions, MeshFill, Units, UnknownSpace, Unobserved, UpAxis,
};
pub use scalar::Scalar;

pub mod cell_size;
#[cfg(feature = "footprints")]
pub mod footprints;
mod ground;
#[cfg(feature = "mesh")]
pub mod mesh;
pub mod movingai;
#[cfg(feature = "octomap")]
pub mod octomap;
mod options;
#[cfg(any(feature = "mesh", feature = "pointcloud"))]
pub mod ply;
#[cfg(feature = "pointcloud")]
pub mod pointcloud;
mod scalar;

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
    /// The box-scene text format of `dastar compare --scene`.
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

    /// Whether the format has no cell size of its own, so [`load_map`] chooses one from the
    /// data when [`MapOptions::resolution`] is `None` ([`cell_size`]).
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
    /// The caller's bounds (origin and shape, which count cells) were given without a cell
    /// size, for a format that has none of its own.
    #[error(
        "{path}: a {format} map with the caller's bounds needs a resolution (cell size in metres): give --resolution or resolution="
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
/// file, [`MapError::NeedsResolution`] for `origin` and `shape` without a resolution (for a
/// format without a cell size of its own), [`MapError::UnknownFormat`],
/// [`MapError::MissingFeature`], and each reader's own errors (a malformed file names what is
/// wrong and where). Without a resolution, such a format gets one from its data
/// ([`cell_size`]), reported in [`LoadedMap::cell_size`].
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
    /// The cell size chosen from the data when [`MapOptions::resolution`] was `None` (not for
    /// formats with a cell size of their own), and why.
    pub cell_size: Option<CellSize>,
    /// One line for the user per thing the reader decided on the file's behalf (a unit
    /// conversion, the lon/lat origin of footprints); the cell size is in
    /// [`LoadedMap::cell_size`].
    pub notes: Vec<String>,
    /// One line per kind of data the reader skipped (footprint features that cannot be used).
    pub warnings: Vec<String>,
}

impl LoadedMap {
    /// `(longitude, latitude)`, degrees: the geographic origin of the grid's local metres, for
    /// footprints in longitude and latitude (given in [`MapOptions::origin_lonlat`] or chosen
    /// at the data's centre); `None` for a map in metres. The origin of a
    /// geographic frame (`geo::GeoFrame`) over the grid.
    pub fn origin_lonlat(&self) -> Option<(f64, f64)> {
        #[cfg(feature = "footprints")]
        return self.footprints.as_ref().and_then(|r| r.origin_lonlat);
        #[cfg(not(feature = "footprints"))]
        None
    }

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
    if format.needs_resolution() && options.resolution.is_none() && options.bounds().is_some() {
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
    let mut cell_size = None;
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
                cell_size = read.cell_size;
                read.grid
            }
            #[cfg(not(feature = "pointcloud"))]
            return Err(missing(path, format, "pointcloud"));
        }
        MapFormat::Mesh => {
            let (grid, chosen) = read_mesh_file(path, options)?;
            cell_size = chosen;
            grid
        }
        MapFormat::Footprints => {
            #[cfg(feature = "footprints")]
            {
                let (grid, report, chosen) = footprints::read_footprints_sized(path, options)?;
                warnings = report.warnings(&path.display().to_string());
                notes.extend(report.origin_note(&path.display().to_string()));
                cell_size = chosen;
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
            if options.resolution.is_none() {
                cell_size = Some(scene_cell_size(&scene));
            }
            let resolution = options
                .resolution
                .or(cell_size.map(|c| c.resolution_m))
                .unwrap_or(cell_size::SCENE_CELL_M);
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
        cell_size,
        notes,
        warnings,
    })
}

/// The default cell size of a box scene: [`cell_size::SCENE_CELL_M`], coarser past the cap.
fn scene_cell_size(scene: &crate::Scene) -> CellSize {
    let b = scene.bounds();
    let (lo, hi) = (b.min.into(), b.max.into());
    CellSize::choose(cell_size::SCENE_CELL_M, CellSizeBasis::Scene, lo, hi, 0.0)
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

#[cfg_attr(
    all(
        feature = "octomap",
        feature = "pointcloud",
        feature = "mesh",
        feature = "footprints"
    ),
    expect(dead_code, reason = "used only when some format feature is off")
)]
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
fn read_mesh_file(
    path: &Path,
    options: &MapOptions,
) -> Result<(VoxelGrid, Option<CellSize>), MapError> {
    crate::formats::mesh::read_mesh_sized(path, options).map_err(MapError::from)
}

#[cfg(not(feature = "mesh"))]
fn read_mesh_file(
    path: &Path,
    _options: &MapOptions,
) -> Result<(VoxelGrid, Option<CellSize>), MapError> {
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
