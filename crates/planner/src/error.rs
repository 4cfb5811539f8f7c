//! The error type of `dastar-planner`.

use std::fmt;

use dastar_grid::{GridError, GridIndex};

/// Which end of a query a [`PlanError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Endpoint {
    /// The start of the query.
    Start,
    /// The goal of the query.
    Goal,
}

impl fmt::Display for Endpoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Start => "start",
            Self::Goal => "goal",
        })
    }
}

/// Everything that can stop a plan.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A [`crate::PlannerConfig`] field is out of range.
    #[error("invalid planner configuration: {field} {reason}")]
    InvalidConfig {
        /// The field.
        field: &'static str,
        /// What was wrong, with the value.
        reason: String,
    },
    /// The start or goal cell lies outside the grid.
    #[error("{which} cell {cell} lies outside the {}×{}×{} grid", dims[0], dims[1], dims[2])]
    OutsideGrid {
        /// Start or goal.
        which: Endpoint,
        /// The cell.
        cell: GridIndex,
        /// The grid's dimensions.
        dims: [u32; 3],
    },
    /// The start or goal world point is not finite or lies outside the map.
    #[error("{which} point: {source}")]
    BadPoint {
        /// Start or goal.
        which: Endpoint,
        /// The conversion error.
        #[source]
        source: GridError,
    },
    /// The start or goal cell is occupied (by an obstacle or by its safety zone).
    #[error("{which} cell {cell} is occupied (an obstacle or its safety zone)")]
    Blocked {
        /// Start or goal.
        which: Endpoint,
        /// The cell.
        cell: GridIndex,
    },
    /// No path joins start and goal: they lie in different free components.
    #[error("no path from {start} to {goal}: the goal is not reachable from the start")]
    Unreachable {
        /// The start cell.
        start: GridIndex,
        /// The goal cell.
        goal: GridIndex,
    },
    /// The search expanded `budget` nodes without reaching the goal.
    #[error("expansion budget of {budget} nodes exhausted before reaching the goal")]
    BudgetExhausted {
        /// The configured budget.
        budget: u64,
    },
    /// A path handed to a path operation (such as [`crate::simplify`]) is malformed.
    #[error("invalid path: {field} {reason}")]
    InvalidPath {
        /// The field of the path.
        field: &'static str,
        /// What was wrong, with the value.
        reason: String,
    },
    /// The grid's shape needs search structures too large to allocate or address.
    #[error("a {}×{}×{} grid is too large to search: {what} would need {bytes} bytes", dims[0], dims[1], dims[2])]
    MapTooLarge {
        /// The grid's dimensions.
        dims: [u32; 3],
        /// Which structure.
        what: &'static str,
        /// Bytes it would need.
        bytes: u128,
    },
    /// A patch of a map update does not lie on the grid it updates: another resolution, or an
    /// origin that is not the corner of the cell it is laid at.
    #[error(
        "a map patch laid at cell {first} must have resolution {resolution_m} m and origin {expected_origin:?} m, got {patch_resolution_m} m and {patch_origin:?} m"
    )]
    PatchMismatch {
        /// The cell the patch's first cell is laid at.
        first: GridIndex,
        /// The grid's resolution.
        resolution_m: f64,
        /// The patch's resolution.
        patch_resolution_m: f64,
        /// Where the patch's origin must be.
        expected_origin: [f64; 3],
        /// Where it is.
        patch_origin: [f64; 3],
    },
    /// A grid operation failed.
    #[error(transparent)]
    Grid(#[from] GridError),
}

/// `Result` with [`PlanError`].
pub type Result<T, E = PlanError> = std::result::Result<T, E>;
