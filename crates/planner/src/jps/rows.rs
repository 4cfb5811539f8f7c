//! The occupancy in x-, y- and z-major bit order, so a straight scan along any axis reads 64
//! cells per word.
//!
//! Each layout stores one bit row per line of cells along its axis, for every line of the map
//! and a one-line border around it. Consecutive rows are separated by two occupied bits, so the
//! two cells past either end of a row read as occupied (outside the map), and guard words at both
//! ends keep every unaligned read in bounds. That is about one bit per cell per layout.

use dastar_grid::VoxelGrid;

/// Guard bits before the first row: a backward scan reads up to 65 bits before a row.
const GUARD: usize = 128;
/// Occupied bits between consecutive rows.
const GAP: usize = 2;

/// The bits of one axis-major layout.
#[derive(Debug)]
pub(crate) struct AxisRows {
    /// Cells along the axis.
    len: u32,
    /// Lines along the two other axes, border included.
    lines: [u32; 2],
    bits: Vec<u64>,
}

impl AxisRows {
    /// Bytes a layout of `dims` along `axis` takes.
    pub fn bytes_for(dims: [u32; 3], axis: usize) -> u128 {
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        let rows = (u128::from(dims[b]) + 2) * (u128::from(dims[c]) + 2);
        (GUARD as u128 + GAP as u128 + rows * (u128::from(dims[axis]) + GAP as u128) + 256)
            .div_ceil(64)
            * 8
    }

    /// The layout of `grid` along `axis` (0 = x, 1 = y, 2 = z).
    pub fn new(grid: &VoxelGrid, axis: usize) -> Self {
        let dims = grid.dims();
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        let len = dims[axis];
        let lines = [dims[b] + 2, dims[c] + 2];
        let words = (Self::bytes_for(dims, axis) / 8) as usize;
        let mut out = Self {
            len,
            lines,
            bits: vec![u64::MAX; words],
        };
        // Clear the cells of every inner row, then set the occupied ones.
        for lc in 1..=dims[c] {
            for lb in 1..=dims[b] {
                let row = out.row(lb, lc);
                out.clear(row, row + len as usize);
            }
        }
        let [nx, ny, _] = dims;
        for (w, &word) in grid.words().iter().enumerate() {
            let mut rest = word;
            while rest != 0 {
                let flat = w * 64 + rest.trailing_zeros() as usize;
                rest &= rest - 1;
                let cell = [
                    (flat % nx as usize) as u32,
                    ((flat / nx as usize) % ny as usize) as u32,
                    (flat / (nx as usize * ny as usize)) as u32,
                ];
                let p = out.row(cell[b] + 1, cell[c] + 1) + cell[axis] as usize;
                out.bits[p >> 6] |= 1 << (p & 63);
            }
        }
        out
    }

    /// Clears bits `[from, to)`.
    fn clear(&mut self, from: usize, to: usize) {
        let mut p = from;
        while p < to {
            let (w, s) = (p >> 6, p & 63);
            let n = (64 - s).min(to - p);
            let mask = if n == 64 {
                u64::MAX
            } else {
                ((1u64 << n) - 1) << s
            };
            self.bits[w] &= !mask;
            p += n;
        }
    }

    /// Heap bytes held.
    pub fn bytes(&self) -> usize {
        self.bits.capacity() * 8
    }

    /// The bit of cell 0 of the row at border-shifted line coordinates `(lb, lc)`.
    #[inline]
    fn row(&self, lb: u32, lc: u32) -> usize {
        GUARD
            + GAP
            + (lb as usize + self.lines[0] as usize * lc as usize) * (self.len as usize + GAP)
    }

    /// 128 bits of a row from cell coordinate `t` on (`t ≥ −128`); bits more than two cells
    /// past either end of the row belong to its neighbours.
    #[inline]
    fn read128(&self, row: usize, t: i64) -> u128 {
        let p = (row as i64 + t) as usize;
        let (w, s) = (p >> 6, p & 63);
        let lo = u128::from(self.bits[w]) | (u128::from(self.bits[w + 1]) << 64);
        if s == 0 {
            lo
        } else {
            (lo >> s) | (u128::from(self.bits[w + 2]) << (128 - s))
        }
    }

