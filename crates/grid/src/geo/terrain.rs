//! Terrain into the voxel grid, and the height rules above it.

use rayon::prelude::*;

use super::{Dem, GeoError, GeoFrame, Result};
use crate::VoxelGrid;

/// Cells closer than this to a boundary (relative to the resolution) are taken to lie on it,
/// as in the other rasterisers.
const BOUNDARY_TOLERANCE: f64 = 1e-9;
/// The largest spacing of exactly projected grid corners, metres; corners between them are
/// interpolated (the interpolation error is measured and added to every cell's footprint).
const LATTICE_SPACING_M: f64 = 250.0;

/// Height rules above the terrain: a ceiling and a floor measured vertically above the ground
/// (the DEM surface), both blocked cells in the grid so every planner and certificate keeps them.
///
/// The vertical height above the ground directly below is never less than the distance to the
/// closest point of the surface, so a ceiling on it is a ceiling "from the closest point of the
/// surface of the earth" too (Regulation (EU) 2019/947, Art. 4).
#[derive(Clone, Debug, PartialEq)]
pub struct AltitudeRules {
    /// The highest height above the ground, metres. Default `None` (no ceiling); 120 in
    /// [`AltitudeRules::eu`] (Regulation (EU) 2019/947, Art. 4); 400 ft = 121.92 m in
    /// [`AltitudeRules::us`] (14 CFR 107.51).
    pub max_agl_m: Option<f64>,
    /// The lowest height above the ground away from take-off and landing, metres. Default `None`.
    pub min_agl_m: Option<f64>,
    /// Take-off and landing points, local `(x, y)` metres: the floor does not apply within
    /// [`Self::exempt_radius_m`] of them.
    pub exempt_xy_m: Vec<[f64; 2]>,
    /// Radius around each take-off or landing point where the floor is lifted, metres.
    /// Default 20.
    pub exempt_radius_m: f64,
}

impl Default for AltitudeRules {
    fn default() -> Self {
        Self {
            max_agl_m: None,
            min_agl_m: None,
            exempt_xy_m: Vec::new(),
            exempt_radius_m: 20.0,
        }
    }
}

impl AltitudeRules {
    /// The EU open category's ceiling: 120 m above the ground.
    pub fn eu() -> Self {
        Self {
            max_agl_m: Some(120.0),
            ..Self::default()
        }
    }

    /// The US Part 107 ceiling: 400 ft (121.92 m) above the ground.
    pub fn us() -> Self {
        Self {
            max_agl_m: Some(121.92),
            ..Self::default()
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`GeoError::InvalidSetting`] for a ceiling that is not positive and finite, a floor that
    /// is negative or not finite or not below the ceiling, a negative exemption radius, or a
    /// non-finite exemption point.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(GeoError::InvalidSetting {
                name,
                value,
                reason,
            })
        };
        if let Some(m) = self.max_agl_m
            && !(m.is_finite() && m > 0.0)
        {
            return bad("max_agl_m", m, "must be positive and finite");
        }
        if let Some(m) = self.min_agl_m {
            if !(m.is_finite() && m >= 0.0) {
                return bad("min_agl_m", m, "must be zero or more and finite");
            }
            if self.max_agl_m.is_some_and(|top| m >= top) {
                return bad("min_agl_m", m, "must be below max_agl_m");
            }
        }
        if !(self.exempt_radius_m.is_finite() && self.exempt_radius_m >= 0.0) {
            return bad(
                "exempt_radius_m",
                self.exempt_radius_m,
                "must be zero or more and finite",
            );
        }
        if let Some(p) = self
            .exempt_xy_m
            .iter()
            .find(|p| !p.iter().all(|v| v.is_finite()))
        {
            return bad("exempt_xy_m", p[0], "points must be finite");
        }
        Ok(())
    }
}

/// What [`add_terrain`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TerrainReport {
    /// The lowest ground over the grid's columns, local `z` metres.
    pub ground_min_m: f64,
    /// The highest ground over the grid's columns, local `z` metres.
    pub ground_max_m: f64,
    /// Cells at or below the ground.
    pub ground_cells: u64,
    /// Cells blocked by the floor ([`AltitudeRules::min_agl_m`]) above the ground.
    pub floor_cells: u64,
    /// Cells blocked by the ceiling ([`AltitudeRules::max_agl_m`]).
    pub ceiling_cells: u64,
    /// The largest error of the interpolated corner positions, DEM pixels (already added to every
    /// cell's footprint).
    pub lattice_error_px: f64,
}

