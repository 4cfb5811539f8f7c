//! The cell size a map gets when the caller gives none ([`MapOptions::resolution`] `None`):
//! from the data, on the 1-2-5 series, no finer than [`MIN_DEFAULT_CELL_M`] and coarsened until
//! the grid has at most [`DEFAULT_CELL_CAP`] cells (see `docs/design.md`, decision 22).
//!
//! - Airborne clouds (LAS/LAZ): the mean point spacing `sqrt(area / points)` from the header's
//!   bounds and count, so no point is read for it.
//! - Other clouds (PCD, PLY points, often one frame of a 3D sensor): the median distance to the
//!   nearest neighbour in a seeded hash sample of the points, taken in the pass that finds the
//!   bounds, scaled to the whole cloud as for points on surfaces.
//! - Meshes: the longest side of the mesh over 1000.
//! - Footprints and box scenes: 1 m.
//!
//! Each rounds up to the next 1, 2 or 5 × 10ᵏ metres: a cell at least the point spacing gives a
//! scanned surface a closed layer of cells rather than a sieve.
//!
//! [`MapOptions::resolution`]: super::MapOptions::resolution

use std::fmt;

/// The most cells a grid with a default cell size has: the size is coarsened on the 1-2-5
/// series until the grid fits (2·10⁸ cells are 25 MB of occupancy bits, and the planner's
/// layers a few bytes per cell on top).
pub const DEFAULT_CELL_CAP: u64 = 200_000_000;

/// The finest default cell size, metres: a tenth of the default UAV radius (0.5 m). Conservative
/// rasterisation narrows a gap by up to a cell on each side, so at this size a passage the
/// sphere fits through with 10 % to spare stays open; finer cells cost 8× per halving and
/// change little for a sphere of that size.
pub const MIN_DEFAULT_CELL_M: f64 = 0.05;

/// The default cell size of footprints and box scenes, metres: buildings and boxes are given
/// in whole metres, and a metre is a fifth of a typical street's width.
pub const SCENE_CELL_M: f64 = 1.0;

/// Points kept for the nearest-neighbour spacing of a cloud (between this and twice this).
pub(crate) const SPACING_SAMPLE: usize = 1 << 14;

/// What a default cell size was taken from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CellSizeBasis {
    /// An airborne cloud's mean spacing, `sqrt(area / points)` over its header's bounds.
    AerialSpacing {
        /// The spacing, metres.
        spacing_m: f64,
    },
    /// The median nearest-neighbour spacing of a sample of the points, scaled to the cloud.
    NeighbourSpacing {
        /// The spacing, metres.
        spacing_m: f64,
        /// Points in the sample.
        sample: usize,
    },
    /// A mesh's longest side over 1000.
    MeshExtent {
        /// The longest side of the mesh's bounding box, metres.
        longest_side_m: f64,
    },
    /// The fixed size of footprints and box scenes, [`SCENE_CELL_M`].
    Scene,
}

/// A cell size chosen from the data, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellSize {
    /// The cell size, metres.
    pub resolution_m: f64,
    /// What it was taken from.
    pub basis: CellSizeBasis,
    /// When the size the data asked for would have made more than [`DEFAULT_CELL_CAP`] cells:
    /// that size, metres.
    pub coarsened_from_m: Option<f64>,
}

impl fmt::Display for CellSize {
    /// `cell size 0.5 m from the point spacing 0.21 m`, and what coarsened it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cell size {} m", self.resolution_m)?;
        match self.basis {
            CellSizeBasis::AerialSpacing { spacing_m } => {
                write!(f, " from the mean point spacing {}", metres(spacing_m))?;
            }
            CellSizeBasis::NeighbourSpacing { spacing_m, .. } => {
                write!(f, " from the point spacing {}", metres(spacing_m))?;
            }
            CellSizeBasis::MeshExtent { longest_side_m } => write!(
                f,
                " from the mesh's longest side, {} (1000 cells)",
                metres(longest_side_m)
            )?,
            CellSizeBasis::Scene => write!(f, ", the default for this format")?,
        }
        if let Some(fine) = self.coarsened_from_m {
            write!(
                f,
                ", coarsened from {fine} m to stay under {DEFAULT_CELL_CAP:.0e} cells"
            )?;
        }
        Ok(())
    }
}

