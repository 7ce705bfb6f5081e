"""Execution in real MuJoCo: contact episodes where and when the geometry says, none where it does not."""

import json

import mujoco
import numpy as np
import pytest

from planners.straight import StraightPlanner
from simplan.geometry import Box, Circle
from simplan.outcome import success
from simplan.scenario import Scenario
from simplan.sim import Simulation, execute
from simplan.timing import time_plan

REQUIRED_KEYS = {
    "robot_robot_contacts",
    "robot_obstacle_contacts",
    "contacts",
    "min_robot_distance_m",
    "max_tracking_error_m",
    "goal_error_m",
    "reached",
    "sim_seconds",
    "wall_seconds",
}


def straight(starts, goals, obstacles=(), radius=0.3):
    scenario = Scenario("test", np.array(starts, float), np.array(goals, float), radius, tuple(obstacles))
    ref = time_plan(StraightPlanner().plan(scenario), scenario.limits)
    return scenario, ref


def first_time(ref, condition):
    """First reference time at which condition(positions (N, 2)) holds."""
    for k, t in enumerate(ref.t):
        if condition(ref.positions[:, k]):
            return t
    return None


def test_head_on_is_exactly_one_contact_when_the_geometry_says():
    scenario, ref = straight([[-3, 0], [3, 0]], [[3, 0], [-3, 0]])
    predicted = first_time(ref, lambda p: np.linalg.norm(p[0] - p[1]) < 2 * scenario.robot_radius)
    ex = execute(scenario, ref, settle_s=0.5)
    assert ex.robot_robot_contacts == 1 and ex.robot_obstacle_contacts == 0
    (c,) = ex.contacts
    assert (c.a, c.b) == ("robot0", "robot1")
    assert abs(c.time_s - predicted) <= 0.1
    assert c.depth_m > 0
    assert ex.min_robot_distance_m < 2 * scenario.robot_radius
    assert not success({"execution": ex.to_dict()}) and not any(ex.reached)  # they block each other


@pytest.mark.parametrize(
    "obstacle", [Circle((0.0, 0.0), 0.8), Box((0.0, 0.2), (0.6, 2.0), 0.5)], ids=["circle", "rotated-box"]
)
def test_plan_through_an_obstacle_reports_robot_obstacle_contact(obstacle):
    scenario, ref = straight([[-3, 0]], [[3, 0]], [obstacle])
    predicted = first_time(ref, lambda p: scenario.obstacle_field.sdf(p).min() < scenario.robot_radius)
    ex = execute(scenario, ref, settle_s=0.2)
    assert ex.robot_obstacle_contacts >= 1 and ex.robot_robot_contacts == 0
    c = ex.contacts[0]
    assert (c.a, c.b) == ("robot0", "obstacle0")
    assert abs(c.time_s - predicted) <= 0.1
    assert ex.min_obstacle_clearance_m < scenario.robot_radius


def test_passing_at_1_5_m_has_no_contact_and_reaches_the_goals():
    scenario, ref = straight([[-3, 0], [3, 1.5]], [[3, 0], [-3, 1.5]])
    ex = execute(scenario, ref)
    assert ex.contacts == [] and success({"execution": ex.to_dict()})
    assert ex.min_robot_distance_m == pytest.approx(1.5, abs=0.01)
    assert ex.max_tracking_error_m < 0.01
    assert max(ex.goal_error_m) < 0.01 and all(ex.reached)


@pytest.mark.parametrize("gap, contacts", [(0.56, 1), (0.64, 0)])
def test_contact_threshold_is_two_radii(gap, contacts):
    # centre lines 0.56 m / 0.64 m apart with 2·radius = 0.6 m: only the first may touch
    scenario, ref = straight([[-2, 0], [2, gap]], [[2, 0], [-2, gap]])
    assert execute(scenario, ref, settle_s=0.2).robot_robot_contacts == contacts


def test_report_section_has_the_contract_keys_and_is_json():
    scenario, ref = straight([[-3, 0], [3, 0]], [[3, 0], [-3, 0]])
    d = execute(scenario, ref, settle_s=0.2).to_dict()
    assert REQUIRED_KEYS <= set(d)
    assert set(d["contacts"][0]) == {"time_s", "a", "b", "depth_m"}
    assert len(d["goal_error_m"]) == len(d["reached"]) == 2
    assert d["sim_seconds"] == pytest.approx(ref.duration_s + 0.2, abs=0.003)
    json.dumps(d)


def test_scene_has_the_scenario_geometry():
    box = Box((1.0, -2.0), (0.6, 1.4), 0.7)
    scenario = Scenario(
        "g", np.array([[-3.0, 0.0]]), np.array([[3.0, 0.0]]), 0.25, (Circle((0, 1), 0.5), box)
    )
    sim = Simulation(scenario)
    m = sim.model
    assert sim.physics_dt == m.opt.timestep == 0.002
    g = m.geom("obstacle1")
    np.testing.assert_allclose(g.size[:2], [0.3, 0.7])
    np.testing.assert_allclose(sim.data.geom("obstacle1").xpos[:2], [1.0, -2.0])
    yaw = 2 * np.arctan2(g.quat[3], g.quat[0])
    assert yaw == pytest.approx(0.7)
    assert m.geom("obstacle0").size[0] == pytest.approx(0.5)
    assert m.geom("robot0").size[0] == pytest.approx(0.25)
    assert m.body("robot0").mass[0] == pytest.approx(10.0)
    # only robots and obstacles collide (no floor friction on robots); the camera's twin adds looks
    assert {m.geom(g).name for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]} == {
        "robot0",
        "obstacle0",
        "obstacle1",
    }
    floor = sim.visual_model().geom("floor")
    assert floor.contype[0] == 0 and floor.conaffinity[0] == 0
    assert sim.visual_model().nq == m.nq
    np.testing.assert_allclose(sim.positions(), scenario.starts)


def test_incremental_follow_and_impulse():
    scenario, ref = straight([[0, 0], [0, 3]], [[2, 0], [2, 3]])
    sim = Simulation(scenario)
    sim.run_until(0.5)  # no reference yet: nothing moves
    np.testing.assert_allclose(sim.positions(), scenario.starts, atol=1e-9)
    sim.follow(ref)  # its t = 0 is now (0.5 s)
    sim.run_until(0.5 + ref.duration_s / 2)
    p_ref, _, _ = ref.sample(ref.duration_s / 2)
    assert np.linalg.norm(sim.positions() - p_ref, axis=1).max() < 0.01
    sim.apply_impulse(1, [0.0, 1.0])
    assert sim.velocities()[1, 1] > 0.9
    sim.run_until(1.0 + ref.duration_s + 1.0)
    ex = sim.execution()
    assert ex.max_tracking_error_m > 0.03  # the kick shows up as tracking error ...
    assert all(ex.reached) and ex.contacts == []  # ... and the controller recovers
    assert sim.time == pytest.approx(1.0 + ref.duration_s + 1.0, abs=0.002)
    assert isinstance(sim.model, mujoco.MjModel)
