//! Exact Euclidean distance fields, and the capped transform that safety-zone inflation
//! (`inflate.rs`) runs on tiles for large radii.
//!
//! The distance of a cell is measured from its centre to the nearest point of any occupied cell,
//! an occupied cell being the closed cube it covers. Along one axis, a centre at integer offset
//! `d` from a cube lies `max(|d| − ½, 0)` cells from it, so in units of half a cell the squared
//! distance is the integer `G(d) = (2|d| − 1)²` for `d ≠ 0` and `0` for `d = 0`. The 3D squared
//! distance to a cube is the sum of the three per-axis terms, and the minimum over cubes of such a
//! sum separates into three one-dimensional passes (Saito & Toriwaki 1994):
//!
//! 1. along x, `G` of the distance to the nearest occupied cell of the row (two sweeps);
//! 2. along y, then along z, `F(x) = min_c G(x − c) + H(c)` where `H` is the previous pass.
//!
//! For `c ≠ x`, `G(x − c)` is the squared distance from the centre of `x` to the nearer face of
//! cube `c`, so `F(x) = min(H(x), min_m (2x + 1 − 2m)² + B(m))` with `B(m) = min(H(m − 1), H(m))`
//! over the faces `m = 0..=n` of the line: the lower envelope of ordinary parabolas centred on the
//! faces, evaluated at the centres, which Felzenszwalb & Huttenlocher's algorithm ("Distance
//! transforms of sampled functions", 2012) computes in O(n). Every step is exact integer
//! arithmetic in units of `(res/2)²` (grids with an axis of tens of thousands of cells run the same
//! passes in `f64`); metres (`f32`) appear only at the end.

use std::ops::{Add, Mul, Sub};

use crate::{GridIndex, VoxelGrid};

/// Relative tolerance on the squared radius of [`VoxelGrid::inflate`], so that a radius which is
/// meant to reach a cell exactly (`0.5` m at `1` m resolution reaches the face neighbours) does even
/// when `radius / resolution` is off by a rounding error.
pub(crate) const RADIUS_REL_TOL: f64 = 1e-9;

/// Longest axis, in cells, for which the integer passes use `i64` arithmetic: positions then stay
/// below 2¹⁷ half-cells, so every product of the envelope algorithm stays below 2⁵⁴.
pub(crate) const MAX_INTEGER_AXIS: u32 = 65_535;

/// The Euclidean distance, in metres, from each cell's centre to the nearest occupied cell.
///
/// An occupied cell is the closed cube it covers, so occupied cells hold `0`, a face neighbour of
/// an occupied cell `0.5·res`, an edge neighbour `√0.5·res ≈ 0.707·res` and a corner neighbour
/// `√0.75·res ≈ 0.866·res`. A grid without any occupied cell holds [`f32::INFINITY`] everywhere.
/// Values are in flat order (`i + nx·(j + ny·k)`), one `f32` per cell.
///
/// Made by [`VoxelGrid::distance_field`].
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceField {
    dims: [u32; 3],
    resolution_m: f64,
    values: Vec<f32>,
}

impl DistanceField {
    /// Cells along x, y and z (those of the grid it was computed from).
    pub fn dims(&self) -> [u32; 3] {
        self.dims
    }

    /// Edge length of one cell, metres.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// The distances in metres, one per cell in flat order.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The distances in metres, one per cell in flat order, without copying.
    pub fn into_values(self) -> Vec<f32> {
        self.values
    }

    /// The distance of `cell` in metres, or `None` outside the grid.
    pub fn get(&self, cell: GridIndex) -> Option<f32> {
        let [nx, ny, nz] = self.dims;
        (cell.i < nx && cell.j < ny && cell.k < nz).then(|| {
            self.values
                [cell.i as usize + nx as usize * (cell.j as usize + ny as usize * cell.k as usize)]
        })
    }

    /// The largest distance of any cell, metres: `0` when every cell is occupied,
    /// [`f32::INFINITY`] when none is.
    pub fn max_value(&self) -> f32 {
        self.values.iter().copied().fold(0.0, f32::max)
    }
}

