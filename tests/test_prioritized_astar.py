"""Prioritised space-time A*: collision-free plans that execute contact-free, waiting or stepping aside
where the independent A* baseline collides, the reservation table, failures reported, not raised."""

import numpy as np
import pytest

from planners.astar_planner import AStarPlanner
from planners.prioritized_astar import Grid, PrioritizedAStarPlanner, ReservationTable
from simplan.errors import UserError
from simplan.feasibility import check_plan
from simplan.geometry import Box, SdfGrid
from simplan.loaders import load_scenario
from simplan.pipeline import execute_plan
from simplan.plan import min_pairwise_distance, plan_metrics
from simplan.scenario import Scenario, validate_layout


def corridor(bay: bool) -> Scenario:
    """Two robots head-on in a closed corridor 1.1 m wide (too narrow to pass: separation 0.7 m needs
    lateral room), optionally with a pocket above it at x ∈ [1, 2] where one of them can wait."""
    walls = [Box((0.0, -0.8), (8.0, 0.5)), Box((-3.75, 0.0), (0.5, 2.1)), Box((3.75, 0.0), (0.5, 2.1))]
    if bay:
        walls += [
            Box((-1.25, 0.8), (4.5, 0.5)),
            Box((2.75, 0.8), (1.5, 0.5)),
            Box((0.75, 1.5), (0.5, 1.9)),
            Box((2.25, 1.5), (0.5, 1.9)),
            Box((1.5, 2.25), (2.0, 0.5)),
        ]
    else:
        walls.append(Box((0.0, 0.8), (8.0, 0.5)))
    ends = np.array([[-2.8, 0.0], [2.8, 0.0]])
    s = Scenario("corridor", ends, ends[::-1].copy(), obstacles=tuple(walls))
    validate_layout(s)
    return s


def assert_exact_ends(plan, scenario):
    np.testing.assert_array_equal(plan.positions[:, 0], scenario.starts)
    np.testing.assert_array_equal(plan.positions[:, -1], scenario.goals)


@pytest.mark.parametrize("name", ["swap-4", "obstacle-swap-4"])
def test_plans_are_collision_free_and_execute_contact_free(name):
    scenario = load_scenario(name)
    r = scenario.robot_radius
    plan = PrioritizedAStarPlanner().plan(scenario)
    assert plan.info["planner"] == "prioritized-astar" and plan.info["failed_robots"] == []
    assert plan.dt == pytest.approx(0.2 / scenario.limits.v_max)  # one cell per step at v_max
    assert_exact_ends(plan, scenario)
    m = plan_metrics(plan, scenario)
    assert m["min_robot_distance_m"] >= 2 * r + 0.05  # smoothing keeps at least half the 0.1 m margin
    assert m["min_obstacle_clearance_m"] is None or m["min_obstacle_clearance_m"] > r
    # the raw grid plan keeps the full separation 2r + margin between waypoints, not only at them
    raw = PrioritizedAStarPlanner(smooth=1).plan(scenario)
    assert raw.info["smooth_window"] == 1
    assert min_pairwise_distance(raw.positions)[0] >= 2 * r + 0.1 - 1e-9
    ex = execute_plan(scenario, plan)["execution"]
    assert ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0
    assert all(ex["reached"])


def test_lower_priority_robot_waits_in_the_bay_where_independent_astar_collides():
    scenario = corridor(bay=True)
    r = scenario.robot_radius
    independent = AStarPlanner().plan(scenario)
    assert plan_metrics(independent, scenario)["min_robot_distance_m"] < 2 * r  # head-on: they collide
    plan = PrioritizedAStarPlanner(order="index").plan(scenario)
    assert plan.info["priority"] == [0, 1] and plan.info["failed_robots"] == []
    assert_exact_ends(plan, scenario)
    m = plan_metrics(plan, scenario)
    assert m["min_robot_distance_m"] >= 2 * r and m["min_obstacle_clearance_m"] > r
    assert plan.positions[0, :, 1].max() < 0.2  # robot 0 (higher priority) drives straight through
    assert plan.positions[1, :, 1].max() > 0.7  # robot 1 steps up into the pocket to let it pass
    assert plan.info["arrival_steps"][1] > plan.info["arrival_steps"][0]
    ex = execute_plan(scenario, plan)["execution"]
    assert ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0 and all(ex["reached"])


