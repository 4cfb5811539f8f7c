"""`dastar_rs.sweep`: rows are the library's own results, identical for any worker count and
chunking, resumable from parquet, and the command line gives the same table."""

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import dastar_rs as ds
from dastar_rs import sweep
from dastar_rs.sweep.tasks import _map_endpoints

START, GOAL = (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)


def without_walls(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in df.columns if c.endswith("_wall_s")])


def test_plan_rows_are_the_planners_results_in_product_order() -> None:
    df = sweep.run("plan", params={"obstacles": [5, 10], "heuristic": ["octile", "density"]}, seeds=[3, 1], workers=1, progress=False)
    assert list(df.columns[:5]) == ["task", "obstacles", "heuristic", "seed", "length_m"]
    assert list(zip(df.obstacles, df.heuristic, df.seed)) == [(o, h, s) for o in (5, 10) for h in ("octile", "density") for s in (3, 1)]
    assert df["error"].isna().all()
    assert all(c.endswith("_wall_s") for c in df.columns[list(df.columns).index("error") + 1 :])
    for row in df.itertuples():
        grid = ds.Scene.random_urban(obstacles=row.obstacles, seed=row.seed).voxelize(1.0).inflate(0.5)
        path = ds.Planner(grid, heuristic=row.heuristic).plan(START, GOAL)
        assert (row.length_m, row.cost, row.expanded, row.nodes) == (path.length_m, path.cost, path.expanded, len(path))
        assert row.plan_wall_s > 0


def test_plan_path_metrics_and_variants() -> None:
    df = sweep.run("plan_path", params={"variant": ["astar", "dastar"], "alpha": [0.5]}, seeds=2, workers=1, progress=False)
    assert list(df.variant) == ["astar", "astar", "dastar", "dastar"]
    assert df["certified"].all()
    assert np.allclose(df.reduction_pct, (df.raw_length_m - df.length_m) / df.raw_length_m * 100)
    ref = ds.plan_path(ds.Scene.random_urban(seed=1), START, GOAL, heuristic="euclidean", alpha=0.5)
    row = df.iloc[1]
    assert (row.length_m, row.raw_length_m, row.expanded) == (ref.curve.length(), ref.raw.length_m, ref.raw.expanded)
    assert row.min_clearance_m == ref.certificate.min_clearance_m
    assert row.profile_duration_s == ref.trajectory.duration_s
    timings = ref.timings_s
    assert set(f"{k}_wall_s" for k in timings) < set(df.columns)
    assert (df.path_wall_s < df.plan_wall_s + df.simplify_wall_s + df.fit_wall_s + df.certify_wall_s + 1e-12).all()


def test_fly_variants_are_the_four_flights_of_table4() -> None:
    df = sweep.run("fly", params={"variant": list(sweep.VARIANTS["fly"])}, seeds=[0], workers=1, progress=False)
    assert list(df.variant) == ["original_astar", "astar_smoothed", "dastar_triplet", "dastar_trajectory"]
    scene = ds.Scene.random_urban(seed=0)
    ref = ds.fly(scene, START, GOAL, heuristic="density", follower="trajectory").flight.metrics
    row = df.iloc[3]
    for key in ("distance_m", "reach_time_s", "max_tracking_error_m", "min_clearance_m", "mean_speed_mps"):
        assert row[key] == ref[key], key
    raw = ds.fly(scene, START, GOAL, heuristic="euclidean", smooth=False).flight.metrics
    assert df.iloc[0]["reach_time_s"] == raw["reach_time_s"]
    assert df["reached"].all() and (df.min_clearance_m > 0.5).all()


def test_any_worker_count_and_chunking_give_the_same_rows() -> None:
    params = {"obstacles": [10, 15], "variant": ["astar", "dastar"]}
    one = sweep.run("plan_path", params=params, seeds=range(3), workers=1, progress=False)
    two = sweep.run("plan_path", params=params, seeds=range(3), workers=2, chunk_size=2, progress=False)
    pd.testing.assert_frame_equal(without_walls(one), without_walls(two))
    assert not one.plan_wall_s.equals(two.plan_wall_s)  # timings are measured, not copied


