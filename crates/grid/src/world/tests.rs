use approx::assert_relative_eq;
use proptest::prelude::*;

use super::box_math::{first_contact, segment_box_distance_sq};
use super::*;
use crate::{GridIndex, paper_scene};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{ShapeCastOptions, cast_shapes};
use parry3d_f64::shape::Ball;

fn bx(a: [f64; 6]) -> Aabb {
    Aabb::from_array(a).unwrap()
}

fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

/// `per_segment + 1` evenly spaced points on every segment, endpoints included:
/// `(segment, parameter, point)`.
fn densify(samples: &[Point3<f64>], per_segment: usize) -> Vec<(usize, f64, Point3<f64>)> {
    let mut out = Vec::new();
    for (s, w) in samples.windows(2).enumerate() {
        for q in 0..=per_segment {
            let t = q as f64 / per_segment as f64;
            out.push((s, t, w[0] + (w[1] - w[0]) * t));
        }
    }
    if samples.len() == 1 {
        out.push((0, 0.0, samples[0]));
    }
    out
}

/// The minimum distance from the segment `a`–`b` to the box, by golden-section search on the
/// (convex) distance along the segment: an oracle independent of the piecewise closed form.
fn golden_segment_distance(bx: &Aabb, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let f = |t: f64| bx.distance_to(&(a + (b - a) * t));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(x1) <= f(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
}

fn brute_distance(boxes: &[Aabb], q: &Point3<f64>) -> f64 {
    boxes
        .iter()
        .map(|b| b.distance_to(q))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn planted_collision_is_found_at_the_analytic_entry_point() {
    let world = ObstacleWorld::from_boxes(&[
        bx([20.0, 20.0, 0.0, 25.0, 25.0, 10.0]),
        bx([4.0, -1.0, -1.0, 6.0, 1.0, 1.0]),
    ])
    .unwrap();
    // The box is entered along segment 1 (x from 2 to 8): the sphere first touches the face
    // x = 4 when its centre is at x = 3.5, a parameter of 1.5 / 6 = 0.25.
    let samples = [p(0.0, 0.0, 0.0), p(2.0, 0.0, 0.0), p(8.0, 0.0, 0.0)];
    let Certificate::Collision {
        segment_index,
        parameter,
        point,
        obstacle,
    } = world.certify(&samples, 0.5).unwrap()
    else {
        panic!("a line through the box was certified");
    };
    assert_eq!(segment_index, 1);
    assert_eq!(obstacle, 1);
    assert_relative_eq!(parameter, 0.25, epsilon = 1e-6);
    assert_relative_eq!(point, p(3.5, 0.0, 0.0), epsilon = 1e-6);
}

#[test]
fn oblique_collision_parameter_matches_the_analytic_one() {
    // Centre moving along (1, 1, 0)/√2·t from (0, 0, 0); box with face x = 4 spanning y in
    // [3, 6]: the sphere (r = 1) meets face x = 4 at x = 3, where y = 3 lies on the face's
    // span, so the first contact is the face at x = 3 (parameter 3/10).
    let world = ObstacleWorld::from_boxes(&[bx([4.0, 3.0, -5.0, 8.0, 9.0, 5.0])]).unwrap();
    let samples = [p(0.0, 0.0, 0.0), p(10.0, 10.0, 0.0)];
    let c = world.certify(&samples, 1.0).unwrap();
    let Certificate::Collision { parameter, .. } = c else {
        panic!("expected a collision, got {c:?}");
    };
    assert_relative_eq!(parameter, 0.3, epsilon = 1e-6);
}

#[test]
fn known_gap_is_certified_with_the_analytic_clearance() {
    // Face y = 1 of the box, segment along y = 0: a 1 m gap, radius 0.5.
    let world = ObstacleWorld::from_boxes(&[bx([4.0, 1.0, -1.0, 6.0, 3.0, 1.0])]).unwrap();
    let samples: Vec<_> = (0..=10).map(|i| p(f64::from(i), 0.0, 0.0)).collect();
    let c = world.certify(&samples, 0.5).unwrap();
    assert_eq!(
        c,
        Certificate::Clear {
            min_clearance_m: 1.0,
            at_index: 4,
            parameter: 0.0,
            point: p(4.0, 0.0, 0.0),
            nearest_obstacle: Some(0),
        }
    );
    assert!(c.is_clear());
    assert_relative_eq!(c.min_clearance_m().unwrap(), 1.0);
}

#[test]
fn clearance_between_samples_is_the_exact_minimum() {
    // Samples 2 m from a vertical edge at (0, 0), the segment between them passes it at
    // 0.8/√2 ≈ 0.566 m, at the midpoint.
    let world = ObstacleWorld::from_boxes(&[bx([-1.0, -1.0, -5.0, 0.0, 0.0, 5.0])]).unwrap();
    let samples = [p(-1.0, 1.8, 0.0), p(1.8, -1.0, 0.0), p(6.0, -1.0, 0.0)];
    let c = world.certify(&samples, 0.5).unwrap();
    let Certificate::Clear {
        min_clearance_m,
        at_index,
        parameter,
        point,
        nearest_obstacle,
    } = c
    else {
        panic!("expected clear, got {c:?}");
    };
    assert_relative_eq!(min_clearance_m, 0.8 / 2f64.sqrt(), epsilon = 1e-12);
    assert_eq!((at_index, nearest_obstacle), (0, Some(0)));
    assert_relative_eq!(parameter, 0.5, epsilon = 1e-12);
    assert_relative_eq!(point, p(0.4, 0.4, 0.0), epsilon = 1e-12);
    // The samples themselves are much farther.
    for s in &samples {
        assert!(world.distance_to_nearest(s).unwrap().0 > 1.0);
    }
}

#[test]
fn graze_between_clear_samples_is_caught() {
    // A tall box with a vertical edge at (0, 0); the segment from (−2, 1.3) to (1.3, −2)
    // passes 0.7/√2 ≈ 0.495 m from the edge, while both endpoints are ≥ 2 m away.
    let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, -5.0, 1.0, 1.0, 5.0])]).unwrap();
    let samples = [p(-2.0, 1.3, 0.0), p(1.3, -2.0, 0.0)];
    for s in &samples {
        assert!(world.distance_to_nearest(s).unwrap().0 > 2.0);
    }
    let c = world.certify(&samples, 0.5).unwrap();
    let Certificate::Collision {
        parameter, point, ..
    } = c
    else {
        panic!("the graze between samples was missed: {c:?}");
    };
    // Entry where (2 − 3.3t)² + (3.3t − 1.3)² = 0.25: 3.3t = 1.6, centre at (−0.4, −0.3).
    assert_relative_eq!(parameter, 1.6 / 3.3, epsilon = 1e-6);
    assert_relative_eq!(point, p(-0.4, -0.3, 0.0), epsilon = 1e-6);
    // A slightly thinner sphere fits.
    assert!(world.certify(&samples, 0.49).unwrap().is_clear());
}

