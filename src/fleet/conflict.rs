//! Exact conflict intervals between two flights' tracks.
//!
//! Both tracks are linear in time between their samples, so on every interval between two
//! consecutive sample times of either track the relative position is linear in time: the
//! squared horizontal distance is a quadratic and the vertical distance the absolute value of a
//! linear function. Solving both inequalities on every interval gives the conflict set exactly,
//! with no sampling step: a "no conflict" answer is a proof for the tracks. The minima are
//! enlarged by both flights' [`Flight::deviation_m`], so the proof carries over to the certified
//! references themselves.

use std::ops::ControlFlow;

use nalgebra::{Point3, Vector3};

use super::flight::{Flight, Rest, Separation, interpolate};

/// Relative slack on the enlarged minima, so that rounding in the root solving can only report
/// a conflict that is not there, never miss one.
const ROUNDING_SLACK: f64 = 1e-9;

/// What a conflict involves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConflictKind {
    /// Both vehicles are in the air (or hovering at an end).
    Air,
    /// At the closest approach one of them stands on its landing pad ([`Rest::Pad`]).
    Pad,
}

/// The closest approach within one conflict interval: the instant of least horizontal
/// distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestApproach {
    /// Absolute time, s.
    pub t_s: f64,
    /// Where the first flight's track is then.
    pub a: Point3<f64>,
    /// Where the second flight's track is then.
    pub b: Point3<f64>,
    /// Horizontal distance between the two, m.
    pub horizontal_m: f64,
    /// Vertical distance between the two, m.
    pub vertical_m: f64,
}

/// One maximal time interval during which two flights are closer than the separation minimum
/// (enlarged by their deviations) both horizontally and vertically.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConflictInterval {
    /// Start, s (absolute).
    pub start_s: f64,
    /// End, s (absolute).
    pub end_s: f64,
    /// Whether a pad is involved.
    pub kind: ConflictKind,
    /// The closest approach inside the interval.
    pub closest: ClosestApproach,
}

/// The enlarged minima two flights' tracks must keep: the separation plus both deviation
/// bounds, plus the rounding slack.
pub(crate) fn limits(a: &Flight, b: &Flight, sep: &Separation) -> (f64, f64) {
    let grow = a.deviation_m() + b.deviation_m();
    (
        (sep.horizontal_m + grow) * (1.0 + ROUNDING_SLACK),
        (sep.vertical_m + grow) * (1.0 + ROUNDING_SLACK),
    )
}

/// Every interval during which `a` and `b` are in conflict, in time order.
///
/// Conflict means horizontal distance below `sep.horizontal_m` and vertical distance below
/// `sep.vertical_m`, both enlarged by `a.deviation_m() + b.deviation_m()`, while both vehicles
/// are in the airspace ([`Flight::window_s`]). An empty answer proves that the two references
/// keep the separation at every instant (see the [module documentation](crate::fleet)).
pub fn conflicts(a: &Flight, b: &Flight, sep: &Separation) -> Vec<ConflictInterval> {
    let (h, v) = limits(a, b, sep);
    let (ta, pa) = a.track();
    let (tb, pb) = b.track();
    let mut out: Vec<ConflictInterval> = Vec::new();
    let _: ControlFlow<()> = sweep(ta, pa, tb, pb, h, v, |t0, t1, closest| {
        let kind = kind_at(a, b, closest.t_s);
        match out.last_mut() {
            Some(last) if last.end_s >= t0 => {
                last.end_s = t1;
                if closest.horizontal_m < last.closest.horizontal_m {
                    last.closest = closest;
                    last.kind = kind;
                }
            }
            _ => out.push(ConflictInterval {
                start_s: t0,
                end_s: t1,
                kind,
                closest,
            }),
        }
        ControlFlow::Continue(())
    });
    out
}

/// The first conflict between `a` and `b` (its first interval piece, not merged with what
/// follows), or `None` when they are separated: [`conflicts`] with an early exit.
pub fn first_conflict(a: &Flight, b: &Flight, sep: &Separation) -> Option<ConflictInterval> {
    let (h, v) = limits(a, b, sep);
    let (ta, pa) = a.track();
    let (tb, pb) = b.track();
    match sweep(ta, pa, tb, pb, h, v, |t0, t1, closest| {
        ControlFlow::Break(ConflictInterval {
            start_s: t0,
            end_s: t1,
            kind: kind_at(a, b, closest.t_s),
            closest,
        })
    }) {
        ControlFlow::Break(c) => Some(c),
        ControlFlow::Continue(()) => None,
    }
}

fn kind_at(a: &Flight, b: &Flight, t: f64) -> ConflictKind {
    let on_pad = |f: &Flight| f.rest() == Rest::Pad && f.is_resting(t);
    if on_pad(a) || on_pad(b) {
        ConflictKind::Pad
    } else {
        ConflictKind::Air
    }
}

