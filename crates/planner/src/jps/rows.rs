//! Where straight scans stop, precomputed in x-, y- and z-major bit order, so a scan along any
//! axis reads 64 cells per word.
//!
//! A straight jump only needs the exact rules where something changes: at a cell whose 3×3
//! cross-section differs from the one behind it (the cell before it along the jump), or under
//! some corner-cutting rules also from the one ahead ([`Stops`]). There the cell is the first
//! occupied one, or it may have forced successors; anywhere else nothing is forced and the next
//! step is free ([`super::rules`] checks this for every move set), so the jump passes on. Along
//! a line both directions see the same differences, one cell apart, so each layout stores, per
//! line of cells along its axis, one bit per cell: set where the cell differs from the one
//! before it. A scan is then one word read per 64 cells. The map's edges differ from every
//! cell: each line starts on a word, its first bit is set, and it is padded with at least two
//! set bits, so the cells past either end of a line read as stops; guard words at both ends
//! keep every read in bounds. A layout takes `64·⌈(len + 2)/64⌉ / len` bits per cell for lines
//! of `len` cells: about one for long axes (1.02 for 1,000 cells), more for short ones (3.2 for
//! 20), plus a border line on each side and the padding of the lines to a multiple of eight.
//!
//! The other two axes of a layout are ordered x before y before z ([`cross_axes`]), and the k-th
//! words of eight neighbouring lines lie together ([`TILE`]), so the lines a horizontal diagonal
//! step moves between share cache lines in both horizontal layouts.

use dastar_grid::{CellBox, VoxelGrid};

use super::rules::Stops;

/// Guard words before the first row (and after the last): the event bits of the border rows'
/// neighbours and the last row's 128-bit reads while the layout is built stay in bounds.
const GUARD_WORDS: usize = 2;
/// Set bits at least between consecutive rows (each row starts on a word).
const GAP: usize = 2;
/// Lines interleaved word by word in a searched layout: word k of eight neighbouring lines
/// lies in one 64-byte run, so the sub-jumps of eight steps of a horizontal diagonal read the
/// same cache line in both horizontal layouts.
const TILE: usize = 8;

/// The two other axes of a layout along `axis`, the faster-varying first: x before y before z.
/// A horizontal diagonal step then moves one row in both horizontal layouts (a scan along y
/// from the next cell starts one row further on, not a whole column of rows).
#[inline]
pub(crate) fn cross_axes(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// The event bits of one axis-major layout.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct AxisRows {
    /// Cells along the axis.
    len: u32,
    /// Lines along the two other axes, border included.
    lines: [u32; 2],
    /// Words per row: the row's cells and at least [`GAP`] set bits after them.
    stride: usize,
    /// Lines interleaved per word ([`TILE`], or 1 for the occupancy copy a layout is built
    /// from): word k of a line lies `tile·k` words after its word 0.
    tile: usize,
    /// Words per plane of lines (a value of the third axis), groups of `tile` lines each.
    plane_words: usize,
    bits: Vec<u64>,
}

impl AxisRows {
    /// Words per row of a layout whose rows hold `len` cells.
    fn stride_for(len: u32) -> usize {
        (len as usize + GAP).div_ceil(64)
    }

    /// Bytes a layout of `dims` along `axis` takes with `tile` lines interleaved.
    fn bytes_tiled(dims: [u32; 3], axis: usize, tile: usize) -> u128 {
        let (b, c) = cross_axes(axis);
        let rows = (u128::from(dims[b]) + 2).div_ceil(tile as u128)
            * tile as u128
            * (u128::from(dims[c]) + 2);
        // Guards before and after: an unaligned 128-bit read spans three words.
        (2 * GUARD_WORDS as u128 + 1 + rows * Self::stride_for(dims[axis]) as u128) * 8
    }

    /// Bytes a layout of `dims` along `axis` takes.
    pub fn bytes_for(dims: [u32; 3], axis: usize) -> u128 {
        Self::bytes_tiled(dims, axis, TILE)
    }

