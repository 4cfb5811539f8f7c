//! `Planner::plan` on fuzzed small grids, A* and jump point search: never panics, and under every
//! connectivity and corner rule its cost equals that of a plain Dijkstra written here from the
//! documented move rules.
#![no_main]
use std::cmp::Reverse;
use std::collections::BinaryHeap;

use arbitrary::Arbitrary;
use dastar_grid::{GridIndex, VoxelGrid};
use dastar_planner::{Algorithm, Connectivity, Heuristic, PlanError, Planner, PlannerConfig};
use libfuzzer_sys::fuzz_target;
use nalgebra::Point3;

#[derive(Arbitrary, Debug)]
struct Case {
    dims: [u8; 3],
    bits: Vec<u8>,
    start: [u8; 3],
    goal: [u8; 3],
    connectivity: u8,
    corner_cutting: bool,
    heuristic: u8,
    jps: bool,
}

/// Offsets of the moves under `connectivity` (changing at most `max_axes` axes).
fn moves(max_axes: u32) -> Vec<[i32; 3]> {
    let mut out = Vec::new();
    for dz in -1..=1 {
        for dy in -1..=1 {
            for dx in -1..=1 {
                let axes = [dx, dy, dz].iter().filter(|&&d| d != 0).count() as u32;
                if axes >= 1 && axes <= max_axes {
                    out.push([dx, dy, dz]);
                }
            }
        }
    }
    out
}

fn dijkstra(
    grid: &VoxelGrid,
    start: [i32; 3],
    goal: [i32; 3],
    max_axes: u32,
    cut: bool,
) -> Option<f64> {
    let [nx, ny, nz] = grid.dims().map(|d| d as i32);
    let free = |c: [i32; 3]| {
        c.iter().all(|&v| v >= 0)
            && c[0] < nx
            && c[1] < ny
            && c[2] < nz
            && !grid.is_occupied(GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
    };
    let flat = |c: [i32; 3]| (c[0] + nx * (c[1] + ny * c[2])) as usize;
    let mut dist = vec![f64::INFINITY; (nx * ny * nz) as usize];
    let mut heap = BinaryHeap::new();
    dist[flat(start)] = 0.0;
    // Costs are sums of 1, √2, √3: order by the f64 bits (non-negative floats order as integers).
    heap.push(Reverse((0f64.to_bits(), start)));
    let steps = moves(max_axes);
    while let Some(Reverse((bits, c))) = heap.pop() {
        let d = f64::from_bits(bits);
        if d > dist[flat(c)] {
            continue;
        }
        if c == goal {
            return Some(d);
        }
        for m in &steps {
            let n = [c[0] + m[0], c[1] + m[1], c[2] + m[2]];
            if !free(n) {
                continue;
            }
            // Strict rule: every cell of the box the step spans must be free.
            if !cut {
                let mut ok = true;
                for ez in [0, m[2]] {
                    for ey in [0, m[1]] {
                        for ex in [0, m[0]] {
                            ok &= free([c[0] + ex, c[1] + ey, c[2] + ez]);
                        }
                    }
                }
                if !ok {
                    continue;
                }
            }
            let len = f64::from(m.iter().map(|v| v.abs() as u32).sum::<u32>()).sqrt();
            let nd = d + len;
            if nd < dist[flat(n)] {
                dist[flat(n)] = nd;
                heap.push(Reverse((nd.to_bits(), n)));
            }
        }
    }
    None
}

fuzz_target!(|case: Case| {
    let dims = case.dims.map(|d| u32::from(d % 8) + 1);
    let Ok(mut grid) = VoxelGrid::new(dims, 1.0, Point3::origin()) else {
        return;
    };
    let cells = grid.cell_count();
    for flat in 0..cells {
        let byte = case.bits.get(flat / 8).copied().unwrap_or(0);
        // Roughly a third occupied keeps both reachable and blocked cases common.
        if byte >> (flat % 8) & 1 == 1 && (flat * 7 + byte as usize) % 3 != 0 {
            grid.set_flat(flat, true);
        }
    }
    let cell = |c: [u8; 3]| GridIndex::new(u32::from(c[0]), u32::from(c[1]), u32::from(c[2]));
    let (start, goal) = (cell(case.start), cell(case.goal));
    let connectivity = [
        Connectivity::Six,
        Connectivity::Eighteen,
        Connectivity::TwentySix,
    ][usize::from(case.connectivity % 3)];
    // Heuristics admissible for every connectivity (Manhattan only for 6: the planner refuses
    // or degrades it otherwise, which is checked by the unit tests).
    let heuristic = [
        Heuristic::Octile,
        Heuristic::Euclidean,
        Heuristic::Chebyshev,
    ][usize::from(case.heuristic % 3)];
    let config = PlannerConfig::default()
        .with_connectivity(connectivity)
        .with_corner_cutting(case.corner_cutting)
        .with_heuristic(heuristic)
        .with_algorithm(if case.jps {
            Algorithm::Jps
        } else {
            Algorithm::AStar
        });
    let Ok(mut planner) = Planner::new(&grid, config) else {
        return;
    };
    let result = planner.plan(start, goal);
    let inside = grid.contains(start) && grid.contains(goal);
    let free_ends = inside && !grid.is_occupied(start) && !grid.is_occupied(goal);
    let expected = if free_ends {
        let p = |c: GridIndex| [c.i as i32, c.j as i32, c.k as i32];
        let max_axes = match connectivity {
            Connectivity::Six => 1,
            Connectivity::Eighteen => 2,
            Connectivity::TwentySix => 3,
        };
        dijkstra(&grid, p(start), p(goal), max_axes, case.corner_cutting)
    } else {
        None
    };
    match (result, expected) {
        (Ok(path), Some(cost)) => {
            assert!(
                (path.cost - cost).abs() <= 1e-9 * cost.max(1.0),
                "{} vs {cost}",
                path.cost
            );
            assert_eq!(path.cells.first(), Some(&start));
            assert_eq!(path.cells.last(), Some(&goal));
        }
        (Err(PlanError::Unreachable { .. }), None) if free_ends => {}
        (Err(_), None) if !free_ends => {}
        (result, expected) => panic!("planner {result:?} but Dijkstra {expected:?}"),
    }
});
