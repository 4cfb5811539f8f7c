//! Seeded random intents: the fleet studies' workload.

use nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::airspace::{Airspace, Intent};
use super::error::{FleetError, Result};

/// Parameters of [`random_intents`].
#[derive(Clone, Debug, PartialEq)]
pub struct RandomIntents {
    /// How many intents.
    pub count: usize,
    /// Seed of the draws (`ChaCha8Rng`).
    pub seed: u64,
    /// Earliest departures are uniform over `[0, window_s]`, s.
    pub window_s: f64,
    /// Least horizontal distance from origin to destination, m.
    pub min_distance_m: f64,
    /// Height of every origin and destination, m: street level.
    pub height_m: f64,
    /// Least distance from an origin or destination to any obstacle, m.
    pub clearance_m: f64,
}

impl Default for RandomIntents {
    /// 1,000 intents, seed 0, departures over 30 minutes, at least 500 m apart, 2 m above the
    /// ground and 2 m from any building.
    fn default() -> Self {
        Self {
            count: 1000,
            seed: 0,
            window_s: 1800.0,
            min_distance_m: 500.0,
            height_m: 2.0,
            clearance_m: 2.0,
        }
    }
}

/// At most this many draws per intent before giving up (a map with no free street).
const MAX_DRAWS_PER_INTENT: usize = 10_000;
/// The most intents [`random_intents`] draws in one call (refused before allocating).
pub const MAX_RANDOM_INTENTS: usize = 1_000_000;

/// Random intents with ids `0..count` over `airspace`'s map: origin and destination drawn
/// uniformly at `height_m` among points at least `clearance_m` from every obstacle and at least
/// `min_distance_m` apart horizontally, earliest departure uniform over the window, default
/// limits. The same parameters give the same intents on every machine.
///
/// # Errors
/// [`FleetError::Invalid`] for more than 1,000,000 intents, a non-finite or negative
/// parameter, or when free points cannot
/// be found (10,000 draws per intent).
pub fn random_intents(airspace: &Airspace, params: &RandomIntents) -> Result<Vec<Intent>> {
    if params.count > MAX_RANDOM_INTENTS {
        return Err(FleetError::Invalid {
            field: "count",
            reason: format!(
                "at most {MAX_RANDOM_INTENTS} intents are drawn at once, got {}",
                params.count
            ),
        });
    }
    for (field, v) in [
        ("window_s", params.window_s),
        ("min_distance_m", params.min_distance_m),
        ("height_m", params.height_m),
        ("clearance_m", params.clearance_m),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(FleetError::Invalid {
                field,
                reason: format!("must be finite and not negative, got {v}"),
            });
        }
    }
    let (lo, hi) = airspace.bounds();
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let world = airspace.world();
    let draw = |rng: &mut ChaCha8Rng| -> Option<Point3<f64>> {
        for _ in 0..MAX_DRAWS_PER_INTENT {
            let p = Point3::new(
                rng.random_range(lo.x..hi.x),
                rng.random_range(lo.y..hi.y),
                lo.z + params.height_m,
            );
            let free = world
                .distance_to_nearest(&p)
                .is_none_or(|(d, _)| d >= params.clearance_m);
            let inside = (0..2)
                .all(|k| p[k] - lo[k] >= params.clearance_m && hi[k] - p[k] >= params.clearance_m);
            if free && inside {
                return Some(p);
            }
        }
        None
    };
    let exhausted = || FleetError::Invalid {
        field: "random_intents",
        reason: format!("no free pair found in {MAX_DRAWS_PER_INTENT} draws"),
    };
    let mut out = Vec::with_capacity(params.count);
    for id in 0..params.count as u64 {
        let start = draw(&mut rng).ok_or_else(exhausted)?;
        let mut goal = None;
        for _ in 0..MAX_DRAWS_PER_INTENT {
            let g = draw(&mut rng).ok_or_else(exhausted)?;
            if (g - start).xy().norm() >= params.min_distance_m {
                goal = Some(g);
                break;
            }
        }
        let goal = goal.ok_or_else(exhausted)?;
        let t = rng.random_range(0.0..=params.window_s);
        out.push(Intent::new(id, start, goal, t));
    }
    Ok(out)
}
