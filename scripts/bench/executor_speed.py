"""Executor speed: MuJoCo execution (sim s per wall s), 640×480 render cost, ruckig timing cost.

    python scripts/bench/executor_speed.py [--repeats 3]

Prints the machine (CPU, cores, load average: other processes share the cores and slow every figure
down; CPU-seconds figures are given beside wall-clock ones for that reason) and medians of:
- headless execution of swap-10 and swap-32, both a contact-free plan (all robots rotate half a turn
  along the circle, same direction) and the straight-line plan (robots pile up in the middle: contacts
  the whole time). Target: ≥ 100× real time for 10 robots.
- render cost per 640×480 frame of swap-10 with trails (target ≥ 25 fps), scene + GL + mp4 encoding.
- ruckig timing (time_plan) for 10 robots: straight plan, and a jittery (diffusion-like) one.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from stopwatch import timed  # this folder's helper

from simplan.machine import machine_line
from simplan.render import select_gl_backend
from simplan.startup import start


def rotate_plan(scenario, dt=0.1):
    """Every robot rides the circle half a turn counter-clockwise at v_max: antipodal goals, no contact."""
    from simplan.plan import Plan

    radius = float(np.linalg.norm(scenario.starts[0]))
    angle0 = np.arctan2(scenario.starts[:, 1], scenario.starts[:, 0])
    seconds = np.pi * radius / scenario.limits.v_max
    s = np.linspace(0.0, np.pi, int(np.ceil(seconds / dt)) + 1)
    ang = angle0[:, None] + s[None]
    return Plan(radius * np.stack([np.cos(ang), np.sin(ang)], -1), dt)


def bench_execution(repeats: int) -> None:
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.sim import execute
    from simplan.timing import time_plan

    print("\nexecution, headless (physics 2 ms, control 10 ms), median of", repeats)
    for name in ("swap-10", "swap-32"):
        scenario = load_scenario(name)
        for label, plan in (
            ("no contact", rotate_plan(scenario)),
            ("straight", StraightPlanner().plan(scenario)),
        ):
            ref = time_plan(plan, scenario.limits)
            ex, wall, cpu = timed(lambda ref=ref, sc=scenario: execute(sc, ref), repeats)
            print(
                f"  {name:8s} {label:10s} sim {ex.sim_seconds:5.1f} s  wall {wall:6.3f} s  "
                f"{ex.sim_seconds / wall:6.1f}x real time  ({ex.sim_seconds / cpu:6.1f}x per CPU-s)  "
                f"contacts {len(ex.contacts)}"
            )


def bench_render(frames: int) -> None:
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.render import VideoRecorder
    from simplan.sim import Simulation
    from simplan.timing import time_plan

    scenario = load_scenario("swap-10")
    ref = time_plan(StraightPlanner().plan(scenario), scenario.limits)
    with tempfile.TemporaryDirectory() as tmp:
        sim = Simulation(scenario)
        sim.follow(ref)
        rec = VideoRecorder(Path(tmp) / "bench.mp4")
        walls, cpus = [], []

        def frame(s):
            w, c = time.perf_counter(), time.process_time()
            rec(s)
            walls.append(time.perf_counter() - w)
            cpus.append(time.process_time() - c)

        frame.fps = rec.fps
        sim.run_until((frames - 1) / rec.fps, on_frame=frame)
        rec.close()
    wall, cpu = statistics.median(walls[1:]), statistics.median(cpus[1:])  # first frame opens GL
    print(f"\nrender swap-10 640x480 with trails, {len(walls)} frames (median, encoding included):")
    print(
        f"  {wall * 1e3:6.1f} ms/frame wall = {1 / wall:5.1f} fps   ({cpu * 1e3:6.1f} CPU-ms in this process)"
    )


def bench_timing(repeats: int) -> None:
    from planners.straight import StraightPlanner
    from simplan.loaders import load_scenario
    from simplan.plan import Plan
    from simplan.timing import time_plan

    scenario = load_scenario("swap-10")
    straight = StraightPlanner().plan(scenario)
    noisy = straight.positions.copy()
    noisy[:, 1:-1] += np.random.default_rng(0).normal(0.0, 0.004, noisy[:, 1:-1].shape)
    print(f"\nruckig timing, 10 robots, median of {repeats}:")
    for label, plan in (("straight", straight), ("jitter 4 mm", Plan(noisy, straight.dt))):
        ref, wall, cpu = timed(lambda plan=plan: time_plan(plan, scenario.limits), repeats)
        print(
            f"  {label:12s} T={plan.horizon:3d} waypoints  {wall * 1e3:7.1f} ms wall ({cpu * 1e3:7.1f} CPU-ms)  "
            f"stretch {ref.stretch:.3f}  duration {ref.duration_s:.2f} s"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--frames", type=int, default=90, help="frames rendered for the render figure")
    args = ap.parse_args()
    start()
    backend = select_gl_backend(required=False)  # before anything imports mujoco
    import mujoco
    import ruckig

    print(machine_line())
    print(f"mujoco {mujoco.__version__}, ruckig {getattr(ruckig, '__version__', '?')}, GL backend {backend}")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    bench_execution(args.repeats)
    if backend:
        bench_render(args.frames)
    else:
        print("\nrender: skipped (no GL backend)", file=sys.stderr)
    bench_timing(max(5, args.repeats))
    print(f"\nload average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
