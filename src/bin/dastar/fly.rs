//! `dastar compare`: plan and fly the four variants on the paper scene, a map or a scene file, print
//! the comparison and write `flight.mcap` and `flight.png`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use dastar::grid::{Scene, UrbanSceneConfig};
use nalgebra::Point3;

use super::{CliResult, FollowerArg, MapArgs, PenaltyArg, TripletArgs, UAV_RADIUS, parse_triple};

#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct FlyArgs {
    /// Fly on this map file instead of the paper scene; needs --start and --goal. Any format
    /// `load_map` reads: OctoMap .bt, point clouds .ply/.pcd/.las/.laz, meshes, GeoJSON
    /// footprints, MovingAI .3dmap, box scenes (.scene/.txt); see --resolution and the other
    /// map options.
    #[arg(long)]
    map: Option<PathBuf>,
    #[command(flatten)]
    map_options: MapArgs,
    #[command(flatten)]
    geo: Box<super::geo_args::GeoArgs>,
    /// Fly on this scene file instead of the paper scene; needs --start and --goal. One box per
    /// line, `min_x min_y min_z max_x max_y max_z` in metres (spaces or commas), one line
    /// `bounds min_x min_y min_z max_x max_y max_z`, `#` comments.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Seed of the random paper scene [default: 0].
    #[arg(long)]
    seed: Option<u64>,
    /// Number of buildings in the random paper scene [default: 10].
    #[arg(long)]
    obstacles: Option<usize>,
    /// Start point in metres, x,y,z (default: the paper scene's start corner; required with
    /// --map and --scene).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    start: Option<[f64; 3]>,
    /// Goal point in metres, x,y,z (default: the paper scene's goal corner; required with
    /// --map and --scene).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    goal: Option<[f64; 3]>,
    /// UAV radius in metres: the safety zone added around obstacles for the searches, and the
    /// clearance every curve is certified with (the same default as `plan`).
    #[arg(long, default_value_t = UAV_RADIUS)]
    uav_radius: f64,
    /// Directory for flight.mcap and flight.png (created if missing).
    #[arg(long, default_value = "dastar-out")]
    out: PathBuf,
    /// A fixed simulation time limit per flight, s [default: the larger of 600 s and
    /// --time-factor times the flight's reference's own duration].
    #[arg(long)]
    max_time: Option<f64>,
    /// Without --max-time, each flight's time limit is the larger of 600 s and this many times
    /// its reference's own duration.
    #[arg(long, default_value_t = dastar::fly::FlyConfig::default().time_limit_factor)]
    time_factor: f64,
    /// Where no smooth curve keeps the UAV radius, fail that variant instead of flying the
    /// certified straight legs between its waypoints (at rest at every corner).
    #[arg(long)]
    no_straight_legs: bool,
    /// Spacing of the triplet follower's waypoints along a smoothed curve, m.
    #[arg(long, default_value_t = 1.0)]
    waypoint_spacing: f64,
    /// Where the DA* rows place their penalties: `edge-cost` (the default) is the density-aware
    /// mode that scales; `heuristic` flies the paper's Eq. 5 as printed.
    #[arg(long, value_enum, default_value = "edge-cost")]
    penalty: PenaltyArg,
    /// Steady wind in m/s, ENU (the direction the air moves toward), WX,WY,WZ; a force
    /// disturbance of 0.3/s times the wind on every flight.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    wind: Option<[f64; 3]>,
    /// RMS of the Dryden-style gusts on each axis, m/s.
    #[arg(long, default_value_t = 0.0)]
    gust_rms: f64,
    /// Seed of the gusts.
    #[arg(long, default_value_t = 0)]
    wind_seed: u64,
    /// Standard deviation of the position noise the followers see, m per axis.
    #[arg(long, default_value_t = 0.0)]
    position_noise: f64,
    /// Standard deviation of the velocity noise the followers and the PID see, m/s per axis.
    #[arg(long, default_value_t = 0.0)]
    velocity_noise: f64,
    /// Seed of the measurement noise.
    #[arg(long, default_value_t = 0)]
    noise_seed: u64,
    /// The DA* flight written to flight.mcap: the trajectory follower on the time-optimal
    /// profile (the default) or the paper's triplet follower.
    #[arg(long, value_enum, default_value_t = FollowerArg::Trajectory)]
    follower: FollowerArg,
    /// The triplet follower's reach and speed supervisor.
    #[command(flatten)]
    triplet: TripletArgs,
}

/// What `dastar compare` flies on, as chosen by its flags: the paper scene with optional start and
/// goal (its corners by default), or a map or scene file with both.
enum FlyMap {
    Paper {
        seed: u64,
        obstacles: usize,
        start: Option<Point3<f64>>,
        goal: Option<Point3<f64>>,
    },
    /// `--map`: a map file of any format `load_map` reads.
    Map {
        path: PathBuf,
        start: Point3<f64>,
        goal: Point3<f64>,
    },
    /// `--scene`: a scene file of boxes.
    Scene {
        path: PathBuf,
        start: Point3<f64>,
        goal: Point3<f64>,
    },
}

