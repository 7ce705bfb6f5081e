"""The CBF safety filter: exact QP, pass-through when nothing is close, and in real MuJoCo it turns
collisions (a shove, a reference straight through a neighbour, a wall) into near misses."""

import json
from dataclasses import replace

import numpy as np
import pytest

from controllers.safety import SafetyFilter, _solve_qp
from planners.straight import StraightPlanner
from simplan.events import Event
from simplan.geometry import Box, Circle, ObstacleField
from simplan.outcome import success
from simplan.plan import Plan
from simplan.registry import make_planner
from simplan.scenario import Scenario, builtin
from simplan.sim import execute
from simplan.timing import time_plan

F = SafetyFilter().resolved(0.3)  # a_max = 0.9 · 80 N / 10 kg = 7.2 m/s²
DS = 2 * 0.3 + F.margin


def pair_bound(f, p, v, alpha):
    """The whole pair bound c of n·(u_i − u_j) ≥ c, written out from the paper's formula."""
    dp, dv = p[0] - p[1], v[0] - v[1]
    d = np.linalg.norm(dp)
    rate = dp @ dv / d
    h = np.sqrt(2 * alpha * (d - DS)) + rate
    hdot_free = alpha * rate / np.sqrt(2 * alpha * (d - DS)) + (dv @ dv - rate**2) / d
    return dp / d, -f.gamma * h**3 - hdot_free, h


# ---------------------------------------------------------------- unit


def test_config_resolves_from_the_robots_and_rejects_nonsense():
    assert F.a_max == pytest.approx(7.2) and F.robot_radius == 0.3
    assert SafetyFilter(a_max=3.0).resolved(0.5).a_max == 3.0
    with pytest.raises(ValueError):
        SafetyFilter().filter(np.zeros((2, 2)), np.zeros((2, 2)), np.zeros((2, 2)))  # not resolved
    with pytest.raises(ValueError):
        SafetyFilter(gamma=0.0)


@pytest.mark.parametrize("case", ["far", "close-but-separating", "passing"])
def test_no_active_constraint_returns_the_nominal_bit_identical(case):
    rng = np.random.default_rng(1)
    if case == "far":
        pos = np.array([[-5.0, 0.0], [5.0, 0.0], [0.0, 5.0]])
        vel = rng.normal(size=(3, 2))
    elif case == "close-but-separating":
        pos, vel = np.array([[-0.45, 0.0], [0.45, 0.0], [0.0, 2.0]]), np.array([[-1.0, 0], [1.0, 0], [0, 0]])
    else:  # lanes 0.7 m apart, meeting at 1 m/s each
        pos, vel = np.array([[-0.05, 0.0], [0.05, 0.7], [4.0, 4.0]]), np.array([[1.0, 0], [-1.0, 0], [0, 0]])
    u = rng.normal(scale=1.5, size=(3, 2))
    before = u.copy()
    res = F.solve(pos, vel, u, ObstacleField([Circle((0.0, -3.0), 0.5)]))
    assert not res.changed.any() and not res.infeasible.any()
    assert res.acc.tobytes() == before.tobytes()
    if case != "far":
        assert np.isfinite(res.h_min[:2]).all() and (res.h_min[:2] > 0).all()  # evaluated one by one


def test_head_on_pair_is_pushed_apart_within_the_half_planes_and_the_authority():
    pos, vel = np.array([[-0.4, 0.0], [0.4, 0.0]]), np.array([[1.0, 0.0], [-1.0, 0.0]])
    u_nom = np.array([[2.0, 0.3], [-2.0, 0.1]])  # the plan still drives them together
    res = F.solve(pos, vel, u_nom)
    acc = res.acc
    assert res.changed.all() and not res.infeasible.any()
    assert acc[0, 0] < 0 < acc[1, 0]  # both brake: they are pushed apart
    n, c, h = pair_bound(F, pos, vel, 2 * F.a_max)
    assert 0 < h < 0.2 and res.h_min == pytest.approx([h, h])
    assert n @ acc[0] >= c / 2 - 1e-9 and -n @ acc[1] >= c / 2 - 1e-9  # each robot's half
    assert n @ (acc[0] - acc[1]) >= c - 1e-9  # so the pair constraint holds
    assert np.linalg.norm(acc, axis=1).max() <= F.a_max + 1e-9
    # closing at 4 m/s from 1 m: beyond the authority (h < 0, QP infeasible) → brake flat out along n
    res = F.solve(np.array([[-0.5, 0.0], [0.5, 0.0]]), np.array([[2.0, 0.0], [-2.0, 0.0]]), u_nom)
    assert res.infeasible.all() and (res.h_min < 0).all()
    assert res.acc == pytest.approx(np.array([[-F.a_max, 0.0], [F.a_max, 0.0]]))


