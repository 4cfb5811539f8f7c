//! Flight metrics: the paper's Table 4 (distance, reach time, maximum and average velocity) and
//! ours (tracking error against the reference curve, clearance to obstacles).
use nalgebra::Point3;

use crate::nearest::Tracker;
use crate::reference::validate_points;
use crate::{Flight, Result, SimError};

/// Summary of a [`Flight`], computed from its logged states.
///
/// Definitions (integrals by the trapezoid rule over the logged samples, `T` = the flight's
/// duration, last minus first logged time):
/// - `distance_m`: length of the polyline through the logged positions.
/// - `mean_speed_mps`: the *time* average `(1/T)·∫|v| dt`. Since `∫|v| dt` is the distance
///   flown, this equals `distance_m / T` up to sampling error: it is the number a stopwatch and a
///   tape measure give. The paper's Table 4 "average velocity" cannot be this (its DA* row
///   gives 0.89 m/s, but 91.76 m / 249.77 s = 0.37 m/s); the paper does not define it.
/// - `distance_mean_speed_mps`: the average over *distance* flown, `∫|v|² dt / ∫|v| dt`: the speed
///   at a point picked uniformly along the flown path. Slow stretches count for less, so it is
///   never below `mean_speed_mps`.
/// - `max_tracking_error_m`, `rms_tracking_error_m`: distance from each logged position to the
///   nearest point of the reference polyline (point-to-segment, exact); its maximum, and the
///   root of its time average.
/// - `min_clearance_m`: smallest value of the clearance callback over the logged positions
///   (`None` without a callback).
/// - `clearance_lower_bound_m`: a lower bound of the clearance everywhere along the polyline
///   through the logged positions: the clearance is 1-Lipschitz, so on a segment of length `L`
///   between clearances `c0` and `c1` it is at least `(c0 + c1 − L) / 2`.
/// - `safety_violations`, `time_inside_radius_s` (with a UAV radius,
///   [`compute_with_radius`](Self::compute_with_radius)): the number of separate stretches of
///   consecutive logged states whose clearance is below the radius, and the time spent below it
///   (the clearance interpolated linearly between logged states).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlightMetrics {
    /// Distance flown, m.
    pub distance_m: f64,
    /// Time the goal was reached, s (`None` if the flight timed out).
    pub reach_time_s: Option<f64>,
    /// Duration of the log, s.
    pub duration_s: f64,
    /// Largest logged speed, m/s.
    pub max_speed_mps: f64,
    /// Time-averaged speed `(1/T)·∫|v| dt`, m/s.
    pub mean_speed_mps: f64,
    /// Distance-averaged speed `∫|v|² dt / ∫|v| dt`, m/s (0 for a flight that never moves).
    pub distance_mean_speed_mps: f64,
    /// Largest distance from the flown path to the reference polyline, m.
    pub max_tracking_error_m: f64,
    /// Root-mean-square (time-weighted) of that distance, m.
    pub rms_tracking_error_m: f64,
    /// Smallest clearance reported by the callback along the flown path, m.
    pub min_clearance_m: Option<f64>,
    /// Lower bound of the clearance along the flown polyline, between logged states too, m
    /// (`None` without a callback).
    pub clearance_lower_bound_m: Option<f64>,
    /// Largest distance between consecutive logged positions, m (0 for a single state).
    pub log_spacing_m: f64,
    /// The UAV radius the clearances were judged against, m (`None`: not judged).
    pub uav_radius_m: Option<f64>,
    /// Separate stretches of the flight inside the UAV radius of an obstacle (0 when not judged).
    pub safety_violations: usize,
    /// Time spent inside the UAV radius of an obstacle, s (0 when not judged).
    pub time_inside_radius_s: f64,
}

