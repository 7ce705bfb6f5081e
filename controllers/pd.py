"""PD tracking with acceleration feed-forward and a force limit (2D norm), for point-mass disc robots.

    F = m·a_ref + kp·(p_ref − p) + kd·(v_ref − v),  then |F| clipped to force_limit (direction kept)

Gains (defaults for a 10 kg disc, 100 Hz control):
- The feed-forward m·a_ref does the work: on a feasible reference the feedback only corrects
  disturbances and integration error, so tracking error stays at millimetres.
- kp = m·ω², kd = 2·ζ·m·ω with ω = 10 rad/s (1.6 Hz) and ζ = 1 (critical damping: no overshoot, so a
  robot pushed off its path does not swing into a neighbour). ω·control_dt = 0.1 keeps the sampled
  loop far from the ω·dt ≈ 2 instability of a zero-order-hold PD and the one-step delay negligible;
  higher ω would stiffen tracking but also make robots shove harder once in contact.
- force_limit = 80 N = 4·m·a_max (a_max = 2 m/s²): full feed-forward plus ~6 cm of feedback before
  saturating; it also caps how hard a robot pushes in a collision. Clipping the norm (not per axis)
  keeps the direction of the command.
"""

from __future__ import annotations

import numpy as np


class PDController:
    """forces = command(pos, vel, p_ref, v_ref, a_ref), all arrays (N, 2), SI units."""

    def __init__(self, mass: float = 10.0, kp: float = 1000.0, kd: float = 200.0, force_limit: float = 80.0):
        if min(mass, force_limit) <= 0 or min(kp, kd) < 0:
            raise ValueError("PDController: mass and force_limit must be > 0, gains ≥ 0")
        self.mass, self.kp, self.kd, self.force_limit = float(mass), float(kp), float(kd), float(force_limit)

    def command(self, pos, vel, p_ref, v_ref, a_ref) -> np.ndarray:
        force = self.mass * a_ref + self.kp * (p_ref - pos) + self.kd * (v_ref - vel)
        norm = np.hypot(force[..., 0], force[..., 1])
        over = norm > self.force_limit
        if over.any():  # rare on a feasible reference: only then pay for the rescale
            force[over] *= (self.force_limit / norm[over])[:, None]
        return force

    def to_dict(self) -> dict:
        return {"mass": self.mass, "kp": self.kp, "kd": self.kd, "force_limit": self.force_limit}
