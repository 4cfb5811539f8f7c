//! Every follower keeps the UAV radius (issue 10): all four Table-4 variants on seeded random
//! paper scenes (5, 10 or 15 buildings), logged at every 1 ms step, judged by the metrics' lower
//! bound of the clearance between logged states (the clearance is 1-Lipschitz).
//!
//! CI flies 12 scenes; `make verify-flight` flies 100 (release build).

use dastar::fly::{FlyConfig, Variant, fly_comparison};
use dastar::prelude::*;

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
/// gusts on three of the Table-4 scenes (all ten: the README's table): within 0.5 m of its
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

/// `make verify-flight`: the 100 scenes.
#[test]
#[ignore = "100 scenes: about a minute in release; run with `make verify-flight`"]
fn every_follower_keeps_the_uav_radius_on_100_random_scenes() {
    let worst = every_follower_keeps_the_radius(100, &dense());
    for (variant, clearance) in worst {
        println!("{variant:?}: clearance ≥ {clearance:.4} m on every scene");
    }
}
