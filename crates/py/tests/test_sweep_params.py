"""`dastar_rs.sweep`'s flight wind and planner search parameters: each is the library's
own argument (rows equal the direct calls), changes the result where it should, leaves it alone
where it should not, gives the same rows on one and two local workers, and has a command-line
syntax."""

import io
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import dastar_rs as ds
from dastar_rs import sweep

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)
FLIGHT = ("distance_m", "reach_time_s", "max_tracking_error_m", "rms_tracking_error_m", "min_clearance_m", "max_speed_mps")


def without_walls(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in df.columns if c.endswith("_wall_s")])


def test_wind_rows_are_the_flights_of_fly_with_that_wind() -> None:
    params = {"wind_mps": [(0, 0, 0), "3,0,0", "0 -2.5 0.5"], "gust_rms_mps": [0.0, 1.0], "wind_seed": [4]}
    df = sweep.run("fly", params=params, seeds=[2], workers=1, progress=False)
    assert list(df.columns[:5]) == ["task", "wind_mps", "gust_rms_mps", "wind_seed", "seed"]
    assert list(df.wind_mps) == ["0,0,0", "0,0,0", "3,0,0", "3,0,0", "0,-2.5,0.5", "0,-2.5,0.5"]
    assert df["error"].isna().all() and df["reached"].all()
    scene = ds.Scene.random_urban(seed=2)
    for row in df.itertuples():
        wind = tuple(float(v) for v in row.wind_mps.split(","))
        ref = ds.fly(scene, START, GOAL, wind_mps=wind, gust_rms_mps=row.gust_rms_mps, wind_seed=4).flight.metrics
        for key in FLIGHT:
            assert getattr(row, key) == ref[key], (row.wind_mps, row.gust_rms_mps, key)
    # Every wind and gust setting flies differently from the others.
    assert df.max_tracking_error_m.nunique() == len(df)
    calm = df.iloc[0]
    assert (df.max_tracking_error_m.iloc[1:] > calm.max_tracking_error_m).all()


def test_the_gust_seed_matters_only_with_gusts() -> None:
    df = sweep.run("fly", params={"gust_rms_mps": [0.0, 1.0], "wind_seed": [0, 1]}, seeds=[0], workers=1, progress=False)
    calm, gusty = df[df.gust_rms_mps == 0.0], df[df.gust_rms_mps == 1.0]
    # Without gusts the seed draws nothing: the two flights are the same bits.
    for key in FLIGHT:
        assert calm[key].iloc[0] == calm[key].iloc[1], key
    assert gusty.max_tracking_error_m.iloc[0] != gusty.max_tracking_error_m.iloc[1]
    assert gusty.distance_m.iloc[0] != gusty.distance_m.iloc[1]


def test_algorithm_changes_the_work_not_the_cost() -> None:
    df = sweep.run("plan", params={"algorithm": ["astar", "jps", "auto"]}, seeds=[0, 1], workers=1, progress=False)
    for seed in (0, 1):
        rows = df[df.seed == seed].set_index("algorithm")
        grid = ds.Scene.random_urban(seed=seed).voxelize(1.0).inflate(0.5)
        for algorithm in ("astar", "jps", "auto"):
            path = ds.Planner(grid, algorithm=algorithm).plan(START, GOAL)
            assert (rows.loc[algorithm, "cost"], rows.loc[algorithm, "expanded"]) == (path.cost, path.expanded)
        # Both searches are exact: one optimal cost, jump point search with far fewer expansions.
        assert rows.loc["astar", "cost"] == pytest.approx(rows.loc["jps", "cost"], rel=1e-12)
        assert rows.loc["jps", "expanded"] * 3 < rows.loc["astar", "expanded"]
        assert rows.loc["auto", "expanded"] == rows.loc["jps", "expanded"]


@pytest.mark.parametrize("task", ["plan", "plan_path"])
def test_weight_is_weighted_a_star(task: str) -> None:
    df = sweep.run(task, params={"heuristic": ["density"], "weight": [1.0, 1.5, 3.0]}, seeds=[0], workers=1, progress=False)
    scene = ds.Scene.random_urban(seed=0)
    for row in df.itertuples():
        if task == "plan":
            path = ds.Planner(scene.voxelize(1.0).inflate(0.5), heuristic="density", weight=row.weight).plan(START, GOAL)
        else:
            path = ds.plan_path(scene, START, GOAL, heuristic="density", weight=row.weight).raw
        assert (row.cost, row.expanded) == (path.cost, path.expanded), row.weight
    optimum = df.cost.iloc[0]
    # A larger weight expands fewer nodes, for a cost within `weight` of the optimum.
    assert list(df.expanded) == sorted(df.expanded, reverse=True) and df.expanded.nunique() == 3
    assert (df.cost >= optimum - 1e-9).all() and (df.cost <= df.weight * optimum + 1e-9).all()