impl VoxelGrid {
    /// The exact Euclidean distance field of the grid: for every cell, the distance in metres from
    /// its centre to the nearest point of any occupied cell (see [`DistanceField`]).
    ///
    /// Computed by a separable exact distance transform in O(cells) time (see the module docs),
    /// with one 4-byte buffer per cell that becomes the result. Grids with an axis longer than
    /// about 32 000 cells are transformed in `f64` instead of exact integers (8 bytes per cell).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use dastar_grid::{GridIndex, VoxelGrid};
    /// use nalgebra::Point3;
    ///
    /// let mut grid = VoxelGrid::new([5, 5, 5], 2.0, Point3::origin())?;
    /// grid.set(GridIndex::new(2, 2, 2), true)?;
    /// let field = grid.distance_field();
    /// assert_eq!(field.get(GridIndex::new(2, 2, 2)), Some(0.0));
    /// // A face neighbour's centre is half a cell from the occupied cube.
    /// assert_relative_eq!(field.get(GridIndex::new(3, 2, 2)).unwrap(), 1.0);
    /// // (4, 4, 4) is 1.5 cells from the cube along each axis.
    /// assert_relative_eq!(field.get(GridIndex::new(4, 4, 4)).unwrap(), 3.0 * 3f32.sqrt(), max_relative = 1e-6);
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    pub fn distance_field(&self) -> DistanceField {
        let half_cell_m = 0.5 * self.resolution_m();
        let values = if squared_bound(self.dims()) < f64::from(u32::MAX) - 1.0 {
            // Every finite squared distance fits in u32 (and every axis is under 2¹⁵ cells).
            half_cell_squares(self, u32::MAX)
                .into_iter()
                .map(|v| {
                    if v == u32::MAX {
                        f32::INFINITY
                    } else {
                        (f64::from(v).sqrt() * half_cell_m) as f32
                    }
                })
                .collect()
        } else {
            half_cell_squares(self, f64::INFINITY)
                .into_iter()
                .map(|v| (v.sqrt() * half_cell_m) as f32)
                .collect()
        };
        DistanceField {
            dims: self.dims(),
            resolution_m: self.resolution_m(),
            values,
        }
    }
}

/// An upper bound on every finite squared distance in half-cell units: `Σ (2n + 1)²`.
pub(crate) fn squared_bound(dims: [u32; 3]) -> f64 {
    dims.iter()
        .map(|&n| {
            let h = 2.0 * f64::from(n) + 1.0;
            h * h
        })
        .sum()
}

/// A storage type for squared half-cell distances, with the arithmetic type its passes use.
pub(crate) trait Lane: Copy + PartialOrd {
    /// Arithmetic type: wide enough for every product of the envelope algorithm.
    type W: Copy
        + PartialOrd
        + Add<Output = Self::W>
        + Sub<Output = Self::W>
        + Mul<Output = Self::W>;
    /// Zero distance.
    const ZERO: Self;
    /// `self` in the arithmetic type.
    fn widen(self) -> Self::W;
    /// A position along a line, in half cells.
    fn coord(p: usize) -> Self::W;
    /// `min(w, cap)` in the storage type.
    fn narrow(w: Self::W, cap: Self) -> Self;
}

macro_rules! integer_lane {
    ($t:ty) => {
        impl Lane for $t {
            type W = i64;
            const ZERO: Self = 0;
            #[inline]
            fn widen(self) -> i64 {
                i64::from(self)
            }
            #[inline]
            fn coord(p: usize) -> i64 {
                p as i64
            }
            #[inline]
            fn narrow(w: i64, cap: Self) -> Self {
                debug_assert!(w >= 0, "squared distance {w} is negative");
                if w >= i64::from(cap) { cap } else { w as Self }
            }
        }
    };
}

integer_lane!(u16);
integer_lane!(u32);

impl Lane for f64 {
    type W = f64;
    const ZERO: Self = 0.0;
    #[inline]
    fn widen(self) -> f64 {
        self
    }
    #[inline]
    fn coord(p: usize) -> f64 {
        p as f64
    }
    #[inline]
    fn narrow(w: f64, cap: Self) -> Self {
        w.min(cap)
    }
}

