//! What the vehicle is asked to follow: waypoints or a time-parameterised trajectory.
use nalgebra::{Point3, Vector3};

use crate::{Result, SimError};

/// A time-parameterised reference: samples of position and velocity at increasing times
/// (for example the time-optimal profile along a smoothed path; the `dastar` facade converts
/// its NURBS `Trajectory` into this).
///
/// Between samples the position is the cubic Hermite interpolant of the two end positions and
/// velocities (so velocity and acceleration come out consistent with it); before the first
/// sample the reference waits at the first point, after the last it holds the last point at rest.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use dastar_quadsim::TimedReference;
/// use nalgebra::{Point3, Vector3};
///
/// // 1 m/s along x for 2 s.
/// let reference = TimedReference::new(
///     vec![0.0, 1.0, 2.0],
///     vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(2.0, 0.0, 0.0)],
///     vec![Vector3::x(); 3],
/// )?;
/// let mut cursor = 0;
/// let sample = reference.sample(1.5, &mut cursor);
/// assert_relative_eq!(sample.position, Point3::new(1.5, 0.0, 0.0), epsilon = 1e-12);
/// assert_relative_eq!(sample.velocity, Vector3::x(), epsilon = 1e-12);
/// assert_relative_eq!(reference.duration_s(), 2.0);
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TimedReference {
    /// Sample times in seconds, strictly increasing.
    pub t_s: Vec<f64>,
    /// Position of each sample, ENU, m.
    pub position: Vec<Point3<f64>>,
    /// Velocity of each sample, ENU, m/s.
    pub velocity: Vec<Vector3<f64>>,
}

/// The reference at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// Position, ENU, m.
    pub position: Point3<f64>,
    /// Velocity, ENU, m/s.
    pub velocity: Vector3<f64>,
    /// Acceleration, ENU, m/s² (second derivative of the Hermite interpolant).
    pub acceleration: Vector3<f64>,
}

impl TimedReference {
    /// A checked reference.
    ///
    /// # Errors
    /// As [`validate`](Self::validate).
    pub fn new(
        t_s: Vec<f64>,
        position: Vec<Point3<f64>>,
        velocity: Vec<Vector3<f64>>,
    ) -> Result<Self> {
        let reference = Self {
            t_s,
            position,
            velocity,
        };
        reference.validate()?;
        Ok(reference)
    }

