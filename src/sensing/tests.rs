use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::grid::{CityConfig, GridIndex, MoverConfig};
use crate::quadsim::{
    DepthCamera, DepthCameraConfig, Lidar, LidarConfig, RayWorld, Scan, SensorPose,
};

fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
    Aabb::new(Point3::from(min), Point3::from(max)).expect("valid box")
}

#[test]
fn a_ray_along_an_axis_meets_the_facing_face() {
    let b = aabb([2.0, -1.0, 0.0], [3.0, 1.0, 4.0]);
    let o = Point3::new(-0.5, 0.25, 1.0);
    assert_eq!(ray_box_entry(&b, &o, &Vector3::x(), 10.0), Some(2.5));
    assert_eq!(ray_box_entry(&b, &o, &-Vector3::x(), 10.0), None, "behind");
    assert_eq!(
        ray_box_entry(&b, &o, &Vector3::x(), 2.4),
        None,
        "beyond the range"
    );
    assert_eq!(
        ray_box_entry(&b, &o, &Vector3::x(), 2.5),
        Some(2.5),
        "at the range"
    );
    assert_eq!(
        ray_box_entry(&b, &Point3::new(2.5, 0.0, 1.0), &Vector3::y(), 10.0),
        Some(0.0)
    );
    // Along a face plane: the closed box is hit.
    let on_face = Point3::new(0.0, 1.0, 1.0);
    assert_eq!(ray_box_entry(&b, &on_face, &Vector3::x(), 10.0), Some(2.0));
    let above = Point3::new(0.0, 1.0 + 1e-12, 1.0);
    assert_eq!(ray_box_entry(&b, &above, &Vector3::x(), 10.0), None);
}

