"""Local Ray instance against the local process pool, at equal workers: the suite bench and the overhead.

    python scripts/bench/bench_executors.py [--workers 2] [--seeds 0-4] [--repeats 1] [--tasks 200]

1. The suite bench (`simplan bench`'s default scenarios and planners) through each executor into a fresh
   folder, alternating pool / Ray `--repeats` times; wall time of run_bench (workers' start-up
   included), Ray's `ray.init` given apart. The cells of both must agree apart from wall times (checked).
2. Per-task overhead: `--tasks` empty jobs through each executor once its workers are up.
Targets (issue #18): Ray within 15 % of the pool's wall time; overhead ≤ 50 ms per cell.
Prints the machine line; other processes share the cores, so compare the figures of one run only.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from simplan.bench import Variant, load_cell, parse_seeds, run_bench, without_wall_times
from simplan.executors import LocalExecutor, RayExecutor
from simplan.machine import machine_line
from simplan.startup import start

SUITE_SCENARIOS = "swap-4,swap-6,swap-8,swap-10,obstacle-swap-4,obstacle-swap-6"
SUITE_PLANNERS = "straight;diffusion"


def nothing(i: int) -> int:
    return i


def per_task_overhead(executor, tasks: int) -> float:
    """Seconds per empty job, workers already started (a first batch warms them)."""
    list(executor.map_unordered(nothing, [(i,) for i in range(4)]))
    t0 = time.perf_counter()
    results = sorted(v for _, v in executor.map_unordered(nothing, [(i,) for i in range(tasks)]))
    assert results == list(range(tasks))
    return (time.perf_counter() - t0) / tasks


def timed_bench(executor, scenarios, variants, seeds, out: Path) -> tuple[float, float]:
    """Wall seconds of the bench, and the seconds its cells took inside the workers (summed)."""
    t0 = time.perf_counter()
    rows = run_bench(scenarios, variants, seeds, out, progress=False, executor=executor)
    wall = time.perf_counter() - t0
    errors = [r for r in rows if r["error"]]
    assert not errors, errors[:2]
    inside = sum(load_cell(p)["cell_seconds"] for p in (out / "cells").glob("*.json"))
    return wall, inside


def cells(out: Path) -> dict:
    return {p.name: without_wall_times(load_cell(p)) for p in sorted((out / "cells").glob("*.json"))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scenarios", default=SUITE_SCENARIOS)
    ap.add_argument("--planners", default=SUITE_PLANNERS)
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--tasks", type=int, default=200)
    args = ap.parse_args()
    start()
    scenarios = args.scenarios.split(",")
    variants = [g for v in args.planners.split(";") for g in Variant.parse_grid(v)]
    seeds = parse_seeds(args.seeds)
    n_cells = len(scenarios) * len(variants) * len(seeds)
    print(machine_line(), f"· load average {os.getloadavg()[0]:.1f}")
    print(f"suite: {n_cells} cells ({args.scenarios} × {args.planners} × seeds {args.seeds}), "
          f"{args.workers} workers each")  # fmt: skip

    walls: dict[str, list[float]] = {"pool": [], "ray": []}
    inside: dict[str, list[float]] = {"pool": [], "ray": []}
    inits = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for name in ("pool", "ray") if r % 2 == 0 else ("ray", "pool"):  # alternate: load drifts
                t0 = time.perf_counter()
                with (
                    LocalExecutor(args.workers) if name == "pool" else RayExecutor(workers=args.workers) as ex
                ):
                    if name == "ray":
                        inits.append(time.perf_counter() - t0)
                    wall, cells_s = timed_bench(ex, scenarios, variants, seeds, Path(tmp, f"{name}{r}"))
                walls[name].append(wall)
                inside[name].append(cells_s)
            print(f"  repeat {r}: pool {walls['pool'][-1]:.1f} s, ray {walls['ray'][-1]:.1f} s "
                  f"(+ ray.init {inits[-1]:.1f} s); seconds inside the cells: pool {inside['pool'][-1]:.1f}, "
                  f"ray {inside['ray'][-1]:.1f}", flush=True)  # fmt: skip
            same = cells(Path(tmp, f"pool{r}")) == cells(Path(tmp, f"ray{r}"))
            assert same, "pool and Ray cells differ beyond wall times"
        with LocalExecutor(args.workers) as ex:
            pool_task = per_task_overhead(ex, args.tasks)
        with RayExecutor(workers=args.workers) as ex:
            ray_task = per_task_overhead(ex, args.tasks)

    pool, ray = statistics.median(walls["pool"]), statistics.median(walls["ray"])
    summary = {
        "cells": n_cells,
        "workers": args.workers,
        "pool_wall_s": pool,
        "ray_wall_s": ray,
        "ray_init_s": statistics.median(inits),
        "cell_seconds_sum": {k: statistics.median(v) for k, v in inside.items()},
        "ray_over_pool": ray / pool,
        "ray_over_pool_each_repeat": [r / p for r, p in zip(walls["ray"], walls["pool"])],
        "ray_over_pool_median_of_repeats": statistics.median(
            r / p for r, p in zip(walls["ray"], walls["pool"])
        ),
        "ray_over_pool_with_init": (ray + statistics.median(inits)) / pool,
        "extra_per_cell_ms": 1000 * (ray - pool) / n_cells,
        # worker time outside the cells (start-up, scheduling, idle slots at the end), per cell
        "outside_cells_per_cell_ms": {
            k: 1000 * (statistics.median(walls[k]) * args.workers - statistics.median(inside[k])) / n_cells
            for k in walls
        },
        "empty_task_ms": {"pool": 1000 * pool_task, "ray": 1000 * ray_task},
        "cells_identical_apart_from_wall_times": True,
    }
    print(json.dumps(summary, indent=1))
    print(
        f"Ray / pool wall: {ray / pool:.3f} (target ≤ 1.15); with ray.init {summary['ray_over_pool_with_init']:.3f}"
    )
    print(f"per cell: {summary['extra_per_cell_ms']:+.1f} ms vs the pool, empty task {1000 * ray_task:.1f} ms "
          f"on Ray, {1000 * pool_task:.1f} ms on the pool (target ≤ 50 ms)")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
