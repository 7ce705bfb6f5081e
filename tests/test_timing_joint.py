"""Robots that follow each other both ways timed as one (simplan/timing/joint.py), on real plans."""

import numpy as np
import pytest

from simplan import pipeline
from simplan.loaders import load_scenario
from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import interaction_grid, joint, time_plan
from simplan.timing import robots as robots_mod
from simplan.timing.meetings import Constraints, meeting_records, precedence_arrays
from simplan.timing.paths import PathFits
from simplan.timing.proof import swept_min_distance
from simplan.timing.team import team_spline
from tests.replans import load_replan

ROOMS = "scripts/maps/scenarios/c-rooms-2x2-4.yaml"  # orca-bias: two robots pass a door side by side


def _records(n_fol_lead: dict, n: int) -> Constraints:
    """Constraints with the given number of records per (follower, leader) pair."""
    fol, lead = [], []
    for (f, lead_r), count in n_fol_lead.items():
        fol += [f] * count
        lead += [lead_r] * count
    m = len(fol)
    return Constraints(np.array(fol), np.arange(m, dtype=float), np.array(lead), np.arange(m, dtype=float))


def test_ladder_groups_join_only_pairs_that_follow_each_other_both_ways_for_long():
    step = 0.05  # s of plan time per record
    need = int(np.ceil(joint.LADDER_S / step))
    cons = _records({(0, 1): need, (1, 0): need, (2, 3): 10 * need, (4, 5): need, (5, 4): need - 1}, 6)
    assert [g.tolist() for g in joint.ladder_groups(cons, 6, step)] == [[0, 1]]
    # a chain of ladders longer than GROUP_MAX stays single robots; one of GROUP_MAX is one group
    big = joint.GROUP_MAX + 1
    chain = {}
    for i in range(big - 1):
        chain[(i, i + 1)] = chain[(i + 1, i)] = need
    assert joint.ladder_groups(_records(chain, big), big, step) == []
    small = {k: v for k, v in chain.items() if max(k) < joint.GROUP_MAX}
    assert [g.tolist() for g in joint.ladder_groups(_records(small, big), big, step)] == [list(range(joint.GROUP_MAX))]