def test_a_blocked_robot_is_reported_not_raised():
    """Prioritised planning is incomplete: with no pocket, robot 1 can never get past robot 0."""
    scenario = corridor(bay=False)
    plan = PrioritizedAStarPlanner(order="index").plan(scenario)
    assert plan.info["failed_robots"] == [1]
    assert_exact_ends(plan, scenario)
    # the fallback waits at the start until robot 0 has arrived, then drives its independent path
    arrived = plan.info["arrival_steps"][0]
    np.testing.assert_array_equal(
        plan.positions[1, : arrived + 1], np.repeat(scenario.starts[1:], arrived + 1, 0)
    )


def group_crossing() -> Scenario:
    """A 2×2 group (1.1 m apart, as in the map benchmark's four-blocks file) crossing diagonally between
    four 4 m blocks to its mirror image: whoever is planned first drives through the front robot's start
    while the flanking robots box it in."""
    obstacles = tuple(Box((sx * 3.0, sy * 3.0), (4.0, 4.0), 0.0) for sx in (-1, 1) for sy in (-1, 1))
    starts = np.array([[-6.55 + a, -6.55 + b] for a in (0.0, 1.1) for b in (0.0, 1.1)])
    s = Scenario("group-crossing", starts, -starts, obstacles=obstacles)
    validate_layout(s)
    return s


def test_a_boxed_in_robot_is_replanned_first_and_the_crossing_passes_the_exact_check():
    scenario = group_crossing()
    once = PrioritizedAStarPlanner(restarts=0, orders=1).plan(scenario)  # the planner before restarts existed
    assert once.info["failed_robots"] == [3] and once.info["stop"] == "restarts"
    assert once.info["failure_reasons"]["3"].startswith("boxed in")
    assert not check_plan(once.positions, scenario, once.dt)["feasible"]
    plan = PrioritizedAStarPlanner(orders=1).plan(scenario)
    assert plan.info["failed_robots"] == [] and plan.info["stop"] == "solved"
    assert plan.info["attempts"] == 2 and plan.info["priority"][0] == 3  # the boxed-in robot went first
    assert check_plan(plan.positions, scenario, plan.dt)["feasible"]
    assert_exact_ends(plan, scenario)


def test_time_limit_stops_with_every_robot_listed_and_a_full_plan():
    scenario = load_scenario("swap-8")
    plan = PrioritizedAStarPlanner(time_limit=0.01, weight=1).plan(scenario)
    assert plan.info["stop"] == "time_limit" and plan.info["failed_robots"]
    assert "time_limit" in plan.info["failure_reasons"].values() and plan.info["attempts"] == 1
    assert plan.info["time_limit_hit"] and plan.info["order_stop"] == "time_limit"
    assert_exact_ends(plan, scenario)  # the unrouted robots still get their fallback to the goal
    assert PrioritizedAStarPlanner().plan(scenario).info["stop"] == "solved"


def test_weighted_search_takes_over_past_the_optimal_budget():
    scenario = load_scenario("swap-8")
    optimal = PrioritizedAStarPlanner(weight=1).plan(scenario)
    weighted = PrioritizedAStarPlanner(optimal_budget=0).plan(scenario)  # weight 2 from the start
    assert optimal.info["weighted_search_robots"] == []
    assert weighted.info["weighted_search_robots"] == list(range(8))
    assert weighted.info["expanded_total"] < optimal.info["expanded_total"]
    for plan in (optimal, weighted):
        assert plan.info["failed_robots"] == [] and check_plan(plan.positions, scenario, plan.dt)["feasible"]


def test_reservation_table_blocks_cells_and_swaps():
    grid = Grid(SdfGrid(values=np.ones((20, 30)), origin=(0.0, 0.0), resolution=0.2), np.ones((20, 30), bool))
    table = ReservationTable(grid, radius=0.7)
    path = np.stack([np.linspace(1.0, 3.0, 11), np.full(11, 1.0)], axis=1)  # row 5, cols 5 → 15
    table.reserve(path)
    assert table.vertex_blocked(0, (5, 5)) and not table.vertex_blocked(0, (5, 9))  # 0.8 m away at t=0
    assert table.vertex_blocked(4, (5, 9))  # ... but the robot is there at t=4
    assert not table.vertex_blocked(4, (5, 1)) and not table.vertex_blocked(0, (1, 5))
    assert table.vertex_blocked(500, (5, 15)) and not table.vertex_blocked(500, (5, 5))  # rests at its goal
    # a radius below one cell: a head-on swap is free at both ends and caught at the midpoint only
    small = ReservationTable(grid, radius=0.15)
    small.reserve(path)
    assert not small.vertex_blocked(0, (5, 6)) and not small.vertex_blocked(1, (5, 5))
    assert small.move_blocked(0, (5, 6), (5, 5))
    assert not small.move_blocked(0, (6, 6), (6, 5))  # one row over: 0.2 m apart throughout


