//! `simulate`: the quadrotor flying a waypoint array, a `NurbsCurve` or a `Trajectory`, with
//! the GIL released.

use std::sync::{Mutex, PoisonError};

use dastar::fly::{trajectory_reference, trajectory_reference_along};
use dastar::nalgebra::Point3;
use dastar::nurbs::{NurbsCurve, SpeedLimits};
use dastar::pipeline::speed_profile;
use dastar::quadsim::{Reference, SimConfig, SimError, TimedReference};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::points_from;
use crate::detach;
use crate::errors::PyDastarError;
use crate::nurbs::{PyNurbsCurve, PyTrajectory};
use crate::sim::{
    FlightSettings, Follower, METRIC_SPACING_M, PyFlight, Waypoints, check_follower,
    fly_and_measure, sim_config,
};

/// Points every ~`spacing_m` of arc length along `curve` (at least 2).
fn curve_points(curve: &NurbsCurve, spacing_m: f64) -> Result<Vec<Point3<f64>>, PyDastarError> {
    let length = curve.arc_length();
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a non-negative finite length over a positive spacing: the cast saturates harmlessly"
    )]
    let n = ((length / spacing_m).ceil() as usize).max(1) + 1;
    Ok(curve.sample_by_arc_length(n)?)
}

/// What flying a curve needs that depends on the curve alone, kept for the last curve flown.
/// Flying one curve again (calm then in wind, at another log rate, in a study or a benchmark)
/// then neither re-solves its time-optimal profile nor resamples it. The memo is keyed by the
/// curve's value (degree, control points, weights, knots), so any other curve is computed
/// afresh, and a flight is the same with or without it.
struct CurveMemo {
    /// The curve the entries below belong to.
    curve: NurbsCurve,
    /// Points every [`METRIC_SPACING_M`] along it: what tracking errors are measured against.
    samples: Option<Vec<Point3<f64>>>,
    /// The time-optimal profile under the default limits, resampled along the curve: the
    /// trajectory follower's reference.
    timed: Option<TimedReference>,
    /// The triplet follower's waypoints, with the bits of the spacing they were taken at.
    waypoints: Option<(u64, Vec<Point3<f64>>)>,
}

/// The memo of the last curve flown (`None` before the first).
static LAST_CURVE: Mutex<Option<CurveMemo>> = Mutex::new(None);

/// The entry `slot` of `curve`'s memo if it is there and `fits`, else `make()`'s value, which
/// is then remembered (replacing the memo of another curve). The lock is not held while
/// `make` runs, so flights of other curves on other threads do not wait for it.
fn remembered<T: Clone>(
    curve: &NurbsCurve,
    slot: fn(&mut CurveMemo) -> &mut Option<T>,
    fits: impl Fn(&T) -> bool,
    make: impl FnOnce() -> Result<T, PyDastarError>,
) -> Result<T, PyDastarError> {
    {
        let mut memo = LAST_CURVE.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(entry) = memo.as_mut().filter(|m| m.curve == *curve)
            && let Some(value) = slot(entry).as_ref().filter(|v| fits(v))
        {
            return Ok(value.clone());
        }
    }
    let value = make()?;
    let mut memo = LAST_CURVE.lock().unwrap_or_else(PoisonError::into_inner);
    if memo.as_ref().is_none_or(|m| m.curve != *curve) {
        *memo = Some(CurveMemo {
            curve: curve.clone(),
            samples: None,
            timed: None,
            waypoints: None,
        });
    }
    if let Some(entry) = memo.as_mut() {
        *slot(entry) = Some(value.clone());
    }
    Ok(value)
}

/// What a reference argument becomes: the simulator's reference and the points tracking errors
/// are measured against.
enum RefSource {
    /// Waypoints from an array.
    Points(Vec<Point3<f64>>),
    /// A curve.
    Curve(NurbsCurve),
    /// A timed trajectory (positions also serve as waypoints).
    Trajectory(dastar::nurbs::Trajectory),
}

impl RefSource {
    /// Where the triplet follower's waypoints come from when it flies this reference.
    fn waypoints(&self) -> Waypoints {
        match self {
            Self::Points(_) => Waypoints::Given("flies a waypoint array as given"),
            Self::Curve(_) => Waypoints::AlongCurve,
            Self::Trajectory(_) => Waypoints::Given("flies a Trajectory's samples as given"),
        }
    }
}

