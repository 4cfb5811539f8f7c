//! The paper's Table 4: the flown comparison of [`crate::fly`] on seeded paper scenes,
//! averaged, as `dastar reproduce table4` runs it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use dastar_grid::{Scene, UrbanSceneConfig};
use dastar_quadsim::{FlightMetrics, Outcome};

use crate::fly::report::{fmt_opt, outcome_name};
use crate::fly::{FailedVariant, FlyConfig, Variant, fly_comparison};
use crate::reproduce::Stats;
use crate::{Error, Result};

/// A row of the paper's Table 4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTable4Row {
    /// The paper's label.
    pub name: &'static str,
    /// Distance flown, m.
    pub distance_m: f64,
    /// Reach time, s.
    pub reach_time_s: f64,
    /// Maximum velocity, m/s.
    pub max_speed_mps: f64,
    /// Average velocity, m/s.
    pub mean_speed_mps: f64,
}

/// The paper's Table 4 (§4), for reference beside ours.
pub const PAPER_TABLE4: [PaperTable4Row; 2] = [
    PaperTable4Row {
        name: "Original A*",
        distance_m: 98.69,
        reach_time_s: 280.98,
        max_speed_mps: 1.38,
        mean_speed_mps: 0.36,
    },
    PaperTable4Row {
        name: "DA*",
        distance_m: 91.76,
        reach_time_s: 249.77,
        max_speed_mps: 2.71,
        mean_speed_mps: 0.89,
    },
];

/// The paper's Table 4 as Markdown.
pub fn paper_table4_markdown() -> String {
    let mut s = String::from(
        "Paper, Table 4 (MATLAB, one map):\n\n| Variant | Distance (m) | Reach time (s) | Max speed (m/s) | Mean speed (m/s) |\n|---|---|---|---|---|\n",
    );
    for r in PAPER_TABLE4 {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} |",
            r.name, r.distance_m, r.reach_time_s, r.max_speed_mps, r.mean_speed_mps
        );
    }
    s
}

/// Settings of [`table4`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table4Config {
    /// Number of seeded maps.
    pub maps: usize,
    /// First seed; maps use `seed..seed + maps`.
    pub seed: u64,
    /// Buildings per map.
    pub obstacles: usize,
    /// The comparison settings.
    pub fly: FlyConfig,
}

impl Default for Table4Config {
    /// `maps = 10`, `seed = 0`, `obstacles = 10` (the paper's map), `fly = FlyConfig::paper()`
    /// (the paper's DA\* as printed).
    fn default() -> Self {
        Self {
            maps: 10,
            seed: 0,
            obstacles: 10,
            fly: FlyConfig::paper(),
        }
    }
}

impl Table4Config {
    /// Checks the fields.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for `maps = 0` or seeds that overflow; as
    /// [`FlyConfig::validate`].
    pub fn validate(&self) -> Result<()> {
        if self.maps == 0 {
            return Err(Error::InvalidConfig {
                field: "maps",
                reason: "must be at least 1, got 0".to_owned(),
            });
        }
        if self.seed.checked_add(self.maps as u64).is_none() {
            return Err(Error::InvalidConfig {
                field: "seed",
                reason: format!("seed {} + maps {} overflows u64", self.seed, self.maps),
            });
        }
        self.fly.validate()
    }
}

/// One map of [`table4`]: the metrics of each row, or the error that stopped the map.
#[derive(Debug, Clone)]
pub struct Table4Map {
    /// The map's seed.
    pub seed: u64,
    /// `(variant, outcome, metrics)` per flown row; empty on error.
    pub rows: Vec<(Variant, Outcome, FlightMetrics)>,
    /// The variants that could not be built or flown, with why.
    pub failed: Vec<FailedVariant>,
    /// Why the map failed, if it did.
    pub error: Option<String>,
}

/// The result of [`table4`].
#[derive(Debug, Clone)]
pub struct Table4 {
    /// The settings used.
    pub config: Table4Config,
    /// One entry per map.
    pub maps: Vec<Table4Map>,
}

