"""Geographical zones built into a grid, checked with shapely against the zones' own geometry
in the frame's transverse Mercator as pyproj computes it: every blocked cell's square meets the
zone and every square that meets it is blocked; a circle zone agrees with shapely's buffer and
lies between the zones of its inscribed and circumscribed polygons; a planned curve stays out."""

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyproj
import pytest
import shapely
from shapely.geometry import Point, Polygon

import dastar_rs

ORIGIN = (8.541, 47.377, 410.0)  # lon, lat, alt (AMSL)
TMERC = f"+proj=tmerc +lat_0={ORIGIN[1]} +lon_0={ORIGIN[0]} +k=1 +x_0=0 +y_0=0 +ellps=WGS84"
TO_LOCAL = pyproj.Transformer.from_crs("EPSG:4326", TMERC, always_xy=True)
TO_LONLAT = pyproj.Transformer.from_crs(TMERC, "EPSG:4326", always_xy=True)
FRAME = dastar_rs.GeoFrame(*ORIGIN)
TOL_M = 1e-3  # pyproj and dastar's projection agree far closer than this within 1 km


def lonlat(xy: list[tuple[float, float]]) -> list[list[float]]:
    lon, lat = TO_LONLAT.transform(*np.array(xy, dtype=float).T)
    return [[float(a), float(b)] for a, b in zip(lon, lat)]


