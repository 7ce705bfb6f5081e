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
from scipy.spatial import cKDTree

from simplan.plan import segment_distances
from simplan.timing.phase import max_norm_ratio

DISTANCE_TOLERANCE_M = 0.05
INTERACTION_M = 1.5  # robots farther apart than this never interact: a plan minimum above it counts as it
LIMIT_TOLERANCE = 1e-3  # relative: float noise of the finite differences


def limit_ratios(ref, v_max, a_max, j_max) -> dict:
    """Largest measured/limit ratio of speed, acceleration and jerk over all robots and samples."""
    n = ref.n_robots
    v_max, a_max, j_max = (np.broadcast_to(np.asarray(x, float), (n,)) for x in (v_max, a_max, j_max))
    # Kept on the reference per set of limits: the per-robot timing checks its result, then proves it.
    memo = ref.__dict__.setdefault("_limit_ratios", {})
    key = (v_max.tobytes(), a_max.tobytes(), j_max.tobytes())
    if key not in memo:
        memo[key] = _limit_ratios(ref, v_max, a_max, j_max)
    return dict(memo[key])


def _limit_ratios(ref, v_max, a_max, j_max) -> dict:
    v = max_norm_ratio(ref.velocities, 1, v_max)
    a = max_norm_ratio(ref.accelerations, 1, a_max)
    j = 0.0
    if ref.positions.shape[1] > 1:
        j = max_norm_ratio(np.diff(ref.accelerations, axis=1), 1, j_max, ref.control_dt)
    return {"speed": v, "acceleration": a, "jerk": j}


