//! The lowest and the highest occupied cell of every column of a voxel grid, so a fan of rays
//! can skip the columns it passes above or below.

use crate::grid::VoxelGrid;

/// Per column `(i, j)` of a grid (flat index `i + nx·j`), the lowest and the highest occupied
/// layer `k`; `lowest > highest` marks a column with no occupied cell.
#[derive(Clone, Debug)]
pub(super) struct Columns {
    /// `[lowest, highest]` per column.
    spans: Vec<[u16; 2]>,
}

/// The mark of a column with no occupied cell.
const EMPTY: [u16; 2] = [u16::MAX, 0];

impl Columns {
    /// The columns of `grid`, or `None` when it has more layers than a `u16` counts (the spans
    /// would not fit; rays are then cast one by one). Reads every occupancy word twice.
    pub(super) fn new(grid: &VoxelGrid) -> Option<Self> {
        let [nx, ny, nz] = grid.dims().map(|n| n as usize);
        if nz >= usize::from(u16::MAX) {
            return None;
        }
        let layer = nx * ny;
        let mut spans = vec![EMPTY; layer];
        let mut seen = vec![0u64; layer.div_ceil(64)];
        let words = grid.words();
        // One pass upward: a column's lowest cell is the first layer that has its bit (then
        // masked out by `seen`); its highest is the last layer whose cell has a free one above
        // (the top layer's cells have none).
        for k in 0..nz {
            let base = k * layer;
            for (c, seen_word) in seen.iter_mut().enumerate() {
                let count = (layer - c * 64).min(64);
                let bits = bits64(words, base + c * 64, count);
                if bits == 0 {
                    continue;
                }
                let above = if k + 1 < nz {
                    bits64(words, base + layer + c * 64, count)
                } else {
                    0
                };
                let mut lowest = bits & !*seen_word;
                *seen_word |= bits;
                while lowest != 0 {
                    spans[c * 64 + lowest.trailing_zeros() as usize][0] = k as u16;
                    lowest &= lowest - 1;
                }
                let mut tops = bits & !above;
                while tops != 0 {
                    spans[c * 64 + tops.trailing_zeros() as usize][1] = k as u16;
                    tops &= tops - 1;
                }
            }
        }
        Some(Self { spans })
    }

    /// The lowest and highest occupied layer of the column at flat index `column`, or `None`.
    #[inline]
    pub(super) fn span(&self, column: usize) -> Option<(u32, u32)> {
        let [lowest, highest] = self.spans[column];
        (lowest <= highest).then_some((u32::from(lowest), u32::from(highest)))
    }
}

/// `count` (≤ 64) occupancy bits from flat index `flat`, bit 0 = `flat`; bits past the words read
/// as zero.
#[inline]
fn bits64(words: &[u64], flat: usize, count: usize) -> u64 {
    let (w, shift) = (flat >> 6, flat & 63);
    let lo = words.get(w).copied().unwrap_or(0) >> shift;
    let hi = if shift == 0 {
        0
    } else {
        words.get(w + 1).copied().unwrap_or(0) << (64 - shift)
    };
    let mask = if count == 64 {
        u64::MAX
    } else {
        (1u64 << count) - 1
    };
    (lo | hi) & mask
}

#[cfg(test)]
mod tests {
    use nalgebra::Point3;

    use super::*;
    use crate::grid::GridIndex;

    #[test]
    fn spans_are_each_columns_lowest_and_highest_cell() {
        // 13 × 7 columns, so layers do not start on a word.
        let mut grid = VoxelGrid::new([13, 7, 9], 1.0, Point3::origin()).unwrap();
        for (i, j, k) in [
            (0, 0, 3),
            (0, 0, 5),
            (12, 6, 8),
            (5, 3, 0),
            (5, 3, 1),
            (7, 2, 4),
        ] {
            grid.set(GridIndex::new(i, j, k), true).unwrap();
        }
        let columns = Columns::new(&grid).unwrap();
        for j in 0..7 {
            for i in 0..13 {
                let ks: Vec<u32> = (0..9)
                    .filter(|&k| grid.is_occupied(GridIndex::new(i, j, k)))
                    .collect();
                let expected = ks.first().zip(ks.last()).map(|(&a, &b)| (a, b));
                assert_eq!(
                    columns.span((i + 13 * j) as usize),
                    expected,
                    "column ({i}, {j})"
                );
            }
        }
    }
}
