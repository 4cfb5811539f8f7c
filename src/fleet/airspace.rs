//! [`Airspace`]: accepts flights first come, first served, each with a proof of separation.

use std::collections::HashMap;

use dastar_grid::{ObstacleWorld, VoxelGrid};
use dastar_nurbs::SpeedLimits;
use nalgebra::Point3;
use rayon::prelude::*;

use super::config::FleetConfig;
use super::conflict::{ConflictInterval, ConflictKind, conflicts, first_conflict};
use super::error::{FleetError, Result, finite, finite_point};
use super::flight::{Flight, Separation};
use super::index::{Box4, SpaceTimeIndex};
use super::retime::{
    MAX_RETIME_STEPS, SLOW_FRACTION, arc_length_at, slow_before, slowed_legs_trajectory,
};
use super::route::{Route, altitude_order, certified_route, cruise_legs};
use super::sipp::{self, SippRequest, hovering_legs_trajectory};

/// A request for a flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Intent {
    /// The flight's id, unique in the airspace.
    pub id: u64,
    /// Where it starts (a pad or a hover point), m.
    pub start: Point3<f64>,
    /// Where it ends, m.
    pub goal: Point3<f64>,
    /// The earliest departure, s (absolute).
    pub earliest_departure_s: f64,
    /// The latest arrival, s (absolute); `None`: departure at most
    /// [`FleetConfig::max_delay_s`] after the earliest.
    pub latest_arrival_s: Option<f64>,
    /// The vehicle's speed and acceleration limits.
    pub limits: SpeedLimits,
    /// Carried into the reservation and the airspace file. Requests are served in the order
    /// they arrive, whatever their priority (`docs/design.md`, decision 20).
    pub priority: i32,
}

impl Intent {
    /// An intent with the default limits ([`SpeedLimits::default`]), no latest arrival and
    /// priority 0.
    pub fn new(id: u64, start: Point3<f64>, goal: Point3<f64>, earliest_departure_s: f64) -> Self {
        Self {
            id,
            start,
            goal,
            earliest_departure_s,
            latest_arrival_s: None,
            limits: SpeedLimits::default(),
            priority: 0,
        }
    }
}

/// How a reservation's route was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Routing {
    /// Climb from the start to the cruise altitude [`Reservation::altitude_m`], fly straight,
    /// descend onto the goal.
    Cruise,
    /// The safe-interval search over a lattice around the reserved flights, the last
    /// fallback of [`Airspace::request`]: straight legs flown from rest to rest, with hovers
    /// ([`Reservation::hover_s`]) between them.
    SafeInterval,
}

impl Routing {
    /// `"cruise"` or `"sipp"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Cruise => "cruise",
            Self::SafeInterval => "sipp",
        }
    }
}

/// An accepted flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Reservation {
    /// The intent's id.
    pub id: u64,
    /// The intent's priority.
    pub priority: i32,
    /// The timed flight.
    pub flight: Flight,
    /// The legs it flies: start, corners, goal.
    pub route: Vec<Point3<f64>>,
    /// Its cruise altitude, m (a searched route's highest point).
    pub altitude_m: f64,
    /// The limits its profile was computed under (before any re-timing).
    pub limits: SpeedLimits,
    /// Departure minus the earliest departure asked for, s.
    pub delay_s: f64,
    /// How many times slower than its time-optimal profile it flies uniformly (1: not).
    pub retime_factor: f64,
    /// The arc-length intervals (m from the start, sorted, disjoint) flown at
    /// [`SLOW_FRACTION`] of `v_max`, the rest of the profile time-optimal (empty: none).
    pub slowed_m: Vec<[f64; 2]>,
    /// How much longer it flies than the time-optimal profile of its route, s: 0 unless
    /// re-timed, uniformly or over stretches.
    pub added_time_s: f64,
    /// Length of its legs, m.
    pub length_m: f64,
    /// Length of the route it would have flown alone (the first route tried), m.
    pub solo_length_m: f64,
    /// Duration of that route alone, s.
    pub solo_duration_s: f64,
    /// Candidate slots tried before this one was free (0: accepted as asked).
    pub attempts: usize,
    /// How its route was found.
    pub routing: Routing,
    /// Empty, or one per vertex of [`route`](Self::route): how long it hovers there before
    /// flying the next leg, s (0 at the start, whose wait is the delay, and at the goal). Only
    /// a searched route ([`Routing::SafeInterval`]) hovers.
    pub hover_s: Vec<f64>,
}

