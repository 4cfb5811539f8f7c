//! A voxel grid indexed for sensor rays: its columns' occupied spans, which a level sensor's
//! fans of rays walk in the plane, and its occupied blocks, which any other ray crosses empty
//! space between in block-sized steps.

use std::borrow::Cow;
use std::sync::OnceLock;

use nalgebra::{Point3, Vector3};

use super::columns::Columns;
use super::fan::cast_fan;
use crate::grid::{VoxelGrid, VoxelRay};
use crate::quadsim::RayWorld;
use crate::{Error, Result};

/// Edge of an index block, cells.
const BLOCK: u32 = 8;

/// Overlap of the fine sub-segments past their blocks, as a fraction of the ray: 1e-9 of a 100 m
/// ray is 0.1 µm, far above the rounding of the block crossings and far below a cell.
const OVERLAP: f64 = 1e-9;

/// A [`VoxelGrid`] indexed for casting rays: each column's lowest and highest occupied cell, and
/// a bit per block of 8 × 8 × 8 cells that says whether the block may hold an occupied cell (a
/// superset: never clear where a cell is occupied).
///
/// A vertical fan of rays (a level lidar's beams at one azimuth, a level camera's column of
/// pixels: [`first_hits`](Self::first_hits)) walks the columns once in the plane, and each ray
/// reads only the cells of the columns whose occupied span it passes through. Any other ray
/// walks the block lattice with [`VoxelRay`] and traverses the cells only through marked blocks,
/// with [`VoxelGrid::cast_ray`] on the stretch of the ray inside each run of them. Either way it
/// finds the same first occupied cell as a ray cast through every cell, clipped to the grid as
/// there.
///
/// Building the index ([`ScanIndex`]) reads every occupancy word twice for the columns; the
/// blocks are marked (one more read) the first time a ray needs them. A caller that scans one
/// grid many times builds the index once and lends it ([`with_index`](Self::with_index)).
#[derive(Clone, Debug)]
pub struct IndexedGrid<'a> {
    grid: &'a VoxelGrid,
    index: Cow<'a, ScanIndex>,
}

/// What [`IndexedGrid`] knows of a grid beside its cells: each column's occupied span and the
/// occupied blocks (marked on first use), kept apart from the grid so that it can be built once
/// and lent to every scan of the same grid.
#[derive(Clone, Debug)]
pub struct ScanIndex {
    /// The indexed grid's cells per axis.
    dims: [u32; 3],
    /// Blocks per axis.
    block_dims: [u32; 3],
    /// One bit per block, flat index `bi + bx·(bj + by·bk)`, once a ray has needed them.
    marked: OnceLock<Vec<u64>>,
    /// Each column's occupied span; `None` for a grid too tall to keep them.
    columns: Option<Columns>,
}

impl ScanIndex {
    /// The index of `grid`.
    pub fn new(grid: &VoxelGrid) -> Self {
        Self {
            dims: grid.dims(),
            block_dims: grid.dims().map(|n| n.div_ceil(BLOCK)),
            marked: OnceLock::new(),
            columns: Columns::new(grid),
        }
    }
}

impl<'a> IndexedGrid<'a> {
    /// `grid` with an index of its own.
    pub fn new(grid: &'a VoxelGrid) -> Self {
        Self {
            grid,
            index: Cow::Owned(ScanIndex::new(grid)),
        }
    }

    /// `grid` with `index`, which must be [`ScanIndex::new`] of this same grid (or of a clone
    /// of it: clones share their cells).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when `index` was built for a grid of other dimensions.
    pub fn with_index(grid: &'a VoxelGrid, index: &'a ScanIndex) -> Result<Self> {
        if index.dims != grid.dims() {
            return Err(Error::InvalidConfig {
                field: "index",
                reason: format!(
                    "was built for a grid of {:?} cells, not for this grid's {:?}",
                    index.dims,
                    grid.dims()
                ),
            });
        }
        Ok(Self {
            grid,
            index: Cow::Borrowed(index),
        })
    }

    /// The grid.
    pub fn grid(&self) -> &'a VoxelGrid {
        self.grid
    }

    /// The block bits, marked on first use.
    fn marked(&self) -> &[u64] {
        self.index
            .marked
            .get_or_init(|| mark_blocks(self.grid, self.index.block_dims))
    }

    fn is_marked(&self, marked: &[u64], bi: u32, bj: u32, bk: u32) -> bool {
        let b = flat_block(self.index.block_dims, bi as usize, bj as usize, bk as usize);
        marked[b >> 6] >> (b & 63) & 1 == 1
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
        let mut blocks =
            VoxelRay::new(self.index.block_dims, size, grid.origin(), *origin, end).ok()?;
        let marked = self.marked();
        // The entry fraction of the current run of marked blocks.
        let mut run: Option<f64> = None;
        while let Some(block) = blocks.next() {
            let t = blocks.entry_fraction();
            match (self.is_marked(marked, block.i, block.j, block.k), run) {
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

    /// [`first_hit`](Self::first_hit) for each of `directions` from `origin`, into `hits`
    /// (`hits.len() == directions.len()`). Rays that share their horizontal direction are walked
    /// as one fan through the grid's columns; others are cast one by one.
    pub fn first_hits(
        &self,
        origin: &Point3<f64>,
        directions: &[Vector3<f64>],
        max_range_m: f64,
        hits: &mut [Option<f64>],
    ) {
        assert_eq!(directions.len(), hits.len(), "one hit per direction");
        let alone = |d: &Vector3<f64>| self.first_hit(origin, d, max_range_m);
        let fanned = self.index.columns.as_ref().is_some_and(|columns| {
            cast_fan(
                self.grid,
                columns,
                origin,
                directions,
                max_range_m,
                hits,
                alone,
            )
        });
        if !fanned {
            for (d, hit) in directions.iter().zip(hits) {
                *hit = alone(d);
            }
        }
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

    fn first_hits(
        &self,
        origin: &Point3<f64>,
        directions: &[Vector3<f64>],
        max_range_m: f64,
        _t_s: f64,
        hits: &mut [Option<f64>],
    ) {
        IndexedGrid::first_hits(self, origin, directions, max_range_m, hits);
    }
}

/// The flat index of block `(bi, bj, bk)` among `block_dims`.
fn flat_block(block_dims: [u32; 3], bi: usize, bj: usize, bk: usize) -> usize {
    let [bx, by, _] = block_dims.map(|n| n as usize);
    bi + bx * (bj + by * bk)
}

/// One bit per block of `grid` (`block_dims` of them) that holds an occupied cell. Reads every
/// occupancy word once.
fn mark_blocks(grid: &VoxelGrid, block_dims: [u32; 3]) -> Vec<u64> {
    let dims = grid.dims();
    let blocks = block_dims.iter().map(|&n| n as usize).product::<usize>();
    let mut marked = vec![0u64; blocks.div_ceil(64)];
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
                    let b = flat_block(block_dims, bi, j / BLOCK as usize, k / BLOCK as usize);
                    marked[b >> 6] |= 1 << (b & 63);
                }
            }
            flat = stop;
        }
    }
    marked
}