#[test]
fn the_nearest_box_wins_whatever_the_order() {
    let near = aabb([5.0, -1.0, -1.0], [6.0, 1.0, 1.0]);
    let far = aabb([8.0, -3.0, -3.0], [9.0, 3.0, 3.0]);
    let o = Point3::origin();
    for boxes in [[near, far], [far, near]] {
        assert_eq!(first_box_hit(&boxes, &o, &Vector3::x(), 100.0), Some(5.0));
    }
    let up = Vector3::new(1.0, 0.0, 0.25).normalize();
    // Over the near box (z = 1.25 at x = 5), into the far one.
    assert_relative_eq!(
        first_box_hit(&[near, far], &o, &up, 100.0).expect("hits the far box"),
        8.0 / up.x,
        epsilon = 1e-12
    );
    assert_eq!(first_box_hit(&[], &o, &up, 100.0), None);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A ray from outside aimed at a point of the box's −x face enters the box there: the hit is
    /// at the distance to that point.
    #[test]
    fn rays_aimed_at_a_face_hit_it_at_the_analytic_distance(
        min in prop::array::uniform3(-50.0..50.0f64),
        size in prop::array::uniform3(0.1..20.0f64),
        on_face in prop::array::uniform2(0.0..1.0f64),
        back in 0.01..80.0f64,
        spread in prop::array::uniform2(-60.0..60.0f64),
    ) {
        let max = [min[0] + size[0], min[1] + size[1], min[2] + size[2]];
        let b = aabb(min, max);
        let target = Point3::new(
            min[0],
            min[1] + on_face[0] * size[1],
            min[2] + on_face[1] * size[2],
        );
        let origin = Point3::new(min[0] - back, target.y + spread[0], target.z + spread[1]);
        let d = target - origin;
        let distance = d.norm();
        let hit = ray_box_entry(&b, &origin, &(d / distance), 1e4).expect("aimed at the box");
        prop_assert!((hit - distance).abs() <= 1e-9 * distance.max(1.0), "{hit} vs {distance}");
    }

    /// `first_cell_hit` (Amanatides–Woo over the bit grid, clipped to it) agrees with two brute
    /// forces: the slab test against every occupied cell's box, and a fine march along the ray.
    #[test]
    fn voxel_hits_agree_with_brute_force(
        seed in any::<u64>(),
        origin in prop::array::uniform3(-4.0..16.0f64),
        dir in prop::array::uniform3(-1.0..1.0f64),
        range in 0.5..30.0f64,
    ) {
        let dir = Vector3::from(dir);
        prop_assume!(dir.norm() > 1e-3);
        let dir = dir.normalize();
        let origin = Point3::from(origin);
        let resolution = 0.75;
        let grid_origin = Point3::new(0.3, -0.2, 0.1);
        let mut grid = VoxelGrid::new([12, 10, 8], resolution, grid_origin).expect("valid");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut cells = Vec::new();
        for _ in 0..rng.random_range(0..40) {
            let c = GridIndex::new(rng.random_range(0..12), rng.random_range(0..10), rng.random_range(0..8));
            grid.set(c, true).expect("inside");
            let lo = grid_origin + Vector3::new(c.i as f64, c.j as f64, c.k as f64) * resolution;
            cells.push(Aabb::new(lo, lo + Vector3::repeat(resolution)).expect("valid"));
        }
        let got = first_cell_hit(&grid, &origin, &dir, range);
        let indexed = IndexedGrid::new(&grid).first_hit(&origin, &dir, range);
        match (got, indexed) {
            (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-9, "{a} vs indexed {b}"),
            (a, b) => prop_assert_eq!(a, b),
        }
        let slabs = first_box_hit(&cells, &origin, &dir, range);
        match (got, slabs) {
            (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-9, "{a} vs {b}"),
            (a, b) => prop_assert_eq!(a, b),
        }
        // March in steps of 1e-3 m: the first sample inside an occupied cell is within a step of
        // the hit (a ray that only clips a cell's corner by less than a step may be missed).
        let step = 1e-3;
        let marched = (0..=(range / step) as usize)
            .map(|n| n as f64 * step)
            .find(|&t| grid.world_to_cell(origin + dir * t).is_ok_and(|c| grid.is_occupied(c)));
        if let Some(m) = marched {
            let hit = got.expect("the march found an occupied cell");
            prop_assert!(m >= hit - 1e-9 && m <= hit + step + 1e-9, "march {m}, hit {hit}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On grids of rows shorter and longer than a word, and not a whole number of blocks, the
    /// indexed grid returns what the plain traversal does on rays crossing it at random.
    #[test]
    fn indexed_grids_return_the_plain_traversals_hits(
        seed in any::<u64>(),
        dims in (1u32..90, 1u32..30, 1u32..20),
        fill in 0.0..0.05f64,
    ) {
        let dims = [dims.0, dims.1, dims.2];
        let mut grid = VoxelGrid::new(dims, 0.5, Point3::new(-1.0, 0.5, 0.0)).expect("valid");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    if rng.random::<f64>() < fill {
                        grid.set(GridIndex::new(i, j, k), true).expect("inside");
                    }
                }
            }
        }
        let indexed = IndexedGrid::new(&grid);
        let far = grid.max_corner();
        for _ in 0..50 {
            let origin = Point3::new(
                rng.random_range(-3.0..far.x + 2.0),
                rng.random_range(-2.0..far.y + 2.0),
                rng.random_range(-2.0..far.z + 2.0),
            );
            let dir = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if dir.norm() < 1e-3 {
                continue;
            }
            let dir = dir.normalize();
            let range = rng.random_range(0.1..60.0);
            let plain = first_cell_hit(&grid, &origin, &dir, range);
            let fast = indexed.first_hit(&origin, &dir, range);
            match (plain, fast) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-9, "{a} vs {b}"),
                (a, b) => prop_assert_eq!(a, b),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A vertical fan (one heading, elevations from straight down to straight up, sorted or
    /// not) walked through the columns returns, ray by ray, what the plain traversal does, from
    /// origins inside and outside the grid; a fan whose rays do not share a heading is cast ray
    /// by ray and agrees too.
    #[test]
    fn fans_walked_through_the_columns_return_the_plain_traversals_hits(
        seed in any::<u64>(),
        dims in (1u32..70, 1u32..40, 1u32..30),
        fill in 0.0..0.2f64,
        tilt in prop::bool::ANY,
    ) {
        let dims = [dims.0, dims.1, dims.2];
        let mut grid = VoxelGrid::new(dims, 0.5, Point3::new(-1.0, 0.5, 0.0)).expect("valid");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Towers of random height and some floating cells, so columns have gaps.
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                if rng.random::<f64>() < fill {
                    let top = rng.random_range(0..dims[2]);
                    for k in 0..=top {
                        grid.set(GridIndex::new(i, j, k), true).expect("inside");
                    }
                }
                if rng.random::<f64>() < fill {
                    let k = rng.random_range(0..dims[2]);
                    grid.set(GridIndex::new(i, j, k), true).expect("inside");
                }
            }
        }
        let indexed = IndexedGrid::new(&grid);
        let far = grid.max_corner();
        for _ in 0..20 {
            let origin = Point3::new(
                rng.random_range(-3.0..far.x + 2.0),
                rng.random_range(-2.0..far.y + 2.0),
                rng.random_range(-2.0..far.z + 2.0),
            );
            let yaw = rng.random_range(-3.2..3.2f64);
            let pitch = if tilt { rng.random_range(-0.5..0.5f64) } else { 0.0 };
            let pose = SensorPose::new(origin).with_yaw(yaw).with_pitch(pitch);
            let rotation = pose.world_from_sensor();
            let mut elevations: Vec<f64> =
                (0..rng.random_range(1..40)).map(|_| rng.random_range(-1.6..1.6f64)).collect();
            elevations.extend([0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2]);
            let directions: Vec<Vector3<f64>> = elevations
                .iter()
                .map(|&e| rotation * Vector3::new(e.cos(), 0.0, e.sin()))
                .collect();
            let range = rng.random_range(0.1..60.0);
            let mut hits = vec![Some(-1.0); directions.len()];
            indexed.first_hits(&origin, &directions, range, &mut hits);
            for (d, fast) in directions.iter().zip(&hits) {
                let plain = first_cell_hit(&grid, &origin, d, range);
                match (plain, *fast) {
                    (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-9, "{a} vs {b} along {d:?}"),
                    (a, b) => prop_assert_eq!(a, b, "along {:?} from {:?}", d, origin),
                }
            }
        }
    }
}

