"""How much of a map's makespan / lower bound is the walls' detour (issue #15's map target).

The lower bound of bench_makespan.py is the slowest robot alone on its STRAIGHT start–goal line. On maps
the walls force detours; this prints, per scenario file, that bound next to the same bound over each
robot's single-robot `astar` path (grid A* + the training data's smoothing, same clearance; an estimate,
not a proof: a grid path is a few % longer than the true shortest one), and their ratio. A plan's
makespan / straight bound divided by that ratio is its makespan against the detour estimate.

    python scripts/bench/detour_bound.py scripts/maps/scenarios/a-field-dense-8.yaml ...
"""

from __future__ import annotations

import argparse

import numpy as np

from simplan.api import make_plan
from simplan.loaders import load_scenario
from simplan.timing.proof import lower_bound_s, rest_to_rest_s


def detour_bounds(scenario) -> tuple[float, float, float]:
    """(straight bound s, A*-path bound s, longest A* path / its straight distance)."""
    lim = scenario.limits
    plan = make_plan(scenario, "astar", seed=0)
    length = np.linalg.norm(np.diff(plan.positions, axis=1), axis=-1).sum(1)
    straight = np.linalg.norm(scenario.goals - scenario.starts, axis=1)
    bound = lower_bound_s(scenario.starts, scenario.goals, lim.v_max, lim.a_max, lim.j_max)
    detour = max(rest_to_rest_s(float(x), lim.v_max, lim.a_max, lim.j_max) for x in length)
    return bound, detour, float((length / np.maximum(straight, 1e-9)).max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="+")
    args = ap.parse_args()
    print("| scenario | straight bound s | A* detour bound s | detour / straight bound | longest path / straight |")
    print("|---|---|---|---|---|")
    for spec in args.scenarios:
        b, d, r = detour_bounds(load_scenario(spec))
        print(f"| {spec.rsplit('/', 1)[-1].removesuffix('.yaml')} | {b:.2f} | {d:.2f} | {d / b:.3f} | {r:.3f} |")


if __name__ == "__main__":
    main()
