"""Geographic frames, DEMs and terrain, checked against pyproj (the projection, UTM) and rasterio
(GeoTIFFs written by rasterio, read back by dastar). Sampled heights are exact at pixel centres
and bilinear between them; the bilinear oracle is scipy's RegularGridInterpolator over the pixel
centres rasterio reports."""

from pathlib import Path

import numpy as np
import pyproj
import pytest
import rasterio
from rasterio.transform import from_origin
from scipy.interpolate import RegularGridInterpolator

import dastar_rs

# rasterio multiplies affine transforms with `*`, which the affine package deprecates.
pytestmark = pytest.mark.filterwarnings("ignore:Use `@` matmul:PendingDeprecationWarning")

ORIGIN = (8.541, 47.377, 410.0)  # lon, lat, alt (AMSL)
TMERC = f"+proj=tmerc +lat_0={ORIGIN[1]} +lon_0={ORIGIN[0]} +k=1 +x_0=0 +y_0=0 +ellps=WGS84"
TO_TMERC = pyproj.Transformer.from_crs("EPSG:4326", TMERC, always_xy=True)
TO_UTM32 = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
FROM_UTM32 = pyproj.Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)


def hills(rows: int, cols: int) -> np.ndarray:
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    return (400.0 + 30.0 * np.sin(c / 7.0) * np.cos(r / 11.0) + 0.8 * c - 0.3 * r).astype(np.float32)


def write_dem(path: Path, heights: np.ndarray, transform: object, crs: str, nodata: float | None = None) -> Path:
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        height=heights.shape[0],
        width=heights.shape[1],
        count=1,
        dtype=heights.dtype,
        crs=crs,
        transform=transform,
        nodata=nodata,
    ) as ds:
        ds.write(heights, 1)
    return path


def wgs84_dem(tmp_path: Path) -> Path:
    # 0.0004° pixels (about 30 m × 45 m), 80 × 60, around the origin.
    west, north = ORIGIN[0] - 0.016, ORIGIN[1] + 0.012
    return write_dem(tmp_path / "wgs84.tif", hills(60, 80), from_origin(west, north, 0.0004, 0.0004), "EPSG:4326")


def utm_dem(tmp_path: Path) -> Path:
    e, n = TO_UTM32.transform(ORIGIN[0], ORIGIN[1])
    west, north = round(e) - 1500.0, round(n) + 1200.0
    return write_dem(tmp_path / "utm.tif", hills(80, 100), from_origin(west, north, 30.0, 30.0), "EPSG:32632")


def centre(ds: rasterio.DatasetReader, row: int, col: int) -> tuple[float, float]:
    """The centre of pixel (row, col) in the raster's coordinates (rasterio's affine transform)."""
    x, y = ds.transform @ (col + 0.5, row + 0.5)
    return float(x), float(y)


def bilinear_oracle(path: Path) -> tuple[RegularGridInterpolator, rasterio.DatasetReader]:
    ds = rasterio.open(path)
    heights = ds.read(1).astype(np.float64)
    xs = np.array([centre(ds, 0, c)[0] for c in range(ds.width)])
    ys = np.array([centre(ds, r, 0)[1] for r in range(ds.height)])
    # Rows go south: flip so the interpolator's axis increases.
    return RegularGridInterpolator((ys[::-1], xs), heights[::-1, :]), ds


def test_frame_matches_pyproj_tmerc_within_10_km() -> None:
    frame = dastar_rs.GeoFrame(*ORIGIN)
    rng = np.random.default_rng(3)
    r = rng.uniform(0.0, 10_000.0, 400)
    a = rng.uniform(0.0, 2 * np.pi, 400)
    x, y = r * np.cos(a), r * np.sin(a)
    lon, lat = pyproj.Transformer.from_crs(TMERC, "EPSG:4326", always_xy=True).transform(x, y)
    alt = rng.uniform(300.0, 600.0, 400)
    local = frame.to_local(np.column_stack([lon, lat, alt]))
    px, py = TO_TMERC.transform(lon, lat)
    # The target is 1 cm; forward and inverse agree with PROJ to well under a micrometre.
    assert np.max(np.hypot(local[:, 0] - px, local[:, 1] - py)) < 1e-5
    # Heights are altitudes above the origin's, not a tangent plane's z.
    np.testing.assert_allclose(local[:, 2], alt - ORIGIN[2], atol=1e-9)
    back = frame.to_geodetic(np.column_stack([x, y, alt - ORIGIN[2]]))
    bx, by = TO_TMERC.transform(back[:, 0], back[:, 1])
    assert np.max(np.hypot(bx - x, by - y)) < 1e-5
    np.testing.assert_allclose(back[:, 2], alt, atol=1e-9)


