//! Casting a vertical fan of rays through a grid's columns: rays from one origin that share their
//! horizontal direction (a level lidar's beams at one azimuth, a level camera's pixels in one
//! column) cross the same columns, so the fan walks the columns once, in the plane, and each
//! ray looks only at the cells of the columns whose occupied span it passes through.
//!
//! The walk is the two-dimensional form of the exact traversal
//! ([`VoxelRay`](crate::grid::VoxelRay)): crossing times computed afresh from the start, a
//! diagonal step where both axes cross at once. In a column, a ray's cells are the layers
//! between its height where it enters the column and where it leaves it; the first occupied one
//! is where the ray stops, at the time it enters that cell, which is the answer the traversal of
//! the ray alone gives.

use nalgebra::{Point3, Vector3};

use super::columns::Columns;
use crate::grid::VoxelGrid;

/// Rays whose horizontal part is shorter than this (unit directions) are cast alone: a fan of
/// them is close to vertical and crosses one column.
pub(super) const MIN_HORIZONTAL: f64 = 1e-6;

/// How far two rays' horizontal directions may differ (unit vectors, either component) and still
/// be walked as one fan. Directions rotated from one sensor-frame azimuth differ by rounding.
const SAME_HEADING: f64 = 1e-12;

/// Relative widening of a column's range of slopes, so that rounding never drops a ray that the
/// exact layer test below would find.
const SLOPE_MARGIN: f64 = 1e-9;

/// One ray of a fan, by its place in the caller's order.
#[derive(Clone, Copy, Debug)]
struct Ray {
    /// Index into the caller's `directions` and `hits`.
    index: usize,
    /// Rise per unit of horizontal distance.
    slope: f64,
    /// The direction's z component.
    dz: f64,
    /// Metres along the ray per cell of horizontal distance.
    metres_per_cell: f64,
    /// The horizontal distance, cells, at which the ray reaches its range limit.
    reach_cells: f64,
}

/// Casts the rays from `origin` along `directions` into `grid`, whose column spans are
/// `columns`, writing each ray's first hit (as [`VoxelGrid::cast_ray`] from `origin` to
/// `origin + direction · max_range_m`) to `hits`. Returns `false`, with `hits` untouched, when
/// the rays do not share a horizontal direction; the rays close to vertical are left to
/// `alone`, which casts one ray.
pub(super) fn cast_fan(
    grid: &VoxelGrid,
    columns: &Columns,
    origin: &Point3<f64>,
    directions: &[Vector3<f64>],
    max_range_m: f64,
    hits: &mut [Option<f64>],
    alone: impl Fn(&Vector3<f64>) -> Option<f64>,
) -> bool {
    let Some(heading) = shared_heading(directions) else {
        return false;
    };
    let resolution = grid.resolution_m();
    let mut rays = Vec::with_capacity(directions.len());
    for (index, d) in directions.iter().enumerate() {
        let horizontal = horizontal_norm(d);
        if horizontal < MIN_HORIZONTAL {
            hits[index] = alone(d);
            continue;
        }
        hits[index] = None;
        rays.push(Ray {
            index,
            slope: d.z / horizontal,
            dz: d.z,
            metres_per_cell: resolution / horizontal,
            reach_cells: max_range_m * horizontal / resolution,
        });
    }
    if rays.is_empty() {
        return true;
    }
    rays.sort_unstable_by(|a, b| a.slope.total_cmp(&b.slope));
    let slopes: Vec<f64> = rays.iter().map(|r| r.slope).collect();
    let walk = Walk {
        grid,
        columns,
        start: ((origin - grid.origin()) / resolution).into(),
        rays: &rays,
        slopes: &slopes,
        max_range_m,
    };
    walk.run(heading, hits);
    true
}

/// The length of the horizontal part of `d` (a unit vector, so neither overflow nor underflow
/// needs `hypot`'s care).
#[inline]
fn horizontal_norm(d: &Vector3<f64>) -> f64 {
    (d.x * d.x + d.y * d.y).sqrt()
}

/// `v.floor() as i64` (saturating) without a call to the C library's `floor`.
#[inline]
fn floor_cell(v: f64) -> i64 {
    let i = v as i64;
    i.saturating_sub(i64::from(i as f64 > v))
}

/// How many of the ascending `slopes` are below `bound` (`strict`) or at most `bound`: a count
/// the compiler vectorises for a lidar's few dozen beams, a binary search for more.
#[inline]
fn slopes_before(slopes: &[f64], bound: f64, strict: bool) -> usize {
    if slopes.len() <= 64 {
        if strict {
            slopes.iter().map(|&s| usize::from(s < bound)).sum()
        } else {
            slopes.iter().map(|&s| usize::from(s <= bound)).sum()
        }
    } else if strict {
        slopes.partition_point(|&s| s < bound)
    } else {
        slopes.partition_point(|&s| s <= bound)
    }
}

/// The unit horizontal direction every ray shares, or `None` when two differ or one is not
/// finite; rays close to vertical have none of their own and are ignored.
pub(super) fn shared_heading(directions: &[Vector3<f64>]) -> Option<[f64; 2]> {
    let mut heading: Option<[f64; 2]> = None;
    for d in directions {
        if !d.iter().all(|v| v.is_finite()) {
            return None;
        }
        let horizontal = horizontal_norm(d);
        if horizontal < MIN_HORIZONTAL {
            continue;
        }
        let h = [d.x / horizontal, d.y / horizontal];
        match heading {
            None => heading = Some(h),
            Some(first) => {
                if (h[0] - first[0]).abs() > SAME_HEADING || (h[1] - first[1]).abs() > SAME_HEADING
                {
                    return None;
                }
            }
        }
    }
    Some(heading.unwrap_or([1.0, 0.0]))
}

