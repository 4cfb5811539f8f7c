//! Reproductions of the paper's results: Table 2 (plan time and path reduction rate over
//! Monte-Carlo maps) and Figure 11 (plan time against obstacle count), as run by
//! `dastar reproduce table2`.
//!
//! For each obstacle count and each seed, the paper's 60×50×20 m scene
//! ([`Scene::random_urban`]) is planned twice on the same inflated grid:
//!
//! - **A\*** — the paper's "conventional A\*": the Euclidean heuristic, no density terms, the
//!   same moves as DA\*. Its time is the search alone.
//! - **DA\*** — the full path generator without the speed profile
//!   ([`Pipeline::run_without_speed_profile`]): Density-A\* search, simplification, NURBS fit and
//!   certification, with α raising and refinement when needed. Its time is all of that, as the
//!   paper compares DA\* "even with the addition of the path interpolation process" (§4).
//!
//! The path reduction rate is `(raw DA* path length − certified curve length) / raw length ·
//! 100`. Every query is the first on a freshly built planner, as a user's would be; map
//! building (voxelization, inflation, obstacle world) is not timed.
//!
//! ```
//! use dastar::reproduce::{Table2Config, table2};
//!
//! let config = Table2Config { maps: 2, obstacle_counts: vec![5], ..Table2Config::default() };
//! let result = table2(&config, |_| {})?;
//! assert_eq!(result.runs.len(), 4); // 2 maps × (A*, DA*)
//! let rows = result.summary();
//! assert_eq!(rows[0].obstacles, 5);
//! assert!(rows[0].reduction_pct.is_some_and(|r| r.mean > 0.0));
//! assert!(result.markdown().contains("| 5 |"));
//! # Ok::<(), dastar::Error>(())
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use dastar_grid::{Scene, UrbanSceneConfig, write_atomically};
use dastar_planner::{Heuristic, Planner, PlannerConfig};

use crate::pipeline::{Pipeline, PipelineConfig};
use crate::{Error, Result};

pub mod table4;

pub use crate::plot::plot_figure11;

/// One row of the paper's Table 2 (MATLAB, seconds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperRow {
    /// Number of obstacles.
    pub obstacles: usize,
    /// Elapsed time min / max / avg, seconds.
    pub time_s: [f64; 3],
    /// Path reduction rate min / max / avg, percent.
    pub reduction_pct: [f64; 3],
}

/// The paper's Table 2, as printed.
pub const PAPER_TABLE2: [PaperRow; 3] = [
    PaperRow {
        obstacles: 5,
        time_s: [2.00, 55.00, 20.00],
        reduction_pct: [3.4, 9.8, 7.2],
    },
    PaperRow {
        obstacles: 10,
        time_s: [1.30, 21.00, 8.00],
        reduction_pct: [2.2, 11.0, 6.8],
    },
    PaperRow {
        obstacles: 15,
        time_s: [0.86, 16.17, 5.18],
        reduction_pct: [3.0, 11.6, 6.2],
    },
];

/// What [`table2`] runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Table2Config {
    /// Maps per obstacle count, seeds `seed .. seed + maps`. Default 100: the paper's
    /// Monte-Carlo size (§4).
    pub maps: usize,
    /// The first seed. Default 0.
    pub seed: u64,
    /// The obstacle counts, one table row each. Default `[5, 10, 15]`: the paper's Table 2.
    pub obstacle_counts: Vec<usize>,
    /// The scene generator; its `obstacles` is replaced by each count. Default
    /// [`UrbanSceneConfig::default`] (the paper's map; start and goal at opposite ground
    /// corners).
    pub scene: UrbanSceneConfig,
    /// The DA\* path generator. Default [`PipelineConfig::paper`] (the paper's Eq. 5 as printed).
    /// A\* uses its planner settings with the heuristic replaced by [`Heuristic::Euclidean`] and
    /// the weight set to 1.
    pub pipeline: PipelineConfig,
}

impl Default for Table2Config {
    fn default() -> Self {
        Self {
            maps: 100,
            seed: 0,
            obstacle_counts: vec![5, 10, 15],
            scene: UrbanSceneConfig::default(),
            pipeline: PipelineConfig::paper(),
        }
    }
}

