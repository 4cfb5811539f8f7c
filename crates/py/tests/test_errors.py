"""The exception tree and the exception every kind of bad input or failed query raises."""

import math
from pathlib import Path

import numpy as np
import pytest

import dastar_rs
from dastar_rs import (
    BudgetExhaustedError,
    CertificationError,
    DastarError,
    InvalidInputError,
    MapFormatError,
    NoPathError,
    Planner,
    Scene,
    SceneGenerationError,
    VoxelGrid,
)

LINE = dastar_rs.NurbsCurve([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [1, 1, 1], [0, 0, 0, 1, 1, 1], 2)
"""A straight 2 m quadratic along x."""


@pytest.fixture
def grid() -> VoxelGrid:
    """A 5 x 6 x 7 grid with cell (1, 2, 3) occupied."""
    occ = np.zeros((5, 6, 7), dtype=bool)
    occ[1, 2, 3] = True
    return VoxelGrid(occ)


@pytest.fixture
def walled() -> VoxelGrid:
    """A 7 x 3 x 3 grid cut in two by a full wall at i = 3."""
    occ = np.zeros((7, 3, 3), dtype=bool)
    occ[3] = True
    return VoxelGrid(occ)


# --- the tree ---------------------------------------------------------------------------------


def test_hierarchy() -> None:
    assert issubclass(DastarError, Exception)
    assert issubclass(InvalidInputError, DastarError)
    assert issubclass(InvalidInputError, ValueError)
    assert issubclass(NoPathError, DastarError)
    assert not issubclass(NoPathError, ValueError)
    # An exhausted budget says nothing about reachability: a larger budget may find a path.
    assert issubclass(BudgetExhaustedError, DastarError)
    assert not issubclass(BudgetExhaustedError, NoPathError)
    assert not issubclass(NoPathError, BudgetExhaustedError)
    assert not issubclass(BudgetExhaustedError, ValueError)
    assert issubclass(MapFormatError, DastarError)
    assert issubclass(SceneGenerationError, DastarError)
    assert issubclass(CertificationError, DastarError)
    assert not issubclass(CertificationError, ValueError)
    for cls in (
        DastarError,
        InvalidInputError,
        NoPathError,
        BudgetExhaustedError,
        MapFormatError,
        CertificationError,
    ):
        assert cls.__module__ == "dastar_rs"
        assert cls.__qualname__ == cls.__name__


def test_exceptions_can_be_raised_and_caught_from_python() -> None:
    with pytest.raises(DastarError, match="boom"):
        raise InvalidInputError("boom")
    with pytest.raises(ValueError):
        raise InvalidInputError("boom")
    with pytest.raises(DastarError):
        raise BudgetExhaustedError("out of budget")
    with pytest.raises(BudgetExhaustedError):
        try:
            raise BudgetExhaustedError("out of budget")
        except NoPathError:  # must not catch it
            pytest.fail("a NoPathError handler caught BudgetExhaustedError")


def test_invalid_input_is_the_same_class_every_time(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError) as first:
        grid.inflate(-1.0)
    with pytest.raises(InvalidInputError) as second:
        Planner(grid, heuristic="nope")
    with pytest.raises(InvalidInputError) as third:
        dastar_rs.NurbsCurve([[0, 0, 0], [1, 0, 0]], [1, 1], [0, 0, 1], 1)
    with pytest.raises(InvalidInputError) as fourth:
        dastar_rs.ObstacleWorld.from_boxes([[0, 0, 0, 1, 1, 1]]).certify([], 0.5)
    kinds = {type(e.value) for e in (first, second, third, fourth)}
    assert kinds == {dastar_rs.InvalidInputError}


# --- planner endpoints and outcomes -----------------------------------------------------------


def test_start_outside_the_map(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError, match=r"start point: point \(-1, 0.5, 0.5\) m lies outside the map"):
        Planner(grid).plan((-1.0, 0.5, 0.5), (4.5, 5.5, 6.5))
    with pytest.raises(InvalidInputError, match=r"start cell \(5, 0, 0\) lies outside the 5×6×7 grid"):
        Planner(grid).plan_cells((5, 0, 0), (0, 0, 0))
    with pytest.raises(InvalidInputError, match=r"start cell \(-1, 0, 0\) lies outside the 5×6×7 grid"):
        Planner(grid).plan_cells((-1, 0, 0), (0, 0, 0))
    with pytest.raises(InvalidInputError, match=r"goal cell \(0, 0, 4294967296\) lies outside"):
        Planner(grid).plan_cells((0, 0, 0), (0, 0, 2**32))


def test_goal_in_an_obstacle_names_the_cell(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError, match=r"goal cell \(1, 2, 3\) is occupied"):
        Planner(grid).plan((0.5, 0.5, 0.5), (1.5, 2.5, 3.5))
    with pytest.raises(InvalidInputError, match=r"start cell \(1, 2, 3\) is occupied"):
        Planner(grid).plan_cells((1, 2, 3), (0, 0, 0))


def test_unreachable_goal(walled: VoxelGrid) -> None:
    with pytest.raises(NoPathError, match="not reachable") as info:
        Planner(walled).plan_cells((0, 0, 0), (6, 2, 2))
    assert type(info.value) is NoPathError


def test_expansion_budget(walled: VoxelGrid) -> None:
    grid = VoxelGrid(np.zeros((20, 20, 20), dtype=bool))
    with pytest.raises(BudgetExhaustedError, match="budget of 3 nodes") as info:
        Planner(grid, max_expansions=3).plan_cells((0, 0, 0), (19, 19, 19))
    # The goal is reachable (the last line finds it), so the error is not a NoPathError.
    assert not isinstance(info.value, NoPathError)
    assert isinstance(info.value, DastarError)
    assert Planner(grid, max_expansions=10**6).plan_cells((0, 0, 0), (19, 19, 19)).cost > 0


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_points(grid: VoxelGrid, bad: float) -> None:
    with pytest.raises(InvalidInputError, match="must be finite"):
        Planner(grid).plan((0.5, bad, 0.5), (4.5, 5.5, 6.5))
    with pytest.raises(InvalidInputError, match="goal point"):
        Planner(grid).plan((0.5, 0.5, 0.5), (bad, 5.5, 6.5))
    with pytest.raises(InvalidInputError, match="must be finite"):
        grid.world_to_cell((bad, 0.0, 0.0))


def test_points_and_cells_of_the_wrong_length(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError, match="start must have 3 values, got 2"):
        Planner(grid).plan((0.5, 0.5), (4.5, 5.5, 6.5))
    with pytest.raises(InvalidInputError, match="goal cell must have 3 values, got 4"):
        Planner(grid).plan_cells((0, 0, 0), (1, 1, 1, 1))
    with pytest.raises(InvalidInputError, match="point must have 3 values"):
        grid.world_to_cell(())
    with pytest.raises(InvalidInputError, match="cell must have 3 values"):
        grid.cell_center([1, 2])


def test_points_and_cells_of_the_wrong_type(grid: VoxelGrid) -> None:
    with pytest.raises(TypeError, match="start must be a sequence of 3 numbers, got float"):
        Planner(grid).plan(1.0, (4.5, 5.5, 6.5))
    with pytest.raises(TypeError):
        Planner(grid).plan(("a", "b", "c"), (4.5, 5.5, 6.5))
    with pytest.raises(TypeError):
        Planner(grid).plan_cells((0.5, 0, 0), (1, 1, 1))
    with pytest.raises(TypeError):
        Planner("not a grid")  # type: ignore[arg-type]


@pytest.mark.parametrize("value", [2**64, 2**70, -(2**70), 2**127, 2**200])
def test_cell_indices_past_64_bits(grid: VoxelGrid, value: int) -> None:
    """Python ints of any size are cell indices outside the grid, not a bare OverflowError."""
    with pytest.raises(InvalidInputError, match=rf"start cell \({value}, 0, 0\) lies outside the 5×6×7 grid"):
        Planner(grid).plan_cells((value, 0, 0), (0, 0, 0))
    with pytest.raises(InvalidInputError, match=rf"goal cell \(0, 0, {value}\) lies outside"):
        Planner(grid).plan_cells((0, 0, 0), np.array([0, 0, value], dtype=object))
    with pytest.raises(InvalidInputError, match=rf"cell \(0, {value}, 0\) lies outside"):
        grid.cell_center((0, value, 0))


def test_point_coordinates_past_float_range(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError, match=rf"start value 1 is out of range, got {10**400}"):
        Planner(grid).plan((0.5, 10**400, 0.5), (4.5, 5.5, 6.5))
    with pytest.raises(InvalidInputError, match=r"point value 2 is out of range, got a negative integer of 16610 bits"):
        grid.world_to_cell((0.0, 0.0, -(10**5000)))  # too long for str()


def test_cell_center_outside(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError, match=r"cell \(5, 0, 0\) lies outside the 5×6×7 grid"):
        grid.cell_center((5, 0, 0))
    with pytest.raises(InvalidInputError, match=r"cell \(0, -2, 0\) lies outside"):
        grid.cell_center((0, -2, 0))


def test_world_to_cell_outside(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError, match="outside the map"):
        grid.world_to_cell((5.0, 0.0, 0.0))  # the max faces are outside


# --- planner configuration --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"heuristic": "astar"}, "heuristic must be one of 'euclidean', 'manhattan', 'chebyshev', 'octile', 'density', got 'astar'"),
        ({"connectivity": 8}, "connectivity must be 6, 18 or 26, got 8"),
        ({"connectivity": -6}, "connectivity must be 6, 18 or 26, got -6"),
        ({"w_obs": -1.0}, "w_obs must be a finite number ≥ 0, got -1"),
        ({"w_alt": math.nan}, "w_alt must be a finite number ≥ 0, got NaN"),
        ({"w_alt": math.inf}, "w_alt must be a finite number ≥ 0, got inf"),
        ({"penalty": "edge"}, "penalty must be one of 'heuristic', 'edge_cost', got 'edge'"),
        ({"max_expansions": 0}, "max_expansions must be at least 1 when set, got 0"),
        ({"max_expansions": -5}, "max_expansions must be at least 1 when set, got -5"),
        ({"density_outside": "wall"}, "density_outside must be one of 'free', 'occupied', got 'wall'"),
    ],
)
def test_invalid_planner_config(grid: VoxelGrid, kwargs: dict, message: str) -> None:
    with pytest.raises(InvalidInputError) as info:
        Planner(grid, **kwargs)
    assert str(info.value) == f"invalid planner configuration: {message}"


