"""The planning cost C(X) of the paper (Sec. IV-F), in world metres, vectorised over N robots × T waypoints.

C = λ_vel C_vel + λ_sdf C_sdf + λ_goal C_goal + λ_col C_col + λ_sm C_sm, each term a sum of squared
hinge or squared-norm penalties exactly as the paper writes them. Every term is its own function so it
can be checked against a plain loop, and the total is differentiable through torch autograd.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import torch

from simplan.geometry import ObstacleField


@dataclass(frozen=True)
class CostConfig:
    """Weights and constants; the defaults are the paper's (Sec. V-A)."""

    vel: float = 0.2
    sdf: float = 0.1
    goal: float = 1.0
    col: float = 0.25
    smooth: float = 0.002
    energy: float = 0.0  # not in the paper: path energy Σ‖Δx‖², pulls paths straight and evenly spaced
    v_max: float = 1.0  # m/s
    d_safe: float = 1.0  # m, desired centre clearance from obstacles
    d_robot: float = 1.0  # m, desired centre distance between robots
    dt: float = 0.1  # s between waypoints
    # points between waypoints at which the obstacle and collision hinges are also evaluated (0: the
    # paper's waypoints only); the refine uses them so that segments, not only waypoints, keep clear
    sweep: int = 0

    def to_dict(self) -> dict:
        return asdict(self)

    def without_collision(self) -> CostConfig:
        """Single-agent multimodality: the N 'robots' are candidate solutions of one task."""
        return replace(self, col=0.0)


def velocity_cost(x: torch.Tensor, dt: float, v_max: float) -> torch.Tensor:
    """Σ_i Σ_t max(0, ‖(x_{t+1} − x_t)/Δt‖ − v_max)²; x is (N, T, 2)."""
    v = (x[:, 1:] - x[:, :-1]) / dt
    speed = torch.sqrt((v * v).sum(-1) + 1e-12)
    return (torch.relu(speed - v_max) ** 2).sum()


def sdf_cost(x: torch.Tensor, field: ObstacleField, d_safe: float) -> torch.Tensor:
    """Σ_i Σ_t max(0, d_safe − D(x_t))²; zero without obstacles."""
    if len(field) == 0:
        return x.new_zeros(())
    return (torch.relu(d_safe - field.sdf_torch(x)) ** 2).sum()


def goal_cost(x: torch.Tensor, goals: torch.Tensor) -> torch.Tensor:
    """Σ_i ‖x_T − g_i‖²."""
    return ((x[:, -1] - goals) ** 2).sum()


def collision_cost(x: torch.Tensor, d_robot: float, pairs: torch.Tensor | None = None) -> torch.Tensor:
    """Σ_t Σ_{i<j} max(0, d_robot − ‖x_t^i − x_t^j‖)²; x is (N, T, 2) or (B, N, T, 2) (B candidates,
    robots of different candidates never interact). `pairs` (2, P) restricts the sum to those pairs."""
    n = x.shape[-3]
    if n < 2:
        return x.new_zeros(())
    i, j = pairs if pairs is not None else torch.triu_indices(n, n, offset=1, device=x.device)
    diff = x[..., i, :, :] - x[..., j, :, :]  # (..., P, T, 2)
    dist = torch.sqrt((diff * diff).sum(-1) + 1e-12)
    return (torch.relu(d_robot - dist) ** 2).sum()


def near_pairs(x: torch.Tensor, reach: float) -> torch.Tensor:
    """(2, P) robot pairs whose paths' bounding boxes (over every candidate of x (B, N, T, 2)) come
    within `reach` metres: the others cannot meet the collision hinge, so it skips them. With N robots
    spread over a map P grows far slower than N²."""
    lo = x.amin(dim=(0, 2)) - reach / 2  # (N, 2)
    hi = x.amax(dim=(0, 2)) + reach / 2
    n = x.shape[1]
    i, j = torch.triu_indices(n, n, offset=1, device=x.device)
    overlap = ((lo[i] <= hi[j]) & (lo[j] <= hi[i])).all(-1)
    return torch.stack([i[overlap], j[overlap]])


def swept(x: torch.Tensor, k: int) -> torch.Tensor:
    """x (..., T, 2) with k evenly spaced points inserted in every segment: (..., (T − 1)(k + 1) + 1, 2)."""
    if k <= 0:
        return x
    s = torch.arange(1, k + 1, dtype=x.dtype, device=x.device) / (k + 1)
    a, b = x[..., :-1, None, :], x[..., 1:, None, :]
    inner = a + s[:, None] * (b - a)  # (..., T−1, k, 2)
    body = torch.cat([a, inner], dim=-2).flatten(-3, -2)
    return torch.cat([body, x[..., -1:, :]], dim=-2)


def smoothness_cost(x: torch.Tensor) -> torch.Tensor:
    """Σ_i Σ_t ‖x_{t+1} − 2 x_t + x_{t−1}‖²."""
    acc = x[:, 2:] - 2 * x[:, 1:-1] + x[:, :-2]
    return (acc * acc).sum()


def energy_cost(x: torch.Tensor) -> torch.Tensor:
    """Σ_i Σ_t ‖x_{t+1} − x_t‖²: with fixed ends its minimum is the evenly spaced straight line, and by
    Cauchy–Schwarz it bounds length² / (T − 1), so lowering it shortens detours (not in the paper)."""
    d = x[:, 1:] - x[:, :-1]
    return (d * d).sum()


TERMS = ("vel", "sdf", "goal", "col", "smooth", "energy")


class PlanningCost:
    """C(X) for one scenario: goals and obstacles fixed, evaluated on world-metre trajectories.

    x is (B·N, T, 2): B candidates of the N robots, candidate-major; the collision term couples robots
    within a candidate only. `pairs` (optional, (2, P)) limits it to robot pairs that can meet."""

    def __init__(self, config: CostConfig, goals: torch.Tensor, field: ObstacleField, candidates: int = 1):
        self.config = config
        self.goals = goals
        self.field = field
        self.candidates = int(candidates)
        self.pairs: torch.Tensor | None = None

    def terms(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        """Unweighted terms; a zero-weight term is skipped (its value reads 0)."""
        c = self.config
        zero = x.new_zeros(())
        xs = swept(x, c.sweep) if (c.sdf or c.col) and c.sweep else x
        teams = xs.reshape(self.candidates, -1, *xs.shape[1:])
        return {
            "vel": velocity_cost(x, c.dt, c.v_max) if c.vel else zero,
            "sdf": sdf_cost(xs, self.field, c.d_safe) if c.sdf else zero,
            "goal": goal_cost(x, self.goals) if c.goal else zero,
            "col": collision_cost(teams, c.d_robot, self.pairs) if c.col else zero,
            "smooth": smoothness_cost(x) if c.smooth else zero,
            "energy": energy_cost(x) if c.energy else zero,
        }

    def total(self, terms: dict[str, torch.Tensor]) -> torch.Tensor:
        c = self.config
        return sum(getattr(c, name) * terms[name] for name in TERMS)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return self.total(self.terms(x))
