//! The committed part: a local window of the belief with unknown space occupied, a path in it
//! toward a point of the global route, and the path generator's stages on that path (simplify,
//! NURBS, the dense known-free certificate, a speed profile from the current speed to rest).

use nalgebra::{Point3, Vector3};

use super::ExploreConfig;
use super::profile::profile;
use super::safety::Belief;
use crate::Result;
use crate::grid::occupancy::OccupancyMap;
use crate::grid::{CellBox, GridIndex, UnknownSpace, VoxelGrid};
use crate::nurbs::{NurbsCurve, SmoothingConfig, SpeedLimits};
use crate::planner::{Planner, simplify};
use crate::quadsim::TimedReference;

/// Arc length between the samples of a committed trajectory, m.
const SAMPLE_SPACING_M: f64 = 0.2;

/// Subgoals tried along the global route before giving up on a replan.
const SUBGOALS: usize = 6;

/// A committed trajectory and what it heads for.
pub(super) struct Extension {
    pub reference: TimedReference,
    /// Whether it ends at the goal.
    pub ends_at_goal: bool,
}

/// The window of cells around `centre`: `horizon_m` along x and y, half of it along z, each way.
fn window(map: &OccupancyMap, centre: Point3<f64>, horizon_m: f64) -> CellBox {
    let res = map.resolution_m();
    let dims = map.dims();
    let o = map.origin();
    let half = [horizon_m, horizon_m, 0.5 * horizon_m];
    let lo = [0, 1, 2]
        .map(|a| (((centre[a] - half[a] - o[a]) / res).floor().max(0.0) as u32).min(dims[a] - 1));
    let hi = [0, 1, 2]
        .map(|a| (((centre[a] + half[a] - o[a]) / res).ceil().max(1.0) as u32).min(dims[a]));
    CellBox::new(
        GridIndex::from(lo),
        [0, 1, 2].map(|a| hi[a].saturating_sub(lo[a]).max(1)),
    )
}

/// The window's cell holding `p`, if any.
fn local_cell(grid: &VoxelGrid, p: Point3<f64>) -> Option<GridIndex> {
    grid.world_to_cell(p).ok()
}

