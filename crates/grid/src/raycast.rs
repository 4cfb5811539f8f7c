//! Exact voxel traversal of a segment (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for
//! Ray Tracing", 1987), shared by the sensors and the occupancy-map update.
//!
//! [`VoxelRay`] lists, in order, every cell of a lattice that a segment passes through, each
//! once. Cells are half-open, `[i, i+1) × [j, j+1) × [k, k+1)` in cell units, as everywhere in
//! this crate, so every point of the segment lies in exactly one cell and the traversal is the
//! sequence of those cells. That settles exact touches:
//!
//! - a segment that runs along a face, edge or corner lies in the cells on its `+` side, where the
//!   half-open boxes put the boundary;
//! - a segment that crosses an edge or a corner exactly steps diagonally: the two or three axes
//!   change in one step, and no side cell is listed, because the segment has no point in it.
//!   OctoMap's `computeRayKeys` steps one axis at a time there (z before y before x on ties), so
//!   it lists one side cell more; the occupancy map therefore never frees a cell the segment did
//!   not enter;
//! - a segment crossing a boundary in the `+` direction is in the new cell at the crossing; one
//!   crossing in the `−` direction is still in the old cell there and in the new one just after.
//!   When both happen at once, the cell between (stepped on the `+` axes only) holds that single
//!   point and is listed.
//!
//! Crossing times are computed afresh from the start point as `(boundary − start) / direction`,
//! never accumulated, so equal times are equal floats and ties are exact whenever the
//! coordinates in cell units are exact (dyadic inputs, such as the property tests use).
//!
//! Segments that start outside the lattice, or leave it, are clipped to it: the traversal lists
//! the cells of the part inside. A segment that misses it lists nothing.
//!
//! [`VoxelGrid::cast_ray`] finds the first occupied cell along a segment, and skips the cells of
//! an all-free 64-cell occupancy word in one step when the segment runs along x through it.
//!
//! ```
//! use dastar_grid::{GridIndex, VoxelGrid, VoxelRay};
//! use nalgebra::Point3;
//!
//! let mut grid = VoxelGrid::new([10, 4, 4], 1.0, Point3::origin())?;
//! let cells: Vec<GridIndex> =
//!     VoxelRay::through(&grid, Point3::new(-3.0, 0.2, 0.5), Point3::new(2.5, 1.5, 0.5))?.collect();
//! assert_eq!(cells.first(), Some(&GridIndex::new(0, 0, 0)));
//! assert_eq!(cells.last(), Some(&GridIndex::new(2, 1, 0)));
//!
//! grid.set(GridIndex::new(7, 2, 1), true)?;
//! let hit = grid.cast_ray(Point3::new(0.5, 2.5, 1.5), Point3::new(9.5, 2.5, 1.5))?;
//! assert_eq!(hit.map(|h| h.cell), Some(GridIndex::new(7, 2, 1)));
//! # Ok::<(), dastar_grid::GridError>(())
//! ```

use std::ops::ControlFlow;

use nalgebra::Point3;

use crate::voxel::check_finite;
use crate::{GridError, GridIndex, Result, VoxelGrid};

/// Cell units beyond ±2^52 are past any lattice (at most 2^32 cells per axis) and past `f64`'s
/// integers; clamping to it keeps the index arithmetic in range.
const FAR: i64 = 1 << 52;

/// `v.floor() as i64` (saturating, 0 for NaN) without a call to the C library's `floor`.
#[inline]
fn floor_cell(v: f64) -> i64 {
    let i = v as i64;
    i.saturating_sub(i64::from(i as f64 > v))
}

