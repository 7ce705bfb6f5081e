"""Closed loop (simplan.loop) and scenario events (simplan.events)."""

import dataclasses
import os

import numpy as np
import pytest
import yaml

from simplan.errors import UserError
from simplan.events import Event
from simplan.feasibility import check_plan
from simplan.geometry import Circle
from simplan.loaders import load_scenario
from simplan.loop import (
    LoopConfig,
    masked_prior,
    passing_sides,
    plan_index_reached,
    run_closed_loop,
    shifted_remainder,
)
from simplan.plan import Plan
from simplan.protocol import LoopHints
from simplan.scenario import builtin, scenario_from_dict
from simplan.sim import Simulation, execute
from simplan.timing import time_plan

BASE = {"name": "t", "robots": [{"start": [-2, 0], "goal": [2, 0]}, {"start": [-2, 2], "goal": [2, 2]}]}


def _with_events(*events):
    return {**BASE, "events": list(events)}


def _line(s, horizon=60):
    return s.starts[:, None] + np.linspace(0, 1, horizon)[None, :, None] * (s.goals - s.starts)[:, None]


# ---------------------------------------------------------------- the prior: pure functions


def test_shifted_remainder_is_the_plan_from_the_shift_on_held_at_the_end():
    rng = np.random.default_rng(0)
    pos = rng.normal(size=(3, 60, 2))
    out = shifted_remainder(pos, 10.0, 60)
    assert np.allclose(out[:, :50], pos[:, 10:]) and np.allclose(out[:, 50:], pos[:, -1:])
    half = shifted_remainder(pos, 2.5, 60)
    assert np.allclose(half[:, 0], 0.5 * (pos[:, 2] + pos[:, 3]))
    assert np.allclose(shifted_remainder(pos, 0.0, 60), pos)
    prior = masked_prior(out, 30)
    assert np.allclose(prior.trajectory, out) and prior.mask.shape == (3, 60) and prior.mask[0].sum() == 30


def test_plan_index_reached_reads_plan_time_off_the_reference():
    s = builtin("swap-2")
    plan = Plan(positions=_line(s), dt=0.1)
    ref = time_plan(plan, s.limits)
    for t in (0.0, 2.0, 4.0):
        at = ref.sample(t)[0]
        k = plan_index_reached(plan.positions, at, s.limits.v_max * t + 0.05)
        expect = (
            np.linalg.norm(at - s.starts, axis=-1).mean() / np.linalg.norm(s.goals - s.starts, axis=-1).mean()
        )
        assert k == pytest.approx(expect * 59, abs=0.05)


def test_each_robots_remainder_starts_where_its_own_reference_is():
    """The per-robot timing moves a slowed robot at its own pace: one team index fitted to all robots at
    once started its remainder ahead of it and the others' behind them (on a map the anchored replan then
    held them back: docs/closed_loop_maps.md, seventeenth session)."""
    s = scenario_from_dict(BASE)  # two lanes 2 m apart: they never meet
    plan = Plan(positions=_line(s), dt=0.1)
    ref = time_plan(plan, s.limits, timing="robots", robot_v_max=np.array([0.3, 1.0]))
    assert ref.method in ("robots", "groups")  # (each its own group here: never near each other)
    t = 3.0
    at = ref.sample(t)[0]
    k = plan_index_reached(plan.positions, at, s.limits.v_max * t + 0.05)
    rest = shifted_remainder(plan.positions, k, 60)
    assert k[0] < 0.5 * k[1]
    assert np.linalg.norm(rest[:, 0] - at, axis=-1).max() < 0.02  # each from where it is
    team = np.full(2, k.mean())  # (what one index for both would start from, at best)
    assert np.linalg.norm(shifted_remainder(plan.positions, team, 60)[:, 0] - at, axis=-1).min() > 0.5


def test_a_robot_is_not_read_ahead_where_its_path_comes_back():
    out, back = np.linspace(0, 2, 21), np.linspace(2, 0, 21)[1:]  # out along y = 0, back along y = 0.05
    pos = np.stack([np.r_[out, back], np.r_[0 * out, 0 * back + 0.05]], -1)[None]
    at = np.array([[0.4, 0.04]])  # nearer the way back (index 36, 3.6 m along) than the way out (index 4)
    assert plan_index_reached(pos, at, 1.0)[0] == pytest.approx(4.0, abs=0.05)
    assert plan_index_reached(pos, at, 4.0)[0] == pytest.approx(36.0, abs=0.05)


