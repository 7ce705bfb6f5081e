"""One default diffusion plan with a chosen polish gate: CPU seconds, peak memory, what the polish tried.

    python scripts/maps/polish_cost.py scripts/maps/scenarios/e-blocks-100.yaml [--seed 0]
        [--polish-robots 100] [--crowd-above 24] [--crowd-stages 10]

--polish-robots: the planner's gate (`diffusion:polish_robots=`; teams above it are handed on unpolished);
--crowd-above: PolishConfig.crowd_above (teams above it sum the polish's pair term over the blocks that
meet; a large value forces the dense sum, for a before/after on one plan); --crowd-stages:
PolishConfig.max_stages_crowds (6 is the budget before the ninth session). CPU seconds by
time.process_time, the process's peak resident memory after the plan and its default timing
(resource.getrusage), the executed-reference makespan / bound of the default timing. docs/maps.md, ninth
session.
"""

from __future__ import annotations

import argparse
import resource
import time
from dataclasses import replace

from planners.diffusion.planner import POLISH_ROBOTS, DiffusionPlanner
from simplan.loaders import load_scenario
from simplan.startup import apply_thread_policy
from simplan.timing import time_plan


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--polish-robots", type=int, default=POLISH_ROBOTS)
    ap.add_argument("--crowd-above", type=int, default=None)
    ap.add_argument("--crowd-stages", type=int, default=None)
    args = ap.parse_args()
    apply_thread_policy()  # one thread per pool, as the CLI runs
    scenario = load_scenario(args.scenario)
    planner = DiffusionPlanner(polish_robots=args.polish_robots)
    for field, value in (("crowd_above", args.crowd_above), ("max_stages_crowds", args.crowd_stages)):
        if value is not None:
            planner.polish_config = replace(planner.polish_config, **{field: value})
    t0 = time.process_time()
    plan = planner.plan(scenario, seed=args.seed)
    cpu = time.process_time() - t0
    ref = time_plan(plan, scenario.limits)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # Linux: kB
    polish = plan.info.get("time_polish", {})
    tried = [(t["clock_over_bound"], t["feasible"]) for t in polish.get("tried", [])]
    print(
        f"{scenario.name} seed {args.seed}: N={scenario.n_robots} plan CPU {cpu:.1f} s, peak {peak:.2f} GB, "
        f"polish CPU {polish.get('cpu_s', 0.0):.1f} s, accepted {polish.get('accepted')}, "
        f"clock {polish.get('clock_over_bound')} x bound, makespan / bound {ref.info['makespan_over_lower_bound']:.3f} "
        f"({ref.method}); stages {tried}"
    )


if __name__ == "__main__":
    main()
