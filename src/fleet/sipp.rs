//! Safe-interval path planning (SIPP): a route through space and time around the reserved
//! tubes, the last fallback of [`Airspace::request`](super::Airspace::request).
//!
//! The search walks a coarse lattice laid along the intent's heading ([`Lattice`]): columns
//! [`FleetConfig::sipp_spacing_m`](super::FleetConfig::sipp_spacing_m) apart, levels
//! [`FleetConfig::sipp_level_m`](super::FleetConfig::sipp_level_m) apart. Each vertex has safe
//! intervals: the maximal times during which a vehicle hovering there is separated from every
//! accepted flight, solved exactly by [`conflicts`] against the flights the spatio-temporal
//! index finds near it, with both minima widened by [`SIPP_MARGIN_M`]. A move is a straight
//! leg between two vertices, in one of the eight horizontal directions or vertical, `2^p`
//! steps long or ending in the goal's column, flown from rest to rest with the time-optimal
//! profile of the cruise routes (accelerate at `a_max`, coast at most at `v_max`, brake), so
//! every move's duration depends on its length alone. A move must keep the UAV radius from
//! the obstacles (the obstacle world's swept sphere) and be conflict-free as flown, checked
//! with the exact solver; a vehicle may hover at a vertex within its safe interval before
//! moving on.
//!
//! A weighted A* runs over (vertex, safe interval) states: earliest arrival plus twice the
//! rest-to-rest time of the straight distance to the goal, a bound that never overestimates
//! (a rest-to-rest time is subadditive in the length, so stopping more never helps); the
//! weight trades optimality for a search that dives: tens of steps instead of thousands round
//! the building of the tests. No key is earlier than the first time the goal can be landed on,
//! ties go to the state nearer the goal, and the first arrival at the goal found is taken, so a
//! goal taken for a while is waited out near it rather than after a search of everything that
//! could arrive sooner. On expansion, the sphere is swept once per doubling of each direction
//! ([`Lattice::clear_steps`]), so only moves clear of the obstacles are queued; their conflicts
//! are checked when they come first in the queue. The departure is at most the latest
//! departure, the arrival by the latest arrival, and the start's and goal's safe intervals
//! must hold the pad or hover hold before departure and after arrival. The search stops after
//! [`FleetConfig::sipp_max_expansions`](super::FleetConfig::sipp_max_expansions) states
//! expanded and moves evaluated.
//!
//! The path found is only a candidate: the airspace turns it into an ordinary flight and
//! accepts it only if the exact solver finds no conflict with any accepted flight.

mod lattice;
mod profile;
mod queue;
mod safe;

use std::cmp::Reverse;
use std::collections::hash_map::Entry;
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::rc::Rc;

use dastar_nurbs::SpeedLimits;
use nalgebra::Point3;

pub use lattice::MAX_SIPP_LEVELS;
use lattice::{DIRECTIONS, Lattice, MAX_POWER, Vertex};
pub(crate) use lattice::{check_levels, check_spacing};
pub(crate) use profile::{hovering_legs_trajectory, rest_to_rest_s};
use queue::{Item, Queued};

use super::airspace::Airspace;
use super::conflict::{ConflictInterval, first_conflict};
use super::error::Result;
use super::flight::{Flight, Rest, Separation};
use super::route::legs_trajectory;

/// How much both separation minima are widened while searching, m: more than the track
/// thinning and ramp sampling can move the final flight from the legs the search checked
/// (at most 2 × [`TRACK_TOLERANCE_M`](super::TRACK_TOLERANCE_M) + `a_max·Δt²/8`, 5 cm at the
/// defaults), so that the exact check of the final flight agrees with the search.
pub const SIPP_MARGIN_M: f64 = 0.1;

/// Departures tried per move into one safe interval: after a conflict, the next is later by
/// the conflict's duration (at least [`MIN_BUMP_S`]).
const MAX_BUMPS: usize = 8;

