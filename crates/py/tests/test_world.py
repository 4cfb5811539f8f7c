"""ObstacleWorld and Certificate: planted collisions, known clearances, soundness against a
numpy brute force, and bad input."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from dastar_rs import Certificate, InvalidInputError, NurbsCurve, ObstacleWorld, Planner, Scene, VoxelGrid

BUILDING = [4.0, -1.0, 0.0, 6.0, 1.0, 10.0]


def box_distances(points: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """`(M, n)` Euclidean distance from every point to every solid box (0 inside)."""
    lo, hi = boxes[None, :, :3], boxes[None, :, 3:]
    p = points[:, None, :]
    gap = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    return np.linalg.norm(gap, axis=2)


def densify(points: np.ndarray, per_segment: int = 50) -> np.ndarray:
    """Points along every segment of the polyline, its vertices included."""
    t = np.linspace(0, 1, per_segment, endpoint=False)[:, None, None]
    a, b = points[:-1][None], points[1:][None]
    inner = (a + t * (b - a)).transpose(1, 0, 2).reshape(-1, 3)
    return np.vstack([inner, points[-1:]])


def segment_box_distance(a: np.ndarray, b: np.ndarray, box: np.ndarray) -> float:
    """Minimum distance from segment `a`-`b` to a solid box by scipy's bounded scalar minimiser
    on the convex distance along the segment, polished from its ends: an oracle independent of
    the library's closed form."""
    f = lambda t: float(box_distances((a + t * (b - a))[None], box[None])[0, 0])  # noqa: E731
    res = minimize_scalar(f, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12})
    return min(res.fun, f(0.0), f(1.0))


def min_segment_distance(points: np.ndarray, boxes: np.ndarray) -> float:
    return min(segment_box_distance(points[i], points[i + 1], box) for i in range(len(points) - 1) for box in boxes)


def test_the_clearance_is_the_exact_minimum_between_samples() -> None:
    """Two samples 2.1 m from a vertical edge; the segment between them passes 0.566 m from it,
    at its midpoint."""
    world = ObstacleWorld.from_boxes([[-1, -1, -5, 0, 0, 5]])
    points = np.array([[-1.0, 1.8, 0.0], [1.8, -1.0, 0.0], [6.0, -1.0, 0.0]])
    cert = world.certify(points, 0.5)
    assert cert.ok
    assert cert.min_clearance_m == pytest.approx(0.8 / math.sqrt(2), abs=1e-12)
    assert cert.at_index == 0 and cert.at_parameter == pytest.approx(0.5, abs=1e-12)
    assert cert.at_point == pytest.approx((0.4, 0.4, 0.0), abs=1e-12)
    assert box_distances(points, world.boxes).min() > 1.0
    assert "at_parameter=" in repr(cert)


def test_a_line_through_a_building_collides_at_first_contact() -> None:
    world = ObstacleWorld.from_boxes([BUILDING])
    cert = world.certify([[0, 0, 5], [10, 0, 5]], 0.5)
    assert isinstance(cert, Certificate)
    assert not cert.ok and not cert
    assert cert.collision_index == 0
    assert cert.collision_parameter == pytest.approx(0.35, abs=1e-9)
    assert cert.collision_point == pytest.approx((3.5, 0.0, 5.0), abs=1e-8)
    assert cert.obstacle == 0
    assert cert.min_clearance_m is None and cert.at_index is None
    assert cert.at_parameter is None and cert.at_point is None
    assert "ok=False" in repr(cert)


def test_a_line_beside_a_building_has_its_known_clearance() -> None:
    world = ObstacleWorld.from_boxes([BUILDING])
    points = np.column_stack([np.linspace(0, 10, 11), np.full(11, 3.0), np.full(11, 5.0)])
    cert = world.certify(points, 0.5)
    assert cert.ok and cert
    assert cert.min_clearance_m == pytest.approx(2.0)
    assert cert.at_index == 4  # x = 4, the first sample at distance 2
    assert cert.obstacle == 0
    assert cert.collision_index is None and cert.collision_point is None
    assert cert.collision_parameter is None
    # The same line with a sphere wider than the clearance touches the building.
    wide = world.certify(points, 2.0 + 1e-6)
    assert not wide.ok and wide.obstacle == 0
    assert cert == world.certify(points, 0.5)


