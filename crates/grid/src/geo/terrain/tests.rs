use nalgebra::Point3;

use super::super::{AltitudeRules, Dem, DemCrs, GeoError, GeoFrame, TerrainReport, add_terrain};
use super::lattice::Lattice;
use super::mark::{ceil_within, floor_within};
use crate::VoxelGrid;

mod rows;

/// A brute-force build to compare with: every column's ground into one array, then per-column
/// `bottom` and `top` arrays from the rules, then every cell of every layer set one at a time.
/// It projects each column's square and takes the surface's range over its pixel box the way
/// [`add_terrain`] documents, with the library's `floor` and `ceil`.
fn reference(
    grid: &mut VoxelGrid,
    frame: &GeoFrame,
    dem: &Dem,
    rules: &AltitudeRules,
) -> Result<TerrainReport, GeoError> {
    rules.validate()?;
    let [nx, ny, nz] = grid.dims();
    let (res, origin) = (grid.resolution_m(), grid.origin());
    let (nxu, nyu) = (nx as usize, ny as usize);
    let lattice = Lattice::new(frame, dem, [nx, ny], res, [origin.x, origin.y])?;
    let margin = 2.0 * lattice.error_px + 1e-9;
    let mut ground = vec![[0.0; 2]; nxu * nyu];
    let (mut south, mut north) = (vec![[0.0; 2]; nxu + 1], vec![[0.0; 2]; nxu + 1]);
    for j in 0..nyu {
        lattice.row(j, 0, &mut south);
        lattice.row(j + 1, 0, &mut north);
        for i in 0..nxu {
            let corners = [south[i], south[i + 1], north[i], north[i + 1]];
            let lo_hi = |k: usize| {
                let lo = corners.iter().map(|c| c[k]).fold(f64::INFINITY, f64::min);
                let hi = corners
                    .iter()
                    .map(|c| c[k])
                    .fold(f64::NEG_INFINITY, f64::max);
                [lo - margin, hi + margin]
            };
            let (lo, hi) = dem.range_over_box(lo_hi(0), lo_hi(1), || {
                lattice.lonlat_hint(origin.x + i as f64 * res, origin.y + j as f64 * res)
            })?;
            ground[j * nxu + i] = [lo - frame.alt_m(), hi - frame.alt_m()];
        }
    }
    let level = |z: f64| (z - origin.z) / res;
    let up = |z: f64| (level(z) - 1e-9).ceil().clamp(0.0, f64::from(nz)) as u32;
    let down = |z: f64| (level(z) + 1e-9).floor().clamp(0.0, f64::from(nz)) as u32;
    let r2 = rules.exempt_radius_m * rules.exempt_radius_m;
    let mut report = TerrainReport {
        ground_min_m: f64::INFINITY,
        ground_max_m: f64::NEG_INFINITY,
        lattice_error_px: lattice.error_px,
        ..TerrainReport::default()
    };
    let mut columns = Vec::with_capacity(ground.len());
    for (c, &[g_lo, g_hi]) in ground.iter().enumerate() {
        let (x0, y0) = (
            origin.x + (c % nxu) as f64 * res,
            origin.y + (c / nxu) as f64 * res,
        );
        let kg = up(g_hi);
        let exempt = rules.exempt_xy_m.iter().any(|p| {
            let dx = p[0] - p[0].clamp(x0, x0 + res);
            let dy = p[1] - p[1].clamp(y0, y0 + res);
            dx * dx + dy * dy <= r2
        });
        let bottom = match rules.min_agl_m {
            Some(floor) if !exempt => up(g_hi + floor).max(kg),
            _ => kg,
        };
        let top = rules.max_agl_m.map_or(nz, |c| down(g_lo + c));
        report.ground_min_m = report.ground_min_m.min(g_lo);
        report.ground_max_m = report.ground_max_m.max(g_hi);
        report.ground_cells += u64::from(kg);
        report.floor_cells += u64::from(bottom - kg);
        report.ceiling_cells += u64::from(nz - top.max(bottom));
        columns.push((bottom, top));
    }
    let layer = nxu * nyu;
    for k in 0..nz {
        for (c, &(bottom, top)) in columns.iter().enumerate() {
            if k < bottom || k >= top {
                grid.set_flat(k as usize * layer + c, true);
            }
        }
    }
    Ok(report)
}

/// A `w × h` DEM of `pixel_m` pixels in UTM zone 32 north whose north-west centre is at
/// `north_west`: hills, a slope and a ridge, so columns see every kind of range.
fn utm_hills(w: u32, h: u32, pixel_m: f64, north_west: [f64; 2], area: bool) -> Dem {
    let heights = (0..h)
        .flat_map(|r| {
            (0..w).map(move |c| {
                let (x, y) = (f64::from(c) * pixel_m, f64::from(r) * pixel_m);
                (420.0
                    + 25.0 * (x / 90.0).sin() * (y / 130.0).cos()
                    + 0.05 * x
                    + 8.0 * (-(x - y).abs() / 40.0).exp()) as f32
            })
        })
        .collect();
    let crs = DemCrs::Utm {
        zone: 32,
        north: true,
    };
    Dem::from_heights(w, h, heights, crs, north_west, [pixel_m, pixel_m], area).unwrap()
}