/// The weight on the heuristic in the queue's order (weighted A*).
const HEURISTIC_WEIGHT: f64 = 2.0;

/// Least step between two departures tried for one move, s.
const MIN_BUMP_S: f64 = 1.0;

/// What the search is asked.
#[derive(Clone, Debug)]
pub(crate) struct SippRequest {
    pub start: Point3<f64>,
    pub goal: Point3<f64>,
    pub limits: SpeedLimits,
    pub earliest_departure_s: f64,
    pub latest_departure_s: f64,
    pub latest_arrival_s: f64,
}

/// A path through space and time: the legs' ends, the hover at each before its next leg, and
/// the departure.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SippPath {
    pub vertices: Vec<Point3<f64>>,
    /// One per vertex; 0 at the start (its wait is the departure) and at the goal.
    pub hover_s: Vec<f64>,
    pub departure_s: f64,
}

/// One search state: a vertex reached within one of its safe intervals.
#[derive(Clone, Copy, Debug)]
struct State {
    at: Vertex,
    interval: u32,
    arrival_s: f64,
    /// The latest departure from here: the safe interval's end (at the start, at most the
    /// latest departure).
    leave_by_s: f64,
    parent: Option<usize>,
    /// When the move here left the parent.
    departed_parent_s: f64,
}

/// The search over one intent's lattice.
struct Search<'a> {
    sky: &'a Airspace,
    request: &'a SippRequest,
    lattice: Lattice,
    /// The airspace's minima widened by [`SIPP_MARGIN_M`].
    sep: Separation,
    radius_m: f64,
    hold_s: f64,
    /// The earliest arrival at the goal whose hold fits a safe interval there.
    goal_open_s: f64,
    /// The state of the earliest arrival at the goal found so far.
    reached_goal: Option<usize>,
    safe: HashMap<Vertex, Vec<[f64; 2]>>,
    /// Per move, its flight departing at 0; `None` when it touches an obstacle.
    legs: HashMap<(Vertex, Vertex), Option<Rc<Flight>>>,
    /// Per vertex and direction, the longest clear move of `2^p` steps (0: none).
    reach: HashMap<(Vertex, usize), i64>,
    states: Vec<State>,
    best: HashMap<(Vertex, u32), usize>,
    closed: HashSet<(Vertex, u32)>,
    queue: BinaryHeap<Reverse<Queued>>,
    tie: u64,
    scratch: Vec<u32>,
    aligned: Vec<i64>,
}

