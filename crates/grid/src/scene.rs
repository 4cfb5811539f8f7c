//! Scenes of axis-aligned box obstacles and their conservative rasterisation onto a voxel grid,
//! and the moving boxes a scene may carry beside them.

use nalgebra::{Point3, Vector3};

use crate::voxel::check_finite;
use crate::{GridError, Result, VoxelGrid, checked_cell_count};

mod mover;
mod random_movers;

pub use mover::Mover;
pub use random_movers::{MAX_RANDOM_MOVERS, MoverConfig};

/// Relative tolerance, in cells, under which a box face is taken to lie exactly on a cell boundary
/// (so `0.3 / 0.1`, which is `2.9999999999999996` in floating point, counts as boundary 3).
const SNAP_TOLERANCE_CELLS: f64 = 1e-9;

/// An axis-aligned box in the world frame, metres: the closed set `[min, max]`.
///
/// A box may be flat (`min == max` on some axis): a wall, a floor or a point.
///
/// ```
/// use dastar_grid::Aabb;
/// use nalgebra::Point3;
///
/// let b = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(2.0, 1.0, 3.0))?;
/// assert!(b.contains(&Point3::new(2.0, 0.5, 0.0)));
/// assert_eq!(b.distance_to(&Point3::new(5.0, 0.5, 1.0)), 3.0);
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The min corner, metres.
    pub min: Point3<f64>,
    /// The max corner, metres.
    pub max: Point3<f64>,
}

impl Aabb {
    /// The box `[min, max]`.
    ///
    /// # Errors
    /// [`GridError::NonFinitePoint`] when a corner is NaN or infinite, [`GridError::InvalidBox`]
    /// when `min > max` on some axis.
    pub fn new(min: Point3<f64>, max: Point3<f64>) -> Result<Self> {
        check_finite("box min corner", &min)?;
        check_finite("box max corner", &max)?;
        let b = Self { min, max };
        if b.is_ordered() {
            Ok(b)
        } else {
            Err(b.invalid("box".to_owned()))
        }
    }

    /// The box from `[min_x, min_y, min_z, max_x, max_y, max_z]`.
    ///
    /// # Errors
    /// As [`Aabb::new`].
    pub fn from_array(a: [f64; 6]) -> Result<Self> {
        Self::new(Point3::new(a[0], a[1], a[2]), Point3::new(a[3], a[4], a[5]))
    }

    /// The box as `[min_x, min_y, min_z, max_x, max_y, max_z]`.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.min.x, self.min.y, self.min.z, self.max.x, self.max.y, self.max.z,
        ]
    }

    /// Edge lengths along x, y and z, metres.
    pub fn extent(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// Whether `p` lies in the closed box (faces included).
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|a| self.min[a] <= p[a] && p[a] <= self.max[a])
    }

    /// Whether the two boxes overlap with positive volume; boxes that only touch along a face, an
    /// edge or a corner do not intersect, and neither does a flat box.
    pub fn intersects(&self, other: &Aabb) -> bool {
        (0..3).all(|a| self.min[a].max(other.min[a]) < self.max[a].min(other.max[a]))
    }

    /// Euclidean distance from `p` to the box, metres; 0 for points inside or on it.
    pub fn distance_to(&self, p: &Point3<f64>) -> f64 {
        (0..3)
            .map(|a| {
                let d = (self.min[a] - p[a]).max(p[a] - self.max[a]).max(0.0);
                d * d
            })
            .sum::<f64>()
            .sqrt()
    }

    /// The box grown by `margin_m` metres on every side (`margin_m ≥ 0`).
    #[cfg(test)]
    pub(crate) fn grown(&self, margin_m: f64) -> Self {
        debug_assert!(margin_m >= 0.0, "grow margin {margin_m} must be ≥ 0");
        let m = Vector3::repeat(margin_m);
        Self {
            min: self.min - m,
            max: self.max + m,
        }
    }

    fn is_finite(&self) -> bool {
        self.min
            .iter()
            .chain(self.max.iter())
            .all(|v| v.is_finite())
    }

    fn is_ordered(&self) -> bool {
        (0..3).all(|a| self.min[a] <= self.max[a])
    }

    fn invalid(&self, what: String) -> GridError {
        GridError::InvalidBox {
            what,
            min: self.min.coords.into(),
            max: self.max.coords.into(),
        }
    }
}

