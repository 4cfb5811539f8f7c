//! Speed profiles along a fixed path: the time-optimal convex program and a trapezoidal baseline.
//!
//! Both profiles take a path through [`ArcLengthPath`] (position, unit tangent and second
//! derivative as functions of arc length `s`), sample it on a uniform grid `s_0 = 0 … s_N = L`
//! of [`SpeedLimits::samples`] points, and choose the squared path speed `b_k = ṡ²(s_k)` at every
//! grid point. Between grid points `b` is linear in `s`, so the path acceleration
//! `a_k = s̈ = (b_{k+1} − b_k) / (2 Δs)` is constant on each interval and the interval's duration
//! is exactly `Δt_k = 2 Δs / (√b_k + √b_{k+1})`.
//!
//! The world-frame velocity and acceleration of the vehicle are `q'(s) √b` and
//! `q''(s) b + q'(s) a`. The limits `|v| ≤ v_max` and `|a| ≤ a_max` are enforced at both ends of
//! every interval (with that interval's `a`), in the Euclidean norm or per axis (see
//! [`LimitNorm`]).
//!
//! At each grid point `q''` is the point curvature vector, lengthened to the largest curvature
//! found on the path over the two neighbouring intervals
//! ([`ArcLengthPath::max_curvature_over`]) where that is larger. Because `b` is linear between
//! grid points, `b(s) ≤ max(b_k, b_{k+1})`, and the Euclidean acceleration inside interval k,
//! `√(κ(s)² b(s)² + a_k²)`, is then at most its bound at one of the two ends: in the Euclidean
//! norm (the default) the limits hold along the **whole** curve, not only at grid points, and a
//! corner narrower than the grid cannot slip between two grid points at full speed.
//! (Per axis they hold at the grid points; between them the Euclidean norm of the same bound
//! applies.) To fly a profile, resample it along the path ([`Trajectory::resample_along`]).
//!
//! - [`time_optimal`] solves the convex program of Verscheure et al. (2009, "Time-optimal path
//!   tracking for robots: a convex optimization approach") in the form of Lipp & Boyd (2014,
//!   "Minimum-time speed optimisation over a fixed path"), by a barrier method with tridiagonal
//!   Newton systems, and as a second-order-cone program with clarabel where that fails.
//! - [`trapezoidal`] is the classic curvature-limited forward/backward pass, kept feasible for
//!   the same constraints, so it is an upper bound on the optimum's duration.

mod barrier;
mod grid;
mod limits;
mod path;
mod socp;
mod trajectory;
mod trapezoid;

pub use limits::{LimitNorm, MAX_GRID_POINTS, SpeedLimits};
pub use path::{ArcLengthPath, INTERVAL_SAMPLES};
pub use socp::time_optimal;
pub use trajectory::Trajectory;
pub use trapezoid::trapezoidal;

#[cfg(test)]
mod tests;
