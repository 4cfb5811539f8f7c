use super::*;
use crate::{FlightMetrics, TimedReference};
use approx::assert_relative_eq;

fn square() -> Vec<Point3<f64>> {
    vec![
        Point3::new(0.0, 0.0, 2.0),
        Point3::new(10.0, 0.0, 2.0),
        Point3::new(10.0, 10.0, 2.0),
        Point3::new(0.0, 10.0, 2.0),
        Point3::new(0.0, 0.0, 2.0),
    ]
}

/// A circle of radius `r` at `speed`, ramped up and down smoothly, as a timed reference.
fn circle(r: f64, speed: f64, laps: f64) -> TimedReference {
    // Arc length s(t) with a cosine speed ramp of `ramp` seconds at both ends.
    let ramp = 3.0;
    let cruise = (laps * std::f64::consts::TAU * r - speed * ramp) / speed;
    let total = 2.0 * ramp + cruise;
    let n = 2000;
    let mut t_s = Vec::new();
    let mut position = Vec::new();
    let mut velocity = Vec::new();
    for i in 0..=n {
        let t = total * i as f64 / n as f64;
        let (s, v) = if t < ramp {
            let x = t / ramp;
            (
                speed * ramp * (x - (std::f64::consts::PI * x).sin() / std::f64::consts::PI) / 2.0,
                speed * (1.0 - (std::f64::consts::PI * x).cos()) / 2.0,
            )
        } else if t < ramp + cruise {
            (speed * ramp / 2.0 + speed * (t - ramp), speed)
        } else {
            let x = (t - ramp - cruise) / ramp;
            (
                speed * ramp / 2.0
                    + speed * cruise
                    + speed * ramp * (x + (std::f64::consts::PI * x).sin() / std::f64::consts::PI)
                        / 2.0,
                speed * (1.0 + (std::f64::consts::PI * x).cos()) / 2.0,
            )
        };
        let phase = s / r;
        t_s.push(t);
        position.push(Point3::new(r * phase.sin(), r * (1.0 - phase.cos()), 3.0));
        velocity.push(Vector3::new(v * phase.cos(), v * phase.sin(), 0.0));
    }
    TimedReference::new(t_s, position, velocity).unwrap()
}

#[test]
fn square_path_is_reached_and_times_out_when_short_of_time() {
    let reference = Reference::Waypoints(square());
    let flight = simulate(&reference, &SimConfig::default()).unwrap();
    assert_eq!(flight.outcome, Outcome::Reached);
    let reach = flight.reach_time_s.unwrap();
    assert_relative_eq!(reach, flight.end_time_s());
    // 40 m of square: at most 5 m/s, so at least 8 s.
    assert!(reach > 8.0 && reach < 60.0, "reached in {reach} s");
    let end = flight.state(flight.len() - 1);
    assert!((end.position_enu - Point3::new(0.0, 0.0, 2.0)).norm() <= 0.3);
    assert!(end.speed_mps() < 0.5);
    // Same flight, not enough time.
    let short = SimConfig {
        max_time_s: reach / 2.0,
        ..SimConfig::default()
    };
    let flight = simulate(&reference, &short).unwrap();
    assert_eq!(flight.outcome, Outcome::TimedOut);
    assert_eq!(flight.reach_time_s, None);
    assert_relative_eq!(flight.end_time_s(), reach / 2.0, epsilon = 1e-3);
}

