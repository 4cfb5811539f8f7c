//! Re-timing over a stretch: the same legs and departure, flown slower only where a conflict is.
//!
//! The speed is capped at [`SLOW_FRACTION`] of `v_max` over arc-length intervals ("slowed
//! stretches") and the profile stays time-optimal elsewhere: on each straight leg the squared
//! speed is the least of `v_max²`, the ramp from rest at the leg's start (`2·a_max·s`), the ramp
//! to rest at its end (`2·a_max·(L − s)`) and, for each slowed stretch `[c₀, c₁]` on the leg,
//! `v_c² + 2·a_max·dist(s, [c₀, c₁])` (brake into the stretch, accelerate out of it). Each is
//! linear in `s` piece by piece, so between the pieces' ends and crossings the squared speed is
//! linear in `s`: a constant acceleration within `±a_max`, and the speed never above `v_max`.
//!
//! The stretches are found from the conflicts: the first conflict of the flight, starting at
//! arc length `s_a` and lasting `τ`, asks for about `τ` more seconds before `s_a` (arriving
//! there once the other flight has passed, then crossing at full speed), which half speed
//! gives over `τ·v_max` metres not yet slowed, taken backwards from `s_a`. The flight is then
//! checked again, up to [`MAX_RETIME_STEPS`] times.

use dastar_nurbs::{SpeedLimits, Trajectory};
use nalgebra::{Point3, Vector3};

use super::route::RAMP_STEP_S;

/// The speed over a slowed stretch, as a fraction of `v_max`.
pub const SLOW_FRACTION: f64 = 0.5;

/// How many conflicts one intent's stretch re-timing may answer before it gives up.
pub const MAX_RETIME_STEPS: usize = 8;

/// The time-optimal profile along straight legs through `vertices`, at rest at every vertex,
/// with the speed capped at `SLOW_FRACTION·v_max` over every interval of `slowed_m` (arc
/// lengths from the start, m). With no slowed interval it is the profile of
/// [`legs_trajectory`](super::route::legs_trajectory). Samples at every end of a piece of
/// constant acceleration and every [`RAMP_STEP_S`] within one. `limits` must be valid and the
/// legs of positive length.
pub(crate) fn slowed_legs_trajectory(
    vertices: &[Point3<f64>],
    limits: &SpeedLimits,
    slowed_m: &[[f64; 2]],
) -> Trajectory {
    let (v_max, a) = (limits.v_max_mps, limits.a_max_mps2);
    let v_slow2 = (SLOW_FRACTION * v_max).powi(2);
    let mut out = Trajectory::default();
    let (mut t0, mut s0) = (0.0, 0.0);
    let mut breaks: Vec<f64> = Vec::new();
    let mut lines: Vec<(f64, f64)> = Vec::new();
    for (leg, w) in vertices.windows(2).enumerate() {
        let d = w[1] - w[0];
        let length = d.norm();
        let u = d / length;
        // The stretches on this leg, in the leg's arc length.
        let local: Vec<(f64, f64)> = slowed_m
            .iter()
            .map(|c| ((c[0] - s0).max(0.0), (c[1] - s0).min(length)))
            .filter(|(lo, hi)| hi > lo)
            .collect();
        let speed2 = |s: f64| -> f64 {
            let mut v2 = (v_max * v_max).min(2.0 * a * s).min(2.0 * a * (length - s));
            for &(lo, hi) in &local {
                let dist = (lo - s).max(s - hi).max(0.0);
                v2 = v2.min(v_slow2 + 2.0 * a * dist);
            }
            v2.max(0.0)
        };
        // Every linear piece `v² = α + β·s`; the breakpoints are the stretches' ends and the
        // pieces' pairwise crossings.
        lines.clear();
        lines.extend([
            (v_max * v_max, 0.0),
            (0.0, 2.0 * a),
            (2.0 * a * length, -2.0 * a),
        ]);
        breaks.clear();
        breaks.extend([0.0, length]);
        for &(lo, hi) in &local {
            breaks.extend([lo, hi]);
            lines.extend([
                (v_slow2, 0.0),
                (v_slow2 + 2.0 * a * lo, -2.0 * a),
                (v_slow2 - 2.0 * a * hi, 2.0 * a),
            ]);
        }
        for i in 0..lines.len() {
            for j in i + 1..lines.len() {
                let ((a0, b0), (a1, b1)) = (lines[i], lines[j]);
                if (b0 - b1).abs() > 1e-12 * a {
                    let s = (a1 - a0) / (b0 - b1);
                    if s > 0.0 && s < length {
                        breaks.push(s);
                    }
                }
            }
        }
        breaks.sort_by(f64::total_cmp);
        breaks.dedup_by(|x, y| (*x - *y).abs() <= 1e-9 * length.max(1.0));
        if leg == 0 {
            push(&mut out, 0.0, 0.0, w[0], Vector3::zeros(), u * a);
        }
        let (mut t, mut v_prev) = (t0, 0.0);
        for k in 1..breaks.len() {
            let (sa, sb) = (breaks[k - 1], breaks[k]);
            let ds = sb - sa;
            let v_next = if k + 1 == breaks.len() {
                0.0
            } else {
                speed2(sb).sqrt()
            };
            if v_prev + v_next <= 0.0 {
                // A sliver between two rests (rounding): nothing to fly.
                continue;
            }
            // Constant acceleration over the piece: the mean speed is the ends' mean.
            let dt = 2.0 * ds / (v_prev + v_next);
            let acc = ((v_next * v_next - v_prev * v_prev) / (2.0 * ds)).clamp(-a, a);
            let steps = if acc.abs() > 1e-12 * a {
                (dt / RAMP_STEP_S).ceil().max(1.0) as usize
            } else {
                1
            };
            for j in 1..=steps {
                let (tau, s, v) = if j == steps {
                    (dt, sb, v_next)
                } else {
                    let tau = dt * j as f64 / steps as f64;
                    (
                        tau,
                        sa + v_prev * tau + 0.5 * acc * tau * tau,
                        v_prev + acc * tau,
                    )
                };
                let p = if k + 1 == breaks.len() && j == steps {
                    w[1]
                } else {
                    w[0] + u * s.clamp(0.0, length)
                };
                push(&mut out, t + tau, s0 + s, p, u * v, u * acc);
            }
            t += dt;
            v_prev = v_next;
        }
        t0 = t;
        s0 += length;
    }
    out
}

