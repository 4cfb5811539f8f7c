use super::*;
use crate::moves::{Neighbourhood, moves};
use dastar_grid::CellBox;
use nalgebra::Point3;
use proptest::prelude::*;
use std::collections::VecDeque;

/// Components by breadth-first search with the planner's own move rule.
fn flood(grid: &VoxelGrid, max_axes: u32, corner_cutting: bool) -> Vec<Option<u32>> {
    let mv = moves(max_axes, corner_cutting, 1.0);
    let mut label = vec![None; grid.cell_count()];
    let mut next = 0;
    for seed in 0..grid.cell_count() {
        if grid.is_occupied_flat(seed) || label[seed].is_some() {
            continue;
        }
        label[seed] = Some(next);
        let mut queue = VecDeque::from([seed]);
        while let Some(f) = queue.pop_front() {
            let c = grid.cell_of_flat(f);
            let hood = Neighbourhood::read(grid, c.to_array());
            for m in &mv {
                if hood.occupied & m.required != 0 {
                    continue;
                }
                let n = GridIndex::new(
                    (c.i as i32 + m.delta[0]) as u32,
                    (c.j as i32 + m.delta[1]) as u32,
                    (c.k as i32 + m.delta[2]) as u32,
                );
                let nf = grid.flat_index_unchecked(n);
                if label[nf].is_none() {
                    label[nf] = Some(next);
                    queue.push_back(nf);
                }
            }
        }
        next += 1;
    }
    label
}

proptest! {
    #[test]
    fn components_match_a_flood_fill(nx in 1u32..8, ny in 1u32..8, nz in 1u32..8,
                                     occ in proptest::collection::vec(prop::bool::weighted(0.45), 512),
                                     max_axes in 1u32..=3, corner_cutting in any::<bool>()) {
        let n = (nx * ny * nz) as usize;
        let grid = VoxelGrid::from_occupancy([nx, ny, nz], 1.0, Point3::origin(), &occ[..n]).unwrap();
        let reach = Reachability::new(&grid, max_axes, corner_cutting);
        let truth = flood(&grid, max_axes, corner_cutting);
        for a in 0..n {
            let ca = reach.component(grid.cell_of_flat(a));
            prop_assert_eq!(ca.is_some(), truth[a].is_some());
            for b in 0..n {
                if truth[a].is_some() && truth[b].is_some() {
                    let cb = reach.component(grid.cell_of_flat(b));
                    prop_assert_eq!(ca == cb, truth[a] == truth[b], "cells {} and {}", a, b);
                }
            }
        }
    }
}

/// A grid with about `p` of its cells occupied, from a seed.
fn random_grid(dims: [u32; 3], p: f64, seed: u64) -> VoxelGrid {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n = (dims[0] * dims[1] * dims[2]) as usize;
    let occ: Vec<bool> = (0..n).map(|_| rng.random_bool(p)).collect();
    VoxelGrid::from_occupancy(dims, 1.0, Point3::origin(), &occ).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// After random boxes of cells are set or cleared, the updated labelling equals a fresh one
    /// run for run and label for label.
    #[test]
    fn updates_equal_a_fresh_labelling(nx in 1u32..12, ny in 1u32..9, nz in 1u32..8,
                                       p in 0.0f64..0.6, seed in any::<u64>(),
                                       max_axes in 1u32..=3, corner_cutting in any::<bool>(),
                                       edits in proptest::collection::vec(
                                           (any::<[u32; 6]>(), 0.0f64..1.0, any::<bool>()), 1..8)) {
        let mut grid = random_grid([nx, ny, nz], p, seed);
        let mut reach = Reachability::new(&grid, max_axes, corner_cutting);
        let dims = grid.dims();
        for (n, (pick, share, occupied)) in edits.into_iter().enumerate() {
            let lo = [0, 1, 2].map(|a| pick[a] % dims[a]);
            let size = [0, 1, 2].map(|a| 1 + pick[a + 3] % (dims[a] - lo[a]).min(3));
            let bx = CellBox::new(GridIndex::from(lo), size);
            let fill = random_grid(size, share, seed ^ n as u64);
            for f in 0..fill.cell_count() {
                if fill.is_occupied_flat(f) {
                    let c = fill.cell_of_flat(f);
                    let g = GridIndex::new(c.i + lo[0], c.j + lo[1], c.k + lo[2]);
                    grid.set(g, occupied).unwrap();
                }
            }
            reach.update(&grid, bx);
            let fresh = Reachability::new(&grid, max_axes, corner_cutting);
            prop_assert_eq!(reach.canonical(), fresh.canonical(), "after edit {}", n);
        }
        // The labels still say what a flood fill says.
        let truth = flood(&grid, max_axes, corner_cutting);
        for (a, t) in truth.iter().enumerate() {
            prop_assert_eq!(reach.component(grid.cell_of_flat(a)).is_some(), t.is_some());
        }
    }
}

