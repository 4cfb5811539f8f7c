"""The Ray backend on a real cluster shape: a head and a second node started as separate
processes, and the driver, all inside a network namespace of this test's own that holds only
loopback, so every packet stays on 127.0.0.1. The rows must equal the local backend's."""

import contextlib
import json
import os
import secrets
import socket
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest
from netns import in_namespace, loopback_namespace

from dastar_rs import sweep

pytest.importorskip("ray")

PARAMS = {"obstacles": [5, 15], "variant": ["astar", "dastar"]}
SEEDS = range(6)
RAY = str(Path(sys.executable).with_name("ray"))
# Ray's token authentication stays on: this cluster's own token, given to every node and driver
# (nothing is written to ~/.ray).
ENV = {
    **os.environ,
    "RAY_USAGE_STATS_ENABLED": "0",
    "RAY_DISABLE_DOCKER_CPU_WARNING": "1",
    "RAY_AUTH_TOKEN": secrets.token_hex(32),
}


def without_walls(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in df.columns if c.endswith("_wall_s")])


# Runs the studies it is given, one after another, on one Ray connection: the cluster at the
# address once it has the nodes asked for, or one that the first study starts ("local"). Prints
# the cluster it saw and each study's row count.
DRIVER = textwrap.dedent(
    """
    import json, sys, time
    import ray
    from dastar_rs import sweep
    address = None if sys.argv[1] == "local" else sys.argv[1]
    if address is not None:
        ray.init(address=address, log_to_driver=False)
        deadline = time.monotonic() + 90
        while sum(n["Alive"] for n in ray.nodes()) < int(sys.argv[3]):
            if time.monotonic() > deadline:
                sys.exit(f"the cluster did not reach {sys.argv[3]} nodes in 90 s")
            time.sleep(0.5)
    rows = [len(sweep.run(s["task"], params=s["params"], seeds=range(s["seeds"]), backend="ray",
                          address=address, workers=2, out=s["out"], progress=False, chunk_size=2))
            for s in json.loads(sys.argv[2])]
    nodes = [n for n in ray.nodes() if n["Alive"]]
    print(json.dumps({"nodes": len(nodes), "ips": sorted({n["NodeManagerAddress"] for n in nodes}),
                      "rows": rows}))
    """
)


def study(task: str, params: dict, seeds: int, out: Path) -> dict:
    """One study for the driver: `sweep.run(task, params, range(seeds))` into `out`."""
    return {"task": task, "params": params, "seeds": seeds, "out": str(out)}


def run_driver(ns: str, address: str, studies: list[dict], tmp: Path, nodes: int = 1) -> dict:
    script = tmp / "driver.py"
    script.write_text(DRIVER)
    done = subprocess.run(
        in_namespace(ns, sys.executable, str(script), address, json.dumps(studies), str(nodes)),
        capture_output=True, text=True, env=ENV, timeout=240, cwd=tmp,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def local_rows() -> pd.DataFrame:
    return sweep.run("plan_path", params=PARAMS, seeds=SEEDS, workers=1, progress=False)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_two_node_loopback_cluster_gives_the_local_rows(local_rows: pd.DataFrame) -> None:
    with tempfile.TemporaryDirectory(prefix="dsr") as tmp_name, loopback_namespace("ray") as ns:
        tmp = Path(tmp_name)
        # The namespace has its own port space, so any port is free there; pick one anyway.
        port = free_port()
        common = ["--block", "--node-ip-address=127.0.0.1", "--num-cpus=1", "--disable-usage-stats"]
        head = subprocess.Popen(
            in_namespace(ns, RAY, "start", "--head", f"--port={port}", "--include-dashboard=false",
                         f"--temp-dir={tmp}/ray", *common),
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=ENV,
        )  # fmt: skip
        nodes = [head]
        try:
            address = f"127.0.0.1:{port}"
            deadline = time.monotonic() + 90
            while subprocess.run(in_namespace(ns, RAY, "status", f"--address={address}"), capture_output=True, env=ENV).returncode != 0:
                assert head.poll() is None, "the Ray head exited"
                assert time.monotonic() < deadline, "the Ray head did not come up in 90 s"
                time.sleep(1)
            nodes.append(
                subprocess.Popen(
                    in_namespace(ns, RAY, "start", f"--address={address}", *common),
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    env=ENV,
                )  # fmt: skip
            )
            out = tmp / "study.parquet"
            info = run_driver(ns, address, [study("plan_path", PARAMS, len(SEEDS), out)], tmp, nodes=2)
            assert info == {"nodes": 2, "ips": ["127.0.0.1"], "rows": [len(local_rows)]}
            remote = sweep.run("plan_path", params=PARAMS, seeds=SEEDS, out=out, progress=False)  # read back: nothing left to run
            pd.testing.assert_frame_equal(without_walls(remote), without_walls(local_rows))
        finally:
            for p in nodes:
                p.terminate()
            for p in nodes:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=20)


