"""Building footprints from GeoJSON, checked against shapely (point in polygon, square overlap)
and the projection against pyproj's transverse Mercator."""

import json
import math
from pathlib import Path

import numpy as np
import pyproj
import pytest
import shapely
import shapely.affinity
from shapely.geometry import MultiPolygon, Polygon, box, mapping

import dastar_rs
from dastar_rs._dastar_rs import _project_lonlat

# Three buildings: a slanted L with a courtyard, a rotated square, and a two-part MultiPolygon.
L_SHAPE = Polygon(
    [(0.3, 0.2), (17.9, 1.1), (17.2, 9.7), (9.1, 9.3), (8.6, 19.4), (0.1, 18.8)],
    holes=[[(2.4, 3.1), (6.9, 3.4), (6.6, 7.7), (2.2, 7.5)]],
)
ROTATED = shapely.affinity.rotate(box(24.0, 4.0, 31.0, 11.0), 27.0)
PAIR = MultiPolygon([box(3.0, 24.0, 9.5, 27.25), Polygon([(14.0, 22.0), (22.5, 23.0), (19.0, 30.5)])])
BUILDINGS = [(L_SHAPE, {"height": 12.5}), (ROTATED, {"building:levels": 3}), (PAIR, {"height": "7.2"})]
HEIGHTS = [12.5, 9.0, 7.2]


def write_geojson(path: Path, features: list[tuple[object, dict]]) -> Path:
    path.write_text(
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {"type": "Feature", "geometry": g if isinstance(g, dict) else mapping(g), "properties": p} for g, p in features
                ],
            }
        )
    )
    return path


def check_against_shapely(grid: dastar_rs.VoxelGrid, buildings: list[object], heights: list[float]) -> None:
    occ = grid.occupancy
    res = grid.resolution
    ox, oy, oz = grid.origin
    nx, ny, nz = grid.shape
    xs = ox + (np.arange(nx) + 0.5) * res
    ys = oy + (np.arange(ny) + 0.5) * res
    cx, cy = np.meshgrid(xs, ys, indexing="ij")
    for k in range(nz):
        z_lo = oz + k * res
        standing = [g for g, h in zip(buildings, heights) if h > z_lo + 1e-9]
        layer = occ[:, :, k]
        # Every cell centre inside a standing footprint is occupied.
        inside = np.zeros((nx, ny), dtype=bool)
        for g in standing:
            inside |= shapely.contains_xy(g, cx, cy)
        assert layer[inside].all(), f"layer {k}: {np.sum(inside & ~layer)} inside centres free"
        # Every occupied cell's square meets a standing footprint.
        for i, j in np.argwhere(layer):
            square = box(ox + i * res, oy + j * res, ox + (i + 1) * res, oy + (j + 1) * res)
            assert any(square.intersects(g) for g in standing), f"cell ({i}, {j}, {k}) meets none"
        assert layer.any() == bool(standing)


@pytest.mark.parametrize("resolution", [1.0, 0.35])
def test_local_metres_match_shapely(tmp_path: Path, resolution: float) -> None:
    path = write_geojson(tmp_path / "city.geojson", BUILDINGS)
    grid = dastar_rs.VoxelGrid.load(path, resolution=resolution)
    geoms = [g for g, _ in BUILDINGS]
    minx = min(g.bounds[0] for g in geoms)
    miny = min(g.bounds[1] for g in geoms)
    assert np.allclose(grid.origin, (minx, miny, 0.0))
    assert grid.shape[2] == math.ceil(12.5 / resolution - 1e-9)
    check_against_shapely(grid, geoms, HEIGHTS)
    # The courtyard's inner cells are free in every layer.
    i, j, _ = grid.world_to_cell((4.5, 5.4, 0.5))
    assert not grid.occupancy[i, j].any()


def test_default_height_and_caller_bounds(tmp_path: Path) -> None:
    path = write_geojson(tmp_path / "plain.geojson", [(ROTATED, {"name": "no height"})])
    with pytest.raises(dastar_rs.MapFormatError, match="no default height"):
        dastar_rs.VoxelGrid.load(path, resolution=1.0, strict=True)
    # Skipped, the only feature: nothing left to take the bounds from, and the error says why.
    with pytest.raises(dastar_rs.MapFormatError, match="no footprints.*skipped 1 of 1 features without a height"):
        dastar_rs.VoxelGrid.load(path, resolution=1.0)
    grid = dastar_rs.VoxelGrid.load(path, resolution=0.5, default_height_m=4.0, origin=(20.0, 0.0, 0.0), shape=(30, 30, 10))
    assert grid.shape == (30, 30, 10)
    assert not grid.occupancy[:, :, 8:].any() and grid.occupancy[:, :, 7].any()
    check_against_shapely(grid, [ROTATED], [4.0])


