//! Rest-to-rest legs and hovers: the profiles a searched route flies.

use dastar_nurbs::{SpeedLimits, Trajectory};
use nalgebra::{Point3, Vector3};

use super::super::route::legs_trajectory;

/// The time-optimal rest-to-rest time over a straight leg of `length_m`.
pub(crate) fn rest_to_rest_s(length_m: f64, limits: &SpeedLimits) -> f64 {
    let (v, a) = (limits.v_max_mps, limits.a_max_mps2);
    if length_m >= v * v / a {
        length_m / v + v / a
    } else {
        2.0 * (length_m / a).sqrt()
    }
}

/// The profile along straight legs through `vertices`, from rest to rest on each leg (as
/// [`legs_trajectory`]) with a hover of `hover_s[i]` at vertex `i` before its leg (`hover_s`
/// empty: none). Each leg is profiled alone, so a leg's samples are those of
/// `legs_trajectory(&[a, b])` shifted in time.
pub(crate) fn hovering_legs_trajectory(
    vertices: &[Point3<f64>],
    limits: &SpeedLimits,
    hover_s: &[f64],
) -> Trajectory {
    let mut out = Trajectory::default();
    let (mut t0, mut s0) = (0.0, 0.0);
    for (i, w) in vertices.windows(2).enumerate() {
        let leg = legs_trajectory(w, limits);
        let hover = hover_s.get(i).copied().unwrap_or(0.0);
        let first = usize::from(i > 0);
        if i > 0 && hover > 0.0 {
            t0 += hover;
            out.t_s.push(t0);
            out.s_m.push(s0);
            out.position.push(w[0]);
            out.velocity.push(Vector3::zeros());
            out.acceleration.push(leg.acceleration[0]);
        }
        for k in first..leg.len() {
            out.t_s.push(t0 + leg.t_s[k]);
            out.s_m.push(s0 + leg.s_m[k]);
            out.position.push(leg.position[k]);
            out.velocity.push(leg.velocity[k]);
            out.acceleration.push(leg.acceleration[k]);
        }
        t0 += leg.duration_s();
        s0 += leg.s_m.last().copied().unwrap_or(0.0);
    }
    out
}
