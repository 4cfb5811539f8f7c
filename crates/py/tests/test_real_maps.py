"""The readers against their reference libraries on real files people have: robot OctoMap scans
(pyoctomap), airborne LiDAR (laspy), PCL's terrain scan and Kinect frame (pypcd4), a city mesh
(trimesh) and OpenStreetMap footprint exports (shapely and pyproj).

None of the files is part of the repository. They are read from ``DASTAR_REAL_MAPS`` (default
``../realdata`` beside the checkout), and a test whose file is missing is skipped with one line;
``docs/maps.md`` lists the files and where they come from, and ``make verify-real-maps`` runs
these tests with the variable set."""

import json
import os
from pathlib import Path

import laspy
import numpy as np
import pyoctomap
import pyproj
import pytest
import shapely
import trimesh
from pypcd4 import PointCloud
from test_geo_mesh import check_against_trimesh
from test_maps import floor_binning

from dastar_rs import VoxelGrid

REAL = Path(os.environ.get("DASTAR_REAL_MAPS", Path(__file__).resolve().parents[3].parent / "realdata"))


def real(name: str) -> Path:
    path = REAL / name
    if not path.exists():
        pytest.skip(f"{path} is missing (set DASTAR_REAL_MAPS)")
    return path


OCTOMAPS = ["geb079.bt", "fr_078_tidyup.bt", "fr_079.bt", "freiburg1_360.bt", "fr_campus.bt", "new_college.bt"]


@pytest.mark.parametrize("name", OCTOMAPS)
def test_octomap_scans_match_the_octomap_library_cell_by_cell(name: str) -> None:
    """Every cell of the grid is what the library's leaf over it says, unknown cells occupied,
    and the grid spans exactly the bounding box of the library's leaves."""
    path = real(name)
    grid = VoxelGrid.load(path)
    tree = pyoctomap.OcTree(0.1)
    assert tree.readBinary(str(path))
    res = tree.getResolution()
    assert grid.resolution == pytest.approx(res)
    origin = np.asarray(grid.origin)
    corners, sizes, occupied = [], [], []
    for leaf in tree.begin_leafs():
        size = leaf.getSize()
        corners.append(np.asarray(leaf.getCoordinate()) - size / 2)
        sizes.append(size)
        occupied.append(bool(tree.isNodeOccupied(leaf)))
    lo = np.rint((np.asarray(corners) - origin) / res).astype(np.int64)
    cells = np.rint(np.asarray(sizes) / res).astype(np.int64)
    occupied = np.asarray(occupied)
    assert (lo.min(axis=0) == 0).all()
    assert tuple((lo + cells[:, None]).max(axis=0)) == grid.shape
    expected = np.ones(grid.shape, dtype=bool)
    single = cells == 1
    expected[tuple(lo[single].T)] = occupied[single]
    for (i, j, k), n, occ in zip(lo[~single], cells[~single], occupied[~single]):
        expected[i : i + n, j : j + n, k : k + n] = occ
    mismatches = int((expected != grid.occupancy).sum())
    assert mismatches == 0, f"{mismatches} of {expected.size} cells disagree with pyoctomap"


