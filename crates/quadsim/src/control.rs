//! The outer loops: velocity PID, and the conversion of an acceleration command into the guidance
//! model's roll, pitch, yaw-rate and thrust commands.
//!
//! The paper's §3.2: "The generated velocity commands are fed into a velocity controller
//! structured with a PID loop. The controller's output (acceleration) is combined with gravity
//! and converted into attitude command values."
use nalgebra::Vector3;

use crate::check::{non_negative, positive};
use crate::guidance::{CONTROL_LEN, STATE_LEN, STATE_YAW, enu_ned};
use crate::state::wrap_angle;
use crate::{GuidanceConfig, Result, SimError};

/// Gains and limits of the [`VelocityPid`]. The output is an acceleration in m/s², per ENU axis.
///
/// Two sets are provided:
/// - [`PidGains::paper`]: the paper's Table 3, `Kp = 0.08`, `Ki = 0.01`, `Kd = 0.01`, taken as
///   the paper states them (output: acceleration). For a 0.1 kg vehicle whose attitude loop
///   settles in ~0.1 s they are far too soft: the velocity loop's time constant is
///   `1/Kp = 12.5 s`, so one second after a 1 m/s step in the command the vehicle has 8 % of it
///   (test `paper_gains_are_soft`). Worse, under the triplet follower's `Kp_pos = 0.7` the
///   cascade is *unstable*: with `k = Kp/(1+Kd)`, `i = Ki/(1+Kd)` its characteristic polynomial
///   is `s³ + k·s² + (k·Kp_pos + i)·s + i·Kp_pos = s³ + 0.079 s² + 0.065 s + 0.0069`, and
///   Routh–Hurwitz needs `0.079 · 0.065 = 0.0052 > 0.0069`. Flown, it overshoots the goal and
///   settles into a limit cycle held only by the speed and tilt limits (test
///   `paper_gains_oscillate_under_the_triplet_follower` in the simulation). The gains become
///   sensible if the paper's PID output was a force in newtons (divide by the 0.1 kg mass:
///   0.8 / 0.1 / 0.1) or a tilt angle in radians (multiply by g: 0.78 / 0.098 / 0.098); the
///   paper does not say.
/// - [`PidGains::default`]: ours, tuned so the trajectory follower keeps the flown path within
///   0.5 m of a smooth reference at up to 5 m/s (in fact within 2 cm at 5 m/s on a 10 m
///   circle), and the triplet follower within 0.3 m of a densely sampled one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains {
    /// Proportional gain, (m/s²)/(m/s) = 1/s.
    pub kp: f64,
    /// Integral gain, (m/s²)/m = 1/s².
    pub ki: f64,
    /// Derivative gain, dimensionless ((m/s²)/(m/s²)); acts on the measured velocity, so a
    /// jump in the command (a waypoint switch) does not kick the output.
    pub kd: f64,
    /// Largest magnitude of the integral term `ki·∫e dt` per axis, m/s² (anti-windup bound).
    pub integral_limit_mps2: f64,
    /// Largest magnitude of the output (feed-forward included) per axis, m/s². While an axis is
    /// saturated in the direction of its error, its integrator stops (clamping anti-windup).
    pub output_limit_mps2: f64,
    /// Time constant of the first-order filter on the measured acceleration that feeds the
    /// derivative term, s.
    pub derivative_filter_s: f64,
}

impl Default for PidGains {
    /// Ours, for the default 0.1 kg vehicle (attitude loop ω ≈ 58 rad/s):
    /// - `kp = 3.0` 1/s: velocity-loop bandwidth 3 rad/s, a decade below the attitude loop.
    /// - `ki = 0.5` 1/s²: removes steady error (a drag-free model has none to remove, but the
    ///   tilt and thrust limits and a mis-set mass do) without overshoot.
    /// - `kd = 0.0`: with the thrust and attitude lags this fast, damping is not needed.
    /// - `integral_limit_mps2 = 2.0`, `output_limit_mps2 = 4.0`: 4·√2 ≈ 5.66 m/s² horizontally
    ///   is the 30° tilt limit at hover thrust (`g·tan 30°`).
    /// - `derivative_filter_s = 0.02`.
    fn default() -> Self {
        Self {
            kp: 3.0,
            ki: 0.5,
            kd: 0.0,
            integral_limit_mps2: 2.0,
            output_limit_mps2: 4.0,
            derivative_filter_s: 0.02,
        }
    }
}

