//! Flying every reservation: the quadrotor model and the trajectory follower on each flight,
//! on one clock, and the separations actually flown.

use std::ops::ControlFlow;

use dastar_nurbs::Trajectory;
use dastar_quadsim::{Outcome, Reference, SimConfig, TimedReference};
use nalgebra::Point3;
use rayon::prelude::*;

use super::airspace::{Airspace, Reservation};
use super::conflict::sweep;
use super::error::Result;
use super::flight::{Flight, Rest, thin};
use super::index::SpaceTimeIndex;
use super::retime::slowed_legs_trajectory;
use super::route::legs_trajectory;
use super::sipp::hovering_legs_trajectory;

/// How far a flown track may be thinned from its logged states' interpolation, m.
pub const FLOWN_TOLERANCE_M: f64 = 1e-3;

/// The closest two flown flights came, vertically within the vertical minimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlownApproach {
    /// The first flight's id (the earlier accepted).
    pub a: u64,
    /// The second flight's id.
    pub b: u64,
    /// Absolute time, s.
    pub t_s: f64,
    /// Where the first flight was.
    pub at_a: Point3<f64>,
    /// Where the second flight was.
    pub at_b: Point3<f64>,
    /// Their horizontal distance then, m: the least while they were vertically closer than the
    /// vertical minimum.
    pub horizontal_m: f64,
    /// Their vertical distance then, m.
    pub vertical_m: f64,
    /// How far the two flown tracks may be from their logged states' interpolation together,
    /// m (the thinning; at most twice [`FLOWN_TOLERANCE_M`]). Distances are the tracks';
    /// a pair counts as a loss when it comes within the minima plus this.
    pub thinning_m: f64,
}

/// What [`simulate`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct FleetFlight {
    /// Flights simulated.
    pub flights: usize,
    /// Flights that reached their goal within the time limit.
    pub reached: usize,
    /// From the first departure to the last flown state, s.
    pub span_s: f64,
    /// Simulated seconds summed over flights.
    pub flight_seconds: f64,
    /// Per pair that came within twice the horizontal minimum while vertically closer than the
    /// vertical minimum (plus the pair's thinning), the closest approach; in (a, b) acceptance
    /// order.
    pub near: Vec<FlownApproach>,
    /// The closest of `near`.
    pub closest: Option<FlownApproach>,
    /// The pairs of `near` that lost separation (horizontal below the minimum plus their
    /// thinning, while vertically within the vertical minimum plus it).
    pub losses: Vec<FlownApproach>,
}

/// Flies every reservation of `airspace` with the quadrotor model under `config` (its wind
/// included; each flight draws the same gust series from its own departure) and the trajectory
/// follower on the reservation's reference, from its departure on the airspace's clock. The
/// flown states are joined linearly in time, and every pair whose flown tracks come near (by
/// the airspace's broad phase) is swept exactly, as [`conflicts`](super::conflicts) sweeps
/// planned tracks. The flights do not interact, so they are simulated in parallel.
///
/// # Errors
/// [`super::FleetError::Dastar`] when a reference cannot be rebuilt or a simulation fails
/// (an invalid `config`).
pub fn simulate(airspace: &Airspace, config: &SimConfig) -> Result<FleetFlight> {
    let sep = airspace.config().separation;
    let reservations: Vec<&Reservation> = airspace.reservations().collect();
    let flown: Vec<(Flight, bool, f64)> = reservations
        .par_iter()
        .map(|r| fly(r, config))
        .collect::<Result<_>>()?;
    let mut index = SpaceTimeIndex::default();
    for (slot, (f, _, _)) in flown.iter().enumerate() {
        index.insert(slot as u32, f);
    }
    let reach_h = 2.0 * sep.horizontal_m;
    let near: Vec<Vec<FlownApproach>> = (0..flown.len())
        .into_par_iter()
        .map(|i| {
            let mut candidates = Vec::new();
            index.candidates(&flown[i].0, reach_h, sep.vertical_m, &mut candidates);
            let (ta, pa) = flown[i].0.track();
            let mut out = Vec::new();
            for &j in candidates.iter().filter(|&&j| j as usize > i) {
                let (tb, pb) = flown[j as usize].0.track();
                let grow = flown[i].0.deviation_m() + flown[j as usize].0.deviation_m();
                let mut best: Option<FlownApproach> = None;
                let _: ControlFlow<()> =
                    sweep(ta, pa, tb, pb, reach_h, sep.vertical_m + grow, |_, _, c| {
                        if best.is_none_or(|b| c.horizontal_m < b.horizontal_m) {
                            best = Some(FlownApproach {
                                a: reservations[i].id,
                                b: reservations[j as usize].id,
                                t_s: c.t_s,
                                at_a: c.a,
                                at_b: c.b,
                                horizontal_m: c.horizontal_m,
                                vertical_m: c.vertical_m,
                                thinning_m: grow,
                            });
                        }
                        ControlFlow::Continue(())
                    });
                out.extend(best);
            }
            out
        })
        .collect();
    let near: Vec<FlownApproach> = near.into_iter().flatten().collect();
    let closest = near
        .iter()
        .copied()
        .min_by(|x, y| x.horizontal_m.total_cmp(&y.horizontal_m));
    let losses = near
        .iter()
        .copied()
        .filter(|n| n.horizontal_m < sep.horizontal_m + n.thinning_m)
        .collect();
    let first = flown
        .iter()
        .map(|f| f.0.departure_s())
        .fold(f64::INFINITY, f64::min);
    let last = flown
        .iter()
        .map(|f| f.0.arrival_s())
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(FleetFlight {
        flights: flown.len(),
        reached: flown.iter().filter(|f| f.1).count(),
        span_s: if flown.is_empty() { 0.0 } else { last - first },
        flight_seconds: flown.iter().map(|f| f.2).sum(),
        near,
        closest,
        losses,
    })
}