/// Searches a path from `request.start` to `request.goal` around the accepted flights of
/// `sky`: the path (`None` when there is none within the limits of the request or the search
/// budget) and the work spent (states expanded and moves evaluated).
///
/// # Errors
/// [`super::FleetError`] from the lattice (too many levels or columns), a leg's flight or the
/// obstacle world's sweep (non-finite input).
pub(crate) fn search(sky: &Airspace, request: &SippRequest) -> Result<(Option<SippPath>, usize)> {
    let cfg = sky.config();
    let budget = cfg.sipp_max_expansions;
    if budget == 0 {
        return Ok((None, 0));
    }
    let lattice = Lattice::new(
        request.start,
        request.goal,
        sky.bounds(),
        cfg.uav_radius_m,
        cfg.sipp_spacing_m,
        cfg.sipp_level_m,
    )?;
    let sep = Separation {
        horizontal_m: cfg.separation.horizontal_m + SIPP_MARGIN_M,
        vertical_m: cfg.separation.vertical_m + SIPP_MARGIN_M,
    };
    let mut s = Search {
        sky,
        request,
        lattice,
        sep,
        radius_m: cfg.uav_radius_m,
        hold_s: cfg.hold_s,
        goal_open_s: f64::INFINITY,
        reached_goal: None,
        safe: HashMap::new(),
        legs: HashMap::new(),
        reach: HashMap::new(),
        states: Vec::new(),
        best: HashMap::new(),
        closed: HashSet::new(),
        queue: BinaryHeap::new(),
        tie: 0,
        scratch: Vec::new(),
        aligned: Vec::new(),
    };
    if !s.goal_can_be_held()? {
        return Ok((None, 0));
    }
    let start = s.lattice.start();
    let intervals = s.safe_intervals(start)?.to_vec();
    for (idx, interval) in intervals.iter().enumerate() {
        let arrival = request.earliest_departure_s.max(interval[0] + s.hold_s);
        let leave_by = interval[1].min(request.latest_departure_s);
        if arrival <= leave_by {
            s.reach(State {
                at: start,
                interval: idx as u32,
                arrival_s: arrival,
                leave_by_s: leave_by,
                parent: None,
                departed_parent_s: arrival,
            });
        }
    }
    let goal = s.lattice.goal();
    let mut work = 0;
    while let Some(Reverse(q)) = s.queue.pop() {
        if work >= budget {
            return Ok((None, work));
        }
        match q.item {
            Item::Move { from, to, clear } => {
                work += 1;
                s.evaluate(from, to, clear)?;
                // The first arrival found is taken: the weighted order gave up optimality
                // already, and waiting for the goal's entry to come first would expand every
                // state keyed before it.
                if let Some(idx) = s.reached_goal {
                    return Ok((Some(s.path(idx)), work));
                }
            }
            Item::State(idx) => {
                let state = s.states[idx];
                let key = (state.at, state.interval);
                if s.best.get(&key) != Some(&idx) || !s.closed.insert(key) {
                    continue;
                }
                work += 1;
                if state.at == goal {
                    return Ok((Some(s.path(idx)), work));
                }
                s.expand(idx)?;
            }
        }
    }
    Ok((None, work))
}

