"""Writes the small geo example of examples/geo/ (run from anywhere):

    .venv/bin/python examples/geo/make_data.py

One place, 400 m x 300 m east and north of the origin lon 8.5400, lat 47.3760 (400 m AMSL),
in the formats a flight over real geography starts from, each written by its reference
library:

- dem.tif: a single-band float32 GeoTIFF in UTM zone 32N (EPSG:32632), 10 m pixels, written by
  rasterio: a gentle valley 400 m AMSL at its foot, a hill rising to 428 m in the north-east;
- buildings.geojson: building footprints in WGS84 lon/lat with a `height` in metres above the
  origin's altitude, built with shapely (boxes, an L and a rotated tower) and projected with
  pyproj's transverse Mercator about the origin, the projection dastar's frame uses;
- zones.json: ED-269 geographical zones: a prohibited circle, a zone that needs authorisation
  EX-AUTH, a prohibited zone active only on 2026-06-01 from 10:00 to 11:00 UTC, and a
  conditional zone.
"""

import json
from pathlib import Path

import numpy as np
import pyproj
import rasterio
import shapely
import shapely.affinity
from rasterio.transform import from_origin
from shapely.geometry import Point, Polygon, box, mapping

HERE = Path(__file__).resolve().parent
LON0, LAT0, ALT0 = 8.5400, 47.3760, 400.0
TMERC = f"+proj=tmerc +lat_0={LAT0} +lon_0={LON0} +k=1 +x_0=0 +y_0=0 +ellps=WGS84"
TO_LONLAT = pyproj.Transformer.from_crs(TMERC, "EPSG:4326", always_xy=True)
TO_UTM = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)

# (footprint in local metres, height above the origin's altitude in metres).
BUILDINGS = [
    (box(60.0, 40.0, 110.0, 90.0), 35.0),
    (
        Polygon([(150, 20), (230, 20), (230, 50), (180, 50), (180, 110), (150, 110)]),
        28.0,
    ),
    (shapely.affinity.rotate(box(260.0, 150.0, 300.0, 190.0), 25.0), 48.0),
    (box(90.0, 170.0, 160.0, 200.0), 30.0),
    (box(300.0, 40.0, 340.0, 120.0), 26.0),
]


def to_lonlat(geometry: shapely.Geometry) -> shapely.Geometry:
    return shapely.transform(
        geometry, lambda xy: np.column_stack(TO_LONLAT.transform(xy[:, 0], xy[:, 1]))
    )


def ring_lonlat(geometry: Polygon) -> list[list[float]]:
    return [[round(x, 8), round(y, 8)] for x, y in to_lonlat(geometry).exterior.coords]


def write_dem() -> None:
    # Cover the local rectangle (-50..450, -50..350) m with room: its corners in UTM 32N.
    corners = [
        TO_LONLAT.transform(x, y) for x in (-80.0, 480.0) for y in (-80.0, 380.0)
    ]
    e, n = TO_UTM.transform([c[0] for c in corners], [c[1] for c in corners])
    pixel = 10.0
    west, north = np.floor(min(e) / pixel) * pixel, np.ceil(max(n) / pixel) * pixel
    width, height = (
        int(np.ceil((max(e) - west) / pixel)),
        int(np.ceil((north - min(n)) / pixel)),
    )
    # Pixel centres, in local metres of the origin's frame, give the surface.
    cols, rows = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    lon, lat = pyproj.Transformer.from_crs(
        "EPSG:32632", "EPSG:4326", always_xy=True
    ).transform(west + cols * pixel, north - rows * pixel)
    x, y = pyproj.Transformer.from_crs("EPSG:4326", TMERC, always_xy=True).transform(
        lon, lat
    )
    hill = 22.0 * np.exp(-((x - 380.0) ** 2 + (y - 300.0) ** 2) / (2 * 110.0**2))
    heights = (
        ALT0 + 0.012 * np.clip(x, 0, None) + 0.008 * np.clip(y, 0, None) + hill
    ).astype(np.float32)
    profile = {
        "driver": "GTiff",
        "width": width,
        "height": height,
        "count": 1,
        "dtype": "float32",
        "crs": "EPSG:32632",
        "transform": from_origin(west, north, pixel, pixel),
        "nodata": -9999.0,
        "compress": "deflate",
    }
    with rasterio.open(HERE / "dem.tif", "w", **profile) as dst:
        dst.write(heights, 1)


def write_buildings() -> None:
    features = []
    for n, (footprint, height) in enumerate(BUILDINGS):
        features.append(
            {
                "type": "Feature",
                "geometry": mapping(to_lonlat(footprint)),
                "properties": {"name": f"building {n}", "height": height},
            }
        )
    text = json.dumps({"type": "FeatureCollection", "features": features}, indent=1)
    (HERE / "buildings.geojson").write_text(text + "\n")


def zone(
    identifier: str,
    restriction: str,
    projection: dict,
    lower: float,
    upper: float,
    reference: str,
    **extra,
) -> dict:
    volume = {
        "uomDimensions": "M",
        "lowerLimit": lower,
        "lowerVerticalReference": reference,
        "upperLimit": upper,
        "upperVerticalReference": reference,
        "horizontalProjection": projection,
    }
    return {
        "identifier": identifier,
        "country": "CHE",
        "name": identifier,
        "restriction": restriction,
        "geometry": [volume],
        **extra,
    }


def write_zones() -> None:
    helipad = Point(210.0, 150.0)
    lon, lat = TO_LONLAT.transform(helipad.x, helipad.y)
    features = [
        # A helipad's no-fly circle, from the ground to 150 m above it.
        zone(
            "EX-HELIPAD",
            "PROHIBITED",
            {
                "type": "Circle",
                "center": [round(lon, 8), round(lat, 8)],
                "radius": 25.0,
            },
            0,
            150,
            "AGL",
        ),
        # A works site that the operator may hold an authorisation for.
        zone(
            "EX-AUTH",
            "REQ_AUTHORISATION",
            {
                "type": "Polygon",
                "coordinates": [ring_lonlat(box(100.0, 100.0, 160.0, 130.0))],
            },
            0,
            1000,
            "AMSL",
        ),
        # An event: prohibited for one hour only.
        zone(
            "EX-EVENT",
            "PROHIBITED",
            {
                "type": "Polygon",
                "coordinates": [ring_lonlat(box(300.0, 220.0, 355.0, 290.0))],
            },
            0,
            1000,
            "AMSL",
            applicability=[
                {
                    "startDateTime": "2026-06-01T10:00:00Z",
                    "endDateTime": "2026-06-01T11:00:00Z",
                }
            ],
        ),
        # A park where flight is allowed under conditions.
        zone(
            "EX-PARK",
            "CONDITIONAL",
            {
                "type": "Polygon",
                "coordinates": [ring_lonlat(box(20.0, 120.0, 80.0, 260.0))],
            },
            0,
            1000,
            "AMSL",
        ),
    ]
    text = json.dumps({"title": "dastar example zones", "features": features}, indent=1)
    (HERE / "zones.json").write_text(text + "\n")


def main() -> None:
    write_dem()
    write_buildings()
    write_zones()


if __name__ == "__main__":
    main()
