//! Path simplification: the paper's §2.2.1, read as `docs/design.md` (decision 6) explains,
//! on top of an exact segment–grid traversal ([`supercover`]).
//!
//! [`simplify`] keeps the nodes of a [`PlannedPath`] that the paper calls critical — start and
//! goal, dense nodes, density transitions, sharp turns — and then, beyond the paper, makes the
//! polyline through them collision-free on the searched grid by re-inserting dropped nodes where
//! a shortcut would cross an occupied cell. The collision test is an exact supercover traversal
//! ([`supercover_cells`], [`segment_is_free`]).
//!
//! ```
//! use dastar_grid::{GridIndex, VoxelGrid};
//! use dastar_planner::{Planner, PlannerConfig, SimplifyConfig, segment_is_free, simplify};
//! use nalgebra::Point3;
//!
//! // A wall at x = 5 with a gap at the far end (j = 9) forces a detour.
//! let mut grid = VoxelGrid::new([10, 10, 3], 1.0, Point3::origin())?;
//! for j in 0..9 {
//!     for k in 0..3 {
//!         grid.set(GridIndex::new(5, j, k), true)?;
//!     }
//! }
//! let mut planner = Planner::new(&grid, PlannerConfig::default())?;
//! let path = planner.plan(GridIndex::new(0, 0, 0), GridIndex::new(9, 0, 0))?;
//! let waypoints = simplify(&path, &grid, &SimplifyConfig::default())?;
//! assert!(waypoints.len() < path.len());
//! assert_eq!(waypoints.points.first(), path.points.first());
//! assert_eq!(waypoints.points.last(), path.points.last());
//! // Every leg of the simplified polyline is free on the grid.
//! assert!(waypoints.points.windows(2).all(|w| segment_is_free(&grid, w[0], w[1])));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use dastar_grid::VoxelGrid;
use nalgebra::{Point3, Vector3};

use crate::{PenaltyLayer, PlanError, PlannedPath, Result};

mod supercover;

pub use supercover::{SUPERCOVER_TOLERANCE_CELLS, segment_is_free, supercover_cells};

/// Relative deviation (times the leg's length, at least 1) under which all candidates for
/// re-insertion count as lying on the leg, and the middle one is taken.
const COLLINEAR_DEVIATION: f64 = 1e-9;

/// How [`simplify`] chooses waypoints.
///
/// The paper (§2.2.1) names the criteria but gives no values; the defaults below are ours, and
/// each field says why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplifyConfig {
    /// Keep every node whose obstacle density `d_obs` is at least this, in `[0, 1]`.
    ///
    /// Default 0.3: ours. `d_obs` counts occupied cells of the 26-neighbourhood, so 0.3 keeps
    /// nodes with 8 or more occupied neighbours (8/26 = 0.31, 7/26 = 0.27). A node flying beside
    /// a wall — a whole 3×3 face of its neighbourhood occupied, 9/26 = 0.35 — is hemmed in on one
    /// side and counts; a node that only grazes the edge of a building (3/26 = 0.12) or its corner
    /// (1/26) does not, and is left to the transition and turning rules.
    pub density_threshold: f64,
    /// Keep every node whose turning angle — between the incoming and the outgoing step — is
    /// larger than this, radians in `[0, π]`.
    ///
    /// Default 20° (0.349 rad): ours. Steps of a 26-connected path are face, edge and corner
    /// moves, and the angles between two different such directions are 35.26° (edge ↔ corner),
    /// 45° (face ↔ edge), 54.74° (face ↔ corner), 60°, 70.53°, 90° and more: no genuine turn is
    /// smaller than 35.26°. Any threshold in `(0°, 35.26°)` therefore keeps every turn of a grid
    /// path and drops every node of a straight run; 20° sits inside that band with a wide margin
    /// on both sides (rounding noise on a straight run is ~1e-7°), and on paths that are not
    /// grid paths it still reads as "a clear change of heading".
    pub angle_threshold_rad: f64,
    /// Extra clearance, metres, that the line-of-sight check demands around each leg.
    ///
    /// Default 0: the grid given to [`simplify`] is normally the one the planner searched, which
    /// already contains the UAV's safety zone ([`VoxelGrid::inflate`] by its radius), so a leg
    /// that is free on it keeps the UAV clear. A positive value inflates that grid once more by
    /// this radius for the check, costing one exact distance transform and one copy of the whole
    /// grid per call (O(cells) time and memory). Legs between consecutive path nodes are
    /// kept even when the extra margin blocks them (the path itself was not planned for it).
    /// Unused when `check_line_of_sight` is `false`.
    pub uav_radius_m: f64,
    /// Whether to make every leg between consecutive waypoints collision-free on the grid by
    /// re-inserting dropped nodes. Default `true`: beyond the paper, which does not check its
    /// shortcuts (see `docs/design.md` (decision 6)). With `false` the result is the paper's
    /// selection alone.
    pub check_line_of_sight: bool,
}

