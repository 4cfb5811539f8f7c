"""Mission export checked against pymavlink (it loads the "QGC WPL 110" file with the same items
as the .plan), a JSON Schema of the .plan written from QGroundControl's documentation, and pyproj
(the exported coordinates, projected back, lie on the certified curve)."""

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import numpy as np
import pyproj
import pytest
from pymavlink import mavutil, mavwp

import dastar_rs

SCHEMA = json.loads((Path(__file__).parent / "data" / "qgc_plan.schema.json").read_text())
ORIGIN = (8.541, 47.377, 410.0)
TMERC = f"+proj=tmerc +lat_0={ORIGIN[1]} +lon_0={ORIGIN[0]} +k=1 +x_0=0 +y_0=0 +ellps=WGS84"
TO_LOCAL = pyproj.Transformer.from_crs("EPSG:4326", TMERC, always_xy=True)
START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)


@pytest.fixture(scope="module")
def run() -> tuple[dastar_rs.Pipeline, dastar_rs.PipelineResult]:
    scene = dastar_rs.Scene.random_urban(obstacles=10, seed=7)
    pipeline = dastar_rs.Pipeline(scene)
    return pipeline, pipeline.run(START, GOAL)


def distance_to_polyline(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    a, b = vertices[:-1], vertices[1:]
    ab = b - a
    t = np.clip(np.einsum("mk,nk->mn", points, ab) - np.einsum("nk,nk->n", a, ab), 0, None) / np.einsum("nk,nk->n", ab, ab)
    t = np.clip(t, 0.0, 1.0)
    nearest = a[None, :, :] + t[:, :, None] * ab[None, :, :]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


def test_plan_validates_and_waypoints_load_in_pymavlink_with_the_same_items(tmp_path: Path, run) -> None:
    pipeline, result = run
    frame = dastar_rs.GeoFrame(*ORIGIN)
    plan_path, wpl_path = tmp_path / "route.plan", tmp_path / "route.waypoints"
    report = dastar_rs.export_mission(plan_path, pipeline, result, frame, tolerance=0.3)
    dastar_rs.export_mission(wpl_path, pipeline, result, frame, tolerance=0.3)
    assert report["max_deviation"] <= 0.3 and report["items"] <= 500
    plan = json.loads(plan_path.read_text())
    jsonschema.validate(plan, SCHEMA)
    items = plan["mission"]["items"]
    assert len(items) == report["items"]
    assert_pymavlink_loads_the_same_items(plan, wpl_path)


def assert_pymavlink_loads_the_same_items(plan: dict, wpl_path: Path) -> None:
    """The .plan's items are a takeoff, waypoints and speed changes, and a hold; pymavlink loads
    the waypoint file with the same items after home."""
    items = plan["mission"]["items"]
    assert items[0]["command"] == mavutil.mavlink.MAV_CMD_NAV_TAKEOFF
    assert items[-1]["command"] == mavutil.mavlink.MAV_CMD_NAV_LOITER_UNLIM
    assert {i["command"] for i in items[1:-1]} <= {mavutil.mavlink.MAV_CMD_NAV_WAYPOINT, mavutil.mavlink.MAV_CMD_DO_CHANGE_SPEED}
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(wpl_path)) == len(items) + 1  # item 0 is home
    home = loader.wp(0)
    assert (home.x, home.y) == pytest.approx(tuple(plan["mission"]["plannedHomePosition"][:2]), abs=1e-9)
    for k, item in enumerate(items):
        wp = loader.wp(k + 1)
        assert (wp.seq, wp.command, wp.frame) == (k + 1, item["command"], item["frame"])
        got = [wp.param1, wp.param2, wp.param3, wp.param4, wp.x, wp.y, wp.z]
        for g, want in zip(got, item["params"]):
            if want is None:
                assert np.isnan(g)
            else:
                assert g == pytest.approx(want, rel=1e-6, abs=1e-6)


