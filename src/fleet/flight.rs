//! [`Flight`]: a certified reference with a departure time, and [`Separation`], the minimum two
//! flights keep.

use dastar_nurbs::Trajectory;
use nalgebra::Point3;

use super::error::{FleetError, Result, finite, finite_point};

/// Largest distance the stored track may stray from the trajectory's own samples interpolated
/// in time, m: samples that a straight line in time reproduces within it are dropped (a coast
/// phase of thousands of samples becomes two).
pub const TRACK_TOLERANCE_M: f64 = 0.02;

/// How many samples one dropped stretch may span: bounds the cost of the greedy thinning.
const MAX_THINNED_RUN: usize = 256;

/// The separation minimum between two vehicle centres: a vertical cylinder. Two flights are in
/// conflict while they are closer than `horizontal_m` horizontally **and** closer than
/// `vertical_m` vertically.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Separation {
    /// Horizontal minimum, m.
    pub horizontal_m: f64,
    /// Vertical minimum, m.
    pub vertical_m: f64,
}

impl Default for Separation {
    /// 10 m horizontally and 5 m vertically: small-drone strategic deconfliction figures of the
    /// order U-space service providers discuss; ours, not a regulation.
    fn default() -> Self {
        Self {
            horizontal_m: 10.0,
            vertical_m: 5.0,
        }
    }
}

impl Separation {
    /// Checks both minima.
    ///
    /// # Errors
    /// [`FleetError::Invalid`] unless both are finite and positive.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("separation.horizontal_m", self.horizontal_m),
            ("separation.vertical_m", self.vertical_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FleetError::Invalid {
                    field,
                    reason: format!("must be finite and positive, got {v}"),
                });
            }
        }
        Ok(())
    }
}

/// Where a vehicle waits before departure and after arrival.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rest {
    /// On a landing pad at its start and at its goal. Conflicts during these holds are reported
    /// as [`ConflictKind::Pad`](super::ConflictKind::Pad): the pad is taken.
    Pad,
    /// Hovering at its start and at its goal. Conflicts during these holds are reported as
    /// [`ConflictKind::Air`](super::ConflictKind::Air).
    Hover,
}

impl Rest {
    /// `"pad"` or `"hover"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pad => "pad",
            Self::Hover => "hover",
        }
    }
}

/// One timed flight: where a vehicle is at every absolute time.
///
/// The vehicle is at rest at its start for `hold_s` before departure, flies its reference, and
/// is at rest at its goal for `hold_s` after arrival ([`Rest`] says whether on a pad or in a
/// hover); outside that window it is not in the airspace. [`position`](Self::position) still
/// answers there, with the start before and the goal after.
///
/// The reference is stored as a track: positions at times, interpolated linearly in time.
/// [`deviation_m`](Self::deviation_m) bounds how far the true reference (the certified curve at
/// the arc length of the speed profile, `q(s(t))`) strays from the track at any instant, so a
/// separation proved for the tracks with both deviations added holds for the references.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    departure_s: f64,
    arrival_s: f64,
    radius_m: f64,
    rest: Rest,
    hold_s: f64,
    /// Absolute times of the track, holds included, non-decreasing.
    t_s: Vec<f64>,
    /// Positions of the track.
    position: Vec<Point3<f64>>,
    deviation_m: f64,
    max_speed_mps: f64,
}

