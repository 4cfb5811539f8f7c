//! The fleet module end to end: flights from the path generator, a crowded procedural city,
//! and (ignored, release) the 2 km city study.

use dastar::fleet::{
    Airspace, FleetConfig, Flight, RandomIntents, Reservation, Rest, random_intents,
};
use dastar::pipeline::{Pipeline, PipelineConfig};
use dastar::prelude::*;

/// The smallest normalised separation `max(h / S_h, v / S_v)` of every pair, sampled every
/// `dt_s` through `Flight::position` alone (not the airspace's solver or index).
fn sampled_separation(accepted: &[Reservation], sh: f64, sv: f64, dt_s: f64) -> f64 {
    let mut worst = f64::INFINITY;
    for (i, a) in accepted.iter().enumerate() {
        for b in &accepted[i + 1..] {
            let (a0, a1) = a.flight.window_s();
            let (b0, b1) = b.flight.window_s();
            let (t0, t1) = (a0.max(b0), a1.min(b1));
            let mut t = t0;
            while t <= t1 {
                let d = b.flight.position(t) - a.flight.position(t);
                worst = worst.min((d.xy().norm() / sh).max(d.z.abs() / sv));
                t += dt_s;
            }
        }
    }
    worst
}

/// A smooth reference from the path generator: its track stays within the deviation bound of
/// the certified curve at the profile's own timing, checked on the profile resampled along the
/// curve.
#[test]
fn a_smooth_flight_keeps_within_its_deviation_of_the_curve() {
    let scene = dastar::grid::paper_scene(10, 3).unwrap();
    let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default()).unwrap();
    let ends = UrbanSceneConfig::default();
    let result = pipeline.run(ends.start, ends.goal).unwrap();
    let flight = Flight::from_trajectory(&result.trajectory, 12.0, 0.5, Rest::Hover, 5.0).unwrap();
    let dense = result
        .trajectory
        .resample_along(&result.curve, 0.02)
        .unwrap();
    assert!(dense.len() > 5 * result.trajectory.len());
    assert!(flight.deviation_m() < 0.5, "{}", flight.deviation_m());
    let mut largest = 0.0_f64;
    for (t, p) in dense.t_s.iter().zip(&dense.position) {
        let d = (flight.position(12.0 + t) - p).norm();
        largest = largest.max(d);
        assert!(
            d <= flight.deviation_m() + 1e-9,
            "{d} > {} at t = {t}",
            flight.deviation_m()
        );
    }
    assert!(largest > 0.0);
}

/// 150 intents over a 600 m procedural city, 2 minutes of departures: every accepted pair keeps
/// the minima when sampled every 20 ms, and the batch answers equal one-by-one requests.
#[test]
fn a_crowded_city_stays_separated() {
    let city = CityConfig {
        size_m: [600.0, 600.0, 80.0],
        max_height_m: 50.0,
        ..CityConfig::default()
    };
    let grid = Scene::city(&city, 5).unwrap().voxelize(1.0).unwrap();
    let mut sky = Airspace::new(&grid, FleetConfig::default()).unwrap();
    let intents = random_intents(
        &sky,
        &RandomIntents {
            count: 150,
            seed: 5,
            window_s: 120.0,
            min_distance_m: 200.0,
            ..RandomIntents::default()
        },
    )
    .unwrap();
    let answers = sky.request_many(&intents);
    let accepted: Vec<Reservation> = answers
        .iter()
        .filter_map(|a| a.as_ref().ok().cloned())
        .collect();
    assert!(accepted.len() >= 140, "{} of 150 accepted", accepted.len());
    assert!(
        accepted.iter().filter(|r| r.attempts > 0).count() >= 5,
        "the crowd needs resolving"
    );
    let sep = sky.config().separation;
    let worst = sampled_separation(&accepted, sep.horizontal_m, sep.vertical_m, 0.02);
    assert!(worst >= 1.0, "sampled separation {worst}");
    let mut single = Airspace::new(&grid, FleetConfig::default()).unwrap();
    for (intent, answer) in intents.iter().zip(&answers) {
        assert_eq!(single.request(intent).ok().as_ref(), answer.as_ref().ok());
    }
}