/// The local `z` of the ground at local `(x, y)`: the DEM height there minus the frame's
/// altitude.
///
/// # Errors
/// As [`GeoFrame::to_lonlat`] and [`Dem::height_at_lonlat`].
pub fn ground_z(frame: &GeoFrame, dem: &Dem, x_m: f64, y_m: f64) -> Result<f64> {
    let [lon, lat] = frame.to_lonlat(x_m, y_m)?;
    Ok(dem.height_at_lonlat(lon, lat)? - frame.alt_m())
}

/// Builds the ground of `dem` into `grid` (whose coordinates are `frame`'s local metres), and
/// the height rules above it, as occupied cells.
///
/// Conservative (`docs/design.md`, decision 15): over each cell's square the ground's lowest and
/// highest heights are found exactly on the DEM's bilinear surface ([`Dem`]), and
/// - a cell is ground if any part of it is below the highest ground of its square;
/// - with a ceiling, a cell is blocked if its top is above the lowest ground of its square plus
///   `max_agl_m`;
/// - with a floor, a cell is blocked if its bottom is below the highest ground plus `min_agl_m`,
///   unless its square comes within `exempt_radius_m` of a take-off or landing point.
///
/// So no point of a free cell lies below the ground, above the ceiling or below the floor. Cells
/// already occupied stay occupied.
///
/// ```
/// use dastar_grid::geo::{AltitudeRules, Dem, DemCrs, GeoFrame, add_terrain};
/// use dastar_grid::{GridIndex, VoxelGrid};
/// use nalgebra::Point3;
///
/// // A 2 × 2-pixel DEM in UTM 32N, 100 m pixels, a 10 m slope rising east.
/// let dem = Dem::from_heights(2, 2, vec![500.0, 510.0, 500.0, 510.0],
///     DemCrs::Utm { zone: 32, north: true }, [464_000.0, 5_250_100.0], [100.0, 100.0], true)?;
/// let [lon, lat] = [8.523_538_7, 47.402_913_1]; // (464 050, 5 250 050) m in UTM 32N
/// let frame = GeoFrame::new(lon, lat, 480.0)?;
/// let mut grid = VoxelGrid::new([20, 20, 60], 1.0, Point3::new(-10.0, -10.0, 0.0))?;
/// let rules = AltitudeRules { max_agl_m: Some(30.0), ..AltitudeRules::default() };
/// let report = add_terrain(&mut grid, &frame, &dem, &rules)?;
/// assert!(report.ground_min_m > 20.0 && report.ground_max_m < 30.0);
/// assert!(grid.is_occupied(GridIndex::new(10, 10, 0)), "below the ground");
/// assert!(!grid.is_occupied(GridIndex::new(10, 10, 40)), "between ground and ceiling");
/// assert!(grid.is_occupied(GridIndex::new(10, 10, 59)), "above the ceiling");
/// # Ok::<(), dastar_grid::GridError>(())
/// ```
///
/// # Errors
/// [`AltitudeRules::validate`]'s errors; [`GeoError::OutsideDem`] when a cell's square reaches
/// beyond the DEM; [`GeoError::Void`] when it needs a void; [`GeoError::TooFarFromOrigin`] for a
/// grid beyond the projection's reach.
pub fn add_terrain(
    grid: &mut VoxelGrid,
    frame: &GeoFrame,
    dem: &Dem,
    rules: &AltitudeRules,
) -> Result<TerrainReport> {
    rules.validate()?;
    let ColumnGround {
        ranges: ground,
        lattice_error_px,
    } = column_ground(grid, frame, dem)?;
    let [nx, _, nz] = grid.dims();
    let (res, origin) = (grid.resolution_m(), grid.origin());
    let nxu = nx as usize;
    let mut bottom = vec![0u32; ground.len()];
    let mut top = vec![nz; ground.len()];
    let mut ground_k = vec![0u32; ground.len()];
    let level = |z: f64| (z - origin.z) / res;
    let up = |z: f64| {
        (level(z) - BOUNDARY_TOLERANCE)
            .ceil()
            .clamp(0.0, f64::from(nz)) as u32
    };
    let down = |z: f64| {
        (level(z) + BOUNDARY_TOLERANCE)
            .floor()
            .clamp(0.0, f64::from(nz)) as u32
    };
    let exempt_r2 = rules.exempt_radius_m * rules.exempt_radius_m;
    bottom
        .par_chunks_mut(nxu)
        .zip(top.par_chunks_mut(nxu))
        .zip(ground_k.par_chunks_mut(nxu))
        .zip(ground.par_chunks(nxu))
        .enumerate()
        .for_each(|(j, (((bottom, top), ground_k), ground))| {
            let y0 = origin.y + j as f64 * res;
            for (i, &[g_lo, g_hi]) in ground.iter().enumerate() {
                let x0 = origin.x + i as f64 * res;
                let kg = up(g_hi);
                ground_k[i] = kg;
                let exempt = rules.exempt_xy_m.iter().any(|p| {
                    let dx = (p[0] - p[0].clamp(x0, x0 + res)).abs();
                    let dy = (p[1] - p[1].clamp(y0, y0 + res)).abs();
                    dx * dx + dy * dy <= exempt_r2
                });
                bottom[i] = match rules.min_agl_m {
                    Some(floor) if !exempt => up(g_hi + floor).max(kg),
                    _ => kg,
                };
                if let Some(ceiling) = rules.max_agl_m {
                    // A cell whose top is above the ceiling: k + 1 > level(ceiling).
                    top[i] = down(g_lo + ceiling);
                }
            }
        });
    let mut report = TerrainReport {
        ground_min_m: ground.iter().map(|g| g[0]).fold(f64::INFINITY, f64::min),
        ground_max_m: ground
            .iter()
            .map(|g| g[1])
            .fold(f64::NEG_INFINITY, f64::max),
        lattice_error_px,
        ..TerrainReport::default()
    };
    for ((&b, &t), &g) in bottom.iter().zip(&top).zip(&ground_k) {
        let t = t.max(b);
        report.ground_cells += u64::from(g);
        report.floor_cells += u64::from(b - g);
        report.ceiling_cells += u64::from(nz - t);
    }
    mark_columns(grid, &bottom, &top);
    Ok(report)
}