/// The frame at UTM zone 32 north's `(easting, northing)`, altitude `alt_m`.
fn utm_frame(easting: f64, northing: f64, alt_m: f64) -> GeoFrame {
    // UTM is the frame's projection at the zone's meridian (9° E) scaled by 0.9996, with 500 km
    // false easting.
    let utm = GeoFrame::new(9.0, 0.0, 0.0).unwrap();
    let [lon, lat] = utm
        .to_lonlat((easting - 500_000.0) / 0.9996, northing / 0.9996)
        .unwrap();
    GeoFrame::new(lon, lat, alt_m).unwrap()
}

/// Some cells already occupied, so the build must keep them.
fn with_obstacles(mut grid: VoxelGrid) -> VoxelGrid {
    let [nx, ny, nz] = grid.dims();
    for k in 0..nz {
        for j in (0..ny).step_by(3) {
            for i in (0..nx).step_by(5) {
                if (i * 7 + j * 13 + k * 5) % 11 == 0 {
                    grid.set(crate::GridIndex::new(i, j, k), true).unwrap();
                }
            }
        }
    }
    grid
}

/// Builds with [`add_terrain`] and with [`reference`] and checks the two grids and reports are
/// the same bit for bit (errors too, and a failed build leaves the grid as it was).
fn assert_same_build(grid: &VoxelGrid, frame: &GeoFrame, dem: &Dem, rules: &AltitudeRules) {
    let (mut fast, mut slow) = (grid.clone(), grid.clone());
    let got = add_terrain(&mut fast, frame, dem, rules);
    let want = reference(&mut slow, frame, dem, rules);
    match (got, want) {
        (Ok(got), Ok(want)) => {
            // The ground's extremes are evaluated, not taken exactly: the same to rounding.
            for (g, w) in [
                (got.ground_min_m, want.ground_min_m),
                (got.ground_max_m, want.ground_max_m),
            ] {
                assert!((g - w).abs() <= 1e-9, "{got:?} vs {want:?}");
            }
            let exact = TerrainReport {
                ground_min_m: want.ground_min_m,
                ground_max_m: want.ground_max_m,
                ..got
            };
            assert_eq!(exact, want, "reports");
            assert!(fast.words() == slow.words(), "grids differ");
            assert!(want.ground_cells > 0, "{want:?}");
        }
        (Err(got), Err(want)) => {
            assert_eq!(got.to_string(), want.to_string());
            assert!(
                fast.words() == grid.words(),
                "a failed build changed the grid"
            );
        }
        (got, want) => panic!("{got:?} vs {want:?}"),
    }
}

fn rule_sets() -> Vec<AltitudeRules> {
    vec![
        AltitudeRules::default(),
        AltitudeRules::eu(),
        AltitudeRules {
            max_agl_m: Some(30.0),
            min_agl_m: Some(6.0),
            exempt_xy_m: vec![[40.0, 30.0], [180.0, 100.0]],
            exempt_radius_m: 12.0,
        },
    ]
}