def test_wind_and_search_rows_are_the_same_on_two_workers() -> None:
    params = {"weight": [1.0, 2.0], "wind_mps": ["2,1,0"], "gust_rms_mps": [0.5], "wind_seed": [3, 9]}
    one = sweep.run("fly", params=params, seeds=range(2), workers=1, progress=False)
    two = sweep.run("fly", params=params, seeds=range(2), workers=2, chunk_size=1, progress=False)
    pd.testing.assert_frame_equal(without_walls(one), without_walls(two))
    assert len(one) == 8 and one["error"].isna().all()


@pytest.mark.parametrize(
    ("task", "params", "message"),
    [
        ("plan_path", {"algorithm": ["jps"]}, "does not apply to task 'plan_path'"),
        ("plan", {"wind_mps": ["3,0,0"]}, "does not apply to task 'plan'"),
        ("fly", {"wind_mps": ["3,0"]}, "wind_mps: expected 3 finite numbers"),
        ("fly", {"wind_mps": ["3,nan,0"]}, "wind_mps: expected 3 finite numbers"),
        ("fly", {"wind_mps": ["east"]}, "wind_mps: expected 'x,y,z'"),
        ("fly", {"wind_mps": [(1, 2, 3, 4)]}, "wind_mps: expected 3 finite numbers"),
        ("plan", {"weight": ["heavy"]}, "weight: expected float"),
        ("fly", {"wind_seed": [0.5]}, "wind_seed: expected an integer"),
    ],
)
def test_bad_values_are_refused(task: str, params: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        sweep.run(task, params=params, seeds=1, workers=1, progress=False)


def test_what_the_library_refuses_is_a_refused_row() -> None:
    # Jump point search needs weight 1 and gusts a non-negative RMS; the library says so, in the
    # rows' error, and the study goes on.
    jps = sweep.run("plan", params={"algorithm": ["jps"], "weight": [2.0]}, seeds=1, workers=1, progress=False)
    gusts = sweep.run("fly", params={"gust_rms_mps": [-1.0]}, seeds=1, workers=1, progress=False)
    for df, name in ((jps, "weight"), (gusts, "gust_rms_mps")):
        assert df.error_type.tolist() == ["InvalidInputError"] and name in df.error[0]
    with pytest.raises(ds.InvalidInputError, match="gust_rms_mps"):
        ds.fly(ds.Scene.random_urban(seed=0), START, GOAL, gust_rms_mps=-1.0)


def test_the_command_line_separates_vector_values_by_semicolons(tmp_path: object) -> None:
    args = [
        sys.executable, "-m", "dastar_rs.sweep", "--task", "fly", "--seeds", "0", "--no-progress", "--workers", "1",
        "--param", "wind_mps=3,0,0;0,-1,0", "--param", "gust_rms_mps=0.5", "--param", "wind_seed=1,2",
        "--param", "weight=1.5", "--param", "size_m=40x30x20",
    ]  # fmt: skip
    out = subprocess.run(args, capture_output=True, text=True, check=True, cwd=str(tmp_path))
    cli = pd.read_csv(io.StringIO(out.stdout))
    params = {"size_m": ["40x30x20"], "weight": [1.5], "wind_mps": [(3, 0, 0), (0, -1, 0)], "gust_rms_mps": [0.5], "wind_seed": [1, 2]}
    api = sweep.run("fly", params=params, seeds=[0], workers=1, progress=False)
    assert list(cli.columns) == list(api.columns)
    assert list(cli.wind_mps) == ["3,0,0", "3,0,0", "0,-1,0", "0,-1,0"] == list(api.wind_mps)
    assert list(cli.wind_seed) == [1, 2, 1, 2]
    for col in FLIGHT:
        assert np.array_equal(cli[col].to_numpy(), api[col].to_numpy()), col
    # One value needs no semicolon; a stray comma count is one error line.
    single = subprocess.run([*args[:-10], "--param", "wind_mps=1,1,0"], capture_output=True, text=True, check=True, cwd=str(tmp_path))
    assert pd.read_csv(io.StringIO(single.stdout)).wind_mps.tolist() == ["1,1,0"]
    bad = subprocess.run([*args[:-10], "--param", "wind_mps=1,1"], capture_output=True, text=True, cwd=str(tmp_path))
    assert bad.returncode == 2 and bad.stderr.strip().splitlines()[-1].startswith("error: wind_mps")
