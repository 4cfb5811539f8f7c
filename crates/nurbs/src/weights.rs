//! The paper's density weights (Eq. 8) with a per-waypoint curvature index, and
//! [`NurbsCurve::from_waypoints`], which fits the smoothing curve through planner waypoints.
//!
//! # Why a per-waypoint α: `docs/design.md` (decision 7)
//!
//! Eq. 8 reads `w_i = ((1−α)·w_low + α·w_high) / (d_obs,i + ε)` with one global α. Its numerator
//! then multiplies every weight by the same factor, and a NURBS curve does not change when all its
//! weights are scaled alike (Eq. 6 is homogeneous in the weights), so α as printed has no effect —
//! yet Figure 7 shows the curve moving with α. Here α becomes a per-waypoint *curvature index*
//! `α_i` ([`curvature_indices`]): the user's mobility setting `alpha` times how sharply the path
//! turns at waypoint i. Straight-through waypoints keep the low-mobility weight; corners gain
//! weight as `alpha` grows, and a larger weight pulls the curve toward its control point.

use nalgebra::Point3;

use crate::curve::SPAN_TOLERANCE;
use crate::knots::{check_distinct, check_finite_points};
use crate::{
    KnotKind, MAX_DEGREE, NurbsCurve, NurbsError, Result, chord_length_knots, clamped_uniform_knots,
};

/// How [`NurbsCurve::from_waypoints`] turns waypoints into a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingConfig {
    /// Degree of the curve; lowered to `waypoints − 1` when there are too few waypoints for it.
    pub degree: usize,
    /// The user's mobility setting in `[0, 1]`: 0 smooths the most (every waypoint gets the
    /// low-mobility weight), 1 follows sharp corners most closely.
    pub alpha: f64,
    /// Numerator weight of a low-mobility waypoint, `ω_low` of Eq. 8 (> 0).
    pub w_low: f64,
    /// Numerator weight of a high-mobility waypoint, `ω_high` of Eq. 8 (≥ `w_low`).
    pub w_high: f64,
    /// `ε` of Eq. 8: keeps `d_obs + ε` away from zero (> 0).
    pub eps: f64,
    /// Knot placement.
    pub knots: KnotKind,
    /// The largest curvature the curve may have, 1/m (a minimum turning radius of its
    /// inverse), or `None` for Eq. 8 exactly as printed. When Eq. 8's weights give a sharper
    /// curve, the contrast between consecutive weights is reduced (see
    /// [`NurbsCurve::from_waypoints`]) until the bound holds; where the control polygon itself
    /// turns too tightly for it, that stretch of the curve takes equal weights (the plain
    /// B-spline's shape) and the rest keeps what contrast the bound allows, so α still acts
    /// there. The pipeline derives it from the clearance at the waypoints
    /// ([`clearance_curvature_bound`]).
    pub max_curvature_per_m: Option<f64>,
}

impl Default for SmoothingConfig {
    /// - `degree`: 3 (cubic: the lowest degree with continuous curvature).
    /// - `alpha`: 0.5 (midway; the paper leaves the mobility setting to the user).
    /// - `w_low`: 0.5 (the paper's Table 1).
    /// - `w_high`: 10 (the paper's Table 1).
    /// - `eps`: 1e-3 (the paper's ε is "a small arbitrary value"; ours is small against the
    ///   smallest non-zero density on a 26-neighbourhood, 1/26 ≈ 0.038).
    /// - `knots`: [`KnotKind::ChordLength`] (spans follow the waypoint spacing).
    /// - `max_curvature_per_m`: `None` (Eq. 8 as printed: a curve alone knows no clearance;
    ///   the pipeline sets it).
    fn default() -> Self {
        Self {
            degree: 3,
            alpha: 0.5,
            w_low: 0.5,
            w_high: 10.0,
            eps: 1e-3,
            knots: KnotKind::ChordLength,
            max_curvature_per_m: None,
        }
    }
}

