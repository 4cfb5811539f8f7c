//! A planner that follows a changing map: [`LivePlanner`] keeps the raw occupancy, its safety
//! zone and the planner's layers in step as cells are set and cleared, at the cost of the
//! change, and always equal to building everything anew on the current map (docs/design.md,
//! decision 19).
//!
//! An update names a box of raw cells and their new occupancy (a patch). Then:
//!
//! 1. the box shrinks to the cells that really changed ([`VoxelGrid::changed_box`]);
//! 2. the safety zone of that box grown by the inflation reach is recomputed from the raw cells
//!    one more reach around it ([`VoxelGrid::inflate`] of the crop: a cell's zone depends only
//!    on raw cells within the reach, so a cleared cell frees exactly the cells no other obstacle
//!    covers);
//! 3. the planner takes the new safety zone as a patch of its own grid ([`Planner::update`]):
//!    the free-space components of the rows crossing the change are relabelled with canonical
//!    labels, and the jump point layouts of the lines around it are rewritten;
//! 4. a kept [`DensityMap`] is recounted in the changed box grown by one cell.
//!
//! Every step reads and writes boxes the size of the change (plus the zone's reach); the only
//! work that can reach further is the components' search where a change may have split a
//! component, which ends when the pieces meet or the smaller one is exhausted.

use dastar_grid::occupancy::OccupancyMap;
use dastar_grid::{CellBox, DensityMap, GridIndex, OutsideCells, UnknownSpace, VoxelGrid};

use crate::{PlanError, PlannedPath, Planner, PlannerConfig, Result};

/// A planner on a raw occupancy grid with a safety zone, updated in place as the map changes.
///
/// ```
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use dastar_planner::{LivePlanner, Planner, PlannerConfig};
/// use nalgebra::Point3;
///
/// let raw = VoxelGrid::new([30, 20, 5], 1.0, Point3::origin())?;
/// let mut live = LivePlanner::new(&raw, 1.0, PlannerConfig::default())?;
/// // A wall appears at x = 15, leaving a gap at the far side.
/// let wall: Vec<_> = (0..16).flat_map(|j| (0..5).map(move |k| (GridIndex::new(15, j, k), true))).collect();
/// live.update_cells(&wall)?;
/// let path = live.plan(GridIndex::new(2, 2, 2), GridIndex::new(28, 2, 2))?;
/// // The same cost as a planner built from scratch on the inflated new map.
/// let fresh = Planner::new(&live.raw().inflate(1.0)?, PlannerConfig::default())?
///     .plan(GridIndex::new(2, 2, 2), GridIndex::new(28, 2, 2))?;
/// approx::assert_relative_eq!(path.cost, fresh.cost, max_relative = 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct LivePlanner {
    raw: VoxelGrid,
    radius_m: f64,
    /// Cells the safety zone reaches from an occupied cell along an axis.
    reach: u32,
    planner: Planner,
    density: Option<DensityMap>,
}

impl LivePlanner {
    /// Inflates `raw` by `radius_m` and builds the planner on it.
    ///
    /// # Errors
    /// [`PlanError::Grid`] for a bad radius, then as [`Planner::new`].
    pub fn new(raw: &VoxelGrid, radius_m: f64, config: PlannerConfig) -> Result<Self> {
        let reach = raw.inflation_reach(radius_m)?;
        let planner = Planner::new(&raw.inflate(radius_m)?, config)?;
        Ok(Self {
            raw: raw.clone(),
            radius_m,
            reach,
            planner,
            density: None,
        })
    }

    /// The raw occupancy (no safety zone).
    pub fn raw(&self) -> &VoxelGrid {
        &self.raw
    }

    /// The safety zone's radius, metres.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// The planner, on the inflated grid ([`Planner::grid`]).
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// The planner, for queries ([`Planner::plan`], [`Planner::plan_many`], …).
    pub fn planner_mut(&mut self) -> &mut Planner {
        &mut self.planner
    }

    /// Plans on the current map, as [`Planner::plan`].
    ///
    /// # Errors
    /// As [`Planner::plan`].
    pub fn plan(&mut self, start: GridIndex, goal: GridIndex) -> Result<PlannedPath> {
        self.planner.plan(start, goal)
    }

