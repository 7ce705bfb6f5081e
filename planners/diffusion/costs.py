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
    # > 0: the collision term sums only (pair, block of this many time steps) whose bounding boxes come
    # closer than d_robot (exact: elsewhere the hinge and its gradient are 0); memory then grows with the
    # robots that actually meet, not with N² × T (0: every pair at every step, the paper's sum)
    pair_window: int = 0
    # a second, stiff pair of hinges at the hard distances the plan check demands (plus a little): the
    # comfort hinges above rest farther out and, where a crowd or a narrow street cannot give that much
    # room, the solve would otherwise settle wherever their pulls balance, inside the hard margins
    hard: float = 0.0  # weight (0: off)
    hard_robot: float = 0.0  # m, centre distance between robots
    hard_obstacle: float = 0.0  # m, centre clearance from obstacles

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
    return sdf_costs(x, field, (d_safe,))[0]


def sdf_costs(x: torch.Tensor, field: ObstacleField, distances) -> list[torch.Tensor]:
    """sdf_cost at each of `distances`, the field evaluated once."""
    if len(field) == 0:
        return [x.new_zeros(()) for _ in distances]
    d = field.sdf_torch(x, below=max(distances))  # (the hinges are 0 from there on)
    return [(torch.relu(ds - d) ** 2).sum() for ds in distances]


def goal_cost(x: torch.Tensor, goals: torch.Tensor) -> torch.Tensor:
    """Σ_i ‖x_T − g_i‖²."""
    return ((x[:, -1] - goals) ** 2).sum()


def collision_cost(x: torch.Tensor, d_robot: float, window: int = 0) -> torch.Tensor:
    """Σ_t Σ_{i<j} max(0, d_robot − ‖x_t^i − x_t^j‖)²; x is (N, T, 2) or (B, N, T, 2) (B candidates,
    robots of different candidates never interact). `window` > 0 sums only the blocks of `window` steps
    that `active_blocks` finds (same value)."""
    return collision_costs(x, (d_robot,), window)[0]


def collision_costs(x: torch.Tensor, distances, window: int = 0) -> list[torch.Tensor]:
    """collision_cost at each of `distances`, the pair distances computed once."""
    n = x.shape[-3]
    if n < 2:
        return [x.new_zeros(()) for _ in distances]
    i, j = torch.triu_indices(n, n, offset=1, device=x.device)
    valid = None
    if window > 0:
        diff, valid = _active_differences(x if x.dim() == 4 else x[None], max(distances), i, j, int(window))
    else:
        diff = x[..., i, :, :] - x[..., j, :, :]  # (..., P, T, 2)
    dist = torch.sqrt((diff * diff).sum(-1) + 1e-12)
    hinges = [torch.relu(d - dist) ** 2 for d in distances]
    return [(h if valid is None else h * valid).sum() for h in hinges]


PAIR_CHUNK = 4096  # pairs per bounding-box test: bounds that test's memory at any N


def active_blocks(xw: torch.Tensor, d_robot: float, i: torch.Tensor, j: torch.Tensor):
    """(candidate, pair, block) indices where robots i[p] and j[p] of xw (B, N, W, L, 2) (W blocks of L
    steps) can come closer than d_robot: their block bounding boxes are closer than that on both axes."""
    lo, hi = xw.amin(3), xw.amax(3)  # (B, N, W, 2)
    found = []
    for a in range(0, len(i), PAIR_CHUNK):
        ii, jj = i[a : a + PAIR_CHUNK], j[a : a + PAIR_CHUNK]
        gap = torch.maximum(lo[:, ii] - hi[:, jj], lo[:, jj] - hi[:, ii])  # (B, p, W, 2)
        b, p, w = (gap < d_robot).all(-1).nonzero(as_tuple=True)
        found.append((b, p + a, w))
    return tuple(torch.cat(parts) for parts in zip(*found))


def _active_differences(x: torch.Tensor, reach: float, i, j, window: int):
    """Differences (K, window, 2) of the (candidate, pair, block) entries closer than `reach`, and which
    of their steps are real (the padding to whole blocks repeats the last step: counted once)."""
    bsz, n, t, _ = x.shape
    blocks = -(-t // window)
    pad = blocks * window - t
    xp = torch.cat([x, x[:, :, -1:].expand(bsz, n, pad, 2)], dim=2) if pad else x
    xw = xp.reshape(bsz, n, blocks, window, 2)
    with torch.no_grad():
        b, p, w = active_blocks(xw.detach(), reach, i, j)
    valid = None
    if pad:
        valid = (w[:, None] * window + torch.arange(window, device=x.device)) < t
    return xw[b, i[p], w] - xw[b, j[p], w], valid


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


TERMS = ("vel", "sdf", "goal", "col", "smooth", "energy", "hard")


class PlanningCost:
    """C(X) for one scenario: goals and obstacles fixed, evaluated on world-metre trajectories.

    x is (B·N, T, 2): B candidates of the N robots, candidate-major; the collision term couples robots
    within a candidate only."""

    def __init__(self, config: CostConfig, goals: torch.Tensor, field: ObstacleField, candidates: int = 1):
        self.config = config
        self.goals = goals
        self.field = field
        self.candidates = int(candidates)

    def terms(self, x: torch.Tensor) -> dict[str, torch.Tensor]:
        """Unweighted terms; a zero-weight term is skipped (its value reads 0)."""
        c = self.config
        zero = x.new_zeros(())
        xs = swept(x, c.sweep) if (c.sdf or c.col or c.hard) and c.sweep else x
        teams = xs.reshape(self.candidates, -1, *xs.shape[1:])
        # the hard hinges share the comfort hinges' distances (one field and one pair evaluation)
        sdf = sdf_costs(xs, self.field, (c.d_safe, c.hard_obstacle)) if c.sdf or c.hard else [zero, zero]
        col = (
            collision_costs(teams, (c.d_robot, c.hard_robot), c.pair_window)
            if c.col or c.hard
            else [zero, zero]
        )
        return {
            "vel": velocity_cost(x, c.dt, c.v_max) if c.vel else zero,
            "sdf": sdf[0] if c.sdf else zero,
            "goal": goal_cost(x, self.goals) if c.goal else zero,
            "col": col[0] if c.col else zero,
            "smooth": smoothness_cost(x) if c.smooth else zero,
            "energy": energy_cost(x) if c.energy else zero,
            "hard": sdf[1] + col[1] if c.hard else zero,
        }

    def total(self, terms: dict[str, torch.Tensor]) -> torch.Tensor:
        c = self.config
        return sum(getattr(c, name) * terms[name] for name in TERMS)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return self.total(self.terms(x))
