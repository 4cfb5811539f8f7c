"""VoxelGrid.inflate against scipy's exact Euclidean distance transform.

The distance from a cell centre to an occupied cube, in half cells, is the distance between
lattice points of a grid twice as fine plus one: along an axis, cell ``i`` has its centre at
``2i + 1`` and cube ``o`` spans the points ``2o, 2o + 1, 2o + 2``. The nearest point of the cube
to a centre is a lattice point (the clamp of an odd coordinate to ``[2o, 2o + 2]``), so
``scipy.ndimage.distance_transform_edt`` on that lattice, read at the centres, is the exact
half-cell distance, computed by a different algorithm from ours.
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from dastar_rs import VoxelGrid

ndimage = pytest.importorskip("scipy.ndimage")


def expected_inflation(occ: np.ndarray, radius_m: float, resolution: float = 1.0) -> np.ndarray:
    """Cells whose centre is within ``radius_m`` of an occupied cube, by scipy."""
    if radius_m <= 0.0 or not occ.any():
        return occ.copy()
    lattice = np.ones(tuple(2 * n + 1 for n in occ.shape), dtype=bool)
    for idx in np.argwhere(occ):
        lattice[tuple(slice(2 * o, 2 * o + 3) for o in idx)] = False  # zeros are the obstacles
    half = ndimage.distance_transform_edt(lattice)[1::2, 1::2, 1::2]
    squares = np.rint(half * half).astype(np.int64)
    # inflate's rule: squared half-cell distance <= floor(4 r^2 (1 + 1e-9)).
    ratio = radius_m / resolution
    limit = math.floor(4.0 * ratio * ratio * (1.0 + 1e-9))
    return squares <= limit


RADII_CELLS = [0.0, 0.5, 0.7071067811865476, 1.0, 1.5, 2.3, 5.0]
SHAPES = [(17, 9, 11), (70, 5, 3), (3, 40, 20), (65, 4, 7), (1, 1, 1), (1, 1, 30), (40, 1, 1), (1, 25, 2), (30, 20, 1)]


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("density", [0.01, 0.15])
def test_listed_radii_and_shapes_match_scipy(shape: tuple[int, int, int], density: float) -> None:
    rng = np.random.default_rng(abs(hash((shape, density))) % 2**32)
    occ = rng.random(shape) < density
    for resolution in (1.0, 0.3):
        grid = VoxelGrid(occ, resolution=resolution)
        for r in RADII_CELLS:
            got = grid.inflate(r * resolution).occupancy
            expected = expected_inflation(occ, r * resolution, resolution)
            np.testing.assert_array_equal(got, expected, err_msg=f"{shape} r={r} res={resolution}")


def test_obstacles_on_the_map_edges_match_scipy() -> None:
    occ = np.zeros((67, 13, 9), dtype=bool)
    for i in (0, 1, 63, 64, 65, 66):
        for j in (0, 6, 12):
            for k in (0, 4, 8):
                occ[i, j, k] = True
    grid = VoxelGrid(occ)
    for r in (0.5, 1.0, 2.3, 5.0, 8.0):
        np.testing.assert_array_equal(grid.inflate(r).occupancy, expected_inflation(occ, r), err_msg=f"r={r}")


shapes = st.tuples(st.integers(1, 40), st.integers(1, 9), st.integers(1, 9))


@given(
    shapes.flatmap(lambda s: arrays(np.bool_, s, elements=st.sampled_from([False] * 9 + [True]))),
    st.floats(0.0, 6.0),
)
def test_random_grids_and_radii_match_scipy(occ: np.ndarray, radius_cells: float) -> None:
    got = VoxelGrid(occ).inflate(radius_cells).occupancy
    np.testing.assert_array_equal(got, expected_inflation(occ, radius_cells))