    /// Checks the arrays.
    ///
    /// # Errors
    /// - [`SimError::EmptyInput`] when there are no samples.
    /// - [`SimError::LengthMismatch`] when `position` or `velocity` does not have one entry per
    ///   time.
    /// - [`SimError::NonFinite`] naming the array and index of a NaN or infinite value.
    /// - [`SimError::InvalidInput`] (`t_s`) when the times are not strictly increasing.
    pub fn validate(&self) -> Result<()> {
        let n = self.t_s.len();
        if n == 0 {
            return Err(SimError::EmptyInput { name: "t_s" });
        }
        if self.position.len() != n {
            return Err(SimError::LengthMismatch {
                name: "position",
                expected: n,
                found: self.position.len(),
            });
        }
        if self.velocity.len() != n {
            return Err(SimError::LengthMismatch {
                name: "velocity",
                expected: n,
                found: self.velocity.len(),
            });
        }
        if let Some(index) = self.t_s.iter().position(|t| !t.is_finite()) {
            return Err(SimError::NonFinite { name: "t_s", index });
        }
        if let Some(index) = self
            .position
            .iter()
            .position(|p| !p.coords.iter().all(|x| x.is_finite()))
        {
            return Err(SimError::NonFinite {
                name: "position",
                index,
            });
        }
        if let Some(index) = self
            .velocity
            .iter()
            .position(|v| !v.iter().all(|x| x.is_finite()))
        {
            return Err(SimError::NonFinite {
                name: "velocity",
                index,
            });
        }
        if let Some(i) = self.t_s.windows(2).position(|w| w[1] <= w[0]) {
            return Err(SimError::InvalidInput {
                name: "t_s",
                reason: format!(
                    "times must be strictly increasing: t_s[{}] = {} after t_s[{i}] = {}",
                    i + 1,
                    self.t_s[i + 1],
                    self.t_s[i]
                ),
            });
        }
        Ok(())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// Whether there are no samples (a validated reference never is).
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Time of the last sample minus time of the first, s (0 for an empty reference).
    pub fn duration_s(&self) -> f64 {
        match (self.t_s.first(), self.t_s.last()) {
            (Some(first), Some(last)) => last - first,
            _ => 0.0,
        }
    }

    /// The reference at time `t_s`.
    ///
    /// `cursor` remembers the interval of the previous call: pass the same variable (start at 0)
    /// with non-decreasing times and each call costs O(1) amortised; any value works (it is
    /// clamped and searched from), only slower.
    ///
    /// The reference must be non-empty ([`validate`](Self::validate)); an empty one gives the
    /// origin at rest.
    pub fn sample(&self, t_s: f64, cursor: &mut usize) -> ReferenceSample {
        let n = self
            .t_s
            .len()
            .min(self.position.len())
            .min(self.velocity.len());
        if n == 0 {
            return ReferenceSample {
                position: Point3::origin(),
                velocity: Vector3::zeros(),
                acceleration: Vector3::zeros(),
            };
        }
        let at_rest = |i: usize| ReferenceSample {
            position: self.position[i],
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
        };
        if n == 1 || t_s < self.t_s[0] {
            return at_rest(0);
        }
        if t_s >= self.t_s[n - 1] {
            return at_rest(n - 1);
        }
        // Find i with t[i] <= t < t[i + 1], starting at the cursor.
        let mut i = (*cursor).min(n - 2);
        while i > 0 && self.t_s[i] > t_s {
            i -= 1;
        }
        while i + 2 < n && self.t_s[i + 1] <= t_s {
            i += 1;
        }
        *cursor = i;
        let (t0, t1) = (self.t_s[i], self.t_s[i + 1]);
        let h = t1 - t0;
        let s = (t_s - t0) / h;
        let (p0, p1) = (self.position[i].coords, self.position[i + 1].coords);
        let (m0, m1) = (self.velocity[i] * h, self.velocity[i + 1] * h);
        // Cubic Hermite basis and its derivatives in s.
        let s2 = s * s;
        let s3 = s2 * s;
        let position = p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + m0 * (s3 - 2.0 * s2 + s)
            + p1 * (-2.0 * s3 + 3.0 * s2)
            + m1 * (s3 - s2);
        let d1 = p0 * (6.0 * s2 - 6.0 * s)
            + m0 * (3.0 * s2 - 4.0 * s + 1.0)
            + p1 * (-6.0 * s2 + 6.0 * s)
            + m1 * (3.0 * s2 - 2.0 * s);
        let d2 = p0 * (12.0 * s - 6.0)
            + m0 * (6.0 * s - 4.0)
            + p1 * (-12.0 * s + 6.0)
            + m1 * (6.0 * s - 2.0);
        ReferenceSample {
            position: Point3::from(position),
            velocity: d1 / h,
            acceleration: d2 / (h * h),
        }
    }
}

/// What [`simulate`](crate::simulate) flies.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// ENU waypoints, flown with the [`TripletFollower`](crate::TripletFollower) (the paper's
    /// §3.2). The first waypoint is where the flight starts.
    Waypoints(Vec<Point3<f64>>),
    /// ENU waypoints with a reach radius each, flown with
    /// [`TripletFollower::with_reach`](crate::TripletFollower::with_reach).
    WaypointsWithReach {
        /// The waypoints.
        waypoints: Vec<Point3<f64>>,
        /// The reach radius while each is current, m (capped at the follower's `r_reach_m`).
        reach_m: Vec<f64>,
        /// The speed limit while each is current, m/s (capped at the follower's `v_max_mps`;
        /// `None`: `v_max_mps` throughout), as
        /// [`TripletFollower::with_speed_limits`](crate::TripletFollower::with_speed_limits).
        speed_mps: Option<Vec<f64>>,
    },
    /// A timed reference, flown with the [`TrajectoryFollower`](crate::TrajectoryFollower)
    /// (position and velocity feed-forward).
    Timed(TimedReference),
}

