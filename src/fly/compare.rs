//! Planning the four variants, flying them and measuring the flights.

use std::time::Instant;

use dastar_grid::{Aabb, ObstacleWorld, Scene, VoxelGrid};
use dastar_nurbs::{NurbsCurve, Trajectory};
use dastar_planner::{Heuristic, PlannedPath, PlannerConfig};
use dastar_quadsim::{Flight, FlightMetrics, Reference, SimConfig, TimedReference, simulate};
use nalgebra::Point3;

use super::{Comparison, FailedVariant, FlyConfig, FlyRow, Variant};
use crate::pipeline::{CertifiedPath, Pipeline, PipelineResult};
#[cfg(doc)]
use crate::plot::plot_run;
use crate::{Error, Result};

/// Points every `spacing_m` of arc length along the polyline `points`, always keeping the first
/// and the last point (linear interpolation between the given points).
///
/// Returns `points` unchanged when it has fewer than two points, or when `spacing_m` is not
/// positive, not finite, or below 1e-12 of the polyline's length.
pub fn resample_polyline(points: &[Point3<f64>], spacing_m: f64) -> Vec<Point3<f64>> {
    let (Some(&first), Some(&last)) = (points.first(), points.last()) else {
        return Vec::new();
    };
    let total: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    // A spacing so small that adding it no longer moves the arc length would never finish.
    if points.len() < 2 || !(spacing_m.is_finite() && spacing_m > total * 1e-12) {
        return points.to_vec();
    }
    let mut out = vec![first];
    let mut next = spacing_m; // arc length of the next output point
    let mut walked = 0.0;
    for w in points.windows(2) {
        let seg = (w[1] - w[0]).norm();
        while seg > 0.0 && walked + seg >= next {
            let t = (next - walked) / seg;
            out.push(w[0] + (w[1] - w[0]) * t);
            next += spacing_m;
        }
        walked += seg;
    }
    // Do not leave a sliver before the goal: replace a last point closer than half a spacing.
    if out.len() > 1
        && out
            .last()
            .is_some_and(|p| (last - p).norm() < 0.5 * spacing_m)
    {
        out.pop();
    }
    if out.last().is_none_or(|p| (last - p).norm() > 0.0) {
        out.push(last);
    }
    out
}

/// Points of `points` (a dense polyline, such as a certified curve's samples) at most
/// `spacing_m` of arc length apart, chosen greedily so that each chord between two chosen points
/// passes within `tolerance_m(p)` of every point `p` it skips; always the first and the last.
///
/// The triplet follower flies from chord to chord: 1 m chords across a tight bend of the
/// curve would cut its corner by far more than the curve's certified clearance allows.
pub fn resample_polyline_within(
    points: &[Point3<f64>],
    spacing_m: f64,
    tolerance_m: impl Fn(&Point3<f64>) -> f64,
) -> Vec<Point3<f64>> {
    let (Some(&first), Some(&last)) = (points.first(), points.last()) else {
        return Vec::new();
    };
    let mut out = vec![first];
    let mut from = 0;
    while from + 1 < points.len() {
        let mut to = from + 1;
        let mut walked = (points[to] - points[from]).norm();
        while to + 1 < points.len() {
            let step = (points[to + 1] - points[to]).norm();
            let (a, b) = (points[from], points[to + 1]);
            let within = points[from + 1..=to]
                .iter()
                .all(|p| point_segment_distance(*p, a, b) <= tolerance_m(p));
            if walked + step > spacing_m || !within {
                break;
            }
            walked += step;
            to += 1;
        }
        out.push(points[to]);
        from = to;
    }
    if out.last() != Some(&last) {
        out.push(last);
    }
    out.dedup();
    out
}

