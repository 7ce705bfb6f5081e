"""How much could ANY per-robot timing that keeps the plan's order of passage gain over one clock?

    python scripts/bench/order_bound.py                  # the cached plans of timing_speed.py

For each plan: the per-robot timing's precedence constraints (robot j may not reach its point S_j before
robot i has reached S_i, from the plan's order of passage at shared regions), solved as a longest path
over that dependency graph: every robot's arrival at each constrained point is at least its own free
profile's arrival (alone on its path) and at least its leader's bound plus the time to cover the arc
in between at v_max; its finish at least the last bound plus the rest of its path at v_max and half a
braking ramp. An estimate, not a proof (the free profile is taken as the earliest arrival, which the
search's own profiles respect but no theorem guarantees). Compared with the best one-clock timing
(release, else team): how close is it?
"""

from __future__ import annotations

import argparse
import sys

import numpy as np


def order_bound(plan, limits) -> tuple[float, float]:
    """(longest-path estimate of the makespan, slowest robot alone on its path), seconds. Not a lower
    bound: measured above an achieved makespan on 4 of 9 plans (swap-4 diffusion seed 0: 8.20 vs 8.11 s)."""
    from simplan.timing import interaction_grid
    from simplan.timing import robots as R
    from simplan.timing.proof import swept_min_distance
    from simplan.timing.team import team_spline

    n = plan.n_robots
    fitted = team_spline(plan)
    spline = fitted[2]
    grid, gp, distance = interaction_grid(fitted, swept_min_distance(plan.positions))  # as time_plan
    paths = R.robot_paths(spline, grid, np.full(n, limits.v_max), limits.a_max, limits.j_max)
    free = [R.free_profile(p) if p.q is not None else None for p in paths]
    cons = [c for c in R.precedence(paths, gp, distance) if paths[c[0]].q is not None]
    alone = max([f.finish for f in free if f is not None] + [0.0])
    if not cons:
        return alone, alone
    fol, thr, lead, lead_s = (np.array(x) for x in zip(*cons))
    v = limits.v_max
    brake = 0.5 * (v / limits.a_max + limits.a_max / limits.j_max)  # half a rest-to-rest ramp
    own = [np.flatnonzero(fol == r) for r in range(n)]
    free_lead = np.array([free[i].reach(np.array([s]))[0] if free[i] else 0.0 for i, s in zip(lead, lead_s)])
    due = np.zeros(len(cons))
    for _ in range(len(cons) + 1):  # longest path: values only grow, the graph has no cycles
        new = free_lead.copy()
        for c, (i, s) in enumerate(zip(lead, lead_s)):
            mine = own[i][thr[own[i]] <= s + 1e-12]
            if len(mine):
                new[c] = max(new[c], float((due[mine] + (s - thr[mine]) / v).max()))
        if np.allclose(new, due):
            break
        due = np.maximum(due, new)
    lengths = np.array([p.length for p in paths])
    finish = due + (lengths[fol] - thr) / v + brake
    return max(alone, float(finish.max())), alone


def main(argv=None) -> int:
    from simplan.loaders import load_scenario
    from simplan.plan import Plan
    from simplan.timing import time_plan

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", default="runs/timing_speed/plans.npz", help="made by timing_speed.py")
    ap.add_argument("--only", default="diffusion", help="plans whose key contains one of these (commas)")
    args = ap.parse_args(argv)
    z = np.load(args.plans)
    print("| plan | one clock s (used) | order bound s | bound / clock | robot alone s |")
    print("|---|---|---|---|---|")
    for key in z.files:
        if not any(x in key for x in args.only.split(",")) or "swap-100" in key:
            continue
        sc, pl, seed, dt = key.split("|")
        plan, limits = Plan(z[key], float(dt)), load_scenario(sc).limits
        clock = time_plan(plan, limits, timing="release")
        made = float(clock.finish_times().max())
        bound, alone = order_bound(plan, limits)
        print(
            f"| {sc} {pl} {seed} | {made:.2f} ({clock.method}) | {bound:.2f} | {bound / made:.3f} | {alone:.2f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
