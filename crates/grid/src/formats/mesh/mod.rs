//! Triangle meshes (OBJ, STL, glTF/GLB, PLY with faces) voxelized conservatively.
//!
//! Every cell that a triangle touches, its closed cube included, is occupied: the triangle is
//! clipped exactly to each row of cells ([`triangle_box_overlap`] is the same test per cell), so
//! no thin wall or sliver slips between samples. With [`MeshFill::Solid`] the cells whose centre
//! lies inside the mesh are occupied too (parity along each row of cells), and with
//! [`MeshFill::Auto`] that happens when the mesh is closed: every edge, after merging vertices
//! at equal positions, shared by exactly two faces. Surface ∪ inside-centres is then exactly
//! the set of cells the solid overlaps: a cell that overlaps the solid but whose centre is
//! outside contains a surface point.
//!
//! The grid covers the mesh's bounding box from its min corner, or the caller's `origin` and
//! `shape`; triangles outside the grid are cut off. Without a resolution a file is read at its
//! longest side over 1000 ([`read_mesh_sized`]).
//!
//! ```
//! use dastar_grid::formats::MeshFill;
//! use dastar_grid::formats::mesh::voxelize_mesh;
//!
//! // A tetrahedron with one corner at the origin and legs of 4 m, at 1 m cells.
//! let vertices = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 4.0]];
//! let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
//! let surface = voxelize_mesh(&vertices, &faces, 1.0, None, None, MeshFill::Surface)?;
//! let solid = voxelize_mesh(&vertices, &faces, 1.0, None, None, MeshFill::Auto)?;
//! assert_eq!(surface.dims(), [4, 4, 4]);
//! assert!(solid.occupied_count() >= surface.occupied_count());
//! # Ok::<(), dastar_grid::GridError>(())
//! ```

mod gltf;
mod obj;
mod ply;
mod stl;
mod voxelize;

use std::path::Path;

pub use voxelize::triangle_box_overlap;

use crate::formats::cell_size::{CellSize, CellSizeBasis};
use crate::formats::{MapOptions, MeshFill, UpAxis};
use crate::{GridError, Result, VoxelGrid};

/// The most faces or vertices a mesh file may declare (PLY headers, glTF accessors) before
/// anything is allocated for them: 2³² − 1, what a `u32` index addresses.
pub const MAX_MESH_ELEMENTS: u64 = u32::MAX as u64;

/// The name errors give a mesh passed in memory.
const MEMORY: &str = "<memory>";

/// What can be wrong with a mesh or its file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file is not a valid mesh of its format.
    #[error("{path}: {message}")]
    Malformed {
        /// The file.
        path: String,
        /// What was wrong, with the value.
        message: String,
    },
    /// The extension names no mesh format this reader knows.
    #[error("{path}: not a mesh file (expected .obj, .stl, .gltf, .glb or .ply)")]
    UnknownFormat {
        /// The file.
        path: String,
    },
    /// A face refers to a vertex that does not exist.
    #[error("{path}: face {face} refers to vertex {index}, but there are {vertices} vertices")]
    FaceIndex {
        /// The file, or `<memory>`.
        path: String,
        /// The face, 0-based.
        face: usize,
        /// The index given.
        index: u64,
        /// Vertices there are.
        vertices: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{path}: vertex {vertex} must be finite, got ({x}, {y}, {z})")]
    NonFiniteVertex {
        /// The file, or `<memory>`.
        path: String,
        /// The vertex, 0-based.
        vertex: usize,
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
    /// A count in the file would need an absurd allocation; refused before allocating.
    #[error("{path}: {what} count {count} exceeds the limit of {max}")]
    TooLarge {
        /// The file.
        path: String,
        /// What is counted.
        what: &'static str,
        /// The count given.
        count: u64,
        /// The limit.
        max: u64,
    },
    /// The mesh has no triangles and no `origin` and `shape` say where the grid is.
    #[error("{path}: the mesh has no triangles, so it has no extent (give origin and shape)")]
    NoTriangles {
        /// The file, or `<memory>`.
        path: String,
    },
    /// The caller's origin and shape (which count cells) came without a resolution.
    #[error("{path}: a mesh with origin and shape needs a resolution (metres per cell)")]
    NoResolution {
        /// The file.
        path: String,
    },
}

impl MeshError {
    /// Whether the error is in a file's content, not in the caller's arguments (settings, or
    /// the arrays given to [`voxelize_mesh`]).
    pub fn is_format_error(&self) -> bool {
        match self {
            Self::NoResolution { .. } => false,
            Self::FaceIndex { path, .. }
            | Self::NonFiniteVertex { path, .. }
            | Self::NoTriangles { path } => path != MEMORY,
            _ => true,
        }
    }
}

/// Vertices and triangles, indices checked against the vertices.
#[derive(Clone, Debug, Default)]
pub(crate) struct TriangleMesh {
    pub(crate) vertices: Vec<[f64; 3]>,
    pub(crate) faces: Vec<[u32; 3]>,
}

/// Checks that every vertex is finite and every face index names a vertex.
fn check_mesh(path: &str, vertices: &[[f64; 3]], faces: &[[u32; 3]]) -> Result<(), MeshError> {
    if let Some((vertex, &[x, y, z])) = vertices
        .iter()
        .enumerate()
        .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
    {
        return Err(MeshError::NonFiniteVertex {
            path: path.to_owned(),
            vertex,
            x,
            y,
            z,
        });
    }
    for (face, f) in faces.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&v| v as usize >= vertices.len()) {
            return Err(MeshError::FaceIndex {
                path: path.to_owned(),
                face,
                index: u64::from(index),
                vertices: vertices.len(),
            });
        }
    }
    Ok(())
}

