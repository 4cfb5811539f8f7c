"""``explore``: the online loop from Python, checked against the scene's own boxes."""

import numpy as np
import pytest

import dastar_rs as ds


def street() -> ds.Scene:
    """A 40 x 20 x 6 m street with a full-height wall across most of it."""
    return ds.Scene((0, 0, 0, 40, 20, 6), [(20, 0, 0, 21, 12, 6)])


def box_distance(points: np.ndarray, box: tuple) -> np.ndarray:
    lo, hi = np.array(box[:3]), np.array(box[3:])
    return np.linalg.norm(np.maximum(np.maximum(lo - points, points - hi), 0.0), axis=1)


def test_explore_reaches_the_goal_round_the_wall_and_reports_every_replan():
    result = ds.explore(street(), (5.5, 5.5, 3.5), (35.5, 5.5, 3.5), horizon_m=12.0, max_time_s=60.0)
    assert result.outcome == "reached"
    assert result.reason is None
    positions = result.flight.states[:, :3]
    assert np.linalg.norm(positions[-1] - np.array([35.5, 5.5, 3.5])) <= 0.5
    # Clearance to the wall from numpy, state by state: never within the 0.5 m radius.
    assert box_distance(positions, (20, 0, 0, 21, 12, 6)).min() > 0.5
    m = result.metrics
    assert m["min_clearance_m"] > 0.5
    assert m["distance_m"] > 30.0 and 1.0 <= m["distance_ratio"] < 1.3
    frame = result.replans_frame()
    assert len(frame) == len(result) > 10
    assert frame["t_s"].iloc[0] == 0.0 and frame["t_s"].is_monotonic_increasing
    latency = ["sense_s", "map_update_s", "layer_update_s", "global_search_s", "path_generator_s"]
    assert np.allclose(frame[latency].sum(axis=1), frame["total_s"])
    assert set(frame["reason"]) <= {"periodic", "invalidated"}
    assert (frame["commit"] == "extended").any()
    # The belief saw the wall.
    cls = result.belief.classify(np.array([[20.5, 5.5, 3.5], [10.5, 5.5, 3.5]]))
    assert list(cls) == [1, 0]


def test_a_goal_in_a_closed_courtyard_holds_as_enclosed():
    walls = [(24, 4, 0, 34, 5, 6), (24, 13, 0, 34, 14, 6), (24, 4, 0, 25, 14, 6), (33, 4, 0, 34, 14, 6)]
    scene = ds.Scene((0, 0, 0, 40, 20, 6), walls)
    result = ds.explore(scene, (5.5, 9.5, 3.5), (29.5, 9.5, 3.5), sensor=ds.Lidar(), horizon_m=12.0, max_time_s=120.0)
    assert (result.outcome, result.reason) == ("held", "goal enclosed")
    assert result.metrics["flight_time_s"] < 120.0


def test_bad_input_raises_dastar_errors():
    with pytest.raises(ds.InvalidInputError, match="replan_rate_hz"):
        ds.explore(street(), (5.5, 5.5, 3.5), (35.5, 5.5, 3.5), replan_rate_hz=0.0)
    with pytest.raises(ds.InvalidInputError, match="start"):
        ds.explore(street(), (50.0, 5.5, 3.5), (35.5, 5.5, 3.5))
    with pytest.raises(TypeError):
        ds.explore(street(), (5.5, 5.5, 3.5), (35.5, 5.5, 3.5), sensor="lidar")


def test_the_optimum_and_the_mcap_log_come_back_from_python(tmp_path) -> None:
    from mcap.reader import make_reader

    out = tmp_path / "explore.mcap"
    result = ds.explore(street(), (5.5, 5.5, 3.5), (35.5, 5.5, 3.5), horizon_m=12.0, max_time_s=60.0, mcap=out)
    optimum = result.optimum_path
    assert optimum.shape[1] == 3 and len(optimum) > 10
    # The points are samples of the known-map optimum: their polyline is as long as it.
    length = np.linalg.norm(np.diff(optimum, axis=0), axis=1).sum()
    assert length == pytest.approx(result.metrics["optimum_length_m"], rel=0.01)
    assert box_distance(optimum, (20, 0, 0, 21, 12, 6)).min() > 0.5
    with out.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None
    counts = {summary.channels[k].topic: n for k, n in summary.statistics.channel_message_counts.items()}
    for topic in ("/map/occupied", "/explore/scan", "/explore/committed", "/explore/route", "/uav/pose"):
        assert counts.get(topic, 0) > 0, topic
    assert counts["/explore/committed"] >= (result.replans_frame()["commit"] == "extended").sum() > 0
    without = ds.explore(street(), (5.5, 5.5, 3.5), (35.5, 5.5, 3.5), horizon_m=12.0, max_time_s=60.0, compute_optimum=False)
    assert without.optimum_path.shape == (0, 3)
    with pytest.raises(OSError):
        ds.explore(street(), (5.5, 5.5, 3.5), (35.5, 5.5, 3.5), max_time_s=1.0, mcap=tmp_path / "no-such-dir" / "x.mcap")
