//! Casting a vertical fan of rays into boxes: the rays of a level sensor's azimuth lie over one
//! horizontal half-line, so only the boxes whose footprint it crosses can be hit, and they are
//! tried nearest first.

use nalgebra::{Point3, Vector3};

use super::fan::{MIN_HORIZONTAL, shared_heading};
use super::ray_box_entry;
use crate::grid::{Aabb, Mover};

/// Growth of a box's footprint, as a fraction of the range, so that the rays close to vertical
/// (whose horizontal part is below [`MIN_HORIZONTAL`] and whose heading is their own) and the
/// rays whose heading differs from the fan's by rounding are never culled from a box they meet.
const FOOTPRINT_MARGIN: f64 = 2.0 * MIN_HORIZONTAL;

/// A box a fan may meet, with the horizontal distance at which the fan's half-line enters its
/// grown footprint: no ray of the fan meets the box nearer than that.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    aabb: Aabb,
    near_m: f64,
}

/// The boxes a fan may meet, nearest footprint first.
#[derive(Debug, Default)]
struct FanBoxes {
    candidates: Vec<Candidate>,
}

impl FanBoxes {
    /// The boxes of `boxes` that a fan from `origin` whose rays share the unit horizontal
    /// `heading` may meet within `max_range_m`.
    fn new<'a>(
        boxes: impl IntoIterator<Item = &'a Aabb>,
        origin: &Point3<f64>,
        heading: [f64; 2],
        max_range_m: f64,
    ) -> Self {
        let margin = FOOTPRINT_MARGIN * max_range_m;
        let mut candidates: Vec<Candidate> = boxes
            .into_iter()
            .filter_map(|b| {
                footprint_entry(b, origin, heading, max_range_m, margin)
                    .map(|near_m| Candidate { aabb: *b, near_m })
            })
            .collect();
        candidates.sort_unstable_by(|a, b| a.near_m.total_cmp(&b.near_m));
        Self { candidates }
    }

    /// The distance along the ray from `origin` in the unit direction `direction` (one of the
    /// fan's) to the nearest box within `max_range_m`, as [`super::first_box_hit`] over every
    /// box: the same boxes can be hit, and the nearest entry is the same float.
    fn first_hit(
        &self,
        origin: &Point3<f64>,
        direction: &Vector3<f64>,
        max_range_m: f64,
    ) -> Option<f64> {
        let mut nearest: Option<f64> = None;
        for c in &self.candidates {
            let limit = nearest.unwrap_or(max_range_m);
            // A ray is at least as far from a box as its footprint is along the ground.
            if c.near_m > limit {
                break;
            }
            if let Some(t) = ray_box_entry(&c.aabb, origin, direction, limit) {
                nearest = Some(t);
            }
        }
        nearest
    }
}

/// Where the horizontal half-line from `origin` along the unit `heading` first enters the
/// footprint of `b` grown by `margin` on every side, within `max_range_m`; `None` if it does not.
fn footprint_entry(
    b: &Aabb,
    origin: &Point3<f64>,
    heading: [f64; 2],
    max_range_m: f64,
    margin: f64,
) -> Option<f64> {
    let (mut enter, mut exit) = (0.0f64, max_range_m);
    for a in 0..2 {
        let (o, u) = (origin[a], heading[a]);
        let (lo, hi) = (b.min[a] - margin, b.max[a] + margin);
        if u == 0.0 {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((lo - o) / u, (hi - o) / u);
        enter = enter.max(t0.min(t1));
        exit = exit.min(t0.max(t1));
        if enter > exit {
            return None;
        }
    }
    // The margin may put the entry a little before the box: never past the true one.
    Some((enter - margin).max(0.0))
}

/// [`super::first_box_hit`] and then [`super::first_mover_hit`] (within the boxes' hit) for each
/// ray of a fan, into `hits`: the answers ray by ray, with each box and each mover's box at
/// `t_s` tested only by the rays that may meet it. Returns `false`, with `hits` untouched, when
/// the rays do not share a heading.
pub(super) fn fan_hits(
    boxes: &[Aabb],
    movers: &[Mover],
    t_s: f64,
    origin: &Point3<f64>,
    directions: &[Vector3<f64>],
    max_range_m: f64,
    hits: &mut [Option<f64>],
) -> bool {
    let Some(heading) = shared_heading(directions) else {
        return false;
    };
    let still = FanBoxes::new(boxes, origin, heading, max_range_m);
    for (d, hit) in directions.iter().zip(hits.iter_mut()) {
        *hit = still.first_hit(origin, d, max_range_m);
    }
    add_movers(movers, t_s, origin, heading, directions, max_range_m, hits);
    true
}

/// [`super::first_mover_hit`] for each ray of a fan, within the hit it already has: a mover met
/// nearer than `hits[i]` (or within `max_range_m` when there is none) replaces it, as
/// `first_hit` of a world with movers does ray by ray. Returns `false`, with `hits` untouched,
/// when the rays do not share a heading.
pub(crate) fn fan_mover_hits(
    movers: &[Mover],
    t_s: f64,
    origin: &Point3<f64>,
    directions: &[Vector3<f64>],
    max_range_m: f64,
    hits: &mut [Option<f64>],
) -> bool {
    let Some(heading) = shared_heading(directions) else {
        return false;
    };
    add_movers(movers, t_s, origin, heading, directions, max_range_m, hits);
    true
}

/// The movers' part of [`fan_mover_hits`], for a fan along `heading`.
fn add_movers(
    movers: &[Mover],
    t_s: f64,
    origin: &Point3<f64>,
    heading: [f64; 2],
    directions: &[Vector3<f64>],
    max_range_m: f64,
    hits: &mut [Option<f64>],
) {
    if movers.is_empty() {
        return;
    }
    let now: Vec<Aabb> = movers.iter().filter_map(|m| m.aabb_at(t_s).ok()).collect();
    let moving = FanBoxes::new(&now, origin, heading, max_range_m);
    for (d, hit) in directions.iter().zip(hits) {
        if let Some(t) = moving.first_hit(origin, d, hit.unwrap_or(max_range_m)) {
            *hit = Some(t);
        }
    }
}
