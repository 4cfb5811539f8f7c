//! The ground's exact range under the columns of a grid, one row segment at a time.

use rayon::prelude::*;

use super::super::{Dem, GeoFrame, Result};
use super::lattice::Lattice;
use super::mark::{Levels, RowOut};
use crate::VoxelGrid;

/// Finds the lowest and highest ground over each column's square: the square is projected
/// through its four corners into DEM pixels, widened by the projection's interpolation error,
/// and the bilinear surface's exact range over that box is taken ([`Dem::range_over_box`]).
pub(super) struct GroundPass<'a> {
    dem: &'a Dem,
    lattice: Lattice,
    /// The frame's altitude, subtracted from DEM heights to give local `z`.
    alt_m: f64,
    /// How far each column's pixel box is widened, pixels.
    margin_px: f64,
    /// Columns along x and y.
    dims: [usize; 2],
    resolution_m: f64,
    origin_xy: [f64; 2],
}

/// Corner buffers reused from one row segment to the next.
#[derive(Default)]
pub(super) struct RowBuffers {
    south: Vec<[f64; 2]>,
    north: Vec<[f64; 2]>,
    /// The corner row and first corner `north` holds, if any: the next row's `south`.
    north_at: Option<(usize, usize)>,
}

/// Columns per run of [`GroundPass::row_levels`]: a 1 m column is about a thirtieth of a 30 m
/// pixel, so a run's box mostly stays within a patch or two and its ground within a level.
const RUN_COLUMNS: usize = 32;

/// Levels of the tree of runs [`GroundPass::run`] visits in [`RUN_COLUMNS`] columns, down to
/// single columns.
const LEVELS: usize = RUN_COLUMNS.trailing_zeros() as usize + 1;

/// Nodes of that tree.
const TREE_NODES: usize = (1 << LEVELS) - 1;

/// The pixel boxes of a chunk's runs, `[u_lo, u_hi] × [v_lo, v_hi]` per node: run `k` of level
/// `l` (columns `k · s` to `(k + 1) · s` of the chunk, `s = RUN_COLUMNS >> l`) at node
/// `2^l − 1 + k`, whose halves are nodes `2n + 1` and `2n + 2`. Flat arrays, so a node is
/// written and read a number at a time.
struct RunBoxes {
    u_lo: [f64; TREE_NODES],
    u_hi: [f64; TREE_NODES],
    v_lo: [f64; TREE_NODES],
    v_hi: [f64; TREE_NODES],
}

impl Default for RunBoxes {
    fn default() -> Self {
        Self {
            u_lo: [0.0; TREE_NODES],
            u_hi: [0.0; TREE_NODES],
            v_lo: [0.0; TREE_NODES],
            v_hi: [0.0; TREE_NODES],
        }
    }
}

impl RunBoxes {
    /// The node of run `k` of level `level`.
    #[inline]
    fn node([level, k]: [usize; 2]) -> usize {
        (1 << level) - 1 + k
    }
}

/// A row segment's corners and what its runs share.
struct Row<'a> {
    j: usize,
    /// The segment's first column.
    i0: usize,
    /// Corners on grid lines `j` and `j + 1` from column `i0`.
    south: &'a [[f64; 2]],
    north: &'a [[f64; 2]],
    levels: &'a Levels<'a>,
    /// The bound on subtracting the frame's altitude, metres.
    alt_pad: f64,
}

impl<'a> GroundPass<'a> {
    /// The pass over `grid`'s columns, whose coordinates are `frame`'s local metres.
    ///
    /// # Errors
    /// As [`Lattice::new`].
    pub(super) fn new(grid: &VoxelGrid, frame: &GeoFrame, dem: &'a Dem) -> Result<Self> {
        let [nx, ny, _] = grid.dims();
        let (resolution_m, origin) = (grid.resolution_m(), grid.origin());
        let origin_xy = [origin.x, origin.y];
        let lattice = Lattice::new(frame, dem, [nx, ny], resolution_m, origin_xy)?;
        Ok(Self {
            dem,
            margin_px: 2.0 * lattice.error_px + 1e-9,
            lattice,
            alt_m: frame.alt_m(),
            dims: [nx as usize, ny as usize],
            resolution_m,
            origin_xy,
        })
    }

    /// The largest error of the interpolated corner positions, DEM pixels (already added to every
    /// column's footprint).
    pub(super) fn lattice_error_px(&self) -> f64 {
        self.lattice.error_px
    }

