//! The closed-loop simulation: follower → velocity PID → attitude/thrust allocation → guidance
//! model, at a fixed step.
use nalgebra::{Point3, Vector3};

use crate::guidance::{STATE_LEN, Stepper, enu_ned};
use crate::state::ned_to_row;
use crate::wind::{Gaussian, NoiseConfig, Wind, WindConfig};
use crate::{
    AllocationConfig, FollowerCommand, GuidanceConfig, GuidanceModel, PidGains, QuadState,
    Reference, Result, SimError, TrajectoryConfig, TrajectoryFollower, TripletConfig,
    TripletFollower, VelocityPid, YawPolicy, attitude_command,
};

/// Largest control/integration step [`simulate`] accepts, s.
pub const MAX_SIM_DT_S: f64 = 0.05;

/// The most steps a simulation may take (`max_time_s / dt_s`): 10⁸, half a minute of computing
/// or so. A smaller `dt_s` or a longer `max_time_s` would run for hours, so it is refused.
pub const MAX_SIM_STEPS: f64 = 1e8;

/// The most states a simulation may log (`max_time_s / dt_s / log_every`): 10⁷ rows of 13
/// numbers, about 1 GB.
pub const MAX_LOGGED_STATES: f64 = 1e7;

/// Everything [`simulate`] needs besides the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Fixed step of the controller and the model, s.
    pub dt_s: f64,
    /// Time limit, s: at it the flight ends with [`Outcome::TimedOut`].
    pub max_time_s: f64,
    /// Log every `log_every`-th step (1 = every step). The first and the last state are always
    /// logged.
    pub log_every: usize,
    /// The goal counts as reached within this distance of the reference's last point, m …
    pub goal_tolerance_m: f64,
    /// … at a speed below this, m/s.
    pub goal_speed_mps: f64,
    /// The vehicle.
    pub model: GuidanceConfig,
    /// The waypoint follower (for [`Reference::Waypoints`]).
    pub triplet: TripletConfig,
    /// The trajectory follower (for [`Reference::Timed`]).
    pub trajectory: TrajectoryConfig,
    /// The velocity PID.
    pub pid: PidGains,
    /// Tilt and thrust limits, yaw policy.
    pub allocation: AllocationConfig,
    /// Initial state; `None`: level hover at the reference's first point (at rest, thrust `m·g`,
    /// yaw as held by [`YawPolicy::Hold`], else 0).
    pub initial_state: Option<QuadState>,
    /// Steady wind and gusts, a force disturbance on the model ([`crate::WindConfig`]).
    pub wind: WindConfig,
    /// Measurement noise on the position and velocity the followers and the PID see.
    pub noise: NoiseConfig,
}

impl Default for SimConfig {
    /// - `dt_s = 0.001`: 1 kHz, a common autopilot outer-loop rate; halving it moves a 10 s
    ///   flight by well under 1 mm (tested).
    /// - `max_time_s = 600`: more than twice the paper's slowest flight (281 s, Table 4).
    /// - `log_every = 10`: a 100 Hz log, 250 s in 25 001 rows (2.8 MB).
    /// - `goal_tolerance_m = 0.3`, `goal_speed_mps = 0.5`: ours; the paper does not say when
    ///   its flights end. 0.3 m is under a third of a 1 m grid cell.
    /// - the vehicle, followers, PID and allocation at their own defaults
    ///   ([`GuidanceConfig::default`] is MATLAB's, [`TripletConfig::default`] the paper's,
    ///   [`PidGains::default`] ours — [`PidGains::paper`] is the paper's).
    /// - `initial_state = None`.
    /// - `wind`, `noise`: none ([`WindConfig::default`], [`NoiseConfig::default`]).
    fn default() -> Self {
        Self {
            dt_s: 0.001,
            max_time_s: 600.0,
            log_every: 10,
            goal_tolerance_m: 0.3,
            goal_speed_mps: 0.5,
            model: GuidanceConfig::default(),
            triplet: TripletConfig::default(),
            trajectory: TrajectoryConfig::default(),
            pid: PidGains::default(),
            allocation: AllocationConfig::default(),
            initial_state: None,
            wind: WindConfig::default(),
            noise: NoiseConfig::default(),
        }
    }
}

