//! The ground's exact range under the columns of a grid, one row segment at a time.

use rayon::prelude::*;

use super::super::{Dem, GeoFrame, Result};
use super::lattice::Lattice;
use super::mark::Levels;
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
pub(super) struct Corners {
    south: Vec<[f64; 2]>,
    north: Vec<[f64; 2]>,
    /// The corner row and first corner `north` holds, if any: the next row's `south`.
    north_at: Option<(usize, usize)>,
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
        corners: &mut Corners,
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
    fn corner_rows(&self, j: usize, i0: usize, n: usize, corners: &mut Corners) {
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

    /// The levels ([`Levels::column`]) of columns `(i, j)` for `i` in `columns`, passed to
    /// `each` with the column's `[lowest, highest]` ground, local `z` metres.
    ///
    /// The levels are those [`Self::row`]'s ranges give, bit for bit, found faster: the range
    /// is evaluated from the DEM patches' bilinear coefficients, which agrees with
    /// [`Dem::range_over_box`] to within a bound on both roundings, and a column whose levels
    /// that bound could change (about one in a million), whose box crosses more than one grid
    /// line either way, reaches the DEM's border or touches a void gets the exact range. The
    /// ground passed along is the evaluated one, so it may differ from [`Self::row`]'s in the
    /// last bits.
    ///
    /// # Errors
    /// As [`Self::row`].
    pub(super) fn row_levels(
        &self,
        j: usize,
        columns: std::ops::Range<usize>,
        corners: &mut Corners,
        levels: &Levels<'_>,
        mut each: impl FnMut([f64; 2], [u32; 3]),
    ) -> Result<()> {
        let i0 = columns.start;
        let n = columns.len() + 1;
        self.corner_rows(j, i0, n, corners);
        let (south, north) = (&corners.south, &corners.north);
        let mut patches = PatchCache::default();
        let alt_pad = ROUNDING * self.alt_m.abs();
        for (m, i) in columns.enumerate() {
            let c = [south[m], south[m + 1], north[m], north[m + 1]];
            let u = span(c.iter().map(|c| c[0]), self.margin_px);
            let v = span(c.iter().map(|c| c[1]), self.margin_px);
            let sure = self
                .enclose(u, v, &mut patches)
                .and_then(|([lo, hi], pad)| {
                    let g = [lo - self.alt_m, hi - self.alt_m];
                    levels.column_within(i, j, g, pad + alt_pad).map(|l| (g, l))
                });
            if let Some((g, l)) = sure {
                each(g, l);
            } else {
                let (lo, hi) = self.dem.range_over_box(u, v, || {
                    self.lattice.lonlat_hint(
                        self.origin_xy[0] + i as f64 * self.resolution_m,
                        self.origin_xy[1] + j as f64 * self.resolution_m,
                    )
                })?;
                let g = [lo - self.alt_m, hi - self.alt_m];
                each(g, levels.column(i, j, g));
            }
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
                || (Corners::default(), vec![[0.0; 2]; nx]),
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
            .map_init(Corners::default, |corners, (j, out)| {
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

/// The last patch's bilinear coefficients: columns from one row's boxes mostly share a patch.
#[derive(Default)]
struct PatchCache {
    at: Option<(usize, usize)>,
    /// `a`, `b`, `c`, `d` of `h = a + b·fu + c·fv + d·fu·fv`, and the largest `|height|`.
    coefficients: [f64; 5],
}

impl PatchCache {
    /// The coefficients of the patch of pixels `(c, r)` to `(c + 1, r + 1)` of a DEM `w` pixels
    /// wide, `None` if one is a void.
    #[inline]
    fn get(&mut self, dem: &Dem, w: usize, c: usize, r: usize) -> Option<[f64; 5]> {
        if self.at != Some((c, r)) {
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
            self.coefficients = [p0, p1 - p0, p2 - p0, p3 - p2 - p1 + p0, largest];
            self.at = Some((c, r));
        }
        Some(self.coefficients)
    }
}

/// `[min − margin, max + margin]` of `values`.
fn span(values: impl Iterator<Item = f64>, margin: f64) -> [f64; 2] {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    [lo - margin, hi + margin]
}
