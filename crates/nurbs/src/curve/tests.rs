#![expect(
    clippy::float_cmp,
    reason = "exact equality checks values copied unchanged (error fields, knots, exact zeros)"
)]

use super::*;
use approx::assert_relative_eq;
use proptest::prelude::*;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// The `nurbs_speed` fuzz target's curve: out to a waypoint and straight back along the same
/// line. Its curvature formula is 0 everywhere, but it turns back at the far end: an
/// infinite curvature there, so no speed profile may pass it at speed.
#[test]
fn a_curve_that_runs_back_along_itself_has_an_infinite_curvature() {
    let p = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(3.5, 10.0, 15.25),
        Point3::new(0.0, 0.0, 0.0),
    ];
    let curve =
        NurbsCurve::from_waypoints(&p, &[0.0; 3], &crate::SmoothingConfig::default()).unwrap();
    let (kappa, u) = curve.max_curvature();
    assert!(kappa.is_infinite(), "{kappa} at {u}");
    // Where it turns back: the farthest point from the start.
    let reach = |u: f64| (curve.point(u).unwrap() - p[0]).norm();
    let farthest = (0..=1000)
        .map(|i| reach(f64::from(i) / 1000.0))
        .fold(0.0, f64::max);
    assert!(
        (reach(u) - farthest).abs() < 1e-3 * farthest,
        "{} vs {farthest}",
        reach(u)
    );
    // No speed profile passes the turn (a profile that did would reach about 1.5e13 m/s² in
    // the fuzz target's dense check): both refuse the curve, naming the cusp.
    let limits = crate::SpeedLimits::default();
    for profile in [
        crate::time_optimal(&curve, &limits),
        crate::trapezoidal(&curve, &limits),
    ] {
        match profile {
            Err(NurbsError::InvalidInput {
                name: "path",
                reason,
            }) => {
                assert!(reason.contains("cusp"), "{reason}");
            }
            other => panic!("expected the cusp refused, got {other:?}"),
        }
    }
}

fn quarter_circle(r: f64) -> NurbsCurve {
    NurbsCurve::new(
        2,
        vec![
            Point3::new(r, 0.0, 0.0),
            Point3::new(r, r, 0.0),
            Point3::new(0.0, r, 0.0),
        ],
        vec![1.0, FRAC_1_SQRT_2, 1.0],
        vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    )
    .unwrap()
}

/// The standard 9-point full circle (Piegl & Tiller Ex. 7.2), in a tilted plane at an offset
/// so no coordinate is special.
fn full_circle(r: f64) -> NurbsCurve {
    let corners = [
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (-1.0, 1.0),
        (-1.0, 0.0),
        (-1.0, -1.0),
        (0.0, -1.0),
        (1.0, -1.0),
        (1.0, 0.0),
    ];
    let e1 = Vector3::new(1.0, 0.0, 1.0).normalize();
    let e2 = Vector3::new(0.0, 1.0, 0.0);
    let centre = Point3::new(3.0, -2.0, 5.0);
    let points = corners
        .iter()
        .map(|&(a, b)| centre + r * (a * e1 + b * e2))
        .collect();
    let weights = (0..9)
        .map(|i| if i % 2 == 0 { 1.0 } else { FRAC_1_SQRT_2 })
        .collect();
    let knots = vec![
        0.0, 0.0, 0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1.0, 1.0, 1.0,
    ];
    NurbsCurve::new(2, points, weights, knots).unwrap()
}

fn wiggly() -> NurbsCurve {
    NurbsCurve::new(
        3,
        vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 2.0, 0.5),
            Point3::new(3.0, -1.0, 1.0),
            Point3::new(4.0, 3.0, 0.0),
            Point3::new(6.0, 1.0, 2.0),
            Point3::new(7.0, 0.0, 1.0),
        ],
        vec![1.0, 3.0, 0.5, 2.0, 1.5, 1.0],
        vec![0.0, 0.0, 0.0, 0.0, 0.3, 0.45, 1.0, 1.0, 1.0, 1.0],
    )
    .unwrap()
}

fn line() -> NurbsCurve {
    NurbsCurve::new(
        1,
        vec![Point3::new(1.0, 2.0, 3.0), Point3::new(4.0, 6.0, 3.0)],
        vec![1.0, 1.0],
        vec![0.0, 0.0, 1.0, 1.0],
    )
    .unwrap()
}

