//! DEM pixel coordinates of a grid's column corners, exact at a coarse lattice and bilinear
//! between.

use rayon::prelude::*;

use super::super::{Dem, GeoFrame, Result};

/// The largest spacing of exactly projected grid corners, metres; corners between them are
/// interpolated (the interpolation error is measured and added to every cell's footprint).
const LATTICE_SPACING_M: f64 = 250.0;

/// A lattice node's pixel coordinates and longitude, latitude.
type NodeFix = ([f64; 2], [f64; 2]);

/// DEM pixel coordinates of the grid's column corners: exact at a lattice of corners at most
/// [`LATTICE_SPACING_M`] apart, bilinear between (the projection is smooth: the error is
/// measured at every lattice cell's centre).
pub(super) struct Lattice {
    /// Corner stride between lattice nodes, cells.
    stride: usize,
    /// Lattice nodes per row.
    nodes_x: usize,
    /// Pixel coordinates `(u, v)` at each node, row-major.
    uv: Vec<[f64; 2]>,
    /// Longitude, latitude at each node, for messages.
    lonlat: Vec<[f64; 2]>,
    /// Corners per row, `nx + 1`, and per column, `ny + 1`.
    corners: [usize; 2],
    resolution_m: f64,
    origin_xy: [f64; 2],
    /// The largest interpolation error found, pixels.
    pub(super) error_px: f64,
}

impl Lattice {
    /// The lattice of `nx × ny` columns of `resolution_m` from `origin_xy`, projected into `dem`'s
    /// pixels through `frame`.
    ///
    /// # Errors
    /// As [`GeoFrame::to_lonlat`] and [`Dem::pixel_of_lonlat`] at a lattice node.
    pub(super) fn new(
        frame: &GeoFrame,
        dem: &Dem,
        [nx, ny]: [u32; 2],
        resolution_m: f64,
        origin_xy: [f64; 2],
    ) -> Result<Self> {
        let stride = ((LATTICE_SPACING_M / resolution_m).floor() as usize).max(1);
        let corners = [nx as usize + 1, ny as usize + 1];
        let nodes = |n: usize| (n - 1).div_ceil(stride) + 1;
        let (nodes_x, nodes_y) = (nodes(corners[0]), nodes(corners[1]));
        let exact = |ci: f64, cj: f64| -> Result<([f64; 2], [f64; 2])> {
            let x = origin_xy[0] + ci * resolution_m;
            let y = origin_xy[1] + cj * resolution_m;
            let [lon, lat] = frame.to_lonlat(x, y)?;
            Ok((dem.pixel_of_lonlat(lon, lat)?, [lon, lat]))
        };
        let node_corner = |n: usize, count: usize| (n * stride).min(count - 1) as f64;
        let rows: Vec<Result<Vec<NodeFix>>> = (0..nodes_y)
            .into_par_iter()
            .map(|b| {
                (0..nodes_x)
                    .map(|a| exact(node_corner(a, corners[0]), node_corner(b, corners[1])))
                    .collect()
            })
            .collect();
        let mut uv = Vec::with_capacity(nodes_x * nodes_y);
        let mut lonlat = Vec::with_capacity(nodes_x * nodes_y);
        for row in rows {
            for (p, ll) in row? {
                uv.push(p);
                lonlat.push(ll);
            }
        }
        let mut lattice = Self {
            stride,
            nodes_x,
            uv,
            lonlat,
            corners,
            resolution_m,
            origin_xy,
            error_px: 0.0,
        };
        if stride > 1 {
            // The interpolation error at the middle of every lattice cell.
            let mut worst = 0.0f64;
            for b in 0..nodes_y.saturating_sub(1) {
                for a in 0..nodes_x.saturating_sub(1) {
                    let ci =
                        f64::midpoint(node_corner(a, corners[0]), node_corner(a + 1, corners[0]));
                    let cj =
                        f64::midpoint(node_corner(b, corners[1]), node_corner(b + 1, corners[1]));
                    let (truth, _) = exact(ci, cj)?;
                    let guess = lattice.interpolate(ci, cj);
                    worst = worst.max((truth[0] - guess[0]).abs().max((truth[1] - guess[1]).abs()));
                }
            }
            lattice.error_px = worst;
        }
        Ok(lattice)
    }

