//! The `dastar` command-line program: plan on a random urban scene or a MovingAI map, and solve
//! MovingAI scenario files against their listed optimal costs.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use dastar::grid::{self, Scene, UrbanSceneConfig, VoxelGrid};
use dastar::planner::{
    Algorithm, Connectivity, Heuristic, PenaltyPlacement, PlannedPath, Planner, PlannerConfig,
};
use dastar::reproduce;
use dastar::scenarios::{self, ScenarioResult};
use nalgebra::Point3;
use serde_json::json;

#[path = "dastar/explore.rs"]
mod explore;
#[path = "dastar/fleet.rs"]
mod fleet;
#[path = "dastar/fly.rs"]
mod fly;
#[path = "dastar/geo_args.rs"]
mod geo_args;
#[path = "dastar/map_args.rs"]
mod map_args;
use fly::{FlyArgs, fly};
use map_args::MapArgs;

/// Density-A* 3D path planning for drones.
#[derive(Parser)]
#[command(name = "dastar", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan one path on a random urban scene (the paper's defaults) or a map file; with --export,
    /// certify it and write it as a mission.
    Plan(PlanArgs),
    /// Solve a MovingAI .3dscen file and compare each cost with the listed optimum.
    Scen(ScenArgs),
    /// Reproduce one of the paper's results.
    Reproduce(ReproduceArgs),
    /// Plan and fly four ways (Original A*, A* + smoothing, DA* under the triplet and the
    /// trajectory follower) on the paper's scene, a .3dmap file (--map) or a scene file
    /// (--scene), print a Table-4-style comparison, and write flight.mcap and flight.png.
    /// (`fly`, its name before, still works for one release.)
    #[command(alias = "fly")]
    Compare(FlyArgs),
    /// Request many flights over one map first come, first served, each proved separated from
    /// the earlier ones; write reservations.jsonl, summary.json, fleet.mcap and fleet.png.
    Fleet(fleet::FleetArgs),
    /// Fly a seeded city or a map seeing it only through a lidar or depth camera, replanning as the map
    /// fills in and committing only to known-free space; print a summary, write replans.csv,
    /// explore.mcap and explore.png.
    Explore(explore::ExploreArgs),
}

/// The triplet follower's settings, shared by `dastar compare` and `dastar reproduce table4`.
#[derive(Args)]
struct TripletArgs {
    /// The triplet follower's reach radius: shrunk near obstacles (ours, keeps the UAV radius)
    /// or the paper's fixed 2 m.
    #[arg(long, value_enum, default_value_t = ReachArg::Clearance)]
    triplet_reach: ReachArg,
    /// With `--triplet-reach clearance`: reach radius per metre of slack beyond the UAV radius.
    #[arg(long, default_value_t = REACH_GAIN)]
    reach_gain: f64,
    /// With `--triplet-reach clearance`: the smallest reach radius, m.
    #[arg(long, default_value_t = REACH_MIN)]
    reach_min: f64,
    /// With `--triplet-reach clearance`: the slack supervisor's speed limit per metre of slack
    /// beyond the UAV radius, 1/s (0 turns the supervisor off).
    #[arg(long, default_value_t = SLACK_SPEED.gain_per_s)]
    slack_speed_gain: f64,
    /// With `--triplet-reach clearance`: the slack supervisor's speed limit where there is no
    /// slack, m/s.
    #[arg(long, default_value_t = SLACK_SPEED.min_mps)]
    slack_speed_min: f64,
}

#[derive(Clone, Copy, ValueEnum)]
enum FollowerArg {
    Trajectory,
    Triplet,
}

#[derive(Clone, Copy, ValueEnum)]
enum ReachArg {
    Clearance,
    Fixed,
}

#[derive(Args)]
struct Table4Args {
    /// Number of seeded maps.
    #[arg(long, default_value_t = 10)]
    maps: usize,
    /// Buildings per map.
    #[arg(long, default_value_t = 10)]
    obstacles: usize,
    /// First seed; the maps use seeds seed..seed+maps.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Directory for table4.md and table4.csv (created if missing).
    #[arg(long, default_value = "dastar-out")]
    out: PathBuf,
    /// Steady wind in m/s, ENU, WX,WY,WZ (as `dastar compare --wind`).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    wind: Option<[f64; 3]>,
    /// RMS of the gusts on each axis, m/s.
    #[arg(long, default_value_t = 0.0)]
    gust_rms: f64,
    /// Seed of the gusts (map `i` uses seed + i).
    #[arg(long, default_value_t = 0)]
    wind_seed: u64,
    /// The triplet follower's reach and speed supervisor (as `dastar compare`).
    #[command(flatten)]
    triplet: TripletArgs,
}

