"""`dastar_rs.sweep`'s city tasks: a ``fleet`` row is the batch the Airspace answers for the
same seeded city and intents, an ``explore`` row is the flight ``ds.explore`` makes, and both
give the same rows on one and two local workers."""

import numpy as np
import pandas as pd

import dastar_rs as ds
from dastar_rs import sweep


def without_walls(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in df.columns if c.endswith("_wall_s")])


def test_fleet_rows_are_the_airspace_answers_and_do_not_depend_on_workers() -> None:
    params = {"fleet_size": [40], "separation_h_m": [10.0, 60.0], "window_min": [5.0]}
    df = sweep.run("fleet", params=params, seeds=[0, 1], workers=1, progress=False)
    assert df["error"].isna().all(), df["error"].tolist()
    for row in df.itertuples():
        grid = ds.Scene.city(size_m=(1000.0, 1000.0, 150.0), seed=row.seed, max_height_m=120.0).voxelize(1.0)
        sky = ds.Airspace(grid, separation_h_m=row.separation_h_m)
        answers = sky.request_many(sky.random_intents(40, seed=row.seed, window_s=300.0))
        booked = [a for a in answers if isinstance(a, ds.Reservation)]
        assert row.intents == 40 and row.accepted == len(booked)
        delays = [r.delay_s for r in booked]
        assert row.mean_delay_s == np.mean(delays) and row.max_delay_s == np.max(delays)
    # A wider separation over the same intents never lowers the delays.
    by_sep = df.groupby("separation_h_m").mean_delay_s.sum()
    assert by_sep[60.0] >= by_sep[10.0]
    assert by_sep[60.0] > 0.0, "60 m apart, some of 40 departures in 5 minutes must wait"
    two = sweep.run("fleet", params=params, seeds=[0, 1], workers=2, progress=False)
    pd.testing.assert_frame_equal(without_walls(df), without_walls(two))


def test_explore_rows_are_the_flights_of_explore() -> None:
    params = {"size_m": ["130x130x60"], "sensor": ["lidar"], "replan_rate_hz": [5.0, 10.0]}
    df = sweep.run("explore", params=params, seeds=[3], workers=1, progress=False)
    assert df["error"].isna().all(), df["error"].tolist()
    scene = ds.Scene.city(size_m=(130.0, 130.0, 60.0), seed=3, max_height_m=40.0)
    for row in df.itertuples():
        ref = ds.explore(scene, (5.5, 5.5, 25.5), (124.5, 124.5, 25.5), sensor=ds.Lidar(seed=3), replan_rate_hz=row.replan_rate_hz)
        assert row.outcome == ref.outcome
        assert row.distance_m == ref.metrics["distance_m"]
        assert row.min_clearance_m == ref.metrics["min_clearance_m"]
        assert row.replans == len(ref)
        assert 0.0 < row.replan_p50_s <= row.replan_p99_s
    assert df.reached.all()
    assert (df.min_clearance_m > 0.5).all()
    assert df.replans.iloc[1] > df.replans.iloc[0], "10 Hz replans more often than 5 Hz"