def test_deterministic():
    scenario = load_scenario("obstacle-swap-6")
    a, b = PrioritizedAStarPlanner().plan(scenario), PrioritizedAStarPlanner().plan(scenario, seed=5)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert a.info["priority"] == b.info["priority"]


def test_distance_order_plans_longest_first():
    scenario = Scenario("two", np.array([[0.0, 0.0], [0.0, 2.0]]), np.array([[1.5, 0.0], [4.0, 2.0]]))
    assert PrioritizedAStarPlanner().plan(scenario).info["priority"] == [1, 0]
    assert PrioritizedAStarPlanner(order="index").plan(scenario).info["priority"] == [0, 1]


@pytest.mark.parametrize(
    "options",
    [
        {"order": "random"},
        {"resolution": 0},
        {"resolution": "fine"},
        {"margin": -0.1},
        {"max_steps": 2.5},
        {"max_expansions": 0},
        {"smooth": 0},
        {"time_limit": 0},
        {"restarts": -1},
        {"weight": 0.5},
        {"optimal_budget": 1.5},
        {"order_budget": -1},
        {"order_budget": 2.5},
        {"order_budget": "lots"},
        {"prior": "uniform"},
        {"horizon": 60},
    ],
)
def test_bad_options_are_user_errors(options):
    with pytest.raises(UserError):
        PrioritizedAStarPlanner(**options)


def test_options_may_be_strings():
    p = PrioritizedAStarPlanner(order="INDEX", resolution="0.25", max_steps="200", steps=None)
    assert (p.order, p.resolution, p.max_steps) == ("index", 0.25, 200)


def test_the_order_search_keeps_the_fastest_timed_plan_and_lists_runners_up_that_replan_the_same():
    """Six large robots through one door both ways: the priority order sets the queue (docs/makespan.md,
    tenth session). The kept plan times no slower than the distance order's (which stays listed), and
    each listed runner-up is what planning with its priority gives."""
    from simplan.timing import time_plan

    scenario = load_scenario("scripts/maps/scenarios/b-door-2.0-6-r06.yaml")
    first = PrioritizedAStarPlanner(orders=1).plan(scenario)
    best = PrioritizedAStarPlanner().plan(scenario, seed=0)
    assert best.info["priority_orders_tried"] == 16 and first.info["priority_orders_tried"] == 1
    assert best.info["failed_robots"] == [] and check_plan(best.positions, scenario, best.dt)["feasible"]
    kept = time_plan(best, scenario.limits, timing="robots").finish_times().max()
    assert np.isclose(kept, best.info["timed_makespan_s"])
    runners = best.info["runners_up"]
    assert 1 <= len(runners) <= 5  # at most RUNNERS_UP by rank, and the first order whatever its rank
    timed = [r["timed_makespan_s"] for r in runners]
    assert timed == sorted(timed) and kept <= timed[0]
    listed_first = [r for r in runners if r["first_order"]]
    assert [r["priority"] for r in listed_first] == [first.info["priority"]] == [[4, 5, 3, 2, 0, 1]]
    assert np.isclose(listed_first[0]["timed_makespan_s"], time_plan(first, scenario.limits, timing="robots").finish_times().max())
    assert kept < listed_first[0]["timed_makespan_s"]  # 22.3 s against the distance order's 24.1 s
    again = PrioritizedAStarPlanner(order="-".join(map(str, runners[1]["priority"]))).plan(scenario)
    assert again.info["grid_makespan_s"] == runners[1]["grid_makespan_s"]
    assert sum(again.info["arrival_steps"]) == runners[1]["arrival_steps_sum"]
    twice = [PrioritizedAStarPlanner(orders=3).plan(scenario, seed=5).info["priority"] for _ in range(2)]
    assert twice[0] == twice[1]  # the extra orders are drawn from the seed


def test_a_priority_order_reads_from_the_bench_option_syntax(tmp_path):
    from simplan import cli

    out = tmp_path / "bench"
    spec = "prioritized-astar:order=2-0-1-3"
    assert cli.main(["bench", "--scenarios", "scripts/maps/scenarios/b-door-1.2-4.yaml", "--planners", spec,
                     "--seeds", "0", "--out", str(out)]) == 0
    import json
    cell = json.loads(next((out / "cells").glob("*.json")).read_text())
    assert cell["success"] and cell["plan"]["planner_info"]["priority"] == [2, 0, 1, 3]
    assert PrioritizedAStarPlanner(order="2, 0 ,1,3").order == (2, 0, 1, 3) == PrioritizedAStarPlanner(order="2/0/1/3").order


