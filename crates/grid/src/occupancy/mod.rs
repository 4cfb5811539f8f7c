//! A probabilistic occupancy map built from range scans, with OctoMap's semantics.
//!
//! [`OccupancyMap`] keeps one log-odds value per observed cell, updated as OctoMap's
//! `OccupancyOcTreeBase::insertPointCloud` does (Hornung et al., "OctoMap: an efficient
//! probabilistic 3D mapping framework based on octrees", 2013, Eqs. 2–3), with the same
//! defaults ([`SensorModel`]), so tuning carries over and the OctoMap library is the oracle
//! (`docs/design.md`, decision 17):
//!
//! - a scan casts a ray from the sensor origin to every point ([`crate::VoxelRay`]); the cells
//!   before the point's cell are marked free, the point's cell occupied;
//! - each cell is updated at most once per scan, and a cell marked both free and occupied counts
//!   as occupied once;
//! - a point farther than [`SensorModel::max_range_m`] clears its ray up to that range and marks
//!   nothing occupied; a point at the origin marks its cell occupied and clears nothing;
//! - a cell's log-odds `L` moves by `logit(prob_hit)` or `logit(prob_miss)` and is clamped to
//!   `[logit(clamp_min), logit(clamp_max)]`, in `f32` as OctoMap stores it; a cell is occupied
//!   when `L > logit(threshold)`, free otherwise, and unknown until a ray reaches it.
//!
//! Cells are OctoMap's: the map's min corner is widened outward to a whole number of cells from
//! 0, so cell `(i, j, k)` is OctoMap key `floor(origin / res) + (i, j, k) + 32768` per axis and
//! both cover `[n·res, (n+1)·res)`. Unlike OctoMap's unbounded tree, the map has bounds: rays
//! are clipped to them, and points outside mark nothing occupied.
//!
//! Storage is sparse: blocks of 16³ cells are allocated when a ray first reaches them, under a
//! dense table of one `u32` per block, so a 2 km × 2 km × 200 m map at 0.5 m (6.4 G cells) costs
//! 6 MB before it sees anything and grows with what it sees ([`OccupancyMap::memory_bytes`]).
//!
//! **Decay** ([`SensorModel::decay_per_s`], off by default) lets moving obstacles fade: an
//! occupied cell's log-odds falls by `decay_per_s` per second since its last update. Once it
//! reaches the occupancy threshold the cell is forgotten (unknown again, never free, since no ray
//! saw it free); an update starts from 0 as for a new cell. Free cells do not decay. Rays through
//! a decaying cell clear it as in OctoMap, faster the further it has decayed.
//!
//! ```
//! use dastar_grid::occupancy::{CellState, OccupancyMap, SensorModel};
//! use dastar_grid::UnknownSpace;
//! use nalgebra::Point3;
//!
//! let mut map = OccupancyMap::new(
//!     Point3::new(0.0, 0.0, 0.0),
//!     Point3::new(20.0, 10.0, 5.0),
//!     0.5,
//!     SensorModel::default(),
//! )?;
//! // A sensor at (1, 5, 2) sees a wall 8 m ahead.
//! let wall: Vec<Point3<f64>> = (0..5).map(|k| Point3::new(9.25, 5.25, 1.25 + 0.5 * k as f64)).collect();
//! map.insert_scan(Point3::new(1.0, 5.0, 2.0), &wall)?;
//! assert_eq!(map.state_at(Point3::new(9.25, 5.25, 2.25)), CellState::Occupied);
//! assert_eq!(map.state_at(Point3::new(5.0, 5.1, 2.0)), CellState::Free);
//! assert_eq!(map.state_at(Point3::new(15.0, 2.0, 2.0)), CellState::Unknown);
//! // A planning grid where unknown space is blocked.
//! let grid = map.to_voxel_grid(UnknownSpace::Occupied)?;
//! assert!(grid.occupied_count() > grid.cell_count() / 2);
//! # Ok::<(), dastar_grid::GridError>(())
//! ```

