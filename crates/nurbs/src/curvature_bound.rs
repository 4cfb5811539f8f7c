//! Certified curvature bounds on one polynomial piece of a rational curve.
//!
//! On a knot span the homogeneous curve `H(t) = (A(t), w(t))` is a polynomial of the curve's
//! degree `p`, written here in Bernstein form on `t ∈ [0, 1]`. With `N = A′w − Aw′` the
//! rational curve `C = A / w` has `C′ = N / w²` and `C′ × C″ = (N × N′) / w⁴`, so
//!
//! `κ² = |C′ × C″|² / |C′|⁶ = P / Q`, with `P = |N × N′|² w⁴` and `Q = |N|⁶`,
//!
//! two polynomials of degree `12p − 6`. Where every Bernstein coefficient `Q_k` of `Q` is
//! positive, `P = Σ P_k B_k ≤ max_k (P_k / Q_k) · Σ Q_k B_k`, so `κ² ≤ max_k P_k / Q_k` over the
//! whole piece: a bound from the coefficients alone, with no sampling and no peak too narrow to
//! see. It converges to the true maximum like the square of the piece's width.
//!
//! Branch and bound tightens it: the sub-piece with the largest bound is halved until that
//! bound is within [`CURVATURE_TOLERANCE`] of the largest curvature evaluated on the curve.
//! Each sub-piece's polynomials are formed afresh: `H`, `H′` and `H″` of the whole piece are
//! re-expressed on the sub-piece (blossoms, convex combinations), translated to its first
//! point and scaled to unit weight, and `N`, `N′`, `P` and `Q` are multiplied out from those.
//! So the coefficients keep the sub-piece's own scale (subdividing `Q` of the whole piece would
//! leave a light-weight stretch, where `Q` is 10⁻³⁰ of a heavy corner's, below rounding), and
//! nothing is differenced at the sub-piece's scale (differencing its control points loses
//! precision like the square of its width). The bound pads `P` and `Q` by a rounding margin,
//! and the curvatures that steer the search are evaluated directly from `H`, `H′` and `H″`.
//!
//! Where `N` may vanish the curve may stop (a cusp; along a straight line `N × N′ = 0` there
//! and the quotient says nothing), so a sub-piece is only bounded once its `N` is provably
//! non-zero: `d · N` above [`STOP_FRACTION`] of its scale for the direction `d` of `N` at its
//! middle. A cusp is never bounded, and its bound is infinite.

use std::collections::BinaryHeap;

use crate::knots::MAX_DEGREE;

mod bernstein;

use bernstein::{Poly, at_half, product, sum_of_squares};

/// [`NurbsCurve::max_curvature_between`](crate::NurbsCurve::max_curvature_between) returns a
/// curvature bound at most this much (relative) above a curvature it evaluated on the curve.
pub const CURVATURE_TOLERANCE: f64 = 1e-6;

/// Absolute slack in 1/m added to [`CURVATURE_TOLERANCE`], so a straight piece (κ = 0 up to
/// rounding) is done at once: a radius of 10⁹ m.
const ABSOLUTE_TOLERANCE: f64 = 1e-9;

/// Halvings per search before the largest remaining bound is returned as it is (still an
/// upper bound, but not within the tolerance).
const MAX_SPLITS: usize = 1_000;

/// A sub-piece narrower than this (of the piece's parameter) is not halved further: its bound
/// stands.
const MIN_WIDTH: f64 = 1e-12;

/// `N` counts as vanishing on a sub-piece where its smallest coefficient along its middle
/// direction is below this fraction of its largest: a parametric speed that small is a stop up
/// to rounding, whatever sign the rounding gives it.
const STOP_FRACTION: f64 = 1e-12;

/// Relative rounding margin of a sub-piece's coefficients, against their largest: about 10⁴
/// times the unit roundoff, for the sums and products that form them. A fixed margin, not
/// interval arithmetic: the bound is certified up to rounding of that size.
const ROUNDING: f64 = 1e-12;

/// Coefficients of `P` and `Q` (degree `12p − 6`) at the largest degree.
const PQ_MAX: usize = 12 * MAX_DEGREE - 5;

