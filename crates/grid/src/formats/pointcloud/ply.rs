//! PLY files: the header, and the `x y z` of the `vertex` element, ASCII or binary (either
//! endianness), any numeric property type.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Read};
use std::path::Path;

use super::{PointCloudError, Scalar};
use crate::formats::MapError;
use crate::formats::ply::HeaderError;

pub use crate::formats::ply::{Element, PlyEncoding, PlyHeader, Property, PropertyKind};

/// Reads the header of the PLY file at `path`.
///
/// # Errors
/// [`MapError::Io`] when the file cannot be read, [`MapError::PointCloud`] for a malformed
/// header.
pub fn read_header_of(path: &Path) -> Result<PlyHeader, MapError> {
    let file = File::open(path).map_err(|source| MapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    read_header(&mut BufReader::new(file)).map_err(|source| MapError::PointCloud {
        path: path.to_path_buf(),
        source: Box::new(source),
    })
}

/// Parses a PLY header up to and including `end_header`; see [`crate::formats::ply::read_header`].
///
/// # Errors
/// [`PointCloudError::Header`] naming the line, [`PointCloudError::Io`] when reading fails.
pub fn read_header<R: BufRead>(reader: &mut R) -> Result<PlyHeader, PointCloudError> {
    crate::formats::ply::read_header(reader).map_err(|e| match e {
        HeaderError::Line { line, message } => PointCloudError::Header { line, message },
        HeaderError::Io(e) => PointCloudError::Io(e),
    })
}

/// Where `x`, `y` and `z` sit among the vertex properties.
fn xyz_positions(vertex: &Element) -> Result<[usize; 3], PointCloudError> {
    let mut pos = [0usize; 3];
    for (slot, field) in pos.iter_mut().zip(["x", "y", "z"]) {
        *slot = vertex
            .properties
            .iter()
            .position(|p| p.name == field && matches!(p.kind, PropertyKind::Scalar(_)))
            .ok_or_else(|| PointCloudError::MissingField {
                field,
                fields: vertex
                    .properties
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(" "),
            })?;
    }
    Ok(pos)
}

/// Calls `visit` with the `x y z` of every vertex of the PLY file at `path`.
///
/// # Errors
/// The header's errors, [`PointCloudError::MissingField`] without a scalar `x`, `y` or `z`,
/// [`PointCloudError::Truncated`] / [`PointCloudError::TruncatedRecord`] when the data is
/// shorter than the header says (binary sizes are checked before reading),
/// [`PointCloudError::TrailingData`] when data follows the last element,
/// [`PointCloudError::Record`] for a malformed ASCII record.
pub fn for_each_point(path: &Path, visit: &mut dyn FnMut([f64; 3])) -> Result<(), PointCloudError> {
    let file = File::open(path)?;
    let file_len = file.metadata()?.len();
    let mut reader = BufReader::with_capacity(1 << 16, file);
    let header = read_header(&mut reader)?;
    let Some(v) = header.elements.iter().position(|e| e.name == "vertex") else {
        return Err(PointCloudError::Header {
            line: 1,
            message: "no `vertex` element".to_owned(),
        });
    };
    let vertex = &header.elements[v];
    let xyz = xyz_positions(vertex)?;
    match header.encoding {
        PlyEncoding::Ascii => read_ascii(&mut reader, &header, v, xyz, visit),
        encoding => {
            let big = encoding == PlyEncoding::BinaryBigEndian;
            check_binary_size(&header, file_len)?;
            for element in &header.elements[..v] {
                skip_binary(&mut reader, element, big)?;
            }
            read_binary_vertices(&mut reader, vertex, xyz, big, visit)
        }
    }
}

/// When every element has fixed-size records, the file must be exactly the header plus them.
fn check_binary_size(header: &PlyHeader, file_len: u64) -> Result<(), PointCloudError> {
    let mut expected = 0u128;
    for element in &header.elements {
        let Some(size) = element.fixed_size() else {
            return Ok(());
        };
        expected += u128::from(element.count) * size as u128;
    }
    let actual = file_len - header.len;
    if expected > u128::from(actual) {
        return Err(PointCloudError::Truncated { expected, actual });
    }
    if expected < u128::from(actual) {
        let count = header.elements.last().map_or(0, |e| e.count);
        return Err(PointCloudError::TrailingData {
            extra: format!("{} bytes", u128::from(actual) - expected),
            count,
        });
    }
    Ok(())
}

/// Reads `buf.len()` bytes, or reports record `index` of `count` truncated.
fn fill(
    reader: &mut impl Read,
    buf: &mut [u8],
    index: u64,
    count: u64,
) -> Result<(), PointCloudError> {
    reader.read_exact(buf).map_err(|e| {
        if e.kind() == io::ErrorKind::UnexpectedEof {
            PointCloudError::TruncatedRecord { index, count }
        } else {
            PointCloudError::Io(e)
        }
    })
}

/// Reads one binary record of `element` into `out` (one value per scalar property; lists are
/// skipped).
fn read_record(
    reader: &mut impl Read,
    element: &Element,
    big: bool,
    index: u64,
    out: &mut Vec<f64>,
) -> Result<(), PointCloudError> {
    let mut buf = [0u8; 8];
    out.clear();
    for property in &element.properties {
        match property.kind {
            PropertyKind::Scalar(s) => {
                fill(reader, &mut buf[..s.size()], index, element.count)?;
                out.push(s.decode(&buf, big));
            }
            PropertyKind::List { count, item } => {
                fill(reader, &mut buf[..count.size()], index, element.count)?;
                let n = count.decode(&buf, big);
                if !(0.0..=f64::from(u32::MAX)).contains(&n) {
                    return Err(PointCloudError::Record {
                        line: 0,
                        message: format!("record {index} of {}: list length {n}", element.name),
                    });
                }
                let bytes = n as u64 * item.size() as u64;
                let copied = io::copy(&mut reader.take(bytes), &mut io::sink())?;
                if copied < bytes {
                    return Err(PointCloudError::TruncatedRecord {
                        index,
                        count: element.count,
                    });
                }
                out.push(f64::NAN);
            }
        }
    }
    Ok(())
}

fn skip_binary(
    reader: &mut impl Read,
    element: &Element,
    big: bool,
) -> Result<(), PointCloudError> {
    if let Some(size) = element.fixed_size() {
        let bytes = element.count.saturating_mul(size as u64);
        let copied = io::copy(&mut reader.take(bytes), &mut io::sink())?;
        if copied < bytes {
            return Err(PointCloudError::TruncatedRecord {
                index: copied / size.max(1) as u64,
                count: element.count,
            });
        }
        return Ok(());
    }
    let mut values = Vec::new();
    for index in 0..element.count {
        read_record(reader, element, big, index, &mut values)?;
    }
    Ok(())
}

fn read_binary_vertices(
    reader: &mut impl Read,
    vertex: &Element,
    xyz: [usize; 3],
    big: bool,
    visit: &mut dyn FnMut([f64; 3]),
) -> Result<(), PointCloudError> {
    let Some(size) = vertex.fixed_size() else {
        let mut values = Vec::new();
        for index in 0..vertex.count {
            read_record(reader, vertex, big, index, &mut values)?;
            visit(xyz.map(|p| values[p]));
        }
        return Ok(());
    };
    // Fixed-size records: decode x, y, z at their byte offsets, a block of records at a time.
    let mut offsets = [(0usize, Scalar::F32); 3];
    for (slot, &p) in offsets.iter_mut().zip(&xyz) {
        let offset = vertex.properties[..p]
            .iter()
            .map(|q| match q.kind {
                PropertyKind::Scalar(s) => s.size(),
                PropertyKind::List { .. } => 0,
            })
            .sum();
        let PropertyKind::Scalar(s) = vertex.properties[p].kind else {
            unreachable!("xyz_positions picks scalars")
        };
        *slot = (offset, s);
    }
    let per_block = (1usize << 16) / size.max(1) + 1;
    let mut block = vec![0u8; per_block * size];
    let mut index = 0u64;
    while index < vertex.count {
        let n = per_block.min((vertex.count - index) as usize);
        fill(reader, &mut block[..n * size], index, vertex.count)?;
        for record in block[..n * size].chunks_exact(size) {
            visit(offsets.map(|(o, s)| s.decode(&record[o..], big)));
        }
        index += n as u64;
    }
    Ok(())
}

fn read_ascii(
    reader: &mut impl BufRead,
    header: &PlyHeader,
    v: usize,
    xyz: [usize; 3],
    visit: &mut dyn FnMut([f64; 3]),
) -> Result<(), PointCloudError> {
    let header_lines = header_line_count(header);
    let mut line_number = header_lines;
    let mut line = String::new();
    let mut next_line =
        |line: &mut String, index: u64, count: u64| -> Result<u64, PointCloudError> {
            loop {
                line.clear();
                if reader.read_line(line)? == 0 {
                    return Err(PointCloudError::TruncatedRecord { index, count });
                }
                line_number += 1;
                if !line.trim().is_empty() {
                    return Ok(line_number);
                }
            }
        };
    for element in &header.elements[..v] {
        for index in 0..element.count {
            next_line(&mut line, index, element.count)?;
        }
    }
    let vertex = &header.elements[v];
    let mut values = Vec::with_capacity(vertex.properties.len());
    for index in 0..vertex.count {
        let number = next_line(&mut line, index, vertex.count)?;
        parse_ascii_record(&line, vertex, number, &mut values)?;
        visit(xyz.map(|p| values[p]));
    }
    if v + 1 == header.elements.len() {
        let mut extra = 0u64;
        let mut rest = String::new();
        while next_line(&mut rest, 0, 0).is_ok() {
            extra += 1;
        }
        if extra > 0 {
            return Err(PointCloudError::TrailingData {
                extra: format!("{extra} lines"),
                count: vertex.count,
            });
        }
    }
    Ok(())
}

/// Lines of the header, for ASCII record line numbers.
fn header_line_count(header: &PlyHeader) -> u64 {
    // ply, format, end_header, the elements and their properties; comments are not counted
    // (line numbers in messages are then a lower bound only when comments exist).
    3 + header
        .elements
        .iter()
        .map(|e| 1 + e.properties.len() as u64)
        .sum::<u64>()
}

/// Parses one ASCII record; lists are skipped and stand as NaN in `out`.
fn parse_ascii_record(
    line: &str,
    element: &Element,
    number: u64,
    out: &mut Vec<f64>,
) -> Result<(), PointCloudError> {
    out.clear();
    let mut words = line.split_ascii_whitespace();
    let err = |message: String| PointCloudError::Record {
        line: number,
        message,
    };
    let mut value = |name: &str| -> Result<f64, PointCloudError> {
        let word = words
            .next()
            .ok_or_else(|| err(format!("too few values for {} (at {name:?})", element.name)))?;
        word.parse::<f64>()
            .map_err(|_| err(format!("{name} = {word:?} is not a number")))
    };
    for property in &element.properties {
        match property.kind {
            PropertyKind::Scalar(_) => out.push(value(&property.name)?),
            PropertyKind::List { .. } => {
                let n = value(&property.name)?;
                if !(0.0..=1e6).contains(&n) {
                    return Err(err(format!("list length {n}")));
                }
                for _ in 0..n as u32 {
                    value(&property.name)?;
                }
                out.push(f64::NAN);
            }
        }
    }
    if let Some(extra) = words.next() {
        return Err(err(format!(
            "unexpected value {extra:?} after the {} properties of {}",
            element.properties.len(),
            element.name
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_parses_and_counts_faces() {
        let text = "ply\nformat binary_big_endian 1.0\ncomment hi\nelement vertex 3\n\
            property double x\nproperty double y\nproperty double z\nelement face 1\n\
            property list uchar int vertex_indices\nend_header\n";
        let header = read_header(&mut text.as_bytes()).expect("valid");
        assert_eq!(header.encoding, PlyEncoding::BinaryBigEndian);
        assert_eq!(header.face_count(), 1);
        assert_eq!(header.len, text.len() as u64);
        assert_eq!(header.elements[0].fixed_size(), Some(24));
        for bad in [
            "plx\n",
            "ply\nformat ascii 2.0\nend_header\n",
            "ply\nproperty float x\n",
        ] {
            assert!(read_header(&mut bad.as_bytes()).is_err(), "{bad:?}");
        }
    }
}
