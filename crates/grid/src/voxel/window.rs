//! Boxes of cells: cut a box out of a grid, write one into it, and find where two differ.
//!
//! These are the primitives of updates that follow a changing map: a new snapshot of the part of
//! the map a scan saw is compared with the grid, and only the box where they differ is written
//! and re-derived.

use super::VoxelGrid;
use crate::{GridError, GridIndex, Result};

/// A box of grid cells: `dims` cells along each axis from `first` (inclusive).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CellBox {
    /// The corner cell with the smallest indices.
    pub first: GridIndex,
    /// Cells along x, y and z (each may be zero: an empty box).
    pub dims: [u32; 3],
}

impl CellBox {
    /// The box of `dims` cells from `first`.
    pub fn new(first: GridIndex, dims: [u32; 3]) -> Self {
        Self { first, dims }
    }

    /// The box of a whole grid of `dims` cells.
    pub fn whole(dims: [u32; 3]) -> Self {
        Self::new(GridIndex::new(0, 0, 0), dims)
    }

    /// One past the last cell along each axis (saturating).
    pub fn end(&self) -> [u32; 3] {
        let f = self.first.to_array();
        [0, 1, 2].map(|a| f[a].saturating_add(self.dims[a]))
    }

    /// Whether the box holds no cell.
    pub fn is_empty(&self) -> bool {
        self.dims.contains(&0)
    }

    /// Cells in the box.
    pub fn cell_count(&self) -> u64 {
        self.dims.iter().map(|&d| u64::from(d)).product()
    }

    /// Whether `cell` lies in the box.
    pub fn contains(&self, cell: GridIndex) -> bool {
        let (c, f, e) = (cell.to_array(), self.first.to_array(), self.end());
        (0..3).all(|a| f[a] <= c[a] && c[a] < e[a])
    }

    /// Whether the box lies inside a grid of `grid_dims` cells.
    pub fn fits(&self, grid_dims: [u32; 3]) -> bool {
        let f = self.first.to_array();
        (0..3).all(|a| u64::from(f[a]) + u64::from(self.dims[a]) <= u64::from(grid_dims[a]))
    }

    /// The box grown by `by` cells on every side, clipped to a grid of `grid_dims` cells.
    #[must_use]
    pub fn grown(&self, by: u32, grid_dims: [u32; 3]) -> Self {
        let (f, e) = (self.first.to_array(), self.end());
        let lo = [0, 1, 2].map(|a| f[a].saturating_sub(by));
        let hi = [0, 1, 2].map(|a| e[a].saturating_add(by).min(grid_dims[a]));
        Self::new(
            GridIndex::from(lo),
            [0, 1, 2].map(|a| hi[a].saturating_sub(lo[a])),
        )
    }

    /// The smallest box holding both (an empty box adds nothing).
    #[must_use]
    pub fn union(&self, other: &Self) -> Self {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        let (f1, e1, f2, e2) = (
            self.first.to_array(),
            self.end(),
            other.first.to_array(),
            other.end(),
        );
        let lo = [0, 1, 2].map(|a| f1[a].min(f2[a]));
        let hi = [0, 1, 2].map(|a| e1[a].max(e2[a]));
        Self::new(GridIndex::from(lo), [0, 1, 2].map(|a| hi[a] - lo[a]))
    }
}

