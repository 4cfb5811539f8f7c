"""The quadrotor simulation from Python: MATLAB's guidance model (NED), simulate with both
followers, the flight metrics, fly on a scene, and bad input."""

import math

import numpy as np
import pytest

import dastar_rs
from dastar_rs import Flight, FlyResult, GuidanceModel, InvalidInputError, NurbsCurve, VoxelGrid

METRIC_KEYS = {
    "distance_m",
    "reach_time_s",
    "max_speed_mps",
    "mean_speed_mps",
    "max_tracking_error_m",
    "rms_tracking_error_m",
    "min_clearance_m",
}

SQUARE = np.array([[0.0, 0.0, 2.0], [10.0, 0.0, 2.0], [10.0, 10.0, 2.0], [0.0, 10.0, 2.0]])

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)


@pytest.fixture(scope="module")
def scene() -> dastar_rs.Scene:
    return dastar_rs.Scene.random_urban(obstacles=10, seed=7)


@pytest.fixture(scope="module")
def curve() -> NurbsCurve:
    points = np.array([[0.0, 0.0, 2.0], [8.0, 0.0, 2.0], [12.0, 6.0, 3.0], [20.0, 8.0, 3.0]])
    return NurbsCurve.from_waypoints(points, np.zeros(len(points)), alpha=0.5)


def test_golden_matlab_example() -> None:
    """MATLAB's documentation example: roll pi/12, thrust 1 N, 0.1 kg, from rest, 3 s (NED)."""
    model = GuidanceModel()
    state = np.zeros(13)
    control = np.array([math.pi / 12, 0.0, 0.0, 1.0])
    for _ in range(300):
        state = model.step(state, control, 0.01)
    assert state.shape == (13,) and state.dtype == np.float64
    assert state[1] == pytest.approx(11.4, rel=0.03)
    assert state[2] == pytest.approx(0.64, rel=0.08)  # positive z: down in NED
    assert state[0] == pytest.approx(0.0, abs=1e-9)
    assert state[8] == pytest.approx(math.pi / 12, rel=1e-3)


def test_derivative_at_hover_is_still() -> None:
    model = GuidanceModel(mass_kg=0.5, gravity=9.81)
    state = np.zeros(13)
    state[12] = model.hover_thrust_n
    d = model.derivative(state, [0.0, 0.0, 0.0, model.hover_thrust_n])
    assert d.shape == (13,)
    np.testing.assert_allclose(d[3:6], 0.0, atol=1e-12)
    np.testing.assert_allclose(d, 0.0, atol=1e-12)


def test_derivative_falls_freely_without_thrust() -> None:
    d = GuidanceModel(gravity=9.81).derivative(np.zeros(13), np.zeros(4))
    assert d[5] == pytest.approx(9.81)  # NED: z grows downwards


def test_gains_change_the_model() -> None:
    control = [0.3, 0.0, 0.0, 1.0]
    slow = GuidanceModel(pd_roll=(100.0, 20.0)).derivative(np.zeros(13), control)
    fast = GuidanceModel().derivative(np.zeros(13), control)
    assert slow[9] == pytest.approx(100.0 * 0.3)
    assert fast[9] == pytest.approx(3402.97 * 0.3)


def test_simulate_flies_a_square_of_waypoints() -> None:
    flight = dastar_rs.simulate(SQUARE)
    assert isinstance(flight, Flight)
    assert flight.outcome == "reached"
    t, states = flight.t, flight.states
    assert t.shape == (len(flight),) and states.shape == (len(flight), 13)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    np.testing.assert_allclose(states[0, :3], SQUARE[0], atol=1e-9)
    assert np.linalg.norm(states[-1, :3] - SQUARE[-1]) <= 0.3
    assert flight.reach_time_s == pytest.approx(t[-1], abs=0.02)


def test_metrics_are_present_and_sane() -> None:
    flight = dastar_rs.simulate(SQUARE)
    m = flight.metrics
    assert METRIC_KEYS <= set(m)
    assert m["min_clearance_m"] is None
    # The triplet follower blends toward the next waypoint, cutting the 30 m polyline's corners.
    steps = np.linalg.norm(np.diff(flight.states[:, :3], axis=0), axis=1).sum()
    assert m["distance_m"] == pytest.approx(steps, rel=1e-6)
    assert 10.0 < m["distance_m"] <= 31.0
    assert 0.0 < m["mean_speed_mps"] <= m["max_speed_mps"] <= 5.5
    assert m["reach_time_s"] == flight.reach_time_s
    assert 0.0 <= m["rms_tracking_error_m"] <= m["max_tracking_error_m"] < 5.0
    speeds = np.linalg.norm(flight.states[:, 3:6], axis=1)
    assert m["max_speed_mps"] == pytest.approx(speeds.max(), rel=1e-6)


