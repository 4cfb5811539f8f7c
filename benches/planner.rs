//! Planner benchmarks: our octile A* and the paper's Density-A* on seeded random urban maps, and
//! octile A* on the first 1,000 scenarios of the MovingAI `Simple` voxel map, each beside the
//! `pathfinding` crate's A* searching the same graph; and A* against jump point search on the
//! first 1,000 scenarios of `Complex`.
//!
//! The peer walks exactly our graph ([`Planner::successors`]: 26-connected, strict no corner
//! cutting, step lengths in metres) under the same octile heuristic, and its costs are checked
//! equal to ours on every query before anything is timed. Everything but the searches — scene
//! generation, voxelising, inflating, [`Planner::new`], reading maps, resolving cells — happens
//! outside the timed part. Throughput is in expansions, so criterion reports expansions per second;
//! the totals are also printed on standard error.
//!
//! Run with `cargo bench --bench planner`.

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use dastar::grid::nalgebra::Point3;
use dastar::grid::{GridIndex, Scene, UrbanSceneConfig, VoxelGrid, read_3dmap, read_3dscen};
use dastar::planner::{Algorithm, Planner, PlannerConfig};
use ordered_float::OrderedFloat;
use pathfinding::directed::astar::astar;

const SQRT2: f64 = std::f64::consts::SQRT_2;
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// Seeded maps per family.
const MAPS: u64 = 20;
/// Scenarios of `Simple` benchmarked.
const SCENARIOS: usize = 1000;
/// Most successors of a 26-connected cell.
const MAX_SUCCESSORS: usize = 26;
/// Relative tolerance between our cost and the peer's.
const PEER_TOLERANCE: f64 = 1e-9;
/// Relative tolerance against the scenario file's optimum, printed with 8 decimals.
const LISTED_TOLERANCE: f64 = 1e-6;

/// The MovingAI voxel benchmark files, next to the repository.
const DATA_DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/data/voxel-benchmarks/"
);

/// One start→goal query on one grid.
struct Query {
    grid: VoxelGrid,
    start: GridIndex,
    goal: GridIndex,
}

/// The obstacle-free 26-connected distance between `a` and `b`, metres:
/// `√3·d_min + √2·(d_mid − d_min) + (d_max − d_mid)` cells times the resolution.
fn octile_m(a: GridIndex, b: GridIndex, resolution_m: f64) -> f64 {
    let mut d = [a.i.abs_diff(b.i), a.j.abs_diff(b.j), a.k.abs_diff(b.k)];
    d.sort_unstable();
    let [min, mid, max] = d.map(f64::from);
    (SQRT3 * min + SQRT2 * (mid - min) + (max - mid)) * resolution_m
}

/// The `pathfinding` crate's A* over `planner`'s graph. Returns the cost in metres; adds one to
/// `expanded` per node expanded (each call of the successor function).
///
/// Successors are copied into a fixed array, so the peer pays for its own open list and hash map
/// but not for an allocation per expansion.
fn peer_cost(planner: &Planner, start: GridIndex, goal: GridIndex, expanded: &mut u64) -> f64 {
    let resolution_m = planner.grid().resolution_m();
    let mut buf = Vec::with_capacity(MAX_SUCCESSORS);
    let successors = |cell: &GridIndex| {
        *expanded += 1;
        planner.successors(*cell, &mut buf);
        debug_assert!(buf.len() <= MAX_SUCCESSORS, "more than 26 successors");
        let mut out = [(GridIndex::default(), OrderedFloat(0.0)); MAX_SUCCESSORS];
        for (slot, &(next, step_m)) in out.iter_mut().zip(&buf) {
            *slot = (next, OrderedFloat(step_m));
        }
        out.into_iter().take(buf.len())
    };
    let (_, cost) = astar(
        &start,
        successors,
        |cell| OrderedFloat(octile_m(*cell, goal, resolution_m)),
        |cell| *cell == goal,
    )
    .unwrap_or_else(|| panic!("pathfinding found no path from {start} to {goal}"));
    cost.0
}

fn relative_difference(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1.0)
}

/// Solves every query once with each planner and the peer, checks the peer's costs against
/// ours, and returns the expansion totals `(ours per planner, peer)`.
fn check(queries: &[Query], planners: &mut [Vec<Planner>], label: &str) -> (Vec<u64>, u64) {
    let mut totals = vec![0; planners.len()];
    let mut peer_total = 0;
    for (q, query) in queries.iter().enumerate() {
        let mut costs = Vec::with_capacity(planners.len());
        for (total, list) in totals.iter_mut().zip(planners.iter_mut()) {
            let path = list[q]
                .plan(query.start, query.goal)
                .unwrap_or_else(|e| panic!("{label}, query {q}: {e}"));
            *total += path.stats.expanded;
            costs.push(path.cost);
        }
        // The first planner is octile A*, the one the peer reproduces.
        let ours = costs[0];
        let peer = peer_cost(&planners[0][q], query.start, query.goal, &mut peer_total);
        assert!(
            relative_difference(ours, peer) <= PEER_TOLERANCE,
            "{label}, query {q}: our cost {ours} but pathfinding's {peer}"
        );
    }
    (totals, peer_total)
}

