"""The campus example of examples/maps/ (written by make_geo_maps.py) loads in every mesh and
footprint format, the formats agree, and a path is planned through each."""

from pathlib import Path

import numpy as np
import pytest

import dastar_rs

MAPS = Path(__file__).resolve().parents[3] / "examples" / "maps"
START, GOAL = (2.5, 2.5, 3.5), (57.5, 37.5, 3.5)


def load(name: str) -> dastar_rs.VoxelGrid:
    path = MAPS / name
    if name.endswith(".geojson"):
        lonlat = (8.5417, 47.3769) if "lonlat" in name else None
        return dastar_rs.VoxelGrid.load(path, resolution=1.0, origin_lonlat=lonlat)
    return dastar_rs.VoxelGrid.load(path, resolution=1.0)


MESHES = ["campus.obj", "campus.stl", "campus.glb", "campus_mesh.ply"]
FOOTPRINTS = ["campus.geojson", "campus_lonlat.geojson"]


@pytest.mark.parametrize("name", MESHES + FOOTPRINTS)
def test_example_plans(name: str) -> None:
    grid = load(name)
    path = dastar_rs.Planner(grid, heuristic="density").plan(START, GOAL)
    assert path.length_m >= np.linalg.norm(np.subtract(GOAL, START))
    occ = grid.occupancy
    for cell in path.cells:
        assert not occ[tuple(cell)]


def test_formats_agree() -> None:
    meshes = [load(n) for n in MESHES]
    assert all(m.shape == (60, 40, 19) for m in meshes), [m.shape for m in meshes]
    obj, stl, glb, ply = (m.occupancy for m in meshes)
    assert (obj == stl).all() and (obj == ply).all()
    # The GLB places each building by a float32 node translation about its centroid, which
    # moves faces on whole metres by ~1e-6 m: the cells they only touched may drop out.
    assert not (glb & ~obj).any()
    assert (obj & ~glb).sum() <= obj.sum() // 50
    local, lonlat = (load(n) for n in FOOTPRINTS)
    assert local.shape == lonlat.shape == (60, 40, 18)
    # Projected and back, corners on whole metres land within 1e-9 cells of them: snapped.
    assert (local.occupancy == lonlat.occupancy).all()
    assert local.occupancy[:, :, 0].all()
    # The mesh buildings stand on the 1 m slab, the footprint prisms on z = 0 (the slab is one
    # of them): one layer up, every prism cell (open overlap) is a mesh cell (closed overlap).
    mesh = meshes[0].occupancy
    prisms = local.occupancy
    assert not (prisms & ~mesh[:, :, 1:]).any()
    assert prisms[:, :, 1:].sum() > 0.6 * mesh[:, :, 2:].sum()