def test_trajectory_follower_reaches_the_end_of_a_curve(curve: NurbsCurve) -> None:
    flight = dastar_rs.simulate(curve, follower="trajectory")
    assert flight.outcome == "reached"
    last = flight.states[-1, :3]
    goal = np.array([20.0, 8.0, 3.0])
    assert np.linalg.norm(last - goal) <= 0.3, last
    profile = dastar_rs.time_optimal(curve)
    assert flight.reach_time_s <= 1.3 * profile.duration_s
    assert flight.metrics["max_tracking_error_m"] < 0.5


def test_triplet_follower_on_a_curve_and_a_trajectory(curve: NurbsCurve) -> None:
    assert dastar_rs.simulate(curve).outcome == "reached"
    profile = dastar_rs.time_optimal(curve)
    for follower in ("triplet", "trajectory"):
        flight = dastar_rs.simulate(profile, follower=follower)
        assert flight.outcome == "reached", follower


def test_a_short_time_limit_times_out() -> None:
    flight = dastar_rs.simulate(SQUARE, max_time_s=2.0)
    assert flight.outcome == "timed_out"
    assert flight.reach_time_s is None
    assert flight.t[-1] <= 2.0 + 1e-9


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: GuidanceModel().step(np.zeros(13), np.zeros(4), 0.0), "dt"),
        (lambda: GuidanceModel().step(np.zeros(13), np.zeros(4), -0.01), "dt"),
        (lambda: GuidanceModel().step(np.full(13, np.nan), np.zeros(4), 0.01), "state"),
        (lambda: GuidanceModel().derivative(np.zeros(12), np.zeros(4)), "state"),
        (lambda: GuidanceModel().derivative(np.zeros(13), np.zeros(3)), "control"),
        (lambda: GuidanceModel().derivative(np.zeros(13), [0, 0, np.nan, 0]), "control"),
        (lambda: GuidanceModel(mass_kg=0.0), "mass"),
        (lambda: dastar_rs.simulate(SQUARE, dt=0.0), "dt"),
        (lambda: dastar_rs.simulate(SQUARE, dt=-1.0), "dt"),
        (lambda: dastar_rs.simulate(SQUARE, max_time_s=0.0), "max_time_s"),
        (lambda: dastar_rs.simulate(np.zeros((0, 3))), "reference"),
        (lambda: dastar_rs.simulate([]), "reference"),
        (lambda: dastar_rs.simulate([[0.0, 0.0, np.nan], [1.0, 0.0, 0.0]]), "waypoints"),
        (lambda: dastar_rs.simulate(np.zeros((3, 2))), "reference"),
        (lambda: dastar_rs.simulate(SQUARE, follower="pid"), "follower"),
        (lambda: dastar_rs.simulate(SQUARE, follower="trajectory"), "trajectory"),
    ],
)
def test_bad_input_raises_invalid_input(call, needle: str) -> None:
    with pytest.raises(InvalidInputError, match=needle):
        call()


def test_a_non_numeric_reference_is_a_type_error() -> None:
    with pytest.raises(TypeError):
        dastar_rs.simulate("square")


@pytest.mark.parametrize("follower", ["triplet", "trajectory"])
def test_fly_smoothed_returns_every_stage_and_the_flight(scene, follower: str) -> None:
    run = dastar_rs.fly(scene, START, GOAL, follower=follower)
    assert isinstance(run, FlyResult)
    assert isinstance(run.raw, dastar_rs.PlannedPath)
    assert isinstance(run.waypoints, dastar_rs.Waypoints)
    assert isinstance(run.curve, NurbsCurve)
    assert run.certificate.ok
    assert isinstance(run.trajectory, dastar_rs.Trajectory)
    assert isinstance(run.pipeline, dastar_rs.PipelineResult)
    flight = run.flight
    assert flight.outcome == "reached"
    np.testing.assert_allclose(flight.states[-1, :3], GOAL, atol=0.3)
    m = flight.metrics
    assert METRIC_KEYS <= set(m)
    assert m["min_clearance_m"] is not None and m["min_clearance_m"] > 0.0
    assert m["max_tracking_error_m"] < 1.0


def test_fly_original_astar_flies_the_raw_path(scene) -> None:
    run = dastar_rs.fly(scene, START, GOAL, heuristic="euclidean", smooth=False)
    assert run.waypoints is None and run.curve is None
    assert run.certificate is None and run.trajectory is None and run.pipeline is None
    assert run.flight.outcome == "reached"
    np.testing.assert_allclose(run.raw.points[0], run.flight.states[0, :3], atol=1e-9)
    assert run.flight.metrics["min_clearance_m"] is not None
    smooth = dastar_rs.fly(scene, START, GOAL)
    assert smooth.curve.length() < run.raw.length_m
    assert len(run.raw.points) == len(run.raw)  # every node was a waypoint