/// Eq. 9 aims at the midpoint of the current and next waypoints, and the follower advances
/// near it, so it flies from chord midpoint to chord midpoint: past waypoint `k` it passes
/// `d_k / 2` inside it, `d_k` being the distance from `w_k` to the chord `w_(k−1) w_(k+1)`.
/// Where that exceeds a tenth of the least slack of the samples from `w_(k−1)` to `w_(k+1)`
/// (the stretch the cut crosses: at a building's corner the waypoint itself can have three
/// times the room of the curve between it and its neighbour), the sample points halfway along
/// both neighbouring chords are added, until none does or the chords hold no more samples.
pub(super) fn refine_corners(
    samples: &[Point3<f64>],
    waypoints: Vec<Point3<f64>>,
    slack: impl Fn(&Point3<f64>) -> f64,
) -> Vec<Point3<f64>> {
    // Work on sample indices (every waypoint is a sample).
    let mut index: Vec<usize> = Vec::with_capacity(waypoints.len());
    let mut next = 0;
    for w in &waypoints {
        while next < samples.len() && samples[next] != *w {
            next += 1;
        }
        if next == samples.len() {
            return waypoints; // not a subset of the samples: leave as is
        }
        index.push(next);
    }
    for _ in 0..32 {
        let mut insert = Vec::new();
        for k in 1..index.len().saturating_sub(1) {
            let (a, w, b) = (
                samples[index[k - 1]],
                samples[index[k]],
                samples[index[k + 1]],
            );
            let cut = 0.5 * point_segment_distance(w, a, b);
            // The cut crosses the stretch between the neighbours, not the waypoint alone: judge
            // it by the least slack of that stretch's samples.
            let room = samples[index[k - 1]..=index[k + 1]]
                .iter()
                .map(&slack)
                .fold(f64::INFINITY, f64::min);
            if cut > 0.1 * room {
                for (lo, hi) in [(index[k - 1], index[k]), (index[k], index[k + 1])] {
                    if hi > lo + 1 {
                        insert.push(lo + (hi - lo) / 2);
                    }
                }
            }
        }
        if insert.is_empty() {
            break;
        }
        index.extend(insert);
        index.sort_unstable();
        index.dedup();
    }
    index.into_iter().map(|i| samples[i]).collect()
}

fn point_segment_distance(p: Point3<f64>, a: Point3<f64>, b: Point3<f64>) -> f64 {
    let ab = b - a;
    let len_sq = ab.norm_squared();
    let t = if len_sq > 0.0 {
        ((p - a).dot(&ab) / len_sq).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t - p).norm()
}

/// The time-optimal profile as the trajectory follower's reference.
///
/// # Errors
/// As [`TimedReference::new`] (for example a profile whose arrays differ in length).
pub fn trajectory_reference(trajectory: &Trajectory) -> Result<TimedReference> {
    Ok(TimedReference::new(
        trajectory.t_s.clone(),
        trajectory.position.clone(),
        trajectory.velocity.clone(),
    )?)
}

/// How far the triplet follower's chords may stray from the curve samples they replace, m
/// ([`resample_polyline_within`]).
pub const CHORD_TOLERANCE_M: f64 = 0.02;

/// Arc-length step of the trajectory follower's reference along the curve, m.
pub const REFERENCE_STEP_M: f64 = 0.05;

/// The time-optimal profile as the trajectory follower's reference, resampled every
/// [`REFERENCE_STEP_M`] along `curve` ([`Trajectory::resample_along`]) so the follower tracks
/// the curve, not the chords between the profile's grid points.
///
/// # Errors
/// As [`Trajectory::resample_along`] and [`TimedReference::new`].
pub fn trajectory_reference_along(
    curve: &NurbsCurve,
    trajectory: &Trajectory,
) -> Result<TimedReference> {
    trajectory_reference(&trajectory.resample_along(curve, REFERENCE_STEP_M)?)
}

