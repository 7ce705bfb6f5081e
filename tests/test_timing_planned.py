"""Planned timing (simplan/timing/planned.py): a plan that meets the limits on its own clock is executed on
that clock, rest to rest, proven; one that does not is refused and slowed by the other timings."""

import numpy as np

import simplan
from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import time_plan

LIMITS = Limits(v_max=1.0, a_max=2.0, j_max=10.0)


def minimum_jerk_pair(seconds: float = 12.0, dt: float = 0.1, length: float = 6.0) -> Plan:
    """Two robots side by side 0.8 m apart (so they interact all the way), each 6 m along x on a
    minimum-jerk profile in `seconds` (peak speed 1.875 × length / seconds, at rest at both ends): on its own
    clock within the limits; the team timing's ramps make it slower than that clock."""
    u = np.linspace(0.0, 1.0, round(seconds / dt) + 1)
    s = length * (10 * u**3 - 15 * u**4 + 6 * u**5) - length / 2
    a = np.stack([s, 0 * s], -1)
    b = np.stack([s, 0 * s + 0.8], -1)
    return Plan(np.stack([a, b]), dt)


def test_a_plan_feasible_on_its_own_clock_is_executed_on_it_rest_to_rest_and_proven():
    plan = minimum_jerk_pair()
    ref = time_plan(plan, LIMITS, timing="planned")
    assert ref.method == "planned" and ref.info["fallback"] is None and ref.stretch == 1.0
    proof = ref.info["proof"]
    assert proof["ok"] and max(proof["limit_ratios"].values()) <= 1.0 + 1e-3
    assert proof["min_distance_m"] >= proof["plan_min_distance_m"] - proof["distance_tolerance_m"]
    # exactly the plan's clock: its makespan, its positions at its waypoint times
    assert abs(ref.finish_times().max() - plan.seconds) <= ref.control_dt + 1e-9
    k = np.round(np.arange(plan.horizon) * plan.dt / ref.control_dt).astype(int)
    assert np.abs(ref.positions[:, k] - plan.positions).max() <= 0.015 + 1e-9
    # at rest at both ends (what the controllers start from and stop at)
    for x in (ref.velocities, ref.accelerations):
        assert np.abs(x[:, [0, -1]]).max() < 1e-9
    np.testing.assert_allclose(ref.positions[:, -1], plan.positions[:, -1], atol=1e-12)
    # the team timing ramps its own phase: slower than the plan's clock here, so the best clock is this one
    team = time_plan(plan, LIMITS, timing="team")
    assert team.finish_times().max() >= ref.finish_times().max() + 0.1
    release = time_plan(plan, LIMITS, timing="release")
    assert release.method == "planned" and release.info["fallback"] is None
    # the default's per-robot search has to beat that clock or it is not used
    default = time_plan(plan, LIMITS, timing="robots")
    assert default.info["proof"]["ok"] and default.method in ("planned", "robots")
    assert default.finish_times().max() <= ref.finish_times().max() + 1e-9


def test_a_plan_too_fast_for_its_own_clock_is_refused_and_slowed():
    # 4 m in 0.2 s (20 m/s against 1 m/s): not on its own clock; the fallback slows it to the limits
    t = np.linspace(0.0, 1.0, 3)[:, None]
    a = np.array([-2.0, 0.0]) + t * np.array([4.0, 0.0])
    b = np.array([2.0, 2.0]) + t * np.array([-4.0, 0.0])
    plan = Plan(np.stack([a, b]), 0.1)
    ref = time_plan(plan, LIMITS, timing="planned")
    assert ref.method in ("team", "release") and "own clock" in ref.info["fallback"]
    assert ref.info["proof"]["ok"] and ref.finish_times().max() > 20 * plan.seconds
    # the minimum-jerk plan at a third of its time is 3× too fast, 9× too hard: refused the same way
    fast = time_plan(minimum_jerk_pair(seconds=4.0), LIMITS, timing="planned")
    assert fast.method != "planned" and fast.info["proof"]["ok"]
    assert fast.finish_times().max() > 4.0 * 1.5


def test_the_cheap_necessary_conditions_refuse_only_what_the_fit_would():
    from simplan.timing.planned import surely_too_fast

    ok = minimum_jerk_pair()
    assert not surely_too_fast(ok.positions, ok.dt, 1.0, 10.0, 0.015)
    # a third of its time: 2.8 m/s mean over half a second; and a plan that leaves at full speed at once
    fast = minimum_jerk_pair(seconds=4.0)
    assert surely_too_fast(fast.positions, fast.dt, 1.0, 10.0, 0.015)
    line = np.linspace(0.0, 6.0, 61)
    moving = np.stack([np.stack([line, 0 * line], -1)])  # 1 m/s from the first step: not from rest
    assert surely_too_fast(moving, 0.1, 1.0, 10.0, 0.015)
    assert time_plan(Plan(moving, 0.1), LIMITS, timing="planned").method != "planned"


def test_a_plan_handed_over_in_motion_is_not_timed_from_rest():
    plan = minimum_jerk_pair()
    v0 = np.array([[0.5, 0.0], [0.5, 0.0]])
    ref = time_plan(plan, LIMITS, timing="planned", initial_velocity=v0)
    assert ref.method != "planned" and ref.info["proof"]["ok"]
    assert time_plan(plan, LIMITS, timing="planned", initial_velocity=0 * v0).method == "planned"  # at rest


def test_a_weakened_robot_refuses_the_plans_own_clock():
    plan = minimum_jerk_pair()  # peak speed 0.94 m/s: too fast for a robot limited to 0.5 m/s
    ref = time_plan(plan, LIMITS, timing="release", robot_v_max=np.array([0.5, 1.0]))
    assert ref.method != "planned" and ref.info["proof"]["ok"]
    assert np.linalg.norm(ref.velocities[0], axis=-1).max() <= 0.5 * (1 + 1e-3)


def test_execute_runs_a_loaded_plan_on_its_own_clock(tmp_path):
    plan = minimum_jerk_pair(seconds=6.0, length=3.0)  # peak speed 0.94 m/s
    path = tmp_path / "plan.npz"
    np.savez(path, positions=plan.positions, dt=plan.dt)
    scen = tmp_path / "two.yaml"
    scen.write_text(
        "name: two\nrobots:\n  - {start: [-1.5, 0.0], goal: [1.5, 0.0]}\n  - {start: [-1.5, 0.8], goal: [1.5, 0.8]}\n"
    )
    rep = simplan.execute(scen, path, timing="planned", progress=False).report  # a loaded plan, as `execute`
    assert rep["timing"]["method"] == "planned" and rep["timing"]["proof"]["ok"]
    assert abs(rep["timing"]["makespan_s"] - 6.0) <= 0.011
    assert rep["success"] is True and rep["execution"]["robot_robot_contacts"] == 0