impl SimConfig {
    /// Checks every field and the nested configurations.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field when `dt_s` is not in `(0, MAX_SIM_DT_S]`
    /// ([`MAX_SIM_DT_S`]), `max_time_s`, `goal_tolerance_m` or `goal_speed_mps` is not finite
    /// and positive, `log_every` is 0, or `max_time_s / dt_s` exceeds [`MAX_SIM_STEPS`] (field
    /// `dt_s`) or the logged states [`MAX_LOGGED_STATES`] (field `log_every`);
    /// [`SimError::NonFinite`] for a non-finite initial state;
    /// otherwise as the nested configurations' `validate`.
    pub fn validate(&self) -> Result<()> {
        let invalid =
            |name: &'static str, reason: String| Err(SimError::InvalidInput { name, reason });
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= MAX_SIM_DT_S) {
            return invalid(
                "dt_s",
                format!(
                    "must be finite and in (0, {MAX_SIM_DT_S}] s, got {}",
                    self.dt_s
                ),
            );
        }
        for (name, value) in [
            ("max_time_s", self.max_time_s),
            ("goal_tolerance_m", self.goal_tolerance_m),
            ("goal_speed_mps", self.goal_speed_mps),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return invalid(name, format!("must be finite and positive, got {value}"));
            }
        }
        if self.log_every == 0 {
            return invalid("log_every", "must be at least 1, got 0".to_owned());
        }
        let steps = self.max_time_s / self.dt_s;
        if steps > MAX_SIM_STEPS {
            return invalid(
                "dt_s",
                format!(
                    "max_time_s / dt_s = {steps:.3e} steps, more than the {MAX_SIM_STEPS:.0e} a \
                     simulation may take (dt_s {}, max_time_s {})",
                    self.dt_s, self.max_time_s
                ),
            );
        }
        if steps / self.log_every as f64 > MAX_LOGGED_STATES {
            return invalid(
                "log_every",
                format!(
                    "{:.3e} logged states ({steps:.3e} steps, every {}th logged), more than \
                     {MAX_LOGGED_STATES:.0e}",
                    steps / self.log_every as f64,
                    self.log_every
                ),
            );
        }
        if let Some(initial) = &self.initial_state
            && let Some(index) = initial.to_row().iter().position(|x| !x.is_finite())
        {
            return Err(SimError::NonFinite {
                name: "initial_state",
                index,
            });
        }
        self.model.validate()?;
        self.triplet.validate()?;
        self.trajectory.validate()?;
        self.pid.validate()?;
        self.wind.validate()?;
        self.noise.validate()?;
        self.allocation.validate()
    }
}

/// How a flight ended. Neither is an error: the caller asked how it would go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// Within the goal tolerance of the last point, slower than the goal speed, and on the final
    /// stretch of the reference (last waypoint current; or the timed reference within the goal
    /// tolerance of its end along its own path).
    Reached,
    /// The time limit came first.
    TimedOut,
}

/// A simulated flight: the state log and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// Time of each logged state, s (from 0, increasing).
    pub t_s: Vec<f64>,
    /// Logged states, one row per time, in MATLAB's order
    /// `[x y z vx vy vz yaw pitch roll p q r thrust]` but ENU/FLU frames: columns 0–2 position
    /// ENU (m), 3–5 velocity ENU (m/s), 6–8 ZYX Euler angles of world (ENU) from body (FLU)
    /// (rad, yaw from east counter-clockwise, wrapped to `(−π, π]`), 9–11 body rates about the
    /// FLU axes (rad/s), 12 thrust (N). [`QuadState::from_row`] reads a row;
    /// [`QuadState::from_ned`] converts MATLAB's own layout.
    pub states: Vec<[f64; STATE_LEN]>,
    /// How the flight ended.
    pub outcome: Outcome,
    /// Time at which the goal was reached (`Some` exactly when `outcome` is
    /// [`Outcome::Reached`]), s.
    pub reach_time_s: Option<f64>,
    /// The step the flight was simulated with, s.
    pub dt_s: f64,
    /// Steps simulated.
    pub steps: usize,
}

impl Flight {
    /// Number of logged states.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether nothing was logged ([`simulate`] always logs at least the initial state).
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// Time of the last logged state, s (0 when empty).
    pub fn end_time_s(&self) -> f64 {
        self.t_s.last().copied().unwrap_or(0.0)
    }

    /// Logged position `i`, ENU.
    pub fn position(&self, i: usize) -> Point3<f64> {
        let s = &self.states[i];
        Point3::new(s[0], s[1], s[2])
    }

    /// Logged velocity `i`, ENU.
    pub fn velocity(&self, i: usize) -> Vector3<f64> {
        let s = &self.states[i];
        Vector3::new(s[3], s[4], s[5])
    }

    /// Logged state `i`.
    pub fn state(&self, i: usize) -> QuadState {
        QuadState::from_row(&self.states[i])
    }

    /// The logged positions in order.
    pub fn positions(&self) -> impl ExactSizeIterator<Item = Point3<f64>> + '_ {
        self.states.iter().map(|s| Point3::new(s[0], s[1], s[2]))
    }
}

/// The follower of a run, and how to tell that it is on the final stretch.
enum Guide<'a> {
    Triplet(TripletFollower),
    Trajectory {
        follower: TrajectoryFollower<'a>,
        /// Arc length of the reference from sample i to its end, m.
        remaining_m: Vec<f64>,
        /// Reference time at simulation time 0 (its first sample's time), s.
        t_offset_s: f64,
    },
}