impl Default for SimplifyConfig {
    fn default() -> Self {
        Self {
            density_threshold: 0.3,
            angle_threshold_rad: 20f64.to_radians(),
            uav_radius_m: 0.0,
            check_line_of_sight: true,
        }
    }
}

impl SimplifyConfig {
    /// Sets the density threshold.
    #[must_use]
    pub fn with_density_threshold(mut self, density_threshold: f64) -> Self {
        self.density_threshold = density_threshold;
        self
    }

    /// Sets the turning-angle threshold, radians.
    #[must_use]
    pub fn with_angle_threshold_rad(mut self, angle_threshold_rad: f64) -> Self {
        self.angle_threshold_rad = angle_threshold_rad;
        self
    }

    /// Sets the extra line-of-sight clearance, metres.
    #[must_use]
    pub fn with_uav_radius_m(mut self, uav_radius_m: f64) -> Self {
        self.uav_radius_m = uav_radius_m;
        self
    }

    /// Turns the line-of-sight check on or off.
    #[must_use]
    pub fn with_line_of_sight(mut self, check_line_of_sight: bool) -> Self {
        self.check_line_of_sight = check_line_of_sight;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`PlanError::InvalidConfig`] naming the field and its value: `density_threshold` outside
    /// `[0, 1]`, `angle_threshold_rad` outside `[0, π]`, `uav_radius_m` negative, or any of them
    /// NaN or infinite.
    pub fn validate(&self) -> Result<()> {
        let checks = [
            (
                "density_threshold",
                self.density_threshold,
                (0.0..=1.0).contains(&self.density_threshold),
                "a number in [0, 1]",
            ),
            (
                "angle_threshold_rad",
                self.angle_threshold_rad,
                (0.0..=std::f64::consts::PI).contains(&self.angle_threshold_rad),
                "an angle in [0, π] radians",
            ),
            (
                "uav_radius_m",
                self.uav_radius_m,
                self.uav_radius_m.is_finite() && self.uav_radius_m >= 0.0,
                "a finite number of metres ≥ 0",
            ),
        ];
        for (field, value, ok, need) in checks {
            if !ok {
                return Err(PlanError::InvalidConfig {
                    field,
                    reason: format!("must be {need}, got {value}"),
                });
            }
        }
        Ok(())
    }
}

/// The simplified path: a subsequence of a [`PlannedPath`]'s nodes, start and goal included.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Waypoints {
    /// World positions, metres (the path's cell centres).
    pub points: Vec<Point3<f64>>,
    /// Obstacle density `d_obs` of each waypoint, copied from the path.
    pub d_obs: Vec<f64>,
    /// Index of each waypoint in the path's nodes, strictly increasing.
    pub source_index: Vec<usize>,
}

impl Waypoints {
    /// Number of waypoints.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no waypoints (only a default-constructed value: [`simplify`] always
    /// keeps the start).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// One `(x, y, z, d_obs)` row per waypoint, like [`PlannedPath::rows`].
    pub fn rows(&self) -> Vec<[f64; 4]> {
        crate::path::rows(&self.points, &self.d_obs)
    }

    /// Length of the polyline through the waypoints, metres.
    pub fn length_m(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }

    fn clear(&mut self) {
        self.points.clear();
        self.d_obs.clear();
        self.source_index.clear();
    }
}

