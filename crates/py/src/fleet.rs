//! Many drones, one sky: `Airspace`, `Intent`, `Reservation`, `conflicts` and `RefusedError`.

use std::path::PathBuf;

use dastar::fleet::{
    self, Airspace, ConflictInterval, FleetConfig, FleetError, Flight, Intent, RandomIntents,
    Refusal, Reservation, Rest, Separation,
};
use dastar::nalgebra::Vector3;
use dastar::nurbs::SpeedLimits;
use dastar::quadsim::{SimConfig, WindConfig};
use numpy::{PyArray1, PyArrayDyn};
use pyo3::create_exception;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{
    Int, Xyz, float_array, integer, point3, points_array, shaped_array, tuple3, whole,
};
use crate::errors::{DastarError, PyDastarError, invalid_input};
use crate::grid::PyVoxelGrid;
use crate::nurbs::PyTrajectory;

create_exception!(
    dastar_rs,
    RefusedError,
    DastarError,
    "An airspace refused an intent. `.reason` says why (\"no_slot\": every delay, re-timing and \
     cruise altitude tried conflicts or arrives too late; \"pad_occupied\": the start or goal \
     is taken by another flight's pad; \"no_route\": no route keeps the UAV radius from the \
     obstacles) and `.id` is the intent's id."
);

/// The Python exception for a fleet error.
fn fleet_err(py: Python<'_>, e: FleetError) -> PyErr {
    match e {
        FleetError::Dastar(e) => PyErr::from(PyDastarError::from(e)),
        FleetError::Io(e) => PyErr::from(e),
        other => invalid_input(py, other.to_string()),
    }
}

/// The Python exception for a refusal: `RefusedError` with `.reason` and `.id`, or
/// `InvalidInputError` for a malformed intent.
fn refusal_err(py: Python<'_>, refusal: Refusal) -> PyErr {
    if let Refusal::Invalid { source, .. } = refusal {
        return fleet_err(py, source);
    }
    let id = match &refusal {
        Refusal::NoSlot { id, .. }
        | Refusal::PadOccupied { id, .. }
        | Refusal::NoRoute { id, .. } => *id,
        _ => 0,
    };
    let err = RefusedError::new_err(refusal.to_string());
    let value = err.value(py);
    if value.setattr("reason", refusal.reason()).is_err() || value.setattr("id", id).is_err() {
        return DastarError::new_err(refusal.to_string());
    }
    err
}

/// A request for a flight: id, start and goal (m), earliest departure and optional latest
/// arrival (s), the vehicle's limits and a priority (carried, not used to reorder: requests are
/// served in the order they arrive).
#[pyclass(name = "Intent", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyIntent {
    inner: Intent,
}

#[pymethods]
impl PyIntent {
    #[new]
    #[pyo3(
        signature = (id, start, goal, earliest_departure_s, latest_arrival_s = None, *, v_max_mps = 5.0, a_max_mps2 = 2.0, priority = Int::Fits(0)),
        text_signature = "(id, start, goal, earliest_departure_s, latest_arrival_s=None, *, v_max_mps=5.0, a_max_mps2=2.0, priority=0)"
    )]
    #[expect(clippy::too_many_arguments, reason = "one argument per intent field")]
    fn new(
        py: Python<'_>,
        id: Int,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
        earliest_departure_s: f64,
        latest_arrival_s: Option<f64>,
        v_max_mps: f64,
        a_max_mps2: f64,
        priority: Int,
    ) -> PyResult<Self> {
        let priority = integer(py, "priority", priority)?;
        Ok(Self {
            inner: Intent {
                id: whole(py, "id", id)?,
                start: point3(start, "start")?,
                goal: point3(goal, "goal")?,
                earliest_departure_s,
                latest_arrival_s,
                limits: SpeedLimits {
                    v_max_mps,
                    a_max_mps2,
                    ..SpeedLimits::default()
                },
                priority,
            },
        })
    }

    /// The intent's id.
    #[getter]
    fn id(&self) -> u64 {
        self.inner.id
    }

    /// The start `(x, y, z)`, m.
    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        tuple3(self.inner.start)
    }

    /// The goal `(x, y, z)`, m.
    #[getter]
    fn goal(&self) -> (f64, f64, f64) {
        tuple3(self.inner.goal)
    }

    /// The earliest departure, s.
    #[getter]
    fn earliest_departure_s(&self) -> f64 {
        self.inner.earliest_departure_s
    }

    /// The latest arrival, s, or None.
    #[getter]
    fn latest_arrival_s(&self) -> Option<f64> {
        self.inner.latest_arrival_s
    }

    /// The speed limit, m/s.
    #[getter]
    fn v_max_mps(&self) -> f64 {
        self.inner.limits.v_max_mps
    }

    /// The acceleration limit, m/s².
    #[getter]
    fn a_max_mps2(&self) -> f64 {
        self.inner.limits.a_max_mps2
    }

    /// The priority.
    #[getter]
    fn priority(&self) -> i32 {
        self.inner.priority
    }

    fn __repr__(&self) -> String {
        let i = &self.inner;
        format!(
            "Intent(id={}, start={:?}, goal={:?}, earliest_departure_s={}, latest_arrival_s={:?})",
            i.id,
            tuple3(i.start),
            tuple3(i.goal),
            i.earliest_departure_s,
            i.latest_arrival_s
        )
    }
}

