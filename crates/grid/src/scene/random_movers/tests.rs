use nalgebra::Point3;

use super::segment_meets;
use crate::{Aabb, CityConfig, GridError, MoverConfig, Scene, UrbanSceneConfig};

/// Euclidean distance between two closed boxes (0 when they overlap or touch).
fn box_distance(a: &Aabb, b: &Aabb) -> f64 {
    (0..3)
        .map(|k| {
            let gap = (a.min[k] - b.max[k]).max(b.min[k] - a.max[k]).max(0.0);
            gap * gap
        })
        .sum::<f64>()
        .sqrt()
}

/// Checks every mover of `scene` at times `dt_s` apart over one period: inside the bounds,
/// more than `clearance_m` from every static box (to rounding).
fn assert_clear_densely(scene: &Scene, clearance_m: f64, dt_s: f64) {
    let bounds = scene.bounds();
    for (i, m) in scene.movers().iter().enumerate() {
        let period = m.period_s().expect("random movers loop");
        let steps = (period / dt_s).ceil() as usize;
        for s in 0..=steps {
            let t = m.start_s() + period * s as f64 / steps as f64;
            let b = m.aabb_at(t).unwrap();
            assert!(
                bounds.contains(&b.min) && bounds.contains(&b.max),
                "mover {i} leaves the map at t = {t}: {b:?}"
            );
            for (j, o) in scene.obstacles().iter().enumerate() {
                let d = box_distance(&b, o);
                assert!(
                    d > clearance_m - 1e-9,
                    "mover {i} is {d} m from obstacle {j} at t = {t}"
                );
            }
        }
    }
}

#[test]
fn urban_movers_never_come_near_a_building() {
    let config = MoverConfig {
        count: 6,
        ..MoverConfig::default()
    };
    for seed in 0..12 {
        let scene = Scene::random_urban(&UrbanSceneConfig::default(), seed)
            .unwrap()
            .with_random_movers(&MoverConfig {
                seed,
                ..config.clone()
            })
            .unwrap();
        assert_eq!(scene.movers().len(), 6);
        // At most 1 m/s: 5 ms steps move a box by at most 5 mm.
        assert_clear_densely(&scene, config.clearance_m, 0.005);
    }
}

#[test]
fn city_movers_never_come_near_a_building() {
    let city = CityConfig {
        size_m: [300.0, 300.0, 60.0],
        max_height_m: 50.0,
        ..CityConfig::default()
    };
    let config = MoverConfig {
        count: 10,
        altitude_m: [2.0, 40.0],
        size_m: [3.0, 1.5, 2.0],
        clearance_m: 0.0,
        seed: 4,
        ..MoverConfig::default()
    };
    let scene = Scene::city(&city, 2)
        .unwrap()
        .with_random_movers(&config)
        .unwrap();
    assert!(scene.obstacles().len() > 10);
    // Clearance 0: the box never overlaps nor touches a building.
    assert_clear_densely(&scene, 0.0, 0.01);
}

#[test]
fn movers_leave_the_static_scene_unchanged_and_follow_their_seed() {
    let base = Scene::random_urban(&UrbanSceneConfig::default(), 3).unwrap();
    let a = base
        .clone()
        .with_random_movers(&MoverConfig::default())
        .unwrap();
    assert_eq!(a.obstacles(), base.obstacles());
    assert_eq!(a.bounds(), base.bounds());
    let again = base
        .clone()
        .with_random_movers(&MoverConfig::default())
        .unwrap();
    assert_eq!(a, again, "same mover seed, same movers");
    let other = base
        .clone()
        .with_random_movers(&MoverConfig {
            seed: 1,
            ..MoverConfig::default()
        })
        .unwrap();
    assert_ne!(a.movers(), other.movers());
    assert_eq!(
        base.clone()
            .with_random_movers(&MoverConfig {
                count: 0,
                ..MoverConfig::default()
            })
            .unwrap(),
        base
    );
}

#[test]
fn movers_keep_their_speed_band_and_altitude_band() {
    let config = MoverConfig {
        count: 8,
        speed_mps: [0.5, 0.7],
        altitude_m: [4.0, 6.0],
        legs: 2,
        ..MoverConfig::default()
    };
    let scene = Scene::random_urban(&UrbanSceneConfig::default(), 1)
        .unwrap()
        .with_random_movers(&config)
        .unwrap();
    let mut speeds = Vec::new();
    for m in scene.movers() {
        assert!(m.is_looped());
        assert_eq!(m.knots().len(), 2 * config.legs + 1);
        assert_eq!(m.size_m(), nalgebra::Vector3::from(config.size_m));
        let k = m.knots();
        assert_eq!(k[0][1..], k[k.len() - 1][1..], "the loop closes");
        for w in k.windows(2) {
            let d = Point3::new(w[1][1], w[1][2], w[1][3]) - Point3::new(w[0][1], w[0][2], w[0][3]);
            let speed = d.norm() / (w[1][0] - w[0][0]);
            assert!((0.5 - 1e-9..=0.7 + 1e-9).contains(&speed), "{speed} m/s");
            speeds.push(speed);
            let horizontal = d.x.abs().max(d.y.abs());
            assert!((5.0..=30.0).contains(&horizontal), "leg of {horizontal} m");
            assert!(d.x == 0.0 || d.y == 0.0, "legs run along x or y: {d}");
        }
        for knot in k {
            assert!((4.0..=6.0).contains(&knot[3]), "centre at z = {}", knot[3]);
        }
    }
    // One speed per mover: both legs out and both back share it.
    assert!((speeds[0] - speeds[3]).abs() < 1e-9);
}