/// The squared distance of every cell in half-cell units, flat order, stored as
/// `min(value, cap)`: exact when `cap` exceeds [`squared_bound`] (then `cap` means "no occupied
/// cell"), and all [`VoxelGrid::inflate`] needs when `cap` is one past its limit. Every pass keeps
/// this form: a value or term that reaches `cap` cannot bring any result below `cap`.
pub(crate) fn half_cell_squares<S: Lane>(grid: &VoxelGrid, cap: S) -> Vec<S> {
    let [nx, ny, nz] = grid.dims().map(|n| n as usize);
    let mut buf = vec![cap; grid.cell_count()];
    pass_x(grid, &mut buf, cap);
    let mut scratch = Scratch::new(nx.max(ny).max(nz));
    // Lines along y start at i + nx·ny·k, lines along z at i + nx·j; blocks of adjacent i.
    if ny > 1 {
        for k in 0..nz {
            for i in (0..nx).step_by(BLOCK_LINES) {
                let width = BLOCK_LINES.min(nx - i);
                transform_block(&mut buf, k * nx * ny + i, width, nx, ny, cap, &mut scratch);
            }
        }
    }
    if nz > 1 {
        for j in 0..ny {
            for i in (0..nx).step_by(BLOCK_LINES) {
                let width = BLOCK_LINES.min(nx - i);
                transform_block(&mut buf, j * nx + i, width, nx * ny, nz, cap, &mut scratch);
            }
        }
    }
    buf
}

/// `G(d) = (2d − 1)²`, the squared half-cell distance from a centre to a cube `d ≥ 1` cells away.
#[inline]
fn cube_square<S: Lane>(d: usize, cap: S) -> S {
    let h = S::coord(2 * d - 1);
    S::narrow(h * h, cap)
}

/// Pass 1: along each x row, `G` of the distance to the nearest occupied cell of the row.
fn pass_x<S: Lane>(grid: &VoxelGrid, buf: &mut [S], cap: S) {
    let nx = grid.nx() as usize;
    for (row, out) in buf.chunks_exact_mut(nx).enumerate() {
        let base = row * nx;
        let mut last = None;
        for (i, v) in out.iter_mut().enumerate() {
            if grid.is_occupied_flat(base + i) {
                *v = S::ZERO;
                last = Some(i);
            } else if let Some(l) = last {
                *v = cube_square(i - l, cap);
            }
        }
        let mut next = None;
        for (i, v) in out.iter_mut().enumerate().rev() {
            if grid.is_occupied_flat(base + i) {
                next = Some(i);
            } else if let Some(n) = next {
                let g = cube_square(n - i, cap);
                if g < *v {
                    *v = g;
                }
            }
        }
    }
}

/// Lines transformed together by the passes along y and z: they are adjacent in memory, so
/// gathering them reads each cache line once rather than once per line.
const BLOCK_LINES: usize = 32;

/// Buffers of the passes along y and z, allocated once per transform.
struct Scratch<S: Lane> {
    block: Vec<S>,
    line: Vec<S>,
    envelope: Envelope<S::W>,
}

impl<S: Lane> Scratch<S> {
    fn new(longest_line: usize) -> Self {
        Self {
            block: Vec::with_capacity(BLOCK_LINES * longest_line),
            line: Vec::with_capacity(longest_line),
            envelope: Vec::with_capacity(longest_line + 1),
        }
    }
}

/// Transforms, in place, the `width ≤ BLOCK_LINES` adjacent lines of `len` values that start at
/// `start, start + 1, …` and step by `stride`.
fn transform_block<S: Lane>(
    buf: &mut [S],
    start: usize,
    width: usize,
    stride: usize,
    len: usize,
    cap: S,
    scratch: &mut Scratch<S>,
) {
    let Scratch {
        block,
        line,
        envelope,
    } = scratch;
    block.clear();
    for t in 0..len {
        let at = start + t * stride;
        block.extend_from_slice(&buf[at..at + width]);
    }
    for w in 0..width {
        line.clear();
        line.extend(block.iter().skip(w).step_by(width));
        transform_line(line, cap, envelope);
        for (slot, &v) in block.iter_mut().skip(w).step_by(width).zip(line.iter()) {
            *slot = v;
        }
    }
    for (t, row) in block.chunks_exact(width).enumerate() {
        let at = start + t * stride;
        buf[at..at + width].copy_from_slice(row);
    }
}

