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
    grid = VoxelGrid.load(path, resolution=0.5)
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
    grid, report = VoxelGrid.load(path, resolution=0.5, return_report=True)
    assert report["points"] == report["binned"] == 70_000
    assert_binned(grid, scaled, 0.5)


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
        ("noxyz.ply", data.replace(b"property float z", b"property float w"), "no \"z\" field"),
        ("inf.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\ninf 1 1\n", "infinite"),
        ("nan.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\nnan 0 0\n", "no finite points"),
        ("bad.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA binary\n" + b"\x00" * 12, "truncated"),
        ("lzf.pcd", b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000000\nHEIGHT 1\nPOINTS 1000000\nDATA binary_compressed\n" + np.array([4, 12000000], "<u4").tobytes() + b"\x03abc", "cannot hold"),
        ("bad.las", b"LASF" + b"\x00" * 50, "LAS"),
    ]:
        bad = tmp_path / name
        bad.write_bytes(content)
        with pytest.raises(MapFormatError, match=message):
            VoxelGrid.load(bad, resolution=1.0)


def test_bad_arguments() -> None:
    with pytest.raises(InvalidInputError, match="needs a resolution"):
        VoxelGrid.load("whatever.pcd")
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
