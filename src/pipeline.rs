//! The end-to-end path generator (DESIGN.md, decision 8): scene or grid → safety zone →
//! Density-A* → simplification → density-weighted NURBS → certification against the obstacles →
//! time-optimal speed profile.
//!
//! A [`Pipeline`] holds what every query on one map shares — the inflated grid, a reusable
//! [`Planner`] and the [`ObstacleWorld`] of the raw obstacles — and answers queries with
//! [`Pipeline::run`] (every stage) or [`Pipeline::run_without_speed_profile`] (the path generator
//! alone, as the paper's Table 2 times it). Every stage's output is in the result.
//!
//! # The certification loop
//!
//! The smoothed curve is sampled evenly in arc length ([`PipelineConfig::certify_spacing_m`]) and
//! the UAV sphere is swept along the samples through the raw obstacles
//! ([`ObstacleWorld::certify`]). On a collision the mobility setting α is raised step by step
//! ([`PipelineConfig::alpha_step`], up to [`PipelineConfig::max_alpha`]) and the curve re-fitted;
//! if it still collides at the top of that ladder, one dropped path node is put back as a control
//! point near the collision and the ladder starts again from the configured α, up to
//! [`PipelineConfig::max_refinements`] times. If nothing works the query fails with
//! [`Error::Uncertifiable`]: an uncertified curve is never returned.
//!
//! ```
//! use dastar::pipeline::{Pipeline, PipelineConfig};
//! use dastar::prelude::*;
//!
//! // The paper's 60×50×20 m city with 10 buildings, seed 3.
//! let scene = dastar::grid::paper_scene(10, 3)?;
//! let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default())?;
//! let ends = UrbanSceneConfig::default();
//! let result = pipeline.run(ends.start, ends.goal)?;
//!
//! assert!(result.certificate.is_clear());
//! // Smoothing shortens the grid path; the curve keeps the UAV radius from every building.
//! assert!(result.curve.arc_length() < result.raw.length_m);
//! for p in &result.samples {
//!     for b in scene.obstacles() {
//!         assert!(b.distance_to(p) >= 0.5);
//!     }
//! }
//! // The speed profile starts and ends at rest and respects v_max.
//! let v_max = pipeline.config().speed.v_max_mps;
//! assert!(result.trajectory.velocity[0].norm() < 1e-6);
//! assert!(result.trajectory.max_speed_mps() <= v_max * (1.0 + 1e-3));
//! # Ok::<(), dastar::Error>(())
//! ```

use std::time::{Duration, Instant};

use dastar_grid::{Certificate, ObstacleWorld, Scene, VoxelGrid};
use dastar_nurbs::{NurbsCurve, SmoothingConfig, SpeedLimits, Trajectory, time_optimal};
use dastar_planner::{PlannedPath, Planner, PlannerConfig, SimplifyConfig, Waypoints, simplify};
use nalgebra::Point3;

use crate::{Error, Result};

/// The most samples one certification uses; past it the spacing grows (and the chord margin
/// with it, so the certificate stays sound). 2²² samples is 420 km of curve at 0.1 m.
pub const MAX_CERTIFY_SAMPLES: usize = 1 << 22;

/// The most mobility settings one certification tries (see [`PipelineConfig::alpha_step`]).
pub const MAX_ALPHA_RUNGS: f64 = 1000.0;

/// Relative slack on the arc length between two samples in the chord margin: covers the
/// arc-length quadrature's 1e-9 relative tolerance with room to spare.
const ARC_LENGTH_SLACK: f64 = 1e-7;

