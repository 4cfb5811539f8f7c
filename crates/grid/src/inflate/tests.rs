use super::*;
use crate::GridIndex;
use nalgebra::Point3;
use proptest::prelude::*;

/// The implementation before banding, kept as the oracle: the whole-grid capped transform
/// and a per-cell comparison.
fn reference_inflate(grid: &VoxelGrid, radius_m: f64) -> VoxelGrid {
    let Some(limit) = grid.inflation_limit(radius_m).unwrap() else {
        return grid.clone();
    };
    let mut out = grid.clone();
    if limit >= squared_bound(grid.dims()) {
        out.fill_flat_range(0, grid.cell_count(), true);
        return out;
    }
    let short_axes = grid.dims().iter().all(|&n| n <= MAX_INTEGER_AXIS);
    let mut mark = |flat: usize, within: bool| {
        if within && !out.is_occupied_flat(flat) {
            out.set_flat(flat, true);
        }
    };
    if short_axes && limit < f64::from(u16::MAX) {
        let limit = limit as u16;
        for (f, v) in half_cell_squares(grid, limit + 1).into_iter().enumerate() {
            mark(f, v <= limit);
        }
    } else if short_axes && limit < f64::from(u32::MAX) {
        let limit = limit as u32;
        for (f, v) in half_cell_squares(grid, limit + 1).into_iter().enumerate() {
            mark(f, v <= limit);
        }
    } else {
        for (f, v) in half_cell_squares(grid, limit + 1.0).into_iter().enumerate() {
            mark(f, v <= limit);
        }
    }
    out
}

/// Every way `inflate_with` can split the work on a small grid.
fn plans(bands: usize) -> [Plan; 4] {
    [
        // Bit path, whole layers.
        Plan {
            bands,
            bit_max_reach: usize::MAX,
            strip_bytes: STRIP_BYTES,
            tile_cells: TILE_CELLS,
        },
        // Bit path, strips of a single row.
        Plan {
            bands,
            bit_max_reach: usize::MAX,
            strip_bytes: 1,
            tile_cells: TILE_CELLS,
        },
        // Tiled transform, one tile per band.
        Plan {
            bands,
            bit_max_reach: 0,
            strip_bytes: STRIP_BYTES,
            tile_cells: TILE_CELLS,
        },
        // Tiled transform, tiny tiles: halos everywhere.
        Plan {
            bands,
            bit_max_reach: 0,
            strip_bytes: STRIP_BYTES,
            tile_cells: 1,
        },
    ]
}

fn check_all_plans(grid: &VoxelGrid, radius_m: f64) {
    let expected = reference_inflate(grid, radius_m);
    assert_eq!(
        grid.inflate(radius_m).unwrap(),
        expected,
        "default plan, r {radius_m}"
    );
    let Some(limit) = grid.inflation_limit(radius_m).unwrap() else {
        return;
    };
    let reach = reach_cells(limit, grid.dims());
    for bands in [1, 2, 3, 7] {
        for plan in plans(bands) {
            assert_eq!(
                grid.inflate_with(limit, reach, plan),
                expected,
                "{:?} r {radius_m} {plan:?}",
                grid.dims()
            );
        }
    }
}

/// A seeded grid with about `p` of its cells occupied (xorshift, no bool array needed).
fn random_grid(dims: [u32; 3], res: f64, p: f64, seed: u64) -> VoxelGrid {
    let mut grid = VoxelGrid::new(dims, res, Point3::new(0.5, -1.0, 2.0)).unwrap();
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    for f in 0..grid.cell_count() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        if (s >> 11) as f64 / (1u64 << 53) as f64 <= p {
            grid.set_flat(f, true);
        }
    }
    grid
}

#[test]
fn reach_is_the_last_offset_within_the_limit() {
    for limit in 0..5000u64 {
        let r = reach_cells(limit as f64, [10_000, 1, 1]);
        assert!(cube_square(r) <= limit, "limit {limit}");
        assert!(cube_square(r + 1) > limit, "limit {limit}");
    }
    assert_eq!(
        reach_cells(1e9, [30, 5, 2]),
        30,
        "clipped to the longest axis"
    );
    let huge = reach_cells(4e12, [u32::MAX, 1, 1]);
    assert!(
        cube_square(huge) >= 4_000_000_000_000,
        "generous beyond the exact range"
    );
}

