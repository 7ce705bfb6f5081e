"""A scenario's events in physics.

`EventRunner` applies them, driven by `Simulation` at the control rate (10 ms resolution):
- push: `qvel += dv`; the controller then recovers from wherever the robot was thrown.
- speed_limit: the robot tracks a *virtual* reference point that moves toward the commanded one at
  most v_max: it falls behind its plan instead of following it (a weak motor, a slipping wheel).
- stop: the robot holds its position at the stop time (zero-velocity reference) for good; to everyone
  else it is an obstacle. Others can still shove it (it is a robot body; contacts count).
- obstacle: appearing obstacles are built into the MuJoCo scene from the start, 50 m below the arena
  (no contact possible), and moved into place at their time. An obstacle that would land on a robot
  at that moment (clearance ≤ robot_radius) is SKIPPED: it never appears, and the event log (report
  `events`) says so with a warning. An appearing obstacle that covers a goal is bad input (UserError).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from simplan.geometry import ObstacleField

HIDDEN_DEPTH = -50.0  # m: z offset of an obstacle that has not appeared yet


def physics_scenario(scenario):
    """The scenario whose MuJoCo scene holds every obstacle that may appear (appended, hidden first)."""
    extra = tuple(e.obstacle for e in scenario.events if e.type == "obstacle")
    return replace(scenario, obstacles=tuple(scenario.obstacles) + extra) if extra else scenario


class EventRunner:
    """Applies a scenario's events to a Simulation; `log` is report.json's `events` section."""

    def __init__(self, sim):
        s = sim.scenario
        self.events = list(s.events)
        self.next_time = self.events[0].time if self.events else math.inf
        self._k = 0
        self.log: list[dict] = []
        self.stopped: dict[int, np.ndarray] = {}  # robot → held position
        self.speed_limits: dict[int, float] = {}
        self._virtual: dict[int, np.ndarray] = {}  # speed-limited robot → virtual reference point
        self.obstacles = list(s.obstacles)  # what is there now (planner view)
        n_static = len(s.obstacles)
        self._geom = {}  # event index → hidden geom name
        k = 0
        for idx, e in enumerate(self.events):
            if e.type == "obstacle":
                self._geom[idx] = f"obstacle{n_static + k}"
                k += 1
        self.hide(sim.model)

    @property
    def active(self) -> bool:
        return bool(self.events)

    def hide(self, model) -> None:
        """Put every not-yet-appeared obstacle of `model` below the arena (physics or visual twin)."""
        for idx, name in self._geom.items():
            if idx >= self._k:
                model.geom(name).pos[2] += HIDDEN_DEPTH

    def apply_due(self, sim, t: float) -> None:
        while self._k < len(self.events) and self.events[self._k].time <= t + 1e-9:
            idx, e = self._k, self.events[self._k]
            self._k += 1
            entry = {"time_s": round(t, 4), **e.to_dict(), "applied": True}
            if e.type == "push":
                sim.apply_impulse(e.robot, e.dv)
            elif e.type == "speed_limit":
                self.speed_limits[e.robot] = e.v_max
                self._virtual[e.robot] = sim.positions()[e.robot]
            elif e.type == "stop":
                self.stopped[e.robot] = sim.positions()[e.robot]
            elif e.type == "obstacle":
                self._appear(sim, idx, e, entry)
            self.log.append(entry)
        self.next_time = self.events[self._k].time if self._k < len(self.events) else math.inf

    def _appear(self, sim, idx, e, entry) -> None:
        clearance = ObstacleField((e.obstacle,)).sdf(sim.positions())
        j = int(np.argmin(clearance))
        if clearance[j] <= sim.scenario.robot_radius:
            entry["applied"] = False
            entry["warning"] = (
                f"obstacle would land on robot {j} (clearance {clearance[j]:.3f} m): skipped, it never appears"
            )
            return
        for model in sim.compiled_models():
            model.geom(self._geom[idx]).pos[2] -= HIDDEN_DEPTH
        self.obstacles.append(e.obstacle)

    def filter(self, p_ref, v_ref, a_ref, dt: float):
        """The reference each robot can really track now (stopped: hold; speed-limited: lagging)."""
        if not self.stopped and not self._virtual:
            return p_ref, v_ref, a_ref
        p_ref, v_ref, a_ref = p_ref.copy(), v_ref.copy(), a_ref.copy()
        for i, q in self._virtual.items():
            step = p_ref[i] - q
            dist = float(np.hypot(*step))
            room = self.speed_limits[i] * dt
            if dist > room:
                step *= room / dist
            q += step
            p_ref[i], v_ref[i], a_ref[i] = q, step / dt, 0.0
        for i, hold in self.stopped.items():
            p_ref[i], v_ref[i], a_ref[i] = hold, 0.0, 0.0
        return p_ref, v_ref, a_ref
