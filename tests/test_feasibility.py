"""The exact swept plan check, the margins from the robot radius, and what run/execute/loop do with them."""

import json

import numpy as np
import pytest
import yaml

from simplan import cli
from simplan.feasibility import MARGINS, check_plan, check_starts, segment_obstacle_clearance
from simplan.geometry import Box, Circle, ObstacleField, segment_points
from simplan.plan import Plan, save_plan
from simplan.scenario import Scenario


def scene(starts, goals, obstacles=(), radius=0.3):
    return Scenario("t", np.array(starts, float), np.array(goals, float), radius, tuple(obstacles))


def test_robots_that_meet_between_waypoints_are_caught():
    # two robots cross through the origin; their waypoints (t = 0, 1) are 6 m apart, the midpoint is not
    s = scene([[-3, 0], [0, -3]], [[3, 0], [0, 3]])
    plan = np.stack([s.starts, s.goals], axis=1)  # (2, 2, 2): one straight segment each
    c = check_plan(plan, s, dt=1.0)
    assert not c["feasible"] and c["violation_count"] == 1
    v = c["violations"][0]
    assert v["kind"] == "robots" and v["robots"] == [0, 1]
    assert v["time_s"] == pytest.approx(0.5) and v["depth_m"] == pytest.approx(2 * 0.3 + MARGINS.check)


def test_a_segment_through_a_thin_wall_is_caught_though_both_waypoints_are_clear():
    wall = Box((0.0, 0.0), (0.1, 4.0), 0.0)
    s = scene([[-1, 0]], [[1, 0]], [wall])
    c = check_plan(np.array([[[-1.0, 0.0], [1.0, 0.0]]]), s, dt=0.5)
    assert not c["feasible"]
    v = c["violations"][0]
    assert v["kind"] == "obstacle" and v["robots"] == [0] and v["time_s"] == pytest.approx(0.25, abs=1e-6)
    assert v["depth_m"] == pytest.approx(0.3 + MARGINS.check + 0.05, abs=1e-6)  # centre 0.05 m inside


def test_segment_clearance_matches_dense_sampling():
    rng = np.random.default_rng(0)
    field = ObstacleField([Circle((0.5, 0.2), 0.7), Box((-1.0, 1.0), (1.2, 0.4), 0.6)])
    a, b = rng.uniform(-3, 3, (200, 2)), rng.uniform(-3, 3, (200, 2))
    exact = segment_obstacle_clearance(a, b, field)[0].min(1)
    dense = np.array([field.sdf(segment_points(np.stack([p, q]), 1e-3)).min() for p, q in zip(a, b)])
    assert np.all(exact <= dense + 1e-9) and np.all(dense - exact < 1e-3)


@pytest.mark.parametrize("radius", [0.15, 0.3, 0.6])
def test_required_distances_follow_the_radius(radius):
    # two robots passing at 2r + 0.02: infeasible for every radius (the check margin is 0.05 m)
    gap = 2 * radius + 0.02
    s = scene([[-3, 0], [3, gap]], [[3, 0], [-3, gap]], radius=radius)
    c = check_plan(np.stack([s.starts, s.goals], axis=1), s, dt=1.0)
    assert c["required_robot_distance_m"] == pytest.approx(2 * radius + MARGINS.check)
    assert not c["feasible"] and c["violations"][0]["depth_m"] == pytest.approx(MARGINS.check - 0.02)
    wide = scene([[-3, 0], [3, gap + 0.05]], [[3, 0], [-3, gap + 0.05]], radius=radius)
    assert check_plan(np.stack([wide.starts, wide.goals], axis=1), wide, dt=1.0)["feasible"]


@pytest.mark.parametrize("radius", [0.15, 0.3, 0.6])
def test_diffusion_cost_geometry_comes_from_the_radius(radius):
    from planners.diffusion.planner import DiffusionPlanner

    s = scene([[-2, 0], [2, 0]], [[2, 0], [-2, 0]], [Circle((0, 3), 0.5)], radius=radius)
    config = DiffusionPlanner()._config_for(s)
    for cost in (config.cost, config.refine_cost):
        assert cost.d_robot == pytest.approx(2 * radius + MARGINS.cost_robot)
        assert cost.d_safe == pytest.approx(radius + MARGINS.cost_obstacle)


