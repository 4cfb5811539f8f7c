//! Planning with a penalty layer: costs against a plain Dijkstra, detours, and the rules on
//! jump point search and the layer's shape.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use approx::assert_relative_eq;
use dastar_grid::{GridIndex, VoxelGrid};
use nalgebra::Point3;
use proptest::prelude::*;

use super::tests::legal;
use crate::{
    Algorithm, Heuristic, PenaltyLayer, PlanError, PlannedPath, Planner, PlannerConfig,
    SimplifyConfig, segment_is_free, simplify, simplify_with_penalty,
};

/// Dijkstra over the legal steps, a step of length `L` between `a` and `b` costing
/// `L · (1 + w · (p(a) + p(b)) / 2)`, written from that definition.
fn dijkstra(
    grid: &VoxelGrid,
    zone: &VoxelGrid,
    w: f64,
    s: GridIndex,
    g: GridIndex,
    cfg: &PlannerConfig,
) -> Option<f64> {
    let mut dist = vec![f64::INFINITY; grid.cell_count()];
    let mut heap = BinaryHeap::new();
    dist[grid.flat_index(s)?] = 0.0;
    heap.push((Reverse(0u64), grid.flat_index(s)?));
    while let Some((Reverse(bits), f)) = heap.pop() {
        let d = f64::from_bits(bits);
        if d > dist[f] {
            continue;
        }
        let c = grid.cell_of_flat(f);
        if c == g {
            return Some(d);
        }
        for step in (0..27).map(|n| [n % 3 - 1, n / 3 % 3 - 1, n / 9 - 1]) {
            if !legal(grid, c, step, cfg) {
                continue;
            }
            let n = GridIndex::new(
                (c.i as i32 + step[0]) as u32,
                (c.j as i32 + step[1]) as u32,
                (c.k as i32 + step[2]) as u32,
            );
            let Some(nf) = grid.flat_index(n) else {
                continue;
            };
            let axes = step.iter().filter(|&&v| v != 0).count() as f64;
            let length = axes.sqrt() * grid.resolution_m();
            let inside = f64::from(u8::from(zone.is_occupied(c)) + u8::from(zone.is_occupied(n)));
            let cost = length * (1.0 + w * inside / 2.0);
            if d + cost < dist[nf] {
                dist[nf] = d + cost;
                heap.push((Reverse((d + cost).to_bits()), nf));
            }
        }
    }
    None
}

/// A 30 × 15 × 1 grid at 1 m, free, with a penalised block (i 10..20, j 3..12) across the line
/// from (0, 7) to (29, 7): going around adds a little under 8 m to the 29 m route, and the
/// block is 10 m deep along it.
fn block() -> (VoxelGrid, VoxelGrid, GridIndex, GridIndex) {
    let grid = VoxelGrid::new([30, 15, 1], 1.0, Point3::origin()).unwrap();
    let mut zone = grid.empty_like();
    for i in 10..20 {
        for j in 3..12 {
            zone.set(GridIndex::new(i, j, 0), true).unwrap();
        }
    }
    (
        grid,
        zone,
        GridIndex::new(0, 7, 0),
        GridIndex::new(29, 7, 0),
    )
}

fn penalised(grid: &VoxelGrid, zone: &VoxelGrid, w: f64, cfg: PlannerConfig) -> Planner {
    Planner::with_penalty(grid, cfg, PenaltyLayer::new(zone.clone(), w).unwrap()).unwrap()
}

fn inside(zone: &VoxelGrid, path: &PlannedPath) -> usize {
    path.cells.iter().filter(|&&c| zone.is_occupied(c)).count()
}

#[test]
fn a_heavy_penalty_goes_around_and_a_zero_one_goes_straight() {
    let (grid, zone, s, g) = block();
    let cfg = PlannerConfig::default();
    let around = penalised(&grid, &zone, 10.0, cfg).plan(s, g).unwrap();
    assert_eq!(inside(&zone, &around), 0, "{:?}", around.cells);
    assert!(around.length_m > 29.0 + 1.0);
    // No penalty is paid around it, so the cost is the length.
    assert_relative_eq!(around.cost, around.length_m, max_relative = 1e-12);

    let mut zero = penalised(&grid, &zone, 0.0, cfg);
    let straight = zero.plan(s, g).unwrap();
    assert!(zero.penalty().is_none(), "a zero weight drops the layer");
    assert_eq!(
        zero.algorithm(),
        Planner::new(&grid, cfg).unwrap().algorithm()
    );
    assert_relative_eq!(straight.cost, 29.0, max_relative = 1e-12);
    assert!(inside(&zone, &straight) > 0);
}

#[test]
fn a_light_penalty_crosses_and_the_cost_includes_it() {
    let (grid, zone, s, g) = block();
    let mut planner = penalised(&grid, &zone, 0.2, PlannerConfig::default());
    let path = planner.plan(s, g).unwrap();
    // Ten cells inside: 0.2 · 10 m is cheaper than the detour.
    assert_eq!(inside(&zone, &path), 10, "{:?}", path.cells);
    let layer = planner.penalty().unwrap();
    assert_relative_eq!(layer.path_penalty_m(&path.cells), 2.0, max_relative = 1e-12);
    assert_relative_eq!(path.cost, path.length_m + 2.0, max_relative = 1e-12);
}

#[test]
fn a_penalised_start_still_plans() {
    let (grid, zone, _, g) = block();
    let s = GridIndex::new(15, 7, 0);
    let path = penalised(&grid, &zone, 10.0, PlannerConfig::default())
        .plan(s, g)
        .unwrap();
    assert_eq!(path.cells.first(), Some(&s));
    // Leaves the block by the nearest side: 4.5 cells of steps inside, at most.
    assert!(inside(&zone, &path) <= 5, "{:?}", path.cells);
}

