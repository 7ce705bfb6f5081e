"""Open vs closed loop under scripted disturbances, over seeds (issue targets: closed loop ≥ 90 % success
where open loop fails in most).

    python scripts/closed_loop/disturbance_bench.py --seeds 0-4 --out docs/closed_loop.md

Disturbances, per seed (both deterministic in the seed):
  push-toward    swap-4; a seed-chosen robot is shoved 3–3.5 m/s toward its nearest neighbour 0.5–0.8 s
                 before their closest approach (first of a fixed list that breaks the open loop)
  push-sideways  swap-4; shoved 2.5 m/s sideways; first of a fixed list (time, side) whose open loop
                 collides ≥ 0.8 s later or misses a goal (the last one tried if none does)
  obstacle       swap-4; a 0.5 m disc appears at t = 2 s where a seed-chosen robot will be 1–3 s later
                 (first lead time in a fixed list that lands clear of every robot and breaks the open loop)
  stop           swap-4; a seed-chosen robot fails mid-swap (first time in a fixed list whose open loop
                 then has a contact): it stays put, an obstacle to the others
  slow           swap-4; a seed-chosen robot's speed limit drops to 0.3 m/s (first time in a fixed list
                 whose open loop breaks): it lags behind its plan
Each is run open loop and closed loop, each without and with the CBF safety filter. Success = no contact
of either kind and every working robot at its goal. Replan wall times are reported too; for pushes, whether
the push was physically avoidable at all (pair_avoidable).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import NamedTuple

import numpy as np

from simplan.startup import start


class Undisturbed(NamedTuple):
    """One seed's plan of the undisturbed scenario, its reference and its open-loop execution: every
    disturbance of that seed is aimed with it, so it is computed once."""

    plan: object
    ref: object
    ex: object


def undisturbed(s0, planner, seed: int) -> Undisturbed:
    from simplan.sim import execute
    from simplan.timing import time_plan

    plan = planner.plan(s0, seed=seed)
    ref = time_plan(plan, s0.limits)
    return Undisturbed(plan, ref, execute(s0, ref))


def _breaks(s, ref, after: float, ignore=()) -> bool:
    """Open loop fails: a contact at least `after` s past the push (a shove that collides at once is
    beyond any planner at the robots' force limit), or a goal missed (robots in `ignore` excepted)."""
    from simplan.sim import execute

    ex = execute(s, ref)
    if ex.contacts:
        return min(c.time_s for c in ex.contacts) >= after
    return not all(r for i, r in enumerate(ex.reached) if i not in ignore)


def push_avoidable(s, ex, accel: float) -> bool:
    """The scenario's push against its open-loop execution: avoidable for the pushed robot and each
    neighbour (pair_avoidable at the push instant, the push's dv added)?"""
    from controllers.safety import pair_avoidable

    push = next(e for e in s.events if e.type == "push")
    k = int(np.searchsorted(ex.times, push.time))
    dt = ex.times[k + 1] - ex.times[k - 1]
    vel = (ex.positions[:, k + 1] - ex.positions[:, k - 1]) / dt
    vel[push.robot] += np.asarray(push.dv)
    i = push.robot
    return all(
        pair_avoidable(ex.positions[j, k] - ex.positions[i, k], vel[j] - vel[i], accel, 2 * s.robot_radius)
        for j in range(s.n_robots)
        if j != i
    )


def push_toward_scenario(s0, base: Undisturbed, seed: int):
    """A seed-chosen robot is shoved toward its nearest neighbour before their closest approach: the first
    of a fixed list (lead time, strength) that breaks the open loop at all (often at once)."""
    from simplan.events import Event

    ref, ex = base.ref, base.ex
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


def push_sideways_scenario(s0, base: Undisturbed, seed: int):
    """A seed-chosen robot is shoved 2.5 m/s sideways (perpendicular to its motion); the first push in a
    fixed list of times and sides that breaks the open loop at least 0.8 s later is used (the last one
    tried if none does — the table then shows open-loop success)."""
    from simplan.events import Event

    ref, ex = base.ref, base.ex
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


def obstacle_scenario(s0, base: Undisturbed, seed: int):
    """A 0.5 m disc appears at t = 2 s where a seed-chosen robot's open-loop execution will be a little
    later: the first lead time in a fixed list for which the disc lands clear of every robot and the open
    loop then breaks (the last placement clear of the robots if none breaks it)."""
    from simplan.scenario import scenario_from_dict

    ref, ex = base.ref, base.ex
    robot = seed % s0.n_robots
    k_now = int(np.searchsorted(ex.times, 2.0))
    chosen = None
    for lead in (1.5, 2.0, 2.5, 1.0, 3.0):
        k = int(np.searchsorted(ex.times, 2.0 + lead))
        c = ex.positions[robot, min(k, len(ex.times) - 1)]
        if np.linalg.norm(ex.positions[:, k_now] - c, axis=1).min() <= 0.5 + s0.robot_radius + 0.1:
            continue  # would land on (or graze) a robot at t = 2 s: the event would be skipped
        spec = s0.to_dict()
        spec["events"] = [
            {
                "type": "obstacle",
                "time": 2.0,
                "obstacle": {"type": "circle", "center": c.tolist(), "radius": 0.5},
            }
        ]
        chosen = scenario_from_dict(spec, source="obstacle-appears")
        if _breaks(chosen, ref, after=0.0):
            break
    return chosen if chosen is not None else s0


def stop_scenario(s0, base: Undisturbed, seed: int):
    """A seed-chosen robot fails (stops for good) mid-swap: the first time in a fixed list at which the
    open loop then has a contact (the others drive into it); the last one tried if none does."""
    from simplan.events import Event

    ref = base.ref
    robot = seed % s0.n_robots
    for t_stop in (2.5, 2.0, 3.0, 3.5, 1.5):
        s = dataclasses.replace(s0, events=(Event("stop", t_stop, robot=robot),))
        if _breaks(s, ref, after=0.0, ignore=(robot,)):
            return s
    return s


def slow_scenario(s0, base: Undisturbed, seed: int):
    """A seed-chosen robot's speed limit drops to 0.3 m/s (a weak motor) at a time in a fixed list: the
    first whose open loop breaks (contact or a goal missed); the last one tried if none does."""
    from simplan.events import Event

    ref = base.ref
    robot = seed % s0.n_robots
    for t_slow in (1.0, 1.5, 2.0, 0.5):
        s = dataclasses.replace(s0, events=(Event("speed_limit", t_slow, robot=robot, v_max=0.3),))
        if _breaks(s, ref, after=0.0):
            return s
    return s


KINDS = {
    "push-toward": push_toward_scenario,
    "push-sideways": push_sideways_scenario,
    "obstacle": obstacle_scenario,
    "stop": stop_scenario,
    "slow": slow_scenario,
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--preset", default="fast")
    ap.add_argument("--out", default="docs/closed_loop.md")
    ap.add_argument("--kinds", default=",".join(KINDS), help="comma-separated subset of " + ", ".join(KINDS))
    args = ap.parse_args()
    start()
    from planners.diffusion.planner import DiffusionPlanner
    from simplan.bench import parse_seeds
    from simplan.loop import LoopConfig, run_closed_loop
    from simplan.outcome import success
    from simplan.pipeline import execute_plan
    from simplan.scenario import builtin

    planner = DiffusionPlanner(preset=args.preset)
    s0 = builtin("swap-4")
    accel = 0.9 * 80.0 / 10.0  # what the safety filter may use: 0.9 × force limit / mass
    kinds = args.kinds.split(",")
    rows = []
    for seed in parse_seeds(args.seeds):
        base = undisturbed(s0, planner, seed)
        for kind in kinds:
            s = KINDS[kind](s0, base, seed)
            row = {"kind": kind, "seed": seed}
            if kind.startswith("push"):
                row["avoidable"] = push_avoidable(s, base.ex, accel)
            for safety in (False, True):
                tag = "+filter" if safety else ""
                opened = execute_plan(s, base.plan, safety_filter=safety)
                row["open" + tag] = success(opened)
                config = LoopConfig(time_limit=60.0, replan_on_events=True, safety_filter=safety)
                rep = run_closed_loop(s, planner, config, seed=seed).report
                walls = [r["wall_seconds"] for r in rep["replans"][1:] if r["robots_planned"]]
                row["closed" + tag] = bool(rep["success"])
                row["closed_sim_s" + tag] = rep["execution"]["sim_seconds"]
                row["walls" + tag] = walls
            rows.append(row)
            print(row | {"walls": None, "walls+filter": None}, flush=True)
    lines = [
        "# Closed loop under disturbances",
        "",
        f"swap-4, diffusion preset `{args.preset}`, seeds {args.seeds}; replan every 1 s and right after each event",
        "(`simplan run --closed-loop --replan-on-events`). Success = no contact of either kind and every working",
        "robot at its goal. `+ filter` = the CBF safety filter between PD controller and motors (`--safety-filter`).",
        "Replan wall times are over the replans after the first, both closed-loop runs.",
        "`python scripts/closed_loop/disturbance_bench.py --seeds " + args.seeds + "`",
        "",
        "| disturbance | open loop | open + filter | closed loop | closed + filter | closed-loop sim time (s) | replan wall mean / max (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for kind in kinds:
        rs = [r for r in rows if r["kind"] == kind]
        walls = [w for r in rs for w in r["walls"] + r["walls+filter"]]

        def count(key, rs=rs):
            return f"{sum(r[key] for r in rs)}/{len(rs)}"

        lines.append(
            f"| {kind} | {count('open')} | {count('open+filter')} | {count('closed')} | {count('closed+filter')} | "
            f"{np.mean([r['closed_sim_s'] for r in rs]):.1f} | "
            f"{np.mean(walls) if walls else 0:.2f} / {max(walls) if walls else 0:.2f} |"
        )
    pushes = [r for r in rows if "avoidable" in r]
    if pushes:
        avoidable = [r for r in pushes if r["avoidable"]]
        lines += [
            "",
            f"Pushes physically avoidable at all (`pair_avoidable`: with both robots of every pair using "
            f"{accel:.1f} m/s² from the push instant, braking or separating, they would not touch): "
            f"{len(avoidable)}/{len(pushes)}. Closed loop + filter on those: "
            f"{sum(r['closed+filter'] for r in avoidable)}/{len(avoidable)}; on the others: "
            f"{sum(r['closed+filter'] for r in pushes if not r['avoidable'])}/{len(pushes) - len(avoidable)}.",
        ]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