impl FlightMetrics {
    /// Computes the metrics of `flight` against `reference_curve_samples` (a dense polyline of
    /// the reference curve, ENU; a single point is allowed), with an optional `clearance`
    /// callback giving the distance from a point to the nearest obstacle (the facade wires the
    /// grid's distance field or parry).
    ///
    /// The tracking error is exact but not O(N·M) for N logged states and M reference segments:
    /// a window around the previous state's nearest segment gives a bound, and a binary tree of
    /// bounding spheres over runs of consecutive segments prunes the rest (about O(log M) per
    /// state when the flight stays near the curve).
    ///
    /// # Errors
    /// - [`SimError::EmptyInput`] for an empty flight or no reference samples;
    /// - [`SimError::LengthMismatch`] when `flight.t_s` and `flight.states` differ in length;
    /// - [`SimError::NonFinite`] for a non-finite reference sample, logged state or time;
    /// - [`SimError::InvalidInput`] (`flight.t_s`) when the times decrease.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_quadsim::{Flight, FlightMetrics, Outcome};
    /// use nalgebra::Point3;
    ///
    /// // Hand-made: 1 m/s along x for 2 s, 0.1 m above a reference on the x axis.
    /// let row = |t: f64| [t, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.981];
    /// let flight = Flight {
    ///     t_s: vec![0.0, 1.0, 2.0],
    ///     states: vec![row(0.0), row(1.0), row(2.0)],
    ///     outcome: Outcome::Reached,
    ///     reach_time_s: Some(2.0),
    ///     dt_s: 1.0,
    ///     steps: 2,
    /// };
    /// let reference = [Point3::origin(), Point3::new(2.0, 0.0, 0.0)];
    /// let m = FlightMetrics::compute(&flight, &reference, Some(&|p: Point3<f64>| p.z))?;
    /// assert_relative_eq!(m.distance_m, 2.0);
    /// assert_relative_eq!(m.mean_speed_mps, 1.0);
    /// assert_relative_eq!(m.max_tracking_error_m, 0.1);
    /// assert_relative_eq!(m.min_clearance_m.unwrap(), 0.1);
    /// # Ok::<(), dastar_quadsim::SimError>(())
    /// ```
    pub fn compute(
        flight: &Flight,
        reference_curve_samples: &[Point3<f64>],
        clearance: Option<&dyn Fn(Point3<f64>) -> f64>,
    ) -> Result<Self> {
        Self::measure(flight, reference_curve_samples, clearance, None)
    }

    /// As [`compute`](Self::compute), and judges every logged state's clearance against
    /// `uav_radius_m`: [`safety_violations`](Self::safety_violations) and
    /// [`time_inside_radius_s`](Self::time_inside_radius_s).
    ///
    /// # Errors
    /// As [`compute`](Self::compute); [`SimError::InvalidInput`] (`uav_radius_m`) for a radius
    /// that is negative or not finite.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_quadsim::{Flight, FlightMetrics, Outcome};
    /// use nalgebra::Point3;
    ///
    /// // 1 m/s along x past a wall at y = 1: 0.6 m away, dipping to 0.4 m for 1 s.
    /// let ys = [0.6, 0.6, 0.4, 0.4, 0.4, 0.6, 0.4];
    /// let row = |t: f64, y: f64| [t, y, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.981];
    /// let flight = Flight {
    ///     t_s: (0..7).map(f64::from).collect(),
    ///     states: ys.iter().enumerate().map(|(i, &y)| row(i as f64, y)).collect(),
    ///     outcome: Outcome::Reached,
    ///     reach_time_s: Some(6.0),
    ///     dt_s: 1.0,
    ///     steps: 6,
    /// };
    /// let wall = |p: Point3<f64>| 1.0 - p.y;
    /// let reference = [Point3::new(0.0, 0.4, 2.0), Point3::new(6.0, 0.4, 2.0)];
    /// let m = FlightMetrics::compute_with_radius(&flight, &reference, Some(&wall), 0.5)?;
    /// assert_eq!(m.safety_violations, 2); // t = 0–1, then around t = 5
    /// assert_relative_eq!(m.time_inside_radius_s, 1.5 + 1.0, epsilon = 1e-12);
    /// assert_relative_eq!(m.min_clearance_m.unwrap(), 0.4, epsilon = 1e-12);
    /// # Ok::<(), dastar_quadsim::SimError>(())
    /// ```
    pub fn compute_with_radius(
        flight: &Flight,
        reference_curve_samples: &[Point3<f64>],
        clearance: Option<&dyn Fn(Point3<f64>) -> f64>,
        uav_radius_m: f64,
    ) -> Result<Self> {
        if !(uav_radius_m.is_finite() && uav_radius_m >= 0.0) {
            return Err(SimError::InvalidInput {
                name: "uav_radius_m",
                reason: format!("must be finite and non-negative, got {uav_radius_m}"),
            });
        }
        Self::measure(
            flight,
            reference_curve_samples,
            clearance,
            Some(uav_radius_m),
        )
    }

