"""The diffusion planner's second prior (planner.py, priors.shorter_route_prior): when it picks its own prior
and polishes, candidates are also drawn around another planner's whole plan, and the polish's ranking (the
candidates' team timing) picks among both draws."""

import numpy as np
import pytest

from planners.diffusion.priors import longest_path_m, shorter_route_prior
from simplan.feasibility import check_plan
from simplan.plan import Plan
from simplan.prior import Prior
from simplan.scenario import Scenario

# two robots side by side, 3 m apart, each driving 6 m along x: their straight lines never meet
S = Scenario("t", np.array([[-3.0, -1.5], [-3.0, 1.5]]), np.array([[3.0, -1.5], [3.0, 1.5]]), 0.3, ())
T = 41
S_LINE = np.linspace(0, 1, T)[None, :, None] * (S.goals - S.starts)[:, None] + S.starts[:, None]


def prior_with(positions):
    plan = Plan(positions=positions, dt=0.2, info={})
    return Prior(trajectory=positions, mask=np.ones(positions.shape[:2], bool), spec="test", seconds=8.0, plan=plan)


def test_another_plan_is_taken_only_when_its_route_is_shorter_by_the_ratio_and_it_passes():
    detour = S_LINE.copy()
    detour[:, :, 1] += 2.0 * np.sin(np.linspace(0, np.pi, T))[None, :] * np.array([[-1.0], [1.0]])  # outwards
    assert longest_path_m(detour) > 7.0 and np.isclose(longest_path_m(S_LINE), 6.0)
    other, record = shorter_route_prior("planner:straight", S, 60, 0, prior_with(detour), 0.9)
    assert other is not None and other.spec == "planner:straight" and other.plan is not None
    assert np.isclose(record["other_longest_m"], 6.0) and record["prior_longest_m"] > 7.0
    # nor when it has more waypoints than the cap (its sampling cost)
    capped, record = shorter_route_prior("planner:straight", S, 60, 0, prior_with(detour), 0.9, 59)
    assert capped is None and record["waypoints"] == 60
    # the same route as the default prior's is not 10 % shorter
    same, record = shorter_route_prior("planner:straight", S, 60, 0, prior_with(S_LINE), 0.9)
    assert same is None and np.isclose(record["prior_longest_m"], 6.0)
    # a prior without a plan (the straight line of free space) has no route to compare: any passing plan
    assert shorter_route_prior("planner:straight", S, 60, 0, None, 0.9)[0] is not None
    # a plan that drives two robots through each other is never taken
    swap = Scenario("s", np.array([[-3.0, 0.0], [3.0, 0.0]]), np.array([[3.0, 0.0], [-3.0, 0.0]]), 0.3, ())
    colliding, record = shorter_route_prior("planner:straight", swap, 60, 0, None, 0.9)
    assert colliding is None and record["other_longest_m"] is None


def test_the_default_planner_ranks_candidates_from_both_priors_in_free_space():
    from planners.diffusion.planner import OTHER_PRIOR_FREE, DiffusionPlanner
    from simplan.loaders import load_scenario
    from simplan.sim import execute
    from simplan.timing import time_plan

    swap = load_scenario("swap-4")
    plan = DiffusionPlanner().plan(swap, seed=4)  # seed 4: no roundabout among the straight line's candidates
    other = plan.info["other_prior"]
    assert other["spec"] == OTHER_PRIOR_FREE and other["sampled"] and len(other["makespans_s"]) == 2
    # the pick is the draw whose chosen candidate team-times faster, and the polish only shortens it
    assert other["chosen"] == (other["makespans_s"][1] < other["makespans_s"][0])
    assert plan.info["prior"]["spec"] == (OTHER_PRIOR_FREE if other["chosen"] else "uniform-sparse:30")
    polish = plan.info["time_polish"]
    assert np.isclose(polish["makespan_before_s"], min(other["makespans_s"]))
    assert check_plan(plan.positions, swap, plan.dt)["feasible"]
    ex = execute(swap, time_plan(plan, swap.limits)).to_dict()
    assert ex["robot_robot_contacts"] == 0 and all(ex["reached"])
    # a prior asked for by name is the only one drawn (Table I's Uniform-Sparse cells keep their method)
    assert "other_prior" not in DiffusionPlanner(prior="uniform-sparse:30").plan(swap, seed=4).info


@pytest.mark.slow
def test_among_obstacles_the_shorter_route_of_orca_is_drawn_and_chosen_on_a_dense_field():
    from planners.diffusion.planner import OTHER_PRIOR_OBSTACLES, DiffusionPlanner
    from simplan.loaders import load_scenario

    field = load_scenario("scripts/maps/scenarios/a-field-dense-8.yaml")
    plan = DiffusionPlanner().plan(field, seed=0)
    other = plan.info["other_prior"]
    # prioritized-astar's plan sends one robot 14.4 m round, orca's longest path is 9.7 m
    assert other["spec"] == OTHER_PRIOR_OBSTACLES and other["other_longest_m"] < 0.9 * other["prior_longest_m"]
    assert other["sampled"] and other["chosen"] and check_plan(plan.positions, field, plan.dt)["feasible"]