/// A map: its bounds, the static box obstacles in it and the moving boxes ([`Mover`]s) that
/// travel through it (world frame, metres).
///
/// Obstacles may overlap each other and may extend outside the bounds; the part outside is
/// dropped when the scene is rasterised ([`Scene::voxelize`]). Movers are never rasterised: a
/// grid is a snapshot of the static boxes; query movers at a time with [`Scene::movers_at`].
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    bounds: Aabb,
    obstacles: Vec<Aabb>,
    movers: Vec<Mover>,
}

impl Scene {
    /// A scene from its bounds and obstacles.
    ///
    /// # Errors
    /// [`GridError::InvalidBox`] when the bounds are not finite or have zero volume (`min < max` is
    /// needed on every axis), or when an obstacle is not finite or has `min > max` on some axis
    /// (flat obstacles are allowed). The error names the offending box ("scene bounds",
    /// "obstacle 3").
    pub fn new(bounds: Aabb, obstacles: Vec<Aabb>) -> Result<Self> {
        check_bounds(&bounds)?;
        for (i, o) in obstacles.iter().enumerate() {
            check_obstacle(o, i)?;
        }
        Ok(Self {
            bounds,
            obstacles,
            movers: Vec::new(),
        })
    }

    /// The map's bounds.
    pub fn bounds(&self) -> &Aabb {
        &self.bounds
    }

    /// The obstacles, in insertion order.
    pub fn obstacles(&self) -> &[Aabb] {
        &self.obstacles
    }

    /// Adds an obstacle.
    ///
    /// # Errors
    /// [`GridError::InvalidBox`] when it is not finite or has `min > max` on some axis; the scene
    /// is then unchanged.
    pub fn push(&mut self, obstacle: Aabb) -> Result<()> {
        check_obstacle(&obstacle, self.obstacles.len())?;
        self.obstacles.push(obstacle);
        Ok(())
    }

    /// Adds a moving box. Movers may pass through static obstacles and leave the bounds; the
    /// scene does not check them against each other ([`Scene::with_random_movers`] draws movers
    /// that keep clear of the static boxes).
    pub fn add_mover(&mut self, mover: Mover) {
        self.movers.push(mover);
    }

    /// The moving boxes, in insertion order.
    pub fn movers(&self) -> &[Mover] {
        &self.movers
    }

