//! The run-wise ground ([`GroundPass::row_levels`]) against the per-column one
//! ([`GroundPass::row`] and [`Levels::column`]) on random DEMs, grids and frames, turned in the
//! DEM's pixels by up to some 5°.

use nalgebra::Point3;
use proptest::prelude::*;

use super::super::super::{AltitudeRules, Dem, DemCrs, GeoFrame};
use super::super::ground::{GroundPass, RowBuffers};
use super::super::mark::{Levels, RowOut};
use super::utm_frame;
use crate::VoxelGrid;

/// A `w × h` UTM 32N DEM of `pixel_m` pixels from `north_west`, heights `base + step · k` for
/// the `k` in `steps` (so with a coarse `step` many columns' ground lies on a level boundary).
fn dem(
    w: u32,
    h: u32,
    pixel_m: f64,
    north_west: [f64; 2],
    base: f64,
    step: f64,
    steps: &[u16],
) -> Dem {
    let heights = (0..(w * h) as usize)
        .map(|n| (base + step * f64::from(steps[n % steps.len()])) as f32)
        .collect();
    let crs = DemCrs::Utm {
        zone: 32,
        north: true,
    };
    Dem::from_heights(w, h, heights, crs, north_west, [pixel_m, pixel_m], true).unwrap()
}

fn rules(pick: u8) -> AltitudeRules {
    match pick % 4 {
        0 => AltitudeRules::default(),
        1 => AltitudeRules::eu(),
        2 => AltitudeRules {
            max_agl_m: Some(12.5),
            min_agl_m: Some(2.0),
            exempt_xy_m: vec![[15.0, 10.0], [60.0, 35.0]],
            exempt_radius_m: 9.0,
        },
        _ => AltitudeRules {
            max_agl_m: Some(7.0),
            min_agl_m: Some(0.5),
            ..AltitudeRules::default()
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    #[test]
    fn row_levels_equal_the_per_column_levels(
        (w, h) in (3u32..24, 3u32..24),
        pixel_m in 4.0f64..40.0,
        (base, step) in (-30.0f64..900.0, prop_oneof![Just(0.25), Just(0.05), 0.001f64..3.0]),
        steps in proptest::collection::vec(0u16..200, 1..600),
        // 330 km either side of the zone's meridian at 47° N or 59° N: turned up to about 5°.
        (easting, northing) in (170_000.0f64..830_000.0, prop_oneof![Just(5_260_000.0), Just(6_600_000.0)]),
        // Mostly inside the DEM, sometimes over its border.
        (inset_x, inset_y) in prop_oneof![4 => (0.02f64..0.2, 0.02f64..0.2), 1 => (-0.1f64..0.9, -0.1f64..0.9)],
        (nx, ny, nz) in (1u32..140, 1u32..20, 1u32..50),
        resolution_m in prop_oneof![Just(0.5), Just(1.0), 0.2f64..12.0],
        (z0, alt_m) in (prop_oneof![Just(0.0), -40.0f64..40.0], prop_oneof![Just(0.0), 0.0f64..900.0]),
        pick in any::<u8>(),
    ) {
        let dem = dem(w, h, pixel_m, [easting, northing], base, step, &steps);
        let (span_x, span_y) = (f64::from(w) * pixel_m, f64::from(h) * pixel_m);
        let frame: GeoFrame =
            utm_frame(easting + inset_x * span_x, northing - span_y + inset_y * span_y, alt_m);
        // At most about four fifths of the DEM across.
        let fit = |n: u32, span: f64| n.min((0.8 * span / resolution_m) as u32).max(1);
        let (nx, ny) = (fit(nx, span_x), fit(ny, span_y));
        let grid = VoxelGrid::new([nx, ny, nz], resolution_m, Point3::new(0.0, 0.0, z0)).unwrap();
        let rules = rules(pick);
        let Ok(pass) = GroundPass::new(&grid, &frame, &dem) else {
            return Ok(());
        };
        let levels = Levels::new(&grid, &rules);
        let (mut fast, mut slow) = (RowBuffers::default(), RowBuffers::default());
        let nx = nx as usize;
        let mut want = vec![[0.0; 2]; nx];
        for j in 0..ny as usize {
            // Segments from mid-row too, as a band's first row has.
            let i0 = if j % 3 == 2 { (j * 7) % nx } else { 0 };
            let want = &mut want[..nx - i0];
            let slow_result = pass.row(j, i0, &mut slow, want);
            let mut got = RowOut::default();
            let fast_result = pass.row_levels(j, i0..nx, &mut fast, &levels, &mut got);
            match (fast_result, slow_result) {
                (Ok(()), Ok(())) => {
                    prop_assert_eq!(got.ground.len(), want.len());
                    for (m, w) in want.iter().enumerate() {
                        let i = i0 + m;
                        let l = [got.ground[m], got.bottom[m], got.top[m]];
                        prop_assert_eq!(l, levels.column(i, j, *w), "column ({}, {})", i, j);
                    }
                    // The extremes are evaluated: the per-column ones to rounding.
                    let lowest = want.iter().map(|w| w[0]).fold(f64::INFINITY, f64::min);
                    let highest = want.iter().map(|w| w[1]).fold(f64::NEG_INFINITY, f64::max);
                    for (g, w) in [(got.ground_min_m, lowest), (got.ground_max_m, highest)] {
                        prop_assert!((g - w).abs() <= 1e-9 * (1.0 + w.abs()), "{} vs {}", g, w);
                    }
                }
                (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string()),
                (a, b) => prop_assert!(false, "row {}: {:?} vs {:?}", j, a, b),
            }
        }
    }
}