    fn measure(
        flight: &Flight,
        reference_curve_samples: &[Point3<f64>],
        clearance: Option<&dyn Fn(Point3<f64>) -> f64>,
        uav_radius_m: Option<f64>,
    ) -> Result<Self> {
        validate_points("reference_curve_samples", reference_curve_samples)?;
        validate_flight(flight)?;
        let n = flight.states.len();
        let mut tracker = Tracker::new(reference_curve_samples);
        let mut errors_sq_integral = 0.0;
        let mut speed_integral = 0.0;
        let mut speed_sq_integral = 0.0;
        let mut distance_m = 0.0;
        let mut max_speed_mps = 0.0_f64;
        let mut max_tracking_error_m = 0.0_f64;
        let mut min_clearance_m: Option<f64> = None;
        let mut log_spacing_m = 0.0_f64;
        let mut lower_bound: Option<f64> = None;
        let mut last_clearance: Option<f64> = None;
        let mut safety = Safety::default();
        let mut previous: Option<(f64, Point3<f64>, f64, f64)> = None;
        for i in 0..n {
            let t = flight.t_s[i];
            let p = flight.position(i);
            let speed = flight.velocity(i).norm();
            let error = tracker.distance(p);
            max_speed_mps = max_speed_mps.max(speed);
            max_tracking_error_m = max_tracking_error_m.max(error);
            if let Some(f) = clearance {
                let c = f(p);
                min_clearance_m = Some(min_clearance_m.map_or(c, |m| m.min(c)));
                let between = match (last_clearance, previous) {
                    (Some(c0), Some((_, p0, _, _))) => 0.5 * (c0 + c - (p - p0).norm()),
                    _ => c,
                };
                lower_bound = Some(lower_bound.map_or(between, |m| m.min(between).min(c)));
                last_clearance = Some(c);
                if let Some(radius) = uav_radius_m {
                    safety.add(t, c - radius);
                }
            }
            if let Some((t0, p0, speed0, error0)) = previous {
                let dt = t - t0;
                let step = (p - p0).norm();
                distance_m += step;
                log_spacing_m = log_spacing_m.max(step);
                speed_integral += 0.5 * (speed0 + speed) * dt;
                speed_sq_integral += 0.5 * (speed0 * speed0 + speed * speed) * dt;
                errors_sq_integral += 0.5 * (error0 * error0 + error * error) * dt;
            }
            previous = Some((t, p, speed, error));
        }
        let duration_s = flight.t_s[n - 1] - flight.t_s[0];
        let (mean_speed_mps, rms_tracking_error_m) = if duration_s > 0.0 {
            (
                speed_integral / duration_s,
                (errors_sq_integral / duration_s).sqrt(),
            )
        } else {
            // A single instant: its own values.
            let error = tracker.distance(flight.position(0));
            (flight.velocity(0).norm(), error)
        };
        let distance_mean_speed_mps = if speed_integral > 0.0 {
            speed_sq_integral / speed_integral
        } else {
            mean_speed_mps
        };
        Ok(Self {
            distance_m,
            reach_time_s: flight.reach_time_s,
            duration_s,
            max_speed_mps,
            mean_speed_mps,
            distance_mean_speed_mps,
            max_tracking_error_m,
            rms_tracking_error_m,
            min_clearance_m,
            clearance_lower_bound_m: lower_bound,
            log_spacing_m,
            uav_radius_m,
            safety_violations: safety.violations,
            time_inside_radius_s: safety.inside_s,
        })
    }
}

