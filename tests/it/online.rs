//! The online loop against the truth: every committed trajectory lies in the known-free space
//! of the belief it was planned on (checked cell by cell, independently of the loop's own
//! check), and no flown state comes within the UAV radius of the true world or of a mover.

use dastar::grid::occupancy::CellState;
use dastar::grid::{Aabb, CityConfig, GridIndex, Mover, Scene};
use dastar::nalgebra::{Point3, Vector3};
use dastar::nurbs::SpeedLimits;
use dastar::online::safety::Belief;
use dastar::online::{
    Commit, ExploreConfig, ExploreOutcome, ExploreSensor, TrueWorld, explore_observed,
};
use dastar::quadsim::TimedReference;
use proptest::prelude::*;

fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
    Aabb::new(Point3::from(min), Point3::from(max)).expect("valid box")
}

/// Whether `cell` is known free in `belief` (or one of its start cells the map has not seen).
fn free(belief: &Belief<'_>, cell: GridIndex) -> bool {
    match belief.map.state(cell) {
        CellState::Free => true,
        CellState::Occupied => false,
        CellState::Unknown => belief.start_cells.contains(&cell),
    }
}

/// Brute force: every cell within `radius` of any point of `reference` from its first sample on,
/// sampled every 2 cm of path, is known free. Returns the first point that is not.
fn outside_known_free(
    belief: &Belief<'_>,
    reference: &TimedReference,
    radius: f64,
) -> Option<Point3<f64>> {
    let map = belief.map;
    let res = map.resolution_m();
    let o = map.origin();
    let dims = map.dims();
    let (t0, t1) = (reference.t_s[0], reference.t_s[reference.t_s.len() - 1]);
    let mut cursor = 0;
    let mut t = t0;
    loop {
        let s = reference.sample(t, &mut cursor);
        let p = s.position;
        for k in -2i64..=2 {
            for j in -2i64..=2 {
                for i in -2i64..=2 {
                    let c = [0, 1, 2].map(|a| ((p[a] - o[a]) / res).floor() as i64 + [i, j, k][a]);
                    let d2: f64 = (0..3)
                        .map(|a| {
                            let lo = o[a] + c[a] as f64 * res;
                            let d = (lo - p[a]).max(p[a] - lo - res).max(0.0);
                            d * d
                        })
                        .sum();
                    if d2 >= radius * radius {
                        continue;
                    }
                    let inside = (0..3).all(|a| c[a] >= 0 && c[a] < i64::from(dims[a]));
                    if !inside
                        || !free(
                            belief,
                            GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32),
                        )
                    {
                        return Some(p);
                    }
                }
            }
        }
        if t >= t1 {
            return None;
        }
        // At most 2 cm of path per step.
        t = (t + 0.02 / s.velocity.norm().max(0.05)).min(t1);
    }
}

/// The least distance from the flight's states to `boxes` and to each mover, brute force over
/// every box; dense between states as each segment's smaller end less half its length.
fn clearances(
    result: &dastar::online::ExploreResult,
    boxes: &[Aabb],
    movers: &[Mover],
) -> (f64, f64) {
    let flight = &result.flight;
    let (mut wall, mut mover) = (f64::INFINITY, f64::INFINITY);
    let mut previous: Option<(Point3<f64>, f64)> = None;
    for (i, p) in flight.positions().enumerate() {
        let d = boxes
            .iter()
            .map(|b| b.distance_to(&p))
            .fold(f64::INFINITY, f64::min);
        let bound = previous.map_or(d, |(q, dq)| d.min(dq) - 0.5 * (p - q).norm());
        wall = wall.min(bound);
        previous = Some((p, d));
        for m in movers {
            mover = mover.min(
                m.aabb_at(flight.t_s[i])
                    .expect("finite time")
                    .distance_to(&p),
            );
        }
    }
    (wall, mover)
}

