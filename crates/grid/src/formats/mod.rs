//! Map file formats beyond `.3dmap`: one module per format family, each behind a cargo feature.

#[cfg(feature = "footprints")]
pub mod footprints;
#[cfg(feature = "mesh")]
pub mod mesh;

// GEO-STUB: replaced by the maps helper's definition at merge
/// How a mesh is voxelized.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MeshFill {
    /// Solid when the mesh is closed (every edge shared by exactly two faces), else surface.
    #[default]
    Auto,
    /// Only the cells the triangles touch.
    Surface,
    /// The touched cells and every cell whose centre lies inside the mesh.
    Solid,
}

// GEO-STUB: replaced by the maps helper's definition at merge
/// How a map file becomes a grid.
#[derive(Clone, Debug, PartialEq)]
pub struct MapOptions {
    /// Cell size, metres.
    pub resolution: Option<f64>,
    /// The grid's min corner, metres.
    pub origin: Option<[f64; 3]>,
    /// Cells along x, y and z.
    pub shape: Option<[u32; 3]>,
    /// Mesh fill.
    pub fill: MeshFill,
    /// WGS84 `(lon, lat)` degrees of the local origin of lon/lat footprints.
    pub origin_lonlat: Option<(f64, f64)>,
    /// The property holding a footprint's height in metres.
    pub height_key: String,
    /// Height of a footprint with no height property, metres.
    pub default_height_m: Option<f64>,
}

// GEO-STUB: replaced by the maps helper's definition at merge
impl Default for MapOptions {
    fn default() -> Self {
        Self {
            resolution: None,
            origin: None,
            shape: None,
            fill: MeshFill::Auto,
            origin_lonlat: None,
            height_key: "height".to_owned(),
            default_height_m: None,
        }
    }
}
