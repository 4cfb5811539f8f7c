//! The quadrotor simulation: `GuidanceModel` (MATLAB's multirotor guidance model, NED), the
//! `Flight` that `simulate` (in [`crate::simulate`]) and `fly` return, and the simulation settings
//! they take.

use dastar::fly::{FlyConfig, flight_metrics_json, measure_flight};
use dastar::grid::ObstacleWorld;
use dastar::nalgebra::{Point3, Vector3};
use dastar::quadsim::{
    CONTROL_LEN, Flight, FlightMetrics, GuidanceConfig, GuidanceModel, Outcome, PidGains,
    QuadState, Reference, STATE_LEN, SimConfig, SimError, YawPolicy, simulate,
};
use numpy::{PyArray2, PyArrayDyn};
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    Int, float_vector, int_text, json_object_to_dict, rows_array, shaped_array, whole,
};
use crate::detach;
use crate::errors::{PyDastarError, invalid_input};

/// Arc-length spacing of the reference samples tracking errors are measured against, metres.
pub(crate) const METRIC_SPACING_M: f64 = 0.1;

/// The follower names `simulate` and `fly` take.
const FOLLOWERS: [&str; 2] = ["triplet", "trajectory"];

/// `values` as exactly `N` finite numbers, or `InvalidInputError` naming `what`.
fn fixed_finite<const N: usize>(py: Python<'_>, values: &[f64], what: &str) -> PyResult<[f64; N]> {
    let out: [f64; N] = values.try_into().map_err(|_| {
        invalid_input(
            py,
            format!("{what} must have {N} elements, got {}", values.len()),
        )
    })?;
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        return Err(invalid_input(
            py,
            format!("{what}[{i}] must be finite, got {}", out[i]),
        ));
    }
    Ok(out)
}

/// A 13-element state and a 4-element control from array-likes.
fn state_and_control(
    state: &Bound<'_, PyAny>,
    control: &Bound<'_, PyAny>,
) -> PyResult<([f64; STATE_LEN], [f64; CONTROL_LEN])> {
    let py = state.py();
    let s = fixed_finite::<STATE_LEN>(py, &float_vector(state, "state")?, "state")?;
    let c = fixed_finite::<CONTROL_LEN>(py, &float_vector(control, "control")?, "control")?;
    Ok((s, c))
}

/// MATLAB UAV Toolbox's multirotor guidance model, in MATLAB's order and frame (NED): state
/// `(x, y, z, vx, vy, vz, yaw, pitch, roll, p, q, r, thrust)`, control `(roll, pitch, yaw_rate,
/// thrust)` in rad, rad/s and N.
#[pyclass(name = "GuidanceModel", module = "dastar_rs", frozen)]
pub struct PyGuidanceModel {
    /// The model.
    inner: GuidanceModel,
}