def test_the_quick_slack_bound_never_hides_an_active_constraint(monkeypatch):
    rng = np.random.default_rng(2)
    cases = []
    for _ in range(300):
        n = int(rng.integers(2, 8))
        pos = rng.uniform(-1, 1, (n, 2)) * rng.uniform(0.5, 4)
        vel, u = rng.normal(scale=rng.uniform(0, 2), size=(n, 2)), rng.normal(scale=3, size=(n, 2))
        skip = {0} if rng.random() < 0.3 else None
        res = F.solve(pos, vel, u, skip=skip)
        cases.append((pos, vel, u, skip, res))
    monkeypatch.setattr(SafetyFilter, "_all_slack", lambda *a: False)  # always evaluate every row
    screened = 0
    for pos, vel, u, skip, res in cases:
        full = F.solve(pos, vel, u, skip=skip)
        assert (full.acc == res.acc).all() and (full.changed == res.changed).all()
        screened += np.isinf(res.h_min).all() and np.isfinite(full.h_min).any()
    assert screened > 20  # the bound did settle a good share of them


def test_the_qp_is_exact_against_a_general_solver():
    from scipy.optimize import minimize

    rng = np.random.default_rng(0)
    r, checked = 7.2, 0
    for _ in range(200):
        k = int(rng.integers(1, 5))
        ang = rng.uniform(0, 2 * np.pi, k)
        a = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        b = rng.uniform(-6, 5, k)
        u0 = rng.uniform(-9, 9, 2)
        if (a @ u0 >= b).all():
            continue
        rows = [(ax, ay, bb, False, 0.0) for (ax, ay), bb in zip(a, b)]
        ux, uy, fallback = _solve_qp(rows, *u0, r)
        u = np.array([ux, uy])
        assert np.isfinite(u).all() and np.linalg.norm(u) <= r + 1e-9
        cons = [{"type": "ineq", "fun": lambda x, a=a, b=b: a @ x - b}]
        cons.append({"type": "ineq", "fun": lambda x: r * r - x @ x})
        ref = minimize(lambda x, u0=u0: ((x - u0) ** 2).sum(), np.zeros(2), constraints=cons, method="SLSQP")
        ref_ok = ref.success and (a @ ref.x >= b - 1e-6).all() and ref.x @ ref.x <= r * r + 1e-6
        if fallback:  # infeasible: no feasible point exists, the general solver finds none either
            assert not ref_ok
            continue
        assert (a @ u >= b - 1e-7).all()
        if ref_ok:
            assert np.linalg.norm(u - u0) <= np.linalg.norm(ref.x - u0) + 1e-5
            checked += 1
    assert checked > 50


def test_infeasible_and_degenerate_cases_never_give_nan():
    cases = [
        (np.array([[0.0, 0.0], [0.0, 0.0]]), np.zeros((2, 2))),  # coincident centres, at rest
        (np.array([[0.0, 0.0], [0.5, 0.0]]), np.array([[1.0, 0.0], [-1.0, 0.0]])),  # inside the margin
        (np.array([[0.0, 0.0], [DS, 0.0]]), np.zeros((2, 2))),  # exactly at the margin
        (np.array([[0.0, 0.0], [DS + 1e-12, 0.0]]), np.array([[3.0, 0.0], [0.0, 0.0]])),  # h ≪ 0
        (
            np.array([[0.0, 0.0], [0.8, 0.0], [0.4, 0.6], [0.4, -0.6]]),
            np.array([[5.0, 0], [0, 0], [0, 0], [0, 0]]),
        ),
    ]
    field = ObstacleField([Circle((0.0, 0.0), 0.2), Box((0.4, 0.0), (0.1, 0.1))])  # centres inside too
    for pos, vel in cases:
        for obstacles in (None, field):
            res = F.solve(pos, vel, np.zeros_like(pos), obstacles)
            assert np.isfinite(res.acc).all()
            assert np.linalg.norm(res.acc, axis=1).max() <= F.a_max + 1e-9
            assert not np.isnan(res.h_min).any()
    acc, changed = F.filter(*cases[0], np.zeros((2, 2)))
    assert changed.all() and acc[0] @ acc[1] < 0  # the coincident pair splits in opposite directions
    acc, _ = F.filter(*cases[1], np.zeros((2, 2)))
    assert acc[0] == pytest.approx([-F.a_max, 0]) and acc[1] == pytest.approx([F.a_max, 0])  # max separation


