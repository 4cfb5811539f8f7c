"""Planner and Path: costs, path structure, benchmark optima, brute force, threads."""

import heapq
import itertools
import math
import threading
from typing import Optional

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import dastar_rs
from dastar_rs import Planner, VoxelGrid

SQRT2, SQRT3 = math.sqrt(2), math.sqrt(3)
Cell = tuple[int, int, int]


def octile(a: Cell, b: Cell) -> float:
    """The obstacle-free 26-connected distance, in cells."""
    d_min, d_mid, d_max = sorted(abs(x - y) for x, y in zip(a, b))
    return SQRT3 * d_min + SQRT2 * (d_mid - d_min) + (d_max - d_mid)


def moves(connectivity: int, corner_cutting: bool) -> list[tuple[Cell, float, list[Cell]]]:
    """Each step, its length in cells, and the offsets that must be free to take it."""
    max_axes = {6: 1, 18: 2, 26: 3}[connectivity]
    out = []
    for d in itertools.product((-1, 0, 1), repeat=3):
        axes = sum(map(abs, d))
        if not 0 < axes <= max_axes:
            continue
        if corner_cutting:
            required = [d]
        else:
            # Strict rule: every cell of the box the step spans.
            required = [e for e in itertools.product(*((0, c) if c else (0,) for c in d)) if e != (0, 0, 0)]
        out.append((d, math.sqrt(axes), required))
    return out


def dijkstra(occ: np.ndarray, start: Cell, goal: Cell, connectivity: int = 26, corner_cutting: bool = False) -> Optional[float]:
    """Least cost in cells from `start` to `goal`, or None; out of bounds is blocked."""
    shape = occ.shape

    def free(c: Cell) -> bool:
        return all(0 <= c[a] < shape[a] for a in range(3)) and not occ[c]

    steps = moves(connectivity, corner_cutting)
    best = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        cost, cell = heapq.heappop(heap)
        if cell == goal:
            return cost
        if cost > best[cell]:
            continue
        for d, length, required in steps:
            if all(free(tuple(c + e for c, e in zip(cell, r))) for r in required):
                nxt = tuple(c + e for c, e in zip(cell, d))
                new = cost + length
                if new < best.get(nxt, math.inf):
                    best[nxt] = new
                    heapq.heappush(heap, (new, nxt))
    return None


# --- costs and path structure -------------------------------------------------------------------


def test_empty_grid_cost_is_the_octile_distance() -> None:
    grid = VoxelGrid(np.zeros((30, 20, 10), dtype=bool))
    path = Planner(grid).plan_cells((0, 0, 0), (29, 19, 9))
    expected = 9 * SQRT3 + 10 * SQRT2 + 10
    assert path.cost == pytest.approx(expected, rel=1e-12)
    assert path.length_m == pytest.approx(expected, rel=1e-12)


def test_cost_scales_with_resolution() -> None:
    grid = VoxelGrid(np.zeros((12, 7, 5), dtype=bool), resolution=0.5, origin=(10, 20, 30))
    start, goal = (1, 2, 0), (11, 0, 4)
    path = Planner(grid).plan_cells(start, goal)
    assert path.cost == pytest.approx(0.5 * octile(start, goal), rel=1e-12)
    world = Planner(grid).plan(grid.cell_center(start), grid.cell_center(goal))
    assert world.cost == pytest.approx(path.cost, rel=1e-12)