/// Homogeneous Bézier control points `(w x, w y, w z, w)` of one piece, degree ≤ [`MAX_DEGREE`].
pub(crate) type Piece = [[f64; 4]; MAX_DEGREE + 1];

/// The homogeneous Bézier control points of knot span `span` of the curve with `homogeneous`
/// control points `(w x, w y, w z, w)`, `knots` and `degree`, restricted to `[a, b]`: the blossom
/// values `Q_k = H(a, …, a, b, …, b)` with `k` arguments `b` (de Boor's algorithm with one
/// argument per level), so that `H(a + (b − a) t) = Σ_k B_k(t) Q_k`.
pub(crate) fn bezier_piece(
    homogeneous: &[[f64; 4]],
    knots: &[f64],
    degree: usize,
    span: usize,
    (a, b): (f64, f64),
) -> Piece {
    let p = degree;
    let first = span - p;
    let mut piece = [[0.0; 4]; MAX_DEGREE + 1];
    for (k, q) in piece[..=p].iter_mut().enumerate() {
        let mut d = [[0.0; 4]; MAX_DEGREE + 1];
        d[..=p].copy_from_slice(&homogeneous[first..=span]);
        for r in 1..=p {
            let x = if r <= p - k { a } else { b };
            for j in (r..=p).rev() {
                let (lo, hi) = (knots[first + j], knots[first + j + p + 1 - r]);
                let alpha = (x - lo) / (hi - lo);
                d[j] = lerp(d[j - 1], d[j], alpha);
            }
        }
        *q = d[p];
    }
    piece
}

/// An upper bound on the curvature of the rational Bézier piece `q[..=degree]` (on `[0, 1]`)
/// over `[t0, t1]`, and a parameter `t` where the curvature comes within `tolerance` (relative,
/// plus 10⁻⁹ m⁻¹) of the bound: `(κ̄, t)`. The bound is that close to the true maximum unless
/// the search runs out of halvings ([`MAX_SPLITS`], [`MIN_WIDTH`]), which only a stop or a
/// near-stop of the curve makes it do; it is then the largest bound left, possibly infinite.
///
/// The piece is the whole knot span, however short `[t0, t1]`: its derivatives are formed once
/// at the span's scale, so a sliver beside a knot loses no precision. Infinite where the curve
/// stops (`C′ = 0`); NaN only for non-finite input.
#[cfg(test)]
pub(crate) fn max_curvature(
    q: &Piece,
    degree: usize,
    range: (f64, f64),
    tolerance: f64,
) -> (f64, f64) {
    max_curvature_above(q, degree, range, tolerance, f64::NEG_INFINITY)
}

/// As [`max_curvature`], but a search whose largest remaining bound falls to `floor` stops
/// there and returns that bound (so at most `floor`, and still an upper bound): where only
/// whether the piece exceeds `floor` matters, or a maximum over pieces already stands at
/// `floor`, the halvings that would tighten a bound below it are skipped. With `floor = −∞`
/// this is [`max_curvature`].
pub(crate) fn max_curvature_above(
    q: &Piece,
    degree: usize,
    (t0, t1): (f64, f64),
    tolerance: f64,
    floor: f64,
) -> (f64, f64) {
    let piece = Polynomials::new(q, degree);
    let mut best = (f64::NEG_INFINITY, t0);
    for t in [0.5 * (t0 + t1), t0, t1] {
        let k = piece.curvature_at(t);
        if k.is_nan() {
            return (f64::NAN, t);
        }
        if k > best.0 {
            best = (k, t);
        }
    }
    let target = |best: f64| best * (1.0 + tolerance) + ABSOLUTE_TOLERANCE;
    let mut open = BinaryHeap::with_capacity(16);
    open.push(Node::new(&piece, t0, t1, target(best.0)));
    let mut unresolved = f64::NEG_INFINITY;
    let mut splits = 0;
    while let Some(node) = open.pop() {
        if node.bound.is_nan() {
            return (f64::NAN, best.1);
        }
        if node.bound <= target(best.0).max(floor) {
            // The largest bound left is close enough, or cannot matter: done (it stays for
            // the result).
            open.push(node);
            break;
        }
        if splits == MAX_SPLITS || node.t1 - node.t0 < MIN_WIDTH {
            unresolved = unresolved.max(node.bound);
            if unresolved == f64::INFINITY {
                break;
            }
            continue;
        }
        splits += 1;
        let mid = 0.5 * (node.t0 + node.t1);
        for (t0, t1) in [(node.t0, mid), (mid, node.t1)] {
            let t = 0.5 * (t0 + t1);
            let k = piece.curvature_at(t);
            if k > best.0 {
                best = (k, t);
            }
            open.push(Node::new(&piece, t0, t1, target(best.0)));
        }
    }
    // Every sub-piece left is bounded by the heap's top (or was set aside in `unresolved`).
    let left = open.peek().map_or(f64::NEG_INFINITY, |top| top.bound);
    (left.max(unresolved).max(best.0), best.1)
}

