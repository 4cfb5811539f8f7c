//! `dastar explore`: the online loop on a seeded city or a map file, a summary table, and the
//! replans as CSV, a Foxglove log and a top view.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use dastar::grid::{Aabb, CityConfig, MoverConfig, Scene};
use dastar::nurbs::SpeedLimits;
use dastar::online::{
    ExploreConfig, ExploreLog, ExploreLogOptions, ExploreOutcome, ExploreResult, ExploreSensor,
    TrueWorld, explore_watched, plot_explore,
};
use dastar::quadsim::{DepthCamera, DepthCameraConfig};
use nalgebra::{Point3, Vector3};

use crate::{CliResult, MapArgs, parse_triple};

/// The sensor the drone maps with.
#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum SensorArg {
    /// The 16-beam lidar: 16 × 1024, ±15°, 100 m, 10 Hz.
    Lidar,
    /// The depth camera: 320 × 240, 90°, 10 m, 30 Hz, looking along the heading.
    Depth,
}

/// `dastar explore`'s arguments.
#[derive(Args)]
pub(crate) struct ExploreArgs {
    /// The true world: any file `load_map` reads (see the map options) instead of the city.
    #[arg(long, conflicts_with_all = ["city", "size"])]
    map: Option<PathBuf>,
    #[command(flatten)]
    map_options: MapArgs,
    /// The seed of the procedural city (`Scene::city`) flown through.
    #[arg(long, default_value_t = 0)]
    city: u64,
    /// The city's edge, metres (its height is 150 m).
    #[arg(long, default_value_t = 1000.0)]
    size: f64,
    /// Start point in metres, x,y,z.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    start: [f64; 3],
    /// Goal point in metres, x,y,z.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    goal: [f64; 3],
    /// The sensor.
    #[arg(long, value_enum, default_value_t = SensorArg::Lidar)]
    sensor: SensorArg,
    /// Seeded random movers (2 m boxes, 0.2–1 m/s) flying at 20–40 m over the city, in the
    /// middle half of the height of a map file (seed: the city's).
    #[arg(long, default_value_t = 0)]
    movers: usize,
    /// Steady wind in m/s, ENU (the direction the air moves toward), WX,WY,WZ.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    wind: Option<[f64; 3]>,
    /// RMS of the Dryden-style gusts on each axis, m/s (seeded by the city's seed).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    gusts: f64,
    /// Where replans.csv, explore.mcap and explore.png go (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The most random movers `--movers` takes (each is checked against every obstacle when placed
/// and against every ray of every scan).
const MAX_MOVERS: usize = 1000;

/// The true world of `args`: the city or the map file, with the random movers.
fn true_world(args: &ExploreArgs) -> Result<TrueWorld, Box<dyn std::error::Error>> {
    if args.movers > MAX_MOVERS {
        return Err(format!("--movers must be at most {MAX_MOVERS}, got {}", args.movers).into());
    }
    let movers = MoverConfig {
        count: args.movers,
        altitude_m: [20.0, 40.0],
        seed: args.city,
        ..MoverConfig::default()
    };
    let Some(path) = &args.map else {
        let city = CityConfig {
            size_m: [args.size, args.size, 150.0],
            ..CityConfig::default()
        };
        let mut scene = Scene::city(&city, args.city)?;
        if args.movers > 0 {
            scene = scene.with_random_movers(&movers)?;
        }
        return Ok(TrueWorld::from_scene(&scene, 1.0)?);
    };
    let ends = [args.start, args.goal].map(|p| Some(Point3::from(p)));
    let world = TrueWorld::from_grid(&args.map_options.load(path, ends)?)?;
    if args.movers == 0 {
        return Ok(world);
    }
    // The movers keep clear of the map's obstacles, taken as boxes.
    let grid = world.grid();
    let (lo, hi) = (grid.origin().z, grid.max_corner().z);
    let movers = MoverConfig {
        altitude_m: [lo + 0.25 * (hi - lo), lo + 0.75 * (hi - lo)],
        ..movers
    };
    let scene = Scene::new(
        Aabb::new(grid.origin(), grid.max_corner())?,
        world.boxes().boxes().to_vec(),
    )?
    .with_random_movers(&movers)?;
    Ok(world.with_movers(scene.movers().to_vec()))
}

/// Runs `dastar explore`.
pub(crate) fn run(args: &ExploreArgs) -> CliResult {
    let world = true_world(args)?;
    let sensor = match args.sensor {
        SensorArg::Lidar => ExploreSensor::default_lidar()?,
        SensorArg::Depth => ExploreSensor::Depth(DepthCamera::new(DepthCameraConfig::default())?),
    };
    let mut config = ExploreConfig::default();
    config.wind.steady_mps = args.wind.map_or_else(Vector3::zeros, Vector3::from);
    config.wind.gust_rms_mps = args.gusts;
    config.wind.seed = args.city;
    // Checked before the flight, so a bad value fails at once.
    config.validate(&SpeedLimits::default())?;
    let (start, goal) = (Point3::from(args.start), Point3::from(args.goal));
    let mut log = match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)?;
            Some(ExploreLog::create(
                dir.join("explore.mcap"),
                &world,
                ExploreLogOptions::default(),
            )?)
        }
        None => None,
    };
    let result = explore_watched(
        &world,
        start,
        goal,
        &sensor,
        &SpeedLimits::default(),
        &config,
        |o| {
            if let Some(log) = log.as_mut() {
                log.observe(o);
            }
        },
    )?;
    let m = &result.metrics;
    let outcome = match result.outcome {
        ExploreOutcome::Held(reason) => format!("held ({})", reason.name()),
        other => other.name().to_owned(),
    };
    let mut totals: Vec<f64> = result
        .replans
        .iter()
        .map(|r| r.latency.total().as_secs_f64() * 1e3)
        .collect();
    totals.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        totals
            .get(((totals.len().max(1) - 1) as f64 * q) as usize)
            .copied()
    };
    let nearest_mover = m
        .min_mover_distance_m
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    println!("outcome               {outcome}");
    println!("distance flown        {:.1} m", m.distance_m);
    match m.optimum_length_m {
        Some(l) => println!("known-map optimum     {l:.1} m ({:.3}×)", m.distance_m / l),
        None => println!("known-map optimum     none"),
    }
    println!("min clearance         {:.3} m", m.min_clearance_m);
    if !m.min_mover_distance_m.is_empty() {
        println!("min distance to mover {nearest_mover:.3} m");
    }
    println!("time holding          {:.1} s", m.holding_s);
    println!(
        "flight time           {:.1} s ({:.1}× real time)",
        m.flight_time_s,
        m.real_time_factor()
    );
    println!(
        "replans               {} (sense→commit p50 {:.1} ms, p99 {:.1} ms)",
        result.replans.len(),
        quantile(0.5).unwrap_or(f64::NAN),
        quantile(0.99).unwrap_or(f64::NAN)
    );
    if let (Some(dir), Some(log)) = (&args.out, log) {
        write_replans(&result, dir)?;
        let mcap = log.finish(&world, &result)?;
        let png = dir.join("explore.png");
        plot_explore(&world, &result, &png)?;
        println!("wrote {} and {}", mcap.display(), png.display());
    }
    Ok(if result.outcome == ExploreOutcome::TimedOut {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

/// Writes `replans.csv` into `dir`, one row per replan, latencies in wall seconds.
fn write_replans(
    result: &ExploreResult,
    dir: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let mut csv = String::from(
        "t_s,reason,commit,hold,sense_s,map_update_s,layer_update_s,global_search_s,path_generator_s,total_s,committed_duration_s,route_length_m,observed_cells\n",
    );
    for r in &result.replans {
        let l = &r.latency;
        writeln!(
            csv,
            "{},{:?},{:?},{},{},{},{},{},{},{},{},{},{}",
            r.t_s,
            r.reason,
            r.commit,
            r.hold.map_or("", |h| h.name()),
            l.sense.as_secs_f64(),
            l.map_update.as_secs_f64(),
            l.layer_update.as_secs_f64(),
            l.global_search.as_secs_f64(),
            l.path_generator.as_secs_f64(),
            l.total().as_secs_f64(),
            r.committed.duration_s(),
            r.route_length_m,
            r.observed_cells
        )?;
    }
    let path = dir.join("replans.csv");
    std::fs::write(&path, csv)?;
    println!("wrote {}", path.display());
    Ok(())
}
