use approx::assert_relative_eq;

use super::*;

fn map(res: f64, model: SensorModel) -> OccupancyMap {
    OccupancyMap::new(
        Point3::new(-10.0, -10.0, -4.0),
        Point3::new(10.0, 10.0, 4.0),
        res,
        model,
    )
    .expect("map")
}

fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

#[test]
fn the_defaults_are_octomaps_in_log_odds() {
    let logs = LogOdds::of(&SensorModel::default());
    assert_relative_eq!(logs.hit, 0.847_298, epsilon = 1e-5);
    assert_relative_eq!(logs.miss, -0.405_465, epsilon = 1e-5);
    assert_relative_eq!(logs.min, -2.000_028, epsilon = 1e-5);
    assert_relative_eq!(logs.max, 3.511_031, epsilon = 1e-5);
    assert_relative_eq!(logs.threshold, 0.0);
}

#[test]
fn bounds_widen_onto_the_octomap_lattice() {
    let m = OccupancyMap::new(
        p(0.3, -0.3, 0.0),
        p(2.1, 1.0, 1.0),
        0.5,
        SensorModel::default(),
    )
    .expect("map");
    assert_eq!(m.origin(), p(0.0, -0.5, 0.0));
    assert_eq!(m.dims(), [5, 3, 2]);
}

#[test]
fn a_ray_frees_the_cells_before_its_end_and_occupies_the_end() {
    let mut m = map(1.0, SensorModel::default());
    m.insert_scan(p(0.5, 0.5, 0.5), &[p(5.5, 0.5, 0.5)])
        .expect("scan");
    let logs = LogOdds::of(&SensorModel::default());
    for x in 0..5 {
        assert_eq!(
            m.log_odds(m.cell_of(p(x as f64 + 0.5, 0.5, 0.5)).expect("in")),
            Some(logs.miss)
        );
    }
    assert_eq!(m.state_at(p(5.5, 0.5, 0.5)), CellState::Occupied);
    assert_eq!(m.state_at(p(6.5, 0.5, 0.5)), CellState::Unknown);
    assert_eq!(m.state_at(p(-0.5, 0.5, 0.5)), CellState::Unknown);
    assert_eq!(m.observed_cells(), 6);
    // Hits pile up to the upper clamp and stop there.
    for _ in 0..10 {
        m.insert_scan(p(0.5, 0.5, 0.5), &[p(5.5, 0.5, 0.5)])
            .expect("scan");
    }
    assert_eq!(m.log_odds_at(p(5.5, 0.5, 0.5)), Some(logs.max));
    assert_eq!(m.log_odds_at(p(2.5, 0.5, 0.5)), Some(logs.min));
}

#[test]
fn each_cell_is_updated_once_per_scan_and_hit_wins_over_free() {
    let mut m = map(1.0, SensorModel::default());
    let logs = LogOdds::of(&SensorModel::default());
    // The second ray passes through the first ray's end cell; both pass through (1, 0, 0).
    m.insert_scan(p(0.5, 0.5, 0.5), &[p(3.5, 0.5, 0.5), p(6.5, 0.5, 0.5)])
        .expect("scan");
    assert_eq!(m.log_odds_at(p(3.5, 0.5, 0.5)), Some(logs.hit));
    assert_eq!(m.log_odds_at(p(1.5, 0.5, 0.5)), Some(logs.miss));
    assert_eq!(m.log_odds_at(p(6.5, 0.5, 0.5)), Some(logs.hit));
}

#[test]
fn points_beyond_the_range_clear_up_to_it_and_occupy_nothing() {
    let model = SensorModel {
        max_range_m: Some(3.0),
        ..SensorModel::default()
    };
    let mut m = map(1.0, model);
    m.insert_scan(p(0.5, 0.5, 0.5), &[p(8.5, 0.5, 0.5)])
        .expect("scan");
    assert_eq!(m.state_at(p(2.5, 0.5, 0.5)), CellState::Free);
    // The range ends at x = 3.5, in cell 3, which like any end cell is not cleared.
    assert_eq!(m.state_at(p(3.5, 0.5, 0.5)), CellState::Unknown);
    assert_eq!(m.state_at(p(8.5, 0.5, 0.5)), CellState::Unknown);
    assert_eq!(m.observed_cells(), 3);
}

