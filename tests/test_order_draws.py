"""The diffusion planner among obstacles draws candidates around prioritized-astar's plan and its next-best
priority orders (priors.runner_up_priors), polishes every draw's pick and keeps the fastest."""

import numpy as np

from planners.diffusion.priors import make_prior, runner_up_priors
from simplan.feasibility import check_plan
from simplan.loaders import load_scenario
from simplan.timing import time_plan

DOOR = "scripts/maps/scenarios/b-door-2.0-6-r06.yaml"  # six large robots through one door, both ways


def test_runner_up_priors_replan_the_listed_orders_and_only_for_prioritized_astar():
    door = load_scenario(DOOR)
    prior = make_prior("first-feasible:prioritized-astar@orders=4", door, 60, seed=0, long_horizon=True)
    listed = prior.plan.info["runners_up"]
    priors = runner_up_priors(prior, door, 60, 0, 2)
    assert len(priors) == 2
    for runner, p in zip(listed, priors):
        assert p.plan.info["priority"] == runner["priority"] and p.spec.startswith("planner:")
        assert p.plan.info["grid_makespan_s"] == runner["grid_makespan_s"]
        assert p.trajectory.shape == (6, p.mask.shape[1], 2) and p.mask.all()
        assert np.allclose(p.trajectory[:, 0], door.starts, atol=1e-9)
    assert runner_up_priors(make_prior("planner:orca-bias", door, 60), door, 60, 0, 2) == []
    assert runner_up_priors(None, door, 60, 0, 2) == [] and runner_up_priors(prior, door, 60, 0, 0) == []


def test_the_fastest_polished_draw_is_kept():
    from planners.diffusion.planner import ORDER_DRAWS, DiffusionPlanner

    door = load_scenario(DOOR)
    plan = DiffusionPlanner().plan(door, seed=0)
    draws = plan.info["draws"]
    assert len(draws) == ORDER_DRAWS and all(d["feasible"] for d in draws)
    polished = [d["polished_makespan_s"] for d in draws]
    timed = [d["timed_makespan_s"] for d in draws]
    chosen = int(np.argmin(timed))  # by the executor's default timing
    assert plan.info["prior"]["spec"] == draws[chosen]["prior"]
    assert plan.info["time_polish"]["accepted"] and plan.info["time_polish"]["makespan_after_s"] == polished[chosen]
    assert check_plan(plan.positions, door, plan.dt)["feasible"]
    assert all(p <= d["makespan_s"] for p, d in zip(polished, draws))  # the polish never lengthens a draw
    ref = time_plan(plan, door.limits, timing="robots")
    assert ref.info["proof"]["ok"] and np.isclose(ref.finish_times().max(), min(timed))
    assert min(timed) / ref.info["lower_bound_s"] <= 1.5  # the distance order's draw alone: 1.66
    assert any(d["prior"].endswith("(order 4,5,3,2,0,1)") for d in draws)  # the first order is among them