/// Checks a flight's log: non-empty, as many times as states, finite, times not decreasing.
fn validate_flight(flight: &Flight) -> Result<()> {
    let n = flight.states.len();
    if n == 0 {
        return Err(SimError::EmptyInput {
            name: "flight.states",
        });
    }
    if flight.t_s.len() != n {
        return Err(SimError::LengthMismatch {
            name: "flight.t_s",
            expected: n,
            found: flight.t_s.len(),
        });
    }
    if let Some(index) = flight.t_s.iter().position(|t| !t.is_finite()) {
        return Err(SimError::NonFinite {
            name: "flight.t_s",
            index,
        });
    }
    if let Some(index) = flight
        .states
        .iter()
        .position(|s| !s[..6].iter().all(|x| x.is_finite()))
    {
        return Err(SimError::NonFinite {
            name: "flight.states",
            index,
        });
    }
    if let Some(i) = flight.t_s.windows(2).position(|w| w[1] < w[0]) {
        return Err(SimError::InvalidInput {
            name: "flight.t_s",
            reason: format!(
                "times must not decrease: t_s[{}] = {} after {}",
                i + 1,
                flight.t_s[i + 1],
                flight.t_s[i]
            ),
        });
    }
    Ok(())
}

/// Running count of the stretches inside the UAV radius and the time spent there.
#[derive(Debug, Default)]
struct Safety {
    /// The previous logged time and margin (clearance minus radius).
    previous: Option<(f64, f64)>,
    violations: usize,
    inside_s: f64,
}

