//! The ground and the height rules marked into the grid's bits, streamed band by band.
//!
//! The bits are layer-major (flat index `k · nx · ny + j · nx + i`), so a band of consecutive
//! columns is one run of bits in every layer. Each band finds its columns' ground, turns it into
//! the levels each column blocks below and from, and writes its runs straight into the grid:
//! nothing per column outlives the band.

use rayon::prelude::*;

use super::super::Result;
use super::ground::{GroundPass, RowBuffers};
use super::{AltitudeRules, BOUNDARY_TOLERANCE, TerrainReport};
use crate::VoxelGrid;

/// Columns per band, a multiple of 64: a band's levels (8 bytes a column) stay in cache, and a
/// 2 km grid at 1 m still has some 250 bands to share between threads.
const BAND_COLUMNS: usize = 64 * 256;

/// The levels a column blocks, from its ground and the height rules.
pub(super) struct Levels<'a> {
    origin: [f64; 3],
    resolution_m: f64,
    /// `1 / resolution_m`.
    inverse: f64,
    /// A bound, in levels, on the rounding of a level's arithmetic where it matters (levels
    /// within two of the grid), with a thousandfold margin.
    slack: f64,
    nz: u32,
    rules: &'a AltitudeRules,
}

impl<'a> Levels<'a> {
    /// The levels of `grid`'s columns under `rules`.
    pub(super) fn new(grid: &VoxelGrid, rules: &'a AltitudeRules) -> Self {
        let (o, resolution_m, nz) = (grid.origin(), grid.resolution_m(), grid.nz());
        let inverse = 1.0 / resolution_m;
        let offsets = o.z.abs() + rules.min_agl_m.unwrap_or(0.0) + rules.max_agl_m.unwrap_or(0.0);
        Self {
            origin: [o.x, o.y, o.z],
            resolution_m,
            inverse,
            slack: 1e-12 * (1.0 + offsets * inverse + f64::from(nz)),
            nz,
            rules,
        }
    }

    /// `[ground, bottom, top]` of column `(i, j)` with ground `[lo, hi]` (local `z`): cells below
    /// `ground` are ground, cells below `bottom` (≥ `ground`) are ground or under the floor, and
    /// cells from `top` up are above the ceiling (`nz` without one).
    #[inline]
    pub(super) fn column(&self, i: usize, j: usize, [lo, hi]: [f64; 2]) -> [u32; 3] {
        let level = |z: f64| (z - self.origin[2]) / self.resolution_m;
        // The lowest cell whose bottom is at or above `z`, and the lowest whose top is above it.
        let up = |z: f64| ceil_within(level(z) - BOUNDARY_TOLERANCE, self.nz);
        let down = |z: f64| floor_within(level(z) + BOUNDARY_TOLERANCE, self.nz);
        let ground = up(hi);
        let bottom = match self.rules.min_agl_m {
            Some(floor) if !self.exempt(i, j) => up(hi + floor).max(ground),
            _ => ground,
        };
        // A cell whose top is above the ceiling: k + 1 > level(ceiling).
        let top = self.rules.max_agl_m.map_or(self.nz, |c| down(lo + c));
        [ground, bottom, top]
    }

    /// [`Self::column`] for a column whose ground is known only to within `pad` metres of
    /// `[lo, hi]`: the levels if every ground in that reach (and the rounding of the levels'
    /// own arithmetic) gives the same, `None` otherwise.
    #[inline]
    pub(super) fn column_within(
        &self,
        i: usize,
        j: usize,
        [lo, hi]: [f64; 2],
        pad: f64,
    ) -> Option<[u32; 3]> {
        // The reach of the level `(z − z0) / resolution` (± tolerance) over `z ± pad`, widened by
        // the rounding of the division, the additions and the product. Far from the grid, both
        // ends clamp alike whatever the rounding.
        let d = pad * self.inverse + self.slack;
        let reach = |z: f64, shift: f64| {
            let x = (z - self.origin[2]) * self.inverse + shift;
            [x - d, x + d]
        };
        // Both ends give the same level `k` when the upper one does not pass `k`'s boundary or
        // `k` is the clamp's top.
        let up = |z: f64| {
            let [a, b] = reach(z, -BOUNDARY_TOLERANCE);
            let k = ceil_within(a, self.nz);
            (b <= f64::from(k) || k == self.nz).then_some(k)
        };
        let down = |z: f64| {
            let [a, b] = reach(z, BOUNDARY_TOLERANCE);
            let k = floor_within(a, self.nz);
            (b < f64::from(k) + 1.0 || k == self.nz).then_some(k)
        };
        let ground = up(hi)?;
        let bottom = match self.rules.min_agl_m {
            Some(floor) if !self.exempt(i, j) => up(hi + floor)?.max(ground),
            _ => ground,
        };
        let top = match self.rules.max_agl_m {
            Some(c) => down(lo + c)?,
            None => self.nz,
        };
        Some([ground, bottom, top])
    }