impl VoxelGrid {
    /// The cells of `bx` as a grid of their own, its origin at the box's corner.
    ///
    /// ```
    /// use dastar_grid::{CellBox, GridIndex, VoxelGrid};
    /// use nalgebra::Point3;
    ///
    /// let mut grid = VoxelGrid::new([100, 4, 3], 1.0, Point3::origin())?;
    /// grid.set(GridIndex::new(70, 2, 1), true)?;
    /// let part = grid.crop(CellBox::new(GridIndex::new(60, 1, 1), [20, 2, 2]))?;
    /// assert_eq!(part.occupied_cells().collect::<Vec<_>>(), vec![GridIndex::new(10, 1, 0)]);
    /// assert_eq!(part.origin(), Point3::new(60.0, 1.0, 1.0));
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::CellOutsideGrid`] naming the box's far corner when it reaches past the grid,
    /// and [`GridError::EmptyGrid`] for an empty box.
    pub fn crop(&self, bx: CellBox) -> Result<VoxelGrid> {
        self.check_box(bx)?;
        let offset = nalgebra::Vector3::from(bx.first.to_array().map(f64::from));
        let mut out = VoxelGrid::new(
            bx.dims,
            self.resolution_m,
            self.origin + offset * self.resolution_m,
        )?;
        out.copy_box_from(self, bx.first, CellBox::whole(bx.dims))?;
        Ok(out)
    }

    /// Writes the cells of `src` from `src_first` into the cells of `dst` of this grid (the same
    /// shape of box in both), a row of up to 57 cells at a time.
    ///
    /// # Errors
    /// [`GridError::CellOutsideGrid`] when either box reaches past its grid.
    pub fn copy_box_from(
        &mut self,
        src: &VoxelGrid,
        src_first: GridIndex,
        dst: CellBox,
    ) -> Result<()> {
        self.check_box(dst)?;
        src.check_box(CellBox::new(src_first, dst.dims))?;
        if dst.is_empty() {
            return Ok(());
        }
        let [nx, ny, nz] = dst.dims;
        let dims = self.dims;
        let words = self.words_mut();
        for k in 0..nz {
            for j in 0..ny {
                let s = src.row_flat(src_first, j, k);
                let d = flat_of(dims, dst.first, j, k);
                let mut x = 0;
                while x < nx {
                    let n = (nx - x).min(57);
                    let bits = src.bits_at(s + x as usize, n);
                    write_bits(words, d + x as usize, n, bits);
                    x += n;
                }
            }
        }
        Ok(())
    }

    /// The smallest box (in this grid's cells) holding every cell where `patch`, laid on this
    /// grid at `first`, differs from it; `None` when they agree everywhere.
    ///
    /// # Errors
    /// [`GridError::CellOutsideGrid`] when the patch reaches past the grid.
    pub fn changed_box(&self, first: GridIndex, patch: &VoxelGrid) -> Result<Option<CellBox>> {
        let bx = CellBox::new(first, patch.dims());
        self.check_box(bx)?;
        let [nx, ny, nz] = bx.dims;
        let (mut lo, mut hi) = ([u32::MAX; 3], [0u32; 3]);
        let origin = GridIndex::new(0, 0, 0);
        for k in 0..nz {
            for j in 0..ny {
                let (p, g) = (patch.row_flat(origin, j, k), self.row_flat(first, j, k));
                let mut x = 0;
                while x < nx {
                    let n = (nx - x).min(57);
                    let diff = patch.bits_at(p + x as usize, n) ^ self.bits_at(g + x as usize, n);
                    if diff != 0 {
                        let (a, b) = (x + diff.trailing_zeros(), x + 63 - diff.leading_zeros());
                        for (axis, (l, h)) in [(a, b), (j, j), (k, k)].into_iter().enumerate() {
                            lo[axis] = lo[axis].min(l);
                            hi[axis] = hi[axis].max(h + 1);
                        }
                    }
                    x += n;
                }
            }
        }
        if lo[0] == u32::MAX {
            return Ok(None);
        }
        let f = first.to_array();
        Ok(Some(CellBox::new(
            GridIndex::from([0, 1, 2].map(|a| f[a] + lo[a])),
            [0, 1, 2].map(|a| hi[a] - lo[a]),
        )))
    }

    /// [`GridError::CellOutsideGrid`] unless `bx` lies inside the grid.
    fn check_box(&self, bx: CellBox) -> Result<()> {
        if bx.fits(self.dims) {
            Ok(())
        } else {
            Err(GridError::CellOutsideGrid {
                cell: GridIndex::from(bx.end()),
                nx: self.dims[0],
                ny: self.dims[1],
                nz: self.dims[2],
            })
        }
    }

    /// The flat index of cell `first + (0, j, k)`.
    fn row_flat(&self, first: GridIndex, j: u32, k: u32) -> usize {
        flat_of(self.dims, first, j, k)
    }
}

/// The flat index of cell `first + (0, j, k)` in a grid of `dims`.
fn flat_of(dims: [u32; 3], first: GridIndex, j: u32, k: u32) -> usize {
    let (nx, ny) = (dims[0] as usize, dims[1] as usize);
    first.i as usize + nx * ((first.j + j) as usize + ny * (first.k + k) as usize)
}

/// Writes the `n` (≤ 57) low bits of `value` at bits `flat..flat + n` of `words`.
fn write_bits(words: &mut [u64], flat: usize, n: u32, value: u64) {
    let mask = (1u64 << n) - 1;
    let (w, s) = (flat >> 6, flat & 63);
    words[w] = (words[w] & !(mask << s)) | ((value & mask) << s);
    if s + n as usize > 64 {
        let high = 64 - s;
        words[w + 1] = (words[w + 1] & !(mask >> high)) | ((value & mask) >> high);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;
    use proptest::prelude::*;

    fn arb_grid() -> impl Strategy<Value = VoxelGrid> {
        ([1u32..140, 1u32..6, 1u32..5], any::<u64>()).prop_map(|(dims, seed)| {
            let n = (dims[0] * dims[1] * dims[2]) as usize;
            let occ: Vec<bool> = (0..n)
                .map(|f| (seed.rotate_left(f as u32 % 64) ^ (f as u64 * 0x9e37)).is_multiple_of(3))
                .collect();
            VoxelGrid::from_occupancy(dims, 1.0, Point3::origin(), &occ).unwrap()
        })
    }

    fn arb_box(dims: [u32; 3], pick: [u32; 6]) -> CellBox {
        let lo = [0, 1, 2].map(|a| pick[a] % dims[a]);
        let size = [0, 1, 2].map(|a| 1 + pick[a + 3] % (dims[a] - lo[a]));
        CellBox::new(GridIndex::from(lo), size)
    }

    proptest! {
        #[test]
        fn crop_then_copy_back_round_trips(grid in arb_grid(), pick in any::<[u32; 6]>()) {
            let bx = arb_box(grid.dims(), pick);
            let part = grid.crop(bx).unwrap();
            for c in part.occupied_cells().collect::<Vec<_>>() {
                let g = GridIndex::new(c.i + bx.first.i, c.j + bx.first.j, c.k + bx.first.k);
                prop_assert!(grid.is_occupied(g));
            }
            prop_assert_eq!(
                part.occupied_count(),
                grid.occupied_cells().filter(|&c| bx.contains(c)).count()
            );
            // Writing the cut part back into a cleared copy restores exactly the box.
            let mut other = grid.empty_like();
            other.copy_box_from(&part, GridIndex::new(0, 0, 0), bx).unwrap();
            for f in 0..grid.cell_count() {
                let c = grid.cell_of_flat(f);
                prop_assert_eq!(other.is_occupied(c), bx.contains(c) && grid.is_occupied(c));
            }
        }

        #[test]
        fn changed_box_is_the_tightest_box_of_differences(grid in arb_grid(),
                                                           pick in any::<[u32; 6]>(),
                                                           flips in proptest::collection::vec(any::<u32>(), 0..6)) {
            let bx = arb_box(grid.dims(), pick);
            let mut patch = grid.crop(bx).unwrap();
            for f in flips {
                let f = f as usize % patch.cell_count();
                let was = patch.is_occupied_flat(f);
                patch.set_flat(f, !was);
            }
            let got = grid.changed_box(bx.first, &patch).unwrap();
            let mut want: Option<CellBox> = None;
            for f in 0..patch.cell_count() {
                let c = patch.cell_of_flat(f);
                let g = GridIndex::new(c.i + bx.first.i, c.j + bx.first.j, c.k + bx.first.k);
                if patch.is_occupied(c) != grid.is_occupied(g) {
                    let one = CellBox::new(g, [1, 1, 1]);
                    want = Some(want.map_or(one, |w| w.union(&one)));
                }
            }
            prop_assert_eq!(got, want);
        }
    }

    #[test]
    fn boxes_past_the_grid_are_refused() {
        let grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).unwrap();
        let err = grid
            .crop(CellBox::new(GridIndex::new(2, 0, 0), [3, 1, 1]))
            .unwrap_err();
        assert!(
            matches!(err, GridError::CellOutsideGrid { cell, .. } if cell == GridIndex::new(5, 1, 1))
        );
        let patch = VoxelGrid::new([2, 2, 5], 1.0, Point3::origin()).unwrap();
        assert!(grid.changed_box(GridIndex::new(0, 0, 0), &patch).is_err());
    }

    #[test]
    fn grown_boxes_are_clipped_to_the_grid() {
        let bx = CellBox::new(GridIndex::new(1, 5, 0), [2, 2, 2]).grown(2, [10, 8, 3]);
        assert_eq!(bx, CellBox::new(GridIndex::new(0, 3, 0), [5, 5, 3]));
    }
}
