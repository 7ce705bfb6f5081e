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

import numpy as np

from simplan.errors import UserError
from simplan.plan import load_plan
from simplan.prior import (
    Prior,
    prefix_ratio_mask,
    resample_in_time,
    straight_line,
    uniform_sparse_mask,
)
from simplan.scenario import Scenario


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
