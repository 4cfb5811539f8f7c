//! `Lidar` and `DepthCamera`: simulated range scans of a `VoxelGrid`, `Scene` or
//! `ObstacleWorld`, returned as a `Scan` of numpy arrays.

use std::sync::OnceLock;

use dastar::grid::{ObstacleWorld, Scene, VoxelGrid};
use dastar::quadsim::{
    DepthCamera, DepthCameraConfig, Lidar, LidarConfig, RayWorld, Scan, SensorPose,
};
use dastar::sensing::{IndexedGrid, ScanIndex, SensedWorld};
use numpy::{PyArray1, PyArrayDyn};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::convert::{Int, point3, points_array, tuple3, vectors_array, whole};
use crate::detach;
use crate::errors::PyDastarError;
use crate::grid::{PyScene, PyVoxelGrid};
use crate::world::PyObstacleWorld;

/// The true world a `world` argument names, held for a scan with the GIL released: a grid (with
/// its scan index) or an obstacle world by reference (both are immutable), a scene copied (a
/// Python `Scene` can gain movers, so it is not borrowed across the scan).
enum Sensed<'a> {
    Grid(&'a VoxelGrid, &'a OnceLock<ScanIndex>),
    Scene(Scene),
    Obstacles(&'a ObstacleWorld),
}

/// The true world `world` names: a `VoxelGrid`, `Scene` or `ObstacleWorld`.
fn sensed<'a>(world: &'a Bound<'_, PyAny>) -> PyResult<Sensed<'a>> {
    if let Ok(grid) = world.cast::<PyVoxelGrid>() {
        let grid = grid.get();
        return Ok(Sensed::Grid(&grid.inner, &grid.scan_index));
    }
    if let Ok(scene) = world.cast::<PyScene>() {
        return Ok(Sensed::Scene(scene.borrow().inner.clone()));
    }
    if let Ok(obstacles) = world.cast::<PyObstacleWorld>() {
        return Ok(Sensed::Obstacles(&obstacles.get().inner));
    }
    Err(PyTypeError::new_err(format!(
        "world must be a VoxelGrid, Scene or ObstacleWorld, got {}",
        world.get_type().name()?
    )))
}

/// Casts with the GIL released: `cast` runs one scan of `world` from `pose` at `t`.
fn scan_with<F>(
    py: Python<'_>,
    world: &Bound<'_, PyAny>,
    position: &Bound<'_, PyAny>,
    yaw_rad: f64,
    pitch_rad: f64,
    cast: F,
) -> PyResult<PyScan>
where
    F: Send + FnOnce(&dyn RayWorld, &SensorPose) -> dastar::quadsim::Result<Scan>,
{
    let world = sensed(world)?;
    let pose = SensorPose::new(point3(position, "position")?)
        .with_yaw(yaw_rad)
        .with_pitch(pitch_rad);
    let inner = detach(py, || -> Result<Scan, PyDastarError> {
        Ok(match &world {
            // A grid is scanned through its index, built by its first scan and kept: its
            // columns read every occupancy word twice, about 7 ms for the 1.5 × 10⁸ cells of a
            // 1 km city at 1 m (the blocks, once more, only for a pitched pose), more than a
            // scan. Its own index always has its dimensions, so `with_index` accepts it.
            Sensed::Grid(grid, index) => {
                let index = index.get_or_init(|| ScanIndex::new(grid));
                cast(&IndexedGrid::with_index(grid, index)?, &pose)?
            }
            Sensed::Scene(scene) => cast(&SensedWorld::Scene(scene), &pose)?,
            Sensed::Obstacles(obstacles) => cast(&SensedWorld::Obstacles(obstacles), &pose)?,
        })
    })?;
    Ok(PyScan { inner })
}

/// An angle in degrees as a repr shows it: to 1e-9°, so a setting given in whole degrees reads
/// back whole after its round trip through radians.
fn degrees_text(deg: f64) -> f64 {
    (deg * 1e9).round() / 1e9
}

/// A spinning multi-beam lidar (defaults: a 16-beam unit, 16 × 1024, ±15°, 100 m, 10 Hz).
#[pyclass(name = "Lidar", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyLidar {
    pub(crate) inner: Lidar,
}