/// The UAV radius `plan` and `fly` share by default, m: the path generator's.
const UAV_RADIUS: f64 = dastar::pipeline::DEFAULT_UAV_RADIUS_M;

/// The default slack supervisor: `FlyConfig::default()`'s.
const SLACK_SPEED: dastar::fly::SlackSpeed = dastar::fly::FlyConfig::DEFAULT_SLACK_SPEED;

/// The default of `--reach-gain`: `FlyConfig::default()`'s.
const REACH_GAIN: f64 = match dastar::fly::FlyConfig::DEFAULT_TRIPLET_REACH {
    dastar::fly::TripletReach::Clearance { gain, .. } => gain,
    dastar::fly::TripletReach::Fixed => 1.0,
};

/// The default of `--reach-min`: `FlyConfig::default()`'s.
const REACH_MIN: f64 = match dastar::fly::FlyConfig::DEFAULT_TRIPLET_REACH {
    dastar::fly::TripletReach::Clearance { min_m, .. } => min_m,
    dastar::fly::TripletReach::Fixed => 0.1,
};

impl TripletArgs {
    /// The triplet reach these flags ask for (a supervisor gain of 0 turns it off).
    fn reach(&self) -> dastar::fly::TripletReach {
        match self.triplet_reach {
            ReachArg::Fixed => dastar::fly::TripletReach::Fixed,
            ReachArg::Clearance => dastar::fly::TripletReach::Clearance {
                gain: self.reach_gain,
                min_m: self.reach_min,
                // Exactly 0 (either sign) is the documented "off"; anything else, NaN included,
                // is validated.
                speed: (self.slack_speed_gain.abs().to_bits() != 0.0f64.to_bits()).then_some(
                    dastar::fly::SlackSpeed {
                        gain_per_s: self.slack_speed_gain,
                        min_mps: self.slack_speed_min,
                        ..SLACK_SPEED
                    },
                ),
            },
        }
    }
}

#[derive(Args)]
struct ReproduceArgs {
    #[command(subcommand)]
    what: Reproduction,
}

#[derive(Subcommand)]
enum Reproduction {
    /// Table 2 and Figure 11: A* and DA* plan time and DA*'s path reduction rate over seeded
    /// 60×50×20 m maps with 5, 10 and 15 buildings. Writes table2.md, table2.csv and
    /// figure11.png, and prints the table.
    Table2(Table2Args),
    /// Table 4: the four flown variants of `dastar compare` on seeded 60×50×20 m maps, averaged.
    /// Writes table4.md and table4.csv, and prints the table.
    Table4(Table4Args),
}