#[test]
fn touching_counts_as_collision() {
    // The sphere's surface exactly reaches the face y = 1 for x in [4, 6].
    let world = ObstacleWorld::from_boxes(&[bx([4.0, 1.0, -1.0, 6.0, 3.0, 1.0])]).unwrap();
    let samples = [p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0)];
    let c = world.certify(&samples, 1.0).unwrap();
    let Certificate::Collision { parameter, .. } = c else {
        panic!("a touching sphere was certified: {c:?}");
    };
    // First touch at x = 4 (within √(2·tolerance) ≈ 4.5e-5 m of it).
    assert_relative_eq!(parameter, 0.4, epsilon = 1e-5);
    // Within the tolerance also collides; just outside it is clear.
    assert!(!world.certify(&samples, 1.0 - 1e-10).unwrap().is_clear());
    assert!(world.certify(&samples, 1.0 - 1e-6).unwrap().is_clear());
}

#[test]
fn the_first_collision_along_the_polyline_is_reported() {
    // Box 0 lies farther along the path than box 1.
    let world = ObstacleWorld::from_boxes(&[
        bx([8.0, -1.0, -1.0, 9.0, 1.0, 1.0]),
        bx([3.0, -1.0, -1.0, 4.0, 1.0, 1.0]),
    ])
    .unwrap();
    let c = world
        .certify(&[p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0)], 0.0)
        .unwrap();
    let Certificate::Collision {
        obstacle,
        parameter,
        ..
    } = c
    else {
        panic!("expected a collision, got {c:?}");
    };
    assert_eq!(obstacle, 1);
    assert_relative_eq!(parameter, 0.3, epsilon = 1e-6);
}

