//! Search at city scale: octile A* against every Density-A* mode on the procedural
//! 1 km × 1 km × 150 m and 2 km × 2 km × 200 m cities at 1 m (`Scene::city`, seed 0, 0.5 m
//! safety zone), corner to corner at 30 m altitude and on 50 seeded random queries, and
//! `Planner::plan_many` on 1 and 2 threads.
//!
//! Modes:
//! - `octile_astar`: [`PlannerConfig::default`] with [`Algorithm::AStar`], the exact
//!   length-optimal search.
//! - `dastar_density_aware`: [`PlannerConfig::density_aware`], the path generator's default
//!   (penalties on edges, weighted A* of weight 1.5).
//! - `dastar_edge_cost`: [`PlannerConfig::density_cost`], exact for the penalised cost.
//! - `dastar_printed_eq5`: [`PlannerConfig::paper_density`], the paper's Eq. 5 as printed. It
//!   takes about 100 s and 0.8 GB per corner-to-corner query on the 1 km city, so it only runs
//!   with `DASTAR_BENCH_PRINTED=1` (and then only corner to corner on the 1 km city).
//! - `octile_jps`: jump point search on the same octile configuration (same optimal cost).
//!
//! - On the 2 km city the exact penalised search (over a minute per corner query) only runs with
//!   `DASTAR_BENCH_SLOW=1`.
//!
//! Every mode's planner is built (and its workspace warmed by one query) before timing; the
//! cities are generated, voxelised and inflated once. Each sample is one query (corner) or the
//! 50 queries (random); the expansions are printed on standard error with the first run.
//!
//! Run with `cargo bench --bench scale` (about 15 minutes on 2 cores), or one city with
//! `cargo bench --bench scale -- city1km`.

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, SamplingMode, criterion_group, criterion_main};
use dastar::grid::nalgebra::Point3;
use dastar::grid::{CityConfig, GridIndex, Scene, VoxelGrid};
use dastar::planner::{Algorithm, Planner, PlannerConfig};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// UAV radius of the safety zone, metres.
const UAV_RADIUS_M: f64 = 0.5;
/// Altitude of the corner-to-corner query, metres.
const CORNER_ALTITUDE_M: f64 = 30.5;
/// Random queries per city.
const RANDOM_QUERIES: usize = 50;
/// Highest altitude of a random endpoint, metres: below most roofs, so queries weave.
const RANDOM_MAX_ALTITUDE_M: f64 = 60.0;

/// The searched grid of a city: `size_m` square, `height_m` tall, seed 0, inflated.
fn city(size_m: f64, height_m: f64) -> VoxelGrid {
    let config = CityConfig {
        size_m: [size_m, size_m, height_m],
        ..CityConfig::default()
    };
    Scene::city(&config, 0)
        .and_then(|scene| scene.voxelize(1.0))
        .and_then(|grid| grid.inflate(UAV_RADIUS_M))
        .expect("the default city builds")
}

/// The corner-to-corner query at [`CORNER_ALTITUDE_M`].
fn corner_query(grid: &VoxelGrid) -> (GridIndex, GridIndex) {
    let far = grid.max_corner();
    let cell = |x: f64, y: f64| {
        grid.world_to_cell(Point3::new(x, y, CORNER_ALTITUDE_M))
            .expect("corner inside the city")
    };
    (cell(2.5, 2.5), cell(far.x - 2.5, far.y - 2.5))
}

/// [`RANDOM_QUERIES`] seeded queries between free cells below [`RANDOM_MAX_ALTITUDE_M`] that
/// octile A* can join.
fn random_queries(grid: &VoxelGrid) -> Vec<(GridIndex, GridIndex)> {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut astar = Planner::new(grid, PlannerConfig::default()).expect("default config");
    let [nx, ny, _] = grid.dims();
    let top = (RANDOM_MAX_ALTITUDE_M / grid.resolution_m()) as u32;
    let mut out = Vec::with_capacity(RANDOM_QUERIES);
    let free = |rng: &mut ChaCha8Rng| loop {
        let c = GridIndex::new(
            rng.random_range(0..nx),
            rng.random_range(0..ny),
            rng.random_range(0..top),
        );
        if !grid.is_occupied(c) {
            return c;
        }
    };
    while out.len() < RANDOM_QUERIES {
        let (s, g) = (free(&mut rng), free(&mut rng));
        if astar.plan(s, g).is_ok() {
            out.push((s, g));
        }
    }
    out
}