#[derive(Args)]
struct Table2Args {
    /// Maps per obstacle count (the paper: 100).
    #[arg(long, default_value_t = 100)]
    maps: usize,
    /// Directory for table2.md, table2.csv and figure11.png (created if missing).
    #[arg(long, default_value = "dastar-out")]
    out: PathBuf,
    /// First seed; the maps use seeds seed..seed+maps.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Clone, Copy, ValueEnum)]
enum HeuristicArg {
    Euclidean,
    Manhattan,
    Chebyshev,
    Octile,
    Density,
}

impl From<HeuristicArg> for Heuristic {
    fn from(h: HeuristicArg) -> Self {
        match h {
            HeuristicArg::Euclidean => Self::Euclidean,
            HeuristicArg::Manhattan => Self::Manhattan,
            HeuristicArg::Chebyshev => Self::Chebyshev,
            HeuristicArg::Octile => Self::Octile,
            HeuristicArg::Density => Self::Density,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum PenaltyArg {
    /// In the heuristic, as the paper prints Eq. 5 (not optimal for any stated cost).
    Heuristic,
    /// On the edges (optimal for the penalised cost, or within --weight of it).
    EdgeCost,
}

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    /// A* over every cell.
    Astar,
    /// Jump point search (uniform step costs with a consistent heuristic only).
    Jps,
    /// Jump point search where it applies, A* otherwise.
    Auto,
}

impl From<AlgorithmArg> for Algorithm {
    fn from(a: AlgorithmArg) -> Self {
        match a {
            AlgorithmArg::Astar => Self::AStar,
            AlgorithmArg::Jps => Self::Jps,
            AlgorithmArg::Auto => Self::Auto,
        }
    }
}

/// Search options shared by both commands.
#[derive(Args)]
struct SearchArgs {
    /// Search algorithm: both exact; `auto` runs jump point search where it applies.
    #[arg(long, value_enum, default_value = "auto")]
    algorithm: AlgorithmArg,
    /// Neighbours per step: 6, 18 or 26.
    #[arg(long, default_value_t = 26)]
    connectivity: u32,
    /// Let diagonal steps cut the corners of occupied cells.
    #[arg(long)]
    corner_cutting: bool,
    /// Stop after this many expansions.
    #[arg(long)]
    max_expansions: Option<u64>,
}

#[derive(Args)]
#[command(allow_negative_numbers = true)]
struct PlanArgs {
    /// Plan on this map file instead of a random scene: OctoMap .bt, point clouds
    /// .ply/.pcd/.las/.laz, meshes, GeoJSON footprints, MovingAI .3dmap, box scenes
    /// (.scene/.txt).
    #[arg(long)]
    map: Option<PathBuf>,
    #[command(flatten)]
    map_options: MapArgs,
    #[command(flatten)]
    geo: Box<geo_args::GeoArgs>,
    /// Random scene size in metres, x,y,z.
    #[arg(long, value_parser = parse_triple, default_value = "60,50,20")]
    size: [f64; 3],
    /// Number of buildings in the random scene.
    #[arg(long, default_value_t = 10)]
    obstacles: usize,
    /// Seed of the random scene.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Start point in metres, x,y,z (default: the scene's start corner; required with --map).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    start: Option<[f64; 3]>,
    /// Goal point in metres, x,y,z (default: the scene's goal corner; required with --map).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    goal: Option<[f64; 3]>,
    /// Search heuristic; `density` is Density-A* (DA*).
    #[arg(long, value_enum, default_value = "density")]
    heuristic: HeuristicArg,
    /// Where DA* places its penalties: `edge-cost` (the default) is the density-aware mode that
    /// scales to cities; `heuristic` is the paper's Eq. 5 as printed.
    #[arg(long, value_enum, default_value = "edge-cost")]
    penalty: PenaltyArg,
    /// Weighted A*: the cost found is at most this many times the optimum [default: 1.5 for
    /// DA* with edge costs, 1 otherwise].
    #[arg(long)]
    weight: Option<f64>,
    /// DA* altitude weight (paper: 1.2).
    #[arg(long, default_value_t = 1.2)]
    w_alt: f64,
    /// DA* density weight (paper: 3).
    #[arg(long, default_value_t = 3.0)]
    w_obs: f64,
    /// UAV radius in metres: the safety zone added around obstacles (the same default as
    /// `fly`).
    #[arg(long, default_value_t = UAV_RADIUS)]
    uav_radius: f64,
    #[command(flatten)]
    search: SearchArgs,
    /// Print one JSON object instead of a summary.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct ScenArgs {
    /// The .3dmap file.
    map: PathBuf,
    /// Its .3dscen file.
    scen: PathBuf,
    /// Solve at most this many scenarios.
    #[arg(long)]
    limit: Option<usize>,
    /// Solve every N-th scenario only (rows 0, N, 2N, …).
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// Search heuristic (the listed optima hold for any admissible one).
    #[arg(long, value_enum, default_value = "octile")]
    heuristic: HeuristicArg,
    /// Threads to solve on; 0 (the default) uses every core. Output keeps the file's order.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    #[command(flatten)]
    search: SearchArgs,
    /// Print one JSON object per scenario per line, and nothing else.
    #[arg(long)]
    json: bool,
}

fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(format!(
            "expected three comma-separated numbers like 1,2,3, got {s:?}"
        ));
    };
    let num = |v: &str| {
        v.parse::<f64>()
            .map_err(|_| format!("{v:?} is not a number"))
    };
    let t = [num(x)?, num(y)?, num(z)?];
    if t.iter().all(|v| v.is_finite()) {
        Ok(t)
    } else {
        Err(format!("coordinates must be finite, got {s:?}"))
    }
}

fn main() -> ExitCode {
    // `fly` is kept as a deprecated alias: in Python `fly` is one flight, here four.
    if std::env::args().nth(1).as_deref() == Some("fly") {
        eprintln!(
            "note: `dastar fly` is now `dastar compare`; the old name goes in the next release"
        );
    }
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Plan(args) => plan(&args),
        Command::Scen(args) => scen(&args),
        Command::Reproduce(ReproduceArgs {
            what: Reproduction::Table2(args),
        }) => reproduce_table2(&args),
        Command::Reproduce(ReproduceArgs {
            what: Reproduction::Table4(args),
        }) => reproduce_table4(&args),
        Command::Compare(args) => fly(&args),
        Command::Fleet(args) => fleet::fleet(&args),
        Command::Explore(args) => explore::run(&args),
    };
    match outcome {
        Ok(code) => code,
        Err(err) => {
            // Every dastar error message already includes its cause.
            eprintln!("error: {err}");
            ExitCode::FAILURE
        }
    }
}