impl Reservation {
    /// Departure time, s.
    pub fn departure_s(&self) -> f64 {
        self.flight.departure_s()
    }

    /// Arrival time, s.
    pub fn arrival_s(&self) -> f64 {
        self.flight.arrival_s()
    }

    /// How it was re-timed: `"none"`, `"stretch"` (slower over [`slowed_m`](Self::slowed_m)
    /// only) or `"uniform"` (the whole flight [`retime_factor`](Self::retime_factor) slower).
    pub fn retime(&self) -> &'static str {
        if !self.slowed_m.is_empty() {
            "stretch"
        } else if self.retime_factor > 1.0 {
            "uniform"
        } else {
            "none"
        }
    }
}

/// Which end of an intent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum End {
    /// The start.
    Start,
    /// The goal.
    Goal,
}

/// Why an intent was not accepted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Refusal {
    /// Every slot tried (delays, re-timings and routes) conflicts with an accepted flight, or
    /// arrives after the latest arrival, and the search around the accepted flights found no
    /// route within its budget (or its route failed the exact check).
    #[error(
        "flight {id}: no conflict-free slot before {latest_arrival_s} s ({attempts} tried; blocked by {blocking:?})"
    )]
    NoSlot {
        /// The intent's id.
        id: u64,
        /// The latest arrival allowed, s: the intent's, or without one the latest departure
        /// tried plus the duration of the first route.
        latest_arrival_s: f64,
        /// Slots tried.
        attempts: usize,
        /// Ids of the accepted flights that blocked the slots tried (first conflicts), sorted.
        blocking: Vec<u64>,
    },
    /// Every slot tried met another flight's landing pad at this intent's start or goal.
    #[error("flight {id}: the {end:?} is taken by the pad of flight {by} throughout the window")]
    PadOccupied {
        /// The intent's id.
        id: u64,
        /// Which end.
        end: End,
        /// The flight whose pad it is.
        by: u64,
    },
    /// No route between start and goal keeps the UAV radius from the obstacles.
    #[error("flight {id}: no route: {reason}")]
    NoRoute {
        /// The intent's id.
        id: u64,
        /// Why.
        reason: String,
    },
    /// The intent is malformed (a point outside the map or in an obstacle, NaN, a duplicate
    /// id, bad limits).
    #[error("flight {id}: {source}")]
    Invalid {
        /// The intent's id.
        id: u64,
        /// What is wrong.
        source: FleetError,
    },
}

impl Refusal {
    /// A short name of the reason: `"no_slot"`, `"pad_occupied"`, `"no_route"` or `"invalid"`.
    pub fn reason(&self) -> &'static str {
        match self {
            Self::NoSlot { .. } => "no_slot",
            Self::PadOccupied { .. } => "pad_occupied",
            Self::NoRoute { .. } => "no_route",
            Self::Invalid { .. } => "invalid",
        }
    }
}

/// An intent's candidate routes, planned without looking at other flights.
pub(crate) struct Planned {
    routes: Vec<Route>,
}

/// The shared sky over one map: accepted reservations and the index that checks new ones.
///
/// ```
/// use dastar::fleet::{Airspace, FleetConfig, Intent};
/// use dastar::prelude::*;
///
/// let scene = Scene::new(
///     Aabb { min: Point3::origin(), max: Point3::new(400.0, 400.0, 60.0) },
///     vec![Aabb { min: Point3::new(150.0, 150.0, 0.0), max: Point3::new(250.0, 250.0, 30.0) }],
/// )?;
/// let grid = scene.voxelize(1.0)?;
/// let mut sky = Airspace::new(&grid, FleetConfig::default())?;
/// let a = sky.request(&Intent::new(1, Point3::new(20.0, 200.0, 2.0), Point3::new(380.0, 200.0, 2.0), 0.0))?;
/// // The same route at the same time: delayed, re-timed or sent to another altitude.
/// let b = sky.request(&Intent::new(2, Point3::new(20.0, 205.0, 2.0), Point3::new(380.0, 205.0, 2.0), 0.0))?;
/// assert!(dastar::fleet::conflicts(&a.flight, &b.flight, &sky.config().separation).is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct Airspace {
    config: FleetConfig,
    world: ObstacleWorld,
    bounds: (Point3<f64>, Point3<f64>),
    altitudes: Vec<f64>,
    /// Reservations in acceptance order; a cancelled one leaves `None`.
    slots: Vec<Option<Reservation>>,
    by_id: HashMap<u64, u32>,
    index: SpaceTimeIndex,
    /// Scratch list of broad-phase candidates.
    candidates: Vec<u32>,
}