#[pymethods]
impl PyLidar {
    #[new]
    #[pyo3(signature = (
        *, channels = Int::Fits(16), horizontal_samples = Int::Fits(1024),
        vertical_fov_deg = (-15.0, 15.0), range_m = 100.0, noise_std_m = 0.0,
        seed = Int::Fits(0), rate_hz = 10.0,
    ), text_signature = "(*, channels=16, horizontal_samples=1024, vertical_fov_deg=(-15.0, 15.0), \
        range_m=100.0, noise_std_m=0.0, seed=0, rate_hz=10.0)")]
    #[expect(
        clippy::too_many_arguments,
        reason = "the lidar's settings, keyword-only in Python"
    )]
    fn new(
        py: Python<'_>,
        channels: Int,
        horizontal_samples: Int,
        vertical_fov_deg: (f64, f64),
        range_m: f64,
        noise_std_m: f64,
        seed: Int,
        rate_hz: f64,
    ) -> PyResult<Self> {
        let config = LidarConfig {
            channels: whole(py, "channels", channels)?,
            horizontal_samples: whole(py, "horizontal_samples", horizontal_samples)?,
            vertical_fov_rad: [
                vertical_fov_deg.0.to_radians(),
                vertical_fov_deg.1.to_radians(),
            ],
            range_m,
            noise_std_m,
            seed: whole(py, "seed", seed)?,
            rate_hz,
        };
        Ok(Self {
            inner: detach(py, || Lidar::new(config))?,
        })
    }

    /// One revolution of `world` from `position`, at time `t` (s), rays cast in parallel with
    /// the GIL released.
    #[pyo3(signature = (world, position, *, yaw_rad = 0.0, pitch_rad = 0.0, t = 0.0))]
    fn scan(
        &self,
        py: Python<'_>,
        world: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        yaw_rad: f64,
        pitch_rad: f64,
        t: f64,
    ) -> PyResult<PyScan> {
        let lidar = &self.inner;
        scan_with(py, world, position, yaw_rad, pitch_rad, |w, pose| {
            lidar.scan(w, pose, t)
        })
    }

    /// Beams, stacked in elevation.
    #[getter]
    fn channels(&self) -> u32 {
        self.inner.config().channels
    }

    /// Rays per beam and revolution.
    #[getter]
    fn horizontal_samples(&self) -> u32 {
        self.inner.config().horizontal_samples
    }

    /// Elevation of the lowest and highest beam, degrees.
    #[getter]
    fn vertical_fov_deg(&self) -> (f64, f64) {
        let [low, high] = self.inner.config().vertical_fov_rad;
        (low.to_degrees(), high.to_degrees())
    }

    /// Range limit, metres.
    #[getter]
    fn range_m(&self) -> f64 {
        self.inner.config().range_m
    }

    /// Standard deviation of the range noise, metres.
    #[getter]
    fn noise_std_m(&self) -> f64 {
        self.inner.config().noise_std_m
    }

    /// Seed of the range noise.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.config().seed
    }

    /// Revolutions per second, Hz.
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.config().rate_hz
    }

    /// Rays per scan.
    #[getter]
    fn ray_count(&self) -> usize {
        self.inner.ray_count()
    }

    /// Unit ray directions in the sensor frame (x forward, y left, z up), `(R, 3)`, ray order.
    fn directions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vectors_array(py, self.inner.directions())
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        let (low, high) = self.vertical_fov_deg();
        let (low, high) = (degrees_text(low), degrees_text(high));
        format!(
            "Lidar(channels={}, horizontal_samples={}, vertical_fov_deg=({low}, {high}), \
             range_m={}, noise_std_m={}, seed={}, rate_hz={})",
            c.channels, c.horizontal_samples, c.range_m, c.noise_std_m, c.seed, c.rate_hz
        )
    }
}

/// A pinhole depth camera (defaults: 320 × 240, 90° horizontal field of view, 10 m, 30 Hz).
#[pyclass(name = "DepthCamera", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyDepthCamera {
    pub(crate) inner: DepthCamera,
}

