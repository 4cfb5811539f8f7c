//! A city-like voxel grid for the inflation benchmark and the `inflate_city` example: square
//! blocks of `BLOCK_M` metres between streets `STREET_M` wide, each block one building of a
//! seeded random height. Built row by row with `fill_flat_range`, never as one `bool` per cell.

use dastar_grid::VoxelGrid;
use dastar_grid::nalgebra::Point3;

/// Edge of a building block, metres.
pub const BLOCK_M: f64 = 80.0;
/// Width of a street, metres.
pub const STREET_M: f64 = 20.0;

/// A `side_m × side_m × height_m` city at `resolution_m`: blocks of [`BLOCK_M`] with streets of
/// [`STREET_M`] (the first street at the origin), each block filled from the ground to a height
/// drawn uniformly from 10 % to 90 % of `height_m` (a splitmix64 stream from `seed`).
pub fn city_grid(side_m: f64, height_m: f64, resolution_m: f64, seed: u64) -> VoxelGrid {
    let n = (side_m / resolution_m).round() as u32;
    let nz = (height_m / resolution_m).round() as u32;
    let mut grid =
        VoxelGrid::new([n, n, nz], resolution_m, Point3::origin()).expect("city dims are valid");
    let period = ((BLOCK_M + STREET_M) / resolution_m).round() as u32;
    let street = (STREET_M / resolution_m).round() as u32;
    let mut state = seed;
    let (nx, ny) = (n as usize, n as usize);
    for by in (0..n).step_by(period as usize) {
        for bx in (0..n).step_by(period as usize) {
            let (x0, y0) = (bx + street, by + street);
            if x0 >= n || y0 >= n {
                continue;
            }
            let (x1, y1) = ((bx + period).min(n), (by + period).min(n));
            let share = 0.1 + 0.8 * unit(&mut state);
            let top = ((f64::from(nz) * share).round() as u32).clamp(1, nz);
            for k in 0..top as usize {
                for j in y0 as usize..y1 as usize {
                    grid.fill_flat_range(x0 as usize + nx * (j + ny * k), (x1 - x0) as usize, true);
                }
            }
        }
    }
    grid
}

/// A uniform number in `[0, 1)` from a splitmix64 step.
fn unit(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}
