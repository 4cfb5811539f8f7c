//! Flying into the unknown: a receding-horizon loop that senses, maps and replans as the drone
//! flies, and never commits to space it has not seen free (`docs/design.md`, decision 18).
//!
//! [`explore`] flies a simulated quadrotor from a start to a goal through a [`TrueWorld`] it
//! does not know. At every tick of the sensor (and at least at [`ExploreConfig::replan_rate_hz`]):
//!
//! 1. **Sense** from the simulated vehicle's true position (so tracking error matters), at the
//!    scan's time (movers where they are then), looking along the committed trajectory's
//!    velocity (toward the goal at rest), as on a yaw gimbal: a depth camera sees where the
//!    drone is going.
//! 2. **Map**: the returns go into an [`OccupancyMap`] (OctoMap's rules, `docs/design.md`,
//!    decision 17) up to [`ExploreConfig::map_range_m`] (or the sensor's range, if shorter:
//!    a ray without a return clears up to it), every ray traversed and each cell updated once
//!    per scan (OctoMap's `insertPointCloud` without `discretize`: one ray per end cell would
//!    leave the cells around the sensor unknown when most rays end on a few cells close
//!    ahead, and the vehicle could not move off). A return in a cell the map had seen free
//!    four times or more in a row (log-odds at most `logit(0.2)`) is a moving obstacle's
//!    ([`safety::MoverReturn`]).
//! 3. **Layers**: a [`LivePlanner`] on the belief with unknown space free takes the scanned box
//!    (`docs/design.md`, decision 19).
//! 4. **Check**: the committed trajectory is checked against the new belief
//!    ([`safety::Belief::check`]); if it fails, this replan is [`ReplanReason::Invalidated`].
//! 5. **Global route**: Density-A* on the belief from the committed trajectory's point now to
//!    the goal, unknown space optimistic (free). No route means the goal is enclosed.
//! 6. **Commit**: in a window of [`ExploreConfig::horizon_m`] around that point, with unknown
//!    space *occupied*, a path toward the goal or the farthest point of the route inside the
//!    window, then the path generator's stages: simplification, the NURBS fit (its first leg
//!    along the current velocity, so the reference's velocity is continuous), a speed profile
//!    from the current speed to rest, and the dense certificate: every ball of the keep-out
//!    distance ([`ExploreConfig::keep_out_m`]) along it reaches only known-free cells,
//!    including its stop at the end, and it keeps a margin growing at
//!    [`ExploreConfig::mover_speed_mps`] (for at most [`ExploreConfig::mover_horizon_s`]) from
//!    every mover's return. Nearer route points are tried when one fails.
//! 7. When nothing passes, the committed trajectory flies on to its stop (or, when it was
//!    invalidated, a stop as soon as the limits allow along it), and once the drone rests there
//!    the loop holds with the reason ([`HoldReason`]).
//!
//! The quadrotor model, the trajectory follower and the velocity PID of [`crate::quadsim`] fly
//! the committed trajectory between ticks, with wind and gusts if configured. Planning takes no
//! simulated time: a replan's trajectory starts at the scan's time; its wall time is recorded.
//!
//! The cells within the keep-out distance of the start are taken as free until the map sees
//! them occupied: the vehicle sits in them, and a sensor cannot see straight up or down.
//!
//! ```
//! use dastar::grid::{Aabb, Scene};
//! use dastar::nalgebra::Point3;
//! use dastar::nurbs::SpeedLimits;
//! use dastar::online::{ExploreConfig, ExploreOutcome, ExploreSensor, TrueWorld, explore};
//!
//! // A 40 × 20 × 6 m street with a wall across half of it.
//! let bounds = Aabb::new(Point3::origin(), Point3::new(40.0, 20.0, 6.0))?;
//! let wall = Aabb::new(Point3::new(20.0, 0.0, 0.0), Point3::new(21.0, 12.0, 6.0))?;
//! let world = TrueWorld::from_scene(&Scene::new(bounds, vec![wall])?, 1.0)?;
//! let (start, goal) = (Point3::new(5.5, 5.5, 3.5), Point3::new(35.5, 5.5, 3.5));
//! let config = ExploreConfig { horizon_m: 12.0, ..ExploreConfig::default() };
//! let result = explore(&world, start, goal, &ExploreSensor::default_lidar()?, &SpeedLimits::default(), &config)?;
//! assert_eq!(result.outcome, ExploreOutcome::Reached);
//! // It went round the wall and never came within the UAV radius of it.
//! assert!(result.metrics.min_clearance_m > 0.5);
//! assert!(result.metrics.distance_m > 30.0);
//! # Ok::<(), dastar::Error>(())
//! ```