/// An accepted flight: its timed reference and how it was found.
#[pyclass(name = "Reservation", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyReservation {
    inner: Reservation,
}

#[pymethods]
impl PyReservation {
    /// The intent's id.
    #[getter]
    fn id(&self) -> u64 {
        self.inner.id
    }

    /// Departure time, s.
    #[getter]
    fn departure_s(&self) -> f64 {
        self.inner.departure_s()
    }

    /// Arrival time, s.
    #[getter]
    fn arrival_s(&self) -> f64 {
        self.inner.arrival_s()
    }

    /// Departure minus the earliest departure asked for, s.
    #[getter]
    fn delay_s(&self) -> f64 {
        self.inner.delay_s
    }

    /// How many times slower than its time-optimal profile it flies uniformly.
    #[getter]
    fn retime_factor(&self) -> f64 {
        self.inner.retime_factor
    }

    /// How it was re-timed: `"none"`, `"stretch"` (slower over `slowed_m` only, departure and
    /// route kept) or `"uniform"` (the whole flight `retime_factor` slower).
    #[getter]
    fn retime(&self) -> &'static str {
        self.inner.retime()
    }

    /// The arc-length intervals `(from_m, to_m)` flown at half `v_max`, sorted.
    #[getter]
    fn slowed_m(&self) -> Vec<(f64, f64)> {
        self.inner.slowed_m.iter().map(|c| (c[0], c[1])).collect()
    }

    /// How much longer it flies than its route's time-optimal profile, s.
    #[getter]
    fn added_time_s(&self) -> f64 {
        self.inner.added_time_s
    }

    /// How its route was found: `"cruise"` (climb, straight cruise at `altitude_m`, descend)
    /// or `"sipp"` (searched in space and time around the accepted flights: straight legs from
    /// rest to rest, hovering `hover_s` at their ends).
    #[getter]
    fn routing(&self) -> &'static str {
        self.inner.routing.name()
    }

    /// Per vertex of `route`, how long it hovers there before the next leg, s (empty for a
    /// cruise route).
    #[getter]
    fn hover_s(&self) -> Vec<f64> {
        self.inner.hover_s.clone()
    }

    /// Its cruise altitude, m (a searched route's highest point).
    #[getter]
    fn altitude_m(&self) -> f64 {
        self.inner.altitude_m
    }

    /// Length of its legs, m.
    #[getter]
    fn length_m(&self) -> f64 {
        self.inner.length_m
    }

    /// Length of the route it would have flown alone, m.
    #[getter]
    fn solo_length_m(&self) -> f64 {
        self.inner.solo_length_m
    }

    /// Largest speed of its reference, m/s.
    #[getter]
    fn max_speed_mps(&self) -> f64 {
        self.inner.flight.max_speed_mps()
    }

    /// The legs' ends as an (M, 3) array: start, corners, goal.
    #[getter]
    fn route<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        points_array(py, &self.inner.route)
    }

    /// Positions at absolute times `t_s` (any shape), an array of that shape plus a last axis
    /// of 3: the start before departure, the goal after arrival.
    fn position<'py>(
        &self,
        py: Python<'py>,
        t_s: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (mut shape, times) = float_array(t_s, "t_s")?;
        let flat: Vec<f64> = times
            .iter()
            .flat_map(|&t| {
                let p = self.inner.flight.position(t);
                [p.x, p.y, p.z]
            })
            .collect();
        shape.push(3);
        shaped_array(py, &shape, flat)
    }

    /// Rows `t, x, y, z` every `dt_s` from departure, the arrival included: an (N, 4) array.
    fn sample<'py>(&self, py: Python<'py>, dt_s: f64) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (t0, t1) = (self.inner.departure_s(), self.inner.arrival_s());
        let steps = (t1 - t0) / dt_s;
        if !(dt_s.is_finite() && dt_s > 0.0 && steps <= 1e8) {
            return Err(invalid_input(
                py,
                format!("dt_s must be finite, positive and give at most 1e8 samples, got {dt_s}"),
            ));
        }
        let n = steps.ceil() as usize + 1;
        let mut flat = Vec::with_capacity(4 * n);
        for k in 0..n {
            let t = (t0 + k as f64 * dt_s).min(t1);
            let p = self.inner.flight.position(t);
            flat.extend([t, p.x, p.y, p.z]);
        }
        shaped_array(py, &[n, 4], flat)
    }

    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "Reservation(id={}, departure_s={:.3}, arrival_s={:.3}, delay_s={}, altitude_m={}, routing={:?}, retime={:?}, added_time_s={:.3})",
            r.id,
            r.departure_s(),
            r.arrival_s(),
            r.delay_s,
            r.altitude_m,
            r.routing.name(),
            r.retime(),
            r.added_time_s
        )
    }
}