impl SmoothingConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`NurbsError::InvalidDegree`] unless `1 ≤ degree ≤ MAX_DEGREE`; [`NurbsError::InvalidInput`]
    /// naming the field unless `alpha ∈ [0, 1]`, `0 < w_low ≤ w_high` and `eps > 0`, all finite.
    pub fn validate(&self) -> Result<()> {
        if self.degree == 0 || self.degree > MAX_DEGREE {
            return Err(NurbsError::InvalidDegree {
                degree: self.degree,
                max: MAX_DEGREE,
            });
        }
        check_alpha(self.alpha)?;
        check_numerators(self.w_low, self.w_high)?;
        check_eps(self.eps)?;
        if let Some(kappa) = self.max_curvature_per_m
            && (kappa <= 0.0 || kappa.is_nan())
        {
            return Err(NurbsError::InvalidInput {
                name: "max_curvature_per_m",
                reason: format!("must be positive (infinite: no bound), got {kappa}"),
            });
        }
        Ok(())
    }
}

/// Most fits [`NurbsCurve::from_waypoints`] tries while reducing the weight contrast.
const CONTRAST_FITS: usize = 8;

/// The curvature bound that lets every corner of the waypoint polyline be rounded inside the
/// free ball around it and on its own legs: `max_i max((sec(θ_i/2) − 1) / c_i, tan(θ_i/2) /
/// (ℓ_i/2))` over interior waypoints i, with `θ_i` the turning angle there, `c_i` the clearance
/// (metres) a curve may use around waypoint i without leaving free space (the pipeline uses the
/// distance to the nearest obstacle minus the UAV radius), and `ℓ_i` the shorter of its two legs.
///
/// A circular arc of radius R tangent to both legs of a corner of turning angle θ passes
/// `R·(sec(θ/2) − 1)` from the corner and touches each leg `R·tan(θ/2)` from it. So
/// `R_i = min(c_i / (sec(θ_i/2) − 1), (ℓ_i/2) / tan(θ_i/2))` is the largest turning radius whose
/// fillet stays within `c_i` of waypoint i and leaves each leg half to the neighbouring corner's
/// fillet. The bound is the curvature `1/R_i` of the corner that needs the tightest turn: a curve
/// held to it may turn every corner at least as tightly as that corner's room allows, and the
/// near-corners millimetres wide that Eq. 8's weights otherwise leave (curvature up to about
/// 115 m⁻¹ on the paper's maps) are gone. (Without the legs' limit the bound asks for turns wider
/// than short legs can hold, and even equal weights break it at most corners.)
///
/// `None` when no interior waypoint turns (nothing to round), and `Some(∞)` when a turning
/// waypoint has no clearance (`c_i ≤ 0`).
///
/// # Errors
/// [`NurbsError::LengthMismatch`] unless there is one clearance per point;
/// [`NurbsError::NonFinite`] for a NaN or infinite coordinate or a NaN clearance;
/// [`NurbsError::DuplicatePoints`] where consecutive points coincide.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use nalgebra::Point3;
///
/// // A right angle with 0.5 m of room: R = 0.5 / (√2 − 1) ≈ 1.21 m.
/// let points = [
///     Point3::new(0.0, 0.0, 0.0),
///     Point3::new(5.0, 0.0, 0.0),
///     Point3::new(5.0, 5.0, 0.0),
/// ];
/// let kappa = dastar_nurbs::clearance_curvature_bound(&points, &[1.0, 0.5, 1.0])?.unwrap();
/// assert_relative_eq!(kappa, (2f64.sqrt() - 1.0) / 0.5, epsilon = 1e-12);
/// # Ok::<(), dastar_nurbs::NurbsError>(())
/// ```
pub fn clearance_curvature_bound(
    points: &[Point3<f64>],
    clearance_m: &[f64],
) -> Result<Option<f64>> {
    if clearance_m.len() != points.len() {
        return Err(NurbsError::LengthMismatch {
            what: "clearance_m (one per waypoint)",
            expected: points.len(),
            actual: clearance_m.len(),
        });
    }
    check_finite_points(points, "waypoint")?;
    if let Some(index) = clearance_m.iter().position(|c| c.is_nan()) {
        return Err(NurbsError::NonFinite {
            what: "clearance_m",
            index,
        });
    }
    let total: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    check_distinct(points, total)?;
    let mut bound: Option<f64> = None;
    for (i, w) in points.windows(3).enumerate() {
        let (incoming, outgoing) = (w[1] - w[0], w[2] - w[1]);
        let cos_theta =
            (incoming.dot(&outgoing) / (incoming.norm() * outgoing.norm())).clamp(-1.0, 1.0);
        // sec(θ/2) − 1 from cos θ: cos(θ/2) = √((1 + cos θ)/2).
        let half_cos = (0.5 * (1.0 + cos_theta)).sqrt();
        let need = 1.0 / half_cos - 1.0; // ∞ for a reversal
        if need <= 1e-12 {
            continue; // straight on, to rounding
        }
        let c = clearance_m[i + 1];
        let in_ball = if c > 0.0 { need / c } else { f64::INFINITY };
        // The fillet's tangent points lie R·tan(θ/2) along each leg, and two fillets share an
        // interior leg. The first and last legs get half too (conservative: nothing shares them).
        let half_tan = (0.5 * (1.0 - cos_theta)).max(0.0).sqrt() / half_cos;
        let on_legs = half_tan / (0.5 * incoming.norm().min(outgoing.norm()));
        let kappa = in_ball.max(on_legs);
        bound = Some(bound.map_or(kappa, |b| b.max(kappa)));
    }
    Ok(bound)
}

