//! Voxel grids for dastar: occupancy, scenes of box obstacles, safety zones, distance fields,
//! obstacle density and map files: `MovingAI` `.3dmap`, box scenes, and in [`formats`] OctoMap
//! trees and point clouds, all loaded through [`load_map`].
//!
//! Conventions: world frame ENU (z up), metres. Cell `(i, j, k)` covers
//! `origin + [i, i+1) × [j, j+1) × [k, k+1) · resolution`; flat index `i + nx·(j + ny·k)`.
//! Occupancy is one bit per cell.
//!
//! ```
//! use dastar_grid::{GridIndex, VoxelGrid};
//! use nalgebra::Point3;
//!
//! let mut grid = VoxelGrid::new([20, 20, 10], 1.0, Point3::origin())?;
//! grid.set(GridIndex::new(5, 5, 0), true)?;
//! assert!(grid.is_occupied(GridIndex::new(5, 5, 0)));
//! # Ok::<(), dastar_grid::GridError>(())
//! ```
#![warn(missing_docs)]

mod city;
mod density;
mod distance;
mod error;
pub mod formats;
#[cfg(feature = "geo")]
pub mod geo;
mod index;
mod inflate;
pub mod occupancy;
mod raycast;
mod scene;
mod scenefile;
mod urban;
mod voxel;
mod world;

pub use city::{CityConfig, MAX_CITY_BUILDINGS};
pub use dastar_atomic::{PendingFile, write_atomically};
pub use density::{DensityMap, OutsideCells};
pub use distance::DistanceField;
pub use error::{GridError, Result};
pub use formats::movingai::{
    MapKind, Scenario, ScenarioFile, parse_3dmap, parse_3dscen, read_3dmap, read_3dscen,
    save_3dmap, write_3dmap,
};
pub use formats::{
    AIRBORNE_HEADROOM_M, Ground, GroundSurface, LoadedMap, MapError, MapFormat, MapOptions,
    MeshFill, Units, UnknownSpace, Unobserved, UpAxis, load_map, load_map_with_report,
};
pub use index::GridIndex;
pub use raycast::{RayHit, VoxelRay};
pub use scene::{Aabb, MAX_RANDOM_MOVERS, Mover, MoverConfig, Scene};
pub use scenefile::{format_scene, parse_scene, read_scene};
pub use urban::{UrbanSceneConfig, paper_scene};
pub use voxel::window::CellBox;
pub use voxel::{MAX_CELLS, VoxelGrid, checked_cell_count};
pub use world::{
    Certificate, MAX_COORDINATE_M, MAX_OBSTACLES, ObstacleId, ObstacleWorld, TOUCH_TOLERANCE_M,
};

/// The math crate dastar is built on, re-exported so users get the same version.
pub use nalgebra;