/// A fan's walk through the columns.
struct Walk<'a> {
    grid: &'a VoxelGrid,
    columns: &'a Columns,
    /// The origin, cells from the grid's min corner.
    start: [f64; 3],
    /// The fan's rays, by ascending slope.
    rays: &'a [Ray],
    /// Their slopes, in the same order.
    slopes: &'a [f64],
    max_range_m: f64,
}

impl Walk<'_> {
    /// Walks the columns along `heading` and writes each ray's first hit.
    fn run(&self, heading: [f64; 2], hits: &mut [Option<f64>]) {
        let [nx, ny, _] = self.grid.dims().map(i64::from);
        let reach = self.rays.iter().map(|r| r.reach_cells).fold(0.0, f64::max);
        // The part of the horizontal line inside the grid's footprint, cells.
        let (mut enter, mut exit) = (0.0f64, reach);
        for (a, n) in [nx, ny].into_iter().enumerate() {
            let (p, u) = (self.start[a], heading[a]);
            if u == 0.0 {
                if !(0.0..(n as f64)).contains(&p) {
                    return;
                }
                continue;
            }
            let (t0, t1) = ((0.0 - p) / u, (n as f64 - p) / u);
            enter = enter.max(t0.min(t1));
            exit = exit.min(t0.max(t1));
        }
        if enter > exit {
            return;
        }
        let cell_at =
            |a: usize, n: i64| floor_cell(self.start[a] + heading[a] * enter).clamp(0, n - 1);
        let (mut i, mut j) = (cell_at(0, nx), cell_at(1, ny));
        let step = heading.map(|u| if u > 0.0 { 1 } else { -1 });
        // The horizontal distance, cells, at which the walk crosses into the next column along
        // axis `a` from cell `c`.
        let next = |a: usize, c: i64| {
            let u = heading[a];
            if u == 0.0 {
                f64::INFINITY
            } else {
                let boundary = if u > 0.0 { c + 1 } else { c };
                (boundary as f64 - self.start[a]) / u
            }
        };
        let (mut next_x, mut next_y) = (next(0, i), next(1, j));
        let mut alive = vec![true; self.rays.len()];
        let mut left = self.rays.len();
        let mut h0 = enter;
        loop {
            let h1 = next_x.min(next_y).min(exit);
            self.column(i, j, h0, h1, &mut alive, &mut left, hits);
            if left == 0 || h1 >= exit {
                return;
            }
            let (step_x, step_y) = (next_x <= next_y, next_y <= next_x);
            if step_x {
                i += step[0];
                next_x = next(0, i);
            }
            if step_y {
                j += step[1];
                next_y = next(1, j);
            }
            if !(0..nx).contains(&i) || !(0..ny).contains(&j) {
                return;
            }
            h0 = h1;
        }
    }

    /// The rays that stop in column `(i, j)`, which the fan crosses from horizontal distance `h0`
    /// to `h1` (cells).
    #[allow(clippy::too_many_arguments)]
    fn column(
        &self,
        i: i64,
        j: i64,
        h0: f64,
        h1: f64,
        alive: &mut [bool],
        left: &mut usize,
        hits: &mut [Option<f64>],
    ) {
        let [nx, ny, nz] = self.grid.dims().map(|n| n as usize);
        let column = i as usize + nx * j as usize;
        let Some((lowest, highest)) = self.columns.span(column) else {
            return;
        };
        // The slopes that pass through the occupied span between h0 and h1: from the lowest
        // slope reaching its bottom to the highest reaching its top.
        let z0 = self.start[2];
        let (below, above) = (f64::from(lowest) - z0, f64::from(highest) + 1.0 - z0);
        let (first, last) = if h0 > 0.0 {
            let lo = (below / h0).min(below / h1);
            let hi = (above / h0).max(above / h1);
            let lo = lo - SLOPE_MARGIN * (1.0 + lo.abs());
            let hi = hi + SLOPE_MARGIN * (1.0 + hi.abs());
            (
                slopes_before(self.slopes, lo, true),
                slopes_before(self.slopes, hi, false),
            )
        } else {
            (0, self.rays.len())
        };
        let words = self.grid.words();
        let layer = nx * ny;
        for (slot, ray) in self.rays.iter().enumerate().take(last).skip(first) {
            if !alive[slot] {
                continue;
            }
            if h0 > ray.reach_cells {
                alive[slot] = false;
                *left -= 1;
                continue;
            }
            let t0 = h0 * ray.metres_per_cell;
            let t1 = (h1 * ray.metres_per_cell).min(self.max_range_m);
            let resolution = self.grid.resolution_m();
            let (za, zb) = (z0 + ray.dz * t0 / resolution, z0 + ray.dz * t1 / resolution);
            let (ka, kb) = (floor_cell(za), floor_cell(zb));
            let (lo, hi) = (i64::from(lowest), i64::from(highest).min(nz as i64 - 1));
            let occupied = |k: i64| {
                let flat = column + layer * k as usize;
                words[flat >> 6] >> (flat & 63) & 1 == 1
            };
            let found = if ray.dz >= 0.0 {
                (ka.max(lo)..=kb.min(hi)).find(|&k| occupied(k))
            } else {
                (kb.max(lo)..=ka.min(hi)).rev().find(|&k| occupied(k))
            };
            let Some(k) = found else { continue };
            let t = if k == ka {
                t0
            } else {
                // The face the ray crosses into layer k: its bottom going up, its top going down.
                let face = if ray.dz > 0.0 { k } else { k + 1 };
                (face as f64 - z0) * resolution / ray.dz
            };
            hits[ray.index] = Some(t.clamp(0.0, self.max_range_m));
            alive[slot] = false;
            *left -= 1;
        }
    }
}