mod marks;
mod model;
#[cfg(feature = "octomap")]
mod octomap;
mod store;

pub use model::{CellState, SensorModel};

use nalgebra::Point3;
use rayon::prelude::*;

use crate::voxel::check_finite;
use crate::{GridError, GridIndex, Result, UnknownSpace, VoxelGrid, VoxelRay};
use marks::BoxMarks;
use model::LogOdds;
use store::{BLOCK_CELLS, Store};

/// The most cells of a scan's box whose free marks are kept as one dense bit set (16 MiB);
/// larger scans mark the blocks directly.
const MAX_BOX_CELLS: u64 = 1 << 27;

/// A scan's box of cells is marked densely when it holds at most this many cells per cell its
/// rays may cross: clearing and draining the box costs a word per 64 cells, a mark about a word.
const BOX_CELLS_PER_RAY_CELL: u64 = 16;

/// The most parts a scan's rays are walked in at once (each part has its own bit set).
const MAX_RAY_PARTS: usize = 4;

/// The fewest rays in a part: smaller scans are walked on one thread.
const MIN_RAYS_PER_PART: usize = 2048;

/// The most blocks of 16³ cells a map's table may address (a 256 MiB table): about
/// 2.7 · 10¹¹ cells.
pub const MAX_BLOCKS: u64 = 1 << 26;

/// A three-state occupancy map updated by range scans; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct OccupancyMap {
    dims: [u32; 3],
    resolution_m: f64,
    origin: Point3<f64>,
    model: SensorModel,
    logs: LogOdds,
    store: Store,
    /// The free marks of the scan being inserted, one bit set per part of its rays, when its
    /// box is small enough.
    marks: Vec<BoxMarks>,
    /// Time of the latest scan, seconds.
    now_s: f64,
}