def tmerc(lon0: float, lat0: float) -> pyproj.Proj:
    return pyproj.Proj(f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m")


@pytest.mark.parametrize("origin", [(13.4050, 52.5200), (-74.0060, 40.7128), (151.2093, -33.8688), (25.0, 69.9)])
def test_projection_matches_pyproj(origin: tuple[float, float]) -> None:
    proj = tmerc(*origin)
    rng = np.random.default_rng(7)
    # Points up to 10 km away in every direction.
    east, north = rng.uniform(-10_000, 10_000, (2, 300))
    lons, lats = proj(east, north, inverse=True)
    worst = 0.0
    for lon, lat in zip(lons, lats):
        x, y = _project_lonlat(lon, lat, origin)
        px, py = proj(lon, lat)
        worst = max(worst, math.hypot(x - px, y - py))
    assert worst < 0.01, f"{worst} m from pyproj"
    assert worst < 1e-4  # in fact well under 0.1 mm


def test_lonlat_footprints_match_shapely(tmp_path: Path) -> None:
    origin = (8.5417, 47.3769)
    proj = tmerc(*origin)

    def to_lonlat(g: object) -> object:
        return shapely.transform(g, lambda xy: np.column_stack(proj(xy[:, 0], xy[:, 1], inverse=True)))

    path = write_geojson(tmp_path / "lonlat.geojson", [(to_lonlat(g), p) for g, p in BUILDINGS])
    grid = dastar_rs.VoxelGrid.load(path, resolution=0.5, origin_lonlat=origin)
    check_against_shapely(grid, [g for g, _ in BUILDINGS], HEIGHTS)
    local = dastar_rs.VoxelGrid.load(write_geojson(tmp_path / "local.geojson", BUILDINGS), resolution=0.5)
    assert np.allclose(grid.origin, local.origin, atol=1e-6)
    assert grid.shape == local.shape


def test_bad_footprints(tmp_path: Path) -> None:
    square = box(0, 0, 4, 4)
    bowtie = {"type": "Polygon", "coordinates": [[[0, 0], [2, 2], [2, 0], [0, 2], [0, 0]]]}
    line = {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}
    cases = {
        "line": ([(line, {"height": 3})], "not a Polygon"),
        "bowtie": ([(bowtie, {"height": 3})], "intersects itself"),
        "noheight": ([(mapping(square), {})], "no default height"),
        "negative": ([(mapping(square), {"height": -2})], "positive"),
    }
    for name, (features, message) in cases.items():
        path = tmp_path / f"{name}.geojson"
        path.write_text(
            json.dumps(
                {
                    "type": "FeatureCollection",
                    "features": [{"type": "Feature", "geometry": g, "properties": p} for g, p in features],
                }
            )
        )
        with pytest.raises(dastar_rs.MapFormatError, match=message):
            dastar_rs.VoxelGrid.load(path, resolution=1.0, strict=True)
    path = write_geojson(tmp_path / "ok.geojson", [(square, {"height": 3})])
    with pytest.raises(dastar_rs.InvalidInputError, match=r"origin_lonlat.*\(190, 0\)"):
        dastar_rs.VoxelGrid.load(path, resolution=1.0, origin_lonlat=(190.0, 0.0))
    with pytest.raises(dastar_rs.InvalidInputError, match=r"origin_lonlat.*\(0, -91\)"):
        dastar_rs.VoxelGrid.load(path, resolution=1.0, origin_lonlat=(0.0, -91.0))
    far = write_geojson(tmp_path / "far.geojson", [(box(0, 0, 1, 95), {"height": 3})])
    with pytest.raises(dastar_rs.MapFormatError, match="outside the valid range"):
        dastar_rs.VoxelGrid.load(far, resolution=1.0, origin_lonlat=(0.0, 0.0))
    with pytest.raises(dastar_rs.InvalidInputError, match="default_height_m"):
        dastar_rs.VoxelGrid.load(path, resolution=1.0, default_height_m=float("nan"))
    (tmp_path / "broken.geojson").write_text('{"type": "FeatureCollection", "features": [{')
    with pytest.raises(dastar_rs.MapFormatError, match="invalid GeoJSON"):
        dastar_rs.VoxelGrid.load(tmp_path / "broken.geojson", resolution=1.0)
    with pytest.raises(FileNotFoundError):
        dastar_rs.VoxelGrid.load(tmp_path / "missing.geojson", resolution=1.0)


def test_unusable_features_are_skipped_with_one_warning_per_kind(tmp_path: Path) -> None:
    # As OpenStreetMap exports have them: levels 0, a collapsed ring, no height at all.
    good = [(g, p) for g, p in BUILDINGS]
    bad = [
        (box(40, 0, 44, 4), {"@id": "way/101", "building:levels": 0}),
        (box(40, 10, 44, 14), {"@id": "way/102", "building:levels": "0"}),
        ({"type": "Polygon", "coordinates": [[[50, 0], [51, 1], [50, 0]]]}, {"@id": "way/103", "height": 4}),
        (box(40, 20, 44, 24), {"@id": "way/104"}),
    ]
    path = write_geojson(tmp_path / "osm.geojson", good + bad)
    with pytest.warns(UserWarning) as caught:
        grid, report = dastar_rs.VoxelGrid.load(path, resolution=0.5, return_report=True)
    lines = [str(w.message) for w in caught]
    assert len(lines) == 3, lines
    assert any("skipped 2 of" in m and "way/101" in m for m in lines), lines
    assert any("degenerate" in m and "way/103" in m for m in lines), lines
    assert any("without a height" in m and "way/104" in m for m in lines), lines
    n = len(good) + len(bad)
    assert report == {"features": n, "used": len(good), "skipped": {"degenerate_ring": 1, "missing_height": 1, "bad_height": 2}}
    # The skipped features leave no trace: the grid is that of the usable ones, checked by shapely.
    alone = dastar_rs.VoxelGrid.load(write_geojson(tmp_path / "good.geojson", good), resolution=0.5)
    assert grid == alone
    check_against_shapely(grid, [g for g, _ in BUILDINGS], HEIGHTS)
    with pytest.raises(dastar_rs.MapFormatError, match="building:levels must be a positive"):
        dastar_rs.VoxelGrid.load(path, resolution=0.5, strict=True)
    # A default height and another storey height bring back the feature without one.
    with pytest.warns(UserWarning):
        tall = dastar_rs.VoxelGrid.load(path, resolution=0.5, default_height_m=6.0, levels_height_m=4.0)
    i, j, _ = tall.world_to_cell((42.0, 22.0, 0.0))
    assert tall.occupancy[i, j].sum() == 12
