"""What the warm start saves in the closed loop, and what it costs: the `fast` preset's replans started
from the prior noised to DDIM step L of 25 (the preset has L = 20) against a cold start from pure noise
(all 25 steps; the prior still guides every step through w_t).

    python scripts/closed_loop/warm_start.py --seeds 0-4 --out docs/warm_start.md

Scenarios: swap-10 with no disturbance (replan cost at N = 10) and swap-4 where a disc appears on a
robot's path at t = 2 s (the closed loop must change the plan). Per start level: closed-loop success,
replan wall time, network time, mode changes, sim time to finish.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from simplan.startup import start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--levels", default="cold,5,10,15,20", help="'cold' or DDIM step indices of 25")
    ap.add_argument("--out", default="docs/warm_start.md")
    args = ap.parse_args()
    start()
    from disturbance_bench import obstacle_scenario, undisturbed  # this folder's script

    from planners.diffusion.planner import DiffusionPlanner
    from simplan.bench import parse_seeds
    from simplan.loop import LoopConfig, run_closed_loop
    from simplan.scenario import builtin

    seeds = parse_seeds(args.seeds)
    levels = [None if v == "cold" else int(v) for v in args.levels.split(",")]
    base = DiffusionPlanner(preset="fast")
    scenarios = {
        "swap-10": lambda seed: builtin("swap-10"),
        "swap-4 + obstacle": lambda seed: obstacle_scenario(
            builtin("swap-4"), undisturbed(builtin("swap-4"), base, seed), seed
        ),
    }
    config = LoopConfig(time_limit=60.0, replan_on_events=True)
    rows = []
    for label, make in scenarios.items():
        for seed in seeds:
            scenario = make(seed)
            for level in levels:
                planner = DiffusionPlanner(preset="fast")
                planner.config = replace(planner.config, start_level=level)
                network = []
                original = planner.plan

                def plan(sc, seed=0, prior=None, _original=original, _network=network):
                    p = _original(sc, seed=seed, prior=prior)
                    _network.append(p.info["network_seconds"])
                    return p

                planner.plan = plan
                rep = run_closed_loop(scenario, planner, config, seed=seed).report
                walls = [r["wall_seconds"] for r in rep["replans"][1:] if r["robots_planned"]]
                rows.append(
                    {
                        "scenario": label,
                        "level": "cold" if level is None else str(level),
                        "seed": seed,
                        "success": bool(rep["success"]),
                        "wall": float(np.mean(walls)) if walls else 0.0,
                        "network": float(np.mean(network[1:])) if len(network) > 1 else 0.0,
                        "modes": rep["closed_loop"]["mode_changes"],
                        "replans": rep["closed_loop"]["replans"],
                        "sim_s": rep["execution"]["sim_seconds"],
                    }
                )
                print(rows[-1], flush=True)

    lines = [
        "# Warm starts in the closed loop",
        "",
        f"Preset `fast` (25 DDIM steps), seeds {args.seeds}. `cold` = every replan starts from pure noise;",
        "L = the replan starts at DDIM step L from the prior (the shifted remainder of the last plan) noised",
        "to that level, so it runs 25 − L network steps. Wall and network times are means over replans",
        "after the first (2 CPU cores, 1 torch thread). `python scripts/closed_loop/warm_start.py`",
        "",
        "| scenario | start | success | replan wall (s) | network (s) | mode changes / replans | sim time to finish (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for label in scenarios:
        for level in levels:
            key = "cold" if level is None else str(level)
            rs = [r for r in rows if r["scenario"] == label and r["level"] == key]
            lines.append(
                f"| {label} | {key} | {sum(r['success'] for r in rs)}/{len(rs)} | "
                f"{np.mean([r['wall'] for r in rs]):.3f} | {np.mean([r['network'] for r in rs]):.3f} | "
                f"{sum(r['modes'] for r in rs)} / {sum(r['replans'] for r in rs)} | "
                f"{np.mean([r['sim_s'] for r in rs]):.1f} |"
            )
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
