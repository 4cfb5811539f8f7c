//! Exact distances between points, segments and axis-aligned boxes: the piecewise-quadratic
//! squared distance along a segment, its minimum and its first contact with a radius.

/// Squared Euclidean distance from `p` to the closed box `[lo, hi]` (0 inside).
#[inline]
pub(super) fn box_distance_sq(p: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let e = (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0);
        d2 += e * e;
    }
    d2
}

/// The first parameter `t ∈ [0, 1]` at which the point `a + t·d` comes within
/// `sqrt(reach_sq)` of the box `[lo, hi]`, exactly.
///
/// The squared point–box distance `f(t) = Σ_k e_k(t)²`, with `e_k` the excess of coordinate k
/// outside `[lo_k, hi_k]`, is convex and piecewise quadratic in t; the pieces end where the point
/// crosses a face plane (at most 6 breakpoints). On each piece the axes outside the slab are
/// fixed, so `f(t0 + s) = A s² + B s + C`, and the entry time is the smaller root of
/// `f = reach²` (computed in the cancellation-free form `2c / (−B + √disc)`).
pub(super) fn first_contact(
    a: &[f64; 3],
    d: &[f64; 3],
    lo: &[f64; 3],
    hi: &[f64; 3],
    reach_sq: f64,
) -> Option<f64> {
    let (ts, n) = face_crossings(a, d, lo, hi);
    for w in 0..n - 1 {
        let (t0, t1) = (ts[w], ts[w + 1]);
        let (qa, qb, qc) = piece_quadratic(a, d, lo, hi, t0, t1);
        let c = qc - reach_sq;
        if c <= 0.0 {
            return Some(t0);
        }
        if qb >= 0.0 || qa == 0.0 {
            // Not approaching on this piece; by convexity, f stays above reach² here.
            continue;
        }
        let disc = qb * qb - 4.0 * qa * c;
        if disc < 0.0 {
            continue;
        }
        let s = 2.0 * c / (-qb + disc.sqrt());
        if t0 + s <= t1 {
            return Some(t0 + s);
        }
    }
    let end = [a[0] + d[0], a[1] + d[1], a[2] + d[2]];
    (box_distance_sq(&end, lo, hi) <= reach_sq).then_some(1.0)
}

/// The breakpoints of the point–box distance along the segment `a + t·d`, `t ∈ [0, 1]`: 0, the
/// parameters where the point crosses a face plane, and 1, sorted; returns them and their count.
fn face_crossings(a: &[f64; 3], d: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> ([f64; 8], usize) {
    let mut ts = [0.0_f64; 8];
    let mut n = 1; // ts[0] = 0
    for k in 0..3 {
        if d[k] != 0.0 {
            for plane in [lo[k], hi[k]] {
                let t = (plane - a[k]) / d[k];
                if t > 0.0 && t < 1.0 {
                    ts[n] = t;
                    n += 1;
                }
            }
        }
    }
    ts[n] = 1.0;
    n += 1;
    ts[..n].sort_unstable_by(f64::total_cmp);
    (ts, n)
}

/// The squared distance on the piece `[t0, t1]` of the segment `a + t·d` (no face plane crossed
/// inside it) as `f(t0 + s) = A s² + B s + C`: the axes outside the box's slab at the piece's
/// middle contribute, the others are 0.
fn piece_quadratic(
    a: &[f64; 3],
    d: &[f64; 3],
    lo: &[f64; 3],
    hi: &[f64; 3],
    t0: f64,
    t1: f64,
) -> (f64, f64, f64) {
    let tm = 0.5 * (t0 + t1);
    let (mut qa, mut qb, mut qc) = (0.0, 0.0, 0.0);
    for k in 0..3 {
        let pm = a[k] + tm * d[k];
        let p0 = a[k] + t0 * d[k];
        let (e0, de) = if pm < lo[k] {
            (lo[k] - p0, -d[k])
        } else if pm > hi[k] {
            (p0 - hi[k], d[k])
        } else {
            continue;
        };
        let e0 = e0.max(0.0);
        qa += de * de;
        qb += 2.0 * e0 * de;
        qc += e0 * e0;
    }
    (qa, qb, qc)
}

/// The minimum squared distance from the segment `a + t·d`, `t ∈ [0, 1]`, to the closed box
/// `[lo, hi]`, and the first `t` where it is attained, exactly (to rounding).
///
/// The squared distance is convex and piecewise quadratic in `t` (see [`first_contact`]); on
/// each piece its minimum is at the vertex of the parabola clamped into the piece, and the
/// smallest of those is the global minimum. The distance is evaluated at the minimiser's point
/// itself, so it agrees with the point–box distance there.
pub(super) fn segment_box_distance_sq(
    a: &[f64; 3],
    d: &[f64; 3],
    lo: &[f64; 3],
    hi: &[f64; 3],
) -> (f64, f64) {
    let (ts, n) = face_crossings(a, d, lo, hi);
    // The ends as candidates too, so a minimum at a sample is exactly the sample's distance.
    let mut best = (box_distance_sq(a, lo, hi), 0.0);
    let end = [a[0] + d[0], a[1] + d[1], a[2] + d[2]];
    let end_d2 = box_distance_sq(&end, lo, hi);
    for w in 0..n - 1 {
        let (t0, t1) = (ts[w], ts[w + 1]);
        let (qa, qb, _) = piece_quadratic(a, d, lo, hi, t0, t1);
        let s = if qa > 0.0 {
            (-qb / (2.0 * qa)).clamp(0.0, t1 - t0)
        } else if qb < 0.0 {
            t1 - t0
        } else {
            0.0
        };
        let t = (t0 + s).min(1.0);
        let p = [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]];
        let d2 = box_distance_sq(&p, lo, hi);
        if d2 < best.0 {
            best = (d2, t);
        }
        if d2 == 0.0 {
            break;
        }
    }
    if end_d2 < best.0 {
        best = (end_d2, 1.0);
    }
    best
}
