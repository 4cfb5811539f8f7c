//! Why a mission could not be exported.

use thiserror::Error;

/// What can go wrong turning a certified curve into a mission file.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ExportError {
    /// The route needs more mission items than the budget allows at this tolerance.
    #[error(
        "the route needs {needed} mission items at a {tolerance_m} m tolerance, more than the budget of {max_items}: raise max_items to at least {needed} or the tolerance"
    )]
    BudgetTooSmall {
        /// The smallest budget the reduction fits in at this tolerance.
        needed: usize,
        /// The budget given.
        max_items: usize,
        /// The tolerance, metres.
        tolerance_m: f64,
    },
    /// Even a leg between two consecutive curve samples touches an obstacle with the UAV radius:
    /// the curve was not certified for it.
    #[error(
        "a straight leg near ({x:.3}, {y:.3}, {z:.3}) m touches an obstacle with the {radius_m} m UAV sphere: the curve is not certified for this radius"
    )]
    LegTouches {
        /// East, metres.
        x: f64,
        /// North, metres.
        y: f64,
        /// Up, metres.
        z: f64,
        /// The radius swept, metres.
        radius_m: f64,
    },
    /// A setting is out of range.
    #[error("{name} = {value} is invalid: {reason}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// Altitudes above the terrain were asked for without a DEM.
    #[error("the {frame} altitude frame needs a DEM (the terrain under every item)")]
    NeedsDem {
        /// The frame asked for.
        frame: &'static str,
    },
    /// The file's extension names no mission format.
    #[error(
        "{path}: unknown mission format; use .plan (QGroundControl), .waypoints or .txt (QGC WPL 110), .kml or .geojson"
    )]
    UnknownFormat {
        /// The file.
        path: String,
    },
}