/// How long `reference` takes by its own account, s: a timed reference's duration; for
/// waypoints, the time to cover each leg at the speed the triplet follower allows on it (the
/// smallest of its `v_max`, the leg's slack speed limit if any, and `Kp_pos` times the leg's
/// length, the command Eq. 10 gives when aiming a leg ahead).
pub fn reference_duration_s(reference: &Reference, sim: &SimConfig) -> f64 {
    let legs = |waypoints: &[Point3<f64>], limits: Option<&[f64]>| {
        waypoints
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let d = (w[1] - w[0]).norm();
                let limit = limits
                    .and_then(|l| l.get(i))
                    .copied()
                    .unwrap_or(f64::INFINITY);
                let v = sim.triplet.v_max_mps.min(limit).min(sim.triplet.kp_pos * d);
                if v > 0.0 { d / v } else { 0.0 }
            })
            .sum()
    };
    match reference {
        Reference::Timed(t) => t.duration_s(),
        Reference::Waypoints(w) => legs(w, None),
        Reference::WaypointsWithReach {
            waypoints,
            speed_mps,
            ..
        } => legs(waypoints, speed_mps.as_deref()),
    }
}

/// Flies `reference` and measures it against `polyline`, with the exact clearance to `world`
/// judged against `uav_radius_m`. The time limit is the larger of `config.sim.max_time_s` and
/// `config.time_limit_factor` times the reference's own duration.
fn fly_row(
    variant: Variant,
    reference: &Reference,
    polyline: Vec<Point3<f64>>,
    plan_length_m: f64,
    world: &ObstacleWorld,
    config: &FlyConfig,
) -> Result<FlyRow> {
    let mut sim = config.sim;
    sim.max_time_s = config.time_limit_s(reference_duration_s(reference, &sim));
    let uav_radius_m = config.pipeline.uav_radius_m;
    let flight = simulate(reference, &sim)?;
    let metrics = measure_flight(&flight, &polyline, world, uav_radius_m)?;
    let (waypoints, profile_duration_s) = match reference {
        Reference::Waypoints(w) | Reference::WaypointsWithReach { waypoints: w, .. } => {
            (w.clone(), None)
        }
        Reference::Timed(t) => (Vec::new(), Some(t.duration_s())),
    };
    Ok(FlyRow {
        variant,
        metrics,
        outcome: flight.outcome,
        reference: polyline,
        waypoints,
        plan_length_m,
        profile_duration_s,
        time_limit_s: sim.max_time_s,
        flight,
    })
}

/// The metrics of `flight` against `polyline`, with the exact clearance from every logged state
/// to `world`'s boxes judged against `uav_radius_m`
/// ([`FlightMetrics::compute_with_radius`]).
///
/// # Errors
/// As [`FlightMetrics::compute_with_radius`].
pub fn measure_flight(
    flight: &Flight,
    polyline: &[Point3<f64>],
    world: &ObstacleWorld,
    uav_radius_m: f64,
) -> Result<FlightMetrics> {
    let clearance = |p: Point3<f64>| world.distance_to_nearest(&p).map_or(f64::INFINITY, |d| d.0);
    Ok(FlightMetrics::compute_with_radius(
        flight,
        polyline,
        Some(&clearance),
        uav_radius_m,
    )?)
}

/// Plans, smooths and flies the four [`Variant`]s from `start` to `goal` in `scene`.
///
/// The scene is voxelized at `config.pipeline.resolution_m` and grown by the safety zone for the
/// searches ([`Pipeline::from_scene`]); clearances are measured to the scene's boxes themselves.
///
/// # Errors
/// The errors of [`FlyConfig::validate`] and [`Pipeline::from_scene`]; [`Error::Plan`] when
/// the Original A\* row cannot be planned (a start outside the map or inside an obstacle or its
/// safety zone, a goal cut off from it). Any other variant that fails is recorded in
/// [`Comparison::failed`].
pub fn fly_comparison(
    scene: &Scene,
    start: Point3<f64>,
    goal: Point3<f64>,
    config: &FlyConfig,
) -> Result<Comparison> {
    config.validate()?;
    let pipeline = Pipeline::from_scene(scene, config.pipeline)?;
    compare(pipeline, *scene.bounds(), start, goal, config)
}

