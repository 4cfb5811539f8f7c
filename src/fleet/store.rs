//! The airspace file: versioned JSON lines.
//!
//! Line 1 is a header `{"format": "dastar-airspace", "version": 3, "config": {…}}` with the
//! airspace's settings (the cruise altitudes as used). Every further line is one reservation in
//! acceptance order: its id, priority, route, limits, delay, re-timing (uniform factor, slowed
//! stretches and added time), lengths, how its route was found (`"cruise"` or `"sipp"`) with
//! its hovers, and its flight's track (times and positions) with the track's deviation bound.
//! Numbers are written in the shortest form that reads back to the same `f64` and read with
//! `serde_json`'s `float_roundtrip`, so a loaded airspace holds every reservation bit for bit.
//!
//! Version 2 files, written before routes were searched, have no routing, hovers or search
//! settings: they read as cruise routes without hovers under the default search settings.

use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::Path;

use dastar_grid::VoxelGrid;
use dastar_nurbs::{LimitNorm, SpeedLimits};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use super::airspace::{Airspace, Reservation, Routing};
use super::config::FleetConfig;
use super::error::{FleetError, Result};
use super::flight::{Flight, Rest, Separation};

/// The `format` field of the header.
pub const FILE_FORMAT: &str = "dastar-airspace";

/// The file version this build writes; it also reads version 2.
pub const FILE_VERSION: u32 = 3;

/// The oldest file version this build reads.
const OLDEST_VERSION: u32 = 2;

#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    version: u32,
    config: ConfigRecord,
}

#[derive(Serialize, Deserialize)]
struct ConfigRecord {
    separation_h_m: f64,
    separation_v_m: f64,
    rest: String,
    hold_s: f64,
    uav_radius_m: f64,
    cruise_altitudes_m: Vec<f64>,
    delay_step_s: f64,
    max_delay_s: f64,
    retime_factors: Vec<f64>,
    /// From version 3.
    #[serde(default)]
    sipp_spacing_m: Option<f64>,
    /// From version 3.
    #[serde(default)]
    sipp_level_m: Option<f64>,
    /// From version 3.
    #[serde(default)]
    sipp_max_expansions: Option<usize>,
}

#[derive(Serialize, Deserialize)]
struct LimitsRecord {
    v_max_mps: f64,
    a_max_mps2: f64,
    samples: usize,
    max_spacing_m: Option<f64>,
    euclidean: bool,
}

#[derive(Serialize, Deserialize)]
struct FlightRecord {
    departure_s: f64,
    arrival_s: f64,
    radius_m: f64,
    rest: String,
    hold_s: f64,
    deviation_m: f64,
    max_speed_mps: f64,
    t_s: Vec<f64>,
    position: Vec<[f64; 3]>,
}

#[derive(Serialize, Deserialize)]
struct ReservationRecord {
    id: u64,
    priority: i32,
    route: Vec<[f64; 3]>,
    altitude_m: f64,
    limits: LimitsRecord,
    delay_s: f64,
    retime_factor: f64,
    slowed_m: Vec<[f64; 2]>,
    added_time_s: f64,
    length_m: f64,
    solo_length_m: f64,
    solo_duration_s: f64,
    attempts: usize,
    /// From version 3: `"cruise"` or `"sipp"`.
    #[serde(default)]
    routing: Option<String>,
    /// From version 3.
    #[serde(default)]
    hover_s: Vec<f64>,
    flight: FlightRecord,
}

fn rest_from(name: &str, line: usize) -> Result<Rest> {
    match name {
        "pad" => Ok(Rest::Pad),
        "hover" => Ok(Rest::Hover),
        other => Err(FleetError::Format {
            line,
            reason: format!("rest must be \"pad\" or \"hover\", got {other:?}"),
        }),
    }
}

fn routing_from(name: Option<&str>, version: u32, line: usize) -> Result<Routing> {
    match (name, version) {
        (None, 2) | (Some("cruise"), _) => Ok(Routing::Cruise),
        (Some("sipp"), _) => Ok(Routing::SafeInterval),
        (other, _) => Err(FleetError::Format {
            line,
            reason: format!("routing must be \"cruise\" or \"sipp\", got {other:?}"),
        }),
    }
}

