"""Type stubs of the native module ``dastar_rs._dastar_rs`` (import ``dastar_rs`` instead).

Conventions: world frame ENU (z up), metres. Cell ``(i, j, k)`` covers
``origin + [i, i+1) x [j, j+1) x [k, k+1) * resolution``. Per-cell arrays have shape
``(nx, ny, nz)`` and are indexed ``[i, j, k]``.
"""

import os
from collections.abc import Sequence
from typing import Any, Literal, Optional, SupportsFloat, SupportsIndex, TypedDict, Union, final

import numpy as np
import numpy.typing as npt
from typing_extensions import Unpack

__version__: str
__all__ = [
    "Airspace",
    "BudgetExhaustedError",
    "Certificate",
    "CertificationError",
    "DastarError",
    "Dem",
    "DepthCamera",
    "ExploreResult",
    "Flight",
    "FlyResult",
    "GeoFrame",
    "GuidanceModel",
    "Intent",
    "InvalidInputError",
    "Lidar",
    "LivePlanner",
    "MapFormatError",
    "Mover",
    "NoPathError",
    "NurbsCurve",
    "ObstacleWorld",
    "OccupancyMap",
    "Pipeline",
    "PipelineResult",
    "PlannedPath",
    "Planner",
    "RefusedError",
    "Reservation",
    "Scan",
    "Scene",
    "SceneGenerationError",
    "Trajectory",
    "VoxelGrid",
    "Waypoints",
    "Zones",
    "__version__",
    "add_terrain",
    "add_zones",
    "conflicts",
    "explore",
    "export_mission",
    "fly",
    "plan_path",
    "simulate",
    "time_optimal",
    "trapezoidal",
    "write_mcap",
    "_project_lonlat",
    "_stats",
    "_table2_summary",
    "_table4_summary",
]

_Point = Sequence[SupportsFloat]
"""A world point or size ``(x, y, z)`` in metres: any sequence of 3 numbers."""
_Cell = Sequence[SupportsIndex]
"""A cell ``(i, j, k)``: any sequence of 3 integers."""
_Heuristic = Literal["euclidean", "manhattan", "chebyshev", "octile", "density"]
_Penalty = Literal["heuristic", "edge_cost"]
_Outside = Literal["free", "occupied"]
_Algorithm = Literal["astar", "jps", "auto"]
_Fill = Literal["auto", "surface", "solid"]
_Knots = Literal["chord_length", "clamped_uniform"]
_Norm = Literal["euclidean", "per_axis"]
_Params = Union[float, npt.ArrayLike]
"""Curve parameters: a number or an array-like of numbers of any shape ``S``."""

