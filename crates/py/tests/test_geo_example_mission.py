"""The geo example of examples/geo/ (written by make_data.py with rasterio and shapely): its
export script plans across the checked-in DEM, buildings and zones and writes all four mission
formats. The missions are checked against the reference libraries: the .plan against the JSON
Schema from QGroundControl's documentation, the waypoint file with pymavlink, and every leg at
dense samples against rasterio's heights (the 120 m ceiling, above the ground) and shapely's
zones (outside every zone that blocks during the window), through pyproj."""

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import numpy as np
import pyproj
import pytest
import rasterio
import shapely
from pymavlink import mavutil, mavwp
from scipy.interpolate import RegularGridInterpolator

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "geo"
SCHEMA = json.loads((Path(__file__).parent / "data" / "qgc_plan.schema.json").read_text())
LON0, LAT0, ALT0 = 8.5400, 47.3760, 400.0
TMERC = f"+proj=tmerc +lat_0={LAT0} +lon_0={LON0} +k=1 +x_0=0 +y_0=0 +ellps=WGS84"
TO_LOCAL = pyproj.Transformer.from_crs("EPSG:4326", TMERC, always_xy=True)
TO_LONLAT = pyproj.Transformer.from_crs(TMERC, "EPSG:4326", always_xy=True)
TO_UTM = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)


@pytest.fixture(scope="module")
def out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("geo-example")
    run = subprocess.run([sys.executable, str(EXAMPLE / "plan_and_export.py"), str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "blocking EX-HELIPAD, EX-AUTH, EX-EVENT; 1 not blocking" in run.stdout, run.stdout
    return out


def ground_amsl() -> RegularGridInterpolator:
    """The DEM's heights, bilinear between pixel centres (rasterio reads them), over UTM."""
    with rasterio.open(EXAMPLE / "dem.tif") as dem:
        heights = dem.read(1).astype(np.float64)
        t = dem.transform
        east = t.c + (np.arange(dem.width) + 0.5) * t.a
        north = t.f + (np.arange(dem.height) + 0.5) * t.e
    return RegularGridInterpolator((north[::-1], east), heights[::-1, :])


def test_the_checked_in_files_are_small() -> None:
    sizes = {p.name: p.stat().st_size for p in EXAMPLE.iterdir() if p.suffix in (".tif", ".geojson", ".json")}
    assert set(sizes) == {"dem.tif", "buildings.geojson", "zones.json"}
    assert sum(sizes.values()) < 200_000, sizes


def test_the_plan_validates_and_the_waypoints_load_in_pymavlink(out: Path) -> None:
    plan = json.loads((out / "route.plan").read_text())
    jsonschema.validate(plan, SCHEMA)
    items = plan["mission"]["items"]
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(out / "route.waypoints")) == len(items) + 1
    for k, item in enumerate(items):
        wp = loader.wp(k + 1)
        assert (wp.command, wp.frame) == (item["command"], item["frame"])
    fence = plan["geoFence"]
    assert [c["circle"]["radius"] for c in fence["circles"]] == [25.0]
    assert len(fence["polygons"]) == 2
    # The KML and GeoJSON carry one line with the same vertices.
    line = np.array(json.loads((out / "route.geojson").read_text())["features"][0]["geometry"]["coordinates"])
    text = ET.parse(out / "route.kml").getroot().find(".//{http://www.opengis.net/kml/2.2}coordinates").text
    kml = np.array([[float(v) for v in p.split(",")] for p in text.split()])
    np.testing.assert_allclose(kml, line, rtol=0, atol=1e-9)


def test_every_leg_keeps_the_height_rules_and_out_of_the_blocking_zones(out: Path) -> None:
    plan = json.loads((out / "route.plan").read_text())
    # The takeoff point, then the waypoints.
    route = (mavutil.mavlink.MAV_CMD_NAV_TAKEOFF, mavutil.mavlink.MAV_CMD_NAV_WAYPOINT)
    items = [i for i in plan["mission"]["items"] if i["command"] in route]
    assert {i["frame"] for i in items} == {mavutil.mavlink.MAV_FRAME_GLOBAL}  # AMSL
    lat, lon, alt = np.array([i["params"][4:] for i in items]).T
    x, y = TO_LOCAL.transform(lon, lat)
    vertices = np.column_stack([x, y, alt])
    # Every leg at 0.25 m spacing.
    samples = []
    for a, b in zip(vertices[:-1], vertices[1:]):
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / 0.25)) + 1)
        samples.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
    samples = np.concatenate(samples)
    slon, slat = TO_LONLAT.transform(samples[:, 0], samples[:, 1])
    east, north = TO_UTM.transform(slon, slat)
    agl = samples[:, 2] - ground_amsl()(np.column_stack([north, east]))
    assert agl.max() <= 120.0 + 1e-6, agl.max()
    assert agl.min() > 0.0, agl.min()
    # The zones that block at 10:30 UTC without authorisations, in local metres.
    zones = {z["identifier"]: z for z in json.loads((EXAMPLE / "zones.json").read_text())["features"]}
    points = shapely.points(samples[:, :2])
    for name in ("EX-AUTH", "EX-EVENT"):
        ring = np.array(zones[name]["geometry"][0]["horizontalProjection"]["coordinates"][0])
        polygon = shapely.Polygon(np.column_stack(TO_LOCAL.transform(ring[:, 0], ring[:, 1])))
        # Clear by the 0.5 m UAV radius.
        assert shapely.distance(polygon, points).min() >= 0.5 - 1e-6, name
        assert not shapely.intersects(polygon, points).any(), name
    circle = zones["EX-HELIPAD"]["geometry"][0]["horizontalProjection"]
    cx, cy = TO_LOCAL.transform(*circle["center"])
    assert np.hypot(samples[:, 0] - cx, samples[:, 1] - cy).min() >= circle["radius"] + 0.5 - 1e-6
    # The conditional park does not block, and the route may cross it.
    assert zones["EX-PARK"]["restriction"] == "CONDITIONAL"


def test_the_data_script_writes_the_checked_in_files(tmp_path: Path) -> None:
    # make_data.py writes next to itself: run a copy elsewhere and compare what it writes.
    copy = tmp_path / "make_data.py"
    copy.write_text((EXAMPLE / "make_data.py").read_text())
    run = subprocess.run([sys.executable, str(copy)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    for name in ("buildings.geojson", "zones.json"):
        assert (tmp_path / name).read_text() == (EXAMPLE / name).read_text(), name
    with rasterio.open(tmp_path / "dem.tif") as new, rasterio.open(EXAMPLE / "dem.tif") as kept:
        assert (new.crs, new.transform) == (kept.crs, kept.transform)
        np.testing.assert_array_equal(new.read(1), kept.read(1))
