//! Point clouds (PLY, PCD, LAS/LAZ) binned into occupancy grids.
//!
//! A point `p` falls in cell `floor((p - origin) / resolution)` per axis. A cell is occupied when
//! it holds at least [`MapOptions::min_points`] points (the noise filter; default 1). The bounds
//! are the caller's ([`MapOptions::origin`] and [`MapOptions::shape`]) or the cloud's own: then
//! the origin is the cloud's min corner rounded down to a whole number of cells from 0 (so grids
//! of one place line up, and can be written as `.bt` trees) and the grid reaches the max corner.
//!
//! Points are never silently dropped or wrapped: NaN points (PCL's marker of "no return" in
//! organised clouds) and points outside the caller's bounds are skipped and counted in the
//! [`PointCloudReport`]; an infinite coordinate is an error. Readers stream: with the cloud's
//! own bounds the file is read twice (bounds, then cells), and nothing but the grid (and, for
//! `min_points > 1`, one byte per cell) is held in memory. `binary_compressed` PCD files are the
//! exception: LZF has no random access, so their decompressed points are held once. LAS and LAZ
//! files are read once: their header carries the bounds (if a point lies outside them after
//! all, the file is read again for the true bounds).
//!
//! With the cloud's own bounds, [`MapOptions::headroom_m`] of free space is added above its
//! highest point (20 m for LAS/LAZ by default). Without [`MapOptions::resolution`] the cell size
//! comes from the point spacing ([`super::cell_size`]) at no extra pass.

pub mod crs;
pub mod las;
pub mod lzf;
pub mod pcd;
pub mod ply;

use std::io;
use std::path::Path;

use nalgebra::Point3;

use crate::formats::cell_size::{self, CellSize, CellSizeBasis, PointSample};
use crate::formats::{MapError, MapFormat, MapOptions};
use crate::{GridError, VoxelGrid, checked_cell_count};

/// What a point-cloud load did with the points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PointCloudReport {
    /// Points in the file.
    pub points: u64,
    /// Points that fell in a cell of the grid.
    pub binned: u64,
    /// Points with a NaN coordinate, skipped.
    pub non_finite: u64,
    /// Finite points outside the caller's bounds, skipped.
    pub outside: u64,
}

