//! Same inputs, same bits: the whole pipeline and its flights repeat exactly within a process and
//! across processes, and every file the program writes appears whole or not at all.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use dastar::fly::{FlyConfig, fly_comparison};
use dastar_grid::{Scene, UrbanSceneConfig};

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("dastar-determinism-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn fly_command(dir: &Path) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_dastar"));
    cmd.args(["compare", "--max-time", "120", "--out"]).arg(dir);
    cmd.stdout(Stdio::null()).stderr(Stdio::null());
    cmd
}

/// The files of `dir` by name, temporary files (`.name.XXXXXX.tmp…`) apart.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<(String, Vec<u8>)> = entries
        .map(|e| e.expect("a directory entry"))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|name| !name.starts_with('.'))
        .map(|name| {
            let bytes = std::fs::read(dir.join(&name)).expect("a finished file reads");
            (name, bytes)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_comparison_repeats_bit_for_bit_in_one_process() {
    let urban = UrbanSceneConfig::default();
    let scene = Scene::random_urban(&urban, 3).expect("a paper scene");
    let mut config = FlyConfig::default();
    config.sim.max_time_s = 120.0;
    let run = || fly_comparison(&scene, urban.start, urban.goal, &config).expect("it flies");
    let (a, b) = (run(), run());
    // `{:?}` prints every f64 in its shortest round-trip form, so equal text means equal bits.
    // The rows hold each variant's reference (the curve's samples), waypoints, metrics and whole
    // state log; search statistics are left out, as they carry wall-clock times.
    assert_eq!(format!("{:?}", a.rows), format!("{:?}", b.rows));
    assert_eq!(a.astar_raw.cells, b.astar_raw.cells);
    let (da, db) = (a.dastar.as_ref().unwrap(), b.dastar.as_ref().unwrap());
    assert_eq!(da.raw.cells, db.raw.cells);
    assert_eq!(
        format!("{:?}", da.trajectory),
        format!("{:?}", db.trajectory)
    );
}

#[test]
fn two_processes_write_identical_files() {
    let (a, b) = (scratch("a"), scratch("b"));
    assert!(fly_command(&a).status().expect("dastar runs").success());
    assert!(fly_command(&b).status().expect("dastar runs").success());
    let (fa, fb) = (files(&a), files(&b));
    let names: Vec<&str> = fa.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["flight.mcap", "flight.png"]);
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(x == y, "{name} differs between two runs");
    }
    std::fs::remove_dir_all(&a).expect("cleanup");
    std::fs::remove_dir_all(&b).expect("cleanup");
}

