"""Static figures with matplotlib: a run's top and side views, a speed profile, an online flight,
a study's metric.

Every function returns the :class:`matplotlib.figure.Figure` it drew on, never calls ``show()``
and works under the non-interactive Agg backend, so the figures can be restyled in Jupyter or
saved with ``fig.savefig("run.png")``.

>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import dastar_rs as ds
>>> from dastar_rs import plot
>>> scene = ds.Scene.random_urban(obstacles=10, seed=0)
>>> fig = plot.run(ds.fly(scene, (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)), scene=scene)
>>> len(fig.axes)
2

Requires matplotlib: ``pip install 'dastar-rs[plot]'``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Optional, Union

import numpy as np

try:
    # Figures are made without pyplot, so no backend is chosen or needed (saving uses Agg).
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle
except ImportError as _err:  # pragma: no cover - exercised in the wheel smoke test
    raise ImportError("dastar_rs.plot needs matplotlib: pip install 'dastar-rs[plot]'") from _err

import dastar_rs as ds

__all__ = ["explore", "profile", "run", "sweep"]

_OBSTACLE = "#9a9a9a"
_ZONE = "#d8d8d8"


def _obstacle_boxes(source: Any) -> tuple[np.ndarray, str]:
    """``(n, 6)`` boxes and a label from a Scene, an ObstacleWorld or a VoxelGrid."""
    if isinstance(source, ds.Scene):
        return source.boxes, "obstacles"
    if isinstance(source, ds.ObstacleWorld):
        return source.boxes, "obstacles"
    if isinstance(source, ds.VoxelGrid):
        return ds.ObstacleWorld.from_grid(source).boxes, "occupied cells"
    raise TypeError(f"scene: expected a Scene, ObstacleWorld or VoxelGrid, got {type(source).__name__}")


def _bounds_of_grid(grid: ds.VoxelGrid) -> tuple[float, ...]:
    o, r, (nx, ny, nz) = grid.origin, grid.resolution, grid.shape
    return (o[0], o[1], o[2], o[0] + nx * r, o[1] + ny * r, o[2] + nz * r)


def _lines(result: Any) -> tuple[list[tuple[str, np.ndarray, dict[str, Any]]], Optional[ds.VoxelGrid]]:
    """The polylines to draw (label, ``(N, 3)`` points, style) and the planning grid."""
    raw: Optional[ds.PlannedPath] = None
    curve: Optional[ds.NurbsCurve] = None
    flight: Optional[ds.Flight] = None
    waypoints: Optional[ds.Waypoints] = None
    if isinstance(result, ds.FlyResult):
        raw, curve, flight, waypoints = result.raw, result.curve, result.flight, result.waypoints
    elif isinstance(result, ds.PipelineResult):
        raw, curve, waypoints = result.raw, result.curve, result.waypoints
    elif isinstance(result, ds.PlannedPath):
        raw = result
    elif isinstance(result, ds.Flight):
        flight = result
    else:
        raise TypeError("result: expected a FlyResult, PipelineResult, Path or Flight, got " + type(result).__name__)
    lines: list[tuple[str, np.ndarray, dict[str, Any]]] = []
    if raw is not None:
        lines.append(("raw path", raw.points, {"color": "#e69628", "lw": 1.0}))
    if waypoints is not None:
        lines.append(("waypoints", waypoints.points, {"color": "#e69628", "ls": "none", "marker": "o", "ms": 3}))
    if curve is not None:
        lines.append(("smoothed curve", curve.sample_by_arc_length(400), {"color": "#c81e1e", "lw": 2.0}))
    if flight is not None:
        lines.append(("flown", flight.states[:, :3], {"color": "#14963c", "lw": 1.2, "ls": "--"}))
    return lines, (raw.grid if raw is not None else None)


def run(
    result: Union[ds.FlyResult, ds.PipelineResult, ds.PlannedPath, ds.Flight],
    ax: Optional[Union[Axes, Sequence[Axes]]] = None,
    *,
    scene: Optional[Union[ds.Scene, ds.ObstacleWorld, ds.VoxelGrid]] = None,
    title: Optional[str] = None,
) -> Figure:
    """The top (x–y) and side (x–z) views of a plan or flight, like ``dastar compare``'s
    ``flight.png``: the raw path, the waypoints and smoothed curve when there are any, and the
    flown track of a :class:`FlyResult` or :class:`Flight`.

    Obstacles are drawn from ``scene`` (a Scene, ObstacleWorld or raw VoxelGrid); without it,
    the inflated planning grid of the result (its safety zone included) is drawn as footprints.

    Args:
        result: what to draw.
        ax: two Axes (top, side) to draw into, or one Axes for the top view alone; None makes a
            new figure with both.
        scene: the obstacles.
        title: the figure's title.

    Returns:
        The Figure drawn on.
    """
    lines, grid = _lines(result)
    if ax is None:
        fig = Figure(figsize=(10, 7.5), layout="constrained")
        top, side = fig.subplots(2, 1, height_ratios=(3, 1.4))
        axes: list[Axes] = [top, side]
    elif isinstance(ax, Axes):
        axes = [ax]
    else:
        axes = list(ax)
        if len(axes) not in (1, 2):
            raise ValueError(f"ax: expected one or two Axes, got {len(axes)}")
    figure = axes[0].get_figure()
    if not isinstance(figure, Figure):
        raise ValueError("ax: the Axes belong to no figure")
    fig = figure

    boxes: Optional[np.ndarray] = None
    label = "obstacles"
    bounds: Optional[tuple[float, ...]] = None
    if scene is not None:
        boxes, label = _obstacle_boxes(scene)
        bounds = (
            tuple(scene.bounds) if isinstance(scene, ds.Scene) else (_bounds_of_grid(scene) if isinstance(scene, ds.VoxelGrid) else None)
        )
    elif grid is not None:
        boxes, label = ds.ObstacleWorld.from_grid(grid).boxes, "obstacles + safety zone"
    if bounds is None and grid is not None:
        bounds = _bounds_of_grid(grid)

    views = [((0, 1), "x (m)", "y (m)", "top view"), ((0, 2), "x (m)", "z (m)", "side view")]
    for axis, ((i, j), xlabel, ylabel, name) in zip(axes, views):
        if boxes is not None:
            colour = _OBSTACLE if scene is not None else _ZONE
            for n, b in enumerate(boxes):
                axis.add_patch(
                    Rectangle(
                        (b[i], b[j]), b[i + 3] - b[i], b[j + 3] - b[j],
                        facecolor=colour, edgecolor="#555555", lw=0.5, label=label if n == 0 else None,
                    )
                )  # fmt: skip
        for text, points, style in lines:
            axis.plot(points[:, i], points[:, j], label=text, **style)
        if bounds is not None:
            lo, hi = (min(bounds[i], float(np.min([p[:, i].min() for _, p, _ in lines] or [bounds[i]]))),
                      max(bounds[i + 3], float(np.max([p[:, i].max() for _, p, _ in lines] or [bounds[i + 3]]))))  # fmt: skip
            axis.set_xlim(lo, hi)
            lo, hi = (min(bounds[j], float(np.min([p[:, j].min() for _, p, _ in lines] or [bounds[j]]))),
                      max(bounds[j + 3], float(np.max([p[:, j].max() for _, p, _ in lines] or [bounds[j + 3]]))))  # fmt: skip
            axis.set_ylim(lo, hi)
        axis.set_aspect("equal", adjustable="box")
        axis.set_xlabel(xlabel)
        axis.set_ylabel(ylabel)
        axis.set_title(name, fontsize="medium")
    axes[0].legend(loc="upper left", fontsize="small", framealpha=0.9)
    if title is not None:
        fig.suptitle(title)
    return fig


def profile(
    trajectory: Union[ds.Trajectory, ds.Flight],
    ax: Optional[Sequence[Axes]] = None,
    *,
    v_max: Optional[float] = None,
    a_max: Optional[float] = None,
) -> Figure:
    """Speed and acceleration against time of a :class:`Trajectory` (its samples) or a
    :class:`Flight` (its logged velocity; acceleration by finite differences), with the limits
    ``v_max`` (m/s) and ``a_max`` (m/s²) drawn as dashed lines when given.

    Args:
        trajectory: what to draw.
        ax: two Axes (speed, acceleration); None makes a new figure.
        v_max: the speed limit to show.
        a_max: the acceleration limit to show.

    Returns:
        The Figure drawn on.
    """
    if isinstance(trajectory, ds.Trajectory):
        t = trajectory.t
        speed = np.linalg.norm(trajectory.velocity, axis=1)
        accel = np.linalg.norm(trajectory.acceleration, axis=1)
        name = "profile"
    elif isinstance(trajectory, ds.Flight):
        t = trajectory.t
        velocity = trajectory.states[:, 3:6]
        speed = np.linalg.norm(velocity, axis=1)
        accel = np.linalg.norm(np.gradient(velocity, t, axis=0), axis=1) if len(t) > 1 else np.zeros(len(t))
        name = "flight"
    else:
        raise TypeError(f"trajectory: expected a Trajectory or Flight, got {type(trajectory).__name__}")
    if ax is None:
        fig = Figure(figsize=(9, 5.5), layout="constrained")
        axes = list(fig.subplots(2, 1, sharex=True))
    else:
        axes = list(ax)
        if len(axes) != 2:
            raise ValueError(f"ax: expected two Axes, got {len(axes)}")
        figure = axes[0].get_figure()
        if not isinstance(figure, Figure):
            raise ValueError("ax: the Axes belong to no figure")
        fig = figure
    for axis, values, limit, label, unit in (
        (axes[0], speed, v_max, "speed", "m/s"),
        (axes[1], accel, a_max, "acceleration", "m/s²"),
    ):
        axis.plot(t, values, color="#1f5fa8", lw=1.4, label=f"{name} {label}")
        if limit is not None:
            if not math.isfinite(limit):
                raise ValueError(f"limit of {label}: expected a finite number, got {limit}")
            axis.axhline(limit, color="#c81e1e", ls="--", lw=1.0, label=f"limit {limit:g} {unit}")
        axis.set_ylabel(f"{label} ({unit})")
        axis.set_ylim(bottom=0.0)
        axis.grid(alpha=0.3)
        axis.legend(loc="lower center", fontsize="small")
    axes[1].set_xlabel("t (s)")
    return fig


def sweep(
    df: Any,
    x: str,
    y: str,
    hue: Optional[str] = None,
    ax: Optional[Axes] = None,
) -> Figure:
    """A study's metric ``y`` against parameter ``x`` (a :func:`dastar_rs.sweep.run` table):
    the mean over the rows at each ``x`` with its 95 % confidence band (Student's t), one line
    per value of ``hue``. Non-finite values (failed rows) are left out. A numeric ``x`` is drawn
    on a numeric axis; any other, in order of appearance.

    Returns:
        The Figure drawn on.
    """
    from dastar_rs.sweep import ci95

    for col in (x, y) + ((hue,) if hue is not None else ()):
        if col not in df.columns:
            raise ValueError(f"column {col!r} is not in the table (columns: {', '.join(map(str, df.columns))})")
    if ax is None:
        fig = Figure(figsize=(7, 4.5), layout="constrained")
        axis = fig.subplots()
    else:
        axis = ax
        figure = axis.get_figure()
        if not isinstance(figure, Figure):
            raise ValueError("ax: the Axes belong to no figure")
        fig = figure
    numeric = np.issubdtype(np.asarray(df[x]).dtype, np.number)
    categories = list(dict.fromkeys(df[x].tolist()))
    groups = [(None, df)] if hue is None else list(df.groupby(hue, sort=False))
    for key, group in groups:
        xs, means, halves = [], [], []
        for value in categories:
            mean, half, n = ci95(group.loc[group[x] == value, y].astype("float64"))
            if n == 0:
                continue
            xs.append(value if numeric else categories.index(value))
            means.append(mean)
            halves.append(0.0 if math.isnan(half) else half)
        m, h = np.asarray(means), np.asarray(halves)
        label = None if hue is None else f"{hue}={key[0] if isinstance(key, tuple) else key}"
        (line,) = axis.plot(xs, m, marker="o", ms=4, label=label)
        axis.fill_between(xs, m - h, m + h, color=line.get_color(), alpha=0.2, lw=0)
    if not numeric:
        axis.set_xticks(range(len(categories)), [str(c) for c in categories])
    axis.set_xlabel(x)
    axis.set_ylabel(f"{y} (mean ± 95 % CI)")
    axis.grid(alpha=0.3)
    if hue is not None:
        axis.legend(fontsize="small")
    return fig


_STAGES = (
    ("sense_s", "sense"),
    ("map_update_s", "map update"),
    ("layer_update_s", "layer update"),
    ("global_search_s", "global search"),
    ("path_generator_s", "path generator"),
)


def explore(
    result: ds.ExploreResult,
    ax: Optional[Sequence[Axes]] = None,
    *,
    world: Optional[Union[ds.Scene, ds.ObstacleWorld, ds.VoxelGrid]] = None,
    title: Optional[str] = None,
) -> Figure:
    """An online flight (:func:`dastar_rs.explore`), like ``dastar explore``'s ``explore.png``:
    the top view of the columns the drone saw (free only, or holding an occupied cell), the true
    obstacles when ``world`` is given, the known-map optimum and the flown track; below it, each
    replan's latency by stage over the flight.

    Args:
        result: the flight.
        ax: two Axes (top view, latencies) to draw into; None makes a new figure.
        world: the true obstacles (a Scene, ObstacleWorld or VoxelGrid), drawn as footprints.
        title: the figure's title.

    Returns:
        The Figure drawn on.
    """
    if not isinstance(result, ds.ExploreResult):
        raise TypeError(f"result: expected an ExploreResult, got {type(result).__name__}")
    if ax is None:
        fig = Figure(figsize=(9, 9), layout="constrained")
        top, lat = fig.subplots(2, 1, height_ratios=(3, 1))
    else:
        axes = list(ax)
        if len(axes) != 2:
            raise ValueError(f"ax: expected two Axes, got {len(axes)}")
        top, lat = axes
        figure = top.get_figure()
        if not isinstance(figure, Figure):
            raise ValueError("ax: the Axes belong to no figure")
        fig = figure

    belief = result.belief
    (ox, oy, _), r, (nx, ny, _) = belief.origin, belief.resolution, belief.shape
    centres, codes = belief.observed()
    # Per column: 0 unseen, 1 seen free only, 2 something occupied.
    seen = np.zeros((ny, nx), dtype=np.int8)
    i = np.clip(((centres[:, 0] - ox) / r).astype(np.int64), 0, nx - 1)
    j = np.clip(((centres[:, 1] - oy) / r).astype(np.int64), 0, ny - 1)
    np.maximum.at(seen, (j, i), (codes + 1).astype(np.int8))
    from matplotlib.colors import ListedColormap

    extent = (ox, ox + nx * r, oy, oy + ny * r)
    top.imshow(seen, origin="lower", extent=extent, cmap=ListedColormap(["#ffffff", "#cfe3f5", "#3b5b7a"]),
               vmin=0, vmax=2, interpolation="nearest")  # fmt: skip
    if world is not None:
        boxes, label = _obstacle_boxes(world)
        for n, b in enumerate(boxes):
            top.add_patch(
                Rectangle((b[0], b[1]), b[3] - b[0], b[4] - b[1], facecolor="none", edgecolor=_OBSTACLE,
                          lw=0.5, label="true " + label if n == 0 else None)
            )  # fmt: skip
    optimum = result.optimum_path
    if len(optimum):
        top.plot(optimum[:, 0], optimum[:, 1], color="#e69628", lw=1.2, ls="--", label="known-map optimum")
    flown = result.flight.states[:, :3]
    top.plot(flown[:, 0], flown[:, 1], color="#c81e1e", lw=1.5, label="flown")
    top.plot(*flown[0, :2], marker="o", color="#14963c", ls="none", label="start")
    top.plot(*flown[-1, :2], marker="s", color="#c81e1e", ls="none", label=f"end ({result.outcome})")
    top.set_xlim(extent[0], extent[1])
    top.set_ylim(extent[2], extent[3])
    top.set_aspect("equal", adjustable="box")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title("top view: light columns seen free, dark ones hold an occupied cell", fontsize="medium")
    top.legend(loc="upper left", fontsize="small", framealpha=0.9)

    frame = result.replans_frame()
    if len(frame):
        t = frame["t_s"].to_numpy()
        lat.stackplot(t, *[frame[col].to_numpy() * 1e3 for col, _ in _STAGES], labels=[name for _, name in _STAGES])
        lat.legend(loc="upper right", fontsize="small", ncol=3)
    lat.set_xlabel("t (s)")
    lat.set_ylabel("replan latency (ms)")
    lat.grid(alpha=0.3)
    if title is not None:
        fig.suptitle(title)
    return fig
