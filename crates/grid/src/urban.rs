//! The paper's seeded random urban scene: box buildings standing on the ground of a
//! 60 × 50 × 20 m map, never covering start or goal, with start and goal kept connected.
//!
//! Paper §2: "a 60 × 50 × 20 m 3D map with a grid size of 1 m. Obstacles were modeled as
//! rectangular prisms, representing urban buildings, and were randomly placed in positions that do
//! not overlap with the start or destination points. The dimensions of the obstacles were set to
//! be at least 5 m in the x and y directions and 12 m in the z direction." (docs/design.md,
//! decisions 1 and 2.)

use nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::scene::{grid_dims, rasterize};
use crate::{Aabb, GridError, Result, Scene, VoxelGrid};

/// The largest map edge, metres: obstacle positions are drawn as whole metres in `u32`.
const MAX_MAP_EDGE_M: f64 = 1e9;

/// Parameters of [`Scene::random_urban`].
///
/// The defaults reproduce the paper's set-up where it gives one, and say so; where it gives none,
/// the doc of the field says ours.
#[derive(Clone, Debug, PartialEq)]
pub struct UrbanSceneConfig {
    /// Map size along x, y and z, metres; the map is `[0, size_m]`.
    /// Default `[60, 50, 20]`: the paper's §2 text (its Table 1 prints `[20, 50, 60]`, a
    /// transposition — docs/design.md, decision 1).
    pub size_m: [f64; 3],
    /// Number of buildings. Default 10 (the paper's Monte-Carlo study uses 5, 10 and 15).
    pub obstacles: usize,
    /// Smallest building width along x and along y, metres. Default 5: the paper's §2.
    pub min_footprint_m: f64,
    /// Largest building width along x and along y, metres. Default 15: ours — the paper gives no
    /// upper bound.
    pub max_footprint_m: f64,
    /// Smallest building height, metres. Default 12: the paper's §2.
    pub min_height_m: f64,
    /// Largest building height, metres. Default 20: ours — up to the map's ceiling.
    pub max_height_m: f64,
    /// Start point, metres. Default `(2.5, 2.5, 1.5)`: ours — a ground-level corner, the centre of
    /// a 1 m cell.
    pub start: Point3<f64>,
    /// Goal point, metres. Default `(57.5, 47.5, 1.5)`: ours — the opposite ground-level corner,
    /// the centre of a 1 m cell.
    pub goal: Point3<f64>,
    /// No building comes closer than this to start or goal (3D distance to the box, which for
    /// buildings standing on the ground is the horizontal distance), metres. Default 1.5: ours —
    /// enough that neither point lies in a building nor in the safety zone of a UAV of the default
    /// radius.
    pub keep_clear_m: f64,
    /// UAV radius used by the connectivity check, metres. Default 0.5: ours.
    pub uav_radius_m: f64,
    /// Grid resolution used by the connectivity check, metres. Default 1: the paper's 1 m grid.
    pub resolution_m: f64,
    /// Most candidate buildings drawn in total, over all retries, before giving up. Default 1000:
    /// ours.
    pub max_attempts: usize,
}

impl Default for UrbanSceneConfig {
    fn default() -> Self {
        Self {
            size_m: [60.0, 50.0, 20.0],
            obstacles: 10,
            min_footprint_m: 5.0,
            max_footprint_m: 15.0,
            min_height_m: 12.0,
            max_height_m: 20.0,
            start: Point3::new(2.5, 2.5, 1.5),
            goal: Point3::new(57.5, 47.5, 1.5),
            keep_clear_m: 1.5,
            uav_radius_m: 0.5,
            resolution_m: 1.0,
            max_attempts: 1000,
        }
    }
}

fn invalid(name: &'static str, reason: String) -> GridError {
    GridError::InvalidSceneParameter { name, reason }
}