impl Airspace {
    /// An empty airspace over `grid` (raw occupancy, no safety zone): routes are certified
    /// against its occupied cells merged into boxes ([`ObstacleWorld::from_grid`]).
    ///
    /// # Errors
    /// As [`FleetConfig::validate`]; [`FleetError::Invalid`] (`cruise_altitudes_m`) for a given
    /// altitude closer than the UAV radius to the map's floor or top or outside them, or when no
    /// cruise altitude fits above the obstacles and below the map's top; (`sipp_level_m`,
    /// `sipp_spacing_m`) for a search lattice of more than [`MAX_SIPP_LEVELS`] levels or a
    /// million columns across the map.
    ///
    /// [`MAX_SIPP_LEVELS`]: super::MAX_SIPP_LEVELS
    pub fn new(grid: &VoxelGrid, config: FleetConfig) -> Result<Self> {
        config.validate()?;
        let world = ObstacleWorld::from_grid(grid)?;
        let bounds = (grid.origin(), grid.max_corner());
        let altitudes = if config.cruise_altitudes_m.is_empty() {
            auto_altitudes(&world, bounds, &config)
        } else {
            config.cruise_altitudes_m.clone()
        };
        let (floor, ceiling) = (
            bounds.0.z + config.uav_radius_m,
            bounds.1.z - config.uav_radius_m,
        );
        if let Some(h) = altitudes.iter().find(|h| !(floor..=ceiling).contains(*h)) {
            return Err(FleetError::Invalid {
                field: "cruise_altitudes_m",
                reason: format!(
                    "{h} m is outside the map's heights less the UAV radius, [{floor}, {ceiling}] m"
                ),
            });
        }
        if altitudes.is_empty() {
            return Err(FleetError::Invalid {
                field: "cruise_altitudes_m",
                reason: format!(
                    "no cruise altitude fits between the obstacles' top and the map's top {} m",
                    bounds.1.z
                ),
            });
        }
        // Every intent's search lattice fits these bounds.
        sipp::check_levels(config.sipp_level_m, bounds.1.z - bounds.0.z)?;
        sipp::check_spacing(
            config.sipp_spacing_m,
            (bounds.1.x - bounds.0.x).max(bounds.1.y - bounds.0.y),
        )?;
        Ok(Self {
            config,
            world,
            bounds,
            altitudes,
            slots: Vec::new(),
            by_id: HashMap::new(),
            index: SpaceTimeIndex::default(),
            candidates: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &FleetConfig {
        &self.config
    }

    /// The cruise altitudes routes use, m (given, or chosen by [`Airspace::new`]).
    pub fn cruise_altitudes_m(&self) -> &[f64] {
        &self.altitudes
    }

    /// The map's bounds: its minimum and maximum corners, m.
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        self.bounds
    }

    /// The obstacles routes are certified against.
    pub fn world(&self) -> &ObstacleWorld {
        &self.world
    }

    /// The accepted reservations, in acceptance order.
    pub fn reservations(&self) -> impl Iterator<Item = &Reservation> {
        self.slots.iter().flatten()
    }

    /// How many reservations are held.
    pub fn len(&self) -> usize {
        self.by_id.len()
    }

    /// Whether no reservation is held.
    pub fn is_empty(&self) -> bool {
        self.by_id.is_empty()
    }

    /// The reservation with this id.
    pub fn get(&self, id: u64) -> Option<&Reservation> {
        self.by_id
            .get(&id)
            .and_then(|&s| self.slots[s as usize].as_ref())
    }

    /// Plans the intent's routes, then accepts the first conflict-free slot: as asked; then
    /// departures delayed by [`FleetConfig::delay_step_s`] steps; then the route from the
    /// earliest departure flown at [`SLOW_FRACTION`] of `v_max` over stretches before its
    /// conflicts, time-optimal elsewhere (up to [`MAX_RETIME_STEPS`] conflicts); then the route
    /// flown uniformly slower by each of [`FleetConfig::retime_factors`]; then the other cruise
    /// altitudes, each as asked and delayed; last, a route searched in space and time around
    /// the accepted flights (safe-interval planning over a lattice, at most
    /// [`FleetConfig::sipp_max_expansions`] steps; [`Routing::SafeInterval`]), departing at
    /// most [`FleetConfig::max_delay_s`] late and arriving by the latest arrival the refusal
    /// would name. A slot must arrive by the latest arrival. Every accepted reservation, a
    /// searched one included, is conflict-free against every earlier one ([`conflicts`] is
    /// empty for each pair, checked before it is accepted).
    ///
    /// # Errors
    /// A [`Refusal`] saying why.
    pub fn request(&mut self, intent: &Intent) -> Result<Reservation, Refusal> {
        let planned = self.plan(intent)?;
        self.resolve(intent, &planned)
    }

    /// [`request`](Self::request) for every intent in order: the routes are planned in
    /// parallel (rayon), the slots resolved one after another in input order, so the answers
    /// equal one-by-one calls bit for bit.
    pub fn request_many(&mut self, intents: &[Intent]) -> Vec<Result<Reservation, Refusal>> {
        let planned: Vec<Result<Planned, Refusal>> =
            intents.par_iter().map(|intent| self.plan(intent)).collect();
        intents
            .iter()
            .zip(planned)
            .map(|(intent, planned)| self.resolve(intent, &planned?))
            .collect()
    }

    /// The flight the intent would fly as asked: its first route, departing at the earliest
    /// departure, checked against nothing (the solo plan that delays and extra distance are
    /// measured against).
    ///
    /// # Errors
    /// A [`Refusal`] for an invalid intent or when it has no route.
    pub fn as_asked(&self, intent: &Intent) -> Result<Flight, Refusal> {
        let planned = self.plan(intent)?;
        let cfg = &self.config;
        Flight::from_trajectory(
            &planned.routes[0].trajectory,
            intent.earliest_departure_s,
            cfg.uav_radius_m,
            cfg.rest,
            cfg.hold_s,
        )
        .map_err(|source| Refusal::Invalid {
            id: intent.id,
            source,
        })
    }

    /// Removes the reservation with this id and returns it.
    ///
    /// # Errors
    /// [`FleetError::UnknownId`].
    pub fn cancel(&mut self, id: u64) -> Result<Reservation> {
        let slot = self.by_id.remove(&id).ok_or(FleetError::UnknownId { id })?;
        let reservation = self.slots[slot as usize]
            .take()
            .ok_or(FleetError::UnknownId { id })?;
        self.index.remove(slot, &reservation.flight);
        Ok(reservation)
    }

    /// Every accepted flight `flight` conflicts with, by id in acceptance order, with the
    /// conflict intervals.
    pub fn conflicts_of(&self, flight: &Flight) -> Vec<(u64, Vec<ConflictInterval>)> {
        let mut candidates = Vec::new();
        let sep = self.config.separation;
        self.index.candidates(
            flight,
            grown(sep.horizontal_m + flight.deviation_m()),
            grown(sep.vertical_m + flight.deviation_m()),
            &mut candidates,
        );
        candidates
            .iter()
            .filter_map(|&s| self.slots[s as usize].as_ref())
            .filter_map(|r| {
                let c = conflicts(flight, &r.flight, &sep);
                (!c.is_empty()).then_some((r.id, c))
            })
            .collect()
    }

    /// The accepted flights the broad phase finds within `sep` of `flight` (enlarged by the
    /// deviation bounds), in acceptance order; `scratch` holds their slots.
    pub(crate) fn near<'s>(
        &'s self,
        flight: &Flight,
        sep: &Separation,
        scratch: &'s mut Vec<u32>,
    ) -> impl Iterator<Item = &'s Reservation> + 's {
        self.index.candidates(
            flight,
            grown(sep.horizontal_m + flight.deviation_m()),
            grown(sep.vertical_m + flight.deviation_m()),
            scratch,
        );
        scratch
            .iter()
            .filter_map(|&s| self.slots[s as usize].as_ref())
    }

    /// The accepted flights the broad phase finds within `sep` of a vehicle hovering at `p`
    /// from `from_s` to `to_s`, in acceptance order; `scratch` holds their slots.
    pub(crate) fn near_hover<'s>(
        &'s self,
        p: &Point3<f64>,
        (from_s, to_s): (f64, f64),
        sep: &Separation,
        scratch: &'s mut Vec<u32>,
    ) -> impl Iterator<Item = &'s Reservation> + 's {
        let (h, v) = (grown(sep.horizontal_m), grown(sep.vertical_m));
        let query = Box4 {
            min: [p.x - h, p.y - h, p.z - v, from_s],
            max: [p.x + h, p.y + h, p.z + v, to_s],
        };
        self.index.candidates_in(&query, scratch);
        scratch
            .iter()
            .filter_map(|&s| self.slots[s as usize].as_ref())
    }