#[pymethods]
impl PyGuidanceModel {
    /// A model with MATLAB's `Configuration` (defaults are MATLAB's, `GuidanceConfig::default()`).
    #[new]
    #[pyo3(
        signature = (
            *,
            mass_kg = GuidanceConfig::default().mass_kg,
            pd_roll = (GuidanceConfig::default().pd_roll[0], GuidanceConfig::default().pd_roll[1]),
            pd_pitch = (GuidanceConfig::default().pd_pitch[0], GuidanceConfig::default().pd_pitch[1]),
            p_yaw_rate = GuidanceConfig::default().p_yaw_rate,
            p_thrust = GuidanceConfig::default().p_thrust,
            gravity = GuidanceConfig::default().gravity_mps2,
        ),
        text_signature = "(*, mass_kg=0.1, pd_roll=(3402.97, 116.67), pd_pitch=(3402.97, 116.67), \
            p_yaw_rate=1950.0, p_thrust=3900.0, gravity=9.81)"
    )]
    fn new(
        mass_kg: f64,
        pd_roll: (f64, f64),
        pd_pitch: (f64, f64),
        p_yaw_rate: f64,
        p_thrust: f64,
        gravity: f64,
    ) -> PyResult<Self> {
        let config = GuidanceConfig {
            pd_roll: [pd_roll.0, pd_roll.1],
            pd_pitch: [pd_pitch.0, pd_pitch.1],
            p_yaw_rate,
            p_thrust,
            mass_kg,
            gravity_mps2: gravity,
        };
        let inner = GuidanceModel::new(config).map_err(PyDastarError::from)?;
        Ok(Self { inner })
    }

    /// The state's time derivative (MATLAB's `derivative`, no wind), NED: a `(13,)` array.
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        control: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (s, c) = state_and_control(state, control)?;
        shaped_array(py, &[STATE_LEN], self.inner.derivative(&s, &c).to_vec())
    }

    /// The state after `dt` seconds with the control held: a `(13,)` array.
    fn step<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        control: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (s, c) = state_and_control(state, control)?;
        let next = detach(py, || self.inner.step(&s, &c, dt))?;
        shaped_array(py, &[STATE_LEN], next.to_vec())
    }

    /// The mass, kg.
    #[getter]
    fn mass_kg(&self) -> f64 {
        self.inner.config().mass_kg
    }

    /// The thrust that holds a hover, N.
    #[getter]
    fn hover_thrust_n(&self) -> f64 {
        self.inner.config().hover_thrust_n()
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "GuidanceModel(mass_kg={:?}, pd_roll={:?}, pd_pitch={:?}, p_yaw_rate={:?}, \
             p_thrust={:?}, gravity={:?})",
            c.mass_kg, c.pd_roll, c.pd_pitch, c.p_yaw_rate, c.p_thrust, c.gravity_mps2
        )
    }
}

/// A simulated flight: the ENU state log, how it ended and its metrics.
#[pyclass(name = "Flight", module = "dastar_rs", frozen)]
pub struct PyFlight {
    /// The flight.
    pub(crate) flight: Flight,
    /// Its metrics.
    pub(crate) metrics: FlightMetrics,
}

/// An optional number as Python prints it (`None` or the float's `repr`), for `__repr__`.
pub(crate) fn python_option(value: Option<f64>) -> String {
    value.map_or_else(|| "None".to_owned(), |v| format!("{v:?}"))
}

/// The Python name of an outcome.
pub(crate) fn outcome_name(o: Outcome) -> &'static str {
    match o {
        Outcome::Reached => "reached",
        Outcome::TimedOut => "timed_out",
    }
}

impl PyFlight {
    /// The metrics as a JSON object (also what `/metrics` holds): the facade's one JSON form
    /// of a flight's metrics.
    pub(crate) fn metrics_json(&self) -> serde_json::Value {
        flight_metrics_json(&self.metrics, outcome_name(self.flight.outcome))
    }
}

#[pymethods]
impl PyFlight {
    /// `(T,)` times of the logged states, s.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        shaped_array(py, &[self.flight.t_s.len()], self.flight.t_s.clone())
    }

    /// `(T, 13)` logged states: ENU position and velocity in columns 0–5, then yaw, pitch, roll
    /// (rad), body rates (rad/s) and thrust (N).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_array(py, &self.flight.states)
    }

    /// `"reached"` or `"timed_out"`.
    #[getter]
    fn outcome(&self) -> &'static str {
        outcome_name(self.flight.outcome)
    }

    /// When the goal was reached, s (None when timed out).
    #[getter]
    fn reach_time_s(&self) -> Option<f64> {
        self.flight.reach_time_s
    }

    /// The flight's metrics: `distance_m`, `reach_time_s`, `duration_s`, `max_speed_mps`,
    /// `mean_speed_mps`, `distance_mean_speed_mps`, `max_tracking_error_m`,
    /// `rms_tracking_error_m`, `min_clearance_m` (None when no obstacles are known), `outcome`;
    /// `uav_radius_m` (None when no obstacles are known), `safety_violations` and
    /// `time_inside_radius_s` (stretches and time inside it), `log_spacing_m` (largest gap
    /// between logged positions).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        json_object_to_dict(py, &self.metrics_json())
    }

    fn __len__(&self) -> usize {
        self.flight.len()
    }

    fn __repr__(&self) -> String {
        let m = &self.metrics;
        format!(
            "Flight(outcome='{}', samples={}, reach_time_s={}, distance_m={:.3}, \
             max_tracking_error_m={:.3}, min_clearance_m={})",
            outcome_name(self.flight.outcome),
            self.flight.len(),
            python_option(self.flight.reach_time_s),
            m.distance_m,
            m.max_tracking_error_m,
            python_option(m.min_clearance_m)
        )
    }
}