def test_passing_side_flips_when_a_pair_passes_the_other_way():
    t = np.linspace(-1, 1, 21)
    a = np.stack([t * 3, np.zeros_like(t)], -1)
    b_left = np.stack([-t * 3, np.full_like(t, 0.8)], -1)
    b_right = np.stack([-t * 3, np.full_like(t, -0.8)], -1)
    left = passing_sides(np.stack([a, b_left]), near_m=2.0)
    right = passing_sides(np.stack([a, b_right]), near_m=2.0)
    assert left[0, 1] == -right[0, 1] != 0
    assert passing_sides(np.stack([a, b_left + [0, 5]]), near_m=2.0)[0, 1] == 0  # never close


class _SpyPlanner:
    """Straight lines; records what the loop passes."""

    name = "spy"
    loop_hints = LoopHints(uses_prior=True)

    def __init__(self):
        self.calls = []

    def plan(self, scenario, seed=0, prior=None):
        self.calls.append((scenario, prior))
        return Plan(positions=_line(scenario), dt=0.1)


def test_each_replan_gets_the_shifted_remainder_of_the_last_plan():
    s = builtin("swap-2")
    s = dataclasses.replace(s, starts=s.starts + [[0, 1.0], [0, -1.0]])  # lanes apart: a feasible plan
    spy = _SpyPlanner()
    rep = run_closed_loop(s, spy, LoopConfig(replan_period=1.0, time_limit=4.0)).report
    assert len(spy.calls) >= 3 and spy.calls[0][1] is None
    for k in range(1, len(spy.calls)):
        prev_scn, _ = spy.calls[k - 1]
        _, prior = spy.calls[k]
        shift = rep["replans"][k]["plan_index_shift"]
        assert np.allclose(prior.trajectory, shifted_remainder(_line(prev_scn), shift, 60))
        assert 0 < min(shift) and max(shift) < 60
        assert prior.anchored is False  # (free space: only a map's replans keep to the remainder)
    assert all(r["mode_change"] is False for r in rep["replans"])


class _SeededPlanner:
    """Seed 0: both robots straight through each other (refused by the check); any other seed: the
    second robot 1 m aside first (feasible). Records the seeds asked for."""

    name = "seeded"
    loop_hints = LoopHints(uses_prior=True)

    def __init__(self):
        self.seeds = []

    def plan(self, scenario, seed=0, prior=None):
        self.seeds.append(seed)
        line = _line(scenario)
        if seed != 0 and scenario.n_robots == 2:
            line[1, 1:-1, 1] += np.sin(np.linspace(0, np.pi, 60))[1:-1] * 1.5
        return Plan(positions=line, dt=0.1)


def test_a_refused_replan_is_tried_again_with_another_seed():
    """From an unchanged state the same seed is the same plan, refused again (swap-32's first plan, for 60 s)."""
    spy = _SeededPlanner()
    rep = run_closed_loop(builtin("swap-2"), spy, LoopConfig(time_limit=20.0)).report
    assert spy.seeds[:2] == [0, 1] and rep["closed_loop"]["rejected_infeasible"][0]["time_s"] == 0.0
    assert rep["success"] and rep["execution"]["robot_robot_contacts"] == 0


def test_robots_already_at_their_goals_end_the_loop_at_once():
    s = builtin("swap-2")
    s = dataclasses.replace(s, starts=s.goals.copy())
    spy = _SpyPlanner()
    result = run_closed_loop(s, spy, LoopConfig(time_limit=5.0))
    rep = result.report
    assert rep["success"] and not spy.calls and rep["closed_loop"]["replans"] == 0
    assert result.first_plan is None and result.replans == [] and "plan" not in rep


# ---------------------------------------------------------------- events: schema


