//! Knot vectors (clamped uniform, chord-length averaging) and the B-spline basis functions
//! evaluated on them (Piegl & Tiller, *The NURBS Book*, 2nd ed., algorithms A2.1–A2.3).

use nalgebra::Point3;

use crate::{NurbsError, Result};

/// The largest supported degree. Basis functions live in stack buffers of `MAX_DEGREE + 1`
/// entries, so evaluation never allocates; path smoothing uses degree 3, and CAD rarely goes
/// past 7.
pub const MAX_DEGREE: usize = 10;

/// How [`crate::NurbsCurve::from_waypoints`] places the knots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KnotKind {
    /// Parameters by chord length, knots by averaging them ([`chord_length_knots`]):
    /// spans follow the spacing of the waypoints, so a long leg does not get squeezed into
    /// the same parameter interval as a short one. The default.
    #[default]
    ChordLength,
    /// Evenly spaced interior knots ([`clamped_uniform_knots`]), ignoring the geometry.
    ClampedUniform,
}

/// Checks a degree against `1..=MAX_DEGREE` and the number of control points against `degree + 1`.
pub(crate) fn check_degree_and_count(count: usize, degree: usize) -> Result<()> {
    if degree == 0 || degree > MAX_DEGREE {
        return Err(NurbsError::InvalidDegree {
            degree,
            max: MAX_DEGREE,
        });
    }
    if count < degree + 1 {
        return Err(NurbsError::TooFewControlPoints { count, degree });
    }
    Ok(())
}

/// The clamped uniform knot vector on `[0, 1]` for `count` control points of degree `degree`:
/// `degree + 1` zeros, the interior knots `j / (count − degree)` for `j = 1..count − degree`, and
/// `degree + 1` ones (`count + degree + 1` knots in all).
///
/// # Errors
/// [`NurbsError::InvalidDegree`] if `degree` is 0 or above [`MAX_DEGREE`];
/// [`NurbsError::TooFewControlPoints`] if `count < degree + 1`.
///
/// # Example
/// ```
/// let knots = dastar_nurbs::clamped_uniform_knots(5, 2)?;
/// assert_eq!(knots, vec![0.0, 0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0, 1.0]);
/// # Ok::<(), dastar_nurbs::NurbsError>(())
/// ```
pub fn clamped_uniform_knots(count: usize, degree: usize) -> Result<Vec<f64>> {
    check_degree_and_count(count, degree)?;
    let spans = count - degree;
    let mut knots = Vec::with_capacity(count + degree + 1);
    knots.extend(std::iter::repeat_n(0.0, degree + 1));
    knots.extend((1..spans).map(|j| j as f64 / spans as f64));
    knots.extend(std::iter::repeat_n(1.0, degree + 1));
    Ok(knots)
}

/// Chord-length parameters `ū_k ∈ [0, 1]` of a polyline (Piegl & Tiller Eq. 9.4–9.5):
/// `ū_0 = 0`, `ū_k = ū_{k−1} + |Q_k − Q_{k−1}| / d`, with `d` the polyline's length.
///
/// # Errors
/// [`NurbsError::TooFewWaypoints`] for fewer than 2 points; [`NurbsError::NonFinite`] for a NaN or
/// infinite coordinate; [`NurbsError::DuplicatePoints`] where two consecutive points coincide
/// (a chord shorter than `1e-12` of the total length, or a zero total length), because equal
/// parameters would give a zero-length knot span there.
pub fn chord_length_parameters(points: &[Point3<f64>]) -> Result<Vec<f64>> {
    if points.len() < 2 {
        return Err(NurbsError::TooFewWaypoints {
            count: points.len(),
        });
    }
    check_finite_points(points, "waypoint")?;
    let total: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    check_distinct(points, total)?;
    let mut params = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    params.push(0.0);
    for w in points.windows(2) {
        acc += (w[1] - w[0]).norm();
        params.push(acc / total);
    }
    // Rounding may leave the last parameter a few ulps away from 1; the ends must be exact.
    if let Some(last) = params.last_mut() {
        *last = 1.0;
    }
    Ok(params)
}

