use std::cmp::Reverse;
use std::collections::BinaryHeap;

use approx::assert_relative_eq;
use dastar_grid::{GridIndex, VoxelGrid};
use nalgebra::Point3;
use proptest::prelude::*;

use crate::{
    Algorithm, Connectivity, Endpoint, Heuristic, PenaltyPlacement, PlanError, Planner,
    PlannerConfig,
};

/// Whether a step from `a` by `d` is legal, written from the rule's definition rather than from
/// the planner's tables.
pub(super) fn legal(grid: &VoxelGrid, a: GridIndex, d: [i32; 3], cfg: &PlannerConfig) -> bool {
    let axes = d.iter().filter(|&&v| v != 0).count() as u32;
    if axes == 0 {
        return false;
    }
    let max_axes = match cfg.connectivity {
        Connectivity::Six => 1,
        Connectivity::Eighteen => 2,
        Connectivity::TwentySix => 3,
    };
    if axes > max_axes {
        return false;
    }
    let at = |x: [i32; 3]| -> bool {
        let c = [
            a.i as i64 + x[0] as i64,
            a.j as i64 + x[1] as i64,
            a.k as i64 + x[2] as i64,
        ];
        c.iter().any(|&v| v < 0)
            || grid.is_occupied(GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
    };
    if cfg.corner_cutting {
        return !at(d);
    }
    for x in [0, d[0]] {
        for y in [0, d[1]] {
            for z in [0, d[2]] {
                if (x, y, z) != (0, 0, 0) && at([x, y, z]) {
                    return false;
                }
            }
        }
    }
    true
}

fn d_obs(grid: &VoxelGrid, c: GridIndex) -> f64 {
    f64::from(
        grid.neighbour_occupied_count(c, dastar_grid::OutsideCells::Free)
            .unwrap(),
    ) / 26.0
}

/// Plain Dijkstra with the same step costs (penalised when the config charges penalties on edges).
fn dijkstra(grid: &VoxelGrid, s: GridIndex, g: GridIndex, cfg: &PlannerConfig) -> Option<f64> {
    let res = grid.resolution_m();
    let edge = cfg.heuristic == Heuristic::Density && cfg.penalty == PenaltyPlacement::EdgeCost;
    let mut dist = vec![f64::INFINITY; grid.cell_count()];
    let mut heap = BinaryHeap::new();
    let si = grid.flat_index(s)?;
    dist[si] = 0.0;
    heap.push((Reverse(ordered(0.0)), si));
    while let Some((Reverse(d), f)) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[f] {
            continue;
        }
        let c = grid.cell_of_flat(f);
        if c == g {
            return Some(d);
        }
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let step = [dx, dy, dz];
                    if !legal(grid, c, step, cfg) {
                        continue;
                    }
                    let n = GridIndex::new(
                        (c.i as i32 + dx) as u32,
                        (c.j as i32 + dy) as u32,
                        (c.k as i32 + dz) as u32,
                    );
                    let Some(nf) = grid.flat_index(n) else {
                        continue;
                    };
                    let axes = step.iter().filter(|&&v| v != 0).count() as f64;
                    let mut cost = axes.sqrt() * res;
                    if edge {
                        cost += cfg.w_alt * f64::from(dz.unsigned_abs()) * res
                            + cfg.w_obs * d_obs(grid, n);
                    }
                    if d + cost < dist[nf] {
                        dist[nf] = d + cost;
                        heap.push((Reverse(ordered(d + cost)), nf));
                    }
                }
            }
        }
    }
    None
}

fn ordered(x: f64) -> u64 {
    x.to_bits() // non-negative floats order like their bits
}

fn random_grid(dims: [u32; 3], occ: &[bool], res: f64) -> VoxelGrid {
    let n = dims.iter().product::<u32>() as usize;
    VoxelGrid::from_occupancy(dims, res, Point3::new(-3.0, 1.0, 2.0), &occ[..n]).unwrap()
}

