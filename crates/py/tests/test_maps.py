"""Map files: OctoMap .bt against the OctoMap library (pyoctomap), point clouds written by
plyfile, pypcd4 and laspy against numpy floor binning, and the bad-input matrix."""

from pathlib import Path

import laspy
import numpy as np
import pyoctomap
import pytest
from plyfile import PlyData, PlyElement
from pypcd4 import Encoding, PointCloud

import dastar_rs
from dastar_rs import InvalidInputError, MapFormatError, VoxelGrid

RES = 0.25


def floor_binning(points: np.ndarray, res: float, min_points: int = 1):
    """The expected grid of finite `points`: origin at the min corner rounded down to whole
    cells, cell floor((p - origin) / res), occupied with at least `min_points` points."""
    pts = points[np.isfinite(points).all(axis=1)].astype(np.float64)
    origin = np.floor(pts.min(axis=0) / res) * res
    idx = np.floor((pts - origin) / res).astype(np.int64)
    shape = tuple(int(v) for v in np.floor((pts.max(axis=0) - origin) / res).astype(np.int64) + 1)
    counts = np.zeros(shape, dtype=np.int64)
    np.add.at(counts, tuple(idx.T), 1)
    return origin, shape, counts >= min_points


def assert_binned(grid: VoxelGrid, points: np.ndarray, res: float, min_points: int = 1) -> None:
    origin, shape, occupancy = floor_binning(points, res, min_points)
    assert grid.shape == shape
    np.testing.assert_allclose(grid.origin, origin, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(grid.occupancy, occupancy)


def cloud(n: int, seed: int, scale: float = 6.0, offset: float = -2.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.random((n, 3)) * scale + offset


# --- OctoMap ---------------------------------------------------------------------------------


def library_tree(res: float, seed: int) -> tuple[pyoctomap.OcTree, np.ndarray, np.ndarray]:
    """A tree made by the OctoMap library: random free and occupied cells plus an aligned
    8x8x8 occupied block that the library prunes into one leaf when it writes the file."""
    rng = np.random.default_rng(seed)
    tree = pyoctomap.OcTree(res)
    free = (rng.integers(-12, 12, (300, 3)) + 0.5) * res
    occupied = (rng.integers(-12, 12, (150, 3)) + 0.5) * res
    for p in free:
        tree.updateNode(p, False)
    for p in occupied:
        tree.updateNode(p, True)
    block = (np.stack(np.meshgrid(*[np.arange(16, 24)] * 3, indexing="ij"), -1).reshape(-1, 3) + 0.5) * res
    for p in block:
        tree.updateNode(p, True)
    known = np.concatenate([free, occupied, block])
    return tree, known, block


@pytest.mark.parametrize("unknown", ["free", "occupied"])
def test_octomap_from_the_library_matches_cell_by_cell(tmp_path: Path, unknown: str) -> None:
    res = 0.2
    tree, known, _ = library_tree(res, seed=3)
    path = tmp_path / "library.bt"
    assert tree.writeBinary(str(path))
    grid = VoxelGrid.load(path, unknown=unknown)
    assert grid.resolution == pytest.approx(res)
    # The bounding box of the known leaves is that of the updated cells.
    lo = np.floor(known.min(axis=0) / res + 1e-9) * res
    hi = np.floor(known.max(axis=0) / res + 1e-9) * res + res
    np.testing.assert_allclose(grid.origin, lo, atol=1e-9)
    assert grid.shape == tuple(int(v) for v in np.rint((hi - lo) / res))
    occ = grid.occupancy
    nx, ny, nz = grid.shape
    mismatches = 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                centre = np.array(grid.cell_center((i, j, k)))
                node = tree.search(centre)
                expected = (unknown == "occupied") if node is None else bool(tree.isNodeOccupied(node))
                mismatches += expected != bool(occ[i, j, k])
    assert mismatches == 0


def test_our_octomap_files_read_in_the_library(tmp_path: Path) -> None:
    rng = np.random.default_rng(5)
    occ = rng.random((19, 13, 7)) < 0.3
    occ[0:8, 0:8, 0:4] = True  # an aligned block the writer merges into larger leaves
    grid = VoxelGrid(occ, resolution=0.5, origin=(-3.0, 2.5, 0.0))
    path = tmp_path / "ours.bt"
    grid.save_octomap(path)
    tree = pyoctomap.OcTree(0.5)
    assert tree.readBinary(str(path))
    for i in range(19):
        for j in range(13):
            for k in range(7):
                node = tree.search(np.array(grid.cell_center((i, j, k))))
                assert node is not None, (i, j, k)
                assert bool(tree.isNodeOccupied(node)) == bool(occ[i, j, k]), (i, j, k)
    # Outside the grid the tree knows nothing.
    assert tree.search(np.array([-3.25, 2.75, 0.25])) is None
    assert tree.search(np.array([0.0, 0.0, 3.75])) is None
    # And it reads back unchanged, whatever unknown space becomes.
    assert VoxelGrid.load(path, unknown="free") == grid
    assert VoxelGrid.load(path) == grid


def test_octomap_bounds_crop_and_resolution_mismatch(tmp_path: Path) -> None:
    occ = np.zeros((8, 8, 8), dtype=bool)
    occ[2, 3, 4] = True
    path = tmp_path / "small.bt"
    VoxelGrid(occ, resolution=1.0).save_octomap(path)
    grid = VoxelGrid.load(path, origin=(-2.0, 0.0, 0.0), shape=(6, 4, 5), unknown="free")
    assert grid.shape == (6, 4, 5)
    assert np.argwhere(grid.occupancy).tolist() == [[4, 3, 4]]
    cropped = VoxelGrid.load(path, origin=(-2.0, 0.0, 0.0), shape=(6, 4, 5), unknown="occupied")
    assert cropped.occupancy[:2].all()  # cells outside the tree are unknown: occupied
    with pytest.raises(InvalidInputError, match="own resolution"):
        VoxelGrid.load(path, resolution=0.5)
    with pytest.raises(InvalidInputError, match="whole number"):
        VoxelGrid.load(path, origin=(0.5, 0.0, 0.0), shape=(2, 2, 2))


def octomap_bytes(tmp_path: Path) -> tuple[bytes, int]:
    occ = np.zeros((5, 4, 3), dtype=bool)
    occ[1, 2, 0] = occ[4, 3, 2] = True
    path = tmp_path / "base.bt"
    VoxelGrid(occ, resolution=0.1).save_octomap(path)
    data = path.read_bytes()
    return data, data.index(b"data\n") + 5


def test_bad_octomap_files(tmp_path: Path) -> None:
    data, start = octomap_bytes(tmp_path)
    size_line = next(line for line in data[:start].split(b"\n") if line.startswith(b"size "))
    size = int(size_line.split()[1])
    cases = {
        "truncated": (data[:-1], "truncated"),
        "over-long": (data + b"\x00\x00", "follow the end of the tree"),
        "count": (data.replace(size_line, b"size %d" % (size + 1)), "nodes, but it has"),
        "absurd": (data.replace(size_line, b"size 99999999999999"), "can hold at most"),
        "header": (b"# Octomap OcTree binary file\nid OcTree\nres 0.1\ndata\n", "no `size`"),
        "not-octomap": (b"hello\n", "not an OctoMap"),
    }
    for name, (content, message) in cases.items():
        path = tmp_path / f"{name}.bt"
        path.write_bytes(content)
        with pytest.raises(MapFormatError, match=message):
            VoxelGrid.load(path)


# --- point clouds ---------------------------------------------------------------------------


@pytest.mark.parametrize("dtype", ["f4", "f8"])
@pytest.mark.parametrize("encoding", ["ascii", "<", ">"])
def test_ply_points_bin_like_numpy(tmp_path: Path, dtype: str, encoding: str) -> None:
    pts = cloud(2000, seed=1).astype(dtype)
    vertex = np.empty(len(pts), dtype=[("red", "u1"), ("x", dtype), ("y", dtype), ("z", dtype), ("intensity", "f4")])
    vertex["x"], vertex["y"], vertex["z"] = pts.T
    vertex["red"], vertex["intensity"] = 7, 0.5
    path = tmp_path / "cloud.ply"
    text = encoding == "ascii"
    PlyData([PlyElement.describe(vertex, "vertex")], text=text, byte_order="=" if text else encoding).write(path)
    grid, report = VoxelGrid.load(path, resolution=RES, return_report=True)
    assert report == {"points": 2000, "binned": 2000, "non_finite": 0, "outside": 0}
    assert_binned(grid, pts.astype(np.float64), RES)


@pytest.mark.parametrize("encoding", [Encoding.ASCII, Encoding.BINARY, Encoding.BINARY_COMPRESSED])
def test_pcd_points_bin_like_numpy(tmp_path: Path, encoding: Encoding) -> None:
    pts = cloud(3000, seed=2).astype(np.float32)
    # Quantise so LZF finds repeats (pypcd4 writes binary when compression does not pay).
    pts = np.round(pts * 4) / 4 + 0.01
    pts[::97] = np.nan  # organised clouds mark "no return" with NaN
    intensity = np.linspace(0, 1, len(pts), dtype=np.float32)
    pc = PointCloud.from_xyzi_points(np.column_stack([pts, intensity]))
    path = tmp_path / "cloud.pcd"
    pc.save(path, encoding=encoding)
    header = path.read_bytes()[:300].decode("latin-1")
    assert f"DATA {encoding.value}" in header
    grid, report = VoxelGrid.load(path, resolution=RES, return_report=True)
    nan = int(np.isnan(pts).any(axis=1).sum())
    assert report == {"points": 3000, "binned": 3000 - nan, "non_finite": nan, "outside": 0}
    assert_binned(grid, pts.astype(np.float64), RES)


def test_pcd_zero_padding_after_the_compressed_block(tmp_path: Path) -> None:
    # PCL sizes a binary_compressed file before it knows the compressed length and leaves zeros
    # after the LZF block; pypcd4 reads such files, and so must we, cell for cell.
    pts = (np.round(cloud(3000, seed=5) * 4) / 4 + 0.01).astype(np.float32)
    path = tmp_path / "padded.pcd"
    PointCloud.from_xyz_points(pts).save(path, encoding=Encoding.BINARY_COMPRESSED)
    path.write_bytes(path.read_bytes() + b"\x00" * 3901)
    read_back = PointCloud.from_path(path).numpy(("x", "y", "z"))
    np.testing.assert_array_equal(read_back, pts)
    grid = VoxelGrid.load(path, resolution=RES)
    assert_binned(grid, read_back.astype(np.float64), RES)
    garbage = tmp_path / "garbage.pcd"
    garbage.write_bytes(path.read_bytes() + b"\x07")
    with pytest.raises(MapFormatError, match="not zero padding"):
        VoxelGrid.load(garbage, resolution=RES)


@pytest.mark.parametrize(("version", "point_format"), [("1.2", 1), ("1.3", 3), ("1.4", 6)])
def test_las_points_bin_like_numpy(tmp_path: Path, version: str, point_format: int) -> None:
    header = laspy.LasHeader(point_format=point_format, version=version)
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = np.array([500000.0, 5400000.0, 100.0])  # UTM-sized coordinates
    las = laspy.LasData(header)
    pts = cloud(2500, seed=4, scale=40.0) + np.array([500010.0, 5400020.0, 100.0])
    las.x, las.y, las.z = pts.T
    path = tmp_path / "cloud.las"
    las.write(path)
    scaled = np.column_stack([np.asarray(c, dtype=np.float64) for c in (laspy.read(path).x, laspy.read(path).y, laspy.read(path).z)])
    grid = VoxelGrid.load(path, resolution=0.5, ground="none", headroom_m=0.0)
    assert_binned(grid, scaled, 0.5)


def write_laz(path: Path, pts: np.ndarray, point_format: int, version: str) -> None:
    """A LAZ file compressed by laspy's lazrs backend (LASzip's format, another implementation)."""
    header = laspy.LasHeader(point_format=point_format, version=version)
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = np.array([500000.0, 5400000.0, 100.0])
    las = laspy.LasData(header)
    las.x, las.y, las.z = pts.T
    las.write(path, laz_backend=laspy.LazBackend.LazrsParallel)


@pytest.mark.parametrize(("version", "point_format"), [("1.2", 1), ("1.4", 6)])
def test_laz_points_bin_like_numpy(tmp_path: Path, version: str, point_format: int) -> None:
    # More points than one LAZ chunk (50,000) and than one of our decode batches (65,536).
    pts = cloud(70_000, seed=5, scale=40.0) + np.array([500010.0, 5400020.0, 100.0])
    path = tmp_path / "cloud.laz"
    write_laz(path, pts, point_format, version)
    back = laspy.read(path)
    assert back.header.point_format.id == point_format and back.header.are_points_compressed
    scaled = np.column_stack([np.asarray(c, dtype=np.float64) for c in (back.x, back.y, back.z)])
    grid, report = VoxelGrid.load(path, resolution=0.5, ground="none", headroom_m=0.0, return_report=True)
    assert report["points"] == report["binned"] == 70_000
    assert_binned(grid, scaled, 0.5)


def ground_filled(occupancy: np.ndarray, unobserved_occupied: bool = False) -> np.ndarray:
    """Each column occupied from the bottom up to its lowest occupied cell (numpy)."""
    has = occupancy.any(axis=2)
    lowest = np.where(has, occupancy.argmax(axis=2), -1)
    k = np.arange(occupancy.shape[2])
    below = k[None, None, :] < lowest[:, :, None]
    out = occupancy | below
    if unobserved_occupied:
        out |= ~has[:, :, None]
    return out


def airborne_tile(path: Path, seed: int) -> np.ndarray:
    """A LAS tile of a bumpy ground with a few roofs, returns only from above (laspy)."""
    rng = np.random.default_rng(seed)
    xy = rng.random((6000, 2)) * 30.0
    z = 100.0 + 2.0 * np.sin(xy[:, 0] / 5.0) + np.where((xy[:, 0] > 10) & (xy[:, 0] < 16) & (xy[:, 1] > 8), 9.0, 0.0)
    pts = np.column_stack([xy + np.array([500010.0, 5400020.0]), z])
    header = laspy.LasHeader(point_format=1, version="1.2")
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = np.array([500000.0, 5400000.0, 100.0])
    las = laspy.LasData(header)
    las.x, las.y, las.z = pts.T
    las.write(path)
    back = laspy.read(path)
    return np.column_stack([np.asarray(c, dtype=np.float64) for c in (back.x, back.y, back.z)])


def test_las_ground_is_filled_below_the_lowest_return_with_headroom_above(tmp_path: Path) -> None:
    path = tmp_path / "tile.las"
    pts = airborne_tile(path, seed=11)
    origin, shape, occupancy = floor_binning(pts, 0.5)
    grid = VoxelGrid.load(path, resolution=0.5)
    # 20 m of headroom: 40 free layers of 0.5 m above the highest return.
    assert grid.shape == (shape[0], shape[1], shape[2] + 40)
    np.testing.assert_allclose(grid.origin, origin, rtol=0, atol=1e-9)
    expected = ground_filled(occupancy)
    np.testing.assert_array_equal(grid.occupancy[:, :, : shape[2]], expected)
    assert not grid.occupancy[:, :, shape[2] :].any()
    blocked = VoxelGrid.load(path, resolution=0.5, unobserved="occupied", headroom_m=0.0)
    np.testing.assert_array_equal(blocked.occupancy, ground_filled(occupancy, unobserved_occupied=True))
    level = VoxelGrid.load(path, resolution=0.5, ground="z=99.2", headroom_m=0.0)
    layers = int(np.ceil((99.2 - origin[2]) / 0.5))
    expected = occupancy.copy()
    expected[:, :, :layers] = True
    np.testing.assert_array_equal(level.occupancy, expected)
    assert VoxelGrid.load(path, resolution=0.5, ground=99.2, headroom_m=0.0) == level
    with pytest.raises(InvalidInputError, match="ground"):
        VoxelGrid.load(path, resolution=0.5, ground="deep")
    with pytest.raises(InvalidInputError, match="headroom"):
        VoxelGrid.load(path, resolution=0.5, headroom_m=-1.0)


def write_las_with_crs(path: Path, pts: np.ndarray, crs: object, version: str, point_format: int) -> None:
    header = laspy.LasHeader(point_format=point_format, version=version)
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = np.floor(pts.min(axis=0))
    header.add_crs(crs)
    las = laspy.LasData(header)
    las.x, las.y, las.z = pts.T
    las.write(path)


@pytest.mark.parametrize(("epsg", "metres", "unit"), [(2994, 0.3048, "international feet"), (2263, 0.304800609601219, "US survey feet")])
def test_las_in_feet_from_the_wkt_becomes_metres(tmp_path: Path, epsg: int, metres: float, unit: str) -> None:
    pyproj = pytest.importorskip("pyproj")
    crs = pyproj.CRS.from_epsg(epsg)
    assert crs.axis_info[0].unit_conversion_factor == pytest.approx(metres, rel=1e-12)
    pts = cloud(2000, seed=12, scale=60.0) + np.array([1200000.0, 800000.0, 400.0])
    path = tmp_path / "feet.las"
    write_las_with_crs(path, pts, crs, "1.4", 6)
    back = laspy.read(path)
    assert back.header.parse_crs() == crs
    feet = np.column_stack([np.asarray(c, dtype=np.float64) for c in (back.x, back.y, back.z)])
    with pytest.warns(UserWarning, match=f"coordinates in {unit} \\(WKT\\), converted to metres"):
        grid = VoxelGrid.load(path, resolution=1.0, ground="none", headroom_m=0.0)
    assert_binned(grid, feet * crs.axis_info[0].unit_conversion_factor, 1.0)
    as_metres = VoxelGrid.load(path, resolution=1.0, ground="none", headroom_m=0.0, units="metres")
    assert_binned(as_metres, feet, 1.0)


def test_las_geotiff_keys_units(tmp_path: Path) -> None:
    pyproj = pytest.importorskip("pyproj")
    pts = cloud(1500, seed=13, scale=60.0) + np.array([500000.0, 5400000.0, 100.0])
    # A metre UTM code alone (laspy writes no unit key): metres, no warning.
    utm = tmp_path / "utm.las"
    write_las_with_crs(utm, pts, pyproj.CRS.from_epsg(26910), "1.2", 1)
    grid = VoxelGrid.load(utm, resolution=1.0, ground="none", headroom_m=0.0)
    assert grid.shape == floor_binning(pts, 1.0)[1]
    # A feet code without a unit key cannot be told from here: refused, with the override.
    feet = tmp_path / "feet.las"
    write_las_with_crs(feet, pts, pyproj.CRS.from_epsg(2994), "1.2", 1)
    with pytest.raises(MapFormatError, match=r"EPSG:2994.*--units"):
        VoxelGrid.load(feet, resolution=1.0)
    override = VoxelGrid.load(feet, resolution=1.0, ground="none", headroom_m=0.0, units="feet")
    assert_binned(override, laspy_xyz(feet) * 0.3048, 1.0)
    # Explicit unit keys, as survey software writes them: US survey feet both ways.
    keyed = tmp_path / "keyed.las"
    las = laspy.read(feet)
    directory = las.header.vlrs.get("GeoKeyDirectoryVlr")[0]
    for key_id, value in [(3076, 9003), (4099, 9003)]:
        entry = laspy.vlrs.known.GeoKeyEntryStruct()
        entry.id, entry.tiff_tag_location, entry.count, entry.value_offset = key_id, 0, 1, value
        directory.geo_keys.append(entry)
    directory.geo_keys_header.number_of_keys = len(directory.geo_keys)
    las.write(keyed)
    assert {k.id: k.value_offset for k in laspy.read(keyed).header.vlrs.get("GeoKeyDirectoryVlr")[0].geo_keys}[3076] == 9003
    with pytest.warns(UserWarning, match=r"US survey feet \(GeoTIFF keys\)"):
        grid = VoxelGrid.load(keyed, resolution=1.0, ground="none", headroom_m=0.0)
    assert_binned(grid, laspy_xyz(keyed) * (1200.0 / 3937.0), 1.0)
    lonlat = tmp_path / "lonlat.las"
    write_las_with_crs(lonlat, np.column_stack([pts[:, 0] * 1e-5, pts[:, 1] * 1e-5, pts[:, 2]]), pyproj.CRS.from_epsg(4326), "1.2", 1)
    with pytest.raises(MapFormatError, match="geographic"):
        VoxelGrid.load(lonlat, resolution=1.0)


def laspy_xyz(path: Path) -> np.ndarray:
    las = laspy.read(path)
    return np.column_stack([np.asarray(c, dtype=np.float64) for c in (las.x, las.y, las.z)])


def test_truncated_laz_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "cloud.laz"
    write_laz(path, cloud(70_000, seed=6, scale=10.0) + np.array([500010.0, 5400020.0, 100.0]), 1, "1.2")
    data = path.read_bytes()
    for cut in (len(data) // 2, len(data) - 10):
        short = tmp_path / f"short{cut}.laz"
        short.write_bytes(data[:cut])
        with pytest.raises(MapFormatError):
            VoxelGrid.load(short, resolution=1.0)


def test_min_points_and_caller_bounds(tmp_path: Path) -> None:
    rng = np.random.default_rng(9)
    pts = np.repeat(rng.random((300, 3)) * 4, rng.integers(1, 5, 300), axis=0)
    for k in (1, 2, 3):
        assert_binned(VoxelGrid.from_points(pts, 0.5, min_points=k), pts, 0.5, k)
    grid, report = VoxelGrid.from_points(pts, 0.5, origin=(1.0, 1.0, 1.0), shape=(3, 3, 3), return_report=True)
    idx = np.floor((pts - 1.0) / 0.5).astype(int)
    inside = ((idx >= 0) & (idx < 3)).all(axis=1)
    assert report["outside"] == int((~inside).sum())
    assert report["binned"] == int(inside.sum())
    expected = np.zeros((3, 3, 3), dtype=bool)
    expected[tuple(idx[inside].T)] = True
    np.testing.assert_array_equal(grid.occupancy, expected)
    # float32 and non-contiguous arrays are read in place
    wide = np.column_stack([pts, pts]).astype(np.float32)[:, ::2]
    assert_binned(VoxelGrid.from_points(wide, 0.5), wide.astype(np.float64), 0.5)


# --- bad input ------------------------------------------------------------------------------


def ply_binary(tmp_path: Path, n: int = 10) -> Path:
    vertex = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4")])
    vertex["x"] = np.arange(n)
    path = tmp_path / "b.ply"
    PlyData([PlyElement.describe(vertex, "vertex")], byte_order="<").write(path)
    return path


def test_bad_point_clouds(tmp_path: Path) -> None:
    path = ply_binary(tmp_path)
    data = path.read_bytes()
    for name, content, message in [
        ("short.ply", data[:-3], "truncated"),
        ("long.ply", data + b"\x00" * 12, "after the last"),
        ("absurd.ply", data.replace(b"element vertex 10", b"element vertex 999999999999999"), "truncated"),
        ("noxyz.ply", data.replace(b"property float z", b"property float w"), 'no "z" field'),
        (
            "inf.ply",
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\ninf 1 1\n",
            "infinite",
        ),
        (
            "nan.ply",
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\nnan 0 0\n",
            "no finite points",
        ),
        (
            "bad.pcd",
            b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA binary\n" + b"\x00" * 12,
            "truncated",
        ),
        (
            "lzf.pcd",
            b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000\nHEIGHT 1\nPOINTS 1000000\nDATA binary_compressed\n"
            + np.array([4, 12000000], "<u4").tobytes()
            + b"\x03abc",
            "cannot hold",
        ),
        ("bad.las", b"LASF" + b"\x00" * 50, "LAS"),
    ]:
        bad = tmp_path / name
        bad.write_bytes(content)
        with pytest.raises(MapFormatError, match=message):
            VoxelGrid.load(bad, resolution=1.0)


def test_bad_arguments() -> None:
    with pytest.raises(InvalidInputError, match="needs a resolution"):
        VoxelGrid.load("whatever.pcd", origin=(0.0, 0.0, 0.0), shape=(2, 2, 2))
    with pytest.raises(InvalidInputError, match="origin_lonlat"):
        VoxelGrid.load("whatever.geojson", resolution=1.0, origin_lonlat=(13.4, 91.0))
    with pytest.raises(InvalidInputError, match="origin_lonlat"):
        VoxelGrid.load("whatever.geojson", resolution=1.0, origin_lonlat=(-180.5, 0.0))
    with pytest.raises(InvalidInputError, match="min_points"):
        VoxelGrid.load("whatever.pcd", resolution=1.0, min_points=0)
    with pytest.raises(InvalidInputError, match="unknown must be"):
        VoxelGrid.load("whatever.bt", unknown="maybe")
    with pytest.raises(InvalidInputError, match="needs shape"):
        VoxelGrid.load("whatever.bt", origin=(0, 0, 0))
    with pytest.raises(MapFormatError, match="unknown map format"):
        VoxelGrid.load("whatever.xyz")
    with pytest.raises(FileNotFoundError):
        VoxelGrid.load("/nonexistent/whatever.bt")
    with pytest.raises(InvalidInputError, match="shape \\(N, 3\\)"):
        VoxelGrid.from_points(np.zeros((4, 2)), 1.0)
    with pytest.raises(TypeError):
        VoxelGrid.from_points(np.zeros((4, 3), dtype=np.int64), 1.0)
    with pytest.raises(InvalidInputError, match="infinite"):
        VoxelGrid.from_points(np.array([[0.0, 0.0, 0.0], [np.inf, 0.0, 0.0]]), 1.0)
    with pytest.raises(InvalidInputError, match="resolution"):
        VoxelGrid.from_points(np.zeros((1, 3)), -1.0)
    grid, report = VoxelGrid.from_points(np.array([[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]]), 1.0, return_report=True)
    assert grid.shape == (1, 1, 1) and report["non_finite"] == 1
    off = VoxelGrid(np.zeros((2, 2, 2), dtype=bool), resolution=1.0, origin=(0.5, 0.0, 0.0))
    with pytest.raises(MapFormatError, match="whole number"):
        off.save_octomap("/tmp/never-written.bt")


def test_examples_load() -> None:
    examples = Path(__file__).resolve().parents[3] / "examples" / "maps"
    suffixes = {".bt", ".ply", ".pcd", ".las", ".laz"}
    files = sorted(p for p in examples.iterdir() if p.suffix in suffixes)
    assert {p.suffix for p in files} == suffixes
    for path in files:
        grid = VoxelGrid.load(path, resolution=None if path.suffix == ".bt" else 1.0)
        assert grid.occupied_count > 0, path
    assert dastar_rs.VoxelGrid is VoxelGrid