fn push(out: &mut Trajectory, t: f64, s: f64, p: Point3<f64>, v: Vector3<f64>, a: Vector3<f64>) {
    out.t_s.push(t);
    out.s_m.push(s);
    out.position.push(p);
    out.velocity.push(v);
    out.acceleration.push(a);
}

/// The arc length a trajectory has reached at time `t` (from 0), linear between samples.
pub(crate) fn arc_length_at(trajectory: &Trajectory, t: f64) -> f64 {
    let (ts, ss) = (&trajectory.t_s, &trajectory.s_m);
    let n = ts.len().min(ss.len());
    if n == 0 {
        return 0.0;
    }
    let hi = ts[..n].partition_point(|&x| x <= t);
    if hi == 0 {
        return ss[0];
    }
    if hi >= n {
        return ss[n - 1];
    }
    let w = (t - ts[hi - 1]) / (ts[hi] - ts[hi - 1]);
    ss[hi - 1] + (ss[hi] - ss[hi - 1]) * w
}

/// Adds `length_m` of not yet slowed arc length to `slowed_m`, taken backwards from `end_m`
/// (and, when the route's start is reached first, forwards from `end_m`), within `[0,
/// total_m]`; keeps the intervals sorted and disjoint. Returns whether any length was added.
pub(crate) fn slow_before(
    slowed_m: &mut Vec<[f64; 2]>,
    end_m: f64,
    length_m: f64,
    total_m: f64,
) -> bool {
    // Below this, what is left is rounding.
    let eps = 1e-9 * total_m.max(1.0);
    let mut left = length_m;
    let mut added = false;
    let mut hi = end_m.clamp(0.0, total_m);
    // Backwards from `end_m`, skipping the slowed intervals.
    while left > eps && hi > eps {
        if let Some(c) = slowed_m.iter().find(|c| c[0] < hi && hi <= c[1]) {
            hi = c[0];
            continue;
        }
        let floor = slowed_m
            .iter()
            .filter(|c| c[1] < hi)
            .map(|c| c[1])
            .fold(0.0, f64::max);
        let lo = (hi - left).max(floor);
        if hi - lo <= eps {
            break;
        }
        slowed_m.push([lo, hi]);
        left -= hi - lo;
        added = true;
        hi = lo;
    }
    // What is left, forwards from `end_m`.
    let mut lo = end_m.clamp(0.0, total_m);
    while left > eps && lo < total_m - eps {
        if let Some(c) = slowed_m.iter().find(|c| c[0] <= lo && lo < c[1]) {
            lo = c[1];
            continue;
        }
        let ceiling = slowed_m
            .iter()
            .filter(|c| c[0] > lo)
            .map(|c| c[0])
            .fold(total_m, f64::min);
        let hi = (lo + left).min(ceiling);
        if hi - lo <= eps {
            break;
        }
        slowed_m.push([lo, hi]);
        left -= hi - lo;
        added = true;
        lo = hi;
    }
    merge(slowed_m);
    added
}

/// Sorts the intervals and merges those that touch.
fn merge(intervals: &mut Vec<[f64; 2]>) {
    intervals.sort_by(|x, y| x[0].total_cmp(&y[0]));
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(intervals.len());
    for c in intervals.drain(..) {
        match out.last_mut() {
            Some(last) if c[0] <= last[1] => last[1] = last[1].max(c[1]),
            _ => out.push(c),
        }
    }
    *intervals = out;
}

#[cfg(test)]
mod tests;