impl Reference {
    /// Checks the reference.
    ///
    /// # Errors
    /// [`SimError::EmptyInput`] for no waypoints, [`SimError::NonFinite`] for a NaN or
    /// infinite waypoint; as [`TripletFollower::with_reach`](crate::TripletFollower::with_reach)
    /// for bad reach radii and
    /// [`TripletFollower::with_speed_limits`](crate::TripletFollower::with_speed_limits) for bad
    /// speed limits; for [`Reference::Timed`], as [`TimedReference::validate`].
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Waypoints(points) => validate_points("waypoints", points),
            Self::WaypointsWithReach {
                waypoints,
                reach_m,
                speed_mps,
            } => {
                validate_points("waypoints", waypoints)?;
                validate_reach(waypoints, reach_m)?;
                speed_mps.as_ref().map_or(Ok(()), |v| {
                    validate_per_waypoint("speed_mps", waypoints, v, true)
                })
            }
            Self::Timed(reference) => reference.validate(),
        }
    }

    /// Where the flight starts (first waypoint or first sample).
    pub fn start(&self) -> Option<Point3<f64>> {
        match self {
            Self::Waypoints(points)
            | Self::WaypointsWithReach {
                waypoints: points, ..
            } => points.first().copied(),
            Self::Timed(reference) => reference.position.first().copied(),
        }
    }

    /// The goal (last waypoint or last sample).
    pub fn goal(&self) -> Option<Point3<f64>> {
        match self {
            Self::Waypoints(points)
            | Self::WaypointsWithReach {
                waypoints: points, ..
            } => points.last().copied(),
            Self::Timed(reference) => reference.position.last().copied(),
        }
    }
}

/// Checks that `points` is non-empty and finite.
pub(crate) fn validate_points(name: &'static str, points: &[Point3<f64>]) -> Result<()> {
    if points.is_empty() {
        return Err(SimError::EmptyInput { name });
    }
    if let Some(index) = points
        .iter()
        .position(|p| !p.coords.iter().all(|x| x.is_finite()))
    {
        return Err(SimError::NonFinite { name, index });
    }
    Ok(())
}

/// Checks per-waypoint reach radii against their waypoints.
pub(crate) fn validate_reach(waypoints: &[Point3<f64>], reach_m: &[f64]) -> Result<()> {
    validate_per_waypoint("reach_m", waypoints, reach_m, false)
}

