//! What a plan returns.

use std::time::Duration;

use dastar_grid::GridIndex;
use nalgebra::Point3;

/// Counters of one search.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SearchStats {
    /// Nodes taken off the open list and expanded.
    pub expanded: u64,
    /// Nodes pushed onto the open list (a node whose cost improves is pushed again).
    pub generated: u64,
    /// Straight word scans of jump point search (0 for A*): each reads 64 cells of the 3×3
    /// rows around a line per step.
    pub scans: u64,
    /// Wall time of the whole query, validation included.
    pub elapsed: Duration,
}

/// A path from start to goal through cell centres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlannedPath {
    /// The cells, start first.
    pub cells: Vec<GridIndex>,
    /// World positions of the cell centres, metres.
    pub points: Vec<Point3<f64>>,
    /// Obstacle density `d_obs ∈ [0, 1]` at each node, on the searched grid.
    pub d_obs: Vec<f64>,
    /// Cost of the path as the search charged it: its length in metres, plus the Density-A*
    /// penalties when they are charged on edges.
    pub cost: f64,
    /// Length of the polyline through the points, metres.
    pub length_m: f64,
    /// Search counters.
    pub stats: SearchStats,
}

impl PlannedPath {
    /// The paper's `N × 4` output (§2.1): one `(x, y, z, d_obs)` row per node.
    pub fn rows(&self) -> Vec<[f64; 4]> {
        rows(&self.points, &self.d_obs)
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether the path has no nodes (only a default-constructed path).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    pub(crate) fn clear(&mut self) {
        self.cells.clear();
        self.points.clear();
        self.d_obs.clear();
        self.cost = 0.0;
        self.length_m = 0.0;
        self.stats = SearchStats::default();
    }
}

/// One `(x, y, z, d_obs)` row per point: the paper's `N × 4` form, for searched paths and
/// simplified waypoints alike.
pub(crate) fn rows(points: &[Point3<f64>], d_obs: &[f64]) -> Vec<[f64; 4]> {
    points
        .iter()
        .zip(d_obs)
        .map(|(p, &d)| [p.x, p.y, p.z, d])
        .collect()
}