def test_out_resumes_and_skips_rows_already_there(tmp_path: Path) -> None:
    out = tmp_path / "study.parquet"
    params = {"obstacles": [5], "w_obs": [1.0, 3.0]}
    first = sweep.run("plan", params=params, seeds=range(2), workers=1, out=out, progress=False, chunk_size=2)
    parts = sorted(out.iterdir())
    assert len(parts) == 2 and len(pd.concat(map(pd.read_parquet, parts))) == 4
    again = sweep.run("plan", params=params, seeds=range(2), workers=1, out=out, progress=False)
    assert sorted(out.iterdir()) == parts  # nothing left to run
    pd.testing.assert_frame_equal(first, again)  # read back, wall times included
    more = sweep.run("plan", params=params, seeds=range(4), workers=1, out=out, progress=False)
    stored = pd.concat(map(pd.read_parquet, sorted(out.iterdir())))
    assert len(stored) == 8 and not stored.duplicated(["w_obs", "seed"]).any()
    fresh = sweep.run("plan", params=params, seeds=range(4), workers=1, progress=False)
    pd.testing.assert_frame_equal(without_walls(more), without_walls(fresh))
    pd.testing.assert_frame_equal(more.iloc[[0, 1, 4, 5]].reset_index(drop=True), first)
    # Another study in the same directory shares nothing with this one.
    other = sweep.run("plan", params={"obstacles": [5]}, seeds=range(1), workers=1, out=out, progress=False)
    assert len(other) == 1 and "w_obs" not in other.columns


def write_3dmap(path: Path, occ: np.ndarray) -> Path:
    lines = [f"voxel {occ.shape[0]} {occ.shape[1]} {occ.shape[2]}", *(f"{i} {j} {k}" for i, j, k in zip(*np.nonzero(occ)))]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_failures_are_rows_not_exceptions(tmp_path: Path) -> None:
    # A wall across the whole map: endpoints on opposite sides have no path.
    occ = np.zeros((9, 6, 3), dtype=bool)
    occ[4] = True
    path = write_3dmap(tmp_path / "split.3dmap", occ)
    df = sweep.run("plan", params={"map": [str(path)], "uav_radius_m": [0.0]}, seeds=range(12), workers=1, progress=False)
    failed = df[df.error.notna()]
    assert 0 < len(failed) < len(df)
    assert failed.error.str.startswith("NoPathError").all() and failed.length_m.isna().all()
    assert df[df.error.isna()].length_m.notna().all()


def test_map_files_pick_endpoints_from_the_seed(tmp_path: Path) -> None:
    occ = np.zeros((12, 10, 4), dtype=bool)
    occ[6, :7, :] = True
    path = write_3dmap(tmp_path / "wall.3dmap", occ)
    df = sweep.run("plan", params={"map": [str(path)], "uav_radius_m": [0.0]}, seeds=range(4), workers=1, progress=False)
    again = sweep.run("plan", params={"map": [str(path)], "uav_radius_m": [0.0]}, seeds=range(4), workers=2, chunk_size=1, progress=False)
    pd.testing.assert_frame_equal(without_walls(df), without_walls(again))
    assert df.error.isna().all() and len(set(df.length_m)) > 1
    grid = ds.VoxelGrid(occ)
    for row in df.itertuples():
        start, goal = _map_endpoints(grid, 0.0, row.seed)
        assert ds.Planner(grid).plan(start, goal).length_m == row.length_m