#[test]
fn a_start_inside_an_obstacle_collides_at_parameter_zero() {
    let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 2.0, 2.0, 2.0])]).unwrap();
    let c = world
        .certify(&[p(1.0, 1.0, 1.0), p(10.0, 1.0, 1.0)], 0.2)
        .unwrap();
    assert_eq!(
        c,
        Certificate::Collision {
            segment_index: 0,
            parameter: 0.0,
            point: p(1.0, 1.0, 1.0),
            obstacle: 0,
        }
    );
    assert_eq!(c.min_clearance_m(), None);
}

#[test]
fn a_single_sample_is_a_point_check() {
    let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 2.0, 2.0, 2.0])]).unwrap();
    let clear = world.certify(&[p(5.0, 1.0, 1.0)], 1.0).unwrap();
    assert_eq!(
        clear,
        Certificate::Clear {
            min_clearance_m: 3.0,
            at_index: 0,
            parameter: 0.0,
            point: p(5.0, 1.0, 1.0),
            nearest_obstacle: Some(0),
        }
    );
    let hit = world.certify(&[p(5.0, 1.0, 1.0)], 3.0).unwrap();
    assert!(matches!(
        hit,
        Certificate::Collision {
            segment_index: 0,
            obstacle: 0,
            ..
        }
    ));
}

#[test]
fn repeated_samples_are_handled() {
    let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 2.0, 2.0, 2.0])]).unwrap();
    let far = p(5.0, 1.0, 1.0);
    let c = world.certify(&[far, far, far], 1.0).unwrap();
    assert_relative_eq!(c.min_clearance_m().unwrap(), 3.0);
    let near = p(2.5, 1.0, 1.0);
    let c = world.certify(&[far, near, near], 1.0).unwrap();
    assert!(matches!(
        c,
        Certificate::Collision {
            segment_index: 0,
            ..
        }
    ));
}

#[test]
fn an_empty_world_certifies_everything() {
    let world = ObstacleWorld::from_boxes(&[]).unwrap();
    assert!(world.is_empty());
    assert_eq!(world.len(), 0);
    let c = world
        .certify(&[p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0)], 0.5)
        .unwrap();
    assert_eq!(
        c,
        Certificate::Clear {
            min_clearance_m: f64::INFINITY,
            at_index: 0,
            parameter: 0.0,
            point: p(0.0, 0.0, 0.0),
            nearest_obstacle: None,
        }
    );
    assert_eq!(world.distance_to_nearest(&p(0.0, 0.0, 0.0)), None);
}