fn check_alpha(alpha: f64) -> Result<()> {
    if (0.0..=1.0).contains(&alpha) {
        Ok(())
    } else {
        Err(NurbsError::InvalidInput {
            name: "alpha",
            reason: format!("must lie in [0, 1], got {alpha}"),
        })
    }
}

fn check_numerators(w_low: f64, w_high: f64) -> Result<()> {
    if !(w_low.is_finite() && w_low > 0.0) {
        return Err(NurbsError::InvalidInput {
            name: "w_low",
            reason: format!("must be positive and finite, got {w_low}"),
        });
    }
    // w_high < w_low would make higher mobility pull the curve *away* from corners.
    if !(w_high.is_finite() && w_high >= w_low) {
        return Err(NurbsError::InvalidInput {
            name: "w_high",
            reason: format!("must be finite and at least w_low = {w_low}, got {w_high}"),
        });
    }
    Ok(())
}

fn check_eps(eps: f64) -> Result<()> {
    if eps.is_finite() && eps > 0.0 {
        Ok(())
    } else {
        Err(NurbsError::InvalidInput {
            name: "eps",
            reason: format!("must be positive and finite, got {eps}"),
        })
    }
}

/// Fails on the first density that is not finite or lies outside `[0, 1]`.
fn check_densities(d_obs: &[f64]) -> Result<()> {
    for (index, &value) in d_obs.iter().enumerate() {
        if !value.is_finite() {
            return Err(NurbsError::NonFinite {
                what: "d_obs",
                index,
            });
        }
        if !(0.0..=1.0).contains(&value) {
            return Err(NurbsError::DensityOutOfRange { index, value });
        }
    }
    Ok(())
}