    /// The `[lowest, highest]` ground, local `z` metres, over columns `(i0 + n, j)` for
    /// `n < out.len()` into `out`. The corners of row `j + 1` stay in `corners`, so the segment
    /// of row `j + 1` from the same `i0` projects only its north corners.
    ///
    /// # Errors
    /// [`super::super::GeoError::OutsideDem`] when a column's square reaches beyond the DEM,
    /// [`super::super::GeoError::Void`] when it needs a void: for the first such column.
    pub(super) fn row(
        &self,
        j: usize,
        i0: usize,
        corners: &mut RowBuffers,
        out: &mut [[f64; 2]],
    ) -> Result<()> {
        let n = out.len() + 1;
        self.corner_rows(j, i0, n, corners);
        let (south, north) = (&corners.south, &corners.north);
        for (m, cell) in out.iter_mut().enumerate() {
            let c = [south[m], south[m + 1], north[m], north[m + 1]];
            let u = span(c.iter().map(|c| c[0]), self.margin_px);
            let v = span(c.iter().map(|c| c[1]), self.margin_px);
            let (lo, hi) = self.dem.range_over_box(u, v, || {
                self.lattice.lonlat_hint(
                    self.origin_xy[0] + (i0 + m) as f64 * self.resolution_m,
                    self.origin_xy[1] + j as f64 * self.resolution_m,
                )
            })?;
            *cell = [lo - self.alt_m, hi - self.alt_m];
        }
        Ok(())
    }

    /// Fills `corners` with the `n` lattice corners from column `i0` on grid lines `j` (south)
    /// and `j + 1` (north), reusing the previous call's north row when it was line `j`.
    fn corner_rows(&self, j: usize, i0: usize, n: usize, corners: &mut RowBuffers) {
        if corners.north_at == Some((j, i0)) && corners.north.len() == n {
            std::mem::swap(&mut corners.south, &mut corners.north);
        } else {
            corners.south.resize(n, [0.0; 2]);
            self.lattice.row(j, i0, &mut corners.south);
        }
        corners.north.resize(n, [0.0; 2]);
        self.lattice.row(j + 1, i0, &mut corners.north);
        corners.north_at = Some((j + 1, i0));
    }

    /// The levels ([`Levels::column`]) of columns `(i, j)` for `i` in `columns`, appended to
    /// `out` with the extremes of their ground.
    ///
    /// The levels are those [`Self::row`]'s ranges give, bit for bit, found faster. The row is
    /// taken in runs of up to [`RUN_COLUMNS`] columns. The surface's range over the box that
    /// holds every column's pixel box in a run is evaluated from the DEM patches' bilinear
    /// coefficients; it holds each column's exact range ([`Dem::range_over_box`]) to within a
    /// bound on both roundings, so where every ground in that reach gives the same levels, they
    /// are the run's. Other runs are halved, down to single columns, whose range is evaluated
    /// alone and taken exactly where the bound could change its levels (about one in a
    /// million), where its box crosses more than one grid line either way, reaches the DEM's
    /// border or touches a void. The extremes are of evaluated ground, so they may differ from
    /// [`Self::row`]'s in the last bits.
    ///
    /// # Errors
    /// As [`Self::row`].
    pub(super) fn row_levels(
        &self,
        j: usize,
        columns: std::ops::Range<usize>,
        buffers: &mut RowBuffers,
        levels: &Levels<'_>,
        out: &mut RowOut,
    ) -> Result<()> {
        let i0 = columns.start;
        let len = columns.len();
        self.corner_rows(j, i0, len + 1, buffers);
        let row = Row {
            j,
            i0,
            south: &buffers.south,
            north: &buffers.north,
            levels,
            alt_pad: ROUNDING * self.alt_m.abs(),
        };
        let mut patches = PatchCache::default();
        let mut boxes = RunBoxes::default();
        for p in (0..len).step_by(RUN_COLUMNS) {
            let n = RUN_COLUMNS.min(len - p);
            self.boxes(&row, p, n, &mut boxes);
            self.run(&row, [0, 0], p..p + n, &boxes, &mut patches, out)?;
        }
        Ok(())
    }