impl<'a> Guide<'a> {
    fn new(reference: &'a Reference, config: &SimConfig) -> Result<Self> {
        Ok(match reference {
            Reference::Waypoints(points) => {
                Guide::Triplet(TripletFollower::new(points.clone(), config.triplet)?)
            }
            Reference::WaypointsWithReach {
                waypoints,
                reach_m,
                speed_mps,
            } => {
                let follower = TripletFollower::with_reach(
                    waypoints.clone(),
                    reach_m.clone(),
                    config.triplet,
                )?;
                Guide::Triplet(match speed_mps {
                    Some(v) => follower.with_speed_limits(v.clone())?,
                    None => follower,
                })
            }
            Reference::Timed(timed) => {
                let mut remaining_m = vec![0.0; timed.len()];
                for i in (0..timed.len().saturating_sub(1)).rev() {
                    remaining_m[i] =
                        remaining_m[i + 1] + (timed.position[i + 1] - timed.position[i]).norm();
                }
                Guide::Trajectory {
                    follower: TrajectoryFollower::new(timed, config.trajectory)?,
                    remaining_m,
                    t_offset_s: timed.t_s[0],
                }
            }
        })
    }

    /// The command at simulation time `t_s`, and whether the reference is on its final
    /// stretch (last waypoint current; or the timed reference within `tolerance_m` of its end,
    /// measured along its own path, so a loop is not finished at its start).
    fn command(
        &mut self,
        t_s: f64,
        position: Point3<f64>,
        tolerance_m: f64,
    ) -> (FollowerCommand, bool) {
        match self {
            Guide::Triplet(follower) => {
                let command = follower.command(position);
                (command, follower.on_last_waypoint())
            }
            Guide::Trajectory {
                follower,
                remaining_m,
                t_offset_s,
            } => {
                let (command, sample, cursor) =
                    follower.command_and_sample(t_s + *t_offset_s, position);
                let remaining = remaining_m.get(cursor + 1).map_or(0.0, |r| {
                    r + (follower.reference().position[cursor + 1] - sample.position).norm()
                });
                (command, remaining <= tolerance_m)
            }
        }
    }
}

/// What the guidance loop measures: the true position and velocity, plus noise if any.
fn measure(
    sensor: Option<&mut Gaussian>,
    noise: &NoiseConfig,
    position: Point3<f64>,
    velocity: Vector3<f64>,
) -> (Point3<f64>, Vector3<f64>) {
    match sensor {
        Some(g) => (
            position + g.vector() * noise.position_sigma_m,
            velocity + g.vector() * noise.velocity_sigma_mps,
        ),
        None => (position, velocity),
    }
}

/// Adds the wind's push over one step to the NED `state`, then advances the gusts. The push is
/// held over the step; the translational equations are linear in it, so this is exact.
fn push(wind: &mut Wind, state: &mut [f64; STATE_LEN], dt: f64) {
    let push = enu_ned(wind.acceleration_mps2());
    for axis in 0..3 {
        state[axis] += 0.5 * push[axis] * dt * dt;
        state[3 + axis] += push[axis] * dt;
    }
    wind.advance();
}

