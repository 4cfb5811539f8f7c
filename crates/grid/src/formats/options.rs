//! [`MapOptions`], how [`super::load_map`] turns a file into a grid, and the choices it holds.

use nalgebra::Point3;

use super::{MapError, MapFormat};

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

/// How [`load_map`](super::load_map) turns a file into a [`VoxelGrid`](crate::VoxelGrid). Every
/// field has a default; each format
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
