//! The end-to-end path generator (`docs/design.md`, decision 8): scene or grid → safety zone →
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
//! ([`ObstacleWorld::certify`]). On a collision the curve is re-fitted at the top of the ladder
//! of mobility settings α ([`PipelineConfig::alpha_step`] up to [`PipelineConfig::max_alpha`]):
//! if that curve is clear, the lowest α whose curve certifies is kept; if it still touches,
//! every place where it touches gets a dropped path node back as a control point, and the round
//! starts again at the top, up to [`PipelineConfig::max_refinements`] rounds. An uncertified
//! curve is never returned.
//!
//! The top of the ladder is swept whole, since its contacts place the control points. Below it,
//! the samples are swept in chunks as they are taken, with the chord margin of the samples so
//! far (never above the final one): a chunk that touches proves the curve collides, and the rest
//! of a long curve is not sampled. A curve that certifies is sampled and certified whole, so
//! every answer is the one full sampling gives.
//!
//! # When smoothing is hard
//!
//! Where the inflated free space is thin (a real scan's free space grown by the radius can be a
//! shell a few millimetres thick; the procedural city's narrow streets) a smooth curve that
//! strays a centimetre from the grid path touches. The path generator then tries, in order:
//!
//! 1. **The smooth curve** ([`PathForm::Smooth`]): the α ladder and refinement above.
//! 2. **Straight legs** ([`PathForm::StraightLegs`], unless
//!    [`PipelineConfig::straight_legs`] is off): the polyline through the simplified
//!    waypoints, as a degree-1 curve. Each leg is swept with the UAV sphere grown by
//!    [`LEG_MARGIN_M`] where the map allows (room for the follower's tracking error); a leg that
//!    touches is replaced by the legs through the search path's own nodes between its two
//!    waypoints (collinear runs merged), and where not even those keep the margin the legs
//!    need only keep the radius. The speed profile comes to rest at every corner
//!    ([`Pipeline::speed_profile`]), so the speed and acceleration limits hold along the whole
//!    path, and the curve has no curvature between corners.
//!
//! The certificate is the same in both: the sphere of the UAV radius swept along the whole
//! reference (plus the chord margin for a curve; a polyline needs none). Only when a leg between
//! two nodes of the search path itself touches (the grid lets the path closer than the radius)
//! does the query fail, with [`Error::PathTouches`]. The result's `form` says which one flies.
//!
//! Where the curve fails it cuts a corner: on the 1 km city's failing queries the search path
//! keeps 1.58 m from every building and the straight legs 1.41 m, while the fitted curve comes
//! within the 0.5 m radius, so it strays more than 0.9 m from the legs; with 7–20 mm of
//! room in real scans no fit is that exact. Planning with a clearance margin above the radius
//! (not tried here: the grid cannot give margin where the free space is a thin shell) and
//! smoothing inside convex free corridors (not implemented) would keep a curve where the map
//! allows it.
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
use dastar_planner::{
    PenaltyLayer, PlannedPath, Planner, PlannerConfig, Waypoints, simplify, simplify_with_penalty,
};
use nalgebra::Point3;

use crate::{Error, Result};

mod config;
mod legs;

pub use config::{DEFAULT_UAV_RADIUS_M, MAX_ALPHA_RUNGS, MAX_CERTIFY_SAMPLES, PipelineConfig};
pub use legs::LEG_MARGIN_M;

/// Which reference a query produced (see the [module documentation](self) for the order in
/// which they are tried).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PathForm {
    /// The density-weighted NURBS through the waypoints, certified at some α of the ladder.
    Smooth,
    /// The straight legs between the waypoints (a degree-1 curve), certified leg by leg; the
    /// speed profile comes to rest at every corner.
    StraightLegs,
}

impl PathForm {
    /// A short name for tables and JSON: `"smooth"` or `"straight_legs"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Smooth => "smooth",
            Self::StraightLegs => "straight_legs",
        }
    }
}

/// Relative slack on the arc length between two samples in the chord margin: covers the
/// arc-length quadrature's 1e-9 relative tolerance with room to spare.
const ARC_LENGTH_SLACK: f64 = 1e-7;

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

