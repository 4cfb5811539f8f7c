use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};

use super::profile::profile;
use super::*;
use crate::grid::{Aabb, Scene};

fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
    Aabb::new(Point3::from(min), Point3::from(max)).expect("valid box")
}

/// A 40 × 20 × 6 m street with a full-height wall across most of it.
fn street() -> TrueWorld {
    let bounds = aabb([0.0; 3], [40.0, 20.0, 6.0]);
    let wall = aabb([20.0, 0.0, 0.0], [21.0, 12.0, 6.0]);
    TrueWorld::from_scene(&Scene::new(bounds, vec![wall]).expect("scene"), 1.0).expect("world")
}

fn small_config() -> ExploreConfig {
    ExploreConfig {
        horizon_m: 12.0,
        max_time_s: 60.0,
        ..ExploreConfig::default()
    }
}

fn lidar() -> ExploreSensor {
    ExploreSensor::default_lidar().expect("default lidar")
}

#[test]
fn a_profile_starts_at_the_given_speed_and_ends_at_rest_within_the_limits() {
    let points: Vec<Point3<f64>> = (0..=100)
        .map(|i| Point3::new(0.2 * f64::from(i), 0.0, 1.0))
        .collect();
    let limits = SpeedLimits::default();
    let r = profile(&points, 3.0, 7.0, &limits).expect("20 m suffice to stop from 3 m/s");
    assert_relative_eq!(r.t_s[0], 7.0);
    assert_relative_eq!(r.velocity[0], Vector3::new(3.0, 0.0, 0.0), epsilon = 1e-12);
    assert_eq!(r.velocity[r.velocity.len() - 1], Vector3::zeros());
    assert!(
        r.velocity
            .iter()
            .all(|v| v.norm() <= limits.v_max_mps + 1e-12)
    );
    // Bang-coast-bang along a line at a_max/√2: the samples' speeds obey v² ≤ v0² + 2as.
    let a = std::f64::consts::FRAC_1_SQRT_2 * limits.a_max_mps2;
    for (k, v) in r.velocity.iter().enumerate() {
        let s = 0.2 * k as f64;
        assert!(v.norm_squared() <= 9.0 + 2.0 * a * s + 1e-9);
        assert!(v.norm_squared() <= 2.0 * a * (20.0 - s) + 1e-9);
    }
    // 2 m are too short to stop from 3 m/s at 1.41 m/s².
    assert!(profile(&points[..11], 3.0, 0.0, &limits).is_none());
}

#[test]
fn a_bad_setting_is_refused_with_its_name() {
    let world = street();
    let (start, goal) = (Point3::new(5.5, 5.5, 3.5), Point3::new(35.5, 5.5, 3.5));
    let bad = ExploreConfig {
        replan_rate_hz: 0.0,
        ..small_config()
    };
    let err = explore(&world, start, goal, &lidar(), &SpeedLimits::default(), &bad)
        .expect_err("a zero replan rate");
    assert!(
        matches!(
            err,
            Error::InvalidConfig {
                field: "replan_rate_hz",
                ..
            }
        ),
        "{err}"
    );
    let outside = Point3::new(50.0, 5.5, 3.5);
    let err = explore(
        &world,
        outside,
        goal,
        &lidar(),
        &SpeedLimits::default(),
        &small_config(),
    )
    .expect_err("a start outside the world");
    assert!(
        matches!(err, Error::InvalidConfig { field: "start", .. }),
        "{err}"
    );
}