#[test]
fn ball_of_half_a_cell_is_the_face_neighbours() {
    let ball = Ball::new(1, 1);
    assert_eq!(ball.rows, vec![vec![(0, 1), (1, 0)], vec![(0, 0)]]);
    // 2 m at 1 m: limit 16.
    let ball = Ball::new(16, 2);
    assert_eq!(ball.rows[0], vec![(0, 2), (1, 2), (2, 1)]);
    assert_eq!(ball.rows[2], vec![(0, 1), (1, 1)]);
}

#[test]
fn bands_cover_every_word_once_and_own_their_layers() {
    for (layer_cells, nz) in [(1usize, 100usize), (10, 13), (64, 4), (100, 7), (4096, 3)] {
        let cells = layer_cells * nz;
        let mut words = vec![0u64; cells.div_ceil(64)];
        for count in [1, 2, 3, 5, 8, 200] {
            let bands = split_bands(&mut words, layer_cells, nz, count);
            let mut next = 0;
            for band in &bands {
                assert_eq!(band.word0, next);
                next += band.words.len();
                let (c0, c1) = (64 * band.word0, (64 * next).min(cells));
                assert!(band.layers.start * layer_cells <= c0);
                assert!(band.layers.end * layer_cells >= c1);
                assert!((band.layers.end - 1) * layer_cells < c1);
            }
            assert_eq!(next, words.len(), "{layer_cells} x {nz} in {count}");
        }
    }
}

#[test]
fn listed_radii_match_the_reference_on_random_grids() {
    let radii_cells = [0.0, 0.5, 0.7, 0.9, 1.0, 1.5, 2.0, 2.3, 3.1, 5.0];
    for (n, dims) in [
        [17, 9, 11],
        [70, 5, 3],
        [3, 40, 20],
        [65, 66, 4],
        [128, 2, 9],
    ]
    .into_iter()
    .enumerate()
    {
        for (p, res) in [(0.02, 1.0), (0.2, 0.3)] {
            let grid = random_grid(dims, res, p, n as u64 + 1);
            for r in radii_cells {
                check_all_plans(&grid, r * res);
            }
        }
    }
}

#[test]
fn tiny_and_one_cell_thick_grids_match_the_reference() {
    for dims in [
        [1, 1, 1],
        [1, 1, 9],
        [9, 1, 1],
        [1, 9, 1],
        [64, 1, 1],
        [65, 1, 3],
        [1, 70, 2],
        [40, 30, 1],
    ] {
        let grid = random_grid(dims, 0.5, 0.1, u64::from(dims[0] * 31 + dims[1]));
        let mut single = VoxelGrid::new(dims, 0.5, Point3::origin()).unwrap();
        single.set(GridIndex::new(0, 0, 0), true).unwrap();
        for g in [&grid, &single] {
            for r in [0.25, 0.3, 0.5, 1.15, 2.5, 40.0] {
                check_all_plans(g, r);
            }
        }
    }
}

#[test]
fn map_edges_and_corners_match_the_reference() {
    // Obstacles on every face, edge and corner of the map.
    let dims = [67, 13, 9];
    let mut grid = VoxelGrid::new(dims, 1.0, Point3::origin()).unwrap();
    for &i in &[0, 1, 63, 64, 65, 66] {
        for &j in &[0, 6, 12] {
            for &k in &[0, 4, 8] {
                grid.set(GridIndex::new(i, j, k), true).unwrap();
            }
        }
    }
    for r in [0.5, 0.75, 1.0, 1.5, 2.3, 5.0, 7.0] {
        check_all_plans(&grid, r);
    }
}