impl OccupancyMap {
    /// An all-unknown map covering at least `[min, max)` with cells of `resolution_m`, its
    /// corners moved outward onto OctoMap's lattice (whole numbers of cells from 0).
    ///
    /// # Errors
    /// [`GridError::NonFinitePoint`], [`GridError::InvalidResolution`], [`GridError::InvalidBox`]
    /// when `min` is not below `max` on every axis, [`GridError::InvalidSensorModel`] from
    /// [`SensorModel::validate`], and [`GridError::TooManyCells`] past [`MAX_BLOCKS`] blocks or
    /// 2³² cells per axis (checked before allocating).
    pub fn new(
        min: Point3<f64>,
        max: Point3<f64>,
        resolution_m: f64,
        model: SensorModel,
    ) -> Result<Self> {
        check_finite("map min corner", &min)?;
        check_finite("map max corner", &max)?;
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(GridError::InvalidResolution {
                value: resolution_m,
            });
        }
        if (0..3).any(|a| min[a] >= max[a]) {
            return Err(GridError::InvalidBox {
                what: "occupancy map bounds".into(),
                min: min.coords.into(),
                max: max.coords.into(),
            });
        }
        let first = min.map(|v| (v / resolution_m).floor());
        // Finite metres can overflow in cell units (1e10 m at 1e-300 m cells).
        check_finite("map min corner in cell units", &first)?;
        check_finite(
            "map max corner in cell units",
            &max.map(|v| (v / resolution_m).ceil()),
        )?;
        let cells = [0, 1, 2].map(|a| ((max[a] / resolution_m).ceil() - first[a]).max(1.0));
        let origin = first * resolution_m;
        Self::with_cells(cells, resolution_m, origin, model)
    }

    /// A map of `cells` (as floats, checked here) from `origin`, already on the lattice.
    fn with_cells(
        cells: [f64; 3],
        resolution_m: f64,
        origin: Point3<f64>,
        model: SensorModel,
    ) -> Result<Self> {
        model.validate()?;
        let limit = f64::from(u32::MAX);
        let dims64 = cells.map(|c| if c <= limit { c as u64 } else { u64::MAX });
        let blocks: u128 = dims64.iter().map(|&d| u128::from(d.div_ceil(16))).product();
        if dims64.iter().any(|&d| d > u64::from(u32::MAX)) || blocks > u128::from(MAX_BLOCKS) {
            return Err(GridError::TooManyCells {
                nx: dims64[0],
                ny: dims64[1],
                nz: dims64[2],
                cells: dims64.iter().map(|&d| u128::from(d)).product(),
                max: MAX_BLOCKS * BLOCK_CELLS as u64,
            });
        }
        let dims = dims64.map(|d| d as u32);
        Ok(Self {
            dims,
            resolution_m,
            origin,
            logs: LogOdds::of(&model),
            model,
            store: Store::new(dims, model.decay_per_s > 0.0),
            marks: Vec::new(),
            now_s: 0.0,
        })
    }

    /// Cells along x, y and z.
    pub fn dims(&self) -> [u32; 3] {
        self.dims
    }

    /// Edge length of one cell, metres.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// World position of the map's min corner, metres (a whole number of cells from 0).
    pub fn origin(&self) -> Point3<f64> {
        self.origin
    }

    /// World position of the map's max corner, metres.
    pub fn max_corner(&self) -> Point3<f64> {
        self.origin + nalgebra::Vector3::from(self.dims.map(f64::from)) * self.resolution_m
    }

    /// The sensor model the map updates with.
    pub fn model(&self) -> &SensorModel {
        &self.model
    }

    /// Time of the latest scan, seconds (0 before any).
    pub fn time_s(&self) -> f64 {
        self.now_s
    }

    /// Cells observed at least once and not forgotten by decay.
    pub fn observed_cells(&self) -> u64 {
        self.store
            .known_count(&self.logs, self.model.decay_per_s, self.now_s)
    }

    /// Bytes the map holds: its block table and the blocks allocated so far.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.store.memory_bytes()
            + self.marks.iter().map(BoxMarks::memory_bytes).sum::<usize>()
    }

    /// [`OccupancyMap::insert_scan_at`] at the time of the latest scan (no decay elapses).
    ///
    /// # Errors
    /// As [`OccupancyMap::insert_scan_at`].
    pub fn insert_scan(&mut self, origin: Point3<f64>, points: &[Point3<f64>]) -> Result<()> {
        self.insert_scan_at(self.now_s, origin, points)
    }

    /// Inserts one scan taken at `time_s` from sensor position `origin` (world metres): the rays
    /// to `points` clear the cells before each point's cell and mark that cell occupied, each
    /// cell updated once (see the [module docs](self)).
    ///
    /// # Errors
    /// [`GridError::NonFinitePoint`] for the origin (or an origin or point so far from the map
    /// that its cell coordinates overflow), [`GridError::NonFiniteSample`] naming the first bad
    /// point, and [`GridError::InvalidSensorModel`] for a time that is not finite or is
    /// earlier than the latest scan's; nothing is updated then.
    pub fn insert_scan_at(
        &mut self,
        time_s: f64,
        origin: Point3<f64>,
        points: &[Point3<f64>],
    ) -> Result<()> {
        check_finite("sensor origin", &origin)?;
        if !(time_s.is_finite() && time_s >= self.now_s) {
            return Err(GridError::InvalidSensorModel {
                name: "time_s",
                value: time_s,
                reason: "scan times must be finite and never earlier than the latest scan's",
            });
        }
        crate::error::check_finite_samples(points)?;
        // Finite metres can still overflow in cell units; refuse before any update.
        let start = self.to_cell_units(origin);
        check_finite(
            "sensor origin in the map's cell units",
            &Point3::from(start),
        )?;
        if let Some(p) = points
            .iter()
            .find(|&&p| !self.to_cell_units(p).iter().all(|v| v.is_finite()))
        {
            check_finite(
                "scan point in the map's cell units",
                &Point3::from(self.to_cell_units(*p)),
            )?;
        }
        self.now_s = time_s;
        if self.begin_box_marks(origin, start, points) {
            self.mark_rays_in_box(origin, start, points);
        } else {
            for &p in points {
                self.mark_ray(origin, start, p);
            }
        }
        self.store
            .apply_marks(&self.logs, self.model.decay_per_s, self.now_s);
        Ok(())
    }

    /// Sizes the dense free marks to the box of cells the rays may cross (from the sensor's cell
    /// to each ray's clipped end, clamped to the map), when that box is small against the cells
    /// the rays may cross; returns whether the marks go there.
    fn begin_box_marks(
        &mut self,
        origin: Point3<f64>,
        start: [f64; 3],
        points: &[Point3<f64>],
    ) -> bool {
        let max = self.dims.map(|d| i64::from(d) - 1);
        let clamp = |v: f64, a: usize| floor_cell(v).clamp(0, max[a]);
        let mut lo = [0, 1, 2].map(|a| clamp(start[a], a));
        let mut hi = lo;
        let mut ray_cells = 0.0;
        for &p in points {
            let (end, _) = self.ray_end(origin, p);
            for a in 0..3 {
                let c = clamp(end[a], a);
                lo[a] = lo[a].min(c);
                hi[a] = hi[a].max(c);
                ray_cells += (end[a] - start[a]).abs();
            }
            ray_cells += 1.0;
        }
        let lo = lo.map(|c| c as u32);
        let hi = hi.map(|c| c as u32 + 1);
        let cells = BoxMarks::cells_of(lo, hi);
        let dense =
            cells <= MAX_BOX_CELLS && cells as f64 <= BOX_CELLS_PER_RAY_CELL as f64 * ray_cells;
        if dense {
            let parts = rayon::current_num_threads()
                .min(MAX_RAY_PARTS)
                .min(points.len().div_ceil(MIN_RAYS_PER_PART))
                .max(1);
            self.marks.resize_with(parts, BoxMarks::default);
            for m in &mut self.marks {
                m.begin(lo, hi);
            }
        }
        dense
    }

    /// Marks the rays to `points` with the free marks in the box ([`Self::begin_box_marks`]):
    /// the end cells in the blocks, then the rays walked in parts on the thread pool, each part
    /// into its own bit set, merged and moved into the blocks' marks.
    fn mark_rays_in_box(&mut self, origin: Point3<f64>, start: [f64; 3], points: &[Point3<f64>]) {
        for &p in points {
            let (end, in_range) = self.ray_end(origin, p);
            if in_range && let Some(cell) = self.cell_of_units(end) {
                self.store.mark(cell, true);
            }
        }
        let mut marks = std::mem::take(&mut self.marks);
        let part = points.len().div_ceil(marks.len()).max(1);
        let this = &*self;
        marks
            .par_iter_mut()
            .zip(points.par_chunks(part))
            .for_each(|(m, points)| {
                for &p in points {
                    let (end, _) = this.ray_end(origin, p);
                    let end_cell = this.cell_of_units(end);
                    if let Some(ray) = VoxelRay::in_cell_units(this.dims, start, end) {
                        ray.walk_cells(|cell| {
                            if Some(cell) != end_cell {
                                m.mark_or_stray(cell);
                            }
                        });
                    }
                }
            });
        let (first, rest) = marks.split_first_mut().expect("at least one part");
        for other in rest {
            first.absorb(other);
        }
        for &cell in &first.stray {
            self.store.mark(cell, false);
        }
        let store = &mut self.store;
        first.drain_rows(|row, bits| store.mark_free_row(row, bits));
        self.marks = marks;
    }

    /// The map's cell holding a point given in cell units, `None` outside.
    #[inline]
    fn cell_of_units(&self, u: [f64; 3]) -> Option<GridIndex> {
        let c = u.map(floor_cell);
        (0..3)
            .all(|a| c[a] >= 0 && c[a] < i64::from(self.dims[a]))
            .then(|| GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
    }

    /// The end of the ray to `p` in cell units, clipped to the range, and whether `p` is in
    /// range (its cell is marked occupied).
    fn ray_end(&self, origin: Point3<f64>, p: Point3<f64>) -> ([f64; 3], bool) {
        let offset = p - origin;
        let (end, in_range) = match self.model.max_range_m {
            Some(range) if offset.norm() > range => {
                (origin + offset * (range / offset.norm()), false)
            }
            _ => (p, true),
        };
        (self.to_cell_units(end), in_range)
    }

    /// Marks the cells of one ray in the blocks: free before the end cell, the end cell occupied
    /// when in range.
    fn mark_ray(&mut self, origin: Point3<f64>, start: [f64; 3], p: Point3<f64>) {
        let (end, in_range) = self.ray_end(origin, p);
        let end_cell = self.cell_of_units(end);
        if in_range && let Some(cell) = end_cell {
            self.store.mark(cell, true);
        }
        if let Some(ray) = VoxelRay::in_cell_units(self.dims, start, end) {
            let store = &mut self.store;
            ray.walk_cells(|cell| {
                if Some(cell) != end_cell {
                    store.mark(cell, false);
                }
            });
        }
    }

    #[inline]
    fn to_cell_units(&self, p: Point3<f64>) -> [f64; 3] {
        [0, 1, 2].map(|a| (p[a] - self.origin[a]) / self.resolution_m)
    }

    /// The cell holding world point `p`, or `None` outside the map or for a non-finite point.
    pub fn cell_of(&self, p: Point3<f64>) -> Option<GridIndex> {
        let u = self.to_cell_units(p);
        if !u.iter().all(|v| v.is_finite()) {
            return None;
        }
        let c = u.map(floor_cell);
        (0..3)
            .all(|a| c[a] >= 0 && c[a] < i64::from(self.dims[a]))
            .then(|| GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
    }

    /// The log-odds of `cell` now (decay applied), or `None` when it is unknown or outside.
    pub fn log_odds(&self, cell: GridIndex) -> Option<f32> {
        if !(0..3).all(|a| cell.to_array()[a] < self.dims[a]) {
            return None;
        }
        self.store
            .log_odds(cell, &self.logs, self.model.decay_per_s, self.now_s)
    }

    /// The state of `cell` now: unknown (also outside the map), free or occupied.
    pub fn state(&self, cell: GridIndex) -> CellState {
        self.logs.state(self.log_odds(cell))
    }

    /// The state of the cell holding world point `p` (unknown outside the map).
    pub fn state_at(&self, p: Point3<f64>) -> CellState {
        self.cell_of(p)
            .map_or(CellState::Unknown, |c| self.state(c))
    }

    /// The log-odds of the cell holding world point `p`, `None` when unknown or outside.
    pub fn log_odds_at(&self, p: Point3<f64>) -> Option<f32> {
        self.cell_of(p).and_then(|c| self.log_odds(c))
    }

    /// The whole map as a planning grid, unknown cells free or occupied as `unknown` says.
    ///
    /// # Errors
    /// [`GridError::TooManyCells`] when the map has more cells than a [`VoxelGrid`] holds
    /// (checked before allocating); use [`OccupancyMap::to_voxel_grid_in`] for a part.
    pub fn to_voxel_grid(&self, unknown: UnknownSpace) -> Result<VoxelGrid> {
        self.to_voxel_grid_in(GridIndex::new(0, 0, 0), self.dims, unknown)
    }

    /// The `dims` cells from `first` (a box of the map's cells) as a planning grid, unknown
    /// cells free or occupied as `unknown` says.
    ///
    /// # Errors
    /// [`GridError::CellOutsideGrid`] when the box reaches past the map, and the errors of
    /// [`VoxelGrid::new`] (too many cells, checked before allocating).
    pub fn to_voxel_grid_in(
        &self,
        first: GridIndex,
        dims: [u32; 3],
        unknown: UnknownSpace,
    ) -> Result<VoxelGrid> {
        let f = first.to_array();
        if (0..3).any(|a| u64::from(f[a]) + u64::from(dims[a]) > u64::from(self.dims[a])) {
            return Err(GridError::CellOutsideGrid {
                cell: GridIndex::from([0, 1, 2].map(|a| f[a].saturating_add(dims[a]))),
                nx: self.dims[0],
                ny: self.dims[1],
                nz: self.dims[2],
            });
        }
        let origin = self.origin + nalgebra::Vector3::from(f.map(f64::from)) * self.resolution_m;
        let mut grid = VoxelGrid::new(dims, self.resolution_m, origin)?;
        let unknown_occupied = unknown == UnknownSpace::Occupied;
        let decay = self.model.decay_per_s;
        if !unknown_occupied && decay <= 0.0 {
            // Only occupied cells are set: whole rows of a block at once.
            self.store
                .for_each_occupied_row(first, dims, self.logs.threshold, |row, mask| {
                    let local = [0, 1, 2].map(|a| row.to_array()[a] - f[a]);
                    grid.or_bits_at(grid.flat_index_unchecked(GridIndex::from(local)), mask);
                });
            return Ok(grid);
        }
        if unknown_occupied {
            let cells = grid.cell_count();
            grid.fill_flat_range(0, cells, true);
        }
        self.store.for_each_known(first, dims, |cell, l| {
            let l = self.logs.decayed(l.0, l.1, decay, self.now_s);
            let state = self.logs.state(l);
            if state != CellState::Unknown || unknown_occupied {
                let local = [0, 1, 2].map(|a| cell.to_array()[a] - f[a]);
                let flat = grid.flat_index_unchecked(GridIndex::from(local));
                grid.set_flat(flat, state != CellState::Free);
            }
        });
        Ok(grid)
    }

    /// Calls `visit` on every observed cell (not forgotten by decay) with its state, block by
    /// block in allocation order.
    pub fn for_each_observed(&self, mut visit: impl FnMut(GridIndex, CellState)) {
        let decay = self.model.decay_per_s;
        self.store
            .for_each_known(GridIndex::new(0, 0, 0), self.dims, |cell, (l, stamp)| {
                let l = self.logs.decayed(l, stamp, decay, self.now_s);
                if l.is_some() {
                    visit(cell, self.logs.state(l));
                }
            });
    }

    /// World position of the centre of `cell`, metres.
    pub fn cell_center(&self, cell: GridIndex) -> Point3<f64> {
        self.origin
            + nalgebra::Vector3::from(cell.to_array().map(|c| f64::from(c) + 0.5))
                * self.resolution_m
    }

    /// The box of observed cells, `(first, dims)`, or `None` before any observation.
    pub fn observed_box(&self) -> Option<(GridIndex, [u32; 3])> {
        let mut lo = [u32::MAX; 3];
        let mut hi = [0u32; 3];
        let decay = self.model.decay_per_s;
        self.store
            .for_each_known(GridIndex::new(0, 0, 0), self.dims, |cell, l| {
                if self.logs.decayed(l.0, l.1, decay, self.now_s).is_some() {
                    let c = cell.to_array();
                    for a in 0..3 {
                        lo[a] = lo[a].min(c[a]);
                        hi[a] = hi[a].max(c[a] + 1);
                    }
                }
            });
        (lo[0] != u32::MAX).then(|| (GridIndex::from(lo), [0, 1, 2].map(|a| hi[a] - lo[a])))
    }
}

/// `v.floor()` as an integer (saturating) without a call to the C library's `floor`.
#[inline]
fn floor_cell(v: f64) -> i64 {
    let i = v as i64;
    i.saturating_sub(i64::from(i as f64 > v))
}

#[cfg(test)]
mod tests;