#[test]
fn distance_to_nearest_matches_brute_force() {
    let boxes = [
        bx([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]),
        bx([5.0, 0.0, 0.0, 6.0, 1.0, 1.0]),
        bx([0.0, 5.0, 0.0, 1.0, 6.0, 1.0]),
    ];
    let world = ObstacleWorld::from_boxes(&boxes).unwrap();
    let (d, i) = world.distance_to_nearest(&p(4.0, 0.5, 0.5)).unwrap();
    assert_relative_eq!(d, 1.0);
    assert_eq!(i, 1);
    let (d, i) = world.distance_to_nearest(&p(0.5, 0.5, 0.5)).unwrap();
    assert_relative_eq!(d, 0.0);
    assert_eq!(i, 0);
    let (d, i) = world.distance_to_nearest(&p(2.0, 8.0, 3.0)).unwrap();
    assert_relative_eq!(d, 3.0);
    assert_eq!(i, 2);
    assert_eq!(world.distance_to_nearest(&p(f64::NAN, 0.0, 0.0)), None);
}

#[test]
fn from_scene_keeps_the_obstacle_order() {
    let scene = paper_scene(5, 7).unwrap();
    let world = ObstacleWorld::from_scene(&scene).unwrap();
    assert_eq!(world.boxes(), scene.obstacles());
}

#[test]
fn flat_boxes_are_obstacles() {
    // A wall of zero thickness at x = 5.
    let world = ObstacleWorld::from_boxes(&[bx([5.0, -2.0, -2.0, 5.0, 2.0, 2.0])]).unwrap();
    let c = world
        .certify(&[p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0)], 0.0)
        .unwrap();
    let Certificate::Collision { parameter, .. } = c else {
        panic!("the wall was crossed: {c:?}");
    };
    assert_relative_eq!(parameter, 0.5, epsilon = 1e-6);
}

#[test]
fn building_like_grid_merges_into_few_boxes() {
    let scene = paper_scene(10, 3).unwrap();
    let grid = scene.voxelize(1.0).unwrap();
    let world = ObstacleWorld::from_grid(&grid).unwrap();
    let cells = grid.occupied_count();
    assert!(cells > 3000, "{cells} occupied cells");
    assert!(
        world.len() * 50 < cells,
        "{} boxes for {cells} cells",
        world.len()
    );
    assert_cover_exactly(&grid, &world);
}

fn assert_cover_exactly(grid: &VoxelGrid, world: &ObstacleWorld) {
    let [nx, ny, nz] = grid.dims();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let cell = GridIndex::new(i, j, k);
                let c = grid.cell_center(cell).unwrap();
                let inside = world.boxes().iter().filter(|b| b.contains(&c)).count();
                let expected = usize::from(grid.is_occupied(cell));
                assert_eq!(inside, expected, "cell {cell}");
            }
        }
    }
}

// --- Bad inputs ---

#[test]
fn no_samples_is_an_error() {
    let world = ObstacleWorld::from_boxes(&[]).unwrap();
    assert!(matches!(world.certify(&[], 0.5), Err(GridError::NoSamples)));
}

#[test]
fn negative_radius_is_an_error() {
    let world = ObstacleWorld::from_boxes(&[]).unwrap();
    let e = world.certify(&[p(0.0, 0.0, 0.0)], -0.1).unwrap_err();
    assert!(
        matches!(e, GridError::InvalidSweepRadius { value } if value.to_bits() == (-0.1_f64).to_bits())
    );
}

#[test]
fn nan_radius_is_an_error() {
    let world = ObstacleWorld::from_boxes(&[]).unwrap();
    let e = world.certify(&[p(0.0, 0.0, 0.0)], f64::NAN).unwrap_err();
    assert!(matches!(e, GridError::InvalidSweepRadius { value } if value.is_nan()));
}

