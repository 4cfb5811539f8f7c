//! Terrain into the voxel grid, and the height rules above it.

mod ground;
mod lattice;
mod mark;
#[cfg(test)]
mod tests;

use super::{Dem, GeoError, GeoFrame, Result};
use crate::VoxelGrid;
use ground::GroundPass;
use mark::Levels;

/// Cells closer than this to a boundary (relative to the resolution) are taken to lie on it,
/// as in the other rasterisers.
const BOUNDARY_TOLERANCE: f64 = 1e-9;

/// Height rules above the terrain: a ceiling and a floor measured vertically above the ground
/// (the DEM surface), both blocked cells in the grid so every planner and certificate keeps them.
///
/// The vertical height above the ground directly below is never less than the distance to the
/// closest point of the surface, so a ceiling on it is a ceiling "from the closest point of the
/// surface of the earth" too (Regulation (EU) 2019/947, Art. 4).
#[derive(Clone, Debug, PartialEq)]
pub struct AltitudeRules {
    /// The highest height above the ground, metres. Default `None` (no ceiling); 120 in
    /// [`AltitudeRules::eu`] (Regulation (EU) 2019/947, Art. 4); 400 ft = 121.92 m in
    /// [`AltitudeRules::us`] (14 CFR 107.51).
    pub max_agl_m: Option<f64>,
    /// The lowest height above the ground away from take-off and landing, metres. Default `None`.
    pub min_agl_m: Option<f64>,
    /// Take-off and landing points, local `(x, y)` metres: the floor does not apply within
    /// [`Self::exempt_radius_m`] of them.
    pub exempt_xy_m: Vec<[f64; 2]>,
    /// Radius around each take-off or landing point where the floor is lifted, metres.
    /// Default 20.
    pub exempt_radius_m: f64,
}

impl Default for AltitudeRules {
    fn default() -> Self {
        Self {
            max_agl_m: None,
            min_agl_m: None,
            exempt_xy_m: Vec::new(),
            exempt_radius_m: 20.0,
        }
    }
}

impl AltitudeRules {
    /// The EU open category's ceiling: 120 m above the ground.
    pub fn eu() -> Self {
        Self {
            max_agl_m: Some(120.0),
            ..Self::default()
        }
    }

    /// The US Part 107 ceiling: 400 ft (121.92 m) above the ground.
    pub fn us() -> Self {
        Self {
            max_agl_m: Some(121.92),
            ..Self::default()
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`GeoError::InvalidSetting`] for a ceiling that is not positive and finite, a floor that
    /// is negative or not finite or not below the ceiling, a negative exemption radius, or a
    /// non-finite exemption point.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(GeoError::InvalidSetting {
                name,
                value,
                reason,
            })
        };
        if let Some(m) = self.max_agl_m
            && !(m.is_finite() && m > 0.0)
        {
            return bad("max_agl_m", m, "must be positive and finite");
        }
        if let Some(m) = self.min_agl_m {
            if !(m.is_finite() && m >= 0.0) {
                return bad("min_agl_m", m, "must be zero or more and finite");
            }
            if self.max_agl_m.is_some_and(|top| m >= top) {
                return bad("min_agl_m", m, "must be below max_agl_m");
            }
        }
        if !(self.exempt_radius_m.is_finite() && self.exempt_radius_m >= 0.0) {
            return bad(
                "exempt_radius_m",
                self.exempt_radius_m,
                "must be zero or more and finite",
            );
        }
        if let Some(p) = self
            .exempt_xy_m
            .iter()
            .find(|p| !p.iter().all(|v| v.is_finite()))
        {
            return bad("exempt_xy_m", p[0], "points must be finite");
        }
        Ok(())
    }
}

/// What [`add_terrain`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TerrainReport {
    /// The lowest ground over the grid's columns, local `z` metres (to within 10⁻¹¹ of the
    /// heights' size: evaluated, as the cells are not).
    pub ground_min_m: f64,
    /// The highest ground over the grid's columns, local `z` metres (as `ground_min_m`).
    pub ground_max_m: f64,
    /// Cells at or below the ground.
    pub ground_cells: u64,
    /// Cells blocked by the floor ([`AltitudeRules::min_agl_m`]) above the ground.
    pub floor_cells: u64,
    /// Cells blocked by the ceiling ([`AltitudeRules::max_agl_m`]).
    pub ceiling_cells: u64,
    /// The largest error of the interpolated corner positions, DEM pixels (already added to every
    /// cell's footprint).
    pub lattice_error_px: f64,
}

