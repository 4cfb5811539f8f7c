//! Fly and compare (the paper's Table 4 on one map): plan on a map, turn each plan into a
//! reference for the quadrotor simulation ([`dastar_quadsim`]), fly it, and measure the flight.
//!
//! The map is a [`Scene`] of boxes ([`fly_comparison`]; [`read_scene`](dastar_grid::read_scene) reads one from a small
//! text format) or a [`VoxelGrid`] of raw occupancy such as a `MovingAI` `.3dmap`
//! ([`fly_comparison_on_grid`]). Either produces four rows ([`Variant`]):
//!
//! 1. **Original A\*** — the paper's baseline: the Euclidean-heuristic A\* path on the inflated
//!    grid, *every* path node a waypoint, no smoothing, flown by the triplet follower (Eq. 9–10).
//! 2. **A\* + smoothing** — an ablation the paper lacks: the octile A\* path
//!    ([`PlannerConfig::default`]) through our simplification, NURBS fit and certification,
//!    flown by the triplet follower on waypoints taken every
//!    [`FlyConfig::waypoint_spacing_m`] along the certified curve.
//! 3. **DA\* (triplet)** — the full DA\* pipeline ([`Pipeline::run`]) flown the same way.
//! 4. **DA\* (trajectory)** — the same curve flown by the trajectory follower on the
//!    time-optimal speed profile, resampled every [`REFERENCE_STEP_M`] along the curve
//!    ([`trajectory_reference_along`]).
//!
//! A variant that cannot be built (its plan or its curve fails) gets a [`FailedVariant`] with
//! the reason, and the others still fly; row 1 needs no curve, so it flies whenever the start
//! and goal can be planned between at all. Each flight's time limit is the larger of
//! [`SimConfig::max_time_s`] and [`FlyConfig::time_limit_factor`] times the reference's own
//! duration ([`reference_duration_s`]), so a long route is not cut off by a fixed limit.
//!
//! Every row is measured with [`FlightMetrics::compute`] against the row's own reference
//! polyline (the raw path for row 1, the dense certified curve samples for rows 2–4). The
//! minimum clearance is exact: the distance from each logged position to the nearest raw obstacle
//! box ([`ObstacleWorld::distance_to_nearest`] over the un-inflated obstacles: the scene's boxes,
//! or the grid's occupied cells merged into boxes), so it is directly comparable with the UAV
//! radius.
//!
//! The simulation uses [`SimConfig::default`], whose velocity PID is our tuned
//! [`PidGains::default`](dastar_quadsim::PidGains::default): the paper's `0.08 / 0.01 / 0.01`
//! ([`PidGains::paper`](dastar_quadsim::PidGains::paper)) does not fly MATLAB's guidance model
//! stably at our 1 kHz step, so it is not the default here.
//!
//! ```
//! use dastar::fly::{FlyConfig, Variant, fly_comparison};
//! use dastar::prelude::*;
//!
//! let scene = Scene::random_urban(&UrbanSceneConfig::default(), 0)?;
//! let cfg = UrbanSceneConfig::default();
//! let comparison = fly_comparison(&scene, cfg.start, cfg.goal, &FlyConfig::default())?;
//! assert_eq!(comparison.rows.len(), 4);
//! assert!(comparison.failed.is_empty());
//! assert_eq!(comparison.rows[2].variant, Variant::DaStarTriplet);
//! assert!(comparison.rows[2].metrics.reach_time_s.is_some());
//! # Ok::<(), dastar::Error>(())
//! ```

use dastar_grid::{Aabb, Mover};
use dastar_planner::PlannedPath;
use dastar_quadsim::{Flight, FlightMetrics, Outcome};
use nalgebra::Point3;

use crate::pipeline::{CertifiedPath, PipelineResult};

mod compare;
mod config;
mod once;
pub(crate) mod report;

pub use compare::{
    CHORD_TOLERANCE_M, REFERENCE_STEP_M, fly_comparison, fly_comparison_on_grid,
    fly_comparison_with, measure_flight, reference_duration_s, resample_polyline,
    resample_polyline_within, trajectory_reference, trajectory_reference_along,
};
pub use config::{FlyConfig, SlackSpeed, TripletReach};
pub use once::{Follower, OneFlight, fly_once};
pub use report::{
    FlyFiles, MOVER_PERIOD_S, flight_metrics_json, write_fly, write_fly_variant, write_movers,
};

pub use crate::plot::plot_run;
pub use crate::reproduce::table4::{
    PAPER_TABLE4, PaperTable4Row, Table4, Table4Config, Table4Map, Table4Summary,
    paper_table4_markdown, table4,
};
#[cfg(doc)]
use {
    crate::pipeline::Pipeline,
    dastar_grid::{ObstacleWorld, Scene, VoxelGrid},
    dastar_planner::PlannerConfig,
    dastar_quadsim::SimConfig,
};