#[test]
fn clamped_ends_interpolate_first_and_last_control_points() {
    for curve in [wiggly(), quarter_circle(2.0), full_circle(1.5)] {
        let (min, max) = curve.domain();
        let pts = curve.control_points();
        assert_relative_eq!(curve.point(min).unwrap(), pts[0], epsilon = 1e-12);
        assert_relative_eq!(
            curve.point(max).unwrap(),
            pts[pts.len() - 1],
            epsilon = 1e-12
        );
    }
}

#[test]
fn degree_one_curve_is_the_control_polyline() {
    let points = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(1.0, 1.0, 0.0),
        Point3::new(3.0, 1.0, 2.0),
        Point3::new(3.0, -2.0, 2.0),
    ];
    let knots = vec![0.0, 0.0, 0.2, 0.7, 1.0, 1.0];
    let curve = NurbsCurve::new(1, points.clone(), vec![1.0; 4], knots.clone()).unwrap();
    for (i, p) in points.iter().enumerate() {
        assert_relative_eq!(curve.point(knots[i + 1]).unwrap(), *p, epsilon = 1e-12);
    }
    for i in 0..3 {
        let mid = 0.5 * (knots[i + 1] + knots[i + 2]);
        let expected = Point3::from(0.5 * (points[i].coords + points[i + 1].coords));
        assert_relative_eq!(curve.point(mid).unwrap(), expected, epsilon = 1e-12);
    }
}

proptest! {
    #[test]
    fn uniform_weight_scaling_leaves_the_curve_unchanged(scale in 1e-3f64..1e3, u in 0.0f64..=1.0) {
        let c = wiggly();
        let scaled: Vec<f64> = c.weights().iter().map(|w| w * scale).collect();
        let d = NurbsCurve::new(3, c.control_points().to_vec(), scaled, c.knots().to_vec()).unwrap();
        let (a, b) = (c.derivatives(u, 2).unwrap(), d.derivatives(u, 2).unwrap());
        for k in 0..3 {
            prop_assert!((a[k] - b[k]).norm() <= 1e-9 * (1.0 + a[k].norm()), "k = {k}: {} vs {}", a[k], b[k]);
        }
    }

    #[test]
    fn curve_stays_in_the_convex_hull_box(u in 0.0f64..=1.0) {
        // Convex-hull property of NURBS with positive weights.
        let c = wiggly();
        let p = c.point(u).unwrap();
        for axis in 0..3 {
            let lo = c.control_points().iter().map(|q| q[axis]).fold(f64::INFINITY, f64::min);
            let hi = c.control_points().iter().map(|q| q[axis]).fold(f64::NEG_INFINITY, f64::max);
            prop_assert!(p[axis] >= lo - 1e-12 && p[axis] <= hi + 1e-12);
        }
    }
}

#[test]
fn derivatives_agree_with_central_finite_differences() {
    let c = wiggly();
    let h = 1e-5;
    // Stay inside spans: finite differences straddling a knot see the jump in C''.
    for &u in &[0.05, 0.2, 0.37, 0.6, 0.8, 0.95] {
        let [p, d1, d2] = c.derivatives(u, 2).unwrap();
        let plus = c.point(u + h).unwrap().coords;
        let minus = c.point(u - h).unwrap().coords;
        assert_relative_eq!(p, c.point(u).unwrap().coords, epsilon = 1e-12);
        assert_relative_eq!(
            d1,
            (plus - minus) / (2.0 * h),
            epsilon = 1e-5 * (1.0 + d1.norm())
        );
        assert_relative_eq!(
            d2,
            (plus - 2.0 * p + minus) / (h * h),
            epsilon = 1e-3 * (1.0 + d2.norm())
        );
    }
}

#[test]
fn derivatives_into_matches_single_evaluation() {
    let c = wiggly();
    let params: Vec<f64> = (0..=50).map(|j| f64::from(j) / 50.0).collect();
    for order in 0..=2 {
        let mut out = vec![Vector3::zeros(); params.len()];
        c.derivatives_into(&params, order, &mut out).unwrap();
        for (&u, o) in params.iter().zip(&out) {
            assert_relative_eq!(*o, c.derivatives(u, order).unwrap()[order], epsilon = 1e-12);
        }
    }
    let mut kappa = vec![0.0; params.len()];
    c.curvature_into(&params, &mut kappa).unwrap();
    for (&u, &k) in params.iter().zip(&kappa) {
        assert_relative_eq!(k, c.curvature(u).unwrap(), epsilon = 1e-12);
    }
}

