"""Each robot's own path for the per-robot timing (robots.py, step 1): arc length, limits per stretch.

Each robot's smoothed plan path (the team spline, within 1.5 cm of every waypoint) is resampled by arc
length (knots every ARC_STEP_M) and re-fitted as a quintic q_i(s), |q_i'| ≈ 1; its phase limits come
from the largest |q'|, |q''|, |q'''| over each STRETCH_M stretch, merged while alike.

Robots whose paths have the same number of knots and stretches (swaps on a circle: all of them) are
fitted as ONE vector-valued interpolant on the knots 0, 1, …, m−1 and their derivative bounds read off
one evaluation: with h = length/(m−1), q(s) = Q(s/h) has the same B-spline coefficients as Q and
q⁽ᵒ⁾ = Q⁽ᵒ⁾/hᵒ. Exact in real numbers; in floats within rounding of the one-robot fit
(tests/test_timing_speed.py bounds it). A robot alone in its group gets that one-robot fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

from simplan.timing.phase import derivatives, max_norm2d, phase_limits_many, stretch_max_norm2d
from simplan.timing.pieces import Pieces, power_series

ARC_STEP_M = 0.05  # arc-length spacing of the re-fitted path's knots
STRETCH_M = 0.1  # resolution of the per-stretch limits before merging
MERGE_RATIO = 0.8  # neighbouring stretches merge while their cruise rates are within this ratio
SAMPLES = 10  # derivative samples per stretch (both ends included)
ROBOTS_PER_PASS = 32  # × 4096 samples: how much one array pass of pieces.py evaluates at most
_POINTS_PER_PASS = 1 << 18  # spline values made at once for the dense samples


def knot_count(length: float) -> int:
    """Knots of a path of this arc length re-fitted every ARC_STEP_M (at least 6: a quintic's)."""
    return max(6, int(math.ceil(length / ARC_STEP_M)) + 1)


def stretch_count(length: float) -> int:
    """STRETCH_M stretches of a path of this arc length (at least one)."""
    return max(1, int(math.ceil(length / STRETCH_M)))


@dataclass
class RobotPath:
    q: object | None  # BSpline in arc length, (2,) values; None: the robot does not move
    length: float
    hold: np.ndarray  # (2,) where a static robot stays
    edges: np.ndarray  # stretch edges in arc length
    lims: list  # (rate, acc, jerk) per stretch
    s_grid: np.ndarray  # arc length reached at each plan-time grid point
    rate0: float  # phase rate at t = 0 (hand-over)
    fit_error: float = 0.0  # largest distance of q from the smoothed plan path at the dense samples
    ders: list | None = None  # q', q'', q''' as BSplines (made once, for the limits)
    series: np.ndarray | None = None  # (6, M, 2): q as power series on its M knot intervals (pieces.py)
    h: float = 1.0  # knot spacing (m) of those intervals
    pieces: tuple | None = None  # (the Pieces of every moving robot of its robot_paths call, its row)


class _Knots(NamedTuple):
    """One moving robot's arc-length knots: what its fit needs."""

    robot: int
    length: float
    s_knots: np.ndarray  # arc length of each knot
    keep: np.ndarray  # the dense samples that advance (strictly growing arc length)
    xy: np.ndarray  # (m, 2) positions at the knots


def robot_paths(
    spline, tau_grid, limits_v, a_max, j_max, initial_velocity=None, batched=True
) -> list[RobotPath]:
    """One arc-length path per robot from the team spline (values (N·2,) on the plan clock).
    batched=False: every robot fitted on its own (the plain loop the batched fit is tested against)."""
    return PathFits(spline, tau_grid, batched).paths(limits_v, a_max, j_max, initial_velocity)


class PathFits:
    """robot_paths in two steps: every robot's dense samples of the team spline and their arc length
    (at once), then each robot's arc-length fit, made when first asked for and kept (the fits do not
    depend on the limits). Robots with the same knot and stretch counts share one fit (their group);
    asking for one robot fits its whole group, so a robot's fit is the same floats whichever robots
    are asked for (which robots share a group follows from every robot's length, known at once)."""

    def __init__(self, spline, tau_grid, batched: bool = True):
        self.n = n = spline.c.shape[1] // 2
        dense_tau = np.linspace(tau_grid[0], tau_grid[-1], 10 * (len(tau_grid) - 1) + 1)
        # every robot's dense samples, x and y (N, D) robot-major, and its arc length summed along
        # time: the spline evaluated a stretch of time at a time and each robot's steps a few robots
        # at a time (the same floats as in one pass; no time-major temporaries of tens of MB on a crowd,
        # whose page faults cost more than the arithmetic, and each robot's row read contiguously)
        d = len(dense_tau)
        self.x, self.y = np.empty((n, d)), np.empty((n, d))
        per = max(1, _POINTS_PER_PASS // max(1, 2 * n))
        for a in range(0, d, per):
            raw = spline(dense_tau[a : a + per])
            self.x[:, a : a + per], self.y[:, a : a + per] = raw[:, 0::2].T, raw[:, 1::2].T
        self.cum = np.zeros((n, d))
        for a in range(0, n, ROBOTS_PER_PASS):
            rows = slice(a, a + ROBOTS_PER_PASS)
            steps = np.hypot(np.diff(self.x[rows], axis=1), np.diff(self.y[rows], axis=1))  # (norm2d's)
            np.cumsum(steps, axis=1, out=self.cum[rows, 1:])
        self.grid_idx = np.searchsorted(dense_tau, tau_grid - 1e-12).clip(0, len(dense_tau) - 1)
        self.lengths = self.cum[:, -1]
        self.group_of: dict = {}  # moving robot: its group's key (knots, stretches)
        self.groups: dict = {}  # key: its robots, ascending
        for i in range(n):
            length = float(self.lengths[i])
            if length < 1e-4:
                continue
            key = (knot_count(length), stretch_count(length)) if batched else (i,)
            self.group_of[i] = key
            self.groups.setdefault(key, []).append(i)
        self._fits: dict = {}  # robot: (its _Knots, (q, its first three derivatives, bounds, series))
        self._sampled: dict = {}  # robots: _sampling's (Pieces, fit errors)

    def end(self, i: int) -> np.ndarray:
        """(2,): robot i's last dense sample (where it stays)."""
        return np.array([self.x[i, -1], self.y[i, -1]])

    def _knots(self, i: int) -> _Knots:
        length = float(self.lengths[i])
        s_knots = np.linspace(0.0, length, knot_count(length))
        keep = np.r_[True, np.diff(self.cum[i]) > 1e-12]  # the dense samples that advance
        cum = self.cum[i, keep]
        xy = np.stack([np.interp(s_knots, cum, p[i, keep]) for p in (self.x, self.y)], axis=-1)
        return _Knots(i, length, s_knots, keep, xy)

    def fit(self, robots) -> dict:
        """{robot: (its _Knots, its fit)} of the moving robots among `robots` (their groups fitted)."""
        for i in robots:
            if i in self.group_of and i not in self._fits:
                members = [self._knots(r) for r in self.groups[self.group_of[i]]]
                fits = _fit_group(members) if len(members) > 1 else [_fit_one(members[0])]
                self._fits.update({kn.robot: (kn, fit) for kn, fit in zip(members, fits)})
        return {i: self._fits[i] for i in robots if i in self._fits}

    def paths(self, limits_v, a_max, j_max, initial_velocity=None, robots=None, sampled=True) -> list[RobotPath]:
        """robot_paths' list (robots: only these robots' paths, in that order; their Pieces their own).
        sampled=False: paths for their profiles only (no Pieces to sample them, fit_error NaN)."""
        robots = range(self.n) if robots is None else robots
        moving = self.fit(robots)
        stretches = _stretches_many(
            {i: (knots.length, fit[2]) for i, (knots, fit) in moving.items()}, limits_v, a_max, j_max
        )
        rows = sorted(moving)
        pieces, errors = self._sampling(moving) if sampled else (None, dict.fromkeys(rows, math.nan))
        row_of = {i: r for r, i in enumerate(rows)}
        out = []
        for i in robots:
            s_grid = self.cum[i, self.grid_idx]
            if i not in moving:
                out.append(RobotPath(None, 0.0, self.end(i), np.array([0.0]), [], np.zeros_like(s_grid), 0.0))
                continue
            knots, (q, ders, _, series) = moving[i]
            edges, lims = stretches[i]
            rate0 = 0.0
            if initial_velocity is not None:
                d1 = ders[0](0.0)
                rate0 = float(
                    np.clip(np.dot(d1, initial_velocity[i]) / max(np.dot(d1, d1), 1e-12), 0, lims[0][0])
                )
            out.append(RobotPath(q, knots.length, self.end(i), edges, lims, s_grid, rate0, errors[i], ders,
                                 series, _spacing(knots), (pieces, row_of[i]) if sampled else None))  # fmt: skip
        return out

    def sampled(self, paths: list[RobotPath]) -> list[RobotPath]:
        """paths(..., sampled=False)' list of every robot, in robot order, as paths(...) makes it: with
        the Pieces to sample them and their fit errors, made now (a search that gives up needs neither:
        on the default planner's plans it mostly does, and the fit errors cost a quarter of paths())."""
        moving = self.fit([i for i, p in enumerate(paths) if p.q is not None])
        pieces, errors = self._sampling(moving)
        row_of = {i: r for r, i in enumerate(sorted(moving))}
        return [p if i not in moving else replace(p, fit_error=errors[i], pieces=(pieces, row_of[i]))
                for i, p in enumerate(paths)]  # fmt: skip

    def _sampling(self, moving: dict) -> tuple:
        """(the moving robots' Pieces, in robot order; {robot: its fit error}), made once per set of
        robots (neither depends on the limits, which the timing may shrink and redo)."""
        rows = tuple(sorted(moving))
        if rows not in self._sampled:
            pieces = Pieces([moving[i][1][3] for i in rows], [_spacing(moving[i][0]) for i in rows])
            self._sampled[rows] = pieces, _fit_errors(moving, pieces, self.cum, self.x, self.y)
        return self._sampled[rows]


def _spacing(knots: _Knots) -> float:
    return knots.length / (len(knots.s_knots) - 1)


def pieces_of(paths: list[RobotPath]) -> tuple[np.ndarray, Pieces]:
    """(the moving robots' indices, their paths as one Pieces)."""
    rows = np.array([i for i, p in enumerate(paths) if p.q is not None], int)
    made = {id(paths[i].pieces[0]) if paths[i].pieces else None for i in rows}
    if len(rows) and len(made) == 1 and None not in made:  # robot_paths' own, if in its order
        pieces = paths[rows[0]].pieces[0]
        if [paths[i].pieces[1] for i in rows] == list(range(len(pieces.count))):
            return rows, pieces
    return rows, Pieces([paths[i].series for i in rows], [paths[i].h for i in rows])


def _fit_errors(moving: dict, pieces: Pieces, cum: np.ndarray, x: np.ndarray, y: np.ndarray) -> dict:
    """{robot: the largest distance of its q from its dense samples (x, y) that advance}: the moving
    robots (pieces: theirs, in robot order) evaluated a few at a time (pieces.py)."""
    rows = np.array(sorted(moving), int)
    out = {}
    step = max(1, ROBOTS_PER_PASS * 4096 // cum.shape[1])
    for a in range(0, len(rows), step):  # a few robots at a time: temporaries that stay small
        sel = rows[a : a + step]
        off = pieces(np.arange(a, a + len(sel)), cum[sel])[0]
        off[..., 0] -= x[sel]
        off[..., 1] -= y[sel]
        keep = np.stack([moving[i][0].keep for i in sel])
        off[~keep] = 0.0  # only the samples that advance count (a norm 0 never raises the largest)
        out.update(zip(sel.tolist(), max_norm2d(off, 1).tolist()))
    return out


def rest_free_ends(columns: int):
    """q'' = q''' = 0 at both ends (for `columns` values)."""
    side = [(2, np.zeros(columns)), (3, np.zeros(columns))]
    return side, side


def _fit_one(knots: _Knots):
    """(q, q'/q''/q''', stretch bounds) of one robot: its quintic interpolant on its arc-length knots."""
    q = make_interp_spline(knots.s_knots, knots.xy, k=5, bc_type=rest_free_ends(2))
    ders = derivatives(q)
    fine = np.linspace(0.0, knots.length, SAMPLES * stretch_count(knots.length) + 1)
    series = power_series(q, knots.s_knots, _spacing(knots), ders)
    return q, ders, [stretch_max_norm2d(d(fine), SAMPLES) for d in ders], series


def _fit_group(members):
    """_fit_one for robots with the same knot and stretch counts, in one solve and one evaluation per
    derivative: the interpolant Q on the knots 0..m−1 (module docstring), then per robot q(s) = Q(s/h)."""
    m = len(members[0].s_knots)
    k = stretch_count(members[0].length)
    g = len(members)
    unit = np.arange(m, dtype=float)
    big = make_interp_spline(unit, np.concatenate([knots.xy for knots in members], axis=1), k=5,
                             bc_type=rest_free_ends(2 * g))  # fmt: skip
    fine = np.linspace(0.0, m - 1.0, SAMPLES * k + 1)
    h = np.array([knots.length / (m - 1) for knots in members])
    # (K, g) per derivative: the largest |Q⁽ᵒ⁾| per stretch, over hᵒ (dividing by h > 0 keeps the order),
    # evaluated a few stretches at a time (arrays that stay in cache; chunks share their end sample)
    per_chunk = max(1, 8192 // (g * SAMPLES))
    bounds = []
    big_ders = derivatives(big)
    for o, d in enumerate(big_ders, 1):
        chunks = []
        for a in range(0, k, per_chunk):
            x = fine[a * SAMPLES : min(k, a + per_chunk) * SAMPLES + 1]
            chunks.append(stretch_max_norm2d(d(x).reshape(len(x), g, 2), SAMPLES))
        bounds.append(np.concatenate(chunks) / h**o)
    series = power_series(big, unit, 1.0, big_ders)  # Q's, in x = s/h − i: the same for q(s) = Q(s/h)
    out = []
    for r, knots in enumerate(members):
        t = np.r_[[0.0] * 5, knots.s_knots, [knots.length] * 5]  # what make_interp_spline puts around s_knots
        q = BSpline.construct_fast(t, np.ascontiguousarray(big.c[:, 2 * r : 2 * r + 2]), 5)
        own = series[:, :, 2 * r : 2 * r + 2]
        out.append((q, derivatives(q), [np.ascontiguousarray(x[:, r]) for x in bounds], own))
    return out


def _stretches_many(paths: dict, limits_v, a_max, j_max) -> dict:
    """{robot: (stretch edges, per-stretch (rate, acc, jerk))} for {robot: (length, stretch bounds)}:
    neighbouring stretches merge while rate, acceleration and jerk are each within MERGE_RATIO of the
    merged ones (their minima). The merge scans along each path, all robots in step: one array
    operation per stretch index, not one Python step per robot and stretch."""
    if not paths:
        return {}
    lims = {i: phase_limits_many(*paths[i][1], limits_v[i], a_max, j_max) for i in paths}
    return merge_stretches({i: (paths[i][0], lims[i]) for i in paths})


# merge_stretches scans paths one at a time up to this many (a Python step per stretch costs less than
# the all-robots-in-step scan's array operations there: a ladder group's one path, 500 stretches)
MERGE_ONE_BY_ONE = 4


def merge_stretches(paths: dict) -> dict:
    """_stretches_many's merge: {key: (length, its equal stretches' (rate, acc, jerk) arrays)} →
    {key: (stretch edges, per-stretch (rate, acc, jerk))}."""
    if len(paths) <= MERGE_ONE_BY_ONE:
        out = {}
        for i, (length, lims) in paths.items():
            local = list(zip(*(np.asarray(x, float).tolist() for x in lims)))
            out[i] = merge_run(np.linspace(0.0, length, len(local) + 1), local)
        return out
    robots = list(paths)
    lims = {i: paths[i][1] for i in robots}
    size = max(len(lims[i][0]) for i in robots)
    x = np.full((3, len(robots), size), np.nan)  # past a path's last stretch: NaN, never merges
    for r, i in enumerate(robots):
        x[:, r, : len(lims[i][0])] = lims[i]
    cur = x[:, :, 0].copy()  # the merged limits of each robot's current group
    starts = np.zeros((len(robots), size), bool)
    starts[:, 0] = True
    value = np.empty_like(x)  # the current group's limits after each stretch
    value[:, :, 0] = cur
    for k in range(1, size):
        xk = x[:, :, k]
        low, high = np.minimum(cur, xk), np.maximum(cur, xk)
        same = (low >= MERGE_RATIO * high).all(axis=0)
        cur = np.where(same, low, xk)
        starts[:, k] = ~same
        value[:, :, k] = cur
    out = {}
    for r, i in enumerate(robots):
        length, count = paths[i][0], len(lims[i][0])
        begin = np.flatnonzero(starts[r, :count])
        last = np.r_[begin[1:] - 1, count - 1]
        edges = np.linspace(0.0, length, count + 1)
        out[i] = (np.r_[edges[begin], length], [tuple(v) for v in value[:, r, last].T.tolist()])
    return out


def merge_run(edges, local):
    """Neighbouring stretches merged while rate, acceleration and jerk are each within MERGE_RATIO of
    the merged ones (their minima): (the edges kept, their limits). edges (K+1,), local: K (rate, acc,
    jerk) tuples. One Python step a stretch: the plain scan merge_stretches' all-paths-in-step scan is
    tested against, and what it runs for a few paths."""
    out_e, out_l = [edges[0]], [local[0]]
    r0, a0, j0 = local[0]
    ratio = MERGE_RATIO
    for e, (r, a, j) in zip(edges[1:-1].tolist(), local[1:]):  # (the three tests written out)
        if min(r0, r) >= ratio * max(r0, r) and min(a0, a) >= ratio * max(a0, a) and min(j0, j) >= ratio * max(j0, j):
            r0, a0, j0 = min(r0, r), min(a0, a), min(j0, j)
            out_l[-1] = (r0, a0, j0)
        else:
            r0, a0, j0 = r, a, j
            out_e.append(e)
            out_l.append((r, a, j))
    out_e.append(edges[-1])
    return np.array(out_e), out_l
