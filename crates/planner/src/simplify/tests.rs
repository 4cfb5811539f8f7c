use std::collections::HashSet;

use approx::assert_relative_eq;
use dastar_grid::{GridIndex, Scene, UrbanSceneConfig};
use proptest::prelude::*;

use super::*;
use crate::{Planner, PlannerConfig};
use nalgebra::Vector3;

fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

fn cells_of(grid: &VoxelGrid, a: Point3<f64>, b: Point3<f64>) -> (bool, Vec<GridIndex>) {
    let mut out = Vec::new();
    let inside = supercover_cells(grid, a, b, &mut out);
    (inside, out)
}

fn sorted(mut cells: Vec<GridIndex>) -> Vec<GridIndex> {
    cells.sort();
    cells
}

/// Exact distance between the closed box `[lo, hi]` and the segment `a → b`: the squared
/// distance is piecewise quadratic in the segment parameter, with breaks where a coordinate
/// crosses a box face; each piece is minimised in closed form.
fn box_segment_distance(lo: Point3<f64>, hi: Point3<f64>, a: Point3<f64>, b: Point3<f64>) -> f64 {
    let d = b - a;
    let mut breaks = vec![0.0, 1.0];
    for axis in 0..3 {
        if d[axis] != 0.0 {
            for bound in [lo[axis], hi[axis]] {
                let t = (bound - a[axis]) / d[axis];
                if t > 0.0 && t < 1.0 {
                    breaks.push(t);
                }
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
    let sq = |t: f64| -> f64 {
        let q = a + d * t;
        (0..3)
            .map(|axis| {
                let e = (lo[axis] - q[axis]).max(q[axis] - hi[axis]).max(0.0);
                e * e
            })
            .sum()
    };
    let mut best = f64::INFINITY;
    for w in breaks.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let mid = a + d * (0.5 * (t0 + t1));
        // On this piece each axis is below, inside or above the box throughout.
        let (mut num, mut den) = (0.0, 0.0);
        for axis in 0..3 {
            let bound = if mid[axis] < lo[axis] {
                lo[axis]
            } else if mid[axis] > hi[axis] {
                hi[axis]
            } else {
                continue;
            };
            let c = a[axis] - bound;
            num += c * d[axis];
            den += d[axis] * d[axis];
        }
        let t_star = if den > 0.0 {
            (-num / den).clamp(t0, t1)
        } else {
            t0
        };
        best = best.min(sq(t0)).min(sq(t1)).min(sq(t_star));
    }
    best.sqrt()
}

fn cell_box(grid: &VoxelGrid, c: GridIndex) -> (Point3<f64>, Point3<f64>) {
    let res = grid.resolution_m();
    let lo = grid.origin() + Vector3::new(f64::from(c.i), f64::from(c.j), f64::from(c.k)) * res;
    (lo, lo + Vector3::repeat(res))
}

fn straight_path(points: Vec<Point3<f64>>, d_obs: Vec<f64>) -> PlannedPath {
    let cells = points
        .iter()
        .map(|q| GridIndex::new(q.x as u32, q.y as u32, q.z as u32))
        .collect();
    let length_m = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    PlannedPath {
        cells,
        points,
        d_obs,
        cost: length_m,
        length_m,
        ..PlannedPath::default()
    }
}

fn path_of_cells(cells: &[[u32; 3]]) -> PlannedPath {
    let points: Vec<_> = cells
        .iter()
        .map(|&[i, j, k]| p(f64::from(i) + 0.5, f64::from(j) + 0.5, f64::from(k) + 0.5))
        .collect();
    let n = points.len();
    straight_path(points, vec![0.0; n])
}

fn all_legs_free(grid: &VoxelGrid, w: &Waypoints) -> bool {
    w.points
        .windows(2)
        .all(|s| segment_is_free(grid, s[0], s[1]))
}

// ---- supercover ----

#[test]
fn axis_aligned_segment_visits_its_row() {
    let grid = VoxelGrid::new([8, 3, 3], 1.0, Point3::origin()).unwrap();
    let (inside, cells) = cells_of(&grid, p(0.5, 1.5, 1.5), p(5.5, 1.5, 1.5));
    assert!(inside);
    let expected: Vec<_> = (0..=5).map(|i| GridIndex::new(i, 1, 1)).collect();
    assert_eq!(cells, expected);
    // Backwards gives the same cells in reverse order.
    let (_, back) = cells_of(&grid, p(5.5, 1.5, 1.5), p(0.5, 1.5, 1.5));
    assert_eq!(back, expected.into_iter().rev().collect::<Vec<_>>());
}

#[test]
fn segment_along_a_face_visits_both_sides() {
    let grid = VoxelGrid::new([8, 3, 3], 1.0, Point3::origin()).unwrap();
    let (_, cells) = cells_of(&grid, p(0.5, 1.0, 1.5), p(3.5, 1.0, 1.5));
    let expected: Vec<_> = (0..=3)
        .flat_map(|i| [GridIndex::new(i, 0, 1), GridIndex::new(i, 1, 1)])
        .collect();
    assert_eq!(sorted(cells), sorted(expected));
    // Along an edge: four cells share it at every x.
    let (_, edge) = cells_of(&grid, p(0.5, 1.0, 1.0), p(2.5, 1.0, 1.0));
    assert_eq!(edge.len(), 3 * 4);
}

#[test]
fn diagonal_through_a_corner_visits_all_eight_cells() {
    let grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).unwrap();
    let (_, cells) = cells_of(&grid, p(0.5, 0.5, 0.5), p(1.5, 1.5, 1.5));
    let expected: Vec<_> = (0..8)
        .map(|b| GridIndex::new(b & 1, (b >> 1) & 1, (b >> 2) & 1))
        .collect();
    assert_eq!(sorted(cells), sorted(expected));
    // Two corners: the two 2×2×2 blocks share cell (1, 1, 1).
    let (_, two) = cells_of(&grid, p(0.5, 0.5, 0.5), p(2.5, 2.5, 2.5));
    assert_eq!(two.len(), 15);
    assert_eq!(two.iter().collect::<HashSet<_>>().len(), 15);
    // A planar diagonal through an edge: the four cells around it.
    let (_, planar) = cells_of(&grid, p(0.5, 0.5, 0.5), p(1.5, 1.5, 0.5));
    assert_eq!(
        sorted(planar),
        sorted(vec![
            GridIndex::new(0, 0, 0),
            GridIndex::new(1, 0, 0),
            GridIndex::new(0, 1, 0),
            GridIndex::new(1, 1, 0),
        ])
    );
}

#[test]
fn corner_ties_survive_a_decimal_resolution() {
    // 0.1 m cells at an odd origin: cell centres are not exact in binary.
    let grid = VoxelGrid::new([6, 6, 6], 0.1, p(-3.7, 12.3, 0.01)).unwrap();
    let a = grid.cell_center(GridIndex::new(1, 1, 1)).unwrap();
    let b = grid.cell_center(GridIndex::new(3, 3, 3)).unwrap();
    let (inside, cells) = cells_of(&grid, a, b);
    assert!(inside);
    assert_eq!(cells.len(), 15);
}

#[test]
fn a_point_segment_visits_its_cell_or_the_cells_sharing_its_boundary() {
    let grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).unwrap();
    let (_, one) = cells_of(&grid, p(1.5, 1.5, 1.5), p(1.5, 1.5, 1.5));
    assert_eq!(one, vec![GridIndex::new(1, 1, 1)]);
    let (_, corner) = cells_of(&grid, p(2.0, 2.0, 2.0), p(2.0, 2.0, 2.0));
    assert_eq!(corner.len(), 8);
}

