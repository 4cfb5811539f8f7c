//! [`FleetConfig`]: the airspace's settings.

use super::error::{FleetError, Result};
use super::flight::{Rest, Separation};
use crate::pipeline::DEFAULT_UAV_RADIUS_M;

/// The most slots one intent may try per route (delays), checked before planning.
pub const MAX_DELAY_STEPS: f64 = 100_000.0;

/// Settings of an [`Airspace`](super::Airspace).
#[derive(Clone, Debug, PartialEq)]
pub struct FleetConfig {
    /// The separation minimum between any two flights.
    pub separation: Separation,
    /// Where vehicles wait at their ends.
    pub rest: Rest,
    /// How long a vehicle is at rest at its start before departure and at its goal after
    /// arrival, s.
    pub hold_s: f64,
    /// The UAV radius every route keeps from the obstacles, m.
    pub uav_radius_m: f64,
    /// Cruise altitudes, m; empty: chosen by [`Airspace::new`](super::Airspace::new), from a
    /// metre above the obstacles' top plus the radius, every vertical minimum plus a metre, to
    /// the map's top.
    pub cruise_altitudes_m: Vec<f64>,
    /// Step between the departure delays tried, s.
    pub delay_step_s: f64,
    /// The longest departure delay tried, s.
    pub max_delay_s: f64,
    /// The slow-downs tried along the first route, in order (each ≥ 1).
    pub retime_factors: Vec<f64>,
    /// Horizontal step of the lattice of the safe-interval search, the last fallback of
    /// [`Airspace::request`](super::Airspace::request), m.
    pub sipp_spacing_m: f64,
    /// Vertical step of the safe-interval search's lattice, m.
    pub sipp_level_m: f64,
    /// The most states the safe-interval search expands and moves it evaluates for one
    /// intent before it gives up; 0: no search.
    pub sipp_max_expansions: usize,
}

impl Default for FleetConfig {
    /// - `separation`: [`Separation::default`], 10 m horizontal and 5 m vertical.
    /// - `rest = Rest::Pad`, `hold_s = 30`: ours; half a minute on the pad each side for
    ///   landing and take-off checks.
    /// - `uav_radius_m = 0.5`: the path generator's ([`DEFAULT_UAV_RADIUS_M`]).
    /// - `cruise_altitudes_m`: empty (chosen from the map).
    /// - `delay_step_s = 10`, `max_delay_s = 900`: ours; a quarter hour in ten-second steps.
    /// - `retime_factors = [1.25, 1.5, 2]`: ours; at most half speed.
    /// - `sipp_spacing_m = 10`, `sipp_level_m = 5`: the default separation minima, so that a
    ///   vehicle hovering at one vertex blocks few others.
    /// - `sipp_max_expansions = 1000`: ours; on the 2 km city with delays capped at a minute,
    ///   it finds 155 routes (3,000 find 169, 20,000 find 193) and gives up on a hopeless
    ///   intent in about 15 ms (`docs/fleet.md`).
    fn default() -> Self {
        Self {
            separation: Separation::default(),
            rest: Rest::Pad,
            hold_s: 30.0,
            uav_radius_m: DEFAULT_UAV_RADIUS_M,
            cruise_altitudes_m: Vec::new(),
            delay_step_s: 10.0,
            max_delay_s: 900.0,
            retime_factors: vec![1.25, 1.5, 2.0],
            sipp_spacing_m: 10.0,
            sipp_level_m: 5.0,
            sipp_max_expansions: 1000,
        }
    }
}

impl FleetConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`FleetError::Invalid`] naming the field: a separation that is not finite and positive,
    /// a negative or non-finite hold, radius or delay, a delay step that is not positive or
    /// that would try more than [`MAX_DELAY_STEPS`] delays, a non-finite altitude, a re-timing
    /// factor below 1, or a lattice step of the safe-interval search that is not finite and
    /// positive.
    pub fn validate(&self) -> Result<()> {
        self.separation.validate()?;
        let invalid =
            |field: &'static str, reason: String| Err(FleetError::Invalid { field, reason });
        for (field, v) in [
            ("hold_s", self.hold_s),
            ("uav_radius_m", self.uav_radius_m),
            ("max_delay_s", self.max_delay_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return invalid(field, format!("must be finite and not negative, got {v}"));
            }
        }
        for (field, v) in [
            ("delay_step_s", self.delay_step_s),
            ("sipp_spacing_m", self.sipp_spacing_m),
            ("sipp_level_m", self.sipp_level_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return invalid(field, format!("must be finite and positive, got {v}"));
            }
        }
        if self.max_delay_s / self.delay_step_s > MAX_DELAY_STEPS {
            return invalid(
                "delay_step_s",
                format!(
                    "max_delay_s / delay_step_s = {} delays, more than {MAX_DELAY_STEPS}",
                    self.max_delay_s / self.delay_step_s
                ),
            );
        }
        if let Some(h) = self.cruise_altitudes_m.iter().find(|h| !h.is_finite()) {
            return invalid("cruise_altitudes_m", format!("must be finite, got {h}"));
        }
        if let Some(k) = self
            .retime_factors
            .iter()
            .find(|k| !(k.is_finite() && **k >= 1.0))
        {
            return invalid(
                "retime_factors",
                format!("each must be finite and ≥ 1, got {k}"),
            );
        }
        Ok(())
    }
}
