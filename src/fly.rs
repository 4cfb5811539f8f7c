//! Fly and compare (issue 4, the paper's Table 4): plan on a map, turn each plan into a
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
//! assert_eq!(comparison.rows[2].variant, Variant::DaStarTriplet);
//! assert!(comparison.rows[2].metrics.reach_time_s.is_some());
//! # Ok::<(), dastar::Error>(())
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use dastar_grid::{Aabb, ObstacleWorld, Scene, UrbanSceneConfig, VoxelGrid};
use dastar_nurbs::{NurbsCurve, Trajectory};
use dastar_planner::{Heuristic, PlannedPath, Planner, PlannerConfig};
use dastar_quadsim::{
    Box3, Flight, FlightMetrics, LineStyle, McapLog, Outcome, PathTopic, Reference, STATE_PITCH,
    STATE_ROLL, STATE_YAW, SimConfig, TimedReference, simulate,
};
use nalgebra::Point3;
use serde_json::json;

use crate::pipeline::{CertifiedPath, Pipeline, PipelineConfig, PipelineResult};
use crate::{Error, Result};

/// Everything [`fly_comparison`] needs besides the scene, start and goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlyConfig {
    /// The DA\* path generator (rows 3–4); rows 1–2 reuse it with their planner swapped.
    pub pipeline: PipelineConfig,
    /// The simulation (all rows).
    pub sim: SimConfig,
    /// Spacing of the triplet follower's waypoints along a smoothed curve (rows 2–3), m.
    pub waypoint_spacing_m: f64,
    /// How the triplet follower's reach radius shrinks, and its slack supervisor slows it, near
    /// obstacles (rows 1–3).
    pub triplet_reach: TripletReach,
}

/// The triplet follower's reach radius per waypoint (rows 1–3 of the comparison).
///
/// Eq. 9–10 aim the follower between its current and next waypoint, and it advances once
/// within `r_reach` of the current one: it cuts corners by up to about `r_reach`. With the
/// paper's fixed `r_reach = 2 m` it comes within the UAV radius of buildings on some scenes.
/// [`TripletReach::Clearance`] keeps the equations and shrinks `r_reach` where the path runs
/// close to an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TripletReach {
    /// The paper's: `r_reach` ([`TripletConfig::r_reach_m`](dastar_quadsim::TripletConfig))
    /// at every waypoint.
    Fixed,
    /// `r_reach_i = clamp(gain · slack_i, min_m, r_reach)`, where `slack_i` is the smallest
    /// clearance beyond the UAV radius (distance to the nearest raw obstacle minus the radius)
    /// of the path points within `r_reach` of waypoint `i` along the path; with `speed`, also a
    /// speed limit per waypoint from the same slack ([`SlackSpeed`]).
    Clearance {
        /// Reach radius per metre of slack.
        gain: f64,
        /// The smallest reach radius, m.
        min_m: f64,
        /// The slack supervisor: slower where the slack is small (`None`: the follower's
        /// `v_max` everywhere).
        speed: Option<SlackSpeed>,
    },
}

/// The slack supervisor of [`TripletReach::Clearance`] (ours): a speed limit per waypoint, so
/// that the vehicle's swing off its path fits in the room it has there.
///
/// Eq. 9–10 steer at a point ahead with the paper's weak position gain (`Kp_pos = 0.7 /s`),
/// and the velocity loop lags the command, so the flown path swings off the waypoints'
/// polyline at bends, and a wind carries it off further (0.8 m on a Table-4 scene in a 3 m/s
/// wind with 1 m/s gusts). The supervisor leaves Eq. 9–10 as they are and limits the
/// command's progress along the path while waypoint `i` is current to
///
/// ```text
/// v_i = min_mps + gain_per_s · slack_i,  then  v_i ≤ √(v_(i+1)² + 2·decel_mps2·d_i)
/// ```
///
/// (`slack_i` as for the reach radius, `d_i` the distance to the next waypoint; the second,
/// backward, pass makes the limits fall no faster than the vehicle can brake), keeping the
/// command's pull back towards the path
/// ([`TripletFollower::with_speed_limits`](dastar_quadsim::TripletFollower::with_speed_limits)).
/// Slower progress gives the pull time to act before the vehicle reaches the next bend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlackSpeed {
    /// Speed allowed per metre of slack, 1/s.
    pub gain_per_s: f64,
    /// Speed allowed where there is no slack at all, m/s.
    pub min_mps: f64,
    /// The deceleration the limits leave the vehicle to slow down between waypoints, m/s².
    pub decel_mps2: f64,
}

impl SlackSpeed {
    /// Checks the fields.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] (`triplet_reach`) when a field is not finite and positive.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("gain_per_s", self.gain_per_s),
            ("min_mps", self.min_mps),
            ("decel_mps2", self.decel_mps2),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidConfig {
                    field: "triplet_reach",
                    reason: format!("speed {name} must be finite and positive, got {value}"),
                });
            }
        }
        Ok(())
    }

    /// The speed limit per waypoint for `slack_m` (one per waypoint, m, infinite where no
    /// obstacle is near) along `waypoints`, before the follower's own `v_max` caps it.
    pub fn limits(&self, waypoints: &[Point3<f64>], slack_m: &[f64]) -> Vec<f64> {
        let mut v: Vec<f64> = slack_m
            .iter()
            .map(|s| self.min_mps + self.gain_per_s * s)
            .collect();
        for i in (0..v.len().saturating_sub(1)).rev() {
            let d = (waypoints[i + 1] - waypoints[i]).norm();
            v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * self.decel_mps2 * d).sqrt());
        }
        v
    }
}

impl TripletReach {
    /// Checks the fields.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] (`triplet_reach`) when `gain` or `min_m` is not finite and
    /// positive.
    pub fn validate(&self) -> Result<()> {
        if let Self::Clearance {
            gain, min_m, speed, ..
        } = *self
        {
            if !(gain.is_finite() && gain > 0.0 && min_m.is_finite() && min_m > 0.0) {
                return Err(Error::InvalidConfig {
                    field: "triplet_reach",
                    reason: format!(
                        "gain and min_m must be finite and positive, got gain {gain}, min_m {min_m}"
                    ),
                });
            }
            if let Some(speed) = speed {
                speed.validate()?;
            }
        }
        Ok(())
    }