impl Search<'_> {
    fn heuristic_s(&self, v: Vertex) -> f64 {
        rest_to_rest_s(
            (self.lattice.point(v) - self.request.goal).norm(),
            &self.request.limits,
        )
    }

    /// The times a vehicle could be at `v` and still make the latest arrival.
    fn horizon(&self, v: Vertex) -> (f64, f64) {
        let r = self.request;
        let p = self.lattice.point(v);
        if v == self.lattice.start() {
            return (r.earliest_departure_s - self.hold_s, r.latest_departure_s);
        }
        let from_start = rest_to_rest_s((p - r.start).norm(), &r.limits);
        let lo = r.earliest_departure_s + from_start;
        if v == self.lattice.goal() {
            return (lo, r.latest_arrival_s + self.hold_s);
        }
        (lo, r.latest_arrival_s - self.heuristic_s(v))
    }

    /// The safe intervals of `v` within its horizon, sorted and disjoint.
    fn safe_intervals(&mut self, v: Vertex) -> Result<&[[f64; 2]]> {
        if !self.safe.contains_key(&v) {
            let p = self.lattice.point(v);
            let horizon = self.horizon(v);
            let safe = safe::intervals(self.sky, &p, horizon, &self.sep, &mut self.scratch)?;
            self.safe.insert(v, safe);
        }
        Ok(self.safe.get(&v).map_or(&[], Vec::as_slice))
    }

    /// Whether some safe interval of the goal can hold the vehicle for the hold after an
    /// arrival by the latest arrival: when none can, nothing needs searching.
    fn goal_can_be_held(&mut self) -> Result<bool> {
        let goal = self.lattice.goal();
        let (lo, _) = self.horizon(goal);
        let (hold, latest) = (self.hold_s, self.request.latest_arrival_s);
        let first = self.safe_intervals(goal)?.iter().find_map(|j| {
            let arrival = j[0].max(lo);
            (arrival <= latest && arrival + hold <= j[1]).then_some(arrival)
        });
        self.goal_open_s = first.unwrap_or(f64::INFINITY);
        Ok(first.is_some())
    }

    /// The queue's key for reaching `v` at `arrival_s` (with `h = heuristic_s(v)`): the
    /// weighted estimate of the arrival at the goal, but never before the goal can first be
    /// landed on (a bound on every arrival there), so that while the goal is taken the
    /// states nearest to it come first.
    fn key(&self, arrival_s: f64, h: f64) -> f64 {
        (arrival_s + HEURISTIC_WEIGHT * h).max(self.goal_open_s)
    }

    /// Records `state` (its vertex reached in its safe interval), unless that vertex and
    /// interval were reached no later already.
    fn reach(&mut self, state: State) {
        let State { at, arrival_s, .. } = state;
        let idx = self.states.len();
        match self.best.entry((at, state.interval)) {
            Entry::Occupied(mut e) => {
                if self.states[*e.get()].arrival_s <= arrival_s {
                    return;
                }
                e.insert(idx);
            }
            Entry::Vacant(e) => {
                e.insert(idx);
            }
        }
        self.states.push(state);
        if at == self.lattice.goal()
            && self
                .reached_goal
                .is_none_or(|b| self.states[b].arrival_s > arrival_s)
        {
            self.reached_goal = Some(idx);
        }
        let h = self.heuristic_s(at);
        self.push(self.key(arrival_s, h), h, Item::State(idx));
    }

    fn push(&mut self, f: f64, h: f64, item: Item) {
        self.tie += 1;
        self.queue.push(Reverse(Queued {
            f,
            h,
            tie: self.tie,
            item,
        }));
    }

    /// Queues every move from state `idx` that keeps the UAV radius from the obstacles, or may
    /// (see [`Search::reach`]), and whose end could still make the latest arrival.
    fn expand(&mut self, idx: usize) -> Result<()> {
        let state = self.states[idx];
        let start = self.lattice.start();
        let here = self.lattice.point(state.at);
        let mut aligned = std::mem::take(&mut self.aligned);
        for dir in 0..DIRECTIONS {
            let clear = self.clear_steps(state.at, dir)?;
            aligned.clear();
            self.lattice.aligned(state.at, dir, &mut aligned);
            // The aligned moves that are not also doublings known to be clear.
            aligned.retain(|m| !(m.count_ones() == 1 && *m <= clear));
            aligned.sort_unstable();
            aligned.dedup();
            let doublings = (0..=MAX_POWER)
                .map(|p| 1_i64 << p)
                .take_while(|&m| m <= clear);
            let steps: Vec<i64> = doublings.chain(aligned.iter().copied()).collect();
            for m in steps {
                let Some(to) = self.lattice.step(state.at, dir, m) else {
                    continue;
                };
                if to == start {
                    continue;
                }
                let r = self.request;
                let leg_s = rest_to_rest_s((self.lattice.point(to) - here).norm(), &r.limits);
                let h = self.heuristic_s(to);
                if state.arrival_s + leg_s + h <= r.latest_arrival_s {
                    let f = self.key(state.arrival_s + leg_s, h);
                    let clear = m <= clear;
                    self.push(
                        f,
                        h,
                        Item::Move {
                            from: idx,
                            to,
                            clear,
                        },
                    );
                }
            }
        }
        self.aligned = aligned;
        Ok(())
    }

    /// [`Lattice::clear_steps`], cached.
    fn clear_steps(&mut self, v: Vertex, dir: usize) -> Result<i64> {
        if let Some(&m) = self.reach.get(&(v, dir)) {
            return Ok(m);
        }
        let m = self
            .lattice
            .clear_steps(self.sky.world(), v, dir, self.radius_m)?;
        self.reach.insert((v, dir), m);
        Ok(m)
    }

    /// The move from `a` to `b` as a flight departing at 0, or `None` when the UAV sphere
    /// swept along it touches an obstacle (swept unless known to be `clear`).
    fn leg(&mut self, a: Vertex, b: Vertex, clear: bool) -> Result<Option<Rc<Flight>>> {
        if let Some(found) = self.legs.get(&(a, b)) {
            return Ok(found.clone());
        }
        let ends = [self.lattice.point(a), self.lattice.point(b)];
        let world = self.sky.world();
        let flight = if !clear && world.sweep_touches(&ends, self.radius_m)? {
            None
        } else {
            let trajectory = legs_trajectory(&ends, &self.request.limits);
            Some(Rc::new(Flight::from_trajectory(
                &trajectory,
                0.0,
                self.radius_m,
                Rest::Hover,
                0.0,
            )?))
        };
        self.legs.insert((a, b), flight.clone());
        Ok(flight)
    }

    /// The first conflict of `leg` flown from `departure_s`, if any.
    fn leg_conflict(&mut self, leg: &Flight, departure_s: f64) -> Result<Option<ConflictInterval>> {
        let flown = leg.retimed(departure_s, 1.0)?;
        let sep = self.sep;
        Ok(self
            .sky
            .near(&flown, &sep, &mut self.scratch)
            .find_map(|r| first_conflict(&flown, &r.flight, &sep)))
    }

    /// Evaluates the move from state `from` to `to`: for each safe interval of `to`, the
    /// earliest conflict-free departure that arrives within it.
    fn evaluate(&mut self, from: usize, to: Vertex, clear: bool) -> Result<()> {
        let state = self.states[from];
        let Some(leg) = self.leg(state.at, to, clear)? else {
            return Ok(());
        };
        let d = leg.duration_s();
        let intervals = self.safe_intervals(to)?.to_vec();
        let at_goal = to == self.lattice.goal();
        let need_after = if at_goal { self.hold_s } else { 0.0 };
        let h = self.heuristic_s(to);
        let latest = self.request.latest_arrival_s;
        for (idx, j) in intervals.iter().enumerate() {
            let key = (to, idx as u32);
            if j[1] < state.arrival_s + d + need_after || self.closed.contains(&key) {
                continue;
            }
            if j[0] > state.leave_by_s + d {
                break;
            }
            let mut departure = state.arrival_s.max(j[0] - d);
            for _ in 0..=MAX_BUMPS {
                let arrival = departure + d;
                let reached = self
                    .best
                    .get(&key)
                    .is_some_and(|&b| self.states[b].arrival_s <= arrival);
                if departure > state.leave_by_s
                    || arrival + need_after > j[1]
                    || arrival + h > latest
                    || reached
                {
                    break;
                }
                match self.leg_conflict(&leg, departure)? {
                    None => {
                        self.reach(State {
                            at: to,
                            interval: idx as u32,
                            arrival_s: arrival,
                            leave_by_s: j[1],
                            parent: Some(from),
                            departed_parent_s: departure,
                        });
                        break;
                    }
                    Some(c) => departure += (c.end_s - c.start_s).max(MIN_BUMP_S),
                }
            }
        }
        Ok(())
    }

    /// The path that ends in state `idx`.
    fn path(&self, idx: usize) -> SippPath {
        let mut chain = vec![idx];
        while let Some(parent) = self.states[chain[chain.len() - 1]].parent {
            chain.push(parent);
        }
        chain.reverse();
        let vertices: Vec<Point3<f64>> = chain
            .iter()
            .enumerate()
            .map(|(n, &i)| {
                let at = self.states[i].at;
                // The ends exactly as asked.
                if n == 0 {
                    self.request.start
                } else if n + 1 == chain.len() {
                    self.request.goal
                } else {
                    self.lattice.point(at)
                }
            })
            .collect();
        let mut hover_s = vec![0.0; chain.len()];
        for n in 1..chain.len().saturating_sub(1) {
            let here = &self.states[chain[n]];
            let next = &self.states[chain[n + 1]];
            hover_s[n] = (next.departed_parent_s - here.arrival_s).max(0.0);
        }
        let departure_s = chain
            .get(1)
            .map_or(self.request.earliest_departure_s, |&i| {
                self.states[i].departed_parent_s
            });
        SippPath {
            vertices,
            hover_s,
            departure_s,
        }
    }
}

#[cfg(test)]
mod tests;
