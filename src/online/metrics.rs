//! The measures of an exploration against the true world.

use crate::Result;
use crate::pipeline::{Pipeline, PipelineConfig};
use crate::quadsim::{Flight, Outcome};

use super::sim::Vehicle;
use super::{ExploreConfig, ExploreMetrics, ExploreOutcome, TrueWorld};

/// The vehicle's log as a [`Flight`].
pub(super) fn flight(vehicle: &Vehicle, outcome: ExploreOutcome) -> Flight {
    let reached = outcome == ExploreOutcome::Reached;
    Flight {
        t_s: vehicle.t_log.clone(),
        states: vehicle.states.clone(),
        outcome: if reached {
            Outcome::Reached
        } else {
            Outcome::TimedOut
        },
        reach_time_s: reached.then(|| vehicle.time_s()),
        dt_s: vehicle.dt_s(),
        steps: vehicle.steps(),
    }
}

/// Distance flown, clearance to the static world (dense between states) and the least distance
/// to each mover.
///
/// # Errors
/// As [`TrueWorld::mover_distances_m`] (none for a logged flight).
pub(super) fn measure(world: &TrueWorld, flight: &Flight) -> Result<ExploreMetrics> {
    let mut metrics = ExploreMetrics {
        min_clearance_m: f64::INFINITY,
        min_mover_distance_m: vec![f64::INFINITY; world.movers().len()],
        ..ExploreMetrics::default()
    };
    let mut previous: Option<(nalgebra::Point3<f64>, f64)> = None;
    for (i, p) in flight.positions().enumerate() {
        let d = world.static_distance_m(&p);
        match previous {
            Some((q, dq)) => {
                let step = (p - q).norm();
                metrics.distance_m += step;
                metrics.min_clearance_m = metrics.min_clearance_m.min(d.min(dq) - 0.5 * step);
            }
            None => metrics.min_clearance_m = d,
        }
        previous = Some((p, d));
        for (best, m) in metrics
            .min_mover_distance_m
            .iter_mut()
            .zip(world.mover_distances_m(&p, flight.t_s[i])?)
        {
            *best = best.min(m);
        }
    }
    Ok(metrics)
}

/// The path generator's certified curve from `start` to `goal` on the true world's grid, as
/// its length and its samples, or `None` when it finds none.
pub(super) fn optimum(
    world: &TrueWorld,
    start: nalgebra::Point3<f64>,
    goal: nalgebra::Point3<f64>,
    config: &ExploreConfig,
) -> Option<(f64, Vec<nalgebra::Point3<f64>>)> {
    let pipeline_config = PipelineConfig {
        uav_radius_m: config.keep_out_m(),
        resolution_m: world.grid().resolution_m(),
        planner: config.planner,
        ..PipelineConfig::default()
    };
    let mut pipeline = Pipeline::from_grid(world.grid(), pipeline_config).ok()?;
    let path = pipeline.run_without_speed_profile(start, goal).ok()?;
    Some((path.curve.arc_length(), path.samples))
}
