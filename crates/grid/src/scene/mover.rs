//! [`Mover`]: a box obstacle whose centre follows a timed, piecewise-linear path.

use nalgebra::{Point3, Vector3};

use crate::{Aabb, GridError, Result};

/// A moving box obstacle: a box of fixed size whose centre follows a piecewise-linear path
/// through timed knots `[t_s, x, y, z]` (world frame, metres, seconds).
///
/// Between two knots the centre moves in a straight line at constant speed. Outside the knots'
/// time span:
///
/// - a path that does not loop ([`Mover::new`]) holds its end positions: before the first knot
///   the box stands at the first knot, after the last knot at the last one;
/// - a looped path ([`Mover::looped`]) repeats with period `last t − first t` for every `t`,
///   before the first knot too. It must end where it starts (its last knot's position is its
///   first's), so the box never jumps; a looped path of one knot stands still.
///
/// A mover is not voxelised: a [`VoxelGrid`](crate::VoxelGrid) is a snapshot, and
/// [`Scene::voxelize`](crate::Scene::voxelize) rasterises the static boxes only. Query a mover
/// where you need it at a time, with [`Mover::aabb_at`].
///
/// ```
/// use dastar_grid::Mover;
/// use nalgebra::{Point3, Vector3};
///
/// // A 2 × 2 × 1 m box driving 10 m along x in 5 s, then back, forever.
/// let knots = vec![[0.0, 0.0, 5.0, 3.0], [5.0, 10.0, 5.0, 3.0], [10.0, 0.0, 5.0, 3.0]];
/// let bus = Mover::looped(Vector3::new(2.0, 2.0, 1.0), knots)?;
/// assert_eq!(bus.period_s(), Some(10.0));
/// approx::assert_relative_eq!(bus.centre_at(2.5)?, Point3::new(5.0, 5.0, 3.0));
/// approx::assert_relative_eq!(bus.centre_at(17.5)?, Point3::new(5.0, 5.0, 3.0), epsilon = 1e-12);
/// let b = bus.aabb_at(5.0)?;
/// assert_eq!(b.to_array(), [9.0, 4.0, 2.5, 11.0, 6.0, 3.5]);
///
/// // Not looped: the box waits at its ends.
/// let once = Mover::new(Vector3::new(1.0, 1.0, 1.0), vec![[1.0, 0.0, 0.0, 0.0], [2.0, 4.0, 0.0, 0.0]])?;
/// assert_eq!(once.centre_at(-3.0)?, Point3::new(0.0, 0.0, 0.0));
/// assert_eq!(once.centre_at(9.0)?, Point3::new(4.0, 0.0, 0.0));
/// assert!(once.aabb_at(f64::NAN).is_err());
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Mover {
    size_m: Vector3<f64>,
    knots: Vec<[f64; 4]>,
    looped: bool,
}

impl Mover {
    /// A mover that follows `knots` (`[t_s, x, y, z]` of the box centre) once and holds its end
    /// positions before the first knot and after the last.
    ///
    /// # Errors
    /// [`GridError::InvalidMoverSize`] unless every edge of `size_m` is finite and `> 0`;
    /// [`GridError::EmptyMoverPath`] for no knots; [`GridError::NonFiniteMoverKnot`] naming the
    /// first knot with a NaN or infinite value; [`GridError::NonIncreasingMoverTime`] for the
    /// first knot whose time is not after the previous one's.
    pub fn new(size_m: Vector3<f64>, knots: Vec<[f64; 4]>) -> Result<Self> {
        Self::build(size_m, knots, false)
    }

    /// A mover that repeats `knots` with period `last t − first t`, for every time.
    ///
    /// # Errors
    /// As [`Mover::new`], and [`GridError::OpenMoverLoop`] when the last knot's position is not
    /// exactly the first's.
    pub fn looped(size_m: Vector3<f64>, knots: Vec<[f64; 4]>) -> Result<Self> {
        Self::build(size_m, knots, true)
    }

