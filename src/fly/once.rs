//! One flight: plan, turn the plan into a reference, fly it and measure it ([`fly_once`], what
//! Python's `dastar_rs.fly` runs).

use dastar_planner::PlannedPath;
use dastar_quadsim::{Flight, FlightMetrics, Reference, simulate};
use nalgebra::Point3;

use super::FlyConfig;
use super::compare::{measure_flight, reference_duration_s, trajectory_reference_along};
use crate::Result;
use crate::pipeline::{Pipeline, PipelineResult};

/// Which follower flies [`fly_once`]'s reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Follower {
    /// The paper's triplet waypoint follower (Eq. 9–10), on the raw path's nodes or on
    /// waypoints along the certified curve ([`TripletReach::waypoints_along`](super::TripletReach::waypoints_along)).
    Triplet,
    /// The trajectory follower on the time-optimal speed profile (needs the smoothed path).
    Trajectory,
}

/// The result of [`fly_once`].
#[derive(Debug, Clone)]
pub struct OneFlight {
    /// The search path.
    pub raw: PlannedPath,
    /// Every stage of the path generator, when the flight is smoothed.
    pub path: Option<PipelineResult>,
    /// The polyline the tracking error is measured against: the raw path's nodes, or the
    /// certified curve's samples.
    pub reference: Vec<Point3<f64>>,
    /// The flight.
    pub flight: Flight,
    /// Its metrics, with the clearance to the pipeline's obstacles judged against the UAV radius.
    pub metrics: FlightMetrics,
    /// The simulation's time limit, s (see [`FlyConfig::time_limit_factor`]).
    pub time_limit_s: f64,
}

/// Plans from `start` to `goal` with `pipeline` and flies the result once: with `smooth`, the
/// certified curve ([`Pipeline::run`]) under `follower`; without, every node of the search path
/// as a triplet waypoint (the paper's "Original A\*" flight, by the pipeline's own planner,
/// [`Pipeline::plan`]). `config` gives the simulation, the triplet follower's waypoint spacing and reach,
/// and the time limit; its `pipeline` field is not used (the pipeline has its own).
///
/// ```
/// use dastar::fly::{FlyConfig, Follower, fly_once};
/// use dastar::pipeline::{Pipeline, PipelineConfig};
/// use dastar::prelude::*;
///
/// let scene = Scene::random_urban(&UrbanSceneConfig::default(), 0)?;
/// let ends = UrbanSceneConfig::default();
/// let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default())?;
/// let flown = fly_once(&mut pipeline, ends.start, ends.goal, true, Follower::Trajectory,
///     &FlyConfig::default())?;
/// assert_eq!(flown.flight.outcome, Outcome::Reached);
/// assert!(flown.metrics.min_clearance_m.unwrap() >= 0.5);
/// # Ok::<(), dastar::Error>(())
/// ```
///
/// # Errors
/// As [`Pipeline::run`] (or the search, without `smooth`); [`crate::Error::InvalidConfig`] for
/// `Follower::Trajectory` without `smooth`; [`crate::Error::Sim`] when the simulation or the
/// metrics reject the reference.
pub fn fly_once(
    pipeline: &mut Pipeline,
    start: Point3<f64>,
    goal: Point3<f64>,
    smooth: bool,
    follower: Follower,
    config: &FlyConfig,
) -> Result<OneFlight> {
    let radius = pipeline.config().uav_radius_m;
    let reach = config.triplet_reach;
    let r_reach = config.sim.triplet.r_reach_m;
    let (raw, path, reference, polyline) = if smooth {
        let result = pipeline.run(start, goal)?;
        let world = pipeline.world();
        let reference = match follower {
            Follower::Trajectory => Reference::Timed(trajectory_reference_along(
                &result.curve,
                &result.trajectory,
            )?),
            Follower::Triplet => reach.reference(
                reach.waypoints_along(&result.samples, config.waypoint_spacing_m, world, radius),
                world,
                radius,
                r_reach,
            ),
        };
        let polyline = result.samples.clone();
        (result.raw.clone(), Some(result), reference, polyline)
    } else {
        if follower == Follower::Trajectory {
            return Err(crate::Error::InvalidConfig {
                field: "follower",
                reason: "the trajectory follower needs the smoothed path (the raw path has no \
                         speed profile); choose the triplet follower or smooth"
                    .to_owned(),
            });
        }
        let raw = pipeline.plan(start, goal)?;
        let reference = reach.reference(raw.points.clone(), pipeline.world(), radius, r_reach);
        let polyline = raw.points.clone();
        (raw, None, reference, polyline)
    };
    let mut sim = config.sim;
    sim.max_time_s = config.time_limit_s(reference_duration_s(&reference, &sim));
    let flight = simulate(&reference, &sim)?;
    let metrics = measure_flight(&flight, &polyline, pipeline.world(), radius)?;
    Ok(OneFlight {
        raw,
        path,
        reference: polyline,
        flight,
        metrics,
        time_limit_s: sim.max_time_s,
    })
}