def local_polygon(rings: list[list[list[float]]], step_deg: float = 1e-6) -> Polygon:
    """The polygon in local metres, its edges straight in lon/lat (GeoJSON), sampled finely."""
    out = []
    for ring in rings:
        pts = []
        for a, b in zip(ring[:-1], ring[1:]):
            n = max(1, int(np.ceil(max(abs(b[0] - a[0]), abs(b[1] - a[1])) / step_deg)))
            t = np.arange(n) / n
            pts.append(np.c_[a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        p = np.vstack(pts)
        x, y = TO_LOCAL.transform(p[:, 0], p[:, 1])
        out.append(np.c_[x, y])
    return Polygon(out[0], out[1:])


def volume(projection: dict[str, Any], lower: float = 0.0, upper: float = 2000.0) -> dict[str, Any]:
    return {
        "uomDimensions": "M",
        "lowerLimit": lower,
        "lowerVerticalReference": "AMSL",
        "upperLimit": upper,
        "upperVerticalReference": "AMSL",
        "horizontalProjection": projection,
    }


def write_zones(path: Path, features: list[dict[str, Any]]) -> dastar_rs.Zones:
    path.write_text(json.dumps({"features": features}))
    return dastar_rs.Zones.load(path)


def prohibited(identifier: str, projection: dict[str, Any], **kw: Any) -> dict[str, Any]:
    return {"identifier": identifier, "restriction": "PROHIBITED", "geometry": [volume(projection, **kw)]}


def grid(n: int, res: float, nz: int = 2, z0: float = 0.0) -> dastar_rs.VoxelGrid:
    half = n * res / 2
    return dastar_rs.VoxelGrid(np.zeros((n, n, nz), dtype=bool), resolution=res, origin=(-half, -half, z0))


def cell_boxes(g: dastar_rs.VoxelGrid, shrink: float) -> np.ndarray:
    nx, ny, _ = g.shape
    r, (ox, oy, _) = g.resolution, g.origin
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    x0, y0 = ox + i * r, oy + j * r
    return shapely.box(x0 + shrink, y0 + shrink, x0 + r - shrink, y0 + r - shrink)


def meets(squares: np.ndarray, zone: Any) -> np.ndarray:
    """Which squares intersect the zone: shapely's predicate, on the squares its tree's boxes keep."""
    hits = np.zeros(squares.shape, dtype=bool)
    hits.flat[shapely.STRtree(squares.ravel()).query(zone, predicate="intersects")] = True
    return hits


def test_polygon_cells_are_exactly_those_meeting_the_zone(tmp_path: Path) -> None:
    # A concave polygon with a hole, one of its edges 3 km long crossing the grid: its image is
    # curved, so the straight chord between its projected ends would be wrong.
    outer = lonlat([(-1500, -40), (1500, -10), (60, 90), (-5, 20), (-80, 95), (-1500, -40)])
    hole = lonlat([(-20, -15), (20, -15), (0, 12), (-20, -15)])
    zones = write_zones(tmp_path / "z.json", [prohibited("Z", {"type": "Polygon", "coordinates": [outer, hole]})])
    g, report = dastar_rs.add_zones(grid(200, 1.0), zones, FRAME)
    assert report["blocking"] == ["Z"]
    zone = local_polygon([outer, hole])
    assert zone.is_valid
    blocked = g.occupancy[:, :, 0]
    assert np.array_equal(blocked, g.occupancy[:, :, 1])
    touching = meets(cell_boxes(g, -TOL_M), zone)
    meeting = meets(cell_boxes(g, TOL_M), zone)
    assert not np.any(blocked & ~touching), "a blocked cell's square does not meet the zone"
    assert not np.any(meeting & ~blocked), "a square that meets the zone is free"
    assert 2000 < blocked.sum() < 40000 - 2000


@pytest.mark.parametrize("radius", [7.3, 41.0])
def test_circle_agrees_with_shapely_and_its_polygons(tmp_path: Path, radius: float) -> None:
    centre = lonlat([(3.21, -4.7)])[0]
    cx, cy = TO_LOCAL.transform(*centre)
    n = 512

    def ring(r: float) -> list[list[float]]:
        a = np.linspace(0.0, 2 * np.pi, n + 1)
        return lonlat(list(zip(cx + r * np.cos(a), cy + r * np.sin(a))))

    circumscribed = radius / np.cos(np.pi / n) * 1.0001
    shapes = {
        "circle": {"type": "Circle", "center": centre, "radius": radius},
        "inscribed": {"type": "Polygon", "coordinates": [ring(radius * 0.9999)]},
        "circumscribed": {"type": "Polygon", "coordinates": [ring(circumscribed)]},
    }
    base = grid(400, 0.25)
    layers = {
        name: dastar_rs.add_zones(base, write_zones(tmp_path / f"{name}.json", [prohibited(name, shape)]), FRAME)[0].occupancy[:, :, 0]
        for name, shape in shapes.items()
    }
    circle = layers["circle"]
    assert not np.any(layers["inscribed"] & ~circle) and not np.any(circle & ~layers["circumscribed"])
    disc_in = Point(cx, cy).buffer(radius * (1 - 1e-5), quad_segs=1024)
    disc_out = Point(cx, cy).buffer(radius * (1 + 1e-5) + TOL_M, quad_segs=1024)
    assert not np.any(meets(cell_boxes(base, TOL_M), disc_in) & ~circle), "a cell inside is free"
    assert not np.any(circle & ~meets(cell_boxes(base, -TOL_M), disc_out)), "a cell outside is blocked"
    assert circle.sum() > np.pi * (radius / 0.25) ** 2


def test_height_limits_authorisations_and_windows(tmp_path: Path) -> None:
    square = lonlat([(-10, -10), (10, -10), (10, 10), (-10, 10), (-10, -10)])
    features = [
        prohibited("P", {"type": "Polygon", "coordinates": [square]}, lower=415.0, upper=425.0),
        {
            "identifier": "A",
            "restriction": "REQ_AUTHORISATION",
            "geometry": [volume({"type": "Circle", "center": lonlat([(30, 0)])[0], "radius": 5})],
            "applicability": [{"startDateTime": "2026-06-01T08:00:00Z", "endDateTime": "2026-06-01T10:00:00+02:00"}],
        },
        {
            "identifier": "C",
            "restriction": "CONDITIONAL",
            "geometry": [volume({"type": "Circle", "center": lonlat([(-30, 0)])[0], "radius": 5})],
        },
    ]
    zones = write_zones(tmp_path / "z.json", features)
    assert zones.identifiers == ["P", "A", "C"]
    assert zones.restrictions == ["PROHIBITED", "REQ_AUTHORISATION", "CONDITIONAL"]
    assert len(zones) == 3 and "Zones(" in repr(zones)
    g0 = grid(100, 2.0, nz=20)
    g, report = dastar_rs.add_zones(g0, zones, FRAME)
    assert report["blocking"] == ["P", "A"] and report["not_blocking"] == 1
    # Local z 5–15 m (AMSL 415–425 over a 410 m origin), 2 m layers from z = 0: layers 2–7.
    assert [k for k in range(20) if g.occupancy[50, 50, k]] == list(range(2, 8))
    a_cell = g0.world_to_cell((30.0, 0.0, 1.0))
    c_cell = g0.world_to_cell((-30.0, 0.0, 1.0))
    assert g.occupancy[a_cell] and not g.occupancy[c_cell]
    assert not dastar_rs.add_zones(g0, zones, FRAME, authorised=["A"])[0].occupancy[a_cell]
    # The window 08:00–08:00 UTC: a flight after it, or before, is not affected.
    assert not dastar_rs.add_zones(g0, zones, FRAME, window=("2026-06-01T09:00:00Z", "2026-06-01T12:00:00Z"))[0].occupancy[a_cell]
    assert dastar_rs.add_zones(g0, zones, FRAME, window=("2026-06-01T07:00:00Z", "2026-06-01T08:00:00Z"))[0].occupancy[a_cell]
    start = 1_780_300_800.0  # 2026-06-01T08:00:00Z
    assert dastar_rs.add_zones(g0, zones, FRAME, window=(start - 60.0, start + 60.0))[0].occupancy[a_cell]
    with pytest.raises(dastar_rs.InvalidInputError, match="time"):
        dastar_rs.add_zones(g0, zones, FRAME, window=("noon", start))


def test_bad_files_and_agl_without_a_dem(tmp_path: Path) -> None:
    square = lonlat([(-10, -10), (10, -10), (10, 10), (-10, -10)])
    agl = volume({"type": "Polygon", "coordinates": [square]}) | {"upperVerticalReference": "AGL"}
    zones = write_zones(tmp_path / "agl.json", [{"identifier": "G", "restriction": "PROHIBITED", "geometry": [agl]}])
    with pytest.raises(dastar_rs.InvalidInputError, match="AGL"):
        dastar_rs.add_zones(grid(10, 1.0), zones, FRAME)
    bad = prohibited("B", {"type": "Circle", "center": [8.5, 47.3], "radius": "far"})
    (tmp_path / "bad.json").write_text(json.dumps({"features": [bad, bad]}))
    with pytest.raises(dastar_rs.MapFormatError, match=r"feature 0: geometry\[0\]\.horizontalProjection\.radius"):
        dastar_rs.Zones.load(tmp_path / "bad.json")


def test_geojson_zones_and_agl_over_a_dem(tmp_path: Path) -> None:
    square = lonlat([(-10, -10), (10, -10), (10, 10), (-10, 10), (-10, -10)])
    (tmp_path / "z.geojson").write_text(
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "properties": {"name": "yard", "lower_m": 415.0, "upper_m": 425.0},
                        "geometry": {"type": "Polygon", "coordinates": [square]},
                    }
                ],
            }
        )
    )
    zones = dastar_rs.Zones.load(tmp_path / "z.geojson")
    assert zones.identifiers == ["yard"]
    g = dastar_rs.add_zones(grid(100, 2.0, nz=20), zones, FRAME)[0]
    assert [k for k in range(20) if g.occupancy[50, 50, k]] == list(range(2, 8))