#[test]
fn evaluate_into_matches_point_in_any_order() {
    let c = wiggly();
    let params = [0.9, 0.1, 0.45, 0.3, 1.0, 0.0, 0.300_000_1, 0.7];
    let mut out = [Point3::origin(); 8];
    c.evaluate_into(&params, &mut out).unwrap();
    for (&u, o) in params.iter().zip(&out) {
        assert_relative_eq!(*o, c.point(u).unwrap(), epsilon = 1e-12);
    }
}

#[test]
fn quarter_circle_has_curvature_one_over_r() {
    let r = 2.5;
    let c = quarter_circle(r);
    for j in 0..=20 {
        let u = f64::from(j) / 20.0;
        assert_relative_eq!(c.point(u).unwrap().coords.norm(), r, epsilon = 1e-12);
        assert_relative_eq!(c.curvature(u).unwrap(), 1.0 / r, epsilon = 1e-12);
    }
}

#[test]
fn full_circle_has_curvature_one_over_r() {
    let r = 0.75;
    let c = full_circle(r);
    let centre = Point3::new(3.0, -2.0, 5.0);
    for j in 0..=64 {
        let u = f64::from(j) / 64.0;
        assert_relative_eq!((c.point(u).unwrap() - centre).norm(), r, epsilon = 1e-12);
        assert_relative_eq!(c.curvature(u).unwrap(), 1.0 / r, epsilon = 1e-10);
    }
    assert_relative_eq!(c.arc_length(), 2.0 * PI * r, max_relative = 1e-9);
}

#[test]
fn arc_length_of_a_straight_line() {
    let c = line();
    assert_relative_eq!(c.arc_length(), 5.0, max_relative = 1e-12);
    assert_relative_eq!(
        c.arc_length_between(0.2, 0.6).unwrap(),
        2.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        c.arc_length_between(0.6, 0.2).unwrap(),
        -2.0,
        max_relative = 1e-12
    );
    // A straight line with uneven weights is still straight but not uniformly parameterised.
    let uneven = NurbsCurve::new(
        2,
        vec![
            Point3::origin(),
            Point3::new(1.0, 1.0, 1.0),
            Point3::new(4.0, 4.0, 4.0),
        ],
        vec![1.0, 5.0, 0.5],
        vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    )
    .unwrap();
    assert_relative_eq!(uneven.arc_length(), 4.0 * 3f64.sqrt(), max_relative = 1e-9);
}

#[test]
fn arc_length_of_the_quarter_circle() {
    let r = 3.0;
    assert_relative_eq!(
        quarter_circle(r).arc_length(),
        PI * r / 2.0,
        max_relative = 1e-9
    );
}

#[test]
fn sample_by_arc_length_is_evenly_spaced() {
    // On a circle equal arcs have equal chords, so the chords check the spacing directly.
    let c = quarter_circle(2.0);
    let pts = c.sample_by_arc_length(17).unwrap();
    assert_eq!(pts.len(), 17);
    assert_relative_eq!(pts[0], Point3::new(2.0, 0.0, 0.0));
    assert_relative_eq!(pts[16], Point3::new(0.0, 2.0, 0.0));
    let chord = 2.0 * 2.0 * (PI / 4.0 / 16.0).sin();
    for w in pts.windows(2) {
        assert!(((w[1] - w[0]).norm() - chord).abs() < 1e-6);
    }
    // On a general curve, consecutive arc lengths are equal.
    let c = wiggly();
    let params = c.parameters_by_arc_length(40).unwrap();
    let step = c.arc_length() / 39.0;
    for w in params.windows(2) {
        assert!((c.arc_length_between(w[0], w[1]).unwrap() - step).abs() < 1e-6 * step);
    }
}

#[test]
fn absurd_sample_counts_are_refused_before_allocating() {
    // `sample_by_arc_length(2**40)` would ask for 8 TiB: refused before allocating.
    let c = quarter_circle(1.0);
    for n in [MAX_ARC_LENGTH_SAMPLES + 1, 1 << 40, usize::MAX] {
        assert!(matches!(
            c.parameters_by_arc_length(n),
            Err(NurbsError::TooManySamples { count, max: MAX_ARC_LENGTH_SAMPLES }) if count == n
        ));
        assert!(matches!(
            c.sample_by_arc_length(n),
            Err(NurbsError::TooManySamples { .. })
        ));
    }
}