#[test]
fn the_first_replan_on_an_empty_map_and_the_last_at_the_goal() {
    let world = street();
    let (start, goal) = (Point3::new(5.5, 5.5, 3.5), Point3::new(35.5, 5.5, 3.5));
    let mut first_observed = None;
    let result = explore_observed(
        &world,
        start,
        goal,
        &lidar(),
        &SpeedLimits::default(),
        &small_config(),
        |record, belief| {
            if first_observed.is_none() {
                first_observed = Some((record.t_s, belief.map.observed_cells()));
            }
        },
    )
    .expect("explores");
    assert_eq!(result.outcome, ExploreOutcome::Reached);
    // The first replan plans on the map of one scan, from rest at the start.
    let first = &result.replans[0];
    assert!(first.t_s.abs() < 1e-12);
    assert_eq!(first.commit, Commit::Extended);
    assert_eq!(first.committed.position[0], start);
    assert_eq!(first.committed.velocity[0], Vector3::zeros());
    let (t, observed) = first_observed.expect("observed");
    assert!(t.abs() < 1e-12);
    assert!(observed > 0 && observed < result.belief.observed_cells());
    // The last extension ends at rest exactly at the goal, and the drone got there.
    let last = result
        .replans
        .iter()
        .rev()
        .find(|r| r.commit == Commit::Extended)
        .expect("an extension");
    assert_eq!(*last.committed.position.last().expect("samples"), goal);
    assert_eq!(
        *last.committed.velocity.last().expect("samples"),
        Vector3::zeros()
    );
    let end = result.flight.position(result.flight.len() - 1);
    assert!((end - goal).norm() <= small_config().goal_tolerance_m);
    assert!(result.metrics.min_clearance_m > 0.5);
    // Round the wall: longer than the straight line, not far from the known-map optimum.
    let ratio = result.metrics.distance_ratio().expect("optimum computed");
    assert!(
        result.metrics.distance_m > 30.0 && ratio < 1.3,
        "ratio {ratio}"
    );
}

#[test]
fn a_goal_in_a_closed_courtyard_is_held_as_enclosed() {
    // Four full-height walls around [24, 34] × [4, 14] in a 40 × 20 × 6 m map.
    let bounds = aabb([0.0; 3], [40.0, 20.0, 6.0]);
    let walls = vec![
        aabb([24.0, 4.0, 0.0], [34.0, 5.0, 6.0]),
        aabb([24.0, 13.0, 0.0], [34.0, 14.0, 6.0]),
        aabb([24.0, 4.0, 0.0], [25.0, 14.0, 6.0]),
        aabb([33.0, 4.0, 0.0], [34.0, 14.0, 6.0]),
    ];
    let world =
        TrueWorld::from_scene(&Scene::new(bounds, walls).expect("scene"), 1.0).expect("world");
    let config = ExploreConfig {
        max_time_s: 120.0,
        ..small_config()
    };
    let result = explore(
        &world,
        Point3::new(5.5, 9.5, 3.5),
        Point3::new(29.5, 9.5, 3.5),
        &lidar(),
        &SpeedLimits::default(),
        &config,
    )
    .expect("explores");
    assert_eq!(
        result.outcome,
        ExploreOutcome::Held(HoldReason::GoalEnclosed)
    );
    // Unknown space was free at first: it flew toward the goal until it had seen every wall.
    assert_eq!(result.replans[0].hold, None);
    assert!(result.metrics.distance_m > 5.0);
    assert!(result.metrics.flight_time_s < config.max_time_s);
    assert!(result.metrics.min_clearance_m > 0.5);
    let last = result.replans.last().expect("replans");
    assert_eq!(last.hold, Some(HoldReason::GoalEnclosed));
    // It holds at rest at its committed stop.
    let n = result.flight.len();
    assert!(result.flight.velocity(n - 1).norm() < 0.5);
    let stop = *last.committed.position.last().expect("samples");
    assert!((result.flight.position(n - 1) - stop).norm() < 0.5);
}