/// The study's scenario: 1,000 intents over the 2 km × 2 km × 200 m city, departures over
/// 30 minutes. Release only: `cargo test --release --test it fleet -- --ignored`.
#[test]
#[ignore = "2 km city, 1,000 flights: run in release"]
fn a_thousand_flights_over_the_2km_city() {
    let city = CityConfig {
        size_m: [2000.0, 2000.0, 200.0],
        ..CityConfig::default()
    };
    let grid = Scene::city(&city, 0).unwrap().voxelize(1.0).unwrap();
    let mut sky = Airspace::new(&grid, FleetConfig::default()).unwrap();
    let intents = random_intents(&sky, &RandomIntents::default()).unwrap();
    let accepted: Vec<Reservation> = sky
        .request_many(&intents)
        .into_iter()
        .filter_map(Result::ok)
        .collect();
    assert!(accepted.len() >= 950, "{} of 1000 accepted", accepted.len());
    let sep = sky.config().separation;
    let worst = sampled_separation(&accepted, sep.horizontal_m, sep.vertical_m, 0.1);
    assert!(worst >= 1.0, "sampled separation {worst}");
}

/// `dastar fleet` on a box scene and an intents file: the reservations load back, the summary
/// counts the refusal, and fleet.mcap holds one frame of drones per second.
#[test]
fn the_fleet_command_writes_its_four_files() {
    let dir = std::env::temp_dir().join(format!("dastar-it-fleet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("block.txt");
    std::fs::write(&scene, "bounds 0 0 0 300 300 60\n130 130 0 170 170 40\n").unwrap();
    let intents = dir.join("intents.jsonl");
    std::fs::write(
        &intents,
        concat!(
            "{\"id\": 1, \"start\": [10, 10, 2], \"goal\": [290, 20, 2], \"earliest_departure_s\": 0}\n",
            "{\"id\": 2, \"start\": [15, 10, 2], \"goal\": [290, 25, 2], \"earliest_departure_s\": 0, \"v_max_mps\": 4}\n",
            "{\"id\": 3, \"start\": [-5, 10, 2], \"goal\": [290, 25, 2], \"earliest_departure_s\": 0}\n",
        ),
    )
    .unwrap();
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_dastar"))
            .args(args)
            .output()
            .unwrap()
    };
    let out_dir = dir.join("out");
    let out = run(&[
        "fleet",
        "--map",
        scene.to_str().unwrap(),
        "--resolution",
        "1",
        "--intents",
        intents.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["intents"], 3);
    assert_eq!(summary["accepted"], 2);
    assert_eq!(summary["refused"]["invalid"], 1);
    assert_eq!(summary["routing"]["cruise"], 2);
    assert_eq!(summary["routing"]["sipp"], 0);
    assert!(
        summary["delay_s"]["max"].as_f64().unwrap() > 0.0,
        "{summary}"
    );
    let grid = dastar::grid::load_map(
        &scene,
        &dastar::grid::MapOptions {
            resolution: Some(1.0),
            ..dastar::grid::MapOptions::default()
        },
    )
    .unwrap();
    let sky = Airspace::load(out_dir.join("reservations.jsonl"), &grid).unwrap();
    assert_eq!(sky.reservations().map(|r| r.id).collect::<Vec<_>>(), [1, 2]);
    let bytes = std::fs::read(out_dir.join("fleet.mcap")).unwrap();
    let frames = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == dastar::fleet::TOPIC_FLEET)
        .count();
    let (first, last) = sky
        .reservations()
        .map(|r| r.flight.window_s())
        .fold((f64::INFINITY, 0.0_f64), |(a, b), (lo, hi)| {
            (a.min(lo), b.max(hi))
        });
    assert_eq!(frames, (last - first.max(0.0)).ceil() as usize + 1);
    assert!(std::fs::metadata(out_dir.join("fleet.png")).unwrap().len() > 1000);
    // Without intents: one error line, non-zero exit.
    let out = run(&[
        "fleet",
        "--map",
        scene.to_str().unwrap(),
        "--resolution",
        "1",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("error: give the intents") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
