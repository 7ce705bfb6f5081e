"""Network-free refinement of a sampled plan with a quasi-Newton solve of the planning cost.

The diffusion sample decides the coordination mode (who passes whom, on which side); a few gradient
steps of size η cannot then make that mode tight, so sampled paths keep the model's detours and
jitter. L-BFGS on the same cost plus the path energy Σ‖Δx‖² (whose minimum with fixed ends is the
straight, evenly spaced line) converges in ~100 iterations to the nearest local optimum, which keeps the
mode because the collision and obstacle hinges are barriers between modes. Float64, deterministic.

Two more terms shape the paths for the timing that follows (simplan.timing, issue #15; measured in
docs/makespan.md): energy + hinges alone leave polylines with sharp kinks where a hinge holds a robot
(curvature up to 10 m⁻¹, which the timing must crawl through), and plan speeds from 0.4 to 1.9 m/s
(one team clock runs each stretch at the pace its fastest robot allows). So the refine also minimises a
bending energy Σ‖Δ²x‖² (rounds the kinks over several waypoints) and a pace hinge
Σ max(0, ‖Δx‖ − h)², h = 1.1 × the candidate's largest mean step (fixed from the sample): no robot
much faster than the team's slowest-finishing one needs to be.
"""

from __future__ import annotations

import numpy as np
import torch

from planners.diffusion.costs import CostConfig, PlanningCost, smoothness_cost
from simplan.geometry import ObstacleField

# × Σ‖Δ²x‖² (costs.smoothness_cost), on top of the cost's own `smooth`, against the path energy's 1.0;
# swept 2–50 on swap-8/10 (docs/makespan.md)
BENDING_WEIGHT = 10.0
# × Σ max(0, ‖Δx‖ − h)²; swept 10–1000 and h at 1.0–1.1 × the largest mean step: stronger or tighter
# times faster still but lengthens Table I's 8-robot paths past the paper's means
PACE_WEIGHT = 30.0
PACE_OVER_MEAN = 1.1


def refine(
    positions: np.ndarray,
    goals: np.ndarray,
    obstacles: ObstacleField,
    cost: CostConfig,
    iters: int,
    pin_goal: bool,
    candidates: int = 1,
    anchor: tuple[np.ndarray, np.ndarray, float] | None = None,
) -> np.ndarray:
    """Minimise `cost` over the waypoints of `positions` (B·N, T, 2) world metres (B candidates of N
    robots, candidate-major, refined together: the cost is a sum over candidates), start (and goal when
    pinned) held fixed; returns the refined (B·N, T, 2). iters ≤ 0 returns the input unchanged.
    anchor: (trajectory (B·N, T, 2), mask (B·N, T), weight): weight × Σ mask ‖x − trajectory‖² is added
    (a closed loop's replan keeps to its prior, the last plan's remainder, where no hinge needs otherwise)."""
    x = torch.as_tensor(np.asarray(positions, float), dtype=torch.float64)
    if iters <= 0 or x.shape[1] < 3:
        return x.numpy().copy()
    end = x.shape[1] - 1 if pin_goal else x.shape[1]
    base = x[:, 1:end]
    chol = energy_cholesky(end - 1, pin_goal)
    z = torch.zeros_like(base, requires_grad=True)
    planning_cost = PlanningCost(cost, torch.as_tensor(goals, dtype=torch.float64), obstacles, candidates)

    def full(zz):
        # x_free = base + R⁻¹ z with RᵀR the path-energy Hessian: in z the energy is isotropic, so
        # L-BFGS needs no iterations to learn the path Laplacian's 1/T² spread of curvatures (CHOMP's
        # covariant metric, as a change of variables).
        free_part = base + torch.linalg.solve_triangular(chol, zz, upper=True)
        return torch.cat([x[:, :1], free_part, x[:, end:]], dim=1)

    opt = torch.optim.LBFGS(
        [z],
        lr=1.0,
        max_iter=int(iters),
        history_size=20,
        line_search_fn="strong_wolfe",
        tolerance_grad=1e-9,
        tolerance_change=1e-12,
    )

    with torch.no_grad():  # h per row: PACE_OVER_MEAN × its candidate's largest mean waypoint step
        mean_step = (x[:, 1:] - x[:, :-1]).norm(dim=-1).mean(dim=1).reshape(candidates, -1)
        pace = (PACE_OVER_MEAN * mean_step.amax(dim=1, keepdim=True)).expand_as(mean_step).reshape(-1, 1)

    if anchor is not None:
        a_traj = torch.as_tensor(np.asarray(anchor[0], float), dtype=torch.float64)
        a_mask = torch.as_tensor(np.asarray(anchor[1], float), dtype=torch.float64)[..., None]
        a_weight = float(anchor[2])

    def closure():
        opt.zero_grad()
        xx = full(z)
        value = planning_cost(xx) + BENDING_WEIGHT * smoothness_cost(xx) + PACE_WEIGHT * pace_cost(xx, pace)
        if anchor is not None:
            value = value + a_weight * (a_mask * (xx - a_traj) ** 2).sum()
        value.backward()
        return value

    with torch.enable_grad():
        opt.step(closure)
    with torch.no_grad():
        out = full(z).numpy()
    if not np.isfinite(out).all():  # never hand back a broken plan; the sample itself is still valid
        return x.numpy().copy()
    return out


def pace_cost(x: torch.Tensor, pace: torch.Tensor) -> torch.Tensor:
    """Σ max(0, ‖x_{t+1} − x_t‖ − h)² over x (R, T, 2), h (R, 1) metres per waypoint step."""
    step = x[:, 1:] - x[:, :-1]
    return (torch.relu(torch.sqrt((step * step).sum(-1) + 1e-12) - pace) ** 2).sum()


def energy_cholesky(m: int, pin_goal: bool) -> torch.Tensor:
    """Upper Cholesky factor R of the (m × m) Hessian ½∇² Σ‖Δx‖² over the free waypoints: tridiagonal
    (−1, 2, −1); the last diagonal entry is 1 when the goal waypoint is free (one neighbour)."""
    h = 2.0 * torch.eye(m, dtype=torch.float64)
    idx = torch.arange(m - 1)
    h[idx, idx + 1] = h[idx + 1, idx] = -1.0
    if not pin_goal:
        h[-1, -1] = 1.0
    return torch.linalg.cholesky(h).mT