#[test]
fn parameter_at_length_round_trips() {
    let c = wiggly();
    let total = c.arc_length();
    for j in 0..=30 {
        let s = total * f64::from(j) / 30.0;
        let u = c.parameter_at_length(s).unwrap();
        assert_relative_eq!(
            c.arc_length_between(0.0, u).unwrap(),
            s,
            epsilon = 1e-9 * total
        );
    }
    for &u in &[0.0, 0.13, 0.3, 0.31, 0.77, 1.0] {
        let s = c.arc_length_between(0.0, u).unwrap();
        assert_relative_eq!(c.parameter_at_length(s).unwrap(), u, epsilon = 1e-9);
    }
}

#[test]
fn cusp_has_infinite_curvature_and_inversion_survives_it() {
    // Out and straight back: the quadratic stops at u = 1/2.
    let c = NurbsCurve::new(
        2,
        vec![
            Point3::origin(),
            Point3::new(2.0, 0.0, 0.0),
            Point3::origin(),
        ],
        vec![1.0, 1.0, 1.0],
        vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    )
    .unwrap();
    assert!(c.curvature(0.5).unwrap().is_infinite());
    assert_relative_eq!(c.arc_length(), 2.0, max_relative = 1e-9);
    let u = c.parameter_at_length(1.5).unwrap();
    assert_relative_eq!(
        c.point(u).unwrap(),
        Point3::new(0.5, 0.0, 0.0),
        epsilon = 1e-9
    );
}

// ---- invalid input, one test per case ----

fn pts(n: usize) -> Vec<Point3<f64>> {
    (0..n)
        .map(|i| Point3::new(i as f64, (i % 2) as f64, 0.0))
        .collect()
}