/// The cells a segment passes through, each once, in order from its start (Amanatides & Woo's
/// exact traversal). Cells are half-open, so every point of the segment lies in exactly one
/// cell, and a segment that crosses an edge or a corner exactly steps diagonally; a segment is
/// clipped to the lattice, and one that misses it lists nothing.
///
/// An iterator of [`GridIndex`]; it allocates nothing.
#[derive(Clone, Debug)]
pub struct VoxelRay {
    /// Start point, cell units from the lattice's min corner.
    start: [f64; 3],
    /// End minus start, cell units.
    dir: [f64; 3],
    /// −1, 0 or 1 per axis.
    step: [i64; 3],
    /// The current cell (may be outside the lattice while entering it).
    cell: [i64; 3],
    /// Time of the next boundary crossing per axis, `f64::INFINITY` for none.
    t_next: [f64; 3],
    /// Time of the crossing after that per axis: computed one step ahead, so the division is
    /// not on the path from one step's choice of axis to the next.
    t_after: [f64; 3],
    /// Time at which the current cell was entered.
    t_cell: f64,
    /// Time at which the segment enters the lattice.
    t_enter: f64,
    dims: [i64; 3],
    phase: Phase,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// The current cell has not been listed yet.
    Pending,
    /// The current cell has been listed.
    Listed,
    /// Nothing more to list.
    Done,
}

