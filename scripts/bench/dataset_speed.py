"""Training-set throughput: trajectories per second of `simplan dataset` on 1 and 2 workers (short runs).

    python scripts/bench/dataset_speed.py [--n 300] [--workers 1 2]

Prints the machine (CPU model, cores, load average — other processes share the cores and slow the
figures down), then for each worker count the wall time, trajectories/s and the projected time of the
full 20,000 (target: ≤ 15 minutes on 2 cores, i.e. ≥ 22 trajectories/s).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from planners.data.dataset import DatasetConfig, build_dataset
from simplan.machine import machine_line
from simplan.startup import start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300, help="trajectories per run (default 300)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--seed", type=int, default=12345)
    args = ap.parse_args()
    start()
    print(machine_line())
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    # chunks of 25 so both workers stay busy to the end of a short run; same per-chunk work otherwise
    cfg = replace(DatasetConfig(n=args.n, seed=args.seed), chunk_size=25)
    for workers in args.workers:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            cpu0 = os.times()
            s = build_dataset(cfg, Path(tmp) / "bench.npz", workers=workers, progress=False)
            wall = time.perf_counter() - t0
            cpu = os.times()
            child_cpu = (cpu.children_user + cpu.children_system) - (
                cpu0.children_user + cpu0.children_system
            )
        rate = args.n / wall
        print(
            f"workers {workers}: {args.n} trajectories in {wall:.1f} s = {rate:.1f} traj/s "
            f"({1000 * child_cpu / args.n:.0f} ms CPU each, {sum(s['rejects'].values())} rejects); "
            f"20,000 would take {20000 / rate / 60:.1f} min"
        )
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
