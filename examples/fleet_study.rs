//! The fleet study: seeded random intents over the 2 km × 2 km × 200 m city at 1 m, requested
//! as one batch, then checked pair by pair by dense sampling, independently of the airspace's
//! own conflict solver.
//!
//! `cargo run --release --example fleet_study -- [intents] [seed] [window_min] [flags...]`
//! (defaults 1000 0 30). Flags: `sim` also flies every reservation (100 Hz, calm); `wind` flies
//! them in 3 m/s steady wind with 1 m/s RMS gusts; `pipeline=N` times the path generator
//! (`Pipeline::run`, smooth DA* paths) on the first N intents, for comparison with the cruise
//! routes the airspace uses; `max_delay=S` caps the departure delays tried (default 900 s), so
//! more intents move to another cruise altitude instead; `no_uniform` leaves out the uniform
//! slow-downs, to measure what they add after the re-timing over stretches; `sipp=N` sets the
//! safe-interval search's budget (`FleetConfig::sipp_max_expansions`, 0: no search).

use std::time::Instant;

use dastar::fleet::{
    Airspace, FleetConfig, RandomIntents, Refusal, Reservation, Routing, random_intents,
};
use dastar::prelude::*;
use dastar::quadsim::WindConfig;
use rayon::prelude::*;

