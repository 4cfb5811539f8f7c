//! Cells that cost extra to fly through without blocking: a penalty layer over the searched
//! grid, for example the geographical zones that allow flight under conditions.

use dastar_grid::{GridIndex, VoxelGrid};
use nalgebra::Point3;

use crate::{PlanError, Result};

/// Cells where each metre flown costs `weight_per_m` metres on top of its length.
///
/// A step of length `L` between cells `a` and `b` costs `L · (1 + w · (p(a) + p(b)) / 2)`,
/// where `p` is 1 in a penalised cell and 0 elsewhere: half the step lies in each cell. The
/// extra cost is never negative, so the planner's heuristics stay admissible and consistent,
/// and a searched path is the cheapest under this cost. With `w = 0` the layer changes nothing.
///
/// ```
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use dastar_planner::{PenaltyLayer, Planner, PlannerConfig};
/// use nalgebra::Point3;
///
/// let grid = VoxelGrid::new([20, 9, 1], 1.0, Point3::origin())?;
/// // A penalised block across the straight line from (0, 4) to (19, 4), open at both sides.
/// let mut zone = grid.empty_like();
/// for i in 8..12 {
///     for j in 2..7 {
///         zone.set(GridIndex::new(i, j, 0), true)?;
///     }
/// }
/// let (start, goal) = (GridIndex::new(0, 4, 0), GridIndex::new(19, 4, 0));
/// let mut plain = Planner::new(&grid, PlannerConfig::default())?;
/// let straight = plain.plan(start, goal)?;
/// let layer = PenaltyLayer::new(zone.clone(), 10.0)?;
/// let mut penalised = Planner::with_penalty(&grid, PlannerConfig::default(), layer)?;
/// let around = penalised.plan(start, goal)?;
/// assert!(straight.cells.iter().any(|&c| zone.is_occupied(c)));
/// assert!(around.cells.iter().all(|&c| !zone.is_occupied(c)));
/// assert!(around.length_m > straight.length_m);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct PenaltyLayer {
    cells: VoxelGrid,
    weight_per_m: f64,
}

impl PenaltyLayer {
    /// The layer whose occupied cells of `cells` are penalised by `weight_per_m`.
    ///
    /// # Errors
    /// [`PlanError::InvalidConfig`] (field `penalty_weight`) for a weight that is not a finite
    /// number ≥ 0.
    pub fn new(cells: VoxelGrid, weight_per_m: f64) -> Result<Self> {
        if !(weight_per_m.is_finite() && weight_per_m >= 0.0) {
            return Err(PlanError::InvalidConfig {
                field: "penalty_weight",
                reason: format!("must be a finite number ≥ 0, got {weight_per_m}"),
            });
        }
        Ok(Self {
            cells,
            weight_per_m,
        })
    }

    /// The penalised cells (occupied) on the grid's lattice.
    pub fn cells(&self) -> &VoxelGrid {
        &self.cells
    }

    /// The extra cost of a metre flown in a penalised cell, metres.
    pub fn weight_per_m(&self) -> f64 {
        self.weight_per_m
    }

    /// The layer grown by `radius_m` like [`VoxelGrid::inflate`]: the cells where part of a
    /// UAV of that radius would be in a penalised cell.
    ///
    /// # Errors
    /// [`PlanError::Grid`] from the inflation.
    pub fn inflate(&self, radius_m: f64) -> Result<Self> {
        Ok(Self {
            cells: self.cells.inflate(radius_m)?,
            weight_per_m: self.weight_per_m,
        })
    }

    /// Whether the world point `p` lies in a penalised cell (`false` outside the layer).
    pub fn contains_point(&self, p: Point3<f64>) -> bool {
        self.cells
            .world_to_cell(p)
            .is_ok_and(|c| self.cells.is_occupied(c))
    }

    /// The extra cost of the grid path `cells` (consecutive cells one step apart), metres: the
    /// part of [`crate::PlannedPath::cost`] the layer adds to a path searched with it.
    pub fn path_penalty_m(&self, cells: &[GridIndex]) -> f64 {
        let res = self.cells.resolution_m();
        cells
            .windows(2)
            .map(|w| {
                let axes = u32::from(w[0].i != w[1].i)
                    + u32::from(w[0].j != w[1].j)
                    + u32::from(w[0].k != w[1].k);
                let inside = [w[0], w[1]]
                    .iter()
                    .filter(|&&c| self.cells.is_occupied(c))
                    .count();
                f64::from(axes).sqrt() * res * self.weight_per_m * 0.5 * inside as f64
            })
            .sum()
    }

    /// [`PlanError::InvalidConfig`] unless the layer has the shape, resolution and origin of
    /// `grid`.
    pub(crate) fn check_fits(&self, grid: &VoxelGrid) -> Result<()> {
        let (a, b) = (&self.cells, grid);
        let res = b.resolution_m();
        let fits = a.dims() == b.dims()
            && (a.resolution_m() - res).abs() <= 1e-9 * res
            && (a.origin() - b.origin()).amax() <= 1e-9 * res;
        if fits {
            return Ok(());
        }
        Err(PlanError::InvalidConfig {
            field: "penalty",
            reason: format!(
                "the layer's {:?} cells of {} m from {:?} differ from the grid's {:?} cells of {res} m from {:?}",
                a.dims(),
                a.resolution_m(),
                a.origin().coords.as_slice(),
                b.dims(),
                b.origin().coords.as_slice()
            ),
        })
    }

    /// Whether the cell at flat index `flat` is penalised.
    #[inline]
    pub(crate) fn is_penalised_flat(&self, flat: usize) -> bool {
        self.cells.is_occupied_flat(flat)
    }
}