    /// The triplet follower's waypoints along a certified curve's `samples`: about `spacing_m`
    /// apart ([`resample_polyline_within`]), closer at bends, so that no chord strays from a
    /// sample by more than [`CHORD_TOLERANCE_M`] or half the sample's slack (clearance from
    /// `world` beyond `uav_radius_m`). With [`TripletReach::Fixed`], every `spacing_m`
    /// ([`resample_polyline`]), as the paper's follower was fed.
    pub fn waypoints_along(
        self,
        samples: &[Point3<f64>],
        spacing_m: f64,
        world: &ObstacleWorld,
        uav_radius_m: f64,
    ) -> Vec<Point3<f64>> {
        match self {
            Self::Fixed => resample_polyline(samples, spacing_m),
            Self::Clearance { .. } => {
                let slack = |p: &Point3<f64>| {
                    world
                        .distance_to_nearest(p)
                        .map_or(f64::INFINITY, |d| (d.0 - uav_radius_m).max(0.0))
                };
                let coarse = resample_polyline_within(samples, spacing_m, |p| {
                    CHORD_TOLERANCE_M.min(0.25 * slack(p))
                });
                refine_corners(samples, coarse, slack)
            }
        }
    }

    /// The triplet follower's reference for `waypoints` among `world`'s obstacles, for a UAV
    /// of `uav_radius_m` and a follower whose largest reach radius is `r_reach_m`. The
    /// [`SlackSpeed`] limits are not capped here: the follower caps them at its own `v_max`.
    pub fn reference(
        self,
        waypoints: Vec<Point3<f64>>,
        world: &ObstacleWorld,
        uav_radius_m: f64,
        r_reach_m: f64,
    ) -> Reference {
        match self {
            Self::Fixed => Reference::Waypoints(waypoints),
            Self::Clearance {
                gain, min_m, speed, ..
            } => {
                let slack = clearance_reach(&waypoints, world, uav_radius_m, r_reach_m);
                let reach_m = slack
                    .iter()
                    .map(|slack| (gain * slack).clamp(min_m.min(r_reach_m), r_reach_m))
                    .collect();
                let speed_mps = speed.map(|s| s.limits(&waypoints, &slack));
                Reference::WaypointsWithReach {
                    waypoints,
                    reach_m,
                    speed_mps,
                }
            }
        }
    }
}

/// Per waypoint, the smallest slack (clearance minus `uav_radius_m`, at least 0) of the
/// waypoints and segment midpoints within `window_m` of it along the path.
fn clearance_reach(
    waypoints: &[Point3<f64>],
    world: &ObstacleWorld,
    uav_radius_m: f64,
    window_m: f64,
) -> Vec<f64> {
    let slack = |p: &Point3<f64>| {
        world
            .distance_to_nearest(p)
            .map_or(f64::INFINITY, |d| (d.0 - uav_radius_m).max(0.0))
    };
    // Slack at each waypoint and at the midpoint of the segment after it.
    let at: Vec<f64> = waypoints
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mid = waypoints
                .get(i + 1)
                .map_or(f64::INFINITY, |q| slack(&nalgebra::center(p, q)));
            slack(p).min(mid)
        })
        .collect();
    let mut along = Vec::with_capacity(waypoints.len());
    let mut s = 0.0;
    for (i, p) in waypoints.iter().enumerate() {
        if i > 0 {
            s += (p - waypoints[i - 1]).norm();
        }
        along.push(s);
    }
    (0..waypoints.len())
        .map(|i| {
            let mut lo = i;
            while lo > 0 && along[i] - along[lo - 1] <= window_m {
                lo -= 1;
            }
            let mut hi = i;
            while hi + 1 < waypoints.len() && along[hi + 1] - along[i] <= window_m {
                hi += 1;
            }
            at[lo..=hi].iter().copied().fold(f64::INFINITY, f64::min)
        })
        .collect()
}

impl Default for FlyConfig {
    /// - `pipeline = PipelineConfig::default()`: the density-aware DA\* that scales
    ///   ([`PlannerConfig::density_aware`]), 1 m cells, 0.5 m UAV radius. [`FlyConfig::paper`]
    ///   flies the paper's printed Eq. 5 instead.
    /// - `sim = SimConfig::default()`: 1 kHz, 600 s limit, our tuned PID (see the module docs).
    /// - `waypoint_spacing_m = 1.0`: ours; about the waypoint density of the Original A\* row,
    ///   whose raw nodes are one cell (1–1.73 m) apart, 1.1 m on average on the paper's scenes.
    ///   The triplet follower's speed grows with the spacing (see the README's Table 4): at the
    ///   raw path's own 1.1–1.2 m, DA\* and Original A\* take the same time to within 3 %.
    /// - `triplet_reach = TripletReach::Clearance { gain: 3.0, min_m: 0.1, speed }` with
    ///   `speed = Some(DEFAULT_SLACK_SPEED)` ([`FlyConfig::DEFAULT_TRIPLET_REACH`]): ours; keeps
    ///   the triplet rows clear of the UAV radius on 100 random scenes (`make verify-flight`)
    ///   and on the ten Table-4 scenes in a 3 m/s wind with 1 m/s gusts. The reach radius costs
    ///   1–2 % reach time against the paper's fixed 2 m (gain 2: 1–7 %, gain 1: 25–35 %); the
    ///   slack supervisor ([`SlackSpeed`], 1 /s, 0.3 m/s) adds 19–36 % on the ten Table-4 scenes,
    ///   calm or windy (see the README's Table 4). Without it (`speed: None`) the calm scenes stay clear and the
    ///   windy ones do not.
    fn default() -> Self {
        Self {
            pipeline: PipelineConfig::default(),
            sim: SimConfig::default(),
            waypoint_spacing_m: 1.0,
            triplet_reach: Self::DEFAULT_TRIPLET_REACH,
        }
    }
}

impl FlyConfig {
    /// [`FlyConfig::default`] with the paper's DA\* as printed (Eq. 5, penalties in the
    /// heuristic; [`PipelineConfig::paper`]): what `dastar reproduce table4` flies.
    pub fn paper() -> Self {
        Self {
            pipeline: PipelineConfig::paper(),
            ..Self::default()
        }
    }
    /// The default [`triplet_reach`](Self::triplet_reach).
    pub const DEFAULT_TRIPLET_REACH: TripletReach = TripletReach::Clearance {
        gain: 3.0,
        min_m: 0.1,
        speed: Some(Self::DEFAULT_SLACK_SPEED),
    };