def test_planned_curve_never_enters_a_prohibited_zone(tmp_path: Path) -> None:
    # A wall-like zone across the direct line, open at the north end.
    wall_xy = [(-3, -30), (3, -30), (6, 12), (0, 14), (-3, -30)]
    wall = lonlat(wall_xy)
    zones = write_zones(tmp_path / "z.json", [prohibited("W", {"type": "Polygon", "coordinates": [wall]})])
    g0 = grid(60, 1.0, nz=6)
    g, report = dastar_rs.add_zones(g0, zones, FRAME)
    assert report["cells"] > 0
    res = dastar_rs.plan_path(g, (-20.0, 0.0, 2.5), (20.0, 0.0, 2.5), uav_radius_m=0.5)
    zone = local_polygon([wall])
    pts = res.curve.sample_by_arc_length(20000)
    d = shapely.distance(shapely.points(pts[:, 0], pts[:, 1]), zone)
    assert d.min() >= 0.5 - 1e-6, f"the curve comes within {d.min()} m of the zone"
    # The direct line would have crossed it.
    assert shapely.intersects(shapely.LineString([(-20, 0), (20, 0)]), zone)


def conditional(identifier: str, projection: dict[str, Any]) -> dict[str, Any]:
    return {"identifier": identifier, "restriction": "CONDITIONAL", "geometry": [volume(projection)]}


SQUARE = [(-8, -8), (8, -8), (8, 8), (-8, 8), (-8, -8)]


