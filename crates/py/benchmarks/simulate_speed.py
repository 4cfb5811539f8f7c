"""Benchmark: ``simulate`` from Python, as a user calls it, in multiples of real time.

On the paper scene (``Scene.random_urban(obstacles=10, seed=0)``, its default start and goal),
``plan_path`` gives the certified DA* curve once, outside the timing. Then each case times

    flight = dastar_rs.simulate(curve, follower=..., dt=0.001, **wind)
    flight.metrics; flight.states; flight.t

that is the simulation, its metrics, and the state log as numpy arrays: everything a user pays
for to look at a flight. The speed is the simulated time (the flight's duration) over the wall
time, the best of ``--repeat`` runs after one warm-up. Cases: the triplet and the trajectory
follower, without wind and with a 3 m/s steady wind plus 1 m/s RMS gusts, at the default
100 Hz log (``log_every=10``) and at the full 1 kHz log (``log_every=1``).

Flying a curve again reuses what depends on the curve alone (its time-optimal profile
resampled along it, its waypoints and metric samples), so after the warm-up every timed call
flies a curve already seen, as a study of one plan in several winds does. The parts are also
timed on their own (``--parts``), so where the time goes is visible: the call alone (simulation
+ metrics, returning the Flight), then ``metrics``, ``states`` and ``t``, and the first flight of
a curve (this plan's and another's flown in turn, so each call solves and resamples afresh),
and ``time_optimal(curve)`` alone, the profile such a first flight solves.
Not part of the test suite.

Run from the repository root after ``make python``::

    .venv/bin/python crates/py/benchmarks/simulate_speed.py [--repeat N] [--parts] [--cpu]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import dastar_rs as ds

WIND: dict[str, Any] = {"wind_mps": (3.0, 0.0, 0.0), "gust_rms_mps": 1.0, "wind_seed": 1}


# The clock the cases are timed with: wall time, or with ``--cpu`` this thread's CPU time (the
# simulation runs on the calling thread with the GIL released), which a busy machine disturbs less.
CLOCK: list[Callable[[], float]] = [time.perf_counter]


def best_of(repeat: int, run: Callable[[], Any]) -> float:
    """The best time of ``repeat`` calls of ``run`` after one warm-up, seconds."""
    run()
    best = float("inf")
    for _ in range(repeat):
        t0 = CLOCK[0]()
        run()
        best = min(best, CLOCK[0]() - t0)
    return best


def case(curve: Any, other: Any, settings: dict[str, Any], label: str, repeat: int, parts: bool) -> None:
    """Times one case and prints its table row (and, with ``parts``, where the time goes)."""

    def run() -> ds.Flight:
        flight = ds.simulate(curve, **settings)
        _ = (flight.metrics, flight.states, flight.t)
        return flight

    flight = run()
    duration = float(flight.t[-1])
    wall = best_of(repeat, run)
    print(f"| {label} | {duration:.2f} | {wall * 1e3:.1f} | {duration / wall:,.0f} |")
    if parts:
        call = best_of(repeat, lambda: ds.simulate(curve, **settings))
        metrics = best_of(repeat, lambda: flight.metrics)
        states = best_of(repeat, lambda: flight.states)
        times = best_of(repeat, lambda: flight.t)
        turns = best_of(repeat, lambda: (ds.simulate(curve, **settings), ds.simulate(other, **settings)))
        both = duration + float(ds.simulate(other, **settings).t[-1])
        print(
            f"|  parts: simulate() {call * 1e3:.1f} ms, .metrics {metrics * 1e3:.3f} ms, "
            f".states {states * 1e3:.3f} ms, .t {times * 1e3:.3f} ms, "
            f"two curves in turn {turns * 1e3:.1f} ms for both (first flights, "
            f"{both / turns:,.0f}× real time) | | | | | |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--parts", action="store_true", help="also time the parts on their own")
    parser.add_argument("--cpu", action="store_true", help="time with this thread's CPU time instead of wall time")
    args = parser.parse_args()
    if args.cpu:
        CLOCK[0] = time.thread_time

    scene = ds.Scene.random_urban(obstacles=10, seed=0)
    curve = ds.plan_path(scene, (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)).curve
    # Another plan, so flights can alternate between two curves (a first flight each time).
    other = ds.plan_path(ds.Scene.random_urban(obstacles=10, seed=1), (2.5, 2.5, 1.5), (57.5, 47.5, 1.5)).curve
    print(f"paper scene, seed 0: DA* curve of {curve.length():.1f} m")
    if args.parts:
        # The profile a first flight of the trajectory follower solves, on its own.
        profile = best_of(args.repeat, lambda: ds.time_optimal(curve))
        print(f"time_optimal(curve) alone: {profile * 1e3:.2f} ms")
    print()
    print(f"| follower | wind | log | flight (s) | {'CPU' if args.cpu else 'wall'} (ms) | × real time |")
    print("|---|---|---|---:|---:|---:|")
    for follower in ("triplet", "trajectory"):
        for wind_name, wind in (("none", {}), ("3 m/s + 1 m/s gusts", WIND)):
            for log_every in (10, 1):
                settings = dict(follower=follower, dt=0.001, log_every=log_every, **wind)
                label = f"{follower} | {wind_name} | {1000 // log_every} Hz"
                case(curve, other, settings, label, args.repeat, args.parts)


if __name__ == "__main__":
    main()
