"""The network-free L-BFGS refinement: lowers the cost, keeps pinned ends, is deterministic, keeps modes."""

import numpy as np
import torch

from planners.diffusion.costs import CostConfig, PlanningCost
from planners.diffusion.refine import refine
from simplan.geometry import Circle, ObstacleField
from simplan.plan import min_obstacle_clearance, min_pairwise_distance, path_lengths

COST = CostConfig(vel=0.005, sdf=1.0, col=20.0, smooth=0.05, energy=1.0, d_robot=1.1)


def wobbly_swap(n=4, radius=3.0, seed=0):
    """n robots swapping across a circle on jittered paths that all bend to the left of centre (one mode)."""
    rng = np.random.default_rng(seed)
    ang = 2 * np.pi * np.arange(n) / n
    starts = radius * np.stack([np.cos(ang), np.sin(ang)], 1)
    goals = -starts
    s = np.linspace(0, 1, 60)[None, :, None]
    line = starts[:, None] + s * (goals - starts)[:, None]
    normal = np.stack([-np.sin(ang), np.cos(ang)], 1)[:, None]
    paths = line + 1.2 * np.sin(np.pi * s) * normal + rng.normal(scale=0.05, size=line.shape)
    paths[:, 0], paths[:, -1] = starts, goals
    return paths, goals


def cost_of(x, goals, field, cfg=COST):
    return float(PlanningCost(cfg, torch.tensor(goals), field)(torch.tensor(x)))


def test_refine_lowers_cost_shortens_and_keeps_ends_and_separation():
    x, goals = wobbly_swap()
    field = ObstacleField([])
    out = refine(x, goals, field, COST, iters=100, pin_goal=True)
    assert cost_of(out, goals, field) < 0.5 * cost_of(x, goals, field)
    np.testing.assert_array_equal(out[:, 0], x[:, 0])
    np.testing.assert_array_equal(out[:, -1], x[:, -1])
    assert path_lengths(out).mean() < path_lengths(x).mean() - 0.3  # jitter and detour removed
    assert min_pairwise_distance(out)[0] > 1.0


def test_refine_is_deterministic_and_zero_iterations_is_identity():
    x, goals = wobbly_swap(seed=3)
    field = ObstacleField([Circle((0.0, 0.0), 0.3)])
    a = refine(x, goals, field, COST, iters=40, pin_goal=False)
    b = refine(x, goals, field, COST, iters=40, pin_goal=False)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(refine(x, goals, field, COST, iters=0, pin_goal=True), x)


def test_refine_keeps_an_obstacle_on_the_same_side_and_clear():
    """One robot bending round a disc: energy pulls it toward the straight line, the SDF hinge holds it."""
    field = ObstacleField([Circle((0.0, 0.0), 0.5)])
    s = np.linspace(0, 1, 60)
    path = np.stack([-3 + 6 * s, 2.2 * np.sin(np.pi * s)], 1)[None]  # wider than d_safe needs
    goals = path[:, -1]
    out = refine(path, goals, field, COST, iters=100, pin_goal=True)
    assert path_lengths(out)[0] < path_lengths(path)[0]
    assert out[0, 30, 1] > 0.5  # still passes above the disc: same mode
    assert min_obstacle_clearance(out, field) > 0.6


def test_bending_term_rounds_the_kinks_the_hinges_leave(monkeypatch):
    """Four robots swapping: without the bending term energy + collision hinge leave polylines with sharp
    corners where the hinges hold them (largest second difference 1.4 cm); with it the turns are spread
    over several waypoints (0.8 cm), the separation kept."""
    import planners.diffusion.refine as refine_module

    x, goals = wobbly_swap()
    bends = []
    for weight in (0.0, refine_module.BENDING_WEIGHT):
        monkeypatch.setattr(refine_module, "BENDING_WEIGHT", weight)
        out = refine(x, goals, ObstacleField([]), COST, iters=100, pin_goal=True)
        bends.append(np.linalg.norm(out[:, 2:] - 2 * out[:, 1:-1] + out[:, :-2], axis=-1).max())
        assert min_pairwise_distance(out)[0] > 1.0
    assert bends[1] < 0.7 * bends[0]


def test_an_anchored_refine_does_not_back_away_from_an_obstacle_it_starts_near():
    """A closed loop's replan starts where the robot is, 0.8 m from an obstacle's surface, inside the
    comfort hinge's 1.0 m, on a path that passes it at 0.5 m. Plain, the refine pulls the first waypoints
    back, away from the obstacle (each replan a second later did it again: a robot crept in place for
    80 s, docs/closed_loop_maps.md); anchored to the prior (weight 1) every waypoint moves forward."""
    from planners.diffusion.planner import DiffusionPlanner
    from simplan.scenario import Scenario

    s = Scenario(name="t", starts=np.array([[-0.8, 0.0]]), goals=np.array([[3.0, 0.0]]), robot_radius=0.3,
                 obstacles=(Circle((0.0, 0.9), 0.4),))  # fmt: skip
    config = DiffusionPlanner(preset="fast")._config_for(s, True, 0.1)
    cost = config.refine_cost or config.cost
    line = np.linspace(s.starts[0], s.goals[0], 60)[None]
    assert s.obstacle_field.sdf(s.starts)[0] < cost.d_safe  # premise: it starts inside the comfort hinge
    plain = refine(line, s.goals, s.obstacle_field, cost, config.refine_iters, config.pin_goal)
    anchored = refine(line, s.goals, s.obstacle_field, cost, config.refine_iters, config.pin_goal,
                      anchor=(line, np.ones((1, 60)), 1.0))  # fmt: skip
    assert plain[0, :10, 0].min() < s.starts[0, 0] - 0.02  # the retreat
    assert np.all(np.diff(anchored[0, :20, 0]) > 0)
    assert min_obstacle_clearance(anchored, s.obstacle_field) >= min_obstacle_clearance(line, s.obstacle_field)
