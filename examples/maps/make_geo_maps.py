"""Writes the tiny mesh and footprint maps of examples/maps/ (run from anywhere):

    .venv/bin/python examples/maps/make_geo_maps.py

One campus, 60 m x 40 m with buildings up to 18 m, in every format the mesh and footprint
readers take: campus.obj, campus.stl (binary), campus.glb (+y up, as glTF is; one node per
building, placed by its node transform), campus_mesh.ply (binary, with faces), campus.geojson
(local metres) and campus_lonlat.geojson (WGS84 around lon 8.5417, lat 47.3769). Every file includes a 1 m thick
ground slab (a 60 m x 40 m footprint of height 1 m in the GeoJSON) so the map covers the whole
campus; plan above it (z >= 2 m).
"""

import json
from pathlib import Path

import numpy as np
import pyproj
import shapely.affinity
import shapely
import trimesh
from shapely.geometry import Polygon, box, mapping

HERE = Path(__file__).resolve().parent
ORIGIN_LONLAT = (8.5417, 47.3769)

# (footprint, height m): boxes, an L with a courtyard and a rotated tower.
BUILDINGS = [
    (box(8.0, 6.0, 18.0, 30.0), 12.0),
    (Polygon([(24, 4), (44, 4), (44, 14), (32, 14), (32, 24), (24, 24)], holes=[[(27, 7), (29, 7), (29, 11), (27, 11)]]), 9.0),
    (shapely.affinity.rotate(box(46.0, 22.0, 54.0, 30.0), 30.0), 18.0),
    (box(24.0, 30.0, 40.0, 36.0), 6.0),
]


def prism(footprint: Polygon, height: float) -> trimesh.Trimesh:
    return trimesh.creation.extrude_polygon(footprint, height)


def campus_parts() -> list[tuple[trimesh.Trimesh, np.ndarray]]:
    """(mesh in its own frame, its placement) per part; the ground is first."""
    ground = trimesh.creation.box(extents=(60.0, 40.0, 1.0))
    parts = [(ground, trimesh.transformations.translation_matrix([30.0, 20.0, 0.5]))]
    for footprint, height in BUILDINGS:
        # Each building around its own centroid, placed by a translation (a glTF node).
        c = footprint.centroid
        local = shapely.affinity.translate(footprint, -c.x, -c.y)
        parts.append((prism(local, height), trimesh.transformations.translation_matrix([c.x, c.y, 1.0])))
    return parts


def main() -> None:
    parts = campus_parts()
    placed = trimesh.util.concatenate([m.copy().apply_transform(t) for m, t in parts])
    placed.export(HERE / "campus.obj")
    placed.export(HERE / "campus.stl")
    (HERE / "campus_mesh.ply").write_bytes(trimesh.exchange.ply.export_ply(placed, encoding="binary"))
    scene = trimesh.Scene()
    for n, (mesh, transform) in enumerate(parts):
        scene.add_geometry(mesh, node_name=f"part{n}", geom_name=f"part{n}", transform=transform)
    # glTF is +y up: turn the z-up campus so that readers following the specification see it
    # standing (dastar turns +y up back to +z up).
    scene.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1.0, 0.0, 0.0]))
    scene.export(HERE / "campus.glb")

    def collection(transform: object) -> dict:
        # The ground as a 1 m slab, as in the meshes, so the map covers the whole campus.
        ground = shapely.transform(box(0.0, 0.0, 60.0, 40.0), transform) if transform else box(0.0, 0.0, 60.0, 40.0)
        features = [{"type": "Feature", "geometry": mapping(ground), "properties": {"name": "ground", "height": 1.0}}]
        for n, (footprint, height) in enumerate(BUILDINGS):
            props = {"name": f"building {n}"}
            if n == 1:
                props["building:levels"] = 3  # 3 x 3 m = 9 m
            else:
                props["height"] = height
            geometry = shapely.transform(footprint, transform) if transform else footprint
            features.append({"type": "Feature", "geometry": mapping(geometry), "properties": props})
        return {"type": "FeatureCollection", "features": features}

    (HERE / "campus.geojson").write_text(json.dumps(collection(None), indent=1) + "\n")
    lon0, lat0 = ORIGIN_LONLAT
    proj = pyproj.Proj(f"+proj=tmerc +lat_0={lat0} +lon_0={lon0} +k=1 +x_0=0 +y_0=0 +ellps=WGS84")

    def to_lonlat(xy: np.ndarray) -> np.ndarray:
        lon, lat = proj(xy[:, 0], xy[:, 1], inverse=True)
        return np.column_stack([lon, lat])

    (HERE / "campus_lonlat.geojson").write_text(json.dumps(collection(to_lonlat), indent=1) + "\n")


if __name__ == "__main__":
    main()
