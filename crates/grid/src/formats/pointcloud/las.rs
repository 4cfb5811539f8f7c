//! LAS point clouds (1.2–1.4) and their LAZ-compressed form, read with the `las` crate (built
//! with its `laz` feature, which decompresses with the `laz` crate), which applies each file's
//! scale and offset to the integer coordinates. Coordinates in feet become metres (see
//! [`super::crs`]).

use std::path::Path;

use super::PointCloudError;
use super::crs::{LasUnits, las_units};
use crate::formats::Units;

/// Points decoded per batch.
const BATCH: u64 = 1 << 16;

/// What a LAS header says before any point is read.
#[derive(Clone, Debug, PartialEq)]
pub struct LasSummary {
    /// Points the header announces.
    pub count: u64,
    /// The header's min and max corners, metres (its units converted).
    pub bounds_m: ([f64; 3], [f64; 3]),
    /// The coordinates' units.
    pub units: LasUnits,
}

/// Reads the header of the LAS file at `path` (checked as [`for_each_point`] checks it), with
/// its units under `units`.
///
/// # Errors
/// As [`for_each_point`], and [`PointCloudError::Units`] for a CRS whose unit is unknown.
pub fn summary(path: &Path, units: Units) -> Result<LasSummary, PointCloudError> {
    open_with_summary(path, units).map(|(_, summary)| summary)
}

/// Opens the LAS file at `path` as [`summary`] does, and keeps the reader at the first point for
/// [`for_each_point_of`], so a file is opened and its header parsed once.
///
/// # Errors
/// As [`summary`].
pub fn open_with_summary(
    path: &Path,
    units: Units,
) -> Result<(las::Reader, LasSummary), PointCloudError> {
    let reader = open(path)?;
    let header = reader.header();
    let units = las_units(header, units)?;
    let b = header.bounds();
    let scale = [units.horizontal_m, units.horizontal_m, units.vertical_m];
    let summary = LasSummary {
        count: header.number_of_points(),
        bounds_m: (
            [b.min.x * scale[0], b.min.y * scale[1], b.min.z * scale[2]],
            [b.max.x * scale[0], b.max.y * scale[1], b.max.z * scale[2]],
        ),
        units,
    };
    Ok((reader, summary))
}

/// Opens `path` with the `las` crate after [`check_header_sizes`], and refuses a point count
/// an uncompressed file cannot hold.
fn open(path: &Path) -> Result<las::Reader, PointCloudError> {
    let mut file = std::fs::File::open(path)?;
    let file_len = file.metadata()?.len();
    check_header_sizes(&mut file, file_len)?;
    let reader = las::Reader::new(std::io::BufReader::new(file))
        .map_err(|e| PointCloudError::Las(e.to_string()))?;
    let header = reader.header();
    // A LAZ file's size says nothing about its count; its points decode in batches, so a false
    // count ends in an error.
    let compressed = header.point_format().is_compressed;
    let record = u64::from(header.point_format().len());
    let expected = u128::from(header.number_of_points()) * u128::from(record);
    if !compressed && expected > u128::from(file_len) {
        return Err(PointCloudError::Truncated {
            expected,
            actual: file_len,
        });
    }
    Ok(reader)
}

/// Calls `visit` with the scaled `x y z` of every point of the LAS file at `path`, multiplied
/// by `metres` per axis (the units' sizes: 1 for metres).
///
/// # Errors
/// [`PointCloudError::Las`] with the `las` crate's message for a malformed header or point
/// record, or a file shorter than its header says; [`PointCloudError::Io`] when it cannot be
/// opened.
pub fn for_each_point(
    path: &Path,
    metres: [f64; 3],
    visit: &mut dyn FnMut([f64; 3]),
) -> Result<(), PointCloudError> {
    for_each_point_of(open(path)?, metres, visit)
}

/// [`for_each_point`] on a reader from [`open_with_summary`], from its first point.
///
/// # Errors
/// As [`for_each_point`].
pub fn for_each_point_of(
    mut reader: las::Reader,
    metres: [f64; 3],
    visit: &mut dyn FnMut([f64; 3]),
) -> Result<(), PointCloudError> {
    let count = reader.header().number_of_points();
    let mut batch = las::PointDataBuilder::new()
        .for_header(reader.header())
        .build();
    let mut done = 0u64;
    while done < count {
        let n = reader
            .fill_points(BATCH.min(count - done), &mut batch)
            .map_err(|e| PointCloudError::Las(format!("points from {done}: {e}")))?;
        if n == 0 {
            return Err(PointCloudError::TruncatedRecord { index: done, count });
        }
        for ((x, y), z) in batch.x().zip(batch.y()).zip(batch.z()) {
            visit([x * metres[0], y * metres[1], z * metres[2]]);
        }
        done += n;
    }
    Ok(())
}