/// Conflict intervals as a list of dicts.
fn intervals<'py>(py: Python<'py>, found: &[ConflictInterval]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for c in found {
        let d = PyDict::new(py);
        d.set_item("start_s", c.start_s)?;
        d.set_item("end_s", c.end_s)?;
        d.set_item(
            "kind",
            match c.kind {
                fleet::ConflictKind::Air => "air",
                fleet::ConflictKind::Pad => "pad",
            },
        )?;
        d.set_item("t_s", c.closest.t_s)?;
        d.set_item("a", tuple3(c.closest.a))?;
        d.set_item("b", tuple3(c.closest.b))?;
        d.set_item("horizontal_m", c.closest.horizontal_m)?;
        d.set_item("vertical_m", c.closest.vertical_m)?;
        out.append(d)?;
    }
    Ok(out)
}

/// Every interval in which reservations `a` and `b` break the separation minimum (a cylinder,
/// enlarged by both tracks' deviation bounds), as dicts with `start_s`, `end_s`, `kind`
/// (`"air"` or `"pad"`) and the closest approach `t_s`, `a`, `b`, `horizontal_m`, `vertical_m`.
/// Exact: an empty list proves the two keep the separation at every instant.
#[pyfunction(name = "conflicts")]
#[pyo3(signature = (a, b, *, separation_h_m = 10.0, separation_v_m = 5.0))]
pub fn py_conflicts<'py>(
    py: Python<'py>,
    a: &PyReservation,
    b: &PyReservation,
    separation_h_m: f64,
    separation_v_m: f64,
) -> PyResult<Bound<'py, PyList>> {
    let sep = Separation {
        horizontal_m: separation_h_m,
        vertical_m: separation_v_m,
    };
    sep.validate().map_err(|e| fleet_err(py, e))?;
    let found = py.detach(|| fleet::conflicts(&a.inner.flight, &b.inner.flight, &sep));
    intervals(py, &found)
}

/// A named float column of the reservations' frame.
type Column<'a> = (&'static str, &'a dyn Fn(&Reservation) -> f64);

/// The shared sky over one map, accepting flights first come, first served, each with a proof
/// of separation from every flight accepted before it.
#[pyclass(name = "Airspace", module = "dastar_rs")]
pub struct PyAirspace {
    inner: Airspace,
}