#[test]
fn rejects_degree_zero() {
    let err = NurbsCurve::new(0, pts(3), vec![1.0; 3], vec![0.0, 0.5, 1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::InvalidDegree {
                degree: 0,
                max: MAX_DEGREE
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_degree_above_max() {
    let n = MAX_DEGREE + 2;
    let err = NurbsCurve::new(MAX_DEGREE + 1, pts(n), vec![1.0; n], vec![0.0; 2 * n]).unwrap_err();
    assert!(
        matches!(err, NurbsError::InvalidDegree { degree, .. } if degree == MAX_DEGREE + 1),
        "{err}"
    );
}

#[test]
fn rejects_too_few_control_points() {
    let err = NurbsCurve::new(3, pts(3), vec![1.0; 3], vec![0.0; 7]).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::TooFewControlPoints {
                count: 3,
                degree: 3
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_wrong_knot_count() {
    let err =
        NurbsCurve::new(2, pts(4), vec![1.0; 4], vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::KnotCount {
                expected: 7,
                actual: 6
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_wrong_weight_count() {
    let err = NurbsCurve::new(1, pts(2), vec![1.0], vec![0.0, 0.0, 1.0, 1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::LengthMismatch {
                expected: 2,
                actual: 1,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_non_positive_weight() {
    let err = NurbsCurve::new(
        1,
        pts(3),
        vec![1.0, 0.0, 1.0],
        vec![0.0, 0.0, 0.5, 1.0, 1.0],
    )
    .unwrap_err();
    assert!(
        matches!(err, NurbsError::NonPositiveWeight { index: 1, value } if value == 0.0),
        "{err}"
    );
    let err = NurbsCurve::new(
        1,
        pts(3),
        vec![1.0, 1.0, -2.0],
        vec![0.0, 0.0, 0.5, 1.0, 1.0],
    )
    .unwrap_err();
    assert!(
        matches!(err, NurbsError::NonPositiveWeight { index: 2, value } if value == -2.0),
        "{err}"
    );
}

#[test]
fn rejects_non_finite_control_point() {
    let mut p = pts(3);
    p[1].y = f64::INFINITY;
    let err = NurbsCurve::new(1, p, vec![1.0; 3], vec![0.0, 0.0, 0.5, 1.0, 1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::NonFinite {
                what: "control point",
                index: 1
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_non_finite_weight() {
    let err = NurbsCurve::new(
        1,
        pts(3),
        vec![1.0, f64::NAN, 1.0],
        vec![0.0, 0.0, 0.5, 1.0, 1.0],
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::NonFinite {
                what: "weight",
                index: 1
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_non_finite_knot() {
    let err =
        NurbsCurve::new(1, pts(3), vec![1.0; 3], vec![0.0, 0.0, f64::NAN, 1.0, 1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::NonFinite {
                what: "knot",
                index: 2
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_decreasing_knots() {
    let err = NurbsCurve::new(
        2,
        pts(4),
        vec![1.0; 4],
        vec![0.0, 0.0, 0.0, 0.6, 0.4, 1.0, 1.0],
    )
    .unwrap_err();
    assert!(
        matches!(err, NurbsError::KnotsNotNondecreasing { index: 4, previous, value } if previous == 0.6 && value == 0.4),
        "{err}"
    );
}

#[test]
fn rejects_unclamped_start() {
    let err = NurbsCurve::new(
        2,
        pts(4),
        vec![1.0; 4],
        vec![0.0, 0.0, 0.2, 0.5, 1.0, 1.0, 1.0],
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::NotClamped {
                end: "start",
                multiplicity: 2,
                required: 3
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_unclamped_end() {
    let err = NurbsCurve::new(
        2,
        pts(4),
        vec![1.0; 4],
        vec![0.0, 0.0, 0.0, 0.5, 0.8, 1.0, 1.0],
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::NotClamped {
                end: "end",
                multiplicity: 2,
                required: 3
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_uniform_unclamped_knots() {
    let knots: Vec<f64> = (0..8).map(f64::from).collect();
    let err = NurbsCurve::new(3, pts(4), vec![1.0; 4], knots).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::NotClamped {
                end: "start",
                multiplicity: 1,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_interior_knot_of_multiplicity_above_degree() {
    let err =
        NurbsCurve::new(1, pts(4), vec![1.0; 4], vec![0.0, 0.0, 0.5, 0.5, 1.0, 1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            NurbsError::KnotMultiplicity {
                index: 2,
                multiplicity: 2,
                degree: 1,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn rejects_degenerate_domain() {
    let err = NurbsCurve::new(1, pts(2), vec![1.0; 2], vec![1.0; 4]).unwrap_err();
    assert!(matches!(err, NurbsError::DegenerateDomain { .. }), "{err}");
}

#[test]
fn rejects_parameter_outside_domain() {
    let c = line();
    for u in [-1e-9, 1.0 + 1e-9, f64::NAN] {
        assert!(matches!(
            c.point(u),
            Err(NurbsError::ParameterOutsideDomain {
                min: 0.0,
                max: 1.0,
                ..
            })
        ));
        assert!(matches!(
            c.derivatives(u, 1),
            Err(NurbsError::ParameterOutsideDomain { .. })
        ));
        assert!(matches!(
            c.curvature(u),
            Err(NurbsError::ParameterOutsideDomain { .. })
        ));
    }
    let mut out = [Point3::origin(); 2];
    assert!(
        matches!(c.evaluate_into(&[0.5, 2.0], &mut out), Err(NurbsError::ParameterOutsideDomain { u, .. }) if u == 2.0)
    );
    // Nothing was written.
    assert_eq!(out[0], Point3::origin());
}

#[test]
fn rejects_derivative_order_above_two() {
    let c = line();
    assert!(matches!(
        c.derivatives(0.5, 3),
        Err(NurbsError::DerivativeOrder { order: 3, max: 2 })
    ));
    let mut out = [Vector3::zeros(); 1];
    assert!(matches!(
        c.derivatives_into(&[0.5], 3, &mut out),
        Err(NurbsError::DerivativeOrder { .. })
    ));
}

#[test]
fn rejects_output_buffer_of_wrong_length() {
    let c = line();
    let mut out = [Point3::origin(); 1];
    assert!(matches!(
        c.evaluate_into(&[0.1, 0.2], &mut out),
        Err(NurbsError::LengthMismatch {
            expected: 2,
            actual: 1,
            ..
        })
    ));
}

#[test]
fn rejects_arc_length_out_of_range() {
    let c = line();
    assert!(matches!(
        c.parameter_at_length(-0.1),
        Err(NurbsError::ArcLengthOutOfRange { .. })
    ));
    assert!(matches!(
        c.parameter_at_length(5.1),
        Err(NurbsError::ArcLengthOutOfRange { .. })
    ));
    assert!(matches!(
        c.parameter_at_length(f64::NAN),
        Err(NurbsError::ArcLengthOutOfRange { .. })
    ));
    assert_relative_eq!(c.parameter_at_length(5.0).unwrap(), 1.0);
}

#[test]
fn rejects_fewer_than_two_samples() {
    assert!(matches!(
        line().sample_by_arc_length(1),
        Err(NurbsError::TooFewSamples { count: 1 })
    ));
}

/// A span whose control points coincide has `|C'|` of rounding size only; the arc length
/// must still come back at once, without bisecting to the depth limit in every branch.
#[test]
fn coincident_control_points_do_not_explode_the_quadrature() {
    let p = Point3::new(1.1, 2.3, -0.7);
    let end = Point3::new(5.0, 1.0, 2.0);
    let curve = NurbsCurve::new(
        2,
        vec![p, p, p, p, end],
        vec![0.3, 1.7, 2.9, 0.45, 1.0],
        vec![0.0, 0.0, 0.0, 0.3, 0.6, 1.0, 1.0, 1.0],
    )
    .unwrap();
    let chord = (end - p).norm();
    let length = curve.arc_length();
    assert!(
        (length - chord).abs() < 1e-6 * chord,
        "{length} vs straight {chord}"
    );
}

/// The certified curvature bound against dense sampling.
mod max_curvature {
    use super::*;
    use crate::SmoothingConfig;

    /// Eq. 8 curves with heavy free-space corners, and a plain one.
    fn curves() -> Vec<NurbsCurve> {
        let points: Vec<Point3<f64>> = [
            (0.0, 0.0, 1.0),
            (3.0, 0.5, 1.0),
            (5.0, 4.0, 2.0),
            (9.0, 4.5, 2.0),
            (10.0, 9.0, 1.0),
            (14.0, 10.0, 3.0),
        ]
        .iter()
        .map(|&(x, y, z)| Point3::new(x, y, z))
        .collect();
        [
            [0.0, 0.1, 0.0, 0.2, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.3, 0.0, 0.5, 0.0, 0.04, 0.0],
        ]
        .iter()
        .map(|d| NurbsCurve::from_waypoints(&points, d, &SmoothingConfig::default()).unwrap())
        .collect()
    }

    #[test]
    fn max_curvature_matches_dense_sampling_and_is_never_below_it() {
        for curve in curves() {
            let (kappa, at) = curve.max_curvature();
            // A bound, met by the curvature where it reports it to within the tolerance.
            let found = curve.curvature(at).unwrap();
            assert!(
                found <= kappa && found >= kappa * (1.0 - crate::CURVATURE_TOLERANCE) - 1e-9,
                "{found} at {at} against the bound {kappa}"
            );
            let n = 200_000;
            let dense = (0..=n)
                .map(|j| curve.curvature(f64::from(j) / f64::from(n)).unwrap())
                .fold(0.0, f64::max);
            assert!(
                kappa >= dense * (1.0 - 1e-12),
                "{kappa} below dense {dense}"
            );
            assert!(kappa <= dense * (1.0 + 1e-4), "{kappa} above dense {dense}");
            // On sub-intervals too, in either order.
            for (a, b) in [(0.1, 0.35), (0.5, 0.52), (0.9, 0.2)] {
                let (k, u) = curve.max_curvature_between(a, b).unwrap();
                assert!((a.min(b)..=a.max(b)).contains(&u));
                let dense = (0..=20_000)
                    .map(|j| {
                        let u = a + (b - a) * f64::from(j) / 20_000.0;
                        curve.curvature(u).unwrap()
                    })
                    .fold(0.0, f64::max);
                assert!(
                    k >= dense * (1.0 - 1e-12) && k <= dense * (1.0 + 1e-4),
                    "{k} vs {dense}"
                );
            }
        }
    }

    #[test]
    fn eq8_leaves_corners_far_sharper_than_their_legs() {
        // Heavy free-space corners next to light ones.
        let (kappa, _) = curves()[0].max_curvature();
        assert!(kappa > 10.0, "{kappa}");
    }

    #[test]
    fn max_curvature_rejects_parameters_outside_the_domain() {
        let c = &curves()[1];
        assert!(matches!(
            c.max_curvature_between(-0.1, 0.5),
            Err(NurbsError::ParameterOutsideDomain { .. })
        ));
        assert!(matches!(
            c.max_curvature_between(0.5, f64::NAN),
            Err(NurbsError::ParameterOutsideDomain { .. })
        ));
    }
}

#[test]
fn arc_length_sampling_agrees_with_single_inversions() {
    // Consecutive inversions start from the last known point; each must land where an
    // inversion from scratch does, dense or sparse, on curves of every kind here.
    for c in [wiggly(), quarter_circle(2.0), line()] {
        let total = c.arc_length();
        for n in [2, 3, 40, 5_000] {
            let params = c.parameters_by_arc_length(n).unwrap();
            assert_eq!(params.len(), n);
            for (k, &u) in params.iter().enumerate() {
                let s = total * k as f64 / (n - 1) as f64;
                let alone = c.parameter_at_length(s).unwrap();
                let gap = c.arc_length_between(alone, u).unwrap().abs();
                assert!(gap <= 1e-10 * total, "n = {n}, sample {k}: {gap} m apart");
            }
            assert!(params.windows(2).all(|w| w[0] <= w[1]), "increasing");
        }
    }
}

/// `∫_{u0}^{u1} |C'|` by the composite 3-point Gauss–Legendre rule over every knot span (its
/// nodes are interior, so a kink at a knot is never evaluated on the wrong side), `|C'|` from
/// [`NurbsCurve::derivatives`] (the basis-function recurrence, not the arc-length integrand).
fn composite_length(c: &NurbsCurve, u0: f64, u1: f64) -> f64 {
    let mut cuts: Vec<f64> = c
        .knots()
        .iter()
        .copied()
        .filter(|&k| k > u0 && k < u1)
        .collect();
    cuts.insert(0, u0);
    cuts.push(u1);
    cuts.dedup();
    let speed = |u: f64| c.derivatives(u, 1).unwrap()[1].norm();
    let node = (0.6f64).sqrt();
    cuts.windows(2)
        .map(|w| {
            let m = 2000;
            let h = (w[1] - w[0]) / f64::from(m);
            (0..m)
                .map(|j| {
                    let centre = w[0] + h * (f64::from(j) + 0.5);
                    let half = 0.5 * h;
                    half * (5.0 * speed(centre - half * node)
                        + 8.0 * speed(centre)
                        + 5.0 * speed(centre + half * node))
                        / 9.0
                })
                .sum::<f64>()
        })
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn arc_length_agrees_with_a_composite_rule_on_the_basis_derivatives(
        degree in 1usize..=5,
        seed_points in prop::collection::vec((-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64), 6..12),
        weight_logs in prop::collection::vec(-1.5..1.5f64, 12),
        gaps in prop::collection::vec(0.0..1.0f64, 12),
        (a, b) in (0.0..1.0f64, 0.0..1.0f64),
    ) {
        // Rational, with uneven and sometimes repeated interior knots.
        let n = seed_points.len();
        let points: Vec<Point3<f64>> = seed_points.iter().map(|&(x, y, z)| Point3::new(x, y, z)).collect();
        let weights: Vec<f64> = weight_logs[..n].iter().map(|l| l.exp()).collect();
        let mut knots = vec![0.0; degree + 1];
        let (mut last, mut run) = (0.0, 0);
        for &g in &gaps[..n - degree - 1] {
            // A small gap repeats the previous knot, up to multiplicity `degree`.
            if g < 0.15 && run > 0 && run < degree {
                run += 1;
            } else {
                last += 0.05 + g;
                run = 1;
            }
            knots.push(last);
        }
        knots.extend(std::iter::repeat_n(last + 0.05 + gaps[11], degree + 1));
        let c = NurbsCurve::new(degree, points, weights, knots).unwrap();
        let (min, max) = c.domain();
        let (u0, u1) = (min + (max - min) * a.min(b), min + (max - min) * a.max(b));
        let expected = composite_length(&c, u0, u1);
        let got = c.arc_length_between(u0, u1).unwrap();
        prop_assert!((got - expected).abs() <= 1e-8 * (1.0 + c.arc_length()), "{got} vs {expected}");
        let total = composite_length(&c, min, max);
        prop_assert!((c.arc_length() - total).abs() <= 1e-8 * (1.0 + total), "{} vs {total}", c.arc_length());
    }
}
