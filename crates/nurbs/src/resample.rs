//! Dense resampling of a speed profile along its path.
//!
//! [`time_optimal`](crate::time_optimal) and [`trapezoidal`](crate::trapezoidal) solve on a
//! coarse arc-length grid (80 points by default), and between grid points a
//! [`Trajectory`] only knows straight chords. A follower that interpolates those chords
//! flies the chords, not the curve: on an 80 m path the chords are 1 m long and cut a tight
//! bend by tens of centimetres. [`Trajectory::resample_along`] puts the samples back on the
//! path, with the timing the profile implies exactly.
use std::cmp::Ordering;

use nalgebra::{Point3, Vector3};

use crate::error::{NurbsError, Result};
use crate::speed::{ArcLengthPath, Trajectory};

/// Most samples [`Trajectory::resample_along`] produces (a guard against absurd steps).
const MAX_RESAMPLED: usize = 10_000_000;

impl Trajectory {
    /// The same motion sampled at most `max_step_m` apart in arc length, every sample on
    /// `path` (which must be the path the profile was computed for).
    ///
    /// Both profiles make the squared path speed `b = ṡ²` linear in `s` between their grid
    /// points, so the path acceleration `s̈ = Δb / 2Δs` is constant there and the time to reach
    /// `s_k + σ` is exactly `t_k + 2σ / (√b_k + √b(σ))`. Each new sample takes its position,
    /// unit tangent `T` and curvature vector `N` from [`ArcLengthPath::frame_at`], its velocity
    /// `T·√b` and its acceleration `N·b + T·s̈`. The original samples are kept unchanged.
    ///
    /// # Errors
    /// [`NurbsError::InvalidInput`] when `max_step_m` is not finite and positive, the trajectory
    /// has fewer than two samples or field vectors of different lengths, its arc lengths do not
    /// increase, or the result would exceed ten million samples.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_nurbs::{ArcLengthPath, SpeedLimits, time_optimal};
    /// use nalgebra::{Point3, Vector3};
    ///
    /// /// A half circle of radius 5 m.
    /// struct Arc;
    /// impl ArcLengthPath for Arc {
    ///     fn length(&self) -> f64 { 5.0 * std::f64::consts::PI }
    ///     fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
    ///         let a = s / 5.0;
    ///         let (sin, cos) = a.sin_cos();
    ///         (Point3::new(5.0 * cos, 5.0 * sin, 0.0), Vector3::new(-sin, cos, 0.0),
    ///          Vector3::new(-cos, -sin, 0.0) / 5.0)
    ///     }
    /// }
    ///
    /// let coarse = time_optimal(&Arc, &SpeedLimits { samples: 10, ..SpeedLimits::default() })?;
    /// let dense = coarse.resample_along(&Arc, 0.1)?;
    /// assert!(dense.len() > 150);
    /// // Same start and end, same duration, and every sample on the circle.
    /// assert_relative_eq!(dense.duration_s(), coarse.duration_s(), max_relative = 1e-12);
    /// assert!(dense.position.iter().all(|p| (p.coords.norm() - 5.0).abs() < 1e-9));
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn resample_along<P: ArcLengthPath>(&self, path: &P, max_step_m: f64) -> Result<Self> {
        let invalid =
            |name: &'static str, reason: String| NurbsError::InvalidInput { name, reason };
        if !(max_step_m.is_finite() && max_step_m > 0.0) {
            return Err(invalid(
                "max_step_m",
                format!("must be finite and positive, got {max_step_m}"),
            ));
        }
        let n = self.t_s.len();
        let lengths = [
            self.s_m.len(),
            self.position.len(),
            self.velocity.len(),
            self.acceleration.len(),
        ];
        if n < 2 || lengths.iter().any(|&len| len != n) {
            return Err(invalid(
                "trajectory",
                format!(
                    "needs at least two samples and fields of equal length, got t_s {n}, \
                     s_m / position / velocity / acceleration {lengths:?}"
                ),
            ));
        }
        if let Some(k) = self
            .s_m
            .windows(2)
            .position(|w| w[1].partial_cmp(&w[0]) != Some(Ordering::Greater))
        {
            return Err(invalid(
                "trajectory.s_m",
                format!(
                    "arc lengths must increase, got s_m[{}] = {} after {}",
                    k + 1,
                    self.s_m[k + 1],
                    self.s_m[k]
                ),
            ));
        }
        let length = self.s_m[n - 1] - self.s_m[0];
        let wanted = (length / max_step_m).ceil() + n as f64;
        if wanted.is_nan() || wanted > MAX_RESAMPLED as f64 {
            return Err(invalid(
                "max_step_m",
                format!(
                    "{max_step_m} m over {length} m would give more than {MAX_RESAMPLED} samples"
                ),
            ));
        }
        let capacity = wanted as usize;
        let mut out = Self {
            t_s: Vec::with_capacity(capacity),
            s_m: Vec::with_capacity(capacity),
            position: Vec::with_capacity(capacity),
            velocity: Vec::with_capacity(capacity),
            acceleration: Vec::with_capacity(capacity),
        };
        // The profile's speed along the tangent: |v| = ṡ for a unit tangent.
        let path_speed = |k: usize| self.velocity[k].norm();
        for k in 0..n - 1 {
            out.push_sample(self, k);
            let ds = self.s_m[k + 1] - self.s_m[k];
            let (b0, b1) = (path_speed(k).powi(2), path_speed(k + 1).powi(2));
            let s_ddot = (b1 - b0) / (2.0 * ds);
            let pieces = (ds / max_step_m).ceil().max(1.0) as usize;
            for j in 1..pieces {
                let sigma = ds * j as f64 / pieces as f64;
                let b = (b0 + (b1 - b0) * sigma / ds).max(0.0);
                let root_sum = b0.sqrt() + b.sqrt();
                // Both ends at rest cannot happen inside a valid profile; keep the chord's time.
                let dt = if root_sum > 0.0 {
                    2.0 * sigma / root_sum
                } else {
                    (self.t_s[k + 1] - self.t_s[k]) * sigma / ds
                };
                let (p, tangent, normal) = path.frame_at(self.s_m[k] + sigma);
                out.t_s.push(self.t_s[k] + dt);
                out.s_m.push(self.s_m[k] + sigma);
                out.position.push(p);
                out.velocity.push(tangent * b.sqrt());
                out.acceleration.push(normal * b + tangent * s_ddot);
            }
        }
        out.push_sample(self, n - 1);
        if let Some(k) = out
            .position
            .iter()
            .zip(&out.velocity)
            .zip(&out.acceleration)
            .position(|((p, v), a)| !(finite_point(p) && finite(v) && finite(a)))
        {
            return Err(invalid(
                "path",
                format!("frame_at({}) is not finite", out.s_m[k]),
            ));
        }
        Ok(out)
    }

