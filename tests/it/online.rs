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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// Random pillars in a 30 × 20 × 6 m map: every committed trajectory, its stop included,
    /// keeps the keep-out distance from every cell its own belief did not know free.
    #[test]
    fn every_committed_trajectory_lies_in_known_free_space(
        pillars in prop::collection::vec((3.0..25.0f64, 0.0..18.0f64, 0.5..3.0f64, 0.5..3.0f64), 0..6),
        start_y in 2.0..17.0f64,
        goal_y in 2.0..17.0f64,
    ) {
        let boxes: Vec<Aabb> = pillars
            .iter()
            .map(|&(x, y, w, d)| aabb([x + 2.0, y, 0.0], [x + 2.0 + w, (y + d).min(20.0), 6.0]))
            .collect();
        let scene = Scene::new(aabb([0.0; 3], [30.0, 20.0, 6.0]), boxes.clone()).expect("scene");
        let world = TrueWorld::from_scene(&scene, 1.0).expect("world");
        let start = Point3::new(1.5, start_y.floor() + 0.5, 3.5);
        let goal = Point3::new(28.5, goal_y.floor() + 0.5, 3.5);
        prop_assume!(boxes.iter().all(|b| b.distance_to(&start) > 1.5 && b.distance_to(&goal) > 1.5));
        let config = ExploreConfig { horizon_m: 10.0, max_time_s: 40.0, compute_optimum: false, ..ExploreConfig::default() };
        let radius = config.keep_out_m();
        let mut checked = 0;
        let mut failures = Vec::new();
        let result = explore_observed(
            &world, start, goal, &ExploreSensor::default_lidar().expect("lidar"), &SpeedLimits::default(), &config,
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
        ).expect("explores");
        prop_assert!(checked > 0);
        prop_assert!(failures.is_empty(), "outside known-free space: {failures:?}");
        let (wall, _) = clearances(&result, &boxes, &[]);
        prop_assert!(wall > config.uav_radius_m, "clearance {wall}");
        prop_assert!(result.outcome != ExploreOutcome::TimedOut || result.metrics.holding_s == 0.0);
    }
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
        &ExploreSensor::default_lidar().expect("lidar"),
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
        .args(["--goal", "100.5,140.5,12.5", "--out"])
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
