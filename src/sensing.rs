//! The true world a simulated sensor sees: voxel grids and box scenes as a
//! [`RayWorld`].
//!
//! The sensors live in [`quadsim::sensor`](crate::quadsim::sensor), which knows nothing of
//! grids; [`SensedWorld`] wires them to the grid crate's maps:
//!
//! - a [`VoxelGrid`] through [`VoxelGrid::cast_ray`]: the first occupied cell along the ray, at
//!   the point where the ray enters it. A ray that starts outside the grid or leaves it is
//!   clipped to it; space outside the grid is empty. [`IndexedGrid`] finds the same cells
//!   faster: the rays of a level sensor's azimuth (one vertical fan) walk the grid's columns
//!   together and read only the columns whose occupied span they pass through; other rays cross
//!   the 8 × 8 × 8 blocks with no occupied cell in one step each. Build it once per grid and scan
//!   it many times.
//! - a [`Scene`], an [`ObstacleWorld`] or a slice of [`Aabb`]s through [`first_box_hit`], an
//!   exact ray–box (slab) test against every box, closed boxes, so a ray grazing a face or an
//!   edge hits it. The scene's bounds do not clip rays; its obstacles are the world. Their
//!   movers are seen where they are at the scan's time ([`first_mover_hit`]); a grid is a
//!   snapshot and has none. A level sensor's azimuth (one vertical fan) tests only the boxes
//!   whose footprint its half-line crosses, nearest first, and gets the same ranges.
//!
//! A sensor inside an obstacle (an occupied cell, or a box) sees it at range 0.
//!
//! ```
//! use dastar::grid::{Aabb, Scene};
//! use dastar::nalgebra::Point3;
//! use dastar::quadsim::{Lidar, LidarConfig, SensorPose};
//! use dastar::sensing::SensedWorld;
//!
//! let wall = Aabb::new(Point3::new(10.0, -50.0, 0.0), Point3::new(11.0, 50.0, 20.0))?;
//! let scene = Scene::new(Aabb::new(Point3::origin(), Point3::new(20.0, 20.0, 20.0))?, vec![wall])?;
//! let lidar = Lidar::new(LidarConfig::default())?;
//! let pose = SensorPose::new(Point3::new(4.0, 0.0, 5.0));
//! let from_boxes = lidar.scan(&SensedWorld::from(&scene), &pose, 0.0)?;
//! // Beam 7 (of 16, −1° elevation), azimuth 0, meets the wall's face 6 m ahead.
//! let ray = 7 * 1024;
//! assert!((from_boxes.ranges_m[ray] - 6.0 / 1f64.to_radians().cos()).abs() < 1e-9);
//!
//! // The voxelised scene gives the same ranges where the wall's face lies on a cell face.
//! let grid = scene.voxelize(1.0)?;
//! let from_cells = lidar.scan(&SensedWorld::from(&grid), &pose, 0.0)?;
//! assert!((from_cells.ranges_m[ray] - from_boxes.ranges_m[ray]).abs() < 1e-9);
//! # Ok::<(), dastar::Error>(())
//! ```

mod blocks;
mod box_fan;
mod columns;
mod fan;

use nalgebra::{Point3, Vector3};

pub use blocks::{IndexedGrid, ScanIndex};
pub(crate) use box_fan::fan_mover_hits;

use crate::grid::{Aabb, Mover, ObstacleWorld, Scene, VoxelGrid};
use crate::quadsim::RayWorld;

/// A map a sensor can scan: a voxel grid or boxes (see the [module docs](self)).
#[derive(Clone, Copy, Debug)]
pub enum SensedWorld<'a> {
    /// Occupied cells.
    Grid(&'a VoxelGrid),
    /// A scene's obstacles.
    Scene(&'a Scene),
    /// An obstacle world's boxes.
    Obstacles(&'a ObstacleWorld),
    /// Any boxes.
    Boxes(&'a [Aabb]),
}

impl<'a> From<&'a VoxelGrid> for SensedWorld<'a> {
    fn from(grid: &'a VoxelGrid) -> Self {
        Self::Grid(grid)
    }
}

impl<'a> From<&'a Scene> for SensedWorld<'a> {
    fn from(scene: &'a Scene) -> Self {
        Self::Scene(scene)
    }
}

impl<'a> From<&'a ObstacleWorld> for SensedWorld<'a> {
    fn from(world: &'a ObstacleWorld) -> Self {
        Self::Obstacles(world)
    }
}

impl<'a> From<&'a [Aabb]> for SensedWorld<'a> {
    fn from(boxes: &'a [Aabb]) -> Self {
        Self::Boxes(boxes)
    }
}