/// `Ok` when `value` is finite and `> 0` (`strict`) or `≥ 0`.
fn check_non_negative(name: &'static str, value: f64, strict: bool) -> Result<()> {
    let ok = value.is_finite() && if strict { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        let need = if strict { "> 0" } else { "≥ 0" };
        Err(invalid(
            name,
            format!("must be a finite number {need}, got {value}"),
        ))
    }
}

/// Checks a `[min, max]` range of whole-metre draws with `max ≤ limit`.
fn check_range(
    (min_name, min): (&'static str, f64),
    (max_name, max): (&'static str, f64),
    limit: f64,
    limit_what: &str,
) -> Result<()> {
    check_non_negative(min_name, min, true)?;
    check_non_negative(max_name, max, true)?;
    if min > max {
        return Err(invalid(
            min_name,
            format!("{min} m is more than {max_name} = {max} m"),
        ));
    }
    if min.ceil() > max.floor() {
        return Err(invalid(
            max_name,
            format!("no whole number of metres between {min_name} = {min} and {max_name} = {max}"),
        ));
    }
    if max > limit {
        return Err(invalid(
            max_name,
            format!("{max} m is more than the {limit_what} of {limit} m"),
        ));
    }
    Ok(())
}

impl UrbanSceneConfig {
    /// The map's bounds, `[0, size_m]`.
    fn bounds(&self) -> Aabb {
        Aabb {
            min: Point3::origin(),
            max: Point3::from(self.size_m),
        }
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`GridError::InvalidSceneParameter`] naming the first bad field and its value: a map size
    /// that is not positive and finite (or beyond 1e9 m), footprint or height bounds that are not
    /// positive and finite, reversed, hold no whole number of metres, or exceed the map; a start
    /// or goal outside `[0, size_m)` or not finite; a negative or non-finite keep-clear distance
    /// or UAV radius; a resolution that is not positive and finite or that would make too large a
    /// grid; `max_attempts == 0`.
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
        let [sx, sy, sz] = self.size_m;
        check_range(
            ("min_footprint_m", self.min_footprint_m),
            ("max_footprint_m", self.max_footprint_m),
            sx.min(sy),
            "smaller map side",
        )?;
        check_range(
            ("min_height_m", self.min_height_m),
            ("max_height_m", self.max_height_m),
            sz,
            "map height",
        )?;
        for (name, p) in [("start", &self.start), ("goal", &self.goal)] {
            let inside = (0..3).all(|a| p[a].is_finite() && 0.0 <= p[a] && p[a] < self.size_m[a]);
            if !inside {
                return Err(invalid(
                    name,
                    format!(
                        "({}, {}, {}) m must be finite and inside the map [0, {:?}) m",
                        p.x, p.y, p.z, self.size_m
                    ),
                ));
            }
        }
        check_non_negative("keep_clear_m", self.keep_clear_m, false)?;
        check_non_negative("uav_radius_m", self.uav_radius_m, false)?;
        check_non_negative("resolution_m", self.resolution_m, true)?;
        if let Err(e) = grid_dims(&self.bounds(), self.resolution_m) {
            return Err(invalid(
                "resolution_m",
                format!(
                    "{} m over a {:?} m map: {e}",
                    self.resolution_m, self.size_m
                ),
            ));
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

impl Scene {
    /// The paper's random urban scene: `config.obstacles` box buildings standing on the ground of
    /// the map `[0, size_m]`, drawn from `seed`.
    ///
    /// Each candidate building has whole-metre widths along x and y in
    /// `[min_footprint_m, max_footprint_m]`, a whole-metre height in `[min_height_m,
    /// max_height_m]`, and a whole-metre position such that it lies inside the map, its base at
    /// z = 0. Draws are integer draws from `ChaCha8Rng::seed_from_u64(seed)`, so a seed gives the
    /// same scene on every machine. A candidate closer than `keep_clear_m` to start or goal is
    /// redrawn. Buildings may overlap each other (neighbouring buildings merge, as in a city).
    ///
    /// Once all are placed, start and goal must be free and 6-connected through free cells of
    /// exactly the grid a planner searches: the scene rasterised at `resolution_m`, then
    /// [`VoxelGrid::inflate`]d by `uav_radius_m`. Without corner cutting, 6-connectivity is the
    /// planner's reachability, so the guarantee is exact. If they are not connected, the whole
    /// scene is drawn again, the random stream continuing (so still deterministic).
    ///
    /// ```
    /// use dastar_grid::{Scene, UrbanSceneConfig};
    ///
    /// let config = UrbanSceneConfig { obstacles: 15, ..UrbanSceneConfig::default() };
    /// let scene = Scene::random_urban(&config, 7)?;
    /// assert_eq!(scene.obstacles().len(), 15);
    /// assert_eq!(scene, Scene::random_urban(&config, 7)?, "same seed, same scene");
    /// for b in scene.obstacles() {
    ///     assert_eq!(b.min.z, 0.0);
    ///     assert!(b.extent().x >= 5.0 && b.extent().y >= 5.0 && b.extent().z >= 12.0);
    ///     assert!(b.distance_to(&config.start) >= 1.5 && b.distance_to(&config.goal) >= 1.5);
    /// }
    /// let grid = scene.voxelize(1.0)?;
    /// assert!(!grid.is_occupied(grid.world_to_cell(config.start)?));
    /// # Ok::<(), dastar_grid::GridError>(())
    /// ```
    ///
    /// # Errors
    /// [`GridError::InvalidSceneParameter`] from [`UrbanSceneConfig::validate`];
    /// [`GridError::SceneGenerationFailed`] when `max_attempts` candidate draws did not give a
    /// valid scene (for example when the buildings asked for cannot keep clear of start and goal,
    /// or always wall them apart).
    pub fn random_urban(config: &UrbanSceneConfig, seed: u64) -> Result<Scene> {
        config.validate()?;
        let bounds = config.bounds();
        let [sx, sy, _] = config.size_m;
        // Validated: each range holds at least one whole number, and max ≤ the map.
        let footprint = (
            config.min_footprint_m.ceil() as u32,
            config.max_footprint_m.floor() as u32,
        );
        let height = (
            config.min_height_m.ceil() as u32,
            config.max_height_m.floor() as u32,
        );
        let (map_x, map_y) = (sx.floor() as u32, sy.floor() as u32);
        debug_assert!(footprint.0 <= footprint.1 && footprint.1 <= map_x.min(map_y));
        debug_assert!(height.0 <= height.1);

        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut obstacles = Vec::with_capacity(config.obstacles);
        let mut search = FloodFill::default();
        let mut attempts = 0usize;
        let failed = |attempts| GridError::SceneGenerationFailed {
            obstacles: config.obstacles,
            attempts,
            seed,
        };
        loop {
            obstacles.clear();
            while obstacles.len() < config.obstacles {
                if attempts == config.max_attempts {
                    return Err(failed(attempts));
                }
                attempts += 1;
                let wx = rng.random_range(footprint.0..=footprint.1);
                let wy = rng.random_range(footprint.0..=footprint.1);
                let h = rng.random_range(height.0..=height.1);
                let x0 = rng.random_range(0..=map_x - wx);
                let y0 = rng.random_range(0..=map_y - wy);
                let candidate = Aabb {
                    min: Point3::new(f64::from(x0), f64::from(y0), 0.0),
                    max: Point3::new(f64::from(x0 + wx), f64::from(y0 + wy), f64::from(h)),
                };
                if candidate.distance_to(&config.start) >= config.keep_clear_m
                    && candidate.distance_to(&config.goal) >= config.keep_clear_m
                {
                    obstacles.push(candidate);
                }
            }
            // The grid the planner will search: the scene rasterised, then its safety zone.
            let grid = rasterize(&bounds, &obstacles, config.resolution_m)?
                .inflate(config.uav_radius_m)?;
            if search.connects(&grid, config.start, config.goal)? {
                return Scene::new(bounds, obstacles);
            }
            if config.obstacles == 0 {
                // Nothing to redraw: never loop on a scene that cannot change.
                return Err(failed(attempts));
            }
        }
    }
}

/// [`Scene::random_urban`] with [`UrbanSceneConfig::default`] (the paper's map) and `obstacles`
/// buildings.
///
/// # Errors
/// As [`Scene::random_urban`].
pub fn paper_scene(obstacles: usize, seed: u64) -> Result<Scene> {
    Scene::random_urban(
        &UrbanSceneConfig {
            obstacles,
            ..UrbanSceneConfig::default()
        },
        seed,
    )
}

/// A 6-connected breadth-first flood fill whose buffers are reused between calls.
#[derive(Default)]
struct FloodFill {
    visited: Vec<bool>,
    queue: Vec<u32>,
}

impl FloodFill {
    /// Whether the cells holding `start` and `goal` are free and joined by face-adjacent free
    /// cells of `grid`.
    fn connects(
        &mut self,
        grid: &VoxelGrid,
        start: Point3<f64>,
        goal: Point3<f64>,
    ) -> Result<bool> {
        let s = grid.flat_index_unchecked(grid.world_to_cell(start)?);
        let g = grid.flat_index_unchecked(grid.world_to_cell(goal)?);
        if grid.is_occupied_flat(s) || grid.is_occupied_flat(g) {
            return Ok(false);
        }
        let [nx, ny, nz] = grid.dims().map(|d| d as usize);
        let layer = nx * ny;
        self.visited.clear();
        self.visited.resize(grid.cell_count(), false);
        self.queue.clear();
        self.visited[s] = true;
        self.queue.push(s as u32);
        let mut head = 0;
        while let Some(&f) = self.queue.get(head) {
            head += 1;
            let f = f as usize;
            if f == g {
                return Ok(true);
            }
            let (i, j, k) = (f % nx, (f / nx) % ny, f / layer);
            let neighbours = [
                (i > 0).then(|| f - 1),
                (i + 1 < nx).then(|| f + 1),
                (j > 0).then(|| f - nx),
                (j + 1 < ny).then(|| f + nx),
                (k > 0).then(|| f - layer),
                (k + 1 < nz).then(|| f + layer),
            ];
            for n in neighbours.into_iter().flatten() {
                if !self.visited[n] && !grid.is_occupied_flat(n) {
                    self.visited[n] = true;
                    // Grids have at most MAX_CELLS = u32::MAX cells, so flat indices fit.
                    self.queue.push(n as u32);
                }
            }
        }
        Ok(false)
    }
}

#[cfg(test)]
// Buildings have whole-metre corners, exact in f64, and the stream is pinned bit for bit.
#[expect(clippy::float_cmp, reason = "whole-metre corners are exact in f64")]
mod tests {
    use super::*;
    use crate::GridIndex;

    fn arrays(scene: &Scene) -> Vec<[f64; 6]> {
        scene.obstacles().iter().map(Aabb::to_array).collect()
    }

    /// Independent of `FloodFill`: a plain BFS over `GridIndex` neighbours.
    fn connected(grid: &VoxelGrid, a: GridIndex, b: GridIndex) -> bool {
        if grid.is_occupied(a) || grid.is_occupied(b) {
            return false;
        }
        let mut seen = std::collections::HashSet::from([a]);
        let mut queue = std::collections::VecDeque::from([a]);
        while let Some(c) = queue.pop_front() {
            if c == b {
                return true;
            }
            let steps: [[i64; 3]; 6] = [
                [1, 0, 0],
                [-1, 0, 0],
                [0, 1, 0],
                [0, -1, 0],
                [0, 0, 1],
                [0, 0, -1],
            ];
            for d in steps {
                let n = [
                    i64::from(c.i) + d[0],
                    i64::from(c.j) + d[1],
                    i64::from(c.k) + d[2],
                ];
                if n.iter().any(|&v| v < 0) {
                    continue;
                }
                let n = GridIndex::new(n[0] as u32, n[1] as u32, n[2] as u32);
                if !grid.is_occupied(n) && seen.insert(n) {
                    queue.push_back(n);
                }
            }
        }
        false
    }

    fn assert_invalid(config: &UrbanSceneConfig, field: &str) {
        match config.validate() {
            Err(GridError::InvalidSceneParameter { name, reason }) => {
                assert_eq!(name, field, "{reason}");
            }
            other => panic!("expected InvalidSceneParameter for {field}, got {other:?}"),
        }
        assert!(matches!(
            Scene::random_urban(config, 0),
            Err(GridError::InvalidSceneParameter { .. })
        ));
    }

    fn with(f: impl FnOnce(&mut UrbanSceneConfig)) -> UrbanSceneConfig {
        let mut c = UrbanSceneConfig::default();
        f(&mut c);
        c
    }

    #[test]
    fn defaults_are_valid_and_the_papers() {
        let c = UrbanSceneConfig::default();
        c.validate().unwrap();
        assert_eq!(c.size_m, [60.0, 50.0, 20.0]);
        assert_eq!(
            (c.min_footprint_m, c.min_height_m, c.resolution_m),
            (5.0, 12.0, 1.0)
        );
    }

    #[test]
    fn same_seed_same_scene_and_different_seeds_differ() {
        for n in [5, 10, 15] {
            let a = paper_scene(n, 42).unwrap();
            assert_eq!(arrays(&a), arrays(&paper_scene(n, 42).unwrap()));
            assert_ne!(arrays(&a), arrays(&paper_scene(n, 43).unwrap()));
        }
    }

    #[test]
    fn golden_first_obstacle_of_seed_0() {
        // Pins the portable random stream (ChaCha8, integer draws in a fixed order): if this
        // changes, every published seed now names a different map.
        let scene = paper_scene(10, 0).unwrap();
        assert_eq!(
            scene.obstacles()[0].to_array(),
            [22.0, 19.0, 0.0, 34.0, 31.0, 18.0]
        );
    }

    #[test]
    fn obstacles_follow_the_papers_rules_and_keep_start_and_goal_reachable() {
        let c = UrbanSceneConfig::default();
        for n in [5, 10, 15] {
            for seed in 0..50 {
                let scene = paper_scene(n, seed).unwrap();
                assert_eq!(scene.obstacles().len(), n);
                assert_eq!(scene.bounds().to_array(), [0.0, 0.0, 0.0, 60.0, 50.0, 20.0]);
                for b in scene.obstacles() {
                    let e = b.extent();
                    assert!(e.x >= 5.0 && e.y >= 5.0 && e.z >= 12.0, "{b:?}");
                    assert!(e.x <= 15.0 && e.y <= 15.0 && e.z <= 20.0, "{b:?}");
                    assert_eq!(b.min.z, 0.0, "stands on the ground: {b:?}");
                    assert!(scene.bounds().contains(&b.min) && scene.bounds().contains(&b.max));
                    assert!(b.distance_to(&c.start) >= c.keep_clear_m, "{b:?}");
                    assert!(b.distance_to(&c.goal) >= c.keep_clear_m, "{b:?}");
                }
                let raw = scene.voxelize(1.0).unwrap();
                let grown: Vec<Aabb> = scene.obstacles().iter().map(|o| o.grown(0.5)).collect();
                let safe = Scene::new(*scene.bounds(), grown)
                    .unwrap()
                    .voxelize(1.0)
                    .unwrap();
                for grid in [&raw, &safe] {
                    let s = grid.world_to_cell(c.start).unwrap();
                    let g = grid.world_to_cell(c.goal).unwrap();
                    assert!(connected(grid, s, g), "{n} obstacles, seed {seed}");
                }
            }
        }
    }

    #[test]
    fn buildings_that_always_wall_start_off_from_goal_fail_cleanly() {
        // Every building spans the full 50 m width and the full height: a wall between start and
        // goal, so every scene is rejected until the attempts run out.
        let c = with(|c| {
            c.obstacles = 1;
            c.min_footprint_m = 50.0;
            c.max_footprint_m = 50.0;
            c.min_height_m = 20.0;
        });
        let err = Scene::random_urban(&c, 3).unwrap_err();
        assert!(
            matches!(
                err,
                GridError::SceneGenerationFailed {
                    obstacles: 1,
                    attempts: 1000,
                    seed: 3
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn keep_clear_larger_than_the_map_fails_cleanly() {
        let c = with(|c| c.keep_clear_m = 100.0);
        let err = Scene::random_urban(&c, 0).unwrap_err();
        assert!(
            matches!(err, GridError::SceneGenerationFailed { attempts: 1000, .. }),
            "{err}"
        );
        assert!(
            Scene::random_urban(&with(|c| c.obstacles = 0), 0)
                .unwrap()
                .obstacles()
                .is_empty()
        );
    }

    #[test]
    fn non_finite_or_non_positive_size_is_refused() {
        for s in [0.0, -60.0, f64::NAN, f64::INFINITY, 1e12] {
            assert_invalid(&with(|c| c.size_m[1] = s), "size_m");
        }
    }

    #[test]
    fn bad_footprint_bounds_are_refused() {
        assert_invalid(&with(|c| c.min_footprint_m = 0.0), "min_footprint_m");
        assert_invalid(&with(|c| c.min_footprint_m = f64::NAN), "min_footprint_m");
        assert_invalid(
            &with(|c| c.max_footprint_m = f64::INFINITY),
            "max_footprint_m",
        );
        assert_invalid(&with(|c| c.min_footprint_m = 16.0), "min_footprint_m");
        assert_invalid(
            &with(|c| (c.min_footprint_m, c.max_footprint_m) = (5.2, 5.8)),
            "max_footprint_m",
        );
    }

    #[test]
    fn footprint_larger_than_the_map_is_refused() {
        assert_invalid(&with(|c| c.max_footprint_m = 55.0), "max_footprint_m");
    }

    #[test]
    fn bad_height_bounds_are_refused() {
        assert_invalid(&with(|c| c.min_height_m = -1.0), "min_height_m");
        assert_invalid(&with(|c| c.min_height_m = 21.0), "min_height_m");
        assert_invalid(&with(|c| c.max_height_m = 25.0), "max_height_m");
    }

    #[test]
    fn start_or_goal_outside_the_map_or_not_finite_is_refused() {
        assert_invalid(&with(|c| c.start.x = -0.5), "start");
        assert_invalid(&with(|c| c.start.z = f64::NAN), "start");
        assert_invalid(&with(|c| c.goal.y = 50.0), "goal");
        assert_invalid(&with(|c| c.goal.x = f64::INFINITY), "goal");
    }

    #[test]
    fn negative_keep_clear_is_refused() {
        assert_invalid(&with(|c| c.keep_clear_m = -1.0), "keep_clear_m");
        assert_invalid(&with(|c| c.keep_clear_m = f64::NAN), "keep_clear_m");
    }

    #[test]
    fn negative_uav_radius_is_refused() {
        assert_invalid(&with(|c| c.uav_radius_m = -0.1), "uav_radius_m");
    }

    #[test]
    fn bad_resolution_is_refused() {
        for r in [0.0, -1.0, f64::NAN, 1e-9] {
            assert_invalid(&with(|c| c.resolution_m = r), "resolution_m");
        }
    }

    #[test]
    fn zero_attempts_is_refused() {
        assert_invalid(&with(|c| c.max_attempts = 0), "max_attempts");
    }
}