def corridor_octomap(path) -> tuple:
    """An L-shaped corridor scanned into an OctoMap by the OctoMap library (pyoctomap): 0.08 m
    cells (as the library's own geb079 scan), free space 1.12 m wide and high inside occupied
    walls, the rest unknown (occupied on loading). Inflated by the 0.5 m radius only a tube of
    2 x 2 cells stays free, whose centres keep 2 cm beyond the radius."""
    import pyoctomap

    res = 0.08
    tree = pyoctomap.OcTree(res)
    free = set()
    for i in range(-7, 70):
        for j in range(-7, 7):
            for k in range(-7, 7):
                free.add((i, j, k))
    for i in range(56, 70):
        for j in range(-7, 70):
            for k in range(-7, 7):
                free.add((i, j, k))
    for i in range(-9, 72):
        for j in range(-9, 72):
            for k in range(-9, 9):
                p = (np.array([i, j, k]) + 0.5) * res
                tree.updateNode(p, (i, j, k) not in free)
    tree.writeBinary(str(path))
    # Cell centres at the tube's two ends.
    return (0.04, -0.04, -0.04), (5.0, 5.08, -0.04)


def test_fly_through_a_thin_corridor_of_a_real_octomap(tmp_path) -> None:
    start, goal = corridor_octomap(tmp_path / "corridor.bt")
    grid = VoxelGrid.load(str(tmp_path / "corridor.bt"))
    run = dastar_rs.fly(grid, start, goal)
    assert run.pipeline.form in ("smooth", "straight_legs")
    assert run.flight.outcome == "reached"
    m = run.flight.metrics
    assert m["min_clearance_m"] >= 0.5
    assert m["safety_violations"] == 0


def test_fly_on_a_raw_grid(scene) -> None:
    run = dastar_rs.fly(scene.voxelize(1.0), START, GOAL, smooth=False)
    assert run.flight.outcome == "reached"


def test_fly_bad_input(scene) -> None:
    with pytest.raises(InvalidInputError, match="follower"):
        dastar_rs.fly(scene, START, GOAL, follower="nope")
    with pytest.raises(InvalidInputError, match="smooth"):
        dastar_rs.fly(scene, START, GOAL, smooth=False, follower="trajectory")
    with pytest.raises(TypeError):
        dastar_rs.fly(scene, START, GOAL, no_such_option=1)
    with pytest.raises(TypeError):
        dastar_rs.fly("scene", START, GOAL)


# --- simulation settings (`**gains` of simulate, the simulation keys of fly's `**config`) -----

# A valid, non-default value for every simulation setting.
EVERY_SETTING = {
    "dt": 0.002,
    "max_time_s": 100.0,
    "log_every": 5,
    "goal_tolerance_m": 0.4,
    "goal_speed_mps": 0.6,
    "initial_state": np.r_[SQUARE[0], np.zeros(10)],
    "mass_kg": 0.2,
    "pd_roll": (3000.0, 110.0),
    "pd_pitch": (3000.0, 110.0),
    "p_yaw_rate": 1000.0,
    "p_thrust": 2000.0,
    "gravity": 9.8,
    "v_max_mps": 4.0,
    "kp_pos": 0.8,
    "r_reach_m": 1.5,
    "advance_near_aim": False,
    "waypoint_spacing_m": 2.0,
    "acceleration_feedforward": False,
    "pid": "default",
    "pid_kp": 2.5,
    "pid_ki": 0.4,
    "pid_kd": 0.01,
    "pid_integral_limit_mps2": 1.5,
    "pid_output_limit_mps2": 3.5,
    "pid_derivative_filter_s": 0.03,
    "max_tilt_rad": 0.4,
    "min_thrust_to_weight": 0.3,
    "max_thrust_to_weight": 1.8,
    "yaw": "hold",
    "yaw_rad": 0.1,
    "yaw_min_speed_mps": 0.4,
    "yaw_gain_per_s": 1.5,
    "max_yaw_rate_rad_s": 1.0,
    "wind_mps": (1.0, -2.0, 0.5),
    "gust_rms_mps": 0.5,
    "wind_seed": 3,
    "gust_length_m": 20.0,
    "gust_vertical_length_m": 3.0,
    "gust_speed_mps": 4.0,
    "drag_per_s": 0.2,
    "position_noise_m": 0.01,
    "velocity_noise_mps": 0.02,
    "noise_seed": 4,
}
TRIPLET_ONLY = {"r_reach_m", "advance_near_aim", "waypoint_spacing_m"}
TRAJECTORY_ONLY = {"acceleration_feedforward"}
CURVE_ONLY = {"waypoint_spacing_m"}  # and only with the triplet follower
FACE_VELOCITY_ONLY = {"yaw_min_speed_mps"}


def listed_settings() -> set[str]:
    """The settings the unknown-setting error lists."""
    with pytest.raises(InvalidInputError, match="unknown simulation setting 'no_such_gain'") as info:
        dastar_rs.simulate(SQUARE, no_such_gain=1.0)
    return set(str(info.value).split("the settings are ", 1)[1].split(", "))


