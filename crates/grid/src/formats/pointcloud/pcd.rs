//! PCD files (the Point Cloud Library's format): `ascii`, `binary` and `binary_compressed`
//! data, any field types, `x y z` taken from their fields.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use super::{PointCloudError, Scalar, lzf};

/// Most header lines read before `DATA`.
const MAX_HEADER_LINES: usize = 100;

/// How the points are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PcdEncoding {
    /// Text, one point per line.
    Ascii,
    /// Records of all fields, point after point.
    Binary,
    /// LZF-compressed, field after field.
    BinaryCompressed,
}

/// One field: a name, a type and a count of values per point.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PcdField {
    /// Its name.
    pub name: String,
    /// Its type.
    pub scalar: Scalar,
    /// Values per point.
    pub count: usize,
}

/// A parsed PCD header.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct PcdHeader {
    /// The fields, in record order.
    pub fields: Vec<PcdField>,
    /// Points.
    pub points: u64,
    /// The data encoding.
    pub encoding: PcdEncoding,
    /// Bytes up to and including the `DATA` line.
    pub len: u64,
}

impl PcdHeader {
    /// Bytes per point.
    pub fn point_size(&self) -> usize {
        self.fields.iter().map(|f| f.scalar.size() * f.count).sum()
    }

    /// For `x`, `y`, `z`: the field's byte offset in a record and its type.
    fn xyz(&self) -> Result<[(usize, usize, Scalar); 3], PointCloudError> {
        let mut out = [(0, 0, Scalar::F32); 3];
        for (slot, name) in out.iter_mut().zip(["x", "y", "z"]) {
            let mut offset = 0;
            let mut values = 0;
            let mut found = None;
            for f in &self.fields {
                if f.name == name {
                    found = Some((offset, values, f.scalar));
                    break;
                }
                offset += f.scalar.size() * f.count;
                values += f.count;
            }
            *slot = found.ok_or_else(|| PointCloudError::MissingField {
                field: name,
                fields: self
                    .fields
                    .iter()
                    .map(|f| f.name.as_str())
                    .collect::<Vec<_>>()
                    .join(" "),
            })?;
        }
        Ok(out)
    }
}

fn scalar(ty: &str, size: &str) -> Option<Scalar> {
    Some(match (ty, size) {
        ("F", "4") => Scalar::F32,
        ("F", "8") => Scalar::F64,
        ("I", "1") => Scalar::I8,
        ("I", "2") => Scalar::I16,
        ("I", "4") => Scalar::I32,
        ("I", "8") => Scalar::I64,
        ("U", "1") => Scalar::U8,
        ("U", "2") => Scalar::U16,
        ("U", "4") => Scalar::U32,
        ("U", "8") => Scalar::U64,
        _ => return None,
    })
}