/// As [`fly_comparison`], on a voxel grid of *raw* occupancy (obstacles only, no safety zone:
/// [`Pipeline::from_grid`] adds it), for example a `MovingAI` map read with
/// [`read_3dmap`](dastar_grid::read_3dmap). The grid keeps its own resolution
/// (`config.pipeline.resolution_m` is not used). Clearances are exact distances to the
/// occupied cells, merged into boxes ([`ObstacleWorld::from_grid`]); those boxes and the grid's
/// bounds are what [`Comparison::write_mcap`] and [`plot_run`] draw.
///
/// ```
/// use dastar::fly::{FlyConfig, Variant, fly_comparison_on_grid};
/// use dastar::prelude::*;
///
/// // 24 × 12 × 6 m of 1 m cells with a wall across x = 12 that leaves a gap at y ≥ 8.
/// let mut grid = VoxelGrid::new([24, 12, 6], 1.0, Point3::origin())?;
/// for j in 0..8 {
///     for k in 0..6 {
///         grid.set(GridIndex::new(12, j, k), true)?;
///     }
/// }
/// let (start, goal) = (Point3::new(2.5, 2.5, 2.5), Point3::new(21.5, 2.5, 2.5));
/// let comparison = fly_comparison_on_grid(&grid, start, goal, &FlyConfig::default())?;
/// assert_eq!(comparison.obstacles.len(), 1, "the wall's 48 cells merge into one box");
/// assert!(comparison.failed.is_empty());
/// let dastar = comparison.row(Variant::DaStarTrajectory).unwrap();
/// assert_eq!(dastar.outcome, Outcome::Reached);
/// // Around the wall, never through it: the UAV keeps its 0.5 m radius from the wall.
/// assert!(dastar.metrics.min_clearance_m.unwrap() >= 0.5);
/// # Ok::<(), dastar::Error>(())
/// ```
///
/// # Errors
/// As [`fly_comparison`]; [`Error::Grid`] when the grid holds more boxes than an
/// [`ObstacleWorld`] can.
pub fn fly_comparison_on_grid(
    grid: &VoxelGrid,
    start: Point3<f64>,
    goal: Point3<f64>,
    config: &FlyConfig,
) -> Result<Comparison> {
    config.validate()?;
    let pipeline = Pipeline::from_grid(grid, config.pipeline)?;
    fly_comparison_with(pipeline, start, goal, config)
}

/// As [`fly_comparison_on_grid`], with a pipeline the caller built: for example one with a
/// penalty layer ([`Pipeline::with_penalty`], conditional airspace zones), which every row's
/// search then costs, the A\* rows' as well as DA\*'s. `config.pipeline` is not used (the
/// pipeline has its own); the bounds drawn are the pipeline's grid's.
///
/// # Errors
/// As [`fly_comparison`].
pub fn fly_comparison_with(
    pipeline: Pipeline,
    start: Point3<f64>,
    goal: Point3<f64>,
    config: &FlyConfig,
) -> Result<Comparison> {
    config.validate()?;
    let grid = pipeline.grid();
    let bounds = Aabb::new(grid.origin(), grid.max_corner())?;
    compare(pipeline, bounds, start, goal, config)
}

/// The four rows on one map: `pipeline` holds the inflated grid every search runs on and the
/// raw obstacles every curve is certified and every clearance measured against.
///
/// Row 1 is planned first: when even it fails (a start or goal outside the map, in the safety
/// zone, or cut off from each other) there is nothing to compare and that is the error. Any
/// other variant's failure is recorded in [`Comparison::failed`] and the rest still fly.
fn compare(
    mut pipeline: Pipeline,
    bounds: Aabb,
    start: Point3<f64>,
    goal: Point3<f64>,
    config: &FlyConfig,
) -> Result<Comparison> {
    // Row 1: the paper's A* (Euclidean heuristic, otherwise the same search) on the same grid.
    let astar_config = PlannerConfig {
        heuristic: Heuristic::Euclidean,
        // Exact, whatever weight the DA* rows search with.
        weight: 1.0,
        ..pipeline.config().planner
    };
    let astar_raw = pipeline
        .planner_like(astar_config)?
        .plan_world(start, goal)?;

    // Rows 3–4: the full DA* pipeline.
    let dastar = pipeline.run(start, goal);

    // Row 2: octile A* on the same grid through the same smoothing. `smooth_path` uses only the
    // pipeline's simplify, smoothing and certification settings, so this equals a second
    // pipeline with the octile planner, without inflating and merging the map again.
    let astar_smoothed = (|| {
        let clock = Instant::now();
        let octile_raw = pipeline
            .planner_like(PlannerConfig::default())?
            .plan_world(start, goal)?;
        let octile_plan = clock.elapsed();
        let mut smoothed = pipeline.smooth_path(octile_raw)?;
        smoothed.timings.plan = octile_plan;
        Ok::<_, Error>(smoothed)
    })();

    let world = pipeline.world();
    let (rows, failed) = fly_variants(
        &astar_raw,
        astar_smoothed.as_ref(),
        dastar.as_ref(),
        world,
        config,
    );
    Ok(Comparison {
        astar_raw,
        astar_smoothed: astar_smoothed.ok(),
        dastar: dastar.ok(),
        rows,
        failed,
        obstacles: world.boxes().to_vec(),
        movers: world.movers().to_vec(),
        bounds,
    })
}