/// Flies across a 30 × 20 × 6 m map holding `pillars` (`x, y, width, depth`) and checks that
/// every committed trajectory, its stop included, keeps the keep-out distance from every cell its
/// own belief did not know free.
fn check_known_free(
    pillars: &[(f64, f64, f64, f64)],
    start_y: f64,
    goal_y: f64,
) -> std::result::Result<(), TestCaseError> {
    let boxes: Vec<Aabb> = pillars
        .iter()
        .map(|&(x, y, w, d)| aabb([x + 2.0, y, 0.0], [x + 2.0 + w, (y + d).min(20.0), 6.0]))
        .collect();
    let scene = Scene::new(aabb([0.0; 3], [30.0, 20.0, 6.0]), boxes.clone()).expect("scene");
    let world = TrueWorld::from_scene(&scene, 1.0).expect("world");
    let start = Point3::new(1.5, start_y.floor() + 0.5, 3.5);
    let goal = Point3::new(28.5, goal_y.floor() + 0.5, 3.5);
    prop_assume!(
        boxes
            .iter()
            .all(|b| b.distance_to(&start) > 1.5 && b.distance_to(&goal) > 1.5)
    );
    // The cells each pillar touches in the 1 m grid reach past it to the next cell boundary (a
    // cell beyond when it ends on one); a start or goal within the 0.8 m keep-out of those cells
    // is rightly enclosed, so it is kept a metre from them.
    let cells: Vec<Aabb> = boxes
        .iter()
        .map(|b| {
            aabb(
                [0, 1, 2].map(|a| (b.min[a] - 1.0).ceil()),
                [0, 1, 2].map(|a| (b.max[a] + 1.0).floor()),
            )
        })
        .collect();
    prop_assume!(
        cells
            .iter()
            .all(|b| b.distance_to(&start) > 1.0 && b.distance_to(&goal) > 1.0)
    );
    let config = ExploreConfig {
        horizon_m: 10.0,
        max_time_s: 40.0,
        compute_optimum: false,
        ..ExploreConfig::default()
    };
    let radius = config.keep_out_m();
    let mut checked = 0;
    let mut failures = Vec::new();
    let result = explore_observed(
        &world,
        start,
        goal,
        &ExploreSensor::default_lidar().expect("lidar"),
        &SpeedLimits::default(),
        &config,
        |record, belief| {
            if matches!(record.commit, Commit::Extended | Commit::Braked) {
                checked += 1;
                if let Some(p) = outside_known_free(belief, &record.committed, radius) {
                    failures.push((record.t_s, p));
                }
                let last = record.committed.velocity[record.committed.velocity.len() - 1];
                assert_eq!(last, Vector3::zeros(), "ends at rest");
            }
        },
    )
    .expect("explores");
    prop_assert!(checked > 0, "nothing committed: {:?}", result.outcome);
    prop_assert!(
        failures.is_empty(),
        "outside known-free space: {failures:?}"
    );
    let (wall, _) = clearances(&result, &boxes, &[]);
    prop_assert!(wall > config.uav_radius_m, "clearance {wall}");
    prop_assert!(result.outcome != ExploreOutcome::TimedOut || result.metrics.holding_s == 0.0);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// Random pillars: every committed trajectory lies in known-free space.
    #[test]
    fn every_committed_trajectory_lies_in_known_free_space(
        pillars in prop::collection::vec((3.0..25.0f64, 0.0..18.0f64, 0.5..3.0f64, 0.5..3.0f64), 0..6),
        start_y in 2.0..17.0f64,
        goal_y in 2.0..17.0f64,
    ) {
        check_known_free(&pillars, start_y, goal_y)?;
    }
}

/// Diagonal rays from a cell centre graze the lattice's edges exactly; a return on an edge beside
/// the goal must not mark the free cell across it occupied and shut the goal in.
#[test]
fn edge_returns_beside_the_goal_leave_it_open() {
    let pillars = [(
        21.658_867_550_961_66,
        6.478_499_620_104_452,
        2.535_172_588_861_929_6,
        0.575_568_584_843_027_6,
    )];
    check_known_free(&pillars, 16.175_501_871_080_3, 7.625_861_084_473_209).expect("flies");
}

/// A 200 m city at 1 m, its buildings up to 30 m, flown across at 12 m.
fn small_city(seed: u64) -> Scene {
    let config = CityConfig {
        size_m: [200.0, 200.0, 40.0],
        max_height_m: 30.0,
        median_height_m: 10.0,
        ..CityConfig::default()
    };
    Scene::city(&config, seed).expect("city")
}

