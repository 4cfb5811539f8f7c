"""time_optimal and trapezoidal: limits at every sample, rest at both ends, the convex profile
never slower than the baseline, consistency of the samples, and bad input."""

import inspect
import math
import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dastar_rs import InvalidInputError, NurbsCurve, Planner, Scene, Trajectory, time_optimal, trapezoidal

PROFILES = [time_optimal, trapezoidal]
TOL = 1e-6
SAMPLES = inspect.signature(time_optimal).parameters["samples"].default
MAX_SPACING_M = inspect.signature(time_optimal).parameters["max_spacing_m"].default


@pytest.fixture(scope="module")
def city_curve() -> NurbsCurve:
    """The smoothed Density-A* curve across the paper's city (seed 7)."""
    scene = Scene.random_urban(obstacles=10, seed=7)
    path = Planner(scene.voxelize(1.0).inflate(0.5), heuristic="density").plan((2.5, 2.5, 1.5), (57.5, 47.5, 1.5))
    waypoints = path.simplify()
    return NurbsCurve.from_waypoints(waypoints.points, waypoints.d_obs)


def line(length: float = 20.0) -> NurbsCurve:
    return NurbsCurve([[0, 0, 0], [length, 0, 0]], [1, 1], [0, 0, 1, 1], 1)


def check_limits(traj: Trajectory, v_max: float, a_max: float, norm: str = "euclidean") -> None:
    if norm == "euclidean":
        speed = np.linalg.norm(traj.velocity, axis=1)
        accel = np.linalg.norm(traj.acceleration, axis=1)
    else:
        speed = np.abs(traj.velocity).max(axis=1)
        accel = np.abs(traj.acceleration).max(axis=1)
    assert speed.max() <= v_max * (1 + TOL)
    assert accel.max() <= a_max * (1 + TOL)


def check_at_rest_at_both_ends(traj: Trajectory) -> None:
    np.testing.assert_allclose(traj.velocity[[0, -1]], 0.0, atol=1e-9)


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("norm", ["euclidean", "per_axis"])
def test_profiles_respect_limits_and_rest(city_curve: NurbsCurve, profile, norm: str) -> None:
    traj = profile(city_curve, v_max=5.0, a_max=2.0, norm=norm)
    assert isinstance(traj, Trajectory)
    # `samples` grid points at least, and more on a long curve: at most `max_spacing_m` apart.
    assert len(traj) == max(SAMPLES, math.ceil(city_curve.length() / MAX_SPACING_M) + 1)
    assert np.diff(traj.s).max() <= MAX_SPACING_M + 1e-9
    check_limits(traj, 5.0, 2.0, norm)
    check_at_rest_at_both_ends(traj)
    assert traj.t[0] == 0.0 and np.all(np.diff(traj.t) > 0)
    assert traj.duration_s == traj.t[-1]
    assert traj.max_speed_mps == pytest.approx(np.linalg.norm(traj.velocity, axis=1).max())
    assert traj.max_acceleration_mps2 == pytest.approx(np.linalg.norm(traj.acceleration, axis=1).max())
    # Samples are the curve evenly spaced in arc length.
    np.testing.assert_allclose(traj.s, np.linspace(0, city_curve.length(), len(traj)), rtol=1e-9, atol=1e-9)
    expected = city_curve.evaluate([city_curve.parameter_at_length(s) for s in traj.s])
    np.testing.assert_allclose(traj.position, expected, atol=1e-6)
    assert traj.position.shape == traj.velocity.shape == traj.acceleration.shape == (len(traj), 3)


@pytest.mark.parametrize("profile", PROFILES)
def test_samples_are_kinematically_consistent(city_curve: NurbsCurve, profile) -> None:
    """With the path acceleration constant on each interval, Δs = (ṡ_k + ṡ_{k+1}) Δt / 2 exactly,
    and the velocity is tangent to the curve."""
    traj = profile(city_curve)
    speed = np.linalg.norm(traj.velocity, axis=1)
    np.testing.assert_allclose(np.diff(traj.s), (speed[:-1] + speed[1:]) * np.diff(traj.t) / 2, rtol=1e-6)
    u = [city_curve.parameter_at_length(s) for s in traj.s]
    tangent = city_curve.derivative(u)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    moving = speed > 1e-6
    np.testing.assert_allclose(traj.velocity[moving], tangent[moving] * speed[moving, None], atol=1e-6)


