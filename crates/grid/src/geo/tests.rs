use approx::assert_relative_eq;
use nalgebra::Point3;

use super::*;
use crate::{GridIndex, VoxelGrid};

#[test]
fn frame_round_trips_within_ten_kilometres() {
    let frame = GeoFrame::new(-122.4, 37.8, 12.0).unwrap();
    for &(x, y) in &[
        (10_000.0, 0.0),
        (0.0, -10_000.0),
        (-7071.0, 7071.0),
        (3.0, 4.0),
    ] {
        let [lon, lat] = frame.to_lonlat(x, y).unwrap();
        let p = frame.to_local(lon, lat, 50.0).unwrap();
        assert!(
            (p.x - x).abs() < 1e-6 && (p.y - y).abs() < 1e-6,
            "{p} vs {x} {y}"
        );
        assert_relative_eq!(p.z, 38.0);
    }
    let many = frame
        .to_geodetic_many(&[Point3::new(100.0, 200.0, 5.0)])
        .unwrap();
    let back = frame.to_local_many(&many).unwrap();
    assert!((back[0] - Point3::new(100.0, 200.0, 5.0)).norm() < 1e-6);
}

#[test]
fn frame_refuses_bad_coordinates() {
    assert!(matches!(
        GeoFrame::new(f64::NAN, 0.0, 0.0),
        Err(GeoError::LonLatOutOfRange { .. })
    ));
    assert!(matches!(
        GeoFrame::new(0.0, 0.0, f64::INFINITY),
        Err(GeoError::NonFinite { .. })
    ));
    let frame = GeoFrame::new(0.0, 0.0, 0.0).unwrap();
    assert!(matches!(
        frame.to_local(0.0, 95.0, 0.0),
        Err(GeoError::LonLatOutOfRange { .. })
    ));
    assert!(matches!(
        frame.to_local(0.0, 1.0, f64::NAN),
        Err(GeoError::NonFinite { .. })
    ));
    assert!(matches!(
        frame.to_lonlat(f64::NAN, 0.0),
        Err(GeoError::NonFinite { .. })
    ));
    assert!(matches!(
        frame.to_lonlat(1e9, 0.0),
        Err(GeoError::TooFarFromOrigin { .. })
    ));
}

fn two_by_two(area: bool) -> Dem {
    Dem::from_heights(
        2,
        2,
        vec![100.0, 200.0, 300.0, 400.0],
        DemCrs::Wgs84,
        [10.0, 50.001],
        [0.001, 0.001],
        area,
    )
    .unwrap()
}

#[test]
fn dem_is_exact_at_centres_and_bilinear_between() {
    let dem = two_by_two(false);
    assert_relative_eq!(dem.height_at_lonlat(10.0, 50.001).unwrap(), 100.0);
    assert_relative_eq!(
        dem.height_at_lonlat(10.001, 50.0).unwrap(),
        400.0,
        epsilon = 1e-6
    );
    // A quarter east and a quarter south of the north-west centre.
    let h = dem.height_at_lonlat(10.000_25, 50.000_75).unwrap();
    let expected = 0.75 * (0.75 * 100.0 + 0.25 * 200.0) + 0.25 * (0.75 * 300.0 + 0.25 * 400.0);
    assert_relative_eq!(h, expected, epsilon = 1e-6);
    assert!(matches!(
        dem.height_at_lonlat(9.9999, 50.0005),
        Err(GeoError::OutsideDem { .. })
    ));
    // Pixels that are areas extend half a pixel, at the edge's height.
    let area = two_by_two(true);
    assert_relative_eq!(area.height_at_lonlat(9.9996, 50.001).unwrap(), 100.0);
    assert!(area.height_at_lonlat(9.9994, 50.001).is_err());
}