/// The follower a flight uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Follower {
    /// The paper's triplet waypoint follower.
    Triplet,
    /// The time-parameterised trajectory follower.
    Trajectory,
}

impl Follower {
    /// The Python name.
    const fn name(self) -> &'static str {
        match self {
            Self::Triplet => "triplet",
            Self::Trajectory => "trajectory",
        }
    }
}

/// Checks a follower name; `None` is `default`.
pub(crate) fn check_follower(
    py: Python<'_>,
    follower: Option<&str>,
    default: Follower,
) -> PyResult<Follower> {
    match follower {
        None => Ok(default),
        Some("triplet") => Ok(Follower::Triplet),
        Some("trajectory") => Ok(Follower::Trajectory),
        Some(other) => Err(invalid_input(
            py,
            format!("follower must be one of {FOLLOWERS:?}, got '{other}'"),
        )),
    }
}

/// The simulation settings `simulate` and `fly` take as keywords, in the order errors list
/// them. Each maps onto one field of `SimConfig`, except `waypoint_spacing_m`
/// (`FlyConfig::waypoint_spacing_m`); `v_max_mps` and `kp_pos` set the active follower's field
/// (the triplet and trajectory followers have one each, with different defaults).
pub(crate) const SIM_KEYS: [&str; 43] = [
    "dt",
    "max_time_s",
    "log_every",
    "goal_tolerance_m",
    "goal_speed_mps",
    "initial_state",
    "mass_kg",
    "pd_roll",
    "pd_pitch",
    "p_yaw_rate",
    "p_thrust",
    "gravity",
    "v_max_mps",
    "kp_pos",
    "r_reach_m",
    "advance_near_aim",
    "waypoint_spacing_m",
    "acceleration_feedforward",
    "pid",
    "pid_kp",
    "pid_ki",
    "pid_kd",
    "pid_integral_limit_mps2",
    "pid_output_limit_mps2",
    "pid_derivative_filter_s",
    "max_tilt_rad",
    "min_thrust_to_weight",
    "max_thrust_to_weight",
    "yaw",
    "yaw_rad",
    "yaw_min_speed_mps",
    "yaw_gain_per_s",
    "max_yaw_rate_rad_s",
    "wind_mps",
    "gust_rms_mps",
    "wind_seed",
    "gust_length_m",
    "gust_vertical_length_m",
    "gust_speed_mps",
    "drag_per_s",
    "position_noise_m",
    "velocity_noise_mps",
    "noise_seed",
];

/// The PID presets `pid=` names.
const PID_PRESETS: [&str; 2] = ["default", "paper"];

/// The yaw policies `yaw=` names.
const YAW_POLICIES: [&str; 2] = ["hold", "face_velocity"];

/// Speed below which `yaw='face_velocity'` holds the heading unless `yaw_min_speed_mps` says
/// otherwise, m/s (ours: a tenth of the paper's 5 m/s cruise, where the velocity direction is
/// still well defined).
const FACE_VELOCITY_MIN_SPEED_MPS: f64 = 0.5;

/// The Python name of an argument's type, for error messages.
fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "?".to_owned(), |n| n.to_string())
}

/// Setting `key` as a number: `TypeError` naming it for a non-number, `InvalidInputError` for
/// an integer past the float range.
fn setting_number(key: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    value.extract::<f64>().map_err(|e| {
        if e.is_instance_of::<PyOverflowError>(value.py()) {
            invalid_input(
                value.py(),
                format!("invalid {key}: out of range, got {}", int_text(value)),
            )
        } else {
            PyTypeError::new_err(format!("{key} must be a number, got {}", type_name(value)))
        }
    })
}

