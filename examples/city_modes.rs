//! Plans corner to corner across a procedural city with octile A*, jump point search and each
//! Density-A* mode and prints time, expansions and cost: a quick look before
//! `cargo bench --bench scale`. Times are the first query on a fresh planner (its workspace
//! pages still to be touched) and the median of the next [`REPEATS`].
//!
//! `cargo run --release --example city_modes -- [size_m] [height_m] [seed] [weight...]`
//! (defaults 1000 150 0; extra arguments are weights of the density-aware mode to try).

use std::time::Instant;

/// Queries timed after the first, per mode.
const REPEATS: usize = 5;

use dastar::grid::CityConfig;
use dastar::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let size: f64 = args.next().map_or(Ok(1000.0), |a| a.parse())?;
    let height: f64 = args.next().map_or(Ok(150.0), |a| a.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |a| a.parse())?;
    let weights: Vec<f64> = args.map(|a| a.parse()).collect::<Result<_, _>>()?;

    let config = CityConfig {
        size_m: [size, size, height],
        ..CityConfig::default()
    };
    let clock = Instant::now();
    let scene = Scene::city(&config, seed)?;
    let raw = scene.voxelize(1.0)?;
    let t_raster = clock.elapsed();
    let clock = Instant::now();
    let grid = raw.inflate(0.5)?;
    let t_inflate = clock.elapsed();
    let (start, goal) = (
        Point3::new(2.5, 2.5, 30.5),
        Point3::new(size - 2.5, size - 2.5, 30.5),
    );
    println!(
        "city {size}×{size}×{height} m, {} buildings, {} cells, voxelize {:.2} s, inflate {:.2} s",
        scene.obstacles().len(),
        grid.cell_count(),
        t_raster.as_secs_f64(),
        t_inflate.as_secs_f64()
    );
    let mut modes = vec![
        (
            "octile A*".to_owned(),
            PlannerConfig::default().with_algorithm(Algorithm::AStar),
        ),
        (
            "octile JPS".to_owned(),
            PlannerConfig::default().with_algorithm(Algorithm::Jps),
        ),
        (
            "DA* edge costs (exact)".to_owned(),
            PlannerConfig::density_cost(),
        ),
        (
            "DA* density-aware".to_owned(),
            PlannerConfig::density_aware(),
        ),
    ];
    for w in weights {
        modes.push((
            format!("DA* edge costs, weight {w}"),
            PlannerConfig {
                weight: w,
                ..PlannerConfig::density_cost()
            },
        ));
    }
    if std::env::var_os("PRINTED").is_some() {
        modes.push((
            "DA* printed Eq. 5".to_owned(),
            PlannerConfig::paper_density(),
        ));
    }
    let mut exact_cost = None;
    for (name, planner_config) in modes {
        let clock = Instant::now();
        let mut planner = Planner::new(&grid, planner_config)?;
        let t_new = clock.elapsed();
        let path = planner.plan_world(start, goal)?;
        let mut again: Vec<f64> = (0..REPEATS)
            .map(|_| {
                planner
                    .plan_world(start, goal)
                    .map(|p| p.stats.elapsed.as_secs_f64() * 1e3)
            })
            .collect::<Result<_, _>>()?;
        again.sort_by(f64::total_cmp);
        if name.starts_with("DA* edge costs (exact)") {
            exact_cost = Some(path.cost);
        }
        let ratio = exact_cost.map_or(String::new(), |c| format!("{:.4}", path.cost / c));
        println!(
            "{name:<24} first {:>8.1} ms, then {:>8.1} ms {:>9} expanded  cost {:>8.2} ({ratio:>6} of exact DA*)  length {:>8.2} m  mean d_obs {:.4}  (planner built in {:.0} ms)",
            path.stats.elapsed.as_secs_f64() * 1e3,
            again[REPEATS / 2],
            path.stats.expanded,
            path.cost,
            path.length_m,
            path.d_obs.iter().sum::<f64>() / path.d_obs.len() as f64,
            t_new.as_secs_f64() * 1e3
        );
    }
    Ok(())
}
