"""Where the chunks run: a local process pool (or this process) and Ray."""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
from typing import Any, Callable, Optional

from .tasks import _run_chunk


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _local(
    task: str, units: list[tuple[dict[str, Any], list[int]]], workers: int, finished: Callable[[list[dict[str, Any]]], None]
) -> None:
    """The local backend: ``workers`` spawned processes (fork is unsafe once the extension's
    threads exist), or this process for one worker."""
    if workers == 1 or len(units) == 1:
        for settings, seeds in units:
            finished(_run_chunk(task, settings, seeds))
        return
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, len(units)), mp_context=context) as pool:
        futures = [pool.submit(_run_chunk, task, settings, seeds) for settings, seeds in units]
        for future in concurrent.futures.as_completed(futures):
            finished(future.result())


def _ray(
    task: str,
    units: list[tuple[dict[str, Any], list[int]]],
    address: Optional[str],
    workers: Optional[int],
    map_names: set[str],
    finished: Callable[[list[dict[str, Any]]], None],
) -> None:
    """The Ray backend: one task per unit; each map file goes into the object store once."""
    try:
        import ray
    except ImportError as err:
        raise ImportError("backend='ray' needs ray: pip install 'dastar-rs[ray]'") from err
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=workers or _cores(), include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    maps = {}
    for name in sorted(map_names):
        with open(name, "rb") as f:
            maps[name] = ray.put(f.read())
    remote = ray.remote(num_cpus=1, max_retries=2)(_run_chunk)
    pending = [
        remote.remote(task, settings, seeds, maps.get(str(settings.get("map"))) if "map" in settings else None) for settings, seeds in units
    ]
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        for ref in ready:
            finished(ray.get(ref))