/// The knot vector on `[0, 1]` from chord-length parameters by averaging
/// (Piegl & Tiller Eq. 9.5 for the parameters, Eq. 9.8 for the knots): `degree + 1` zeros,
/// `u_{j+p} = (1/p) Σ_{i=j}^{j+p−1} ū_i` for `j = 1..=n−p` (with `n + 1` points), and
/// `degree + 1` ones. Interior knots are strictly increasing, so every span is non-empty.
///
/// Consecutive duplicate points are an error rather than silently skipped: skipping would leave
/// fewer knots than the caller's control points and shift every index after it.
///
/// # Errors
/// [`NurbsError::InvalidDegree`], [`NurbsError::TooFewControlPoints`] (fewer than `degree + 1`
/// points), and the errors of [`chord_length_parameters`].
///
/// # Example
/// ```
/// use nalgebra::Point3;
/// // Chords of length 1, 1 and 2: parameters 0, 1/4, 1/2, 1.
/// let points = [
///     Point3::new(0.0, 0.0, 0.0),
///     Point3::new(1.0, 0.0, 0.0),
///     Point3::new(2.0, 0.0, 0.0),
///     Point3::new(4.0, 0.0, 0.0),
/// ];
/// let knots = dastar_nurbs::chord_length_knots(&points, 2)?;
/// // One interior knot: (1/4 + 1/2) / 2.
/// assert_eq!(knots, vec![0.0, 0.0, 0.0, 0.375, 1.0, 1.0, 1.0]);
/// # Ok::<(), dastar_nurbs::NurbsError>(())
/// ```
pub fn chord_length_knots(points: &[Point3<f64>], degree: usize) -> Result<Vec<f64>> {
    if degree == 0 || degree > MAX_DEGREE {
        return Err(NurbsError::InvalidDegree {
            degree,
            max: MAX_DEGREE,
        });
    }
    if points.len() < 2 {
        return Err(NurbsError::TooFewWaypoints {
            count: points.len(),
        });
    }
    check_degree_and_count(points.len(), degree)?;
    let params = chord_length_parameters(points)?;
    let n = points.len() - 1;
    let mut knots = Vec::with_capacity(points.len() + degree + 1);
    knots.extend(std::iter::repeat_n(0.0, degree + 1));
    // Piegl & Tiller Eq. 9.8.
    for j in 1..=(n - degree) {
        let sum: f64 = params[j..j + degree].iter().sum();
        knots.push(sum / degree as f64);
    }
    knots.extend(std::iter::repeat_n(1.0, degree + 1));
    Ok(knots)
}

/// Fails on the first point with a NaN or infinite coordinate.
pub(crate) fn check_finite_points(points: &[Point3<f64>], what: &'static str) -> Result<()> {
    match points
        .iter()
        .position(|p| !p.coords.iter().all(|c| c.is_finite()))
    {
        Some(index) => Err(NurbsError::NonFinite { what, index }),
        None => Ok(()),
    }
}

/// Fails on the first pair of consecutive points closer than `1e-12 · total` (or equal, when
/// the total is zero).
pub(crate) fn check_distinct(points: &[Point3<f64>], total: f64) -> Result<()> {
    let min_chord = 1e-12 * total;
    for (k, w) in points.windows(2).enumerate() {
        let distance = (w[1] - w[0]).norm();
        if distance <= min_chord || distance == 0.0 {
            return Err(NurbsError::DuplicatePoints {
                index: k + 1,
                distance,
            });
        }
    }
    Ok(())
}

/// The knot span index `i` with `knots[i] ≤ u < knots[i+1]`, `degree ≤ i ≤ n`, for `n + 1`
/// control points; `u` at the end of the domain maps to the last non-empty span
/// (Piegl & Tiller A2.1, by binary search).
///
/// The knots must be a validated clamped vector and `u` inside the domain.
#[inline]
pub(crate) fn find_span(knots: &[f64], degree: usize, count: usize, u: f64) -> usize {
    let n = count - 1;
    if u >= knots[n + 1] {
        return n;
    }
    // Count the interior knots ≤ u: the span is the last index whose knot is ≤ u.
    degree + knots[degree + 1..=n].partition_point(|&k| k <= u)
}

