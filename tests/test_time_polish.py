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


def test_the_clock_search_bisects_between_the_lowest_feasible_and_the_highest_failed_clock():
    from planners.diffusion.planner import DiffusionPlanner
    from simplan.loaders import load_scenario

    swap = load_scenario("swap-4")
    plan = DiffusionPlanner(polish=0, candidates=1).plan(swap, seed=0)  # mixed passing sides: 1.31 x bound
    config = replace(PolishConfig(), start=1.05, max_stages=8)  # start near where its clocks begin to fail
    polished, info = polish_plan(plan, swap, config)
    tried = info["tried"]
    assert info["accepted"] and any(not t["feasible"] for t in tried)
    hi, lo = None, None
    for t in tried:  # every clock after a failure lies between the lowest feasible and the highest failed
        c = t["clock_over_bound"]
        if hi is not None and lo is not None:
            assert lo <= c < hi
        if t["feasible"]:
            hi = c if hi is None else min(hi, c)
        else:
            lo = c if lo is None else max(lo, c)
    # it stops on the resolution or on the stage budget, and keeps the lowest feasible clock's plan
    assert hi - lo <= config.resolution + 1e-6 or len(tried) == config.max_stages
    assert any(round(t["clock_over_bound"] / config.step, 6) % 1 for t in tried)  # a midpoint, off the steps
    assert info["clock_over_bound"] == hi and check_plan(polished.positions, swap, polished.dt)["feasible"]


def test_with_the_polish_the_fastest_team_timed_candidate_is_chosen_not_the_shortest():
    from planners.diffusion.choose import choose as _choose
    from planners.diffusion.time_polish import team_makespan_s

    # the same pair, passing 2 m apart on a smoothstep pace (slow ends, 1.5x in the middle), and passing
    # 2.2 m apart (longer paths) at an even pace: the second times faster
    even = np.linspace(0, 1, T)
    wider = even[None, :, None] * (S.goals - S.starts)[:, None] + S.starts[:, None]
    wider[..., 1] += 1.1 * np.sin(np.pi * even)[None, :] * np.array([[1.0], [-1.0]])
    teams = np.stack([APART, wider])
    fast = [team_makespan_s(Plan(team, 0.2), S.limits) for team in teams]
    assert fast[1] < fast[0] - 0.2  # 8.65 s against 8.99 s
    assert _choose(teams, None, None, S, 0.2).label == "refined 0"  # shortest longest path
    ranked = _choose(teams, None, None, S, 0.2, rank=lambda team: team_makespan_s(Plan(team, 0.2), S.limits))
    assert ranked.label == "refined 1" and ranked.feasible


def test_the_default_planner_samples_candidates_in_free_space_and_its_plan_executes_contact_free():
    from planners.diffusion.planner import POLISH_CANDIDATES, DiffusionPlanner
    from simplan.loaders import load_scenario
    from simplan.sim import execute

    swap = load_scenario("swap-6")
    plan = DiffusionPlanner().plan(swap, seed=0)
    assert plan.info["candidates"] == POLISH_CANDIDATES and plan.info["time_polish"]["accepted"]
    assert DiffusionPlanner(candidates=1).plan(swap, seed=0).info["candidates"] == 1  # the old cost, on request
    assert DiffusionPlanner(polish=0).plan(swap, seed=0).info["candidates"] == 1
    ref = time_plan(plan, swap.limits, timing="robots")
    result = execute(swap, ref).to_dict()
    assert result["robot_robot_contacts"] == 0 and result["robot_obstacle_contacts"] == 0
    assert all(result["reached"]) and len(result["reached"]) == swap.n_robots


def test_large_teams_sum_the_pair_hinges_over_the_blocks_that_meet_with_the_dense_value_and_gradient():
    from planners.diffusion.time_polish import pair_hinges, pair_hinges_blocks
    from simplan.loaders import load_scenario
    from simplan.registry import make_planner

    # a real crossing: orca-bias's plan of 36 robots through the four blocks, every 4th step (157 steps,
    # not a multiple of the block length), crowded enough that both hinges are active
    crowd = load_scenario("scripts/maps/scenarios/e-blocks-36.yaml")
    plan = make_planner("orca-bias").plan(crowd, seed=0)
    x = plan.positions[:, ::4]
    solve = _Solve(crowd, PolishConfig())
    weights = (solve.config.comfort_weight, solve.config.hard_weight)
    dense_value, dense_grad = pair_hinges(x, solve.robot_d, weights)
    assert dense_value > 0 and np.abs(dense_grad).max() > 0
    for window in (1, 5, 16, x.shape[1] + 3):
        value, grad = pair_hinges_blocks(x, solve.robot_d, weights, window)
        assert np.isclose(value, dense_value, rtol=1e-12) and np.allclose(grad, dense_grad, rtol=0, atol=1e-9)
    # the whole polish cost (robots also at the midpoints among obstacles): blocks above crowd_above
    # robots, the dense sum at or below it (plans of teams up to 24 robots bitwise as before)
    sparse = _Solve(crowd, replace(PolishConfig(), crowd_above=35))
    dense = _Solve(crowd, replace(PolishConfig(), crowd_above=36))
    (v1, g1), (v2, g2) = sparse.value_and_grad(x, 0.4), dense.value_and_grad(x, 0.4)
    assert np.isclose(v1, v2, rtol=1e-12) and np.allclose(g1, g2, rtol=0, atol=1e-9)
    few = x[:24]
    kept, reference = solve.pairs(few, weights), pair_hinges(few, solve.robot_d, weights)
    assert kept[0] == reference[0] and np.array_equal(kept[1], reference[1])
    # robots apart: nothing meets, value and gradient exactly 0
    apart = np.stack([x[0], x[0] + 50.0])
    assert pair_hinges_blocks(apart, solve.robot_d, weights, 16)[0] == 0.0


def test_the_polish_gate_is_a_planner_option():
    import pytest

    from planners.diffusion.planner import POLISH_ROBOTS, DiffusionPlanner
    from simplan.errors import UserError

    assert DiffusionPlanner().polish_config.max_robots == POLISH_ROBOTS
    assert DiffusionPlanner(polish_robots="100").polish_config.max_robots == 100
    for bad in ("x", "0", "2.5"):
        with pytest.raises(UserError, match="polish_robots"):
            DiffusionPlanner(polish_robots=bad)