/// A sub-piece `[t0, t1]` and the curvature bound over it.
struct Node {
    t0: f64,
    t1: f64,
    bound: f64,
}

impl Node {
    /// The sub-piece with its bound, which may stop short of the tightest once it is at most
    /// `enough`.
    fn new(piece: &Polynomials, t0: f64, t1: f64, enough: f64) -> Self {
        let bound = piece.bound(t0, t1, enough);
        // One NaN for all (x86 makes negative ones), sorting above every bound.
        let bound = if bound.is_nan() { f64::NAN } else { bound };
        Self { t0, t1, bound }
    }
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.bound.total_cmp(&other.bound).is_eq()
    }
}

impl Eq for Node {}

impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// By bound, for the search's max-heap.
impl Ord for Node {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.bound.total_cmp(&other.bound)
    }
}

/// The piece's homogeneous polynomial `H` and its first two derivatives, in Bernstein form on
/// the whole piece (derivatives with respect to its `t`), translated to its first point and
/// scaled to a largest weight of 1 (curvature changes under neither).
struct Polynomials {
    degree: usize,
    h: Piece,
    h1: Piece,
    h2: Piece,
}

impl Polynomials {
    fn new(q: &Piece, degree: usize) -> Self {
        let p = degree;
        let mut h = *q;
        let origin = [0, 1, 2].map(|c| h[0][c] / h[0][3]);
        let w_max = h[..=p].iter().map(|c| c[3]).fold(0.0, f64::max);
        for c in &mut h[..=p] {
            for k in 0..3 {
                c[k] = (c[k] - origin[k] * c[3]) / w_max;
            }
            c[3] /= w_max;
        }
        let mut h1 = [[0.0; 4]; MAX_DEGREE + 1];
        let mut h2 = [[0.0; 4]; MAX_DEGREE + 1];
        for k in 0..p {
            for c in 0..4 {
                h1[k][c] = p as f64 * (h[k + 1][c] - h[k][c]);
            }
        }
        for k in 0..p.saturating_sub(1) {
            for c in 0..4 {
                h2[k][c] = (p - 1) as f64 * (h1[k + 1][c] - h1[k][c]);
            }
        }
        Self { degree, h, h1, h2 }
    }

    /// The coefficient bound `√(max_k P_k / Q_k)` over `[t0, t1]`, each `P_k` raised and `Q_k`
    /// lowered by the rounding margin, or the quick convex-hull bound where that is smaller, at
    /// most `enough` (then the coefficient bound is not formed) or a lowered `Q_k` is not
    /// positive; infinite where `N` may vanish, NaN where a coefficient is.
    ///
    /// `H`, `H′` and `H″` are re-expressed on `[t0, t1]` (blossoms: convex combinations, so no
    /// precision is lost however narrow the interval), translated to `C(t0)`, and `N = A′w − Aw′`
    /// and `N′ = A″w − Aw″` formed from them: nothing is differenced at the sub-piece's scale.
    fn bound(&self, t0: f64, t1: f64, enough: f64) -> f64 {
        let p = self.degree;
        if p == 1 {
            // A straight segment, unless it stops.
            return if self.h1[0][..3].iter().any(|&v| v != 0.0) {
                0.0
            } else {
                f64::INFINITY
            };
        }
        // Buffers sized for the degree (the same arithmetic in either): zeroing and copying
        // buffers sized for `MAX_DEGREE` would cost the cubic more than its products.
        if p <= 3 {
            self.bound_sized::<4, 6, 12, { 12 * 3 - 5 }>(t0, t1, enough)
        } else {
            self.bound_sized::<{ MAX_DEGREE + 1 }, { 2 * MAX_DEGREE }, { 4 * MAX_DEGREE }, PQ_MAX>(
                t0, t1, enough,
            )
        }
    }

