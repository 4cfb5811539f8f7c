#![expect(
    clippy::float_cmp,
    reason = "cell sizes on the 1-2-5 series are built exactly, and compared so"
)]

use super::*;

#[test]
fn sizes_round_up_on_the_one_two_five_series() {
    let cases = [
        (0.21, 0.5),
        (0.5, 0.5),
        (0.748, 1.0),
        (1.0, 1.0),
        (1.24, 2.0),
        (3.0, 5.0),
        (7.0, 10.0),
        (0.003, 0.005),
        (0.04, 0.05),
        (120.0, 200.0),
    ];
    for (x, want) in cases {
        assert_eq!(series_ceil(x), want, "{x}");
    }
    assert_eq!(series_ceil(0.0), MIN_DEFAULT_CELL_M);
    assert_eq!(series_ceil(f64::NAN), MIN_DEFAULT_CELL_M);
}

#[test]
fn the_floor_holds_and_a_big_box_is_coarsened_under_the_cap() {
    let basis = CellSizeBasis::Scene;
    let fine = CellSize::choose(0.001, basis, [0.0; 3], [2.0, 2.0, 2.0], 0.0);
    assert_eq!(fine.resolution_m, MIN_DEFAULT_CELL_M);
    assert_eq!(fine.coarsened_from_m, None);
    // 10 km × 7 km × 10 m at 1 m is 7·10⁸ cells: 2 m (0.875·10⁸) is the first that fits.
    let town = CellSize::choose(1.0, basis, [0.0; 3], [10_000.0, 7_000.0, 10.0], 0.0);
    assert_eq!(town.resolution_m, 2.0);
    assert_eq!(town.coarsened_from_m, Some(1.0));
    assert!(cells_at([0.0; 3], [10_000.0, 7_000.0, 10.0], 0.0, 2.0) <= 200_000_000);
    // Headroom counts: the same footprint at 1 m with 20 m above fits only at 5 m.
    let tall = CellSize::choose(1.0, basis, [0.0; 3], [10_000.0, 7_000.0, 10.0], 20.0);
    assert_eq!(tall.resolution_m, 5.0);
    assert!(tall.to_string().contains("coarsened from 1 m"), "{tall}");
}

#[test]
fn the_report_line_says_size_and_basis() {
    let c = CellSize::choose(
        0.21,
        CellSizeBasis::NeighbourSpacing {
            spacing_m: 0.2134,
            sample: 100,
        },
        [0.0; 3],
        [10.0; 3],
        0.0,
    );
    assert_eq!(
        c.to_string(),
        "cell size 0.5 m from the point spacing 0.213 m"
    );
    let m = CellSize::choose(
        0.228,
        CellSizeBasis::MeshExtent {
            longest_side_m: 228.4,
        },
        [0.0; 3],
        [228.4, 10.0, 10.0],
        0.0,
    );
    assert_eq!(
        m.to_string(),
        "cell size 0.5 m from the mesh's longest side, 228 m (1000 cells)"
    );
}

#[test]
fn aerial_spacing_is_the_square_root_of_area_per_point() {
    let s = aerial_spacing([0.0, 0.0, 5.0], [100.0, 40.0, 9.0], 1000);
    assert!((s - 2.0).abs() < 1e-12, "{s}");
    assert_eq!(aerial_spacing([0.0; 3], [10.0, 0.0, 0.0], 5), 2.0);
    assert_eq!(aerial_spacing([0.0; 3], [0.0; 3], 1), 0.0);
}

/// Points of a square lattice of pitch `pitch` on a tilted plane, row by row as a scanner
/// writes them.
fn tilted_lattice(n: usize, pitch: f64) -> Vec<[f64; 3]> {
    let (c, s) = (0.6, 0.8);
    (0..n * n)
        .map(|i| {
            let (u, v) = ((i % n) as f64 * pitch, (i / n) as f64 * pitch);
            [u, v * c, v * s + 3.0]
        })
        .collect()
}

#[test]
fn a_small_cloud_gives_its_exact_neighbour_spacing() {
    let mut sample = PointSample::new();
    for p in tilted_lattice(100, 0.07) {
        sample.offer(p);
        sample.offer(p); // duplicates are not neighbours
    }
    let (spacing, kept) = sample.spacing().expect("spacing");
    assert_eq!(kept, 20_000);
    assert!((spacing - 0.07).abs() < 1e-9, "{spacing}");
}

#[test]
fn a_flat_wall_at_one_x_gives_its_spacing_by_every_axis_order() {
    // All points share x, so the sweep runs along another axis; the lattice's own spacing
    // comes back whichever way the wall faces.
    for turn in 0..3 {
        let mut sample = PointSample::new();
        for i in 0..120 * 120 {
            let (u, v) = ((i % 120) as f64 * 0.05, (i / 120) as f64 * 0.05);
            let p = [2.0, u, v];
            sample.offer([p[turn % 3], p[(turn + 1) % 3], p[(turn + 2) % 3]]);
        }
        let (spacing, kept) = sample.spacing().expect("spacing");
        assert_eq!(kept, 120 * 120);
        assert!((spacing - 0.05).abs() < 1e-9, "{turn}: {spacing}");
    }
}

#[test]
fn a_big_cloud_is_sampled_and_scaled_to_its_spacing() {
    // 600² = 360,000 points: about a tenth is kept; the scaled median of a random thinning of
    // a lattice is about half its pitch (a thinned lattice's neighbours are Poisson-like).
    let mut sample = PointSample::new();
    for p in tilted_lattice(600, 0.1) {
        sample.offer(p);
    }
    let (spacing, kept) = sample.spacing().expect("spacing");
    assert!(
        (SPACING_SAMPLE..=2 * SPACING_SAMPLE).contains(&kept),
        "{kept}"
    );
    assert!((0.035..0.1).contains(&spacing), "{spacing}");
    // The same stream gives the same sample.
    let mut again = PointSample::new();
    for p in tilted_lattice(600, 0.1) {
        again.offer(p);
    }
    assert_eq!(again.spacing(), Some((spacing, kept)));
}

#[test]
fn one_distinct_point_has_no_spacing() {
    let mut sample = PointSample::new();
    sample.offer([1.0, 2.0, 3.0]);
    sample.offer([1.0, 2.0, 3.0]);
    assert_eq!(sample.spacing(), None);
}