/// `0.213 m`: three significant digits.
fn metres(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v} m");
    }
    let decimals = (2 - v.log10().floor() as i32).max(0) as usize;
    let rounded = format!("{v:.decimals$}");
    format!("{} m", rounded.parse::<f64>().unwrap_or(v))
}

impl CellSize {
    /// The size for data asking for `wanted_m` (its spacing, or extent over 1000) whose box runs
    /// from `lo` to `hi` with `headroom_m` above: `wanted_m` rounded up on the 1-2-5 series, at
    /// least [`MIN_DEFAULT_CELL_M`], then coarsened along the series while the grid would have
    /// more than [`DEFAULT_CELL_CAP`] cells.
    pub fn choose(
        wanted_m: f64,
        basis: CellSizeBasis,
        lo: [f64; 3],
        hi: [f64; 3],
        headroom_m: f64,
    ) -> Self {
        let first = series_ceil(wanted_m.max(MIN_DEFAULT_CELL_M));
        let mut resolution_m = first;
        while cells_at(lo, hi, headroom_m, resolution_m) > u128::from(DEFAULT_CELL_CAP) {
            resolution_m = series_ceil(resolution_m * 1.5);
        }
        Self {
            resolution_m,
            basis,
            coarsened_from_m: (resolution_m > first).then_some(first),
        }
    }
}

/// The smallest 1, 2 or 5 × 10ᵏ that is at least `x` (positive), within a relative 10⁻⁹ so a
/// spacing of exactly 0.5 m gives 0.5 m. Non-finite or non-positive `x` gives
/// [`MIN_DEFAULT_CELL_M`].
pub fn series_ceil(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return MIN_DEFAULT_CELL_M;
    }
    let mut k = x.log10().floor() as i32 - 1;
    loop {
        for m in [1.0, 2.0, 5.0] {
            // Built from an exact power of ten so the value prints as it reads (0.05, not
            // 0.05000000000000001).
            let v = if k >= 0 {
                m * 10f64.powi(k)
            } else {
                m / 10f64.powi(-k)
            };
            if v >= x * (1.0 - 1e-9) {
                return v;
            }
        }
        k += 1;
    }
}

/// An upper bound of the cells of a grid over `lo..hi` (plus `headroom_m` above) at
/// `resolution_m`, whichever way the reader rounds its origin.
fn cells_at(lo: [f64; 3], hi: [f64; 3], headroom_m: f64, resolution_m: f64) -> u128 {
    (0..3)
        .map(|a| {
            let mut side = (hi[a] - lo[a]).max(0.0);
            if a == 2 {
                side += headroom_m.max(0.0);
            }
            let cells = (side / resolution_m).ceil() + 2.0;
            if cells < 1e30 {
                cells as u128
            } else {
                1e30 as u128
            }
        })
        .fold(1u128, u128::saturating_mul)
}

/// The mean spacing of `count` points spread over the horizontal box `lo..hi`:
/// `sqrt(area / count)`; along the longer side when the box has no area, 0 for one point.
pub fn aerial_spacing(lo: [f64; 3], hi: [f64; 3], count: u64) -> f64 {
    let (dx, dy) = ((hi[0] - lo[0]).max(0.0), (hi[1] - lo[1]).max(0.0));
    let n = count.max(1) as f64;
    if dx * dy > 0.0 {
        (dx * dy / n).sqrt()
    } else {
        dx.max(dy) / n
    }
}

