//! `Pipeline`, `plan_path` and the `PipelineResult` holding every stage's output: the facade's
//! end-to-end path generator (plan → simplify → fit → certify → speed profile).

use std::path::PathBuf;
use std::sync::Mutex;

use dastar::grid::VoxelGrid;
use dastar::nalgebra::Point3;
use dastar::nurbs::SmoothingConfig;
use dastar::pipeline::{PathForm, Pipeline, PipelineConfig, PipelineResult, StageTimings};
use dastar::planner::SimplifyConfig;
use numpy::PyArrayDyn;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{Int, point3, points_array, whole};
use crate::detach;
use crate::errors::PyDastarError;
use crate::geoframe::{PyDem, PyGeoFrame};
use crate::grid::{PyScene, PyVoxelGrid};
use crate::mission::ExportKeywords;
use crate::nurbs::{PyNurbsCurve, PyTrajectory, knots_name, lookup_knots, norm_name, speed_limits};
use crate::planner::{
    HEURISTICS, OUTSIDE, PENALTIES, PyPath, PyWaypoints, name_of, planner_config,
};
use crate::world::{PyCertificate, PyObstacleWorld};
use crate::zones::PyZones;

/// The path generator on one map, reused for many queries: scene or raw grid → safety zone →
/// Density-A* → simplification → NURBS → certification → time-optimal speed profile. Every
/// query releases the GIL; concurrent queries on one pipeline run one at a time.
#[pyclass(name = "Pipeline", module = "dastar_rs", frozen)]
pub struct PyPipeline {
    /// The pipeline (its planner reuses a search workspace, so queries take `&mut`; locked with
    /// the GIL released, as `Planner` does).
    pipeline: Mutex<Pipeline>,
    /// The inflated grid it plans on (a cheap shared copy), for the `Path` of each result.
    grid: VoxelGrid,
    /// Its configuration.
    config: PipelineConfig,
}

impl PyPipeline {
    /// Runs `work` on the locked pipeline (call with the GIL released).
    ///
    /// # Errors
    /// [`PyDastarError::Poisoned`] when an earlier query panicked; otherwise `work`'s error.
    pub(crate) fn with_pipeline<T>(
        &self,
        work: impl FnOnce(&mut Pipeline) -> Result<T, PyDastarError>,
    ) -> Result<T, PyDastarError> {
        let mut pipeline = self.pipeline.lock().map_err(|_| PyDastarError::Poisoned)?;
        work(&mut pipeline)
    }

    /// The inflated grid the planner searches.
    pub(crate) fn inflated_grid(&self) -> &VoxelGrid {
        &self.grid
    }
}