/// The `degree + 1` non-zero basis functions `N_{span−p,p}(u) … N_{span,p}(u)` written into
/// `out[..=degree]` (Piegl & Tiller A2.2, the triangular Cox–de Boor scheme without divisions
/// by zero).
#[inline]
pub(crate) fn basis_funs(
    knots: &[f64],
    degree: usize,
    span: usize,
    u: f64,
    out: &mut [f64; MAX_DEGREE + 1],
) {
    debug_assert!(degree <= MAX_DEGREE, "degree {degree} above MAX_DEGREE");
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    out[0] = 1.0;
    for j in 1..=degree {
        raise_degree(knots, span, u, j, (&mut left, &mut right), out);
    }
}

/// One row of the A2.2 triangle: raises the non-zero basis functions in `n` from degree `j − 1`
/// to `j` at `u` in span `span`, first extending the knot differences `left` and `right` to `j`.
#[inline]
fn raise_degree(
    knots: &[f64],
    span: usize,
    u: f64,
    j: usize,
    (left, right): (&mut [f64; MAX_DEGREE + 1], &mut [f64; MAX_DEGREE + 1]),
    n: &mut [f64; MAX_DEGREE + 1],
) {
    left[j] = u - knots[span + 1 - j];
    right[j] = knots[span + j] - u;
    let mut saved = 0.0;
    for r in 0..j {
        // knots[span+r+1] − knots[span+1−j+r] > 0 because the span is non-empty.
        let temp = n[r] / (right[r + 1] + left[j - r]);
        n[r] = saved + right[r + 1] * temp;
        saved = left[j - r] * temp;
    }
    n[j] = saved;
}

/// The non-zero basis functions and their derivatives up to `order` (≤ 2):
/// `ders[k][j] = d^k/du^k N_{span−p+j,p}(u)`.
///
/// One pass of the A2.2 triangle keeps the rows of degree `p − 1` and `p − 2`, and the
/// derivatives follow from Piegl & Tiller Eq. 2.9,
/// `N'_{i,p} = p·N_{i,p−1}/(u_{i+p} − u_i) − p·N_{i+1,p−1}/(u_{i+p+1} − u_{i+1})`, applied once
/// for the first and twice for the second derivative. Same values as A2.3 (the tests check it
/// against `ders_basis_funs`, kept as their oracle) without A2.3's `(p+1)²` table, which dominated the cost at
/// [`MAX_DEGREE`]-sized stack buffers. Every denominator spans the non-empty knot span, so none
/// is zero.
#[inline]
pub(crate) fn basis_and_derivatives(
    knots: &[f64],
    degree: usize,
    span: usize,
    u: f64,
    order: usize,
    ders: &mut [[f64; MAX_DEGREE + 1]; 3],
) {
    debug_assert!(degree <= MAX_DEGREE, "degree {degree} above MAX_DEGREE");
    debug_assert!(order <= 2, "derivative order {order} above 2");
    let p = degree;
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    // Rows of the triangle at degree p − 1 and p − 2 (whole-array copies: fixed size, no memmove).
    let mut low1 = [0.0; MAX_DEGREE + 1];
    let mut low2 = [0.0; MAX_DEGREE + 1];
    let mut n = [0.0; MAX_DEGREE + 1];
    n[0] = 1.0;
    if p == 1 {
        low1 = n;
    } else if p == 2 {
        low2 = n;
    }
    for j in 1..=p {
        raise_degree(knots, span, u, j, (&mut left, &mut right), &mut n);
        if j + 2 == p {
            low2 = n;
        } else if j + 1 == p {
            low1 = n;
        }
    }
    ders[0] = n;
    if order == 0 {
        return;
    }
    lift(knots, span, &low1, p, &mut ders[1]);
    if order >= 2 {
        if p >= 2 {
            let mut lower_first = [0.0; MAX_DEGREE + 1];
            lift(knots, span, &low2, p - 1, &mut lower_first);
            lift(knots, span, &lower_first, p, &mut ders[2]);
        } else {
            ders[2] = [0.0; MAX_DEGREE + 1];
        }
    }
}