def test_old_scenario_files_load_unchanged(tmp_path):
    f = tmp_path / "old.yaml"
    f.write_text(yaml.safe_dump(BASE))
    s = load_scenario(f)
    assert s.events == () and "events" not in s.to_dict()
    assert scenario_from_dict(s.to_dict()).to_dict() == s.to_dict()


def test_events_parse_sorted_and_round_trip():
    s = scenario_from_dict(
        _with_events(
            {"type": "stop", "time": 3.0, "robot": 1},
            {"type": "push", "time": 2.0, "robot": 1, "dv": [0.0, 1.5]},
            {"type": "speed_limit", "time": 1.0, "robot": 0, "v_max": 0.3},
            {
                "type": "obstacle",
                "time": 2.0,
                "obstacle": {"type": "circle", "center": [0, 1], "radius": 0.3},
            },
        )
    )
    assert [e.type for e in s.events] == ["speed_limit", "push", "obstacle", "stop"]
    assert scenario_from_dict(s.to_dict()).to_dict() == s.to_dict()


@pytest.mark.parametrize(
    "event, words",
    [
        ({"type": "push", "time": -1, "robot": 0, "dv": [1, 0]}, "events[0].time"),
        ({"type": "push", "time": 1, "robot": 5, "dv": [1, 0]}, "events[0].robot"),
        ({"type": "teleport", "time": 1, "robot": 0}, "events[0].type"),
        ({"type": "stop", "time": 1, "robot": 0, "why": "x"}, "unknown key 'why'"),
        ({"type": "push", "time": 1, "robot": 0}, "missing 'dv'"),
        ({"type": "speed_limit", "time": 1, "robot": 0, "v_max": 0}, "events[0].v_max"),
        (
            {"type": "obstacle", "time": 1, "obstacle": {"type": "circle", "center": [2, 0], "radius": 0.5}},
            "covers robots[0].goal",
        ),
    ],
)
def test_bad_events_are_one_line_user_errors(event, words):
    with pytest.raises(UserError) as e:
        scenario_from_dict(_with_events(event))
    assert words in str(e.value) and "\n" not in str(e.value)


def test_cli_bad_event_exits_2_with_one_line(tmp_path, capsys):
    from simplan.cli import main

    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_with_events({"type": "push", "time": 1, "robot": 9, "dv": [1, 0]})))
    assert main(["run", str(f), "--planner", "straight", "--closed-loop"]) == 2
    err = capsys.readouterr().err.strip()
    assert "events[0].robot" in err and len(err.splitlines()) == 1


# ---------------------------------------------------------------- events: physics


def test_push_stop_speed_limit_and_appearing_obstacle_in_physics():
    s = scenario_from_dict(
        _with_events(
            {"type": "push", "time": 0.5, "robot": 1, "dv": [0.0, 1.0]},
            {
                "type": "obstacle",
                "time": 1.0,
                "obstacle": {"type": "circle", "center": [0.5, 0.0], "radius": 0.3},
            },
            {
                "type": "obstacle",
                "time": 0.2,
                "obstacle": {"type": "circle", "center": [-2.0, 2.0], "radius": 0.3},
            },
        )
    )
    ref = time_plan(Plan(positions=_line(s), dt=0.1), s.limits)
    ex = execute(s, ref)
    log = {(e["type"], e["time"]): e for e in ex.events}
    assert log[("obstacle", 0.2)]["applied"] is False and "robot 1" in log[("obstacle", 0.2)]["warning"]
    assert log[("obstacle", 1.0)]["applied"] and log[("push", 0.5)]["applied"]
    # appearing obstacles are geoms in event-time order: obstacle0 (t = 0.2, skipped), obstacle1 (t = 1.0)
    assert any(c.b == "obstacle1" and c.a == "robot0" for c in ex.contacts)  # robot 0 runs into it
    assert not any(c.b == "obstacle0" for c in ex.contacts)  # the skipped one never appeared

    s2 = scenario_from_dict(
        _with_events(
            {"type": "stop", "time": 1.0, "robot": 0},
            {"type": "speed_limit", "time": 0.0, "robot": 1, "v_max": 0.2},
        )
    )
    sim = Simulation(s2)
    sim.follow(time_plan(Plan(positions=_line(s2), dt=0.1), s2.limits))
    sim.run_until(1.0)
    held = sim.positions()[0]
    sim.run_until(4.0)
    assert np.linalg.norm(sim.positions()[0] - held) < 0.02
    assert sim.positions()[1, 0] - (-2.0) < 0.2 * 4.0 + 0.05  # never faster than its limit


