//! [`time_optimal`]: the minimum-time speed profile as a second-order-cone program.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT,
};
use nalgebra::Vector3;

use super::barrier;
use super::grid::Grid;
use super::trapezoid::trapezoid_speeds;
use super::{ArcLengthPath, LimitNorm, SpeedLimits, Trajectory};
use crate::error::{NurbsError, Result};

/// Minimum-time traversal of `path`, at rest at both ends, under `limits`.
///
/// The convex program of Verscheure et al. (2009) and Lipp & Boyd (2014) over `b_k = ṡ²(s_k)`:
/// minimise the duration `Σ 2Δs / (√b_k + √b_{k+1})` under the velocity and interval-end
/// acceleration limits below. It is solved first over `b` alone by a log-barrier
/// interior-point method whose Newton systems are tridiagonal (`O(N)` a step; the module
/// `speed::barrier`), from the [`trapezoidal`] profile scaled into the interior, to a
/// duality-gap bound of `1e-7` of the duration; its iterates stay strictly inside the limits.
/// Should it decline or not converge, clarabel solves the same program as a second-order-cone
/// program:
///
/// ```text
/// minimise    Σ_k 2 Δs d_k                       (= Σ 2Δs / (√b_k + √b_{k+1}) at the optimum)
/// subject to  c_k² ≤ b_k                         (SOC: ‖(2c_k, b_k − 1)‖ ≤ b_k + 1)
///             d_k (c_k + c_{k+1}) ≥ 1            (SOC: ‖(2, d_k − c_k − c_{k+1})‖ ≤ d_k + c_k + c_{k+1})
///             b_k ≤ v_max² / ‖q'(s_k)‖²          (velocity, linear in b)
///             ‖q''(s_j) b_j + q'(s_j) a_k‖ ≤ a_max   for j ∈ {k, k+1}, a_k = (b_{k+1} − b_k)/(2Δs)
///             b_0 = b_N = 0
/// ```
///
/// The acceleration bound is six linear inequalities for [`LimitNorm::PerAxis`] and, for
/// [`LimitNorm::Euclidean`], a second-order cone of dimension 3: the vector lies in the plane
/// of `q'` and `q''`, so `‖q'' b + q' a‖ = ‖R (a, b)‖` with `R` the 2×2 Cholesky factor of their
/// Gram matrix (exact, and one row per cone fewer than the 3-D vector). `a_k` and the end values
/// are substituted out, so the variables are `b_1..b_{N−1}`, `c_1..c_{N−1}` and `d_0..d_{N−1}`.
/// The program is stated in units of `v_max` and `a_max` (lengths in `v_max²/a_max`), so every
/// limit is 1; the path data (`Δs`, curvature) are scaled by the same length, which balances
/// them for ordinary paths (a near-corner's curvature stays large).
///
/// clarabel, when it runs, does so with duality-gap and feasibility tolerances of `1e-6` (a duration needs no
/// more), without its equilibration (the units above already balance the data, and it costs
/// iterations here) and without iterative refinement; should that attempt not reach `Solved`
/// or `AlmostSolved`, it solves again with clarabel's defaults. The solution is then made to
/// meet the limits to rounding rather than to the solver's tolerance: `b` is clamped into
/// `[0, v_max²/‖q'‖²]` and, if an interval-end acceleration still exceeds `a_max` by a factor
/// `r > 1`, all of `b` is divided by `r` (accelerations scale with `b`, the duration by
/// `√r`). If that leaves it slower than the [`trapezoidal`] profile, which meets the same
/// constraints, the trapezoidal one is returned: the result is never slower.
///
/// # Errors
/// - [`NurbsError::InvalidInput`] for invalid `limits` (see [`SpeedLimits::validate`]), a path
///   length that is not finite and positive, a non-finite frame, or an interval whose largest
///   curvature is NaN or unbounded (a cusp; the error names the arc lengths).
/// - [`NurbsError::SolverFailed`] when the barrier method fails and clarabel reaches neither
///   `Solved` nor `AlmostSolved` with either settings.
///
/// # Example
/// ```
/// use dastar_nurbs::{time_optimal, trapezoidal, ArcLengthPath, SpeedLimits};
/// use nalgebra::{Point3, Vector3};
///
/// /// 20 m along x.
/// struct Line;
/// impl ArcLengthPath for Line {
///     fn length(&self) -> f64 { 20.0 }
///     fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
///         (Point3::new(s, 0.0, 0.0), Vector3::x(), Vector3::zeros())
///     }
/// }
///
/// let limits = SpeedLimits { v_max_mps: 5.0, a_max_mps2: 2.0, ..SpeedLimits::default() };
/// let fast = time_optimal(&Line, &limits)?;
/// // Bang-coast-bang: accelerate 2.5 s, cruise 1.5 s at 5 m/s, brake 2.5 s: L/v + v/a = 6.5 s.
/// approx::assert_relative_eq!(fast.duration_s(), 6.5, max_relative = 0.01);
/// assert!(fast.duration_s() <= trapezoidal(&Line, &limits)?.duration_s());
/// assert!(fast.velocity[0].norm() < 1e-9 && fast.velocity[fast.len() - 1].norm() < 1e-9);
/// # Ok::<(), dastar_nurbs::NurbsError>(())
/// ```
///
/// [`trapezoidal`]: crate::trapezoidal
pub fn time_optimal<P: ArcLengthPath>(path: &P, limits: &SpeedLimits) -> Result<Trajectory> {
    let grid = Grid::new(path, limits)?;
    let units = Units::of(limits);
    let trapezoid = trapezoid_speeds(&grid, limits);
    let (mut b, status) = if let Some(b) = barrier::solve(&grid, limits, units, &trapezoid) {
        (b, "the barrier method converged".to_owned())
    } else {
        let (b, status) = clarabel_speeds(&grid, limits, units, &clarabel_attempts())?;
        (b, format!("{status:?}"))
    };

    // Interior-point round-off: into [0, cap] for the velocity, then back within a_max.
    for (bk, cap) in b.iter_mut().zip(&grid.b_cap) {
        *bk = bk.clamp(0.0, *cap);
    }
    grid.enforce_acceleration(&mut b, limits);
    // Also when the solution is not a number: the trapezoid is always feasible.
    let optimum = grid.duration_s(&b);
    if optimum.is_nan() || optimum > grid.duration_s(&trapezoid) {
        b = trapezoid;
    }
    grid.trajectory(&b).ok_or_else(|| NurbsError::SolverFailed {
        status: format!("{status}, but with zero speed over a whole interval"),
    })
}

