//! The multirotor guidance model of MATLAB's UAV Toolbox (`multirotor`), ported in the open.
//!
//! # The model
//!
//! MATLAB's `multirotor` object is a reduced-order model of a closed-loop multirotor: an
//! autopilot that tracks roll, pitch, yaw-rate and thrust commands, on top of point-mass
//! translational dynamics. Its 13-element state, in MATLAB's order and frame (NED world,
//! FRD body, ZYX Euler angles), and its 4-element control are:
//!
//! | index | state | unit | | index | control | unit |
//! |---|---|---|---|---|---|---|
//! | 0–2 | world position `x y z` (north, east, down) | m | | 0 | roll command | rad |
//! | 3–5 | world velocity `vx vy vz` | m/s | | 1 | pitch command | rad |
//! | 6–8 | Euler angles `yaw pitch roll` (ZYX) | rad | | 2 | yaw-rate command | rad/s |
//! | 9–11 | body angular rates `p q r` | rad/s | | 3 | thrust command | N |
//! | 12 | thrust | N | | | | |
//!
//! ([`STATE_LEN`], [`CONTROL_LEN`]; the index constants such as [`STATE_ROLL`] name them.)
//!
//! The equations, with `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (world from body) and `e3 = (0, 0, 1)`:
//!
//! ```text
//! ṗ = v
//! v̇ = g·e3 − (F/m)·R·e3                                   (thrust along body −z, gravity down)
//! (roll, pitch, yaw)˙ = ZYX kinematics of the body rates:
//!     roll˙  = p + (q·sin roll + r·cos roll)·tan pitch
//!     pitch˙ = q·cos roll − r·sin roll
//!     yaw˙   = (q·sin roll + r·cos roll) / cos pitch
//! ṗ_rate = kp_roll·(roll_c − roll) − kd_roll·p              (PD attitude loop, PDRoll)
//! q̇_rate = kp_pitch·(pitch_c − pitch) − kd_pitch·q          (PD attitude loop, PDPitch)
//! ṙ_rate = k_yaw·(yaw_rate_c − r)                          (P only, PYawRate)
//! Ḟ      = k_thrust·(F_c − F)                              (P only, PThrust)
//! ```
//!
//! MATLAB documents the structure ("separate PD controllers for each command; yaw rate and
//! thrust P only"), the state layout and the defaults, but not its source. Where the
//! documentation is silent we chose, and say so: the attitude loops damp the *body* rates
//! `p, q` (the states MATLAB carries), and the Euler angles follow the body rates through the
//! standard ZYX kinematic equations above. For the small angles a multirotor flies at, the two
//! readings agree to second order.
//!
//! # Integration
//!
//! The yaw-rate and thrust lags have time constants of 1/1950 s and 1/3900 s (0.5 ms and
//! 0.26 ms): explicit Runge–Kutta at a 1 ms step would be unstable. Both lags are linear and
//! driven by a command held constant over the step, and nothing else feeds them, so
//! [`GuidanceModel::step`] advances them *exactly* (`x(t) = x_c + (x₀ − x_c)·e^(−k t)`). The other
//! eleven states (position, velocity, Euler angles, `p`, `q`) are advanced by classical RK4,
//! in which thrust and yaw rate take their exact *means* over the sub-step (from the same
//! closed form), so the impulse a lag delivers is exact even when the lag settles well within
//! one step; the only approximation left is the product of the lag's transient with the (slow)
//! change of attitude inside a sub-step. The stiffest
//! remaining mode is the attitude PD loop (`|λ| = √3402.97 ≈ 58.3 rad/s`, critically damped);
//! the step is split into sub-steps so that `h·|λ| ≤ 0.1` (one sub-step at 1 ms), where RK4's
//! relative error per step is below 10⁻⁷.
use nalgebra::Vector3;

use crate::check::{non_negative, positive};
use crate::{Result, SimError};

