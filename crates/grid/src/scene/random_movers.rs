//! Seeded random movers for a scene: boxes patrolling out and back along street-like legs,
//! clear of every static obstacle at every instant.

use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Aabb, Mover, Scene};
use crate::{GridError, Result};

/// Candidate targets drawn for one leg before the mover is redrawn from a new start.
const TRIES_PER_LEG: usize = 32;

/// The most movers, legs per mover and start attempts per mover [`Scene::with_random_movers`]
/// takes: a guard against a count that would run for hours or exhaust memory (checked first).
pub const MAX_RANDOM_MOVERS: usize = 1_000_000;

/// Parameters of [`Scene::with_random_movers`]. Lengths in metres, speeds in metres per second.
#[derive(Clone, Debug, PartialEq)]
pub struct MoverConfig {
    /// Number of movers. Default 5.
    pub count: usize,
    /// Each mover's constant speed is drawn uniformly from `[min, max]`. Default `[0.2, 1.0]`:
    /// walking to slow-vehicle speeds.
    pub speed_mps: [f64; 2],
    /// The band `[min, max]` the box *centre* stays in along z. Default `[3, 15]`: above the
    /// ground, below the roofs of most buildings, inside the paper's 20 m map.
    pub altitude_m: [f64; 2],
    /// The box's edge lengths along x, y and z. Default `[2, 2, 2]`.
    pub size_m: [f64; 3],
    /// Legs of the outward path; the mover then retraces them, so its looped path has
    /// `2 · legs + 1` knots. Default 3.
    pub legs: usize,
    /// The horizontal length of each leg is drawn uniformly from `[min, max]`. Default `[5, 30]`.
    pub leg_m: [f64; 2],
    /// The least distance between a mover's box and any static obstacle, at every instant.
    /// Default 1.
    pub clearance_m: f64,
    /// Seed of the movers' random stream, separate from the scene's own seed, so adding movers
    /// leaves the static scene unchanged. Default 0.
    pub seed: u64,
    /// Start positions drawn for one mover before giving up. Default 1000.
    pub max_attempts: usize,
}

impl Default for MoverConfig {
    fn default() -> Self {
        Self {
            count: 5,
            speed_mps: [0.2, 1.0],
            altitude_m: [3.0, 15.0],
            size_m: [2.0, 2.0, 2.0],
            legs: 3,
            leg_m: [5.0, 30.0],
            clearance_m: 1.0,
            seed: 0,
            max_attempts: 1000,
        }
    }
}

fn invalid(name: &'static str, reason: String) -> GridError {
    GridError::InvalidSceneParameter { name, reason }
}

/// `Ok` when `[lo, hi]` is a range of finite numbers `> 0` with `lo ≤ hi`.
fn positive_range(name: &'static str, [lo, hi]: [f64; 2]) -> Result<()> {
    if lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi {
        Ok(())
    } else {
        Err(invalid(
            name,
            format!("must be finite, > 0 and min ≤ max, got [{lo}, {hi}]"),
        ))
    }
}