impl Table2Config {
    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for `maps = 0`, no obstacle counts, or seeds that overflow
    /// `u64`; the errors of [`PipelineConfig::validate`] and [`UrbanSceneConfig::validate`].
    pub fn validate(&self) -> Result<()> {
        if self.maps == 0 {
            return Err(Error::InvalidConfig {
                field: "maps",
                reason: "must be at least 1, got 0".to_owned(),
            });
        }
        if self.obstacle_counts.is_empty() {
            return Err(Error::InvalidConfig {
                field: "obstacle_counts",
                reason: "must name at least one obstacle count".to_owned(),
            });
        }
        if self.seed.checked_add(self.maps as u64).is_none() {
            return Err(Error::InvalidConfig {
                field: "seed",
                reason: format!("{} + {} maps overflows u64", self.seed, self.maps),
            });
        }
        self.pipeline.validate()?;
        for &obstacles in &self.obstacle_counts {
            self.scene_config(obstacles).validate()?;
        }
        Ok(())
    }

    fn scene_config(&self, obstacles: usize) -> UrbanSceneConfig {
        UrbanSceneConfig {
            obstacles,
            ..self.scene.clone()
        }
    }
}

/// The two planners of Table 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Table2Planner {
    /// Conventional A\*: Euclidean heuristic; time = search.
    AStar,
    /// Density-A\* and the path generator; time = search + simplify + fit + certify.
    DaStar,
}

impl Table2Planner {
    /// The name used in the CSV: `astar` or `dastar`.
    pub fn csv_name(self) -> &'static str {
        match self {
            Self::AStar => "astar",
            Self::DaStar => "dastar",
        }
    }
}

/// The old name of [`Table2Planner`], which clashed with [`dastar_planner::Algorithm`].
#[deprecated(note = "renamed to Table2Planner (planner::Algorithm is the search algorithm)")]
pub type Algorithm = Table2Planner;

impl std::fmt::Display for Table2Planner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::AStar => "A*",
            Self::DaStar => "DA*",
        })
    }
}

/// One algorithm on one map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapRun {
    /// Obstacles in the scene.
    pub obstacles: usize,
    /// The scene's seed.
    pub seed: u64,
    /// Which planner.
    pub algorithm: Table2Planner,
    /// The time Table 2 reports: the search for A\*, search plus path generation for DA\*.
    /// Zero on failure.
    pub time: Duration,
    /// The search alone.
    pub search_time: Duration,
    /// Length of the planned grid path, metres (NaN on failure).
    pub raw_length_m: f64,
    /// Nodes of the planned grid path.
    pub raw_nodes: usize,
    /// Nodes the search expanded.
    pub expanded: u64,
    /// DA\* only: length of the certified curve, metres.
    pub smoothed_length_m: Option<f64>,
    /// DA\* only: the path reduction rate, percent.
    pub reduction_pct: Option<f64>,
    /// DA\* only: control points of the certified curve.
    pub waypoints: Option<usize>,
    /// DA\* only: the mobility setting that certified.
    pub alpha_used: Option<f64>,
    /// DA\* only: control points inserted.
    pub refinements: Option<usize>,
    /// Why this run failed (planning or certification), if it did.
    pub error: Option<String>,
}

impl MapRun {
    fn failed(obstacles: usize, seed: u64, algorithm: Table2Planner, error: &Error) -> Self {
        Self {
            obstacles,
            seed,
            algorithm,
            time: Duration::ZERO,
            search_time: Duration::ZERO,
            raw_length_m: f64::NAN,
            raw_nodes: 0,
            expanded: 0,
            smoothed_length_m: None,
            reduction_pct: None,
            waypoints: None,
            alpha_used: None,
            refinements: None,
            error: Some(error.to_string()),
        }
    }
}

/// Minimum, maximum and mean of some values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Arithmetic mean.
    pub mean: f64,
    /// How many values.
    pub count: usize,
}

impl Stats {
    /// The statistics of `values`; `None` when there are none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut s = Self {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            mean: 0.0,
            count: 0,
        };
        let mut sum = 0.0;
        for v in values {
            s.min = s.min.min(v);
            s.max = s.max.max(v);
            sum += v;
            s.count += 1;
        }
        (s.count > 0).then(|| Self {
            mean: sum / s.count as f64,
            ..s
        })
    }
}