HUGE = [2**64, 2**70, -(2**70), 2**200]


@pytest.mark.parametrize("value", HUGE)
def test_planner_integers_past_64_bits(grid: VoxelGrid, value: int) -> None:
    """Integers of any size are out of range like any other, naming the argument and the value,
    never a bare OverflowError."""
    with pytest.raises(InvalidInputError, match=rf"^invalid planner configuration: connectivity must be 6, 18 or 26, got {value}$"):
        Planner(grid, connectivity=value)
    bound = "at least 1" if value < 0 else "at most 18446744073709551615"
    with pytest.raises(InvalidInputError, match=rf"^invalid planner configuration: max_expansions must be {bound} when set, got {value}$"):
        Planner(grid, max_expansions=value)


def test_largest_expansion_budget_is_accepted(grid: VoxelGrid) -> None:
    assert Planner(grid, max_expansions=2**64 - 1).max_expansions == 2**64 - 1


@pytest.mark.parametrize("value", HUGE)
@pytest.mark.parametrize(
    "call",
    [
        lambda n: dastar_rs.NurbsCurve([[0, 0, 0], [1, 1, 0], [2, 0, 0]], [1, 1, 1], [0, 0, 0, 1, 1, 1], n),
        lambda n: dastar_rs.NurbsCurve.from_waypoints([[0, 0, 0], [1, 1, 0], [2, 0, 0]], [0, 0, 0], degree=n),
        lambda n: LINE.derivative(0.5, order=n),
        lambda n: LINE.derivative(0.5, n),
        lambda n: LINE.sample_by_arc_length(n),
        lambda n: LINE.parameters_by_arc_length(n),
        lambda n: dastar_rs.time_optimal(LINE, samples=n),
        lambda n: dastar_rs.trapezoidal(LINE, samples=n),
    ],
    ids=[
        "degree",
        "from_waypoints-degree",
        "order",
        "order-positional",
        "sample-n",
        "parameters-n",
        "time_optimal-samples",
        "trapezoidal-samples",
    ],
)
def test_curve_integers_past_64_bits(call, value: int) -> None:
    with pytest.raises(InvalidInputError, match=rf"^(degree|order|n|samples) must be a whole number ≥ 0 in range, got {value}$"):
        call(value)


