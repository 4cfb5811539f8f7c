//! PLY meshes: ascii and binary of either endianness, `x y z` of any numeric type, faces as a
//! `vertex_indices` (or `vertex_index`) list, polygons split into triangle fans. Other elements
//! and properties are read past. The body is streamed; nothing is allocated from a header
//! count before the data is there.

use std::io::{BufRead, BufReader};
use std::path::Path;

use super::{MAX_MESH_ELEMENTS, MeshError, TriangleMesh, malformed, open};
use crate::{GridError, Result};

/// Most elements reserved up front from a header count; more grow as the data arrives.
const RESERVE_LIMIT: usize = 1 << 20;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(word: &str) -> Option<Self> {
        Some(match word {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    /// `Some(count type)` for a list.
    list: Option<Scalar>,
    value: Scalar,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
}

/// The header of a PLY file, the reader left at the first byte of the body.
fn read_header(path: &Path, r: &mut impl BufRead) -> Result<(Encoding, Vec<Element>)> {
    let mut line = String::new();
    let next_line = |r: &mut dyn BufRead, line: &mut String| -> Result<bool> {
        line.clear();
        let n = r
            .read_line(line)
            .map_err(|e| malformed(path, format!("unreadable PLY header: {e}")))?;
        Ok(n > 0)
    };
    if !next_line(r, &mut line)? || line.trim_end() != "ply" {
        return Err(malformed(
            path,
            "not a PLY file: the first line is not `ply`",
        ));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut n = 1;
    loop {
        n += 1;
        if !next_line(r, &mut line)? {
            return Err(malformed(path, "the PLY header has no `end_header`"));
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let bad = |what: &str| {
            malformed(
                path,
                format!("header line {n}: {what}: {:?}", line.trim_end()),
            )
        };
        match words.as_slice() {
            ["end_header"] => break,
            [] | ["comment" | "obj_info", ..] => {}
            ["format", f, _version] => {
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Little,
                    "binary_big_endian" => Encoding::Big,
                    _ => return Err(bad("unknown format")),
                });
            }
            ["element", name, count] => {
                let count: u64 = count.parse().map_err(|_| bad("bad element count"))?;
                if count > MAX_MESH_ELEMENTS {
                    return Err(MeshError::TooLarge {
                        path: path.display().to_string(),
                        what: "PLY element",
                        count,
                        max: MAX_MESH_ELEMENTS,
                    }
                    .into());
                }
                elements.push(Element {
                    name: (*name).to_owned(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", "list", count_type, value_type, name] => {
                let (Some(c), Some(v)) = (Scalar::parse(count_type), Scalar::parse(value_type))
                else {
                    return Err(bad("unknown list type"));
                };
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element"))?;
                element.properties.push(Property {
                    name: (*name).to_owned(),
                    list: Some(c),
                    value: v,
                });
            }
            ["property", value_type, name] => {
                let v = Scalar::parse(value_type).ok_or_else(|| bad("unknown property type"))?;
                let element = elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element"))?;
                element.properties.push(Property {
                    name: (*name).to_owned(),
                    list: None,
                    value: v,
                });
            }
            _ => return Err(bad("unrecognised header line")),
        }
    }
    let encoding =
        encoding.ok_or_else(|| malformed(path, "the PLY header has no `format` line"))?;
    Ok((encoding, elements))
}

/// Reads scalars from the body in one encoding.
struct Body<R> {
    r: R,
    encoding: Encoding,
    /// The current ascii line's words not yet read, and its number.
    words: std::vec::IntoIter<String>,
    line: String,
}

impl<R: BufRead> Body<R> {
    fn next(&mut self, path: &Path, ty: Scalar) -> Result<Option<f64>> {
        match self.encoding {
            Encoding::Ascii => loop {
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
            Encoding::Little | Encoding::Big => {
                let mut b = [0u8; 8];
                let bytes = &mut b[..ty.size()];
                match self.r.read_exact(bytes) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
                    Err(e) => return Err(io(path, e)),
                }
                if self.encoding == Encoding::Big {
                    bytes.reverse();
                }
                Ok(Some(match ty {
                    Scalar::I8 => f64::from(b[0] as i8),
                    Scalar::U8 => f64::from(b[0]),
                    Scalar::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
                    Scalar::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
                    Scalar::I32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::F64 => f64::from_le_bytes(b),
                }))
            }
        }
    }

    /// Whether anything but whitespace (ascii) or any byte (binary) is left.
    fn has_more(&mut self, path: &Path) -> Result<bool> {
        if self.words.len() > 0 {
            return Ok(true);
        }
        match self.encoding {
            Encoding::Ascii => loop {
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
#[allow(clippy::too_many_lines)] // one pass over the elements, kept together
pub(super) fn read(path: &Path) -> Result<TriangleMesh> {
    let mut r = BufReader::new(open(path)?);
    let (encoding, elements) = read_header(path, &mut r)?;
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
                .position(|p| p.name == name && p.list.is_none())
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
                p.list.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")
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
                match p.list {
                    None => {
                        let v = body.next(path, p.value)?.ok_or_else(truncated)?;
                        if let Some(slot) = xyz.and_then(|a| a.iter().position(|&x| x == pi)) {
                            point[slot] = v;
                        }
                    }
                    Some(count_type) => {
                        let len = body.next(path, count_type)?.ok_or_else(truncated)?;
                        if !(len >= 0.0 && len.fract() == 0.0 && len <= f64::from(u16::MAX)) {
                            return Err(malformed(
                                path,
                                format!("{} {n}: bad list length {len}", element.name),
                            ));
                        }
                        polygon.clear();
                        for _ in 0..len as usize {
                            polygon.push(body.next(path, p.value)?.ok_or_else(truncated)?);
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