/// The local `z` of the ground at local `(x, y)`: the DEM height there minus the frame's
/// altitude.
///
/// # Errors
/// As [`GeoFrame::to_lonlat`] and [`Dem::height_at_lonlat`].
pub fn ground_z(frame: &GeoFrame, dem: &Dem, x_m: f64, y_m: f64) -> Result<f64> {
    let [lon, lat] = frame.to_lonlat(x_m, y_m)?;
    Ok(dem.height_at_lonlat(lon, lat)? - frame.alt_m())
}

/// Builds the ground of `dem` into `grid` (whose coordinates are `frame`'s local metres), and
/// the height rules above it, as occupied cells.
///
/// Conservative (`docs/design.md`, decision 15): over each cell's square the ground's lowest and
/// highest heights are found exactly on the DEM's bilinear surface ([`Dem`]), and
/// - a cell is ground if any part of it is below the highest ground of its square;
/// - with a ceiling, a cell is blocked if its top is above the lowest ground of its square plus
///   `max_agl_m`;
/// - with a floor, a cell is blocked if its bottom is below the highest ground plus `min_agl_m`,
///   unless its square comes within `exempt_radius_m` of a take-off or landing point.
///
/// So no point of a free cell lies below the ground, above the ceiling or below the floor. Cells
/// already occupied stay occupied. On an error the grid is left as it was.
///
/// ```
/// use dastar_grid::geo::{AltitudeRules, Dem, DemCrs, GeoFrame, add_terrain};
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use nalgebra::Point3;
///
/// // A 2 × 2-pixel DEM in UTM 32N, 100 m pixels, a 10 m slope rising east.
/// let dem = Dem::from_heights(2, 2, vec![500.0, 510.0, 500.0, 510.0],
///     DemCrs::Utm { zone: 32, north: true }, [464_000.0, 5_250_100.0], [100.0, 100.0], true)?;
/// let [lon, lat] = [8.523_538_7, 47.402_913_1]; // (464 050, 5 250 050) m in UTM 32N
/// let frame = GeoFrame::new(lon, lat, 480.0)?;
/// let mut grid = VoxelGrid::new([20, 20, 60], 1.0, Point3::new(-10.0, -10.0, 0.0))?;
/// let rules = AltitudeRules { max_agl_m: Some(30.0), ..AltitudeRules::default() };
/// let report = add_terrain(&mut grid, &frame, &dem, &rules)?;
/// assert!(report.ground_min_m > 20.0 && report.ground_max_m < 30.0);
/// assert!(grid.is_occupied(GridIndex::new(10, 10, 0)), "below the ground");
/// assert!(!grid.is_occupied(GridIndex::new(10, 10, 40)), "between ground and ceiling");
/// assert!(grid.is_occupied(GridIndex::new(10, 10, 59)), "above the ceiling");
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
///
/// # Errors
/// [`AltitudeRules::validate`]'s errors; [`GeoError::OutsideDem`] when a cell's square reaches
/// beyond the DEM; [`GeoError::Void`] when it needs a void; [`GeoError::TooFarFromOrigin`] for a
/// grid beyond the projection's reach.
pub fn add_terrain(
    grid: &mut VoxelGrid,
    frame: &GeoFrame,
    dem: &Dem,
    rules: &AltitudeRules,
) -> Result<TerrainReport> {
    rules.validate()?;
    let pass = GroundPass::new(grid, frame, dem)?;
    if !pass.cannot_fail() {
        // Any error is found before a cell is marked, so a failed build leaves the grid as it was.
        pass.check()?;
    }
    let mut report = mark::build(grid, &pass, &Levels::new(grid, rules))?;
    report.lattice_error_px = pass.lattice_error_px();
    Ok(report)
}

/// The lowest and highest ground, local `z` metres, over the square of every column of a grid,
/// found as [`add_terrain`] finds them.
pub(super) struct ColumnGround {
    /// `[lowest, highest]` per column, row-major (`j * nx + i`).
    pub ranges: Vec<[f64; 2]>,
}

/// The ground under every column of `grid`: each column's square is projected through its four
/// corners into DEM pixels, widened by the projection's interpolation error, and the bilinear
/// surface's exact range over that box is taken.
///
/// # Errors
/// As [`add_terrain`].
pub(super) fn column_ground(grid: &VoxelGrid, frame: &GeoFrame, dem: &Dem) -> Result<ColumnGround> {
    Ok(ColumnGround {
        ranges: GroundPass::new(grid, frame, dem)?.all()?,
    })
}
