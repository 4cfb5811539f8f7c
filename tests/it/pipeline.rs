//! Scene → voxels → safety zone → density → Density-A*, across the crates.

use dastar::prelude::*;

/// The paper's Monte-Carlo setting: 5, 10 and 15 buildings on 60×50×20 m. Every scene is
/// solvable, DA* returns a path that stays out of the safety zone, and the optimal A* is never
/// longer than DA*.
#[test]
fn paper_scenes_plan_with_a_and_da_star() {
    let cfg = UrbanSceneConfig::default();
    for obstacles in [5, 10, 15] {
        for seed in 0..10 {
            let scene = Scene::random_urban(
                &UrbanSceneConfig {
                    obstacles,
                    ..cfg.clone()
                },
                seed,
            )
            .unwrap();
            let raw = scene.voxelize(1.0).unwrap();
            let grid = raw.inflate(0.5).unwrap();
            let mut astar = Planner::new(&grid, PlannerConfig::default()).unwrap();
            let mut dastar = Planner::new(&grid, PlannerConfig::paper_density()).unwrap();
            let a = astar.plan_world(cfg.start, cfg.goal).unwrap();
            let d = dastar.plan_world(cfg.start, cfg.goal).unwrap();
            assert!(
                a.length_m <= d.length_m + 1e-9,
                "octile A* is optimal: {} vs {}",
                a.length_m,
                d.length_m
            );
            let clearance = raw.distance_field();
            for c in &d.cells {
                assert!(!grid.is_occupied(*c));
                let free = clearance.get(*c).unwrap();
                assert!(
                    free > 0.5,
                    "node {c} is {free} m from an obstacle (the safety zone is inclusive)"
                );
            }
            for p in &d.points {
                for b in scene.obstacles() {
                    assert!(!b.contains(p), "node {p} inside building {b:?}");
                }
            }
        }
    }
}

/// `count` seeded random queries on `Scene::city` of `seed`: start and goal uniform over the
/// map at 5–60 m altitude, free in the inflated grid, at least 500 m apart.
fn city_queries(
    pipeline: &dastar::pipeline::Pipeline,
    seed: u64,
    count: usize,
) -> Vec<(Point3<f64>, Point3<f64>)> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1000 + seed);
    let grid = pipeline.grid();
    let size = CityConfig::default().size_m;
    let free_point = |rng: &mut rand_chacha::ChaCha8Rng| loop {
        let p = Point3::new(
            rng.random_range(1.0..size[0] - 1.0),
            rng.random_range(1.0..size[1] - 1.0),
            rng.random_range(5.0..60.0),
        );
        if grid.world_to_cell(p).is_ok_and(|c| !grid.is_occupied(c)) {
            return p;
        }
    };
    let mut queries = Vec::with_capacity(count);
    while queries.len() < count {
        let (start, goal) = (free_point(&mut rng), free_point(&mut rng));
        if (goal - start).norm() >= 500.0 {
            queries.push((start, goal));
        }
    }
    queries
}

/// How a set of city queries went.
#[derive(Debug)]
struct CityRun {
    queries: usize,
    smooth: usize,
    straight_legs: usize,
    unreachable: usize,
    reached: usize,
    /// Flights that came inside the UAV radius (the follower's tracking error, not the
    /// reference: every reference is certified).
    inside_radius: usize,
    least_clearance_m: f64,
    limit_ratio_max: f64,
}

