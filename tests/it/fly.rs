//! `dastar compare` and the Table-4 comparison: one paper scene (seed 0), flown four ways, and a
//! small voxel grid flown the same way.

use std::process::Command;
use std::sync::OnceLock;

use dastar::Error;
use dastar::fly::{
    Comparison, FlyConfig, Variant, fly_comparison, fly_comparison_on_grid, resample_polyline,
    write_fly,
};
use dastar::grid::{MoverConfig, format_scene, parse_scene};
use dastar::planner::Endpoint;
use dastar::prelude::*;

/// The flights take ~40 s of simulated time each; 120 s leaves a wide margin while keeping the
/// dev-profile test quick.
fn config() -> FlyConfig {
    let mut config = FlyConfig::default();
    config.sim.max_time_s = 120.0;
    config
}

fn scene() -> Scene {
    Scene::random_urban(&UrbanSceneConfig::default(), 0).expect("the paper scene builds")
}

/// Computed once and shared by the tests below.
fn comparison() -> &'static Comparison {
    static COMPARISON: OnceLock<Comparison> = OnceLock::new();
    COMPARISON.get_or_init(|| {
        let cfg = UrbanSceneConfig::default();
        fly_comparison(&scene(), cfg.start, cfg.goal, &config()).expect("the comparison flies")
    })
}

fn row(variant: Variant) -> &'static dastar::fly::FlyRow {
    comparison().row(variant).expect("every variant has a row")
}

#[test]
fn the_four_rows_exist_in_table_order() {
    let variants: Vec<Variant> = comparison().rows.iter().map(|r| r.variant).collect();
    assert_eq!(variants, Variant::ALL);
    // Row 1 flies every raw node; rows 2-3 about one waypoint per metre of curve.
    let original = row(Variant::OriginalAStar);
    assert_eq!(original.waypoints, comparison().astar_raw.points);
    let dastar = row(Variant::DaStarTriplet);
    let per_metre = dastar.waypoints.len() as f64 / dastar.plan_length_m;
    assert!(
        (0.9..1.1).contains(&per_metre),
        "{per_metre} waypoints per m"
    );
    assert!(row(Variant::DaStarTrajectory).waypoints.is_empty());
    let md = comparison().markdown();
    assert!(md.contains("Original A*") && md.contains("280.98"), "{md}");
}

#[test]
fn dastar_rows_reach_the_goal_clear_of_obstacles() {
    for variant in [Variant::DaStarTriplet, Variant::DaStarTrajectory] {
        let r = row(variant);
        assert_eq!(r.outcome, Outcome::Reached, "{variant:?}");
        assert!(r.metrics.reach_time_s.is_some());
        let clearance = r.metrics.min_clearance_m.unwrap();
        assert!(
            clearance >= 0.5,
            "{variant:?}: min clearance {clearance} m < UAV radius"
        );
    }
}

#[test]
fn tracking_errors_are_as_measured() {
    // The trajectory follower meets the paper's 0.5 m claim on this scene (measured 0.06 m).
    let trajectory = row(Variant::DaStarTrajectory).metrics.max_tracking_error_m;
    assert!(
        trajectory < 0.5,
        "trajectory follower max error {trajectory} m"
    );
    // The triplet follower on 1 m waypoints cuts the curve's corners by about 0.6 m at the
    // sharpest turn (measured 0.61 m); its RMS error stays far below 0.5 m.
    let triplet = row(Variant::DaStarTriplet).metrics;
    assert!(
        triplet.max_tracking_error_m < 0.8,
        "{}",
        triplet.max_tracking_error_m
    );
    assert!(
        triplet.rms_tracking_error_m < 0.3,
        "{}",
        triplet.rms_tracking_error_m
    );
}

#[test]
fn the_full_dastar_pipeline_beats_original_astar_and_its_profile() {
    let original = row(Variant::OriginalAStar).metrics.reach_time_s.unwrap();
    let trajectory = row(Variant::DaStarTrajectory);
    let t = trajectory.metrics.reach_time_s.unwrap();
    assert!(
        t < original,
        "DA* (trajectory) {t} s vs Original A* {original} s"
    );
    let profile = trajectory.profile_duration_s.unwrap();
    assert!(t <= 1.3 * profile, "reach {t} s vs profile {profile} s");
    // The profile keeps a_max inside every grid interval, so it creeps through its
    // tightest corners and the last metres; the follower's reach radius then ends the flight a
    // little before the profile does (24.6 s of 26.0 s on this map, 0.944).
    assert!(
        t >= profile * 0.9,
        "reach {t} s before the profile ends at {profile} s"
    );
}

