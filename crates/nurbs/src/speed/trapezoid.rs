//! [`trapezoidal`]: the curvature-limited trapezoidal speed profile, the baseline and fallback
//! of [`time_optimal`](super::time_optimal).

use super::grid::Grid;
use super::{ArcLengthPath, LimitNorm, SpeedLimits, Trajectory};
use crate::error::{NurbsError, Result};

/// Share of `a_max` reserved for the centripetal part in [`trapezoidal`]: `1/√2`, the square
/// inscribed in the acceleration circle, so the tangential part still has `a_max/√2` at the
/// curvature-limited speed.
const NORMAL_SHARE: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Curvature-limited trapezoidal speed profile, at rest at both ends: the baseline.
///
/// At each grid point a speed cap `b̄_k = min(v_max²/‖q'‖², NORMAL_SHARE · a_max/‖q''‖)` (the
/// classic `v_lim = min(v_max, √(a_max/κ))` with a 1/√2 share of `a_max` kept for the
/// centripetal part) and the largest tangential acceleration `A_k` allowed at any `b ≤ b̄_k`;
/// then a forward pass `b_{k+1} ≤ b_k + 2 A Δs` from rest and a backward pass
/// `b_k ≤ b_{k+1} + 2 A Δs` to rest, with `A = min(A_k, A_{k+1})`.
///
/// Without the share, the tangential budget at the cap is zero and accelerating into a curve
/// reaches `√2 a_max`. With it, the profile satisfies exactly the constraints of
/// [`time_optimal`] (checked at the same grid points, in the same norm), so the optimum is never
/// slower. On a straight path (κ = 0) it is the exact bang-coast-bang profile.
///
/// # Errors
/// [`NurbsError::InvalidInput`] for invalid `limits`, a path length that is not finite and
/// positive, a non-finite frame, or an interval whose largest curvature is NaN or unbounded
/// (as [`time_optimal`](crate::time_optimal)).
///
/// [`time_optimal`]: crate::time_optimal
pub fn trapezoidal<P: ArcLengthPath>(path: &P, limits: &SpeedLimits) -> Result<Trajectory> {
    let grid = Grid::new(path, limits)?;
    let b = trapezoid_speeds(&grid, limits);
    grid.trajectory(&b).ok_or_else(|| NurbsError::InvalidInput {
        name: "path",
        reason: "the speed cap is zero over a whole interval (infinite curvature or tangent)"
            .to_owned(),
    })
}

/// The squared speeds `b_k` of [`trapezoidal`] on `grid`.
pub(super) fn trapezoid_speeds(grid: &Grid, limits: &SpeedLimits) -> Vec<f64> {
    let n = grid.s.len();
    let a_max = limits.a_max_mps2;
    let mut b = vec![0.0; n];
    let mut a_tan = vec![0.0; n];
    for k in 0..n {
        let (d1, d2) = (grid.d1[k], grid.d2[k]);
        let curv_norm = match limits.bound {
            LimitNorm::Euclidean => d2.norm(),
            LimitNorm::PerAxis => d2.amax(),
        };
        let cap = grid.b_cap[k].min(NORMAL_SHARE * a_max / curv_norm);
        // Largest A with ‖d2 b + d1 a‖ ≤ a_max for all b ∈ [0, cap], |a| ≤ A: by convexity of the
        // norm ball it suffices to check the corners (b, a) = (cap, ±A) (b = 0 is looser).
        let tangent = match limits.bound {
            LimitNorm::Euclidean => {
                // ‖d1‖² A² + 2 cap |d1·d2| A + cap² ‖d2‖² − a_max² ≤ 0, positive root.
                let qa = d1.norm_squared();
                let qb = cap * d1.dot(&d2).abs();
                let qc = (cap * cap * d2.norm_squared() - a_max * a_max).min(0.0);
                (-qb + (qb * qb - qa * qc).sqrt()) / qa
            }
            LimitNorm::PerAxis => (0..3)
                .filter(|&i| d1[i] != 0.0)
                .map(|i| ((a_max - cap * d2[i].abs()) / d1[i].abs()).max(0.0))
                .fold(f64::INFINITY, f64::min),
        };
        b[k] = cap;
        a_tan[k] = tangent;
    }
    b[0] = 0.0;
    b[n - 1] = 0.0;
    for k in 0..n - 1 {
        let step = 2.0 * grid.ds * a_tan[k].min(a_tan[k + 1]);
        b[k + 1] = b[k + 1].min(b[k] + step);
    }
    for k in (0..n - 1).rev() {
        let step = 2.0 * grid.ds * a_tan[k].min(a_tan[k + 1]);
        b[k] = b[k].min(b[k + 1] + step);
    }
    b
}