/// Piegl & Tiller Eq. 2.9 from degree `q − 1` to `q`: `lower[m]` holds `N_{span−q+1+m, q−1}`
/// (or its derivative), `m = 0..q`; `out[r]` becomes the derivative of `N_{span−q+r, q}`,
/// `r = 0..=q`.
#[inline]
fn lift(
    knots: &[f64],
    span: usize,
    lower: &[f64; MAX_DEGREE + 1],
    q: usize,
    out: &mut [f64; MAX_DEGREE + 1],
) {
    let qf = q as f64;
    let mut carry = 0.0;
    for r in 0..q {
        // The term N_{i+1,q−1}/(u_{i+q+1} − u_{i+1}) of function r is the N_{i,q−1}/(u_{i+q} − u_i)
        // term of function r + 1.
        let i = span + r + 1 - q;
        let t = lower[r] / (knots[i + q] - knots[i]);
        out[r] = qf * (carry - t);
        carry = t;
    }
    out[q] = qf * carry;
}

/// The non-zero basis functions and their derivatives up to `order` (≤ 2):
/// `ders[k][j] = d^k/du^k N_{span−p+j,p}(u)` (Piegl & Tiller A2.3). The independent reference
/// for [`basis_and_derivatives`] in the tests.
#[cfg(test)]
pub(crate) fn ders_basis_funs(
    knots: &[f64],
    degree: usize,
    span: usize,
    u: f64,
    order: usize,
    ders: &mut [[f64; MAX_DEGREE + 1]; 3],
) {
    debug_assert!(degree <= MAX_DEGREE, "degree {degree} above MAX_DEGREE");
    debug_assert!(order <= 2, "derivative order {order} above 2");
    let p = degree;
    // ndu[j][r]: basis functions (upper triangle incl. diagonal) and knot differences (lower).
    let mut ndu = [[0.0; MAX_DEGREE + 1]; MAX_DEGREE + 1];
    let mut left = [0.0; MAX_DEGREE + 1];
    let mut right = [0.0; MAX_DEGREE + 1];
    ndu[0][0] = 1.0;
    for j in 1..=p {
        left[j] = u - knots[span + 1 - j];
        right[j] = knots[span + j] - u;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    for j in 0..=p {
        ders[0][j] = ndu[j][p];
    }
    // Derivatives above the degree vanish.
    for row in ders.iter_mut().skip(1) {
        row.fill(0.0);
    }
    let order_eff = order.min(p);
    let mut a = [[0.0; MAX_DEGREE + 1]; 2];
    for r in 0..=p {
        let (mut s1, mut s2) = (0usize, 1usize);
        a[0][0] = 1.0;
        for k in 1..=order_eff {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = p - k;
            if r >= k {
                a[s2][0] = a[s1][0] / ndu[pk + 1][r - k];
                d = a[s2][0] * ndu[r - k][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r as isize - 1 <= pk as isize {
                k - 1
            } else {
                p - r
            };
            for j in j1..=j2 {
                let idx = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                d += a[s2][j] * ndu[idx][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            std::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut factor = p as f64;
    for (k, row) in ders.iter_mut().enumerate().take(order_eff + 1).skip(1) {
        for x in &mut row[..=p] {
            *x *= factor;
        }
        factor *= (p - k) as f64;
    }
}

#[cfg(test)]
#[expect(
    clippy::float_cmp,
    reason = "exact equality checks values copied unchanged (error fields, knots, exact zeros)"
)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// Eq. 7 of the paper (Cox–de Boor), straight from the definition, with 0/0 = 0.
    fn cox_de_boor(knots: &[f64], i: usize, p: usize, u: f64, last_span: usize) -> f64 {
        if p == 0 {
            let inside = knots[i] <= u && u < knots[i + 1];
            // The closed right end belongs to the last non-empty span.
            let at_end = i == last_span && u == knots[i + 1];
            return if inside || at_end { 1.0 } else { 0.0 };
        }
        let mut value = 0.0;
        let d1 = knots[i + p] - knots[i];
        if d1 > 0.0 {
            value += (u - knots[i]) / d1 * cox_de_boor(knots, i, p - 1, u, last_span);
        }
        let d2 = knots[i + p + 1] - knots[i + 1];
        if d2 > 0.0 {
            value += (knots[i + p + 1] - u) / d2 * cox_de_boor(knots, i + 1, p - 1, u, last_span);
        }
        value
    }

    /// A clamped knot vector on [0, 1] with random interior knots of multiplicity ≤ degree.
    fn knot_vector() -> impl Strategy<Value = (usize, Vec<f64>, f64)> {
        (
            1usize..=6,
            prop::collection::vec(0.0f64..1.0, 0..8),
            0.0f64..=1.0,
        )
            .prop_map(|(p, mut interior, t)| {
                interior.sort_by(f64::total_cmp);
                // Cap the multiplicity of any interior value at p.
                let mut capped: Vec<f64> = Vec::new();
                for x in interior {
                    if x > 0.0 && capped.iter().filter(|&&y| y == x).count() < p {
                        capped.push(x);
                    }
                }
                let mut knots = vec![0.0; p + 1];
                knots.extend(capped);
                knots.extend(vec![1.0; p + 1]);
                (p, knots, t)
            })
    }

    proptest! {
        #[test]
        fn basis_is_a_partition_of_unity((p, knots, u) in knot_vector()) {
            let count = knots.len() - p - 1;
            let span = find_span(&knots, p, count, u);
            prop_assert!(knots[span] <= u && (u < knots[span + 1] || span == count - 1));
            let mut n = [0.0; MAX_DEGREE + 1];
            basis_funs(&knots, p, span, u, &mut n);
            let sum: f64 = n[..=p].iter().sum();
            prop_assert!((sum - 1.0).abs() < 1e-12, "sum {sum}");
            prop_assert!(n[..=p].iter().all(|&x| x >= -1e-15));
            // Derivatives of a partition of unity sum to zero; A2.3 order 0 equals A2.2.
            let mut ders = [[0.0; MAX_DEGREE + 1]; 3];
            basis_and_derivatives(&knots, p, span, u, 2, &mut ders);
            for j in 0..=p {
                prop_assert!((ders[0][j] - n[j]).abs() < 1e-12);
            }
            // Eq. 2.9 agrees with A2.3.
            let mut reference = [[0.0; MAX_DEGREE + 1]; 3];
            ders_basis_funs(&knots, p, span, u, 2, &mut reference);
            for k in 0..3 {
                let scale = reference[k][..=p].iter().map(|x| x.abs()).sum::<f64>().max(1.0);
                for j in 0..=p {
                    prop_assert!(
                        (ders[k][j] - reference[k][j]).abs() <= 1e-10 * scale,
                        "k = {k}, j = {j}: {} vs A2.3 {}", ders[k][j], reference[k][j]
                    );
                }
            }
            let scale: f64 = ders[1][..=p].iter().map(|x| x.abs()).sum::<f64>().max(1.0);
            prop_assert!(ders[1][..=p].iter().sum::<f64>().abs() < 1e-9 * scale);
            let scale2: f64 = ders[2][..=p].iter().map(|x| x.abs()).sum::<f64>().max(1.0);
            prop_assert!(ders[2][..=p].iter().sum::<f64>().abs() < 1e-9 * scale2);
        }

        #[test]
        fn basis_matches_cox_de_boor((p, knots, u) in knot_vector()) {
            let count = knots.len() - p - 1;
            let span = find_span(&knots, p, count, u);
            let mut n = [0.0; MAX_DEGREE + 1];
            basis_funs(&knots, p, span, u, &mut n);
            for i in 0..count {
                let expected = cox_de_boor(&knots, i, p, u, count - 1);
                let got = if i + p >= span && i <= span { n[i + p - span] } else { 0.0 };
                prop_assert!((got - expected).abs() < 1e-12, "N_{i},{p}({u}) = {got}, expected {expected}");
            }
        }
    }

    #[test]
    fn derivative_of_basis_matches_finite_differences() {
        let knots = [0.0, 0.0, 0.0, 0.0, 0.3, 0.5, 0.5, 1.0, 1.0, 1.0, 1.0];
        let (p, count) = (3, 7);
        for &u in &[0.1, 0.35, 0.42, 0.7, 0.93] {
            let span = find_span(&knots, p, count, u);
            let mut ders = [[0.0; MAX_DEGREE + 1]; 3];
            basis_and_derivatives(&knots, p, span, u, 2, &mut ders);
            let h = 1e-5;
            let (mut np, mut nm, mut n0) = (
                [0.0; MAX_DEGREE + 1],
                [0.0; MAX_DEGREE + 1],
                [0.0; MAX_DEGREE + 1],
            );
            basis_funs(&knots, p, span, u + h, &mut np);
            basis_funs(&knots, p, span, u - h, &mut nm);
            basis_funs(&knots, p, span, u, &mut n0);
            for j in 0..=p {
                assert_relative_eq!(ders[1][j], (np[j] - nm[j]) / (2.0 * h), epsilon = 1e-6);
                assert_relative_eq!(
                    ders[2][j],
                    (np[j] - 2.0 * n0[j] + nm[j]) / (h * h),
                    epsilon = 1e-3
                );
            }
        }
    }

    #[test]
    fn clamped_uniform_knots_layout() {
        let knots = clamped_uniform_knots(6, 3).unwrap();
        assert_eq!(knots.len(), 10);
        assert_eq!(&knots[..4], &[0.0; 4]);
        assert_eq!(&knots[6..], &[1.0; 4]);
        assert_relative_eq!(knots[4], 1.0 / 3.0);
        assert_relative_eq!(knots[5], 2.0 / 3.0);
        // Bezier case: no interior knots.
        assert_eq!(
            clamped_uniform_knots(2, 1).unwrap(),
            vec![0.0, 0.0, 1.0, 1.0]
        );
    }

    #[test]
    fn clamped_uniform_knots_rejects_degree_zero() {
        assert!(matches!(
            clamped_uniform_knots(4, 0),
            Err(NurbsError::InvalidDegree { degree: 0, .. })
        ));
    }

    #[test]
    fn clamped_uniform_knots_rejects_too_few_points() {
        assert!(matches!(
            clamped_uniform_knots(3, 3),
            Err(NurbsError::TooFewControlPoints {
                count: 3,
                degree: 3
            })
        ));
    }

    #[test]
    fn chord_length_knots_follow_spacing() {
        let points = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 3.0, 0.0),
            Point3::new(1.0, 3.0, 2.0),
            Point3::new(3.0, 3.0, 2.0),
        ];
        let params = chord_length_parameters(&points).unwrap();
        assert_relative_eq!(params[1], 1.0 / 8.0);
        assert_relative_eq!(params[2], 4.0 / 8.0);
        assert_relative_eq!(params[3], 6.0 / 8.0);
        let knots = chord_length_knots(&points, 3).unwrap();
        assert_eq!(knots.len(), 9);
        // One interior knot: the mean of ū_1..ū_3 (Eq. 9.8).
        assert_relative_eq!(knots[4], (1.0 + 4.0 + 6.0) / 24.0);
        assert!(knots.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn chord_length_knots_rejects_duplicate_points() {
        let points = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
        ];
        assert!(matches!(
            chord_length_knots(&points, 1),
            Err(NurbsError::DuplicatePoints { index: 2, .. })
        ));
    }

    #[test]
    fn chord_length_knots_rejects_non_finite_point() {
        let points = [Point3::new(0.0, 0.0, 0.0), Point3::new(f64::NAN, 0.0, 0.0)];
        assert!(matches!(
            chord_length_knots(&points, 1),
            Err(NurbsError::NonFinite {
                what: "waypoint",
                index: 1
            })
        ));
    }

    #[test]
    fn chord_length_knots_rejects_single_point() {
        assert!(matches!(
            chord_length_knots(&[Point3::origin()], 1),
            Err(NurbsError::TooFewWaypoints { count: 1 })
        ));
    }
}
