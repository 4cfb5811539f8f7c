//! Mission export (`docs/design.md`, decision 21): a certified curve in local metres becomes
//! straight legs within a waypoint budget ([`budget::reduce`]), then a mission in longitude,
//! latitude and altitude ([`Mission`]) written as a QGroundControl `.plan`, a "QGC WPL 110"
//! waypoint file, a KML or a `GeoJSON` line ([`Mission::write`]).
//!
//! Autopilots fly straight lines between mission items, so the legs are what is certified: each
//! is swept against the obstacles with the UAV radius. No point of the curve lies farther than
//! [`MissionConfig::tolerance_m`] from the legs. A vehicle turns for the next leg as soon as it
//! is within a waypoint's acceptance radius, so each waypoint's radius is the largest of
//! [`MissionConfig::acceptance_radius_m`], its half, its quarter… down to
//! [`MIN_ACCEPTANCE_RADIUS_M`] for which the leg leaving it is also clear with the UAV radius
//! plus that radius: a turn started anywhere within it stays clear. Waypoints where even the
//! smallest radius is not clear are counted in [`Mission::tight_turns`].
//!
//! Items: a takeoff at the start, a speed change where the profile's top speed on a leg differs
//! from the last by more than [`MissionConfig::speed_step_mps`], a waypoint per leg end, then a
//! landing or an unlimited hold at the goal. A landing descends straight down from the goal,
//! which the certificate does not cover: choose [`MissionEnd::Land`] only where the ground under
//! the goal is known clear.
//!
//! ```
//! use dastar::export::{Mission, MissionConfig};
//! use dastar::grid::geo::GeoFrame;
//! use dastar::prelude::*;
//!
//! let scene = Scene::random_urban(&UrbanSceneConfig::default(), 7)?;
//! let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default())?;
//! let cfg = UrbanSceneConfig::default();
//! let result = pipeline.run(cfg.start, cfg.goal)?;
//! let frame = GeoFrame::new(8.54, 47.37, 410.0)?;
//! let mission = Mission::from_result(&pipeline, &result, &frame, None, &MissionConfig::default())?;
//! assert!(mission.items().len() <= 500 && mission.max_deviation_m() <= 1.0);
//! let text = mission.to_wpl();
//! assert!(text.starts_with("QGC WPL 110\n"));
//! # Ok::<(), dastar::Error>(())
//! ```

pub mod budget;
mod error;
mod formats;
#[cfg(test)]
mod tests;

use std::path::Path;

use dastar_grid::ObstacleWorld;
use dastar_grid::geo::{Dem, GeoFrame, Shape, Zone, ground_z};
use dastar_nurbs::{NurbsCurve, Trajectory};
use nalgebra::Point3;

pub use budget::Legs;
pub use error::ExportError;

use crate::pipeline::{Pipeline, PipelineResult};
use crate::{Error, Result};

/// The smallest acceptance radius written, metres.
pub const MIN_ACCEPTANCE_RADIUS_M: f64 = 0.01;

