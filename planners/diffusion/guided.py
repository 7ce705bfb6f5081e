"""The guided reverse process of the paper (Sec. IV-C..E, Appendix), all N robots in one batch.

One reverse step, data frame (start at origin, ÷ scale):
    X_k → x̂0 = (X_k − √(1−ᾱ_k) ε_θ) / √ᾱ_k
        → x̂0_mask = M⊙(w_t X^prior + (1−w_t) x̂0) + (1−M)⊙x̂0
        → x̂0^g   = x̂0_mask − η ∇ C(x̂0_mask)          (C in world metres; gradient only through C)
        → X_{k−1}^pred from q(X_{k−1} | X_k, x̂0^g)  (DDPM posterior, or DDIM with ε implied by x̂0^g)
        → X_{k−1} = M⊙(w_t X_{k−1}^prior + (1−w_t) X_{k−1}^pred) + (1−M)⊙X_{k−1}^pred,
          X_{k−1}^prior = √ᾱ_{k−1} X^prior + √(1−ᾱ_{k−1}) ε.
w_t = ½ (e^{λ t/K} − 1)/(e^λ − 1), t the paper's step number (t = K first, 0.5; → 0 at the clean end).
The start waypoint is the robot's start exactly (origin of the data frame) after every operation.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import torch

from planners.diffusion.costs import TERMS, CostConfig, PlanningCost
from planners.diffusion.process import DiffusionSchedule
from planners.diffusion.refine import refine
from simplan.errors import UserError
from simplan.geometry import ObstacleField
from simplan.prior import Prior


def prior_weight(t, K: int, lam: float = 2.0):
    """w_t = ½ (exp(λ t/K) − 1) / (exp(λ) − 1): 0.5 at t = K, 0 at t = 0, convex in t."""
    return 0.5 * (math.exp(lam * t / K) - 1.0) / (math.exp(lam) - 1.0)


@dataclass(frozen=True)
class SamplerConfig:
    steps: int = 300  # DDIM steps (ignored by DDPM, which takes all K)
    method: str = "ddim"  # "ddim" | "ddpm"
    guidance_step: float = 0.0025  # η
    prior_lambda: float = 2.0  # λ of w_t
    # lower bound on w_t (0 = the paper): a dense space-time prior among obstacles is held at this
    # weight down to the clean end, so the sample keeps the prior's homotopy (which side of each wall)
    prior_floor: float = 0.0
    cost: CostConfig = field(default_factory=CostConfig)
    pin_goal: bool = False  # force the last waypoint onto the goal after each step (off in the paper)
    clip_x0: float | None = 2.0  # bound on |x̂0| in the data frame (data reach 1.73); None disables
    # Largest guidance displacement of one waypoint in one step, metres (None = the paper's plain step).
    # With η = 0.0025 the velocity term's step × curvature is ~40 on zig-zag modes, so a poorly denoised
    # x̂0 makes the plain step diverge; bounding it keeps every well-behaved step exactly the paper's.
    max_guidance_m: float | None = None
    scale: float = 10.0  # data frame: metres per unit
    record_steps: tuple[int, ...] = ()  # reverse-step indices (0 = first) at which to keep x̂0^g
    start_level: int | None = None  # warm start: begin at this DDIM step index from the noised prior
    # L-BFGS iterations on the final sample (refine.py), with refine_cost's weights (None: `cost`)
    refine_iters: int = 0
    refine_cost: CostConfig | None = None
    # × Σ mask ‖x − prior‖² in the refine (0: none; a closed loop's replans, planner.REPLAN_ANCHOR)
    refine_anchor: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)

    def with_costs(self, change) -> SamplerConfig:
        """`change` (CostConfig → CostConfig) applied to every cost the sampler uses: guidance and refine."""
        refine = change(self.refine_cost) if self.refine_cost is not None else None
        return replace(self, cost=change(self.cost), refine_cost=refine)


@dataclass
class SampleResult:
    positions: np.ndarray  # (N, T, 2) world metres
    cost_history: dict[str, np.ndarray]  # term → (S,) values at x̂0_mask per step
    snapshots: dict[int, np.ndarray]  # step index → (N, T, 2) world x̂0^g
    wall_seconds: float
    network_seconds: float
    raw_positions: np.ndarray | None = None  # the sample before the refine (None without one)


def _timesteps(schedule: DiffusionSchedule, config: SamplerConfig) -> list[int]:
    if config.method == "ddpm":
        return list(range(schedule.K - 1, -1, -1))
    if config.method != "ddim":
        raise UserError(f"sampler method must be ddim or ddpm, got {config.method!r}")
    if not 1 <= config.steps <= schedule.K:
        raise UserError(f"--steps {config.steps}: must be in 1..{schedule.K}")
    return schedule.ddim_timesteps(config.steps)


def _limit(step: torch.Tensor, config: SamplerConfig, scale: float) -> torch.Tensor:
    """Bound each waypoint's guidance displacement to max_guidance_m (no-op when None)."""
    if config.max_guidance_m is None:
        return step
    norm = torch.sqrt((step * step).sum(-1, keepdim=True) + 1e-20)
    return step * torch.clamp(config.max_guidance_m / scale / norm, max=1.0)


def _guidance_step(cost, x, scale, start_t, config) -> tuple[torch.Tensor, torch.Tensor]:
    """η ∇C at x (data frame, C in world metres), bounded per waypoint; and the detached cost values
    (the terms in TERMS order, then the total) as one tensor, so recording them costs one sync."""
    with torch.enable_grad():
        xg = x.detach().requires_grad_(True)
        terms = cost.terms(xg * scale + start_t)
        total = cost.total(terms)
        (grad,) = torch.autograd.grad(total, xg)
    values = torch.stack([terms[name] for name in TERMS] + [total]).detach()
    return _limit(config.guidance_step * grad, config, scale), values