def test_frame_refuses_nan() -> None:
    with pytest.raises(dastar_rs.InvalidInputError):
        dastar_rs.GeoFrame(float("nan"), 47.0)
    frame = dastar_rs.GeoFrame(*ORIGIN)
    with pytest.raises(dastar_rs.InvalidInputError):
        frame.to_local([[8.5, float("nan"), 0.0]])
    with pytest.raises(dastar_rs.InvalidInputError):
        frame.to_geodetic([[float("inf"), 0.0, 0.0]])


@pytest.mark.parametrize("which", ["wgs84", "utm"])
def test_heights_match_rasterio_exact_at_centres_bilinear_between(tmp_path: Path, which: str) -> None:
    path = wgs84_dem(tmp_path) if which == "wgs84" else utm_dem(tmp_path)
    dem = dastar_rs.Dem.load(path)
    oracle, ds = bilinear_oracle(path)
    assert (dem.width, dem.height) == (ds.width, ds.height)
    assert dem.epsg == ds.crs.to_epsg()
    rng = np.random.default_rng(5)
    rows = rng.integers(0, ds.height, 200)
    cols = rng.integers(0, ds.width, 200)
    cx, cy = zip(*(centre(ds, r, c) for r, c in zip(rows, cols)))
    lon, lat = (np.array(cx), np.array(cy)) if which == "wgs84" else FROM_UTM32.transform(cx, cy)
    at_centres = dem.heights_at(np.column_stack([lon, lat]))
    expected = np.array([v[0] for v in ds.sample(list(zip(cx, cy)))], dtype=np.float64)
    assert np.max(np.abs(at_centres - expected)) < 1e-3
    # Between centres: bilinear.
    xs = rng.uniform(centre(ds, 0, 0)[0], centre(ds, 0, ds.width - 1)[0], 500)
    ys = rng.uniform(centre(ds, ds.height - 1, 0)[1], centre(ds, 0, 0)[1], 500)
    lon, lat = (xs, ys) if which == "wgs84" else FROM_UTM32.transform(xs, ys)
    between = dem.heights_at(np.column_stack([lon, lat]))
    assert np.max(np.abs(between - oracle(np.column_stack([ys, xs])))) < 1e-3


def test_voids_raise_unless_filled_and_outside_raises(tmp_path: Path) -> None:
    heights = hills(20, 20).astype(np.int16)
    heights[10, 10] = -9999
    path = write_dem(tmp_path / "void.tif", heights, from_origin(8.0, 47.02, 0.001, 0.001), "EPSG:4326", nodata=-9999)
    dem = dastar_rs.Dem.load(path)
    with rasterio.open(path) as ds:
        void_lon, void_lat = centre(ds, 10, 10)
        ok_lon, ok_lat = centre(ds, 3, 4)
        ok_height = float(ds.read(1)[3, 4])
    assert dem.heights_at([[ok_lon, ok_lat]])[0] == pytest.approx(ok_height, abs=1e-3)
    with pytest.raises(dastar_rs.InvalidInputError, match="void"):
        dem.heights_at([[void_lon, void_lat]])
    filled = dastar_rs.Dem.load(path, void_fill=123.0)
    assert filled.heights_at([[void_lon, void_lat]])[0] == pytest.approx(123.0)
    with pytest.raises(dastar_rs.InvalidInputError, match="outside the DEM"):
        dem.heights_at([[9.0, 47.0]])