    /// The default slack supervisor of [`DEFAULT_TRIPLET_REACH`](Self::DEFAULT_TRIPLET_REACH).
    pub const DEFAULT_SLACK_SPEED: SlackSpeed = SlackSpeed {
        gain_per_s: 1.0,
        min_mps: 0.3,
        decel_mps2: 1.0,
    };

    /// Checks every field and the nested configurations.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when `waypoint_spacing_m` is not finite and positive; otherwise
    /// as [`PipelineConfig::validate`] and [`SimConfig::validate`].
    pub fn validate(&self) -> Result<()> {
        // Below a centimetre the follower's waypoints stop making sense, and a spacing under the
        // rounding step of the arc length would make the resampling endless.
        if !(self.waypoint_spacing_m.is_finite() && self.waypoint_spacing_m >= 0.01) {
            return Err(Error::InvalidConfig {
                field: "waypoint_spacing_m",
                reason: format!(
                    "must be a finite number of metres ≥ 0.01, got {}",
                    self.waypoint_spacing_m
                ),
            });
        }
        self.triplet_reach.validate()?;
        self.pipeline.validate()?;
        self.sim.validate()?;
        Ok(())
    }
}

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
    /// The state log.
    pub flight: Flight,
}

/// The result of [`fly_comparison`]: the plans and the four rows.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The Euclidean-heuristic A\* path of row 1.
    pub astar_raw: PlannedPath,
    /// The octile A\* path smoothed and certified (row 2).
    pub astar_smoothed: CertifiedPath,
    /// The full DA\* pipeline result (rows 3–4).
    pub dastar: PipelineResult,
    /// The rows, in [`Variant::ALL`] order.
    pub rows: Vec<FlyRow>,
    /// The raw obstacles (no safety zone) the curves were certified and the clearances measured
    /// against, world frame, metres: the scene's boxes in order ([`fly_comparison`]), or the
    /// grid's occupied cells merged into boxes ([`fly_comparison_on_grid`]). The MCAP log and
    /// the picture draw these.
    pub obstacles: Vec<Aabb>,
    /// The map's bounds, world frame, metres: the scene's bounds, or the grid from its origin to
    /// its max corner. The picture's axes span them.
    pub bounds: Aabb,
}

/// A row of the paper's Table 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTable4Row {
    /// The paper's label.
    pub name: &'static str,
    /// Distance flown, m.
    pub distance_m: f64,
    /// Reach time, s.
    pub reach_time_s: f64,
    /// Maximum velocity, m/s.
    pub max_speed_mps: f64,
    /// Average velocity, m/s.
    pub mean_speed_mps: f64,
}

