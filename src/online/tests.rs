use nalgebra::Point3;

use super::*;
use crate::grid::{Aabb, Scene};

fn street() -> TrueWorld {
    let bounds = Aabb::new(Point3::origin(), Point3::new(40.0, 20.0, 6.0)).unwrap();
    let wall = Aabb::new(Point3::new(20.0, 0.0, 0.0), Point3::new(21.0, 12.0, 6.0)).unwrap();
    TrueWorld::from_scene(&Scene::new(bounds, vec![wall]).unwrap(), 1.0).unwrap()
}

#[test]
fn smoke() {
    let world = street();
    let config = ExploreConfig {
        horizon_m: 12.0,
        max_time_s: 60.0,
        ..ExploreConfig::default()
    };
    let r = explore(
        &world,
        Point3::new(5.5, 5.5, 3.5),
        Point3::new(35.5, 5.5, 3.5),
        &ExploreSensor::default_lidar().unwrap(),
        &SpeedLimits::default(),
        &config,
    )
    .unwrap();
    for rec in r.replans.iter().take(30) {
        eprintln!(
            "{:.1} {:?} {:?} {:?} end {:?} route {:.1} {:?}",
            rec.t_s,
            rec.reason,
            rec.commit,
            rec.hold,
            rec.committed.position.last(),
            rec.route_length_m,
            rec.latency.total()
        );
    }
    eprintln!("{:?} {:?}", r.outcome, r.metrics);
}

#[test]
#[ignore = "debugging"]
fn city_debug() {
    use crate::grid::CityConfig;
    let scene = Scene::city(
        &CityConfig {
            size_m: [1000.0, 1000.0, 150.0],
            ..CityConfig::default()
        },
        0,
    )
    .unwrap();
    let world = TrueWorld::from_scene(&scene, 1.0).unwrap();
    let config = ExploreConfig {
        max_time_s: 80.0,
        compute_optimum: false,
        ..ExploreConfig::default()
    };
    let r = explore_observed(
        &world,
        Point3::new(900.5, 200.5, 20.5),
        Point3::new(100.5, 800.5, 28.5),
        &ExploreSensor::default_lidar().unwrap(),
        &SpeedLimits::default(),
        &config,
        |rec, belief| {
            if rec.t_s > 52.45 && rec.t_s < 52.85 {
                let p = rec.committed.position[0];
                eprintln!(
                    "ball {:?} {:?}",
                    belief.ball_is_free(p, 0.91),
                    belief.check(&rec.committed, rec.t_s)
                );
                for m in belief.movers {
                    eprintln!("mover {:?}", m);
                }
                eprintln!(
                    "{:.1} {:?} {:?} {:?} p0 {:?} end {:?} route {:.1}",
                    rec.t_s,
                    rec.reason,
                    rec.commit,
                    rec.hold,
                    rec.committed.position[0],
                    rec.committed.position.last(),
                    rec.route_length_m
                );
            }
        },
    )
    .unwrap();
    eprintln!("{:?}", r.outcome);
}
