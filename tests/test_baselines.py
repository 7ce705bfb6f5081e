"""Baselines: ORCA (plain and biased, labels kept honest) and cost-only descent on the planning cost."""

import math

import numpy as np
import pytest

from planners.cost_only import CostOnlyPlanner
from planners.orca import OrcaBiasPlanner, OrcaPlanner, obstacle_polygon
from planners.straight import StraightPlanner
from simplan.errors import UserError
from simplan.geometry import Box, Circle, ObstacleField
from simplan.loaders import load_scenario
from simplan.plan import min_obstacle_clearance, min_pairwise_distance
from simplan.scenario import Scenario


@pytest.fixture(scope="module")
def swap4():
    return load_scenario("swap-4")


def test_orca_bias_reaches_goals_on_swap4(swap4):
    plan = OrcaBiasPlanner().plan(swap4)
    assert plan.info["reached"] is True and plan.info["deadlock"] is False
    np.testing.assert_allclose(plan.positions[:, 0], swap4.starts, atol=1e-9)
    assert np.linalg.norm(plan.positions[:, -1] - swap4.goals, axis=1).max() < 0.05
    assert min_pairwise_distance(plan.positions)[0] >= 2 * swap4.robot_radius
    assert plan.dt == pytest.approx(0.1)


def test_plain_orca_deadlocks_on_swap4(swap4):
    """The label 'orca' means plain ORCA: it must still show the symmetric-swap deadlock."""
    plan = OrcaPlanner().plan(swap4)
    assert plan.info["reached"] is False and plan.info["deadlock"] is True
    assert np.linalg.norm(plan.positions[:, -1] - swap4.goals, axis=1).min() > 1.0
    assert min_pairwise_distance(plan.positions)[0] >= 2 * swap4.robot_radius  # stuck, but no collision


def test_bias_is_an_option_of_plain_orca(swap4):
    assert OrcaPlanner(bias="0.3").plan(swap4).info["reached"] is True
    assert OrcaBiasPlanner(bias=0, unstick="false").plan(swap4).info["deadlock"] is True


@pytest.mark.parametrize("cls", [OrcaPlanner, OrcaBiasPlanner])
def test_orca_keeps_planned_centres_out_of_obstacles(cls):
    scenario = load_scenario("obstacle-swap-4")
    plan = cls().plan(scenario)
    clearance = min_obstacle_clearance(plan.positions, scenario.obstacle_field)
    assert clearance >= scenario.robot_radius  # the disc, not only its centre, stays outside
    if cls is OrcaBiasPlanner:
        assert plan.info["reached"] is True


def test_orca_simulates_long_enough_for_a_long_route():
    """A 70 m drive at 1 m/s: a fixed 60 s of simulation stopped it short; the default limit scales
    with the longest route (8× its time at v_max), an explicit one is kept."""
    far = Scenario("far", np.array([[0.0, 0.0], [0.0, 3.0]]), np.array([[70.0, 0.0], [5.0, 3.0]]))
    plan = OrcaBiasPlanner().plan(far)
    assert plan.info["reached"] is True and plan.info["time_limit_s"] == pytest.approx(560.0)
    assert np.linalg.norm(plan.positions[:, -1] - far.goals, axis=1).max() < 0.05
    short = OrcaBiasPlanner(time_limit=60).plan(far)
    assert short.info["stop"] == "time_limit" and short.info["robots_at_goal"] == 1


def test_orca_bias_makes_way_where_a_robot_parked_in_a_gap_blocks_another():
    """Robot 0's goal is in the middle of a 1.6 m gap; robot 1 must pass through it. Without unsticking,
    robot 1 is pressed against the parked robot until the time limit; with it, it sidesteps and the
    parked robot steps aside and comes back."""
    walls = (Box((0.0, 2.8), (0.6, 4.0)), Box((0.0, -2.8), (0.6, 4.0)))
    gap = Scenario(
        "gap", np.array([[-1.0, 0.0], [-4.0, 0.3]]), np.array([[0.0, 0.0], [4.0, 0.0]]), obstacles=walls
    )
    stuck = OrcaBiasPlanner(unstick="false").plan(gap)
    assert stuck.info["reached"] is False and stuck.info["robots_at_goal"] == 1
    plan = OrcaBiasPlanner().plan(gap)
    assert plan.info["reached"] is True and plan.info["sidesteps"] >= 1
    assert min_pairwise_distance(plan.positions)[0] >= 2 * gap.robot_radius
    assert min_obstacle_clearance(plan.positions, gap.obstacle_field) >= gap.robot_radius