/// Flies `source` with the chosen follower and `settings` (call with the GIL released).
fn simulate_source(
    source: &RefSource,
    follower: Follower,
    settings: &FlightSettings,
) -> Result<PyFlight, PyDastarError> {
    let trajectory = follower == Follower::Trajectory;
    let (config, spacing) = (&settings.sim, settings.waypoint_spacing_m);
    let (reference, samples) = match source {
        RefSource::Points(points) if trajectory => {
            return Err(SimError::InvalidInput {
                name: "reference",
                reason: format!(
                    "the trajectory follower needs a NurbsCurve or a Trajectory, got {} \
                     waypoints",
                    points.len()
                ),
            }
            .into());
        }
        RefSource::Points(points) => (Reference::Waypoints(points.clone()), points.clone()),
        RefSource::Curve(curve) => {
            let samples = remembered(
                curve,
                |m| &mut m.samples,
                |_| true,
                || curve_points(curve, METRIC_SPACING_M),
            )?;
            let reference = if trajectory {
                let timed = remembered(
                    curve,
                    |m| &mut m.timed,
                    |_| true,
                    || {
                        // A straight-legs curve comes to rest at its corners, as the path generator flies it.
                        let profile = speed_profile(curve, &SpeedLimits::default())?;
                        Ok(trajectory_reference_along(curve, &profile)?)
                    },
                )?;
                Reference::Timed(timed)
            } else {
                let bits = spacing.to_bits();
                let (_, waypoints) = remembered(
                    curve,
                    |m| &mut m.waypoints,
                    |(b, _)| *b == bits,
                    || Ok((bits, curve_points(curve, spacing)?)),
                )?;
                Reference::Waypoints(waypoints)
            };
            (reference, samples)
        }
        RefSource::Trajectory(t) => {
            let reference = if trajectory {
                Reference::Timed(trajectory_reference(t)?)
            } else {
                Reference::Waypoints(t.position.clone())
            };
            (reference, t.position.clone())
        }
    };
    if samples.is_empty() {
        return Err(SimError::EmptyInput { name: "reference" }.into());
    }
    fly_and_measure(&reference, &samples, None, config)
}

/// Simulates the quadrotor flying `reference` (an `(N, 3)` ENU waypoint array, a `NurbsCurve` or
/// a `Trajectory`) from its first point, with the GIL released. `gains` are the keyword
/// simulation settings `simulate` and `fly` share (vehicle, follower, PID, allocation, goal and
/// log; see [`crate::sim`]).
#[pyfunction(name = "simulate")]
#[pyo3(
    signature = (
        reference,
        *,
        follower = None,
        dt = SimConfig::default().dt_s,
        max_time_s = SimConfig::default().max_time_s,
        **gains,
    ),
    text_signature = "(reference, *, follower=None, dt=0.001, max_time_s=600.0, **gains)"
)]
pub fn py_simulate(
    py: Python<'_>,
    reference: &Bound<'_, PyAny>,
    follower: Option<&str>,
    dt: f64,
    max_time_s: f64,
    gains: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyFlight> {
    let base = SimConfig {
        dt_s: dt,
        max_time_s,
        ..SimConfig::default()
    };
    let source = if let Ok(curve) = reference.cast::<PyNurbsCurve>() {
        RefSource::Curve(curve.get().inner.clone())
    } else if let Ok(t) = reference.cast::<PyTrajectory>() {
        RefSource::Trajectory(t.get().inner.clone())
    } else {
        RefSource::Points(points_from(reference, "reference")?)
    };
    // The trajectory follower on the time-optimal profile, unless the reference is bare
    // waypoints (which have no timing).
    let default = match source {
        RefSource::Points(_) => Follower::Triplet,
        RefSource::Curve(_) | RefSource::Trajectory(_) => Follower::Trajectory,
    };
    let follower = check_follower(py, follower, default)?;
    let settings = sim_config(py, &base, follower, source.waypoints(), gains)?;
    detach(py, || simulate_source(&source, follower, &settings))
}