    /// A layout of `grid`'s shape along `axis` with every bit set.
    fn all_set(grid: &VoxelGrid, axis: usize, tile: usize) -> Self {
        let dims = grid.dims();
        let (b, c) = cross_axes(axis);
        Self {
            len: dims[axis],
            lines: [dims[b] + 2, dims[c] + 2],
            stride: Self::stride_for(dims[axis]),
            tile,
            plane_words: (dims[b] as usize + 2).div_ceil(tile)
                * tile
                * Self::stride_for(dims[axis]),
            bits: vec![u64::MAX; (Self::bytes_tiled(dims, axis, tile) / 8) as usize],
        }
    }

    /// The index of word 0 of the line at border-shifted coordinates `(lb, lc)`.
    #[inline]
    fn line_start(&self, lb: u32, lc: u32) -> usize {
        // `tile` is a power of two: no division on the scans' path.
        let shift = self.tile.trailing_zeros();
        let (group, lane) = ((lb as usize) >> shift, lb as usize & (self.tile - 1));
        GUARD_WORDS + lc as usize * self.plane_words + group * self.stride * self.tile + lane
    }

    /// The layout of `grid` along `axis` (0 = x, 1 = y, 2 = z).
    pub fn new(grid: &VoxelGrid, axis: usize) -> Self {
        use rayon::prelude::*;
        let occupancy = Self::occupancy(grid, axis);
        let mut out = Self::all_set(grid, axis, TILE);
        let (len, stride, lines) = (i64::from(out.len), out.stride, out.lines);
        let plane_words = out.plane_words;
        // One plane of rows (a value of the third axis) per task; the border planes stay set.
        out.bits[GUARD_WORDS..GUARD_WORDS + plane_words * lines[1] as usize]
            .par_chunks_mut(plane_words)
            .enumerate()
            .filter(|&(lc, _)| lc >= 1 && lc + 1 < lines[1] as usize)
            .for_each(|(lc, plane)| {
                for lb in 1..lines[0] - 1 {
                    let rows: [usize; 9] = std::array::from_fn(|r| {
                        occupancy.row(lb - 1 + (r % 3) as u32, lc as u32 - 1 + (r / 3) as u32)
                    });
                    let (group, lane) = (lb as usize / TILE, lb as usize % TILE);
                    let start = group * stride * TILE + lane;
                    let mut base = 0i64;
                    for k in 0..stride {
                        if base >= len {
                            break; // the gap after the row stays set
                        }
                        let mut events = 0;
                        for &r in &rows {
                            // Bit i of `x` is cell base − 1 + i.
                            let x = occupancy.read128(r, base - 1);
                            events |= (x >> 1) as u64 ^ x as u64;
                        }
                        // The map's edges differ from every cell: bit 0 and bits from the
                        // length on.
                        if base == 0 {
                            events |= 1;
                        }
                        let n = len - base;
                        if n < 64 {
                            events |= u64::MAX << n;
                        }
                        plane[start + k * TILE] = events;
                        base += 64;
                    }
                }
            });
        out
    }

    /// The occupancy of `grid` in this layout's order, cells outside the map occupied.
    fn occupancy(grid: &VoxelGrid, axis: usize) -> Self {
        let [nx, ny, nz] = grid.dims();
        let (b, c) = cross_axes(axis);
        let mut out = Self::all_set(grid, axis, 1);
        for lc in 1..out.lines[1] - 1 {
            for lb in 1..out.lines[0] - 1 {
                let row = out.row(lb, lc);
                out.clear(row, row + out.len as usize);
            }
        }
        // Each x-line of the grid, 64 cells at a time, without divisions.
        let words = grid.words();
        for z in 0..nz {
            for y in 0..ny {
                let line = nx as usize * (y as usize + ny as usize * z as usize);
                let mut x0 = 0;
                while x0 < nx {
                    let n = (nx - x0).min(64);
                    let mut bits = read_bits(words, line + x0 as usize, n);
                    if axis == 0 {
                        out.or_bits(out.row(y + 1, z + 1) + x0 as usize, bits);
                    } else {
                        while bits != 0 {
                            let cell = [x0 + bits.trailing_zeros(), y, z];
                            bits &= bits - 1;
                            let p = out.row(cell[b] + 1, cell[c] + 1) + cell[axis] as usize;
                            out.bits[p >> 6] |= 1 << (p & 63);
                        }
                    }
                    x0 += n;
                }
            }
        }
        out
    }