/// Length of the state array: `[x y z vx vy vz yaw pitch roll p q r thrust]`.
pub const STATE_LEN: usize = 13;
/// Length of the control array: `[roll pitch yaw_rate thrust]`.
pub const CONTROL_LEN: usize = 4;

/// State index of the yaw angle (ZYX Euler, rad).
pub const STATE_YAW: usize = 6;
/// State index of the pitch angle (ZYX Euler, rad).
pub const STATE_PITCH: usize = 7;
/// State index of the roll angle (ZYX Euler, rad).
pub const STATE_ROLL: usize = 8;
/// State index of the body roll rate `p` (rad/s).
pub const STATE_P: usize = 9;
/// State index of the body pitch rate `q` (rad/s).
pub const STATE_Q: usize = 10;
/// State index of the body yaw rate `r` (rad/s).
pub const STATE_R: usize = 11;
/// State index of the thrust (N).
pub const STATE_THRUST: usize = 12;

/// Control index of the roll command (rad).
pub const CONTROL_ROLL: usize = 0;
/// Control index of the pitch command (rad).
pub const CONTROL_PITCH: usize = 1;
/// Control index of the yaw-rate command (rad/s).
pub const CONTROL_YAW_RATE: usize = 2;
/// Control index of the thrust command (N).
pub const CONTROL_THRUST: usize = 3;

/// Largest step [`GuidanceModel::step`] accepts, in seconds.
pub const MAX_STEP_S: f64 = 10.0;

/// RK4 sub-steps are chosen so that `h·|λ_attitude| ≤` this.
const RK4_STEP_FRACTION: f64 = 0.1;

/// The `Configuration` of MATLAB's `multirotor` object, plus the environment's gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceConfig {
    /// `PDRoll`: `[kp, kd]` of the roll loop, in 1/s² and 1/s.
    pub pd_roll: [f64; 2],
    /// `PDPitch`: `[kp, kd]` of the pitch loop, in 1/s² and 1/s.
    pub pd_pitch: [f64; 2],
    /// `PYawRate`: gain of the yaw-rate lag, 1/s.
    pub p_yaw_rate: f64,
    /// `PThrust`: gain of the thrust lag, 1/s.
    pub p_thrust: f64,
    /// `Mass` in kg.
    pub mass_kg: f64,
    /// Gravitational acceleration in m/s² (MATLAB's `environment(model).Gravity`, NED down).
    pub gravity_mps2: f64,
}

impl Default for GuidanceConfig {
    /// MATLAB's documented defaults (UAV Toolbox, `multirotor` → `Configuration`):
    /// - `pd_roll = pd_pitch = [3402.97, 116.67]`: critically damped, `ω = √3402.97 ≈ 58.3 rad/s`.
    /// - `p_yaw_rate = 1950`, `p_thrust = 3900` (time constants 0.51 ms and 0.26 ms).
    /// - `mass_kg = 0.1`.
    /// - `gravity_mps2 = 9.81`: MATLAB's default environment.
    fn default() -> Self {
        Self {
            pd_roll: [3402.97, 116.67],
            pd_pitch: [3402.97, 116.67],
            p_yaw_rate: 1950.0,
            p_thrust: 3900.0,
            mass_kg: 0.1,
            gravity_mps2: 9.81,
        }
    }
}

impl GuidanceConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the field when a gain or gravity is negative or not
    /// finite, or the mass is not finite and positive. Zero gains are allowed (MATLAB allows
    /// them: the state then simply holds).
    pub fn validate(&self) -> Result<()> {
        non_negative("pd_roll[0]", self.pd_roll[0])?;
        non_negative("pd_roll[1]", self.pd_roll[1])?;
        non_negative("pd_pitch[0]", self.pd_pitch[0])?;
        non_negative("pd_pitch[1]", self.pd_pitch[1])?;
        non_negative("p_yaw_rate", self.p_yaw_rate)?;
        non_negative("p_thrust", self.p_thrust)?;
        non_negative("gravity_mps2", self.gravity_mps2)?;
        positive("mass_kg", self.mass_kg)
    }

    /// Thrust that holds the vehicle in level hover, `m·g`, in newtons.
    pub fn hover_thrust_n(&self) -> f64 {
        self.mass_kg * self.gravity_mps2
    }
}