/// Simplifies `path`, searched on `grid`, into waypoints (the paper's §2.2.1 plus a
/// line-of-sight repair).
///
/// A node is kept when any of these holds, as `docs/design.md` (decision 6) sets out:
/// 1. it is the start or the goal;
/// 2. its density `d_obs` is at least `density_threshold`;
/// 3. its density changes between zero and non-zero compared with the preceding node — on
///    entering an obstacle region the first node with `d_obs > 0` is kept ("the first encounter
///    with an obstacle"), on leaving it the first node with `d_obs = 0` ("exiting the obstacle
///    region"), as the paper compares each node with its predecessor;
/// 4. its turning angle, between the step into it and the step out of it, exceeds
///    `angle_threshold_rad`.
///
/// Then, with `check_line_of_sight`, each leg between consecutive kept nodes `i < j` is traced
/// through `grid` (inflated by `uav_radius_m` when that is positive) with
/// [`segment_is_free`]. A blocked leg gets back the dropped node between `i` and `j` that lies
/// farthest from the leg (the middle one when all are collinear), and both halves are checked
/// again — Ramer–Douglas–Peucker driven by collisions instead of a distance tolerance. This ends:
/// at worst a leg joins two consecutive path nodes. With the planner's default no-corner-cutting
/// rule such a step is always free (a diagonal step needs every cell of the box it spans free,
/// which is exactly what the traversal visits), so the whole polyline is collision-free. With
/// corner cutting, or an extra `uav_radius_m`, a single step may still touch an occupied cell: it
/// is kept as it is, since no waypoint subset can do better.
///
/// Cost: O(path nodes) for the selection, plus one traversal per checked leg, each O(cells it
/// crosses), plus one inflation of `grid` when `uav_radius_m > 0`.
///
/// # Errors
/// [`PlanError::InvalidConfig`] for a bad `config` (see [`SimplifyConfig::validate`]);
/// [`PlanError::InvalidPath`] for a bad path: no nodes (field `path`), `points` and `d_obs` of different lengths, a non-finite point,
/// or a `d_obs` outside `[0, 1]`; [`PlanError::Grid`] if inflating the grid fails.
pub fn simplify(
    path: &PlannedPath,
    grid: &VoxelGrid,
    config: &SimplifyConfig,
) -> Result<Waypoints> {
    let mut out = Waypoints::default();
    simplify_into(path, grid, config, &mut out)?;
    Ok(out)
}

/// As [`simplify`], writing into `out` and reusing its buffers.
///
/// # Errors
/// As [`simplify`]; `out` is left cleared.
pub fn simplify_into(
    path: &PlannedPath,
    grid: &VoxelGrid,
    config: &SimplifyConfig,
    out: &mut Waypoints,
) -> Result<()> {
    simplify_penalised(path, grid, None, config, out)
}

/// As [`simplify`] for a path searched with a penalty layer ([`crate::Planner::with_penalty`],
/// `penalty` on the searched grid's cells): a shortcut may not enter penalised cells unless
/// the stretch of path it replaces already has a node in one, so the simplification keeps the
/// detours the search made around them. With `check_line_of_sight` off, no leg is traced and
/// the penalty is not looked at either.
///
/// # Errors
/// As [`simplify`], and [`PlanError::InvalidConfig`] (field `penalty`) for a layer of another
/// shape, resolution or origin than `grid`.
pub fn simplify_with_penalty(
    path: &PlannedPath,
    grid: &VoxelGrid,
    penalty: &PenaltyLayer,
    config: &SimplifyConfig,
) -> Result<Waypoints> {
    penalty.check_fits(grid)?;
    let mut out = Waypoints::default();
    simplify_penalised(path, grid, Some(penalty), config, &mut out)?;
    Ok(out)
}

/// [`simplify_into`], with shortcuts kept out of `penalty`'s cells as
/// [`simplify_with_penalty`] says.
fn simplify_penalised(
    path: &PlannedPath,
    grid: &VoxelGrid,
    penalty: Option<&PenaltyLayer>,
    config: &SimplifyConfig,
    out: &mut Waypoints,
) -> Result<()> {
    out.clear();
    config.validate()?;
    check_path(path)?;
    let inflated;
    let check_grid = if config.check_line_of_sight && config.uav_radius_m > 0.0 {
        inflated = grid.inflate(config.uav_radius_m)?;
        &inflated
    } else {
        grid
    };

    let points = &path.points;
    let n = points.len();
    // Penalised nodes before each node: a stretch a..=b has one when the counts differ.
    let penalised_before: Vec<u32> = match penalty {
        Some(layer) => std::iter::once(0)
            .chain(points.iter().scan(0, |count, &p| {
                *count += u32::from(layer.contains_point(p));
                Some(*count)
            }))
            .collect(),
        None => Vec::new(),
    };
    let shortcut_allowed = |a: usize, b: usize| match penalty {
        None => true,
        Some(layer) => {
            penalised_before[b + 1] > penalised_before[a]
                || segment_is_free(layer.cells(), points[a], points[b])
        }
    };
    let indices = &mut out.source_index;
    indices.push(0);
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for i in 1..n {
        if !is_critical(path, i, config) {
            continue;
        }
        let from = indices.last().copied().unwrap_or(0);
        if config.check_line_of_sight {
            // Collision-driven Ramer–Douglas–Peucker between kept nodes `from` and `i`; the
            // left half is processed first, so indices come out increasing.
            stack.push((from, i));
            while let Some((a, b)) = stack.pop() {
                if b == a + 1
                    || (segment_is_free(check_grid, points[a], points[b]) && shortcut_allowed(a, b))
                {
                    indices.push(b);
                } else {
                    let k = split_node(points, a, b);
                    stack.push((k, b));
                    stack.push((a, k));
                }
            }
        } else {
            indices.push(i);
        }
    }
    debug_assert!(
        indices.windows(2).all(|w| w[0] < w[1]),
        "waypoint indices must increase"
    );
    for &i in indices.iter() {
        out.points.push(points[i]);
        out.d_obs.push(path.d_obs[i]);
    }
    Ok(())
}

