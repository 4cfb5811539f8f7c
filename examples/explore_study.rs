//! Explores seeded 1 km cities with the default 16-beam `LiDAR` at 10 Hz and prints each run and
//! the distributions: reach rate, clearance to the true world, distance flown against the
//! known-map optimum, replan latency (sense to commit) and the real-time factor.
//!
//! ```sh
//! cargo run --release --example explore_study -- [CITIES] [MOVERS] [SIZE_M] [random|line]
//! ```
//! Defaults: 20 cities, no movers, 1000 m, random. Start and goal are street crossings at least
//! 800 m apart, each at an altitude drawn in 20–40 m. `random` movers (2 m boxes at 0.2–1 m/s,
//! `Scene::with_random_movers`) fly anywhere in the same 20–40 m band; `line` movers patrol
//! 6 m legs across the straight line from start to goal at its altitude, at 1 m/s, evenly
//! spaced along it, so the drone meets them (those whose legs come within 1.5 m of a building
//! are left out).

use dastar::grid::{CityConfig, Mover, MoverConfig, Scene};
use dastar::nalgebra::{Point3, Vector3};
use dastar::nurbs::SpeedLimits;
use dastar::online::{
    Commit, ExploreConfig, ExploreOutcome, ExploreSensor, ReplanReason, TrueWorld, explore,
};

