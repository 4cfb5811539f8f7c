"""`repr()` shows the figures a user looks for first, and they are the objects' own values."""

import re

import pytest

import dastar_rs as ds

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)


@pytest.fixture(scope="module")
def scene() -> ds.Scene:
    return ds.Scene.random_urban(obstacles=10, seed=3)


@pytest.fixture(scope="module")
def flown(scene: ds.Scene) -> ds.FlyResult:
    return ds.fly(scene, START, GOAL, follower="trajectory")


def field(text: str, name: str) -> str:
    """The value after ``name=`` in a repr."""
    match = re.search(rf"\b{name}=((?:\([^)]*\))|'[^']*'|[^,)]+)", text)
    assert match, f"{name} missing from {text}"
    return match.group(1)


def test_voxel_grid_shows_shape_and_occupancy(scene: ds.Scene) -> None:
    grid = scene.voxelize(1.0)
    text = repr(grid)
    assert text.startswith("VoxelGrid(")
    assert field(text, "shape") == str(grid.shape)
    assert int(field(text, "occupied_count")) == grid.occupied_count


def test_path_shows_nodes_length_cost_and_expansions(scene: ds.Scene) -> None:
    path = ds.Planner(scene.voxelize(1.0).inflate(0.5), heuristic="density").plan(START, GOAL)
    text = repr(path)
    assert int(field(text, "nodes")) == len(path) == path.nodes.shape[0]
    assert float(field(text, "length_m")) == path.length_m
    assert float(field(text, "cost")) == path.cost
    assert int(field(text, "expanded")) == path.expanded


def test_curve_and_trajectory_show_length_and_duration(flown: ds.FlyResult) -> None:
    curve, trajectory = flown.curve, flown.trajectory
    assert curve is not None and trajectory is not None
    text = repr(curve)
    assert int(field(text, "control_points")) == len(curve.control_points)
    assert float(field(text, "length_m")) == pytest.approx(curve.length(), abs=5e-4)
    text = repr(trajectory)
    assert int(field(text, "samples")) == len(trajectory)
    assert float(field(text, "length_m")) == pytest.approx(trajectory.s[-1], abs=5e-4)
    assert float(field(text, "duration_s")) == pytest.approx(trajectory.duration_s, abs=5e-4)
    assert float(field(text, "max_speed_mps")) == pytest.approx(trajectory.max_speed_mps, abs=5e-4)


def test_flight_shows_reach_time_tracking_error_and_clearance(flown: ds.FlyResult) -> None:
    m = flown.flight.metrics
    assert m["min_clearance_m"] is not None
    for text in (repr(flown.flight), repr(flown)):
        assert field(text, "outcome") == f"'{m['outcome']}'"
        assert float(field(text, "reach_time_s")) == m["reach_time_s"]
        assert float(field(text, "max_tracking_error_m")) == pytest.approx(m["max_tracking_error_m"], abs=5e-4)
        assert float(field(text, "min_clearance_m")) == pytest.approx(m["min_clearance_m"], rel=1e-12)
    assert float(field(repr(flown), "length_m")) == pytest.approx(flown.curve.length(), abs=5e-4)


def test_unsmoothed_run_shows_the_raw_length_and_a_timed_out_flight_none(scene: ds.Scene) -> None:
    run = ds.fly(scene, START, GOAL, heuristic="euclidean", smooth=False, max_time_s=1.0)
    text = repr(run)
    assert field(text, "smooth") == "False"
    assert float(field(text, "length_m")) == pytest.approx(run.raw.length_m, abs=5e-4)
    assert field(text, "outcome") == "'timed_out'"
    assert field(text, "reach_time_s") == "None"


def test_pipeline_result_shows_length_duration_and_clearance(scene: ds.Scene) -> None:
    result = ds.plan_path(scene, START, GOAL)
    text = repr(result)
    assert float(field(text, "length_m")) == pytest.approx(result.curve.length(), abs=5e-4)
    assert float(field(text, "duration_s")) == pytest.approx(result.trajectory.duration_s, abs=5e-4)
    assert float(field(text, "min_clearance_m")) == pytest.approx(result.certificate.min_clearance_m, abs=5e-4)