impl VoxelRay {
    /// The traversal of the segment `from → to` (world metres) over a lattice of `dims` cells of
    /// `resolution_m`, min corner `origin`.
    ///
    /// # Errors
    /// [`GridError::NonFinitePoint`] for a NaN or infinite point or origin,
    /// [`GridError::InvalidResolution`] for a bad resolution, and [`GridError::ZeroLengthRay`]
    /// when `from` and `to` coincide (in cell units).
    pub fn new(
        dims: [u32; 3],
        resolution_m: f64,
        origin: Point3<f64>,
        from: Point3<f64>,
        to: Point3<f64>,
    ) -> Result<Self> {
        check_finite("ray start", &from)?;
        check_finite("ray end", &to)?;
        check_finite("lattice origin", &origin)?;
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(GridError::InvalidResolution {
                value: resolution_m,
            });
        }
        let start = [0, 1, 2].map(|a| (from[a] - origin[a]) / resolution_m);
        let end = [0, 1, 2].map(|a| (to[a] - origin[a]) / resolution_m);
        // Finite metres can still overflow in cell units (1e308 m at 0.1 m cells).
        check_finite(
            "ray start in the lattice's cell units",
            &Point3::from(start),
        )?;
        check_finite("ray end in the lattice's cell units", &Point3::from(end))?;
        Self::in_cell_units(dims, start, end).ok_or(GridError::ZeroLengthRay {
            x: from.x,
            y: from.y,
            z: from.z,
        })
    }

    /// [`VoxelRay::new`] over the cells of `grid`.
    ///
    /// # Errors
    /// As [`VoxelRay::new`].
    pub fn through(grid: &VoxelGrid, from: Point3<f64>, to: Point3<f64>) -> Result<Self> {
        Self::new(grid.dims(), grid.resolution_m(), grid.origin(), from, to)
    }

    /// The traversal from `start` to `end` given in cell units (finite), or `None` when they
    /// coincide.
    pub(crate) fn in_cell_units(dims: [u32; 3], start: [f64; 3], end: [f64; 3]) -> Option<Self> {
        let dir = [0, 1, 2].map(|a| end[a] - start[a]);
        if dir.iter().all(|&d| d == 0.0) {
            return None;
        }
        let dims = dims.map(i64::from);
        let step = dir.map(|d| i64::from(d > 0.0) - i64::from(d < 0.0));
        let mut ray = Self {
            start,
            dir,
            step,
            cell: [0; 3],
            t_next: [f64::INFINITY; 3],
            t_after: [f64::INFINITY; 3],
            t_cell: 0.0,
            t_enter: 0.0,
            dims,
            phase: Phase::Done,
        };
        // Clip: the latest time at which an axis enters [0, n).
        let mut t_enter = 0.0f64;
        for a in 0..3 {
            let (s, n) = (start[a], dims[a] as f64);
            let entry = if s >= 0.0 && s < n {
                0.0
            } else if step[a] > 0 && s < 0.0 {
                ray.crossing(a, 0)
            } else if step[a] < 0 && s >= n {
                ray.crossing(a, dims[a])
            } else {
                return Some(ray);
            };
            t_enter = t_enter.max(entry);
        }
        if t_enter > 1.0 {
            return Some(ray);
        }
        for a in 0..3 {
            ray.cell[a] = ray.cell_at(a, t_enter);
            ray.set_crossings(a);
        }
        ray.t_cell = t_enter;
        ray.t_enter = t_enter;
        ray.phase = Phase::Pending;
        Some(ray)
    }

    /// Time at which the segment meets the plane `coordinate[axis] = boundary`.
    #[inline]
    fn crossing(&self, axis: usize, boundary: i64) -> f64 {
        (boundary as f64 - self.start[axis]) / self.dir[axis]
    }

    /// Time of the `n`-th crossing (1 or 2) on `axis` from the current cell.
    #[inline]
    fn nth_crossing(&self, axis: usize, n: i64) -> f64 {
        match self.step[axis] {
            1 => self.crossing(axis, self.cell[axis] + n),
            -1 => self.crossing(axis, self.cell[axis] + 1 - n),
            _ => f64::INFINITY,
        }
    }

    /// Sets the next two crossing times on `axis` from the current cell.
    #[inline]
    fn set_crossings(&mut self, axis: usize) {
        self.t_next[axis] = self.nth_crossing(axis, 1);
        self.t_after[axis] = self.nth_crossing(axis, 2);
    }

    /// The cell along `axis` at time `t ≥ 0`, by the crossing times themselves so it agrees
    /// with the stepping: a `+` crossing at `t` has happened, a `−` crossing at `t` has not.
    fn cell_at(&self, axis: usize, t: f64) -> i64 {
        let (s, d) = (self.start[axis], self.dir[axis]);
        let first = floor_cell(s).clamp(-FAR, FAR);
        // At time 0 the segment is in its start's own cell.
        if d == 0.0 || t <= 0.0 {
            return first;
        }
        let guess = floor_cell(s + t * d).clamp(-FAR, FAR);
        let mut c = if d > 0.0 {
            guess.max(first)
        } else {
            guess.min(first)
        };
        // The guess is off by at most a cell or two from rounding; the loop settles it.
        for _ in 0..8 {
            if d > 0.0 {
                if c > first && self.crossing(axis, c) > t {
                    c -= 1;
                } else if self.crossing(axis, c + 1) <= t {
                    c += 1;
                } else {
                    break;
                }
            } else if c < first && self.crossing(axis, c + 1) >= t {
                c += 1;
            } else if self.crossing(axis, c) < t {
                c -= 1;
            } else {
                break;
            }
        }
        c
    }

    #[inline]
    fn inside(&self) -> bool {
        // One unsigned compare per axis: a negative cell wraps past every dimension.
        (0..3).all(|a| (self.cell[a] as u64) < self.dims[a] as u64)
    }

    /// The current cell (inside the lattice once listed).
    #[inline]
    pub(crate) fn index(&self) -> GridIndex {
        GridIndex::new(
            self.cell[0] as u32,
            self.cell[1] as u32,
            self.cell[2] as u32,
        )
    }

    /// Time at which the segment entered the cell last listed, as a fraction of its length.
    pub fn entry_fraction(&self) -> f64 {
        self.t_cell
    }

    /// Moves to the next cell of the segment (listed or not); false when the segment is over.
    #[expect(
        clippy::float_cmp,
        reason = "crossing times are computed afresh, so simultaneous crossings are equal floats"
    )]
    #[expect(
        clippy::inline_always,
        reason = "the traversal step is the inner loop of every ray; left out of line it costs a call per cell"
    )]
    #[inline(always)]
    fn advance(&mut self) -> bool {
        let [tx, ty, tz] = self.t_next;
        // The common case first: one axis crosses strictly before the others.
        let single = if tx < ty && tx < tz {
            Some(0)
        } else if ty < tx && ty < tz {
            Some(1)
        } else if tz < tx && tz < ty {
            Some(2)
        } else {
            None
        };
        if let Some(a) = single {
            let t = self.t_next[a];
            let s = self.step[a];
            // A `−` crossing at the very end is not made (see below).
            if t > 1.0 || (t == 1.0 && s < 0) {
                return false;
            }
            self.cell[a] += s;
            self.t_next[a] = self.t_after[a];
            self.t_after[a] = self.nth_crossing(a, 2);
            self.t_cell = t;
            return true;
        }
        self.advance_tied()
    }

    /// [`VoxelRay::advance`] when two or three axes cross at the same time.
    #[expect(
        clippy::float_cmp,
        reason = "crossing times are computed afresh, so simultaneous crossings are equal floats"
    )]
    #[cold]
    fn advance_tied(&mut self) -> bool {
        let t = self.t_next[0].min(self.t_next[1]).min(self.t_next[2]);
        // Written to end the traversal on a NaN crossing time too.
        if t > 1.0 || t.is_nan() {
            return false;
        }
        // `+` crossings at `t` first (the point at `t` is already in the new cell), then `−`
        // ones, which the point at `t` has not made yet, so none at the very end.
        let positive = (0..3).any(|a| self.t_next[a] == t && self.step[a] > 0);
        if !positive && t >= 1.0 {
            return false;
        }
        let sign = if positive { 1 } else { -1 };
        for a in 0..3 {
            if self.t_next[a] == t && self.step[a] == sign {
                self.cell[a] += sign;
                self.set_crossings(a);
            }
        }
        self.t_cell = t;
        true
    }

    /// Jumps along x to cell `target` (same row) when every crossing up to it comes strictly
    /// before the next y and z crossings and within the segment, so the cells passed over are
    /// exactly the row's cells between. Returns whether it jumped.
    pub(crate) fn skip_x_to(&mut self, target: i64) -> bool {
        let sx = self.step[0];
        if sx == 0 || (target - self.cell[0]) * sx <= 0 {
            return false;
        }
        let entry = self.crossing(0, if sx > 0 { target } else { target + 1 });
        let others = self.t_next[1].min(self.t_next[2]);
        let within = if sx > 0 { entry <= 1.0 } else { entry < 1.0 };
        if !(entry < others && within) {
            return false;
        }
        self.cell[0] = target;
        self.set_crossings(0);
        self.t_cell = entry;
        true
    }
}

