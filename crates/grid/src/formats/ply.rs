//! The PLY header, shared by the point-cloud and the mesh reader: the encoding, and each
//! element's name, record count and properties. Each reader then streams the body its own way.

use std::io::{self, BufRead, Read};

use crate::formats::Scalar;

/// Longest header read, bytes.
const MAX_HEADER: u64 = 1 << 20;

/// How the records are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PlyEncoding {
    /// Text, one record per line.
    Ascii,
    /// Binary, little-endian.
    BinaryLittleEndian,
    /// Binary, big-endian.
    BinaryBigEndian,
}

/// A property's type: one value, or a list of values preceded by its length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PropertyKind {
    /// One value.
    Scalar(Scalar),
    /// A length of type `count`, then that many `item`s.
    List {
        /// Type of the length.
        count: Scalar,
        /// Type of the items.
        item: Scalar,
    },
}

/// One property of an element.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Property {
    /// Its name.
    pub name: String,
    /// Its type.
    pub kind: PropertyKind,
}

/// One element of the header: a name, a record count and the properties of each record.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Element {
    /// Its name (`vertex`, `face`, …).
    pub name: String,
    /// Records.
    pub count: u64,
    /// Properties of each record.
    pub properties: Vec<Property>,
}

impl Element {
    /// Bytes per binary record when every property is a scalar.
    pub(crate) fn fixed_size(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                PropertyKind::Scalar(s) => Some(s.size()),
                PropertyKind::List { .. } => None,
            })
            .sum()
    }
}

/// A parsed PLY header.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PlyHeader {
    /// The encoding.
    pub encoding: PlyEncoding,
    /// The elements, in file order.
    pub elements: Vec<Element>,
    /// Bytes up to and including the `end_header` line.
    pub len: u64,
}

impl PlyHeader {
    /// Records of the `face` element (0 when there is none): a PLY with faces is a mesh.
    pub fn face_count(&self) -> u64 {
        self.elements
            .iter()
            .filter(|e| e.name == "face")
            .map(|e| e.count)
            .sum()
    }
}

fn scalar(name: &str) -> Option<Scalar> {
    Some(match name {
        "char" | "int8" => Scalar::I8,
        "uchar" | "uint8" => Scalar::U8,
        "short" | "int16" => Scalar::I16,
        "ushort" | "uint16" => Scalar::U16,
        "int" | "int32" => Scalar::I32,
        "uint" | "uint32" => Scalar::U32,
        "float" | "float32" => Scalar::F32,
        "double" | "float64" => Scalar::F64,
        _ => return None,
    })
}

/// What is wrong with a PLY header.
#[derive(Debug, thiserror::Error)]
pub enum HeaderError {
    /// A header line is malformed, or the header lacks something.
    #[error("header line {line}: {message}")]
    Line {
        /// 1-based line number.
        line: usize,
        /// What was wrong, with the text.
        message: String,
    },
    /// Reading failed.
    #[error("{0}")]
    Io(#[from] io::Error),
}

/// Parses a PLY header up to and including `end_header`, leaving `reader` at the first byte
/// of the body.
///
/// # Errors
/// [`HeaderError::Line`] naming the line: no `ply` magic, an unknown format, type or keyword,
/// a property outside an element, a bad count, or no `end_header` in the first MiB;
/// [`HeaderError::Io`] when reading fails.
pub fn read_header<R: BufRead>(reader: &mut R) -> Result<PlyHeader, HeaderError> {
    let mut len = 0u64;
    let mut line = Vec::new();
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for number in 1.. {
        let err = |message: String| HeaderError::Line {
            line: number,
            message,
        };
        line.clear();
        let n = reader
            .take(MAX_HEADER.saturating_sub(len))
            .read_until(b'\n', &mut line)?;
        len += n as u64;
        if n == 0 || line.last() != Some(&b'\n') {
            return Err(err(format!(
                "no `end_header` line (in the first {MAX_HEADER} bytes)"
            )));
        }
        let text = String::from_utf8_lossy(&line);
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        if number == 1 {
            if words != ["ply"] {
                return Err(err(format!(
                    "not a PLY file: the first line is {:?}, expected \"ply\"",
                    text.trim_end()
                )));
            }
            continue;
        }
        match words.as_slice() {
            ["format", format, "1.0"] => {
                encoding = Some(match *format {
                    "ascii" => PlyEncoding::Ascii,
                    "binary_little_endian" => PlyEncoding::BinaryLittleEndian,
                    "binary_big_endian" => PlyEncoding::BinaryBigEndian,
                    other => return Err(err(format!("unknown format {other:?}"))),
                });
            }
            ["comment" | "obj_info", ..] | [] => {}
            ["element", name, count] => {
                let count = count
                    .parse::<u64>()
                    .map_err(|_| err(format!("element count {count:?} is not a number")))?;
                elements.push(Element {
                    name: (*name).to_owned(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", rest @ ..] => {
                let Some(element) = elements.last_mut() else {
                    return Err(err("a property before any element".to_owned()));
                };
                let bad = || err(format!("malformed property {:?}", text.trim_end()));
                let (kind, name) = match rest {
                    ["list", count, item, name] => (
                        PropertyKind::List {
                            count: scalar(count).ok_or_else(bad)?,
                            item: scalar(item).ok_or_else(bad)?,
                        },
                        name,
                    ),
                    [ty, name] => (PropertyKind::Scalar(scalar(ty).ok_or_else(bad)?), name),
                    _ => return Err(bad()),
                };
                element.properties.push(Property {
                    name: (*name).to_owned(),
                    kind,
                });
            }
            ["end_header"] => {
                let encoding = encoding
                    .ok_or_else(|| err("no `format` line before `end_header`".to_owned()))?;
                return Ok(PlyHeader {
                    encoding,
                    elements,
                    len,
                });
            }
            _ => return Err(err(format!("unexpected header line {:?}", text.trim_end()))),
        }
    }
    unreachable!("the loop returns")
}
