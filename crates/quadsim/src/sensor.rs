//! Simulated range sensors: a spinning multi-beam [`Lidar`] and a pinhole [`DepthCamera`].
//!
//! A sensor casts a fixed fan of rays from its pose into a [`RayWorld`] (the true map: the
//! `dastar` facade implements it for voxel grids and box scenes) and returns a [`Scan`].
//!
//! # Frames
//!
//! The world is ENU (x east, y north, z up), metres. A [`SensorPose`] is a position plus a yaw
//! about world z, measured from +x toward +y, and a pitch, positive nose up. The sensor's own frame
//! is FLU: x forward (the lidar's azimuth 0 and the camera's optical axis), y left, z up; at yaw 0
//! and pitch 0 it coincides with the world axes.
//!
//! # Ranges and returns
//!
//! Every range is a distance along its ray, metres, from the sensor's position (for the depth
//! camera too: its range limit and its `ranges_m` are ray lengths, not z-depths; a pixel's
//! z-depth is its range times the cosine of the ray's angle to the optical axis, see
//! [`DepthCamera::z_depths_m`]). A ray with no surface within the sensor's range has
//! `hit = false` and range equal to the range limit, and adds no point to [`Scan::points`].
//! A sensor inside an obstacle sees it at range 0.
//!
//! # Noise and determinism
//!
//! Gaussian range noise of standard deviation `noise_std_m` is added to each return and the
//! result clamped to `[0, range_m]`. The noise of ray `i` is drawn from a counter-based
//! generator keyed by the sensor's seed, the scan's time and `i` alone, so a scan is the same
//! bits whatever the number of threads and in whatever order the rays are cast, and two scans at
//! different times get independent noise. Rays are cast in parallel with rayon, on the current
//! thread pool.
//!
//! ```
//! use dastar_quadsim::{Lidar, LidarConfig, RayWorld, SensorPose};
//! use nalgebra::{Point3, Vector3};
//!
//! /// The ground plane z = 0.
//! struct Ground;
//! impl RayWorld for Ground {
//!     fn first_hit(&self, origin: &Point3<f64>, dir: &Vector3<f64>, max_m: f64, _t_s: f64) -> Option<f64> {
//!         let d = -origin.z / dir.z;
//!         (dir.z < 0.0 && d <= max_m).then_some(d)
//!     }
//! }
//!
//! let lidar = Lidar::new(LidarConfig::default())?; // 16 × 1024, ±15°, 100 m, 10 Hz
//! let scan = lidar.scan(&Ground, &SensorPose::new(Point3::new(0.0, 0.0, 1.5)), 0.0)?;
//! assert_eq!(scan.ranges_m.len(), 16 * 1024);
//! // The eight channels below the horizon see the ground; the others see nothing.
//! assert_eq!(scan.points.len(), 8 * 1024);
//! assert!(scan.points.iter().all(|p| p.z.abs() < 1e-9));
//! assert!(scan.ranges_m.iter().zip(&scan.hit).all(|(&r, &h)| h || r == 100.0));
//! # Ok::<(), dastar_quadsim::SimError>(())
//! ```

mod camera;
mod cast;
mod lidar;
mod noise;
#[cfg(test)]
mod tests;

use nalgebra::{Point3, Rotation3, Vector3};

use crate::{Result, SimError};

pub use camera::{DepthCamera, DepthCameraConfig};
pub use lidar::{Lidar, LidarConfig};

/// The most rays one scan may cast (2²⁴, a 4096 × 4096 image), checked before allocating.
pub const MAX_SCAN_RAYS: u64 = 1 << 24;

/// The true world a sensor sees: where a ray first meets a surface.
///
/// `Sync` because a scan casts its rays from several threads at once.
pub trait RayWorld: Sync {
    /// The distance along the ray from `origin` in the unit direction `direction` to the first
    /// surface within `max_range_m`, at time `t_s` (for worlds with moving parts), or `None` when
    /// there is none. An origin inside an obstacle gives `Some(0.0)`.
    fn first_hit(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_range_m: f64,
        t_s: f64,
    ) -> Option<f64>;