impl VoxelRay {
    /// Visits the cells still to be listed, in order, until `visit` breaks (returning its
    /// value) or the segment is over (`None`): the iterator's cells in one tight loop. `visit`
    /// reads the cell with [`VoxelRay::index`] and may jump ahead with [`VoxelRay::skip_x_to`].
    #[inline]
    pub(crate) fn walk<B>(
        &mut self,
        mut visit: impl FnMut(&mut Self) -> ControlFlow<B>,
    ) -> Option<B> {
        self.next()?;
        loop {
            if let ControlFlow::Break(b) = visit(self) {
                return Some(b);
            }
            if !self.advance() || !self.inside() {
                self.phase = Phase::Done;
                return None;
            }
        }
    }
}

impl VoxelRay {
    /// Visits every cell still to be listed, in order, as the iterator lists them: the
    /// traversal state kept in locals, each single-axis step written for its own axis (so the
    /// crossing times stay in registers) and the bounds checked on that axis only. For visitors
    /// that neither stop early nor skip; the occupancy update's inner loop.
    #[expect(
        clippy::float_cmp,
        reason = "crossing times are computed afresh, so simultaneous crossings are equal floats"
    )]
    #[inline]
    pub(crate) fn walk_cells(mut self, mut visit: impl FnMut(GridIndex)) {
        if self.next().is_none() {
            return;
        }
        let (start, dir, step, dims) = (self.start, self.dir, self.step, self.dims);
        // Boundary of the crossing after next, relative to the current cell, per axis.
        let ahead = step.map(|s| if s > 0 { 2 } else { -1 });
        let mut cell = self.cell;
        let mut t_next = self.t_next;
        let mut t_after = self.t_after;
        // One step on `axis` when it crosses strictly first; false when the segment ends or
        // leaves the lattice there.
        macro_rules! single {
            ($a:literal) => {{
                let t = t_next[$a];
                let s = step[$a];
                // A `−` crossing at the very end is not made (see `advance`).
                if t > 1.0 || (t == 1.0 && s < 0) {
                    return;
                }
                cell[$a] += s;
                if (cell[$a] as u64) >= dims[$a] as u64 {
                    return;
                }
                t_next[$a] = t_after[$a];
                t_after[$a] = ((cell[$a] + ahead[$a]) as f64 - start[$a]) / dir[$a];
            }};
        }
        loop {
            visit(GridIndex::new(
                cell[0] as u32,
                cell[1] as u32,
                cell[2] as u32,
            ));
            let [tx, ty, tz] = t_next;
            if tx < ty && tx < tz {
                single!(0);
            } else if ty < tx && ty < tz {
                single!(1);
            } else if tz < tx && tz < ty {
                single!(2);
            } else {
                (self.cell, self.t_next, self.t_after) = (cell, t_next, t_after);
                if !self.advance_tied() || !self.inside() {
                    return;
                }
                (cell, t_next, t_after) = (self.cell, self.t_next, self.t_after);
            }
        }
    }
}

