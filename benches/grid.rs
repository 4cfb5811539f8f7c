//! City-size grid operations: `VoxelGrid::inflate` at radii of 0.5 m and 2 m and
//! `VoxelGrid::density_map` on the city-like grid of `common/city.rs` (80 m blocks, 20 m streets,
//! random heights) at 1 m: 500 m × 500 m × 100 m (25 M cells) and a 2 km × 2 km × 200 m city
//! (800 M cells, about 1 s per inflation).
//!
//! Each grid is built only when one of its benchmarks runs, so
//! `cargo bench --bench grid -- 500m` stays quick. Peak memory is measured separately with
//! `/usr/bin/time -v target/release/examples/inflate_city` (see docs/performance.md).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use dastar::grid::{OutsideCells, VoxelGrid};

mod common;

/// The benchmarked cities: name, side and height in metres, all at 1 m.
const CITIES: [(&str, f64, f64); 2] = [("500m", 500.0, 100.0), ("2km", 2000.0, 200.0)];

fn city_ops(c: &mut Criterion) {
    for (name, side_m, height_m) in CITIES {
        let mut group = c.benchmark_group(format!("city_{name}"));
        group
            .sample_size(10)
            .sampling_mode(SamplingMode::Flat)
            .measurement_time(Duration::from_secs(if side_m > 1000.0 { 30 } else { 5 }));
        let cells = (side_m * side_m * height_m) as u64;
        group.throughput(Throughput::Elements(cells));
        let mut grid: Option<VoxelGrid> = None;
        let mut city = || {
            grid.get_or_insert_with(|| common::city::city_grid(side_m, height_m, 1.0, 7))
                .clone()
        };
        for radius_m in [0.5, 2.0] {
            group.bench_function(format!("inflate_{radius_m}m"), |b| {
                let g = city();
                b.iter(|| black_box(g.inflate(black_box(radius_m)).expect("valid radius")));
            });
        }
        group.bench_function("density_map", |b| {
            let g = city();
            b.iter(|| black_box(g.density_map(OutsideCells::Free)));
        });
        group.finish();
    }
}

criterion_group!(benches, city_ops);
criterion_main!(benches);