#[test]
fn coordinates_and_radii_past_the_limit_are_errors_not_panics() {
    // `certify(points, 1e300)` would panic inside parry's GJK (from about 1e155 m the squared
    // distances overflow), and so would boxes that large.
    let world = ObstacleWorld::from_boxes(&[bx([3.0, 3.0, 0.0, 5.0, 5.0, 3.0])]).unwrap();
    let line = [p(-2.0, -2.0, -2.0), p(-2.0, -2.0, 0.0)];
    for radius in [1e300, 1e155, MAX_COORDINATE_M * 1.5] {
        let e = world.certify(&line, radius).unwrap_err();
        assert!(
            matches!(&e, GridError::CoordinateOutOfRange { what, value, .. } if what == "sweep radius" && value.to_bits() == radius.to_bits()),
            "{e}"
        );
    }
    // At the limit the sphere swallows the box: a collision, no panic.
    assert!(!world.certify(&line, MAX_COORDINATE_M).unwrap().is_clear());
    let far = [p(0.0, 0.0, 0.0), p(2e12, 0.0, 0.0)];
    let e = world.certify(&far, 0.5).unwrap_err();
    assert!(matches!(&e, GridError::CoordinateOutOfRange { what, .. } if what == "sample 1"));
    for c in [1e300, 1e155, 2e12] {
        let e = ObstacleWorld::from_boxes(&[bx([-c, -1.0, -1.0, 1.0, 1.0, 1.0])]).unwrap_err();
        assert!(matches!(&e, GridError::CoordinateOutOfRange { what, .. } if what == "obstacle 0"));
    }
    let mut grid = VoxelGrid::new([1, 1, 1], 1e300, Point3::origin()).unwrap();
    grid.set(crate::GridIndex::new(0, 0, 0), true).unwrap();
    let e = ObstacleWorld::from_grid(&grid).unwrap_err();
    assert!(matches!(e, GridError::CoordinateOutOfRange { .. }));
}

#[test]
fn infinite_radius_is_an_error() {
    let world = ObstacleWorld::from_boxes(&[]).unwrap();
    let e = world
        .certify(&[p(0.0, 0.0, 0.0)], f64::INFINITY)
        .unwrap_err();
    assert!(matches!(e, GridError::InvalidSweepRadius { .. }));
}

#[test]
fn non_finite_sample_is_an_error_naming_it() {
    let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])]).unwrap();
    let samples = [
        p(5.0, 0.0, 0.0),
        p(6.0, 0.0, 0.0),
        p(7.0, f64::INFINITY, 0.0),
    ];
    let e = world.certify(&samples, 0.5).unwrap_err();
    assert!(matches!(e, GridError::NonFiniteSample { index: 2, .. }));
    assert!(e.to_string().contains("sample 2"), "{e}");
}

