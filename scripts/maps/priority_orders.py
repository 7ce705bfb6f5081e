"""How much the priority order of the prior's plan matters: prioritized-astar in one order at a time, its
grid makespan, and the diffusion plan that follows that plan (the default sampler and polish, the plan as
a `file:` prior), timed by the default (robots) timing. docs/makespan.md, tenth session.

    python scripts/maps/priority_orders.py scripts/maps/scenarios/b-door-2.0-6-r06.yaml [--orders 30]
        [--seed 0] [--order-seed 1] [--out runs/orders.jsonl]

--orders: random priority orders (drawn from --order-seed), after the distance order (longest straight
distance first). One JSON line per order: the order, grid makespan, sum of arrival steps, the diffusion
draw's unpolished team makespan, its polished one, the timed reference makespan / bound, CPU seconds.
At the end, the Spearman rank correlation of each cheap figure with the final ratio.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

from planners.diffusion.planner import PRIOR_ASTAR_SECONDS, PRIOR_EXPANSIONS, DiffusionPlanner
from planners.prioritized_astar import PrioritizedAStarPlanner
from simplan.loaders import load_scenario
from simplan.plan import Plan, save_plan
from simplan.startup import apply_thread_policy
from simplan.timing import time_plan


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("--orders", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0, help="the diffusion planner's seed")
    ap.add_argument("--order-seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    apply_thread_policy()
    scenario = load_scenario(args.scenario)
    n = scenario.n_robots
    straight = np.linalg.norm(scenario.goals - scenario.starts, axis=1)
    rng = np.random.default_rng(args.order_seed)
    orders = [sorted(range(n), key=lambda i: -straight[i])] + [[int(i) for i in rng.permutation(n)] for _ in range(args.orders)]
    diffusion = DiffusionPlanner()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for order in orders:
            pa = PrioritizedAStarPlanner(order=order, max_expansions=PRIOR_EXPANSIONS, time_limit=PRIOR_ASTAR_SECONDS)
            grid = pa.plan(scenario)
            path = Path(tmp) / "prior.npz"
            save_plan(Plan(positions=grid.positions, dt=grid.dt, info={}), path)
            diffusion.prior_spec = f"file:{path}"
            cpu = time.process_time()
            plan = diffusion.plan(scenario, seed=args.seed)
            cpu = time.process_time() - cpu
            ref = time_plan(plan, scenario.limits, timing="robots")
            polish = plan.info.get("time_polish", {})
            rows.append({
                "order": order, "grid_makespan_s": grid.info["grid_makespan_s"], "arrival_steps_sum": sum(grid.info["arrival_steps"]),
                "failed": len(grid.info["failed_robots"]), "unpolished_s": polish.get("makespan_before_s"),
                "polished_s": polish.get("makespan_after_s"), "ratio": ref.info["makespan_over_lower_bound"], "cpu_s": round(cpu, 2),
            })
            print(json.dumps(rows[-1]), flush=True)
    if args.out:
        args.out.write_text("".join(json.dumps(r) + "\n" for r in rows))
    ratio = [r["ratio"] for r in rows]
    print(f"ratio over {len(rows)} orders: min {min(ratio):.3f} median {np.median(ratio):.3f} max {max(ratio):.3f}; "
          f"the distance order {ratio[0]:.3f}")
    for key in ("grid_makespan_s", "arrival_steps_sum", "unpolished_s"):
        values = [r[key] if r[key] is not None else np.inf for r in rows]
        print(f"spearman({key}, ratio) = {spearmanr(values, ratio)[0]:.2f}")


if __name__ == "__main__":
    main()
