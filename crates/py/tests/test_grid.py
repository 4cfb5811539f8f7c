"""VoxelGrid: numpy round trips, inflation, density, distance fields, map files, conversions."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import dastar_rs
from dastar_rs import VoxelGrid

shapes = st.tuples(st.integers(1, 7), st.integers(1, 6), st.integers(1, 5))
occupancies = shapes.flatmap(lambda s: arrays(np.bool_, s, elements=st.booleans()))


def single_voxel(shape: tuple[int, int, int], cell: tuple[int, int, int], **kwargs: object) -> VoxelGrid:
    occ = np.zeros(shape, dtype=bool)
    occ[cell] = True
    return VoxelGrid(occ, **kwargs)


# --- numpy in and out -------------------------------------------------------------------------


@given(occupancies)
def test_round_trip_c_order(occ: np.ndarray) -> None:
    grid = VoxelGrid(np.ascontiguousarray(occ))
    out = grid.occupancy
    assert out.dtype == np.bool_
    assert out.shape == occ.shape
    np.testing.assert_array_equal(out, occ)
    assert grid.shape == occ.shape
    assert grid.occupied_count == int(occ.sum())


@given(occupancies)
def test_round_trip_fortran_order(occ: np.ndarray) -> None:
    np.testing.assert_array_equal(VoxelGrid(np.asfortranarray(occ)).occupancy, occ)


@given(arrays(np.bool_, (9, 8, 7), elements=st.booleans()))
def test_round_trip_strided_views(occ: np.ndarray) -> None:
    for view in (
        occ[::2, 1::3, :],
        occ[::-1, :, ::2],
        occ.transpose(2, 0, 1),
        occ[1:, ::-2, 3:],
        occ.transpose(1, 2, 0)[::-1],
        occ.transpose(0, 2, 1),
        np.asfortranarray(occ)[:, ::-1, ::2],
        np.asfortranarray(occ).transpose(0, 2, 1),
        np.asfortranarray(occ)[::-2],
    ):
        np.testing.assert_array_equal(VoxelGrid(view).occupancy, view)


# Shapes that cross the 64-cell words and blocks along i, with rows along j and k too short and
# too long for a word.
wide_shapes = st.tuples(st.integers(1, 200), st.integers(1, 9), st.integers(1, 70))
wide_occupancies = wide_shapes.flatmap(
    lambda s: st.tuples(st.integers(0, 2**32 - 1), st.floats(0.0, 1.0)).map(
        lambda seed_p: np.random.default_rng(seed_p[0]).random(s) < seed_p[1]
    )
)


@given(wide_occupancies)
def test_c_and_fortran_order_give_the_same_grid(occ: np.ndarray) -> None:
    c_grid = VoxelGrid(np.ascontiguousarray(occ))
    f_grid = VoxelGrid(np.asfortranarray(occ))
    assert c_grid == f_grid
    assert c_grid.occupied_count == int(occ.sum())
    # `occupancy` reads every cell back through the grid's own bit lookup.
    np.testing.assert_array_equal(c_grid.occupancy, occ)


def test_c_and_fortran_order_agree_cell_by_cell() -> None:
    """Random cells looked up through the planner, not through the numpy conversion."""
    rng = np.random.default_rng(5)
    occ = rng.random((131, 7, 66)) < 0.5
    for grid in (VoxelGrid(np.ascontiguousarray(occ)), VoxelGrid(np.asfortranarray(occ))):
        planner = dastar_rs.Planner(grid)
        for cell in map(tuple, rng.integers(0, occ.shape, size=(40, 3))):
            if occ[cell]:
                with pytest.raises(dastar_rs.InvalidInputError, match="is occupied"):
                    planner.plan_cells(cell, cell)
            else:
                assert len(planner.plan_cells(cell, cell)) == 1


@pytest.mark.parametrize("order", ["C", "F"])
def test_full_and_empty_grids_across_words(order: str) -> None:
    for shape in [(64, 2, 3), (65, 3, 2), (200, 1, 1), (1, 1, 200), (3, 130, 2)]:
        full = VoxelGrid(np.ones(shape, dtype=bool, order=order))
        assert full.occupied_count == math.prod(shape)
        assert full.occupancy.all()
        assert VoxelGrid(np.zeros(shape, dtype=bool, order=order)).occupied_count == 0


@pytest.mark.parametrize("order", ["C", "F"])
def test_checkerboard_across_unaligned_words(order: str) -> None:
    """Every other cell occupied, with lanes of 131 cells: most 64-cell words start inside a word
    of the grid and end in the next."""
    i, j, k = np.indices((131, 5, 3), sparse=True)
    occ = np.asarray((i + j + k) % 2 == 1, order=order)
    grid = VoxelGrid(occ)
    assert grid.occupied_count == int(occ.sum())
    np.testing.assert_array_equal(grid.occupancy, occ)


def test_broadcast_views_with_zero_strides() -> None:
    row = np.array([True, False, False, True, True])
    for view in (np.broadcast_to(row, (3, 4, 5)), np.broadcast_to(row[:, None, None], (5, 70, 2))):
        assert 0 in view.strides
        np.testing.assert_array_equal(VoxelGrid(view).occupancy, view)
    assert VoxelGrid(np.broadcast_to(np.True_, (100, 3, 9))).occupied_count == 2700


@pytest.mark.parametrize("order", ["C", "F"])
def test_any_nonzero_byte_is_occupied(order: str) -> None:
    """A bool array made by viewing other bytes: every nonzero byte counts as True, as numpy
    itself treats it."""
    raw = np.zeros((70, 2, 3), dtype=np.uint8, order=order)
    # Each single bit, in each byte position of an 8-byte group, and all bits.
    for n, value in enumerate([1, 2, 4, 8, 16, 32, 64, 128, 255]):
        raw[n * 7 + n % 8 // 4, n % 2, n % 3] = value
    occ = raw.view(bool)
    grid = VoxelGrid(occ)
    assert grid.occupied_count == 9
    np.testing.assert_array_equal(grid.occupancy, raw != 0)


def test_read_only_array() -> None:
    occ = np.zeros((3, 4, 5), dtype=bool)
    occ[2, 3, 4] = True
    occ.setflags(write=False)
    np.testing.assert_array_equal(VoxelGrid(occ).occupancy, occ)


def test_index_order_is_i_j_k() -> None:
    """occupancy[i, j, k] is cell (i, j, k) inside the Rust crates, checked through paths that
    do not go through the numpy conversion both ways."""
    grid = single_voxel((2, 3, 4), (1, 2, 3))
    assert grid.shape == (2, 3, 4)
    # numpy -> Rust: the planner sees the obstacle at cell (1, 2, 3).
    with pytest.raises(dastar_rs.InvalidInputError, match=r"\(1, 2, 3\) is occupied"):
        dastar_rs.Planner(grid).plan_cells((0, 0, 0), (1, 2, 3))
    # Rust -> numpy: a box over cell (1, 2, 3) rasterises to occupancy[1, 2, 3].
    scene = dastar_rs.Scene((0, 0, 0, 2, 3, 4), [(1, 2, 3, 2, 3, 4)])
    expected = np.zeros((2, 3, 4), dtype=bool)
    expected[1, 2, 3] = True
    np.testing.assert_array_equal(scene.voxelize(1.0).occupancy, expected)


def test_occupancy_is_a_fresh_copy() -> None:
    grid = VoxelGrid(np.zeros((3, 3, 3), dtype=bool))
    out = grid.occupancy
    out[0, 0, 0] = True
    assert grid.occupied_count == 0
    assert not grid.occupancy.any()


def test_properties_and_repr() -> None:
    occ = np.zeros((4, 5, 6), dtype=bool)
    occ[0, 1, 2] = occ[3, 4, 5] = True
    grid = VoxelGrid(occ, resolution=0.5, origin=(1, -2, 3.5))
    assert grid.shape == (4, 5, 6)
    assert isinstance(grid.shape, tuple)
    assert grid.resolution == 0.5
    assert grid.origin == (1.0, -2.0, 3.5)
    assert grid.occupied_count == 2
    assert repr(grid) == "VoxelGrid(shape=(4, 5, 6), resolution=0.5, origin=(1.0, -2.0, 3.5), occupied_count=2)"


def test_defaults() -> None:
    grid = VoxelGrid(np.zeros((1, 1, 1), dtype=bool))
    assert grid.resolution == 1.0
    assert grid.origin == (0.0, 0.0, 0.0)


def test_origin_accepts_any_sequence() -> None:
    occ = np.zeros((2, 2, 2), dtype=bool)
    for origin in ([1, 2, 3], (1.0, 2.0, 3.0), np.array([1.0, 2.0, 3.0]), range(1, 4)):
        assert VoxelGrid(occ, origin=origin).origin == (1.0, 2.0, 3.0)


def test_equality() -> None:
    occ = np.zeros((3, 4, 5), dtype=bool)
    occ[1, 1, 1] = True
    assert VoxelGrid(occ) == VoxelGrid(occ.copy())
    assert VoxelGrid(occ) != VoxelGrid(~occ)
    assert VoxelGrid(occ) != VoxelGrid(occ, resolution=2.0)
    assert VoxelGrid(occ) != "not a grid"


# --- inflate ----------------------------------------------------------------------------------


def test_inflate_half_a_cell_marks_the_six_face_neighbours() -> None:
    grid = single_voxel((5, 5, 5), (2, 2, 2))
    inflated = grid.inflate(0.5)
    expected = np.zeros((5, 5, 5), dtype=bool)
    expected[2, 2, 2] = True
    for axis in range(3):
        for step in (-1, 1):
            cell = [2, 2, 2]
            cell[axis] += step
            expected[tuple(cell)] = True
    np.testing.assert_array_equal(inflated.occupancy, expected)
    assert inflated.occupied_count == 7
    assert grid.occupied_count == 1, "inflate returns a new grid"


def test_inflate_radius_is_in_metres() -> None:
    grid = single_voxel((5, 5, 5), (2, 2, 2), resolution=2.0)
    assert grid.inflate(1.0).occupied_count == 7
    assert grid.inflate(0.99).occupied_count == 1
    assert single_voxel((5, 5, 5), (2, 2, 2)).inflate(0.75).occupied_count == 1 + 6 + 12
    assert single_voxel((5, 5, 5), (2, 2, 2)).inflate(0.9).occupied_count == 27


def test_inflate_zero_is_identity() -> None:
    grid = single_voxel((4, 3, 2), (1, 1, 1))
    assert grid.inflate(0.0) == grid


@given(occupancies, st.floats(0.0, 2.5))
def test_inflate_matches_distance_field(occ: np.ndarray, radius: float) -> None:
    """A cell is inflated iff its distance to the nearest occupied cube is within the radius."""
    grid = VoxelGrid(occ)
    dist = grid.distance_field()
    inflated = grid.inflate(radius).occupancy
    clear = np.abs(dist - radius) > 1e-5  # away from the boundary, float32 rounding aside
    np.testing.assert_array_equal(inflated[clear], (dist <= radius)[clear])


# --- density ----------------------------------------------------------------------------------


def test_density_of_an_empty_grid_is_zero() -> None:
    density = VoxelGrid(np.zeros((4, 5, 3), dtype=bool)).density()
    assert density.dtype == np.float32
    assert density.shape == (4, 5, 3)
    assert density[0, 0, 0] == 0.0
    assert not density.any()


def test_density_of_a_surrounded_cell_is_one() -> None:
    occ = np.ones((3, 3, 3), dtype=bool)
    occ[1, 1, 1] = False
    assert VoxelGrid(occ).density()[1, 1, 1] == 1.0


def test_density_outside_occupied_counts_the_map_edge() -> None:
    density = VoxelGrid(np.zeros((4, 4, 4), dtype=bool)).density(outside="occupied")
    # A corner cell has 7 neighbours inside the map and 19 outside.
    assert density[0, 0, 0] == pytest.approx(19 / 26)
    assert density[1, 1, 1] == 0.0


@given(occupancies, st.sampled_from(["free", "occupied"]))
def test_density_matches_brute_force(occ: np.ndarray, outside: str) -> None:
    padded = np.pad(occ, 1, constant_values=(outside == "occupied"))
    nx, ny, nz = occ.shape
    counts = np.zeros(occ.shape)
    for di in range(3):
        for dj in range(3):
            for dk in range(3):
                if (di, dj, dk) != (1, 1, 1):
                    counts += padded[di : di + nx, dj : dj + ny, dk : dk + nz]
    np.testing.assert_allclose(VoxelGrid(occ).density(outside=outside), counts / 26, rtol=1e-6)


# --- distance field ---------------------------------------------------------------------------


def test_distance_field_values() -> None:
    field = single_voxel((5, 5, 5), (2, 2, 2), resolution=2.0).distance_field()
    assert field.dtype == np.float32
    assert field.shape == (5, 5, 5)
    assert field[2, 2, 2] == 0.0
    assert field[3, 2, 2] == pytest.approx(1.0)  # half a 2 m cell to the cube's face
    assert field[4, 4, 4] == pytest.approx(3 * math.sqrt(3), rel=1e-6)


def test_distance_field_without_obstacles_is_infinite() -> None:
    field = VoxelGrid(np.zeros((3, 2, 4), dtype=bool)).distance_field()
    assert np.isinf(field).all()


@given(occupancies, st.sampled_from([0.25, 1.0, 3.0]))
def test_distance_field_matches_brute_force(occ: np.ndarray, resolution: float) -> None:
    field = VoxelGrid(occ, resolution=resolution).distance_field()
    centres = np.stack(np.meshgrid(*(np.arange(n) for n in occ.shape), indexing="ij"), axis=-1)
    occupied = np.argwhere(occ)
    if len(occupied) == 0:
        assert np.isinf(field).all()
        return
    # Per axis, the gap from a cell centre to an occupied cube is max(|di| - 1/2, 0) cells.
    gaps = np.maximum(np.abs(centres[..., None, :] - occupied) - 0.5, 0.0)
    expected = np.sqrt((gaps**2).sum(axis=-1)).min(axis=-1) * resolution
    np.testing.assert_allclose(field, expected, rtol=1e-6, atol=1e-6)


# --- coordinates ------------------------------------------------------------------------------


def test_world_to_cell_and_cell_center() -> None:
    grid = VoxelGrid(np.zeros((10, 8, 4), dtype=bool), resolution=0.5, origin=(1.0, 2.0, -1.0))
    assert grid.world_to_cell((2.2, 3.7, -0.4)) == (2, 3, 1)
    assert grid.world_to_cell(np.array([1.0, 2.0, -1.0])) == (0, 0, 0)
    assert grid.cell_center((2, 3, 1)) == (2.25, 3.75, -0.25)
    assert grid.cell_center(np.array([0, 0, 0])) == (1.25, 2.25, -0.75)
    for cell in [(0, 0, 0), (9, 7, 3), (4, 5, 2)]:
        assert grid.world_to_cell(grid.cell_center(cell)) == cell


# --- map files --------------------------------------------------------------------------------


def test_data_dir_resolves_next_to_the_repository(data_dir: Path) -> None:
    assert (data_dir / "Simple.3dmap").is_file()
    assert (data_dir / "Simple.3dmap.3dscen").is_file()


def test_load_3dmap_simple(simple_map: VoxelGrid) -> None:
    assert simple_map.shape == (105, 132, 105)
    assert simple_map.occupied_count == 512
    assert simple_map.resolution == 1.0
    assert simple_map.origin == (0.0, 0.0, 0.0)
    occ = simple_map.occupancy
    assert occ.sum() == 512
    assert occ[50, 50, 50]  # the file's first voxel line is `50 50 50`


def test_load_3dmap_accepts_str_and_path(data_dir: Path, simple_map: VoxelGrid) -> None:
    assert VoxelGrid.load_3dmap(str(data_dir / "Simple.3dmap")) == simple_map


def test_load_3dmap_small_file(tmp_path: Path) -> None:
    path = tmp_path / "small.3dmap"
    path.write_text("voxel 4 3 2\n0 0 0\n3 2 1\n\n1 2 0\n")
    occ = VoxelGrid.load_3dmap(path).occupancy
    assert occ.shape == (4, 3, 2)
    assert sorted(map(tuple, np.argwhere(occ))) == [(0, 0, 0), (1, 2, 0), (3, 2, 1)]
