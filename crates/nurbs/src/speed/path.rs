//! [`ArcLengthPath`]: what a speed profile needs of a path, and its implementation for
//! [`NurbsCurve`](crate::NurbsCurve).

use nalgebra::{Point3, Vector3};

/// A geometric path parameterised by arc length `s ∈ [0, length]`.
///
/// [`time_optimal`] and [`trapezoidal`] sample a path through
/// [`sample_grid`](Self::sample_grid), at [`SpeedLimits::samples`] (or more, see
/// [`SpeedLimits::max_spacing_m`]) evenly spaced values of `s`, `0` and `length` included.
///
/// [`time_optimal`]: crate::time_optimal
/// [`trapezoidal`]: crate::trapezoidal
/// [`SpeedLimits::samples`]: crate::SpeedLimits::samples
/// [`SpeedLimits::max_spacing_m`]: crate::SpeedLimits::max_spacing_m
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
        default_max_curvature_over(self, s0, s1)
    }

    /// The frames ([`frame_at`](Self::frame_at)) at the `n ≥ 2` evenly spaced arc lengths
    /// `s_k = k·length/(n − 1)` (the last exactly `length`) and the largest curvature
    /// ([`max_curvature_over`](Self::max_curvature_over)) on each of the `n − 1` intervals
    /// between them, appended to `frames` and `curvatures`: what both speed profiles sample.
    ///
    /// The provided method calls those two methods; a path that can share work between
    /// neighbouring points should say so here (a [`NurbsCurve`](crate::NurbsCurve) inverts
    /// each arc length once, starting from the one before).
    fn sample_grid(
        &self,
        n: usize,
        frames: &mut Vec<(Point3<f64>, Vector3<f64>, Vector3<f64>)>,
        curvatures: &mut Vec<f64>,
    ) {
        let s = grid_lengths(self.length(), n);
        frames.extend((0..n).map(|k| self.frame_at(s(k))));
        curvatures
            .extend((0..n.saturating_sub(1)).map(|k| self.max_curvature_over(s(k), s(k + 1))));
    }
}

/// Position, unit tangent and `d²p/ds²` at one arc length ([`ArcLengthPath::frame_at`]).
type Frame = (Point3<f64>, Vector3<f64>, Vector3<f64>);

/// The arc length of grid point `k` of `n` on a path of `length`: `k·length/(n − 1)`, and
/// exactly `length` for the last.
pub(super) fn grid_lengths(length: f64, n: usize) -> impl Fn(usize) -> f64 {
    let ds = length / (n.max(2) - 1) as f64;
    move |k| if k + 1 >= n { length } else { k as f64 * ds }
}

/// [`ArcLengthPath::max_curvature_over`]'s provided search.
fn default_max_curvature_over<P: ArcLengthPath + ?Sized>(path: &P, s0: f64, s1: f64) -> f64 {
    let kappa = |s: f64| path.frame_at(s).2.norm();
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

    fn sample_grid(
        &self,
        n: usize,
        frames: &mut Vec<(Point3<f64>, Vector3<f64>, Vector3<f64>)>,
        curvatures: &mut Vec<f64>,
    ) {
        (**self).sample_grid(n, frames, curvatures);
    }
}

/// A NURBS curve as a path in arc length, for [`time_optimal`] and [`trapezoidal`].
///
/// `frame_at(s)` inverts the arc length (Newton on the cached Gauss–Legendre panels), then turns
/// the parametric derivatives into arc-length ones: `T = C'/|C'|` and
/// `d²p/ds² = (C'' − (C''·T)·T) / |C'|²`, perpendicular to `T`. A cusp (`C' = 0`) or a failed
/// inversion yields a NaN frame, which both speed profiles reject with a typed error.
///
/// [`time_optimal`]: crate::time_optimal
/// [`trapezoidal`]: crate::trapezoidal
impl ArcLengthPath for crate::NurbsCurve {
    fn length(&self) -> f64 {
        self.arc_length()
    }

    fn frame_at(&self, s: f64) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
        let s = s.clamp(0.0, self.arc_length());
        frame_at_parameter(self, self.parameter_at_length(s).unwrap_or(f64::NAN))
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

    /// The parameters of all grid points at once
    /// ([`NurbsCurve::parameters_by_arc_length`](crate::NurbsCurve::parameters_by_arc_length),
    /// each inversion starting from the last), then the frames and certified interval
    /// curvatures there: one inversion per point instead of three.
    fn sample_grid(
        &self,
        n: usize,
        frames: &mut Vec<(Point3<f64>, Vector3<f64>, Vector3<f64>)>,
        curvatures: &mut Vec<f64>,
    ) {
        let Ok(params) = self.parameters_by_arc_length(n) else {
            let nan = Vector3::repeat(f64::NAN);
            frames.extend((0..n).map(|_| (Point3::from(nan), nan, nan)));
            curvatures.extend((1..n).map(|_| f64::NAN));
            return;
        };
        frames.extend(params.iter().map(|&u| frame_at_parameter(self, u)));
        curvatures.extend(params.windows(2).map(|w| {
            crate::NurbsCurve::max_curvature_between(self, w[0], w[1])
                .map_or(f64::NAN, |(kappa, _)| kappa)
        }));
    }
}

/// [`ArcLengthPath::frame_at`] of a NURBS curve at parameter `u` (NaN for a NaN `u`).
fn frame_at_parameter(curve: &crate::NurbsCurve, u: f64) -> Frame {
    let nan = Vector3::repeat(f64::NAN);
    let Ok([c, d1, d2]) = curve.derivatives(u, 2) else {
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

#[cfg(test)]
mod tests;