mod config;
mod local;
mod log;
mod metrics;
mod profile;
mod result;
pub mod safety;
mod sim;
mod world;

#[cfg(test)]
mod tests;

use std::collections::HashSet;
use std::time::Instant;

use nalgebra::{Point3, Vector3};

pub use config::{ExploreConfig, ExploreSensor};
pub use log::{
    ExploreLog, ExploreLogOptions, TOPIC_COMMITTED, TOPIC_ROUTE, TOPIC_SCAN, plot_explore,
};
pub use result::{
    Commit, ExploreMetrics, ExploreOutcome, ExploreResult, HoldReason, ReplanLatency, ReplanReason,
    ReplanRecord,
};
pub use world::TrueWorld;

use crate::grid::occupancy::{OccupancyMap, SensorModel};
use crate::grid::{CellBox, GridIndex, UnknownSpace, VoxelGrid};
use crate::nurbs::SpeedLimits;
use crate::planner::{LivePlanner, PlanError};
use crate::quadsim::{Scan, SensorPose, TimedReference};
use crate::sensing::IndexedGrid;
use crate::{Error, Result};
use safety::{Belief, MoverReturn};

/// Log-odds at or below which a cell counts as seen free again and again: `logit(0.2)`.
const STRONGLY_FREE_LOG_ODDS: f32 = -1.386_294_4;

/// How close to a cell face a return counts as lying on it, m.
const FACE_TOLERANCE_M: f64 = 1e-6;

/// Speed under which the vehicle counts as at rest, m/s.
const REST_SPEED_MPS: f64 = 0.5;

/// Flies from `start` to `goal` through `world`, seeing it only through `sensor` (see the
/// [module docs](self)).
///
/// # Errors
/// As [`ExploreConfig::validate`]; [`Error::InvalidConfig`] when `start` or `goal` is not
/// finite or not inside the world's grid, or `start` lies in an occupied cell of it; then the sensor's, map's, planner's and simulation's
/// errors (none for valid input).
pub fn explore(
    world: &TrueWorld,
    start: Point3<f64>,
    goal: Point3<f64>,
    sensor: &ExploreSensor,
    limits: &SpeedLimits,
    config: &ExploreConfig,
) -> Result<ExploreResult> {
    explore_observed(world, start, goal, sensor, limits, config, |_, _| {})
}

/// [`explore`], calling `observe` after every replan with its record and the belief it was
/// planned on (the start cells and mover returns included), for checks and logging.
///
/// # Errors
/// As [`explore`].
pub fn explore_observed(
    world: &TrueWorld,
    start: Point3<f64>,
    goal: Point3<f64>,
    sensor: &ExploreSensor,
    limits: &SpeedLimits,
    config: &ExploreConfig,
    mut observe: impl FnMut(&ReplanRecord, &Belief<'_>),
) -> Result<ExploreResult> {
    explore_watched(world, start, goal, sensor, limits, config, |o| {
        observe(o.record, o.belief);
    })
}

/// What [`explore_watched`] shows its observer after every replan: the record, the belief it
/// was planned on, the global route and the scan of that tick.
pub struct Observation<'a> {
    /// The replan.
    pub record: &'a ReplanRecord,
    /// The belief it was planned on.
    pub belief: &'a Belief<'a>,
    /// The global route on the belief (unknown space free), world points; empty without one.
    pub route: &'a [Point3<f64>],
    /// The sensor's pose for the scan.
    pub pose: &'a SensorPose,
    /// The scan of this tick.
    pub scan: &'a Scan,
    /// The sensor that cast it.
    pub sensor: &'a ExploreSensor,
}

