"""The campus example in every mesh format gives the same grid.

The files hold one mesh (examples/maps/make_geo_maps.py): OBJ, STL and PLY store the placed
vertices, the GLB stores each building in its own frame (float32) with a node translation, so
its walls land about 1e-6 m beside the half-metre planes the others put them on. A face exactly
on a cell boundary touches the cells on both sides (the voxelization is conservative), one a
hair beside it touches one: on a grid aligned with the walls the GLB has 864 fewer occupied
cells. On a grid whose planes no wall lies on, the four must agree cell for cell.
"""

from pathlib import Path

import numpy as np
import pytest

from dastar_rs import VoxelGrid

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "maps"
FILES = ["campus.obj", "campus.stl", "campus_mesh.ply", "campus.glb"]


@pytest.mark.parametrize("offset", [0.1, 0.37])
def test_every_mesh_format_gives_the_same_cells_off_the_wall_planes(offset: float) -> None:
    grids = [VoxelGrid.load(EXAMPLES / name, resolution=0.5, origin=(offset - 1.0,) * 3, shape=(130, 90, 42)) for name in FILES]
    first = grids[0].occupancy
    assert first.sum() > 50_000
    for name, grid in zip(FILES[1:], grids[1:]):
        np.testing.assert_array_equal(grid.occupancy, first, err_msg=name)


def test_on_the_wall_planes_only_the_float32_glb_differs() -> None:
    counts = {
        name: VoxelGrid.load(EXAMPLES / name, resolution=0.5, origin=(-1.0,) * 3, shape=(130, 90, 42)).occupied_count for name in FILES
    }
    assert counts["campus.obj"] == counts["campus.stl"] == counts["campus_mesh.ply"]
    assert counts["campus.glb"] < counts["campus.obj"]
