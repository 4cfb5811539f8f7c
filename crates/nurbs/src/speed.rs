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
//! corner narrower than the grid can no longer slip between two grid points at full speed.
//! (Per axis they hold at the grid points; between them the Euclidean norm of the same bound
//! applies.) To fly a profile, resample it along the path ([`Trajectory::resample_along`]).
//!
//! - [`time_optimal`] solves the convex second-order-cone program of Verscheure et al. (2009,
//!   "Time-optimal path tracking for robots: a convex optimization approach") in the form of
//!   Lipp & Boyd (2014, "Minimum-time speed optimisation over a fixed path") with clarabel.
//! - [`trapezoidal`] is the classic curvature-limited forward/backward pass, kept feasible for
//!   the same constraints, so it is an upper bound on the optimum's duration.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT,
};
use nalgebra::{Point3, Vector3};

use crate::error::{NurbsError, Result};

/// A geometric path parameterised by arc length `s ∈ [0, length]`.
///
/// [`time_optimal`] and [`trapezoidal`] only ever call [`frame_at`](Self::frame_at) at
/// [`SpeedLimits::samples`] evenly spaced values of `s`, `0` and `length` included.
pub trait ArcLengthPath {
    /// Total arc length in metres; must be finite and positive.
    fn length(&self) -> f64;

    /// Position `p(s)`, unit tangent `dp/ds`, and `d²p/ds²` (the curvature vector, normal to the
    /// tangent, of norm κ) at arc length `s`, in metres and metres⁻¹.
    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>);

    /// The largest curvature `κ = ‖d²p/ds²‖` on `[s0, s1]` (`0 ≤ s0 < s1 ≤ length`), 1/m: the
    /// profiles enforce the acceleration limit with it over the whole interval, so it must not
    /// be smaller than any curvature inside.
    ///
    /// The provided method searches `frame_at`: [`INTERVAL_SAMPLES`] evenly spaced points, ends
    /// included, then a golden-section search around the best one. That finds the maximum of a
    /// curvature that varies slowly against the spacing; a path that knows more (a
    /// [`NurbsCurve`](crate::NurbsCurve) bounds its curvature, knot span by knot span) should
    /// say so here.
    fn max_curvature_over(&self, s0: f64, s1: f64) -> f64 {
        let kappa = |s: f64| self.frame_at(s).2.norm();
        let n = INTERVAL_SAMPLES;
        let h = (s1 - s0) / n as f64;
        let at = |j: usize| if j == n { s1 } else { s0 + h * j as f64 };
        let (mut best, mut best_j) = (f64::NEG_INFINITY, 0);
        for j in 0..=n {
            let k = kappa(at(j));
            if k.is_nan() {
                return k;
            }
            if k > best {
                (best, best_j) = (k, j);
            }
        }
        let (lo, hi) = (at(best_j.saturating_sub(1)), at((best_j + 1).min(n)));
        best.max(golden_max(kappa, lo, hi))
    }
}

/// Samples per interval in the provided [`ArcLengthPath::max_curvature_over`].
pub const INTERVAL_SAMPLES: usize = 8;

/// The largest value golden-section search finds for `f` on `[lo, hi]` (a local maximum, to
/// about `1e-7` of the bracket).
fn golden_max(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let ((_, f1), (_, f2)) = golden_section_max(f, lo, hi);
    f1.max(f2)
}

/// Golden-section steps per refined peak: the bracket of two sample spacings shrinks by
/// `0.618³⁴ ≈ 8e-8`.
const GOLDEN_STEPS: usize = 34;

/// Golden-section search for a local maximum of `f` on `[lo, hi]` in [`GOLDEN_STEPS`] steps
/// (a bracket shrunk to about `1e-7` of its width); the two last points and their values. A
/// minimum is the maximum of `-f`. NaN values steer it like a loss, as comparisons with NaN fail.
fn golden_section_max(
    f: impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
) -> ((f64, f64), (f64, f64)) {
    const GOLDEN: f64 = 0.618_033_988_749_894_8;
    let mut x1 = hi - GOLDEN * (hi - lo);
    let mut x2 = lo + GOLDEN * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..GOLDEN_STEPS {
        if f1 >= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - GOLDEN * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + GOLDEN * (hi - lo);
            f2 = f(x2);
        }
    }
    ((x1, f1), (x2, f2))
}

impl<P: ArcLengthPath + ?Sized> ArcLengthPath for &P {
    fn length(&self) -> f64 {
        (**self).length()
    }

    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        (**self).frame_at(s)
    }

    fn max_curvature_over(&self, s0: f64, s1: f64) -> f64 {
        (**self).max_curvature_over(s0, s1)
    }
}

/// The norm in which the velocity and acceleration limits are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitNorm {
    /// `|v_x|, |v_y|, |v_z| ≤ v_max` and the same for `a`: a box, linear constraints.
    PerAxis,
    /// `‖v‖₂ ≤ v_max`, `‖a‖₂ ≤ a_max`: rotation-invariant, the acceleration bound is a
    /// second-order cone. This is the physical one for a multirotor (thrust magnitude).
    Euclidean,
}

impl Default for LimitNorm {
    /// [`LimitNorm::Euclidean`]: limits that do not depend on how the map's axes happen to lie.
    fn default() -> Self {
        Self::Euclidean
    }
}

/// Limits and discretisation of a speed profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLimits {
    /// Maximum speed in m/s.
    pub v_max_mps: f64,
    /// Maximum acceleration in m/s² (centripetal and tangential together).
    pub a_max_mps2: f64,
    /// Number of grid points along the arc length, ends included (at least 3: with only the two
    /// ends, both at rest, the vehicle could never move); more on a long path, see
    /// [`max_spacing_m`](Self::max_spacing_m).
    pub samples: usize,
    /// Largest arc length between grid points, m: a path longer than
    /// `(samples − 1)·max_spacing_m` gets `⌈length / max_spacing_m⌉ + 1` points, so the limits
    /// keep the same resolution on a 500 m path as on a 50 m one. `None`: exactly `samples`.
    pub max_spacing_m: Option<f64>,
    /// The norm of both limits.
    pub bound: LimitNorm,
}

impl Default for SpeedLimits {
    /// - `v_max_mps = 5.0`: the paper's Table 3 `v_max`.
    /// - `a_max_mps2 = 2.0`: ours; the paper gives no acceleration limit. About 0.2 g, gentle for a
    ///   small multirotor.
    /// - `samples = 80`: ours, the fewest grid points on any path. On helices (radius 1–10 m,
    ///   13–96 m long) 50 samples already give durations within 0.7–1.3 % of 400 samples.
    ///   (Measured before the interval curvature of the module docs, on Eq. 8 curves with
    ///   near-corners millimetres wide: with exactly 80 samples their durations were 0.4–10.8 %
    ///   shorter than with 400.) [`time_optimal`] took about 1 ms at 50 samples, 2.2 ms at the
    ///   ~110 the defaults give the paper's paths, and 7 ms at 200.
    /// - `max_spacing_m = Some(0.75)`: ours. How closely the simulated quadrotor's trajectory
    ///   follower keeps to the curve on the ten Table-4 scenes depends on the grid: its largest
    ///   error is 0.48 m with 50 fixed samples, 0.32 m with 80, 0.46 m at 1 m spacing, 0.26 m at
    ///   0.75 m (reach time 25.1 s on average) and 0.21 m at 0.5 m (25.3 s). A fixed count would
    ///   also time long paths more coarsely: on a 555 m path across the MovingAI `A1` map,
    ///   80 samples (7 m apart) let the follower stray 1.25 m from the curve, 1 m spacing 0.28 m.
    /// - `bound = LimitNorm::Euclidean` (see [`LimitNorm::default`]).
    fn default() -> Self {
        Self {
            v_max_mps: 5.0,
            a_max_mps2: 2.0,
            samples: 80,
            max_spacing_m: Some(0.75),
            bound: LimitNorm::default(),
        }
    }
}

