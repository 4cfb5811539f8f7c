//! The obstacle world used to certify geometry: axis-aligned boxes in a bounding-volume
//! hierarchy (parry), swept-sphere certification of sampled curves, point clearance queries.
//!
//! parry 0.31 is built on glam, not nalgebra: this module is the one place where dastar converts
//! between the two (`nalgebra::Point3<f64>` in the API, `parry3d_f64::math::Vector` inside).

use nalgebra::Point3;
use parry3d_f64::bounding_volume::Aabb as ParryAabb;
use parry3d_f64::math::Vector;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::shape::Cuboid;

use crate::{Aabb, GridError, Mover, Result, Scene, VoxelGrid};

mod box_math;
mod moving;
mod query;

pub use moving::ObstacleId;

/// Distance, metres, under which the swept sphere counts as touching an obstacle: a sphere whose
/// surface comes within this of a box is a collision, so rounding can never turn a touch into a
/// certificate.
pub const TOUCH_TOLERANCE_M: f64 = 1e-9;

/// The most boxes an [`ObstacleWorld`] holds: parry's hierarchy indexes its leaves with `u32`.
pub const MAX_OBSTACLES: usize = u32::MAX as usize;

/// The largest magnitude, in metres, of a box coordinate, a certified sample's coordinate and a
/// sweep radius (10⁹ km). The swept-sphere query squares distances, which overflow past about
/// 1e154 m, and parry's GJK panics on such values (a sweep radius of 1e155 m makes it panic).
pub const MAX_COORDINATE_M: f64 = 1e12;

/// `Err(CoordinateOutOfRange)` naming `what` for the first value beyond [`MAX_COORDINATE_M`].
fn within_range<'a>(
    what: impl Fn() -> String,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<()> {
    match values.into_iter().find(|v| v.abs() > MAX_COORDINATE_M) {
        Some(&value) => Err(GridError::CoordinateOutOfRange {
            what: what(),
            value,
            max: MAX_COORDINATE_M,
        }),
        None => Ok(()),
    }
}

/// Axis-aligned box obstacles in a bounding-volume hierarchy, for certifying that a sampled curve
/// swept by a sphere (the UAV and its safety radius) touches none of them.
///
/// Boxes are solid and closed (faces included). They come from a list of boxes
/// ([`ObstacleWorld::from_boxes`]), a scene ([`ObstacleWorld::from_scene`]) or the occupied cells
/// of a voxel grid merged into few boxes ([`ObstacleWorld::from_grid`]). Box indices (as
/// reported by [`Certificate`] and [`ObstacleWorld::distance_to_nearest`]) are positions in
/// [`ObstacleWorld::boxes`].
///
/// ```
/// use dastar_grid::{Aabb, Certificate, ObstacleWorld};
/// use nalgebra::Point3;
///
/// // One building, 4 ≤ x ≤ 6, −1 ≤ y ≤ 1, 0 ≤ z ≤ 10.
/// let building = Aabb::new(Point3::new(4.0, -1.0, 0.0), Point3::new(6.0, 1.0, 10.0))?;
/// let world = ObstacleWorld::from_boxes(&[building])?;
///
/// // Flying straight through it with a 0.5 m sphere: the first contact is at x = 3.5.
/// let through = [Point3::new(0.0, 0.0, 5.0), Point3::new(10.0, 0.0, 5.0)];
/// match world.certify(&through, 0.5)? {
///     Certificate::Collision { segment_index, parameter, obstacle, .. } => {
///         assert_eq!((segment_index, obstacle), (0, 0));
///         approx::assert_relative_eq!(parameter, 0.35, epsilon = 1e-9);
///     }
///     Certificate::Clear { .. } => panic!("a line through the building was certified"),
/// }
///
/// // Passing 2 m beside it is clear; the clearance is the raw distance to the box.
/// let beside = [Point3::new(0.0, 3.0, 5.0), Point3::new(5.0, 3.0, 5.0)];
/// let certificate = world.certify(&beside, 0.5)?;
/// assert!(certificate.is_clear());
/// approx::assert_relative_eq!(certificate.min_clearance_m().unwrap(), 2.0);
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
#[derive(Clone, Debug)]
pub struct ObstacleWorld {
    boxes: Vec<Aabb>,
    /// parry shapes: the box's half extents, posed at `centres[i]`.
    cuboids: Vec<Cuboid>,
    centres: Vec<Vector>,
    bvh: Bvh,
    /// Moving boxes, queried at a time ([`ObstacleWorld::movers_at`]); not in the hierarchy.
    movers: Vec<Mover>,
}