#[test]
fn city_blocks_match_the_reference() {
    // A miniature of the benchmark's city: blocks of 8 cells, streets of 2, random heights.
    let dims = [100, 90, 30];
    let mut grid = VoxelGrid::new(dims, 1.0, Point3::origin()).unwrap();
    for (n, (bx, by)) in (0..100)
        .step_by(10)
        .flat_map(|x| (0..90).step_by(10).map(move |y| (x, y)))
        .enumerate()
    {
        let top = 3 + (n * 7919) % 25;
        for k in 0..top {
            for j in by + 2..by + 10 {
                grid.fill_flat_range(bx + 2 + 100 * (j + 90 * k), 8, true);
            }
        }
    }
    for r in [0.5, 2.0, 4.5, 12.0, 26.0] {
        check_all_plans(&grid, r);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn random_grids_and_radii_match_the_reference(
        nx in 1u32..=80, ny in 1u32..=12, nz in 1u32..=12,
        res in 0.05f64..3.0, p in 0.0f64..0.3, seed in any::<u64>(),
        radius_cells in 0.0f64..6.0, bands in 1usize..5,
    ) {
        let grid = random_grid([nx, ny, nz], res, p, seed);
        let radius = radius_cells * res;
        let expected = reference_inflate(&grid, radius);
        prop_assert_eq!(grid.inflate(radius).unwrap(), expected.clone());
        if let Some(limit) = grid.inflation_limit(radius).unwrap() {
            let reach = reach_cells(limit, grid.dims());
            for plan in plans(bands) {
                let got = grid.inflate_with(limit, reach, plan);
                prop_assert_eq!(got, expected.clone(), "{:?}", plan);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]

    /// After edits of boxes of cells (sets and clears), re-inflating each changed box grown by
    /// the reach gives the grid inflated from scratch.
    #[test]
    fn box_updates_equal_a_fresh_inflation(
        nx in 1u32..=70, ny in 1u32..=10, nz in 1u32..=10,
        p in 0.0f64..0.25, seed in any::<u64>(), radius_cells in 0.0f64..4.0,
        edits in proptest::collection::vec((any::<[u32; 6]>(), any::<bool>(), 0.0f64..1.0), 1..5),
    ) {
        let mut raw = random_grid([nx, ny, nz], 1.0, p, seed);
        let radius = radius_cells;
        let mut inflated = raw.inflate(radius).unwrap();
        let reach = raw.inflation_reach(radius).unwrap();
        let dims = raw.dims();
        for (i, (pick, occupied, share)) in edits.into_iter().enumerate() {
            let lo = [0, 1, 2].map(|a| pick[a] % dims[a]);
            let size = [0, 1, 2].map(|a| 1 + pick[a + 3] % (dims[a] - lo[a]).min(4));
            let bx = crate::CellBox::new(GridIndex::from(lo), size);
            let mut patch = raw.crop(bx).unwrap();
            let fill = random_grid(size, 1.0, share, seed ^ i as u64);
            for f in 0..patch.cell_count() {
                if fill.is_occupied_flat(f) {
                    patch.set_flat(f, occupied);
                }
            }
            let Some(changed) = raw.changed_box(bx.first, &patch).unwrap() else {
                continue;
            };
            raw.copy_box_from(&patch, GridIndex::new(0, 0, 0), bx).unwrap();
            raw.inflate_box_into(radius, changed.grown(reach, dims), &mut inflated).unwrap();
            prop_assert_eq!(&inflated, &raw.inflate(radius).unwrap());
        }
    }
}

#[test]
fn reach_counts_the_cells_a_zone_spans() {
    let grid = VoxelGrid::new([50, 50, 50], 0.5, Point3::origin()).unwrap();
    // 0.25 m is half a cell: the face neighbours; 1.1 m reaches the centres 1.0 m away.
    assert_eq!(grid.inflation_reach(0.0).unwrap(), 0);
    assert_eq!(grid.inflation_reach(0.25).unwrap(), 1);
    assert_eq!(grid.inflation_reach(1.1).unwrap(), 2);
    assert!(grid.inflation_reach(-1.0).is_err());
}