#[test]
fn rays_leaving_the_map_are_clipped_and_points_outside_mark_nothing() {
    let mut m = map(1.0, SensorModel::default());
    m.insert_scan(p(-30.0, 0.5, 0.5), &[p(30.0, 0.5, 0.5)])
        .expect("scan");
    assert_eq!(m.observed_cells(), 20);
    assert!(
        m.to_voxel_grid(UnknownSpace::Free)
            .expect("grid")
            .occupied_count()
            == 0
    );
}

#[test]
fn a_kilometre_map_grows_with_what_it_sees() {
    // 2 km × 2 km × 200 m at 0.5 m: 6.4 G cells.
    let mut m = OccupancyMap::new(
        p(0.0, 0.0, 0.0),
        p(2000.0, 2000.0, 200.0),
        0.5,
        SensorModel {
            max_range_m: Some(30.0),
            ..SensorModel::default()
        },
    )
    .expect("map");
    let empty = m.memory_bytes();
    assert!(empty < 8 << 20, "{empty} bytes before any scan");
    // A corridor: scans every 20 m along y = 1000, rays in a fan around the flight line.
    for s in 0..50 {
        let origin = p(20.0 * s as f64 + 5.0, 1000.0, 50.0);
        let points: Vec<_> = (0..360)
            .map(|a| {
                let t = f64::from(a).to_radians();
                origin + nalgebra::Vector3::new(t.cos() * 25.0, t.sin() * 25.0, -10.0)
            })
            .collect();
        m.insert_scan(origin, &points).expect("scan");
    }
    let seen = m.observed_cells();
    assert!(seen > 100_000, "{seen}");
    let bytes = m.memory_bytes();
    assert!(bytes < 64 << 20, "{bytes} bytes for {seen} cells");
    // The whole map is too big to snapshot and says so before allocating; a box of it is not.
    let err = m.to_voxel_grid(UnknownSpace::Occupied).unwrap_err();
    assert!(matches!(err, GridError::TooManyCells { .. }), "{err}");
    let (first, dims) = m.observed_box().expect("seen");
    let grid = m
        .to_voxel_grid_in(first, dims, UnknownSpace::Occupied)
        .expect("box");
    assert!(grid.occupied_count() < grid.cell_count());
}

#[test]
fn absurd_maps_are_refused_before_allocating() {
    let err = OccupancyMap::new(
        p(0.0, 0.0, 0.0),
        p(1e6, 1e6, 1e4),
        0.01,
        SensorModel::default(),
    )
    .unwrap_err();
    assert!(matches!(err, GridError::TooManyCells { .. }), "{err}");
    let err = OccupancyMap::new(
        p(0.0, 0.0, 0.0),
        p(1.0, 1.0, 0.0),
        0.1,
        SensorModel::default(),
    )
    .unwrap_err();
    assert!(matches!(err, GridError::InvalidBox { .. }), "{err}");
}

#[test]
fn bad_settings_and_inputs_are_typed_errors() {
    for (model, name) in [
        (
            SensorModel {
                prob_hit: 1.0,
                ..SensorModel::default()
            },
            "prob_hit",
        ),
        (
            SensorModel {
                prob_miss: 0.6,
                ..SensorModel::default()
            },
            "prob_miss",
        ),
        (
            SensorModel {
                clamp_min: 0.6,
                ..SensorModel::default()
            },
            "threshold",
        ),
        (
            SensorModel {
                max_range_m: Some(-1.0),
                ..SensorModel::default()
            },
            "max_range_m",
        ),
        (
            SensorModel {
                decay_per_s: f64::NAN,
                ..SensorModel::default()
            },
            "decay_per_s",
        ),
    ] {
        let err = model.validate().unwrap_err();
        assert!(
            matches!(err, GridError::InvalidSensorModel { name: n, .. } if n == name),
            "{err}"
        );
    }
    let mut m = map(1.0, SensorModel::default());
    let err = m
        .insert_scan(p(0.0, 0.0, 0.0), &[p(1.0, 1.0, 1.0), p(f64::NAN, 0.0, 0.0)])
        .unwrap_err();
    assert!(
        matches!(err, GridError::NonFiniteSample { index: 1, .. }),
        "{err}"
    );
    assert_eq!(m.observed_cells(), 0, "nothing is updated on error");
    m.insert_scan_at(5.0, p(0.0, 0.0, 0.0), &[]).expect("scan");
    let err = m.insert_scan_at(4.0, p(0.0, 0.0, 0.0), &[]).unwrap_err();
    assert!(
        matches!(err, GridError::InvalidSensorModel { name: "time_s", .. }),
        "{err}"
    );
}

