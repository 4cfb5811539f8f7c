//! The paper's density weights (Eq. 8) with a per-waypoint curvature index, and
//! [`NurbsCurve::from_waypoints`], which fits the smoothing curve through planner waypoints.
//!
//! # Why a per-waypoint α (DESIGN.md decision 7)
//!
//! Eq. 8 reads `w_i = ((1−α)·w_low + α·w_high) / (d_obs,i + ε)` with one global α. Its numerator
//! then multiplies every weight by the same factor, and a NURBS curve does not change when all its
//! weights are scaled alike (Eq. 6 is homogeneous in the weights), so α as printed has no effect —
//! yet Figure 7 shows the curve moving with α. Here α becomes a per-waypoint *curvature index*
//! `α_i` ([`curvature_indices`]): the user's mobility setting `alpha` times how sharply the path
//! turns at waypoint i. Straight-through waypoints keep the low-mobility weight; corners gain
//! weight as `alpha` grows, and a larger weight pulls the curve toward its control point.

use nalgebra::Point3;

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
    /// - `degree`: 3 (cubic: continuous curvature, the issue's default).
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

/// The curvature index `α_i ∈ [0, 1]` of every waypoint (DESIGN.md decision 7):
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
    // Eq. 8 of the paper, α per control point (DESIGN.md decision 7).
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
///    `ln κ_max(λ) − ln bound`, which is close to linear in `λ` (a heavy control point's pull
///    grows like its weight ratio), in at most [`CONTRAST_FITS`] fits. At `λ = 0` every such
///    span meets the bound by definition, so the search always has a feasible end.
///
/// Where a span is not tight the order of consecutive weights, and with it α's pull toward the
/// sharper corners, is kept for every `λ > 0`; one tight corner no longer flattens the rest of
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
    if eq8.max_curvature().0 <= bound {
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
    let tight: Vec<bool> = flat
        .span_max_curvatures()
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
    // The sharpest span that is not tight (tight spans keep their flat shape for every λ).
    let sharpest = |curve: &NurbsCurve| {
        curve
            .span_max_curvatures()
            .iter()
            .zip(&tight)
            .filter(|&(_, &t)| !t)
            .fold(0.0, |m: f64, (&k, _)| m.max(k))
    };
    let full = fit_at(1.0)?;
    let k1 = sharpest(&full);
    if k1 <= bound {
        return Ok(full);
    }
    // g(λ) = ln κ(λ) − ln bound: g(lo) < 0 (keeps the bound), g(hi) > 0.
    let g = |k: f64| {
        if k.is_finite() {
            (k.max(f64::MIN_POSITIVE) / bound).ln()
        } else {
            f64::INFINITY
        }
    };
    let (mut lo, mut g_lo) = (0.0, g(sharpest(&flat)));
    let mut best = flat;
    let (mut hi, mut g_hi) = (1.0, g(k1));
    let mut side = 0_i8;
    for _ in 0..CONTRAST_FITS {
        let lambda = if g_hi.is_finite() {
            (lo - g_lo * (hi - lo) / (g_hi - g_lo))
                .clamp(lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo))
        } else {
            0.5 * (lo + hi)
        };
        let curve = fit_at(lambda)?;
        let gk = g(sharpest(&curve));
        if gk <= 0.0 {
            (lo, g_lo, best) = (lambda, gk, curve);
            if side == -1 {
                g_hi *= 0.5;
            }
            side = -1;
            // Within 2 % below the bound: close enough.
            if gk > -0.02 {
                break;
            }
        } else {
            (hi, g_hi) = (lambda, gk);
            if side == 1 {
                g_lo *= 0.5;
            }
            side = 1;
        }
        if hi - lo < 1e-3 {
            break;
        }
    }
    Ok(best)
}