#[pymethods]
impl PyPipeline {
    /// A pipeline on a `Scene` (voxelized at `resolution_m`, certified against its boxes) or a
    /// raw `VoxelGrid` (certified against its occupied cells merged into boxes); defaults are
    /// `PipelineConfig::default()`.
    #[new]
    #[pyo3(
        signature = (
            scene_or_grid,
            *,
            uav_radius_m = PipelineConfig::default().uav_radius_m,
            resolution_m = PipelineConfig::default().resolution_m,
            heuristic = name_of(&HEURISTICS, PipelineConfig::default().planner.heuristic),
            connectivity = Int::from(i128::from(PipelineConfig::default().planner.connectivity.neighbours())),
            corner_cutting = PipelineConfig::default().planner.corner_cutting,
            w_alt = PipelineConfig::default().planner.w_alt,
            w_obs = PipelineConfig::default().planner.w_obs,
            penalty = name_of(&PENALTIES, PipelineConfig::default().planner.penalty),
            max_expansions = None,
            density_outside = name_of(&OUTSIDE, PipelineConfig::default().planner.density_outside),
            weight = None,
            density_threshold = PipelineConfig::default().simplify.density_threshold,
            angle_threshold_deg = PipelineConfig::default().simplify.angle_threshold_rad.to_degrees(),
            check_line_of_sight = PipelineConfig::default().simplify.check_line_of_sight,
            degree = Int::from(PipelineConfig::default().smoothing.degree as i128),
            alpha = PipelineConfig::default().smoothing.alpha,
            w_low = PipelineConfig::default().smoothing.w_low,
            w_high = PipelineConfig::default().smoothing.w_high,
            eps = PipelineConfig::default().smoothing.eps,
            knots = knots_name(PipelineConfig::default().smoothing.knots),
            v_max = PipelineConfig::default().speed.v_max_mps,
            a_max = PipelineConfig::default().speed.a_max_mps2,
            samples = Int::from(PipelineConfig::default().speed.samples as i128),
            max_spacing_m = PipelineConfig::default().speed.max_spacing_m,
            norm = norm_name(PipelineConfig::default().speed.bound),
            certify_spacing_m = PipelineConfig::default().certify_spacing_m,
            alpha_step = PipelineConfig::default().alpha_step,
            max_alpha = PipelineConfig::default().max_alpha,
            max_refinements = Int::from(PipelineConfig::default().max_refinements as i128),
            bound_curvature = PipelineConfig::default().bound_curvature,
            straight_legs = PipelineConfig::default().straight_legs,
            conditional = None,
            conditional_weight = dastar::grid::geo::DEFAULT_CONDITIONAL_WEIGHT,
        ),
        text_signature = "(scene_or_grid, *, uav_radius_m=0.5, resolution_m=1.0, \
            heuristic='density', connectivity=26, corner_cutting=False, w_alt=1.2, w_obs=3.0, \
            penalty='edge_cost', max_expansions=None, density_outside='free', weight=None, \
            density_threshold=0.3, angle_threshold_deg=20.0, check_line_of_sight=True, degree=3, \
            alpha=0.5, w_low=0.5, w_high=10.0, eps=0.001, knots='chord_length', v_max=5.0, \
            a_max=2.0, samples=80, max_spacing_m=0.75, norm='euclidean', certify_spacing_m=0.1, \
            alpha_step=0.1, \
            max_alpha=1.0, max_refinements=8, bound_curvature=True, straight_legs=True, \
            conditional=None, conditional_weight=1.0)"
    )]
    #[expect(
        clippy::fn_params_excessive_bools,
        reason = "each keyword argument of Python's Pipeline is one parameter"
    )]
    #[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
    #[expect(
        clippy::needless_pass_by_value,
        reason = "pyo3 hands arguments over by value"
    )]
    fn new(
        py: Python<'_>,
        scene_or_grid: &Bound<'_, PyAny>,
        uav_radius_m: f64,
        resolution_m: f64,
        heuristic: &str,
        connectivity: Int,
        corner_cutting: bool,
        w_alt: f64,
        w_obs: f64,
        penalty: &str,
        max_expansions: Option<Int>,
        density_outside: &str,
        weight: Option<f64>,
        density_threshold: f64,
        angle_threshold_deg: f64,
        check_line_of_sight: bool,
        degree: Int,
        alpha: f64,
        w_low: f64,
        w_high: f64,
        eps: f64,
        knots: &str,
        v_max: f64,
        a_max: f64,
        samples: Int,
        max_spacing_m: Option<f64>,
        norm: &str,
        certify_spacing_m: f64,
        alpha_step: f64,
        max_alpha: f64,
        max_refinements: Int,
        bound_curvature: bool,
        straight_legs: bool,
        conditional: Option<&PyVoxelGrid>,
        conditional_weight: f64,
    ) -> PyResult<Self> {
        let config = PipelineConfig {
            uav_radius_m,
            resolution_m,
            planner: planner_config(
                heuristic,
                &connectivity,
                corner_cutting,
                w_alt,
                w_obs,
                penalty,
                max_expansions.as_ref(),
                density_outside,
                weight,
            )?,
            simplify: SimplifyConfig {
                density_threshold,
                angle_threshold_rad: angle_threshold_deg.to_radians(),
                check_line_of_sight,
                ..PipelineConfig::default().simplify
            },
            smoothing: SmoothingConfig {
                degree: whole(py, "degree", degree)?,
                alpha,
                w_low,
                w_high,
                eps,
                knots: lookup_knots(knots).map_err(PyDastarError::from)?,
                max_curvature_per_m: None,
            },
            speed: speed_limits(py, v_max, a_max, samples, max_spacing_m, norm)?,
            certify_spacing_m,
            alpha_step,
            max_alpha,
            max_refinements: whole(py, "max_refinements", max_refinements)?,
            bound_curvature,
            straight_legs,
        };
        let pipeline = if let Ok(scene) = scene_or_grid.cast::<PyScene>() {
            let scene = &scene.borrow().inner;
            detach(py, || Pipeline::from_scene(scene, config))?
        } else if let Ok(grid) = scene_or_grid.cast::<PyVoxelGrid>() {
            let grid = &grid.get().inner;
            detach(py, || Pipeline::from_grid(grid, config))?
        } else {
            let type_name = scene_or_grid
                .get_type()
                .name()
                .map_or_else(|_| "?".to_owned(), |n| n.to_string());
            return Err(PyTypeError::new_err(format!(
                "scene_or_grid must be a Scene or a VoxelGrid, got {type_name}"
            )));
        };
        let pipeline = match conditional {
            Some(cells) => {
                let layer =
                    dastar::planner::PenaltyLayer::new(cells.inner.clone(), conditional_weight)
                        .map_err(PyDastarError::from)?;
                detach(py, || pipeline.with_penalty(&layer))?
            }
            None => pipeline,
        };
        let grid = pipeline.grid().clone();
        Ok(Self {
            pipeline: Mutex::new(pipeline),
            grid,
            config,
        })
    }

    /// Every stage from the cell holding world point `start` to the one holding `goal`.
    pub(crate) fn run(
        slf: &Bound<'_, Self>,
        start: &Bound<'_, PyAny>,
        goal: &Bound<'_, PyAny>,
    ) -> PyResult<PyPipelineResult> {
        let py = slf.py();
        let this = slf.get();
        let (start, goal) = (point3(start, "start")?, point3(goal, "goal")?);
        let result = detach(py, || {
            let mut pipeline = this.pipeline.lock().map_err(|_| PyDastarError::Poisoned)?;
            pipeline.run(start, goal).map_err(PyDastarError::from)
        })?;
        PyPipelineResult::new(py, result, this.grid.clone(), slf.clone().unbind())
    }

    /// The inflated grid the planner searches.
    #[getter]
    fn grid(&self) -> PyVoxelGrid {
        PyVoxelGrid::from(self.grid.clone())
    }

    /// The obstacles curves are certified against.
    #[getter]
    fn world(&self, py: Python<'_>) -> PyResult<PyObstacleWorld> {
        detach(py, || {
            let pipeline = self.pipeline.lock().map_err(|_| PyDastarError::Poisoned)?;
            Ok::<_, PyDastarError>(PyObstacleWorld::from(pipeline.world().clone()))
        })
    }

    /// The UAV radius, metres: the safety zone and the certified sphere.
    #[getter]
    fn uav_radius_m(&self) -> f64 {
        self.config.uav_radius_m
    }

    fn __repr__(&self) -> String {
        let [nx, ny, nz] = self.grid.dims();
        format!(
            "Pipeline(shape=({nx}, {ny}, {nz}), uav_radius_m={:?}, heuristic='{}', alpha={:?})",
            self.config.uav_radius_m,
            name_of(&HEURISTICS, self.config.planner.heuristic),
            self.config.smoothing.alpha
        )
    }
}

