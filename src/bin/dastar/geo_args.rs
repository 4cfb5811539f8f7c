//! Geographic options of `dastar compare` and `dastar plan`: a DEM with height rules and
//! geographical zones built into the map, and the mission export of the certified DA* route.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use dastar::export::{AltitudeFrame, Mission, MissionConfig, MissionEnd, MissionFormat};
use dastar::grid::geo::{
    AltitudeRules, DEFAULT_CONDITIONAL_WEIGHT, Dem, DemOptions, GeoFrame, ZoneOptions, Zones,
    add_terrain, add_zones, conditional_cells, parse_datetime,
};
use dastar::grid::{ObstacleWorld, VoxelGrid};
use dastar::nurbs::{NurbsCurve, Trajectory};
use dastar::pipeline::{Pipeline, PipelineConfig};
use dastar::planner::{PenaltyLayer, PlannedPath, Planner, PlannerConfig};
use nalgebra::Point3;

#[derive(Args)]
pub(crate) struct GeoArgs {
    /// Altitude of the geographic origin (--origin-lonlat, or the centre of a --map in lon/lat),
    /// metres above mean sea level (local z = 0); default 0, or the ALT of --origin-lonlat
    /// LON,LAT,ALT.
    #[arg(long, allow_hyphen_values = true)]
    origin_alt: Option<f64>,
    /// A DEM (single-band GeoTIFF in WGS84 or a UTM zone, or an SRTM .hgt tile) whose ground is
    /// built into the --map grid, with --max-agl and --min-agl; needs a geographic origin
    /// (--origin-lonlat, or a --map in lon/lat).
    #[arg(long)]
    dem: Option<PathBuf>,
    /// The height of a DEM void, metres (without it a void under the map is an error).
    #[arg(long, allow_hyphen_values = true)]
    void_fill: Option<f64>,
    /// Ceiling above the ground, metres (120 in the EU open category, 121.92 = 400 ft in the
    /// US).
    #[arg(long)]
    max_agl: Option<f64>,
    /// Floor above the ground away from take-off and landing, metres.
    #[arg(long)]
    min_agl: Option<f64>,
    /// Geographical zones (ED-269 JSON, or GeoJSON polygons with lower and upper heights in
    /// metres) built into the --map grid as blocked cells: prohibited zones, and zones needing
    /// an authorisation not given in --authorised; a time-limited zone applies when it is active
    /// during --window (every one without it). Needs a geographic origin (as --dem), and --dem for
    /// AGL limits.
    #[arg(long)]
    zones: Option<PathBuf>,
    /// The flight's time window, START,END: ISO 8601 (2026-06-01T10:00:00Z, or with an offset
    /// ±HH:MM) or seconds since the Unix epoch. A time-limited zone whose applicability misses
    /// it does not block.
    #[arg(long, value_parser = parse_window)]
    window: Option<[f64; 2]>,
    /// The extra cost of a metre flown inside a CONDITIONAL zone of --zones, metres: the route
    /// goes around one when the detour adds less than W times the length inside; 0 ignores
    /// them. The zones never block.
    #[arg(long, default_value_t = DEFAULT_CONDITIONAL_WEIGHT)]
    conditional_weight: f64,
    /// Identifiers of the zones needing an authorisation that the flight holds, comma-separated.
    #[arg(long, value_delimiter = ',')]
    authorised: Vec<String>,
    /// Write the DA* route as a mission: .plan (QGroundControl), .waypoints (QGC WPL 110), .kml
    /// or .geojson; needs a geographic origin (as --dem).
    #[arg(long)]
    export: Option<PathBuf>,
    /// Altitudes of the exported items: above home, above mean sea level, or above the DEM.
    #[arg(long, value_enum, default_value = "relative")]
    alt_frame: AltFrameArg,
    /// The most mission items the autopilot holds.
    #[arg(long, default_value_t = 500)]
    max_items: usize,
    /// The largest distance of the route from the exported legs, metres.
    #[arg(long, default_value_t = 1.0)]
    export_tolerance: f64,
    /// Land at the goal instead of holding there (the descent is not certified).
    #[arg(long)]
    land: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum AltFrameArg {
    Relative,
    Amsl,
    Terrain,
}

/// The frame, the DEM and what was built: the state the export needs.
pub(crate) struct Geo {
    frame: Option<GeoFrame>,
    dem: Option<Dem>,
    zones: Option<Zones>,
    /// The cells of the CONDITIONAL zones on the raw grid, with --conditional-weight.
    conditional: Option<PenaltyLayer>,
}

impl GeoArgs {
    /// The frame of `origin_lonlat` and the DEM and zones, if given. Without `origin_lonlat`
    /// the frame comes from the map ([`GeoArgs::settle_frame`]).
    pub(crate) fn open(
        &self,
        origin_lonlat: Option<[f64; 3]>,
    ) -> Result<Geo, Box<dyn std::error::Error>> {
        let frame = match origin_lonlat {
            Some([_, _, alt]) if !alt.is_nan() && self.origin_alt.is_some() => {
                return Err(
                    "the origin's altitude is given twice: in --origin-lonlat LON,LAT,ALT and in --origin-alt".into(),
                );
            }
            Some([lon, lat, alt]) => {
                let alt = if alt.is_nan() {
                    self.origin_alt.unwrap_or(0.0)
                } else {
                    alt
                };
                Some(GeoFrame::new(lon, lat, alt)?)
            }
            None => None,
        };
        if let Some(path) = &self.export {
            MissionFormat::of_path(path)?;
        }
        if !(self.conditional_weight.is_finite() && self.conditional_weight >= 0.0) {
            return Err(format!(
                "--conditional-weight must be a finite number ≥ 0, got {}",
                self.conditional_weight
            )
            .into());
        }
        let options = DemOptions {
            void_fill_m: self.void_fill,
        };
        let dem = self
            .dem
            .as_deref()
            .map(|p| Dem::read(p, &options))
            .transpose()?;
        let zones = self.zones.as_deref().map(Zones::load).transpose()?;
        Ok(Geo {
            frame,
            dem,
            zones,
            conditional: None,
        })
    }