@pytest.mark.parametrize(
    "obstacle", [Box((1.0, 0.0), (0.2, 4.0)), Circle((1.0, 0.0), 0.3)], ids=["wall", "circle"]
)
def test_robot_moving_toward_an_obstacle_is_braked(obstacle):
    pos, vel, u_nom = np.array([[0.0, 0.0]]), np.array([[2.5, 0.0]]), np.array([[1.0, 0.5]])
    acc, changed = F.filter(pos, vel, u_nom, ObstacleField([obstacle]))
    assert changed[0] and acc[0, 0] < -5.0  # hard braking away from the obstacle
    acc2, changed2 = F.filter(pos, -vel, u_nom, ObstacleField([obstacle]))  # moving away: untouched
    assert not changed2.any() and (acc2 == u_nom).all()


def test_a_stopped_robot_is_a_static_obstacle_the_other_avoids_alone():
    pos, vel = np.array([[-0.9, 0.0], [0.0, 0.0]]), np.array([[1.6, 0.0], [0.0, 0.0]])
    u_nom = np.array([[1.0, 0.0], [-3.0, 0.0]])
    shared, _ = F.filter(pos, vel, u_nom)
    alone, changed = F.filter(pos, vel, u_nom, skip={1})
    assert not changed[1] and (alone[1] == u_nom[1]).all()  # the stopped robot is not filtered
    assert alone[0, 0] < shared[0, 0] < 0  # and the other brakes harder than with a partner to share
    n, c, _ = pair_bound(F, pos, vel, F.a_max)
    assert n @ alone[0] >= c - 1e-9  # the whole constraint on robot 0


# ---------------------------------------------------------------- physics (real MuJoCo)


def _hold(scenario, seconds=2.0):
    """A reference that keeps every robot at its start."""
    pos = np.repeat(np.asarray(scenario.starts, float)[:, None], 20, axis=1)
    return time_plan(Plan(positions=pos, dt=seconds / 19), scenario.limits)


def _straight(starts, goals, obstacles=()):
    s = Scenario("t", np.array(starts, float), np.array(goals, float), 0.3, tuple(obstacles))
    return s, time_plan(StraightPlanner().plan(s), s.limits)


def test_a_shove_toward_a_neighbour_collides_without_the_filter_not_with_it():
    # 3 m/s toward a robot 1 m away (0.4 m of free space): the PD alone, braking at its full 8 m/s²,
    # needs 0.56 m; with the filter the neighbour dodges too. (At 1.5 m the PD alone already stops in time.)
    s = Scenario("push", np.array([[-1.0, 0.0], [0.0, 0.0]]), np.array([[-1.0, 0.0], [0.0, 0.0]]))
    s = replace(s, events=(Event("push", 0.5, robot=0, dv=(3.0, 0.0)),))
    off = execute(s, _hold(s), settle_s=1.0)
    on = execute(s, _hold(s), settle_s=1.0, safety=SafetyFilter())
    assert off.robot_robot_contacts == 1
    assert on.contacts == [] and success({"execution": on.to_dict()}) and on.min_robot_distance_m > 0.6
    sf = on.to_dict()["safety_filter"]
    assert sf["enabled"] and sf["interventions"][1] > 0  # robot 1 dodged
    assert sf["interventions"][0] == 0  # robot 0's own PD was already braking harder than needed
    assert 0 < min(sf["min_barrier"]) < 0.5 and sf["a_max"] == pytest.approx(7.2)
    assert "safety_filter" not in off.to_dict()  # off: the report is exactly as before
    json.dumps(on.to_dict())


def test_a_reference_through_a_neighbour_becomes_a_pass():
    # robot 1 holds 0.1 m off robot 0's line; robot 0's reference runs straight through it
    s, ref = _straight([[-3, 0], [0, 0.1]], [[3, 0], [0, 0.1]])
    off = execute(s, ref, settle_s=0.5)
    on = execute(s, ref, settle_s=0.5, safety=SafetyFilter())
    assert off.robot_robot_contacts == 1
    assert on.contacts == [] and success({"execution": on.to_dict()})  # robot 1 steps aside, robot 0 slides past
    assert on.min_robot_distance_m > 0.6


def test_a_plan_through_a_wall_stops_short_of_it():
    s, ref = _straight([[-3, 0]], [[3, 0]], [Box((0.0, 0.0), (0.4, 6.0))])
    off = execute(s, ref, settle_s=0.2)
    on = execute(s, ref, settle_s=0.2, safety=SafetyFilter())
    assert off.robot_obstacle_contacts >= 1
    assert on.contacts == [] and on.min_obstacle_clearance_m > 0.3
    assert not on.reached[0]  # the filter keeps it safe, it does not plan around


