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
from simplan.timing.phase import bounding_circles, max_norm_ratio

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
    """The ratios a few robots at a time (the largest of their largest: the same floats), so that the
    jerk's finite differences and max_norm_ratio's temporaries stay small on a crowd's reference."""
    v = a = j = 0.0
    jerk = ref.positions.shape[1] > 1
    for lo in range(0, ref.n_robots, ROWS_PER_PASS):
        rows = slice(lo, lo + ROWS_PER_PASS)
        acc = ref.accelerations[rows]
        v = np.maximum(v, max_norm_ratio(ref.velocities[rows], 1, v_max[rows]))  # (NaN stays NaN)
        a = np.maximum(a, max_norm_ratio(acc, 1, a_max[rows]))
        if jerk:
            j = np.maximum(j, max_norm_ratio(np.diff(acc, axis=1), 1, j_max[rows], ref.control_dt))
    return {"speed": float(v), "acceleration": float(a), "jerk": float(j)}


def swept_min_distance(positions: np.ndarray, guess: float | None = None) -> float:
    """Smallest centre distance of any two robots over time, between samples too (linear motion), exact.

    Branch and bound, so 100 robots are not N² × samples: the same-time distances D on every k-th sample
    (k such that no robot moves more than 0.1 m in k samples) bound the minimum from above. Within the
    window of samples between two such marks robot i stays within R_i of where it is at either mark
    (its path length in the window), so two robots are at least max(D_c, D_c+1) − R_i − R_j and
    (D_c + D_c+1 − R_i − R_j) / 2 apart there (_window_bound). Windows are checked exactly (segment
    distances on each sample interval) in order of that bound, until the bound reaches the best
    distance found: the result is the exact minimum either way, the same value as checking all. Large
    teams find the close pairs with a k-d tree over each robot's circle around BLOCK consecutive marks
    instead of all N² distances (_block_pairs); `guess` (a distance the minimum is likely near, e.g. the
    plan's for its timed reference) only sets the tree's first search radius, never the result.
    """
    n, s, _ = positions.shape
    if n < 2:
        return float("inf")
    if s == 1:  # one sample: the same-time distances are all there is
        i, j = np.triu_indices(n, 1)
        return float(np.linalg.norm(positions[i, 0] - positions[j, 0], axis=-1).min())
    steps = _steps(positions)
    step = float(steps.max())
    every = int(max(1, min(s - 1, 0.1 / max(step, 1e-9))))
    marks = np.unique(np.r_[np.arange(0, s, every), s - 1])  # coarse samples, the last one included
    coarse = positions[:, marks]  # (N, C, 2)
    reach = _window_reach(steps, marks)  # (N, C-1)
    pairs_at = _block_pairs if n * (n - 1) // 2 * len(marks) > TREE_ABOVE else _all_pairs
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
    low = _window_bound(d[:, :-1], d[:, 1:], reach[i], reach[j])
    pair, win = np.nonzero(low < best)
    return best, i[pair], j[pair], win, low[pair, win]


BLOCK = 8  # marks per block of _block_pairs


