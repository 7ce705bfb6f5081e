"""Per-robot timing with precedence, the reference proof and the lower bound (real ruckig)."""

import numpy as np
import pytest
from ruckig import InputParameter, Ruckig, Trajectory

from simplan.errors import UserError
from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import time_plan
from simplan.timing.phase import PhaseTable, solve_piece
from simplan.timing.proof import lower_bound_s, prove, rest_to_rest_s
from simplan.timing.reference import Reference
from tests.replans import load_replan

LIMITS = Limits(v_max=1.0, a_max=2.0, j_max=10.0)


def line(a, b, n=61):
    return np.linspace(a, b, n)


def test_phase_table_samples_exactly_what_ruckig_computed():
    traj = solve_piece(0.0, 0.7, 0.3, 0.0, 1.0, 2.0, 10.0)
    table = PhaseTable()
    table.add_piece(traj)
    table.add_hold(0.7, 0.5)
    t = np.linspace(0.0, traj.duration, 37)
    s = table.sample(t, 0.7)
    for tk, row in zip(t, s):
        p, v, a = traj.at_time(tk)
        np.testing.assert_allclose(row, [p[0], v[0], a[0]], atol=1e-9)
    held = table.sample(np.array([traj.duration + 0.2, traj.duration + 5.0]), 0.7)
    np.testing.assert_allclose(held, [[0.7, 0, 0], [0.7, 0, 0]], atol=1e-9)


def test_lower_bound_is_ruckig_rest_to_rest_of_the_slowest_robot():
    inp = InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [6.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.0], [2.0], [10.0]
    traj = Trajectory(1)
    Ruckig(1).calculate(inp, traj)
    assert rest_to_rest_s(6.0, 1.0, 2.0, 10.0) == pytest.approx(traj.duration)
    starts, goals = np.array([[0, 0], [0, 5]]), np.array([[6, 0], [1, 5]])
    assert lower_bound_s(starts, goals, 1.0, 2.0, 10.0) == pytest.approx(traj.duration)
    # a weakened robot makes its own (longer) bound the team's
    assert lower_bound_s(starts, goals, [1.0, 0.1], 2.0, 10.0) > 10.0


def test_far_apart_robots_each_run_at_their_own_pace():
    # One slow plan clock (12 s) for a 6 m and a 1 m robot, 20 m apart: team timing never speeds a plan
    # up and runs both on it; per robot, each goes at the limits.
    pos = np.stack([line([0, 0], [6, 0], 121), line([0, 20], [1, 20], 121)])
    plan = Plan(pos, 0.1)
    team = time_plan(plan, LIMITS, timing="team")
    robots = time_plan(plan, LIMITS, timing="robots")
    assert robots.method in ("robots", "release", "groups") and robots.info["proof"]["ok"]  # own pace, all
    finish = robots.finish_times()
    assert finish[1] < 0.5 * finish[0]  # the short robot is done long before the long one
    assert team.finish_times()[1] > 0.9 * team.finish_times()[0]  # on one clock it is not
    assert robots.info["fallback"] is None
    assert finish.max() < 0.6 * team.finish_times().max()
    # the long robot runs straight at the limits: its finish time is the lower bound (10 ms samples)
    assert robots.info["makespan_over_lower_bound"] < 1.01
    ratios = robots.info["proof"]["limit_ratios"]
    assert max(ratios.values()) <= 1.0 + 1e-3


def test_robot_that_passed_second_in_the_plan_still_passes_second():
    # Robot 0 crosses x = 0 at plan time 2 s; robot 1 (starting right next to the crossing) waits in the
    # plan until robot 0 is through, then crosses. Alone, robot 1 would reach the crossing first.
    t = np.arange(0, 8.01, 0.1)
    r0 = np.stack([-4 + t, np.zeros_like(t)], -1)
    y1 = np.where(t < 3.5, -1.5, np.minimum(-1.5 + (t - 3.5) * 0.8, 2.5))
    r1 = np.stack([np.zeros_like(t), y1], -1)
    plan = Plan(np.stack([r0, r1]), 0.1)
    ref = time_plan(plan, LIMITS, timing="robots")
    assert ref.info["proof"]["ok"]
    p = ref.positions
    t0 = ref.t[np.argmax(p[0, :, 0] >= 0.0)]  # robot 0 at the crossing
    t1 = ref.t[np.argmax(p[1, :, 1] >= 0.0)]  # robot 1 at the crossing
    assert t0 < t1
    assert ref.info["proof"]["min_distance_m"] >= ref.info["proof"]["plan_min_distance_m"] - 0.05