#[test]
fn an_interrupted_run_leaves_no_partial_file_under_a_final_name() {
    let reference = scratch("reference");
    let started = Instant::now();
    assert!(
        fly_command(&reference)
            .status()
            .expect("dastar runs")
            .success()
    );
    let took = started.elapsed();
    let complete = files(&reference);
    assert_eq!(complete.len(), 2);
    // Killed (SIGKILL: no clean-up runs) at fractions of a full run, most of them while the
    // files are being written near the end.
    for fraction in [0.3, 0.6, 0.8, 0.9, 0.95, 0.98] {
        let dir = scratch(&format!("killed-{fraction}"));
        let mut child = fly_command(&dir).spawn().expect("dastar starts");
        std::thread::sleep(Duration::from_secs_f64(took.as_secs_f64() * fraction));
        let _ = child.kill();
        child.wait().expect("the child is reaped");
        for (name, bytes) in files(&dir) {
            let whole = complete.iter().find(|(n, _)| *n == name);
            assert!(
                whole.is_some_and(|(_, b)| *b == bytes),
                "{name} is under its final name but is not the complete file (killed at {fraction})"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    std::fs::remove_dir_all(&reference).expect("cleanup");
}

// --- thread counts -----------------------------------------------------------------------------

/// A path's bits: cells, points, densities, cost and length (search counters carry wall times).
fn path_bits(result: &dastar::planner::Result<dastar::planner::PlannedPath>) -> String {
    match result {
        Ok(p) => format!(
            "{:?} {:?} {:?} {:?} {:?} {} {}",
            p.cells,
            p.points,
            p.d_obs,
            p.cost.to_bits(),
            p.length_m.to_bits(),
            p.stats.expanded,
            p.stats.generated
        ),
        Err(e) => format!("error: {e}"),
    }
}

/// `queries` planned one by one on a fresh planner, then by `plan_many` on 1, 2 and 3 threads
/// (each on a fresh planner, and once more on the planner the 2-thread batch warmed up): every
/// batch gives the one-by-one results bit for bit, in input order.
fn assert_batches_match_one_by_one(
    grid: &dastar::grid::VoxelGrid,
    config: dastar::planner::PlannerConfig,
    queries: &[(dastar::grid::GridIndex, dastar::grid::GridIndex)],
) {
    use dastar::planner::Planner;
    let mut single = Planner::new(grid, config).expect("a valid configuration");
    let one_by_one: Vec<String> = queries
        .iter()
        .map(|&(s, g)| path_bits(&single.plan(s, g)))
        .collect();
    assert!(
        one_by_one
            .iter()
            .filter(|r| !r.starts_with("error"))
            .count()
            * 2
            >= queries.len(),
        "most queries should find a path: {one_by_one:?}"
    );
    let mut warmed = Planner::new(grid, config).expect("a valid configuration");
    for threads in [1, 2, 3] {
        let mut fresh = Planner::new(grid, config).expect("a valid configuration");
        let batch: Vec<String> = fresh
            .plan_many(queries, threads)
            .iter()
            .map(path_bits)
            .collect();
        assert_eq!(batch, one_by_one, "plan_many on {threads} threads");
    }
    for threads in [2, 3, 2] {
        let again: Vec<String> = warmed
            .plan_many(queries, threads)
            .iter()
            .map(path_bits)
            .collect();
        assert_eq!(
            again, one_by_one,
            "plan_many on {threads} threads, reused workspaces"
        );
    }
}

/// `n` pairs of distinct free cells of `grid`, drawn by a fixed linear congruential sequence.
fn free_pairs(
    grid: &dastar::grid::VoxelGrid,
    n: usize,
    max_k: u32,
) -> Vec<(dastar::grid::GridIndex, dastar::grid::GridIndex)> {
    use dastar::grid::GridIndex;
    let [nx, ny, nz] = grid.dims();
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |m: u32| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        u32::try_from((state >> 33) % u64::from(m)).expect("below m")
    };
    let mut free = || loop {
        let c = GridIndex::new(next(nx), next(ny), next(nz.min(max_k)));
        if !grid.is_occupied(c) {
            return c;
        }
    };
    (0..n).map(|_| (free(), free())).collect()
}

#[test]
fn plan_many_on_any_thread_count_equals_one_by_one_on_a_benchmark_map() {
    use dastar::grid::read_3dmap;
    let dir = data_dir_or_skip!();
    let grid = read_3dmap(dir.join("Simple.3dmap")).expect("benchmark map loads");
    let scenarios = dastar::grid::read_3dscen(dir.join("Simple.3dmap.3dscen")).expect("scenarios");
    // Every 50th listed scenario: short and long queries alike.
    let queries: Vec<_> = scenarios
        .scenarios
        .iter()
        .step_by(50)
        .take(24)
        .map(|s| (s.start, s.goal))
        .collect();
    assert_eq!(queries.len(), 24);
    // The benchmark's octile A* (jump point search under `auto`) and Density-A* (edge costs).
    let benchmark = dastar::scenarios::benchmark_config();
    assert_batches_match_one_by_one(&grid, benchmark, &queries);
    let density = dastar::planner::PlannerConfig {
        heuristic: dastar::planner::Heuristic::Density,
        ..dastar::planner::PlannerConfig::default()
    };
    assert_batches_match_one_by_one(&grid, density, &queries);
}

#[test]
fn plan_many_on_any_thread_count_equals_one_by_one_on_a_city() {
    use dastar::grid::CityConfig;
    let config = CityConfig {
        size_m: [300.0, 300.0, 60.0],
        max_height_m: 50.0,
        ..CityConfig::default()
    };
    let city = Scene::city(&config, 11).expect("a city");
    let grid = city
        .voxelize(1.0)
        .and_then(|g| g.inflate(0.5))
        .expect("the city grid");
    // Street level and above the roofs; Density-A* as the pipeline runs it on cities.
    let queries = free_pairs(&grid, 12, 30);
    assert_batches_match_one_by_one(&grid, dastar::planner::PlannerConfig::default(), &queries);
}

/// `grid.inflate(radius)` run inside a rayon pool of `threads` threads.
fn inflate_on(
    threads: usize,
    grid: &dastar::grid::VoxelGrid,
    radius_m: f64,
) -> dastar::grid::VoxelGrid {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(|| grid.inflate(radius_m))
        .expect("a valid radius")
}

#[test]
fn inflation_is_the_same_on_one_two_and_three_threads() {
    use dastar::grid::CityConfig;
    let config = CityConfig {
        size_m: [240.0, 200.0, 70.0],
        max_height_m: 60.0,
        ..CityConfig::default()
    };
    let grid = Scene::city(&config, 5)
        .and_then(|c| c.voxelize(1.0))
        .expect("the city grid");
    // 0.5 and 3.7 m take the banded bit path (reach up to 24 cells), 30 m the tiled transform.
    for radius in [0.5, 3.7, 30.0] {
        let one = inflate_on(1, &grid, radius);
        assert!(
            one.occupied_count() > grid.occupied_count(),
            "{radius} m grows the grid"
        );
        for threads in [2, 3] {
            assert!(
                inflate_on(threads, &grid, radius) == one,
                "inflating by {radius} m on {threads} threads differs from 1 thread"
            );
        }
    }
}