#[test]
fn speed_limits_slow_the_triplet_flight_where_they_apply() {
    // A 40 m straight line of 1 m waypoints, limited to 0.5 m/s between x = 15 and 25.
    let waypoints: Vec<Point3<f64>> = (0..=40)
        .map(|i| Point3::new(f64::from(i), 0.0, 2.0))
        .collect();
    let slow = |p: &Point3<f64>| (15.0..=25.0).contains(&p.x);
    let speed_mps = waypoints
        .iter()
        .map(|p| if slow(p) { 0.5 } else { f64::INFINITY })
        .collect();
    let reach_m = vec![2.0; waypoints.len()];
    let plain = simulate(
        &Reference::WaypointsWithReach {
            waypoints: waypoints.clone(),
            reach_m: reach_m.clone(),
            speed_mps: None,
        },
        &SimConfig::default(),
    )
    .unwrap();
    let limited = simulate(
        &Reference::WaypointsWithReach {
            waypoints,
            reach_m,
            speed_mps: Some(speed_mps),
        },
        &SimConfig::default(),
    )
    .unwrap();
    assert_eq!(limited.outcome, Outcome::Reached);
    // Inside the slow stretch (well past its start, where it brakes) it keeps the limit…
    let speed_in = |f: &Flight, lo: f64, hi: f64| {
        (0..f.len())
            .filter(|&i| (lo..hi).contains(&f.position(i).x))
            .map(|i| f.velocity(i).norm())
            .fold(0.0, f64::max)
    };
    assert!(speed_in(&limited, 17.0, 22.0) < 0.55);
    assert!(speed_in(&plain, 17.0, 22.0) > 1.0);
    // …and outside it flies as fast as without limits.
    assert!(speed_in(&limited, 30.0, 35.0) > 0.9 * speed_in(&plain, 30.0, 35.0));
    assert!(limited.reach_time_s.unwrap() > plain.reach_time_s.unwrap() + 10.0);
}

