//! Blocked zones into the voxel grid, conservatively (`docs/design.md`, decision 15).

use super::super::terrain::column_ground;
use super::super::{Dem, GeoError, GeoFrame, Result, VerticalDatum};
use super::{Limit, Shape, VerticalReference, Volume, Zone, Zones};
use crate::VoxelGrid;
use crate::formats::footprints::raster::rasterize;

/// The most boundary points the zones may need at the grid's resolution.
pub const MAX_BOUNDARY_POINTS: u64 = 20_000_000;
/// Pieces of an edge farther than [`FAR_MARGIN_M`] from the grid are kept this long at most,
/// metres: the image of such a piece departs from its chord by a few metres at most.
const FAR_PIECE_M: f64 = 10_000.0;
/// How far from the grid an edge piece counts as far, metres.
const FAR_MARGIN_M: f64 = 1_000.0;
/// The grid's longitude, latitude box is widened by this much for culling zones, degrees.
const CULL_MARGIN_DEG: f64 = 0.01;
/// Samples per side of the grid's boundary for its longitude, latitude box.
const SAMPLES: usize = 64;
/// The smallest radius of curvature of the WGS84 ellipsoid's meridian, metres (bounds the
/// transverse Mercator's scale factor).
const MIN_RADIUS_M: f64 = 6_335_000.0;

/// Which zones block flight: see [`Zone::blocks`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ZoneOptions {
    /// Identifiers of the `REQ_AUTHORISATION` zones the operator holds an authorisation for.
    pub authorised: Vec<String>,
    /// The flight's time window, `[start, end]` seconds since the Unix epoch; `None` applies
    /// every time-limited zone.
    pub window: Option<[f64; 2]>,
}

/// What [`add_zones`] did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ZonesReport {
    /// Identifiers of the blocking zones that reach the grid.
    pub blocking: Vec<String>,
    /// Zones that do not block (not restricted, authorised, or inactive in the window).
    pub not_blocking: usize,
    /// Cells that were free and are now blocked.
    pub cells: u64,
}

/// Builds the zones of `zones` that block flight (see [`ZoneOptions`]) into `grid`, whose
/// coordinates are `frame`'s local metres, as occupied cells.
///
/// Conservative (`docs/design.md`, decision 15): a cell is blocked when its open box meets a
/// blocking volume, the prism of its shape between its limits.
/// - Polygons: a cell's square meets the polygon (even-odd over its rings) when an edge passes
///   through it or its centre lies inside. Edges are straight in longitude and latitude; each
///   is cut into pieces whose images are at most one cell long before projecting (farther than
///   1 km from the grid, 10 km), and the images are joined by chords: over one cell the image
///   departs from its chord by under `cell² / 10⁷` metres.
/// - Circles: a cell's square meets the disc when its distance from the projected centre is
///   below the radius, tested exactly; the radius is scaled by the projection's largest scale
///   factor over the disc, so the disc's image lies inside.
/// - Heights: AMSL (or WGS84, for a frame in [`VerticalDatum::Ellipsoidal`]) limits are local
///   `z` = limit − the frame's altitude; AGL limits are over the DEM, the bottom over the lowest
///   ground of the cell's square and the top over its highest.
///
/// Cells already occupied stay occupied.
///
/// # Errors
/// [`GeoError::AglZoneNeedsDem`] for a blocking zone with an AGL limit and no `dem`;
/// [`GeoError::ZoneDatumMismatch`]; [`GeoError::BadTime`] for a window that is not finite or
/// ends before it starts; [`GeoError::ZonesTooLarge`] past 20,000,000 boundary points at the
/// grid's resolution; the
/// projection's and the DEM's errors ([`super::super::add_terrain`]).
pub fn add_zones(
    grid: &mut VoxelGrid,
    frame: &GeoFrame,
    zones: &Zones,
    options: &ZoneOptions,
    dem: Option<&Dem>,
) -> Result<ZonesReport> {
    check_window(options.window)?;
    let blocking: Vec<&Zone> = zones
        .blocking(&options.authorised, options.window)
        .collect();
    let before = grid.occupied_count();
    let reached = mark_zones(grid, frame, &blocking, dem)?;
    Ok(ZonesReport {
        blocking: reached,
        not_blocking: zones.len() - blocking.len(),
        cells: (grid.occupied_count() - before) as u64,
    })
}

/// The cells of the `CONDITIONAL` zones of `zones` that are active during `options.window`
/// (see [`Zone::is_conditional`]): flight there is allowed under conditions, so they are not
/// blocked but may be a cost (a planner's penalty layer).
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionalCells {
    /// A grid of `grid`'s shape whose occupied cells meet a conditional zone.
    pub cells: VoxelGrid,
    /// Identifiers of the conditional zones that reach the grid.
    pub zones: Vec<String>,
}

