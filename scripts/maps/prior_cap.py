"""The default prior's prioritized-astar with and without its per-robot expansion cap (20 000), the same
20 s clock and order budget: CPU seconds, plan check, robots left unrouted, clock hit, orders tried, and
whether both plans are the same (docs/maps.md, fifteenth session: the uncapped retry).

    python scripts/maps/prior_cap.py SPEC [SPEC ...]
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from simplan.startup import start


def main() -> None:
    start()
    from simplan.feasibility import check_plan
    from simplan.loaders import load_scenario
    from simplan.registry import make_planner

    base = {"order_budget": 2_000_000, "time_limit": 20}
    for spec in sys.argv[1:]:
        scenario = load_scenario(spec)
        out, plans = {"spec": spec.split("/")[-1], "robots": scenario.n_robots}, {}
        for tag, options in (("cap20k", {**base, "max_expansions": 20_000}), ("nocap", base)):
            cpu = time.process_time()
            plan = make_planner("prioritized-astar", **options).plan(scenario, seed=0)
            cpu = time.process_time() - cpu
            plans[tag] = plan.positions
            out[tag] = {
                "cpu_s": round(cpu, 1),
                "feasible": check_plan(plan.positions, scenario, plan.dt)["feasible"],
                "failed": plan.info["failed_robots"],
                "clock_hit": plan.info["time_limit_hit"],
                "orders": plan.info["priority_orders_tried"],
            }
        a, b = plans["cap20k"], plans["nocap"]
        out["same"] = a.shape == b.shape and bool(np.array_equal(a, b))
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