/// One row of our Table 2: one obstacle count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SummaryRow {
    /// Number of obstacles.
    pub obstacles: usize,
    /// A\* search time, milliseconds, over the maps it solved.
    pub astar_ms: Option<Stats>,
    /// DA\* search + path generation time, milliseconds, over the maps it certified.
    pub dastar_ms: Option<Stats>,
    /// Path reduction rate, percent, over the maps DA\* certified.
    pub reduction_pct: Option<Stats>,
    /// Maps A\* failed on.
    pub astar_failures: usize,
    /// Maps DA\* failed on (planning or certification).
    pub dastar_failures: usize,
    /// Certified maps where α had to be raised above the configured value.
    pub alpha_raised: usize,
    /// Certified maps where control points were inserted.
    pub refined: usize,
}

/// The result of [`table2`]: every run, in order (per obstacle count, per seed, A\* then DA\*).
#[derive(Clone, Debug, PartialEq)]
pub struct Table2 {
    /// The configuration it ran with.
    pub config: Table2Config,
    /// Every run.
    pub runs: Vec<MapRun>,
}

/// Runs Table 2 (see the [module documentation](self)), calling `on_run` after every run.
///
/// A failed query (a goal that cannot be reached, a curve that cannot be certified) is recorded
/// in its [`MapRun::error`] and left out of the statistics; it does not stop the run.
///
/// # Errors
/// The errors of [`Table2Config::validate`]; [`Error::Grid`] when a scene cannot be generated
/// or built; [`Error::Plan`] when a planner cannot be built.
pub fn table2(config: &Table2Config, mut on_run: impl FnMut(&MapRun)) -> Result<Table2> {
    config.validate()?;
    let astar_config = PlannerConfig {
        heuristic: Heuristic::Euclidean,
        weight: 1.0,
        ..config.pipeline.planner
    };
    let (start, goal) = (config.scene.start, config.scene.goal);
    let mut runs = Vec::with_capacity(2 * config.maps * config.obstacle_counts.len());
    for &obstacles in &config.obstacle_counts {
        let scene_config = config.scene_config(obstacles);
        for seed in config.seed..config.seed + config.maps as u64 {
            let scene = Scene::random_urban(&scene_config, seed)?;
            let mut pipeline = Pipeline::from_scene(&scene, config.pipeline)?;
            let mut astar = Planner::new(pipeline.grid(), astar_config)?;

            let a = match astar.plan_world(start, goal) {
                Ok(path) => MapRun {
                    obstacles,
                    seed,
                    algorithm: Table2Planner::AStar,
                    time: path.stats.elapsed,
                    search_time: path.stats.elapsed,
                    raw_length_m: path.length_m,
                    raw_nodes: path.len(),
                    expanded: path.stats.expanded,
                    smoothed_length_m: None,
                    reduction_pct: None,
                    waypoints: None,
                    alpha_used: None,
                    refinements: None,
                    error: None,
                },
                Err(e) => MapRun::failed(obstacles, seed, Table2Planner::AStar, &e.into()),
            };
            on_run(&a);
            runs.push(a);

            let d = match pipeline.run_without_speed_profile(start, goal) {
                Ok(path) => {
                    let smoothed = path.curve.arc_length();
                    let raw = path.raw.length_m;
                    MapRun {
                        obstacles,
                        seed,
                        algorithm: Table2Planner::DaStar,
                        time: path.timings.total(),
                        search_time: path.timings.plan,
                        raw_length_m: raw,
                        raw_nodes: path.raw.len(),
                        expanded: path.raw.stats.expanded,
                        smoothed_length_m: Some(smoothed),
                        reduction_pct: Some((raw - smoothed) / raw * 100.0),
                        waypoints: Some(path.waypoints.len()),
                        alpha_used: Some(path.alpha_used),
                        refinements: Some(path.refinements),
                        error: None,
                    }
                }
                Err(e) => MapRun::failed(obstacles, seed, Table2Planner::DaStar, &e),
            };
            on_run(&d);
            runs.push(d);
        }
    }
    Ok(Table2 {
        config: config.clone(),
        runs,
    })
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

impl Table2 {
    /// One row per obstacle count, in the configured order.
    pub fn summary(&self) -> Vec<SummaryRow> {
        let alpha = self.config.pipeline.smoothing.alpha;
        self.config
            .obstacle_counts
            .iter()
            .map(|&obstacles| {
                let of = |algorithm| {
                    self.runs
                        .iter()
                        .filter(move |r| r.obstacles == obstacles && r.algorithm == algorithm)
                };
                let ok = |algorithm| of(algorithm).filter(|r| r.error.is_none());
                SummaryRow {
                    obstacles,
                    astar_ms: Stats::of(ok(Table2Planner::AStar).map(|r| ms(r.time))),
                    dastar_ms: Stats::of(ok(Table2Planner::DaStar).map(|r| ms(r.time))),
                    reduction_pct: Stats::of(
                        ok(Table2Planner::DaStar).filter_map(|r| r.reduction_pct),
                    ),
                    astar_failures: of(Table2Planner::AStar)
                        .filter(|r| r.error.is_some())
                        .count(),
                    dastar_failures: of(Table2Planner::DaStar)
                        .filter(|r| r.error.is_some())
                        .count(),
                    alpha_raised: ok(Table2Planner::DaStar)
                        .filter(|r| r.alpha_used.is_some_and(|a| a > alpha + 1e-12))
                        .count(),
                    refined: ok(Table2Planner::DaStar)
                        .filter(|r| r.refinements.is_some_and(|n| n > 0))
                        .count(),
                }
            })
            .collect()
    }

    /// Our Table 2 beside the paper's, as Markdown (the content of `table2.md`).
    pub fn markdown(&self) -> String {
        let c = &self.config;
        let [sx, sy, sz] = c.scene.size_m;
        let last_seed = c.seed + c.maps as u64 - 1;
        let mut out = String::new();
        let _ = writeln!(out, "# Table 2: plan time and path reduction rate\n");
        let _ = writeln!(
            out,
            "Ours: {} maps per row (seeds {}..={last_seed}), {sx}×{sy}×{sz} m, {} m cells, UAV radius {} m, \
             start ({}, {}, {}) → goal ({}, {}, {}). Times in milliseconds.\n",
            c.maps,
            c.seed,
            c.pipeline.resolution_m,
            c.pipeline.uav_radius_m,
            c.scene.start.x,
            c.scene.start.y,
            c.scene.start.z,
            c.scene.goal.x,
            c.scene.goal.y,
            c.scene.goal.z,
        );
        out.push_str(
            "| Obstacles | A* min (ms) | A* max (ms) | A* avg (ms) | DA* min (ms) | DA* max (ms) | DA* avg (ms) | Reduction min (%) | Reduction max (%) | Reduction avg (%) |\n",
        );
        out.push_str("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        let cells = |s: Option<Stats>, digits: usize| match s {
            Some(s) => format!("{:.d$} | {:.d$} | {:.d$}", s.min, s.max, s.mean, d = digits),
            None => "– | – | –".to_owned(),
        };
        let summary = self.summary();
        for row in &summary {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} |",
                row.obstacles,
                cells(row.astar_ms, 3),
                cells(row.dastar_ms, 3),
                cells(row.reduction_pct, 1),
            );
        }
        out.push('\n');
        out.push_str(
            "A*: the conventional A* (Euclidean heuristic), search time only. \
             DA*: the path generator without the speed profile — Density-A* search (Eq. 5) + \
             simplification + density-weighted NURBS fit + certification of the swept UAV sphere \
             against the scene's boxes, α raising and control-point insertion included. \
             Reduction: (raw DA* path length − certified curve length) / raw length × 100.\n\n",
        );
        for row in &summary {
            let certified = row.reduction_pct.map_or(0, |s| s.count);
            let _ = writeln!(
                out,
                "- {} obstacles: DA* certified {certified} of {} maps (certified at an α above the \
                 configured one on {}, after inserting control points on {}); A* failed on {}.",
                row.obstacles,
                certified + row.dastar_failures,
                row.alpha_raised,
                row.refined,
                row.astar_failures,
            );
        }
        out.push_str("\n## The paper's Table 2 (MATLAB, seconds)\n\n");
        out.push_str(
            "| Obstacles | Time min (s) | Time max (s) | Time avg (s) | Reduction min (%) | Reduction max (%) | Reduction avg (%) |\n",
        );
        out.push_str("|---:|---:|---:|---:|---:|---:|---:|\n");
        for r in &PAPER_TABLE2 {
            let _ = writeln!(
                out,
                "| {} | {:.2} | {:.2} | {:.2} | {:.1} | {:.1} | {:.1} |",
                r.obstacles,
                r.time_s[0],
                r.time_s[1],
                r.time_s[2],
                r.reduction_pct[0],
                r.reduction_pct[1],
                r.reduction_pct[2],
            );
        }
        out
    }

    /// Every run as CSV, one row per map and algorithm, with a header (the content of
    /// `table2.csv`). Times in milliseconds; DA\*-only columns are empty for A\*.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "obstacles,seed,algorithm,time_ms,search_ms,raw_length_m,raw_nodes,expanded,\
             smoothed_length_m,reduction_pct,waypoints,alpha_used,refinements,error\n",
        );
        let opt = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.6}"));
        let opt_n = |v: Option<usize>| v.map_or_else(String::new, |v| v.to_string());
        for r in &self.runs {
            let raw = if r.raw_length_m.is_finite() {
                format!("{:.6}", r.raw_length_m)
            } else {
                String::new()
            };
            let error = r
                .error
                .as_deref()
                .map_or_else(String::new, |e| format!("\"{}\"", e.replace('"', "\"\"")));
            let _ = writeln!(
                out,
                "{},{},{},{:.6},{:.6},{raw},{},{},{},{},{},{},{},{error}",
                r.obstacles,
                r.seed,
                r.algorithm.csv_name(),
                ms(r.time),
                ms(r.search_time),
                r.raw_nodes,
                r.expanded,
                opt(r.smoothed_length_m),
                opt(r.reduction_pct),
                opt_n(r.waypoints),
                opt(r.alpha_used),
                opt_n(r.refinements),
            );
        }
        out
    }
}

