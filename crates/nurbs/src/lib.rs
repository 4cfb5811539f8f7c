//! NURBS curves for dastar: the smoothing stage of the Density-A* pipeline (§2.2.2 of the
//! paper) and the time-optimal speed profile along the smoothed path.
//!
//! - [`NurbsCurve`]: a validated, clamped rational B-spline in 3D; points, first and second
//!   derivatives (Piegl & Tiller A2.1–A2.3, A4.2), curvature, arc length (adaptive
//!   Gauss–Legendre), the inverse map from arc length to parameter, sampling evenly in arc
//!   length, and batch evaluation into caller buffers without allocation.
//! - Knot vectors: [`clamped_uniform_knots`] and [`chord_length_knots`].
//! - The paper's weights: [`NurbsCurve::from_waypoints`] makes the waypoints the control points
//!   and weights them by Eq. 8 with a per-waypoint curvature index ([`curvature_indices`],
//!   [`density_weights`]), so the mobility setting `alpha` really changes the curve.
//!
//! Conventions: world frame ENU, z up, metres; curvature in 1/m. Parameters live in the curve's
//! [`domain`](NurbsCurve::domain) (`[0, 1]` for curves this crate builds); a parameter outside it
//! is an error ([`NurbsError::ParameterOutsideDomain`]), never clamped silently. Degrees go up to
//! [`MAX_DEGREE`].
//!
//! # Example
//! ```
//! use approx::assert_relative_eq;
//! use dastar_nurbs::{NurbsCurve, SmoothingConfig};
//! use nalgebra::Point3;
//!
//! // Waypoints from the planner, with their obstacle densities.
//! let waypoints = [
//!     Point3::new(0.0, 0.0, 2.0),
//!     Point3::new(10.0, 0.0, 2.0),
//!     Point3::new(10.0, 8.0, 4.0),
//!     Point3::new(20.0, 8.0, 4.0),
//! ];
//! let d_obs = [0.0, 0.15, 0.08, 0.0];
//! let curve = NurbsCurve::from_waypoints(&waypoints, &d_obs, &SmoothingConfig::default())?;
//!
//! // The curve starts and ends at the first and last waypoint.
//! assert_relative_eq!(curve.point(0.0)?, waypoints[0], epsilon = 1e-12);
//! assert_relative_eq!(curve.point(1.0)?, waypoints[3], epsilon = 1e-12);
//!
//! // 100 points 1/99 of the length apart, and their curvature, into reusable buffers.
//! let params = curve.parameters_by_arc_length(100)?;
//! let mut points = vec![Point3::origin(); params.len()];
//! let mut kappa = vec![0.0; params.len()];
//! curve.evaluate_into(&params, &mut points)?;
//! curve.curvature_into(&params, &mut kappa)?;
//! let step = curve.arc_length() / 99.0;
//! assert_relative_eq!(curve.arc_length_between(params[10], params[11])?, step, max_relative = 1e-6);
//! assert!(kappa.iter().all(|k| k.is_finite() && *k >= 0.0));
//! # Ok::<(), dastar_nurbs::NurbsError>(())
//! ```
#![warn(missing_docs)]

mod curvature_bound;
mod curve;
mod error;
mod knots;
mod resample;
mod speed;
mod weights;

pub use curvature_bound::CURVATURE_TOLERANCE;
pub use curve::{
    ARC_LENGTH_TOLERANCE, ArcLengthParameters, ArcLengthSamples, MAX_ARC_LENGTH_SAMPLES,
    MAX_DERIVATIVE_ORDER, NurbsCurve,
};
pub use error::{NurbsError, Result};
pub use knots::{
    KnotKind, MAX_DEGREE, chord_length_knots, chord_length_parameters, clamped_uniform_knots,
};
pub use speed::{
    ArcLengthPath, INTERVAL_SAMPLES, LimitNorm, MAX_GRID_POINTS, SpeedLimits, Trajectory,
    time_optimal, trapezoidal,
};
pub use weights::{SmoothingConfig, clearance_curvature_bound, curvature_indices, density_weights};

/// The math crate dastar is built on, re-exported so users get the same version.
pub use nalgebra;