/// How a [`Pipeline`] turns a map and two points into a certified curve and a speed profile.
///
/// Public fields; [`PipelineConfig::validate`] checks them all (and [`Pipeline::from_scene`] /
/// [`Pipeline::from_grid`] call it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineConfig {
    /// UAV radius, metres: the safety zone added to the obstacles before planning, and the radius
    /// of the sphere swept along the curve for certification.
    pub uav_radius_m: f64,
    /// Cell size, metres, at which [`Pipeline::from_scene`] voxelizes a scene. Ignored by
    /// [`Pipeline::from_grid`], which keeps the grid's own resolution.
    pub resolution_m: f64,
    /// The search.
    pub planner: PlannerConfig,
    /// Waypoint selection (the paper's §2.2.1 plus line of sight on the inflated grid).
    pub simplify: SimplifyConfig,
    /// The NURBS fit; its `alpha` is the first mobility setting tried.
    pub smoothing: SmoothingConfig,
    /// Limits and discretisation of the time-optimal speed profile.
    pub speed: SpeedLimits,
    /// Arc-length spacing, metres, of the curve samples handed to the certification.
    pub certify_spacing_m: f64,
    /// How much α grows per re-fit after a collision.
    pub alpha_step: f64,
    /// The highest α tried before control points are inserted, in `[smoothing.alpha, 1]`; equal
    /// to `smoothing.alpha` to keep α fixed.
    pub max_alpha: f64,
    /// How many control points may be inserted (one per refinement) before giving up; 0 turns
    /// refinement off.
    pub max_refinements: usize,
    /// Bound the curve's curvature by the clearance at its waypoints
    /// ([`dastar_nurbs::clearance_curvature_bound`] with each waypoint's distance to the nearest
    /// obstacle minus `uav_radius_m`; the tighter of that and `smoothing.max_curvature_per_m`).
    /// `false` keeps Eq. 8's weights (and only `smoothing.max_curvature_per_m`, if set).
    pub bound_curvature: bool,
}

impl Default for PipelineConfig {
    /// - `uav_radius_m = 0.5`: ours; the radius the paper's map set-up uses throughout
    ///   ([`dastar_grid::UrbanSceneConfig`]'s default).
    /// - `resolution_m = 1.0`: the paper's 1 m grid (§2).
    /// - `planner = PlannerConfig::density_aware()`: DA* that scales — the paper's Table 1
    ///   penalties charged on edges under a weighted A* whose cost is at most 1.5× the optimal
    ///   penalised cost. [`PipelineConfig::paper`] uses the paper's Eq. 5 as printed.
    /// - `simplify = SimplifyConfig::default()`: its documented thresholds; its extra
    ///   `uav_radius_m` stays 0 because the grid is already inflated.
    /// - `smoothing = SmoothingConfig::default()`: cubic, α = 0.5, Eq. 8's `w_low = 0.5`,
    ///   `w_high = 10` (Table 1).
    /// - `speed = SpeedLimits::default()`: `v_max = 5 m/s` (the paper's Table 3), `a_max = 2 m/s²`
    ///   (ours).
    /// - `certify_spacing_m = 0.1`: ours; a tenth of a cell, so the chord between two samples
    ///   strays from a curve of curvature κ by at most κ·0.01/8 m (1.25 mm at κ = 1/m).
    /// - `alpha_step = 0.1`, `max_alpha = 1.0`: ours; six fits from the default α = 0.5 to
    ///   α = 1, the top of Eq. 8's range ("α can be increased", §2.2.2).
    /// - `max_refinements = 8`: ours; each inserts one control point, and on the paper's maps a
    ///   collision that survives α = 1 is fixed by one or two.
    /// - `bound_curvature = true`: a reference a vehicle can turn (issue 10); Eq. 8 alone leaves
    ///   near-corners with curvature up to about 115 m⁻¹ on the paper's maps.
    fn default() -> Self {
        Self {
            uav_radius_m: 0.5,
            resolution_m: 1.0,
            planner: PlannerConfig::density_aware(),
            simplify: SimplifyConfig::default(),
            smoothing: SmoothingConfig::default(),
            speed: SpeedLimits::default(),
            certify_spacing_m: 0.1,
            alpha_step: 0.1,
            max_alpha: 1.0,
            max_refinements: 8,
            bound_curvature: true,
        }
    }
}