/// The seeded maps of one family, with start and goal cells resolved.
fn family_queries(size_m: [f64; 3], obstacles: usize, goal: Point3<f64>) -> Vec<Query> {
    let config = UrbanSceneConfig {
        size_m,
        obstacles,
        goal,
        ..UrbanSceneConfig::default()
    };
    (0..MAPS)
        .map(|seed| {
            let scene = Scene::random_urban(&config, seed)
                .unwrap_or_else(|e| panic!("scene, seed {seed}: {e}"));
            let grid = scene
                .voxelize(1.0)
                .and_then(|g| g.inflate(0.5))
                .unwrap_or_else(|e| panic!("grid, seed {seed}: {e}"));
            let start = grid
                .world_to_cell(config.start)
                .unwrap_or_else(|e| panic!("start, seed {seed}: {e}"));
            let goal = grid
                .world_to_cell(config.goal)
                .unwrap_or_else(|e| panic!("goal, seed {seed}: {e}"));
            Query { grid, start, goal }
        })
        .collect()
}

fn planners_for(queries: &[Query], config: PlannerConfig) -> Vec<Planner> {
    queries
        .iter()
        .map(|q| Planner::new(&q.grid, config).expect("the planner configuration validates"))
        .collect()
}

/// Times our planners on every query (one iteration = all queries).
fn bench_ours(
    group: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    queries: &[Query],
    planners: &mut [Planner],
    expansions: u64,
) {
    group.throughput(Throughput::Elements(expansions));
    group.bench_function(name, |b| {
        b.iter(|| {
            for (planner, q) in planners.iter_mut().zip(queries) {
                black_box(planner.plan(black_box(q.start), black_box(q.goal)).ok());
            }
        });
    });
}

/// Times the `pathfinding` peer on every query (one iteration = all queries).
fn bench_peer(
    group: &mut BenchmarkGroup<'_, WallTime>,
    queries: &[Query],
    planners: &[Planner],
    expansions: u64,
) {
    group.throughput(Throughput::Elements(expansions));
    group.bench_function("pathfinding-astar", |b| {
        b.iter(|| {
            let mut expanded = 0;
            for (planner, q) in planners.iter().zip(queries) {
                black_box(peer_cost(
                    planner,
                    black_box(q.start),
                    black_box(q.goal),
                    &mut expanded,
                ));
            }
            black_box(expanded);
        });
    });
}

/// The random urban families: 60×50×20 m with 5, 10 and 15 buildings, 100×100×20 m with 20.
fn families(c: &mut Criterion) {
    let small = UrbanSceneConfig::default();
    let cases = [
        ("60x50x20/obstacles=5", small.size_m, 5, small.goal),
        ("60x50x20/obstacles=10", small.size_m, 10, small.goal),
        ("60x50x20/obstacles=15", small.size_m, 15, small.goal),
        (
            "100x100x20/obstacles=20",
            [100.0, 100.0, 20.0],
            20,
            Point3::new(97.5, 97.5, 1.5),
        ),
    ];
    for (label, size_m, obstacles, goal) in cases {
        let queries = family_queries(size_m, obstacles, goal);
        let mut planners = vec![
            planners_for(
                &queries,
                PlannerConfig::default().with_algorithm(Algorithm::AStar),
            ),
            planners_for(&queries, PlannerConfig::paper_density()),
        ];
        let (totals, peer_total) = check(&queries, &mut planners, label);
        eprintln!(
            "{label}: {MAPS} maps, expansions A* {}, DA* {}, pathfinding {peer_total}; \
             pathfinding costs equal ours (1e-9 relative)",
            totals[0], totals[1]
        );
        let [astar_planners, density_planners] = &mut planners[..] else {
            unreachable!("two planner lists");
        };
        let mut group = c.benchmark_group(label);
        // One iteration takes 10–250 ms: flat sampling keeps 20 samples within the 5 s.
        group
            .sampling_mode(SamplingMode::Flat)
            .sample_size(20)
            .warm_up_time(Duration::from_secs(2))
            .measurement_time(Duration::from_secs(5));
        bench_ours(
            &mut group,
            "astar-octile",
            &queries,
            astar_planners,
            totals[0],
        );
        bench_ours(
            &mut group,
            "dastar-paper",
            &queries,
            density_planners,
            totals[1],
        );
        bench_peer(&mut group, &queries, astar_planners, peer_total);
        group.finish();
    }
}