type CliResult = Result<ExitCode, Box<dyn std::error::Error>>;

fn planner_config(
    heuristic: HeuristicArg,
    search: &SearchArgs,
) -> Result<PlannerConfig, dastar::Error> {
    Ok(PlannerConfig {
        connectivity: Connectivity::from_neighbours(search.connectivity)?,
        corner_cutting: search.corner_cutting,
        heuristic: heuristic.into(),
        max_expansions: search.max_expansions,
        algorithm: search.algorithm.into(),
        ..PlannerConfig::default()
    })
}

fn plan(args: &PlanArgs) -> CliResult {
    let mut config = planner_config(args.heuristic, &args.search)?;
    config.w_alt = args.w_alt;
    config.w_obs = args.w_obs;
    config.penalty = match args.penalty {
        PenaltyArg::Heuristic => PenaltyPlacement::Heuristic,
        PenaltyArg::EdgeCost => PenaltyPlacement::EdgeCost,
    };
    config.weight = args
        .weight
        .unwrap_or_else(|| PlannerConfig::default_weight(config.heuristic, config.penalty));
    config.validate()?;

    let mut geo = args.geo.open(args.map_options.origin_lonlat)?;
    args.geo.check_map(&mut geo, args.map.is_some())?;
    let (raw, source, default_ends, radius) = if let Some(map) = &args.map {
        let ends = [args.start, args.goal].map(|p| p.map(Point3::from));
        let (mut grid, lonlat) = args.map_options.load_lonlat(map, ends)?;
        args.geo.settle_frame(&mut geo, lonlat)?;
        if let [Some(start), Some(goal)] = ends {
            args.geo.add_terrain(&geo, &mut grid, [start, goal])?;
            args.geo.add_zones(&mut geo, &mut grid)?;
        }
        (
            grid,
            format!("map {}", map.display()),
            None,
            args.uav_radius,
        )
    } else {
        let resolution = args.map_options.resolution.unwrap_or(1.0);
        let urban = UrbanSceneConfig {
            size_m: args.size,
            obstacles: args.obstacles,
            resolution_m: resolution,
            uav_radius_m: args.uav_radius,
            start: args
                .start
                .map_or(UrbanSceneConfig::default().start, Point3::from),
            goal: args
                .goal
                .map_or(UrbanSceneConfig::default().goal, Point3::from),
            ..UrbanSceneConfig::default()
        };
        let scene = Scene::random_urban(&urban, args.seed)?;
        let grid = scene.voxelize(resolution)?;
        let source = format!(
            "random urban scene {}×{}×{} m, {} buildings, seed {}",
            args.size[0], args.size[1], args.size[2], args.obstacles, args.seed
        );
        (
            grid,
            source,
            Some((urban.start, urban.goal)),
            urban.uav_radius_m,
        )
    };
    let (start, goal) = match (args.start, args.goal, default_ends) {
        (Some(s), Some(g), _) => (Point3::from(s), Point3::from(g)),
        (s, g, Some((ds, dg))) => (s.map_or(ds, Point3::from), g.map_or(dg, Point3::from)),
        _ => return Err("--start and --goal are required with --map".into()),
    };
    let searched = raw.inflate(radius)?;
    let mut planner = geo_args::GeoArgs::planner(&geo, &searched, radius, config)?;
    let path = planner.plan_world(start, goal)?;
    let penalty_m = geo_args::GeoArgs::penalty_m(&planner, &path);
    if args.geo.exports() {
        let pipeline = dastar::pipeline::PipelineConfig {
            uav_radius_m: radius,
            planner: *planner.config(),
            ..dastar::pipeline::PipelineConfig::default()
        };
        args.geo.export_planned(&geo, &raw, &path, pipeline)?;
    }

    if args.json {
        let out = json!({
            "source": source,
            "dims": raw.dims(),
            "resolution_m": raw.resolution_m(),
            "uav_radius_m": radius,
            "start": [start.x, start.y, start.z],
            "goal": [goal.x, goal.y, goal.z],
            "path": path.rows(),
            "cells": path.cells.iter().map(|c| c.to_array()).collect::<Vec<_>>(),
            "cost": path.cost,
            "length_m": path.length_m,
            "expanded": path.stats.expanded,
            "generated": path.stats.generated,
            "elapsed_us": path.stats.elapsed.as_micros() as u64,
            "algorithm": format!("{:?}", planner.algorithm()),
            "conditional_penalty": penalty_m,
        });
        println!("{out}");
    } else {
        print_summary(&source, &raw, &searched, radius, &planner, &path);
        if let Some(penalty) = penalty_m {
            println!("  conditional {penalty:.3} of the cost for flying inside conditional zones");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_summary(
    source: &str,
    raw: &VoxelGrid,
    searched: &VoxelGrid,
    radius: f64,
    planner: &Planner,
    path: &PlannedPath,
) {
    let config = planner.config();
    let [nx, ny, nz] = raw.dims();
    println!("dastar plan · {source}");
    println!(
        "  grid        {nx}×{ny}×{nz} cells of {} m; {} occupied, {} with a {radius} m safety zone",
        raw.resolution_m(),
        raw.occupied_count(),
        searched.occupied_count()
    );
    let extra = if config.heuristic == Heuristic::Density {
        format!("; penalties {:?}, weight {}", config.penalty, config.weight)
    } else if config.is_admissible() {
        String::new()
    } else {
        format!("; weight {}", config.weight)
    };
    println!(
        "  search      {:?}, {:?} heuristic, {}-connected, corner cutting {}{extra}",
        planner.algorithm(),
        config.heuristic,
        config.connectivity.neighbours(),
        if config.corner_cutting { "on" } else { "off" }
    );
    let (first, last) = (path.points[0], path.points[path.points.len() - 1]);
    println!(
        "  start       ({:.2}, {:.2}, {:.2}) m",
        first.x, first.y, first.z
    );
    println!(
        "  goal        ({:.2}, {:.2}, {:.2}) m",
        last.x, last.y, last.z
    );
    println!(
        "  path        {} nodes, {:.3} m long, cost {:.3}",
        path.len(),
        path.length_m,
        path.cost
    );
    let mean_density = path.d_obs.iter().sum::<f64>() / path.d_obs.len() as f64;
    let max_alt = path
        .points
        .iter()
        .map(|p| p.z)
        .fold(f64::NEG_INFINITY, f64::max);
    println!("  density     mean d_obs {mean_density:.3}; highest node at z = {max_alt:.2} m");
    println!(
        "  effort      {} expanded, {} generated, {:.3} ms",
        path.stats.expanded,
        path.stats.generated,
        path.stats.elapsed.as_secs_f64() * 1e3
    );
}

fn scen(args: &ScenArgs) -> CliResult {
    let config = planner_config(args.heuristic, &args.search)?;
    if args.every == 0 {
        return Err("--every must be at least 1".into());
    }
    let grid = grid::read_3dmap(&args.map)?;
    let file = grid::read_3dscen(&args.scen)?;
    file.check_against(&grid)?;
    let selected = scenarios::select(&file.scenarios, args.every, args.limit);

    let bar = if args.json || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(selected.len() as u64)
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut write_error = None;
    let clock = std::time::Instant::now();
    let results = scenarios::solve_threads(&grid, &selected, config, args.threads, |r| {
        bar.inc(1);
        let line = if args.json {
            json_line(r)
        } else {
            text_line(r)
        };
        if let Err(e) = writeln!(out, "{line}") {
            write_error.get_or_insert(e);
        }
    })?;
    let wall_s = clock.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(e) = write_error {
        // A closed pipe (for example `| head`) is not worth a complaint.
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            return Err(e.into());
        }
    }
    let mismatched = results.iter().filter(|r| !r.matches()).count();
    if !args.json {
        let threads = Planner::batch_threads(args.threads, selected.len());
        print_scen_summary(&results, mismatched, wall_s, threads);
    }
    Ok(if mismatched == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn json_line(r: &ScenarioResult) -> String {
    json!({
        "index": r.index,
        "start": r.start.to_array(),
        "goal": r.goal.to_array(),
        "cost": r.cost,
        "optimal": r.optimal,
        "matches": r.matches(),
        "expanded": r.expanded,
        "scans": r.scans,
        "elapsed_us": r.elapsed.as_micros() as u64,
        "error": r.error,
    })
    .to_string()
}

fn text_line(r: &ScenarioResult) -> String {
    let cost = r.cost.map_or_else(|| "-".to_owned(), |c| format!("{c:.8}"));
    let verdict = match (&r.error, r.matches()) {
        (Some(e), _) => format!("FAILED: {e}"),
        (None, true) => "ok".to_owned(),
        (None, false) => "MISMATCH".to_owned(),
    };
    format!(
        "{:>6}  {} -> {}  cost {cost}  optimal {:.8}  {:>8} expanded  {:>9.3} ms  {verdict}",
        r.index,
        r.start,
        r.goal,
        r.optimal,
        r.expanded,
        r.elapsed.as_secs_f64() * 1e3
    )
}

fn print_scen_summary(results: &[ScenarioResult], mismatched: usize, wall_s: f64, threads: usize) {
    let total_s: f64 = results.iter().map(|r| r.elapsed.as_secs_f64()).sum();
    let expanded: u64 = results.iter().map(|r| r.expanded).sum();
    let worst = results
        .iter()
        .filter_map(|r| {
            r.cost
                .map(|c| (c - r.optimal).abs() / r.optimal.abs().max(1.0))
        })
        .fold(0.0, f64::max);
    println!(
        "{} scenarios: {} match the listed optimum, {mismatched} do not; largest relative difference {worst:.2e}",
        results.len(),
        results.len() - mismatched
    );
    println!(
        "search time {total_s:.3} s in all, {:.3} ms per query, {:.2} M expansions/s",
        1e3 * total_s / results.len().max(1) as f64,
        expanded as f64 / total_s.max(1e-12) / 1e6
    );
    println!("wall time {wall_s:.3} s on {threads} thread(s)");
}

fn reproduce_table2(args: &Table2Args) -> CliResult {
    let config = reproduce::Table2Config {
        maps: args.maps,
        seed: args.seed,
        ..reproduce::Table2Config::default()
    };
    config.validate()?;
    let total = config.maps * config.obstacle_counts.len();
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let table = reproduce::table2(&config, |run| {
        // One tick per map: DA* runs second on each.
        if run.algorithm == reproduce::Table2Planner::DaStar {
            bar.inc(1);
        }
    })?;
    bar.finish_and_clear();
    let files = reproduce::write_table2(&table, &args.out)?;
    print!("{}", table.markdown());
    eprintln!(
        "wrote {}, {} and {}",
        files.markdown.display(),
        files.csv.display(),
        files.figure.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn reproduce_table4(args: &Table4Args) -> CliResult {
    let mut config = dastar::fly::Table4Config {
        maps: args.maps,
        seed: args.seed,
        obstacles: args.obstacles,
        ..dastar::fly::Table4Config::default()
    };
    let wind = &mut config.fly.sim.wind;
    wind.steady_mps = args.wind.map_or_else(nalgebra::Vector3::zeros, Into::into);
    wind.gust_rms_mps = args.gust_rms;
    wind.seed = args.wind_seed;
    config.fly.triplet_reach = args.triplet.reach();
    config.validate()?;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(config.maps as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let table = dastar::fly::table4(&config, |_| bar.inc(1))?;
    bar.finish_and_clear();
    let (md, csv) = table.write(&args.out)?;
    print!("{}", table.markdown());
    eprintln!("wrote {} and {}", md.display(), csv.display());
    Ok(ExitCode::SUCCESS)
}