impl PipelineConfig {
    /// [`PipelineConfig::default`] with the paper's DA* as printed
    /// ([`PlannerConfig::paper_density`]: Eq. 5, penalties in the heuristic), as the `dastar
    /// reproduce` commands run it.
    pub fn paper() -> Self {
        Self {
            planner: PlannerConfig::paper_density(),
            ..Self::default()
        }
    }

    /// Checks every field, the nested configurations included.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the field: `uav_radius_m` must be finite and ≥ 0,
    /// `resolution_m`, `certify_spacing_m` and `alpha_step` finite and > 0, `max_alpha` in
    /// `[smoothing.alpha, 1]`. [`Error::Plan`] for an invalid `planner` or `simplify`,
    /// [`Error::Nurbs`] for an invalid `smoothing` or `speed` (each naming its own field).
    pub fn validate(&self) -> Result<()> {
        let bad = |field, reason| Err(Error::InvalidConfig { field, reason });
        if !(self.uav_radius_m.is_finite() && self.uav_radius_m >= 0.0) {
            return bad(
                "uav_radius_m",
                format!(
                    "must be a finite number of metres ≥ 0, got {}",
                    self.uav_radius_m
                ),
            );
        }
        for (field, value) in [
            ("resolution_m", self.resolution_m),
            ("certify_spacing_m", self.certify_spacing_m),
            ("alpha_step", self.alpha_step),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return bad(field, format!("must be finite and > 0, got {value}"));
            }
        }
        self.planner.validate()?;
        self.simplify.validate()?;
        self.smoothing.validate()?;
        self.speed.validate()?;
        if !(self.max_alpha >= self.smoothing.alpha && self.max_alpha <= 1.0) {
            return bad(
                "max_alpha",
                format!(
                    "must lie in [smoothing.alpha, 1] = [{}, 1], got {}",
                    self.smoothing.alpha, self.max_alpha
                ),
            );
        }
        // A step too small for the range would make the ladder endless (or absurdly long).
        let rungs = (self.max_alpha - self.smoothing.alpha) / self.alpha_step;
        if rungs > MAX_ALPHA_RUNGS {
            return bad(
                "alpha_step",
                format!(
                    "gives {rungs:.0} mobility settings between smoothing.alpha and max_alpha; at most {MAX_ALPHA_RUNGS} are allowed, got {}",
                    self.alpha_step
                ),
            );
        }
        Ok(())
    }

    /// The mobility settings tried in order: `smoothing.alpha`, then up by `alpha_step` while
    /// below `max_alpha`, then `max_alpha` itself (once, even when a step lands on it).
    pub fn alpha_ladder(&self) -> Vec<f64> {
        let first = self.smoothing.alpha;
        let mut ladder = vec![first];
        if !(self.alpha_step > 0.0 && self.max_alpha > first) {
            return ladder;
        }
        // Steps counted from `first`, so rounding does not accumulate; a step within 1e-9 of the
        // top is the top.
        for k in 1usize.. {
            let alpha = first + k as f64 * self.alpha_step;
            if alpha >= self.max_alpha - 1e-9 {
                break;
            }
            ladder.push(alpha);
        }
        ladder.push(self.max_alpha);
        ladder
    }
}

/// Wall time of each stage of one query. Stages that ran several times (re-fits, repeated
/// certifications) are summed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StageTimings {
    /// The Density-A* search ([`dastar_planner::SearchStats::elapsed`] as measured around it).
    pub plan: Duration,
    /// Waypoint selection and its line-of-sight repair.
    pub simplify: Duration,
    /// Every NURBS fit, its arc-length sampling and curvature check, and control-point insertion.
    pub fit: Duration,
    /// Every certification sweep.
    pub certify: Duration,
    /// The time-optimal speed profile; zero when it was not computed.
    pub speed: Duration,
}

impl StageTimings {
    /// The sum of all stages.
    pub fn total(&self) -> Duration {
        self.plan + self.simplify + self.fit + self.certify + self.speed
    }