/// Octile A* and the peer on the first 1,000 scenarios of `Simple`.
fn warframe(c: &mut Criterion) {
    let grid = read_3dmap(format!("{DATA_DIR}Simple.3dmap")).expect("Simple.3dmap reads");
    let file =
        read_3dscen(format!("{DATA_DIR}Simple.3dmap.3dscen")).expect("Simple.3dmap.3dscen reads");
    file.check_against(&grid)
        .expect("Simple's scenarios lie inside its map");
    let scenarios = &file.scenarios[..SCENARIOS.min(file.scenarios.len())];
    let astar = PlannerConfig::default().with_algorithm(Algorithm::AStar);
    let mut planner = Planner::new(&grid, astar).expect("default config");
    let resolution_m = grid.resolution_m();

    let (mut ours_total, mut peer_total) = (0, 0);
    for (row, s) in scenarios.iter().enumerate() {
        let path = planner
            .plan(s.start, s.goal)
            .unwrap_or_else(|e| panic!("Simple, scenario {row}: {e}"));
        ours_total += path.stats.expanded;
        let listed_m = s.optimal_cost * resolution_m;
        assert!(
            relative_difference(path.cost, listed_m) <= LISTED_TOLERANCE,
            "Simple, scenario {row}: our cost {} but the file lists {listed_m}",
            path.cost
        );
        let peer = peer_cost(&planner, s.start, s.goal, &mut peer_total);
        assert!(
            relative_difference(path.cost, peer) <= PEER_TOLERANCE,
            "Simple, scenario {row}: our cost {} but pathfinding's {peer}",
            path.cost
        );
    }
    eprintln!(
        "warframe/Simple/first-{}: expansions A* {ours_total}, pathfinding {peer_total}; \
         costs equal the listed optima (1e-6) and pathfinding's (1e-9)",
        scenarios.len()
    );

    let mut group = c.benchmark_group(format!("warframe/Simple/first-{}", scenarios.len()));
    // One iteration of the peer takes about half a second.
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(8));
    group.throughput(Throughput::Elements(ours_total));
    group.bench_function("astar-octile", |b| {
        b.iter(|| {
            for s in scenarios {
                black_box(planner.plan(black_box(s.start), black_box(s.goal)).ok());
            }
        });
    });
    group.throughput(Throughput::Elements(peer_total));
    group.bench_function("pathfinding-astar", |b| {
        b.iter(|| {
            let mut expanded = 0;
            for s in scenarios {
                black_box(peer_cost(
                    &planner,
                    black_box(s.start),
                    black_box(s.goal),
                    &mut expanded,
                ));
            }
            black_box(expanded);
        });
    });
    group.finish();
}

/// A* against jump point search on the first 1,000 scenarios of `Complex`, both checked
/// against the listed optima first.
fn jump_point_search(c: &mut Criterion) {
    let grid = read_3dmap(format!("{DATA_DIR}Complex.3dmap")).expect("Complex.3dmap reads");
    let file =
        read_3dscen(format!("{DATA_DIR}Complex.3dmap.3dscen")).expect("Complex.3dmap.3dscen reads");
    file.check_against(&grid)
        .expect("Complex's scenarios lie inside its map");
    let scenarios = &file.scenarios[..SCENARIOS.min(file.scenarios.len())];
    let label = format!("warframe/Complex/first-{}", scenarios.len());
    let mut group = c.benchmark_group(&label);
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(20));
    for (name, algorithm) in [
        ("astar-octile", Algorithm::AStar),
        ("jps-octile", Algorithm::Jps),
    ] {
        let config = PlannerConfig::default().with_algorithm(algorithm);
        let mut planner = Planner::new(&grid, config).expect("default config");
        let mut expanded = 0;
        for (row, s) in scenarios.iter().enumerate() {
            let path = planner
                .plan(s.start, s.goal)
                .unwrap_or_else(|e| panic!("Complex, scenario {row}: {e}"));
            expanded += path.stats.expanded;
            let listed_m = s.optimal_cost * grid.resolution_m();
            assert!(
                relative_difference(path.cost, listed_m) <= LISTED_TOLERANCE,
                "Complex, scenario {row}, {name}: cost {} but the file lists {listed_m}",
                path.cost
            );
        }
        eprintln!("{label}: {name} expands {expanded}; every cost equals the listed optimum");
        group.throughput(Throughput::Elements(expanded));
        group.bench_function(name, |b| {
            b.iter(|| {
                for s in scenarios {
                    black_box(planner.plan(black_box(s.start), black_box(s.goal)).ok());
                }
            });
        });
    }
    group.finish();
}

criterion_group!(benches, families, warframe, jump_point_search);
criterion_main!(benches);
