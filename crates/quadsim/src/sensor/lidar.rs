//! A spinning multi-beam lidar.

use std::f64::consts::{FRAC_PI_2, TAU};

use nalgebra::Vector3;

use super::cast::{Fan, cast};
use super::{RayWorld, Scan, SensorPose, check_ray_count};
use crate::check::{non_negative, positive};
use crate::{Result, SimError};

/// Settings of a [`Lidar`]. The defaults are those of a 16-beam unit (Velodyne VLP-16 class).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LidarConfig {
    /// Beams, stacked in elevation. Default 16.
    pub channels: u32,
    /// Rays per beam and revolution, evenly spaced in azimuth. Default 1024.
    pub horizontal_samples: u32,
    /// Elevation of the lowest and the highest beam, radians, within `[−π/2, π/2]`; beams are
    /// evenly spaced between them (one beam lies midway). Default `[−15°, 15°]`.
    pub vertical_fov_rad: [f64; 2],
    /// Range limit, metres. Default 100.
    pub range_m: f64,
    /// Standard deviation of the Gaussian range noise, metres. Default 0 (exact ranges).
    pub noise_std_m: f64,
    /// Seed of the range noise. Default 0.
    pub seed: u64,
    /// Revolutions per second, Hz; a scan is one revolution. Default 10.
    pub rate_hz: f64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self {
            channels: 16,
            horizontal_samples: 1024,
            vertical_fov_rad: [(-15.0f64).to_radians(), 15.0f64.to_radians()],
            range_m: 100.0,
            noise_std_m: 0.0,
            seed: 0,
            rate_hz: 10.0,
        }
    }
}

impl LidarConfig {
    /// `Ok` when every setting is in range.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`] naming the setting and its value: no channels or samples, more
    /// than [`MAX_SCAN_RAYS`](super::MAX_SCAN_RAYS) rays, a field of view that is not finite,
    /// leaves `[−π/2, π/2]` or has its bounds reversed, a range or rate that is not finite and
    /// positive, or a noise that is not finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("lidar channels", self.channels),
            ("lidar horizontal_samples", self.horizontal_samples),
        ] {
            if value == 0 {
                return Err(SimError::InvalidInput {
                    name,
                    reason: "must be at least 1, got 0".into(),
                });
            }
        }
        check_ray_count(
            "lidar channels × horizontal_samples",
            self.channels,
            self.horizontal_samples,
        )?;
        let [low, high] = self.vertical_fov_rad;
        let within = |a: f64| (-FRAC_PI_2..=FRAC_PI_2).contains(&a);
        if !(within(low) && within(high) && low <= high) {
            return Err(SimError::InvalidInput {
                name: "lidar vertical_fov_rad",
                reason: format!("must be finite with −π/2 ≤ low ≤ high ≤ π/2, got [{low}, {high}]"),
            });
        }
        positive("lidar range_m", self.range_m)?;
        non_negative("lidar noise_std_m", self.noise_std_m)?;
        positive("lidar rate_hz", self.rate_hz)
    }
}

/// A spinning multi-beam lidar: `channels` beams in elevation, each sampled at
/// `horizontal_samples` azimuths per revolution.
///
/// Ray `i` is beam `i / horizontal_samples` (0 the lowest) at azimuth sample
/// `i % horizontal_samples`, whose azimuth is `sample · 2π / horizontal_samples` from the sensor's
/// forward axis toward its left. Every ray of a scan sees the world at the scan's time. See the
/// [module docs](super) for frames, ranges and noise.
///
/// ```
/// use dastar_quadsim::{Lidar, LidarConfig, RayWorld, SensorPose};
/// use nalgebra::{Point3, Vector3};
///
/// /// A wall x = 10 m.
/// struct Wall;
/// impl RayWorld for Wall {
///     fn first_hit(&self, o: &Point3<f64>, d: &Vector3<f64>, max_m: f64, _t_s: f64) -> Option<f64> {
///         let t = (10.0 - o.x) / d.x;
///         (d.x > 0.0 && t <= max_m).then_some(t)
///     }
/// }
///
/// let lidar = Lidar::new(LidarConfig { channels: 3, horizontal_samples: 8, ..LidarConfig::default() })?;
/// let scan = lidar.scan(&Wall, &SensorPose::new(Point3::new(4.0, 0.0, 1.0)), 0.0)?;
/// // Ray 8 + 0: the middle beam, level, straight ahead.
/// assert!((scan.ranges_m[8] - 6.0).abs() < 1e-12);
/// // Azimuth samples 2 to 6 point sideways or back and see nothing within 100 m.
/// assert!(!scan.hit[8 + 4] && scan.ranges_m[8 + 4] == 100.0);
/// assert_eq!(scan.points.len(), 3 * 3); // samples 7, 0 and 1 of each beam
/// # Ok::<(), dastar_quadsim::SimError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Lidar {
    config: LidarConfig,
    /// Unit ray directions, sensor frame, in ray order.
    directions: Vec<Vector3<f64>>,
}

impl Lidar {
    /// A lidar with `config`.
    ///
    /// # Errors
    /// As [`LidarConfig::validate`].
    pub fn new(config: LidarConfig) -> Result<Self> {
        config.validate()?;
        let (channels, samples) = (config.channels, config.horizontal_samples);
        let mut directions = Vec::with_capacity(channels as usize * samples as usize);
        for channel in 0..channels {
            let (sin_el, cos_el) = elevation(&config, channel).sin_cos();
            for sample in 0..samples {
                let (sin_az, cos_az) = (f64::from(sample) * TAU / f64::from(samples)).sin_cos();
                directions.push(Vector3::new(cos_el * cos_az, cos_el * sin_az, sin_el));
            }
        }
        Ok(Self { config, directions })
    }

    /// The settings.
    pub fn config(&self) -> &LidarConfig {
        &self.config
    }

    /// Rays per scan, `channels × horizontal_samples`.
    pub fn ray_count(&self) -> usize {
        self.directions.len()
    }

    /// Time between scans, s (one revolution).
    pub fn period_s(&self) -> f64 {
        1.0 / self.config.rate_hz
    }

    /// Elevation of beam `channel` (0 the lowest), radians.
    pub fn elevation_rad(&self, channel: u32) -> f64 {
        elevation(&self.config, channel)
    }

    /// Unit ray directions in the sensor frame (FLU), in ray order.
    pub fn directions(&self) -> &[Vector3<f64>] {
        &self.directions
    }

    /// One revolution from `pose` in `world` as it is at `t_s`, rays cast in parallel.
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
            stride: self.config.horizontal_samples as usize,
            range_m: self.config.range_m,
            noise_std_m: self.config.noise_std_m,
            seed: self.config.seed,
        };
        cast(&fan, world, pose, t_s)
    }
}

/// Elevation of beam `channel` of `config`, radians.
fn elevation(config: &LidarConfig, channel: u32) -> f64 {
    let [low, high] = config.vertical_fov_rad;
    if config.channels == 1 {
        return 0.5 * (low + high);
    }
    low + (high - low) * f64::from(channel) / f64::from(config.channels - 1)
}
