//! `Mover`: a moving box obstacle, and the conversions `Scene` and `ObstacleWorld` share for
//! movers (paths in, boxes at a time out).

use dastar::grid::{Aabb, GridError, Mover, MoverConfig, Scene};
use dastar::nalgebra::Vector3;
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::convert::{Int, point3, rows_array, whole};
use crate::detach;
use crate::errors::PyDastarError;

/// A moving box obstacle: a box of `size_m` whose centre follows the timed piecewise-linear
/// `path` of `(t, x, y, z)` rows, once (holding its end positions) or looped.
#[pyclass(name = "Mover", module = "dastar_rs", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub struct PyMover {
    /// The mover.
    pub inner: Mover,
}

/// A grid error as a Python exception.
fn to_py(e: GridError) -> PyErr {
    PyDastarError::from(e).into()
}

/// The mover of a size `(x, y, z)` and a `(K, 4)` array-like path of `t, x, y, z` rows.
pub(crate) fn mover_from_python(
    size_m: &Bound<'_, PyAny>,
    path: &Bound<'_, PyAny>,
    looped: bool,
) -> PyResult<Mover> {
    let size = Vector3::from(point3(size_m, "size_m")?.coords);
    let knots = crate::convert::float_rows::<4>(path, "path", "(K, 4) (t, x, y, z)")?;
    Mover::build(size, knots, looped).map_err(to_py)
}

/// The `(M, 6)` float64 array of every mover's box at `t_s`.
pub(crate) fn boxes_at<'py>(
    py: Python<'py>,
    movers: &[Mover],
    t_s: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = movers
        .iter()
        .map(|m| m.aabb_at(t_s).map(|b| b.to_array()))
        .collect::<Result<Vec<[f64; 6]>, GridError>>()
        .map_err(to_py)?;
    rows_array(py, &rows)
}

/// The movers as Python `Mover` objects.
pub(crate) fn movers_list(movers: &[Mover]) -> Vec<PyMover> {
    movers
        .iter()
        .map(|m| PyMover { inner: m.clone() })
        .collect()
}

/// `MoverConfig::default()`'s speed range, the Python default of `mover_speed_mps`.
pub(crate) fn default_speed_mps() -> (f64, f64) {
    let [lo, hi] = MoverConfig::default().speed_mps;
    (lo, hi)
}

/// `MoverConfig::default()`'s altitude band, the Python default of `mover_altitude_m`.
pub(crate) fn default_altitude_m() -> (f64, f64) {
    let [lo, hi] = MoverConfig::default().altitude_m;
    (lo, hi)
}

/// `MoverConfig::default()`'s box size, the Python default of `mover_size_m`.
pub(crate) fn default_size_m() -> (f64, f64, f64) {
    let [x, y, z] = MoverConfig::default().size_m;
    (x, y, z)
}

/// The keyword arguments of `Scene.random_urban` and `Scene.city` that add seeded movers.
pub(crate) struct MoverKeywords {
    /// `movers`: how many.
    pub count: Int,
    /// `mover_speed_mps`.
    pub speed_mps: (f64, f64),
    /// `mover_altitude_m`.
    pub altitude_m: (f64, f64),
    /// `mover_size_m`.
    pub size_m: (f64, f64, f64),
    /// `mover_seed`.
    pub seed: Int,
}

impl MoverKeywords {
    /// `scene` with the movers asked for; unchanged (and the mover keywords unchecked) for none.
    pub(crate) fn add_to(self, py: Python<'_>, scene: Scene) -> PyResult<Scene> {
        let count: usize = whole(py, "movers", self.count)?;
        let seed: u64 = whole(py, "mover_seed", self.seed)?;
        if count == 0 {
            return Ok(scene);
        }
        let config = MoverConfig {
            count,
            speed_mps: [self.speed_mps.0, self.speed_mps.1],
            altitude_m: [self.altitude_m.0, self.altitude_m.1],
            size_m: [self.size_m.0, self.size_m.1, self.size_m.2],
            seed,
            ..MoverConfig::default()
        };
        detach(py, || scene.with_random_movers(&config))
    }
}

#[pymethods]
impl PyMover {
    /// A box of `size_m` `(x, y, z)` metres whose centre follows `path`, a `(K, 4)` array of
    /// `t, x, y, z` rows with strictly increasing `t`; `loop=True` repeats it with period
    /// `last t - first t` (it must end where it starts), otherwise it holds its end positions.
    #[new]
    #[pyo3(signature = (size_m, path, r#loop = false))]
    fn new(size_m: &Bound<'_, PyAny>, path: &Bound<'_, PyAny>, r#loop: bool) -> PyResult<Self> {
        Ok(Self {
            inner: mover_from_python(size_m, path, r#loop)?,
        })
    }

    /// The box's edge lengths `(x, y, z)`, metres.
    #[getter]
    fn size_m(&self) -> (f64, f64, f64) {
        let s = self.inner.size_m();
        (s.x, s.y, s.z)
    }

    /// The `(K, 4)` float64 array of knots `t, x, y, z` of the box centre.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows_array(py, self.inner.knots())
    }

    /// Whether the path repeats.
    #[getter]
    fn r#loop(&self) -> bool {
        self.inner.is_looped()
    }

    /// The period of a looped path, seconds; `None` when it does not loop.
    #[getter]
    fn period_s(&self) -> Option<f64> {
        self.inner.period_s()
    }

    /// The box at time `t_s` as `(min_x, min_y, min_z, max_x, max_y, max_z)`.
    fn aabb_at(&self, t_s: f64) -> PyResult<(f64, f64, f64, f64, f64, f64)> {
        let [a, b, c, d, e, f] = self.inner.aabb_at(t_s).map_err(to_py)?.to_array();
        Ok((a, b, c, d, e, f))
    }

    fn __repr__(&self) -> String {
        let s = self.inner.size_m();
        let span = self.inner.swept_aabb();
        format!(
            "Mover(size_m=({:?}, {:?}, {:?}), knots={}, loop={}, sweeps={:?})",
            s.x,
            s.y,
            s.z,
            self.inner.knots().len(),
            if self.inner.is_looped() {
                "True"
            } else {
                "False"
            },
            Aabb::to_array(&span)
        )
    }
}
