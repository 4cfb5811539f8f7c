//! [`time_optimal`](super::time_optimal)'s program solved by a log-barrier interior-point
//! method whose Newton systems are tridiagonal.
//!
//! Every term of the program couples at most two neighbouring grid points: the interval time
//! `2Δs / (√b_k + √b_{k+1})`, the interval-end accelerations `‖q''_j b_j + q'_j a_k‖ ≤ a_max`
//! with `a_k = (b_{k+1} − b_k)/(2Δs)`, and the per-point caps `0 ≤ b_k ≤ v_max²/‖q'‖²`. The
//! duration is convex in `b` (`1/(√x + √y)` is the reciprocal of a positive concave function),
//! and so is each constraint, so the problem is the same convex program clarabel solves in
//! [`socp`](super::socp), without its auxiliary variables and cones. Written over `b` alone,
//! the Hessian of the duration plus the logarithmic barrier of the constraints is tridiagonal:
//! one Newton step costs `O(N)` with no factorisation to order or allocate.
//!
//! The method is the barrier method of Boyd & Vandenberghe (2004, "Convex Optimization",
//! §11.3): minimise `t·T(b) − Σ log h_i(b)` by damped Newton steps, for `t` growing by
//! [`GROWTH`] until the duality-gap bound `m/t` (m barrier terms) is at most [`GAP`] of the
//! duration. It starts strictly inside, from the feasible trapezoidal profile scaled by
//! [`START_SCALE`] (accelerations scale with `b`), and every iterate stays strictly inside.

use nalgebra::Vector3;

use super::grid::Grid;
use super::socp::Units;
use super::{LimitNorm, SpeedLimits};

/// The duality-gap bound the method stops at, relative to the duration: the result's duration
/// is within this share of the program's optimum (clarabel stops at `1e-6`).
const GAP: f64 = 1e-7;

/// Factor by which the barrier weight `t` grows between centrings.
const GROWTH: f64 = 50.0;

/// Most Newton steps per centring; a centring that has not converged by then goes on with
/// the next `t` (its point is still strictly feasible).
const CENTRING_STEPS: usize = 50;

/// Most Newton steps in all; beyond this the method gives up (and clarabel takes over).
const TOTAL_STEPS: usize = 400;

/// Newton decrement `λ²/2` below which a point counts as centred.
const CENTRED: f64 = 1e-7;

/// Share of the duality gap a centring may leave in the duration (see [`CENTRED`]).
const CENTRED_SHARE: f64 = 1e-2;

/// Share of the trapezoidal profile's squared speeds the method starts from: strictly inside
/// every constraint, as the accelerations scale with `b`.
const START_SCALE: f64 = 0.5;

/// Share of the way to the nearest constraint a Newton step may go at most.
const FRACTION_TO_BOUNDARY: f64 = 0.99;

/// Most halvings of a Newton step in its line search.
const HALVINGS: usize = 30;

/// The program on a grid, in [`Units`] (every limit 1).
struct Chain {
    /// Grid spacing Δs in units of length.
    ds: f64,
    /// Cap on `b_k` per grid point (∞ where the tangent vanishes).
    cap: Vec<f64>,
    /// Per interval k, the coefficients `(u, w)` of the acceleration `u b_k + w b_{k+1}` at its
    /// start and then at its end.
    accel: Vec<[Vector3<f64>; 4]>,
    bound: LimitNorm,
}

/// `Σ ln h_i` with one logarithm per many terms: the product is carried and folded into the
/// sum only before it could leave the normal range of `f64` (the logarithms dominate the
/// evaluation otherwise).
#[derive(Default)]
struct LogSum {
    folded: f64,
    product: Option<f64>,
}

impl LogSum {
    /// Adds `ln h` (`h > 0`).
    fn add(&mut self, h: f64) {
        if !(1e-100..=1e100).contains(&h) {
            self.folded += h.ln();
            return;
        }
        let product = self.product.map_or(h, |p| p * h);
        if (1e-150..=1e150).contains(&product) {
            self.product = Some(product);
        } else {
            self.folded += product.ln();
            self.product = None;
        }
    }

    fn total(&self) -> f64 {
        self.folded + self.product.map_or(0.0, f64::ln)
    }
}

/// Gradient and tridiagonal Hessian of the barrier function, indexed by grid point (the end
/// points, fixed at rest, are carried along and ignored).
struct Derivatives {
    grad: Vec<f64>,
    diag: Vec<f64>,
    /// `off[k]` couples grid points k and k + 1.
    off: Vec<f64>,
}