/// Runs [`fly_comparison`] on `config.maps` seeded paper scenes (the scene's default start and
/// goal); `on_map` is called after each. A failing map is recorded, not fatal.
///
/// # Errors
/// The errors of [`Table4Config::validate`]; [`Error::Grid`] when a scene cannot be generated.
pub fn table4(config: &Table4Config, mut on_map: impl FnMut(&Table4Map)) -> Result<Table4> {
    config.validate()?;
    let scene_config = UrbanSceneConfig {
        obstacles: config.obstacles,
        ..UrbanSceneConfig::default()
    };
    let mut maps = Vec::with_capacity(config.maps);
    for seed in config.seed..config.seed + config.maps as u64 {
        let scene = Scene::random_urban(&scene_config, seed)?;
        // Each map its own gusts.
        let mut fly = config.fly;
        fly.sim.wind.seed = fly.sim.wind.seed.wrapping_add(seed - config.seed);
        let map = match fly_comparison(&scene, scene_config.start, scene_config.goal, &fly) {
            Ok(c) => Table4Map {
                seed,
                rows: c
                    .rows
                    .iter()
                    .map(|r| (r.variant, r.outcome, r.metrics))
                    .collect(),
                failed: c.failed,
                error: None,
            },
            Err(e) => Table4Map {
                seed,
                rows: Vec::new(),
                failed: Vec::new(),
                error: Some(e.to_string()),
            },
        };
        on_map(&map);
        maps.push(map);
    }
    Ok(Table4 {
        config: *config,
        maps,
    })
}

/// One variant's flights summarised: how many flew and reached, and the minimum, maximum and mean
/// of each metric over them. This is the one summary of Table 4: `dastar reproduce table4` prints
/// it and Python's `sweep.table4` calls it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table4Summary {
    /// The variant.
    pub variant: Variant,
    /// Maps flown (no error).
    pub flown: usize,
    /// Of those, maps where the goal was reached.
    pub reached: usize,
    /// Distance flown, m (`None` if none flew).
    pub distance_m: Option<Stats>,
    /// Reach time over the reached flights, s (`None` if none reached).
    pub reach_time_s: Option<Stats>,
    /// The flights' maximum speeds, m/s.
    pub max_speed_mps: Option<Stats>,
    /// The flights' time-averaged speeds, m/s.
    pub mean_speed_mps: Option<Stats>,
    /// The flights' maximum tracking errors, m.
    pub max_tracking_error_m: Option<Stats>,
    /// The flights' RMS tracking errors, m.
    pub rms_tracking_error_m: Option<Stats>,
    /// The flights' minimum clearances, m (over the flights that measured one).
    pub min_clearance_m: Option<Stats>,
    /// Maps on which the flight came inside the UAV radius of an obstacle.
    pub maps_with_violations: usize,
    /// Time inside the UAV radius, summed over the maps, s.
    pub time_inside_radius_s: f64,
}

impl Table4Summary {
    /// The summary of `variant`'s flown rows, each its outcome and metrics.
    ///
    /// ```
    /// use dastar::fly::{Table4Summary, Variant};
    /// use dastar::quadsim::Outcome;
    /// # use dastar::nalgebra::Point3;
    /// # use dastar::quadsim::{Flight, FlightMetrics};
    /// # let flight = Flight {
    /// #     t_s: vec![0.0, 2.0],
    /// #     states: vec![[0.0; 13], { let mut s = [0.0; 13]; s[0] = 2.0; s[3] = 1.0; s }],
    /// #     outcome: Outcome::Reached,
    /// #     reach_time_s: Some(2.0),
    /// #     dt_s: 2.0,
    /// #     steps: 1,
    /// # };
    /// # let reference = [Point3::origin(), Point3::new(2.0, 0.0, 0.0)];
    /// # let metrics = FlightMetrics::compute(&flight, &reference, None)?;
    /// // `metrics`: a flight of 2 m that reached its goal after 2 s.
    /// let mut timed_out = metrics;
    /// timed_out.reach_time_s = None;
    /// let rows = [(Outcome::Reached, &metrics), (Outcome::TimedOut, &timed_out)];
    /// let summary = Table4Summary::of_rows(Variant::DaStarTrajectory, rows);
    /// assert_eq!((summary.flown, summary.reached), (2, 1));
    /// assert_eq!(summary.distance_m.map(|s| s.mean), Some(2.0));
    /// assert_eq!(summary.reach_time_s.map(|s| s.count), Some(1));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn of_rows<'a>(
        variant: Variant,
        rows: impl IntoIterator<Item = (Outcome, &'a FlightMetrics)>,
    ) -> Self {
        let rows: Vec<(Outcome, &FlightMetrics)> = rows.into_iter().collect();
        let stats =
            |f: fn(&FlightMetrics) -> Option<f64>| Stats::of(rows.iter().filter_map(|r| f(r.1)));
        Self {
            variant,
            flown: rows.len(),
            reached: rows.iter().filter(|r| r.0 == Outcome::Reached).count(),
            distance_m: stats(|m| Some(m.distance_m)),
            reach_time_s: stats(|m| m.reach_time_s),
            max_speed_mps: stats(|m| Some(m.max_speed_mps)),
            mean_speed_mps: stats(|m| Some(m.mean_speed_mps)),
            max_tracking_error_m: stats(|m| Some(m.max_tracking_error_m)),
            rms_tracking_error_m: stats(|m| Some(m.rms_tracking_error_m)),
            min_clearance_m: stats(|m| m.min_clearance_m),
            maps_with_violations: rows.iter().filter(|r| r.1.safety_violations > 0).count(),
            time_inside_radius_s: rows.iter().map(|r| r.1.time_inside_radius_s).sum(),
        }
    }
}