    /// Sets the bits of `value` at bits `[p, p + 64)`.
    fn or_bits(&mut self, p: usize, value: u64) {
        let (w, s) = (p >> 6, p & 63);
        self.bits[w] |= value << s;
        if s != 0 {
            self.bits[w + 1] |= value >> (64 - s);
        }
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

    /// Whether cells `t..t + 3` (`0 ≤ t ≤` the axis length − 1) of the line at `b0` (−1 to its
    /// axis length, the border lines included) and `c0` (inside the map) all have the
    /// cross-section of the cell before them.
    #[inline]
    pub fn unchanged3(&self, b0: u32, c0: u32, t: i64) -> bool {
        debug_assert!((0..i64::from(self.len)).contains(&t), "t {t}");
        let start = self.line_start(b0.wrapping_add(1), c0.wrapping_add(1)) as i64;
        let w = (start + t.div_euclid(64) * self.tile as i64) as usize;
        let s = t.rem_euclid(64);
        let mut bits = self.bits[w] >> s;
        if s > 61 {
            bits |= self.bits[w + self.tile] << (64 - s);
        }
        bits.trailing_zeros() >= 3
    }

    /// The bit of cell 0 of the row at border-shifted line coordinates `(lb, lc)`, in a layout
    /// whose lines are not interleaved (the occupancy copy).
    #[inline]
    fn row(&self, lb: u32, lc: u32) -> usize {
        debug_assert_eq!(
            self.tile, 1,
            "bit positions of interleaved lines are not linear"
        );
        self.line_start(lb, lc) * 64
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
    /// in direction `sign` for the first cell after it that is a *stop*: one whose 3×3
    /// cross-section differs from the one behind it (the cell before it along the scan), or
    /// with [`Stops::BehindOrAhead`] also from the one ahead. A stop is the first occupied
    /// cell, or one where something may be forced; past any other cell the scan moves on.
    /// `Stop::Event(t)`, `t` from −1 (before the map) to the axis length (after it); `t` never
    /// passes `limit` (the goal's coordinate, or the map's end): `Stop::Limit` when it is
    /// reached first.
    pub fn scan(
        &self,
        [t0, b0, c0]: [u32; 3],
        sign: i32,
        stops: Stops,
        limit: i64,
        words: &mut u64,
    ) -> Stop {
        debug_assert!((-1..=i64::from(self.len)).contains(&limit), "limit {limit}");
        // Lines start on a word, and the cells at and past both ends are stops (the line's
        // first bit and its gap), so every scan ends inside its line.
        let start = self.line_start(b0 + 1, c0 + 1) as i64;
        let tile = self.tile as i64;
        let word = |t: i64| self.bits[(start + t.div_euclid(64) * tile) as usize];
        let t0 = i64::from(t0);
        // Bit t is set where cell t differs from cell t − 1: a stop at t going up, at t − 1
        // going down, and with `BehindOrAhead` also the other one (when it is past t0).
        let ahead = i64::from(stops == Stops::BehindOrAhead);
        if sign > 0 {
            let mut t = t0 + 1;
            loop {
                *words += 1;
                let shift = t.rem_euclid(64);
                // Bit i is cell t + i.
                let events = word(t) >> shift;
                if events != 0 {
                    let bit = t + i64::from(events.trailing_zeros());
                    let at = (bit - ahead).max(t0 + 1);
                    return if at > limit {
                        Stop::Limit
                    } else {
                        Stop::Event(at)
                    };
                }
                t += 64 - shift;
                // Later bits stop at t − `ahead` or after.
                if t - ahead > limit {
                    return Stop::Limit;
                }
            }
        } else {
            let mut t = t0;
            loop {
                *words += 1;
                let shift = t.rem_euclid(64);
                // Bit 63 − i is cell t − i.
                let events = word(t) << (63 - shift);
                if events != 0 {
                    let bit = t - i64::from(events.leading_zeros());
                    let at = (bit - 1 + ahead).min(t0 - 1);
                    return if at < limit {
                        Stop::Limit
                    } else {
                        Stop::Event(at)
                    };
                }
                t -= shift + 1;
                // Later bits stop at t − 1 + `ahead` or before.
                if t - 1 + ahead < limit {
                    return Stop::Limit;
                }
            }
        }
    }
}

/// `n` (≤ 64) consecutive bits of `words` from bit `flat` on; bits past the end read as zero.
#[inline]
fn read_bits(words: &[u64], flat: usize, n: u32) -> u64 {
    let (w, s) = (flat >> 6, flat & 63);
    let lo = words.get(w).copied().unwrap_or(0) >> s;
    let hi = if s == 0 {
        0
    } else {
        words.get(w + 1).copied().unwrap_or(0) << (64 - s)
    };
    let bits = lo | hi;
    if n == 64 {
        bits
    } else {
        bits & ((1u64 << n) - 1)
    }
}

/// Where a straight scan stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stop {
    /// A cell that is occupied, outside the map (−1 or the axis length), or whose surroundings
    /// change: the exact rules decide there.
    Event(i64),
    /// The limit is reached with nothing on the way (only a limit inside the map: the map's
    /// edge is a stop).
    Limit,
}

/// The three layouts.
#[derive(Clone, Debug, PartialEq, Eq)]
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

