//! The closed-loop simulation: follower → velocity PID → attitude/thrust allocation → guidance
//! model, at a fixed step.
use nalgebra::{Point3, Vector3};

use crate::check::positive;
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
        positive("max_time_s", self.max_time_s)?;
        positive("goal_tolerance_m", self.goal_tolerance_m)?;
        positive("goal_speed_mps", self.goal_speed_mps)?;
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
mod tests;
