//! The lidar scan the map-update benchmarks insert: 64 × 1024 rays, elevations −25° to +15°,
//! cast with `VoxelGrid::cast_ray` to 50 m; a return lies just inside the surface it hit, and a
//! ray with no return ends 60 m out, so it clears up to the range and marks nothing.

use dastar::grid::VoxelGrid;
use dastar::nalgebra::{Point3, Vector3};

/// Beams in elevation.
pub const CHANNELS: usize = 64;
/// Azimuth samples per beam.
pub const AZIMUTHS: usize = 1024;
/// The scan's range, metres.
pub const RANGE_M: f64 = 50.0;

/// The 65 536 points of one scan from `origin` in the true `grid`.
pub fn lidar_scan(grid: &VoxelGrid, origin: Point3<f64>) -> Vec<Point3<f64>> {
    let mut points = Vec::with_capacity(CHANNELS * AZIMUTHS);
    for c in 0..CHANNELS {
        let el = (-25.0 + 40.0 * c as f64 / (CHANNELS - 1) as f64).to_radians();
        for a in 0..AZIMUTHS {
            let az = (a as f64 * 360.0 / AZIMUTHS as f64 + 0.37).to_radians();
            let dir = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            let hit = grid
                .cast_ray(origin, origin + dir * RANGE_M)
                .expect("finite ray");
            points.push(hit.map_or(origin + dir * 60.0, |h| h.point + dir * 0.01));
        }
    }
    points
}