/// Setting `key` as a flag (`True` or `False`).
fn setting_flag(key: &str, value: &Bound<'_, PyAny>) -> PyResult<bool> {
    value.extract::<bool>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{key} must be True or False, got {}",
            type_name(value)
        ))
    })
}

/// Setting `key` as a name.
fn setting_name(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    value.extract::<String>().map_err(|_| {
        PyTypeError::new_err(format!("{key} must be a string, got {}", type_name(value)))
    })
}

/// Setting `key` as a non-negative integer of any size (huge ones are refused by [`whole`]).
fn setting_count(key: &str, value: &Bound<'_, PyAny>) -> PyResult<usize> {
    let count = value.extract::<Int>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{key} must be an integer, got {}",
            type_name(value)
        ))
    })?;
    whole(value.py(), key, count)
}

/// Setting `key` as a seed: an integer in `[0, 2**64)`.
fn setting_seed(key: &str, value: &Bound<'_, PyAny>) -> PyResult<u64> {
    let seed = value.extract::<Int>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{key} must be an integer, got {}",
            type_name(value)
        ))
    })?;
    whole(value.py(), key, seed)
}

/// Setting `key` as exactly `N` finite numbers.
fn setting_numbers<const N: usize>(key: &str, value: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    fixed_finite::<N>(value.py(), &float_vector(value, key)?, key)
}

/// Refuses setting `key` of `owner` when the flight uses another follower: it would be
/// silently ignored.
fn for_follower(py: Python<'_>, key: &str, owner: Follower, active: Follower) -> PyResult<()> {
    if owner == active {
        Ok(())
    } else {
        Err(invalid_input(
            py,
            format!(
                "{key} is a setting of follower='{}', but this flight uses follower='{}'",
                owner.name(),
                active.name()
            ),
        ))
    }
}

/// A configuration check's error, with the field renamed to the Python keyword by `key`.
fn setting_error(py: Python<'_>, e: SimError, key: impl Fn(&str) -> String) -> PyErr {
    match e {
        SimError::InvalidInput { name, reason } => {
            invalid_input(py, format!("invalid {}: {reason}", key(name)))
        }
        other => PyDastarError::from(other).into(),
    }
}

/// Checks `config` group by group, so errors name the Python keyword (the followers' configs
/// share field names, and the PID's `kp` is `pid_kp` here).
fn check_sim_config(py: Python<'_>, config: &SimConfig) -> PyResult<()> {
    let same = |field: &str| field.to_owned();
    config.model.validate().map_err(|e| {
        setting_error(py, e, |field| match field {
            "gravity_mps2" => "gravity".to_owned(),
            other => other.to_owned(),
        })
    })?;
    config
        .triplet
        .validate()
        .map_err(|e| setting_error(py, e, same))?;
    config
        .trajectory
        .validate()
        .map_err(|e| setting_error(py, e, same))?;
    config
        .pid
        .validate()
        .map_err(|e| setting_error(py, e, |field| format!("pid_{field}")))?;
    config.wind.validate().map_err(|e| {
        setting_error(py, e, |field| match field {
            "steady_mps" => "wind_mps".to_owned(),
            other => other.to_owned(),
        })
    })?;
    config.noise.validate().map_err(|e| {
        setting_error(py, e, |field| match field {
            "position_sigma_m" => "position_noise_m".to_owned(),
            "velocity_sigma_mps" => "velocity_noise_mps".to_owned(),
            other => other.to_owned(),
        })
    })?;
    config.allocation.validate().map_err(|e| {
        setting_error(py, e, |field| match field {
            "yaw.yaw_rad" => "yaw_rad".to_owned(),
            "yaw.min_speed_mps" => "yaw_min_speed_mps".to_owned(),
            other => other.to_owned(),
        })
    })?;
    // The nested configurations pass, so what is left is the top level and the initial state.
    config.validate().map_err(|e| {
        setting_error(py, e, |field| match field {
            "dt_s" => "dt".to_owned(),
            other => other.to_owned(),
        })
    })
}