impl PidGains {
    /// The paper's Table 3 velocity-controller gains `0.08 / 0.01 / 0.01` (all labelled
    /// `K^POS` there by a typo), with our limits from [`PidGains::default`].
    pub fn paper() -> Self {
        Self {
            kp: 0.08,
            ki: 0.01,
            kd: 0.01,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field when a gain is negative or not finite, a
    /// limit is not finite and positive, or the filter time constant is negative or not finite.
    pub fn validate(&self) -> Result<()> {
        non_negative("kp", self.kp)?;
        non_negative("ki", self.ki)?;
        non_negative("kd", self.kd)?;
        positive("integral_limit_mps2", self.integral_limit_mps2)?;
        positive("output_limit_mps2", self.output_limit_mps2)?;
        non_negative("derivative_filter_s", self.derivative_filter_s)
    }
}

/// Velocity PID with clamping anti-windup: velocity command and measurement in, acceleration
/// command out (ENU, per axis).
///
/// `a = a_ff + kp·e + ki·∫e dt − kd·(filtered dv/dt)`, `e = v_cmd − v`, each axis clamped to
/// `±output_limit_mps2`. An axis integrates only while its output is not saturated in the
/// direction of its error, and its integral term never exceeds `±integral_limit_mps2`.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use dastar_quadsim::{PidGains, VelocityPid};
/// use nalgebra::Vector3;
///
/// let mut pid = VelocityPid::new(PidGains::default())?;
/// let a = pid.update(Vector3::new(1.0, 0.0, 0.0), Vector3::zeros(), Vector3::zeros(), 0.001);
/// // Mostly proportional on the first step: kp·1 m/s plus one step of integral.
/// assert_relative_eq!(a.x, 3.0 + 0.5 * 0.001, epsilon = 1e-12);
/// assert_eq!(a.y, 0.0);
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityPid {
    gains: PidGains,
    /// `∫e dt` per axis, m.
    integral: Vector3<f64>,
    /// Filtered measured acceleration, m/s².
    acceleration: Vector3<f64>,
    last_velocity: Option<Vector3<f64>>,
}

impl Default for VelocityPid {
    /// A controller with [`PidGains::default`].
    fn default() -> Self {
        Self::from_valid(PidGains::default())
    }
}

impl VelocityPid {
    /// A controller at rest (no integral, no derivative history).
    ///
    /// # Errors
    /// As [`PidGains::validate`].
    pub fn new(gains: PidGains) -> Result<Self> {
        gains.validate()?;
        Ok(Self::from_valid(gains))
    }

    /// A controller with the paper's gains ([`PidGains::paper`]).
    pub fn paper() -> Self {
        Self::from_valid(PidGains::paper())
    }

    fn from_valid(gains: PidGains) -> Self {
        Self {
            gains,
            integral: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            last_velocity: None,
        }
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains {
        &self.gains
    }

    /// Forgets the integral and the derivative history.
    pub fn reset(&mut self) {
        *self = Self::from_valid(self.gains);
    }

    /// The integral term `ki·∫e dt`, m/s².
    pub fn integral_term_mps2(&self) -> Vector3<f64> {
        self.integral * self.gains.ki
    }

    /// One control period: returns the acceleration command (ENU, m/s²) for velocity command
    /// `velocity_command`, measured `velocity` and acceleration feed-forward `feedforward_mps2`
    /// over a period of `dt_s` seconds.
    ///
    /// A `dt_s` that is not positive updates neither the integral nor the derivative.
    pub fn update(
        &mut self,
        velocity_command: Vector3<f64>,
        velocity: Vector3<f64>,
        feedforward_mps2: Vector3<f64>,
        dt_s: f64,
    ) -> Vector3<f64> {
        let g = &self.gains;
        let error = velocity_command - velocity;
        let advance = dt_s > 0.0 && dt_s.is_finite();
        if advance {
            if let Some(last) = self.last_velocity {
                // Derivative on measurement, first-order low-pass (backward Euler).
                let raw = (velocity - last) / dt_s;
                let alpha = dt_s / (g.derivative_filter_s + dt_s);
                self.acceleration += (raw - self.acceleration) * alpha;
            }
            self.last_velocity = Some(velocity);
        }
        let mut output = Vector3::zeros();
        for k in 0..3 {
            let without_integral =
                feedforward_mps2[k] + g.kp * error[k] - g.kd * self.acceleration[k];
            let unclamped = without_integral + g.ki * self.integral[k];
            let pushing_into_limit =
                unclamped.abs() >= g.output_limit_mps2 && unclamped * error[k] > 0.0;
            if advance && g.ki > 0.0 && !pushing_into_limit {
                let cap = g.integral_limit_mps2 / g.ki;
                self.integral[k] = (self.integral[k] + error[k] * dt_s).clamp(-cap, cap);
            }
            output[k] = (without_integral + g.ki * self.integral[k])
                .clamp(-g.output_limit_mps2, g.output_limit_mps2);
        }
        output
    }
}

/// How the yaw command is chosen. Yaw does not affect this model's translational dynamics
/// (thrust acts along body z), so it is a matter of presentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YawPolicy {
    /// Hold a fixed ENU yaw (rad, from east, counter-clockwise).
    Hold {
        /// The yaw to hold, rad.
        yaw_rad: f64,
    },
    /// Face the horizontal velocity while faster than `min_speed_mps`; below it, hold the
    /// current yaw.
    FaceVelocity {
        /// Speed below which the heading is held, m/s.
        min_speed_mps: f64,
    },
}

impl Default for YawPolicy {
    /// `Hold { yaw_rad: 0.0 }` (face east): the paper does not say; holding is deterministic and
    /// keeps the Euler kinematics free of yaw-rate coupling.
    fn default() -> Self {
        Self::Hold { yaw_rad: 0.0 }
    }
}

/// Limits and yaw policy of [`attitude_command`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationConfig {
    /// Largest tilt (angle between body z and the vertical) commanded, rad.
    pub max_tilt_rad: f64,
    /// Smallest collective thrust commanded, as a multiple of the weight `m·g`.
    pub min_thrust_to_weight: f64,
    /// Largest collective thrust commanded, as a multiple of the weight `m·g`.
    pub max_thrust_to_weight: f64,
    /// Yaw policy.
    pub yaw: YawPolicy,
    /// Proportional gain from yaw error to yaw-rate command, 1/s.
    pub yaw_gain_per_s: f64,
    /// Largest yaw-rate command, rad/s.
    pub max_yaw_rate_rad_s: f64,
}

impl Default for AllocationConfig {
    /// Ours (the paper gives no limits):
    /// - `max_tilt_rad = 30°`: a common multirotor autopilot default; `g·tan 30° = 5.66 m/s²`
    ///   of horizontal acceleration at hover thrust.
    /// - `min_thrust_to_weight = 0.2`, `max_thrust_to_weight = 2.0`: a thrust-to-weight ratio
    ///   of 2 is typical of small multirotors; keeping 0.2 g of thrust keeps attitude authority.
    /// - `yaw = YawPolicy::default()` (hold 0), `yaw_gain_per_s = 2.0`,
    ///   `max_yaw_rate_rad_s = 1.5` (≈ 86°/s).
    fn default() -> Self {
        Self {
            max_tilt_rad: 30f64.to_radians(),
            min_thrust_to_weight: 0.2,
            max_thrust_to_weight: 2.0,
            yaw: YawPolicy::default(),
            yaw_gain_per_s: 2.0,
            max_yaw_rate_rad_s: 1.5,
        }
    }
}

impl AllocationConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field when `max_tilt_rad` is not in `(0, π/2)`,
    /// the thrust ratios are not finite with `0 ≤ min < max`, `max > 0`, the yaw gain or rate
    /// limit is negative or not finite, or the yaw policy holds a non-finite value.
    pub fn validate(&self) -> Result<()> {
        let invalid =
            |name: &'static str, reason: String| Err(SimError::InvalidInput { name, reason });
        if !(self.max_tilt_rad > 0.0 && self.max_tilt_rad < std::f64::consts::FRAC_PI_2) {
            return invalid(
                "max_tilt_rad",
                format!("must be in (0, π/2), got {}", self.max_tilt_rad),
            );
        }
        non_negative("min_thrust_to_weight", self.min_thrust_to_weight)?;
        if !(self.max_thrust_to_weight.is_finite()
            && self.max_thrust_to_weight > self.min_thrust_to_weight)
        {
            return invalid(
                "max_thrust_to_weight",
                format!(
                    "must be finite and above min_thrust_to_weight = {}, got {}",
                    self.min_thrust_to_weight, self.max_thrust_to_weight
                ),
            );
        }
        non_negative("yaw_gain_per_s", self.yaw_gain_per_s)?;
        non_negative("max_yaw_rate_rad_s", self.max_yaw_rate_rad_s)?;
        match self.yaw {
            YawPolicy::Hold { yaw_rad } if !yaw_rad.is_finite() => {
                invalid("yaw.yaw_rad", format!("must be finite, got {yaw_rad}"))
            }
            YawPolicy::FaceVelocity { min_speed_mps } => {
                non_negative("yaw.min_speed_mps", min_speed_mps)
            }
            YawPolicy::Hold { .. } => Ok(()),
        }
    }
}