impl SpeedLimits {
    /// Checks every field.
    ///
    /// # Errors
    /// [`NurbsError::InvalidInput`] naming the field when `v_max_mps`, `a_max_mps2` or a given
    /// `max_spacing_m` is not finite and positive, or `samples` is below 3 or above
    /// [`MAX_GRID_POINTS`] (refused before allocating the grid).
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(NurbsError::InvalidInput {
                    name,
                    reason: format!("must be finite and positive, got {value}"),
                })
            }
        };
        positive("v_max_mps", self.v_max_mps)?;
        positive("a_max_mps2", self.a_max_mps2)?;
        if let Some(spacing) = self.max_spacing_m {
            positive("max_spacing_m", spacing)?;
        }
        if self.samples < 3 {
            return Err(NurbsError::InvalidInput {
                name: "samples",
                reason: format!(
                    "must be at least 3 (two ends at rest and one point to move through), got {}",
                    self.samples
                ),
            });
        }
        if self.samples > MAX_GRID_POINTS {
            return Err(NurbsError::InvalidInput {
                name: "samples",
                reason: format!(
                    "must be at most {MAX_GRID_POINTS} grid points, got {}",
                    self.samples
                ),
            });
        }
        Ok(())
    }
}

/// Most grid points a profile is computed on (a guard against absurd spacings; 1 m over 1000 km).
pub const MAX_GRID_POINTS: usize = 1_000_000;

impl SpeedLimits {
    /// The number of grid points on a path of `length_m`: `samples`, or more when
    /// [`max_spacing_m`](Self::max_spacing_m) asks for it.
    ///
    /// # Errors
    /// [`NurbsError::InvalidInput`] naming `max_spacing_m` when that would exceed
    /// [`MAX_GRID_POINTS`].
    pub fn grid_points(&self, length_m: f64) -> Result<usize> {
        let Some(spacing) = self.max_spacing_m else {
            return Ok(self.samples);
        };
        let wanted = (length_m / spacing).ceil() + 1.0;
        if wanted.is_nan() || wanted > MAX_GRID_POINTS as f64 {
            return Err(NurbsError::InvalidInput {
                name: "max_spacing_m",
                reason: format!(
                    "{spacing} m over a {length_m} m path would need more than {MAX_GRID_POINTS} \
                     grid points"
                ),
            });
        }
        Ok(self.samples.max(wanted as usize))
    }
}

/// A time-parameterised path: samples of time, arc length, position, velocity and acceleration.
///
/// All vectors have the same length; samples are in increasing time, starting at `t = 0`.
/// Velocity and acceleration are world-frame (ENU), in m/s and m/s².
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Time of each sample in seconds, from 0.
    pub t_s: Vec<f64>,
    /// Arc length of each sample in metres.
    pub s_m: Vec<f64>,
    /// Position of each sample.
    pub position: Vec<Point3<f64>>,
    /// Velocity `q'(s) ṡ` of each sample.
    pub velocity: Vec<Vector3<f64>>,
    /// Acceleration `q''(s) ṡ² + q'(s) s̈`; at an interior grid point `s̈` is the mean of the two
    /// adjacent intervals' constant values (both of which satisfy the limit, so the mean does).
    /// At the profiles' grid points `q''` is the curvature vector the limits were enforced with,
    /// raised to the largest curvature of the two neighbouring intervals where that is larger
    /// (see the module docs); samples added by [`Trajectory::resample_along`] use the path's
    /// point curvature, which never exceeds it.
    pub acceleration: Vec<Vector3<f64>>,
}

impl Trajectory {
    /// Number of samples (the shortest of the field vectors).
    pub fn len(&self) -> usize {
        self.t_s
            .len()
            .min(self.s_m.len())
            .min(self.position.len())
            .min(self.velocity.len())
            .min(self.acceleration.len())
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time of the last sample in seconds (0 when empty).
    pub fn duration_s(&self) -> f64 {
        self.t_s
            .get(self.len().wrapping_sub(1))
            .copied()
            .unwrap_or(0.0)
    }

    /// Largest sampled speed `‖v‖₂` in m/s (0 when empty).
    pub fn max_speed_mps(&self) -> f64 {
        self.velocity.iter().map(Vector3::norm).fold(0.0, f64::max)
    }

    /// Largest sampled acceleration `‖a‖₂` in m/s² (0 when empty).
    pub fn max_acceleration_mps2(&self) -> f64 {
        self.acceleration
            .iter()
            .map(Vector3::norm)
            .fold(0.0, f64::max)
    }

    /// Position, velocity and acceleration at time `t_s`, linearly interpolated between samples.
    ///
    /// Times before 0 (or NaN) give the first sample and times after
    /// [`duration_s`](Self::duration_s) the last; an empty trajectory gives the origin and zeros.
    pub fn sample_at(&self, t_s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let n = self.len();
        if n == 0 {
            return (Point3::origin(), Vector3::zeros(), Vector3::zeros());
        }
        let at = |i: usize| (self.position[i], self.velocity[i], self.acceleration[i]);
        if t_s.is_nan() || t_s <= self.t_s[0] {
            return at(0);
        }
        if t_s >= self.t_s[n - 1] {
            return at(n - 1);
        }
        // First index with t > t_s, in 1..n-1 by the checks above.
        let hi = self.t_s[..n].partition_point(|&t| t <= t_s);
        let lo = hi - 1;
        let span = self.t_s[hi] - self.t_s[lo];
        if span <= 0.0 {
            return at(lo);
        }
        let w = (t_s - self.t_s[lo]) / span;
        (
            self.position[lo] + (self.position[hi] - self.position[lo]) * w,
            self.velocity[lo].lerp(&self.velocity[hi], w),
            self.acceleration[lo].lerp(&self.acceleration[hi], w),
        )
    }
}

/// The path sampled on the uniform arc-length grid, with the per-point limits both profiles use.
struct Grid {
    /// Grid spacing Δs in metres.
    ds: f64,
    s: Vec<f64>,
    p: Vec<Point3<f64>>,
    /// `q'(s_k)`.
    d1: Vec<Vector3<f64>>,
    /// `q''(s_k)`.
    d2: Vec<Vector3<f64>>,
    /// Velocity cap on `b_k`: `v_max² / ‖q'‖²` in the chosen norm (∞ for a zero tangent).
    b_cap: Vec<f64>,
}

impl Grid {
    fn new<P: ArcLengthPath>(path: &P, limits: &SpeedLimits) -> Result<Self> {
        limits.validate()?;
        let length = path.length();
        if !(length.is_finite() && length > 0.0) {
            return Err(NurbsError::InvalidInput {
                name: "path",
                reason: format!("length must be finite and positive, got {length}"),
            });
        }
        let n = limits.grid_points(length)?;
        let ds = length / (n - 1) as f64;
        let mut grid = Self {
            ds,
            s: Vec::with_capacity(n),
            p: Vec::with_capacity(n),
            d1: Vec::with_capacity(n),
            d2: Vec::with_capacity(n),
            b_cap: Vec::with_capacity(n),
        };
        let v2 = limits.v_max_mps * limits.v_max_mps;
        for k in 0..n {
            let s = if k + 1 == n { length } else { k as f64 * ds };
            let (p, d1, d2) = path.frame_at(s);
            if !(p.coords.iter().chain(d1.iter()).chain(d2.iter())).all(|x| x.is_finite()) {
                return Err(NurbsError::InvalidInput {
                    name: "path",
                    reason: format!(
                        "frame_at({s}) is not finite: p = {p:?}, dp/ds = {d1:?}, d2p/ds2 = {d2:?}"
                    ),
                });
            }
            let speed2 = match limits.bound {
                LimitNorm::Euclidean => d1.norm_squared(),
                LimitNorm::PerAxis => d1.amax().powi(2),
            };
            grid.b_cap.push(v2 / speed2);
            grid.s.push(s);
            grid.p.push(p);
            grid.d1.push(d1);
            grid.d2.push(d2);
        }
        grid.include_interval_curvature(path)?;
        Ok(grid)
    }