/// The cells of `grid` (in `frame`'s local metres) that meet an active `CONDITIONAL` zone of
/// `zones`, marked as [`add_zones`] marks blocking zones: conservatively, every cell whose open
/// box meets the zone's prism. `options.authorised` is not used.
///
/// # Errors
/// As [`add_zones`], for the conditional zones.
pub fn conditional_cells(
    grid: &VoxelGrid,
    frame: &GeoFrame,
    zones: &Zones,
    options: &ZoneOptions,
    dem: Option<&Dem>,
) -> Result<ConditionalCells> {
    check_window(options.window)?;
    let conditional: Vec<&Zone> = zones
        .zones
        .iter()
        .filter(|z| z.is_conditional(options.window))
        .collect();
    let mut cells = grid.empty_like();
    let zones = mark_zones(&mut cells, frame, &conditional, dem)?;
    Ok(ConditionalCells { cells, zones })
}

/// [`GeoError::BadTime`] for a window that is not finite or ends before it starts.
fn check_window(window: Option<[f64; 2]>) -> Result<()> {
    match window {
        Some(w) if !(w[0].is_finite() && w[1].is_finite() && w[0] <= w[1]) => {
            Err(GeoError::BadTime {
                value: format!("{w:?}"),
                reason: "a window needs finite start ≤ end, seconds since the Unix epoch",
            })
        }
        _ => Ok(()),
    }
}

/// Marks the volumes of `selected` into `grid` as occupied; returns the identifiers of the
/// zones that reach it.
fn mark_zones(
    grid: &mut VoxelGrid,
    frame: &GeoFrame,
    selected: &[&Zone],
    dem: Option<&Dem>,
) -> Result<Vec<String>> {
    for zone in selected {
        check_limits(zone, frame, dem.is_some())?;
    }
    let mut reached_zones = Vec::new();
    let view = GridView::new(grid, frame)?;
    let mut ground: Option<Vec<[f64; 2]>> = None;
    let mut budget = 0u64;
    for &zone in selected {
        let mut reached = false;
        for volume in &zone.volumes {
            if !view.may_reach(&volume.shape) {
                continue;
            }
            let runs = view.columns(&volume.shape, frame, &mut budget)?;
            if runs.is_empty() {
                continue;
            }
            reached = true;
            let agl = [volume.lower, volume.upper]
                .iter()
                .flatten()
                .any(|l| l.reference == VerticalReference::Agl);
            if agl && ground.is_none() {
                let dem = dem.expect("AGL limits were checked to come with a DEM");
                ground = Some(column_ground(grid, frame, dem)?.ranges);
            }
            mark(grid, frame, volume, &runs, ground.as_deref());
        }
        if reached {
            reached_zones.push(zone.identifier.clone());
        }
    }
    Ok(reached_zones)
}

/// Refuses AGL limits without a DEM and limits in another vertical datum than the frame's.
fn check_limits(zone: &Zone, frame: &GeoFrame, have_dem: bool) -> Result<()> {
    for volume in &zone.volumes {
        for (limit, name) in [(volume.lower, "lower"), (volume.upper, "upper")] {
            let Some(limit) = limit else { continue };
            let (reference, datum) = match (limit.reference, frame.datum()) {
                (VerticalReference::Agl, _) if !have_dem => {
                    return Err(GeoError::AglZoneNeedsDem {
                        identifier: zone.identifier.clone(),
                        limit: name,
                    });
                }
                (VerticalReference::Amsl, VerticalDatum::Ellipsoidal) => ("AMSL", "ellipsoidal"),
                (VerticalReference::Wgs84, VerticalDatum::Amsl) => ("WGS84", "AMSL"),
                _ => continue,
            };
            return Err(GeoError::ZoneDatumMismatch {
                identifier: zone.identifier.clone(),
                limit: name,
                reference,
                datum,
            });
        }
    }
    Ok(())
}

