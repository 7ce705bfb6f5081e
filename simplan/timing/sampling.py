"""Sampling timed paths on one clock: each robot's phase s(t) along its path (robots.py's profiles, the
online timing's simulated phases) turned into positions, velocities and accelerations at the control rate,
every moving robot's path evaluated in one array pass (pieces.py)."""

from __future__ import annotations

import numpy as np

from simplan.timing.paths import ROBOTS_PER_PASS, RobotPath, pieces_of


def sample_robots(paths: list[RobotPath], profiles, dt: float):
    """(t, positions, velocities, accelerations) of all robots on one clock at `dt` (every moving
    robot's path evaluated in one pass: pieces.py)."""
    end = max([p.finish for p in profiles if p is not None] + [0.0])
    steps = int(np.ceil(end / dt - 1e-9)) + 1
    t = np.arange(steps) * dt
    t, pos, vel, acc = sample_phases(
        paths, t, lambda sel: np.stack([profiles[i].table.sample(t, paths[i].length) for i in sel])
    )
    rows = [i for i, p in enumerate(paths) if p.q is not None]
    vel[rows, -1], acc[rows, -1] = 0.0, 0.0
    return t, pos, vel, acc


def sample_phases(paths: list[RobotPath], t: np.ndarray, phases):
    """(t, positions, velocities, accelerations) on the paths from each moving robot's phase:
    phases(robot indices) gives their (s, ṡ, s̈) at t, (R, S, 3); static robots hold. Evaluated a few
    robots at a time (temporaries that stay small), every path in one pass (pieces.py)."""
    n, steps = len(paths), len(t)
    pos, vel, acc = np.zeros((n, steps, 2)), np.zeros((n, steps, 2)), np.zeros((n, steps, 2))
    rows, pieces = pieces_of(paths)
    for i, path in enumerate(paths):
        if path.q is None:
            pos[i] = path.hold
    step = max(1, ROBOTS_PER_PASS * 4096 // max(steps, 1))
    for a in range(0, len(rows), step):
        sel = rows[a : a + step]
        phase = phases(sel)
        u = np.clip(phase[..., 0], 0.0, np.array([paths[i].length for i in sel])[:, None])
        d0, d1, d2 = pieces(np.arange(a, a + len(sel)), u, 3)
        rate, rate_dot = phase[..., 1:2], phase[..., 2:3]
        pos[sel], vel[sel] = d0, d1 * rate
        acc[sel] = d2 * rate**2 + d1 * rate_dot
    return t, pos, vel, acc
