//! The memory of a map that fills in along a 1 km flight, and of a planner on it: a 1 km × 1 km ×
//! 150 m `OccupancyMap` at 0.5 m takes a 64 × 1024 lidar scan (50 m range) every 10 m along one
//! street of the 1 km `Scene::city` (seed 0), at 10 m altitude; then the whole belief, unknown as
//! free, becomes a planning grid and a `LivePlanner` with the 0.5 m safety zone.
//!
//! `cargo run --release --example map_memory -- [resolution_m]`
//!
//! Prints the resident memory (`VmRSS`, and the peak `VmHWM`) after each step. The true city is
//! voxelised at 1 m for the scans and stays in memory, so the map's and the planner's share is
//! the growth beyond the first line.

use std::time::Instant;

use dastar::grid::occupancy::{OccupancyMap, SensorModel};
use dastar::grid::{CityConfig, Scene, UnknownSpace};
use dastar::nalgebra::Point3;
use dastar::planner::{LivePlanner, PlannerConfig};

#[path = "../benches/common/scan.rs"]
mod scan;

/// `VmRSS` and `VmHWM` of this process, bytes; 0 where `/proc` is missing.
fn rss_bytes() -> (u64, u64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
            .map_or(0, |kb| kb * 1024)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

fn report(step: &str, started: Instant) {
    let (rss, peak) = rss_bytes();
    println!(
        "{step:<44} {:>8.1} MB now {:>8.1} MB peak {:>7.2} s",
        rss as f64 / 1e6,
        peak as f64 / 1e6,
        started.elapsed().as_secs_f64()
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let resolution_m: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(0.5);
    let started = Instant::now();
    let config = CityConfig::default();
    let truth = Scene::city(&config, 0)?.voxelize(1.0)?;
    report("true city at 1 m (for the scans)", started);

    let model = SensorModel {
        max_range_m: Some(scan::RANGE_M),
        ..SensorModel::default()
    };
    let [sx, sy, sz] = config.size_m;
    let mut belief = OccupancyMap::new(
        Point3::origin(),
        Point3::new(sx, sy, sz),
        resolution_m,
        model,
    )?;
    report("empty belief map", started);
    // The first street between blocks: they repeat every block + street from half a street in.
    let street_y = config.block_m + config.street_m;
    for step in 0..=100 {
        let origin = Point3::new(10.0 * f64::from(step).min(99.9), street_y, 10.0);
        let points = scan::lidar_scan(&truth, origin);
        belief.insert_scan(origin, &points)?;
    }
    report(
        &format!(
            "after 101 scans ({} cells, {:.1} MB held)",
            belief.observed_cells(),
            belief.memory_bytes() as f64 / 1e6
        ),
        started,
    );

    let grid = belief.to_voxel_grid(UnknownSpace::Free)?;
    report(
        &format!("belief as a planning grid ({} cells)", grid.cell_count()),
        started,
    );
    let planner = LivePlanner::new(&grid, 0.5, PlannerConfig::default())?;
    report("LivePlanner with its layers", started);
    drop((planner, grid));
    Ok(())
}