def test_proof_catches_a_reference_that_breaks_the_plan_clearance_or_limits():
    t = np.arange(0, 201) * 0.01
    a = np.stack([-1 + t, 0 * t], -1)
    b = np.stack([1 - t, 0 * t + 0.2], -1)  # passes 0.2 m from a: the plan kept 1 m
    pos = np.stack([a, b])
    vel = np.gradient(pos, 0.01, axis=1)
    ref = Reference(t, pos, vel, np.zeros_like(pos), 0.01, 1.0, float(t[-1]), 0.0)
    proof = prove(ref, pos, 1.0, 2.0, 10.0, plan_min=1.0)
    assert not proof["ok"] and proof["min_distance_m"] == pytest.approx(0.2, abs=1e-6)
    slow = prove(ref, pos, 0.5, 2.0, 10.0, plan_min=0.2)  # now the distance is fine, the speed is not
    assert not slow["ok"] and slow["limit_ratios"]["speed"] == pytest.approx(2.0, rel=1e-3)
    assert prove(ref, pos, 1.0, 2.0, 10.0, plan_min=0.2)["ok"]


def test_report_section_has_makespan_finish_times_bound_and_proof():
    plan = Plan(np.stack([line([0, 0], [3, 0]), line([0, 3], [0, 3.001])]), 0.1)
    d = time_plan(plan, LIMITS).to_dict()
    for key in ("method", "makespan_s", "finish_times_s", "lower_bound_s", "proof", "fallback"):
        assert key in d
    assert d["method"] == "team" and d["proof"]["ok"]
    assert d["makespan_s"] == pytest.approx(max(d["finish_times_s"]))
    assert d["makespan_s"] >= d["lower_bound_s"] - 0.011


def test_unknown_timing_is_a_user_error():
    with pytest.raises(UserError, match="unknown timing"):
        time_plan(Plan(np.stack([line([0, 0], [1, 0], 5)]), 0.1), LIMITS, timing="fastest")


def test_groups_give_robots_that_never_meet_their_own_clock():
    # a crossing pair at 1/3 m/s and, 30 m away, a pair the plan has at 2.5 m/s (too fast: stretched):
    # one clock would stretch the slow pair as well, a group each does not
    near = [line([0, 0], [4, 0], 121), line([2, -2], [2, 2], 121)]
    far = [line([30, 0], [60, 0], 121), line([30, 5], [60, 5], 121)]
    plan = Plan(np.stack(near + far), 0.1)
    ref = time_plan(plan, LIMITS, timing="groups")
    assert ref.method == "groups" and ref.info["proof"]["ok"]
    finish = ref.finish_times()
    assert finish[:2].max() < 0.6 * finish[2:].max()
    team = time_plan(plan, LIMITS, timing="team").finish_times()
    assert team[:2].min() > 0.9 * team.max()
    one = time_plan(Plan(np.stack(near), 0.1), LIMITS, timing="groups")
    assert one.method == "team" and "one group" in one.info["fallback"]


def test_cli_run_reports_the_timing_it_used(tmp_path):
    import json

    from simplan.cli import main

    out = tmp_path / "run"
    code = main(["run", "swap-2", "--planner", "orca-bias", "--timing", "team", "--out", str(out)])
    assert code == 0
    tm = json.loads((out / "report.json").read_text())["timing"]
    assert tm["method"] == "team" and tm["requested"] == "team" and tm["proof"]["ok"]
    assert tm["makespan_s"] >= tm["lower_bound_s"] > 0
    assert len(tm["finish_times_s"]) == 2