    /// [`first_hit`](Self::first_hit) for each of `directions` (unit vectors) from one
    /// `origin`, written to `hits` in the same order (`hits.len() == directions.len()`).
    ///
    /// A sensor passes together the rays of one lidar azimuth (every beam) or one depth-camera
    /// column (every row). When the sensor is level they share their horizontal direction, a
    /// vertical fan that a world may cast faster than ray by ray. The answers must be those of
    /// `first_hit`, ray by ray; the default is that loop.
    fn first_hits(
        &self,
        origin: &Point3<f64>,
        directions: &[Vector3<f64>],
        max_range_m: f64,
        t_s: f64,
        hits: &mut [Option<f64>],
    ) {
        debug_assert_eq!(directions.len(), hits.len());
        for (direction, hit) in directions.iter().zip(hits) {
            *hit = self.first_hit(origin, direction, max_range_m, t_s);
        }
    }
}

/// Where a sensor is and where it looks (see the [module docs](self) for the frames).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorPose {
    /// The sensor's position, world ENU, metres.
    pub position: Point3<f64>,
    /// Heading about world z, from +x toward +y, radians.
    pub yaw_rad: f64,
    /// Pitch, positive nose up, radians.
    pub pitch_rad: f64,
}

impl SensorPose {
    /// A sensor at `position` looking along +x, level.
    pub fn new(position: Point3<f64>) -> Self {
        Self {
            position,
            yaw_rad: 0.0,
            pitch_rad: 0.0,
        }
    }

    /// The same pose with heading `yaw_rad`.
    #[must_use]
    pub fn with_yaw(mut self, yaw_rad: f64) -> Self {
        self.yaw_rad = yaw_rad;
        self
    }

    /// The same pose with pitch `pitch_rad` (positive nose up).
    #[must_use]
    pub fn with_pitch(mut self, pitch_rad: f64) -> Self {
        self.pitch_rad = pitch_rad;
        self
    }

    /// The rotation taking sensor-frame (FLU) directions to the world: yaw about world z after
    /// pitch about the sensor's y axis (a rotation of `−pitch`, since y points left).
    pub fn world_from_sensor(&self) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), self.yaw_rad)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), -self.pitch_rad)
    }

    /// `Ok` when the position and both angles are finite.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the first non-finite field.
    pub fn validate(&self) -> Result<()> {
        let fields = [
            ("sensor position x", self.position.x),
            ("sensor position y", self.position.y),
            ("sensor position z", self.position.z),
            ("sensor yaw_rad", self.yaw_rad),
            ("sensor pitch_rad", self.pitch_rad),
        ];
        for (name, value) in fields {
            if !value.is_finite() {
                return Err(SimError::InvalidInput {
                    name,
                    reason: format!("must be finite, got {value}"),
                });
            }
        }
        Ok(())
    }
}

/// One scan: every ray's range and return flag, in the sensor's ray order, and the points hit.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// The sensor's position, world ENU, metres.
    pub origin: Point3<f64>,
    /// The time the world was seen at, s.
    pub t_s: f64,
    /// The returns, world ENU, metres: one per ray with `hit[i]`, in ray order.
    pub points: Vec<Point3<f64>>,
    /// Each ray's range along the ray, metres; the range limit where there is no return.
    pub ranges_m: Vec<f64>,
    /// Whether each ray met a surface within the range limit.
    pub hit: Vec<bool>,
}

impl Scan {
    /// The number of rays cast.
    pub fn ray_count(&self) -> usize {
        self.ranges_m.len()
    }
}

/// The number of rays of an `a × b` pattern, when it is at most [`MAX_SCAN_RAYS`].
fn check_ray_count(name: &'static str, a: u32, b: u32) -> Result<usize> {
    let rays = u64::from(a) * u64::from(b);
    if rays > MAX_SCAN_RAYS {
        return Err(SimError::InvalidInput {
            name,
            reason: format!("{a} × {b} = {rays} rays, more than {MAX_SCAN_RAYS}"),
        });
    }
    Ok(rays as usize)
}