impl Observation<'_> {
    /// The scan's returns as world points (rays without a return left out).
    pub fn scan_hits(&self) -> Vec<Point3<f64>> {
        let rotation = self.pose.world_from_sensor();
        self.sensor
            .directions()
            .iter()
            .zip(self.scan.ranges_m.iter().zip(&self.scan.hit))
            .filter(|(_, (_, hit))| **hit)
            .map(|(d, (r, _))| self.pose.position + rotation * d * *r)
            .collect()
    }
}

/// [`explore`], calling `observe` after every replan with an [`Observation`] (for logs such as
/// [`ExploreLog`]).
///
/// # Errors
/// As [`explore`].
#[expect(
    clippy::too_many_lines,
    reason = "the loop, one tick read top to bottom"
)]
pub fn explore_watched(
    world: &TrueWorld,
    start: Point3<f64>,
    goal: Point3<f64>,
    sensor: &ExploreSensor,
    limits: &SpeedLimits,
    config: &ExploreConfig,
    mut observe: impl FnMut(&Observation<'_>),
) -> Result<ExploreResult> {
    let wall = Instant::now();
    config.validate(limits)?;
    let truth_grid = world.grid();
    for (field, p) in [("start", start), ("goal", goal)] {
        if truth_grid.world_to_cell(p).is_err() {
            return Err(Error::InvalidConfig {
                field,
                reason: format!(
                    "({}, {}, {}) m must be finite and inside the world's grid, from {:?} to {:?}",
                    p.x,
                    p.y,
                    p.z,
                    truth_grid.origin(),
                    truth_grid.max_corner()
                ),
            });
        }
    }
    if truth_grid
        .world_to_cell(start)
        .is_ok_and(|c| truth_grid.is_occupied(c))
    {
        return Err(Error::InvalidConfig {
            field: "start",
            reason: format!(
                "({}, {}, {}) m lies in an obstacle of the true world",
                start.x, start.y, start.z
            ),
        });
    }
    let res = truth_grid.resolution_m();
    // A ray without a return clears up to the sensor's range and no further: the map's range
    // is the smaller of the two (just under the sensor's, so a ray with no return, inserted at
    // the sensor's range, clears without marking).
    let model = SensorModel {
        max_range_m: Some(config.map_range_m.min(sensor.range_m() * (1.0 - 1e-6))),
        ..SensorModel::default()
    };
    let mut map = OccupancyMap::new(truth_grid.origin(), truth_grid.max_corner(), res, model)?;
    if map.dims() != truth_grid.dims() || (map.origin() - truth_grid.origin()).norm() > 1e-9 * res {
        return Err(Error::InvalidConfig {
            field: "world",
            reason: format!(
                "the world's grid origin {:?} must lie on whole cells of {res} m from 0",
                truth_grid.origin()
            ),
        });
    }
    let empty = VoxelGrid::new(map.dims(), res, map.origin())?;
    let mut live = LivePlanner::new(&empty, config.keep_out_m(), config.planner)?;
    let truth = world::SensedTruth {
        index: IndexedGrid::new(truth_grid),
        movers: world.movers(),
    };
    let start_cells = ball_cells(&map, start, config.keep_out_m() + 0.5 * res);
    let mut vehicle = sim::Vehicle::new(start, &config.sim, config.wind)?;

    let tick_s = sensor.period_s().min(1.0 / config.replan_rate_hz);
    let replan_every_s = 1.0 / config.replan_rate_hz;
    let mut committed = TimedReference::new(vec![0.0], vec![start], vec![Vector3::zeros()])?;
    let mut ends_at_goal = false;
    let mut next_replan_s = 0.0;
    let mut movers: Vec<MoverReturn> = Vec::new();
    let mut route: Vec<Point3<f64>> = Vec::new();
    let mut replans = Vec::new();
    let mut hold: Option<HoldReason> = None;
    let mut hold_since: Option<f64> = None;
    let mut holding_s = 0.0;
    let mut keys = HashSet::new();
    let mut rays = Vec::new();
    let mut tick = 0u64;
    let outcome = loop {
        let t = tick as f64 * tick_s;
        let state = vehicle.state();
        let p = state.position_enu;
        let speed = state.velocity_enu.norm();
        if (p - goal).norm() <= config.goal_tolerance_m && speed < REST_SPEED_MPS {
            break ExploreOutcome::Reached;
        }
        if t >= config.max_time_s {
            break ExploreOutcome::TimedOut;
        }
        let mut latency = ReplanLatency::default();

        let clock = Instant::now();
        let pose = SensorPose::new(p).with_yaw(view_yaw(&committed, t, p, goal));
        let scan = sensor.scan(&truth, &pose, t)?;
        latency.sense = clock.elapsed();

        let clock = Instant::now();
        let touched = insert_scan(
            &mut map,
            sensor,
            &pose,
            &scan,
            t,
            &mut keys,
            &mut rays,
            &mut movers,
        )?;
        movers.retain(|m| t - m.t_s <= config.mover_memory_s);
        latency.map_update = clock.elapsed();

        let clock = Instant::now();
        if let Some(bx) = touched {
            live.update_from_map(&map, UnknownSpace::Free, bx)?;
        }
        latency.layer_update = clock.elapsed();

        let belief = Belief {
            map: &map,
            start_cells: &start_cells,
            movers: &movers,
            keep_out_m: config.keep_out_m(),
            mover_speed_mps: config.mover_speed_mps,
            mover_horizon_s: config.mover_horizon_s,
        };
        let invalid = belief.check(&committed, t).is_err();
        if invalid || t + 1e-9 >= next_replan_s {
            while next_replan_s <= t + 1e-9 {
                next_replan_s += replan_every_s;
            }
            let reason = if invalid {
                ReplanReason::Invalidated
            } else {
                ReplanReason::Periodic
            };
            let sample = committed.sample(t, &mut 0);
            let (p0, v0) = (sample.position, sample.velocity);
            let mut commit = Commit::Kept;
            if invalid || !ends_at_goal {
                let clock = Instant::now();
                let found = global_route(&mut live, p0, goal);
                latency.global_search = clock.elapsed();
                let clock = Instant::now();
                let extension = match found {
                    Ok(points) => {
                        route = points;
                        hold = None;
                        local::extend(&belief, p0, v0, t, &route, goal, config, limits)?
                    }
                    Err(reason) => {
                        route.clear();
                        hold = Some(reason);
                        None
                    }
                };
                commit = if let Some(ext) = extension {
                    committed = ext.reference;
                    ends_at_goal = ext.ends_at_goal;
                    hold = None;
                    Commit::Extended
                } else {
                    hold = hold.or(Some(HoldReason::NoSafeExtension));
                    if invalid {
                        match local::brake(&committed, t, p0, v0, limits) {
                            Some(stop) if belief.check(&stop, t).is_ok() => {
                                committed = stop;
                                ends_at_goal = false;
                                Commit::Braked
                            }
                            _ => Commit::Unsafe,
                        }
                    } else {
                        Commit::Unchanged
                    }
                };
                latency.path_generator = clock.elapsed();
            }
            let record = ReplanRecord {
                t_s: t,
                reason,
                commit,
                hold,
                latency,
                committed: committed.clone(),
                route_length_m: route.windows(2).map(|w| (w[1] - w[0]).norm()).sum(),
                observed_cells: map.observed_cells(),
            };
            observe(&Observation {
                record: &record,
                belief: &belief,
                route: &route,
                pose: &pose,
                scan: &scan,
                sensor,
            });
            replans.push(record);
        }

        let end_s = committed.t_s[committed.t_s.len() - 1];
        let at_stop = t >= end_s && speed < REST_SPEED_MPS;
        if at_stop && !ends_at_goal {
            holding_s += tick_s;
        }
        match hold {
            Some(reason) if at_stop => {
                let since = *hold_since.get_or_insert(t);
                let patient = matches!(reason, HoldReason::NoSafeExtension);
                if !patient || t - since >= config.hold_patience_s {
                    break ExploreOutcome::Held(reason);
                }
            }
            _ => hold_since = None,
        }
        tick += 1;
        vehicle.fly_until(&committed, tick as f64 * tick_s)?;
    };
    vehicle.finish();
    let flight_time_s = vehicle.time_s();
    let optimum = if config.compute_optimum {
        metrics::optimum(world, start, goal, config)
    } else {
        None
    };
    let flight = metrics::flight(&vehicle, outcome);
    let mut metrics = metrics::measure(world, &flight)?;
    let (optimum_length_m, optimum_path) = optimum.unzip();
    metrics.optimum_length_m = optimum_length_m;
    metrics.holding_s = holding_s;
    metrics.flight_time_s = flight_time_s;
    metrics.wall_s = wall.elapsed().as_secs_f64();
    Ok(ExploreResult {
        outcome,
        flight,
        replans,
        belief: map,
        metrics,
        optimum_path: optimum_path.unwrap_or_default(),
    })
}

/// Where the sensor looks (a yaw gimbal): along the committed trajectory's velocity at `t_s`,
/// or toward the goal while it is at rest.
fn view_yaw(committed: &TimedReference, t_s: f64, p: Point3<f64>, goal: Point3<f64>) -> f64 {
    let v = committed.sample(t_s, &mut 0).velocity;
    let d = if v.xy().norm() > 0.1 { v } else { goal - p };
    d.y.atan2(d.x)
}

/// The global route from `p0` to `goal` on the belief with unknown space free, as world points;
/// from the nearest free cell around `p0` when its own cell is in the safety zone.
fn global_route(
    live: &mut LivePlanner,
    p0: Point3<f64>,
    goal: Point3<f64>,
) -> std::result::Result<Vec<Point3<f64>>, HoldReason> {
    let grid = live.planner().grid();
    let (Ok(start), Ok(end)) = (grid.world_to_cell(p0), grid.world_to_cell(goal)) else {
        return Err(HoldReason::GoalEnclosed);
    };
    if grid.is_occupied(end) {
        return Err(HoldReason::GoalEnclosed);
    }
    let start = nearest_free(grid, start).ok_or(HoldReason::NoSafeExtension)?;
    match live.plan(start, end) {
        Ok(path) => Ok(path.points),
        Err(PlanError::BudgetExhausted { .. }) => Err(HoldReason::NoRouteWithinBudget),
        Err(_) => Err(HoldReason::GoalEnclosed),
    }
}

/// `cell` when free, else the nearest free cell within two cells of it.
fn nearest_free(grid: &VoxelGrid, cell: GridIndex) -> Option<GridIndex> {
    if !grid.is_occupied(cell) {
        return Some(cell);
    }
    let c = cell.to_array().map(i64::from);
    let dims = grid.dims().map(i64::from);
    let mut best: Option<(i64, GridIndex)> = None;
    for dk in -2i64..=2 {
        for dj in -2i64..=2 {
            for di in -2i64..=2 {
                let n = [c[0] + di, c[1] + dj, c[2] + dk];
                if (0..3).any(|a| n[a] < 0 || n[a] >= dims[a]) {
                    continue;
                }
                let g = GridIndex::new(n[0] as u32, n[1] as u32, n[2] as u32);
                let d = di * di + dj * dj + dk * dk;
                if !grid.is_occupied(g) && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, g));
                }
            }
        }
    }
    best.map(|(_, g)| g)
}