@pytest.mark.parametrize(
    ("task", "params", "message"),
    [
        ("plan", {"nope": [1]}, "unknown parameter 'nope'"),
        ("plan", {"alpha": [0.5]}, "does not apply to task 'plan'"),
        ("fly", {"variant": ["dastar_triplet"], "heuristic": ["octile"]}, "variant sets heuristic"),
        ("plan", {"variant": ["original_astar"]}, "variant: task 'plan' has"),
        ("plan", {"obstacles": []}, "has no values"),
        ("plan", {"obstacles": [1.5]}, "obstacles: expected an integer"),
        ("plan", {"w_alt": np.array([1 + 2j, 0j])}, "w_alt: expected a real number"),
        ("plan", {"obstacles": [np.complex64(3)]}, "obstacles: expected a real number"),
        ("walk", {}, "task: expected one of"),
    ],
)
def test_bad_studies_are_refused(task: str, params: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        sweep.run(task, params=params, seeds=1, workers=1, progress=False)


REFUSING = {"algorithm": ["jps"], "weight": [1.0, 2.0]}


def test_a_refused_cell_becomes_rows_and_the_study_goes_on(tmp_path: Path) -> None:
    grid = ds.Scene.random_urban(seed=0).voxelize(1.0).inflate(0.5)
    with pytest.raises(ds.InvalidInputError) as refusal:  # the library's own refusal
        ds.Planner(grid, algorithm="jps", weight=2.0)
    out = tmp_path / "study.parquet"
    df = sweep.run("plan", params=REFUSING, seeds=range(2), workers=1, out=out, progress=False)
    assert list(zip(df.weight, df.seed)) == [(1.0, 0), (1.0, 1), (2.0, 0), (2.0, 1)]
    ok, refused = df[df.weight == 1.0], df[df.weight == 2.0]
    assert ok.error.isna().all() and ok.error_type.isna().all()
    for row in ok.itertuples():
        path = ds.Planner(ds.Scene.random_urban(seed=row.seed).voxelize(1.0).inflate(0.5), algorithm="jps").plan(START, GOAL)
        assert (row.length_m, row.expanded) == (path.length_m, path.expanded)
    assert (refused.error_type == "InvalidInputError").all()
    assert (refused.error == f"InvalidInputError: {refusal.value}").all()
    assert refused[["length_m", "cost", "expanded", "plan_wall_s"]].isna().all().all()
    assert sweep.refusals(df) == (1, 2, f"InvalidInputError: {refusal.value}")
    # A resumed study skips the refused rows as it skips the others.
    parts = sorted(out.iterdir())
    again = sweep.run("plan", params=REFUSING, seeds=range(2), workers=1, out=out, progress=False)
    assert sorted(out.iterdir()) == parts
    pd.testing.assert_frame_equal(again, df)
    # Two workers give the same rows.
    two = sweep.run("plan", params=REFUSING, seeds=range(2), workers=2, chunk_size=1, progress=False)
    pd.testing.assert_frame_equal(without_walls(two), without_walls(df))


def test_a_setting_the_library_does_not_know_is_a_refused_cell() -> None:
    df = sweep.run("plan", params={"heuristic": ["telepathy", "octile"]}, seeds=1, workers=1, progress=False)
    assert df.error_type[0] == "InvalidInputError" and df.error_type.isna().tolist() == [False, True]
    assert "telepathy" in df.error[0] and np.isnan(df.length_m[0]) and df.length_m[1] > 0
    assert sweep.refusals(df)[:2] == (1, 2)


def test_the_command_line_reports_refused_cells_and_fails_only_when_strict(tmp_path: Path) -> None:
    args = [
        sys.executable,
        "-m",
        "dastar_rs.sweep",
        "--task",
        "plan",
        "--param",
        "algorithm=jps",
        "--param",
        "weight=1,2",
        "--seeds",
        "0:2",
        "--no-progress",
        "--workers",
        "1",
    ]
    done = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    cli = pd.read_csv(io.StringIO(done.stdout))
    api = sweep.run("plan", params=REFUSING, seeds=range(2), workers=1, progress=False)
    assert list(cli.columns) == list(api.columns)
    assert cli.error_type.fillna("").tolist() == api.error_type.fillna("").tolist()
    reason = api.error[api.error.notna()].iloc[0]
    assert done.stderr.strip().splitlines()[-1] == f"1 of 2 cells refused; first: {reason}"
    strict = subprocess.run([*args, "--strict", "--out", str(tmp_path / "s")], capture_output=True, text=True, cwd=tmp_path)
    assert strict.returncode == 1
    assert strict.stderr.strip().splitlines()[-2:] == [
        "4 rows (0 failed) in " + str(tmp_path / "s"),
        f"1 of 2 cells refused; first: {reason}",
    ]
    calm = subprocess.run([*args[:6], "weight=1", *args[7:], "--strict"], capture_output=True, text=True, cwd=tmp_path)
    assert calm.returncode == 0 and "refused" not in calm.stderr


def test_the_command_line_prints_the_same_table(tmp_path: Path) -> None:
    args = [
        sys.executable,
        "-m",
        "dastar_rs.sweep",
        "--task",
        "plan",
        "--param",
        "obstacles=5,10",
        "--param",
        "size_m=40x30x20",
        "--seeds",
        "0:2",
        "--no-progress",
        "--workers",
        "1",
    ]
    out = subprocess.run(args, capture_output=True, text=True, check=True, cwd=tmp_path)
    cli = pd.read_csv(io.StringIO(out.stdout))
    api = sweep.run("plan", params={"obstacles": [5, 10], "size_m": ["40x30x20"]}, seeds=range(2), workers=1, progress=False)
    assert list(cli.columns) == list(api.columns)
    assert (cli.size_m == "40x30x20").all()
    for col in ("obstacles", "seed", "length_m", "cost", "expanded"):
        assert cli[col].tolist() == api[col].tolist(), col
    parquet = subprocess.run([*args, "--out", str(tmp_path / "s")], capture_output=True, text=True, check=True)
    assert "4 rows (0 failed)" in parquet.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "dastar_rs.sweep", "--task", "plan", "--param", "obstacles"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stderr.strip().splitlines()[-1].startswith("error: --param")
    # An --out that cannot be a directory is one error line too (found by test_fuzz_api).
    (tmp_path / "a-file").write_text("not a directory")
    for target in ("", str(tmp_path / "a-file" / "study")):
        unwritable = subprocess.run([*args, "--out", target], capture_output=True, text=True)
        assert unwritable.returncode == 2, unwritable.stderr
        assert unwritable.stderr.strip().splitlines()[-1].startswith("error: ")


def test_t_quantile_and_confidence_interval_match_scipy() -> None:
    stats = pytest.importorskip("scipy.stats")
    for dof in (1, 2, 3, 5, 10, 29, 30, 99, 1000):
        for p in (0.975, 0.5, 0.9, 0.025):
            assert sweep.t_quantile(p, dof) == pytest.approx(stats.t.ppf(p, dof), rel=1e-9, abs=1e-12)
    x = np.random.default_rng(4).normal(3.0, 2.0, 25)
    mean, half, n = sweep.ci95(np.append(x, np.nan))
    lo, hi = stats.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
    assert n == 25 and mean == pytest.approx(x.mean()) and half == pytest.approx((hi - lo) / 2, rel=1e-9)


def test_table2_summarises_its_rows() -> None:
    table, astar, dastar = sweep.table2(maps=3, obstacles=(5, 15), workers=1, progress=False, rows=True)
    assert list(table.obstacles) == [5, 15] and list(table.maps) == [3, 3]
    assert set(astar.variant) == {"astar"} and set(dastar.variant) == {"dastar"}
    five = dastar[dastar.obstacles == 5]
    mean, half, _ = sweep.ci95(five.reduction_pct)
    assert table.reduction_pct_mean[0] == mean and table.reduction_pct_ci95[0] == half
    assert table.astar_ms_mean[0] == pytest.approx(astar[astar.obstacles == 5].plan_wall_s.mean() * 1e3)
    assert table.dastar_ms_max[1] == pytest.approx(dastar[dastar.obstacles == 15].path_wall_s.max() * 1e3)
    for name, rows_, values in (
        ("astar_ms", astar, astar.plan_wall_s * 1e3),
        ("dastar_ms", dastar, dastar.path_wall_s * 1e3),
        ("reduction_pct", dastar, dastar.reduction_pct),
    ):
        for i, o in enumerate((5, 15)):
            x = values[rows_.obstacles == o].to_numpy(float)  # numpy's statistics, not ours
            assert table[f"{name}_mean"][i] == pytest.approx(x.mean(), rel=1e-12)
            assert table[f"{name}_min"][i] == pytest.approx(x.min(), rel=1e-12)
            assert table[f"{name}_max"][i] == pytest.approx(x.max(), rel=1e-12)
    assert list(table.astar_failed) == [0, 0] and list(table.dastar_failed) == [0, 0]
    text = sweep.markdown(table)
    assert "| obstacles | maps | astar_ms |" in text and " ± " in text


def test_table2_is_summarised_by_the_rust_reproduction() -> None:
    from dastar_rs._dastar_rs import _stats, _table2_summary

    (row,) = _table2_summary([5, 5, 5, 5], ["astar", "dastar", "astar", "dastar"], [2.0, 4.0, None, 8.0], [None, 3.0, None, 5.0])
    assert row == {
        "obstacles": 5,
        "astar_ms": (2.0, 2.0, 2.0, 1),
        "dastar_ms": (4.0, 8.0, 6.0, 2),
        "reduction_pct": (3.0, 5.0, 4.0, 2),
        "astar_failures": 1,
        "dastar_failures": 0,
    }
    assert _stats([3.0, 1.0, 2.0]) == (1.0, 3.0, 2.0, 3) and _stats([]) is None
    with pytest.raises(ds.InvalidInputError, match="equally long"):
        _table2_summary([5], ["astar", "dastar"], [1.0], [None])
    with pytest.raises(ds.InvalidInputError, match="algorithm"):
        _table2_summary([5], ["bfs"], [1.0], [None])
    with pytest.raises(ds.InvalidInputError, match="time_ms"):
        _table2_summary([5], ["astar"], [float("nan")], [None])


def test_table4_summarises_the_four_variants() -> None:
    table, rows = sweep.table4(scenes=2, workers=2, progress=False, rows=True)
    assert list(table.variant) == list(sweep.VARIANTS["fly"])
    assert list(table.scenes) == [2] * 4
    d = rows[rows.variant == "dastar_trajectory"]
    assert table.reach_time_s_mean[3] == pytest.approx(d.reach_time_s.mean())
    assert table.min_clearance_m_min[3] == d.min_clearance_m.min()
    for i, variant in enumerate(sweep.VARIANTS["fly"]):
        v = rows[rows.variant == variant]
        assert table.reached[i] == int((v.outcome == "reached").sum())
        for name in sweep.TABLE4_METRICS:
            x = v[name].to_numpy(float)
            x = x[np.isfinite(x)]  # numpy's statistics, not ours
            assert table[f"{name}_mean"][i] == pytest.approx(x.mean(), rel=1e-12), (variant, name)
            assert table[f"{name}_max"][i] == pytest.approx(x.max(), rel=1e-12), (variant, name)


def test_table4_is_summarised_by_the_rust_reproduction() -> None:
    from dastar_rs._dastar_rs import _table4_summary

    flights = [ds.simulate(np.array([[0.0, 0.0, 2.0], [length, 0.0, 2.0]])) for length in (10.0, 20.0)]
    metrics = [f.metrics for f in flights]
    summary = _table4_summary("dastar_trajectory", [f.outcome for f in flights], json.dumps(metrics))
    assert summary["flown"] == 2 and summary["reached"] == 2
    distances = [m["distance_m"] for m in metrics]
    assert summary["distance_m"] == (min(distances), max(distances), sum(distances) / 2, 2)
    assert summary["min_clearance_m"] is None  # no obstacles were known
    assert summary["maps_with_violations"] == 0
    with pytest.raises(ds.InvalidInputError, match="variant"):
        _table4_summary("dastar", ["reached"], json.dumps(metrics[:1]))
    with pytest.raises(ds.InvalidInputError, match="as many outcomes"):
        _table4_summary("dastar_trajectory", ["reached"], json.dumps(metrics))
    with pytest.raises(ds.InvalidInputError, match="outcome"):
        _table4_summary("dastar_trajectory", ["landed"], json.dumps(metrics[:1]))
    with pytest.raises(ds.InvalidInputError, match="distance_m"):
        _table4_summary("dastar_trajectory", ["reached"], json.dumps([{"outcome": "reached"}]))