@pytest.mark.parametrize("value", HUGE)
@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("connectivity", "invalid planner configuration: connectivity must be 6, 18 or 26, got {}"),
        ("max_expansions", "invalid planner configuration: max_expansions must be {bound} when set, got {}"),
        ("degree", "degree must be a whole number ≥ 0 in range, got {}"),
        ("samples", "samples must be a whole number ≥ 0 in range, got {}"),
        ("max_refinements", "max_refinements must be a whole number ≥ 0 in range, got {}"),
    ],
)
def test_pipeline_integers_past_64_bits(name: str, message: str, value: int) -> None:
    scene = Scene((0, 0, 0, 10, 10, 5), [])
    bound = "at least 1" if value < 0 else "at most 18446744073709551615"
    with pytest.raises(InvalidInputError) as info:
        dastar_rs.Pipeline(scene, **{name: value})
    assert str(info.value) == message.format(value, bound=bound)
    with pytest.raises(InvalidInputError) as info:
        dastar_rs.plan_path(scene, (1, 1, 1), (9, 9, 1), **{name: value})
    assert str(info.value) == message.format(value, bound=bound)


def test_planner_arguments_past_the_grid_are_keyword_only(grid: VoxelGrid) -> None:
    with pytest.raises(TypeError):
        Planner(grid, "octile")  # type: ignore[misc]