/// The map's cells the open ball of `radius_m` around `p` reaches.
fn ball_cells(map: &OccupancyMap, p: Point3<f64>, radius_m: f64) -> Vec<GridIndex> {
    let res = map.resolution_m();
    let o = map.origin();
    let dims = map.dims();
    let lo = [0, 1, 2].map(|a| ((p[a] - radius_m - o[a]) / res).floor().max(0.0) as u32);
    let hi = [0, 1, 2]
        .map(|a| (((p[a] + radius_m - o[a]) / res).floor().max(0.0) as u32).min(dims[a] - 1));
    let mut cells = Vec::new();
    for k in lo[2]..=hi[2] {
        for j in lo[1]..=hi[1] {
            for i in lo[0]..=hi[0] {
                let c = [i, j, k];
                let d2: f64 = (0..3)
                    .map(|a| {
                        let min = o[a] + f64::from(c[a]) * res;
                        let d = (min - p[a]).max(p[a] - (min + res)).max(0.0);
                        d * d
                    })
                    .sum();
                if d2 < radius_m * radius_m {
                    cells.push(GridIndex::new(i, j, k));
                }
            }
        }
    }
    cells
}

/// The cell a return belongs to.
#[derive(Debug, PartialEq)]
enum ReturnCell {
    /// This cell of the map.
    Inside(GridIndex),
    /// Past the map's bounds.
    Outside,
    /// On a cell edge or corner, or on a face the ray runs along: any of the cells meeting there
    /// may be the one the ray met.
    OnEdge,
}