/// The paper's Table 4 (§4), for reference beside ours.
pub const PAPER_TABLE4: [PaperTable4Row; 2] = [
    PaperTable4Row {
        name: "Original A*",
        distance_m: 98.69,
        reach_time_s: 280.98,
        max_speed_mps: 1.38,
        mean_speed_mps: 0.36,
    },
    PaperTable4Row {
        name: "DA*",
        distance_m: 91.76,
        reach_time_s: 249.77,
        max_speed_mps: 2.71,
        mean_speed_mps: 0.89,
    },
];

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
fn refine_corners(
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

/// Flies `reference` and measures it against `polyline`, with the exact clearance to `world`
/// judged against `uav_radius_m`.
fn fly_row(
    variant: Variant,
    reference: &Reference,
    polyline: Vec<Point3<f64>>,
    plan_length_m: f64,
    world: &ObstacleWorld,
    sim: &SimConfig,
    uav_radius_m: f64,
) -> Result<FlyRow> {
    let flight = simulate(reference, sim)?;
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
/// The errors of [`FlyConfig::validate`]; [`Error::Grid`] / [`Error::Plan`] /
/// [`Error::Nurbs`] / [`Error::Uncertifiable`] when a plan fails (as [`Pipeline::run`], for
/// example a start outside the map or inside an obstacle or its safety zone);
/// [`Error::Sim`] when the simulation rejects a reference.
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
    let bounds = Aabb::new(grid.origin(), grid.max_corner())?;
    let pipeline = Pipeline::from_grid(grid, config.pipeline)?;
    compare(pipeline, bounds, start, goal, config)
}

/// The four rows on one map: `pipeline` holds the inflated grid every search runs on and the
/// raw obstacles every curve is certified and every clearance measured against.
fn compare(
    mut pipeline: Pipeline,
    bounds: Aabb,
    start: Point3<f64>,
    goal: Point3<f64>,
    config: &FlyConfig,
) -> Result<Comparison> {
    // Rows 3–4: the full DA* pipeline.
    let dastar = pipeline.run(start, goal)?;

    // Row 1: the paper's A* (Euclidean heuristic, otherwise the same search) on the same grid.
    let astar_config = PlannerConfig {
        heuristic: Heuristic::Euclidean,
        // Exact, whatever weight the DA* rows search with.
        weight: 1.0,
        ..config.pipeline.planner
    };
    let astar_raw = Planner::new(pipeline.grid(), astar_config)?.plan_world(start, goal)?;

    // Row 2: octile A* on the same grid through the same smoothing. `smooth_path` uses only the
    // pipeline's simplify, smoothing and certification settings, so this equals a second
    // pipeline with the octile planner, without inflating and merging the map again.
    let clock = Instant::now();
    let octile_raw =
        Planner::new(pipeline.grid(), PlannerConfig::default())?.plan_world(start, goal)?;
    let octile_plan = clock.elapsed();
    let mut astar_smoothed = pipeline.smooth_path(octile_raw)?;
    astar_smoothed.timings.plan = octile_plan;

    let world = pipeline.world();
    let spacing = config.waypoint_spacing_m;
    let sim = &config.sim;
    let radius = config.pipeline.uav_radius_m;
    let triplet = |waypoints: Vec<Point3<f64>>| {
        config
            .triplet_reach
            .reference(waypoints, world, radius, sim.triplet.r_reach_m)
    };
    let rows = vec![
        fly_row(
            Variant::OriginalAStar,
            &triplet(astar_raw.points.clone()),
            astar_raw.points.clone(),
            astar_raw.length_m,
            world,
            sim,
            radius,
        )?,
        fly_row(
            Variant::AStarSmoothed,
            &triplet(config.triplet_reach.waypoints_along(
                &astar_smoothed.samples,
                spacing,
                world,
                radius,
            )),
            astar_smoothed.samples.clone(),
            polyline_length(&astar_smoothed.samples),
            world,
            sim,
            radius,
        )?,
        fly_row(
            Variant::DaStarTriplet,
            &triplet(
                config
                    .triplet_reach
                    .waypoints_along(&dastar.samples, spacing, world, radius),
            ),
            dastar.samples.clone(),
            polyline_length(&dastar.samples),
            world,
            sim,
            radius,
        )?,
        fly_row(
            Variant::DaStarTrajectory,
            &Reference::Timed(trajectory_reference_along(
                &dastar.curve,
                &dastar.trajectory,
            )?),
            dastar.samples.clone(),
            polyline_length(&dastar.samples),
            world,
            sim,
            radius,
        )?,
    ];
    Ok(Comparison {
        astar_raw,
        astar_smoothed,
        dastar,
        rows,
        obstacles: world.boxes().to_vec(),
        bounds,
    })
}

fn polyline_length(points: &[Point3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_owned(), |v| format!("{v:.digits$}"))
}

impl Comparison {
    /// The row of `variant`.
    pub fn row(&self, variant: Variant) -> Option<&FlyRow> {
        self.rows.iter().find(|r| r.variant == variant)
    }

    /// The comparison as a Markdown table, followed by the paper's Table 4.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        s.push_str(TABLE_HEADER);
        for r in &self.rows {
            let m = &r.metrics;
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {} | {:.2} | {:.2} | {:.3} | {:.3} | {} | {:.3} |",
                r.variant.label(),
                outcome_name(r.outcome),
                m.distance_m,
                fmt_opt(m.reach_time_s, 2),
                m.max_speed_mps,
                m.mean_speed_mps,
                m.max_tracking_error_m,
                m.rms_tracking_error_m,
                fmt_opt(m.min_clearance_m, 3),
                m.time_inside_radius_s,
            );
        }
        s.push('\n');
        s.push_str(&paper_table4_markdown());
        s
    }

    /// Every row's metrics as one JSON object keyed by [`Variant::key`].
    pub fn metrics_json(&self) -> serde_json::Value {
        let mut map = serde_json::Map::new();
        for r in &self.rows {
            map.insert(r.variant.key().to_owned(), row_json(r));
        }
        serde_json::Value::Object(map)
    }

    /// Writes a Foxglove-ready MCAP log: the [`obstacles`](Self::obstacles), the DA\* raw path,
    /// waypoints and smoothed curve, the flight's pose of the default follower (the trajectory
    /// follower on the time-optimal profile, [`Variant::DaStarTrajectory`]), and
    /// [`metrics_json`](Self::metrics_json). Returns the final path (the file is renamed into
    /// place when complete).
    ///
    /// # Errors
    /// [`Error::Sim`] when the log cannot be written or a box is degenerate.
    pub fn write_mcap(&self, path: &Path) -> Result<PathBuf> {
        self.write_mcap_variant(path, Variant::DaStarTrajectory)
    }

    /// As [`write_mcap`](Self::write_mcap), with the flight of `variant`.
    ///
    /// # Errors
    /// As [`write_mcap`](Self::write_mcap).
    pub fn write_mcap_variant(&self, path: &Path, variant: Variant) -> Result<PathBuf> {
        let boxes = self
            .obstacles
            .iter()
            .map(|b| Box3::new(b.min, b.max))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let mut log = McapLog::create(path)?;
        log.write_obstacles(&boxes)?;
        for (topic, points) in [
            (PathTopic::Raw, &self.dastar.raw.points),
            (PathTopic::Waypoints, &self.dastar.waypoints.points),
            (PathTopic::Smoothed, &self.dastar.samples),
        ] {
            log.write_path(topic, points, &LineStyle::for_topic(topic))?;
        }
        if let Some(row) = self.row(variant) {
            let f = &row.flight;
            let positions: Vec<Point3<f64>> = f.positions().collect();
            let ypr: Vec<[f64; 3]> = f
                .states
                .iter()
                .map(|s| [s[STATE_YAW], s[STATE_PITCH], s[STATE_ROLL]])
                .collect();
            log.write_flight(&f.t_s, &positions, &ypr)?;
        }
        log.write_metrics(&self.metrics_json())?;
        Ok(log.finish()?)
    }
}

const TABLE_HEADER: &str = "| Variant | Outcome | Distance (m) | Reach time (s) | Max speed (m/s) | Mean speed (m/s) | Max track err (m) | RMS track err (m) | Min clearance (m) | Inside radius (s) |\n|---|---|---|---|---|---|---|---|---|---|\n";

fn outcome_name(o: Outcome) -> &'static str {
    match o {
        Outcome::Reached => "reached",
        Outcome::TimedOut => "timed out",
    }
}

fn row_json(r: &FlyRow) -> serde_json::Value {
    let m = &r.metrics;
    json!({
        "outcome": outcome_name(r.outcome),
        "distance_m": m.distance_m,
        "reach_time_s": m.reach_time_s,
        "duration_s": m.duration_s,
        "max_speed_mps": m.max_speed_mps,
        "mean_speed_mps": m.mean_speed_mps,
        "distance_mean_speed_mps": m.distance_mean_speed_mps,
        "max_tracking_error_m": m.max_tracking_error_m,
        "rms_tracking_error_m": m.rms_tracking_error_m,
        "min_clearance_m": m.min_clearance_m,
        "clearance_lower_bound_m": m.clearance_lower_bound_m,
        "uav_radius_m": m.uav_radius_m,
        "safety_violations": m.safety_violations,
        "time_inside_radius_s": m.time_inside_radius_s,
        "log_spacing_m": m.log_spacing_m,
        "plan_length_m": r.plan_length_m,
        "waypoints": r.waypoints.len(),
        "profile_duration_s": r.profile_duration_s,
    })
}

/// The paper's Table 4 as Markdown.
pub fn paper_table4_markdown() -> String {
    let mut s = String::from(
        "Paper, Table 4 (MATLAB, one map):\n\n| Variant | Distance (m) | Reach time (s) | Max speed (m/s) | Mean speed (m/s) |\n|---|---|---|---|---|\n",
    );
    for r in PAPER_TABLE4 {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} |",
            r.name, r.distance_m, r.reach_time_s, r.max_speed_mps, r.mean_speed_mps
        );
    }
    s
}

