//! The obstacle world used to certify geometry: axis-aligned boxes in a bounding-volume
//! hierarchy (parry), swept-sphere certification of sampled curves, point clearance queries.
//!
//! parry 0.31 is built on glam, not nalgebra: this module is the one place where dastar converts
//! between the two (`nalgebra::Point3<f64>` in the API, `parry3d_f64::math::Vector` inside).

use nalgebra::Point3;
use parry3d_f64::bounding_volume::Aabb as ParryAabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode};
use parry3d_f64::query::{ShapeCastOptions, cast_shapes};
use parry3d_f64::shape::{Ball, Cuboid};

use crate::{Aabb, GridError, Result, Scene, VoxelGrid};

/// Distance, metres, under which the swept sphere counts as touching an obstacle: a sphere whose
/// surface comes within this of a box is a collision, so rounding can never turn a touch into a
/// certificate.
pub const TOUCH_TOLERANCE_M: f64 = 1e-9;

/// The most boxes an [`ObstacleWorld`] holds: parry's hierarchy indexes its leaves with `u32`.
pub const MAX_OBSTACLES: usize = u32::MAX as usize;

/// The largest magnitude, in metres, of a box coordinate, a certified sample's coordinate and a
/// sweep radius (10⁹ km). The swept-sphere query squares distances, which overflow past about
/// 1e154 m; parry's GJK then panicked (a radius of 1e155 m did, found by the Python fuzz test).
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

    /// A world of a scene's obstacles, indexed as in [`Scene::obstacles`]. Obstacles are taken
    /// whole, including any part outside the scene's bounds.
    ///
    /// # Errors
    /// [`GridError::TooManyObstacles`] past [`MAX_OBSTACLES`], and
    /// [`GridError::CoordinateOutOfRange`] for a box beyond [`MAX_COORDINATE_M`] (a scene's boxes
    /// are otherwise valid).
    pub fn from_scene(scene: &Scene) -> Result<Self> {
        Self::from_boxes(scene.obstacles())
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
        }
    }

    /// Number of boxes.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// Whether the world holds no boxes.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// The boxes, world frame, metres; a box's index here is the one certificates report.
    pub fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }

    /// The distance from `p` to the nearest box, metres, and that box's index; 0 for a point
    /// inside or on a box (boxes are solid).
    ///
    /// `None` when the world holds no boxes or `p` is not finite.
    pub fn distance_to_nearest(&self, p: &Point3<f64>) -> Option<(f64, usize)> {
        if !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        self.nearest_sq(p).map(|(d2, i)| (d2.sqrt(), i))
    }

    /// Certifies the polyline through `samples` for a sphere of radius `radius_m` (metres).
    ///
    /// Each segment from `samples[i]` to `samples[i + 1]` is swept: the boxes whose bounding
    /// volumes meet the segment's bounds grown by the radius are taken from the hierarchy, and
    /// the sphere is shape-cast against each (parry's `cast_shapes`, ball against cuboid). Since
    /// GJK converges only to a relative tolerance of about 5e-8, every candidate is also checked
    /// with an exact closed form (the squared distance from a moving point to a box is a convex
    /// piecewise quadratic in the segment parameter, with pieces split where the point crosses a
    /// face plane); a contact either method finds is a collision, at the earlier of the two
    /// times (they agree to about 6e-8 in our tests). Touching counts: a sphere
    /// whose surface comes within [`TOUCH_TOLERANCE_M`] of a box collides. So a clear certificate
    /// is sound: every point of every segment is farther than `radius_m` from every box.
    ///
    /// The result is the first collision along the polyline (lowest segment, then earliest
    /// parameter, then lowest box index), or, when there is none, the minimum over the samples
    /// of the raw point–box distance (see [`Certificate::Clear`]; the margin is
    /// `min_clearance_m − radius_m`). A single sample is checked as a point.
    ///
    /// # Errors
    /// [`GridError::NoSamples`] for an empty slice; [`GridError::InvalidSweepRadius`] unless
    /// `radius_m` is finite and ≥ 0; [`GridError::NonFiniteSample`] naming the first sample with
    /// a NaN or infinite coordinate; [`GridError::CoordinateOutOfRange`] for a radius or sample
    /// coordinate beyond [`MAX_COORDINATE_M`]. Inputs are checked before any work.
    pub fn certify(&self, samples: &[Point3<f64>], radius_m: f64) -> Result<Certificate> {
        if samples.is_empty() {
            return Err(GridError::NoSamples);
        }
        if !(radius_m.is_finite() && radius_m >= 0.0) {
            return Err(GridError::InvalidSweepRadius { value: radius_m });
        }
        within_range(|| "sweep radius".to_owned(), [&radius_m])?;
        if let Some((index, p)) = samples
            .iter()
            .enumerate()
            .find(|(_, p)| !p.iter().all(|v| v.is_finite()))
        {
            return Err(GridError::NonFiniteSample {
                index,
                x: p.x,
                y: p.y,
                z: p.z,
            });
        }
        for (index, p) in samples.iter().enumerate() {
            within_range(|| format!("sample {index}"), p.iter())?;
        }
        if self.is_empty() {
            return Ok(Certificate::Clear {
                min_clearance_m: f64::INFINITY,
                at_index: 0,
                parameter: 0.0,
                point: samples[0],
                nearest_obstacle: None,
            });
        }

        let reach = radius_m + TOUCH_TOLERANCE_M;
        let reach_sq = reach * reach;
        if samples.len() == 1 {
            return Ok(self.point_certificate(&samples[0], reach_sq));
        }
        let ball = Ball::new(radius_m);
        for (segment_index, pair) in samples.windows(2).enumerate() {
            if let Some((parameter, obstacle)) = self.sweep(&pair[0], &pair[1], ball, reach) {
                let point = pair[0] + (pair[1] - pair[0]) * parameter;
                return Ok(Certificate::Collision {
                    segment_index,
                    parameter,
                    point,
                    obstacle,
                });
            }
        }

        // Clear: the exact minimum distance along every segment.
        let mut best = (f64::INFINITY, 0, 0.0, 0);
        for (segment, pair) in samples.windows(2).enumerate() {
            if let Some((d2, t, obstacle)) = self.nearest_to_segment_sq(&pair[0], &pair[1])
                && d2 < best.0
            {
                best = (d2, segment, t, obstacle);
            }
        }
        let (d2, mut at_index, mut parameter, obstacle) = best;
        let point = samples[at_index] + (samples[at_index + 1] - samples[at_index]) * parameter;
        // A minimum at a sample belongs to the segment that leaves it.
        if parameter >= 1.0 && at_index + 2 < samples.len() {
            at_index += 1;
            parameter = 0.0;
        }
        if d2 <= reach_sq {
            // The sweep and the distance query round differently; side with the collision.
            return Ok(Certificate::Collision {
                segment_index: at_index,
                parameter,
                point,
                obstacle,
            });
        }
        Ok(Certificate::Clear {
            min_clearance_m: d2.sqrt(),
            at_index,
            parameter,
            point,
            nearest_obstacle: Some(obstacle),
        })
    }

    fn point_certificate(&self, p: &Point3<f64>, reach_sq: f64) -> Certificate {
        match self.nearest_sq(p) {
            Some((d2, obstacle)) if d2 <= reach_sq => Certificate::Collision {
                segment_index: 0,
                parameter: 0.0,
                point: *p,
                obstacle,
            },
            Some((d2, obstacle)) => Certificate::Clear {
                min_clearance_m: d2.sqrt(),
                at_index: 0,
                parameter: 0.0,
                point: *p,
                nearest_obstacle: Some(obstacle),
            },
            None => Certificate::Clear {
                min_clearance_m: f64::INFINITY,
                at_index: 0,
                parameter: 0.0,
                point: *p,
                nearest_obstacle: None,
            },
        }
    }

    /// The squared distance from `p` to the nearest box and its index (best-first search).
    fn nearest_sq(&self, p: &Point3<f64>) -> Option<(f64, usize)> {
        if self.is_empty() {
            return None;
        }
        let q = [p.x, p.y, p.z];
        self.bvh
            .find_best(
                f64::MAX,
                |node: &BvhNode, _| {
                    box_distance_sq(&q, &node.mins().to_array(), &node.maxs().to_array())
                },
                |leaf, _| {
                    let b = &self.boxes[leaf as usize];
                    Some(box_distance_sq(&q, &b.min.into(), &b.max.into()))
                },
            )
            .map(|(leaf, d2)| (d2, leaf as usize))
    }

    /// The squared distance from the segment `a`–`b` to the nearest box, the first segment
    /// parameter where it is attained, and the box's index (best-first search; a node's cost is
    /// the exact segment distance to its bounding box, a lower bound for its leaves).
    fn nearest_to_segment_sq(&self, a: &Point3<f64>, b: &Point3<f64>) -> Option<(f64, f64, usize)> {
        let start = [a.x, a.y, a.z];
        let delta = [b.x - a.x, b.y - a.y, b.z - a.z];
        let (leaf, d2) = self.bvh.find_best(
            f64::MAX,
            |node: &BvhNode, _| {
                segment_box_distance_sq(
                    &start,
                    &delta,
                    &node.mins().to_array(),
                    &node.maxs().to_array(),
                )
                .0
            },
            |leaf, _| {
                let bx = &self.boxes[leaf as usize];
                Some(segment_box_distance_sq(&start, &delta, &bx.min.into(), &bx.max.into()).0)
            },
        )?;
        let bx = &self.boxes[leaf as usize];
        let (_, t) = segment_box_distance_sq(&start, &delta, &bx.min.into(), &bx.max.into());
        Some((d2, t, leaf as usize))
    }

    /// The first contact of the sphere swept from `a` to `b`: `(parameter, box index)`.
    fn sweep(
        &self,
        a: &Point3<f64>,
        b: &Point3<f64>,
        ball: Ball,
        reach: f64,
    ) -> Option<(f64, usize)> {
        let reach_sq = reach * reach;
        let grow = Vector::splat(reach);
        let (pa, pb) = (to_parry(a), to_parry(b));
        let query = ParryAabb::new(pa.min(pb) - grow, pa.max(pb) + grow);
        let start = [a.x, a.y, a.z];
        let delta = [b.x - a.x, b.y - a.y, b.z - a.z];
        let pose = Pose::from_translation(pa);
        let velocity = pb - pa;
        let options = ShapeCastOptions {
            max_time_of_impact: 1.0,
            target_distance: TOUCH_TOLERANCE_M,
            stop_at_penetration: true,
            compute_impact_geometry_on_penetration: false,
        };

        let mut best: Option<(f64, usize)> = None;
        for leaf in self.bvh.intersect_aabb(&query) {
            let i = leaf as usize;
            let bx = &self.boxes[i];
            let exact = first_contact(&start, &delta, &bx.min.into(), &bx.max.into(), reach_sq);
            let cast = cast_shapes(
                &pose,
                velocity,
                &ball,
                &Pose::from_translation(self.centres[i]),
                Vector::ZERO,
                &self.cuboids[i],
                options,
            )
            .ok()
            .flatten()
            .map(|hit| hit.time_of_impact)
            .filter(|t| t.is_finite() && (0.0..=1.0).contains(t));
            let t = match (exact, cast) {
                (Some(e), Some(c)) => e.min(c),
                (Some(t), None) | (None, Some(t)) => t,
                (None, None) => continue,
            };
            let earlier = match best {
                None => true,
                Some((bt, bi)) => t.total_cmp(&bt).then(i.cmp(&bi)).is_lt(),
            };
            if earlier {
                best = Some((t, i));
            }
        }
        best
    }
}