#[test]
fn segments_leaving_the_map_are_blocked() {
    let grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).unwrap();
    let (inside, cells) = cells_of(&grid, p(0.5, 0.5, 0.5), p(-2.5, 0.5, 0.5));
    assert!(!inside);
    assert_eq!(cells, vec![GridIndex::new(0, 0, 0)]);
    assert!(!segment_is_free(&grid, p(0.5, 0.5, 0.5), p(-2.5, 0.5, 0.5)));
    // On the boundary face: touches outside cells.
    assert!(!segment_is_free(&grid, p(0.0, 0.5, 0.5), p(0.0, 2.5, 0.5)));
    // Entirely outside: nothing listed.
    let (inside, cells) = cells_of(&grid, p(10.0, 10.0, 10.0), p(20.0, 10.0, 10.0));
    assert!(!inside);
    assert!(cells.is_empty());
    // Far away, with a huge span: clipped, so it ends quickly.
    let (_, cells) = cells_of(&grid, p(-1e12, 0.5, 0.5), p(1e12, 0.5, 0.5));
    assert_eq!(cells.len(), 4);
}

#[test]
fn non_finite_points_are_blocked() {
    let grid = VoxelGrid::new([4, 4, 4], 1.0, Point3::origin()).unwrap();
    let mut out = vec![GridIndex::new(0, 0, 0)];
    assert!(!supercover_cells(
        &grid,
        p(f64::NAN, 0.5, 0.5),
        p(1.5, 0.5, 0.5),
        &mut out
    ));
    assert!(out.is_empty());
    assert!(!segment_is_free(
        &grid,
        p(0.5, 0.5, 0.5),
        p(f64::INFINITY, 0.5, 0.5)
    ));
}