    /// Follows `grid` after the cells of `bx` changed: afterwards the layouts equal
    /// [`Layouts::new`] of `grid`, bit for bit.
    ///
    /// An event bit compares a cell's 3×3 cross-section with the one behind it, so a changed
    /// cell alters the bits of the lines one cell around it, from its own position to the next
    /// one along the line. Those bits are recomputed from the layouts of `bx` grown by two cells
    /// (clipped to the map), where each of them sees the same cells as in the whole grid: the
    /// crop's edge is either two cells away or the map's own edge, which both read as outside.
    /// The work is that of building the layouts of the grown box.
    pub fn update(&mut self, grid: &VoxelGrid, bx: CellBox) {
        if bx.is_empty() {
            return;
        }
        let dims = grid.dims();
        let source = bx.grown(2, dims);
        let Ok(part) = grid.crop(source) else {
            debug_assert!(false, "a box inside the grid crops");
            *self = Self::new(grid);
            return;
        };
        let (f, e, s) = (bx.first.to_array(), bx.end(), source.first.to_array());
        for (axis, rows) in self.axes.iter_mut().enumerate() {
            let local = AxisRows::new(&part, axis);
            let (b, c) = cross_axes(axis);
            // Lines one cell around the box; along the line, from the box's start to one past
            // its end (bits past the map's end are padding and stay set).
            let lines_b = f[b].saturating_sub(1)..(e[b] + 1).min(dims[b]);
            let lines_c = f[c].saturating_sub(1)..(e[c] + 1).min(dims[c]);
            let (t0, t1) = (f[axis], (e[axis] + 1).min(dims[axis]));
            for lc in lines_c {
                for lb in lines_b.clone() {
                    let mut t = t0;
                    while t < t1 {
                        let n = (t1 - t).min(64);
                        let bits = local.read_line(lb - s[b], lc - s[c], t - s[axis], n);
                        rows.write_line(lb, lc, t, n, bits);
                        t += n;
                    }
                }
            }
        }
    }
}

impl AxisRows {
    /// The word index and bit of cell `t` of the line at `(b, c)` (map coordinates, not
    /// border-shifted).
    #[inline]
    fn line_bit(&self, b: u32, c: u32, t: u32) -> (usize, u32) {
        let start = self.line_start(b + 1, c + 1);
        (start + (t as usize >> 6) * self.tile, t & 63)
    }

    /// The event bits of cells `t..t + n` (`n ≤ 64`) of the line at `(b, c)`, bit 0 = cell `t`.
    fn read_line(&self, b: u32, c: u32, t: u32, n: u32) -> u64 {
        let (w, s) = self.line_bit(b, c, t);
        let mut bits = self.bits[w] >> s;
        if s != 0 && s + n > 64 {
            bits |= self.bits[w + self.tile] << (64 - s);
        }
        if n == 64 {
            bits
        } else {
            bits & ((1u64 << n) - 1)
        }
    }