/// The default 16-beam lidar with half its horizontal samples (0.7° apart): a facade 20 m away
/// still gets a return every 0.25 m, and a flight casts half the rays.
fn city_lidar() -> ExploreSensor {
    use dastar::quadsim::{Lidar, LidarConfig};
    let config = LidarConfig {
        horizontal_samples: 512,
        ..LidarConfig::default()
    };
    ExploreSensor::Lidar(Lidar::new(config).expect("lidar"))
}

fn fly_city(scene: &Scene, movers: &[Mover]) -> (ExploreOutcome, f64, f64) {
    let world = TrueWorld::from_scene(scene, 1.0)
        .expect("world")
        .with_movers(movers.to_vec());
    let (start, goal) = (
        Point3::new(100.5, 10.5, 12.5),
        Point3::new(100.5, 190.5, 12.5),
    );
    let config = ExploreConfig {
        max_time_s: 150.0,
        compute_optimum: false,
        ..ExploreConfig::default()
    };
    let result = explore_observed(
        &world,
        start,
        goal,
        &city_lidar(),
        &SpeedLimits::default(),
        &config,
        |_, _| {},
    )
    .expect("explores");
    let (wall, mover) = clearances(&result, scene.obstacles(), movers);
    (result.outcome, wall, mover)
}

#[test]
fn city_flights_keep_the_radius_from_the_true_world() {
    for seed in [1, 2] {
        let (outcome, wall, _) = fly_city(&small_city(seed), &[]);
        assert_eq!(outcome, ExploreOutcome::Reached, "seed {seed}");
        assert!(wall > 0.5, "seed {seed}: clearance {wall}");
    }
}

#[test]
fn city_flights_keep_the_radius_from_movers_crossing_their_street() {
    // The street x ∈ [90, 110] runs from the start to the goal; 2 m boxes patrol across its
    // eastern half at the flight's altitude, 1 m/s, back and forth every 12 s.
    let scene = small_city(3);
    let movers: Vec<Mover> = [40.0, 70.0, 120.0, 150.0]
        .iter()
        .enumerate()
        .map(|(i, &y)| {
            let phase = 4.0 * i as f64;
            let knots = vec![
                [phase, 101.0, y, 12.5],
                [phase + 6.0, 107.0, y, 12.5],
                [phase + 12.0, 101.0, y, 12.5],
            ];
            Mover::looped(Vector3::new(2.0, 2.0, 2.0), knots).expect("mover")
        })
        .collect();
    let (outcome, wall, mover) = fly_city(&scene, &movers);
    assert_eq!(outcome, ExploreOutcome::Reached);
    assert!(wall > 0.5, "clearance {wall}");
    // It passed them (within 10 m), never within the radius.
    assert!(mover > 0.5 && mover < 10.0, "mover distance {mover}");
}

#[test]
fn the_cli_explores_a_city_and_writes_the_replans() {
    let dir = std::env::temp_dir().join(format!("dastar-explore-cli-{}", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args([
            "explore",
            "--size",
            "200",
            "--city",
            "1",
            "--start",
            "100.5,60.5,12.5",
        ])
        .args(["--goal", "100.5,140.5,12.5", "--movers", "3"])
        .args(["--wind", "1,0.5,0", "--gusts", "0.3", "--out"])
        .arg(&dir)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("outcome               reached"), "{stdout}");
    let csv = std::fs::read_to_string(dir.join("replans.csv")).expect("replans.csv");
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .expect("header")
            .starts_with("t_s,reason,commit,hold,sense_s")
    );
    assert!(lines.count() > 10);
    let (counts, _) = read_mcap(&dir.join("explore.mcap"));
    for topic in [
        dastar::quadsim::TOPIC_OCCUPIED_CELLS,
        dastar::online::TOPIC_SCAN,
        dastar::online::TOPIC_COMMITTED,
        dastar::online::TOPIC_ROUTE,
        dastar::quadsim::TOPIC_MOVERS,
        dastar::quadsim::TOPIC_UAV_POSE,
    ] {
        assert!(
            counts.get(topic).is_some_and(|&n| n > 1),
            "{topic}: {counts:?}"
        );
    }
    assert!(
        std::fs::metadata(dir.join("explore.png"))
            .expect("explore.png")
            .len()
            > 10_000
    );
    std::fs::remove_dir_all(&dir).expect("clean up");
    // A start outside the city: one line naming it, and a failure code.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args([
            "explore",
            "--size",
            "200",
            "--start",
            "500,5,5",
            "--goal",
            "100.5,140.5,12.5",
        ])
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("start"), "{stderr}");
}