def test_bang_coast_bang_on_a_straight_line() -> None:
    """20 m at v_max = 5, a_max = 2: 2.5 s up, 1.5 s cruising, 2.5 s down."""
    for profile in PROFILES:
        traj = profile(line(), v_max=5.0, a_max=2.0, samples=400)
        assert traj.duration_s == pytest.approx(6.5, rel=0.01)
        assert traj.max_speed_mps == pytest.approx(5.0, rel=1e-3)
    short = time_optimal(line(4.0), v_max=5.0, a_max=2.0, samples=400)
    # Too short to reach v_max: triangle, 2·√(L/a) = 2√2 s, peak √(aL) = 2√2 m/s.
    assert short.duration_s == pytest.approx(2 * math.sqrt(2), rel=0.01)
    assert short.max_speed_mps == pytest.approx(2 * math.sqrt(2), rel=0.01)


def test_straight_legs_come_to_rest_at_their_corner() -> None:
    """An L of two 10 m legs as a degree-1 curve: at rest at the corner, so twice the time of one
    10 m leg (2·√(10/2) s each, short of v_max = 5), and never faster than the corner allows."""
    legs = NurbsCurve([[0, 0, 1], [10, 0, 1], [10, 10, 1]], [1, 1, 1], [0, 0, 0.5, 1, 1], 1)
    traj = time_optimal(legs, v_max=5.0, a_max=2.0, samples=400)
    assert traj.duration_s == pytest.approx(2 * 2 * math.sqrt(5), rel=0.01)
    at_corner = np.argmin(np.linalg.norm(traj.position - [10.0, 0.0, 1.0], axis=1))
    assert np.linalg.norm(traj.velocity[at_corner]) < 0.1


@settings(max_examples=25)
@given(st.floats(0.5, 15.0), st.floats(0.3, 8.0), st.floats(0.0, 1.0), st.sampled_from(["euclidean", "per_axis"]))
def test_time_optimal_is_never_slower(city_curve: NurbsCurve, v_max: float, a_max: float, alpha: float, norm: str) -> None:
    points, d_obs = city_curve.control_points, np.zeros(len(city_curve.weights))
    curve = NurbsCurve.from_waypoints(points, d_obs, alpha=alpha)
    fast = time_optimal(curve, v_max=v_max, a_max=a_max, samples=80, norm=norm)
    slow = trapezoidal(curve, v_max=v_max, a_max=a_max, samples=80, norm=norm)
    assert fast.duration_s <= slow.duration_s * (1 + 1e-6)
    for traj in (fast, slow):
        check_limits(traj, v_max, a_max, norm)
        check_at_rest_at_both_ends(traj)
    # Nothing beats flying the whole length at top speed (√3 v_max diagonally, per axis).
    top_speed = v_max * (math.sqrt(3) if norm == "per_axis" else 1.0)
    assert fast.duration_s >= curve.length() / top_speed


def test_tighter_limits_take_longer(city_curve: NurbsCurve) -> None:
    base = time_optimal(city_curve, v_max=5.0, a_max=2.0).duration_s
    assert time_optimal(city_curve, v_max=2.0, a_max=2.0).duration_s > base
    assert time_optimal(city_curve, v_max=5.0, a_max=0.5).duration_s > base


def test_threads_share_a_curve(city_curve: NurbsCurve) -> None:
    """The solve releases the GIL; concurrent solves on one curve agree."""
    results: list[float] = []

    def work() -> None:
        results.append(time_optimal(city_curve).duration_s)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 4 and len(set(results)) == 1


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"v_max": 0.0}, r"invalid v_max: must be finite and positive, got 0"),
        ({"v_max": -1.0}, r"invalid v_max: .*got -1"),
        ({"v_max": math.nan}, r"invalid v_max"),
        ({"v_max": math.inf}, r"invalid v_max"),
        ({"a_max": 0.0}, r"invalid a_max"),
        ({"a_max": -2.0}, r"invalid a_max"),
        ({"samples": 2}, r"invalid samples: must be at least 3"),
        ({"samples": -5}, r"samples must be a whole number"),
        ({"norm": "max"}, r"invalid norm: must be one of 'euclidean', 'per_axis', got 'max'"),
        ({"max_spacing_m": 0.0}, r"invalid max_spacing_m: must be finite and positive, got 0"),
        ({"max_spacing_m": math.nan}, r"invalid max_spacing_m"),
        ({"max_spacing_m": 1e-12}, r"invalid max_spacing_m: .*more than 1000000 grid points"),
    ],
)
def test_invalid_limits(profile, kwargs: dict, message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        profile(line(), **kwargs)


@pytest.mark.parametrize("profile", PROFILES)
def test_wrong_argument_types(profile) -> None:
    with pytest.raises(TypeError):
        profile([[0, 0, 0], [1, 0, 0]])  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        profile(line(), 5.0, 2.0)  # type: ignore[misc]
