//! Occupancy-map scan updates: one 64 × 1024 lidar scan (50 m range) inserted into a fresh
//! `OccupancyMap` at 0.2 m and at 0.5 m, and the online loop's scan: the default 16 × 1024
//! `LiDAR` (100 m) at 30 m over a 1 km `Scene::city` at 1 m, integrated up to 50 m into a map
//! that has already taken the scan once (so its blocks exist, as along a flight). The scan is cast with `VoxelGrid::cast_ray` from a
//! street crossing of a 300 m × 300 m × 80 m `Scene::city` (buildings up to 70 m) voxelised at 0.2 m; rays with no
//! return end 60 m out, so they clear up to the range and mark nothing. Compare with OctoMap
//! through `crates/py/benchmarks/occupancy_vs_octomap.py`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use dastar::grid::occupancy::{OccupancyMap, SensorModel};
use dastar::grid::{CityConfig, Scene};
use dastar::nalgebra::Point3;
use dastar::quadsim::{Lidar, LidarConfig, SensorPose};
use dastar::sensing::SensedWorld;

#[path = "common/scan.rs"]
mod scan;

use scan::{RANGE_M, lidar_scan};

/// The scan's origin and its 65 536 points.
fn city_scan() -> (Point3<f64>, Vec<Point3<f64>>) {
    let config = CityConfig {
        size_m: [300.0, 300.0, 80.0],
        max_height_m: 70.0,
        ..CityConfig::default()
    };
    let grid = Scene::city(&config, 7)
        .expect("valid city")
        .voxelize(0.2)
        .expect("grid fits");
    let origin = Point3::new(100.3, 150.2, 12.1);
    (origin, lidar_scan(&grid, origin))
}

fn scan_update(c: &mut Criterion) {
    let (origin, points) = city_scan();
    let mut group = c.benchmark_group("occupancy_scan_64x1024_50m");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    group.throughput(Throughput::Elements(points.len() as u64));
    for res in [0.2, 0.5] {
        let model = SensorModel {
            max_range_m: Some(RANGE_M),
            ..SensorModel::default()
        };
        let fresh = || {
            OccupancyMap::new(
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(300.0, 300.0, 80.0),
                res,
                model,
            )
            .expect("valid map")
        };
        group.bench_function(format!("insert_{res}m"), |b| {
            b.iter_batched(
                fresh,
                |mut map| {
                    map.insert_scan(origin, black_box(&points))
                        .expect("finite scan");
                    map
                },
                BatchSize::LargeInput,
            );
        });
    }
    group.finish();
}

/// The online loop's scan: the default lidar from a street crossing of the 1 km city at 1 m,
/// each return just inside the cell it hit, each ray without one ending past the map's range.
fn online_scan() -> (OccupancyMap, Point3<f64>, Vec<Point3<f64>>) {
    let config = CityConfig {
        size_m: [1000.0, 1000.0, 150.0],
        ..CityConfig::default()
    };
    let scene = Scene::city(&config, 0).expect("valid city");
    let grid = scene.voxelize(1.0).expect("grid fits");
    let pitch = config.block_m + config.street_m;
    let origin = Point3::new(4.0 * pitch + 0.5, 5.0 * pitch + 0.5, 30.5);
    let lidar = Lidar::new(LidarConfig::default()).expect("default lidar");
    let scan = lidar
        .scan(&SensedWorld::from(&grid), &SensorPose::new(origin), 0.0)
        .expect("finite scan");
    let range = 50.0;
    let points = lidar
        .directions()
        .iter()
        .zip(scan.ranges_m.iter().zip(&scan.hit))
        .map(|(d, (&r, &hit))| {
            if hit && r <= range {
                origin + d * (r + 0.01)
            } else {
                origin + d * (range * 1.01)
            }
        })
        .collect();
    let model = SensorModel {
        max_range_m: Some(range),
        ..SensorModel::default()
    };
    let map = OccupancyMap::new(grid.origin(), grid.max_corner(), 1.0, model).expect("valid map");
    (map, origin, points)
}

fn online_update(c: &mut Criterion) {
    let (mut map, origin, points) = online_scan();
    map.insert_scan(origin, &points).expect("finite scan");
    let mut group = c.benchmark_group("occupancy_online_scan_16x1024_1m");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(5));
    group.throughput(Throughput::Elements(points.len() as u64));
    group.bench_function("insert", |b| {
        b.iter_batched(
            || map.clone(),
            |mut map| {
                map.insert_scan(origin, black_box(&points))
                    .expect("finite scan");
                map
            },
            BatchSize::LargeInput,
        );
    });
    group.finish();
}

criterion_group!(benches, scan_update, online_update);
criterion_main!(benches);
