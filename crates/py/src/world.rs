//! `ObstacleWorld` and the `Certificate` its swept-sphere check returns.

use dastar::grid::{Aabb, Certificate, ObstacleId, ObstacleWorld};
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::convert::{point3, points_from, rows_array, tuple3};
use crate::detach;
use crate::errors::PyDastarError;
use crate::grid::{PyScene, PyVoxelGrid, aabb, boxes_from_python};
use crate::mover::{PyMover, boxes_at, movers_list};

/// Axis-aligned box obstacles in a bounding-volume hierarchy, for certifying that a sampled
/// curve swept by a sphere touches none of them.
#[pyclass(name = "ObstacleWorld", module = "dastar_rs", frozen)]
pub struct PyObstacleWorld {
    /// The world.
    pub(crate) inner: ObstacleWorld,
}

impl From<ObstacleWorld> for PyObstacleWorld {
    fn from(inner: ObstacleWorld) -> Self {
        Self { inner }
    }
}

#[pymethods]
impl PyObstacleWorld {
    /// A world of an `(n, 6)` array-like of boxes `(min_x, min_y, min_z, max_x, max_y, max_z)`.
    #[staticmethod]
    fn from_boxes(py: Python<'_>, boxes: &Bound<'_, PyAny>) -> PyResult<Self> {
        let boxes: Vec<Aabb> = boxes_from_python(boxes)?.into_iter().map(aabb).collect();
        let inner = detach(py, || ObstacleWorld::from_boxes(&boxes))?;
        Ok(Self { inner })
    }

    /// A world of a scene's obstacles, in the scene's order, and its movers.
    #[staticmethod]
    fn from_scene(py: Python<'_>, scene: &Bound<'_, PyScene>) -> PyResult<Self> {
        let scene = &scene.borrow().inner;
        let inner = detach(py, || ObstacleWorld::from_scene(scene))?;
        Ok(Self { inner })
    }

    /// A world of a grid's occupied cells, merged into few boxes.
    #[staticmethod]
    fn from_grid(py: Python<'_>, grid: &Bound<'_, PyVoxelGrid>) -> PyResult<Self> {
        let grid = &grid.get().inner;
        let inner = detach(py, || ObstacleWorld::from_grid(grid))?;
        Ok(Self { inner })
    }

    /// The `(n, 6)` float64 array of boxes; a box's row is the index certificates report.
    #[getter]
    fn boxes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<[f64; 6]> = self.inner.boxes().iter().map(Aabb::to_array).collect();
        rows_array(py, &rows)
    }

    /// Certifies the polyline through the `(M, 3)` samples for a sphere of `radius_m` metres.
    fn certify(
        &self,
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        radius_m: f64,
    ) -> PyResult<PyCertificate> {
        let samples = points_from(points, "points")?;
        let certificate = detach(py, || self.inner.certify(&samples, radius_m))?;
        Ok(PyCertificate::from(certificate))
    }

    /// `(distance_m, box index)` from `point` to the nearest box, or `None` when the world is
    /// empty.
    fn distance_to_nearest(&self, point: &Bound<'_, PyAny>) -> PyResult<Option<(f64, usize)>> {
        let p = point3(point, "point")?;
        if !p.iter().all(|v| v.is_finite()) {
            return Err(
                PyDastarError::from(dastar::grid::GridError::NonFinitePoint {
                    what: "point",
                    x: p.x,
                    y: p.y,
                    z: p.z,
                })
                .into(),
            );
        }
        Ok(self.inner.distance_to_nearest(&p))
    }

    /// The movers (from the scene the world was made of), in the scene's order.
    #[getter]
    fn movers(&self) -> Vec<PyMover> {
        movers_list(self.inner.movers())
    }

    /// The `(M, 6)` float64 array of every mover's box at time `t_s`.
    fn movers_at<'py>(&self, py: Python<'py>, t_s: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        boxes_at(py, self.inner.movers(), t_s)
    }

    /// `(distance_m, kind, index)` from `point` to the nearest obstacle at time `t_s`, static
    /// boxes and movers at their place then: `kind` is `"box"` (a row of `boxes`) or `"mover"`
    /// (an entry of `movers`). `None` when the world holds neither.
    fn distance_to_nearest_at(
        &self,
        point: &Bound<'_, PyAny>,
        t_s: f64,
    ) -> PyResult<Option<(f64, &'static str, usize)>> {
        let p = point3(point, "point")?;
        let nearest = self
            .inner
            .distance_to_nearest_at(&p, t_s)
            .map_err(PyDastarError::from)?;
        Ok(nearest.map(|(d, id)| match id {
            ObstacleId::Static(i) => (d, "box", i),
            ObstacleId::Mover(i) => (d, "mover", i),
        }))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        match self.inner.movers().len() {
            0 => format!("ObstacleWorld(boxes={})", self.inner.len()),
            n => format!("ObstacleWorld(boxes={}, movers={n})", self.inner.len()),
        }
    }
}

