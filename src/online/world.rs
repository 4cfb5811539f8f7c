//! [`TrueWorld`]: what is really there, for the sensor and for the ground-truth metrics.

use nalgebra::{Point3, Vector3};

use crate::Result;
use crate::grid::{Aabb, Mover, ObstacleWorld, Scene, VoxelGrid};
use crate::quadsim::RayWorld;
use crate::sensing::{IndexedGrid, fan_mover_hits, first_mover_hit};

/// The true world of an exploration: the static obstacles as a voxel grid (what the sensor
/// casts through, indexed by [`IndexedGrid`]) and as boxes (for exact clearances), plus the
/// moving obstacles.
#[derive(Debug)]
pub struct TrueWorld {
    grid: VoxelGrid,
    boxes: ObstacleWorld,
    movers: Vec<Mover>,
}

impl TrueWorld {
    /// A scene voxelized at `resolution_m` (the belief map's cells); clearances are measured to
    /// the scene's boxes themselves, and its movers move.
    ///
    /// # Errors
    /// As [`Scene::voxelize`] and [`ObstacleWorld::from_boxes`].
    pub fn from_scene(scene: &Scene, resolution_m: f64) -> Result<Self> {
        Ok(Self {
            grid: scene.voxelize(resolution_m)?,
            boxes: ObstacleWorld::from_boxes(scene.obstacles())?,
            movers: scene.movers().to_vec(),
        })
    }

    /// A voxel grid of occupied cells (no movers); clearances are measured to its cells.
    ///
    /// # Errors
    /// As [`ObstacleWorld::from_grid`].
    pub fn from_grid(grid: &VoxelGrid) -> Result<Self> {
        Ok(Self {
            grid: grid.clone(),
            boxes: ObstacleWorld::from_grid(grid)?,
            movers: Vec::new(),
        })
    }

    /// The same world with `movers` added.
    #[must_use]
    pub fn with_movers(mut self, movers: Vec<Mover>) -> Self {
        self.movers.extend(movers);
        self
    }

    /// The static obstacles as cells.
    pub fn grid(&self) -> &VoxelGrid {
        &self.grid
    }

    /// The static obstacles as boxes.
    pub fn boxes(&self) -> &ObstacleWorld {
        &self.boxes
    }

    /// The moving obstacles.
    pub fn movers(&self) -> &[Mover] {
        &self.movers
    }

    /// The distance from `p` to the nearest static obstacle (infinite when there is none).
    pub fn static_distance_m(&self, p: &Point3<f64>) -> f64 {
        self.boxes
            .distance_to_nearest(p)
            .map_or(f64::INFINITY, |(d, _)| d)
    }

    /// The distance from `p` to each mover at time `t_s`.
    ///
    /// # Errors
    /// As [`Mover::aabb_at`] (a time that is not finite).
    pub fn mover_distances_m(&self, p: &Point3<f64>, t_s: f64) -> Result<Vec<f64>> {
        self.movers
            .iter()
            .map(|m| Ok(m.aabb_at(t_s)?.distance_to(p)))
            .collect()
    }

    /// The movers' boxes at `t_s`.
    ///
    /// # Errors
    /// As [`Mover::aabb_at`].
    pub fn movers_at(&self, t_s: f64) -> Result<Vec<Aabb>> {
        Ok(self
            .movers
            .iter()
            .map(|m| m.aabb_at(t_s))
            .collect::<std::result::Result<_, _>>()?)
    }
}

/// The true world as a sensor sees it: the indexed grid, then the movers where they are at the
/// scan's time.
pub(super) struct SensedTruth<'a> {
    pub index: IndexedGrid<'a>,
    pub movers: &'a [Mover],
}

impl RayWorld for SensedTruth<'_> {
    fn first_hit(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_range_m: f64,
        t_s: f64,
    ) -> Option<f64> {
        let still = self.index.first_hit(origin, direction, max_range_m);
        let moving = first_mover_hit(
            self.movers,
            t_s,
            origin,
            direction,
            still.unwrap_or(max_range_m),
        );
        moving.or(still)
    }

    fn first_hits(
        &self,
        origin: &Point3<f64>,
        directions: &[Vector3<f64>],
        max_range_m: f64,
        t_s: f64,
        hits: &mut [Option<f64>],
    ) {
        self.index.first_hits(origin, directions, max_range_m, hits);
        if self.movers.is_empty()
            || fan_mover_hits(self.movers, t_s, origin, directions, max_range_m, hits)
        {
            return;
        }
        for (direction, hit) in directions.iter().zip(hits) {
            let limit = hit.unwrap_or(max_range_m);
            if let Some(d) = first_mover_hit(self.movers, t_s, origin, direction, limit) {
                *hit = Some(d);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadsim::{Lidar, LidarConfig, SensorPose};
    use crate::sensing::OneByOne;

    #[test]
    fn fans_of_the_truth_see_what_its_rays_see_one_by_one_movers_included() {
        let bounds = Aabb::new(Point3::origin(), Point3::new(100.0, 100.0, 30.0)).expect("valid");
        let wall =
            Aabb::new(Point3::new(50.0, 20.0, 0.0), Point3::new(52.0, 80.0, 25.0)).expect("valid");
        let scene = Scene::new(bounds, vec![wall]).expect("valid scene");
        let grid = scene.voxelize(1.0).expect("fits");
        let movers = vec![
            Mover::new(
                Vector3::new(4.0, 4.0, 3.0),
                vec![[0.0, 20.0, 50.0, 10.0], [10.0, 40.0, 50.0, 10.0]],
            )
            .expect("valid mover"),
        ];
        let truth = SensedTruth {
            index: IndexedGrid::new(&grid),
            movers: &movers,
        };
        let lidar = Lidar::new(LidarConfig::default()).expect("valid");
        let pose = SensorPose::new(Point3::new(10.3, 50.2, 10.4)).with_yaw(0.2);
        let mut seen = Vec::new();
        for t_s in [0.0, 5.0] {
            let fanned = lidar.scan(&truth, &pose, t_s).expect("finite");
            let alone = lidar.scan(&OneByOne(&truth), &pose, t_s).expect("finite");
            assert_eq!(fanned.hit, alone.hit, "at {t_s} s");
            for (a, b) in fanned.ranges_m.iter().zip(&alone.ranges_m) {
                assert!((a - b).abs() < 1e-9, "{a} vs {b} at {t_s} s");
            }
            seen.push(fanned.ranges_m);
        }
        // The mover, its face 8 m ahead and then 18 m, is seen where it is.
        let ahead = (0..lidar.ray_count())
            .filter(|&r| seen[0][r] < seen[1][r] - 5.0)
            .count();
        assert!(ahead > 10, "{ahead} rays saw the mover nearer at 0 s");
    }
}