def test_swept_min_distance_is_exact_against_every_sample_interval():
    """The windowed branch and bound returns the brute-force minimum, also for a close pass that falls
    between two coarse samples (two fast robots crossing mid-window) and for many robots."""
    from simplan.plan import segment_distances
    from simplan.timing.proof import swept_min_distance

    def brute(pos):
        i, j = np.triu_indices(pos.shape[0], 1)
        return float(segment_distances(pos[i, :-1], pos[i, 1:], pos[j, :-1], pos[j, 1:]).min())

    t = np.linspace(0.0, 1.0, 101)[:, None]
    a = np.array([-3.0, 0.0]) + t * np.array([6.0, 0.0])  # 6 cm per sample
    b = np.array([0.0, -3.0]) + (t - 0.005) * np.array([0.0, 6.0])  # passes a between two samples
    pos = np.stack([a, b])
    assert swept_min_distance(pos) == pytest.approx(brute(pos), abs=1e-12)
    assert swept_min_distance(pos) < np.linalg.norm(a - b, axis=-1).min() - 0.005
    rng = np.random.default_rng(0)
    walk = np.cumsum(rng.normal(scale=0.03, size=(30, 400, 2)), axis=1) + rng.uniform(-4, 4, size=(30, 1, 2))
    assert swept_min_distance(walk) == pytest.approx(brute(walk), abs=1e-12)
    assert swept_min_distance(walk[:, :1]) == pytest.approx(  # a one-sample reference
        min(np.linalg.norm(walk[i, 0] - walk[j, 0]) for i in range(30) for j in range(i))
    )


def test_a_slowed_robot_does_not_drag_the_others_onto_its_limit():
    """A real closed-loop hand-over (diffusion on two separate swaps, robot 0 just slowed to 0.3 m/s, the
    robots still moving): on its re-fitted path robot 0 alone needs 9.97 s, 2 % more than the team clock's
    9.78 s, which runs EVERY robot at 0.3 m/s. The per-robot timing is kept (HETEROGENEOUS_SLACK): the
    others finish in a fraction of that, and the result is proven."""
    from pathlib import Path

    f = np.load(Path(__file__).parent / "data" / "slowed_handover.npz")
    plan = Plan(f["positions"], float(f["dt"]))
    kw = dict(control_dt=0.01, initial_velocity=f["v0"], robot_v_max=f["v_max"])
    team = time_plan(plan, LIMITS, timing="team", **kw)
    robots = time_plan(plan, LIMITS, timing="robots", **kw)
    assert robots.method in ("robots", "release", "groups") and robots.info["proof"]["ok"]  # own pace, all
    assert robots.finish_times().max() > team.finish_times().max()  # the case the slack is for
    assert robots.finish_times()[2:].max() < 0.2 * team.finish_times()[2:].max()


def test_cruise_time_to_go_bounds_every_profile_of_the_search_from_below():
    from simplan.timing.bounds import cruise_time_to_go
    from simplan.timing.paths import robot_paths
    from simplan.timing.robots import free_profile
    from simplan.timing.team import team_spline

    t = np.linspace(0.0, 1.0, 61)
    arc = np.stack([3 * np.cos(np.pi * t), 3 * np.sin(np.pi * t)], -1)  # a half circle: curvature
    plan = Plan(np.stack([arc, line([0, -6], [6, -6])]), 0.1)
    _, tau, spline = team_spline(plan)
    grid = np.linspace(0.0, float(tau[-1]), 2 * (len(tau) - 1) + 1)
    for path in robot_paths(spline, grid, np.full(2, 1.0), 2.0, 10.0):
        prof = free_profile(path)
        for s in np.linspace(0.0, path.length, 7):
            left = prof.finish - prof.reach([s])[0]
            assert cruise_time_to_go(path, s) <= left + 0.005  # reach() reads 5 ms samples
        assert cruise_time_to_go(path, path.length) == 0.0
        assert cruise_time_to_go(path, 0.0) > 0.8 * prof.finish  # not vacuous


