//! Wavefront OBJ through `tobj`: every object and group, polygons split into triangle fans.

use std::io::{self, BufRead, BufReader, Read};
use std::path::Path;

use super::{TriangleMesh, malformed, open};
use crate::Result;

/// The vertices and triangles of the OBJ file `path`. Materials, texture coordinates and
/// normals are not loaded.
pub(super) fn read(path: &Path) -> Result<TriangleMesh> {
    let mut reader = BufReader::new(GeometryOnly::new(BufReader::new(open(path)?)));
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

/// An OBJ stream without its `vt` and `vn` lines (texture coordinates and normals, which
/// occupancy does not need).
///
/// tobj 4.0.5 bounds-checks a face's texture-coordinate and normal indices with unchecked
/// arithmetic (`vt * 2 + 1`), and a relative index past the start (`f 1/-9` after one `vt`)
/// becomes `usize::MAX − 7`: an overflow panic, or in release a wrapped check and an
/// out-of-bounds panic (found by `make fuzz`, target `load_obj`). Without those lines tobj
/// skips that code. Lines are split and classified as tobj reads them: `lines()`, then the
/// first whitespace-separated word.
struct GeometryOnly<R> {
    inner: R,
    /// The line being handed out, and how much of it has been.
    line: Vec<u8>,
    at: usize,
}

impl<R> GeometryOnly<R> {
    fn new(inner: R) -> Self {
        Self {
            inner,
            line: Vec::new(),
            at: 0,
        }
    }
}

impl<R: BufRead> Read for GeometryOnly<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        while self.at == self.line.len() {
            self.line.clear();
            self.at = 0;
            if self.inner.read_until(b'\n', &mut self.line)? == 0 {
                return Ok(0);
            }
            let skipped = std::str::from_utf8(&self.line)
                .is_ok_and(|l| matches!(l.split_whitespace().next(), Some("vt" | "vn")));
            if skipped {
                self.line.clear();
            }
        }
        let n = (self.line.len() - self.at).min(buf.len());
        buf[..n].copy_from_slice(&self.line[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_text(text: &str) -> Result<TriangleMesh> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.obj");
        std::fs::write(&path, text).unwrap();
        read(&path)
    }

    #[test]
    fn relative_texcoord_and_normal_indices_past_the_start_do_not_panic() {
        // The fuzzer's input, reduced: tobj overflowed on `-9` (one texture coordinate, one
        // normal). The geometry is all there is to read.
        for face in [
            "f 1/-9 2/1 3/1",
            "f 1//-9 2//1 3//1",
            "f 1/-9/-9 2/1/1 3/1/1",
        ] {
            let text = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n{face}\n");
            let mesh = read_text(&text).unwrap();
            assert_eq!(mesh.vertices.len(), 3, "{face}");
            assert_eq!(mesh.faces, vec![[0, 1, 2]], "{face}");
        }
    }

    #[test]
    fn only_texcoord_and_normal_lines_are_dropped() {
        let text = "v 0 0 0\r\nv 2 0 0\n  vt 0.5 0.5\nv 0 2 0\n\tvn 0 0 1\nvtx 1\nf 1/1/1 2/1/1 3/1/1\nv 0 0 2\nf 1 2 4";
        let mesh = read_text(text).unwrap();
        assert_eq!(mesh.vertices.len(), 4);
        assert_eq!(mesh.faces, vec![[0, 1, 2], [0, 1, 3]]);
    }
}
