//! Safety-zone inflation without a per-cell buffer.
//!
//! A cell is inflated iff its centre lies within `r` of an occupied cube. In half-cell units
//! (see [`crate::distance`]) that is `G(di) + G(dj) + G(dk) ≤ L` for some occupied cell at offset
//! `(di, dj, dk)`, with `G(0) = 0`, `G(d) = (2|d| − 1)²` and `L` the squared radius. The offsets
//! that pass form a fixed "ball", and the inflated grid is the occupancy dilated by that ball.
//! For each `(dj, dk)` the passing `di` form an interval `|di| ≤ w(dj, dk)`, so:
//!
//! - **bit path** (reach up to [`BIT_MAX_REACH`] cells): each input z layer is read into
//!   word-aligned rows, dilated along x by `1, 2, …, reach` cells (shift-or on 64-bit words), and
//!   the rows `j ± dj` of the level `w(dj, dk)` are OR-ed into output row `j` of layers `k ± dk`.
//!   Work per layer grows with the number of `(dj, dk)` pairs (≈ π·reach²/2), memory with
//!   `(reach + 1)` copies of a strip of the layer's bits.
//! - **tiled transform** (larger reaches): the exact capped transform of [`crate::distance`] runs
//!   on tiles of the grid with a halo of `reach` cells, enough because a cell farther than
//!   `reach` along any axis is past the radius.
//!
//! Both write straight into the output bit grid, which is split into z bands of whole words that
//! rayon fills in parallel; a band reads the `reach` layers either side of its own.

use std::ops::Range;

use rayon::prelude::*;

use crate::distance::{Lane, MAX_INTEGER_AXIS, RADIUS_REL_TOL, half_cell_squares, squared_bound};
use crate::{GridError, GridIndex, Result, VoxelGrid};

/// Largest reach, in cells, for which the bit path runs; beyond, the tiled transform is faster
/// (measured by `benches/grid.rs`: the bit path's work grows with the square of the reach).
const BIT_MAX_REACH: usize = 24;

/// Bytes of x-dilated rows a band of the bit path keeps at once (all levels of one strip).
const STRIP_BYTES: usize = 4 << 20;

/// Most bytes of x-dilated rows the bit path may need for a strip of a single row; past it (rows
/// of millions of cells) the tiled transform runs instead.
const BIT_MAX_BYTES: usize = 64 << 20;

/// Cells of one tile of the tiled transform, halo included (64 MB of `u16` per band).
const TILE_CELLS: usize = 1 << 25;

/// How [`VoxelGrid::inflate`] splits its work; tests shrink every size to reach every branch.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plan {
    /// Z bands filled in parallel (at most; fewer when the grid is thin).
    pub bands: usize,
    /// Largest reach of the bit path.
    pub bit_max_reach: usize,
    /// Bytes of x-dilated rows per strip of the bit path.
    pub strip_bytes: usize,
    /// Cells per tile of the tiled transform.
    pub tile_cells: usize,
}

impl Plan {
    /// The sizes used by [`VoxelGrid::inflate`] for `grid` and a reach of `reach` cells.
    fn for_grid(grid: &VoxelGrid, reach: usize) -> Self {
        let threads = rayon::current_num_threads().max(1);
        // Two bands per thread balance uneven layers; each band of the bit path re-reads
        // 2·reach layers, so those bands stay at least 4·reach layers thick.
        let nz = grid.nz() as usize;
        let bands = if reach <= BIT_MAX_REACH {
            (2 * threads).min(nz / (4 * reach).max(1)).max(1)
        } else {
            // A tile's halo is re-transformed by every band it reaches into: one band per thread.
            threads
        };
        Self {
            bands,
            bit_max_reach: BIT_MAX_REACH,
            strip_bytes: STRIP_BYTES,
            tile_cells: TILE_CELLS,
        }
    }
}