def test_exported_positions_lie_on_the_curve_and_the_curve_near_the_legs(tmp_path: Path, run) -> None:
    pipeline, result = run
    frame = dastar_rs.GeoFrame(*ORIGIN)
    path = tmp_path / "route.geojson"
    report = dastar_rs.export_mission(path, pipeline, result, frame, tolerance=0.5)
    coords = np.array(json.loads(path.read_text())["features"][0]["geometry"]["coordinates"])
    x, y = TO_LOCAL.transform(coords[:, 0], coords[:, 1])
    vertices = np.column_stack([x, y, coords[:, 2] - ORIGIN[2]])
    curve = result.curve.sample_by_arc_length(20_000)
    # Vertices are points of the curve (to the projection's round trip).
    assert np.max(distance_to_polyline(vertices, curve)) < 0.01
    np.testing.assert_allclose(vertices[0], curve[0], atol=0.01)
    np.testing.assert_allclose(vertices[-1], curve[-1], atol=0.01)
    # The whole curve lies within the tolerance of the legs.
    assert np.max(distance_to_polyline(curve, vertices)) <= 0.5 + 0.01
    assert report["waypoints"] == len(vertices) - 1
    # The KML carries the same line.
    kml = tmp_path / "route.kml"
    dastar_rs.export_mission(kml, pipeline, result, frame, tolerance=0.5)
    text = ET.parse(kml).getroot().find(".//{http://www.opengis.net/kml/2.2}coordinates").text
    kml_coords = np.array([[float(v) for v in line.split(",")] for line in text.split()])
    np.testing.assert_allclose(kml_coords, coords, rtol=0, atol=1e-9)


def test_amsl_altitudes_are_origin_altitude_plus_height(tmp_path: Path, run) -> None:
    pipeline, result = run
    frame = dastar_rs.GeoFrame(*ORIGIN)
    path = tmp_path / "amsl.plan"
    dastar_rs.export_mission(path, pipeline, result, frame, alt_frame="amsl")
    items = json.loads(path.read_text())["mission"]["items"]
    takeoff = items[0]
    assert takeoff["frame"] == mavutil.mavlink.MAV_FRAME_GLOBAL
    assert takeoff["params"][6] == pytest.approx(ORIGIN[2] + START[2], abs=1e-6)
    assert items[-1]["params"][6] == pytest.approx(ORIGIN[2] + GOAL[2], abs=0.01)


def test_a_budget_too_small_names_the_smallest(tmp_path: Path, run) -> None:
    pipeline, result = run
    frame = dastar_rs.GeoFrame(*ORIGIN)
    with pytest.raises(dastar_rs.InvalidInputError, match=r"raise max_items to at least (\d+)") as info:
        dastar_rs.export_mission(tmp_path / "a.plan", pipeline, result, frame, tolerance=0.05, max_items=3)
    needed = int(re.search(r"at least (\d+)", str(info.value)).group(1))
    report = dastar_rs.export_mission(tmp_path / "b.plan", pipeline, result, frame, tolerance=0.05, max_items=needed)
    assert report["items"] == needed
    with pytest.raises(dastar_rs.InvalidInputError, match="DEM"):
        dastar_rs.export_mission(tmp_path / "c.plan", pipeline, result, frame, alt_frame="terrain")
    with pytest.raises(dastar_rs.InvalidInputError, match="alt_frame"):
        dastar_rs.export_mission(tmp_path / "d.plan", pipeline, result, frame, alt_frame="agl")
    with pytest.raises(dastar_rs.InvalidInputError, match="unknown mission format"):
        dastar_rs.export_mission(tmp_path / "e.gpx", pipeline, result, frame)


def test_blocking_zones_become_exclusion_geofences(tmp_path: Path, run) -> None:
    pipeline, result = run
    frame = dastar_rs.GeoFrame(*ORIGIN)
    ring = [[8.5411, 47.3771], [8.5413, 47.3771], [8.5413, 47.3773], [8.5411, 47.3771]]
    hole = [[8.54122, 47.37712], [8.54126, 47.37712], [8.54126, 47.37716], [8.54122, 47.37712]]

    def zone(identifier: str, restriction: str, projection: dict) -> dict:
        return {
            "identifier": identifier,
            "restriction": restriction,
            "geometry": [{"uomDimensions": "M", "horizontalProjection": projection}],
        }

    (tmp_path / "zones.json").write_text(
        json.dumps(
            {
                "features": [
                    zone("P", "PROHIBITED", {"type": "Polygon", "coordinates": [ring, hole]}),
                    zone("A", "REQ_AUTHORISATION", {"type": "Circle", "center": [8.5409, 47.3769], "radius": 12.5}),
                    zone("B", "REQ_AUTHORISATION", {"type": "Circle", "center": [8.5408, 47.3768], "radius": 4.0}),
                    zone("C", "CONDITIONAL", {"type": "Circle", "center": [8.5407, 47.3767], "radius": 9.0}),
                ]
            }
        )
    )
    zones = dastar_rs.Zones.load(tmp_path / "zones.json")
    path = tmp_path / "route.plan"
    dastar_rs.export_mission(path, pipeline, result, frame, zones=zones, authorised=["B"])
    plan = json.loads(path.read_text())
    jsonschema.validate(plan, SCHEMA)
    fence = plan["geoFence"]
    # The polygon by its outer ring, [lat, lon], closing vertex dropped; circle A only.
    assert fence["polygons"] == [{"inclusion": False, "polygon": [[p[1], p[0]] for p in ring[:-1]], "version": 1}]
    assert fence["circles"] == [{"circle": {"center": [47.3769, 8.5409], "radius": 12.5}, "inclusion": False, "version": 1}]
    dastar_rs.export_mission(path, pipeline, result, frame)
    assert json.loads(path.read_text())["geoFence"] == {"version": 2, "circles": [], "polygons": []}