def test_appeared_obstacles_and_stopped_robots_are_respected_in_physics():
    # robot 1 fails at once at (0, 0) on robot 0's line; an obstacle appears on robot 2's line at 1 s
    s, ref = _straight([[-3, 0], [0, 0], [-3, 2]], [[3, 0], [0, 0], [3, 2]])
    appear = Event("obstacle", 1.0, obstacle=Circle((0.5, 2.0), 0.3))
    s = replace(s, events=(Event("stop", 0.0, robot=1), appear))
    off = execute(s, ref, settle_s=0.2)
    on = execute(s, ref, settle_s=0.2, safety=SafetyFilter())
    assert {(c.a, c.b) for c in off.contacts} >= {("robot0", "robot1"), ("robot2", "obstacle0")}
    assert on.contacts == []
    sf = on.safety_filter
    assert sf["interventions"][1] == 0 and sf["interventions"][0] > 0 and sf["interventions"][2] > 0


def test_a_collision_free_plan_executes_identically_with_the_filter_on():
    s = builtin("swap-4")
    ref = time_plan(make_planner("orca-bias").plan(s, seed=0), s.limits)
    off = execute(s, ref)
    on = execute(s, ref, safety=SafetyFilter())
    assert success({"execution": off.to_dict()}) and success({"execution": on.to_dict()})
    assert np.array_equal(off.positions, on.positions)  # bit-identical trajectories
    assert on.safety_filter["total_interventions"] == 0


# ---------------------------------------------------------------- CLI and closed loop


def test_cli_flag_records_the_filter_in_report_json(tmp_path):
    from simplan.cli import main

    out = tmp_path / "run"
    # straight swap-2 is head-on: with the filter no contact, but they block each other (exit 1)
    assert main(["run", "swap-2", "--planner", "straight", "--safety-filter", "--out", str(out)]) == 1
    rep = json.loads((out / "report.json").read_text())
    ex = rep["execution"]
    assert ex["robot_robot_contacts"] == 0 and ex["safety_filter"]["enabled"]
    assert ex["safety_filter"]["total_interventions"] > 0
    plan = tmp_path / "p.npz"
    assert main(["plan", "swap-2", "--planner", "straight", "-o", str(plan)]) == 0
    out2 = tmp_path / "exec"
    assert main(["execute", "swap-2", str(plan), "--out", str(out2)]) == 1
    assert "safety_filter" not in json.loads((out2 / "report.json").read_text())["execution"]


def test_closed_loop_passes_the_filter_to_its_simulation():
    from simplan.loop import LoopConfig, run_closed_loop

    s = builtin("swap-2")
    rep = run_closed_loop(s, StraightPlanner(), LoopConfig(time_limit=1.5, safety_filter=True)).report
    assert rep["execution"]["safety_filter"]["enabled"]
    off = run_closed_loop(s, StraightPlanner(), LoopConfig(time_limit=0.5)).report
    assert "safety_filter" not in off["execution"]


def test_closed_loop_cli_has_the_filter_on_unless_told_off(tmp_path):
    from simplan.cli import main

    for flags, enabled in (([], True), (["--no-safety-filter"], False)):
        out = tmp_path / f"cl{len(flags)}"
        args = ["run", "swap-2", "--planner", "straight", "--closed-loop", "--time-limit", "1.0"]
        main(args + flags + ["--out", str(out)])
        ex = json.loads((out / "report.json").read_text())["execution"]
        assert ("safety_filter" in ex) is enabled


def test_pair_avoidable_matches_the_braking_distance():
    from controllers.safety import pair_avoidable

    # head-on, centres 1.0 m apart, contact at 0.6 m: 0.4 m of room; both braking at 7.2 m/s² (14.4 m/s²
    # relative) stop a closing speed v within v² / 28.8 m
    r = np.array([1.0, 0.0])
    assert pair_avoidable(r, np.array([-3.0, 0.0]), 7.2, 0.6)  # 0.31 m < 0.4 m
    assert not pair_avoidable(r, np.array([-4.0, 0.0]), 7.2, 0.6)  # 0.56 m > 0.4 m
    assert pair_avoidable(r, np.array([0.0, 3.0]), 7.2, 0.6)  # passing, not closing
    assert not pair_avoidable(np.array([0.5, 0.0]), np.zeros(2), 7.2, 0.6)  # already touching