/// The reservation's reference as the speed profile along its legs, re-timed.
pub(crate) fn reference_of(r: &Reservation) -> Trajectory {
    let mut trajectory = if !r.hover_s.is_empty() {
        hovering_legs_trajectory(&r.route, &r.limits, &r.hover_s)
    } else if r.slowed_m.is_empty() {
        legs_trajectory(&r.route, &r.limits)
    } else {
        slowed_legs_trajectory(&r.route, &r.limits, &r.slowed_m)
    };
    let k = r.retime_factor;
    for t in &mut trajectory.t_s {
        *t *= k;
    }
    for v in &mut trajectory.velocity {
        *v /= k;
    }
    for a in &mut trajectory.acceleration {
        *a /= k * k;
    }
    trajectory
}

/// Flies one reservation: its flown track on the absolute clock, whether it reached the goal,
/// and the seconds simulated.
fn fly(r: &Reservation, config: &SimConfig) -> Result<(Flight, bool, f64)> {
    let trajectory = reference_of(r);
    let reference = TimedReference::new(
        trajectory.t_s.clone(),
        trajectory.position.clone(),
        trajectory.velocity.clone(),
    )?;
    let sim = SimConfig {
        max_time_s: trajectory.duration_s() * 1.5 + 30.0,
        ..*config
    };
    let flight = dastar_quadsim::simulate(&Reference::Timed(reference), &sim)?;
    let departure = r.departure_s();
    let mut t_s: Vec<f64> = flight.t_s.iter().map(|t| departure + t).collect();
    let mut position: Vec<Point3<f64>> = flight.positions().collect();
    // Logged times may repeat at the last state; keep the track's times increasing.
    let mut keep = 0;
    for i in 0..t_s.len() {
        if keep == 0 || t_s[i] > t_s[keep - 1] {
            t_s[keep] = t_s[i];
            position[keep] = position[i];
            keep += 1;
        }
    }
    t_s.truncate(keep);
    position.truncate(keep);
    if t_s.len() < 2 {
        t_s.push(departure + 1e-9);
        position.push(position[0]);
    }
    // The logged states thinned within a millimetre of their own interpolation: a 100 Hz log
    // of a 300 s flight is mostly straight, and 10,000 of them must fit in memory.
    let (kept, thinning) = thin(&t_s, &position, FLOWN_TOLERANCE_M);
    let t_s: Vec<f64> = kept.iter().map(|&i| t_s[i]).collect();
    let position: Vec<Point3<f64>> = kept.iter().map(|&i| position[i]).collect();
    let end = t_s[t_s.len() - 1];
    let track = Flight::from_parts(
        departure,
        end,
        r.flight.radius_m(),
        Rest::Hover,
        0.0,
        t_s,
        position,
        thinning,
        0.0,
    )?;
    Ok((track, flight.outcome == Outcome::Reached, end - departure))
}
