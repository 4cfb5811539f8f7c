//! Local obstacle density `d_obs` (§2.1 of the paper): the share of a cell's 26 neighbours that
//! are occupied.
//!
//! The density is meant to be computed on the *inflated* grid, the one the planner searches
//! (docs/design.md, decision 3): on the raw grid every free cell at least one safety radius from
//! the obstacles would see density 0.

use crate::{GridIndex, Result, VoxelGrid};

/// The 26 offsets of a cell's 3×3×3 neighbourhood, the cell itself excluded.
const NEIGHBOUR_OFFSETS: [[i64; 3]; 26] = {
    let mut out = [[0; 3]; 26];
    let mut n = 0;
    let mut f = 0;
    while f < 27 {
        if f != 13 {
            out[n] = [f % 3 - 1, (f / 3) % 3 - 1, f / 9 - 1];
            n += 1;
        }
        f += 1;
    }
    out
};

/// How cells outside the map count in a neighbourhood.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OutsideCells {
    /// Out-of-map cells count as free (the default, docs/design.md, decision 3): the map edge is
    /// not an obstacle.
    #[default]
    Free,
    /// Out-of-map cells count as occupied: the map edge is a wall.
    Occupied,
}

impl OutsideCells {
    /// 1 for [`OutsideCells::Occupied`], 0 for [`OutsideCells::Free`].
    fn count(self) -> u8 {
        u8::from(self == Self::Occupied)
    }
}

/// The number of occupied neighbours (0..=26) of every cell, one `u8` per cell in flat order
/// (`i + nx·(j + ny·k)`), and the local obstacle density `d_obs = count / 26` they give.
///
/// An occupied cell's own density is still the count of its neighbours; the cell itself is never
/// counted. Compute it on the inflated grid, the one the planner searches (docs/design.md,
/// decision 3).
/// Made by [`VoxelGrid::density_map`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DensityMap {
    dims: [u32; 3],
    outside: OutsideCells,
    counts: Vec<u8>,
}

impl DensityMap {
    /// Cells along x, y and z (those of the grid it was computed from).
    pub fn dims(&self) -> [u32; 3] {
        self.dims
    }

    /// How out-of-map neighbours were counted.
    pub fn outside(&self) -> OutsideCells {
        self.outside
    }

    /// The occupied-neighbour counts (0..=26), one per cell in flat order.
    pub fn counts(&self) -> &[u8] {
        &self.counts
    }

    /// The occupied-neighbour count (0..=26) of `cell`, or `None` outside the grid.
    pub fn count(&self, cell: GridIndex) -> Option<u8> {
        let [nx, ny, nz] = self.dims;
        (cell.i < nx && cell.j < ny && cell.k < nz).then(|| {
            self.counts
                [cell.i as usize + nx as usize * (cell.j as usize + ny as usize * cell.k as usize)]
        })
    }

    /// The density `d_obs = count / 26` (0..=1) of `cell`, or `None` outside the grid.
    pub fn d_obs(&self, cell: GridIndex) -> Option<f64> {
        self.count(cell).map(|c| f64::from(c) / 26.0)
    }

    /// The density `d_obs` of every cell as `f32`, flat order.
    pub fn to_f32(&self) -> Vec<f32> {
        self.counts.iter().map(|&c| f32::from(c) / 26.0).collect()
    }

    /// Recounts the cells of `bx` from `grid` (the grid this map was computed from, since
    /// changed), leaving the others as they are. A changed cell alters the counts of its 26
    /// neighbours only, so recounting the box of changes grown by one cell makes the map equal,
    /// bit for bit, to [`VoxelGrid::density_map`] of the changed grid; the work is one count of
    /// that box grown by one more cell.
    ///
    /// # Errors
    /// [`crate::GridError::OccupancyLength`] when `grid` has other dimensions,
    /// [`crate::GridError::CellOutsideGrid`] when `bx` reaches past it.
    pub fn update_box(&mut self, grid: &VoxelGrid, bx: crate::CellBox) -> Result<()> {
        if grid.dims() != self.dims {
            return Err(crate::GridError::OccupancyLength {
                expected: self.counts.len(),
                actual: grid.cell_count(),
                nx: self.dims[0],
                ny: self.dims[1],
                nz: self.dims[2],
            });
        }
        if bx.is_empty() {
            return Ok(());
        }
        // Cells of `bx` see only neighbours inside the crop or outside the map, where the crop's
        // edge is the map's edge: their counts match the whole grid's.
        let source = bx.grown(1, self.dims);
        let local = grid.crop(source)?.density_map(self.outside);
        let (f, s) = (bx.first.to_array(), source.first.to_array());
        let [nx, ny, _] = self.dims.map(|n| n as usize);
        let [sx, sy, _] = source.dims.map(|n| n as usize);
        let off = [0, 1, 2].map(|a| (f[a] - s[a]) as usize);
        let width = bx.dims[0] as usize;
        for k in 0..bx.dims[2] as usize {
            for j in 0..bx.dims[1] as usize {
                let to = f[0] as usize + nx * (f[1] as usize + j + ny * (f[2] as usize + k));
                let from = off[0] + sx * (off[1] + j + sy * (off[2] + k));
                self.counts[to..to + width].copy_from_slice(&local.counts[from..from + width]);
            }
        }
        Ok(())
    }
}