@pytest.mark.parametrize(
    ("name", "metres_per_unit"), [("autzen_trim.laz", 0.3048), ("4_6_crop.las", 1200 / 3937), ("hexbin-crop.las", 1.0)]
)
def test_airborne_tiles_bin_like_numpy_on_laspy_points(name: str, metres_per_unit: float) -> None:
    """With no ground fill and no headroom, the occupied cells are exactly numpy's floor binning
    of the points laspy reads, in metres."""
    path = real(name)
    las = laspy.read(path)
    points = np.column_stack([np.asarray(las.x), np.asarray(las.y), np.asarray(las.z)]) * metres_per_unit
    if metres_per_unit == 1.0:
        grid = VoxelGrid.load(path, resolution=1.0, ground="none", headroom_m=0.0)
    else:
        with pytest.warns(UserWarning, match="feet"):
            grid = VoxelGrid.load(path, resolution=1.0, ground="none", headroom_m=0.0)
    origin, shape, occupancy = floor_binning(points, 1.0)
    assert grid.shape == shape
    np.testing.assert_allclose(grid.origin, origin, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(grid.occupancy, occupancy)


@pytest.mark.parametrize(("name", "resolution"), [("CSite1_red1-utm.pcd", 1.0), ("region_growing_rgb_tutorial.pcd", 0.05)])
def test_pcl_files_bin_like_numpy_on_pypcd4_points(name: str, resolution: float) -> None:
    """PCL's own files (``binary_compressed``, with PCL's zero padding): the occupied cells are
    exactly numpy's floor binning of the finite points pypcd4 reads."""
    path = real(name)
    points = PointCloud.from_path(path).numpy(("x", "y", "z")).astype(np.float32).astype(np.float64)
    grid, report = VoxelGrid.load(path, resolution=resolution, return_report=True)
    finite = int(np.isfinite(points).all(axis=1).sum())
    assert (report["points"], report["binned"]) == (len(points), finite), report
    origin, shape, occupancy = floor_binning(points, resolution)
    assert grid.shape == shape
    np.testing.assert_allclose(grid.origin, origin, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(grid.occupancy, occupancy)


def test_the_lyon_city_mesh_matches_trimesh() -> None:
    path = real("lyon_ensemble_de_batiments_1.obj")
    mesh = trimesh.load(path, force="mesh", process=False)
    grid = VoxelGrid.load(path, resolution=0.5, fill="surface")
    check_against_trimesh(grid, mesh, solid=False)


def lonlat_centre(features: list[dict]) -> tuple[float, float]:
    coords = np.concatenate([np.asarray(ring)[:, :2] for f in features for ring in rings(f["geometry"])])
    lo, hi = coords.min(axis=0), coords.max(axis=0)
    return float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2


def rings(geometry: dict) -> list[list[list[float]]]:
    if geometry["type"] == "Polygon":
        return geometry["coordinates"]
    if geometry["type"] == "MultiPolygon":
        return [ring for polygon in geometry["coordinates"] for ring in polygon]
    return []


def osm_height(properties: dict, default_m: float) -> float:
    """The height the documented rule gives: ``height``, else ``building:levels`` x 3 m, else the
    default."""
    for key, scale in (("height", 1.0), ("building:levels", 3.0)):
        value = properties.get(key)
        if value is not None:
            return float(str(value).removesuffix("m").strip()) * scale
    return default_m


@pytest.mark.parametrize(("name", "resolution"), [("osm_rome_corso.geojson", 1.0), ("osm_bavaria_sternsinger.geojson", 2.0)])
def test_osm_exports_match_shapely_and_pyproj(name: str, resolution: float) -> None:
    """Projected with pyproj's transverse Mercator about the export's centre: every cell centre
    inside a building's footprint is occupied up to the building's height, and every occupied
    cell's square meets a footprint at least that tall."""
    path = real(name)
    features = json.loads(path.read_text())["features"]
    polygons = [f for f in features if f["geometry"]["type"] in ("Polygon", "MultiPolygon")]
    lon0, lat0 = lonlat_centre(polygons)

    def load():
        return VoxelGrid.load(path, resolution=resolution, origin_lonlat=(lon0, lat0), default_height_m=10.0, return_report=True)

    if len(polygons) < len(features):
        # An Overpass export also holds the outlines of open ways, skipped with one warning.
        with pytest.warns(UserWarning, match="not polygons"):
            grid, report = load()
    else:
        grid, report = load()
    assert (report["features"], report["used"]) == (len(features), len(polygons)), report
    proj = pyproj.Proj(f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m")
    shapes = [
        shapely.transform(shapely.geometry.shape(f["geometry"]), lambda xy: np.column_stack(proj(xy[:, 0], xy[:, 1]))) for f in polygons
    ]
    heights = np.array([osm_height(f["properties"], 10.0) for f in polygons])
    occ = grid.occupancy
    res = grid.resolution
    ox, oy, oz = grid.origin
    nx, ny, nz = grid.shape
    # Inside centres are occupied to each building's height.
    for g, h in zip(shapes, heights):
        x0, y0, x1, y1 = g.bounds
        i0, j0 = max(int((x0 - ox) // res), 0), max(int((y0 - oy) // res), 0)
        i1, j1 = min(int((x1 - ox) // res) + 1, nx), min(int((y1 - oy) // res) + 1, ny)
        cx, cy = np.meshgrid(ox + (np.arange(i0, i1) + 0.5) * res, oy + (np.arange(j0, j1) + 0.5) * res, indexing="ij")
        inside = shapely.contains_xy(g, cx, cy)
        layers = int(np.ceil((h - oz) / res - 1e-9))
        block = occ[i0:i1, j0:j1, :layers]
        assert block[inside].all(), f"{name}: a centre inside a {h} m building is free"
    # Every occupied column's top cell meets a footprint that reaches it.
    columns = np.argwhere(occ.any(axis=2))
    top = nz - 1 - np.argmax(occ[columns[:, 0], columns[:, 1], ::-1], axis=1)
    eps = 1e-6
    squares = shapely.box(
        ox + columns[:, 0] * res - eps,
        oy + columns[:, 1] * res - eps,
        ox + (columns[:, 0] + 1) * res + eps,
        oy + (columns[:, 1] + 1) * res + eps,
    )
    square, building = shapely.STRtree(shapes).query(squares, predicate="intersects")
    tallest = np.zeros(len(columns))
    np.maximum.at(tallest, square, heights[building])
    z_lo = oz + top * res
    assert (tallest > z_lo + 1e-9).all(), f"{name}: {(tallest <= z_lo + 1e-9).sum()} occupied columns meet no footprint that tall"
    # And every column below its top is solid: buildings stand on the ground.
    below = np.arange(nz)[None, :] <= top[:, None]
    assert occ[columns[:, 0], columns[:, 1]][below].all()