/// Voxelizes the triangles `faces` (indices into `vertices`, metres) at `resolution_m`.
///
/// The grid's min corner is `origin` or the mesh's min corner; its size `shape` or enough cells
/// to reach the mesh's max corner. Every cell a triangle touches is occupied; `fill` adds the
/// inside (see the [module docs](self)).
///
/// # Errors
/// [`MeshError::NonFiniteVertex`], [`MeshError::FaceIndex`] and [`MeshError::NoTriangles`] (as
/// [`GridError::Mesh`]); [`GridError::InvalidResolution`], [`GridError::NonFinitePoint`] for a
/// bad origin and [`GridError::TooManyCells`] (checked before allocating).
pub fn voxelize_mesh(
    vertices: &[[f64; 3]],
    faces: &[[u32; 3]],
    resolution_m: f64,
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
    fill: MeshFill,
) -> Result<VoxelGrid> {
    check_mesh(MEMORY, vertices, faces)?;
    let bounds = Bounds {
        origin,
        shape,
        headroom_m: 0.0,
    };
    voxelize_checked(MEMORY, vertices, faces, resolution_m, bounds, fill)
}

/// Where the grid of a mesh lies: see [`voxelize_mesh`].
#[derive(Clone, Copy)]
struct Bounds {
    origin: Option<[f64; 3]>,
    shape: Option<[u32; 3]>,
    /// Free space above the mesh, metres, with bounds from the data.
    headroom_m: f64,
}