def test_path_structure() -> None:
    scene = dastar_rs.Scene.random_urban(obstacles=10, seed=3)
    grid = scene.voxelize(1.0).inflate(0.5)
    start, goal = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)
    path = Planner(grid, heuristic="density").plan(start, goal)
    nodes, cells, points, d_obs = path.nodes, path.cells, path.points, path.d_obs
    n = len(path)
    assert n >= 2
    assert nodes.shape == (n, 4) and nodes.dtype == np.float64
    assert cells.shape == (n, 3) and cells.dtype == np.int64
    assert points.shape == (n, 3) and points.dtype == np.float64
    assert d_obs.shape == (n,) and d_obs.dtype == np.float64
    np.testing.assert_array_equal(nodes[:, :3], points)
    np.testing.assert_array_equal(nodes[:, 3], d_obs)
    assert ((cells >= 0) & (cells < grid.shape)).all()
    assert tuple(cells[0]) == grid.world_to_cell(start)
    assert tuple(cells[-1]) == grid.world_to_cell(goal)
    np.testing.assert_array_equal(points[0], start)
    np.testing.assert_array_equal(points[-1], goal)
    for cell, point in zip(cells, points):
        assert grid.cell_center(cell) == tuple(point)
    assert (np.abs(np.diff(cells, axis=0)) <= 1).all(), "each step goes to a neighbour"
    occ = grid.occupancy
    assert not occ[tuple(cells.T)].any(), "the path stays in free cells"
    density = grid.density()
    np.testing.assert_allclose(d_obs, density[tuple(cells.T)], rtol=1e-6)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert path.length_m == pytest.approx(steps.sum(), rel=1e-12)
    assert path.length_m >= math.dist(start, goal)
    assert path.expanded >= 1 and path.generated >= path.expanded - 1
    assert path.elapsed_s >= 0.0


def test_start_equals_goal() -> None:
    path = Planner(VoxelGrid(np.zeros((3, 3, 3), dtype=bool))).plan_cells((1, 1, 1), (1, 1, 1))
    assert len(path) == 1
    assert path.cost == 0.0
    assert path.nodes.shape == (1, 4)


def test_path_repr() -> None:
    path = Planner(VoxelGrid(np.zeros((3, 1, 1), dtype=bool))).plan_cells((0, 0, 0), (2, 0, 0))
    assert repr(path) == f"PlannedPath(nodes=3, cost=2.0, length_m=2.0, expanded={path.expanded})"


def test_arrays_are_fresh_copies() -> None:
    path = Planner(VoxelGrid(np.zeros((3, 1, 1), dtype=bool))).plan_cells((0, 0, 0), (2, 0, 0))
    path.nodes[:] = -1
    path.cells[:] = -1
    assert (path.nodes[:, 0] == [0.5, 1.5, 2.5]).all()
    assert (path.cells[:, 0] == [0, 1, 2]).all()


def test_wall_with_gap() -> None:
    occ = np.zeros((10, 10, 3), dtype=bool)
    occ[5, :9, :] = True
    path = Planner(VoxelGrid(occ)).plan_cells((0, 0, 0), (9, 0, 0))
    assert any(i == 5 and j == 9 for i, j, _ in path.cells)
    assert path.cost == pytest.approx(dijkstra(occ, (0, 0, 0), (9, 0, 0)), rel=1e-12)


# --- configuration ----------------------------------------------------------------------------


def test_defaults_and_properties() -> None:
    grid = VoxelGrid(np.zeros((4, 4, 4), dtype=bool))
    planner = Planner(grid)
    assert planner.heuristic == "octile"
    assert planner.connectivity == 26
    assert planner.corner_cutting is False
    assert planner.w_alt == 1.2
    assert planner.w_obs == 3.0
    assert planner.penalty == "edge_cost"
    assert planner.weight == 1.0
    assert planner.max_expansions is None
    assert planner.density_outside == "free"
    assert planner.grid == grid
    assert repr(planner) == (
        "Planner(shape=(4, 4, 4), heuristic='octile', connectivity=26, corner_cutting=False, "
        "w_alt=1.2, w_obs=3.0, penalty='edge_cost', max_expansions=None, density_outside='free', "
        "weight=1.0, algorithm='auto')"
    )
    assert planner.algorithm == "auto" and planner.resolved_algorithm == "jps"
    custom = Planner(
        grid,
        heuristic="density",
        connectivity=18,
        corner_cutting=True,
        w_alt=0.5,
        w_obs=0.0,
        penalty="edge_cost",
        max_expansions=1000,
        density_outside="occupied",
    )
    assert (custom.heuristic, custom.connectivity, custom.corner_cutting) == ("density", 18, True)
    assert (custom.w_alt, custom.w_obs, custom.penalty) == (0.5, 0.0, "edge_cost")
    assert (custom.max_expansions, custom.density_outside) == (1000, "occupied")
    assert (custom.algorithm, custom.resolved_algorithm) == ("auto", "astar")