/// Refuses, before the `las` crate sees them, header sizes it would trust: LAS 1.4 extended VLRs
/// whose declared lengths run past the end of the file (it allocates each record's declared
/// length, a `u64`, up front, so a corrupt length asked for gigabytes: found by the `load_las`
/// fuzz target), and a point count whose records would end past 2⁶⁴ bytes (it multiplies count by
/// record length unchecked: an overflow panic in builds with overflow checks, also found by the
/// fuzz target).
fn check_header_sizes(
    file: &mut (impl std::io::Read + std::io::Seek),
    file_len: u64,
) -> Result<(), PointCloudError> {
    use std::io::SeekFrom;
    // Offset to the point data (u32) at byte 96, record length (u16) at 105, legacy point count
    // (u32) at 107, version minor at 25; LAS 1.4: first-EVLR offset (u64) at 235, EVLR count
    // (u32) at 243, point count (u64) at 247. An EVLR header is 60 bytes, its length (u64) at 20.
    let mut head = [0u8; 255];
    let have = usize::try_from(file_len.min(255)).unwrap_or(255);
    if have < 111 {
        return Ok(()); // too short for a header: the `las` crate says so
    }
    file.seek(SeekFrom::Start(0))?;
    file.read_exact(&mut head[..have])?;
    file.seek(SeekFrom::Start(0))?;
    if &head[..4] != b"LASF" {
        return Ok(());
    }
    let le = |b: &[u8]| {
        b.iter()
            .rev()
            .fold(0u64, |acc, &x| (acc << 8) | u64::from(x))
    };
    let v14 = head[25] >= 4;
    let mut count = le(&head[107..111]);
    if v14 && have >= 255 {
        count = count.max(le(&head[247..255]));
    }
    let end = u128::from(le(&head[96..100])) + u128::from(count) * u128::from(le(&head[105..107]));
    if end > u128::from(u64::MAX) {
        return Err(PointCloudError::Truncated {
            expected: end,
            actual: file_len,
        });
    }
    if !v14 || have < 247 {
        return Ok(());
    }
    let mut at = le(&head[235..243]);
    let evlrs = le(&head[243..247]);
    for _ in 0..evlrs {
        let mut evlr = [0u8; 60];
        if at.saturating_add(60) > file_len {
            return Err(PointCloudError::Truncated {
                expected: u128::from(at) + 60,
                actual: file_len,
            });
        }
        file.seek(SeekFrom::Start(at))?;
        file.read_exact(&mut evlr)?;
        let end = u128::from(at) + 60 + u128::from(le(&evlr[20..28]));
        if end > u128::from(file_len) {
            return Err(PointCloudError::Truncated {
                expected: end,
                actual: file_len,
            });
        }
        at = end as u64;
    }
    file.seek(SeekFrom::Start(0))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `load_las` fuzz target's out-of-memory input: a LAS 1.4 header whose extended VLR
    /// declares a 38 GB record in a 508-byte file.
    #[test]
    fn an_extended_vlr_longer_than_the_file_is_refused_before_allocating() {
        let mut data = vec![0u8; 508];
        data[..4].copy_from_slice(b"LASF");
        data[24] = 1;
        data[25] = 4;
        data[235..243].copy_from_slice(&300u64.to_le_bytes());
        data[243..247].copy_from_slice(&1u32.to_le_bytes());
        data[320..328].copy_from_slice(&0x0009_0909_0909u64.to_le_bytes());
        let len = data.len() as u64;
        let err = check_header_sizes(&mut std::io::Cursor::new(data), len).unwrap_err();
        assert!(
            matches!(err, PointCloudError::Truncated { actual: 508, .. }),
            "{err:?}"
        );
    }

    /// The `load_las` fuzz target's overflow: a LAS 1.4 header whose point count times record
    /// length passes 2⁶⁴ (the `las` crate multiplied them unchecked and panicked).
    #[test]
    fn a_point_count_whose_records_overflow_is_refused() {
        let mut data = vec![0u8; 400];
        data[..4].copy_from_slice(b"LASF");
        data[24] = 1;
        data[25] = 4;
        data[94..96].copy_from_slice(&375u16.to_le_bytes());
        data[96..100].copy_from_slice(&375u32.to_le_bytes());
        data[105..107].copy_from_slice(&30u16.to_le_bytes());
        data[247..255].copy_from_slice(&(u64::MAX / 7).to_le_bytes());
        let len = data.len() as u64;
        let err = check_header_sizes(&mut std::io::Cursor::new(data.clone()), len).unwrap_err();
        assert!(
            matches!(err, PointCloudError::Truncated { actual: 400, .. }),
            "{err:?}"
        );
        // Through the reader too: a typed error, not a panic.
        let path =
            std::env::temp_dir().join(format!("dastar-las-overflow-{}.las", std::process::id()));
        std::fs::write(&path, &data).unwrap();
        let result = for_each_point(&path, [1.0; 3], &mut |_| {});
        std::fs::remove_file(&path).ok();
        assert!(result.is_err());
    }
}