    /// The first accepted flight `flight` conflicts with, and the conflict.
    pub fn first_conflict_of(&mut self, flight: &Flight) -> Option<(u64, ConflictInterval)> {
        let sep = self.config.separation;
        self.index.candidates(
            flight,
            grown(sep.horizontal_m + flight.deviation_m()),
            grown(sep.vertical_m + flight.deviation_m()),
            &mut self.candidates,
        );
        self.candidates.iter().find_map(|&s| {
            let r = self.slots[s as usize].as_ref()?;
            first_conflict(flight, &r.flight, &sep).map(|c| (r.id, c))
        })
    }

    /// Adds a reservation without checking it (loading a file that was checked when written).
    pub(crate) fn insert_unchecked(&mut self, reservation: Reservation) -> Result<()> {
        if self.by_id.contains_key(&reservation.id) {
            return Err(FleetError::DuplicateId { id: reservation.id });
        }
        let slot = u32::try_from(self.slots.len()).map_err(|_| FleetError::Invalid {
            field: "reservations",
            reason: "more than 2³² reservations".to_owned(),
        })?;
        self.index.insert(slot, &reservation.flight);
        self.by_id.insert(reservation.id, slot);
        self.slots.push(Some(reservation));
        Ok(())
    }

    /// Checks the intent and plans its candidate routes (no other flight involved).
    fn plan(&self, intent: &Intent) -> Result<Planned, Refusal> {
        let id = intent.id;
        let invalid = |source: FleetError| Refusal::Invalid { id, source };
        self.check_intent(intent).map_err(invalid)?;
        let radius = self.config.uav_radius_m;
        let mut routes = Vec::new();
        for i in altitude_order(&self.altitudes, intent.start, intent.goal) {
            let h = self.altitudes[i];
            let legs = cruise_legs(intent.start, intent.goal, h);
            if let Some(route) =
                certified_route(&self.world, legs, h, radius, &intent.limits).map_err(invalid)?
            {
                routes.push(route);
            }
        }
        if routes.is_empty() {
            return Err(Refusal::NoRoute {
                id,
                reason: format!(
                    "no cruise altitude of {:?} m gives legs that keep {radius} m from the obstacles",
                    self.altitudes
                ),
            });
        }
        Ok(Planned { routes })
    }