#[test]
fn log_layout() {
    let config = SimConfig {
        log_every: 7,
        ..SimConfig::default()
    };
    let flight = simulate(&Reference::Waypoints(square()), &config).unwrap();
    assert_eq!(flight.t_s.len(), flight.states.len());
    assert_relative_eq!(flight.t_s[0], 0.0);
    assert_relative_eq!(flight.t_s[1], 0.007, epsilon = 1e-12);
    assert_eq!(
        flight.states.len(),
        flight.steps / 7 + 1 + usize::from(!flight.steps.is_multiple_of(7))
    );
    assert!(flight.t_s.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(flight.position(0), Point3::new(0.0, 0.0, 2.0));
    // Columns 0–5 ENU: the vehicle climbs nowhere and flies east first.
    let i = flight.t_s.iter().position(|&t| t >= 1.0).unwrap();
    assert!(flight.velocity(i).x > 0.5);
    assert!(flight.states.iter().all(|s| (s[2] - 2.0).abs() < 0.2));
}

#[test]
fn trajectory_follower_tracks_a_circle() {
    // 5 m/s on a 15 m circle: 1.67 m/s² centripetal.
    let reference = circle(15.0, 5.0, 1.0);
    let samples: Vec<Point3<f64>> = reference.position.clone();
    let flight = simulate(&Reference::Timed(reference.clone()), &SimConfig::default()).unwrap();
    assert_eq!(flight.outcome, Outcome::Reached);
    let metrics = FlightMetrics::compute(&flight, &samples, None).unwrap();
    assert!(
        metrics.max_tracking_error_m < 0.05,
        "max error {} m",
        metrics.max_tracking_error_m
    );
    assert!(
        metrics.max_speed_mps > 4.9 && metrics.max_speed_mps < 5.1,
        "{}",
        metrics.max_speed_mps
    );
    // Reached within 1.3× the reference's duration (in fact within a second of it).
    let reach = flight.reach_time_s.unwrap();
    assert!(reach < 1.3 * reference.duration_s());
    assert!(
        reach > reference.duration_s() - 1.0 && reach < reference.duration_s() + 1.0,
        "{reach}"
    );
}

/// The triplet follower on dense samples of the same circle, with the paper's PID gains
/// and with ours.
#[test]
fn triplet_follower_on_dense_samples_with_both_gain_sets() {
    let reference = circle(15.0, 5.0, 1.0);
    let dense: Vec<Point3<f64>> = reference.position.iter().step_by(4).copied().collect();
    let ours = simulate(&Reference::Waypoints(dense.clone()), &SimConfig::default()).unwrap();
    assert_eq!(ours.outcome, Outcome::Reached);
    let m_ours = FlightMetrics::compute(&ours, &dense, None).unwrap();
    let paper = SimConfig {
        pid: PidGains::paper(),
        ..SimConfig::default()
    };
    let flight_paper = simulate(&Reference::Waypoints(dense.clone()), &paper).unwrap();
    let m_paper = FlightMetrics::compute(&flight_paper, &dense, None).unwrap();
    // Ours hugs the curve; the paper's gains lag far behind and cut across it.
    assert!(
        m_ours.max_tracking_error_m < 0.5,
        "ours: {}",
        m_ours.max_tracking_error_m
    );
    assert!(
        m_paper.max_tracking_error_m > 2.0 * m_ours.max_tracking_error_m,
        "paper: {}",
        m_paper.max_tracking_error_m
    );
}

/// The paper's PID gains under the triplet follower: an unstable cascade (Routh–Hurwitz,
/// see [`PidGains`]); the vehicle overshoots a straight 60 m line's end and keeps
/// oscillating, held only by the speed and tilt limits. Ours settles.
#[test]
fn paper_gains_oscillate_under_the_triplet_follower() {
    let (kp, ki, kd, kp_pos) = (0.08, 0.01, 0.01, 0.7);
    let (k, i) = (kp / (1.0 + kd), ki / (1.0 + kd));
    assert!(k * (k * kp_pos + i) < i * kp_pos, "Routh–Hurwitz: unstable");
    let line: Vec<Point3<f64>> = (0..=60)
        .map(|i| Point3::new(f64::from(i), 0.0, 5.0))
        .collect();
    let paper = SimConfig {
        pid: PidGains::paper(),
        max_time_s: 300.0,
        log_every: 100,
        ..SimConfig::default()
    };
    let flight = simulate(&Reference::Waypoints(line.clone()), &paper).unwrap();
    assert_eq!(flight.outcome, Outcome::TimedOut);
    let x: Vec<f64> = flight.positions().map(|p| p.x).collect();
    let overshoot = x.iter().copied().fold(f64::MIN, f64::max) - 60.0;
    assert!(overshoot > 5.0, "overshoot {overshoot} m");
    // Still swinging by more than ±10 m about the goal in the last 100 s.
    let late = &x[x.len() - 1000..];
    let swing = late.iter().copied().fold(f64::MIN, f64::max)
        - late.iter().copied().fold(f64::MAX, f64::min);
    assert!(swing > 20.0, "late swing {swing} m");
    let ours = simulate(&Reference::Waypoints(line), &SimConfig::default()).unwrap();
    assert_eq!(ours.outcome, Outcome::Reached);
    assert!(ours.positions().all(|p| p.x < 60.3));
}

#[test]
fn halving_the_step_changes_a_closed_loop_flight_by_under_a_millimetre() {
    // ~7 s of flight, then hovering at the goal until t = 10 s.
    let reference = circle(5.0, 2.0, 0.25);
    assert!(reference.duration_s() < 8.0);
    let run = |dt: f64| {
        let config = SimConfig {
            dt_s: dt,
            max_time_s: 10.0,
            goal_tolerance_m: 1e-9,
            goal_speed_mps: 1e-9,
            log_every: 1,
            ..SimConfig::default()
        };
        let flight = simulate(&Reference::Timed(reference.clone()), &config).unwrap();
        assert_eq!(flight.outcome, Outcome::TimedOut);
        assert_relative_eq!(flight.end_time_s(), 10.0, epsilon = 1e-9);
        flight
    };
    let a = run(0.001);
    let b = run(0.0005);
    let moved = (a.position(a.len() - 1) - b.position(b.len() - 1)).norm();
    assert!(moved < 1e-3, "final positions differ by {moved} m");
    // Along the way too (same instants: every other row of b).
    let worst = (0..a.len())
        .map(|i| (a.position(i) - b.position(2 * i)).norm())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "worst {worst} m");
}

