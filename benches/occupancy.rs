//! Occupancy-map scan updates: one 64 × 1024 lidar scan (50 m range) inserted into a fresh
//! `OccupancyMap` at 0.2 m and at 0.5 m. The scan is cast with `VoxelGrid::cast_ray` from a
//! street crossing of a 300 m × 300 m × 80 m `Scene::city` (buildings up to 70 m) voxelised at 0.2 m; rays with no
//! return end 60 m out, so they clear up to the range and mark nothing. Compare with OctoMap
//! through `crates/py/benchmarks/occupancy_vs_octomap.py`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use dastar::grid::occupancy::{OccupancyMap, SensorModel};
use dastar::grid::{CityConfig, Scene};
use dastar::nalgebra::{Point3, Vector3};

const CHANNELS: usize = 64;
const AZIMUTHS: usize = 1024;
const RANGE_M: f64 = 50.0;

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
    let mut points = Vec::with_capacity(CHANNELS * AZIMUTHS);
    for c in 0..CHANNELS {
        let el = (-25.0 + 40.0 * c as f64 / (CHANNELS - 1) as f64).to_radians();
        for a in 0..AZIMUTHS {
            let az = (a as f64 * 360.0 / AZIMUTHS as f64 + 0.37).to_radians();
            let dir = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            let hit = grid
                .cast_ray(origin, origin + dir * RANGE_M)
                .expect("finite ray");
            // A return lies just inside the surface it hit.
            points.push(hit.map_or(origin + dir * 60.0, |h| h.point + dir * 0.01));
        }
    }
    (origin, points)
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

criterion_group!(benches, scan_update);
criterion_main!(benches);