fn to_parry(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn half(b: &Aabb) -> Vector {
    to_parry(&Point3::from((b.max - b.min) * 0.5))
}

/// Squared Euclidean distance from `p` to the closed box `[lo, hi]` (0 inside).
#[inline]
fn box_distance_sq(p: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let e = (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0);
        d2 += e * e;
    }
    d2
}

/// The first parameter `t ∈ [0, 1]` at which the point `a + t·d` comes within
/// `sqrt(reach_sq)` of the box `[lo, hi]`, exactly.
///
/// The squared point–box distance `f(t) = Σ_k e_k(t)²`, with `e_k` the excess of coordinate k
/// outside `[lo_k, hi_k]`, is convex and piecewise quadratic in t; the pieces end where the point
/// crosses a face plane (at most 6 breakpoints). On each piece the axes outside the slab are
/// fixed, so `f(t0 + s) = A s² + B s + C`, and the entry time is the smaller root of
/// `f = reach²` (computed in the cancellation-free form `2c / (−B + √disc)`).
fn first_contact(
    a: &[f64; 3],
    d: &[f64; 3],
    lo: &[f64; 3],
    hi: &[f64; 3],
    reach_sq: f64,
) -> Option<f64> {
    let (ts, n) = face_crossings(a, d, lo, hi);
    for w in 0..n - 1 {
        let (t0, t1) = (ts[w], ts[w + 1]);
        let (qa, qb, qc) = piece_quadratic(a, d, lo, hi, t0, t1);
        let c = qc - reach_sq;
        if c <= 0.0 {
            return Some(t0);
        }
        if qb >= 0.0 || qa == 0.0 {
            // Not approaching on this piece; by convexity, f stays above reach² here.
            continue;
        }
        let disc = qb * qb - 4.0 * qa * c;
        if disc < 0.0 {
            continue;
        }
        let s = 2.0 * c / (-qb + disc.sqrt());
        if t0 + s <= t1 {
            return Some(t0 + s);
        }
    }
    let end = [a[0] + d[0], a[1] + d[1], a[2] + d[2]];
    (box_distance_sq(&end, lo, hi) <= reach_sq).then_some(1.0)
}