/// Checks the parts of `path` that [`simplify`] reads.
fn check_path(path: &PlannedPath) -> Result<()> {
    let bad = |field, reason| Err(PlanError::InvalidPath { field, reason });
    if path.points.is_empty() {
        return bad("path", "has no nodes: nothing to simplify".to_owned());
    }
    if path.points.len() != path.d_obs.len() {
        return bad(
            "path.d_obs",
            format!(
                "has {} values for {} points",
                path.d_obs.len(),
                path.points.len()
            ),
        );
    }
    if let Some((i, p)) = path
        .points
        .iter()
        .enumerate()
        .find(|(_, p)| !p.iter().all(|c| c.is_finite()))
    {
        return bad(
            "path.points",
            format!("node {i} is not finite: ({}, {}, {})", p.x, p.y, p.z),
        );
    }
    if let Some((i, d)) = path
        .d_obs
        .iter()
        .enumerate()
        .find(|(_, d)| !(0.0..=1.0).contains(*d))
    {
        return bad(
            "path.d_obs",
            format!("node {i} has density {d}, outside [0, 1]"),
        );
    }
    Ok(())
}

/// Whether node `i` (≥ 1) meets one of the paper's criteria (§2.2.1).
fn is_critical(path: &PlannedPath, i: usize, config: &SimplifyConfig) -> bool {
    let (points, d) = (&path.points, &path.d_obs);
    if i + 1 == points.len() || d[i] >= config.density_threshold {
        return true;
    }
    // A transition compared with the preceding node: 0 → >0 keeps the first dense node,
    // >0 → 0 the first free one.
    if (d[i - 1] > 0.0) != (d[i] > 0.0) {
        return true;
    }
    turning_angle_rad(points[i - 1], points[i], points[i + 1]) > config.angle_threshold_rad
}

/// Angle between the step `p → q` and the step `q → r`, radians in `[0, π]`; 0 when a step has
/// zero length. `atan2(|u × v|, u · v)` stays accurate for small and large angles alike.
fn turning_angle_rad(p: Point3<f64>, q: Point3<f64>, r: Point3<f64>) -> f64 {
    let (u, v) = (q - p, r - q);
    if u == Vector3::zeros() || v == Vector3::zeros() {
        return 0.0;
    }
    u.cross(&v).norm().atan2(u.dot(&v))
}

/// The dropped node between `a` and `b` (`b ≥ a + 2`) to re-insert: the farthest from the
/// segment, or the middle one when all lie on it.
fn split_node(points: &[Point3<f64>], a: usize, b: usize) -> usize {
    debug_assert!(b >= a + 2, "a split needs a node between {a} and {b}");
    let (pa, pb) = (points[a], points[b]);
    let dir = pb - pa;
    let len2 = dir.norm_squared();
    let mut best = a.midpoint(b);
    let mut best_dev2 = 0.0;
    for (k, p) in points.iter().enumerate().take(b).skip(a + 1) {
        let rel = p - pa;
        // Distance to the segment's line; a zero-length leg measures distance to the point.
        let dev2 = if len2 > 0.0 {
            rel.cross(&dir).norm_squared() / len2
        } else {
            rel.norm_squared()
        };
        if dev2 > best_dev2 {
            best_dev2 = dev2;
            best = k;
        }
    }
    if best_dev2.sqrt() <= COLLINEAR_DEVIATION * len2.sqrt().max(1.0) {
        a.midpoint(b)
    } else {
        best
    }
}

#[cfg(test)]
mod tests;