#[pymethods]
impl PyDepthCamera {
    #[new]
    #[pyo3(signature = (
        *, width = Int::Fits(320), height = Int::Fits(240), horizontal_fov_deg = 90.0,
        range_m = 10.0, noise_std_m = 0.0, seed = Int::Fits(0), rate_hz = 30.0,
    ), text_signature = "(*, width=320, height=240, horizontal_fov_deg=90.0, range_m=10.0, \
        noise_std_m=0.0, seed=0, rate_hz=30.0)")]
    #[expect(
        clippy::too_many_arguments,
        reason = "the camera's settings, keyword-only in Python"
    )]
    fn new(
        py: Python<'_>,
        width: Int,
        height: Int,
        horizontal_fov_deg: f64,
        range_m: f64,
        noise_std_m: f64,
        seed: Int,
        rate_hz: f64,
    ) -> PyResult<Self> {
        let config = DepthCameraConfig {
            width_px: whole(py, "width", width)?,
            height_px: whole(py, "height", height)?,
            horizontal_fov_rad: horizontal_fov_deg.to_radians(),
            range_m,
            noise_std_m,
            seed: whole(py, "seed", seed)?,
            rate_hz,
        };
        Ok(Self {
            inner: detach(py, || DepthCamera::new(config))?,
        })
    }

    /// One frame of `world` from `position`, at time `t` (s), rays cast in parallel with the
    /// GIL released. Ray `i` is pixel `(row, col) = divmod(i, width)`, row 0 at the top.
    #[pyo3(signature = (world, position, *, yaw_rad = 0.0, pitch_rad = 0.0, t = 0.0))]
    fn scan(
        &self,
        py: Python<'_>,
        world: &Bound<'_, PyAny>,
        position: &Bound<'_, PyAny>,
        yaw_rad: f64,
        pitch_rad: f64,
        t: f64,
    ) -> PyResult<PyScan> {
        let camera = &self.inner;
        scan_with(py, world, position, yaw_rad, pitch_rad, |w, pose| {
            camera.scan(w, pose, t)
        })
    }

    /// The z-depth of each pixel of `scan` (range projected on the optical axis), `(R,)`.
    fn z_depths<'py>(&self, py: Python<'py>, scan: &PyScan) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let depths = detach(py, || self.inner.z_depths_m(&scan.inner))?;
        Ok(PyArray1::from_vec(py, depths))
    }

    /// Image width, pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.config().width_px
    }

    /// Image height, pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.inner.config().height_px
    }

    /// Horizontal field of view, degrees.
    #[getter]
    fn horizontal_fov_deg(&self) -> f64 {
        self.inner.config().horizontal_fov_rad.to_degrees()
    }

    /// Vertical field of view, degrees (square pixels).
    #[getter]
    fn vertical_fov_deg(&self) -> f64 {
        self.inner.vertical_fov_rad().to_degrees()
    }

    /// Focal length, pixels.
    #[getter]
    fn focal_length_px(&self) -> f64 {
        self.inner.focal_length_px()
    }

    /// Range limit along each ray, metres.
    #[getter]
    fn range_m(&self) -> f64 {
        self.inner.config().range_m
    }

    /// Standard deviation of the range noise, metres.
    #[getter]
    fn noise_std_m(&self) -> f64 {
        self.inner.config().noise_std_m
    }

    /// Seed of the range noise.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.config().seed
    }

    /// Frames per second, Hz.
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.config().rate_hz
    }

    /// Rays per scan, `width × height`.
    #[getter]
    fn ray_count(&self) -> usize {
        self.inner.ray_count()
    }

    /// Unit ray directions in the sensor frame (x forward, y left, z up), `(R, 3)`, ray order.
    fn directions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vectors_array(py, self.inner.directions())
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "DepthCamera(width={}, height={}, horizontal_fov_deg={}, range_m={}, \
             noise_std_m={}, seed={}, rate_hz={})",
            c.width_px,
            c.height_px,
            degrees_text(self.horizontal_fov_deg()),
            c.range_m,
            c.noise_std_m,
            c.seed,
            c.rate_hz
        )
    }
}

/// One scan: the returns, and every ray's range and return flag in the sensor's ray order.
#[pyclass(name = "Scan", module = "dastar_rs", frozen)]
#[derive(Clone, Debug)]
pub struct PyScan {
    inner: Scan,
}

#[pymethods]
impl PyScan {
    /// The returns, world ENU, metres, `(N, 3)` float64: one per ray with `hit`, in ray order.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        points_array(py, &self.inner.points)
    }

    /// Each ray's range along the ray, metres, `(R,)`; the range limit where `hit` is false.
    #[getter]
    fn ranges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.ranges_m)
    }

    /// Whether each ray met a surface within the range limit, `(R,)` bool.
    #[getter]
    fn hit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.inner.hit)
    }

    /// The sensor's position, metres.
    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        tuple3(self.inner.origin)
    }

    /// The time the world was seen at, s.
    #[getter]
    fn t(&self) -> f64 {
        self.inner.t_s
    }

    fn __len__(&self) -> usize {
        self.inner.ray_count()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scan(rays={}, returns={}, t={})",
            self.inner.ray_count(),
            self.inner.points.len(),
            self.inner.t_s
        )
    }
}
