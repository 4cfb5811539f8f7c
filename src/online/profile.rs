//! A speed profile along a sampled path that starts at the vehicle's current speed and ends at
//! rest: the curvature-limited forward and backward passes of
//! [`dastar_nurbs::trapezoidal`], from a given initial speed instead of rest.

use nalgebra::{Point3, Vector3};

use crate::nurbs::SpeedLimits;
use crate::quadsim::TimedReference;

/// Share of `a_max` for the centripetal part and for the tangential part (the square inscribed
/// in the acceleration circle, as [`dastar_nurbs::trapezoidal`] splits it).
const SHARE: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The profile over `points` (evenly spaced in arc length, at least two), starting at time
/// `t0_s` with speed `v0_mps` along the path and ending at rest. `None` when the path is too
/// short to stop on from `v0_mps`.
pub fn profile(
    points: &[Point3<f64>],
    v0_mps: f64,
    t0_s: f64,
    limits: &SpeedLimits,
) -> Option<TimedReference> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let ds = (0..n - 1)
        .map(|k| (points[k + 1] - points[k]).norm())
        .sum::<f64>()
        / (n - 1) as f64;
    if ds.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let tangent = |k: usize| -> Vector3<f64> {
        let (a, b) = (points[k.saturating_sub(1)], points[(k + 1).min(n - 1)]);
        (b - a).try_normalize(1e-12).unwrap_or_else(Vector3::zeros)
    };
    let a_tan = SHARE * limits.a_max_mps2;
    let v2 = limits.v_max_mps * limits.v_max_mps;
    let mut b: Vec<f64> = (0..n)
        .map(|k| {
            if k == 0 || k == n - 1 {
                return v2;
            }
            let (d0, d1) = (points[k] - points[k - 1], points[k + 1] - points[k]);
            let cos = (d0.dot(&d1) / (d0.norm() * d1.norm())).clamp(-1.0, 1.0);
            let curvature = cos.acos() / ds;
            if curvature > 0.0 {
                v2.min(SHARE * limits.a_max_mps2 / curvature)
            } else {
                v2
            }
        })
        .collect();
    let v0_2 = v0_mps * v0_mps;
    b[0] = v0_2;
    b[n - 1] = 0.0;
    let step = 2.0 * a_tan * ds;
    for k in 0..n - 1 {
        b[k + 1] = b[k + 1].min(b[k] + step);
    }
    for k in (0..n - 1).rev() {
        b[k] = b[k].min(b[k + 1] + step);
    }
    if b[0] < v0_2 * (1.0 - 1e-9) - 1e-12 {
        return None;
    }
    let mut t = Vec::with_capacity(n);
    let mut velocity = Vec::with_capacity(n);
    t.push(t0_s);
    for k in 0..n {
        if k > 0 {
            let speed_sum = b[k - 1].sqrt() + b[k].sqrt();
            if speed_sum.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            t.push(t[k - 1] + 2.0 * (points[k] - points[k - 1]).norm() / speed_sum);
        }
        velocity.push(tangent(k) * b[k].sqrt());
    }
    TimedReference::new(t, points.to_vec(), velocity).ok()
}