/// The cell a return at `point`, met along `direction`, belongs to: the one holding it, or, when
/// it lies on a cell face (as returns from voxel worlds do), the one across the face in the
/// ray's direction, the obstacle's and not the free one the ray came through.
fn return_cell(map: &OccupancyMap, point: &Point3<f64>, direction: &Vector3<f64>) -> ReturnCell {
    let (origin, res, dims) = (map.origin(), map.resolution_m(), map.dims());
    let mut cell = [0u32; 3];
    let mut on_face = false;
    for a in 0..3 {
        let u = (point[a] - origin[a]) / res;
        if !u.is_finite() {
            return ReturnCell::Outside;
        }
        let face = round_half_away(u);
        let index = if ((u - face) * res).abs() < FACE_TOLERANCE_M {
            if on_face || direction[a] == 0.0 {
                return ReturnCell::OnEdge;
            }
            on_face = true;
            if direction[a] > 0.0 { face } else { face - 1.0 }
        } else {
            floor(u)
        };
        if !(0.0..f64::from(dims[a])).contains(&index) {
            return ReturnCell::Outside;
        }
        cell[a] = index as u32;
    }
    ReturnCell::Inside(GridIndex::from(cell))
}

/// `v.floor()` for a finite `v`, without a call to the C library's `floor`.
#[inline]
fn floor(v: f64) -> f64 {
    if v.abs() >= 4_503_599_627_370_496.0 {
        // 2^52 and beyond: already a whole number.
        return v;
    }
    let i = v as i64 as f64;
    if i > v { i - 1.0 } else { i }
}