#[test]
fn a_depth_camera_finds_its_way_round_the_wall_and_clears_no_further_than_it_sees() {
    use crate::quadsim::{DepthCamera, DepthCameraConfig};
    let world = street();
    // A quarter of the default pixels: what the camera sees and where it flies do not depend on
    // how finely the cone is sampled, and the flight costs a quarter of the rays.
    let camera = ExploreSensor::Depth(
        DepthCamera::new(DepthCameraConfig {
            width_px: 160,
            height_px: 120,
            ..DepthCameraConfig::default()
        })
        .expect("camera"),
    );
    let start = Point3::new(5.5, 5.5, 3.5);
    let mut first_free = None;
    let result = explore_observed(
        &world,
        start,
        Point3::new(35.5, 5.5, 3.5),
        &camera,
        &SpeedLimits::default(),
        &small_config(),
        |_, belief| {
            if first_free.is_none() {
                // The camera sees 10 m: nothing farther is known after the first scan.
                let mut farthest: f64 = 0.0;
                belief.map.for_each_observed(|cell, _| {
                    farthest = farthest.max((belief.map.cell_center(cell) - start).norm());
                });
                first_free = Some(farthest);
            }
        },
    )
    .expect("explores");
    assert_eq!(result.outcome, ExploreOutcome::Reached);
    assert!(result.metrics.min_clearance_m > 0.5);
    let farthest = first_free.expect("a first replan");
    assert!(
        farthest > 8.0 && farthest < 10.0 + 0.87,
        "farthest observed cell {farthest} m"
    );
}

#[test]
fn a_return_on_a_face_belongs_to_the_cell_across_it_and_one_on_an_edge_to_none() {
    let map = OccupancyMap::new(
        Point3::origin(),
        Point3::new(4.0, 4.0, 4.0),
        1.0,
        SensorModel::default(),
    )
    .expect("map");
    let east = Vector3::new(1.0, 0.2, 0.1).normalize();
    let west = -east;
    let at = |x, y, z| Point3::new(x, y, z);
    let cell = |i, j, k| ReturnCell::Inside(GridIndex::new(i, j, k));
    assert_eq!(return_cell(&map, &at(1.5, 1.5, 1.5), &east), cell(1, 1, 1));
    // On the face x = 2, from either side: the cell the ray enters.
    assert_eq!(return_cell(&map, &at(2.0, 1.5, 1.5), &east), cell(2, 1, 1));
    assert_eq!(
        return_cell(&map, &at(2.0 - 1e-9, 1.5, 1.5), &west),
        cell(1, 1, 1)
    );
    // On the edge x = 2, y = 2 the ray may have met any of four cells.
    assert_eq!(
        return_cell(&map, &at(2.0, 2.0, 1.5), &east),
        ReturnCell::OnEdge
    );
    // Along the face it lies on.
    let along = Vector3::new(0.0, 1.0, 0.0);
    assert_eq!(
        return_cell(&map, &at(2.0, 1.5, 1.5), &along),
        ReturnCell::OnEdge
    );
    // On the map's far face, met from inside, and past it.
    assert_eq!(
        return_cell(&map, &at(4.0, 1.5, 1.5), &east),
        ReturnCell::Outside
    );
    assert_eq!(return_cell(&map, &at(4.0, 1.5, 1.5), &west), cell(3, 1, 1));
    let inside = into_cell(&map, GridIndex::new(1, 1, 1), at(2.0, 1.5, 1.5));
    assert_eq!(map.cell_of(inside), Some(GridIndex::new(1, 1, 1)));
    assert!((inside - at(2.0, 1.5, 1.5)).norm() < 2.0 * FACE_TOLERANCE_M);
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "the replacements must give the standard library's values exactly"
)]
fn the_return_cells_floor_and_round_are_the_standard_librarys() {
    let mut values = vec![
        0.0,
        -0.0,
        0.5,
        -0.5,
        1.5,
        -1.5,
        2.5,
        -2.5,
        0.499_999_999_999_999_94,
        -0.499_999_999_999_999_94,
        1e-300,
        -1e-300,
        4_503_599_627_370_495.5,
        -4_503_599_627_370_495.5,
        9.1e15,
        -9.1e15,
        1e19,
        -1e19,
        1e300,
        -1e300,
    ];
    values.extend((-400..400).map(|i| f64::from(i) * 0.125 + 1e-9 * f64::from(i % 3)));
    for v in values {
        assert_eq!(floor(v), v.floor(), "floor({v})");
        assert_eq!(round_half_away(v), v.round(), "round({v})");
    }
}