#[pymethods]
impl PyAirspace {
    #[new]
    #[pyo3(
        signature = (grid, *, separation_h_m = 10.0, separation_v_m = 5.0, rest = "pad", hold_s = 30.0, uav_radius_m = 0.5, cruise_altitudes_m = None, delay_step_s = 10.0, max_delay_s = 900.0, retime_factors = vec![1.25, 1.5, 2.0], sipp_spacing_m = 10.0, sipp_level_m = 5.0, sipp_max_expansions = Int::Fits(1000)),
        text_signature = "(grid, *, separation_h_m=10.0, separation_v_m=5.0, rest='pad', hold_s=30.0, uav_radius_m=0.5, cruise_altitudes_m=None, delay_step_s=10.0, max_delay_s=900.0, retime_factors=(1.25, 1.5, 2.0), sipp_spacing_m=10.0, sipp_level_m=5.0, sipp_max_expansions=1000)"
    )]
    #[expect(
        clippy::too_many_arguments,
        reason = "one keyword per FleetConfig field"
    )]
    fn new(
        py: Python<'_>,
        grid: &PyVoxelGrid,
        separation_h_m: f64,
        separation_v_m: f64,
        rest: &str,
        hold_s: f64,
        uav_radius_m: f64,
        cruise_altitudes_m: Option<Vec<f64>>,
        delay_step_s: f64,
        max_delay_s: f64,
        retime_factors: Vec<f64>,
        sipp_spacing_m: f64,
        sipp_level_m: f64,
        sipp_max_expansions: Int,
    ) -> PyResult<Self> {
        let rest = match rest {
            "pad" => Rest::Pad,
            "hover" => Rest::Hover,
            other => {
                return Err(invalid_input(
                    py,
                    format!("rest must be \"pad\" or \"hover\", got {other:?}"),
                ));
            }
        };
        let config = FleetConfig {
            separation: Separation {
                horizontal_m: separation_h_m,
                vertical_m: separation_v_m,
            },
            rest,
            hold_s,
            uav_radius_m,
            cruise_altitudes_m: cruise_altitudes_m.unwrap_or_default(),
            delay_step_s,
            max_delay_s,
            retime_factors,
            sipp_spacing_m,
            sipp_level_m,
            sipp_max_expansions: whole(py, "sipp_max_expansions", sipp_max_expansions)?,
        };
        let grid = grid.inner.clone();
        let inner = py
            .detach(|| Airspace::new(&grid, config))
            .map_err(|e| fleet_err(py, e))?;
        Ok(Self { inner })
    }

    /// Reads an airspace written by `save` over `grid`, every reservation bit for bit.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf, grid: &PyVoxelGrid) -> PyResult<Self> {
        let grid = grid.inner.clone();
        let inner = py
            .detach(|| Airspace::load(path, &grid))
            .map_err(|e| fleet_err(py, e))?;
        Ok(Self { inner })
    }

    /// Writes the airspace as versioned JSON lines.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(move || self.inner.save(path))
            .map_err(|e| fleet_err(py, e))
    }

    /// Accepts the intent's first conflict-free slot (as asked, delayed, re-timed, at another
    /// cruise altitude, then a route searched around the accepted flights) and returns its
    /// `Reservation`, or raises `RefusedError`.
    fn request(&mut self, py: Python<'_>, intent: &PyIntent) -> PyResult<PyReservation> {
        let intent = intent.inner.clone();
        let answer = py.detach(|| self.inner.request(&intent).map_err(Box::new));
        answer
            .map(|inner| PyReservation { inner })
            .map_err(|r| refusal_err(py, *r))
    }

    /// `request` for every intent in order, the routes planned in parallel: a list holding, per
    /// intent, its `Reservation` or the exception `request` would have raised (returned, not
    /// raised). Equal to one-by-one `request` calls.
    #[expect(
        clippy::needless_pass_by_value,
        reason = "pyo3 extracts the list by value"
    )]
    fn request_many(
        &mut self,
        py: Python<'_>,
        intents: Vec<PyRef<'_, PyIntent>>,
    ) -> PyResult<Vec<Py<PyAny>>> {
        let intents: Vec<Intent> = intents.iter().map(|i| i.inner.clone()).collect();
        let answers = py.detach(|| self.inner.request_many(&intents));
        answers
            .into_iter()
            .map(|a| match a {
                Ok(inner) => Ok(Py::new(py, PyReservation { inner })?.into_any()),
                Err(r) => Ok(refusal_err(py, r).into_value(py).into_any()),
            })
            .collect()
    }

    /// Removes the reservation with this id and returns it.
    fn cancel(&mut self, py: Python<'_>, id: Int) -> PyResult<PyReservation> {
        self.inner
            .cancel(whole(py, "id", id)?)
            .map(|inner| PyReservation { inner })
            .map_err(|e| fleet_err(py, e))
    }

    /// The accepted reservations, in acceptance order.
    fn reservations(&self) -> Vec<PyReservation> {
        self.inner
            .reservations()
            .map(|r| PyReservation { inner: r.clone() })
            .collect()
    }

    /// The accepted flights `flight` conflicts with: a dict from id to conflict intervals (as
    /// `conflicts` gives them). `flight` is a `Reservation`, or a `Trajectory` departing at
    /// `departure_s` and resting as this airspace's flights do.
    #[pyo3(signature = (flight, *, departure_s = 0.0))]
    fn conflicts_of<'py>(
        &self,
        py: Python<'py>,
        flight: &Bound<'py, PyAny>,
        departure_s: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let flight: Flight = if let Ok(r) = flight.cast::<PyReservation>() {
            r.get().inner.flight.clone()
        } else if let Ok(t) = flight.cast::<PyTrajectory>() {
            let c = self.inner.config();
            Flight::from_trajectory(
                &t.borrow().inner,
                departure_s,
                c.uav_radius_m,
                c.rest,
                c.hold_s,
            )
            .map_err(|e| fleet_err(py, e))?
        } else {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "conflicts_of takes a Reservation or a Trajectory",
            ));
        };
        let found = py.detach(|| self.inner.conflicts_of(&flight));
        let out = PyDict::new(py);
        for (id, c) in found {
            out.set_item(id, intervals(py, &c)?)?;
        }
        Ok(out)
    }

    /// Seeded random intents over this map (ids `0..count`): street-level origins and
    /// destinations at least `min_distance_m` apart and `clearance_m` from every obstacle,
    /// earliest departures uniform over `[0, window_s]`.
    #[pyo3(
        signature = (count, *, seed = Int::Fits(0), window_s = 1800.0, min_distance_m = 500.0, height_m = 2.0, clearance_m = 2.0),
        text_signature = "($self, count, *, seed=0, window_s=1800.0, min_distance_m=500.0, height_m=2.0, clearance_m=2.0)"
    )]
    #[expect(
        clippy::too_many_arguments,
        reason = "one keyword per RandomIntents field"
    )]
    fn random_intents(
        &self,
        py: Python<'_>,
        count: Int,
        seed: Int,
        window_s: f64,
        min_distance_m: f64,
        height_m: f64,
        clearance_m: f64,
    ) -> PyResult<Vec<PyIntent>> {
        let params = RandomIntents {
            count: whole(py, "count", count)?,
            seed: whole(py, "seed", seed)?,
            window_s,
            min_distance_m,
            height_m,
            clearance_m,
        };
        let intents = py
            .detach(|| fleet::random_intents(&self.inner, &params))
            .map_err(|e| fleet_err(py, e))?;
        Ok(intents
            .into_iter()
            .map(|inner| PyIntent { inner })
            .collect())
    }

    /// A pandas `DataFrame` of the reservations, one row each in acceptance order.
    fn to_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rs: Vec<&Reservation> = self.inner.reservations().collect();
        let column =
            |f: &dyn Fn(&Reservation) -> f64| -> Vec<f64> { rs.iter().map(|r| f(r)).collect() };
        let d = PyDict::new(py);
        let ids: Vec<u64> = rs.iter().map(|r| r.id).collect();
        d.set_item("id", PyArray1::from_vec(py, ids))?;
        let priorities: Vec<i32> = rs.iter().map(|r| r.priority).collect();
        d.set_item("priority", PyArray1::from_vec(py, priorities))?;
        let attempts: Vec<u64> = rs.iter().map(|r| r.attempts as u64).collect();
        let floats: [Column<'_>; 17] = [
            ("departure_s", &|r| r.departure_s()),
            ("arrival_s", &|r| r.arrival_s()),
            ("delay_s", &|r| r.delay_s),
            ("retime_factor", &|r| r.retime_factor),
            ("added_time_s", &|r| r.added_time_s),
            ("altitude_m", &|r| r.altitude_m),
            ("length_m", &|r| r.length_m),
            ("solo_length_m", &|r| r.solo_length_m),
            ("solo_duration_s", &|r| r.solo_duration_s),
            ("max_speed_mps", &|r| r.flight.max_speed_mps()),
            ("deviation_m", &|r| r.flight.deviation_m()),
            ("start_x", &|r| r.flight.start().x),
            ("start_y", &|r| r.flight.start().y),
            ("start_z", &|r| r.flight.start().z),
            ("goal_x", &|r| r.flight.goal().x),
            ("goal_y", &|r| r.flight.goal().y),
            ("goal_z", &|r| r.flight.goal().z),
        ];
        for (name, f) in floats {
            d.set_item(name, PyArray1::from_vec(py, column(f)))?;
        }
        d.set_item("attempts", PyArray1::from_vec(py, attempts))?;
        let routing: Vec<&str> = rs.iter().map(|r| r.routing.name()).collect();
        d.set_item("routing", routing)?;
        let pandas = py.import("pandas")?;
        pandas.call_method1("DataFrame", (d,))
    }

    /// Flies every reservation with the quadrotor model and the trajectory follower (step
    /// `dt_s`, optional steady wind and gusts) on the airspace's clock and measures the flown
    /// separations: a dict with `flights`, `reached`, `span_s`, `flight_seconds`, `closest`
    /// (the pair that came closest horizontally while vertically within the minimum, or None)
    /// and `losses` (pairs that lost separation), each pair a dict.
    #[pyo3(
        signature = (*, dt_s = 0.01, wind = Xyz::new([0.0, 0.0, 0.0]), gust_rms_mps = 0.0, seed = Int::Fits(0)),
        text_signature = "($self, *, dt_s=0.01, wind=(0.0, 0.0, 0.0), gust_rms_mps=0.0, seed=0)"
    )]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        dt_s: f64,
        wind: Xyz,
        gust_rms_mps: f64,
        seed: Int,
    ) -> PyResult<Bound<'py, PyDict>> {
        let seed = whole(py, "seed", seed)?;
        let config = SimConfig {
            dt_s,
            log_every: 1,
            wind: WindConfig {
                steady_mps: Vector3::new(wind.0.x, wind.0.y, wind.0.z),
                gust_rms_mps,
                seed,
                ..WindConfig::default()
            },
            ..SimConfig::default()
        };
        let flown = py
            .detach(|| fleet::simulate(&self.inner, &config))
            .map_err(|e| fleet_err(py, e))?;
        let pair = |n: &fleet::FlownApproach| -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            d.set_item("a", n.a)?;
            d.set_item("b", n.b)?;
            d.set_item("t_s", n.t_s)?;
            d.set_item("at_a", tuple3(n.at_a))?;
            d.set_item("at_b", tuple3(n.at_b))?;
            d.set_item("horizontal_m", n.horizontal_m)?;
            d.set_item("vertical_m", n.vertical_m)?;
            d.set_item("thinning_m", n.thinning_m)?;
            Ok(d)
        };
        let out = PyDict::new(py);
        out.set_item("flights", flown.flights)?;
        out.set_item("reached", flown.reached)?;
        out.set_item("span_s", flown.span_s)?;
        out.set_item("flight_seconds", flown.flight_seconds)?;
        out.set_item("closest", flown.closest.as_ref().map(pair).transpose()?)?;
        let losses = PyList::empty(py);
        for n in &flown.losses {
            losses.append(pair(n)?)?;
        }
        out.set_item("losses", losses)?;
        Ok(out)
    }

    /// The cruise altitudes routes use, m.
    #[getter]
    fn cruise_altitudes_m(&self) -> Vec<f64> {
        self.inner.cruise_altitudes_m().to_vec()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        let s = self.inner.config().separation;
        format!(
            "Airspace(reservations={}, separation_h_m={}, separation_v_m={})",
            self.inner.len(),
            s.horizontal_m,
            s.vertical_m
        )
    }
}
