//! `--map` options: how a map file becomes a grid, shared by `dastar plan` and `dastar compare`.

use std::path::Path;

use clap::{Args, ValueEnum};
use dastar::grid::{
    self, MapOptions, MeshFill, Units, UnknownSpace, Unobserved, UpAxis, VoxelGrid,
};
use nalgebra::Point3;

/// Longitude and latitude, degrees.
pub(crate) type LonLat = (f64, f64);

/// How `--map` files become grids (see `dastar_grid::MapOptions`).
#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub(crate) struct MapArgs {
    /// Cell size in metres, for maps without one of their own (point clouds, meshes,
    /// footprints, box scenes) [default: from the data: the point spacing, a mesh's longest
    /// side / 1000, 1 m for footprints; on the 1-2-5 series, coarsened to stay under 2e8
    /// cells]; on `plan` without --map, that of the random scene [default: 1].
    #[arg(long)]
    pub(crate) resolution: Option<f64>,
    /// What unknown OctoMap cells become (occupied: only fly where a sensor saw free space).
    #[arg(long, value_enum, default_value = "occupied")]
    unknown: UnknownArg,
    /// Point clouds: a cell is occupied when it holds at least this many points (1-255).
    #[arg(long, default_value_t = 1)]
    min_points: u32,
    /// Meshes: fill closed meshes (auto), only the surface, or always solid.
    #[arg(long, value_enum, default_value = "auto")]
    fill: FillArg,
    /// Footprints in lon/lat, and the geographic options: the local origin, LON,LAT in degrees
    /// (WGS84), optionally ,ALT in metres above mean sea level (local z = 0).
    #[arg(long, value_parser = parse_lonlat, allow_hyphen_values = true)]
    pub(crate) origin_lonlat: Option<[f64; 3]>,
    /// Footprints: the height in metres of a building with neither a height nor
    /// building:levels (without it such a building is skipped).
    #[arg(long)]
    default_height: Option<f64>,
    /// Footprints: the property holding a building's height in metres.
    #[arg(long, default_value = "height")]
    height_key: String,
    /// Footprints: the height of one storey of building:levels, metres.
    #[arg(long, default_value_t = 3.0)]
    levels_height: f64,
    /// Footprints: refuse a feature that cannot be used (no height, levels 0, a degenerate
    /// ring) instead of skipping it with a warning.
    #[arg(long)]
    strict: bool,
    /// Meshes: the file's up axis (auto: +y for glTF, as its specification says, +z for the
    /// others).
    #[arg(long, value_enum, default_value = "auto")]
    up: UpArg,
    /// Point clouds and meshes: what fills the space under the data. none; lowest (each
    /// column below its lowest return or surface); z=VALUE (everything below VALUE metres)
    /// [default: lowest for LAS/LAZ, none for the others].
    #[arg(long, value_parser = parse_ground, allow_hyphen_values = true)]
    ground: Option<grid::Ground>,
    /// With --ground lowest: what a column without data becomes.
    #[arg(long, value_enum, default_value = "free")]
    unobserved: UnobservedArg,
    /// Point clouds, meshes and footprints: free space above the highest point, metres
    /// [default: 20 for LAS/LAZ, 0 for the others].
    #[arg(long, conflicts_with = "bounds")]
    headroom: Option<f64>,
    /// The grid's bounds instead of the data's, x0,y0,z0,x1,y1,z1 in metres (needs
    /// --resolution).
    #[arg(long, value_parser = parse_bounds, allow_hyphen_values = true)]
    bounds: Option<[f64; 6]>,
    /// LAS/LAZ: the coordinates' unit (auto: from the file's CRS; a unit the reader cannot tell
    /// is refused).
    #[arg(long, value_enum, default_value = "auto")]
    units: UnitsArg,
}

#[derive(Clone, Copy, ValueEnum)]
enum UpArg {
    Auto,
    Y,
    Z,
}

#[derive(Clone, Copy, ValueEnum)]
enum UnobservedArg {
    Free,
    Occupied,
}

#[derive(Clone, Copy, ValueEnum)]
enum UnitsArg {
    Auto,
    Metres,
    Feet,
    UsFeet,
}

#[derive(Clone, Copy, ValueEnum)]
enum UnknownArg {
    Free,
    Occupied,
}

#[derive(Clone, Copy, ValueEnum)]
enum FillArg {
    Auto,
    Surface,
    Solid,
}