/// Step of the independent dense check, s: at 5 m/s each, two tracks move at most 1 m
/// relative to each other between samples.
const CHECK_DT_S: f64 = 0.1;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let count: usize = args.next().map_or(Ok(1000), |a| a.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |a| a.parse())?;
    let window_min: f64 = args.next().map_or(Ok(30.0), |a| a.parse())?;
    let flags: Vec<String> = args.collect();
    let wind = flags.iter().any(|a| a == "wind");
    let fly = wind || flags.iter().any(|a| a == "sim");
    let pipeline_runs: usize = flags
        .iter()
        .find_map(|a| a.strip_prefix("pipeline="))
        .map_or(Ok(0), str::parse)?;

    let clock = Instant::now();
    let city = CityConfig {
        size_m: [2000.0, 2000.0, 200.0],
        ..CityConfig::default()
    };
    let grid = Scene::city(&city, seed)?.voxelize(1.0)?;
    let t_city = clock.elapsed();
    let clock = Instant::now();
    let config = config_from(&flags)?;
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

    if pipeline_runs > 0 {
        time_path_generator(&grid, &intents[..pipeline_runs.min(intents.len())]);
    }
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
        "independent dense check every {CHECK_DT_S} s: {pairs} pairs come within the minima's boxes, smallest normalised separation {closest:.4} (≥ 1 is separated), {:.2} s",
        clock.elapsed().as_secs_f64()
    );

    if fly {
        let clock = Instant::now();
        let sim = SimConfig {
            dt_s: 0.01,
            log_every: 1,
            wind: if wind {
                WindConfig {
                    steady_mps: nalgebra::Vector3::new(3.0, 0.0, 0.0),
                    gust_rms_mps: 1.0,
                    ..WindConfig::default()
                }
            } else {
                WindConfig::default()
            },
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

/// The airspace's settings under the flags `max_delay=S`, `no_uniform` and `sipp=N`.
fn config_from(flags: &[String]) -> Result<FleetConfig, Box<dyn std::error::Error>> {
    let mut config = FleetConfig::default();
    if let Some(s) = flags.iter().find_map(|a| a.strip_prefix("max_delay=")) {
        config.max_delay_s = s.parse()?;
    }
    if flags.iter().any(|a| a == "no_uniform") {
        config.retime_factors.clear();
    }
    if let Some(n) = flags.iter().find_map(|a| a.strip_prefix("sipp=")) {
        config.sipp_max_expansions = n.parse()?;
    }
    Ok(config)
}

/// Times the path generator (every stage, smooth DA* paths at street level) on `intents`.
fn time_path_generator(grid: &VoxelGrid, intents: &[dastar::fleet::Intent]) {
    let clock = Instant::now();
    let Ok(mut pipeline) =
        dastar::pipeline::Pipeline::from_grid(grid, dastar::pipeline::PipelineConfig::default())
    else {
        println!("path generator: could not be built on this map");
        return;
    };
    println!(
        "path generator built in {:.2} s",
        clock.elapsed().as_secs_f64()
    );
    for i in intents {
        let clock = Instant::now();
        match pipeline.run(i.start, i.goal) {
            Ok(r) => println!(
                "path generator, intent {}: {:.2} s ({} form, {:.0} m, flight {:.0} s; search {:.3} s)",
                i.id,
                clock.elapsed().as_secs_f64(),
                r.form.name(),
                r.curve.arc_length(),
                r.trajectory.duration_s(),
                r.timings.plan.as_secs_f64()
            ),
            Err(e) => println!(
                "path generator, intent {}: {:.2} s, {e}",
                i.id,
                clock.elapsed().as_secs_f64()
            ),
        }
    }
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
    let kind =
        |k: &str| -> Vec<&&Reservation> { accepted.iter().filter(|r| r.retime() == k).collect() };
    let (stretch, uniform) = (kind("stretch"), kind("uniform"));
    let retimed = stretch.len() + uniform.len();
    let added = |v: &[&&Reservation]| {
        let m = v.iter().map(|r| r.added_time_s).sum::<f64>() / v.len().max(1) as f64;
        (m, v.iter().map(|r| r.added_time_s).fold(0.0, f64::max))
    };
    let ((sm, sx), (um, ux)) = (added(&stretch), added(&uniform));
    println!(
        "re-timed over stretches {} (added mean {sm:.1} s max {ux_s:.1} s), uniformly {} (added mean {um:.1} s max {ux:.1} s)",
        stretch.len(),
        uniform.len(),
        ux_s = sx,
    );
    let searched: Vec<&&Reservation> = accepted
        .iter()
        .filter(|r| r.routing == Routing::SafeInterval)
        .collect();
    let rerouted = accepted
        .iter()
        .filter(|r| r.routing == Routing::Cruise && (r.length_m - r.solo_length_m).abs() > 1e-9)
        .count();
    println!(
        "as asked {as_asked}, delayed only {}, re-timed {retimed}, other altitude {rerouted}, searched (sipp) {}; mean duration {:.0} s, mean length {:.0} m",
        accepted.len() - as_asked - retimed - rerouted - searched.len(),
        searched.len(),
        accepted.iter().map(|r| r.flight.duration_s()).sum::<f64>() / n,
        accepted.iter().map(|r| r.length_m).sum::<f64>() / n,
    );
    if !searched.is_empty() {
        let m = searched.len() as f64;
        let late: Vec<f64> = searched
            .iter()
            .map(|r| r.arrival_s() - (r.departure_s() - r.delay_s + r.solo_duration_s))
            .collect();
        println!(
            "searched routes: delay mean {:.1} s, hover mean {:.1} s, {:.1} legs, extra distance mean {:.0} m, late arrival mean {:.1} s max {:.1} s, highest point mean {:.0} m",
            searched.iter().map(|r| r.delay_s).sum::<f64>() / m,
            searched.iter().map(|r| r.added_time_s).sum::<f64>() / m,
            searched.iter().map(|r| r.route.len() - 1).sum::<usize>() as f64 / m,
            searched
                .iter()
                .map(|r| r.length_m - r.solo_length_m)
                .sum::<f64>()
                / m,
            late.iter().sum::<f64>() / m,
            late.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            searched.iter().map(|r| r.altitude_m).sum::<f64>() / m,
        );
    }
}

/// Samples per block of the dense check (10 s).
const BLOCK: usize = 100;

/// One flight sampled every [`CHECK_DT_S`] on the global grid `k·CHECK_DT_S`, with the
/// bounding box of each block of [`BLOCK`] grid steps.
struct Samples {
    first: usize,
    points: Vec<[f32; 3]>,
    /// Per block index `k / BLOCK` from `first / BLOCK`: (min, max) corners.
    blocks: Vec<([f32; 3], [f32; 3])>,
}

fn sample(r: &Reservation) -> Samples {
    let (w0, w1) = r.flight.window_s();
    let first = (w0 / CHECK_DT_S).ceil().max(0.0) as usize;
    let last = (w1 / CHECK_DT_S).floor().max(0.0) as usize;
    let points: Vec<[f32; 3]> = (first..=last)
        .map(|k| {
            let p = r.flight.position(k as f64 * CHECK_DT_S);
            [p.x as f32, p.y as f32, p.z as f32]
        })
        .collect();
    let mut blocks = Vec::new();
    for b in first / BLOCK..=last / BLOCK {
        let lo = (b * BLOCK).max(first) - first;
        let hi = ((b + 1) * BLOCK).min(last + 1) - first;
        let mut bb = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for p in &points[lo..hi.max(lo)] {
            for (a, &v) in p.iter().enumerate() {
                bb.0[a] = bb.0[a].min(v);
                bb.1[a] = bb.1[a].max(v);
            }
        }
        blocks.push(bb);
    }
    Samples {
        first,
        points,
        blocks,
    }
}

/// The smallest normalised separation `max(horizontal / S_h, vertical / S_v)` over every pair
/// of flights sampled every [`CHECK_DT_S`] on their common window (only through
/// `Flight::position`, not the airspace's solver or index), and how many pairs were near
/// enough to sample (windows overlapping, horizontal extents within `S_h`).
fn dense_check(accepted: &[&Reservation], config: &FleetConfig) -> (usize, f64) {
    let sep = config.separation;
    let samples: Vec<Samples> = accepted.par_iter().map(|r| sample(r)).collect();
    let (sh, sv) = (sep.horizontal_m as f32, sep.vertical_m as f32);
    let results: Vec<(usize, f64)> = (0..accepted.len())
        .into_par_iter()
        .map(|i| {
            let a = &samples[i];
            let mut pairs = 0;
            let mut worst = f64::INFINITY;
            for b in &samples[i + 1..] {
                let start = a.first.max(b.first);
                let end = (a.first + a.points.len()).min(b.first + b.points.len());
                if start >= end {
                    continue;
                }
                let mut near = false;
                for block in start / BLOCK..=(end - 1) / BLOCK {
                    let (ba, bb) = (
                        &a.blocks[block - a.first / BLOCK],
                        &b.blocks[block - b.first / BLOCK],
                    );
                    let close = (0..2).all(|k| ba.0[k] - sh <= bb.1[k] && bb.0[k] - sh <= ba.1[k])
                        && ba.0[2] - sv <= bb.1[2]
                        && bb.0[2] - sv <= ba.1[2];
                    if !close {
                        continue;
                    }
                    near = true;
                    let lo = (block * BLOCK).max(start);
                    let hi = ((block + 1) * BLOCK).min(end);
                    for k in lo..hi {
                        let (p, q) = (a.points[k - a.first], b.points[k - b.first]);
                        let dh = f64::from((p[0] - q[0]).hypot(p[1] - q[1]));
                        let dv = f64::from((p[2] - q[2]).abs());
                        worst = worst.min((dh / sep.horizontal_m).max(dv / sep.vertical_m));
                    }
                }
                pairs += usize::from(near);
            }
            (pairs, worst)
        })
        .collect();
    results
        .iter()
        .fold((0, f64::INFINITY), |(p, w), &(q, v)| (p + q, w.min(v)))
}
