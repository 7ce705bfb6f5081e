"""A repair's cruise scale (robots.build_profile, step 3 of robots.py's docstring): the largest scale
of a slowed stretch with which the robot still arrives no earlier than its release, found on the grid
of scales a bisection of [SCALE_MIN, 1] ends on, in fewer tests than that bisection."""

from __future__ import annotations

import numpy as np

# largest_scale's scales: those a bisection of SCALE_BITS steps on [SCALE_MIN, 1] can end on
SCALE_MIN = 0.05
SCALE_BITS = 5


def grid_scale(m: int) -> float:
    """The m-th scale of the grid (0 ≤ m < 2**SCALE_BITS): the lower end a bisection of [SCALE_MIN, 1]
    ends on when its tests go as m's bits say, in the very floats that bisection computes."""
    lo, hi = SCALE_MIN, 1.0
    for bit in range(SCALE_BITS - 1, -1, -1):
        mid = 0.5 * (lo + hi)
        if m >> bit & 1:
            lo = mid
        else:
            hi = mid
    return lo


def largest_scale(arrival, due: float, t0: float, t1: float) -> float | None:
    """The largest grid scale f (grid_scale) with arrival(f) ≥ due, None if not even SCALE_MIN's:
    what bisecting [SCALE_MIN, 1] finds where arrival is monotone (a slower cruise arrives no earlier),
    in fewer tests. Slowing the cruise over the stretches before the threshold by f stretches their
    time by about 1/f, so arrival ≈ t0 + (t1 − t0)/f, t0 and t1 being when the profile before the repair
    reaches the first slowed edge and the threshold; each test is the grid scale the secant in 1/f
    through the last two points predicts (at first those two estimates), kept inside the bracket of
    tested scales, or its middle where the last test did not halve the bracket. Measured: 4.6 tests a
    repair on average where bisection takes 6 (docs/makespan.md, twelfth session)."""
    top = 1 << SCALE_BITS
    lo, hi = -1, top  # the largest index known to arrive in time (−1: none yet), the smallest known not to
    pts = [(0.0, t0), (1.0, t1)]  # (1/f, arrival): two estimates, then the tests
    halved = True
    while hi - lo > 1:
        m = None
        (u1, a1), (u2, a2) = pts[-2:]
        if halved and a2 != a1 and (a2 - a1) * (u2 - u1) > 0:
            u = u2 + (due - a2) * (u2 - u1) / (a2 - a1)
            if u > 0:
                m = int(np.floor((1.0 / u - SCALE_MIN) / (1.0 - SCALE_MIN) * top))
        if m is None:  # (no secant, or the last test did not halve the bracket: its middle)
            m = (lo + hi) // 2
        m = min(max(m, lo + 1), hi - 1)
        width = hi - lo
        f = grid_scale(m)
        a = arrival(f)
        if a >= due:
            lo = m
        else:
            hi = m
        halved = 2 * (hi - lo) <= width
        pts.append((1.0 / f, a))
    return None if lo < 0 else grid_scale(lo)
