"""Open loop vs closed loop under a push: swap-4, a robot shoved 3-3.5 m/s toward its nearest neighbour
shortly before they pass (the push of scripts/closed_loop/disturbance_bench.py for --seed). Writes
runs/closed_loop_push/{open,closed}/ run folders (+ open.mp4, closed.mp4) and prints the comparison.

    python scripts/closed_loop/push.py [--weights PATH] [--no-video] [--seed 0]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

from simplan.startup import start


def parse_args(default_out: str):
    ap = argparse.ArgumentParser()
    ap.add_argument("--weights", default=None, help="diffusion weights (default: the shipped ones)")
    ap.add_argument("--preset", default="fast")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--no-video", action="store_true")
    ap.add_argument(
        "--no-safety-filter", action="store_true", help="closed loop without its CBF safety layer"
    )
    ap.add_argument("--out", default=default_out)
    args = ap.parse_args()
    start(render=not args.no_video)  # the GL backend must be chosen before anything imports mujoco
    return args


def compare(scenario, args, **loop_options) -> dict:
    """Plan once, execute it open loop (events applied), then run the closed loop; both reports. Each
    run folder is what `simplan run` writes (report.json, plan.npz, run.png, report.html)."""
    import simplan
    from planners.diffusion.planner import DiffusionPlanner

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    planner = DiffusionPlanner(preset=args.preset, weights=args.weights)
    video = {k: None if args.no_video else out / f"{k}.mp4" for k in ("open", "closed")}
    open_run = simplan.run(scenario, planner, seed=args.seed, video=video["open"], progress=False)
    open_run.save(out / "open")
    loop_options.setdefault("safety_filter", not args.no_safety_filter)
    closed_run = simplan.run(scenario, planner, seed=args.seed, closed_loop=True, time_limit=args.time_limit,
                             video=video["closed"], progress=False, **loop_options)  # fmt: skip
    closed_run.save(out / "closed")
    opened, closed = open_run.report, closed_run.report
    stopped = set(closed["closed_loop"]["stopped_robots"])
    for label, rep in (("open loop", opened), ("closed loop", closed)):
        ex = rep["execution"]
        working = [i for i in range(len(ex["reached"])) if i not in stopped]
        line = (
            f"{label:12s} contacts robot–robot {ex['robot_robot_contacts']}, robot–obstacle "
            f"{ex['robot_obstacle_contacts']}; working robots at goal {sum(ex['reached'][i] for i in working)}"
            f"/{len(working)}; sim {ex['sim_seconds']:.1f} s; min distance {ex['min_robot_distance_m']:.3f} m"
        )
        if "closed_loop" in rep:
            c = rep["closed_loop"]
            line += (
                f"; {c['replans']} replans ({c['replan_wall_seconds']['mean'] or 0:.2f} s mean wall), "
                f"{len(c['rejected_infeasible'])} refused, {c['mode_changes']} mode changes"
            )
        print(line)
    print(f"reports in {out}/open and {out}/closed")
    return {"open": opened, "closed": closed}


def main():
    args = parse_args("runs/closed_loop_push")
    from disturbance_bench import push_toward_scenario, undisturbed  # this folder's script

    from planners.diffusion.planner import DiffusionPlanner
    from simplan.scenario import builtin

    # The bench's push: a seed-chosen robot shoved 3-3.5 m/s toward its nearest neighbour shortly
    # before their closest approach, the first of a fixed list that breaks the open loop.
    planner = DiffusionPlanner(preset=args.preset, weights=args.weights)
    s0 = builtin("swap-4")
    s = push_toward_scenario(s0, undisturbed(s0, planner, args.seed), args.seed)
    print("event:", json.dumps(s.events[0].to_dict()))
    compare(dataclasses.replace(s, name="swap-4-push"), args, replan_on_events=True)


if __name__ == "__main__":
    main()