def test_closed_loop_plans_around_a_stopped_robot():
    s = scenario_from_dict(_with_events({"type": "stop", "time": 0.0, "robot": 1}))
    spy = _SpyPlanner()
    rep = run_closed_loop(s, spy, LoopConfig(time_limit=2.0)).report
    scn, _ = spy.calls[-1]
    assert scn.n_robots == 1 and any(np.allclose(o.center, [-2, 2]) for o in scn.obstacles)
    assert rep["closed_loop"]["stopped_robots"] == [1]


# ---------------------------------------------------------------- diffusion in the loop


def _planner():
    from planners.diffusion.planner import DiffusionPlanner

    return DiffusionPlanner(preset="fast", weights=os.environ.get("SIMPLAN_TEST_WEIGHTS"))


@pytest.mark.slow
def test_push_that_causes_a_contact_open_loop_is_survived_closed_loop():
    """swap-2, fast preset: robot 0 is shoved (3–4 m/s) toward robot 1 shortly before their closest
    approach. Open loop PD drags it back into robot 1; the closed loop (replanning right after the
    event, the safety filter at control rate) lets both replan without touching. Push time and direction
    come from the open-loop execution itself. (Without the filter this passed only by luck: replanning
    alone survives 1–2 of 10 pushes toward a neighbour, docs/closed_loop.md; it has failed since 0bde11e.)"""
    planner = _planner()
    s0 = builtin("swap-2")
    plan = planner.plan(s0, seed=0)
    ref = time_plan(plan, s0.limits)
    ex = execute(s0, ref)
    d = np.linalg.norm(ex.positions[0] - ex.positions[1], axis=-1)
    closest = ex.times[int(d.argmin())]
    # The first push (lead time before closest approach, strength) that does cause a contact open loop;
    # the search is deterministic, and the test fails if no push in it does.
    for lead, strength in ((0.6, 3.0), (0.4, 3.0), (0.3, 4.0), (0.2, 4.0), (0.1, 4.0)):
        k = int(np.searchsorted(ex.times, closest - lead))
        toward = ex.positions[1, k] - ex.positions[0, k]
        push = Event(
            "push",
            float(round(ex.times[k], 2)),
            robot=0,
            dv=tuple(strength * toward / np.linalg.norm(toward)),
        )
        s = dataclasses.replace(s0, events=(push,))
        open_loop = execute(s, ref)
        if open_loop.robot_robot_contacts >= 1:
            break
    assert open_loop.robot_robot_contacts >= 1, "premise: some push causes a contact open loop"
    rep = run_closed_loop(s, planner, LoopConfig(time_limit=50.0, replan_on_events=True, safety_filter=True)).report
    assert rep["execution"]["robot_robot_contacts"] == 0
    assert rep["success"], rep["closed_loop"]


def test_a_replan_takes_a_prior_as_long_as_the_last_plan():
    """On a map the planner follows a long prior plan, so its plans have more waypoints than the model's
    horizon; the closed loop hands that plan's remainder back as the next prior. plan() refused any prior
    but the model's 60 waypoints, so every closed loop on a map ended at its first replan (fifteenth
    session: `simplan run b-door-1.6-6.yaml --closed-loop` → "prior: expected trajectory (6, 60, 2)")."""
    planner = _planner()
    s = builtin("swap-2")
    traj = _line(s, 64)
    plan = planner.plan(s, seed=0, prior=masked_prior(traj, 64))
    assert plan.positions.shape == (2, 64, 2) and check_plan(plan.positions, s, plan.dt)["feasible"]
    for bad, words in ((_line(s, 62), "multiple of 4"), (np.full((2, 64, 2), np.nan), "NaN"), (traj[:1], "(2, T, 2)")):
        with pytest.raises(UserError, match=words.replace("(", r"\(").replace(")", r"\)")):
            planner.plan(s, seed=0, prior=masked_prior(bad, 60))


