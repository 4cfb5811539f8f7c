//! The path sampled on the arc-length grid both speed profiles are computed on, with the
//! curvature of every interval folded in.

use nalgebra::{Point3, Vector3};

use super::path::grid_lengths;
use super::{ArcLengthPath, LimitNorm, SpeedLimits, Trajectory};
use crate::error::{NurbsError, Result};

/// The path sampled on the uniform arc-length grid, with the per-point limits both profiles use.
pub(super) struct Grid {
    /// Grid spacing Δs in metres.
    pub(super) ds: f64,
    pub(super) s: Vec<f64>,
    pub(super) p: Vec<Point3<f64>>,
    /// `q'(s_k)`.
    pub(super) d1: Vec<Vector3<f64>>,
    /// `q''(s_k)`.
    pub(super) d2: Vec<Vector3<f64>>,
    /// Velocity cap on `b_k`: `v_max² / ‖q'‖²` in the chosen norm (∞ for a zero tangent).
    pub(super) b_cap: Vec<f64>,
}

impl Grid {
    pub(super) fn new<P: ArcLengthPath>(path: &P, limits: &SpeedLimits) -> Result<Self> {
        limits.validate()?;
        let length = path.length();
        if !(length.is_finite() && length > 0.0) {
            return Err(NurbsError::InvalidInput {
                name: "path",
                reason: format!("length must be finite and positive, got {length}"),
            });
        }
        let n = limits.grid_points(length)?;
        let ds = length / (n - 1) as f64;
        let mut grid = Self {
            ds,
            s: Vec::with_capacity(n),
            p: Vec::with_capacity(n),
            d1: Vec::with_capacity(n),
            d2: Vec::with_capacity(n),
            b_cap: Vec::with_capacity(n),
        };
        let v2 = limits.v_max_mps * limits.v_max_mps;
        let s = grid_lengths(length, n);
        let mut frames = Vec::with_capacity(n);
        let mut interval = Vec::with_capacity(n - 1);
        path.sample_grid(n, &mut frames, &mut interval);
        debug_assert!(
            frames.len() == n && interval.len() == n - 1,
            "one frame per point"
        );
        for (k, &(p, d1, d2)) in frames.iter().enumerate() {
            let s = s(k);
            if !(p.coords.iter().chain(d1.iter()).chain(d2.iter())).all(|x| x.is_finite()) {
                return Err(NurbsError::InvalidInput {
                    name: "path",
                    reason: format!(
                        "frame_at({s}) is not finite: p = {p:?}, dp/ds = {d1:?}, d2p/ds2 = {d2:?}"
                    ),
                });
            }
            let speed2 = match limits.bound {
                LimitNorm::Euclidean => d1.norm_squared(),
                LimitNorm::PerAxis => d1.amax().powi(2),
            };
            grid.b_cap.push(v2 / speed2);
            grid.s.push(s);
            grid.p.push(p);
            grid.d1.push(d1);
            grid.d2.push(d2);
        }
        grid.include_interval_curvature(&interval)?;
        Ok(grid)
    }

    /// Raises each grid point's curvature vector to the largest curvature found on the curve
    /// over its two neighbouring intervals (`interval`, from [`ArcLengthPath::sample_grid`]),
    /// where that is larger, keeping its direction (so it bounds the point value in every norm);
    /// where the point curvature vanishes it points perpendicular to the tangent, along the
    /// turn over the window (or any perpendicular).
    ///
    /// Why: between grid points `b` is linear in `s`, so `b(s) ≤ max(b_k, b_{k+1})` and the
    /// Euclidean acceleration `√(κ(s)² b(s)² + s̈²)` inside interval k is at most
    /// `max_j √(κ̄_k² b_j² + s̈_k²)` over its ends j, with `κ̄_k` the interval's largest
    /// curvature. Enforcing the limit at both ends with a curvature of at least `κ̄_k` therefore
    /// enforces it on the whole interval, not only at the grid points; the speed `√b(s)` is
    /// bounded by its ends anyway. Point curvatures alone let a corner narrower than the grid
    /// (the density weights leave some millimetres wide) slip between two grid points at full
    /// speed.
    ///
    /// # Errors
    /// [`NurbsError::InvalidInput`] naming `path` when an interval's curvature is NaN or
    /// infinite (a cusp).
    fn include_interval_curvature(&mut self, interval: &[f64]) -> Result<()> {
        let n = self.s.len();
        for (k, &kappa) in interval.iter().enumerate() {
            if kappa.is_nan() {
                return Err(NurbsError::InvalidInput {
                    name: "path",
                    reason: format!(
                        "its curvature between s = {} and {} m is not a number",
                        self.s[k],
                        self.s[k + 1]
                    ),
                });
            }
            if kappa.is_infinite() {
                return Err(NurbsError::InvalidInput {
                    name: "path",
                    reason: format!(
                        "its curvature between s = {} and {} m has no bound (the curve stops \
                         there, or comes too close to stopping to tell: a cusp), so no profile \
                         can keep the acceleration limit through it at any speed",
                        self.s[k],
                        self.s[k + 1]
                    ),
                });
            }
        }
        let raised: Vec<Vector3<f64>> = (0..n)
            .map(|k| {
                let before = if k > 0 { interval[k - 1] } else { 0.0 };
                let after = interval.get(k).copied().unwrap_or(0.0);
                let rate = before.max(after);
                let tangent = self.d1[k];
                let speed2 = tangent.norm_squared();
                let point = self.d2[k].norm();
                if speed2.is_nan() || speed2 <= 0.0 || rate <= point {
                    return self.d2[k];
                }
                if point > 1e-9 * rate {
                    return self.d2[k] * (rate / point);
                }
                let (lo, hi) = (k.saturating_sub(1), (k + 1).min(n - 1));
                let turn = self.d1[hi] - self.d1[lo];
                let normal = turn - tangent * (turn.dot(&tangent) / speed2);
                let direction = if normal.norm() > 1e-12 {
                    normal.normalize()
                } else {
                    // Straight through the grid points: any perpendicular will do.
                    tangent
                        .cross(&Vector3::z())
                        .try_normalize(1e-12)
                        .unwrap_or_else(|| tangent.cross(&Vector3::x()).normalize())
                };
                direction * rate
            })
            .collect();
        self.d2 = raised;
        Ok(())
    }