/// Parses a PCD header up to and including the `DATA` line.
///
/// # Errors
/// [`PointCloudError::Header`] naming the line: a missing or malformed `FIELDS`, `SIZE`,
/// `TYPE`, `COUNT`, `POINTS` (or `WIDTH`/`HEIGHT`) or `DATA` line, lists of different lengths,
/// an unknown type, or an unknown encoding.
#[expect(clippy::too_many_lines, reason = "one match over the header keywords")]
pub fn read_header<R: BufRead>(reader: &mut R) -> Result<PcdHeader, PointCloudError> {
    let mut len = 0u64;
    let mut line = Vec::new();
    let (mut names, mut sizes, mut types, mut counts) = (None, None, None, None);
    let (mut width, mut height, mut points) = (None, None, None);
    for number in 1..=MAX_HEADER_LINES {
        let err = |message: String| PointCloudError::Header {
            line: number,
            message,
        };
        line.clear();
        let n = reader.take(1 << 16).read_until(b'\n', &mut line)?;
        len += n as u64;
        if n == 0 || line.last() != Some(&b'\n') {
            return Err(err("the header ends before its `DATA` line".to_owned()));
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let mut words = text.split_ascii_whitespace();
        let key = words.next().unwrap_or("");
        let rest: Vec<String> = words.map(str::to_owned).collect();
        let number_of = |what: &str| -> Result<u64, PointCloudError> {
            match rest.as_slice() {
                [v] => v
                    .parse::<u64>()
                    .map_err(|_| err(format!("{what} {v:?} is not a count"))),
                _ => Err(err(format!("expected `{what} N`, got {text:?}"))),
            }
        };
        match key {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" | "COLUMNS" => names = Some(rest.clone()),
            "SIZE" => sizes = Some(rest.clone()),
            "TYPE" => types = Some(rest.clone()),
            "COUNT" => counts = Some(rest.clone()),
            "WIDTH" => width = Some(number_of("WIDTH")?),
            "HEIGHT" => height = Some(number_of("HEIGHT")?),
            "POINTS" => points = Some(number_of("POINTS")?),
            "DATA" => {
                let encoding = match rest.as_slice() {
                    [e] if e.eq_ignore_ascii_case("ascii") => PcdEncoding::Ascii,
                    [e] if e.eq_ignore_ascii_case("binary") => PcdEncoding::Binary,
                    [e] if e.eq_ignore_ascii_case("binary_compressed") => {
                        PcdEncoding::BinaryCompressed
                    }
                    _ => return Err(err(format!("unknown data encoding in {text:?}"))),
                };
                let names = names.ok_or_else(|| err("no FIELDS line".to_owned()))?;
                let sizes = sizes.ok_or_else(|| err("no SIZE line".to_owned()))?;
                let types = types.ok_or_else(|| err("no TYPE line".to_owned()))?;
                let counts = counts.unwrap_or_else(|| vec!["1".to_owned(); names.len()]);
                if sizes.len() != names.len()
                    || types.len() != names.len()
                    || counts.len() != names.len()
                {
                    return Err(err(format!(
                        "FIELDS, SIZE, TYPE and COUNT list {}, {}, {} and {} entries",
                        names.len(),
                        sizes.len(),
                        types.len(),
                        counts.len()
                    )));
                }
                let mut fields = Vec::with_capacity(names.len());
                for (((name, size), ty), count) in names.iter().zip(&sizes).zip(&types).zip(&counts)
                {
                    let scalar = scalar(ty, size).ok_or_else(|| {
                        err(format!("field {name:?}: unknown TYPE {ty} of SIZE {size}"))
                    })?;
                    let count = count
                        .parse::<usize>()
                        .ok()
                        .filter(|c| (1..=1 << 20).contains(c))
                        .ok_or_else(|| err(format!("field {name:?}: COUNT {count:?}")))?;
                    fields.push(PcdField {
                        name: name.clone(),
                        scalar,
                        count,
                    });
                }
                let points = match (points, width, height) {
                    (Some(p), _, _) => p,
                    (None, Some(w), Some(h)) => w.saturating_mul(h),
                    _ => return Err(err("no POINTS line (nor WIDTH and HEIGHT)".to_owned())),
                };
                return Ok(PcdHeader {
                    fields,
                    points,
                    encoding,
                    len,
                });
            }
            other => return Err(err(format!("unknown header keyword {other:?}"))),
        }
    }
    Err(PointCloudError::Header {
        line: MAX_HEADER_LINES,
        message: format!("no DATA line in the first {MAX_HEADER_LINES} lines"),
    })
}

/// Calls `visit` with the `x y z` of every point of the PCD file at `path`.
///
/// # Errors
/// The header's errors, [`PointCloudError::MissingField`], [`PointCloudError::Truncated`] and
/// [`PointCloudError::TrailingData`] when the data is not the size the header says (binary
/// sizes checked before reading, compressed sizes before decompressing; zeros after a
/// compressed block are PCL's padding and accepted, anything else there is refused),
/// [`PointCloudError::Lzf`] for a corrupt compressed block, [`PointCloudError::Record`] for a
/// malformed ASCII line.
pub fn for_each_point(path: &Path, visit: &mut dyn FnMut([f64; 3])) -> Result<(), PointCloudError> {
    let file = File::open(path)?;
    let file_len = file.metadata()?.len();
    let mut reader = BufReader::with_capacity(1 << 16, file);
    let header = read_header(&mut reader)?;
    let xyz = header.xyz()?;
    let data_len = file_len - header.len;
    let size = header.point_size();
    let expected = u128::from(header.points) * size as u128;
    match header.encoding {
        PcdEncoding::Binary => {
            check_len(expected, data_len, header.points)?;
            // At most the declared points: with none, a huge declared record allocates nothing.
            let per_block = ((1usize << 16) / size.max(1) + 1)
                .min(usize::try_from(header.points).unwrap_or(usize::MAX));
            let mut block = vec![0u8; per_block * size];
            let mut done = 0u64;
            while done < header.points {
                let n = per_block.min((header.points - done) as usize);
                reader.read_exact(&mut block[..n * size])?;
                for record in block[..n * size].chunks_exact(size) {
                    visit(xyz.map(|(o, _, s)| s.decode(&record[o..], false)));
                }
                done += n as u64;
            }
            Ok(())
        }
        PcdEncoding::BinaryCompressed => {
            if header.points == 0 {
                return check_len(0, data_len, 0);
            }
            let mut sizes = [0u8; 8];
            reader
                .read_exact(&mut sizes)
                .map_err(|_| PointCloudError::Truncated {
                    expected: 8,
                    actual: data_len,
                })?;
            let compressed =
                u64::from(u32::from_le_bytes([sizes[0], sizes[1], sizes[2], sizes[3]]));
            let uncompressed =
                u128::from(u32::from_le_bytes([sizes[4], sizes[5], sizes[6], sizes[7]]));
            if uncompressed != expected {
                return Err(PointCloudError::Lzf(format!(
                    "the block decompresses to {uncompressed} bytes, but {} points of {size} bytes need {expected}",
                    header.points
                )));
            }
            // PCL pads the file past the block with zeros (it sizes the file before it knows
            // the compressed length), and PCL and pypcd4 read the block alone: so do we, as
            // long as what follows it is only zeros.
            let block = u128::from(compressed) + 8;
            if block > u128::from(data_len) {
                return Err(PointCloudError::Truncated {
                    expected: block,
                    actual: data_len,
                });
            }
            // LZF expands at most 88-fold (a 3-byte run copies 264 bytes): refuse a claimed
            // size past that before allocating it.
            if expected > u128::from(compressed) * 88 + 64 {
                return Err(PointCloudError::Lzf(format!(
                    "{compressed} compressed bytes cannot hold {expected} bytes of points"
                )));
            }
            let mut input = vec![0u8; compressed as usize];
            reader.read_exact(&mut input)?;
            let data = lzf::decompress(&input, expected as usize).map_err(PointCloudError::Lzf)?;
            drop(input);
            check_zero_padding(&mut reader, data_len - block as u64, header.points)?;
            // Field after field: field f's values start at points × (its record offset).
            let n = header.points as usize;
            for i in 0..n {
                visit(xyz.map(|(o, _, s)| s.decode(&data[n * o + i * s.size()..], false)));
            }
            Ok(())
        }
        PcdEncoding::Ascii => read_ascii(&mut reader, &header, xyz, visit),
    }
}

/// Reads the `padding` bytes after a compressed block and refuses them unless all are zero.
fn check_zero_padding(
    reader: &mut impl Read,
    padding: u64,
    points: u64,
) -> Result<(), PointCloudError> {
    let mut buffer = [0u8; 1 << 12];
    let mut left = padding;
    while left > 0 {
        let n = buffer
            .len()
            .min(usize::try_from(left).unwrap_or(buffer.len()));
        reader.read_exact(&mut buffer[..n])?;
        if let Some(at) = buffer[..n].iter().position(|&b| b != 0) {
            let offset = padding - left + at as u64;
            return Err(PointCloudError::TrailingData {
                extra: format!(
                    "{padding} bytes (not zero padding: byte {offset} after the compressed block is {:#04x})",
                    buffer[at]
                ),
                count: points,
            });
        }
        left -= n as u64;
    }
    Ok(())
}

/// Compares the data length with what the header describes.
fn check_len(expected: u128, actual: u64, points: u64) -> Result<(), PointCloudError> {
    if expected > u128::from(actual) {
        return Err(PointCloudError::Truncated { expected, actual });
    }
    if expected < u128::from(actual) {
        return Err(PointCloudError::TrailingData {
            extra: format!("{} bytes", u128::from(actual) - expected),
            count: points,
        });
    }
    Ok(())
}

fn read_ascii(
    reader: &mut impl BufRead,
    header: &PcdHeader,
    xyz: [(usize, usize, Scalar); 3],
    visit: &mut dyn FnMut([f64; 3]),
) -> Result<(), PointCloudError> {
    let values: usize = header.fields.iter().map(|f| f.count).sum();
    let mut line = String::new();
    let mut number = 0u64;
    let mut read = 0u64;
    loop {
        line.clear();
        if reader.read_line(&mut line)? == 0 {
            break;
        }
        number += 1;
        let text = line.trim();
        if text.is_empty() {
            continue;
        }
        if read == header.points {
            return Err(PointCloudError::TrailingData {
                extra: format!("line {:?}", text.chars().take(40).collect::<String>()),
                count: header.points,
            });
        }
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        if words.len() != values {
            return Err(PointCloudError::Record {
                line: number,
                message: format!(
                    "point {read} has {} values, the fields need {values}",
                    words.len()
                ),
            });
        }
        let mut p = [0.0; 3];
        for (v, &(_, at, _)) in p.iter_mut().zip(&xyz) {
            *v = words[at]
                .parse::<f64>()
                .map_err(|_| PointCloudError::Record {
                    line: number,
                    message: format!("point {read}: {:?} is not a number", words[at]),
                })?;
        }
        visit(p);
        read += 1;
    }
    if read < header.points {
        return Err(PointCloudError::TruncatedRecord {
            index: read,
            count: header.points,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io;

    #[test]
    fn header_offsets() {
        let text = "# .PCD v0.7\nVERSION 0.7\nFIELDS rgb x y z\nSIZE 4 8 8 8\nTYPE U F F F\n\
            COUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n";
        let header = read_header(&mut text.as_bytes()).expect("valid");
        assert_eq!(header.point_size(), 28);
        assert_eq!(header.len, text.len() as u64);
        let xyz = header.xyz().expect("has xyz");
        assert_eq!(xyz.map(|(o, v, _)| (o, v)), [(4, 1), (12, 2), (20, 3)]);
        let bad = text.replace("SIZE 4 8 8 8", "SIZE 4 8 8");
        assert!(read_header(&mut bad.as_bytes()).is_err());
        let bad = text.replace("TYPE U F F F", "TYPE U F F Q");
        assert!(read_header(&mut bad.as_bytes()).is_err());
    }

    #[test]
    fn io_errors_pass_through() {
        let err = for_each_point(Path::new("/nonexistent.pcd"), &mut |_| {}).unwrap_err();
        assert!(matches!(err, PointCloudError::Io(ref e) if e.kind() == io::ErrorKind::NotFound));
    }
}