impl Safety {
    fn add(&mut self, t: f64, margin: f64) {
        let inside = margin < 0.0;
        match self.previous {
            None => self.violations += usize::from(inside),
            Some((t0, m0)) => {
                self.violations += usize::from(inside && m0 >= 0.0);
                let dt = t - t0;
                // Time below zero of the margin interpolated linearly over [t0, t].
                self.inside_s += match (m0 < 0.0, inside) {
                    (true, true) => dt,
                    (false, false) => 0.0,
                    (true, false) => dt * m0 / (m0 - margin),
                    (false, true) => dt * margin / (margin - m0),
                };
            }
        }
        self.previous = Some((t, margin));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Outcome;
    use approx::assert_relative_eq;

    fn flight(samples: &[(f64, [f64; 3], [f64; 3])]) -> Flight {
        Flight {
            t_s: samples.iter().map(|s| s.0).collect(),
            states: samples
                .iter()
                .map(|&(_, p, v)| {
                    [
                        p[0], p[1], p[2], v[0], v[1], v[2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.981,
                    ]
                })
                .collect(),
            outcome: Outcome::TimedOut,
            reach_time_s: None,
            dt_s: 1.0,
            steps: samples.len().saturating_sub(1),
        }
    }

    #[test]
    fn speeds_time_average_versus_distance_average() {
        // 2 s at rest, then 2 s at 2 m/s (velocity steps at t = 2 between samples 2 and 3 is
        // avoided: every interval has constant speed).
        let f = flight(&[
            (0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
            (2.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
            (2.0, [0.0, 0.0, 0.0], [2.0, 0.0, 0.0]),
            (4.0, [4.0, 0.0, 0.0], [2.0, 0.0, 0.0]),
        ]);
        let m = FlightMetrics::compute(&f, &[Point3::origin(), Point3::new(4.0, 0.0, 0.0)], None)
            .unwrap();
        assert_relative_eq!(m.distance_m, 4.0);
        assert_relative_eq!(m.duration_s, 4.0);
        // Time average = distance / duration = 1 m/s; per metre flown the speed was always 2.
        assert_relative_eq!(m.mean_speed_mps, 1.0);
        assert_relative_eq!(m.distance_mean_speed_mps, 2.0);
        assert_relative_eq!(m.max_speed_mps, 2.0);
        assert_relative_eq!(m.max_tracking_error_m, 0.0);
        assert_eq!(m.min_clearance_m, None);
        assert_eq!(m.reach_time_s, None);
    }

    #[test]
    fn tracking_error_max_and_rms() {
        // Offsets 0, 0.3, 0.4 m from the x axis at t = 0, 1, 2.
        let f = flight(&[
            (0.0, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            (1.0, [1.0, 0.3, 0.0], [1.0, 0.0, 0.0]),
            (2.0, [2.0, 0.0, -0.4], [1.0, 0.0, 0.0]),
        ]);
        let reference = [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(5.0, 0.0, 0.0),
        ];
        let m = FlightMetrics::compute(&f, &reference, Some(&|p: Point3<f64>| 10.0 - p.x)).unwrap();
        assert_relative_eq!(m.max_tracking_error_m, 0.4);
        // Trapezoid of e²: (0 + 0.09)/2 + (0.09 + 0.16)/2 = 0.17 over 2 s.
        assert_relative_eq!(
            m.rms_tracking_error_m,
            (0.17f64 / 2.0).sqrt(),
            epsilon = 1e-12
        );
        assert_relative_eq!(m.min_clearance_m.unwrap(), 8.0);
        assert_relative_eq!(
            m.distance_m,
            1.09f64.sqrt() + 1.25f64.sqrt(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn single_point_reference_and_single_sample_flight() {
        let f = flight(&[(0.0, [3.0, 4.0, 0.0], [0.5, 0.0, 0.0])]);
        let m = FlightMetrics::compute(&f, &[Point3::origin()], None).unwrap();
        assert_relative_eq!(m.max_tracking_error_m, 5.0);
        assert_relative_eq!(m.rms_tracking_error_m, 5.0);
        assert_relative_eq!(m.mean_speed_mps, 0.5);
        assert_relative_eq!(m.distance_m, 0.0);
    }

    #[test]
    fn rejects_empty_reference() {
        let f = flight(&[(0.0, [0.0; 3], [0.0; 3])]);
        assert!(matches!(
            FlightMetrics::compute(&f, &[], None),
            Err(SimError::EmptyInput {
                name: "reference_curve_samples"
            })
        ));
    }

    #[test]
    fn rejects_empty_flight() {
        let f = flight(&[]);
        assert!(matches!(
            FlightMetrics::compute(&f, &[Point3::origin()], None),
            Err(SimError::EmptyInput {
                name: "flight.states"
            })
        ));
    }

    #[test]
    fn rejects_mismatched_flight() {
        let mut f = flight(&[(0.0, [0.0; 3], [0.0; 3]), (1.0, [0.0; 3], [0.0; 3])]);
        f.t_s.pop();
        assert!(matches!(
            FlightMetrics::compute(&f, &[Point3::origin()], None),
            Err(SimError::LengthMismatch {
                name: "flight.t_s",
                expected: 2,
                found: 1
            })
        ));
    }

    #[test]
    fn rejects_non_finite_flight_and_reference() {
        let f = flight(&[
            (0.0, [0.0; 3], [0.0; 3]),
            (1.0, [f64::NAN, 0.0, 0.0], [0.0; 3]),
        ]);
        assert!(matches!(
            FlightMetrics::compute(&f, &[Point3::origin()], None),
            Err(SimError::NonFinite {
                name: "flight.states",
                index: 1
            })
        ));
        let f = flight(&[(0.0, [0.0; 3], [0.0; 3])]);
        assert!(matches!(
            FlightMetrics::compute(&f, &[Point3::new(0.0, f64::INFINITY, 0.0)], None),
            Err(SimError::NonFinite {
                name: "reference_curve_samples",
                index: 0
            })
        ));
    }

    #[test]
    fn rejects_decreasing_times() {
        let f = flight(&[(1.0, [0.0; 3], [0.0; 3]), (0.5, [0.0; 3], [0.0; 3])]);
        assert!(matches!(
            FlightMetrics::compute(&f, &[Point3::origin()], None),
            Err(SimError::InvalidInput {
                name: "flight.t_s",
                ..
            })
        ));
    }
}