impl Flight {
    /// A flight that departs at `departure_s` (absolute, s) and flies `trajectory` (times from
    /// 0, as [`dastar_nurbs::time_optimal`] and the path generator's speed profiles give them),
    /// at rest for `hold_s` at each end.
    ///
    /// The deviation bound of one trajectory interval (samples `i`, `i + 1`: arc length `Δs`,
    /// chord `L`, duration `Δt`, speeds `ṡᵢ = ‖vᵢ‖`) is the sum of
    /// - the geometric term `√((Δs − L)² + (Δs² − L²)/4)`: a point at arc fraction `w` of a curve
    ///   of length `Δs` between its ends lies within `wΔs` of one and `(1 − w)Δs` of the other, so
    ///   at most `½√(Δs² − L²)` from the chord's line and `Δs − L` along it from the chord point
    ///   at fraction `w` (zero on a straight leg);
    /// - the timing term `|s̈|·Δt²/8`: the profiles have a constant `s̈ = (ṡᵢ₊₁² − ṡᵢ²)/(2Δs)`
    ///   on each interval, and a parabola strays at most that far from its chord in time;
    ///
    /// plus the thinning tolerance actually used (at most [`TRACK_TOLERANCE_M`]). The
    /// trajectory's arc lengths are taken as exact (the curves' quadrature is good to 1e-9
    /// relative; a slack on them would add `√(2·slack)·Δs/2` on every straight leg).
    ///
    /// # Errors
    /// [`FleetError::BadTrajectory`] for fewer than two samples, times that are not increasing
    /// from 0 or non-finite samples; [`FleetError::NonFinite`] / [`FleetError::Invalid`] for a
    /// non-finite departure or a negative or non-finite radius or hold.
    pub fn from_trajectory(
        trajectory: &Trajectory,
        departure_s: f64,
        radius_m: f64,
        rest: Rest,
        hold_s: f64,
    ) -> Result<Self> {
        finite("departure_s", departure_s)?;
        non_negative("radius_m", radius_m)?;
        non_negative("hold_s", hold_s)?;
        let n = trajectory.len();
        let bad = |reason: String| Err(FleetError::BadTrajectory { reason });
        if n < 2 {
            return bad(format!("needs at least two samples, got {n}"));
        }
        let (t, s, p, v) = (
            &trajectory.t_s[..n],
            &trajectory.s_m[..n],
            &trajectory.position[..n],
            &trajectory.velocity[..n],
        );
        if t[0].abs() > 1e-9 {
            return bad(format!("times must start at 0, got {}", t[0]));
        }
        for i in 0..n {
            let ok = t[i].is_finite()
                && s[i].is_finite()
                && p[i].iter().all(|x| x.is_finite())
                && v[i].iter().all(|x| x.is_finite());
            if !ok {
                return bad(format!("sample {i} is not finite"));
            }
            if i > 0 && t[i] <= t[i - 1] {
                return bad(format!(
                    "times must increase: sample {i} at {} s after {} s",
                    t[i],
                    t[i - 1]
                ));
            }
        }
        let mut deviation = 0.0_f64;
        for i in 0..n - 1 {
            let chord = (p[i + 1] - p[i]).norm();
            let arc = (s[i + 1] - s[i]).max(chord);
            let geometric =
                ((arc - chord).powi(2) + 0.25 * (arc * arc - chord * chord).max(0.0)).sqrt();
            let dt = t[i + 1] - t[i];
            let (v0, v1) = (v[i].norm(), v[i + 1].norm());
            let timing = if arc > 0.0 {
                ((v1 * v1 - v0 * v0) / (2.0 * arc)).abs() * dt * dt / 8.0
            } else {
                0.0
            };
            deviation = deviation.max(geometric + timing);
        }
        let (keep, thinning) = thin(t, p, TRACK_TOLERANCE_M);
        let mut times = Vec::with_capacity(keep.len() + 2);
        let mut points = Vec::with_capacity(keep.len() + 2);
        if hold_s > 0.0 {
            times.push(departure_s - hold_s);
            points.push(p[0]);
        }
        for &i in &keep {
            times.push(departure_s + t[i]);
            points.push(p[i]);
        }
        let arrival_s = departure_s + t[n - 1];
        if hold_s > 0.0 {
            times.push(arrival_s + hold_s);
            points.push(p[n - 1]);
        }
        Ok(Self {
            departure_s,
            arrival_s,
            radius_m,
            rest,
            hold_s,
            t_s: times,
            position: points,
            deviation_m: deviation + thinning,
            max_speed_mps: trajectory.max_speed_mps(),
        })
    }

    /// The same flight departing at `departure_s` instead, flown `factor` times slower (every
    /// time from departure multiplied by `factor ≥ 1`: speeds divide by `factor` and
    /// accelerations by `factor²`, so every limit the reference kept still holds). The deviation
    /// bound is unchanged: both its terms are geometric once time is scaled.
    ///
    /// # Errors
    /// [`FleetError::NonFinite`] for a non-finite departure, [`FleetError::Invalid`] for a
    /// factor below 1 or not finite.
    pub fn retimed(&self, departure_s: f64, factor: f64) -> Result<Self> {
        finite("departure_s", departure_s)?;
        if !(factor.is_finite() && factor >= 1.0) {
            return Err(FleetError::Invalid {
                field: "factor",
                reason: format!("must be finite and at least 1, got {factor}"),
            });
        }
        let hold = self.hold_s;
        let first = usize::from(hold > 0.0);
        let last = self.t_s.len() - first;
        let mut t_s = self.t_s.clone();
        for (i, t) in t_s.iter_mut().enumerate() {
            *t = if i < first {
                departure_s - hold
            } else if i >= last {
                departure_s + (self.arrival_s - self.departure_s) * factor + hold
            } else {
                departure_s + (*t - self.departure_s) * factor
            };
        }
        Ok(Self {
            departure_s,
            arrival_s: departure_s + (self.arrival_s - self.departure_s) * factor,
            t_s,
            max_speed_mps: self.max_speed_mps / factor,
            ..self.clone()
        })
    }

    /// Departure time, s (absolute).
    pub fn departure_s(&self) -> f64 {
        self.departure_s
    }

    /// Arrival time, s (absolute).
    pub fn arrival_s(&self) -> f64 {
        self.arrival_s
    }

    /// Time from departure to arrival, s.
    pub fn duration_s(&self) -> f64 {
        self.arrival_s - self.departure_s
    }

    /// The UAV radius, m.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// Where the vehicle rests before departure and after arrival.
    pub fn rest(&self) -> Rest {
        self.rest
    }

    /// How long it rests at each end, s.
    pub fn hold_s(&self) -> f64 {
        self.hold_s
    }