    /// Everything after the search: simplification, fitting, certification and the speed profile
    /// (the "path interpolation process" the paper adds to the search, §4, Figure 11).
    pub fn path_generation(&self) -> Duration {
        self.simplify + self.fit + self.certify + self.speed
    }
}

/// A certified smooth curve and every stage that led to it: the output of
/// [`Pipeline::run_without_speed_profile`] and [`Pipeline::smooth_path`].
#[derive(Clone, Debug)]
pub struct CertifiedPath {
    /// The Density-A* path on the inflated grid.
    pub raw: PlannedPath,
    /// The control points of [`curve`](Self::curve): the simplified waypoints plus any nodes
    /// of `raw` that refinement put back (`source_index` says which node each one is).
    pub waypoints: Waypoints,
    /// The certified curve.
    pub curve: NurbsCurve,
    /// The curve points that were certified, evenly spaced in arc length, both ends included.
    pub samples: Vec<Point3<f64>>,
    /// The certification of `samples` (always [`Certificate::Clear`]; its clearance is the raw
    /// distance from the polyline through the samples to the nearest obstacle, exact along
    /// every segment, with where it occurs).
    pub certificate: Certificate,
    /// The sphere radius the samples were certified with, metres: `uav_radius_m` plus the chord
    /// margin `max ½·√(Δs² − |b − a|²)` over consecutive samples `a`, `b` (Δs the arc length
    /// between them). A curve of length Δs from `a` to `b` lies inside the ellipsoid with foci
    /// `a`, `b` and major axis Δs, so it never strays farther than that from the segment: the
    /// whole curve, not only its samples, keeps `uav_radius_m` clear, whatever its curvature.
    pub certified_radius_m: f64,
    /// The mobility setting of the certified curve.
    pub alpha_used: f64,
    /// How many control points were inserted.
    pub refinements: usize,
    /// Wall time per stage (`speed` is zero).
    pub timings: StageTimings,
}

/// Every stage's output of one [`Pipeline::run`].
#[derive(Clone, Debug)]
pub struct PipelineResult {
    /// The Density-A* path on the inflated grid.
    pub raw: PlannedPath,
    /// The control points of [`curve`](Self::curve) (see [`CertifiedPath::waypoints`]).
    pub waypoints: Waypoints,
    /// The certified curve.
    pub curve: NurbsCurve,
    /// The curve points that were certified, evenly spaced in arc length.
    pub samples: Vec<Point3<f64>>,
    /// The certification of `samples` (always clear).
    pub certificate: Certificate,
    /// The certification radius, metres (see [`CertifiedPath::certified_radius_m`]).
    pub certified_radius_m: f64,
    /// The minimum-time traversal of `curve`, at rest at both ends.
    pub trajectory: Trajectory,
    /// The mobility setting of the certified curve.
    pub alpha_used: f64,
    /// How many control points were inserted.
    pub refinements: usize,
    /// Wall time per stage.
    pub timings: StageTimings,
}

impl PipelineResult {
    /// Joins a certified path with its speed profile and the profile's wall time.
    fn new(path: CertifiedPath, trajectory: Trajectory, speed: Duration) -> Self {
        let CertifiedPath {
            raw,
            waypoints,
            curve,
            samples,
            certificate,
            certified_radius_m,
            alpha_used,
            refinements,
            mut timings,
        } = path;
        timings.speed = speed;
        Self {
            raw,
            waypoints,
            curve,
            samples,
            certificate,
            certified_radius_m,
            trajectory,
            alpha_used,
            refinements,
            timings,
        }
    }
}

/// The path generator on one map: reuse it for many queries.
///
/// See the [module documentation](self) for the stages and an example.
#[derive(Debug)]
pub struct Pipeline {
    config: PipelineConfig,
    /// Owns the inflated grid.
    planner: Planner,
    /// The raw obstacles, for certification.
    world: ObstacleWorld,
}

/// Buffers of one fit-and-certify attempt.
struct Attempt {
    curve: NurbsCurve,
    params: Vec<f64>,
    samples: Vec<Point3<f64>>,
    radius_m: f64,
}