# --- grids ------------------------------------------------------------------------------------


@pytest.mark.parametrize("dtype", [np.int64, np.uint8, np.float32, np.float64, object])
def test_occupancy_of_the_wrong_dtype(dtype: type) -> None:
    with pytest.raises(TypeError, match="occupancy must have dtype bool"):
        VoxelGrid(np.zeros((2, 2, 2), dtype=dtype))


def test_occupancy_that_is_not_an_array() -> None:
    with pytest.raises(TypeError, match="occupancy must be a numpy array of dtype bool, got list"):
        VoxelGrid([[[True]]])  # type: ignore[arg-type]


@pytest.mark.parametrize("shape", [(4,), (2, 3), (2, 2, 2, 2), ()])
def test_occupancy_of_the_wrong_ndim(shape: tuple) -> None:
    with pytest.raises(InvalidInputError, match="occupancy must be a 3-D array") as info:
        VoxelGrid(np.zeros(shape, dtype=bool))
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("shape", [(0, 3, 3), (3, 0, 3), (3, 3, 0)])
def test_empty_occupancy(shape: tuple) -> None:
    with pytest.raises(InvalidInputError, match="grid dimensions must all be at least 1"):
        VoxelGrid(np.zeros(shape, dtype=bool))


def test_occupancy_dims_past_u32() -> None:
    # Zero-stride views: any shape numpy allows, with no memory behind it.
    with pytest.raises(InvalidInputError, match=r"occupancy shape \[4294967296, 1, 1\] is too large"):
        VoxelGrid(np.broadcast_to(np.False_, (2**32, 1, 1)))
    with pytest.raises(InvalidInputError, match=r"occupancy shape \[1, 1, 1099511627776\] is too large"):
        VoxelGrid(np.broadcast_to(np.False_, (1, 1, 2**40)))


