//! Path-generator benchmarks: everything after the search — simplification, density-weighted
//! NURBS fit, certification of the swept UAV sphere (with α raising and refinement when needed)
//! and the time-optimal speed profile — on the paper's 60×50×20 m maps with 10 buildings, and
//! NURBS evaluation of 10,000 points.
//!
//! Ten seeded scenes (seeds 0–9); the Density-A* paths are planned once, outside the timed part.
//! One iteration generates the curve (and profile) of all ten paths, so the time per path is the
//! reported time divided by 10 (criterion also reports it as a throughput in paths per second).
//! Targets: under 5 ms per path for the whole generator, under 1 ms for 10,000 points.
//!
//! The city group generates one corner-to-corner path across the 1 km `Scene::city` (seed 0,
//! 1 m cells, planned once outside the timed part): simplify, fit and certify.
//!
//! Run with `cargo bench --bench pipeline`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use dastar::nalgebra::Point3;
use dastar::planner::PlannedPath;

#[path = "common/city_path.rs"]
mod city_path;
#[path = "common/paper_paths.rs"]
mod paper_paths;
use city_path::city_corner;
use paper_paths::{SCENES, scenes};

/// Points evaluated in the NURBS benchmark.
const POINTS: usize = 10_000;

fn path_generator(c: &mut Criterion) {
    let scenes = scenes();
    let raws: Vec<PlannedPath> = scenes.iter().map(|(_, raw)| raw.clone()).collect();
    let mut group = c.benchmark_group("path-generator/60x50x20-10-obstacles");
    group.sample_size(30);
    group.measurement_time(Duration::from_secs(10));
    group.throughput(Throughput::Elements(SCENES));

    group.bench_function("10-paths/simplify+fit+certify+speed", |b| {
        b.iter_batched(
            || raws.clone(),
            |raws| {
                for ((pipeline, _), raw) in scenes.iter().zip(raws) {
                    let path = pipeline.smooth_path(raw).expect("certifies");
                    let trajectory = pipeline.speed_profile(&path.curve).expect("solves");
                    black_box((path, trajectory));
                }
            },
            BatchSize::SmallInput,
        );
    });
    group.bench_function("10-paths/simplify+fit+certify", |b| {
        b.iter_batched(
            || raws.clone(),
            |raws| {
                for ((pipeline, _), raw) in scenes.iter().zip(raws) {
                    black_box(pipeline.smooth_path(raw).expect("certifies"));
                }
            },
            BatchSize::SmallInput,
        );
    });
    let curves: Vec<_> = scenes
        .iter()
        .zip(&raws)
        .map(|((pipeline, _), raw)| pipeline.smooth_path(raw.clone()).expect("certifies").curve)
        .collect();
    group.bench_function("10-paths/speed-profile", |b| {
        b.iter(|| {
            for ((pipeline, _), curve) in scenes.iter().zip(&curves) {
                black_box(pipeline.speed_profile(curve).expect("solves"));
            }
        });
    });
    group.finish();
}

fn city_path_generator(c: &mut Criterion) {
    let (pipeline, raw) = city_corner();
    let mut group = c.benchmark_group("path-generator/city-1km");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    group.bench_function("corner-to-corner/simplify+fit+certify", |b| {
        b.iter_batched(
            || raw.clone(),
            |raw| black_box(pipeline.smooth_path(raw).expect("certifies")),
            BatchSize::SmallInput,
        );
    });
    group.finish();
}

fn nurbs_evaluation(c: &mut Criterion) {
    let scenes = scenes();
    let (pipeline, raw) = &scenes[0];
    let curve = pipeline.smooth_path(raw.clone()).expect("certifies").curve;
    let (u0, u1) = curve.domain();
    let params: Vec<f64> = (0..POINTS)
        .map(|j| u0 + (u1 - u0) * j as f64 / (POINTS - 1) as f64)
        .collect();
    let mut out = vec![Point3::origin(); POINTS];
    let mut group = c.benchmark_group("nurbs");
    group.throughput(Throughput::Elements(POINTS as u64));
    group.bench_function(
        format!(
            "evaluate-10000-points/degree-{}-{}-control-points",
            curve.degree(),
            curve.control_points().len()
        ),
        |b| {
            b.iter(|| {
                curve
                    .evaluate_into(black_box(&params), &mut out)
                    .expect("parameters in the domain");
                black_box(&out);
            });
        },
    );
    group.finish();
}

criterion_group!(
    benches,
    path_generator,
    city_path_generator,
    nurbs_evaluation
);
criterion_main!(benches);