impl Pipeline {
    /// A pipeline on a scene of box obstacles: the scene is voxelized at `resolution_m`, the grid
    /// inflated by `uav_radius_m` for the search, and the curve certified against the scene's
    /// boxes themselves.
    ///
    /// # Errors
    /// The errors of [`PipelineConfig::validate`], then [`Error::Grid`] if voxelizing or
    /// inflating fails, [`Error::Plan`] if the planner cannot be built.
    pub fn from_scene(scene: &Scene, config: PipelineConfig) -> Result<Self> {
        config.validate()?;
        let grid = scene.voxelize(config.resolution_m)?;
        let world = ObstacleWorld::from_scene(scene)?;
        Self::build(&grid, world, config)
    }

    /// A pipeline on a grid of raw occupancy (no safety zone yet): the grid is inflated by
    /// `uav_radius_m` for the search, and the curve certified against the raw grid's occupied
    /// cells merged into boxes ([`ObstacleWorld::from_grid`]). `config.resolution_m` is not used.
    ///
    /// # Errors
    /// As [`Pipeline::from_scene`].
    pub fn from_grid(raw: &VoxelGrid, config: PipelineConfig) -> Result<Self> {
        config.validate()?;
        let world = ObstacleWorld::from_grid(raw)?;
        Self::build(raw, world, config)
    }

