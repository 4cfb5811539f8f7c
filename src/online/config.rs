//! [`ExploreConfig`]: the online loop's settings, and the sensor it flies with.

use dastar_nurbs::{SmoothingConfig, SpeedLimits};
use dastar_planner::{PlannerConfig, SimplifyConfig};
use dastar_quadsim::{
    DepthCamera, Lidar, LidarConfig, RayWorld, Scan, SensorPose, SimConfig, WindConfig,
};

use crate::{Error, Result};

/// The sensor the drone maps with.
#[derive(Clone, Debug)]
pub enum ExploreSensor {
    /// A spinning multi-beam `LiDAR`.
    Lidar(Lidar),
    /// A pinhole depth camera looking along the vehicle's heading.
    Depth(DepthCamera),
}

impl ExploreSensor {
    /// The default 16-beam `LiDAR` ([`LidarConfig::default`]).
    ///
    /// # Errors
    /// Never for the defaults; as [`Lidar::new`].
    pub fn default_lidar() -> Result<Self> {
        Ok(Self::Lidar(Lidar::new(LidarConfig::default())?))
    }

    /// Seconds between two scans.
    pub fn period_s(&self) -> f64 {
        match self {
            Self::Lidar(l) => l.period_s(),
            Self::Depth(c) => c.period_s(),
        }
    }

    /// The sensor's range limit, metres.
    pub fn range_m(&self) -> f64 {
        match self {
            Self::Lidar(l) => l.config().range_m,
            Self::Depth(c) => c.config().range_m,
        }
    }

    /// The ray directions in the sensor frame, in ray order.
    pub fn directions(&self) -> &[nalgebra::Vector3<f64>] {
        match self {
            Self::Lidar(l) => l.directions(),
            Self::Depth(c) => c.directions(),
        }
    }

    /// One scan of `world` from `pose` at time `t_s`.
    ///
    /// # Errors
    /// As [`Lidar::scan`] and [`DepthCamera::scan`].
    pub fn scan<W: RayWorld + ?Sized>(
        &self,
        world: &W,
        pose: &SensorPose,
        t_s: f64,
    ) -> Result<Scan> {
        Ok(match self {
            Self::Lidar(l) => l.scan(world, pose, t_s)?,
            Self::Depth(c) => c.scan(world, pose, t_s)?,
        })
    }
}

/// Settings of [`explore`](super::explore). Lengths in metres, times in seconds.
#[derive(Clone, Debug)]
pub struct ExploreConfig {
    /// Replans per second of simulated time. Default 10.
    pub replan_rate_hz: f64,
    /// Half the edge of the local window the committed trajectory is planned in, along x and y;
    /// half of it along z. Default 30.
    pub horizon_m: f64,
    /// The UAV's radius. Default 0.5.
    pub uav_radius_m: f64,
    /// Room kept beyond the radius for the follower's tracking error, wind and gusts: the
    /// committed trajectory keeps `uav_radius_m + tracking_margin_m` from every cell that is not
    /// known free. Default 0.3 (the follower strays up to about 0.26 m from curves profiled at
    /// 0.75 m spacing, `SpeedLimits::default`).
    pub tracking_margin_m: f64,
    /// Rays are integrated into the belief map up to this range (OctoMap's `maxrange`): a
    /// longer return clears its ray up to it and marks nothing. Default 50.
    pub map_range_m: f64,
    /// The assumed top speed of anything that moves, m/s: a return in a cell the map had seen
    /// free is a moving obstacle, and the committed trajectory keeps
    /// `uav_radius_m + tracking_margin_m + mover_speed_mps · min(t − t_seen, mover_horizon_s)`
    /// from it at every time `t` it passes. Default 1.
    pub mover_speed_mps: f64,
    /// How long a moving obstacle's return is kept, s. Default 3.
    pub mover_memory_s: f64,
    /// The margin around a mover's return grows for at most this long after it was seen, s.
    /// Past it the loop relies on seeing the mover again: every tick re-checks the committed
    /// trajectory and, when it is invalidated and nothing new passes, stops along it as soon as
    /// the limits allow. Default 3 (a tick plus the time to stop from 5 m/s at the tangential
    /// limit, 3.5 s, rounded down: a margin growing over a whole trajectory of 10 s or more
    /// leaves no room in a street with traffic).
    pub mover_horizon_s: f64,
    /// The loop ends with a hold when no extension has been found for this long while the drone
    /// is at rest at its committed stop (at once when the goal is enclosed). Default 10.
    pub hold_patience_s: f64,
    /// The simulated time limit. Default 1200.
    pub max_time_s: f64,
    /// The goal is reached within this distance, slower than 0.5 m/s. Default 0.5.
    pub goal_tolerance_m: f64,
    /// The planner of the global route on the belief (unknown space free) and of the local
    /// path in the window (unknown space occupied). Default [`PlannerConfig::density_aware`]
    /// with a budget of 5 M expansions (past it the loop reports "no route within budget").
    pub planner: PlannerConfig,
    /// Simplification of the local path. Default [`SimplifyConfig::default`].
    pub simplify: SimplifyConfig,
    /// The NURBS fit of the local path. Default [`SmoothingConfig::default`].
    pub smoothing: SmoothingConfig,
    /// Spacing of the dense known-free check along a committed trajectory. Default 0.25.
    pub check_spacing_m: f64,
    /// The vehicle, follower and controller; `max_time_s`, `initial_state` and the goal
    /// tolerance are the loop's own. Default: [`SimConfig::default`] with `dt_s = 0.002` and
    /// `log_every = 5` (a 100 Hz log).
    pub sim: SimConfig,
    /// Steady wind and gusts during the flight. Default calm.
    pub wind: WindConfig,
    /// Computes the length of the path a planner knowing the true map would fly (the path
    /// generator on the true world), for [`ExploreMetrics::optimum_length_m`]. Default on.
    ///
    /// [`ExploreMetrics::optimum_length_m`]: super::ExploreMetrics::optimum_length_m
    pub compute_optimum: bool,
}

