"""Checks every Reference must pass before it is executed, and the makespan's lower bound.

- Limits on the samples, 2D norms: speed, acceleration, and jerk as the finite difference of the sampled
  accelerations (what the controller is fed), each ≤ its limit (per robot where robots differ).
- Swept pairwise distance of the TIMED reference: the controllers interpolate linearly between samples,
  so the closed-form distance of two linearly moving points (simplan.plan.segment_distances) on every
  sample interval is exact for what is tracked. It must be ≥ the plan's own minimum minus
  DISTANCE_TOLERANCE_M (the spline may pass 1.5 cm from each waypoint, for each of two robots); a plan
  minimum above INTERACTION_M counts as INTERACTION_M (a team spread wide need not stay spread).
"""

from __future__ import annotations

import numpy as np
from ruckig import InputParameter, Ruckig, Trajectory

from simplan.plan import min_pairwise_distance, segment_distances

DISTANCE_TOLERANCE_M = 0.05
INTERACTION_M = 1.5  # robots farther apart than this never interact: a plan minimum above it counts as it
LIMIT_TOLERANCE = 1e-3  # relative: float noise of the finite differences


def limit_ratios(ref, v_max, a_max, j_max) -> dict:
    """Largest measured/limit ratio of speed, acceleration and jerk over all robots and samples."""
    n = ref.n_robots
    v_max, a_max, j_max = (np.broadcast_to(np.asarray(x, float), (n,)) for x in (v_max, a_max, j_max))
    v = np.linalg.norm(ref.velocities, axis=-1).max(axis=1) / v_max
    a = np.linalg.norm(ref.accelerations, axis=-1).max(axis=1) / a_max
    j = np.zeros(n)
    if ref.positions.shape[1] > 1:
        j = np.linalg.norm(np.diff(ref.accelerations, axis=1), axis=-1).max(axis=1) / ref.control_dt / j_max
    return {"speed": float(v.max()), "acceleration": float(a.max()), "jerk": float(j.max())}


def swept_min_distance(positions: np.ndarray, near_m: float = 0.0) -> float:
    """Smallest centre distance of any two robots over time, between samples too (linear motion).

    Broad phase: same-time distances on the samples thinned to ≤ 0.1 m steps; only pairs that come within
    near_m + 0.5 m + twice the thinned step there are checked exactly (segment distances on every
    sample interval), so 100 robots are not N² × samples. The others are at least that far apart.
    """
    n, s, _ = positions.shape
    if n < 2:
        return float("inf")
    steps = np.linalg.norm(np.diff(positions, axis=1), axis=-1) if s > 1 else np.zeros((n, 1))
    every = max(1, int(0.1 / max(float(steps.max()), 1e-9)))
    coarse = positions[:, ::every]
    reach = every * float(steps.max())
    i, j = np.triu_indices(n, 1)
    near = np.empty(len(i))
    for k in range(0, len(i), 4096):  # bounded memory
        near[k : k + 4096] = np.linalg.norm(coarse[i[k : k + 4096]] - coarse[j[k : k + 4096]], axis=-1).min(
            axis=1
        )
    cand = near <= max(near_m, 0.0) + 0.5 + 2 * reach
    best = float(near[~cand].min()) if (~cand).any() else float("inf")
    i, j = i[cand], j[cand]
    chunk = max(1, 2_000_000 // max(s, 1))  # pairs per batch: bounded memory
    for k in range(0, len(i), chunk):
        a, b = i[k : k + chunk], j[k : k + chunk]
        if s > 1:
            d = segment_distances(positions[a, :-1], positions[a, 1:], positions[b, :-1], positions[b, 1:])
        else:
            d = np.linalg.norm(positions[a] - positions[b], axis=-1)
        best = min(best, float(d.min()))
    return best


def prove(ref, plan_positions: np.ndarray, v_max, a_max, j_max, plan_min: float | None = None) -> dict:
    """The `timing.proof` section: measured ratios, distances, and `ok` when all of them hold."""
    ratios = limit_ratios(ref, v_max, a_max, j_max)
    if plan_min is None:
        plan_min = min_pairwise_distance(plan_positions)[0]
    need = min(plan_min, INTERACTION_M) - DISTANCE_TOLERANCE_M
    swept = swept_min_distance(ref.positions, need if np.isfinite(need) else 0.0)
    ok_limits = max(ratios.values()) <= 1.0 + LIMIT_TOLERANCE
    ok_distance = not np.isfinite(plan_min) or swept >= need
    return {
        "ok": bool(ok_limits and ok_distance),
        "limit_ratios": ratios,
        "min_distance_m": _finite(swept),
        "plan_min_distance_m": _finite(plan_min),
        "distance_tolerance_m": DISTANCE_TOLERANCE_M,
    }


def _finite(x):
    return float(x) if np.isfinite(x) else None


def rest_to_rest_s(distance: float, v_max: float, a_max: float, j_max: float) -> float:
    """Time-optimal 1D rest-to-rest motion over `distance` at the limits (ruckig)."""
    if distance <= 0:
        return 0.0
    inp = InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [float(distance)]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v_max], [a_max], [j_max]
    traj = Trajectory(1)
    Ruckig(1).calculate(inp, traj)
    return float(traj.duration)


def lower_bound_s(starts, goals, v_max, a_max, j_max) -> float:
    """The makespan no timing can beat: the slowest robot alone, straight from start to goal, at its
    limits, rest to rest."""
    d = np.linalg.norm(np.asarray(goals, float) - np.asarray(starts, float), axis=-1)
    v = np.broadcast_to(np.asarray(v_max, float), d.shape)
    return max([rest_to_rest_s(float(x), float(vm), a_max, j_max) for x, vm in zip(d, v)] + [0.0])
