//! Terrain builds side by side with the flat city they add to: the procedural 2 km × 2 km ×
//! 200 m city at 1 m (`Scene::city`, seed 0) voxelised flat, the same city with the ground of a
//! 30 m DEM and a 120 m ceiling above it, and a 10 km × 10 km DEM at 30 m built into a 30 m
//! grid. DEMs are synthetic hills in UTM zone 32 north, built in memory before timing. The city
//! with terrain builds the same city into the same grid first, so the terrain's cost is the
//! difference between the two.
//!
//! The `terrain` group times wall-clock; `terrain_cpu` times the same two city builds in the
//! process's CPU time (every thread's, from `/proc/self/task/*/schedstat`), which other work on a
//! shared machine moves less.
//!
//! Run with `cargo bench --bench geo`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use dastar::grid::geo::{AltitudeRules, Dem, DemCrs, GeoFrame, add_terrain};
use dastar::grid::{CityConfig, Scene, VoxelGrid};
use nalgebra::Point3;

/// Easting and northing of the DEMs' north-west pixel centre, metres (UTM 32N, near Zürich).
const NORTH_WEST: [f64; 2] = [460_000.0, 5_260_000.0];

/// A `size_m` square DEM of `pixel_m` pixels: hills 40 m high.
fn hills(size_m: f64, pixel_m: f64) -> Dem {
    let n = (size_m / pixel_m).ceil() as u32 + 2;
    let heights = (0..n)
        .flat_map(|r| {
            (0..n).map(move |c| {
                let (x, y) = (f64::from(c) * pixel_m, f64::from(r) * pixel_m);
                (420.0 + 20.0 * (x / 700.0).sin() * (y / 900.0).cos() + 20.0 * (x / 2500.0).cos())
                    as f32
            })
        })
        .collect();
    Dem::from_heights(
        n,
        n,
        heights,
        DemCrs::Utm {
            zone: 32,
            north: true,
        },
        NORTH_WEST,
        [pixel_m, pixel_m],
        true,
    )
    .expect("a valid DEM")
}

/// The frame whose origin is the DEM's north-west centre shifted `inset_m` east and
/// `size_m − inset_m` south: the grid's min corner sits `inset_m` inside the DEM.
fn frame(size_m: f64, inset_m: f64) -> GeoFrame {
    // Zone 32's meridian is 9° E; UTM is the frame's projection scaled by 0.9996 with 500 km
    // false easting, so its inverse gives the origin's longitude and latitude.
    let utm = GeoFrame::new(9.0, 0.0, 0.0).expect("zone meridian");
    let e = NORTH_WEST[0] + inset_m - 500_000.0;
    let n = NORTH_WEST[1] - size_m + inset_m;
    let [lon, lat] = utm
        .to_lonlat(e / 0.9996, n / 0.9996)
        .expect("inside the zone");
    GeoFrame::new(lon, lat, 400.0).expect("a valid origin")
}

fn city() -> VoxelGrid {
    let config = CityConfig {
        size_m: [2000.0, 2000.0, 200.0],
        ..CityConfig::default()
    };
    Scene::city(&config, 0)
        .and_then(|s| s.voxelize(1.0))
        .expect("the 2 km city builds")
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("terrain");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20));
    group.bench_function("flat_city_2km_1m", |b| b.iter(|| black_box(city())));
    let dem = hills(2300.0, 30.0);
    let city_frame = frame(2300.0, 100.0);
    let rules = AltitudeRules::eu();
    group.bench_function("city_2km_1m_with_terrain_dem_30m", |b| {
        b.iter(|| {
            let mut grid = city();
            add_terrain(&mut grid, &city_frame, &dem, &rules).expect("inside the DEM");
            black_box(grid)
        });
    });
    let wide = hills(10_300.0, 30.0);
    let wide_frame = frame(10_300.0, 150.0);
    group.bench_function("terrain_10km_dem_30m_grid_30m", |b| {
        b.iter(|| {
            let mut grid = VoxelGrid::new([334, 334, 10], 30.0, Point3::new(0.0, 0.0, -30.0))
                .expect("a small grid");
            add_terrain(&mut grid, &wide_frame, &wide, &rules).expect("inside the DEM");
            black_box(grid)
        });
    });
    group.finish();
}

/// The CPU time of every thread of this process so far (Linux; zero elsewhere).
fn cpu_time() -> Duration {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return Duration::ZERO;
    };
    let ns: u64 = tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum();
    Duration::from_nanos(ns)
}

/// `routine`'s CPU time over `iters` runs.
fn cpu_iters<T>(iters: u64, mut routine: impl FnMut() -> T) -> Duration {
    let start = cpu_time();
    for _ in 0..iters {
        black_box(routine());
    }
    cpu_time().saturating_sub(start)
}

fn bench_cpu(c: &mut Criterion) {
    let mut group = c.benchmark_group("terrain_cpu");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20));
    group.bench_function("flat_city_2km_1m", |b| {
        b.iter_custom(|iters| cpu_iters(iters, city));
    });
    let dem = hills(2300.0, 30.0);
    let city_frame = frame(2300.0, 100.0);
    let rules = AltitudeRules::eu();
    group.bench_function("city_2km_1m_with_terrain_dem_30m", |b| {
        b.iter_custom(|iters| {
            cpu_iters(iters, || {
                let mut grid = city();
                add_terrain(&mut grid, &city_frame, &dem, &rules).expect("inside the DEM");
                grid
            })
        });
    });
    group.finish();
}

criterion_group!(benches, bench, bench_cpu);
criterion_main!(benches);