def test_unsupported_crs_is_a_format_error(tmp_path: Path) -> None:
    path = write_dem(tmp_path / "lv95.tif", hills(5, 5), from_origin(2_600_000, 1_200_000, 10, 10), "EPSG:2056")
    with pytest.raises(dastar_rs.MapFormatError, match="UTM"):
        dastar_rs.Dem.load(path)
    (tmp_path / "not.tif").write_bytes(b"II*\x00garbage")
    with pytest.raises(dastar_rs.MapFormatError):
        dastar_rs.Dem.load(tmp_path / "not.tif")


def local_ground(path: Path, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Ground z under local points, from pyproj (tmerc inverse, UTM) and rasterio's heights."""
    oracle, _ = bilinear_oracle(path)
    lon, lat = pyproj.Transformer.from_crs(TMERC, "EPSG:4326", always_xy=True).transform(x, y)
    e, n = TO_UTM32.transform(lon, lat)
    return oracle(np.column_stack([n, e])) - ORIGIN[2]


def test_rules_hold_on_free_cells_and_along_a_planned_curve(tmp_path: Path) -> None:
    path = utm_dem(tmp_path)
    dem = dastar_rs.Dem.load(path)
    frame = dastar_rs.GeoFrame(*ORIGIN)
    grid = dastar_rs.VoxelGrid(np.zeros((120, 100, 40), dtype=bool), resolution=4.0, origin=(-240.0, -200.0, -40.0))
    start, goal = (-220.0, -180.0), (220.0, 180.0)
    terrain, report = dastar_rs.add_terrain(grid, dem, frame, max_agl=60.0, min_agl=15.0, exempt=[start, goal], exempt_radius=30.0)
    assert report["ground_cells"] > 0 and report["ceiling_cells"] > 0 and report["floor_cells"] > 0
    occ = terrain.occupancy
    same = grid.with_terrain(dem, frame, max_agl=60.0, min_agl=15.0, exempt=[start, goal], exempt_radius=30.0)
    assert np.array_equal(same.occupancy, occ)
    # Dense check of free cells: 3 x 3 points over each sampled column's square.
    rng = np.random.default_rng(1)
    for i, j in zip(rng.integers(0, 120, 300), rng.integers(0, 100, 300)):
        free = np.nonzero(~occ[i, j, :])[0]
        if free.size == 0:
            continue
        gx, gy = np.meshgrid(-240.0 + (i + np.linspace(0, 1, 3)) * 4.0, -200.0 + (j + np.linspace(0, 1, 3)) * 4.0)
        g = local_ground(path, gx.ravel(), gy.ravel())
        # The floor is lifted on squares that come within the exemption radius of either end.
        far = all(np.min(np.hypot(gx.ravel() - p[0], gy.ravel() - p[1])) > 30.0 + 6.0 for p in (start, goal))
        z0, z1 = -40.0 + free.min() * 4.0, -40.0 + (free.max() + 1) * 4.0
        assert z0 >= g.max() - 1e-6
        assert z1 - g.min() <= 60.0 + 1e-6
        if far:
            assert z0 - g.max() >= 15.0 - 1e-6
    # A planned, certified curve keeps the rules at dense samples.
    gs = dem.ground_z(frame, [start, goal])
    a = (start[0], start[1], gs[0] + 6.0)
    b = (goal[0], goal[1], gs[1] + 6.0)
    result = dastar_rs.plan_path(terrain, a, b, uav_radius_m=1.0)
    samples = result.curve.sample_by_arc_length(2000)
    ground = local_ground(path, samples[:, 0], samples[:, 1])
    agl = samples[:, 2] - ground
    assert agl.max() <= 60.0 + 1e-6
    assert agl.min() >= 0.0
    away = (np.hypot(samples[:, 0] - start[0], samples[:, 1] - start[1]) > 40.0) & (
        np.hypot(samples[:, 0] - goal[0], samples[:, 1] - goal[1]) > 40.0
    )
    assert agl[away].min() >= 15.0 - 1e-6