@pytest.mark.parametrize("order", ["0,1,2", "0,0,1,2,3,4", "x,y", "", [0, 1, 2, 3, 4, 6]])
def test_a_bad_priority_order_is_one_line(order):
    scenario = load_scenario("scripts/maps/scenarios/b-door-2.0-6-r06.yaml")
    with pytest.raises(UserError, match="option 'order' must"):
        PrioritizedAStarPlanner(order=order).plan(scenario)


def test_the_extra_orders_stop_where_their_expansion_budget_runs_out_and_the_clock_does_not_count(monkeypatch):
    """Which priority orders are tried is counted in search expansions, not CPU time: an order is tried
    when all its attempts fit in what the extra orders' budget has left, and the plan is then the one that
    trying only those orders gives; a clock running ten times faster gives the same plan, bit for bit."""
    import time

    scenario = load_scenario("scripts/maps/scenarios/b-bottleneck-1.2-6.yaml")
    full = PrioritizedAStarPlanner().plan(scenario, seed=1)
    info = full.info
    spent = info["order_expansions"]
    assert info["order_stop"] == "orders" and info["priority_orders_tried"] == len(spent) == 16
    assert info["order_budget"] == 4_000_000 and not info["time_limit_hit"]
    assert sum(spent) == info["expanded_all_attempts"]
    budget = sum(spent[1:6]) + spent[6] // 2  # five extra orders fit, the sixth does not
    cut = PrioritizedAStarPlanner(order_budget=budget).plan(scenario, seed=1)
    assert cut.info["order_stop"] == "order_budget" and cut.info["priority_orders_tried"] == 6
    assert cut.info["order_expansions"][:6] == spent[:6]
    assert cut.info["order_expansions"][6] == budget - sum(spent[1:6]) + 1  # stopped one node past it
    six = PrioritizedAStarPlanner(orders=6).plan(scenario, seed=1)  # no permutation repeats the first here
    assert six.info["order_stop"] == "orders"
    np.testing.assert_array_equal(cut.positions, six.positions)
    assert cut.info["runners_up"] == six.info["runners_up"]
    one = PrioritizedAStarPlanner(order_budget=0).plan(scenario, seed=1)
    assert one.info["priority_orders_tried"] == 1 and one.info["order_stop"] == "order_budget"
    assert PrioritizedAStarPlanner(orders=1).plan(scenario).info["order_budget"] is None

    real = time.process_time
    t0 = real()
    monkeypatch.setattr(time, "process_time", lambda: t0 + 10 * (real() - t0))
    slow = PrioritizedAStarPlanner().plan(scenario, seed=1)
    assert not slow.info["time_limit_hit"] and slow.info["order_expansions"] == spent
    np.testing.assert_array_equal(slow.positions, full.positions)


def test_more_orders_are_drawn_while_every_order_leaves_a_robot_unrouted(tmp_path):
    """An unseen map (scripts/maps/make_unseen_families.py: 4 robots crossing a plus of 1.4 m roads),
    seed 1: in all 15 orders of the first 16 draws robot 3 is boxed in, so the default goes on drawing new
    orders (up to ORDERS_IF_FAILING) until one routes everyone; orders=16 keeps the old plan and its
    unrouted robot. Plans whose first 16 orders route everyone are untouched (no map benchmark cell has an
    unrouted robot)."""
    import yaml

    from planners.prioritized_astar import planner as pa
    from scripts.maps.make_map_bench import scene
    from scripts.maps.make_unseen_families import plus

    path = tmp_path / "plus.yaml"
    path.write_text(yaml.safe_dump(scene("plus", *plus(4, 1.4, 701))))
    scenario = load_scenario(path)
    old = PrioritizedAStarPlanner(orders=pa.ORDERS).plan(scenario, seed=1)
    assert old.info["failed_robots"] == [3] and old.info["priority_orders_tried"] <= pa.ORDERS
    new = PrioritizedAStarPlanner().plan(scenario, seed=1)
    assert new.info["failed_robots"] == [] and new.info["priority_orders_tried"] > pa.ORDERS
    assert check_plan(new.positions, scenario, new.dt)["feasible"]