@final
class VoxelGrid:
    """A 3D occupancy grid, one bit per cell (set = occupied).

    Copies are cheap: grids share their bits. Compare grids with ``==``.
    """

    def __new__(
        cls,
        occupancy: npt.NDArray[np.bool_],
        *,
        resolution: float = 1.0,
        origin: _Point = (0.0, 0.0, 0.0),
    ) -> VoxelGrid:
        """A grid from a numpy bool array of shape ``(nx, ny, nz)``, ``True`` = occupied.

        Any memory order or strides is accepted (the bits are packed straight from the array's
        memory, without a copy, with the GIL released);
        ``occupancy[i, j, k]`` is cell ``(i, j, k)``. ``resolution`` is the cell edge in metres,
        ``origin`` the world position of the min corner.

        Raises:
            TypeError: ``occupancy`` is not a numpy array of dtype bool.
            InvalidInputError: ``occupancy`` is not 3-D or has a zero dimension; too many cells;
                ``resolution`` is not positive and finite; ``origin`` is not 3 finite numbers.
        """

    @staticmethod
    def load_3dmap(path: Union[str, os.PathLike[str]]) -> VoxelGrid:
        """Loads a MovingAI ``.3dmap`` file (``voxel X Y Z`` header, one ``x y z`` line per
        occupied voxel; or ``rev_voxel`` listing the free ones). 1 m cells, origin at 0.

        Raises:
            FileNotFoundError: the file does not exist (other ``OSError`` subclasses for other
                failures to open or read it, with ``filename`` set).
            MapFormatError: the file is malformed; the message names the file and line.
        """

    @staticmethod
    def load(
        path: Union[str, os.PathLike[str]],
        *,
        resolution: Optional[float] = None,
        origin: Optional[_Point] = None,
        shape: Optional[tuple[int, int, int]] = None,
        unknown: _Outside = "occupied",
        min_points: int = 1,
        fill: _Fill = "auto",
        origin_lonlat: Optional[tuple[float, float]] = None,
        height_key: str = "height",
        default_height_m: Optional[float] = None,
        levels_height_m: float = 3.0,
        strict: bool = False,
        up_axis: Literal["auto", "y", "z"] = "auto",
        ground: Union[str, float, None] = None,
        unobserved: Literal["free", "occupied"] = "free",
        headroom_m: Optional[float] = None,
        units: Literal["auto", "metres", "feet", "us-feet"] = "auto",
        return_report: bool = False,
    ) -> Any:
        """Loads a map file of any format, picked by its extension (``.ply`` with faces is a
        mesh): OctoMap ``.bt``, point clouds ``.ply`` / ``.pcd`` / ``.las`` / ``.laz``, meshes
        ``.obj`` / ``.stl`` / ``.gltf`` / ``.glb``, GeoJSON footprints, MovingAI ``.3dmap`` and
        box scenes ``.scene`` / ``.txt``. Releases the GIL.

        ``resolution`` (metres) is the cell size of formats without one of their own (all but
        ``.bt`` and ``.3dmap``, which refuse a different one). ``None`` takes it from the data:
        the point spacing (LAS/LAZ: ``sqrt(area / points)`` from the header; other clouds: the
        median nearest-neighbour distance of a sample), a mesh's longest side / 1000, 1 m for
        footprints and box scenes; rounded up to 1, 2 or 5 × 10^k m, at least 0.05 m, coarsened
        until the grid has at most 2·10⁸ cells. ``origin`` and ``shape`` give the grid's bounds
        instead of the data's (they count cells, so they need a ``resolution``). ``unknown`` is what OctoMap cells no sensor saw
        become: ``"occupied"`` by default, so paths only cross space seen free. A point-cloud
        cell is occupied with at least ``min_points`` (1-255) points; NaN points and points
        outside ``origin``/``shape`` are skipped and counted. ``fill``, ``origin_lonlat``,
        ``height_key``, ``default_height_m`` and ``levels_height_m`` (metres per storey of
        ``building:levels``) are for meshes and footprints. Footprints in longitude/latitude
        without ``origin_lonlat`` are projected about the centre of their box, with a
        ``UserWarning`` naming it.

        A footprint feature that cannot be used (not a polygon, a degenerate ring, a height or
        ``building:levels`` that is not positive, no height and no default) is skipped, with one
        ``UserWarning`` per kind naming the first such feature; ``strict=True`` refuses it.

        ``up_axis``: a mesh file's up axis, ``"auto"`` being +y for glTF (its specification)
        and +z for the others; +y up is turned to the grid's +z up.

        Point clouds and meshes: ``ground`` fills the space under the data, ``"none"``,
        ``"lowest"`` (each column from the bottom to its lowest occupied cell), ``"z=VALUE"``
        or a float (every cell reaching below that height); ``None`` or ``"auto"``: lowest for
        LAS/LAZ, none for the others. ``unobserved``: what a column without data becomes under
        ``"lowest"``. ``headroom_m``: free space above the highest point when the bounds come
        from the data (default 20 m for LAS/LAZ, 0 otherwise).

        LAS/LAZ ``units``: ``"auto"`` reads the file's CRS (WKT or GeoTIFF keys); coordinates in
        international or US survey feet become metres, with a ``UserWarning`` saying so, and a
        unit the reader cannot tell is refused. ``"metres"``, ``"feet"`` or ``"us-feet"`` say it.

        Returns the grid, or ``(grid, report)`` with ``return_report=True``: for point clouds
        a dict ``{"points", "binned", "non_finite", "outside"}``, for footprints
        ``{"features", "used", "skipped"}`` (``skipped`` maps a reason to a count) and
        ``"origin_lonlat"`` when the origin of a file in degrees was chosen, and ``"frame"``, the
        ``GeoFrame`` (altitude 0; ``frame.with_alt(alt)`` for another) of the grid's local metres
        for a file in degrees, to pass to ``add_zones``, ``add_terrain`` and the exports; for meshes and box
        scenes a dict, for ``.bt`` and ``.3dmap`` ``None``. A dict has ``"cell_size"``,
        ``{"resolution_m", "reason"}``, when the size came from the data (``reason`` like
        ``"cell size 0.5 m from the point spacing 0.21 m"``).

        Raises:
            FileNotFoundError: the file does not exist (other ``OSError`` subclasses likewise).
            MapFormatError: the file is malformed (truncated, over-long, a header count that
                disagrees with the data or needs an absurd allocation, an infinite coordinate)
                or its format unknown or not compiled in; the message names the file.
            InvalidInputError: a bad option (no resolution where one is needed, a resolution
                other than the file's own, a longitude/latitude out of range, min_points out of
                range, origin without shape, headroom with origin and shape).
        """

    @staticmethod
    def from_points(
        points: npt.NDArray[Union[np.float64, np.float32]],
        resolution: float,
        *,
        origin: Optional[_Point] = None,
        shape: Optional[tuple[int, int, int]] = None,
        min_points: int = 1,
        return_report: bool = False,
    ) -> Any:
        """A grid from an ``(N, 3)`` array of points (read in place, GIL released): point ``p``
        falls in cell ``floor((p - origin) / resolution)``; a cell with at least ``min_points``
        points is occupied. Without ``origin``/``shape`` the bounds are the points' own, the
        origin rounded down to whole cells from 0. NaN points and points outside the bounds are
        skipped and counted in the report (``return_report=True`` returns ``(grid, report)``).

        Raises:
            TypeError: ``points`` is not a float64 or float32 numpy array.
            InvalidInputError: not shape ``(N, 3)``; an infinite coordinate; no finite point
                without bounds; a bad resolution; too many cells.
        """

    def save_octomap(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the grid as an OctoMap ``.bt`` file the OctoMap library reads: every cell a
        free or occupied leaf (equal siblings merged), everything outside unknown. Releases
        the GIL.

        Raises:
            MapFormatError: the origin is not a whole number of cells from 0, or the grid
                reaches past the tree's +-32768 cells per axis.
            OSError: the file cannot be written.
        """

    @staticmethod
    def from_mesh(
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        resolution: float,
        *,
        origin: Optional[_Point] = None,
        shape: Optional[tuple[int, int, int]] = None,
        fill: Literal["auto", "surface", "solid"] = "auto",
    ) -> VoxelGrid:
        """A grid from a triangle mesh, voxelized conservatively (GIL released).

        ``vertices`` is an ``(N, 3)`` array of metres, ``faces`` an ``(M, 3)`` integer array of
        vertex indices. Every cell a triangle touches (its closed cube) is occupied.
        ``fill="solid"`` also occupies every cell whose centre lies inside the mesh (parity
        along rows); ``"auto"`` does so when the mesh is closed (every edge shared by exactly
        two faces, vertices at equal positions merged); ``"surface"`` never. The grid starts at
        ``origin`` (default: the mesh's min corner) and has ``shape`` cells (default: enough to
        reach its max corner); triangles outside are cut off.

        Raises:
            TypeError: ``faces`` does not hold integers, or ``vertices`` not real numbers.
            InvalidInputError: wrong array shapes; a face index that is negative or past the
                vertices; a NaN or infinite vertex; no faces and no ``origin`` and ``shape``;
                a bad ``resolution`` or ``fill``; too many cells.
        """

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nx, ny, nz)``: cells along x, y and z."""

    @property
    def resolution(self) -> float:
        """Edge length of one cell, metres."""

    @property
    def origin(self) -> tuple[float, float, float]:
        """World position of the grid's min corner, metres."""

    @property
    def occupied_count(self) -> int:
        """Number of occupied cells."""

    @property
    def occupancy(self) -> npt.NDArray[np.bool_]:
        """A new ``(nx, ny, nz)`` bool array (Fortran-ordered) of the occupancy; ``True`` =
        occupied. Changing it does not change the grid."""

    def with_terrain(
        self,
        dem: Dem,
        frame: GeoFrame,
        *,
        max_agl: Optional[float] = None,
        min_agl: Optional[float] = None,
        exempt: Optional[npt.ArrayLike] = None,
        exempt_radius: float = 20.0,
    ) -> VoxelGrid:
        """A copy with the ground of ``dem`` occupied and the height rules above it blocked, this
        grid being in local metres of ``frame``: :func:`add_terrain`'s grid without its report."""
    def inflate(self, radius_m: float) -> VoxelGrid:
        """The grid grown by a safety zone of ``radius_m`` metres: every cell whose centre lies
        within ``radius_m`` (inclusive) of an occupied cell's cube becomes occupied. At
        resolution 1, radius 0.5 adds the 6 face neighbours, 0.75 also the 12 edge neighbours.
        Releases the GIL.

        Raises:
            InvalidInputError: ``radius_m`` is negative, NaN or infinite.
        """

    def density(self, *, outside: _Outside = "free") -> npt.NDArray[np.float32]:
        """The local obstacle density ``d_obs`` of every cell: the share of its 26 neighbours that
        are occupied, ``(nx, ny, nz)`` float32 in ``[0, 1]``. ``outside`` says how cells beyond
        the map count. Compute it on the inflated grid, the one the planner searches. Releases
        the GIL.

        Raises:
            InvalidInputError: ``outside`` is not ``"free"`` or ``"occupied"``.
        """

    def distance_field(self) -> npt.NDArray[np.float32]:
        """The exact Euclidean distance, in metres, from every cell centre to the nearest point
        of any occupied cell's cube: ``(nx, ny, nz)`` float32, 0 on occupied cells, ``inf``
        everywhere when nothing is occupied. Releases the GIL."""

    def world_to_cell(self, point: _Point) -> tuple[int, int, int]:
        """The cell ``(i, j, k)`` containing world point ``point`` (metres).

        Raises:
            InvalidInputError: the point is not 3 numbers, not finite, or outside the map.
        """

    def cell_center(self, cell: _Cell) -> tuple[float, float, float]:
        """World position of the centre of ``cell``, metres.

        Raises:
            InvalidInputError: the cell is not 3 integers or lies outside the grid.
        """

    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Scene:
    """A map: its bounds, axis-aligned box obstacles and moving boxes (:class:`Mover`), world
    frame, metres. Compare scenes with ``==``. :meth:`add_mover` changes the scene in place."""

    def __new__(
        cls,
        bounds: Sequence[SupportsFloat],
        boxes: Union[npt.ArrayLike, Sequence[Sequence[SupportsFloat]]],
    ) -> Scene:
        """A scene from ``bounds = (min_x, min_y, min_z, max_x, max_y, max_z)`` and an ``(n, 6)``
        array-like of boxes in the same layout (an empty sequence for none).

        Raises:
            TypeError: ``boxes`` does not hold real numbers.
            InvalidInputError: ``boxes`` is not ``(n, 6)``; a box or the bounds is not finite or
                has ``min > max``; the bounds have zero volume.
        """

    @staticmethod
    def random_urban(
        *,
        size_m: _Point = (60.0, 50.0, 20.0),
        obstacles: int = 10,
        seed: int = 0,
        start: _Point = (2.5, 2.5, 1.5),
        goal: _Point = (57.5, 47.5, 1.5),
        min_footprint_m: float = 5.0,
        max_footprint_m: float = 15.0,
        min_height_m: float = 12.0,
        max_height_m: float = 20.0,
        keep_clear_m: float = 1.5,
        uav_radius_m: float = 0.5,
        resolution_m: float = 1.0,
        max_attempts: int = 1000,
        movers: int = 0,
        mover_speed_mps: tuple[float, float] = (0.2, 1.0),
        mover_seed: int = 0,
        mover_altitude_m: tuple[float, float] = (3.0, 15.0),
        mover_size_m: tuple[float, float, float] = (2.0, 2.0, 2.0),
    ) -> Scene:
        """The paper's seeded random urban scene: ``obstacles`` box buildings standing on the
        ground of the map ``[0, size_m]``, with whole-metre footprints in
        ``[min_footprint_m, max_footprint_m]`` and heights in ``[min_height_m, max_height_m]``,
        none closer than ``keep_clear_m`` to ``start`` or ``goal``, which stay connected through
        the free space at ``resolution_m`` once the buildings grow by ``uav_radius_m``. The same
        seed gives the same scene on every machine. Defaults are the Rust
        ``UrbanSceneConfig::default()``. Releases the GIL.

        ``movers`` adds that many seeded moving boxes of ``mover_size_m``, each at one speed
        drawn from ``mover_speed_mps``, its centre in the altitude band ``mover_altitude_m``,
        patrolling out and back along legs that run along x or y (a looped path). Their stream
        comes from ``mover_seed`` alone, so the buildings are the same with or without them.
        Guaranteed at every instant, not only at the knots: each mover's box stays inside the
        bounds and more than 1 m from every building. The mover keywords are only checked when
        ``movers > 0``.

        Raises:
            InvalidInputError: a parameter is out of range (the message names it).
            SceneGenerationError: ``max_attempts`` draws did not give a valid scene, or a mover
                found no place clear of the buildings.
        """

    @staticmethod
    def city(
        *,
        size_m: _Point = (1000.0, 1000.0, 150.0),
        seed: int = 0,
        block_m: float = 80.0,
        street_m: float = 20.0,
        median_height_m: float = 20.0,
        height_sigma: float = 0.6,
        min_height_m: float = 3.0,
        max_height_m: float = 120.0,
        empty_lot_share: float = 0.1,
        max_setback_m: float = 4.0,
        movers: int = 0,
        mover_speed_mps: tuple[float, float] = (0.2, 1.0),
        mover_seed: int = 0,
        mover_altitude_m: tuple[float, float] = (3.0, 15.0),
        mover_size_m: tuple[float, float, float] = (2.0, 2.0, 2.0),
    ) -> Scene:
        """A seeded procedural city on the map ``[0, size_m]``: square blocks of ``block_m``
        repeating every ``block_m + street_m`` from ``street_m / 2`` (so every street runs the
        whole map), each cut into one to four lots; a lot stays empty with probability
        ``empty_lot_share``, otherwise it carries one building on the ground, set back up to
        ``max_setback_m`` from each lot edge, whose height is
        ``median_height_m · exp(height_sigma · N(0, 1))`` clamped to
        ``[min_height_m, max_height_m]`` and rounded to whole metres. The same seed gives the same
        city on every machine. Defaults are the Rust ``CityConfig::default()``. Voxelizing fills
        the bit grid row by row, so a 2 km × 2 km × 200 m city at 1 m (800 M cells) is cheap.
        Releases the GIL.

        ``movers`` and the ``mover_*`` keywords add seeded moving boxes as in
        :meth:`random_urban`.

        Raises:
            InvalidInputError: a parameter is out of range (the message names it).
            SceneGenerationError: a mover found no place clear of the buildings.
        """

    @property
    def bounds(self) -> tuple[float, float, float, float, float, float]:
        """``(min_x, min_y, min_z, max_x, max_y, max_z)`` of the map, metres."""

    @property
    def boxes(self) -> npt.NDArray[np.float64]:
        """A new ``(n, 6)`` float64 array of the obstacles'
        ``(min_x, min_y, min_z, max_x, max_y, max_z)``, in insertion order."""

    @property
    def movers(self) -> list[Mover]:
        """The moving boxes, in the order they were added."""

    def add_mover(self, size_m: _Point, path: npt.ArrayLike, loop: bool = False) -> None:
        """Adds a moving box of ``size_m`` ``(x, y, z)`` metres whose centre follows ``path``, a
        ``(K, 4)`` array of ``t, x, y, z`` rows with strictly increasing ``t`` (see
        :class:`Mover`). Movers are not voxelised.

        Raises:
            InvalidInputError: ``path`` is not ``(K, 4)`` or is empty; a NaN or infinite value; a
                time not after the previous one; a size not finite and positive; a looped path
                that does not end where it starts.
        """

    def movers_at(self, t_s: float) -> npt.NDArray[np.float64]:
        """A new ``(M, 6)`` float64 array of every mover's box
        ``(min_x, min_y, min_z, max_x, max_y, max_z)`` at time ``t_s``, in :attr:`movers` order.

        Raises:
            InvalidInputError: ``t_s`` is NaN or infinite.
        """

    def voxelize(self, resolution: float = 1.0) -> VoxelGrid:
        """Rasterises the scene's static boxes onto a grid of ``resolution``-metre cells whose
        origin is the bounds' min corner; a cell is occupied iff it overlaps an obstacle with
        positive volume. Movers are left out: a grid is a snapshot. Releases the GIL.

        Raises:
            InvalidInputError: ``resolution`` is not positive and finite, or the grid would be too
                large.
        """

    def __len__(self) -> int:
        """Number of obstacles."""

    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Mover:
    """A moving box obstacle: a box of ``size_m`` whose centre follows a timed piecewise-linear
    ``path`` of ``(t, x, y, z)`` rows, at constant speed between knots. Not looped, it holds its
    end positions before the first knot and after the last; looped, it repeats with period
    ``last t - first t`` at every time (before the first knot too), and must end where it
    starts, so it never jumps. Compare movers with ``==``."""

    def __new__(cls, size_m: _Point, path: npt.ArrayLike, loop: bool = False) -> Mover:
        """A mover; see :meth:`Scene.add_mover` for the arguments and errors."""

    @property
    def size_m(self) -> tuple[float, float, float]:
        """The box's edge lengths ``(x, y, z)``, metres."""

    @property
    def path(self) -> npt.NDArray[np.float64]:
        """A new ``(K, 4)`` float64 array of the knots ``t, x, y, z`` of the box centre."""

    @property
    def loop(self) -> bool:
        """Whether the path repeats."""

    @property
    def period_s(self) -> Optional[float]:
        """The period of a looped path, seconds (0 for one knot); ``None`` when not looped."""

    def aabb_at(self, t_s: float) -> tuple[float, float, float, float, float, float]:
        """The box ``(min_x, min_y, min_z, max_x, max_y, max_z)`` at time ``t_s``.

        Raises:
            InvalidInputError: ``t_s`` is NaN or infinite.
        """

    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Planner:
    """A* and Density-A* over one grid (plan on the inflated grid).

    The planner keeps its own cheap copy of the grid and reuses its search workspace between
    queries. Every query releases the GIL; concurrent queries on one planner run one at a time.
    """

    def __new__(
        cls,
        grid: VoxelGrid,
        *,
        heuristic: _Heuristic = "octile",
        connectivity: int = 26,
        corner_cutting: bool = False,
        w_alt: float = 1.2,
        w_obs: float = 3.0,
        penalty: _Penalty = "edge_cost",
        max_expansions: Optional[int] = None,
        density_outside: _Outside = "free",
        weight: Optional[float] = None,
        algorithm: _Algorithm = "auto",
    ) -> Planner:
        """A planner for ``grid``. Defaults are the Rust ``PlannerConfig::default()``.

        Args:
            heuristic: ``"octile"`` (tightest admissible for 26-connectivity), ``"euclidean"``,
                ``"manhattan"`` (admissible only with 6-connectivity), ``"chebyshev"``, or
                ``"density"``, the paper's Eq. 5.
            connectivity: 6, 18 or 26 neighbours per step (cost 1, √2, √3 cells).
            corner_cutting: whether diagonal steps may cut occupied corners and edges; by default
                a diagonal step needs every cell of the box it spans free.
            w_alt: altitude-change weight of Density-A* (the paper's Table 1: 1.2).
            w_obs: obstacle-density weight of Density-A* (the paper's Table 1: 3).
            penalty: where Density-A* charges its penalties: ``"edge_cost"`` (on the edges,
                optimal for the penalised cost, or within ``weight`` of it; the default) or
                ``"heuristic"`` (the paper's Eq. 5 as printed).
            max_expansions: stop with :class:`BudgetExhaustedError` after this many expansions.
            density_outside: whether cells beyond the map count as ``"free"`` or ``"occupied"``
                in the density.
            weight: weighted A*: nodes are ordered by ``g + weight·h`` and the cost found is at
                most ``weight`` times the optimum (for every admissible configuration). ``None``
                is 1.5 for ``heuristic="density", penalty="edge_cost"`` (the density-aware mode
                that scales) and 1 otherwise.
            algorithm: ``"auto"`` (jump point search wherever every step costs its length and
                the heuristic is consistent, A* otherwise), ``"astar"`` or ``"jps"``. Both are
                exact: the same optimal cost, jump point search with far fewer expansions.

        Raises:
            InvalidInputError: an unknown name, a connectivity other than 6, 18 or 26, a negative
                or non-finite weight, a ``weight`` below 1, a budget below 1, or
                ``algorithm="jps"`` with the density heuristic, Manhattan beyond 6-connectivity
                or a weight above 1.
        """

    def plan(self, start: _Point, goal: _Point) -> PlannedPath:
        """Plans from the cell containing world point ``start`` to the one containing ``goal``.
        Releases the GIL.

        Raises:
            InvalidInputError: a point is not 3 numbers, not finite, outside the map, or in an
                occupied cell (the message names the endpoint and cell).
            NoPathError: the goal cannot be reached from the start.
            BudgetExhaustedError: ``max_expansions`` ran out first.
        """

    def plan_many(
        self,
        starts: npt.ArrayLike,
        goals: npt.ArrayLike,
        *,
        threads: Optional[int] = None,
    ) -> list[Union[PlannedPath, DastarError]]:
        """Plans from each row of ``starts`` to the same row of ``goals`` (``(Q, 3)`` world
        points, metres) on ``threads`` threads (``None``: every core), one search workspace per
        thread, with the GIL released. Returns a list in input order: a :class:`PlannedPath`, or for a
        query that failed the exception instance :meth:`plan` would have raised, returned rather
        than raised (like ``asyncio.gather(return_exceptions=True)``). Each result equals what
        :meth:`plan` gives for that query.

        Raises:
            InvalidInputError: ``starts`` or ``goals`` is not ``(Q, 3)``, they differ in length,
                or ``threads`` is below 1.
        """

    def plan_cells(self, start_cell: _Cell, goal_cell: _Cell) -> PlannedPath:
        """Plans from cell ``start_cell`` to cell ``goal_cell``. Releases the GIL.

        Raises:
            InvalidInputError: a cell is not 3 integers, lies outside the grid or is occupied.
            NoPathError: the goal cannot be reached from the start.
            BudgetExhaustedError: ``max_expansions`` ran out first.
        """

    @property
    def grid(self) -> VoxelGrid:
        """The grid searched."""

    @property
    def weight(self) -> float:
        """The weighted-A* weight: the cost found is at most this many times the optimum."""

    @property
    def heuristic(self) -> _Heuristic:
        """The heuristic's name."""

    @property
    def connectivity(self) -> int:
        """Neighbours per step: 6, 18 or 26."""

    @property
    def corner_cutting(self) -> bool:
        """Whether diagonal steps may cut the corners and edges of occupied cells."""

    @property
    def w_alt(self) -> float:
        """Altitude-change weight of Density-A*."""

    @property
    def w_obs(self) -> float:
        """Obstacle-density weight of Density-A*."""

    @property
    def penalty(self) -> _Penalty:
        """Where Density-A* charges its penalties."""

    @property
    def max_expansions(self) -> Optional[int]:
        """The expansion budget, or ``None``."""

    @property
    def density_outside(self) -> _Outside:
        """How cells beyond the map count in ``d_obs``."""
    @property
    def algorithm(self) -> _Algorithm:
        """The algorithm asked for: ``"astar"``, ``"jps"`` or ``"auto"``."""
    @property
    def resolved_algorithm(self) -> Literal["astar", "jps"]:
        """The search that runs (what ``"auto"`` picked)."""

@final
class LivePlanner:
    """A planner on a raw grid with a safety zone that follows map updates.

    ``grid`` is raw occupancy (no safety zone): the planner searches it inflated by
    ``radius_m``. Updates (:meth:`update` from an :class:`OccupancyMap`, :meth:`update_cells`)
    rewrite only the box of cells that changed, and redo every layer there: the safety zone
    (a cleared cell frees only what no other obstacle covers), the free-space components and
    the jump point layouts. Afterwards the planner equals a :class:`Planner` built anew on
    ``grid.inflate(radius_m)`` of the current map, layer for layer, and plans the same costs;
    the update costs what the change costs, not what the map costs. Every call releases the
    GIL; calls on one planner run one at a time. A :class:`PlannedPath` or :attr:`grid` still
    held shares the grid's bits, so the next update copies them once.
    """

    def __new__(
        cls,
        grid: VoxelGrid,
        radius_m: float,
        *,
        heuristic: _Heuristic = "octile",
        connectivity: int = 26,
        corner_cutting: bool = False,
        w_alt: float = 1.2,
        w_obs: float = 3.0,
        penalty: _Penalty = "edge_cost",
        max_expansions: Optional[int] = None,
        density_outside: _Outside = "free",
        weight: Optional[float] = None,
        algorithm: _Algorithm = "auto",
    ) -> LivePlanner:
        """Inflates ``grid`` by ``radius_m`` and builds the planner; the keywords are those of
        :class:`Planner`.

        Raises:
            InvalidInputError: a negative or non-finite radius, or as :class:`Planner`.
        """

    def update(
        self,
        occupancy_map: OccupancyMap,
        *,
        unknown: Literal["free", "occupied"] = "free",
        first_cell: Optional[_Cell] = None,
        dims: Optional[_Cell] = None,
    ) -> Optional[tuple[tuple[int, int, int], tuple[int, int, int]]]:
        """Brings the planner in step with ``occupancy_map`` (the same bounds and resolution as
        the grid), unknown cells taken as ``unknown`` says. With ``first_cell`` and ``dims`` only
        that box of the map's cells is read: pass the box a scan touched (its origin ± the
        range) and the update costs what that box costs; without them the whole map is read.

        Returns:
            The box of the planner's (inflated) grid that changed, ``(first_cell, dims)``, or
            ``None`` when nothing did.

        Raises:
            InvalidInputError: the map's cells are not the grid's, the box is empty or reaches
                past the map, or only one of ``first_cell`` and ``dims`` is given.
        """

    def update_cells(self, cells: npt.NDArray[np.int64], occupied: bool) -> Optional[tuple[tuple[int, int, int], tuple[int, int, int]]]:
        """Sets (``occupied=True``) or clears the raw cells of ``cells``, an ``(N, 3)`` ``int64``
        array of cell indices. Returns the box of the planner's grid that changed, or ``None``.

        Raises:
            InvalidInputError: ``cells`` has other than 3 columns or a cell lies outside the grid
                (nothing is changed then).
            TypeError: ``cells`` is not an ``int64`` numpy array.
        """

    def plan(self, start: _Point, goal: _Point) -> PlannedPath:
        """Plans on the current map as :meth:`Planner.plan` does."""

    def plan_cells(self, start_cell: _Cell, goal_cell: _Cell) -> PlannedPath:
        """Plans on the current map as :meth:`Planner.plan_cells` does."""

    @property
    def grid(self) -> VoxelGrid:
        """The grid searched: the current raw grid inflated by the radius."""

    @property
    def raw_grid(self) -> VoxelGrid:
        """The current raw grid."""

    @property
    def radius_m(self) -> float:
        """The safety radius, metres."""

    @property
    def algorithm(self) -> Literal["astar", "jps"]:
        """The search run: ``"astar"`` or ``"jps"``."""

@final
class PlannedPath:
    """A path through cell centres, start first, as a planner returns it."""

    @property
    def nodes(self) -> npt.NDArray[np.float64]:
        """The paper's ``(N, 4)`` output: one ``(x, y, z, d_obs)`` row per node."""

    @property
    def cells(self) -> npt.NDArray[np.int64]:
        """``(N, 3)`` cells ``(i, j, k)``."""

    @property
    def points(self) -> npt.NDArray[np.float64]:
        """``(N, 3)`` world positions of the cell centres, metres."""

    @property
    def d_obs(self) -> npt.NDArray[np.float64]:
        """``(N,)`` obstacle density at each node, on the searched grid."""

    @property
    def cost(self) -> float:
        """Cost as the search charged it: the length in metres, plus the Density-A* penalties
        when they are charged on edges."""

    @property
    def length_m(self) -> float:
        """Length of the polyline through the points, metres."""

    @property
    def expanded(self) -> int:
        """Nodes taken off the open list and expanded."""

    @property
    def generated(self) -> int:
        """Nodes pushed onto the open list."""

    @property
    def elapsed_s(self) -> float:
        """Wall time of the query, seconds."""

    @property
    def grid(self) -> VoxelGrid:
        """The grid the path was planned on (the inflated one), shared with the planner."""

    def simplify(
        self,
        *,
        density_threshold: float = 0.3,
        angle_threshold_deg: float = 20.0,
        uav_radius_m: float = 0.0,
        check_line_of_sight: bool = True,
    ) -> Waypoints:
        """The paper's simplification (§2.2.1) plus a line-of-sight repair. Releases the GIL.

        Keeps the start and goal, every node with ``d_obs >= density_threshold``, every node where
        the density changes between zero and non-zero, and every node whose turning angle exceeds
        ``angle_threshold_deg``. Then, with ``check_line_of_sight``, each straight leg between
        kept nodes is traced through the planning grid (exact supercover traversal) and dropped
        nodes are put back where a leg would cross an occupied cell, so the polyline through the
        waypoints is collision-free on that grid.

        Defaults are the Rust ``SimplifyConfig::default()``: 0.3 keeps nodes with 8 or more of 26
        neighbours occupied; 20° lies below the smallest turn of a 26-connected grid path
        (35.26°), so every turn is kept and every straight run dropped.

        Args:
            density_threshold: in ``[0, 1]``.
            angle_threshold_deg: in ``[0, 180]`` degrees.
            uav_radius_m: extra clearance (metres, ≥ 0) demanded around each leg on top of the
                grid's own safety zone; 0 because the planning grid is already inflated. A
                positive value inflates the grid once more for the check.
            check_line_of_sight: ``False`` gives the paper's selection alone.

        Raises:
            InvalidInputError: a threshold out of range or not finite, a negative radius.
        """

    def __len__(self) -> int:
        """Number of nodes."""

@final
class Waypoints:
    """The simplified path: the nodes :meth:`PlannedPath.simplify` kept, start and goal included, each
    with its ``d_obs``. Feed them to :meth:`NurbsCurve.from_waypoints`."""

    @property
    def points(self) -> npt.NDArray[np.float64]:
        """``(K, 3)`` world positions of the waypoints, metres."""

    @property
    def d_obs(self) -> npt.NDArray[np.float64]:
        """``(K,)`` obstacle density of each waypoint, copied from the path."""

    @property
    def source_index(self) -> npt.NDArray[np.int64]:
        """``(K,)`` index of each waypoint in the path's nodes, strictly increasing, from 0 to
        ``len(path) - 1``."""

    @property
    def nodes(self) -> npt.NDArray[np.float64]:
        """``(K, 4)`` rows ``(x, y, z, d_obs)``, like :attr:`PlannedPath.nodes`."""

    def __len__(self) -> int:
        """Number of waypoints."""

@final
class NurbsCurve:
    """A non-uniform rational B-spline curve in 3D (Eq. 6 of the paper):
    ``C(u) = Σ N_i,p(u) w_i P_i / Σ N_i,p(u) w_i``, validated on construction.

    Clamped at both ends, so it starts at the first control point and ends at the last.
    Parameters live in :attr:`domain` (``(0, 1)`` for curves from :meth:`from_waypoints`); a
    parameter outside it raises, it is never clamped. Evaluation follows
    ``scipy.interpolate.BSpline``: parameters of shape ``S`` give points of shape ``S + (3,)``
    and curvatures of shape ``S``, so ``M`` parameters give ``(M, 3)`` and a single float gives
    ``(3,)`` (a 0-d array for :meth:`curvature`). Batch calls release the GIL. Compare curves
    with ``==``.
    """

    def __new__(
        cls,
        control_points: npt.ArrayLike,
        weights: npt.ArrayLike,
        knots: npt.ArrayLike,
        degree: int,
    ) -> NurbsCurve:
        """A curve from ``(n, 3)`` control points, ``(n,)`` weights, ``(n + degree + 1,)`` knots
        and its degree (1 to 10, at most ``n - 1``).

        Raises:
            TypeError: an array does not hold real numbers.
            InvalidInputError: a wrong shape or count; a NaN or infinite value; a weight ≤ 0;
                knots that decrease, are not clamped (end knots repeated ``degree + 1`` times),
                repeat an interior knot more than ``degree`` times, or span an empty domain.
        """

    @staticmethod
    def from_waypoints(
        points: npt.ArrayLike,
        d_obs: npt.ArrayLike,
        *,
        degree: int = 3,
        alpha: float = 0.5,
        w_low: float = 0.5,
        w_high: float = 10.0,
        eps: float = 0.001,
        knots: _Knots = "chord_length",
    ) -> NurbsCurve:
        """The paper's smoothing curve through ``(K, 3)`` waypoints with ``(K,)`` densities
        (§2.2.2): the waypoints are the control points, the weights are Eq. 8,
        ``w_i = ((1 − α_i)·w_low + α_i·w_high) / (d_obs_i + eps)``, with a per-waypoint
        curvature index ``α_i`` = ``alpha`` × how sharply the path turns there (so ``alpha``
        really changes the curve: higher values pull it toward sharp corners). Defaults are the
        Rust ``SmoothingConfig::default()`` (``w_low``, ``w_high`` from the paper's Table 1).
        The degree is lowered to ``K - 1`` for fewer than ``degree + 1`` waypoints.

        Args:
            alpha: the mobility setting in ``[0, 1]``.
            w_low: Eq. 8's low-mobility numerator, > 0.
            w_high: Eq. 8's high-mobility numerator, ≥ ``w_low``.
            eps: Eq. 8's ε, > 0.
            knots: ``"chord_length"`` (spans follow the waypoint spacing) or
                ``"clamped_uniform"``.

        Raises:
            InvalidInputError: fewer than 2 waypoints, ``d_obs`` of another length or outside
                ``[0, 1]``, a NaN or infinite value, consecutive waypoints that coincide, or a
                parameter out of range.
        """

    def evaluate(self, u: _Params) -> npt.NDArray[np.float64]:
        """Points ``C(u)``, shape ``np.shape(u) + (3,)``, metres.

        Raises:
            InvalidInputError: a parameter outside :attr:`domain` or NaN.
        """

    def derivative(self, u: _Params, order: int = 1) -> npt.NDArray[np.float64]:
        """The ``order``-th derivative ``dᵏC/duᵏ`` (``order`` 0, 1 or 2; 0 gives the points),
        shape ``np.shape(u) + (3,)``.

        Raises:
            InvalidInputError: ``order`` not in 0..2, a parameter outside :attr:`domain`.
        """

    def curvature(self, u: _Params) -> npt.NDArray[np.float64]:
        """Curvature ``κ = |C' × C''| / |C'|³`` in 1/m, shape ``np.shape(u)``; ``inf`` where the
        curve stops (``C' = 0``).

        Raises:
            InvalidInputError: a parameter outside :attr:`domain`.
        """

    def length(self) -> float:
        """The curve's length in metres (adaptive Gauss–Legendre, 1e-9 relative), cached."""

    def arc_length_between(self, u0: float, u1: float) -> float:
        """The signed length from parameter ``u0`` to ``u1``, metres.

        Raises:
            InvalidInputError: a parameter outside :attr:`domain`.
        """

    def parameter_at_length(self, s: float) -> float:
        """The parameter at which the length from the start is ``s`` metres.

        Raises:
            InvalidInputError: ``s`` outside ``[0, length()]`` or NaN.
        """

    def parameters_by_arc_length(self, n: int) -> npt.NDArray[np.float64]:
        """``(n,)`` parameters whose points are evenly spaced in arc length; the first and last
        are the ends of :attr:`domain`.

        Raises:
            InvalidInputError: ``n < 2``.
        """

    def sample_by_arc_length(self, n: int) -> npt.NDArray[np.float64]:
        """``(n, 3)`` points evenly spaced in arc length, both ends included.

        Raises:
            InvalidInputError: ``n < 2``.
        """

    @property
    def control_points(self) -> npt.NDArray[np.float64]:
        """``(n, 3)`` control points, metres."""

    @property
    def weights(self) -> npt.NDArray[np.float64]:
        """``(n,)`` weights, all positive."""

    @property
    def knots(self) -> npt.NDArray[np.float64]:
        """``(n + degree + 1,)`` knots, clamped."""

    @property
    def degree(self) -> int:
        """The degree ``p``."""

    @property
    def domain(self) -> tuple[float, float]:
        """``(first knot, last knot)``: the parameters the curve accepts."""

    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class ObstacleWorld:
    """Axis-aligned box obstacles (solid, faces included) in a bounding-volume hierarchy, for
    certifying that a sampled curve swept by a sphere — the UAV and its radius — touches none of
    them. Build it with :meth:`from_boxes`, :meth:`from_scene` or :meth:`from_grid`."""

    @staticmethod
    def from_boxes(boxes: Union[npt.ArrayLike, Sequence[Sequence[SupportsFloat]]]) -> ObstacleWorld:
        """A world of an ``(n, 6)`` array-like of boxes ``(min_x, min_y, min_z, max_x, max_y,
        max_z)`` in this order (an empty sequence for none; flat boxes are allowed).

        Raises:
            TypeError: ``boxes`` does not hold real numbers.
            InvalidInputError: not ``(n, 6)``; a box not finite or with ``min > max``.
        """

    @staticmethod
    def from_scene(scene: Scene) -> ObstacleWorld:
        """A world of a scene's boxes, in the scene's order, and of its movers."""

    @staticmethod
    def from_grid(grid: VoxelGrid) -> ObstacleWorld:
        """A world of a grid's occupied cells, merged greedily into few disjoint boxes (about one
        per box-shaped building) whose union is exactly the occupied cells. Releases the GIL."""

    @property
    def boxes(self) -> npt.NDArray[np.float64]:
        """A new ``(n, 6)`` float64 array of the boxes; a row's index is the one certificates
        report."""

    def certify(self, points: npt.ArrayLike, radius_m: float) -> Certificate:
        """Sweeps a sphere of ``radius_m`` metres along the polyline through the ``(M, 3)``
        sampled curve ``points`` (shape casting between consecutive samples, so the gaps are
        covered) and returns the first collision, or the minimum clearance when there is none.
        Sound: touching (within 1e-9 m) counts as a collision, so a certified polyline keeps
        more than ``radius_m`` from every box. Releases the GIL.

        Raises:
            InvalidInputError: no points, not ``(M, 3)``, a NaN or infinite point, or
                ``radius_m`` negative or not finite.
        """

    def distance_to_nearest(self, point: _Point) -> Optional[tuple[float, int]]:
        """``(distance_m, box index)`` from ``point`` to the nearest box (0 inside a box), or
        ``None`` for an empty world.

        Raises:
            InvalidInputError: the point is not 3 finite numbers.
        """

    @property
    def movers(self) -> list[Mover]:
        """The movers of the scene the world was made of. :meth:`certify` ignores them: a
        sampled curve has no times."""

    def movers_at(self, t_s: float) -> npt.NDArray[np.float64]:
        """A new ``(M, 6)`` float64 array of every mover's box at time ``t_s``.

        Raises:
            InvalidInputError: ``t_s`` is NaN or infinite.
        """

    def distance_to_nearest_at(self, point: _Point, t_s: float) -> Optional[tuple[float, str, int]]:
        """``(distance_m, kind, index)`` from ``point`` to the nearest obstacle at time ``t_s``:
        static boxes, and movers where they are then. ``kind`` is ``"box"`` (a row of
        :attr:`boxes`) or ``"mover"`` (an entry of :attr:`movers`); a tie reports the box.
        ``None`` when the world holds neither.

        Raises:
            InvalidInputError: the point is not 3 finite numbers, or ``t_s`` is not finite.
        """

    def __len__(self) -> int:
        """Number of boxes."""

@final
class Certificate:
    """The outcome of :meth:`ObstacleWorld.certify`: clear, with the minimum clearance, or the
    first collision. Truthy when clear. Compare certificates with ``==``."""

    @property
    def ok(self) -> bool:
        """Whether the swept sphere stays clear of every box."""

    @property
    def min_clearance_m(self) -> Optional[float]:
        """The smallest distance from any point of the polyline (every point of every segment,
        not only the samples) to the nearest box, metres, exact to rounding (the raw distance:
        the safety margin is ``min_clearance_m - radius_m``; ``inf`` for an empty world).
        ``None`` on a collision."""

    @property
    def at_index(self) -> Optional[int]:
        """The segment, from sample ``i`` to ``i + 1``, where the minimum clearance occurs (the
        first point along the polyline on ties; a minimum at a sample is reported at the start
        of the segment leaving it; 0 for a single sample); ``None`` on a collision."""

    @property
    def at_parameter(self) -> Optional[float]:
        """Where along segment ``at_index`` the minimum clearance occurs, in ``[0, 1]``;
        ``None`` on a collision."""

    @property
    def at_point(self) -> Optional[tuple[float, float, float]]:
        """The point of the polyline where the minimum clearance occurs, metres; ``None`` on a
        collision."""

    @property
    def collision_index(self) -> Optional[int]:
        """The first segment, from sample ``i`` to ``i + 1``, along which the sphere touches a
        box (0 for a single sample); ``None`` when clear."""

    @property
    def collision_parameter(self) -> Optional[float]:
        """Where along that segment the first contact happens, in ``[0, 1]``; ``None`` when
        clear."""

    @property
    def collision_point(self) -> Optional[tuple[float, float, float]]:
        """The sphere's centre at first contact, metres; ``None`` when clear."""

    @property
    def obstacle(self) -> Optional[int]:
        """The box touched on a collision, or the box nearest the minimum-clearance point when
        clear (``None`` for an empty world)."""

    def __bool__(self) -> bool:
        """:attr:`ok`."""

    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Trajectory:
    """A time-parameterised curve: ``M`` samples in increasing time from ``t = 0``, at rest at
    both ends. World frame (ENU), metres, seconds."""

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """``(M,)`` time of each sample, seconds."""

    @property
    def s(self) -> npt.NDArray[np.float64]:
        """``(M,)`` arc length of each sample, metres (evenly spaced)."""

    @property
    def position(self) -> npt.NDArray[np.float64]:
        """``(M, 3)`` positions, metres."""

    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """``(M, 3)`` velocities, m/s."""

    @property
    def acceleration(self) -> npt.NDArray[np.float64]:
        """``(M, 3)`` accelerations (centripetal and tangential), m/s²."""

    @property
    def duration_s(self) -> float:
        """Time of the last sample, seconds."""

    @property
    def max_speed_mps(self) -> float:
        """Largest sampled speed ``‖v‖``, m/s."""

    @property
    def max_acceleration_mps2(self) -> float:
        """Largest sampled ``‖a‖``, m/s²."""

    def __len__(self) -> int:
        """Number of samples."""

def time_optimal(
    curve: NurbsCurve,
    *,
    v_max: float = 5.0,
    a_max: float = 2.0,
    samples: int = 80,
    max_spacing_m: Optional[float] = 0.75,
    norm: _Norm = "euclidean",
) -> Trajectory:
    """The minimum-time traversal of ``curve``, at rest at both ends, under ``|v| <= v_max``
    (m/s) and ``|a| <= a_max`` (m/s², tangential and centripetal together). A degree-1 curve
    (the path generator's straight legs) also comes to rest at every corner where it turns,
    and is minimum-time on each leg between them. Otherwise: the convex
    second-order-cone program over ``b(s) = ṡ²`` (Verscheure et al. 2009; Lipp & Boyd 2014)
    on ``samples`` evenly spaced arc lengths (more on a long path: at most ``max_spacing_m``
    apart; ``None`` for exactly ``samples``), solved with clarabel. Both limits hold at every
    sample. ``norm="euclidean"`` bounds the vector norms (the physical choice for a multirotor),
    ``"per_axis"`` each component. Defaults are the Rust ``SpeedLimits::default()`` (``v_max``
    from the paper's Table 3). Releases the GIL.

    Raises:
        InvalidInputError: ``v_max``, ``a_max`` or ``max_spacing_m`` not positive and finite,
            ``samples < 3``, an unknown ``norm``.
        DastarError: the solver did not converge.
    """

def trapezoidal(
    curve: NurbsCurve,
    *,
    v_max: float = 5.0,
    a_max: float = 2.0,
    samples: int = 80,
    max_spacing_m: Optional[float] = 0.75,
    norm: _Norm = "euclidean",
) -> Trajectory:
    """The curvature-limited trapezoidal speed profile along ``curve`` (forward and backward
    passes under ``v <= min(v_max, √(a_max/κ))``), at rest at both ends and within the same
    limits as :func:`time_optimal`, which is never slower. Releases the GIL.

    Raises:
        InvalidInputError: as :func:`time_optimal`.
    """

@final
class Pipeline:
    """The path generator on one map, reused for many queries: safety zone → Density-A* →
    simplification → density-weighted NURBS → certification against the raw obstacles (raising
    ``alpha`` and then inserting control points on a collision) → time-optimal speed profile.
    Every query releases the GIL; concurrent queries on one pipeline run one at a time."""

    def __new__(
        cls,
        scene_or_grid: Union[Scene, VoxelGrid],
        *,
        uav_radius_m: float = 0.5,
        resolution_m: float = 1.0,
        heuristic: _Heuristic = "density",
        connectivity: int = 26,
        corner_cutting: bool = False,
        w_alt: float = 1.2,
        w_obs: float = 3.0,
        penalty: _Penalty = "edge_cost",
        max_expansions: Optional[int] = None,
        density_outside: _Outside = "free",
        weight: Optional[float] = None,
        density_threshold: float = 0.3,
        angle_threshold_deg: float = 20.0,
        check_line_of_sight: bool = True,
        degree: int = 3,
        alpha: float = 0.5,
        w_low: float = 0.5,
        w_high: float = 10.0,
        eps: float = 0.001,
        knots: _Knots = "chord_length",
        v_max: float = 5.0,
        a_max: float = 2.0,
        samples: int = 80,
        max_spacing_m: Optional[float] = 0.75,
        norm: _Norm = "euclidean",
        certify_spacing_m: float = 0.1,
        alpha_step: float = 0.1,
        max_alpha: float = 1.0,
        max_refinements: int = 8,
        bound_curvature: bool = True,
        straight_legs: bool = True,
        conditional: Optional[VoxelGrid] = None,
        conditional_weight: float = 1.0,
    ) -> Pipeline:
        """A pipeline on a :class:`Scene` (voxelized at ``resolution_m``, curves certified
        against its boxes) or a raw :class:`VoxelGrid` without safety zone (curves certified
        against its occupied cells). The grid is inflated by ``uav_radius_m`` for the search.
        Defaults are the Rust ``PipelineConfig::default()``. Releases the GIL.

        Args:
            uav_radius_m: UAV radius, metres: the safety zone and the certified sphere.
            resolution_m: cell size for a scene (ignored for a grid).
            heuristic, connectivity, corner_cutting, w_alt, w_obs, penalty, max_expansions,
                density_outside, weight: the search, as for :class:`Planner`. The default is
                the density-aware DA* that scales: the paper's penalties charged on edges under
                a weighted A* (weight 1.5, so the penalised cost is at most 1.5× the optimum).
                ``penalty="heuristic"`` is the paper's Eq. 5 as printed (weight 1), which on a
                1 km city takes minutes where this takes a fraction of a second.
            density_threshold, angle_threshold_deg, check_line_of_sight: the simplification, as
                for :meth:`PlannedPath.simplify`.
            degree, alpha, w_low, w_high, eps, knots: the curve, as for
                :meth:`NurbsCurve.from_waypoints`; ``alpha`` is the first mobility setting
                tried.
            v_max, a_max, samples, max_spacing_m, norm: the speed profile, as for
                :func:`time_optimal`.
            certify_spacing_m: arc-length spacing of the certified samples, metres.
            alpha_step: how much ``alpha`` grows per re-fit after a collision.
            max_alpha: the highest ``alpha`` tried, in ``[alpha, 1]``.
            max_refinements: refinement rounds before giving up, each inserting a control
                point wherever the curve at ``max_alpha`` touches.
            bound_curvature: bound the smoothed curve's curvature by the clearance at its
                waypoints (a corner may turn no tighter than its free ball allows); ``False``
                keeps Eq. 8's weights as printed.
            straight_legs: when no smooth curve certifies (free space thinner than the curve's
                sway), fly the certified straight legs between the waypoints, at rest at every
                corner (:attr:`PipelineResult.form` says which one flies); ``False`` raises
                :class:`CertificationError` instead.
            conditional: cells (occupied) that cost extra without blocking, on the grid's
                cells: ``add_zones``'s ``report["conditional"]``, the ``CONDITIONAL`` zones. They
                are inflated by ``uav_radius_m``; the search (A*: jump point search assumes
                uniform step costs) charges ``conditional_weight`` extra metres per metre flown
                inside, and the simplification's shortcuts keep out of them where the path did.
                The curve is certified against the obstacles only.
            conditional_weight: that extra cost per metre, ≥ 0 (0 ignores the cells).

        Raises:
            TypeError: ``scene_or_grid`` is neither a Scene nor a VoxelGrid.
            InvalidInputError: any argument out of range (the message names it).
        """

    def run(self, start: _Point, goal: _Point) -> PipelineResult:
        """Every stage from the cell holding world point ``start`` to the one holding ``goal``.
        Releases the GIL.

        Raises:
            InvalidInputError: a point not 3 finite numbers, outside the map or in the safety
                zone; start and goal in the same cell.
            NoPathError: the goal cannot be reached.
            BudgetExhaustedError: ``max_expansions`` ran out first.
            CertificationError: no curve could be certified collision-free (with
                ``straight_legs=False``), or the search path itself passes within the radius
                between two cells (try a finer resolution or a smaller radius).
            DastarError: the speed-profile solver did not converge.
        """

    @property
    def grid(self) -> VoxelGrid:
        """The inflated grid the planner searches."""

    @property
    def world(self) -> ObstacleWorld:
        """The raw obstacles curves are certified against."""

    @property
    def uav_radius_m(self) -> float:
        """The UAV radius, metres."""

@final
class PipelineResult:
    """Every stage's output of one :meth:`Pipeline.run` or :func:`plan_path`."""

    @property
    def raw(self) -> PlannedPath:
        """The Density-A* path on the inflated grid."""

    @property
    def waypoints(self) -> Waypoints:
        """The curve's control points: the simplified waypoints plus any path nodes that
        refinement put back."""

    @property
    def curve(self) -> NurbsCurve:
        """The certified curve."""

    @property
    def certificate(self) -> Certificate:
        """The certification of :attr:`samples` (always ok)."""

    @property
    def trajectory(self) -> Trajectory:
        """The time-optimal speed profile along the curve."""

    @property
    def samples(self) -> npt.NDArray[np.float64]:
        """``(M, 3)`` curve points that were certified, evenly spaced in arc length."""

    @property
    def certified_radius_m(self) -> float:
        """The sphere radius the samples were certified with, metres: ``uav_radius_m`` plus a
        chord margin bounding how far the curve strays between samples, so the whole curve keeps
        ``uav_radius_m`` clear."""

    @property
    def form(self) -> Literal["smooth", "straight_legs"]:
        """Which reference the curve is: ``"smooth"`` (the NURBS) or ``"straight_legs"``
        (the degree-1 polyline through the waypoints, its speed profile at rest at every corner:
        the fallback where no smooth curve certifies)."""

    @property
    def alpha_used(self) -> float:
        """The mobility setting of the certified curve."""

    @property
    def refinements(self) -> int:
        """Refinement rounds run to certify the curve (each inserts control points)."""

    @property
    def timings_s(self) -> dict[str, float]:
        """Wall time per stage, seconds: ``plan``, ``simplify``, ``fit``, ``certify``,
        ``speed``."""

    def export(
        self,
        path: Union[str, os.PathLike[str]],
        frame: GeoFrame,
        *,
        dem: Optional[Dem] = None,
        max_items: int = 500,
        tolerance: float = 1.0,
        acceptance_radius: float = 1.0,
        speed_step: float = 0.5,
        alt_frame: Literal["relative", "amsl", "terrain"] = "relative",
        end: Literal["hold", "land"] = "hold",
        zones: Optional[Zones] = None,
        authorised: Sequence[str] = (),
        window: Optional[tuple[Union[float, str], Union[float, str]]] = None,
    ) -> dict[str, Any]:
        """Writes the certified curve as a mission: :func:`export_mission` with the
        :class:`Pipeline` that ran this result, the same keywords and the same report."""

def plan_path(
    scene_or_grid: Union[Scene, VoxelGrid],
    start: _Point,
    goal: _Point,
    *,
    heuristic: _Heuristic = "density",
    uav_radius_m: float = 0.5,
    alpha: float = 0.5,
    v_max: float = 5.0,
    a_max: float = 2.0,
    **config: Any,
) -> PipelineResult:
    """Plans, simplifies, smooths, certifies and time-parameterises in one call, from world
    point ``start`` to ``goal`` (metres): ``Pipeline(scene_or_grid, heuristic=heuristic,
    uav_radius_m=uav_radius_m, alpha=alpha, v_max=v_max, a_max=a_max, **config).run(start,
    goal)``. ``config`` takes any other keyword argument of :class:`Pipeline`. Build a
    :class:`Pipeline` instead to run many queries on one map.

    Raises:
        TypeError: an unknown keyword argument, or ``scene_or_grid`` of the wrong type.
        InvalidInputError, NoPathError, BudgetExhaustedError, CertificationError, DastarError:
            as :class:`Pipeline` and :meth:`Pipeline.run`.
    """

@final
class GuidanceModel:
    """MATLAB UAV Toolbox's multirotor guidance model, in MATLAB's order and frame (NED, z down)
    so MATLAB users can compare line by line: state ``(x, y, z, vx, vy, vz, yaw, pitch, roll, p,
    q, r, thrust)``, control ``(roll, pitch, yaw_rate, thrust)`` in rad, rad/s and N. Defaults are
    MATLAB's ``Configuration`` and its environment's gravity.

    Raises:
        InvalidInputError: a negative or non-finite gain or gravity, or a mass that is not finite
            and positive.
    """

    def __new__(
        cls,
        *,
        mass_kg: float = 0.1,
        pd_roll: tuple[float, float] = (3402.97, 116.67),
        pd_pitch: tuple[float, float] = (3402.97, 116.67),
        p_yaw_rate: float = 1950.0,
        p_thrust: float = 3900.0,
        gravity: float = 9.81,
    ) -> GuidanceModel: ...
    def derivative(self, state: npt.ArrayLike, control: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """The ``(13,)`` time derivative of ``state`` under ``control`` (MATLAB's ``derivative``,
        no wind), NED.

        Raises:
            InvalidInputError: ``state`` without 13 or ``control`` without 4 finite values.
        """

    def step(self, state: npt.ArrayLike, control: npt.ArrayLike, dt: float) -> npt.NDArray[np.float64]:
        """The ``(13,)`` state ``dt`` seconds later with ``control`` held (exact first-order lags,
        RK4 sub-steps for the rest), NED. Releases the GIL.

        Raises:
            InvalidInputError: as :meth:`derivative`, or ``dt`` not in ``(0, 10]`` s.
        """

    @property
    def mass_kg(self) -> float:
        """The mass, kg."""

    @property
    def hover_thrust_n(self) -> float:
        """The thrust that holds a hover, N (``mass_kg * gravity``)."""

@final
class Flight:
    """A simulated flight (ENU, z up): the state log, how it ended and its metrics."""

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """``(T,)`` times of the logged states (100 Hz), seconds from 0."""

    @property
    def states(self) -> npt.NDArray[np.float64]:
        """``(T, 13)`` logged states: ENU position and velocity in columns 0-5, then yaw, pitch,
        roll (rad), body rates (rad/s) and thrust (N)."""

    @property
    def outcome(self) -> Literal["reached", "timed_out"]:
        """``"reached"`` (within 0.3 m of the goal, slower than 0.5 m/s) or ``"timed_out"``."""

    @property
    def reach_time_s(self) -> Optional[float]:
        """When the goal was reached, seconds; None when timed out."""

    @property
    def metrics(self) -> dict[str, Any]:
        """``distance_m``, ``reach_time_s``, ``duration_s``, ``max_speed_mps``,
        ``mean_speed_mps`` (time average of the speed), ``distance_mean_speed_mps``,
        ``max_tracking_error_m`` and ``rms_tracking_error_m`` (against the reference),
        ``min_clearance_m`` (None when no obstacles are known) and ``outcome``; with obstacles
        (:func:`fly`), ``uav_radius_m``, ``safety_violations`` (separate stretches of logged
        states closer than it to an obstacle) and ``time_inside_radius_s`` (None, 0 and 0.0
        otherwise); ``clearance_lower_bound_m``, a bound of the clearance between logged states
        too (None without obstacles); ``log_spacing_m``, the largest gap between logged
        positions."""

    def __len__(self) -> int:
        """The number of logged states."""

@final
class FlyResult:
    """A planned and flown run (:func:`fly`): the stages of :func:`plan_path` (None where
    ``smooth=False`` skipped them) and the :class:`Flight`."""

    @property
    def raw(self) -> PlannedPath:
        """The search path on the inflated grid (flown node by node when ``smooth=False``)."""

    @property
    def waypoints(self) -> Optional[Waypoints]:
        """The curve's control points; None when ``smooth=False``."""

    @property
    def curve(self) -> Optional[NurbsCurve]:
        """The certified curve; None when ``smooth=False``."""

    @property
    def certificate(self) -> Optional[Certificate]:
        """The curve's certificate; None when ``smooth=False``."""

    @property
    def trajectory(self) -> Optional[Trajectory]:
        """The time-optimal speed profile; None when ``smooth=False``."""

    @property
    def pipeline(self) -> Optional[PipelineResult]:
        """The whole :class:`PipelineResult`; None when ``smooth=False``."""

    @property
    def flight(self) -> Flight:
        """The simulated flight; its ``min_clearance_m`` is to the planning obstacles."""

    def export(
        self,
        path: Union[str, os.PathLike[str]],
        frame: GeoFrame,
        *,
        dem: Optional[Dem] = None,
        max_items: int = 500,
        tolerance: float = 1.0,
        acceptance_radius: float = 1.0,
        speed_step: float = 0.5,
        alt_frame: Literal["relative", "amsl", "terrain"] = "relative",
        end: Literal["hold", "land"] = "hold",
        zones: Optional[Zones] = None,
        authorised: Sequence[str] = (),
        window: Optional[tuple[Union[float, str], Union[float, str]]] = None,
    ) -> dict[str, Any]:
        """Writes the certified curve as a mission: :meth:`PipelineResult.export` of
        :attr:`pipeline`.

        Raises:
            InvalidInputError: a run with ``smooth=False``, which has no certified curve; then
                as :func:`export_mission`.
        """

_SimSettings = TypedDict(
    "_SimSettings",
    {
        "log_every": SupportsIndex,
        "goal_tolerance_m": float,
        "goal_speed_mps": float,
        "initial_state": Optional[npt.ArrayLike],
        "mass_kg": float,
        "pd_roll": Sequence[float],
        "pd_pitch": Sequence[float],
        "p_yaw_rate": float,
        "p_thrust": float,
        "gravity": float,
        "v_max_mps": float,
        "kp_pos": float,
        "r_reach_m": float,
        "advance_near_aim": bool,
        "waypoint_spacing_m": float,
        "acceleration_feedforward": bool,
        "pid": Literal["default", "paper"],
        "pid_kp": float,
        "pid_ki": float,
        "pid_kd": float,
        "pid_integral_limit_mps2": float,
        "pid_output_limit_mps2": float,
        "pid_derivative_filter_s": float,
        "max_tilt_rad": float,
        "min_thrust_to_weight": float,
        "max_thrust_to_weight": float,
        "yaw": Literal["hold", "face_velocity"],
        "yaw_rad": float,
        "yaw_min_speed_mps": float,
        "yaw_gain_per_s": float,
        "max_yaw_rate_rad_s": float,
        "wind_mps": Sequence[float],
        "gust_rms_mps": float,
        "wind_seed": SupportsIndex,
        "gust_length_m": float,
        "gust_vertical_length_m": float,
        "gust_speed_mps": float,
        "drag_per_s": float,
        "position_noise_m": float,
        "velocity_noise_mps": float,
        "noise_seed": SupportsIndex,
    },
    total=False,
)
"""The simulation settings :func:`simulate` takes as ``**gains`` and :func:`fly` in ``**config``
(``fly`` also takes ``dt`` and ``max_time_s`` there); see :func:`simulate` for their meaning."""

def simulate(
    reference: Union[npt.ArrayLike, NurbsCurve, Trajectory],
    *,
    follower: Optional[Literal["triplet", "trajectory"]] = None,
    dt: float = 0.001,
    max_time_s: float = 600.0,
    **gains: Unpack[_SimSettings],
) -> Flight:
    """Simulates the quadrotor (default :class:`GuidanceModel`, velocity PID, ENU) flying
    ``reference`` from its first point, releasing the GIL. ``reference`` is an ``(N, 3)`` ENU
    waypoint array (triplet follower only), a :class:`NurbsCurve` (sampled every
    ``waypoint_spacing_m`` or a little less as waypoints for ``"triplet"``; time-parameterised
    with :func:`time_optimal`'s defaults and resampled every 5 cm along the curve for
    ``"trajectory"``) or a :class:`Trajectory` (its positions as
    waypoints for ``"triplet"``; for ``"trajectory"`` it is followed as given, interpolating
    straight between its samples, since it carries no curve — pass the curve to fly the curve).
    ``follower=None`` (the default) is ``"trajectory"`` for a curve or a trajectory and
    ``"triplet"`` for a waypoint array (it has no timing).
    Tracking errors are measured against the reference; ``min_clearance_m`` is None.

    ``dt`` is the fixed step of the controller and the model (s, in ``(0, 0.05]``) and
    ``max_time_s`` the time limit (s), at which the flight ends ``"timed_out"``.

    ``gains`` are optional simulation settings (defaults are the Rust ``SimConfig::default()``):

    - Goal and log: ``goal_tolerance_m=0.3`` and ``goal_speed_mps=0.5`` (the goal counts as
      reached within this distance of the reference's end, slower than this speed);
      ``log_every=10`` (log every 10th step: 100 Hz at the default ``dt``; the first and last
      states are always logged); ``initial_state=None`` (a ``(13,)`` ENU state in the layout of
      :attr:`Flight.states`; None: level hover at the reference's first point).
    - Vehicle, as :class:`GuidanceModel`: ``mass_kg=0.1``, ``pd_roll=(3402.97, 116.67)``,
      ``pd_pitch=(3402.97, 116.67)`` (``(kp, kd)`` in 1/s² and 1/s), ``p_yaw_rate=1950.0`` and
      ``p_thrust=3900.0`` (1/s), ``gravity=9.81`` (m/s²).
    - Follower, the active one's: ``v_max_mps``, the speed limit on the velocity command (m/s;
      5.0 for ``"triplet"``, the paper's, and 8.0 for ``"trajectory"``); ``kp_pos``, the position
      gain (1/s; 0.7 for ``"triplet"``, the paper's, and 2.0 for ``"trajectory"``).
      ``"triplet"`` only: ``r_reach_m=2.0`` (waypoint reach radius, m, the paper's),
      ``advance_near_aim=True`` (also advance within ``r_reach_m`` of the blended aim point) and,
      when it flies a curve (a :class:`NurbsCurve` reference; :func:`fly` with ``smooth=True``),
      ``waypoint_spacing_m=1.0`` (arc length between its waypoints along the curve, m, finite and
      ≥ 0.01; ours, ``FlyConfig::default()``: the follower flies faster, and cuts corners more,
      as the spacing grows).
      ``"trajectory"`` only: ``acceleration_feedforward=True`` (pass the reference's acceleration
      to the PID).
    - Velocity PID (output: acceleration, per ENU axis): ``pid="default"`` (ours: ``kp=3.0`` 1/s,
      ``ki=0.5`` 1/s², ``kd=0.0``) or ``"paper"`` (the paper's Table 3: 0.08 / 0.01 / 0.01, far
      too soft for this vehicle: it overshoots and oscillates), then refined by ``pid_kp``,
      ``pid_ki``, ``pid_kd``, ``pid_integral_limit_mps2=2.0`` (anti-windup bound, m/s²),
      ``pid_output_limit_mps2=4.0`` (m/s² per axis) and ``pid_derivative_filter_s=0.02`` (s).
    - Attitude and thrust allocation: ``max_tilt_rad=0.5236`` (30°, in ``(0, π/2)``),
      ``min_thrust_to_weight=0.2``, ``max_thrust_to_weight=2.0``; ``yaw="hold"`` with
      ``yaw_rad=0.0`` (ENU, from east, counter-clockwise) or ``"face_velocity"`` with
      ``yaw_min_speed_mps=0.5`` (hold the heading below it); ``yaw_gain_per_s=2.0`` (1/s),
      ``max_yaw_rate_rad_s=1.5``.
    - Wind, a force disturbance ``drag_per_s · w(t)`` on the vehicle (the wind-dependent part
      of linear drag; the guidance model itself has none): ``wind_mps=(0, 0, 0)`` (steady wind,
      ENU, m/s, the direction the air moves toward; at most 150 m/s), ``gust_rms_mps=0.0`` (RMS
      of the gusts on each axis, at most 150 m/s; Dryden's first-order form, an exactly discretised Gauss–Markov process per
      axis with time scale ``L / gust_speed_mps``), ``wind_seed=0``, ``gust_length_m=36.0``
      (horizontal ``L``), ``gust_vertical_length_m=5.0``, ``gust_speed_mps=5.0`` and
      ``drag_per_s=0.3`` (1/s).
    - Measurement noise on what the follower and the PID see (white Gaussian at every step,
      per axis; the log keeps the true states): ``position_noise_m=0.0``,
      ``velocity_noise_mps=0.0``, ``noise_seed=0``.

    Raises:
        InvalidInputError: an empty or non-finite reference, a bad shape, an unknown follower,
            waypoints with ``follower="trajectory"``, ``dt``, ``max_time_s`` or a setting out of
            range (the message names it), an unknown setting (the message lists them), a
            setting of the other follower or yaw policy, or ``waypoint_spacing_m`` with a
            waypoint array or a :class:`Trajectory` (it would be ignored).
        TypeError: a reference that is not an array of real numbers, or a setting of the wrong
            type (the message names it).
    """

def fly(
    scene_or_grid: Union[Scene, VoxelGrid],
    start: _Point,
    goal: _Point,
    *,
    heuristic: _Heuristic = "density",
    smooth: bool = True,
    uav_radius_m: float = 0.5,
    follower: Optional[Literal["triplet", "trajectory"]] = None,
    triplet_reach: Literal["clearance", "fixed"] = "clearance",
    reach_gain: Optional[float] = None,
    reach_min_m: Optional[float] = None,
    slack_speed_gain: Optional[float] = None,
    slack_speed_min_mps: Optional[float] = None,
    **config: Any,
) -> FlyResult:
    """Plans with ``Pipeline(scene_or_grid, heuristic=heuristic, uav_radius_m=uav_radius_m,
    **config)`` and flies the result: the certified curve resampled every ``waypoint_spacing_m``
    (default 1 m; ``"triplet"``) or its time-optimal profile (``"trajectory"``) when ``smooth``;
    every raw path node as a waypoint when not (the paper's "Original A*", typically with
    ``heuristic="euclidean"``). ``follower=None`` (the default) is ``"trajectory"`` when
    ``smooth`` and ``"triplet"`` when not. The flight's ``min_clearance_m``,
    ``safety_violations`` and ``time_inside_radius_s`` are measured against the pipeline's
    obstacles and ``uav_radius_m``.

    The triplet follower, as in ``dastar fly``: with ``triplet_reach="clearance"`` (ours, the
    default) its reach radius shrinks near obstacles, ``r_reach_i = clamp(reach_gain · slack_i,
    reach_min_m, r_reach_m)`` (default gain 3, minimum 0.1 m; the slack is the clearance beyond
    ``uav_radius_m`` within ``r_reach_m`` of waypoint ``i``), waypoints are added at bends, and
    a slack supervisor limits the command's progress along the path to ``slack_speed_min_mps +
    slack_speed_gain · slack_i`` (defaults 0.3 m/s and 1 /s; ``slack_speed_gain=0`` turns it
    off). ``triplet_reach="fixed"`` is the paper's fixed reach with neither. ``None`` keeps a
    default; these keywords apply to ``follower="triplet"`` only.

    The keys of ``config`` that are simulation settings go to the simulation instead of the
    pipeline: ``dt`` and ``max_time_s`` (as in :func:`simulate`) and every setting of
    :func:`simulate`'s ``**gains``; they are checked before planning. Note ``v_max`` (the speed
    profile's limit, a pipeline setting) beside ``v_max_mps`` (the follower's speed limit).
    Without ``max_time_s`` the time limit is the larger of 600 s and four times the
    reference's own duration (the profile's, or the time the triplet follower's speed limits
    allow along its waypoints); a given ``max_time_s`` is kept as it is.

    Raises:
        InvalidInputError: as :func:`plan_path` and :func:`simulate`,
            ``follower="trajectory"`` with ``smooth=False``, ``waypoint_spacing_m`` with
            ``smooth=False`` (the raw nodes are flown as they are), an unknown
            ``triplet_reach``, a reach keyword that does not apply (with the trajectory
            follower, the numeric ones with ``"fixed"``, ``slack_speed_min_mps`` with the
            supervisor off) or a gain, minimum or speed that is not finite and positive.
        NoPathError, BudgetExhaustedError, CertificationError, DastarError: as
            :func:`plan_path`.
        TypeError: as :func:`plan_path` (including a key that is neither a pipeline nor a
            simulation setting) and :func:`simulate`.
    """

def write_mcap(path: Union[str, os.PathLike[str]], result: Union[FlyResult, Flight]) -> str:
    """Writes a Foxglove-ready MCAP log of ``result`` to ``path`` and returns the final path:
    for a :class:`FlyResult` the obstacles (``/obstacles``), raw path (``/path/raw``), waypoints
    (``/path/waypoints``) and smoothed curve (``/path/smoothed``) when smoothed, and for both the
    UAV pose (``/uav/pose``, ``/uav/trajectory``) and the metrics as JSON (``/metrics``). The file
    is written under a temporary name and renamed when complete. Releases the GIL.

    Raises:
        TypeError: ``result`` is neither a :class:`FlyResult` nor a :class:`Flight`.
        OSError: the file cannot be written.
    """

@final
class GeoFrame:
    """A geographic frame: WGS84 longitude, latitude and altitude of the local origin.

    Local ``x`` is east and ``y`` north in metres of the transverse Mercator centred on the origin
    (PROJ's ``+proj=tmerc +lat_0=LAT +lon_0=LON +k=1 +ellps=WGS84``); local ``z`` is the altitude
    minus the origin's, in the same vertical datum (height, not a tangent plane's ``z``).
    """

    def __new__(cls, lon: float, lat: float, alt: float = 0.0) -> "GeoFrame": ...
    @property
    def lon(self) -> float:
        """The origin's longitude, degrees."""
    @property
    def lat(self) -> float:
        """The origin's latitude, degrees."""
    @property
    def alt(self) -> float:
        """The origin's altitude, metres."""
    def with_alt(self, alt: float) -> "GeoFrame":
        """The same longitude and latitude at another altitude ``alt``, metres."""
    def to_local(self, lonlatalt: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Local ``(N, 3)`` points of ``(N, 3)`` rows ``(lon, lat, alt)``."""
    def to_geodetic(self, points: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """``(N, 3)`` rows ``(lon, lat, alt)`` of ``(N, 3)`` local points."""

@final
class Dem:
    """A digital elevation model: a single-band GeoTIFF (WGS84 or a UTM zone) or an SRTM ``.hgt``
    tile. Heights are exact at pixel centres and bilinear between them."""

    @staticmethod
    def load(path: Union[str, os.PathLike[str]], *, void_fill: Optional[float] = None) -> "Dem":
        """Reads a DEM; a height that needs a void raises unless ``void_fill`` is given."""
    @property
    def width(self) -> int:
        """Columns."""
    @property
    def height(self) -> int:
        """Rows."""
    @property
    def epsg(self) -> int:
        """EPSG code of the horizontal coordinates: 4326, 326zz or 327zz."""
    def heights_at(self, lonlat: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Terrain heights (metres) at ``(N, 2)`` rows ``(lon, lat)``."""
    def ground_z(self, frame: GeoFrame, xy: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Local ground ``z`` (metres) under ``(N, 2)`` local ``(x, y)`` points of ``frame``."""

def add_terrain(
    grid: VoxelGrid,
    dem: Dem,
    frame: GeoFrame,
    *,
    max_agl: Optional[float] = None,
    min_agl: Optional[float] = None,
    exempt: Optional[npt.ArrayLike] = None,
    exempt_radius: float = 20.0,
) -> tuple[VoxelGrid, dict[str, Any]]:
    """A copy of ``grid`` (local metres of ``frame``) with the ground of ``dem`` occupied, and the
    height rules above it blocked: cells above ``max_agl`` over the lowest ground of their square,
    and below ``min_agl`` over the highest, except within ``exempt_radius`` of the ``(N, 2)``
    ``exempt`` take-off and landing points. Conservative: no point of a free cell breaks a rule.
    The dict reports ``ground_min``, ``ground_max`` (local z) and the cells marked
    (``ground_cells``, ``floor_cells``, ``ceiling_cells``)."""

@final
class Zones:
    """Geographical zones from an ED-269 JSON file (``UASZoneVersion`` features: ``identifier``,
    ``restriction``, ``geometry`` volumes with ``uomDimensions``, ``lowerLimit``/``upperLimit``
    and their ``AGL``/``AMSL``/``WGS84`` references, a ``Polygon`` or ``Circle`` projection, and
    an optional ``applicability`` time window) or a GeoJSON ``FeatureCollection`` of polygons,
    each ``PROHIBITED``, with optional ``lower_m``/``upper_m`` properties (metres in the frame's
    vertical datum)."""

    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> "Zones":
        """Reads a zones file; a malformed one raises ``MapFormatError`` naming the feature and
        field."""
    @property
    def identifiers(self) -> list[str]:
        """The zones' identifiers, in file order."""
    @property
    def restrictions(self) -> list[str]:
        """Each zone's restriction: ``PROHIBITED``, ``REQ_AUTHORISATION``, ``CONDITIONAL`` or
        ``NO_RESTRICTION``."""
    def __len__(self) -> int: ...

def add_zones(
    grid: VoxelGrid,
    zones: Zones,
    frame: GeoFrame,
    *,
    authorised: Sequence[str] = (),
    window: Optional[tuple[Union[float, str], Union[float, str]]] = None,
    dem: Optional[Dem] = None,
) -> tuple[VoxelGrid, dict[str, Any]]:
    """A copy of ``grid`` (local metres of ``frame``) with every cell that a blocking zone's prism
    meets occupied. ``PROHIBITED`` zones block; ``REQ_AUTHORISATION`` zones block unless their
    identifier is in ``authorised``; ``CONDITIONAL`` and ``NO_RESTRICTION`` zones do not. With a
    ``window`` ``(start, end)`` (seconds since the Unix epoch or ISO 8601 strings) a time-limited
    zone blocks only if its applicability overlaps it; without one every zone applies. AGL limits
    need ``dem``. The dict reports ``blocking`` (identifiers of the blocking zones that reach the
    grid), ``not_blocking`` (a count), ``cells`` (cells newly blocked), ``conditional`` (a
    :class:`VoxelGrid` of ``grid``'s shape whose occupied cells meet an active ``CONDITIONAL``
    zone, conservatively like the blocking ones: pass it to ``Pipeline(..., conditional=...)`` to
    cost them) and ``conditional_zones`` (their identifiers)."""

def export_mission(
    path: Union[str, os.PathLike[str]],
    pipeline: Pipeline,
    result: PipelineResult,
    frame: GeoFrame,
    *,
    dem: Optional[Dem] = None,
    max_items: int = 500,
    tolerance: float = 1.0,
    acceptance_radius: float = 1.0,
    speed_step: float = 0.5,
    alt_frame: Literal["relative", "amsl", "terrain"] = "relative",
    end: Literal["hold", "land"] = "hold",
    zones: Optional[Zones] = None,
    authorised: Sequence[str] = (),
    window: Optional[tuple[Union[float, str], Union[float, str]]] = None,
) -> dict[str, Any]:
    """Writes ``result`` (a run of ``pipeline``, local metres of ``frame``) as a mission in the
    format of ``path``'s extension: ``.plan`` (QGroundControl), ``.waypoints`` or ``.txt``
    ("QGC WPL 110"), ``.kml`` or ``.geojson``.

    The curve is reduced to straight legs, each certified against the pipeline's obstacles with
    the UAV radius, none farther than ``tolerance`` metres from the curve. Items: a takeoff, speed
    changes where a leg's top speed changes by more than ``speed_step``, a waypoint per leg (its
    acceptance radius at most ``acceptance_radius``, smaller where the leg out has less room), and
    a hold or a landing at the goal. Altitudes are above home (``relative``), above mean sea level
    (``amsl``) or above the DEM's terrain (``terrain``, needs ``dem``). With ``zones``, the
    zones that block flight (``PROHIBITED``, and ``REQ_AUTHORISATION`` unless in ``authorised``)
    are written as exclusion geofences of a ``.plan``: circles as circles, polygons by their outer
    ring; with a ``window`` (as :func:`add_zones`) only the zones active during it.

    Returns ``items``, ``waypoints``, ``max_deviation``, ``min_clearance`` and ``tight_turns``.

    Raises:
        InvalidInputError: a bad setting; more items than ``max_items`` (the message names the
            smallest budget that holds the route); ``terrain`` without a DEM.
        CertificationError: a leg between two curve samples touches an obstacle.
    """

@final
class Intent:
    """A request for a flight: ``id``, ``start`` and ``goal`` (m), the earliest departure and an
    optional latest arrival (s, absolute), the vehicle's limits and a priority (carried into the
    reservation; requests are served in the order they arrive, whatever their priority)."""

    def __new__(
        cls,
        id: int,
        start: Sequence[float],
        goal: Sequence[float],
        earliest_departure_s: float,
        latest_arrival_s: Optional[float] = None,
        *,
        v_max_mps: float = 5.0,
        a_max_mps2: float = 2.0,
        priority: int = 0,
    ) -> Intent: ...
    @property
    def id(self) -> int:
        """The intent's id."""
    @property
    def start(self) -> tuple[float, float, float]:
        """The start, m."""
    @property
    def goal(self) -> tuple[float, float, float]:
        """The goal, m."""
    @property
    def earliest_departure_s(self) -> float:
        """The earliest departure, s."""
    @property
    def latest_arrival_s(self) -> Optional[float]:
        """The latest arrival, s, or None (departure at most ``max_delay_s`` late)."""
    @property
    def v_max_mps(self) -> float:
        """The speed limit, m/s."""
    @property
    def a_max_mps2(self) -> float:
        """The acceleration limit, m/s²."""
    @property
    def priority(self) -> int:
        """The priority."""

@final
class Reservation:
    """An accepted flight: a timed reference along straight legs (vertical climb, cruise,
    vertical descent; or, for a route searched around the accepted flights, lattice legs flown
    from rest to rest with hovers between them), at rest at its start before departure and at
    its goal after arrival."""

    @property
    def id(self) -> int:
        """The intent's id."""
    @property
    def departure_s(self) -> float:
        """Departure time, s."""
    @property
    def arrival_s(self) -> float:
        """Arrival time, s."""
    @property
    def delay_s(self) -> float:
        """Departure minus the earliest departure asked for, s."""
    @property
    def retime_factor(self) -> float:
        """How many times slower than its time-optimal profile it flies uniformly (1: not)."""
    @property
    def retime(self) -> Literal["none", "stretch", "uniform"]:
        """How it was re-timed: ``"stretch"`` flies at half ``v_max`` over ``slowed_m`` only,
        departure and route kept; ``"uniform"`` flies the whole route ``retime_factor`` slower."""
    @property
    def slowed_m(self) -> list[tuple[float, float]]:
        """The arc-length intervals ``(from_m, to_m)`` flown at half ``v_max``, sorted."""
    @property
    def added_time_s(self) -> float:
        """How much longer it flies than its route's time-optimal profile, s."""
    @property
    def routing(self) -> Literal["cruise", "sipp"]:
        """How its route was found: ``"cruise"`` (climb, straight cruise at ``altitude_m``,
        descend) or ``"sipp"`` (searched in space and time around the accepted flights: straight
        legs from rest to rest, hovering ``hover_s`` at their ends)."""
    @property
    def hover_s(self) -> list[float]:
        """Per vertex of ``route``, how long it hovers there before the next leg, s (empty for a
        cruise route)."""
    @property
    def altitude_m(self) -> float:
        """Its cruise altitude, m (a searched route's highest point)."""
    @property
    def length_m(self) -> float:
        """Length of its legs, m."""
    @property
    def solo_length_m(self) -> float:
        """Length of the route it would have flown alone, m."""
    @property
    def max_speed_mps(self) -> float:
        """Largest speed of its reference, m/s."""
    @property
    def route(self) -> npt.NDArray[np.float64]:
        """The legs' ends as an ``(M, 3)`` array: start, corners, goal."""
    def position(self, t_s: Union[float, npt.ArrayLike]) -> npt.NDArray[np.float64]:
        """Positions at absolute times ``t_s`` (any shape; a last axis of 3 is added): the start
        before departure and the goal after arrival."""
    def sample(self, dt_s: float) -> npt.NDArray[np.float64]:
        """Rows ``t, x, y, z`` every ``dt_s`` from departure, the arrival included: ``(N, 4)``."""

# One conflict interval and its closest approach (the least horizontal distance in it).
_ConflictDict = TypedDict(
    "_ConflictDict",
    {
        "start_s": float,
        "end_s": float,
        "kind": Literal["air", "pad"],
        "t_s": float,
        "a": tuple[float, float, float],
        "b": tuple[float, float, float],
        "horizontal_m": float,
        "vertical_m": float,
    },
)

def conflicts(a: Reservation, b: Reservation, *, separation_h_m: float = 10.0, separation_v_m: float = 5.0) -> list[_ConflictDict]:
    """Every interval in which ``a`` and ``b`` are closer than ``separation_h_m`` horizontally
    and ``separation_v_m`` vertically (minima enlarged by both tracks' deviation bounds). Exact:
    an empty list proves they keep the separation at every instant."""

@final
class Airspace:
    """The shared sky over one map (raw occupancy, no safety zone). Flights are accepted first
    come, first served, each proved separated from every flight accepted before it. Routes climb
    vertically to a cruise altitude above the obstacles (chosen by heading; the others are the
    alternatives), fly straight and descend; the slots tried are: as asked, delayed in
    ``delay_step_s`` steps up to ``max_delay_s``, from the earliest departure at half ``v_max``
    over stretches before its conflicts (time-optimal elsewhere), re-timed uniformly by each of
    ``retime_factors``, then the other cruise altitudes. Last, a route is searched in space and
    time around the accepted flights (safe-interval planning over a lattice ``sipp_spacing_m``
    by ``sipp_level_m``, at most ``sipp_max_expansions`` steps, 0: none), departing at most
    ``max_delay_s`` late; like every slot, it is accepted only when the exact solver proves it
    separated from every accepted flight."""

    def __new__(
        cls,
        grid: VoxelGrid,
        *,
        separation_h_m: float = 10.0,
        separation_v_m: float = 5.0,
        rest: Literal["pad", "hover"] = "pad",
        hold_s: float = 30.0,
        uav_radius_m: float = 0.5,
        cruise_altitudes_m: Optional[Sequence[float]] = None,
        delay_step_s: float = 10.0,
        max_delay_s: float = 900.0,
        retime_factors: Sequence[float] = (1.25, 1.5, 2.0),
        sipp_spacing_m: float = 10.0,
        sipp_level_m: float = 5.0,
        sipp_max_expansions: int = 1000,
    ) -> Airspace: ...
    @staticmethod
    def load(path: Union[str, os.PathLike[str]], grid: VoxelGrid) -> "Airspace":
        """Reads an airspace written by :meth:`save` (versioned JSON lines), bit for bit."""
    def save(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the airspace as versioned JSON lines."""
    def request(self, intent: Intent) -> Reservation:
        """Accepts the intent's first conflict-free slot.

        Raises:
            RefusedError: no slot is free (``reason`` ``"no_slot"``, ``"pad_occupied"`` or
                ``"no_route"``).
            InvalidInputError: the start or goal is outside the map or in an obstacle, a value
                is NaN, the id is taken, the limits are invalid.
        """
    def request_many(self, intents: Sequence[Intent]) -> list[Union[Reservation, DastarError]]:
        """:meth:`request` for every intent in order, the routes planned in parallel: per intent
        its ``Reservation`` or the exception ``request`` would have raised (returned, not
        raised). Equal to one-by-one calls."""
    def cancel(self, id: int) -> Reservation:
        """Removes the reservation with this id and returns it (``InvalidInputError`` for an
        unknown id)."""
    def reservations(self) -> list[Reservation]:
        """The accepted reservations, in acceptance order."""
    def conflicts_of(self, flight: Union[Reservation, Trajectory], *, departure_s: float = 0.0) -> dict[int, list[_ConflictDict]]:
        """The accepted flights ``flight`` conflicts with, by id. A ``Trajectory`` departs at
        ``departure_s`` and rests as this airspace's flights do."""
    def random_intents(
        self,
        count: int,
        *,
        seed: int = 0,
        window_s: float = 1800.0,
        min_distance_m: float = 500.0,
        height_m: float = 2.0,
        clearance_m: float = 2.0,
    ) -> list[Intent]:
        """Seeded random intents over this map (ids ``0..count``): origins and destinations at
        ``height_m``, at least ``min_distance_m`` apart and ``clearance_m`` from any obstacle,
        earliest departures uniform over ``[0, window_s]``."""
    def to_frame(self) -> Any:
        """A pandas ``DataFrame`` of the reservations, one row each in acceptance order."""
    def simulate(
        self,
        *,
        dt_s: float = 0.01,
        wind: Sequence[float] = (0.0, 0.0, 0.0),
        gust_rms_mps: float = 0.0,
        seed: int = 0,
    ) -> dict[str, Any]:
        """Flies every reservation with the quadrotor model and the trajectory follower on the
        airspace's clock and measures the flown separations: ``flights``, ``reached``,
        ``span_s``, ``flight_seconds``, ``closest`` (the pair closest horizontally while
        vertically within the minimum, a dict, or None) and ``losses`` (pairs that lost
        separation). ``wind`` (ENU, m/s) and ``gust_rms_mps`` are each at most 150 m/s, above
        any measured surface wind; stronger ones raise :class:`InvalidInputError`."""
    @property
    def cruise_altitudes_m(self) -> list[float]:
        """The cruise altitudes routes use, m."""
    def __len__(self) -> int: ...

class RefusedError(DastarError):
    """An airspace refused an intent; ``reason`` says why and ``id`` names the intent."""

    reason: Literal["no_slot", "pad_occupied", "no_route"]
    id: int

class DastarError(Exception):
    """Base class of the errors dastar_rs raises. A wrong argument type raises ``TypeError`` and
    an unreadable file the built-in ``OSError`` subclass instead."""

class InvalidInputError(DastarError, ValueError):
    """An argument is out of range: a wrong array shape, an empty grid, a NaN or infinite value,
    an invalid configuration, or a start or goal outside the map or inside an obstacle."""

class NoPathError(DastarError):
    """No path joins start and goal: they lie in different free components of the grid."""

class BudgetExhaustedError(DastarError):
    """The search expanded ``max_expansions`` nodes without reaching the goal. A path may still
    exist (a larger budget may find it), so this is not a :class:`NoPathError`."""

class MapFormatError(DastarError):
    """A map file is malformed; the message names the file and the 1-based line."""

class SceneGenerationError(DastarError):
    """``Scene.random_urban`` could not place the requested obstacles within ``max_attempts``
    draws."""

class CertificationError(DastarError):
    """No collision-free curve was found: the smoothed curve still touched an obstacle after
    raising the mobility setting ``alpha`` to its maximum and inserting control points. An
    uncertified curve is never returned."""

# Private, for the tests against pyproj: the projection `VoxelGrid.load` applies to lon/lat
# footprints.
def _project_lonlat(lon: float, lat: float, origin_lonlat: tuple[float, float]) -> tuple[float, float]:
    """Local ``(east, north)`` metres of WGS84 degrees, transverse Mercator on the origin."""

# Private, for `dastar_rs.sweep`: the statistics of the paper's tables as `dastar reproduce`
# computes them.
def _stats(values: Sequence[float]) -> Optional[tuple[float, float, float, int]]:
    """``(min, max, mean, count)`` of ``values``; None when there are none."""

def _table2_summary(
    obstacles: Sequence[int],
    algorithm: Sequence[str],
    time_ms: Sequence[Optional[float]],
    reduction_pct: Sequence[Optional[float]],
) -> list[dict[str, Any]]:
    """Table 2's rows from its runs, one per obstacle count in the order first seen: ``astar_ms``,
    ``dastar_ms`` and ``reduction_pct`` as ``(min, max, mean, count)`` over the runs that
    succeeded (None if none did), and ``astar_failures`` and ``dastar_failures``. A run whose
    ``time_ms`` is None failed."""

def _table4_summary(variant: str, outcomes: Sequence[str], metrics_json: str) -> dict[str, Any]:
    """Table 4's summary of one variant's flights: ``flown``, ``reached``,
    ``maps_with_violations``, ``time_inside_radius_s``, and per metric ``(min, max, mean,
    count)`` (None if no flight has it). ``metrics_json`` is a JSON list of the flights'
    ``Flight.metrics`` objects."""

@final
class OccupancyMap:
    """A probabilistic occupancy map with OctoMap's sensor model, updated by range scans.

    Each observed cell holds a log-odds value; a cell is unknown until a ray reaches it, then
    free or occupied (log-odds above ``logit(threshold)``). Cells are OctoMap's: the min corner
    is moved down to a whole number of cells from 0, so cell edges sit at multiples of
    ``resolution``. Storage is sparse (blocks of 16^3 cells allocated on first observation).
    """

    def __new__(
        cls,
        bounds: Sequence[SupportsFloat],
        resolution: float,
        *,
        prob_hit: float = 0.7,
        prob_miss: float = 0.4,
        clamp_min: float = 0.1192,
        clamp_max: float = 0.971,
        threshold: float = 0.5,
        max_range_m: Optional[float] = None,
        decay_per_s: float = 0.0,
    ) -> OccupancyMap:
        """An all-unknown map over ``bounds = (min_x, min_y, min_z, max_x, max_y, max_z)``
        (metres, widened outward onto OctoMap's lattice) with cells of ``resolution`` metres.

        The probabilities are OctoMap's settings and defaults. Points farther than
        ``max_range_m`` clear their ray up to that range and mark nothing occupied.
        ``decay_per_s`` (log-odds per second, off by default) fades occupied cells that are not
        re-observed; once one reaches the threshold it is unknown again, never free.

        Raises:
            InvalidInputError: bounds not finite or empty; a bad resolution; a probability
                outside (0, 1), ``clamp_min <= threshold <= clamp_max`` or
                ``prob_miss <= threshold < prob_hit`` violated; a bad range or decay; a map
                too large for its block table.
        """

    @staticmethod
    def load_octomap(path: Union[str, os.PathLike[str]]) -> OccupancyMap:
        """Reads an OctoMap ``.bt`` file into a map spanning its known leaves, at its
        resolution, with the default sensor model. Occupied leaves start at
        ``logit(clamp_max)``, free ones at ``logit(clamp_min)``, as OctoMap's ``readBinary``.

        Raises:
            MapFormatError: the file is not a valid ``.bt`` tree, or has no known cell.
            OSError: the file cannot be read.
        """

    def insert_scan(
        self,
        origin: _Point,
        points: npt.ArrayLike,
        *,
        time_s: Optional[float] = None,
    ) -> None:
        """Inserts one scan taken from sensor position ``origin``: an ``(N, 3)`` array of hit
        points (float64, world metres). Each ray clears the cells before its point's cell and
        marks that cell occupied; each cell changes once per scan, occupied winning over free,
        as OctoMap's ``insertPointCloud``. ``time_s`` (default: the latest scan's) drives decay
        and may not go backwards. Releases the GIL.

        Raises:
            InvalidInputError: ``points`` is not ``(N, 3)``; a point or the origin is not
                finite; ``time_s`` is earlier than the latest scan's.
        """

    def classify(self, points: npt.ArrayLike) -> npt.NDArray[np.int8]:
        """The class of the cell holding each of the ``(N, 3)`` points: -1 unknown (also
        outside the map), 0 free, 1 occupied."""

    def log_odds(self, points: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """The log-odds of the cell holding each of the ``(N, 3)`` points, NaN where
        unknown."""

    def to_grid(self, unknown: Literal["occupied", "free"] = "occupied") -> VoxelGrid:
        """The whole map as a ``VoxelGrid`` for planning, unknown cells occupied (the
        default: fly only where a sensor saw free space) or free.

        Raises:
            InvalidInputError: ``unknown`` is neither; the map has more cells than a grid
                holds (refused before allocating).
        """

    def save_octomap(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the observed cells as an OctoMap ``.bt`` file over their bounding box:
        free and occupied leaves, unknown cells absent, so the OctoMap library reads back the
        same classification. Releases the GIL.

        Raises:
            InvalidInputError: the observed box has more cells than a grid holds.
            MapFormatError: the box reaches past the tree's +-32768 cells per axis.
            OSError: the file cannot be written.
        """

    def observed(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int8]]:
        """The centres ``(M, 3)`` of the observed cells and their classes ``(M,)`` (0 free,
        1 occupied)."""

    @property
    def observed_cells(self) -> int:
        """Cells observed at least once and not forgotten by decay."""

    @property
    def memory_bytes(self) -> int:
        """Bytes the map holds: its block table and the blocks allocated so far."""

    @property
    def resolution(self) -> float:
        """Cell edge, metres."""

    @property
    def shape(self) -> tuple[int, int, int]:
        """Cells along x, y and z."""

    @property
    def origin(self) -> tuple[float, float, float]:
        """World position of the min corner, metres (a multiple of ``resolution``)."""

_World = Union[VoxelGrid, Scene, ObstacleWorld]
"""The true world a sensor scans: occupied cells, or a scene's or world's boxes (exact hits)."""

@final
class Scan:
    """One scan of a :class:`Lidar` or :class:`DepthCamera`.

    Ranges are distances along each ray from the sensor's position (for the depth camera too;
    :meth:`DepthCamera.z_depths` gives z-depths). A ray with no surface within the range limit
    has ``hit`` False, range equal to the limit, and no point.
    """

    @property
    def points(self) -> npt.NDArray[np.float64]:
        """The returns ``(N, 3)``, world ENU metres, one per ray with ``hit``, in ray order."""

    @property
    def ranges(self) -> npt.NDArray[np.float64]:
        """Each ray's range along the ray ``(R,)``, metres; the range limit where ``hit`` is
        False."""

    @property
    def hit(self) -> npt.NDArray[np.bool_]:
        """Whether each ray met a surface within the range limit ``(R,)``."""

    @property
    def origin(self) -> tuple[float, float, float]:
        """The sensor's position, metres."""

    @property
    def t(self) -> float:
        """The time the world was seen at, seconds."""

    def __len__(self) -> int:
        """The number of rays ``R``."""

@final
class Lidar:
    """A spinning multi-beam lidar; the defaults are a 16-beam unit's.

    Ray ``i`` is beam ``i // horizontal_samples`` (0 the lowest; beams evenly spaced over
    ``vertical_fov_deg``) at azimuth ``(i % horizontal_samples) * 360 / horizontal_samples``
    degrees from the sensor's forward axis toward its left. The sensor frame is x forward, y left,
    z up; the pose turns it by ``pitch_rad`` (positive nose up) and then ``yaw_rad`` (about world
    z, from +x toward +y). Range noise is Gaussian, drawn per ray from ``seed``, the scan time
    and the ray index, so a scan is the same for any thread count.

    Example::

        scene = ds.Scene((0, 0, 0, 40, 40, 20), [(20, 0, 0, 21, 40, 20)])
        scan = ds.Lidar().scan(scene, (10.0, 20.0, 5.0))
        scan.points.shape  # (returns, 3)
    """

    def __new__(
        cls,
        *,
        channels: int = 16,
        horizontal_samples: int = 1024,
        vertical_fov_deg: tuple[float, float] = (-15.0, 15.0),
        range_m: float = 100.0,
        noise_std_m: float = 0.0,
        seed: int = 0,
        rate_hz: float = 10.0,
    ) -> Lidar:
        """A lidar with these settings.

        Raises:
            InvalidInputError: no channels or samples, more than 2**24 rays, a field of view
                outside [-90, 90] degrees or reversed, a range or rate not finite and positive,
                a noise not finite and non-negative, a negative seed.
        """

    def scan(
        self,
        world: _World,
        position: _Point,
        *,
        yaw_rad: float = 0.0,
        pitch_rad: float = 0.0,
        t: float = 0.0,
    ) -> Scan:
        """One revolution of ``world`` from ``position`` at time ``t`` (seconds). Rays into a
        ``VoxelGrid`` stop at the first occupied cell and are clipped to the grid (each call
        first indexes the grid's occupied 8^3 blocks, which reads the whole grid once); rays
        into a ``Scene`` or ``ObstacleWorld`` hit its closed boxes exactly. Releases the GIL.

        Raises:
            InvalidInputError: the position, an angle or ``t`` is not finite.
            TypeError: ``world`` is not a VoxelGrid, Scene or ObstacleWorld.
        """

    def directions(self) -> npt.NDArray[np.float64]:
        """Unit ray directions in the sensor frame ``(R, 3)``, in ray order."""

    @property
    def channels(self) -> int:
        """Beams, stacked in elevation."""

    @property
    def horizontal_samples(self) -> int:
        """Rays per beam and revolution."""

    @property
    def vertical_fov_deg(self) -> tuple[float, float]:
        """Elevation of the lowest and the highest beam, degrees."""

    @property
    def range_m(self) -> float:
        """Range limit, metres."""

    @property
    def noise_std_m(self) -> float:
        """Standard deviation of the range noise, metres."""

    @property
    def seed(self) -> int:
        """Seed of the range noise."""

    @property
    def rate_hz(self) -> float:
        """Revolutions (scans) per second."""

    @property
    def ray_count(self) -> int:
        """Rays per scan, ``channels * horizontal_samples``."""

@final
class DepthCamera:
    """A pinhole depth camera looking along the sensor's forward axis (square pixels).

    Ray ``i`` goes through the centre of pixel ``(row, col) = divmod(i, width)``, row 0 at the
    top and column 0 at the left of the image. The range limit applies along each ray, and
    ``Scan.ranges`` are ray lengths; :meth:`z_depths` projects them on the optical axis. Frames
    and noise as for :class:`Lidar`.
    """

    def __new__(
        cls,
        *,
        width: int = 320,
        height: int = 240,
        horizontal_fov_deg: float = 90.0,
        range_m: float = 10.0,
        noise_std_m: float = 0.0,
        seed: int = 0,
        rate_hz: float = 30.0,
    ) -> DepthCamera:
        """A depth camera with these settings.

        Raises:
            InvalidInputError: a zero width or height, more than 2**24 pixels, a field of view
                outside (0, 180) degrees, a range or rate not finite and positive, a noise not
                finite and non-negative, a negative seed.
        """

    def scan(
        self,
        world: _World,
        position: _Point,
        *,
        yaw_rad: float = 0.0,
        pitch_rad: float = 0.0,
        t: float = 0.0,
    ) -> Scan:
        """One frame of ``world`` from ``position`` at time ``t`` (seconds), as
        :meth:`Lidar.scan`. Releases the GIL.

        Raises:
            InvalidInputError: the position, an angle or ``t`` is not finite.
            TypeError: ``world`` is not a VoxelGrid, Scene or ObstacleWorld.
        """

    def z_depths(self, scan: Scan) -> npt.NDArray[np.float64]:
        """The z-depth of each pixel of ``scan`` ``(R,)``, metres: its range times the cosine
        of its ray's angle to the optical axis.

        Raises:
            InvalidInputError: ``scan`` has another number of rays than this camera.
        """

    def directions(self) -> npt.NDArray[np.float64]:
        """Unit ray directions in the sensor frame ``(R, 3)``, in ray order."""

    @property
    def width(self) -> int:
        """Image width, pixels."""

    @property
    def height(self) -> int:
        """Image height, pixels."""

    @property
    def horizontal_fov_deg(self) -> float:
        """Horizontal field of view, degrees."""

    @property
    def vertical_fov_deg(self) -> float:
        """Vertical field of view, degrees."""

    @property
    def focal_length_px(self) -> float:
        """Focal length, pixels: ``width / 2 / tan(horizontal_fov / 2)``."""

    @property
    def range_m(self) -> float:
        """Range limit along each ray, metres."""

    @property
    def noise_std_m(self) -> float:
        """Standard deviation of the range noise, metres."""

    @property
    def seed(self) -> int:
        """Seed of the range noise."""

    @property
    def rate_hz(self) -> float:
        """Frames per second."""

    @property
    def ray_count(self) -> int:
        """Rays per scan, ``width * height``."""

@final
class ExploreResult:
    """An online flight (:func:`explore`): how it ended, the vehicle's states, every replan and
    the final belief map."""

    @property
    def outcome(self) -> Literal["reached", "held", "timed_out"]:
        """How the flight ended."""

    @property
    def reason(self) -> Optional[Literal["goal enclosed", "no route within budget", "no safe extension"]]:
        """Why the drone holds; None unless ``outcome == "held"``."""

    @property
    def flight(self) -> Flight:
        """The true vehicle's states; its metrics measure tracking against the committed
        trajectories as flown and clearance to the true world."""

    @property
    def metrics(self) -> dict[str, Any]:
        """``distance_m``, ``optimum_length_m``, ``distance_ratio``, ``min_clearance_m`` (to the
        true world, dense between states), ``min_mover_distance_m`` (one per mover),
        ``holding_s``, ``flight_time_s``, ``wall_s``, ``real_time_factor``."""

    @property
    def optimum_path(self) -> npt.NDArray[np.float64]:
        """The known-map optimum as ``(N, 3)`` points; empty when not computed."""

    @property
    def belief(self) -> OccupancyMap:
        """The belief map at the end."""

    def replans_frame(self) -> Any:
        """One row per replan as a pandas DataFrame: ``t_s``, ``reason``, ``commit``, ``hold``,
        the latencies ``sense_s``, ``map_update_s``, ``layer_update_s``, ``global_search_s``,
        ``path_generator_s``, ``total_s`` (wall seconds), ``committed_duration_s``,
        ``committed_length_m``, ``route_length_m``, ``observed_cells``."""

    def __len__(self) -> int: ...

def explore(
    world: Union[Scene, VoxelGrid],
    start: _Point,
    goal: _Point,
    *,
    sensor: Optional[Union[Lidar, DepthCamera]] = None,
    resolution_m: float = 1.0,
    replan_rate_hz: float = 10.0,
    horizon_m: float = 30.0,
    uav_radius_m: float = 0.5,
    tracking_margin_m: float = 0.3,
    map_range_m: float = 50.0,
    mover_speed_mps: float = 1.0,
    mover_horizon_s: float = 3.0,
    hold_patience_s: float = 10.0,
    max_time_s: float = 1200.0,
    goal_tolerance_m: float = 0.5,
    v_max_mps: float = 5.0,
    a_max_mps2: float = 2.0,
    compute_optimum: bool = True,
    mcap: Optional[Union[str, os.PathLike[str]]] = None,
) -> ExploreResult:
    """Flies from ``start`` to ``goal`` through ``world`` seeing it only through ``sensor``
    (``None``: the default 16-beam :class:`Lidar`): at every scan the belief map and the
    planner's layers are updated, a global route is planned on the belief with unknown space
    free, and a trajectory ending at rest in known-free space (unknown space occupied) is
    committed. A :class:`Scene` is voxelized at ``resolution_m`` and its movers move. With
    ``mcap``, the flight is also logged to that file for Foxglove, as ``dastar explore --out``
    writes it.

    Raises:
        InvalidInputError: a bad point or setting (the message names it).
        TypeError: a world or sensor of another type.
        OSError: the MCAP file cannot be created.
    """