#[test]
fn segment_is_free_sees_an_occupied_cell_on_the_way() {
    let mut grid = VoxelGrid::new([10, 5, 5], 1.0, Point3::origin()).unwrap();
    grid.set(GridIndex::new(6, 2, 2), true).unwrap();
    assert!(!segment_is_free(&grid, p(0.5, 2.5, 2.5), p(9.5, 2.5, 2.5)));
    assert!(segment_is_free(&grid, p(0.5, 1.5, 2.5), p(9.5, 1.5, 2.5)));
    // Touching the occupied cell's face at y = 2 counts.
    assert!(!segment_is_free(&grid, p(0.5, 2.0, 2.5), p(9.5, 2.0, 2.5)));
}

/// Endpoints in cell units inside a `dims` map: either general floats or points on a quarter
/// lattice, which makes the segment cross faces, edges and corners exactly.
fn arb_coordinate(n: u32) -> impl Strategy<Value = f64> {
    prop_oneof![
        (0.001..f64::from(n) - 0.001),
        (1..4 * n).prop_map(|q| f64::from(q) / 4.0),
    ]
}

fn arb_point(dims: [u32; 3]) -> impl Strategy<Value = [f64; 3]> {
    (
        arb_coordinate(dims[0]),
        arb_coordinate(dims[1]),
        arb_coordinate(dims[2]),
    )
        .prop_map(|(x, y, z)| [x, y, z])
}

fn arb_case() -> impl Strategy<Value = (VoxelGrid, Point3<f64>, Point3<f64>)> {
    const DIMS: [u32; 3] = [7, 6, 5];
    (
        prop_oneof![Just(1.0), 0.1..3.0],
        prop_oneof![Just([0.0; 3]), prop::array::uniform3(-20.0..20.0)],
        arb_point(DIMS),
        arb_point(DIMS),
    )
        .prop_map(|(res, origin, a, b)| {
            let origin = Point3::from(origin);
            let grid = VoxelGrid::new(DIMS, res, origin).unwrap();
            let world = |c: [f64; 3]| origin + Vector3::from(c) * res;
            (grid, world(a), world(b))
        })
}

