//! [`NurbsCurve`]: a validated, clamped NURBS curve in 3D with evaluation, derivatives,
//! curvature and arc length.

use nalgebra::{Point3, Vector3};

use std::sync::OnceLock;

use crate::curvature_bound;
use crate::knots::{
    MAX_DEGREE, basis_and_derivatives, basis_funs, check_degree_and_count, check_finite_points,
    find_span,
};
use crate::{NurbsError, Result};

/// The highest derivative order [`NurbsCurve::derivatives`] computes (curvature needs 2).
pub const MAX_DERIVATIVE_ORDER: usize = 2;

/// The relative tolerance of [`NurbsCurve::arc_length`] and friends: each adaptive
/// Gauss–Legendre panel is accepted when refining it changes it by less than this fraction,
/// and because the integrand `|C'(u)|` is non-negative the total obeys the same bound.
pub const ARC_LENGTH_TOLERANCE: f64 = 1e-9;

/// Most samples [`NurbsCurve::parameters_by_arc_length`] and
/// [`NurbsCurve::sample_by_arc_length`] return (2^26, 1.5 GiB of points): a guard against absurd
/// counts, which would otherwise abort the process on allocation.
pub const MAX_ARC_LENGTH_SAMPLES: usize = 1 << 26;

/// Recursion limit of the adaptive quadrature: 2⁻⁴⁰ of a knot span is far below `f64` resolution
/// of any parameter that matters, and it bounds the work at a cusp.
const MAX_QUADRATURE_DEPTH: u32 = 40;

/// A non-uniform rational B-spline curve in 3D (Eq. 6 of the paper; Piegl & Tiller Eq. 4.1):
/// `C(u) = Σ N_{i,p}(u) w_i P_i / Σ N_{i,p}(u) w_i` for `u` in [`domain`](Self::domain).
///
/// Always valid by construction ([`new`](Self::new)): degree `p` in `1..=MAX_DEGREE`, `n ≥ p + 1`
/// finite control points, positive finite weights, `n + p + 1` finite non-decreasing knots,
/// clamped at both ends (so the curve starts at the first control point and ends at the last),
/// interior knots of multiplicity at most `p`, and a non-empty domain.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use dastar_nurbs::NurbsCurve;
/// use nalgebra::Point3;
///
/// // A quarter circle of radius 2 as a rational quadratic.
/// let curve = NurbsCurve::new(
///     2,
///     vec![Point3::new(2.0, 0.0, 0.0), Point3::new(2.0, 2.0, 0.0), Point3::new(0.0, 2.0, 0.0)],
///     vec![1.0, std::f64::consts::FRAC_1_SQRT_2, 1.0],
///     vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
/// )?;
/// assert_relative_eq!(curve.point(0.0)?, Point3::new(2.0, 0.0, 0.0));
/// assert_relative_eq!(curve.point(0.5)?.coords.norm(), 2.0, epsilon = 1e-12);
/// assert_relative_eq!(curve.curvature(0.3)?, 0.5, epsilon = 1e-12);
/// assert_relative_eq!(curve.arc_length(), std::f64::consts::PI, epsilon = 1e-9);
/// # Ok::<(), dastar_nurbs::NurbsError>(())
/// ```
#[derive(Debug, Clone)]
pub struct NurbsCurve {
    degree: usize,
    control_points: Vec<Point3<f64>>,
    weights: Vec<f64>,
    knots: Vec<f64>,
    /// Homogeneous control points `P^w_i = (w_i x_i, w_i y_i, w_i z_i, w_i)` (Piegl & Tiller
    /// Eq. 4.2), precomputed so evaluation is one weighted sum of flat arrays.
    homogeneous: Vec<[f64; 4]>,
    /// Quadrature panels with cumulative arc length, built on the first arc-length query.
    arc: OnceLock<ArcTable>,
}

/// Two curves are equal when their degree, control points, weights and knots are.
impl PartialEq for NurbsCurve {
    fn eq(&self, other: &Self) -> bool {
        self.degree == other.degree
            && self.control_points == other.control_points
            && self.weights == other.weights
            && self.knots == other.knots
    }
}