impl RayWorld for SensedWorld<'_> {
    fn first_hit(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_range_m: f64,
        t_s: f64,
    ) -> Option<f64> {
        let boxes_and_movers = |boxes: &[Aabb], movers: &[Mover]| {
            let still = first_box_hit(boxes, origin, direction, max_range_m);
            let moving =
                first_mover_hit(movers, t_s, origin, direction, still.unwrap_or(max_range_m));
            moving.or(still)
        };
        match self {
            Self::Grid(grid) => first_cell_hit(grid, origin, direction, max_range_m),
            Self::Scene(scene) => boxes_and_movers(scene.obstacles(), scene.movers()),
            Self::Obstacles(world) => boxes_and_movers(world.boxes(), world.movers()),
            Self::Boxes(boxes) => first_box_hit(boxes, origin, direction, max_range_m),
        }
    }

    fn first_hits(
        &self,
        origin: &Point3<f64>,
        directions: &[Vector3<f64>],
        max_range_m: f64,
        t_s: f64,
        hits: &mut [Option<f64>],
    ) {
        let fan = |boxes: &[Aabb], movers: &[Mover], hits: &mut [Option<f64>]| {
            box_fan::fan_hits(boxes, movers, t_s, origin, directions, max_range_m, hits)
        };
        let fanned = match self {
            // A grid's cells are cast ray by ray here (`IndexedGrid` walks them as fans).
            Self::Grid(_) => false,
            Self::Scene(scene) => fan(scene.obstacles(), scene.movers(), hits),
            Self::Obstacles(world) => fan(world.boxes(), world.movers(), hits),
            Self::Boxes(boxes) => fan(boxes, &[], hits),
        };
        if !fanned {
            for (direction, hit) in directions.iter().zip(hits) {
                *hit = self.first_hit(origin, direction, max_range_m, t_s);
            }
        }
    }
}

/// The distance along the ray to the first of `movers` where each is at time `t_s`, within
/// `max_range_m`; `None` if none is met (or `t_s` is not finite, so no mover has a place).
pub fn first_mover_hit(
    movers: &[Mover],
    t_s: f64,
    origin: &Point3<f64>,
    direction: &Vector3<f64>,
    max_range_m: f64,
) -> Option<f64> {
    let mut nearest: Option<f64> = None;
    for m in movers {
        let Ok(b) = m.aabb_at(t_s) else { continue };
        if let Some(t) = ray_box_entry(&b, origin, direction, nearest.unwrap_or(max_range_m)) {
            nearest = Some(t);
        }
    }
    nearest
}

/// The distance along the ray from `origin` in the unit direction `direction` to the first
/// occupied cell of `grid` within `max_range_m`; `None` if there is none, or if the ray cannot be
/// traversed (its ends overflow the grid's cell units, or it has no length).
pub fn first_cell_hit(
    grid: &VoxelGrid,
    origin: &Point3<f64>,
    direction: &Vector3<f64>,
    max_range_m: f64,
) -> Option<f64> {
    let end = origin + direction * max_range_m;
    let hit = grid.cast_ray(*origin, end).ok().flatten()?;
    Some(hit.distance_m.min(max_range_m))
}

/// The distance along the ray from `origin` in the unit direction `direction` to the nearest of
/// `boxes` within `max_range_m`, or `None`. Boxes are closed; one holding `origin` is at 0.
pub fn first_box_hit(
    boxes: &[Aabb],
    origin: &Point3<f64>,
    direction: &Vector3<f64>,
    max_range_m: f64,
) -> Option<f64> {
    let mut nearest: Option<f64> = None;
    for b in boxes {
        let limit = nearest.unwrap_or(max_range_m);
        if let Some(t) = ray_box_entry(b, origin, direction, limit) {
            nearest = Some(t);
        }
    }
    nearest
}

/// Where the ray `origin + t·direction`, `t ∈ [0, max_t]`, first meets the closed box `b`: the
/// slab test (Kay & Kajiya 1986), with the slab distances divided rather than multiplied by a
/// reciprocal so each is correctly rounded.
pub fn ray_box_entry(
    b: &Aabb,
    origin: &Point3<f64>,
    direction: &Vector3<f64>,
    max_t: f64,
) -> Option<f64> {
    let (mut enter, mut exit) = (0.0f64, max_t);
    for a in 0..3 {
        let (o, d) = (origin[a], direction[a]);
        let (lo, hi) = (b.min[a], b.max[a]);
        if d == 0.0 {
            // Parallel to the slab: inside it for every t, or never.
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let (t_lo, t_hi) = ((lo - o) / d, (hi - o) / d);
        let (near, far) = if d > 0.0 { (t_lo, t_hi) } else { (t_hi, t_lo) };
        enter = enter.max(near);
        exit = exit.min(far);
        if enter > exit {
            return None;
        }
    }
    Some(enter)
}

/// A world cast ray by ray through its `first_hit` alone: the answer its fans must give.
#[cfg(test)]
pub(crate) struct OneByOne<'a, W: ?Sized>(pub &'a W);

#[cfg(test)]
impl<W: RayWorld + ?Sized> RayWorld for OneByOne<'_, W> {
    fn first_hit(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_range_m: f64,
        t_s: f64,
    ) -> Option<f64> {
        self.0.first_hit(origin, direction, max_range_m, t_s)
    }
}

#[cfg(test)]
mod tests;