/// The outcome of [`ObstacleWorld::certify`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Certificate {
    /// The sphere swept along the whole polyline stays more than
    /// `radius_m` + [`TOUCH_TOLERANCE_M`] away from every box.
    Clear {
        /// The smallest distance from any point of the polyline (every point of every segment,
        /// not only the samples) to the nearest box, metres: the raw distance, exact to rounding
        /// (the sphere radius is not subtracted; the safety margin is `min_clearance_m −
        /// radius_m`). Infinite when the world holds no boxes.
        min_clearance_m: f64,
        /// The segment (from sample `at_index` to `at_index + 1`) where that minimum occurs:
        /// the first point along the polyline on ties; for a single sample, 0. A minimum at a
        /// sample is reported at the start of the segment that leaves it (the last segment keeps
        /// `parameter = 1` for the last sample).
        at_index: usize,
        /// Where along that segment, in `[0, 1]`.
        parameter: f64,
        /// The point of the polyline where the minimum occurs, metres.
        point: Point3<f64>,
        /// The box nearest to that point; `None` when the world holds no boxes.
        nearest_obstacle: Option<usize>,
    },
    /// The swept sphere touches or penetrates a box.
    Collision {
        /// The first segment (from sample `segment_index` to `segment_index + 1`) along which the
        /// sphere touches a box; 0 for a single-sample check.
        segment_index: usize,
        /// Where along that segment the first contact happens, in `[0, 1]` (the time of impact).
        parameter: f64,
        /// The sphere's centre at first contact, metres.
        point: Point3<f64>,
        /// The box touched (its index in [`ObstacleWorld::boxes`]).
        obstacle: usize,
    },
}

impl Certificate {
    /// Whether the curve was certified collision-free.
    pub fn is_clear(&self) -> bool {
        matches!(self, Self::Clear { .. })
    }

    /// The minimum raw clearance along the whole polyline of a clear certificate, metres;
    /// `None` for a collision.
    pub fn min_clearance_m(&self) -> Option<f64> {
        match self {
            Self::Clear {
                min_clearance_m, ..
            } => Some(*min_clearance_m),
            Self::Collision { .. } => None,
        }
    }
}

impl ObstacleWorld {
    /// A world of the given boxes (world frame, metres), in this order.
    ///
    /// Flat boxes (`min == max` on some axis) are allowed. An empty list gives an empty world,
    /// in which every curve is clear.
    ///
    /// # Errors
    /// [`GridError::InvalidBox`] (naming "obstacle i") when a box is not finite or has
    /// `min > max` on some axis; [`GridError::CoordinateOutOfRange`] for a coordinate beyond
    /// [`MAX_COORDINATE_M`]; [`GridError::TooManyObstacles`] past [`MAX_OBSTACLES`].
    pub fn from_boxes(boxes: &[Aabb]) -> Result<Self> {
        if boxes.len() > MAX_OBSTACLES {
            return Err(GridError::TooManyObstacles {
                count: boxes.len(),
                max: MAX_OBSTACLES,
            });
        }
        for (i, b) in boxes.iter().enumerate() {
            let finite = b.min.iter().chain(b.max.iter()).all(|v| v.is_finite());
            if !finite || (0..3).any(|a| b.min[a] > b.max[a]) {
                return Err(GridError::InvalidBox {
                    what: format!("obstacle {i}"),
                    min: b.min.coords.into(),
                    max: b.max.coords.into(),
                });
            }
            within_range(|| format!("obstacle {i}"), b.min.iter().chain(b.max.iter()))?;
        }
        Ok(Self::from_valid_boxes(boxes.to_vec()))
    }

    /// A world of a scene's obstacles, indexed as in [`Scene::obstacles`], and its movers.
    /// Obstacles are taken whole, including any part outside the scene's bounds.
    ///
    /// # Errors
    /// [`GridError::TooManyObstacles`] past [`MAX_OBSTACLES`], and
    /// [`GridError::CoordinateOutOfRange`] for a box or mover beyond [`MAX_COORDINATE_M`] (a
    /// scene's boxes and movers are otherwise valid).
    pub fn from_scene(scene: &Scene) -> Result<Self> {
        let mut world = Self::from_boxes(scene.obstacles())?;
        for mover in scene.movers() {
            world.add_mover(mover.clone())?;
        }
        Ok(world)
    }

