//! `NurbsCurve`, the speed profiles `time_optimal` and `trapezoidal`, and the `Trajectory` they
//! return.
//!
//! Parameters in, points out follow `scipy.interpolate.BSpline`: an array of parameters of shape
//! `S` gives points of shape `S + (3,)` and curvatures of shape `S`, so a 1-D array of `M`
//! parameters gives `(M, 3)` and a Python float gives `(3,)` (a 0-d array for the curvature).

use dastar::nalgebra::{Point3, Vector3};
use dastar::nurbs::{
    KnotKind, LimitNorm, NurbsCurve, NurbsError, SmoothingConfig, SpeedLimits, Trajectory,
    trapezoidal,
};
use numpy::{PyArray1, PyArrayDyn};
use pyo3::prelude::*;

use crate::convert::{
    Int, flat_points, flat_vectors, float_array, float_vector, points_array, points_from,
    shaped_array, vectors_array, whole,
};
use crate::detach;

/// The Python names of the knot placements.
const KNOTS: [(&str, KnotKind); 2] = [
    ("chord_length", KnotKind::ChordLength),
    ("clamped_uniform", KnotKind::ClampedUniform),
];

/// The Python names of the limit norms.
const NORMS: [(&str, LimitNorm); 2] = [
    ("euclidean", LimitNorm::Euclidean),
    ("per_axis", LimitNorm::PerAxis),
];

/// The value called `name` in `table`, or an `InvalidInput` error for argument `field`.
fn lookup<T: Copy>(table: &[(&str, T)], field: &'static str, name: &str) -> Result<T, NurbsError> {
    table
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, v)| v)
        .ok_or_else(|| {
            let names: Vec<String> = table.iter().map(|(n, _)| format!("'{n}'")).collect();
            NurbsError::InvalidInput {
                name: field,
                reason: format!("must be one of {}, got '{name}'", names.join(", ")),
            }
        })
}