/// `v.round()` (halves away from zero) for a finite `v`, without a call to the C library's
/// `round`: for `v ≥ 0`, `v − floor(v)` is exact (Sterbenz), so the comparison with one half is
/// too; negative values by symmetry.
#[inline]
fn round_half_away(v: f64) -> f64 {
    if v < 0.0 {
        return -round_half_away(-v);
    }
    let f = floor(v);
    if v - f >= 0.5 { f + 1.0 } else { f }
}

/// `point` moved into `cell` across a face it lies on, by at most twice the face tolerance, so
/// the map keys it to that cell.
fn into_cell(map: &OccupancyMap, cell: GridIndex, point: Point3<f64>) -> Point3<f64> {
    let (origin, res, cell) = (map.origin(), map.resolution_m(), cell.to_array());
    Point3::from(std::array::from_fn::<f64, 3, _>(|a| {
        let lo = origin[a] + f64::from(cell[a]) * res;
        point[a].clamp(lo + FACE_TOLERANCE_M, lo + res - FACE_TOLERANCE_M)
    }))
}

/// Inserts `scan` into `map` (returns beyond the map's range clearing up to it), records movers'
/// returns (one per cell), and returns the box of cells the rays crossed.
#[expect(clippy::too_many_arguments, reason = "buffers reused across scans")]
fn insert_scan(
    map: &mut OccupancyMap,
    sensor: &ExploreSensor,
    pose: &SensorPose,
    scan: &Scan,
    t_s: f64,
    keys: &mut HashSet<u64>,
    rays: &mut Vec<Point3<f64>>,
    movers: &mut Vec<MoverReturn>,
) -> Result<Option<CellBox>> {
    let range = map.model().max_range_m.unwrap_or(f64::INFINITY);
    let rotation = pose.world_from_sensor();
    let origin = pose.position;
    let dims = map.dims();
    keys.clear();
    rays.clear();
    let mut lo = [u32::MAX; 3];
    let mut hi = [0u32; 3];
    let mut grow = |c: GridIndex| {
        let c = c.to_array();
        for a in 0..3 {
            lo[a] = lo[a].min(c[a]);
            hi[a] = hi[a].max(c[a] + 1);
        }
    };
    if let Some(c) = map.cell_of(origin) {
        grow(c);
    }
    for (i, d) in sensor.directions().iter().enumerate() {
        let dir = rotation * d;
        let r = scan.ranges_m[i];
        let hit = scan.hit[i] && r <= range;
        let end = origin + dir * r.min(range);
        let cell = if hit {
            match return_cell(map, &end, &dir) {
                ReturnCell::Inside(c) => Some(c),
                ReturnCell::Outside => None,
                // Which cell the ray met is unknown: its return is left out rather than
                // marking a free cell occupied.
                ReturnCell::OnEdge => continue,
            }
        } else {
            map.cell_of(end)
        };
        let Some(cell) = cell else {
            // Past the map's bounds: the ray is clipped to them, so it stays in the box of its
            // origin and its end clamped to the map.
            rays.push(if hit {
                end
            } else {
                origin + dir * (range * 1.01)
            });
            let c = [0, 1, 2].map(|a| {
                let o = map.origin()[a];
                (((end[a] - o) / map.resolution_m()).floor().max(0.0) as u32).min(dims[a] - 1)
            });
            grow(GridIndex::from(c));
            continue;
        };
        grow(cell);
        if hit {
            let flat = (u64::from(cell.k) * u64::from(dims[1]) + u64::from(cell.j))
                * u64::from(dims[0])
                + u64::from(cell.i);
            if map
                .log_odds(cell)
                .is_some_and(|l| l <= STRONGLY_FREE_LOG_ODDS)
                && keys.insert(flat)
            {
                movers.push(MoverReturn { point: end, t_s });
            }
            rays.push(into_cell(map, cell, end));
        } else {
            rays.push(origin + dir * (range * 1.01));
        }
    }
    map.insert_scan_at(t_s, origin, rays)?;
    if lo[0] == u32::MAX {
        return Ok(None);
    }
    let bx = CellBox::new(GridIndex::from(lo), [0, 1, 2].map(|a| hi[a] - lo[a]));
    Ok(Some(bx.grown(1, dims)))
}