/// The four flown variants, in table order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The paper's "Original A\*": Euclidean A\*, every node a waypoint, triplet follower.
    OriginalAStar,
    /// Octile A\* through simplification, NURBS and certification; triplet follower.
    AStarSmoothed,
    /// The full DA\* pipeline; triplet follower.
    DaStarTriplet,
    /// The full DA\* pipeline; trajectory follower on the time-optimal profile.
    DaStarTrajectory,
}

impl Variant {
    /// All variants, in table order.
    pub const ALL: [Self; 4] = [
        Self::OriginalAStar,
        Self::AStarSmoothed,
        Self::DaStarTriplet,
        Self::DaStarTrajectory,
    ];

    /// The row label of the Markdown table.
    pub fn label(self) -> &'static str {
        match self {
            Self::OriginalAStar => "Original A* (raw nodes, triplet)",
            Self::AStarSmoothed => "A* + smoothing (triplet)",
            Self::DaStarTriplet => "DA* (triplet)",
            Self::DaStarTrajectory => "DA* (trajectory, time-optimal)",
        }
    }

    /// The name used in CSV files and the metrics JSON.
    pub fn key(self) -> &'static str {
        match self {
            Self::OriginalAStar => "original_astar",
            Self::AStarSmoothed => "astar_smoothed",
            Self::DaStarTriplet => "dastar_triplet",
            Self::DaStarTrajectory => "dastar_trajectory",
        }
    }
}

/// One flown variant.
#[derive(Debug, Clone)]
pub struct FlyRow {
    /// Which variant.
    pub variant: Variant,
    /// The flight's metrics against [`reference`](Self::reference).
    pub metrics: FlightMetrics,
    /// How the flight ended.
    pub outcome: Outcome,
    /// The polyline the tracking error is measured against (ENU, m).
    pub reference: Vec<Point3<f64>>,
    /// The waypoints given to the triplet follower (empty for the trajectory row).
    pub waypoints: Vec<Point3<f64>>,
    /// Length of the planned (raw or smoothed) path, m.
    pub plan_length_m: f64,
    /// Duration of the time-optimal profile, s (the trajectory row only).
    pub profile_duration_s: Option<f64>,
    /// The simulation's time limit for this flight, s (see [`FlyConfig::time_limit_factor`]).
    pub time_limit_s: f64,
    /// The state log.
    pub flight: Flight,
}

/// A variant that could not be built or flown, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FailedVariant {
    /// Which variant.
    pub variant: Variant,
    /// The error that stopped it, as one line (it names what to try).
    pub reason: String,
}

/// The result of [`fly_comparison`]: the plans, the flown rows and the variants that failed.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The Euclidean-heuristic A\* path of row 1.
    pub astar_raw: PlannedPath,
    /// The octile A\* path smoothed and certified (row 2); `None` when it failed.
    pub astar_smoothed: Option<CertifiedPath>,
    /// The full DA\* pipeline result (rows 3–4); `None` when it failed.
    pub dastar: Option<PipelineResult>,
    /// The flown rows, in [`Variant::ALL`] order (a failed variant has none).
    pub rows: Vec<FlyRow>,
    /// The variants that failed, in [`Variant::ALL`] order.
    pub failed: Vec<FailedVariant>,
    /// The raw obstacles (no safety zone) the curves were certified and the clearances measured
    /// against, world frame, metres: the scene's boxes in order ([`fly_comparison`]), or the
    /// grid's occupied cells merged into boxes ([`fly_comparison_on_grid`]). The MCAP log and
    /// the picture draw these.
    pub obstacles: Vec<Aabb>,
    /// The scene's moving boxes (none on a grid); the MCAP log shows them over the flight, the
    /// certification and the clearances do not count them.
    pub movers: Vec<Mover>,
    /// The map's bounds, world frame, metres: the scene's bounds, or the grid from its origin to
    /// its max corner. The picture's axes span them.
    pub bounds: Aabb,
}

impl Comparison {
    /// The row of `variant`, if it flew.
    pub fn row(&self, variant: Variant) -> Option<&FlyRow> {
        self.rows.iter().find(|r| r.variant == variant)
    }

    /// Why `variant` failed, if it did.
    pub fn failure(&self, variant: Variant) -> Option<&str> {
        self.failed
            .iter()
            .find(|f| f.variant == variant)
            .map(|f| f.reason.as_str())
    }
}

#[cfg(test)]
mod tests;
