"""The slowest robot's rest-to-rest time over its own shortest route (planner `astar`, the others ignored),
trapezoidal in v and a: a bound that counts the detour the map forces, unlike the straight-line bound.
A makespan ÷ this says how far a team is from each robot's own best (docs/maps.md, fifteenth session).

    python scripts/maps/route_bound.py SPEC [SPEC ...]
"""

from __future__ import annotations

import os
import sys

import numpy as np


def rest_to_rest_s(length: float, v: float, a: float) -> float:
    return 2 * np.sqrt(length / a) if length < v * v / a else length / v + v / a


def main() -> None:
    from simplan.loaders import load_scenario
    from simplan.registry import make_planner

    for spec in sys.argv[1:]:
        scenario = load_scenario(spec)
        positions = make_planner("astar").plan(scenario, seed=0).positions
        lengths = np.linalg.norm(np.diff(positions, axis=1), axis=-1).sum(1)
        lim = scenario.limits
        print(os.path.basename(spec), round(max(rest_to_rest_s(x, lim.v_max, lim.a_max) for x in lengths), 2), flush=True)


if __name__ == "__main__":
    main()