impl Derivatives {
    fn zeroed(n: usize) -> Self {
        Self {
            grad: vec![0.0; n],
            diag: vec![0.0; n],
            off: vec![0.0; n],
        }
    }

    fn clear(&mut self) {
        self.grad.fill(0.0);
        self.diag.fill(0.0);
        self.off.fill(0.0);
    }

    /// Adds `gradient · c` to the gradient and `curvature · c cᵀ` to the Hessian for a term of
    /// `(b_k, b_{k+1})` with coefficient vector `c = (c0, c1)` (a rank-one term).
    fn add_pair(&mut self, k: usize, c: [f64; 2], gradient: f64, curvature: f64) {
        self.grad[k] += gradient * c[0];
        self.grad[k + 1] += gradient * c[1];
        self.diag[k] += curvature * c[0] * c[0];
        self.diag[k + 1] += curvature * c[1] * c[1];
        self.off[k] += curvature * c[0] * c[1];
    }
}

impl Chain {
    fn new(grid: &Grid, limits: &SpeedLimits, units: Units) -> Self {
        let ds = grid.ds / units.length_m;
        let inv2ds = 1.0 / (2.0 * ds);
        let scaled = |j: usize| (grid.d1[j], grid.d2[j] * units.length_m);
        let accel = (0..grid.intervals())
            .map(|k| {
                let (d1k, d2k) = scaled(k);
                let (d1e, d2e) = scaled(k + 1);
                [
                    d2k - d1k * inv2ds,
                    d1k * inv2ds,
                    -d1e * inv2ds,
                    d2e + d1e * inv2ds,
                ]
            })
            .collect();
        Self {
            ds,
            cap: grid.b_cap.iter().map(|c| c / units.b).collect(),
            accel,
            bound: limits.bound,
        }
    }

    /// Number of grid points.
    fn points(&self) -> usize {
        self.cap.len()
    }

    /// Number of logarithmic barrier terms (the `m` of the gap bound `m/t`).
    fn barrier_terms(&self) -> usize {
        let n = self.points();
        let interior = n - 2;
        let caps = self.cap[1..n - 1].iter().filter(|c| c.is_finite()).count();
        let per_end = match self.bound {
            LimitNorm::Euclidean => 1,
            LimitNorm::PerAxis => 6,
        };
        interior + caps + 2 * (n - 1) * per_end
    }

