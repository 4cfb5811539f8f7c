//! [`SpeedLimits`]: the limits and the arc-length grid of a speed profile.

use crate::error::{NurbsError, Result};

/// The norm in which the velocity and acceleration limits are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitNorm {
    /// `|v_x|, |v_y|, |v_z| ≤ v_max` and the same for `a`: a box, linear constraints.
    PerAxis,
    /// `‖v‖₂ ≤ v_max`, `‖a‖₂ ≤ a_max`: rotation-invariant, the acceleration bound is a
    /// second-order cone. This is the physical one for a multirotor (thrust magnitude).
    Euclidean,
}

impl Default for LimitNorm {
    /// [`LimitNorm::Euclidean`]: limits that do not depend on how the map's axes happen to lie.
    fn default() -> Self {
        Self::Euclidean
    }
}

/// Limits and discretisation of a speed profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLimits {
    /// Maximum speed in m/s.
    pub v_max_mps: f64,
    /// Maximum acceleration in m/s² (centripetal and tangential together).
    pub a_max_mps2: f64,
    /// Number of grid points along the arc length, ends included (at least 3: with only the two
    /// ends, both at rest, the vehicle could never move); more on a long path, see
    /// [`max_spacing_m`](Self::max_spacing_m).
    pub samples: usize,
    /// Largest arc length between grid points, m: a path longer than
    /// `(samples − 1)·max_spacing_m` gets `⌈length / max_spacing_m⌉ + 1` points, so the limits
    /// keep the same resolution on a 500 m path as on a 50 m one. `None`: exactly `samples`.
    pub max_spacing_m: Option<f64>,
    /// The norm of both limits.
    pub bound: LimitNorm,
}

impl Default for SpeedLimits {
    /// - `v_max_mps = 5.0`: the paper's Table 3 `v_max`.
    /// - `a_max_mps2 = 2.0`: ours; the paper gives no acceleration limit. About 0.2 g, gentle for a
    ///   small multirotor.
    /// - `samples = 80`: ours, the fewest grid points on any path. On helices (radius 1–10 m,
    ///   13–96 m long) 50 samples already give durations within 0.7–1.3 % of 400 samples.
    ///   (With point curvatures only, without the interval curvature of the module docs, Eq. 8
    ///   curves with near-corners millimetres wide came out 0.4–10.8 % shorter with exactly
    ///   80 samples than with 400.) [`time_optimal`] took about 1 ms at 50 samples, 2.2 ms at the
    ///   ~110 the defaults give the paper's paths, and 7 ms at 200.
    /// - `max_spacing_m = Some(0.75)`: ours. How closely the simulated quadrotor's trajectory
    ///   follower keeps to the curve on the ten Table-4 scenes depends on the grid: its largest
    ///   error is 0.48 m with 50 fixed samples, 0.32 m with 80, 0.46 m at 1 m spacing, 0.26 m at
    ///   0.75 m (reach time 25.1 s on average) and 0.21 m at 0.5 m (25.3 s). A fixed count would
    ///   also time long paths more coarsely: on a 555 m path across the MovingAI `A1` map,
    ///   80 samples (7 m apart) let the follower stray 1.25 m from the curve, 1 m spacing 0.28 m.
    /// - `bound = LimitNorm::Euclidean` (see [`LimitNorm::default`]).
    ///
    /// [`time_optimal`]: crate::time_optimal
    fn default() -> Self {
        Self {
            v_max_mps: 5.0,
            a_max_mps2: 2.0,
            samples: 80,
            max_spacing_m: Some(0.75),
            bound: LimitNorm::default(),
        }
    }
}

impl SpeedLimits {
    /// Checks every field.
    ///
    /// # Errors
    /// [`NurbsError::InvalidInput`] naming the field when `v_max_mps`, `a_max_mps2` or a given
    /// `max_spacing_m` is not finite and positive, or `samples` is below 3 or above
    /// [`MAX_GRID_POINTS`] (refused before allocating the grid).
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(NurbsError::InvalidInput {
                    name,
                    reason: format!("must be finite and positive, got {value}"),
                })
            }
        };
        positive("v_max_mps", self.v_max_mps)?;
        positive("a_max_mps2", self.a_max_mps2)?;
        if let Some(spacing) = self.max_spacing_m {
            positive("max_spacing_m", spacing)?;
        }
        if self.samples < 3 {
            return Err(NurbsError::InvalidInput {
                name: "samples",
                reason: format!(
                    "must be at least 3 (two ends at rest and one point to move through), got {}",
                    self.samples
                ),
            });
        }
        if self.samples > MAX_GRID_POINTS {
            return Err(NurbsError::InvalidInput {
                name: "samples",
                reason: format!(
                    "must be at most {MAX_GRID_POINTS} grid points, got {}",
                    self.samples
                ),
            });
        }
        Ok(())
    }
}

/// Most grid points a profile is computed on (a guard against absurd spacings; 1 m over 1000 km).
pub const MAX_GRID_POINTS: usize = 1_000_000;

impl SpeedLimits {
    /// The number of grid points on a path of `length_m`: `samples`, or more when
    /// [`max_spacing_m`](Self::max_spacing_m) asks for it.
    ///
    /// # Errors
    /// [`NurbsError::InvalidInput`] naming `max_spacing_m` when that would exceed
    /// [`MAX_GRID_POINTS`].
    pub fn grid_points(&self, length_m: f64) -> Result<usize> {
        let Some(spacing) = self.max_spacing_m else {
            return Ok(self.samples);
        };
        let wanted = (length_m / spacing).ceil() + 1.0;
        if wanted.is_nan() || wanted > MAX_GRID_POINTS as f64 {
            return Err(NurbsError::InvalidInput {
                name: "max_spacing_m",
                reason: format!(
                    "{spacing} m over a {length_m} m path would need more than {MAX_GRID_POINTS} \
                     grid points"
                ),
            });
        }
        Ok(self.samples.max(wanted as usize))
    }
}