#[test]
fn jump_point_search_is_refused_and_auto_runs_a_star() {
    let (grid, zone, _, _) = block();
    let jps = PlannerConfig {
        algorithm: Algorithm::Jps,
        ..PlannerConfig::default()
    };
    assert_eq!(
        Planner::new(&grid, jps).unwrap().algorithm(),
        Algorithm::Jps
    );
    let err = Planner::with_penalty(&grid, jps, PenaltyLayer::new(zone.clone(), 1.0).unwrap())
        .unwrap_err();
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
    let auto = PlannerConfig::default();
    assert_eq!(
        Planner::new(&grid, auto).unwrap().algorithm(),
        Algorithm::Jps
    );
    assert_eq!(
        penalised(&grid, &zone, 1.0, auto).algorithm(),
        Algorithm::AStar
    );
    // JPS with a zero weight is the plain JPS planner.
    let plain = Planner::with_penalty(&grid, jps, PenaltyLayer::new(zone, 0.0).unwrap()).unwrap();
    assert_eq!(plain.algorithm(), Algorithm::Jps);
}

#[test]
fn bad_weights_and_layers_of_another_shape_are_refused() {
    let (grid, zone, _, _) = block();
    for w in [-1.0, f64::NAN, f64::INFINITY] {
        let err = PenaltyLayer::new(zone.clone(), w).unwrap_err();
        assert!(
            matches!(
                err,
                PlanError::InvalidConfig {
                    field: "penalty_weight",
                    ..
                }
            ),
            "{err}"
        );
    }
    let other = VoxelGrid::new([30, 14, 1], 1.0, Point3::origin()).unwrap();
    let shifted = VoxelGrid::new([30, 15, 1], 1.0, Point3::new(0.5, 0.0, 0.0)).unwrap();
    for layer in [other, shifted] {
        let err = Planner::with_penalty(
            &grid,
            PlannerConfig::default(),
            PenaltyLayer::new(layer, 1.0).unwrap(),
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                PlanError::InvalidConfig {
                    field: "penalty",
                    ..
                }
            ),
            "{err}"
        );
    }
}

#[test]
fn simplification_keeps_the_detour_out_of_the_layer() {
    let (grid, zone, s, g) = block();
    let path = penalised(&grid, &zone, 10.0, PlannerConfig::default())
        .plan(s, g)
        .unwrap();
    let config = SimplifyConfig::default();
    let layer = PenaltyLayer::new(zone.clone(), 10.0).unwrap();
    let kept = simplify_with_penalty(&path, &grid, &layer, &config).unwrap();
    assert!(kept.len() < path.len());
    // A leg touches the layer only where it is one step of the searched path (a diagonal
    // step past a penalised corner), never as a shortcut.
    for (w, ix) in kept.points.windows(2).zip(kept.source_index.windows(2)) {
        assert!(
            ix[1] == ix[0] + 1 || segment_is_free(&zone, w[0], w[1]),
            "leg {} -> {} enters",
            w[0],
            w[1]
        );
    }
    // Without the layer the shortcuts would cut the detour's corners through the block.
    let plain = simplify(&path, &grid, &config).unwrap();
    assert!(
        plain
            .points
            .windows(2)
            .any(|w| !segment_is_free(&zone, w[0], w[1])),
        "{:?}",
        plain.points
    );
    // A path already inside may shortcut inside.
    let start_inside = penalised(&grid, &zone, 10.0, PlannerConfig::default())
        .plan(GridIndex::new(15, 7, 0), g)
        .unwrap();
    let kept = simplify_with_penalty(&start_inside, &grid, &layer, &config).unwrap();
    assert_eq!(kept.points.first(), start_inside.points.first());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// On random grids and layers, the penalised search finds Dijkstra's cost, and its path's
    /// cost is its length plus its penalty.
    #[test]
    fn costs_match_dijkstra(
        occ in proptest::collection::vec(proptest::bool::weighted(0.2), 8 * 7 * 3),
        pen in proptest::collection::vec(proptest::bool::weighted(0.4), 8 * 7 * 3),
        w in 0.0f64..6.0,
        density in proptest::bool::ANY,
    ) {
        let mut occ = occ;
        let (s, g) = (GridIndex::new(0, 0, 0), GridIndex::new(7, 6, 2));
        occ[0] = false;
        occ[8 * 7 * 3 - 1] = false;
        let grid = VoxelGrid::from_occupancy([8, 7, 3], 1.0, Point3::origin(), &occ).unwrap();
        let zone = VoxelGrid::from_occupancy([8, 7, 3], 1.0, Point3::origin(), &pen).unwrap();
        let cfg = PlannerConfig {
            heuristic: if density { Heuristic::Octile } else { Heuristic::Euclidean },
            ..PlannerConfig::default()
        };
        let expected = dijkstra(&grid, &zone, w, s, g, &cfg);
        let mut planner = penalised(&grid, &zone, w, cfg);
        match (planner.plan(s, g), expected) {
            (Ok(path), Some(cost)) => {
                prop_assert!((path.cost - cost).abs() <= 1e-9 * cost.max(1.0), "{} vs {cost}", path.cost);
                let penalty = PenaltyLayer::new(zone.clone(), w).unwrap().path_penalty_m(&path.cells);
                prop_assert!((path.cost - path.length_m - penalty).abs() <= 1e-9 * cost.max(1.0));
            }
            (Err(PlanError::Unreachable { .. }), None) => {}
            (other, expected) => prop_assert!(false, "{other:?} vs {expected:?}"),
        }
    }
}
