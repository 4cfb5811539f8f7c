//! [`PipelineConfig`]: how the path generator turns a map and two points into a certified path.

use dastar_nurbs::{SmoothingConfig, SpeedLimits};
use dastar_planner::{PlannerConfig, SimplifyConfig};

#[cfg(doc)]
use super::Pipeline;
use crate::{Error, Result};

/// The most samples one certification uses; past it the spacing grows (and the chord margin
/// with it, so the certificate stays sound). 2²² samples is 420 km of curve at 0.1 m.
pub const MAX_CERTIFY_SAMPLES: usize = 1 << 22;

/// The default UAV radius, m ([`PipelineConfig::uav_radius_m`]): what `dastar plan` and
/// `dastar compare` use unless told otherwise.
pub const DEFAULT_UAV_RADIUS_M: f64 = 0.5;

/// The most mobility settings one certification tries (see [`PipelineConfig::alpha_step`]).
pub const MAX_ALPHA_RUNGS: f64 = 1000.0;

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
    /// How many refinement rounds may run before giving up, each inserting a control point at
    /// every place where the top mobility setting's curve touches; 0 turns refinement off.
    pub max_refinements: usize,
    /// Bound the curve's curvature by the clearance at its waypoints
    /// ([`dastar_nurbs::clearance_curvature_bound`] with each waypoint's distance to the nearest
    /// obstacle minus `uav_radius_m`; the tighter of that and `smoothing.max_curvature_per_m`).
    /// `false` keeps Eq. 8's weights (and only `smoothing.max_curvature_per_m`, if set).
    pub bound_curvature: bool,
    /// When no smooth curve certifies, fly the straight legs between the waypoints instead
    /// (a degree-1 curve, each leg certified with the UAV radius, the speed profile at rest at
    /// every corner: see the [module documentation](super) for the order of attempts). `false`
    /// makes such a query fail with [`Error::Uncertifiable`].
    pub straight_legs: bool,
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
    /// - `max_refinements = 8`: ours; on the paper's maps a collision that survives α = 1 is
    ///   fixed by one or two rounds, and on the 1 km city by at most four.
    /// - `bound_curvature = true`: a reference a vehicle can turn; Eq. 8 alone leaves
    ///   near-corners with curvature up to about 115 m⁻¹ on the paper's maps.
    /// - `straight_legs = true`: ours; in free space thinner than the curve's sway (real scans
    ///   whose inflated free space is a shell a few millimetres thick, narrow streets of the
    ///   procedural city) a query still gets a certified reference.
    fn default() -> Self {
        Self {
            uav_radius_m: DEFAULT_UAV_RADIUS_M,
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
            straight_legs: true,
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
