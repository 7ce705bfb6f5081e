"""Is the problem a failed robot leaves solvable at all? For each map file: the closed loop of
maps_bench.py's `stop` disturbance (robot 1 fails at t = 3 s) runs to one second after it; the working robots' problem
from there (the failed robot a disc obstacle) is then planned by prioritized-astar and orca-bias, and each
plan's exact check and largest goal miss are printed.

    python scripts/closed_loop/after_failure.py b-door-1.2-4,b-corridor-1.4x4-4

Measured in docs/closed_loop_maps.md (sixteenth session).
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
from maps_bench import EVENTS, SCENARIOS  # (this folder's: the same disturbance on the same files)

from simplan.startup import start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("maps", help="comma-separated map-benchmark file names (without .yaml)")
    args = ap.parse_args()
    start()
    from planners.diffusion.planner import DiffusionPlanner
    from simplan import pipeline
    from simplan.events import parse_events
    from simplan.feasibility import check_plan, describe
    from simplan.geometry import Circle
    from simplan.loaders import load_scenario
    from simplan.loop import LoopConfig, run_closed_loop

    for name in args.maps.split(","):
        base = load_scenario(str(SCENARIOS / f"{name}.yaml"))
        stop = EVENTS["stop"]
        s = dataclasses.replace(base, events=parse_events([stop], "stop", base.n_robots))
        config = LoopConfig(time_limit=stop["time"] + 1.0, replan_on_events=True, safety_filter=True)
        pos = run_closed_loop(s, DiffusionPlanner(), config).execution.positions[:, -1]
        failed = stop["robot"]
        working = [i for i in range(s.n_robots) if i != failed]
        left = dataclasses.replace(s, name=f"{name}-left", starts=pos[working], goals=s.goals[working], events=(),
                                   obstacles=tuple(s.obstacles) + (Circle(tuple(pos[failed]), s.robot_radius),))  # fmt: skip
        print(f"{name}: robot {failed} failed at {np.round(pos[failed], 2).tolist()}")
        for planner in ("prioritized-astar", "orca-bias"):
            plan, _ = pipeline.make_plan(left, planner, seed=0)
            check = check_plan(plan.positions, left, plan.dt)
            miss = float(np.linalg.norm(plan.positions[:, -1] - left.goals, axis=-1).max())
            print(f"  {planner}: {'feasible' if check['feasible'] else describe(check)}; largest goal miss {miss:.2f} m")


if __name__ == "__main__":
    main()