/// Draws a run as a PNG at `path`: a top view (x–y) and a side view (x–z) with the obstacles as
/// filled rectangles, the Original A\* path, the DA\* raw path and smoothed curve, and the
/// flown trajectories of the Original A\* and both DA\* rows. Text comes from a font embedded in
/// the program, as in [`crate::reproduce::plot_figure11`].
///
/// # Errors
/// [`Error::Plot`] when drawing or encoding fails (for example an unwritable path).
pub fn plot_run(comparison: &Comparison, path: &Path) -> Result<()> {
    // Drawn into a temporary PNG beside `path`, renamed into place once complete.
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let pending = dastar_grid::PendingFile::beside(path).map_err(io)?;
    plot::draw(comparison, pending.path()).map_err(|reason| Error::Plot {
        path: path.to_path_buf(),
        reason,
    })?;
    pending.commit().map_err(io)
}

/// The files [`write_fly`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FlyFiles {
    /// The MCAP log.
    pub mcap: PathBuf,
    /// The picture.
    pub png: PathBuf,
}

/// Writes `flight.mcap` and `flight.png` for `comparison` into `dir` (created if missing); the
/// log holds the flight of the default follower ([`Comparison::write_mcap`]).
///
/// # Errors
/// [`Error::Io`] when `dir` cannot be created; as [`Comparison::write_mcap`] and [`plot_run`].
pub fn write_fly(comparison: &Comparison, dir: &Path) -> Result<FlyFiles> {
    write_fly_variant(comparison, dir, Variant::DaStarTrajectory)
}

/// As [`write_fly`], with the flight of `variant` in the log.
///
/// # Errors
/// As [`write_fly`].
pub fn write_fly_variant(
    comparison: &Comparison,
    dir: &Path,
    variant: Variant,
) -> Result<FlyFiles> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mcap = comparison.write_mcap_variant(&dir.join("flight.mcap"), variant)?;
    let png = dir.join("flight.png");
    plot_run(comparison, &png)?;
    Ok(FlyFiles { mcap, png })
}

/// Settings of [`table4`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table4Config {
    /// Number of seeded maps.
    pub maps: usize,
    /// First seed; maps use `seed..seed + maps`.
    pub seed: u64,
    /// Buildings per map.
    pub obstacles: usize,
    /// The comparison settings.
    pub fly: FlyConfig,
}

impl Default for Table4Config {
    /// `maps = 10`, `seed = 0`, `obstacles = 10` (the paper's map), `fly = FlyConfig::paper()`
    /// (the paper's DA\* as printed).
    fn default() -> Self {
        Self {
            maps: 10,
            seed: 0,
            obstacles: 10,
            fly: FlyConfig::paper(),
        }
    }
}

impl Table4Config {
    /// Checks the fields.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for `maps = 0` or seeds that overflow; as
    /// [`FlyConfig::validate`].
    pub fn validate(&self) -> Result<()> {
        if self.maps == 0 {
            return Err(Error::InvalidConfig {
                field: "maps",
                reason: "must be at least 1, got 0".to_owned(),
            });
        }
        if self.seed.checked_add(self.maps as u64).is_none() {
            return Err(Error::InvalidConfig {
                field: "seed",
                reason: format!("seed {} + maps {} overflows u64", self.seed, self.maps),
            });
        }
        self.fly.validate()
    }
}

/// One map of [`table4`]: the metrics of each row, or the error that stopped the map.
#[derive(Debug, Clone)]
pub struct Table4Map {
    /// The map's seed.
    pub seed: u64,
    /// `(variant, outcome, metrics)` per row; empty on error.
    pub rows: Vec<(Variant, Outcome, FlightMetrics)>,
    /// Why the map failed, if it did.
    pub error: Option<String>,
}

/// The result of [`table4`].
#[derive(Debug, Clone)]
pub struct Table4 {
    /// The settings used.
    pub config: Table4Config,
    /// One entry per map.
    pub maps: Vec<Table4Map>,
}

/// Runs [`fly_comparison`] on `config.maps` seeded paper scenes (the scene's default start and
/// goal); `on_map` is called after each. A failing map is recorded, not fatal.
///
/// # Errors
/// The errors of [`Table4Config::validate`]; [`Error::Grid`] when a scene cannot be generated.
pub fn table4(config: &Table4Config, mut on_map: impl FnMut(&Table4Map)) -> Result<Table4> {
    config.validate()?;
    let scene_config = UrbanSceneConfig {
        obstacles: config.obstacles,
        ..UrbanSceneConfig::default()
    };
    let mut maps = Vec::with_capacity(config.maps);
    for seed in config.seed..config.seed + config.maps as u64 {
        let scene = Scene::random_urban(&scene_config, seed)?;
        // Each map its own gusts.
        let mut fly = config.fly;
        fly.sim.wind.seed = fly.sim.wind.seed.wrapping_add(seed - config.seed);
        let map = match fly_comparison(&scene, scene_config.start, scene_config.goal, &fly) {
            Ok(c) => Table4Map {
                seed,
                rows: c
                    .rows
                    .iter()
                    .map(|r| (r.variant, r.outcome, r.metrics))
                    .collect(),
                error: None,
            },
            Err(e) => Table4Map {
                seed,
                rows: Vec::new(),
                error: Some(e.to_string()),
            },
        };
        on_map(&map);
        maps.push(map);
    }
    Ok(Table4 {
        config: *config,
        maps,
    })
}

/// Means over the maps of one variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table4Summary {
    /// The variant.
    pub variant: Variant,
    /// Maps flown (no error).
    pub flown: usize,
    /// Of those, maps where the goal was reached.
    pub reached: usize,
    /// Mean distance flown, m.
    pub distance_m: f64,
    /// Mean reach time over the reached maps, s (`None` if none reached).
    pub reach_time_s: Option<f64>,
    /// Mean of the maximum speeds, m/s.
    pub max_speed_mps: f64,
    /// Mean of the time-averaged speeds, m/s.
    pub mean_speed_mps: f64,
    /// Mean of the maximum tracking errors, m.
    pub max_tracking_error_m: f64,
    /// Mean of the RMS tracking errors, m.
    pub rms_tracking_error_m: f64,
    /// Smallest clearance over all maps, m.
    pub min_clearance_m: Option<f64>,
    /// Maps on which the flight came inside the UAV radius of an obstacle.
    pub maps_with_violations: usize,
    /// Time inside the UAV radius, summed over the maps, s.
    pub time_inside_radius_s: f64,
}