impl MapArgs {
    pub(crate) fn options(&self) -> Result<MapOptions, String> {
        let (origin, shape) = match self.bounds {
            None => (None, None),
            Some(b) => {
                let Some(resolution) = self.resolution else {
                    return Err("--bounds needs --resolution".to_owned());
                };
                let mut shape = [0u32; 3];
                for (a, cells) in shape.iter_mut().enumerate() {
                    let n = ((b[a + 3] - b[a]) / resolution).ceil();
                    if !(n >= 1.0 && n <= f64::from(u32::MAX)) {
                        return Err(format!(
                            "--bounds: axis {a} runs from {} to {} m, which is not 1 to {} cells of {resolution} m",
                            b[a],
                            b[a + 3],
                            u32::MAX
                        ));
                    }
                    *cells = n as u32;
                }
                (Some(Point3::new(b[0], b[1], b[2])), Some(shape))
            }
        };
        Ok(MapOptions {
            resolution: self.resolution,
            origin,
            shape,
            unknown: match self.unknown {
                UnknownArg::Free => UnknownSpace::Free,
                UnknownArg::Occupied => UnknownSpace::Occupied,
            },
            min_points: self.min_points,
            fill: match self.fill {
                FillArg::Auto => MeshFill::Auto,
                FillArg::Surface => MeshFill::Surface,
                FillArg::Solid => MeshFill::Solid,
            },
            origin_lonlat: self.origin_lonlat.map(|[lon, lat, _]| (lon, lat)),
            default_height_m: self.default_height,
            height_key: self.height_key.clone(),
            levels_height_m: self.levels_height,
            strict: self.strict,
            up_axis: match self.up {
                UpArg::Auto => UpAxis::Auto,
                UpArg::Y => UpAxis::Y,
                UpArg::Z => UpAxis::Z,
            },
            ground: self.ground.unwrap_or_default(),
            unobserved: match self.unobserved {
                UnobservedArg::Free => Unobserved::Free,
                UnobservedArg::Occupied => Unobserved::Occupied,
            },
            headroom_m: self.headroom,
            units: match self.units {
                UnitsArg::Auto => Units::Auto,
                UnitsArg::Metres => Units::Metres,
                UnitsArg::Feet => Units::Feet,
                UnitsArg::UsFeet => Units::UsSurveyFeet,
            },
        })
    }

    /// Loads `path` and refuses a start or goal inside its filled ground, noting on stderr the
    /// cell size chosen from the data, the points a point cloud skipped, the features a
    /// footprint file skipped and what the reader decided (a unit conversion, the lon/lat
    /// origin).
    pub(crate) fn load(
        &self,
        path: &Path,
        ends: [Option<Point3<f64>>; 2],
    ) -> Result<VoxelGrid, Box<dyn std::error::Error>> {
        self.load_lonlat(path, ends).map(|(grid, _)| grid)
    }

    /// As [`MapArgs::load`], also returning the map's geographic origin, `(lon, lat)` degrees,
    /// when it has one (footprints in lon/lat).
    pub(crate) fn load_lonlat(
        &self,
        path: &Path,
        ends: [Option<Point3<f64>>; 2],
    ) -> Result<(VoxelGrid, Option<LonLat>), Box<dyn std::error::Error>> {
        let loaded = grid::load_map_with_report(path, &self.options()?)?;
        if let Some(chosen) = &loaded.cell_size {
            eprintln!("map: {chosen}; --resolution to change");
        }
        for note in &loaded.notes {
            eprintln!("note: {note}");
        }
        for warning in &loaded.warnings {
            eprintln!("warning: {warning}");
        }
        for (which, end) in ["start", "goal"].into_iter().zip(ends) {
            if let Some(p) = end {
                loaded.refuse_below_ground(which, p)?;
            }
        }
        if let Some(r) = loaded.points
            && (r.non_finite > 0 || r.outside > 0)
        {
            eprintln!(
                "note: {}: {} of {} points skipped ({} NaN, {} outside the bounds)",
                path.display(),
                r.non_finite + r.outside,
                r.points,
                r.non_finite,
                r.outside
            );
        }
        let origin = loaded.origin_lonlat();
        Ok((loaded.grid, origin))
    }
}

/// `none`, `lowest` or `z=VALUE`.
fn parse_ground(s: &str) -> Result<grid::Ground, String> {
    match s.trim() {
        "none" => Ok(grid::Ground::None),
        "lowest" => Ok(grid::Ground::Lowest),
        other => other
            .strip_prefix("z=")
            .and_then(|v| v.trim().parse::<f64>().ok())
            .filter(|z| z.is_finite())
            .map(grid::Ground::BelowZ)
            .ok_or_else(|| format!("expected none, lowest or z=VALUE (metres), got {s:?}")),
    }
}

/// `x0,y0,z0,x1,y1,z1`, each min below its max.
fn parse_bounds(s: &str) -> Result<[f64; 6], String> {
    let values: Vec<f64> = s
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected six numbers x0,y0,z0,x1,y1,z1, got {s:?}"))?;
    let Ok(b) = <[f64; 6]>::try_from(values) else {
        return Err(format!("expected six numbers x0,y0,z0,x1,y1,z1, got {s:?}"));
    };
    if b.iter().all(|v| v.is_finite()) && (0..3).all(|a| b[a] < b[a + 3]) {
        Ok(b)
    } else {
        Err(format!(
            "bounds must be finite with each min below its max, got {s:?}"
        ))
    }
}

/// `LON,LAT` or `LON,LAT,ALT`; a missing altitude is NaN (then `--origin-alt` gives it).
fn parse_lonlat(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if !(2..=3).contains(&parts.len()) {
        return Err(format!(
            "expected LON,LAT[,ALT] (degrees, and metres above mean sea level) like 13.4,52.5,34, got {s:?}"
        ));
    }
    let num = |v: &str| {
        v.parse::<f64>()
            .map_err(|_| format!("{v:?} is not a number"))
    };
    let alt = parts.get(2).map_or(Ok(f64::NAN), |v| num(v))?;
    Ok([num(parts[0])?, num(parts[1])?, alt])
}