proptest! {
    #[test]
    fn supercover_matches_brute_force((grid, a, b) in arb_case()) {
        let (inside, cells) = cells_of(&grid, a, b);
        prop_assert!(inside);
        let visited: HashSet<GridIndex> = cells.iter().copied().collect();
        prop_assert_eq!(visited.len(), cells.len(), "a cell was visited twice");
        let res = grid.resolution_m();
        let [nx, ny, nz] = grid.dims();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = GridIndex::new(i, j, k);
                    let (lo, hi) = cell_box(&grid, c);
                    let dist = box_segment_distance(lo, hi, a, b);
                    if dist <= 1e-12 * res {
                        prop_assert!(visited.contains(&c), "missed {c} at distance {dist}");
                    }
                    if visited.contains(&c) {
                        prop_assert!(dist <= 1e-9 * res, "visited {c} at distance {dist}");
                    }
                }
            }
        }
    }

    #[test]
    fn supercover_contains_every_dense_sample((grid, a, b) in arb_case()) {
        let (_, cells) = cells_of(&grid, a, b);
        let visited: HashSet<GridIndex> = cells.into_iter().collect();
        for s in 0..=10_000 {
            let q = a + (b - a) * (f64::from(s) / 10_000.0);
            if let Ok(c) = grid.world_to_cell(q) {
                prop_assert!(visited.contains(&c), "sample {s} in {c} not visited");
            }
        }
    }

    #[test]
    fn segment_is_free_agrees_with_the_cells((grid, a, b) in arb_case(), blocked in 0usize..210) {
        let mut grid = grid;
        let cell = grid.cell_of_flat(blocked);
        grid.set(cell, true).unwrap();
        let (_, cells) = cells_of(&grid, a, b);
        prop_assert_eq!(segment_is_free(&grid, a, b), !cells.contains(&cell));
    }
}

// ---- simplify ----

#[test]
fn a_straight_path_keeps_its_two_ends() {
    let grid = VoxelGrid::new([12, 3, 3], 1.0, Point3::origin()).unwrap();
    let cells: Vec<[u32; 3]> = (0..12).map(|i| [i, 1, 1]).collect();
    let w = simplify(&path_of_cells(&cells), &grid, &SimplifyConfig::default()).unwrap();
    assert_eq!(w.source_index, vec![0, 11]);
    assert_eq!(w.len(), 2);
    assert_relative_eq!(w.length_m(), 11.0);
}

#[test]
fn an_l_shaped_path_keeps_its_corner() {
    let grid = VoxelGrid::new([8, 8, 3], 1.0, Point3::origin()).unwrap();
    let mut cells: Vec<[u32; 3]> = (0..6).map(|i| [i, 0, 1]).collect();
    cells.extend((1..6).map(|j| [5, j, 1]));
    let w = simplify(&path_of_cells(&cells), &grid, &SimplifyConfig::default()).unwrap();
    assert_eq!(w.source_index, vec![0, 5, 10]);
    assert_eq!(w.points[1], p(5.5, 0.5, 1.5));
    // A 90° turn is dropped only by a threshold of at least 90°.
    let wide = SimplifyConfig::default()
        .with_angle_threshold_rad(std::f64::consts::FRAC_PI_2)
        .with_line_of_sight(false);
    assert_eq!(
        simplify(&path_of_cells(&cells), &grid, &wide)
            .unwrap()
            .source_index,
        vec![0, 10]
    );
}

#[test]
fn every_genuine_grid_turn_exceeds_the_default_angle() {
    // The smallest angle between two different 26-connected step directions is 35.26°.
    let dirs: Vec<Vector3<f64>> = (0..27)
        .map(|b| {
            Vector3::new(
                f64::from(b % 3) - 1.0,
                f64::from(b / 3 % 3) - 1.0,
                f64::from(b / 9) - 1.0,
            )
        })
        .filter(|v| *v != Vector3::zeros())
        .collect();
    let mut smallest = f64::INFINITY;
    for u in &dirs {
        for v in &dirs {
            if u != v {
                let angle =
                    turning_angle_rad(Point3::origin() - u, Point3::origin(), Point3::origin() + v);
                smallest = smallest.min(angle);
            }
        }
    }
    assert_relative_eq!(smallest, (2.0 / 6f64.sqrt()).acos(), max_relative = 1e-12);
    assert!(SimplifyConfig::default().angle_threshold_rad < smallest);
}

