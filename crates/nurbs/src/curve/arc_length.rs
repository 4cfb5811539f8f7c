//! Arc length of a [`NurbsCurve`]: adaptive Gauss–Legendre quadrature per knot span, a cached
//! table of panels, its inverse (the parameter at a given length) and sampling evenly in length.
//!
//! The integrand `|C'(u)|` is evaluated from each span's homogeneous Bézier control points,
//! converted once with the table (for a cubic, into power form, evaluated by Horner's rule; by
//! de Casteljau's algorithm otherwise): no divisions but one per point, where the
//! basis-function recurrence has one per basis function and level. Sampling a long curve evenly
//! in length is almost all integrand evaluations.

use nalgebra::Point3;

use crate::knots::MAX_DEGREE;
use crate::{NurbsCurve, NurbsError, Result, curvature_bound};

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

/// The homogeneous Bézier control points `(w x, w y, w z, w)` of every knot span, for the
/// arc-length integrand.
#[derive(Debug, Clone)]
struct SpeedPieces {
    degree: usize,
    /// `degree + 1` points per span, spans `degree ..= n` in order (zeros for an empty span,
    /// which no panel lies in). For a cubic, each span's points are in power form instead
    /// ([`cubic_power_form`]).
    points: Vec<[f64; 4]>,
    /// The first knot of each span.
    origin: Vec<f64>,
    /// `1 / (knot width)` of each span (0 for an empty span).
    inv_width: Vec<f64>,
}

impl SpeedPieces {
    fn new(curve: &NurbsCurve) -> Self {
        let p = curve.degree;
        let n = curve.control_points.len() - 1;
        let spans = n + 1 - p;
        let mut points = Vec::with_capacity(spans * (p + 1));
        let mut origin = Vec::with_capacity(spans);
        let mut inv_width = Vec::with_capacity(spans);
        for span in p..=n {
            let (a, b) = (curve.knots[span], curve.knots[span + 1]);
            origin.push(a);
            if a < b {
                let piece = curvature_bound::bezier_piece(
                    &curve.homogeneous,
                    &curve.knots,
                    p,
                    span,
                    (a, b),
                );
                if p == 3 {
                    points.extend_from_slice(&cubic_power_form([
                        piece[0], piece[1], piece[2], piece[3],
                    ]));
                } else {
                    points.extend_from_slice(&piece[..=p]);
                }
                inv_width.push(1.0 / (b - a));
            } else {
                points.extend(std::iter::repeat_n([0.0; 4], p + 1));
                inv_width.push(0.0);
            }
        }
        Self {
            degree: p,
            points,
            origin,
            inv_width,
        }
    }

    /// Speed `|C'(u)|` in a known non-empty span: the arc-length integrand. De Casteljau's
    /// algorithm down to the last two points `D₀`, `D₁` of the homogeneous curve `H = (A, w)` at
    /// `t`, so `H = (1 − t) D₀ + t D₁` and `H' = p (D₁ − D₀) / width`, and
    /// `C' = (A' w − A w') / w²`.
    #[inline]
    fn speed(&self, span: usize, u: f64) -> f64 {
        let p = self.degree;
        let k = span - p;
        let inv_width = self.inv_width[k];
        let t = (u - self.origin[k]) * inv_width;
        let q = &self.points[k * (p + 1)..=k * (p + 1) + p];
        // The default cubic in power form: Horner's rule for `H` and `H'`.
        if let Ok(c) = <&[[f64; 4]; 4]>::try_from(q) {
            return cubic_speed(c, t, inv_width);
        }
        casteljau_speed(q, t, inv_width)
    }

