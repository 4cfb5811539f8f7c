//! The fleet study: seeded random intents over the 2 km × 2 km × 200 m city at 1 m, requested
//! as one batch, then checked pair by pair by dense sampling, independently of the airspace's
//! own conflict solver.
//!
//! `cargo run --release --example fleet_study -- [intents] [seed] [window_min] [sim]`
//! (defaults 1000 0 30; a fourth argument `sim` also flies every reservation).

use std::time::Instant;

use dastar::fleet::{Airspace, FleetConfig, RandomIntents, Refusal, Reservation, random_intents};
use dastar::prelude::*;
use rayon::prelude::*;

/// Step of the independent dense check, s: at 5 m/s each, two tracks move at most 1 m
/// relative to each other between samples.
const CHECK_DT_S: f64 = 0.1;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let count: usize = args.next().map_or(Ok(1000), |a| a.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |a| a.parse())?;
    let window_min: f64 = args.next().map_or(Ok(30.0), |a| a.parse())?;
    let fly = args.next().is_some_and(|a| a == "sim");

    let clock = Instant::now();
    let city = CityConfig {
        size_m: [2000.0, 2000.0, 200.0],
        ..CityConfig::default()
    };
    let grid = Scene::city(&city, seed)?.voxelize(1.0)?;
    let t_city = clock.elapsed();
    let clock = Instant::now();
    let config = FleetConfig::default();
    let mut sky = Airspace::new(&grid, config.clone())?;
    let t_sky = clock.elapsed();
    let intents = random_intents(
        &sky,
        &RandomIntents {
            count,
            seed,
            window_s: window_min * 60.0,
            ..RandomIntents::default()
        },
    )?;
    println!(
        "city 2000×2000×200 m seed {seed}: {:.2} s; airspace ({} obstacle boxes, cruise altitudes {:?}): {:.2} s",
        t_city.as_secs_f64(),
        sky.world().len(),
        sky.cruise_altitudes_m(),
        t_sky.as_secs_f64()
    );

    let clock = Instant::now();
    let answers = sky.request_many(&intents);
    let t_batch = clock.elapsed();
    let accepted: Vec<&Reservation> = answers.iter().filter_map(|a| a.as_ref().ok()).collect();
    let mut reasons = std::collections::BTreeMap::<&str, usize>::new();
    for r in answers.iter().filter_map(|a| a.as_ref().err()) {
        *reasons.entry(Refusal::reason(r)).or_default() += 1;
    }
    println!(
        "{count} intents: {} accepted ({:.1} %), refused {reasons:?}, batch {:.2} s wall ({} threads)",
        accepted.len(),
        100.0 * accepted.len() as f64 / count as f64,
        t_batch.as_secs_f64(),
        rayon::current_num_threads()
    );
    print_summary(&accepted);

    let clock = Instant::now();
    let (pairs, closest) = dense_check(&accepted, &config);
    println!(
        "independent dense check every {CHECK_DT_S} s: {pairs} pairs near in time and space, smallest normalised separation {closest:.4} (≥ 1 is separated), {:.2} s",
        clock.elapsed().as_secs_f64()
    );

    if fly {
        let clock = Instant::now();
        let sim = SimConfig {
            dt_s: 0.01,
            log_every: 1,
            ..SimConfig::default()
        };
        let report = dastar::fleet::simulate(&sky, &sim)?;
        let wall = clock.elapsed().as_secs_f64();
        println!(
            "simulated {} flights over {:.0} s of airspace time in {wall:.2} s wall: {:.0}× real time ({:.0} flight-seconds per second); smallest flown separation {:?}; {} pairs lose separation",
            report.flights,
            report.span_s,
            report.span_s / wall,
            report.flight_seconds / wall,
            report.closest,
            report.losses.len()
        );
    }
    Ok(())
}

/// Delays, extra distance and how each reservation was found.
fn print_summary(accepted: &[&Reservation]) {
    let n = accepted.len().max(1) as f64;
    let delays: Vec<f64> = accepted.iter().map(|r| r.delay_s).collect();
    let extra_m: Vec<f64> = accepted
        .iter()
        .map(|r| r.length_m - r.solo_length_m)
        .collect();
    let extra_s: Vec<f64> = accepted
        .iter()
        .map(|r| r.arrival_s() - (r.departure_s() - r.delay_s + r.solo_duration_s))
        .collect();
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    println!(
        "delay mean {:.1} s max {:.1} s; extra distance mean {:.2} m max {:.2} m; late arrival mean {:.1} s max {:.1} s",
        delays.iter().sum::<f64>() / n,
        max(&delays),
        extra_m.iter().sum::<f64>() / n,
        max(&extra_m),
        extra_s.iter().sum::<f64>() / n,
        max(&extra_s),
    );
    let as_asked = accepted.iter().filter(|r| r.attempts == 0).count();
    let retimed = accepted.iter().filter(|r| r.retime_factor > 1.0).count();
    let rerouted = accepted
        .iter()
        .filter(|r| (r.length_m - r.solo_length_m).abs() > 1e-9)
        .count();
    println!(
        "as asked {as_asked}, delayed only {}, re-timed {retimed}, other altitude {rerouted}; mean duration {:.0} s, mean length {:.0} m",
        accepted.len() - as_asked - retimed - rerouted,
        accepted.iter().map(|r| r.flight.duration_s()).sum::<f64>() / n,
        accepted.iter().map(|r| r.length_m).sum::<f64>() / n,
    );
}

/// The smallest normalised separation `max(horizontal / S_h, vertical / S_v)` over every pair
/// of tracks sampled every [`CHECK_DT_S`] on their common window, and how many pairs were near
/// enough to sample (windows overlapping, horizontal extents within `S_h`).
fn dense_check(accepted: &[&Reservation], config: &FleetConfig) -> (usize, f64) {
    let sep = config.separation;
    let extents: Vec<([f64; 4], (f64, f64))> = accepted
        .iter()
        .map(|r| {
            let (t, p) = r.flight.track();
            let mut b = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for q in p {
                b = [b[0].min(q.x), b[1].min(q.y), b[2].max(q.x), b[3].max(q.y)];
            }
            (b, (t[0], t[t.len() - 1]))
        })
        .collect();
    let results: Vec<(usize, f64)> = (0..accepted.len())
        .into_par_iter()
        .map(|i| {
            let (bi, wi) = extents[i];
            let mut pairs = 0;
            let mut worst = f64::INFINITY;
            for j in i + 1..accepted.len() {
                let (bj, wj) = extents[j];
                let (t0, t1) = (wi.0.max(wj.0), wi.1.min(wj.1));
                let near = bi[0] - sep.horizontal_m <= bj[2]
                    && bj[0] - sep.horizontal_m <= bi[2]
                    && bi[1] - sep.horizontal_m <= bj[3]
                    && bj[1] - sep.horizontal_m <= bi[3];
                if t0 > t1 || !near {
                    continue;
                }
                pairs += 1;
                let (a, b) = (&accepted[i].flight, &accepted[j].flight);
                let steps = ((t1 - t0) / CHECK_DT_S).ceil() as usize;
                for k in 0..=steps {
                    let t = (t0 + k as f64 * CHECK_DT_S).min(t1);
                    let d = b.position(t) - a.position(t);
                    let s = (d.xy().norm() / sep.horizontal_m).max(d.z.abs() / sep.vertical_m);
                    worst = worst.min(s);
                }
            }
            (pairs, worst)
        })
        .collect();
    results
        .iter()
        .fold((0, f64::INFINITY), |(p, w), &(q, v)| (p + q, w.min(v)))
}