#[test]
fn labels_are_the_smallest_flat_index_of_the_component() {
    // Two pockets split by a wall at x = 2: labels 0 and 3 (the first free cells).
    let mut grid = VoxelGrid::new([5, 2, 1], 1.0, Point3::origin()).unwrap();
    grid.set(GridIndex::new(2, 0, 0), true).unwrap();
    grid.set(GridIndex::new(2, 1, 0), true).unwrap();
    let mut reach = Reachability::new(&grid, 1, false);
    assert_eq!(reach.component(GridIndex::new(1, 1, 0)), Some(0));
    assert_eq!(reach.component(GridIndex::new(4, 1, 0)), Some(3));
    // Opening the wall merges them under the smaller label; closing the corner cell (0, 0, 0)
    // moves the label to the next free cell.
    grid.set(GridIndex::new(2, 1, 0), false).unwrap();
    grid.set(GridIndex::new(0, 0, 0), true).unwrap();
    reach.update(&grid, CellBox::new(GridIndex::new(0, 0, 0), [3, 2, 1]));
    assert_eq!(reach.component(GridIndex::new(4, 0, 0)), Some(1));
    assert_eq!(
        reach.canonical(),
        Reachability::new(&grid, 1, false).canonical()
    );
}

#[test]
fn many_updates_compact_the_pool_and_stay_equal() {
    let mut grid = random_grid([40, 12, 6], 0.3, 11);
    let mut reach = Reachability::new(&grid, 3, true);
    for n in 0..400u32 {
        let cell = GridIndex::new(n * 7 % 40, n * 5 % 12, n % 6);
        let was = grid.is_occupied(cell);
        grid.set(cell, !was).unwrap();
        reach.update(&grid, CellBox::new(cell, [1, 1, 1]));
    }
    assert!(reach.runs.len() <= 2 * reach.live_runs + 1024);
    assert_eq!(
        reach.canonical(),
        Reachability::new(&grid, 3, true).canonical()
    );
}

#[test]
fn a_lost_smallest_cell_passes_the_label_to_the_next_cell_outside_the_change() {
    // One corridor: (0, 0, 0) up to layer 1, along y to j = 6, down to (0, 6, 0). Closing the
    // first cell leaves (0, 6, 0) (flat 18) as the smallest, outside the rows next to the change.
    let mut grid = VoxelGrid::new([3, 8, 2], 1.0, Point3::origin()).unwrap();
    grid.fill_flat_range(0, grid.cell_count(), true);
    let mut free = vec![GridIndex::new(0, 0, 0), GridIndex::new(0, 6, 0)];
    free.extend((0..7).map(|j| GridIndex::new(0, j, 1)));
    for c in free {
        grid.set(c, false).unwrap();
    }
    let mut reach = Reachability::new(&grid, 1, false);
    assert_eq!(reach.component(GridIndex::new(0, 6, 0)), Some(0));
    grid.set(GridIndex::new(0, 0, 0), true).unwrap();
    reach.update(&grid, CellBox::new(GridIndex::new(0, 0, 0), [1, 1, 1]));
    assert_eq!(reach.component(GridIndex::new(0, 3, 1)), Some(18));
    assert_eq!(
        reach.canonical(),
        Reachability::new(&grid, 1, false).canonical()
    );
}