impl VoxelGrid {
    /// The grid grown by a safety zone of `radius_m` metres: every cell whose centre lies within
    /// `radius_m` (inclusive) of an occupied cell, measured to the closed cube that cell covers as
    /// in [`crate::DistanceField`], is occupied. Occupied cells stay occupied; `radius_m = 0`
    /// returns an identical grid.
    ///
    /// The comparison is made on exact squared distances with a relative tolerance of 10⁻⁹ on
    /// `radius_m²`, so a radius meant to reach a cell exactly does (`0.5·res` reaches the face
    /// neighbours, `√0.5·res` the edge neighbours).
    ///
    /// No per-cell buffer is made: radii up to 24 cells dilate the bits directly, a z layer at a
    /// time (memory: the output grid plus about 4 MB per thread); larger radii run the exact
    /// distance transform on tiles of 32 M cells with a halo of one radius (64–256 MB per
    /// thread). Z bands of the grid are inflated in parallel on rayon's thread pool.
    ///
    /// ```
    /// use dastar_grid::{GridIndex, VoxelGrid};
    /// use nalgebra::Point3;
    ///
    /// let mut grid = VoxelGrid::new([5, 5, 5], 1.0, Point3::origin())?;
    /// grid.set(GridIndex::new(2, 2, 2), true)?;
    /// // Face neighbours are 0.5 m away, edge neighbours 0.707 m, corner neighbours 0.866 m.
    /// assert_eq!(grid.inflate(0.5)?.occupied_count(), 1 + 6);
    /// assert_eq!(grid.inflate(0.75)?.occupied_count(), 1 + 6 + 12);
    /// assert_eq!(grid.inflate(0.9)?.occupied_count(), 27);
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::InvalidRadius`] when `radius_m` is negative, NaN or infinite.
    pub fn inflate(&self, radius_m: f64) -> Result<VoxelGrid> {
        let Some(limit) = self.inflation_limit(radius_m)? else {
            return Ok(self.clone());
        };
        let reach = reach_cells(limit, self.dims());
        Ok(self.inflate_with(limit, reach, Plan::for_grid(self, reach)))
    }

    /// The squared radius in half-cell units (a cell is inflated iff its squared distance is at
    /// most this), or `None` when inflation changes nothing.
    pub(crate) fn inflation_limit(&self, radius_m: f64) -> Result<Option<f64>> {
        if !(radius_m.is_finite() && radius_m >= 0.0) {
            return Err(GridError::InvalidRadius { value: radius_m });
        }
        if radius_m <= 0.0 || self.occupied_count() == 0 {
            return Ok(None);
        }
        let ratio = radius_m / self.resolution_m();
        Ok(Some((4.0 * ratio * ratio * (1.0 + RADIUS_REL_TOL)).floor()))
    }

    /// Inflation to squared half-cell radius `limit` (reach `reach` cells), split as `plan` says.
    pub(crate) fn inflate_with(&self, limit: f64, reach: usize, plan: Plan) -> VoxelGrid {
        let mut out = self.empty_like();
        if limit >= squared_bound(self.dims()) {
            // The radius spans the whole grid.
            out.fill_flat_range(0, self.cell_count(), true);
            return out;
        }
        let [nx, ny, nz] = self.dims().map(|n| n as usize);
        let row_words = nx.div_ceil(64);
        let min_strip = (reach + 1) * (2 * reach + 1) * row_words * 8;
        let bit_path = reach <= plan.bit_max_reach && min_strip <= BIT_MAX_BYTES;
        let mut bands = split_bands(out.words_mut(), nx * ny, nz, plan.bands);
        if bit_path {
            let ball = Ball::new(limit as u64, reach);
            let strip_rows = (plan.strip_bytes / ((reach + 1) * row_words * 8))
                .saturating_sub(2 * reach)
                .clamp(1, ny);
            bands
                .par_iter_mut()
                .for_each(|band| dilate_band(self, &ball, strip_rows, band));
        } else {
            bands
                .par_iter_mut()
                .for_each(|band| transform_band(self, limit, reach, plan.tile_cells, band));
        }
        out
    }
}

impl VoxelGrid {
    /// How many cells a safety zone of `radius_m` reaches from an occupied cell along an axis:
    /// changing one cell of this grid changes its inflation only within this many cells of it.
    ///
    /// # Errors
    /// [`GridError::InvalidRadius`] when `radius_m` is negative, NaN or infinite.
    pub fn inflation_reach(&self, radius_m: f64) -> Result<u32> {
        if !(radius_m.is_finite() && radius_m >= 0.0) {
            return Err(GridError::InvalidRadius { value: radius_m });
        }
        let ratio = radius_m / self.resolution_m();
        let limit = (4.0 * ratio * ratio * (1.0 + RADIUS_REL_TOL)).floor();
        Ok(reach_cells(limit, self.dims()) as u32)
    }

    /// Recomputes the cells of `bx` in `inflated` (this grid inflated by `radius_m`, as
    /// [`VoxelGrid::inflate`] made it) from this grid's current cells, leaving the others as they
    /// are. After cells of this grid change inside a box, recomputing that box grown by
    /// [`VoxelGrid::inflation_reach`] makes `inflated` equal, bit for bit, to inflating this grid
    /// anew; a cleared cell frees only the cells no other obstacle covers.
    ///
    /// The work is one inflation of `bx` grown by the reach: a cell's inflation depends only on
    /// the cells within the reach of it, so the box's cells come out as in the whole grid.
    ///
    /// # Errors
    /// [`GridError::InvalidRadius`] as [`VoxelGrid::inflate`], [`GridError::OccupancyLength`]
    /// when `inflated` has other dimensions, [`GridError::CellOutsideGrid`] when `bx` reaches
    /// past the grid.
    pub fn inflate_box_into(
        &self,
        radius_m: f64,
        bx: crate::CellBox,
        inflated: &mut VoxelGrid,
    ) -> Result<()> {
        if inflated.dims() != self.dims() {
            return Err(GridError::OccupancyLength {
                expected: self.cell_count(),
                actual: inflated.cell_count(),
                nx: self.nx(),
                ny: self.ny(),
                nz: self.nz(),
            });
        }
        let reach = self.inflation_reach(radius_m)?;
        if !bx.fits(self.dims()) {
            return Err(GridError::CellOutsideGrid {
                cell: GridIndex::from(bx.end()),
                nx: self.nx(),
                ny: self.ny(),
                nz: self.nz(),
            });
        }
        if bx.is_empty() {
            return Ok(());
        }
        let source = bx.grown(reach, self.dims());
        let zone = self.crop(source)?.inflate(radius_m)?;
        let (f, s) = (bx.first.to_array(), source.first.to_array());
        inflated.copy_box_from(&zone, GridIndex::from([0, 1, 2].map(|a| f[a] - s[a])), bx)
    }
}

/// `G(d)`: the squared half-cell distance from a centre to a cube `d` cells away along one axis.
fn cube_square(d: usize) -> u64 {
    if d == 0 {
        0
    } else {
        let h = 2 * d as u64 - 1;
        h * h
    }
}

/// The reach in cells of squared half-cell radius `limit`: no offset past it along any axis can
/// be within the radius. Exact for the bit path's small limits, one cell generous beyond (a
/// larger halo only costs time), and never more than the longest axis.
fn reach_cells(limit: f64, dims: [u32; 3]) -> usize {
    let longest = dims.iter().copied().max().unwrap_or(1) as usize;
    if limit < 1e12 {
        let limit = limit as u64;
        // G(d) ≤ limit ⇔ 2d − 1 ≤ √limit; start from the float root and settle exactly.
        let mut d = f64::midpoint((limit as f64).sqrt(), 1.0) as usize;
        while d > 0 && cube_square(d) > limit {
            d -= 1;
        }
        while cube_square(d + 1) <= limit {
            d += 1;
        }
        d.min(longest)
    } else {
        ((f64::midpoint(limit.sqrt(), 1.0) as usize).saturating_add(1)).min(longest)
    }
}

/// The offsets within the radius, as x half-widths: `rows[dk][n] = (dj, w)` says that the cells
/// `|di| ≤ w` of the row `dj` rows and `dk` layers away (either sign) are within it.
struct Ball {
    reach: usize,
    rows: Vec<Vec<(usize, usize)>>,
}

impl Ball {
    fn new(limit: u64, reach: usize) -> Self {
        let widest = |budget: u64| (0..=reach).take_while(|&d| cube_square(d) <= budget).last();
        let rows = (0..=reach)
            .map(|dk| {
                (0..=reach)
                    .filter_map(|dj| {
                        let used = cube_square(dk) + cube_square(dj);
                        let budget = limit.checked_sub(used)?;
                        widest(budget).map(|w| (dj, w))
                    })
                    .collect()
            })
            .collect();
        Self { reach, rows }
    }
}

/// One z band of the output: whole words `word0..word0 + words.len()` of the output grid, and
/// the layers whose cells they hold (the first and last possibly shared with the next band).
struct Band<'a> {
    words: &'a mut [u64],
    word0: usize,
    layers: Range<usize>,
}

impl Band<'_> {
    /// ORs `row` (bit `b` of word `t` = cell `flat + 64·t + b`, no bits past the row's cells) into
    /// the output, keeping only the words this band owns.
    fn or_row(&mut self, flat: usize, row: &[u64]) {
        let end = self.word0 + self.words.len();
        let mut put = |word: usize, bits: u64| {
            if bits != 0 && (self.word0..end).contains(&word) {
                self.words[word - self.word0] |= bits;
            }
        };
        let shift = flat & 63;
        for (t, &v) in row.iter().enumerate() {
            if v == 0 {
                continue;
            }
            let word = (flat >> 6) + t;
            put(word, v << shift);
            if shift != 0 {
                put(word + 1, v >> (64 - shift));
            }
        }
    }
}

/// Splits `words` into at most `count` bands of whole words, each starting at the word that holds
/// the first cell of a layer.
fn split_bands(words: &mut [u64], layer_cells: usize, nz: usize, count: usize) -> Vec<Band<'_>> {
    let count = count.clamp(1, nz);
    let total_words = words.len();
    let cells = layer_cells * nz;
    let mut starts: Vec<usize> = (0..count)
        .map(|b| (b * nz / count) * layer_cells / 64)
        .collect();
    starts.dedup();
    let mut bands = Vec::with_capacity(starts.len());
    let mut rest = words;
    for (n, &start) in starts.iter().enumerate() {
        let end = starts.get(n + 1).copied().unwrap_or(total_words);
        let (mine, tail) = rest.split_at_mut(end - start);
        rest = tail;
        let first_cell = start * 64;
        let last_cell = (end * 64).min(cells) - 1;
        bands.push(Band {
            words: mine,
            word0: start,
            layers: first_cell / layer_cells..last_cell / layer_cells + 1,
        });
    }
    bands
}

/// The 64 bits of `words` from bit `start` on (bit 0 = `start`), zero past the end.
#[inline]
fn bits64(words: &[u64], start: usize) -> u64 {
    let (w, s) = (start >> 6, start & 63);
    let lo = words.get(w).map_or(0, |&v| v >> s);
    if s == 0 {
        lo
    } else {
        lo | words.get(w + 1).map_or(0, |&v| v << (64 - s))
    }
}

/// Reads the `len` cells from flat index `flat` into `row` (word-aligned, bits past `len` zero);
/// returns whether any is occupied.
fn read_row(words: &[u64], flat: usize, len: usize, row: &mut [u64]) -> bool {
    let mut any = 0;
    for (t, slot) in row.iter_mut().enumerate() {
        let left = len - 64 * t;
        let v = bits64(words, flat + 64 * t);
        *slot = if left < 64 { v & ((1 << left) - 1) } else { v };
        any |= *slot;
    }
    any != 0
}

/// Whether the cells `flat..flat + len` are all free.
fn range_is_free(words: &[u64], flat: usize, len: usize) -> bool {
    let end = flat + len;
    let (w0, w1) = (flat >> 6, end.div_ceil(64));
    words[w0..w1].iter().enumerate().all(|(n, &v)| {
        let w = w0 + n;
        let lo = if w == w0 { flat & 63 } else { 0 };
        let hi = if w + 1 == w1 && end & 63 != 0 {
            end & 63
        } else {
            64
        };
        let mask = (u64::MAX >> (64 - (hi - lo))) << lo;
        v & mask == 0
    })
}

/// `next` = `prev` dilated by one cell along x, row by row (`row_words` words per row, `len`
/// cells), keeping the bits past `len` zero.
fn dilate_rows(prev: &[u64], next: &mut [u64], row_words: usize, len: usize) {
    let tail = if len.is_multiple_of(64) {
        u64::MAX
    } else {
        (1 << (len % 64)) - 1
    };
    for (p, n) in prev
        .chunks_exact(row_words)
        .zip(next.chunks_exact_mut(row_words))
    {
        for t in 0..row_words {
            let v = p[t];
            let from_below = if t > 0 { p[t - 1] >> 63 } else { 0 };
            let from_above = if t + 1 < row_words { p[t + 1] << 63 } else { 0 };
            n[t] = v | (v << 1) | (v >> 1) | from_below | from_above;
        }
        n[row_words - 1] &= tail;
    }
}

/// The bit path for one band: every input layer within `ball.reach` of the band, in strips of
/// `strip_rows` output rows, dilated and OR-ed into the band's layers.
fn dilate_band(grid: &VoxelGrid, ball: &Ball, strip_rows: usize, band: &mut Band<'_>) {
    let [nx, ny, nz] = grid.dims().map(|n| n as usize);
    let reach = ball.reach;
    let row_words = nx.div_ceil(64);
    let levels = reach + 1;
    let rows_max = (strip_rows + 2 * reach).min(ny);
    let level_words = rows_max * row_words;
    let mut dilated = vec![0u64; levels * level_words];
    let mut occupied_rows = vec![false; rows_max];
    let mut out_row = vec![0u64; row_words];
    let words = grid.words();
    let layer_cells = nx * ny;
    let first = band.layers.start.saturating_sub(reach);
    let last = (band.layers.end + reach).min(nz);
    for layer in first..last {
        if range_is_free(words, layer * layer_cells, layer_cells) {
            continue;
        }
        // Output layers this input layer reaches, by |dk|.
        let target = |dk: usize, up: bool| {
            let t = if up {
                layer + dk
            } else {
                layer.checked_sub(dk)?
            };
            band.layers.contains(&t).then_some(t)
        };
        let targets: Vec<[Option<usize>; 2]> = (0..=reach)
            .map(|dk| {
                [
                    target(dk, true),
                    if dk > 0 { target(dk, false) } else { None },
                ]
            })
            .collect();
        if targets.iter().all(|t| t.iter().all(Option::is_none)) {
            continue;
        }
        for j0 in (0..ny).step_by(strip_rows) {
            let j1 = (j0 + strip_rows).min(ny);
            let (a, b) = (j0.saturating_sub(reach), (j1 + reach).min(ny));
            let rows = b - a;
            let mut any = false;
            for (r, row) in dilated[..level_words]
                .chunks_exact_mut(row_words)
                .take(rows)
                .enumerate()
            {
                occupied_rows[r] = read_row(words, nx * (a + r + ny * layer), nx, row);
                any |= occupied_rows[r];
            }
            if !any {
                continue;
            }
            // Level w holds the strip dilated by w cells along x.
            let used = rows * row_words;
            for w in 1..levels {
                let (done, rest) = dilated.split_at_mut(w * level_words);
                let prev = &done[(w - 1) * level_words..][..used];
                dilate_rows(prev, &mut rest[..used], row_words, nx);
            }
            for (dk, pair) in targets.iter().enumerate() {
                if pair.iter().all(Option::is_none) {
                    continue;
                }
                for j in j0..j1 {
                    out_row.fill(0);
                    let mut hit = false;
                    for &(dj, w) in &ball.rows[dk] {
                        let level = &dilated[w * level_words..];
                        let mut take = |src: Option<usize>| {
                            if let Some(s) =
                                src.filter(|&s| (a..b).contains(&s) && occupied_rows[s - a])
                            {
                                let from = &level[(s - a) * row_words..(s - a + 1) * row_words];
                                for (o, &v) in out_row.iter_mut().zip(from) {
                                    *o |= v;
                                }
                                hit = true;
                            }
                        };
                        take(Some(j + dj));
                        if dj > 0 {
                            take(j.checked_sub(dj));
                        }
                    }
                    if hit {
                        for &t in pair.iter().flatten() {
                            band.or_row(nx * (j + ny * t), &out_row);
                        }
                    }
                }
            }
        }
    }
}

/// The tiled transform for one band: cores of the band's layers, each transformed with a halo
/// of `reach` cells and its cells within `limit` OR-ed into the band.
fn transform_band(
    grid: &VoxelGrid,
    limit: f64,
    reach: usize,
    tile_cells: usize,
    band: &mut Band<'_>,
) {
    let dims = grid.dims().map(|n| n as usize);
    let layers = band.layers.clone();
    let padded = |core: [usize; 3]| -> usize {
        (0..3).map(|a| (core[a] + 2 * reach).min(dims[a])).product()
    };
    // Halve the longest core axis until the padded tile fits, but not below the halo: past that
    // the halo dominates and a larger tile is cheaper.
    let mut core = [dims[0], dims[1], layers.len()];
    while padded(core) > tile_cells {
        let Some(a) = (0..3)
            .filter(|&a| core[a] > reach.max(1))
            .max_by_key(|&a| core[a])
        else {
            break;
        };
        core[a] = core[a].div_ceil(2);
    }
    for z0 in layers.clone().step_by(core[2]) {
        for y0 in (0..dims[1]).step_by(core[1]) {
            for x0 in (0..dims[0]).step_by(core[0]) {
                let lo = [x0, y0, z0];
                let hi = [
                    (x0 + core[0]).min(dims[0]),
                    (y0 + core[1]).min(dims[1]),
                    (z0 + core[2]).min(layers.end),
                ];
                transform_tile(grid, limit, reach, lo, hi, band);
            }
        }
    }
}

/// Transforms the core `lo..hi` (per axis) with its halo and ORs its cells within `limit` into
/// `band`.
fn transform_tile(
    grid: &VoxelGrid,
    limit: f64,
    reach: usize,
    lo: [usize; 3],
    hi: [usize; 3],
    band: &mut Band<'_>,
) {
    let dims = grid.dims().map(|n| n as usize);
    let from: [usize; 3] = std::array::from_fn(|a| lo[a].saturating_sub(reach));
    let to: [usize; 3] = std::array::from_fn(|a| (hi[a] + reach).min(dims[a]));
    let size: [usize; 3] = std::array::from_fn(|a| to[a] - from[a]);
    let mut tile = VoxelGrid::new(size.map(|n| n as u32), grid.resolution_m(), grid.origin())
        .expect("a tile is a non-empty part of a valid grid");
    let mut row = vec![0u64; size[0].div_ceil(64)];
    let mut any = false;
    for k in 0..size[2] {
        for j in 0..size[1] {
            let src = from[0] + dims[0] * (from[1] + j + dims[1] * (from[2] + k));
            if read_row(grid.words(), src, size[0], &mut row) {
                any = true;
                let dst = size[0] * (j + size[1] * k);
                for (t, &v) in row.iter().enumerate() {
                    tile.or_bits_at(dst + 64 * t, v);
                }
            }
        }
    }
    if !any {
        return;
    }
    let short_axes = size.iter().all(|&n| n <= MAX_INTEGER_AXIS as usize);
    let core = Core {
        lo,
        hi,
        from,
        size,
        nx: dims[0],
        ny: dims[1],
    };
    if short_axes && limit < f64::from(u16::MAX) {
        let limit = limit as u16;
        core.mark(&half_cell_squares(&tile, limit + 1), limit, band);
    } else if short_axes && limit < f64::from(u32::MAX) {
        let limit = limit as u32;
        core.mark(&half_cell_squares(&tile, limit + 1), limit, band);
    } else {
        core.mark(&half_cell_squares(&tile, limit + 1.0), limit, band);
    }
}

/// Where a tile's core sits, in the grid and in the tile.
struct Core {
    lo: [usize; 3],
    hi: [usize; 3],
    from: [usize; 3],
    size: [usize; 3],
    nx: usize,
    ny: usize,
}

impl Core {
    /// ORs the core's cells with a squared distance of at most `limit` into `band`, row by row.
    fn mark<S: Lane>(&self, squares: &[S], limit: S, band: &mut Band<'_>) {
        let width = self.hi[0] - self.lo[0];
        let mut row = vec![0u64; width.div_ceil(64)];
        for k in self.lo[2]..self.hi[2] {
            for j in self.lo[1]..self.hi[1] {
                let at = (self.lo[0] - self.from[0])
                    + self.size[0] * ((j - self.from[1]) + self.size[1] * (k - self.from[2]));
                row.fill(0);
                for (i, &v) in squares[at..at + width].iter().enumerate() {
                    if v <= limit {
                        row[i >> 6] |= 1 << (i & 63);
                    }
                }
                band.or_row(self.lo[0] + self.nx * (j + self.ny * k), &row);
            }
        }
    }
}

#[cfg(test)]
mod tests;