#[test]
fn voids_are_errors_unless_filled() {
    let mut dem = Dem::from_heights(
        2,
        1,
        vec![5.0, f32::NAN],
        DemCrs::Wgs84,
        [0.0, 0.0],
        [1.0, 1.0],
        false,
    )
    .unwrap();
    assert_relative_eq!(dem.height_at_lonlat(0.0, 0.0).unwrap(), 5.0);
    assert!(matches!(
        dem.height_at_lonlat(0.5, 0.0),
        Err(GeoError::Void {
            column: 1,
            row: 0,
            ..
        })
    ));
    dem.fill_voids(7.0);
    assert_relative_eq!(dem.height_at_lonlat(0.5, 0.0).unwrap(), 6.0);
}

#[test]
fn bad_dems_are_refused() {
    let e = Dem::from_heights(
        3,
        3,
        vec![0.0; 8],
        DemCrs::Wgs84,
        [0.0, 0.0],
        [1.0, 1.0],
        false,
    );
    assert!(matches!(e, Err(GeoError::UnsupportedDem { .. })));
    let e = Dem::from_heights(
        1,
        1,
        vec![0.0],
        DemCrs::Wgs84,
        [0.0, 0.0],
        [0.0, 1.0],
        false,
    );
    assert!(matches!(e, Err(GeoError::UnsupportedDem { .. })));
    let e = Dem::from_heights(
        1,
        1,
        vec![0.0],
        DemCrs::Utm {
            zone: 61,
            north: true,
        },
        [0.0, 0.0],
        [1.0, 1.0],
        false,
    );
    assert!(matches!(e, Err(GeoError::UnsupportedDem { .. })));
    let e = Dem::from_heights(
        u32::MAX,
        u32::MAX,
        Vec::new(),
        DemCrs::Wgs84,
        [0.0; 2],
        [1.0; 2],
        false,
    );
    assert!(matches!(e, Err(GeoError::DemTooLarge { .. })));
}

/// A little-endian TIFF whose only directory declares `width × height` 16-bit pixels and no
/// pixel data at all.
fn tiff_declaring(width: u32, height: u32) -> Vec<u8> {
    let entries: [(u16, u16, u32, u32); 8] = [
        (256, 4, 1, width),  // ImageWidth
        (257, 4, 1, height), // ImageLength
        (258, 3, 1, 16),     // BitsPerSample
        (259, 3, 1, 1),      // Compression: none
        (262, 3, 1, 1),      // Photometric: black is zero
        (273, 4, 1, 0),      // StripOffsets
        (278, 4, 1, height), // RowsPerStrip
        (279, 4, 1, 0),      // StripByteCounts
    ];
    let mut out = b"II*\0".to_vec();
    out.extend_from_slice(&8u32.to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    for (tag, kind, count, value) in entries {
        out.extend_from_slice(&tag.to_le_bytes());
        out.extend_from_slice(&kind.to_le_bytes());
        out.extend_from_slice(&count.to_le_bytes());
        if kind == 3 {
            out.extend_from_slice(&(value as u16).to_le_bytes());
            out.extend_from_slice(&[0, 0]);
        } else {
            out.extend_from_slice(&value.to_le_bytes());
        }
    }
    out.extend_from_slice(&0u32.to_le_bytes());
    out
}

#[test]
fn a_huge_declared_geotiff_is_refused_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.tif");
    std::fs::write(&path, tiff_declaring(1 << 20, 1 << 20)).unwrap();
    let e = Dem::read(&path, &DemOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            GeoError::DemTooLarge {
                width: 1_048_576,
                ..
            }
        ),
        "{e}"
    );
    // A small one without GeoTIFF tags is not a DEM.
    std::fs::write(&path, tiff_declaring(4, 4)).unwrap();
    let e = Dem::read(&path, &DemOptions::default()).unwrap_err();
    assert!(
        matches!(e, GeoError::UnsupportedDem { .. } | GeoError::Io { .. }),
        "{e}"
    );
}