#[test]
fn the_cli_explores_a_map_file_and_refuses_bad_values_in_one_line() {
    let dir = std::env::temp_dir().join(format!("dastar-explore-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let map = dir.join("block.txt");
    std::fs::write(&map, "bounds 0 0 0 60 30 10\n25 0 0 30 20 10\n").expect("map");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_dastar"))
            .args(["explore", "--map"])
            .arg(&map)
            .args(["--resolution", "1", "--start", "5.5,5.5,4.5"])
            .args(["--goal", "54.5,5.5,4.5"])
            .args(extra)
            .output()
            .expect("runs")
    };
    let out = run(&["--movers", "2"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("outcome               reached"), "{stdout}");
    assert!(stdout.contains("min distance to mover"), "{stdout}");
    // Bad values: an error naming the value, and a failure code. The loop's own checks print
    // one line; clap's parse errors put theirs first.
    for (args, says, one_line) in [
        (&["--gusts", "-1"][..], "gust_rms_mps", true),
        (&["--movers", "5000"][..], "--movers", true),
        (&["--wind", "1,2"][..], "--wind", false),
        (&["--wind", "nan,0,0"][..], "finite", false),
        (&["--sensor", "radar"][..], "radar", false),
        (&["--city", "3"][..], "--city", false),
    ] {
        let out = run(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        let first = stderr.lines().next().unwrap_or("");
        assert!(
            first.starts_with("error: ") && first.contains(says),
            "{args:?}: {stderr}"
        );
        if one_line {
            assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        }
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dastar"))
        .args(["explore", "--map"])
        .arg(dir.join("missing.txt"))
        .args(["--start", "1,1,1", "--goal", "2,2,2"])
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("missing.txt"), "{stderr}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// Topic → number of messages, and the size in bytes of every occupied-cells snapshot in order
/// (one cube, about 70 bytes, per occupied cell).
fn read_mcap(path: &std::path::Path) -> (std::collections::BTreeMap<String, usize>, Vec<usize>) {
    let bytes = std::fs::read(path).expect("explore.mcap");
    let mut counts = std::collections::BTreeMap::new();
    let mut snapshots = Vec::new();
    for m in mcap::MessageStream::new(&bytes).expect("an MCAP file") {
        let m = m.expect("a message");
        *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
        if m.channel.topic == dastar::quadsim::TOPIC_OCCUPIED_CELLS {
            snapshots.push(m.data.len());
        }
    }
    (counts, snapshots)
}

#[test]
fn the_log_shows_the_map_filling_in_the_scans_plans_movers_and_drone() {
    use dastar::online::{ExploreLog, ExploreLogOptions, explore_watched, plot_explore};
    let bounds = aabb([0.0, 0.0, 0.0], [40.0, 20.0, 6.0]);
    let wall = aabb([20.0, 0.0, 0.0], [21.0, 12.0, 6.0]);
    // Behind the wall, hidden from the start.
    let hidden = aabb([28.0, 0.0, 0.0], [30.0, 4.0, 6.0]);
    // A box patrolling the far end of the street, out of the drone's way.
    let mover = Mover::looped(
        Vector3::new(1.0, 1.0, 1.0),
        vec![
            [0.0, 36.0, 17.0, 4.0],
            [5.0, 38.0, 17.0, 4.0],
            [10.0, 36.0, 17.0, 4.0],
        ],
    )
    .expect("mover");
    let world = TrueWorld::from_scene(&Scene::new(bounds, vec![wall, hidden]).expect("scene"), 1.0)
        .expect("world")
        .with_movers(vec![mover]);
    let dir = std::env::temp_dir().join(format!("dastar-explore-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let mut log = ExploreLog::create(
        dir.join("explore.mcap"),
        &world,
        ExploreLogOptions::default(),
    )
    .expect("log");
    let config = ExploreConfig {
        horizon_m: 12.0,
        ..ExploreConfig::default()
    };
    let result = explore_watched(
        &world,
        Point3::new(5.5, 5.5, 3.5),
        Point3::new(35.5, 5.5, 3.5),
        &ExploreSensor::default_lidar().expect("lidar"),
        &SpeedLimits::default(),
        &config,
        |o| log.observe(o),
    )
    .expect("explores");
    assert_eq!(result.outcome, ExploreOutcome::Reached);
    let mcap = log.finish(&world, &result).expect("written");
    let (counts, snapshots) = read_mcap(&mcap);
    let flight_s = result.metrics.flight_time_s;
    for (topic, least) in [
        (dastar::quadsim::TOPIC_OBSTACLES, 1),
        (
            dastar::quadsim::TOPIC_OCCUPIED_CELLS,
            flight_s.floor() as usize,
        ),
        (dastar::online::TOPIC_SCAN, flight_s.floor() as usize),
        (dastar::online::TOPIC_COMMITTED, result.replans.len()),
        (dastar::online::TOPIC_ROUTE, result.replans.len()),
        (dastar::quadsim::TOPIC_MOVERS, (flight_s / 0.1) as usize),
        (dastar::quadsim::TOPIC_UAV_POSE, (flight_s / 0.02) as usize),
        (dastar::quadsim::TOPIC_METRICS, 1),
    ] {
        let n = counts.get(topic).copied().unwrap_or(0);
        assert!(
            n >= least,
            "{topic}: {n} messages, expected {least} or more"
        );
    }
    // The belief fills in: the hidden box's cells appear once the drone is round the wall.
    let (first, last) = (snapshots[0], snapshots[snapshots.len() - 1]);
    assert!(last > first + 40 * 50, "{snapshots:?}");

    let png = dir.join("explore.png");
    plot_explore(&world, &result, &png).expect("drawn");
    let bytes = std::fs::read(&png).expect("explore.png");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(bytes[16..20].try_into().expect("4 bytes"));
    let height = u32::from_be_bytes(bytes[20..24].try_into().expect("4 bytes"));
    assert_eq!((width, height), (1600, 800), "the world's 2:1 footprint");
    assert!(bytes.len() > 10_000, "a drawn view, not a blank one");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn a_depth_camera_takes_off_diagonally_and_reaches_round_a_wall() {
    use dastar::quadsim::{DepthCamera, DepthCameraConfig};
    // Heading at 45°, the camera's 90° cone has the cells along x and y beside the drone on its
    // edges: unknown at take-off, so the search has to step diagonally out of the start.
    let bounds = aabb([0.0, 0.0, 0.0], [30.0, 30.0, 8.0]);
    let wall = aabb([15.0, 0.0, 0.0], [16.0, 20.0, 8.0]);
    let world =
        TrueWorld::from_scene(&Scene::new(bounds, vec![wall]).expect("scene"), 1.0).expect("world");
    // A quarter of the default pixels: the cone's edges, not its sampling, make the diagonal
    // start, and the flight costs a quarter of the rays.
    let camera = DepthCamera::new(DepthCameraConfig {
        width_px: 160,
        height_px: 120,
        ..DepthCameraConfig::default()
    })
    .expect("camera");
    let config = ExploreConfig {
        horizon_m: 12.0,
        max_time_s: 120.0,
        ..ExploreConfig::default()
    };
    let result = explore_observed(
        &world,
        Point3::new(3.5, 3.5, 4.5),
        Point3::new(26.5, 26.5, 4.5),
        &ExploreSensor::Depth(camera),
        &SpeedLimits::default(),
        &config,
        |_, _| {},
    )
    .expect("explores");
    assert_eq!(result.outcome, ExploreOutcome::Reached);
    assert!(result.metrics.min_clearance_m > 0.5, "{:?}", result.metrics);
    assert!(result.metrics.distance_m > 32.0, "{:?}", result.metrics);
}

/// A thin pillar close ahead catches most rays; the cells around the sensor must still become
/// known, or the vehicle cannot move off.
#[test]
fn a_pillar_close_ahead_leaves_room_to_move_off() {
    let pillars = [(
        4.419_173_390_680_337,
        0.400_657_707_588_063_46,
        0.5,
        2.937_362_748_746_572,
    )];
    check_known_free(&pillars, 2.0, 2.0).expect("flies");
}
