"""The time polish (planners/diffusion/time_polish.py): a feasible, slowly timed plan re-solved on a shorter
clock passes the exact check and times faster; what it tried is recorded; it never hands on worse."""

from dataclasses import replace

import numpy as np
import torch

from planners.diffusion.costs import collision_costs, energy_cost, sdf_costs
from planners.diffusion.time_polish import PolishConfig, _Solve, dynamics_excess, polish_plan
from simplan.feasibility import check_plan
from simplan.geometry import Box
from simplan.plan import Plan
from simplan.scenario import Scenario
from simplan.timing import time_plan

# two robots swapping along x, passing 2 m apart on a sine bulge, with a jerky pace: fast in the middle
S = Scenario("t", np.array([[-3.0, 0.0], [3.0, 0.0]]), np.array([[3.0, 0.0], [-3.0, 0.0]]), 0.3, ())
T = 41
PACE = np.linspace(0, 1, T) ** 2 * (3 - 2 * np.linspace(0, 1, T))  # smoothstep: slow ends, 1.5× in the middle
LINE = PACE[None, :, None] * (S.goals - S.starts)[:, None] + S.starts[:, None]
BULGE = np.sin(np.pi * PACE)[None, :] * np.array([[1.0], [-1.0]])
APART = LINE + np.stack([np.zeros_like(BULGE), BULGE], -1)


def test_dynamics_excess_measures_each_finite_difference_against_its_cap():
    x = np.linspace(0, 4.0, 11)[None, :, None] * np.array([0.6, 0.8])  # 0.4 m per 0.2 s
    total, _, worst = dynamics_excess(x, 0.2, (1.0, 1.0, 1.0))
    assert np.allclose(worst, [2.0, 0.0, 0.0], atol=1e-5)  # 2 m/s against a cap of 1; no acceleration
    assert np.isclose(total, 10 * (2.0 - 1.0) ** 2, atol=1e-4)  # ten steps, each 1 over
    assert dynamics_excess(x, 0.2, (2.5, 1.0, 1.0))[0] == 0.0


def test_the_polish_cost_gradient_matches_finite_differences_and_the_planning_costs():
    # three robots crowding a box, on a clock too fast for them: every term active
    scene = replace(S, starts=np.array([[-3.0, 0.0], [3.0, 0.0], [0.0, -3.0]]),
                    goals=np.array([[3.0, 0.0], [-3.0, 0.0], [0.0, 3.0]]), obstacles=(Box((0.0, 1.5), (0.4, 0.3)),))
    rng = np.random.default_rng(0)
    x = np.linspace(scene.starts, scene.goals, 12).transpose(1, 0, 2) + 0.1 * rng.standard_normal((3, 12, 2))
    solve = _Solve(scene, PolishConfig())
    value, grad = solve.value_and_grad(x, 0.1)
    h, numeric = 1e-6, np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[idx] = h
        numeric[idx] = (solve.value_and_grad(x + e, 0.1)[0] - solve.value_and_grad(x - e, 0.1)[0]) / (2 * h)
    assert np.allclose(grad, numeric, rtol=1e-5, atol=1e-3 * np.abs(numeric).max())
    # the hinge terms are the refine's own (planners.diffusion.costs), weighted; among obstacles the
    # robot pairs are also held at segment midpoints
    t = torch.as_tensor(x)
    c = solve.config
    col = collision_costs(t[None], solve.robot_d)
    mid = collision_costs(0.5 * (t[None, :, 1:] + t[None, :, :-1]), solve.robot_d)  # among obstacles
    col = [col[k] + mid[k] for k in range(2)]
    sdf = sdf_costs(t, scene.obstacle_field, solve.obstacle_d)
    expected = float(energy_cost(t) + c.comfort_weight * (col[0] + sdf[0]) + c.hard_weight * (col[1] + sdf[1]))
    expected += c.dynamics_weight * dynamics_excess(x, 0.1, solve.caps)[0]
    assert np.isclose(value, expected, rtol=1e-9)


def test_a_slow_feasible_plan_is_polished_to_a_shorter_proven_timing():
    plan = Plan(APART, dt=0.25, info={"planner": "test"})  # 10 s for 6 m: slow and unevenly paced
    before = time_plan(plan, S.limits, timing="team")
    polished, info = polish_plan(plan, S)
    assert info["accepted"] and info["tried"] and polished is not plan
    assert check_plan(polished.positions, S, polished.dt)["feasible"]
    after = time_plan(polished, S.limits, timing="team")
    assert after.info["proof"]["ok"]
    assert after.finish_times().max() < before.finish_times().max() - 0.5
    assert np.isclose(after.finish_times().max(), info["makespan_after_s"])
    # start and goal held, same waypoint count, the plan's own facts kept
    assert np.array_equal(polished.positions[:, [0, -1]], plan.positions[:, [0, -1]])
    assert polished.horizon == plan.horizon and polished.info["planner"] == "test"
    assert info["clock_over_bound"] == min(t["clock_over_bound"] for t in info["tried"] if t["feasible"])


def test_the_plan_is_kept_when_no_clock_beats_it():
    plan = Plan(APART, dt=0.25)
    # a floor above where the search would start: nothing is tried, the plan comes back as it was
    same, info = polish_plan(plan, S, replace(PolishConfig(), floor=5.0))
    assert same is plan and not info["accepted"] and info["reason"].startswith("no polished plan")
    same, info = polish_plan(plan, S, replace(PolishConfig(), max_robots=1))
    assert same is plan and info["reason"].startswith("skipped")


def test_keep_clearance_holds_the_plans_own_minimum_distance():
    from simplan.timing.proof import swept_min_distance

    plan = Plan(APART, dt=0.25)  # the pair passes 2 m apart; the comfort distance is 2r + 0.5 = 1.1 m
    loose = replace(PolishConfig(), comfort_weight=0.0)  # only the check's distance holds them apart
    free, _ = polish_plan(plan, S, loose)
    kept, info = polish_plan(plan, S, replace(loose, keep_clearance=True))
    assert info["accepted"] and check_plan(kept.positions, S, kept.dt)["feasible"]
    assert swept_min_distance(kept.positions) >= 1.1 - 0.05
    # without the switch the polish buys time with clearance
    assert swept_min_distance(free.positions) < 1.1 - 0.05
