//! Geography at the edges (`docs/design.md`, decision 21): a geographic frame between WGS84
//! longitude, latitude, altitude and the local metres the planner works in ([`GeoFrame`]);
//! digital elevation models ([`Dem`]: single-band GeoTIFF in WGS84 or a UTM zone, SRTM `.hgt`
//! 1″ and 3″); and the ground and the height rules above it built into a voxel grid as blocked
//! cells ([`add_terrain`], [`AltitudeRules`]); and geographical zones (ED-269 or GeoJSON,
//! [`Zones`]) built in as blocked cells too ([`add_zones`]).
//!
//! Heights are in the frame's vertical datum: a DEM's heights (SRTM's are above the EGM96
//! geoid) are taken to be in the same datum as the frame's origin altitude; no geoid model is
//! applied.
//!
//! ```
//! use dastar_grid::geo::{Dem, DemCrs, GeoFrame, ground_z};
//!
//! // A flat 1 km DEM at 300 m in UTM zone 33 north, seen from a frame at 250 m.
//! let dem = Dem::from_heights(11, 11, vec![300.0; 121], DemCrs::Utm { zone: 33, north: true },
//!     [400_000.0, 5_800_500.0], [100.0, 100.0], true)?;
//! let lonlat = [13.539_458_6, 52.341_266_3]; // (400 500, 5 800 000) m in UTM 33N
//! let frame = GeoFrame::new(lonlat[0], lonlat[1], 250.0)?;
//! approx::assert_relative_eq!(ground_z(&frame, &dem, 10.0, -20.0)?, 50.0, epsilon = 1e-4);
//! # Ok::<(), dastar_grid::geo::GeoError>(())
//! ```

mod dem;
mod error;
mod frame;
mod geotiff;
mod hgt;
mod terrain;
#[cfg(test)]
mod tests;
mod zones;

pub use dem::{Dem, DemCrs, DemOptions, MAX_DEM_PIXELS};
pub use error::{GeoError, Result};
pub use frame::{GeoFrame, VerticalDatum};
pub use geotiff::read_geotiff;
pub use hgt::read_hgt;
pub use terrain::{AltitudeRules, TerrainReport, add_terrain, ground_z};
pub use zones::{
    ConditionalCells, DEFAULT_CONDITIONAL_WEIGHT, Limit, MAX_ZONE_FILE_BYTES, MAX_ZONE_VERTICES,
    Restriction, Shape, VerticalReference, Volume, Zone, ZoneOptions, Zones, ZonesReport,
    add_zones, conditional_cells, parse_datetime,
};
