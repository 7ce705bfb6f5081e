"""The online timing (`--timing online`): forward simulation in the plan's order of passage, on real plans."""

import numpy as np
import pytest

import simplan.timing as timing
from simplan import pipeline
from simplan.loaders import load_scenario
from simplan.timing import brake, interaction_grid, online, team_spline, time_plan
from simplan.timing.meetings import close_pairs
from simplan.timing.paths import robot_paths
from simplan.timing.proof import swept_min_distance
from simplan.timing.robots import Unresolved


@pytest.fixture(scope="module")
def swap8():
    scenario = load_scenario("swap-8")
    plan, _ = pipeline.make_plan(scenario, "orca-bias", seed=0)
    return scenario, plan


def test_online_is_proven_and_not_slower_than_the_team(swap8):
    scenario, plan = swap8
    team = time_plan(plan, scenario.limits, timing="team")
    ref = time_plan(plan, scenario.limits, timing="online")
    assert ref.method == "online" and ref.info["fallback"] is None
    assert ref.info["proof"]["ok"]
    assert ref.finish_times().max() <= team.finish_times().max()
    assert ref.info["proof"]["min_distance_m"] >= ref.info["proof"]["plan_min_distance_m"] - 0.05


def test_the_simulation_keeps_the_plans_order_of_passage(swap8):
    scenario, plan = swap8
    lim = scenario.limits
    fitted = team_spline(plan, 0.015)
    grid, grid_positions, distance = interaction_grid(fitted, swept_min_distance(plan.positions))
    paths = robot_paths(fitted[2], grid, np.full(plan.n_robots, lim.v_max), lim.a_max, lim.j_max)
    order = online.plan_order(paths, close_pairs(grid_positions, distance))
    assert len(order.fol) > 20  # the robots do meet
    s, _, _ = online.simulate(paths, order, 0.01, lim.a_max, lim.j_max, 60.0)

    def first(rows, arc):  # first sample where each robot is at or past its arc length
        past = s[rows] >= arc[:, None]
        return np.where(past.any(1), past.argmax(1), s.shape[1])

    follower_at = first(order.fol, order.thr)
    leader_at = first(order.lead, order.lead_s - online.REACH_TOL_M)
    assert np.all(follower_at > leader_at)


def test_the_default_chain_does_not_try_it_where_the_robots_search_gives_up(swap8, monkeypatch):
    """Opt-in only (its cost: docs/makespan.md, Eighth session, crowds): a search that gives up falls
    back to the best clock, and --timing online is what gives the faster proven result."""
    scenario, plan = swap8

    def gives_up(*args, **kwargs):
        raise Unresolved("search budget spent")

    monkeypatch.setattr(timing, "time_robots", gives_up)
    team = time_plan(plan, scenario.limits, timing="team")
    default = time_plan(plan, scenario.limits, timing="robots")
    assert default.method != "online" and default.info["fallback"] == "robots timing gave up: search budget spent"
    ref = time_plan(plan, scenario.limits, timing="online")
    assert ref.method == "online" and ref.info["proof"]["ok"]
    assert ref.finish_times().max() < team.finish_times().max()


def test_stops_and_bounds_are_what_the_limits_allow():
    rng = np.random.default_rng(1)
    v, a = rng.uniform(0, 1.2, 300), rng.uniform(-1.5, 1.5, 300)
    acc, jerk = 2.0, 10.0
    parts, under = brake.stop(v, a, acc, jerk)
    t = np.linspace(0.0, 1.5, 3001)[:, None]
    x, rate, accel = brake.state_at(parts, t)
    ok = ~under
    assert np.abs(rate[-1, ok]).max() < 1e-9 and np.abs(accel[-1, ok]).max() < 1e-9  # at rest
    assert rate[:, ok].min() > -1e-9 and np.abs(accel).max() <= 2.0 + 1e-9
    assert np.abs(np.diff(accel[:, ok], axis=0) / np.diff(t, axis=0)).max() <= jerk * (1 + 1e-6)
    # the distance is the integral of the rate (the parts join continuously)
    covered = np.r_[[np.zeros(len(v))], np.cumsum((rate[1:] + rate[:-1]) / 2 * np.diff(t, axis=0), 0)]
    np.testing.assert_allclose(x, covered, atol=1e-6)


def test_a_long_single_robot_plan_is_timed_by_the_pair_listing_timings():
    """QA report (thirteenth session): one robot, 100 000 waypoints 0.001 s apart (a legal plan file)
    ended in MemoryError under --timing online / groups: the sample-pair listing held ~10⁹ pairs of the
    robot's own samples. One robot meets nobody: no pairs are listed, and both timings are proven."""
    from simplan.plan import Plan

    plan = Plan(positions=np.linspace([-3.0, 0.0], [3.0, 0.0], 100_000)[None], dt=0.001)
    limits = load_scenario("swap-4").limits
    for name in ("online", "groups"):
        ref = time_plan(plan, limits, timing=name)
        assert ref.info["proof"]["ok"] and ref.n_robots == 1


def test_too_many_sample_pairs_are_refused_in_one_line(monkeypatch):
    """The pairs are counted before they are listed: past PAIRS_MAX, a UserError (exit 2), not an
    allocation of tens of GB (two robots of 20 000 waypoints 0.001 s apart made 720 M pairs)."""
    from simplan.errors import UserError
    from simplan.plan import Plan
    from simplan.timing import meetings

    scenario = load_scenario("swap-4")
    plan, _ = pipeline.make_plan(scenario, "straight")
    fitted = team_spline(plan)
    _, gp, distance = interaction_grid(fitted, swept_min_distance(plan.positions))
    listed = close_pairs(gp, distance)
    monkeypatch.setattr(meetings, "PAIRS_MAX", 10)
    with pytest.raises(UserError, match="close pairs, more than the 10 the groups and online timings list"):
        close_pairs(gp, distance)
    with pytest.raises(UserError):
        time_plan(Plan(positions=plan.positions, dt=plan.dt), scenario.limits, timing="online")
    assert len(listed.ri) > 0