/// The lowest and highest ground, local `z` metres, over the square of every column of a grid,
/// found as [`add_terrain`] finds them.
pub(super) struct ColumnGround {
    /// `[lowest, highest]` per column, row-major (`j * nx + i`).
    pub ranges: Vec<[f64; 2]>,
    /// The largest error of the interpolated corner positions, DEM pixels (already added to every
    /// column's footprint).
    pub lattice_error_px: f64,
}

/// The ground under every column of `grid`: each column's square is projected through its four
/// corners into DEM pixels, widened by the projection's interpolation error, and the bilinear
/// surface's exact range over that box is taken.
///
/// # Errors
/// As [`add_terrain`].
pub(super) fn column_ground(grid: &VoxelGrid, frame: &GeoFrame, dem: &Dem) -> Result<ColumnGround> {
    let [nx, ny, _] = grid.dims();
    let (res, origin) = (grid.resolution_m(), grid.origin());
    let lattice = Lattice::new(frame, dem, [nx, ny], res, [origin.x, origin.y])?;
    let margin = 2.0 * lattice.error_px + 1e-9;
    let nxu = nx as usize;
    let mut ranges = vec![[0.0; 2]; nxu * ny as usize];
    let rows: Vec<Result<()>> = ranges
        .par_chunks_mut(nxu)
        .enumerate()
        .map(|(j, row)| {
            // The row's corners, each projected once for the two columns that share it.
            let (mut south, mut north) = (vec![[0.0; 2]; nxu + 1], vec![[0.0; 2]; nxu + 1]);
            lattice.row(j, &mut south);
            lattice.row(j + 1, &mut north);
            for (i, cell) in row.iter_mut().enumerate() {
                let corners = [south[i], south[i + 1], north[i], north[i + 1]];
                let u = span(corners.iter().map(|c| c[0]), margin);
                let v = span(corners.iter().map(|c| c[1]), margin);
                let (lo, hi) = dem.range_over_box(u, v, || {
                    lattice.lonlat_hint(origin.x + i as f64 * res, origin.y + j as f64 * res)
                })?;
                *cell = [lo - frame.alt_m(), hi - frame.alt_m()];
            }
            Ok(())
        })
        .collect();
    rows.into_iter().collect::<Result<()>>()?;
    Ok(ColumnGround {
        ranges,
        lattice_error_px: lattice.error_px,
    })
}