#[test]
fn density_transitions_and_dense_nodes_are_kept() {
    let grid = VoxelGrid::new([12, 3, 3], 1.0, Point3::origin()).unwrap();
    let cells: Vec<[u32; 3]> = (0..10).map(|i| [i, 1, 1]).collect();
    let mut path = path_of_cells(&cells);
    path.d_obs = vec![0.0, 0.0, 0.1, 0.2, 0.5, 0.1, 0.0, 0.0, 0.04, 0.0];
    let w = simplify(&path, &grid, &SimplifyConfig::default()).unwrap();
    // 2: first dense node (0 → >0); 4: d ≥ 0.3; 6: first free node (>0 → 0);
    // 8 and 9: a second short entry and exit; 0 and 9 are the ends.
    assert_eq!(w.source_index, vec![0, 2, 4, 6, 8, 9]);
    assert_eq!(w.d_obs, vec![0.0, 0.1, 0.5, 0.0, 0.04, 0.0]);
    // A threshold above every density leaves only the transitions.
    let high = SimplifyConfig::default().with_density_threshold(1.0);
    assert_eq!(
        simplify(&path, &grid, &high).unwrap().source_index,
        vec![0, 2, 6, 8, 9]
    );
}

#[test]
fn a_single_node_path_is_one_waypoint() {
    let grid = VoxelGrid::new([3, 3, 3], 1.0, Point3::origin()).unwrap();
    let w = simplify(
        &path_of_cells(&[[1, 1, 1]]),
        &grid,
        &SimplifyConfig::default(),
    )
    .unwrap();
    assert_eq!(w.source_index, vec![0]);
    assert_eq!(w.rows(), vec![[1.5, 1.5, 1.5, 0.0]]);
}

/// A path east along y = 0.5, then north-east, around an obstacle cell that the straight
/// start–goal line crosses.
fn planted() -> (VoxelGrid, PlannedPath) {
    let mut grid = VoxelGrid::new([10, 6, 1], 1.0, Point3::origin()).unwrap();
    grid.set(GridIndex::new(4, 2, 0), true).unwrap();
    let mut cells: Vec<[u32; 3]> = (0..5).map(|i| [i, 0, 0]).collect();
    cells.extend((1..5).map(|s| [4 + s, s, 0]));
    (grid, path_of_cells(&cells))
}

#[test]
fn a_blocked_shortcut_gets_its_node_back() {
    let (grid, path) = planted();
    // Drop the 45° bend by the angle rule: only start and goal are selected ...
    let coarse = SimplifyConfig::default().with_angle_threshold_rad(50f64.to_radians());
    let selected = simplify(&path, &grid, &coarse.with_line_of_sight(false)).unwrap();
    assert_eq!(selected.source_index, vec![0, 8]);
    // ... and that shortcut crosses the obstacle.
    assert!(!all_legs_free(&grid, &selected));
    let repaired = simplify(&path, &grid, &coarse).unwrap();
    assert_eq!(repaired.source_index, vec![0, 4, 8]);
    assert!(all_legs_free(&grid, &repaired));
}

#[test]
fn an_extra_radius_demands_more_clearance() {
    let mut grid = VoxelGrid::new([10, 6, 1], 1.0, Point3::origin()).unwrap();
    // 0.67 m from the start–goal line: free at radius 0, blocked when inflated by 1 m.
    grid.set(GridIndex::new(3, 3, 0), true).unwrap();
    let (_, path) = planted();
    let coarse = SimplifyConfig::default().with_angle_threshold_rad(50f64.to_radians());
    assert_eq!(
        simplify(&path, &grid, &coarse).unwrap().source_index,
        vec![0, 8]
    );
    let padded = coarse.with_uav_radius_m(1.0);
    let w = simplify(&path, &grid, &padded).unwrap();
    assert_eq!(w.source_index, vec![0, 4, 8]);
    assert!(all_legs_free(&grid.inflate(1.0).unwrap(), &w));
}

#[test]
fn a_corner_cutting_step_is_kept_as_is() {
    // The step (1,0) → (2,1) cuts the corner of the occupied cell (2, 0).
    let mut grid = VoxelGrid::new([6, 4, 1], 1.0, Point3::origin()).unwrap();
    grid.set(GridIndex::new(2, 0, 0), true).unwrap();
    let path = path_of_cells(&[[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 0], [4, 1, 0]]);
    let w = simplify(&path, &grid, &SimplifyConfig::default()).unwrap();
    assert_eq!(w.source_index, vec![0, 1, 2, 4]);
    let blocked: Vec<_> = w
        .source_index
        .windows(2)
        .zip(w.points.windows(2))
        .filter(|(_, s)| !segment_is_free(&grid, s[0], s[1]))
        .map(|(i, _)| (i[0], i[1]))
        .collect();
    assert_eq!(blocked, vec![(1, 2)]);
}

