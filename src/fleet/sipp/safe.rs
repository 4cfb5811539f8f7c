//! Safe intervals: when a vehicle hovering at a point is separated from every accepted flight.

use nalgebra::Point3;

use super::super::airspace::Airspace;
use super::super::conflict::conflicts;
use super::super::error::Result;
use super::super::flight::{Flight, Rest, Separation};

/// How far a safe interval keeps from the conflicts on either side, s: conflicts are open
/// intervals, but the exact solver also reports two flights whose windows only touch.
const EDGE_S: f64 = 1e-3;

/// The maximal intervals within `(from_s, to_s)` during which a vehicle hovering at `p` keeps
/// `sep` from every flight of `sky`, sorted and disjoint: the complement of the conflict
/// intervals the exact solver finds between the hover and the flights the index finds near
/// it, each conflict widened by [`EDGE_S`]. Empty for an empty horizon.
///
/// # Errors
/// [`super::super::FleetError`] for a non-finite point or horizon.
pub(crate) fn intervals(
    sky: &Airspace,
    p: &Point3<f64>,
    (from_s, to_s): (f64, f64),
    sep: &Separation,
    scratch: &mut Vec<u32>,
) -> Result<Vec<[f64; 2]>> {
    let mut safe = Vec::new();
    if to_s <= from_s {
        return Ok(safe);
    }
    // The hover's track is exact (two samples at one point), so its deviation bound is 0.
    let hover = Flight::from_parts(
        from_s,
        to_s,
        0.0,
        Rest::Hover,
        0.0,
        vec![from_s, to_s],
        vec![*p, *p],
        0.0,
        0.0,
    )?;
    let mut taken: Vec<[f64; 2]> = Vec::new();
    for r in sky.near_hover(p, (from_s, to_s), sep, scratch) {
        taken.extend(
            conflicts(&hover, &r.flight, sep)
                .iter()
                .map(|c| [c.start_s, c.end_s]),
        );
    }
    taken.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let mut from = from_s;
    for c in taken {
        if c[0] - EDGE_S > from {
            safe.push([from, c[0] - EDGE_S]);
        }
        from = from.max(c[1] + EDGE_S);
    }
    if to_s > from {
        safe.push([from, to_s]);
    }
    Ok(safe)
}