    /// [`Mover::new`] or [`Mover::looped`], as `looped` says.
    ///
    /// # Errors
    /// As [`Mover::looped`] when `looped`, else as [`Mover::new`].
    pub fn build(size_m: Vector3<f64>, knots: Vec<[f64; 4]>, looped: bool) -> Result<Self> {
        if !size_m.iter().all(|s| s.is_finite() && *s > 0.0) {
            return Err(GridError::InvalidMoverSize {
                size_m: size_m.into(),
            });
        }
        let (Some(first), Some(last)) = (knots.first(), knots.last()) else {
            return Err(GridError::EmptyMoverPath);
        };
        for (index, knot) in knots.iter().enumerate() {
            if !knot.iter().all(|v| v.is_finite()) {
                return Err(GridError::NonFiniteMoverKnot { index, knot: *knot });
            }
            if index > 0 {
                let previous_t_s = knots[index - 1][0];
                if knot[0] <= previous_t_s {
                    return Err(GridError::NonIncreasingMoverTime {
                        index,
                        t_s: knot[0],
                        previous_t_s,
                    });
                }
            }
        }
        if looped && first[1..] != last[1..] {
            return Err(GridError::OpenMoverLoop {
                first: [first[1], first[2], first[3]],
                last: [last[1], last[2], last[3]],
            });
        }
        Ok(Self {
            size_m,
            knots,
            looped,
        })
    }

    /// Edge lengths of the box along x, y and z, metres.
    pub fn size_m(&self) -> Vector3<f64> {
        self.size_m
    }

    /// The knots `[t_s, x, y, z]` of the box centre, times strictly increasing.
    pub fn knots(&self) -> &[[f64; 4]] {
        &self.knots
    }

    /// Whether the path repeats (see [`Mover::looped`]).
    pub fn is_looped(&self) -> bool {
        self.looped
    }

    /// The period of a looped path, `last t − first t` seconds (0 for one knot); `None` when the
    /// path does not loop.
    pub fn period_s(&self) -> Option<f64> {
        self.looped.then(|| self.end_s() - self.start_s())
    }

    /// The first knot's time, seconds.
    pub fn start_s(&self) -> f64 {
        self.knots[0][0]
    }

    /// The last knot's time, seconds.
    pub fn end_s(&self) -> f64 {
        self.knots[self.knots.len() - 1][0]
    }

    /// The box centre at time `t_s`.
    ///
    /// # Errors
    /// [`GridError::NonFiniteTime`] when `t_s` is NaN or infinite.
    pub fn centre_at(&self, t_s: f64) -> Result<Point3<f64>> {
        if !t_s.is_finite() {
            return Err(GridError::NonFiniteTime { t_s });
        }
        let (t0, t1) = (self.start_s(), self.end_s());
        let t = match self.period_s() {
            Some(period) if period > 0.0 => t0 + (t_s - t0).rem_euclid(period),
            _ => t_s,
        };
        let centre = |k: &[f64; 4]| Point3::new(k[1], k[2], k[3]);
        if t <= t0 {
            return Ok(centre(&self.knots[0]));
        }
        if t >= t1 {
            return Ok(centre(&self.knots[self.knots.len() - 1]));
        }
        // t0 < t < t1: the segment [i − 1, i] with t_{i−1} ≤ t < t_i, 1 ≤ i < len.
        let i = self.knots.partition_point(|k| k[0] <= t);
        let (a, b) = (&self.knots[i - 1], &self.knots[i]);
        let s = (t - a[0]) / (b[0] - a[0]);
        Ok(centre(a) + (centre(b) - centre(a)) * s)
    }

    /// The box at time `t_s`: its centre ([`Mover::centre_at`]) ± half its size.
    ///
    /// # Errors
    /// [`GridError::NonFiniteTime`] when `t_s` is NaN or infinite.
    pub fn aabb_at(&self, t_s: f64) -> Result<Aabb> {
        let c = self.centre_at(t_s)?;
        Ok(self.aabb_around(&c))
    }

    /// The smallest box holding the mover at every time: the knots' bounds grown by half the
    /// size (the centre moves along straight segments between knots, inside their bounds).
    pub fn swept_aabb(&self) -> Aabb {
        let mut min = Point3::from([f64::INFINITY; 3]);
        let mut max = Point3::from([f64::NEG_INFINITY; 3]);
        for k in &self.knots {
            for a in 0..3 {
                min[a] = min[a].min(k[a + 1]);
                max[a] = max[a].max(k[a + 1]);
            }
        }
        let half = self.size_m * 0.5;
        Aabb {
            min: min - half,
            max: max + half,
        }
    }

    fn aabb_around(&self, c: &Point3<f64>) -> Aabb {
        let half = self.size_m * 0.5;
        Aabb {
            min: c - half,
            max: c + half,
        }
    }
}

#[cfg(test)]
mod tests;
