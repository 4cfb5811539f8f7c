//! LAS point clouds (1.2–1.4; LAZ when the `las` crate is built with its `laz` feature),
//! read with the `las` crate, which applies each file's scale and offset to the integer
//! coordinates.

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
    let file = std::fs::File::open(path)?;
    let file_len = file.metadata()?.len();
    let mut reader = las::Reader::new(std::io::BufReader::new(file))
        .map_err(|e| PointCloudError::Las(e.to_string()))?;
    let header = reader.header();
    let count = header.number_of_points();
    // Refuse a point count the file cannot hold before reading (LAZ compresses, so only LAS).
    let compressed = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("laz"));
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
