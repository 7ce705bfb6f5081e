"""The order of passage re-chosen where robots' limits differ (simplan.timing.reorder): zones against a
plain labelling, the plan's order kept where limits are equal, and real timings proven."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import reorder, time_plan
from simplan.timing.meetings import Meetings, close_pairs, precedence_arrays

LIMITS = Limits(v_max=1.0, a_max=2.0, j_max=10.0)


def _crossing(t_end=8.0, steps=81, offset=0.0):
    """Robot 0 along +x through the origin a second before robot 1 crosses it along +y."""
    t = np.linspace(0.0, t_end, steps)
    p0 = np.stack([np.clip(-3 + t, -3, 3), np.zeros_like(t)], -1)
    p1 = np.stack([np.full_like(t, offset), np.clip(-4 + t, -4, 4)], -1)
    return Plan(positions=np.stack([p0, p1]), dt=t_end / (steps - 1))


def test_zones_are_the_8_connected_components_of_each_pairs_close_cells():
    rng = np.random.default_rng(3)
    for _ in range(5):
        walk = np.cumsum(rng.normal(0, 0.15, (4, 60, 2)), axis=1)
        m = close_pairs(walk, 0.6)
        g = walk.shape[1]
        ri, gi, rj, gj, zone = reorder.zones(m, g)
        assert np.all(ri < rj) and len(ri) == len(m.ri)
        for a, b in set(zip(ri.tolist(), rj.tolist())):
            sel = (ri == a) & (rj == b)
            cells = np.zeros((g, g), bool)
            cells[gi[sel], gj[sel]] = True
            labels, count = ndimage.label(cells, structure=np.ones((3, 3)))
            assert len(np.unique(zone[sel])) == count
            # the same partition: each plain label is one zone and each zone one label
            pairs = set(zip(labels[gi[sel], gj[sel]].tolist(), zone[sel].tolist()))
            assert len(pairs) == count
        assert not set(zone[(ri == 0) & (rj == 1)]) & set(zone[(ri == 0) & (rj == 2)])  # never across pairs


def test_where_limits_are_equal_the_plans_order_is_kept():
    plan = _crossing()
    from simplan.timing import interaction_grid
    from simplan.timing.paths import robot_paths
    from simplan.timing.proof import swept_min_distance
    from simplan.timing.team import team_spline

    fitted = team_spline(plan, 0.015)
    grid, gp, distance = interaction_grid(fitted, swept_min_distance(plan.positions))
    paths = robot_paths(fitted[2], grid, np.ones(2), 2.0, 10.0)
    m = close_pairs(gp, distance)
    s_grid = np.stack([p.s_grid for p in paths])
    reach = lambda i, s: np.asarray(s) * 0 + (0.0 if i else 100.0)  # noqa: E731
    passages, flipped = reorder.reordered(m, gp, s_grid, reach, np.ones(2), 0.6)
    assert flipped == 0
    plain = precedence_arrays(paths, gp, distance, m)
    mine = precedence_arrays(paths, gp, distance, passages)
    for x, y in zip(plain, mine):
        assert np.array_equal(x, y)


def test_a_slower_robot_first_in_the_plan_waits_where_the_faster_one_is_through_before_it_arrives():
    plan = _crossing(offset=0.0)
    alone = time_plan(plan, LIMITS, timing="robots")
    slowed = time_plan(plan, LIMITS, timing="robots", robot_v_max=np.array([0.3, 1.0]))
    assert slowed.method == "robots" and slowed.info["proof"]["ok"], slowed.info["fallback"]
    # robot 1 at its own pace (the plan's order had it wait ~9 s for robot 0 to cross first)
    assert slowed.finish_times()[1] == pytest.approx(alone.finish_times()[1], abs=0.05)
    assert slowed.info["proof"]["min_distance_m"] >= slowed.info["proof"]["plan_min_distance_m"] - 0.05


def test_the_plans_order_is_what_the_reordered_timing_beats(monkeypatch):
    plan = _crossing()
    options = dict(timing="robots", robot_v_max=np.array([0.3, 1.0]))
    reordered = time_plan(plan, LIMITS, **options)
    monkeypatch.setattr("simplan.timing.reordered", lambda m, g, *a, **k: (None, 0))  # no zone flipped
    kept = time_plan(plan, LIMITS, **options)
    assert kept.info["proof"]["ok"]
    assert kept.finish_times()[1] > reordered.finish_times()[1] + 5.0  # it waited for robot 0


@pytest.mark.parametrize("goal_y, flips", [(0.5, 0), (0.75, 1), (4.0, 1)])
def test_a_robot_parked_in_the_zone_goes_first_only_where_it_is_passed_clear_of_it(goal_y, flips):
    # robot 1's goal 0.5 m beside robot 0's path: going first it would park in robot 0's way; 0.75 m
    # beside it, robot 0 passes it clear of the 0.6 m asked for; beyond the zone, it is simply through
    t = np.linspace(0.0, 8.0, 81)
    p0 = np.stack([np.clip(-3 + t, -3, 3), np.zeros_like(t)], -1)
    p1 = np.stack([np.zeros_like(t), np.clip(-4 + t, -4, goal_y)], -1)
    gp = np.stack([p0, p1])
    m = close_pairs(gp, 0.9)
    s_grid = np.stack([np.r_[0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))] for p in gp])
    reach = lambda i, s: np.asarray(s) / (0.3 if i == 0 else 1.0)  # noqa: E731
    passages, flipped = reorder.reordered(m, gp, s_grid, reach, np.array([0.3, 1.0]), 0.6)
    assert flipped == flips


def test_a_slower_robot_in_the_zone_at_its_start_is_never_the_one_to_wait():
    t = np.linspace(0.0, 8.0, 81)
    p0 = np.stack([np.clip(-0.2 + 0.2 * t, -3, 3), np.zeros_like(t)], -1)  # starts at the crossing
    p1 = np.stack([np.zeros_like(t), np.clip(-4 + t, -4, 4)], -1)
    gp = np.stack([p0, p1])
    m = close_pairs(gp, 0.9)
    assert len(m.ri)
    s_grid = np.stack([np.r_[0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))] for p in gp])
    reach = lambda i, s: np.asarray(s) / (0.3 if i == 0 else 1.0) + (50.0 if i == 0 else 0.0)  # noqa: E731
    _, flipped = reorder.reordered(m, gp, s_grid, reach, np.array([0.3, 1.0]), 0.6)
    assert flipped == 0


def test_meetings_and_passages_of_no_pairs_make_no_constraints():
    empty = Meetings(*(np.zeros(0, np.int64) for _ in range(4)))
    passages, flipped = reorder.reordered(
        empty, np.zeros((2, 10, 2)), np.zeros((2, 10)), lambda i, s: np.zeros_like(s), np.array([0.3, 1.0]), 0.6
    )
    assert flipped == 0 and len(passages.lead) == 0
