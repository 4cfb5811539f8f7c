//! PLY meshes: ascii and binary of either endianness, `x y z` of any numeric type, faces as a
//! `vertex_indices` (or `vertex_index`) list, polygons split into triangle fans. Other elements
//! and properties are read past. The header is [`crate::formats::ply`]'s, shared with the
//! point-cloud reader; the body is streamed, and nothing is allocated from a header count
//! before the data is there.

use std::io::{BufRead, BufReader};
use std::path::Path;

use super::{MAX_MESH_ELEMENTS, MeshError, TriangleMesh, malformed, open};
use crate::formats::Scalar;
use crate::formats::ply::{HeaderError, PlyEncoding, PlyHeader, PropertyKind};
use crate::{GridError, Result};

/// Most elements reserved up front from a header count; more grow as the data arrives.
const RESERVE_LIMIT: usize = 1 << 20;

/// The header of a PLY file, the reader left at the first byte of the body; element counts
/// past [`MAX_MESH_ELEMENTS`] refused.
fn read_header(path: &Path, r: &mut impl BufRead) -> Result<PlyHeader> {
    let header = crate::formats::ply::read_header(r).map_err(|e| match e {
        HeaderError::Io(source) => io(path, source),
        e @ HeaderError::Line { .. } => malformed(path, format!("PLY {e}")),
    })?;
    if let Some(e) = header.elements.iter().find(|e| e.count > MAX_MESH_ELEMENTS) {
        return Err(MeshError::TooLarge {
            path: path.display().to_string(),
            what: "PLY element",
            count: e.count,
            max: MAX_MESH_ELEMENTS,
        }
        .into());
    }
    Ok(header)
}

/// Reads scalars from the body in one encoding.
struct Body<R> {
    r: R,
    encoding: PlyEncoding,
    /// The current ascii line's words not yet read, and its number.
    words: std::vec::IntoIter<String>,
    line: String,
}

impl<R: BufRead> Body<R> {
    fn next(&mut self, path: &Path, ty: Scalar) -> Result<Option<f64>> {
        match self.encoding {
            PlyEncoding::Ascii => loop {
                if let Some(w) = self.words.next() {
                    let v: f64 = w
                        .parse()
                        .map_err(|_| malformed(path, format!("not a number: {w:?}")))?;
                    return Ok(Some(v));
                }
                self.line.clear();
                let n = self.r.read_line(&mut self.line).map_err(|e| io(path, e))?;
                if n == 0 {
                    return Ok(None);
                }
                self.words = self
                    .line
                    .split_whitespace()
                    .map(str::to_owned)
                    .collect::<Vec<_>>()
                    .into_iter();
            },
            PlyEncoding::BinaryLittleEndian | PlyEncoding::BinaryBigEndian => {
                let mut b = [0u8; 8];
                let bytes = &mut b[..ty.size()];
                match self.r.read_exact(bytes) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
                    Err(e) => return Err(io(path, e)),
                }
                Ok(Some(ty.decode(
                    bytes,
                    self.encoding == PlyEncoding::BinaryBigEndian,
                )))
            }
        }
    }

    /// Whether anything but whitespace (ascii) or any byte (binary) is left.
    fn has_more(&mut self, path: &Path) -> Result<bool> {
        if self.words.len() > 0 {
            return Ok(true);
        }
        match self.encoding {
            PlyEncoding::Ascii => loop {
                self.line.clear();
                if self.r.read_line(&mut self.line).map_err(|e| io(path, e))? == 0 {
                    return Ok(false);
                }
                if !self.line.trim().is_empty() {
                    return Ok(true);
                }
            },
            _ => Ok(!self.r.fill_buf().map_err(|e| io(path, e))?.is_empty()),
        }
    }
}

