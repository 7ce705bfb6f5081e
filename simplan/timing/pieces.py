"""Many robots' arc-length quintics as power series per knot interval, evaluated in one array pass.

Each robot's re-fitted path (paths.py) is a quintic on uniform knots s_i = i·h: q(s) = Q(s/h) with Q on
the knots 0, 1, …, m−1. On interval i, Q(i + x) = Σₒ Aₒ xᵒ (x ∈ [0, 1], Aₒ = Q⁽ᵒ⁾(i)/o!, right-hand
derivatives at the knot), so q, q', q'' anywhere are Horner's rule on six gathered coefficients — for
all robots and samples at once, about twice as fast as scipy's de Boor recursion one robot at a time
(which recomputes the basis at every point for two columns). The same polynomial in real numbers; in
floats within rounding of BSpline's value (tests/test_timing_speed.py bounds it).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import BSpline

from simplan.timing.phase import derivatives

_DEGREE = 5
_POINTS = 1 << 17  # points per pass: arrays that stay in cache


def power_series(spline: BSpline, knots: np.ndarray, h: float | np.ndarray = 1.0, ders=()) -> np.ndarray:
    """(6, m−1, C): the power-series coefficients of a quintic (C columns) on each interval of its
    uniform `knots` (m of them, spacing h), in x = (s − s_i)/h. ders: its first derivatives if made
    already (phase.derivatives(spline, k)'s; the rest made from the last, the same floats)."""
    at = np.asarray(knots, float)[:-1]
    out = np.empty((_DEGREE + 1, len(at), spline.c.shape[1]))
    out[0] = spline(at)
    ders = list(ders)
    ders += derivatives(ders[-1] if ders else spline, _DEGREE - len(ders))
    for o, d in enumerate(ders, 1):
        out[o] = d(at) * (np.asarray(h) ** o / math.factorial(o))
    return out


class Pieces:
    """Paths q_r(s) of many robots from their power series: series[r] (6, M_r, 2), spacing h[r]."""

    def __init__(self, series: list[np.ndarray], h):
        self.h = np.asarray(h, float)
        self.count = np.array([s.shape[1] for s in series], np.int64)
        self.start = np.r_[0, np.cumsum(self.count)[:-1]].astype(np.int64)
        # component-major (6, 2, ΣM): every gather below reads one contiguous row
        self.coef = np.concatenate(series, axis=1).transpose(0, 2, 1).copy() if series else None

    def __call__(self, robots: np.ndarray, s: np.ndarray, orders: int = 1) -> list[np.ndarray]:
        """[q, q', …][:orders] at arc lengths s (R, P) of the given robots (R,): each (R, P, 2)."""
        robots = np.asarray(robots, np.int64)
        r, p = s.shape
        out = [np.empty((r, p, 2)) for _ in range(orders)]
        step = max(1, _POINTS // max(p, 1))
        for a in range(0, r, step):
            rows = robots[a : a + step]
            z = s[a : a + step] / self.h[rows, None]
            idx = z.astype(np.int64)  # (floor: arc lengths are ≥ 0)
            np.clip(idx, 0, self.count[rows, None] - 1, out=idx)
            x = (z - idx).ravel()
            idx += self.start[rows, None]
            flat = idx.ravel()
            for d in range(2):
                c = [np.take(self.coef[o, d], flat) for o in range(_DEGREE + 1)]
                for o in range(orders):
                    value = _horner(c, x, o).reshape(len(rows), p)
                    if o:  # (÷ h⁰ = ÷ 1: the same floats, skipped)
                        value /= self.h[rows, None] ** o
                    out[o][a : a + step, :, d] = value
        return out


def _horner(c: list[np.ndarray], x: np.ndarray, order: int) -> np.ndarray:
    """The order-th derivative in x of Σ c_k x^k (c_k · k!/(k − order)! for k ≥ order), in place in
    one new array (each step's product and sum rounded as in acc · x + term)."""
    acc = c[_DEGREE] * math.perm(_DEGREE, order)
    for k in range(_DEGREE - 1, order - 1, -1):
        f = math.perm(k, order)
        acc *= x
        if f != 1:
            acc += c[k] * f
        else:
            acc += c[k]
    return acc
