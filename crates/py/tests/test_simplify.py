"""PlannedPath.simplify: the paper's waypoint selection, the line-of-sight repair, and bad input."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from dastar_rs import InvalidInputError, PlannedPath, Planner, Scene, VoxelGrid, Waypoints

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)


@pytest.fixture(scope="module")
def city() -> tuple[VoxelGrid, PlannedPath]:
    """The paper's 60 x 50 x 20 city with 10 buildings (seed 7), inflated by 0.5 m, and the
    Density-A* path across it."""
    grid = Scene.random_urban(obstacles=10, seed=7).voxelize(1.0).inflate(0.5)
    return grid, Planner(grid, heuristic="density").plan(START, GOAL)


@pytest.fixture(scope="module")
def u_turn() -> PlannedPath:
    """A path that has to turn around the end of a wall (x = 10, y < 15)."""
    occ = np.zeros((21, 20, 3), dtype=bool)
    occ[10, :15, :] = True
    return Planner(VoxelGrid(occ)).plan((5.5, 2.5, 1.5), (15.5, 2.5, 1.5))


def blocked_legs(points: np.ndarray, occupancy: np.ndarray, resolution: float = 1.0) -> list[int]:
    """Legs of the polyline with a densely sampled point strictly inside an occupied cell.

    A sampled point lies on the segment, so such a leg certainly crosses that cell: this can miss
    a blocked leg but never flags a free one.
    """
    bad = []
    for i, (a, b) in enumerate(zip(points[:-1], points[1:])):
        t = np.linspace(0, 1, 2001)[:, None]
        cells = np.floor((a + t * (b - a)) / resolution).astype(int)
        inside = np.all((cells >= 0) & (cells < occupancy.shape), axis=1)
        cells = cells[inside]
        if occupancy[cells[:, 0], cells[:, 1], cells[:, 2]].any():
            bad.append(i)
    return bad


def test_waypoints_are_a_subsequence_with_the_ends(city: tuple[VoxelGrid, PlannedPath]) -> None:
    _, path = city
    waypoints = path.simplify()
    assert isinstance(waypoints, Waypoints)
    k = len(waypoints)
    assert 2 <= k < len(path)
    idx = waypoints.source_index
    assert idx.dtype == np.int64 and idx.shape == (k,)
    assert idx[0] == 0 and idx[-1] == len(path) - 1
    assert np.all(np.diff(idx) > 0)
    np.testing.assert_array_equal(waypoints.points, path.points[idx])
    np.testing.assert_array_equal(waypoints.d_obs, path.d_obs[idx])
    np.testing.assert_array_equal(waypoints.nodes, np.column_stack([waypoints.points, waypoints.d_obs]))
    assert waypoints.points.shape == (k, 3) and waypoints.d_obs.shape == (k,)
    assert repr(waypoints) == f"Waypoints(len={k})"


def test_defaults_are_the_documented_values(city: tuple[VoxelGrid, PlannedPath]) -> None:
    _, path = city
    default = path.simplify()
    explicit = path.simplify(density_threshold=0.3, angle_threshold_deg=20.0, uav_radius_m=0.0, check_line_of_sight=True)
    np.testing.assert_array_equal(default.source_index, explicit.source_index)


def test_the_kept_polyline_is_collision_free(city: tuple[VoxelGrid, PlannedPath]) -> None:
    grid, path = city
    assert path.grid == grid
    waypoints = path.simplify()
    assert blocked_legs(waypoints.points, grid.occupancy) == []


def test_line_of_sight_repair_puts_back_nodes(u_turn: PlannedPath) -> None:
    """Without the check, the kept turning nodes cut through the wall; with it, dropped nodes
    come back until no leg does."""
    occupancy = u_turn.grid.occupancy
    paper = u_turn.simplify(check_line_of_sight=False, density_threshold=1.0, angle_threshold_deg=90.0)
    assert blocked_legs(paper.points, occupancy), "expected the bare selection to cut the wall"
    repaired = u_turn.simplify(density_threshold=1.0, angle_threshold_deg=90.0)
    assert blocked_legs(repaired.points, occupancy) == []
    assert set(paper.source_index) <= set(repaired.source_index)
    assert len(repaired) > len(paper)


def test_extra_clearance_checks_a_further_inflated_grid(city: tuple[VoxelGrid, PlannedPath]) -> None:
    grid, path = city
    waypoints = path.simplify(uav_radius_m=0.5)
    thicker = grid.inflate(0.5).occupancy
    idx = waypoints.source_index
    legs = blocked_legs(waypoints.points, thicker)
    # Only legs joining consecutive path nodes may be kept although blocked (nothing to insert).
    assert all(idx[i + 1] - idx[i] == 1 for i in legs)
    assert len(waypoints) >= len(path.simplify())


def test_a_straight_path_keeps_only_its_ends() -> None:
    path = Planner(VoxelGrid(np.zeros((30, 3, 3), dtype=bool))).plan((0.5, 1.5, 1.5), (29.5, 1.5, 1.5))
    assert len(path) == 30
    waypoints = path.simplify()
    np.testing.assert_array_equal(waypoints.source_index, [0, 29])


def test_the_thresholds_select_dense_and_turning_nodes(city: tuple[VoxelGrid, PlannedPath]) -> None:
    _, path = city
    d = path.d_obs
    # Angle 180°: no node turns more, so besides the ends only density rules keep nodes.
    only_density = path.simplify(angle_threshold_deg=180.0, check_line_of_sight=False)
    transitions = {i for i in range(1, len(d)) if (d[i] > 0) != (d[i - 1] > 0)}
    dense = {i for i in range(len(d)) if d[i] >= 0.3}
    assert set(only_density.source_index) == {0, len(d) - 1} | transitions | dense
    # Every turn of a 26-connected grid path is at least 35.26°: 20° and 30° keep the same nodes.
    twenty = path.simplify(angle_threshold_deg=20.0, check_line_of_sight=False)
    thirty = path.simplify(angle_threshold_deg=30.0, check_line_of_sight=False)
    np.testing.assert_array_equal(twenty.source_index, thirty.source_index)
    assert len(twenty) > len(only_density)


@given(
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.floats(0.0, 180.0),
    st.floats(0.0, 180.0),
)
def test_higher_thresholds_keep_a_subset(city: tuple[VoxelGrid, PlannedPath], d1: float, d2: float, a1: float, a2: float) -> None:
    _, path = city
    (d1, d2), (a1, a2) = sorted((d1, d2)), sorted((a1, a2))
    loose = path.simplify(density_threshold=d1, angle_threshold_deg=a1, check_line_of_sight=False)
    strict = path.simplify(density_threshold=d2, angle_threshold_deg=a2, check_line_of_sight=False)
    assert set(strict.source_index) <= set(loose.source_index)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"density_threshold": 1.5}, r"density_threshold"),
        ({"density_threshold": -0.1}, r"density_threshold"),
        ({"density_threshold": math.nan}, r"density_threshold"),
        ({"angle_threshold_deg": -1.0}, r"angle_threshold_rad"),
        ({"angle_threshold_deg": 181.0}, r"angle_threshold_rad"),
        ({"angle_threshold_deg": math.inf}, r"angle_threshold_rad"),
        ({"uav_radius_m": -0.5}, r"uav_radius_m"),
        ({"uav_radius_m": math.nan}, r"uav_radius_m"),
    ],
)
def test_invalid_thresholds(city: tuple[VoxelGrid, PlannedPath], kwargs: dict, message: str) -> None:
    _, path = city
    with pytest.raises(InvalidInputError, match=message):
        path.simplify(**kwargs)


def test_arguments_are_keyword_only(city: tuple[VoxelGrid, PlannedPath]) -> None:
    _, path = city
    with pytest.raises(TypeError):
        path.simplify(0.3)  # type: ignore[misc]
