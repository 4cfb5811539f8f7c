"""Loads a map file with ``VoxelGrid.load`` in a fresh process and reports the time and the
process's peak resident memory before and after: shared by bench_big_mesh.py and
bench_big_cloud.py (a fresh process so the peak is the load's alone)."""

import json
import subprocess
import sys
from pathlib import Path

CHILD = r"""
import json, sys, time
from dastar_rs import VoxelGrid
def hwm():
    # VmHWM starts afresh at exec (ru_maxrss would carry the parent's peak over).
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
before = hwm()
t = time.perf_counter()
grid, report = VoxelGrid.load(sys.argv[1], resolution=float(sys.argv[2]), return_report=True)
elapsed = time.perf_counter() - t
after = hwm()
print(json.dumps({"s": elapsed, "rss_before": before, "rss_after": after, "shape": grid.shape,
                  "occupied": grid.occupied_count, "points": (report or {}).get("points")}))
"""


def load_in_fresh_process(path: Path, resolution: float = 1.0) -> dict:
    """``s`` (load time), ``rss_before`` / ``rss_after`` (MB), ``shape``, ``occupied`` and, for
    point clouds, ``points``."""
    out = subprocess.run([sys.executable, "-c", CHILD, str(path), str(resolution)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)
