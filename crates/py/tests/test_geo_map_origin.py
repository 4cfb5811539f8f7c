"""Footprints in lon/lat loaded without an origin carry their geographic frame: the load report's
``frame`` places the grid, so zones, terrain and the export need no ``origin_lonlat``, and give
the same mission as that origin given."""

import json
from pathlib import Path

import numpy as np
import pyproj
import pytest

import dastar_rs as ds

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "geo"
ALT0 = 400.0
START, GOAL = (-125.0, -75.0, 25.0), (125.0, 75.0, 40.0)


def export(out: Path, origin_lonlat: tuple[float, float] | None) -> tuple[str, ds.GeoFrame]:
    """Loads the example's buildings (with ``origin_lonlat``, or without), builds in the DEM and
    the zones in the grid's frame, plans and writes the route: the .plan text and the frame."""
    grid, report = ds.VoxelGrid.load(
        EXAMPLE / "buildings.geojson",
        resolution=2.0,
        origin=(-140.0, -90.0, 0.0),
        shape=(140, 90, 50),
        origin_lonlat=origin_lonlat,
        return_report=True,
    )
    frame = report["frame"].with_alt(ALT0)
    dem, zones = ds.Dem.load(EXAMPLE / "dem.tif"), ds.Zones.load(EXAMPLE / "zones.json")
    grid, _ = ds.add_terrain(grid, dem, frame, max_agl=120.0, min_agl=10.0, exempt=[START[:2], GOAL[:2]])
    grid, blocked = ds.add_zones(grid, zones, frame, dem=dem)
    assert blocked["blocking"] == ["EX-HELIPAD", "EX-AUTH"]
    result = ds.Pipeline(grid).run(START, GOAL)
    result.export(out, frame, dem=dem, alt_frame="amsl", zones=zones)
    return out.read_text(), frame


def test_the_report_frame_gives_the_mission_of_the_given_origin(tmp_path: Path) -> None:
    with pytest.warns(UserWarning, match="local origin at their centre"):
        chosen, frame = export(tmp_path / "chosen.plan", None)
    # The frame is the centre of the box of the file's coordinates.
    features = json.loads((EXAMPLE / "buildings.geojson").read_text())["features"]
    points = np.concatenate([np.reshape(f["geometry"]["coordinates"], (-1, 2)) for f in features])
    centre = (points.min(axis=0) + points.max(axis=0)) / 2
    assert (frame.lon, frame.lat) == pytest.approx(tuple(centre), abs=1e-12)
    given, same = export(tmp_path / "given.plan", (frame.lon, frame.lat))
    assert (same.lon, same.lat, same.alt) == (frame.lon, frame.lat, ALT0)
    assert chosen == given
    # The frame is PROJ's transverse Mercator about that centre.
    tmerc = f"+proj=tmerc +lat_0={frame.lat!r} +lon_0={frame.lon!r} +k=1 +x_0=0 +y_0=0 +ellps=WGS84"
    to_local = pyproj.Transformer.from_crs("EPSG:4326", tmerc, always_xy=True)
    local = frame.to_local([[8.5440, 47.3780, 410.0]])[0]
    x, y = to_local.transform(8.5440, 47.3780)
    assert local[0] == pytest.approx(x, abs=1e-3) and local[1] == pytest.approx(y, abs=1e-3)
    assert local[2] == pytest.approx(10.0, abs=1e-9)


def test_a_map_in_metres_has_no_frame(tmp_path: Path) -> None:
    maps = Path(__file__).resolve().parents[3] / "examples" / "maps"
    _, report = ds.VoxelGrid.load(maps / "campus.geojson", resolution=1.0, return_report=True)
    assert "frame" not in report
    _, report = ds.VoxelGrid.load(maps / "campus_lonlat.geojson", resolution=1.0, origin_lonlat=(8.5417, 47.3769), return_report=True)
    assert (report["frame"].lon, report["frame"].lat, report["frame"].alt) == (8.5417, 47.3769, 0.0)
