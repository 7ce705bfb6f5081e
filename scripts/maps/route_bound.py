"""The slowest robot's rest-to-rest time over its own shortest route (planner `astar`, the others ignored),
at the scenario's limits (timing.proof.rest_to_rest_s, what the straight-line bound uses): a bound that
counts the detour the map forces, unlike the straight-line bound.
A makespan ÷ this says how far a team is from each robot's own best (docs/maps.md, fifteenth session).

    python scripts/maps/route_bound.py SPEC [SPEC ...]
"""

from __future__ import annotations

import os
import sys

import numpy as np


def main() -> None:
    from simplan.loaders import load_scenario
    from simplan.registry import make_planner
    from simplan.timing.proof import rest_to_rest_s

    for spec in sys.argv[1:]:
        scenario = load_scenario(spec)
        positions = make_planner("astar").plan(scenario, seed=0).positions
        lengths = np.linalg.norm(np.diff(positions, axis=1), axis=-1).sum(1)
        lim = scenario.limits
        print(os.path.basename(spec), round(max(rest_to_rest_s(float(x), lim.v_max, lim.a_max, lim.j_max) for x in lengths), 2), flush=True)


if __name__ == "__main__":
    main()