/// Plans `per_seed` random queries (at least 500 m apart) on each city seed with the default
/// pipeline, and flies every `fly_every`-th with the trajectory follower ([`dastar::fly::fly_once`],
/// what Python's `fly` runs). Every plan must give a certified reference and every flight must
/// reach the goal; flights that come inside the radius are counted.
fn city_flights(seeds: std::ops::Range<u64>, per_seed: usize, fly_every: usize) -> CityRun {
    use dastar::fly::{FlyConfig, Follower, fly_once};
    use dastar::pipeline::{PathForm, Pipeline, PipelineConfig};
    let mut run = CityRun {
        queries: 0,
        smooth: 0,
        straight_legs: 0,
        unreachable: 0,
        reached: 0,
        inside_radius: 0,
        least_clearance_m: f64::INFINITY,
        limit_ratio_max: 0.0,
    };
    for seed in seeds {
        let scene = Scene::city(&CityConfig::default(), seed).expect("the city builds");
        let mut pipeline =
            Pipeline::from_scene(&scene, PipelineConfig::default()).expect("the pipeline builds");
        for (n, (start, goal)) in city_queries(&pipeline, seed, per_seed)
            .into_iter()
            .enumerate()
        {
            run.queries += 1;
            let result = match pipeline.run(start, goal) {
                Ok(r) => r,
                // A point in a closed courtyard: no path exists, nothing to smooth.
                Err(dastar::Error::Plan(PlanError::Unreachable { .. })) => {
                    run.unreachable += 1;
                    continue;
                }
                Err(e) => panic!("seed {seed}: {start} -> {goal}: {e}"),
            };
            assert!(result.certificate.is_clear());
            match result.form {
                PathForm::Smooth => run.smooth += 1,
                PathForm::StraightLegs => run.straight_legs += 1,
            }
            if n % fly_every != 0 {
                continue;
            }
            let config = FlyConfig::default();
            let flown = fly_once(
                &mut pipeline,
                start,
                goal,
                true,
                Follower::Trajectory,
                &config,
            )
            .unwrap_or_else(|e| panic!("seed {seed}: {start} -> {goal}: {e}"));
            assert_eq!(
                flown.flight.outcome,
                Outcome::Reached,
                "seed {seed}: {start} -> {goal} in {} s",
                flown.time_limit_s
            );
            if flown.metrics.safety_violations > 0 {
                run.inside_radius += 1;
                let clearance = flown.metrics.min_clearance_m.unwrap_or(f64::INFINITY);
                run.least_clearance_m = run.least_clearance_m.min(clearance);
                eprintln!(
                    "seed {seed}: {start} -> {goal} ({:?}): the flight came within {clearance:.4} m",
                    result.form
                );
            }
            let reach = flown.metrics.reach_time_s.unwrap_or(f64::INFINITY);
            run.limit_ratio_max = run
                .limit_ratio_max
                .max(reach / (flown.time_limit_s / config.time_limit_factor));
            run.reached += 1;
        }
    }
    run
}

/// Five queries at least 500 m apart, one on each of the city's seeds 0–4, planned and flown.
#[test]
fn city_queries_500_m_apart_plan_and_fly_on_five_seeds() {
    let run = city_flights(0..5, 1, 1);
    assert_eq!(run.queries, 5);
    assert_eq!(run.inside_radius, 0, "{run:?}");
    assert_eq!(
        run.smooth + run.straight_legs + run.unreachable,
        5,
        "{run:?}"
    );
    assert!(run.unreachable < 5, "{run:?}");
}

/// 100 queries at least 500 m apart over the city's seeds 0–4, every one planned and flown
/// (`make verify-city-flights`, release build: about a minute).
#[test]
#[ignore = "slow: 100 city queries planned and flown; run with make verify-city-flights"]
fn city_flights_100_queries_500_m_apart() {
    let clock = std::time::Instant::now();
    let run = city_flights(0..5, 20, 1);
    println!(
        "{} queries: {} smooth, {} straight legs, {} unreachable; {} flown and reached, {} came \
         inside the radius (least clearance {:.4} m); reach time at most {:.2}× the reference's \
         duration; {:.1} s",
        run.queries,
        run.smooth,
        run.straight_legs,
        run.unreachable,
        run.reached,
        run.inside_radius,
        run.least_clearance_m,
        run.limit_ratio_max,
        clock.elapsed().as_secs_f64()
    );
    assert_eq!(run.queries, 100);
    assert_eq!(run.unreachable, 0, "{run:?}");
    assert_eq!(run.reached, 100, "{run:?}");
}