/// The `f64` field of `config` that the plain-number setting `key` sets (`None` for other
/// keys). `v_max_mps` and `kp_pos` belong to the active `follower`.
fn number_field<'c>(
    config: &'c mut SimConfig,
    follower: Follower,
    key: &str,
) -> Option<&'c mut f64> {
    let (triplet, trajectory) = (&mut config.triplet, &mut config.trajectory);
    Some(match (key, follower) {
        ("dt", _) => &mut config.dt_s,
        ("max_time_s", _) => &mut config.max_time_s,
        ("goal_tolerance_m", _) => &mut config.goal_tolerance_m,
        ("goal_speed_mps", _) => &mut config.goal_speed_mps,
        ("mass_kg", _) => &mut config.model.mass_kg,
        ("p_yaw_rate", _) => &mut config.model.p_yaw_rate,
        ("p_thrust", _) => &mut config.model.p_thrust,
        ("gravity", _) => &mut config.model.gravity_mps2,
        ("v_max_mps", Follower::Triplet) => &mut triplet.v_max_mps,
        ("v_max_mps", Follower::Trajectory) => &mut trajectory.v_max_mps,
        ("kp_pos", Follower::Triplet) => &mut triplet.kp_pos,
        ("kp_pos", Follower::Trajectory) => &mut trajectory.kp_pos,
        ("r_reach_m", _) => &mut triplet.r_reach_m,
        ("pid_kp", _) => &mut config.pid.kp,
        ("pid_ki", _) => &mut config.pid.ki,
        ("pid_kd", _) => &mut config.pid.kd,
        ("pid_integral_limit_mps2", _) => &mut config.pid.integral_limit_mps2,
        ("pid_output_limit_mps2", _) => &mut config.pid.output_limit_mps2,
        ("pid_derivative_filter_s", _) => &mut config.pid.derivative_filter_s,
        ("max_tilt_rad", _) => &mut config.allocation.max_tilt_rad,
        ("min_thrust_to_weight", _) => &mut config.allocation.min_thrust_to_weight,
        ("max_thrust_to_weight", _) => &mut config.allocation.max_thrust_to_weight,
        ("yaw_gain_per_s", _) => &mut config.allocation.yaw_gain_per_s,
        ("max_yaw_rate_rad_s", _) => &mut config.allocation.max_yaw_rate_rad_s,
        ("gust_rms_mps", _) => &mut config.wind.gust_rms_mps,
        ("gust_length_m", _) => &mut config.wind.gust_length_m,
        ("gust_vertical_length_m", _) => &mut config.wind.gust_vertical_length_m,
        ("gust_speed_mps", _) => &mut config.wind.gust_speed_mps,
        ("drag_per_s", _) => &mut config.wind.drag_per_s,
        ("position_noise_m", _) => &mut config.noise.position_sigma_m,
        ("velocity_noise_mps", _) => &mut config.noise.velocity_sigma_mps,
        _ => return None,
    })
}

/// The follower a follower-specific setting belongs to (`None` for the others).
fn owner_of(key: &str) -> Option<Follower> {
    match key {
        "r_reach_m" | "advance_near_aim" | "waypoint_spacing_m" => Some(Follower::Triplet),
        "acceleration_feedforward" => Some(Follower::Trajectory),
        _ => None,
    }
}

/// The yaw settings as given, resolved by [`yaw`] once all are read.
#[derive(Default)]
struct YawSettings {
    /// `yaw`: the policy's name.
    policy: Option<String>,
    /// `yaw_rad`: the heading `hold` keeps, rad.
    yaw_rad: Option<f64>,
    /// `yaw_min_speed_mps`: the speed below which `face_velocity` holds the heading, m/s.
    min_speed_mps: Option<f64>,
}

/// Where the triplet follower's waypoints come from, which decides whether the
/// `waypoint_spacing_m` setting applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Waypoints {
    /// Spaced `waypoint_spacing_m` apart along a curve.
    AlongCurve,
    /// Flown as given; the text completes "this flight …" in the error refusing
    /// `waypoint_spacing_m`.
    Given(&'static str),
}