def swept_min_distance(positions: np.ndarray, guess: float | None = None) -> float:
    """Smallest centre distance of any two robots over time, between samples too (linear motion), exact.

    Branch and bound, so 100 robots are not N² × samples: the same-time distances D on every k-th sample
    (k such that no robot moves more than 0.1 m in k samples) bound the minimum from above. Within the
    window of samples between two such marks robot i stays within R_i of where it is at either mark
    (its path length in the window), so
    two robots are at least max(D_c, D_c+1) − R_i − R_j apart there. Windows are checked
    exactly (segment distances on each sample interval) in order of that bound, until the bound reaches
    the best distance found: the result is the exact minimum either way, the same value as checking all.
    Large teams find the close pairs at the marks with a k-d tree instead of all N² distances; `guess`
    (a distance the minimum is likely near, e.g. the plan's for its timed reference) only sets the
    tree's first search radius, never the result.
    """
    n, s, _ = positions.shape
    if n < 2:
        return float("inf")
    if s == 1:  # one sample: the same-time distances are all there is
        i, j = np.triu_indices(n, 1)
        return float(np.linalg.norm(positions[i, 0] - positions[j, 0], axis=-1).min())
    steps = _norm(np.diff(positions, axis=1))
    step = float(steps.max())
    every = int(max(1, min(s - 1, 0.1 / max(step, 1e-9))))
    marks = np.unique(np.r_[np.arange(0, s, every), s - 1])  # coarse samples, the last one included
    coarse = positions[:, marks]  # (N, C, 2)
    reach = _window_reach(steps, marks)  # (N, C-1)
    pairs_at = _near_pairs if n * (n - 1) // 2 * len(marks) > TREE_ABOVE else _all_pairs
    best, a, b, w, low = pairs_at(coarse, reach, guess)
    if best <= 0.0 or len(a) == 0:  # distances are never below 0
        return best
    order = np.argsort(low, kind="stable")
    a, b, w, low = a[order], b[order], w[order], low[order]
    offs = np.arange(every)
    k, batch = 0, 256
    while k < len(a) and low[k] < best and best > 0.0:  # else every window left is at least best apart
        p, q, win = a[k : k + batch, None], b[k : k + batch, None], w[k : k + batch]
        t = np.minimum(marks[win][:, None] + offs[None], marks[win + 1][:, None] - 1)  # (W, every) intervals
        dd = segment_distances(positions[p, t], positions[p, t + 1], positions[q, t], positions[q, t + 1])
        best = min(best, float(dd.min()))
        k, batch = k + batch, min(4 * batch, max(1, 1_000_000 // every))  # bounded memory
    return best


TREE_ABOVE = 200_000  # pair-marks: more than this, find the close pairs with a k-d tree
_HAIR = 1e-9  # m taken off every window bound: float noise must not prune the window holding the minimum


def _all_pairs(coarse, reach, guess=None):
    """(best same-time distance at the marks, and the windows (a, b, w, bound) whose bound is below it)
    from all N² distances."""
    n, c, _ = coarse.shape
    i, j = np.triu_indices(n, 1)
    chunk = max(1, 4_000_000 // (2 * c))  # pairs per batch: bounded memory
    d = np.empty((len(i), c))
    for k in range(0, len(i), chunk):
        d[k : k + chunk] = _norm(coarse[i[k : k + chunk]] - coarse[j[k : k + chunk]])
    best = float(d.min())
    low = np.maximum(d[:, :-1], d[:, 1:]) - reach[i] - reach[j] - _HAIR
    pair, win = np.nonzero(low < best)
    return best, i[pair], j[pair], win, low[pair, win]


def _near_pairs(coarse, reach, guess=None):
    """_all_pairs from the pairs a k-d tree finds closer than (best + 2 × the largest reach) at each
    mark: a window whose bound is below best has its pair that close at its left mark, and best itself
    is among them. One tree holds every mark, the marks set far apart along a third axis."""
    n, c, _ = coarse.shape
    pts = coarse.transpose(1, 0, 2).reshape(-1, 2)  # mark-major: flat index = mark · N + robot
    diagonal = float(np.hypot(*np.ptp(pts, axis=0)))  # no two robots are farther apart at a mark
    both = 2.0 * float(reach.max())  # the most two robots' reaches take off a window's bound
    far = 2.0 * (diagonal + both) + 10.0  # more than any radius below
    tree = cKDTree(np.c_[pts, np.repeat(np.arange(c) * far, n)])
    first = 0.5 if guess is None or not np.isfinite(guess) else max(0.0, guess) + 0.05
    radius = min(0.5, first, diagonal) + both + 1e-9
    while True:
        found = tree.query_pairs(radius, output_type="ndarray")
        if len(found):
            d0 = _norm(pts[found[:, 0]] - pts[found[:, 1]])  # (= coarse[a, mark] − coarse[b, mark])
            best = float(d0.min())
            if best + both + 1e-9 <= radius:
                break
            radius = best + both + 2e-9
        else:  # none that close: look farther (at diagonal + both every pair is found)
            radius = min(4.0 * radius, diagonal + both + 2e-9)
    if best <= 0.0:  # distances are never below 0: no window to look at
        return best, found[:0, 0], found[:0, 0], found[:0, 0], d0[:0]
    mark, a = np.divmod(found[:, 0], n)
    b = found[:, 1] % n
    win = mark < c - 1
    a, b, w, d0 = a[win], b[win], mark[win], d0[win]
    d1 = _norm(pts[(w + 1) * n + a] - pts[(w + 1) * n + b])  # (= coarse[a, w + 1] − coarse[b, w + 1])
    low = np.maximum(d0, d1) - reach[a, w] - reach[b, w] - _HAIR
    keep = low < best
    return best, a[keep], b[keep], w[keep], low[keep]


def _norm(x: np.ndarray) -> np.ndarray:
    """np.linalg.norm(x, axis=-1) of (…, 2) arrays, the same floats (its sum of the two squares), without
    its (…, 2) temporary and reduction over an axis of two."""
    a, b = x[..., 0], x[..., 1]
    return np.sqrt(a * a + b * b)


def _window_reach(steps: np.ndarray, marks: np.ndarray) -> np.ndarray:
    """(N, C-1): each robot's path length within each window between consecutive marks (steps: (N, S-1)
    sample-to-sample distances), which bounds how far it gets from where it is at either mark."""
    return np.add.reduceat(steps, marks[:-1], axis=1)


def prove(ref, plan_positions: np.ndarray, v_max, a_max, j_max, plan_min: float | None = None) -> dict:
    """The `timing.proof` section: measured ratios, distances, and `ok` when all of them hold."""
    ratios = limit_ratios(ref, v_max, a_max, j_max)
    if plan_min is None:
        plan_min = swept_min_distance(plan_positions)
    need = min(plan_min, INTERACTION_M) - DISTANCE_TOLERANCE_M
    swept = swept_min_distance(ref.positions, plan_min)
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
