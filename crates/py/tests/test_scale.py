"""Scale: Planner.plan_many against one-by-one plan calls, Scene.city, the
density-aware default and its bound."""

import numpy as np
import pytest

import dastar_rs
from dastar_rs import BudgetExhaustedError, InvalidInputError, NoPathError, Planner, Scene, VoxelGrid


def city_grid() -> VoxelGrid:
    scene = Scene.city(size_m=(300.0, 300.0, 60.0), max_height_m=50.0, seed=4)
    return scene.voxelize(1.0).inflate(0.5)


def random_queries(grid: VoxelGrid, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    hi = np.array(grid.shape, dtype=float) * grid.resolution
    starts = rng.uniform(0.0, hi, size=(n, 3))
    goals = rng.uniform(0.0, hi, size=(n, 3))
    return starts, goals


@pytest.mark.parametrize("heuristic", ["octile", "density"])
def test_plan_many_matches_one_by_one_plans_in_order(heuristic: str) -> None:
    grid = city_grid()
    starts, goals = random_queries(grid, 40, seed=1)
    # Some queries fail: a point outside the map, one inside a building.
    starts[3] = (-5.0, 1.0, 1.0)
    planner = Planner(grid, heuristic=heuristic)
    got = planner.plan_many(starts, goals, threads=2)
    assert len(got) == len(starts)
    failures = 0
    for (s, g), result in zip(zip(starts, goals), got):
        try:
            expected = planner.plan(s, g)
        except dastar_rs.DastarError as e:
            failures += 1
            assert isinstance(result, type(e)), (result, e)
            assert str(result) == str(e)
            continue
        assert isinstance(result, dastar_rs.PlannedPath)
        np.testing.assert_array_equal(result.cells, expected.cells)
        assert result.cost == expected.cost
    assert 0 < failures < len(starts)
    # Every core (None) and one thread give the same list.
    for threads in (None, 1):
        again = planner.plan_many(starts, goals, threads=threads)
        for a, b in zip(got, again):
            if isinstance(a, dastar_rs.PlannedPath):
                np.testing.assert_array_equal(a.cells, b.cells)
            else:
                assert type(a) is type(b) and str(a) == str(b)


def test_plan_many_returns_budget_and_no_path_errors() -> None:
    occ = np.zeros((10, 10, 3), dtype=bool)
    occ[5, :, :] = True  # a wall splits the map
    # One expansion: jump point search turns its way to the second goal in three, but no jump
    # from the start climbs two cells and moves sideways.
    planner = Planner(VoxelGrid(occ), max_expansions=1)
    got = planner.plan_many([(0.5, 0.5, 0.5), (0.5, 0.5, 0.5)], [(9.5, 9.5, 2.5), (4.5, 9.5, 2.5)])
    assert isinstance(got[0], NoPathError)
    assert isinstance(got[1], BudgetExhaustedError)


def test_plan_many_refuses_bad_shapes_and_threads() -> None:
    planner = Planner(VoxelGrid(np.zeros((4, 4, 4), dtype=bool)))
    with pytest.raises(InvalidInputError, match="same number of rows"):
        planner.plan_many(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(InvalidInputError, match=r"\(M, 3\)"):
        planner.plan_many(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(InvalidInputError, match="threads"):
        planner.plan_many(np.zeros((1, 3)), np.zeros((1, 3)), threads=0)
    assert planner.plan_many(np.zeros((0, 3)), np.zeros((0, 3))) == []


def test_city_is_seeded_and_has_free_streets() -> None:
    a = Scene.city(size_m=(250.0, 250.0, 40.0), max_height_m=40.0, seed=2)
    assert a == Scene.city(size_m=(250.0, 250.0, 40.0), max_height_m=40.0, seed=2)
    assert a != Scene.city(size_m=(250.0, 250.0, 40.0), max_height_m=40.0, seed=3)
    occ = a.voxelize(1.0).occupancy
    assert occ.shape == (250, 250, 40)
    assert occ.any()
    # Border half-street and the street between the first two blocks are free at every height.
    assert not occ[0:10].any() and not occ[90:110].any()
    assert not occ[:, 0:10].any() and not occ[:, 90:110].any()
    boxes = a.boxes
    assert (boxes[:, 2] == 0.0).all() and (boxes[:, 5] <= 40.0).all()
    with pytest.raises(InvalidInputError, match="block_m"):
        Scene.city(block_m=0.0)


def test_density_default_is_the_bounded_density_aware_mode() -> None:
    grid = city_grid()
    fast = Planner(grid, heuristic="density")
    exact = Planner(grid, heuristic="density", weight=1.0)
    printed = Planner(grid, heuristic="density", penalty="heuristic")
    assert (fast.penalty, fast.weight) == ("edge_cost", 1.5)
    assert (printed.penalty, printed.weight) == ("heuristic", 1.0)
    starts, goals = random_queries(grid, 12, seed=5)
    for s, g in zip(starts, goals):
        try:
            best = exact.plan(s, g)
        except dastar_rs.DastarError:
            continue
        got = fast.plan(s, g)
        assert best.cost - 1e-9 <= got.cost <= 1.5 * best.cost + 1e-9
    with pytest.raises(InvalidInputError, match="weight"):
        Planner(grid, weight=0.5)


def test_plan_many_is_bit_identical_on_one_two_and_three_threads(simple_map: dastar_rs.VoxelGrid, simple_scenarios: list) -> None:
    """Determinism across thread counts: on a benchmark map, every batch gives the
    one-by-one paths bit for bit: nodes (x, y, z, d_obs), cost, length and search counters."""
    rows = simple_scenarios[::40][:25]
    starts = np.array([simple_map.cell_center(s) for s, _, _ in rows])
    goals = np.array([simple_map.cell_center(g) for _, g, _ in rows])
    for heuristic in ("octile", "density"):
        one_by_one = [Planner(simple_map, heuristic=heuristic).plan(s, g) for s, g in zip(starts, goals)]
        for threads in (1, 2, 3):
            batch = Planner(simple_map, heuristic=heuristic).plan_many(starts, goals, threads=threads)
            for a, b in zip(one_by_one, batch):
                assert isinstance(b, dastar_rs.PlannedPath)
                assert a.nodes.tobytes() == b.nodes.tobytes(), (heuristic, threads)
                assert (a.cost, a.length_m, a.expanded, a.generated) == (b.cost, b.length_m, b.expanded, b.generated)
