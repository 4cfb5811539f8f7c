use nalgebra::Point3;

use super::super::route::legs_trajectory;
use super::super::tests::small_map;
use super::super::*;
use super::lattice::Lattice;
use super::{SippRequest, hovering_legs_trajectory, rest_to_rest_s, search};
use crate::grid::VoxelGrid;
use crate::nurbs::SpeedLimits;

/// Step of the dense checks, s: at 5 m/s each, two tracks move at most 0.5 m relative to each
/// other between samples.
const DENSE_DT_S: f64 = 0.05;

/// The airspace over the small map (a 40 m building in the middle, cruise altitudes 41.5, 47.5
/// and 53.5 m), delays up to 60 s.
fn sky(grid: &VoxelGrid, sipp_max_expansions: usize) -> Airspace {
    Airspace::new(
        grid,
        FleetConfig {
            max_delay_s: 60.0,
            sipp_max_expansions,
            ..FleetConfig::default()
        },
    )
    .unwrap()
}

/// A vehicle hovering at `at` from `from_s` to `to_s`, reserved under `id` without a check.
fn park(sky: &mut Airspace, id: u64, at: Point3<f64>, from_s: f64, to_s: f64) -> Reservation {
    // A 1 m hop, hovering at both ends for most of the time.
    let hop = [at, at + nalgebra::Vector3::new(0.0, 0.0, 0.2)];
    let trajectory = legs_trajectory(&hop, &SpeedLimits::default());
    let hold = (to_s - from_s - trajectory.duration_s()) / 2.0;
    let flight =
        Flight::from_trajectory(&trajectory, from_s + hold, 0.5, Rest::Hover, hold).unwrap();
    let r = Reservation {
        id,
        priority: 0,
        flight,
        route: hop.to_vec(),
        altitude_m: at.z,
        limits: SpeedLimits::default(),
        delay_s: 0.0,
        retime_factor: 1.0,
        slowed_m: Vec::new(),
        added_time_s: 0.0,
        length_m: 0.2,
        solo_length_m: 0.2,
        solo_duration_s: trajectory.duration_s(),
        attempts: 0,
        routing: Routing::Cruise,
        hover_s: Vec::new(),
    };
    sky.insert_unchecked(r.clone()).unwrap();
    r
}

/// Vehicles hovering above the building's middle at every cruise altitude for an hour: every
/// cruise route across the building meets one of them.
fn block_the_altitudes(sky: &mut Airspace) -> Vec<Reservation> {
    let altitudes = sky.cruise_altitudes_m().to_vec();
    altitudes
        .iter()
        .enumerate()
        .map(|(n, &h)| {
            park(
                sky,
                100 + n as u64,
                Point3::new(150.0, 150.0, h),
                -100.0,
                3600.0,
            )
        })
        .collect()
}

/// The trip across the building, with 60 s to spare over its cruise route's time.
fn across(id: u64) -> Intent {
    let mut intent = Intent::new(
        id,
        Point3::new(20.0, 150.0, 2.0),
        Point3::new(280.0, 150.0, 2.0),
        0.0,
    );
    intent.latest_arrival_s = Some(180.0);
    intent
}