def test_algorithm_choice() -> None:
    grid = VoxelGrid(np.zeros((6, 5, 4), dtype=bool))
    for algorithm, resolved in [("astar", "astar"), ("jps", "jps"), ("auto", "jps")]:
        planner = Planner(grid, algorithm=algorithm)
        assert planner.resolved_algorithm == resolved
        assert planner.plan_cells((0, 0, 0), (5, 4, 3)).cost == pytest.approx(octile((0, 0, 0), (5, 4, 3)), rel=1e-12)
    # The density heuristic is not a uniform-cost search: jump point search refuses it.
    with pytest.raises(dastar_rs.InvalidInputError, match="algorithm"):
        Planner(grid, heuristic="density", algorithm="jps")
    with pytest.raises(dastar_rs.InvalidInputError, match="algorithm"):
        Planner(grid, algorithm="dijkstra")


@pytest.mark.parametrize("heuristic", ["euclidean", "manhattan", "chebyshev", "octile", "density"])
@pytest.mark.parametrize("penalty", ["heuristic", "edge_cost"])
def test_every_heuristic_finds_a_path(heuristic: str, penalty: str) -> None:
    grid = dastar_rs.Scene.random_urban(seed=2).voxelize(1.0).inflate(0.5)
    path = Planner(grid, heuristic=heuristic, penalty=penalty).plan((2.5, 2.5, 1.5), (57.5, 47.5, 1.5))
    assert path.length_m >= math.dist((2.5, 2.5, 1.5), (57.5, 47.5, 1.5))
    if heuristic == "density" and penalty == "edge_cost":
        assert path.cost >= path.length_m
    else:
        assert path.cost == pytest.approx(path.length_m, rel=1e-12)
    if heuristic in ("euclidean", "chebyshev", "octile"):
        optimal = Planner(grid).plan((2.5, 2.5, 1.5), (57.5, 47.5, 1.5)).cost
        assert path.cost == pytest.approx(optimal, rel=1e-9)


def test_corner_cutting_and_connectivity_change_costs() -> None:
    occ = np.zeros((3, 3, 1), dtype=bool)
    occ[1, 0, 0] = True
    grid = VoxelGrid(occ)
    assert Planner(grid).plan_cells((0, 0, 0), (1, 1, 0)).cost == pytest.approx(2.0)
    assert Planner(grid, corner_cutting=True).plan_cells((0, 0, 0), (1, 1, 0)).cost == pytest.approx(SQRT2)
    free = VoxelGrid(np.zeros((3, 3, 3), dtype=bool))
    assert Planner(free, connectivity=6).plan_cells((0, 0, 0), (2, 2, 2)).cost == pytest.approx(6.0)
    # Six unit axis changes, at most two per step: three edge diagonals.
    assert Planner(free, connectivity=18).plan_cells((0, 0, 0), (2, 2, 2)).cost == pytest.approx(3 * SQRT2)
    assert Planner(free).plan_cells((0, 0, 0), (2, 2, 2)).cost == pytest.approx(2 * SQRT3)


def test_planner_reuse_gives_the_same_answers(simple_map: VoxelGrid, simple_scenarios: list) -> None:
    planner = Planner(simple_map)
    for start, goal, _ in simple_scenarios[:5]:
        again = Planner(simple_map).plan_cells(start, goal)
        assert planner.plan_cells(start, goal).cost == again.cost


# --- benchmark optima and brute force ---------------------------------------------------------


def test_simple_benchmark_optimal_costs(simple_map: VoxelGrid, simple_scenarios: list) -> None:
    """Every 500th scenario of Simple.3dmap.3dscen, plus the first five, to 1e-6 relative."""
    assert len(simple_scenarios) == 10000
    chosen = simple_scenarios[:5] + simple_scenarios[::500]
    for algorithm in ["astar", "jps"]:
        planner = Planner(simple_map, algorithm=algorithm)
        for start, goal, optimal in chosen:
            cost = planner.plan_cells(start, goal).cost
            assert cost == pytest.approx(optimal, rel=1e-6), (algorithm, start, goal)