    /// Where it starts.
    pub fn start(&self) -> Point3<f64> {
        self.position[0]
    }

    /// Where it ends.
    pub fn goal(&self) -> Point3<f64> {
        self.position[self.position.len() - 1]
    }

    /// The time window in which the vehicle is in the airspace: `[departure − hold, arrival +
    /// hold]`, s.
    pub fn window_s(&self) -> (f64, f64) {
        (self.t_s[0], self.t_s[self.t_s.len() - 1])
    }

    /// Bound on the distance between the track and the true reference at any instant, m (see
    /// [`from_trajectory`](Self::from_trajectory)).
    pub fn deviation_m(&self) -> f64 {
        self.deviation_m
    }

    /// Largest speed of the reference, m/s.
    pub fn max_speed_mps(&self) -> f64 {
        self.max_speed_mps
    }

    /// The track: absolute times (holds included) and positions, interpolated linearly.
    pub fn track(&self) -> (&[f64], &[Point3<f64>]) {
        (&self.t_s, &self.position)
    }

    /// Whether `t_s` falls in a rest phase (before departure or after arrival).
    pub fn is_resting(&self, t_s: f64) -> bool {
        t_s < self.departure_s || t_s > self.arrival_s
    }

    /// The track's position at absolute time `t_s`: the start before departure and the goal
    /// after arrival, whatever the hold (NaN gives the start).
    pub fn position(&self, t_s: f64) -> Point3<f64> {
        interpolate(&self.t_s, &self.position, t_s)
    }

    /// Rebuilds a flight from its stored parts (the airspace file), checking them.
    #[expect(clippy::too_many_arguments, reason = "one argument per stored field")]
    pub(crate) fn from_parts(
        departure_s: f64,
        arrival_s: f64,
        radius_m: f64,
        rest: Rest,
        hold_s: f64,
        t_s: Vec<f64>,
        position: Vec<Point3<f64>>,
        deviation_m: f64,
        max_speed_mps: f64,
    ) -> Result<Self> {
        finite("departure_s", departure_s)?;
        finite("arrival_s", arrival_s)?;
        non_negative("radius_m", radius_m)?;
        non_negative("hold_s", hold_s)?;
        non_negative("deviation_m", deviation_m)?;
        non_negative("max_speed_mps", max_speed_mps)?;
        if t_s.len() < 2 || t_s.len() != position.len() {
            return Err(FleetError::BadTrajectory {
                reason: format!("{} times and {} positions", t_s.len(), position.len()),
            });
        }
        for (i, (t, p)) in t_s.iter().zip(&position).enumerate() {
            finite("t_s", *t)?;
            finite_point("position", p)?;
            if i > 0 && *t < t_s[i - 1] {
                return Err(FleetError::BadTrajectory {
                    reason: format!("times decrease at sample {i}"),
                });
            }
        }
        Ok(Self {
            departure_s,
            arrival_s,
            radius_m,
            rest,
            hold_s,
            t_s,
            position,
            deviation_m,
            max_speed_mps,
        })
    }
}

/// `Ok` when `value` is finite and not negative.
fn non_negative(field: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(FleetError::Invalid {
            field,
            reason: format!("must be finite and not negative, got {value}"),
        })
    }
}

/// Linear interpolation of a track at `t`, clamped at both ends.
pub(crate) fn interpolate(t_s: &[f64], position: &[Point3<f64>], t: f64) -> Point3<f64> {
    let n = t_s.len();
    if t.is_nan() || t <= t_s[0] {
        return position[0];
    }
    if t >= t_s[n - 1] {
        return position[n - 1];
    }
    let hi = t_s.partition_point(|&x| x <= t);
    let lo = hi - 1;
    let span = t_s[hi] - t_s[lo];
    if span <= 0.0 {
        return position[hi];
    }
    let w = (t - t_s[lo]) / span;
    position[lo] + (position[hi] - position[lo]) * w
}

/// The samples to keep so that the track through them stays within `tolerance_m` of the track
/// through all of them, and the largest distance left. Both tracks are linear between
/// samples, so their distance is largest at a sample: checking the dropped samples is exact.
pub(crate) fn thin(t: &[f64], p: &[Point3<f64>], tolerance_m: f64) -> (Vec<usize>, f64) {
    let n = t.len();
    let mut keep = vec![0];
    let mut worst = 0.0_f64;
    let mut anchor = 0;
    while anchor < n - 1 {
        let mut best = anchor + 1;
        let mut best_error = 0.0;
        let mut j = anchor + 2;
        while j < n && j - anchor <= MAX_THINNED_RUN {
            let error = (anchor + 1..j)
                .map(|k| {
                    let w = (t[k] - t[anchor]) / (t[j] - t[anchor]);
                    (p[anchor] + (p[j] - p[anchor]) * w - p[k]).norm()
                })
                .fold(0.0, f64::max);
            if error > tolerance_m {
                break;
            }
            best = j;
            best_error = error;
            j += 1;
        }
        keep.push(best);
        worst = worst.max(best_error);
        anchor = best;
    }
    (keep, worst)
}
