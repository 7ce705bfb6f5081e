"""Network-free refinement of a sampled plan with a quasi-Newton solve of the planning cost.

The diffusion sample decides the coordination mode (who passes whom, on which side); a few gradient
steps of size η cannot then make that mode tight, so sampled paths keep the model's detours and
jitter. L-BFGS on the same cost plus the path energy Σ‖Δx‖² (whose minimum with fixed ends is the
straight, evenly spaced line) converges in ~100 iterations to the nearest local optimum, which keeps the
mode because the collision and obstacle hinges are barriers between modes. Float64, deterministic.
"""

from __future__ import annotations

import numpy as np
import torch

from planners.diffusion.costs import CostConfig, PlanningCost
from simplan.geometry import ObstacleField


def refine(
    positions: np.ndarray,
    goals: np.ndarray,
    obstacles: ObstacleField,
    cost: CostConfig,
    iters: int,
    pin_goal: bool,
) -> np.ndarray:
    """Minimise `cost` over the waypoints of `positions` (N, T, 2) world metres, start (and goal when
    pinned) held fixed; returns the refined (N, T, 2). iters ≤ 0 returns the input unchanged."""
    x = torch.as_tensor(np.asarray(positions, float), dtype=torch.float64)
    if iters <= 0 or x.shape[1] < 3:
        return x.numpy().copy()
    end = x.shape[1] - 1 if pin_goal else x.shape[1]
    free = x[:, 1:end].clone().requires_grad_(True)
    planning_cost = PlanningCost(cost, torch.as_tensor(goals, dtype=torch.float64), obstacles)

    def full(free_part):
        return torch.cat([x[:, :1], free_part, x[:, end:]], dim=1)

    opt = torch.optim.LBFGS(
        [free],
        lr=1.0,
        max_iter=int(iters),
        history_size=20,
        line_search_fn="strong_wolfe",
        tolerance_grad=1e-9,
        tolerance_change=1e-12,
    )

    def closure():
        opt.zero_grad()
        value = planning_cost(full(free))
        value.backward()
        return value

    with torch.enable_grad():
        opt.step(closure)
    out = full(free.detach()).numpy()
    if not np.isfinite(out).all():  # never hand back a broken plan; the sample itself is still valid
        return x.numpy().copy()
    return out