def test_touching_counts_as_a_collision() -> None:
    world = ObstacleWorld.from_boxes([BUILDING])
    points = [[0, 3, 5], [10, 3, 5]]
    assert not world.certify(points, 2.0).ok
    assert world.certify(points, 2.0 - 1e-6).ok


def test_a_single_sample_is_checked_as_a_point() -> None:
    world = ObstacleWorld.from_boxes([BUILDING])
    assert world.certify([[5, 0, 11]], 0.5).ok
    inside = world.certify([[5, 0, 5]], 0.0)
    assert not inside.ok and inside.collision_index == 0


def test_certification_finds_a_planted_collision() -> None:
    """A curve certified among the city's buildings, then a small box planted on it."""
    scene = Scene.random_urban(obstacles=10, seed=7)
    path = Planner(scene.voxelize(1.0).inflate(0.5), heuristic="density").plan((2.5, 2.5, 1.5), (57.5, 47.5, 1.5))
    waypoints = path.simplify()
    curve = NurbsCurve.from_waypoints(waypoints.points, waypoints.d_obs)
    samples = curve.sample_by_arc_length(600)
    clean = ObstacleWorld.from_scene(scene)
    assert clean.certify(samples, 0.5).ok
    target = samples[400]
    planted = np.vstack([scene.boxes, np.concatenate([target - 0.05, target + 0.05])])
    world = ObstacleWorld.from_boxes(planted)
    cert = world.certify(samples, 0.5)
    assert not cert.ok
    assert cert.obstacle == len(planted) - 1
    assert 390 <= cert.collision_index <= 400
    hit = np.array(cert.collision_point)
    assert box_distances(hit[None], planted[-1:])[0, 0] <= 0.5 + 1e-6


def test_from_scene_and_from_grid() -> None:
    scene = Scene.random_urban(obstacles=5, seed=1)
    world = ObstacleWorld.from_scene(scene)
    assert len(world) == len(scene) == 5
    np.testing.assert_array_equal(world.boxes, scene.boxes)
    occ = np.zeros((10, 10, 10), dtype=bool)
    occ[3:7, 2:5, 0:4] = True
    grid_world = ObstacleWorld.from_grid(VoxelGrid(occ, resolution=0.5, origin=(1.0, 0.0, 0.0)))
    assert len(grid_world) == 1
    np.testing.assert_allclose(grid_world.boxes, [[2.5, 1.0, 0.0, 4.5, 2.5, 2.0]])
    assert repr(grid_world) == "ObstacleWorld(boxes=1)"


def test_from_grid_covers_exactly_the_occupied_cells() -> None:
    rng = np.random.default_rng(5)
    occ = rng.random((8, 7, 6)) < 0.3
    world = ObstacleWorld.from_grid(VoxelGrid(occ))
    assert len(world) < occ.sum()
    centres = np.argwhere(np.ones_like(occ)) + 0.5
    inside = (box_distances(centres, world.boxes) == 0).any(axis=1)
    np.testing.assert_array_equal(inside, occ.reshape(-1))


def test_an_empty_world_certifies_everything() -> None:
    world = ObstacleWorld.from_boxes([])
    assert len(world) == 0
    cert = world.certify([[0, 0, 0], [1, 1, 1]], 10.0)
    assert cert.ok and cert.min_clearance_m == math.inf and cert.obstacle is None
    assert world.distance_to_nearest((0, 0, 0)) is None


def test_distance_to_nearest() -> None:
    world = ObstacleWorld.from_boxes([BUILDING, [20, 20, 0, 21, 21, 1]])
    d, i = world.distance_to_nearest((0, 0, 5))
    assert (d, i) == (pytest.approx(4.0), 0)
    assert world.distance_to_nearest((20.5, 20.5, 0.5)) == (0.0, 1)


boxes_st = st.lists(
    st.tuples(*[st.floats(0, 10)] * 3, *[st.floats(0.2, 3)] * 3).map(lambda b: [*b[:3], b[0] + b[3], b[1] + b[4], b[2] + b[5]]),
    min_size=1,
    max_size=6,
)
polyline_st = st.lists(st.tuples(*[st.floats(-2, 12)] * 3), min_size=2, max_size=6)


