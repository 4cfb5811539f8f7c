//! Every follower keeps the UAV radius: all four Table-4 variants on seeded random
//! paper scenes (5, 10 or 15 buildings), logged at every 1 ms step, judged by the metrics' lower
//! bound of the clearance between logged states (the clearance is 1-Lipschitz).
//!
//! CI flies 12 scenes; `make verify-flight` flies 100 (release build).

use dastar::fly::{FlyConfig, TripletReach, Variant, fly_comparison, measure_flight};
use dastar::prelude::*;
use dastar::quadsim::Reference;

/// The comparison settings of these checks: every step logged.
fn dense() -> FlyConfig {
    let mut config = FlyConfig::default();
    config.sim.log_every = 1;
    config.sim.max_time_s = 300.0;
    config
}

/// Scene `n` of the sequence: 5, 10 or 15 buildings, seed `1000 + n`.
fn scene(n: u64) -> (Scene, UrbanSceneConfig) {
    let config = UrbanSceneConfig {
        obstacles: [5, 10, 15][(n % 3) as usize],
        ..UrbanSceneConfig::default()
    };
    let scene = Scene::random_urban(&config, 1000 + n).expect("the scene builds");
    (scene, config)
}

/// Flies every variant on `count` scenes and checks every flight keeps the radius between its
/// logged states too; returns the smallest guaranteed clearance per variant.
fn every_follower_keeps_the_radius(count: u64, config: &FlyConfig) -> Vec<(Variant, f64)> {
    let radius = config.pipeline.uav_radius_m;
    let mut worst: Vec<(Variant, f64)> = Variant::ALL.iter().map(|&v| (v, f64::MAX)).collect();
    let mut failures = Vec::new();
    for n in 0..count {
        let (scene, scene_config) = scene(n);
        let comparison = fly_comparison(&scene, scene_config.start, scene_config.goal, config)
            .expect("every scene plans and flies");
        for (row, (_, worst)) in comparison.rows.iter().zip(worst.iter_mut()) {
            let m = &row.metrics;
            assert_eq!(m.uav_radius_m, Some(radius));
            let guaranteed = m.clearance_lower_bound_m.expect("obstacles known");
            *worst = worst.min(guaranteed);
            if row.outcome != Outcome::Reached
                || m.safety_violations > 0
                || m.time_inside_radius_s > 0.0
                || guaranteed < radius
            {
                failures.push(format!(
                    "scene {n} ({} buildings) {:?}: {:?}, clearance ≥ {guaranteed:.4} m, \
                     {} violations, {:.3} s inside",
                    scene_config.obstacles,
                    row.variant,
                    row.outcome,
                    m.safety_violations,
                    m.time_inside_radius_s
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    worst
}

#[test]
fn every_follower_keeps_the_uav_radius_on_random_scenes() {
    every_follower_keeps_the_radius(12, &dense());
}

/// The default follower (trajectory, time-optimal profile) in a 3 m/s steady wind with 1 m/s RMS
/// gusts on three of the Table-4 scenes (all ten: docs/paper.md, Table 4): within 0.5 m of its
/// curve and clear of the UAV radius.
#[test]
fn the_default_follower_holds_its_curve_in_wind() {
    let mut config = dense();
    config.sim.wind.steady_mps = nalgebra::Vector3::new(3.0, 0.0, 0.0);
    config.sim.wind.gust_rms_mps = 1.0;
    let scene_config = UrbanSceneConfig::default();
    for seed in 0..3 {
        config.sim.wind.seed = seed;
        let scene = Scene::random_urban(&scene_config, seed).expect("the scene builds");
        let comparison = fly_comparison(&scene, scene_config.start, scene_config.goal, &config)
            .expect("the scene flies");
        let row = comparison
            .row(Variant::DaStarTrajectory)
            .expect("the row exists");
        let m = &row.metrics;
        assert_eq!(row.outcome, Outcome::Reached, "seed {seed}");
        assert!(m.max_tracking_error_m < 0.5, "seed {seed}: {m:?}");
        assert!(
            m.clearance_lower_bound_m.expect("obstacles") >= 0.5,
            "seed {seed}: {m:?}"
        );
        assert_eq!(m.safety_violations, 0, "seed {seed}");
        // The wind is felt: the flight differs from the calm one.
        let calm = fly_comparison(&scene, scene_config.start, scene_config.goal, &dense())
            .expect("the scene flies");
        let calm = calm.row(Variant::DaStarTrajectory).expect("the row exists");
        assert!(
            m.rms_tracking_error_m > calm.metrics.rms_tracking_error_m,
            "seed {seed}"
        );
    }
}

/// The DA\* curve on `scene` flown by the triplet follower alone with `reach`: the reference,
/// the outcome and the metrics, and the curve's least slack beyond the UAV radius.
fn fly_dastar_triplet(
    scene: &Scene,
    scene_config: &UrbanSceneConfig,
    config: &FlyConfig,
    reach: TripletReach,
) -> (Reference, Outcome, FlightMetrics, f64) {
    let mut pipeline = Pipeline::from_scene(scene, config.pipeline).expect("the scene builds");
    let result = pipeline
        .run(scene_config.start, scene_config.goal)
        .expect("the scene plans");
    let world = pipeline.world();
    let radius = config.pipeline.uav_radius_m;
    let waypoints =
        reach.waypoints_along(&result.samples, config.waypoint_spacing_m, world, radius);
    let reference = reach.reference(waypoints, world, radius, config.sim.triplet.r_reach_m);
    let flight = dastar::quadsim::simulate(&reference, &config.sim).expect("it flies");
    let metrics = measure_flight(&flight, &result.samples, world, radius).expect("metrics");
    let curve_slack = result
        .samples
        .iter()
        .map(|p| world.distance_to_nearest(p).expect("obstacles").0 - radius)
        .fold(f64::INFINITY, f64::min);
    (reference, flight.outcome, metrics, curve_slack)
}

/// The default reach without the slack supervisor.
fn unsupervised() -> TripletReach {
    let TripletReach::Clearance { gain, min_m, .. } = FlyConfig::DEFAULT_TRIPLET_REACH else {
        panic!("the default is the clearance reach")
    };
    TripletReach::Clearance {
        gain,
        min_m,
        speed: None,
    }
}

/// Scene 41 of the sequence (seed 1041, 15 buildings): the DA\* curve runs 4.8 cm outside the
/// UAV radius past a building's corner (of the 100 scenes only scene 85 runs closer, 6 mm, where
/// the supervisor's margin is nil, 0.5052 against 0.5058 m). The triplet follower used to
/// cut such a corner (scene 68, whose curve then ran 6.8 cm outside the radius, by 11 cm:
/// clearance ≥ 0.4606 m, 0.44 s inside the 0.5 m radius), because the waypoints were refined by
/// the slack at the corner's waypoint, not along the stretch the cut crosses; since the
/// curvature bound counts the legs' room, scene 68's curve keeps 0.31 m. Here the paper's fixed
/// 2 m reach comes to 0.383 m. Only the DA\* triplet row is flown (CI-fast): with and without
/// the slack supervisor, and with the fixed reach.
#[test]
fn the_triplet_follower_keeps_the_radius_past_a_tight_corner() {
    let (scene, scene_config) = scene(41);
    assert_eq!(scene_config.obstacles, 15);
    let config = dense();
    let radius = config.pipeline.uav_radius_m;
    let (reference, outcome, supervised, curve_slack) = fly_dastar_triplet(
        &scene,
        &scene_config,
        &config,
        FlyConfig::DEFAULT_TRIPLET_REACH,
    );
    assert!(curve_slack < 0.1, "the curve runs close: {curve_slack}");
    let Reference::WaypointsWithReach { speed_mps, .. } = reference else {
        panic!("the clearance reach gives reach radii")
    };
    assert!(speed_mps.is_some(), "the supervisor is on by default");
    assert_eq!(outcome, Outcome::Reached);
    let guaranteed = supervised.clearance_lower_bound_m.expect("obstacles");
    assert!(guaranteed >= radius, "clearance ≥ {guaranteed} m");
    assert_eq!(supervised.safety_violations, 0);
    // The refined waypoints alone keep the radius; the supervisor adds margin and costs time.
    let (_, outcome, plain, _) = fly_dastar_triplet(&scene, &scene_config, &config, unsupervised());
    assert_eq!(outcome, Outcome::Reached);
    let plain_clearance = plain.clearance_lower_bound_m.expect("obstacles");
    assert!(plain_clearance >= radius, "clearance ≥ {plain_clearance} m");
    assert!(
        guaranteed > plain_clearance,
        "{guaranteed} vs {plain_clearance}"
    );
    assert!(supervised.reach_time_s > plain.reach_time_s);
    // The paper's fixed reach: plain waypoints, no supervisor.
    let (reference, _, fixed, _) =
        fly_dastar_triplet(&scene, &scene_config, &config, TripletReach::Fixed);
    assert!(matches!(reference, Reference::Waypoints(_)));
    // … which cuts this corner 12 cm into the radius: the scene needs what the default adds.
    let cut = fixed.clearance_lower_bound_m.expect("obstacles");
    assert!(cut < radius - 0.1, "the fixed reach keeps {cut} m");
}

/// Table-4 scene 8 (the paper's Eq. 5) in a 3 m/s steady wind with 1 m/s RMS gusts (the
/// gusts `dastar reproduce table4` gives it): without the slack supervisor the wind carries the
/// DA\* triplet flight 0.8 m off its curve and 0.25 m inside the UAV radius; with it the flight
/// keeps the radius.
#[test]
fn the_slack_supervisor_keeps_the_triplet_follower_clear_in_wind() {
    let mut config = dense();
    config.pipeline = dastar::pipeline::PipelineConfig::paper();
    config.sim.wind.steady_mps = nalgebra::Vector3::new(3.0, 0.0, 0.0);
    config.sim.wind.gust_rms_mps = 1.0;
    config.sim.wind.seed = 8;
    let scene_config = UrbanSceneConfig::default();
    let scene = Scene::random_urban(&scene_config, 8).expect("the scene builds");
    let radius = config.pipeline.uav_radius_m;
    let (_, outcome, supervised, _) = fly_dastar_triplet(
        &scene,
        &scene_config,
        &config,
        FlyConfig::DEFAULT_TRIPLET_REACH,
    );
    assert_eq!(outcome, Outcome::Reached);
    let guaranteed = supervised.clearance_lower_bound_m.expect("obstacles");
    assert!(guaranteed >= radius, "clearance ≥ {guaranteed} m");
    assert_eq!(supervised.safety_violations, 0);
    let (_, _, plain, _) = fly_dastar_triplet(&scene, &scene_config, &config, unsupervised());
    assert!(plain.safety_violations > 0, "{plain:?}");
}

/// `make verify-flight`: 100 random scenes.
#[test]
#[ignore = "100 scenes: about a minute in release; run with `make verify-flight`"]
fn every_follower_keeps_the_uav_radius_on_100_random_scenes() {
    let worst = every_follower_keeps_the_radius(100, &dense());
    for (variant, clearance) in worst {
        println!("{variant:?}: clearance ≥ {clearance:.4} m on every scene");
    }
}