/// Flies every variant whose plan was built; a plan's error, or the flight's, becomes the
/// variant's [`FailedVariant`].
fn fly_variants(
    astar_raw: &PlannedPath,
    astar_smoothed: std::result::Result<&CertifiedPath, &Error>,
    dastar: std::result::Result<&PipelineResult, &Error>,
    world: &ObstacleWorld,
    config: &FlyConfig,
) -> (Vec<FlyRow>, Vec<FailedVariant>) {
    let spacing = config.waypoint_spacing_m;
    let radius = config.pipeline.uav_radius_m;
    let triplet = |samples: &[Point3<f64>]| {
        config.triplet_reach.reference(
            config
                .triplet_reach
                .waypoints_along(samples, spacing, world, radius),
            world,
            radius,
            config.sim.triplet.r_reach_m,
        )
    };
    let mut rows = Vec::with_capacity(Variant::ALL.len());
    let mut failed = Vec::new();
    // A row, or the one-line reason it could not be built or flown.
    let mut record = |variant: Variant, row: std::result::Result<FlyRow, String>| match row {
        Ok(row) => rows.push(row),
        Err(reason) => failed.push(FailedVariant { variant, reason }),
    };
    record(
        Variant::OriginalAStar,
        fly_row(
            Variant::OriginalAStar,
            &config.triplet_reach.reference(
                astar_raw.points.clone(),
                world,
                radius,
                config.sim.triplet.r_reach_m,
            ),
            astar_raw.points.clone(),
            astar_raw.length_m,
            world,
            config,
        )
        .map_err(|e| e.to_string()),
    );
    // A smoothed reference flown by the triplet follower through waypoints along its samples.
    let fly_triplet = |variant: Variant, samples: std::result::Result<&[Point3<f64>], String>| {
        samples.and_then(|samples| {
            fly_row(
                variant,
                &triplet(samples),
                samples.to_vec(),
                polyline_length(samples),
                world,
                config,
            )
            .map_err(|e| e.to_string())
        })
    };
    record(
        Variant::AStarSmoothed,
        fly_triplet(
            Variant::AStarSmoothed,
            astar_smoothed
                .map(|path| path.samples.as_slice())
                .map_err(ToString::to_string),
        ),
    );
    record(
        Variant::DaStarTriplet,
        fly_triplet(
            Variant::DaStarTriplet,
            dastar
                .map(|path| path.samples.as_slice())
                .map_err(ToString::to_string),
        ),
    );
    record(
        Variant::DaStarTrajectory,
        dastar
            .as_ref()
            .map_err(ToString::to_string)
            .and_then(|path| {
                let reference = trajectory_reference_along(&path.curve, &path.trajectory)
                    .map_err(|e| e.to_string())?;
                fly_row(
                    Variant::DaStarTrajectory,
                    &Reference::Timed(reference),
                    path.samples.clone(),
                    polyline_length(&path.samples),
                    world,
                    config,
                )
                .map_err(|e| e.to_string())
            }),
    );
    (rows, failed)
}

fn polyline_length(points: &[Point3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}