class _CuttingPlanner(_SpyPlanner):
    """Given a prior, plans straight through whatever is in the way (a replan held to a remainder that
    cuts an obstacle); without one, straight unless an obstacle touches the line, then around it."""

    def plan(self, scenario, seed=0, prior=None):
        self.calls.append((scenario, prior))
        line = _line(scenario)
        if prior is not None or len(scenario.obstacles) == 0:
            return Plan(positions=line, dt=0.1)
        if check_plan(line, scenario, 0.1)["feasible"]:
            return Plan(positions=line, dt=0.1)
        a, b = scenario.starts[0], scenario.goals[0]
        via = np.array([0.5, -1.5])  # below the obstacles these tests put at (0.5, 0) and (0.5, 1.5)
        up, down = np.linspace(0, 1, 30)[:, None], np.linspace(0, 1, 31)[1:, None]
        legs = np.r_[a + up * (via - a), via + down * (b - via)]
        return Plan(positions=legs[None, :60], dt=0.1)


def _one_robot(*events, obstacles=()):
    robot = {"start": [-2.5, 0], "goal": [3.0, 0]}
    return scenario_from_dict({"name": "t", "robots": [robot], "obstacles": list(obstacles), "events": list(events)})


def test_a_refused_replan_whose_remainder_is_blocked_is_made_again_without_the_prior():
    """An obstacle appears on the last plan's remainder: the replan held to it cuts the obstacle and is
    refused; the loop then plans once more without the prior and follows that plan around it (before,
    it kept the blocked reference: on a door map a robot that failed in the door left every replan
    cutting a wall, 89 refused, docs/closed_loop_maps.md)."""
    disc = {"type": "circle", "center": [0.5, 0.0], "radius": 0.3}
    appear = {"type": "obstacle", "time": 1.0, "obstacle": disc}
    spy = _CuttingPlanner()
    rep = run_closed_loop(_one_robot(appear), spy, LoopConfig(time_limit=12.0, replan_on_events=True)).report
    cl = rep["closed_loop"]
    fresh = [r for r in rep["replans"] if r["fresh_plan"]]
    assert fresh and fresh[0]["time_s"] >= 1.0 and cl["fresh_plans"] == len(fresh)
    # each fresh plan is a prior-less call right after a call with the prior
    priors = [p is not None for _, p in spy.calls]
    assert sum(1 for a, b in zip(priors, priors[1:]) if a and not b) == len(fresh)
    assert rep["success"] and rep["execution"]["robot_obstacle_contacts"] == 0


def test_a_refused_replan_whose_remainder_is_clear_is_not_made_again():
    """The same refusal where nothing changed on the remainder (a map obstacle only the replan cuts): the
    loop keeps following the last plan, no second call."""
    wall = {"type": "circle", "center": [0.5, 1.5], "radius": 0.3}
    spy = _CuttingPlanner()

    def cutting(scenario, seed=0, prior=None):  # replans with the prior bulge through the map's obstacle
        plan = _CuttingPlanner.plan(spy, scenario, seed, prior)
        if prior is None or scenario.starts[0, 0] > 0.8:  # (until the robot is past it)
            return plan
        bulge = plan.positions.copy()
        bulge[0, :, 1] += 1.5 * np.sin(np.linspace(0, np.pi, bulge.shape[1]))
        return Plan(positions=bulge, dt=0.1)

    spy.plan = cutting
    rep = run_closed_loop(_one_robot(obstacles=[wall]), spy, LoopConfig(time_limit=12.0)).report
    assert rep["closed_loop"]["rejected_infeasible"] and rep["closed_loop"]["fresh_plans"] == 0
    assert [p is None for _, p in spy.calls].count(True) == 1  # only the first plan had no prior
    assert all(p.anchored for _, p in spy.calls[1:])  # a map's replans keep to the remainder
    assert rep["success"]