    /// Settles the frame once the map is loaded: without --origin-lonlat, the map's own
    /// geographic origin `map_lonlat` (footprints in lon/lat are projected about their centre)
    /// at --origin-alt. An error when --dem, --zones or --export are given and neither names an
    /// origin (a map in metres, or no map).
    pub(crate) fn settle_frame(
        &self,
        geo: &mut Geo,
        map_lonlat: Option<(f64, f64)>,
    ) -> Result<(), Box<dyn std::error::Error>> {
        if geo.frame.is_none()
            && let Some((lon, lat)) = map_lonlat
        {
            geo.frame = Some(GeoFrame::new(lon, lat, self.origin_alt.unwrap_or(0.0))?);
        }
        if geo.frame.is_none()
            && (self.dem.is_some() || self.zones.is_some() || self.export.is_some())
        {
            return Err(
                "--dem, --zones and --export need a geographic origin: --origin-lonlat LON,LAT (and --origin-alt), or a --map in longitude/latitude"
                    .into(),
            );
        }
        Ok(())
    }

    /// Builds the DEM's ground and the height rules into `grid`, the start and goal exempt from
    /// the floor; prints what was marked.
    pub(crate) fn add_terrain(
        &self,
        geo: &Geo,
        grid: &mut VoxelGrid,
        ends: [Point3<f64>; 2],
    ) -> Result<(), Box<dyn std::error::Error>> {
        let (Some(dem), Some(frame)) = (&geo.dem, &geo.frame) else {
            return Ok(());
        };
        let rules = AltitudeRules {
            max_agl_m: self.max_agl,
            min_agl_m: self.min_agl,
            exempt_xy_m: ends.iter().map(|p| [p.x, p.y]).collect(),
            ..AltitudeRules::default()
        };
        let report = add_terrain(grid, frame, dem, &rules)?;
        eprintln!(
            "note: terrain from {}: ground {:.1}..{:.1} m local, {} ground, {} floor and {} ceiling cells",
            self.dem
                .as_deref()
                .map_or_else(String::new, |p| p.display().to_string()),
            report.ground_min_m,
            report.ground_max_m,
            report.ground_cells,
            report.floor_cells,
            report.ceiling_cells
        );
        Ok(())
    }