impl MoverConfig {
    /// Checks every parameter against the scene's `bounds`.
    ///
    /// # Errors
    /// [`GridError::InvalidSceneParameter`] naming the first bad field and its value: a speed or
    /// leg range that is not finite, positive and ordered; a size that is not finite and
    /// positive, or wider than the map; an altitude band that is not finite and ordered, or
    /// that would put the box outside the map's z range; a clearance that is negative or not
    /// finite; no legs; `max_attempts == 0`; a count, leg count or `max_attempts` above
    /// [`MAX_RANDOM_MOVERS`].
    pub fn validate(&self, bounds: &Aabb) -> Result<()> {
        for (name, value) in [
            ("count", self.count),
            ("legs", self.legs),
            ("max_attempts", self.max_attempts),
        ] {
            if value > MAX_RANDOM_MOVERS {
                return Err(invalid(
                    name,
                    format!("{value} is more than the {MAX_RANDOM_MOVERS} a scene takes"),
                ));
            }
        }
        positive_range("speed_mps", self.speed_mps)?;
        positive_range("leg_m", self.leg_m)?;
        let extent = bounds.extent();
        if !(0..3).all(|a| self.size_m[a].is_finite() && self.size_m[a] > 0.0) {
            return Err(invalid(
                "size_m",
                format!("every edge must be finite and > 0, got {:?}", self.size_m),
            ));
        }
        if (0..2).any(|a| self.size_m[a] > extent[a]) {
            return Err(invalid(
                "size_m",
                format!(
                    "{:?} m is wider than the map's {} × {} m",
                    self.size_m, extent.x, extent.y
                ),
            ));
        }
        let [lo, hi] = self.altitude_m;
        let half_z = 0.5 * self.size_m[2];
        let fits = lo.is_finite()
            && hi.is_finite()
            && lo <= hi
            && lo - half_z >= bounds.min.z
            && hi + half_z <= bounds.max.z;
        if !fits {
            return Err(invalid(
                "altitude_m",
                format!(
                    "[{lo}, {hi}] m must be finite, ordered, and keep a box {} m tall inside \
                     the map's z range [{}, {}] m",
                    self.size_m[2], bounds.min.z, bounds.max.z
                ),
            ));
        }
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(invalid(
                "clearance_m",
                format!("must be a finite number ≥ 0, got {}", self.clearance_m),
            ));
        }
        if self.legs == 0 {
            return Err(invalid("legs", "must be at least 1, got 0".to_owned()));
        }
        if self.max_attempts == 0 {
            return Err(invalid(
                "max_attempts",
                "must be at least 1, got 0".to_owned(),
            ));
        }
        Ok(())
    }
}

/// Whether the closed segment `p → q` meets the closed box `b` (slab test).
fn segment_meets(p: &Point3<f64>, q: &Point3<f64>, b: &Aabb) -> bool {
    let d = q - p;
    let (mut s0, mut s1) = (0.0_f64, 1.0_f64);
    for a in 0..3 {
        if d[a] == 0.0 {
            if p[a] < b.min[a] || p[a] > b.max[a] {
                return false;
            }
        } else {
            let (u, v) = ((b.min[a] - p[a]) / d[a], (b.max[a] - p[a]) / d[a]);
            s0 = s0.max(u.min(v));
            s1 = s1.min(u.max(v));
            if s0 > s1 {
                return false;
            }
        }
    }
    true
}

