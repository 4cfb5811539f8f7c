//! Many drones, one sky: timed flights, their conflicts, and an airspace that accepts flights
//! first come, first served with a proof of separation (`docs/design.md`, decision 20).
//!
//! - [`Flight`]: a certified reference (a speed profile along a certified curve), a departure
//!   time and the UAV radius; its position is known at every absolute time, at rest at its start
//!   before departure and at its goal after arrival ([`Rest`]: on a pad or hovering, for
//!   [`FleetConfig::hold_s`]).
//! - [`Separation`]: a cylinder between vehicle centres, 10 m horizontally and 5 m vertically
//!   by default.
//! - [`conflicts`]: every interval in which two flights break the separation, with the closest
//!   approach. Exact: flights are stored as tracks linear in time, on which the horizontal
//!   distance is a quadratic and the vertical one linear between sample times, so the conflict
//!   set is solved for, not sampled; the minima are enlarged by each flight's bound on the
//!   distance between its track and its true reference ([`Flight::deviation_m`]), which makes
//!   an empty answer a proof for the references too.
//! - [`Airspace`]: [`request`](Airspace::request) an [`Intent`] and get a [`Reservation`] or a
//!   [`Refusal`] saying why. A spatio-temporal index (4D chunk boxes hashed by time bucket and
//!   horizontal cell) keeps each check to the flights nearby.
//! - [`simulate`]: flies every reservation with the quadrotor model and the trajectory follower
//!   and measures the flown separations.
//!
//! # Routes
//!
//! A route climbs vertically from the start to a cruise altitude above every obstacle, flies
//! straight, and descends onto the goal; the speed profile comes to rest at both corners. The
//! cruise altitude is chosen by heading (as many sectors of the compass as altitudes), and the
//! other altitudes are the alternative routes of an intent whose first route has no free slot.
//! The path generator ([`crate::pipeline::Pipeline::run`]) takes 0.1–1.5 s per street-level
//! path across the 2 km city (five measured by `examples/fleet_study.rs`, three of them ending
//! on straight legs that stop at every corner), which a thousand flights in a minute cannot
//! afford, while straight legs above the roofs are certified with one sweep and profiled in
//! closed form.
//!
//! A slot re-timed over stretches keeps the route and the departure and flies at
//! [`SLOW_FRACTION`] of `v_max` over arc-length stretches before its conflicts, time-optimal
//! within the limits elsewhere ([`Reservation::slowed_m`]). A slot re-timed uniformly flies the
//! whole route slower ([`Flight::retimed`]): every limit still holds, and the track and its
//! deviation bound scale with it.
//!
//! When no cruise altitude has a free slot, a route is searched in space and time around the
//! accepted flights ([`Routing::SafeInterval`]): safe-interval planning (SIPP) over a coarse
//! lattice laid along the intent's heading, [`FleetConfig::sipp_spacing_m`] by
//! [`FleetConfig::sipp_level_m`], whose vertices have safe intervals solved exactly against
//! the flights the index finds nearby (minima widened by [`SIPP_MARGIN_M`]), and whose moves
//! are straight legs certified against the obstacles and flown from rest to rest, hovering at a
//! vertex in between where that waits out a conflict. The path is a candidate only: as every
//! other slot, it is accepted when the exact solver finds no conflict with any accepted flight.
//!
//! ```
//! use dastar::fleet::{Airspace, FleetConfig, Intent};
//! use dastar::prelude::*;
//!
//! let grid = Scene::city(&CityConfig { size_m: [600.0, 600.0, 80.0], max_height_m: 40.0, ..CityConfig::default() }, 1)?
//!     .voxelize(1.0)?;
//! let mut sky = Airspace::new(&grid, FleetConfig::default())?;
//! // Two flights along the same street, one second apart.
//! let a = sky.request(&Intent::new(1, Point3::new(5.0, 5.0, 2.0), Point3::new(595.0, 5.0, 2.0), 0.0))?;
//! let b = sky.request(&Intent::new(2, Point3::new(5.0, 8.0, 2.0), Point3::new(595.0, 8.0, 2.0), 1.0))?;
//! assert_eq!(a.delay_s, 0.0);
//! assert!(b.delay_s > 0.0 || b.retime() != "none" || b.altitude_m != a.altitude_m);
//! assert!(dastar::fleet::conflicts(&a.flight, &b.flight, &sky.config().separation).is_empty());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod airspace;
mod config;
mod conflict;
mod error;
mod flight;
mod index;
mod output;
mod retime;
mod route;
mod scenario;
mod simulate;
mod sipp;
mod store;

pub use airspace::{Airspace, End, Intent, Refusal, Reservation, Routing};
pub use config::{FleetConfig, MAX_DELAY_STEPS};
pub use conflict::{ClosestApproach, ConflictInterval, ConflictKind, conflicts, first_conflict};
pub use error::{FleetError, Result};
pub use flight::{Flight, Rest, Separation, TRACK_TOLERANCE_M};
pub use index::CHUNK_S;
pub use output::{TOPIC_FLEET, plot_top_view, write_mcap};
pub use retime::{MAX_RETIME_STEPS, SLOW_FRACTION};
pub use scenario::{RandomIntents, random_intents};
pub use simulate::{FLOWN_TOLERANCE_M, FleetFlight, FlownApproach, simulate};
pub use sipp::{MAX_SIPP_LEVELS, SIPP_MARGIN_M};
pub use store::{FILE_FORMAT, FILE_VERSION};

#[cfg(test)]
mod tests;