#[test]
fn hgt_tiles_are_placed_by_name_and_voids_kept() {
    let dir = tempfile::tempdir().unwrap();
    let n = 1201usize;
    let mut bytes = Vec::with_capacity(2 * n * n);
    for r in 0..n {
        for c in 0..n {
            let h: i16 = if (r, c) == (600, 600) {
                -32768
            } else {
                (r + 2 * c) as i16
            };
            bytes.extend_from_slice(&h.to_be_bytes());
        }
    }
    let path = dir.path().join("S12W077.hgt");
    std::fs::write(&path, &bytes).unwrap();
    let dem = Dem::read(&path, &DemOptions::default()).unwrap();
    assert_eq!((dem.width(), dem.height()), (1201, 1201));
    // The north-west sample is at (-77, -11); row r, column c at 3″ steps.
    assert_relative_eq!(dem.height_at_lonlat(-77.0, -11.0).unwrap(), 0.0);
    let step = 1.0 / 1200.0;
    let h = dem
        .height_at_lonlat(-77.0 + 10.0 * step, -11.0 - 3.0 * step)
        .unwrap();
    assert_relative_eq!(h, 23.0, epsilon = 1e-6);
    let void = dem.height_at_lonlat(-77.0 + 600.5 * step, -11.0 - 600.0 * step);
    assert!(matches!(
        void,
        Err(GeoError::Void {
            column: 600,
            row: 600,
            ..
        })
    ));
    let filled = Dem::read(
        &path,
        &DemOptions {
            void_fill_m: Some(0.0),
        },
    )
    .unwrap();
    assert!(
        filled
            .height_at_lonlat(-77.0 + 600.5 * step, -11.0 - 600.0 * step)
            .is_ok()
    );
    let wrong = dir.path().join("N47E008.hgt");
    std::fs::write(&wrong, &bytes[..1000]).unwrap();
    assert!(matches!(
        Dem::read(&wrong, &DemOptions::default()),
        Err(GeoError::UnsupportedDem { .. })
    ));
    let badname = dir.path().join("tile.hgt");
    std::fs::write(&badname, &bytes).unwrap();
    assert!(matches!(
        Dem::read(&badname, &DemOptions::default()),
        Err(GeoError::UnsupportedDem { .. })
    ));
}

/// A hilly UTM DEM at 60° N, 20 m pixels, 40 × 40 pixels, and a frame near its centre.
fn hills() -> (Dem, GeoFrame) {
    let (w, h) = (40u32, 40u32);
    let heights = (0..h)
        .flat_map(|r| {
            (0..w).map(move |c| {
                let (x, y) = (f64::from(c) * 20.0, f64::from(r) * 20.0);
                (300.0 + 25.0 * (x / 90.0).sin() * (y / 130.0).cos() + 0.05 * x) as f32
            })
        })
        .collect();
    let dem = Dem::from_heights(
        w,
        h,
        heights,
        DemCrs::Utm {
            zone: 35,
            north: true,
        },
        [500_000.0, 6_650_000.0],
        [20.0, 20.0],
        true,
    )
    .unwrap();
    // Centre of the DEM in lon/lat, found from the DEM's own inverse: the frame's inverse at the
    // UTM meridian (zone 35: 27° E) of (x, y) / k0.
    let probe = GeoFrame::new(27.0, 0.0, 0.0).unwrap();
    let [lon, lat] = probe
        .to_lonlat(390.0 / 0.9996, (6_650_000.0 - 390.0) / 0.9996)
        .unwrap();
    (dem, GeoFrame::new(lon, lat, 250.0).unwrap())
}