    /// The levels shared by columns `(i, j)` for `i` in `columns` whose ground is known only to
    /// be within `pad` metres of `[lo, hi]` (each column's lowest and highest ground both lie
    /// in that reach): the levels if every such ground gives the same (as
    /// [`Self::column_within`] decides), `None` otherwise.
    pub(super) fn run_within(
        &self,
        columns: std::ops::Range<usize>,
        j: usize,
        [lo, hi]: [f64; 2],
        pad: f64,
    ) -> Option<[u32; 3]> {
        // The reach of the level from `z_lo − pad` to `z_hi + pad`, as `column_within` widens it.
        let d = pad * self.inverse + self.slack;
        let reach = |z_lo: f64, z_hi: f64, shift: f64| {
            let x = |z: f64| (z - self.origin[2]) * self.inverse + shift;
            [x(z_lo) - d, x(z_hi) + d]
        };
        let up = |z_lo: f64, z_hi: f64| {
            let [a, b] = reach(z_lo, z_hi, -BOUNDARY_TOLERANCE);
            let k = ceil_within(a, self.nz);
            (b <= f64::from(k) || k == self.nz).then_some(k)
        };
        let down = |z_lo: f64, z_hi: f64| {
            let [a, b] = reach(z_lo, z_hi, BOUNDARY_TOLERANCE);
            let k = floor_within(a, self.nz);
            (b < f64::from(k) + 1.0 || k == self.nz).then_some(k)
        };
        let ground = up(lo, hi)?;
        let bottom = match self.rules.min_agl_m {
            Some(floor) => {
                // The floor's exemption is per column: the run shares levels only if it is
                // exempt throughout or nowhere.
                let exempt = self.exempt(columns.start, j);
                if self.rules.exempt_xy_m.is_empty() {
                    up(lo + floor, hi + floor)?.max(ground)
                } else if columns.clone().any(|i| self.exempt(i, j) != exempt) {
                    return None;
                } else if exempt {
                    ground
                } else {
                    up(lo + floor, hi + floor)?.max(ground)
                }
            }
            None => ground,
        };
        let top = match self.rules.max_agl_m {
            Some(c) => down(lo + c, hi + c)?,
            None => self.nz,
        };
        Some([ground, bottom, top])
    }

    /// Whether column `(i, j)`'s square comes within the exemption radius of a take-off or
    /// landing point.
    fn exempt(&self, i: usize, j: usize) -> bool {
        let res = self.resolution_m;
        let (x0, y0) = (
            self.origin[0] + i as f64 * res,
            self.origin[1] + j as f64 * res,
        );
        let r2 = self.rules.exempt_radius_m * self.rules.exempt_radius_m;
        self.rules.exempt_xy_m.iter().any(|p| {
            let dx = (p[0] - p[0].clamp(x0, x0 + res)).abs();
            let dy = (p[1] - p[1].clamp(y0, y0 + res)).abs();
            dx * dx + dy * dy <= r2
        })
    }
}

/// `⌈x⌉` clamped to `0..=n` (0 for NaN), without a call to the library's `ceil`.
#[inline]
pub(super) fn ceil_within(x: f64, n: u32) -> u32 {
    // The bounds are integers, so clamping first does not change the result.
    let x = x.clamp(0.0, f64::from(n));
    let t = x as u32; // the floor, x ≥ 0
    t + u32::from(f64::from(t) < x)
}

/// `⌊x⌋` clamped to `0..=n` (0 for NaN).
#[inline]
pub(super) fn floor_within(x: f64, n: u32) -> u32 {
    x.clamp(0.0, f64::from(n)) as u32
}

/// The levels of a band's columns in order, and the extremes of their ground.
pub(super) struct RowOut {
    /// `ground`, `bottom` and `top` ([`Levels::column`]) per column.
    pub(super) ground: Vec<u32>,
    pub(super) bottom: Vec<u32>,
    pub(super) top: Vec<u32>,
    /// The lowest and highest ground pushed or passed to [`Self::extremes`], local `z` metres.
    pub(super) ground_min_m: f64,
    pub(super) ground_max_m: f64,
}

impl Default for RowOut {
    fn default() -> Self {
        Self {
            ground: Vec::new(),
            bottom: Vec::new(),
            top: Vec::new(),
            ground_min_m: f64::INFINITY,
            ground_max_m: f64::NEG_INFINITY,
        }
    }
}