/// The smallest of `max(horizontal / S_h, vertical / S_v)` between two flights sampled every
/// [`DENSE_DT_S`] while both are in the airspace (≥ 1: separated).
fn dense_separation(a: &Flight, b: &Flight, sep: &Separation) -> f64 {
    let (lo, hi) = (
        a.window_s().0.max(b.window_s().0),
        a.window_s().1.min(b.window_s().1),
    );
    let steps = ((hi - lo) / DENSE_DT_S).ceil().max(0.0) as usize;
    (0..=steps)
        .map(|k| {
            let t = (lo + k as f64 * DENSE_DT_S).min(hi);
            let d = b.position(t) - a.position(t);
            (d.xy().norm() / sep.horizontal_m).max(d.z.abs() / sep.vertical_m)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_route_around_is_found_when_every_altitude_and_delay_is_blocked() {
    let grid = small_map();
    // Without the search: every altitude and every delay that arrives in time is blocked.
    let mut without = sky(&grid, 0);
    block_the_altitudes(&mut without);
    let refusal = without.request(&across(1)).unwrap_err();
    assert_eq!(refusal.reason(), "no_slot", "{refusal}");

    let mut with = sky(&grid, FleetConfig::default().sipp_max_expansions);
    let blockers = block_the_altitudes(&mut with);
    let r = with.request(&across(1)).unwrap();
    assert_eq!(r.routing, Routing::SafeInterval);
    assert_eq!(r.routing.name(), "sipp");
    assert!(r.attempts > 0);
    assert!(r.arrival_s() <= 180.0, "{}", r.arrival_s());
    assert_eq!(r.hover_s.len(), r.route.len());
    assert_eq!(r.route[0], across(1).start);
    assert_eq!(r.route[r.route.len() - 1], across(1).goal);
    // The exact solver agrees, and so does dense sampling, independently of it.
    let sep = with.config().separation;
    for b in &blockers {
        assert!(conflicts(&r.flight, &b.flight, &sep).is_empty(), "{}", b.id);
        let closest = dense_separation(&r.flight, &b.flight, &sep);
        assert!(closest >= 1.0, "flight {}: {closest}", b.id);
    }
    // Within the vehicle's limits, along the whole profile.
    let limits = SpeedLimits::default();
    assert!(r.flight.max_speed_mps() <= limits.v_max_mps + 1e-9);
    let trajectory = hovering_legs_trajectory(&r.route, &r.limits, &r.hover_s);
    for (v, a) in trajectory.velocity.iter().zip(&trajectory.acceleration) {
        assert!(v.norm() <= limits.v_max_mps + 1e-9 && a.norm() <= limits.a_max_mps2 + 1e-9);
    }
    // Clear of the building by the UAV radius, sampled densely along the track.
    let (t0, t1) = (r.departure_s(), r.arrival_s());
    let steps = ((t1 - t0) / DENSE_DT_S).ceil() as usize;
    for k in 0..=steps {
        let p = r.flight.position(t0 + (t1 - t0) * k as f64 / steps as f64);
        let clearance = with
            .world()
            .distance_to_nearest(&p)
            .map_or(f64::INFINITY, |c| c.0);
        assert!(clearance >= 0.5, "{p} is {clearance} m from the building");
    }
    assert!(with.world().certify(&r.route, 0.5).unwrap().is_clear());
    // Every accepted pair, the search's included, checked by the airspace's own solver.
    assert!(
        with.conflicts_of(&r.flight)
            .iter()
            .all(|(id, _)| *id == r.id)
    );
}

#[test]
fn the_search_waits_out_a_goal_taken_for_a_while() {
    let grid = small_map();
    let mut sky = sky(&grid, FleetConfig::default().sipp_max_expansions);
    block_the_altitudes(&mut sky);
    // A vehicle rests 3 m from the goal until 100 s: the earliest arrival around the building
    // (about 70 s) would land beside it.
    let beside = across(1).goal + nalgebra::Vector3::new(3.0, 0.0, 0.0);
    let parked = park(&mut sky, 300, beside, -100.0, 100.0);
    let r = sky.request(&across(1)).unwrap();
    assert_eq!(r.routing, Routing::SafeInterval);
    assert!(
        (100.0..=135.3).contains(&r.arrival_s()),
        "arrives at {}",
        r.arrival_s()
    );
    let sep = sky.config().separation;
    assert!(conflicts(&r.flight, &parked.flight, &sep).is_empty());
    let closest = dense_separation(&r.flight, &parked.flight, &sep);
    assert!(closest >= 1.0, "{closest}");
    // It waited, on the pad or hovering on the way.
    assert!(r.delay_s + r.hover_s.iter().sum::<f64>() > 20.0, "{r:?}");
}

#[test]
fn a_hopeless_intent_is_refused_with_a_reason() {
    let grid = small_map();
    let mut sky = sky(&grid, FleetConfig::default().sipp_max_expansions);
    block_the_altitudes(&mut sky);
    // Faster than the vehicle can fly: nothing to search.
    let mut hurried = across(1);
    hurried.latest_arrival_s = Some(60.0);
    let refusal = sky.request(&hurried).unwrap_err();
    assert_eq!(refusal.reason(), "no_slot", "{refusal}");
    // The goal's pad taken for the hour: refused as such, without a search.
    park(
        &mut sky,
        200,
        across(2).goal + nalgebra::Vector3::new(3.0, 0.0, 0.0),
        -100.0,
        3600.0,
    );
    let refusal = sky.request(&across(2)).unwrap_err();
    assert!(
        ["no_slot", "pad_occupied"].contains(&refusal.reason()),
        "{refusal}"
    );
    let request = SippRequest {
        start: across(2).start,
        goal: across(2).goal,
        limits: SpeedLimits::default(),
        earliest_departure_s: 0.0,
        latest_departure_s: 60.0,
        latest_arrival_s: 180.0,
    };
    assert_eq!(search(&sky, &request).unwrap(), (None, 0));
    // A budget too small to get round: refused, having spent no more than the budget.
    let mut small = self::sky(&grid, 5);
    block_the_altitudes(&mut small);
    let refusal = small.request(&across(3)).unwrap_err();
    assert_eq!(refusal.reason(), "no_slot", "{refusal}");
    let (found, work) = search(
        &small,
        &SippRequest {
            goal: across(3).goal,
            ..request
        },
    )
    .unwrap();
    assert!(found.is_none() && work <= 5, "{work}");
    assert_eq!(small.len(), small.cruise_altitudes_m().len());
}

#[test]
fn a_batch_with_searched_routes_equals_one_by_one_requests() {
    let grid = small_map();
    let mut batch = sky(&grid, FleetConfig::default().sipp_max_expansions);
    let mut single = sky(&grid, FleetConfig::default().sipp_max_expansions);
    block_the_altitudes(&mut batch);
    block_the_altitudes(&mut single);
    let intents: Vec<Intent> = (0..4)
        .map(|n| {
            let mut i = across(n);
            i.start.y += 4.0 * n as f64;
            i.goal.y -= 4.0 * n as f64;
            i.earliest_departure_s = 3.0 * n as f64;
            i.latest_arrival_s = Some(190.0 + 3.0 * n as f64);
            i
        })
        .collect();
    let many = batch.request_many(&intents);
    let mut searched = 0;
    for (intent, answer) in intents.iter().zip(&many) {
        match (single.request(intent), answer) {
            (Ok(a), Ok(b)) => {
                assert_eq!(&a, b);
                searched += usize::from(a.routing == Routing::SafeInterval);
            }
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            (a, b) => panic!("intent {}: {a:?} one by one, {b:?} in the batch", intent.id),
        }
    }
    assert!(searched >= 2, "{searched} searched routes");
    let sep = batch.config().separation;
    let accepted: Vec<&Reservation> = batch.reservations().collect();
    for (n, a) in accepted.iter().enumerate() {
        for b in &accepted[n + 1..] {
            assert!(
                conflicts(&a.flight, &b.flight, &sep).is_empty(),
                "{} {}",
                a.id,
                b.id
            );
        }
    }
}

#[test]
fn a_searched_reservation_saves_loads_and_rebuilds_its_reference() {
    let grid = small_map();
    let mut sky = sky(&grid, FleetConfig::default().sipp_max_expansions);
    block_the_altitudes(&mut sky);
    let r = sky.request(&across(1)).unwrap();
    assert_eq!(r.routing, Routing::SafeInterval);
    // The reference the simulation flies is the reservation's own.
    let rebuilt = Flight::from_trajectory(
        &super::super::simulate::reference_of(&r),
        r.departure_s(),
        0.5,
        sky.config().rest,
        sky.config().hold_s,
    )
    .unwrap();
    assert_eq!(rebuilt, r.flight);
    let dir = std::env::temp_dir().join(format!("dastar-sipp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sky.jsonl");
    sky.save(&path).unwrap();
    let loaded = Airspace::load(&path, &grid).unwrap();
    assert_eq!(loaded.get(1), Some(&r));
    let (a, b) = (loaded.config(), sky.config());
    assert_eq!(
        (a.sipp_spacing_m, a.sipp_level_m, a.sipp_max_expansions),
        (b.sipp_spacing_m, b.sipp_level_m, b.sipp_max_expansions)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_lattice_holds_both_ends_and_reaches_the_goal_column() {
    let (start, goal) = (Point3::new(20.0, 30.0, 2.0), Point3::new(250.0, 190.0, 3.5));
    let bounds = (Point3::origin(), Point3::new(300.0, 300.0, 60.0));
    let lattice = Lattice::new(start, goal, bounds, 0.5, 10.0, 5.0).unwrap();
    assert_eq!(lattice.point(lattice.start()), start);
    assert_eq!(lattice.point(lattice.goal()), goal);
    // Every move from the start stays in the map, and one reaches the goal's column.
    let mut moves = Vec::new();
    let mut aligned = Vec::new();
    for dir in 0..super::lattice::DIRECTIONS {
        aligned.clear();
        lattice.aligned(lattice.start(), dir, &mut aligned);
        let doublings = (0..30).map(|p| 1_i64 << p);
        moves.extend(
            doublings
                .chain(aligned.iter().copied())
                .filter_map(|m| lattice.step(lattice.start(), dir, m)),
        );
    }
    let above_goal = |v: &super::lattice::Vertex| {
        let p = lattice.point(*v);
        (p.x - goal.x).abs() < 1e-9 && (p.y - goal.y).abs() < 1e-9
    };
    assert!(
        moves.iter().any(above_goal),
        "one move reaches the goal's column"
    );
    assert!(
        lattice.step(lattice.start(), 0, 1 << 20).is_none(),
        "out of the map"
    );
    for v in &moves {
        let p = lattice.point(*v);
        assert!(
            (0.5..=299.5).contains(&p.x) && (0.5..=299.5).contains(&p.y),
            "{p}"
        );
        assert!((0.5..=59.5).contains(&p.z), "{p}");
    }
    // From above the goal, straight down onto it.
    let mut down = Vec::new();
    let top = lattice.step(lattice.goal(), 8, 4).unwrap();
    lattice.aligned(top, 9, &mut down);
    assert_eq!(lattice.step(top, 9, down[0]), Some(lattice.goal()));
    // Too fine a lattice is refused before any work.
    assert!(Lattice::new(start, goal, bounds, 0.5, 10.0, 1e-6).is_err());
    assert!(Lattice::new(start, goal, bounds, 0.5, 1e-6, 5.0).is_err());
}

#[test]
fn hovers_and_rest_to_rest_legs_keep_the_limits() {
    let limits = SpeedLimits::default();
    let points = [
        Point3::new(0.0, 0.0, 2.0),
        Point3::new(0.0, 0.0, 40.0),
        Point3::new(3.0, 0.0, 40.0),
        Point3::new(300.0, 0.0, 40.0),
    ];
    let hover = [0.0, 7.5, 0.0, 0.0];
    let with = hovering_legs_trajectory(&points, &limits, &hover);
    let without = legs_trajectory(&points, &limits);
    assert!((with.duration_s() - without.duration_s() - 7.5).abs() < 1e-9);
    let expected: f64 = points
        .windows(2)
        .map(|w| rest_to_rest_s((w[1] - w[0]).norm(), &limits))
        .sum();
    assert!((without.duration_s() - expected).abs() < 1e-9);
    assert!(with.t_s.windows(2).all(|w| w[1] > w[0]));
    for (v, a) in with.velocity.iter().zip(&with.acceleration) {
        assert!(v.norm() <= limits.v_max_mps + 1e-9 && a.norm() <= limits.a_max_mps2 + 1e-9);
    }
    // Hovering at the second vertex for 7.5 s.
    let flight = Flight::from_trajectory(&with, 0.0, 0.5, Rest::Hover, 0.0).unwrap();
    let arrive = rest_to_rest_s(38.0, &limits);
    for t in [arrive + 0.1, arrive + 3.0, arrive + 7.4] {
        assert!((flight.position(t) - points[1]).norm() < 0.03, "{t}");
    }
}