    /// Builds the blocking zones into `grid`, and keeps the cells of the conditional zones as
    /// a penalty layer ([`GeoArgs::planner`]); prints which zones and how many cells.
    pub(crate) fn add_zones(
        &self,
        geo: &mut Geo,
        grid: &mut VoxelGrid,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let (Some(zones), Some(frame)) = (&geo.zones, &geo.frame) else {
            return Ok(());
        };
        let options = ZoneOptions {
            authorised: self.authorised.clone(),
            window: self.window,
        };
        let conditional = conditional_cells(grid, frame, zones, &options, geo.dem.as_ref())?;
        if !conditional.zones.is_empty() {
            eprintln!(
                "note: {} conditional zones ({}) over {} cells, a cost of {} per metre inside (--conditional-weight)",
                conditional.zones.len(),
                conditional.zones.join(", "),
                conditional.cells.occupied_count(),
                self.conditional_weight
            );
            geo.conditional = Some(PenaltyLayer::new(
                conditional.cells,
                self.conditional_weight,
            )?);
        }
        let report = add_zones(grid, frame, zones, &options, geo.dem.as_ref())?;
        eprintln!(
            "note: zones from {}: {} blocking the map ({}), {} not blocking, {} cells blocked",
            self.zones
                .as_deref()
                .map_or_else(String::new, |p| p.display().to_string()),
            report.blocking.len(),
            report.blocking.join(", "),
            report.not_blocking,
            report.cells
        );
        Ok(())
    }

    /// The planner for `searched` (the raw grid inflated by `uav_radius_m`), costing the
    /// conditional zones, inflated by the same radius, when there are any.
    pub(crate) fn planner(
        geo: &Geo,
        searched: &VoxelGrid,
        uav_radius_m: f64,
        config: PlannerConfig,
    ) -> Result<Planner, Box<dyn std::error::Error>> {
        Ok(match &geo.conditional {
            Some(layer) => Planner::with_penalty(searched, config, layer.inflate(uav_radius_m)?)?,
            None => Planner::new(searched, config)?,
        })
    }

    /// The extra cost the conditional zones add to `path`, searched by [`GeoArgs::planner`].
    pub(crate) fn penalty_m(planner: &Planner, path: &PlannedPath) -> Option<f64> {
        planner.penalty().map(|p| p.path_penalty_m(&path.cells))
    }

    /// The pipeline on the raw grid `raw`, costing the conditional zones when there are any.
    pub(crate) fn pipeline(
        geo: &Geo,
        raw: &VoxelGrid,
        config: PipelineConfig,
    ) -> Result<Pipeline, Box<dyn std::error::Error>> {
        let pipeline = Pipeline::from_grid(raw, config)?;
        Ok(match &geo.conditional {
            Some(layer) => pipeline.with_penalty(layer)?,
            None => pipeline,
        })
    }

    /// Notes what each search of `comparison` paid for the metres inside the conditional zones
    /// (inflated by `uav_radius_m`, as the searches costed them), when there are any.
    pub(crate) fn note_conditional_paid(
        geo: &Geo,
        comparison: &dastar::fly::Comparison,
        uav_radius_m: f64,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let Some(layer) = &geo.conditional else {
            return Ok(());
        };
        let inflated = layer.inflate(uav_radius_m)?;
        let paid = |path: Option<&PlannedPath>| {
            path.map_or_else(
                || "—".to_owned(),
                |p| format!("{:.3}", inflated.path_penalty_m(&p.cells)),
            )
        };
        eprintln!(
            "note: the searches paid for flying inside conditional zones: A* {}, A* + smoothing {}, DA* {}",
            paid(Some(&comparison.astar_raw)),
            paid(comparison.astar_smoothed.as_ref().map(|p| &p.raw)),
            paid(comparison.dastar.as_ref().map(|p| &p.raw)),
        );
        Ok(())
    }

    /// Refuses --dem and --zones without a --map grid to build into; without a map, settles
    /// the frame at once ([`GeoArgs::settle_frame`]), so --export without an origin fails before
    /// any planning.
    pub(crate) fn check_map(
        &self,
        geo: &mut Geo,
        has_map: bool,
    ) -> Result<(), Box<dyn std::error::Error>> {
        if has_map {
            return Ok(());
        }
        if self.dem.is_some() || self.zones.is_some() {
            return Err("--dem and --zones build into a --map grid".into());
        }
        self.settle_frame(geo, None)
    }