/// The curvature index `α_i ∈ [0, 1]` of every waypoint, as `docs/design.md` (decision 7) explains:
///
/// `α_i = alpha · (1 − cos θ_i) / 2 = alpha · sin²(θ_i / 2)`
///
/// with `θ_i` the turning angle at interior waypoint i, the angle between the incoming segment
/// `P_i − P_{i−1}` and the outgoing one `P_{i+1} − P_i` (0 straight on, π for a reversal).
/// The ends get `α_0 = α_n = 0`.
///
/// Why this shape:
/// - `alpha = 0` gives every `α_i = 0`: all numerators equal `w_low`, the low-mobility curve.
/// - For fixed `alpha`, `α_i` grows with the sharpness of the turn and is 0 on straight runs, so
///   raising `alpha` raises the weight of corners *relative* to their neighbours — the only
///   thing a NURBS curve responds to — and the curve moves toward sharp corners (Figure 7).
/// - `(1 − cos θ)/2` is computed from a dot product (no `acos`), is smooth in the points, and is
///   quadratic for small θ: the 45° jitter of grid paths (0.15) counts far less than a right
///   angle (0.5) or a hairpin (1).
/// - An end has no turn, and a clamped curve passes through it whatever its weight; a large end
///   weight would only pull the first span toward the end and away from the real corners.
///
/// # Errors
/// [`NurbsError::InvalidInput`] unless `alpha ∈ [0, 1]`; [`NurbsError::NonFinite`] for a NaN or
/// infinite coordinate; [`NurbsError::DuplicatePoints`] where consecutive points coincide (the
/// turning angle is undefined there). Fewer than 3 points have no interior: all zeros.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use nalgebra::Point3;
///
/// // Straight on, then a right angle.
/// let points = [
///     Point3::new(0.0, 0.0, 0.0),
///     Point3::new(1.0, 0.0, 0.0),
///     Point3::new(2.0, 0.0, 0.0),
///     Point3::new(2.0, 1.0, 0.0),
/// ];
/// let alphas = dastar_nurbs::curvature_indices(&points, 0.8)?;
/// assert_relative_eq!(alphas[1], 0.0);
/// assert_relative_eq!(alphas[2], 0.4, epsilon = 1e-12);
/// assert_eq!((alphas[0], alphas[3]), (0.0, 0.0));
/// # Ok::<(), dastar_nurbs::NurbsError>(())
/// ```
pub fn curvature_indices(points: &[Point3<f64>], alpha: f64) -> Result<Vec<f64>> {
    check_alpha(alpha)?;
    check_finite_points(points, "waypoint")?;
    let total: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    check_distinct(points, total)?;
    let mut alphas = vec![0.0; points.len()];
    for (i, w) in points.windows(3).enumerate() {
        let incoming = w[1] - w[0];
        let outgoing = w[2] - w[1];
        let cos_theta =
            (incoming.dot(&outgoing) / (incoming.norm() * outgoing.norm())).clamp(-1.0, 1.0);
        alphas[i + 1] = (alpha * 0.5 * (1.0 - cos_theta)).clamp(0.0, 1.0);
    }
    Ok(alphas)
}

/// The weights of Eq. 8 of the paper with a per-waypoint curvature index:
/// `w_i = ((1 − α_i)·w_low + α_i·w_high) / (d_obs,i + ε)`.
///
/// # Errors
/// [`NurbsError::LengthMismatch`] unless `alphas` has one entry per density;
/// [`NurbsError::NonFinite`] / [`NurbsError::DensityOutOfRange`] for a density that is not a
/// finite value in `[0, 1]`; [`NurbsError::InvalidInput`] for an `α_i` outside `[0, 1]`
/// (name `"alphas"`), or unless `0 < w_low ≤ w_high` and `eps > 0`.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
///
/// let w = dastar_nurbs::density_weights(&[0.0, 0.5], &[0.0, 1.0], 0.5, 10.0, 1e-3)?;
/// assert_relative_eq!(w[0], 0.5 / 1e-3);
/// assert_relative_eq!(w[1], 10.0 / 0.501);
/// # Ok::<(), dastar_nurbs::NurbsError>(())
/// ```
pub fn density_weights(
    d_obs: &[f64],
    alphas: &[f64],
    w_low: f64,
    w_high: f64,
    eps: f64,
) -> Result<Vec<f64>> {
    if alphas.len() != d_obs.len() {
        return Err(NurbsError::LengthMismatch {
            what: "alphas (one per d_obs)",
            expected: d_obs.len(),
            actual: alphas.len(),
        });
    }
    check_densities(d_obs)?;
    if let Some((index, a)) = alphas
        .iter()
        .enumerate()
        .find(|&(_, a)| !(0.0..=1.0).contains(a))
    {
        return Err(NurbsError::InvalidInput {
            name: "alphas",
            reason: format!("alphas[{index}] = {a} lies outside [0, 1]"),
        });
    }
    check_numerators(w_low, w_high)?;
    check_eps(eps)?;
    // Eq. 8 of the paper, α per control point: `docs/design.md` (decision 7).
    Ok(d_obs
        .iter()
        .zip(alphas)
        .map(|(&d, &a)| ((1.0 - a) * w_low + a * w_high) / (d + eps))
        .collect())
}