/// The files [`write_table2`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Table2Files {
    /// `table2.md`.
    pub markdown: PathBuf,
    /// `table2.csv`.
    pub csv: PathBuf,
    /// `figure11.png`.
    pub figure: PathBuf,
}

/// Writes `table2.md`, `table2.csv` and `figure11.png` into `dir` (created if missing).
///
/// # Errors
/// [`Error::Io`] when the directory or a file cannot be written, [`Error::Plot`] when the figure
/// cannot be drawn.
pub fn write_table2(table: &Table2, dir: &Path) -> Result<Table2Files> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let files = Table2Files {
        markdown: dir.join("table2.md"),
        csv: dir.join("table2.csv"),
        figure: dir.join("figure11.png"),
    };
    write_atomically(&files.markdown, |out| {
        out.write_all(table.markdown().as_bytes())
    })
    .map_err(io(&files.markdown))?;
    write_atomically(&files.csv, |out| out.write_all(table.csv().as_bytes()))
        .map_err(io(&files.csv))?;
    plot_figure11(table, &files.figure)?;
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn stats_of_values() {
        let s = Stats::of([3.0, 1.0, 2.0]).unwrap();
        assert_relative_eq!(s.min, 1.0);
        assert_relative_eq!(s.max, 3.0);
        assert_relative_eq!(s.mean, 2.0);
        assert_eq!(s.count, 3);
        assert!(Stats::of(std::iter::empty()).is_none());
    }

    #[test]
    fn zero_maps_is_rejected() {
        let c = Table2Config {
            maps: 0,
            ..Table2Config::default()
        };
        let err = c.validate().unwrap_err();
        assert!(
            matches!(err, Error::InvalidConfig { field: "maps", .. }),
            "{err}"
        );
    }

    #[test]
    fn no_obstacle_counts_is_rejected() {
        let c = Table2Config {
            obstacle_counts: vec![],
            ..Table2Config::default()
        };
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidConfig {
                field: "obstacle_counts",
                ..
            })
        ));
    }

    #[test]
    fn overflowing_seeds_are_rejected() {
        let c = Table2Config {
            seed: u64::MAX,
            ..Table2Config::default()
        };
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidConfig { field: "seed", .. })
        ));
    }

    #[test]
    fn csv_quotes_errors_and_leaves_dastar_columns_empty_for_astar() {
        let table = Table2 {
            config: Table2Config::default(),
            runs: vec![MapRun::failed(
                5,
                7,
                Table2Planner::DaStar,
                &Error::InvalidConfig {
                    field: "x",
                    reason: "a, \"b\"".to_owned(),
                },
            )],
        };
        let csv = table.csv();
        let row = csv.lines().nth(1).unwrap();
        assert!(
            row.starts_with("5,7,dastar,0.000000,0.000000,,0,0,,,,,,"),
            "{row}"
        );
        assert!(
            row.ends_with("\"invalid configuration: x a, \"\"b\"\"\""),
            "{row}"
        );
        assert_eq!(table.summary()[0].dastar_failures, 1);
    }
}