    /// Raises each grid point's curvature vector to the largest curvature found on the curve
    /// over its two neighbouring intervals ([`ArcLengthPath::max_curvature_over`]), where
    /// that is larger, keeping its direction (so it bounds the point value in every norm);
    /// where the point curvature vanishes it points perpendicular to the tangent, along the
    /// turn over the window (or any perpendicular).
    ///
    /// Why: between grid points `b` is linear in `s`, so `b(s) ≤ max(b_k, b_{k+1})` and the
    /// Euclidean acceleration `√(κ(s)² b(s)² + s̈²)` inside interval k is at most
    /// `max_j √(κ̄_k² b_j² + s̈_k²)` over its ends j, with `κ̄_k` the interval's largest
    /// curvature. Enforcing the limit at both ends with a curvature of at least `κ̄_k` therefore
    /// enforces it on the whole interval, not only at the grid points; the speed `√b(s)` is
    /// bounded by its ends anyway. Point curvatures alone let a corner narrower than the grid
    /// (the density weights leave some millimetres wide) slip between two grid points at full
    /// speed.
    ///
    /// # Errors
    /// [`NurbsError::InvalidInput`] naming `path` when an interval's curvature is NaN or
    /// infinite (a cusp).
    fn include_interval_curvature<P: ArcLengthPath>(&mut self, path: &P) -> Result<()> {
        let n = self.s.len();
        let mut interval = Vec::with_capacity(n - 1);
        for k in 0..n - 1 {
            let kappa = path.max_curvature_over(self.s[k], self.s[k + 1]);
            if kappa.is_nan() {
                return Err(NurbsError::InvalidInput {
                    name: "path",
                    reason: format!(
                        "its curvature between s = {} and {} m is not a number",
                        self.s[k],
                        self.s[k + 1]
                    ),
                });
            }
            if kappa.is_infinite() {
                return Err(NurbsError::InvalidInput {
                    name: "path",
                    reason: format!(
                        "its curvature between s = {} and {} m has no bound (the curve stops \
                         there, or comes too close to stopping to tell: a cusp), so no profile \
                         can keep the acceleration limit through it at any speed",
                        self.s[k],
                        self.s[k + 1]
                    ),
                });
            }
            interval.push(kappa);
        }
        let raised: Vec<Vector3<f64>> = (0..n)
            .map(|k| {
                let before = if k > 0 { interval[k - 1] } else { 0.0 };
                let after = interval.get(k).copied().unwrap_or(0.0);
                let rate = before.max(after);
                let tangent = self.d1[k];
                let speed2 = tangent.norm_squared();
                let point = self.d2[k].norm();
                if speed2.is_nan() || speed2 <= 0.0 || rate <= point {
                    return self.d2[k];
                }
                if point > 1e-9 * rate {
                    return self.d2[k] * (rate / point);
                }
                let (lo, hi) = (k.saturating_sub(1), (k + 1).min(n - 1));
                let turn = self.d1[hi] - self.d1[lo];
                let normal = turn - tangent * (turn.dot(&tangent) / speed2);
                let direction = if normal.norm() > 1e-12 {
                    normal.normalize()
                } else {
                    // Straight through the grid points: any perpendicular will do.
                    tangent
                        .cross(&Vector3::z())
                        .try_normalize(1e-12)
                        .unwrap_or_else(|| tangent.cross(&Vector3::x()).normalize())
                };
                direction * rate
            })
            .collect();
        self.d2 = raised;
        Ok(())
    }

    /// Number of intervals N.
    fn intervals(&self) -> usize {
        self.s.len() - 1
    }

    /// The time to traverse the grid at squared speeds `b` (ends 0): `Σ 2Δs / (√b_k + √b_{k+1})`,
    /// infinite when an interval has zero speed at both ends.
    fn duration_s(&self, b: &[f64]) -> f64 {
        b.windows(2)
            .map(|w| 2.0 * self.ds / (w[0].sqrt() + w[1].sqrt()))
            .sum()
    }

    /// Divides all of `b` by the largest ratio `r > 1` of an interval-end acceleration
    /// `‖q''_j b_j + q'_j a_k‖` (in the norm of `limits`) to `a_max`, if there is one. The
    /// accelerations scale with `b`, so afterwards every one is within `a_max` to rounding;
    /// the velocity caps, being upper bounds on `b`, still hold.
    fn enforce_acceleration(&self, b: &mut [f64], limits: &SpeedLimits) {
        let size = |g: Vector3<f64>| match limits.bound {
            LimitNorm::Euclidean => g.norm(),
            LimitNorm::PerAxis => g.amax(),
        };
        let mut worst = 1.0_f64;
        for k in 0..self.intervals() {
            let a = (b[k + 1] - b[k]) / (2.0 * self.ds);
            for j in [k, k + 1] {
                worst = worst.max(size(self.d2[j] * b[j] + self.d1[j] * a) / limits.a_max_mps2);
            }
        }
        if worst > 1.0 {
            for bk in b.iter_mut() {
                *bk /= worst;
            }
        }
    }

