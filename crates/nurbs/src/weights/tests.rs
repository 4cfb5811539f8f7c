#![expect(
    clippy::float_cmp,
    reason = "exact equality checks values copied unchanged (error fields, knots, exact zeros)"
)]

use super::*;
use crate::curve::SPAN_TOLERANCE;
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
    let err = NurbsCurve::from_waypoints(&[Point3::origin()], &[0.0], &SmoothingConfig::default())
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
    let err =
        NurbsCurve::from_waypoints(&zig_zag(), &[0.0; 6], &SmoothingConfig::default()).unwrap_err();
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
    let err =
        NurbsCurve::from_waypoints(&points, &[0.0; 7], &SmoothingConfig::default()).unwrap_err();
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
    let err =
        NurbsCurve::from_waypoints(&zig_zag(), &d_obs, &SmoothingConfig::default()).unwrap_err();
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
    let err =
        NurbsCurve::from_waypoints(&zig_zag(), &d_obs, &SmoothingConfig::default()).unwrap_err();
    assert!(
        matches!(err, NurbsError::DensityOutOfRange { index: 5, value } if value == 1.5),
        "{err}"
    );
    d_obs[5] = -0.1;
    let err =
        NurbsCurve::from_waypoints(&zig_zag(), &d_obs, &SmoothingConfig::default()).unwrap_err();
    assert!(
        matches!(err, NurbsError::DensityOutOfRange { index: 5, .. }),
        "{err}"
    );
}

#[test]
fn rejects_duplicate_waypoints() {
    let mut points = zig_zag();
    points[3] = points[2];
    let err =
        NurbsCurve::from_waypoints(&points, &[0.0; 7], &SmoothingConfig::default()).unwrap_err();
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

#[test]
fn pruned_span_maxima_decide_as_the_full_bounds_do() {
    // Curves of gentle and sharp spans: the zig-zag under every α, and its equal-weight form.
    let (points, d_obs) = pinned_zig_zag();
    let knots = chord_length_knots(&points, 3).unwrap();
    let mut curves =
        vec![NurbsCurve::new(3, points.clone(), vec![1.0; points.len()], knots).unwrap()];
    for alpha in [0.0, 0.5, 1.0] {
        curves.push(NurbsCurve::from_waypoints(&points, &d_obs, &config(alpha)).unwrap());
    }
    for curve in &curves {
        let full = curve.span_max_curvatures();
        let max = full.iter().copied().fold(0.0, f64::max);
        // With no floor the running maximum only skips spans that cannot raise it.
        let pruned = curve.max_span_curvature(|_| false, 0.0, SPAN_TOLERANCE);
        assert_relative_eq!(pruned, max, max_relative = 1e-12);
        let skip_first = curve.max_span_curvature(|s| s == 0, 0.0, SPAN_TOLERANCE);
        let rest = full[1..].iter().copied().fold(0.0, f64::max);
        assert_relative_eq!(skip_first, rest, max_relative = 1e-12);
        for floor in [0.5 * max, 0.99 * max, 1.01 * max, 2.0 * max] {
            // Above the floor: the full maximum. At most the floor: a bound, so the full
            // maximum (within its tolerance of the true one) is at most the floor to that
            // tolerance.
            let at_floor = curve.max_span_curvature(|_| false, floor, SPAN_TOLERANCE);
            if at_floor > floor {
                assert_relative_eq!(at_floor, max, max_relative = 1e-12);
            } else {
                assert!(
                    max <= floor * (1.0 + SPAN_TOLERANCE) + 1e-9,
                    "{max} vs {floor}"
                );
            }
            let entries = curve.span_max_curvatures_above(floor);
            for (&k, &f) in entries.iter().zip(&full) {
                if k > floor {
                    assert_relative_eq!(k, f, max_relative = 1e-12);
                } else {
                    assert!(f <= floor * (1.0 + SPAN_TOLERANCE) + 1e-9, "{f} vs {floor}");
                }
            }
        }
        assert!(max > 0.0, "the zig-zag turns");
    }
}

#[test]
fn a_span_that_keeps_its_shape_near_the_bound_does_not_end_the_contrast_search() {
    // A small regular zig-zag of equal densities and equal turns (equal Eq. 8 weights, so two
    // of its spans keep their shape for every contrast), then the pinned zig-zag, whose
    // alternating densities sharpen its spans with the contrast.
    let wide: Vec<_> = (0..6)
        .map(|i| {
            Point3::new(
                f64::from(i) * 0.75 - 4.5,
                if i % 2 == 0 { 0.0 } else { 0.375 },
                1.0,
            )
        })
        .collect();
    let (zig, d_zig) = pinned_zig_zag();
    let points: Vec<_> = wide.iter().copied().chain(zig).collect();
    let d_obs: Vec<f64> = std::iter::repeat_n(0.05, wide.len()).chain(d_zig).collect();
    let alphas = curvature_indices(&points, 0.5).unwrap();
    let w8 = density_weights(&d_obs, &alphas, 0.5, 10.0, 1e-3).unwrap();
    let flat = {
        let knots = chord_length_knots(&points, 3).unwrap();
        NurbsCurve::new(3, points.clone(), vec![1.0; points.len()], knots).unwrap()
    };
    let flat_spans = flat.span_max_curvatures();
    let eq8_spans = NurbsCurve::from_waypoints(&points, &d_obs, &config(0.5))
        .unwrap()
        .span_max_curvatures();
    let fixed = |s: usize| w8[s..=s + 3].iter().all(|&w| w == w8[s]);
    assert!(fixed(1) && fixed(2) && !fixed(3), "{w8:?}");
    // The fixed spans 1.5 % below the bound: within the 2 % the search settles for.
    let bound = flat_spans[1].max(flat_spans[2]) / 0.985;
    assert!(
        flat_spans[5..].iter().all(|&k| k < bound) && eq8_spans[5..].iter().any(|&k| k > bound),
        "{flat_spans:?} {eq8_spans:?}"
    );
    let cfg = SmoothingConfig {
        max_curvature_per_m: Some(bound),
        ..config(0.5)
    };
    let spans = NurbsCurve::from_waypoints(&points, &d_obs, &cfg)
        .unwrap()
        .span_max_curvatures();
    // The spans the contrast moves reach the bound, to within 2 %, and keep it.
    let varying = (0..spans.len()).filter(|&s| !fixed(s) && flat_spans[s] < bound);
    let sharpest = varying.map(|s| spans[s]).fold(0.0, f64::max);
    assert!(
        sharpest <= bound && sharpest >= bound * (-0.02_f64).exp(),
        "sharpest span that the contrast moves {sharpest}, bound {bound}: {spans:?}"
    );
}