    /// The point `C(u)` in a known non-empty span of a cubic, from its power form (Horner's rule
    /// and one division per coordinate); `None` for other degrees.
    #[inline]
    fn cubic_point(&self, span: usize, u: f64) -> Option<Point3<f64>> {
        let k = span - self.degree;
        let q = &self.points[k * (self.degree + 1)..(k + 1) * (self.degree + 1)];
        let [a0, a1, a2, a3] = <&[[f64; 4]; 4]>::try_from(q).ok()?;
        let t = (u - self.origin[k]) * self.inv_width[k];
        let h: [f64; 4] = std::array::from_fn(|c| a0[c] + t * (a1[c] + t * (a2[c] + t * a3[c])));
        Some(Point3::new(h[0] / h[3], h[1] / h[3], h[2] / h[3]))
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
            .map(|(&x, w)| w * self.speed(span, centre + half * x))
            .sum();
        half * sum
    }
}

/// A cubic span's homogeneous Bézier points `P₀ … P₃` as the coefficients `[a₀, a₁, a₂, a₃]` of
/// its power form `H(t) = a₀ + a₁t + a₂t² + a₃t³`, so that Horner's rule gives `H` and `H'` in
/// five steps where de Casteljau's algorithm takes six interpolations. The two speeds agree
/// within the quadrature's 10⁻⁹ relative (tested on random spans); the largest differences,
/// about 10⁻¹⁰, are on spans 0.1 m long a kilometre from the origin, where both lose digits to
/// the cancellation in `A'w − Aw'`.
fn cubic_power_form([p0, p1, p2, p3]: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let a1 = std::array::from_fn(|c| 3.0 * (p1[c] - p0[c]));
    let a2 = std::array::from_fn(|c| 3.0 * (p2[c] - 2.0 * p1[c] + p0[c]));
    let a3 = std::array::from_fn(|c| p3[c] - 3.0 * (p2[c] - p1[c]) - p0[c]);
    [p0, a1, a2, a3]
}

/// `|C'|` at `t` of a cubic span in power form `a` ([`cubic_power_form`]) of width
/// `1 / inv_width`: `H` and `H'` by Horner's rule, then `C' = (A' w − A w') / w²`.
#[inline]
fn cubic_speed([a0, a1, a2, a3]: &[[f64; 4]; 4], t: f64, inv_width: f64) -> f64 {
    let h: [f64; 4] = std::array::from_fn(|c| a0[c] + t * (a1[c] + t * (a2[c] + t * a3[c])));
    let dh: [f64; 4] =
        std::array::from_fn(|c| inv_width * (a1[c] + t * (2.0 * a2[c] + t * 3.0 * a3[c])));
    let (w, dw) = (h[3], dh[3]);
    let x = dh[0] * w - h[0] * dw;
    let y = dh[1] * w - h[1] * dw;
    let z = dh[2] * w - h[2] * dw;
    (x * x + y * y + z * z).sqrt() / (w * w)
}

/// `|C'|` at `t` from the homogeneous Bézier points `q` of one span of width `1 / inv_width`
/// (degree `q.len() − 1`, at least 1): de Casteljau's algorithm down to the last two points.
fn casteljau_speed(q: &[[f64; 4]], t: f64, inv_width: f64) -> f64 {
    let p = q.len() - 1;
    let mut d = [[0.0; 4]; MAX_DEGREE + 1];
    d[..=p].copy_from_slice(q);
    for r in 1..p {
        for j in 0..=p - r {
            d[j] = lerp(d[j], d[j + 1], t);
        }
    }
    last_two_speed(d[0], d[1], t, p as f64 * inv_width)
}

/// `|C'|` from the last two de Casteljau points `D₀`, `D₁` of the homogeneous curve
/// `H = (A, w)`: `H = D₀ + t (D₁ − D₀)`, `H' = scale · (D₁ − D₀)`, `C' = (A' w − A w') / w²`.
#[inline]
fn last_two_speed(d0: [f64; 4], d1: [f64; 4], t: f64, scale: f64) -> f64 {
    let h = lerp(d0, d1, t);
    let dh: [f64; 4] = std::array::from_fn(|c| scale * (d1[c] - d0[c]));
    let (w, dw) = (h[3], dh[3]);
    let x = dh[0] * w - h[0] * dw;
    let y = dh[1] * w - h[1] * dw;
    let z = dh[2] * w - h[2] * dw;
    (x * x + y * y + z * z).sqrt() / (w * w)
}

