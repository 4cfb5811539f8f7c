//! [`NurbsCurve`]: a validated, clamped NURBS curve in 3D, with evaluation of points and
//! derivatives here, [`curvature`] and [`arc_length`] in their own modules.

use nalgebra::{Point3, Vector3};

use std::sync::OnceLock;

use crate::knots::{
    MAX_DEGREE, basis_and_derivatives, basis_funs, check_degree_and_count, check_finite_points,
    find_span,
};
use crate::{NurbsError, Result};

mod arc_length;
mod curvature;

pub(crate) use curvature::SPAN_TOLERANCE;

pub use arc_length::{
    ARC_LENGTH_TOLERANCE, ArcLengthParameters, ArcLengthSamples, MAX_ARC_LENGTH_SAMPLES,
};

/// The highest derivative order [`NurbsCurve::derivatives`] computes (curvature needs 2).
pub const MAX_DERIVATIVE_ORDER: usize = 2;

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
    arc: OnceLock<arc_length::ArcTable>,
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
}

#[cfg(test)]
mod tests;