def test_every_listed_setting_is_accepted() -> None:
    """The list in the error and the settings simulate takes are the same, and each is accepted
    (the tests below check the effect of the ones a short flight can show)."""
    assert listed_settings() == set(EVERY_SETTING)
    explicit = {"dt", "max_time_s"}  # named parameters of simulate, settings in fly's **config
    for key, value in EVERY_SETTING.items():
        if key in explicit:
            continue
        follower = "trajectory" if key in TRAJECTORY_ONLY else "triplet"
        reference = NurbsCurve.from_waypoints(SQUARE[:2], np.zeros(2))
        if key not in CURVE_ONLY:
            reference = dastar_rs.time_optimal(reference)
        extra = {"yaw": "face_velocity"} if key in FACE_VELOCITY_ONLY else {}
        flight = dastar_rs.simulate(reference, follower=follower, max_time_s=1.0, **{key: value}, **extra)
        assert len(flight) > 1, key


def test_a_lower_speed_limit_flies_slower() -> None:
    fast = dastar_rs.simulate(SQUARE)
    slow = dastar_rs.simulate(SQUARE, v_max_mps=2.0)
    assert slow.outcome == fast.outcome == "reached"
    assert fast.metrics["max_speed_mps"] > 4.5
    assert slow.metrics["max_speed_mps"] < 2.2  # the command is clamped at 2 m/s
    assert slow.reach_time_s > 1.2 * fast.reach_time_s


def test_the_speed_limit_of_the_trajectory_follower(curve: NurbsCurve) -> None:
    """`v_max_mps` belongs to the active follower: here it clips the trajectory's own speed."""
    free = dastar_rs.simulate(curve, follower="trajectory")
    clipped = dastar_rs.simulate(curve, follower="trajectory", v_max_mps=1.0)
    assert free.metrics["max_speed_mps"] > 4.5
    assert clipped.metrics["max_speed_mps"] < 0.4 * free.metrics["max_speed_mps"]
    assert clipped.reach_time_s > 3.0 * free.reach_time_s
    assert clipped.metrics["max_tracking_error_m"] > free.metrics["max_tracking_error_m"]
    # The feed-forward shrinks with the clamped command, so the speed stays at the limit with
    # it as without it.
    assert clipped.metrics["max_speed_mps"] < 1.1
    plain = dastar_rs.simulate(curve, follower="trajectory", v_max_mps=1.0, acceleration_feedforward=False)
    assert plain.metrics["max_speed_mps"] < 1.1


def test_the_paper_pid_preset_and_its_refinement() -> None:
    ours = dastar_rs.simulate(SQUARE)
    paper = dastar_rs.simulate(SQUARE, pid="paper", max_time_s=30.0)
    # The paper's gains are far too soft for this vehicle (see PidGains::paper): it overshoots.
    assert paper.metrics["max_tracking_error_m"] > 2.0 * ours.metrics["max_tracking_error_m"]
    # pid_* refine the preset whatever the keyword order: these are our default gains again.
    for gains in (
        {"pid": "paper", "pid_kp": 3.0, "pid_ki": 0.5, "pid_kd": 0.0},
        {"pid_kp": 3.0, "pid_ki": 0.5, "pid_kd": 0.0, "pid": "paper"},
    ):
        np.testing.assert_array_equal(dastar_rs.simulate(SQUARE, **gains).states, ours.states)
    np.testing.assert_array_equal(dastar_rs.simulate(SQUARE, pid="default").states, ours.states)


def test_the_advertised_defaults_are_the_defaults(curve: NurbsCurve) -> None:
    """Spelling out the documented defaults changes nothing."""
    triplet = {
        "log_every": 10,
        "goal_tolerance_m": 0.3,
        "goal_speed_mps": 0.5,
        "initial_state": None,
        "mass_kg": 0.1,
        "pd_roll": (3402.97, 116.67),
        "pd_pitch": (3402.97, 116.67),
        "p_yaw_rate": 1950.0,
        "p_thrust": 3900.0,
        "gravity": 9.81,
        "v_max_mps": 5.0,
        "kp_pos": 0.7,
        "r_reach_m": 2.0,
        "advance_near_aim": True,
        "pid": "default",
        "pid_kp": 3.0,
        "pid_ki": 0.5,
        "pid_kd": 0.0,
        "pid_integral_limit_mps2": 2.0,
        "pid_output_limit_mps2": 4.0,
        "pid_derivative_filter_s": 0.02,
        "max_tilt_rad": math.radians(30.0),
        "min_thrust_to_weight": 0.2,
        "max_thrust_to_weight": 2.0,
        "yaw": "hold",
        "yaw_rad": 0.0,
        "yaw_gain_per_s": 2.0,
        "max_yaw_rate_rad_s": 1.5,
    }
    np.testing.assert_array_equal(dastar_rs.simulate(SQUARE, **triplet).states, dastar_rs.simulate(SQUARE).states)
    np.testing.assert_array_equal(
        dastar_rs.simulate(curve, follower="triplet", waypoint_spacing_m=1.0).states, dastar_rs.simulate(curve, follower="triplet").states
    )
    trajectory = {"v_max_mps": 8.0, "kp_pos": 2.0, "acceleration_feedforward": True}
    np.testing.assert_array_equal(
        dastar_rs.simulate(curve, follower="trajectory", **trajectory).states,
        dastar_rs.simulate(curve, follower="trajectory").states,
    )


