"""Closed-form jerk-limited braking of a 1D phase, vectorised (the online timing's safety checks).

A phase at rate v ≥ 0 with acceleration a, limits |s̈| ≤ A and |s⃛| ≤ J, brakes fastest by three
constant-jerk parts: jerk j1 until s̈ = −p, hold −p, jerk +J back to s̈ = 0, arriving at rest. The
peak p solves v + a²/2J = p²/J (+ p·t2 once p reaches A). Where a < 0 and v < a²/2J the phase already
slows too hard to arrive with s̈ = 0 ("under"): it can only reach ṡ = 0 with s̈ < 0 (it would reverse),
which the online timing never lets a robot get into. `distance_to` brakes to a rate above 0 (a
speed cap ahead); there undershooting it is harmless and only the distance to reach it counts.
"""

from __future__ import annotations

import numpy as np


class Parts:
    """Three constant-jerk parts (jerk, duration) from (v, a): arrays that broadcast together."""

    def __init__(self, v, a, j1, t1, t2, t3, j3):
        self.v, self.a, self.j1, self.t1, self.t2, self.t3, self.j3 = v, a, j1, t1, t2, t3, j3
        # states at the two inner joints
        self.x1 = v * t1 + a * t1**2 / 2 + j1 * t1**3 / 6
        self.v1 = v + a * t1 + j1 * t1**2 / 2
        self.a1 = a + j1 * t1
        self.x2 = self.x1 + self.v1 * t2 + self.a1 * t2**2 / 2
        self.v2 = self.v1 + self.a1 * t2
        self.end_x = self.x2 + self.v2 * t3 + self.a1 * t3**2 / 2 + j3 * t3**3 / 6
        self.duration = t1 + t2 + t3

    def at(self, t):
        """Distance covered after time t (t broadcasts against the parts; held after the end)."""
        tau1 = np.minimum(t, self.t1)
        x = self.v * tau1 + self.a * tau1**2 / 2 + self.j1 * tau1**3 / 6
        tau2 = np.clip(t - self.t1, 0.0, self.t2)
        x = np.where(t > self.t1, self.x1 + self.v1 * tau2 + self.a1 * tau2**2 / 2, x)
        tau3 = np.clip(t - self.t1 - self.t2, 0.0, self.t3)
        x3 = self.x2 + self.v2 * tau3 + self.a1 * tau3**2 / 2 + self.j3 * tau3**3 / 6
        return np.where(t > self.t1 + self.t2, x3, x)


def stop(v, a, acc, jerk) -> tuple[Parts, np.ndarray]:
    """(the fastest stop from rate v, acceleration a, as Parts; `under`: states that cannot stop
    without reversing, see the module docstring). Relative rates (v − a target) work the same."""
    v, a, acc, jerk = np.broadcast_arrays(*(np.asarray(x, float) for x in (v, a, acc, jerk)))
    under = (a < 0) & (v < a * a / (2 * jerk))
    peak_sq = np.maximum(jerk * v + a * a / 2, 0.0)
    tri = peak_sq <= acc * acc
    p = np.where(tri, np.sqrt(peak_sq), acc)
    j1 = np.where(a >= -p, -jerk, jerk)
    t1 = np.abs(a + p) / jerk
    hold = np.where(a >= -acc, v + a * a / (2 * jerk) - acc * acc / jerk, v - a * a / (2 * jerk)) / acc
    t2 = np.where(tri, 0.0, np.maximum(hold, 0.0))
    t3 = p / jerk
    # under: ramp s̈ up at +J until the rate reaches 0 (the first root of v + a t + J t²/2 = 0)
    root = (-a - np.sqrt(np.maximum(a * a - 2 * jerk * v, 0.0))) / jerk
    j1 = np.where(under, jerk, j1)
    t1 = np.where(under, np.maximum(root, 0.0), t1)
    t2 = np.where(under, 0.0, t2)
    t3 = np.where(under, 0.0, t3)
    return Parts(v, a, j1, t1, t2, t3, jerk), under


def distance_to(v, a, target, acc, jerk):
    """Distance the phase needs to get from (v, a) to a rate ≤ target with s̈ ≤ 0 there: −inf where
    it never gets above target at all (a > 0 peaks at v + a²/2J)."""
    peak = v + np.maximum(a, 0.0) ** 2 / (2 * jerk)
    parts, _ = stop(v - target, a, acc, jerk)
    dist = parts.end_x + target * parts.duration
    return np.where(peak <= target, -np.inf, dist)


def state_at(parts: Parts, t):
    """(distance, rate, acceleration) after time t along the parts (held after the end)."""
    x = parts.at(t)
    tau1 = np.minimum(t, parts.t1)
    v = parts.v + parts.a * tau1 + parts.j1 * tau1**2 / 2
    acc = parts.a + parts.j1 * tau1
    in2 = t > parts.t1
    tau2 = np.clip(t - parts.t1, 0.0, parts.t2)
    v = np.where(in2, parts.v1 + parts.a1 * tau2, v)
    acc = np.where(in2, parts.a1, acc)
    in3 = t > parts.t1 + parts.t2
    tau3 = np.clip(t - parts.t1 - parts.t2, 0.0, parts.t3)
    v = np.where(in3, parts.v2 + parts.a1 * tau3 + parts.j3 * tau3**2 / 2, v)
    acc = np.where(in3, parts.a1 + parts.j3 * tau3, acc)
    done = t >= parts.duration
    return x, np.where(done, 0.0, v), np.where(done, 0.0, acc)