/// The squared speeds `b_k` in m²/s² (ends 0, not yet clamped to the limits) of clarabel's
/// solution of the second-order-cone program, and its status: the first of `attempts` that
/// reaches `Solved` or `AlmostSolved`.
pub(super) fn clarabel_speeds(
    grid: &Grid,
    limits: &SpeedLimits,
    units: Units,
    attempts: &[DefaultSettings<f64>],
) -> Result<(Vec<f64>, SolverStatus)> {
    let layout = Layout {
        n_int: grid.intervals(),
    };
    let program = Program::build(grid, limits, layout, units);
    let (x, status) = program.solve(layout.n_var(), attempts)?;
    let b = (0..=layout.n_int)
        .map(|k| layout.b(k).map_or(0.0, |j| x[j] * units.b))
        .collect();
    Ok((b, status))
}

/// The units [`time_optimal`]'s program is stated in: speeds in `v_max` and accelerations in
/// `a_max`, hence lengths in `Λ = v_max² / a_max` and times in `v_max / a_max`.
#[derive(Clone, Copy)]
pub(super) struct Units {
    /// `v_max²`: the program's `b` times this is `ṡ²` in m²/s².
    pub(super) b: f64,
    /// `Λ` in metres.
    pub(super) length_m: f64,
}

impl Units {
    pub(super) fn of(limits: &SpeedLimits) -> Self {
        let b = limits.v_max_mps * limits.v_max_mps;
        Self {
            b,
            length_m: b / limits.a_max_mps2,
        }
    }
}

