"""Meshes: VoxelGrid.from_mesh and the OBJ/STL/glTF/PLY readers, checked against trimesh.

trimesh builds the primitives and writes the files; its surface samples must all fall in
occupied cells, no occupied cell may be farther than half a cell diagonal from the mesh
(`trimesh.proximity`), and away from the surface the solid fill must agree with
`trimesh.Trimesh.contains` at cell centres.
"""

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

import dastar_rs
from dastar_rs import VoxelGrid


def rotated_box() -> trimesh.Trimesh:
    box = trimesh.creation.box(extents=(2.3, 1.1, 1.7))
    rot = trimesh.transformations.rotation_matrix(0.7, [1.0, 2.0, 0.5])
    box.apply_transform(rot)
    box.apply_translation([0.31, -0.2, 0.45])
    return box


PRIMITIVES = {
    "box": lambda: trimesh.creation.box(extents=(2.0, 3.0, 1.5)),
    "icosphere": lambda: trimesh.creation.icosphere(subdivisions=2, radius=1.3),
    "rotated_box": rotated_box,
}


def cell_centres(grid: VoxelGrid, mask: np.ndarray) -> np.ndarray:
    idx = np.argwhere(mask)
    return np.asarray(grid.origin) + (idx + 0.5) * grid.resolution


def cells_of(grid: VoxelGrid, points: np.ndarray) -> np.ndarray:
    """The cell of each point; a point on the grid's max face goes to the last cell."""
    idx = np.floor((points - np.asarray(grid.origin)) / grid.resolution).astype(np.int64)
    return np.minimum(np.maximum(idx, 0), np.asarray(grid.shape) - 1)


def check_against_trimesh(grid: VoxelGrid, mesh: trimesh.Trimesh, solid: bool) -> None:
    occ = grid.occupancy
    res = grid.resolution
    half_diagonal = res * math.sqrt(3) / 2
    # Every surface point lies in an occupied cell.
    samples, _ = trimesh.sample.sample_surface(mesh, 4000, seed=3)
    samples = np.vstack([samples, mesh.vertices])
    idx = cells_of(grid, samples)
    assert occ[idx[:, 0], idx[:, 1], idx[:, 2]].all(), "a surface point lies in a free cell"
    centres = cell_centres(grid, occ)
    _, dist, _ = trimesh.proximity.closest_point(mesh, centres)
    if solid:
        # Occupied cells are near the surface or inside it.
        inside = mesh.contains(centres)
        far_outside = (dist > half_diagonal + 1e-6) & ~inside
        assert not far_outside.any(), f"{far_outside.sum()} occupied cells outside, off the surface"
        # Every cell centre inside the mesh and clear of the surface is occupied; every one
        # outside and clear of it is free.
        all_cells = np.ones(occ.shape, dtype=bool)
        every = cell_centres(grid, all_cells)
        _, d_all, _ = trimesh.proximity.closest_point(mesh, every)
        clear = d_all > half_diagonal + 1e-6
        inside_all = mesh.contains(every[clear])
        flat_occ = occ[all_cells][clear]
        assert (flat_occ == inside_all).all(), f"{(flat_occ != inside_all).sum()} cells clear of the surface disagree with contains"
        assert inside_all.any()
    else:
        assert (dist <= half_diagonal + 1e-6).all(), f"max distance {dist.max()} > {half_diagonal}"


@pytest.mark.parametrize("name", sorted(PRIMITIVES))
@pytest.mark.parametrize("fill", ["surface", "solid", "auto"])
def test_from_mesh_matches_trimesh(name: str, fill: str) -> None:
    mesh = PRIMITIVES[name]()
    assert mesh.is_watertight
    grid = VoxelGrid.from_mesh(mesh.vertices, mesh.faces, 0.3, fill=fill)
    assert np.allclose(grid.origin, mesh.bounds[0])
    check_against_trimesh(grid, mesh, solid=fill != "surface")


def test_auto_leaves_an_open_mesh_hollow() -> None:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.3)
    open_mesh = trimesh.Trimesh(mesh.vertices, mesh.faces[:-4], process=False)
    auto = VoxelGrid.from_mesh(open_mesh.vertices, open_mesh.faces, 0.2)
    surface = VoxelGrid.from_mesh(open_mesh.vertices, open_mesh.faces, 0.2, fill="surface")
    solid = VoxelGrid.from_mesh(mesh.vertices, mesh.faces, 0.2)
    assert auto == surface
    assert solid.occupied_count > surface.occupied_count


def test_caller_bounds() -> None:
    mesh = trimesh.creation.box(extents=(2.0, 2.0, 2.0))
    grid = VoxelGrid.from_mesh(mesh.vertices, mesh.faces, 0.5, origin=(-3, -3, -3), shape=(12, 12, 12))
    assert grid.shape == (12, 12, 12) and grid.origin == (-3.0, -3.0, -3.0)
    occ = grid.occupancy
    # The cube [-1, 1]^3 covers cells 4..7 (closed cubes touching x = -1 include cell 3).
    assert occ[4:8, 4:8, 4:8].all()
    assert not occ[:3].any() and not occ[9:].any()
    check_against_trimesh(grid, mesh, solid=True)


