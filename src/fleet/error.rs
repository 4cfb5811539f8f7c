//! [`FleetError`]: bad input to the fleet module.

use nalgebra::Point3;

/// Bad input to a flight, an intent, an airspace or its file. A refused intent is not an error
/// of this kind: see [`Refusal`](super::Refusal).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FleetError {
    /// A number that must be finite is NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NonFinite {
        /// The field.
        name: &'static str,
        /// The value.
        value: f64,
    },
    /// A configuration or intent field is out of range.
    #[error("invalid {field}: {reason}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What was wrong, with the value.
        reason: String,
    },
    /// A trajectory has no samples, or its times do not increase.
    #[error("invalid trajectory: {reason}")]
    BadTrajectory {
        /// What was wrong.
        reason: String,
    },
    /// A start or goal lies outside the map.
    #[error("{name} ({:.3}, {:.3}, {:.3}) m lies outside the map", point.x, point.y, point.z)]
    OutsideMap {
        /// `"start"` or `"goal"`.
        name: &'static str,
        /// The point.
        point: Point3<f64>,
    },
    /// A start or goal lies closer than the UAV radius to an obstacle.
    #[error(
        "{name} ({:.3}, {:.3}, {:.3}) m is {clearance_m:.3} m from an obstacle, closer than the UAV radius {radius_m} m",
        point.x, point.y, point.z
    )]
    Occupied {
        /// `"start"` or `"goal"`.
        name: &'static str,
        /// The point.
        point: Point3<f64>,
        /// Its distance to the nearest obstacle, m.
        clearance_m: f64,
        /// The UAV radius, m.
        radius_m: f64,
    },
    /// An intent's id is already reserved.
    #[error("flight id {id} is already reserved")]
    DuplicateId {
        /// The id.
        id: u64,
    },
    /// No reservation has this id.
    #[error("no reservation has id {id}")]
    UnknownId {
        /// The id.
        id: u64,
    },
    /// Reading or writing an airspace file failed.
    #[error("airspace file: {0}")]
    Io(#[from] std::io::Error),
    /// A line of an airspace file is not what the format says.
    #[error("airspace file line {line}: {reason}")]
    Format {
        /// The line, from 1.
        line: usize,
        /// What was wrong.
        reason: String,
    },
    /// From the path generator, the grid or the simulation.
    #[error(transparent)]
    Dastar(#[from] crate::Error),
}

impl From<dastar_grid::GridError> for FleetError {
    fn from(e: dastar_grid::GridError) -> Self {
        Self::Dastar(e.into())
    }
}

impl From<dastar_nurbs::NurbsError> for FleetError {
    fn from(e: dastar_nurbs::NurbsError) -> Self {
        Self::Dastar(e.into())
    }
}

impl From<dastar_quadsim::SimError> for FleetError {
    fn from(e: dastar_quadsim::SimError) -> Self {
        Self::Dastar(e.into())
    }
}

/// The fleet module's result.
pub type Result<T, E = FleetError> = std::result::Result<T, E>;

/// `Ok` when `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(FleetError::NonFinite { name, value })
    }
}

/// `Ok` when every coordinate of `p` is finite.
pub(crate) fn finite_point(name: &'static str, p: &Point3<f64>) -> Result<()> {
    p.iter().try_for_each(|&v| finite(name, v))
}
