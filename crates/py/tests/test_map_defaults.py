"""`VoxelGrid.load` without a resolution: the cell size each format takes from its data,
checked against the reference libraries' own reading of the same files (scipy's k-d tree for
the nearest-neighbour spacing, laspy's header, trimesh's bounds, shapely's bounds), and the
lon/lat origin footprints take when none is given."""

import json
import math
from pathlib import Path

import laspy
import numpy as np
import pytest
import shapely.geometry
import trimesh
from plyfile import PlyData, PlyElement
from pypcd4 import PointCloud
from scipy.spatial import cKDTree

from dastar_rs import InvalidInputError, VoxelGrid

CAP = 200_000_000
FLOOR_M = 0.05


def series_ceil(x: float) -> float:
    """The smallest 1, 2 or 5 x 10^k at least `x`."""
    k = math.floor(math.log10(x)) - 1
    while True:
        for m in (1, 2, 5):
            v = m * 10.0**k
            if v >= x * (1 - 1e-9):
                return v
        k += 1


def nn_median(points: np.ndarray) -> float:
    """The median distance from a point to its nearest distinct neighbour (scipy)."""
    pts = np.unique(points, axis=0)
    d, _ = cKDTree(pts).query(pts, k=2)
    return float(np.median(d[:, 1]))


def tilted_lattice(n: int, pitch: float, seed: int) -> np.ndarray:
    """A jittered square lattice on a tilted plane: a scanned wall."""
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.arange(n) * pitch, np.arange(n) * pitch)
    u = u.ravel() + rng.normal(0, pitch * 0.1, u.size)
    v = v.ravel() + rng.normal(0, pitch * 0.1, v.size)
    return np.c_[u, 0.6 * v, 0.8 * v + 3.0]


def test_a_small_pcd_gets_its_exact_neighbour_spacing(tmp_path: Path) -> None:
    pts = tilted_lattice(120, 0.31, seed=1).astype(np.float32)
    path = tmp_path / "wall.pcd"
    PointCloud.from_xyz_points(pts).save(path)
    grid, report = VoxelGrid.load(path, return_report=True)
    expected = series_ceil(max(FLOOR_M, nn_median(pts.astype(np.float64))))
    assert grid.resolution == pytest.approx(expected, rel=1e-12)
    assert report["cell_size"]["resolution_m"] == grid.resolution
    assert report["cell_size"]["reason"].startswith(f"cell size {grid.resolution:g} m from the point spacing")
    # The grid is the one an explicit resolution of that size gives.
    assert VoxelGrid.load(path, resolution=grid.resolution) == grid


def test_a_big_ply_cloud_is_sampled_near_its_spacing(tmp_path: Path) -> None:
    # 250,000 points: the reader samples about a tenth; its spacing is within a factor of
    # two of scipy's over the whole cloud.
    pts = tilted_lattice(500, 0.13, seed=2)
    path = tmp_path / "wall.ply"
    vertex = np.array([tuple(p) for p in pts], dtype=[("x", "f8"), ("y", "f8"), ("z", "f8")])
    PlyData([PlyElement.describe(vertex, "vertex")]).write(str(path))
    _, report = VoxelGrid.load(path, return_report=True)
    reason = report["cell_size"]["reason"]
    spacing = float(reason.split("point spacing ")[1].split(" m")[0])
    truth = nn_median(pts)
    assert truth / 2 <= spacing <= truth * 2, (spacing, truth)
    assert report["cell_size"]["resolution_m"] == series_ceil(max(FLOOR_M, spacing))