#[test]
fn free_cells_keep_every_rule_at_dense_samples() {
    let (dem, frame) = hills();
    let mut grid = VoxelGrid::new([150, 140, 60], 2.5, Point3::new(-180.0, -170.0, 20.0)).unwrap();
    let rules = AltitudeRules {
        max_agl_m: Some(60.0),
        min_agl_m: Some(12.0),
        exempt_xy_m: vec![[-150.0, -150.0]],
        exempt_radius_m: 15.0,
    };
    let report = add_terrain(&mut grid, &frame, &dem, &rules).unwrap();
    assert!(report.lattice_error_px < 1e-4, "{report:?}");
    assert!(report.ground_cells > 0 && report.floor_cells > 0 && report.ceiling_cells > 0);
    let [nx, ny, nz] = grid.dims();
    let mut free = 0;
    for j in (0..ny).step_by(3) {
        for i in (0..nx).step_by(3) {
            // Ground under a 4 × 4 sampling of the column's square (edges included).
            let mut grounds = Vec::new();
            for a in 0..4 {
                for b in 0..4 {
                    let x = -180.0 + (f64::from(i) + f64::from(a) / 3.0) * 2.5;
                    let y = -170.0 + (f64::from(j) + f64::from(b) / 3.0) * 2.5;
                    let exempt = (x + 150.0).hypot(y + 150.0) <= 15.0;
                    grounds.push((ground_z(&frame, &dem, x, y).unwrap(), exempt));
                }
            }
            let near_exempt = (0..=1).any(|a| {
                (0..=1).any(|b| {
                    let x = -180.0 + f64::from(i + a) * 2.5;
                    let y = -170.0 + f64::from(j + b) * 2.5;
                    (x + 150.0).hypot(y + 150.0) <= 15.0 + 2.5 * 1.5
                })
            });
            for k in 0..nz {
                if grid.is_occupied(GridIndex::new(i, j, k)) {
                    continue;
                }
                free += 1;
                let (z0, z1) = (20.0 + f64::from(k) * 2.5, 20.0 + f64::from(k + 1) * 2.5);
                for &(g, exempt) in &grounds {
                    assert!(z0 >= g - 1e-6, "cell {i} {j} {k} below ground {g}");
                    assert!(z1 - g <= 60.0 + 1e-6, "cell {i} {j} {k} above the ceiling");
                    if !exempt && !near_exempt {
                        assert!(z0 - g >= 12.0 - 1e-6, "cell {i} {j} {k} below the floor");
                    }
                }
            }
        }
    }
    assert!(free > 1000, "{free} free cells sampled");
}

#[test]
fn terrain_beyond_the_dem_is_an_error() {
    let (dem, frame) = hills();
    let mut grid = VoxelGrid::new([100, 10, 10], 10.0, Point3::new(0.0, 0.0, 0.0)).unwrap();
    let e = add_terrain(&mut grid, &frame, &dem, &AltitudeRules::default()).unwrap_err();
    assert!(matches!(e, GeoError::OutsideDem { .. }), "{e}");
    let bad = AltitudeRules {
        max_agl_m: Some(10.0),
        min_agl_m: Some(20.0),
        ..AltitudeRules::default()
    };
    assert!(matches!(
        add_terrain(&mut grid, &frame, &dem, &bad),
        Err(GeoError::InvalidSetting {
            name: "min_agl_m",
            ..
        })
    ));
}

#[test]
fn column_ground_is_the_exact_range_of_the_surface_over_each_square() {
    let (dem, frame) = hills();
    let (res, origin) = (2.5, Point3::new(-180.0, -170.0, 20.0));
    let grid = VoxelGrid::new([150, 140, 4], res, origin).unwrap();
    let ground = super::terrain::column_ground(&grid, &frame, &dem).unwrap();
    let [nx, ny, _] = grid.dims();
    // The surface rises at most about 0.35 m per metre, so between samples 0.31 m apart it
    // strays from them by well under 0.15 m.
    let (steps, tol) = (8, 0.15);
    for j in (0..ny).step_by(7) {
        for i in (0..nx).step_by(5) {
            let [lo, hi] = ground.ranges[(j * nx + i) as usize];
            let (mut seen_lo, mut seen_hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for a in 0..=steps {
                for b in 0..=steps {
                    let x = origin.x + (f64::from(i) + f64::from(a) / f64::from(steps)) * res;
                    let y = origin.y + (f64::from(j) + f64::from(b) / f64::from(steps)) * res;
                    let g = ground_z(&frame, &dem, x, y).unwrap();
                    (seen_lo, seen_hi) = (seen_lo.min(g), seen_hi.max(g));
                }
            }
            assert!(
                lo <= seen_lo + 1e-9 && hi >= seen_hi - 1e-9,
                "column {i} {j}: [{lo}, {hi}] misses [{seen_lo}, {seen_hi}]"
            );
            assert!(
                lo >= seen_lo - tol && hi <= seen_hi + tol,
                "column {i} {j}: [{lo}, {hi}] is wider than [{seen_lo}, {seen_hi}]"
            );
        }
    }
}
