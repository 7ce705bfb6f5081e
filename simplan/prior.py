"""Partial trajectory priors as data: a trajectory in world metres plus the mask of waypoints it guides.

Core type, so that anything above the planners (the closed loop's "remainder of the last plan") and any
planner can build and pass one; parsing `--prior` specs stays with the diffusion planner
(`planners/diffusion/priors.py`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simplan.errors import UserError


@dataclass(frozen=True, eq=False)
class Prior:
    trajectory: np.ndarray  # (N, T, 2) world metres
    mask: np.ndarray  # (N, T) bool: waypoints the prior guides
    spec: str  # how it was made, for report.json
    seconds: float | None = None  # the source plan's duration, when it came from a timed plan
    plan: object | None = None  # that timed plan itself (simplan.plan.Plan), unresampled
    # a closed loop's remainder of its last plan on a map: the planner keeps to it where nothing needs
    # otherwise (the diffusion refine's anchor, planners/diffusion/planner.py REPLAN_ANCHOR)
    anchored: bool = False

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