/// MATLAB's multirotor guidance model: [`derivative`](Self::derivative) is the right-hand side
/// of MATLAB's `derivative(model, state, control, environment)` (no wind), and
/// [`step`](Self::step) integrates it stably over a step with the control held.
///
/// States and controls are MATLAB's arrays, in MATLAB's order and frame (NED), so results can
/// be compared with MATLAB line by line; [`QuadState`](crate::QuadState) converts to ENU.
///
/// # Example
/// MATLAB's documentation example: roll command π/12 and 1 N of thrust on the 0.1 kg default
/// vehicle, from rest.
/// ```
/// use approx::assert_relative_eq;
/// use dastar_quadsim::{GuidanceModel, STATE_ROLL};
///
/// let model = GuidanceModel::default();
/// let control = [std::f64::consts::PI / 12.0, 0.0, 0.0, 1.0];
/// let mut state = [0.0; 13];
/// state[0..3].copy_from_slice(&[3.0, 2.0, 1.0]);
/// for _ in 0..3000 {
///     state = model.step(&state, &control, 0.001)?;
/// }
/// // Settled on the commanded roll; accelerating east (+y) and slowly sinking (+z is down).
/// assert_relative_eq!(state[STATE_ROLL], std::f64::consts::PI / 12.0, epsilon = 1e-6);
/// let sdot = model.derivative(&state, &control);
/// assert_relative_eq!(sdot[4], 10.0 * (std::f64::consts::PI / 12.0).sin(), epsilon = 1e-6);
/// assert!(sdot[5] > 0.14 && sdot[5] < 0.16);
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceModel {
    config: GuidanceConfig,
    /// Largest `|λ|` of the two attitude PD loops (`s² + kd·s + kp`), in 1/s.
    attitude_rate: f64,
}

impl Default for GuidanceModel {
    /// The model with MATLAB's defaults ([`GuidanceConfig::default`]).
    fn default() -> Self {
        let config = GuidanceConfig::default();
        Self {
            config,
            attitude_rate: attitude_rate(&config),
        }
    }
}

/// Spectral radius of the PD loops `s² + kd·s + kp = 0`, the stiffest mode RK4 has to resolve.
fn attitude_rate(config: &GuidanceConfig) -> f64 {
    let radius = |[kp, kd]: [f64; 2]| {
        let discriminant = kd * kd - 4.0 * kp;
        if discriminant <= 0.0 {
            kp.sqrt()
        } else {
            0.5 * (kd + discriminant.sqrt())
        }
    };
    radius(config.pd_roll).max(radius(config.pd_pitch))
}