#[cfg(test)]
#[allow(
    clippy::float_cmp,
    reason = "exact equality checks values copied unchanged (error fields, knots, exact zeros)"
)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn config(alpha: f64) -> SmoothingConfig {
        SmoothingConfig {
            alpha,
            ..SmoothingConfig::default()
        }
    }

    /// Distance from `q` to the curve: dense sampling, then golden-section refinement around
    /// the best sample.
    fn distance_to_curve(curve: &NurbsCurve, q: &Point3<f64>) -> f64 {
        let n = 4000;
        let d = |u: f64| (curve.point(u).unwrap() - q).norm();
        let best = (0..=n)
            .map(|j| f64::from(j) / f64::from(n))
            .min_by(|&a, &b| d(a).total_cmp(&d(b)))
            .unwrap();
        let (mut lo, mut hi) = (
            (best - 1.0 / f64::from(n)).max(0.0),
            (best + 1.0 / f64::from(n)).min(1.0),
        );
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if d(a) < d(b) {
                hi = b;
            } else {
                lo = a;
            }
        }
        d(0.5 * (lo + hi))
    }

    fn zig_zag() -> Vec<Point3<f64>> {
        (0..7)
            .map(|i| Point3::new(f64::from(i) * 2.0, if i % 2 == 0 { 0.0 } else { 2.0 }, 1.0))
            .collect()
    }

    #[test]
    fn default_config_is_valid_and_matches_the_paper() {
        let c = SmoothingConfig::default();
        c.validate().unwrap();
        assert_eq!((c.degree, c.w_low, c.w_high, c.eps), (3, 0.5, 10.0, 1e-3));
        assert_eq!(c.max_curvature_per_m, None);
        assert_eq!(c.knots, KnotKind::ChordLength);
    }

    #[test]
    fn curvature_indices_follow_the_turning_angle() {
        let points = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(2.0, 1.0, 0.0),
            Point3::new(2.0, 2.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
        ];
        let a = curvature_indices(&points, 1.0).unwrap();
        assert_eq!(a[0], 0.0);
        assert_relative_eq!(
            a[1],
            0.5 * (1.0 - std::f64::consts::FRAC_1_SQRT_2),
            epsilon = 1e-12
        );
        assert_relative_eq!(
            a[2],
            0.5 * (1.0 - std::f64::consts::FRAC_1_SQRT_2),
            epsilon = 1e-12
        );
        assert_relative_eq!(a[3], 1.0, epsilon = 1e-12); // reversal
        assert_eq!(a[4], 0.0);
        // alpha = 0: all zero (low mobility).
        assert!(
            curvature_indices(&points, 0.0)
                .unwrap()
                .iter()
                .all(|&x| x == 0.0)
        );
        // Linear in alpha.
        let half = curvature_indices(&points, 0.5).unwrap();
        for (h, f) in half.iter().zip(&a) {
            assert_relative_eq!(*h, 0.5 * f, epsilon = 1e-15);
        }
    }

    #[test]
    fn weights_follow_eq_8() {
        let points = zig_zag();
        let d_obs = [0.0, 0.2, 0.0, 0.5, 1.0, 0.1, 0.0];
        let cfg = config(0.7);
        let curve = NurbsCurve::from_waypoints(&points, &d_obs, &cfg).unwrap();
        let alphas = curvature_indices(&points, 0.7).unwrap();
        for i in 0..points.len() {
            let expected = ((1.0 - alphas[i]) * 0.5 + alphas[i] * 10.0) / (d_obs[i] + 1e-3);
            assert_relative_eq!(curve.weights()[i], expected, max_relative = 1e-14);
        }
        assert_eq!(curve.control_points(), &points[..]);
    }

    #[test]
    fn curve_changes_with_alpha() {
        let points = zig_zag();
        let d_obs = [0.0; 7];
        let low = NurbsCurve::from_waypoints(&points, &d_obs, &config(0.1)).unwrap();
        let high = NurbsCurve::from_waypoints(&points, &d_obs, &config(0.9)).unwrap();
        let params: Vec<f64> = (0..=200).map(|j| f64::from(j) / 200.0).collect();
        let (a, b) = (
            low.evaluate(&params).unwrap(),
            high.evaluate(&params).unwrap(),
        );
        let max_gap = a
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max);
        assert!(
            max_gap > 0.1,
            "max distance between the α = 0.1 and α = 0.9 curves: {max_gap} m"
        );
    }

    #[test]
    fn irregular_zig_zag_hugs_its_sharpest_corner_at_high_alpha() {
        // Turns of different sharpness: the sharpest (index 3) gains weight against the others.
        let points = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(3.0, 1.0, 0.0),
            Point3::new(6.0, 0.0, 0.0),
            Point3::new(7.0, 5.0, 0.0),
            Point3::new(8.0, 0.0, 0.0),
            Point3::new(11.0, 1.0, 0.0),
            Point3::new(14.0, 0.0, 0.0),
        ];
        let d_obs = [0.0; 7];
        let low = NurbsCurve::from_waypoints(&points, &d_obs, &config(0.1)).unwrap();
        let high = NurbsCurve::from_waypoints(&points, &d_obs, &config(0.9)).unwrap();
        let (dl, dh) = (
            distance_to_curve(&low, &points[3]),
            distance_to_curve(&high, &points[3]),
        );
        assert!(
            dl - dh > 0.1,
            "corner distance at α = 0.1: {dl} m, at α = 0.9: {dh} m"
        );
    }

    #[test]
    fn curve_moves_toward_the_sharp_corner_as_alpha_grows() {
        // Straight runs, one 135° turn at index 3.
        let points = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(4.0, 0.0, 0.0),
            Point3::new(6.0, 0.0, 0.0),
            Point3::new(4.0, 2.0, 0.0),
            Point3::new(2.0, 4.0, 0.0),
            Point3::new(0.0, 6.0, 0.0),
        ];
        let d_obs = [0.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.0];
        let distances: Vec<f64> = [0.0, 0.25, 0.5, 0.75, 1.0]
            .iter()
            .map(|&alpha| {
                let curve = NurbsCurve::from_waypoints(&points, &d_obs, &config(alpha)).unwrap();
                distance_to_curve(&curve, &points[3])
            })
            .collect();
        for w in distances.windows(2) {
            assert!(
                w[1] < w[0],
                "distance to the corner must shrink with α: {distances:?}"
            );
        }
        assert!(distances[0] - distances[4] > 0.1, "{distances:?}");
    }

    /// A zig-zag whose corners sit in free space (`d_obs = 0`, weight 500 and more) between
    /// waypoints near obstacles (weight about 5): Eq. 8 pins the curve to the free corners.
    fn pinned_zig_zag() -> (Vec<Point3<f64>>, [f64; 7]) {
        (zig_zag(), [0.0, 0.1, 0.0, 0.1, 0.0, 0.1, 0.0])
    }

    /// The largest curvature by dense sampling (an oracle for `max_curvature`).
    fn dense_max_curvature(curve: &NurbsCurve) -> f64 {
        (0..=20_000)
            .map(|j| curve.curvature(f64::from(j) / 20_000.0).unwrap())
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_curvature_bound_is_met_by_reducing_the_weight_contrast() {
        let (points, d_obs) = pinned_zig_zag();
        let eq8 = NurbsCurve::from_waypoints(&points, &d_obs, &config(0.5)).unwrap();
        let sharp = dense_max_curvature(&eq8);
        for bound in [0.5 * sharp, 5.0, 2.0] {
            assert!(
                sharp > bound,
                "Eq. 8's curve is sharper ({sharp} 1/m) than {bound}"
            );
            let cfg = SmoothingConfig {
                max_curvature_per_m: Some(bound),
                ..config(0.5)
            };
            let bounded = NurbsCurve::from_waypoints(&points, &d_obs, &cfg).unwrap();
            let kappa = dense_max_curvature(&bounded);
            assert!(kappa <= bound * (1.0 + 1e-9), "{kappa} > {bound}");
            // Not flattened further than needed: within 10 % of the bound.
            assert!(kappa > 0.9 * bound, "{kappa} far below {bound}");
            // Same control points, ends and weight order; only the contrast shrank.
            assert_eq!(bounded.control_points(), &points[..]);
            let (w, w8) = (bounded.weights(), eq8.weights());
            for i in 0..w.len() {
                for j in 0..w.len() {
                    assert_eq!(w[i] < w[j], w8[i] < w8[j], "order of weights {i}, {j}");
                }
            }
        }
        // A bound the curve already meets leaves Eq. 8 alone.
        let loose = SmoothingConfig {
            max_curvature_per_m: Some(2.0 * sharp),
            ..config(0.5)
        };
        let same = NurbsCurve::from_waypoints(&points, &d_obs, &loose).unwrap();
        assert_eq!(same.weights(), eq8.weights());
    }

    #[test]
    fn a_bound_tighter_than_the_polygon_gives_equal_weights() {
        let (points, d_obs) = pinned_zig_zag();
        let cfg = SmoothingConfig {
            max_curvature_per_m: Some(1e-3),
            ..config(0.5)
        };
        let curve = NurbsCurve::from_waypoints(&points, &d_obs, &cfg).unwrap();
        let w0 = curve.weights()[0];
        assert!(
            curve
                .weights()
                .iter()
                .all(|&w| (w - w0).abs() <= 1e-12 * w0)
        );
    }

    #[test]
    fn alpha_still_changes_a_bounded_curve() {
        let (points, d_obs) = pinned_zig_zag();
        let bounded = |alpha| {
            let cfg = SmoothingConfig {
                max_curvature_per_m: Some(3.0),
                ..config(alpha)
            };
            NurbsCurve::from_waypoints(&points, &d_obs, &cfg).unwrap()
        };
        let (low, high) = (bounded(0.1), bounded(0.9));
        let params: Vec<f64> = (0..=200).map(|j| f64::from(j) / 200.0).collect();
        let (a, b) = (
            low.evaluate(&params).unwrap(),
            high.evaluate(&params).unwrap(),
        );
        let max_gap = a
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max);
        assert!(
            max_gap > 0.05,
            "α = 0.1 and α = 0.9 bounded curves {max_gap} m apart"
        );
        assert!(dense_max_curvature(&low) <= 3.0 * (1.0 + 1e-9));
        assert!(dense_max_curvature(&high) <= 3.0 * (1.0 + 1e-9));
    }

    /// Hausdorff distance between two curves, from dense arc-length samples.
    fn curve_gap(a: &NurbsCurve, b: &NurbsCurve) -> f64 {
        let (sa, sb) = (
            a.sample_by_arc_length(2000).unwrap(),
            b.sample_by_arc_length(2000).unwrap(),
        );
        let one_way = |from: &[Point3<f64>], to: &[Point3<f64>]| {
            from.iter()
                .map(|p| {
                    to.iter()
                        .map(|q| (p - q).norm())
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max)
        };
        one_way(&sa, &sb).max(one_way(&sb, &sa))
    }

    #[test]
    fn one_tight_corner_leaves_alpha_its_effect_elsewhere() {
        // The pinned zig-zag after a hairpin that even equal weights turn sharper than 3 /m.
        let (zig, d_zig) = pinned_zig_zag();
        let points: Vec<_> = [Point3::new(-0.3, 0.6, 1.0)]
            .into_iter()
            .chain(zig)
            .collect();
        let d_obs: Vec<f64> = [0.1].into_iter().chain(d_zig).collect();
        let bound = 3.0;
        let bounded = |alpha| {
            let cfg = SmoothingConfig {
                max_curvature_per_m: Some(bound),
                ..config(alpha)
            };
            NurbsCurve::from_waypoints(&points, &d_obs, &cfg).unwrap()
        };
        let flat = {
            let (degree, knots) = (3, chord_length_knots(&points, 3).unwrap());
            NurbsCurve::new(degree, points.clone(), vec![1.0; points.len()], knots).unwrap()
        };
        let spans = flat.span_max_curvatures();
        assert!(spans[0] > bound, "the hairpin span is tight: {spans:?}");
        assert!(spans.iter().any(|&k| k < bound), "{spans:?}");
        let (low, high) = (bounded(0.1), bounded(0.9));
        // One global contrast would have flattened the whole curve; per span, α still moves it.
        let gap = curve_gap(&low, &high);
        assert!(
            gap > 0.05,
            "α = 0.1 and α = 0.9 bounded curves {gap} m apart"
        );
        for (alpha, curve) in [(0.1, &low), (0.9, &high)] {
            let k = curve.span_max_curvatures();
            // The tight span keeps the equal-weight shape; every other span keeps the bound.
            assert_relative_eq!(k[0], spans[0], max_relative = 1e-9);
            for (s, (&k, &k_flat)) in k.iter().zip(&spans).enumerate() {
                if k_flat < bound {
                    assert!(k <= bound * (1.0 + 1e-9), "span {s}: {k} > {bound}");
                }
            }
            // Consecutive weights keep Eq. 8's order wherever their ratio was not flattened.
            let alphas = curvature_indices(&points, alpha).unwrap();
            let w8 = density_weights(&d_obs, &alphas, 0.5, 10.0, 1e-3).unwrap();
            for (j, (w, e)) in curve.weights().windows(2).zip(w8.windows(2)).enumerate() {
                if w[0] != w[1] {
                    assert_eq!(w[1] > w[0], e[1] > e[0], "ratio {j}");
                }
            }
        }
    }

    #[test]
    fn clearance_bound_is_the_tightest_fillet() {
        let points = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(4.0, 0.0, 0.0),
            Point3::new(4.0, 4.0, 0.0),
            Point3::new(8.0, 8.0, 0.0),
            Point3::new(12.0, 12.0, 0.0),
        ];
        // A right angle with 0.5 m of room, a 45° turn with 0.1 m, a straight with none.
        let clearance = [1.0, 0.5, 0.1, 0.0, 1.0];
        let right = (2f64.sqrt() - 1.0) / 0.5;
        let half45 = (std::f64::consts::PI / 8.0).cos();
        let oblique = (1.0 / half45 - 1.0) / 0.1;
        let bound = clearance_curvature_bound(&points, &clearance)
            .unwrap()
            .unwrap();
        assert_relative_eq!(bound, right.max(oblique), max_relative = 1e-12);
        // With room to spare the legs limit the fillet: a right angle on 1 m legs with 10 m of
        // clearance turns at R = 0.5 m at most (tangent points half-way along each leg).
        let short = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(1.0, 3.0, 0.0),
        ];
        let legs = clearance_curvature_bound(&short, &[10.0; 3])
            .unwrap()
            .unwrap();
        assert_relative_eq!(legs, 1.0 / 0.5, max_relative = 1e-12);
        let straight = [points[0], points[1], Point3::new(9.0, 0.0, 0.0)];
        assert_eq!(
            clearance_curvature_bound(&straight, &[1.0; 3]).unwrap(),
            None
        );
        let none_left = clearance_curvature_bound(&points[..3], &[1.0, 0.0, 1.0]).unwrap();
        assert_eq!(none_left, Some(f64::INFINITY));
        assert!(matches!(
            clearance_curvature_bound(&points, &[1.0; 4]),
            Err(NurbsError::LengthMismatch {
                expected: 5,
                actual: 4,
                ..
            })
        ));
        assert!(matches!(
            clearance_curvature_bound(&points, &[1.0, f64::NAN, 1.0, 1.0, 1.0]),
            Err(NurbsError::NonFinite {
                what: "clearance_m",
                index: 1
            })
        ));
    }

    #[test]
    fn rejects_bad_max_curvature() {
        for kappa in [0.0, -1.0, f64::NAN] {
            let cfg = SmoothingConfig {
                max_curvature_per_m: Some(kappa),
                ..SmoothingConfig::default()
            };
            assert!(matches!(
                cfg.validate(),
                Err(NurbsError::InvalidInput {
                    name: "max_curvature_per_m",
                    ..
                })
            ));
        }
        let unbounded = SmoothingConfig {
            max_curvature_per_m: Some(f64::INFINITY),
            ..SmoothingConfig::default()
        };
        unbounded.validate().unwrap();
    }

    #[test]
    fn two_waypoints_give_a_straight_line() {
        let points = [Point3::new(0.0, 0.0, 0.0), Point3::new(3.0, 4.0, 0.0)];
        let curve =
            NurbsCurve::from_waypoints(&points, &[0.0, 0.3], &SmoothingConfig::default()).unwrap();
        assert_eq!(curve.degree(), 1);
        assert_relative_eq!(curve.arc_length(), 5.0, max_relative = 1e-12);
        assert_relative_eq!(curve.curvature(0.4).unwrap(), 0.0, epsilon = 1e-12);
        let three = [points[0], points[1], Point3::new(6.0, 0.0, 0.0)];
        assert_eq!(
            NurbsCurve::from_waypoints(&three, &[0.0; 3], &SmoothingConfig::default())
                .unwrap()
                .degree(),
            2
        );
    }

    #[test]
    fn clamped_uniform_knots_are_used_when_asked() {
        let cfg = SmoothingConfig {
            knots: KnotKind::ClampedUniform,
            ..SmoothingConfig::default()
        };
        let curve = NurbsCurve::from_waypoints(&zig_zag(), &[0.0; 7], &cfg).unwrap();
        assert_eq!(curve.knots(), &clamped_uniform_knots(7, 3).unwrap()[..]);
    }

    // ---- invalid input, one test per case ----

    #[test]
    fn rejects_too_few_waypoints() {
        let err =
            NurbsCurve::from_waypoints(&[Point3::origin()], &[0.0], &SmoothingConfig::default())
                .unwrap_err();
        assert!(
            matches!(err, NurbsError::TooFewWaypoints { count: 1 }),
            "{err}"
        );
        let err = NurbsCurve::from_waypoints(&[], &[], &SmoothingConfig::default()).unwrap_err();
        assert!(
            matches!(err, NurbsError::TooFewWaypoints { count: 0 }),
            "{err}"
        );
    }

    #[test]
    fn rejects_mismatched_lengths() {
        let err = NurbsCurve::from_waypoints(&zig_zag(), &[0.0; 6], &SmoothingConfig::default())
            .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::LengthMismatch {
                    expected: 7,
                    actual: 6,
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_non_finite_waypoint() {
        let mut points = zig_zag();
        points[2].z = f64::NAN;
        let err = NurbsCurve::from_waypoints(&points, &[0.0; 7], &SmoothingConfig::default())
            .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NonFinite {
                    what: "waypoint",
                    index: 2
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_non_finite_density() {
        let mut d_obs = [0.0; 7];
        d_obs[4] = f64::INFINITY;
        let err = NurbsCurve::from_waypoints(&zig_zag(), &d_obs, &SmoothingConfig::default())
            .unwrap_err();
        assert!(
            matches!(
                err,
                NurbsError::NonFinite {
                    what: "d_obs",
                    index: 4
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn rejects_density_out_of_range() {
        let mut d_obs = [0.0; 7];
        d_obs[5] = 1.5;
        let err = NurbsCurve::from_waypoints(&zig_zag(), &d_obs, &SmoothingConfig::default())
            .unwrap_err();
        assert!(
            matches!(err, NurbsError::DensityOutOfRange { index: 5, value } if value == 1.5),
            "{err}"
        );
        d_obs[5] = -0.1;
        let err = NurbsCurve::from_waypoints(&zig_zag(), &d_obs, &SmoothingConfig::default())
            .unwrap_err();
        assert!(
            matches!(err, NurbsError::DensityOutOfRange { index: 5, .. }),
            "{err}"
        );
    }

    #[test]
    fn rejects_duplicate_waypoints() {
        let mut points = zig_zag();
        points[3] = points[2];
        let err = NurbsCurve::from_waypoints(&points, &[0.0; 7], &SmoothingConfig::default())
            .unwrap_err();
        assert!(
            matches!(err, NurbsError::DuplicatePoints { index: 3, .. }),
            "{err}"
        );
    }

    #[test]
    fn rejects_degree_zero_config() {
        let cfg = SmoothingConfig {
            degree: 0,
            ..SmoothingConfig::default()
        };
        assert!(matches!(
            cfg.validate(),
            Err(NurbsError::InvalidDegree { degree: 0, .. })
        ));
        let err = NurbsCurve::from_waypoints(&zig_zag(), &[0.0; 7], &cfg).unwrap_err();
        assert!(
            matches!(err, NurbsError::InvalidDegree { degree: 0, .. }),
            "{err}"
        );
    }

    #[test]
    fn rejects_alpha_out_of_range() {
        for alpha in [-0.1, 1.1, f64::NAN] {
            let err = config(alpha).validate().unwrap_err();
            assert!(
                matches!(err, NurbsError::InvalidInput { name: "alpha", .. }),
                "{err}"
            );
        }
        assert!(matches!(
            curvature_indices(&zig_zag(), 2.0),
            Err(NurbsError::InvalidInput { name: "alpha", .. })
        ));
    }

    #[test]
    fn rejects_bad_w_low() {
        for w_low in [0.0, -1.0, f64::NAN] {
            let cfg = SmoothingConfig {
                w_low,
                ..SmoothingConfig::default()
            };
            assert!(matches!(
                cfg.validate(),
                Err(NurbsError::InvalidInput { name: "w_low", .. })
            ));
        }
    }

    #[test]
    fn rejects_w_high_below_w_low() {
        let cfg = SmoothingConfig {
            w_high: 0.4,
            ..SmoothingConfig::default()
        };
        assert!(matches!(
            cfg.validate(),
            Err(NurbsError::InvalidInput { name: "w_high", .. })
        ));
    }

    #[test]
    fn rejects_bad_eps() {
        for eps in [0.0, -1e-3, f64::INFINITY] {
            let cfg = SmoothingConfig {
                eps,
                ..SmoothingConfig::default()
            };
            assert!(matches!(
                cfg.validate(),
                Err(NurbsError::InvalidInput { name: "eps", .. })
            ));
        }
    }

    #[test]
    fn density_weights_rejects_mismatched_alphas() {
        assert!(matches!(
            density_weights(&[0.0, 0.1], &[0.0], 0.5, 10.0, 1e-3),
            Err(NurbsError::LengthMismatch {
                expected: 2,
                actual: 1,
                ..
            })
        ));
    }

    #[test]
    fn density_weights_rejects_alpha_out_of_range() {
        assert!(matches!(
            density_weights(&[0.0, 0.1], &[0.0, 1.5], 0.5, 10.0, 1e-3),
            Err(NurbsError::InvalidInput { name: "alphas", .. })
        ));
    }
}