#[inline]
fn lerp(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    std::array::from_fn(|c| a[c] + t * (b[c] - a[c]))
}

impl NurbsCurve {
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
        pieces: &SpeedPieces,
        span: usize,
        (a, b): (f64, f64),
        whole: f64,
        depth: u32,
        floor_m: f64,
        out: &mut Vec<(f64, f64, f64)>,
    ) {
        let mid = 0.5 * (a + b);
        let left = pieces.gauss_legendre(span, a, mid);
        let right = pieces.gauss_legendre(span, mid, b);
        let halves = left + right;
        if (halves - whole).abs() <= ARC_LENGTH_TOLERANCE * halves + floor_m
            || depth >= MAX_QUADRATURE_DEPTH
        {
            out.push((a, mid, left));
            out.push((mid, b, right));
        } else {
            Self::collect_panels(pieces, span, (a, mid), left, depth + 1, floor_m, out);
            Self::collect_panels(pieces, span, (mid, b), right, depth + 1, floor_m, out);
        }
    }

    /// The arc-length table, built once on first use (a few µs per knot span).
    fn table(&self) -> &ArcTable {
        self.arc.get_or_init(|| {
            let n = self.control_points.len() - 1;
            let pieces = SpeedPieces::new(self);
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
                let whole = pieces.gauss_legendre(span, a, b);
                Self::collect_panels(&pieces, span, (a, b), whole, 0, floor_m, &mut scratch);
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
            ArcTable {
                panels,
                total,
                pieces,
            }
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
        panel.start
            + table
                .pieces
                .gauss_legendre(panel.span, panel.a, u.min(panel.b))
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
        Ok(self.arc_length_parameters(n)?.collect())
    }

    /// The parameters of [`parameters_by_arc_length`](Self::parameters_by_arc_length), one at a
    /// time and in order, without collecting them: a caller that stops early (at the first
    /// sample that fails a test) pays only for the samples it took. Each parameter is exactly
    /// the one the collected vector holds.
    ///
    /// # Errors
    /// As [`parameters_by_arc_length`](Self::parameters_by_arc_length).
    ///
    /// # Example
    /// ```
    /// use dastar_nurbs::NurbsCurve;
    /// use nalgebra::Point3;
    ///
    /// let curve = NurbsCurve::new(
    ///     2,
    ///     vec![Point3::origin(), Point3::new(1.0, 2.0, 0.0), Point3::new(3.0, 0.0, 1.0)],
    ///     vec![1.0, 2.0, 1.0],
    ///     vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    /// )?;
    /// let first: Vec<f64> = curve.arc_length_parameters(50)?.take(10).collect();
    /// assert_eq!(first, curve.parameters_by_arc_length(50)?[..10]);
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn arc_length_parameters(&self, n: usize) -> Result<ArcLengthParameters<'_>> {
        if n < 2 {
            return Err(NurbsError::TooFewSamples { count: n });
        }
        if n > MAX_ARC_LENGTH_SAMPLES {
            return Err(NurbsError::TooManySamples {
                count: n,
                max: MAX_ARC_LENGTH_SAMPLES,
            });
        }
        Ok(ArcLengthParameters {
            curve: self,
            total: self.arc_length(),
            count: n,
            next: 0,
            known: None,
        })
    }

    /// The parameters of [`arc_length_parameters`](Self::arc_length_parameters), each with its
    /// point, one at a time and in order. The parameters are the same; the points of a cubic's
    /// interior samples come from its spans' power form, kept with the arc-length table, and
    /// agree with [`evaluate`](Self::evaluate)'s to rounding (10⁻¹² m on a curve a kilometre from
    /// the origin, tested). The ends are the curve's ends exactly.
    ///
    /// # Errors
    /// As [`parameters_by_arc_length`](Self::parameters_by_arc_length).
    ///
    /// # Example
    /// ```
    /// use dastar_nurbs::NurbsCurve;
    /// use nalgebra::Point3;
    ///
    /// let curve = NurbsCurve::new(
    ///     3,
    ///     vec![Point3::origin(), Point3::new(1.0, 2.0, 0.0), Point3::new(3.0, 0.0, 1.0),
    ///          Point3::new(4.0, 1.0, 1.0)],
    ///     vec![1.0; 4],
    ///     vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0],
    /// )?;
    /// for (u, point) in curve.arc_length_samples(20)? {
    ///     assert!((point - curve.evaluate(&[u])?[0]).norm() < 1e-12);
    /// }
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn arc_length_samples(&self, n: usize) -> Result<ArcLengthSamples<'_>> {
        Ok(ArcLengthSamples {
            parameters: self.arc_length_parameters(n)?,
        })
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

    /// The parameter at arc length `s ∈ [0, total]`: the cached table finds the quadrature
    /// panel that holds `s`, and inside it Newton's method on `s(u) − s`, safeguarded by
    /// bisection ([`invert_after`](Self::invert_after) with no known point).
    fn invert(&self, s: f64) -> f64 {
        self.invert_after(s, &mut None)
    }
}

