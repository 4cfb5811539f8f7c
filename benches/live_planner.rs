//! Planner layers following the map: after one 64 × 1024 lidar scan (50 m range) is inserted
//! into an `OccupancyMap` of the 1 km × 1 km × 150 m `Scene::city` at 1 m (150 M cells),
//! `LivePlanner::update_from_map` brings the planner of the whole city in step (safety zone of
//! 1 m, free-space components, jump layouts), measured beside building the same planner from
//! scratch on the same snapshot (`to_voxel_grid`, inflation, `Planner::new`).
//!
//! The map already holds two scans taken 20 m and 10 m back along the same street; unknown space
//! is free for planning (the global route's policy, docs/design.md, decision 18). The timed
//! update reads the box the scan touched (that of the origin and the rays' ends cut at the
//! range; `box_of_scan` times finding it) from the occupancy map and lays it on the planner;
//! after each timed update the previous map's box is laid back, untimed, so every sample
//! updates from the same state. The scan is cast with
//! `VoxelGrid::cast_ray` on the true city; rays with no return end 60 m out, so they clear up
//! to the range and mark nothing. `snapshot_of_scan_box` times the update's first step alone:
//! reading the scan's box out of the occupancy map.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use dastar::grid::occupancy::{OccupancyMap, SensorModel};
use dastar::grid::{CellBox, CityConfig, GridIndex, Scene, UnknownSpace, VoxelGrid};
use dastar::nalgebra::{Point3, Vector3};
use dastar::planner::{LivePlanner, PlannerConfig};

#[path = "common/scan.rs"]
mod scan;

use scan::{RANGE_M, lidar_scan};

const RADIUS_M: f64 = 1.0;
const RES_M: f64 = 1.0;

/// A street: the first x from the map's middle where the cells from the ground to 15 m are free
/// for 25 m along x, at the middle's y.
fn street_origin(grid: &VoxelGrid) -> Point3<f64> {
    let j = grid.ny() / 2;
    let free = |i: u32| (0..15).all(|k| !grid.is_occupied(GridIndex::new(i, j, k)));
    let i = (grid.nx() / 2..grid.nx() - 25)
        .find(|&i| (i..i + 25).all(free))
        .expect("the city has a street");
    Point3::new(f64::from(i) + 0.3, f64::from(j) + 0.2, 2.1)
}

/// The box of cells a scan from `origin` touches: that of the origin and the rays' ends, each
/// ray cut at the range (a ray's cells lie in the box of its ends).
fn scan_box(map: &OccupancyMap, origin: Point3<f64>, points: &[Point3<f64>]) -> CellBox {
    let (mut lo, mut hi) = (origin, origin);
    for p in points {
        let d = p - origin;
        let end = origin + d * (RANGE_M / d.norm()).min(1.0);
        lo = lo.inf(&end);
        hi = hi.sup(&end);
    }
    let dims = map.dims();
    let cell = |v: f64, a: usize| ((v / RES_M).floor().max(0.0) as u32).min(dims[a] - 1);
    let first = [0, 1, 2].map(|a| cell(lo[a], a));
    let end = [0, 1, 2].map(|a| cell(hi[a], a) + 1);
    CellBox::new(GridIndex::from(first), [0, 1, 2].map(|a| end[a] - first[a]))
}

fn layers(c: &mut Criterion) {
    let config = CityConfig::default();
    let truth = Scene::city(&config, 7)
        .expect("valid city")
        .voxelize(RES_M)
        .expect("grid fits");
    let street = street_origin(&truth);
    let model = SensorModel {
        max_range_m: Some(RANGE_M),
        ..SensorModel::default()
    };
    let mut before = OccupancyMap::new(Point3::origin(), Point3::from(config.size_m), RES_M, model)
        .expect("valid map");
    for back_m in [20.0, 10.0] {
        let origin = street - Vector3::new(back_m, 0.0, 0.0);
        before
            .insert_scan(origin, &lidar_scan(&truth, origin))
            .expect("finite scan");
    }
    let mut after = before.clone();
    let points = lidar_scan(&truth, street);
    after.insert_scan(street, &points).expect("finite scan");
    let bx = scan_box(&after, street, &points);

    for (name, planner) in [
        ("jps", PlannerConfig::default()),
        ("density_aware", PlannerConfig::density_aware()),
    ] {
        let mut group = c.benchmark_group(format!("live_planner_city_1km_1m_{name}"));
        group
            .sample_size(10)
            .measurement_time(Duration::from_secs(20));
        group.bench_function("rebuild", |b| {
            b.iter(|| {
                let snapshot = after.to_voxel_grid(UnknownSpace::Free).expect("grid fits");
                black_box(LivePlanner::new(&snapshot, RADIUS_M, planner).expect("planner"))
            });
        });
        let snapshot = before.to_voxel_grid(UnknownSpace::Free).expect("grid fits");
        let mut live = LivePlanner::new(&snapshot, RADIUS_M, planner).expect("planner");
        drop(snapshot);
        let changed = live
            .update_from_map(&after, UnknownSpace::Free, bx)
            .expect("update");
        eprintln!("{name}: scan box {bx:?}, planned cells changed in {changed:?}");
        live.update_from_map(&before, UnknownSpace::Free, bx)
            .expect("update");
        group.bench_function("update_after_scan_64x1024_50m", |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let clock = Instant::now();
                    black_box(
                        live.update_from_map(&after, UnknownSpace::Free, bx)
                            .expect("update"),
                    );
                    total += clock.elapsed();
                    live.update_from_map(&before, UnknownSpace::Free, bx)
                        .expect("update");
                }
                total
            });
        });
        // Finding the scan's box from its points (outside the timed update: the map's insert
        // visits every point anyway).
        group.bench_function("box_of_scan", |b| {
            b.iter(|| black_box(scan_box(&after, street, black_box(&points))));
        });
        // The part of the update that reads the occupancy map, for telling it from the layers.
        group.bench_function("snapshot_of_scan_box", |b| {
            b.iter(|| {
                black_box(
                    after
                        .to_voxel_grid_in(bx.first, bx.dims, UnknownSpace::Free)
                        .expect("box fits"),
                )
            });
        });
        group.finish();
    }
}

criterion_group!(benches, layers);
criterion_main!(benches);
