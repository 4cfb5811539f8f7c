use crate::{ArcLengthPath, NurbsCurve, SmoothingConfig, SpeedLimits, time_optimal, trapezoidal};
use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};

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

/// A `nurbs_speed` fuzz case: out-and-back waypoints at α = 1 give a curve whose parametric
/// speed dips almost to zero between two curvature samples, with a spike of 1.8e8 m⁻¹ there.
/// A sampled span search sees 0.11 m⁻¹, and a profile built on it flies through at `v_max`
/// with 10.7 m/s² against a limit of 4.25. The certified bound holds the spike, and the
/// profile keeps `a_max` everywhere, dense sampling included.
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

/// A `nurbs_speed` fuzz case: near-reversing waypoints give a curvature that oscillates over a
/// few centimetres of arc. In the profile's grid interval around s = 1.7 m a sampled span
/// search finds a peak of 23.9 m⁻¹ where dense sampling finds 29.5, so a profile built on it
/// flies 0.141 m/s there, needing 0.58 m/s² against `a_max` = 0.5. The certified bound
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

/// A NURBS curve's one-pass grid sampling gives the frames and certified interval curvatures
/// of `frame_at` and `max_curvature_over` at the same evenly spaced arc lengths.
#[test]
fn nurbs_grid_sampling_matches_the_pointwise_methods() {
    let points = [
        [0.0, 0.0, 0.0],
        [4.0, 3.0, 1.0],
        [9.0, -1.0, 2.0],
        [12.0, 6.0, 0.5],
        [18.0, 2.0, 3.0],
    ];
    let curve = fuzzed_curve(&points, &[0.0, 0.3, 0.8, 0.2, 0.0], 0.5);
    let n = 57;
    let (mut frames, mut curvatures) = (Vec::new(), Vec::new());
    curve.sample_grid(n, &mut frames, &mut curvatures);
    assert_eq!((frames.len(), curvatures.len()), (n, n - 1));
    let length = curve.length();
    let s = |k: usize| {
        if k + 1 == n {
            length
        } else {
            k as f64 * length / (n - 1) as f64
        }
    };
    for (k, (p, d1, d2)) in frames.iter().enumerate() {
        let (q, e1, e2) = curve.frame_at(s(k));
        assert!((p - q).norm() <= 1e-9, "point {k}");
        assert!((d1 - e1).norm() <= 1e-9, "tangent {k}");
        assert!(
            (d2 - e2).norm() <= 1e-9 * (1.0 + e2.norm()),
            "curvature vector {k}"
        );
    }
    for (k, kappa) in curvatures.iter().enumerate() {
        let expected = curve.max_curvature_over(s(k), s(k + 1));
        assert_relative_eq!(*kappa, expected, max_relative = 1e-9);
    }
}