@pytest.mark.slow
def test_a_robot_that_fails_in_the_door_does_not_hold_the_others_back():
    """b-door-1.6-6 (a map-benchmark file, default planner, safety filter on): robot 1 fails at t = 3 s in
    the door. Every replan held to the last plan's remainder cut a wall and was refused (89 of 90), and
    the others stayed behind it until the 90 s limit: 3 of 5 working robots at their goals (fifteenth
    session, docs/closed_loop_maps.md). Planned afresh where that remainder is blocked, all 5 arrive."""
    from pathlib import Path

    from planners.diffusion.planner import DiffusionPlanner
    from simplan.events import parse_events

    base = load_scenario(str(Path(__file__).parents[1] / "scripts" / "maps" / "scenarios" / "b-door-1.6-6.yaml"))
    s = dataclasses.replace(base, events=parse_events([{"type": "stop", "time": 3.0, "robot": 1}], "stop", 6))
    config = LoopConfig(time_limit=90.0, replan_on_events=True, safety_filter=True)
    rep = run_closed_loop(s, DiffusionPlanner(weights=os.environ.get("SIMPLAN_TEST_WEIGHTS")), config).report
    cl, ex = rep["closed_loop"], rep["execution"]
    assert rep["success"] and cl["working_robots_reached"] == 5, cl
    assert ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0
    assert cl["fresh_plans"] >= 1


def test_a_long_plans_remainder_guides_every_waypoint():
    """On a map the planner's plans follow a long prior plan (more than the model's 60 waypoints); a
    remainder guiding 60 of them left replans free to cut the walls between (docs/closed_loop_maps.md)."""
    from simplan.loop import _remainder_prior

    s = builtin("swap-2")
    plan = Plan(positions=_line(s, 64), dt=0.1)
    ref = time_plan(plan, s.limits)
    prior, shift = _remainder_prior((plan, [0, 1], ref, 0.0), 0.5, ref.sample(0.5)[0], s.goals, [0, 1], 1.0)
    assert prior.trajectory.shape == (2, 64, 2) and prior.mask.all() and (shift > 0).all()


def test_a_remainder_is_held_as_a_route_only_where_it_clears_the_obstacles():
    from planners.diffusion.planner import _clear_route

    s = scenario_from_dict({**BASE, "obstacles": [{"type": "circle", "center": [0.0, 1.0], "radius": 0.3}]})
    clear = masked_prior(_line(s), 60)
    assert _clear_route(clear, s)
    blocked = dataclasses.replace(s, obstacles=s.obstacles + (Circle((0.0, 0.0), 0.3),))
    assert not _clear_route(clear, blocked)  # robot 0's remainder runs through the new disc


def test_a_robot_parked_at_its_goal_is_a_full_size_obstacle_one_running_in_the_planners_disc():
    """A parked robot stays: seen as a 0.1 m disc, a replan threaded a gap beside it that the robot and its
    safety filter could not pass (docs/closed_loop_maps.md, seventeenth session); a remainder through it
    is blocked, so a refused replan is made afresh."""
    from simplan.loop import _remainder_blocked, _sub_scenario

    s = scenario_from_dict(
        {"name": "t", "robots": [{"start": [-2, 0], "goal": [2, 0]}, {"start": [0, 2], "goal": [0, 0.05]},
                                 {"start": [3, 3], "goal": [3, 4]}]}
    )  # fmt: skip
    sim = Simulation(s)
    pos = np.array([[-2.0, 0.0], [0.0, 0.02], [3.0, 3.6]])  # robot 1 at its goal, robot 2 0.4 m short
    sub = _sub_scenario(s, sim, 0.0, pos, [0], {1, 2}, s.limits, LoopHints(captured_radius=0.1))
    discs = [(tuple(round(c, 2) for c in o.center), o.radius) for o in sub.obstacles]
    assert discs == [((0.0, 0.02), s.robot_radius), ((3.0, 3.6), 0.1), ((3.0, 4.0), 0.1)]
    through = _line(dataclasses.replace(s, starts=pos[:1], goals=s.goals[:1]))  # robot 0 straight through it
    assert _remainder_blocked(through, 0.1, sub, s, sim, pos, {1, 2})
    assert not _remainder_blocked(through + [0.0, -1.0], 0.1, sub, s, sim, pos, {1, 2})
    assert not _remainder_blocked(through, 0.1, sub, s, sim, pos, {2})  # (robot 1 not captured: no disc)