    /// Scans from cell `at` (its coordinate `t0` along the axis and `b0`, `c0` along the others)
    /// in direction `sign` for the first cell after it that is either occupied (returned as
    /// `Stop::Blocked(t)`) or a *candidate*: a free cell whose three cross-sections (the cells
    /// before, at and after it, 3×3 each) are not all equal, `Stop::Candidate(t)`. `t` never
    /// passes `limit` (the goal's coordinate, or the map's end): `Stop::Limit` when it is
    /// reached first.
    pub fn scan(&self, [t0, b0, c0]: [u32; 3], sign: i32, limit: i64, words: &mut u64) -> Stop {
        let rows: [usize; 9] =
            std::array::from_fn(|r| self.row(b0 + (r % 3) as u32, c0 + (r / 3) as u32));
        let t0 = i64::from(t0);
        debug_assert!((-1..=i64::from(self.len)).contains(&limit), "limit {limit}");
        // Chunks of 64 cells: forward [s, s + 64), backward (s − 64, s].
        let mut s = t0 + i64::from(sign);
        loop {
            *words += 1;
            let base = if sign > 0 { s } else { s - 63 };
            let mut changed = 0u64;
            for &row in &rows {
                // Bit i of `x` is cell base − 1 + i.
                let x = self.read128(row, base - 1);
                let at = (x >> 1) as u64;
                changed |= (at ^ x as u64) | (at ^ (x >> 2) as u64);
            }
            let blocked = self.read128(rows[4], base) as u64;
            // Keep only cells strictly past t0 and not past the limit.
            let mut valid = u64::MAX;
            let lo = t0 + 1 - base; // first valid bit going forward
            let hi = t0 - 1 - base; // last valid bit going backward
            if sign > 0 {
                if lo > 0 {
                    valid &= u64::MAX << lo.min(63);
                }
                let top = limit - base;
                if top < 63 {
                    valid &= if top < 0 { 0 } else { u64::MAX >> (63 - top) };
                }
            } else {
                if hi < 63 {
                    valid &= if hi < 0 { 0 } else { u64::MAX >> (63 - hi) };
                }
                let bottom = limit - base;
                if bottom > 0 {
                    valid &= if bottom > 63 { 0 } else { u64::MAX << bottom };
                }
            }
            let events = (changed | blocked) & valid;
            if events != 0 {
                let i = if sign > 0 {
                    events.trailing_zeros()
                } else {
                    events.ilog2()
                };
                let t = base + i64::from(i);
                return if blocked & (1 << i) != 0 {
                    Stop::Blocked
                } else {
                    Stop::Candidate(t as u32)
                };
            }
            let end = if sign > 0 { base + 63 } else { base };
            if (sign > 0 && end >= limit) || (sign < 0 && end <= limit) {
                return Stop::Limit;
            }
            s += 64 * i64::from(sign);
        }
    }
}

/// Where a straight scan stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stop {
    /// The next cell is occupied or outside the map: the jump ends without a jump point.
    Blocked,
    /// A cell whose surroundings change: the exact rules decide there.
    Candidate(u32),
    /// The limit (the goal, or the map's last cell) is reached with nothing on the way.
    Limit,
}

/// The three layouts.
#[derive(Debug)]
pub(crate) struct Layouts {
    /// Along x, y and z.
    pub axes: [AxisRows; 3],
}

impl Layouts {
    /// Builds the three layouts of `grid`.
    pub fn new(grid: &VoxelGrid) -> Self {
        Self {
            axes: std::array::from_fn(|a| AxisRows::new(grid, a)),
        }
    }

    /// Heap bytes held.
    pub fn bytes(&self) -> usize {
        self.axes.iter().map(AxisRows::bytes).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dastar_grid::GridIndex;
    use nalgebra::Point3;
    use proptest::prelude::*;

    /// The scan's answer from cell lookups one by one.
    fn slow_scan(grid: &VoxelGrid, at: [u32; 3], axis: usize, sign: i32, limit: i64) -> Stop {
        let occ = |c: [i64; 3]| {
            c.iter().any(|&v| v < 0)
                || !grid.contains(GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
                || grid.is_occupied(GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
        };
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut t = i64::from(at[axis]);
        loop {
            t += i64::from(sign);
            if (sign > 0 && t > limit) || (sign < 0 && t < limit) {
                return Stop::Limit;
            }
            let cell = |tt: i64, db: i64, dc: i64| {
                let mut x = [0i64; 3];
                x[axis] = tt;
                x[b] = i64::from(at[b]) + db;
                x[c] = i64::from(at[c]) + dc;
                occ(x)
            };
            if cell(t, 0, 0) {
                return Stop::Blocked;
            }
            for db in -1..=1 {
                for dc in -1..=1 {
                    let v = cell(t, db, dc);
                    if cell(t - 1, db, dc) != v || cell(t + 1, db, dc) != v {
                        return Stop::Candidate(t as u32);
                    }
                }
            }
        }
    }

    proptest! {
        #[test]
        fn scans_match_cell_lookups(nx in 1u32..150, ny in 1u32..5, nz in 1u32..5,
                                    seed in any::<u64>(), density in 0.0f64..0.2,
                                    pick in any::<u32>(), axis in 0usize..3,
                                    sign in prop_oneof![Just(-1i32), Just(1)], cut in any::<u32>()) {
            use rand::SeedableRng;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let dims = [[nx, ny, nz], [ny, nx, nz], [nz, ny, nx]][axis];
            let n = (dims[0] * dims[1] * dims[2]) as usize;
            let occ: Vec<bool> = (0..n).map(|_| rng.random_bool(density)).collect();
            let grid = VoxelGrid::from_occupancy(dims, 1.0, Point3::origin(), &occ).unwrap();
            let rows = AxisRows::new(&grid, axis);
            let cell = grid.cell_of_flat(pick as usize % n).to_array();
            let len = i64::from(dims[axis]);
            let limit = if sign > 0 {
                i64::from(cell[axis]) + i64::from(cut % (dims[axis] + 1))
            } else {
                i64::from(cell[axis]) - i64::from(cut % (dims[axis] + 1))
            }
            .clamp(-1, len);
            let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
            let got = rows.scan([cell[axis], cell[b], cell[c]], sign, limit, &mut 0);
            prop_assert_eq!(got, slow_scan(&grid, cell, axis, sign, limit));
        }
    }
}
