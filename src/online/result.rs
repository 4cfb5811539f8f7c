//! What [`explore`](super::explore) returns.

use std::time::Duration;

use crate::grid::occupancy::OccupancyMap;
use crate::quadsim::{Flight, TimedReference};

/// Why the drone holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HoldReason {
    /// No route reaches the goal even with every unknown cell taken as free: what the drone has
    /// seen closes it in (or the goal lies in a known obstacle's safety zone).
    GoalEnclosed,
    /// The global search ran out of its expansion budget.
    NoRouteWithinBudget,
    /// A route exists through unknown space, but no trajectory toward it stays in known-free
    /// space (the sensor cannot see where the route goes from where the drone is).
    NoSafeExtension,
}

impl HoldReason {
    /// A short name: `"goal enclosed"`, `"no route within budget"`, `"no safe extension"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::GoalEnclosed => "goal enclosed",
            Self::NoRouteWithinBudget => "no route within budget",
            Self::NoSafeExtension => "no safe extension",
        }
    }
}

/// How an exploration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ExploreOutcome {
    /// At the goal, at rest.
    Reached,
    /// At rest at the committed stop, with no way on.
    Held(HoldReason),
    /// The time limit came first.
    TimedOut,
}

impl ExploreOutcome {
    /// `"reached"`, `"held"` or `"timed_out"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Reached => "reached",
            Self::Held(_) => "held",
            Self::TimedOut => "timed_out",
        }
    }
}

/// Why a replan ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ReplanReason {
    /// The replan period came round.
    Periodic,
    /// A new observation put the committed trajectory outside known-free space or too near a
    /// mover.
    Invalidated,
}

/// What a replan committed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Commit {
    /// A new extension from the switch point.
    Extended,
    /// The committed trajectory still reaches the goal and stays safe: kept.
    Kept,
    /// Nothing new was found; the committed trajectory (still safe) flies on to its stop.
    Unchanged,
    /// The committed trajectory was invalidated and nothing new was found: a stop as soon as
    /// the limits allow along it.
    Braked,
    /// The committed trajectory was invalidated and neither a new one nor a stop along it is
    /// known safe; it is flown on.
    Unsafe,
}

/// Wall time of each stage of one replan.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReplanLatency {
    /// Casting the scan.
    pub sense: Duration,
    /// Inserting it into the belief map.
    pub map_update: Duration,
    /// Bringing the global planner's layers in step.
    pub layer_update: Duration,
    /// The global route on the belief.
    pub global_search: Duration,
    /// The window, the local path and the path generator.
    pub path_generator: Duration,
}

impl ReplanLatency {
    /// Sense to committed trajectory.
    pub fn total(&self) -> Duration {
        self.sense + self.map_update + self.layer_update + self.global_search + self.path_generator
    }
}

/// One replan.
#[derive(Clone, Debug)]
pub struct ReplanRecord {
    /// Simulated time of the scan, s.
    pub t_s: f64,
    /// Why it ran.
    pub reason: ReplanReason,
    /// What it committed.
    pub commit: Commit,
    /// Why nothing could be extended, when nothing was.
    pub hold: Option<HoldReason>,
    /// Wall time per stage.
    pub latency: ReplanLatency,
    /// The committed trajectory from the switch time on (clock: the simulation's).
    pub committed: TimedReference,
    /// The global route's length, m (0 without one).
    pub route_length_m: f64,
    /// Cells the map has observed.
    pub observed_cells: u64,
}

/// Measures of one exploration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExploreMetrics {
    /// Distance flown by the true vehicle, m.
    pub distance_m: f64,
    /// Length of the path generator's curve on the true world from start to goal (a planner
    /// that knew the map), m; `None` when not computed or when it finds none.
    pub optimum_length_m: Option<f64>,
    /// The least distance from the vehicle to a static obstacle of the true world, m, dense
    /// between logged states: each segment between two states is bounded below by the smaller
    /// end's distance less half its length.
    pub min_clearance_m: f64,
    /// The least distance from the vehicle to each mover over the logged states, m.
    pub min_mover_distance_m: Vec<f64>,
    /// Time spent at rest at a committed stop short of the goal, s.
    pub holding_s: f64,
    /// Simulated time, s.
    pub flight_time_s: f64,
    /// Wall time of the whole loop, s.
    pub wall_s: f64,
}

impl ExploreMetrics {
    /// Distance flown over the optimum's length.
    pub fn distance_ratio(&self) -> Option<f64> {
        self.optimum_length_m.map(|l| self.distance_m / l)
    }

    /// Simulated time over wall time.
    pub fn real_time_factor(&self) -> f64 {
        self.flight_time_s / self.wall_s
    }
}

/// The result of [`explore`](super::explore).
#[derive(Debug)]
pub struct ExploreResult {
    /// How it ended.
    pub outcome: ExploreOutcome,
    /// The states of the true vehicle.
    pub flight: Flight,
    /// Every replan, in order.
    pub replans: Vec<ReplanRecord>,
    /// The belief map at the end.
    pub belief: OccupancyMap,
    /// Measures.
    pub metrics: ExploreMetrics,
    /// The known-map optimum ([`ExploreMetrics::optimum_length_m`]) as points along its curve;
    /// empty when it was not computed or not found.
    pub optimum_path: Vec<nalgebra::Point3<f64>>,
}

impl ExploreResult {
    /// The reference the vehicle was given, as it was flown: each replan's committed
    /// trajectory from its time up to the next replan's, sample positions in time order.
    pub fn flown_reference(&self) -> Vec<nalgebra::Point3<f64>> {
        let mut points = Vec::new();
        for (i, record) in self.replans.iter().enumerate() {
            let until = self
                .replans
                .get(i + 1)
                .map_or(f64::INFINITY, |next| next.t_s);
            let c = &record.committed;
            points.extend(
                c.t_s
                    .iter()
                    .zip(&c.position)
                    .filter(|(t, _)| **t >= record.t_s && **t < until)
                    .map(|(_, p)| *p),
            );
        }
        points
    }
}