    /// The pixel boxes of the runs [`Self::run`] may visit in the row's columns `start..start +
    /// n` (`n ≤ RUN_COLUMNS`): a single column's as [`Self::row`] takes it, a longer run's the
    /// union of its halves'.
    fn boxes(&self, row: &Row<'_>, start: usize, n: usize, boxes: &mut RunBoxes) {
        let RunBoxes {
            u_lo,
            u_hi,
            v_lo,
            v_hi,
        } = boxes;
        let margin = self.margin_px;
        let south = &row.south[start..=start + n];
        let north = &row.north[start..=start + n];
        let leaves = RunBoxes::node([LEVELS - 1, 0]);
        for (k, (s, nn)) in south.windows(2).zip(north.windows(2)).enumerate() {
            // In `span`'s order, so a column's box is the same to the bit.
            let c = [s[0], s[1], nn[0], nn[1]];
            let lo = |a: usize| {
                f64::INFINITY
                    .min(c[0][a])
                    .min(c[1][a])
                    .min(c[2][a])
                    .min(c[3][a])
            };
            let hi = |a: usize| {
                f64::NEG_INFINITY
                    .max(c[0][a])
                    .max(c[1][a])
                    .max(c[2][a])
                    .max(c[3][a])
            };
            u_lo[leaves + k] = lo(0) - margin;
            u_hi[leaves + k] = hi(0) + margin;
            v_lo[leaves + k] = lo(1) - margin;
            v_hi[leaves + k] = hi(1) + margin;
        }
        for level in (0..LEVELS - 1).rev() {
            let size = RUN_COLUMNS >> level;
            for k in 0..n.div_ceil(size) {
                let node = RunBoxes::node([level, k]);
                let (a, b) = (2 * node + 1, 2 * node + 2);
                // The second half is empty past the chunk's end.
                let b = if (2 * k + 1) * (size / 2) < n { b } else { a };
                u_lo[node] = u_lo[a].min(u_lo[b]);
                u_hi[node] = u_hi[a].max(u_hi[b]);
                v_lo[node] = v_lo[a].min(v_lo[b]);
                v_hi[node] = v_hi[a].max(v_hi[b]);
            }
        }
    }

    /// The levels of the row's columns `run` (indices from the segment's first; run `k` of
    /// its level in `boxes`) into `out`: the run's together if its bound allows, else each
    /// half's.
    fn run(
        &self,
        row: &Row<'_>,
        [level, k]: [usize; 2],
        run: std::ops::Range<usize>,
        boxes: &RunBoxes,
        patches: &mut PatchCache,
        out: &mut RowOut,
    ) -> Result<()> {
        let node = RunBoxes::node([level, k]);
        let (u, v) = (
            [boxes.u_lo[node], boxes.u_hi[node]],
            [boxes.v_lo[node], boxes.v_hi[node]],
        );
        if run.len() == 1 {
            return self.column(row, run.start, [u, v], patches, out);
        }
        // The union of the columns' boxes holds each.
        if let Some(([lo, hi], pad)) = self.enclose(u, v, patches) {
            let pad = pad + row.alt_pad;
            let g = [lo - self.alt_m, hi - self.alt_m];
            let columns = row.i0 + run.start..row.i0 + run.end;
            if let Some(l) = row.levels.run_within(columns, row.j, g, pad) {
                out.fill(l, run.len());
                // A column's ground is within `pad` of the run's: only a run that reaches past
                // the extremes so far can move them.
                if g[0] - pad <= out.ground_min_m || g[1] + pad >= out.ground_max_m {
                    for m in run {
                        out.extremes(self.evaluated(row, m, patches)?);
                    }
                }
                return Ok(());
            }
        }
        let half = RUN_COLUMNS >> (level + 1);
        let mid = (run.start + half).min(run.end);
        self.run(row, [level + 1, 2 * k], run.start..mid, boxes, patches, out)?;
        if mid < run.end {
            self.run(
                row,
                [level + 1, 2 * k + 1],
                mid..run.end,
                boxes,
                patches,
                out,
            )?;
        }
        Ok(())
    }

    /// The pixel box of the row's column `m`, as [`Self::row`] takes it.
    #[inline]
    fn column_box(&self, row: &Row<'_>, m: usize) -> [[f64; 2]; 2] {
        let c = [
            row.south[m],
            row.south[m + 1],
            row.north[m],
            row.north[m + 1],
        ];
        [
            span(c.iter().map(|c| c[0]), self.margin_px),
            span(c.iter().map(|c| c[1]), self.margin_px),
        ]
    }

