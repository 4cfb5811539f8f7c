"""LivePlanner: after any sequence of map updates it plans as a Planner built anew on the same
map, and its notion of which cells connect agrees with scipy's connected-component labelling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dastar_rs as ds

scipy_ndimage = pytest.importorskip("scipy.ndimage")


def fresh_planner(live: ds.LivePlanner, **config: object) -> ds.Planner:
    return ds.Planner(live.raw_grid.inflate(live.radius_m), **config)


def same_outcome(live: ds.LivePlanner, fresh: ds.Planner, start: tuple[int, ...], goal: tuple[int, ...]) -> None:
    """Both plan with the same cost, or both raise the same kind of error."""
    try:
        want = fresh.plan_cells(start, goal)
    except ds.DastarError as e:
        with pytest.raises(type(e)):
            live.plan_cells(start, goal)
        return
    got = live.plan_cells(start, goal)
    assert got.cost == pytest.approx(want.cost, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    shape=st.tuples(st.integers(2, 16), st.integers(2, 12), st.integers(1, 6)),
    seed=st.integers(0, 2**32 - 1),
    radius_m=st.sampled_from([0.0, 0.5, 0.8, 1.2]),
    config=st.sampled_from([{}, {"algorithm": "astar"}, {"heuristic": "density"}, {"heuristic": "density", "penalty": "heuristic"}]),
    steps=st.integers(1, 5),
)
def test_updates_plan_as_a_fresh_planner(
    shape: tuple[int, int, int], seed: int, radius_m: float, config: dict[str, object], steps: int
) -> None:
    rng = np.random.default_rng(seed)
    grid = ds.VoxelGrid(rng.random(shape) < 0.1)
    live = ds.LivePlanner(grid, radius_m, **config)
    for _ in range(steps):
        count = int(rng.integers(1, 12))
        cells = np.stack([rng.integers(0, n, size=count) for n in shape], axis=1).astype(np.int64)
        live.update_cells(cells, occupied=bool(rng.random() < 0.6))
        fresh = fresh_planner(live, **config)
        assert live.grid == fresh.grid
        for _ in range(3):
            start = tuple(int(rng.integers(0, n)) for n in shape)
            goal = tuple(int(rng.integers(0, n)) for n in shape)
            same_outcome(live, fresh, start, goal)


@settings(max_examples=30, deadline=None)
@given(shape=st.tuples(st.integers(2, 14), st.integers(2, 10), st.integers(1, 5)), seed=st.integers(0, 2**32 - 1))
def test_reachability_agrees_with_scipy_labels(shape: tuple[int, int, int], seed: int) -> None:
    """Without corner cutting two free cells connect iff they share a face-connected component
    (scipy's default 3-D structure), whatever the updates did."""
    rng = np.random.default_rng(seed)
    live = ds.LivePlanner(ds.VoxelGrid(rng.random(shape) < 0.3), 0.0, algorithm="astar")
    for occupied in (True, False, True):
        cells = np.stack([rng.integers(0, n, size=8) for n in shape], axis=1).astype(np.int64)
        live.update_cells(cells, occupied=occupied)
    free = ~live.grid.occupancy
    labels, _ = scipy_ndimage.label(free)
    cells = np.argwhere(free)
    if len(cells) == 0:
        return
    for _ in range(6):
        a, b = (tuple(int(v) for v in cells[rng.integers(0, len(cells))]) for _ in range(2))
        if labels[a] == labels[b]:
            live.plan_cells(a, b)
        else:
            with pytest.raises(ds.NoPathError):
                live.plan_cells(a, b)


def test_occupancy_map_boxes_follow_the_map() -> None:
    bounds = (0.0, 0.0, 0.0, 24.0, 16.0, 6.0)
    occupancy = ds.OccupancyMap(bounds, 1.0, max_range_m=10.0)
    live = ds.LivePlanner(occupancy.to_grid(unknown="free"), 0.5)
    origin = np.array([4.5, 8.5, 2.5])
    wall = np.array([[12.5, y + 0.5, z + 0.5] for y in range(16) for z in range(6)])
    occupancy.insert_scan(origin, wall)
    # The box the scan can touch: its origin ± the range, clipped to the map.
    lo = np.maximum(np.floor(origin - 10.0), 0).astype(int)
    hi = np.minimum(np.floor(origin + 10.0) + 1, [24, 16, 6]).astype(int)
    changed = live.update(occupancy, first_cell=tuple(lo), dims=tuple(hi - lo))
    assert changed is not None
    snapshot = occupancy.to_grid(unknown="free")
    assert live.raw_grid == snapshot
    fresh = ds.Planner(snapshot.inflate(0.5))
    assert live.grid == fresh.grid
    for goal in [(20, 8, 2), (20, 1, 4), (13, 8, 2)]:
        same_outcome(live, fresh, (2, 8, 2), goal)
    # Laying the same map again changes nothing.
    assert live.update(occupancy) is None


def test_bad_updates_are_refused() -> None:
    live = ds.LivePlanner(ds.VoxelGrid(np.zeros((4, 4, 2), dtype=bool)), 0.5)
    with pytest.raises(ds.InvalidInputError, match="outside|cell index"):
        live.update_cells(np.array([[4, 0, 0]], dtype=np.int64), occupied=True)
    with pytest.raises(ds.InvalidInputError, match="cell index"):
        live.update_cells(np.array([[-1, 0, 0]], dtype=np.int64), occupied=True)
    with pytest.raises(ds.InvalidInputError, match="3 columns"):
        live.update_cells(np.zeros((2, 2), dtype=np.int64), occupied=True)
    with pytest.raises(TypeError, match="int64"):
        live.update_cells(np.zeros((2, 3)), occupied=True)
    other = ds.OccupancyMap((0.0, 0.0, 0.0, 4.0, 4.0, 2.0), 0.5)
    with pytest.raises(ds.InvalidInputError):
        live.update(other)
    same = ds.OccupancyMap((0.0, 0.0, 0.0, 4.0, 4.0, 2.0), 1.0)
    with pytest.raises(ds.InvalidInputError, match="together"):
        live.update(same, first_cell=(0, 0, 0))
    with pytest.raises(ds.InvalidInputError, match="inside the map"):
        live.update(same, first_cell=(2, 0, 0), dims=(3, 1, 1))
    assert live.grid.occupied_count == 0