    /// Every mover's box at time `t_s`, in the order of [`Scene::movers`].
    ///
    /// ```
    /// use dastar_grid::{Aabb, Mover, Scene};
    /// use nalgebra::{Point3, Vector3};
    ///
    /// let bounds = Aabb::new(Point3::origin(), Point3::new(20.0, 20.0, 10.0))?;
    /// let mut scene = Scene::new(bounds, vec![])?;
    /// let path = vec![[0.0, 2.0, 10.0, 5.0], [9.0, 18.0, 10.0, 5.0]];
    /// scene.add_mover(Mover::new(Vector3::new(1.0, 1.0, 1.0), path)?);
    /// assert_eq!(scene.movers_at(4.5)?[0].to_array(), [9.5, 9.5, 4.5, 10.5, 10.5, 5.5]);
    /// assert_eq!(scene.voxelize(1.0)?.occupied_count(), 0, "movers are not voxelised");
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::NonFiniteTime`] when `t_s` is NaN or infinite.
    pub fn movers_at(&self, t_s: f64) -> Result<Vec<Aabb>> {
        self.movers.iter().map(|m| m.aabb_at(t_s)).collect()
    }

    /// Rasterises the scene's static obstacles onto a grid of `resolution_m`-metre cells,
    /// conservatively. Movers are left out: the grid is a snapshot, and a mover has no single
    /// place in it.
    ///
    /// The grid's origin is `bounds.min` and it has `ceil(extent / resolution_m)` cells per axis
    /// (at least 1; a ratio within 1e-9 of a whole number counts as that number, so 60 m at 1 m
    /// gives 60 cells), so it covers the bounds and may reach up to one cell past `bounds.max`.
    ///
    /// A cell is occupied iff it overlaps an obstacle with positive volume: an obstacle face lying
    /// exactly on a cell boundary does not mark the cell on the other side. A flat obstacle
    /// (`min == max` on some axis) marks the cells it lies in, taking cells as half-open
    /// `[i, i+1)` along its flat axis (the last cell also takes the grid's far face). Obstacles are
    /// clipped to the grid. Face positions within 1e-9 cells of a cell boundary are snapped to it.
    ///
    /// Each obstacle fills its index ranges directly, so the cost is the number of cells it marks,
    /// not cells × obstacles.
    ///
    /// ```
    /// use dastar_grid::{Aabb, GridIndex, Scene};
    /// use nalgebra::Point3;
    ///
    /// let bounds = Aabb::new(Point3::origin(), Point3::new(10.0, 10.0, 5.0))?;
    /// let building = Aabb::new(Point3::new(2.0, 2.0, 0.0), Point3::new(4.5, 3.0, 2.0))?;
    /// let grid = Scene::new(bounds, vec![building])?.voxelize(1.0)?;
    /// assert_eq!(grid.dims(), [10, 10, 5]);
    /// // x from 2 to 4.5 touches cells 2, 3 and 4; y from 2 to 3 only cell 2; z cells 0 and 1.
    /// assert_eq!(grid.occupied_count(), 3 * 1 * 2);
    /// assert!(grid.is_occupied(GridIndex::new(4, 2, 1)));
    /// assert!(!grid.is_occupied(GridIndex::new(2, 3, 0)), "the face y = 3 does not mark row 3");
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::InvalidResolution`] unless `resolution_m` is positive and finite;
    /// [`GridError::TooManyCells`] when the grid would be too large (checked before allocating).
    pub fn voxelize(&self, resolution_m: f64) -> Result<VoxelGrid> {
        rasterize(&self.bounds, &self.obstacles, resolution_m)
    }
}

fn check_bounds(bounds: &Aabb) -> Result<()> {
    if bounds.is_finite() && (0..3).all(|a| bounds.min[a] < bounds.max[a]) {
        Ok(())
    } else {
        Err(bounds
            .invalid("scene bounds (need finite corners and min < max on every axis)".to_owned()))
    }
}

fn check_obstacle(o: &Aabb, index: usize) -> Result<()> {
    if o.is_finite() && o.is_ordered() {
        Ok(())
    } else {
        Err(o.invalid(format!("obstacle {index}")))
    }
}

/// `x`, or the whole number it lies within [`SNAP_TOLERANCE_CELLS`] of.
fn snap(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() <= SNAP_TOLERANCE_CELLS * x.abs().max(1.0) {
        r
    } else {
        x
    }
}

/// Cells per axis of the grid covering `bounds` at `resolution_m`, checked (see
/// [`Scene::voxelize`]). `bounds` must already be valid.
pub(crate) fn grid_dims(bounds: &Aabb, resolution_m: f64) -> Result<[u32; 3]> {
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(GridError::InvalidResolution {
            value: resolution_m,
        });
    }
    let extent = bounds.extent();
    let mut dims = [0u64; 3];
    for (a, d) in dims.iter_mut().enumerate() {
        // `as` saturates; capping at u32::MAX + 1 keeps an absurd ratio refused just below (and
        // keeps `checked_cell_count`'s product of three dims within u128).
        let cells = snap(extent[a] / resolution_m).ceil().max(1.0) as u64;
        *d = cells.min(u64::from(u32::MAX) + 1);
    }
    checked_cell_count(dims)?;
    Ok([dims[0] as u32, dims[1] as u32, dims[2] as u32])
}

/// Inclusive cell range `[lo, hi]` covered along one axis by `[min, max]` (in cells relative to
/// the origin, `min ≤ max`) on an axis of `n` cells, or `None` when it misses the grid.
fn cell_range(min: f64, max: f64, n: u32) -> Option<(u32, u32)> {
    let (u, v) = (snap(min), snap(max));
    let n_f = f64::from(n);
    let (lo, hi) = if u < v {
        // Cells i with (i, i+1) ∩ (u, v) non-empty: i + 1 > u and i < v.
        (u.floor(), v.ceil() - 1.0)
    } else {
        // Flat: the half-open cell holding u, the last cell also holding the far face.
        if !(0.0..=n_f).contains(&u) {
            return None;
        }
        let c = u.floor().min(n_f - 1.0);
        (c, c)
    };
    let (lo, hi) = (lo.max(0.0), hi.min(n_f - 1.0));
    (lo <= hi).then_some((lo as u32, hi as u32))
}

/// Conservative rasterisation of `obstacles` onto the grid covering `bounds` (see
/// [`Scene::voxelize`]). `bounds` and `obstacles` must already be valid.
pub(crate) fn rasterize(bounds: &Aabb, obstacles: &[Aabb], resolution_m: f64) -> Result<VoxelGrid> {
    let dims = grid_dims(bounds, resolution_m)?;
    let mut grid = VoxelGrid::new(dims, resolution_m, bounds.min)?;
    let (nx, ny) = (dims[0] as usize, dims[1] as usize);
    'boxes: for o in obstacles {
        let mut ranges = [(0u32, 0u32); 3];
        for (a, r) in ranges.iter_mut().enumerate() {
            let rel_min = (o.min[a] - bounds.min[a]) / resolution_m;
            let rel_max = (o.max[a] - bounds.min[a]) / resolution_m;
            match cell_range(rel_min, rel_max, dims[a]) {
                Some(range) => *r = range,
                None => continue 'boxes,
            }
        }
        let [(i0, i1), (j0, j1), (k0, k1)] = ranges;
        for k in k0..=k1 {
            for j in j0..=j1 {
                let row = nx * (j as usize + ny * k as usize);
                grid.fill_flat_range(row + i0 as usize, (i1 - i0) as usize + 1, true);
            }
        }
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridIndex;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    fn bx(a: [f64; 6]) -> Aabb {
        Aabb::from_array(a).unwrap()
    }

    fn scene(bounds: [f64; 6], obstacles: &[[f64; 6]]) -> Scene {
        Scene::new(bx(bounds), obstacles.iter().map(|&o| bx(o)).collect()).unwrap()
    }

    fn occupied(grid: &VoxelGrid) -> Vec<[u32; 3]> {
        grid.occupied_cells().map(GridIndex::to_array).collect()
    }

    #[test]
    fn aabb_geometry() {
        let b = bx([0.0, 0.0, 0.0, 2.0, 4.0, 6.0]);
        assert_eq!(b.extent(), Vector3::new(2.0, 4.0, 6.0));
        assert_eq!(Aabb::from_array(b.to_array()).unwrap(), b);
        assert!(b.contains(&p(2.0, 4.0, 6.0)), "closed box");
        assert!(!b.contains(&p(2.0 + 1e-12, 1.0, 1.0)));
        assert_relative_eq!(b.distance_to(&p(1.0, 1.0, 1.0)), 0.0);
        assert_relative_eq!(b.distance_to(&p(5.0, 8.0, 3.0)), 5.0);
        assert_relative_eq!(b.distance_to(&p(-1.0, 2.0, 7.0)), 2f64.sqrt());
        assert!(b.intersects(&bx([1.0, 1.0, 1.0, 3.0, 3.0, 3.0])));
        assert!(
            !b.intersects(&bx([2.0, 0.0, 0.0, 3.0, 1.0, 1.0])),
            "touching faces"
        );
        assert!(
            !b.intersects(&bx([1.0, 1.0, 1.0, 1.0, 3.0, 3.0])),
            "flat box"
        );
    }

    #[test]
    fn aabb_with_nan_corner_is_refused() {
        let err = Aabb::new(p(f64::NAN, 0.0, 0.0), p(1.0, 1.0, 1.0)).unwrap_err();
        assert!(matches!(err, GridError::NonFinitePoint { .. }), "{err}");
        let err = Aabb::from_array([0.0, 0.0, 0.0, 1.0, f64::INFINITY, 1.0]).unwrap_err();
        assert!(matches!(err, GridError::NonFinitePoint { .. }), "{err}");
    }

    #[test]
    fn aabb_with_min_above_max_is_refused() {
        let err = Aabb::new(p(0.0, 2.0, 0.0), p(1.0, 1.0, 1.0)).unwrap_err();
        assert!(matches!(err, GridError::InvalidBox { .. }), "{err}");
        assert!(err.to_string().contains("[0.0, 2.0, 0.0]"), "{err}");
    }

    #[test]
    fn scene_bounds_need_positive_volume() {
        let flat = Aabb {
            min: p(0.0, 0.0, 0.0),
            max: p(1.0, 1.0, 0.0),
        };
        let err = Scene::new(flat, vec![]).unwrap_err();
        assert!(err.to_string().contains("scene bounds"), "{err}");
    }

    #[test]
    fn scene_refuses_a_malformed_obstacle_by_index() {
        let bounds = bx([0.0, 0.0, 0.0, 5.0, 5.0, 5.0]);
        let good = bx([1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
        // Public fields let a caller build a box `Aabb::new` would refuse.
        let nan = Aabb {
            min: p(0.0, f64::NAN, 0.0),
            max: p(1.0, 1.0, 1.0),
        };
        let err = Scene::new(bounds, vec![good, nan]).unwrap_err();
        assert!(err.to_string().contains("obstacle 1"), "{err}");
        let mut s = Scene::new(bounds, vec![good]).unwrap();
        let reversed = Aabb {
            min: p(3.0, 0.0, 0.0),
            max: p(1.0, 1.0, 1.0),
        };
        assert!(matches!(
            s.push(reversed),
            Err(GridError::InvalidBox { .. })
        ));
        assert_eq!(s.obstacles(), &[good]);
        s.push(bx([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])).unwrap();
        assert_eq!(s.obstacles().len(), 2);
    }

    #[test]
    fn dims_round_up_without_an_extra_cell_for_exact_ratios() {
        let s = scene([0.0, 0.0, 0.0, 60.0, 50.0, 20.0], &[]);
        assert_eq!(s.voxelize(1.0).unwrap().dims(), [60, 50, 20]);
        assert_eq!(s.voxelize(0.1).unwrap().dims(), [600, 500, 200]);
        assert_eq!(s.voxelize(7.0).unwrap().dims(), [9, 8, 3]);
        assert_eq!(s.voxelize(100.0).unwrap().dims(), [1, 1, 1]);
        let g = scene([-1.0, 2.0, 0.5, 1.0, 3.0, 1.0], &[])
            .voxelize(0.3)
            .unwrap();
        assert_eq!(g.dims(), [7, 4, 2]);
        assert_eq!(g.origin(), p(-1.0, 2.0, 0.5));
    }

    #[test]
    fn aligned_box_marks_exactly_its_cells() {
        let s = scene(
            [0.0, 0.0, 0.0, 10.0, 10.0, 10.0],
            &[[2.0, 3.0, 0.0, 4.0, 4.0, 1.0]],
        );
        assert_eq!(
            occupied(&s.voxelize(1.0).unwrap()),
            vec![[2, 3, 0], [3, 3, 0]]
        );
        // The same box at 0.5 m: 4 × 2 × 2 cells.
        let g = s.voxelize(0.5).unwrap();
        assert_eq!(g.occupied_count(), 16);
        assert!(g.is_occupied(GridIndex::new(4, 6, 0)) && g.is_occupied(GridIndex::new(7, 7, 1)));
        assert!(!g.is_occupied(GridIndex::new(8, 6, 0)) && !g.is_occupied(GridIndex::new(4, 8, 0)));
    }

    #[test]
    fn aligned_box_at_a_decimal_resolution_stays_on_its_cells() {
        // 0.3 / 0.1 is 2.9999999999999996 in floating point: snapping keeps cell 2 free.
        let s = scene(
            [0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            &[[0.3, 0.3, 0.3, 0.6, 0.6, 0.6]],
        );
        let g = s.voxelize(0.1).unwrap();
        assert_eq!(g.occupied_count(), 27);
        assert!(!g.is_occupied(GridIndex::new(2, 3, 3)) && !g.is_occupied(GridIndex::new(6, 3, 3)));
    }

    #[test]
    fn unaligned_box_marks_every_cell_it_touches() {
        let s = scene(
            [0.0, 0.0, 0.0, 10.0, 10.0, 10.0],
            &[[1.9, 2.1, 0.5, 3.1, 2.2, 0.6]],
        );
        assert_eq!(
            occupied(&s.voxelize(1.0).unwrap()),
            vec![[1, 2, 0], [2, 2, 0], [3, 2, 0]]
        );
    }

    #[test]
    fn a_face_on_a_cell_boundary_does_not_mark_the_neighbour() {
        let s = scene(
            [0.0, 0.0, 0.0, 4.0, 4.0, 4.0],
            &[[1.0, 1.0, 1.0, 2.0, 2.0, 2.0]],
        );
        assert_eq!(occupied(&s.voxelize(1.0).unwrap()), vec![[1, 1, 1]]);
    }

    #[test]
    fn flat_obstacles_mark_the_cells_they_lie_in() {
        // A wall at x = 2 (a cell boundary) lies in the half-open cell 2.
        let s = scene(
            [0.0, 0.0, 0.0, 4.0, 4.0, 4.0],
            &[[2.0, 0.5, 0.0, 2.0, 1.5, 1.0]],
        );
        assert_eq!(
            occupied(&s.voxelize(1.0).unwrap()),
            vec![[2, 0, 0], [2, 1, 0]]
        );
        // A point inside a cell, and a wall on the grid's far face.
        let s = scene(
            [0.0, 0.0, 0.0, 4.0, 4.0, 4.0],
            &[
                [0.5, 0.5, 0.5, 0.5, 0.5, 0.5],
                [4.0, 3.2, 3.2, 4.0, 3.4, 3.4],
            ],
        );
        assert_eq!(
            occupied(&s.voxelize(1.0).unwrap()),
            vec![[0, 0, 0], [3, 3, 3]]
        );
    }

    #[test]
    fn boxes_outside_the_bounds_are_clipped() {
        let s = scene(
            [0.0, 0.0, 0.0, 3.0, 3.0, 3.0],
            &[
                [-5.0, -5.0, -1.0, 0.5, 10.0, 0.5],
                [10.0, 10.0, 10.0, 12.0, 12.0, 12.0],
            ],
        );
        assert_eq!(
            occupied(&s.voxelize(1.0).unwrap()),
            vec![[0, 0, 0], [0, 1, 0], [0, 2, 0]]
        );
        // A box ending exactly at the min face touches nothing.
        let s = scene(
            [0.0, 0.0, 0.0, 3.0, 3.0, 3.0],
            &[[-2.0, 0.0, 0.0, 0.0, 3.0, 3.0]],
        );
        assert_eq!(s.voxelize(1.0).unwrap().occupied_count(), 0);
    }

    #[test]
    fn zero_negative_and_nan_resolutions_are_refused() {
        let s = scene([0.0, 0.0, 0.0, 3.0, 3.0, 3.0], &[]);
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(s.voxelize(r), Err(GridError::InvalidResolution { .. })),
                "resolution {r}"
            );
        }
    }

    #[test]
    fn absurd_resolution_is_refused_before_allocating() {
        let s = scene([0.0, 0.0, 0.0, 60.0, 50.0, 20.0], &[]);
        assert!(matches!(
            s.voxelize(1e-9),
            Err(GridError::TooManyCells { .. })
        ));
        assert!(matches!(
            s.voxelize(f64::MIN_POSITIVE),
            Err(GridError::TooManyCells { .. })
        ));
    }

    fn arb_box() -> impl Strategy<Value = [f64; 6]> {
        (
            prop::array::uniform3(-2.0f64..12.0),
            prop::array::uniform3(0.0f64..6.0),
        )
            .prop_map(|(lo, ext)| {
                [
                    lo[0],
                    lo[1],
                    lo[2],
                    lo[0] + ext[0],
                    lo[1] + ext[1],
                    lo[2] + ext[2],
                ]
            })
    }

    proptest! {
        #[test]
        fn rasterisation_is_conservative_and_tight(
            boxes in prop::collection::vec(arb_box(), 0..6),
            res in 0.2f64..3.0,
        ) {
            let s = scene([0.0, 0.0, 0.0, 10.0, 8.0, 6.0], &boxes);
            let g = s.voxelize(res).unwrap();
            let tol = 1e-7 * res;
            for flat in 0..g.cell_count() {
                let cell = g.cell_of_flat(flat);
                let centre = g.cell_center_unchecked(cell);
                let lo = centre - Vector3::repeat(0.5 * res);
                let hi = centre + Vector3::repeat(0.5 * res);
                let strictly_inside = s.obstacles().iter().any(|o| {
                    (0..3).all(|a| o.min[a] + tol < centre[a] && centre[a] < o.max[a] - tol)
                });
                let overlaps = s.obstacles().iter().any(|o| {
                    (0..3).all(|a| o.min[a] < hi[a] + tol && lo[a] - tol < o.max[a])
                });
                let overlaps_with_volume = s.obstacles().iter().any(|o| {
                    (0..3).all(|a| o.min[a] + tol < hi[a] && lo[a] < o.max[a] - tol)
                });
                if strictly_inside || overlaps_with_volume {
                    prop_assert!(g.is_occupied_flat(flat), "cell {} overlaps an obstacle but is free", cell);
                }
                if g.is_occupied_flat(flat) {
                    prop_assert!(overlaps, "cell {} is occupied but touches no obstacle", cell);
                }
            }
        }
    }
}