small_grids = st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 4)).flatmap(
    lambda s: arrays(np.bool_, s, elements=st.booleans())
)


@settings(max_examples=300)
@given(small_grids, st.data())
def test_octile_cost_equals_dijkstra(occ: np.ndarray, data: st.DataObject) -> None:
    free = [tuple(map(int, c)) for c in np.argwhere(~occ)]
    assume(free)
    start = data.draw(st.sampled_from(free), label="start")
    goal = data.draw(st.sampled_from(free), label="goal")
    expected = dijkstra(occ, start, goal)
    event("unreachable" if expected is None else "reachable")
    planner = Planner(VoxelGrid(occ), heuristic="octile")
    if expected is None:
        with pytest.raises(dastar_rs.NoPathError):
            planner.plan_cells(start, goal)
    else:
        assert planner.plan_cells(start, goal).cost == pytest.approx(expected, rel=1e-9, abs=1e-12)


@settings(max_examples=300)
@given(small_grids, st.data())
def test_every_admissible_configuration_equals_dijkstra(occ: np.ndarray, data: st.DataObject) -> None:
    free = [tuple(map(int, c)) for c in np.argwhere(~occ)]
    assume(free)
    start = data.draw(st.sampled_from(free), label="start")
    goal = data.draw(st.sampled_from(free), label="goal")
    connectivity = data.draw(st.sampled_from([6, 18, 26]), label="connectivity")
    corner_cutting = data.draw(st.booleans(), label="corner_cutting")
    admissible = ["euclidean", "chebyshev", "octile"] + (["manhattan"] if connectivity == 6 else [])
    heuristic = data.draw(st.sampled_from(admissible), label="heuristic")
    resolution = data.draw(st.sampled_from([0.5, 1.0, 2.0]), label="resolution")
    algorithm = data.draw(st.sampled_from(["astar", "jps"]), label="algorithm")
    expected = dijkstra(occ, start, goal, connectivity, corner_cutting)
    event("unreachable" if expected is None else "reachable")
    planner = Planner(
        VoxelGrid(occ, resolution=resolution),
        heuristic=heuristic,
        connectivity=connectivity,
        corner_cutting=corner_cutting,
        algorithm=algorithm,
    )
    if expected is None:
        with pytest.raises(dastar_rs.NoPathError):
            planner.plan_cells(start, goal)
    else:
        path = planner.plan_cells(start, goal)
        assert path.cost == pytest.approx(expected * resolution, rel=1e-9, abs=1e-12)
        assert tuple(path.cells[0]) == start and tuple(path.cells[-1]) == goal


# --- threads ----------------------------------------------------------------------------------


def run_in_threads(jobs: list) -> list:
    """Runs each zero-argument job in its own thread; returns results or raised exceptions."""
    results: list = [None] * len(jobs)

    def work(index: int) -> None:
        try:
            results[index] = jobs[index]()
        except BaseException as e:  # handed back to the test
            results[index] = e

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        # A bound so a deadlock fails the test instead of hanging CI; not a timing assertion.
        t.join(timeout=600)
    assert not any(t.is_alive() for t in threads), "a planning thread never finished"
    return results


def test_two_threads_plan_on_a_large_grid() -> None:
    """Plans release the GIL; two threads on separate planners and on one shared planner (whose
    lock is taken with the GIL released) all finish with the sequential answers."""
    scene = dastar_rs.Scene.random_urban(size_m=(200, 200, 40), obstacles=60, seed=4, goal=(197.5, 197.5, 1.5))
    grid = scene.voxelize(0.5).inflate(0.5)
    queries = [((1.25, 1.25, 0.75), (197.5, 197.5, 1.5)), ((197.5, 197.5, 1.5), (1.25, 1.25, 0.75))]
    sequential = [Planner(grid).plan(s, g).cost for s, g in queries]

    separate = run_in_threads([lambda s=s, g=g: Planner(grid).plan(s, g).cost for s, g in queries])
    assert separate == sequential

    shared = Planner(grid)
    jobs = [lambda s=s, g=g: [shared.plan(s, g).cost for _ in range(2)] for s, g in queries]
    assert run_in_threads(jobs) == [[c, c] for c in sequential]