/// A steady 3 m/s wind with 1 m/s RMS gusts pushes the vehicle off a calm flight's path, but
/// the trajectory follower (the PID's integral takes the steady push) stays within 0.2 m;
/// the same seed gives the same flight, another seed another.
#[test]
fn wind_pushes_but_the_trajectory_follower_holds() {
    let reference = Reference::Timed(circle(15.0, 5.0, 1.0));
    let samples = circle(15.0, 5.0, 1.0).position;
    let windy = |seed: u64| SimConfig {
        wind: WindConfig {
            steady_mps: Vector3::new(3.0, 0.0, 0.0),
            gust_rms_mps: 1.0,
            seed,
            ..WindConfig::default()
        },
        ..SimConfig::default()
    };
    let calm = simulate(&reference, &SimConfig::default()).unwrap();
    let a = simulate(&reference, &windy(1)).unwrap();
    let b = simulate(&reference, &windy(1)).unwrap();
    let c = simulate(&reference, &windy(2)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.states, c.states);
    let m_calm = FlightMetrics::compute(&calm, &samples, None).unwrap();
    let m = FlightMetrics::compute(&a, &samples, None).unwrap();
    assert_eq!(a.outcome, Outcome::Reached);
    assert!(m.max_tracking_error_m < 0.2, "{}", m.max_tracking_error_m);
    assert!(
        m.rms_tracking_error_m > 2.0 * m_calm.rms_tracking_error_m,
        "{} vs calm {}",
        m.rms_tracking_error_m,
        m_calm.rms_tracking_error_m
    );
}

/// A constant push on a vehicle left alone (thrust held at hover, level): the position
/// moves by exactly a·t²/2, as the step's closed form says.
#[test]
fn steady_push_integrates_exactly() {
    // Zero PID gains and no follower pull: one waypoint far away, kp_pos tiny.
    let config = SimConfig {
        wind: WindConfig {
            steady_mps: Vector3::new(0.0, 2.0, 0.0),
            ..WindConfig::default()
        },
        pid: PidGains {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            ..PidGains::default()
        },
        max_time_s: 2.0,
        log_every: 1,
        ..SimConfig::default()
    };
    let start = Point3::new(0.0, 0.0, 5.0);
    let flight = simulate(
        &Reference::Waypoints(vec![start, Point3::new(100.0, 0.0, 5.0)]),
        &config,
    )
    .unwrap();
    let end = flight.position(flight.len() - 1);
    // 0.3 /s · 2 m/s = 0.6 m/s² north for 2 s: 1.2 m.
    assert_relative_eq!(end.y, 0.5 * 0.6 * 4.0, epsilon = 1e-9);
    assert_relative_eq!(end.x, 0.0, epsilon = 1e-9);
}

/// Measurement noise reaches the loop (the flight changes) but not the log's truth, and is
/// reproducible by seed.
#[test]
fn measurement_noise_is_seeded() {
    let reference = Reference::Timed(circle(5.0, 2.0, 0.25));
    let noisy = |seed: u64| SimConfig {
        noise: NoiseConfig {
            position_sigma_m: 0.02,
            velocity_sigma_mps: 0.05,
            seed,
        },
        ..SimConfig::default()
    };
    let calm = simulate(&reference, &SimConfig::default()).unwrap();
    let a = simulate(&reference, &noisy(3)).unwrap();
    assert_eq!(a, simulate(&reference, &noisy(3)).unwrap());
    assert_ne!(a.states, calm.states);
    assert_ne!(a.states, simulate(&reference, &noisy(4)).unwrap().states);
    let samples = circle(5.0, 2.0, 0.25).position;
    let m = FlightMetrics::compute(&a, &samples, None).unwrap();
    assert!(m.max_tracking_error_m < 0.15, "{}", m.max_tracking_error_m);
}

#[test]
fn start_at_goal_is_reached_at_once() {
    let flight = simulate(
        &Reference::Waypoints(vec![Point3::new(1.0, 2.0, 3.0)]),
        &SimConfig::default(),
    )
    .unwrap();
    assert_eq!(flight.outcome, Outcome::Reached);
    assert_eq!(flight.reach_time_s, Some(0.0));
    assert_eq!(flight.len(), 1);
}

#[test]
fn loop_reference_is_not_reached_at_the_start() {
    let flight = simulate(
        &Reference::Timed(circle(5.0, 2.0, 1.0)),
        &SimConfig::default(),
    )
    .unwrap();
    assert_eq!(flight.outcome, Outcome::Reached);
    assert!(flight.reach_time_s.unwrap() > 10.0);
}

#[test]
fn rejects_bad_dt() {
    let reference = Reference::Waypoints(square());
    for dt in [0.0, -0.001, f64::NAN, 0.1] {
        let config = SimConfig {
            dt_s: dt,
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput { name: "dt_s", .. })
        ));
    }
}

