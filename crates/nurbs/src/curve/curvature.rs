//! Curvature of a [`NurbsCurve`]: at a parameter, in batches, and certified upper bounds over an
//! interval (through [`curvature_bound`]).

use nalgebra::Vector3;

use crate::knots::find_span;
use crate::{NurbsCurve, Result, curvature_bound};

impl NurbsCurve {
    /// Curvature `κ(u) = |C' × C''| / |C'|³` in 1/m. Where the curve stops (`C'(u) = 0`, a cusp)
    /// the curvature is reported as `f64::INFINITY`: the conservative value for a speed limit
    /// `v ≤ √(a_max / κ)`.
    ///
    /// # Errors
    /// [`NurbsError::ParameterOutsideDomain`](crate::NurbsError::ParameterOutsideDomain).
    pub fn curvature(&self, u: f64) -> Result<f64> {
        self.check_parameter(u)?;
        let span = find_span(&self.knots, self.degree, self.control_points.len(), u);
        Ok(curvature_of(&self.derivatives_in_span(span, u, 2)))
    }

    /// Writes the curvature `κ(params[j])` into `out[j]` (see [`curvature`](Self::curvature)),
    /// without allocating.
    ///
    /// # Errors
    /// [`NurbsError::LengthMismatch`]; [`NurbsError::ParameterOutsideDomain`].
    ///
    /// [`NurbsError::LengthMismatch`]: crate::NurbsError::LengthMismatch
    /// [`NurbsError::ParameterOutsideDomain`]: crate::NurbsError::ParameterOutsideDomain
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
    ///
    /// [`NurbsError::ParameterOutsideDomain`]: crate::NurbsError::ParameterOutsideDomain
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
    #[cfg(test)]
    pub(crate) fn span_max_curvatures(&self) -> Vec<f64> {
        self.span_max_curvatures_above(f64::NEG_INFINITY)
    }

    /// As [`span_max_curvatures`](Self::span_max_curvatures), except that a span whose bound
    /// falls to `floor` is not tightened further: its entry is then some upper bound at most
    /// `floor`. Whether a span's entry exceeds `floor` is still decided by a bound.
    pub(crate) fn span_max_curvatures_above(&self, floor: f64) -> Vec<f64> {
        (self.degree..self.control_points.len())
            .map(|span| self.span_bound(span, floor, SPAN_TOLERANCE))
            .collect()
    }

    /// The largest entry of [`span_max_curvatures`](Self::span_max_curvatures) over the spans
    /// `s` with `skip(s)` false (0 for none), or, when that largest is at most `floor`, some
    /// upper bound of it at most `floor`. A span whose bound falls to `floor` or to the largest
    /// entry found so far is not tightened further, since it cannot raise the maximum: on a
    /// long curve of mostly gentle spans this skips most of the work.
    ///
    /// `tolerance` is that of the span bounds: [`SPAN_TOLERANCE`] for the entries of
    /// [`span_max_curvatures`](Self::span_max_curvatures), [`crate::CURVATURE_TOLERANCE`] for
    /// [`max_curvature`](Self::max_curvature)'s.
    pub(crate) fn max_span_curvature(
        &self,
        skip: impl Fn(usize) -> bool,
        floor: f64,
        tolerance: f64,
    ) -> f64 {
        let mut max = 0.0_f64;
        for s in 0..self.control_points.len() - self.degree {
            if !skip(s) {
                max = max.max(self.span_bound(self.degree + s, floor.max(max), tolerance));
            }
        }
        max
    }

    /// As [`max_span_curvature`](Self::max_span_curvature) over the span offsets `spans`, taken
    /// in that order, starting from `floor`: the largest bound above `floor` and the offset of
    /// its span, or `(floor, None)` when no span exceeds it. Searching the likely sharpest span
    /// first lets every later span stop at its first bound below that one.
    pub(crate) fn sharpest_of_spans(
        &self,
        spans: impl IntoIterator<Item = usize>,
        floor: f64,
        tolerance: f64,
    ) -> (f64, Option<usize>) {
        let mut best = (floor, None);
        for s in spans {
            let k = self.span_bound(self.degree + s, best.0, tolerance);
            if k > best.0 {
                best = (k, Some(s));
            }
        }
        best
    }

    /// Span `span`'s curvature bound to `tolerance`, or some bound at most `floor` once one
    /// falls to it (∞ at a cusp, 0 for an empty span).
    fn span_bound(&self, span: usize, floor: f64, tolerance: f64) -> f64 {
        let (a, b) = (self.knots[span], self.knots[span + 1]);
        if b > a {
            let k = self
                .max_curvature_in_span_above(span, a, b, tolerance, floor)
                .0;
            if k.is_nan() { f64::INFINITY } else { k }
        } else {
            0.0
        }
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
        self.max_curvature_in_span_above(span, a, b, tolerance, f64::NEG_INFINITY)
    }

    /// As [`max_curvature_in_span`](Self::max_curvature_in_span), stopping once the bound falls
    /// to `floor` ([`curvature_bound::max_curvature_above`]).
    fn max_curvature_in_span_above(
        &self,
        span: usize,
        a: f64,
        b: f64,
        tolerance: f64,
        floor: f64,
    ) -> (f64, f64) {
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
        let (kappa, t) = curvature_bound::max_curvature_above(
            &piece,
            self.degree,
            (to_t(a), to_t(b)),
            tolerance,
            floor,
        );
        (kappa, (lo + (hi - lo) * t).clamp(a, b))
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