fn paper_path(seed: u64) -> (VoxelGrid, PlannedPath) {
    let config = UrbanSceneConfig::default();
    let scene = Scene::random_urban(&config, seed).unwrap();
    let grid = scene.voxelize(1.0).unwrap().inflate(0.5).unwrap();
    let mut planner = Planner::new(&grid, PlannerConfig::paper_density()).unwrap();
    let path = planner.plan_world(config.start, config.goal).unwrap();
    (grid, path)
}

fn is_subsequence(small: &[usize], big: &[usize]) -> bool {
    let set: HashSet<_> = big.iter().collect();
    small.iter().all(|i| set.contains(i))
}

#[test]
fn on_the_paper_scenes_thresholds_act_monotonically_and_legs_stay_free() {
    let angles_deg = [0.0, 20.0, 40.0, 50.0, 58.0, 65.0, 80.0, 100.0, 180.0];
    let densities = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0];
    let mut kept = 0;
    let mut raw = 0;
    for seed in 0..8 {
        let (grid, path) = paper_path(seed);
        let default = simplify(&path, &grid, &SimplifyConfig::default()).unwrap();
        assert!(all_legs_free(&grid, &default), "seed {seed}");
        assert_eq!(default.source_index.first(), Some(&0));
        assert_eq!(default.source_index.last(), Some(&(path.len() - 1)));
        kept += default.len();
        raw += path.len();
        // The paper's selection: a higher threshold selects a subset of the nodes.
        for line_of_sight in [false, true] {
            let base = SimplifyConfig::default().with_line_of_sight(line_of_sight);
            let mut previous: Option<Vec<usize>> = None;
            for deg in angles_deg {
                let w = simplify(
                    &path,
                    &grid,
                    &base.with_angle_threshold_rad(f64::to_radians(deg)),
                )
                .unwrap();
                assert!(
                    all_legs_free(&grid, &w) || !line_of_sight,
                    "seed {seed} angle {deg}"
                );
                if let Some(prev) = &previous {
                    assert!(w.len() <= prev.len(), "seed {seed}: angle {deg}° kept more");
                    if !line_of_sight {
                        assert!(is_subsequence(&w.source_index, prev));
                    }
                }
                previous = Some(w.source_index);
            }
            let mut previous: Option<Vec<usize>> = None;
            for density in densities {
                let w = simplify(&path, &grid, &base.with_density_threshold(density)).unwrap();
                assert!(
                    all_legs_free(&grid, &w) || !line_of_sight,
                    "seed {seed} density {density}"
                );
                if let Some(prev) = &previous {
                    assert!(
                        w.len() <= prev.len(),
                        "seed {seed}: density {density} kept more"
                    );
                    if !line_of_sight {
                        assert!(is_subsequence(&w.source_index, prev));
                    }
                }
                previous = Some(w.source_index);
            }
        }
    }
    // The default keeps well under 40 % of the raw nodes.
    assert!(kept * 10 < raw * 4, "kept {kept} of {raw} nodes");
}

// ---- invalid input ----

fn invalid_field(config: SimplifyConfig) -> &'static str {
    match config.validate() {
        Err(PlanError::InvalidConfig { field, .. }) => field,
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
}

#[test]
fn default_config_is_valid() {
    SimplifyConfig::default().validate().unwrap();
}

#[test]
fn nan_density_threshold_is_rejected() {
    let c = SimplifyConfig::default().with_density_threshold(f64::NAN);
    assert_eq!(invalid_field(c), "density_threshold");
}

#[test]
fn negative_density_threshold_is_rejected() {
    let c = SimplifyConfig::default().with_density_threshold(-0.1);
    assert_eq!(invalid_field(c), "density_threshold");
}