/// A certified curve (smooth, or the straight legs) and every stage that led to it: the output
/// of [`Pipeline::run_without_speed_profile`] and [`Pipeline::smooth_path`].
#[derive(Clone, Debug)]
pub struct CertifiedPath {
    /// The Density-A* path on the inflated grid.
    pub raw: PlannedPath,
    /// The control points of [`curve`](Self::curve): the simplified waypoints plus any nodes
    /// of `raw` that refinement (or, for straight legs, a leg that touched) put back
    /// (`source_index` says which node each one is).
    pub waypoints: Waypoints,
    /// The certified curve: of the configured degree, or of degree 1 for straight legs.
    pub curve: NurbsCurve,
    /// Which reference this is.
    pub form: PathForm,
    /// The curve points that were certified, evenly spaced in arc length (for straight legs,
    /// at most `certify_spacing_m` apart on each leg, every corner included), both ends
    /// included.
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
    /// For straight legs the samples lie on the legs and this is `uav_radius_m`.
    pub certified_radius_m: f64,
    /// The mobility setting of the certified curve (for straight legs, the last one tried
    /// before falling back).
    pub alpha_used: f64,
    /// How many refinement rounds ran, each inserting a control point at every place where the
    /// top mobility setting's curve touched (for straight legs, before falling back).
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
    /// Which reference this is.
    pub form: PathForm,
    /// The curve points that were certified, evenly spaced in arc length.
    pub samples: Vec<Point3<f64>>,
    /// The certification of `samples` (always clear).
    pub certificate: Certificate,
    /// The certification radius, metres (see [`CertifiedPath::certified_radius_m`]).
    pub certified_radius_m: f64,
    /// The minimum-time traversal of `curve`, at rest at both ends (and, for straight legs, at
    /// every corner).
    pub trajectory: Trajectory,
    /// The mobility setting of the certified curve.
    pub alpha_used: f64,
    /// How many refinement rounds ran (see [`CertifiedPath::refinements`]).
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
            form,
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
            form,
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

/// A curve that certifies, at mobility setting `alpha`.
struct Smooth {
    attempt: Attempt,
    certificate: Certificate,
    alpha: f64,
}

impl Smooth {
    /// The certified path of this curve through `waypoints`.
    fn into_path(
        self,
        raw: PlannedPath,
        waypoints: Waypoints,
        refinements: usize,
        timings: StageTimings,
    ) -> CertifiedPath {
        CertifiedPath {
            raw,
            waypoints,
            curve: self.attempt.curve,
            form: PathForm::Smooth,
            samples: self.attempt.samples,
            certificate: self.certificate,
            certified_radius_m: self.attempt.radius_m,
            alpha_used: self.alpha,
            refinements,
            timings,
        }
    }
}

/// Where a curve first touches: on sample segment `segment_index`, at `parameter` along it, at
/// `point`, against box `obstacle`.
#[derive(Clone, Copy, Debug)]
struct Contact {
    segment_index: usize,
    parameter: f64,
    point: Point3<f64>,
    obstacle: usize,
}

/// What one round of the mobility ladder gave.
enum Round {
    /// A curve that certifies.
    Certified(Smooth),
    /// The top of the ladder touches, first at `contact`; `below_tried` says whether the
    /// settings below the top were fitted this round.
    Touches {
        attempt: Attempt,
        contact: Contact,
        below_tried: bool,
    },
}

impl Round {
    /// A certified round when `certificate` is clear, else the attempt's first contact.
    fn new(attempt: Attempt, certificate: Certificate, alpha: f64, below_tried: bool) -> Self {
        match certificate {
            Certificate::Clear { .. } => Round::Certified(Smooth {
                attempt,
                certificate,
                alpha,
            }),
            Certificate::Collision {
                segment_index,
                parameter,
                point,
                obstacle,
            } => Round::Touches {
                attempt,
                contact: Contact {
                    segment_index,
                    parameter,
                    point,
                    obstacle,
                },
                below_tried,
            },
        }
    }
}

/// How much of a fitted curve the loop samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Need {
    /// Whether it certifies: sampling stops at the first chunk that touches an obstacle. The
    /// settings below the top of the ladder once the configured one has been tried whole.
    Verdict,
    /// All of it: a curve that usually certifies, or the top of the ladder, whose contacts say
    /// where refinement inserts control points.
    Whole,
}