    fn check_intent(&self, intent: &Intent) -> Result<()> {
        finite_point("start", &intent.start)?;
        finite_point("goal", &intent.goal)?;
        finite("earliest_departure_s", intent.earliest_departure_s)?;
        if let Some(t) = intent.latest_arrival_s {
            finite("latest_arrival_s", t)?;
            if t <= intent.earliest_departure_s {
                return Err(FleetError::Invalid {
                    field: "latest_arrival_s",
                    reason: format!(
                        "{t} s is not after the earliest departure {} s",
                        intent.earliest_departure_s
                    ),
                });
            }
        }
        intent.limits.validate()?;
        let (lo, hi) = self.bounds;
        let radius = self.config.uav_radius_m;
        for (name, p) in [("start", intent.start), ("goal", intent.goal)] {
            if (0..3).any(|k| p[k] < lo[k] || p[k] > hi[k]) {
                return Err(FleetError::OutsideMap { name, point: p });
            }
            if let Some((d, _)) = self.world.distance_to_nearest(&p)
                && d < radius
            {
                return Err(FleetError::Occupied {
                    name,
                    point: p,
                    clearance_m: d,
                    radius_m: radius,
                });
            }
        }
        if (intent.goal - intent.start).norm() == 0.0 {
            return Err(FleetError::Invalid {
                field: "goal",
                reason: "equals the start".to_owned(),
            });
        }
        Ok(())
    }