/// Marks the cells of `runs` (row, first column, last column) between the volume's limits.
fn mark(
    grid: &mut VoxelGrid,
    frame: &GeoFrame,
    volume: &Volume,
    runs: &[(u32, u32, u32)],
    ground: Option<&[[f64; 2]]>,
) {
    let [nx, ny, nz] = grid.dims();
    let (res, oz) = (grid.resolution_m(), grid.origin().z);
    let layer = nx as usize * ny as usize;
    // Local z of a limit over a column whose ground spans `g`; `low` picks the lowest ground.
    let z_of = |limit: Option<Limit>, g: Option<[f64; 2]>, low: bool, open: f64| match limit {
        None => open,
        Some(l) if l.reference == VerticalReference::Agl => {
            let g = g.expect("ground is computed for AGL limits");
            l.value_m + if low { g[0] } else { g[1] }
        }
        Some(l) => l.value_m - frame.alt_m(),
    };
    // Layers k whose open interval (k, k+1) meets (lo, hi), in cell units.
    let layers = |lo: f64, hi: f64| -> Option<(u32, u32)> {
        let (lo, hi) = ((lo - oz) / res, (hi - oz) / res);
        let first = lo.floor().max(0.0);
        let last = (hi.ceil() - 1.0).min(f64::from(nz) - 1.0);
        (lo < hi && first <= last).then_some((first as u32, last as u32))
    };
    for &(j, i0, i1) in runs {
        let row = j as usize * nx as usize;
        if let Some(ground) = ground {
            for i in i0..=i1 {
                let g = Some(ground[row + i as usize]);
                let lo = z_of(volume.lower, g, true, f64::NEG_INFINITY);
                let hi = z_of(volume.upper, g, false, f64::INFINITY);
                if let Some((k0, k1)) = layers(lo, hi) {
                    for k in k0..=k1 {
                        grid.set_flat(k as usize * layer + row + i as usize, true);
                    }
                }
            }
        } else {
            let lo = z_of(volume.lower, None, true, f64::NEG_INFINITY);
            let hi = z_of(volume.upper, None, false, f64::INFINITY);
            if let Some((k0, k1)) = layers(lo, hi) {
                for k in k0..=k1 {
                    let start = k as usize * layer + row + i0 as usize;
                    grid.fill_flat_range(start, (i1 - i0 + 1) as usize, true);
                }
            }
        }
    }
}

/// The grid's extent in local metres and, widened, in longitude and latitude.
struct GridView {
    dims: [u32; 2],
    res: f64,
    origin: [f64; 2],
    /// `[x0, y0, x1, y1]`, local metres.
    xy: [f64; 4],
    /// `[lon0, lat0, lon1, lat1]`, degrees, widened by [`CULL_MARGIN_DEG`].
    lonlat: [f64; 4],
}

impl GridView {
    fn new(grid: &VoxelGrid, frame: &GeoFrame) -> Result<Self> {
        let (o, m, res) = (grid.origin(), grid.max_corner(), grid.resolution_m());
        let xy = [o.x, o.y, m.x, m.y];
        let mut lonlat = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for s in 0..=SAMPLES {
            let t = s as f64 / SAMPLES as f64;
            let (x, y) = (o.x + t * (m.x - o.x), o.y + t * (m.y - o.y));
            for p in [[x, o.y], [x, m.y], [o.x, y], [m.x, y]] {
                let [lon, lat] = frame.to_lonlat(p[0], p[1])?;
                lonlat = [
                    lonlat[0].min(lon),
                    lonlat[1].min(lat),
                    lonlat[2].max(lon),
                    lonlat[3].max(lat),
                ];
            }
        }
        let w = CULL_MARGIN_DEG;
        Ok(Self {
            dims: [grid.nx(), grid.ny()],
            res,
            origin: [o.x, o.y],
            xy,
            lonlat: [lonlat[0] - w, lonlat[1] - w, lonlat[2] + w, lonlat[3] + w],
        })
    }

    /// Whether a lon/lat box `[lon0, lat0, lon1, lat1]` meets the grid's.
    fn meets_lonlat(&self, b: [f64; 4]) -> bool {
        b[0] <= self.lonlat[2]
            && self.lonlat[0] <= b[2]
            && b[1] <= self.lonlat[3]
            && self.lonlat[1] <= b[3]
    }

    /// Whether the shape may reach the grid, by longitude, latitude boxes.
    fn may_reach(&self, shape: &Shape) -> bool {
        match shape {
            Shape::Polygon(rings) => {
                let mut b = [
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                ];
                for p in rings.iter().flatten() {
                    b = [
                        b[0].min(p[0]),
                        b[1].min(p[1]),
                        b[2].max(p[0]),
                        b[3].max(p[1]),
                    ];
                }
                self.meets_lonlat(b)
            }
            Shape::Circle { center, radius_m } => {
                let dlat = radius_m / 110_000.0;
                let cos = (center[1].abs() + dlat).min(90.0).to_radians().cos();
                let dlon = if cos > 1e-3 {
                    radius_m / (111_000.0 * cos)
                } else {
                    360.0
                };
                self.meets_lonlat([
                    center[0] - dlon,
                    center[1] - dlat,
                    center[0] + dlon,
                    center[1] + dlat,
                ])
            }
        }
    }