/// One parabola `(X − p)² + b` of a lower envelope, X in half cells, with `f = b + p²` and the
/// position `num / den` (`den > 0`) from which it lies below its predecessor in the envelope.
#[derive(Clone, Copy)]
struct Site<W> {
    p: W,
    b: W,
    f: W,
    num: W,
    den: W,
}

/// The sites of a lower envelope, left to right.
type Envelope<W> = Vec<Site<W>>;

/// One line of passes 2 and 3: `h[x] ← min(h[x], min_m (2x + 1 − 2m)² + min(h[m − 1], h[m]))`
/// (see the module docs), values capped at `cap`.
fn transform_line<S: Lane>(h: &mut [S], cap: S, env: &mut Envelope<S::W>) {
    let n = h.len();
    if n < 2 {
        return; // A single cell is its own nearest cell along this axis.
    }
    env.clear();
    // Faces m = 0..=n at position 2m; face m bounds cells m − 1 and m.
    for m in 0..=n {
        let below = if m > 0 { h[m - 1] } else { cap };
        let above = if m < n { h[m] } else { cap };
        let b = if above < below { above } else { below };
        if b >= cap {
            continue; // Contributes nothing below the cap.
        }
        let p = S::coord(2 * m);
        let bw = b.widen();
        let f = bw + p * p;
        loop {
            let Some(top) = env.last() else {
                // The first site's boundary is never read.
                env.push(Site {
                    p,
                    b: bw,
                    f,
                    num: f,
                    den: f,
                });
                break;
            };
            // Where the new parabola drops below the top one: ((b + p²) − (b' + p'²)) / 2(p − p').
            let num = f - top.f;
            let gap = p - top.p;
            let den = gap + gap;
            if env.len() > 1 && num * top.den <= top.num * den {
                env.pop();
            } else {
                env.push(Site {
                    p,
                    b: bw,
                    f,
                    num,
                    den,
                });
                break;
            }
        }
    }
    if env.is_empty() {
        return; // No value below the cap on the line: nothing changes.
    }
    let mut k = 0;
    for (x, v) in h.iter_mut().enumerate() {
        let q = S::coord(2 * x + 1);
        while let Some(next) = env.get(k + 1)
            && next.num <= q * next.den
        {
            k += 1;
        }
        let d = q - env[k].p;
        let e = d * d + env[k].b;
        if e < v.widen() {
            *v = S::narrow(e, cap);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridError;
    use approx::assert_relative_eq;
    use nalgebra::Point3;
    use proptest::prelude::*;

    /// Distance in metres from the centre of `cell` to the closed cube of `occ`, in world
    /// coordinates (independent of the half-cell arithmetic).
    fn point_to_cube_m(grid: &VoxelGrid, cell: GridIndex, occ: GridIndex) -> f64 {
        let p = grid.cell_center_unchecked(cell);
        let lo = grid.origin()
            + nalgebra::Vector3::new(f64::from(occ.i), f64::from(occ.j), f64::from(occ.k))
                * grid.resolution_m();
        let hi = lo + nalgebra::Vector3::repeat(grid.resolution_m());
        let mut sq = 0.0;
        for a in 0..3 {
            let c = p[a].clamp(lo[a], hi[a]);
            sq += (p[a] - c) * (p[a] - c);
        }
        sq.sqrt()
    }

    fn brute_distance(grid: &VoxelGrid, cell: GridIndex) -> f64 {
        grid.occupied_cells()
            .map(|o| point_to_cube_m(grid, cell, o))
            .fold(f64::INFINITY, f64::min)
    }

    /// Exact squared half-cell distance between a centre and a cube, brute force.
    fn brute_half_square(cell: GridIndex, occ: GridIndex) -> u64 {
        cell.to_array()
            .iter()
            .zip(occ.to_array())
            .map(|(&a, b)| {
                let d = u64::from(a.abs_diff(b));
                if d == 0 { 0 } else { (2 * d - 1) * (2 * d - 1) }
            })
            .sum()
    }

    fn single(dims: [u32; 3], res: f64, cell: GridIndex) -> VoxelGrid {
        let mut grid = VoxelGrid::new(dims, res, Point3::new(-3.0, 1.0, 2.5)).unwrap();
        grid.set(cell, true).unwrap();
        grid
    }

    fn arb_grid(max: [u32; 3]) -> impl Strategy<Value = VoxelGrid> {
        (
            1..=max[0],
            1..=max[1],
            1..=max[2],
            0.05f64..3.0,
            0.0f64..0.4,
        )
            .prop_flat_map(|(nx, ny, nz, res, p)| {
                let n = (nx * ny * nz) as usize;
                prop::collection::vec(prop::bool::weighted(p), n).prop_map(move |occ| {
                    VoxelGrid::from_occupancy([nx, ny, nz], res, Point3::new(1.5, -2.0, 0.25), &occ)
                        .unwrap()
                })
            })
    }

    #[test]
    fn single_occupied_cell_gives_half_a_cell_to_face_neighbours() {
        let grid = single([5, 5, 5], 0.4, GridIndex::new(2, 2, 2));
        let field = grid.distance_field();
        assert_eq!(field.get(GridIndex::new(2, 2, 2)), Some(0.0));
        for cell in [
            GridIndex::new(1, 2, 2),
            GridIndex::new(2, 3, 2),
            GridIndex::new(2, 2, 1),
        ] {
            assert_relative_eq!(field.get(cell).unwrap(), 0.2, max_relative = 1e-6);
        }
        assert_relative_eq!(
            field.get(GridIndex::new(3, 3, 2)).unwrap(),
            0.4 * 0.5f32.sqrt(),
            max_relative = 1e-6
        );
        assert_relative_eq!(
            field.get(GridIndex::new(1, 3, 1)).unwrap(),
            0.4 * 0.75f32.sqrt(),
            max_relative = 1e-6
        );
        assert_relative_eq!(
            field.get(GridIndex::new(0, 2, 2)).unwrap(),
            0.6,
            max_relative = 1e-6
        );
        assert_relative_eq!(
            field.max_value(),
            0.4 * 1.5 * 3f32.sqrt(),
            max_relative = 1e-6
        );
        assert_eq!(field.get(GridIndex::new(5, 0, 0)), None);
        assert_eq!(field.dims(), [5, 5, 5]);
        assert_relative_eq!(field.resolution_m(), 0.4);
    }

    #[test]
    fn empty_grid_is_infinitely_far_and_inflation_changes_nothing() {
        let grid = VoxelGrid::new([4, 3, 2], 1.0, Point3::origin()).unwrap();
        let field = grid.distance_field();
        assert!(field.values().iter().all(|v| v.is_infinite() && *v > 0.0));
        assert!(field.max_value().is_infinite());
        assert_eq!(grid.inflate(10.0).unwrap(), grid);
    }

    #[test]
    fn full_grid_is_zero_everywhere() {
        let grid =
            VoxelGrid::from_occupancy([3, 4, 5], 1.0, Point3::origin(), &[true; 60]).unwrap();
        let field = grid.distance_field();
        assert_relative_eq!(field.max_value(), 0.0);
        let values = field.into_values();
        assert_eq!(values.len(), 60);
        assert!(
            values.iter().all(|v| v.to_bits() == 0),
            "exact +0.0 everywhere"
        );
    }

    #[test]
    fn negative_radius_is_refused() {
        let grid = single([3, 3, 3], 1.0, GridIndex::new(1, 1, 1));
        let err = grid.inflate(-0.1).unwrap_err();
        assert!(
            matches!(err, GridError::InvalidRadius { value } if (value + 0.1).abs() < 1e-12),
            "{err}"
        );
        assert!(err.to_string().contains("-0.1"), "{err}");
    }

    #[test]
    fn nan_radius_is_refused() {
        let grid = single([3, 3, 3], 1.0, GridIndex::new(1, 1, 1));
        assert!(
            matches!(grid.inflate(f64::NAN), Err(GridError::InvalidRadius { value }) if value.is_nan())
        );
    }

    #[test]
    fn infinite_radius_is_refused() {
        let grid = single([3, 3, 3], 1.0, GridIndex::new(1, 1, 1));
        for r in [f64::INFINITY, f64::NEG_INFINITY] {
            assert!(matches!(
                grid.inflate(r),
                Err(GridError::InvalidRadius { .. })
            ));
        }
    }

    #[test]
    fn zero_radius_returns_an_identical_grid() {
        let grid = single([4, 4, 4], 0.7, GridIndex::new(0, 3, 1));
        assert_eq!(grid.inflate(0.0).unwrap(), grid);
        assert_eq!(grid.inflate(-0.0).unwrap(), grid);
    }

    #[test]
    fn boundary_radii_are_inclusive_despite_rounding() {
        // res 0.3 makes radius / res inexact in floating point.
        for res in [1.0, 0.3, 0.1, 7.0] {
            let grid = single([5, 5, 5], res, GridIndex::new(2, 2, 2));
            let count = |r: f64| grid.inflate(r).unwrap().occupied_count();
            assert_eq!(count(0.5 * res), 7, "res {res}");
            assert_eq!(count(0.5 * res * 0.999_999), 1, "res {res}");
            assert_eq!(count(0.5f64.sqrt() * res), 19, "res {res}");
            assert_eq!(count(0.5f64.sqrt() * res * 0.999_999), 7, "res {res}");
            assert_eq!(count(0.75f64.sqrt() * res), 27, "res {res}");
            assert_eq!(count(1.5 * res), 27 + 6, "res {res}");
        }
    }

    #[test]
    fn radius_spanning_the_grid_fills_it() {
        let grid = single([6, 2, 3], 0.5, GridIndex::new(0, 0, 0));
        assert_eq!(grid.inflate(1e6).unwrap().occupied_count(), 36);
        // Just enough for the far corner (5, 1, 2): 4.5, 0.5, 1.5 cells.
        let far = (4.5f64 * 4.5 + 0.5 * 0.5 + 1.5 * 1.5).sqrt() * 0.5;
        assert_eq!(grid.inflate(far).unwrap().occupied_count(), 36);
        assert_eq!(grid.inflate(far * 0.999_99).unwrap().occupied_count(), 35);
    }

    #[test]
    fn thin_grids_along_each_axis() {
        for (dims, cell) in [
            ([1, 1, 12], GridIndex::new(0, 0, 4)),
            ([12, 1, 1], GridIndex::new(4, 0, 0)),
            ([1, 12, 1], GridIndex::new(0, 4, 0)),
        ] {
            let grid = single(dims, 2.0, cell);
            let field = grid.distance_field();
            let along = |t: u32| match dims {
                [1, 1, _] => GridIndex::new(0, 0, t),
                [_, 1, 1] => GridIndex::new(t, 0, 0),
                _ => GridIndex::new(0, t, 0),
            };
            for t in 0..12u32 {
                let expected = (f64::from(t.abs_diff(4)) - 0.5).max(0.0) * 2.0;
                assert_relative_eq!(
                    f64::from(field.get(along(t)).unwrap()),
                    expected,
                    max_relative = 1e-6
                );
            }
            // Radius 3 m = 1.5 cells: reaches cells 2..=6.
            assert_eq!(grid.inflate(3.0).unwrap().occupied_count(), 5, "{dims:?}");
        }
    }

    #[test]
    fn long_axes_use_the_floating_point_path_correctly() {
        // 70 000 cells along x exceed both integer paths.
        let mut grid = VoxelGrid::new([70_000, 1, 2], 0.5, Point3::origin()).unwrap();
        grid.set(GridIndex::new(100, 0, 0), true).unwrap();
        grid.set(GridIndex::new(69_000, 0, 1), true).unwrap();
        let field = grid.distance_field();
        let at = |i: u32, k: u32| f64::from(field.get(GridIndex::new(i, 0, k)).unwrap());
        assert_relative_eq!(at(0, 0), 49.75, max_relative = 1e-6);
        assert_relative_eq!(
            at(0, 1),
            (99.5f64 * 99.5 + 0.25).sqrt() * 0.5,
            max_relative = 1e-6
        );
        assert_relative_eq!(
            at(69_999, 0),
            (998.5f64 * 998.5 + 0.25).sqrt() * 0.5,
            max_relative = 1e-6
        );
        assert_relative_eq!(
            at(30_000, 1),
            (29_899.5f64 * 29_899.5 + 0.25).sqrt() * 0.5,
            max_relative = 1e-9
        );
        // Radius 2 m = 4 cells: |Δi| ≤ 4 in the obstacle's layer (3.5 cells ≤ 4) and in the other
        // layer (√(3.5² + 0.5²) ≈ 3.54 ≤ 4), for each obstacle.
        let inflated = grid.inflate(2.0).unwrap();
        assert_eq!(inflated.occupied_count(), 2 * 2 * 9);
        assert!(inflated.is_occupied(GridIndex::new(104, 0, 1)));
        assert!(!inflated.is_occupied(GridIndex::new(105, 0, 0)));
    }

    #[test]
    fn storage_lanes_agree_exactly() {
        let mut rng_grid = VoxelGrid::new([17, 9, 11], 1.0, Point3::origin()).unwrap();
        for f in (0..rng_grid.cell_count()).filter(|f| (f * 7919) % 97 < 3) {
            rng_grid.set_flat(f, true);
        }
        let wide = half_cell_squares(&rng_grid, u32::MAX);
        let float = half_cell_squares(&rng_grid, f64::INFINITY);
        let short = half_cell_squares(&rng_grid, u16::MAX);
        for ((&a, &b), &c) in wide.iter().zip(&float).zip(&short) {
            assert_relative_eq!(f64::from(a), b);
            assert_eq!(u32::from(c), a);
        }
        assert!(wide.iter().any(|&a| a > 30), "the caps must bite");
        // A capped lane stores min(value, cap).
        for cap in [0u16, 1, 2, 5, 10, 30] {
            let capped = half_cell_squares(&rng_grid, cap);
            for (f, (&a, &c)) in wide.iter().zip(&capped).enumerate() {
                assert_eq!(
                    c,
                    a.min(u32::from(cap)) as u16,
                    "cap {cap}, cell {}",
                    rng_grid.cell_of_flat(f)
                );
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(600))]

        #[test]
        fn field_matches_brute_force(grid in arb_grid([9, 7, 6])) {
            let field = grid.distance_field();
            for flat in 0..grid.cell_count() {
                let cell = grid.cell_of_flat(flat);
                let expected = brute_distance(&grid, cell);
                let got = f64::from(field.values()[flat]);
                if expected.is_infinite() {
                    prop_assert!(got.is_infinite(), "cell {cell}: {got}");
                } else {
                    prop_assert!((got - expected).abs() <= 1e-5 * expected.max(1e-12), "cell {cell}: {got} vs {expected}");
                }
            }
        }

        #[test]
        fn inflation_matches_brute_force(grid in arb_grid([9, 7, 6]), radius_cells in 0.0f64..4.0) {
            let radius = radius_cells * grid.resolution_m();
            let inflated = grid.inflate(radius).unwrap();
            for flat in 0..grid.cell_count() {
                let cell = grid.cell_of_flat(flat);
                let d = brute_distance(&grid, cell);
                // Cells within rounding of the boundary may go either way.
                if (d - radius).abs() > 1e-7 * grid.resolution_m() {
                    prop_assert_eq!(inflated.is_occupied_flat(flat), d <= radius, "cell {} at {} m, radius {}", cell, d, radius);
                }
                if grid.is_occupied_flat(flat) {
                    prop_assert!(inflated.is_occupied_flat(flat), "cell {} was un-occupied", cell);
                }
            }
        }

        #[test]
        fn inflation_is_inclusive_at_exact_radii(grid in arb_grid([8, 6, 5]), v in 0u64..60) {
            // radius = √v half cells exactly: cells at squared half-cell distance v are included.
            let radius = (v as f64).sqrt() * 0.5 * grid.resolution_m();
            let inflated = grid.inflate(radius).unwrap();
            for flat in 0..grid.cell_count() {
                let cell = grid.cell_of_flat(flat);
                let sq = grid.occupied_cells().map(|o| brute_half_square(cell, o)).min();
                prop_assert_eq!(inflated.is_occupied_flat(flat), sq.is_some_and(|s| s <= v), "cell {}", cell);
            }
        }
    }
}