    /// Tries the slots in order and files the first free one.
    fn resolve(&mut self, intent: &Intent, planned: &Planned) -> Result<Reservation, Refusal> {
        let id = intent.id;
        if self.by_id.contains_key(&id) {
            return Err(Refusal::Invalid {
                id,
                source: FleetError::DuplicateId { id },
            });
        }
        let cfg = &self.config;
        let earliest = intent.earliest_departure_s;
        let latest_departure = earliest + cfg.max_delay_s;
        let latest_arrival = intent.latest_arrival_s.unwrap_or(f64::INFINITY);
        let solo = &planned.routes[0];
        let (solo_length, solo_duration) = (solo.length_m, solo.trajectory.duration_s());
        // The configuration bounds the count (`MAX_DELAY_STEPS`).
        let steps = (cfg.max_delay_s / cfg.delay_step_s).floor() as usize;
        let delays: Vec<f64> = (0..=steps).map(|k| k as f64 * cfg.delay_step_s).collect();
        // In the order of the documentation.
        let mut slots: Vec<Slot> = delays.iter().map(|&d| Slot::Shift(0, d, 1.0)).collect();
        slots.push(Slot::Stretch);
        slots.extend(cfg.retime_factors.iter().map(|&k| Slot::Shift(0, 0.0, k)));
        for r in 1..planned.routes.len() {
            slots.extend(delays.iter().map(|&d| Slot::Shift(r, d, 1.0)));
        }
        let (rest, hold, radius) = (cfg.rest, cfg.hold_s, cfg.uav_radius_m);
        let invalid = |source: FleetError| Refusal::Invalid { id, source };
        let mut base: Vec<Option<Flight>> = vec![None; planned.routes.len()];
        let mut tally = Tally::default();
        // The conflict of the first route as asked, where the stretch re-timing starts.
        let mut as_asked: Option<ConflictInterval> = None;
        for slot in slots {
            let (r, delay, factor, slowed, flight) = match slot {
                Slot::Shift(r, delay, factor) => {
                    let route = &planned.routes[r];
                    let departure = earliest + delay;
                    if departure + route.trajectory.duration_s() * factor > latest_arrival {
                        continue;
                    }
                    if base[r].is_none() {
                        base[r] = Some(
                            Flight::from_trajectory(&route.trajectory, 0.0, radius, rest, hold)
                                .map_err(invalid)?,
                        );
                    }
                    let Some(template) = base[r].as_ref() else {
                        continue;
                    };
                    let flight = template.retimed(departure, factor).map_err(invalid)?;
                    if let Some((other, c)) = self.first_conflict_of(&flight) {
                        tally.note(other, &c, intent);
                        if (r, delay, factor) == (0, 0.0, 1.0) {
                            as_asked = Some(c);
                        }
                        continue;
                    }
                    (r, delay, factor, Vec::new(), flight)
                }
                Slot::Stretch => {
                    let Some(c) = as_asked else { continue };
                    let found = self
                        .slow_stretches(intent, &planned.routes[0], c, latest_arrival, &mut tally)
                        .map_err(invalid)?;
                    let Some((slowed, flight)) = found else {
                        continue;
                    };
                    (0, 0.0, 1.0, slowed, flight)
                }
            };
            let route = &planned.routes[r];
            let reservation = Reservation {
                id,
                priority: intent.priority,
                added_time_s: if slowed.is_empty() && factor <= 1.0 {
                    0.0
                } else {
                    flight.duration_s() - route.trajectory.duration_s()
                },
                flight,
                route: route.vertices.clone(),
                altitude_m: route.altitude_m,
                limits: intent.limits,
                delay_s: delay,
                retime_factor: factor,
                slowed_m: slowed,
                length_m: route.length_m,
                solo_length_m: solo_length,
                solo_duration_s: solo_duration,
                attempts: tally.attempts,
                routing: Routing::Cruise,
                hover_s: Vec::new(),
            };
            self.insert_unchecked(reservation.clone())
                .map_err(invalid)?;
            return Ok(reservation);
        }
        let latest_arrival = latest_arrival.min(latest_departure + solo_duration);
        let window = (latest_departure, latest_arrival);
        match self.searched_slot(intent, window, (solo_length, solo_duration), &mut tally) {
            Ok(Some(reservation)) => Ok(reservation),
            Ok(None) => Err(tally.refusal(id, latest_arrival)),
            Err(source) => Err(invalid(source)),
        }
    }