def test_a_leader_that_does_not_move_has_nothing_to_go():
    """A closed loop times its captured robots' last straight metres from their current velocities; one
    within 0.1 mm of its goal has no path (no stretches) but still leads the robot that passes it. The
    search's chain bound asked that leader's cruise time to go and raised IndexError (fifteenth
    session: `simplan run d-highway-15x2-6.yaml --closed-loop` with a stopped robot, a traceback)."""
    starts = np.array([[0.0, 0.0], [1.0, 1.0]])
    goals = starts + np.array([[4.07e-05, 0.0], [0.29, 0.0]])
    line = starts[:, None] + np.linspace(0.0, 1.0, 20)[None, :, None] * (goals - starts)[:, None]
    limits = Limits()  # (the map file's: the defaults)
    v0 = np.array([[0.543, 0.404], [0.163, -0.294]])
    ref = time_plan(Plan(positions=line, dt=0.005), limits, initial_velocity=v0, timing="robots",
                    robot_v_max=np.array([0.3, 0.3]))  # fmt: skip
    assert ref.info["proof"]["ok"]
    assert np.linalg.norm(ref.positions[:, -1] - goals, axis=-1).max() < 0.02


def test_a_reference_sampled_at_no_time_is_one_line():
    limits = Limits()  # (the map file's: the defaults)
    line = np.linspace([[0.0, 0.0]], [[1.0, 0.0]], 10).transpose(1, 0, 2)
    ref = time_plan(Plan(positions=line, dt=0.1), limits)
    with pytest.raises(UserError, match="t must be a time"):
        ref.sample(float("nan"))
    assert np.allclose(ref.sample(float("inf"))[0], [[1.0, 0.0]]) and np.allclose(ref.sample(-1.0)[0], [[0.0, 0.0]])


def test_a_slowed_robot_drags_the_others_only_where_the_search_is_given_up(monkeypatch):
    """A real closed-loop replan (d-highway-15x2-6, robot 0 weakened to 0.3 m/s, t = 1.5 s; the loop's own
    plan, current velocities and limits). With the plain budget the per-robot search spent it and the team
    clock ran all six at 0.3 m/s (49.8 s); searched with HETEROGENEOUS_BUDGET × the budget it settles,
    proven, and the robots that never queue behind robot 0 finish in about 11 s."""
    import math

    import simplan.timing as timing
    from simplan.timing import joint

    plan, options = load_replan("slowed_highway_replan")
    limits = Limits()  # (the map file's: the defaults)

    def timed():
        return time_plan(plan, limits, **options)

    ref = timed()
    assert ref.method == "robots" and ref.info["proof"]["ok"]
    finish = ref.finish_times()
    assert finish[[1, 3, 5]].max() < 0.4 * finish[0]
    monkeypatch.setattr(timing, "HETEROGENEOUS_BUDGET", 1)
    reordered = timed()  # the plain budget, robot 0 let wait where the others pass first (reorder.py): as soon
    assert reordered.method == "robots" and reordered.finish_times()[[1, 3, 5]].max() <= finish[[1, 3, 5]].max() + 0.05
    monkeypatch.setattr(timing, "reordered", lambda m, *a, **k: (None, 0))  # the plan's order alone
    plain = timed()  # the plain budget settles only with the robots queued in lane timed as groups, later
    assert plain.method == "robots" and plain.finish_times()[[1, 3, 5]].max() > 1.3 * finish[[1, 3, 5]].max()
    monkeypatch.setattr(joint, "LADDER_SHARE", math.inf)
    plain = timed()  # ... and gives up without them
    assert plain.method != "robots" and plain.finish_times()[[1, 3, 5]].max() > 2 * finish[[1, 3, 5]].max()