def test_vehicle_log_and_initial_state_settings() -> None:
    every_step = dastar_rs.simulate(SQUARE, log_every=1, dt=0.002, max_time_s=1.0)
    np.testing.assert_allclose(np.diff(every_step.t), 0.002, rtol=1e-9)
    heavy = dastar_rs.simulate(SQUARE, mass_kg=0.5, max_time_s=1.0)
    assert heavy.states[0, 12] == pytest.approx(0.5 * 9.81)  # hover thrust, N
    moving = np.r_[SQUARE[0], [1.0, -2.0, 0.5], np.zeros(7)]
    flight = dastar_rs.simulate(SQUARE, initial_state=moving, max_time_s=1.0)
    np.testing.assert_allclose(flight.states[0], moving, atol=1e-12)


def test_yaw_policies() -> None:
    held = dastar_rs.simulate(SQUARE, yaw_rad=1.0)
    assert held.states[0, 6] == 1.0  # the initial hover already holds it
    np.testing.assert_allclose(held.states[:, 6], 1.0, atol=0.1)  # the Euler coupling in turns
    facing = dastar_rs.simulate(SQUARE, yaw="face_velocity").states
    moving = np.hypot(facing[:, 3], facing[:, 4]) > 1.0
    heading = np.arctan2(facing[moving, 4], facing[moving, 3])
    lag = np.abs(np.angle(np.exp(1j * (facing[moving, 6] - heading))))
    assert np.median(lag) < 0.3  # the yaw loop (2 /s, at most 1.5 rad/s) follows with a lag
    assert abs(np.angle(np.exp(1j * (facing[-1, 6] - math.pi)))) < 0.3  # the last leg flies west


