//! `fly`'s triplet-follower reach and slack-supervisor keywords, as `dastar compare`'s
//! `--triplet-reach`, `--reach-gain`, `--reach-min`, `--slack-speed-gain` and
//! `--slack-speed-min`.

use dastar::fly::{FlyConfig, SlackSpeed, TripletReach};
use pyo3::prelude::*;

use crate::errors::{PyDastarError, invalid_input};

/// The values `triplet_reach` takes.
const REACHES: [&str; 2] = ["clearance", "fixed"];

/// The keywords as given (`None`: not given).
pub struct ReachKeywords<'a> {
    /// `"clearance"` (ours, the default) or `"fixed"` (the paper's 2 m).
    pub kind: &'a str,
    /// Reach radius per metre of slack.
    pub gain: Option<f64>,
    /// The smallest reach radius, m.
    pub min_m: Option<f64>,
    /// The supervisor's speed per metre of slack, 1/s; 0 turns it off.
    pub speed_gain: Option<f64>,
    /// The supervisor's speed where there is no slack, m/s.
    pub speed_min_mps: Option<f64>,
}

impl ReachKeywords<'_> {
    /// The names of the numeric keywords that were given.
    fn given(&self) -> Vec<&'static str> {
        [
            ("reach_gain", self.gain),
            ("reach_min_m", self.min_m),
            ("slack_speed_gain", self.speed_gain),
            ("slack_speed_min_mps", self.speed_min_mps),
        ]
        .into_iter()
        .filter_map(|(name, value)| value.map(|_| name))
        .collect()
    }

    /// The reach these keywords ask for; `triplet` says whether the triplet follower flies.
    ///
    /// # Errors
    /// `InvalidInputError` for an unknown `triplet_reach`, a keyword that does not apply (any
    /// of them with the trajectory follower, the numeric ones with `"fixed"`,
    /// `slack_speed_min_mps` with the supervisor off) or a value `TripletReach::validate`
    /// refuses.
    pub fn reach(&self, py: Python<'_>, triplet: bool) -> PyResult<TripletReach> {
        let given = self.given();
        if !REACHES.contains(&self.kind) {
            return Err(invalid_input(
                py,
                format!(
                    "triplet_reach must be one of {REACHES:?}, got '{}'",
                    self.kind
                ),
            ));
        }
        if !triplet && (self.kind != "clearance" || !given.is_empty()) {
            let what = if given.is_empty() {
                "triplet_reach".to_owned()
            } else {
                given.join(", ")
            };
            return Err(invalid_input(
                py,
                format!("{what} applies to follower='triplet' only"),
            ));
        }
        if self.kind == "fixed" {
            if !given.is_empty() {
                return Err(invalid_input(
                    py,
                    format!(
                        "{} applies to triplet_reach='clearance' only",
                        given.join(", ")
                    ),
                ));
            }
            return Ok(TripletReach::Fixed);
        }
        // Checked here to name the Python keywords; `validate` below stays the backstop.
        for (name, value, zero_ok) in [
            ("reach_gain", self.gain, false),
            ("reach_min_m", self.min_m, false),
            ("slack_speed_gain", self.speed_gain, true),
            ("slack_speed_min_mps", self.speed_min_mps, false),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)))
            {
                let wanted = if zero_ok { "non-negative" } else { "positive" };
                return Err(invalid_input(
                    py,
                    format!("{name} must be finite and {wanted}, got {v}"),
                ));
            }
        }
        let TripletReach::Clearance { gain, min_m, .. } = FlyConfig::DEFAULT_TRIPLET_REACH else {
            unreachable!("the default reach is the clearance reach")
        };
        let supervisor = FlyConfig::DEFAULT_SLACK_SPEED;
        // Exactly 0 (either sign) is the documented "off"; anything else is validated.
        let off = self.speed_gain.is_some_and(|g| g == 0.0);
        if off && self.speed_min_mps.is_some() {
            return Err(invalid_input(
                py,
                "slack_speed_min_mps applies only with the supervisor on (slack_speed_gain > 0)",
            ));
        }
        let reach = TripletReach::Clearance {
            gain: self.gain.unwrap_or(gain),
            min_m: self.min_m.unwrap_or(min_m),
            speed: (!off).then_some(SlackSpeed {
                gain_per_s: self.speed_gain.unwrap_or(supervisor.gain_per_s),
                min_mps: self.speed_min_mps.unwrap_or(supervisor.min_mps),
                ..supervisor
            }),
        };
        reach
            .validate()
            .map_err(|e| PyErr::from(PyDastarError::from(e)))?;
        Ok(reach)
    }
}