def test_occupancy_with_too_many_cells_is_refused_before_allocating() -> None:
    with pytest.raises(InvalidInputError, match=r"a 2097152×2097152×1024 grid has 4503599627370496 cells, more than the limit"):
        VoxelGrid(np.broadcast_to(np.True_, (2**21, 2**21, 2**10)))


@pytest.mark.parametrize("resolution", [0.0, -1.0, math.nan, math.inf])
def test_invalid_resolution(resolution: float) -> None:
    with pytest.raises(InvalidInputError, match="resolution must be a positive finite number"):
        VoxelGrid(np.zeros((2, 2, 2), dtype=bool), resolution=resolution)


def test_invalid_origin() -> None:
    occ = np.zeros((2, 2, 2), dtype=bool)
    with pytest.raises(InvalidInputError, match="grid origin must be finite"):
        VoxelGrid(occ, origin=(0.0, math.nan, 0.0))
    with pytest.raises(InvalidInputError, match="must have 3 values, got 2") as info:
        VoxelGrid(occ, origin=(0.0, 0.0))
    assert "while processing 'origin'" in getattr(info.value, "__notes__", [""])[0]
    with pytest.raises(TypeError):
        VoxelGrid(occ, origin=None)  # type: ignore[arg-type]


@pytest.mark.parametrize("radius", [-0.5, math.nan, math.inf])
def test_invalid_inflation_radius(grid: VoxelGrid, radius: float) -> None:
    with pytest.raises(InvalidInputError, match="inflation radius must be a finite number"):
        grid.inflate(radius)


def test_invalid_density_outside(grid: VoxelGrid) -> None:
    with pytest.raises(InvalidInputError, match="outside must be 'free' or 'occupied', got 'edge'"):
        grid.density(outside="edge")


# --- map files --------------------------------------------------------------------------------


def test_missing_map_file(tmp_path: Path) -> None:
    missing = tmp_path / "missing.3dmap"
    with pytest.raises(FileNotFoundError) as info:
        VoxelGrid.load_3dmap(missing)
    assert info.value.filename == str(missing)
    assert info.value.errno == 2
    assert not isinstance(info.value, DastarError)


def test_map_path_that_is_a_directory(tmp_path: Path) -> None:
    with pytest.raises(OSError):
        VoxelGrid.load_3dmap(tmp_path)


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("voxel 4 3 2\n0 3 0\n", 2, "voxel (0, 3, 0) lies outside the 4×3×2 map"),
        ("voxel 4 3 2\n0 0 0\n1 1\n", 3, "expected 3 fields"),
        ("voxel 4 3 2\n0 0 x\n", 2, "z"),
        ("octile 4 3 2\n", 1, "unknown map type `octile`"),
        ("", 1, "empty file"),
        ("voxel 4 0 2\n", 1, "invalid map size"),
    ],
)
def test_malformed_map_file(tmp_path: Path, text: str, line: int, message: str) -> None:
    path = tmp_path / "bad.3dmap"
    path.write_text(text)
    with pytest.raises(MapFormatError) as info:
        VoxelGrid.load_3dmap(path)
    assert str(info.value).startswith(f"{path}:{line}: ")
    assert message in str(info.value)


def test_map_file_that_is_not_text(tmp_path: Path) -> None:
    path = tmp_path / "binary.3dmap"
    path.write_bytes(b"voxel 2 2 2\n\xff\xfe\n")
    with pytest.raises(MapFormatError, match=":2: line is not valid UTF-8"):
        VoxelGrid.load_3dmap(path)


def test_map_path_of_the_wrong_type() -> None:
    with pytest.raises(TypeError):
        VoxelGrid.load_3dmap(42)  # type: ignore[arg-type]


# --- scenes -----------------------------------------------------------------------------------


