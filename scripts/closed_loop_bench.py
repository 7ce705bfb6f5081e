"""Open vs closed loop under scripted disturbances, over seeds (issue targets: closed loop ≥ 90 % success
where open loop fails in most).

    python scripts/closed_loop_bench.py --seeds 0-4 --out docs/closed_loop.md

Disturbances, per seed (both deterministic in the seed):
  push-toward    swap-4; a seed-chosen robot is shoved 3–3.5 m/s toward its nearest neighbour 0.5–0.8 s
                 before their closest approach (first of a fixed list that breaks the open loop)
  push-sideways  swap-4; shoved 2.5 m/s sideways; first of a fixed list (time, side) whose open loop
                 collides ≥ 0.8 s later or misses a goal (the last one tried if none does)
  obstacle  swap-4; a 0.5 m disc appears at t = 2 s where a seed-chosen robot will be 1.5 s later
Success = no contact of either kind and every robot at its goal. Replan wall times are reported too.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402


def _open_loop(s0, planner, seed):
    from simplan.sim import execute
    from simplan.timing import time_plan

    ref = time_plan(planner.plan(s0, seed=seed), s0.limits)
    return ref, execute(s0, ref)


def _breaks(s, ref, after: float) -> bool:
    """Open loop fails: a contact at least `after` s past the push (a shove that collides at once is
    beyond any planner at the robots' force limit), or a goal missed."""
    from simplan.sim import execute

    ex = execute(s, ref)
    if ex.contacts:
        return min(c.time_s for c in ex.contacts) >= after
    return not all(ex.reached)


def push_toward_scenario(s0, planner, seed: int):
    """A seed-chosen robot is shoved toward its nearest neighbour before their closest approach: the first
    of a fixed list (lead time, strength) that breaks the open loop at all (often at once)."""
    from simplan.events import Event

    ref, ex = _open_loop(s0, planner, seed)
    robot = seed % s0.n_robots
    d = np.linalg.norm(ex.positions[robot][None] - ex.positions, axis=-1)
    d[robot] = np.inf
    other, k_min = np.unravel_index(np.argmin(d), d.shape)
    for lead, strength in ((0.8, 3.0), (0.6, 3.0), (0.5, 3.5)):
        k = int(np.searchsorted(ex.times, ex.times[k_min] - lead))
        toward = ex.positions[other, k] - ex.positions[robot, k]
        dv = tuple(strength * toward / max(np.linalg.norm(toward), 1e-9))
        s = dataclasses.replace(s0, events=(Event("push", float(ex.times[k]), robot=robot, dv=dv),))
        if _breaks(s, ref, after=0.0):
            break
    return s


def push_sideways_scenario(s0, planner, seed: int):
    """A seed-chosen robot is shoved 2.5 m/s sideways (perpendicular to its motion); the first push in a
    fixed list of times and sides that breaks the open loop at least 0.8 s later is used (the last one
    tried if none does — the table then shows open-loop success)."""
    from simplan.events import Event

    ref, ex = _open_loop(s0, planner, seed)
    robot = seed % s0.n_robots
    for t_push in (1.5, 2.5, 3.5, 4.5):
        k = int(np.searchsorted(ex.times, t_push))
        v = ex.positions[robot, k + 1] - ex.positions[robot, k - 1]
        side = np.array([-v[1], v[0]]) / max(np.linalg.norm(v), 1e-9)
        for sign in (1.0, -1.0):
            dv = tuple(2.5 * sign * side)
            s = dataclasses.replace(s0, events=(Event("push", float(ex.times[k]), robot=robot, dv=dv),))
            if _breaks(s, ref, after=float(ex.times[k]) + 0.8):
                return s
    return s


def obstacle_scenario(s0, planner, seed: int):
    """A 0.5 m disc appears at t = 2 s where a seed-chosen robot's open-loop execution will be 1.5 s later."""
    from simplan.scenario import scenario_from_dict

    _, ex = _open_loop(s0, planner, seed)
    robot = seed % s0.n_robots
    k = int(np.searchsorted(ex.times, 3.5))
    c = ex.positions[robot, k].tolist()
    spec = s0.to_dict()
    spec["events"] = [
        {"type": "obstacle", "time": 2.0, "obstacle": {"type": "circle", "center": c, "radius": 0.5}}
    ]
    return scenario_from_dict(spec, source="obstacle-appears")


KINDS = {
    "push-toward": push_toward_scenario,
    "push-sideways": push_sideways_scenario,
    "obstacle": obstacle_scenario,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--preset", default="fast")
    ap.add_argument("--out", default="docs/closed_loop.md")
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    from planners.diffusion.planner import DiffusionPlanner
    from simplan.bench import parse_seeds
    from simplan.loop import run_closed_loop
    from simplan.pipeline import execute_plan
    from simplan.scenario import builtin

    planner = DiffusionPlanner(preset=args.preset)
    s0 = builtin("swap-4")
    rows = []
    for seed in parse_seeds(args.seeds):
        for kind, make in KINDS.items():
            s = make(s0, planner, seed)
            ex = execute_plan(s, planner.plan(s0, seed=seed))["execution"]
            open_ok = ex["robot_robot_contacts"] + ex["robot_obstacle_contacts"] == 0 and all(ex["reached"])
            rep = run_closed_loop(s, planner, seed=seed, time_limit=60.0, replan_on_events=True)
            walls = [r["wall_seconds"] for r in rep["replans"] if r["robots_planned"]]
            rows.append(
                {
                    "kind": kind,
                    "seed": seed,
                    "open": open_ok,
                    "closed": bool(rep["success"]),
                    "closed_sim_s": rep["execution"]["sim_seconds"],
                    "replans": len(rep["replans"]),
                    "wall_mean": float(np.mean(walls)) if walls else 0.0,
                    "wall_max": float(np.max(walls)) if walls else 0.0,
                }
            )
            print(rows[-1], flush=True)
    lines = [
        "# Closed loop under disturbances",
        "",
        f"swap-4, diffusion preset `{args.preset}`, seeds {args.seeds}; replan every 1 s and right after each event.",
        "",
        "| disturbance | open-loop success | closed-loop success | closed-loop sim time (s) | replan wall mean / max (s) |",
        "|---|---|---|---|---|",
    ]
    for kind in KINDS:
        rs = [r for r in rows if r["kind"] == kind]
        lines.append(
            f"| {kind} | {sum(r['open'] for r in rs)}/{len(rs)} | {sum(r['closed'] for r in rs)}/{len(rs)} | "
            f"{np.mean([r['closed_sim_s'] for r in rs]):.1f} | {np.mean([r['wall_mean'] for r in rs]):.2f} / "
            f"{max(r['wall_max'] for r in rs):.2f} |"
        )
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
