"""`dastar_rs.plot`: every figure renders under Agg to a PNG, returns its Figure, draws what it
was given and never calls show()."""

import doctest
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import dastar_rs as ds  # noqa: E402
from dastar_rs import plot, sweep  # noqa: E402

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)


@pytest.fixture(scope="module")
def scene() -> ds.Scene:
    return ds.Scene.random_urban(obstacles=10, seed=0)


@pytest.fixture(scope="module")
def flown(scene: ds.Scene) -> ds.FlyResult:
    return ds.fly(scene, START, GOAL, follower="trajectory")


@pytest.fixture(autouse=True)
def no_show(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("plot called show()")

    monkeypatch.setattr(plt, "show", refuse)
    monkeypatch.setattr(Figure, "show", refuse)


def png(fig: Figure, path: Path) -> np.ndarray:
    fig.savefig(path, dpi=60)
    image = plt.imread(path)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    return image


def test_run_draws_top_and_side_views_of_a_flight(flown: ds.FlyResult, scene: ds.Scene, tmp_path: Path) -> None:
    fig = plot.run(flown, scene=scene, title="seed 0")
    top, side = fig.axes
    labels = [line.get_label() for line in top.get_lines()]
    assert labels == ["raw path", "waypoints", "smoothed curve", "flown"]
    states = flown.flight.states
    np.testing.assert_array_equal(top.get_lines()[3].get_xydata(), states[:, :2])
    np.testing.assert_array_equal(side.get_lines()[3].get_xydata(), states[:, [0, 2]])
    assert len(top.patches) == len(scene) == len(side.patches)
    assert top.get_xlim() == (0.0, 60.0) and top.get_ylim() == (0.0, 50.0)
    image = png(fig, tmp_path / "run.png")
    assert image[..., :3].std() > 0.05  # not a blank canvas


def test_run_without_scene_draws_the_planning_grid_and_accepts_axes(scene: ds.Scene, tmp_path: Path) -> None:
    result = ds.plan_path(scene, START, GOAL)
    fig = plot.run(result)
    assert [line.get_label() for line in fig.axes[0].get_lines()] == ["raw path", "waypoints", "smoothed curve"]
    assert len(fig.axes[0].patches) == len(ds.ObstacleWorld.from_grid(result.raw.grid))
    png(fig, tmp_path / "plan.png")
    mine = Figure()
    ax = mine.subplots()
    assert plot.run(result.raw, ax) is mine and len(mine.axes) == 1
    with pytest.raises(TypeError, match="expected a FlyResult"):
        plot.run("not a run")


def test_explore_draws_what_the_drone_saw_its_track_and_the_latencies(tmp_path: Path) -> None:
    street = ds.Scene((0, 0, 0, 40, 20, 6), [(20, 0, 0, 21, 12, 6)])
    result = ds.explore(street, (5.5, 5.5, 3.5), (35.5, 5.5, 3.5), horizon_m=12.0, max_time_s=60.0)
    fig = plot.explore(result, world=street, title="street")
    top, latency = fig.axes
    lines = {line.get_label(): line for line in top.get_lines()}
    np.testing.assert_array_equal(lines["flown"].get_xydata(), result.flight.states[:, :2])
    np.testing.assert_array_equal(lines["known-map optimum"].get_xydata(), result.optimum_path[:, :2])
    assert len(top.patches) == 1
    # The columns image: the wall's columns were seen occupied, the street before it free.
    seen = top.get_images()[0].get_array()
    assert seen[5, 20] == 2 and seen[5, 10] == 1
    # One stacked band per latency stage, as high as each replan's total.
    assert len(latency.collections) == 5
    frame = result.replans_frame()
    top_edge = latency.collections[-1].get_paths()[0].vertices[:, 1].max()
    assert top_edge == pytest.approx(frame["total_s"].max() * 1e3, rel=1e-6)
    image = png(fig, tmp_path / "explore.png")
    assert image[..., :3].std() > 0.05
    with pytest.raises(TypeError, match="expected an ExploreResult"):
        plot.explore(ds.fly(street, (5.5, 5.5, 3.5), (35.5, 5.5, 3.5)))


def test_profile_draws_speed_and_acceleration_with_limits(flown: ds.FlyResult, tmp_path: Path) -> None:
    trajectory = flown.trajectory
    assert trajectory is not None
    fig = plot.profile(trajectory, v_max=5.0, a_max=2.0)
    speed_ax, accel_ax = fig.axes
    speed, limit = speed_ax.get_lines()
    np.testing.assert_allclose(speed.get_ydata(), np.linalg.norm(trajectory.velocity, axis=1))
    assert list(limit.get_ydata()) == [5.0, 5.0]
    assert max(speed.get_ydata()) <= 5.0 + 1e-6
    assert max(accel_ax.get_lines()[0].get_ydata()) <= 2.0 + 1e-6
    png(fig, tmp_path / "profile.png")
    flight_fig = plot.profile(flown.flight)
    assert len(flight_fig.axes[0].get_lines()) == 1  # no limits given, none drawn
    np.testing.assert_allclose(flight_fig.axes[0].get_lines()[0].get_xdata(), flown.flight.t)


def test_sweep_draws_means_with_confidence_bands(tmp_path: Path) -> None:
    df = sweep.run("plan", params={"obstacles": [5, 10, 15], "variant": ["astar", "dastar"]}, seeds=range(4), workers=1, progress=False)
    fig = plot.sweep(df, "obstacles", "expanded", hue="variant")
    ax = fig.axes[0]
    lines = ax.get_lines()
    assert [line.get_label() for line in lines] == ["variant=astar", "variant=dastar"]
    for line, variant in zip(lines, ["astar", "dastar"]):
        want = [sweep.ci95(df[(df.variant == variant) & (df.obstacles == o)].expanded)[0] for o in (5, 10, 15)]
        np.testing.assert_allclose(line.get_ydata(), want)
        np.testing.assert_array_equal(line.get_xdata(), [5, 10, 15])
    assert len(ax.collections) == 2  # the two bands
    png(fig, tmp_path / "sweep.png")
    categorical = plot.sweep(df, "variant", "length_m")
    assert [t.get_text() for t in categorical.axes[0].get_xticklabels()] == ["astar", "dastar"]
    with pytest.raises(ValueError, match="column 'nope'"):
        plot.sweep(df, "nope", "length_m")


def test_module_examples_run() -> None:
    for module in (plot, sweep):
        failures, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert tried > 0 and failures == 0, module.__name__


@pytest.mark.parametrize("module", [plot, sweep])
def test_every_public_object_has_a_docstring(module: object) -> None:
    for name in module.__all__:  # type: ignore[attr-defined]
        obj = getattr(module, name)
        if callable(obj) or isinstance(obj, type):
            assert (obj.__doc__ or "").strip(), f"{module.__name__}.{name}"  # type: ignore[attr-defined]
