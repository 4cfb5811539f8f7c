//! STL, ascii or binary, through `stl_io`'s streaming reader: triangles are read one at a
//! time and their corners merged by position as they come, so the file is never held whole.

use std::collections::HashMap;
use std::io::BufReader;
use std::path::Path;

use super::{TriangleMesh, malformed, open};
use crate::Result;

/// The vertices and triangles of the STL file `path`.
pub(super) fn read(path: &Path) -> Result<TriangleMesh> {
    let mut reader = BufReader::new(open(path)?);
    let triangles = stl_io::create_stl_reader(&mut reader)
        .map_err(|e| malformed(path, format!("invalid STL: {e}")))?;
    let mut mesh = TriangleMesh::default();
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    for (n, t) in triangles.enumerate() {
        let t = t.map_err(|e| malformed(path, format!("invalid STL triangle {n}: {e}")))?;
        let mut face = [0u32; 3];
        for (slot, v) in face.iter_mut().zip(t.vertices) {
            let v: [f32; 3] = v.into();
            // `+ 0.0` maps -0.0 to 0.0, so both are one position.
            let key = v.map(|c| (c + 0.0).to_bits());
            let next = u32::try_from(mesh.vertices.len())
                .map_err(|_| malformed(path, "more than 2^32 distinct vertices"))?;
            *slot = *ids.entry(key).or_insert_with(|| {
                mesh.vertices.push(v.map(f64::from));
                next
            });
        }
        mesh.faces.push(face);
    }
    Ok(mesh)
}