impl Table4 {
    /// One summary per variant, in [`Variant::ALL`] order.
    pub fn summary(&self) -> Vec<Table4Summary> {
        Variant::ALL
            .iter()
            .map(|&variant| {
                let rows: Vec<_> = self
                    .maps
                    .iter()
                    .flat_map(|m| m.rows.iter().filter(|r| r.0 == variant))
                    .collect();
                let n = rows.len().max(1) as f64;
                let mean =
                    |f: fn(&FlightMetrics) -> f64| rows.iter().map(|r| f(&r.2)).sum::<f64>() / n;
                let reach: Vec<f64> = rows.iter().filter_map(|r| r.2.reach_time_s).collect();
                Table4Summary {
                    variant,
                    flown: rows.len(),
                    reached: rows.iter().filter(|r| r.1 == Outcome::Reached).count(),
                    distance_m: mean(|m| m.distance_m),
                    reach_time_s: (!reach.is_empty())
                        .then(|| reach.iter().sum::<f64>() / reach.len() as f64),
                    max_speed_mps: mean(|m| m.max_speed_mps),
                    mean_speed_mps: mean(|m| m.mean_speed_mps),
                    max_tracking_error_m: mean(|m| m.max_tracking_error_m),
                    rms_tracking_error_m: mean(|m| m.rms_tracking_error_m),
                    min_clearance_m: rows
                        .iter()
                        .filter_map(|r| r.2.min_clearance_m)
                        .reduce(f64::min),
                    maps_with_violations: rows.iter().filter(|r| r.2.safety_violations > 0).count(),
                    time_inside_radius_s: rows.iter().map(|r| r.2.time_inside_radius_s).sum(),
                }
            })
            .collect()
    }

    /// The means as Markdown, then the paper's Table 4.
    pub fn markdown(&self) -> String {
        let failed = self.maps.iter().filter(|m| m.error.is_some()).count();
        let mut s = format!(
            "Table 4 over {} maps ({} buildings, seeds {}..{}; {failed} failed to plan); means, reach time over reached flights, min clearance is the minimum:\n\n",
            self.config.maps,
            self.config.obstacles,
            self.config.seed,
            self.config.seed + self.config.maps as u64,
        );
        s.push_str("| Variant | Reached | Distance (m) | Reach time (s) | Max speed (m/s) | Mean speed (m/s) | Max track err (m) | RMS track err (m) | Min clearance (m) | Maps inside radius |\n|---|---|---|---|---|---|---|---|---|---|\n");
        for r in self.summary() {
            let _ = writeln!(
                s,
                "| {} | {}/{} | {:.2} | {} | {:.2} | {:.2} | {:.3} | {:.3} | {} | {} |",
                r.variant.label(),
                r.reached,
                r.flown,
                r.distance_m,
                fmt_opt(r.reach_time_s, 2),
                r.max_speed_mps,
                r.mean_speed_mps,
                r.max_tracking_error_m,
                r.rms_tracking_error_m,
                fmt_opt(r.min_clearance_m, 3),
                r.maps_with_violations,
            );
        }
        s.push('\n');
        s.push_str(&paper_table4_markdown());
        s
    }

    /// One CSV line per map and variant (`error` filled, metrics empty, for a failed map).
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "seed,variant,outcome,distance_m,reach_time_s,max_speed_mps,mean_speed_mps,max_tracking_error_m,rms_tracking_error_m,min_clearance_m,safety_violations,time_inside_radius_s,error\n",
        );
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
        for m in &self.maps {
            if let Some(e) = &m.error {
                let _ = writeln!(s, "{},,,,,,,,,,,,\"{}\"", m.seed, e.replace('"', "\"\""));
            }
            for (variant, outcome, x) in &m.rows {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{},{},",
                    m.seed,
                    variant.key(),
                    outcome_name(*outcome).replace(' ', "_"),
                    x.distance_m,
                    opt(x.reach_time_s),
                    x.max_speed_mps,
                    x.mean_speed_mps,
                    x.max_tracking_error_m,
                    x.rms_tracking_error_m,
                    opt(x.min_clearance_m),
                    x.safety_violations,
                    x.time_inside_radius_s,
                );
            }
        }
        s
    }

    /// Writes `table4.md` and `table4.csv` into `dir` (created if missing); returns their paths.
    ///
    /// # Errors
    /// [`Error::Io`] when the directory or a file cannot be written.
    pub fn write(&self, dir: &Path) -> Result<(PathBuf, PathBuf)> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| Error::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let md = dir.join("table4.md");
        dastar_grid::write_atomically(&md, |out| out.write_all(self.markdown().as_bytes()))
            .map_err(io(&md))?;
        let csv = dir.join("table4.csv");
        dastar_grid::write_atomically(&csv, |out| out.write_all(self.csv().as_bytes()))
            .map_err(io(&csv))?;
        Ok((md, csv))
    }
}

/// The run picture: plotters draws frames, rectangles and lines; text is rasterised with
/// `ab_glyph` from the Ubuntu Light font embedded in `epaint_default_fonts` (the approach of
/// `reproduce`'s Figure 11: plotters is built without a font backend, so nothing here asks
/// plotters to draw text).
mod plot {
    use std::path::Path;

    use dastar_grid::Aabb;
    use nalgebra::Point3;
    use plotters::coord::types::RangedCoordf64;
    use plotters::prelude::*;

    use super::{Comparison, Variant};
    use crate::reproduce::figure::{Align, Area, Outcome, Text, nice_step};

    type Chart<'a, 'b> =
        ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
    /// A filled rectangle, two opposite corners in panel coordinates (m).
    type Rect = ((f64, f64), (f64, f64));

    /// Image width, pixels.
    const WIDTH: u32 = 1000;
    /// Left, right margins of both panels, pixels.
    const SIDE: (u32, u32) = (60, 24);
    /// Space above each panel for its title, and below it for the tick labels, pixels.
    const TITLE: u32 = 64;
    const BELOW: u32 = 34;