/// The Python name of `value` in `table`.
fn name_of<T: Copy + PartialEq>(table: &[(&'static str, T)], value: T) -> &'static str {
    table
        .iter()
        .find(|(_, v)| *v == value)
        .map_or("?", |&(n, _)| n)
}

/// The knot placement called `name`.
pub(crate) fn lookup_knots(name: &str) -> Result<KnotKind, NurbsError> {
    lookup(&KNOTS, "knots", name)
}

/// The Python name of a knot placement.
pub(crate) fn knots_name(kind: KnotKind) -> &'static str {
    name_of(&KNOTS, kind)
}

/// `shape + (3,)`: the shape of the points or vectors at parameters of `shape`.
fn with_xyz(shape: &[usize]) -> Vec<usize> {
    let mut out = shape.to_vec();
    out.push(3);
    out
}

/// A non-uniform rational B-spline curve in 3D (Eq. 6 of the paper), validated on construction:
/// clamped, so it starts at the first control point and ends at the last. Compare curves with
/// `==`.
#[pyclass(name = "NurbsCurve", module = "dastar_rs", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct PyNurbsCurve {
    /// The curve.
    pub(crate) inner: NurbsCurve,
}

impl From<NurbsCurve> for PyNurbsCurve {
    fn from(inner: NurbsCurve) -> Self {
        Self { inner }
    }
}

#[pymethods]
impl PyNurbsCurve {
    /// A curve from `(n, 3)` control points, `(n,)` weights, `(n + degree + 1,)` knots and its
    /// degree.
    #[new]
    fn new(
        py: Python<'_>,
        control_points: &Bound<'_, PyAny>,
        weights: &Bound<'_, PyAny>,
        knots: &Bound<'_, PyAny>,
        degree: Int,
    ) -> PyResult<Self> {
        let control_points = points_from(control_points, "control_points")?;
        let weights = float_vector(weights, "weights")?;
        let knots = float_vector(knots, "knots")?;
        let degree: usize = whole(py, "degree", degree)?;
        let inner = NurbsCurve::new(degree, control_points, weights, knots)
            .map_err(crate::errors::PyDastarError::from)?;
        Ok(Self { inner })
    }

    /// The paper's smoothing curve through waypoints (§2.2.2): control points = waypoints,
    /// weights from Eq. 8 with a per-waypoint curvature index; defaults are
    /// `SmoothingConfig::default()`.
    #[staticmethod]
    #[pyo3(
        signature = (
            points,
            d_obs,
            *,
            degree = Int::from(SmoothingConfig::default().degree as i128),
            alpha = SmoothingConfig::default().alpha,
            w_low = SmoothingConfig::default().w_low,
            w_high = SmoothingConfig::default().w_high,
            eps = SmoothingConfig::default().eps,
            knots = knots_name(SmoothingConfig::default().knots),
        ),
        text_signature = "(points, d_obs, *, degree=3, alpha=0.5, w_low=0.5, w_high=10.0, \
            eps=0.001, knots='chord_length')"
    )]
    #[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
    fn from_waypoints(
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        d_obs: &Bound<'_, PyAny>,
        degree: Int,
        alpha: f64,
        w_low: f64,
        w_high: f64,
        eps: f64,
        knots: &str,
    ) -> PyResult<Self> {
        let points = points_from(points, "points")?;
        let d_obs = float_vector(d_obs, "d_obs")?;
        let config = SmoothingConfig {
            degree: whole(py, "degree", degree)?,
            alpha,
            w_low,
            w_high,
            eps,
            knots: lookup_knots(knots).map_err(crate::errors::PyDastarError::from)?,
            max_curvature_per_m: None,
        };
        detach(py, || NurbsCurve::from_waypoints(&points, &d_obs, &config)).map(Self::from)
    }

    /// Points `C(u)`: shape `np.shape(u) + (3,)`.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (shape, params) = float_array(u, "u")?;
        let flat = detach(py, || {
            let mut out = vec![Point3::origin(); params.len()];
            self.inner.evaluate_into(&params, &mut out)?;
            Ok::<_, NurbsError>(flat_points(&out))
        })?;
        shaped_array(py, &with_xyz(&shape), flat)
    }

    /// The `order`-th derivative with respect to `u` (0, 1 or 2): shape `np.shape(u) + (3,)`.
    #[pyo3(signature = (u, order = Int::Fits(1)), text_signature = "($self, u, order=1)")]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
        order: Int,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let order: usize = whole(py, "order", order)?;
        let (shape, params) = float_array(u, "u")?;
        let flat = detach(py, || {
            let mut out = vec![Vector3::zeros(); params.len()];
            self.inner.derivatives_into(&params, order, &mut out)?;
            Ok::<_, NurbsError>(flat_vectors(&out))
        })?;
        shaped_array(py, &with_xyz(&shape), flat)
    }

    /// Curvature `κ(u)` in 1/m: shape `np.shape(u)`.
    fn curvature<'py>(
        &self,
        py: Python<'py>,
        u: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (shape, params) = float_array(u, "u")?;
        let values = detach(py, || {
            let mut out = vec![0.0; params.len()];
            self.inner.curvature_into(&params, &mut out)?;
            Ok::<_, NurbsError>(out)
        })?;
        shaped_array(py, &shape, values)
    }

    /// The curve's length, metres.
    fn length(&self, py: Python<'_>) -> PyResult<f64> {
        detach(py, || Ok::<_, NurbsError>(self.inner.arc_length()))
    }

    /// The signed length of the curve from parameter `u0` to `u1`, metres.
    fn arc_length_between(&self, py: Python<'_>, u0: f64, u1: f64) -> PyResult<f64> {
        detach(py, || self.inner.arc_length_between(u0, u1))
    }

    /// The parameter at which the length from the start of the curve is `s` metres.
    fn parameter_at_length(&self, py: Python<'_>, s: f64) -> PyResult<f64> {
        detach(py, || self.inner.parameter_at_length(s))
    }

    /// `(n,)` parameters whose points are evenly spaced in arc length, ends included.
    fn parameters_by_arc_length<'py>(
        &self,
        py: Python<'py>,
        n: Int,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n: usize = whole(py, "n", n)?;
        let params = detach(py, || self.inner.parameters_by_arc_length(n))?;
        Ok(PyArray1::from_vec(py, params))
    }

    /// `(n, 3)` points evenly spaced in arc length, ends included.
    fn sample_by_arc_length<'py>(
        &self,
        py: Python<'py>,
        n: Int,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n: usize = whole(py, "n", n)?;
        let points = detach(py, || self.inner.sample_by_arc_length(n))?;
        points_array(py, &points)
    }

    /// `(n, 3)` control points.
    #[getter]
    fn control_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        points_array(py, self.inner.control_points())
    }

    /// `(n,)` weights.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.weights())
    }

    /// `(n + degree + 1,)` knots.
    #[getter]
    fn knots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.knots())
    }

    /// The degree.
    #[getter]
    fn degree(&self) -> usize {
        self.inner.degree()
    }

    /// `(first knot, last knot)`: the parameters the curve accepts.
    #[getter]
    fn domain(&self) -> (f64, f64) {
        self.inner.domain()
    }

    fn __repr__(&self) -> String {
        let (min, max) = self.inner.domain();
        format!(
            "NurbsCurve(degree={}, control_points={}, length_m={:.3}, domain=({min:?}, {max:?}))",
            self.inner.degree(),
            self.inner.control_points().len(),
            self.inner.arc_length()
        )
    }
}

/// A time-parameterised path: samples of time, arc length, position, velocity and acceleration.
#[pyclass(name = "Trajectory", module = "dastar_rs", frozen)]
pub struct PyTrajectory {
    /// The trajectory.
    pub(crate) inner: Trajectory,
}

impl From<Trajectory> for PyTrajectory {
    fn from(inner: Trajectory) -> Self {
        Self { inner }
    }
}