    /// Appends sample `k` of `from`.
    fn push_sample(&mut self, from: &Self, k: usize) {
        self.t_s.push(from.t_s[k]);
        self.s_m.push(from.s_m[k]);
        self.position.push(from.position[k]);
        self.velocity.push(from.velocity[k]);
        self.acceleration.push(from.acceleration[k]);
    }
}

fn finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn finite_point(p: &Point3<f64>) -> bool {
    finite(&p.coords)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{NurbsCurve, SmoothingConfig, SpeedLimits, time_optimal};
    use approx::assert_relative_eq;

    fn curve() -> NurbsCurve {
        let points = [
            Point3::new(0.0, 0.0, 2.0),
            Point3::new(12.0, 0.0, 2.0),
            Point3::new(12.0, 9.0, 4.0),
            Point3::new(25.0, 9.0, 4.0),
        ];
        NurbsCurve::from_waypoints(&points, &[0.0, 0.3, 0.2, 0.0], &SmoothingConfig::default())
            .unwrap()
    }

    #[test]
    fn dense_samples_lie_on_the_curve_with_consistent_timing() {
        let c = curve();
        let coarse = time_optimal(&c, &SpeedLimits::default()).unwrap();
        let dense = coarse.resample_along(&c, 0.05).unwrap();
        assert!(dense.len() as f64 >= c.arc_length() / 0.05);
        for w in dense.s_m.windows(2) {
            assert!(w[1] - w[0] <= 0.05 + 1e-12);
        }
        // Times increase and agree with the arc-length steps: Δs ≈ mean speed · Δt.
        for k in 1..dense.len() {
            let dt = dense.t_s[k] - dense.t_s[k - 1];
            assert!(dt > 0.0, "time stands still at {k}");
            let mean_speed = 0.5 * (dense.velocity[k].norm() + dense.velocity[k - 1].norm());
            assert_relative_eq!(
                mean_speed * dt,
                dense.s_m[k] - dense.s_m[k - 1],
                max_relative = 1e-3
            );
        }
        // Every sample on the curve: its position is the curve's point at that arc length.
        for k in (0..dense.len()).step_by(37) {
            let u = c.parameter_at_length(dense.s_m[k]).unwrap();
            assert_relative_eq!(dense.position[k], c.point(u).unwrap(), epsilon = 1e-9);
        }
        assert_relative_eq!(
            dense.duration_s(),
            coarse.duration_s(),
            max_relative = 1e-12
        );
        // The velocity limit holds everywhere (b is linear between two capped grid values).
        assert!(dense.max_speed_mps() <= SpeedLimits::default().v_max_mps * (1.0 + 1e-9));
    }

    #[test]
    #[expect(
        clippy::float_cmp,
        reason = "the original samples are copied, so they compare exactly"
    )]
    fn original_samples_are_kept() {
        let c = curve();
        let coarse = time_optimal(&c, &SpeedLimits::default()).unwrap();
        let dense = coarse.resample_along(&c, 0.5).unwrap();
        for k in 0..coarse.len() {
            let j = dense.s_m.iter().position(|&s| s == coarse.s_m[k]).unwrap();
            assert_eq!(dense.t_s[j], coarse.t_s[k]);
            assert_eq!(dense.position[j], coarse.position[k]);
        }
    }

    #[test]
    fn rejects_bad_steps_and_trajectories() {
        let c = curve();
        let coarse = time_optimal(&c, &SpeedLimits::default()).unwrap();
        for step in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-9] {
            assert!(
                matches!(
                    coarse.resample_along(&c, step),
                    Err(NurbsError::InvalidInput {
                        name: "max_step_m",
                        ..
                    })
                ),
                "step {step}"
            );
        }
        let mut short = coarse.clone();
        short.velocity.pop();
        assert!(matches!(
            short.resample_along(&c, 0.1),
            Err(NurbsError::InvalidInput {
                name: "trajectory",
                ..
            })
        ));
        let mut backwards = coarse.clone();
        backwards.s_m.swap(3, 4);
        assert!(matches!(
            backwards.resample_along(&c, 0.1),
            Err(NurbsError::InvalidInput {
                name: "trajectory.s_m",
                ..
            })
        ));
        assert!(matches!(
            Trajectory::default().resample_along(&c, 0.1),
            Err(NurbsError::InvalidInput {
                name: "trajectory",
                ..
            })
        ));
    }
}