/// Flies `reference` from its first point: waypoints with the [`TripletFollower`], a timed
/// reference with the [`TrajectoryFollower`]; then the [`VelocityPid`], [`attitude_command`]
/// and the [`GuidanceModel`], all at the fixed step `config.dt_s`, until the goal is reached
/// ([`Outcome::Reached`]) or `config.max_time_s` passes ([`Outcome::TimedOut`]).
///
/// The per-step path allocates nothing (the log grows amortised). A timed reference's clock is
/// the simulation clock shifted so that its first sample is at `t = 0`.
///
/// # Errors
/// As [`SimConfig::validate`] and [`Reference::validate`], checked before any work;
/// [`SimError::Diverged`] if the state becomes non-finite.
///
/// # Example
/// ```
/// use dastar_quadsim::{simulate, Outcome, Reference, SimConfig};
/// use nalgebra::Point3;
///
/// let square = Reference::Waypoints(vec![
///     Point3::new(0.0, 0.0, 2.0),
///     Point3::new(10.0, 0.0, 2.0),
///     Point3::new(10.0, 10.0, 2.0),
///     Point3::new(0.0, 10.0, 2.0),
/// ]);
/// let flight = simulate(&square, &SimConfig::default())?;
/// assert_eq!(flight.outcome, Outcome::Reached);
/// let end = flight.position(flight.len() - 1);
/// assert!((end - Point3::new(0.0, 10.0, 2.0)).norm() <= 0.3);
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
pub fn simulate(reference: &Reference, config: &SimConfig) -> Result<Flight> {
    config.validate()?;
    reference.validate()?;
    let (Some(start), Some(goal)) = (reference.start(), reference.goal()) else {
        return Err(SimError::EmptyInput { name: "reference" });
    };
    let model = GuidanceModel::new(config.model)?;
    let mut pid = VelocityPid::new(config.pid)?;
    let mut guide = Guide::new(reference, config)?;
    let initial = config.initial_state.unwrap_or_else(|| {
        let yaw = match config.allocation.yaw {
            YawPolicy::Hold { yaw_rad } => yaw_rad,
            YawPolicy::FaceVelocity { .. } => 0.0,
        };
        QuadState::hover(start, yaw, &config.model)
    });

    let dt = config.dt_s;
    let stepper = Stepper::new(&model, dt);
    // The step count, robust to 250 / 0.001 = 250000.00000000003.
    let max_steps = (config.max_time_s / dt - 1e-9).ceil().max(1.0) as usize;
    let capacity = (max_steps / config.log_every + 2).min(1 << 16);
    let mut t_log = Vec::with_capacity(capacity);
    let mut states = Vec::with_capacity(capacity);

    let mut state = initial.to_ned();
    t_log.push(0.0);
    states.push(ned_to_row(&state));
    let mut step = 0usize;
    let mut reach_time_s = None;
    let tolerance_sq = config.goal_tolerance_m * config.goal_tolerance_m;
    // Disturbances only when asked for, so a calm, noiseless flight is the plain model's.
    let mut wind = if config.wind.is_calm() {
        None
    } else {
        Some(Wind::new(config.wind, dt)?)
    };
    let noise = config.noise;
    let mut sensor = (!noise.is_silent()).then(|| Gaussian::new(noise.seed));
    loop {
        let t = step as f64 * dt;
        let position = Point3::new(state[1], state[0], -state[2]);
        let velocity = Vector3::new(state[4], state[3], -state[5]);
        let (measured_position, measured_velocity) =
            measure(sensor.as_mut(), &noise, position, velocity);
        let (command, final_stretch) = guide.command(t, measured_position, config.goal_tolerance_m);
        if final_stretch
            && (position - goal).norm_squared() <= tolerance_sq
            && velocity.norm() < config.goal_speed_mps
        {
            reach_time_s = Some(t);
            break;
        }
        if step >= max_steps {
            break;
        }
        let acceleration = pid.update(
            command.velocity_mps,
            measured_velocity,
            command.acceleration_mps2,
            dt,
        );
        let control = attitude_command(acceleration, &state, &config.model, &config.allocation);
        stepper.advance(&model, &mut state, &control);
        if let Some(wind) = wind.as_mut() {
            push(wind, &mut state, dt);
        }
        step += 1;
        if !(state[0].is_finite()
            && state[1].is_finite()
            && state[2].is_finite()
            && state[6].is_finite())
        {
            return Err(SimError::Diverged {
                t_s: step as f64 * dt,
            });
        }
        if step.is_multiple_of(config.log_every) {
            t_log.push(step as f64 * dt);
            states.push(ned_to_row(&state));
        }
    }
    // Always log the final state.
    let t_end = step as f64 * dt;
    if t_log.last().is_none_or(|&t| t < t_end) {
        t_log.push(t_end);
        states.push(ned_to_row(&state));
    }
    Ok(Flight {
        t_s: t_log,
        states,
        outcome: if reach_time_s.is_some() {
            Outcome::Reached
        } else {
            Outcome::TimedOut
        },
        reach_time_s,
        dt_s: dt,
        steps: step,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FlightMetrics, TimedReference};
    use approx::assert_relative_eq;

    fn square() -> Vec<Point3<f64>> {
        vec![
            Point3::new(0.0, 0.0, 2.0),
            Point3::new(10.0, 0.0, 2.0),
            Point3::new(10.0, 10.0, 2.0),
            Point3::new(0.0, 10.0, 2.0),
            Point3::new(0.0, 0.0, 2.0),
        ]
    }

    /// A circle of radius `r` at `speed`, ramped up and down smoothly, as a timed reference.
    fn circle(r: f64, speed: f64, laps: f64) -> TimedReference {
        // Arc length s(t) with a cosine speed ramp of `ramp` seconds at both ends.
        let ramp = 3.0;
        let cruise = (laps * std::f64::consts::TAU * r - speed * ramp) / speed;
        let total = 2.0 * ramp + cruise;
        let n = 2000;
        let mut t_s = Vec::new();
        let mut position = Vec::new();
        let mut velocity = Vec::new();
        for i in 0..=n {
            let t = total * i as f64 / n as f64;
            let (s, v) = if t < ramp {
                let x = t / ramp;
                (
                    speed * ramp * (x - (std::f64::consts::PI * x).sin() / std::f64::consts::PI)
                        / 2.0,
                    speed * (1.0 - (std::f64::consts::PI * x).cos()) / 2.0,
                )
            } else if t < ramp + cruise {
                (speed * ramp / 2.0 + speed * (t - ramp), speed)
            } else {
                let x = (t - ramp - cruise) / ramp;
                (
                    speed * ramp / 2.0
                        + speed * cruise
                        + speed
                            * ramp
                            * (x + (std::f64::consts::PI * x).sin() / std::f64::consts::PI)
                            / 2.0,
                    speed * (1.0 + (std::f64::consts::PI * x).cos()) / 2.0,
                )
            };
            let phase = s / r;
            t_s.push(t);
            position.push(Point3::new(r * phase.sin(), r * (1.0 - phase.cos()), 3.0));
            velocity.push(Vector3::new(v * phase.cos(), v * phase.sin(), 0.0));
        }
        TimedReference::new(t_s, position, velocity).unwrap()
    }

    #[test]
    fn square_path_is_reached_and_times_out_when_short_of_time() {
        let reference = Reference::Waypoints(square());
        let flight = simulate(&reference, &SimConfig::default()).unwrap();
        assert_eq!(flight.outcome, Outcome::Reached);
        let reach = flight.reach_time_s.unwrap();
        assert_relative_eq!(reach, flight.end_time_s());
        // 40 m of square: at most 5 m/s, so at least 8 s.
        assert!(reach > 8.0 && reach < 60.0, "reached in {reach} s");
        let end = flight.state(flight.len() - 1);
        assert!((end.position_enu - Point3::new(0.0, 0.0, 2.0)).norm() <= 0.3);
        assert!(end.speed_mps() < 0.5);
        // Same flight, not enough time.
        let short = SimConfig {
            max_time_s: reach / 2.0,
            ..SimConfig::default()
        };
        let flight = simulate(&reference, &short).unwrap();
        assert_eq!(flight.outcome, Outcome::TimedOut);
        assert_eq!(flight.reach_time_s, None);
        assert_relative_eq!(flight.end_time_s(), reach / 2.0, epsilon = 1e-3);
    }

    #[test]
    fn speed_limits_slow_the_triplet_flight_where_they_apply() {
        // A 40 m straight line of 1 m waypoints, limited to 0.5 m/s between x = 15 and 25.
        let waypoints: Vec<Point3<f64>> = (0..=40)
            .map(|i| Point3::new(f64::from(i), 0.0, 2.0))
            .collect();
        let slow = |p: &Point3<f64>| (15.0..=25.0).contains(&p.x);
        let speed_mps = waypoints
            .iter()
            .map(|p| if slow(p) { 0.5 } else { f64::INFINITY })
            .collect();
        let reach_m = vec![2.0; waypoints.len()];
        let plain = simulate(
            &Reference::WaypointsWithReach {
                waypoints: waypoints.clone(),
                reach_m: reach_m.clone(),
                speed_mps: None,
            },
            &SimConfig::default(),
        )
        .unwrap();
        let limited = simulate(
            &Reference::WaypointsWithReach {
                waypoints,
                reach_m,
                speed_mps: Some(speed_mps),
            },
            &SimConfig::default(),
        )
        .unwrap();
        assert_eq!(limited.outcome, Outcome::Reached);
        // Inside the slow stretch (well past its start, where it brakes) it keeps the limit…
        let speed_in = |f: &Flight, lo: f64, hi: f64| {
            (0..f.len())
                .filter(|&i| (lo..hi).contains(&f.position(i).x))
                .map(|i| f.velocity(i).norm())
                .fold(0.0, f64::max)
        };
        assert!(speed_in(&limited, 17.0, 22.0) < 0.55);
        assert!(speed_in(&plain, 17.0, 22.0) > 1.0);
        // …and outside it flies as fast as without limits.
        assert!(speed_in(&limited, 30.0, 35.0) > 0.9 * speed_in(&plain, 30.0, 35.0));
        assert!(limited.reach_time_s.unwrap() > plain.reach_time_s.unwrap() + 10.0);
    }

    #[test]
    fn log_layout() {
        let config = SimConfig {
            log_every: 7,
            ..SimConfig::default()
        };
        let flight = simulate(&Reference::Waypoints(square()), &config).unwrap();
        assert_eq!(flight.t_s.len(), flight.states.len());
        assert_relative_eq!(flight.t_s[0], 0.0);
        assert_relative_eq!(flight.t_s[1], 0.007, epsilon = 1e-12);
        assert_eq!(
            flight.states.len(),
            flight.steps / 7 + 1 + usize::from(!flight.steps.is_multiple_of(7))
        );
        assert!(flight.t_s.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(flight.position(0), Point3::new(0.0, 0.0, 2.0));
        // Columns 0–5 ENU: the vehicle climbs nowhere and flies east first.
        let i = flight.t_s.iter().position(|&t| t >= 1.0).unwrap();
        assert!(flight.velocity(i).x > 0.5);
        assert!(flight.states.iter().all(|s| (s[2] - 2.0).abs() < 0.2));
    }

    #[test]
    fn trajectory_follower_tracks_a_circle() {
        // 5 m/s on a 15 m circle: 1.67 m/s² centripetal.
        let reference = circle(15.0, 5.0, 1.0);
        let samples: Vec<Point3<f64>> = reference.position.clone();
        let flight = simulate(&Reference::Timed(reference.clone()), &SimConfig::default()).unwrap();
        assert_eq!(flight.outcome, Outcome::Reached);
        let metrics = FlightMetrics::compute(&flight, &samples, None).unwrap();
        assert!(
            metrics.max_tracking_error_m < 0.05,
            "max error {} m",
            metrics.max_tracking_error_m
        );
        assert!(
            metrics.max_speed_mps > 4.9 && metrics.max_speed_mps < 5.1,
            "{}",
            metrics.max_speed_mps
        );
        // Reached within 1.3× the reference's duration (in fact within a second of it).
        let reach = flight.reach_time_s.unwrap();
        assert!(reach < 1.3 * reference.duration_s());
        assert!(
            reach > reference.duration_s() - 1.0 && reach < reference.duration_s() + 1.0,
            "{reach}"
        );
    }

    /// The triplet follower on dense samples of the same circle, with the paper's PID gains
    /// and with ours.
    #[test]
    fn triplet_follower_on_dense_samples_with_both_gain_sets() {
        let reference = circle(15.0, 5.0, 1.0);
        let dense: Vec<Point3<f64>> = reference.position.iter().step_by(4).copied().collect();
        let ours = simulate(&Reference::Waypoints(dense.clone()), &SimConfig::default()).unwrap();
        assert_eq!(ours.outcome, Outcome::Reached);
        let m_ours = FlightMetrics::compute(&ours, &dense, None).unwrap();
        let paper = SimConfig {
            pid: PidGains::paper(),
            ..SimConfig::default()
        };
        let flight_paper = simulate(&Reference::Waypoints(dense.clone()), &paper).unwrap();
        let m_paper = FlightMetrics::compute(&flight_paper, &dense, None).unwrap();
        // Ours hugs the curve; the paper's gains lag far behind and cut across it.
        assert!(
            m_ours.max_tracking_error_m < 0.5,
            "ours: {}",
            m_ours.max_tracking_error_m
        );
        assert!(
            m_paper.max_tracking_error_m > 2.0 * m_ours.max_tracking_error_m,
            "paper: {}",
            m_paper.max_tracking_error_m
        );
    }

    /// The paper's PID gains under the triplet follower: an unstable cascade (Routh–Hurwitz,
    /// see [`PidGains`]); the vehicle overshoots a straight 60 m line's end and keeps
    /// oscillating, held only by the speed and tilt limits. Ours settles.
    #[test]
    fn paper_gains_oscillate_under_the_triplet_follower() {
        let (kp, ki, kd, kp_pos) = (0.08, 0.01, 0.01, 0.7);
        let (k, i) = (kp / (1.0 + kd), ki / (1.0 + kd));
        assert!(k * (k * kp_pos + i) < i * kp_pos, "Routh–Hurwitz: unstable");
        let line: Vec<Point3<f64>> = (0..=60)
            .map(|i| Point3::new(f64::from(i), 0.0, 5.0))
            .collect();
        let paper = SimConfig {
            pid: PidGains::paper(),
            max_time_s: 300.0,
            log_every: 100,
            ..SimConfig::default()
        };
        let flight = simulate(&Reference::Waypoints(line.clone()), &paper).unwrap();
        assert_eq!(flight.outcome, Outcome::TimedOut);
        let x: Vec<f64> = flight.positions().map(|p| p.x).collect();
        let overshoot = x.iter().copied().fold(f64::MIN, f64::max) - 60.0;
        assert!(overshoot > 5.0, "overshoot {overshoot} m");
        // Still swinging by more than ±10 m about the goal in the last 100 s.
        let late = &x[x.len() - 1000..];
        let swing = late.iter().copied().fold(f64::MIN, f64::max)
            - late.iter().copied().fold(f64::MAX, f64::min);
        assert!(swing > 20.0, "late swing {swing} m");
        let ours = simulate(&Reference::Waypoints(line), &SimConfig::default()).unwrap();
        assert_eq!(ours.outcome, Outcome::Reached);
        assert!(ours.positions().all(|p| p.x < 60.3));
    }

    #[test]
    fn halving_the_step_changes_a_closed_loop_flight_by_under_a_millimetre() {
        // ~7 s of flight, then hovering at the goal until t = 10 s.
        let reference = circle(5.0, 2.0, 0.25);
        assert!(reference.duration_s() < 8.0);
        let run = |dt: f64| {
            let config = SimConfig {
                dt_s: dt,
                max_time_s: 10.0,
                goal_tolerance_m: 1e-9,
                goal_speed_mps: 1e-9,
                log_every: 1,
                ..SimConfig::default()
            };
            let flight = simulate(&Reference::Timed(reference.clone()), &config).unwrap();
            assert_eq!(flight.outcome, Outcome::TimedOut);
            assert_relative_eq!(flight.end_time_s(), 10.0, epsilon = 1e-9);
            flight
        };
        let a = run(0.001);
        let b = run(0.0005);
        let moved = (a.position(a.len() - 1) - b.position(b.len() - 1)).norm();
        assert!(moved < 1e-3, "final positions differ by {moved} m");
        // Along the way too (same instants: every other row of b).
        let worst = (0..a.len())
            .map(|i| (a.position(i) - b.position(2 * i)).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "worst {worst} m");
    }

    /// A steady 3 m/s wind with 1 m/s RMS gusts pushes the vehicle off a calm flight's path, but
    /// the trajectory follower (the PID's integral takes the steady push) stays within 0.2 m;
    /// the same seed gives the same flight, another seed another.
    #[test]
    fn wind_pushes_but_the_trajectory_follower_holds() {
        let reference = Reference::Timed(circle(15.0, 5.0, 1.0));
        let samples = circle(15.0, 5.0, 1.0).position;
        let windy = |seed: u64| SimConfig {
            wind: WindConfig {
                steady_mps: Vector3::new(3.0, 0.0, 0.0),
                gust_rms_mps: 1.0,
                seed,
                ..WindConfig::default()
            },
            ..SimConfig::default()
        };
        let calm = simulate(&reference, &SimConfig::default()).unwrap();
        let a = simulate(&reference, &windy(1)).unwrap();
        let b = simulate(&reference, &windy(1)).unwrap();
        let c = simulate(&reference, &windy(2)).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.states, c.states);
        let m_calm = FlightMetrics::compute(&calm, &samples, None).unwrap();
        let m = FlightMetrics::compute(&a, &samples, None).unwrap();
        assert_eq!(a.outcome, Outcome::Reached);
        assert!(m.max_tracking_error_m < 0.2, "{}", m.max_tracking_error_m);
        assert!(
            m.rms_tracking_error_m > 2.0 * m_calm.rms_tracking_error_m,
            "{} vs calm {}",
            m.rms_tracking_error_m,
            m_calm.rms_tracking_error_m
        );
    }

    /// A constant push on a vehicle left alone (thrust held at hover, level): the position
    /// moves by exactly a·t²/2, as the step's closed form says.
    #[test]
    fn steady_push_integrates_exactly() {
        // Zero PID gains and no follower pull: one waypoint far away, kp_pos tiny.
        let config = SimConfig {
            wind: WindConfig {
                steady_mps: Vector3::new(0.0, 2.0, 0.0),
                ..WindConfig::default()
            },
            pid: PidGains {
                kp: 0.0,
                ki: 0.0,
                kd: 0.0,
                ..PidGains::default()
            },
            max_time_s: 2.0,
            log_every: 1,
            ..SimConfig::default()
        };
        let start = Point3::new(0.0, 0.0, 5.0);
        let flight = simulate(
            &Reference::Waypoints(vec![start, Point3::new(100.0, 0.0, 5.0)]),
            &config,
        )
        .unwrap();
        let end = flight.position(flight.len() - 1);
        // 0.3 /s · 2 m/s = 0.6 m/s² north for 2 s: 1.2 m.
        assert_relative_eq!(end.y, 0.5 * 0.6 * 4.0, epsilon = 1e-9);
        assert_relative_eq!(end.x, 0.0, epsilon = 1e-9);
    }

    /// Measurement noise reaches the loop (the flight changes) but not the log's truth, and is
    /// reproducible by seed.
    #[test]
    fn measurement_noise_is_seeded() {
        let reference = Reference::Timed(circle(5.0, 2.0, 0.25));
        let noisy = |seed: u64| SimConfig {
            noise: NoiseConfig {
                position_sigma_m: 0.02,
                velocity_sigma_mps: 0.05,
                seed,
            },
            ..SimConfig::default()
        };
        let calm = simulate(&reference, &SimConfig::default()).unwrap();
        let a = simulate(&reference, &noisy(3)).unwrap();
        assert_eq!(a, simulate(&reference, &noisy(3)).unwrap());
        assert_ne!(a.states, calm.states);
        assert_ne!(a.states, simulate(&reference, &noisy(4)).unwrap().states);
        let samples = circle(5.0, 2.0, 0.25).position;
        let m = FlightMetrics::compute(&a, &samples, None).unwrap();
        assert!(m.max_tracking_error_m < 0.15, "{}", m.max_tracking_error_m);
    }

    #[test]
    fn start_at_goal_is_reached_at_once() {
        let flight = simulate(
            &Reference::Waypoints(vec![Point3::new(1.0, 2.0, 3.0)]),
            &SimConfig::default(),
        )
        .unwrap();
        assert_eq!(flight.outcome, Outcome::Reached);
        assert_eq!(flight.reach_time_s, Some(0.0));
        assert_eq!(flight.len(), 1);
    }

    #[test]
    fn loop_reference_is_not_reached_at_the_start() {
        let flight = simulate(
            &Reference::Timed(circle(5.0, 2.0, 1.0)),
            &SimConfig::default(),
        )
        .unwrap();
        assert_eq!(flight.outcome, Outcome::Reached);
        assert!(flight.reach_time_s.unwrap() > 10.0);
    }

    #[test]
    fn rejects_bad_dt() {
        let reference = Reference::Waypoints(square());
        for dt in [0.0, -0.001, f64::NAN, 0.1] {
            let config = SimConfig {
                dt_s: dt,
                ..SimConfig::default()
            };
            assert!(matches!(
                simulate(&reference, &config),
                Err(SimError::InvalidInput { name: "dt_s", .. })
            ));
        }
    }

    #[test]
    fn refuses_simulations_too_long_to_run_or_log() {
        let long = SimConfig {
            dt_s: 1e-300,
            ..SimConfig::default()
        };
        assert!(matches!(
            long.validate(),
            Err(SimError::InvalidInput { name: "dt_s", .. })
        ));
        let logged = SimConfig {
            dt_s: 1e-5,
            log_every: 1,
            ..SimConfig::default()
        };
        assert!(matches!(
            logged.validate(),
            Err(SimError::InvalidInput {
                name: "log_every",
                ..
            })
        ));
        // The paper's flights at 1 kHz, every state logged, are fine.
        let paper = SimConfig {
            dt_s: 1e-3,
            log_every: 1,
            ..SimConfig::default()
        };
        assert!(paper.validate().is_ok());
    }

    #[test]
    fn rejects_bad_max_time() {
        let reference = Reference::Waypoints(square());
        for max_time_s in [0.0, -1.0, f64::INFINITY] {
            let config = SimConfig {
                max_time_s,
                ..SimConfig::default()
            };
            assert!(matches!(
                simulate(&reference, &config),
                Err(SimError::InvalidInput {
                    name: "max_time_s",
                    ..
                })
            ));
        }
    }

    #[test]
    fn rejects_nan_gains() {
        let reference = Reference::Waypoints(square());
        let config = SimConfig {
            pid: PidGains {
                kp: f64::NAN,
                ..PidGains::default()
            },
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput { name: "kp", .. })
        ));
        let config = SimConfig {
            triplet: TripletConfig {
                kp_pos: f64::NAN,
                ..TripletConfig::default()
            },
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput { name: "kp_pos", .. })
        ));
        let config = SimConfig {
            model: GuidanceConfig {
                p_thrust: f64::NAN,
                ..GuidanceConfig::default()
            },
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput {
                name: "p_thrust",
                ..
            })
        ));
    }

    #[test]
    fn rejects_empty_waypoints() {
        assert!(matches!(
            simulate(&Reference::Waypoints(vec![]), &SimConfig::default()),
            Err(SimError::EmptyInput { name: "waypoints" })
        ));
    }

    #[test]
    fn rejects_mismatched_reference_arrays() {
        let reference = TimedReference {
            t_s: vec![0.0, 1.0],
            position: vec![Point3::origin(); 2],
            velocity: vec![Vector3::zeros()],
        };
        assert!(matches!(
            simulate(&Reference::Timed(reference), &SimConfig::default()),
            Err(SimError::LengthMismatch {
                name: "velocity",
                expected: 2,
                found: 1
            })
        ));
    }

    #[test]
    fn rejects_bad_log_and_goal_settings() {
        let reference = Reference::Waypoints(square());
        let config = SimConfig {
            log_every: 0,
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput {
                name: "log_every",
                ..
            })
        ));
        let config = SimConfig {
            goal_tolerance_m: f64::NAN,
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput {
                name: "goal_tolerance_m",
                ..
            })
        ));
        let config = SimConfig {
            goal_speed_mps: 0.0,
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput {
                name: "goal_speed_mps",
                ..
            })
        ));
    }

    #[test]
    fn rejects_non_finite_initial_state() {
        let initial = QuadState {
            thrust_n: f64::NAN,
            ..QuadState::default()
        };
        let config = SimConfig {
            initial_state: Some(initial),
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&Reference::Waypoints(square()), &config),
            Err(SimError::NonFinite {
                name: "initial_state",
                index: 12
            })
        ));
    }
}