#[test]
fn refuses_simulations_too_long_to_run_or_log() {
    let long = SimConfig {
        dt_s: 1e-300,
        ..SimConfig::default()
    };
    assert!(matches!(
        long.validate(),
        Err(SimError::InvalidInput { name: "dt_s", .. })
    ));
    let logged = SimConfig {
        dt_s: 1e-5,
        log_every: 1,
        ..SimConfig::default()
    };
    assert!(matches!(
        logged.validate(),
        Err(SimError::InvalidInput {
            name: "log_every",
            ..
        })
    ));
    // The paper's flights at 1 kHz, every state logged, are fine.
    let paper = SimConfig {
        dt_s: 1e-3,
        log_every: 1,
        ..SimConfig::default()
    };
    assert!(paper.validate().is_ok());
}

#[test]
fn rejects_bad_max_time() {
    let reference = Reference::Waypoints(square());
    for max_time_s in [0.0, -1.0, f64::INFINITY] {
        let config = SimConfig {
            max_time_s,
            ..SimConfig::default()
        };
        assert!(matches!(
            simulate(&reference, &config),
            Err(SimError::InvalidInput {
                name: "max_time_s",
                ..
            })
        ));
    }
}

#[test]
fn rejects_nan_gains() {
    let reference = Reference::Waypoints(square());
    let config = SimConfig {
        pid: PidGains {
            kp: f64::NAN,
            ..PidGains::default()
        },
        ..SimConfig::default()
    };
    assert!(matches!(
        simulate(&reference, &config),
        Err(SimError::InvalidInput { name: "kp", .. })
    ));
    let config = SimConfig {
        triplet: TripletConfig {
            kp_pos: f64::NAN,
            ..TripletConfig::default()
        },
        ..SimConfig::default()
    };
    assert!(matches!(
        simulate(&reference, &config),
        Err(SimError::InvalidInput { name: "kp_pos", .. })
    ));
    let config = SimConfig {
        model: GuidanceConfig {
            p_thrust: f64::NAN,
            ..GuidanceConfig::default()
        },
        ..SimConfig::default()
    };
    assert!(matches!(
        simulate(&reference, &config),
        Err(SimError::InvalidInput {
            name: "p_thrust",
            ..
        })
    ));
}

#[test]
fn rejects_empty_waypoints() {
    assert!(matches!(
        simulate(&Reference::Waypoints(vec![]), &SimConfig::default()),
        Err(SimError::EmptyInput { name: "waypoints" })
    ));
}

#[test]
fn rejects_mismatched_reference_arrays() {
    let reference = TimedReference {
        t_s: vec![0.0, 1.0],
        position: vec![Point3::origin(); 2],
        velocity: vec![Vector3::zeros()],
    };
    assert!(matches!(
        simulate(&Reference::Timed(reference), &SimConfig::default()),
        Err(SimError::LengthMismatch {
            name: "velocity",
            expected: 2,
            found: 1
        })
    ));
}

#[test]
fn rejects_bad_log_and_goal_settings() {
    let reference = Reference::Waypoints(square());
    let config = SimConfig {
        log_every: 0,
        ..SimConfig::default()
    };
    assert!(matches!(
        simulate(&reference, &config),
        Err(SimError::InvalidInput {
            name: "log_every",
            ..
        })
    ));
    let config = SimConfig {
        goal_tolerance_m: f64::NAN,
        ..SimConfig::default()
    };
    assert!(matches!(
        simulate(&reference, &config),
        Err(SimError::InvalidInput {
            name: "goal_tolerance_m",
            ..
        })
    ));
    let config = SimConfig {
        goal_speed_mps: 0.0,
        ..SimConfig::default()
    };
    assert!(matches!(
        simulate(&reference, &config),
        Err(SimError::InvalidInput {
            name: "goal_speed_mps",
            ..
        })
    ));
}

#[test]
fn rejects_non_finite_initial_state() {
    let initial = QuadState {
        thrust_n: f64::NAN,
        ..QuadState::default()
    };
    let config = SimConfig {
        initial_state: Some(initial),
        ..SimConfig::default()
    };
    assert!(matches!(
        simulate(&Reference::Waypoints(square()), &config),
        Err(SimError::NonFinite {
            name: "initial_state",
            index: 12
        })
    ));
}
