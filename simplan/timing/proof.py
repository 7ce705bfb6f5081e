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

from simplan.plan import segment_distances
from simplan.timing.phase import norm2d

DISTANCE_TOLERANCE_M = 0.05
INTERACTION_M = 1.5  # robots farther apart than this never interact: a plan minimum above it counts as it
LIMIT_TOLERANCE = 1e-3  # relative: float noise of the finite differences


def limit_ratios(ref, v_max, a_max, j_max) -> dict:
    """Largest measured/limit ratio of speed, acceleration and jerk over all robots and samples."""
    n = ref.n_robots
    v_max, a_max, j_max = (np.broadcast_to(np.asarray(x, float), (n,)) for x in (v_max, a_max, j_max))
    v = norm2d(ref.velocities).max(axis=1) / v_max
    a = norm2d(ref.accelerations).max(axis=1) / a_max
    j = np.zeros(n)
    if ref.positions.shape[1] > 1:
        j = norm2d(np.diff(ref.accelerations, axis=1)).max(axis=1) / ref.control_dt / j_max
    return {"speed": float(v.max()), "acceleration": float(a.max()), "jerk": float(j.max())}


def swept_min_distance(positions: np.ndarray) -> float:
    """Smallest centre distance of any two robots over time, between samples too (linear motion), exact.

    Branch and bound, so 100 robots are not N² × samples: the same-time distances D on every k-th sample
    (k such that no robot moves more than r ≤ 0.1 m in k samples) bound the minimum from above; within a
    window of k samples two robots are at least max(D_c, D_c+1) − 2r apart, so only the windows whose
    bound falls below the best D are checked exactly (segment distances on each sample interval).
    """
    n, s, _ = positions.shape
    if n < 2:
        return float("inf")
    if s == 1:  # one sample: the same-time distances are all there is
        i, j = np.triu_indices(n, 1)
        return float(np.linalg.norm(positions[i, 0] - positions[j, 0], axis=-1).min())
    step = float(np.linalg.norm(np.diff(positions, axis=1), axis=-1).max())
    every = int(max(1, min(s - 1, 0.1 / max(step, 1e-9))))
    marks = np.unique(np.r_[np.arange(0, s, every), s - 1])  # coarse samples, the last one included
    coarse = positions[:, marks]  # (N, C, 2)
    reach = every * step
    i, j = np.triu_indices(n, 1)
    chunk = max(1, 4_000_000 // (2 * len(marks)))  # pairs per batch: bounded memory
    d = np.empty((len(i), len(marks)))
    for k in range(0, len(i), chunk):
        d[k : k + chunk] = np.linalg.norm(coarse[i[k : k + chunk]] - coarse[j[k : k + chunk]], axis=-1)
    best = float(d.min())
    low = np.maximum(d[:, :-1], d[:, 1:]) - 2 * reach  # (P, C-1) lower bound per window
    pair, win = np.nonzero(low < best)
    if len(pair) == 0:
        return best
    offs = np.arange(every)
    for k in range(0, len(pair), max(1, 1_000_000 // every)):
        p, w = pair[k : k + 1_000_000 // every], win[k : k + 1_000_000 // every]
        t = np.minimum(marks[w][:, None] + offs[None], marks[w + 1][:, None] - 1)  # (W, every) intervals
        a, b = i[p][:, None], j[p][:, None]
        dd = segment_distances(positions[a, t], positions[a, t + 1], positions[b, t], positions[b, t + 1])
        best = min(best, float(dd.min()))
    return best


def prove(ref, plan_positions: np.ndarray, v_max, a_max, j_max, plan_min: float | None = None) -> dict:
    """The `timing.proof` section: measured ratios, distances, and `ok` when all of them hold."""
    ratios = limit_ratios(ref, v_max, a_max, j_max)
    if plan_min is None:
        plan_min = swept_min_distance(plan_positions)
    need = min(plan_min, INTERACTION_M) - DISTANCE_TOLERANCE_M
    swept = swept_min_distance(ref.positions)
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