impl Table4 {
    /// One summary per variant, in [`Variant::ALL`] order.
    pub fn summary(&self) -> Vec<Table4Summary> {
        Variant::ALL
            .iter()
            .map(|&variant| {
                let rows = self.maps.iter().flat_map(|m| {
                    m.rows
                        .iter()
                        .filter(move |r| r.0 == variant)
                        .map(|r| (r.1, &r.2))
                });
                Table4Summary::of_rows(variant, rows)
            })
            .collect()
    }

    /// The means as Markdown, then the paper's Table 4.
    pub fn markdown(&self) -> String {
        let failed = self.maps.iter().filter(|m| m.error.is_some()).count();
        let mut s = format!(
            "Table 4 over {} maps ({} buildings, seeds {}..{}; {failed} failed to plan); means, reach time over reached flights, min clearance is the minimum:\n\n",
            self.config.maps,
            self.config.obstacles,
            self.config.seed,
            self.config.seed + self.config.maps as u64,
        );
        s.push_str("| Variant | Reached | Distance (m) | Reach time (s) | Max speed (m/s) | Mean speed (m/s) | Max track err (m) | RMS track err (m) | Min clearance (m) | Maps inside radius |\n|---|---|---|---|---|---|---|---|---|---|\n");
        let mean = |s: Option<Stats>| s.map(|s| s.mean);
        for r in self.summary() {
            let _ = writeln!(
                s,
                "| {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.variant.label(),
                r.reached,
                r.flown,
                fmt_opt(mean(r.distance_m), 2),
                fmt_opt(mean(r.reach_time_s), 2),
                fmt_opt(mean(r.max_speed_mps), 2),
                fmt_opt(mean(r.mean_speed_mps), 2),
                fmt_opt(mean(r.max_tracking_error_m), 3),
                fmt_opt(mean(r.rms_tracking_error_m), 3),
                fmt_opt(r.min_clearance_m.map(|c| c.min), 3),
                r.maps_with_violations,
            );
        }
        s.push('\n');
        s.push_str(&paper_table4_markdown());
        s
    }

    /// One CSV line per map and variant (`error` filled, metrics empty, for a failed map or
    /// variant).
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "seed,variant,outcome,distance_m,reach_time_s,max_speed_mps,mean_speed_mps,max_tracking_error_m,rms_tracking_error_m,min_clearance_m,safety_violations,time_inside_radius_s,error\n",
        );
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v}"));
        for m in &self.maps {
            if let Some(e) = &m.error {
                let _ = writeln!(s, "{},,,,,,,,,,,,\"{}\"", m.seed, e.replace('"', "\"\""));
            }
            for f in &m.failed {
                let _ = writeln!(
                    s,
                    "{},{},failed,,,,,,,,,,\"{}\"",
                    m.seed,
                    f.variant.key(),
                    f.reason.replace('"', "\"\"")
                );
            }
            for (variant, outcome, x) in &m.rows {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{},{},",
                    m.seed,
                    variant.key(),
                    outcome_name(*outcome).replace(' ', "_"),
                    x.distance_m,
                    opt(x.reach_time_s),
                    x.max_speed_mps,
                    x.mean_speed_mps,
                    x.max_tracking_error_m,
                    x.rms_tracking_error_m,
                    opt(x.min_clearance_m),
                    x.safety_violations,
                    x.time_inside_radius_s,
                );
            }
        }
        s
    }

    /// Writes `table4.md` and `table4.csv` into `dir` (created if missing); returns their paths.
    ///
    /// # Errors
    /// [`Error::Io`] when the directory or a file cannot be written.
    pub fn write(&self, dir: &Path) -> Result<(PathBuf, PathBuf)> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| Error::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let md = dir.join("table4.md");
        dastar_grid::write_atomically(&md, |out| out.write_all(self.markdown().as_bytes()))
            .map_err(io(&md))?;
        let csv = dir.join("table4.csv");
        dastar_grid::write_atomically(&csv, |out| out.write_all(self.csv().as_bytes()))
            .map_err(io(&csv))?;
        Ok((md, csv))
    }
}