#[test]
fn decay_fades_occupied_cells_to_unknown_at_the_stated_rate() {
    let model = SensorModel {
        decay_per_s: 0.5,
        ..SensorModel::default()
    };
    let logs = LogOdds::of(&model);
    let mut m = map(1.0, model);
    let (origin, wall) = (p(0.5, 0.5, 0.5), p(4.5, 0.5, 0.5));
    m.insert_scan_at(0.0, origin, &[wall]).expect("scan");
    m.insert_scan_at(1.0, origin, &[p(0.5, 3.5, 0.5)])
        .expect("scan");
    // One second later the hit has lost 0.5 of log-odds; the free cells have not decayed.
    assert_relative_eq!(
        m.log_odds_at(wall).expect("known"),
        logs.hit - 0.5,
        epsilon = 1e-6
    );
    assert_eq!(m.log_odds_at(p(2.5, 0.5, 0.5)), Some(logs.miss));
    // After hit / 0.5 s in all, it reaches the threshold and is forgotten, not freed.
    m.insert_scan_at(1.0 + f64::from(logs.hit) / 0.5, origin, &[])
        .expect("scan");
    assert_eq!(m.state_at(wall), CellState::Unknown);
    assert_eq!(m.observed_cells(), 3 + 3);
    // A new hit starts from 0 again.
    m.insert_scan_at(10.0, origin, &[wall]).expect("scan");
    assert_eq!(m.log_odds_at(wall), Some(logs.hit));
}

#[test]
fn snapshots_follow_the_unknown_policy() {
    let mut m = map(1.0, SensorModel::default());
    m.insert_scan(p(0.5, 0.5, 0.5), &[p(5.5, 0.5, 0.5)])
        .expect("scan");
    let free = m.to_voxel_grid(UnknownSpace::Free).expect("grid");
    let blocked = m.to_voxel_grid(UnknownSpace::Occupied).expect("grid");
    assert_eq!(free.occupied_count(), 1);
    assert_eq!(blocked.occupied_count(), blocked.cell_count() - 5);
    let c = free.world_to_cell(p(5.5, 0.5, 0.5)).expect("in");
    assert!(free.is_occupied(c) && blocked.is_occupied(c));
}

#[test]
fn a_snapshot_of_any_box_holds_exactly_the_occupied_cells() {
    use rand::{RngExt, SeedableRng};
    // Scans from a few origins onto random points, many ending inside the map: blocks partly
    // known, partly occupied, and boxes cutting them anywhere.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut m = map(0.25, SensorModel::default());
    for _ in 0..6 {
        let origin = p(
            rng.random_range(-9.0..9.0),
            rng.random_range(-9.0..9.0),
            0.1,
        );
        let points: Vec<_> = (0..400)
            .map(|_| {
                p(
                    rng.random_range(-12.0..12.0),
                    rng.random_range(-12.0..12.0),
                    rng.random_range(-5.0..5.0),
                )
            })
            .collect();
        m.insert_scan(origin, &points).expect("scan");
    }
    let dims = m.dims();
    let whole = m.to_voxel_grid(UnknownSpace::Free).expect("grid");
    assert!(whole.occupied_count() > 100, "{}", whole.occupied_count());
    for _ in 0..40 {
        let first = [0, 1, 2].map(|a| rng.random_range(0..dims[a]));
        let size = [0, 1, 2].map(|a| rng.random_range(1..=dims[a] - first[a]));
        let first = GridIndex::from(first);
        let snap = m
            .to_voxel_grid_in(first, size, UnknownSpace::Free)
            .expect("box");
        for flat in 0..snap.cell_count() {
            let local = snap.cell_of_flat(flat).to_array();
            let cell = GridIndex::from([0, 1, 2].map(|a| local[a] + first.to_array()[a]));
            assert_eq!(
                snap.is_occupied_flat(flat),
                m.state(cell) == CellState::Occupied,
                "cell {cell:?} of the box from {first:?}, {size:?}"
            );
        }
    }
}