/// Walks the common time window of two linear-in-time tracks interval by interval and calls
/// `found(start, end, closest)` for every interval piece where the horizontal distance is below
/// `h` and the vertical below `v`. Exact up to rounding.
#[expect(
    clippy::float_cmp,
    reason = "the next event time is one of the two sample times, compared exactly to know which"
)]
pub(crate) fn sweep<B>(
    ta: &[f64],
    pa: &[Point3<f64>],
    tb: &[f64],
    pb: &[Point3<f64>],
    h: f64,
    v: f64,
    mut found: impl FnMut(f64, f64, ClosestApproach) -> ControlFlow<B>,
) -> ControlFlow<B> {
    let start = ta[0].max(tb[0]);
    let end = ta[ta.len() - 1].min(tb[tb.len() - 1]);
    if start >= end || start.is_nan() || end.is_nan() {
        // Touching windows share one instant at most: check it.
        if start == end {
            let (a, b) = (interpolate(ta, pa, start), interpolate(tb, pb, start));
            let d = b - a;
            let (dh, dv) = (d.xy().norm(), d.z.abs());
            if dh < h && dv < v {
                return found(start, end, closest(start, a, b));
            }
        }
        return ControlFlow::Continue(());
    }
    // Next sample strictly after `start` on each track.
    let mut ia = ta.partition_point(|&t| t <= start);
    let mut ib = tb.partition_point(|&t| t <= start);
    let mut t0 = start;
    let mut a0 = interpolate(ta, pa, t0);
    let mut b0 = interpolate(tb, pb, t0);
    while t0 < end {
        let na = ta.get(ia).copied().unwrap_or(f64::INFINITY);
        let nb = tb.get(ib).copied().unwrap_or(f64::INFINITY);
        let t1 = na.min(nb).min(end);
        let a1 = if t1 == na {
            pa[ia]
        } else {
            within(ta, pa, ia, t1)
        };
        let b1 = if t1 == nb {
            pb[ib]
        } else {
            within(tb, pb, ib, t1)
        };
        if let Some((u0, u1, uc)) = piece(b0 - a0, b1 - b0 - (a1 - a0), h, v) {
            let span = t1 - t0;
            let at = |u: f64| t0 + span * u;
            let tc = at(uc);
            let ac = a0 + (a1 - a0) * uc;
            let bc = b0 + (b1 - b0) * uc;
            found(at(u0), at(u1), closest(tc, ac, bc))?;
        }
        if t1 == na {
            ia += 1;
        }
        if t1 == nb {
            ib += 1;
        }
        t0 = t1;
        a0 = a1;
        b0 = b1;
    }
    ControlFlow::Continue(())
}

/// The track at `t`, which lies in `[t_s[i − 1], t_s[i])` (`1 ≤ i < len`).
fn within(t_s: &[f64], position: &[Point3<f64>], i: usize, t: f64) -> Point3<f64> {
    let span = t_s[i] - t_s[i - 1];
    let w = if span > 0.0 {
        (t - t_s[i - 1]) / span
    } else {
        1.0
    };
    position[i - 1] + (position[i] - position[i - 1]) * w
}

fn closest(t_s: f64, a: Point3<f64>, b: Point3<f64>) -> ClosestApproach {
    let d = b - a;
    ClosestApproach {
        t_s,
        a,
        b,
        horizontal_m: d.xy().norm(),
        vertical_m: d.z.abs(),
    }
}

/// On `u ∈ [0, 1]` with relative position `d(u) = d0 + e·u`: the sub-interval where
/// `‖d_xy‖ < h` and `|d_z| < v`, and the `u` of least horizontal distance inside it; `None`
/// when they never hold together.
fn piece(d0: Vector3<f64>, e: Vector3<f64>, h: f64, v: f64) -> Option<(f64, f64, f64)> {
    // Vertical: |d0z + ez·u| < v.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    if e.z == 0.0 {
        if d0.z.abs() >= v {
            return None;
        }
    } else {
        let (r1, r2) = ((-v - d0.z) / e.z, (v - d0.z) / e.z);
        lo = lo.max(r1.min(r2));
        hi = hi.min(r1.max(r2));
    }
    if lo > hi {
        return None;
    }
    // Horizontal: qa·u² + 2·qb·u + qc < 0.
    let qa = e.x * e.x + e.y * e.y;
    let qb = d0.x * e.x + d0.y * e.y;
    let qc = d0.x * d0.x + d0.y * d0.y - h * h;
    if qa == 0.0 {
        if qc >= 0.0 {
            return None;
        }
    } else {
        let disc = qb * qb - qa * qc;
        if disc <= 0.0 {
            return None;
        }
        let root = disc.sqrt();
        // Stable roots of the quadratic.
        let (r1, r2) = if qb >= 0.0 {
            let q = -(qb + root);
            (q / qa, qc / q)
        } else {
            let q = -qb + root;
            (qc / q, q / qa)
        };
        lo = lo.max(r1.min(r2));
        hi = hi.min(r1.max(r2));
    }
    if lo > hi {
        return None;
    }
    let vertex = if qa > 0.0 { -qb / qa } else { lo };
    Some((lo, hi, vertex.clamp(lo, hi)))
}
