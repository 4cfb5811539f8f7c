//! [`Trajectory`]: a speed profile's samples in time.

use nalgebra::{Point3, Vector3};

/// A time-parameterised path: samples of time, arc length, position, velocity and acceleration.
///
/// All vectors have the same length; samples are in increasing time, starting at `t = 0`.
/// Velocity and acceleration are world-frame (ENU), in m/s and m/s².
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Time of each sample in seconds, from 0.
    pub t_s: Vec<f64>,
    /// Arc length of each sample in metres.
    pub s_m: Vec<f64>,
    /// Position of each sample.
    pub position: Vec<Point3<f64>>,
    /// Velocity `q'(s) ṡ` of each sample.
    pub velocity: Vec<Vector3<f64>>,
    /// Acceleration `q''(s) ṡ² + q'(s) s̈`; at an interior grid point `s̈` is the mean of the two
    /// adjacent intervals' constant values (both of which satisfy the limit, so the mean does).
    /// At the profiles' grid points `q''` is the curvature vector the limits were enforced with,
    /// raised to the largest curvature of the two neighbouring intervals where that is larger
    /// (see the module docs); samples added by [`Trajectory::resample_along`] use the path's
    /// point curvature, which never exceeds it.
    pub acceleration: Vec<Vector3<f64>>,
}

impl Trajectory {
    /// Number of samples (the shortest of the field vectors).
    pub fn len(&self) -> usize {
        self.t_s
            .len()
            .min(self.s_m.len())
            .min(self.position.len())
            .min(self.velocity.len())
            .min(self.acceleration.len())
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time of the last sample in seconds (0 when empty).
    pub fn duration_s(&self) -> f64 {
        self.t_s
            .get(self.len().wrapping_sub(1))
            .copied()
            .unwrap_or(0.0)
    }

    /// Largest sampled speed `‖v‖₂` in m/s (0 when empty).
    pub fn max_speed_mps(&self) -> f64 {
        self.velocity.iter().map(Vector3::norm).fold(0.0, f64::max)
    }

    /// Largest sampled acceleration `‖a‖₂` in m/s² (0 when empty).
    pub fn max_acceleration_mps2(&self) -> f64 {
        self.acceleration
            .iter()
            .map(Vector3::norm)
            .fold(0.0, f64::max)
    }

    /// Position, velocity and acceleration at time `t_s`, linearly interpolated between samples.
    ///
    /// Times before 0 (or NaN) give the first sample and times after
    /// [`duration_s`](Self::duration_s) the last; an empty trajectory gives the origin and zeros.
    pub fn sample_at(&self, t_s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let n = self.len();
        if n == 0 {
            return (Point3::origin(), Vector3::zeros(), Vector3::zeros());
        }
        let at = |i: usize| (self.position[i], self.velocity[i], self.acceleration[i]);
        if t_s.is_nan() || t_s <= self.t_s[0] {
            return at(0);
        }
        if t_s >= self.t_s[n - 1] {
            return at(n - 1);
        }
        // First index with t > t_s, in 1..n-1 by the checks above.
        let hi = self.t_s[..n].partition_point(|&t| t <= t_s);
        let lo = hi - 1;
        let span = self.t_s[hi] - self.t_s[lo];
        if span <= 0.0 {
            return at(lo);
        }
        let w = (t_s - self.t_s[lo]) / span;
        (
            self.position[lo] + (self.position[hi] - self.position[lo]) * w,
            self.velocity[lo].lerp(&self.velocity[hi], w),
            self.acceleration[lo].lerp(&self.acceleration[hi], w),
        )
    }
}