    /// The exact ground of the row's column `m`, local `z` metres ([`Self::row`]'s).
    fn exact(&self, row: &Row<'_>, m: usize, [u, v]: [[f64; 2]; 2]) -> Result<[f64; 2]> {
        let (lo, hi) = self.dem.range_over_box(u, v, || {
            self.lattice.lonlat_hint(
                self.origin_xy[0] + (row.i0 + m) as f64 * self.resolution_m,
                self.origin_xy[1] + row.j as f64 * self.resolution_m,
            )
        })?;
        Ok([lo - self.alt_m, hi - self.alt_m])
    }

    /// The ground of the row's column `m`, local `z` metres: evaluated where it can be, else
    /// exact.
    fn evaluated(&self, row: &Row<'_>, m: usize, patches: &mut PatchCache) -> Result<[f64; 2]> {
        let [u, v] = self.column_box(row, m);
        match self.enclose(u, v, patches) {
            Some(([lo, hi], _)) => Ok([lo - self.alt_m, hi - self.alt_m]),
            None => self.exact(row, m, [u, v]),
        }
    }

    /// The levels of the row's column `m` (pixel box `u × v`) alone into `out`: from its evaluated range where its
    /// bound allows, else from the exact one.
    fn column(
        &self,
        row: &Row<'_>,
        m: usize,
        [u, v]: [[f64; 2]; 2],
        patches: &mut PatchCache,
        out: &mut RowOut,
    ) -> Result<()> {
        let i = row.i0 + m;
        let sure = self.enclose(u, v, patches).and_then(|([lo, hi], pad)| {
            let g = [lo - self.alt_m, hi - self.alt_m];
            row.levels
                .column_within(i, row.j, g, pad + row.alt_pad)
                .map(|l| (g, l))
        });
        if let Some((g, l)) = sure {
            out.push(g, l);
        } else {
            let g = self.exact(row, m, [u, v])?;
            out.push(g, row.levels.column(i, row.j, g));
        }
        Ok(())
    }

    /// The bilinear surface's `[lowest, highest]` over the pixel box `u × v`, DEM metres, from
    /// the patches' coefficients, and how far it may be from [`Dem::range_over_box`]'s; `None`
    /// for a box outside the pixel centres, across more than one grid line either way, or on a
    /// void. The surface's extremes over the part of the box in one patch are at that part's
    /// corners, as [`Dem::range_over_box`] takes them.
    #[inline]
    fn enclose(
        &self,
        u: [f64; 2],
        v: [f64; 2],
        patches: &mut PatchCache,
    ) -> Option<([f64; 2], f64)> {
        let (w, h) = (self.dem.width() as usize, self.dem.height() as usize);
        let (us, vs) = (parts(u, w)?, parts(v, h)?);
        let (mut lo, mut hi, mut size) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for &(r, fv) in vs.iter().flatten() {
            for &(c, fu) in us.iter().flatten() {
                let [a, b, cc, d, largest] = patches.get(self.dem, w, c, r)?;
                // h = a + b·fu + (cc + d·fu)·fv, at the part's four corners.
                for fu in fu {
                    let (at_v0, slope) = (a + b * fu, cc + d * fu);
                    for fv in fv {
                        let z = at_v0 + slope * fv;
                        lo = lo.min(z);
                        hi = hi.max(z);
                    }
                }
                size = size.max(largest);
            }
        }
        Some(([lo, hi], ROUNDING * (1.0 + size)))
    }

    /// Whether no column can fail: every column's pixel box lies inside the DEM's pixel centres
    /// and every pixel the boxes may read holds a height. `false` says only that one may fail.
    pub(super) fn cannot_fail(&self) -> bool {
        // Corners are convex combinations of the lattice's nodes, up to rounding.
        let pad = self.margin_px + 1e-6;
        let [lo, hi] = self.lattice.bounds();
        let (w, h) = (self.dem.width() as usize, self.dem.height() as usize);
        let [u0, v0, u1, v1] = [lo[0] - pad, lo[1] - pad, hi[0] + pad, hi[1] + pad];
        let inside = u0 >= 0.0 && v0 >= 0.0 && u1 <= (w - 1) as f64 && v1 <= (h - 1) as f64;
        if !inside {
            return false;
        }
        // Inside, so the casts are the floors; a height reads the pixel after the floor too.
        let columns = u0 as usize..=(u1 as usize + 1).min(w - 1);
        let heights = self.dem.heights();
        (v0 as usize..=(v1 as usize + 1).min(h - 1)).all(|r| {
            heights[r * w + columns.start()..=r * w + columns.end()]
                .iter()
                .all(|g| !g.is_nan())
        })
    }