#[test]
fn an_altitude_band_inside_the_buildings_everywhere_fails_cleanly() {
    let bounds = Aabb::from_array([0.0, 0.0, 0.0, 20.0, 20.0, 20.0]).unwrap();
    let slab = Aabb::from_array([-1.0, -1.0, 0.0, 21.0, 21.0, 10.0]).unwrap();
    let scene = Scene::new(bounds, vec![slab]).unwrap();
    let config = MoverConfig {
        count: 2,
        altitude_m: [2.0, 8.0],
        max_attempts: 50,
        seed: 9,
        ..MoverConfig::default()
    };
    let err = scene.with_random_movers(&config).unwrap_err();
    assert!(
        matches!(
            err,
            GridError::MoverGenerationFailed {
                movers: 2,
                index: 0,
                attempts: 50,
                seed: 9
            }
        ),
        "{err}"
    );
}

fn field_of(config: &MoverConfig) -> &'static str {
    let scene = Scene::random_urban(&UrbanSceneConfig::default(), 0).unwrap();
    match scene.with_random_movers(config) {
        Err(GridError::InvalidSceneParameter { name, .. }) => name,
        other => panic!("expected a parameter error, got {other:?}"),
    }
}

#[test]
fn bad_mover_parameters_name_the_field() {
    let d = MoverConfig::default;
    let cases: [(MoverConfig, &str); 14] = [
        (
            MoverConfig {
                count: 1 << 40,
                ..d()
            },
            "count",
        ),
        (
            MoverConfig {
                legs: 1 << 40,
                ..d()
            },
            "legs",
        ),
        (
            MoverConfig {
                speed_mps: [0.0, 1.0],
                ..d()
            },
            "speed_mps",
        ),
        (
            MoverConfig {
                speed_mps: [2.0, 1.0],
                ..d()
            },
            "speed_mps",
        ),
        (
            MoverConfig {
                speed_mps: [0.1, f64::NAN],
                ..d()
            },
            "speed_mps",
        ),
        (
            MoverConfig {
                leg_m: [-1.0, 5.0],
                ..d()
            },
            "leg_m",
        ),
        (
            MoverConfig {
                size_m: [0.0, 1.0, 1.0],
                ..d()
            },
            "size_m",
        ),
        (
            MoverConfig {
                size_m: [70.0, 1.0, 1.0],
                ..d()
            },
            "size_m",
        ),
        (
            MoverConfig {
                altitude_m: [10.0, 5.0],
                ..d()
            },
            "altitude_m",
        ),
        (
            MoverConfig {
                altitude_m: [0.5, 5.0],
                ..d()
            },
            "altitude_m",
        ),
        (
            MoverConfig {
                altitude_m: [5.0, 19.5],
                ..d()
            },
            "altitude_m",
        ),
        (
            MoverConfig {
                clearance_m: -0.1,
                ..d()
            },
            "clearance_m",
        ),
        (MoverConfig { legs: 0, ..d() }, "legs"),
        (
            MoverConfig {
                max_attempts: 0,
                ..d()
            },
            "max_attempts",
        ),
    ];
    for (config, field) in cases {
        assert_eq!(field_of(&config), field, "{config:?}");
    }
}

#[test]
fn segment_test_counts_touching_and_misses_near_passes() {
    let b = Aabb::from_array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
    let p = |x, y, z| Point3::new(x, y, z);
    assert!(segment_meets(&p(-1.0, 0.5, 0.5), &p(2.0, 0.5, 0.5), &b));
    assert!(
        segment_meets(&p(-1.0, 1.0, 0.5), &p(2.0, 1.0, 0.5), &b),
        "along a face"
    );
    assert!(
        segment_meets(&p(0.5, 0.5, 0.5), &p(0.5, 0.5, 0.5), &b),
        "a point inside"
    );
    assert!(!segment_meets(
        &p(-1.0, 1.0 + 1e-12, 0.5),
        &p(2.0, 1.0 + 1e-12, 0.5),
        &b
    ));
    // Diagonal past the corner: the line x + y = 2.1 misses the square's corner (1, 1).
    assert!(!segment_meets(&p(2.1, 0.0, 0.5), &p(0.0, 2.1, 0.5), &b));
    assert!(segment_meets(&p(1.9, 0.0, 0.5), &p(0.0, 1.9, 0.5), &b));
    assert!(
        !segment_meets(&p(-3.0, 0.5, 0.5), &p(-2.0, 0.5, 0.5), &b),
        "stops short"
    );
}