def test_orca_roadmap_leads_around_a_wall():
    """Goal-directed ORCA stops dead at a wall across its path; the visibility roadmap leads around it."""
    wall = Scenario(
        "wall", np.array([[-3.0, 0.0]]), np.array([[3.0, 0.0]]), obstacles=(Box((0, 0), (0.5, 4)),)
    )
    stuck = OrcaPlanner(roadmap="false").plan(wall)
    assert stuck.info["deadlock"] is True and stuck.info["stop"] == "stalled"
    around = OrcaPlanner().plan(wall)
    assert around.info["reached"] is True
    assert min_obstacle_clearance(around.positions, wall.obstacle_field) >= wall.robot_radius


def _turns(poly):
    """z of the cross product of consecutive edges: all > 0 for a convex counter-clockwise polygon."""
    e = np.roll(poly, -1, axis=0) - poly
    f = np.roll(e, -1, axis=0)
    return e[:, 0] * f[:, 1] - e[:, 1] * f[:, 0]


def test_obstacle_polygons_contain_the_obstacle():
    circle = Circle((1.0, -2.0), 0.7)
    poly = obstacle_polygon(circle)
    edges = np.roll(poly, -1, axis=0) - poly
    assert np.all(_turns(poly) > 0)  # counter-clockwise, convex
    # every edge's line stays ≥ radius from the centre (tangent): the polygon contains the circle
    normal = np.stack([edges[:, 1], -edges[:, 0]], axis=1) / np.linalg.norm(edges, axis=1)[:, None]
    offset = ((poly - np.asarray(circle.center)) * normal).sum(axis=1)
    np.testing.assert_allclose(offset, circle.radius, atol=1e-12)
    box = Box((0.5, 0.5), (2.0, 1.0), yaw=0.4)
    corners = obstacle_polygon(box)
    np.testing.assert_allclose(ObstacleField((box,)).sdf(corners), 0.0, atol=1e-12)
    assert np.all(_turns(corners) > 0)


def test_cost_only_separates_the_swap(swap4):
    plan = CostOnlyPlanner().plan(swap4, seed=0)
    straight = StraightPlanner().plan(swap4)
    assert min_pairwise_distance(straight.positions)[0] == pytest.approx(0.0, abs=1e-9)
    dmin = min_pairwise_distance(plan.positions)[0]
    assert dmin > 2 * swap4.robot_radius  # not only larger than straight's 0: no planned contact
    assert np.linalg.norm(plan.positions[:, -1] - swap4.goals, axis=1).max() < 0.2
    np.testing.assert_array_equal(plan.positions[:, 0], swap4.starts)  # start waypoint fixed
    assert plan.horizon == 60 and plan.dt == pytest.approx(0.1)
    assert plan.info["final_cost"]["total"] < plan.info["initial_cost"]


def test_planners_are_deterministic_per_seed(swap4):
    a = CostOnlyPlanner(iters=150).plan(swap4, seed=3)
    b = CostOnlyPlanner(iters=150).plan(swap4, seed=3)
    c = CostOnlyPlanner(iters=150).plan(swap4, seed=4)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert not np.array_equal(a.positions, c.positions)  # the seed drives the symmetry-breaking jitter
    scenario = load_scenario("obstacle-swap-4")
    np.testing.assert_array_equal(
        OrcaBiasPlanner().plan(scenario, seed=1).positions, OrcaBiasPlanner().plan(scenario, seed=1).positions
    )


@pytest.mark.parametrize(
    "make",
    [
        lambda: OrcaPlanner(speed=2),
        lambda: OrcaBiasPlanner(bias="left"),
        lambda: OrcaPlanner(time_limit=-1),
        lambda: OrcaPlanner(bias=math.inf),
        lambda: OrcaPlanner(roadmap="maybe"),
        lambda: CostOnlyPlanner(steps=5),
        lambda: CostOnlyPlanner(iters=0),
        lambda: CostOnlyPlanner(iters=2.5),
        lambda: CostOnlyPlanner(lr="fast"),
    ],
)
def test_bad_options_are_user_errors(make):
    with pytest.raises(UserError):
        make()