@torch.no_grad()
def guided_sample(
    model: torch.nn.Module,
    schedule: DiffusionSchedule,
    starts: np.ndarray,
    goals: np.ndarray,
    obstacles: ObstacleField,
    prior: Prior | None,
    config: SamplerConfig,
    generator: torch.Generator,
    horizon: int = 60,
    candidates: int = 1,
) -> SampleResult:
    """Sample N trajectories (one per robot) jointly, `candidates` independent joint samples in one
    network batch (candidate-major rows); returns world-metre positions (B·N, T, 2) and diagnostics."""
    dev = next(model.parameters()).device
    b = int(candidates)
    starts, goals = np.tile(starts, (b, 1)), np.tile(goals, (b, 1))
    n = len(starts)
    scale = config.scale
    start_t = torch.as_tensor(starts, dtype=torch.float32, device=dev)[:, None]  # (B·N, 1, 2)
    goals_t = torch.as_tensor(goals, dtype=torch.float32, device=dev)
    cost = PlanningCost(config.cost, goals_t, obstacles, candidates=b)
    ts = _timesteps(schedule, config)
    reach = torch.linalg.norm(goals_t - start_t[:, 0], dim=-1).max()

    if prior is not None:
        traj = torch.as_tensor(np.tile(prior.trajectory, (b, 1, 1)), dtype=torch.float32, device=dev)
        x_prior = (traj - start_t) / scale
        mask = torch.as_tensor(np.tile(prior.mask, (b, 1)), device=dev)[..., None].to(torch.float32)
        mask[:, 0] = 0.0  # the start is pinned exactly anyway
        reach = torch.maximum(reach, torch.linalg.norm(traj - start_t, dim=-1).max())
    # |x̂0| bound: the data's reach (clip_x0), or farther on maps larger than the 10 m data frame
    clip = None if config.clip_x0 is None else max(config.clip_x0, 1.25 * float(reach) / scale)
    shape = (n, horizon, 2)

    def randn():
        return torch.randn(shape, generator=generator, device=generator.device).to(dev)

    def pin(x, goal_frame=None):
        x = x.clone()
        x[:, 0] = 0.0
        if goal_frame is not None:
            x[:, -1] = goal_frame
        return x

    goal_frame = (cost.goals - start_t[:, 0]) / scale if config.pin_goal else None
    x = randn()
    first = 0
    if config.start_level is not None:
        if prior is None:
            raise UserError("a warm start needs a prior to start from")
        first = int(config.start_level)
        if not 0 <= first < len(ts):
            raise UserError(f"warm start level {first} outside 0..{len(ts) - 1}")
        x = schedule.q_sample(x_prior, ts[first], x)
    x = pin(x, goal_frame)

    history = {name: [] for name in TERMS + ("total",)}
    snapshots: dict[int, np.ndarray] = {}
    t_wall = time.perf_counter()
    t_net = 0.0
    kk = torch.empty(n, dtype=torch.long, device=dev)
    for i in range(first, len(ts)):
        k = ts[i]
        k_prev = ts[i + 1] if i + 1 < len(ts) else -1
        w = max(prior_weight(k + 1, schedule.K, config.prior_lambda), config.prior_floor)  # k: step k+1

        t0 = time.perf_counter()
        eps = model(x, kk.fill_(k))
        t_net += time.perf_counter() - t0
        x0 = schedule.predict_x0(x, k, eps)
        if clip is not None:
            x0 = x0.clamp(-clip, clip)
        x0 = pin(x0, goal_frame)
        if prior is not None:
            x0 = x0 + mask * w * (x_prior - x0)

        # one gradient step on the planning cost, evaluated in world metres
        step, values = _guidance_step(cost, x0, scale, start_t, config)
        x0g = pin(x0 - step, goal_frame)
        for name, v in zip(TERMS + ("total",), values.tolist()):
            history[name].append(v)
        if i in config.record_steps:
            snapshots[i] = (x0g * scale + start_t).cpu().numpy()

        if config.method == "ddim":
            x_pred = schedule.ddim_step(x, k, k_prev, x0g, schedule.eps_from_x0(x, k, x0g))
        else:
            x_pred = schedule.ddpm_step(x, k, x0g, randn())
        if prior is not None:
            ab_prev = float(schedule.ab_ext[k_prev + 1])
            x_prior_noisy = math.sqrt(ab_prev) * x_prior + math.sqrt(1.0 - ab_prev) * randn()
            x_pred = x_pred + mask * w * (x_prior_noisy - x_pred)
        x = pin(x_pred, goal_frame)
        if not torch.isfinite(x).all():
            raise UserError(
                f"sampling produced NaN/inf at reverse step {i} (diffusion index {k}); no plan returned"
            )

    positions = (x * scale + start_t).cpu().numpy().astype(np.float64)
    positions[:, 0] = starts  # exact, not float32-rounded
    if config.pin_goal:
        positions[:, -1] = goals
    raw = positions.copy() if config.refine_iters > 0 else None
    if config.refine_iters > 0:
        refine_cost = config.refine_cost or config.cost
        anchor = None
        if prior is not None and config.refine_anchor > 0:
            anchor = (np.tile(prior.trajectory, (b, 1, 1)), np.tile(prior.mask, (b, 1)), config.refine_anchor)
        positions = refine(
            positions, goals, obstacles, refine_cost, config.refine_iters, config.pin_goal, b, anchor
        )
    return SampleResult(
        positions=positions,
        cost_history={k: np.asarray(v) for k, v in history.items()},
        snapshots=snapshots,
        wall_seconds=time.perf_counter() - t_wall,
        network_seconds=t_net,
        raw_positions=raw,
    )