/// [`voxelize_mesh`] of a mesh already checked by [`check_mesh`].
fn voxelize_checked(
    path: &str,
    vertices: &[[f64; 3]],
    faces: &[[u32; 3]],
    resolution_m: f64,
    bounds: Bounds,
    fill: MeshFill,
) -> Result<VoxelGrid> {
    let Bounds {
        origin,
        shape,
        headroom_m,
    } = bounds;
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(GridError::InvalidResolution {
            value: resolution_m,
        });
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in faces.iter().flatten() {
        let p = vertices[*v as usize];
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    // Without caller bounds the data give them, so there must be some.
    if faces.is_empty() && (origin.is_none() || shape.is_none()) {
        return Err(MeshError::NoTriangles {
            path: path.to_owned(),
        }
        .into());
    }
    let mut grid = crate::formats::grid_over_data(origin, shape, lo, hi, resolution_m, headroom_m)?;
    let o = grid.origin();
    let to_cells = |p: [f64; 3]| {
        [
            (p[0] - o.x) / resolution_m,
            (p[1] - o.y) / resolution_m,
            (p[2] - o.z) / resolution_m,
        ]
    };
    let cells = |f: &[u32; 3]| f.map(|v| to_cells(vertices[v as usize]));
    for f in faces {
        voxelize::mark_triangle(&mut grid, &cells(f));
    }
    let solid = match fill {
        MeshFill::Surface => false,
        MeshFill::Solid => true,
        MeshFill::Auto => is_closed(vertices, faces),
    };
    if solid {
        voxelize::fill_solid(&mut grid, faces.iter().map(cells));
    }
    Ok(grid)
}

/// Whether every edge of the mesh is shared by exactly two faces, vertices at the same position
/// counting as one (STL repeats them per face; OBJ and glTF exporters split them at seams).
/// Faces with a repeated vertex have no area and are left out.
pub fn is_closed(vertices: &[[f64; 3]], faces: &[[u32; 3]]) -> bool {
    use std::collections::HashMap;
    // `+ 0.0` maps -0.0 to 0.0, so both are one position.
    let key = |v: &[f64; 3]| v.map(|c| (c + 0.0).to_bits());
    let mut ids: HashMap<[u64; 3], u32> = HashMap::with_capacity(vertices.len());
    let canonical: Vec<u32> = vertices
        .iter()
        .map(|v| {
            let next = ids.len() as u32;
            *ids.entry(key(v)).or_insert(next)
        })
        .collect();
    drop(ids);
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(faces.len() * 3);
    for f in faces {
        let c = f.map(|v| canonical[v as usize]);
        if c[0] == c[1] || c[1] == c[2] || c[2] == c[0] {
            continue;
        }
        for e in 0..3 {
            let (a, b) = (c[e], c[(e + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    if edges.is_empty() {
        return false;
    }
    edges.sort_unstable();
    edges.chunk_by(|a, b| a == b).all(|run| run.len() == 2)
}

/// The mesh formats, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Obj,
    Stl,
    Gltf,
    Ply,
}

fn format_of(path: &Path) -> Option<Format> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "obj" => Some(Format::Obj),
        "stl" => Some(Format::Stl),
        "gltf" | "glb" => Some(Format::Gltf),
        "ply" => Some(Format::Ply),
        _ => None,
    }
}

/// Reads the mesh file `path` (`.obj`, `.stl` ascii or binary, `.gltf`/`.glb`, `.ply` with
/// faces) and voxelizes it with `opts.resolution`, `opts.origin`, `opts.shape`,
/// `opts.headroom_m`, `opts.up_axis` and `opts.fill` (see [`voxelize_mesh`]); without a
/// resolution, at the mesh's longest side over 1000 ([`read_mesh_sized`]).
///
/// Only the vertices and triangles are kept in memory, never the whole file (except a glTF
/// buffer, which is the triangles).
///
/// # Errors
/// [`MeshError::NoResolution`] for `origin` and `shape` without a resolution,
/// [`MeshError::UnknownFormat`], [`MeshError::Malformed`] (naming the file and what was wrong),
/// and as [`voxelize_mesh`]; [`GridError::Io`] when the file cannot be read.
pub fn read_mesh(path: &Path, opts: &MapOptions) -> Result<VoxelGrid> {
    read_mesh_sized(path, opts).map(|(grid, _)| grid)
}

/// [`read_mesh`], also returning the cell size chosen when `opts.resolution` is `None`: the
/// longest side of the mesh's bounding box over 1000, on the 1-2-5 series
/// ([`crate::formats::cell_size`]).
///
/// # Errors
/// As [`read_mesh`].
pub fn read_mesh_sized(path: &Path, opts: &MapOptions) -> Result<(VoxelGrid, Option<CellSize>)> {
    let name = path.display().to_string();
    if opts.resolution.is_none() && opts.bounds().is_some() {
        return Err(MeshError::NoResolution { path: name }.into());
    }
    let format = format_of(path).ok_or(MeshError::UnknownFormat { path: name.clone() })?;
    let mut mesh = load_mesh(path)?;
    check_mesh(&name, &mesh.vertices, &mesh.faces)?;
    let y_up = match opts.up_axis {
        UpAxis::Auto => format == Format::Gltf,
        UpAxis::Y => true,
        UpAxis::Z => false,
    };
    if y_up {
        // +y up to +z up: a quarter turn about x, (x, y, z) -> (x, -z, y); right-handed both.
        for v in &mut mesh.vertices {
            *v = [v[0], -v[2], v[1]];
        }
    }
    let bounds = Bounds {
        origin: opts.origin.map(Into::into),
        shape: opts.shape,
        headroom_m: opts.headroom_m.unwrap_or(0.0),
    };
    let chosen = match opts.resolution {
        Some(_) => None,
        None => Some(extent_cell_size(&mesh, bounds.headroom_m)),
    };
    let resolution = opts
        .resolution
        .or(chosen.map(|c| c.resolution_m))
        .unwrap_or(1.0);
    let grid = voxelize_checked(
        &name,
        &mesh.vertices,
        &mesh.faces,
        resolution,
        bounds,
        opts.fill,
    )?;
    Ok((grid, chosen))
}

/// The default cell size of `mesh`: its triangles' longest side over 1000, with `headroom_m`
/// above counted against the cell cap. A mesh without triangles gets the finest size; it is
/// refused afterwards for having no extent.
fn extent_cell_size(mesh: &TriangleMesh, headroom_m: f64) -> CellSize {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for v in mesh.faces.iter().flatten() {
        let p = mesh.vertices[*v as usize];
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    if mesh.faces.is_empty() {
        (lo, hi) = ([0.0; 3], [0.0; 3]);
    }
    let longest_side_m = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    let basis = CellSizeBasis::MeshExtent { longest_side_m };
    CellSize::choose(longest_side_m / 1000.0, basis, lo, hi, headroom_m)
}

/// The vertices and triangles of the mesh file `path`, not yet checked.
pub(crate) fn load_mesh(path: &Path) -> Result<TriangleMesh> {
    let name = path.display().to_string();
    let format = format_of(path).ok_or(MeshError::UnknownFormat { path: name })?;
    match format {
        Format::Obj => obj::read(path),
        Format::Stl => stl::read(path),
        Format::Gltf => gltf::read(path),
        Format::Ply => ply::read(path),
    }
}

/// Opens `path` for reading, or [`GridError::Io`].
fn open(path: &Path) -> Result<std::fs::File> {
    std::fs::File::open(path).map_err(|source| GridError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A [`MeshError::Malformed`] for `path`.
fn malformed(path: &Path, message: impl Into<String>) -> GridError {
    MeshError::Malformed {
        path: path.display().to_string(),
        message: message.into(),
    }
    .into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    fn tetra() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        (
            vec![
                [0.0, 0.0, 0.0],
                [4.0, 0.0, 0.0],
                [0.0, 4.0, 0.0],
                [0.0, 0.0, 4.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
    }

    #[test]
    fn closed_and_open_meshes() {
        let (v, f) = tetra();
        assert!(is_closed(&v, &f));
        assert!(!is_closed(&v, &f[..3]));
        // The same tetrahedron with every face on its own vertices (as STL stores it).
        let split: Vec<[f64; 3]> = f.iter().flat_map(|t| t.map(|i| v[i as usize])).collect();
        let faces: Vec<[u32; 3]> = (0..4).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        assert!(is_closed(&split, &faces));
    }

    #[test]
    fn auto_fills_closed_meshes_only() {
        let (v, f) = tetra();
        let surface = voxelize_mesh(&v, &f, 0.5, None, None, MeshFill::Surface).unwrap();
        let auto = voxelize_mesh(&v, &f, 0.5, None, None, MeshFill::Auto).unwrap();
        let solid = voxelize_mesh(&v, &f, 0.5, None, None, MeshFill::Solid).unwrap();
        assert_eq!(auto, solid);
        assert!(solid.occupied_count() > surface.occupied_count());
        // The cell [0.5, 1]³ m is inside, touching no face (its corner sums stay below 4).
        let inside = solid.world_to_cell(Point3::new(0.75, 0.75, 0.75)).unwrap();
        assert!(solid.is_occupied(inside) && !surface.is_occupied(inside));
        let open = voxelize_mesh(&v, &f[..3], 0.5, None, None, MeshFill::Auto).unwrap();
        let open_surface = voxelize_mesh(&v, &f[..3], 0.5, None, None, MeshFill::Surface).unwrap();
        assert_eq!(open, open_surface);
    }

    #[test]
    fn bad_meshes_are_typed_errors() {
        let (v, f) = tetra();
        let err = voxelize_mesh(&v, &[[0, 1, 7]], 1.0, None, None, MeshFill::Auto).unwrap_err();
        assert!(matches!(
            err,
            GridError::Mesh(MeshError::FaceIndex {
                face: 0,
                index: 7,
                vertices: 4,
                ..
            })
        ));
        let mut nan = v.clone();
        nan[2][1] = f64::NAN;
        let err = voxelize_mesh(&nan, &f, 1.0, None, None, MeshFill::Auto).unwrap_err();
        assert!(matches!(
            err,
            GridError::Mesh(MeshError::NonFiniteVertex { vertex: 2, .. })
        ));
        let mut inf = v.clone();
        inf[3][0] = f64::INFINITY;
        assert!(voxelize_mesh(&inf, &f, 1.0, None, None, MeshFill::Auto).is_err());
        let err = voxelize_mesh(&v, &[], 1.0, None, None, MeshFill::Auto).unwrap_err();
        assert!(matches!(
            err,
            GridError::Mesh(MeshError::NoTriangles { .. })
        ));
        let err = voxelize_mesh(&v, &f, 0.0, None, None, MeshFill::Auto).unwrap_err();
        assert!(matches!(err, GridError::InvalidResolution { .. }));
        let err = voxelize_mesh(&v, &f, 1e-9, None, None, MeshFill::Auto).unwrap_err();
        assert!(matches!(err, GridError::TooManyCells { .. }));
    }

    #[test]
    fn caller_bounds_crop_the_mesh() {
        let (v, f) = tetra();
        let grid = voxelize_mesh(
            &v,
            &f,
            1.0,
            Some([-2.0, -2.0, -2.0]),
            Some([4, 4, 4]),
            MeshFill::Surface,
        )
        .unwrap();
        assert_eq!(grid.dims(), [4, 4, 4]);
        assert_eq!(grid.origin(), Point3::new(-2.0, -2.0, -2.0));
        // Cells from -2 to 2 m: the tetrahedron's corner at 0 touches cells 1 and 2 on each axis.
        assert!(
            grid.occupied_cells()
                .all(|c| c.i >= 1 && c.j >= 1 && c.k >= 1)
        );
        assert!(grid.is_occupied(crate::GridIndex::new(2, 2, 2)));
        assert!(grid.is_occupied(crate::GridIndex::new(1, 1, 1)));
    }
}