impl VoxelGrid {
    /// The number of occupied cells among the 26 neighbours of `cell` (the cell itself not
    /// counted), with out-of-map neighbours counted as `outside` says.
    ///
    /// # Errors
    /// [`crate::GridError::CellOutsideGrid`] when `cell` is outside the grid.
    pub fn neighbour_occupied_count(&self, cell: GridIndex, outside: OutsideCells) -> Result<u8> {
        self.check_cell(cell)?;
        let dims = self.dims().map(i64::from);
        let mut count = 0;
        for [di, dj, dk] in NEIGHBOUR_OFFSETS {
            let (i, j, k) = (
                i64::from(cell.i) + di,
                i64::from(cell.j) + dj,
                i64::from(cell.k) + dk,
            );
            let inside =
                (0..dims[0]).contains(&i) && (0..dims[1]).contains(&j) && (0..dims[2]).contains(&k);
            count += if inside {
                u8::from(self.is_occupied_flat((i + dims[0] * (j + dims[1] * k)) as usize))
            } else {
                outside.count()
            };
        }
        Ok(count)
    }

    /// The local obstacle density of `cell`: its occupied-neighbour count over 26 (§2.1 of the
    /// paper), in `0..=1`.
    ///
    /// # Errors
    /// [`crate::GridError::CellOutsideGrid`] when `cell` is outside the grid.
    pub fn d_obs(&self, cell: GridIndex, outside: OutsideCells) -> Result<f64> {
        Ok(f64::from(self.neighbour_occupied_count(cell, outside)?) / 26.0)
    }

    /// The occupied-neighbour count and density of every cell, in O(cells): a separable 3×3×3 box
    /// sum (along x, then y, then z, in place in the one-byte-per-cell result) minus the centre.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_grid::{GridIndex, OutsideCells, VoxelGrid};
    /// use nalgebra::Point3;
    ///
    /// let mut grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin())?;
    /// grid.set(GridIndex::new(1, 1, 1), true)?;
    /// grid.set(GridIndex::new(2, 1, 1), true)?;
    /// let density = grid.density_map(OutsideCells::Free);
    /// assert_eq!(density.count(GridIndex::new(1, 2, 1)), Some(2));
    /// assert_eq!(density.count(GridIndex::new(1, 1, 1)), Some(1), "the cell itself is not counted");
    /// assert_relative_eq!(density.d_obs(GridIndex::new(3, 3, 3)).unwrap(), 0.0);
    /// // With the map edge as a wall, the corner (0, 0, 0) sees 19 out-of-map cells and (1, 1, 1).
    /// let walled = grid.density_map(OutsideCells::Occupied);
    /// assert_relative_eq!(walled.d_obs(GridIndex::new(0, 0, 0)).unwrap(), 20.0 / 26.0);
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    pub fn density_map(&self, outside: OutsideCells) -> DensityMap {
        let [nx, ny, nz] = self.dims().map(|n| n as usize);
        let pad = outside.count();
        let mut counts = vec![0u8; self.cell_count()];
        // Along x: each cell sums itself and its two x neighbours (≤ 3).
        for (row, out) in counts.chunks_exact_mut(nx).enumerate() {
            let base = row * nx;
            let mut left = pad;
            let mut here = u8::from(self.is_occupied_flat(base));
            for (i, v) in out.iter_mut().enumerate() {
                let right = if i + 1 < nx {
                    u8::from(self.is_occupied_flat(base + i + 1))
                } else {
                    pad
                };
                *v = left + here + right;
                left = here;
                here = right;
            }
        }
        // Along y within each z layer (≤ 9); an out-of-map row of x sums holds 3·pad.
        let mut scratch = BlockScratch::default();
        if ny > 1 || pad > 0 {
            for layer in counts.chunks_exact_mut(nx * ny) {
                sum3_blocks(layer, nx, 3 * pad, &mut scratch);
            }
        }
        // Along z (≤ 27); an out-of-map layer of xy sums holds 9·pad.
        if nz > 1 || pad > 0 {
            sum3_blocks(&mut counts, nx * ny, 9 * pad, &mut scratch);
        }
        for (flat, c) in counts.iter_mut().enumerate() {
            *c -= u8::from(self.is_occupied_flat(flat));
        }
        DensityMap {
            dims: self.dims(),
            outside,
            counts,
        }
    }
}

