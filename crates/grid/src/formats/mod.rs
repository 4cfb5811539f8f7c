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

#[cfg(feature = "footprints")]
pub mod footprints;
#[cfg(feature = "mesh")]
pub mod mesh;
#[cfg(feature = "octomap")]
pub mod octomap;
#[cfg(feature = "pointcloud")]
pub mod pointcloud;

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
    /// `building:levels`, metres. Default `None` (such a footprint is an error).
    pub default_height_m: Option<f64>,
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
    /// positive finite number, an empty height key.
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
        Ok(())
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
    let grid = match format {
        MapFormat::Octomap => read_octomap_file(path, options)?,
        MapFormat::PlyPoints | MapFormat::Pcd | MapFormat::Las => {
            #[cfg(feature = "pointcloud")]
            {
                let (grid, report) = pointcloud::read_point_cloud(path, format, options)?;
                points = Some(report);
                grid
            }
            #[cfg(not(feature = "pointcloud"))]
            return Err(missing(path, format, "pointcloud"));
        }
        MapFormat::Mesh => read_mesh_file(path, options)?,
        MapFormat::Footprints => read_footprints_file(path, options)?,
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
    Ok(LoadedMap {
        grid,
        format,
        #[cfg(feature = "pointcloud")]
        points,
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

#[cfg(feature = "footprints")]
fn read_footprints_file(path: &Path, options: &MapOptions) -> Result<VoxelGrid, MapError> {
    crate::formats::footprints::read_footprints(path, options).map_err(MapError::from)
}

#[cfg(not(feature = "footprints"))]
fn read_footprints_file(path: &Path, _options: &MapOptions) -> Result<VoxelGrid, MapError> {
    Err(missing(path, MapFormat::Footprints, "footprints"))
}

/// The grid a mesh or footprint read fills: the caller's `origin` and `shape` when both are
/// given; otherwise from `origin` (default: the data's min corner `lo`) to the data's max corner
/// `hi`, or `shape` cells from there.
pub(crate) fn grid_over_data(
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
    lo: [f64; 3],
    hi: [f64; 3],
    resolution_m: f64,
) -> crate::Result<VoxelGrid> {
    if let (Some(o), Some(dims)) = (origin, shape) {
        return VoxelGrid::new(dims, resolution_m, Point3::from(o));
    }
    let min = Point3::from(origin.unwrap_or(lo));
    crate::voxel::check_finite("grid origin", &min)?;
    let max = Point3::from([0, 1, 2].map(|a| hi[a].max(min[a])));
    let dims = match shape {
        Some(d) => d,
        None => crate::scene::grid_dims(&crate::Aabb { min, max }, resolution_m)?,
    };
    VoxelGrid::new(dims, resolution_m, min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_validated() {
        let bad = [
            MapOptions {
                resolution: Some(0.0),
                ..MapOptions::default()
            },
            MapOptions {
                resolution: Some(f64::NAN),
                ..MapOptions::default()
            },
            MapOptions {
                origin: Some(Point3::new(f64::INFINITY, 0.0, 0.0)),
                shape: Some([1, 1, 1]),
                ..MapOptions::default()
            },
            MapOptions {
                origin: Some(Point3::origin()),
                ..MapOptions::default()
            },
            MapOptions {
                origin: Some(Point3::origin()),
                shape: Some([1, 0, 1]),
                ..MapOptions::default()
            },
            MapOptions {
                min_points: 0,
                ..MapOptions::default()
            },
            MapOptions {
                min_points: 256,
                ..MapOptions::default()
            },
            MapOptions {
                origin_lonlat: Some((181.0, 0.0)),
                ..MapOptions::default()
            },
            MapOptions {
                origin_lonlat: Some((0.0, -90.5)),
                ..MapOptions::default()
            },
            MapOptions {
                origin_lonlat: Some((f64::NAN, 0.0)),
                ..MapOptions::default()
            },
            MapOptions {
                default_height_m: Some(-1.0),
                ..MapOptions::default()
            },
        ];
        for options in bad {
            let err = options.validate().expect_err("invalid");
            assert!(err.is_invalid_input(), "{err}");
            assert!(err.to_string().starts_with("invalid map option"), "{err}");
        }
        MapOptions {
            origin_lonlat: Some((-180.0, 90.0)),
            ..MapOptions::default()
        }
        .validate()
        .expect("edges of the range are valid");
    }

    #[test]
    fn formats_come_from_the_extension() {
        let cases = [
            ("a.BT", MapFormat::Octomap),
            ("a.pcd", MapFormat::Pcd),
            ("a.laz", MapFormat::Las),
            ("a.STL", MapFormat::Mesh),
            ("a.geojson", MapFormat::Footprints),
            ("a.3dmap", MapFormat::MovingAi),
            ("a.txt", MapFormat::BoxScene),
        ];
        for (name, format) in cases {
            assert_eq!(MapFormat::detect(Path::new(name)).expect(name), format);
        }
        let err = load_map("a.xyz", &MapOptions::default()).expect_err("unknown");
        assert!(
            err.to_string().contains("unknown map format \"xyz\""),
            "{err}"
        );
    }

    #[test]
    fn point_formats_need_a_resolution() {
        let err = load_map("/nonexistent/a.pcd", &MapOptions::default()).expect_err("no res");
        assert!(matches!(err, MapError::NeedsResolution { .. }), "{err}");
        assert!(err.is_invalid_input());
    }

    #[cfg(not(feature = "mesh"))]
    #[test]
    fn a_missing_feature_is_named() {
        let options = MapOptions {
            resolution: Some(1.0),
            ..MapOptions::default()
        };
        let err = load_map("/nonexistent/a.obj", &options).expect_err("no mesh feature");
        assert!(err.to_string().contains("cargo feature `mesh`"), "{err}");
    }
}