    /// The safe-interval search's route departing by `latest_departure_s` and arriving by
    /// `latest_arrival_s`, filed and returned if the search finds one and the route is
    /// certified against the obstacles and conflict-free by the exact solver against every
    /// accepted flight; `None` otherwise (a conflict found is noted).
    fn searched_slot(
        &mut self,
        intent: &Intent,
        (latest_departure_s, latest_arrival_s): (f64, f64),
        (solo_length_m, solo_duration_s): (f64, f64),
        tally: &mut Tally,
    ) -> Result<Option<Reservation>> {
        let request = SippRequest {
            start: intent.start,
            goal: intent.goal,
            limits: intent.limits,
            earliest_departure_s: intent.earliest_departure_s,
            latest_departure_s,
            latest_arrival_s,
        };
        let (found, _) = sipp::search(self, &request)?;
        let Some(path) = found else {
            return Ok(None);
        };
        let cfg = &self.config;
        if !self
            .world
            .certify(&path.vertices, cfg.uav_radius_m)?
            .is_clear()
        {
            return Ok(None);
        }
        let trajectory = hovering_legs_trajectory(&path.vertices, &intent.limits, &path.hover_s);
        let flight = Flight::from_trajectory(
            &trajectory,
            path.departure_s,
            cfg.uav_radius_m,
            cfg.rest,
            cfg.hold_s,
        )?;
        if flight.departure_s() > request.latest_departure_s
            || flight.arrival_s() > request.latest_arrival_s
        {
            return Ok(None);
        }
        // The lattice is a heuristic; this is the proof.
        if let Some((other, c)) = self.first_conflict_of(&flight) {
            tally.note(other, &c, intent);
            return Ok(None);
        }
        let hovered: f64 = path.hover_s.iter().sum();
        let reservation = Reservation {
            id: intent.id,
            priority: intent.priority,
            altitude_m: path
                .vertices
                .iter()
                .map(|p| p.z)
                .fold(f64::NEG_INFINITY, f64::max),
            limits: intent.limits,
            delay_s: flight.departure_s() - intent.earliest_departure_s,
            retime_factor: 1.0,
            slowed_m: Vec::new(),
            added_time_s: hovered,
            length_m: path.vertices.windows(2).map(|w| (w[1] - w[0]).norm()).sum(),
            solo_length_m,
            solo_duration_s,
            attempts: tally.attempts,
            routing: Routing::SafeInterval,
            hover_s: path.hover_s,
            route: path.vertices,
            flight,
        };
        self.insert_unchecked(reservation.clone())?;
        Ok(Some(reservation))
    }