impl RowOut {
    /// Empties the levels and resets the extremes.
    fn clear(&mut self) {
        self.ground.clear();
        self.bottom.clear();
        self.top.clear();
        self.ground_min_m = f64::INFINITY;
        self.ground_max_m = f64::NEG_INFINITY;
    }

    /// One column's levels, with its `[lowest, highest]` ground.
    #[inline]
    pub(super) fn push(&mut self, g: [f64; 2], [ground, bottom, top]: [u32; 3]) {
        self.extremes(g);
        self.ground.push(ground);
        self.bottom.push(bottom);
        self.top.push(top);
    }

    /// `n` columns with the same levels.
    #[inline]
    pub(super) fn fill(&mut self, [ground, bottom, top]: [u32; 3], n: usize) {
        let len = self.ground.len() + n;
        self.ground.resize(len, ground);
        self.bottom.resize(len, bottom);
        self.top.resize(len, top);
    }

    /// Takes a column's `[lowest, highest]` ground into the extremes.
    #[inline]
    pub(super) fn extremes(&mut self, [lo, hi]: [f64; 2]) {
        self.ground_min_m = self.ground_min_m.min(lo);
        self.ground_max_m = self.ground_max_m.max(hi);
    }
}

/// Per-band buffers, reused from band to band.
#[derive(Default)]
struct Scratch {
    buffers: RowBuffers,
    /// The band's levels.
    out: RowOut,
    /// Per 64 columns of the band: the smallest and largest `bottom`, smallest and largest `top`.
    runs: Vec<[u32; 4]>,
}

/// What one band found, and the bits it shares with its neighbours.
struct BandOut {
    report: TerrainReport,
    /// `(word, bits)` to OR into words the band shares with the next or previous run of bits.
    edges: Vec<(usize, u64)>,
}

/// Marks the ground and the rules of every column into `grid`, band by band in parallel, and
/// reports the cells (without `lattice_error_px`). Cells already occupied stay occupied.
///
/// # Errors
/// As [`GroundPass::row`]: the first failing band's first error. A caller that must leave the
/// grid untouched on failure checks the columns first ([`GroundPass::check`]).
pub(super) fn build(
    grid: &mut VoxelGrid,
    pass: &GroundPass<'_>,
    levels: &Levels<'_>,
) -> Result<TerrainReport> {
    let [nx, ny, nz] = grid.dims().map(|d| d as usize);
    let layer = nx * ny;
    let bands = layer.div_ceil(BAND_COLUMNS);
    let band_range = |b: usize| b * BAND_COLUMNS..((b + 1) * BAND_COLUMNS).min(layer);
    // Each band's whole words in every layer, split off in increasing order: the words a band
    // owns are disjoint from every other band's, so bands write them without locks. A word
    // that holds bits of two bands (or two layers) is an edge, ORed in afterwards.
    let mut pieces: Vec<Vec<&mut [u64]>> = (0..bands).map(|_| Vec::with_capacity(nz)).collect();
    let mut rest = grid.words_mut();
    let mut at = 0;
    for k in 0..nz {
        for (b, own) in pieces.iter_mut().enumerate() {
            let columns = band_range(b);
            let first = (k * layer + columns.start).div_ceil(64);
            let end = ((k * layer + columns.end) / 64).max(first);
            let (_, tail) = std::mem::take(&mut rest).split_at_mut(first - at);
            let (piece, tail) = tail.split_at_mut(end - first);
            own.push(piece);
            (rest, at) = (tail, end);
        }
    }
    let outs: Vec<Result<BandOut>> = pieces
        .into_par_iter()
        .enumerate()
        .map_init(Scratch::default, |scratch, (b, own)| {
            band(scratch, pass, levels, [nx, layer], band_range(b), own)
        })
        .collect();
    let words = grid.words_mut();
    let mut report = TerrainReport {
        ground_min_m: f64::INFINITY,
        ground_max_m: f64::NEG_INFINITY,
        ..TerrainReport::default()
    };
    for out in outs {
        let out = out?;
        for (w, bits) in out.edges {
            words[w] |= bits;
        }
        let r = out.report;
        report.ground_min_m = report.ground_min_m.min(r.ground_min_m);
        report.ground_max_m = report.ground_max_m.max(r.ground_max_m);
        report.ground_cells += r.ground_cells;
        report.floor_cells += r.floor_cells;
        report.ceiling_cells += r.ceiling_cells;
    }
    Ok(report)
}

