//! The MovingAI voxel benchmarks (`../shared/data/voxel-benchmarks/`): our octile A* under the
//! strict no-corner-cutting rule must reproduce every listed optimal cost.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use dastar::grid::{read_3dmap, read_3dscen};
use dastar::planner::{Algorithm, PlannerConfig};
use dastar::scenarios::{self, ScenarioResult};

/// The benchmark maps: `$DASTAR_DATA/voxel-benchmarks`, where `DASTAR_DATA` defaults to
/// `../shared/data` and a relative path is taken from the repository root. `None` when the folder
/// is missing, after one line on the terminal naming it (written past the test harness's
/// capture, so it shows); under `DASTAR_REQUIRE_DATA=1`, as in CI, a missing folder fails the
/// test instead, so nothing is skipped silently.
pub fn data_dir() -> Option<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let data = std::env::var_os("DASTAR_DATA")
        .map_or_else(|| root.join("../shared/data"), |d| root.join(d));
    let dir = data.join("voxel-benchmarks");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var("DASTAR_REQUIRE_DATA").as_deref() != Ok("1"),
        "benchmark data not found at {} (DASTAR_REQUIRE_DATA=1: set DASTAR_DATA)",
        dir.display()
    );
    let _ = writeln!(
        std::io::stderr(),
        "skipped: benchmark data not found at {} (set DASTAR_DATA)",
        dir.display()
    );
    None
}

/// Solves the selected scenarios of one map with `algorithm` and returns the results.
fn solve(
    dir: &Path,
    map: &str,
    every: usize,
    limit: Option<usize>,
    algorithm: Algorithm,
) -> Vec<ScenarioResult> {
    let grid = read_3dmap(dir.join(format!("{map}.3dmap"))).expect("benchmark map loads");
    let file = read_3dscen(dir.join(format!("{map}.3dmap.3dscen"))).expect("scenario file loads");
    assert_eq!(file.map_name, format!("{map}.3dmap"));
    let selected = scenarios::select(&file.scenarios, every, limit);
    let config = PlannerConfig {
        algorithm,
        ..scenarios::benchmark_config()
    };
    scenarios::solve(&grid, &selected, config, |_| {}).expect("valid config")
}

fn assert_all_match(map: &str, results: &[ScenarioResult], expected: usize) {
    assert_eq!(results.len(), expected);
    let bad: Vec<_> = results.iter().filter(|r| !r.matches()).take(5).collect();
    assert!(
        bad.is_empty(),
        "{map}: {} of {} differ from the listed optimum, e.g. {bad:?}",
        results.iter().filter(|r| !r.matches()).count(),
        results.len()
    );
}

#[test]
fn first_1000_of_simple_match_the_listed_optima() {
    let dir = data_dir_or_skip!();
    let results = solve(&dir, "Simple", 1, Some(1000), Algorithm::AStar);
    assert_all_match("Simple", &results, 1000);
}

#[test]
fn first_1000_of_complex_match_the_listed_optima() {
    let dir = data_dir_or_skip!();
    let results = solve(&dir, "Complex", 1, Some(1000), Algorithm::AStar);
    assert_all_match("Complex", &results, 1000);
}

#[test]
fn first_1000_of_simple_match_the_listed_optima_with_jump_point_search() {
    let dir = data_dir_or_skip!();
    let results = solve(&dir, "Simple", 1, Some(1000), Algorithm::Jps);
    assert_all_match("Simple", &results, 1000);
}

#[test]
fn first_1000_of_complex_match_the_listed_optima_with_jump_point_search() {
    let dir = data_dir_or_skip!();
    let results = solve(&dir, "Complex", 1, Some(1000), Algorithm::Jps);
    assert_all_match("Complex", &results, 1000);
}

/// Every 10th scenario of all five maps, 5,000 queries, by A* and by jump point search:
/// minutes in a release build, so it is run on demand with `make verify-benchmarks`.
#[test]
#[ignore = "5,000 queries on up to 89 M cells; run with `make verify-benchmarks`"]
fn every_tenth_scenario_of_all_five_maps_matches() {
    let dir = data_dir_or_skip!();
    for (map, algorithm) in ["Simple", "Complex", "DA1", "BC1", "A1"]
        .into_iter()
        .flat_map(|m| [(m, Algorithm::AStar), (m, Algorithm::Jps)])
    {
        let clock = std::time::Instant::now();
        let results = solve(&dir, map, 10, None, algorithm);
        let expanded: u64 = results.iter().map(|r| r.expanded).sum();
        let search_s: f64 = results.iter().map(|r| r.elapsed.as_secs_f64()).sum();
        println!(
            "{map} {algorithm:?}: {} scenarios, {} match; search {search_s:.2} s, {:.2} M expansions/s; wall {:.2} s",
            results.len(),
            results.iter().filter(|r| r.matches()).count(),
            expanded as f64 / search_s / 1e6,
            clock.elapsed().as_secs_f64()
        );
        assert_all_match(map, &results, 1000);
    }
}