/// The planner configurations compared.
fn modes() -> Vec<(&'static str, PlannerConfig)> {
    let mut out = vec![
        (
            "octile_astar",
            PlannerConfig::default().with_algorithm(Algorithm::AStar),
        ),
        (
            "octile_jps",
            PlannerConfig::default().with_algorithm(Algorithm::Jps),
        ),
        ("dastar_density_aware", PlannerConfig::density_aware()),
        ("dastar_edge_cost", PlannerConfig::density_cost()),
    ];
    if std::env::var_os("DASTAR_BENCH_PRINTED").is_some() {
        out.push(("dastar_printed_eq5", PlannerConfig::paper_density()));
    }
    out
}

/// Whether the command line's filters (the arguments that are not flags) could select a
/// benchmark of `name`, so that a filtered run skips building the other city.
fn wanted(name: &str) -> bool {
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    filters.is_empty()
        || filters
            .iter()
            .any(|f| f.contains(name) || name.contains(f.as_str()))
}

/// A group for queries of milliseconds to seconds: ten flat samples in about a second.
fn slow_group(c: &mut Criterion, name: String) -> BenchmarkGroup<'_, WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(1));
    group
}

fn bench_city(c: &mut Criterion, name: &str, size_m: f64, height_m: f64) {
    if !wanted(name) {
        return;
    }
    let grid = city(size_m, height_m);
    let corner = corner_query(&grid);
    let random = random_queries(&grid);
    for (mode, config) in modes() {
        if mode == "dastar_printed_eq5" && name != "city1km" {
            continue;
        }
        // The exact penalised search takes over a minute per corner query on the 2 km city.
        if mode == "dastar_edge_cost"
            && name == "city2km"
            && std::env::var_os("DASTAR_BENCH_SLOW").is_none()
        {
            continue;
        }
        let mut planner = Planner::new(&grid, config).expect("valid config");
        let first = planner.plan(corner.0, corner.1).expect("corners connect");
        eprintln!(
            "{name} corner {mode}: {} expanded, cost {:.2}, length {:.1} m, {:.1} ms",
            first.stats.expanded,
            first.cost,
            first.length_m,
            first.stats.elapsed.as_secs_f64() * 1e3
        );
        let mut group = slow_group(c, format!("{name}/corner"));
        group.bench_function(mode, |b| {
            b.iter(|| black_box(planner.plan(corner.0, corner.1).expect("corners connect")));
        });
        group.finish();
        if mode == "dastar_printed_eq5" {
            continue;
        }
        let expanded: u64 = random
            .iter()
            .map(|&(s, g)| planner.plan(s, g).map_or(0, |p| p.stats.expanded))
            .sum();
        eprintln!("{name} random {mode}: {expanded} expanded over {RANDOM_QUERIES} queries");
        let mut group = slow_group(c, format!("{name}/random{RANDOM_QUERIES}"));
        group.bench_function(mode, |b| {
            b.iter(|| {
                for &(s, g) in &random {
                    black_box(planner.plan(s, g).expect("connected"));
                }
            });
        });
        group.finish();
    }
    // Batches: the same queries on 1 and 2 threads, results checked identical first.
    let mut planner = Planner::new(&grid, PlannerConfig::density_aware()).expect("valid config");
    let one = planner.plan_many(&random, 1);
    let two = planner.plan_many(&random, 2);
    for (a, b) in one.iter().zip(&two) {
        let (a, b) = (
            a.as_ref().expect("connected"),
            b.as_ref().expect("connected"),
        );
        assert_eq!(
            a.cells, b.cells,
            "plan_many results differ between thread counts"
        );
        assert_eq!(a.cost.to_bits(), b.cost.to_bits());
    }
    let mut group = slow_group(c, format!("{name}/plan_many{RANDOM_QUERIES}"));
    for threads in [1, 2] {
        group.bench_function(format!("density_aware_threads{threads}"), |b| {
            b.iter(|| black_box(planner.plan_many(&random, threads)));
        });
    }
    group.finish();
}

fn city1km(c: &mut Criterion) {
    bench_city(c, "city1km", 1000.0, 150.0);
}

fn city2km(c: &mut Criterion) {
    bench_city(c, "city2km", 2000.0, 200.0);
}

criterion_group!(benches, city1km, city2km);
criterion_main!(benches);
