"""1D phases with ruckig: limits from path-derivative bounds, pieces joined state to state, one sampler.

A phase s(t) drives a path q(s) (the team's splines on the plan clock, or one robot's path by arc
length). Its pieces are ruckig rest-free 1D trajectories between edges (acceleration 0 at every edge),
plus holds (the phase waits). Everything is sampled from ruckig's own constant-jerk phases (vectorised,
no per-sample `at_time`), so the samples are exactly the profiles ruckig computed.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from ruckig import InputParameter, Result, Ruckig, RuckigError, Trajectory
from scipy.interpolate import BSpline

_TOL = 1e-6  # relative slack on the limits checked on the samples (float noise)


def norm2d(x: np.ndarray) -> np.ndarray:
    """2D norm over the last axis (hypot: no (…, 2) square-and-sum temporaries, as accurate)."""
    return np.hypot(x[..., 0], x[..., 1])


# sqrt(x² + y²) is within 3 ulps of hypot (the one rounding of each square and the sum; glibc's hypot
# within 1 ulp): a value whose squares' sum is below (1 − this) × the largest cannot be the largest norm.
_NEAR_TOP = 4e-12


def max_norm2d(x: np.ndarray, axis=None) -> np.ndarray:
    """norm2d(x).max(axis), the same floats, with hypot (≈ 18 ns a value) only for the values whose
    x² + y² comes near the largest of their reduction (about one each); the rest is cheap arithmetic."""
    a, b = x[..., 0], x[..., 1]
    with np.errstate(over="ignore", invalid="ignore"):  # (overflow: the plain way below)
        w = x * x  # (one contiguous pass; then the same sums as a * a + b * b)
        sq = w[..., 0] + w[..., 1]
    top = sq.max(axis=axis, keepdims=True)
    if not np.isfinite(top).all():  # NaN or overflow: the plain way
        return norm2d(x).max(axis=axis)
    near = sq >= top_threshold(top)
    if axis is None:
        return np.hypot(a[near], b[near]).max()
    if np.count_nonzero(near) > sq.size // 8:  # many near the top (ties: robots at one speed): a
        # masked reduction, cheaper than scattering each near value on its own (np.maximum.at)
        norms = np.full(sq.shape, -np.inf)
        norms[near] = np.hypot(a[near], b[near])
        return norms.max(axis=axis)
    idx = np.nonzero(near)
    out = np.full(top.shape, -np.inf)
    at = tuple(np.zeros_like(k) if d == axis % sq.ndim else k for d, k in enumerate(idx))
    np.maximum.at(out, at, np.hypot(a[idx], b[idx]))
    return out.squeeze(axis)


def bounding_circles(points: np.ndarray):
    """(centre (…, 2), radius (…), margin) of groups of 2D points given member by member, points
    (M, …, 2): each group's box centre and its largest distance from it, made larger by margin (1e-9
    of the largest coordinate, plus 1e-9) and a relative 1e-9, so that rounding never leaves a
    member outside; the chunk circles of meetings.meeting_records and proof.swept_min_distance."""
    lo, hi = np.minimum.reduce(points), np.maximum.reduce(points)  # (one array operation per member:
    centre = 0.5 * (lo + hi)  # numpy reduces a short inner axis slowly)
    margin = 1e-9 * (1.0 + float(np.abs(centre).max()))
    d = points - centre
    rad = np.sqrt(np.maximum.reduce(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1])) * (1 + 1e-9) + margin
    return centre, rad, margin


def stretch_max_norm2d(x: np.ndarray, per: int) -> np.ndarray:
    """(K, …): the largest norm2d of (K·per + 1, …, 2) samples over each stretch of per + 1 of them along
    the first axis (both ends included: neighbours share one), the same floats as from every norm2d."""
    a, b = x[..., 0], x[..., 1]
    with np.errstate(over="ignore", invalid="ignore"):  # (overflow: the plain way below)
        w = x * x  # (max_norm2d's sums)
        sq = w[..., 0] + w[..., 1]
    k = (len(sq) - 1) // per
    starts = np.arange(0, k * per, per)
    top = np.maximum(np.maximum.reduceat(sq[:-1], starts, axis=0), sq[per::per])
    if np.isfinite(top).all():
        thr = top_threshold(top)
        near = sq >= thr[np.minimum(np.arange(len(sq)) // per, k - 1)]
        ends = np.arange(per, k * per, per)  # also the end of the stretch before
        near[ends] |= sq[ends] >= thr[ends // per - 1]
        norms = np.full(sq.shape, -np.inf)
        norms[near] = np.hypot(a[near], b[near])
    else:  # NaN or overflow: the plain way
        norms = norm2d(x)
    return np.maximum(np.maximum.reduceat(norms[:-1], starts, axis=0), norms[per::per])


def top_threshold(top_sq: np.ndarray) -> np.ndarray:
    """Squares' sums below this cannot hold the largest norm (tiny ones: every value is a candidate,
    their squares lose relative precision)."""
    return np.where(top_sq < 1e-290, -np.inf, top_sq * (1.0 - _NEAR_TOP))


def derivatives(spline: BSpline, orders: int = 3) -> list[BSpline]:
    """[p', p'', …] up to `orders`: what spline.derivative(o) gives, the same arithmetic (scipy's
    splder, one order from the last), without its per-call overhead (the timing asks for hundreds)."""
    t, c, k = spline.t, spline.c, spline.k
    if len(t) > len(c):  # FITPACK convention: coefficients padded to the knots' length
        c = np.concatenate([c, np.zeros((len(t) - len(c),) + c.shape[1:])])
    out = []
    for _ in range(orders):
        dt = (t[k + 1 : -1] - t[1 : -k - 1]).reshape((-1,) + (1,) * (c.ndim - 1))
        c = np.concatenate([(c[1 : -1 - k] - c[: -2 - k]) * k / dt, np.zeros((k,) + c.shape[1:])])
        t, k = t[1:-1], k - 1
        out.append(BSpline.construct_fast(t, c, k, extrapolate=spline.extrapolate, axis=spline.axis))
    return out


def phase_limits(
    bounds, v_max: float, a_max: float, j_max: float, rate_cap: float = math.inf, share: float = 0.5
):
    """ṡmax, s̈max, s⃛max so that |q'ṡ|, |q''ṡ² + q's̈|, |q'''ṡ³ + 3q''ṡs̈ + q's⃛| stay within the 2D-norm
    limits, given V, A, J = the largest |q'|, |q''|, |q'''| (triangle inequality, chain rule):
    cruise ṡ = min(cap, v/V, √(½a/A), ∛(½j/J)); s̈ takes the acceleration budget left at cruise, s⃛ the
    jerk budget left (the cross term 3Aṡs̈ gets at most half of it). Straight paths (A = J = 0) get the
    exact limits v/V, a/V, j/V. share: the part of a that the cruise may spend on A·ṡ² (½ above; more
    cruises faster through curves, leaves less for s̈ to change the rate)."""
    big = 1e-9
    v_b, a_b, j_b = bounds
    rate = rate_cap
    if v_b > big:
        rate = min(rate, v_max / v_b)
    if a_b > big:
        rate = min(rate, math.sqrt(share * a_max / a_b))
    if j_b > big:
        rate = min(rate, math.cbrt(0.5 * j_max / j_b))
    if v_b <= big:  # the path does not move here: the phase may run at any pace
        return min(rate, 1e3), 100.0, 1000.0
    acc = (a_max - a_b * rate**2) / v_b
    jerk_left = j_max - j_b * rate**3
    if 3 * a_b * rate * acc > 0.5 * jerk_left:
        acc = 0.5 * jerk_left / (3 * a_b * rate)
    jerk = (jerk_left - 3 * a_b * rate * acc) / v_b
    return float(rate), float(acc), float(jerk)


def phase_limits_many(v_b, a_b, j_b, v_max: float, a_max: float, j_max: float, rate_cap: float = math.inf):
    """phase_limits for arrays of bounds at share ½ (the same arithmetic, element by element): (rate,
    acc, jerk). Only the team clock tries other shares (team.ACC_SHARES), and it calls phase_limits."""
    big = 1e-9
    v_b, a_b, j_b = (np.asarray(x, float) for x in (v_b, a_b, j_b))
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.full(v_b.shape, float(rate_cap))
        rate = np.where(v_b > big, np.minimum(rate, v_max / v_b), rate)
        rate = np.where(a_b > big, np.minimum(rate, np.sqrt(0.5 * a_max / a_b)), rate)
        rate = np.where(j_b > big, np.minimum(rate, np.cbrt(0.5 * j_max / j_b)), rate)
        acc = (a_max - a_b * rate**2) / v_b
        jerk_left = j_max - j_b * rate**3
        cross = 3 * a_b * rate * acc > 0.5 * jerk_left
        acc = np.where(cross, 0.5 * jerk_left / (3 * a_b * rate), acc)
        jerk = (jerk_left - 3 * a_b * rate * acc) / v_b
    still = v_b <= big  # the path does not move here: the phase may run at any pace
    return np.where(still, np.minimum(rate, 1e3), rate), np.where(still, 100.0, acc), np.where(still, 1000.0, jerk)


_SOLVER = Ruckig(1)


def solve_piece(a: float, b: float, v_a: float, v_b: float, rate: float, acc: float, jerk: float):
    """One ruckig piece from (a, v_a, 0) to (b, v_b, 0); raises RuntimeError if ruckig cannot."""
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [a], [v_a], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [b], [v_b], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [max(rate, v_a, v_b)], [acc], [jerk]
    traj = Trajectory(1)
    try:
        ok = _SOLVER.calculate(inp, traj) in (Result.Working, Result.Finished)
    except (RuntimeError, RuckigError):  # ruckig 0.19 raises its own error (not a RuntimeError)
        ok = False
    if not ok:
        raise RuntimeError(f"ruckig could not time a phase piece {a:.4g}→{b:.4g} ({v_a:.3g}→{v_b:.3g})")
    return traj


def change_distance(v1: float, v2: float, acc: float, jerk: float) -> float:
    """Shortest distance over which a jerk-limited phase changes rate v1 → v2 starting and ending with
    zero acceleration (trapezoidal acceleration, or triangular when the change is small)."""
    dv = abs(v2 - v1)
    t = 2.0 * math.sqrt(dv / jerk) if dv <= acc * acc / jerk else dv / acc + acc / jerk
    return 0.5 * (v1 + v2) * t


@lru_cache(maxsize=65536)  # pure; a profile search re-solves the same stretches many times
def reachable(v1: float, length: float, acc: float, jerk: float, cap: float) -> float:
    """The largest rate ≤ cap reachable from v1 within `length` (change_distance solved for v2)."""
    if length <= 0:
        return v1
    if change_distance(v1, cap, acc, jerk) <= length:
        return cap
    # Triangular acceleration: L = (2·v1 + x²)·x/√j with x = √Δv, a depressed cubic x³ + 2·v1·x − L·√j = 0.
    p, q = 2.0 * v1, length * math.sqrt(jerk)
    r = math.sqrt(q * q / 4 + p**3 / 27)
    x = math.cbrt(q / 2 + r) + math.cbrt(q / 2 - r)
    dv = x * x
    if dv > acc * acc / jerk:  # trapezoidal: Δv²/(2a) + Δv·(v1/a + a/(2j)) + v1·a/j − L = 0
        b, c = v1 / acc + acc / (2 * jerk), v1 * acc / jerk - length
        dv = (-b + math.sqrt(b * b - 2 * c / acc)) * acc
    return min(cap, v1 + max(dv, 0.0) * (1 - 1e-9))


def edge_rates(caps: np.ndarray, lengths: np.ndarray, accs: np.ndarray, jerks: np.ndarray) -> np.ndarray:
    """Rates at the edges: each ≤ its cap, reachable from the left and able to brake for the right,
    jerk-limited (a forward and a backward pass; 10 % of each stretch kept as margin)."""
    room = (0.9 * np.asarray(lengths, float)).tolist()
    accs, jerks = np.asarray(accs, float).tolist(), np.asarray(jerks, float).tolist()
    return np.array(edge_passes(np.array(caps, float).tolist(), room, accs, jerks)[1])


def edge_passes(caps: list, room: list, accs: list, jerks: list) -> tuple[list, list]:
    """(the rates after edge_rates' forward pass, after both) as lists, from Python floats: caps, and
    per stretch 0.9 × its length, acceleration and jerk (the same IEEE arithmetic as numpy's scalars,
    without their per-element cost)."""
    v = list(caps)
    for k in range(len(room)):
        if v[k + 1] > v[k]:
            v[k + 1] = reachable(v[k], room[k], accs[k], jerks[k], v[k + 1])
    forward = list(v)
    for k in range(len(room) - 1, 0, -1):
        if v[k] > v[k + 1]:
            v[k] = reachable(v[k + 1], room[k], accs[k], jerks[k], v[k])
    return forward, v


def _rows_of(traj: Trajectory):
    """ruckig's constant-jerk intervals of a 1D trajectory: (duration, s, v, a, j) rows, and its duration."""
    prof, rows = traj.profiles[0][0], []
    # (each attribute read once: ruckig hands over a new list on every read)
    for part in (prof.brake, prof.accel):
        if part.duration > 0:  # ruckig's pre-phases (only when a piece starts outside the limits)
            t, p, v, a, j = part.t, part.p, part.v, part.a, part.j
            rows += [(t[k], p[k], v[k], a[k], j[k]) for k in range(len(t)) if t[k] > 0]
    t, p, v, a, j = prof.t, prof.p, prof.v, prof.a, prof.j
    rows += [(t[k], p[k], v[k], a[k], j[k]) for k in range(7) if t[k] > 0]
    return tuple(rows), traj.duration


@lru_cache(maxsize=65536)
def solved_rows(a, b, v_a, v_b, rate, acc, jerk):
    return _rows_of(solve_piece(a, b, v_a, v_b, rate, acc, jerk))


def clear_piece_cache() -> None:
    """Forget the memoised ruckig pieces and edge rates (benchmarks: a warm cache would flatter
    repeated calls)."""
    solved_rows.cache_clear()
    reachable.cache_clear()


class PhaseTable:
    """A phase as constant-jerk intervals: start times, and (s, ṡ, s̈, s⃛) at each interval's start."""

    def __init__(self):
        self._rows: list[tuple[float, float, float, float, float]] = []  # (duration, s, v, a, j)
        self.duration = 0.0

    def add_piece(self, traj: Trajectory) -> None:
        rows, duration = _rows_of(traj)
        self._rows.extend(rows)
        self.duration += duration

    def add_solved(self, a, b, v_a, v_b, rate, acc, jerk) -> None:
        """solve_piece + add_piece, memoised: profile searches re-solve the same pieces many times."""
        f = float
        rows, duration = solved_rows(f(a), f(b), f(v_a), f(v_b), f(rate), f(acc), f(jerk))
        self._rows.extend(rows)
        self.duration += duration

    @classmethod
    def of_rows(cls, rows: list, duration: float) -> PhaseTable:
        """A table of these (duration, s, v, a, j) rows, which last `duration` (their sum, as added)."""
        out = cls()
        out._rows, out.duration = rows, duration
        return out

    @property
    def n_rows(self) -> int:
        return len(self._rows)

    def head(self, rows: int, duration: float) -> PhaseTable:
        """A new table with this one's first `rows` intervals (which last `duration`)."""
        out = PhaseTable()
        out._rows, out.duration = self._rows[:rows], duration
        return out

    def add_hold(self, s: float, seconds: float) -> None:
        if seconds > 0:
            self._rows.append((seconds, s, 0.0, 0.0, 0.0))
            self.duration += seconds

    def sample(self, t: np.ndarray, end: float, rates: bool = True) -> np.ndarray:
        """(len(t), 3): s, ṡ, s̈ at times t; held at `end` with zero rates past the last interval.
        rates=False: (len(t),) s only (what reading off arrival times needs)."""
        out = np.zeros((len(t), 3) if rates else len(t))
        s_out = out[:, 0] if rates else out
        s_out[:] = end
        if not self._rows:
            return out
        duration, s, v, a, j = np.array(self._rows).T  # one gather per column below, not per row
        starts = np.r_[0.0, np.cumsum(duration)[:-1]]
        inside = t < self.duration
        i = np.clip(np.searchsorted(starts, t[inside], side="right") - 1, 0, len(starts) - 1)
        dt = t[inside] - starts[i]
        s, v, a, j = s[i], v[i], a[i], j[i]
        s_out[inside] = s + v * dt + a * dt**2 / 2 + j * dt**3 / 6
        if rates:
            out[inside, 1] = v + a * dt + j * dt**2 / 2
            out[inside, 2] = a + j * dt
        return out


def worst_ratio(
    vel: np.ndarray, accel: np.ndarray, dt: float, v_max, a_max, j_max, time_axis: int = 1
) -> float:
    """Largest (measured / limit) of speed, acceleration and finite-difference jerk, 2D norms, over
    (N, S, 2) samples ((S, N, 2) with time_axis=0: the same floats); the limits may be per robot
    ((N,) arrays)."""
    n = vel.shape[1 - time_axis]
    v_max, a_max, j_max = (np.broadcast_to(np.asarray(x, float), (n,)) for x in (v_max, a_max, j_max))
    v = max_norm_ratio(vel, time_axis, v_max)
    a = max_norm_ratio(accel, time_axis, a_max)
    j = 0.0
    if accel.shape[time_axis] > 1:
        j = max_norm_ratio(np.diff(accel, axis=time_axis), time_axis, j_max, dt)
    return float(max(v, a, j) / (1 + _TOL))


def worst_ratio_of_tops(tops, dt: float, v_max: float, a_max: float, j_max: float) -> float:
    """worst_ratio from the largest norms of the speed, the acceleration and the acceleration step
    (tops; the last None without a step), one positive limit for every robot: the same float (each
    ratio is max_norm_ratio's one-limit case, _top_ratio)."""
    v, a = _top_ratio(tops[0], 1.0, v_max), _top_ratio(tops[1], 1.0, a_max)
    j = 0.0 if tops[2] is None else _top_ratio(tops[2], dt, j_max)
    return float(max(v, a, j) / (1 + _TOL))


def _top_ratio(top, per: float, limit) -> float:
    return float(top / per / limit)


def max_norm_ratio(x: np.ndarray, time_axis: int, limit: np.ndarray, per: float = 1.0) -> float:
    """(max_norm2d(x, time_axis) / per / limit).max() for one (N,) limit per robot, the same float.
    Where every robot has the same limit, one reduction over all of x: dividing by the same positive
    numbers keeps the order of the per-robot largest norms (rounding is monotone), so the largest
    ratio is the largest norm's; and one reduction has no per-robot scatter (np.maximum.at), which
    costs most where many samples tie near the top (robots cruising at one speed)."""
    if len(limit) and np.all(limit == limit[0]) and limit[0] > 0:
        return _top_ratio(max_norm2d(x), per, limit[0])
    return float((max_norm2d(x, time_axis) / per / limit).max())
