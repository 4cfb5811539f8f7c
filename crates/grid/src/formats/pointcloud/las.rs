//! LAS point clouds (1.2–1.4) and their LAZ-compressed form, read with the `las` crate (built
//! with its `laz` feature, which decompresses with the `laz` crate), which applies each file's
//! scale and offset to the integer coordinates.

use std::path::Path;

use super::PointCloudError;

/// Points decoded per batch.
const BATCH: u64 = 1 << 16;

/// Calls `visit` with the scaled `x y z` of every point of the LAS file at `path`.
///
/// # Errors
/// [`PointCloudError::Las`] with the `las` crate's message for a malformed header or point
/// record, or a file shorter than its header says; [`PointCloudError::Io`] when it cannot be
/// opened.
pub fn for_each_point(path: &Path, visit: &mut dyn FnMut([f64; 3])) -> Result<(), PointCloudError> {
    let mut file = std::fs::File::open(path)?;
    let file_len = file.metadata()?.len();
    check_extended_vlrs(&mut file, file_len)?;
    let mut reader = las::Reader::new(std::io::BufReader::new(file))
        .map_err(|e| PointCloudError::Las(e.to_string()))?;
    let header = reader.header();
    let count = header.number_of_points();
    // Refuse a point count the file cannot hold before reading. A LAZ file's size says nothing
    // about its count; its points decode in batches, so a false count ends in an error.
    let compressed = header.point_format().is_compressed;
    let record = u64::from(header.point_format().len());
    let expected = u128::from(count) * u128::from(record);
    if !compressed && expected > u128::from(file_len) {
        return Err(PointCloudError::Truncated {
            expected,
            actual: file_len,
        });
    }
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
            visit([x, y, z]);
        }
        done += n;
    }
    Ok(())
}

/// Refuses LAS 1.4 extended VLRs whose declared lengths run past the end of the file before the
/// `las` crate sees them: it allocates each record's declared length (a `u64`) up front, so a
/// corrupt length would ask for gigabytes (found by the `load_las` fuzz target).
fn check_extended_vlrs(
    file: &mut (impl std::io::Read + std::io::Seek),
    file_len: u64,
) -> Result<(), PointCloudError> {
    use std::io::SeekFrom;
    // Version minor at byte 25; the 1.4 header's first-EVLR offset (u64) at 235 and count (u32)
    // at 243; an EVLR header is 60 bytes with its length (u64) at byte 20.
    let mut head = [0u8; 247];
    if file_len < head.len() as u64 {
        return Ok(());
    }
    file.seek(SeekFrom::Start(0))?;
    file.read_exact(&mut head)?;
    file.seek(SeekFrom::Start(0))?;
    if &head[..4] != b"LASF" || head[25] < 4 {
        return Ok(());
    }
    let le_u64 = |b: &[u8]| {
        b.iter()
            .rev()
            .fold(0u64, |acc, &x| (acc << 8) | u64::from(x))
    };
    let mut at = le_u64(&head[235..243]);
    let count = le_u64(&head[243..247]);
    for _ in 0..count {
        let mut evlr = [0u8; 60];
        if at.saturating_add(60) > file_len {
            return Err(PointCloudError::Truncated {
                expected: u128::from(at) + 60,
                actual: file_len,
            });
        }
        file.seek(SeekFrom::Start(at))?;
        file.read_exact(&mut evlr)?;
        let end = u128::from(at) + 60 + u128::from(le_u64(&evlr[20..28]));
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
        let err = check_extended_vlrs(&mut std::io::Cursor::new(data), len).unwrap_err();
        assert!(
            matches!(err, PointCloudError::Truncated { actual: 508, .. }),
            "{err:?}"
        );
    }
}