/// Converts an ENU acceleration command into the guidance model's control
/// `[roll, pitch, yaw_rate, thrust]` (MATLAB order, NED/FRD), given the current MATLAB state.
///
/// This is where the controller crosses from ENU into the model's NED frame. In NED the model
/// obeys `(F/m)·R·e3 = g·e3 − a`, so the required specific force is `f = g·e3 − a_ned`:
/// 1. the vertical part is clamped to `[min, max]_thrust_to_weight · g`, then the horizontal
///    part is shortened (direction kept) so the tilt stays within `max_tilt_rad` and the total
///    within `max_thrust_to_weight · g` (vertical first: altitude is kept before speed);
/// 2. thrust `F = m·|f|`; the body z axis `f/|f|` is expressed in the current yaw's frame,
///    `w = Rz(yaw)ᵀ·f/|f| = (sin θ cos φ, −sin φ, cos θ cos φ)`, so `θ = atan2(w₁, w₃)` and
///    `φ = atan2(−w₂, √(w₁² + w₃²))`;
/// 3. the yaw rate is `yaw_gain_per_s` times the wrapped yaw error, clamped.
///
/// The controller uses the model's own mass and gravity (perfect knowledge).
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use dastar_quadsim::{attitude_command, AllocationConfig, GuidanceConfig, QuadState};
/// use nalgebra::{Point3, Vector3};
///
/// let model = GuidanceConfig::default();
/// let state = QuadState::hover(Point3::origin(), 0.0, &model).to_ned();
/// // Hover: level, thrust m·g.
/// let u = attitude_command(Vector3::zeros(), &state, &model, &AllocationConfig::default());
/// assert_relative_eq!(u[3], 0.981, epsilon = 1e-12);
/// assert_relative_eq!(u[0], 0.0);
/// // Facing east (ENU yaw 0 = NED yaw 90°), 1 m/s² east: nose down by atan(1/9.81), which is
/// // a negative pitch in MATLAB's FRD convention; no roll.
/// let u = attitude_command(Vector3::new(1.0, 0.0, 0.0), &state, &model, &AllocationConfig::default());
/// assert_relative_eq!(u[1], -(1.0f64 / 9.81).atan(), epsilon = 1e-12);
/// assert_relative_eq!(u[0], 0.0, epsilon = 1e-12);
/// ```
pub fn attitude_command(
    acceleration_enu: Vector3<f64>,
    state_ned: &[f64; STATE_LEN],
    model: &GuidanceConfig,
    config: &AllocationConfig,
) -> [f64; CONTROL_LEN] {
    let g = model.gravity_mps2;
    let a = enu_ned(acceleration_enu);
    let f_max = config.max_thrust_to_weight * g;
    let f_z = (g - a.z).clamp(config.min_thrust_to_weight * g, f_max);
    let mut f_h = Vector3::new(-a.x, -a.y, 0.0);
    let h_max = (f_z * config.max_tilt_rad.tan()).min((f_max * f_max - f_z * f_z).max(0.0).sqrt());
    let h = f_h.norm();
    if h > h_max {
        f_h *= h_max / h;
    }
    let f = Vector3::new(f_h.x, f_h.y, f_z);
    let f_norm = f.norm();
    let yaw = state_ned[STATE_YAW];
    let (roll, pitch) = if f_norm > 1e-12 {
        let (sy, cy) = yaw.sin_cos();
        let z = f / f_norm;
        let w1 = cy * z.x + sy * z.y;
        let w2 = -sy * z.x + cy * z.y;
        let w3 = z.z;
        ((-w2).atan2(w1.hypot(w3)), w1.atan2(w3))
    } else {
        (0.0, 0.0)
    };
    let yaw_rate = match yaw_target_ned(config.yaw, state_ned) {
        Some(target) => (config.yaw_gain_per_s * wrap_angle(target - yaw))
            .clamp(-config.max_yaw_rate_rad_s, config.max_yaw_rate_rad_s),
        None => 0.0,
    };
    [roll, pitch, yaw_rate, model.mass_kg * f_norm]
}