def conditional_route(tmp_path: Path, weight: float, start: tuple[float, float, float]) -> tuple[Any, list[tuple[float, float]]]:
    """A route across a conditional square of 16 m around the origin, from ``start`` to
    (25, 0.5, 2.5), exported as a .plan: the pipeline's result and the exported (x, y) points
    (the takeoff, then the waypoints), back in local metres through pyproj."""
    zones = write_zones(tmp_path / "c.json", [conditional("C", {"type": "Polygon", "coordinates": [lonlat(SQUARE)]})])
    g, report = dastar_rs.add_zones(grid(60, 1.0, nz=6), zones, FRAME)
    assert report["blocking"] == [] and report["cells"] == 0, "a conditional zone never blocks"
    assert report["conditional_zones"] == ["C"]
    pipeline = dastar_rs.Pipeline(g, conditional=report["conditional"], conditional_weight=weight)
    result = pipeline.run(start, (25.0, 0.5, 2.5))
    out = tmp_path / f"route-{weight}.plan"
    result.export(out, FRAME)
    items = json.loads(out.read_text())["mission"]["items"]
    lat_lon = [(i["params"][4], i["params"][5]) for i in items if i["command"] in (22, 16)]
    x, y = TO_LOCAL.transform([p[1] for p in lat_lon], [p[0] for p in lat_lon])
    return result, list(zip(x, y))


def test_conditional_cells_are_those_meeting_the_zone(tmp_path: Path) -> None:
    zones = write_zones(tmp_path / "c.json", [conditional("C", {"type": "Polygon", "coordinates": [lonlat(SQUARE)]})])
    _, report = dastar_rs.add_zones(grid(60, 1.0, nz=2), zones, FRAME)
    layer = report["conditional"]
    zone = local_polygon([lonlat(SQUARE)])
    cells = layer.occupancy[:, :, 0]
    assert np.array_equal(cells, layer.occupancy[:, :, 1])
    assert not np.any(cells & ~meets(cell_boxes(layer, -TOL_M), zone))
    assert not np.any(meets(cell_boxes(layer, TOL_M), zone) & ~cells)


def test_a_heavy_conditional_weight_keeps_the_exported_legs_out(tmp_path: Path) -> None:
    zone = local_polygon([lonlat(SQUARE)])
    around, legs = conditional_route(tmp_path, 20.0, (-25.0, 0.5, 2.5))
    assert not shapely.intersects(shapely.LineString(legs), zone), legs
    pts = around.curve.sample_by_arc_length(5000)
    assert shapely.distance(shapely.points(pts[:, 0], pts[:, 1]), zone).min() > 0.0
    # With no weight the route flies straight through, and the cost is the length.
    straight, legs = conditional_route(tmp_path, 0.0, (-25.0, 0.5, 2.5))
    assert shapely.intersects(shapely.LineString(legs), zone)
    assert straight.curve.length() < around.curve.length()


@pytest.mark.parametrize("smooth", [True, False])
def test_fly_costs_conditional_zones(tmp_path: Path, smooth: bool) -> None:
    zones = write_zones(tmp_path / "c.json", [conditional("C", {"type": "Polygon", "coordinates": [lonlat(SQUARE)]})])
    g, report = dastar_rs.add_zones(grid(60, 1.0, nz=6), zones, FRAME)
    zone = local_polygon([lonlat(SQUARE)])
    start, goal = (-25.0, 0.5, 2.5), (25.0, 0.5, 2.5)

    def flown(weight: float) -> np.ndarray:
        run = dastar_rs.fly(g, start, goal, smooth=smooth, conditional=report["conditional"], conditional_weight=weight)
        assert run.flight.outcome == "reached"
        return run.raw.points

    # The raw search path's nodes, the UAV radius (0.5 m) and a cell's diagonal clear of the zone.
    around = flown(20.0)
    assert shapely.distance(shapely.points(around[:, 0], around[:, 1]), zone).min() > 0.5
    straight = flown(0.0)
    assert shapely.intersects(shapely.LineString(straight[:, :2]), zone)


def test_a_start_inside_a_conditional_zone_plans(tmp_path: Path) -> None:
    result, legs = conditional_route(tmp_path, 20.0, (0.5, 0.5, 2.5))
    assert np.hypot(legs[0][0] - 0.5, legs[0][1] - 0.5) < 0.1
    assert result.curve.length() > 24.0


def test_bad_conditional_weights_raise(tmp_path: Path) -> None:
    g = grid(20, 1.0)
    for w in (-1.0, float("nan")):
        with pytest.raises(dastar_rs.InvalidInputError, match="penalty_weight"):
            dastar_rs.Pipeline(g, conditional=g, conditional_weight=w)
    with pytest.raises(dastar_rs.InvalidInputError, match="penalty"):
        dastar_rs.Pipeline(g, conditional=grid(10, 1.0))