#[test]
fn a_fan_along_cell_faces_keeps_the_half_open_cells() {
    // The sensor sits on a cell corner, its level beam runs along a face: the cells are
    // half-open, so the beam is in the layer and the row above the faces, as the plain
    // traversal has it.
    let mut grid = VoxelGrid::new([20, 4, 6], 1.0, Point3::origin()).expect("valid");
    grid.set(GridIndex::new(9, 2, 3), true).expect("inside");
    grid.set(GridIndex::new(12, 1, 2), true).expect("inside");
    let indexed = IndexedGrid::new(&grid);
    let origin = Point3::new(2.0, 2.0, 3.0);
    let directions: Vec<Vector3<f64>> = [-0.2f64, 0.0, 0.2]
        .iter()
        .map(|&e| Vector3::new(e.cos(), 0.0, e.sin()))
        .collect();
    let mut hits = vec![None; 3];
    indexed.first_hits(&origin, &directions, 30.0, &mut hits);
    assert_eq!(
        hits[1],
        Some(7.0),
        "the level beam meets cell (9, 2, 3) at its face"
    );
    for (d, fast) in directions.iter().zip(&hits) {
        assert_eq!(
            *fast,
            first_cell_hit(&grid, &origin, d, 30.0),
            "along {d:?}"
        );
    }
    // A direction that is not finite sees nothing, and the others are still answered.
    let mut with_nan = directions.clone();
    with_nan[0] = Vector3::new(f64::NAN, 0.0, 0.0);
    indexed.first_hits(&origin, &with_nan, 30.0, &mut hits);
    assert_eq!(hits[0], None);
    assert_eq!(hits[1], Some(7.0));
}

#[test]
fn a_ray_from_outside_the_grid_is_clipped_and_one_inside_a_cell_hits_at_zero() {
    let mut grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).expect("valid");
    grid.set(GridIndex::new(2, 1, 1), true).expect("inside");
    let from_outside = Point3::new(-10.0, 1.5, 1.5);
    assert_relative_eq!(
        first_cell_hit(&grid, &from_outside, &Vector3::x(), 20.0).expect("enters the grid"),
        12.0
    );
    assert_eq!(
        first_cell_hit(&grid, &from_outside, &Vector3::x(), 11.0),
        None
    );
    assert_eq!(
        first_cell_hit(&grid, &Point3::new(2.5, 1.5, 1.5), &Vector3::z(), 5.0),
        Some(0.0)
    );
    assert_eq!(
        first_cell_hit(&grid, &Point3::new(1.5, 1.5, 1.5), &Vector3::y(), 5.0),
        None
    );
}

/// A 300 m city with integer box corners, its 1 m grid and a pose at a street crossing.
fn small_city() -> (Scene, VoxelGrid, SensorPose) {
    let config = CityConfig {
        size_m: [300.0, 300.0, 80.0],
        max_height_m: 70.0,
        ..CityConfig::default()
    };
    let scene = Scene::city(&config, 3).expect("valid city");
    let grid = scene.voxelize(1.0).expect("fits");
    let pose = SensorPose::new(Point3::new(100.37, 99.81, 12.3)).with_yaw(0.3);
    (scene, grid, pose)
}