impl NurbsCurve {
    /// The smoothing curve through planner waypoints (§2.2.2 of the paper): control points are
    /// the waypoints, weights are Eq. 8 with the curvature index of [`curvature_indices`]
    /// ([`density_weights`]), knots are clamped (so the curve starts at the first waypoint and
    /// ends at the last) and placed by `config.knots`. The degree is `config.degree`, lowered to
    /// `points.len() − 1` when there are fewer waypoints than `degree + 1` (two waypoints give a
    /// straight degree-1 segment). With `config.max_curvature_per_m` set, the contrast between
    /// consecutive weights is then reduced span by span until every stretch of the curve that
    /// can meet the bound does (see [`SmoothingConfig::max_curvature_per_m`]).
    ///
    /// # Errors
    /// The errors of [`SmoothingConfig::validate`]; [`NurbsError::TooFewWaypoints`] for fewer
    /// than 2 points; [`NurbsError::LengthMismatch`] unless `d_obs` has one entry per point;
    /// [`NurbsError::NonFinite`] for a NaN or infinite coordinate or density;
    /// [`NurbsError::DensityOutOfRange`] for a density outside `[0, 1]`;
    /// [`NurbsError::DuplicatePoints`] where consecutive waypoints coincide.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_nurbs::{NurbsCurve, SmoothingConfig};
    /// use nalgebra::Point3;
    ///
    /// let points = [
    ///     Point3::new(0.0, 0.0, 1.0),
    ///     Point3::new(4.0, 0.0, 1.0),
    ///     Point3::new(4.0, 4.0, 2.0),
    ///     Point3::new(8.0, 4.0, 2.0),
    /// ];
    /// let d_obs = [0.0, 0.1, 0.1, 0.0];
    /// let curve = NurbsCurve::from_waypoints(&points, &d_obs, &SmoothingConfig::default())?;
    /// assert_eq!(curve.degree(), 3);
    /// assert_relative_eq!(curve.point(0.0)?, points[0]);
    /// assert_relative_eq!(curve.point(1.0)?, points[3]);
    /// // Smoothing cuts the corners: shorter than the polyline (4 + √17 + 4 m).
    /// assert!(curve.arc_length() < 8.0 + 17f64.sqrt());
    /// # Ok::<(), dastar_nurbs::NurbsError>(())
    /// ```
    pub fn from_waypoints(
        points: &[Point3<f64>],
        d_obs: &[f64],
        config: &SmoothingConfig,
    ) -> Result<Self> {
        config.validate()?;
        if points.len() < 2 {
            return Err(NurbsError::TooFewWaypoints {
                count: points.len(),
            });
        }
        if d_obs.len() != points.len() {
            return Err(NurbsError::LengthMismatch {
                what: "d_obs (one per waypoint)",
                expected: points.len(),
                actual: d_obs.len(),
            });
        }
        check_finite_points(points, "waypoint")?;
        check_densities(d_obs)?;
        let degree = config.degree.min(points.len() - 1);
        let alphas = curvature_indices(points, config.alpha)?;
        let weights = density_weights(d_obs, &alphas, config.w_low, config.w_high, config.eps)?;
        let knots = match config.knots {
            KnotKind::ChordLength => chord_length_knots(points, degree)?,
            KnotKind::ClampedUniform => clamped_uniform_knots(points.len(), degree)?,
        };
        let eq8 = Self::new(degree, points.to_vec(), weights.clone(), knots.clone())?;
        match config.max_curvature_per_m {
            Some(bound) if bound.is_finite() => {
                bound_curvature(eq8, points, &weights, &knots, degree, bound)
            }
            _ => Ok(eq8),
        }
    }
}