#[test]
fn inverted_box_is_an_error_naming_it() {
    let good = bx([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    let inverted = Aabb {
        min: p(2.0, 0.0, 0.0),
        max: p(1.0, 1.0, 1.0),
    };
    let e = ObstacleWorld::from_boxes(&[good, inverted]).unwrap_err();
    assert!(matches!(&e, GridError::InvalidBox { what, .. } if what == "obstacle 1"));
}

#[test]
fn non_finite_box_is_an_error() {
    let nan = Aabb {
        min: p(f64::NAN, 0.0, 0.0),
        max: p(1.0, 1.0, 1.0),
    };
    let e = ObstacleWorld::from_boxes(&[nan]).unwrap_err();
    assert!(matches!(&e, GridError::InvalidBox { what, .. } if what == "obstacle 0"));
}

// --- Properties ---

fn arb_box() -> impl Strategy<Value = Aabb> {
    (
        prop::array::uniform3(0.0..10.0_f64),
        prop::array::uniform3(0.0..4.0_f64),
    )
        .prop_map(|(lo, ext)| Aabb {
            min: Point3::from(lo),
            max: Point3::new(lo[0] + ext[0], lo[1] + ext[1], lo[2] + ext[2]),
        })
}

fn arb_point() -> impl Strategy<Value = Point3<f64>> {
    prop::array::uniform3(-2.0..14.0_f64).prop_map(Point3::from)
}

fn arb_grid() -> impl Strategy<Value = VoxelGrid> {
    (1_u32..7, 1_u32..7, 1_u32..7, 0.1..2.0_f64).prop_flat_map(|(nx, ny, nz, res)| {
        let n = (nx * ny * nz) as usize;
        prop::collection::vec(prop::bool::weighted(0.6), n).prop_map(move |occ| {
            VoxelGrid::from_occupancy([nx, ny, nz], res, p(-1.5, 2.0, 0.25), &occ).unwrap()
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn certificates_agree_with_dense_brute_force(
        boxes in prop::collection::vec(arb_box(), 0..6),
        samples in prop::collection::vec(arb_point(), 1..6),
        radius in 0.0..1.5_f64,
    ) {
        let world = ObstacleWorld::from_boxes(&boxes).unwrap();
        let certificate = world.certify(&samples, radius).unwrap();
        let dense = densify(&samples, 400);
        match certificate {
            Certificate::Clear { min_clearance_m, at_index, parameter, point, nearest_obstacle } => {
                let mut dense_min = f64::INFINITY;
                for (s, t, q) in &dense {
                    let d = brute_distance(&boxes, q);
                    prop_assert!(d >= radius, "segment {s} t {t}: {d} < {radius}");
                    dense_min = dense_min.min(d);
                }
                let sample_min = samples
                    .iter()
                    .map(|q| brute_distance(&boxes, q))
                    .fold(f64::INFINITY, f64::min);
                // The true minimum along the polyline, by an independent search.
                let oracle = if samples.len() == 1 {
                    sample_min
                } else {
                    samples
                        .windows(2)
                        .flat_map(|w| boxes.iter().map(|b| golden_segment_distance(b, &w[0], &w[1])))
                        .fold(f64::INFINITY, f64::min)
                };
                prop_assert!(
                    (min_clearance_m.is_infinite() && oracle.is_infinite()) || (min_clearance_m - oracle).abs() <= 1e-9,
                    "{min_clearance_m} vs oracle {oracle}"
                );
                prop_assert!(min_clearance_m <= sample_min + 1e-12);
                prop_assert!(min_clearance_m <= dense_min + 1e-12);
                if boxes.is_empty() {
                    prop_assert!(nearest_obstacle.is_none());
                } else {
                    // The location is on the polyline, at that distance from its box.
                    prop_assert!((0.0..=1.0).contains(&parameter));
                    let a = samples[at_index];
                    let b = samples[(at_index + 1).min(samples.len() - 1)];
                    prop_assert!((point - (a + (b - a) * parameter)).norm() <= 1e-9);
                    let d = boxes[nearest_obstacle.unwrap()].distance_to(&point);
                    prop_assert!((d - min_clearance_m).abs() <= 1e-12, "{d} vs {min_clearance_m}");
                }
            }
            Certificate::Collision { segment_index, parameter, point, obstacle } => {
                prop_assert!((0.0..=1.0).contains(&parameter));
                // The contact is real...
                let d = boxes[obstacle].distance_to(&point);
                prop_assert!(d <= radius + 1e-6, "reported contact at distance {d}");
                // ...and nothing before it is closer than the radius.
                for (s, t, q) in &dense {
                    if *s < segment_index || (*s == segment_index && *t < parameter - 1e-6) {
                        let d = brute_distance(&boxes, q);
                        prop_assert!(d >= radius - 1e-6, "earlier point at {d} (segment {s} t {t})");
                    }
                }
            }
        }
        // Completeness against the dense brute force.
        if dense.iter().any(|(_, _, q)| brute_distance(&boxes, q) < radius - 1e-6) {
            prop_assert!(!certificate.is_clear());
        }
    }

    #[test]
    fn the_sweep_alone_touches_exactly_when_the_certificate_collides_at_its_first_contact(
        boxes in prop::collection::vec(arb_box(), 0..6),
        samples in prop::collection::vec(arb_point(), 1..6),
        radius in 0.0..1.5_f64,
        grown in 0.0..0.2_f64,
    ) {
        let world = ObstacleWorld::from_boxes(&boxes).unwrap();
        let touches = world.sweep_touches(&samples, radius).unwrap();
        let certificate = world.certify(&samples, radius).unwrap();
        // Touching is a collision, at this radius and at any larger one.
        if touches {
            prop_assert!(!certificate.is_clear());
            prop_assert!(!world.certify(&samples, radius + grown).unwrap().is_clear());
        }
        // A clear certificate had no contact; a collision the sweep misses is one only the
        // distance check found, within rounding of the touching distance.
        match certificate {
            Certificate::Clear { .. } => prop_assert!(!touches),
            Certificate::Collision { point, .. } if !touches => {
                let d = brute_distance(&boxes, &point);
                prop_assert!((d - radius).abs() <= 1e-6, "{d} vs {radius}");
            }
            Certificate::Collision { .. } => {}
        }
    }

    #[test]
    fn segment_box_distance_matches_golden_section_and_dense_sampling(
        b in arb_box(),
        a in arb_point(),
        e in arb_point(),
    ) {
        let (d2, t) = segment_box_distance_sq(&a.into(), &(e - a).into(), &b.min.into(), &b.max.into());
        let oracle = golden_segment_distance(&b, &a, &e);
        prop_assert!((d2.sqrt() - oracle).abs() <= 1e-9, "closed form {} vs golden {oracle}", d2.sqrt());
        prop_assert!((0.0..=1.0).contains(&t));
        prop_assert!((b.distance_to(&(a + (e - a) * t)) - d2.sqrt()).abs() <= 1e-12);
        // No point of 2000 along the segment is closer.
        for q in 0..=2000 {
            let x = a + (e - a) * (f64::from(q) / 2000.0);
            prop_assert!(b.distance_to(&x) >= d2.sqrt() - 1e-12);
        }
    }

    #[test]
    fn parry_shape_cast_agrees_with_the_closed_form(
        b in arb_box(),
        a in arb_point(),
        e in arb_point(),
        radius in 0.01..1.5_f64,
    ) {
        // Cross-check of the two narrow phases on single segments.
        let reach = radius + TOUCH_TOLERANCE_M;
        let exact = first_contact(&a.into(), &(e - a).into(), &b.min.into(), &b.max.into(), reach * reach);
        let world = ObstacleWorld::from_boxes(&[b]).unwrap();
        let cast = cast_shapes(
            &Pose::from_translation(to_parry(&a)),
            to_parry(&e) - to_parry(&a),
            &Ball::new(radius),
            &Pose::from_translation(world.centres[0]),
            Vector::ZERO,
            &world.cuboids[0],
            ShapeCastOptions::with_max_time_of_impact(1.0),
        )
        .unwrap()
        .map(|h| h.time_of_impact);
        if let (Some(x), Some(c)) = (exact, cast) {
            prop_assert!((x - c).abs() < 1e-6, "closed form {x}, parry {c}");
        }
    }

    #[test]
    fn merged_boxes_cover_exactly_the_occupied_cells(grid in arb_grid()) {
        let world = ObstacleWorld::from_grid(&grid).unwrap();
        prop_assert!(world.len() <= grid.occupied_count());
        assert_cover_exactly(&grid, &world);
        // Disjoint, so the volumes add up to the occupied volume.
        let volume: f64 = world.boxes().iter().map(|b| b.extent().product()).sum();
        let cell = grid.resolution_m().powi(3);
        prop_assert!((volume - cell * grid.occupied_count() as f64).abs() <= 1e-9 * (1.0 + volume));
    }
}

/// The least squared distance from the polyline through `samples` to `boxes` by a scan of every
/// segment against every box, with the first segment and parameter that attain it.
fn exhaustive_least_sq(boxes: &[Aabb], samples: &[Point3<f64>]) -> (f64, usize, f64) {
    let mut least = (f64::INFINITY, 0, 0.0);
    for (segment, w) in samples.windows(2).enumerate() {
        let delta = [w[1].x - w[0].x, w[1].y - w[0].y, w[1].z - w[0].z];
        for b in boxes {
            let (d2, t) = segment_box_distance_sq(
                &[w[0].x, w[0].y, w[0].z],
                &delta,
                &b.min.into(),
                &b.max.into(),
            );
            if d2 < least.0 {
                least = (d2, segment, t);
            }
        }
    }
    least
}

/// Asserts that a clear certificate reports the exhaustive scan's least distance, at its
/// segment and parameter (a minimum at a sample belonging to the segment that leaves it), and a
/// box that attains it there.
fn assert_matches_exhaustive(boxes: &[Aabb], samples: &[Point3<f64>], certificate: &Certificate) {
    let Certificate::Clear {
        min_clearance_m,
        at_index,
        parameter,
        nearest_obstacle,
        ..
    } = *certificate
    else {
        panic!("expected a clear certificate, got {certificate:?}");
    };
    let (d2, segment, t) = exhaustive_least_sq(boxes, samples);
    // The reported box attains the least distance on the scan's segment (another may tie).
    let (a, b) = (samples[segment], samples[segment + 1]);
    let delta = [b.x - a.x, b.y - a.y, b.z - a.z];
    let nearest = &boxes[nearest_obstacle.expect("a world with boxes")];
    let (box_d2, _) = segment_box_distance_sq(
        &[a.x, a.y, a.z],
        &delta,
        &nearest.min.into(),
        &nearest.max.into(),
    );
    assert_eq!(box_d2.to_bits(), d2.to_bits());
    let (segment, t) = if t >= 1.0 && segment + 2 < samples.len() {
        (segment + 1, 0.0)
    } else {
        (segment, t)
    };
    assert_eq!(min_clearance_m.to_bits(), d2.sqrt().to_bits());
    assert_eq!((at_index, parameter.to_bits()), (segment, t.to_bits()));
}

#[test]
fn a_segment_whose_computed_end_is_nearer_than_its_sample_keeps_the_nearer_distance() {
    // `a + (b − a)` of the middle segment ends one ulp below the last sample, so that segment's
    // exact distance is one ulp under the first's: the search's pruning must not hide it.
    let boxes = [bx([-1.0, -1.0, -1.0, 6.0, 1.0, 0.0])];
    let samples = [p(0.0, 0.0, 7.874), p(5.0, 0.0, 22.52), p(0.0, 0.0, 7.874)];
    let world = ObstacleWorld::from_boxes(&boxes).unwrap();
    let certificate = world.certify(&samples, 0.0).unwrap();
    assert_matches_exhaustive(&boxes, &samples, &certificate);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// With enough boxes for a deep hierarchy, the pruned search of a clear certificate finds
    /// the same least distance, to the bit, at the same place, as a scan of every segment
    /// against every box.
    #[test]
    fn a_clear_certificate_has_the_least_distance_of_an_exhaustive_scan(
        boxes in prop::collection::vec(
            (prop::array::uniform3(0.0..40.0_f64), prop::array::uniform3(0.01..2.0_f64)),
            40..160,
        ),
        samples in prop::collection::vec(prop::array::uniform3(-2.0..42.0_f64), 2..12),
    ) {
        let boxes: Vec<Aabb> = boxes
            .iter()
            .map(|(lo, ext)| bx([lo[0], lo[1], lo[2], lo[0] + ext[0], lo[1] + ext[1], lo[2] + ext[2]]))
            .collect();
        let samples: Vec<Point3<f64>> = samples.into_iter().map(Point3::from).collect();
        let world = ObstacleWorld::from_boxes(&boxes).unwrap();
        let certificate = world.certify(&samples, 0.0).unwrap();
        if !certificate.is_clear() {
            return Ok(());
        }
        assert_matches_exhaustive(&boxes, &samples, &certificate);
    }
}
