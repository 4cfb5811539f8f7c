"""Airspace, Intent, Reservation and conflicts: separation checked against numpy dense sampling
and scipy's minimiser, first come first served against one-by-one requests, exact save/load,
refusal reasons and bad input."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

import dastar_rs as ds

SIZE = (300.0, 300.0, 60.0)


@pytest.fixture(scope="module")
def grid() -> ds.VoxelGrid:
    """300 x 300 x 60 m with one 40 m building in the middle, 1 m cells."""
    return ds.Scene((0.0, 0.0, 0.0, *SIZE), [[130.0, 130.0, 0.0, 170.0, 170.0, 40.0]]).voxelize(1.0)


def dense_breaks(a: ds.Reservation, b: ds.Reservation, sh: float, sv: float, dt: float = 0.01) -> np.ndarray:
    """Times (numpy sampling through `position` only) at which both fly and break the minima."""
    t = np.arange(max(a.departure_s, b.departure_s), min(a.arrival_s, b.arrival_s), dt)
    d = b.position(t) - a.position(t)
    bad = (np.hypot(d[:, 0], d[:, 1]) < sh) & (np.abs(d[:, 2]) < sv)
    return t[bad]


def test_a_reservation_flies_its_route_and_rests_at_its_ends(grid: ds.VoxelGrid) -> None:
    sky = ds.Airspace(grid)
    r = sky.request(ds.Intent(7, (10.0, 10.0, 2.0), (290.0, 20.0, 2.0), 100.0, v_max_mps=4.0))
    assert r.id == 7 and r.departure_s == 100.0 and r.delay_s == 0.0
    assert r.max_speed_mps == pytest.approx(4.0)
    route = r.route
    assert route.shape == (4, 3) and route[1, 2] == route[2, 2] == r.altitude_m
    assert r.altitude_m > 40.0  # above the building
    rows = r.sample(0.5)
    assert rows.shape[1] == 4 and rows[0, 0] == r.departure_s and rows[-1, 0] == r.arrival_s
    np.testing.assert_allclose(rows[0, 1:], (10.0, 10.0, 2.0))
    np.testing.assert_allclose(rows[-1, 1:], (290.0, 20.0, 2.0))
    speeds = np.linalg.norm(np.diff(rows[:, 1:], axis=0), axis=1) / np.diff(rows[:, 0])
    assert speeds.max() <= 4.0 + 1e-9
    assert r.position(np.array([[0.0, 99.0], [1e6, 2e6]])).shape == (2, 2, 3)
    np.testing.assert_allclose(r.position([0.0, 1e6]), [(10.0, 10.0, 2.0), (290.0, 20.0, 2.0)])
    assert len(sky) == 1 and sky.reservations()[0].id == 7


def test_conflicts_match_dense_sampling_and_scipy(grid: ds.VoxelGrid) -> None:
    # Each flight alone in its own airspace, so the two cross.
    a = ds.Airspace(grid, cruise_altitudes_m=[50.0]).request(ds.Intent(1, (10.0, 150.0, 2.0), (290.0, 150.0, 2.0), 0.0))
    b = ds.Airspace(grid, cruise_altitudes_m=[52.0]).request(ds.Intent(2, (150.0, 10.0, 2.0), (150.0, 290.0, 2.0), 0.0))
    found = ds.conflicts(a, b)
    assert len(found) == 1 and found[0]["kind"] == "air"
    c = found[0]
    breaks = dense_breaks(a, b, 10.0, 5.0)
    assert breaks.size > 0
    assert c["start_s"] - 1e-9 <= breaks.min() and breaks.max() <= c["end_s"] + 1e-9

    # The closest approach is the least horizontal distance in the interval.
    def horizontal(t: float) -> float:
        d = b.position(t) - a.position(t)
        return float(math.hypot(d[0], d[1]))

    best = minimize_scalar(horizontal, bounds=(c["start_s"], c["end_s"]), method="bounded", options={"xatol": 1e-9})
    assert c["horizontal_m"] == pytest.approx(best.fun, abs=1e-4)
    assert c["horizontal_m"] == pytest.approx(horizontal(c["t_s"]), abs=1e-9)
    # Symmetric, and seen by an airspace holding the other flight.
    assert len(ds.conflicts(b, a)) == 1
    sky = ds.Airspace(grid, cruise_altitudes_m=[50.0])
    sky.request(ds.Intent(1, (10.0, 150.0, 2.0), (290.0, 150.0, 2.0), 0.0))
    assert list(sky.conflicts_of(b)) == [1]
    # The cruises are 2 m apart vertically: a 1.5 m vertical minimum keeps them separated.
    assert ds.conflicts(a, b, separation_v_m=1.5) == []


@settings(max_examples=25)
@given(
    st.tuples(st.floats(5, 295), st.floats(5, 295)),
    st.tuples(st.floats(5, 295), st.floats(5, 295)),
    st.tuples(st.floats(5, 295), st.floats(5, 295)),
    st.tuples(st.floats(5, 295), st.floats(5, 295)),
    st.floats(0, 30),
)
def test_no_dense_sample_breaks_the_minima_outside_a_reported_interval(grid, s1, g1, s2, g2, delay) -> None:
    def inside(p: tuple[float, float]) -> bool:
        return 128.0 <= p[0] <= 172.0 and 128.0 <= p[1] <= 172.0

    if any(inside(p) for p in (s1, g1, s2, g2)) or math.dist(s1, g1) < 1 or math.dist(s2, g2) < 1:
        return
    a = ds.Airspace(grid, cruise_altitudes_m=[50.0]).request(ds.Intent(1, (*s1, 2.0), (*g1, 2.0), 0.0))
    b = ds.Airspace(grid, cruise_altitudes_m=[53.0]).request(ds.Intent(2, (*s2, 2.0), (*g2, 2.0), delay))
    found = ds.conflicts(a, b)
    for t in dense_breaks(a, b, 10.0, 5.0, dt=0.05):
        assert any(c["start_s"] - 1e-9 <= t <= c["end_s"] + 1e-9 for c in found), (t, found)


def test_a_batch_equals_one_by_one_requests_and_every_pair_is_separated(grid: ds.VoxelGrid) -> None:
    batch, single = ds.Airspace(grid), ds.Airspace(grid)
    intents = batch.random_intents(40, seed=3, window_s=120.0, min_distance_m=150.0)
    answers = batch.request_many(intents)
    assert len(answers) == 40
    accepted = []
    for intent, answer in zip(intents, answers):
        try:
            one = single.request(intent)
        except ds.RefusedError as e:
            assert isinstance(answer, ds.RefusedError) and answer.reason == e.reason
            continue
        assert isinstance(answer, ds.Reservation)
        np.testing.assert_array_equal(one.sample(0.25), answer.sample(0.25))
        assert (one.departure_s, one.altitude_m) == (answer.departure_s, answer.altitude_m)
        accepted.append(answer)
    assert len(accepted) >= 35
    assert any(r.delay_s > 0 or r.retime_factor > 1 for r in accepted)
    for i, a in enumerate(accepted):
        for b in accepted[i + 1 :]:
            assert ds.conflicts(a, b) == []
            assert dense_breaks(a, b, 10.0, 5.0, dt=0.05).size == 0


def test_save_and_load_are_exact(grid: ds.VoxelGrid, tmp_path: Path) -> None:
    sky = ds.Airspace(grid, rest="hover", hold_s=10.0)
    sky.request_many(sky.random_intents(20, seed=4, window_s=60.0, min_distance_m=150.0))
    path = tmp_path / "sky.jsonl"
    sky.save(path)
    back = ds.Airspace.load(path, grid)
    assert len(back) == len(sky)
    for a, b in zip(sky.reservations(), back.reservations()):
        np.testing.assert_array_equal(a.sample(0.1), b.sample(0.1))
    frame, loaded = sky.to_frame(), back.to_frame()
    assert list(frame["id"]) == [r.id for r in sky.reservations()]
    assert {"departure_s", "arrival_s", "delay_s", "altitude_m", "length_m", "solo_length_m"} <= set(frame.columns)
    assert frame.equals(loaded)
    header = path.read_text().splitlines()[0]
    assert '"format":"dastar-airspace"' in header and '"version":3' in header


def test_a_crossing_is_slowed_over_a_stretch_with_the_departure_kept(grid: ds.VoxelGrid, tmp_path: Path) -> None:
    sky = ds.Airspace(grid, cruise_altitudes_m=[50.0], max_delay_s=0.0)
    first = sky.request(ds.Intent(1, (10.0, 150.0, 2.0), (290.0, 150.0, 2.0), 0.0))
    intent = ds.Intent(2, (150.0, 10.0, 2.0), (150.0, 290.0, 2.0), 0.0)
    second = sky.request(intent)
    assert second.retime == "stretch" and first.retime == "none"
    assert second.departure_s == 0.0 and second.delay_s == 0.0 and second.retime_factor == 1.0
    assert second.slowed_m and all(a < b for a, b in second.slowed_m)
    assert 0.0 < second.added_time_s < 0.1 * (second.arrival_s - second.departure_s)
    assert ds.conflicts(first, second) == []
    assert dense_breaks(first, second, 10.0, 5.0, dt=0.02).size == 0
    # Speeds by finite differences of the sampled track stay within v_max.
    rows = second.sample(0.05)
    speed = np.linalg.norm(np.diff(rows[:, 1:], axis=0), axis=1) / np.diff(rows[:, 0])
    assert speed.max() <= intent.v_max_mps * (1 + 1e-6)
    path = tmp_path / "sky.jsonl"
    sky.save(path)
    back = {r.id: r for r in ds.Airspace.load(path, grid).reservations()}[2]
    assert (back.retime, back.slowed_m, back.added_time_s) == (second.retime, second.slowed_m, second.added_time_s)


def test_refusals_carry_their_reason(grid: ds.VoxelGrid) -> None:
    # Without the search, which would fly the head-on trip along the street (next test).
    sky = ds.Airspace(grid, cruise_altitudes_m=[50.0], max_delay_s=30.0, retime_factors=[], sipp_max_expansions=0)
    sky.request(ds.Intent(1, (10.0, 10.0, 2.0), (290.0, 10.0, 2.0), 0.0))
    with pytest.raises(ds.RefusedError) as pad:
        sky.request(ds.Intent(2, (12.0, 10.0, 2.0), (10.0, 290.0, 2.0), 0.0, 200.0))
    assert pad.value.reason == "pad_occupied" and pad.value.id == 2
    with pytest.raises(ds.RefusedError) as slot:
        sky.request(ds.Intent(3, (290.0, 14.0, 2.0), (10.0, 14.0, 2.0), 0.0, 110.0))
    assert slot.value.reason == "no_slot"
    low = ds.Airspace(grid, cruise_altitudes_m=[20.0])
    with pytest.raises(ds.RefusedError) as route:
        low.request(ds.Intent(4, (10.0, 150.0, 2.0), (290.0, 150.0, 2.0), 0.0))
    assert route.value.reason == "no_route"
    assert isinstance(pad.value, ds.DastarError)
    # In a batch the refusal is returned, not raised.
    answers = sky.request_many([ds.Intent(5, (12.0, 10.0, 2.0), (10.0, 290.0, 2.0), 0.0, 200.0)])
    assert isinstance(answers[0], ds.RefusedError) and answers[0].reason == "pad_occupied"


def test_a_head_on_trip_with_no_free_slot_is_searched_around(grid: ds.VoxelGrid, tmp_path: Path) -> None:
    sky = ds.Airspace(grid, cruise_altitudes_m=[50.0], max_delay_s=30.0, retime_factors=[])
    first = sky.request(ds.Intent(1, (10.0, 10.0, 2.0), (290.0, 10.0, 2.0), 0.0))
    head_on = ds.Intent(3, (290.0, 14.0, 2.0), (10.0, 14.0, 2.0), 0.0, 110.0)
    r = sky.request(head_on)
    assert (first.routing, first.hover_s) == ("cruise", [])
    assert r.routing == "sipp" and len(r.hover_s) == len(r.route) and all(h >= 0.0 for h in r.hover_s)
    assert r.arrival_s <= 110.0 and r.delay_s <= 30.0
    assert np.allclose(r.route[0], head_on.start) and np.allclose(r.route[-1], head_on.goal)
    assert "routing='sipp'" in repr(r) or 'routing="sipp"' in repr(r)
    # The airspace's exact solver and numpy dense sampling agree that it keeps the separation.
    assert ds.conflicts(first, r) == []
    assert dense_breaks(first, r, 10.0, 5.0, dt=0.02).size == 0
    rows = r.sample(0.05)
    speed = np.linalg.norm(np.diff(rows[:, 1:], axis=0), axis=1) / np.diff(rows[:, 0])
    assert speed.max() <= head_on.v_max_mps * (1 + 1e-6)
    assert list(sky.to_frame()["routing"]) == ["cruise", "sipp"]
    path = tmp_path / "sky.jsonl"
    sky.save(path)
    back = {b.id: b for b in ds.Airspace.load(path, grid).reservations()}[3]
    assert (back.routing, back.hover_s) == (r.routing, r.hover_s)
    np.testing.assert_array_equal(back.sample(0.1), r.sample(0.1))
    # Without the search the same trip is refused.
    without = ds.Airspace(grid, cruise_altitudes_m=[50.0], max_delay_s=30.0, retime_factors=[], sipp_max_expansions=0)
    without.request(ds.Intent(1, (10.0, 10.0, 2.0), (290.0, 10.0, 2.0), 0.0))
    with pytest.raises(ds.RefusedError, match="no conflict-free slot"):
        without.request(head_on)


@pytest.mark.parametrize(
    "start, goal, depart",
    [
        ((-5.0, 10.0, 2.0), (290.0, 10.0, 2.0), 0.0),  # outside the map
        ((10.0, 10.0, 2.0), (150.0, 150.0, 10.0), 0.0),  # inside the building
        ((math.nan, 10.0, 2.0), (290.0, 10.0, 2.0), 0.0),
        ((10.0, 10.0, 2.0), (290.0, 10.0, 2.0), math.inf),
        ((10.0, 10.0, 2.0), (10.0, 10.0, 2.0), 0.0),  # start is goal
    ],
)
def test_bad_intents_raise_invalid_input(grid: ds.VoxelGrid, start, goal, depart) -> None:
    sky = ds.Airspace(grid)
    with pytest.raises(ds.InvalidInputError):
        sky.request(ds.Intent(1, start, goal, depart))
    assert len(sky) == 0


def test_bad_settings_raise_invalid_input(grid: ds.VoxelGrid) -> None:
    with pytest.raises(ds.InvalidInputError, match="separation"):
        ds.Airspace(grid, separation_h_m=-1.0)
    with pytest.raises(ds.InvalidInputError, match="rest"):
        ds.Airspace(grid, rest="ground")
    with pytest.raises(ds.InvalidInputError, match="retime_factors"):
        ds.Airspace(grid, retime_factors=[0.5])
    with pytest.raises(ds.InvalidInputError, match="sipp_spacing_m"):
        ds.Airspace(grid, sipp_spacing_m=0.0)
    with pytest.raises(ds.InvalidInputError, match="sipp_level_m"):
        ds.Airspace(grid, sipp_level_m=1e-6)
    with pytest.raises(ds.InvalidInputError, match="sipp_max_expansions"):
        ds.Airspace(grid, sipp_max_expansions=-1)
    sky = ds.Airspace(grid)
    with pytest.raises(ds.InvalidInputError, match="no reservation"):
        sky.cancel(3)
    with pytest.raises(TypeError):
        sky.conflicts_of("not a flight")


def test_cancel_frees_the_slot_and_a_trajectory_can_be_checked(grid: ds.VoxelGrid) -> None:
    sky = ds.Airspace(grid)
    first = sky.request(ds.Intent(1, (10.0, 10.0, 2.0), (290.0, 20.0, 2.0), 0.0))
    second = sky.request(ds.Intent(2, (15.0, 10.0, 2.0), (290.0, 25.0, 2.0), 0.0))
    assert second.delay_s > 0
    assert sky.cancel(1).id == 1
    again = sky.request(ds.Intent(3, (10.0, 10.0, 2.0), (290.0, 20.0, 2.0), second.departure_s + 60.0))
    assert ds.conflicts(again, second) == []
    # A trajectory hovering 3 m from the second flight's climb conflicts with it.
    curve = ds.NurbsCurve.from_waypoints(np.array([[18.0, 10.0, 2.0], [18.0, 10.0, 30.0]]), np.ones(2), alpha=0.5)
    trajectory = ds.time_optimal(curve, v_max=5.0, a_max=2.0)
    assert 2 in sky.conflicts_of(trajectory, departure_s=second.departure_s)
    assert first.id == 1


def test_simulated_flights_keep_their_separation(grid: ds.VoxelGrid) -> None:
    sky = ds.Airspace(grid)
    sky.request_many(sky.random_intents(8, seed=6, window_s=60.0, min_distance_m=150.0))
    flown = sky.simulate(dt_s=0.01, wind=(2.0, 0.0, 0.0), gust_rms_mps=0.5)
    assert flown["flights"] == len(sky) and flown["reached"] == len(sky)
    assert flown["losses"] == []
    assert flown["closest"] is None or flown["closest"]["horizontal_m"] >= 10.0


def test_flights_a_gale_blows_off_the_map_are_flown_without_an_unbounded_index() -> None:
    # The strongest wind allowed, which no vehicle holds against, carries the flown tracks far
    # outside the map; the index of flown tracks must not file their boxes under every cell they
    # span (gigabytes). Stronger winds are refused as a mistake of units.
    block = ds.Scene((0, 0, 0, 60, 60, 30), [(20, 20, 0, 30, 30, 10)]).voxelize(1.0)
    sky = ds.Airspace(block)
    sky.request(ds.Intent(1, (5.5, 5.5, 2.0), (50.5, 50.5, 2.0), 0.0))
    sky.request(ds.Intent(2, (50.5, 5.5, 2.0), (5.5, 50.5, 2.0), 5.0))
    for wind in [(150.0, 0.0, 0.0), (-90.0, 120.0, 0.0)]:
        flown = sky.simulate(dt_s=0.01, wind=wind)
        assert flown["flights"] == 2
        assert flown["reached"] == 0
    for wind in [(1e300, 0.0, 0.0), (-1e300, 1e300, 0.0), (150.1, 0.0, 0.0)]:
        with pytest.raises(ds.InvalidInputError, match="at most 150 m/s"):
            sky.simulate(dt_s=0.01, wind=wind)