#[pymethods]
impl PyTrajectory {
    /// `(M,)` time of each sample, seconds from 0.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.t_s)
    }

    /// `(M,)` arc length of each sample, metres.
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.s_m)
    }

    /// `(M, 3)` positions, metres.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        points_array(py, &self.inner.position)
    }

    /// `(M, 3)` velocities, m/s.
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vectors_array(py, &self.inner.velocity)
    }

    /// `(M, 3)` accelerations, m/s².
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vectors_array(py, &self.inner.acceleration)
    }

    /// Time of the last sample, seconds.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner.duration_s()
    }

    /// Largest sampled speed, m/s.
    #[getter]
    fn max_speed_mps(&self) -> f64 {
        self.inner.max_speed_mps()
    }

    /// Largest sampled acceleration norm, m/s².
    #[getter]
    fn max_acceleration_mps2(&self) -> f64 {
        self.inner.max_acceleration_mps2()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Trajectory(samples={}, length_m={:.3}, duration_s={:.3}, max_speed_mps={:.3}, \
             max_acceleration_mps2={:.3})",
            self.inner.len(),
            self.inner.s_m.last().copied().unwrap_or(0.0),
            self.inner.duration_s(),
            self.inner.max_speed_mps(),
            self.inner.max_acceleration_mps2()
        )
    }
}

/// The Python argument name of a `SpeedLimits` field.
fn limit_argument(field: &'static str) -> &'static str {
    match field {
        "v_max_mps" => "v_max",
        "a_max_mps2" => "a_max",
        other => other,
    }
}

/// Checked speed limits, errors naming the Python arguments.
pub(crate) fn speed_limits(
    py: Python<'_>,
    v_max: f64,
    a_max: f64,
    samples: Int,
    max_spacing_m: Option<f64>,
    norm: &str,
) -> PyResult<SpeedLimits> {
    let limits = SpeedLimits {
        v_max_mps: v_max,
        a_max_mps2: a_max,
        samples: whole(py, "samples", samples)?,
        max_spacing_m,
        bound: lookup(&NORMS, "norm", norm).map_err(crate::errors::PyDastarError::from)?,
    };
    limits
        .validate()
        .map_err(|e| match e {
            NurbsError::InvalidInput { name, reason } => NurbsError::InvalidInput {
                name: limit_argument(name),
                reason,
            },
            other => other,
        })
        .map_err(crate::errors::PyDastarError::from)?;
    Ok(limits)
}

/// The Python name of a limit norm.
pub(crate) fn norm_name(norm: LimitNorm) -> &'static str {
    name_of(&NORMS, norm)
}

/// The minimum-time traversal of `curve`, at rest at both ends, under `|v| ≤ v_max` and
/// `|a| ≤ a_max` (a convex second-order-cone program solved with clarabel); defaults are
/// `SpeedLimits::default()`.
#[pyfunction(name = "time_optimal")]
#[pyo3(
    signature = (
        curve,
        *,
        v_max = SpeedLimits::default().v_max_mps,
        a_max = SpeedLimits::default().a_max_mps2,
        samples = Int::from(SpeedLimits::default().samples as i128),
        max_spacing_m = SpeedLimits::default().max_spacing_m,
        norm = norm_name(SpeedLimits::default().bound),
    ),
    text_signature = "(curve, *, v_max=5.0, a_max=2.0, samples=80, max_spacing_m=0.75, norm='euclidean')"
)]
pub fn py_time_optimal(
    py: Python<'_>,
    curve: &Bound<'_, PyNurbsCurve>,
    v_max: f64,
    a_max: f64,
    samples: Int,
    max_spacing_m: Option<f64>,
    norm: &str,
) -> PyResult<PyTrajectory> {
    let limits = speed_limits(py, v_max, a_max, samples, max_spacing_m, norm)?;
    let curve = &curve.get().inner;
    // A degree-1 curve (straight legs) comes to rest at every corner, as the path generator's.
    detach(py, || dastar::pipeline::speed_profile(curve, &limits)).map(PyTrajectory::from)
}

/// The curvature-limited trapezoidal profile along `curve`, at rest at both ends: the baseline,
/// never faster than `time_optimal` under the same limits.
#[pyfunction(name = "trapezoidal")]
#[pyo3(
    signature = (
        curve,
        *,
        v_max = SpeedLimits::default().v_max_mps,
        a_max = SpeedLimits::default().a_max_mps2,
        samples = Int::from(SpeedLimits::default().samples as i128),
        max_spacing_m = SpeedLimits::default().max_spacing_m,
        norm = norm_name(SpeedLimits::default().bound),
    ),
    text_signature = "(curve, *, v_max=5.0, a_max=2.0, samples=80, max_spacing_m=0.75, norm='euclidean')"
)]
pub fn py_trapezoidal(
    py: Python<'_>,
    curve: &Bound<'_, PyNurbsCurve>,
    v_max: f64,
    a_max: f64,
    samples: Int,
    max_spacing_m: Option<f64>,
    norm: &str,
) -> PyResult<PyTrajectory> {
    let limits = speed_limits(py, v_max, a_max, samples, max_spacing_m, norm)?;
    let curve = &curve.get().inner;
    detach(py, || trapezoidal(curve, &limits)).map(PyTrajectory::from)
}
