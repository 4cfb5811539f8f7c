//! The sensor model: OctoMap's probabilities, their log-odds, and the three cell states.

use crate::{GridError, Result};

/// How scans update an [`super::OccupancyMap`]: OctoMap's sensor model and its defaults, a
/// range limit and optional decay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorModel {
    /// Probability that a cell holding a ray's end point is occupied. Default 0.7, OctoMap's
    /// `prob_hit`.
    pub prob_hit: f64,
    /// Probability that a cell a ray passes through is occupied. Default 0.4, OctoMap's
    /// `prob_miss`.
    pub prob_miss: f64,
    /// Lower clamping bound of a cell's probability. Default 0.1192, OctoMap's
    /// `clamping_thres_min`.
    pub clamp_min: f64,
    /// Upper clamping bound of a cell's probability. Default 0.971, OctoMap's
    /// `clamping_thres_max`.
    pub clamp_max: f64,
    /// A cell is occupied when its probability is above this. Default 0.5, OctoMap's
    /// `occ_prob_thres`.
    pub threshold: f64,
    /// Points farther than this from the sensor clear their ray up to this range and mark
    /// nothing occupied; `None` (the default) for no limit, OctoMap's `max_range = -1`.
    pub max_range_m: Option<f64>,
    /// Log-odds per second by which an occupied cell not re-observed fades toward unknown; 0
    /// (the default) for none. See the [module docs](super) for the rule.
    pub decay_per_s: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        Self {
            prob_hit: 0.7,
            prob_miss: 0.4,
            clamp_min: 0.1192,
            clamp_max: 0.971,
            threshold: 0.5,
            max_range_m: None,
            decay_per_s: 0.0,
        }
    }
}

impl SensorModel {
    /// Checks every setting.
    ///
    /// # Errors
    /// [`GridError::InvalidSensorModel`] naming the first bad setting: probabilities must lie
    /// in (0, 1) with `clamp_min ≤ threshold ≤ clamp_max`, `prob_miss ≤ threshold < prob_hit`,
    /// the range must be a positive finite number of metres and the decay finite and ≥ 0.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(GridError::InvalidSensorModel {
                name,
                value,
                reason,
            })
        };
        for (name, p) in [
            ("prob_hit", self.prob_hit),
            ("prob_miss", self.prob_miss),
            ("clamp_min", self.clamp_min),
            ("clamp_max", self.clamp_max),
            ("threshold", self.threshold),
        ] {
            if !(p > 0.0 && p < 1.0) {
                return bad(name, p, "a probability must lie strictly between 0 and 1");
            }
        }
        if self.clamp_min > self.threshold || self.threshold > self.clamp_max {
            return bad(
                "threshold",
                self.threshold,
                "must lie between clamp_min and clamp_max",
            );
        }
        if self.prob_hit <= self.threshold {
            return bad("prob_hit", self.prob_hit, "must be above threshold");
        }
        if self.prob_miss > self.threshold {
            return bad("prob_miss", self.prob_miss, "must not be above threshold");
        }
        if let Some(r) = self.max_range_m
            && !(r.is_finite() && r > 0.0)
        {
            return bad(
                "max_range_m",
                r,
                "must be a positive finite number of metres",
            );
        }
        if !(self.decay_per_s.is_finite() && self.decay_per_s >= 0.0) {
            return bad(
                "decay_per_s",
                self.decay_per_s,
                "must be a finite log-odds rate ≥ 0",
            );
        }
        Ok(())
    }
}

/// What the map knows of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CellState {
    /// No ray has reached the cell (or decay has forgotten it).
    Unknown,
    /// Log-odds at or below the threshold.
    Free,
    /// Log-odds above the threshold.
    Occupied,
}

/// The model in log-odds, `f32` as OctoMap keeps it.
#[derive(Clone, Copy, Debug)]
pub(super) struct LogOdds {
    pub hit: f32,
    pub miss: f32,
    pub min: f32,
    pub max: f32,
    pub threshold: f32,
}

/// `log(p / (1 − p))`, in `f64` then rounded to `f32`, as OctoMap's `logodds`.
fn logit(p: f64) -> f32 {
    (p / (1.0 - p)).ln() as f32
}

impl LogOdds {
    pub fn of(model: &SensorModel) -> Self {
        Self {
            hit: logit(model.prob_hit),
            miss: logit(model.prob_miss),
            min: logit(model.clamp_min),
            max: logit(model.clamp_max),
            threshold: logit(model.threshold),
        }
    }

    /// The state of a cell with log-odds `l` (`None` = unknown); occupied strictly above the
    /// threshold, as OctoMap's `isNodeOccupied`.
    pub fn state(&self, l: Option<f32>) -> CellState {
        match l {
            None => CellState::Unknown,
            Some(l) if l > self.threshold => CellState::Occupied,
            Some(_) => CellState::Free,
        }
    }

    /// The log-odds now of a cell stored as `l` at `stamp_s`: occupied cells lose
    /// `decay_per_s` per second and are forgotten (`None`) once they reach the threshold.
    #[inline]
    pub fn decayed(&self, l: f32, stamp_s: f32, decay_per_s: f64, now_s: f64) -> Option<f32> {
        if decay_per_s > 0.0 && l > self.threshold {
            let faded = l - (decay_per_s * (now_s - f64::from(stamp_s)).max(0.0)) as f32;
            (faded > self.threshold).then_some(faded)
        } else {
            Some(l)
        }
    }

    /// `l` after one update by `delta`, clamped, as OctoMap's `updateNodeLogOdds`.
    #[inline]
    pub fn updated(&self, l: f32, delta: f32) -> f32 {
        (l + delta).clamp(self.min, self.max)
    }
}