    /// The duration `T(b)` and the barrier function `t·T(b) − Σ log h_i(b)`, or `None` when `b`
    /// is not strictly inside every constraint (or not a number); with `derivatives`, also its
    /// gradient and Hessian there.
    fn evaluate(
        &self,
        b: &[f64],
        t: f64,
        mut derivatives: Option<&mut Derivatives>,
    ) -> Option<(f64, f64)> {
        let n = self.points();
        if let Some(d) = derivatives.as_deref_mut() {
            d.clear();
        }
        let mut duration = 0.0;
        let mut barrier = LogSum::default();
        for (k, (&x, &cap)) in b.iter().zip(&self.cap).enumerate().take(n - 1).skip(1) {
            if !(x > 0.0 && x < cap) {
                return None;
            }
            barrier.add(x);
            let mut gradient = -1.0 / x;
            let mut curvature = 1.0 / (x * x);
            if cap.is_finite() {
                let h = cap - x;
                barrier.add(h);
                gradient += 1.0 / h;
                curvature += 1.0 / (h * h);
            }
            if let Some(d) = derivatives.as_deref_mut() {
                d.grad[k] += gradient;
                d.diag[k] += curvature;
            }
        }
        let weight = 2.0 * self.ds * t;
        for k in 0..n - 1 {
            let (x, y) = (b[k], b[k + 1]);
            let (p, q) = (x.sqrt(), y.sqrt());
            let r = p + q;
            duration += 2.0 * self.ds / r;
            if let Some(d) = derivatives.as_deref_mut() {
                // 1/(√x + √y): ∂x = −1/(2 r² √x), ∂xx = 1/(2 r³ x) + 1/(4 r² x √x),
                // ∂xy = 1/(2 r³ √x √y); a fixed end (x = 0 at rest) has none of its own.
                let (r2, r3) = (r * r, r * r * r);
                let (inner_x, inner_y) = (k > 0, k + 1 < n - 1);
                if inner_x {
                    d.grad[k] -= weight / (2.0 * r2 * p);
                    d.diag[k] += weight * (1.0 / (2.0 * r3 * x) + 1.0 / (4.0 * r2 * x * p));
                }
                if inner_y {
                    d.grad[k + 1] -= weight / (2.0 * r2 * q);
                    d.diag[k + 1] += weight * (1.0 / (2.0 * r3 * y) + 1.0 / (4.0 * r2 * y * q));
                }
                if inner_x && inner_y {
                    d.off[k] += weight / (2.0 * r3 * p * q);
                }
            }
            for [u, w] in [
                [self.accel[k][0], self.accel[k][1]],
                [self.accel[k][2], self.accel[k][3]],
            ] {
                let v = u * x + w * y;
                match self.bound {
                    LimitNorm::Euclidean => {
                        let h = 1.0 - v.norm_squared();
                        if h.is_nan() || h <= 0.0 {
                            return None;
                        }
                        barrier.add(h);
                        if let Some(d) = derivatives.as_deref_mut() {
                            // −log(1 − ‖u x + w y‖²): gradient 2 Jᵀv / h, Hessian
                            // 2 JᵀJ / h + 4 (Jᵀv)(Jᵀv)ᵀ / h² with J = [u w].
                            let (gu, gw) = (u.dot(&v), w.dot(&v));
                            d.grad[k] += 2.0 * gu / h;
                            d.grad[k + 1] += 2.0 * gw / h;
                            let h2 = h * h;
                            d.diag[k] += 2.0 * u.norm_squared() / h + 4.0 * gu * gu / h2;
                            d.diag[k + 1] += 2.0 * w.norm_squared() / h + 4.0 * gw * gw / h2;
                            d.off[k] += 2.0 * u.dot(&w) / h + 4.0 * gu * gw / h2;
                        }
                    }
                    LimitNorm::PerAxis => {
                        for axis in 0..3 {
                            for sign in [1.0, -1.0] {
                                let h = 1.0 - sign * v[axis];
                                if h.is_nan() || h <= 0.0 {
                                    return None;
                                }
                                barrier.add(h);
                                if let Some(d) = derivatives.as_deref_mut() {
                                    let c = [sign * u[axis], sign * w[axis]];
                                    d.add_pair(k, c, 1.0 / h, 1.0 / (h * h));
                                }
                            }
                        }
                    }
                }
            }
        }
        let value = t * duration - barrier.total();
        value.is_finite().then_some((duration, value))
    }
}

impl Chain {
    /// The largest `α` for which `b + α·step` stays inside every constraint (∞ when none
    /// limits it), from a strictly feasible `b`.
    fn max_step(&self, b: &[f64], step: &[f64]) -> f64 {
        let n = self.points();
        let mut alpha = f64::INFINITY;
        for k in 1..n - 1 {
            let (x, dx) = (b[k], step[k]);
            if dx < 0.0 {
                alpha = alpha.min(-x / dx);
            } else if dx > 0.0 && self.cap[k].is_finite() {
                alpha = alpha.min((self.cap[k] - x) / dx);
            }
        }
        for k in 0..n - 1 {
            let (x, y, dx, dy) = (b[k], b[k + 1], step[k], step[k + 1]);
            for [u, w] in [
                [self.accel[k][0], self.accel[k][1]],
                [self.accel[k][2], self.accel[k][3]],
            ] {
                let (v, dv) = (u * x + w * y, u * dx + w * dy);
                match self.bound {
                    LimitNorm::Euclidean => {
                        alpha = alpha.min(first_root(
                            dv.norm_squared(),
                            2.0 * v.dot(&dv),
                            v.norm_squared() - 1.0,
                        ));
                    }
                    LimitNorm::PerAxis => {
                        for axis in 0..3 {
                            // 1 ∓ (v + α dv) ≥ 0 on both sides.
                            let (vi, di) = (v[axis], dv[axis]);
                            if di > 0.0 {
                                alpha = alpha.min((1.0 - vi) / di);
                            } else if di < 0.0 {
                                alpha = alpha.min((1.0 + vi) / -di);
                            }
                        }
                    }
                }
            }
        }
        alpha
    }
}