    /// Writes the `n` (≤ 64) low bits of `value` as the event bits of cells `t..t + n` of the
    /// line at `(b, c)`.
    fn write_line(&mut self, b: u32, c: u32, t: u32, n: u32, value: u64) {
        let mask = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        let (w, s) = self.line_bit(b, c, t);
        self.bits[w] = (self.bits[w] & !(mask << s)) | ((value & mask) << s);
        if s != 0 && s + n > 64 {
            let w2 = w + self.tile;
            let high = 64 - s;
            self.bits[w2] = (self.bits[w2] & !(mask >> high)) | ((value & mask) >> high);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dastar_grid::GridIndex;
    use nalgebra::Point3;
    use proptest::prelude::*;

    /// The scan's answer from cell lookups one by one.
    fn slow_scan(
        grid: &VoxelGrid,
        at: [u32; 3],
        axis: usize,
        sign: i32,
        stops: Stops,
        limit: i64,
    ) -> Stop {
        let occ = |c: [i64; 3]| {
            c.iter().any(|&v| v < 0)
                || !grid.contains(GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
                || grid.is_occupied(GridIndex::new(c[0] as u32, c[1] as u32, c[2] as u32))
        };
        let (b, c) = cross_axes(axis);
        let len = i64::from(grid.dims()[axis]);
        // Cross-sections differ where one cell is outside the map (its edge), or in some cell.
        let differ = |t1: i64, t2: i64| {
            let outside = |t: i64| t < 0 || t >= len;
            outside(t1)
                || outside(t2)
                || (-1..=1).any(|db| {
                    (-1..=1).any(|dc| {
                        let cell = |t: i64| {
                            let mut x = [0i64; 3];
                            x[axis] = t;
                            x[b] = i64::from(at[b]) + db;
                            x[c] = i64::from(at[c]) + dc;
                            occ(x)
                        };
                        cell(t1) != cell(t2)
                    })
                })
        };
        let mut t = i64::from(at[axis]);
        loop {
            t += i64::from(sign);
            if (sign > 0 && t > limit) || (sign < 0 && t < limit) {
                return Stop::Limit;
            }
            let (behind, ahead) = (t - i64::from(sign), t + i64::from(sign));
            if differ(t, behind) || (stops == Stops::BehindOrAhead && differ(t, ahead)) {
                return Stop::Event(t);
            }
        }
    }

    proptest! {
        #[test]
        fn scans_match_cell_lookups(nx in 1u32..150, ny in 1u32..20, nz in 1u32..12,
                                    seed in any::<u64>(), density in 0.0f64..0.2,
                                    pick in any::<u32>(), axis in 0usize..3,
                                    sign in prop_oneof![Just(-1i32), Just(1)], cut in any::<u32>(),
                                    stops in prop_oneof![Just(Stops::Behind), Just(Stops::BehindOrAhead)]) {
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
            let (b, c) = cross_axes(axis);
            let got = rows.scan([cell[axis], cell[b], cell[c]], sign, stops, limit, &mut 0);
            prop_assert_eq!(got, slow_scan(&grid, cell, axis, sign, stops, limit));
        }

    }

    proptest! {
        /// After random boxes of cells change, the updated layouts equal fresh ones.
        #[test]
        fn updates_equal_fresh_layouts(nx in 1u32..140, ny in 1u32..9, nz in 1u32..9,
                                       seed in any::<u64>(), density in 0.0f64..0.4,
                                       edits in proptest::collection::vec(
                                           (any::<[u32; 6]>(), any::<bool>()), 1..6)) {
            use rand::SeedableRng;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let dims = [nx, ny, nz];
            let n = (nx * ny * nz) as usize;
            let occ: Vec<bool> = (0..n).map(|_| rng.random_bool(density)).collect();
            let mut grid = VoxelGrid::from_occupancy(dims, 1.0, Point3::origin(), &occ).unwrap();
            let mut layouts = Layouts::new(&grid);
            for (pick, occupied) in edits {
                let lo = [0, 1, 2].map(|a| pick[a] % dims[a]);
                let size = [0, 1, 2].map(|a| 1 + pick[a + 3] % (dims[a] - lo[a]).min(70));
                let bx = CellBox::new(GridIndex::from(lo), size);
                for k in lo[2]..lo[2] + size[2] {
                    for j in lo[1]..lo[1] + size[1] {
                        for i in lo[0]..lo[0] + size[0] {
                            if rng.random_bool(0.5) {
                                grid.set(GridIndex::new(i, j, k), occupied).unwrap();
                            }
                        }
                    }
                }
                layouts.update(&grid, bx);
                prop_assert!(layouts == Layouts::new(&grid));
            }
        }
    }
}
