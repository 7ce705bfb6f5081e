"""The Reference: what the controllers track, sampled at the control rate on one clock."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from simplan.errors import UserError
from simplan.limits import short

FINISH_TOL_M = 1e-6  # finish_times' default: at its final position within this, at rest


@dataclass(frozen=True, eq=False)
class Reference:
    """What the controllers track: every robot's position, velocity and acceleration on one clock."""

    t: np.ndarray  # (S,) seconds, starting at 0, step control_dt
    positions: np.ndarray  # (N, S, 2)
    velocities: np.ndarray  # (N, S, 2)
    accelerations: np.ndarray  # (N, S, 2)
    control_dt: float
    stretch: float  # ≥ 1 for team timing: how much slower than the plan's own schedule
    duration_s: float
    max_path_deviation_m: float  # largest distance from the planned polyline
    method: str = "team"  # which timing made it (team | robots | ...)
    info: dict = field(default_factory=dict)  # the proof, lower bound, fallback reason (report.json)

    @classmethod
    def sampled(cls, t, positions, velocities, accelerations, control_dt, method: str, deviation_m: float,
                stretch: float = 1.0) -> Reference:  # fmt: skip
        """A Reference from its samples (every timing builds one this way): the duration is t's last."""
        return cls(t, positions, velocities, accelerations, float(control_dt), float(stretch), float(t[-1]),
                   float(deviation_m), method)  # fmt: skip

    @property
    def n_robots(self) -> int:
        """Number of robots N."""
        return self.positions.shape[0]

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, v, a), each (N, 2), at time t: linear between samples, held at the ends."""
        pva = self._pva
        x = float(t) / self.control_dt
        last = len(self.t) - 1
        if x <= 0:
            out = pva[0]
        elif x >= last:
            out = pva[last]
        else:
            try:  # (the sim calls this every control step: NaN, which only fails here, costs no test)
                i = int(x)
            except ValueError:
                raise UserError(f"Reference.sample: t must be a time in seconds, got {short(t)}") from None
            f = x - i
            out = pva[i] + f * (pva[i + 1] - pva[i])
        return out[0], out[1], out[2]

    @cached_property
    def _pva(self) -> np.ndarray:
        """(S, 3, N, 2): p, v, a stacked per sample, so sample() is one interpolation. Made on first use:
        most references are never sampled (the timing builds candidates and keeps one)."""
        return np.stack((self.positions, self.velocities, self.accelerations), axis=0).transpose(2, 0, 1, 3).copy()

    def finish_times(self, tol_m: float = FINISH_TOL_M) -> np.ndarray:
        """(N,) per robot: the first sample time after which it stays at its final position, at rest."""
        # the default tolerance's answer is kept: the timing asks several times
        return self._default_finish.copy() if tol_m == FINISH_TOL_M else self._finish_times(tol_m)

    @cached_property
    def _default_finish(self) -> np.ndarray:
        return self._finish_times(FINISH_TOL_M)

    def _finish_times(self, tol_m: float) -> np.ndarray:
        # The last sample where each robot moves, looked for from the end in growing windows: most
        # robots move until close to the end, so most samples are never looked at (the same answer
        # as testing them all).
        n, steps = self.positions.shape[:2]
        last, todo, hi, width = np.full(n, -1), np.arange(n), steps, 32
        while len(todo) and hi > 0:
            lo = max(0, hi - width)
            goal = self.positions[todo, -1:]
            moved = np.linalg.norm(self.positions[todo, lo:hi] - goal, axis=-1) > tol_m
            moving = moved | (np.linalg.norm(self.velocities[todo, lo:hi], axis=-1) > 1e-9)
            hit = moving.any(axis=1)
            last[todo[hit]] = hi - 1 - np.argmax(moving[hit, ::-1], axis=1)
            todo, hi, width = todo[~hit], lo, 4 * width
        return self.t[np.minimum(last + 1, steps - 1)] * (last >= 0)

    def to_dict(self) -> dict:
        """The `timing` section of report.json."""
        finish = self.finish_times()
        return {
            "method": self.method,
            "duration_s": self.duration_s,
            "makespan_s": float(finish.max()) if len(finish) else 0.0,
            "finish_times_s": [round(float(x), 4) for x in finish],
            "stretch": self.stretch,
            "control_dt": self.control_dt,
            "max_path_deviation_m": self.max_path_deviation_m,
            **self.info,
        }


def held_at_rest(positions, velocities, accelerations, steps: int):
    """(…, S, 2) position, velocity and acceleration samples extended to `steps` samples: at the last
    position, at rest (how a finished robot waits for the others on one clock)."""
    pad = [(0, 0)] * (positions.ndim - 2) + [(0, steps - positions.shape[-2]), (0, 0)]
    return np.pad(positions, pad, mode="edge"), np.pad(velocities, pad), np.pad(accelerations, pad)
