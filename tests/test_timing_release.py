"""Release timing (team clock until a robot's last interaction, its own pace after) and bad plans
through `simplan execute` (real ruckig, real MuJoCo)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from simplan.plan import Plan
from simplan.scenario import Limits
from simplan.timing import time_plan
from simplan.timing.phase import solve_piece
from simplan.timing.release import release_points

LIMITS = Limits(v_max=1.0, a_max=2.0, j_max=10.0)


def crossing_then_slow_tails():
    """Robot 0 crosses x = 0 at plan time 2 s while robot 1 waits below; robot 1 crosses after it; then
    both crawl away at 0.3 m/s for 6 m (the plan's own pace, far from each other)."""
    t = np.arange(0, 24.01, 0.1)
    x0 = np.where(t < 4, -2 + t, 2 + 0.3 * (t - 4))  # 1 m/s through the crossing, then 0.3 m/s
    r0 = np.stack([np.minimum(x0, 8.0), np.zeros_like(t)], -1)
    y1 = np.where(t < 3, -2.0, np.where(t < 7, -2 + (t - 3), 2 + 0.3 * (t - 7)))
    r1 = np.stack([np.zeros_like(t), np.minimum(y1, 7.0)], -1)
    return Plan(np.stack([r0, r1]), 0.1)


def test_release_points_are_the_last_plan_time_a_robot_still_meets_someone():
    g = np.linspace(0.0, 4.0, 41)
    far = np.stack([np.stack([g, 0 * g], -1), np.stack([g, 0 * g + 10], -1)])
    assert np.all(release_points(far, g, 1.0) == 0.0)  # never within 1 m: free from the start
    # robot 0 passes 0.5 m from robot 1, which stands still: within 1 m of it for |x| < 0.87, i.e. plan
    # times 1.2-2.8 s; every pair counts at its earlier time, so both are held to the team clock until 2.8
    r0 = np.stack([g - 2, 0 * g], -1)
    r1 = np.stack([0 * g, 0 * g + 0.5], -1)
    np.testing.assert_allclose(release_points(np.stack([r0, r1]), g, 1.0), [2.8, 2.8])


def test_release_keeps_the_order_of_passage_and_then_runs_at_the_robots_own_pace():
    plan = crossing_then_slow_tails()
    team = time_plan(plan, LIMITS, timing="team")
    rel = time_plan(plan, LIMITS, timing="release")
    assert rel.method == "release" and rel.info["fallback"] is None and rel.info["proof"]["ok"]
    assert rel.finish_times().max() < 0.75 * team.finish_times().max()  # the 0.3 m/s tails run at 1 m/s
    p = rel.positions
    t0 = rel.t[np.argmax(p[0, :, 0] >= 0.0)]  # robot 0 at the crossing
    t1 = rel.t[np.argmax(p[1, :, 1] >= 0.0)]  # robot 1 at the crossing
    assert t0 < t1
    proof = rel.info["proof"]
    assert proof["min_distance_m"] >= proof["plan_min_distance_m"] - proof["distance_tolerance_m"]
    assert max(proof["limit_ratios"].values()) <= 1.0 + 1e-3
    # up to the crossing both robots are exactly on the team clock
    k = int(round(t0 / rel.control_dt))
    np.testing.assert_allclose(rel.positions[:, :k], team.positions[:, :k], atol=1e-9)
    # the default (per-robot search) is never slower than the release clock
    default = time_plan(plan, LIMITS, timing="robots")
    assert default.info["proof"]["ok"]
    assert default.finish_times().max() <= rel.finish_times().max() + 1e-9


def test_ruckig_refusals_are_runtime_errors_the_timing_can_fall_back_from():
    # ruckig 0.19 raises its own RuckigError (not a RuntimeError) for inputs it refuses (here: no
    # acceleration allowed); the timings fall back on RuntimeError only
    with pytest.raises(RuntimeError, match="could not time"):
        solve_piece(0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 10.0)


def simplan_cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "simplan.cli", *map(str, args)], capture_output=True, text=True, cwd=cwd
    )


def two_robot_scenario(tmp_path):
    scen = tmp_path / "two.yaml"
    scen.write_text(
        "name: two\nrobots:\n  - {start: [-2.0, 0.0], goal: [2.0, 0.0]}\n  - {start: [2.0, 2.0], goal: [-2.0, 2.0]}\n"
    )
    return scen


@pytest.mark.parametrize("kind", ["jumps", "waits"])
def test_execute_times_jumping_and_waiting_plans(tmp_path, kind):
    # jumps: 4 m in two waypoints 0.1 s apart (40 m/s against a 1 m/s limit) is slowed, not refused;
    # waits: repeated waypoints (a robot standing still for 1 s) are a valid plan
    if kind == "jumps":
        t = np.linspace(0.0, 1.0, 3)[:, None]
        dt = 0.1
    else:
        t = np.r_[np.linspace(0, 0.5, 21), np.full(10, 0.5), np.linspace(0.5, 1.0, 21)][:, None]
        dt = 0.25
    a = np.array([-2.0, 0.0]) + t * np.array([4.0, 0.0])
    b = np.array([2.0, 2.0]) + t * np.array([-4.0, 0.0])
    path = tmp_path / "plan.npz"
    np.savez(path, positions=np.stack([a, b]), dt=dt)
    r = simplan_cli("execute", two_robot_scenario(tmp_path), path, "--out", tmp_path / "ex", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    rep = json.loads((tmp_path / "ex" / "report.json").read_text())
    timing = rep["timing"]
    assert timing["proof"]["ok"] and rep["success"] is True
    assert rep["execution"]["robot_robot_contacts"] == 0
    if kind == "jumps":
        assert timing["makespan_s"] > 20 * plan_seconds(t, dt)  # slowed to the limits
        assert timing["makespan_over_lower_bound"] < 1.1
    else:
        assert timing["makespan_s"] >= timing["lower_bound_s"]


def plan_seconds(t, dt):
    return (len(t) - 1) * dt