@pytest.mark.parametrize(
    ("gains", "message"),
    [
        ({"pid_kp": -1.0}, r"^invalid pid_kp: must be finite and non-negative, got -1$"),
        ({"pid_output_limit_mps2": 0.0}, r"^invalid pid_output_limit_mps2: "),
        ({"v_max_mps": 0.0}, r"^invalid v_max_mps: must be finite and positive, got 0$"),
        ({"kp_pos": math.nan}, r"^invalid kp_pos: "),
        ({"r_reach_m": -2.0}, r"^invalid r_reach_m: "),
        ({"mass_kg": 0.0}, r"^invalid mass_kg: "),
        ({"gravity": -9.81}, r"^invalid gravity: "),
        ({"pd_roll": (1.0, -1.0)}, r"^invalid pd_roll\[1\]: "),
        ({"pd_pitch": (1.0,)}, r"^pd_pitch must have 2 elements, got 1$"),
        ({"max_tilt_rad": 2.0}, r"^invalid max_tilt_rad: must be in \(0, π/2\), got 2$"),
        ({"max_thrust_to_weight": 0.1}, r"^invalid max_thrust_to_weight: "),
        ({"yaw_rad": math.inf}, r"^invalid yaw_rad: "),
        ({"goal_tolerance_m": 0.0}, r"^invalid goal_tolerance_m: "),
        ({"log_every": 0}, r"^invalid log_every: must be at least 1, got 0$"),
        ({"log_every": -1}, r"^log_every must be a whole number ≥ 0 in range, got -1$"),
        ({"log_every": 2**70}, rf"^log_every must be a whole number ≥ 0 in range, got {2**70}$"),
        ({"pid_ki": 10**400}, r"^invalid pid_ki: out of range"),
        ({"initial_state": np.zeros(12)}, r"^initial_state must have 13 elements, got 12$"),
        ({"initial_state": np.full(13, np.nan)}, r"^initial_state\[0\] must be finite"),
        ({"pid": "matlab"}, r"^pid must be one of \[\"default\", \"paper\"\], got 'matlab'$"),
        ({"yaw": "north"}, r"^yaw must be one of \[\"hold\", \"face_velocity\"\], got 'north'$"),
        ({"yaw_min_speed_mps": 1.0}, r"^yaw_min_speed_mps is a setting of yaw='face_velocity', but this flight uses yaw='hold'$"),
        ({"yaw": "face_velocity", "yaw_rad": 1.0}, r"^yaw_rad is a setting of yaw='hold'"),
        (
            {"acceleration_feedforward": False},
            r"^acceleration_feedforward is a setting of follower='trajectory', but this flight uses follower='triplet'$",
        ),
        ({"Pid_kp": 1.0}, r"^unknown simulation setting 'Pid_kp'; the settings are dt, max_time_s, .*pid_kp"),
    ],
)
def test_bad_settings_name_the_key(gains: dict, message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        dastar_rs.simulate(SQUARE, **gains)


def test_triplet_settings_with_the_trajectory_follower(curve: NurbsCurve) -> None:
    for key, value in (("r_reach_m", 1.0), ("advance_near_aim", False)):
        with pytest.raises(
            InvalidInputError, match=rf"^{key} is a setting of follower='triplet', but this flight uses follower='trajectory'$"
        ):
            dastar_rs.simulate(curve, follower="trajectory", **{key: value})


@pytest.mark.parametrize(
    ("gains", "message"),
    [
        ({"pid_kp": "fast"}, "pid_kp must be a number, got str"),
        ({"pd_roll": "stiff"}, "pd_roll must hold real numbers"),
        ({"advance_near_aim": 1}, "advance_near_aim must be True or False, got int"),
        ({"pid": 1}, "pid must be a string, got int"),
        ({"log_every": 2.5}, "log_every must be an integer, got float"),
    ],
)
def test_settings_of_the_wrong_type_name_the_key(gains: dict, message: str) -> None:
    with pytest.raises(TypeError, match=message):
        dastar_rs.simulate(SQUARE, **gains)


# --- the triplet follower's waypoint spacing along a curve ------------------------------------


def test_a_wider_waypoint_spacing_flies_the_curve_faster(curve: NurbsCurve) -> None:
    """The triplet follower aims at waypoints ahead of it: farther apart, they let it keep more
    of its speed through the turns (and cut them more)."""
    default = dastar_rs.simulate(curve, follower="triplet")
    wide = dastar_rs.simulate(curve, follower="triplet", waypoint_spacing_m=4.0)
    dense = dastar_rs.simulate(curve, follower="triplet", waypoint_spacing_m=0.25)
    assert wide.outcome == default.outcome == dense.outcome == "reached"
    assert wide.reach_time_s < 0.85 * default.reach_time_s
    assert dense.reach_time_s > 1.1 * default.reach_time_s
    assert wide.metrics["max_tracking_error_m"] > default.metrics["max_tracking_error_m"]
    assert dastar_rs.simulate(curve, follower="triplet", waypoint_spacing_m=0.01).outcome == "reached"  # the minimum


def test_fly_spaces_the_waypoints_along_the_certified_curve(scene) -> None:
    default = dastar_rs.fly(scene, START, GOAL, follower="triplet")
    wide = dastar_rs.fly(scene, START, GOAL, follower="triplet", waypoint_spacing_m=3.0)
    assert wide.flight.outcome == default.flight.outcome == "reached"
    assert wide.flight.reach_time_s < 0.9 * default.flight.reach_time_s


@pytest.mark.parametrize("spacing", [0.0, 0.005, -1.0, math.nan, math.inf])
def test_a_bad_waypoint_spacing_names_the_key(curve: NurbsCurve, spacing: float) -> None:
    with pytest.raises(InvalidInputError, match=r"^invalid waypoint_spacing_m: must be a finite number of metres ≥ 0\.01, got "):
        dastar_rs.simulate(curve, follower="triplet", waypoint_spacing_m=spacing)


def test_a_waypoint_spacing_of_the_wrong_type_names_the_key(curve: NurbsCurve) -> None:
    with pytest.raises(TypeError, match="^waypoint_spacing_m must be a number, got str$"):
        dastar_rs.simulate(curve, follower="triplet", waypoint_spacing_m="wide")


def test_a_waypoint_spacing_without_a_curve_is_refused(curve: NurbsCurve, scene) -> None:
    """Waypoints flown as given, or the trajectory follower, would ignore it."""
    not_along_a_curve = r"^waypoint_spacing_m spaces the triplet follower's waypoints along a curve .*, but this flight flies "
    with pytest.raises(InvalidInputError, match=not_along_a_curve + "a waypoint array"):
        dastar_rs.simulate(SQUARE, waypoint_spacing_m=2.0)
    with pytest.raises(InvalidInputError, match=not_along_a_curve + "a Trajectory's samples"):
        dastar_rs.simulate(dastar_rs.time_optimal(curve), follower="triplet", waypoint_spacing_m=2.0)
    with pytest.raises(InvalidInputError, match=not_along_a_curve + r"the raw path nodes \(smooth=False\)"):
        dastar_rs.fly(scene, START, GOAL, smooth=False, waypoint_spacing_m=2.0)
    other_follower = r"^waypoint_spacing_m is a setting of follower='triplet', but this flight uses follower='trajectory'$"
    with pytest.raises(InvalidInputError, match=other_follower):
        dastar_rs.simulate(curve, follower="trajectory", waypoint_spacing_m=2.0)
    with pytest.raises(InvalidInputError, match=other_follower):
        dastar_rs.fly(scene, START, GOAL, follower="trajectory", waypoint_spacing_m=2.0)


def test_fly_takes_the_triplet_reach_and_supervisor_settings(scene) -> None:
    def flown(**reach: object) -> dict:
        return dastar_rs.fly(scene, START, GOAL, follower="triplet", **reach).flight.metrics

    default = flown()
    # The documented defaults, spelled out, give the same flight bit for bit.
    assert flown(triplet_reach="clearance", reach_gain=3.0, reach_min_m=0.1, slack_speed_gain=1.0, slack_speed_min_mps=0.3) == default
    # Without the supervisor the flight is faster; a stricter one is slower, a looser one faster.
    unsupervised = flown(slack_speed_gain=0.0)
    assert unsupervised["reach_time_s"] < default["reach_time_s"]
    assert flown(slack_speed_gain=0.5)["reach_time_s"] > default["reach_time_s"]
    assert flown(slack_speed_min_mps=0.6)["reach_time_s"] < default["reach_time_s"]
    # The reach radius: a smaller gain or a larger minimum flies differently.
    assert flown(reach_gain=1.0) != default
    assert flown(reach_min_m=0.5) != default
    # The paper's fixed reach is another flight again.
    fixed = flown(triplet_reach="fixed")
    assert fixed != default and fixed != unsupervised
    for bad, needle in [
        (dict(triplet_reach="nope"), "triplet_reach must be one of"),
        (dict(triplet_reach="fixed", reach_gain=2.0), "reach_gain applies to triplet_reach='clearance'"),
        (dict(slack_speed_gain=0.0, slack_speed_min_mps=0.2), "slack_speed_min_mps applies only"),
        (dict(reach_gain=-1.0), "reach_gain must be finite and positive, got -1"),
        (dict(reach_min_m=0.0), "reach_min_m must be finite and positive"),
        (dict(slack_speed_gain=float("inf")), "slack_speed_gain must be finite and non-negative"),
        (dict(slack_speed_min_mps=float("nan")), "slack_speed_min_mps must be finite and positive"),
    ]:
        with pytest.raises(InvalidInputError, match=needle):
            flown(**bad)
    with pytest.raises(InvalidInputError, match="reach_min_m applies to follower='triplet' only"):
        dastar_rs.fly(scene, START, GOAL, follower="trajectory", reach_min_m=0.2)
    with pytest.raises(InvalidInputError, match="triplet_reach applies to follower='triplet' only"):
        dastar_rs.fly(scene, START, GOAL, triplet_reach="fixed")
    with pytest.raises(TypeError):
        flown(reach_gain="3")


def test_fly_passes_simulation_settings_through(scene) -> None:
    run = dastar_rs.fly(scene, START, GOAL, max_time_s=1.0)
    assert run.flight.outcome == "timed_out"
    assert run.flight.t[-1] <= 1.0 + 1e-9
    fine = dastar_rs.fly(scene, START, GOAL, smooth=False, heuristic="euclidean", dt=0.0005, log_every=2)
    np.testing.assert_allclose(np.diff(fine.flight.t[:-1]), 0.001, rtol=1e-9)
    slow = dastar_rs.fly(scene, START, GOAL, v_max_mps=2.0, alpha=0.3)  # a pipeline key beside it
    assert slow.flight.outcome == "reached"
    assert slow.flight.metrics["max_speed_mps"] < 2.2
    assert slow.pipeline.alpha_used >= 0.3


def test_fly_checks_simulation_settings_before_planning(scene) -> None:
    with pytest.raises(InvalidInputError, match=r"^invalid pid_kd: "):
        dastar_rs.fly(scene, START, GOAL, pid_kd=-0.1)
    with pytest.raises(InvalidInputError, match=r"^invalid dt: "):
        dastar_rs.fly(scene, START, GOAL, dt=0.5)
    with pytest.raises(InvalidInputError, match="acceleration_feedforward is a setting of follower='trajectory'"):
        dastar_rs.fly(scene, START, GOAL, smooth=False, acceleration_feedforward=False)
    with pytest.raises(InvalidInputError, match="r_reach_m is a setting of follower='triplet'"):
        dastar_rs.fly(scene, START, GOAL, follower="trajectory", r_reach_m=1.0)


def test_reprs_print_python_values() -> None:
    assert "reach_time_s=None" in repr(dastar_rs.simulate(SQUARE, max_time_s=1.0))
    flight = dastar_rs.simulate(SQUARE)
    assert f"reach_time_s={flight.reach_time_s!r}" in repr(flight)


# --- default follower, safety metrics, wind and noise ----------------------------------------


def test_the_default_follower_is_the_trajectory_one_where_there_is_a_profile(curve: NurbsCurve) -> None:
    np.testing.assert_array_equal(dastar_rs.simulate(curve).states, dastar_rs.simulate(curve, follower="trajectory").states)
    # A bare waypoint array has no timing: the triplet follower.
    np.testing.assert_array_equal(dastar_rs.simulate(SQUARE).states, dastar_rs.simulate(SQUARE, follower="triplet").states)


def test_fly_reports_the_safety_metrics(scene) -> None:
    run = dastar_rs.fly(scene, START, GOAL)
    m = run.flight.metrics
    assert m["uav_radius_m"] == 0.5
    assert m["safety_violations"] == 0 and m["time_inside_radius_s"] == 0.0
    assert m["min_clearance_m"] >= m["clearance_lower_bound_m"] >= 0.5
    assert 0.0 < m["log_spacing_m"] < 0.1
    # The default is the trajectory follower on the time-optimal profile.
    traj = dastar_rs.fly(scene, START, GOAL, follower="trajectory")
    np.testing.assert_array_equal(run.flight.states, traj.flight.states)
    triplet = dastar_rs.fly(scene, START, GOAL, follower="triplet").flight.metrics
    assert triplet["safety_violations"] == 0 and triplet["min_clearance_m"] >= 0.5


def test_simulate_without_obstacles_judges_no_radius(curve: NurbsCurve) -> None:
    m = dastar_rs.simulate(curve).metrics
    assert m["uav_radius_m"] is None and m["clearance_lower_bound_m"] is None
    assert m["safety_violations"] == 0


def test_wind_and_noise_are_seeded_and_felt(curve: NurbsCurve) -> None:
    calm = dastar_rs.simulate(curve)
    windy = dict(wind_mps=(3.0, 0.0, 0.0), gust_rms_mps=1.0, wind_seed=5)
    a = dastar_rs.simulate(curve, **windy)
    np.testing.assert_array_equal(a.states, dastar_rs.simulate(curve, **windy).states)
    assert not np.array_equal(a.states, calm.states)
    assert not np.array_equal(a.states, dastar_rs.simulate(curve, **{**windy, "wind_seed": 6}).states)
    assert a.outcome == "reached" and a.metrics["max_tracking_error_m"] < 0.5
    noisy = dastar_rs.simulate(curve, position_noise_m=0.02, velocity_noise_mps=0.05, noise_seed=1)
    assert not np.array_equal(noisy.states, calm.states)


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"wind_mps": (1.0, float("nan"), 0.0)}, "wind_mps"),
        ({"wind_mps": (1.0, 2.0)}, "wind_mps"),
        ({"gust_rms_mps": -1.0}, "gust_rms_mps"),
        ({"gust_length_m": 0.0}, "gust_length_m"),
        ({"wind_seed": -1}, "wind_seed"),
        ({"position_noise_m": -0.1}, "position_noise_m"),
        ({"velocity_noise_mps": float("inf")}, "velocity_noise_mps"),
    ],
)
def test_bad_wind_and_noise_settings_are_refused(curve: NurbsCurve, settings, message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        dastar_rs.simulate(curve, **settings)


def test_a_wind_seed_of_the_wrong_type_is_a_type_error(curve: NurbsCurve) -> None:
    with pytest.raises(TypeError, match="wind_seed"):
        dastar_rs.simulate(curve, wind_seed=1.5)


def test_flying_a_curve_again_flies_it_the_same(curve: NurbsCurve) -> None:
    # A curve no other test flies, so its first flights are computed afresh; flying another curve
    # in between, or the triplet follower at another spacing, must not leak into its flights.
    points = np.array([[0.0, 0.0, 2.0], [6.0, 1.0, 2.0], [9.0, 7.0, 2.5], [15.0, 9.0, 2.5]])
    mine = NurbsCurve.from_waypoints(points, np.zeros(len(points)), alpha=0.4)

    def flights(c: NurbsCurve) -> list[Flight]:
        return [
            dastar_rs.simulate(c, follower="trajectory", log_every=1),
            dastar_rs.simulate(c, follower="triplet", waypoint_spacing_m=1.0),
            dastar_rs.simulate(c, follower="triplet", waypoint_spacing_m=2.0),
        ]

    first = flights(mine)
    other = flights(curve)
    again = flights(mine)
    for a, b, c in zip(first, again, other):
        assert np.array_equal(a.states, b.states) and np.array_equal(a.t, b.t)
        assert a.metrics == b.metrics
        assert len(a) != len(c) or not np.array_equal(a.states, c.states)
    assert not np.array_equal(first[1].states[: len(first[2])], first[2].states[: len(first[1])])
    # A curve equal in value is the same curve.
    twin = NurbsCurve.from_waypoints(points.copy(), np.zeros(len(points)), alpha=0.4)
    assert np.array_equal(dastar_rs.simulate(twin, log_every=1).states, first[0].states)
