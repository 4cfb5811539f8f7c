use nalgebra::Point3;
use proptest::prelude::*;

use super::route::legs_trajectory;
use super::*;
use crate::grid::{Aabb, Scene, VoxelGrid};
use crate::nurbs::SpeedLimits;

/// A 300 × 300 × 60 m map with one 40 m building in the middle, at 1 m.
pub(super) fn small_map() -> VoxelGrid {
    Scene::new(
        Aabb {
            min: Point3::origin(),
            max: Point3::new(300.0, 300.0, 60.0),
        },
        vec![Aabb {
            min: Point3::new(130.0, 130.0, 0.0),
            max: Point3::new(170.0, 170.0, 40.0),
        }],
    )
    .unwrap()
    .voxelize(1.0)
    .unwrap()
}

/// A flight along straight legs through `points`, departing at `departure_s`.
fn flight(points: &[Point3<f64>], departure_s: f64, rest: Rest, hold_s: f64) -> Flight {
    let trajectory = legs_trajectory(points, &SpeedLimits::default());
    Flight::from_trajectory(&trajectory, departure_s, 0.5, rest, hold_s).unwrap()
}

/// Whether two flights' tracks break `sep` at `t` (both in the airspace).
fn breaks(a: &Flight, b: &Flight, sep: &Separation, t: f64) -> bool {
    let inside = |f: &Flight| {
        let (lo, hi) = f.window_s();
        (lo..=hi).contains(&t)
    };
    let d = b.position(t) - a.position(t);
    inside(a) && inside(b) && d.xy().norm() < sep.horizontal_m && d.z.abs() < sep.vertical_m
}