#[test]
fn density_threshold_above_one_is_rejected() {
    let c = SimplifyConfig::default().with_density_threshold(1.5);
    assert_eq!(invalid_field(c), "density_threshold");
}

#[test]
fn nan_angle_threshold_is_rejected() {
    let c = SimplifyConfig::default().with_angle_threshold_rad(f64::NAN);
    assert_eq!(invalid_field(c), "angle_threshold_rad");
}

#[test]
fn negative_angle_threshold_is_rejected() {
    let c = SimplifyConfig::default().with_angle_threshold_rad(-0.1);
    assert_eq!(invalid_field(c), "angle_threshold_rad");
}

#[test]
fn angle_threshold_above_pi_is_rejected() {
    let c = SimplifyConfig::default().with_angle_threshold_rad(4.0);
    assert_eq!(invalid_field(c), "angle_threshold_rad");
}

#[test]
fn negative_radius_is_rejected() {
    let c = SimplifyConfig::default().with_uav_radius_m(-0.5);
    assert_eq!(invalid_field(c), "uav_radius_m");
}

#[test]
fn infinite_radius_is_rejected() {
    let c = SimplifyConfig::default().with_uav_radius_m(f64::INFINITY);
    assert_eq!(invalid_field(c), "uav_radius_m");
}

#[test]
fn nan_radius_is_rejected() {
    let c = SimplifyConfig::default().with_uav_radius_m(f64::NAN);
    assert_eq!(invalid_field(c), "uav_radius_m");
}

#[test]
fn simplify_checks_the_config_first() {
    let grid = VoxelGrid::new([3, 3, 3], 1.0, Point3::origin()).unwrap();
    let c = SimplifyConfig::default().with_density_threshold(2.0);
    let err = simplify(&PlannedPath::default(), &grid, &c).unwrap_err();
    assert!(matches!(
        err,
        PlanError::InvalidConfig {
            field: "density_threshold",
            ..
        }
    ));
}

fn path_error(path: &PlannedPath) -> (&'static str, String) {
    let grid = VoxelGrid::new([3, 3, 3], 1.0, Point3::origin()).unwrap();
    let mut out = Waypoints {
        source_index: vec![7],
        ..Waypoints::default()
    };
    match simplify_into(path, &grid, &SimplifyConfig::default(), &mut out) {
        Err(PlanError::InvalidPath { field, reason }) => {
            assert!(out.is_empty() && out.source_index.is_empty());
            (field, reason)
        }
        other => panic!("expected InvalidPath, got {other:?}"),
    }
}

#[test]
fn an_empty_path_is_rejected() {
    assert_eq!(path_error(&PlannedPath::default()).0, "path");
}

#[test]
fn mismatched_densities_are_rejected() {
    let mut path = path_of_cells(&[[0, 0, 0], [1, 0, 0]]);
    path.d_obs.pop();
    let (field, reason) = path_error(&path);
    assert_eq!(field, "path.d_obs");
    assert!(reason.contains("1 values for 2 points"), "{reason}");
}

#[test]
fn a_non_finite_point_is_rejected() {
    let mut path = path_of_cells(&[[0, 0, 0], [1, 0, 0], [2, 0, 0]]);
    path.points[1].y = f64::NAN;
    let (field, reason) = path_error(&path);
    assert_eq!(field, "path.points");
    assert!(reason.contains("node 1"), "{reason}");
}

#[test]
fn a_density_outside_the_unit_interval_is_rejected() {
    let mut path = path_of_cells(&[[0, 0, 0], [1, 0, 0], [2, 0, 0]]);
    path.d_obs[2] = 1.5;
    let (field, reason) = path_error(&path);
    assert_eq!(field, "path.d_obs");
    assert!(reason.contains("node 2"), "{reason}");
}

#[test]
fn a_nan_density_is_rejected() {
    let mut path = path_of_cells(&[[0, 0, 0], [1, 0, 0]]);
    path.d_obs[0] = f64::NAN;
    assert_eq!(path_error(&path).0, "path.d_obs");
}
