use super::*;
use crate::{Algorithm, Connectivity, Heuristic};
use nalgebra::Point3;
use proptest::prelude::*;
use rand::SeedableRng;

/// A seeded grid of pillars and slabs, about `p` of the cells occupied.
fn random_grid(dims: [u32; 3], p: f64, seed: u64) -> VoxelGrid {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n = (dims[0] * dims[1] * dims[2]) as usize;
    let occ: Vec<bool> = (0..n).map(|_| rng.random_bool(p)).collect();
    VoxelGrid::from_occupancy(dims, 0.5, Point3::new(-3.0, 1.0, 0.0), &occ).unwrap()
}

/// The configurations whose layers differ: A* (components only), JPS (layouts too) and
/// Density-A* (density read from the grid), under both corner rules.
fn configs() -> Vec<PlannerConfig> {
    let mut out = Vec::new();
    for corner_cutting in [false, true] {
        let base = PlannerConfig::default().with_corner_cutting(corner_cutting);
        out.push(
            base.with_algorithm(Algorithm::AStar)
                .with_heuristic(Heuristic::Octile),
        );
        out.push(base.with_algorithm(Algorithm::Jps));
        out.push(PlannerConfig {
            corner_cutting,
            ..PlannerConfig::density_cost()
        });
        out.push(PlannerConfig {
            corner_cutting,
            ..PlannerConfig::paper_density()
        });
    }
    out.push(PlannerConfig::default().with_connectivity(Connectivity::Six));
    out
}