impl NurbsCurve {
    /// A curve from its degree, control points, weights and knots, validated in this order:
    /// degree, control point count, weight and knot counts, finiteness, weights, knot order,
    /// domain, clamping, interior multiplicities.
    ///
    /// # Errors
    /// [`NurbsError::InvalidDegree`] (0 or above [`MAX_DEGREE`]),
    /// [`NurbsError::TooFewControlPoints`], [`NurbsError::LengthMismatch`] (weights),
    /// [`NurbsError::KnotCount`], [`NurbsError::NonFinite`] (control point, weight or knot),
    /// [`NurbsError::NonPositiveWeight`], [`NurbsError::KnotsNotNondecreasing`],
    /// [`NurbsError::DegenerateDomain`], [`NurbsError::NotClamped`],
    /// [`NurbsError::KnotMultiplicity`].
    #[expect(
        clippy::float_cmp,
        reason = "knot multiplicity is exact equality of knot values"
    )]
    pub fn new(
        degree: usize,
        control_points: Vec<Point3<f64>>,
        weights: Vec<f64>,
        knots: Vec<f64>,
    ) -> Result<Self> {
        let count = control_points.len();
        check_degree_and_count(count, degree)?;
        if weights.len() != count {
            return Err(NurbsError::LengthMismatch {
                what: "weights (one per control point)",
                expected: count,
                actual: weights.len(),
            });
        }
        if knots.len() != count + degree + 1 {
            return Err(NurbsError::KnotCount {
                expected: count + degree + 1,
                actual: knots.len(),
            });
        }
        check_finite_points(&control_points, "control point")?;
        if let Some(index) = weights.iter().position(|w| !w.is_finite()) {
            return Err(NurbsError::NonFinite {
                what: "weight",
                index,
            });
        }
        if let Some(index) = weights.iter().position(|&w| w <= 0.0) {
            return Err(NurbsError::NonPositiveWeight {
                index,
                value: weights[index],
            });
        }
        if let Some(index) = knots.iter().position(|k| !k.is_finite()) {
            return Err(NurbsError::NonFinite {
                what: "knot",
                index,
            });
        }
        if let Some(k) = knots.windows(2).position(|w| w[1] < w[0]) {
            return Err(NurbsError::KnotsNotNondecreasing {
                index: k + 1,
                previous: knots[k],
                value: knots[k + 1],
            });
        }
        let (min, max) = (knots[0], knots[knots.len() - 1]);
        if min >= max {
            return Err(NurbsError::DegenerateDomain { min, max });
        }
        let start = knots.iter().take_while(|&&k| k == min).count();
        if start != degree + 1 {
            return Err(NurbsError::NotClamped {
                end: "start",
                multiplicity: start,
                required: degree + 1,
            });
        }
        let end = knots.iter().rev().take_while(|&&k| k == max).count();
        if end != degree + 1 {
            return Err(NurbsError::NotClamped {
                end: "end",
                multiplicity: end,
                required: degree + 1,
            });
        }
        let interior = &knots[degree + 1..count];
        let mut i = 0;
        while i < interior.len() {
            let multiplicity = interior[i..]
                .iter()
                .take_while(|&&k| k == interior[i])
                .count();
            if multiplicity > degree {
                return Err(NurbsError::KnotMultiplicity {
                    index: degree + 1 + i,
                    value: interior[i],
                    multiplicity,
                    degree,
                });
            }
            i += multiplicity;
        }
        let homogeneous = control_points
            .iter()
            .zip(&weights)
            .map(|(p, &w)| [w * p.x, w * p.y, w * p.z, w])
            .collect();
        Ok(Self {
            degree,
            control_points,
            weights,
            knots,
            homogeneous,
            arc: OnceLock::new(),
        })
    }

    /// The degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The control points `P_0 … P_n`.
    pub fn control_points(&self) -> &[Point3<f64>] {
        &self.control_points
    }

    /// The weights `w_0 … w_n`, one per control point.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The knot vector (`n + p + 1` values, clamped).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The parameter domain `(first knot, last knot)`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[0], self.knots[self.knots.len() - 1])
    }

    /// Fails unless `min ≤ u ≤ max` (NaN fails too).
    #[inline]
    fn check_parameter(&self, u: f64) -> Result<()> {
        let (min, max) = self.domain();
        if min <= u && u <= max {
            Ok(())
        } else {
            Err(NurbsError::ParameterOutsideDomain { u, min, max })
        }
    }

    /// The span of `u`, reusing `hint` when it still holds (sorted batches hit it almost always).
    #[inline]
    fn span_with_hint(&self, u: f64, hint: usize) -> usize {
        let k = &self.knots;
        let n = self.control_points.len() - 1;
        if hint >= self.degree && hint <= n && k[hint] <= u && (u < k[hint + 1] || hint == n) {
            hint
        } else {
            find_span(k, self.degree, self.control_points.len(), u)
        }
    }

    /// `C(u)` in a known span (Piegl & Tiller A4.1).
    #[inline]
    fn point_in_span(&self, span: usize, u: f64) -> Point3<f64> {
        let p = self.degree;
        let mut n = [0.0; MAX_DEGREE + 1];
        basis_funs(&self.knots, p, span, u, &mut n);
        let mut acc = [0.0; 4];
        for (j, &nj) in n[..=p].iter().enumerate() {
            let pw = &self.homogeneous[span - p + j];
            acc[0] += nj * pw[0];
            acc[1] += nj * pw[1];
            acc[2] += nj * pw[2];
            acc[3] += nj * pw[3];
        }
        // acc[3] > 0: positive weights, non-negative basis summing to one.
        Point3::new(acc[0] / acc[3], acc[1] / acc[3], acc[2] / acc[3])
    }

    /// `[C(u), C'(u), C''(u)]` (entries above `order` zero) in a known span: derivatives of the
    /// homogeneous curve `A(u) = Σ N w P`, `w(u) = Σ N w` (Piegl & Tiller A3.2), then the
    /// rational quotient rule (A4.2, Eq. 4.8).
    #[inline]
    fn derivatives_in_span(&self, span: usize, u: f64, order: usize) -> [Vector3<f64>; 3] {
        let p = self.degree;
        let mut ders = [[0.0; MAX_DEGREE + 1]; 3];
        basis_and_derivatives(&self.knots, p, span, u, order, &mut ders);
        // a[k] = A^(k)(u) (weighted point), w[k] = w^(k)(u).
        let mut a = [Vector3::zeros(); 3];
        let mut w = [0.0; 3];
        for (k, row) in ders.iter().enumerate().take(order + 1) {
            for (&d, pw) in row[..=p].iter().zip(&self.homogeneous[span - p..=span]) {
                a[k] += d * Vector3::new(pw[0], pw[1], pw[2]);
                w[k] += d * pw[3];
            }
        }
        let mut c = [Vector3::zeros(); 3];
        c[0] = a[0] / w[0];
        if order >= 1 {
            c[1] = (a[1] - w[1] * c[0]) / w[0];
        }
        if order >= 2 {
            c[2] = (a[2] - 2.0 * w[1] * c[1] - w[2] * c[0]) / w[0];
        }
        c
    }

    /// The point `C(u)`.
    ///
    /// # Errors
    /// [`NurbsError::ParameterOutsideDomain`] unless `u` lies in [`domain`](Self::domain)
    /// (parameters are never clamped silently: a parameter outside is a caller's bug).
    pub fn point(&self, u: f64) -> Result<Point3<f64>> {
        self.check_parameter(u)?;
        let span = find_span(&self.knots, self.degree, self.control_points.len(), u);
        Ok(self.point_in_span(span, u))
    }

    /// `[C(u), C'(u), C''(u)]` up to `order` (0, 1 or 2); index `k` holds the `k`-th derivative
    /// with respect to `u`, index 0 the point as a vector from the origin, entries above `order`
    /// are zero.
    ///
    /// # Errors
    /// [`NurbsError::DerivativeOrder`] for `order > 2`; [`NurbsError::ParameterOutsideDomain`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_nurbs::NurbsCurve;
    /// use nalgebra::{Point3, Vector3};
    ///
    /// // A straight line from (0,0,0) to (3,0,0) over u in [0, 1]: C' = (3,0,0), C'' = 0.
    /// let line = NurbsCurve::new(
    ///     1,
    ///     vec![Point3::origin(), Point3::new(3.0, 0.0, 0.0)],
    ///     vec![1.0, 1.0],
    ///     vec![0.0, 0.0, 1.0, 1.0],
    /// )?;
    /// let [c, d1, d2] = line.derivatives(0.5, 2)?;
    /// assert_relative_eq!(c, Vector3::new(1.5, 0.0, 0.0));
    /// assert_relative_eq!(d1, Vector3::new(3.0, 0.0, 0.0));
    /// assert_relative_eq!(d2, Vector3::zeros());
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn derivatives(&self, u: f64, order: usize) -> Result<[Vector3<f64>; 3]> {
        if order > MAX_DERIVATIVE_ORDER {
            return Err(NurbsError::DerivativeOrder {
                order,
                max: MAX_DERIVATIVE_ORDER,
            });
        }
        self.check_parameter(u)?;
        let span = find_span(&self.knots, self.degree, self.control_points.len(), u);
        Ok(self.derivatives_in_span(span, u, order))
    }

    /// Curvature `κ(u) = |C' × C''| / |C'|³` in 1/m. Where the curve stops (`C'(u) = 0`, a cusp)
    /// the curvature is reported as `f64::INFINITY`: the conservative value for a speed limit
    /// `v ≤ √(a_max / κ)`.
    ///
    /// # Errors
    /// [`NurbsError::ParameterOutsideDomain`].
    pub fn curvature(&self, u: f64) -> Result<f64> {
        self.check_parameter(u)?;
        let span = find_span(&self.knots, self.degree, self.control_points.len(), u);
        Ok(curvature_of(&self.derivatives_in_span(span, u, 2)))
    }

    /// Fails on the first parameter outside the domain, and unless `out.len() == params.len()`.
    fn check_batch(&self, params: &[f64], out_len: usize) -> Result<()> {
        if out_len != params.len() {
            return Err(NurbsError::LengthMismatch {
                what: "output buffer (one entry per parameter)",
                expected: params.len(),
                actual: out_len,
            });
        }
        let (min, max) = self.domain();
        match params.iter().find(|&&u| !(min <= u && u <= max)) {
            Some(&u) => Err(NurbsError::ParameterOutsideDomain { u, min, max }),
            None => Ok(()),
        }
    }

    /// Writes `C(params[j])` into `out[j]`, without allocating. All parameters are checked
    /// before anything is written. Sorted parameters are fastest (the knot span of the previous
    /// parameter is tried first), but any order works.
    ///
    /// # Errors
    /// [`NurbsError::LengthMismatch`] unless `out.len() == params.len()`;
    /// [`NurbsError::ParameterOutsideDomain`] for the first parameter outside the domain.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_nurbs::NurbsCurve;
    /// use nalgebra::Point3;
    ///
    /// let line = NurbsCurve::new(
    ///     1,
    ///     vec![Point3::origin(), Point3::new(2.0, 0.0, 0.0)],
    ///     vec![1.0, 1.0],
    ///     vec![0.0, 0.0, 1.0, 1.0],
    /// )?;
    /// let params: Vec<f64> = (0..=4).map(|j| j as f64 / 4.0).collect();
    /// let mut out = vec![Point3::origin(); params.len()];
    /// line.evaluate_into(&params, &mut out)?;
    /// assert_relative_eq!(out[1], Point3::new(0.5, 0.0, 0.0));
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn evaluate_into(&self, params: &[f64], out: &mut [Point3<f64>]) -> Result<()> {
        self.check_batch(params, out.len())?;
        let mut span = self.degree;
        for (&u, o) in params.iter().zip(out.iter_mut()) {
            span = self.span_with_hint(u, span);
            *o = self.point_in_span(span, u);
        }
        Ok(())
    }

    /// [`evaluate_into`](Self::evaluate_into) into a new vector.
    ///
    /// # Errors
    /// [`NurbsError::ParameterOutsideDomain`].
    pub fn evaluate(&self, params: &[f64]) -> Result<Vec<Point3<f64>>> {
        let mut out = vec![Point3::origin(); params.len()];
        self.evaluate_into(params, &mut out)?;
        Ok(out)
    }

    /// Writes the `order`-th derivative `C^(order)(params[j])` into `out[j]` (order 0 writes the
    /// point as a vector from the origin), without allocating.
    ///
    /// # Errors
    /// [`NurbsError::DerivativeOrder`] for `order > 2`; [`NurbsError::LengthMismatch`];
    /// [`NurbsError::ParameterOutsideDomain`].
    pub fn derivatives_into(
        &self,
        params: &[f64],
        order: usize,
        out: &mut [Vector3<f64>],
    ) -> Result<()> {
        if order > MAX_DERIVATIVE_ORDER {
            return Err(NurbsError::DerivativeOrder {
                order,
                max: MAX_DERIVATIVE_ORDER,
            });
        }
        self.check_batch(params, out.len())?;
        let mut span = self.degree;
        for (&u, o) in params.iter().zip(out.iter_mut()) {
            span = self.span_with_hint(u, span);
            *o = if order == 0 {
                self.point_in_span(span, u).coords
            } else {
                self.derivatives_in_span(span, u, order)[order]
            };
        }
        Ok(())
    }

    /// Writes the curvature `κ(params[j])` into `out[j]` (see [`curvature`](Self::curvature)),
    /// without allocating.
    ///
    /// # Errors
    /// [`NurbsError::LengthMismatch`]; [`NurbsError::ParameterOutsideDomain`].
    pub fn curvature_into(&self, params: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_batch(params, out.len())?;
        let mut span = self.degree;
        for (&u, o) in params.iter().zip(out.iter_mut()) {
            span = self.span_with_hint(u, span);
            *o = curvature_of(&self.derivatives_in_span(span, u, 2));
        }
        Ok(())
    }

    /// An upper bound on the curvature over the parameter interval `[u0, u1]` (in either
    /// order), and a parameter where the curvature comes within the tolerance of it:
    /// `(κ_max, u)`.
    ///
    /// The interval is cut at the knots, and each piece is bounded as its own polynomial span,
    /// ends included (so a jump of curvature at a knot, possible below degree 3, counts with
    /// its larger side). The value is a **bound**, not a sample: the piece's curvature is a
    /// quotient of polynomials whose Bernstein coefficients bound it over the whole piece, and
    /// branch and bound halves the piece until that bound is within
    /// [`CURVATURE_TOLERANCE`](crate::CURVATURE_TOLERANCE)
    /// (relative, plus 10⁻⁹ m⁻¹) of a curvature actually on the curve; `u` is where. No
    /// curvature in `[u0, u1]` exceeds `κ_max`, however narrow its peak (a near-cusp, or a
    /// curvature that swings within millimetres, which sampling misses). Infinite where the
    /// curve stops (`C' = 0`) or comes too close to stopping for the bound to tell. Rounding
    /// is covered by a fixed relative margin (10⁻¹² of the coefficients), not by interval
    /// arithmetic.
    ///
    /// # Errors
    /// [`NurbsError::ParameterOutsideDomain`] for either end outside the domain.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_nurbs::{CURVATURE_TOLERANCE, NurbsCurve};
    /// use nalgebra::Point3;
    ///
    /// // A parabola y = x² for x in [−1, 1] (a quadratic Bézier): κ peaks at 2 at the vertex.
    /// let parabola = NurbsCurve::new(
    ///     2,
    ///     vec![Point3::new(-1.0, 1.0, 0.0), Point3::new(0.0, -1.0, 0.0), Point3::new(1.0, 1.0, 0.0)],
    ///     vec![1.0; 3],
    ///     vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    /// )?;
    /// let (kappa, u) = parabola.max_curvature_between(0.0, 1.0)?;
    /// // A bound: never below the peak, and at most the tolerance above it.
    /// assert!(kappa >= 2.0 && kappa <= 2.0 * (1.0 + CURVATURE_TOLERANCE) + 1e-9);
    /// assert_relative_eq!(u, 0.5, epsilon = 1e-3);
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn max_curvature_between(&self, u0: f64, u1: f64) -> Result<(f64, f64)> {
        self.check_parameter(u0)?;
        self.check_parameter(u1)?;
        let (lo, hi) = if u0 <= u1 { (u0, u1) } else { (u1, u0) };
        let mut span = find_span(&self.knots, self.degree, self.control_points.len(), lo);
        let last = self.control_points.len() - 1;
        let mut best = (self.curvature_in_span(span, lo), lo);
        let mut a = lo;
        loop {
            let b = self.knots[span + 1].min(hi);
            if b > a {
                let piece = self.max_curvature_in_span(span, a, b, crate::CURVATURE_TOLERANCE);
                if piece.0 > best.0 || piece.0.is_nan() {
                    best = piece;
                }
            }
            if b >= hi || span >= last {
                break;
            }
            a = b;
            span += 1;
        }
        Ok(best)
    }

    /// An upper bound on the curvature over the whole curve, and about where it is reached (see
    /// [`max_curvature_between`](Self::max_curvature_between)).
    pub fn max_curvature(&self) -> (f64, f64) {
        let (min, max) = self.domain();
        self.max_curvature_between(min, max)
            .unwrap_or((f64::NAN, min))
    }

    /// A bound on the largest curvature of every knot span, in order, to [`SPAN_TOLERANCE`]:
    /// entry `s` is span `degree + s`, the interval `[knots[degree + s], knots[degree + s + 1]]`
    /// that control points `s ..= s + degree` shape (`NaN` never occurs: a cusp is `∞`; an empty
    /// span, from a repeated knot, reports 0).
    pub(crate) fn span_max_curvatures(&self) -> Vec<f64> {
        (self.degree..self.control_points.len())
            .map(|span| {
                let (a, b) = (self.knots[span], self.knots[span + 1]);
                if b > a {
                    let k = self.max_curvature_in_span(span, a, b, SPAN_TOLERANCE).0;
                    if k.is_nan() { f64::INFINITY } else { k }
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// κ at `u` evaluated as the polynomial of span `span` (its one-sided value at a knot).
    #[inline]
    fn curvature_in_span(&self, span: usize, u: f64) -> f64 {
        curvature_of(&self.derivatives_in_span(span, u, 2))
    }

    /// [`max_curvature_between`](Self::max_curvature_between) on `[a, b]` inside one span, to
    /// `tolerance`: the piece as a rational Bézier curve, bounded by
    /// [`curvature_bound::max_curvature`].
    fn max_curvature_in_span(&self, span: usize, a: f64, b: f64, tolerance: f64) -> (f64, f64) {
        // The whole span's piece, searched on [a, b]: formed at the span's scale, a sliver
        // beside a knot keeps its precision.
        let (lo, hi) = (self.knots[span], self.knots[span + 1]);
        let piece = curvature_bound::bezier_piece(
            &self.homogeneous,
            &self.knots,
            self.degree,
            span,
            (lo, hi),
        );
        let to_t = |u: f64| ((u - lo) / (hi - lo)).clamp(0.0, 1.0);
        let (kappa, t) =
            curvature_bound::max_curvature(&piece, self.degree, (to_t(a), to_t(b)), tolerance);
        (kappa, (lo + (hi - lo) * t).clamp(a, b))
    }

    /// Speed `|C'(u)|` in a known span: the arc-length integrand.
    #[inline]
    fn speed_in_span(&self, span: usize, u: f64) -> f64 {
        self.derivatives_in_span(span, u, 1)[1].norm()
    }

    /// 7-point Gauss–Legendre rule for `∫_a^b |C'|` inside one knot span (exact for polynomials
    /// of degree 13).
    fn gauss_legendre(&self, span: usize, a: f64, b: f64) -> f64 {
        // Nodes and weights on [-1, 1] (Abramowitz & Stegun Table 25.4).
        const NODES: [f64; 7] = [
            -0.949_107_912_342_758_5,
            -0.741_531_185_599_394_4,
            -0.405_845_151_377_397_2,
            0.0,
            0.405_845_151_377_397_2,
            0.741_531_185_599_394_4,
            0.949_107_912_342_758_5,
        ];
        const WEIGHTS: [f64; 7] = [
            0.129_484_966_168_869_7,
            0.279_705_391_489_276_7,
            0.381_830_050_505_118_9,
            0.417_959_183_673_469_4,
            0.381_830_050_505_118_9,
            0.279_705_391_489_276_7,
            0.129_484_966_168_869_7,
        ];
        let half = 0.5 * (b - a);
        let centre = 0.5 * (a + b);
        let sum: f64 = NODES
            .iter()
            .zip(WEIGHTS)
            .map(|(&x, w)| w * self.speed_in_span(span, centre + half * x))
            .sum();
        half * sum
    }

    /// Adaptive bisection of `[a, b]` (one knot span, where `|C'|` is smooth): a panel whose two
    /// halves agree with it to [`ARC_LENGTH_TOLERANCE`] relative is accepted, and its halves
    /// are pushed as `(a, b, length)`. Because `|C'| ≥ 0`, local relative errors add up to the
    /// same relative bound on the total.
    ///
    /// `floor_m` is an absolute tolerance (a tiny fraction of the control polygon's length):
    /// where `|C'|` is only rounding noise, as on a span whose control points coincide, relative
    /// agreement never comes and the bisection would otherwise run to the depth limit in every
    /// branch.
    fn collect_panels(
        &self,
        span: usize,
        (a, b): (f64, f64),
        whole: f64,
        depth: u32,
        floor_m: f64,
        out: &mut Vec<(f64, f64, f64)>,
    ) {
        let mid = 0.5 * (a + b);
        let left = self.gauss_legendre(span, a, mid);
        let right = self.gauss_legendre(span, mid, b);
        let halves = left + right;
        if (halves - whole).abs() <= ARC_LENGTH_TOLERANCE * halves + floor_m
            || depth >= MAX_QUADRATURE_DEPTH
        {
            out.push((a, mid, left));
            out.push((mid, b, right));
        } else {
            self.collect_panels(span, (a, mid), left, depth + 1, floor_m, out);
            self.collect_panels(span, (mid, b), right, depth + 1, floor_m, out);
        }
    }

    /// The arc-length table, built once on first use (a few µs per knot span).
    fn table(&self) -> &ArcTable {
        self.arc.get_or_init(|| {
            let n = self.control_points.len() - 1;
            let mut panels = Vec::new();
            let mut scratch = Vec::new();
            let mut total = 0.0;
            let polygon_m: f64 = self
                .control_points
                .windows(2)
                .map(|w| (w[1] - w[0]).norm())
                .sum();
            let floor_m = 1e-13 * polygon_m;
            for span in self.degree..=n {
                let (a, b) = (self.knots[span], self.knots[span + 1]);
                if a >= b {
                    continue;
                }
                scratch.clear();
                let whole = self.gauss_legendre(span, a, b);
                self.collect_panels(span, (a, b), whole, 0, floor_m, &mut scratch);
                for &(a, b, length) in &scratch {
                    panels.push(Panel {
                        span,
                        a,
                        b,
                        start: total,
                        length,
                    });
                    total += length;
                }
            }
            ArcTable { panels, total }
        })
    }

    /// The panel that contains parameter `u` (the last whose start is ≤ `u`).
    fn panel_of(table: &ArcTable, u: f64) -> Panel {
        let k = table.panels.partition_point(|p| p.a <= u).saturating_sub(1);
        table.panels[k]
    }

    /// Arc length from the start of the curve to `u` (in the domain): the table up to `u`'s
    /// panel plus one Gauss–Legendre rule inside it.
    fn cumulative_length(&self, u: f64) -> f64 {
        let table = self.table();
        let panel = Self::panel_of(table, u);
        panel.start + self.gauss_legendre(panel.span, panel.a, u.min(panel.b))
    }

    /// The curve's length in metres: adaptive 7-point Gauss–Legendre over each knot span, to
    /// [`ARC_LENGTH_TOLERANCE`] relative. Computed on the first arc-length query and cached
    /// (with the table that [`parameter_at_length`](Self::parameter_at_length) inverts).
    pub fn arc_length(&self) -> f64 {
        self.table().total
    }

    /// The length of the curve between parameters `u0` and `u1`, as the signed integral
    /// `∫_{u0}^{u1} |C'(u)| du` (negative when `u1 < u0`).
    ///
    /// # Errors
    /// [`NurbsError::ParameterOutsideDomain`] for either parameter.
    pub fn arc_length_between(&self, u0: f64, u1: f64) -> Result<f64> {
        self.check_parameter(u0)?;
        self.check_parameter(u1)?;
        Ok(self.cumulative_length(u1) - self.cumulative_length(u0))
    }

    /// The parameter `u` at which the arc length from the start of the curve equals `s`
    /// (metres): the inverse of `s(u) = ∫ |C'|`. The cached table finds the quadrature panel
    /// that holds `s`; inside it, Newton's method on `s(u) − s` with `s'(u) = |C'(u)|`,
    /// safeguarded by bisection on a bracketing interval (so it converges even where the curve
    /// stops, `C' = 0`), to about `1e-12` of the length.
    ///
    /// # Errors
    /// [`NurbsError::ArcLengthOutOfRange`] unless `0 ≤ s ≤ length` (a relative excess of
    /// `1e-12` is accepted as rounding and maps to the end).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_nurbs::NurbsCurve;
    /// use nalgebra::Point3;
    ///
    /// let curve = NurbsCurve::new(
    ///     2,
    ///     vec![Point3::origin(), Point3::new(1.0, 2.0, 0.0), Point3::new(3.0, 0.0, 1.0)],
    ///     vec![1.0, 2.0, 1.0],
    ///     vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    /// )?;
    /// let u = curve.parameter_at_length(1.0)?;
    /// assert_relative_eq!(curve.arc_length_between(0.0, u)?, 1.0, epsilon = 1e-9);
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn parameter_at_length(&self, s: f64) -> Result<f64> {
        let total = self.arc_length();
        let s = checked_length(s, total)?;
        Ok(self.invert(s))
    }

    /// `n ≥ 2` parameters whose points are evenly spaced in arc length: `u_k` with
    /// `s(u_k) = k · length / (n − 1)`; the first and last are the ends of the domain exactly.
    ///
    /// # Errors
    /// [`NurbsError::TooFewSamples`] for `n < 2`, [`NurbsError::TooManySamples`] above
    /// [`MAX_ARC_LENGTH_SAMPLES`] (refused before allocating).
    pub fn parameters_by_arc_length(&self, n: usize) -> Result<Vec<f64>> {
        if n < 2 {
            return Err(NurbsError::TooFewSamples { count: n });
        }
        if n > MAX_ARC_LENGTH_SAMPLES {
            return Err(NurbsError::TooManySamples {
                count: n,
                max: MAX_ARC_LENGTH_SAMPLES,
            });
        }
        let total = self.arc_length();
        let (min, max) = self.domain();
        let mut params = Vec::with_capacity(n);
        params.push(min);
        for k in 1..n - 1 {
            params.push(self.invert(total * k as f64 / (n - 1) as f64));
        }
        params.push(max);
        Ok(params)
    }

    /// `n ≥ 2` points evenly spaced in arc length along the curve, the first and last being the
    /// curve's ends (see [`parameters_by_arc_length`](Self::parameters_by_arc_length)).
    ///
    /// # Errors
    /// As [`parameters_by_arc_length`](Self::parameters_by_arc_length).
    pub fn sample_by_arc_length(&self, n: usize) -> Result<Vec<Point3<f64>>> {
        let params = self.parameters_by_arc_length(n)?;
        self.evaluate(&params)
    }

    /// The parameter at arc length `s ∈ [0, total]`.
    fn invert(&self, s: f64) -> f64 {
        let table = self.table();
        let (min, max) = self.domain();
        if s <= 0.0 || table.panels.is_empty() {
            return min;
        }
        if s >= table.total {
            return max;
        }
        // The last panel whose cumulative start is ≤ s.
        let k = table
            .panels
            .partition_point(|p| p.start <= s)
            .saturating_sub(1);
        let e = table.panels[k];
        if e.length <= 0.0 {
            return e.a;
        }
        let target = (s - e.start).clamp(0.0, e.length);
        let tol = 1e-12 * table.total;
        // f(u) = ∫_a^u |C'| − target on [a, b], kept bracketed by [lo, hi].
        let (mut lo, mut hi) = (e.a, e.b);
        let mut u = e.a + (e.b - e.a) * (target / e.length);
        for _ in 0..100 {
            let f = self.gauss_legendre(e.span, e.a, u) - target;
            if f.abs() <= tol {
                break;
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()).max(1.0) {
                break;
            }
            let speed = self.speed_in_span(e.span, u);
            let newton = u - f / speed;
            if speed > 0.0 && newton > lo && newton < hi {
                u = newton;
                // In the quadratic regime the step leaves a residual of about
                // |s''|·(f/s')²/2 ≲ f²/(2·panel length) ≤ 5e-13 of the panel: accept it unchecked.
                if f.abs() <= 1e-6 * e.length {
                    break;
                }
            } else {
                u = 0.5 * (lo + hi);
            }
        }
        u
    }
}

/// Accepted quadrature panels of the whole curve in order, with cumulative arc length.
#[derive(Debug, Clone)]
struct ArcTable {
    panels: Vec<Panel>,
    total: f64,
}

/// One quadrature panel `[a, b]` inside knot span `span`: its arc length and the length before it.
#[derive(Debug, Clone, Copy)]
struct Panel {
    span: usize,
    a: f64,
    b: f64,
    start: f64,
    length: f64,
}

/// Checks an arc length against `[0, total]`, absorbing a `1e-12` relative excess at the end.
fn checked_length(s: f64, total: f64) -> Result<f64> {
    if s >= 0.0 && s <= total {
        Ok(s)
    } else if s > total && s <= total * (1.0 + 1e-12) {
        Ok(total)
    } else {
        Err(NurbsError::ArcLengthOutOfRange { s, length: total })
    }
}

/// Relative tolerance of the span bounds the weights' contrast search compares with the
/// clearance bound: it stops within 2 % of that bound anyway, and every value is still an upper
/// bound, so the fitted curve keeps the bound whatever the tolerance.
pub(crate) const SPAN_TOLERANCE: f64 = 1e-3;

/// `|C' × C''| / |C'|³`, infinite where `C' = 0`.
#[inline]
fn curvature_of(d: &[Vector3<f64>; 3]) -> f64 {
    let speed = d[1].norm();
    if speed == 0.0 {
        return f64::INFINITY;
    }
    d[1].cross(&d[2]).norm() / (speed * speed * speed)
}

#[cfg(test)]
#[allow(
    clippy::float_cmp,
    reason = "exact equality checks values copied unchanged (error fields, knots, exact zeros)"
)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_1_SQRT_2, PI};

    /// The `nurbs_speed` fuzz target's curve: out to a waypoint and straight back along the same
    /// line. Its curvature formula is 0 everywhere, but it turns back at the far end: an
    /// infinite curvature there, so no speed profile may pass it at speed.
    #[test]
    fn a_curve_that_runs_back_along_itself_has_an_infinite_curvature() {
        let p = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(3.5, 10.0, 15.25),
            Point3::new(0.0, 0.0, 0.0),
        ];
        let curve =
            NurbsCurve::from_waypoints(&p, &[0.0; 3], &crate::SmoothingConfig::default()).unwrap();
        let (kappa, u) = curve.max_curvature();
        assert!(kappa.is_infinite(), "{kappa} at {u}");
        // Where it turns back: the farthest point from the start.
        let reach = |u: f64| (curve.point(u).unwrap() - p[0]).norm();
        let farthest = (0..=1000)
            .map(|i| reach(f64::from(i) / 1000.0))
            .fold(0.0, f64::max);
        assert!(
            (reach(u) - farthest).abs() < 1e-3 * farthest,
            "{} vs {farthest}",
            reach(u)
        );
        // No speed profile passes the turn (the fuzz target's dense check saw 1.5e13 m/s²
        // before): both refuse the curve, naming the cusp.
        let limits = crate::SpeedLimits::default();
        for profile in [
            crate::time_optimal(&curve, &limits),
            crate::trapezoidal(&curve, &limits),
        ] {
            match profile {
                Err(NurbsError::InvalidInput {
                    name: "path",
                    reason,
                }) => {
                    assert!(reason.contains("cusp"), "{reason}");
                }
                other => panic!("expected the cusp refused, got {other:?}"),
            }
        }
    }

    fn quarter_circle(r: f64) -> NurbsCurve {
        NurbsCurve::new(
            2,
            vec![
                Point3::new(r, 0.0, 0.0),
                Point3::new(r, r, 0.0),
                Point3::new(0.0, r, 0.0),
            ],
            vec![1.0, FRAC_1_SQRT_2, 1.0],
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
        )
        .unwrap()
    }

    /// The standard 9-point full circle (Piegl & Tiller Ex. 7.2), in a tilted plane at an offset
    /// so no coordinate is special.
    fn full_circle(r: f64) -> NurbsCurve {
        let corners = [
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (-1.0, 1.0),
            (-1.0, 0.0),
            (-1.0, -1.0),
            (0.0, -1.0),
            (1.0, -1.0),
            (1.0, 0.0),
        ];
        let e1 = Vector3::new(1.0, 0.0, 1.0).normalize();
        let e2 = Vector3::new(0.0, 1.0, 0.0);
        let centre = Point3::new(3.0, -2.0, 5.0);
        let points = corners
            .iter()
            .map(|&(a, b)| centre + r * (a * e1 + b * e2))
            .collect();
        let weights = (0..9)
            .map(|i| if i % 2 == 0 { 1.0 } else { FRAC_1_SQRT_2 })
            .collect();
        let knots = vec![
            0.0, 0.0, 0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1.0, 1.0, 1.0,
        ];
        NurbsCurve::new(2, points, weights, knots).unwrap()
    }

    fn wiggly() -> NurbsCurve {
        NurbsCurve::new(
            3,
            vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(1.0, 2.0, 0.5),
                Point3::new(3.0, -1.0, 1.0),
                Point3::new(4.0, 3.0, 0.0),
                Point3::new(6.0, 1.0, 2.0),
                Point3::new(7.0, 0.0, 1.0),
            ],
            vec![1.0, 3.0, 0.5, 2.0, 1.5, 1.0],
            vec![0.0, 0.0, 0.0, 0.0, 0.3, 0.45, 1.0, 1.0, 1.0, 1.0],
        )
        .unwrap()
    }

    fn line() -> NurbsCurve {
        NurbsCurve::new(
            1,
            vec![Point3::new(1.0, 2.0, 3.0), Point3::new(4.0, 6.0, 3.0)],
            vec![1.0, 1.0],
            vec![0.0, 0.0, 1.0, 1.0],
        )
        .unwrap()
    }

    #[test]
    fn clamped_ends_interpolate_first_and_last_control_points() {
        for curve in [wiggly(), quarter_circle(2.0), full_circle(1.5)] {
            let (min, max) = curve.domain();
            let pts = curve.control_points();
            assert_relative_eq!(curve.point(min).unwrap(), pts[0], epsilon = 1e-12);
            assert_relative_eq!(
                curve.point(max).unwrap(),
                pts[pts.len() - 1],
                epsilon = 1e-12
            );
        }
    }

    #[test]
    fn degree_one_curve_is_the_control_polyline() {
        let points = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(3.0, 1.0, 2.0),
            Point3::new(3.0, -2.0, 2.0),
        ];
        let knots = vec![0.0, 0.0, 0.2, 0.7, 1.0, 1.0];
        let curve = NurbsCurve::new(1, points.clone(), vec![1.0; 4], knots.clone()).unwrap();
        for (i, p) in points.iter().enumerate() {
            assert_relative_eq!(curve.point(knots[i + 1]).unwrap(), *p, epsilon = 1e-12);
        }
        for i in 0..3 {
            let mid = 0.5 * (knots[i + 1] + knots[i + 2]);
            let expected = Point3::from(0.5 * (points[i].coords + points[i + 1].coords));
            assert_relative_eq!(curve.point(mid).unwrap(), expected, epsilon = 1e-12);
        }
    }

    proptest! {
        #[test]
        fn uniform_weight_scaling_leaves_the_curve_unchanged(scale in 1e-3f64..1e3, u in 0.0f64..=1.0) {
            let c = wiggly();
            let scaled: Vec<f64> = c.weights().iter().map(|w| w * scale).collect();
            let d = NurbsCurve::new(3, c.control_points().to_vec(), scaled, c.knots().to_vec()).unwrap();
            let (a, b) = (c.derivatives(u, 2).unwrap(), d.derivatives(u, 2).unwrap());
            for k in 0..3 {
                prop_assert!((a[k] - b[k]).norm() <= 1e-9 * (1.0 + a[k].norm()), "k = {k}: {} vs {}", a[k], b[k]);
            }
        }

        #[test]
        fn curve_stays_in_the_convex_hull_box(u in 0.0f64..=1.0) {
            // Convex-hull property of NURBS with positive weights.
            let c = wiggly();
            let p = c.point(u).unwrap();
            for axis in 0..3 {
                let lo = c.control_points().iter().map(|q| q[axis]).fold(f64::INFINITY, f64::min);
                let hi = c.control_points().iter().map(|q| q[axis]).fold(f64::NEG_INFINITY, f64::max);
                prop_assert!(p[axis] >= lo - 1e-12 && p[axis] <= hi + 1e-12);
            }
        }
    }

    #[test]
    fn derivatives_agree_with_central_finite_differences() {
        let c = wiggly();
        let h = 1e-5;
        // Stay inside spans: finite differences straddling a knot see the jump in C''.
        for &u in &[0.05, 0.2, 0.37, 0.6, 0.8, 0.95] {
            let [p, d1, d2] = c.derivatives(u, 2).unwrap();
            let plus = c.point(u + h).unwrap().coords;
            let minus = c.point(u - h).unwrap().coords;
            assert_relative_eq!(p, c.point(u).unwrap().coords, epsilon = 1e-12);
            assert_relative_eq!(
                d1,
                (plus - minus) / (2.0 * h),
                epsilon = 1e-5 * (1.0 + d1.norm())
            );
            assert_relative_eq!(
                d2,
                (plus - 2.0 * p + minus) / (h * h),
                epsilon = 1e-3 * (1.0 + d2.norm())
            );
        }
    }

    #[test]
    fn derivatives_into_matches_single_evaluation() {
        let c = wiggly();
        let params: Vec<f64> = (0..=50).map(|j| f64::from(j) / 50.0).collect();
        for order in 0..=2 {
            let mut out = vec![Vector3::zeros(); params.len()];
            c.derivatives_into(&params, order, &mut out).unwrap();
            for (&u, o) in params.iter().zip(&out) {
                assert_relative_eq!(*o, c.derivatives(u, order).unwrap()[order], epsilon = 1e-12);
            }
        }
        let mut kappa = vec![0.0; params.len()];
        c.curvature_into(&params, &mut kappa).unwrap();
        for (&u, &k) in params.iter().zip(&kappa) {
            assert_relative_eq!(k, c.curvature(u).unwrap(), epsilon = 1e-12);
        }
    }

    #[test]
    fn evaluate_into_matches_point_in_any_order() {
        let c = wiggly();
        let params = [0.9, 0.1, 0.45, 0.3, 1.0, 0.0, 0.300_000_1, 0.7];
        let mut out = [Point3::origin(); 8];
        c.evaluate_into(&params, &mut out).unwrap();
        for (&u, o) in params.iter().zip(&out) {
            assert_relative_eq!(*o, c.point(u).unwrap(), epsilon = 1e-12);
        }
    }

    #[test]
    fn quarter_circle_has_curvature_one_over_r() {
        let r = 2.5;
        let c = quarter_circle(r);
        for j in 0..=20 {
            let u = f64::from(j) / 20.0;
            assert_relative_eq!(c.point(u).unwrap().coords.norm(), r, epsilon = 1e-12);
            assert_relative_eq!(c.curvature(u).unwrap(), 1.0 / r, epsilon = 1e-12);
        }
    }

    #[test]
    fn full_circle_has_curvature_one_over_r() {
        let r = 0.75;
        let c = full_circle(r);
        let centre = Point3::new(3.0, -2.0, 5.0);
        for j in 0..=64 {
            let u = f64::from(j) / 64.0;
            assert_relative_eq!((c.point(u).unwrap() - centre).norm(), r, epsilon = 1e-12);
            assert_relative_eq!(c.curvature(u).unwrap(), 1.0 / r, epsilon = 1e-10);
        }
        assert_relative_eq!(c.arc_length(), 2.0 * PI * r, max_relative = 1e-9);
    }

    #[test]
    fn arc_length_of_a_straight_line() {
        let c = line();
        assert_relative_eq!(c.arc_length(), 5.0, max_relative = 1e-12);
        assert_relative_eq!(
            c.arc_length_between(0.2, 0.6).unwrap(),
            2.0,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            c.arc_length_between(0.6, 0.2).unwrap(),
            -2.0,
            max_relative = 1e-12
        );
        // A straight line with uneven weights is still straight but not uniformly parameterised.
        let uneven = NurbsCurve::new(
            2,
            vec![
                Point3::origin(),
                Point3::new(1.0, 1.0, 1.0),
                Point3::new(4.0, 4.0, 4.0),
            ],
            vec![1.0, 5.0, 0.5],
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        assert_relative_eq!(uneven.arc_length(), 4.0 * 3f64.sqrt(), max_relative = 1e-9);
    }

    #[test]
    fn arc_length_of_the_quarter_circle() {
        let r = 3.0;
        assert_relative_eq!(
            quarter_circle(r).arc_length(),
            PI * r / 2.0,
            max_relative = 1e-9
        );
    }

    #[test]
    fn sample_by_arc_length_is_evenly_spaced() {
        // On a circle equal arcs have equal chords, so the chords check the spacing directly.
        let c = quarter_circle(2.0);
        let pts = c.sample_by_arc_length(17).unwrap();
        assert_eq!(pts.len(), 17);
        assert_relative_eq!(pts[0], Point3::new(2.0, 0.0, 0.0));
        assert_relative_eq!(pts[16], Point3::new(0.0, 2.0, 0.0));
        let chord = 2.0 * 2.0 * (PI / 4.0 / 16.0).sin();
        for w in pts.windows(2) {
            assert!(((w[1] - w[0]).norm() - chord).abs() < 1e-6);
        }
        // On a general curve, consecutive arc lengths are equal.
        let c = wiggly();
        let params = c.parameters_by_arc_length(40).unwrap();
        let step = c.arc_length() / 39.0;
        for w in params.windows(2) {
            assert!((c.arc_length_between(w[0], w[1]).unwrap() - step).abs() < 1e-6 * step);
        }
    }

    #[test]
    fn absurd_sample_counts_are_refused_before_allocating() {
        // The Python fuzz test's `sample_by_arc_length(2**40)` aborted on an 8 TiB allocation.
        let c = quarter_circle(1.0);
        for n in [MAX_ARC_LENGTH_SAMPLES + 1, 1 << 40, usize::MAX] {
            assert!(matches!(
                c.parameters_by_arc_length(n),
                Err(NurbsError::TooManySamples { count, max: MAX_ARC_LENGTH_SAMPLES }) if count == n
            ));
            assert!(matches!(
                c.sample_by_arc_length(n),
                Err(NurbsError::TooManySamples { .. })
            ));
        }
    }

    #[test]
    fn parameter_at_length_round_trips() {
        let c = wiggly();
        let total = c.arc_length();
        for j in 0..=30 {
            let s = total * f64::from(j) / 30.0;
            let u = c.parameter_at_length(s).unwrap();
            assert_relative_eq!(
                c.arc_length_between(0.0, u).unwrap(),
                s,
                epsilon = 1e-9 * total
            );
        }
        for &u in &[0.0, 0.13, 0.3, 0.31, 0.77, 1.0] {
            let s = c.arc_length_between(0.0, u).unwrap();
            assert_relative_eq!(c.parameter_at_length(s).unwrap(), u, epsilon = 1e-9);
        }
    }

    #[test]
    fn cusp_has_infinite_curvature_and_inversion_survives_it() {
        // Out and straight back: the quadratic stops at u = 1/2.
        let c = NurbsCurve::new(
            2,
            vec![
                Point3::origin(),
                Point3::new(2.0, 0.0, 0.0),
                Point3::origin(),
            ],
            vec![1.0, 1.0, 1.0],
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        assert!(c.curvature(0.5).unwrap().is_infinite());
        assert_relative_eq!(c.arc_length(), 2.0, max_relative = 1e-9);
        let u = c.parameter_at_length(1.5).unwrap();
        assert_relative_eq!(
            c.point(u).unwrap(),
            Point3::new(0.5, 0.0, 0.0),
            epsilon = 1e-9
        );
    }

    // ---- invalid input, one test per case ----

    fn pts(n: usize) -> Vec<Point3<f64>> {
        (0..n)
            .map(|i| Point3::new(i as f64, (i % 2) as f64, 0.0))
            .collect()
    }

    #[test]
    fn rejects_degree_zero() {
        let err = NurbsCurve::new(0, pts(3), vec![1.0; 3], vec![0.0, 0.5, 1.0]).unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::InvalidDegree {
                    degree: 0,
                    max: MAX_DEGREE
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_degree_above_max() {
        let n = MAX_DEGREE + 2;
        let err =
            NurbsCurve::new(MAX_DEGREE + 1, pts(n), vec![1.0; n], vec![0.0; 2 * n]).unwrap_err();
        assert!(
            matches!(err, NurbsError::InvalidDegree { degree, .. } if degree == MAX_DEGREE + 1),
            "{err}"
        );
    }

    #[test]
    fn rejects_too_few_control_points() {
        let err = NurbsCurve::new(3, pts(3), vec![1.0; 3], vec![0.0; 7]).unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::TooFewControlPoints {
                    count: 3,
                    degree: 3
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_wrong_knot_count() {
        let err = NurbsCurve::new(2, pts(4), vec![1.0; 4], vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0])
            .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::KnotCount {
                    expected: 7,
                    actual: 6
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_wrong_weight_count() {
        let err = NurbsCurve::new(1, pts(2), vec![1.0], vec![0.0, 0.0, 1.0, 1.0]).unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::LengthMismatch {
                    expected: 2,
                    actual: 1,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_non_positive_weight() {
        let err = NurbsCurve::new(
            1,
            pts(3),
            vec![1.0, 0.0, 1.0],
            vec![0.0, 0.0, 0.5, 1.0, 1.0],
        )
        .unwrap_err();
        assert!(
            matches!(err, NurbsError::NonPositiveWeight { index: 1, value } if value == 0.0),
            "{err}"
        );
        let err = NurbsCurve::new(
            1,
            pts(3),
            vec![1.0, 1.0, -2.0],
            vec![0.0, 0.0, 0.5, 1.0, 1.0],
        )
        .unwrap_err();
        assert!(
            matches!(err, NurbsError::NonPositiveWeight { index: 2, value } if value == -2.0),
            "{err}"
        );
    }

    #[test]
    fn rejects_non_finite_control_point() {
        let mut p = pts(3);
        p[1].y = f64::INFINITY;
        let err = NurbsCurve::new(1, p, vec![1.0; 3], vec![0.0, 0.0, 0.5, 1.0, 1.0]).unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NonFinite {
                    what: "control point",
                    index: 1
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_non_finite_weight() {
        let err = NurbsCurve::new(
            1,
            pts(3),
            vec![1.0, f64::NAN, 1.0],
            vec![0.0, 0.0, 0.5, 1.0, 1.0],
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NonFinite {
                    what: "weight",
                    index: 1
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_non_finite_knot() {
        let err = NurbsCurve::new(1, pts(3), vec![1.0; 3], vec![0.0, 0.0, f64::NAN, 1.0, 1.0])
            .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NonFinite {
                    what: "knot",
                    index: 2
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_decreasing_knots() {
        let err = NurbsCurve::new(
            2,
            pts(4),
            vec![1.0; 4],
            vec![0.0, 0.0, 0.0, 0.6, 0.4, 1.0, 1.0],
        )
        .unwrap_err();
        assert!(
            matches!(err, NurbsError::KnotsNotNondecreasing { index: 4, previous, value } if previous == 0.6 && value == 0.4),
            "{err}"
        );
    }

    #[test]
    fn rejects_unclamped_start() {
        let err = NurbsCurve::new(
            2,
            pts(4),
            vec![1.0; 4],
            vec![0.0, 0.0, 0.2, 0.5, 1.0, 1.0, 1.0],
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NotClamped {
                    end: "start",
                    multiplicity: 2,
                    required: 3
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_unclamped_end() {
        let err = NurbsCurve::new(
            2,
            pts(4),
            vec![1.0; 4],
            vec![0.0, 0.0, 0.0, 0.5, 0.8, 1.0, 1.0],
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NotClamped {
                    end: "end",
                    multiplicity: 2,
                    required: 3
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_uniform_unclamped_knots() {
        let knots: Vec<f64> = (0..8).map(f64::from).collect();
        let err = NurbsCurve::new(3, pts(4), vec![1.0; 4], knots).unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NotClamped {
                    end: "start",
                    multiplicity: 1,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_interior_knot_of_multiplicity_above_degree() {
        let err = NurbsCurve::new(1, pts(4), vec![1.0; 4], vec![0.0, 0.0, 0.5, 0.5, 1.0, 1.0])
            .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::KnotMultiplicity {
                    index: 2,
                    multiplicity: 2,
                    degree: 1,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_degenerate_domain() {
        let err = NurbsCurve::new(1, pts(2), vec![1.0; 2], vec![1.0; 4]).unwrap_err();
        assert!(matches!(err, NurbsError::DegenerateDomain { .. }), "{err}");
    }

    #[test]
    fn rejects_parameter_outside_domain() {
        let c = line();
        for u in [-1e-9, 1.0 + 1e-9, f64::NAN] {
            assert!(matches!(
                c.point(u),
                Err(NurbsError::ParameterOutsideDomain {
                    min: 0.0,
                    max: 1.0,
                    ..
                })
            ));
            assert!(matches!(
                c.derivatives(u, 1),
                Err(NurbsError::ParameterOutsideDomain { .. })
            ));
            assert!(matches!(
                c.curvature(u),
                Err(NurbsError::ParameterOutsideDomain { .. })
            ));
        }
        let mut out = [Point3::origin(); 2];
        assert!(
            matches!(c.evaluate_into(&[0.5, 2.0], &mut out), Err(NurbsError::ParameterOutsideDomain { u, .. }) if u == 2.0)
        );
        // Nothing was written.
        assert_eq!(out[0], Point3::origin());
    }

    #[test]
    fn rejects_derivative_order_above_two() {
        let c = line();
        assert!(matches!(
            c.derivatives(0.5, 3),
            Err(NurbsError::DerivativeOrder { order: 3, max: 2 })
        ));
        let mut out = [Vector3::zeros(); 1];
        assert!(matches!(
            c.derivatives_into(&[0.5], 3, &mut out),
            Err(NurbsError::DerivativeOrder { .. })
        ));
    }

    #[test]
    fn rejects_output_buffer_of_wrong_length() {
        let c = line();
        let mut out = [Point3::origin(); 1];
        assert!(matches!(
            c.evaluate_into(&[0.1, 0.2], &mut out),
            Err(NurbsError::LengthMismatch {
                expected: 2,
                actual: 1,
                ..
            })
        ));
    }

    #[test]
    fn rejects_arc_length_out_of_range() {
        let c = line();
        assert!(matches!(
            c.parameter_at_length(-0.1),
            Err(NurbsError::ArcLengthOutOfRange { .. })
        ));
        assert!(matches!(
            c.parameter_at_length(5.1),
            Err(NurbsError::ArcLengthOutOfRange { .. })
        ));
        assert!(matches!(
            c.parameter_at_length(f64::NAN),
            Err(NurbsError::ArcLengthOutOfRange { .. })
        ));
        assert_relative_eq!(c.parameter_at_length(5.0).unwrap(), 1.0);
    }

    #[test]
    fn rejects_fewer_than_two_samples() {
        assert!(matches!(
            line().sample_by_arc_length(1),
            Err(NurbsError::TooFewSamples { count: 1 })
        ));
    }
}

#[cfg(test)]
mod max_curvature_tests {
    use super::*;
    use crate::SmoothingConfig;

    /// Eq. 8 curves with heavy free-space corners, and a plain one.
    fn curves() -> Vec<NurbsCurve> {
        let points: Vec<Point3<f64>> = [
            (0.0, 0.0, 1.0),
            (3.0, 0.5, 1.0),
            (5.0, 4.0, 2.0),
            (9.0, 4.5, 2.0),
            (10.0, 9.0, 1.0),
            (14.0, 10.0, 3.0),
        ]
        .iter()
        .map(|&(x, y, z)| Point3::new(x, y, z))
        .collect();
        [
            [0.0, 0.1, 0.0, 0.2, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.3, 0.0, 0.5, 0.0, 0.04, 0.0],
        ]
        .iter()
        .map(|d| NurbsCurve::from_waypoints(&points, d, &SmoothingConfig::default()).unwrap())
        .collect()
    }

    #[test]
    fn max_curvature_matches_dense_sampling_and_is_never_below_it() {
        for curve in curves() {
            let (kappa, at) = curve.max_curvature();
            // A bound, met by the curvature where it reports it to within the tolerance.
            let found = curve.curvature(at).unwrap();
            assert!(
                found <= kappa && found >= kappa * (1.0 - crate::CURVATURE_TOLERANCE) - 1e-9,
                "{found} at {at} against the bound {kappa}"
            );
            let n = 200_000;
            let dense = (0..=n)
                .map(|j| curve.curvature(f64::from(j) / f64::from(n)).unwrap())
                .fold(0.0, f64::max);
            assert!(
                kappa >= dense * (1.0 - 1e-12),
                "{kappa} below dense {dense}"
            );
            assert!(kappa <= dense * (1.0 + 1e-4), "{kappa} above dense {dense}");
            // On sub-intervals too, in either order.
            for (a, b) in [(0.1, 0.35), (0.5, 0.52), (0.9, 0.2)] {
                let (k, u) = curve.max_curvature_between(a, b).unwrap();
                assert!((a.min(b)..=a.max(b)).contains(&u));
                let dense = (0..=20_000)
                    .map(|j| {
                        let u = a + (b - a) * f64::from(j) / 20_000.0;
                        curve.curvature(u).unwrap()
                    })
                    .fold(0.0, f64::max);
                assert!(
                    k >= dense * (1.0 - 1e-12) && k <= dense * (1.0 + 1e-4),
                    "{k} vs {dense}"
                );
            }
        }
    }

    #[test]
    fn eq8_leaves_corners_far_sharper_than_their_legs() {
        // The issue's observation: heavy free-space corners next to light ones.
        let (kappa, _) = curves()[0].max_curvature();
        assert!(kappa > 10.0, "{kappa}");
    }

    #[test]
    fn max_curvature_rejects_parameters_outside_the_domain() {
        let c = &curves()[1];
        assert!(matches!(
            c.max_curvature_between(-0.1, 0.5),
            Err(NurbsError::ParameterOutsideDomain { .. })
        ));
        assert!(matches!(
            c.max_curvature_between(0.5, f64::NAN),
            Err(NurbsError::ParameterOutsideDomain { .. })
        ));
    }
}

#[cfg(test)]
mod arc_length_regression {
    use super::*;

    /// A span whose control points coincide has `|C'|` of rounding size only; the arc length
    /// must still come back at once (it once bisected to depth 40 in every branch).
    #[test]
    fn coincident_control_points_do_not_explode_the_quadrature() {
        let p = Point3::new(1.1, 2.3, -0.7);
        let end = Point3::new(5.0, 1.0, 2.0);
        let curve = NurbsCurve::new(
            2,
            vec![p, p, p, p, end],
            vec![0.3, 1.7, 2.9, 0.45, 1.0],
            vec![0.0, 0.0, 0.0, 0.3, 0.6, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let chord = (end - p).norm();
        let length = curve.arc_length();
        assert!(
            (length - chord).abs() < 1e-6 * chord,
            "{length} vs straight {chord}"
        );
    }
}