/// A point of the curve whose arc length is known: panel `panel`, parameter `u`, length `s`
/// from the panel's start, the speed `|C'(u)|` there, and an estimate of the speed's rate of
/// change `d|C'|/du` (from the point known before it in the same span, 0 without one).
#[derive(Debug, Clone, Copy)]
struct KnownPoint {
    panel: usize,
    u: f64,
    s: f64,
    speed: f64,
    slope: f64,
}

/// The parameters of `count` points evenly spaced in arc length, in order (see
/// [`NurbsCurve::arc_length_parameters`]).
#[derive(Debug, Clone)]
pub struct ArcLengthParameters<'a> {
    curve: &'a NurbsCurve,
    total: f64,
    count: usize,
    next: usize,
    /// The lengths increase, so each inversion starts from the last point whose length it
    /// knows: a short quadrature and a close first guess instead of a search from the panel's
    /// start.
    known: Option<KnownPoint>,
}

impl ArcLengthParameters<'_> {
    /// The curve's length, which sets the spacing `length / (count − 1)`.
    pub fn total_length(&self) -> f64 {
        self.total
    }
}

impl Iterator for ArcLengthParameters<'_> {
    type Item = f64;

    fn next(&mut self) -> Option<f64> {
        let k = self.next;
        if k >= self.count {
            return None;
        }
        self.next += 1;
        let (min, max) = self.curve.domain();
        Some(if k == 0 {
            min
        } else if k + 1 == self.count {
            max
        } else {
            let s = self.total * k as f64 / (self.count - 1) as f64;
            self.curve.invert_after(s, &mut self.known)
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.count - self.next;
        (left, Some(left))
    }
}

impl ExactSizeIterator for ArcLengthParameters<'_> {}

/// The parameters of `count` points evenly spaced in arc length, in order, each with its point
/// (see [`NurbsCurve::arc_length_samples`]).
#[derive(Debug, Clone)]
pub struct ArcLengthSamples<'a> {
    parameters: ArcLengthParameters<'a>,
}

impl ArcLengthSamples<'_> {
    /// The curve's length, which sets the spacing `length / (count − 1)`.
    pub fn total_length(&self) -> f64 {
        self.parameters.total
    }
}

impl Iterator for ArcLengthSamples<'_> {
    type Item = (f64, Point3<f64>);

    fn next(&mut self) -> Option<(f64, Point3<f64>)> {
        let k = self.parameters.next;
        let u = self.parameters.next()?;
        let curve = self.parameters.curve;
        let interior = k > 0 && k + 1 < self.parameters.count;
        // The inversion leaves its panel, hence its span, in the known point; an inversion that
        // returned early (at an end, or in an empty panel) may have left an older one, so the
        // panel must hold `u`.
        let table = curve.table();
        let fast = match self.parameters.known {
            Some(p)
                if interior && (table.panels[p.panel].a..=table.panels[p.panel].b).contains(&u) =>
            {
                table.pieces.cubic_point(table.panels[p.panel].span, u)
            }
            _ => None,
        };
        Some((
            u,
            fast.unwrap_or_else(|| curve.point_in_span(curve.span_with_hint(u, curve.degree), u)),
        ))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.parameters.size_hint()
    }
}

