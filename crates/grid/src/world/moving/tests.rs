use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

use crate::{Aabb, GridError, MAX_COORDINATE_M, Mover, ObstacleId, ObstacleWorld, Scene};

fn bx(a: [f64; 6]) -> Aabb {
    Aabb::from_array(a).unwrap()
}

fn crossing(edge: f64) -> Mover {
    Mover::looped(
        Vector3::repeat(edge),
        vec![
            [0.0, 0.0, 0.0, 2.0],
            [4.0, 8.0, 0.0, 2.0],
            [8.0, 0.0, 0.0, 2.0],
        ],
    )
    .unwrap()
}

#[test]
fn a_world_from_a_scene_carries_its_movers() {
    let mut scene = Scene::new(bx([-10.0, -10.0, 0.0, 10.0, 10.0, 5.0]), vec![]).unwrap();
    scene.add_mover(crossing(1.0));
    scene.add_mover(crossing(2.0));
    let world = ObstacleWorld::from_scene(&scene).unwrap();
    assert_eq!(world.movers(), scene.movers());
    assert!(world.is_empty(), "movers are not static boxes");
    for t in [-3.0, 0.0, 1.5, 6.0, 100.0] {
        assert_eq!(world.movers_at(t).unwrap(), scene.movers_at(t).unwrap());
    }
}

#[test]
fn certification_is_against_the_static_boxes_only() {
    let wall = bx([5.0, -5.0, 0.0, 6.0, 5.0, 5.0]);
    let mut world = ObstacleWorld::from_boxes(&[wall]).unwrap();
    let samples = [Point3::new(0.0, 0.0, 2.0), Point3::new(3.0, 0.0, 2.0)];
    let before = world.certify(&samples, 0.5).unwrap();
    world.add_mover(crossing(1.0)).unwrap();
    assert_eq!(world.certify(&samples, 0.5).unwrap(), before);
}

#[test]
fn time_queries_refuse_non_finite_times_and_points() {
    let mut world = ObstacleWorld::from_boxes(&[]).unwrap();
    assert_eq!(
        world
            .distance_to_nearest_at(&Point3::origin(), 0.0)
            .unwrap(),
        None,
        "nothing in the world"
    );
    world.add_mover(crossing(1.0)).unwrap();
    assert!(matches!(
        world.distance_to_nearest_at(&Point3::origin(), f64::NAN),
        Err(GridError::NonFiniteTime { .. })
    ));
    assert!(matches!(
        world.movers_at(f64::INFINITY),
        Err(GridError::NonFiniteTime { .. })
    ));
    assert!(matches!(
        world.distance_to_nearest_at(&Point3::new(0.0, f64::NAN, 0.0), 1.0),
        Err(GridError::NonFinitePoint { .. })
    ));
}

#[test]
fn a_mover_beyond_the_coordinate_limit_is_refused() {
    let mut world = ObstacleWorld::from_boxes(&[]).unwrap();
    let far = Mover::new(
        Vector3::repeat(1.0),
        vec![
            [0.0, 0.0, 0.0, 0.0],
            [1.0, 2.0 * MAX_COORDINATE_M, 0.0, 0.0],
        ],
    )
    .unwrap();
    let err = world.add_mover(far).unwrap_err();
    assert!(
        matches!(err, GridError::CoordinateOutOfRange { ref what, .. } if what == "mover 0 knot 1"),
        "{err}"
    );
    assert!(world.movers().is_empty());
}

proptest! {
    #[test]
    fn clearance_at_a_time_is_the_least_distance_to_any_box_then(
        statics in prop::collection::vec((prop::array::uniform3(-20.0f64..20.0), prop::array::uniform3(0.0f64..5.0)), 0..6),
        movers in prop::collection::vec((prop::array::uniform3(-20.0f64..20.0), prop::array::uniform3(-20.0f64..20.0), 0.1f64..4.0), 0..4),
        p in prop::array::uniform3(-25.0f64..25.0),
        t in -5.0f64..15.0,
    ) {
        let boxes: Vec<Aabb> = statics
            .iter()
            .map(|(lo, e)| bx([lo[0], lo[1], lo[2], lo[0] + e[0], lo[1] + e[1], lo[2] + e[2]]))
            .collect();
        let mut world = ObstacleWorld::from_boxes(&boxes).unwrap();
        for (a, b, edge) in &movers {
            let path = vec![[0.0, a[0], a[1], a[2]], [10.0, b[0], b[1], b[2]]];
            world.add_mover(Mover::new(Vector3::repeat(*edge), path).unwrap()).unwrap();
        }
        let p = Point3::from(p);
        // Brute force: every static box, and each mover's box from its own interpolation.
        let mut expected: Option<f64> = None;
        for b in &boxes {
            let d = b.distance_to(&p);
            expected = Some(expected.map_or(d, |e| e.min(d)));
        }
        for (a, b, edge) in &movers {
            let s = (t / 10.0).clamp(0.0, 1.0);
            let c = Point3::from(*a) + (Point3::from(*b) - Point3::from(*a)) * s;
            let h = Vector3::repeat(edge / 2.0);
            let d = Aabb { min: c - h, max: c + h }.distance_to(&p);
            expected = Some(expected.map_or(d, |e| e.min(d)));
        }
        let got = world.distance_to_nearest_at(&p, t).unwrap();
        match (got, expected) {
            (None, None) => {}
            (Some((d, id)), Some(e)) => {
                prop_assert!((d - e).abs() <= 1e-9 * (1.0 + e), "{d} vs {e}");
                let direct = match id {
                    ObstacleId::Static(i) => boxes[i].distance_to(&p),
                    ObstacleId::Mover(i) => world.movers()[i].aabb_at(t).unwrap().distance_to(&p),
                };
                prop_assert!((direct - d).abs() <= 1e-9 * (1.0 + d));
            }
            other => prop_assert!(false, "{other:?}"),
        }
    }
}