fn point() -> impl Strategy<Value = Point3<f64>> {
    (0.0..60.0f64, 0.0..60.0f64, 0.0..20.0f64).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

fn random_flight() -> impl Strategy<Value = Flight> {
    (
        point(),
        point(),
        point(),
        0.0..20.0f64,
        prop::bool::ANY,
        0.0..5.0f64,
    )
        .prop_filter("legs of positive length", |(a, b, c, ..)| {
            (b - a).norm() > 0.5 && (c - b).norm() > 0.5
        })
        .prop_map(|(a, b, c, departure, pad, hold)| {
            let rest = if pad { Rest::Pad } else { Rest::Hover };
            flight(&[a, b, c], departure, rest, hold)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    /// Every densely sampled instant that breaks the separation lies in a reported interval,
    /// every reported interval really breaks the enlarged minima at its closest approach, and
    /// the early-exit answer agrees.
    #[test]
    fn conflicts_match_dense_sampling(a in random_flight(), b in random_flight(), sh in 2.0..15.0f64, sv in 1.0..8.0f64) {
        let sep = Separation { horizontal_m: sh, vertical_m: sv };
        let found = conflicts(&a, &b, &sep);
        let (lo, hi) = (a.window_s().0.min(b.window_s().0), a.window_s().1.max(b.window_s().1));
        let steps = ((hi - lo) / 0.005).ceil() as usize;
        for k in 0..=steps {
            let t = lo + (hi - lo) * k as f64 / steps as f64;
            if breaks(&a, &b, &sep, t) {
                prop_assert!(
                    found.iter().any(|c| c.start_s - 1e-9 <= t && t <= c.end_s + 1e-9),
                    "t = {t} breaks the separation outside {found:?}"
                );
            }
        }
        let (h, v) = conflict::limits(&a, &b, &sep);
        for c in &found {
            prop_assert!(c.start_s <= c.closest.t_s && c.closest.t_s <= c.end_s);
            let d = b.position(c.closest.t_s) - a.position(c.closest.t_s);
            prop_assert!(d.xy().norm() <= h + 1e-6 && d.z.abs() <= v + 1e-6, "{c:?}");
            prop_assert!((d.xy().norm() - c.closest.horizontal_m).abs() < 1e-6);
        }
        for w in found.windows(2) {
            prop_assert!(w[0].end_s < w[1].start_s, "intervals are disjoint and ordered");
        }
        prop_assert_eq!(first_conflict(&a, &b, &sep).is_some(), !found.is_empty());
        // Symmetric.
        prop_assert_eq!(conflicts(&b, &a, &sep).len(), found.len());
    }

    /// The track stays within the deviation bound of the exact bang-coast-bang motion.
    #[test]
    fn the_track_keeps_within_its_deviation(a in point(), b in point(), v in 1.0..15.0f64, acc in 0.5..6.0f64) {
        prop_assume!((b - a).norm() > 0.5);
        let limits = SpeedLimits { v_max_mps: v, a_max_mps2: acc, ..SpeedLimits::default() };
        let f = Flight::from_trajectory(&legs_trajectory(&[a, b], &limits), 0.0, 0.5, Rest::Hover, 0.0).unwrap();
        let length = (b - a).norm();
        let peak = v.min((acc * length).sqrt());
        let ramp = peak / acc;
        let total = f.duration_s();
        let exact = |t: f64| {
            let s = if t < ramp {
                0.5 * acc * t * t
            } else if t > total - ramp {
                let r = total - t;
                length - 0.5 * acc * r * r
            } else {
                0.5 * acc * ramp * ramp + peak * (t - ramp)
            };
            a + (b - a) * (s / length)
        };
        prop_assert!((total - (2.0 * ramp + (length - peak * ramp) / peak)).abs() < 1e-9);
        prop_assert!(f.deviation_m() <= acc * super::route::RAMP_STEP_S.powi(2) / 8.0 + TRACK_TOLERANCE_M + 1e-9);
        for k in 0..=2000 {
            let t = total * f64::from(k) / 2000.0;
            prop_assert!((f.position(t) - exact(t)).norm() <= f.deviation_m() + 1e-9);
        }
    }
}

#[test]
fn rest_positions_outside_the_flight() {
    let (a, b) = (Point3::new(0.0, 0.0, 1.0), Point3::new(50.0, 0.0, 1.0));
    let f = flight(&[a, b], 100.0, Rest::Pad, 20.0);
    assert_eq!(f.position(0.0), a);
    assert_eq!(f.position(99.0), a);
    assert_eq!(f.position(1e6), b);
    assert_eq!(f.window_s(), (80.0, f.arrival_s() + 20.0));
    assert!(f.max_speed_mps() <= 5.0 + 1e-12);
    // Retiming keeps the ends and scales the duration.
    let slow = f.retimed(200.0, 2.0).unwrap();
    assert!((slow.duration_s() - 2.0 * f.duration_s()).abs() < 1e-9);
    assert_eq!(slow.position(slow.arrival_s() + 1.0), b);
    assert!(f.retimed(0.0, 0.5).is_err());
}

#[test]
fn crossing_flights_conflict_and_report_the_crossing() {
    let sep = Separation::default();
    let a = flight(
        &[Point3::new(0.0, 50.0, 10.0), Point3::new(100.0, 50.0, 10.0)],
        0.0,
        Rest::Hover,
        0.0,
    );
    let b = flight(
        &[Point3::new(50.0, 0.0, 10.0), Point3::new(50.0, 100.0, 10.0)],
        0.0,
        Rest::Hover,
        0.0,
    );
    let found = conflicts(&a, &b, &sep);
    assert_eq!(found.len(), 1, "{found:?}");
    let c = found[0];
    // Same speed profile from the same distance: they meet at the crossing at mid-flight.
    assert!((c.closest.t_s - a.duration_s() / 2.0).abs() < 0.05, "{c:?}");
    assert!(c.closest.horizontal_m < 0.1);
    assert!((c.closest.a - Point3::new(50.0, 50.0, 10.0)).norm() < 0.2);
    assert_eq!(c.kind, ConflictKind::Air);
    // 6 m higher, the vertical minimum holds.
    let high = flight(
        &[Point3::new(50.0, 0.0, 16.0), Point3::new(50.0, 100.0, 16.0)],
        0.0,
        Rest::Hover,
        0.0,
    );
    assert!(conflicts(&a, &high, &sep).is_empty());
}

#[test]
fn pads_conflict_as_pads() {
    let sep = Separation::default();
    let a = flight(
        &[Point3::new(0.0, 0.0, 1.0), Point3::new(0.0, 0.0, 30.0)],
        0.0,
        Rest::Pad,
        60.0,
    );
    // Takes off from 3 m away while the other is still on its pad: the pads touch.
    let b = flight(
        &[Point3::new(3.0, 0.0, 1.0), Point3::new(300.0, 0.0, 1.0)],
        -40.0,
        Rest::Pad,
        60.0,
    );
    let found = conflicts(&a, &b, &sep);
    assert!(!found.is_empty());
    assert_eq!(found[0].kind, ConflictKind::Pad);
}

/// Brute force against the broad phase: every flight in conflict with the query is among the
/// candidates.
#[test]
fn the_broad_phase_keeps_every_conflicting_flight() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let sep = Separation::default();
    let mut p = || {
        Point3::new(
            rng.random_range(0.0..800.0),
            rng.random_range(0.0..800.0),
            rng.random_range(0.0..30.0),
        )
    };
    let flights: Vec<Flight> = (0..300)
        .map(|i| flight(&[p(), p(), p()], f64::from(i) * 2.0, Rest::Hover, 10.0))
        .collect();
    let mut index = index::SpaceTimeIndex::default();
    for (i, f) in flights.iter().enumerate().skip(1) {
        index.insert(i as u32, f);
    }
    let mut candidates = Vec::new();
    let q = &flights[0];
    index.candidates(
        q,
        sep.horizontal_m + q.deviation_m() + 1e-6,
        sep.vertical_m + q.deviation_m() + 1e-6,
        &mut candidates,
    );
    let mut conflicting = 0;
    for (i, f) in flights.iter().enumerate().skip(1) {
        if !conflicts(q, f, &sep).is_empty() {
            conflicting += 1;
            assert!(
                candidates.contains(&(i as u32)),
                "flight {i} conflicts but was left out"
            );
        }
    }
    assert!(conflicting > 0, "the scenario has conflicts to find");
    assert!(
        candidates.len() < flights.len() / 2,
        "{} candidates of {}",
        candidates.len(),
        flights.len()
    );
    // Removing a flight leaves it out.
    let first = candidates[0];
    index.remove(first, &flights[first as usize]);
    index.candidates(
        q,
        sep.horizontal_m + 1.0,
        sep.vertical_m + 1.0,
        &mut candidates,
    );
    assert!(!candidates.contains(&first));
}

fn crowd(sky: &Airspace, count: usize, seed: u64) -> Vec<Intent> {
    random_intents(
        sky,
        &RandomIntents {
            count,
            seed,
            window_s: 120.0,
            min_distance_m: 150.0,
            ..RandomIntents::default()
        },
    )
    .unwrap()
}

#[test]
fn accepted_flights_are_pairwise_separated() {
    let grid = small_map();
    let mut sky = Airspace::new(&grid, FleetConfig::default()).unwrap();
    let intents = crowd(&sky, 60, 1);
    let answers = sky.request_many(&intents);
    let accepted: Vec<&Reservation> = answers.iter().filter_map(|a| a.as_ref().ok()).collect();
    assert!(accepted.len() >= 50, "{} accepted", accepted.len());
    assert!(
        accepted.iter().any(|r| r.attempts > 0),
        "the crowd needs some resolving"
    );
    let sep = sky.config().separation;
    for (i, a) in accepted.iter().enumerate() {
        for b in &accepted[i + 1..] {
            assert!(
                conflicts(&a.flight, &b.flight, &sep).is_empty(),
                "{} and {}",
                a.id,
                b.id
            );
        }
        // Routes keep the radius from the building.
        assert!(sky.world().certify(&a.route, 0.5).unwrap().is_clear());
        assert!(
            sky.conflicts_of(&a.flight)
                .iter()
                .all(|(id, _)| *id == a.id)
        );
    }
}

#[test]
fn a_batch_equals_one_by_one_requests() {
    let grid = small_map();
    let mut batch = Airspace::new(&grid, FleetConfig::default()).unwrap();
    let mut single = Airspace::new(&grid, FleetConfig::default()).unwrap();
    let mut intents = crowd(&batch, 60, 2);
    intents.push(intents[3].clone()); // a duplicate id, refused in both
    let many = batch.request_many(&intents);
    for (intent, answer) in intents.iter().zip(&many) {
        match (single.request(intent), answer) {
            (Ok(a), Ok(b)) => assert_eq!(&a, b),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            (a, b) => panic!("intent {}: {a:?} one by one, {b:?} in the batch", intent.id),
        }
    }
    assert!(matches!(
        many.last(),
        Some(Err(Refusal::Invalid {
            source: FleetError::DuplicateId { .. },
            ..
        }))
    ));
}

#[test]
fn conflicting_requests_are_delayed_retimed_or_rerouted_in_that_order() {
    let grid = small_map();
    let config = FleetConfig {
        max_delay_s: 60.0,
        ..FleetConfig::default()
    };
    let mut sky = Airspace::new(&grid, config).unwrap();
    let (s, g) = (Point3::new(10.0, 10.0, 2.0), Point3::new(290.0, 20.0, 2.0));
    let first = sky.request(&Intent::new(1, s, g, 0.0)).unwrap();
    assert_eq!(
        (first.delay_s, first.retime_factor, first.attempts),
        (0.0, 1.0, 0)
    );
    // The same trip from the pad next door: it waits until the first one has climbed away.
    let second = sky
        .request(&Intent::new(
            2,
            s + nalgebra::Vector3::new(5.0, 0.0, 0.0),
            g + nalgebra::Vector3::new(0.0, 5.0, 0.0),
            0.0,
        ))
        .unwrap();
    assert!(second.attempts > 0);
    // Its pad is 5 m from the first one's, which climbs clear of it about 2.3 s after departing;
    // a delay (tried before re-timing and other altitudes) frees it once both pad holds are apart.
    assert!(
        second.delay_s >= 30.0 && second.retime_factor <= 1.0,
        "{second:?}"
    );
    let sep = sky.config().separation;
    assert!(conflicts(&first.flight, &second.flight, &sep).is_empty());
    // Cancelled, its slot is free again.
    let cancelled = sky.cancel(1).unwrap();
    assert_eq!(cancelled.id, 1);
    assert!(sky.get(1).is_none());
    assert!(matches!(
        sky.cancel(1),
        Err(FleetError::UnknownId { id: 1 })
    ));
    let again = sky.request(&Intent::new(3, s, g, 0.0)).unwrap();
    assert!(conflicts(&again.flight, &second.flight, &sep).is_empty());
}

#[test]
fn refusals_say_why() {
    let grid = small_map();
    // The refusals of the slots before the search (which would fly the head-on trip along the
    // street); its own are in `sipp/tests.rs`.
    let config = FleetConfig {
        cruise_altitudes_m: vec![50.0],
        max_delay_s: 30.0,
        retime_factors: vec![],
        sipp_max_expansions: 0,
        ..FleetConfig::default()
    };
    let mut sky = Airspace::new(&grid, config).unwrap();
    let (s, g) = (Point3::new(10.0, 10.0, 2.0), Point3::new(290.0, 10.0, 2.0));
    sky.request(&Intent::new(1, s, g, 0.0)).unwrap();
    // The same pad at the same time, with no room to wait: the pad is taken.
    let mut same = Intent::new(
        2,
        s + nalgebra::Vector3::new(2.0, 0.0, 0.0),
        Point3::new(10.0, 290.0, 2.0),
        0.0,
    );
    same.latest_arrival_s = Some(200.0);
    let refusal = sky.request(&same).unwrap_err();
    assert!(
        matches!(
            refusal,
            Refusal::PadOccupied {
                id: 2,
                end: End::Start,
                by: 1
            }
        ),
        "{refusal}"
    );
    assert_eq!(refusal.reason(), "pad_occupied");
    // Head-on along the same line at the only altitude, with an arrival too early to wait for.
    let mut head_on = Intent::new(
        3,
        Point3::new(290.0, 14.0, 2.0),
        Point3::new(10.0, 14.0, 2.0),
        0.0,
    );
    head_on.latest_arrival_s = Some(110.0);
    let refusal = sky.request(&head_on).unwrap_err();
    assert!(
        matches!(&refusal, Refusal::NoSlot { id: 3, blocking, .. } if blocking == &[1]),
        "{refusal}"
    );
    // Across the building below its roof: no route.
    let mut low = Airspace::new(
        &grid,
        FleetConfig {
            cruise_altitudes_m: vec![20.0],
            ..FleetConfig::default()
        },
    )
    .unwrap();
    let refusal = low
        .request(&Intent::new(
            4,
            Point3::new(10.0, 150.0, 2.0),
            Point3::new(290.0, 150.0, 2.0),
            0.0,
        ))
        .unwrap_err();
    assert_eq!(refusal.reason(), "no_route", "{refusal}");
}

/// What a bad intent's error must look like.
type Expected = fn(&FleetError) -> bool;

#[test]
fn bad_intents_are_typed_errors() {
    let grid = small_map();
    let mut sky = Airspace::new(&grid, FleetConfig::default()).unwrap();
    let ok = Intent::new(
        1,
        Point3::new(10.0, 10.0, 2.0),
        Point3::new(290.0, 10.0, 2.0),
        0.0,
    );
    let cases: Vec<(Intent, Expected)> = vec![
        (
            Intent {
                start: Point3::new(-5.0, 10.0, 2.0),
                ..ok.clone()
            },
            |e| matches!(e, FleetError::OutsideMap { name: "start", .. }),
        ),
        (
            Intent {
                goal: Point3::new(150.0, 150.0, 10.0),
                ..ok.clone()
            },
            |e| matches!(e, FleetError::Occupied { name: "goal", .. }),
        ),
        (
            Intent {
                start: Point3::new(f64::NAN, 10.0, 2.0),
                ..ok.clone()
            },
            |e| matches!(e, FleetError::NonFinite { name: "start", .. }),
        ),
        (
            Intent {
                earliest_departure_s: f64::INFINITY,
                ..ok.clone()
            },
            |e| matches!(e, FleetError::NonFinite { .. }),
        ),
        (
            Intent {
                latest_arrival_s: Some(-1.0),
                ..ok.clone()
            },
            |e| {
                matches!(
                    e,
                    FleetError::Invalid {
                        field: "latest_arrival_s",
                        ..
                    }
                )
            },
        ),
        (
            Intent {
                goal: ok.start,
                ..ok.clone()
            },
            |e| matches!(e, FleetError::Invalid { field: "goal", .. }),
        ),
        (
            Intent {
                limits: SpeedLimits {
                    v_max_mps: 0.0,
                    ..SpeedLimits::default()
                },
                ..ok.clone()
            },
            |e| matches!(e, FleetError::Dastar(_)),
        ),
    ];
    for (intent, expected) in cases {
        match sky.request(&intent) {
            Err(Refusal::Invalid { source, .. }) => assert!(expected(&source), "{source}"),
            other => panic!("{intent:?}: {other:?}"),
        }
    }
    assert!(sky.is_empty());
}

#[test]
fn bad_configurations_and_trajectories_are_typed_errors() {
    let grid = small_map();
    let bad = |c: FleetConfig| Airspace::new(&grid, c).unwrap_err();
    assert!(matches!(
        bad(FleetConfig {
            separation: Separation {
                horizontal_m: -1.0,
                vertical_m: 5.0
            },
            ..FleetConfig::default()
        }),
        FleetError::Invalid {
            field: "separation.horizontal_m",
            ..
        }
    ));
    assert!(matches!(
        bad(FleetConfig {
            delay_step_s: 0.0,
            ..FleetConfig::default()
        }),
        FleetError::Invalid {
            field: "delay_step_s",
            ..
        }
    ));
    assert!(matches!(
        bad(FleetConfig {
            delay_step_s: 1e-6,
            ..FleetConfig::default()
        }),
        FleetError::Invalid {
            field: "delay_step_s",
            ..
        }
    ));
    assert!(matches!(
        bad(FleetConfig {
            retime_factors: vec![0.5],
            ..FleetConfig::default()
        }),
        FleetError::Invalid {
            field: "retime_factors",
            ..
        }
    ));
    assert!(matches!(
        bad(FleetConfig {
            hold_s: f64::NAN,
            ..FleetConfig::default()
        }),
        FleetError::Invalid {
            field: "hold_s",
            ..
        }
    ));
    assert!(matches!(
        bad(FleetConfig {
            cruise_altitudes_m: vec![80.0],
            ..FleetConfig::default()
        }),
        FleetError::Invalid {
            field: "cruise_altitudes_m",
            ..
        }
    ));
    let empty = Trajectory::default();
    assert!(matches!(
        Flight::from_trajectory(&empty, 0.0, 0.5, Rest::Pad, 0.0),
        Err(FleetError::BadTrajectory { .. })
    ));
}

use crate::nurbs::Trajectory;

#[test]
fn save_and_load_are_exact() {
    let grid = small_map();
    let mut sky = Airspace::new(
        &grid,
        FleetConfig {
            rest: Rest::Hover,
            ..FleetConfig::default()
        },
    )
    .unwrap();
    let intents = crowd(&sky, 30, 4);
    let _ = sky.request_many(&intents);
    sky.cancel(intents[0].id).unwrap();
    let dir = std::env::temp_dir().join(format!("dastar-fleet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sky.jsonl");
    sky.save(&path).unwrap();
    let loaded = Airspace::load(&path, &grid).unwrap();
    let before: Vec<&Reservation> = sky.reservations().collect();
    let after: Vec<&Reservation> = loaded.reservations().collect();
    assert_eq!(before.len(), after.len());
    for (a, b) in before.iter().zip(&after) {
        assert_eq!(a, b);
        let (ta, pa) = a.flight.track();
        let (tb, pb) = b.flight.track();
        assert!(ta.iter().zip(tb).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(pa.iter().zip(pb).all(|(x, y)| {
            x.iter()
                .zip(y.iter())
                .all(|(u, v)| u.to_bits() == v.to_bits())
        }));
    }
    // A version 2 file (no routing, hovers or search settings) reads as the same cruise
    // reservations under the default search settings.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut cruise = Vec::new();
    let old: Vec<String> = text
        .lines()
        .enumerate()
        .filter_map(|(n, line)| {
            let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
            let o = v.as_object_mut().unwrap();
            if n == 0 {
                o.insert("version".into(), 2.into());
                let c = o["config"].as_object_mut().unwrap();
                for key in ["sipp_spacing_m", "sipp_level_m", "sipp_max_expansions"] {
                    assert!(c.remove(key).is_some(), "{key}");
                }
            } else {
                if o.remove("routing") != Some("cruise".into()) {
                    return None;
                }
                assert!(o.remove("hover_s").is_some());
                cruise.push(before[n - 1]);
            }
            Some(v.to_string())
        })
        .collect();
    assert!(cruise.len() > 20, "{} cruise reservations", cruise.len());
    let v2 = dir.join("sky-v2.jsonl");
    std::fs::write(&v2, old.join("\n")).unwrap();
    let from_v2 = Airspace::load(&v2, &grid).unwrap();
    assert!(from_v2.reservations().eq(cruise.iter().copied()));
    let defaults = FleetConfig::default();
    assert_eq!(
        from_v2.config().sipp_max_expansions,
        defaults.sipp_max_expansions
    );
    // Version 3 needs the search settings and the routing.
    let v3 = old.join("\n").replacen("\"version\":2", "\"version\":3", 1);
    std::fs::write(&v2, v3).unwrap();
    assert!(matches!(
        Airspace::load(&v2, &grid),
        Err(FleetError::Format { .. })
    ));
    assert_eq!(loaded.config().rest, Rest::Hover);
    // The loaded airspace answers the next request as the original does.
    let mut original = sky;
    let mut reloaded = loaded;
    let next = crowd(&original, 5, 5);
    for i in &next {
        let (a, b) = (original.request(i), reloaded.request(i));
        assert_eq!(a.as_ref().ok(), b.as_ref().ok());
    }
    // A wrong version is refused with the line.
    let text =
        std::fs::read_to_string(&path)
            .unwrap()
            .replacen("\"version\":3", "\"version\":9", 1);
    std::fs::write(&path, text).unwrap();
    assert!(matches!(
        Airspace::load(&path, &grid),
        Err(FleetError::Format { line: 1, .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn flown_flights_keep_their_separation() {
    let grid = small_map();
    let mut sky = Airspace::new(&grid, FleetConfig::default()).unwrap();
    let intents = crowd(&sky, 12, 6);
    let _ = sky.request_many(&intents);
    let sim = crate::quadsim::SimConfig {
        dt_s: 0.01,
        log_every: 1,
        ..crate::quadsim::SimConfig::default()
    };
    let flown = simulate(&sky, &sim).unwrap();
    assert_eq!(flown.flights, sky.len());
    assert_eq!(flown.reached, sky.len());
    assert!(flown.flight_seconds > 0.0 && flown.span_s > 0.0);
    assert!(flown.losses.is_empty(), "{:?}", flown.losses);
    for n in &flown.near {
        assert!(n.horizontal_m >= 10.0, "{n:?}");
    }
}
