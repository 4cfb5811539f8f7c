//! Wavefront OBJ through `tobj`: every object and group, polygons split into triangle fans.

use std::io::BufReader;
use std::path::Path;

use super::{TriangleMesh, malformed, open};
use crate::Result;

/// The vertices and triangles of the OBJ file `path`. Materials are not loaded.
pub(super) fn read(path: &Path) -> Result<TriangleMesh> {
    let mut reader = BufReader::new(open(path)?);
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // Occupancy needs no materials: a missing `.mtl` is not an error.
    let (models, _) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Ok((Vec::new(), std::collections::HashMap::default()))
    })
    .map_err(|e| malformed(path, format!("invalid OBJ: {e}")))?;
    let mut mesh = TriangleMesh::default();
    for model in models {
        let m = model.mesh;
        let base = mesh.vertices.len();
        if m.positions.len() % 3 != 0 {
            return Err(malformed(
                path,
                format!(
                    "object {:?} has {} coordinates, not a multiple of 3",
                    model.name,
                    m.positions.len()
                ),
            ));
        }
        mesh.vertices
            .extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        drop(m.positions);
        let count = mesh.vertices.len() - base;
        for (face, t) in m.indices.chunks_exact(3).enumerate() {
            let mut f = [0u32; 3];
            for (slot, &v) in f.iter_mut().zip(t) {
                if v as usize >= count {
                    return Err(super::MeshError::FaceIndex {
                        path: path.display().to_string(),
                        face: mesh.faces.len() + face,
                        index: u64::from(v),
                        vertices: count,
                    }
                    .into());
                }
                *slot = u32::try_from(base + v as usize).map_err(|_| {
                    malformed(path, "more than 2^32 vertices in all objects together")
                })?;
            }
            mesh.faces.push(f);
        }
    }
    Ok(mesh)
}