/// Where each variable of the program sits in clarabel's `x`: `b_1..b_{N−1}`, then
/// `c_1..c_{N−1}`, then `d_0..d_{N−1}`. The end values `b_0 = b_N = c_0 = c_N = 0` are constants.
#[derive(Clone, Copy)]
pub(super) struct Layout {
    /// Number of intervals N.
    pub(super) n_int: usize,
}

impl Layout {
    fn interior(self) -> usize {
        self.n_int - 1
    }
    pub(super) fn n_var(self) -> usize {
        2 * self.interior() + self.n_int
    }
    pub(super) fn b(self, k: usize) -> Option<usize> {
        (k >= 1 && k < self.n_int).then(|| k - 1)
    }
    fn c(self, k: usize) -> Option<usize> {
        (k >= 1 && k < self.n_int).then(|| self.interior() + k - 1)
    }
    fn d(self, k: usize) -> usize {
        2 * self.interior() + k
    }
}

/// The conic program in clarabel's form `min qᵀx  s.t.  A x + s = rhs, s ∈ K`, with `A` as
/// triplets, in [`Units`]. Each constraint row sets its slack `s = rhs − A x`.
pub(super) struct Program {
    pub(super) q: Vec<f64>,
    pub(super) rows: Vec<usize>,
    pub(super) cols: Vec<usize>,
    pub(super) vals: Vec<f64>,
    pub(super) rhs: Vec<f64>,
    pub(super) cones: Vec<SupportedConeT<f64>>,
    /// Grid spacing Δs in units of length.
    pub(super) ds: f64,
    /// `q''` per grid point, in inverse units of length.
    pub(super) d2: Vec<Vector3<f64>>,
}

/// clarabel's settings for the first attempt: see [`time_optimal`]. Measured on the pipeline
/// benchmark's ten smoothed paths (50 samples), against clarabel's defaults: the `1e-6`
/// tolerances save 8 % of the iterations, dropping equilibration another 25 % (about 11 per
/// solve instead of 16), and dropping iterative refinement a third of the time per iteration.
/// Over 1080 solves (those paths, 3 to 400 samples, both norms, `v_max` 0.1–20 m/s, `a_max`
/// 0.1–10 m/s²) every one reached `Solved`, with durations within a relative `1.4e-6` of the
/// same program with 4-row acceleration cones, stated in metres, under clarabel's defaults.
pub(super) fn fast_settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-6,
        tol_gap_rel: 1e-6,
        tol_feas: 1e-6,
        equilibrate_enable: false,
        iterative_refinement_enable: false,
        ..DefaultSettings::default()
    }
}

/// The attempts [`time_optimal`] gives clarabel: [`fast_settings`], then clarabel's defaults.
fn clarabel_attempts() -> [DefaultSettings<f64>; 2] {
    let robust = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    [fast_settings(), robust]
}

