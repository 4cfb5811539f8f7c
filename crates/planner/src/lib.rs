//! A* and Density-A* (the paper's DA*) over [`dastar_grid::VoxelGrid`]s.
//!
//! - 6-, 18- or 26-connected steps of cost 1, √2, √3 cells (times the resolution), with the
//!   strict no-corner-cutting rule by default.
//! - Heuristics: Euclidean, Manhattan, Chebyshev, octile-3D, and the paper's Density heuristic
//!   (Eq. 5) with its penalties in the heuristic (faithful) or on the edges (provably optimal).
//! - Jump point search ([`Algorithm::Jps`], chosen by the default [`Algorithm::Auto`] wherever
//!   every step costs its length): the same optimal cost as A* with far fewer expansions.
//! - Unreachable goals are detected from precomputed free-space components, without a search.
//! - Search state lives in pages that grow with the cells a search touches and are reused by
//!   later queries.
//! - Maps that change: [`Planner::update`] and [`LivePlanner`] bring the safety zone, the
//!   free-space components and the jump layouts in step with a changed box of cells at the cost
//!   of the change, equal to a fresh build.
//! - Cells that cost extra without blocking ([`PenaltyLayer`], [`Planner::with_penalty`]), for
//!   zones where flight is allowed under conditions.
//! - Weighted A* with a stated bound ([`PlannerConfig::weight`]), and batches of queries on
//!   several threads ([`Planner::plan_many`]), one workspace per thread.
//!
//! ```
//! use dastar_grid::{GridIndex, VoxelGrid};
//! use dastar_planner::{Planner, PlannerConfig};
//! use nalgebra::Point3;
//!
//! let grid = VoxelGrid::new([30, 20, 10], 1.0, Point3::origin())?;
//! let mut planner = Planner::new(&grid, PlannerConfig::default())?;
//! let path = planner.plan(GridIndex::new(0, 0, 0), GridIndex::new(29, 19, 9))?;
//! // Octile distance: 9 corner steps, 10 edge steps, 10 face steps.
//! let expected = 9.0 * 3f64.sqrt() + 10.0 * 2f64.sqrt() + 10.0;
//! approx::assert_relative_eq!(path.cost, expected, max_relative = 1e-12);
//! assert_eq!(path.rows().len(), path.cells.len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod config;
mod error;
mod jps;
mod live;
mod moves;
mod path;
mod penalty;
mod planner;
mod reach;
mod simplify;
mod workspace;

pub use config::{
    Algorithm, Connectivity, DENSITY_AWARE_WEIGHT, Heuristic, PenaltyPlacement, PlannerConfig,
};
pub use error::{Endpoint, PlanError, Result};
pub use live::LivePlanner;
pub use path::{PlannedPath, SearchStats};
pub use penalty::PenaltyLayer;
pub use planner::Planner;
pub use simplify::{
    SUPERCOVER_TOLERANCE_CELLS, SimplifyConfig, Waypoints, segment_is_free, simplify,
    simplify_into, simplify_with_penalty, supercover_cells,
};

pub use dastar_grid as grid;
