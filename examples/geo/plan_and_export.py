"""Plans a flight across the example of examples/geo/ and exports it in all four mission formats:

    .venv/bin/python examples/geo/plan_and_export.py [OUT_DIR]

The buildings (footprints in lon/lat) are rasterised at 2 m in the local frame of the origin,
the DEM's ground is built in with the EU open category's 120 m ceiling and a 10 m floor away from
take-off and landing, and the zones that block during the flight's window are built in too: the
helipad, the works site (no authorisation is held) and the event, which is active at 10:30 UTC.
The park is a conditional zone: flying a metre inside costs as much as two outside.
The certified DA* route is written to OUT_DIR (default: examples/geo/out) as route.plan
(QGroundControl, AMSL altitudes for PX4, the blocking zones as geofences), route.waypoints
(QGC WPL 110), route.kml and route.geojson. The command line does the same:

    dastar plan --map examples/geo/buildings.geojson --origin-lonlat 8.54,47.376,400 \\
        --resolution 2 --bounds 0,0,0,400,300,150 --start 15,15,8 --goal 380,270,36 \\
        --dem examples/geo/dem.tif --max-agl 120 --min-agl 10 --zones examples/geo/zones.json \\
        --window 2026-06-01T10:30:00Z,2026-06-01T10:50:00Z --export route.plan --alt-frame amsl
"""

import sys
from pathlib import Path

import dastar_rs as ds
import numpy as np

HERE = Path(__file__).resolve().parent
ORIGIN = (8.5400, 47.3760, 400.0)
WINDOW = ("2026-06-01T10:30:00Z", "2026-06-01T10:50:00Z")
START_XY, GOAL_XY = (15.0, 15.0), (380.0, 270.0)
# Take off and land this far above the ground.
END_HEIGHT_M = 6.0


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    frame = ds.GeoFrame(*ORIGIN)
    dem = ds.Dem.load(HERE / "dem.tif")
    zones = ds.Zones.load(HERE / "zones.json")
    grid = ds.VoxelGrid.load(
        HERE / "buildings.geojson",
        resolution=2.0,
        origin_lonlat=ORIGIN[:2],
        origin=(0.0, 0.0, 0.0),
        shape=(200, 150, 75),
    )
    ends_xy = np.array([START_XY, GOAL_XY])
    ground = dem.ground_z(frame, ends_xy)
    start, goal = ((*xy, z + END_HEIGHT_M) for xy, z in zip(ends_xy, ground))
    grid, terrain = ds.add_terrain(
        grid, dem, frame, max_agl=120.0, min_agl=10.0, exempt=ends_xy
    )
    grid, blocked = ds.add_zones(grid, zones, frame, window=WINDOW, dem=dem)
    print(
        f"terrain: ground {terrain['ground_min']:.1f}..{terrain['ground_max']:.1f} m local"
    )
    print(
        f"zones: blocking {', '.join(blocked['blocking'])}; {blocked['not_blocking']} not blocking;"
        f" conditional {', '.join(blocked['conditional_zones'])}"
    )
    result = ds.Pipeline(grid, conditional=blocked["conditional"]).run(start, goal)
    print(
        f"route: {result.curve.length():.0f} m, {result.trajectory.duration_s:.0f} s, {result.form}"
    )
    for name in ("route.plan", "route.waypoints", "route.kml", "route.geojson"):
        report = result.export(
            out / name, frame, dem=dem, alt_frame="amsl", zones=zones, window=WINDOW
        )
        print(
            f"wrote {out / name}: {report['items']} items, largest deviation {report['max_deviation']:.2f} m"
        )


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "out")