impl Program {
    pub(super) fn build(grid: &Grid, limits: &SpeedLimits, layout: Layout, units: Units) -> Self {
        let n_int = layout.n_int;
        let acc_rows = match limits.bound {
            LimitNorm::PerAxis => 6,
            LimitNorm::Euclidean => 3,
        };
        let n_rows = layout.interior() * 4 + 2 * n_int * acc_rows + 3 * n_int;
        let mut program = Self {
            q: vec![0.0; layout.n_var()],
            rows: Vec::with_capacity(4 * n_rows),
            cols: Vec::with_capacity(4 * n_rows),
            vals: Vec::with_capacity(4 * n_rows),
            rhs: Vec::with_capacity(n_rows),
            cones: Vec::with_capacity(1 + 2 * n_int + layout.interior() + n_int),
            ds: grid.ds / units.length_m,
            d2: grid.d2.iter().map(|d2| d2 * units.length_m).collect(),
        };
        for k in 0..n_int {
            program.q[layout.d(k)] = 2.0 * program.ds;
        }
        // The nonnegative rows (velocity, and per-axis acceleration) come first, in one cone.
        let n_vel = program.velocity(grid, layout, units);
        match limits.bound {
            LimitNorm::PerAxis => {
                program.acceleration_per_axis(grid, layout);
                program.cones.push(NonnegativeConeT(program.rhs.len()));
            }
            LimitNorm::Euclidean => {
                program.cones.push(NonnegativeConeT(n_vel));
                program.acceleration_euclidean(grid, layout);
            }
        }
        program.square_roots(layout);
        program.interval_times(layout);
        debug_assert!(program.rhs.len() <= n_rows, "row estimate");
        program
    }

