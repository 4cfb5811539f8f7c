//! The error type of `dastar-nurbs`.

/// Everything that can go wrong building, evaluating or time-parameterising a curve.
///
/// Every variant carries the offending values, and its message prints them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NurbsError {
    /// An input is out of range; the message names it and its value.
    #[error("invalid {name}: {reason}")]
    InvalidInput {
        /// The argument or field.
        name: &'static str,
        /// What was wrong, with the value.
        reason: String,
    },
    /// The degree is 0 or above [`crate::MAX_DEGREE`].
    #[error("degree must be in 1..={max}, got {degree}")]
    InvalidDegree {
        /// The rejected degree.
        degree: usize,
        /// The largest supported degree, [`crate::MAX_DEGREE`].
        max: usize,
    },
    /// A curve of degree `p` needs at least `p + 1` control points.
    #[error("a degree-{degree} curve needs at least {} control points, got {count}", degree + 1)]
    TooFewControlPoints {
        /// Control points given.
        count: usize,
        /// The degree asked for.
        degree: usize,
    },
    /// The knot vector's length is not `n + p + 1`.
    #[error("expected {expected} knots (control points + degree + 1), got {actual}")]
    KnotCount {
        /// `n + p + 1`.
        expected: usize,
        /// Knots given.
        actual: usize,
    },
    /// A knot is smaller than the one before it.
    #[error("knots must be non-decreasing: knot {index} is {value}, after {previous}")]
    KnotsNotNondecreasing {
        /// Index of the offending knot.
        index: usize,
        /// `knots[index - 1]`.
        previous: f64,
        /// `knots[index]`.
        value: f64,
    },
    /// A weight is zero or negative.
    #[error("weights must be positive, weight {index} is {value}")]
    NonPositiveWeight {
        /// Index of the offending weight.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A value is NaN or infinite.
    #[error("{what} {index} is not finite")]
    NonFinite {
        /// What the value is (`"control point"`, `"weight"`, `"knot"`, `"waypoint"`, `"d_obs"`).
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// An end knot is not repeated exactly `degree + 1` times, so the curve would not start
    /// (or end) at the first (or last) control point.
    #[error(
        "knot vector is not clamped at the {end}: the end knot appears {multiplicity} times, degree + 1 = {required} required"
    )]
    NotClamped {
        /// `"start"` or `"end"`.
        end: &'static str,
        /// How many times the end knot appears.
        multiplicity: usize,
        /// `degree + 1`.
        required: usize,
    },
    /// An interior knot is repeated more than `degree` times (the curve would break apart there).
    #[error(
        "interior knot {value} (from index {index}) appears {multiplicity} times, at most the degree {degree} allowed"
    )]
    KnotMultiplicity {
        /// Index of its first occurrence.
        index: usize,
        /// The knot value.
        value: f64,
        /// How many times it appears.
        multiplicity: usize,
        /// The degree (the largest allowed interior multiplicity).
        degree: usize,
    },
    /// The parameter domain `[min, max]` is empty (all knots equal).
    #[error("the parameter domain [{min}, {max}] is degenerate")]
    DegenerateDomain {
        /// First knot.
        min: f64,
        /// Last knot.
        max: f64,
    },
    /// A curve parameter lies outside the domain (or is NaN).
    #[error("parameter {u} lies outside the curve's domain [{min}, {max}]")]
    ParameterOutsideDomain {
        /// The rejected parameter.
        u: f64,
        /// Start of the domain.
        min: f64,
        /// End of the domain.
        max: f64,
    },
    /// A derivative order above [`crate::MAX_DERIVATIVE_ORDER`] was asked for.
    #[error("derivative order {order} is not supported (at most {max})")]
    DerivativeOrder {
        /// The rejected order.
        order: usize,
        /// The largest supported order.
        max: usize,
    },
    /// Two slices that must have the same length do not.
    #[error("{what}: expected length {expected}, got {actual}")]
    LengthMismatch {
        /// Which slice.
        what: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        actual: usize,
    },
    /// Fewer than two waypoints (a curve needs a start and an end).
    #[error("need at least 2 waypoints, got {count}")]
    TooFewWaypoints {
        /// Waypoints given.
        count: usize,
    },
    /// Two consecutive points coincide, so the direction (turning angle, chord length) between
    /// them is undefined.
    #[error("points {} and {index} coincide (distance {distance} m)", index - 1)]
    DuplicatePoints {
        /// Index of the second of the two points.
        index: usize,
        /// Their distance.
        distance: f64,
    },
    /// An obstacle density is outside `[0, 1]`.
    #[error("d_obs {index} is {value}, outside [0, 1]")]
    DensityOutOfRange {
        /// Index of the waypoint.
        index: usize,
        /// The rejected density.
        value: f64,
    },
    /// An arc length outside `[0, length]` was asked for (or NaN).
    #[error("arc length {s} m lies outside [0, {length}] m")]
    ArcLengthOutOfRange {
        /// The rejected arc length.
        s: f64,
        /// The curve's length.
        length: f64,
    },
    /// Fewer than two samples were asked for (the ends are always sampled).
    #[error("need at least 2 samples, got {count}")]
    TooFewSamples {
        /// Samples asked for.
        count: usize,
    },
    /// More samples were asked for than [`crate::MAX_ARC_LENGTH_SAMPLES`]: refused before
    /// allocating them.
    #[error("at most {max} samples can be asked for, got {count}")]
    TooManySamples {
        /// Samples asked for.
        count: usize,
        /// The limit, [`crate::MAX_ARC_LENGTH_SAMPLES`].
        max: usize,
    },
    /// The speed-profile solver (clarabel) did not reach an optimal solution.
    #[error("speed-profile solver failed: {status}")]
    SolverFailed {
        /// Clarabel's final status (for example `MaxIterations`, `NumericalError`), or what
        /// went wrong setting the problem up.
        status: String,
    },
}

/// `Result` with [`NurbsError`].
pub type Result<T, E = NurbsError> = std::result::Result<T, E>;