/// Every stage's output of one query: raw path, waypoints, certified curve, certificate and
/// speed profile.
#[pyclass(name = "PipelineResult", module = "dastar_rs", frozen)]
pub struct PyPipelineResult {
    /// The Density-A* path on the inflated grid.
    raw: Py<PyPath>,
    /// The curve's control points.
    waypoints: Py<PyWaypoints>,
    /// The certified curve.
    curve: Py<PyNurbsCurve>,
    /// The certification of `samples`.
    certificate: Py<PyCertificate>,
    /// The time-optimal speed profile.
    trajectory: Py<PyTrajectory>,
    /// Which reference the curve is.
    form: PathForm,
    /// The certified curve points.
    samples: Vec<Point3<f64>>,
    /// The sphere radius the samples were certified with, metres.
    certified_radius_m: f64,
    /// The mobility setting of the certified curve.
    alpha_used: f64,
    /// Refinement rounds run.
    refinements: usize,
    /// Wall time per stage.
    timings: StageTimings,
    /// The pipeline that ran it: its obstacles and UAV radius certify an exported mission.
    pipeline: Py<PyPipeline>,
}

impl PyPipelineResult {
    /// The Python objects of a result of `pipeline`; `grid` is the grid the raw path was
    /// planned on.
    pub(crate) fn new(
        py: Python<'_>,
        result: PipelineResult,
        grid: VoxelGrid,
        pipeline: Py<PyPipeline>,
    ) -> PyResult<Self> {
        let PipelineResult {
            raw,
            waypoints,
            curve,
            form,
            samples,
            certificate,
            certified_radius_m,
            trajectory,
            alpha_used,
            refinements,
            timings,
        } = result;
        Ok(Self {
            raw: Py::new(py, PyPath::new(raw, grid))?,
            waypoints: Py::new(py, PyWaypoints::from(waypoints))?,
            curve: Py::new(py, PyNurbsCurve::from(curve))?,
            certificate: Py::new(py, PyCertificate::from(certificate))?,
            trajectory: Py::new(py, PyTrajectory::from(trajectory))?,
            form,
            samples,
            certified_radius_m,
            alpha_used,
            refinements,
            timings,
            pipeline,
        })
    }
}

