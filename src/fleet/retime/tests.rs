#![expect(
    clippy::float_cmp,
    reason = "rests at the ends, an unchanged departure and stored stretches are exact"
)]

use nalgebra::Point3;
use proptest::prelude::*;

use super::super::route::legs_trajectory;
use super::super::simulate::reference_of;
use super::super::tests::small_map;
use super::super::*;
use super::{SLOW_FRACTION, slow_before, slowed_legs_trajectory};
use crate::nurbs::{SpeedLimits, Trajectory};

/// Checks the profile between its samples, every 1/50 of each interval: the positions are the
/// legs' points at the samples' arc lengths, the arc length advances as a constant
/// acceleration of at most `a_max` from each sample's speed to the next, the speed stays at or
/// below `v_max`, and at or below `SLOW_FRACTION·v_max` inside the slowed stretches.
fn assert_within_limits(
    t: &Trajectory,
    vertices: &[Point3<f64>],
    limits: &SpeedLimits,
    slowed: &[[f64; 2]],
) {
    let (v_max, a_max) = (limits.v_max_mps, limits.a_max_mps2);
    let tol = 1e-9 * (1.0 + v_max);
    let lengths: Vec<f64> = vertices.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let total: f64 = lengths.iter().sum();
    assert!((t.s_m[t.len() - 1] - total).abs() < 1e-9 * total);
    assert_eq!(t.velocity[0].norm(), 0.0);
    assert_eq!(t.velocity[t.len() - 1].norm(), 0.0);
    for i in 0..t.len() - 1 {
        let dt = t.t_s[i + 1] - t.t_s[i];
        assert!(dt > 0.0, "sample {i}");
        let (v0, v1) = (t.velocity[i].norm(), t.velocity[i + 1].norm());
        let acc = (v1 - v0) / dt;
        assert!(
            acc.abs() <= a_max * (1.0 + 1e-9),
            "acceleration {acc} at {i}"
        );
        // Constant acceleration from v0 to v1 covers the samples' arc-length difference.
        let ds = t.s_m[i + 1] - t.s_m[i];
        assert!(
            (ds - 0.5 * (v0 + v1) * dt).abs() < 1e-9 * (1.0 + ds),
            "sample {i}"
        );
        for k in 0..=50 {
            let tau = dt * f64::from(k) / 50.0;
            let v = v0 + acc * tau;
            let s = t.s_m[i] + v0 * tau + 0.5 * acc * tau * tau;
            assert!(v <= v_max + tol, "{v} m/s at s = {s}");
            if slowed.iter().any(|c| c[0] + 1e-9 < s && s < c[1] - 1e-9) {
                assert!(
                    v <= SLOW_FRACTION * v_max + tol,
                    "{v} m/s in a slowed stretch at {s}"
                );
            }
        }
        // The sample lies on the legs at its arc length.
        let mut rest = t.s_m[i];
        let mut leg = 0;
        while leg + 1 < lengths.len() && rest > lengths[leg] {
            rest -= lengths[leg];
            leg += 1;
        }
        let u = (vertices[leg + 1] - vertices[leg]) / lengths[leg];
        let p = vertices[leg] + u * rest.min(lengths[leg]);
        assert!((p - t.position[i]).norm() < 1e-6, "sample {i}");
    }
}