/// Reduces the contrast of `weights` until every span that equal weights bring within `bound`
/// meets it.
///
/// Contrast is measured between consecutive weights: the curve is refitted with
/// `w'_{i+1} / w'_i = (w_{i+1} / w_i)^{λ_i}`, where `λ_i = 1` keeps Eq. 8's ratio and `λ_i = 0`
/// makes the two weights equal. A knot span is shaped by its `degree + 1` control points alone,
/// so a span whose `degree` ratios are all at `λ = 0` is exactly that span of the plain
/// B-spline (the equal-weight curve), whatever the other ratios are.
///
/// 1. A span sharper than `bound` even with equal weights (the control polygon itself turns too
///    tightly there) is *tight*: its ratios are set to `λ = 0` and it keeps the equal-weight
///    shape, as the whole curve would without this per-span treatment.
/// 2. Every other ratio shares one `λ`, from 1 (Eq. 8) down to 0: the largest `λ` that keeps
///    every span that is not tight within the bound, found by regula falsi (Illinois) on
///    `ln κ_max(λ) − ln bound` over the spans that change with `λ`, in at most
///    [`CONTRAST_FITS`] fits. Each span's `ln κ` is close to linear in `λ` (a heavy control
///    point's pull grows like its weight ratio), so each secant is that of the span sharpest at
///    the infeasible end. At `λ = 0` every such span meets the bound by definition, so the
///    search always has a feasible end.
///
/// Where a span is not tight the order of consecutive weights, and with it α's pull toward the
/// sharper corners, is kept for every `λ > 0`; one tight corner does not flatten the rest of
/// the curve. The largest curvature of the result is at most the bound, or the sharpest tight
/// span's equal-weight curvature when there is one.
fn bound_curvature(
    eq8: NurbsCurve,
    points: &[Point3<f64>],
    weights: &[f64],
    knots: &[f64],
    degree: usize,
    bound: f64,
) -> Result<NurbsCurve> {
    // Only whether the curve keeps the bound matters here, so spans stop once their bound
    // falls to it.
    if eq8.max_span_curvature(|_| false, bound, crate::CURVATURE_TOLERANCE) <= bound {
        return Ok(eq8);
    }
    let log_ratios: Vec<f64> = weights.windows(2).map(|w| (w[1] / w[0]).ln()).collect();
    let fit = |lambda: &dyn Fn(usize) -> f64| {
        let mut log_w = Vec::with_capacity(points.len());
        log_w.push(0.0);
        let mut sum = 0.0;
        for (j, r) in log_ratios.iter().enumerate() {
            sum += lambda(j) * r;
            log_w.push(sum);
        }
        let top = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w = log_w.iter().map(|l| (l - top).exp()).collect();
        NurbsCurve::new(degree, points.to_vec(), w, knots.to_vec())
    };
    let flat = fit(&|_| 0.0)?;
    // Span offset s is shaped by control points s ..= s + degree, so by ratios s .. s + degree.
    // A span is tight when its bound reaches `bound`; one that falls below it needs no
    // tighter bound.
    let tight: Vec<bool> = flat
        .span_max_curvatures_above(bound.next_down())
        .iter()
        .map(|&k| k >= bound)
        .collect();
    if tight.iter().all(|&t| t) {
        return Ok(flat);
    }
    let mut tight_ratio = vec![false; log_ratios.len()];
    for s in tight
        .iter()
        .enumerate()
        .filter_map(|(s, &t)| t.then_some(s))
    {
        tight_ratio[s..s + degree].fill(true);
    }
    let fit_at = |lambda: f64| fit(&|j| if tight_ratio[j] { 0.0 } else { lambda });
    // The spans that keep their flat shape keep the bound at every λ (they are not tight), so
    // the largest λ that keeps it is where the varying spans reach it: the search runs on them.
    let mut sharpest =
        SharpestSpan::new(degree, &tight, |j| tight_ratio[j] || log_ratios[j] == 0.0);
    let full = fit_at(1.0)?;
    let (k1, mut hi_span) = sharpest.of(&full);
    if k1 <= bound {
        return Ok(full);
    }
    // g(λ) = ln κ(λ) − ln bound over the varying spans: g(lo) < 0 (keeps the bound), g(hi) > 0.
    let g = |k: f64| {
        if k.is_finite() {
            (k.max(f64::MIN_POSITIVE) / bound).ln()
        } else {
            f64::INFINITY
        }
    };
    // Each span's g is close to linear in λ, but their maximum is not: a span that barely
    // changes can be the sharpest at `lo` while a steeper one is at `hi`. So the secant is that
    // of the span sharpest at `hi`, whose value at `lo` is bounded afresh: it is where that
    // span reaches the bound, and no later than where the maximum does.
    let (mut lo, mut best) = (0.0, flat);
    let (mut hi, mut g_hi) = (1.0, g(k1));
    let mut lo_scale = 1.0;
    let mut side = 0_i8;
    for _ in 0..CONTRAST_FITS {
        let lambda = if g_hi.is_finite() {
            let g_lo = lo_scale * hi_span.map_or(0.0, |s| g(span_curvature(&best, s)));
            (lo - g_lo * (hi - lo) / (g_hi - g_lo))
                .clamp(lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo))
        } else {
            0.5 * (lo + hi)
        };
        let curve = fit_at(lambda)?;
        let (k, at) = sharpest.of(&curve);
        let gk = g(k);
        if gk <= 0.0 {
            (lo, best, lo_scale) = (lambda, curve, 1.0);
            if side == -1 {
                g_hi *= 0.5;
            }
            side = -1;
            // Within 2 % below the bound: close enough.
            if gk > -0.02 {
                break;
            }
        } else {
            (hi, g_hi, hi_span) = (lambda, gk, at);
            if side == 1 {
                lo_scale *= 0.5;
            }
            side = 1;
        }
        if hi - lo < 1e-3 {
            break;
        }
    }
    Ok(best)
}