/// Checks every step of a returned path is legal and the reported numbers add up.
fn check_path(grid: &VoxelGrid, path: &crate::PlannedPath, cfg: &PlannerConfig) {
    for w in path.cells.windows(2) {
        let d = [
            w[1].i as i32 - w[0].i as i32,
            w[1].j as i32 - w[0].j as i32,
            w[1].k as i32 - w[0].k as i32,
        ];
        assert!(
            legal(grid, w[0], d, cfg),
            "illegal step {} -> {}",
            w[0],
            w[1]
        );
    }
    let length: f64 = path.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    assert_relative_eq!(length, path.length_m, max_relative = 1e-9, epsilon = 1e-12);
    for (c, (p, d)) in path.cells.iter().zip(path.points.iter().zip(&path.d_obs)) {
        assert_eq!(grid.world_to_cell(*p).unwrap(), *c);
        assert_relative_eq!(*d, d_obs(grid, *c));
    }
}

fn configs() -> Vec<PlannerConfig> {
    let mut out = Vec::new();
    for connectivity in [
        Connectivity::Six,
        Connectivity::Eighteen,
        Connectivity::TwentySix,
    ] {
        for corner_cutting in [false, true] {
            for heuristic in [
                Heuristic::Euclidean,
                Heuristic::Manhattan,
                Heuristic::Chebyshev,
                Heuristic::Octile,
            ] {
                let cfg = PlannerConfig {
                    connectivity,
                    corner_cutting,
                    heuristic,
                    algorithm: Algorithm::AStar,
                    ..PlannerConfig::default()
                };
                out.push(cfg);
                // Jump point search wherever it accepts the configuration.
                if cfg.jps_applies() {
                    out.push(cfg.with_algorithm(Algorithm::Jps));
                }
            }
            out.push(PlannerConfig {
                connectivity,
                corner_cutting,
                ..PlannerConfig::density_cost()
            });
            out.push(PlannerConfig {
                connectivity,
                corner_cutting,
                ..PlannerConfig::paper_density()
            });
            // Weighted searches: the density-aware default and a greedier octile A*.
            out.push(PlannerConfig {
                connectivity,
                corner_cutting,
                ..PlannerConfig::density_aware()
            });
            out.push(PlannerConfig {
                connectivity,
                corner_cutting,
                weight: 2.0,
                ..PlannerConfig::default()
            });
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Every admissible configuration returns the Dijkstra-optimal cost; every configuration
    /// returns a legal path exactly when one exists.
    #[test]
    fn admissible_configs_are_optimal(nx in 1u32..9, ny in 1u32..9, nz in 1u32..6,
                                      occ in proptest::collection::vec(prop::bool::weighted(0.3), 384),
                                      res in prop_oneof![Just(1.0), 0.1f64..3.0],
                                      a in any::<u32>(), b in any::<u32>()) {
        let grid = random_grid([nx, ny, nz], &occ, res);
        let n = grid.cell_count();
        let (s, g) = (grid.cell_of_flat(a as usize % n), grid.cell_of_flat(b as usize % n));
        for cfg in configs() {
            let mut planner = Planner::new(&grid, cfg).unwrap();
            let result = planner.plan(s, g);
            if grid.is_occupied(s) || grid.is_occupied(g) {
                let is_blocked = matches!(result, Err(PlanError::Blocked { .. }));
                prop_assert!(is_blocked, "{:?}", result);
                continue;
            }
            let truth = dijkstra(&grid, s, g, &cfg);
            match (result, truth) {
                (Ok(path), Some(best)) => {
                    check_path(&grid, &path, &cfg);
                    prop_assert_eq!(path.cells.first(), Some(&s));
                    prop_assert_eq!(path.cells.last(), Some(&g));
                    if cfg.is_admissible() {
                        prop_assert!((path.cost - best).abs() <= 1e-9 * best.max(1.0),
                            "{:?}: cost {} vs optimum {}", cfg, path.cost, best);
                    } else if cfg.is_consistent() {
                        // Weighted A*'s bound (PlannerConfig::weight).
                        prop_assert!(path.cost >= best - 1e-9);
                        prop_assert!(path.cost <= cfg.weight * best + 1e-9 * best.max(1.0),
                            "{:?}: cost {} vs bound {} × {}", cfg, path.cost, cfg.weight, best);
                    } else {
                        prop_assert!(path.cost >= best - 1e-9);
                    }
                }
                (Err(PlanError::Unreachable { .. }), None) => {}
                (r, t) => prop_assert!(false, "{:?}: planner {:?} vs dijkstra {:?}", cfg, r, t),
            }
        }
    }
}

fn open_grid(dims: [u32; 3]) -> VoxelGrid {
    VoxelGrid::new(dims, 1.0, Point3::origin()).unwrap()
}

#[test]
fn successors_follow_the_strict_rule() {
    let mut grid = open_grid([3, 3, 3]);
    grid.set(GridIndex::new(2, 1, 1), true).unwrap();
    let p = Planner::new(&grid, PlannerConfig::default()).unwrap();
    let mut out = Vec::new();
    p.successors(GridIndex::new(1, 1, 1), &mut out);
    // Every step with dx = +1 (1 face, 4 edge, 4 corner) spans a box containing (2, 1, 1).
    assert_eq!(out.len(), 26 - 9);
    assert!(out.iter().all(|(c, _)| c.i <= 1));
    p.successors(GridIndex::new(0, 0, 0), &mut out);
    assert_eq!(
        out.len(),
        7,
        "a map corner has 7 neighbours inside, none near the obstacle"
    );
    p.successors(GridIndex::new(2, 1, 1), &mut out);
    assert!(out.is_empty(), "an occupied cell has no successors");
}

#[test]
fn start_equal_to_goal_is_a_single_node_path() {
    let mut p = Planner::new(&open_grid([4, 4, 4]), PlannerConfig::default()).unwrap();
    let path = p
        .plan(GridIndex::new(1, 2, 3), GridIndex::new(1, 2, 3))
        .unwrap();
    assert_eq!(path.cells, vec![GridIndex::new(1, 2, 3)]);
    assert_relative_eq!(path.cost, 0.0);
    assert_relative_eq!(path.length_m, 0.0);
}

#[test]
fn endpoints_outside_the_grid_are_named() {
    let mut p = Planner::new(&open_grid([4, 4, 4]), PlannerConfig::default()).unwrap();
    let err = p
        .plan(GridIndex::new(4, 0, 0), GridIndex::new(0, 0, 0))
        .unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::OutsideGrid {
                which: Endpoint::Start,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("start cell (4, 0, 0)"), "{err}");
    let err = p
        .plan(GridIndex::new(0, 0, 0), GridIndex::new(0, 9, 0))
        .unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::OutsideGrid {
                which: Endpoint::Goal,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn blocked_endpoints_are_named() {
    let mut grid = open_grid([4, 4, 4]);
    grid.set(GridIndex::new(3, 3, 3), true).unwrap();
    let mut p = Planner::new(&grid, PlannerConfig::default()).unwrap();
    let err = p
        .plan(GridIndex::new(0, 0, 0), GridIndex::new(3, 3, 3))
        .unwrap_err();
    assert!(
        matches!(err, PlanError::Blocked { which: Endpoint::Goal, cell } if cell == GridIndex::new(3, 3, 3))
    );
    assert!(
        err.to_string().contains("goal cell (3, 3, 3) is occupied"),
        "{err}"
    );
    let err = p
        .plan(GridIndex::new(3, 3, 3), GridIndex::new(0, 0, 0))
        .unwrap_err();
    assert!(matches!(
        err,
        PlanError::Blocked {
            which: Endpoint::Start,
            ..
        }
    ));
}

#[test]
fn world_points_must_be_finite_and_inside() {
    let mut p = Planner::new(&open_grid([4, 4, 4]), PlannerConfig::default()).unwrap();
    let ok = p
        .plan_world(Point3::new(0.5, 0.5, 0.5), Point3::new(3.9, 3.9, 3.9))
        .unwrap();
    assert_eq!(ok.cells.last(), Some(&GridIndex::new(3, 3, 3)));
    let err = p
        .plan_world(Point3::new(f64::NAN, 0.5, 0.5), Point3::new(1.0, 1.0, 1.0))
        .unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::BadPoint {
                which: Endpoint::Start,
                ..
            }
        ),
        "{err}"
    );
    let err = p
        .plan_world(Point3::new(0.5, 0.5, 0.5), Point3::new(4.0, 1.0, 1.0))
        .unwrap_err();
    assert!(
        matches!(
            err,
            PlanError::BadPoint {
                which: Endpoint::Goal,
                ..
            }
        ),
        "{err}"
    );
}

/// A sealed box around the goal on a big map: the answer comes from the component labels, with
/// no node expanded.
#[test]
fn unreachable_goal_is_reported_without_searching() {
    let mut grid = open_grid([200, 200, 50]);
    for dz in -1..=1i32 {
        for dy in -1..=1i32 {
            for dx in -1..=1i32 {
                if (dx, dy, dz) != (0, 0, 0) {
                    grid.set(
                        GridIndex::new((100 + dx) as u32, (100 + dy) as u32, (25 + dz) as u32),
                        true,
                    )
                    .unwrap();
                }
            }
        }
    }
    let mut p = Planner::new(
        &grid,
        PlannerConfig {
            max_expansions: Some(1),
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    let err = p
        .plan(GridIndex::new(0, 0, 0), GridIndex::new(100, 100, 25))
        .unwrap_err();
    assert!(matches!(err, PlanError::Unreachable { .. }), "{err}");
}

#[test]
fn expansion_budget_is_enforced() {
    let mut p = Planner::new(
        &open_grid([50, 50, 5]),
        PlannerConfig {
            max_expansions: Some(10),
            algorithm: Algorithm::AStar,
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    let err = p
        .plan(GridIndex::new(0, 0, 0), GridIndex::new(49, 49, 4))
        .unwrap_err();
    assert!(
        matches!(err, PlanError::BudgetExhausted { budget: 10 }),
        "{err}"
    );
    // The planner stays usable after a failed query.
    let ok = p
        .plan(GridIndex::new(0, 0, 0), GridIndex::new(3, 0, 0))
        .unwrap();
    assert_eq!(ok.cells.len(), 4);
    // Jump point search counts its expansions (jump points) against the budget too.
    let mut jps = Planner::new(
        &open_grid([50, 50, 5]),
        PlannerConfig {
            max_expansions: Some(1),
            algorithm: Algorithm::Jps,
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    let err = jps
        .plan(GridIndex::new(0, 0, 0), GridIndex::new(49, 49, 4))
        .unwrap_err();
    assert!(
        matches!(err, PlanError::BudgetExhausted { budget: 1 }),
        "{err}"
    );
}

#[test]
fn invalid_configs_are_refused() {
    let grid = open_grid([2, 2, 2]);
    for cfg in [
        PlannerConfig {
            w_alt: -1.0,
            ..PlannerConfig::default()
        },
        PlannerConfig {
            w_obs: f64::NAN,
            ..PlannerConfig::default()
        },
        PlannerConfig {
            w_alt: f64::INFINITY,
            ..PlannerConfig::default()
        },
        PlannerConfig {
            max_expansions: Some(0),
            ..PlannerConfig::default()
        },
        PlannerConfig {
            weight: 0.9,
            ..PlannerConfig::default()
        },
        PlannerConfig {
            weight: f64::NAN,
            ..PlannerConfig::density_aware()
        },
    ] {
        let err = Planner::new(&grid, cfg).unwrap_err();
        assert!(matches!(err, PlanError::InvalidConfig { .. }), "{err}");
    }
    assert!(Connectivity::from_neighbours(8).is_err());
    assert_eq!(
        Connectivity::from_neighbours(18).unwrap(),
        Connectivity::Eighteen
    );
}

/// Repeated queries reuse the workspace: once warmed up, memory stays put.
#[test]
fn repeated_queries_do_not_grow_memory() {
    let mut grid = open_grid([64, 64, 16]);
    for j in 0..60 {
        for k in 0..16 {
            grid.set(GridIndex::new(32, j, k), true).unwrap();
        }
    }
    let mut p = Planner::new(&grid, PlannerConfig::default()).unwrap();
    let mut path = crate::PlannedPath::default();
    let (s, g) = (GridIndex::new(0, 0, 0), GridIndex::new(63, 0, 15));
    p.plan_into(s, g, &mut path).unwrap();
    let warm = p.memory_bytes();
    let first = path.clone();
    for _ in 0..20 {
        p.plan_into(s, g, &mut path).unwrap();
        assert_eq!(p.memory_bytes(), warm);
    }
    assert_eq!(path.cells, first.cells, "same query, same answer");
}

/// The paper's point (§2.1): the density term steers DA* away from obstacles and the altitude
/// term keeps it low.
#[test]
fn density_heuristic_avoids_dense_regions_and_climbing() {
    // A 40×21×10 map with a tall wall segment in the middle of the straight line.
    let mut grid = open_grid([40, 21, 10]);
    for i in 18..22 {
        for j in 8..13 {
            for k in 0..8 {
                grid.set(GridIndex::new(i, j, k), true).unwrap();
            }
        }
    }
    let (s, g) = (GridIndex::new(2, 10, 1), GridIndex::new(37, 10, 1));
    let plain = Planner::new(
        &grid,
        PlannerConfig::default().with_heuristic(Heuristic::Euclidean),
    )
    .unwrap()
    .plan(s, g)
    .unwrap();
    let dastar = Planner::new(&grid, PlannerConfig::paper_density())
        .unwrap()
        .plan(s, g)
        .unwrap();
    let mean = |p: &crate::PlannedPath| p.d_obs.iter().sum::<f64>() / p.d_obs.len() as f64;
    let climb = |p: &crate::PlannedPath| p.cells.iter().map(|c| c.k).max().unwrap();
    assert!(
        mean(&dastar) <= mean(&plain),
        "DA* {} vs A* {}",
        mean(&dastar),
        mean(&plain)
    );
    assert!(
        climb(&dastar) <= 2,
        "DA* should go round, not over: max k {}",
        climb(&dastar)
    );
    check_path(&grid, &dastar, &PlannerConfig::paper_density());
}

/// A tiny file can declare a map whose search structures would need gigabytes: refused with a
/// typed error before anything is allocated.
#[test]
fn absurd_map_shapes_are_refused_before_allocating() {
    let grid = VoxelGrid::new([1, 65_535, 65_535], 1.0, Point3::origin()).unwrap();
    let err = Planner::new(&grid, PlannerConfig::default()).unwrap_err();
    assert!(matches!(err, PlanError::MapTooLarge { .. }), "{err}");
    assert!(err.to_string().contains("too large to search"), "{err}");
}

/// A grid of random boxes: long open runs and many corners, where jumps matter (the tiny
/// random grids above have neither).
fn boxes_grid(dims: [u32; 3], boxes: &[[u32; 6]]) -> VoxelGrid {
    let mut grid = open_grid(dims);
    for b in boxes {
        let lo = [b[0] % dims[0], b[1] % dims[1], b[2] % dims[2]];
        for k in lo[2]..(lo[2] + 1 + b[5] % 6).min(dims[2]) {
            for j in lo[1]..(lo[1] + 1 + b[4] % 8).min(dims[1]) {
                for i in lo[0]..(lo[0] + 1 + b[3] % 8).min(dims[0]) {
                    grid.set(GridIndex::new(i, j, k), true).unwrap();
                }
            }
        }
    }
    grid
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Jump point search returns the Dijkstra-optimal cost, with a legal cell-by-cell path, for
    /// every configuration it accepts, on maps big enough for long jumps.
    #[test]
    fn jump_point_search_is_optimal_among_boxes(
        nx in 8u32..40, ny in 8u32..30, nz in 2u32..12,
        boxes in proptest::collection::vec(proptest::array::uniform6(any::<u32>()), 0..40),
        a in any::<u32>(), b in any::<u32>()) {
        let grid = boxes_grid([nx, ny, nz], &boxes);
        let n = grid.cell_count();
        let (s, g) = (grid.cell_of_flat(a as usize % n), grid.cell_of_flat(b as usize % n));
        prop_assume!(!grid.is_occupied(s) && !grid.is_occupied(g));
        for cfg in configs().into_iter().filter(|c| c.algorithm == Algorithm::Jps) {
            let mut planner = Planner::new(&grid, cfg).unwrap();
            prop_assert_eq!(planner.algorithm(), Algorithm::Jps);
            let truth = dijkstra(&grid, s, g, &cfg);
            match (planner.plan(s, g), truth) {
                (Ok(path), Some(best)) => {
                    check_path(&grid, &path, &cfg);
                    prop_assert_eq!(path.cells.first(), Some(&s));
                    prop_assert_eq!(path.cells.last(), Some(&g));
                    prop_assert!((path.cost - best).abs() <= 1e-9 * best.max(1.0),
                        "{:?}: cost {} vs optimum {}", cfg, path.cost, best);
                    prop_assert!((path.length_m - best).abs() <= 1e-9 * best.max(1.0));
                }
                (Err(PlanError::Unreachable { .. }), None) => {}
                (r, t) => prop_assert!(false, "{:?}: planner {:?} vs dijkstra {:?}", cfg, r, t),
            }
        }
    }
}

#[test]
fn auto_picks_jump_point_search_only_where_it_is_exact() {
    let grid = open_grid([8, 8, 8]);
    let auto = Planner::new(&grid, PlannerConfig::default()).unwrap();
    assert_eq!(auto.algorithm(), Algorithm::Jps);
    for cfg in [
        PlannerConfig::paper_density(),
        PlannerConfig::density_cost(),
        PlannerConfig::default().with_heuristic(Heuristic::Manhattan),
        PlannerConfig::default().with_algorithm(Algorithm::AStar),
    ] {
        assert_eq!(
            Planner::new(&grid, cfg).unwrap().algorithm(),
            Algorithm::AStar
        );
        let jps = cfg.with_algorithm(Algorithm::Jps);
        if cfg.jps_applies() {
            continue;
        }
        let err = Planner::new(&grid, jps).unwrap_err();
        assert!(
            matches!(
                err,
                PlanError::InvalidConfig {
                    field: "algorithm",
                    ..
                }
            ),
            "{err}"
        );
    }
    let six = PlannerConfig::default()
        .with_connectivity(Connectivity::Six)
        .with_heuristic(Heuristic::Manhattan);
    assert!(
        six.jps_applies(),
        "Manhattan is consistent under 6-connectivity"
    );
}

/// The jump point path visits every cell between its jump points, so a straight open run comes
/// back as all of its cells.
#[test]
fn jump_point_paths_come_back_cell_by_cell() {
    let grid = open_grid([50, 3, 3]);
    let cfg = PlannerConfig::default().with_algorithm(Algorithm::Jps);
    let mut p = Planner::new(&grid, cfg).unwrap();
    let path = p
        .plan(GridIndex::new(0, 1, 1), GridIndex::new(49, 1, 1))
        .unwrap();
    assert_eq!(path.cells.len(), 50);
    assert_eq!(path.rows().len(), 50);
    assert!(path.stats.expanded <= 2, "one jump: {:?}", path.stats);
    assert_relative_eq!(path.cost, 49.0);
}