    /// Whether --export is given.
    pub(crate) fn exports(&self) -> bool {
        self.export.is_some()
    }

    /// Writes the DA* result as a mission when --export is given; prints the items used and the
    /// largest deviation.
    pub(crate) fn export(
        &self,
        geo: &Geo,
        result: Option<&dastar::pipeline::PipelineResult>,
        world: &ObstacleWorld,
        uav_radius_m: f64,
    ) -> Result<(), Box<dyn std::error::Error>> {
        if self.export.is_none() || geo.frame.is_none() {
            return Ok(());
        }
        let Some(result) = result else {
            return Err("no DA* route to export: the DA* variant failed".into());
        };
        self.write_mission(geo, &result.curve, &result.trajectory, world, uav_radius_m)
    }

    /// Writes a path planned on the safety zone of `raw` as a mission when --export is given:
    /// the path is simplified, fitted and certified against `raw` by the same pipeline `dastar
    /// compare` flies (`config` with `config.planner` the search that found it), and its speed
    /// profile sets the mission's speeds.
    pub(crate) fn export_planned(
        &self,
        geo: &Geo,
        raw: &VoxelGrid,
        path: &PlannedPath,
        config: PipelineConfig,
    ) -> Result<(), Box<dyn std::error::Error>> {
        if self.export.is_none() || geo.frame.is_none() {
            return Ok(());
        }
        let pipeline = Self::pipeline(geo, raw, config)?;
        let certified = pipeline.smooth_path(path.clone())?;
        let trajectory = pipeline.speed_profile(&certified.curve)?;
        self.write_mission(
            geo,
            &certified.curve,
            &trajectory,
            pipeline.world(),
            config.uav_radius_m,
        )
    }

    /// Builds the mission of a certified `curve` and writes it to --export.
    fn write_mission(
        &self,
        geo: &Geo,
        curve: &NurbsCurve,
        trajectory: &Trajectory,
        world: &ObstacleWorld,
        uav_radius_m: f64,
    ) -> Result<(), Box<dyn std::error::Error>> {
        let (Some(path), Some(frame)) = (&self.export, &geo.frame) else {
            return Ok(());
        };
        let config = MissionConfig {
            max_items: self.max_items,
            tolerance_m: self.export_tolerance,
            altitude_frame: match self.alt_frame {
                AltFrameArg::Relative => AltitudeFrame::Relative,
                AltFrameArg::Amsl => AltitudeFrame::Amsl,
                AltFrameArg::Terrain => AltitudeFrame::Terrain,
            },
            end: if self.land {
                MissionEnd::Land
            } else {
                MissionEnd::Hold
            },
            ..MissionConfig::default()
        };
        let mission = Mission::new(
            curve,
            Some(trajectory),
            world,
            uav_radius_m,
            frame,
            geo.dem.as_ref(),
            &config,
        )?;
        let mission = match &geo.zones {
            Some(zones) => mission.with_geofence(zones.blocking(&self.authorised, self.window)),
            None => mission,
        };
        mission.write(Path::new(path))?;
        eprintln!(
            "wrote {}: {} items of {}, largest deviation {:.3} m, clearance {:.3} m",
            path.display(),
            mission.items().len(),
            self.max_items,
            mission.max_deviation_m(),
            mission.legs().min_clearance_m
        );
        Ok(())
    }
}

/// `--window START,END`: each end ISO 8601 or seconds since the Unix epoch, START ≤ END.
fn parse_window(s: &str) -> Result<[f64; 2], String> {
    let Some((start, end)) = s.split_once(',') else {
        return Err("expected START,END (ISO 8601 or seconds since the Unix epoch)".to_owned());
    };
    let instant = |v: &str| -> Result<f64, String> {
        let v = v.trim();
        match v.parse::<f64>() {
            Ok(t) if t.is_finite() => Ok(t),
            Ok(_) => Err(format!("{v:?} is not a finite number of seconds")),
            Err(_) => parse_datetime(v).map_err(|e| e.to_string()),
        }
    };
    let (start, end) = (instant(start)?, instant(end)?);
    if start > end {
        return Err("the window ends before it starts".to_owned());
    }
    Ok([start, end])
}
