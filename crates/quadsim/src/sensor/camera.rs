//! A pinhole depth camera.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::cast::{Fan, cast};
use super::{RayWorld, Scan, SensorPose, check_ray_count};
use crate::check::{non_negative, positive};
use crate::{Result, SimError};

/// Settings of a [`DepthCamera`]. The defaults are those of a small stereo or time-of-flight
/// depth camera (QVGA, 90°, 10 m, 30 Hz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthCameraConfig {
    /// Image width, pixels. Default 320.
    pub width_px: u32,
    /// Image height, pixels. Default 240.
    pub height_px: u32,
    /// Horizontal field of view, radians, in `(0, π)`; pixels are square, so the vertical field
    /// of view follows from it and the aspect ratio. Default 90°.
    pub horizontal_fov_rad: f64,
    /// Range limit along each ray, metres. Default 10.
    pub range_m: f64,
    /// Standard deviation of the Gaussian range noise, metres. Default 0 (exact ranges).
    pub noise_std_m: f64,
    /// Seed of the range noise. Default 0.
    pub seed: u64,
    /// Frames per second, Hz. Default 30.
    pub rate_hz: f64,
}

impl Default for DepthCameraConfig {
    fn default() -> Self {
        Self {
            width_px: 320,
            height_px: 240,
            horizontal_fov_rad: 90.0f64.to_radians(),
            range_m: 10.0,
            noise_std_m: 0.0,
            seed: 0,
            rate_hz: 30.0,
        }
    }
}

impl DepthCameraConfig {
    /// `Ok` when every setting is in range.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the setting and its value: a zero width or height, more
    /// than [`MAX_SCAN_RAYS`](super::MAX_SCAN_RAYS) pixels, a field of view outside `(0, π)`, a
    /// range or rate that is not finite and positive, or a noise that is not finite and
    /// non-negative.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("depth camera width_px", self.width_px),
            ("depth camera height_px", self.height_px),
        ] {
            if value == 0 {
                return Err(SimError::InvalidInput {
                    name,
                    reason: "must be at least 1, got 0".into(),
                });
            }
        }
        check_ray_count(
            "depth camera width_px × height_px",
            self.width_px,
            self.height_px,
        )?;
        let fov = self.horizontal_fov_rad;
        if !(fov > 0.0 && fov < PI) {
            return Err(SimError::InvalidInput {
                name: "depth camera horizontal_fov_rad",
                reason: format!("must lie in (0, π), got {fov}"),
            });
        }
        positive("depth camera range_m", self.range_m)?;
        non_negative("depth camera noise_std_m", self.noise_std_m)?;
        positive("depth camera rate_hz", self.rate_hz)
    }
}

/// A pinhole depth camera looking along the sensor's forward axis.
///
/// Ray `i` is the pixel in row `i / width_px` (0 at the top of the image) and column
/// `i % width_px` (0 at the left), cast through the pixel's centre. The focal length is
/// `width_px / 2 / tan(horizontal_fov / 2)` pixels on both axes. Ranges are along the ray (see
/// the [module docs](super)); [`DepthCamera::z_depths_m`] gives the z-depth image.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthCamera {
    config: DepthCameraConfig,
    /// Unit ray directions, sensor frame, in ray order.
    directions: Vec<Vector3<f64>>,
}

impl DepthCamera {
    /// A depth camera with `config`.
    ///
    /// # Errors
    /// As [`DepthCameraConfig::validate`].
    pub fn new(config: DepthCameraConfig) -> Result<Self> {
        config.validate()?;
        let (w, h) = (config.width_px, config.height_px);
        let focal_px = focal_length_px(&config);
        let mut directions = Vec::with_capacity(w as usize * h as usize);
        for row in 0..h {
            let up = (0.5 * f64::from(h) - (f64::from(row) + 0.5)) / focal_px;
            for col in 0..w {
                let left = (0.5 * f64::from(w) - (f64::from(col) + 0.5)) / focal_px;
                directions.push(Vector3::new(1.0, left, up).normalize());
            }
        }
        Ok(Self { config, directions })
    }

    /// The settings.
    pub fn config(&self) -> &DepthCameraConfig {
        &self.config
    }

    /// Rays per scan, `width_px × height_px`.
    pub fn ray_count(&self) -> usize {
        self.directions.len()
    }

    /// Time between frames, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.config.rate_hz
    }

    /// The focal length, pixels.
    pub fn focal_length_px(&self) -> f64 {
        focal_length_px(&self.config)
    }

    /// The vertical field of view, radians.
    pub fn vertical_fov_rad(&self) -> f64 {
        2.0 * (0.5 * f64::from(self.config.height_px) / self.focal_length_px()).atan()
    }

    /// Unit ray directions in the sensor frame (FLU), in ray order.
    pub fn directions(&self) -> &[Vector3<f64>] {
        &self.directions
    }

    /// The z-depth of each pixel of `scan`, metres: its range projected on the optical axis.
    /// Pixels without a return keep the projection of the range limit.
    ///
    /// # Errors
    /// [`SimError::LengthMismatch`] when `scan` has another number of rays than this camera.
    pub fn z_depths_m(&self, scan: &Scan) -> Result<Vec<f64>> {
        if scan.ranges_m.len() != self.directions.len() {
            return Err(SimError::LengthMismatch {
                name: "scan ranges_m",
                expected: self.directions.len(),
                found: scan.ranges_m.len(),
            });
        }
        Ok(scan
            .ranges_m
            .iter()
            .zip(&self.directions)
            .map(|(range, d)| range * d.x)
            .collect())
    }

    /// One frame from `pose` in `world` as it is at `t_s`, rays cast in parallel.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] when the pose or `t_s` is not finite.
    pub fn scan<W: RayWorld + ?Sized>(
        &self,
        world: &W,
        pose: &SensorPose,
        t_s: f64,
    ) -> Result<Scan> {
        let fan = Fan {
            directions: &self.directions,
            stride: self.config.width_px as usize,
            range_m: self.config.range_m,
            noise_std_m: self.config.noise_std_m,
            seed: self.config.seed,
        };
        cast(&fan, world, pose, t_s)
    }
}

/// The focal length of `config`, pixels.
fn focal_length_px(config: &DepthCameraConfig) -> f64 {
    0.5 * f64::from(config.width_px) / (0.5 * config.horizontal_fov_rad).tan()
}