def write_big_endian_ply(path: Path, mesh: trimesh.Trimesh) -> None:
    header = (
        "ply\nformat binary_big_endian 1.0\ncomment written by the dastar tests\n"
        f"element vertex {len(mesh.vertices)}\nproperty double x\nproperty double y\n"
        "property double z\nproperty uchar red\n"
        f"element face {len(mesh.faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    vert = np.zeros(len(mesh.vertices), dtype=[("x", ">f8"), ("y", ">f8"), ("z", ">f8"), ("r", "u1")])
    vert["x"], vert["y"], vert["z"] = mesh.vertices.T
    face = np.zeros(len(mesh.faces), dtype=[("n", "u1"), ("v", ">i4", (3,))])
    face["n"] = 3
    face["v"] = mesh.faces
    path.write_bytes(header.encode() + vert.tobytes() + face.tobytes())


def export(mesh: trimesh.Trimesh, path: Path, kind: str) -> None:
    if kind == "stl-ascii":
        path.write_text(trimesh.exchange.stl.export_stl_ascii(mesh))
    elif kind == "ply-ascii":
        path.write_bytes(trimesh.exchange.ply.export_ply(mesh, encoding="ascii"))
    elif kind == "ply-big":
        write_big_endian_ply(path, mesh)
    else:
        mesh.export(path)


FILES = {
    "obj": "m.obj",
    "stl": "m.stl",
    "stl-ascii": "m.stl",
    "glb": "m.glb",
    "ply": "m.ply",
    "ply-ascii": "m.ply",
    "ply-big": "m.ply",
}


# glTF is +y up (its specification, section 3.4); the grid is +z up: a quarter turn about x.
Y_UP_TO_Z_UP = trimesh.transformations.rotation_matrix(np.pi / 2, [1.0, 0.0, 0.0])


@pytest.mark.parametrize("kind", sorted(FILES))
@pytest.mark.parametrize("name", ["icosphere", "rotated_box"])
def test_files_written_by_trimesh(tmp_path: Path, kind: str, name: str) -> None:
    mesh = PRIMITIVES[name]()
    path = tmp_path / FILES[kind]
    if kind == "glb":
        # Written +y up, as glTF says; read back +z up, the mesh as it was.
        export(mesh.copy().apply_transform(np.linalg.inv(Y_UP_TO_Z_UP)), path, kind)
    else:
        export(mesh, path, kind)
    grid = dastar_rs.VoxelGrid.load(path, resolution=0.25)
    check_against_trimesh(grid, mesh, solid=True)
    # The file's mesh is the array's mesh. The big-endian PLY holds float64; STL, GLB and
    # trimesh's binary PLY store float32 and OBJ 8 decimals, which may move a boundary a little.
    direct = VoxelGrid.from_mesh(mesh.vertices, mesh.faces, 0.25)
    if kind == "ply-big":
        assert grid == direct
    else:
        assert abs(grid.occupied_count - direct.occupied_count) <= direct.occupied_count // 50
    surface = dastar_rs.VoxelGrid.load(path, resolution=0.25, fill="surface")
    assert surface.occupied_count < grid.occupied_count


def test_glb_scene_with_node_transforms_and_two_primitives(tmp_path: Path) -> None:
    box = trimesh.creation.box(extents=(1.0, 2.0, 0.5))
    ball = trimesh.creation.icosphere(subdivisions=1, radius=0.6)
    scene = trimesh.Scene()
    t_box = trimesh.transformations.rotation_matrix(0.4, [0, 0, 1])
    t_box[:3, 3] = [3.0, 1.0, 0.5]
    t_ball = trimesh.transformations.translation_matrix([-1.0, 0.5, 2.0])
    scene.add_geometry(box, transform=t_box)
    scene.add_geometry(ball, transform=t_ball)
    path = tmp_path / "scene.glb"
    scene.export(path)
    # The scene as trimesh wrote it, in glTF's +y-up frame: up_axis="z" keeps it so.
    grid = dastar_rs.VoxelGrid.load(path, resolution=0.1, fill="surface", up_axis="z")
    placed = [box.copy().apply_transform(t_box), ball.copy().apply_transform(t_ball)]
    both = trimesh.util.concatenate(placed)
    assert np.allclose(grid.origin, both.bounds[0], atol=1e-6)
    check_against_trimesh(grid, both, solid=False)
    # By default +y up becomes +z up: trimesh's own turn of the scene, cell for cell.
    turned = dastar_rs.VoxelGrid.load(path, resolution=0.1, fill="surface")
    upright = both.copy().apply_transform(Y_UP_TO_Z_UP)
    assert np.allclose(turned.origin, upright.bounds[0], atol=1e-6)
    check_against_trimesh(turned, upright, solid=False)
    assert turned.shape == (grid.shape[0], grid.shape[2], grid.shape[1])
    assert dastar_rs.VoxelGrid.load(path, resolution=0.1, fill="surface", up_axis="y") == turned
    with pytest.raises(dastar_rs.InvalidInputError, match="up_axis"):
        dastar_rs.VoxelGrid.load(path, resolution=0.1, up_axis="x")
    # Two closed parts: auto fills both.
    solid = dastar_rs.VoxelGrid.load(path, resolution=0.1, up_axis="z")
    for part in placed:
        centre = part.centroid
        assert solid.occupancy[tuple(cells_of(solid, centre[None])[0])]


# --- bad input ---------------------------------------------------------------------------------


def test_bad_arrays_raise_invalid_input() -> None:
    mesh = trimesh.creation.box()
    with pytest.raises(dastar_rs.InvalidInputError, match="face 0 refers to vertex 99"):
        VoxelGrid.from_mesh(mesh.vertices, [[0, 1, 99]], 0.5)
    with pytest.raises(dastar_rs.InvalidInputError, match="index -1"):
        VoxelGrid.from_mesh(mesh.vertices, [[0, 1, -1]], 0.5)
    nan = mesh.vertices.copy()
    nan[3, 1] = np.nan
    with pytest.raises(dastar_rs.InvalidInputError, match="vertex 3 must be finite"):
        VoxelGrid.from_mesh(nan, mesh.faces, 0.5)
    inf = mesh.vertices.copy()
    inf[0, 0] = np.inf
    with pytest.raises(dastar_rs.InvalidInputError, match="vertex 0 must be finite"):
        VoxelGrid.from_mesh(inf, mesh.faces, 0.5)
    with pytest.raises(dastar_rs.InvalidInputError, match="shape"):
        VoxelGrid.from_mesh(mesh.vertices[:, :2], mesh.faces, 0.5)
    with pytest.raises(dastar_rs.InvalidInputError, match="resolution"):
        VoxelGrid.from_mesh(mesh.vertices, mesh.faces, 0.0)
    with pytest.raises(dastar_rs.InvalidInputError, match="fill"):
        VoxelGrid.from_mesh(mesh.vertices, mesh.faces, 0.5, fill="hollow")
    with pytest.raises(dastar_rs.InvalidInputError, match="limit"):
        VoxelGrid.from_mesh(mesh.vertices, mesh.faces, 1e-7)
    with pytest.raises(dastar_rs.InvalidInputError, match="no triangles"):
        VoxelGrid.from_mesh(mesh.vertices, np.zeros((0, 3), dtype=np.int64), 0.5)
    with pytest.raises(TypeError):
        VoxelGrid.from_mesh(mesh.vertices, mesh.faces.astype(float), 0.5)


def test_bad_files_raise_map_format_error(tmp_path: Path) -> None:
    mesh = trimesh.creation.box()
    good = tmp_path / "good.stl"
    mesh.export(good)
    data = good.read_bytes()
    cases = {
        "truncated.stl": data[: len(data) - 30],
        "truncated.ply": trimesh.exchange.ply.export_ply(mesh)[:-20],
        "long.ply": trimesh.exchange.ply.export_ply(mesh, encoding="ascii") + b"1 2 3\n",
        "index.ply": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        b"0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
        "nan.ply": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        b"0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n",
        "huge.ply": b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\n"
        b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
        b"property list uchar int vertex_indices\nend_header\n",
        "index.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
        "garbage.glb": b"glTF\x02\x00\x00\x00garbage",
        "text.obj": b"v 0 0 zero\nf 1 2 3\n",
    }
    expected = {
        "index.ply": "refers to vertex 7",
        "nan.ply": "vertex 1 must be finite",
        "huge.ply": "exceeds the limit",
        "long.ply": "after the last element",
    }
    for name, body in cases.items():
        path = tmp_path / name
        path.write_bytes(body)
        with pytest.raises(dastar_rs.MapFormatError, match=expected.get(name)) as info:
            dastar_rs.VoxelGrid.load(path, resolution=0.5)
        assert name in str(info.value)
    with pytest.raises(FileNotFoundError):
        dastar_rs.VoxelGrid.load(tmp_path / "missing.obj", resolution=0.5)
    (tmp_path / "good.xyz").write_bytes(b"0 0 0\n")
    with pytest.raises(dastar_rs.MapFormatError, match="good.xyz"):
        dastar_rs.VoxelGrid.load(tmp_path / "good.xyz", resolution=0.5)
    # A PLY without faces is not a bad mesh but a point cloud: `load` reads it as one.
    (tmp_path / "cloud.ply").write_bytes(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n"
    )
    grid, report = dastar_rs.VoxelGrid.load(tmp_path / "cloud.ply", resolution=0.5, return_report=True)
    assert grid.shape == (1, 1, 1) and grid.occupied_count == 1 and report["points"] == 1