impl Scene {
    /// The scene with `config.count` seeded random movers added (see [`MoverConfig`]); the
    /// static obstacles are unchanged, and movers already in the scene are kept.
    ///
    /// Each mover is a box of `size_m` moving at one speed drawn from `speed_mps`. Its start
    /// centre is drawn uniformly over the map (x and y such that the box lies inside the
    /// bounds) and the altitude band. It then drives `legs` legs: each runs along x or along y
    /// by a length drawn from `leg_m` (reversed if that would leave the map) while its centre
    /// moves to an altitude drawn from the band. The path then retraces the legs back to the
    /// start, and loops ([`Mover::looped`], period twice the outward time), so it never jumps.
    /// A leg is redrawn up to 32 times; a mover whose start or legs cannot be placed is drawn
    /// again from a new start. Draws come from `ChaCha8Rng::seed_from_u64(config.seed)`, so a
    /// mover seed gives the same movers on every machine whatever the scene's own seed.
    ///
    /// **Guarantee**, at every instant, not only at the knots: each new mover's box lies inside
    /// the scene's bounds, and its distance to every static obstacle is more than
    /// `clearance_m` (so it never starts inside, nor enters, a building). Each leg is checked
    /// exactly: the box swept along the leg is the segment of its centre against each obstacle
    /// grown by half the box size plus the clearance (a Minkowski sum), and a segment meeting
    /// none of the grown boxes keeps the box more than `clearance_m` from each along some axis.
    /// Movers are not kept apart from each other.
    ///
    /// ```
    /// use dastar_grid::{MoverConfig, Scene, UrbanSceneConfig};
    ///
    /// let scene = Scene::random_urban(&UrbanSceneConfig::default(), 7)?;
    /// let config = MoverConfig { count: 4, seed: 11, ..MoverConfig::default() };
    /// let with_movers = scene.clone().with_random_movers(&config)?;
    /// assert_eq!(with_movers.obstacles(), scene.obstacles(), "the static scene is unchanged");
    /// assert_eq!(with_movers.movers().len(), 4);
    /// for t in [0.0, 3.7, 40.0] {
    ///     for b in with_movers.movers_at(t)? {
    ///         assert!(scene.obstacles().iter().all(|o| !o.intersects(&b)));
    ///     }
    /// }
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::InvalidSceneParameter`] from [`MoverConfig::validate`];
    /// [`GridError::MoverGenerationFailed`] when `max_attempts` starts for one mover all failed
    /// (for example when the altitude band lies inside the buildings everywhere).
    pub fn with_random_movers(mut self, config: &MoverConfig) -> Result<Scene> {
        config.validate(&self.bounds)?;
        let size = Vector3::from(config.size_m);
        let half = size * 0.5;
        let grow = half.add_scalar(config.clearance_m);
        let keep_out: Vec<Aabb> = self
            .obstacles
            .iter()
            .map(|o| Aabb {
                min: o.min - grow,
                max: o.max + grow,
            })
            .collect();
        let clear =
            |p: &Point3<f64>, q: &Point3<f64>| keep_out.iter().all(|b| !segment_meets(p, q, b));
        // Where the centre may go: the box inside the bounds, the centre in the altitude band.
        let lo = [
            self.bounds.min.x + half.x,
            self.bounds.min.y + half.y,
            config.altitude_m[0],
        ];
        let hi = [
            self.bounds.max.x - half.x,
            self.bounds.max.y - half.y,
            config.altitude_m[1],
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let draw = |rng: &mut ChaCha8Rng, a: usize| {
            if lo[a] < hi[a] {
                rng.random_range(lo[a]..=hi[a])
            } else {
                lo[a]
            }
        };
        self.movers.reserve(config.count);
        for index in 0..config.count {
            let mut placed = None;
            for _ in 0..config.max_attempts {
                let start = Point3::new(draw(&mut rng, 0), draw(&mut rng, 1), draw(&mut rng, 2));
                if !clear(&start, &start) {
                    continue;
                }
                let mut points = vec![start];
                for _ in 0..config.legs {
                    let from = points[points.len() - 1];
                    let next = (0..TRIES_PER_LEG).find_map(|_| {
                        let axis = usize::from(rng.random_bool(0.5));
                        let length = rng.random_range(config.leg_m[0]..=config.leg_m[1]);
                        let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                        let mut to = from;
                        to.z = draw(&mut rng, 2);
                        to[axis] = from[axis] + sign * length;
                        if !(lo[axis]..=hi[axis]).contains(&to[axis]) {
                            to[axis] = from[axis] - sign * length;
                        }
                        ((lo[axis]..=hi[axis]).contains(&to[axis]) && clear(&from, &to))
                            .then_some(to)
                    });
                    match next {
                        Some(to) => points.push(to),
                        None => break,
                    }
                }
                if points.len() == config.legs + 1 {
                    placed = Some(points);
                    break;
                }
            }
            let Some(points) = placed else {
                return Err(GridError::MoverGenerationFailed {
                    movers: config.count,
                    index,
                    attempts: config.max_attempts,
                    seed: config.seed,
                });
            };
            let speed = rng.random_range(config.speed_mps[0]..=config.speed_mps[1]);
            self.movers.push(out_and_back(size, &points, speed)?);
        }
        Ok(self)
    }
}

/// The looped mover that drives through `points` at `speed_mps` and retraces them to the first.
fn out_and_back(size: Vector3<f64>, points: &[Point3<f64>], speed_mps: f64) -> Result<Mover> {
    let route = points.iter().chain(points.iter().rev().skip(1));
    let mut knots = Vec::with_capacity(2 * points.len() - 1);
    let mut t = 0.0;
    let mut previous: Option<&Point3<f64>> = None;
    for p in route {
        if let Some(q) = previous {
            t += (p - q).norm() / speed_mps;
        }
        knots.push([t, p.x, p.y, p.z]);
        previous = Some(p);
    }
    Mover::looped(size, knots)
}

#[cfg(test)]
mod tests;