impl Default for ExploreConfig {
    fn default() -> Self {
        Self {
            replan_rate_hz: 10.0,
            horizon_m: 30.0,
            uav_radius_m: 0.5,
            tracking_margin_m: 0.3,
            map_range_m: 50.0,
            mover_speed_mps: 1.0,
            mover_memory_s: 3.0,
            mover_horizon_s: 3.0,
            hold_patience_s: 10.0,
            max_time_s: 1200.0,
            goal_tolerance_m: 0.5,
            planner: PlannerConfig {
                max_expansions: Some(5_000_000),
                ..PlannerConfig::density_aware()
            },
            simplify: SimplifyConfig::default(),
            smoothing: SmoothingConfig::default(),
            check_spacing_m: 0.25,
            sim: SimConfig {
                dt_s: 0.002,
                log_every: 5,
                ..SimConfig::default()
            },
            wind: WindConfig::default(),
            compute_optimum: true,
        }
    }
}

impl ExploreConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the first field that is not finite and positive
    /// (`tracking_margin_m` may be 0), then as [`SimConfig::validate`] and
    /// [`SpeedLimits::validate`] for `limits`.
    pub fn validate(&self, limits: &SpeedLimits) -> Result<()> {
        let fields = [
            ("replan_rate_hz", self.replan_rate_hz),
            ("horizon_m", self.horizon_m),
            ("uav_radius_m", self.uav_radius_m),
            ("map_range_m", self.map_range_m),
            ("mover_speed_mps", self.mover_speed_mps),
            ("mover_memory_s", self.mover_memory_s),
            ("mover_horizon_s", self.mover_horizon_s),
            ("hold_patience_s", self.hold_patience_s),
            ("max_time_s", self.max_time_s),
            ("goal_tolerance_m", self.goal_tolerance_m),
            ("check_spacing_m", self.check_spacing_m),
        ];
        for (field, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidConfig {
                    field,
                    reason: format!("must be finite and positive, got {value}"),
                });
            }
        }
        if !(self.tracking_margin_m.is_finite() && self.tracking_margin_m >= 0.0) {
            return Err(Error::InvalidConfig {
                field: "tracking_margin_m",
                reason: format!(
                    "must be finite and at least 0, got {}",
                    self.tracking_margin_m
                ),
            });
        }
        if self.max_time_s / self.sim.dt_s > dastar_quadsim::MAX_SIM_STEPS {
            return Err(Error::InvalidConfig {
                field: "max_time_s",
                reason: format!(
                    "{} s at a {} s step is more than {:.0e} steps",
                    self.max_time_s,
                    self.sim.dt_s,
                    dastar_quadsim::MAX_SIM_STEPS
                ),
            });
        }
        self.sim.validate()?;
        self.wind.validate()?;
        limits.validate()?;
        Ok(())
    }

    /// The distance kept from every cell that is not known free.
    pub fn keep_out_m(&self) -> f64 {
        self.uav_radius_m + self.tracking_margin_m
    }
}