impl GuidanceModel {
    /// A model with the given configuration.
    ///
    /// # Errors
    /// As [`GuidanceConfig::validate`].
    pub fn new(config: GuidanceConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            attitude_rate: attitude_rate(&config),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &GuidanceConfig {
        &self.config
    }

    /// Time derivative of the state (MATLAB's `derivative`, no wind), NED.
    ///
    /// Pure arithmetic, no checks: non-finite inputs give non-finite outputs, and the Euler
    /// kinematics are singular at pitch = ±90° (as MATLAB's are).
    pub fn derivative(&self, state: &[f64; STATE_LEN], control: &[f64; CONTROL_LEN]) -> [f64; 13] {
        self.derivative_with(state, control, &EulerTrig::of(state))
    }

    /// [`derivative`](Self::derivative) with the sines and cosines of `state`'s Euler angles
    /// given (the RK4 stages derive them from the step's start, see [`EulerTrig::shifted`]).
    fn derivative_with(
        &self,
        state: &[f64; STATE_LEN],
        control: &[f64; CONTROL_LEN],
        trig: &EulerTrig,
    ) -> [f64; 13] {
        let c = &self.config;
        let [_, _, _, vx, vy, vz, _, pitch, roll, p, q, r, thrust] = *state;
        let ([sy, sp, sr], [cy, cp, cr]) = (trig.sin, trig.cos);
        // R·e3 with R = Rz(yaw)·Ry(pitch)·Rx(roll): the body z axis (down) in the world.
        let body_z = [cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr];
        let specific_thrust = thrust / c.mass_kg;
        // ZYX Euler kinematics from body rates.
        let q_r = q * sr + r * cr;
        [
            vx,
            vy,
            vz,
            -specific_thrust * body_z[0],
            -specific_thrust * body_z[1],
            c.gravity_mps2 - specific_thrust * body_z[2],
            q_r / cp,
            q * cr - r * sr,
            p + q_r * sp / cp,
            c.pd_roll[0] * (control[CONTROL_ROLL] - roll) - c.pd_roll[1] * p,
            c.pd_pitch[0] * (control[CONTROL_PITCH] - pitch) - c.pd_pitch[1] * q,
            c.p_yaw_rate * (control[CONTROL_YAW_RATE] - r),
            c.p_thrust * (control[CONTROL_THRUST] - thrust),
        ]
    }

    /// Advances the state by `dt_s` seconds with the control held constant: the yaw-rate and
    /// thrust lags exactly, in closed form, and the other eleven states by classical RK4 on
    /// sub-steps short enough for the attitude PD loop (one sub-step at 1 ms).
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] when `dt_s` is not finite or not in `(0, MAX_STEP_S]`
    /// ([`MAX_STEP_S`]), or when a state or control element is not finite.
    pub fn step(
        &self,
        state: &[f64; STATE_LEN],
        control: &[f64; CONTROL_LEN],
        dt_s: f64,
    ) -> Result<[f64; STATE_LEN]> {
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= MAX_STEP_S) {
            return Err(SimError::InvalidInput {
                name: "dt_s",
                reason: format!("must be finite and in (0, {MAX_STEP_S}] s, got {dt_s}"),
            });
        }
        if let Some(index) = state.iter().position(|x| !x.is_finite()) {
            return Err(SimError::NonFinite {
                name: "state",
                index,
            });
        }
        if let Some(index) = control.iter().position(|x| !x.is_finite()) {
            return Err(SimError::NonFinite {
                name: "control",
                index,
            });
        }
        let mut next = *state;
        Stepper::new(self, dt_s).advance(self, &mut next, control);
        Ok(next)
    }
}

/// The step-size-dependent constants of [`GuidanceModel::step`], computed once per step size
/// so a simulation loop pays no `exp` per step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stepper {
    substeps: usize,
    /// Sub-step length `h`.
    h: f64,
    /// `e^(−k_yaw·h)` and the mean factor `(1 − e^(−k_yaw·h))/(k_yaw·h)`.
    yaw_decay: [f64; 2],
    /// The same for the thrust lag.
    thrust_decay: [f64; 2],
}

impl Stepper {
    /// Constants for steps of `dt_s` (checked by the caller: finite, positive).
    pub(crate) fn new(model: &GuidanceModel, dt_s: f64) -> Self {
        debug_assert!(dt_s.is_finite() && dt_s > 0.0, "dt_s = {dt_s}");
        let substeps = ((dt_s * model.attitude_rate / RK4_STEP_FRACTION).ceil() as usize).max(1);
        let h = dt_s / substeps as f64;
        // [e^(−k·h), (1 − e^(−k·h))/(k·h)]: end value and mean of a first-order lag.
        let decay = |k: f64| {
            let kh = k * h;
            let mean = if kh > 1e-9 {
                -(-kh).exp_m1() / kh
            } else {
                1.0 - 0.5 * kh
            };
            [(-kh).exp(), mean]
        };
        Self {
            substeps,
            h,
            yaw_decay: decay(model.config.p_yaw_rate),
            thrust_decay: decay(model.config.p_thrust),
        }
    }

