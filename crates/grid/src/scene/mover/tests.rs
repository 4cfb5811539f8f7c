#![expect(
    clippy::float_cmp,
    reason = "knots, corners and distances here are short decimals or exact sums, equal to the bit"
)]

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

use crate::{GridError, Mover};

fn cube(edge: f64) -> Vector3<f64> {
    Vector3::repeat(edge)
}

/// The centre at `t` by a plain linear search over the segments, independent of
/// `Mover::centre_at`'s binary search and wrapping.
fn centre_by_scan(knots: &[[f64; 4]], t: f64) -> Point3<f64> {
    let p = |k: &[f64; 4]| Point3::new(k[1], k[2], k[3]);
    if t <= knots[0][0] {
        return p(&knots[0]);
    }
    for w in knots.windows(2) {
        if t <= w[1][0] {
            let s = (t - w[0][0]) / (w[1][0] - w[0][0]);
            return p(&w[0]) + (p(&w[1]) - p(&w[0])) * s;
        }
    }
    p(&knots[knots.len() - 1])
}

#[test]
fn interpolates_between_knots_at_constant_speed() {
    let knots = vec![
        [1.0, 0.0, 0.0, 2.0],
        [3.0, 4.0, 0.0, 2.0],
        [4.0, 4.0, 3.0, 5.0],
    ];
    let m = Mover::new(Vector3::new(2.0, 1.0, 0.5), knots).unwrap();
    assert_relative_eq!(m.centre_at(2.0).unwrap(), Point3::new(2.0, 0.0, 2.0));
    assert_relative_eq!(m.centre_at(3.0).unwrap(), Point3::new(4.0, 0.0, 2.0));
    assert_relative_eq!(m.centre_at(3.5).unwrap(), Point3::new(4.0, 1.5, 3.5));
    let b = m.aabb_at(2.0).unwrap();
    assert_relative_eq!(b.min, Point3::new(1.0, -0.5, 1.75));
    assert_relative_eq!(b.max, Point3::new(3.0, 0.5, 2.25));
    assert_eq!(m.period_s(), None);
    assert_eq!((m.start_s(), m.end_s()), (1.0, 4.0));
}

#[test]
fn a_path_that_does_not_loop_holds_its_ends() {
    let m = Mover::new(cube(1.0), vec![[0.0, 1.0, 2.0, 3.0], [1.0, 5.0, 2.0, 3.0]]).unwrap();
    for t in [-1e9, -1.0, 0.0] {
        assert_eq!(m.centre_at(t).unwrap(), Point3::new(1.0, 2.0, 3.0));
    }
    for t in [1.0, 2.0, 1e9] {
        assert_eq!(m.centre_at(t).unwrap(), Point3::new(5.0, 2.0, 3.0));
    }
    let still = Mover::new(cube(1.0), vec![[5.0, 1.0, 1.0, 1.0]]).unwrap();
    assert_eq!(
        still.centre_at(-3.0).unwrap(),
        still.centre_at(30.0).unwrap()
    );
}

#[test]
fn a_looped_path_repeats_before_and_after_its_knots() {
    let knots = vec![
        [2.0, 0.0, 0.0, 0.0],
        [4.0, 8.0, 0.0, 0.0],
        [6.0, 0.0, 0.0, 0.0],
    ];
    let m = Mover::looped(cube(1.0), knots.clone()).unwrap();
    assert_eq!(m.period_s(), Some(4.0));
    for t in [2.0, 2.5, 3.0, 4.0, 5.9] {
        let expected = centre_by_scan(&knots, t);
        for k in [-3.0, -1.0, 1.0, 10.0] {
            assert_relative_eq!(m.centre_at(t + 4.0 * k).unwrap(), expected, epsilon = 1e-9);
        }
    }
    let still = Mover::looped(cube(1.0), vec![[0.0, 1.0, 2.0, 3.0]]).unwrap();
    assert_eq!(still.period_s(), Some(0.0));
    assert_eq!(still.centre_at(7.0).unwrap(), Point3::new(1.0, 2.0, 3.0));
}

#[test]
fn swept_box_holds_every_position() {
    let m = Mover::new(
        Vector3::new(2.0, 4.0, 6.0),
        vec![[0.0, 0.0, 0.0, 0.0], [1.0, 10.0, -5.0, 3.0]],
    )
    .unwrap();
    assert_eq!(
        m.swept_aabb().to_array(),
        [-1.0, -7.0, -3.0, 11.0, 2.0, 6.0]
    );
}