/// The NED yaw the policy asks for, or `None` to hold the current one.
fn yaw_target_ned(policy: YawPolicy, state_ned: &[f64; STATE_LEN]) -> Option<f64> {
    match policy {
        YawPolicy::Hold { yaw_rad } => Some(std::f64::consts::FRAC_PI_2 - yaw_rad),
        YawPolicy::FaceVelocity { min_speed_mps } => {
            // NED heading of the horizontal velocity: atan2(east, north).
            let (north, east) = (state_ned[3], state_ned[4]);
            (north.hypot(east) > min_speed_mps.max(1e-9)).then(|| east.atan2(north))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::QuadState;
    use crate::guidance::{CONTROL_PITCH, CONTROL_ROLL, CONTROL_THRUST, CONTROL_YAW_RATE};
    use approx::assert_relative_eq;
    use nalgebra::{Point3, Rotation3};

    #[test]
    fn anti_windup_bounds_the_integrator_under_saturation() {
        let gains = PidGains::default();
        let mut pid = VelocityPid::new(gains).unwrap();
        // A 10 m/s error the output limit cannot follow, for 100 s.
        let mut out = Vector3::zeros();
        for _ in 0..100_000 {
            out = pid.update(
                Vector3::new(10.0, -10.0, 0.0),
                Vector3::zeros(),
                Vector3::zeros(),
                0.001,
            );
        }
        assert_relative_eq!(out.x, gains.output_limit_mps2);
        assert_relative_eq!(out.y, -gains.output_limit_mps2);
        // The integral never grew: kp·e alone saturates, so the clamp stopped it at once.
        let i = pid.integral_term_mps2();
        assert!(i.x.abs() <= gains.integral_limit_mps2 && i.y.abs() <= gains.integral_limit_mps2);
        assert!(i.x.abs() < 1e-2, "integral term {i}");
        // Released: as soon as the error reverses the output follows without a wound-up tail.
        let back = pid.update(
            Vector3::new(-0.1, 0.1, 0.0),
            Vector3::zeros(),
            Vector3::zeros(),
            0.001,
        );
        assert!(back.x < 0.0 && back.y > 0.0, "{back}");
    }

    #[test]
    fn integrator_is_bounded_by_its_own_limit() {
        // Small error, large output limit: the integral limit is what binds.
        let gains = PidGains {
            kp: 0.0,
            ki: 1.0,
            output_limit_mps2: 100.0,
            ..PidGains::default()
        };
        let mut pid = VelocityPid::new(gains).unwrap();
        for _ in 0..10_000 {
            pid.update(
                Vector3::new(1.0, 0.0, -1.0),
                Vector3::zeros(),
                Vector3::zeros(),
                0.01,
            );
        }
        assert_relative_eq!(pid.integral_term_mps2().x, gains.integral_limit_mps2);
        assert_relative_eq!(pid.integral_term_mps2().z, -gains.integral_limit_mps2);
        pid.reset();
        assert_eq!(pid.integral_term_mps2(), Vector3::zeros());
    }

    #[test]
    fn derivative_acts_on_measurement_only() {
        let gains = PidGains {
            kp: 0.0,
            ki: 0.0,
            kd: 1.0,
            ..PidGains::default()
        };
        let mut pid = VelocityPid::new(gains).unwrap();
        pid.update(Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), 0.001);
        // A jump in the command: no kick.
        let a = pid.update(
            Vector3::new(5.0, 0.0, 0.0),
            Vector3::zeros(),
            Vector3::zeros(),
            0.001,
        );
        assert_eq!(a, Vector3::zeros());
        // The measurement accelerating at 1 m/s²: the filtered derivative opposes it.
        let mut v = 0.0;
        for _ in 0..1000 {
            v += 0.001;
            pid.update(
                Vector3::zeros(),
                Vector3::new(v, 0.0, 0.0),
                Vector3::zeros(),
                0.001,
            );
        }
        let a = pid.update(
            Vector3::zeros(),
            Vector3::new(v + 0.001, 0.0, 0.0),
            Vector3::zeros(),
            0.001,
        );
        assert_relative_eq!(a.x, -1.0, epsilon = 1e-6);
    }

    /// The paper's gains on a 1 m/s step, with the real inner loops: 8 % after 1 s.
    #[test]
    fn paper_gains_are_soft() {
        let model = crate::GuidanceModel::default();
        let mut state = QuadState::hover(Point3::origin(), 0.0, model.config()).to_ned();
        let stepper = crate::guidance::Stepper::new(&model, 0.001);
        let fly = |pid: &mut VelocityPid, state: &mut [f64; 13]| {
            for _ in 0..1000 {
                let v = QuadState::from_ned(state).velocity_enu;
                let a = pid.update(Vector3::x(), v, Vector3::zeros(), 0.001);
                let u = attitude_command(a, state, model.config(), &AllocationConfig::default());
                stepper.advance(&model, state, &u);
            }
            QuadState::from_ned(state).velocity_enu.x
        };
        let paper = fly(&mut VelocityPid::paper(), &mut state.clone());
        let ours = fly(&mut VelocityPid::default(), &mut state);
        assert!(
            paper > 0.06 && paper < 0.1,
            "paper gains reach {paper} m/s after 1 s"
        );
        assert!(ours > 0.93, "our gains reach {ours} m/s after 1 s");
    }

    #[test]
    fn allocation_inverts_the_model() {
        // Any modest acceleration is reproduced by the model once the attitude has settled.
        let config = GuidanceConfig::default();
        let model = crate::GuidanceModel::new(config).unwrap();
        for (a, yaw) in [
            (Vector3::new(1.0, 2.0, 0.5), 0.0),
            (Vector3::new(-2.0, 0.5, -1.0), 0.7),
            (Vector3::new(0.0, -3.0, 2.0), -2.5),
        ] {
            let mut state = [0.0; 13];
            state[STATE_YAW] = yaw;
            let mut u = attitude_command(a, &state, &config, &AllocationConfig::default());
            u[CONTROL_YAW_RATE] = 0.0;
            state[6 + 1] = u[CONTROL_PITCH];
            state[6 + 2] = u[CONTROL_ROLL];
            state[12] = u[CONTROL_THRUST];
            let sdot = model.derivative(&state, &u);
            let a_ned = Vector3::new(sdot[3], sdot[4], sdot[5]);
            assert_relative_eq!(enu_ned(a_ned), a, epsilon = 1e-12);
        }
    }

    #[test]
    fn allocation_respects_tilt_and_thrust_limits() {
        let config = GuidanceConfig::default();
        let limits = AllocationConfig::default();
        let state = [0.0; 13];
        for a in [
            Vector3::new(50.0, 0.0, 0.0),
            Vector3::new(-30.0, 40.0, 30.0),
            Vector3::new(5.0, 5.0, -30.0),
        ] {
            let u = attitude_command(a, &state, &config, &limits);
            let r = Rotation3::from_euler_angles(u[CONTROL_ROLL], u[CONTROL_PITCH], 0.0);
            let tilt = (r * Vector3::z()).z.acos();
            assert!(tilt <= limits.max_tilt_rad + 1e-12, "tilt {tilt}");
            let weight = config.hover_thrust_n();
            assert!(u[CONTROL_THRUST] <= limits.max_thrust_to_weight * weight + 1e-12);
            assert!(u[CONTROL_THRUST] >= limits.min_thrust_to_weight * weight - 1e-12);
        }
        // Strong horizontal demand: saturates at exactly the tilt limit, in the right direction.
        let u = attitude_command(Vector3::new(0.0, 50.0, 0.0), &state, &config, &limits);
        assert_relative_eq!(u[CONTROL_PITCH], -limits.max_tilt_rad, epsilon = 1e-12);
    }

    #[test]
    fn yaw_policies() {
        let config = GuidanceConfig::default();
        let mut state = QuadState::hover(Point3::origin(), 0.0, &config).to_ned();
        let hold = AllocationConfig {
            yaw: YawPolicy::Hold { yaw_rad: 0.5 },
            ..AllocationConfig::default()
        };
        // ENU yaw target above the current one: ENU yaw rate positive = NED yaw rate negative.
        let u = attitude_command(Vector3::zeros(), &state, &config, &hold);
        assert_relative_eq!(u[CONTROL_YAW_RATE], -1.0, epsilon = 1e-12);
        let face = AllocationConfig {
            yaw: YawPolicy::FaceVelocity { min_speed_mps: 0.5 },
            ..AllocationConfig::default()
        };
        assert_relative_eq!(
            attitude_command(Vector3::zeros(), &state, &config, &face)[CONTROL_YAW_RATE],
            0.0
        );
        // Flying north (ENU +y) while facing east: turn left (ENU +, NED −), clamped.
        state[3] = 2.0;
        let u = attitude_command(Vector3::zeros(), &state, &config, &face);
        assert_relative_eq!(u[CONTROL_YAW_RATE], -1.5, epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_gains() {
        let bad = [
            PidGains {
                kp: f64::NAN,
                ..PidGains::default()
            },
            PidGains {
                ki: -1.0,
                ..PidGains::default()
            },
            PidGains {
                kd: f64::INFINITY,
                ..PidGains::default()
            },
            PidGains {
                integral_limit_mps2: 0.0,
                ..PidGains::default()
            },
            PidGains {
                output_limit_mps2: f64::NAN,
                ..PidGains::default()
            },
            PidGains {
                derivative_filter_s: -0.1,
                ..PidGains::default()
            },
        ];
        for gains in bad {
            assert!(
                matches!(VelocityPid::new(gains), Err(SimError::InvalidInput { .. })),
                "{gains:?}"
            );
        }
        assert!(PidGains::paper().validate().is_ok());
    }

    #[test]
    fn rejects_bad_allocation() {
        let bad = [
            AllocationConfig {
                max_tilt_rad: 0.0,
                ..AllocationConfig::default()
            },
            AllocationConfig {
                max_tilt_rad: 2.0,
                ..AllocationConfig::default()
            },
            AllocationConfig {
                max_tilt_rad: f64::NAN,
                ..AllocationConfig::default()
            },
            AllocationConfig {
                min_thrust_to_weight: -0.1,
                ..AllocationConfig::default()
            },
            AllocationConfig {
                max_thrust_to_weight: 0.1,
                ..AllocationConfig::default()
            },
            AllocationConfig {
                yaw_gain_per_s: f64::NAN,
                ..AllocationConfig::default()
            },
            AllocationConfig {
                max_yaw_rate_rad_s: -1.0,
                ..AllocationConfig::default()
            },
            AllocationConfig {
                yaw: YawPolicy::Hold { yaw_rad: f64::NAN },
                ..AllocationConfig::default()
            },
            AllocationConfig {
                yaw: YawPolicy::FaceVelocity {
                    min_speed_mps: -1.0,
                },
                ..AllocationConfig::default()
            },
        ];
        for config in bad {
            assert!(
                matches!(config.validate(), Err(SimError::InvalidInput { .. })),
                "{config:?}"
            );
        }
    }
}