fn record(r: &Reservation) -> ReservationRecord {
    let f = &r.flight;
    let (t_s, position) = f.track();
    ReservationRecord {
        id: r.id,
        priority: r.priority,
        route: r.route.iter().map(|p| [p.x, p.y, p.z]).collect(),
        altitude_m: r.altitude_m,
        limits: LimitsRecord {
            v_max_mps: r.limits.v_max_mps,
            a_max_mps2: r.limits.a_max_mps2,
            samples: r.limits.samples,
            max_spacing_m: r.limits.max_spacing_m,
            euclidean: r.limits.bound == LimitNorm::Euclidean,
        },
        delay_s: r.delay_s,
        retime_factor: r.retime_factor,
        slowed_m: r.slowed_m.clone(),
        added_time_s: r.added_time_s,
        length_m: r.length_m,
        solo_length_m: r.solo_length_m,
        solo_duration_s: r.solo_duration_s,
        attempts: r.attempts,
        routing: Some(r.routing.name().to_owned()),
        hover_s: r.hover_s.clone(),
        flight: FlightRecord {
            departure_s: f.departure_s(),
            arrival_s: f.arrival_s(),
            radius_m: f.radius_m(),
            rest: f.rest().name().to_owned(),
            hold_s: f.hold_s(),
            deviation_m: f.deviation_m(),
            max_speed_mps: f.max_speed_mps(),
            t_s: t_s.to_vec(),
            position: position.iter().map(|p| [p.x, p.y, p.z]).collect(),
        },
    }
}

fn reservation(r: ReservationRecord, version: u32, line: usize) -> Result<Reservation> {
    let routing = routing_from(r.routing.as_deref(), version, line)?;
    if !(r.hover_s.is_empty() || r.hover_s.len() == r.route.len()) {
        return Err(FleetError::Format {
            line,
            reason: format!(
                "{} hovers for a route of {} vertices",
                r.hover_s.len(),
                r.route.len()
            ),
        });
    }
    if let Some(h) = r.hover_s.iter().find(|h| !(h.is_finite() && **h >= 0.0)) {
        return Err(FleetError::Format {
            line,
            reason: format!("hovers must be finite and not negative, got {h}"),
        });
    }
    let f = r.flight;
    let flight = Flight::from_parts(
        f.departure_s,
        f.arrival_s,
        f.radius_m,
        rest_from(&f.rest, line)?,
        f.hold_s,
        f.t_s,
        f.position.into_iter().map(Point3::from).collect(),
        f.deviation_m,
        f.max_speed_mps,
    )?;
    let limits = SpeedLimits {
        v_max_mps: r.limits.v_max_mps,
        a_max_mps2: r.limits.a_max_mps2,
        samples: r.limits.samples,
        max_spacing_m: r.limits.max_spacing_m,
        bound: if r.limits.euclidean {
            LimitNorm::Euclidean
        } else {
            LimitNorm::PerAxis
        },
    };
    Ok(Reservation {
        id: r.id,
        priority: r.priority,
        flight,
        route: r.route.into_iter().map(Point3::from).collect(),
        altitude_m: r.altitude_m,
        limits,
        delay_s: r.delay_s,
        retime_factor: r.retime_factor,
        slowed_m: r.slowed_m,
        added_time_s: r.added_time_s,
        length_m: r.length_m,
        solo_length_m: r.solo_length_m,
        solo_duration_s: r.solo_duration_s,
        attempts: r.attempts,
        routing,
        hover_s: r.hover_s,
    })
}