#[test]
fn scene_obstacle_world_and_boxes_see_the_same_scan() {
    let (scene, _, pose) = small_city();
    let lidar = Lidar::new(LidarConfig::default()).expect("valid");
    let world = ObstacleWorld::from_scene(&scene).expect("valid");
    let from_scene = lidar
        .scan(&SensedWorld::from(&scene), &pose, 0.0)
        .expect("finite");
    let from_world = lidar
        .scan(&SensedWorld::from(&world), &pose, 0.0)
        .expect("finite");
    let from_boxes = lidar
        .scan(&SensedWorld::from(scene.obstacles()), &pose, 0.0)
        .expect("finite");
    assert!(
        from_scene.points.len() > 1000,
        "{} returns",
        from_scene.points.len()
    );
    assert_eq!(from_scene, from_world);
    assert_eq!(from_scene, from_boxes);
}

#[test]
fn the_voxelised_city_returns_no_later_than_its_boxes() {
    let (scene, grid, pose) = small_city();
    let lidar = Lidar::new(LidarConfig::default()).expect("valid");
    let boxes = lidar
        .scan(&SensedWorld::from(&scene), &pose, 0.0)
        .expect("finite");
    let cells = lidar
        .scan(&SensedWorld::from(&grid), &pose, 0.0)
        .expect("finite");
    let mut agree = 0;
    for ray in 0..boxes.ray_count() {
        let (b, c) = (boxes.ranges_m[ray], cells.ranges_m[ray]);
        // The grid marks every cell a box touches, so it can only return earlier; where a box is
        // hit, the cell holding that point is occupied and the ray entered it at most a cell
        // diagonal before.
        assert!(c <= b + 1e-9, "ray {ray}: boxes {b} m, cells {c} m");
        if boxes.hit[ray] {
            assert!(
                cells.hit[ray] && b - c <= 3f64.sqrt() + 1e-9,
                "ray {ray}: {b} vs {c}"
            );
        }
        agree += usize::from(boxes.hit[ray] == cells.hit[ray] && (b - c).abs() < 1.0);
    }
    assert!(
        agree > boxes.ray_count() * 9 / 10,
        "{agree} rays agree within 1 m"
    );
}

#[test]
fn the_indexed_city_grid_gives_the_plain_grids_scan() {
    let (_, grid, pose) = small_city();
    let lidar = Lidar::new(LidarConfig {
        channels: 64,
        ..LidarConfig::default()
    })
    .expect("valid");
    let plain = lidar
        .scan(&SensedWorld::from(&grid), &pose, 0.0)
        .expect("finite");
    let fast = lidar
        .scan(&IndexedGrid::new(&grid), &pose, 0.0)
        .expect("finite");
    assert_eq!(plain.hit, fast.hit);
    for (a, b) in plain.ranges_m.iter().zip(&fast.ranges_m) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
}

#[test]
fn box_fans_give_the_scan_of_the_rays_one_by_one_to_the_bit() {
    let (scene, _, pose) = small_city();
    let movers = MoverConfig {
        count: 12,
        altitude_m: [5.0, 20.0],
        seed: 4,
        ..MoverConfig::default()
    };
    let scene = scene.with_random_movers(&movers).expect("movers fit");
    let world = ObstacleWorld::from_scene(&scene).expect("valid");
    let lidar = Lidar::new(LidarConfig::default()).expect("valid");
    let camera = DepthCamera::new(DepthCameraConfig::default()).expect("valid");
    let mut moved = 0;
    for (k, pose) in [
        pose,
        pose.with_yaw(2.1),
        pose.with_pitch(0.2),
        SensorPose::new(Point3::new(-40.0, 150.3, 30.0)),
    ]
    .into_iter()
    .enumerate()
    {
        for t_s in [0.0, 7.5] {
            for sensed in [
                SensedWorld::from(&scene),
                SensedWorld::from(&world),
                SensedWorld::from(scene.obstacles()),
            ] {
                let fanned = lidar.scan(&sensed, &pose, t_s).expect("finite");
                assert_eq!(
                    fanned,
                    lidar.scan(&OneByOne(&sensed), &pose, t_s).expect("finite"),
                    "pose {k} at {t_s} s"
                );
                let framed = camera.scan(&sensed, &pose, t_s).expect("finite");
                assert_eq!(
                    framed,
                    camera.scan(&OneByOne(&sensed), &pose, t_s).expect("finite"),
                    "camera, pose {k}"
                );
            }
        }
        let [still, later] = [0.0, 7.5].map(|t| {
            lidar
                .scan(&SensedWorld::from(&scene), &pose, t)
                .expect("finite")
        });
        moved += usize::from(still != later);
    }
    assert!(moved > 0, "the movers are seen moving");
}

