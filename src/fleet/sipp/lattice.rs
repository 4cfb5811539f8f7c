//! The coarse lattice the safe-interval search walks: one per intent, laid along its heading.
//!
//! Columns stand `du ≤ spacing` apart along the horizontal direction from start to goal (so
//! that the goal's column is a lattice column, `n` steps from the start's) and `spacing` apart
//! across it; levels are the start's height plus multiples of the level step, between the
//! map's floor and top less the UAV radius, with the goal's height added. The start and goal
//! are lattice vertices, their columns exactly vertical.

use dastar_grid::ObstacleWorld;
use nalgebra::{Point3, Vector2};

use super::super::error::{FleetError, Result};

/// The most levels a lattice may have: bounds the memory of one search whatever the step.
pub const MAX_SIPP_LEVELS: usize = 4096;

/// The most lattice columns along either horizontal axis: indices stay far inside `i32`.
const MAX_COLUMNS: f64 = 1e6;

/// Longest move, in lattice steps: `2^MAX_POWER`.
pub const MAX_POWER: u32 = 20;

/// One lattice vertex: column `(i, j)` (along and across the heading) and level `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Vertex {
    pub i: i32,
    pub j: i32,
    pub k: u32,
}

/// The lattice of one intent.
#[derive(Clone, Debug)]
pub(crate) struct Lattice {
    start: Point3<f64>,
    goal: Point3<f64>,
    /// Unit horizontal vectors along and across the heading.
    along: Vector2<f64>,
    across: Vector2<f64>,
    /// Column steps along and across, m.
    du: f64,
    dw: f64,
    /// The goal's column along the heading (its column across is 0).
    n: i32,
    levels: Vec<f64>,
    start_level: u32,
    goal_level: u32,
    /// Horizontal bounds of the vertices other than the start's and goal's columns, m.
    lo: [f64; 2],
    hi: [f64; 2],
}

/// Whether `step_m` gives at most [`MAX_SIPP_LEVELS`] levels over a map `height_m` tall
/// (the levels of [`levels`] within it, the start's and goal's heights included).
pub(crate) fn check_levels(step_m: f64, height_m: f64) -> Result<()> {
    let count = height_m / step_m + 3.0;
    if count.is_nan() || count > MAX_SIPP_LEVELS as f64 {
        return Err(FleetError::Invalid {
            field: "sipp_level_m",
            reason: format!(
                "{step_m} m over a map {height_m} m tall gives more than {MAX_SIPP_LEVELS} levels"
            ),
        });
    }
    Ok(())
}

/// The levels of a lattice from `base_m` in steps of `step_m` within `[floor_m, ceiling_m]`,
/// with `base_m` and `extra_m` included, sorted and distinct.
///
/// # Errors
/// As [`check_levels`] over `[min(floor_m, base_m), ceiling_m]`.
pub(crate) fn levels(
    base_m: f64,
    extra_m: f64,
    step_m: f64,
    floor_m: f64,
    ceiling_m: f64,
) -> Result<Vec<f64>> {
    check_levels(step_m, ceiling_m - floor_m.min(base_m))?;
    let below = ((base_m - floor_m) / step_m).floor().max(0.0);
    let above = ((ceiling_m - base_m) / step_m).floor().max(0.0);
    let mut out: Vec<f64> = (-(below as i64)..=above as i64)
        .map(|k| base_m + k as f64 * step_m)
        .collect();
    out.push(base_m);
    out.push(extra_m);
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
    Ok(out)
}

/// Whether `spacing_m` gives at most [`MAX_COLUMNS`] columns across a map `extent_m` wide.
pub(crate) fn check_spacing(spacing_m: f64, extent_m: f64) -> Result<()> {
    if extent_m / spacing_m > MAX_COLUMNS {
        return Err(FleetError::Invalid {
            field: "sipp_spacing_m",
            reason: format!(
                "{spacing_m} m over {extent_m} m gives more than {MAX_COLUMNS} lattice columns"
            ),
        });
    }
    Ok(())
}

impl Lattice {
    /// The lattice of an intent from `start` to `goal` over a map with corners `bounds`.
    ///
    /// # Errors
    /// [`FleetError::Invalid`] for too many levels or columns (see [`levels`] and
    /// [`check_spacing`]).
    pub fn new(
        start: Point3<f64>,
        goal: Point3<f64>,
        bounds: (Point3<f64>, Point3<f64>),
        radius_m: f64,
        spacing_m: f64,
        level_m: f64,
    ) -> Result<Self> {
        let (lo, hi) = bounds;
        check_spacing(spacing_m, (hi.x - lo.x).max(hi.y - lo.y))?;
        let d = (goal - start).xy();
        let length = d.norm();
        let (along, n) = if length > 0.0 {
            (d / length, (length / spacing_m).round().max(1.0))
        } else {
            (Vector2::x(), 0.0)
        };
        let du = if n > 0.0 { length / n } else { spacing_m };
        let levels = levels(start.z, goal.z, level_m, lo.z + radius_m, hi.z - radius_m)?;
        let level_of = |z: f64| {
            levels
                .iter()
                .position(|l| (l - z).abs() <= 1e-9)
                .unwrap_or(0) as u32
        };
        Ok(Self {
            start,
            goal,
            along,
            across: Vector2::new(-along.y, along.x),
            du,
            dw: spacing_m,
            n: n as i32,
            start_level: level_of(start.z),
            goal_level: level_of(goal.z),
            levels,
            lo: [lo.x + radius_m, lo.y + radius_m],
            hi: [hi.x - radius_m, hi.y - radius_m],
        })
    }

