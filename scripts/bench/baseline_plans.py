"""Plan-only A/B of the baseline planners on scenario files: CPU seconds, exact check, makespan.

    python scripts/bench/baseline_plans.py scripts/maps/scenarios/e-*.yaml \
        --planner prioritized-astar --variants "default;weight=1" [--jsonl OUT.jsonl]

No physics: each plan is checked with simplan.feasibility.check_plan (swept, exact) and its end points
against the goals. One line per (file, variant); the same process runs every variant, so the CPU times
(time.process_time) of one run compare fairly even on a shared machine.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from stopwatch import measure  # this folder's helper

from simplan.feasibility import check_plan
from simplan.loaders import load_scenario
from simplan.outputs import emit_row
from simplan.registry import make_planner

INFO_KEYS = ("attempts", "failed_per_attempt", "failed_robots", "stop", "expanded_total", "robots_at_goal")


def options(text: str) -> dict:
    if text in ("", "default"):
        return {}
    return dict(kv.split("=", 1) for kv in text.split("+"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--planner", default="prioritized-astar")
    ap.add_argument("--variants", default="default", help="';'-separated, each 'default' or k=v+k=v")
    ap.add_argument("--jsonl", help="append one JSON line per cell here")
    args = ap.parse_args()
    for f in args.files:
        scenario = load_scenario(f)
        for variant in args.variants.split(";"):
            planner = make_planner(args.planner, **options(variant))
            plan, wall, cpu = measure(lambda p=planner, s=scenario: p.plan(s, seed=0))
            check = check_plan(plan.positions, scenario, plan.dt)
            miss = int((np.linalg.norm(plan.positions[:, -1] - scenario.goals, axis=-1) > 0.1).sum())
            row = {
                "file": Path(f).stem,
                "planner": args.planner,
                "variant": variant,
                "cpu_s": round(cpu, 2),
                "wall_s": round(wall, 2),
                "feasible": bool(check["feasible"]) and miss == 0,
                "violations": check["violation_count"],
                "goals_missed": miss,
                "makespan_s": round(plan.seconds, 1),
            } | {k: plan.info[k] for k in INFO_KEYS if k in plan.info}
            emit_row(row, args.jsonl)


if __name__ == "__main__":
    main()