impl FlyArgs {
    /// Checks the combination of flags; each mistake is one line.
    fn map(&self) -> Result<FlyMap, String> {
        let (start, goal) = (self.start.map(Point3::from), self.goal.map(Point3::from));
        if self.map.is_none() && self.map_options.resolution.is_some() {
            return Err("--resolution applies to --map files only".to_owned());
        }
        let (flag, path, is_map) = match (&self.map, &self.scene) {
            (Some(_), Some(_)) => return Err("--map and --scene cannot be combined".to_owned()),
            (Some(map), None) => ("--map", map.clone(), true),
            (None, Some(scene)) => ("--scene", scene.clone(), false),
            (None, None) => {
                return Ok(FlyMap::Paper {
                    seed: self.seed.unwrap_or(0),
                    obstacles: self.obstacles.unwrap_or(10),
                    start,
                    goal,
                });
            }
        };
        if self.seed.is_some() || self.obstacles.is_some() {
            return Err(format!(
                "--seed and --obstacles choose the random paper scene and cannot be combined with {flag}"
            ));
        }
        let (Some(start), Some(goal)) = (start, goal) else {
            return Err(format!("--start and --goal are required with {flag}"));
        };
        Ok(if is_map {
            FlyMap::Map { path, start, goal }
        } else {
            FlyMap::Scene { path, start, goal }
        })
    }
}

fn fmt_point(p: &Point3<f64>) -> String {
    format!("({}, {}, {})", p.x, p.y, p.z)
}

/// The flights' configuration from the command line.
fn fly_config(args: &FlyArgs) -> Result<dastar::fly::FlyConfig, Box<dyn std::error::Error>> {
    let mut config = match args.penalty {
        PenaltyArg::EdgeCost => dastar::fly::FlyConfig::default(),
        PenaltyArg::Heuristic => dastar::fly::FlyConfig::paper(),
    };
    config.pipeline.uav_radius_m = args.uav_radius;
    config.pipeline.straight_legs = !args.no_straight_legs;
    if let Some(max_time) = args.max_time {
        config.sim.max_time_s = max_time;
        config.time_limit_factor = 0.0;
    } else {
        config.time_limit_factor = args.time_factor;
    }
    config.waypoint_spacing_m = args.waypoint_spacing;
    config.sim.wind.steady_mps = args.wind.map_or_else(nalgebra::Vector3::zeros, Into::into);
    config.sim.wind.gust_rms_mps = args.gust_rms;
    config.sim.wind.seed = args.wind_seed;
    config.sim.noise.position_sigma_m = args.position_noise;
    config.sim.noise.velocity_sigma_mps = args.velocity_noise;
    config.sim.noise.seed = args.noise_seed;
    config.triplet_reach = args.triplet.reach();
    config.validate()?;
    Ok(config)
}

pub(crate) fn fly(args: &FlyArgs) -> CliResult {
    let map = args.map()?;
    let config = fly_config(args)?;
    let mut geo = args.geo.open(args.map_options.origin_lonlat)?;
    args.geo
        .check_map(&mut geo, matches!(map, FlyMap::Map { .. }))?;
    let (comparison, title) = match map {
        FlyMap::Paper {
            seed,
            obstacles,
            start,
            goal,
        } => {
            let scene_config = UrbanSceneConfig {
                obstacles,
                ..UrbanSceneConfig::default()
            };
            let scene = Scene::random_urban(&scene_config, seed)?;
            let (start, goal) = (
                start.unwrap_or(scene_config.start),
                goal.unwrap_or(scene_config.goal),
            );
            let comparison = dastar::fly::fly_comparison(&scene, start, goal, &config)?;
            let ends = if (start, goal) == (scene_config.start, scene_config.goal) {
                String::new()
            } else {
                format!(", from {} to {} m", fmt_point(&start), fmt_point(&goal))
            };
            let title =
                format!("Flights on the paper scene ({obstacles} buildings, seed {seed}{ends}):");
            (comparison, title)
        }
        FlyMap::Map { path, start, goal } => {
            let (mut grid, lonlat) = args
                .map_options
                .load_lonlat(&path, [Some(start), Some(goal)])?;
            args.geo.settle_frame(&mut geo, lonlat)?;
            args.geo.add_terrain(&geo, &mut grid, [start, goal])?;
            args.geo.add_zones(&mut geo, &mut grid)?;
            let pipeline = super::geo_args::GeoArgs::pipeline(&geo, &grid, config.pipeline)?;
            let comparison = dastar::fly::fly_comparison_with(pipeline, start, goal, &config)?;
            super::geo_args::GeoArgs::note_conditional_paid(&geo, &comparison, args.uav_radius)?;
            let [nx, ny, nz] = grid.dims();
            let title = format!(
                "Flights on map {} ({nx}×{ny}×{nz} cells of {} m, {} occupied, merged into {} boxes), from {} to {} m:",
                path.display(),
                grid.resolution_m(),
                grid.occupied_count(),
                comparison.obstacles.len(),
                fmt_point(&start),
                fmt_point(&goal),
            );
            (comparison, title)
        }
        FlyMap::Scene { path, start, goal } => {
            let scene = dastar::grid::read_scene(&path)?;
            let comparison = dastar::fly::fly_comparison(&scene, start, goal, &config)?;
            let b = scene.bounds();
            let title = format!(
                "Flights on scene {} ({} boxes in {} to {} m), from {} to {} m:",
                path.display(),
                scene.obstacles().len(),
                fmt_point(&b.min),
                fmt_point(&b.max),
                fmt_point(&start),
                fmt_point(&goal),
            );
            (comparison, title)
        }
    };
    let logged = match args.follower {
        FollowerArg::Trajectory => dastar::fly::Variant::DaStarTrajectory,
        FollowerArg::Triplet => dastar::fly::Variant::DaStarTriplet,
    };
    let world = dastar::grid::ObstacleWorld::from_boxes(&comparison.obstacles)?;
    args.geo
        .export(&geo, comparison.dastar.as_ref(), &world, args.uav_radius)?;
    let files = dastar::fly::write_fly_variant(&comparison, &args.out, logged)?;
    println!("{title}\n");
    print!("{}", comparison.markdown());
    eprintln!("wrote {} and {}", files.mcap.display(), files.png.display());
    Ok(ExitCode::SUCCESS)
}