/// Checks every layer of `live` against a planner built from scratch on its raw grid, and the
/// costs of plans between the given cells.
fn assert_matches_fresh(
    live: &mut LivePlanner,
    config: PlannerConfig,
    queries: &[(GridIndex, GridIndex)],
) -> std::result::Result<(), TestCaseError> {
    let inflated = live.raw().inflate(live.radius_m()).unwrap();
    prop_assert_eq!(live.planner().grid(), &inflated);
    let mut fresh = Planner::new(&inflated, config).unwrap();
    let (a, b) = (live.planner().layers(), fresh.layers());
    prop_assert_eq!(&a.0, &b.0, "free-space components");
    prop_assert!(a.1 == b.1, "jump layouts");
    if let Some(density) = live.density() {
        prop_assert_eq!(density, &inflated.density_map(density.outside()));
    }
    for &(s, g) in queries {
        match (live.plan(s, g), fresh.plan(s, g)) {
            (Ok(p), Ok(q)) => {
                prop_assert!(
                    (p.cost - q.cost).abs() <= 1e-9 * q.cost.max(1.0),
                    "{} vs {}",
                    p.cost,
                    q.cost
                );
            }
            (Err(e), Err(f)) => prop_assert_eq!(e.to_string(), f.to_string()),
            (p, q) => prop_assert!(false, "{:?} vs {:?}", p.map(|p| p.cost), q.map(|q| q.cost)),
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// After random sequences of boxes set and cleared, every layer equals the one built from
    /// scratch on the same map, and every plan costs the same.
    #[test]
    fn updates_equal_a_fresh_build(nx in 2u32..24, ny in 2u32..14, nz in 1u32..7,
                                   p in 0.0f64..0.12, seed in any::<u64>(),
                                   radius_cells in 0.0f64..2.5, which in any::<usize>(),
                                   edits in proptest::collection::vec(
                                       (any::<[u32; 6]>(), 0.0f64..1.0, any::<bool>()), 1..6),
                                   queries in proptest::collection::vec(any::<[u32; 6]>(), 3)) {
        let dims = [nx, ny, nz];
        let raw = random_grid(dims, p, seed);
        let configs = configs();
        let config = configs[which % configs.len()];
        let mut live = LivePlanner::new(&raw, radius_cells * 0.5, config).unwrap();
        live.keep_density(OutsideCells::Free);
        let cell = |q: [u32; 3]| GridIndex::from([0, 1, 2].map(|a| q[a] % dims[a]));
        let queries: Vec<_> = queries
            .iter()
            .map(|q| (cell([q[0], q[1], q[2]]), cell([q[3], q[4], q[5]])))
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        for (pick, share, occupied) in edits {
            let lo = [0, 1, 2].map(|a| pick[a] % dims[a]);
            let size = [0, 1, 2].map(|a| 1 + pick[a + 3] % (dims[a] - lo[a]).min(6));
            let cells: Vec<_> = (0..size[2])
                .flat_map(|k| (0..size[1]).flat_map(move |j| (0..size[0]).map(move |i| (i, j, k))))
                .filter(|_| rng.random_bool(share))
                .map(|(i, j, k)| (GridIndex::new(lo[0] + i, lo[1] + j, lo[2] + k), occupied))
                .collect();
            live.update_cells(&cells).unwrap();
            assert_matches_fresh(&mut live, config, &queries)?;
        }
    }
}

#[test]
fn a_cleared_cell_frees_only_what_no_other_obstacle_covers() {
    let mut raw = VoxelGrid::new([9, 3, 1], 1.0, Point3::origin()).unwrap();
    raw.set(GridIndex::new(3, 1, 0), true).unwrap();
    raw.set(GridIndex::new(5, 1, 0), true).unwrap();
    let mut live = LivePlanner::new(&raw, 1.0, PlannerConfig::default()).unwrap();
    assert!(live.planner().grid().is_occupied(GridIndex::new(4, 1, 0)));
    let changed = live
        .update_cells(&[(GridIndex::new(3, 1, 0), false)])
        .unwrap();
    // (4, 1, 0) is still within the zone of (5, 1, 0); (2, 1, 0) is freed.
    assert!(live.planner().grid().is_occupied(GridIndex::new(4, 1, 0)));
    assert!(!live.planner().grid().is_occupied(GridIndex::new(2, 1, 0)));
    assert!(changed.is_some_and(|b| b.contains(GridIndex::new(2, 1, 0))));
    assert_eq!(live.planner().grid(), &live.raw().inflate(1.0).unwrap());
    // Setting what is already set changes nothing.
    assert_eq!(
        live.update_cells(&[(GridIndex::new(5, 1, 0), true)])
            .unwrap(),
        None
    );
}

#[test]
fn patches_off_the_grid_are_refused() {
    let raw = VoxelGrid::new([8, 8, 2], 0.5, Point3::origin()).unwrap();
    let mut live = LivePlanner::new(&raw, 0.5, PlannerConfig::default()).unwrap();
    let shifted = VoxelGrid::new([2, 2, 1], 0.5, Point3::new(0.3, 0.0, 0.0)).unwrap();
    let err = live.update(GridIndex::new(0, 0, 0), &shifted).unwrap_err();
    assert!(matches!(err, PlanError::PatchMismatch { .. }), "{err}");
    let coarse = VoxelGrid::new([2, 2, 1], 1.0, Point3::origin()).unwrap();
    assert!(matches!(
        live.update(GridIndex::new(0, 0, 0), &coarse),
        Err(PlanError::PatchMismatch { .. })
    ));
    let wide = VoxelGrid::new([4, 2, 1], 0.5, Point3::new(3.0, 0.0, 0.0)).unwrap();
    assert!(matches!(
        live.update(GridIndex::new(6, 0, 0), &wide),
        Err(PlanError::Grid(_))
    ));
    assert!(matches!(
        live.update_cells(&[(GridIndex::new(8, 0, 0), true)]),
        Err(PlanError::Grid(_))
    ));
}

#[test]
fn occupancy_map_boxes_update_the_map() {
    use dastar_grid::occupancy::SensorModel;
    let mut map = OccupancyMap::new(
        Point3::origin(),
        Point3::new(20.0, 10.0, 4.0),
        1.0,
        SensorModel::default(),
    )
    .unwrap();
    let raw = map.to_voxel_grid(UnknownSpace::Free).unwrap();
    let mut live = LivePlanner::new(&raw, 0.5, PlannerConfig::default()).unwrap();
    let hits: Vec<_> = (0..10)
        .map(|j| Point3::new(12.5, f64::from(j) + 0.5, 1.5))
        .collect();
    map.insert_scan(Point3::new(2.5, 5.5, 1.5), &hits).unwrap();
    let (first, dims) = map.observed_box().unwrap();
    live.update_from_map(&map, UnknownSpace::Free, CellBox::new(first, dims))
        .unwrap();
    let snapshot = map.to_voxel_grid(UnknownSpace::Free).unwrap();
    assert_eq!(live.raw(), &snapshot);
    assert_eq!(live.planner().grid(), &snapshot.inflate(0.5).unwrap());
}
