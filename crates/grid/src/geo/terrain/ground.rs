//! The ground's exact range under the columns of a grid, one row segment at a time.

use rayon::prelude::*;

use super::super::{Dem, GeoFrame, Result};
use super::lattice::Lattice;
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
        if corners.north_at == Some((j, i0)) && corners.north.len() == n {
            std::mem::swap(&mut corners.south, &mut corners.north);
        } else {
            corners.south.resize(n, [0.0; 2]);
            self.lattice.row(j, i0, &mut corners.south);
        }
        corners.north.resize(n, [0.0; 2]);
        self.lattice.row(j + 1, i0, &mut corners.north);
        corners.north_at = Some((j + 1, i0));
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

/// `[min − margin, max + margin]` of `values`.
fn span(values: impl Iterator<Item = f64>, margin: f64) -> [f64; 2] {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    [lo - margin, hi + margin]
}