fn legs() -> impl Strategy<Value = Vec<Point3<f64>>> {
    (
        0.0..100.0f64,
        0.0..100.0f64,
        2.0..60.0f64,
        0.0..100.0f64,
        0.0..100.0f64,
    )
        .prop_filter("a cruise leg", |(x0, y0, _, x1, y1)| {
            (x1 - x0).hypot(y1 - y0) > 1.0
        })
        .prop_map(|(x0, y0, h, x1, y1)| {
            vec![
                Point3::new(x0, y0, 0.0),
                Point3::new(x0, y0, h),
                Point3::new(x1, y1, h),
                Point3::new(x1, y1, 0.0),
            ]
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn slowed_profiles_keep_the_limits_between_samples(
        vertices in legs(),
        v_max in 1.0..20.0f64,
        a_max in 0.5..5.0f64,
        stretches in prop::collection::vec((0.0..1.0f64, 0.0..0.5f64), 0..4),
    ) {
        let limits = SpeedLimits { v_max_mps: v_max, a_max_mps2: a_max, ..SpeedLimits::default() };
        let total: f64 = vertices.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let mut slowed = Vec::new();
        for (end, length) in stretches {
            slow_before(&mut slowed, end * total, length * total, total);
        }
        for w in slowed.windows(2) {
            prop_assert!(w[0][1] < w[1][0], "{slowed:?} not disjoint");
        }
        let t = slowed_legs_trajectory(&vertices, &limits, &slowed);
        assert_within_limits(&t, &vertices, &limits, &slowed);
        // No stretch: the time-optimal profile; a stretch only adds time.
        let fast = legs_trajectory(&vertices, &limits);
        let plain = slowed_legs_trajectory(&vertices, &limits, &[]);
        prop_assert!((plain.duration_s() - fast.duration_s()).abs() < 1e-9 * fast.duration_s());
        prop_assert!(t.duration_s() >= fast.duration_s() * (1.0 - 1e-12));
    }
}

#[test]
fn slowing_adds_the_asked_length_outside_the_slowed_stretches() {
    let mut slowed = Vec::new();
    assert!(slow_before(&mut slowed, 50.0, 10.0, 100.0));
    assert_eq!(slowed, vec![[40.0, 50.0]]);
    // 10 m more before 45 m: [40, 50] is skipped, [30, 40] added and merged.
    assert!(slow_before(&mut slowed, 45.0, 10.0, 100.0));
    assert_eq!(slowed, vec![[30.0, 50.0]]);
    // Past the start, the rest is taken forwards from the end.
    assert!(slow_before(&mut slowed, 5.0, 10.0, 100.0));
    assert_eq!(slowed, vec![[0.0, 10.0], [30.0, 50.0]]);
    let mut full = vec![[0.0, 100.0]];
    assert!(!slow_before(&mut full, 50.0, 10.0, 100.0));
}

/// An airspace at one cruise altitude with no departure delay, and two flights that cross
/// over the building at the same time: the second is re-timed.
fn crossing(
    retime_factors: Vec<f64>,
) -> (Airspace, Reservation, Intent, Result<Reservation, Refusal>) {
    let grid = small_map();
    let config = FleetConfig {
        cruise_altitudes_m: vec![50.0],
        max_delay_s: 0.0,
        retime_factors,
        ..FleetConfig::default()
    };
    let mut sky = Airspace::new(&grid, config).unwrap();
    let first = sky
        .request(&Intent::new(
            1,
            Point3::new(10.0, 150.0, 2.0),
            Point3::new(290.0, 150.0, 2.0),
            0.0,
        ))
        .unwrap();
    let intent = Intent::new(
        2,
        Point3::new(150.0, 10.0, 2.0),
        Point3::new(150.0, 290.0, 2.0),
        0.0,
    );
    let second = sky.request(&intent);
    (sky, first, intent, second)
}

#[test]
fn a_crossing_is_slowed_over_a_stretch_only() {
    let (sky, first, intent, second) = crossing(vec![1.25, 1.5, 2.0]);
    let second = second.unwrap();
    let sep = sky.config().separation;
    assert_eq!(second.retime(), "stretch", "{second:?}");
    assert_eq!(second.departure_s(), intent.earliest_departure_s);
    assert_eq!((second.delay_s, second.retime_factor), (0.0, 1.0));
    assert!(second.attempts >= 1);
    assert!(conflicts(&first.flight, &second.flight, &sep).is_empty());
    assert!(second.flight.max_speed_mps() <= intent.limits.v_max_mps * (1.0 + 1e-12));
    let slowed_length: f64 = second.slowed_m.iter().map(|c| c[1] - c[0]).sum();
    assert!(
        slowed_length < 0.5 * second.length_m,
        "{:?}",
        second.slowed_m
    );
    let reference = reference_of(&second);
    assert_within_limits(&reference, &second.route, &intent.limits, &second.slowed_m);
    // The reference the simulator flies is the reserved flight.
    let cfg = sky.config();
    let rebuilt = Flight::from_trajectory(
        &reference,
        second.departure_s(),
        cfg.uav_radius_m,
        cfg.rest,
        cfg.hold_s,
    )
    .unwrap();
    assert_eq!(rebuilt, second.flight);
    // The least uniform slow-down that clears the first flight, in steps of 1 %, adds more.
    let fast = sky.as_asked(&intent).unwrap();
    let uniform = (101..=400)
        .map(|k| f64::from(k) / 100.0)
        .find(|&k| conflicts(&first.flight, &fast.retimed(0.0, k).unwrap(), &sep).is_empty())
        .expect("some uniform slow-down clears the crossing");
    let uniform_added = fast.duration_s() * (uniform - 1.0);
    assert!(
        second.added_time_s > 0.0 && second.added_time_s < uniform_added,
        "stretch {} s, uniform ×{uniform} {uniform_added} s",
        second.added_time_s
    );
    assert!((second.added_time_s - (second.flight.duration_s() - fast.duration_s())).abs() < 1e-9);
}

#[test]
fn a_late_stretch_is_refused() {
    let grid = small_map();
    // Without the search, which would fly the trip around the building at street level.
    let config = FleetConfig {
        cruise_altitudes_m: vec![50.0],
        max_delay_s: 0.0,
        retime_factors: vec![],
        sipp_max_expansions: 0,
        ..FleetConfig::default()
    };
    let mut sky = Airspace::new(&grid, config).unwrap();
    sky.request(&Intent::new(
        1,
        Point3::new(10.0, 150.0, 2.0),
        Point3::new(290.0, 150.0, 2.0),
        0.0,
    ))
    .unwrap();
    let mut intent = Intent::new(
        2,
        Point3::new(150.0, 10.0, 2.0),
        Point3::new(150.0, 290.0, 2.0),
        0.0,
    );
    let solo = sky.as_asked(&intent).unwrap();
    // No time to spare: no slowing fits.
    intent.latest_arrival_s = Some(solo.arrival_s() + 0.01);
    assert!(matches!(
        sky.request(&intent),
        Err(Refusal::NoSlot { id: 2, .. })
    ));
}

#[test]
fn slowed_reservations_save_and_load_exactly_and_batches_equal_single_requests() {
    let grid = small_map();
    let config = FleetConfig {
        max_delay_s: 20.0,
        ..FleetConfig::default()
    };
    let mut batch = Airspace::new(&grid, config.clone()).unwrap();
    let mut single = Airspace::new(&grid, config).unwrap();
    let intents = random_intents(
        &batch,
        &RandomIntents {
            count: 80,
            seed: 3,
            window_s: 60.0,
            min_distance_m: 150.0,
            ..RandomIntents::default()
        },
    )
    .unwrap();
    let many = batch.request_many(&intents);
    for (intent, answer) in intents.iter().zip(&many) {
        match (single.request(intent), answer) {
            (Ok(a), Ok(b)) => assert_eq!(&a, b),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            (a, b) => panic!("intent {}: {a:?} one by one, {b:?} in the batch", intent.id),
        }
    }
    let accepted: Vec<&Reservation> = many.iter().filter_map(|a| a.as_ref().ok()).collect();
    assert!(
        accepted.iter().any(|r| r.retime() == "stretch"),
        "the crowd needs some stretches slowed"
    );
    let sep = batch.config().separation;
    for (i, a) in accepted.iter().enumerate() {
        for b in &accepted[i + 1..] {
            assert!(
                conflicts(&a.flight, &b.flight, &sep).is_empty(),
                "{} and {}",
                a.id,
                b.id
            );
        }
    }
    let dir = std::env::temp_dir().join(format!("dastar-fleet-retime-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sky.jsonl");
    batch.save(&path).unwrap();
    let loaded = Airspace::load(&path, &grid).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let before: Vec<&Reservation> = batch.reservations().collect();
    let after: Vec<&Reservation> = loaded.reservations().collect();
    assert_eq!(before, after);
    for (a, b) in before.iter().zip(&after) {
        let bits = |r: &Reservation| -> Vec<u64> {
            r.slowed_m
                .iter()
                .flatten()
                .chain([&r.added_time_s])
                .map(|x| x.to_bits())
                .collect()
        };
        assert_eq!(bits(a), bits(b));
    }
}
