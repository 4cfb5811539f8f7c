//! `dastar fleet`: request many flights over one map, first come, first served, and write the
//! reservations, a summary, a Foxglove log of every drone and a top view.

use std::collections::BTreeMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use dastar::fleet::{
    Airspace, FleetConfig, Intent, RandomIntents, Refusal, Reservation, Routing, Separation,
    plot_top_view, random_intents, write_mcap,
};
use dastar::grid::{CityConfig, Scene, VoxelGrid};
use dastar::nurbs::SpeedLimits;
use nalgebra::Point3;
use serde::Deserialize;
use serde_json::json;

use super::{CliResult, MapArgs};

#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct FleetArgs {
    /// The map: any file `load_map` reads (see the map options).
    #[arg(long, conflicts_with = "city")]
    map: Option<PathBuf>,
    #[command(flatten)]
    map_options: MapArgs,
    /// The map: the procedural 2 km × 2 km × 200 m city at 1 m with this seed.
    #[arg(long)]
    city: Option<u64>,
    /// Intents as JSON lines: `{"id": 1, "start": [x, y, z], "goal": [x, y, z],
    /// "earliest_departure_s": 0}`, optionally `latest_arrival_s`, `v_max_mps`, `a_max_mps2`,
    /// `priority`.
    #[arg(long, conflicts_with = "random")]
    intents: Option<PathBuf>,
    /// Instead of --intents: this many seeded random street-level intents at least 500 m apart.
    #[arg(long)]
    random: Option<usize>,
    /// Seed of --random.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// With --random: earliest departures are uniform over this many minutes.
    #[arg(long, default_value_t = 30.0)]
    window_min: f64,
    /// Horizontal separation minimum, m.
    #[arg(long, default_value_t = Separation::default().horizontal_m)]
    separation_h: f64,
    /// Vertical separation minimum, m.
    #[arg(long, default_value_t = Separation::default().vertical_m)]
    separation_v: f64,
    /// Seconds of airspace time between frames of fleet.mcap.
    #[arg(long, default_value_t = 1.0)]
    mcap_step: f64,
    /// Directory for reservations.jsonl, summary.json, fleet.mcap and fleet.png.
    #[arg(long, default_value = "dastar-out")]
    out: PathBuf,
}

/// One line of an intents file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IntentLine {
    id: u64,
    start: [f64; 3],
    goal: [f64; 3],
    earliest_departure_s: f64,
    latest_arrival_s: Option<f64>,
    v_max_mps: Option<f64>,
    a_max_mps2: Option<f64>,
    #[serde(default)]
    priority: i32,
}

fn read_intents(path: &Path) -> Result<Vec<Intent>, Box<dyn std::error::Error>> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let defaults = SpeedLimits::default();
    let mut out = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let l: IntentLine = serde_json::from_str(&line)
            .map_err(|e| format!("{} line {}: {e}", path.display(), i + 1))?;
        out.push(Intent {
            id: l.id,
            start: Point3::from(l.start),
            goal: Point3::from(l.goal),
            earliest_departure_s: l.earliest_departure_s,
            latest_arrival_s: l.latest_arrival_s,
            limits: SpeedLimits {
                v_max_mps: l.v_max_mps.unwrap_or(defaults.v_max_mps),
                a_max_mps2: l.a_max_mps2.unwrap_or(defaults.a_max_mps2),
                ..defaults
            },
            priority: l.priority,
        });
    }
    Ok(out)
}

fn grid(args: &FleetArgs) -> Result<VoxelGrid, Box<dyn std::error::Error>> {
    match (&args.map, args.city) {
        (Some(map), None) => args.map_options.load(map, [None, None]),
        (None, Some(seed)) => {
            let city = CityConfig {
                size_m: [2000.0, 2000.0, 200.0],
                ..CityConfig::default()
            };
            Ok(Scene::city(&city, seed)?.voxelize(1.0)?)
        }
        _ => Err("give the map: --map FILE or --city SEED".into()),
    }
}

/// Mean and largest of `values` (0 for none).
fn mean_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut n, mut sum, mut max) = (0usize, 0.0, 0.0_f64);
    for v in values {
        n += 1;
        sum += v;
        max = max.max(v);
    }
    (if n == 0 { 0.0 } else { sum / n as f64 }, max)
}

pub(crate) fn fleet(args: &FleetArgs) -> CliResult {
    let grid = grid(args)?;
    let config = FleetConfig {
        separation: Separation {
            horizontal_m: args.separation_h,
            vertical_m: args.separation_v,
        },
        ..FleetConfig::default()
    };
    let mut sky = Airspace::new(&grid, config)?;
    let intents = match (&args.intents, args.random) {
        (Some(path), None) => read_intents(path)?,
        (None, Some(count)) => random_intents(
            &sky,
            &RandomIntents {
                count,
                seed: args.seed,
                window_s: args.window_min * 60.0,
                ..RandomIntents::default()
            },
        )?,
        _ => return Err("give the intents: --intents FILE or --random N".into()),
    };
    let clock = Instant::now();
    let answers = sky.request_many(&intents);
    let wall = clock.elapsed().as_secs_f64();
    let accepted: Vec<&Reservation> = answers.iter().filter_map(|a| a.as_ref().ok()).collect();
    let mut refused: BTreeMap<&str, usize> = BTreeMap::new();
    for r in answers.iter().filter_map(|a| a.as_ref().err()) {
        *refused.entry(Refusal::reason(r)).or_default() += 1;
    }
    let (delay_mean, delay_max) = mean_max(accepted.iter().map(|r| r.delay_s));
    let (extra_mean, extra_max) = mean_max(accepted.iter().map(|r| r.length_m - r.solo_length_m));
    std::fs::create_dir_all(&args.out)?;
    let reservations = args.out.join("reservations.jsonl");
    sky.save(&reservations)?;
    let summary = json!({
        "intents": intents.len(),
        "accepted": accepted.len(),
        "refused": refused,
        "refusals": answers.iter().filter_map(|a| a.as_ref().err()).map(ToString::to_string).collect::<Vec<_>>(),
        "routing": {
            "cruise": accepted.iter().filter(|r| r.routing == Routing::Cruise).count(),
            "sipp": accepted.iter().filter(|r| r.routing == Routing::SafeInterval).count(),
        },
        "delay_s": {"mean": delay_mean, "max": delay_max},
        "extra_distance_m": {"mean": extra_mean, "max": extra_max},
        "cruise_altitudes_m": sky.cruise_altitudes_m(),
        "request_many_wall_s": wall,
    });
    let summary_path = args.out.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    let mcap = args.out.join("fleet.mcap");
    write_mcap(&sky, &mcap, args.mcap_step)?;
    let png = args.out.join("fleet.png");
    plot_top_view(&sky, &png)?;
    println!(
        "{} intents: {} accepted, refused {refused:?}; delay mean {delay_mean:.1} s max {delay_max:.1} s; extra distance mean {extra_mean:.1} m max {extra_max:.1} m; {wall:.2} s",
        intents.len(),
        accepted.len()
    );
    eprintln!(
        "wrote {}, {}, {} and {}",
        reservations.display(),
        summary_path.display(),
        mcap.display(),
        png.display()
    );
    Ok(ExitCode::SUCCESS)
}