    /// Solves with each of `attempts` in turn until one reaches `Solved` or `AlmostSolved`;
    /// returns `x` and the status.
    fn solve(
        self,
        n_var: usize,
        attempts: &[DefaultSettings<f64>],
    ) -> Result<(Vec<f64>, SolverStatus)> {
        let a_mat =
            CscMatrix::new_from_triplets(self.rhs.len(), n_var, self.rows, self.cols, self.vals);
        let p_mat = CscMatrix::zeros((n_var, n_var));
        let mut status = SolverStatus::Unsolved;
        for settings in attempts {
            let mut solver = DefaultSolver::new(
                &p_mat,
                &self.q,
                &a_mat,
                &self.rhs,
                &self.cones,
                settings.clone(),
            )
            .map_err(|e| NurbsError::SolverFailed {
                status: format!("setup failed: {e}"),
            })?;
            solver.solve();
            status = solver.solution.status;
            if matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
                return Ok((std::mem::take(&mut solver.solution.x), status));
            }
        }
        Err(NurbsError::SolverFailed {
            status: format!("{status:?}"),
        })
    }

    /// Starts a new row with right-hand side `rhs`; returns its index.
    fn row(&mut self, rhs: f64) -> usize {
        self.rhs.push(rhs);
        self.rhs.len() - 1
    }

    fn entry(&mut self, row: usize, col: usize, val: f64) {
        self.rows.push(row);
        self.cols.push(col);
        self.vals.push(val);
    }

    /// `s = cap_k − b_k ≥ 0`; an infinite cap (zero tangent) is no constraint. Returns the row count.
    fn velocity(&mut self, grid: &Grid, layout: Layout, units: Units) -> usize {
        let first = self.rhs.len();
        for k in 1..layout.n_int {
            if let (Some(j), true) = (layout.b(k), grid.b_cap[k].is_finite()) {
                let r = self.row(grid.b_cap[k] / units.b);
                self.entry(r, j, 1.0);
            }
        }
        self.rhs.len() - first
    }

    /// The acceleration `g = q''_j b_j + q'_j (b_{k+1} − b_k)/(2Δs)` at end `j ∈ {k, k+1}` of
    /// interval `k`, as (variable, coefficient) pairs; the constant ends `b_0 = b_N = 0` drop out.
    fn acceleration_terms(
        &self,
        grid: &Grid,
        layout: Layout,
        k: usize,
        j: usize,
    ) -> [(Option<usize>, Vector3<f64>); 2] {
        let inv2ds = 1.0 / (2.0 * self.ds);
        let (d1, d2) = (grid.d1[j], self.d2[j]);
        if j == k {
            [
                (layout.b(k), d2 - d1 * inv2ds),
                (layout.b(k + 1), d1 * inv2ds),
            ]
        } else {
            [
                (layout.b(k + 1), d2 + d1 * inv2ds),
                (layout.b(k), -d1 * inv2ds),
            ]
        }
    }

    /// `−1 ≤ g_i ≤ 1` per axis at both ends of every interval: `s = 1 ∓ g_i ≥ 0`.
    fn acceleration_per_axis(&mut self, grid: &Grid, layout: Layout) {
        for k in 0..layout.n_int {
            for j in [k, k + 1] {
                let terms = self.acceleration_terms(grid, layout, k, j);
                for axis in 0..3 {
                    for sign in [1.0, -1.0] {
                        let r = self.row(1.0);
                        for (var, coef) in &terms {
                            if let Some(v) = *var {
                                self.entry(r, v, sign * coef[axis]);
                            }
                        }
                    }
                }
            }
        }
    }

    /// `‖g‖ ≤ 1` at both ends of every interval as `s = (1, R₁₁ a + R₁₂ b_j, R₂₂ b_j)` in the
    /// SOC of dimension 3, where `RᵀR` is the Gram matrix of `(q'_j, q''_j)`, so that
    /// `‖q''_j b_j + q'_j a‖ = ‖R (a, b_j)‖`.
    fn acceleration_euclidean(&mut self, grid: &Grid, layout: Layout) {
        let inv2ds = 1.0 / (2.0 * self.ds);
        for k in 0..layout.n_int {
            for j in [k, k + 1] {
                let (d1, d2) = (grid.d1[j], self.d2[j]);
                let r11 = d1.norm();
                // A zero tangent leaves g = q'' b_j: R = diag(0, ‖q''‖).
                let r12 = if r11 > 0.0 { d2.dot(&d1) / r11 } else { 0.0 };
                let r22 = (d2.norm_squared() - r12 * r12).max(0.0).sqrt();
                // R₁₁ a + R₁₂ b_j with a = (b_{k+1} − b_k)/(2Δs), as (variable, coefficient).
                let (mut at_k, mut at_k1) = (-r11 * inv2ds, r11 * inv2ds);
                if j == k {
                    at_k += r12;
                } else {
                    at_k1 += r12;
                }
                self.row(1.0);
                let r1 = self.row(0.0);
                let r2 = self.row(0.0);
                for (var, coef) in [(layout.b(k), at_k), (layout.b(k + 1), at_k1)] {
                    if let Some(v) = var {
                        self.entry(r1, v, -coef);
                    }
                }
                if let Some(v) = layout.b(j) {
                    self.entry(r2, v, -r22);
                }
                self.cones.push(SecondOrderConeT(3));
            }
        }
    }

    /// `c_k ≤ √b_k` as `c_k² ≤ b_k · 1`: `s = (b_k + 1, 2 c_k, b_k − 1)` in the SOC of dimension 3.
    fn square_roots(&mut self, layout: Layout) {
        for k in 1..layout.n_int {
            let (Some(bk), Some(ck)) = (layout.b(k), layout.c(k)) else {
                continue;
            };
            let r = self.row(1.0);
            self.entry(r, bk, -1.0);
            let r = self.row(0.0);
            self.entry(r, ck, -2.0);
            let r = self.row(-1.0);
            self.entry(r, bk, -1.0);
            self.cones.push(SecondOrderConeT(3));
        }
    }

    /// `d_k ≥ 1/(c_k + c_{k+1})` as `d_k e_k ≥ 1` with `e_k = c_k + c_{k+1}`:
    /// `s = (d_k + e_k, 2, d_k − e_k)` in the SOC of dimension 3 (Lipp & Boyd 2014, §3).
    fn interval_times(&mut self, layout: Layout) {
        for k in 0..layout.n_int {
            let d = layout.d(k);
            let r0 = self.row(0.0);
            self.row(2.0);
            let r2 = self.row(0.0);
            self.entry(r0, d, -1.0);
            self.entry(r2, d, -1.0);
            for c in [layout.c(k), layout.c(k + 1)].into_iter().flatten() {
                self.entry(r0, c, -1.0);
                self.entry(r2, c, 1.0);
            }
            self.cones.push(SecondOrderConeT(3));
        }
    }
}