    /// Advances `state` in place by one step of the length this stepper was made for.
    pub(crate) fn advance(
        &self,
        model: &GuidanceModel,
        state: &mut [f64; STATE_LEN],
        control: &[f64; CONTROL_LEN],
    ) {
        // Indices RK4 integrates; yaw rate (11) and thrust (12) are advanced in closed form.
        const N: usize = STATE_R;
        let h = self.h;
        let r_c = control[CONTROL_YAW_RATE];
        let f_c = control[CONTROL_THRUST];
        for _ in 0..self.substeps {
            let r0 = state[STATE_R];
            let f0 = state[STATE_THRUST];
            // The lags in closed form: their values at the end of the sub-step, and their exact
            // means over it. The stages use the means, so the velocity and yaw increments the
            // lags drive are exact even when a lag settles well within the sub-step (at 1 ms the
            // thrust lag is 3.9 time constants); RK4 at the stage times would integrate such a
            // transient with Simpson's rule and lose ~1.4 % of the thrust impulse.
            let r_full = r_c + (r0 - r_c) * self.yaw_decay[0];
            let f_full = f_c + (f0 - f_c) * self.thrust_decay[0];
            let mut stage = *state;
            stage[STATE_R] = r_c + (r0 - r_c) * self.yaw_decay[1];
            stage[STATE_THRUST] = f_c + (f0 - f_c) * self.thrust_decay[1];

            let trig = EulerTrig::of(state);
            let k1 = model.derivative_with(&stage, control, &trig);
            for i in 0..N {
                stage[i] = state[i] + 0.5 * h * k1[i];
            }
            let k2 = model.derivative_with(&stage, control, &trig.shifted(&k1, 0.5 * h));
            for i in 0..N {
                stage[i] = state[i] + 0.5 * h * k2[i];
            }
            let k3 = model.derivative_with(&stage, control, &trig.shifted(&k2, 0.5 * h));
            for i in 0..N {
                stage[i] = state[i] + h * k3[i];
            }
            let k4 = model.derivative_with(&stage, control, &trig.shifted(&k3, h));
            for i in 0..N {
                state[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
            }
            state[STATE_R] = r_full;
            state[STATE_THRUST] = f_full;
        }
    }
}

/// Largest angle step (rad) that [`EulerTrig::shifted`] takes by the angle-addition formulas;
/// their series, cut after the δ⁷ (sine) and δ⁶ (cosine) terms, are then exact to below 1e-20.
const SMALL_ANGLE_RAD: f64 = 1e-2;

/// The sines and cosines of the Euler angles (yaw, pitch, roll).
#[derive(Debug, Clone, Copy)]
struct EulerTrig {
    angles: [f64; 3],
    sin: [f64; 3],
    cos: [f64; 3],
}

impl EulerTrig {
    /// Of `state`'s angles, by the library's `sin_cos`.
    fn of(state: &[f64; STATE_LEN]) -> Self {
        let angles = [state[STATE_YAW], state[STATE_PITCH], state[STATE_ROLL]];
        let (mut sin, mut cos) = ([0.0; 3], [0.0; 3]);
        for j in 0..3 {
            (sin[j], cos[j]) = angles[j].sin_cos();
        }
        Self { angles, sin, cos }
    }

