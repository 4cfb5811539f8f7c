//! Exact segment–grid traversal: every cell a segment touches (the supercover), and whether
//! all of them are free.

use std::ops::ControlFlow;

use dastar_grid::{GridIndex, VoxelGrid};
use nalgebra::Point3;

/// Slack, in cells, by which every cell box is grown in the supercover traversal.
///
/// A segment that passes exactly through a cell face, edge or corner touches every cell sharing
/// it; after the world → cell conversion such a tie is off by a few ulps, and this slack keeps it
/// a tie. `5e-10` cells leaves a visited cell at most `√3 · 5e-10 < 1e-9` cells from the segment,
/// and is far above the rounding of cell coordinates up to ~10⁵ cells (~10⁻¹¹).
pub const SUPERCOVER_TOLERANCE_CELLS: f64 = 5e-10;

/// Whether the straight segment `a → b` (world points, metres) touches no occupied cell.
///
/// The cells tested are exactly those of [`supercover_cells`]: every cell whose closed box the
/// segment meets, including cells it only touches at a face, edge or corner. A segment leaving
/// the map, or touching its boundary, counts as blocked (outside cells are not free space), as
/// does a non-finite point. Stops at the first occupied cell; allocates nothing.
///
/// ```
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use dastar_planner::segment_is_free;
/// use nalgebra::Point3;
///
/// let mut grid = VoxelGrid::new([3, 3, 1], 1.0, Point3::origin())?;
/// grid.set(GridIndex::new(1, 0, 0), true)?;
/// // The diagonal from (0.5, 0.5) to (1.5, 1.5) passes exactly through the corner of cell
/// // (1, 0, 0): it touches it, so it is blocked.
/// assert!(!segment_is_free(&grid, Point3::new(0.5, 0.5, 0.5), Point3::new(1.5, 1.5, 0.5)));
/// assert!(segment_is_free(&grid, Point3::new(0.5, 0.5, 0.5), Point3::new(0.5, 2.5, 0.5)));
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
pub fn segment_is_free(grid: &VoxelGrid, a: Point3<f64>, b: Point3<f64>) -> bool {
    let Some((ra, rb)) = to_cell_coordinates(grid, a, b) else {
        return false;
    };
    if !strictly_inside(grid, &ra, &rb) {
        return false;
    }
    let [nx, ny, _] = grid.dims().map(|n| n as usize);
    traverse(ra, rb, |[i, j, k]| {
        let flat = i as usize + nx * (j as usize + ny * k as usize);
        if grid.is_occupied_flat(flat) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .is_continue()
}

/// The cells of `grid` that the straight segment `a → b` (world points, metres) touches: its 3D
/// supercover.
///
/// A cell is touched when the segment meets its closed box `[i, i+1] × [j, j+1] × [k, k+1]`
/// (times the resolution), so a segment through a cell face, edge or corner visits every cell
/// sharing it. Boxes are grown by [`SUPERCOVER_TOLERANCE_CELLS`] so that such exact ties survive
/// rounding: every cell the segment meets is visited, and every visited cell is within
/// `√3 · SUPERCOVER_TOLERANCE_CELLS` cells of the segment. The traversal is a 3D
/// Amanatides–Woo walk that, instead of stepping one axis at a time, tracks on each axis the
/// (at most two) cells whose slab the segment is in, and emits each new combination once.
///
/// Clears `out`, then writes the touched cells inside the map, each once, in the order the
/// segment reaches them from `a`. Returns `true` when the segment stays strictly inside the map,
/// `false` when it leaves it or touches its boundary (cells outside are then touched but not
/// listed) or a point is not finite (nothing is written). O(cells touched), no allocation beyond
/// `out`'s growth.
///
/// ```
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use dastar_planner::supercover_cells;
/// use nalgebra::Point3;
///
/// let grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin())?;
/// let mut cells = Vec::new();
/// // Through the corner (1, 1, 1) shared by eight cells.
/// let inside = supercover_cells(
///     &grid,
///     Point3::new(0.5, 0.5, 0.5),
///     Point3::new(1.5, 1.5, 1.5),
///     &mut cells,
/// );
/// assert!(inside);
/// assert_eq!(cells.len(), 8);
/// assert_eq!(cells[0], GridIndex::new(0, 0, 0));
/// assert_eq!(cells[7], GridIndex::new(1, 1, 1));
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
pub fn supercover_cells(
    grid: &VoxelGrid,
    a: Point3<f64>,
    b: Point3<f64>,
    out: &mut Vec<GridIndex>,
) -> bool {
    out.clear();
    let Some((ra, rb)) = to_cell_coordinates(grid, a, b) else {
        return false;
    };
    let dims = grid.dims();
    let inside = strictly_inside(grid, &ra, &rb);
    let (ca, cb) = if inside {
        (ra, rb)
    } else {
        match clip_to_map(dims, ra, rb) {
            Some(clipped) => clipped,
            None => return false,
        }
    };
    let _ = traverse(ca, cb, |[i, j, k]| {
        let in_map = [i, j, k]
            .iter()
            .zip(dims)
            .all(|(&c, n)| c >= 0 && c < i64::from(n));
        if in_map {
            out.push(GridIndex::new(i as u32, j as u32, k as u32));
        }
        ControlFlow::<()>::Continue(())
    });
    inside
}

/// `a` and `b` in cell units (`(p − origin) / resolution`), or `None` when not finite.
fn to_cell_coordinates(
    grid: &VoxelGrid,
    a: Point3<f64>,
    b: Point3<f64>,
) -> Option<([f64; 3], [f64; 3])> {
    let (origin, res) = (grid.origin(), grid.resolution_m());
    let ra: [f64; 3] = ((a - origin) / res).into();
    let rb: [f64; 3] = ((b - origin) / res).into();
    ra.iter()
        .chain(&rb)
        .all(|c| c.is_finite())
        .then_some((ra, rb))
}

/// Whether the segment (cell units) touches no cell outside the map: both ends, and so the
/// whole segment, lie in the map shrunk by the tolerance.
fn strictly_inside(grid: &VoxelGrid, ra: &[f64; 3], rb: &[f64; 3]) -> bool {
    let tol = SUPERCOVER_TOLERANCE_CELLS;
    grid.dims().iter().enumerate().all(|(axis, &n)| {
        let hi = f64::from(n) - tol;
        [ra[axis], rb[axis]].iter().all(|&c| c > tol && c < hi)
    })
}

/// The part of the segment (cell units) inside the closed map box `[0, n]` per axis
/// (Liang–Barsky clipping), or `None` when it misses the map.
fn clip_to_map(dims: [u32; 3], ra: [f64; 3], rb: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for axis in 0..3 {
        let (a, d, n) = (ra[axis], rb[axis] - ra[axis], f64::from(dims[axis]));
        if d == 0.0 {
            if a < 0.0 || a > n {
                return None;
            }
            continue;
        }
        let (mut lo, mut hi) = (-a / d, (n - a) / d);
        if lo > hi {
            std::mem::swap(&mut lo, &mut hi);
        }
        t0 = t0.max(lo);
        t1 = t1.min(hi);
        if t0 > t1 {
            return None;
        }
    }
    let at = |t: f64| std::array::from_fn(|axis| ra[axis] + t * (rb[axis] - ra[axis]));
    Some((at(t0), at(t1)))
}

/// The cells one axis of a segment passes, in order, each active over a closed time window.
///
/// Cell `c` covers `[c, c+1]` grown by the tolerance; along a segment `x(t) = a + t·d`,
/// `t ∈ [0, 1]`, it is active while `x(t)` is in that range. Consecutive cells' windows overlap
/// (by `2·tol/|d|`), so at any time one or two cells of an axis are active.
#[derive(Clone, Copy, Debug)]
struct AxisWalk {
    /// First cell of the sequence.
    first: i64,
    /// +1, −1, or 0 for an axis the segment does not move along.
    step: i64,
    /// Cells in the sequence.
    count: i64,
    /// Start coordinate and direction (cell units).
    a: f64,
    d: f64,
    /// Active window of sequence positions.
    lo: i64,
    hi: i64,
}

impl AxisWalk {
    fn new(a: f64, b: f64) -> Self {
        let tol = SUPERCOVER_TOLERANCE_CELLS;
        let d = b - a;
        let (first, last, step) = if d > 0.0 {
            ((a - 1.0 - tol).ceil(), (b + tol).floor(), 1)
        } else if d < 0.0 {
            ((a + tol).floor(), (b - 1.0 - tol).ceil(), -1)
        } else {
            ((a - 1.0 - tol).ceil(), (a + tol).floor(), 0)
        };
        let (first, last) = (first as i64, last as i64);
        let count = if step == 0 {
            last - first + 1
        } else {
            (last - first) * step + 1
        };
        let mut walk = Self {
            first,
            step,
            count: count.max(1),
            a,
            d,
            lo: 0,
            hi: 0,
        };
        if step == 0 {
            walk.hi = walk.count - 1;
        } else {
            while walk.hi + 1 < walk.count && walk.start_time(walk.hi + 1) <= 0.0 {
                walk.hi += 1;
            }
        }
        walk
    }

    fn cell(&self, pos: i64) -> i64 {
        self.first + if self.step == 0 { pos } else { self.step * pos }
    }

    /// When the cell at `pos` becomes active.
    fn start_time(&self, pos: i64) -> f64 {
        let c = self.cell(pos) as f64;
        let entry = if self.step > 0 {
            c - SUPERCOVER_TOLERANCE_CELLS
        } else {
            c + 1.0 + SUPERCOVER_TOLERANCE_CELLS
        };
        (entry - self.a) / self.d
    }

    /// When the cell at `pos` stops being active.
    fn end_time(&self, pos: i64) -> f64 {
        let c = self.cell(pos) as f64;
        let exit = if self.step > 0 {
            c + 1.0 + SUPERCOVER_TOLERANCE_CELLS
        } else {
            c - SUPERCOVER_TOLERANCE_CELLS
        };
        (exit - self.a) / self.d
    }

    /// The next cell's start time, if the sequence has one.
    fn next_start(&self) -> Option<f64> {
        (self.step != 0 && self.hi + 1 < self.count).then(|| self.start_time(self.hi + 1))
    }

    /// Drops the active cells whose window ended before `t`, keeping at least one.
    fn retire_before(&mut self, t: f64) {
        if self.step == 0 {
            return;
        }
        while self.lo < self.hi && self.end_time(self.lo) < t {
            self.lo += 1;
        }
    }

    fn active(&self) -> impl Iterator<Item = i64> + '_ {
        (self.lo..=self.hi).map(|pos| self.cell(pos))
    }
}

/// Calls `visit` once for every cell (cell units, possibly outside the map) whose tolerance-grown
/// closed box meets the segment `ra → rb`, in order of first contact; stops when `visit` breaks.
///
/// A cell `(x, y, z)` is met iff the three axes' active windows of its coordinates intersect.
/// Such an intersection starts at the latest of the three window starts, so emitting, at each
/// window start, the new cell times the other two axes' active cells lists every met cell exactly
/// once (at `t = 0`, the product of the initial windows).
fn traverse<B>(
    ra: [f64; 3],
    rb: [f64; 3],
    mut visit: impl FnMut([i64; 3]) -> ControlFlow<B>,
) -> ControlFlow<B> {
    let mut axes: [AxisWalk; 3] = std::array::from_fn(|axis| AxisWalk::new(ra[axis], rb[axis]));
    for x in axes[0].active() {
        for y in axes[1].active() {
            for z in axes[2].active() {
                visit([x, y, z])?;
            }
        }
    }
    loop {
        let mut next: Option<(usize, f64)> = None;
        for (axis, walk) in axes.iter().enumerate() {
            if let Some(t) = walk.next_start()
                && next.is_none_or(|(_, best)| t < best)
            {
                next = Some((axis, t));
            }
        }
        let Some((axis, t)) = next else {
            return ControlFlow::Continue(());
        };
        for walk in &mut axes {
            walk.retire_before(t);
        }
        axes[axis].hi += 1;
        let new_cell = axes[axis].cell(axes[axis].hi);
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for cu in axes[u].active() {
            for cv in axes[v].active() {
                let mut cell = [0; 3];
                cell[axis] = new_cell;
                cell[u] = cu;
                cell[v] = cv;
                visit(cell)?;
            }
        }
    }
}