    /// Samples the trajectory for squared speeds `b` (one per grid point, ends 0).
    /// `None` when an interval has zero speed at both ends (infinite duration).
    fn trajectory(&self, b: &[f64]) -> Option<Trajectory> {
        let n = self.s.len();
        debug_assert_eq!(b.len(), n, "one squared speed per grid point");
        let accel = |k: usize| (b[k + 1] - b[k]) / (2.0 * self.ds);
        let mut traj = Trajectory {
            t_s: Vec::with_capacity(n),
            s_m: self.s.clone(),
            position: self.p.clone(),
            velocity: Vec::with_capacity(n),
            acceleration: Vec::with_capacity(n),
        };
        let mut t = 0.0;
        for k in 0..n {
            if k > 0 {
                // Exact for b linear in s (constant s̈ on the interval): Lipp & Boyd 2014, §3.
                let root_sum = b[k - 1].sqrt() + b[k].sqrt();
                let dt = 2.0 * self.ds / root_sum;
                if !(root_sum > 0.0 && dt.is_finite()) {
                    return None;
                }
                t += dt;
            }
            let a = match k {
                0 => accel(0),
                _ if k + 1 == n => accel(k - 1),
                _ => 0.5 * (accel(k - 1) + accel(k)),
            };
            traj.t_s.push(t);
            traj.velocity.push(self.d1[k] * b[k].sqrt());
            traj.acceleration.push(self.d2[k] * b[k] + self.d1[k] * a);
        }
        Some(traj)
    }
}

/// Minimum-time traversal of `path`, at rest at both ends, under `limits`.
///
/// The convex program of Verscheure et al. (2009) and Lipp & Boyd (2014) over `b_k = ṡ²(s_k)`,
/// solved as a second-order-cone program with clarabel:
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
/// clarabel runs with duality-gap and feasibility tolerances of `1e-6` (a duration needs no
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
/// - [`NurbsError::SolverFailed`] when clarabel reaches neither `Solved` nor `AlmostSolved`
///   with either settings.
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
pub fn time_optimal<P: ArcLengthPath>(path: &P, limits: &SpeedLimits) -> Result<Trajectory> {
    let grid = Grid::new(path, limits)?;
    let layout = Layout {
        n_int: grid.intervals(),
    };
    let units = Units::of(limits);
    let program = Program::build(&grid, limits, layout, units);
    let (x, status) = program.solve(layout.n_var())?;

    // Interior-point round-off: into [0, cap] for the velocity, then back within a_max.
    let mut b = vec![0.0; layout.n_int + 1];
    for (k, bk) in b.iter_mut().enumerate() {
        if let Some(j) = layout.b(k) {
            *bk = (x[j] * units.b).clamp(0.0, grid.b_cap[k]);
        }
    }
    grid.enforce_acceleration(&mut b, limits);
    let trapezoid = trapezoid_speeds(&grid, limits);
    // Also when the solution is not a number: the trapezoid is always feasible.
    let optimum = grid.duration_s(&b);
    if optimum.is_nan() || optimum > grid.duration_s(&trapezoid) {
        b = trapezoid;
    }
    grid.trajectory(&b).ok_or_else(|| NurbsError::SolverFailed {
        status: format!("{status:?}, but with zero speed over a whole interval"),
    })
}

/// The units [`time_optimal`]'s program is stated in: speeds in `v_max` and accelerations in
/// `a_max`, hence lengths in `Λ = v_max² / a_max` and times in `v_max / a_max`.
#[derive(Clone, Copy)]
struct Units {
    /// `v_max²`: the program's `b` times this is `ṡ²` in m²/s².
    b: f64,
    /// `Λ` in metres.
    length_m: f64,
}

impl Units {
    fn of(limits: &SpeedLimits) -> Self {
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
struct Layout {
    /// Number of intervals N.
    n_int: usize,
}

impl Layout {
    fn interior(self) -> usize {
        self.n_int - 1
    }
    fn n_var(self) -> usize {
        2 * self.interior() + self.n_int
    }
    fn b(self, k: usize) -> Option<usize> {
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
struct Program {
    q: Vec<f64>,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    rhs: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    /// Grid spacing Δs in units of length.
    ds: f64,
    /// `q''` per grid point, in inverse units of length.
    d2: Vec<Vector3<f64>>,
}

/// clarabel's settings for the first attempt: see [`time_optimal`]. Measured on the pipeline
/// benchmark's ten smoothed paths (50 samples), against clarabel's defaults: the `1e-6`
/// tolerances save 8 % of the iterations, dropping equilibration another 25 % (about 11 per
/// solve instead of 16), and dropping iterative refinement a third of the time per iteration.
/// Over 1080 solves (those paths, 3 to 400 samples, both norms, `v_max` 0.1–20 m/s, `a_max`
/// 0.1–10 m/s²) every one reached `Solved`, with durations within a relative `1.4e-6` of the
/// earlier program (4-row acceleration cones, stated in metres) under clarabel's defaults.
fn fast_settings() -> DefaultSettings<f64> {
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

impl Program {
    fn build(grid: &Grid, limits: &SpeedLimits, layout: Layout, units: Units) -> Self {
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

    /// Solves with [`fast_settings`], then with clarabel's defaults if that fails; returns `x`
    /// and the status.
    fn solve(self, n_var: usize) -> Result<(Vec<f64>, SolverStatus)> {
        let a_mat =
            CscMatrix::new_from_triplets(self.rhs.len(), n_var, self.rows, self.cols, self.vals);
        let p_mat = CscMatrix::zeros((n_var, n_var));
        let robust = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        let mut status = SolverStatus::Unsolved;
        for settings in [fast_settings(), robust] {
            let mut solver =
                DefaultSolver::new(&p_mat, &self.q, &a_mat, &self.rhs, &self.cones, settings)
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
/// (as [`time_optimal`]).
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
fn trapezoid_speeds(grid: &Grid, limits: &SpeedLimits) -> Vec<f64> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// Straight line from the origin along `dir` (unit).
    struct Line {
        length: f64,
        dir: Vector3<f64>,
    }
    impl ArcLengthPath for Line {
        fn length(&self) -> f64 {
            self.length
        }
        fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
            (Point3::from(self.dir * s), self.dir, Vector3::zeros())
        }
    }

    /// Horizontal circle arc of radius `r` about the origin, from angle 0 through `angle`.
    struct Arc {
        r: f64,
        angle: f64,
    }
    impl ArcLengthPath for Arc {
        fn length(&self) -> f64 {
            self.r * self.angle
        }
        fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
            let th = s / self.r;
            let (sin, cos) = th.sin_cos();
            (
                Point3::new(self.r * cos, self.r * sin, 0.0),
                Vector3::new(-sin, cos, 0.0),
                Vector3::new(-cos, -sin, 0.0) / self.r,
            )
        }
    }

    /// Helix of radius `r` rising `h` per radian, `turns` full turns.
    struct Helix {
        r: f64,
        h: f64,
        turns: f64,
    }
    impl Helix {
        fn c(&self) -> f64 {
            self.r.hypot(self.h)
        }
    }
    impl ArcLengthPath for Helix {
        fn length(&self) -> f64 {
            self.c() * std::f64::consts::TAU * self.turns
        }
        fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
            let c = self.c();
            let th = s / c;
            let (sin, cos) = th.sin_cos();
            (
                Point3::new(self.r * cos, self.r * sin, self.h * th),
                Vector3::new(-self.r * sin, self.r * cos, self.h) / c,
                Vector3::new(-self.r * cos, -self.r * sin, 0.0) / (c * c),
            )
        }
    }

    /// An S: a left quarter-turn of radius `r`, a straight of length `r`, a right quarter-turn,
    /// tilted out of the horizontal plane to exercise all three axes.
    struct SCurve {
        r: f64,
    }
    impl SCurve {
        fn rotate(v: Vector3<f64>) -> Vector3<f64> {
            nalgebra::Rotation3::from_euler_angles(0.3, 0.2, 0.5) * v
        }
        fn planar(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
            let r = self.r;
            let q = std::f64::consts::FRAC_PI_2 * r;
            if s <= q {
                // Left turn about (0, r): starts at the origin heading +x.
                let th = s / r;
                let (sin, cos) = th.sin_cos();
                (
                    Vector3::new(r * sin, r - r * cos, 0.0),
                    Vector3::new(cos, sin, 0.0),
                    Vector3::new(-sin, cos, 0.0) / r,
                )
            } else if s <= q + r {
                // Straight heading +y from (r, r).
                let u = s - q;
                (Vector3::new(r, r + u, 0.0), Vector3::y(), Vector3::zeros())
            } else {
                // Right turn about (2r, 2r): from (r, 2r) heading +y to heading +x.
                let th = (s - q - r) / r;
                let (sin, cos) = th.sin_cos();
                (
                    Vector3::new(2.0 * r - r * cos, 2.0 * r + r * sin, 0.0),
                    Vector3::new(sin, cos, 0.0),
                    Vector3::new(cos, -sin, 0.0) / r,
                )
            }
        }
    }
    impl ArcLengthPath for SCurve {
        fn length(&self) -> f64 {
            std::f64::consts::PI * self.r + self.r
        }
        fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
            let (p, t, n) = self.planar(s);
            (
                Point3::from(Self::rotate(p)),
                Self::rotate(t),
                Self::rotate(n),
            )
        }
    }

    fn limits(bound: LimitNorm) -> SpeedLimits {
        SpeedLimits {
            bound,
            ..SpeedLimits::default()
        }
    }

    /// Bang-coast-bang (or bang-bang) time for a straight line from rest to rest.
    fn line_time(length: f64, v: f64, a: f64) -> f64 {
        if length >= v * v / a {
            length / v + v / a
        } else {
            2.0 * (length / a).sqrt()
        }
    }

    /// Every sample within the limits (relative tolerance 1e-3) in the given norm.
    fn assert_within(traj: &Trajectory, lim: &SpeedLimits, norm: LimitNorm) {
        assert_within_by(traj, lim, norm, 1e-3);
    }

    /// Every sample within the limits, up to the relative excess `excess`, in the given norm.
    fn assert_within_by(traj: &Trajectory, lim: &SpeedLimits, norm: LimitNorm, excess: f64) {
        let size = |v: &Vector3<f64>| match norm {
            LimitNorm::Euclidean => v.norm(),
            LimitNorm::PerAxis => v.amax(),
        };
        for k in 0..traj.len() {
            let v = size(&traj.velocity[k]);
            let a = size(&traj.acceleration[k]);
            assert!(v <= lim.v_max_mps * (1.0 + excess), "sample {k}: |v| = {v}");
            assert!(
                a <= lim.a_max_mps2 * (1.0 + excess),
                "sample {k}: |a| = {a}"
            );
        }
    }

    fn assert_rest_to_rest(traj: &Trajectory) {
        assert!(traj.velocity[0].norm() < 1e-9);
        assert!(traj.velocity[traj.len() - 1].norm() < 1e-9);
        assert_relative_eq!(traj.t_s[0], 0.0);
        assert!(traj.t_s.windows(2).all(|w| w[1] > w[0]), "time increases");
    }

    #[test]
    fn absurd_sample_counts_are_refused_before_allocating() {
        // The Python fuzz test's `time_optimal(curve, samples=2**40)` aborted on an 8 TiB
        // allocation; with or without a spacing the count is now checked first.
        let line = Line {
            length: 5.0,
            dir: Vector3::x(),
        };
        for max_spacing_m in [None, Some(0.75)] {
            for samples in [MAX_GRID_POINTS + 1, 1 << 40, usize::MAX] {
                let limits = SpeedLimits {
                    samples,
                    max_spacing_m,
                    ..SpeedLimits::default()
                };
                for result in [time_optimal(&line, &limits), trapezoidal(&line, &limits)] {
                    assert!(
                        matches!(
                            result,
                            Err(NurbsError::InvalidInput {
                                name: "samples",
                                ..
                            })
                        ),
                        "{samples}: {result:?}"
                    );
                }
            }
        }
        let at_limit = SpeedLimits {
            samples: 3,
            max_spacing_m: None,
            ..SpeedLimits::default()
        };
        assert!(time_optimal(&line, &at_limit).is_ok());
    }

    #[test]
    fn line_matches_bang_coast_bang() {
        let line = Line {
            length: 20.0,
            dir: Vector3::new(1.0, 2.0, 2.0) / 3.0,
        };
        for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
            let lim = limits(bound);
            // Per axis, the speed along this direction may reach v_max / (2/3).
            let scale = match bound {
                LimitNorm::Euclidean => 1.0,
                LimitNorm::PerAxis => 1.5,
            };
            let expected = line_time(20.0, 5.0 * scale, 2.0 * scale);
            let opt = time_optimal(&line, &lim).unwrap();
            let trap = trapezoidal(&line, &lim).unwrap();
            assert_relative_eq!(opt.duration_s(), expected, max_relative = 0.01);
            assert_rest_to_rest(&opt);
            assert_rest_to_rest(&trap);
            assert_within(&opt, &lim, bound);
            assert_within(&trap, &lim, bound);
            // The line's trapezoid uses the whole budget (κ = 0) in the Euclidean norm.
            if bound == LimitNorm::Euclidean {
                assert_relative_eq!(trap.duration_s(), expected, max_relative = 0.01);
            }
        }
    }

    #[test]
    fn short_line_is_bang_bang() {
        let line = Line {
            length: 4.0,
            dir: Vector3::z(),
        };
        let fine = SpeedLimits {
            samples: 200,
            ..SpeedLimits::default()
        };
        let opt = time_optimal(&line, &fine).unwrap();
        // 2√(L/a) = 2√2 s, peak speed √(L a) = 2√2 m/s < v_max.
        assert_relative_eq!(
            opt.duration_s(),
            line_time(4.0, 5.0, 2.0),
            max_relative = 0.01
        );
        assert_relative_eq!(opt.max_speed_mps(), 8.0_f64.sqrt(), max_relative = 0.01);
    }

    #[test]
    fn arc_respects_limits_in_both_norms() {
        let arc = Arc {
            r: 3.0,
            angle: std::f64::consts::PI,
        };
        for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
            let lim = limits(bound);
            for traj in [
                time_optimal(&arc, &lim).unwrap(),
                trapezoidal(&arc, &lim).unwrap(),
            ] {
                assert_rest_to_rest(&traj);
                assert_within(&traj, &lim, bound);
            }
        }
        // The Euclidean optimum cruises near the curvature speed √(a_max r) = √6 m/s and uses
        // the whole acceleration budget.
        let opt = time_optimal(&arc, &limits(LimitNorm::Euclidean)).unwrap();
        assert_relative_eq!(opt.max_speed_mps(), 6.0_f64.sqrt(), max_relative = 0.02);
        assert_relative_eq!(opt.max_acceleration_mps2(), 2.0, max_relative = 1e-3);
    }

    #[test]
    fn per_axis_is_never_slower_than_euclidean() {
        // The per-axis box contains the Euclidean ball, so its optimum is at least as fast.
        let path = SCurve { r: 4.0 };
        let euclid = time_optimal(&path, &limits(LimitNorm::Euclidean)).unwrap();
        let box_ = time_optimal(&path, &limits(LimitNorm::PerAxis)).unwrap();
        assert!(box_.duration_s() <= euclid.duration_s() * (1.0 + 1e-6));
        assert!(
            box_.duration_s() < euclid.duration_s() * 0.99,
            "strictly, on a tilted S"
        );
    }

    fn check_never_slower<P: ArcLengthPath>(path: &P) {
        for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
            let lim = limits(bound);
            let opt = time_optimal(path, &lim).unwrap();
            let trap = trapezoidal(path, &lim).unwrap();
            assert!(
                opt.duration_s() <= trap.duration_s() * (1.0 + 1e-6),
                "{bound:?}: optimum {} s, trapezoid {} s",
                opt.duration_s(),
                trap.duration_s()
            );
            assert_rest_to_rest(&opt);
            assert_rest_to_rest(&trap);
            assert_within(&opt, &lim, bound);
            assert_within(&trap, &lim, bound);
        }
    }

    /// Two 10 m legs joined by a 90° arc of radius 1 cm: a corner far narrower than the grid.
    struct Corner;

    impl Corner {
        const LEG: f64 = 10.0;
        const R: f64 = 0.01;
        fn arc() -> f64 {
            Self::R * std::f64::consts::FRAC_PI_2
        }
    }

    impl ArcLengthPath for Corner {
        fn length(&self) -> f64 {
            2.0 * Self::LEG + Self::arc()
        }
        fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
            let (leg, r) = (Self::LEG, Self::R);
            if s <= leg {
                (Point3::new(s, 0.0, 0.0), Vector3::x(), Vector3::zeros())
            } else if s <= leg + Self::arc() {
                let a = (s - leg) / r;
                let (sin, cos) = a.sin_cos();
                (
                    Point3::new(leg + r * sin, r * (1.0 - cos), 0.0),
                    Vector3::new(cos, sin, 0.0),
                    Vector3::new(-sin, cos, 0.0) / r,
                )
            } else {
                let y = r + s - leg - Self::arc();
                (Point3::new(leg + r, y, 0.0), Vector3::y(), Vector3::zeros())
            }
        }
        /// Exact: 1/R where the interval meets the arc (sampling could step over it).
        fn max_curvature_over(&self, s0: f64, s1: f64) -> f64 {
            let meets = s1 >= Self::LEG && s0 <= Self::LEG + Self::arc();
            if meets { 1.0 / Self::R } else { 0.0 }
        }
    }