    /// Of the angles moved by `h·rate` (an RK4 stage, `rate` the stage's derivative). The steps
    /// are small (a 1 ms step turns a fraction of a milliradian), so `sin(a + δ)` and
    /// `cos(a + δ)` come from the start's values and short series for `sin δ`, `cos δ`: a quarter
    /// of the `sin_cos` calls, the step's largest cost. A larger step falls back to `sin_cos`.
    #[inline]
    fn shifted(&self, rate: &[f64; STATE_LEN], h: f64) -> Self {
        let delta = [
            h * rate[STATE_YAW],
            h * rate[STATE_PITCH],
            h * rate[STATE_ROLL],
        ];
        let mut out = *self;
        for (j, &d) in delta.iter().enumerate() {
            out.angles[j] = self.angles[j] + d;
            if d.abs() <= SMALL_ANGLE_RAD {
                let d2 = d * d;
                // Taylor series in Horner form (multiplications only: divisions cost more).
                let sin_d =
                    d * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))));
                let cos_d = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
                out.sin[j] = self.sin[j] * cos_d + self.cos[j] * sin_d;
                out.cos[j] = self.cos[j] * cos_d - self.sin[j] * sin_d;
            } else {
                (out.sin[j], out.cos[j]) = out.angles[j].sin_cos();
            }
        }
        out
    }
}