impl PyPipelineResult {
    /// The certified curve points, evenly spaced in arc length.
    pub(crate) fn sample_points(&self) -> &[Point3<f64>] {
        &self.samples
    }

    /// The certified curve's length, metres.
    pub(crate) fn curve_length_m(&self) -> f64 {
        self.curve.get().inner.arc_length()
    }

    /// Writes this result as a mission with the pipeline that ran it.
    pub(crate) fn export_with<'py>(
        &self,
        py: Python<'py>,
        path: &std::path::Path,
        frame: &PyGeoFrame,
        keywords: ExportKeywords<'_, 'py>,
    ) -> PyResult<Bound<'py, PyDict>> {
        crate::mission::export(py, path, self.pipeline.get(), self, frame, keywords)
    }
}

#[pymethods]
impl PyPipelineResult {
    /// The Density-A* path on the inflated grid.
    #[getter]
    pub(crate) fn raw(&self, py: Python<'_>) -> Py<PyPath> {
        self.raw.clone_ref(py)
    }

    /// The curve's control points: the simplified waypoints plus any path nodes refinement put
    /// back.
    #[getter]
    pub(crate) fn waypoints(&self, py: Python<'_>) -> Py<PyWaypoints> {
        self.waypoints.clone_ref(py)
    }

    /// The certified curve.
    #[getter]
    pub(crate) fn curve(&self, py: Python<'_>) -> Py<PyNurbsCurve> {
        self.curve.clone_ref(py)
    }

    /// The certification of `samples` (always ok).
    #[getter]
    pub(crate) fn certificate(&self, py: Python<'_>) -> Py<PyCertificate> {
        self.certificate.clone_ref(py)
    }

    /// The time-optimal speed profile along the curve.
    #[getter]
    pub(crate) fn trajectory(&self, py: Python<'_>) -> Py<PyTrajectory> {
        self.trajectory.clone_ref(py)
    }

