"""One default-planner plan per scenario (seed 0): CPU seconds (time.process_time), the prior it used, the
plan check, and the default (robots) timing's makespan ÷ the bound. Run once per checkout (PYTHONPATH picks
the code) to compare two versions side by side (docs/maps.md, fifteenth session).

    python scripts/maps/plan_prior_cpu.py SPEC [SPEC ...]      # a YAML path, a builtin, or MAP.map@SCEN.scen:N
"""

from __future__ import annotations

import json
import sys
import time

from simplan.startup import start


def main() -> None:
    start()
    from simplan.feasibility import check_plan
    from simplan.loaders import load_scenario
    from simplan.registry import make_planner
    from simplan.timing import time_plan

    for spec in sys.argv[1:]:
        scenario = load_scenario(spec)
        planner = make_planner("diffusion")
        cpu = time.process_time()
        plan = planner.plan(scenario, seed=0)
        cpu = time.process_time() - cpu
        ref = time_plan(plan, scenario.limits, timing="robots")
        print(json.dumps({
            "spec": spec.split("/")[-1],
            "cpu_s": round(cpu, 1),
            "prior": plan.info["prior"]["spec"].split("(used ")[-1][:40],
            "feasible": check_plan(plan.positions, scenario, plan.dt)["feasible"],
            "makespan_s": round(float(ref.finish_times().max()), 2),
            "makespan_over_bound": ref.info["makespan_over_lower_bound"],
        }), flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