    #[test]
    fn a_corner_narrower_than_the_grid_keeps_the_limits_inside_it() {
        // 22 samples, 0.95 m apart: no grid point falls on the 1.6 cm arc (the nearest are
        // 0.47 m before and after it), where the curvature is 100 m⁻¹.
        let limits = SpeedLimits {
            samples: 22,
            ..SpeedLimits::default()
        };
        let traj = time_optimal(&Corner, &limits).unwrap();
        assert!(
            traj.s_m
                .iter()
                .all(|&s| !(Corner::LEG..=Corner::LEG + Corner::arc()).contains(&s))
        );
        // Sampled densely with the exact timing's speeds (b linear in s), the acceleration on
        // the arc itself stays within the limit.
        let mut on_arc = 0;
        for k in 0..traj.len() - 1 {
            let ds = traj.s_m[k + 1] - traj.s_m[k];
            let (b0, b1) = (
                traj.velocity[k].norm_squared(),
                traj.velocity[k + 1].norm_squared(),
            );
            for j in 0..=400 {
                let sigma = ds * f64::from(j) / 400.0;
                let b = b0 + (b1 - b0) * sigma / ds;
                let (_, t, n) = Corner.frame_at(traj.s_m[k] + sigma);
                let a = n * b + t * ((b1 - b0) / (2.0 * ds));
                on_arc += usize::from(n.norm() > 0.0);
                assert!(
                    a.norm() <= limits.a_max_mps2 * (1.0 + 1e-6),
                    "|a| = {} at s = {}",
                    a.norm(),
                    traj.s_m[k] + sigma
                );
                assert!(b.sqrt() <= limits.v_max_mps * (1.0 + 1e-9));
            }
        }
        assert!(on_arc > 0, "the dense samples reach the arc");
        // The profile crawls through the corner, far slower than a straight 20 m.
        let line = Line {
            length: Corner.length(),
            dir: Vector3::x(),
        };
        let straight = time_optimal(&line, &limits).unwrap();
        assert!(traj.duration_s() > straight.duration_s() + 1.0);
    }