    /// The first error of [`Self::row`] over the grid's rows, in row order, if any.
    ///
    /// # Errors
    /// As [`Self::row`].
    pub(super) fn check(&self) -> Result<()> {
        let [nx, ny] = self.dims;
        let rows: Vec<Result<()>> = (0..ny)
            .into_par_iter()
            .map_init(
                || (RowBuffers::default(), vec![[0.0; 2]; nx]),
                |(corners, out), j| self.row(j, 0, corners, out),
            )
            .collect();
        rows.into_iter().collect()
    }

    /// `[lowest, highest]` ground, local `z` metres, of every column, row-major (`j * nx + i`).
    ///
    /// # Errors
    /// As [`Self::check`].
    pub(super) fn all(&self) -> Result<Vec<[f64; 2]>> {
        let [nx, ny] = self.dims;
        let mut ranges = vec![[0.0; 2]; nx * ny];
        let rows: Vec<Result<()>> = ranges
            .par_chunks_mut(nx)
            .enumerate()
            .map_init(RowBuffers::default, |corners, (j, out)| {
                self.row(j, 0, corners, out)
            })
            .collect();
        rows.into_iter().collect::<Result<()>>()?;
        Ok(ranges)
    }
}

/// A bound, relative to the heights' size, on how far two evaluations of the bilinear surface at
/// the same point (in any order of a dozen operations) and a subtraction of the frame's altitude
/// can differ: some ten thousand times their rounding.
const ROUNDING: f64 = 1e-12;

/// A patch's first column (or row) and an interval's ends in it, `[0, 1]` across the patch.
type Part = (usize, [f64; 2]);

/// The patches a pixel interval `[a, b]` lies in (at most two): each patch's first column (or
/// row) `c` and the interval's ends in it, `[a − c, b − c]` cut to `[0, 1]`. `None` outside the
/// centres `[0, n − 1]`, for fewer than two pixels, or across more than one grid line.
#[inline]
fn parts([a, b]: [f64; 2], n: usize) -> Option<[Option<Part>; 2]> {
    let last = n.checked_sub(2)?;
    if !(a >= 0.0 && b <= (n - 1) as f64) {
        return None;
    }
    // Non-negative, so the casts are the floors; the last patch also holds the last centres.
    let (c0, c1) = ((a as usize).min(last), (b as usize).min(last));
    if c1 == c0 {
        Some([Some((c0, [a - c0 as f64, b - c0 as f64])), None])
    } else if c1 == c0 + 1 {
        Some([
            Some((c0, [a - c0 as f64, 1.0])),
            Some((c1, [0.0, b - c1 as f64])),
        ])
    } else {
        None
    }
}

/// The bilinear coefficients of the last patches used, one slot per parity of the patch's
/// column and row: a run's box mostly covers one to four neighbouring patches, which then all
/// stay.
#[derive(Default)]
struct PatchCache {
    slots: [Option<Slot>; 4],
}

/// A patch's first column and row, and `a`, `b`, `c`, `d` of `h = a + b·fu + c·fv + d·fu·fv`
/// with the largest `|height|`.
type Slot = ((usize, usize), [f64; 5]);

impl PatchCache {
    /// The coefficients of the patch of pixels `(c, r)` to `(c + 1, r + 1)` of a DEM `w` pixels
    /// wide, `None` if one is a void.
    #[inline]
    fn get(&mut self, dem: &Dem, w: usize, c: usize, r: usize) -> Option<[f64; 5]> {
        let slot = &mut self.slots[(c & 1) | (r & 1) << 1];
        match slot {
            Some((at, coefficients)) if *at == (c, r) => Some(*coefficients),
            _ => {
                let heights = dem.heights();
                let at = r * w + c;
                let p = [
                    heights[at],
                    heights[at + 1],
                    heights[at + w],
                    heights[at + w + 1],
                ];
                if p.iter().any(|h| h.is_nan()) {
                    return None;
                }
                let [p0, p1, p2, p3] = p.map(f64::from);
                let largest = p0.abs().max(p1.abs()).max(p2.abs()).max(p3.abs());
                let coefficients = [p0, p1 - p0, p2 - p0, p3 - p2 - p1 + p0, largest];
                *slot = Some(((c, r), coefficients));
                Some(coefficients)
            }
        }
    }
}

/// `[min − margin, max + margin]` of `values`.
fn span(values: impl Iterator<Item = f64>, margin: f64) -> [f64; 2] {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    [lo - margin, hi + margin]
}
