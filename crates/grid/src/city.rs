//! A seeded procedural city of any size: square blocks separated by streets, each block cut into
//! lots that carry box buildings of log-normally distributed heights.
//!
//! The scene is a list of boxes, so [`Scene::voxelize`] fills its rows straight into the bit
//! grid: no dense array of cells is ever built, and a 2 km × 2 km × 200 m city at 1 m (800 M
//! cells, 100 MB of bits) costs the cells its buildings cover, not the map's volume.

use nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{Aabb, GridError, Result, Scene};

/// The largest map edge, metres (as for [`crate::UrbanSceneConfig`]).
const MAX_MAP_EDGE_M: f64 = 1e9;

/// The most buildings a city may hold: a guard against a block size that would make an absurd
/// list of boxes (checked before allocating).
pub const MAX_CITY_BUILDINGS: u64 = 50_000_000;

/// Parameters of [`Scene::city`]. All lengths in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct CityConfig {
    /// Map size along x, y and z; the map is `[0, size_m]`. Default `[1000, 1000, 150]`.
    pub size_m: [f64; 3],
    /// Edge of a square block. Default 80.
    pub block_m: f64,
    /// Width of the streets between blocks; the map's border carries half a street, so the
    /// blocks repeat every `block_m + street_m` starting at `street_m / 2`. Default 20.
    pub street_m: f64,
    /// Median building height: the log-normal's `exp(μ)`. Default 20.
    pub median_height_m: f64,
    /// Standard deviation of the logarithm of the height (the log-normal's σ). Default 0.6: one
    /// building in six is over 36 m, one in forty over 66 m.
    pub height_sigma: f64,
    /// Heights are clamped to `[min_height_m, max_height_m]`. Default 3.
    pub min_height_m: f64,
    /// Default 120 (below the default 150 m ceiling, so every block can be flown over).
    pub max_height_m: f64,
    /// Share of lots left empty (squares, car parks), in `[0, 1]`. Default 0.1.
    pub empty_lot_share: f64,
    /// Each building keeps a setback drawn in `[0, max_setback_m]` from each edge of its lot.
    /// Default 4.
    pub max_setback_m: f64,
}

impl Default for CityConfig {
    fn default() -> Self {
        Self {
            size_m: [1000.0, 1000.0, 150.0],
            block_m: 80.0,
            street_m: 20.0,
            median_height_m: 20.0,
            height_sigma: 0.6,
            min_height_m: 3.0,
            max_height_m: 120.0,
            empty_lot_share: 0.1,
            max_setback_m: 4.0,
        }
    }
}

fn invalid(name: &'static str, reason: String) -> GridError {
    GridError::InvalidSceneParameter { name, reason }
}

fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            name,
            format!("must be a finite number > 0, got {value}"),
        ))
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(
            name,
            format!("must be a finite number ≥ 0, got {value}"),
        ))
    }
}

impl CityConfig {
    /// The map's bounds, `[0, size_m]`.
    pub fn bounds(&self) -> Aabb {
        Aabb {
            min: Point3::origin(),
            max: Point3::from(self.size_m),
        }
    }