# The studies on a Ray cluster that the sweep starts itself, all on one cluster (starting Ray
# takes longer than the studies): the plan study, a plan study with refused cells, and flights
# into a city the drone senses as it goes.
REFUSING = {"algorithm": ["jps"], "weight": [1.0, 2.0]}
EXPLORE = {"size_m": ["100x100x40"], "sensor": ["lidar"]}
EXPLORE_SEEDS = 2


@pytest.fixture(scope="module")
def ray_started_by_the_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, dict[str, Path], dict[str, list]]:
    """The driver's report, each study's output and each output's files right after the run."""
    tmp = tmp_path_factory.mktemp("ray-local")
    outs = {name: tmp / f"{name}.parquet" for name in ("plan_path", "refusing", "explore")}
    studies = [
        study("plan_path", PARAMS, len(SEEDS), outs["plan_path"]),
        study("plan", REFUSING, len(SEEDS), outs["refusing"]),
        study("explore", EXPLORE, EXPLORE_SEEDS, outs["explore"]),
    ]
    with loopback_namespace("ray") as ns:
        info = run_driver(ns, "local", studies, tmp)
    files = {name: sorted(out.iterdir()) for name, out in outs.items()}
    return info, outs, files


def test_ray_started_by_the_sweep_gives_the_local_rows(local_rows: pd.DataFrame, ray_started_by_the_sweep) -> None:
    info, outs, _ = ray_started_by_the_sweep
    assert {k: info[k] for k in ("nodes", "ips")} == {"nodes": 1, "ips": ["127.0.0.1"]}
    assert info["rows"][0] == len(local_rows)
    remote = sweep.run("plan_path", params=PARAMS, seeds=SEEDS, out=outs["plan_path"], progress=False)  # read back: nothing left to run
    pd.testing.assert_frame_equal(without_walls(remote), without_walls(local_rows))


def test_ray_turns_refused_cells_into_the_local_rows_and_resumes_past_them(ray_started_by_the_sweep) -> None:
    # JPS refuses a weight: the weight-2 cell is refused rows on Ray as it is locally.
    info, outs, files = ray_started_by_the_sweep
    local = sweep.run("plan", params=REFUSING, seeds=SEEDS, workers=1, progress=False)
    assert (local.error_type == "InvalidInputError").sum() == len(SEEDS)
    assert info["rows"][1] == len(local)
    remote = sweep.run("plan", params=REFUSING, seeds=SEEDS, out=outs["refusing"], progress=False)  # read back: nothing left to run
    assert sorted(outs["refusing"].iterdir()) == files["refusing"]
    pd.testing.assert_frame_equal(without_walls(remote), without_walls(local))


def test_ray_explore_rows_equal_the_local_rows(ray_started_by_the_sweep) -> None:
    # Only the timings may differ between backends.
    info, outs, _ = ray_started_by_the_sweep
    timings = ["real_time_factor", "replan_p50_s", "replan_p99_s"]
    local = sweep.run("explore", params=EXPLORE, seeds=range(EXPLORE_SEEDS), workers=2, progress=False)
    assert local.reached.all() and local.error.isna().all(), local.error.tolist()
    assert info["rows"][2] == len(local)
    remote = sweep.run(
        "explore", params=EXPLORE, seeds=range(EXPLORE_SEEDS), out=outs["explore"], progress=False
    )  # read back: nothing left to run
    pd.testing.assert_frame_equal(without_walls(remote).drop(columns=timings), without_walls(local).drop(columns=timings))