impl ExactSizeIterator for ArcLengthSamples<'_> {}

impl NurbsCurve {
    /// The parameter at arc length `s ∈ [0, total]`, starting from `known`, the last point whose
    /// length a call found, when `s` lies at or past it in its panel, and updating it. The panel
    /// is found by stepping forward from the known one (by bisection of the table otherwise);
    /// inside it, Newton's method on `s(u) − s` with `s'(u) = |C'(u)|`, kept on a bracketing
    /// interval by bisection (so it converges even where the curve stops), to about `1e-12` of
    /// the length. Each integral starts at the last point evaluated, whose length is a sum of
    /// quadratures over pieces of the panel (each at least as accurate as the panel's own), and
    /// the first guess steps from the known point to second order, at its speed and the slope of
    /// the speed ([`second_order_step`]).
    fn invert_after(&self, s: f64, known: &mut Option<KnownPoint>) -> f64 {
        let table = self.table();
        let (min, max) = self.domain();
        if s <= 0.0 || table.panels.is_empty() {
            return min;
        }
        if s >= table.total {
            return max;
        }
        let k = match *known {
            Some(p) if table.panels[p.panel].start <= s => {
                let mut k = p.panel;
                while k + 1 < table.panels.len() && table.panels[k + 1].start <= s {
                    k += 1;
                }
                k
            }
            _ => table
                .panels
                .partition_point(|p| p.start <= s)
                .saturating_sub(1),
        };
        let e = table.panels[k];
        if e.length <= 0.0 {
            return e.a;
        }
        let target = (s - e.start).clamp(0.0, e.length);
        let tol = 1e-12 * table.total;
        // The point this call steps from, for the next point's speed slope.
        let before = known.filter(|p| table.panels[p.panel].span == e.span);
        // f(u) = s_from + ∫_from^u |C'| − target on [lo, hi] ⊆ [a, b].
        let (mut from_u, mut from_s, mut u) = match *known {
            Some(p) if p.panel == k && p.s <= target && p.speed > 0.0 => (
                p.u,
                p.s,
                p.u + second_order_step(target - p.s, p.speed, p.slope),
            ),
            _ => (e.a, 0.0, e.a + (e.b - e.a) * (target / e.length)),
        };
        let (mut lo, mut hi) = (from_u, e.b);
        if !(u >= lo && u <= hi) {
            u = 0.5 * (lo + hi);
        }
        for _ in 0..100 {
            let s_u = from_s + table.pieces.gauss_legendre(e.span, from_u, u);
            let f = s_u - target;
            let speed = table.pieces.speed(e.span, u);
            let slope = match before {
                Some(p) if u > p.u => (speed - p.speed) / (u - p.u),
                _ => 0.0,
            };
            *known = Some(KnownPoint {
                panel: k,
                u,
                s: s_u,
                speed,
                slope,
            });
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
            (from_u, from_s) = (u, s_u);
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

/// The parameter step that covers arc length `ds` from a point of speed `v > 0` whose speed
/// changes at `slope` per unit parameter: the inverse of `s(du) ≈ v·du + slope·du²/2` to second
/// order, `ds/v − slope·ds²/(2v³)`. Only a first guess, which the caller's Newton iteration
/// corrects; a correction larger than half the first-order step (a slope estimate that does
/// not hold over the step) is dropped.
#[inline]
fn second_order_step(ds: f64, v: f64, slope: f64) -> f64 {
    let first = ds / v;
    let correction = 0.5 * slope * first * first / v;
    if correction.abs() <= 0.5 * first {
        first - correction
    } else {
        first
    }
}

/// Accepted quadrature panels of the whole curve in order, with cumulative arc length.
#[derive(Debug, Clone)]
pub(super) struct ArcTable {
    panels: Vec<Panel>,
    total: f64,
    pieces: SpeedPieces,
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

#[cfg(test)]
mod tests {
    use nalgebra::Point3;

    use super::{casteljau_speed, cubic_power_form, cubic_speed};
    use crate::NurbsCurve;

    /// A clamped, uniform curve of `degree` through a wandering kilometre-long polygon 1 km from
    /// the origin, with weights from 0.5 to 2.
    fn wandering(degree: usize, n: usize) -> NurbsCurve {
        let points: Vec<Point3<f64>> = (0..n)
            .map(|i| {
                let s = i as f64;
                Point3::new(
                    1000.0 + 20.0 * s,
                    800.0 + 15.0 * (0.7 * s).sin(),
                    30.0 + 5.0 * (0.3 * s).cos(),
                )
            })
            .collect();
        let weights = (0..n)
            .map(|i| 1.25 + 0.75 * (1.3 * i as f64).sin())
            .collect();
        let spans = n - degree;
        let knots = std::iter::repeat_n(0.0, degree)
            .chain((0..=spans).map(|k| k as f64 / spans as f64))
            .chain(std::iter::repeat_n(1.0, degree))
            .collect();
        NurbsCurve::new(degree, points, weights, knots).expect("a valid curve")
    }

    /// The samples' parameters are the parameter stream's, bit for bit; their points are
    /// `evaluate`'s to rounding for a cubic (power form) and exactly for other degrees; the ends
    /// are the curve's ends exactly.
    #[test]
    fn arc_length_samples_are_the_curve_at_the_parameters() {
        for degree in [2, 3] {
            let curve = wandering(degree, 60);
            let n = 5000;
            let params: Vec<f64> = curve.arc_length_parameters(n).expect("valid").collect();
            let samples: Vec<(f64, Point3<f64>)> =
                curve.arc_length_samples(n).expect("valid").collect();
            assert_eq!(samples.len(), n);
            let points = curve.evaluate(&params).expect("in the domain");
            let mut worst = 0.0f64;
            for ((&u, &(v, point)), &exact) in params.iter().zip(&samples).zip(&points) {
                assert_eq!(u.to_bits(), v.to_bits());
                if degree != 3 {
                    assert_eq!(point, exact, "degree {degree} evaluates as evaluate does");
                }
                worst = worst.max((point - exact).norm());
            }
            assert_eq!(samples[0].1, points[0]);
            assert_eq!(samples[n - 1].1, points[n - 1]);
            assert!(worst < 1e-10, "degree {degree}: {worst:e} m from evaluate");
        }
    }

    /// The power form's speed agrees with de Casteljau's to the quadrature's tolerance on random
    /// cubic spans 0.1–20 m long up to a kilometre from the origin, weights from 0.2 to 5,
    /// across the span.
    #[test]
    fn cubic_power_form_speed_matches_de_casteljau() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            // A span some metres long, up to a kilometre from the origin.
            let base = [0, 1, 2].map(|_| 1000.0 * next());
            let size = 0.1 + 20.0 * next();
            let points: [[f64; 4]; 4] = std::array::from_fn(|_| {
                let w = 0.2 + 4.8 * next();
                let x = base.map(|b| b + size * next());
                [w * x[0], w * x[1], w * x[2], w]
            });
            let inv_width = 1.0 / (0.01 + 10.0 * next());
            let power = cubic_power_form(points);
            for n in 0..=16 {
                let t = f64::from(n) / 16.0;
                let exact = casteljau_speed(&points, t, inv_width);
                let power = cubic_speed(&power, t, inv_width);
                worst = worst.max((power - exact).abs() / exact.max(1e-300));
            }
        }
        assert!(worst < 1e-9, "relative difference up to {worst:e}");
    }
}