    /// The start's vertex.
    pub fn start(&self) -> Vertex {
        Vertex {
            i: 0,
            j: 0,
            k: self.start_level,
        }
    }

    /// The goal's vertex.
    pub fn goal(&self) -> Vertex {
        Vertex {
            i: self.n,
            j: 0,
            k: self.goal_level,
        }
    }

    /// Where a vertex is; the start's and goal's columns exactly above (or below) them.
    pub fn point(&self, v: Vertex) -> Point3<f64> {
        let z = self.levels[v.k as usize];
        if v.j == 0 && v.i == 0 {
            return Point3::new(self.start.x, self.start.y, z);
        }
        if v.j == 0 && v.i == self.n {
            return Point3::new(self.goal.x, self.goal.y, z);
        }
        let xy = self.start.xy().coords
            + self.along * (f64::from(v.i) * self.du)
            + self.across * (f64::from(v.j) * self.dw);
        Point3::new(xy.x, xy.y, z)
    }

    /// Whether a vertex lies in the map (the start's and goal's columns always do).
    fn inside(&self, v: Vertex) -> bool {
        if (v.k as usize) >= self.levels.len() {
            return false;
        }
        if v.j == 0 && (v.i == 0 || v.i == self.n) {
            return true;
        }
        let p = self.point(v);
        (0..2).all(|a| self.lo[a] <= p[a] && p[a] <= self.hi[a])
    }

    /// The vertex `m` steps from `v` in direction `dir` (`0..DIRECTIONS`: the eight horizontal
    /// ones, then up and down), if it lies in the map.
    pub fn step(&self, v: Vertex, dir: usize, m: i64) -> Option<Vertex> {
        let (di, dj, dk) = STEPS[dir];
        let to = Vertex {
            i: i32::try_from(i64::from(v.i) + m * di).ok()?,
            j: i32::try_from(i64::from(v.j) + m * dj).ok()?,
            k: u32::try_from(i64::from(v.k) + m * dk).ok()?,
        };
        self.inside(to).then_some(to)
    }

    /// The longest move of `2^p` steps from `v` in direction `dir` whose swept sphere of
    /// `radius_m` touches no obstacle of `world` (0: none): the sphere is swept over each
    /// doubling in turn, from 1 step to 2, 2 to 4 and so on, up to the first that touches, so
    /// every shorter move along the same line is clear too.
    ///
    /// # Errors
    /// As [`ObstacleWorld::sweep_touches`].
    pub fn clear_steps(
        &self,
        world: &ObstacleWorld,
        v: Vertex,
        dir: usize,
        radius_m: f64,
    ) -> Result<i64> {
        let mut clear = 0;
        let mut from = self.point(v);
        for p in 0..=MAX_POWER {
            let m = 1_i64 << p;
            let Some(to) = self.step(v, dir, m) else {
                break;
            };
            let to = self.point(to);
            if world.sweep_touches(&[from, to], radius_m)? {
                break;
            }
            clear = m;
            from = to;
        }
        Ok(clear)
    }

    /// The step counts in direction `dir` from `v` that end on a line the goal lies on: in
    /// the goal's column, on the heading's line (column 0 across) or, in the goal's column, at
    /// the goal's level; appended to `out`.
    pub fn aligned(&self, v: Vertex, dir: usize, out: &mut Vec<i64>) {
        let (di, dj, dk) = STEPS[dir];
        let (i, j, k) = (i64::from(v.i), i64::from(v.j), i64::from(v.k));
        if di > 0 && i64::from(self.n) > i {
            out.push(i64::from(self.n) - i);
        }
        if dj != 0 && j * dj < 0 {
            out.push(j.abs());
        }
        let goal = i64::from(self.goal_level);
        if dk != 0 && v.i == self.n && v.j == 0 && (goal - k) * dk > 0 {
            out.push((goal - k).abs());
        }
    }
}

/// How many directions a move may take.
pub const DIRECTIONS: usize = 10;

/// Per direction, the step in columns along and across the heading and in levels.
const STEPS: [(i64, i64, i64); DIRECTIONS] = [
    (1, 0, 0),
    (1, 1, 0),
    (0, 1, 0),
    (-1, 1, 0),
    (-1, 0, 0),
    (-1, -1, 0),
    (0, -1, 0),
    (1, -1, 0),
    (0, 0, 1),
    (0, 0, -1),
];