#[test]
fn ceil_and_floor_within_match_the_library() {
    let values = [
        -3.5,
        -1.0,
        -1e-12,
        -0.0,
        0.0,
        1e-12,
        0.3,
        1.0,
        1.0 - 1e-16,
        7.5,
        39.999_999,
        40.0,
        40.2,
        1e300,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    for n in [1, 40, u32::MAX] {
        for &x in &values {
            let nf = f64::from(n);
            assert_eq!(
                ceil_within(x, n),
                x.ceil().clamp(0.0, nf) as u32,
                "⌈{x}⌉ in 0..={n}"
            );
            assert_eq!(
                floor_within(x, n),
                x.floor().clamp(0.0, nf) as u32,
                "⌊{x}⌋ in 0..={n}"
            );
        }
    }
}

#[test]
fn build_equals_the_reference_on_utm_hills() {
    // Three bands of columns whose runs start mid-word (211 × 157 is not a multiple of 64),
    // over a DEM 180 km west of the zone's meridian, where the grid is turned about 1.5° in the
    // DEM's pixels.
    let dem = utm_hills(30, 24, 20.0, [320_000.0, 6_650_000.0], true);
    let frame = utm_frame(320_040.0, 6_650_000.0 - 440.0, 380.0);
    let grid =
        with_obstacles(VoxelGrid::new([211, 157, 48], 2.5, Point3::new(0.0, 0.0, 10.0)).unwrap());
    for rules in rule_sets() {
        assert_same_build(&grid, &frame, &dem, &rules);
    }
}

#[test]
fn build_equals_the_reference_on_fine_and_coarse_grids() {
    let dem = utm_hills(30, 24, 20.0, [460_000.0, 5_260_000.0], false);
    let frame = utm_frame(460_020.0, 5_260_000.0 - 450.0, 400.0);
    // 0.7 m cells, 64 × 7 columns a layer: every run is whole words.
    let fine = VoxelGrid::new([64, 7, 120], 0.7, Point3::new(3.0, 2.0, 0.0)).unwrap();
    // 100 m cells: a lattice node at every corner.
    let coarse = VoxelGrid::new([5, 4, 9], 100.0, Point3::new(0.0, 0.0, -50.0)).unwrap();
    // Fewer columns than a word.
    let tiny = VoxelGrid::new([5, 3, 30], 2.0, Point3::new(100.0, 50.0, -10.0)).unwrap();
    for grid in [fine, coarse, tiny] {
        for rules in rule_sets() {
            assert_same_build(&with_obstacles(grid.clone()), &frame, &dem, &rules);
        }
    }
}

#[test]
fn build_equals_the_reference_on_a_wgs84_dem() {
    // 1/1200° pixels at 60° N: about 46 m east-west and 93 m north-south.
    let (w, h) = (40u32, 30u32);
    let heights = (0..w * h)
        .map(|n| {
            let (c, r) = (f64::from(n % w), f64::from(n / w));
            (90.0 + 30.0 * (c / 6.0).sin() * (r / 4.0).cos() + 0.5 * c) as f32
        })
        .collect();
    let step = 1.0 / 1200.0;
    let dem = Dem::from_heights(
        w,
        h,
        heights,
        DemCrs::Wgs84,
        [10.0, 60.0],
        [step, step],
        true,
    )
    .unwrap();
    let frame = GeoFrame::new(10.0 + 20.0 * step, 60.0 - 15.0 * step, 50.0).unwrap();
    let grid = with_obstacles(
        VoxelGrid::new([230, 181, 40], 3.0, Point3::new(-345.0, -600.0, 0.0)).unwrap(),
    );
    for rules in rule_sets() {
        assert_same_build(&grid, &frame, &dem, &rules);
    }
}

#[test]
fn build_equals_the_reference_around_and_on_voids() {
    let north_west = [460_000.0, 5_260_000.0];
    let (w, h) = (30, 24);
    let frame = utm_frame(460_040.0, 5_260_000.0 - 440.0, 400.0);
    let grid =
        with_obstacles(VoxelGrid::new([150, 110, 40], 2.0, Point3::new(0.0, 0.0, 0.0)).unwrap());
    let dem_with_void = |c: usize, r: usize| {
        let mut heights = utm_hills(w, h, 20.0, north_west, true).heights().to_vec();
        heights[r * w as usize + c] = f32::NAN;
        let crs = DemCrs::Utm {
            zone: 32,
            north: true,
        };
        Dem::from_heights(w, h, heights, crs, north_west, [20.0, 20.0], true).unwrap()
    };
    let rules = AltitudeRules::eu();
    // The grid covers pixels 2 to 17 east and 11 to 22 south: the void at pixel (1, 1) is
    // outside, the one at (10, 15) under it.
    assert_same_build(&grid, &frame, &dem_with_void(1, 1), &rules);
    assert_same_build(&grid, &frame, &dem_with_void(10, 15), &rules);
    // A grid over the DEM's outer half pixel, west of the first centres, where the edge heights
    // hold.
    let border = VoxelGrid::new([40, 30, 40], 2.0, Point3::new(-48.0, 0.0, 0.0)).unwrap();
    assert_same_build(&border, &frame, &dem_with_void(1, 1), &rules);
    // A grid reaching past the DEM's south edge.
    let past = VoxelGrid::new([40, 300, 10], 2.0, Point3::new(0.0, -200.0, 0.0)).unwrap();
    assert_same_build(&past, &frame, &dem_with_void(1, 1), &rules);
}

#[test]
fn build_equals_the_reference_on_flat_ground_at_a_cell_boundary() {
    // The ground is exactly on the boundary between two layers in every column, and the floor
    // and the ceiling too: where rounding decides, the build must decide as the reference does.
    let (w, h) = (12, 10);
    let crs = DemCrs::Utm {
        zone: 32,
        north: true,
    };
    let north_west = [460_000.0, 5_260_000.0];
    let dem =
        Dem::from_heights(w, h, vec![420.0; 120], crs, north_west, [20.0, 20.0], true).unwrap();
    let frame = utm_frame(460_020.0, 5_260_000.0 - 170.0, 400.0);
    // Cell boundaries are taken 10⁻⁹ of a cell early (`BOUNDARY_TOLERANCE`): at that offset the
    // ground's level rounds either way.
    let z0 = -super::BOUNDARY_TOLERANCE;
    let grid = VoxelGrid::new([70, 60, 50], 1.0, Point3::new(0.0, 0.0, z0)).unwrap();
    let rules = AltitudeRules {
        max_agl_m: Some(25.0),
        min_agl_m: Some(3.0),
        exempt_xy_m: vec![[10.0, 10.0]],
        exempt_radius_m: 5.0,
    };
    assert_same_build(&grid, &frame, &dem, &rules);
}