/// Samples taken between two early collision checks in [`Need::Verdict`]: enough that a check
/// costs little next to the sampling, few enough that a collision near the start stops it soon.
const VERDICT_CHUNK: usize = 128;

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

    /// The pipeline with the cells of `penalty` (on the raw grid's cells, for example
    /// conditional zones) costing extra without blocking: the layer is inflated by the UAV
    /// radius like the obstacles, the search costs it (A*, [`Planner::with_penalty`]) and the
    /// simplification keeps shortcuts out of it where the search kept out
    /// ([`simplify_with_penalty`]). The fitted curve is certified against the obstacles only:
    /// a penalty is a cost, not a bound, so the curve may round a detour's corner into the
    /// inflated layer by as much as it departs from the polyline.
    ///
    /// # Errors
    /// [`Error::Plan`] as [`Planner::with_penalty`], or when inflating the layer fails.
    pub fn with_penalty(mut self, penalty: &PenaltyLayer) -> Result<Self> {
        let inflated = penalty.inflate(self.config.uav_radius_m)?;
        self.planner = Planner::with_penalty(self.planner.grid(), self.config.planner, inflated)?;
        Ok(self)
    }

    /// The search alone: the path from the cell holding `start` to the cell holding `goal`
    /// (world points, metres) by the pipeline's planner, which costs the penalty layer of
    /// [`with_penalty`](Self::with_penalty) when there is one.
    ///
    /// # Errors
    /// [`Error::Plan`] as [`Planner::plan_world`].
    pub fn plan(&mut self, start: Point3<f64>, goal: Point3<f64>) -> Result<PlannedPath> {
        Ok(self.planner.plan_world(start, goal)?)
    }

    /// A planner on the pipeline's grid with another search `config`, costing the pipeline's
    /// penalty layer when it has one: a second search to compare with the pipeline's own on the
    /// same terms.
    ///
    /// # Errors
    /// [`Error::Plan`] as [`Planner::new`] and [`Planner::with_penalty`] (a penalty layer with
    /// `Algorithm::Jps`).
    pub fn planner_like(&self, config: PlannerConfig) -> Result<Planner> {
        Ok(match self.planner.penalty() {
            Some(layer) => Planner::with_penalty(self.grid(), config, layer.clone())?,
            None => Planner::new(self.grid(), config)?,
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
    /// Fits the curve at the configured α and certifies it. When it collides, the top of
    /// [`PipelineConfig::alpha_ladder`] is fitted: if that curve certifies, the lowest α of the
    /// ladder whose curve certifies is kept. If even the top collides (a curve held closer to
    /// its waypoints rarely does better lower down), every place along it where the swept
    /// sphere touches gets a control point: the node of `raw` nearest the contact, in the
    /// waypoint span that holds it (by the control points' Greville abscissae) or the nearest
    /// span within the curve's degree of it that has a dropped node. On a grid path those nodes
    /// lie on the straight legs between the waypoints, so the curve is pulled onto the
    /// collision-free polyline, and the round starts again with the top of the ladder. When no
    /// α certifies after `max_refinements` rounds, or earlier when no span near a collision has
    /// a node left to insert, the straight legs between the simplified waypoints are certified
    /// instead ([`PathForm::StraightLegs`]; see the [module documentation](self)).
    ///
    /// # Errors
    /// - [`Error::StartIsGoal`] for a path of one node.
    /// - [`Error::PathTouches`] when a straight leg between two nodes of `raw` touches.
    /// - [`Error::Uncertifiable`] when no smooth curve certifies and
    ///   [`PipelineConfig::straight_legs`] is off; it reports the last collision.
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
        let mut waypoints = match self.planner.penalty() {
            Some(layer) => simplify_with_penalty(&raw, self.grid(), layer, &self.config.simplify)?,
            None => simplify(&raw, self.grid(), &self.config.simplify)?,
        };
        timings.simplify = clock.elapsed();
        let simplified = waypoints.clone();

        let ladder = self.config.alpha_ladder();
        let mut refinements = 0;
        loop {
            let first = refinements == 0;
            let (attempt, contact, below_tried) =
                match self.ladder_round(&waypoints, &ladder, first, &mut timings)? {
                    Round::Certified(smooth) => {
                        return Ok(smooth.into_path(raw, waypoints, refinements, timings));
                    }
                    Round::Touches {
                        attempt,
                        contact,
                        below_tried,
                    } => (attempt, contact, below_tried),
                };
            if refinements < self.config.max_refinements
                && self.mend(&mut waypoints, &raw, &attempt, contact, &mut timings)?
            {
                refinements += 1;
                continue;
            }
            // Before giving up, the settings below the top, when the round skipped them.
            if !below_tried {
                let clock = Instant::now();
                let bound = self.curvature_limit(&waypoints)?;
                timings.fit += clock.elapsed();
                let below = ladder
                    .iter()
                    .take(ladder.len() - 1)
                    .skip(usize::from(first));
                if let Some(smooth) =
                    self.lowest_certifying(&waypoints, bound, below, &mut timings)?
                {
                    return Ok(smooth.into_path(raw, waypoints, refinements, timings));
                }
            }
            let alpha = ladder[ladder.len() - 1];
            if !self.config.straight_legs {
                return Err(Error::Uncertifiable {
                    alpha_tried: alpha,
                    refinements,
                    budget_spent: refinements >= self.config.max_refinements,
                    segment_index: contact.segment_index,
                    point: contact.point,
                    obstacle: contact.obstacle,
                });
            }
            let mut path = self.straight_legs(raw, &simplified, timings)?;
            path.alpha_used = alpha;
            path.refinements = refinements;
            return Ok(path);
        }
    }

    /// Puts a dropped node of `raw` back as a control point at every contact of the attempt's
    /// curve, the first being `first`, chosen against the waypoints as they are and inserted in
    /// order. Returns whether any was.
    fn mend(
        &self,
        waypoints: &mut Waypoints,
        raw: &PlannedPath,
        attempt: &Attempt,
        first: Contact,
        timings: &mut StageTimings,
    ) -> Result<bool> {
        let contacts = self.contacts_to_mend(attempt, first, timings)?;
        let clock = Instant::now();
        let mut nodes: Vec<usize> = contacts
            .iter()
            .filter_map(|(u, at)| node_to_insert(waypoints, raw, &attempt.curve, *u, at))
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        for &node in &nodes {
            let at = waypoints.source_index.partition_point(|&i| i < node);
            waypoints.points.insert(at, raw.points[node]);
            waypoints.d_obs.insert(at, raw.d_obs[node]);
            waypoints.source_index.insert(at, node);
        }
        timings.fit += clock.elapsed();
        Ok(!nodes.is_empty())
    }

    /// The first of `alphas` whose curve through `waypoints` certifies, each sampled with an
    /// early stop ([`Need::Verdict`]).
    fn lowest_certifying<'a>(
        &self,
        waypoints: &Waypoints,
        bound: Option<f64>,
        alphas: impl Iterator<Item = &'a f64>,
        timings: &mut StageTimings,
    ) -> Result<Option<Smooth>> {
        for &alpha in alphas {
            let curve = self.fit(waypoints, bound, alpha, timings)?;
            if let Some(attempt) = self.sample(curve, Need::Verdict, timings)? {
                let certificate = self.certify(&attempt, timings)?;
                if certificate.is_clear() {
                    return Ok(Some(Smooth {
                        attempt,
                        certificate,
                        alpha,
                    }));
                }
            }
        }
        Ok(None)
    }

    /// One round of the mobility ladder on fixed waypoints (see
    /// [`smooth_path`](Self::smooth_path)): the first round starts at the configured α; every
    /// round then fits the top of the ladder, and when that curve does not touch, the lowest α
    /// whose curve certifies.
    fn ladder_round(
        &self,
        waypoints: &Waypoints,
        ladder: &[f64],
        first: bool,
        timings: &mut StageTimings,
    ) -> Result<Round> {
        // The waypoints are fixed for the whole ladder, and so is their clearance bound.
        let clock = Instant::now();
        let bound = self.curvature_limit(waypoints)?;
        timings.fit += clock.elapsed();
        let top = ladder.len() - 1;
        // A query starts at the configured α, which usually certifies.
        if first {
            let attempt = self.fit_and_sample(waypoints, bound, ladder[0], timings)?;
            let certificate = self.certify(&attempt, timings)?;
            if certificate.is_clear() || top == 0 {
                return Ok(Round::new(attempt, certificate, ladder[0], true));
            }
        }
        // Then the top of the ladder, whose curve keeps closest to the waypoints: when even it
        // touches, the settings below it touch too as a rule, and the contacts are mended at
        // once; when it does not, the lowest setting that certifies is kept.
        let attempt = self.fit_and_sample(waypoints, bound, ladder[top], timings)?;
        if let Some(contact) = self.first_contact(&attempt, timings)? {
            return Ok(Round::new(attempt, contact, ladder[top], false));
        }
        let below = ladder.iter().take(top).skip(usize::from(first));
        if let Some(smooth) = self.lowest_certifying(waypoints, bound, below, timings)? {
            return Ok(Round::Certified(smooth));
        }
        // The sweep found no contact; the certificate's distance check may still find one by
        // rounding.
        let certificate = self.certify(&attempt, timings)?;
        Ok(Round::new(attempt, certificate, ladder[top], true))
    }

    /// The straight legs through `waypoints`, certified ([`PathForm::StraightLegs`]).
    fn straight_legs(
        &self,
        raw: PlannedPath,
        waypoints: &Waypoints,
        mut timings: StageTimings,
    ) -> Result<CertifiedPath> {
        let radius = self.config.uav_radius_m;
        let clock = Instant::now();
        let legs = legs::certified_legs(&self.world, &raw, waypoints, radius)?;
        let samples = legs::sample_legs(&legs.points, self.config.certify_spacing_m);
        let certificate = self.world.certify(&samples, radius)?;
        timings.certify += clock.elapsed();
        if let Certificate::Collision {
            point, obstacle, ..
        } = certificate
        {
            // The samples lie on the certified legs; only rounding could get here.
            return Err(Error::PathTouches {
                node: legs.source_index[legs.len() - 1],
                point,
                obstacle,
                uav_radius_m: radius,
            });
        }
        let clock = Instant::now();
        let curve = legs::legs_curve(&legs.points)?;
        timings.fit += clock.elapsed();
        Ok(CertifiedPath {
            raw,
            waypoints: legs,
            curve,
            form: PathForm::StraightLegs,
            samples,
            certificate,
            certified_radius_m: radius,
            alpha_used: self.config.smoothing.alpha,
            refinements: 0,
            timings,
        })
    }

    /// The time-optimal speed profile over `curve` under [`PipelineConfig::speed`]
    /// ([`dastar_nurbs::time_optimal`]). A degree-1 curve (straight legs) has a corner at
    /// every interior control point where its direction changes, which no speed but zero can
    /// turn: its profile comes to rest at each, and is time-optimal on every leg between them.
    ///
    /// # Errors
    /// [`Error::Nurbs`] as [`dastar_nurbs::time_optimal`] and [`dastar_nurbs::trapezoidal`].
    pub fn speed_profile(&self, curve: &NurbsCurve) -> Result<Trajectory> {
        speed_profile(curve, &self.config.speed)
    }

    /// The curvature bound for fits through `waypoints`: the configured one and, with
    /// [`PipelineConfig::bound_curvature`], the clearance bound, whichever is tighter.
    fn curvature_limit(&self, waypoints: &Waypoints) -> Result<Option<f64>> {
        let given = self.config.smoothing.max_curvature_per_m;
        if !self.config.bound_curvature {
            return Ok(given);
        }
        Ok(match self.clearance_bound(&waypoints.points)? {
            Some(bound) => Some(given.map_or(bound, |given| given.min(bound))),
            None => given,
        })
    }

    /// Fits the curve through `waypoints` at `alpha` under the curvature bound `bound` (of
    /// [`curvature_limit`](Self::curvature_limit)).
    fn fit(
        &self,
        waypoints: &Waypoints,
        bound: Option<f64>,
        alpha: f64,
        timings: &mut StageTimings,
    ) -> Result<NurbsCurve> {
        let clock = Instant::now();
        let smoothing = SmoothingConfig {
            alpha,
            max_curvature_per_m: bound,
            ..self.config.smoothing
        };
        let curve = NurbsCurve::from_waypoints(&waypoints.points, &waypoints.d_obs, &smoothing)?;
        timings.fit += clock.elapsed();
        Ok(curve)
    }

    /// Fits the curve through `waypoints` at `alpha` and samples the whole of it.
    fn fit_and_sample(
        &self,
        waypoints: &Waypoints,
        bound: Option<f64>,
        alpha: f64,
        timings: &mut StageTimings,
    ) -> Result<Attempt> {
        let curve = self.fit(waypoints, bound, alpha, timings)?;
        Ok(self
            .sample(curve, Need::Whole, timings)?
            .expect("whole sampling always answers"))
    }

    /// Samples `curve` evenly in arc length, with the radius its samples are certified with:
    /// the UAV radius plus the chord margin (see [`CertifiedPath::certified_radius_m`]). `None`
    /// when a prefix already collides ([`Need::Verdict`]) and the rest was not sampled.
    ///
    /// With [`Need::Verdict`] the samples are swept in chunks as they are taken, each with the
    /// margin of the samples so far: that radius is never above the final one, and a sphere
    /// that touches touches when grown, so a chunk that collides proves the whole curve
    /// collides and sampling stops there. Every sample taken is the one full sampling gives, so
    /// a curve that gets this far is the one [`Need::Whole`] gives.
    fn sample(
        &self,
        curve: NurbsCurve,
        need: Need,
        timings: &mut StageTimings,
    ) -> Result<Option<Attempt>> {
        let mut clock = Instant::now();
        let length = curve.arc_length();
        let wanted = (length / self.config.certify_spacing_m).ceil();
        let count = if wanted.is_finite() {
            (wanted as usize)
                .saturating_add(1)
                .clamp(2, MAX_CERTIFY_SAMPLES)
        } else {
            MAX_CERTIFY_SAMPLES
        };
        let spacing = length / (count - 1) as f64 * (1.0 + ARC_LENGTH_SLACK);
        // The ellipsoid bound (see `certified_radius_m`): exact for any curve, no curvature
        // assumption.
        let chord_margin = |a: &Point3<f64>, b: &Point3<f64>| {
            0.5 * (spacing * spacing - (b - a).norm_squared()).max(0.0).sqrt()
        };
        let mut stream = curve.arc_length_samples(count)?;
        let chunk = match need {
            Need::Verdict => VERDICT_CHUNK,
            Need::Whole => count,
        };
        let mut params = Vec::with_capacity(count);
        let mut samples: Vec<Point3<f64>> = Vec::with_capacity(count);
        let mut margin = 0.0_f64;
        loop {
            let from = params.len();
            for (u, point) in stream.by_ref().take(chunk) {
                params.push(u);
                samples.push(point);
            }
            margin = samples[from.saturating_sub(1)..]
                .windows(2)
                .map(|w| chord_margin(&w[0], &w[1]))
                .fold(margin, f64::max);
            if params.len() == count {
                break;
            }
            let elapsed = clock.elapsed();
            timings.fit += elapsed;
            clock = Instant::now();
            let touches = self.world.sweep_touches(
                &samples[from.saturating_sub(1)..],
                self.config.uav_radius_m + margin,
            )?;
            timings.certify += clock.elapsed();
            clock = Instant::now();
            if touches {
                return Ok(None);
            }
        }
        timings.fit += clock.elapsed();
        Ok(Some(Attempt {
            curve,
            params,
            samples,
            radius_m: self.config.uav_radius_m + margin,
        }))
    }

    /// The certificate of an attempt's samples at its radius (clear, or the first collision).
    fn certify(&self, attempt: &Attempt, timings: &mut StageTimings) -> Result<Certificate> {
        let clock = Instant::now();
        let certificate = self.world.certify(&attempt.samples, attempt.radius_m)?;
        timings.certify += clock.elapsed();
        Ok(certificate)
    }

    /// The first contact of an attempt's samples at its radius, without the clearance a clear
    /// certificate reports ([`ObstacleWorld::first_contact`]).
    fn first_contact(
        &self,
        attempt: &Attempt,
        timings: &mut StageTimings,
    ) -> Result<Option<Certificate>> {
        let clock = Instant::now();
        let contact = self
            .world
            .first_contact(&attempt.samples, attempt.radius_m)?;
        timings.certify += clock.elapsed();
        Ok(contact)
    }
}