    /// The runs of columns `(row, first, last)` whose square meets the shape.
    fn columns(
        &self,
        shape: &Shape,
        frame: &GeoFrame,
        budget: &mut u64,
    ) -> Result<Vec<(u32, u32, u32)>> {
        let mut runs = Vec::new();
        let [nx, ny] = self.dims;
        match shape {
            Shape::Polygon(rings) => {
                let mut cells = Vec::with_capacity(rings.len());
                for ring in rings {
                    let local = self.densify(ring, frame, budget)?;
                    cells.push(
                        local
                            .iter()
                            .map(|p| {
                                [
                                    (p[0] - self.origin[0]) / self.res,
                                    (p[1] - self.origin[1]) / self.res,
                                ]
                            })
                            .collect::<Vec<_>>(),
                    );
                }
                rasterize(&cells, nx, ny, |j, i0, i1| runs.push((j, i0, i1)));
            }
            Shape::Circle { center, radius_m } => {
                let c = frame.to_local_xy(center[0], center[1])?;
                let reach = c[0].abs() + radius_m;
                let scale = 1.0 + 1.01 * reach * reach / (2.0 * MIN_RADIUS_M * MIN_RADIUS_M);
                let r = radius_m * scale / self.res;
                let (cx, cy) = (
                    (c[0] - self.origin[0]) / self.res,
                    (c[1] - self.origin[1]) / self.res,
                );
                let j0 = (cy - r).floor().max(0.0);
                let j1 = ((cy + r).ceil() - 1.0).min(f64::from(ny) - 1.0);
                let mut j = j0;
                while j <= j1 {
                    // Distance from the centre to the row's strip (j, j+1), then the cells of
                    // the row nearer than r: (i, i+1) meets (cx - half, cx + half).
                    let dy = (j - cy).max(cy - (j + 1.0)).max(0.0);
                    if dy < r {
                        let half = (r * r - dy * dy).sqrt();
                        let first = (cx - half).floor().max(0.0);
                        let last = ((cx + half).ceil() - 1.0).min(f64::from(nx) - 1.0);
                        if first <= last {
                            runs.push((j as u32, first as u32, last as u32));
                        }
                    }
                    j += 1.0;
                }
            }
        }
        Ok(runs)
    }

    /// The ring's image in local metres: each edge cut into pieces at most one cell long
    /// (farther than [`FAR_MARGIN_M`] from the grid, [`FAR_PIECE_M`]).
    fn densify(
        &self,
        ring: &[[f64; 2]],
        frame: &GeoFrame,
        budget: &mut u64,
    ) -> Result<Vec<[f64; 2]>> {
        let mut out = Vec::with_capacity(ring.len());
        let mut a = ring[0];
        let mut pa = frame.to_local_xy(a[0], a[1])?;
        out.push(pa);
        for &b in &ring[1..] {
            let pb = frame.to_local_xy(b[0], b[1])?;
            self.piece(a, pa, b, pb, frame, &mut out, budget)?;
            (a, pa) = (b, pb);
        }
        Ok(out)
    }

    #[expect(
        clippy::too_many_arguments,
        reason = "a recursive step on one edge piece"
    )]
    fn piece(
        &self,
        a: [f64; 2],
        pa: [f64; 2],
        b: [f64; 2],
        pb: [f64; 2],
        frame: &GeoFrame,
        out: &mut Vec<[f64; 2]>,
        budget: &mut u64,
    ) -> Result<()> {
        let len = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
        let far = || {
            let m = FAR_MARGIN_M;
            let (x0, x1) = (pa[0].min(pb[0]), pa[0].max(pb[0]));
            let (y0, y1) = (pa[1].min(pb[1]), pa[1].max(pb[1]));
            let chord_far = x1 < self.xy[0] - m
                || x0 > self.xy[2] + m
                || y1 < self.xy[1] - m
                || y0 > self.xy[3] + m;
            let lonlat = [
                a[0].min(b[0]),
                a[1].min(b[1]),
                a[0].max(b[0]),
                a[1].max(b[1]),
            ];
            chord_far && !self.meets_lonlat(lonlat)
        };
        if len <= self.res || (len <= FAR_PIECE_M && far()) {
            *budget += 1;
            if *budget > MAX_BOUNDARY_POINTS {
                return Err(GeoError::ZonesTooLarge {
                    path: "<zones>".to_owned(),
                    what: "zone boundary points at the grid's resolution",
                    count: *budget,
                    max: MAX_BOUNDARY_POINTS,
                });
            }
            out.push(pb);
            return Ok(());
        }
        let mid = [f64::midpoint(a[0], b[0]), f64::midpoint(a[1], b[1])];
        let pm = frame.to_local_xy(mid[0], mid[1])?;
        self.piece(a, pa, mid, pm, frame, out, budget)?;
        self.piece(mid, pm, b, pb, frame, out, budget)
    }
}
