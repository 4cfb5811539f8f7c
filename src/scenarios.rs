//! Solving MovingAI `.3dscen` scenario files and checking the listed optimal costs.

use std::time::Duration;

use dastar_grid::{GridIndex, Scenario, VoxelGrid};
use dastar_planner::{PlanError, Planner, PlannerConfig};

/// Relative tolerance for matching a listed optimal cost; the files print 8 decimals.
pub const COST_TOLERANCE: f64 = 1e-6;

/// The outcome of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioResult {
    /// 0-based row of the scenario in its file.
    pub index: usize,
    /// Start cell.
    pub start: GridIndex,
    /// Goal cell.
    pub goal: GridIndex,
    /// Cost found, or `None` when the planner failed (see `error`).
    pub cost: Option<f64>,
    /// Cost listed in the file.
    pub optimal: f64,
    /// Nodes expanded.
    pub expanded: u64,
    /// Word scans of jump point search (0 for A*).
    pub scans: u64,
    /// Wall time of the query (zero when it failed).
    pub elapsed: Duration,
    /// Why the planner failed, if it did.
    pub error: Option<String>,
}

impl ScenarioResult {
    /// Whether the cost found matches the listed optimum to [`COST_TOLERANCE`] (relative).
    pub fn matches(&self) -> bool {
        self.cost.is_some_and(|c| {
            (c - self.optimal).abs() <= COST_TOLERANCE * self.optimal.abs().max(1.0)
        })
    }
}

/// The planner configuration the listed optima are computed under: 26-connected, octile
/// heuristic, no corner cutting (the voxel benchmarks' verified rule).
pub fn benchmark_config() -> PlannerConfig {
    PlannerConfig::default()
}

/// The scenarios at `0, every, 2·every, …`, at most `limit` of them.
pub fn select(
    scenarios: &[Scenario],
    every: usize,
    limit: Option<usize>,
) -> Vec<(usize, Scenario)> {
    scenarios
        .iter()
        .copied()
        .enumerate()
        .step_by(every.max(1))
        .take(limit.unwrap_or(usize::MAX))
        .collect()
}

/// Solves `selected` on `grid` one by one with one reused planner, calling `each` after every
/// scenario.
///
/// # Errors
/// [`PlanError::InvalidConfig`] if `config` is invalid. Failures of single scenarios are
/// reported in their [`ScenarioResult`], not as an error.
pub fn solve(
    grid: &VoxelGrid,
    selected: &[(usize, Scenario)],
    config: PlannerConfig,
    each: impl FnMut(&ScenarioResult),
) -> Result<Vec<ScenarioResult>, PlanError> {
    solve_threads(grid, selected, config, 1, each)
}

/// As [`solve`] on `threads` threads (0: every core) with [`Planner::plan_many_each`]: the
/// results, and the calls of `each`, come in the order of `selected`, and each is exactly what
/// the one-thread run gives but for its wall time.
///
/// # Errors
/// As [`solve`].
pub fn solve_threads(
    grid: &VoxelGrid,
    selected: &[(usize, Scenario)],
    config: PlannerConfig,
    threads: usize,
    mut each: impl FnMut(&ScenarioResult),
) -> Result<Vec<ScenarioResult>, PlanError> {
    let mut planner = Planner::new(grid, config)?;
    let queries: Vec<(GridIndex, GridIndex)> =
        selected.iter().map(|(_, sc)| (sc.start, sc.goal)).collect();
    let mut out = Vec::with_capacity(selected.len());
    planner.plan_many_each(&queries, threads, |at, outcome| {
        let (index, sc) = selected[at];
        let (expanded, scans, elapsed) = match &outcome {
            Ok(path) => (path.stats.expanded, path.stats.scans, path.stats.elapsed),
            Err(PlanError::BudgetExhausted { budget }) => (*budget, 0, Duration::ZERO),
            Err(_) => (0, 0, Duration::ZERO),
        };
        let result = ScenarioResult {
            index,
            start: sc.start,
            goal: sc.goal,
            cost: outcome.as_ref().ok().map(|path| path.cost),
            optimal: sc.optimal_cost,
            expanded,
            scans,
            elapsed,
            error: outcome.err().map(|e| e.to_string()),
        };
        each(&result);
        out.push(result);
    });
    Ok(out)
}