fn city_scans_on(threads: usize) -> (Scan, Scan, Scan) {
    let (scene, grid, pose) = small_city();
    let lidar = Lidar::new(LidarConfig {
        channels: 64,
        noise_std_m: 0.02,
        seed: 9,
        ..LidarConfig::default()
    })
    .expect("valid");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        (
            lidar
                .scan(&SensedWorld::from(&grid), &pose, 0.5)
                .expect("finite"),
            lidar
                .scan(&IndexedGrid::new(&grid), &pose, 0.5)
                .expect("finite"),
            lidar
                .scan(&SensedWorld::from(&scene), &pose, 0.5)
                .expect("finite"),
        )
    })
}

#[test]
fn city_scans_are_the_same_bits_on_one_and_two_threads() {
    let (grid_1, indexed_1, boxes_1) = city_scans_on(1);
    let (grid_2, indexed_2, boxes_2) = city_scans_on(2);
    assert!(grid_1.points.len() > 10_000);
    assert_eq!(grid_1, grid_2);
    assert_eq!(indexed_1, indexed_2);
    assert_eq!(boxes_1, boxes_2);
}

#[test]
fn movers_are_seen_where_they_are_at_the_scan_time() {
    // A 2 m box crossing the ray 10 m ahead at t = 5 s, 20 m to the side at t = 0 and t = 10 s.
    let wall = aabb([30.0, -50.0, 0.0], [31.0, 50.0, 20.0]);
    let bounds = aabb([-50.0, -50.0, 0.0], [50.0, 50.0, 20.0]);
    let mut scene = Scene::new(bounds, vec![wall]).unwrap();
    let path = vec![
        [0.0, 11.0, -20.0, 5.0],
        [5.0, 11.0, 0.0, 5.0],
        [10.0, 11.0, 20.0, 5.0],
    ];
    scene.add_mover(Mover::new(Vector3::new(2.0, 2.0, 2.0), path).unwrap());
    let world = ObstacleWorld::from_scene(&scene).unwrap();
    let (origin, ahead) = (Point3::new(0.0, 0.0, 5.0), Vector3::x());
    for sensed in [SensedWorld::from(&scene), SensedWorld::from(&world)] {
        assert_relative_eq!(sensed.first_hit(&origin, &ahead, 100.0, 0.0).unwrap(), 30.0);
        assert_relative_eq!(sensed.first_hit(&origin, &ahead, 100.0, 5.0).unwrap(), 10.0);
        assert_relative_eq!(
            sensed.first_hit(&origin, &ahead, 100.0, 10.0).unwrap(),
            30.0
        );
        // Within the range limit only.
        assert_eq!(sensed.first_hit(&origin, &ahead, 9.0, 5.0), None);
    }
    // The boxes alone and the grid are snapshots without it.
    let boxes = [wall];
    assert_relative_eq!(
        SensedWorld::from(&boxes[..])
            .first_hit(&origin, &ahead, 100.0, 5.0)
            .unwrap(),
        30.0
    );
}

#[test]
fn a_lent_index_gives_the_scans_of_an_own_one_and_refuses_another_grid() {
    let (_, grid, pose) = small_city();
    let index = ScanIndex::new(&grid);
    let lidar = Lidar::new(LidarConfig::default()).expect("valid");
    let own = lidar
        .scan(&IndexedGrid::new(&grid), &pose, 0.0)
        .expect("finite");
    assert!(
        own.points.len() > 1000,
        "the city is seen: {} returns",
        own.points.len()
    );
    for _ in 0..2 {
        let lent = IndexedGrid::with_index(&grid, &index).expect("its own index");
        assert_eq!(lidar.scan(&lent, &pose, 0.0).expect("finite"), own);
    }
    let other = VoxelGrid::new([10, 10, 10], 1.0, Point3::origin()).expect("valid");
    let err = IndexedGrid::with_index(&other, &index).expect_err("another grid's index");
    assert!(err.to_string().contains("[10, 10, 10]"), "{err}");
}