def test_result_export_is_export_mission_with_its_pipeline(tmp_path: Path, run) -> None:
    pipeline, result = run
    frame = dastar_rs.GeoFrame(*ORIGIN)
    plan_path, wpl_path = tmp_path / "route.plan", tmp_path / "route.waypoints"
    report = result.export(plan_path, frame, tolerance=0.3, alt_frame="amsl")
    assert result.export(wpl_path, frame, tolerance=0.3, alt_frame="amsl") == report
    plan = json.loads(plan_path.read_text())
    jsonschema.validate(plan, SCHEMA)
    assert len(plan["mission"]["items"]) == report["items"]
    assert_pymavlink_loads_the_same_items(plan, wpl_path)
    same = tmp_path / "same.plan"
    assert dastar_rs.export_mission(same, pipeline, result, frame, tolerance=0.3, alt_frame="amsl") == report
    assert same.read_text() == plan_path.read_text()
    with pytest.raises(dastar_rs.InvalidInputError, match="alt_frame"):
        result.export(tmp_path / "bad.plan", frame, alt_frame="agl")


def test_fly_result_exports_its_certified_curve(tmp_path: Path) -> None:
    scene = dastar_rs.Scene.random_urban(obstacles=10, seed=7)
    flown = dastar_rs.fly(scene, START, GOAL)
    frame = dastar_rs.GeoFrame(*ORIGIN)
    plan_path, wpl_path = tmp_path / "flown.plan", tmp_path / "flown.waypoints"
    report = flown.export(plan_path, frame, end="land")
    flown.export(wpl_path, frame, end="land")
    plan = json.loads(plan_path.read_text())
    jsonschema.validate(plan, SCHEMA)
    assert plan["mission"]["items"][-1]["command"] == mavutil.mavlink.MAV_CMD_NAV_LAND
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(wpl_path)) == report["items"] + 1
    # The last waypoint is the goal, where the flown run's certified curve ends.
    coords = np.array(
        [[i["params"][4], i["params"][5]] for i in plan["mission"]["items"] if i["command"] == mavutil.mavlink.MAV_CMD_NAV_WAYPOINT]
    )
    x, y = TO_LOCAL.transform(coords[:, 1], coords[:, 0])
    np.testing.assert_allclose([x[-1], y[-1]], GOAL[:2], atol=0.01)
    raw_only = dastar_rs.fly(scene, START, GOAL, smooth=False)
    with pytest.raises(dastar_rs.InvalidInputError, match="smooth=False"):
        raw_only.export(tmp_path / "raw.plan", frame)


def test_the_geofence_holds_the_zones_active_during_the_window(tmp_path: Path, run) -> None:
    _, result = run
    frame = dastar_rs.GeoFrame(*ORIGIN)
    zone = {
        "identifier": "T",
        "restriction": "PROHIBITED",
        "applicability": {"startDateTime": "2026-06-01T10:00:00Z", "endDateTime": "2026-06-01T11:00:00Z"},
        "geometry": [{"uomDimensions": "M", "horizontalProjection": {"type": "Circle", "center": [8.5409, 47.3769], "radius": 5.0}}],
    }
    (tmp_path / "zones.json").write_text(json.dumps({"features": [zone]}))
    zones = dastar_rs.Zones.load(tmp_path / "zones.json")
    path = tmp_path / "route.plan"

    def circles(window) -> int:
        result.export(path, frame, zones=zones, window=window)
        return len(json.loads(path.read_text())["geoFence"]["circles"])

    assert circles(None) == 1
    assert circles(("2026-06-01T10:30:00Z", "2026-06-01T12:00:00Z")) == 1
    assert circles(("2026-06-01T11:00:01Z", "2026-06-01T12:00:00Z")) == 0
    # 2026-06-01T08:00:00Z to 09:00:00Z in seconds since the epoch.
    assert circles((1780300800, 1780304400)) == 0
    with pytest.raises(dastar_rs.DastarError, match="window"):
        circles(("2026-06-01T12:00:00Z", "2026-06-01T11:00:00Z"))