/// Reusable copies of the previous and current block for [`sum3_blocks`].
#[derive(Default)]
struct BlockScratch {
    previous: Vec<u8>,
    current: Vec<u8>,
}

/// Treats `buf` as consecutive blocks of `block` values and replaces each block by the sum of
/// itself and its two neighbouring blocks, a block of `pad` standing in past either end.
fn sum3_blocks(buf: &mut [u8], block: usize, pad: u8, scratch: &mut BlockScratch) {
    let blocks = buf.len() / block;
    debug_assert_eq!(
        blocks * block,
        buf.len(),
        "buffer is not a whole number of blocks"
    );
    scratch.previous.clear();
    scratch.previous.resize(block, pad);
    for b in 0..blocks {
        let (head, tail) = buf.split_at_mut((b + 1) * block);
        let here = &mut head[b * block..];
        scratch.current.clear();
        scratch.current.extend_from_slice(here);
        match tail.get(..block) {
            Some(next) => {
                for ((v, &p), &n) in here.iter_mut().zip(&scratch.previous).zip(next) {
                    *v += p + n;
                }
            }
            None => {
                for (v, &p) in here.iter_mut().zip(&scratch.previous) {
                    *v += p + pad;
                }
            }
        }
        std::mem::swap(&mut scratch.previous, &mut scratch.current);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridError;
    use approx::assert_relative_eq;
    use nalgebra::Point3;
    use proptest::prelude::*;

    fn empty(dims: [u32; 3]) -> VoxelGrid {
        VoxelGrid::new(dims, 0.5, Point3::new(1.0, 2.0, 3.0)).unwrap()
    }

    fn arb_grid() -> impl Strategy<Value = VoxelGrid> {
        (1u32..=9, 1u32..=8, 1u32..=7, 0.0f64..=1.0).prop_flat_map(|(nx, ny, nz, p)| {
            prop::collection::vec(prop::bool::weighted(p), (nx * ny * nz) as usize).prop_map(
                move |occ| {
                    VoxelGrid::from_occupancy([nx, ny, nz], 1.0, Point3::origin(), &occ).unwrap()
                },
            )
        })
    }

    #[test]
    fn offsets_are_the_26_distinct_neighbours() {
        let mut seen = NEIGHBOUR_OFFSETS.to_vec();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 26);
        assert!(
            seen.iter()
                .all(|o| o.iter().all(|c| (-1..=1).contains(c)) && *o != [0, 0, 0])
        );
    }

    #[test]
    fn outside_cells_default_to_free() {
        assert_eq!(OutsideCells::default(), OutsideCells::Free);
    }

    #[test]
    fn out_of_map_policy_on_corner_edge_and_face_cells_of_an_empty_grid() {
        let grid = empty([4, 5, 6]);
        for (cell, out_of_map) in [
            (GridIndex::new(0, 0, 0), 19),
            (GridIndex::new(3, 4, 5), 19),
            (GridIndex::new(0, 0, 2), 15),
            (GridIndex::new(2, 4, 5), 15),
            (GridIndex::new(0, 2, 3), 9),
            (GridIndex::new(2, 2, 5), 9),
            (GridIndex::new(1, 2, 3), 0),
        ] {
            assert_eq!(
                grid.neighbour_occupied_count(cell, OutsideCells::Free)
                    .unwrap(),
                0
            );
            assert_eq!(
                grid.neighbour_occupied_count(cell, OutsideCells::Occupied)
                    .unwrap(),
                out_of_map
            );
            assert_eq!(grid.density_map(OutsideCells::Free).count(cell), Some(0));
            assert_eq!(
                grid.density_map(OutsideCells::Occupied).count(cell),
                Some(out_of_map),
                "{cell}"
            );
        }
    }

    #[test]
    fn a_fully_surrounded_cell_has_density_one() {
        let mut grid = empty([5, 5, 5]);
        for [di, dj, dk] in NEIGHBOUR_OFFSETS {
            let c = |base: i64, d: i64| (base + d) as u32;
            grid.set(GridIndex::new(c(2, di), c(2, dj), c(2, dk)), true)
                .unwrap();
        }
        let centre = GridIndex::new(2, 2, 2);
        assert_relative_eq!(grid.d_obs(centre, OutsideCells::Free).unwrap(), 1.0);
        assert_relative_eq!(
            grid.density_map(OutsideCells::Free).d_obs(centre).unwrap(),
            1.0
        );
        // Occupying the centre itself changes nothing: it is not its own neighbour.
        grid.set(centre, true).unwrap();
        assert_eq!(grid.density_map(OutsideCells::Free).count(centre), Some(26));
        // A face neighbour of the block, outside it, sees the 9 cells of the block's face.
        assert_eq!(
            grid.neighbour_occupied_count(GridIndex::new(2, 2, 4), OutsideCells::Free)
                .unwrap(),
            9
        );
    }

    #[test]
    fn one_cell_grid() {
        for occupied in [false, true] {
            let grid =
                VoxelGrid::from_occupancy([1, 1, 1], 1.0, Point3::origin(), &[occupied]).unwrap();
            let cell = GridIndex::new(0, 0, 0);
            for (outside, expected) in [(OutsideCells::Free, 0), (OutsideCells::Occupied, 26)] {
                let map = grid.density_map(outside);
                assert_eq!(map.counts(), &[expected]);
                assert_eq!(map.outside(), outside);
                assert_eq!(map.dims(), [1, 1, 1]);
                assert_eq!(
                    grid.neighbour_occupied_count(cell, outside).unwrap(),
                    expected
                );
            }
        }
    }

    #[test]
    fn cells_outside_the_grid_are_refused() {
        let grid = empty([3, 3, 3]);
        let err = grid
            .neighbour_occupied_count(GridIndex::new(0, 3, 0), OutsideCells::Free)
            .unwrap_err();
        assert!(
            matches!(err, GridError::CellOutsideGrid { cell, .. } if cell == GridIndex::new(0, 3, 0)),
            "{err}"
        );
        assert!(matches!(
            grid.d_obs(GridIndex::new(7, 0, 0), OutsideCells::Occupied),
            Err(GridError::CellOutsideGrid { .. })
        ));
        let map = grid.density_map(OutsideCells::Free);
        assert_eq!(map.count(GridIndex::new(3, 0, 0)), None);
        assert_eq!(map.d_obs(GridIndex::new(0, 0, 3)), None);
    }

    #[test]
    fn to_f32_divides_by_26() {
        let mut grid = empty([3, 2, 1]);
        grid.set(GridIndex::new(0, 0, 0), true).unwrap();
        let map = grid.density_map(OutsideCells::Free);
        assert_eq!(map.counts(), &[0, 1, 0, 1, 1, 0]);
        let f = map.to_f32();
        assert_relative_eq!(f[1], 1.0 / 26.0);
        assert_relative_eq!(f[0], 0.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        #[test]
        fn map_matches_per_cell_counts(grid in arb_grid()) {
            for outside in [OutsideCells::Free, OutsideCells::Occupied] {
                let map = grid.density_map(outside);
                prop_assert_eq!(map.counts().len(), grid.cell_count());
                for flat in 0..grid.cell_count() {
                    let cell = grid.cell_of_flat(flat);
                    let expected = grid.neighbour_occupied_count(cell, outside).unwrap();
                    prop_assert_eq!(map.counts()[flat], expected, "cell {} {:?}", cell, outside);
                    prop_assert!(expected <= 26);
                    prop_assert_eq!(map.d_obs(cell), Some(f64::from(expected) / 26.0));
                }
            }
        }

        /// After flips of random cells, recounting each flip's cell grown by one gives the map
        /// computed anew.
        #[test]
        fn box_updates_equal_a_fresh_map(grid in arb_grid(),
                                         flips in prop::collection::vec(any::<u32>(), 1..8)) {
            for outside in [OutsideCells::Free, OutsideCells::Occupied] {
                let mut grid = grid.clone();
                let mut map = grid.density_map(outside);
                for &f in &flips {
                    let f = f as usize % grid.cell_count();
                    let was = grid.is_occupied_flat(f);
                    grid.set_flat(f, !was);
                    let one = crate::CellBox::new(grid.cell_of_flat(f), [1, 1, 1]);
                    map.update_box(&grid, one.grown(1, grid.dims())).unwrap();
                    prop_assert_eq!(&map, &grid.density_map(outside));
                }
            }
        }
    }
}
