"""Each planning-cost term against a plain Python loop over robots and waypoints (paper Sec. IV-F)."""

import math

import numpy as np
import pytest
import torch

from planners.diffusion.costs import (
    CostConfig,
    PlanningCost,
    collision_cost,
    energy_cost,
    goal_cost,
    sdf_cost,
    smoothness_cost,
    velocity_cost,
)
from simplan.geometry import Box, Circle, ObstacleField

RNG = np.random.default_rng(7)
X = np.cumsum(RNG.normal(scale=0.15, size=(4, 60, 2)), axis=1)  # (N, T, 2), steps ~ speed 1-2 m/s
GOALS = RNG.normal(size=(4, 2))
FIELD = ObstacleField([Circle((0.3, 0.2), 0.6), Box((-0.5, 1.0), (0.8, 0.4), 0.5)])


def t(a):
    return torch.tensor(a, dtype=torch.float64)


def test_velocity_cost_loop():
    dt, vmax = 0.1, 1.0
    ref = 0.0
    for i in range(X.shape[0]):
        for k in range(X.shape[1] - 1):
            v = math.dist(X[i, k + 1], X[i, k]) / dt
            ref += max(0.0, v - vmax) ** 2
    assert ref > 0
    assert float(velocity_cost(t(X), dt, vmax)) == pytest.approx(ref, rel=1e-9)


def test_sdf_cost_loop():
    ref = 0.0
    for i in range(X.shape[0]):
        for k in range(X.shape[1]):
            ref += max(0.0, 1.0 - float(FIELD.sdf(X[i, k]))) ** 2
    assert ref > 0
    assert float(sdf_cost(t(X), FIELD, 1.0)) == pytest.approx(ref, rel=1e-6)
    assert float(sdf_cost(t(X), ObstacleField([]), 1.0)) == 0.0


def test_goal_cost_loop():
    ref = sum(math.dist(X[i, -1], GOALS[i]) ** 2 for i in range(len(X)))
    assert float(goal_cost(t(X), t(GOALS))) == pytest.approx(ref, rel=1e-12)


def test_collision_cost_loop():
    d = 1.0
    ref = 0.0
    for k in range(X.shape[1]):
        for i in range(len(X)):
            for j in range(i + 1, len(X)):
                ref += max(0.0, d - math.dist(X[i, k], X[j, k])) ** 2
    assert ref > 0
    assert float(collision_cost(t(X), d)) == pytest.approx(ref, rel=1e-9)
    assert float(collision_cost(t(X[:1]), d)) == 0.0


def test_smoothness_cost_loop():
    ref = 0.0
    for i in range(len(X)):
        for k in range(1, X.shape[1] - 1):
            ref += float(np.sum((X[i, k + 1] - 2 * X[i, k] + X[i, k - 1]) ** 2))
    assert float(smoothness_cost(t(X))) == pytest.approx(ref, rel=1e-12)


def test_energy_cost_loop_and_straight_line_is_its_minimum():
    ref = 0.0
    for i in range(len(X)):
        for k in range(X.shape[1] - 1):
            ref += math.dist(X[i, k + 1], X[i, k]) ** 2
    assert float(energy_cost(t(X))) == pytest.approx(ref, rel=1e-12)
    line = np.linspace(X[:, 0], X[:, -1], X.shape[1], axis=1)
    bent = line.copy()
    bent[:, 1:-1] += RNG.normal(scale=0.05, size=bent[:, 1:-1].shape)
    assert float(energy_cost(t(line))) < float(energy_cost(t(bent)))


def test_total_is_the_weighted_sum_with_paper_weights_and_gradient_is_finite():
    cfg = CostConfig()
    assert (cfg.vel, cfg.sdf, cfg.goal, cfg.col, cfg.smooth) == (0.2, 0.1, 1.0, 0.25, 0.002)
    cost = PlanningCost(cfg, t(GOALS), FIELD)
    x = t(X).requires_grad_(True)
    terms = cost.terms(x)
    total = cost.total(terms)
    expected = sum(getattr(cfg, k) * v.item() for k, v in terms.items())
    assert total.item() == pytest.approx(expected, rel=1e-12)
    total.backward()
    assert torch.isfinite(x.grad).all() and x.grad.abs().sum() > 0
    assert cfg.without_collision().col == 0.0


@pytest.mark.parametrize("window", [1, 7, 16, 64])
def test_windowed_collision_is_the_full_sum_value_and_gradient(window):
    # a crowd of 30 in 5 m x 5 m, 2 candidates: the neighbour blocks skip only terms that are exactly 0
    x = t(np.random.default_rng(3).uniform(0, 5, (2, 30, 45, 2))).requires_grad_(True)
    full = collision_cost(x, 1.1)
    (g_full,) = torch.autograd.grad(full, x)
    part = collision_cost(x, 1.1, window=window)
    (g_part,) = torch.autograd.grad(part, x)
    assert full.item() > 0 and part.item() == pytest.approx(full.item(), rel=1e-12)
    assert torch.allclose(g_part, g_full, atol=1e-12)


def test_hard_hinge_adds_both_hinges_at_the_hard_distances():
    cfg = CostConfig(vel=0, sdf=0, goal=0, col=0, smooth=0, hard=1.0, hard_robot=0.8, hard_obstacle=0.4)
    terms = PlanningCost(cfg, t(GOALS), FIELD).terms(t(X))
    want = float(collision_cost(t(X), 0.8)) + float(sdf_cost(t(X), FIELD, 0.4))
    assert want > 0 and float(terms["hard"]) == pytest.approx(want, rel=1e-12)
    assert float(terms["col"]) == 0.0 and float(terms["sdf"]) == 0.0