/// Marks occupied, in every column `c`, the cells below `bottom[c]` and from `top[c]` up: layers
/// every column blocks are filled whole, layers no column blocks are skipped, and the others are
/// built 64 columns at a time, layer by layer in parallel. Terrain is smooth, so within most
/// runs of 64 columns a layer is blocked in all or in none of them, which the runs' ranges of
/// `bottom` and `top` tell without looking at each column.
fn mark_columns(grid: &mut VoxelGrid, bottom: &[u32], top: &[u32]) {
    let [nx, ny, nz] = grid.dims();
    let layer = nx as usize * ny as usize;
    let (low_bottom, high_bottom) = min_max(bottom);
    let (low_top, high_top) = min_max(top);
    let every = |k: u32| k < low_bottom || k >= high_top;
    let no = |k: u32| k >= high_bottom && k < low_top;
    let mixed: Vec<u32> = (0..nz).filter(|&k| !every(k) && !no(k)).collect();
    for k in (0..nz).filter(|&k| every(k)) {
        grid.fill_flat_range(k as usize * layer, layer, true);
    }
    // Per run of 64 columns: the range of `bottom`, the range of `top`, and the run's cells.
    let runs: Vec<([u32; 4], &[u32], &[u32])> = bottom
        .chunks(64)
        .zip(top.chunks(64))
        .map(|(b, t)| {
            let ((b0, b1), (t0, t1)) = (min_max(b), min_max(t));
            ([b0, b1, t0, t1], b, t)
        })
        .collect();
    let words: Vec<Vec<u64>> = mixed
        .par_iter()
        .map(|&k| {
            runs.iter()
                .map(|&([b0, b1, t0, t1], b, t)| {
                    if k < b0 || k >= t1 {
                        u64::MAX >> (64 - b.len())
                    } else if k >= b1 && k < t0 {
                        0
                    } else {
                        b.iter()
                            .zip(t)
                            .enumerate()
                            .fold(0, |w, (n, (&b, &t))| w | u64::from(k < b || k >= t) << n)
                    }
                })
                .collect()
        })
        .collect();
    for (&k, bits) in mixed.iter().zip(&words) {
        let start = k as usize * layer;
        for (n, &w) in bits.iter().enumerate() {
            grid.or_bits_at(start + 64 * n, w);
        }
    }
}

/// The smallest and largest of `values` (`(u32::MAX, 0)` when empty).
fn min_max(values: &[u32]) -> (u32, u32) {
    values
        .iter()
        .fold((u32::MAX, 0), |(lo, hi), &v| (lo.min(v), hi.max(v)))
}

/// `[min − margin, max + margin]` of `values`.
fn span(values: impl Iterator<Item = f64>, margin: f64) -> [f64; 2] {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    [lo - margin, hi + margin]
}

/// A lattice node's pixel coordinates and longitude, latitude.
type NodeFix = ([f64; 2], [f64; 2]);

/// DEM pixel coordinates of the grid's column corners: exact at a lattice of corners at most
/// [`LATTICE_SPACING_M`] apart, bilinear between (the projection is smooth: the error is
/// measured at every lattice cell's centre).
struct Lattice {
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
    error_px: f64,
}

impl Lattice {
    fn new(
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

    /// Pixel coordinates of the corners `(0..=nx, j)` into `out` (`j ≤ ny`): bilinear in the
    /// lattice, as [`Self::interpolate`], with each lattice cell's ends found once per row.
    fn row(&self, j: usize, out: &mut [[f64; 2]]) {
        if self.stride == 1 {
            out.copy_from_slice(&self.uv[j * self.nodes_x..(j + 1) * self.nodes_x]);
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
        for (i, corner) in out.iter_mut().enumerate() {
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
    fn lonlat_hint(&self, x: f64, y: f64) -> [f64; 2] {
        let s = self.stride as f64 * self.resolution_m;
        let a = (((x - self.origin_xy[0]) / s).floor().max(0.0) as usize).min(self.nodes_x - 1);
        let rows = self.lonlat.len() / self.nodes_x;
        let b = (((y - self.origin_xy[1]) / s).floor().max(0.0) as usize).min(rows - 1);
        self.lonlat[b * self.nodes_x + a]
    }
}