/// splitmix64: a small seeded stream for the endpoints.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `count` movers patrolling 6 m legs across the segment from `start` to `goal`, evenly spaced
/// along it, at 1 m/s; those whose legs come within 1.5 m of a building are left out.
fn line_movers(
    scene: &Scene,
    start: Point3<f64>,
    goal: Point3<f64>,
    count: usize,
) -> Result<Vec<Mover>, Box<dyn std::error::Error>> {
    let along = goal - start;
    let across = Vector3::new(-along.y, along.x, 0.0).normalize();
    let mut movers = Vec::new();
    for k in 0..count {
        let f = (k + 1) as f64 / (count + 1) as f64;
        let centre = start + along * f;
        let (a, b) = (centre - across * 3.0, centre + across * 3.0);
        let clear = (0..=6).all(|i| {
            let p = a + (b - a) * (f64::from(i) / 6.0);
            scene
                .obstacles()
                .iter()
                .all(|o| o.distance_to(&p) > 1.5 + 1.0)
        });
        if !clear {
            continue;
        }
        let phase = 1.5 * k as f64;
        let knots = vec![
            [phase, a.x, a.y, a.z],
            [phase + 6.0, b.x, b.y, b.z],
            [phase + 12.0, a.x, a.y, a.z],
        ];
        movers.push(Mover::looped(Vector3::new(2.0, 2.0, 2.0), knots)?);
    }
    Ok(movers)
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn summary(name: &str, mut v: Vec<f64>) {
    v.sort_by(f64::total_cmp);
    println!(
        "{name:<28} n {:>6}  min {:>9.3}  p50 {:>9.3}  p90 {:>9.3}  p99 {:>9.3}  max {:>9.3}  mean {:>9.3}",
        v.len(),
        quantile(&v, 0.0),
        quantile(&v, 0.5),
        quantile(&v, 0.9),
        quantile(&v, 0.99),
        quantile(&v, 1.0),
        v.iter().sum::<f64>() / v.len() as f64
    );
}

#[expect(clippy::too_many_lines, reason = "one study, read top to bottom")]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let cities: u64 = args.get(1).map_or(Ok(20), |s| s.parse())?;
    let movers: usize = args.get(2).map_or(Ok(0), |s| s.parse())?;
    let size: f64 = args.get(3).map_or(Ok(1000.0), |s| s.parse())?;
    let on_line = args.get(4).is_some_and(|s| s == "line");
    let city_config = CityConfig {
        size_m: [size, size, 150.0],
        ..CityConfig::default()
    };
    let pitch = city_config.block_m + city_config.street_m;
    let crossings = (size / pitch).floor() as u64;
    let sensor = ExploreSensor::default_lidar()?;
    let limits = SpeedLimits::default();
    let config = ExploreConfig::default();
    let (mut reached, mut ratios, mut clearances, mut mover_min) = (0, vec![], vec![], vec![]);
    let (mut invalidated, mut braked, mut unsafe_commits) = (0, 0, 0);
    let (mut total_ms, mut stage_ms, mut rtf) =
        (vec![], [vec![], vec![], vec![], vec![], vec![]], vec![]);
    println!(
        "city outcome        dist_m  optimum_m  ratio  min_clear_m  min_mover_m  flight_s  wall_s  rtf  replans"
    );
    // `EXPLORE_SEEDS=5,7` runs only those cities.
    let only: Option<Vec<u64>> = std::env::var("EXPLORE_SEEDS")
        .ok()
        .map(|v| v.split(',').filter_map(|s| s.trim().parse().ok()).collect());
    for seed in (0..cities).filter(|s| only.as_ref().is_none_or(|o| o.contains(s))) {
        let mut scene = Scene::city(&city_config, seed)?;
        let mut stream = Stream(seed);
        let crossing = |s: &mut Stream| {
            let i = 1 + (s.uniform() * (crossings - 1) as f64) as u64;
            let j = 1 + (s.uniform() * (crossings - 1) as f64) as u64;
            let z = 20.0 + (s.uniform() * 20.0).floor();
            Point3::new(i as f64 * pitch + 0.5, j as f64 * pitch + 0.5, z + 0.5)
        };
        let (start, goal) = loop {
            let (a, b) = (crossing(&mut stream), crossing(&mut stream));
            if (a.xy() - b.xy()).norm() >= 0.8 * size {
                break (a, b);
            }
        };
        if movers > 0 && !on_line {
            scene = scene.with_random_movers(&MoverConfig {
                count: movers,
                altitude_m: [20.0, 40.0],
                seed,
                ..MoverConfig::default()
            })?;
        }
        let mut world = TrueWorld::from_scene(&scene, 1.0)?;
        if movers > 0 && on_line {
            world = world.with_movers(line_movers(&scene, start, goal, movers)?);
        }
        if std::env::var_os("EXPLORE_ENDS").is_some() {
            println!("     start {start:?} goal {goal:?}");
        }
        let result = explore(&world, start, goal, &sensor, &limits, &config)?;
        let m = &result.metrics;
        if result.outcome == ExploreOutcome::Reached {
            reached += 1;
            if let Some(r) = m.distance_ratio() {
                ratios.push(r);
            }
        }
        clearances.push(m.min_clearance_m);
        let nearest_mover = m
            .min_mover_distance_m
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if movers > 0 {
            mover_min.push(nearest_mover);
        }
        for r in &result.replans {
            total_ms.push(r.latency.total().as_secs_f64() * 1e3);
            let l = &r.latency;
            for (v, d) in stage_ms.iter_mut().zip([
                l.sense,
                l.map_update,
                l.layer_update,
                l.global_search,
                l.path_generator,
            ]) {
                v.push(d.as_secs_f64() * 1e3);
            }
        }
        rtf.push(m.real_time_factor());
        invalidated += result
            .replans
            .iter()
            .filter(|r| r.reason == ReplanReason::Invalidated)
            .count();
        braked += result
            .replans
            .iter()
            .filter(|r| r.commit == Commit::Braked)
            .count();
        unsafe_commits += result
            .replans
            .iter()
            .filter(|r| r.commit == Commit::Unsafe)
            .count();
        let outcome = match result.outcome {
            ExploreOutcome::Held(reason) => format!("held: {}", reason.name()),
            other => other.name().to_owned(),
        };
        println!(
            "{seed:>4} {outcome:<13} {:>7.1} {:>10.1} {:>6.3} {:>12.3} {:>12.3} {:>9.1} {:>7.1} {:>4.1} {:>8} {:>7}",
            m.distance_m,
            m.optimum_length_m.unwrap_or(f64::NAN),
            m.distance_ratio().unwrap_or(f64::NAN),
            m.min_clearance_m,
            nearest_mover,
            m.flight_time_s,
            m.wall_s,
            m.real_time_factor(),
            result.replans.len(),
            m.min_mover_distance_m.len()
        );
    }
    println!("\nreached {reached} / {cities}");
    println!(
        "movers: {} per city",
        if on_line {
            format!("up to {movers} across the line")
        } else {
            format!("{movers} random")
        }
    );
    println!(
        "replans invalidated {invalidated}, braked {braked}, flown on unsafe (nothing known safe) {unsafe_commits}"
    );
    summary("distance / optimum (reached)", ratios);
    summary("min clearance, m", clearances);
    if movers > 0 {
        summary("min distance to a mover, m", mover_min);
    }
    summary("replan sense→commit, ms", total_ms);
    for (name, v) in [
        "  sense, ms",
        "  map update, ms",
        "  layer update, ms",
        "  global search, ms",
        "  path generator, ms",
    ]
    .iter()
    .zip(stage_ms)
    {
        summary(name, v);
    }
    summary("real-time factor", rtf);
    Ok(())
}