def test_a_slowed_robots_interaction_group_alone_falls_back_to_its_clock():
    """A real closed-loop replan (d-highway-15x2-6, robot 0 weakened to 0.3 m/s, t = 8.5 s) whose robots
    are two interaction groups: 0, 2, 4 in one lane and 1, 3, 5 in the other, never near each other. The
    per-robot search spent even HETEROGENEOUS_BUDGET × the budget on the first group; the team clock then
    ran all six at 0.3 m/s (31.1 s). Each group is now timed on its own: the second group at its own pace."""
    from pathlib import Path

    from simplan.timing import interaction_grid, swept_min_distance, team_spline
    from simplan.timing.groups import interaction_groups

    z = np.load(Path(__file__).parent / "data" / "slowed_highway_two_groups.npz")
    plan = Plan(positions=z["positions"], dt=float(z["dt"]))
    _, grid_positions, distance = interaction_grid(team_spline(plan, 0.015), swept_min_distance(plan.positions))
    assert sorted(interaction_groups(grid_positions, distance)) == [[0, 2, 4], [1, 3, 5]]  # (premise)
    v_max = z["robot_v_max"]
    ref = time_plan(plan, Limits(), initial_velocity=z["v0"], timing="robots", robot_v_max=v_max)
    assert ref.method == "groups" and ref.info["proof"]["ok"] and "interaction group" in ref.info["fallback"]
    finish = ref.finish_times()
    assert finish[[1, 3, 5]].max() < 0.3 * finish[[0, 2, 4]].min()
    team = time_plan(plan, Limits(), initial_velocity=z["v0"], timing="team", robot_v_max=v_max).finish_times()
    assert finish[0] <= team.max() * 1.25 and finish[[1, 3, 5]].max() < 0.3 * team.max()
    same = time_plan(plan, Limits(), initial_velocity=z["v0"], timing="robots")  # (equal limits: no groups here)
    assert same.method != "groups"


def test_robots_passing_a_door_together_in_a_replan_are_timed_as_one_not_slowed_by_their_ladder(monkeypatch):
    # A replan of c-rooms-2x2-4 (closed loop, seed 0, t = 1.5 s): robot 0 slowed to 0.3 m/s sets the
    # makespan; robots 2 and 3, in motion, pass a door close together (constraints both ways for 0.5 s
    # of the plan's 1.5 s). Timed robot by robot they held each other up to 13.5 s; as one group (its
    # phase started at their velocities) both finish ~2 s sooner, at a makespan no longer.
    import math

    from simplan.timing import joint

    plan, options = load_replan("slowed_rooms_ladder")
    ref = time_plan(plan, Limits(), **options)
    assert ref.method == "robots" and ref.info["proof"]["ok"], ref.info["fallback"]
    finish = ref.finish_times()
    assert finish[2] == pytest.approx(finish[3], abs=0.02)  # one phase for both
    monkeypatch.setattr(joint, "LADDER_SHARE", math.inf)  # the ladder in seconds alone: no group here
    apart = time_plan(plan, Limits(), **options)
    assert apart.method == "robots" and apart.info["proof"]["ok"]
    before = apart.finish_times()
    assert finish.max() <= before.max() + 0.02
    assert finish[[2, 3]].max() < 0.9 * before[[2, 3]].max()


def test_where_the_groups_search_gives_up_the_robots_own_search_has_a_budget_of_its_own(monkeypatch):
    # A replan of c-rooms-2x3-6-r015 (closed loop, robot 0 at 0.3 m/s, seed 0): two robots pass a door
    # together and are searched as one first; that search spends its whole budget. On what it left, the
    # robots' own search gave up too and a clock 7 s later was used; alone it settles.
    import math

    from simplan.timing import joint, robots

    plan, options = load_replan("slowed_rooms_groups_give_up")
    searches, search = [], robots._search

    def recorded(paths, *args):
        try:
            out = search(paths, *args)
        except robots.Unresolved:
            searches.append((len(paths), False))
            raise
        searches.append((len(paths), True))
        return out

    monkeypatch.setattr(robots, "_search", recorded)
    ref = time_plan(plan, Limits(), **options)
    assert searches[:2] == [(5, False), (6, True)]  # the groups' (5 entities) gives up, the robots' own settles
    assert ref.method == "robots" and ref.info["proof"]["ok"]
    monkeypatch.setattr(joint, "LADDER_SHARE", math.inf)  # no groups: the robots' own search alone
    alone = time_plan(plan, Limits(), **options)
    assert alone.method == "robots"
    assert ref.finish_times().max() <= alone.finish_times().max() + 0.02