    #[test]
    fn default_interval_curvature_finds_an_interior_peak() {
        // A bump of curvature inside the interval, between samples: κ(s) = 1/(1 + 100 (s − c)²).
        struct Bump;
        impl ArcLengthPath for Bump {
            fn length(&self) -> f64 {
                1.0
            }
            fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
                let k = 1.0 / (1.0 + 100.0 * (s - 0.537).powi(2));
                (Point3::new(s, 0.0, 0.0), Vector3::x(), Vector3::y() * k)
            }
        }
        // On an arc of radius 2 followed by a straight, the interval's maximum is 1/2 and lies
        // at its start; on the helix it is constant.
        let arc = Arc { r: 2.0, angle: 1.0 };
        assert_relative_eq!(arc.max_curvature_over(0.5, 1.5), 0.5, max_relative = 1e-12);
        let helix = Helix {
            r: 3.0,
            h: 0.5,
            turns: 1.0,
        };
        let expected = 3.0 / (9.0 + 0.25);
        assert_relative_eq!(
            helix.max_curvature_over(1.0, 2.0),
            expected,
            max_relative = 1e-12
        );
        assert_relative_eq!(Bump.max_curvature_over(0.0, 1.0), 1.0, max_relative = 1e-9);
    }

    #[test]
    fn optimum_never_slower_than_trapezoid() {
        check_never_slower(&Line {
            length: 30.0,
            dir: Vector3::x(),
        });
        check_never_slower(&Arc { r: 3.0, angle: 2.0 });
        check_never_slower(&Helix {
            r: 2.0,
            h: 0.5,
            turns: 1.5,
        });
        check_never_slower(&SCurve { r: 4.0 });
    }