#[test]
fn resampling_puts_points_about_a_metre_apart() {
    let comparison = comparison();
    let samples = &comparison.dastar.as_ref().expect("DA* is built").samples;
    let points = resample_polyline(samples, 1.0);
    assert_eq!(points.first(), samples.first());
    assert_eq!(points.last(), samples.last());
    // Chords of 1 m arcs, except the last gap, which absorbs a sliver shorter than half a
    // spacing (so it is between 0.5 and 1.5 m).
    let gaps: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let (last, interior) = gaps.split_last().unwrap();
    for &d in interior {
        assert!(d <= 1.0 + 1e-9 && d > 0.9, "{d}");
    }
    assert!((0.5..=1.5).contains(last), "{last}");
}

#[test]
fn dastar_fly_writes_mcap_and_png() {
    let dir = std::env::temp_dir().join(format!("dastar-fly-test-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(["compare", "--max-time", "120", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("DA* (triplet)") && stdout.contains("98.69"),
        "{stdout}"
    );
    let mcap = std::fs::read(dir.join("flight.mcap")).unwrap();
    assert_eq!(&mcap[..8], b"\x89MCAP0\r\n");
    assert_eq!(&mcap[mcap.len() - 8..], b"\x89MCAP0\r\n");
    let png = std::fs::read(dir.join("flight.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// 30 × 16 × 6 m of 1 m cells, a wall across x = 15 with a 3 m hole at 6 ≤ y < 9 (all heights).
/// The 0.5 m safety zone closes the hole's outer cells, y = 6 and y = 8, and leaves y = 7 open:
/// had the grid been inflated twice, the goal would be unreachable.
fn walled_grid() -> VoxelGrid {
    let mut grid = VoxelGrid::new([30, 16, 6], 1.0, Point3::origin()).expect("valid dims");
    for j in (0..16).filter(|j| !(6..9).contains(j)) {
        for k in 0..6 {
            grid.set(GridIndex::new(15, j, k), true).expect("inside");
        }
    }
    grid
}

#[test]
fn flying_on_a_voxel_grid_goes_through_the_hole_and_writes_both_files() {
    let grid = walled_grid();
    let (start, goal) = (Point3::new(3.5, 2.5, 2.5), Point3::new(26.5, 2.5, 2.5));
    let c = fly_comparison_on_grid(&grid, start, goal, &config()).expect("the grid flies");
    // The wall's cells merge into two boxes, one on each side of the hole.
    assert_eq!(c.obstacles.len(), 2, "{:?}", c.obstacles);
    let corner = Point3::new(30.0, 16.0, 6.0);
    assert_eq!(c.bounds, Aabb::new(Point3::origin(), corner).unwrap());
    assert!(
        c.dastar
            .as_ref()
            .expect("DA* is built")
            .raw
            .cells
            .iter()
            .any(|cell| cell.i == 15 && cell.j == 7),
        "the DA* path crosses the wall through its one open cell"
    );
    for r in &c.rows {
        assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.variant);
    }
    for variant in [Variant::AStarSmoothed, Variant::DaStarTrajectory] {
        let clearance = row_of(&c, variant).metrics.min_clearance_m.unwrap();
        // Through the hole the UAV can be at most 1.5 m from the wall's edges.
        assert!(
            (0.5..1.5).contains(&clearance),
            "{variant:?}: min clearance {clearance} m"
        );
    }

    let dir = std::env::temp_dir().join(format!("dastar-fly-grid-test-{}", std::process::id()));
    let files = write_fly(&c, &dir).expect("files are written");
    let mcap = std::fs::read(&files.mcap).unwrap();
    assert_eq!(&mcap[..8], b"\x89MCAP0\r\n");
    assert_eq!(&mcap[mcap.len() - 8..], b"\x89MCAP0\r\n");
    let png = std::fs::read(&files.png).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn row_of(c: &Comparison, variant: Variant) -> &dastar::fly::FlyRow {
    c.row(variant).expect("every variant has a row")
}

#[test]
fn a_start_inside_an_obstacle_is_a_clear_error() {
    let err = fly_comparison_on_grid(
        &walled_grid(),
        Point3::new(15.5, 2.5, 2.5),
        Point3::new(26.5, 2.5, 2.5),
        &config(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Plan(PlanError::Blocked {
                which: Endpoint::Start,
                cell,
            }) if cell == GridIndex::new(15, 2, 2)
        ),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "start cell (15, 2, 2) is occupied (an obstacle or its safety zone)"
    );
}

#[test]
fn a_scene_file_round_trips_and_the_comparison_keeps_the_scene() {
    let scene = scene();
    // The text format reproduces the scene exactly, so a scene file flies like the scene.
    let text = format_scene(&scene);
    assert_eq!(parse_scene(&text, "<memory>").expect("parses"), scene);
    assert_eq!(comparison().obstacles, scene.obstacles());
    assert_eq!(comparison().bounds, *scene.bounds());
}

/// One wall across a 30×30×3 m map, and a DA* configuration whose only curve cuts its corner
/// (the path generator's tests use the same): simplification keeps only near-reversals, `ε = 1`
/// flattens Eq. 8's density term, α is fixed at 0 and nothing may be inserted.
fn wall_and_a_curve_that_cuts_it(straight_legs: bool) -> (Scene, FlyConfig) {
    let b = |a| Aabb::from_array(a).expect("valid box");
    let scene = Scene::new(
        b([0.0, 0.0, 0.0, 30.0, 30.0, 3.0]),
        vec![b([10.0, 0.0, 0.0, 20.0, 20.0, 3.0])],
    )
    .expect("the wall lies inside the map");
    let mut config = config();
    config.pipeline = dastar::pipeline::PipelineConfig {
        simplify: SimplifyConfig {
            angle_threshold_rad: 3.1,
            density_threshold: 1.0,
            ..SimplifyConfig::default()
        },
        smoothing: SmoothingConfig {
            alpha: 0.0,
            eps: 1.0,
            ..SmoothingConfig::default()
        },
        bound_curvature: false,
        max_alpha: 0.0,
        max_refinements: 0,
        straight_legs,
        ..dastar::pipeline::PipelineConfig::paper()
    };
    (scene, config)
}

#[test]
fn a_variant_that_cannot_be_built_gets_its_reason_and_the_others_still_fly() {
    let (scene, config) = wall_and_a_curve_that_cuts_it(false);
    let (start, goal) = (Point3::new(5.5, 5.5, 1.5), Point3::new(25.5, 5.5, 1.5));
    let c = fly_comparison(&scene, start, goal, &config).expect("the comparison runs");
    assert!(c.dastar.is_none());
    for variant in [Variant::DaStarTriplet, Variant::DaStarTrajectory] {
        assert!(c.row(variant).is_none());
        let reason = c.failure(variant).expect("the failure is recorded");
        assert!(
            reason.contains("no collision-free smooth curve"),
            "{reason}"
        );
        assert!(
            reason.contains("try the straight-legs fallback"),
            "{reason}"
        );
    }
    let original = c
        .row(Variant::OriginalAStar)
        .expect("Original A* always flies");
    assert_eq!(original.outcome, Outcome::Reached);
    assert_eq!(c.rows.len() + c.failed.len(), 4);

    let table = c.markdown();
    assert!(table.contains("| DA* (triplet) | failed |"), "{table}");
    assert!(
        table.contains("- DA* (trajectory, time-optimal) failed: no collision-free"),
        "{table}"
    );
    let json = c.metrics_json();
    assert_eq!(json["dastar_triplet"]["outcome"], "failed");
    assert_eq!(json["original_astar"]["outcome"], "reached");
    assert_eq!(json["original_astar"]["uav_radius_m"], 0.5);

    // The log and the picture are written all the same.
    let dir = std::env::temp_dir().join(format!("dastar-fly-failed-test-{}", std::process::id()));
    let files = write_fly(&c, &dir).expect("files are written");
    assert_eq!(&std::fs::read(&files.mcap).unwrap()[..8], b"\x89MCAP0\r\n");
    assert_eq!(
        &std::fs::read(&files.png).unwrap()[..8],
        b"\x89PNG\r\n\x1a\n"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn with_straight_legs_the_same_variants_fly_clear_of_the_wall() {
    let (scene, config) = wall_and_a_curve_that_cuts_it(true);
    let (start, goal) = (Point3::new(5.5, 5.5, 1.5), Point3::new(25.5, 5.5, 1.5));
    let c = fly_comparison(&scene, start, goal, &config).expect("the comparison runs");
    assert!(c.failed.is_empty(), "{:?}", c.failed);
    let dastar = c.dastar.as_ref().expect("DA* is built");
    assert_eq!(dastar.form, dastar::pipeline::PathForm::StraightLegs);
    for r in &c.rows {
        assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.variant);
    }
    let flown = row_of(&c, Variant::DaStarTrajectory);
    assert!(
        flown.metrics.min_clearance_m.unwrap() >= 0.5,
        "{:?}",
        flown.metrics
    );
    assert_eq!(flown.metrics.safety_violations, 0);
    assert!(
        c.markdown()
            .contains("DA* flies the certified straight legs")
    );
}

#[test]
fn the_time_limit_follows_the_reference_and_a_timed_out_row_says_what_to_raise() {
    let grid = walled_grid();
    let (start, goal) = (Point3::new(3.5, 2.5, 2.5), Point3::new(26.5, 2.5, 2.5));
    let mut config = config();
    config.sim.max_time_s = 1.0;
    // Four times each reference's own duration: every flight has the time it needs.
    let c = fly_comparison_on_grid(&grid, start, goal, &config).expect("the grid flies");
    for r in &c.rows {
        assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.variant);
        assert!(
            r.time_limit_s > 1.0,
            "{:?}: {} s",
            r.variant,
            r.time_limit_s
        );
    }
    let profile = row_of(&c, Variant::DaStarTrajectory);
    approx::assert_relative_eq!(
        profile.time_limit_s,
        4.0 * profile.profile_duration_s.unwrap(),
        max_relative = 1e-12
    );
    // A fixed 1 s limit cuts every flight short, and the table says which setting to raise.
    config.time_limit_factor = 0.0;
    let c = fly_comparison_on_grid(&grid, start, goal, &config).expect("the grid flies");
    for r in &c.rows {
        assert_eq!(r.outcome, Outcome::TimedOut, "{:?}", r.variant);
        approx::assert_relative_eq!(r.time_limit_s, 1.0);
    }
    let table = c.markdown();
    assert!(
        table.contains("- DA* (triplet) timed out at its 1 s limit: raise the time limit"),
        "{table}"
    );
}

/// The OctoMap library's own scan `geb079.bt` (0.08 m cells), when present in `DASTAR_REAL_MAPS`
/// (default `../realdata` beside the repository; the file is not part of it). Start and goal
/// are the two far ends of the largest free component of the grid inflated by 0.5 m, where the
/// path's cells keep only millimetres beyond the radius: every variant flies, the DA\*
/// trajectory row reaches, and the UAV keeps its radius.
#[test]
fn the_octomap_scan_geb079_flies_every_variant_and_keeps_the_radius() {
    let dir = std::env::var_os("DASTAR_REAL_MAPS").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../realdata"),
        std::path::PathBuf::from,
    );
    let path = dir.join("geb079.bt");
    if !path.exists() {
        eprintln!(
            "skipped: {} is missing (set DASTAR_REAL_MAPS)",
            path.display()
        );
        return;
    }
    let grid = dastar::grid::load_map(&path, &dastar::grid::MapOptions::default()).unwrap();
    let (start, goal) = (
        Point3::new(26.52, -0.52, 0.76),
        Point3::new(20.28, -0.6, 0.52),
    );
    let c = fly_comparison_on_grid(&grid, start, goal, &FlyConfig::default()).unwrap();
    assert!(c.failed.is_empty(), "{:?}", c.failed);
    for r in &c.rows {
        assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.variant);
        assert_eq!(
            r.metrics.safety_violations, 0,
            "{:?}: {:?}",
            r.variant, r.metrics
        );
        assert!(r.metrics.min_clearance_m.unwrap() >= 0.5, "{:?}", r.variant);
    }
}

#[test]
fn the_flight_log_shows_a_scenes_movers_over_the_flight() {
    let movers = MoverConfig {
        count: 2,
        seed: 5,
        ..MoverConfig::default()
    };
    let scene = scene().with_random_movers(&movers).expect("movers fit");
    let cfg = UrbanSceneConfig::default();
    let run = fly_comparison(&scene, cfg.start, cfg.goal, &config()).expect("the comparison flies");
    assert_eq!(run.movers, scene.movers());
    let dir = std::env::temp_dir().join(format!("dastar-it-movers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let written = run.write_mcap(&dir.join("run.mcap")).unwrap();
    let bytes = std::fs::read(&written).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let times: Vec<u64> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == dastar::quadsim::TOPIC_MOVERS)
        .map(|m| m.log_time)
        .collect();
    let flown = run
        .row(Variant::DaStarTrajectory)
        .expect("the DA* trajectory flies");
    let end_s = *flown.flight.t_s.last().unwrap();
    let expected = (end_s / dastar::fly::MOVER_PERIOD_S).ceil() as usize + 1;
    assert_eq!(
        times.len(),
        expected,
        "one message per 0.1 s over {end_s} s"
    );
    assert_eq!(times[0], 0);
    assert!(times.windows(2).all(|w| w[0] < w[1]));
}