/// `MAV_CMD_NAV_WAYPOINT`.
pub const MAV_CMD_NAV_WAYPOINT: u16 = 16;
/// `MAV_CMD_NAV_LOITER_UNLIM`.
pub const MAV_CMD_NAV_LOITER_UNLIM: u16 = 17;
/// `MAV_CMD_NAV_LAND`.
pub const MAV_CMD_NAV_LAND: u16 = 21;
/// `MAV_CMD_NAV_TAKEOFF`.
pub const MAV_CMD_NAV_TAKEOFF: u16 = 22;
/// `MAV_CMD_DO_CHANGE_SPEED`.
pub const MAV_CMD_DO_CHANGE_SPEED: u16 = 178;
/// `MAV_FRAME_GLOBAL`: altitude above mean sea level.
pub const MAV_FRAME_GLOBAL: u8 = 0;
/// `MAV_FRAME_MISSION`: an item with no position.
pub const MAV_FRAME_MISSION: u8 = 2;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT`: altitude above the home position.
pub const MAV_FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;
/// `MAV_FRAME_GLOBAL_TERRAIN_ALT`: altitude above the terrain.
pub const MAV_FRAME_GLOBAL_TERRAIN_ALT: u8 = 10;

/// Which altitude the items carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AltitudeFrame {
    /// Above the home position (the ground under the start), `MAV_FRAME_GLOBAL_RELATIVE_ALT`.
    #[default]
    Relative,
    /// Above mean sea level, `MAV_FRAME_GLOBAL`: the frame's origin altitude plus local `z`
    /// (PX4 does not follow terrain in missions: this is the frame for it over a DEM).
    Amsl,
    /// Above the DEM's terrain under each item, `MAV_FRAME_GLOBAL_TERRAIN_ALT`.
    Terrain,
}

impl AltitudeFrame {
    /// The name: `relative`, `amsl` or `terrain`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Relative => "relative",
            Self::Amsl => "amsl",
            Self::Terrain => "terrain",
        }
    }

    /// The frame of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "relative" => Some(Self::Relative),
            "amsl" => Some(Self::Amsl),
            "terrain" => Some(Self::Terrain),
            _ => None,
        }
    }

    fn mav_frame(self) -> u8 {
        match self {
            Self::Relative => MAV_FRAME_GLOBAL_RELATIVE_ALT,
            Self::Amsl => MAV_FRAME_GLOBAL,
            Self::Terrain => MAV_FRAME_GLOBAL_TERRAIN_ALT,
        }
    }
}

/// What the mission does at the goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MissionEnd {
    /// Hover there until the operator takes over (`MAV_CMD_NAV_LOITER_UNLIM`).
    #[default]
    Hold,
    /// Land straight below the goal (`MAV_CMD_NAV_LAND`); the descent is not certified.
    Land,
}

/// Settings of a mission export.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionConfig {
    /// The most mission items the autopilot holds. Default 500 (PX4's mission limit).
    pub max_items: usize,
    /// The largest distance of the curve from the legs, metres. Default 1.
    pub tolerance_m: f64,
    /// The largest waypoint acceptance radius, metres (each waypoint's `param2`, reduced where
    /// the leg leaving it has less room; see the module docs). Default 1.
    pub acceptance_radius_m: f64,
    /// A speed change item is written where a leg's top speed differs from the speed in force by
    /// more than this, m/s. Default 0.5.
    pub speed_step_mps: f64,
    /// The altitudes of the items. Default [`AltitudeFrame::Relative`].
    pub altitude_frame: AltitudeFrame,
    /// The last item. Default [`MissionEnd::Hold`].
    pub end: MissionEnd,
}

impl Default for MissionConfig {
    fn default() -> Self {
        Self {
            max_items: 500,
            tolerance_m: 1.0,
            acceptance_radius_m: 1.0,
            speed_step_mps: 0.5,
            altitude_frame: AltitudeFrame::Relative,
            end: MissionEnd::Hold,
        }
    }
}

impl MissionConfig {
    /// Checks every setting.
    ///
    /// # Errors
    /// [`ExportError::Setting`] for a zero budget or a tolerance, acceptance radius or speed
    /// step that is negative or not finite (the tolerance must be positive).
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value: f64, reason| {
            Err(Error::from(ExportError::Setting {
                name,
                value,
                reason,
            }))
        };
        if self.max_items < 3 {
            return bad("max_items", self.max_items as f64, "must be at least 3");
        }
        if !(self.tolerance_m.is_finite() && self.tolerance_m > 0.0) {
            return bad(
                "tolerance_m",
                self.tolerance_m,
                "must be positive and finite",
            );
        }
        if !(self.acceptance_radius_m.is_finite() && self.acceptance_radius_m >= 0.0) {
            return bad(
                "acceptance_radius_m",
                self.acceptance_radius_m,
                "must be zero or more and finite",
            );
        }
        if !(self.speed_step_mps.is_finite() && self.speed_step_mps >= 0.0) {
            return bad(
                "speed_step_mps",
                self.speed_step_mps,
                "must be zero or more and finite",
            );
        }
        Ok(())
    }
}

/// One MAVLink mission item.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissionItem {
    /// The `MAV_CMD`.
    pub command: u16,
    /// The `MAV_FRAME`.
    pub frame: u8,
    /// `param1..param4`, latitude, longitude, altitude (`NaN` for "unset", written `null` in a
    /// `.plan` and `nan` in a waypoint file).
    pub params: [f64; 7],
}

/// A mission: its items, the home position, and what the leg reduction achieved.
#[derive(Clone, Debug)]
pub struct Mission {
    items: Vec<MissionItem>,
    /// Home: latitude, longitude, AMSL altitude.
    home: [f64; 3],
    /// AMSL `[lon, lat, alt]` of every leg vertex, for KML and `GeoJSON`.
    track: Vec<[f64; 3]>,
    legs: Legs,
    altitude_frame: AltitudeFrame,
    cruise_mps: f64,
    tight_turns: usize,
    /// Exclusion geofences for the `.plan`, in WGS84 degrees.
    fence: Vec<Shape>,
}

/// The file formats a [`Mission`] is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissionFormat {
    /// A QGroundControl plan (`.plan`).
    Plan,
    /// A "QGC WPL 110" waypoint file (`.waypoints` or `.txt`).
    Wpl,
    /// A KML `LineString` (`.kml`).
    Kml,
    /// A `GeoJSON` `LineString` (`.geojson` or `.json`).
    GeoJson,
}

impl MissionFormat {
    /// The format named by `path`'s extension (any case), so a caller can refuse a path before
    /// planning the route it is for.
    ///
    /// # Errors
    /// [`ExportError::UnknownFormat`] for another extension or none.
    pub fn of_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("plan") => Ok(Self::Plan),
            Some("waypoints" | "txt") => Ok(Self::Wpl),
            Some("kml") => Ok(Self::Kml),
            Some("geojson" | "json") => Ok(Self::GeoJson),
            _ => Err(ExportError::UnknownFormat {
                path: path.display().to_string(),
            }
            .into()),
        }
    }
}

impl Mission {
    /// The mission of a pipeline run: `result.curve` reduced to legs certified against the
    /// pipeline's obstacles with its UAV radius, speeds from `result.trajectory`.
    ///
    /// # Errors
    /// As [`Mission::new`].
    pub fn from_result(
        pipeline: &Pipeline,
        result: &PipelineResult,
        frame: &GeoFrame,
        dem: Option<&Dem>,
        config: &MissionConfig,
    ) -> Result<Self> {
        Self::new(
            &result.curve,
            Some(&result.trajectory),
            pipeline.world(),
            pipeline.config().uav_radius_m,
            frame,
            dem,
            config,
        )
    }

    /// The mission flying `curve` (local metres of `frame`), whose obstacles are `world`.
    ///
    /// # Errors
    /// [`MissionConfig::validate`]'s errors; [`ExportError::NeedsDem`] for terrain altitudes
    /// without a DEM; [`ExportError::LegTouches`] as [`budget::reduce`];
    /// [`ExportError::BudgetTooSmall`] when the items exceed the budget (with the smallest that
    /// holds them); the DEM's and frame's errors for points beyond them.
    pub fn new(
        curve: &NurbsCurve,
        trajectory: Option<&Trajectory>,
        world: &ObstacleWorld,
        uav_radius_m: f64,
        frame: &GeoFrame,
        dem: Option<&Dem>,
        config: &MissionConfig,
    ) -> Result<Self> {
        config.validate()?;
        if config.altitude_frame == AltitudeFrame::Terrain && dem.is_none() {
            return Err(ExportError::NeedsDem { frame: "terrain" }.into());
        }
        let legs = budget::reduce(curve, world, uav_radius_m, config.tolerance_m)?;
        let (acceptance, tight_turns) =
            acceptance_radii(&legs, world, uav_radius_m, config.acceptance_radius_m)?;
        let ground = |p: Point3<f64>| -> Result<f64> {
            match dem {
                Some(dem) => {
                    Ok(ground_z(frame, dem, p.x, p.y).map_err(dastar_grid::GridError::from)?)
                }
                None => Ok(0.0),
            }
        };
        let start = legs.vertices[0];
        let home_z = ground(start)?;
        let geo = |p: Point3<f64>| -> Result<[f64; 3]> {
            Ok(frame.to_geodetic(p).map_err(dastar_grid::GridError::from)?)
        };
        let altitude = |p: Point3<f64>| -> Result<f64> {
            Ok(match config.altitude_frame {
                AltitudeFrame::Relative => p.z - home_z,
                AltitudeFrame::Amsl => p.z + frame.alt_m(),
                AltitudeFrame::Terrain => p.z - ground(p)?,
            })
        };
        let mav_frame = config.altitude_frame.mav_frame();
        let positioned = |command: u16, p1: [f64; 4], p: Point3<f64>| -> Result<MissionItem> {
            let [lon, lat, _] = geo(p)?;
            Ok(MissionItem {
                command,
                frame: mav_frame,
                params: [p1[0], p1[1], p1[2], p1[3], lat, lon, altitude(p)?],
            })
        };
        let speeds = leg_speeds(&legs, trajectory);
        let cruise_mps = speeds.iter().copied().fold(0.0, f64::max);
        let mut items = vec![positioned(
            MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, f64::NAN],
            start,
        )?];
        let mut speed_now = f64::NAN;
        for (k, &p) in legs.vertices.iter().enumerate().skip(1) {
            let v = speeds[k - 1];
            if v > 0.0 && (speed_now.is_nan() || (v - speed_now).abs() > config.speed_step_mps) {
                items.push(MissionItem {
                    command: MAV_CMD_DO_CHANGE_SPEED,
                    frame: MAV_FRAME_MISSION,
                    // Ground speed, the speed, no throttle change.
                    params: [1.0, v, -1.0, 0.0, 0.0, 0.0, 0.0],
                });
                speed_now = v;
            }
            let radius = acceptance
                .get(k)
                .copied()
                .unwrap_or(MIN_ACCEPTANCE_RADIUS_M);
            items.push(positioned(
                MAV_CMD_NAV_WAYPOINT,
                [0.0, radius, 0.0, f64::NAN],
                p,
            )?);
        }
        let goal = *legs.vertices.last().unwrap_or(&start);
        items.push(match config.end {
            MissionEnd::Hold => {
                positioned(MAV_CMD_NAV_LOITER_UNLIM, [0.0, 0.0, 0.0, f64::NAN], goal)?
            }
            MissionEnd::Land => positioned(MAV_CMD_NAV_LAND, [0.0, 0.0, 0.0, f64::NAN], goal)?,
        });
        if items.len() > config.max_items {
            return Err(ExportError::BudgetTooSmall {
                needed: items.len(),
                max_items: config.max_items,
                tolerance_m: config.tolerance_m,
            }
            .into());
        }
        let [hlon, hlat, _] = geo(Point3::new(start.x, start.y, home_z))?;
        let track = legs
            .vertices
            .iter()
            .map(|&p| geo(p))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            items,
            home: [hlat, hlon, home_z + frame.alt_m()],
            track,
            legs,
            altitude_frame: config.altitude_frame,
            cruise_mps,
            tight_turns,
            fence: Vec::new(),
        })
    }

    /// The mission with the horizontal shapes of `zones` (the blocking ones, see
    /// [`dastar_grid::geo::Zones::blocking`]) as exclusion geofences of the `.plan`: circles as
    /// circles, polygons by their outer ring (a fence cannot hold holes, so it excludes at
    /// least the zone). Other formats have no geofence.
    #[must_use]
    pub fn with_geofence<'a>(mut self, zones: impl IntoIterator<Item = &'a Zone>) -> Self {
        self.fence = zones
            .into_iter()
            .flat_map(|z| z.volumes.iter().map(|v| v.shape.clone()))
            .collect();
        self
    }

    /// The mission items, takeoff first.
    pub fn items(&self) -> &[MissionItem] {
        &self.items
    }

    /// The home position: latitude, longitude (degrees) and AMSL altitude (metres).
    pub fn home(&self) -> [f64; 3] {
        self.home
    }

    /// The legs the items fly.
    pub fn legs(&self) -> &Legs {
        &self.legs
    }

    /// The largest distance of the curve from the legs, metres.
    pub fn max_deviation_m(&self) -> f64 {
        self.legs.max_deviation_m
    }

    /// `[lon, lat, amsl_alt]` of every leg vertex.
    pub fn track(&self) -> &[[f64; 3]] {
        &self.track
    }

    /// Waypoints whose leg out has no room for even [`MIN_ACCEPTANCE_RADIUS_M`] beyond the UAV
    /// radius: a turn started early there is not covered by the certificate.
    pub fn tight_turns(&self) -> usize {
        self.tight_turns
    }

    /// The altitude frame of the items.
    pub fn altitude_frame(&self) -> AltitudeFrame {
        self.altitude_frame
    }

    /// Writes the mission in the format of `path`'s extension ([`MissionFormat::of_path`]).
    ///
    /// # Errors
    /// [`ExportError::UnknownFormat`] for another extension; [`Error::Io`] when writing fails.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = match MissionFormat::of_path(path)? {
            MissionFormat::Plan => self.to_plan_json(),
            MissionFormat::Wpl => self.to_wpl(),
            MissionFormat::Kml => self.to_kml(),
            MissionFormat::GeoJson => self.to_geojson(),
        };
        dastar_grid::write_atomically(path, |w| w.write_all(text.as_bytes())).map_err(|source| {
            Error::Io {
                path: path.to_owned(),
                source,
            }
        })
    }
}

/// Each vertex's acceptance radius (the last vertex's unused), and how many fell to the minimum
/// without room for it: the largest of `largest`, its half, its quarter… whose sphere sweep with
/// `uav_radius_m` added along the leg leaving the vertex is clear.
fn acceptance_radii(
    legs: &Legs,
    world: &ObstacleWorld,
    uav_radius_m: f64,
    largest: f64,
) -> Result<(Vec<f64>, usize)> {
    let mut out = Vec::with_capacity(legs.vertices.len());
    let mut tight = 0;
    for w in legs.vertices.windows(2) {
        let mut r = largest;
        loop {
            if r < MIN_ACCEPTANCE_RADIUS_M {
                r = MIN_ACCEPTANCE_RADIUS_M;
                if !world.certify(w, uav_radius_m + r)?.is_clear() {
                    tight += 1;
                }
                break;
            }
            if world.certify(w, uav_radius_m + r)?.is_clear() {
                break;
            }
            r /= 2.0;
        }
        out.push(r);
    }
    out.push(MIN_ACCEPTANCE_RADIUS_M);
    Ok((out, tight))
}

/// The top speed of `trajectory` over each leg's stretch of the curve, m/s; zeros without one.
fn leg_speeds(legs: &Legs, trajectory: Option<&Trajectory>) -> Vec<f64> {
    let n = legs.vertices.len().saturating_sub(1);
    let Some(t) = trajectory else {
        return vec![0.0; n];
    };
    let mut out = vec![0.0f64; n];
    let mut leg = 0;
    for (s, v) in t.s_m.iter().zip(&t.velocity) {
        while leg + 1 < n && *s > legs.s_m[leg + 1] {
            leg += 1;
        }
        if n > 0 {
            out[leg] = out[leg].max(v.norm());
        }
    }
    out
}