    /// Pixel coordinates of the corners `(i0 + n, j)` for `n < out.len()` into `out` (`j ≤ ny`,
    /// `i0 + out.len() ≤ nx + 1`): bilinear in the lattice, as [`Self::interpolate`], with each
    /// lattice cell's ends found once per call. A corner's value does not depend on `i0`.
    pub(super) fn row(&self, j: usize, i0: usize, out: &mut [[f64; 2]]) {
        debug_assert!(i0 + out.len() <= self.corners[0], "corners past the row");
        if self.stride == 1 {
            let start = j * self.nodes_x + i0;
            out.copy_from_slice(&self.uv[start..start + out.len()]);
            return;
        }
        let nodes_y = self.uv.len() / self.nodes_x;
        let b = (j / self.stride).min(nodes_y.saturating_sub(2));
        let b1 = (b + 1).min(nodes_y - 1);
        let (y0, y1) = (b * self.stride, (b1 * self.stride).min(self.corners[1] - 1));
        let fv = if y1 > y0 {
            (j - y0) as f64 / (y1 - y0) as f64
        } else {
            0.0
        };
        // The lattice's column of nodes `a`, interpolated to this row.
        let node = |a: usize| {
            let (p0, p1) = (
                self.uv[b * self.nodes_x + a],
                self.uv[b1 * self.nodes_x + a],
            );
            [
                (1.0 - fv) * p0[0] + fv * p1[0],
                (1.0 - fv) * p0[1] + fv * p1[1],
            ]
        };
        let last_a = self.nodes_x.saturating_sub(2);
        let mut a = usize::MAX;
        let (mut x0, mut span, mut p0, mut p1) = (0, 1.0, [0.0; 2], [0.0; 2]);
        for (n, corner) in out.iter_mut().enumerate() {
            let i = i0 + n;
            let segment = (i / self.stride).min(last_a);
            if segment != a {
                a = segment;
                let a1 = (a + 1).min(self.nodes_x - 1);
                x0 = a * self.stride;
                let x1 = (a1 * self.stride).min(self.corners[0] - 1);
                span = if x1 > x0 { (x1 - x0) as f64 } else { 1.0 };
                (p0, p1) = (node(a), node(a1));
            }
            let fu = (i - x0) as f64 / span;
            *corner = [
                (1.0 - fu) * p0[0] + fu * p1[0],
                (1.0 - fu) * p0[1] + fu * p1[1],
            ];
        }
    }

    /// The smallest and largest pixel coordinates of the nodes, `[[u_min, v_min], [u_max,
    /// v_max]]`. Every corner [`Self::row`] gives is a convex combination of nodes, so it lies
    /// inside up to rounding.
    pub(super) fn bounds(&self) -> [[f64; 2]; 2] {
        self.uv.iter().fold(
            [[f64::INFINITY; 2], [f64::NEG_INFINITY; 2]],
            |[lo, hi], p| {
                [
                    [lo[0].min(p[0]), lo[1].min(p[1])],
                    [hi[0].max(p[0]), hi[1].max(p[1])],
                ]
            },
        )
    }

    /// Pixel coordinates at fractional corner indices, bilinear in the lattice.
    fn interpolate(&self, ci: f64, cj: f64) -> [f64; 2] {
        let s = self.stride as f64;
        let (a, b) = (
            ((ci / s).floor() as usize).min(self.nodes_x.saturating_sub(2)),
            ((cj / s).floor() as usize).min((self.uv.len() / self.nodes_x).saturating_sub(2)),
        );
        let (a1, b1) = (
            (a + 1).min(self.nodes_x - 1),
            (b + 1).min(self.uv.len() / self.nodes_x - 1),
        );
        let x0 = (a * self.stride) as f64;
        let x1 = ((a1 * self.stride).min(self.corners[0] - 1)) as f64;
        let y0 = (b * self.stride) as f64;
        let y1 = ((b1 * self.stride).min(self.corners[1] - 1)) as f64;
        let fu = if x1 > x0 { (ci - x0) / (x1 - x0) } else { 0.0 };
        let fv = if y1 > y0 { (cj - y0) / (y1 - y0) } else { 0.0 };
        let n = |a: usize, b: usize| self.uv[b * self.nodes_x + a];
        let (p00, p10, p01, p11) = (n(a, b), n(a1, b), n(a, b1), n(a1, b1));
        let mix = |k: usize| {
            (1.0 - fv) * ((1.0 - fu) * p00[k] + fu * p10[k])
                + fv * ((1.0 - fu) * p01[k] + fu * p11[k])
        };
        [mix(0), mix(1)]
    }

    /// The longitude and latitude of the lattice node nearest below-left of local `(x, y)`, for
    /// error messages.
    pub(super) fn lonlat_hint(&self, x: f64, y: f64) -> [f64; 2] {
        let s = self.stride as f64 * self.resolution_m;
        let a = (((x - self.origin_xy[0]) / s).floor().max(0.0) as usize).min(self.nodes_x - 1);
        let rows = self.lonlat.len() / self.nodes_x;
        let b = (((y - self.origin_xy[1]) / s).floor().max(0.0) as usize).min(rows - 1);
        self.lonlat[b * self.nodes_x + a]
    }
}