def _block_pairs(coarse, reach, guess=None):
    """_all_pairs from the (pair, block of BLOCK windows) whose robots' circles around their marks of
    that block come within radius ≥ best + 2 × the largest reach: a window whose bound is below best
    has its pair that close at its left mark, and best itself is among them. The circles' centres go
    in one k-d tree, the blocks set far apart along a third axis (N × C / BLOCK points, not N × C)."""
    n, c, _ = coarse.shape
    size = min(BLOCK, c - 1)  # (no more than the windows)
    nb = -(-(c - 1) // size)
    # block k's marks: k·size … k·size + size (both ends of its windows), the last mark repeated
    at = np.minimum(np.arange(nb)[:, None] * size + np.arange(size + 1), c - 1)  # (nb, size + 1)
    blk = coarse[:, at]  # (N, nb, size + 1, 2)
    # each robot's circle around its marks of each block, (N, nb, 2) and (N, nb), a little larger than
    # measured: rounding may not drop a block that holds a close mark
    centre, rad, margin = bounding_circles(np.moveaxis(blk, 2, 0))
    x, y = coarse[..., 0], coarse[..., 1]
    diagonal = float(np.hypot(x.max() - x.min(), y.max() - y.min()))  # no two robots are farther apart
    both = 2.0 * float(reach.max())  # the most two robots' reaches take off a window's bound
    top = 2.0 * float(rad.max())  # the most two circles' radii add to a radius
    far = 2.0 * (diagonal + both + top) + 10.0  # more than any radius below
    cx, cy = centre[..., 0].T.ravel(), centre[..., 1].T.ravel()  # block-major: index = block · N + robot
    rad_f = rad.T.ravel()
    tree = cKDTree(np.c_[cx, cy, np.repeat(np.arange(nb) * far, n)])
    # The first radius: the guess (uncapped: the timed reference's minimum is near its plan's), but no
    # more than the closest pair at a few marks (a bound on the minimum from above: then one query)
    if guess is None or not np.isfinite(guess):
        first = _closest_at(coarse[:, [0, c // 2, c - 1]])
    else:
        first = min(max(0.0, guess) + 0.05, _closest_at(coarse[:, [c // 2]]))
    radius = min(first, diagonal) + both + 1e-9
    while True:
        found = tree.query_pairs(radius + top + margin, output_type="ndarray")
        p, q = found[:, 0], found[:, 1]
        dx, dy = cx[p] - cx[q], cy[p] - cy[q]
        reach_pq = radius + rad_f[p] + rad_f[q]
        keep = dx * dx + dy * dy <= reach_pq * reach_pq
        k, a = np.divmod(p[keep], n)
        b = q[keep] % n
        d = _norm(blk[a, k] - blk[b, k])  # (P, size + 1): coarse[a, mark] − coarse[b, mark]
        if d.size:
            best = float(d.min())
            if best + both + 1e-9 <= radius:
                break
            radius = best + both + 2e-9
        else:  # none that close: look farther (at diagonal + both every pair is found)
            radius = min(4.0 * radius, diagonal + both + 2e-9)
    if best <= 0.0:  # distances are never below 0: no window to look at
        return best, a[:0], a[:0], a[:0], d[:0, 0]
    w = k[:, None] * size + np.arange(size)  # (P, size) the windows, left marks
    real = w < c - 1
    wc = np.minimum(w, c - 2)
    low = _window_bound(d[:, :-1], d[:, 1:], reach[a[:, None], wc], reach[b[:, None], wc])
    row, col = np.nonzero(real & (low < best))
    return best, a[row], b[row], w[row, col], low[row, col]


def _closest_at(points: np.ndarray) -> float:
    """The smallest distance of two robots at any of a few marks, points (N, M, 2) (N ≥ 2)."""
    best = np.inf
    for m in range(points.shape[1]):
        d, _ = cKDTree(points[:, m]).query(points[:, m], k=2)
        best = min(best, float(d[:, 1].min()))
    return best


def _window_bound(d0, d1, ra, rb):
    """A lower bound on two robots' distance within a window: d0, d1 their distances at its marks,
    ra, rb their path lengths in it. A robot x from where it is at the left mark is at most r − x from
    where it is at the right one, so the distance is ≥ d0 − xa − xb and ≥ d1 − (ra − xa) − (rb − xb):
    ≥ their mean, (d0 + d1 − ra − rb) / 2, and ≥ max(d0, d1) − ra − rb; _HAIR below the larger."""
    both = ra + rb
    return np.maximum(np.maximum(d0, d1) - both, 0.5 * (d0 + d1 - both)) - _HAIR


def _norm(x: np.ndarray) -> np.ndarray:
    """np.linalg.norm(x, axis=-1) of (…, 2) arrays, the same floats (its sum of the two squares), without
    its (…, 2) temporary and reduction over an axis of two."""
    a, b = x[..., 0], x[..., 1]
    return np.sqrt(a * a + b * b)


ROWS_PER_PASS = 4  # robots whose sample steps are made at once: temporaries that stay small


def _steps(positions: np.ndarray) -> np.ndarray:
    """(N, S − 1): _norm(np.diff(positions, axis=1)), the same floats, a few robots at a time (on a
    crowd's timed reference the one-pass temporaries are 100+ MB, mostly page faults)."""
    n, s, _ = positions.shape
    out = np.empty((n, s - 1))
    for a in range(0, n, ROWS_PER_PASS):
        p = positions[a : a + ROWS_PER_PASS]
        dx = p[:, 1:, 0] - p[:, :-1, 0]
        dy = p[:, 1:, 1] - p[:, :-1, 1]
        dx *= dx
        dy *= dy
        dx += dy
        np.sqrt(dx, out=out[a : a + ROWS_PER_PASS])
    return out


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
