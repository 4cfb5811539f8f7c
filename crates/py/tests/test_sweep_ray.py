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


DRIVER = textwrap.dedent(
    """
    import json, sys
    import ray
    from dastar_rs import sweep
    address = None if sys.argv[1] == "local" else sys.argv[1]
    df = sweep.run(sys.argv[5], params=json.loads(sys.argv[2]), seeds=range(int(sys.argv[3])),
                   backend="ray", address=address, workers=2, out=sys.argv[4], progress=False,
                   chunk_size=2)
    nodes = [n for n in ray.nodes() if n["Alive"]]
    print(json.dumps({"nodes": len(nodes), "ips": sorted({n["NodeManagerAddress"] for n in nodes}),
                      "rows": len(df)}))
    """
)


def run_driver(
    ns: str, address: str, out: Path, tmp: Path, task: str = "plan_path", params: dict = PARAMS, seeds: int = len(SEEDS)
) -> dict:
    script = tmp / "driver.py"
    script.write_text(DRIVER)
    done = subprocess.run(
        in_namespace(ns, sys.executable, str(script), address, json.dumps(params), str(seeds), str(out), task),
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
            deadline = time.monotonic() + 90
            while "2 node" not in _nodes_line(ns, address) and time.monotonic() < deadline:
                assert nodes[1].poll() is None, "the second Ray node exited"
                time.sleep(1)
            out = tmp / "study.parquet"
            info = run_driver(ns, address, out, tmp)
            assert info == {"nodes": 2, "ips": ["127.0.0.1"], "rows": len(local_rows)}
            remote = sweep.run("plan_path", params=PARAMS, seeds=SEEDS, out=out, progress=False)  # read back: nothing left to run
            pd.testing.assert_frame_equal(without_walls(remote), without_walls(local_rows))
        finally:
            for p in nodes:
                p.terminate()
            for p in nodes:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(timeout=20)


def _nodes_line(ns: str, address: str) -> str:
    """`2 nodes` once both nodes are in the cluster, from `ray.nodes()` in the namespace."""
    code = f"import ray; ray.init(address='{address}', log_to_driver=False); print(sum(n['Alive'] for n in ray.nodes()), 'nodes')"
    done = subprocess.run(in_namespace(ns, sys.executable, "-c", code), capture_output=True, text=True, env=ENV)
    return done.stdout


def test_ray_started_by_the_sweep_gives_the_local_rows(local_rows: pd.DataFrame, tmp_path: Path) -> None:
    with loopback_namespace("ray") as ns:
        info = run_driver(ns, "local", tmp_path / "study.parquet", tmp_path)
    assert info == {"nodes": 1, "ips": ["127.0.0.1"], "rows": len(local_rows)}
    remote = sweep.run("plan_path", params=PARAMS, seeds=SEEDS, out=tmp_path / "study.parquet", progress=False)
    pd.testing.assert_frame_equal(without_walls(remote), without_walls(local_rows))


def test_ray_turns_refused_cells_into_the_local_rows_and_resumes_past_them(tmp_path: Path) -> None:
    # JPS refuses a weight: the weight-2 cell is refused rows on Ray as it is locally.
    params = {"algorithm": ["jps"], "weight": [1.0, 2.0]}
    local = sweep.run("plan", params=params, seeds=SEEDS, workers=1, progress=False)
    assert (local.error_type == "InvalidInputError").sum() == len(SEEDS)
    out = tmp_path / "study.parquet"
    with loopback_namespace("ray") as ns:
        info = run_driver(ns, "local", out, tmp_path, task="plan", params=params)
    assert info == {"nodes": 1, "ips": ["127.0.0.1"], "rows": len(local)}
    parts = sorted(out.iterdir())
    remote = sweep.run("plan", params=params, seeds=SEEDS, out=out, progress=False)  # read back: nothing left to run
    assert sorted(out.iterdir()) == parts
    pd.testing.assert_frame_equal(without_walls(remote), without_walls(local))


def test_ray_explore_rows_equal_the_local_rows(tmp_path: Path) -> None:
    # Flights into a city the drone senses as it goes; only the timings may differ between backends.
    params = {"size_m": ["100x100x40"], "sensor": ["lidar"]}
    timings = ["real_time_factor", "replan_p50_s", "replan_p99_s"]
    local = sweep.run("explore", params=params, seeds=range(2), workers=2, progress=False)
    assert local.reached.all() and local.error.isna().all(), local.error.tolist()
    out = tmp_path / "study.parquet"
    with loopback_namespace("ray") as ns:
        info = run_driver(ns, "local", out, tmp_path, task="explore", params=params, seeds=2)
    assert info == {"nodes": 1, "ips": ["127.0.0.1"], "rows": len(local)}
    remote = sweep.run("explore", params=params, seeds=range(2), out=out, progress=False)  # read back: nothing left to run
    pd.testing.assert_frame_equal(without_walls(remote).drop(columns=timings), without_walls(local).drop(columns=timings))
