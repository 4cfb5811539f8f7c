//! Routes: straight legs through a cruise altitude, certified against the obstacles.
//!
//! A route climbs vertically from the start to a cruise altitude, flies straight to above the
//! goal and descends vertically onto it. With cruise altitudes above every building, every leg
//! is free of obstacles whenever the start and goal columns are, and checking that takes one
//! sweep of the UAV sphere along three segments. The speed profile comes to rest at both
//! corners and is the exact time-optimal one on each straight leg (accelerate at `a_max`,
//! coast at `v_max`, brake at `a_max`), so its limits hold along the whole route: what the
//! path generator's straight-legs profile ([`crate::pipeline::speed_profile`] on a degree-1
//! curve) discretises, in closed form.
//!
//! The airspace offers one such route per cruise altitude; the alternative routes of an intent
//! whose first route has no free slot are the other altitudes.

use dastar_grid::{Certificate, ObstacleWorld};
use dastar_nurbs::{SpeedLimits, Trajectory};
use nalgebra::{Point3, Vector3};

use super::error::Result;

/// One candidate route of an intent: its legs and their time-optimal profile from rest to rest.
#[derive(Clone, Debug)]
pub(crate) struct Route {
    /// The cruise altitude, m.
    pub altitude_m: f64,
    /// The legs' ends: start, (corners), goal.
    pub vertices: Vec<Point3<f64>>,
    /// The speed profile along the legs, from 0.
    pub trajectory: Trajectory,
    /// Length of the legs, m.
    pub length_m: f64,
}

/// The legs from `start` to `goal` through cruise altitude `altitude_m`, with zero-length legs
/// left out.
pub(crate) fn cruise_legs(
    start: Point3<f64>,
    goal: Point3<f64>,
    altitude_m: f64,
) -> Vec<Point3<f64>> {
    let mut legs = vec![start];
    for p in [
        Point3::new(start.x, start.y, altitude_m),
        Point3::new(goal.x, goal.y, altitude_m),
        goal,
    ] {
        if legs.last().is_some_and(|q| (p - q).norm() > 0.0) {
            legs.push(p);
        }
    }
    legs
}

/// The route through `vertices` if its legs keep `radius_m` from every obstacle of `world`
/// (`None` when one touches), with its profile under `limits`.
pub(crate) fn certified_route(
    world: &ObstacleWorld,
    vertices: Vec<Point3<f64>>,
    altitude_m: f64,
    radius_m: f64,
    limits: &SpeedLimits,
) -> Result<Option<Route>> {
    if vertices.len() < 2 {
        return Ok(None);
    }
    // The certificate is exact along every segment of the polyline, so the corners suffice.
    if let Certificate::Collision { .. } = world.certify(&vertices, radius_m)? {
        return Ok(None);
    }
    let trajectory = legs_trajectory(&vertices, limits);
    let length_m = vertices.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    Ok(Some(Route {
        altitude_m,
        vertices,
        trajectory,
        length_m,
    }))
}

/// Time step of the samples while accelerating or braking, s: the track through them strays
/// at most `a_max·Δt²/8` from the parabola (1 cm at 2 m/s²).
pub(crate) const RAMP_STEP_S: f64 = 0.2;

/// The time-optimal profile along straight legs through `vertices`, at rest at every vertex:
/// on each leg of length `L`, accelerate at `a_max` to `v_peak = min(v_max, √(a_max·L))`,
/// coast, and brake. Samples every [`RAMP_STEP_S`] on the ramps, at the ramps' ends and at
/// each vertex. `limits` must be valid and the legs of positive length.
pub(crate) fn legs_trajectory(vertices: &[Point3<f64>], limits: &SpeedLimits) -> Trajectory {
    let (v_max, a_max) = (limits.v_max_mps, limits.a_max_mps2);
    let mut out = Trajectory::default();
    let (mut t0, mut s0) = (0.0, 0.0);
    let push =
        |out: &mut Trajectory, t: f64, s: f64, p: Point3<f64>, v: Vector3<f64>, a: Vector3<f64>| {
            out.t_s.push(t);
            out.s_m.push(s);
            out.position.push(p);
            out.velocity.push(v);
            out.acceleration.push(a);
        };
    for (leg, w) in vertices.windows(2).enumerate() {
        let d = w[1] - w[0];
        let length = d.norm();
        let u = d / length;
        let v_peak = v_max.min((a_max * length).sqrt());
        let t_ramp = v_peak / a_max;
        let s_ramp = 0.5 * v_peak * t_ramp;
        // No coast when the peak is below `v_max` (or the coast would be a rounding sliver).
        let t_coast = if length - 2.0 * s_ramp > 1e-9 * length {
            (length - 2.0 * s_ramp) / v_peak
        } else {
            0.0
        };
        let steps = (t_ramp / RAMP_STEP_S).ceil().max(1.0) as usize;
        let at = |s: f64| w[0] + u * s.clamp(0.0, length);
        if leg == 0 {
            push(&mut out, t0, s0, w[0], Vector3::zeros(), u * a_max);
        }
        for k in 1..=steps {
            let t = t_ramp * k as f64 / steps as f64;
            let s = 0.5 * a_max * t * t;
            push(&mut out, t0 + t, s0 + s, at(s), u * (a_max * t), u * a_max);
        }
        let braking = t_ramp + t_coast;
        if t_coast > 0.0 {
            let s = length - s_ramp;
            push(
                &mut out,
                t0 + braking,
                s0 + s,
                at(s),
                u * v_peak,
                -u * a_max,
            );
        }
        for k in 1..=steps {
            let t = t_ramp * k as f64 / steps as f64;
            let s = length - s_ramp + v_peak * t - 0.5 * a_max * t * t;
            let (p, speed) = if k == steps {
                (w[1], 0.0)
            } else {
                (at(s), v_peak - a_max * t)
            };
            let s = if k == steps { length } else { s };
            push(&mut out, t0 + braking + t, s0 + s, p, u * speed, -u * a_max);
        }
        t0 += braking + t_ramp;
        s0 += length;
    }
    out
}

/// The cruise altitudes in the order an intent from `start` to `goal` tries them: the one its
/// heading maps to first (the circle cut into as many sectors as there are altitudes, so that
/// flights sharing an altitude fly roughly the same way), then the others by distance from it.
pub(crate) fn altitude_order(
    altitudes: &[f64],
    start: Point3<f64>,
    goal: Point3<f64>,
) -> Vec<usize> {
    let n = altitudes.len();
    if n == 0 {
        return Vec::new();
    }
    let d = goal - start;
    let heading = d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU);
    let preferred = ((heading / std::f64::consts::TAU * n as f64) as usize).min(n - 1);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (i.abs_diff(preferred), i));
    order
}
