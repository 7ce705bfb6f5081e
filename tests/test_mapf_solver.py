"""pymapf (a registry MAPF solver, extra simplan[mapf]) behind the planner entry point, on real maps."""

from __future__ import annotations

from pathlib import Path

import pytest

from simplan.errors import UserError
from simplan.formats.gridworld import load_map_scenario
from simplan.formats.solution import grid_conflicts
from simplan.pipeline import execute_plan
from simplan.registry import make_planner

DATA = Path(__file__).parent / "data" / "movingai"


@pytest.mark.parametrize("name, algorithm", [("room-32-32-4", "lacam"), ("warehouse-10-20-10-2-1", "pibt")])
def test_pymapf_solutions_are_sound_on_real_maps(name, algorithm):
    s = load_map_scenario(DATA / f"{name}.map", DATA / f"{name}-random-1.scen", 16)
    plan = make_planner("pymapf", algorithm=algorithm).plan(s)  # starts, goals, moves checked inside
    c = grid_conflicts(plan.arrays["grid_cells"])
    assert c["vertex"] == 0 and c["swap"] == 0
    assert plan.info["planner"] == f"pymapf:{algorithm}" and plan.dt == 1.0


def test_pymapf_plan_executes_in_physics():
    s = load_map_scenario(DATA / "empty-16-16.map", DATA / "empty-16-16-random-1.scen", 4)
    plan = make_planner("pymapf").plan(s)
    ex = execute_plan(s, plan, timing="team")["execution"]  # one clock: robots keep the grid's relative timing
    assert all(ex["reached"]) and ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0
    assert ex["grid_departure"]["max_lag_difference_s"] < 0.25
    own = execute_plan(s, plan)["execution"]  # default per-robot timing: own pace, still no contact
    assert all(own["reached"]) and own["robot_robot_contacts"] == 0 and own["robot_obstacle_contacts"] == 0


def test_pymapf_options_are_checked():
    with pytest.raises(UserError, match="algorithm must be one of"):
        make_planner("pymapf", algorithm="astar")
    with pytest.raises(UserError, match="needs a grid map scenario|not a grid map scenario"):
        from simplan.scenario import builtin

        make_planner("pymapf").plan(builtin("swap-2"))