impl Iterator for VoxelRay {
    type Item = GridIndex;

    #[inline]
    fn next(&mut self) -> Option<GridIndex> {
        loop {
            match self.phase {
                Phase::Done => return None,
                Phase::Pending => {
                    if self.inside() {
                        self.phase = Phase::Listed;
                        return Some(self.index());
                    }
                    // Still entering: only the crossings at the entry time may bring it in.
                    let t = self.t_next[0].min(self.t_next[1]).min(self.t_next[2]);
                    if t > self.t_enter || t.is_nan() || !self.advance() {
                        self.phase = Phase::Done;
                    }
                }
                Phase::Listed => {
                    if !self.advance() || !self.inside() {
                        self.phase = Phase::Done;
                        return None;
                    }
                    return Some(self.index());
                }
            }
        }
    }
}

/// The first occupied cell a segment meets; see [`VoxelGrid::cast_ray`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// The occupied cell.
    pub cell: GridIndex,
    /// Where the segment enters it, world metres.
    pub point: Point3<f64>,
    /// Distance from the segment's start to `point`, metres.
    pub distance_m: f64,
}

impl VoxelGrid {
    /// The first occupied cell along the segment `from → to`, or `None` when every cell it
    /// passes through inside the grid is free. The segment is clipped to the grid; runs along x
    /// through an all-free 64-cell occupancy word are skipped in one step.
    ///
    /// # Errors
    /// As [`VoxelRay::new`].
    pub fn cast_ray(&self, from: Point3<f64>, to: Point3<f64>) -> Result<Option<RayHit>> {
        let mut ray = VoxelRay::through(self, from, to)?;
        let words = self.words();
        let nx = i64::from(self.nx());
        let hit = ray.walk(|ray| {
            let cell = ray.index();
            let flat = self.flat_index_unchecked(cell);
            let word = words[flat >> 6];
            if word >> (flat & 63) & 1 == 1 {
                return ControlFlow::Break(cell);
            }
            if word == 0 {
                // The word's cells in this row are all free: jump to its last one the segment
                // would reach along x.
                let bit = (flat & 63) as i64;
                let i = i64::from(cell.i);
                let target = if ray.step[0] > 0 {
                    (i + 63 - bit).min(nx - 1)
                } else {
                    (i - bit).max(0)
                };
                ray.skip_x_to(target);
            }
            ControlFlow::Continue(())
        });
        Ok(hit.map(|cell| {
            let point = from + (to - from) * ray.entry_fraction();
            RayHit {
                cell,
                point,
                distance_m: (point - from).norm(),
            }
        }))
    }
}

#[cfg(test)]
mod tests;