    #[test]
    fn optimum_meets_the_limits_to_rounding() {
        // clarabel stops at a 1e-6 tolerance; the optimum must still not exceed a limit by
        // more than rounding, where the limits bind (the arc and S cruise at full acceleration).
        let helix = Helix {
            r: 2.0,
            h: 0.5,
            turns: 1.5,
        };
        let paths: [&dyn ArcLengthPath; 3] =
            [&SCurve { r: 4.0 }, &helix, &Arc { r: 3.0, angle: 2.0 }];
        for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
            let lim = limits(bound);
            for path in paths {
                let opt = time_optimal(&path, &lim).unwrap();
                assert_within_by(&opt, &lim, bound, 1e-12);
                assert!(
                    opt.max_acceleration_mps2() > 0.99 * lim.a_max_mps2,
                    "a limit binds"
                );
            }
        }
    }

    #[test]
    fn enforce_acceleration_scales_only_an_excess_away() {
        let path = SCurve { r: 4.0 };
        for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
            let lim = limits(bound);
            let grid = Grid::new(&path, &lim).unwrap();
            // The trapezoid is on the limits (to rounding); 90 % of it is strictly inside.
            let feasible = trapezoid_speeds(&grid, &lim);
            let inside: Vec<f64> = feasible.iter().map(|b| 0.9 * b).collect();
            let mut same = inside.clone();
            grid.enforce_acceleration(&mut same, &lim);
            assert_eq!(same, inside, "{bound:?}: a feasible profile is left alone");
            // 30 % too fast everywhere: the accelerations exceed a_max by up to 30 %.
            let mut fast: Vec<f64> = feasible.iter().map(|b| 1.3 * b).collect();
            grid.enforce_acceleration(&mut fast, &lim);
            let ratio = fast[1] / feasible[1];
            assert!(ratio < 1.0 + 1e-12, "{bound:?}: scaled back, ratio {ratio}");
            for (f, b) in fast.iter().zip(&feasible) {
                assert_relative_eq!(*f, ratio * b, max_relative = 1e-12);
            }
            let traj = grid.trajectory(&fast).unwrap();
            assert_within_by(&traj, &lim, bound, 1e-12);
            // Scaled back exactly onto the limit, not below it: the worst interval-end
            // acceleration is a_max.
            let size = |g: Vector3<f64>| match bound {
                LimitNorm::Euclidean => g.norm(),
                LimitNorm::PerAxis => g.amax(),
            };
            let worst = (0..grid.intervals())
                .flat_map(|k| {
                    let a = (fast[k + 1] - fast[k]) / (2.0 * grid.ds);
                    [k, k + 1].map(|j| size(grid.d2[j] * fast[j] + grid.d1[j] * a))
                })
                .fold(0.0, f64::max);
            assert_relative_eq!(worst, lim.a_max_mps2, max_relative = 1e-9);
        }
    }

    #[test]
    fn euclidean_cone_rows_are_the_acceleration_norm() {
        // The 3-row cone ‖R (a, b_j)‖ must equal ‖q'' b_j + q' a‖ for any q', q'' (here not
        // unit, not orthogonal, one tangent zero), at both ends of every interval.
        let d1 = [
            Vector3::new(0.6, 0.0, 0.8),
            Vector3::new(1.0, 2.0, -0.5),
            Vector3::zeros(),
            Vector3::new(-0.3, 0.1, 0.2),
            Vector3::new(0.0, 1.0, 0.0),
        ];
        let d2 = [
            Vector3::new(0.5, -1.0, 0.2),
            Vector3::new(2.0, 4.0, -1.0),
            Vector3::new(0.0, 3.0, 1.0),
            Vector3::new(0.4, 0.7, -2.0),
            Vector3::zeros(),
        ];
        let n = d1.len();
        let grid = Grid {
            ds: 0.7,
            s: (0..n).map(|k| 0.7 * k as f64).collect(),
            p: vec![Point3::origin(); n],
            d1: d1.to_vec(),
            d2: d2.to_vec(),
            b_cap: vec![f64::INFINITY; n],
        };
        let lim = SpeedLimits {
            samples: n,
            ..SpeedLimits::default()
        };
        let layout = Layout { n_int: n - 1 };
        let units = Units::of(&lim);
        let program = Program::build(&grid, &lim, layout, units);
        // Interior b_1..b_3 (in units), arbitrary; c and d play no part in these rows.
        let b = [0.0, 0.9, 0.35, 1.7, 0.0];
        let mut x = vec![0.0; layout.n_var()];
        for k in 1..n - 1 {
            x[layout.b(k).unwrap()] = b[k];
        }
        let mut slack = program.rhs.clone();
        for ((&r, &c), &v) in program.rows.iter().zip(&program.cols).zip(&program.vals) {
            slack[r] -= v * x[c];
        }
        // The velocity cone is empty (infinite caps), so the acceleration cones come first.
        let mut row = 0;
        for k in 0..n - 1 {
            let a = (b[k + 1] - b[k]) / (2.0 * program.ds);
            for j in [k, k + 1] {
                let direct = (program.d2[j] * b[j] + d1[j] * a).norm();
                assert_relative_eq!(slack[row], 1.0);
                let cone = slack[row + 1].hypot(slack[row + 2]);
                assert_relative_eq!(cone, direct, max_relative = 1e-12, epsilon = 1e-12);
                row += 3;
            }
        }
    }

    #[test]
    fn trajectory_is_consistent() {
        // Velocity is the time derivative of position (central differences on a fine grid).
        let path = Helix {
            r: 2.0,
            h: 0.5,
            turns: 1.0,
        };
        let lim = SpeedLimits {
            samples: 400,
            ..SpeedLimits::default()
        };
        let traj = time_optimal(&path, &lim).unwrap();
        let n = traj.len();
        for k in 0..n - 1 {
            // Constant s̈ on an interval: Δs = mean speed × Δt, exactly.
            let mean_speed = 0.5 * (traj.velocity[k].norm() + traj.velocity[k + 1].norm());
            let ds = traj.s_m[k + 1] - traj.s_m[k];
            assert_relative_eq!(
                mean_speed * (traj.t_s[k + 1] - traj.t_s[k]),
                ds,
                max_relative = 1e-9
            );
        }
        // Away from the ends (where speed grows like √s), central differences of position
        // match the velocity.
        for k in 10..n - 10 {
            let dt = traj.t_s[k + 1] - traj.t_s[k - 1];
            let fd = (traj.position[k + 1] - traj.position[k - 1]) / dt;
            let err = (fd - traj.velocity[k]).norm();
            assert!(err < 1e-2 * traj.velocity[k].norm(), "sample {k}: {err}");
        }
        assert_relative_eq!(traj.s_m[traj.len() - 1], path.length());
    }

    #[test]
    fn sample_at_interpolates_and_clamps() {
        let traj = Trajectory {
            t_s: vec![0.0, 1.0, 3.0],
            s_m: vec![0.0, 1.0, 2.0],
            position: vec![
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(1.0, 2.0, 0.0),
            ],
            velocity: vec![Vector3::zeros(), Vector3::x(), Vector3::y()],
            acceleration: vec![Vector3::x(), Vector3::zeros(), -Vector3::y()],
        };
        assert_eq!(traj.len(), 3);
        assert_relative_eq!(traj.duration_s(), 3.0);
        let (p, v, a) = traj.sample_at(2.0);
        assert_relative_eq!(p, Point3::new(1.0, 1.0, 0.0));
        assert_relative_eq!(v, Vector3::new(0.5, 0.5, 0.0));
        assert_relative_eq!(a, Vector3::new(0.0, -0.5, 0.0));
        let (p, _, _) = traj.sample_at(0.25);
        assert_relative_eq!(p, Point3::new(0.25, 0.0, 0.0));
        // Exactly on a sample.
        assert_relative_eq!(traj.sample_at(1.0).0, Point3::new(1.0, 0.0, 0.0));
        // Clamped.
        assert_eq!(traj.sample_at(-1.0), traj.sample_at(0.0));
        assert_eq!(traj.sample_at(f64::NAN), traj.sample_at(0.0));
        assert_relative_eq!(traj.sample_at(10.0).0, Point3::new(1.0, 2.0, 0.0));
        // Empty.
        let empty = Trajectory::default();
        assert!(empty.is_empty());
        assert_relative_eq!(empty.duration_s(), 0.0);
        assert_eq!(
            empty.sample_at(1.0),
            (Point3::origin(), Vector3::zeros(), Vector3::zeros())
        );
    }

    fn invalid_name(err: &NurbsError) -> &'static str {
        match err {
            NurbsError::InvalidInput { name, .. } => name,
            other => panic!("expected InvalidInput, got {other:?}"),
        }
    }

    fn both_reject(lim: &SpeedLimits, path: &dyn ArcLengthPath, field: &str) {
        let e1 = time_optimal(&path, lim).unwrap_err();
        let e2 = trapezoidal(&path, lim).unwrap_err();
        assert_eq!(invalid_name(&e1), field);
        assert_eq!(invalid_name(&e2), field);
    }

    fn unit_line() -> Line {
        Line {
            length: 10.0,
            dir: Vector3::x(),
        }
    }

    #[test]
    fn default_limits_are_valid() {
        let lim = SpeedLimits::default();
        lim.validate().unwrap();
        assert_relative_eq!(lim.v_max_mps, 5.0);
        assert_eq!(lim.bound, LimitNorm::Euclidean);
    }

    #[test]
    fn rejects_non_positive_v_max() {
        for v in [0.0, -1.0] {
            let lim = SpeedLimits {
                v_max_mps: v,
                ..SpeedLimits::default()
            };
            both_reject(&lim, &unit_line(), "v_max_mps");
        }
    }

    #[test]
    fn rejects_non_positive_a_max() {
        for a in [0.0, -2.0] {
            let lim = SpeedLimits {
                a_max_mps2: a,
                ..SpeedLimits::default()
            };
            both_reject(&lim, &unit_line(), "a_max_mps2");
        }
    }

    #[test]
    fn rejects_non_finite_limits() {
        for x in [f64::NAN, f64::INFINITY] {
            let lim = SpeedLimits {
                v_max_mps: x,
                ..SpeedLimits::default()
            };
            both_reject(&lim, &unit_line(), "v_max_mps");
            let lim = SpeedLimits {
                a_max_mps2: x,
                ..SpeedLimits::default()
            };
            both_reject(&lim, &unit_line(), "a_max_mps2");
        }
    }

    #[test]
    fn rejects_too_few_samples() {
        for samples in [0, 1, 2] {
            let lim = SpeedLimits {
                samples,
                ..SpeedLimits::default()
            };
            both_reject(&lim, &unit_line(), "samples");
            let msg = lim.validate().unwrap_err().to_string();
            assert!(msg.contains(&samples.to_string()), "{msg}");
        }
        // Three is enough.
        let lim = SpeedLimits {
            samples: 3,
            ..SpeedLimits::default()
        };
        assert!(time_optimal(&unit_line(), &lim).unwrap().duration_s() > 0.0);
    }

    #[test]
    fn long_paths_get_grid_points_at_most_max_spacing_apart() {
        let lim = SpeedLimits {
            max_spacing_m: Some(1.0),
            ..SpeedLimits::default()
        }; // 80 samples, at most 1 m apart
        assert_eq!(lim.grid_points(20.0).unwrap(), 80);
        assert_eq!(lim.grid_points(79.0).unwrap(), 80);
        assert_eq!(lim.grid_points(500.0).unwrap(), 501);
        assert_eq!(lim.grid_points(500.5).unwrap(), 502);
        let fixed = SpeedLimits {
            max_spacing_m: None,
            ..lim
        };
        assert_eq!(fixed.grid_points(500.0).unwrap(), 80);
        // The profile's samples really are that far apart.
        let line = Line {
            length: 300.0,
            dir: Vector3::x(),
        };
        let traj = time_optimal(&line, &lim).unwrap();
        assert_eq!(traj.len(), 301);
        assert!(traj.s_m.windows(2).all(|w| w[1] - w[0] <= 1.0 + 1e-9));
    }

    #[test]
    fn rejects_bad_max_spacing() {
        for spacing in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let lim = SpeedLimits {
                max_spacing_m: Some(spacing),
                ..SpeedLimits::default()
            };
            both_reject(&lim, &unit_line(), "max_spacing_m");
        }
        // So fine that the grid would be absurd: refused before anything is allocated.
        let lim = SpeedLimits {
            max_spacing_m: Some(1e-9),
            ..SpeedLimits::default()
        };
        let err = time_optimal(&unit_line(), &lim).unwrap_err();
        assert_eq!(invalid_name(&err), "max_spacing_m");
        assert!(err.to_string().contains("1000000"), "{err}");
    }

    #[test]
    fn rejects_zero_length_path() {
        for length in [0.0, -1.0, f64::NAN] {
            let line = Line {
                length,
                dir: Vector3::x(),
            };
            both_reject(&SpeedLimits::default(), &line, "path");
        }
    }

    #[test]
    fn rejects_non_finite_frame() {
        let line = Line {
            length: 1.0,
            dir: Vector3::new(f64::NAN, 0.0, 0.0),
        };
        both_reject(&SpeedLimits::default(), &line, "path");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn line_time_matches_analytic(
            length in 0.5..100.0_f64, v in 0.5..10.0_f64, a in 0.5..5.0_f64,
        ) {
            let lim = SpeedLimits { v_max_mps: v, a_max_mps2: a, samples: 200, ..SpeedLimits::default() };
            let line = Line { length, dir: Vector3::y() };
            let opt = time_optimal(&line, &lim).unwrap();
            let expected = line_time(length, v, a);
            prop_assert!((opt.duration_s() - expected).abs() <= 0.02 * expected);
        }

        #[test]
        fn arcs_respect_limits_and_beat_trapezoid(
            r in 0.5..20.0_f64, angle in 0.1..6.0_f64, per_axis in any::<bool>(),
        ) {
            let bound = if per_axis { LimitNorm::PerAxis } else { LimitNorm::Euclidean };
            let lim = limits(bound);
            let arc = Arc { r, angle };
            let opt = time_optimal(&arc, &lim).unwrap();
            let trap = trapezoidal(&arc, &lim).unwrap();
            prop_assert!(opt.duration_s() <= trap.duration_s() * (1.0 + 1e-6));
            assert_within(&opt, &lim, bound);
            assert_within(&trap, &lim, bound);
        }
    }
}