/// Converts an acceleration between ENU and NED (the map is its own inverse).
pub(crate) fn enu_ned(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.y, v.x, -v.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    fn fly(model: &GuidanceModel, control: &[f64; 4], seconds: f64, dt: f64) -> [f64; 13] {
        let steps = (seconds / dt).round() as usize;
        let stepper = Stepper::new(model, dt);
        let mut state = [0.0; 13];
        for _ in 0..steps {
            stepper.advance(model, &mut state, control);
        }
        state
    }

    #[test]
    fn shifted_trig_matches_sin_cos() {
        // Angles across several turns, steps up to the series' limit and beyond (fallback).
        let mut worst = 0.0_f64;
        for i in 0..2000 {
            let a = -20.0 + 0.0203 * f64::from(i);
            let mut state = [0.0; STATE_LEN];
            state[STATE_YAW] = a;
            state[STATE_PITCH] = -0.7 * a;
            state[STATE_ROLL] = 0.3 * a + 1.0;
            let base = EulerTrig::of(&state);
            for rate in [1e-9, 3e-4, -2e-3, 9.9e-3, -1e-2, 0.05, 2.0] {
                let mut k = [0.0; STATE_LEN];
                (k[STATE_YAW], k[STATE_PITCH], k[STATE_ROLL]) = (rate, -rate, 0.5 * rate);
                let shifted = base.shifted(&k, 1.0);
                let mut moved = state;
                for j in [STATE_YAW, STATE_PITCH, STATE_ROLL] {
                    moved[j] += k[j];
                }
                let exact = EulerTrig::of(&moved);
                for j in 0..3 {
                    // In units of the rounding of the moved angle itself (what sin_cos sees).
                    let ulp = f64::EPSILON * exact.angles[j].abs().max(1.0);
                    worst = worst
                        .max((shifted.sin[j] - exact.sin[j]).abs() / ulp)
                        .max((shifted.cos[j] - exact.cos[j]).abs() / ulp);
                }
            }
        }
        assert!(worst <= 2.0, "largest error {worst} ulp");
    }

    /// Plain RK4 on `derivative`, no exact lags: the independent reference.
    fn reference_rk4(model: &GuidanceModel, control: &[f64; 4], seconds: f64, h: f64) -> [f64; 13] {
        let add = |s: &[f64; 13], k: &[f64; 13], f: f64| {
            let mut out = *s;
            for i in 0..13 {
                out[i] += f * k[i];
            }
            out
        };
        let mut s = [0.0; 13];
        for _ in 0..(seconds / h).round() as usize {
            let k1 = model.derivative(&s, control);
            let k2 = model.derivative(&add(&s, &k1, 0.5 * h), control);
            let k3 = model.derivative(&add(&s, &k2, 0.5 * h), control);
            let k4 = model.derivative(&add(&s, &k3, h), control);
            for i in 0..13 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
            }
        }
        s
    }

    /// MATLAB's documentation example (`derivative` page): roll π/12, thrust 1 N, 0.1 kg,
    /// from rest, 3 s with ode45.
    #[test]
    fn golden_matlab_roll_example() {
        let model = GuidanceModel::default();
        let control = [PI / 12.0, 0.0, 0.0, 1.0];
        let state = fly(&model, &control, 3.0, 0.001);
        let sdot = model.derivative(&state, &control);
        // Steady acceleration (0, +2.59, +0.15) m/s² in NED: 10·sin 15°, 9.81 − 10·cos 15°.
        assert_relative_eq!(sdot[3], 0.0, epsilon = 1e-9);
        assert_relative_eq!(sdot[4], 2.59, max_relative = 0.02);
        assert_relative_eq!(sdot[5], 0.15, max_relative = 0.02);
        assert_relative_eq!(sdot[4], 10.0 * (PI / 12.0).sin(), max_relative = 1e-6);
        assert_relative_eq!(
            sdot[5],
            9.81 - 10.0 * (PI / 12.0).cos(),
            max_relative = 1e-5
        );
        // The attitude has settled on the command, the thrust on 1 N.
        assert_relative_eq!(state[STATE_ROLL], PI / 12.0, epsilon = 1e-9);
        assert_relative_eq!(state[STATE_THRUST], 1.0, epsilon = 1e-12);
        assert_relative_eq!(state[0], 0.0, epsilon = 1e-12);
        // "About 11.6 m sideways and 0.68 m of descent" are ½·a·t² of the steady acceleration
        // (11.65 m, 0.68 m). The model gets there after the critically damped roll loop's lag of
        // 2/ω = 34 ms, which costs a_y·t·2/ω = 0.27 m sideways (11.38 m, −1.9 %); and while it
        // rolls in, 1 N of thrust tilted less than 15° out-lifts the 0.981 N weight, so it
        // first climbs a little: 0.64 m of descent (−6 %). (The doc's plot starts at z = 1.)
        assert_relative_eq!(state[1], 11.6, max_relative = 0.02);
        assert_relative_eq!(state[2], 0.68, max_relative = 0.07);
        let lag = 2.0 / 3402.97_f64.sqrt();
        let a_y = 10.0 * (PI / 12.0).sin();
        assert_relative_eq!(
            state[1],
            0.5 * a_y * 9.0 - a_y * 3.0 * lag,
            max_relative = 2e-3
        );
        // And the 1 ms exact-lag scheme agrees with a plain RK4 reference at 5 µs (ode45-grade).
        let reference = reference_rk4(&model, &control, 3.0, 5e-6);
        for i in 0..13 {
            assert_relative_eq!(state[i], reference[i], epsilon = 1e-6, max_relative = 1e-6);
        }
    }

    #[test]
    fn hover_is_an_equilibrium() {
        let model = GuidanceModel::default();
        let mut state = [0.0; 13];
        state[STATE_THRUST] = model.config().hover_thrust_n();
        let control = [0.0, 0.0, 0.0, model.config().hover_thrust_n()];
        let sdot = model.derivative(&state, &control);
        for x in sdot {
            assert_relative_eq!(x, 0.0, epsilon = 1e-12);
        }
        let next = model.step(&state, &control, 0.5).unwrap();
        for (a, b) in next.iter().zip(state.iter()) {
            assert_relative_eq!(a, b, epsilon = 1e-12);
        }
    }

    #[test]
    fn lags_are_exact_first_order() {
        let model = GuidanceModel::default();
        let control = [0.0, 0.0, 0.5, 2.0];
        let state = model.step(&[0.0; 13], &control, 0.001).unwrap();
        assert_relative_eq!(
            state[STATE_THRUST],
            2.0 * (1.0 - (-3.9_f64).exp()),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            state[STATE_R],
            0.5 * (1.0 - (-1.95_f64).exp()),
            max_relative = 1e-12
        );
    }

    #[test]
    fn step_agrees_with_derivative_for_small_steps() {
        let model = GuidanceModel::default();
        let mut state = [0.0; 13];
        state[3..6].copy_from_slice(&[1.0, -2.0, 0.5]);
        state[STATE_YAW] = 0.3;
        state[STATE_PITCH] = 0.1;
        state[STATE_ROLL] = -0.2;
        state[STATE_P] = 0.4;
        state[STATE_Q] = -0.1;
        state[STATE_R] = 0.2;
        state[STATE_THRUST] = 1.1;
        let control = [0.1, -0.05, 0.2, 1.1];
        let dt = 1e-6;
        let next = model.step(&state, &control, dt).unwrap();
        let sdot = model.derivative(&state, &control);
        for i in 0..13 {
            assert_relative_eq!(
                (next[i] - state[i]) / dt,
                sdot[i],
                epsilon = 1e-2,
                max_relative = 1e-3
            );
        }
    }

    /// Halving the step changes a 10 s open-loop flight's final position by far less than 1 mm.
    #[test]
    fn halving_the_step_changes_a_10_s_flight_by_under_a_millimetre() {
        let model = GuidanceModel::default();
        let control = [0.2, -0.1, 0.3, 1.05];
        let a = fly(&model, &control, 10.0, 0.001);
        let b = fly(&model, &control, 10.0, 0.0005);
        let distance =
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        assert!(distance < 1e-3, "moved {distance} m");
        // In fact by a few micrometres.
        assert!(distance < 1e-5, "moved {distance} m");
        // And it went somewhere (~100 m).
        assert!(a[0].hypot(a[1]) > 50.0);
    }

    #[test]
    fn large_steps_stay_stable_through_substeps() {
        let model = GuidanceModel::default();
        let control = [0.1, 0.0, 0.0, 1.0];
        let coarse = fly(&model, &control, 2.0, 0.05);
        let fine = fly(&model, &control, 2.0, 0.001);
        for i in 0..13 {
            assert_relative_eq!(coarse[i], fine[i], epsilon = 1e-6);
        }
    }

    #[test]
    fn rejects_bad_step() {
        let model = GuidanceModel::default();
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY, 11.0] {
            assert!(matches!(
                model.step(&[0.0; 13], &[0.0; 4], dt),
                Err(SimError::InvalidInput { name: "dt_s", .. })
            ));
        }
    }

    #[test]
    fn rejects_non_finite_state_and_control() {
        let model = GuidanceModel::default();
        let mut state = [0.0; 13];
        state[4] = f64::NAN;
        assert!(matches!(
            model.step(&state, &[0.0; 4], 0.001),
            Err(SimError::NonFinite {
                name: "state",
                index: 4
            })
        ));
        assert!(matches!(
            model.step(&[0.0; 13], &[0.0, f64::INFINITY, 0.0, 0.0], 0.001),
            Err(SimError::NonFinite {
                name: "control",
                index: 1
            })
        ));
    }

    #[test]
    fn rejects_bad_config() {
        let bad = [
            GuidanceConfig {
                mass_kg: 0.0,
                ..GuidanceConfig::default()
            },
            GuidanceConfig {
                mass_kg: f64::NAN,
                ..GuidanceConfig::default()
            },
            GuidanceConfig {
                pd_roll: [f64::NAN, 1.0],
                ..GuidanceConfig::default()
            },
            GuidanceConfig {
                pd_pitch: [1.0, -1.0],
                ..GuidanceConfig::default()
            },
            GuidanceConfig {
                p_yaw_rate: -1.0,
                ..GuidanceConfig::default()
            },
            GuidanceConfig {
                p_thrust: f64::INFINITY,
                ..GuidanceConfig::default()
            },
            GuidanceConfig {
                gravity_mps2: f64::NAN,
                ..GuidanceConfig::default()
            },
        ];
        for config in bad {
            assert!(matches!(
                GuidanceModel::new(config),
                Err(SimError::InvalidInput { .. })
            ));
        }
        assert!(GuidanceModel::new(GuidanceConfig::default()).is_ok());
    }
}
