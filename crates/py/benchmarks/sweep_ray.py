"""Benchmark: ``sweep.table2(maps=N)`` on a local Ray cluster of 1 and of 2 worker CPUs.

For each worker count the script starts Ray (``ray.init(num_cpus=k)``), warms its workers up
with a small study (so process start-up is not timed), times ``sweep.table2(maps, backend="ray")``
(3 obstacle counts × N maps, A* and DA*: 6 N rows), and shuts Ray down. It then checks that the
rows of all runs are identical apart from the ``_wall_s`` columns and prints the wall times and
the speed-up. Not part of the test suite.

Ray registers its nodes under the machine's network address outside a network namespace, so run
it inside a loopback-only one, from the repository root after ``make python``::

    ip netns add dsbench && ip netns exec dsbench ip link set lo up
    ip netns exec dsbench .venv/bin/python crates/py/benchmarks/sweep_ray.py --maps 300
    ip netns delete dsbench
"""

from __future__ import annotations

import argparse
import os
import secrets
import time

import pandas as pd
import ray

from dastar_rs import sweep


def timed_table2(maps: int, cpus: int) -> tuple[float, pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)
    try:
        # Start every worker process before timing.
        sweep.table2(maps=2 * cpus, backend="ray", workers=cpus, progress=False)
        clock = time.perf_counter()
        table, astar, dastar = sweep.table2(maps=maps, backend="ray", workers=cpus, progress=False, rows=True)
        return time.perf_counter() - clock, table, astar, dastar
    finally:
        ray.shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", type=int, default=300, help="maps per obstacle count (default 300)")
    parser.add_argument("--cpus", default="1,2", help="worker counts to compare (default 1,2)")
    args = parser.parse_args()
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    # The local clusters' token (Ray's token authentication stays on; nothing goes to ~/.ray).
    os.environ.setdefault("RAY_AUTH_TOKEN", secrets.token_hex(32))
    counts = [int(c) for c in args.cpus.split(",")]
    results = {k: timed_table2(args.maps, k) for k in counts}
    drop = lambda df: df.drop(columns=[c for c in df.columns if c.endswith("_wall_s")])  # noqa: E731
    first = results[counts[0]]
    for k in counts[1:]:
        for a, b in zip(first[2:], results[k][2:]):
            pd.testing.assert_frame_equal(drop(a), drop(b))
    rows = len(first[2]) + len(first[3])
    print(f"table2(maps={args.maps}): {rows} rows, identical apart from _wall_s for CPUs {counts}")
    for k in counts:
        seconds = results[k][0]
        print(f"  {k} Ray worker CPU(s): {seconds:7.2f} s  ({rows / seconds:6.1f} rows/s)  speed-up {results[counts[0]][0] / seconds:.2f}x")
    print(sweep.markdown(results[counts[-1]][1]))


if __name__ == "__main__":
    main()