/// A NURBS curve as a path in arc length, for [`time_optimal`] and [`trapezoidal`].
///
/// `frame_at(s)` inverts the arc length (Newton on the cached Gauss–Legendre panels), then turns
/// the parametric derivatives into arc-length ones: `T = C'/|C'|` and
/// `d²p/ds² = (C'' − (C''·T)·T) / |C'|²`, perpendicular to `T`. A cusp (`C' = 0`) or a failed
/// inversion yields a NaN frame, which both speed profiles reject with a typed error.
impl ArcLengthPath for crate::NurbsCurve {
    fn length(&self) -> f64 {
        self.arc_length()
    }

    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let nan = Vector3::repeat(f64::NAN);
        let s = s.clamp(0.0, self.arc_length());
        let Ok(u) = self.parameter_at_length(s) else {
            return (Point3::from(nan), nan, nan);
        };
        let Ok([c, d1, d2]) = self.derivatives(u, 2) else {
            return (Point3::from(nan), nan, nan);
        };
        let speed = d1.norm();
        if !(speed > 0.0 && speed.is_finite()) {
            return (Point3::from(c), nan, nan);
        }
        let tangent = d1 / speed;
        let normal_part = d2 - tangent * d2.dot(&tangent);
        (Point3::from(c), tangent, normal_part / (speed * speed))
    }

    /// An upper bound on the curvature between the two arc lengths, certified knot span by knot
    /// span ([`NurbsCurve::max_curvature_between`](crate::NurbsCurve::max_curvature_between)).
    fn max_curvature_over(&self, s0: f64, s1: f64) -> f64 {
        let total = self.arc_length();
        let (Ok(u0), Ok(u1)) = (
            self.parameter_at_length(s0.clamp(0.0, total)),
            self.parameter_at_length(s1.clamp(0.0, total)),
        ) else {
            return f64::NAN;
        };
        crate::NurbsCurve::max_curvature_between(self, u0, u1).map_or(f64::NAN, |(kappa, _)| kappa)
    }
}

#[cfg(test)]
mod nurbs_path_tests {
    use super::*;
    use crate::{NurbsCurve, SmoothingConfig};
    use approx::assert_relative_eq;

    /// The largest |a| of `curve`'s time-optimal profile under `limits`, resampled every 2 cm
    /// with the exact timing (the `nurbs_speed` fuzz target's check).
    fn densest_acceleration(curve: &NurbsCurve, limits: &SpeedLimits) -> f64 {
        let profile = time_optimal(curve, limits).unwrap();
        let resampled = profile.resample_along(curve, 0.02).unwrap();
        resampled
            .acceleration
            .iter()
            .map(Vector3::norm)
            .fold(0.0, f64::max)
    }

    /// The curve a `nurbs_speed` fuzz case fits: `points` with densities `d_obs` at `alpha`.
    fn fuzzed_curve(points: &[[f64; 3]], d_obs: &[f64], alpha: f64) -> NurbsCurve {
        let points: Vec<Point3<f64>> = points.iter().map(|p| Point3::from(*p)).collect();
        let config = SmoothingConfig {
            alpha,
            ..SmoothingConfig::default()
        };
        NurbsCurve::from_waypoints(&points, d_obs, &config).unwrap()
    }

    /// The fuzz target's check: with `v_max = a_max = limit`, the densely resampled profile
    /// keeps `a_max` (to 1e-3).
    fn assert_keeps_a_max(curve: &NurbsCurve, limit: f64) {
        let limits = SpeedLimits {
            v_max_mps: limit,
            a_max_mps2: limit,
            ..SpeedLimits::default()
        };
        let worst = densest_acceleration(curve, &limits);
        assert!(worst <= limits.a_max_mps2 * (1.0 + 1e-3), "|a| = {worst}");
    }

    /// The `nurbs_speed` fuzz target's find (stop 14): out-and-back waypoints at α = 1 give a
    /// curve whose parametric speed dips almost to zero between two curvature samples, with a
    /// spike of 1.8e8 m⁻¹ there. The span search saw 0.11 m⁻¹, and the profile flew through at
    /// `v_max` with 10.7 m/s² against a limit of 4.25. The certified bound holds the spike, and
    /// the profile keeps `a_max` everywhere, dense sampling included.
    #[test]
    fn a_near_cusp_between_curvature_samples_is_found_and_slowed_for() {
        let points = [
            [30.75, -30.25, -30.25],
            [11.75, 31.5, 27.5],
            [-7.0, -0.25, -0.25],
            [-13.25, -30.25, -30.25],
            [-7.0, -0.25, -0.25],
            [-13.25, -30.25, -30.25],
            [-30.25, -30.25, -13.25],
            [15.75, -13.75, -8.75],
            [12.75, 12.75, 24.25],
            [-0.25, -0.25, -0.25],
        ];
        let curve = fuzzed_curve(&points, &[0.0; 10], 1.0);
        // Around the spike: the bound is at least the densely sampled maximum.
        let (u0, u1) = (0.5266, 0.5460);
        let dense = (0..=20_000)
            .map(|j| {
                curve
                    .curvature(u0 + (u1 - u0) * f64::from(j) / 20_000.0)
                    .unwrap()
            })
            .fold(0.0, f64::max);
        assert!(dense > 1e6, "the fixture has its near-cusp: {dense}");
        let (found, _) = curve.max_curvature_between(u0, u1).unwrap();
        assert!(found >= dense, "found {found} against {dense}");
        assert_keeps_a_max(&curve, 4.25);
    }

    /// The `nurbs_speed` fuzz target's second find (stop 14, after the near-cusp fix).
    /// Near-reversing waypoints give a curvature that oscillates over a few centimetres of
    /// arc. In the profile's grid interval around s = 1.7 m the sampled span search found a
    /// peak of 23.9 m⁻¹ where dense sampling finds 29.5, so the profile's 0.141 m/s there
    /// needed 0.58 m/s² against `a_max` = 0.5. The certified bound
    /// ([`NurbsCurve::max_curvature_between`]) cannot miss it.
    #[test]
    fn a_curvature_peak_between_samples_is_slowed_for() {
        let points = [
            [12.75, -30.25, 8.75],
            [14.75, 20.5, -0.25],
            [13.0, -30.25, 8.75],
            [14.75, 20.5, 5.5],
            [-25.5, 14.75, 11.25],
        ];
        let d_obs = [6.0 / 13.0, 12.0 / 13.0, 0.0, 0.0, 0.0];
        assert_keeps_a_max(&fuzzed_curve(&points, &d_obs, 0.0), 0.5);
    }

    /// A quarter circle of radius 10 m as an exact rational quadratic: its arc-length frame has
    /// unit tangent and curvature 1/r, and the optimal profile respects the limits.
    #[test]
    fn nurbs_quarter_circle_is_an_arc_length_path() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let curve = NurbsCurve::new(
            2,
            vec![
                Point3::new(10.0, 0.0, 0.0),
                Point3::new(10.0, 10.0, 0.0),
                Point3::new(0.0, 10.0, 0.0),
            ],
            vec![1.0, h, 1.0],
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        assert_relative_eq!(
            curve.length(),
            5.0 * std::f64::consts::PI,
            max_relative = 1e-9
        );
        for k in 0..=10 {
            let (p, t, n) = curve.frame_at(curve.length() * f64::from(k) / 10.0);
            assert_relative_eq!(p.coords.norm(), 10.0, max_relative = 1e-9);
            assert_relative_eq!(t.norm(), 1.0, max_relative = 1e-9);
            assert_relative_eq!(n.norm(), 0.1, max_relative = 1e-6);
            assert!(t.dot(&n).abs() < 1e-9);
        }
        let limits = SpeedLimits::default();
        let fast = time_optimal(&curve, &limits).unwrap();
        let slow = trapezoidal(&curve, &limits).unwrap();
        assert!(fast.duration_s() <= slow.duration_s() * (1.0 + 1e-6));
        assert!(fast.max_speed_mps() <= limits.v_max_mps * (1.0 + 1e-3));
        assert!(fast.max_acceleration_mps2() <= limits.a_max_mps2 * (1.0 + 1e-3));
    }

    #[test]
    fn smoothed_waypoints_time_parameterise() {
        let points = [
            Point3::new(0.0, 0.0, 1.0),
            Point3::new(10.0, 0.0, 1.0),
            Point3::new(10.0, 10.0, 1.0),
            Point3::new(20.0, 10.0, 3.0),
        ];
        let curve =
            NurbsCurve::from_waypoints(&points, &[0.0, 0.2, 0.1, 0.0], &SmoothingConfig::default())
                .unwrap();
        let traj = time_optimal(&curve, &SpeedLimits::default()).unwrap();
        assert_relative_eq!(traj.position[0], points[0], epsilon = 1e-9);
        assert_relative_eq!(traj.position[traj.len() - 1], points[3], epsilon = 1e-6);
        assert!(traj.velocity[0].norm() < 1e-6 && traj.velocity[traj.len() - 1].norm() < 1e-6);
    }
}