    /// Keeps the density map of the inflated grid (neighbours outside the map counted as
    /// `outside` says) in step with later updates, computing it now.
    pub fn keep_density(&mut self, outside: OutsideCells) -> &DensityMap {
        self.density
            .insert(self.planner.grid().density_map(outside))
    }

    /// The kept density map, if [`LivePlanner::keep_density`] asked for one.
    pub fn density(&self) -> Option<&DensityMap> {
        self.density.as_ref()
    }

    /// Lays `patch`, the new raw occupancy of the box of cells from `first`, on the map, and
    /// brings every layer in step. Returns the box of the planner's (inflated) grid that
    /// changed, or `None` when nothing did.
    ///
    /// # Errors
    /// [`PlanError::PatchMismatch`] when the patch's resolution or origin does not fit the map
    /// at `first`, [`PlanError::Grid`] when it reaches past the map.
    pub fn update(&mut self, first: GridIndex, patch: &VoxelGrid) -> Result<Option<CellBox>> {
        crate::planner::check_patch(&self.raw, first, patch)?;
        let Some(changed) = self.raw.changed_box(first, patch)? else {
            return Ok(None);
        };
        let (f, c) = (first.to_array(), changed.first.to_array());
        self.raw.copy_box_from(
            patch,
            GridIndex::from([0, 1, 2].map(|a| c[a] - f[a])),
            changed,
        )?;
        let dims = self.raw.dims();
        let zone = changed.grown(self.reach, dims);
        let source = zone.grown(self.reach, dims);
        let inflated = self.raw.crop(source)?.inflate(self.radius_m)?;
        let (z, s) = (zone.first.to_array(), source.first.to_array());
        let zone_patch = inflated.crop(CellBox::new(
            GridIndex::from([0, 1, 2].map(|a| z[a] - s[a])),
            zone.dims,
        ))?;
        let planned = self.planner.update(zone.first, &zone_patch)?;
        if let (Some(density), Some(bx)) = (&mut self.density, planned) {
            density.update_box(self.planner.grid(), bx.grown(1, dims))?;
        }
        Ok(planned)
    }

    /// Sets (`true`) or clears (`false`) raw cells, then brings every layer in step as
    /// [`LivePlanner::update`] does for the box around them. Later entries win over earlier
    /// ones for the same cell.
    ///
    /// # Errors
    /// [`PlanError::Grid`] naming a cell outside the map (nothing is changed then).
    pub fn update_cells(&mut self, cells: &[(GridIndex, bool)]) -> Result<Option<CellBox>> {
        let mut bx = CellBox::new(GridIndex::new(0, 0, 0), [0, 0, 0]);
        for &(cell, _) in cells {
            self.raw.check_cell(cell)?;
            bx = bx.union(&CellBox::new(cell, [1, 1, 1]));
        }
        if bx.is_empty() {
            return Ok(None);
        }
        let mut patch = self.raw.crop(bx)?;
        for &(cell, occupied) in cells {
            let local = GridIndex::new(
                cell.i - bx.first.i,
                cell.j - bx.first.j,
                cell.k - bx.first.k,
            );
            patch.set(local, occupied)?;
        }
        self.update(bx.first, &patch)
    }

    /// Brings the map in step with the box `bx` of an occupancy map of the same cells (the box
    /// a scan touched, say), unknown cells taken as `unknown` says.
    ///
    /// # Errors
    /// [`PlanError::PatchMismatch`] when the occupancy map's cells are not this map's, then as
    /// [`LivePlanner::update`].
    pub fn update_from_map(
        &mut self,
        map: &OccupancyMap,
        unknown: UnknownSpace,
        bx: CellBox,
    ) -> Result<Option<CellBox>> {
        if map.dims() != self.raw.dims() {
            return Err(PlanError::PatchMismatch {
                first: bx.first,
                resolution_m: self.raw.resolution_m(),
                patch_resolution_m: map.resolution_m(),
                expected_origin: self.raw.origin().coords.into(),
                patch_origin: map.origin().coords.into(),
            });
        }
        let patch = map.to_voxel_grid_in(bx.first, bx.dims, unknown)?;
        self.update(bx.first, &patch)
    }
}

#[cfg(test)]
mod tests;
