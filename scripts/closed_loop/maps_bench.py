"""The closed loop on maps: each map scenario with each scripted disturbance, default planner, in MuJoCo.
Prints one markdown row per run (success, contacts, working robots at goal, sim seconds, replans,
replans refused by the plan check, CPU seconds), then for each map run both undisturbed and slowed the
settle time of the robots that never meet the slowed robot, slowed / undisturbed; with --out, writes
the rows (with per-robot settle times, closest approaches to robot 0 and to its track) as a JSON list.

    python scripts/closed_loop/maps_bench.py [--maps b-door-1.6-6,c-rooms-2x2-4,d-highway-15x2-6]
        [--kinds none,push,slow,stop] [--seed 0] [--time-limit 90] [--out rows.json]

Maps are files of scripts/maps/scenarios/ (the map benchmark). Disturbances (fixed, not aimed at the
plan): none = undisturbed; push = robot 2 shoved 1.5 m/s along +y at t = 2 s; slow = robot 0 limited
to 0.3 m/s from t = 0.5 s; stop = robot 1 fails at t = 3 s and stays, an obstacle to the others.
Replan every 1 s and right after each event, the safety filter on (`simplan run --closed-loop
--replan-on-events`). Measured in docs/closed_loop_maps.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from simplan.startup import start

SCENARIOS = Path(__file__).resolve().parents[1] / "maps" / "scenarios"
EVENTS = {
    "none": None,
    "push": {"type": "push", "time": 2.0, "robot": 2, "dv": [0.0, 1.5]},
    "slow": {"type": "speed_limit", "time": 0.5, "robot": 0, "v_max": 0.3},
    "stop": {"type": "stop", "time": 3.0, "robot": 1},
}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", default="b-door-1.6-6,c-rooms-2x2-4,d-highway-15x2-6")
    ap.add_argument("--kinds", default=",".join(EVENTS), help="comma-separated subset of " + ", ".join(EVENTS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=90.0)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    start()
    from planners.diffusion.planner import DiffusionPlanner
    from simplan.events import parse_events
    from simplan.loaders import load_scenario
    from simplan.loop import LoopConfig, run_closed_loop

    planner = DiffusionPlanner()
    rows = []
    print("| scenario | success | contacts r–r / r–o | at goal | sim s | replans | refused | CPU s |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.maps.split(","):
        base = load_scenario(str(SCENARIOS / f"{name}.yaml"))
        for kind in args.kinds.split(","):
            events = [EVENTS[kind]] if EVENTS[kind] else []
            s = dataclasses.replace(base, events=parse_events(events, f"{kind} event", base.n_robots))
            config = LoopConfig(time_limit=args.time_limit, replan_on_events=True, safety_filter=True)
            cpu = time.process_time()
            result = run_closed_loop(s, planner, config, seed=args.seed)
            cpu = time.process_time() - cpu
            rep, tracks = result.report, result.execution.positions
            closest = np.linalg.norm(tracks - tracks[:1], axis=-1).min(axis=1)  # (robot 0's own: 0)
            crossed = path_closest(tracks, 0)
            loop, ex = rep["closed_loop"], rep["execution"]
            row = {
                "scenario": f"{name}-{kind}",
                "success": bool(rep["success"]),
                "contacts": [ex["robot_robot_contacts"], ex["robot_obstacle_contacts"]],
                "at_goal": f"{loop['working_robots_reached']}/{loop['working_robots']}",
                "sim_s": round(ex["sim_seconds"], 1),
                "replans": loop["replans"],
                "refused": len(loop["rejected_infeasible"]),
                "cpu_s": round(cpu, 1),
                "fresh_plans": loop["fresh_plans"],
                "robot_radius": s.robot_radius,
                # per robot: when it settled at its goal, and how close it came to robot 0 (the slowed one)
                "settled_s": [round(float(t), 2) for t in result.execution.settle_times(s.goals)],
                "closest_to_robot0_m": [round(float(d), 3) for d in closest],
                # ... and how close its track came to any point of robot 0's track, at any times
                "path_closest_to_robot0_m": [round(float(d), 3) for d in crossed],
            }
            rows.append(row)
            print(f"| {row['scenario']} | {row['success']} | {row['contacts'][0]} / {row['contacts'][1]} | "
                  f"{row['at_goal']} | {row['sim_s']} | {row['replans']} | {row['refused']} | {row['cpu_s']} |",
                  flush=True)  # fmt: skip
    far_from_slowed(rows)
    if args.out:
        Path(args.out).write_text(json.dumps(rows, indent=1) + "\n")


MEET_M = 1.5  # m: a robot that never comes this close to the slowed robot (centres) never meets it
# ... and one whose track never comes within 2 radii + this of any point of the slowed robot's track, at
# any times, never shares space with it (a robot queued behind it through a door does)
SHARE_PAD_M = 0.3


def path_closest(tracks: np.ndarray, k: int) -> np.ndarray:
    """(N,) the closest each robot's track (N, S, 2) comes to any point of robot k's track, at any times."""
    from scipy.spatial import cKDTree

    tree = cKDTree(tracks[k, ::5])
    return np.array([tree.query(tracks[i, ::5])[0].min() for i in range(len(tracks))])


def far_from_slowed(rows: list[dict]) -> None:
    """For each map run both undisturbed and slowed: the latest settle time of the robots that never meet
    the slowed robot 0 in the slowed run, slowed / undisturbed (issue #15's target for the closed loop:
    within 1.3×), for two readings of "meet": centres within MEET_M at the same time, and tracks within
    2 radii + SHARE_PAD_M at any times (sharing space with it: a robot queued behind it through a door)."""
    by = {r["scenario"]: r for r in rows}
    for name, slow in by.items():
        base = by.get(name.removesuffix("-slow") + "-none")
        if not name.endswith("-slow") or base is None:
            continue
        share = 2 * slow["robot_radius"] + SHARE_PAD_M
        for key, d, far_words, all_words in (
            ("closest_to_robot0_m", MEET_M, f"never within {MEET_M} m of robot 0",
             f"every robot comes within {MEET_M} m of robot 0"),
            ("path_closest_to_robot0_m", share, f"whose tracks never come within {share:.2f} m of robot 0's",
             f"every robot's track comes within {share:.2f} m of robot 0's"),
        ):  # fmt: skip
            far = [i for i, x in enumerate(slow[key]) if i and x > d]
            if not far:
                print(f"{name}: {all_words}")
                continue
            a, b = max(base["settled_s"][i] for i in far), max(slow["settled_s"][i] for i in far)
            print(f"{name}: robots {far} {far_words}: settled {a:.1f} s undisturbed, {b:.1f} s slowed ({b / a:.2f}x)")


if __name__ == "__main__":
    main()
