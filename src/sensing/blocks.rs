//! A voxel grid with an index of its occupied blocks, so sensor rays cross empty space in
//! block-sized steps.

use nalgebra::{Point3, Vector3};

use crate::grid::{VoxelGrid, VoxelRay};
use crate::quadsim::RayWorld;

/// Edge of an index block, cells.
const BLOCK: u32 = 8;

/// Overlap of the fine sub-segments past their blocks, as a fraction of the ray: 1e-9 of a 100 m
/// ray is 0.1 µm, far above the rounding of the block crossings and far below a cell.
const OVERLAP: f64 = 1e-9;

/// A [`VoxelGrid`] with a bit per block of 8 × 8 × 8 cells that says whether the block may hold
/// an occupied cell (a superset: never clear where a cell is occupied).
///
/// A ray walks the block lattice with [`VoxelRay`] and traverses the cells only through marked
/// blocks, with [`VoxelGrid::cast_ray`] on the stretch of the ray inside each run of them, so
/// it finds the same first occupied cell as a ray cast through every cell. The ray is clipped to
/// the grid as there. Building the index reads every occupancy word once.
#[derive(Clone, Debug)]
pub struct IndexedGrid<'a> {
    grid: &'a VoxelGrid,
    /// Blocks per axis.
    block_dims: [u32; 3],
    /// One bit per block, flat index `bi + bx·(bj + by·bk)`.
    marked: Vec<u64>,
}

impl<'a> IndexedGrid<'a> {
    /// The index of `grid`.
    pub fn new(grid: &'a VoxelGrid) -> Self {
        let dims = grid.dims();
        let block_dims = dims.map(|n| n.div_ceil(BLOCK));
        let blocks = block_dims.iter().map(|&n| n as usize).product::<usize>();
        let mut index = Self {
            grid,
            block_dims,
            marked: vec![0; blocks.div_ceil(64)],
        };
        let nx = dims[0] as usize;
        let cells = nx * dims[1] as usize * dims[2] as usize;
        for (w, &word) in grid.words().iter().enumerate() {
            if word == 0 {
                continue;
            }
            // The word's cells, one row at a time: mark the blocks from its first to its last
            // occupied cell in that row.
            let mut flat = w * 64;
            let end = (flat + 64).min(cells);
            while flat < end {
                let row_end = ((flat / nx) + 1) * nx;
                let stop = row_end.min(end);
                let (lo, hi) = (flat - w * 64, stop - w * 64);
                let mask = if hi - lo == 64 {
                    u64::MAX
                } else {
                    ((1u64 << (hi - lo)) - 1) << lo
                };
                let bits = word & mask;
                if bits != 0 {
                    let first = w * 64 + bits.trailing_zeros() as usize;
                    let last = w * 64 + 63 - bits.leading_zeros() as usize;
                    let row = first / nx;
                    let (j, k) = (row % dims[1] as usize, row / dims[1] as usize);
                    for bi in (first % nx) / BLOCK as usize..=(last % nx) / BLOCK as usize {
                        index.mark(bi, j / BLOCK as usize, k / BLOCK as usize);
                    }
                }
                flat = stop;
            }
        }
        index
    }

    /// The grid.
    pub fn grid(&self) -> &'a VoxelGrid {
        self.grid
    }

    fn flat_block(&self, bi: usize, bj: usize, bk: usize) -> usize {
        let [bx, by, _] = self.block_dims.map(|n| n as usize);
        bi + bx * (bj + by * bk)
    }

    fn mark(&mut self, bi: usize, bj: usize, bk: usize) {
        let b = self.flat_block(bi, bj, bk);
        self.marked[b >> 6] |= 1 << (b & 63);
    }

    fn is_marked(&self, bi: u32, bj: u32, bk: u32) -> bool {
        let b = self.flat_block(bi as usize, bj as usize, bk as usize);
        self.marked[b >> 6] >> (b & 63) & 1 == 1
    }

    /// The first occupied cell on the part `[t0, t1]` (fractions) of the segment `from → to`,
    /// as a distance from `from`.
    fn cast_part(&self, from: &Point3<f64>, to: &Point3<f64>, t0: f64, t1: f64) -> Option<f64> {
        let (t0, t1) = ((t0 - OVERLAP).max(0.0), (t1 + OVERLAP).min(1.0));
        let a = from + (to - from) * t0;
        let b = from + (to - from) * t1;
        let hit = self.grid.cast_ray(a, b).ok().flatten()?;
        Some((hit.point - from).norm())
    }

    /// The distance along the ray from `origin` in the unit direction `direction` to the first
    /// occupied cell within `max_range_m`; as [`first_cell_hit`](super::first_cell_hit).
    pub fn first_hit(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_range_m: f64,
    ) -> Option<f64> {
        let end = origin + direction * max_range_m;
        let grid = self.grid;
        let size = grid.resolution_m() * f64::from(BLOCK);
        let mut blocks = VoxelRay::new(self.block_dims, size, grid.origin(), *origin, end).ok()?;
        // The entry fraction of the current run of marked blocks.
        let mut run: Option<f64> = None;
        while let Some(block) = blocks.next() {
            let t = blocks.entry_fraction();
            match (self.is_marked(block.i, block.j, block.k), run) {
                (true, None) => run = Some(t),
                (false, Some(t0)) => {
                    if let Some(d) = self.cast_part(origin, &end, t0, t) {
                        return Some(d.min(max_range_m));
                    }
                    run = None;
                }
                _ => {}
            }
        }
        let t0 = run?;
        self.cast_part(origin, &end, t0, 1.0)
            .map(|d| d.min(max_range_m))
    }
}

impl RayWorld for IndexedGrid<'_> {
    fn first_hit(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_range_m: f64,
        _t_s: f64,
    ) -> Option<f64> {
        IndexedGrid::first_hit(self, origin, direction, max_range_m)
    }
}
