"""plan_path and Pipeline: every stage of the path generator from Python, certification against
a brute force, alpha and refinement, the CertificationError, and bad input."""

import doctest
import math
import threading

import numpy as np
import pytest

import dastar_rs
from dastar_rs import (
    BudgetExhaustedError,
    Certificate,
    CertificationError,
    DastarError,
    InvalidInputError,
    NurbsCurve,
    Pipeline,
    PipelineResult,
    PlannedPath,
    Scene,
    Trajectory,
    VoxelGrid,
    Waypoints,
    plan_path,
)

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)


def box_distances(points: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """`(M, n)` distance from every point to every solid box."""
    gap = np.maximum(np.maximum(boxes[None, :, :3] - points[:, None], points[:, None] - boxes[None, :, 3:]), 0.0)
    return np.linalg.norm(gap, axis=2)


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene.random_urban(obstacles=10, seed=7)


@pytest.fixture(scope="module")
def result(scene: Scene) -> PipelineResult:
    return plan_path(scene, START, GOAL)


@pytest.fixture(scope="module")
def u_turn_grid() -> VoxelGrid:
    """A raw grid with a wall at x = 10 for y < 15: paths must turn around its end."""
    occ = np.zeros((21, 20, 3), dtype=bool)
    occ[10, :15, :] = True
    return VoxelGrid(occ)


def test_every_stage_is_available(scene: Scene, result: PipelineResult) -> None:
    assert isinstance(result.raw, PlannedPath)
    assert isinstance(result.waypoints, Waypoints)
    assert isinstance(result.curve, NurbsCurve)
    assert isinstance(result.certificate, Certificate)
    assert isinstance(result.trajectory, Trajectory)
    assert result.certificate.ok
    assert result.alpha_used == 0.5 and result.refinements == 0
    # The stages fit together: waypoints are raw nodes, the curve's control points are the
    # waypoints, and the curve runs from the raw path's start to its goal.
    np.testing.assert_array_equal(result.waypoints.points, result.raw.points[result.waypoints.source_index])
    np.testing.assert_array_equal(result.curve.control_points, result.waypoints.points)
    np.testing.assert_allclose(result.curve.evaluate(list(result.curve.domain)), result.raw.points[[0, -1]], atol=1e-12)
    np.testing.assert_allclose(result.trajectory.position[[0, -1]], result.raw.points[[0, -1]], atol=1e-9)
    assert result.curve.length() < result.raw.length_m
    assert set(result.timings_s) == {"plan", "simplify", "fit", "certify", "speed"}
    assert all(t >= 0 for t in result.timings_s.values())
    assert result.raw.grid == scene.voxelize(1.0).inflate(0.5)
    assert result.raw is result.raw, "stages are the same objects on every access"
    assert "PipelineResult(" in repr(result)


def test_certified_samples_keep_the_radius_from_every_box(scene: Scene, result: PipelineResult) -> None:
    samples = result.samples
    assert samples.shape[1] == 3 and len(samples) > 100
    distances = box_distances(samples, scene.boxes)
    assert distances.min() >= 0.5
    # The exact minimum along the polyline through the samples: never above the samples' own.
    assert 0.5 <= result.certificate.min_clearance_m <= distances.min(axis=1).min() + 1e-12
    assert result.certified_radius_m >= 0.5
    # The whole curve, densely resampled, keeps the radius too.
    dense = result.curve.sample_by_arc_length(20_000)
    assert box_distances(dense, scene.boxes).min() >= 0.5


def test_the_trajectory_respects_the_limits(result: PipelineResult) -> None:
    traj = result.trajectory
    np.testing.assert_allclose(traj.velocity[[0, -1]], 0.0, atol=1e-9)
    assert np.linalg.norm(traj.velocity, axis=1).max() <= 5.0 * (1 + 1e-6)
    assert np.linalg.norm(traj.acceleration, axis=1).max() <= 2.0 * (1 + 1e-6)
    slower = plan_path(Scene.random_urban(obstacles=10, seed=7), START, GOAL, v_max=2.0, a_max=1.0)
    assert slower.trajectory.duration_s > traj.duration_s
    assert slower.trajectory.max_speed_mps <= 2.0 * (1 + 1e-6)


def test_plan_path_is_pipeline_run(scene: Scene, result: PipelineResult) -> None:
    pipeline = Pipeline(scene)
    again = pipeline.run(START, GOAL)
    assert again.curve == result.curve
    np.testing.assert_array_equal(again.raw.cells, result.raw.cells)
    assert pipeline.grid == result.raw.grid
    np.testing.assert_array_equal(pipeline.world.boxes, scene.boxes)
    assert pipeline.uav_radius_m == 0.5
    assert "Pipeline(shape=(60, 50, 20)" in repr(pipeline)


def test_a_raw_grid_works_too(scene: Scene) -> None:
    grid = scene.voxelize(1.0)
    out = plan_path(grid, START, GOAL)
    assert out.certificate.ok
    world = dastar_rs.ObstacleWorld.from_grid(grid)
    assert box_distances(out.samples, world.boxes).min() >= 0.5


def test_config_is_forwarded(scene: Scene) -> None:
    octile = plan_path(scene, START, GOAL, heuristic="octile", max_alpha=0.5, certify_spacing_m=0.5, samples=50, max_spacing_m=None)
    assert len(octile.trajectory) == 50
    # By default a long path gets grid points at most 0.75 m apart, whatever `samples` says.
    spaced = plan_path(scene, START, GOAL, heuristic="octile", samples=50)
    assert len(spaced.trajectory) >= spaced.curve.length() / 0.75 + 1
    assert np.diff(spaced.trajectory.s).max() <= 0.75 + 1e-9
    assert octile.alpha_used == 0.5
    density = plan_path(scene, START, GOAL, heuristic="density")
    assert octile.raw.expanded != density.raw.expanded


def hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    """Hausdorff distance between two `(n, 3)` point samples."""
    d = np.sqrt(((a[:, None, :] - b[None, :, :]) ** 2).sum(-1))
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def test_alpha_moves_the_curve_under_the_default_curvature_bound(scene: Scene) -> None:
    # The bound reduces Eq. 8's contrast per span, so alpha keeps its pull wherever a corner
    # has room (on this scene 0.23 m between alpha = 0 and 1, by dense samples).
    low = plan_path(scene, START, GOAL, alpha=0.0, max_alpha=0.0)
    high = plan_path(scene, START, GOAL, alpha=1.0)
    gap = hausdorff(low.curve.sample_by_arc_length(1500), high.curve.sample_by_arc_length(1500))
    assert gap > 0.15, gap
    for r in (low, high):
        assert r.certificate.ok


def test_the_curve_changes_with_alpha(scene: Scene) -> None:
    # Eq. 8's weights as printed (no curvature bound): alpha's whole effect.
    low = plan_path(scene, START, GOAL, alpha=0.0, max_alpha=0.0, bound_curvature=False)
    high = plan_path(scene, START, GOAL, alpha=1.0, bound_curvature=False)
    assert low.alpha_used == 0.0 and high.alpha_used == 1.0
    u = np.linspace(0, 1, 200)
    assert np.abs(low.curve.evaluate(u) - high.curve.evaluate(u)).max() > 0.05
    assert low.curve.length() < high.curve.length()


def test_collisions_raise_alpha_or_insert_control_points(u_turn_grid: VoxelGrid) -> None:
    """Around the wall's end a quintic at alpha = 0 cuts the corner; the pipeline fixes it."""
    # The paper's printed Eq. 5, whose path hugs the wall's end (the density-aware default's
    # path keeps further from it), and Eq. 8's weights as printed (with the default curvature
    # bound the curve clears the corner at alpha = 0).
    fixed = plan_path(
        u_turn_grid,
        (5.5, 2.5, 1.5),
        (15.5, 2.5, 1.5),
        alpha=0.0,
        degree=5,
        penalty="heuristic",
        bound_curvature=False,
    )
    assert fixed.certificate.ok
    assert fixed.alpha_used > 0.0 or fixed.refinements > 0
    boxes = dastar_rs.ObstacleWorld.from_grid(u_turn_grid).boxes
    assert box_distances(fixed.curve.sample_by_arc_length(5000), boxes).min() >= 0.5


UNCERTIFIABLE = dict(
    alpha=0.0,
    max_alpha=0.0,
    degree=5,
    max_refinements=0,
    penalty="heuristic",
    bound_curvature=False,
)


def test_an_uncertifiable_curve_raises_certification_error(u_turn_grid: VoxelGrid) -> None:
    with pytest.raises(CertificationError, match="no collision-free smooth curve") as info:
        plan_path(u_turn_grid, (5.5, 2.5, 1.5), (15.5, 2.5, 1.5), straight_legs=False, **UNCERTIFIABLE)
    assert isinstance(info.value, DastarError)
    assert not isinstance(info.value, ValueError)
    assert "with refinement off (max_refinements = 0)" in str(info.value)
    assert "try the straight-legs fallback" in str(info.value)


def test_where_no_smooth_curve_certifies_the_straight_legs_fly(u_turn_grid: VoxelGrid) -> None:
    """The same query with the default fallback: the certified straight legs, at rest at every
    corner, every point of them at least the radius from the wall (brute force)."""
    legs = plan_path(u_turn_grid, (5.5, 2.5, 1.5), (15.5, 2.5, 1.5), **UNCERTIFIABLE)
    assert legs.form == "straight_legs"
    assert legs.curve.degree == 1
    assert legs.certificate.ok
    assert legs.certified_radius_m == 0.5
    boxes = dastar_rs.ObstacleWorld.from_grid(u_turn_grid).boxes
    assert box_distances(legs.curve.sample_by_arc_length(5000), boxes).min() >= 0.5
    points = legs.waypoints.points
    u, v = points[1:-1] - points[:-2], points[2:] - points[1:-1]
    unit = lambda w: w / np.linalg.norm(w, axis=1)[:, None]  # noqa: E731
    turns = np.linalg.norm(np.cross(unit(u), unit(v)), axis=1)
    corners = points[1:-1][turns > 1e-6]
    assert len(corners) > 0
    t = legs.trajectory
    for corner in corners:
        nearest = np.linalg.norm(t.position - corner, axis=1).argmin()
        assert np.linalg.norm(t.velocity[nearest]) < 1e-9
    assert np.linalg.norm(t.velocity, axis=1).max() <= 5.0 * (1 + 1e-9)


def test_the_city_corner_to_corner_query_is_certified() -> None:
    """A 1 km query across the procedural city whose smooth curves all cut a street corner."""
    scene = Scene.city()
    result = plan_path(scene, (15.5, 300.5, 30.5), (985.5, 700.5, 30.5))
    assert result.certificate.ok
    assert result.form in ("smooth", "straight_legs")
    boxes = scene.boxes
    samples = result.curve.sample_by_arc_length(20000)
    for i in range(0, len(samples), 1000):
        assert box_distances(samples[i : i + 1000], boxes).min() >= 0.5


def test_concurrent_queries_agree(scene: Scene) -> None:
    pipeline = Pipeline(scene)
    lengths: list[float] = []

    def work() -> None:
        lengths.append(pipeline.run(START, GOAL).curve.length())

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(lengths) == 3 and len(set(lengths)) == 1


@pytest.mark.parametrize(
    ("start", "goal", "kwargs", "error", "message"),
    [
        ((-1.0, 2.5, 1.5), GOAL, {}, InvalidInputError, r"start"),
        (START, (57.5, 47.5, math.nan), {}, InvalidInputError, r"goal"),
        (START, (2.6, 2.5, 1.5), {}, InvalidInputError, r"same cell"),
        (START, GOAL, {"uav_radius_m": -1.0}, InvalidInputError, r"uav_radius_m"),
        (START, GOAL, {"alpha": 2.0}, InvalidInputError, r"alpha"),
        (START, GOAL, {"v_max": 0.0}, InvalidInputError, r"v_max"),
        (START, GOAL, {"a_max": -1.0}, InvalidInputError, r"a_max"),
        (START, GOAL, {"heuristic": "dijkstra"}, InvalidInputError, r"heuristic"),
        (START, GOAL, {"max_alpha": 0.2}, InvalidInputError, r"max_alpha"),
        (START, GOAL, {"certify_spacing_m": 0.0}, InvalidInputError, r"certify_spacing_m"),
        (START, GOAL, {"degree": 0}, InvalidInputError, r"degree"),
        (START, GOAL, {"density_threshold": 2.0}, InvalidInputError, r"density_threshold"),
        (START, GOAL, {"max_expansions": 10}, BudgetExhaustedError, r"expan"),
        (START, GOAL, {"bogus": 1}, TypeError, r"bogus"),
        ((2.5, 2.5), GOAL, {}, InvalidInputError, r"start must have 3 values"),
    ],
)
def test_bad_input(scene: Scene, start, goal, kwargs: dict, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        plan_path(scene, start, goal, **kwargs)


def test_a_start_inside_a_building(scene: Scene) -> None:
    x0, y0, z0, x1, y1, z1 = scene.boxes[0]
    inside = ((x0 + x1) / 2, (y0 + y1) / 2, 0.5)
    with pytest.raises(InvalidInputError, match="start"):
        plan_path(scene, inside, GOAL)


def test_scene_or_grid_must_be_one_of_them() -> None:
    with pytest.raises(TypeError, match="Scene or a VoxelGrid"):
        plan_path(np.zeros((4, 4, 4), dtype=bool), START, GOAL)
    with pytest.raises(TypeError):
        Pipeline("city")  # type: ignore[arg-type]


def test_the_package_docstring_examples_run() -> None:
    failures, tried = doctest.testmod(dastar_rs, verbose=False)
    assert tried > 5 and failures == 0