/// The settings of a flight: the simulator's, and the spacing of the triplet follower's
/// waypoints along a curve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FlightSettings {
    /// The simulation configuration.
    pub(crate) sim: SimConfig,
    /// The `waypoint_spacing_m` setting, metres (`FlyConfig::waypoint_spacing_m`).
    pub(crate) waypoint_spacing_m: f64,
}

/// The simulation configuration of `base` (and `FlyConfig::default()`'s waypoint spacing) with
/// the keyword `settings` of `simulate` or `fly` applied (any of [`SIM_KEYS`]), checked, for a
/// flight with `follower` whose waypoints come from `waypoints`.
///
/// # Errors
/// `InvalidInputError` for an unknown key (listing the accepted ones), a setting of the other
/// follower, `waypoint_spacing_m` for waypoints not along a curve, or a value out of range,
/// naming the key; `TypeError` naming the key for a value of the wrong type.
pub(crate) fn sim_config(
    py: Python<'_>,
    base: &SimConfig,
    follower: Follower,
    waypoints: Waypoints,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<FlightSettings> {
    let mut flight = FlightSettings {
        sim: *base,
        waypoint_spacing_m: FlyConfig::default().waypoint_spacing_m,
    };
    let mut yaw_settings = YawSettings::default();
    if let Some(settings) = settings {
        // The preset first, so `pid_*` settings refine it whatever the keyword order.
        if let Some(preset) = settings.get_item("pid")? {
            flight.sim.pid = match setting_name("pid", &preset)?.as_str() {
                "default" => PidGains::default(),
                "paper" => PidGains::paper(),
                other => {
                    return Err(invalid_input(
                        py,
                        format!("pid must be one of {PID_PRESETS:?}, got '{other}'"),
                    ));
                }
            };
        }
        for (key, value) in settings.iter() {
            let key: String = key.extract()?;
            apply_setting(
                &mut flight,
                &mut yaw_settings,
                follower,
                waypoints,
                &key,
                &value,
            )?;
        }
    }
    let config = &mut flight.sim;
    config.allocation.yaw = yaw(py, config.allocation.yaw, &yaw_settings)?;
    check_sim_config(py, config)?;
    Ok(flight)
}

/// Applies setting `key` to `flight` (or, for the yaw policy, to `yaw_settings`).
fn apply_setting(
    flight: &mut FlightSettings,
    yaw_settings: &mut YawSettings,
    follower: Follower,
    waypoints: Waypoints,
    key: &str,
    value: &Bound<'_, PyAny>,
) -> PyResult<()> {
    let py = value.py();
    if let Some(owner) = owner_of(key) {
        for_follower(py, key, owner, follower)?;
    }
    let config = &mut flight.sim;
    if let Some(field) = number_field(config, follower, key) {
        *field = setting_number(key, value)?;
        return Ok(());
    }
    match key {
        "pid" => {} // applied first
        "log_every" => config.log_every = setting_count(key, value)?,
        "initial_state" => {
            config.initial_state = if value.is_none() {
                None
            } else {
                Some(QuadState::from_row(&setting_numbers(key, value)?))
            };
        }
        "pd_roll" => config.model.pd_roll = setting_numbers(key, value)?,
        "wind_mps" => {
            config.wind.steady_mps = Vector3::from(setting_numbers::<3>(key, value)?);
        }
        "wind_seed" => config.wind.seed = setting_seed(key, value)?,
        "noise_seed" => config.noise.seed = setting_seed(key, value)?,
        "pd_pitch" => config.model.pd_pitch = setting_numbers(key, value)?,
        "advance_near_aim" => config.triplet.advance_near_aim = setting_flag(key, value)?,
        "acceleration_feedforward" => {
            config.trajectory.acceleration_feedforward = setting_flag(key, value)?;
        }
        "yaw" => yaw_settings.policy = Some(setting_name(key, value)?),
        "yaw_rad" => yaw_settings.yaw_rad = Some(setting_number(key, value)?),
        "yaw_min_speed_mps" => yaw_settings.min_speed_mps = Some(setting_number(key, value)?),
        "waypoint_spacing_m" => {
            flight.waypoint_spacing_m = waypoint_spacing(key, value, waypoints)?;
        }
        other => {
            return Err(invalid_input(
                py,
                format!(
                    "unknown simulation setting '{other}'; the settings are {}",
                    SIM_KEYS.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// The `waypoint_spacing_m` setting (`key`): a finite number of metres ≥ 0.01, refused (it
/// would be ignored) when the flight's waypoints are not spaced along a curve.
fn waypoint_spacing(key: &str, value: &Bound<'_, PyAny>, waypoints: Waypoints) -> PyResult<f64> {
    let py = value.py();
    if let Waypoints::Given(what) = waypoints {
        return Err(invalid_input(
            py,
            format!(
                "{key} spaces the triplet follower's waypoints along a curve (simulate with a \
                 NurbsCurve, fly with smooth=True), but this flight {what}"
            ),
        ));
    }
    let spacing_m = setting_number(key, value)?;
    // `FlyConfig::validate`'s rule: below a centimetre the waypoints stop making sense.
    if spacing_m.is_finite() && spacing_m >= 0.01 {
        Ok(spacing_m)
    } else {
        Err(invalid_input(
            py,
            format!("invalid {key}: must be a finite number of metres ≥ 0.01, got {spacing_m}"),
        ))
    }
}

/// The yaw policy from the `yaw`, `yaw_rad` and `yaw_min_speed_mps` settings over `base`;
/// a value for the policy not chosen is refused rather than ignored.
fn yaw(py: Python<'_>, base: YawPolicy, settings: &YawSettings) -> PyResult<YawPolicy> {
    let hold = match settings.policy.as_deref() {
        None => matches!(base, YawPolicy::Hold { .. }),
        Some("hold") => true,
        Some("face_velocity") => false,
        Some(other) => {
            return Err(invalid_input(
                py,
                format!("yaw must be one of {YAW_POLICIES:?}, got '{other}'"),
            ));
        }
    };
    let misplaced = |key: &str, owner: &str, active: &str| {
        invalid_input(
            py,
            format!("{key} is a setting of yaw='{owner}', but this flight uses yaw='{active}'"),
        )
    };
    if hold {
        if settings.min_speed_mps.is_some() {
            return Err(misplaced("yaw_min_speed_mps", "face_velocity", "hold"));
        }
        let kept = match base {
            YawPolicy::Hold { yaw_rad } => yaw_rad,
            YawPolicy::FaceVelocity { .. } => 0.0,
        };
        Ok(YawPolicy::Hold {
            yaw_rad: settings.yaw_rad.unwrap_or(kept),
        })
    } else {
        if settings.yaw_rad.is_some() {
            return Err(misplaced("yaw_rad", "hold", "face_velocity"));
        }
        let kept = match base {
            YawPolicy::FaceVelocity { min_speed_mps } => min_speed_mps,
            YawPolicy::Hold { .. } => FACE_VELOCITY_MIN_SPEED_MPS,
        };
        Ok(YawPolicy::FaceVelocity {
            min_speed_mps: settings.min_speed_mps.unwrap_or(kept),
        })
    }
}

/// Flies `reference` with `config` and measures it against `samples` (and the clearance to
/// `world`'s boxes, judged against the UAV radius).
pub(crate) fn fly_and_measure(
    reference: &Reference,
    samples: &[Point3<f64>],
    world: Option<(&ObstacleWorld, f64)>,
    config: &SimConfig,
) -> Result<PyFlight, PyDastarError> {
    let flight = simulate(reference, config)?;
    let metrics = match world {
        Some((world, uav_radius_m)) => measure_flight(&flight, samples, world, uav_radius_m)?,
        None => FlightMetrics::compute(&flight, samples, None)?,
    };
    Ok(PyFlight { flight, metrics })
}