/// Checks per-waypoint values `name`: one per waypoint, positive, and finite unless
/// `infinity_allowed` (for a limit, infinity means none).
pub(crate) fn validate_per_waypoint(
    name: &'static str,
    waypoints: &[Point3<f64>],
    values: &[f64],
    infinity_allowed: bool,
) -> Result<()> {
    if values.len() != waypoints.len() {
        return Err(SimError::LengthMismatch {
            name,
            expected: waypoints.len(),
            found: values.len(),
        });
    }
    let valid = |r: f64| r > 0.0 && (r.is_finite() || (infinity_allowed && r.is_infinite()));
    if let Some(i) = values.iter().position(|r| !valid(*r)) {
        let what = if infinity_allowed {
            "positive (or infinite)"
        } else {
            "finite and positive"
        };
        return Err(SimError::InvalidInput {
            name,
            reason: format!("must be {what}, got {} at {i}", values[i]),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn circle(radius: f64, speed: f64, samples: usize) -> TimedReference {
        let omega = speed / radius;
        let period = std::f64::consts::TAU / omega;
        let t: Vec<f64> = (0..samples)
            .map(|i| period * i as f64 / (samples - 1) as f64)
            .collect();
        let position = t
            .iter()
            .map(|&t| Point3::new(radius * (omega * t).cos(), radius * (omega * t).sin(), 2.0))
            .collect();
        let velocity = t
            .iter()
            .map(|&t| Vector3::new(-speed * (omega * t).sin(), speed * (omega * t).cos(), 0.0))
            .collect();
        TimedReference::new(t, position, velocity).unwrap()
    }

    #[test]
    fn hermite_reproduces_a_circle() {
        let reference = circle(10.0, 5.0, 200);
        let mut cursor = 0;
        for k in 0..1000 {
            let t = reference.duration_s() * k as f64 / 1000.0;
            let s = reference.sample(t, &mut cursor);
            let phase = 0.5 * t;
            assert_relative_eq!(
                s.position,
                Point3::new(10.0 * phase.cos(), 10.0 * phase.sin(), 2.0),
                epsilon = 1e-5
            );
            assert_relative_eq!(s.velocity.norm(), 5.0, epsilon = 1e-3);
            // Centripetal acceleration v²/r = 2.5 m/s².
            assert_relative_eq!(s.acceleration.norm(), 2.5, epsilon = 0.05);
        }
    }

    #[test]
    fn cursor_any_start_same_answer() {
        let reference = circle(10.0, 5.0, 50);
        let mut forward = 0;
        let mut stale = 40;
        for t in [0.3, 1.7, 5.0, 9.9] {
            assert_eq!(
                reference.sample(t, &mut forward),
                reference.sample(t, &mut stale)
            );
        }
    }

    #[test]
    fn holds_ends() {
        let reference = circle(10.0, 5.0, 50);
        let mut cursor = 0;
        let before = reference.sample(-1.0, &mut cursor);
        assert_eq!(before.position, reference.position[0]);
        assert_eq!(before.velocity, Vector3::zeros());
        let after = reference.sample(1e3, &mut cursor);
        assert_eq!(after.position, *reference.position.last().unwrap());
        assert_eq!(after.velocity, Vector3::zeros());
        let single = TimedReference::new(
            vec![0.0],
            vec![Point3::new(1.0, 2.0, 3.0)],
            vec![Vector3::x()],
        )
        .unwrap();
        assert_eq!(
            single.sample(5.0, &mut cursor).position,
            Point3::new(1.0, 2.0, 3.0)
        );
    }

    #[test]
    fn rejects_empty() {
        assert!(matches!(
            TimedReference::new(vec![], vec![], vec![]),
            Err(SimError::EmptyInput { name: "t_s" })
        ));
    }

    #[test]
    fn rejects_mismatched_positions() {
        assert!(matches!(
            TimedReference::new(
                vec![0.0, 1.0],
                vec![Point3::origin()],
                vec![Vector3::zeros(); 2]
            ),
            Err(SimError::LengthMismatch {
                name: "position",
                expected: 2,
                found: 1
            })
        ));
    }

    #[test]
    fn rejects_mismatched_velocities() {
        assert!(matches!(
            TimedReference::new(
                vec![0.0, 1.0],
                vec![Point3::origin(); 2],
                vec![Vector3::zeros(); 3]
            ),
            Err(SimError::LengthMismatch {
                name: "velocity",
                expected: 2,
                found: 3
            })
        ));
    }

    #[test]
    fn rejects_non_increasing_times() {
        assert!(matches!(
            TimedReference::new(
                vec![0.0, 1.0, 1.0],
                vec![Point3::origin(); 3],
                vec![Vector3::zeros(); 3]
            ),
            Err(SimError::InvalidInput { name: "t_s", .. })
        ));
    }

    #[test]
    fn rejects_non_finite_samples() {
        assert!(matches!(
            TimedReference::new(
                vec![0.0, f64::NAN],
                vec![Point3::origin(); 2],
                vec![Vector3::zeros(); 2]
            ),
            Err(SimError::NonFinite {
                name: "t_s",
                index: 1
            })
        ));
        assert!(matches!(
            TimedReference::new(
                vec![0.0, 1.0],
                vec![Point3::origin(), Point3::new(f64::NAN, 0.0, 0.0)],
                vec![Vector3::zeros(); 2]
            ),
            Err(SimError::NonFinite {
                name: "position",
                index: 1
            })
        ));
        assert!(matches!(
            TimedReference::new(
                vec![0.0, 1.0],
                vec![Point3::origin(); 2],
                vec![Vector3::zeros(), Vector3::new(0.0, f64::INFINITY, 0.0)]
            ),
            Err(SimError::NonFinite {
                name: "velocity",
                index: 1
            })
        ));
    }

    #[test]
    fn rejects_bad_waypoints() {
        assert!(matches!(
            Reference::Waypoints(vec![]).validate(),
            Err(SimError::EmptyInput { name: "waypoints" })
        ));
        assert!(matches!(
            Reference::Waypoints(vec![Point3::origin(), Point3::new(0.0, f64::NAN, 0.0)])
                .validate(),
            Err(SimError::NonFinite {
                name: "waypoints",
                index: 1
            })
        ));
    }
}