/// A sample of a stream of points that is the same for the same stream: point `i` is kept when
/// a hash of `i` is under a threshold, halved (dropping the kept points over it) whenever more
/// than twice [`SPACING_SAMPLE`] are kept. Unlike every n-th point, it cannot alias with the rows
/// of an organised cloud.
#[derive(Debug, Default)]
pub(crate) struct PointSample {
    kept: Vec<(u64, [f64; 3])>,
    threshold: u64,
    seen: u64,
}

impl PointSample {
    /// An empty sample.
    pub(crate) fn new() -> Self {
        Self {
            kept: Vec::with_capacity(2 * SPACING_SAMPLE + 1),
            threshold: u64::MAX,
            seen: 0,
        }
    }

    /// Offers the next finite point.
    pub(crate) fn offer(&mut self, p: [f64; 3]) {
        let h = splitmix64(self.seen);
        self.seen += 1;
        if h > self.threshold {
            return;
        }
        self.kept.push((h, p));
        if self.kept.len() > 2 * SPACING_SAMPLE {
            self.threshold /= 2;
            let t = self.threshold;
            self.kept.retain(|&(h, _)| h <= t);
        }
    }

    /// The median distance between a point and its nearest distinct neighbour, scaled from the
    /// sample to the whole stream as for points on surfaces (a sample of a fraction `f` of them
    /// is `1/√f` times as far apart), and the sample's size; `None` with fewer than two distinct
    /// points.
    pub(crate) fn spacing(&self) -> Option<(f64, usize)> {
        let mut pts: Vec<[f64; 3]> = self.kept.iter().map(|&(_, p)| p).collect();
        // Swept along the widest axis: a scan of a wall or floor is flat across one axis, and a
        // sweep across that one would compare every pair.
        let extent = |a: usize| {
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[a]), hi.max(p[a]))
                });
            hi - lo
        };
        let axis = (0..3)
            .max_by(|&a, &b| extent(a).total_cmp(&extent(b)))
            .unwrap_or(0);
        let order = [axis, (axis + 1) % 3, (axis + 2) % 3];
        pts.sort_by(|a, b| {
            (a[order[0]].total_cmp(&b[order[0]]))
                .then(a[order[1]].total_cmp(&b[order[1]]))
                .then(a[order[2]].total_cmp(&b[order[2]]))
        });
        // Repeated points (a sensor's "no return" at the origin, say) are one point.
        pts.dedup();
        let mut nearest: Vec<f64> = (0..pts.len())
            .filter_map(|i| nearest_distinct(&pts, i, axis))
            .collect();
        if nearest.is_empty() {
            return None;
        }
        let mid = nearest.len() / 2;
        let (_, median, _) = nearest.select_nth_unstable_by(mid, f64::total_cmp);
        let fraction = self.kept.len() as f64 / self.seen.max(1) as f64;
        Some((*median * fraction.sqrt(), self.kept.len()))
    }
}

/// The distance from `pts[i]` to its nearest point at a positive distance, in `pts` sorted along
/// `axis`: a sweep out from `i` each way, stopped once that axis alone is farther than the best.
fn nearest_distinct(pts: &[[f64; 3]], i: usize, axis: usize) -> Option<f64> {
    let p = pts[i];
    let mut best = f64::INFINITY;
    // Walks one side outwards; returns once x alone is at least the best distance.
    let mut walk = |side: &mut dyn Iterator<Item = &[f64; 3]>| {
        for q in side {
            if (q[axis] - p[axis]).powi(2) >= best {
                return;
            }
            let d2 = (0..3).map(|a| (q[a] - p[a]).powi(2)).sum::<f64>();
            if d2 > 0.0 && d2 < best {
                best = d2;
            }
        }
    };
    walk(&mut pts[i + 1..].iter());
    walk(&mut pts[..i].iter().rev());
    best.is_finite().then(|| best.sqrt())
}

/// `SplitMix64`: a fixed, well-mixed hash of a point's index.
fn splitmix64(i: u64) -> u64 {
    let mut z = i.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests;
