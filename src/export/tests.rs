use dastar_grid::geo::GeoFrame;

use super::*;
use crate::prelude::*;

fn run() -> (Pipeline, PipelineResult) {
    let scene = Scene::random_urban(&UrbanSceneConfig::default(), 11).unwrap();
    let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default()).unwrap();
    let cfg = UrbanSceneConfig::default();
    let result = pipeline.run(cfg.start, cfg.goal).unwrap();
    (pipeline, result)
}

fn frame() -> GeoFrame {
    GeoFrame::new(8.54, 47.37, 410.0).unwrap()
}

/// The distance from `p` to the polyline through `vertices`.
fn to_polyline(p: Point3<f64>, vertices: &[Point3<f64>]) -> f64 {
    vertices
        .windows(2)
        .map(|w| {
            let ab = w[1] - w[0];
            let t = ((p - w[0]).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (p - (w[0] + ab * t)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn legs_keep_the_tolerance_and_are_certified() {
    let (pipeline, result) = run();
    for tolerance in [0.05, 0.3, 1.0] {
        let config = MissionConfig {
            tolerance_m: tolerance,
            ..MissionConfig::default()
        };
        let mission = Mission::from_result(&pipeline, &result, &frame(), None, &config).unwrap();
        let legs = mission.legs();
        // Dense samples of the curve, 20 times denser than the reduction's own.
        let n = (result.curve.arc_length() / (tolerance / 200.0)) as usize + 2;
        let dense = result.curve.sample_by_arc_length(n).unwrap();
        let worst = dense
            .iter()
            .map(|&p| to_polyline(p, &legs.vertices))
            .fold(0.0, f64::max);
        assert!(worst <= tolerance, "{worst} > {tolerance}");
        assert!(
            worst <= legs.max_deviation_m + 1e-9,
            "reported {} < {worst}",
            legs.max_deviation_m
        );
        let radius = pipeline.config().uav_radius_m;
        assert!(
            pipeline
                .world()
                .certify(&legs.vertices, radius)
                .unwrap()
                .is_clear()
        );
        // Each waypoint's acceptance radius fits on the leg leaving it.
        let waypoints: Vec<_> = mission
            .items()
            .iter()
            .filter(|i| i.command == MAV_CMD_NAV_WAYPOINT)
            .collect();
        for (k, item) in waypoints.iter().enumerate().take(waypoints.len() - 1) {
            let leg = [legs.vertices[k + 1], legs.vertices[k + 2]];
            let r = item.params[1];
            assert!((MIN_ACCEPTANCE_RADIUS_M..=config.acceptance_radius_m).contains(&r));
            if r > MIN_ACCEPTANCE_RADIUS_M {
                assert!(
                    pipeline
                        .world()
                        .certify(&leg, radius + r)
                        .unwrap()
                        .is_clear()
                );
            }
        }
        assert_eq!(legs.vertices[0], *dense.first().unwrap());
        assert!((legs.vertices.last().unwrap() - dense.last().unwrap()).norm() < 1e-9);
    }
}

#[test]
fn items_are_takeoff_speeds_waypoints_and_a_hold() {
    let (pipeline, result) = run();
    let mission = Mission::from_result(
        &pipeline,
        &result,
        &frame(),
        None,
        &MissionConfig::default(),
    )
    .unwrap();
    let items = mission.items();
    assert_eq!(items[0].command, MAV_CMD_NAV_TAKEOFF);
    assert_eq!(items.last().unwrap().command, MAV_CMD_NAV_LOITER_UNLIM);
    let waypoints = items
        .iter()
        .filter(|i| i.command == MAV_CMD_NAV_WAYPOINT)
        .count();
    assert_eq!(waypoints, mission.legs().vertices.len() - 1);
    assert!(items.iter().any(|i| i.command == MAV_CMD_DO_CHANGE_SPEED));
    // Relative altitudes: the start is at its own height above the flat ground at z = 0.
    approx::assert_relative_eq!(
        items[0].params[6],
        result.curve.control_points()[0].z,
        epsilon = 1e-9
    );
}

#[test]
fn a_budget_too_small_names_the_smallest_that_holds_the_route() {
    let (pipeline, result) = run();
    let config = MissionConfig {
        tolerance_m: 0.05,
        max_items: 3,
        ..MissionConfig::default()
    };
    let e = Mission::from_result(&pipeline, &result, &frame(), None, &config).unwrap_err();
    let Error::Export(ExportError::BudgetTooSmall {
        needed,
        max_items: 3,
        ..
    }) = e
    else {
        panic!("{e}");
    };
    let exact = MissionConfig {
        max_items: needed,
        ..config.clone()
    };
    let mission = Mission::from_result(&pipeline, &result, &frame(), None, &exact).unwrap();
    assert_eq!(mission.items().len(), needed);
    let short = MissionConfig {
        max_items: needed - 1,
        ..config
    };
    assert!(Mission::from_result(&pipeline, &result, &frame(), None, &short).is_err());
}

#[test]
fn bad_settings_and_terrain_without_a_dem_are_errors() {
    let (pipeline, result) = run();
    for config in [
        MissionConfig {
            tolerance_m: 0.0,
            ..MissionConfig::default()
        },
        MissionConfig {
            tolerance_m: f64::NAN,
            ..MissionConfig::default()
        },
        MissionConfig {
            max_items: 2,
            ..MissionConfig::default()
        },
        MissionConfig {
            acceptance_radius_m: -1.0,
            ..MissionConfig::default()
        },
    ] {
        let e = Mission::from_result(&pipeline, &result, &frame(), None, &config).unwrap_err();
        assert!(
            matches!(e, Error::Export(ExportError::Setting { .. })),
            "{e}"
        );
    }
    let terrain = MissionConfig {
        altitude_frame: AltitudeFrame::Terrain,
        ..MissionConfig::default()
    };
    let e = Mission::from_result(&pipeline, &result, &frame(), None, &terrain).unwrap_err();
    assert!(
        matches!(e, Error::Export(ExportError::NeedsDem { .. })),
        "{e}"
    );
    let mission = Mission::from_result(
        &pipeline,
        &result,
        &frame(),
        None,
        &MissionConfig::default(),
    )
    .unwrap();
    let dir = tempfile_dir();
    let e = mission.write(&dir.join("route.gpx")).unwrap_err();
    assert!(
        matches!(e, Error::Export(ExportError::UnknownFormat { .. })),
        "{e}"
    );
}

fn tempfile_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dastar-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 5 km route: a smooth curve through waypoints 100 m apart weaving ±60 m across a straight
/// line, past a row of buildings, reduced at a 1 m tolerance.
#[test]
fn a_five_kilometre_route_fits_the_default_budget() {
    use dastar_nurbs::SmoothingConfig;
    let points: Vec<Point3<f64>> = (0..=50)
        .map(|k| {
            let x = f64::from(k) * 100.0;
            Point3::new(x, 60.0 * (x / 230.0).sin(), 30.0 + 10.0 * (x / 700.0).cos())
        })
        .collect();
    let d_obs = vec![0.0; points.len()];
    let curve = NurbsCurve::from_waypoints(&points, &d_obs, &SmoothingConfig::default()).unwrap();
    let boxes: Vec<Aabb> = (0..25)
        .map(|k| {
            let x = f64::from(k) * 200.0 + 50.0;
            Aabb::new(
                Point3::new(x, 80.0, 0.0),
                Point3::new(x + 40.0, 120.0, 60.0),
            )
            .unwrap()
        })
        .collect();
    let world = ObstacleWorld::from_boxes(&boxes).unwrap();
    assert!(
        world
            .certify(&curve.sample_by_arc_length(20_000).unwrap(), 0.5)
            .unwrap()
            .is_clear()
    );
    assert!(curve.arc_length() > 5000.0);
    let mission = Mission::new(
        &curve,
        None,
        &world,
        0.5,
        &frame(),
        None,
        &MissionConfig::default(),
    )
    .unwrap();
    println!(
        "5 km route ({:.0} m): {} items, {} waypoints, largest deviation {:.3} m",
        curve.arc_length(),
        mission.items().len(),
        mission.legs().vertices.len() - 1,
        mission.max_deviation_m()
    );
    assert!(mission.items().len() <= 500);
    assert!(mission.max_deviation_m() <= 1.0);
}