/// One band: the levels of columns `columns` (of `nx` per row, `layer` per layer), then, layer by
/// layer, its run of bits, written into `own` (its whole words, one slice per layer) or returned
/// as edges.
fn band(
    scratch: &mut Scratch,
    pass: &GroundPass<'_>,
    levels: &Levels<'_>,
    [nx, layer]: [usize; 2],
    columns: std::ops::Range<usize>,
    mut own: Vec<&mut [u64]>,
) -> Result<BandOut> {
    let nz = levels.nz;
    let mut report = TerrainReport::default();
    let Scratch { buffers, out, runs } = scratch;
    out.clear();
    let mut c = columns.start;
    while c < columns.end {
        let (j, i0) = (c / nx, c % nx);
        let i1 = nx.min(i0 + columns.end - c);
        pass.row_levels(j, i0..i1, buffers, levels, out)?;
        c += i1 - i0;
    }
    report.ground_min_m = out.ground_min_m;
    report.ground_max_m = out.ground_max_m;
    let (bottom, top) = (&out.bottom, &out.top);
    for ((&kg, &b), &t) in out.ground.iter().zip(bottom).zip(top) {
        report.ground_cells += u64::from(kg);
        report.floor_cells += u64::from(b - kg);
        report.ceiling_cells += u64::from(nz - t.max(b));
    }
    runs.clear();
    runs.extend(bottom.chunks(64).zip(top.chunks(64)).map(|(b, t)| {
        let ((b0, b1), (t0, t1)) = (min_max(b), min_max(t));
        [b0, b1, t0, t1]
    }));
    // Layers from the band's highest bottom to its lowest top are free in every column.
    let mut edges = Vec::new();
    let whole_words = columns.start.is_multiple_of(64)
        && columns.len().is_multiple_of(64)
        && layer.is_multiple_of(64);
    if whole_words {
        // Every run is one word the band owns in every layer: run by run, only its blocked
        // layers are visited, and the run's words stay in cache from one run to the next
        // seven that share their cache lines.
        for (n, (&run, (b, t))) in runs
            .iter()
            .zip(bottom.chunks(64).zip(top.chunks(64)))
            .enumerate()
        {
            let [_, b1, t0, _] = run;
            let free = if b1 < t0 { b1..t0 } else { nz..nz };
            for k in (0..free.start).chain(free.end..nz) {
                own[k as usize][n] |= run_bits(k, run, b, t);
            }
        }
        return Ok(BandOut { report, edges });
    }
    // Layers from the band's highest bottom to its lowest top are free in every column.
    let free =
        runs.iter().map(|r| r[1]).max().unwrap_or(0)..runs.iter().map(|r| r[2]).min().unwrap_or(nz);
    for (k, piece) in (0..nz).zip(own.iter_mut()) {
        if free.contains(&k) {
            continue;
        }
        let start = k as usize * layer + columns.start;
        let (w0, shift) = (start / 64, start % 64);
        let first_own = start.div_ceil(64);
        let mut put = |w: usize, bits: u64| {
            if bits == 0 {
                return;
            }
            if let Some(word) = w.checked_sub(first_own).and_then(|n| piece.get_mut(n)) {
                *word |= bits;
            } else {
                edges.push((w, bits));
            }
        };
        // Run `n`'s bits land at bit `shift` of word `w0 + n` and spill into the next word.
        let mut spill = 0;
        for (n, (&run, (b, t))) in runs
            .iter()
            .zip(bottom.chunks(64).zip(top.chunks(64)))
            .enumerate()
        {
            let bits = run_bits(k, run, b, t);
            if shift == 0 {
                put(w0 + n, bits);
            } else {
                put(w0 + n, bits << shift | spill);
                spill = bits >> (64 - shift);
            }
        }
        if shift != 0 {
            put(w0 + runs.len(), spill);
        }
    }
    Ok(BandOut { report, edges })
}

/// The bits of layer `k` in a run of columns with `bottom` and `top` (bit `n` for column `n`), and
/// `[b0, b1, t0, t1]` their smallest and largest `bottom` and `top`: most runs are blocked in
/// all or none of their columns, which the ranges tell without looking at each.
#[inline]
fn run_bits(k: u32, [b0, b1, t0, t1]: [u32; 4], bottom: &[u32], top: &[u32]) -> u64 {
    if k < b0 || k >= t1 {
        u64::MAX >> (64 - bottom.len())
    } else if k >= b1 && k < t0 {
        0
    } else {
        bottom
            .iter()
            .zip(top)
            .enumerate()
            .fold(0, |w, (n, (&b, &t))| w | u64::from(k < b || k >= t) << n)
    }
}

/// The smallest and largest of `values` (`(u32::MAX, 0)` when empty).
fn min_max(values: &[u32]) -> (u32, u32) {
    values
        .iter()
        .fold((u32::MAX, 0), |(lo, hi), &v| (lo.min(v), hi.max(v)))
}