    /// A world of a grid's occupied cells, merged into few boxes first.
    ///
    /// Greedy box merging: occupied cells are visited in flat order (x fastest); each cell not
    /// yet covered starts a box that grows along x while cells are occupied and uncovered, then
    /// along y while the whole x-run of the next row is, then along z while the whole rectangle
    /// of the next layer is. The boxes are disjoint, their union is exactly the occupied cells,
    /// and a grid of box-shaped buildings gives about one box per building. Box corners are
    /// `origin + index · resolution` (world frame, metres).
    ///
    /// ```
    /// use dastar_grid::{GridIndex, ObstacleWorld, VoxelGrid};
    /// use nalgebra::Point3;
    ///
    /// let mut grid = VoxelGrid::new([10, 10, 10], 0.5, Point3::new(1.0, 0.0, 0.0))?;
    /// for k in 0..4 {
    ///     for j in 2..5 {
    ///         for i in 3..7 {
    ///             grid.set(GridIndex::new(i, j, k), true)?;
    ///         }
    ///     }
    /// }
    /// let world = ObstacleWorld::from_grid(&grid)?;
    /// assert_eq!(world.len(), 1, "48 cells, one box");
    /// assert_eq!(world.boxes()[0].to_array(), [2.5, 1.0, 0.0, 4.5, 2.5, 2.0]);
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::TooManyObstacles`] past [`MAX_OBSTACLES`] boxes;
    /// [`GridError::CoordinateOutOfRange`] for a box beyond [`MAX_COORDINATE_M`] (a grid with a
    /// huge resolution or origin).
    pub fn from_grid(grid: &VoxelGrid) -> Result<Self> {
        let boxes = merge_cells(grid);
        if boxes.len() > MAX_OBSTACLES {
            return Err(GridError::TooManyObstacles {
                count: boxes.len(),
                max: MAX_OBSTACLES,
            });
        }
        for (i, b) in boxes.iter().enumerate() {
            within_range(|| format!("obstacle {i}"), b.min.iter().chain(b.max.iter()))?;
        }
        Ok(Self::from_valid_boxes(boxes))
    }

    fn from_valid_boxes(boxes: Vec<Aabb>) -> Self {
        let cuboids = boxes.iter().map(|b| Cuboid::new(half(b))).collect();
        let centres = boxes
            .iter()
            .map(|b| to_parry(&nalgebra::center(&b.min, &b.max)))
            .collect();
        let leaves: Vec<ParryAabb> = boxes
            .iter()
            .map(|b| ParryAabb::new(to_parry(&b.min), to_parry(&b.max)))
            .collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves);
        Self {
            boxes,
            cuboids,
            centres,
            bvh,
            movers: Vec::new(),
        }
    }

    /// Number of static boxes.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// Whether the world holds no static boxes.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// The boxes, world frame, metres; a box's index here is the one certificates report.
    pub fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }
}

fn to_parry(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn half(b: &Aabb) -> Vector {
    to_parry(&Point3::from((b.max - b.min) * 0.5))
}

/// Greedy merge of a grid's occupied cells into disjoint boxes (x runs, then y, then z).
fn merge_cells(grid: &VoxelGrid) -> Vec<Aabb> {
    let [nx, ny, nz] = grid.dims().map(|v| v as usize);
    let mut covered = vec![0_u64; grid.cell_count().div_ceil(64)];
    let is_covered = |c: &[u64], f: usize| c[f / 64] >> (f % 64) & 1 == 1;
    let res = grid.resolution_m();
    let origin = grid.origin();
    let mut boxes = Vec::new();

    for flat in grid.occupied_flat() {
        if is_covered(&covered, flat) {
            continue;
        }
        let takeable = |c: &[u64], f: usize| grid.is_occupied_flat(f) && !is_covered(c, f);
        let (i, j, k) = (flat % nx, (flat / nx) % ny, flat / (nx * ny));
        let mut ex = 1;
        while i + ex < nx && takeable(&covered, flat + ex) {
            ex += 1;
        }
        let row_free = |c: &[u64], start: usize| (0..ex).all(|x| takeable(c, start + x));
        let mut ey = 1;
        while j + ey < ny && row_free(&covered, flat + ey * nx) {
            ey += 1;
        }
        let mut ez = 1;
        while k + ez < nz && (0..ey).all(|y| row_free(&covered, flat + ez * nx * ny + y * nx)) {
            ez += 1;
        }
        for z in 0..ez {
            for y in 0..ey {
                let row = flat + z * nx * ny + y * nx;
                for f in row..row + ex {
                    covered[f / 64] |= 1 << (f % 64);
                }
            }
        }
        let corner = |a: usize, b: usize, c: usize| {
            Point3::new(
                origin.x + a as f64 * res,
                origin.y + b as f64 * res,
                origin.z + c as f64 * res,
            )
        };
        boxes.push(Aabb {
            min: corner(i, j, k),
            max: corner(i + ex, j + ey, k + ez),
        });
    }
    boxes
}

#[cfg(test)]
mod tests;