def test_a_short_plans_ladder_is_measured_against_its_own_duration():
    # A closed loop's replan runs its remainder in 1.5 s of plan time: a door passed side by side there
    # is a third of the plan, but far less than LADDER_S seconds.
    step, plan_s = 0.0125, 1.5
    each_way = int(np.ceil(joint.LADDER_SHARE * plan_s / step)) + 1
    cons = _records({(0, 1): each_way, (1, 0): each_way, (2, 3): each_way, (3, 2): each_way // 2}, 4)
    assert each_way * step < joint.LADDER_S
    assert joint.ladder_groups(cons, 4, step) == []  # (a plan's duration unknown: LADDER_S alone)
    assert [g.tolist() for g in joint.ladder_groups(cons, 4, step, plan_s=plan_s)] == [[0, 1]]
    assert joint.ladder_groups(cons, 4, step, plan_s=6.0) == []  # a plan of 6 s or more: LADDER_S


@pytest.fixture(scope="module")
def rooms():
    scenario = load_scenario(ROOMS)
    plan, _ = pipeline.make_plan(scenario, "orca-bias", seed=0)
    return scenario, plan


def _search_inputs(plan: Plan, limits):
    fitted = team_spline(plan)
    grid, grid_positions, distance = interaction_grid(fitted, swept_min_distance(plan.positions))
    fits = PathFits(fitted[2], grid)
    n = plan.n_robots
    paths = fits.paths(np.full(n, limits.v_max), limits.a_max, limits.j_max)
    cons = precedence_arrays(paths, grid_positions, distance, meeting_records(grid_positions, distance))
    return fits, grid, paths, cons


def test_carried_constraints_are_the_members_first_arrivals_on_the_group_path(rooms):
    """Joint's constraints against a plain loop: those inside a group dropped, a member's arc length
    turned into the group's arc length at the first dense sample where the member is that far along."""
    scenario, plan = rooms
    lim = scenario.limits
    fits, grid, paths, cons = _search_inputs(plan, lim)
    groups = joint.ladder_groups(cons, plan.n_robots, float(grid[1] - grid[0]))
    assert groups, "the fixture's plan has a ladder"
    j = joint.Joint(fits, paths, cons, groups, np.full(plan.n_robots, lim.v_max), lim.a_max, lim.j_max)
    combined = {int(m): j.along[int(m)][1] for g in groups for m in g}

    def carried(robot, s):
        if robot not in combined:
            return s
        k = next(i for i, c in enumerate(fits.cum[robot]) if c >= s - 1e-9)
        return combined[robot][k]

    want = [
        (j.entity_of[f], carried(f, t), j.entity_of[ld], carried(ld, s))
        for f, t, ld, s in zip(*(np.asarray(x).tolist() for x in cons))
        if j.entity_of[f] != j.entity_of[ld]
    ]
    got = list(zip(*(np.asarray(x).tolist() for x in j.constraints)))
    assert got == want
    assert len(got) < len(cons.fol)


def test_group_path_limits_stay_positive_where_a_member_stands_still():
    """One robot crosses while the other creeps (a micrometre a step), then the other goes: in the
    group's arc length the creeping robot's |q'| is ~1e-5 over a stretch, and its limits alone would
    allow a rate that its own acceleration bound cannot follow (before the rate cap: negative
    acceleration and jerk limits, measured down to -2e11)."""
    t = np.linspace(0.0, 1.0, 40)
    first = np.stack([np.r_[4 * t, np.full(40, 4.0)], np.zeros(80)], axis=-1)
    creep = -2.0 + 1e-6 * np.arange(40)
    second = np.stack([np.full(80, 2.0), np.r_[creep, creep[-1] + (2.0 - creep[-1]) * t]], axis=-1)
    plan = Plan(positions=np.stack([first, second]), dt=0.1)
    fitted = team_spline(plan)
    grid, _, _ = interaction_grid(fitted, swept_min_distance(plan.positions))
    fits = PathFits(fitted[2], grid)
    members = np.array([0, 1])
    path, combined = joint.group_paths(fits, members, 1.0, 2.0, 10.0)
    own = joint.member_paths(fits, members, path, combined)
    lims = np.array(path.lims)
    assert np.isfinite(lims).all() and (lims > 0).all()
    assert len(own) == 2 and max(p.fit_error for p in own) < 0.02


def test_a_ladder_timed_as_one_is_faster_proven_and_contact_free_in_physics(rooms, monkeypatch):
    scenario, plan = rooms
    grouped = time_plan(plan, scenario.limits, timing="robots")
    monkeypatch.setattr(joint, "LADDER_S", float("inf"))  # no groups: the robots' own search
    alone = time_plan(plan, scenario.limits, timing="robots")
    monkeypatch.undo()
    assert grouped.method == "robots" and grouped.info["proof"]["ok"]
    assert grouped.finish_times().max() < alone.finish_times().max()
    from simplan.sim import execute

    run = execute(scenario, grouped, goal_tolerance=0.1)
    assert run.contacts == [] and all(run.reached)


def test_where_the_groups_search_gives_up_the_robots_own_search_runs(monkeypatch):
    """swap-8, orca-bias: all eight robots cross the centre together, one ladder group, which alone on
    its path needs longer than the clock to beat; the robots' own search then settles, with the very
    reference it makes without groups."""
    scenario = load_scenario("swap-8")
    plan, _ = pipeline.make_plan(scenario, "orca-bias", seed=0)
    made = []
    real = joint.Joint.__init__

    def spy(self, fits, paths, cons, groups, *rest):
        made.append([g.tolist() for g in groups])
        real(self, fits, paths, cons, groups, *rest)

    monkeypatch.setattr(joint.Joint, "__init__", spy)
    grouped = time_plan(plan, scenario.limits, timing="robots")
    assert made and made[0] == [list(range(8))]
    monkeypatch.setattr(joint, "LADDER_S", float("inf"))
    alone = time_plan(plan, scenario.limits, timing="robots")
    assert grouped.method == alone.method == "robots"
    for a, b in ((grouped.t, alone.t), (grouped.positions, alone.positions), (grouped.velocities, alone.velocities)):
        assert np.array_equal(a, b)


def test_no_groups_in_teams_over_team_max():
    """A ladder in a crowd (more than TEAM_MAX robots) forms no group: the search is the robots' own."""
    n = joint.TEAM_MAX + 1
    cons = _records({(0, 1): 100, (1, 0): 100}, n)
    grid = np.arange(0.0, 10.0, 0.05)
    assert [g.tolist() for g in joint.ladder_groups(cons, n, 0.05)] == [[0, 1]]
    regroup = joint.Regroup(None, grid, np.ones(n), 2.0, 10.0)  # (no fits: none is made)
    assert regroup([None] * n, cons) is None and regroup.sample_paths("own") == "own"


def test_the_groupings_searched_join_across_limits_only_where_that_joins_more():
    from types import SimpleNamespace

    step = 0.05
    need = int(np.ceil(joint.LADDER_S / step))
    cons = _records({(0, 1): need, (1, 0): need, (1, 2): need, (2, 1): need}, 3)
    paths, grid = [SimpleNamespace(q=object())] * 3, np.arange(0.0, 10.0, step)

    def listed(groupings):
        return [[g.tolist() for g in groups] for groups in groupings]

    equal = joint.Regroup(None, grid, np.ones(3), 2.0, 10.0)
    assert listed(equal.groupings(paths, cons)) == [[[0, 1, 2]]] and equal.groupings(paths, cons, "across") == []
    slowed = joint.Regroup(None, grid, np.array([0.3, 1.0, 1.0]), 2.0, 10.0)
    assert listed(slowed.groupings(paths, cons)) == [[[1, 2]], [[0, 1, 2]]]
    assert listed(slowed.groupings(paths, cons, "across")) == [[[0, 1, 2]]]


def test_a_robot_that_stays_put_joins_no_group():
    """A robot passing slowly by one that stays put meets it both ways (each leads the other at some
    grid times: a ladder by the counts), but the still robot's constraints as a follower bind nothing,
    and in a group they would hold the group at its start: no group."""
    steps = 301
    x = np.linspace(-3.0, 3.0, steps)
    plan = Plan(positions=np.stack([np.tile([0.0, 0.8], (steps, 1)), np.stack([x, np.zeros(steps)], 1)]), dt=0.1)
    limits = load_scenario("swap-4").limits
    fits, grid, paths, cons = _search_inputs(plan, limits)
    step = float(grid[1] - grid[0])
    assert [g.tolist() for g in joint.ladder_groups(cons, 2, step)] == [[0, 1]]  # by the counts alone
    assert paths[0].q is None
    regroup = joint.Regroup(fits, grid, np.full(2, limits.v_max), limits.a_max, limits.j_max)
    assert regroup(paths, cons) is None
    ref = time_plan(plan, limits, timing="robots")
    assert ref.method == "robots" and ref.info["proof"]["ok"]


def test_a_group_in_motion_starts_at_its_members_least_squares_rate():
    # The c-rooms-2x2-4 replan (tests/data/slowed_rooms_ladder.npz): robots 2 and 3, moving, are a ladder.
    from pathlib import Path

    z = np.load(Path(__file__).parent / "data" / "slowed_rooms_ladder.npz")
    plan = Plan(positions=z["positions"], dt=float(z["dt"]))
    fitted = team_spline(plan)
    grid, grid_positions, distance = interaction_grid(fitted, swept_min_distance(plan.positions))
    fits = PathFits(fitted[2], grid)
    v, v0 = z["robot_v_max"], z["v0"]
    paths = fits.paths(v, 2.0, 10.0, v0)
    cons = precedence_arrays(paths, grid_positions, distance, meeting_records(grid_positions, distance))
    moving = joint.Regroup(fits, grid, v, 2.0, 10.0, v0)(paths, cons)
    assert moving is not None and [m.tolist() for m, _, _ in moving._groups] == [[2, 3]]
    members, path, _ = moving._groups[0]
    d1 = path.q.derivative()(0.0)  # (4,): both members' tangents on the group's arc length
    want = float(np.dot(d1, v0[members].ravel()) / np.dot(d1, d1))
    assert path.rate0 == pytest.approx(min(want, path.lims[0][0])) and path.rate0 > 0
    at_rest = joint.Regroup(fits, grid, v, 2.0, 10.0, None)(paths, cons)
    assert at_rest._groups[0][1].rate0 == 0.0


def test_a_ladder_joins_only_robots_of_the_same_speed_limit():
    step = 0.05
    need = int(np.ceil(joint.LADDER_S / step))
    cons = _records({(0, 1): need, (1, 0): need, (1, 2): need, (2, 1): need}, 3)
    assert [g.tolist() for g in joint.ladder_groups(cons, 3, step)] == [[0, 1, 2]]
    # robot 0 weakened: its ladder with robot 1 would run robots 1 and 2 at its pace; robots 1, 2 still join
    slowed = np.array([0.3, 1.0, 1.0])
    assert [g.tolist() for g in joint.ladder_groups(cons, 3, step, v_max=slowed)] == [[1, 2]]


def test_a_queue_behind_a_weakened_robot_is_not_timed_at_its_pace(monkeypatch):
    # A recorded closed-loop replan (b-bottleneck-1.2-6, robot 0 slowed to 0.3 m/s): six robots queue
    # through one bottleneck, laddered with each other and with robot 0. Joined with robot 0, the one
    # group ran at 0.3 m/s and the team clock won (every robot 52 s); without it, the others run at theirs.
    plan, options = load_replan("slowed_bottleneck_queue")
    ref = time_plan(plan, Limits(), **options)
    assert ref.method == "robots" and ref.info["proof"]["ok"], ref.info["fallback"]
    team = time_plan(plan, Limits(), **{**options, "timing": "team"}).finish_times()
    assert ref.finish_times().sum() < 0.8 * team.sum()
    assert ref.finish_times().max() < 0.8 * team.max()
    ladders = joint.ladder_groups  # (premise: with robot 0 in the ladders, no robot beats the clock)
    monkeypatch.setattr(joint, "ladder_groups", lambda *a: ladders(*a[:5]))
    joined = time_plan(plan, Limits(), **options)
    assert joined.finish_times().min() > ref.finish_times().max() + 10.0


def test_where_ladders_of_one_limit_give_up_they_are_joined_across_limits(monkeypatch):
    # A recorded replan of d-highway-20x3-8 (robot 0 at 0.3 m/s, laddered with robots 2, 4, 6): timed
    # without robot 0 in their ladder the search creeps and gives up; joined with it (robot 0's group at
    # its pace) it settles, and the others finish far sooner than on the team clock.
    plan, options = load_replan("slowed_highway_ladder_across")
    ref = time_plan(plan, Limits(), **options)
    assert ref.method == "robots" and ref.info["proof"]["ok"], ref.info["fallback"]
    team = time_plan(plan, Limits(), **{**options, "timing": "team"}).finish_times()
    assert np.sort(ref.finish_times())[:4].max() < 0.5 * team.max()  # (robots 1, 3, 5, 7)
    groupings = joint.Regroup.groupings  # (premise: without the joined retry the team clock is all that is left)

    def same_limit_only(self, paths, cons, ladders="same"):
        return groupings(self, paths, cons, ladders)[:1] if ladders == "same" else []

    monkeypatch.setattr(joint.Regroup, "groupings", same_limit_only)
    alone = time_plan(plan, Limits(), **options)
    assert alone.method != "robots" and alone.finish_times().min() > 0.9 * team.max()


def test_where_the_split_ladders_fail_the_proof_the_joined_ones_are_tried_too(monkeypatch):
    # A recorded replan of c-rooms-2x3-6-r015 (robot 0 at 0.3 m/s, laddered with robots 1 and 5): with
    # ladders of one limit the search settles but fails its proof; searched again with its lead points
    # cleared further it gives up and joins robot 0's ladder (robots 0, 1, 5 at 34.4 s). The joined ladder
    # alone, from the plain lead points, is proven and lets robots 1 and 5 finish 13 s sooner.
    plan, options = load_replan("slowed_rooms_split_unproven")
    ref = time_plan(plan, Limits(), **options)
    assert ref.method == "robots" and ref.info["proof"]["ok"], ref.info["fallback"]
    time_robots = robots_mod.time_robots  # (premise: without the joined candidate, robots 1 and 5 wait)

    def no_joined(*a, ladders="same", **k):
        if ladders == "across":
            raise robots_mod.Unresolved("no joined candidate")
        return time_robots(*a, **k)

    monkeypatch.setattr("simplan.timing.time_robots", no_joined)
    cleared = time_plan(plan, Limits(), **options)
    assert cleared.finish_times()[[1, 5]].min() > ref.finish_times()[[1, 5]].max() + 10.0