/// The breakpoints of the point–box distance along the segment `a + t·d`, `t ∈ [0, 1]`: 0, the
/// parameters where the point crosses a face plane, and 1, sorted; returns them and their count.
fn face_crossings(a: &[f64; 3], d: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> ([f64; 8], usize) {
    let mut ts = [0.0_f64; 8];
    let mut n = 1; // ts[0] = 0
    for k in 0..3 {
        if d[k] != 0.0 {
            for plane in [lo[k], hi[k]] {
                let t = (plane - a[k]) / d[k];
                if t > 0.0 && t < 1.0 {
                    ts[n] = t;
                    n += 1;
                }
            }
        }
    }
    ts[n] = 1.0;
    n += 1;
    ts[..n].sort_unstable_by(f64::total_cmp);
    (ts, n)
}

/// The squared distance on the piece `[t0, t1]` of the segment `a + t·d` (no face plane crossed
/// inside it) as `f(t0 + s) = A s² + B s + C`: the axes outside the box's slab at the piece's
/// middle contribute, the others are 0.
fn piece_quadratic(
    a: &[f64; 3],
    d: &[f64; 3],
    lo: &[f64; 3],
    hi: &[f64; 3],
    t0: f64,
    t1: f64,
) -> (f64, f64, f64) {
    let tm = 0.5 * (t0 + t1);
    let (mut qa, mut qb, mut qc) = (0.0, 0.0, 0.0);
    for k in 0..3 {
        let pm = a[k] + tm * d[k];
        let p0 = a[k] + t0 * d[k];
        let (e0, de) = if pm < lo[k] {
            (lo[k] - p0, -d[k])
        } else if pm > hi[k] {
            (p0 - hi[k], d[k])
        } else {
            continue;
        };
        let e0 = e0.max(0.0);
        qa += de * de;
        qb += 2.0 * e0 * de;
        qc += e0 * e0;
    }
    (qa, qb, qc)
}

/// The minimum squared distance from the segment `a + t·d`, `t ∈ [0, 1]`, to the closed box
/// `[lo, hi]`, and the first `t` where it is attained, exactly (to rounding).
///
/// The squared distance is convex and piecewise quadratic in `t` (see [`first_contact`]); on
/// each piece its minimum is at the vertex of the parabola clamped into the piece, and the
/// smallest of those is the global minimum. The distance is evaluated at the minimiser's point
/// itself, so it agrees with the point–box distance there.
fn segment_box_distance_sq(a: &[f64; 3], d: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> (f64, f64) {
    let (ts, n) = face_crossings(a, d, lo, hi);
    // The ends as candidates too, so a minimum at a sample is exactly the sample's distance.
    let mut best = (box_distance_sq(a, lo, hi), 0.0);
    let end = [a[0] + d[0], a[1] + d[1], a[2] + d[2]];
    let end_d2 = box_distance_sq(&end, lo, hi);
    for w in 0..n - 1 {
        let (t0, t1) = (ts[w], ts[w + 1]);
        let (qa, qb, _) = piece_quadratic(a, d, lo, hi, t0, t1);
        let s = if qa > 0.0 {
            (-qb / (2.0 * qa)).clamp(0.0, t1 - t0)
        } else if qb < 0.0 {
            t1 - t0
        } else {
            0.0
        };
        let t = (t0 + s).min(1.0);
        let p = [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]];
        let d2 = box_distance_sq(&p, lo, hi);
        if d2 < best.0 {
            best = (d2, t);
        }
        if d2 == 0.0 {
            break;
        }
    }
    if end_d2 < best.0 {
        best = (end_d2, 1.0);
    }
    best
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
mod tests {
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    use super::*;
    use crate::{GridIndex, paper_scene};

    fn bx(a: [f64; 6]) -> Aabb {
        Aabb::from_array(a).unwrap()
    }

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    /// `per_segment + 1` evenly spaced points on every segment, endpoints included:
    /// `(segment, parameter, point)`.
    fn densify(samples: &[Point3<f64>], per_segment: usize) -> Vec<(usize, f64, Point3<f64>)> {
        let mut out = Vec::new();
        for (s, w) in samples.windows(2).enumerate() {
            for q in 0..=per_segment {
                let t = q as f64 / per_segment as f64;
                out.push((s, t, w[0] + (w[1] - w[0]) * t));
            }
        }
        if samples.len() == 1 {
            out.push((0, 0.0, samples[0]));
        }
        out
    }

    /// The minimum distance from the segment `a`–`b` to the box, by golden-section search on the
    /// (convex) distance along the segment: an oracle independent of the piecewise closed form.
    fn golden_segment_distance(bx: &Aabb, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
        let f = |t: f64| bx.distance_to(&(a + (b - a) * t));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..200 {
            let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if f(x1) <= f(x2) {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
    }

    fn brute_distance(boxes: &[Aabb], q: &Point3<f64>) -> f64 {
        boxes
            .iter()
            .map(|b| b.distance_to(q))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn planted_collision_is_found_at_the_analytic_entry_point() {
        let world = ObstacleWorld::from_boxes(&[
            bx([20.0, 20.0, 0.0, 25.0, 25.0, 10.0]),
            bx([4.0, -1.0, -1.0, 6.0, 1.0, 1.0]),
        ])
        .unwrap();
        // The box is entered along segment 1 (x from 2 to 8): the sphere first touches the face
        // x = 4 when its centre is at x = 3.5, a parameter of 1.5 / 6 = 0.25.
        let samples = [p(0.0, 0.0, 0.0), p(2.0, 0.0, 0.0), p(8.0, 0.0, 0.0)];
        let Certificate::Collision {
            segment_index,
            parameter,
            point,
            obstacle,
        } = world.certify(&samples, 0.5).unwrap()
        else {
            panic!("a line through the box was certified");
        };
        assert_eq!(segment_index, 1);
        assert_eq!(obstacle, 1);
        assert_relative_eq!(parameter, 0.25, epsilon = 1e-6);
        assert_relative_eq!(point, p(3.5, 0.0, 0.0), epsilon = 1e-6);
    }

    #[test]
    fn oblique_collision_parameter_matches_the_analytic_one() {
        // Centre moving along (1, 1, 0)/√2·t from (0, 0, 0); box with face x = 4 spanning y in
        // [3, 6]: the sphere (r = 1) meets face x = 4 at x = 3, where y = 3 lies on the face's
        // span, so the first contact is the face at x = 3 (parameter 3/10).
        let world = ObstacleWorld::from_boxes(&[bx([4.0, 3.0, -5.0, 8.0, 9.0, 5.0])]).unwrap();
        let samples = [p(0.0, 0.0, 0.0), p(10.0, 10.0, 0.0)];
        let c = world.certify(&samples, 1.0).unwrap();
        let Certificate::Collision { parameter, .. } = c else {
            panic!("expected a collision, got {c:?}");
        };
        assert_relative_eq!(parameter, 0.3, epsilon = 1e-6);
    }

    #[test]
    fn known_gap_is_certified_with_the_analytic_clearance() {
        // Face y = 1 of the box, segment along y = 0: a 1 m gap, radius 0.5.
        let world = ObstacleWorld::from_boxes(&[bx([4.0, 1.0, -1.0, 6.0, 3.0, 1.0])]).unwrap();
        let samples: Vec<_> = (0..=10).map(|i| p(f64::from(i), 0.0, 0.0)).collect();
        let c = world.certify(&samples, 0.5).unwrap();
        assert_eq!(
            c,
            Certificate::Clear {
                min_clearance_m: 1.0,
                at_index: 4,
                parameter: 0.0,
                point: p(4.0, 0.0, 0.0),
                nearest_obstacle: Some(0),
            }
        );
        assert!(c.is_clear());
        assert_relative_eq!(c.min_clearance_m().unwrap(), 1.0);
    }

    #[test]
    fn clearance_between_samples_is_the_exact_minimum() {
        // Samples 2 m from a vertical edge at (0, 0), the segment between them passes it at
        // 0.8/√2 ≈ 0.566 m, at the midpoint.
        let world = ObstacleWorld::from_boxes(&[bx([-1.0, -1.0, -5.0, 0.0, 0.0, 5.0])]).unwrap();
        let samples = [p(-1.0, 1.8, 0.0), p(1.8, -1.0, 0.0), p(6.0, -1.0, 0.0)];
        let c = world.certify(&samples, 0.5).unwrap();
        let Certificate::Clear {
            min_clearance_m,
            at_index,
            parameter,
            point,
            nearest_obstacle,
        } = c
        else {
            panic!("expected clear, got {c:?}");
        };
        assert_relative_eq!(min_clearance_m, 0.8 / 2f64.sqrt(), epsilon = 1e-12);
        assert_eq!((at_index, nearest_obstacle), (0, Some(0)));
        assert_relative_eq!(parameter, 0.5, epsilon = 1e-12);
        assert_relative_eq!(point, p(0.4, 0.4, 0.0), epsilon = 1e-12);
        // The samples themselves are much farther.
        for s in &samples {
            assert!(world.distance_to_nearest(s).unwrap().0 > 1.0);
        }
    }

    #[test]
    fn graze_between_clear_samples_is_caught() {
        // A tall box with a vertical edge at (0, 0); the segment from (−2, 1.3) to (1.3, −2)
        // passes 0.7/√2 ≈ 0.495 m from the edge, while both endpoints are ≥ 2 m away.
        let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, -5.0, 1.0, 1.0, 5.0])]).unwrap();
        let samples = [p(-2.0, 1.3, 0.0), p(1.3, -2.0, 0.0)];
        for s in &samples {
            assert!(world.distance_to_nearest(s).unwrap().0 > 2.0);
        }
        let c = world.certify(&samples, 0.5).unwrap();
        let Certificate::Collision {
            parameter, point, ..
        } = c
        else {
            panic!("the graze between samples was missed: {c:?}");
        };
        // Entry where (2 − 3.3t)² + (3.3t − 1.3)² = 0.25: 3.3t = 1.6, centre at (−0.4, −0.3).
        assert_relative_eq!(parameter, 1.6 / 3.3, epsilon = 1e-6);
        assert_relative_eq!(point, p(-0.4, -0.3, 0.0), epsilon = 1e-6);
        // A slightly thinner sphere fits.
        assert!(world.certify(&samples, 0.49).unwrap().is_clear());
    }

    #[test]
    fn touching_counts_as_collision() {
        // The sphere's surface exactly reaches the face y = 1 for x in [4, 6].
        let world = ObstacleWorld::from_boxes(&[bx([4.0, 1.0, -1.0, 6.0, 3.0, 1.0])]).unwrap();
        let samples = [p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0)];
        let c = world.certify(&samples, 1.0).unwrap();
        let Certificate::Collision { parameter, .. } = c else {
            panic!("a touching sphere was certified: {c:?}");
        };
        // First touch at x = 4 (within √(2·tolerance) ≈ 4.5e-5 m of it).
        assert_relative_eq!(parameter, 0.4, epsilon = 1e-5);
        // Within the tolerance also collides; just outside it is clear.
        assert!(!world.certify(&samples, 1.0 - 1e-10).unwrap().is_clear());
        assert!(world.certify(&samples, 1.0 - 1e-6).unwrap().is_clear());
    }

    #[test]
    fn the_first_collision_along_the_polyline_is_reported() {
        // Box 0 lies farther along the path than box 1.
        let world = ObstacleWorld::from_boxes(&[
            bx([8.0, -1.0, -1.0, 9.0, 1.0, 1.0]),
            bx([3.0, -1.0, -1.0, 4.0, 1.0, 1.0]),
        ])
        .unwrap();
        let c = world
            .certify(&[p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0)], 0.0)
            .unwrap();
        let Certificate::Collision {
            obstacle,
            parameter,
            ..
        } = c
        else {
            panic!("expected a collision, got {c:?}");
        };
        assert_eq!(obstacle, 1);
        assert_relative_eq!(parameter, 0.3, epsilon = 1e-6);
    }

    #[test]
    fn a_start_inside_an_obstacle_collides_at_parameter_zero() {
        let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 2.0, 2.0, 2.0])]).unwrap();
        let c = world
            .certify(&[p(1.0, 1.0, 1.0), p(10.0, 1.0, 1.0)], 0.2)
            .unwrap();
        assert_eq!(
            c,
            Certificate::Collision {
                segment_index: 0,
                parameter: 0.0,
                point: p(1.0, 1.0, 1.0),
                obstacle: 0,
            }
        );
        assert_eq!(c.min_clearance_m(), None);
    }

    #[test]
    fn a_single_sample_is_a_point_check() {
        let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 2.0, 2.0, 2.0])]).unwrap();
        let clear = world.certify(&[p(5.0, 1.0, 1.0)], 1.0).unwrap();
        assert_eq!(
            clear,
            Certificate::Clear {
                min_clearance_m: 3.0,
                at_index: 0,
                parameter: 0.0,
                point: p(5.0, 1.0, 1.0),
                nearest_obstacle: Some(0),
            }
        );
        let hit = world.certify(&[p(5.0, 1.0, 1.0)], 3.0).unwrap();
        assert!(matches!(
            hit,
            Certificate::Collision {
                segment_index: 0,
                obstacle: 0,
                ..
            }
        ));
    }

    #[test]
    fn repeated_samples_are_handled() {
        let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 2.0, 2.0, 2.0])]).unwrap();
        let far = p(5.0, 1.0, 1.0);
        let c = world.certify(&[far, far, far], 1.0).unwrap();
        assert_relative_eq!(c.min_clearance_m().unwrap(), 3.0);
        let near = p(2.5, 1.0, 1.0);
        let c = world.certify(&[far, near, near], 1.0).unwrap();
        assert!(matches!(
            c,
            Certificate::Collision {
                segment_index: 0,
                ..
            }
        ));
    }

    #[test]
    fn an_empty_world_certifies_everything() {
        let world = ObstacleWorld::from_boxes(&[]).unwrap();
        assert!(world.is_empty());
        assert_eq!(world.len(), 0);
        let c = world
            .certify(&[p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0)], 0.5)
            .unwrap();
        assert_eq!(
            c,
            Certificate::Clear {
                min_clearance_m: f64::INFINITY,
                at_index: 0,
                parameter: 0.0,
                point: p(0.0, 0.0, 0.0),
                nearest_obstacle: None,
            }
        );
        assert_eq!(world.distance_to_nearest(&p(0.0, 0.0, 0.0)), None);
    }

    #[test]
    fn distance_to_nearest_matches_brute_force() {
        let boxes = [
            bx([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]),
            bx([5.0, 0.0, 0.0, 6.0, 1.0, 1.0]),
            bx([0.0, 5.0, 0.0, 1.0, 6.0, 1.0]),
        ];
        let world = ObstacleWorld::from_boxes(&boxes).unwrap();
        let (d, i) = world.distance_to_nearest(&p(4.0, 0.5, 0.5)).unwrap();
        assert_relative_eq!(d, 1.0);
        assert_eq!(i, 1);
        let (d, i) = world.distance_to_nearest(&p(0.5, 0.5, 0.5)).unwrap();
        assert_relative_eq!(d, 0.0);
        assert_eq!(i, 0);
        let (d, i) = world.distance_to_nearest(&p(2.0, 8.0, 3.0)).unwrap();
        assert_relative_eq!(d, 3.0);
        assert_eq!(i, 2);
        assert_eq!(world.distance_to_nearest(&p(f64::NAN, 0.0, 0.0)), None);
    }

    #[test]
    fn from_scene_keeps_the_obstacle_order() {
        let scene = paper_scene(5, 7).unwrap();
        let world = ObstacleWorld::from_scene(&scene).unwrap();
        assert_eq!(world.boxes(), scene.obstacles());
    }

    #[test]
    fn flat_boxes_are_obstacles() {
        // A wall of zero thickness at x = 5.
        let world = ObstacleWorld::from_boxes(&[bx([5.0, -2.0, -2.0, 5.0, 2.0, 2.0])]).unwrap();
        let c = world
            .certify(&[p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0)], 0.0)
            .unwrap();
        let Certificate::Collision { parameter, .. } = c else {
            panic!("the wall was crossed: {c:?}");
        };
        assert_relative_eq!(parameter, 0.5, epsilon = 1e-6);
    }

    #[test]
    fn building_like_grid_merges_into_few_boxes() {
        let scene = paper_scene(10, 3).unwrap();
        let grid = scene.voxelize(1.0).unwrap();
        let world = ObstacleWorld::from_grid(&grid).unwrap();
        let cells = grid.occupied_count();
        assert!(cells > 3000, "{cells} occupied cells");
        assert!(
            world.len() * 50 < cells,
            "{} boxes for {cells} cells",
            world.len()
        );
        assert_cover_exactly(&grid, &world);
    }

    fn assert_cover_exactly(grid: &VoxelGrid, world: &ObstacleWorld) {
        let [nx, ny, nz] = grid.dims();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let cell = GridIndex::new(i, j, k);
                    let c = grid.cell_center(cell).unwrap();
                    let inside = world.boxes().iter().filter(|b| b.contains(&c)).count();
                    let expected = usize::from(grid.is_occupied(cell));
                    assert_eq!(inside, expected, "cell {cell}");
                }
            }
        }
    }

    // --- Bad inputs ---

    #[test]
    fn no_samples_is_an_error() {
        let world = ObstacleWorld::from_boxes(&[]).unwrap();
        assert!(matches!(world.certify(&[], 0.5), Err(GridError::NoSamples)));
    }

    #[test]
    fn negative_radius_is_an_error() {
        let world = ObstacleWorld::from_boxes(&[]).unwrap();
        let e = world.certify(&[p(0.0, 0.0, 0.0)], -0.1).unwrap_err();
        assert!(
            matches!(e, GridError::InvalidSweepRadius { value } if value.to_bits() == (-0.1_f64).to_bits())
        );
    }

    #[test]
    fn nan_radius_is_an_error() {
        let world = ObstacleWorld::from_boxes(&[]).unwrap();
        let e = world.certify(&[p(0.0, 0.0, 0.0)], f64::NAN).unwrap_err();
        assert!(matches!(e, GridError::InvalidSweepRadius { value } if value.is_nan()));
    }

    #[test]
    fn coordinates_and_radii_past_the_limit_are_errors_not_panics() {
        // The Python fuzz test's `certify(points, 1e300)` panicked inside parry's GJK (from
        // about 1e155 m the squared distances overflow); boxes that large did too.
        let world = ObstacleWorld::from_boxes(&[bx([3.0, 3.0, 0.0, 5.0, 5.0, 3.0])]).unwrap();
        let line = [p(-2.0, -2.0, -2.0), p(-2.0, -2.0, 0.0)];
        for radius in [1e300, 1e155, MAX_COORDINATE_M * 1.5] {
            let e = world.certify(&line, radius).unwrap_err();
            assert!(
                matches!(&e, GridError::CoordinateOutOfRange { what, value, .. } if what == "sweep radius" && value.to_bits() == radius.to_bits()),
                "{e}"
            );
        }
        // At the limit the sphere swallows the box: a collision, no panic.
        assert!(!world.certify(&line, MAX_COORDINATE_M).unwrap().is_clear());
        let far = [p(0.0, 0.0, 0.0), p(2e12, 0.0, 0.0)];
        let e = world.certify(&far, 0.5).unwrap_err();
        assert!(matches!(&e, GridError::CoordinateOutOfRange { what, .. } if what == "sample 1"));
        for c in [1e300, 1e155, 2e12] {
            let e = ObstacleWorld::from_boxes(&[bx([-c, -1.0, -1.0, 1.0, 1.0, 1.0])]).unwrap_err();
            assert!(
                matches!(&e, GridError::CoordinateOutOfRange { what, .. } if what == "obstacle 0")
            );
        }
        let mut grid = VoxelGrid::new([1, 1, 1], 1e300, Point3::origin()).unwrap();
        grid.set(crate::GridIndex::new(0, 0, 0), true).unwrap();
        let e = ObstacleWorld::from_grid(&grid).unwrap_err();
        assert!(matches!(e, GridError::CoordinateOutOfRange { .. }));
    }

    #[test]
    fn infinite_radius_is_an_error() {
        let world = ObstacleWorld::from_boxes(&[]).unwrap();
        let e = world
            .certify(&[p(0.0, 0.0, 0.0)], f64::INFINITY)
            .unwrap_err();
        assert!(matches!(e, GridError::InvalidSweepRadius { .. }));
    }

    #[test]
    fn non_finite_sample_is_an_error_naming_it() {
        let world = ObstacleWorld::from_boxes(&[bx([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])]).unwrap();
        let samples = [
            p(5.0, 0.0, 0.0),
            p(6.0, 0.0, 0.0),
            p(7.0, f64::INFINITY, 0.0),
        ];
        let e = world.certify(&samples, 0.5).unwrap_err();
        assert!(matches!(e, GridError::NonFiniteSample { index: 2, .. }));
        assert!(e.to_string().contains("sample 2"), "{e}");
    }

    #[test]
    fn inverted_box_is_an_error_naming_it() {
        let good = bx([0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        let inverted = Aabb {
            min: p(2.0, 0.0, 0.0),
            max: p(1.0, 1.0, 1.0),
        };
        let e = ObstacleWorld::from_boxes(&[good, inverted]).unwrap_err();
        assert!(matches!(&e, GridError::InvalidBox { what, .. } if what == "obstacle 1"));
    }

    #[test]
    fn non_finite_box_is_an_error() {
        let nan = Aabb {
            min: p(f64::NAN, 0.0, 0.0),
            max: p(1.0, 1.0, 1.0),
        };
        let e = ObstacleWorld::from_boxes(&[nan]).unwrap_err();
        assert!(matches!(&e, GridError::InvalidBox { what, .. } if what == "obstacle 0"));
    }

    // --- Properties ---

    fn arb_box() -> impl Strategy<Value = Aabb> {
        (
            prop::array::uniform3(0.0..10.0_f64),
            prop::array::uniform3(0.0..4.0_f64),
        )
            .prop_map(|(lo, ext)| Aabb {
                min: Point3::from(lo),
                max: Point3::new(lo[0] + ext[0], lo[1] + ext[1], lo[2] + ext[2]),
            })
    }

    fn arb_point() -> impl Strategy<Value = Point3<f64>> {
        prop::array::uniform3(-2.0..14.0_f64).prop_map(Point3::from)
    }

    fn arb_grid() -> impl Strategy<Value = VoxelGrid> {
        (1_u32..7, 1_u32..7, 1_u32..7, 0.1..2.0_f64).prop_flat_map(|(nx, ny, nz, res)| {
            let n = (nx * ny * nz) as usize;
            prop::collection::vec(prop::bool::weighted(0.6), n).prop_map(move |occ| {
                VoxelGrid::from_occupancy([nx, ny, nz], res, p(-1.5, 2.0, 0.25), &occ).unwrap()
            })
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn certificates_agree_with_dense_brute_force(
            boxes in prop::collection::vec(arb_box(), 0..6),
            samples in prop::collection::vec(arb_point(), 1..6),
            radius in 0.0..1.5_f64,
        ) {
            let world = ObstacleWorld::from_boxes(&boxes).unwrap();
            let certificate = world.certify(&samples, radius).unwrap();
            let dense = densify(&samples, 400);
            match certificate {
                Certificate::Clear { min_clearance_m, at_index, parameter, point, nearest_obstacle } => {
                    let mut dense_min = f64::INFINITY;
                    for (s, t, q) in &dense {
                        let d = brute_distance(&boxes, q);
                        prop_assert!(d >= radius, "segment {s} t {t}: {d} < {radius}");
                        dense_min = dense_min.min(d);
                    }
                    let sample_min = samples
                        .iter()
                        .map(|q| brute_distance(&boxes, q))
                        .fold(f64::INFINITY, f64::min);
                    // The true minimum along the polyline, by an independent search.
                    let oracle = if samples.len() == 1 {
                        sample_min
                    } else {
                        samples
                            .windows(2)
                            .flat_map(|w| boxes.iter().map(|b| golden_segment_distance(b, &w[0], &w[1])))
                            .fold(f64::INFINITY, f64::min)
                    };
                    prop_assert!(
                        (min_clearance_m.is_infinite() && oracle.is_infinite()) || (min_clearance_m - oracle).abs() <= 1e-9,
                        "{min_clearance_m} vs oracle {oracle}"
                    );
                    prop_assert!(min_clearance_m <= sample_min + 1e-12);
                    prop_assert!(min_clearance_m <= dense_min + 1e-12);
                    if boxes.is_empty() {
                        prop_assert!(nearest_obstacle.is_none());
                    } else {
                        // The location is on the polyline, at that distance from its box.
                        prop_assert!((0.0..=1.0).contains(&parameter));
                        let a = samples[at_index];
                        let b = samples[(at_index + 1).min(samples.len() - 1)];
                        prop_assert!((point - (a + (b - a) * parameter)).norm() <= 1e-9);
                        let d = boxes[nearest_obstacle.unwrap()].distance_to(&point);
                        prop_assert!((d - min_clearance_m).abs() <= 1e-12, "{d} vs {min_clearance_m}");
                    }
                }
                Certificate::Collision { segment_index, parameter, point, obstacle } => {
                    prop_assert!((0.0..=1.0).contains(&parameter));
                    // The contact is real...
                    let d = boxes[obstacle].distance_to(&point);
                    prop_assert!(d <= radius + 1e-6, "reported contact at distance {d}");
                    // ...and nothing before it is closer than the radius.
                    for (s, t, q) in &dense {
                        if *s < segment_index || (*s == segment_index && *t < parameter - 1e-6) {
                            let d = brute_distance(&boxes, q);
                            prop_assert!(d >= radius - 1e-6, "earlier point at {d} (segment {s} t {t})");
                        }
                    }
                }
            }
            // Completeness against the dense brute force.
            if dense.iter().any(|(_, _, q)| brute_distance(&boxes, q) < radius - 1e-6) {
                prop_assert!(!certificate.is_clear());
            }
        }

        #[test]
        fn segment_box_distance_matches_golden_section_and_dense_sampling(
            b in arb_box(),
            a in arb_point(),
            e in arb_point(),
        ) {
            let (d2, t) = segment_box_distance_sq(&a.into(), &(e - a).into(), &b.min.into(), &b.max.into());
            let oracle = golden_segment_distance(&b, &a, &e);
            prop_assert!((d2.sqrt() - oracle).abs() <= 1e-9, "closed form {} vs golden {oracle}", d2.sqrt());
            prop_assert!((0.0..=1.0).contains(&t));
            prop_assert!((b.distance_to(&(a + (e - a) * t)) - d2.sqrt()).abs() <= 1e-12);
            // No point of 2000 along the segment is closer.
            for q in 0..=2000 {
                let x = a + (e - a) * (f64::from(q) / 2000.0);
                prop_assert!(b.distance_to(&x) >= d2.sqrt() - 1e-12);
            }
        }

        #[test]
        fn parry_shape_cast_agrees_with_the_closed_form(
            b in arb_box(),
            a in arb_point(),
            e in arb_point(),
            radius in 0.01..1.5_f64,
        ) {
            // Cross-check of the two narrow phases on single segments.
            let reach = radius + TOUCH_TOLERANCE_M;
            let exact = first_contact(&a.into(), &(e - a).into(), &b.min.into(), &b.max.into(), reach * reach);
            let world = ObstacleWorld::from_boxes(&[b]).unwrap();
            let cast = cast_shapes(
                &Pose::from_translation(to_parry(&a)),
                to_parry(&e) - to_parry(&a),
                &Ball::new(radius),
                &Pose::from_translation(world.centres[0]),
                Vector::ZERO,
                &world.cuboids[0],
                ShapeCastOptions::with_max_time_of_impact(1.0),
            )
            .unwrap()
            .map(|h| h.time_of_impact);
            if let (Some(x), Some(c)) = (exact, cast) {
                prop_assert!((x - c).abs() < 1e-6, "closed form {x}, parry {c}");
            }
        }

        #[test]
        fn merged_boxes_cover_exactly_the_occupied_cells(grid in arb_grid()) {
            let world = ObstacleWorld::from_grid(&grid).unwrap();
            prop_assert!(world.len() <= grid.occupied_count());
            assert_cover_exactly(&grid, &world);
            // Disjoint, so the volumes add up to the occupied volume.
            let volume: f64 = world.boxes().iter().map(|b| b.extent().product()).sum();
            let cell = grid.resolution_m().powi(3);
            prop_assert!((volume - cell * grid.occupied_count() as f64).abs() <= 1e-9 * (1.0 + volume));
        }
    }
}