/// Plans the extension from `p0` (moving at `v0`) at time `t0_s`: toward the goal when it lies in
/// the window, else toward points of `route` (the global route), farthest first. `None` when no
/// subgoal gives a trajectory that passes [`Belief::check`].
///
/// # Errors
/// [`crate::Error::Grid`] / [`crate::Error::Plan`] when the window cannot be built (they do
/// not happen for a valid map).
#[expect(
    clippy::too_many_arguments,
    reason = "the loop's state, passed once per replan"
)]
#[expect(
    clippy::too_many_lines,
    reason = "one pass over the subgoals, read top to bottom"
)]
pub(super) fn extend(
    belief: &Belief<'_>,
    p0: Point3<f64>,
    v0: Vector3<f64>,
    t0_s: f64,
    route: &[Point3<f64>],
    goal: Point3<f64>,
    config: &ExploreConfig,
    limits: &SpeedLimits,
) -> Result<Option<Extension>> {
    let map = belief.map;
    let bx = window(map, p0, config.horizon_m);
    let mut raw = map.to_voxel_grid_in(bx.first, bx.dims, UnknownSpace::Occupied)?;
    let f = bx.first.to_array();
    let to_local = |c: GridIndex| {
        let c = c.to_array();
        (0..3)
            .all(|a| c[a] >= f[a] && c[a] < f[a] + bx.dims[a])
            .then(|| GridIndex::from([0, 1, 2].map(|a| c[a] - f[a])))
    };
    for &c in belief.start_cells {
        if belief.is_free(c)
            && let Some(l) = to_local(c)
        {
            raw.set(l, false)?;
        }
    }
    // The search goes round the movers by as much as their margin can grow, so the paths it
    // offers the certificate do not run into it.
    let reach_m = belief.mover_speed_mps * belief.mover_horizon_s;
    let res = map.resolution_m();
    let cells = (reach_m / res).ceil() as i64;
    for m in belief.movers {
        let Some(centre) = map.cell_of(m.point) else {
            continue;
        };
        let c = centre.to_array().map(i64::from);
        for dk in -cells..=cells {
            for dj in -cells..=cells {
                for di in -cells..=cells {
                    let d = [di, dj, dk];
                    if d.iter()
                        .map(|v| (v.abs() - 1).max(0) as f64 * res)
                        .map(|v| v * v)
                        .sum::<f64>()
                        > reach_m * reach_m
                    {
                        continue;
                    }
                    let n = [0, 1, 2].map(|a| c[a] + d[a]);
                    if n.iter().any(|&v| v < 0 || v > i64::from(u32::MAX)) {
                        continue;
                    }
                    let cell = GridIndex::new(n[0] as u32, n[1] as u32, n[2] as u32);
                    if let Some(l) = to_local(cell) {
                        raw.set(l, true)?;
                    }
                }
            }
        }
    }
    let mut grid = raw.inflate(config.keep_out_m())?;

    let speed = v0.norm();
    let moving = speed > 0.05;
    // Leave along the current velocity so the curve's tangent is continuous: the control
    // polygon's first leg points along v0.
    let mut lead = None;
    if moving {
        let mut delta = speed.max(1.0);
        while delta >= 0.25 {
            let p = p0 + v0 / speed * delta;
            if local_cell(&grid, p).is_some() && belief.ball_is_free(p, config.keep_out_m()).is_ok()
            {
                lead = Some(p);
                break;
            }
            delta *= 0.5;
        }
        if lead.is_none() {
            return Ok(None);
        }
    }
    let from = lead.unwrap_or(p0);
    let Some(start) = local_cell(&grid, from) else {
        return Ok(None);
    };
    // The dense check decides safety; the search only needs a way out of its own cell. It may
    // cut corners: a sensor that sees only a cone ahead (a depth camera) leaves the cells beside
    // the vehicle unknown, closed by inflation, so that without cutting no diagonal step leaves
    // the start toward the cone's inside. The certificate still checks every ball of the curve.
    grid.set(start, false)?;
    let mut planner = Planner::new(&grid, config.planner.with_corner_cutting(true))?;

    let mut subgoals: Vec<(Point3<f64>, bool)> = Vec::new();
    if let Some(c) = local_cell(&grid, goal)
        && !grid.is_occupied(c)
    {
        subgoals.push((goal, true));
    }
    // The route's first stretch inside the window, farthest first; a point in space not known
    // free is moved to the nearest free cell of its column, so a route that climbs or dives
    // into unseen space is followed at the heights seen so far.
    let inside = route
        .iter()
        .take_while(|p| local_cell(&grid, **p).is_some())
        .count();
    if inside > 1 {
        for s in 0..SUBGOALS {
            let i = (inside - 1) * (SUBGOALS - s) / SUBGOALS;
            if let Some(c) = local_cell(&grid, route[i]).and_then(|c| free_in_column(&grid, c)) {
                subgoals.push((grid.cell_center_unchecked(c), false));
            }
        }
    }
    for (target, is_goal) in subgoals {
        let Some(end) = local_cell(&grid, target) else {
            continue;
        };
        if grid.is_occupied(end) || end == start {
            continue;
        }
        let Ok(path) = planner.plan(start, end) else {
            continue;
        };
        let Ok(waypoints) = simplify(&path, &grid, &config.simplify) else {
            continue;
        };
        let mut points = Vec::with_capacity(waypoints.points.len() + 2);
        let mut d_obs = Vec::with_capacity(points.capacity());
        points.push(p0);
        d_obs.push(waypoints.d_obs[0]);
        if let Some(l) = lead {
            points.push(l);
            d_obs.push(waypoints.d_obs[0]);
        }
        let last = waypoints.points.len() - 1;
        for (i, (&p, &d)) in waypoints
            .points
            .iter()
            .zip(&waypoints.d_obs)
            .enumerate()
            .skip(1)
        {
            let p = if i == last && is_goal { goal } else { p };
            if points
                .last()
                .is_some_and(|q: &Point3<f64>| (p - q).norm() < 1e-6)
            {
                continue;
            }
            points.push(p);
            d_obs.push(d);
        }
        // The raw path's own nodes as a last resort: the curve then hugs the search path.
        let mut dense = vec![p0];
        let mut dense_d = vec![waypoints.d_obs[0]];
        if let Some(l) = lead {
            dense.push(l);
            dense_d.push(waypoints.d_obs[0]);
        }
        for (&p, &d) in path.points.iter().zip(&path.d_obs).skip(1) {
            dense.push(p);
            dense_d.push(d);
        }
        if is_goal && let Some(q) = dense.last_mut() {
            *q = goal;
        }
        let tries = [
            (&points, &d_obs, config.smoothing.alpha),
            (&points, &d_obs, 1.0),
            (&dense, &dense_d, 1.0),
        ];
        for (pts, d, alpha) in tries {
            if pts.len() < 2 {
                continue;
            }
            let smoothing = SmoothingConfig {
                alpha,
                ..config.smoothing
            };
            let Some(reference) = fly_curve(pts, d, &smoothing, speed, t0_s, limits) else {
                continue;
            };
            if belief.check(&reference, t0_s).is_ok() {
                return Ok(Some(Extension {
                    reference,
                    ends_at_goal: is_goal,
                }));
            }
        }
    }
    Ok(None)
}

