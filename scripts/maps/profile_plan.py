"""Where one diffusion plan spends CPU time and memory: prior, network + guidance, refine, checks.

    python scripts/maps/profile_plan.py scripts/maps/scenarios/e-blocks-100.yaml [--seed 0] [--prior SPEC]

CPU seconds (time.process_time, so the figures mean something on a shared machine) and the process's
peak resident memory after each stage (resource.getrusage; it only grows, so a stage that raises it is
the one that allocated). Prints one line per stage and the plan's check.
"""

from __future__ import annotations

import argparse
import resource
import time

import planners.diffusion.guided as guided
import planners.diffusion.planner as planner_module
from planners.diffusion.planner import DiffusionPlanner
from simplan.loaders import load_scenario
from simplan.startup import apply_thread_policy

STAGES: dict[str, float] = {}
PEAK: dict[str, float] = {}


def peak_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # Linux: kB


def timed(name, fn):
    def wrapper(*args, **kwargs):
        t0 = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            STAGES[name] = STAGES.get(name, 0.0) + time.process_time() - t0
            PEAK[name] = peak_gb()

    return wrapper


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--prior", default=None)
    ap.add_argument("--candidates", type=int, default=None)
    args = ap.parse_args()
    apply_thread_policy()  # one thread per pool, as the CLI runs
    scenario = load_scenario(args.scenario)
    planner_module.make_prior = timed("prior", planner_module.make_prior)
    planner_module.check_plan = timed("check", planner_module.check_plan)
    guided.refine = timed("refine", guided.refine)
    planner_module.guided_sample = timed("sample+refine", planner_module.guided_sample)
    planner = DiffusionPlanner(prior=args.prior, candidates=args.candidates)
    t0 = time.process_time()
    plan = planner.plan(scenario, seed=args.seed)
    total = time.process_time() - t0
    info = plan.info
    print(f"{scenario.name}: N={scenario.n_robots} horizon={info['horizon']} candidates={info['candidates']}")
    for name in ("prior", "sample+refine", "refine", "check"):
        print(f"  {name:14s} {STAGES.get(name, 0.0):7.2f} s CPU   peak RSS after {PEAK.get(name, 0.0):5.2f} GB")
    print(f"  network        {info['network_seconds']:7.2f} s wall (inside sample)")
    print(f"  total          {total:7.2f} s CPU   peak RSS {peak_gb():5.2f} GB")
    print(f"  candidate violations {info['candidate_violations']}")
    print(
        f"  prior {info['prior']['spec']}; chosen {info['chosen_candidate']}; "
        f"feasible candidates {info['candidates_feasible']}/{info['candidates']}"
    )


if __name__ == "__main__":
    main()