    /// Number of intervals N.
    pub(super) fn intervals(&self) -> usize {
        self.s.len() - 1
    }

    /// The time to traverse the grid at squared speeds `b` (ends 0): `Σ 2Δs / (√b_k + √b_{k+1})`,
    /// infinite when an interval has zero speed at both ends.
    pub(super) fn duration_s(&self, b: &[f64]) -> f64 {
        b.windows(2)
            .map(|w| 2.0 * self.ds / (w[0].sqrt() + w[1].sqrt()))
            .sum()
    }

    /// Divides all of `b` by the largest ratio `r > 1` of an interval-end acceleration
    /// `‖q''_j b_j + q'_j a_k‖` (in the norm of `limits`) to `a_max`, if there is one. The
    /// accelerations scale with `b`, so afterwards every one is within `a_max` to rounding;
    /// the velocity caps, being upper bounds on `b`, still hold.
    pub(super) fn enforce_acceleration(&self, b: &mut [f64], limits: &SpeedLimits) {
        let size = |g: Vector3<f64>| match limits.bound {
            LimitNorm::Euclidean => g.norm(),
            LimitNorm::PerAxis => g.amax(),
        };
        let mut worst = 1.0_f64;
        for k in 0..self.intervals() {
            let a = (b[k + 1] - b[k]) / (2.0 * self.ds);
            for j in [k, k + 1] {
                worst = worst.max(size(self.d2[j] * b[j] + self.d1[j] * a) / limits.a_max_mps2);
            }
        }
        if worst > 1.0 {
            for bk in b.iter_mut() {
                *bk /= worst;
            }
        }
    }

    /// Samples the trajectory for squared speeds `b` (one per grid point, ends 0).
    /// `None` when an interval has zero speed at both ends (infinite duration).
    pub(super) fn trajectory(&self, b: &[f64]) -> Option<Trajectory> {
        let n = self.s.len();
        debug_assert_eq!(b.len(), n, "one squared speed per grid point");
        let accel = |k: usize| (b[k + 1] - b[k]) / (2.0 * self.ds);
        let mut traj = Trajectory {
            t_s: Vec::with_capacity(n),
            s_m: self.s.clone(),
            position: self.p.clone(),
            velocity: Vec::with_capacity(n),
            acceleration: Vec::with_capacity(n),
        };
        let mut t = 0.0;
        for k in 0..n {
            if k > 0 {
                // Exact for b linear in s (constant s̈ on the interval): Lipp & Boyd 2014, §3.
                let root_sum = b[k - 1].sqrt() + b[k].sqrt();
                let dt = 2.0 * self.ds / root_sum;
                if !(root_sum > 0.0 && dt.is_finite()) {
                    return None;
                }
                t += dt;
            }
            let a = match k {
                0 => accel(0),
                _ if k + 1 == n => accel(k - 1),
                _ => 0.5 * (accel(k - 1) + accel(k)),
            };
            traj.t_s.push(t);
            traj.velocity.push(self.d1[k] * b[k].sqrt());
            traj.acceleration.push(self.d2[k] * b[k] + self.d1[k] * a);
        }
        Some(traj)
    }
}