#[test]
fn a_size_that_is_not_positive_and_finite_is_refused() {
    for size in [
        Vector3::new(0.0, 1.0, 1.0),
        Vector3::new(1.0, -1.0, 1.0),
        Vector3::new(1.0, 1.0, f64::NAN),
        Vector3::new(f64::INFINITY, 1.0, 1.0),
    ] {
        let err = Mover::new(size, vec![[0.0; 4]]).unwrap_err();
        assert!(
            matches!(err, GridError::InvalidMoverSize { size_m }
                if size_m.map(f64::to_bits) == <[f64; 3]>::from(size).map(f64::to_bits)),
            "{err}"
        );
    }
}

#[test]
fn an_empty_path_is_refused() {
    let err = Mover::new(cube(1.0), vec![]).unwrap_err();
    assert!(matches!(err, GridError::EmptyMoverPath), "{err}");
}

#[test]
fn a_non_finite_knot_is_refused_by_index() {
    let knots = vec![[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, f64::NAN, 0.0]];
    let err = Mover::new(cube(1.0), knots).unwrap_err();
    assert!(
        matches!(err, GridError::NonFiniteMoverKnot { index: 1, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("knot 1"), "{err}");
    let err = Mover::new(cube(1.0), vec![[f64::INFINITY, 0.0, 0.0, 0.0]]).unwrap_err();
    assert!(
        matches!(err, GridError::NonFiniteMoverKnot { index: 0, .. }),
        "{err}"
    );
}

#[test]
fn knot_times_that_do_not_increase_are_refused() {
    for t in [1.0, 0.5] {
        let knots = vec![
            [0.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0],
            [t, 2.0, 0.0, 0.0],
        ];
        let err = Mover::new(cube(1.0), knots).unwrap_err();
        match err {
            GridError::NonIncreasingMoverTime {
                index,
                t_s,
                previous_t_s,
            } => assert_eq!((index, t_s, previous_t_s), (2, t, 1.0)),
            other => panic!("expected NonIncreasingMoverTime, got {other}"),
        }
    }
}

#[test]
fn a_looped_path_must_end_where_it_starts() {
    let knots = vec![[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]];
    let err = Mover::looped(cube(1.0), knots.clone()).unwrap_err();
    assert!(
        matches!(err, GridError::OpenMoverLoop { first, last } if first == [0.0; 3] && last == [1.0, 0.0, 0.0]),
        "{err}"
    );
    assert!(
        Mover::new(cube(1.0), knots).is_ok(),
        "an open path may run once"
    );
}

#[test]
fn a_non_finite_query_time_is_refused() {
    let m = Mover::looped(cube(1.0), vec![[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]).unwrap();
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(
            matches!(m.aabb_at(t), Err(GridError::NonFiniteTime { .. })),
            "t = {t}"
        );
    }
}

fn arb_knots() -> impl Strategy<Value = Vec<[f64; 4]>> {
    prop::collection::vec((0.01f64..5.0, prop::array::uniform3(-50.0f64..50.0)), 1..8).prop_map(
        |steps| {
            let mut t = -3.0;
            steps
                .into_iter()
                .map(|(dt, p)| {
                    t += dt;
                    [t, p[0], p[1], p[2]]
                })
                .collect()
        },
    )
}

proptest! {
    #[test]
    fn centre_matches_a_linear_scan_and_stays_in_the_swept_box(
        knots in arb_knots(),
        ts in prop::collection::vec(-20.0f64..40.0, 1..20),
    ) {
        let m = Mover::new(cube(1.5), knots.clone()).unwrap();
        let swept = m.swept_aabb();
        for t in ts {
            let c = m.centre_at(t).unwrap();
            let expected = centre_by_scan(&knots, t);
            prop_assert!((c - expected).norm() < 1e-9, "t = {t}: {c} vs {expected}");
            let b = m.aabb_at(t).unwrap();
            prop_assert!(swept.contains(&b.min) && swept.contains(&b.max));
        }
    }

    #[test]
    fn a_looped_path_has_its_period(knots in arb_knots(), t in -20.0f64..40.0, k in -3i32..4) {
        let mut knots = knots;
        let first = knots[0];
        let end = knots[knots.len() - 1][0] + 1.0;
        knots.push([end, first[1], first[2], first[3]]);
        let m = Mover::looped(cube(1.0), knots).unwrap();
        let period = m.period_s().unwrap();
        let a = m.centre_at(t).unwrap();
        let b = m.centre_at(t + f64::from(k) * period).unwrap();
        // A phase that rounds across a knot moves the centre by at most speed × rounding.
        prop_assert!((a - b).norm() < 1e-6, "{a} vs {b}");
    }
}