def test_a_replan_from_a_pushed_state_is_held_to_its_initial_distance():
    # robots start 0.5 m apart (closer than 0.65 m) and separate: feasible; approaching further is not
    s = scene([[0, 0], [0.5, 0]], [[-2, 0], [2.5, 0]])
    apart = np.stack([s.starts, s.goals], axis=1)
    assert check_plan(apart, s, 1.0)["feasible"]
    closer = np.stack([s.starts, [[0.1, 0], [0.4, 0]]], axis=1)
    assert not check_plan(closer, s, 1.0)["feasible"]


def test_overlapping_starts_under_the_margin_are_bad_input_naming_the_robots():
    s = scene([[0, 0], [5, 0], [5.62, 0]], [[0, 3], [5, 3], [6, 5]])  # 0.62 m: > 2r, < 2r + 0.05
    with pytest.raises(Exception, match="robots 1 and 2 start 0.620 m apart"):
        check_starts(s)


def write_scene(path, starts, goals, obstacles=(), radius=0.3):
    s = scene(starts, goals, obstacles, radius)
    path.write_text(yaml.safe_dump(s.to_dict(), sort_keys=False))
    return s


def test_execute_says_a_planted_infeasible_plan_is_one_and_never_reports_success(tmp_path, capsys):
    s = write_scene(tmp_path / "s.yaml", [[-3, 0], [0, -3]], [[3, 0], [0, 3]])
    line = np.linspace(0, 1, 40)[None, :, None]
    plan = Plan(positions=s.starts[:, None] + line * (s.goals - s.starts)[:, None], dt=0.1)
    save_plan(plan, tmp_path / "p.npz")
    code = cli.main(
        ["execute", str(tmp_path / "s.yaml"), str(tmp_path / "p.npz"), "--out", str(tmp_path / "o")]
    )
    err = capsys.readouterr().err
    assert code == 1 and "INFEASIBLE" in err and "robots 0 and 1" in err
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["plan"]["feasible"] is False and report["success"] is False
    assert report["plan"]["violations"][0]["robots"] == [0, 1]
    assert report["plan"]["margins"]["check"] == MARGINS.check


def test_a_walled_in_goal_exits_1_with_plan_feasible_false(tmp_path, capsys):
    ring = [
        Box((4, 1.0), (2.4, 0.2)),
        Box((4, -1.0), (2.4, 0.2)),
        Box((3, 0), (0.2, 2.2)),
        Box((5, 0), (0.2, 2.2)),
    ]
    write_scene(tmp_path / "s.yaml", [[-3, 0]], [[4, 0]], ring)
    code = cli.main(["run", str(tmp_path / "s.yaml"), "--planner", "straight", "--out", str(tmp_path / "o")])
    assert code == 1 and "INFEASIBLE" in capsys.readouterr().err
    assert json.loads((tmp_path / "o" / "report.json").read_text())["plan"]["feasible"] is False


def test_run_with_overlapping_starts_exits_2_naming_them(tmp_path, capsys):
    write_scene(tmp_path / "s.yaml", [[0, 0], [0.62, 0]], [[0, 3], [3, 3]])
    code = cli.main(["run", str(tmp_path / "s.yaml"), "--planner", "straight", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "robots 0 and 1" in err and len(err.strip().splitlines()) == 1


class _CrashingPlanner:
    """Always plans straight lines through each other: the loop must never follow them."""

    name = "crash"

    def plan(self, scenario, seed=0):
        line = np.linspace(0, 1, 30)[None, :, None]
        return Plan(scenario.starts[:, None] + line * (scenario.goals - scenario.starts)[:, None], 0.1)


def test_closed_loop_never_switches_to_an_infeasible_plan():
    from simplan.loop import LoopConfig, run_closed_loop

    s = scene([[-2, 0], [2, 0]], [[2, 0], [-2, 0]])
    rep = run_closed_loop(s, _CrashingPlanner(), LoopConfig(replan_period=1.0, time_limit=3.0)).report
    assert len(rep["closed_loop"]["rejected_infeasible"]) == 3 and rep["closed_loop"]["replans"] == 0
    assert rep["execution"]["robot_robot_contacts"] == 0 and not rep["success"]
    assert rep["plan"]["feasible"] is False  # the refused plan is reported as such