def test_boxes_of_the_wrong_shape() -> None:
    with pytest.raises(InvalidInputError, match=r"boxes must have shape \(n, 6\).*got shape \[2, 5\]"):
        Scene((0, 0, 0, 5, 5, 5), np.zeros((2, 5)))
    with pytest.raises(InvalidInputError, match="boxes must have shape"):
        Scene((0, 0, 0, 5, 5, 5), np.zeros(6))
    with pytest.raises(InvalidInputError, match="boxes must have shape"):
        Scene((0, 0, 0, 5, 5, 5), np.zeros((1, 1, 6)))


def test_boxes_of_the_wrong_dtype() -> None:
    with pytest.raises(TypeError, match="boxes must hold real numbers"):
        Scene((0, 0, 0, 5, 5, 5), [["a"] * 6])
    with pytest.raises(TypeError, match="boxes must hold real numbers"):
        Scene((0, 0, 0, 5, 5, 5), np.ones((1, 6), dtype=bool))


def test_invalid_boxes() -> None:
    with pytest.raises(InvalidInputError, match="invalid box obstacle 1"):
        Scene((0, 0, 0, 5, 5, 5), [(0, 0, 0, 1, 1, 1), (3, 3, 3, 2, 4, 4)])
    with pytest.raises(InvalidInputError, match=r"invalid box obstacle 0: min \[0.0, 0.0, NaN\]"):
        Scene((0, 0, 0, 5, 5, 5), [(0, 0, math.nan, 1, 1, 1)])


def test_invalid_bounds() -> None:
    with pytest.raises(InvalidInputError, match="invalid box scene bounds"):
        Scene((0, 0, 0, 5, 5, 0), [])
    with pytest.raises(InvalidInputError, match="bounds must have 6 values, got 3"):
        Scene((0, 0, 0), [])
    with pytest.raises(TypeError, match="bounds must be a sequence of 6 numbers"):
        Scene(None, [])  # type: ignore[arg-type]


def test_invalid_voxelize_resolution() -> None:
    scene = Scene((0, 0, 0, 5, 5, 5), [])
    for resolution in (0.0, -1.0, math.nan):
        with pytest.raises(InvalidInputError, match="resolution"):
            scene.voxelize(resolution)
    with pytest.raises(InvalidInputError, match="cells, more than the limit"):
        Scene((0, 0, 0, 1e6, 1e6, 1e6), []).voxelize(1.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"min_height_m": 15.0, "max_height_m": 13.0}, "min_height_m"),
        ({"size_m": (60.0, -1.0, 20.0)}, "size_m"),
        ({"start": (100.0, 0.0, 0.0)}, "start"),
        ({"goal": (1.0, math.nan, 1.0)}, "goal"),
        ({"uav_radius_m": -0.1}, "uav_radius_m"),
        ({"max_attempts": 0}, "max_attempts"),
        ({"max_footprint_m": 100.0}, "max_footprint_m"),
    ],
)
def test_invalid_scene_parameters(kwargs: dict, name: str) -> None:
    with pytest.raises(InvalidInputError, match=f"invalid scene parameter {name}"):
        Scene.random_urban(**kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"seed": -1},
        {"seed": 2**64},
        {"seed": 2**127},
        {"seed": -(2**200)},
        {"obstacles": -1},
        {"obstacles": 2**70},
        {"obstacles": 2**200},
        {"max_attempts": -3},
        {"max_attempts": 2**130},
    ],
)
def test_negative_or_huge_integers(kwargs: dict) -> None:
    """Counts past any machine integer name the argument and the value, not a bare OverflowError."""
    ((name, value),) = kwargs.items()
    with pytest.raises(InvalidInputError, match=f"{name} must be a whole number ≥ 0 in range, got {value}$"):
        Scene.random_urban(**kwargs)


def test_counts_of_the_wrong_type() -> None:
    with pytest.raises(TypeError, match="obstacles"):
        Scene.random_urban(obstacles=2.0)  # type: ignore[arg-type]
    assert len(Scene.random_urban(obstacles=np.int64(3), max_attempts=np.uint64(1000))) == 3


def test_scene_generation_failure() -> None:
    with pytest.raises(SceneGenerationError, match="could not generate a scene with 200 obstacles"):
        Scene.random_urban(obstacles=200, max_attempts=50)