    /// The route flown from the earliest departure, slower over stretches before each conflict
    /// met (starting from `first`, the conflict as asked), up to [`MAX_RETIME_STEPS`] conflicts:
    /// the stretches and the conflict-free flight, or `None` when a pad is in the way, the
    /// arrival would be late or the budget runs out.
    fn slow_stretches(
        &mut self,
        intent: &Intent,
        route: &Route,
        first: ConflictInterval,
        latest_arrival: f64,
        tally: &mut Tally,
    ) -> Result<Option<(Vec<[f64; 2]>, Flight)>> {
        let cfg = &self.config;
        let (rest, hold, radius) = (cfg.rest, cfg.hold_s, cfg.uav_radius_m);
        let departure = intent.earliest_departure_s;
        let v_max = intent.limits.v_max_mps;
        let mut slowed: Vec<[f64; 2]> = Vec::new();
        let mut conflict = first;
        let mut trajectory = route.trajectory.clone();
        for _ in 0..MAX_RETIME_STEPS {
            if conflict.kind == ConflictKind::Pad || conflict.end_s <= departure {
                return Ok(None);
            }
            // Half speed over `τ·v_max` metres gains about `τ` seconds (`SLOW_FRACTION` = ½).
            let gain_s = (conflict.end_s - conflict.start_s).max(0.5);
            let per_metre = (1.0 / SLOW_FRACTION - 1.0) / v_max;
            let end_m = arc_length_at(&trajectory, conflict.start_s - departure);
            if !slow_before(&mut slowed, end_m, gain_s / per_metre, route.length_m) {
                return Ok(None);
            }
            trajectory = slowed_legs_trajectory(&route.vertices, &intent.limits, &slowed);
            if departure + trajectory.duration_s() > latest_arrival {
                return Ok(None);
            }
            let flight = Flight::from_trajectory(&trajectory, departure, radius, rest, hold)?;
            match self.first_conflict_of(&flight) {
                None => return Ok(Some((slowed, flight))),
                Some((other, c)) => {
                    tally.note(other, &c, intent);
                    conflict = c;
                }
            }
        }
        Ok(None)
    }
}

/// One candidate slot of an intent.
enum Slot {
    /// Route index, departure delay, uniform slow-down factor.
    Shift(usize, f64, f64),
    /// The first route from the earliest departure, slowed over stretches before conflicts.
    Stretch,
}

/// What the slots tried met.
#[derive(Default)]
struct Tally {
    attempts: usize,
    /// The flights that blocked them.
    blocking: Vec<u64>,
    /// Per end (start, goal): how many were blocked by a pad there, and whose.
    pad_blocks: [(usize, Option<u64>); 2],
}

impl Tally {
    /// The refusal once every slot is tried: the pad in the way of all of them, or no slot
    /// before `latest_arrival_s`.
    fn refusal(self, id: u64, latest_arrival_s: f64) -> Refusal {
        let Tally {
            attempts,
            mut blocking,
            pad_blocks,
        } = self;
        for (end, (count, by)) in pad_blocks.into_iter().enumerate() {
            if attempts > 0
                && count == attempts
                && let Some(by) = by
            {
                let end = if end == 0 { End::Start } else { End::Goal };
                return Refusal::PadOccupied { id, end, by };
            }
        }
        blocking.sort_unstable();
        blocking.dedup();
        Refusal::NoSlot {
            id,
            latest_arrival_s,
            attempts,
            blocking,
        }
    }

    fn note(&mut self, other: u64, c: &ConflictInterval, intent: &Intent) {
        self.attempts += 1;
        self.blocking.push(other);
        if c.kind == ConflictKind::Pad {
            let end = usize::from(
                (c.closest.a - intent.start).norm() > (c.closest.a - intent.goal).norm(),
            );
            self.pad_blocks[end].0 += 1;
            self.pad_blocks[end].1 = Some(other);
        }
    }
}

/// The broad phase's reach for a separation minimum: a little more, for rounding.
fn grown(m: f64) -> f64 {
    m * (1.0 + 1e-6) + 1e-6
}

/// Cruise altitudes from the obstacles' top plus the UAV radius and a metre, every vertical
/// minimum plus a metre, up to the map's top minus the radius.
fn auto_altitudes(
    world: &ObstacleWorld,
    bounds: (Point3<f64>, Point3<f64>),
    config: &FleetConfig,
) -> Vec<f64> {
    let top = world
        .boxes()
        .iter()
        .map(|b| b.max.z)
        .fold(bounds.0.z, f64::max);
    let radius = config.uav_radius_m;
    let step = config.separation.vertical_m + 1.0;
    let ceiling = bounds.1.z - radius;
    (0..)
        .map(|k| top + radius + 1.0 + k as f64 * step)
        .take_while(|&h| h <= ceiling)
        .take(64)
        .collect()
}