/// The positive root of `A α² + B α + C` for `A ≥ 0` and `C < 0` (∞ when there is none),
/// computed without cancellation.
fn first_root(a: f64, b: f64, c: f64) -> f64 {
    if a == 0.0 {
        return if b > 0.0 { -c / b } else { f64::INFINITY };
    }
    let q = -0.5 * (b + b.signum() * (b * b - 4.0 * a * c).sqrt());
    if b >= 0.0 { c / q } else { q / a }
}

/// Solves the tridiagonal system `H Δ = −g` over the interior grid points into `step` by
/// Gaussian elimination without pivoting (H is positive definite: a convex function plus the
/// barrier of the strictly positive caps); `None` when a pivot is not positive.
fn newton_step(d: &Derivatives, pivots: &mut [f64], step: &mut [f64]) -> Option<()> {
    let n = d.grad.len();
    step.fill(0.0);
    // Forward elimination: pivots[k] is the k-th diagonal of D in H = L D Lᵀ, step holds L⁻¹(−g).
    for k in 1..n - 1 {
        let (mut pivot, mut rhs) = (d.diag[k], -d.grad[k]);
        if k > 1 {
            let l = d.off[k - 1] / pivots[k - 1];
            pivot -= l * d.off[k - 1];
            rhs -= l * step[k - 1];
        }
        if !(pivot > 0.0 && pivot.is_finite()) {
            return None;
        }
        pivots[k] = pivot;
        step[k] = rhs;
    }
    for k in (1..n - 1).rev() {
        let mut x = step[k];
        if k + 1 < n - 1 {
            x -= d.off[k] * step[k + 1];
        }
        step[k] = x / pivots[k];
    }
    step.iter().all(|s| s.is_finite()).then_some(())
}

/// The optimal squared speeds `b_k` in m²/s² (ends 0), starting from the feasible
/// `trapezoid`; `None` when the start is not strictly inside or the method does not converge.
pub(super) fn solve(
    grid: &Grid,
    limits: &SpeedLimits,
    units: Units,
    trapezoid: &[f64],
) -> Option<Vec<f64>> {
    let chain = Chain::new(grid, limits, units);
    let n = chain.points();
    let mut b: Vec<f64> = trapezoid
        .iter()
        .map(|x| START_SCALE * x / units.b)
        .collect();
    let mut trial = b.clone();
    // The derivatives at `b` and at the trial point: an accepted trial's are the next step's.
    let (mut derivatives, mut at_trial) = (Derivatives::zeroed(n), Derivatives::zeroed(n));
    let (mut pivots, mut step) = (vec![0.0; n], vec![0.0; n]);
    let m = chain.barrier_terms() as f64;

    let (duration, _) = chain.evaluate(&b, 1.0, None)?;
    let mut t = m / duration;
    let mut steps = 0;
    loop {
        let (mut duration, mut value) = chain.evaluate(&b, t, Some(&mut derivatives))?;
        for _ in 0..CENTRING_STEPS {
            newton_step(&derivatives, &mut pivots, &mut step)?;
            let slope: f64 = (1..n - 1).map(|k| derivatives.grad[k] * step[k]).sum();
            steps += 1;
            // λ²/2 bounds the barrier function's excess over its minimum, so the duration's
            // excess over the centre's is about λ²/(2t): a small share of the gap suffices
            // (and at large t, rounding hides finer steps).
            if -slope / 2.0 <= CENTRED.max(CENTRED_SHARE * GAP * t * duration)
                || steps > TOTAL_STEPS
            {
                break;
            }
            // Fraction to the boundary: the barrier is infinite there.
            let mut alpha = (FRACTION_TO_BOUNDARY * chain.max_step(&b, &step)).min(1.0);
            let mut moved = false;
            for _ in 0..HALVINGS {
                for k in 1..n - 1 {
                    trial[k] = b[k] + alpha * step[k];
                }
                if let Some((next_duration, next)) = chain.evaluate(&trial, t, Some(&mut at_trial))
                    && next <= value + 0.25 * alpha * slope
                {
                    (duration, value) = (next_duration, next);
                    moved = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !moved {
                // Rounding: the step no longer lowers the barrier function; the point is
                // centred as far as it can tell.
                break;
            }
            std::mem::swap(&mut b, &mut trial);
            std::mem::swap(&mut derivatives, &mut at_trial);
        }
        if steps > TOTAL_STEPS {
            return None;
        }
        if m / t <= GAP * duration {
            break;
        }
        t *= GROWTH;
    }
    for x in &mut b {
        *x *= units.b;
    }
    Some(b)
}

#[cfg(test)]
mod tests;