    /// `(M, 3)` curve points that were certified, evenly spaced in arc length.
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        points_array(py, &self.samples)
    }

    /// The sphere radius the samples were certified with, metres.
    #[getter]
    fn certified_radius_m(&self) -> f64 {
        self.certified_radius_m
    }

    /// Which reference the curve is: `"smooth"` (the NURBS) or `"straight_legs"` (the degree-1
    /// polyline through the waypoints, flown at rest at every corner: the fallback where no
    /// smooth curve certifies).
    #[getter]
    fn form(&self) -> &'static str {
        self.form.name()
    }

    /// The mobility setting of the certified curve.
    #[getter]
    fn alpha_used(&self) -> f64 {
        self.alpha_used
    }

    /// Refinement rounds run to certify the curve (each inserts control points).
    #[getter]
    fn refinements(&self) -> usize {
        self.refinements
    }

    /// Wall time per stage, seconds: `plan`, `simplify`, `fit`, `certify`, `speed`.
    #[getter]
    fn timings_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.timings;
        let out = PyDict::new(py);
        for (name, d) in [
            ("plan", t.plan),
            ("simplify", t.simplify),
            ("fit", t.fit),
            ("certify", t.certify),
            ("speed", t.speed),
        ] {
            out.set_item(name, d.as_secs_f64())?;
        }
        Ok(out)
    }

    /// Writes the certified curve as a mission, as `export_mission(path, pipeline, self, frame,
    /// ...)` with the pipeline that ran this result.
    #[pyo3(signature = (path, frame, *, dem=None, max_items=Int::Fits(500), tolerance=1.0,
        acceptance_radius=1.0, speed_step=0.5, alt_frame="relative", end="hold", zones=None,
        authorised=Vec::new(), window=None),
        text_signature = "($self, path, frame, *, dem=None, max_items=500, tolerance=1.0, \
        acceptance_radius=1.0, speed_step=0.5, alt_frame='relative', end='hold', zones=None, \
        authorised=(), window=None)")]
    #[expect(clippy::too_many_arguments, reason = "keyword-only export settings")]
    #[expect(
        clippy::needless_pass_by_value,
        reason = "pyo3 converts the path argument to an owned PathBuf"
    )]
    fn export<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        frame: &PyGeoFrame,
        dem: Option<&PyDem>,
        max_items: Int,
        tolerance: f64,
        acceptance_radius: f64,
        speed_step: f64,
        alt_frame: &str,
        end: &str,
        zones: Option<&PyZones>,
        authorised: Vec<String>,
        window: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let keywords = ExportKeywords {
            dem,
            max_items,
            tolerance,
            acceptance_radius,
            speed_step,
            alt_frame,
            end,
            zones,
            authorised,
            window,
        };
        self.export_with(py, &path, frame, keywords)
    }

    fn __repr__(&self) -> String {
        let raw = self.raw.get().path().len();
        let waypoints = self.waypoints.get().inner.len();
        let duration = self.trajectory.get().inner.duration_s();
        let clearance = self.certificate.get().inner.min_clearance_m();
        format!(
            "PipelineResult(form='{}', raw_nodes={raw}, waypoints={waypoints}, length_m={:.3}, \
             alpha_used={:?}, refinements={}, duration_s={duration:.3}, min_clearance_m={})",
            self.form.name(),
            self.curve_length_m(),
            self.alpha_used,
            self.refinements,
            clearance.map_or_else(|| "None".to_owned(), |c| format!("{c:.3}"))
        )
    }
}

/// Plans, simplifies, smooths, certifies and time-parameterises in one call: `Pipeline(
/// scene_or_grid, heuristic=…, uav_radius_m=…, alpha=…, v_max=…, a_max=…, **config).run(start,
/// goal)`.
#[pyfunction]
#[pyo3(
    signature = (
        scene_or_grid,
        start,
        goal,
        *,
        heuristic = name_of(&HEURISTICS, PipelineConfig::default().planner.heuristic),
        uav_radius_m = PipelineConfig::default().uav_radius_m,
        alpha = PipelineConfig::default().smoothing.alpha,
        v_max = PipelineConfig::default().speed.v_max_mps,
        a_max = PipelineConfig::default().speed.a_max_mps2,
        **config,
    ),
    text_signature = "(scene_or_grid, start, goal, *, heuristic='density', uav_radius_m=0.5, \
        alpha=0.5, v_max=5.0, a_max=2.0, **config)"
)]
#[expect(clippy::too_many_arguments, reason = "Python keyword arguments")]
pub fn plan_path(
    py: Python<'_>,
    scene_or_grid: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    heuristic: &str,
    uav_radius_m: f64,
    alpha: f64,
    v_max: f64,
    a_max: f64,
    config: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPipelineResult> {
    let kwargs = match config {
        Some(c) => c.copy()?,
        None => PyDict::new(py),
    };
    kwargs.set_item("heuristic", heuristic)?;
    kwargs.set_item("uav_radius_m", uav_radius_m)?;
    kwargs.set_item("alpha", alpha)?;
    kwargs.set_item("v_max", v_max)?;
    kwargs.set_item("a_max", a_max)?;
    let pipeline = py
        .get_type::<PyPipeline>()
        .call((scene_or_grid,), Some(&kwargs))?;
    let pipeline = pipeline.cast::<PyPipeline>()?;
    PyPipeline::run(pipeline, start, goal)
}
