use super::super::grid::Grid;
use super::super::socp::{Units, clarabel_speeds, fast_settings};
use super::super::trapezoid::trapezoid_speeds;
use super::solve;
use crate::{LimitNorm, NurbsCurve, SmoothingConfig, SpeedLimits};
use clarabel::solver::DefaultSettings;
use nalgebra::{Point3, Vector3};

/// Curves fitted through zigzag waypoints of growing sharpness, 3-D, with a few densities.
fn curves() -> Vec<NurbsCurve> {
    (0..6)
        .map(|c| {
            let points: Vec<Point3<f64>> = (0..8)
                .map(|i| {
                    let x = i as f64 * (3.0 + c as f64);
                    let y = if i % 2 == 0 {
                        0.0
                    } else {
                        2.0 + 1.5 * c as f64
                    };
                    let z = (i as f64 * 0.7 + c as f64).sin() * 2.0;
                    Point3::new(x, y, z)
                })
                .collect();
            let d_obs: Vec<f64> = (0..8).map(|i| ((i * 7 + c) % 5) as f64 * 0.2).collect();
            let config = SmoothingConfig {
                alpha: 0.2 + 0.15 * c as f64,
                ..SmoothingConfig::default()
            };
            NurbsCurve::from_waypoints(&points, &d_obs, &config).expect("the zigzag fits")
        })
        .collect()
}

/// Every combination of norm, limits and grid the comparisons run over.
fn all_limits() -> Vec<SpeedLimits> {
    let mut all = Vec::new();
    for bound in [LimitNorm::Euclidean, LimitNorm::PerAxis] {
        for (v, a) in [(5.0, 2.0), (1.0, 0.5), (15.0, 8.0), (0.3, 6.0), (20.0, 0.2)] {
            for (samples, spacing) in [(80, Some(0.75)), (20, None), (300, None)] {
                all.push(SpeedLimits {
                    v_max_mps: v,
                    a_max_mps2: a,
                    samples,
                    max_spacing_m: spacing,
                    bound,
                });
            }
        }
    }
    all
}

/// The largest ratio of an interval-end acceleration to `a_max`, and of a speed to its cap.
fn worst_ratios(grid: &Grid, b: &[f64], limits: &SpeedLimits) -> (f64, f64) {
    let size = |g: Vector3<f64>| match limits.bound {
        LimitNorm::Euclidean => g.norm(),
        LimitNorm::PerAxis => g.amax(),
    };
    let mut accel = 0.0_f64;
    for k in 0..grid.intervals() {
        let a = (b[k + 1] - b[k]) / (2.0 * grid.ds);
        for j in [k, k + 1] {
            accel = accel.max(size(grid.d2[j] * b[j] + grid.d1[j] * a) / limits.a_max_mps2);
        }
    }
    let speed = b
        .iter()
        .zip(&grid.b_cap)
        .map(|(x, cap)| x / cap)
        .fold(0.0, f64::max);
    (accel, speed)
}

/// clarabel with its default settings (tolerances `1e-8`): the reference optimum.
fn tight() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    }
}

/// The duration of clarabel's solution (with [`tight`] settings, or where that fails those
/// of [`time_optimal`](crate::time_optimal)) once it is made to meet the limits as
/// [`time_optimal`](crate::time_optimal) does.
fn clarabel_duration(grid: &Grid, limits: &SpeedLimits) -> f64 {
    let attempts = [tight(), fast_settings()];
    let (mut b, _) =
        clarabel_speeds(grid, limits, Units::of(limits), &attempts).expect("clarabel solves");
    for (x, cap) in b.iter_mut().zip(&grid.b_cap) {
        *x = x.clamp(0.0, *cap);
    }
    grid.enforce_acceleration(&mut b, limits);
    grid.duration_s(&b)
}

/// Over 180 programs (six fitted curves, both norms, five pairs of limits, three grids), the
/// barrier method meets every limit at the grid without any rounding, and its duration is never
/// longer than clarabel's (made to meet the limits) by more than `2e-7`, nor than the
/// trapezoidal profile's. (Where clarabel stops short of its tolerance, ours is up to about
/// `2e-5` shorter.)
#[test]
fn barrier_method_matches_clarabel_and_keeps_the_limits() {
    for curve in curves() {
        for limits in all_limits() {
            let grid = Grid::new(&curve, &limits).expect("the grid samples");
            let trapezoid = trapezoid_speeds(&grid, &limits);
            let b = solve(&grid, &limits, Units::of(&limits), &trapezoid)
                .expect("the barrier method converges");
            let (accel, speed) = worst_ratios(&grid, &b, &limits);
            assert!(accel < 1.0 && speed < 1.0, "{limits:?}: {accel}, {speed}");
            let ours = grid.duration_s(&b);
            let theirs = clarabel_duration(&grid, &limits);
            assert!(
                ours <= theirs * (1.0 + 2e-7),
                "{limits:?}: {ours} s against clarabel's {theirs} s"
            );
            assert!(
                ours <= grid.duration_s(&trapezoid),
                "{limits:?}: slower than trapezoid"
            );
        }
    }
}

/// A start on the boundary (at rest everywhere) is not strictly inside: the method declines,
/// and [`time_optimal`](crate::time_optimal) falls back to clarabel.
#[test]
fn a_start_outside_the_interior_is_declined() {
    let curve = &curves()[0];
    let limits = SpeedLimits::default();
    let grid = Grid::new(curve, &limits).expect("the grid samples");
    let at_rest = vec![0.0; grid.s.len()];
    assert!(solve(&grid, &limits, Units::of(&limits), &at_rest).is_none());
}
