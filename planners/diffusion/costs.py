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


def collision_cost(x: torch.Tensor, d_robot: float) -> torch.Tensor:
    """Σ_t Σ_{i<j} max(0, d_robot − ‖x_t^i − x_t^j‖)²."""
    n = x.shape[0]
    if n < 2:
        return x.new_zeros(())
    i, j = torch.triu_indices(n, n, offset=1, device=x.device)
    diff = x[i] - x[j]  # (P, T, 2)
    dist = torch.sqrt((diff * diff).sum(-1) + 1e-12)
    return (torch.relu(d_robot - dist) ** 2).sum()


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
    """C(X) for one scenario: goals and obstacles fixed, evaluated on world-metre trajectories."""

    def __init__(self, config: CostConfig, goals: torch.Tensor, field: ObstacleField):
        self.config = config
        self.goals = goals
        self.field = field

    def terms(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        """Unweighted terms; a zero-weight term is skipped (its value reads 0)."""
        c = self.config
        zero = x.new_zeros(())
        return {
            "vel": velocity_cost(x, c.dt, c.v_max) if c.vel else zero,
            "sdf": sdf_cost(x, self.field, c.d_safe) if c.sdf else zero,
            "goal": goal_cost(x, self.goals) if c.goal else zero,
            "col": collision_cost(x, c.d_robot) if c.col else zero,
            "smooth": smoothness_cost(x) if c.smooth else zero,
            "energy": energy_cost(x) if c.energy else zero,
        }

    def total(self, terms: dict[str, torch.Tensor]) -> torch.Tensor:
        c = self.config
        return sum(getattr(c, name) * terms[name] for name in TERMS)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return self.total(self.terms(x))
