"""Mission export checked against MAVSDK's QGroundControl plan import
(`mission_raw.import_qgroundcontrol_mission`): MAVSDK reads the exported .plan back into the same
MAVLink mission items and geofence items.

MAVSDK's plugins need a connected system. A script connects MAVSDK as a ground station to a second
MAVSDK instance that presents itself as an autopilot over UDP, inside a network namespace of the
test's own that holds only loopback: no vehicle or simulator runs, and the import itself never
talks to the vehicle."""

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import pytest
from netns import in_namespace, loopback_namespace

import dastar_rs

pytest.importorskip("mavsdk")

ORIGIN = (8.541, 47.377, 410.0)
START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)

# Imports the .plan given as argv[1] and prints the mission and geofence items as JSON.
IMPORT = textwrap.dedent(
    """
    import json, socket, sys
    from mavsdk.component_type import ComponentType
    from mavsdk.mavsdk import Configuration, Mavsdk
    from mavsdk.plugins.mission_raw.mission_raw import MissionRaw

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    autopilot = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
    gcs = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    assert int(autopilot.add_any_connection(f"udpout://127.0.0.1:{port}")) == 0
    assert int(gcs.add_any_connection(f"udpin://127.0.0.1:{port}")) == 0
    system = gcs.first_autopilot(10.0)
    assert system is not None, "MAVSDK found no autopilot on loopback UDP"
    plugin = MissionRaw(system)
    imported = plugin.import_qgroundcontrol_mission(sys.argv[1])
    fields = ("seq", "command", "frame", "param1", "param2", "param3", "param4", "x", "y", "z")
    rows = lambda items: [{f: getattr(i, f) for f in fields} for i in items]
    print(json.dumps({"mission": rows(imported.mission_items), "fence": rows(imported.geofence_items)}))
    plugin.destroy()
    gcs.destroy()
    autopilot.destroy()
    """
)


def import_with_mavsdk(path: Path) -> SimpleNamespace:
    """MAVSDK's import of the .plan at `path`, run in a loopback-only namespace."""
    with loopback_namespace("mavsdk") as ns:
        done = subprocess.run(in_namespace(ns, sys.executable, "-c", IMPORT, str(path)), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    items = json.loads(done.stdout.strip().splitlines()[-1])
    return SimpleNamespace(
        mission_items=[SimpleNamespace(**i) for i in items["mission"]],
        geofence_items=[SimpleNamespace(**i) for i in items["fence"]],
    )


def test_mavsdk_imports_the_plan_with_the_same_items(tmp_path: Path) -> None:
    scene = dastar_rs.Scene.random_urban(obstacles=10, seed=7)
    result = dastar_rs.plan_path(scene, START, GOAL)
    zone = {
        "identifier": "P",
        "restriction": "PROHIBITED",
        "geometry": [
            {
                "uomDimensions": "M",
                "horizontalProjection": {
                    "type": "Polygon",
                    "coordinates": [[[8.5411, 47.3771], [8.5413, 47.3771], [8.5413, 47.3773], [8.5411, 47.3771]]],
                },
            },
            {"uomDimensions": "M", "horizontalProjection": {"type": "Circle", "center": [8.5409, 47.3769], "radius": 12.5}},
        ],
    }
    (tmp_path / "zones.json").write_text(json.dumps({"features": [zone]}))
    path = tmp_path / "route.plan"
    report = result.export(path, dastar_rs.GeoFrame(*ORIGIN), alt_frame="amsl", zones=dastar_rs.Zones.load(tmp_path / "zones.json"))
    plan = json.loads(path.read_text())
    imported = import_with_mavsdk(path)
    items = plan["mission"]["items"]
    assert len(imported.mission_items) == len(items) == report["items"]
    for seq, (got, want) in enumerate(zip(imported.mission_items, items)):
        assert (got.seq, got.command, got.frame) == (seq, want["command"], want["frame"])
        params = [got.param1, got.param2, got.param3, got.param4]
        for g, w in zip(params, want["params"][:4]):
            assert math.isnan(g) if w is None else g == pytest.approx(w, rel=1e-6, abs=1e-6)
        lat, lon, alt = want["params"][4:]
        # MISSION_ITEM_INT: degrees × 10⁷, rounded.
        assert (got.x, got.y) == (round((lat or 0.0) * 1e7), round((lon or 0.0) * 1e7))
        assert got.z == pytest.approx(alt or 0.0, abs=1e-4)
    # The exclusion fence: one item per polygon vertex and one per circle.
    fence = plan["geoFence"]
    vertices = sum(len(p["polygon"]) for p in fence["polygons"])
    assert (vertices, len(fence["circles"])) == (3, 1)
    commands = [g.command for g in imported.geofence_items]
    # MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION and MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION.
    assert sorted(commands) == [5002] * vertices + [5004]
    circle = next(g for g in imported.geofence_items if g.command == 5004)
    assert circle.param1 == pytest.approx(12.5)
    assert (circle.x, circle.y) == (round(47.3769 * 1e7), round(8.5409 * 1e7))