def test_las_takes_the_mean_spacing_from_its_header(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    n = 5000
    xyz = np.c_[rng.random(n) * 150 + 1000, rng.random(n) * 80 + 2000, rng.random(n) * 12 + 50]
    header = laspy.LasHeader(point_format=3, version="1.2")
    header.scales = [0.001] * 3
    header.offsets = [1000.0, 2000.0, 0.0]
    las = laspy.LasData(header)
    las.x, las.y, las.z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    path = tmp_path / "tile.las"
    las.write(path)
    read = laspy.read(path)
    mins, maxs = read.header.mins, read.header.maxs
    spacing = math.sqrt((maxs[0] - mins[0]) * (maxs[1] - mins[1]) / read.header.point_count)
    grid, report = VoxelGrid.load(path, return_report=True)
    assert grid.resolution == series_ceil(spacing)
    assert f"mean point spacing {spacing:.3g} m" in report["cell_size"]["reason"]


def test_a_mesh_takes_its_longest_side_over_a_thousand(tmp_path: Path) -> None:
    box = trimesh.creation.box(extents=(340.0, 120.0, 45.0))
    path = tmp_path / "block.stl"
    box.export(path)
    longest = float(np.max(box.bounds[1] - box.bounds[0]))
    grid, report = VoxelGrid.load(path, return_report=True)
    assert grid.resolution == series_ceil(longest / 1000)
    assert set(report) == {"cell_size"}
    assert "longest side" in report["cell_size"]["reason"]


def _collection(polygons: list, height: float) -> str:
    features = [{"type": "Feature", "properties": {"height": height}, "geometry": shapely.geometry.mapping(p)} for p in polygons]
    return json.dumps({"type": "FeatureCollection", "features": features})


def test_lonlat_footprints_take_the_centre_of_their_bounds(tmp_path: Path) -> None:
    blocks = [
        shapely.geometry.box(8.5401, 47.3761, 8.5409, 47.3766),
        shapely.geometry.box(8.5420, 47.3770, 8.5431, 47.3779),
    ]
    path = tmp_path / "town.geojson"
    path.write_text(_collection(blocks, 12.0))
    lo_lon, lo_lat, hi_lon, hi_lat = shapely.geometry.MultiPolygon(blocks).bounds
    centre = ((lo_lon + hi_lon) / 2, (lo_lat + hi_lat) / 2)
    with pytest.warns(UserWarning, match=r"--origin-lonlat \S+") as caught:
        grid, report = VoxelGrid.load(path, return_report=True)
    assert report["origin_lonlat"] == pytest.approx(centre, abs=1e-12)
    # The note names the origin in full: the flag's value is the report's, to the last bit.
    flag = str(caught[0].message).split("--origin-lonlat ")[1].split()[0]
    assert tuple(float(v) for v in flag.split(",")) == report["origin_lonlat"]
    assert report["cell_size"]["resolution_m"] == 1.0
    given = VoxelGrid.load(path, resolution=1.0, origin_lonlat=report["origin_lonlat"])
    assert given == grid
    # About the centre: the grid straddles the local origin.
    lo, hi = np.array(grid.origin), np.array(grid.origin) + np.array(grid.shape) * grid.resolution
    assert (lo[:2] < 0).all() and (hi[:2] > 0).all()


def test_footprints_past_the_cap_are_coarsened_not_refused(tmp_path: Path) -> None:
    huts = [shapely.geometry.box(0, 0, 4, 4), shapely.geometry.box(12000, 12000, 12004, 12004)]
    path = tmp_path / "far.geojson"
    path.write_text(_collection(huts, 30.0))
    grid, report = VoxelGrid.load(path, return_report=True)
    nx, ny, nz = grid.shape
    assert nx * ny * nz <= CAP
    # The size before on the series would not have fitted.
    finer = {2.0: 1.0, 5.0: 2.0, 10.0: 5.0}[grid.resolution]
    assert math.ceil(12004 / finer) ** 2 * math.ceil(30 / finer) > CAP
    assert "coarsened from 1 m" in report["cell_size"]["reason"]


def test_a_given_resolution_is_kept_and_bounds_still_need_one(tmp_path: Path) -> None:
    path = tmp_path / "wall.pcd"
    PointCloud.from_xyz_points(tilted_lattice(20, 0.3, seed=4).astype(np.float32)).save(path)
    grid, report = VoxelGrid.load(path, resolution=0.25, return_report=True)
    assert grid.resolution == 0.25
    assert "cell_size" not in report
    with pytest.raises(InvalidInputError, match="needs a resolution"):
        VoxelGrid.load(path, origin=(0.0, 0.0, 0.0), shape=(4, 4, 4))