/// The outcome of `ObstacleWorld.certify`: clear (with the minimum clearance) or the first
/// collision.
#[pyclass(name = "Certificate", module = "dastar_rs", frozen, eq)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PyCertificate {
    /// The certificate.
    pub(crate) inner: Certificate,
}

impl From<Certificate> for PyCertificate {
    fn from(inner: Certificate) -> Self {
        Self { inner }
    }
}

#[pymethods]
impl PyCertificate {
    /// Whether the swept sphere stays clear of every box.
    #[getter]
    fn ok(&self) -> bool {
        self.inner.is_clear()
    }

    /// The smallest distance from any point of the polyline to a box, metres, exact along
    /// every segment (`inf` for an empty world); `None` on a collision.
    #[getter]
    fn min_clearance_m(&self) -> Option<f64> {
        self.inner.min_clearance_m()
    }

    /// The segment (from sample `i` to `i + 1`) where the minimum clearance occurs; `None` on a
    /// collision.
    #[getter]
    fn at_index(&self) -> Option<usize> {
        match self.inner {
            Certificate::Clear { at_index, .. } => Some(at_index),
            Certificate::Collision { .. } => None,
        }
    }

    /// Where along that segment the minimum clearance occurs, in `[0, 1]`; `None` on a
    /// collision.
    #[getter]
    fn at_parameter(&self) -> Option<f64> {
        match self.inner {
            Certificate::Clear { parameter, .. } => Some(parameter),
            Certificate::Collision { .. } => None,
        }
    }

    /// The point of the polyline where the minimum clearance occurs, metres; `None` on a
    /// collision.
    #[getter]
    fn at_point(&self) -> Option<(f64, f64, f64)> {
        match self.inner {
            Certificate::Clear { point, .. } => Some(tuple3(point)),
            Certificate::Collision { .. } => None,
        }
    }

    /// The first segment (from sample `i` to `i + 1`) along which the sphere touches a box;
    /// `None` when clear.
    #[getter]
    fn collision_index(&self) -> Option<usize> {
        match self.inner {
            Certificate::Collision { segment_index, .. } => Some(segment_index),
            Certificate::Clear { .. } => None,
        }
    }

    /// Where along that segment the first contact happens, in `[0, 1]`; `None` when clear.
    #[getter]
    fn collision_parameter(&self) -> Option<f64> {
        match self.inner {
            Certificate::Collision { parameter, .. } => Some(parameter),
            Certificate::Clear { .. } => None,
        }
    }

    /// The sphere's centre at first contact, metres; `None` when clear.
    #[getter]
    fn collision_point(&self) -> Option<(f64, f64, f64)> {
        match self.inner {
            Certificate::Collision { point, .. } => Some(tuple3(point)),
            Certificate::Clear { .. } => None,
        }
    }

    /// The box touched on a collision, or the box nearest the minimum-clearance point when
    /// clear (`None` for an empty world).
    #[getter]
    fn obstacle(&self) -> Option<usize> {
        match self.inner {
            Certificate::Collision { obstacle, .. } => Some(obstacle),
            Certificate::Clear {
                nearest_obstacle, ..
            } => nearest_obstacle,
        }
    }

    fn __bool__(&self) -> bool {
        self.inner.is_clear()
    }

    fn __repr__(&self) -> String {
        match self.inner {
            Certificate::Clear {
                min_clearance_m,
                at_index,
                parameter,
                nearest_obstacle,
                ..
            } => {
                let nearest = nearest_obstacle.map_or_else(|| "None".to_owned(), |i| i.to_string());
                format!(
                    "Certificate(ok=True, min_clearance_m={min_clearance_m:?}, \
                     at_index={at_index}, at_parameter={parameter:?}, obstacle={nearest})"
                )
            }
            Certificate::Collision {
                segment_index,
                parameter,
                point,
                obstacle,
            } => format!(
                "Certificate(ok=False, collision_index={segment_index}, \
                 collision_parameter={parameter:?}, collision_point=({:?}, {:?}, {:?}), \
                 obstacle={obstacle})",
                point.x, point.y, point.z
            ),
        }
    }
}
