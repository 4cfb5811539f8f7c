//! [`FlyConfig`]: the settings of a comparison, and the triplet follower's reach radius and
//! slack supervisor.

use dastar_grid::ObstacleWorld;
use dastar_quadsim::{Reference, SimConfig};
use nalgebra::Point3;

use super::compare::{
    CHORD_TOLERANCE_M, refine_corners, resample_polyline, resample_polyline_within,
};
use crate::pipeline::PipelineConfig;
use crate::{Error, Result};
#[cfg(doc)]
use {super::fly_comparison, dastar_planner::PlannerConfig};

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
    /// Each flight's time limit is the larger of `sim.max_time_s` and this many times its
    /// reference's own duration ([`reference_duration_s`](super::reference_duration_s)); 0
    /// keeps `sim.max_time_s` for every flight.
    pub time_limit_factor: f64,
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
    /// - `sim = SimConfig::default()`: 1 kHz, 600 s limit (the least any flight gets), our tuned
    ///   PID (see the module docs).
    /// - `waypoint_spacing_m = 1.0`: ours; about the waypoint density of the Original A\* row,
    ///   whose raw nodes are one cell (1–1.73 m) apart, 1.1 m on average on the paper's scenes.
    ///   The triplet follower's speed grows with the spacing (see docs/paper.md, Table 4): at the
    ///   raw path's own 1.1–1.2 m, DA\* and Original A\* take the same time to within 3 %.
    /// - `triplet_reach = TripletReach::Clearance { gain: 3.0, min_m: 0.1, speed }` with
    ///   `speed = Some(DEFAULT_SLACK_SPEED)` ([`FlyConfig::DEFAULT_TRIPLET_REACH`]): ours; keeps
    ///   the triplet rows clear of the UAV radius on 100 random scenes (`make verify-flight`)
    ///   and on the ten Table-4 scenes in a 3 m/s wind with 1 m/s gusts. The reach radius costs
    ///   1–2 % reach time against the paper's fixed 2 m (gain 2: 1–7 %, gain 1: 25–35 %); the
    ///   slack supervisor ([`SlackSpeed`], 1 /s, 0.3 m/s) adds 19–36 % on the ten Table-4 scenes,
    ///   calm or windy (see docs/paper.md, Table 4). Without it (`speed: None`) the calm scenes
    ///   stay clear and the windy ones do not.
    /// - `time_limit_factor = 4.0`: ours; room for a follower slower than its reference says
    ///   (on 100 city flights the trajectory follower reached within 1.00 times the profile's
    ///   duration; the triplet follower has no duration of its own to keep). The
    ///   600 s of `sim.max_time_s` stays the least limit, so short flights keep theirs.
    fn default() -> Self {
        Self {
            pipeline: PipelineConfig::default(),
            sim: SimConfig::default(),
            waypoint_spacing_m: 1.0,
            triplet_reach: Self::DEFAULT_TRIPLET_REACH,
            time_limit_factor: 4.0,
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
    /// [`Error::InvalidConfig`] when `waypoint_spacing_m` is not finite and positive or
    /// `time_limit_factor` not finite and ≥ 0; otherwise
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
        if !(self.time_limit_factor.is_finite() && self.time_limit_factor >= 0.0) {
            return Err(Error::InvalidConfig {
                field: "time_limit_factor",
                reason: format!(
                    "must be a finite number ≥ 0, got {}",
                    self.time_limit_factor
                ),
            });
        }
        self.triplet_reach.validate()?;
        self.pipeline.validate()?;
        self.sim.validate()?;
        Ok(())
    }

    /// The time limit of a flight whose reference takes `reference_duration_s` by its own
    /// account: the larger of `sim.max_time_s` and `time_limit_factor` times that.
    pub fn time_limit_s(&self, reference_duration_s: f64) -> f64 {
        let scaled = self.time_limit_factor * reference_duration_s;
        if scaled.is_finite() {
            self.sim.max_time_s.max(scaled)
        } else {
            self.sim.max_time_s
        }
    }
}
