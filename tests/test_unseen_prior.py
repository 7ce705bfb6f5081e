"""The diffusion planner's default prior on a map no session tuned on (docs/maps.md, fifteenth session).

tests/data/unseen/gen3-rooms-40.{map,scen}: `python scripts/maps/make_grid_maps.py --seed 7700 --count 4
--agents 48` wrote it (rooms of 8 cells with a door in every wall, 40 x 40 cells); the .scen keeps the
first 32 tasks. With a per-robot expansion cap of 20 000 the prior's prioritized-astar left a robot
unrouted after every restart (16 CPU s) and the prior fell back to orca-bias's plan (1.37 x the bound
executed, against 1.10-1.12 on the same maps' block layouts)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from planners.diffusion.planner import default_prior
from planners.diffusion.priors import first_feasible_plan
from simplan.feasibility import check_plan
from simplan.loaders import load_scenario

DATA = Path(__file__).parent / "data" / "unseen"


@pytest.mark.slow
def test_default_prior_routes_32_robots_through_rooms_with_prioritized_astar():
    scenario = load_scenario(f"{DATA / 'gen3-rooms-40.map'}@{DATA / 'gen3-rooms-40.scen'}:32")
    kind, _, names = default_prior(scenario).partition(":")
    assert kind == "first-feasible"
    plan, used = first_feasible_plan(names.split("|"), scenario, seed=0)
    assert used.startswith("prioritized-astar"), used
    assert not plan.info["failed_robots"] and not plan.info["time_limit_hit"]
    assert check_plan(plan.positions, scenario, plan.dt)["feasible"]
    assert np.allclose(plan.positions[:, -1], scenario.goals, atol=0.1)