@given(boxes_st, polyline_st)
def test_clearance_matches_scipy_on_random_segments(boxes: list, polyline: list) -> None:
    boxes, points = np.array(boxes), np.array(polyline)
    world = ObstacleWorld.from_boxes(boxes)
    cert = world.certify(points, 0.0)
    oracle = min_segment_distance(points, boxes)
    if cert.ok:
        assert cert.min_clearance_m == pytest.approx(oracle, abs=1e-7)
    else:
        assert oracle <= 1e-6


@given(boxes_st, polyline_st, st.floats(0.0, 1.5))
def test_certificates_are_sound(boxes: list, polyline: list, radius: float) -> None:
    """A clear certificate means every point of the polyline (vertices and points between them)
    is at least `radius` from every box, and its clearance is the brute-force minimum over the
    samples; a collision's contact point is within `radius` of its box, and the polyline before
    it is clear."""
    boxes, points = np.array(boxes), np.array(polyline)
    world = ObstacleWorld.from_boxes(boxes)
    cert = world.certify(points, radius)
    at_samples = box_distances(points, boxes).min(axis=1)
    if cert.ok:
        dense = box_distances(densify(points), boxes).min()
        assert dense >= radius
        # The exact minimum along the segments: never above the samples' or the dense sampling's.
        assert cert.min_clearance_m <= at_samples.min() + 1e-12
        assert cert.min_clearance_m <= dense + 1e-12
        if len(points) >= 2:
            assert cert.min_clearance_m == pytest.approx(min_segment_distance(points, boxes), abs=1e-7)
        a, b = points[cert.at_index], points[min(cert.at_index + 1, len(points) - 1)]
        np.testing.assert_allclose(cert.at_point, a + cert.at_parameter * (b - a), atol=1e-9)
        assert box_distances(np.array(cert.at_point)[None], boxes)[0, cert.obstacle] == pytest.approx(cert.min_clearance_m, abs=1e-9)
    else:
        hit = np.array(cert.collision_point)
        assert box_distances(hit[None], boxes[cert.obstacle][None])[0, 0] <= radius + 1e-6
        before = points[: cert.collision_index + 1]
        if len(before) >= 2:
            assert box_distances(densify(before), boxes).min() >= radius - 1e-6
        a, b = points[cert.collision_index], points[min(cert.collision_index + 1, len(points) - 1)]
        np.testing.assert_allclose(hit, a + cert.collision_parameter * (b - a), atol=1e-9)


@pytest.mark.parametrize(
    ("boxes", "message", "error"),
    [
        (np.zeros((2, 5)), r"boxes must have shape \(n, 6\)", InvalidInputError),
        ([[1, 0, 0, 0, 1, 1]], r"obstacle 0", InvalidInputError),
        ([BUILDING, [0, 0, 0, math.nan, 1, 1]], r"obstacle 1", InvalidInputError),
        ([["a"] * 6], r"boxes must hold real numbers", TypeError),
    ],
)
def test_invalid_boxes(boxes, message: str, error: type) -> None:
    with pytest.raises(error, match=message):
        ObstacleWorld.from_boxes(boxes)


@pytest.mark.parametrize(
    ("points", "radius", "message"),
    [
        ([], 0.5, r"no samples|at least one sample"),
        (np.zeros((0, 3)), 0.5, r"no samples|at least one sample"),
        ([[0, 0], [1, 1]], 0.5, r"points must have shape \(M, 3\)"),
        ([[0, 0, 0], [1, math.nan, 0]], 0.5, r"sample 1 must be finite"),
        ([[0, 0, 0], [1, 1, 1]], -0.1, r"-0.1"),
        ([[0, 0, 0], [1, 1, 1]], math.nan, r"NaN"),
        ([[0, 0, 0], [1, 1, 1]], math.inf, r"inf"),
    ],
)
def test_invalid_certify_input(points, radius: float, message: str) -> None:
    world = ObstacleWorld.from_boxes([BUILDING])
    with pytest.raises(InvalidInputError, match=message):
        world.certify(points, radius)


def test_invalid_point_queries() -> None:
    world = ObstacleWorld.from_boxes([BUILDING])
    with pytest.raises(InvalidInputError, match="point"):
        world.distance_to_nearest((0, math.nan, 0))
    with pytest.raises(InvalidInputError, match="3 values"):
        world.distance_to_nearest((0, 0))
    with pytest.raises(TypeError):
        ObstacleWorld.from_scene(VoxelGrid(np.zeros((2, 2, 2), dtype=bool)))  # type: ignore[arg-type]