impl Pipeline {
    /// The curve parameters and points of the contacts a refinement mends, in order along the
    /// curve: the first collision's (`first`, on the attempt's samples) and, past the control-point span each contact lies in, the first contact of
    /// the rest, to the end of the curve. Each gets a control point, so one refinement mends
    /// every place the curve strays, not only the first.
    fn contacts_to_mend(
        &self,
        attempt: &Attempt,
        first: Contact,
        timings: &mut StageTimings,
    ) -> Result<Vec<(f64, Point3<f64>)>> {
        let clock = Instant::now();
        let Contact {
            segment_index,
            parameter,
            point,
            ..
        } = first;
        let params = &attempt.params;
        let last = params.len() - 1;
        let at = |segment: usize, t: f64| {
            let (u0, u1) = (params[segment], params[(segment + 1).min(last)]);
            u0 + (u1 - u0) * t
        };
        let degree = attempt.curve.degree();
        let knots = attempt.curve.knots();
        // Greville abscissae, where each control point pulls hardest; they increase.
        let greville: Vec<f64> = (0..attempt.curve.control_points().len())
            .map(|i| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64)
            .collect();
        let mut contacts = vec![(at(segment_index, parameter), point)];
        loop {
            let u = contacts[contacts.len() - 1].0;
            let Some(&next) = greville.iter().find(|&&g| g > u) else {
                break;
            };
            let from = params.partition_point(|&p| p < next);
            if from >= last {
                break;
            }
            match self
                .world
                .first_contact(&attempt.samples[from..], attempt.radius_m)?
            {
                Some(Certificate::Collision {
                    segment_index,
                    parameter,
                    point,
                    ..
                }) => contacts.push((at(from + segment_index, parameter), point)),
                _ => break,
            }
        }
        timings.certify += clock.elapsed();
        Ok(contacts)
    }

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

/// The dropped node of `raw` to put back for a contact at curve parameter `u` and point
/// `contact`: in the waypoint span that holds `u` (by the control points' Greville abscissae,
/// where each control point pulls hardest), or the nearest span within the curve's degree of it
/// that has a dropped node; of that span's dropped nodes, the one nearest `contact`, so the
/// curve is pulled back where it strayed. `None` when no span near `u` has one.
fn node_to_insert(
    waypoints: &Waypoints,
    raw: &PlannedPath,
    curve: &NurbsCurve,
    u: f64,
    contact: &Point3<f64>,
) -> Option<usize> {
    let spans = waypoints.len().checked_sub(1).filter(|&s| s > 0)?;
    let degree = curve.degree();
    let knots = curve.knots();
    // Greville abscissa of control point i: the mean of knots i+1 ..= i+degree.
    let greville = |i: usize| knots[i + 1..=i + degree].iter().sum::<f64>() / degree as f64;
    let below = (0..curve.control_points().len())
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
    order.into_iter().find_map(|span| {
        let (a, b) = (
            waypoints.source_index[span],
            waypoints.source_index[span + 1],
        );
        (a + 1..b).min_by(|&i, &j| {
            let (di, dj) = (
                (raw.points[i] - contact).norm_squared(),
                (raw.points[j] - contact).norm_squared(),
            );
            di.total_cmp(&dj)
        })
    })
}

/// The time-optimal speed profile over `curve` under `limits`, as [`Pipeline::speed_profile`]
/// computes it: a degree-1 curve (straight legs) comes to rest at every corner and is
/// time-optimal on each leg; any other curve gets [`dastar_nurbs::time_optimal`].
///
/// # Errors
/// [`Error::Nurbs`] as [`dastar_nurbs::time_optimal`] and [`dastar_nurbs::trapezoidal`].
pub fn speed_profile(curve: &NurbsCurve, limits: &SpeedLimits) -> Result<Trajectory> {
    if curve.degree() == 1 {
        return legs::legs_profile(curve, limits);
    }
    Ok(time_optimal(curve, limits)?)
}

#[cfg(test)]
mod tests;