    /// Blocks along x and y: every block that fits whole inside the map.
    pub fn blocks(&self) -> [u64; 2] {
        let pitch = self.block_m + self.street_m;
        [0, 1].map(|a| {
            let room = self.size_m[a] - self.street_m / 2.0 - self.block_m;
            if room < 0.0 {
                0
            } else {
                (room / pitch).floor() as u64 + 1
            }
        })
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`GridError::InvalidSceneParameter`] naming the first bad field and its value: sizes,
    /// block and median height must be finite and > 0 (sizes at most 1e9 m), street width,
    /// σ, setback and minimum height finite and ≥ 0, `min_height_m ≤ max_height_m ≤ size_m[2]`,
    /// the empty share in `[0, 1]`, twice the setback less than half a block, and the city at
    /// most [`MAX_CITY_BUILDINGS`] lots.
    pub fn validate(&self) -> Result<()> {
        for &s in &self.size_m {
            if !(s.is_finite() && s > 0.0 && s <= MAX_MAP_EDGE_M) {
                return Err(invalid(
                    "size_m",
                    format!(
                        "every size must be finite, > 0 and ≤ {MAX_MAP_EDGE_M} m, got {:?}",
                        self.size_m
                    ),
                ));
            }
        }
        positive("block_m", self.block_m)?;
        non_negative("street_m", self.street_m)?;
        positive("median_height_m", self.median_height_m)?;
        non_negative("height_sigma", self.height_sigma)?;
        non_negative("min_height_m", self.min_height_m)?;
        non_negative("max_setback_m", self.max_setback_m)?;
        positive("max_height_m", self.max_height_m)?;
        if self.min_height_m > self.max_height_m {
            return Err(invalid(
                "min_height_m",
                format!(
                    "{} m is more than max_height_m = {} m",
                    self.min_height_m, self.max_height_m
                ),
            ));
        }
        if self.max_height_m > self.size_m[2] {
            return Err(invalid(
                "max_height_m",
                format!(
                    "{} m is more than the map height of {} m",
                    self.max_height_m, self.size_m[2]
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.empty_lot_share) {
            return Err(invalid(
                "empty_lot_share",
                format!("must lie in [0, 1], got {}", self.empty_lot_share),
            ));
        }
        if 4.0 * self.max_setback_m >= self.block_m {
            return Err(invalid(
                "max_setback_m",
                format!(
                    "{} m leaves no building on a half block of {} m (need 4·setback < block_m)",
                    self.max_setback_m, self.block_m
                ),
            ));
        }
        let [bx, by] = self.blocks();
        let lots = u128::from(bx) * u128::from(by) * 4;
        if lots > u128::from(MAX_CITY_BUILDINGS) {
            return Err(invalid(
                "block_m",
                format!(
                    "{} m blocks make {lots} lots on a {:?} m map, more than {MAX_CITY_BUILDINGS}",
                    self.block_m, self.size_m
                ),
            ));
        }
        Ok(())
    }
}

/// A standard normal draw (Box–Muller): `rand_distr` is not a dependency, and one formula is
/// portable across machines, so a seed gives the same city everywhere.
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // u1 in (0, 1], so its logarithm is finite.
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl Scene {
    /// A seeded procedural city on the map `[0, size_m]` (see [`CityConfig`]).
    ///
    /// Blocks of `block_m` repeat every `block_m + street_m` along x and y from `street_m / 2`;
    /// every street runs the whole map, so all street cells at any height are connected. Each
    /// block is cut in one or two along x and along y (so one to four lots); a lot stays empty
    /// with probability `empty_lot_share`, otherwise it carries one building standing on the
    /// ground, set back from each lot edge by a whole-or-fractional draw in `[0, max_setback_m]`,
    /// whose height is `median_height_m · exp(height_sigma · N(0, 1))` clamped to
    /// `[min_height_m, max_height_m]` and rounded to whole metres. Draws come from
    /// `ChaCha8Rng::seed_from_u64(seed)`, so a seed gives the same city on every machine.
    ///
    /// ```
    /// use dastar_grid::{CityConfig, Scene};
    ///
    /// let config = CityConfig { size_m: [300.0, 200.0, 60.0], max_height_m: 50.0, ..CityConfig::default() };
    /// let city = Scene::city(&config, 1)?;
    /// assert_eq!(config.blocks(), [3, 2]);
    /// assert!(city.obstacles().len() >= 4 && city.obstacles().len() <= 24);
    /// assert_eq!(city, Scene::city(&config, 1)?, "same seed, same city");
    /// let grid = city.voxelize(1.0)?;
    /// assert_eq!(grid.dims(), [300, 200, 60]);
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::InvalidSceneParameter`] from [`CityConfig::validate`].
    pub fn city(config: &CityConfig, seed: u64) -> Result<Scene> {
        config.validate()?;
        let [bx, by] = config.blocks();
        let pitch = config.block_m + config.street_m;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut obstacles = Vec::with_capacity((bx * by * 3) as usize);
        let (ln_median, sigma) = (config.median_height_m.ln(), config.height_sigma);
        for j in 0..by {
            for i in 0..bx {
                let x0 = config.street_m / 2.0 + i as f64 * pitch;
                let y0 = config.street_m / 2.0 + j as f64 * pitch;
                // One or two lots along each axis, split at a random point of the middle half.
                let mut cuts = |origin: f64| {
                    let mut edges = vec![origin];
                    if rng.random_bool(0.6) {
                        let t = rng.random_range(0.25..=0.75);
                        edges.push(origin + (t * config.block_m).round());
                    }
                    edges.push(origin + config.block_m);
                    edges
                };
                let xs = cuts(x0);
                let ys = cuts(y0);
                for yw in ys.windows(2) {
                    for xw in xs.windows(2) {
                        if rng.random_bool(config.empty_lot_share) {
                            continue;
                        }
                        let mut setback = || rng.random_range(0.0..=config.max_setback_m).round();
                        let (sx0, sx1, sy0, sy1) = (setback(), setback(), setback(), setback());
                        let z = (ln_median + sigma * standard_normal(&mut rng))
                            .exp()
                            .clamp(config.min_height_m, config.max_height_m)
                            .round()
                            .max(config.min_height_m.ceil().min(config.max_height_m));
                        obstacles.push(Aabb {
                            min: Point3::new(xw[0] + sx0, yw[0] + sy0, 0.0),
                            max: Point3::new(xw[1] - sx1, yw[1] - sy1, z),
                        });
                    }
                }
            }
        }
        Scene::new(config.bounds(), obstacles)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridIndex;

    #[test]
    fn default_city_has_the_documented_layout() {
        let config = CityConfig::default();
        assert_eq!(config.blocks(), [10, 10]);
        let city = Scene::city(&config, 0).unwrap();
        let n = city.obstacles().len();
        // 100 blocks of 1–4 lots, 10 % empty: between 100·0.9 and 400 on any seed, ~250 mean.
        assert!((150..=350).contains(&n), "{n} buildings");
        let pitch = config.block_m + config.street_m;
        let mut heights: Vec<f64> = Vec::new();
        for b in city.obstacles() {
            assert!(b.min.z.abs() < f64::EPSILON, "{b:?} stands on the ground");
            assert!(b.max.z >= config.min_height_m && b.max.z <= config.max_height_m);
            heights.push(b.max.z);
            for a in 0..2 {
                // Inside one block: never in a street.
                let rel = (b.min[a] - config.street_m / 2.0) / pitch;
                let block = rel.floor();
                let lo = config.street_m / 2.0 + block * pitch;
                assert!(b.min[a] >= lo && b.max[a] <= lo + config.block_m, "{b:?}");
                assert!(b.max[a] > b.min[a]);
            }
        }
        heights.sort_by(f64::total_cmp);
        let median = heights[heights.len() / 2];
        assert!(
            (15.0..=27.0).contains(&median),
            "median {median} m near the configured 20 m"
        );
        // Log-normal: the mean of ln(h) is ln(median) and its spread is σ.
        let logs: Vec<f64> = heights.iter().map(|h| h.ln()).collect();
        let mean = logs.iter().sum::<f64>() / logs.len() as f64;
        let sd = (logs.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / logs.len() as f64).sqrt();
        assert!((mean - 20f64.ln()).abs() < 0.15, "mean ln h {mean}");
        assert!((sd - 0.6).abs() < 0.15, "sd ln h {sd}");
    }

    #[test]
    fn streets_stay_free_at_every_height_and_seeds_differ() {
        let config = CityConfig {
            size_m: [250.0, 250.0, 40.0],
            max_height_m: 40.0,
            ..CityConfig::default()
        };
        let grid = Scene::city(&config, 3).unwrap().voxelize(1.0).unwrap();
        // The street at x ∈ [90, 110) and the border half-street x ∈ [0, 10).
        for k in 0..40 {
            for j in 0..250 {
                for i in (0..10).chain(90..110) {
                    assert!(!grid.is_occupied(GridIndex::new(i, j, k)));
                    assert!(!grid.is_occupied(GridIndex::new(j, i, k)));
                }
            }
        }
        assert!(grid.occupied_count() > 0);
        assert_ne!(
            Scene::city(&config, 3).unwrap(),
            Scene::city(&config, 4).unwrap()
        );
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let field = |c: CityConfig| match Scene::city(&c, 0) {
            Err(GridError::InvalidSceneParameter { name, .. }) => name,
            other => panic!("expected a parameter error, got {other:?}"),
        };
        let d = CityConfig::default;
        assert_eq!(
            field(CityConfig {
                size_m: [1.0, f64::NAN, 1.0],
                ..d()
            }),
            "size_m"
        );
        assert_eq!(
            field(CityConfig {
                block_m: 0.0,
                ..d()
            }),
            "block_m"
        );
        assert_eq!(
            field(CityConfig {
                street_m: -1.0,
                ..d()
            }),
            "street_m"
        );
        assert_eq!(
            field(CityConfig {
                max_height_m: 200.0,
                ..d()
            }),
            "max_height_m"
        );
        assert_eq!(
            field(CityConfig {
                min_height_m: 130.0,
                ..d()
            }),
            "min_height_m"
        );
        assert_eq!(
            field(CityConfig {
                empty_lot_share: 1.5,
                ..d()
            }),
            "empty_lot_share"
        );
        assert_eq!(
            field(CityConfig {
                max_setback_m: 20.0,
                ..d()
            }),
            "max_setback_m"
        );
        // 1 cm blocks on a 100 km map: refused before allocating the list of boxes.
        assert_eq!(
            field(CityConfig {
                size_m: [1e5, 1e5, 150.0],
                block_m: 0.01,
                street_m: 0.0,
                max_setback_m: 0.0,
                ..d()
            }),
            "block_m"
        );
    }

    #[test]
    fn a_map_smaller_than_a_block_is_empty() {
        let config = CityConfig {
            size_m: [50.0, 50.0, 150.0],
            ..CityConfig::default()
        };
        assert_eq!(config.blocks(), [0, 0]);
        assert!(Scene::city(&config, 0).unwrap().obstacles().is_empty());
    }
}
