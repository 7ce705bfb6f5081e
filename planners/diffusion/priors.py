"""Partial trajectory priors (paper Sec. IV-D, V-B): a trajectory plus a mask of the waypoints it guides.

Priors are built in world metres; the sampler maps them into the data frame. Kinds:
  none                  no prior (pure cost guidance)
  uniform-sparse:K      straight line start→goal cut into T waypoints, K of them spread evenly
  prefix-ratio:R        the same line, its first R·T waypoints (R in [0, 1])
  file:PATH[:K]         a user trajectory (.npz with positions (N, T', 2) metres), resampled to T
  planner:NAME[:K]      another registered planner's plan (e.g. orca, straight), resampled to T
For file and planner priors K (default: every waypoint) picks the masked waypoints evenly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simplan.errors import UserError
from simplan.plan import load_plan
from simplan.scenario import Scenario


@dataclass(frozen=True, eq=False)
class Prior:
    trajectory: np.ndarray  # (N, T, 2) world metres
    mask: np.ndarray  # (N, T) bool: waypoints the prior guides
    spec: str  # how it was made, for report.json

    def describe(self) -> dict:
        return {"spec": self.spec, "masked_waypoints": int(self.mask[0].sum())}


def straight_line(starts: np.ndarray, goals: np.ndarray, horizon: int) -> np.ndarray:
    """(N, T, 2): each robot's start→goal segment cut into T evenly spaced waypoints."""
    s = np.linspace(0.0, 1.0, horizon)[None, :, None]
    return starts[:, None] + s * (goals - starts)[:, None]


def uniform_sparse_mask(horizon: int, k: int) -> np.ndarray:
    """K waypoints spread evenly over the horizon, both ends included (K ≥ 2)."""
    if not 1 <= k <= horizon:
        raise UserError(f"prior uniform-sparse:{k}: K must be in 1..{horizon} (the horizon T)")
    mask = np.zeros(horizon, bool)
    idx = [horizon - 1] if k == 1 else np.round(np.linspace(0, horizon - 1, k)).astype(int)
    mask[idx] = True
    return mask


def prefix_ratio_mask(horizon: int, r: float) -> np.ndarray:
    """The first round(r·T) waypoints."""
    if not (np.isfinite(r) and 0.0 <= r <= 1.0):
        raise UserError(f"prior prefix-ratio:{r}: R must be in [0, 1]")
    mask = np.zeros(horizon, bool)
    mask[: int(round(r * horizon))] = True
    return mask


def resample_in_time(positions: np.ndarray, horizon: int) -> np.ndarray:
    """(N, T', 2) → (N, T, 2) by linear interpolation on the plan's own clock (endpoints kept)."""
    src = np.linspace(0.0, 1.0, positions.shape[1])
    dst = np.linspace(0.0, 1.0, horizon)
    out = np.empty((positions.shape[0], horizon, 2))
    for i, p in enumerate(positions):
        out[i, :, 0] = np.interp(dst, src, p[:, 0])
        out[i, :, 1] = np.interp(dst, src, p[:, 1])
    return out


def _split_k(rest: str, spec: str, horizon: int) -> tuple[str, np.ndarray]:
    """'PATH' or 'PATH:K' → (PATH, mask)."""
    head, sep, tail = rest.rpartition(":")
    if sep and tail.isdigit():
        return head, uniform_sparse_mask(horizon, int(tail))
    return rest, np.ones(horizon, bool)


def make_prior(spec: str | None, scenario: Scenario, horizon: int, seed: int = 0) -> Prior | None:
    """Parse a `--prior` string into a Prior for this scenario (None for 'none')."""
    if spec is None or spec == "none":
        return None
    kind, _, arg = spec.partition(":")
    n = scenario.n_robots
    if kind in ("uniform-sparse", "prefix-ratio"):
        try:
            value = int(arg) if kind == "uniform-sparse" else float(arg)
        except ValueError:
            raise UserError(f"prior '{spec}': expected {kind}:<number>") from None
        mask = (
            uniform_sparse_mask(horizon, value)
            if kind == "uniform-sparse"
            else prefix_ratio_mask(horizon, value)
        )
        traj = straight_line(scenario.starts, scenario.goals, horizon)
    elif kind == "file":
        path, mask = _split_k(arg, spec, horizon)
        plan = load_plan(path, n_robots=n)
        traj = resample_in_time(plan.positions, horizon)
    elif kind == "planner":
        from simplan.registry import make_planner

        name, mask = _split_k(arg, spec, horizon)
        if name == "diffusion":
            raise UserError("prior planner:diffusion would call itself; name another planner")
        plan = make_planner(name).plan(scenario, seed=seed)
        traj = resample_in_time(plan.positions, horizon)
    else:
        raise UserError(
            f"unknown prior '{spec}' (choices: none, uniform-sparse:K, prefix-ratio:R, file:PATH, planner:NAME)"
        )
    return Prior(trajectory=traj, mask=np.broadcast_to(mask, (n, horizon)).copy(), spec=spec)