    #[expect(
        clippy::needless_pass_by_value,
        reason = "a `map_err` adaptor takes the error by value"
    )]
    fn area_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
        e.to_string()
    }

    /// A plotted line: label, colour, width, points (already projected to the panel).
    struct Line {
        label: &'static str,
        colour: RGBColor,
        width: u32,
        points: Vec<(f64, f64)>,
    }

    fn lines(c: &Comparison, project: fn(&Point3<f64>) -> (f64, f64)) -> Vec<Line> {
        let flown = |v: Variant| -> Vec<(f64, f64)> {
            c.row(v)
                .map(|r| r.flight.positions().map(|p| project(&p)).collect())
                .unwrap_or_default()
        };
        let path = |ps: &[Point3<f64>]| ps.iter().map(project).collect::<Vec<_>>();
        vec![
            Line {
                label: "A* path (Euclidean)",
                colour: RGBColor(120, 120, 220),
                width: 1,
                points: path(&c.astar_raw.points),
            },
            Line {
                label: "DA* raw path",
                colour: RGBColor(230, 150, 40),
                width: 1,
                points: path(&c.dastar.raw.points),
            },
            Line {
                label: "DA* smoothed curve",
                colour: RGBColor(200, 30, 30),
                width: 2,
                points: path(&c.dastar.samples),
            },
            Line {
                label: "flown: Original A*",
                colour: RGBColor(20, 40, 160),
                width: 2,
                points: flown(Variant::OriginalAStar),
            },
            Line {
                label: "flown: DA* triplet",
                colour: RGBColor(20, 150, 60),
                width: 2,
                points: flown(Variant::DaStarTriplet),
            },
            Line {
                label: "flown: DA* trajectory",
                colour: RGBColor(160, 30, 160),
                width: 1,
                points: flown(Variant::DaStarTrajectory),
            },
        ]
    }

    /// The obstacles of one panel, split by whether they reach the slab the paths fly in
    /// (along the axis the panel projects away).
    struct Rects {
        /// Boxes that overlap the slab, drawn dark.
        near: Vec<Rect>,
        /// The others, drawn light underneath: on a many-storey voxel map the floors and ceilings
        /// above and below the flight would otherwise cover the whole top view.
        far: Vec<Rect>,
    }

    impl Rects {
        /// Projects `boxes` with `project` and clips them to the panel's `window` (x range,
        /// y range), dropping those outside it; a box is near when its extent along `axis`
        /// overlaps `slab`.
        fn split(
            boxes: &[Aabb],
            axis: usize,
            slab: (f64, f64),
            project: fn(&Point3<f64>) -> (f64, f64),
            window: ((f64, f64), (f64, f64)),
        ) -> Self {
            let (mut near, mut far) = (Vec::new(), Vec::new());
            let ((wx0, wx1), (wy0, wy1)) = window;
            for b in boxes {
                let ((x0, y0), (x1, y1)) = (project(&b.min), project(&b.max));
                let (x0, x1, y0, y1) = (x0.max(wx0), x1.min(wx1), y0.max(wy0), y1.min(wy1));
                if x0 > x1 || y0 > y1 {
                    continue;
                }
                let rect = ((x0, y0), (x1, y1));
                if b.max[axis] >= slab.0 && b.min[axis] <= slab.1 {
                    near.push(rect);
                } else {
                    far.push(rect);
                }
            }
            Self { near, far }
        }
    }

    /// The range of coordinate `axis` over every drawn path and flight, grown by `margin_m`.
    fn slab(c: &Comparison, axis: usize, margin_m: f64) -> (f64, f64) {
        let paths = [&c.astar_raw.points, &c.dastar.raw.points, &c.dastar.samples];
        let flights = c.rows.iter().flat_map(|r| r.flight.positions());
        let (lo, hi) = paths
            .iter()
            .flat_map(|ps| ps.iter().copied())
            .chain(flights)
            .map(|p| p[axis])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        (lo - margin_m, hi + margin_m)
    }

    /// The least margin shown around the paths on a map larger than them, m.
    const VIEW_PAD_M: f64 = 20.0;
    /// The tallest panel at the common scale, pixels.
    const MAX_PANEL_H: f64 = 2000.0;

    /// The range of `axis` drawn: the paths' range grown by a quarter of itself (at least
    /// [`VIEW_PAD_M`]) and cut to the map's `bounds`, so a flight across a small part of a large
    /// voxel map is not a few pixels wide. On the paper scene it is the whole map.
    fn window(c: &Comparison, axis: usize, bounds: (f64, f64)) -> (f64, f64) {
        let (lo, hi) = slab(c, axis, 0.0);
        if lo > hi {
            return bounds;
        }
        let pad = (0.25 * (hi - lo)).max(VIEW_PAD_M);
        // Never cut off a flight that strays past the bounds.
        (
            (lo - pad).max(bounds.0.min(lo)),
            (hi + pad).min(bounds.1.max(hi)),
        )
    }

    /// `range` widened to at least `span`, about its centre, inside `limits` where they allow.
    fn widen(range: (f64, f64), span: f64, limits: (f64, f64)) -> (f64, f64) {
        if range.1 - range.0 >= span {
            return range;
        }
        let span = span.min(limits.1 - limits.0).max(range.1 - range.0);
        let lo = (0.5 * (range.0 + range.1) - 0.5 * span)
            .min(limits.1 - span)
            .max(limits.0)
            // …but never so far inside the limits that a flight straying past them is cut off.
            .min(range.0)
            .max(range.1 - span);
        (lo, lo + span)
    }

    #[cfg(test)]
    #[test]
    fn widen_keeps_a_range_that_strays_past_the_limits() {
        // Inside the limits: centred, then pushed inside.
        assert_eq!(widen((4.0, 6.0), 4.0, (0.0, 100.0)), (3.0, 7.0));
        assert_eq!(widen((0.0, 2.0), 4.0, (0.0, 100.0)), (0.0, 4.0));
        // A flight 1 m past the lower limit stays in view.
        let (lo, hi) = widen((-1.0, 1.0), 4.0, (0.0, 100.0));
        assert!(
            lo <= -1.0 && hi >= 1.0 && (hi - lo - 4.0).abs() < 1e-12,
            "{lo}..{hi}"
        );
    }

    /// One panel: a frame with metre ticks, filled obstacle rectangles, then the lines.
    #[expect(
        clippy::too_many_arguments,
        reason = "one call per panel, all positional data"
    )]
    fn panel(
        root: &Area<'_>,
        area: &Area<'_>,
        text: &Text,
        title: &str,
        x: (f64, f64),
        y: (f64, f64),
        rects: &Rects,
        lines: &[Line],
    ) -> Outcome {
        let mut chart: Chart<'_, '_> = ChartBuilder::on(&area.margin(TITLE, BELOW, SIDE.0, SIDE.1))
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(area_error)?;
        let grid = RGBColor(230, 230, 230);
        for (horizontal, (lo, hi)) in [(false, x), (true, y)] {
            let step = nice_step(hi - lo, 8.0);
            let mut v = (lo / step).ceil() * step;
            while v <= hi + 1e-9 {
                let ends = if horizontal {
                    vec![(x.0, v), (x.1, v)]
                } else {
                    vec![(v, y.0), (v, y.1)]
                };
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        ends,
                        grid.stroke_width(1),
                    )))
                    .map_err(area_error)?;
                let label = format!("{v:.0}");
                if horizontal {
                    let (px, py) = chart.backend_coord(&(x.0, v));
                    text.draw(root, &label, 13.0, (px - 26, py), Align::Left, false)?;
                } else {
                    let (px, py) = chart.backend_coord(&(v, y.0));
                    text.draw(root, &label, 13.0, (px, py + 12), Align::Centre, false)?;
                }
                v += step;
            }
        }
        chart
            .draw_series(
                rects
                    .far
                    .iter()
                    .map(|&(a, b)| Rectangle::new([a, b], RGBColor(222, 224, 228).filled())),
            )
            .map_err(area_error)?;
        chart
            .draw_series(
                rects.near.iter().map(|&(a, b)| {
                    Rectangle::new([a, b], RGBColor(150, 155, 165).mix(0.75).filled())
                }),
            )
            .map_err(area_error)?;
        for line in lines {
            chart
                .draw_series(LineSeries::new(
                    line.points.iter().copied(),
                    line.colour.stroke_width(line.width),
                ))
                .map_err(area_error)?;
        }
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x.0, y.0), (x.1, y.1)],
                BLACK.stroke_width(1),
            )))
            .map_err(area_error)?;
        let (left, top) = chart.backend_coord(&(x.0, y.1));
        text.draw(root, title, 17.0, (left, top - 40), Align::Left, false)?;
        // Legend: one row above the frame.
        let mut lx = left;
        for line in lines {
            let ly = top - 16;
            root.draw(&PathElement::new(
                vec![(lx, ly), (lx + 20, ly)],
                line.colour.stroke_width(2),
            ))
            .map_err(area_error)?;
            text.draw(root, line.label, 12.0, (lx + 24, ly), Align::Left, false)?;
            lx += 24 + 8 * line.label.len() as i32 - 4;
        }
        Ok(())
    }

    /// Draws the top view (x–y) above the side view (x–z).
    pub(super) fn draw(c: &Comparison, path: &Path) -> Outcome {
        let text = Text::new()?;
        let b = &c.bounds;
        let bounds = |a: usize| (b.min[a], b.max[a]);
        let (x, y, z) = (
            window(c, 0, bounds(0)),
            window(c, 1, bounds(1)),
            window(c, 2, bounds(2)),
        );
        let plot_w = f64::from(WIDTH - SIDE.0 - SIDE.1);
        // Wide enough that neither panel passes MAX_PANEL_H at the common scale.
        let x = widen(
            x,
            (y.1 - y.0).max(z.1 - z.0) * plot_w / MAX_PANEL_H,
            bounds(0),
        );
        // Same metres per pixel in both panels and both axes.
        let scale = plot_w / (x.1 - x.0).max(1e-9);
        let height =
            |span: f64| (span * scale).round().clamp(50.0, MAX_PANEL_H) as u32 + TITLE + BELOW;
        let (top_h, side_h) = (height(y.1 - y.0), height(z.1 - z.0));
        let root = BitMapBackend::new(path, (WIDTH, top_h + side_h)).into_drawing_area();
        root.fill(&WHITE).map_err(area_error)?;
        let (upper, lower) = root.split_vertically(top_h);

        // An obstacle the UAV sphere could touch overlaps the paths' slab grown by its radius.
        let margin = c.dastar.certified_radius_m;
        let top_rects = Rects::split(&c.obstacles, 2, slab(c, 2, margin), |p| (p.x, p.y), (x, y));
        let side_rects = Rects::split(&c.obstacles, 1, slab(c, 1, margin), |p| (p.x, p.z), (x, z));
        let title = |view: &str, rects: &Rects, slab_name: &str| {
            if rects.far.is_empty() {
                view.to_owned()
            } else {
                format!("{view}; light grey: obstacles outside the flown {slab_name}")
            }
        };
        panel(
            &root,
            &upper,
            &text,
            &title("Top view (x east, y north; m)", &top_rects, "heights"),
            x,
            y,
            &top_rects,
            &lines(c, |p| (p.x, p.y)),
        )?;
        panel(
            &root,
            &lower,
            &text,
            &title("Side view (x east, z up; m)", &side_rects, "y range"),
            x,
            z,
            &side_rects,
            &lines(c, |p| (p.x, p.z)),
        )?;
        root.present().map_err(area_error)?;
        Ok(())
    }
}

#[cfg(test)]
#[allow(
    clippy::float_cmp,
    reason = "scene-file numbers are short decimals that parse to the same bits as the literals"
)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn resampling_keeps_the_ends_and_spacing() {
        let line = [Point3::origin(), Point3::new(10.2, 0.0, 0.0)];
        let r = resample_polyline(&line, 1.0);
        assert_eq!(r.first(), Some(&line[0]));
        assert_eq!(r.last(), Some(&line[1]));
        assert_eq!(r.len(), 11); // 0..=9, then 10.2 (10 dropped: 0.2 m short of the end)
        assert_relative_eq!(r[3].x, 3.0);
    }

    #[test]
    fn zero_spacing_is_rejected() {
        let config = FlyConfig {
            waypoint_spacing_m: 0.0,
            ..FlyConfig::default()
        };
        assert!(matches!(
            config.validate(),
            Err(Error::InvalidConfig {
                field: "waypoint_spacing_m",
                ..
            })
        ));
    }

    #[test]
    fn zero_maps_is_rejected() {
        let config = Table4Config {
            maps: 0,
            ..Table4Config::default()
        };
        assert!(matches!(
            config.validate(),
            Err(Error::InvalidConfig { field: "maps", .. })
        ));
    }
}