    fn build(raw: &VoxelGrid, world: ObstacleWorld, config: PipelineConfig) -> Result<Self> {
        let inflated = raw.inflate(config.uav_radius_m)?;
        let planner = Planner::new(&inflated, config.planner)?;
        Ok(Self {
            config,
            planner,
            world,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PipelineConfig {
        &self.config
    }

    /// The inflated grid the planner searches and the simplification checks.
    pub fn grid(&self) -> &VoxelGrid {
        self.planner.grid()
    }

    /// The raw obstacles curves are certified against.
    pub fn world(&self) -> &ObstacleWorld {
        &self.world
    }

    /// Every stage: plan, simplify, fit, certify (with α raising and refinement), and the
    /// time-optimal speed profile over the certified curve.
    ///
    /// # Errors
    /// As [`Pipeline::run_without_speed_profile`], and [`Error::Nurbs`] when the speed-profile
    /// solver fails ([`dastar_nurbs::NurbsError::SolverFailed`]).
    pub fn run(&mut self, start: Point3<f64>, goal: Point3<f64>) -> Result<PipelineResult> {
        let path = self.run_without_speed_profile(start, goal)?;
        let clock = Instant::now();
        let trajectory = self.speed_profile(&path.curve)?;
        Ok(PipelineResult::new(path, trajectory, clock.elapsed()))
    }

    /// The path generator without the speed profile: plan from the cell holding `start` to the
    /// cell holding `goal` (world points, metres), then [`smooth_path`](Self::smooth_path).
    ///
    /// # Errors
    /// [`Error::Plan`] when the search fails (a point outside the map or in the safety zone, an
    /// unreachable goal, an exhausted budget); then as [`Pipeline::smooth_path`].
    pub fn run_without_speed_profile(
        &mut self,
        start: Point3<f64>,
        goal: Point3<f64>,
    ) -> Result<CertifiedPath> {
        let clock = Instant::now();
        let raw = self.planner.plan_world(start, goal)?;
        let plan = clock.elapsed();
        let mut path = self.smooth_path(raw)?;
        path.timings.plan = plan;
        Ok(path)
    }

    /// Simplify, fit and certify a path planned on [`grid`](Self::grid) (normally by this
    /// pipeline; `timings.plan` is left zero).
    ///
    /// Fits the curve at each α of [`PipelineConfig::alpha_ladder`] until one certifies. When
    /// the top of the ladder still collides, the node of `raw` halfway between the two waypoints
    /// around the collision is inserted as a control point (the nearest span, within the curve's
    /// degree of it, that has a dropped node; on a grid path those nodes lie on the straight leg
    /// between the waypoints, so the curve is pulled onto the collision-free polyline) and the
    /// ladder starts again from the configured α.
    ///
    /// # Errors
    /// - [`Error::StartIsGoal`] for a path of one node.
    /// - [`Error::Uncertifiable`] when no α of the ladder certifies after `max_refinements`
    ///   insertions, or earlier when no span near the collision has a node left to insert; it
    ///   reports the last collision.
    /// - [`Error::Plan`] for a malformed path, [`Error::Nurbs`] / [`Error::Grid`] from the fit or
    ///   the certification (for example coinciding waypoints in a hand-made path).
    pub fn smooth_path(&self, raw: PlannedPath) -> Result<CertifiedPath> {
        if raw.points.len() < 2 {
            return Err(Error::StartIsGoal {
                point: raw.points.first().copied().unwrap_or_else(Point3::origin),
            });
        }
        let mut timings = StageTimings::default();
        let clock = Instant::now();
        let mut waypoints = simplify(&raw, self.grid(), &self.config.simplify)?;
        timings.simplify = clock.elapsed();

        let ladder = self.config.alpha_ladder();
        let mut refinements = 0;
        loop {
            let mut last = None;
            for &alpha in &ladder {
                let attempt = self.fit(&waypoints, alpha, &mut timings)?;
                let clock = Instant::now();
                let certificate = self.world.certify(&attempt.samples, attempt.radius_m)?;
                timings.certify += clock.elapsed();
                match certificate {
                    Certificate::Clear { .. } => {
                        return Ok(CertifiedPath {
                            raw,
                            waypoints,
                            curve: attempt.curve,
                            samples: attempt.samples,
                            certificate,
                            certified_radius_m: attempt.radius_m,
                            alpha_used: alpha,
                            refinements,
                            timings,
                        });
                    }
                    Certificate::Collision {
                        segment_index,
                        parameter,
                        point,
                        obstacle,
                    } => last = Some((attempt, alpha, segment_index, parameter, point, obstacle)),
                }
            }
            let Some((attempt, alpha, segment_index, parameter, point, obstacle)) = last else {
                debug_assert!(false, "the alpha ladder always holds the configured alpha");
                return Err(Error::InvalidConfig {
                    field: "max_alpha",
                    reason: "no mobility setting to try".to_owned(),
                });
            };
            let uncertifiable = Error::Uncertifiable {
                alpha_tried: alpha,
                refinements,
                segment_index,
                point,
                obstacle,
            };
            if refinements >= self.config.max_refinements {
                return Err(uncertifiable);
            }
            let clock = Instant::now();
            // The curve parameter of the first contact, between the two samples around it.
            let (u0, u1) = (
                attempt.params[segment_index],
                attempt.params[(segment_index + 1).min(attempt.params.len() - 1)],
            );
            let u = u0 + (u1 - u0) * parameter;
            let inserted = insert_control_point(&mut waypoints, &raw, &attempt.curve, u);
            timings.fit += clock.elapsed();
            if !inserted {
                return Err(uncertifiable);
            }
            refinements += 1;
        }
    }

    /// The time-optimal speed profile over `curve` under [`PipelineConfig::speed`]
    /// ([`dastar_nurbs::time_optimal`]).
    ///
    /// # Errors
    /// [`Error::Nurbs`] as [`dastar_nurbs::time_optimal`].
    pub fn speed_profile(&self, curve: &NurbsCurve) -> Result<Trajectory> {
        Ok(time_optimal(curve, &self.config.speed)?)
    }

    /// Fits the curve through `waypoints` at `alpha` and samples it for certification.
    fn fit(
        &self,
        waypoints: &Waypoints,
        alpha: f64,
        timings: &mut StageTimings,
    ) -> Result<Attempt> {
        let clock = Instant::now();
        let mut smoothing = SmoothingConfig {
            alpha,
            ..self.config.smoothing
        };
        if self.config.bound_curvature
            && let Some(bound) = self.clearance_bound(&waypoints.points)?
        {
            smoothing.max_curvature_per_m = Some(
                smoothing
                    .max_curvature_per_m
                    .map_or(bound, |given| given.min(bound)),
            );
        }
        let curve = NurbsCurve::from_waypoints(&waypoints.points, &waypoints.d_obs, &smoothing)?;
        let length = curve.arc_length();
        let wanted = (length / self.config.certify_spacing_m).ceil();
        let count = if wanted.is_finite() {
            (wanted as usize)
                .saturating_add(1)
                .clamp(2, MAX_CERTIFY_SAMPLES)
        } else {
            MAX_CERTIFY_SAMPLES
        };
        let params = curve.parameters_by_arc_length(count)?;
        let mut samples = vec![Point3::origin(); count];
        curve.evaluate_into(&params, &mut samples)?;
        let spacing = length / (count - 1) as f64 * (1.0 + ARC_LENGTH_SLACK);
        // The ellipsoid bound (see `certified_radius_m`): exact for any curve, no curvature
        // assumption.
        let margin = samples
            .windows(2)
            .map(|w| {
                0.5 * (spacing * spacing - (w[1] - w[0]).norm_squared())
                    .max(0.0)
                    .sqrt()
            })
            .fold(0.0, f64::max);
        timings.fit += clock.elapsed();
        Ok(Attempt {
            curve,
            params,
            samples,
            radius_m: self.config.uav_radius_m + margin,
        })
    }
}

impl Pipeline {
    /// The curvature bound of [`dastar_nurbs::clearance_curvature_bound`] for `points`, each
    /// waypoint's clearance being its distance to the nearest obstacle minus the UAV radius
    /// (infinite in an empty world).
    fn clearance_bound(&self, points: &[Point3<f64>]) -> Result<Option<f64>> {
        let clearance: Vec<f64> = points
            .iter()
            .map(|p| {
                self.world
                    .distance_to_nearest(p)
                    .map_or(f64::INFINITY, |(d, _)| d - self.config.uav_radius_m)
            })
            .collect();
        Ok(dastar_nurbs::clearance_curvature_bound(points, &clearance)?)
    }
}

/// Puts back one dropped node of `raw` near curve parameter `u`: in the waypoint span that
/// holds `u` (by the control points' Greville abscissae, where each control point pulls hardest),
/// or the nearest span within the curve's degree of it that has a dropped node; the node
/// halfway between the span's ends. Returns whether a node was inserted.
fn insert_control_point(
    waypoints: &mut Waypoints,
    raw: &PlannedPath,
    curve: &NurbsCurve,
    u: f64,
) -> bool {
    let spans = waypoints.len().saturating_sub(1);
    if spans == 0 {
        return false;
    }
    let degree = curve.degree();
    let knots = curve.knots();
    // Greville abscissa of control point i: the mean of knots i+1 ..= i+degree.
    let greville = |i: usize| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64;
    let below = (0..waypoints.len())
        .take_while(|&i| greville(i) <= u)
        .count();
    let centre = below.saturating_sub(1).min(spans - 1);
    let mut order = vec![centre];
    for d in 1..=degree {
        if let Some(s) = centre.checked_sub(d) {
            order.push(s);
        }
        if centre + d < spans {
            order.push(centre + d);
        }
    }
    for span in order {
        let (a, b) = (
            waypoints.source_index[span],
            waypoints.source_index[span + 1],
        );
        if b >= a + 2 {
            let node = a.midpoint(b);
            waypoints.points.insert(span + 1, raw.points[node]);
            waypoints.d_obs.insert(span + 1, raw.d_obs[node]);
            waypoints.source_index.insert(span + 1, node);
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn default_config_is_valid() {
        PipelineConfig::default().validate().unwrap();
    }

    fn field_of(err: &Error) -> &'static str {
        match err {
            Error::InvalidConfig { field, .. } => field,
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }

    #[test]
    fn negative_or_nan_uav_radius_is_rejected() {
        for v in [-0.1, f64::NAN, f64::INFINITY] {
            let c = PipelineConfig {
                uav_radius_m: v,
                ..PipelineConfig::default()
            };
            assert_eq!(field_of(&c.validate().unwrap_err()), "uav_radius_m");
        }
    }

    #[test]
    fn zero_resolution_is_rejected() {
        let c = PipelineConfig {
            resolution_m: 0.0,
            ..PipelineConfig::default()
        };
        assert_eq!(field_of(&c.validate().unwrap_err()), "resolution_m");
    }

    #[test]
    fn zero_certify_spacing_is_rejected() {
        let c = PipelineConfig {
            certify_spacing_m: 0.0,
            ..PipelineConfig::default()
        };
        let err = c.validate().unwrap_err();
        assert_eq!(field_of(&err), "certify_spacing_m");
        assert!(err.to_string().contains("got 0"), "{err}");
    }

    #[test]
    fn a_tiny_alpha_step_is_rejected() {
        let config = PipelineConfig {
            alpha_step: 1e-300,
            ..PipelineConfig::default()
        };
        assert!(matches!(
            config.validate(),
            Err(Error::InvalidConfig {
                field: "alpha_step",
                ..
            })
        ));
    }

    #[test]
    fn non_positive_alpha_step_is_rejected() {
        let c = PipelineConfig {
            alpha_step: -0.1,
            ..PipelineConfig::default()
        };
        assert_eq!(field_of(&c.validate().unwrap_err()), "alpha_step");
    }

    #[test]
    fn max_alpha_outside_its_range_is_rejected() {
        for v in [0.4, 1.1, f64::NAN] {
            let c = PipelineConfig {
                max_alpha: v,
                ..PipelineConfig::default()
            };
            assert_eq!(field_of(&c.validate().unwrap_err()), "max_alpha", "{v}");
        }
    }

    #[test]
    fn nested_configs_are_validated() {
        let c = PipelineConfig {
            planner: PlannerConfig {
                w_obs: -1.0,
                ..PlannerConfig::paper_density()
            },
            ..PipelineConfig::default()
        };
        assert!(matches!(c.validate(), Err(Error::Plan(_))));
        let c = PipelineConfig {
            speed: SpeedLimits {
                v_max_mps: 0.0,
                ..SpeedLimits::default()
            },
            ..PipelineConfig::default()
        };
        let err = c.validate().unwrap_err();
        assert!(matches!(err, Error::Nurbs(_)));
        assert!(err.to_string().contains("v_max_mps"), "{err}");
    }

    #[test]
    fn alpha_ladder_runs_from_alpha_to_max_alpha() {
        let ladder = PipelineConfig::default().alpha_ladder();
        assert_eq!(ladder.len(), 6);
        for (k, a) in ladder.iter().enumerate() {
            assert_relative_eq!(*a, 0.5 + 0.1 * k as f64, epsilon = 1e-12);
        }
        let fixed = PipelineConfig {
            max_alpha: 0.5,
            ..PipelineConfig::default()
        };
        assert_eq!(fixed.alpha_ladder(), vec![0.5]);
        let coarse = PipelineConfig {
            alpha_step: 0.3,
            ..PipelineConfig::default()
        };
        let ladder = coarse.alpha_ladder();
        assert_eq!(ladder.len(), 3);
        assert_relative_eq!(ladder[1], 0.8, epsilon = 1e-12);
        assert_relative_eq!(ladder[2], 1.0);
    }

    #[test]
    fn a_one_node_path_is_start_is_goal() {
        let scene = dastar_grid::paper_scene(5, 0).unwrap();
        let mut pipeline = Pipeline::from_scene(&scene, PipelineConfig::default()).unwrap();
        let p = Point3::new(2.5, 2.5, 1.5);
        let err = pipeline.run(p, p).unwrap_err();
        assert!(matches!(err, Error::StartIsGoal { .. }), "{err:?}");
        assert!(err.to_string().contains("same cell"), "{err}");
    }
}