/// What is wrong with a point-cloud file or array.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PointCloudError {
    /// A header line is malformed, or the header lacks something.
    #[error("header line {line}: {message}")]
    Header {
        /// 1-based line number.
        line: usize,
        /// What was wrong, with the text.
        message: String,
    },
    /// The points have no `x`, `y` or `z` field.
    #[error("the points have no {field:?} field (fields: {fields})")]
    MissingField {
        /// The missing field.
        field: &'static str,
        /// The fields the file has.
        fields: String,
    },
    /// The data is shorter than the header says.
    #[error("truncated: the header describes {expected} bytes of data, the file has {actual}")]
    Truncated {
        /// Bytes the header describes.
        expected: u128,
        /// Bytes present.
        actual: u64,
    },
    /// The data ends before record `index` (0-based) is complete.
    #[error("truncated: the data ends in record {index} of {count}")]
    TruncatedRecord {
        /// The incomplete record.
        index: u64,
        /// Records the header announces.
        count: u64,
    },
    /// Data follows the last record.
    #[error("{extra} after the last of the {count} records the header announces")]
    TrailingData {
        /// How much (for example "12 bytes" or "3 lines").
        extra: String,
        /// Records the header announces.
        count: u64,
    },
    /// An ASCII record is malformed.
    #[error("line {line}: {message}")]
    Record {
        /// 1-based line number in the file.
        line: u64,
        /// What was wrong, with the text.
        message: String,
    },
    /// A point has an infinite coordinate.
    #[error("point {index} has an infinite coordinate: ({x}, {y}, {z})")]
    InfiniteCoordinate {
        /// 0-based index of the point.
        index: u64,
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
    /// No finite point to take the cloud's bounds from.
    #[error(
        "the cloud has no finite points ({points} points, {non_finite} NaN); give origin and shape for an empty grid"
    )]
    NoPoints {
        /// Points read.
        points: u64,
        /// NaN points among them.
        non_finite: u64,
    },
    /// A `binary_compressed` PCD block does not decompress.
    #[error("LZF data: {0}")]
    Lzf(String),
    /// The LAS reader failed.
    #[error("LAS: {0}")]
    Las(String),
    /// The units of a LAS file's coordinates are not known.
    #[error(
        "LAS: {0}; give the unit to read it anyway (--units metres|feet|us-feet, Python units=)"
    )]
    Units(String),
    /// The grid cannot be built (too many cells).
    #[error(transparent)]
    Grid(#[from] GridError),
    /// Reading failed.
    #[error("{0}")]
    Io(#[from] io::Error),
}

pub use crate::formats::Scalar;

/// A stream of points: called with a visitor, it calls the visitor once per point, in file
/// order. It may be called twice (bounds, then cells).
pub type PointSource<'s> = dyn FnMut(&mut dyn FnMut([f64; 3])) -> Result<(), PointCloudError> + 's;

/// A point cloud read from a file: the grid, the report, for LAS the coordinates' units, and
/// the cell size chosen when the caller gave none.
#[derive(Clone, Debug)]
pub struct ReadCloud {
    /// The occupancy grid.
    pub grid: VoxelGrid,
    /// What happened to the points.
    pub report: PointCloudReport,
    /// For LAS/LAZ, the units the coordinates were read in (converted to metres).
    pub units: Option<crs::LasUnits>,
    /// The cell size taken from the points, when [`MapOptions::resolution`] was `None`.
    pub cell_size: Option<CellSize>,
}

/// Reads the point cloud at `path` (of `format`, one of the point formats) into a grid; see the
/// [module docs](self). Without [`MapOptions::resolution`] the cell size comes from the point
/// spacing ([`super::cell_size`]): for LAS/LAZ from the header, for the others from a sample
/// taken in the pass that finds the bounds, so no extra pass is made.
///
/// # Errors
/// [`MapError::NeedsResolution`] for `origin` and `shape` without a resolution (they count
/// cells), [`MapError::PointCloud`] for a malformed file (or LAS units this reader cannot
/// tell), [`MapError::Io`] when it cannot be opened.
pub fn read_point_cloud(
    path: &Path,
    format: MapFormat,
    options: &MapOptions,
) -> Result<ReadCloud, MapError> {
    if options.resolution.is_none() && options.bounds().is_some() {
        return Err(MapError::NeedsResolution {
            path: path.to_path_buf(),
            format: format.name(),
        });
    }
    // Open once up front so a missing file is an `Io` error with its errno.
    std::fs::File::open(path).map_err(|source| MapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let wrap = |source| MapError::PointCloud {
        path: path.to_path_buf(),
        source: Box::new(source),
    };
    let mut options = options.clone();
    if options.bounds().is_none() {
        options.headroom_m = Some(options.headroom_for(format));
    }
    if format == MapFormat::Las {
        return read_las(path, &options).map_err(wrap);
    }
    let mut source = |visit: &mut dyn FnMut([f64; 3])| match format {
        MapFormat::Pcd => pcd::for_each_point(path, visit),
        _ => ply::for_each_point(path, visit),
    };
    let Some(resolution) = options.resolution else {
        // The bounds pass also samples the points for their spacing.
        let headroom = options.headroom_m.unwrap_or(0.0);
        let survey = survey(&mut source, true).map_err(wrap)?;
        let (spacing_m, sample) = survey.sample.spacing().unwrap_or((0.0, 1));
        let basis = CellSizeBasis::NeighbourSpacing { spacing_m, sample };
        let chosen = CellSize::choose(spacing_m, basis, survey.lo, survey.hi, headroom);
        let resolution = chosen.resolution_m;
        let (origin, shape) =
            bounds_from_extent(survey.lo, survey.hi, resolution, headroom).map_err(wrap)?;
        let within = MapOptions {
            origin: Some(origin),
            shape: Some(shape),
            headroom_m: None,
            ..options
        };
        let (grid, report) = bin_points(&mut source, resolution, &within).map_err(wrap)?;
        return Ok(ReadCloud {
            grid,
            report,
            units: None,
            cell_size: Some(chosen),
        });
    };
    let (grid, report) = bin_points(&mut source, resolution, &options).map_err(wrap)?;
    Ok(ReadCloud {
        grid,
        report,
        units: None,
        cell_size: None,
    })
}

/// [`read_point_cloud`] of a LAS/LAZ file, read once within its header's bounds (again with
/// the cloud's own when a point lies outside them); without a resolution, the cell size is
/// the header's mean point spacing.
fn read_las(path: &Path, options: &MapOptions) -> Result<ReadCloud, PointCloudError> {
    let (reader, summary) = las::open_with_summary(path, options.units)?;
    let u = &summary.units;
    let metres = [u.horizontal_m, u.horizontal_m, u.vertical_m];
    // The first pass reads on from the header already parsed; a second one reopens.
    let mut opened = Some(reader);
    let mut source = |visit: &mut dyn FnMut([f64; 3])| match opened.take() {
        Some(reader) => las::for_each_point_of(reader, metres, visit),
        None => las::for_each_point(path, metres, visit),
    };
    let (lo, hi) = summary.bounds_m;
    let headroom = options.headroom_m.unwrap_or(0.0);
    let cell_size = options.resolution.is_none().then(|| {
        let spacing_m = cell_size::aerial_spacing(lo, hi, summary.count);
        let basis = CellSizeBasis::AerialSpacing { spacing_m };
        CellSize::choose(spacing_m, basis, lo, hi, headroom)
    });
    let resolution = options
        .resolution
        .or(cell_size.map(|c| c.resolution_m))
        .unwrap_or(1.0);
    let header_bounds = if options.bounds().is_none() {
        bounds_from_extent(lo, hi, resolution, headroom).ok()
    } else {
        None
    };
    let (grid, report) = match header_bounds {
        Some((origin, shape)) => {
            let within = MapOptions {
                origin: Some(origin),
                shape: Some(shape),
                headroom_m: None,
                ..options.clone()
            };
            let (grid, report) = bin_points(&mut source, resolution, &within)?;
            if report.outside == 0 {
                (grid, report)
            } else {
                // The header's bounds are wrong: take the cloud's own.
                bin_points(&mut source, resolution, options)?
            }
        }
        None => bin_points(&mut source, resolution, options)?,
    };
    Ok(ReadCloud {
        grid,
        report,
        units: Some(summary.units),
        cell_size,
    })
}

/// Bins the points `source` produces (it calls its argument once per point, and may be called
/// twice) at `resolution` within `options`' bounds, or the cloud's.
///
/// ```
/// use dastar_grid::MapOptions;
/// use dastar_grid::formats::pointcloud::bin_points;
///
/// let points = [[0.2, 0.2, 0.2], [2.7, 1.2, 0.4], [f64::NAN, 0.0, 0.0]];
/// let mut source = |visit: &mut dyn FnMut([f64; 3])| {
///     points.iter().for_each(|&p| visit(p));
///     Ok(())
/// };
/// let (grid, report) = bin_points(&mut source, 0.5, &MapOptions::default())?;
/// assert_eq!(grid.dims(), [6, 3, 1]);
/// assert_eq!((report.points, report.binned, report.non_finite), (3, 2, 1));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`PointCloudError::InfiniteCoordinate`], [`PointCloudError::NoPoints`] (cloud bounds with no
/// finite point), [`PointCloudError::Grid`] for a grid past [`crate::MAX_CELLS`] (refused
/// before allocating), and whatever `source` returns.
pub fn bin_points(
    source: &mut PointSource<'_>,
    resolution: f64,
    options: &MapOptions,
) -> Result<(VoxelGrid, PointCloudReport), PointCloudError> {
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(GridError::InvalidResolution { value: resolution }.into());
    }
    let (origin, dims) = match options.bounds() {
        Some(bounds) => bounds,
        None => cloud_bounds(source, resolution, options.headroom_m.unwrap_or(0.0))?,
    };
    let mut grid = VoxelGrid::new(dims, resolution, origin)?;
    let min_points = options.min_points.clamp(1, 255) as u8;
    let mut counts = if min_points > 1 {
        vec![0u8; grid.cell_count()]
    } else {
        Vec::new()
    };
    let mut report = PointCloudReport::default();
    let mut infinite = None;
    let [nx, ny, nz] = dims.map(f64::from);
    let (sx, sy) = (dims[0] as usize, dims[0] as usize * dims[1] as usize);
    source(&mut |p| {
        let index = report.points;
        report.points += 1;
        if p.iter().any(|v| v.is_nan()) {
            report.non_finite += 1;
            return;
        }
        if p.iter().any(|v| v.is_infinite()) {
            infinite.get_or_insert((index, p));
            return;
        }
        let c = [0, 1, 2].map(|a| ((p[a] - origin[a]) / resolution).floor());
        if c.iter().any(|&v| v < 0.0) || c[0] >= nx || c[1] >= ny || c[2] >= nz {
            report.outside += 1;
            return;
        }
        report.binned += 1;
        let flat = c[0] as usize + sx * c[1] as usize + sy * c[2] as usize;
        if min_points == 1 {
            grid.set_flat(flat, true);
        } else {
            counts[flat] = counts[flat].saturating_add(1);
        }
    })?;
    if let Some((index, [x, y, z])) = infinite {
        return Err(PointCloudError::InfiniteCoordinate { index, x, y, z });
    }
    if min_points > 1 {
        for (n, chunk) in counts.chunks(64).enumerate() {
            let bits = chunk
                .iter()
                .enumerate()
                .fold(0u64, |w, (b, &c)| w | (u64::from(c >= min_points) << b));
            grid.or_bits_at(64 * n, bits);
        }
    }
    Ok((grid, report))
}

/// The cloud's bounds: origin at its min corner rounded down to whole cells, enough cells to
/// hold its max corner and `headroom_m` above it.
fn cloud_bounds(
    source: &mut PointSource<'_>,
    resolution: f64,
    headroom_m: f64,
) -> Result<(Point3<f64>, [u32; 3]), PointCloudError> {
    let survey = survey(source, false)?;
    bounds_from_extent(survey.lo, survey.hi, resolution, headroom_m)
}

/// What one pass over a cloud finds: its finite points' min and max corners and, when asked
/// for, a sample of them for their spacing.
struct Survey {
    lo: [f64; 3],
    hi: [f64; 3],
    sample: PointSample,
}

/// One pass over `source` for [`Survey`].
///
/// # Errors
/// [`PointCloudError::InfiniteCoordinate`], [`PointCloudError::NoPoints`], and whatever
/// `source` returns.
fn survey(source: &mut PointSource<'_>, sample: bool) -> Result<Survey, PointCloudError> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    let (mut points, mut non_finite) = (0u64, 0u64);
    let mut infinite = None;
    let mut kept = if sample {
        PointSample::new()
    } else {
        PointSample::default()
    };
    source(&mut |p| {
        points += 1;
        if p.iter().any(|v| v.is_nan()) {
            non_finite += 1;
        } else if p.iter().any(|v| v.is_infinite()) {
            infinite.get_or_insert((points - 1, p));
        } else {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
            if sample {
                kept.offer(p);
            }
        }
    })?;
    if let Some((index, [x, y, z])) = infinite {
        return Err(PointCloudError::InfiniteCoordinate { index, x, y, z });
    }
    if lo[0] > hi[0] {
        return Err(PointCloudError::NoPoints { points, non_finite });
    }
    Ok(Survey {
        lo,
        hi,
        sample: kept,
    })
}

/// The grid over points from `lo` to `hi` (finite, `lo ≤ hi`): origin at `lo` rounded down to
/// whole cells, enough cells to hold `hi` and `headroom_m` above it.
fn bounds_from_extent(
    lo: [f64; 3],
    hi: [f64; 3],
    resolution: f64,
    headroom_m: f64,
) -> Result<(Point3<f64>, [u32; 3]), PointCloudError> {
    if !(lo.iter().chain(&hi).all(|v| v.is_finite()) && (0..3).all(|a| lo[a] <= hi[a])) {
        return Err(PointCloudError::Las(format!(
            "the bounds {lo:?} to {hi:?} are not a box"
        )));
    }
    let origin = lo.map(|v| (v / resolution).floor() * resolution);
    // The same formula the binning uses, so the max point lands in the last cell.
    let mut cells = [0, 1, 2].map(|a| ((hi[a] - origin[a]) / resolution).floor() + 1.0);
    cells[2] += (headroom_m / resolution).ceil();
    let sizes = cells.map(|c| if c < 1.8e19 { c as u64 } else { u64::MAX });
    checked_cell_count(sizes)?;
    Ok((Point3::from(origin), sizes.map(|s| s as u32)))
}

/// A cloud of points in memory, binned; see [`bin_points`].
///
/// # Errors
/// As [`bin_points`].
pub fn grid_from_points(
    points: &(impl IntoIterator<Item = [f64; 3]> + Clone),
    resolution: f64,
    options: &MapOptions,
) -> Result<(VoxelGrid, PointCloudReport), PointCloudError> {
    let mut source = |visit: &mut dyn FnMut([f64; 3])| {
        points.clone().into_iter().for_each(&mut *visit);
        Ok(())
    };
    bin_points(&mut source, resolution, options)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridIndex;

    #[test]
    fn points_fall_in_floor_cells() {
        let pts = vec![
            [0.0, 0.0, 0.0],
            [0.99, 0.5, 0.1],
            [1.0, 2.0, 3.0],
            [-0.5, 0.0, 0.0],
        ];
        let (grid, report) = grid_from_points(&pts, 1.0, &MapOptions::default()).expect("bins");
        assert_eq!(grid.origin(), Point3::new(-1.0, 0.0, 0.0));
        assert_eq!(grid.dims(), [3, 3, 4]);
        assert_eq!(report.binned, 4);
        assert_eq!(grid.occupied_count(), 3);
        assert!(grid.is_occupied(GridIndex::new(2, 2, 3)));
    }

    #[test]
    fn min_points_filters_noise_and_outside_points_are_counted() {
        let pts = vec![
            [0.5, 0.5, 0.5],
            [0.6, 0.5, 0.5],
            [1.5, 0.5, 0.5],
            [9.0, 0.0, 0.0],
        ];
        let options = MapOptions {
            origin: Some(Point3::origin()),
            shape: Some([2, 1, 1]),
            min_points: 2,
            ..MapOptions::default()
        };
        let (grid, report) = grid_from_points(&pts, 1.0, &options).expect("bins");
        assert_eq!(grid.occupied_flat().collect::<Vec<_>>(), vec![0]);
        assert_eq!((report.binned, report.outside), (3, 1));
    }

    #[test]
    fn infinite_and_empty_clouds_are_errors() {
        let err = grid_from_points(&[[0.0, f64::INFINITY, 0.0]], 1.0, &MapOptions::default())
            .unwrap_err();
        assert!(
            matches!(err, PointCloudError::InfiniteCoordinate { index: 0, .. }),
            "{err}"
        );
        let err = grid_from_points(&[[f64::NAN; 3]], 1.0, &MapOptions::default()).unwrap_err();
        assert!(
            matches!(
                err,
                PointCloudError::NoPoints {
                    points: 1,
                    non_finite: 1
                }
            ),
            "{err}"
        );
        let err = grid_from_points(&[[0.0; 3], [1e12, 0.0, 0.0]], 0.001, &MapOptions::default())
            .unwrap_err();
        assert!(
            matches!(err, PointCloudError::Grid(GridError::TooManyCells { .. })),
            "{err}"
        );
    }
}