/// `cell` when free, else the free cell of its column (same x and y) nearest to it.
fn free_in_column(grid: &VoxelGrid, cell: GridIndex) -> Option<GridIndex> {
    let nz = grid.dims()[2];
    (0..nz).find_map(|d| {
        [
            cell.k.checked_sub(d),
            cell.k.checked_add(d).filter(|&k| k < nz),
        ]
        .into_iter()
        .flatten()
        .map(|k| GridIndex::new(cell.i, cell.j, k))
        .find(|&c| !grid.is_occupied(c))
    })
}

/// Fits the curve through `points`, samples it evenly and profiles it from `speed` to rest.
fn fly_curve(
    points: &[Point3<f64>],
    d_obs: &[f64],
    smoothing: &SmoothingConfig,
    speed: f64,
    t0_s: f64,
    limits: &SpeedLimits,
) -> Option<TimedReference> {
    let curve = NurbsCurve::from_waypoints(points, d_obs, smoothing).ok()?;
    let length = curve.arc_length();
    let n = ((length / SAMPLE_SPACING_M).ceil() as usize).max(2) + 1;
    let params = curve.parameters_by_arc_length(n).ok()?;
    let samples = curve.evaluate(&params).ok()?;
    profile(&samples, speed, t0_s, limits)
}

/// A stop as soon as the limits allow along the rest of `reference` from time `t0_s`: the same
/// path, cut a little past the stopping distance and profiled to rest. `None` when the rest of
/// the path is shorter than that.
pub(super) fn brake(
    reference: &TimedReference,
    t0_s: f64,
    p0: Point3<f64>,
    v0: Vector3<f64>,
    limits: &SpeedLimits,
) -> Option<TimedReference> {
    let speed = v0.norm();
    let stop_m = speed * speed / (2.0 * std::f64::consts::FRAC_1_SQRT_2 * limits.a_max_mps2);
    let first = reference.t_s.partition_point(|&t| t <= t0_s);
    let mut points = vec![p0];
    let mut length = 0.0;
    for &p in &reference.position[first..] {
        let step = (p - points[points.len() - 1]).norm();
        if step < 1e-9 {
            continue;
        }
        length += step;
        points.push(p);
        if length > 1.2 * stop_m + SAMPLE_SPACING_M {
            break;
        }
    }
    // Even spacing for the profile.
    let polyline = resample(&points, SAMPLE_SPACING_M)?;
    profile(&polyline, speed, t0_s, limits)
}

/// `points` resampled at even arc length of at most `spacing_m`.
fn resample(points: &[Point3<f64>], spacing_m: f64) -> Option<Vec<Point3<f64>>> {
    let mut cumulative = vec![0.0];
    for w in points.windows(2) {
        cumulative.push(cumulative[cumulative.len() - 1] + (w[1] - w[0]).norm());
    }
    let total = *cumulative.last()?;
    if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let n = (total / spacing_m).ceil() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    for i in 0..n {
        let s = total * i as f64 / (n - 1) as f64;
        while seg + 2 < cumulative.len() && cumulative[seg + 1] < s {
            seg += 1;
        }
        let len = cumulative[seg + 1] - cumulative[seg];
        let f = if len > 0.0 {
            (s - cumulative[seg]) / len
        } else {
            0.0
        };
        out.push(points[seg] + (points[seg + 1] - points[seg]) * f.clamp(0.0, 1.0));
    }
    Some(out)
}