impl Airspace {
    /// Writes the airspace to `path` as versioned JSON lines: a header line with the format
    /// name [`FILE_FORMAT`], the version [`FILE_VERSION`] and the airspace's settings, then one
    /// line per reservation in acceptance order, its flight's track included, with numbers that
    /// read back bit for bit.
    ///
    /// # Errors
    /// [`FleetError::Io`] when the file cannot be written.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let mut out = BufWriter::new(std::fs::File::create(path)?);
        let c = self.config();
        let header = Header {
            format: FILE_FORMAT.to_owned(),
            version: FILE_VERSION,
            config: ConfigRecord {
                separation_h_m: c.separation.horizontal_m,
                separation_v_m: c.separation.vertical_m,
                rest: c.rest.name().to_owned(),
                hold_s: c.hold_s,
                uav_radius_m: c.uav_radius_m,
                cruise_altitudes_m: self.cruise_altitudes_m().to_vec(),
                delay_step_s: c.delay_step_s,
                max_delay_s: c.max_delay_s,
                retime_factors: c.retime_factors.clone(),
                sipp_spacing_m: Some(c.sipp_spacing_m),
                sipp_level_m: Some(c.sipp_level_m),
                sipp_max_expansions: Some(c.sipp_max_expansions),
            },
        };
        let io = |e: serde_json::Error| FleetError::Io(e.into());
        serde_json::to_writer(&mut out, &header).map_err(io)?;
        out.write_all(b"\n")?;
        for r in self.reservations() {
            serde_json::to_writer(&mut out, &record(r)).map_err(io)?;
            out.write_all(b"\n")?;
        }
        out.flush()?;
        Ok(())
    }

    /// Reads an airspace written by [`save`](Self::save) over `grid` (the map it was planned
    /// on; reservations are not re-planned). Files of version 2 are read too: their
    /// reservations are cruise routes without hovers, under the default search settings.
    ///
    /// # Errors
    /// [`FleetError::Io`] when the file cannot be read; [`FleetError::Format`] naming the line
    /// for a wrong format name or version, malformed JSON or a bad field;
    /// [`FleetError::DuplicateId`] for an id seen twice; as [`Airspace::new`].
    pub fn load(path: impl AsRef<Path>, grid: &VoxelGrid) -> Result<Self> {
        let reader = BufReader::new(std::fs::File::open(path)?);
        let mut lines = reader.lines();
        let format = |line: usize, e: &dyn std::fmt::Display| FleetError::Format {
            line,
            reason: e.to_string(),
        };
        let first = lines
            .next()
            .ok_or_else(|| format(1, &"the file is empty"))??;
        let header: Header = serde_json::from_str(&first).map_err(|e| format(1, &e))?;
        let version = header.version;
        if header.format != FILE_FORMAT || !(OLDEST_VERSION..=FILE_VERSION).contains(&version) {
            return Err(format(
                1,
                &format!(
                    "expected format {FILE_FORMAT:?} version {OLDEST_VERSION} to {FILE_VERSION}, got {:?} version {version}",
                    header.format
                ),
            ));
        }
        let c = header.config;
        let defaults = FleetConfig::default();
        let sipp = (c.sipp_spacing_m, c.sipp_level_m, c.sipp_max_expansions);
        let (sipp_spacing_m, sipp_level_m, sipp_max_expansions) = match (version, sipp) {
            (2, _) => (
                defaults.sipp_spacing_m,
                defaults.sipp_level_m,
                defaults.sipp_max_expansions,
            ),
            (_, (Some(spacing), Some(level), Some(expansions))) => (spacing, level, expansions),
            _ => {
                return Err(format(
                    1,
                    &"the configuration lacks the search settings (sipp_spacing_m, sipp_level_m, sipp_max_expansions)",
                ));
            }
        };
        let config = FleetConfig {
            separation: Separation {
                horizontal_m: c.separation_h_m,
                vertical_m: c.separation_v_m,
            },
            rest: rest_from(&c.rest, 1)?,
            hold_s: c.hold_s,
            uav_radius_m: c.uav_radius_m,
            cruise_altitudes_m: c.cruise_altitudes_m,
            delay_step_s: c.delay_step_s,
            max_delay_s: c.max_delay_s,
            retime_factors: c.retime_factors,
            sipp_spacing_m,
            sipp_level_m,
            sipp_max_expansions,
        };
        let mut airspace = Airspace::new(grid, config)?;
        for (i, line) in lines.enumerate() {
            let number = i + 2;
            let line = line?;
            if line.trim().is_empty() {
                continue;
            }
            let record: ReservationRecord =
                serde_json::from_str(&line).map_err(|e| format(number, &e))?;
            let r = reservation(record, version, number).map_err(|e| match e {
                FleetError::Format { .. } => e,
                other => format(number, &other),
            })?;
            airspace.insert_unchecked(r)?;
        }
        Ok(airspace)
    }
}
