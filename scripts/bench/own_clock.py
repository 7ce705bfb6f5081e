"""Which plans can be executed on their own clock (the planned timing, issue #15), and what it costs.

    python scripts/bench/own_clock.py                      # timing_speed.py's cached plans
    python scripts/bench/own_clock.py --plans runs/timing_speed/plans.npz --rounds 3

For every cached plan (`scripts/bench/timing_speed.py` makes the cache: diffusion swaps, orca-bias,
prioritized-astar, straight): the own-clock limit ratios of the rest-to-rest fit (speed, acceleration,
jerk against the limits, before any refusal), whether `--timing planned` is proven, the default
chain's choice and makespan / bound, and the CPU milliseconds of the planned candidate (best of
--rounds) against the whole default chain's (one call). Machine shared: read the ratios.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402


def main(argv=None) -> int:
    from simplan.loaders import load_scenario
    from simplan.plan import Plan
    from simplan.smoothing import fit_spline
    from simplan.timing import time_plan
    from simplan.timing.planned import time_planned
    from simplan.timing.proof import limit_ratios
    from simplan.timing.reference import Reference
    from simplan.timing.team import team_spline

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", default="runs/timing_speed/plans.npz")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    plans = np.load(args.plans)
    print(
        "| plan | own clock v / a / j ratio | planned proven | default uses | default / bound | planned ms | default ms |"
    )
    print("|---|---|---|---|---|---|---|")
    for key in plans.files:
        scenario, planner, seed, dt = key.split("|")
        if scenario == "swap-100":
            continue
        lim = load_scenario(scenario).limits
        plan = Plan(plans[key], float(dt))
        fitted = team_spline(plan)
        # the own-clock ratios of the very fit time_planned uses, measured without refusing
        spline = fit_spline(fitted[0], fitted[1], 0.015, rest_ends=True)
        t = np.arange(0.0, plan.seconds, 0.01)
        n = plan.n_robots

        def at(order, t=t, spline=spline, n=n):
            d = spline.derivative(order)(t) if order else spline(t)
            return d.reshape(len(t), n, 2).transpose(1, 0, 2)

        raw = Reference(t, at(0), at(1), at(2), 0.01, 1.0, float(t[-1]), 0.0)
        ratios = limit_ratios(raw, lim.v_max, lim.a_max, lim.j_max)
        cpu = []
        for _ in range(args.rounds):
            c0 = time.process_time()
            time_planned(plan, fitted, lim.v_max, lim.a_max, lim.j_max)
            cpu.append(time.process_time() - c0)
        c0 = time.process_time()
        default = time_plan(plan, lim, timing="robots")
        chain = time.process_time() - c0
        proven = time_plan(plan, lim, timing="planned").method == "planned"
        print(
            f"| {scenario} {planner} {seed} | {' / '.join(f'{x:.2f}' for x in ratios.values())} | "
            f"{'yes' if proven else 'no'} | {default.method} | {default.info['makespan_over_lower_bound']:.3f} | "
            f"{1e3 * min(cpu):.1f} | {1e3 * chain:.0f} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