fn io(path: &Path, source: std::io::Error) -> GridError {
    GridError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The vertices and triangles of the PLY file `path`.
#[expect(
    clippy::too_many_lines,
    reason = "one pass over the elements, kept together"
)]
pub(super) fn read(path: &Path) -> Result<TriangleMesh> {
    let mut r = BufReader::new(open(path)?);
    let PlyHeader {
        encoding, elements, ..
    } = read_header(path, &mut r)?;
    if !elements.iter().any(|e| e.name == "face") {
        return Err(malformed(
            path,
            "the PLY file has no `face` element: it is a point cloud, not a mesh",
        ));
    }
    let mut body = Body {
        r,
        encoding,
        words: Vec::new().into_iter(),
        line: String::new(),
    };
    let mut mesh = TriangleMesh::default();
    let mut vertices_seen = false;
    for element in &elements {
        let is_vertex = element.name == "vertex" && !vertices_seen;
        let is_face = element.name == "face";
        let axis = |name: &str| {
            element
                .properties
                .iter()
                .position(|p| p.name == name && matches!(p.kind, PropertyKind::Scalar(_)))
        };
        let xyz = if is_vertex {
            vertices_seen = true;
            match (axis("x"), axis("y"), axis("z")) {
                (Some(x), Some(y), Some(z)) => Some([x, y, z]),
                _ => {
                    return Err(malformed(
                        path,
                        "the PLY `vertex` element lacks scalar x, y or z properties",
                    ));
                }
            }
        } else {
            None
        };
        let indices = if is_face {
            let p = element.properties.iter().position(|p| {
                matches!(p.kind, PropertyKind::List { .. })
                    && (p.name == "vertex_indices" || p.name == "vertex_index")
            });
            Some(p.ok_or_else(|| {
                malformed(path, "the PLY `face` element has no `vertex_indices` list")
            })?)
        } else {
            None
        };
        let reserve = (element.count as usize).min(RESERVE_LIMIT);
        if xyz.is_some() {
            mesh.vertices.reserve(reserve);
        }
        if is_face {
            mesh.faces.reserve(reserve);
        }
        let mut polygon: Vec<f64> = Vec::new();
        for n in 0..element.count {
            let mut point = [0.0; 3];
            for (pi, p) in element.properties.iter().enumerate() {
                let truncated = || {
                    malformed(
                        path,
                        format!(
                            "the file ends inside {} {n} of {} (property {})",
                            element.name, element.count, p.name
                        ),
                    )
                };
                match p.kind {
                    PropertyKind::Scalar(value) => {
                        let v = body.next(path, value)?.ok_or_else(truncated)?;
                        if let Some(slot) = xyz.and_then(|a| a.iter().position(|&x| x == pi)) {
                            point[slot] = v;
                        }
                    }
                    PropertyKind::List { count, item } => {
                        let len = body.next(path, count)?.ok_or_else(truncated)?;
                        if !(len >= 0.0 && len.fract() == 0.0 && len <= f64::from(u16::MAX)) {
                            return Err(malformed(
                                path,
                                format!("{} {n}: bad list length {len}", element.name),
                            ));
                        }
                        polygon.clear();
                        for _ in 0..len as usize {
                            polygon.push(body.next(path, item)?.ok_or_else(truncated)?);
                        }
                        if indices == Some(pi) {
                            push_polygon(path, &mut mesh, n, &polygon)?;
                        }
                    }
                }
            }
            if xyz.is_some() {
                mesh.vertices.push(point);
            }
        }
    }
    if body.has_more(path)? {
        return Err(malformed(
            path,
            "data continues after the last element the header declares",
        ));
    }
    Ok(mesh)
}

/// Appends the polygon `indices` of face `n` as a triangle fan.
fn push_polygon(path: &Path, mesh: &mut TriangleMesh, n: u64, indices: &[f64]) -> Result<()> {
    if indices.len() < 3 {
        return Err(malformed(
            path,
            format!(
                "face {n} has {} vertices; a face needs at least 3",
                indices.len()
            ),
        ));
    }
    let mut ids = [0u32; 3];
    let fan = |k: usize| -> Result<u32> {
        let v = indices[k];
        if !(v >= 0.0 && v.fract() == 0.0 && v <= f64::from(u32::MAX)) {
            return Err(malformed(path, format!("face {n} has vertex index {v}")));
        }
        Ok(v as u32)
    };
    ids[0] = fan(0)?;
    for k in 1..indices.len() - 1 {
        ids[1] = fan(k)?;
        ids[2] = fan(k + 1)?;
        mesh.faces.push(ids);
    }
    Ok(())
}
