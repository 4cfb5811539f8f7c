//! The ground under point clouds and meshes: what [`Ground`] and [`Unobserved`] fill, and the
//! check that a start or goal is not inside it.
//!
//! A scanner sees surfaces, not what is under them: left as it is, an airborne tile is free
//! below its ground returns and a path between two low corners is "found" underground. Filling
//! each column below its lowest occupied cell makes the ground solid.

use nalgebra::Point3;

use super::{Ground, MapError, Unobserved};
use crate::VoxelGrid;

/// A column with no filled cell.
const NONE: u32 = u32::MAX;

/// The filled ground of a loaded map: per column, the highest filled cell.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundSurface {
    nx: u32,
    ny: u32,
    origin: Point3<f64>,
    resolution_m: f64,
    /// Per column `i + nx·j`, the highest filled layer (the surface cell included), or
    /// [`NONE`].
    top: Vec<u32>,
}

impl GroundSurface {
    /// The height of the top of the filled ground in the column holding `(x, y)`, metres:
    /// `None` outside the grid or where the column has none.
    pub fn top_z_m(&self, x: f64, y: f64) -> Option<f64> {
        let i = ((x - self.origin.x) / self.resolution_m).floor();
        let j = ((y - self.origin.y) / self.resolution_m).floor();
        if !(i >= 0.0 && j >= 0.0 && i < f64::from(self.nx) && j < f64::from(self.ny)) {
            return None;
        }
        let top = self.top[i as usize + self.nx as usize * j as usize];
        (top != NONE).then(|| self.origin.z + f64::from(top + 1) * self.resolution_m)
    }

    /// Refuses a point (the path's `which` end, "start" or "goal") inside the filled ground.
    ///
    /// # Errors
    /// [`MapError::BelowGround`] with the point and the ground's top there.
    pub fn refuse_below(&self, which: &'static str, p: Point3<f64>) -> Result<(), MapError> {
        match self.top_z_m(p.x, p.y) {
            Some(ground_z) if p.z < ground_z => Err(MapError::BelowGround {
                which,
                x: p.x,
                y: p.y,
                z: p.z,
                ground_z,
            }),
            _ => Ok(()),
        }
    }

    /// Columns with filled ground.
    pub fn filled_columns(&self) -> usize {
        self.top.iter().filter(|&&t| t != NONE).count()
    }
}

/// Fills `grid` under `ground` (resolved: never [`Ground::Auto`]); `None` for [`Ground::None`].
pub(crate) fn fill_ground(
    grid: &mut VoxelGrid,
    ground: Ground,
    unobserved: Unobserved,
) -> Option<GroundSurface> {
    let [nx, ny, nz] = grid.dims();
    let layer = nx as usize * ny as usize;
    let mut top = vec![NONE; layer];
    match ground {
        Ground::None | Ground::Auto => return None,
        Ground::Lowest => {
            // Flat order is layer after layer, so a column's first occupied cell is its lowest.
            for flat in grid.occupied_flat() {
                let column = flat % layer;
                if top[column] == NONE {
                    top[column] = (flat / layer) as u32;
                }
            }
            for (column, t) in top.iter_mut().enumerate() {
                if *t == NONE {
                    if unobserved == Unobserved::Occupied {
                        *t = nz - 1;
                        for k in 0..nz as usize {
                            grid.set_flat(column + layer * k, true);
                        }
                    }
                    continue;
                }
                for k in 0..*t as usize {
                    grid.set_flat(column + layer * k, true);
                }
            }
        }
        Ground::BelowZ(z) => {
            // Layers whose bottom lies below z: the cell reaches under the ground.
            let layers = ((z - grid.origin().z) / grid.resolution_m())
                .ceil()
                .clamp(0.0, f64::from(nz)) as u32;
            if layers == 0 {
                return None;
            }
            grid.fill_flat_range(0, layer * layers as usize, true);
            top.fill(layers - 1);
        }
    }
    Some(GroundSurface {
        nx,
        ny,
        origin: grid.origin(),
        resolution_m: grid.resolution_m(),
        top,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridIndex;

    fn columns() -> VoxelGrid {
        let mut grid = VoxelGrid::new([3, 1, 5], 1.0, Point3::new(0.0, 0.0, -2.0)).unwrap();
        grid.set(GridIndex::new(0, 0, 3), true).unwrap();
        grid.set(GridIndex::new(0, 0, 4), true).unwrap();
        grid.set(GridIndex::new(1, 0, 0), true).unwrap();
        grid
    }

    #[test]
    fn lowest_fills_each_column_below_its_lowest_cell() {
        let mut grid = columns();
        let ground = fill_ground(&mut grid, Ground::Lowest, Unobserved::Free).unwrap();
        let column = |i| {
            (0..5)
                .map(|k| grid.is_occupied(GridIndex::new(i, 0, k)))
                .collect::<Vec<_>>()
        };
        assert_eq!(column(0), [true; 5]);
        assert_eq!(column(1), [true, false, false, false, false]);
        assert_eq!(column(2), [false; 5]);
        assert_eq!(ground.top_z_m(0.5, 0.5), Some(2.0));
        assert_eq!(ground.top_z_m(1.5, 0.5), Some(-1.0));
        assert_eq!(ground.top_z_m(2.5, 0.5), None);
        assert_eq!(ground.top_z_m(3.5, 0.5), None);
        let err = ground
            .refuse_below("start", Point3::new(0.5, 0.5, 1.9))
            .unwrap_err();
        assert!(err.to_string().contains("start"), "{err}");
        ground
            .refuse_below("goal", Point3::new(1.5, 0.5, -0.5))
            .unwrap();
        let mut blocked = columns();
        fill_ground(&mut blocked, Ground::Lowest, Unobserved::Occupied).unwrap();
        assert_eq!(blocked.occupied_count(), 5 + 1 + 5);
    }

    #[test]
    fn below_z_fills_whole_layers() {
        let mut grid = columns();
        let ground = fill_ground(&mut grid, Ground::BelowZ(-0.5), Unobserved::Free).unwrap();
        // Layers from -2 and -1 m reach below -0.5 m.
        assert_eq!(grid.occupied_count(), 6 + 2);
        assert_eq!(ground.filled_columns(), 3);
        assert!(fill_ground(&mut columns(), Ground::BelowZ(-7.0), Unobserved::Free).is_none());
        assert!(fill_ground(&mut columns(), Ground::None, Unobserved::Occupied).is_none());
    }
}
