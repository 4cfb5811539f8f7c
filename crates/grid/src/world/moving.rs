//! Moving boxes in an [`ObstacleWorld`]: adding them, their boxes at a time, and the clearance
//! of a point at a time against static and moving boxes together.
//!
//! Movers are few and change place with time, so they are kept in a list beside the static
//! hierarchy and scanned linearly. [`ObstacleWorld::certify`] certifies against the static boxes
//! only: a curve has no time until it is given a speed profile.

use nalgebra::Point3;

use super::{ObstacleWorld, within_range};
use crate::{Aabb, GridError, Mover, Result};

/// Which obstacle a time-dependent query found: a static box or a mover.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ObstacleId {
    /// A static box: its index in [`ObstacleWorld::boxes`].
    Static(usize),
    /// A moving box: its index in [`ObstacleWorld::movers`].
    Mover(usize),
}

impl ObstacleWorld {
    /// Adds a moving box.
    ///
    /// # Errors
    /// [`GridError::CoordinateOutOfRange`] when its size or a knot's position lies beyond
    /// [`MAX_COORDINATE_M`]; the world is then unchanged.
    ///
    /// [`MAX_COORDINATE_M`]: super::MAX_COORDINATE_M
    pub fn add_mover(&mut self, mover: Mover) -> Result<()> {
        let index = self.movers.len();
        within_range(|| format!("mover {index} size"), mover.size_m().iter())?;
        for (k, knot) in mover.knots().iter().enumerate() {
            within_range(|| format!("mover {index} knot {k}"), knot[1..].iter())?;
        }
        self.movers.push(mover);
        Ok(())
    }

    /// The moving boxes, in the order they were added.
    pub fn movers(&self) -> &[Mover] {
        &self.movers
    }

    /// Every mover's box at time `t_s`, in the order of [`ObstacleWorld::movers`].
    ///
    /// # Errors
    /// [`GridError::NonFiniteTime`] when `t_s` is NaN or infinite.
    pub fn movers_at(&self, t_s: f64) -> Result<Vec<Aabb>> {
        self.movers.iter().map(|m| m.aabb_at(t_s)).collect()
    }

    /// The distance from `p` to the nearest obstacle at time `t_s`, static boxes and movers at
    /// their place then, metres, and which obstacle it is; 0 inside or on a box. On a tie the
    /// static box is reported. `None` when the world holds neither boxes nor movers.
    ///
    /// ```
    /// use dastar_grid::{Aabb, Mover, ObstacleId, ObstacleWorld};
    /// use nalgebra::{Point3, Vector3};
    ///
    /// let wall = Aabb::new(Point3::new(10.0, -5.0, 0.0), Point3::new(11.0, 5.0, 10.0))?;
    /// let mut world = ObstacleWorld::from_boxes(&[wall])?;
    /// // A 1 m cube crossing the origin along y at 1 m/s.
    /// let path = vec![[0.0, 0.0, -5.0, 2.0], [10.0, 0.0, 5.0, 2.0]];
    /// world.add_mover(Mover::new(Vector3::repeat(1.0), path)?)?;
    /// let p = Point3::new(0.0, 0.0, 2.0);
    /// let (d, id) = world.distance_to_nearest_at(&p, 5.0)?.unwrap();
    /// assert_eq!((d, id), (0.0, ObstacleId::Mover(0)), "the cube is on the point");
    /// let (d, id) = world.distance_to_nearest_at(&p, 0.0)?.unwrap();
    /// assert_eq!((d, id), (4.5, ObstacleId::Mover(0)));
    /// let (d, id) = world.distance_to_nearest_at(&p, 20.0)?.unwrap();
    /// assert_eq!((d, id), (4.5, ObstacleId::Mover(0)), "held at its last knot");
    /// let far = Point3::new(9.0, 0.0, 2.0);
    /// assert_eq!(world.distance_to_nearest_at(&far, 5.0)?, Some((1.0, ObstacleId::Static(0))));
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::NonFinitePoint`] when `p` is not finite; [`GridError::NonFiniteTime`] when
    /// `t_s` is NaN or infinite.
    pub fn distance_to_nearest_at(
        &self,
        p: &Point3<f64>,
        t_s: f64,
    ) -> Result<Option<(f64, ObstacleId)>> {
        crate::voxel::check_finite("point", p)?;
        if !t_s.is_finite() {
            return Err(GridError::NonFiniteTime { t_s });
        }
        let mut best = self
            .distance_to_nearest(p)
            .map(|(d, i)| (d, ObstacleId::Static(i)));
        for (i, m) in self.movers.iter().enumerate() {
            let d = m.aabb_at(t_s)?.distance_to(p);
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, ObstacleId::Mover(i)));
            }
        }
        Ok(best)
    }
}

#[cfg(test)]
mod tests;