#[cfg(feature = "octomap")]
#[test]
fn octomap_files_round_trip_the_three_states() {
    let mut m = map(0.5, SensorModel::default());
    let origin = p(0.25, 0.25, 0.25);
    let points: Vec<_> = (0..40)
        .map(|a| {
            let t = f64::from(a) * 0.157;
            origin + nalgebra::Vector3::new(t.cos() * 6.0, t.sin() * 6.0, 1.5)
        })
        .collect();
    m.insert_scan(origin, &points).expect("scan");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("scan.bt");
    m.save_octomap(&path).expect("save");
    let back = OccupancyMap::from_octomap(&path, SensorModel::default()).expect("load");
    assert_eq!(back.observed_cells(), m.observed_cells());
    let (first, dims) = m.observed_box().expect("seen");
    let f = first.to_array();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let c = GridIndex::new(f[0] + i, f[1] + j, f[2] + k);
                let centre = m.origin()
                    + (nalgebra::Vector3::from(c.to_array().map(f64::from)).add_scalar(0.5)) * 0.5;
                assert_eq!(back.state_at(centre), m.state(c), "cell {c}");
            }
        }
    }
    let err = OccupancyMap::from_octomap(dir.path().join("missing.bt"), SensorModel::default())
        .unwrap_err();
    assert!(matches!(err, GridError::Io { .. }), "{err}");
}

#[test]
fn a_scan_from_beyond_the_cell_range_is_refused_without_updating() {
    let mut map = OccupancyMap::new(
        Point3::origin(),
        Point3::new(4.0, 4.0, 4.0),
        0.1,
        SensorModel::default(),
    )
    .unwrap();
    let far = Point3::new(1e308, 1e308, 1e308);
    let err = map
        .insert_scan(far, &[Point3::new(1.0, 1.0, 1.0)])
        .unwrap_err();
    assert!(
        matches!(err, GridError::NonFinitePoint { .. }),
        "got {err:?}"
    );
    let err = map
        .insert_scan(
            Point3::new(1.0, 1.0, 1.0),
            &[Point3::new(2.0, 2.0, 2.0), far],
        )
        .unwrap_err();
    assert!(
        matches!(err, GridError::NonFinitePoint { .. }),
        "got {err:?}"
    );
    assert_eq!(map.observed_cells(), 0);
}

#[test]
fn bounds_whose_cell_coordinates_overflow_are_refused() {
    let err = OccupancyMap::new(
        Point3::new(1e10, 1e10, 1e10),
        Point3::new(2e10, 2e10, 2e10),
        1e-300,
        SensorModel::default(),
    )
    .unwrap_err();
    assert!(
        matches!(err, GridError::NonFinitePoint { .. }),
        "got {err:?}"
    );
}

/// Every known cell's log-odds, in cell order.
fn cells_of(m: &OccupancyMap) -> Vec<(GridIndex, f32)> {
    let mut cells = Vec::new();
    m.for_each_observed(|c, _| cells.push((c, m.log_odds(c).expect("observed"))));
    cells.sort_by_key(|(c, _)| c.to_array());
    cells
}

#[test]
fn box_marks_walked_in_parts_update_the_cells_the_block_marks_do() {
    use rand::{RngExt, SeedableRng};
    // Scans of 6000 rays (walked in parts on the thread pool) from inside and from outside the
    // map, with returns inside, beyond the range, on cell faces and outside the map.
    let model = SensorModel {
        max_range_m: Some(9.0),
        ..SensorModel::default()
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut by_box = map(0.5, model);
    let mut by_blocks = map(0.5, model);
    for (scan, origin) in [p(0.3, -1.2, 0.7), p(2.0, 3.0, -1.0), p(-14.0, 0.2, 0.1)]
        .into_iter()
        .enumerate()
    {
        let points: Vec<Point3<f64>> = (0..6000)
            .map(|i| {
                let q = p(
                    rng.random_range(-13.0..13.0),
                    rng.random_range(-13.0..13.0),
                    rng.random_range(-6.0..6.0),
                );
                if i % 7 == 0 { q.map(f64::round) } else { q }
            })
            .collect();
        let t = scan as f64;
        by_box.insert_scan_at(t, origin, &points).expect("scan");
        assert_eq!(by_box.marks.len(), rayon::current_num_threads().clamp(1, 3));
        let start = by_blocks.to_cell_units(origin);
        by_blocks.now_s = t;
        for &q in &points {
            by_blocks.mark_ray(origin, start, q);
        }
        by_blocks.store.apply_marks(&by_blocks.logs, 0.0, t);
        assert_eq!(by_box.observed_cells(), by_blocks.observed_cells());
        assert_eq!(cells_of(&by_box), cells_of(&by_blocks));
    }
}
