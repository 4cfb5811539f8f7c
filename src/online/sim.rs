//! The simulated vehicle of the online loop: the quadrotor model flown by the trajectory
//! follower and the velocity PID, stepped a slice at a time so the loop can sense and replan
//! between slices (the same chain as [`dastar_quadsim::simulate`], which runs a whole flight).

use nalgebra::{Point3, Vector3};

use crate::Result;
use crate::quadsim::{
    GuidanceModel, QuadState, STATE_LEN, SimConfig, SimError, TimedReference, TrajectoryFollower,
    VelocityPid, Wind, WindConfig, attitude_command,
};

/// The vehicle, its controller and the log of its states.
pub(super) struct Vehicle {
    config: SimConfig,
    model: GuidanceModel,
    pid: VelocityPid,
    wind: Option<Wind>,
    /// MATLAB's NED state array.
    state: [f64; STATE_LEN],
    step: usize,
    /// Logged times and ENU state rows.
    pub t_log: Vec<f64>,
    pub states: Vec<[f64; STATE_LEN]>,
}

impl Vehicle {
    /// A vehicle hovering at `start`.
    pub fn new(start: Point3<f64>, config: &SimConfig, wind: WindConfig) -> Result<Self> {
        let model = GuidanceModel::new(config.model)?;
        let state = QuadState::hover(start, 0.0, &config.model).to_ned();
        let wind = if wind.is_calm() {
            None
        } else {
            Some(Wind::new(wind, config.dt_s)?)
        };
        let mut vehicle = Self {
            config: *config,
            model,
            pid: VelocityPid::new(config.pid)?,
            wind,
            state,
            step: 0,
            t_log: Vec::new(),
            states: Vec::new(),
        };
        vehicle.log();
        Ok(vehicle)
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.config.dt_s
    }

    /// The simulation step, s.
    pub fn dt_s(&self) -> f64 {
        self.config.dt_s
    }

    /// Steps simulated.
    pub fn steps(&self) -> usize {
        self.step
    }

    /// The true state.
    pub fn state(&self) -> QuadState {
        QuadState::from_ned(&self.state)
    }

    fn log(&mut self) {
        self.t_log.push(self.time_s());
        self.states.push(self.state().to_row());
    }

    /// Flies `reference` (times on the simulation clock) until time `until_s`.
    ///
    /// # Errors
    /// As [`TrajectoryFollower::new`]; [`SimError::Diverged`] for a non-finite state.
    pub fn fly_until(&mut self, reference: &TimedReference, until_s: f64) -> Result<()> {
        let mut follower = TrajectoryFollower::new(reference, self.config.trajectory)?;
        let dt = self.config.dt_s;
        while self.time_s() + 0.5 * dt < until_s {
            let t = self.time_s();
            let position = Point3::new(self.state[1], self.state[0], -self.state[2]);
            let velocity = Vector3::new(self.state[4], self.state[3], -self.state[5]);
            let command = follower.command(t, position);
            let acceleration = self.pid.update(
                command.velocity_mps,
                velocity,
                command.acceleration_mps2,
                dt,
            );
            let control = attitude_command(
                acceleration,
                &self.state,
                &self.config.model,
                &self.config.allocation,
            );
            self.state = self.model.step(&self.state, &control, dt)?;
            if let Some(wind) = self.wind.as_mut() {
                // The push is held over the step; the translational equations are linear in it.
                let a = wind.acceleration_mps2();
                let push = [a.y, a.x, -a.z];
                for (axis, a) in push.into_iter().enumerate() {
                    self.state[axis] += 0.5 * a * dt * dt;
                    self.state[3 + axis] += a * dt;
                }
                wind.advance();
            }
            self.step += 1;
            if !self.state.iter().all(|v| v.is_finite()) {
                return Err(SimError::Diverged { t_s: self.time_s() }.into());
            }
            if self.step.is_multiple_of(self.config.log_every) {
                self.log();
            }
        }
        Ok(())
    }

    /// Logs the final state unless it is logged already.
    pub fn finish(&mut self) {
        if self.t_log.last().is_none_or(|&t| t < self.time_s()) {
            self.log();
        }
    }
}
