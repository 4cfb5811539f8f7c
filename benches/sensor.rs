//! Simulated lidar: one 64 × 1024 scan (±15°, 100 m) from a street crossing 20 m up in the
//! 1 km × 1 km × 150 m `Scene::city` (seed 0), cast into its 1 m voxel grid through
//! `IndexedGrid` level (each azimuth's beams walked as one fan through the columns) on 1 and on
//! 2 threads and pitched 3° (each ray through the block index) on 2 threads, through every cell
//! (`SensedWorld::Grid`) and into the city's boxes on 2 threads; and the time to build the
//! index (the columns; the blocks are marked on the first pitched scan, before the timing). The
//! set-up checks that 1 and 2 threads give the same scan.
//!
//! Run with `cargo bench --bench sensor`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dastar::grid::{CityConfig, Scene};
use dastar::nalgebra::Point3;
use dastar::quadsim::{Lidar, LidarConfig, SensorPose};
use dastar::sensing::{IndexedGrid, SensedWorld};

fn lidar_scan(c: &mut Criterion) {
    let config = CityConfig::default();
    let scene = Scene::city(&config, 0).expect("the default city builds");
    let grid = scene.voxelize(1.0).expect("the 1 km city fits at 1 m");
    let lidar = Lidar::new(LidarConfig {
        channels: 64,
        ..LidarConfig::default()
    })
    .expect("valid lidar");
    // Streets are centred on multiples of block + street; this crossing is mid-city.
    let pitch = config.block_m + config.street_m;
    let pose = SensorPose::new(Point3::new(5.0 * pitch + 0.3, 5.0 * pitch + 0.2, 20.0));
    let pools = [1, 2].map(|threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool")
    });
    let indexed = IndexedGrid::new(&grid);
    let grid_world = SensedWorld::from(&grid);
    let box_world = SensedWorld::from(&scene);
    let scans = pools
        .each_ref()
        .map(|pool| pool.install(|| lidar.scan(&indexed, &pose, 0.0).expect("finite pose")));
    assert_eq!(scans[0], scans[1], "1 and 2 threads give the same scan");
    let plain = lidar.scan(&grid_world, &pose, 0.0).expect("finite pose");
    assert_eq!(
        plain.hit, scans[0].hit,
        "the index finds the plain traversal's returns"
    );
    let pitched = pose.with_pitch(3f64.to_radians());
    assert_eq!(
        lidar
            .scan(&grid_world, &pitched, 0.0)
            .expect("finite pose")
            .hit,
        lidar
            .scan(&indexed, &pitched, 0.0)
            .expect("finite pose")
            .hit,
        "pitched, the block index finds the plain traversal's returns"
    );
    eprintln!(
        "64 × 1024 scan: {} returns of {} rays; {} boxes",
        scans[0].points.len(),
        lidar.ray_count(),
        scene.obstacles().len()
    );

    let mut group = c.benchmark_group("lidar_64x1024_city1km");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(5));
    group.throughput(Throughput::Elements(lidar.ray_count() as u64));
    for (pool, threads) in pools.iter().zip([1, 2]) {
        group.bench_function(format!("indexed_grid_1m_{threads}threads"), |b| {
            pool.install(|| b.iter(|| lidar.scan(black_box(&indexed), &pose, 0.0)));
        });
    }
    group.bench_function("indexed_grid_1m_pitched_2threads", |b| {
        pools[1].install(|| b.iter(|| lidar.scan(black_box(&indexed), &pitched, 0.0)));
    });
    group.bench_function("plain_grid_1m_2threads", |b| {
        pools[1].install(|| b.iter(|| lidar.scan(black_box(&grid_world), &pose, 0.0)));
    });
    group.bench_function("index_build_1m", |b| {
        b.iter(|| IndexedGrid::new(black_box(&grid)));
    });
    group.bench_function("boxes_2threads", |b| {
        pools[1].install(|| b.iter(|| lidar.scan(black_box(&box_world), &pose, 0.0)));
    });
    group.finish();
}

criterion_group!(benches, lidar_scan);
criterion_main!(benches);