    /// [`bound`](Self::bound) for a degree of 2 or more with buffers of `C ≥ degree + 1`
    /// control points, `NL ≥ 2·degree` coefficients of `N`, `XL ≥ 4·degree` of `N × N′` and
    /// `PL ≥ 12·degree − 5` of `P` and `Q`.
    fn bound_sized<const C: usize, const NL: usize, const XL: usize, const PL: usize>(
        &self,
        t0: f64,
        t1: f64,
        enough: f64,
    ) -> f64 {
        let p = self.degree;
        debug_assert!(p >= 2 && p < C && 2 * p <= NL && 4 * p <= XL && 12 * p - 5 <= PL);
        let h = blossom::<C>(&self.h, p, t0, t1);
        let h1 = blossom::<C>(&self.h1, p - 1, t0, t1);
        let h2 = blossom::<C>(&self.h2, p - 2, t0, t1);
        let origin = [0, 1, 2].map(|c| h[0][c] / h[0][3]);
        let w_max = h[..=p].iter().map(|c| c[3]).fold(0.0, f64::max);
        let weight = |q: &[[f64; 4]; C]| q.map(|c| c[3] / w_max);
        let (w, w1, w2) = (weight(&h), weight(&h1), weight(&h2));
        let (w, w1, w2) = (&w[..=p], &w1[..p], &w2[..p - 1]);
        let n_len = 2 * p;
        let mut n = [[0.0; NL]; 3];
        let mut n_prime = [[0.0; NL]; 3];
        let mut scratch = [0.0; NL];
        for c in 0..3 {
            let coord = |q: &[[f64; 4]; C]| q.map(|v| (v[c] - origin[c] * v[3]) / w_max);
            let (a, a1, a2) = (coord(&h), coord(&h1), coord(&h2));
            let (a, a1, a2) = (&a[..=p], &a1[..p], &a2[..p - 1]);
            product::<NL>(a1, w, &mut n[c][..n_len]);
            product::<NL>(a, w1, &mut scratch[..n_len]);
            for (x, s) in n[c][..n_len].iter_mut().zip(&scratch) {
                *x -= s;
            }
            product::<NL>(a2, w, &mut n_prime[c][..n_len - 1]);
            product::<NL>(a, w2, &mut scratch[..n_len - 1]);
            for (x, s) in n_prime[c][..n_len - 1].iter_mut().zip(&scratch) {
                *x -= s;
            }
        }
        if n.iter().chain(&n_prime).flatten().any(|v| v.is_nan()) {
            return f64::NAN;
        }
        let (n_min, n_scale) = smallest_speed(&n, n_len);
        let Some(n_min) = n_min else {
            return f64::INFINITY;
        };
        // X = N × N′ (degree 4p − 3), then P = |X|² w⁴ and Q = (N · N)³.
        let x_len = 4 * p - 2;
        let mut x = [[0.0; XL]; 3];
        let mut term = [0.0; XL];
        for (c, xc) in x.iter_mut().enumerate() {
            let (i, j) = ((c + 1) % 3, (c + 2) % 3);
            product::<NL>(&n[i][..n_len], &n_prime[j][..n_len - 1], &mut xc[..x_len]);
            product::<NL>(&n[j][..n_len], &n_prime[i][..n_len - 1], &mut term[..x_len]);
            for (v, t) in xc[..x_len].iter_mut().zip(&term) {
                *v -= t;
            }
        }
        if x.iter().flatten().any(|v| v.is_nan()) {
            return f64::NAN;
        }
        // First the quick bound |X|_max w_max² / |N|_min³ (w ≤ 1 here), each factor from the
        // convex hull of its coefficients: of first order in the width, but enough wherever the
        // curvature stays well below what the search has already found.
        let np_scale = (0..n_len - 1)
            .map(|k| (0..3).map(|c| n_prime[c][k].powi(2)).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        let delta = ROUNDING * n_scale * np_scale;
        let x_max = (0..x_len)
            .map(|k| (0..3).map(|c| x[c][k].powi(2)).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
        // Positive: `smallest_speed` keeps N above rounding plus the stop fraction.
        let n_low = n_min - ROUNDING * n_scale;
        let quick = (x_max + delta) / n_low.powi(3);
        if quick <= enough {
            return quick;
        }
        let xx = sum_of_squares::<PL>(x.each_ref().map(|c| &c[..x_len]));
        let nn = sum_of_squares::<PL>(n.each_ref().map(|c| &c[..n_len]));
        let w_2 = Poly::<PL>::of_product(w, w);
        let big_p = xx.times(&w_2.times(&w_2));
        let big_q = nn.times(&nn).times(&nn);
        let (big_p, big_q) = (big_p.coefficients(), big_q.coefficients());
        if big_p.iter().chain(big_q).any(|v| v.is_nan()) {
            return f64::NAN;
        }
        // Rounding: X = N × N′ cancels where N and N′ line up, so its error δ scales with
        // |N| |N′|, not with X; P = |X|² w⁴ (w ≤ 1 here) then errs by up to 2 δ |X| + δ².
        let largest = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        let p_pad = 2.0 * delta * x_max + delta * delta;
        let q_pad = ROUNDING * largest(big_q);
        let mut worst = 0.0_f64;
        for (&pk, &qk) in big_p.iter().zip(big_q) {
            let den = qk - q_pad;
            if den.is_nan() || den <= 0.0 {
                return quick;
            }
            worst = worst.max((pk.max(0.0) + p_pad) / den);
        }
        worst.sqrt().min(quick)
    }
}

/// The Bernstein coefficients on `[t0, t1]` of the degree-`degree` polynomial with coefficients
/// `q` on `[0, 1]` (`degree < C`): blossom values `b(t0, …, t0, t1, …, t1)`.
fn blossom<const C: usize>(q: &Piece, degree: usize, t0: f64, t1: f64) -> [[f64; 4]; C] {
    let p = degree;
    let mut out = [[0.0; 4]; C];
    for (k, o) in out[..=p].iter_mut().enumerate() {
        let mut d = [[0.0; 4]; C];
        d[..=p].copy_from_slice(&q[..=p]);
        for r in 1..=p {
            let t = if r <= p - k { t0 } else { t1 };
            for j in 0..=p - r {
                d[j] = lerp(d[j], d[j + 1], t);
            }
        }
        *o = d[0];
    }
    out
}

impl Polynomials {
    /// `κ` at `t`, from `H(t)`, `H′(t)` and `H″(t)` and the quotient rule (as
    /// [`NurbsCurve::curvature`](crate::NurbsCurve::curvature) does from basis functions).
    fn curvature_at(&self, t: f64) -> f64 {
        let p = self.degree;
        let h = evaluate(&self.h, p, t);
        let h1 = evaluate(&self.h1, p - 1, t);
        let h2 = if p >= 2 {
            evaluate(&self.h2, p - 2, t)
        } else {
            [0.0; 4]
        };
        let w = h[3];
        let c0 = [0, 1, 2].map(|c| h[c] / w);
        let c1 = [0, 1, 2].map(|c| (h1[c] - h1[3] * c0[c]) / w);
        let c2 = [0, 1, 2].map(|c| (h2[c] - 2.0 * h1[3] * c1[c] - h2[3] * c0[c]) / w);
        let cross = [
            c1[1] * c2[2] - c1[2] * c2[1],
            c1[2] * c2[0] - c1[0] * c2[2],
            c1[0] * c2[1] - c1[1] * c2[0],
        ];
        let speed = (c1[0] * c1[0] + c1[1] * c1[1] + c1[2] * c1[2]).sqrt();
        if speed == 0.0 {
            return f64::INFINITY;
        }
        (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt() / speed.powi(3)
    }
}

/// `(1 − t) a + t b`, per component.
fn lerp(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    [0, 1, 2, 3].map(|c| (1.0 - t) * a[c] + t * b[c])
}

/// The degree-`degree` polynomial with Bernstein coefficients `q` at `t` (de Casteljau).
fn evaluate(q: &Piece, degree: usize, t: f64) -> [f64; 4] {
    // A cubic's work on four points, not on room for `MAX_DEGREE` (the same arithmetic).
    if degree < 4 {
        de_casteljau::<4>(q, degree, t)
    } else {
        de_casteljau::<{ MAX_DEGREE + 1 }>(q, degree, t)
    }
}

/// [`evaluate`] in a buffer of `C > degree` points.
fn de_casteljau<const C: usize>(q: &Piece, degree: usize, t: f64) -> [f64; 4] {
    let mut d = [[0.0; 4]; C];
    d[..=degree].copy_from_slice(&q[..=degree]);
    for r in 1..=degree {
        for j in 0..=degree - r {
            d[j] = lerp(d[j], d[j + 1], t);
        }
    }
    d[0]
}

/// A lower bound on `|N|` over the sub-piece, `None` where `N` may vanish: `d · N` for the
/// direction `d` of `N(½)` is at least its smallest coefficient, which must exceed
/// [`STOP_FRACTION`] plus [`ROUNDING`] of the largest coefficient's norm. Also that norm (`N`'s
/// scale).
fn smallest_speed<const NL: usize>(n: &[[f64; NL]; 3], n_len: usize) -> (Option<f64>, f64) {
    let mid = [0, 1, 2].map(|c| at_half::<NL>(&n[c][..n_len]));
    let norm = mid.iter().map(|v| v * v).sum::<f64>().sqrt();
    let scale = (0..n_len)
        .map(|k| (0..3).map(|c| n[c][k] * n[c][k]).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    if norm == 0.0 || norm.is_nan() {
        return (None, scale);
    }
    let smallest = (0..n_len)
        .map(|k| (0..3).map(|c| mid[c] * n[c][k]).sum::<f64>() / norm)
        .fold(f64::INFINITY, f64::min);
    let stopped = smallest.is_nan() || smallest <= (STOP_FRACTION + ROUNDING) * scale;
    (if stopped { None } else { Some(smallest) }, scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NurbsCurve;
    use nalgebra::Point3;
    use proptest::prelude::*;

    /// The piece as a one-span NURBS curve, whose curvature comes from basis-function
    /// derivatives and the quotient rule: an evaluation independent of the Bernstein algebra.
    fn as_curve(points: &[[f64; 3]], weights: &[f64]) -> (NurbsCurve, Piece) {
        let p = points.len() - 1;
        let mut knots = vec![0.0; p + 1];
        knots.extend(vec![1.0; p + 1]);
        let control = points
            .iter()
            .map(|c| Point3::new(c[0], c[1], c[2]))
            .collect();
        let curve = NurbsCurve::new(p, control, weights.to_vec(), knots).unwrap();
        let mut piece = [[0.0; 4]; MAX_DEGREE + 1];
        for (q, (c, &w)) in piece.iter_mut().zip(points.iter().zip(weights)) {
            *q = [c[0] * w, c[1] * w, c[2] * w, w];
        }
        (curve, piece)
    }

    /// The bound is never below the curvature anywhere on a dense grid, and the curve reaches
    /// it (to the tolerance) where the search says.
    fn check_bound(points: &[[f64; 3]], weights: &[f64]) {
        let (curve, piece) = as_curve(points, weights);
        let (bound, at) = max_curvature(&piece, points.len() - 1, (0.0, 1.0), CURVATURE_TOLERANCE);
        let dense = (0..=20_000)
            .map(|j| curve.curvature(f64::from(j) / 20_000.0).unwrap())
            .fold(0.0, f64::max);
        // (The absolute 1e-12 m⁻¹ is the reference's rounding on straight pieces, κ = 0.)
        assert!(
            bound >= dense * (1.0 - 1e-9) - 1e-12,
            "bound {bound} below dense {dense}"
        );
        let there = curve.curvature(at).unwrap();
        assert!(
            there * (1.0 + 1e-5) + 2.0 * ABSOLUTE_TOLERANCE >= bound,
            "curvature {there} at {at} against the bound {bound}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn bounds_random_rational_cubics(
            points in proptest::collection::vec(proptest::array::uniform3(-10.0f64..10.0), 4),
            log_w in proptest::collection::vec(-3.0f64..3.0, 4),
        ) {
            let weights: Vec<f64> = log_w.iter().map(|l| 10f64.powf(*l)).collect();
            check_bound(&points, &weights);
        }

        #[test]
        fn bounds_random_pieces_of_every_degree(
            degree in 1usize..=MAX_DEGREE,
            seed in proptest::collection::vec(proptest::array::uniform3(-5.0f64..5.0), MAX_DEGREE + 1),
            log_w in proptest::collection::vec(-1.0f64..1.0, MAX_DEGREE + 1),
        ) {
            let weights: Vec<f64> = log_w[..=degree].iter().map(|l| 10f64.powf(*l)).collect();
            check_bound(&seed[..=degree], &weights);
        }
    }

    /// A corner a heavy middle weight makes millimetres wide: its curvature spike is far
    /// narrower than any fixed sampling of the parameter, and the bound still holds it.
    #[test]
    fn bounds_a_needle_sharp_corner() {
        let points = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [2.0, 1.0, 0.5],
        ];
        let weights = [1.0, 1e5, 1e5, 1.0];
        check_bound(&points, &weights);
        let (curve, piece) = as_curve(&points, &weights);
        let (bound, _) = max_curvature(&piece, 3, (0.0, 1.0), CURVATURE_TOLERANCE);
        let coarse = (0..=64)
            .map(|j| curve.curvature(f64::from(j) / 64.0).unwrap())
            .fold(0.0, f64::max);
        assert!(
            bound > 100.0 * coarse,
            "{bound} against 65 samples' {coarse}"
        );
    }

    /// Out along a line and straight back: the curvature formula is 0 everywhere, but the
    /// curve stops and turns at the far end, so the bound is infinite.
    #[test]
    fn a_turn_back_along_a_line_is_unbounded() {
        let (_, piece) = as_curve(&[[0.0; 3], [3.0, 1.0, 2.0], [0.0; 3]], &[1.0; 3]);
        assert!(
            max_curvature(&piece, 2, (0.0, 1.0), CURVATURE_TOLERANCE)
                .0
                .is_infinite()
        );
    }

    /// The same turn back with unequal end weights: the stop is at no dyadic parameter, so no
    /// midpoint sample lands on it, and only the test that `N` stays away from zero (which
    /// no sub-piece around the stop passes) makes the bound infinite.
    #[test]
    fn a_turn_back_off_the_sample_points_is_unbounded() {
        let (curve, piece) = as_curve(&[[0.0; 3], [3.0, 1.0, 2.0], [0.0; 3]], &[1.0, 1.0, 3.0]);
        // Where it stops: C′ = 0 at t = 1 / (1 + √3) for these weights (≈ 0.366).
        let stop = 1.0 / (1.0 + 3.0_f64.sqrt());
        assert!(curve.derivatives(stop, 1).unwrap()[1].norm() < 1e-9);
        assert!(
            max_curvature(&piece, 2, (0.0, 1.0), CURVATURE_TOLERANCE)
                .0
                .is_infinite()
        );
        // A part of the piece away from the stop is bounded (straight: about zero).
        let (away, _) = max_curvature(&piece, 2, (0.6, 0.9), CURVATURE_TOLERANCE);
        assert!(away < 1e-6, "{away}");
    }

    /// A straight piece is certified at once, with a bound of (almost) zero.
    #[test]
    fn a_straight_piece_has_a_zero_bound() {
        let (_, piece) = as_curve(
            &[[0.0; 3], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]],
            &[1.0, 2.0, 1.0],
        );
        let (bound, _) = max_curvature(&piece, 2, (0.0, 1.0), CURVATURE_TOLERANCE);
        assert!(bound <= 2.0 * ABSOLUTE_TOLERANCE, "{bound}");
    }
}