/// The bound of the span at offset `span` of `curve`, to [`SPAN_TOLERANCE`].
fn span_curvature(curve: &NurbsCurve, span: usize) -> f64 {
    curve.sharpest_of_spans([span], 0.0, SPAN_TOLERANCE).0
}

/// The sharpest span that is not tight, over the curves of the contrast search (tight spans
/// keep their flat shape for every λ).
///
/// A span whose ratios are all at 0 for every λ (tight, or equal weights in Eq. 8 already) has
/// its flat shape in every fit (its weights differ only by a common factor), so it keeps the
/// bound in every fit and is left out. The others are searched with the sharpest of the
/// previous fit first: the sharpest moves little from one λ to the next, and every span after
/// it stops at its first bound below it.
struct SharpestSpan {
    /// Offsets of the spans whose shape changes with λ.
    varying: Vec<usize>,
    /// The offset of the sharpest varying span of the latest curve, searched first.
    first: Option<usize>,
}

impl SharpestSpan {
    /// The spans of a curve of `degree` that are not `tight` and have a ratio `j` that is not
    /// `fixed(j)`.
    fn new(degree: usize, tight: &[bool], fixed: impl Fn(usize) -> bool) -> Self {
        let varying = (0..tight.len())
            .filter(|&s| !tight[s] && !(s..s + degree).all(&fixed))
            .collect();
        Self {
            varying,
            first: None,
        }
    }

    /// The largest span bound of `curve` over the varying spans, to [`SPAN_TOLERANCE`], and the
    /// offset of its span (`(0, None)` for none).
    fn of(&mut self, curve: &NurbsCurve) -> (f64, Option<usize>) {
        let first = self.first;
        let order = first
            .into_iter()
            .chain(self.varying.iter().copied().filter(|&s| Some(s) != first));
        let (k, at) = curve.sharpest_of_spans(order, 0.0, SPAN_TOLERANCE);
        if at.is_some() {
            self.first = at;
        }
        (k, at)
    }
}

#[cfg(test)]
mod tests;
