"""Is the network the bottleneck on maps? Plan-only, per weights file: the guided samples before and after
the refine, each checked exactly (issue #13, part 3).

    python scripts/model/map_samples.py scripts/maps/scenarios/b-door-1.2-4.yaml ... \
        --weights default v3 --seeds 0-2 [--jsonl OUT.jsonl]

The diffusion planner as it ships (its default prior, candidates and refine); the raw samples (the
network's guided output, before the refine) are taken from the sampler's result and checked with
simplan.feasibility.check_plan like the plan itself. One JSON line per (file, weights, seed): raw and
refined candidates feasible, the raw samples' violation count and deepest violation, the plan's
feasibility and CPU seconds. If random-circle training data were the limit among walls, the raw samples
would fail the check there and better-trained weights would not change that.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from simplan.bench import parse_seeds
from simplan.feasibility import check_plan
from simplan.loaders import load_scenario
from simplan.outputs import emit_row
from simplan.registry import make_planner
from simplan.startup import start


def plan_with_raw(planner, scenario, seed: int):
    """planner.plan(), also returning the sampler's raw (unrefined) candidates, (B, N, T, 2)."""
    captured = {}
    sample = planner._sample

    def keep(*args, **kwargs):
        captured["result"] = result = sample(*args, **kwargs)
        return result

    planner._sample = keep
    try:
        c0 = time.process_time()
        plan = planner.plan(scenario, seed=seed)
        cpu = time.process_time() - c0
    finally:
        planner._sample = sample
    res = captured["result"]
    raw = res.raw_positions if res.raw_positions is not None else res.positions
    return plan, raw.reshape(-1, scenario.n_robots, *raw.shape[1:]), cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+")
    ap.add_argument("--weights", nargs="+", default=["default"])
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument(
        "--prior", default=None, help="the planner's --prior (default: its own; 'none': no prior)"
    )
    ap.add_argument("--jsonl", help="append one JSON line per cell here")
    args = ap.parse_args()
    start()
    for w in args.weights:
        planner = make_planner("diffusion", weights=None if w == "default" else w, prior=args.prior)
        for f in args.files:
            scenario = load_scenario(f)
            for seed in parse_seeds(args.seeds):
                plan, raws, cpu = plan_with_raw(planner, scenario, seed)
                raw_checks = [check_plan(team, scenario, plan.dt) for team in raws]
                check = check_plan(plan.positions, scenario, plan.dt)
                miss = int((np.linalg.norm(plan.positions[:, -1] - scenario.goals, axis=-1) > 0.1).sum())
                depths = [v["depth_m"] for c in raw_checks for v in c["violations"]]
                row = {
                    "file": Path(f).stem,
                    "weights": w,
                    "prior": args.prior or "default",
                    "seed": seed,
                    "raw_feasible": sum(bool(c["feasible"]) for c in raw_checks),
                    "refined_feasible": plan.info["candidates_feasible"],
                    "candidates": len(raws),
                    "raw_violations": sum(c["violation_count"] for c in raw_checks),
                    "raw_worst_depth_m": round(max(depths, default=0.0), 4),
                    "plan_feasible": bool(check["feasible"]) and miss == 0,
                    "chosen": plan.info["chosen_candidate"],
                    "cpu_s": round(cpu, 2),
                }
                emit_row(row, args.jsonl)


if __name__ == "__main__":
    main()
