//! Quadrotor simulation for dastar: the paper's §3 (MATLAB's multirotor guidance model flown by a
//! triplet waypoint follower and a velocity PID) and the flight metrics of its Table 4.
//!
//! - [`GuidanceModel`]: an open port of MATLAB UAV Toolbox's `multirotor` guidance model,
//!   `derivative` and a stable `step` (exact first-order lags, RK4 elsewhere), on MATLAB's
//!   13-element NED state arrays.
//! - [`TripletFollower`] (Eq. 9–10) and [`TrajectoryFollower`] (position and velocity
//!   feed-forward on a [`TimedReference`]) make velocity commands; [`VelocityPid`] (clamping
//!   anti-windup; [`PidGains::paper`] or our [`PidGains::default`]) turns them into accelerations;
//!   [`attitude_command`] turns those into roll, pitch, yaw-rate and thrust commands.
//! - [`simulate`] runs the loop at a fixed step until the goal or a time limit
//!   ([`Outcome::Reached`] / [`Outcome::TimedOut`]) and returns a [`Flight`] (the state log).
//! - [`FlightMetrics`]: distance, reach time, maximum and mean speed, tracking error against the
//!   reference curve, minimum clearance through a callback.
//! - [`McapLog`]: Foxglove-ready MCAP logs of a run.
//! - [`Lidar`] and [`DepthCamera`] ([`sensor`]): simulated range scans of any [`RayWorld`],
//!   cast in parallel with the same result for any thread count.
//!
//! This crate knows nothing of grids, planners or NURBS: the `dastar` facade converts its paths
//! and trajectories into [`Reference`]s and wires the obstacle distance into the metrics.
//!
//! # Frames: where NED becomes ENU
//!
//! Everything public is ENU (x east, y north, z up; body FLU), metres, seconds, radians —
//! except the [`GuidanceModel`] itself, whose [`derivative`](GuidanceModel::derivative) and
//! [`step`](GuidanceModel::step) take and return MATLAB's arrays in MATLAB's frames (world NED,
//! body FRD) so they can be compared with MATLAB line by line. States cross between the frames
//! in the `state` module ([`QuadState::from_ned`] / [`QuadState::to_ned`], the same map for the
//! simulation's log rows and for the position and velocity its loop feeds the follower), and
//! commands in [`attitude_command`], which takes the controller's ENU acceleration and returns
//! MATLAB's NED control array. [`Flight::states`] rows are ENU/FLU in MATLAB's column order.
//!
//! # Example
//! ```
//! use dastar_quadsim::{simulate, FlightMetrics, Outcome, Reference, SimConfig};
//! use nalgebra::Point3;
//!
//! // An L-shaped path sampled every metre, flown node by node as in the paper.
//! let mut waypoints: Vec<Point3<f64>> = (0..=20).map(|i| Point3::new(i as f64, 0.0, 5.0)).collect();
//! waypoints.extend((1..=10).map(|j| Point3::new(20.0, j as f64, 5.0)));
//! let flight = simulate(&Reference::Waypoints(waypoints.clone()), &SimConfig::default())?;
//! assert_eq!(flight.outcome, Outcome::Reached);
//!
//! let metrics = FlightMetrics::compute(&flight, &waypoints, Some(&|p: Point3<f64>| p.z))?;
//! assert!(metrics.distance_m > 25.0 && metrics.distance_m < 31.0);
//! assert!(metrics.max_speed_mps <= 5.0);
//! assert!(metrics.max_tracking_error_m < 1.5); // the follower cuts the corner
//! assert!(metrics.min_clearance_m.unwrap() > 4.5); // never below 4.5 m altitude
//! # Ok::<(), dastar_quadsim::SimError>(())
//! ```
#![warn(missing_docs)]

mod check;
mod control;
mod error;
mod follower;
mod guidance;
mod log;
mod metrics;
mod nearest;
mod reference;
pub mod sensor;
mod sim;
mod state;
mod wind;

pub use control::{AllocationConfig, PidGains, VelocityPid, YawPolicy, attitude_command};
pub use error::{Result, SimError};
pub use follower::{
    FollowerCommand, TrajectoryConfig, TrajectoryFollower, TripletConfig, TripletFollower,
    clamp_norm, triplet_weights,
};
pub use guidance::{
    CONTROL_LEN, CONTROL_PITCH, CONTROL_ROLL, CONTROL_THRUST, CONTROL_YAW_RATE, GuidanceConfig,
    GuidanceModel, MAX_STEP_S, STATE_LEN, STATE_P, STATE_PITCH, STATE_Q, STATE_R, STATE_ROLL,
    STATE_THRUST, STATE_YAW,
};
pub use log::{
    Box3, LineStyle, METRICS_SCHEMA_NAME, MOVER_COLOR, McapLog, McapLogOptions, OCCUPIED_COLOR,
    PathTopic, Rgba, TOPIC_METRICS, TOPIC_MOVERS, TOPIC_OBSTACLES, TOPIC_OCCUPIED_CELLS,
    TOPIC_PATH_RAW, TOPIC_PATH_SMOOTHED, TOPIC_PATH_WAYPOINTS, TOPIC_UAV_POSE,
    TOPIC_UAV_TRAJECTORY, UAV_FRAME, WORLD_FRAME,
};
pub use metrics::FlightMetrics;
pub use reference::{Reference, ReferenceSample, TimedReference};
pub use sensor::{
    DepthCamera, DepthCameraConfig, Lidar, LidarConfig, MAX_SCAN_RAYS, RayWorld, Scan, SensorPose,
};
pub use sim::{
    Flight, MAX_LOGGED_STATES, MAX_SIM_DT_S, MAX_SIM_STEPS, Outcome, SimConfig, simulate,
};
pub use state::{QuadState, wrap_angle};
pub use wind::{MAX_WIND_MPS, NoiseConfig, Wind, WindConfig};

/// The math crate dastar is built on, re-exported so users get the same version.
pub use nalgebra;
