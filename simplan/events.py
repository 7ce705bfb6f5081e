"""Timed disturbances of a scenario: the optional `events:` list of the YAML schema (what physics does
with them: simplan.disturbances).

    events:
      - {type: push, time: 2.0, robot: 1, dv: [0.0, 1.5]}         # instantaneous velocity change (m/s)
      - {type: speed_limit, time: 1.0, robot: 0, v_max: 0.3}      # the robot can go no faster from then on
      - {type: stop, time: 3.0, robot: 2}                         # the robot fails and stays where it is
      - {type: obstacle, time: 2.0, obstacle: {type: circle, center: [0, 0], radius: 0.5}}

Scenario files without `events:` load exactly as before.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simplan import fields, limits
from simplan.errors import UserError
from simplan.limits import short

_KEYS = {
    "push": {"type", "time", "robot", "dv"},
    "speed_limit": {"type", "time", "robot", "v_max"},
    "stop": {"type", "time", "robot"},
    "obstacle": {"type", "time", "obstacle"},
}


@dataclass(frozen=True)
class Event:
    type: str
    time: float
    robot: int | None = None
    dv: tuple[float, float] | None = None
    v_max: float | None = None
    obstacle: object | None = None  # simplan.geometry.Circle | Box

    def to_dict(self) -> dict:
        out = {"type": self.type, "time": self.time}
        if self.robot is not None:
            out["robot"] = self.robot
        if self.dv is not None:
            out["dv"] = list(self.dv)
        if self.v_max is not None:
            out["v_max"] = self.v_max
        if self.obstacle is not None:
            out["obstacle"] = self.obstacle.to_dict()
        return out


def parse_events(value, source: str, n_robots: int) -> tuple[Event, ...]:
    """The `events:` list → Events sorted by time (stable). One-line UserErrors naming the field."""
    value = fields.optional_list(value, f"{source}: events", limits.EVENTS_MAX)
    events = []
    for i, e in enumerate(value):
        where = f"{source}: events[{i}]"
        kind = e.get("type") if isinstance(e, dict) else e
        if not isinstance(kind, str) or kind not in _KEYS:
            raise UserError(f"{where}.type: unknown event type {short(kind)} (choices: {', '.join(_KEYS)})")
        fields.mapping(e, where, _KEYS[kind])
        for key in sorted(_KEYS[kind]):
            if key not in e:
                raise UserError(f"{where}: missing '{key}'")
        t = fields.number(e["time"], f"{where}.time", 0.0, limits.EVENT_TIME_MAX)
        kw = {}
        if "robot" in e:
            r = e["robot"]
            if isinstance(r, bool) or not isinstance(r, int) or not 0 <= r < n_robots:
                raise UserError(f"{where}.robot: no robot {short(r)} (the scenario has robots 0..{n_robots - 1})")
            kw["robot"] = r
        if "dv" in e:
            kw["dv"] = fields.point(e["dv"], f"{where}.dv", bound=limits.PUSH_MAX)
        if "v_max" in e:
            kw["v_max"] = fields.number(e["v_max"], f"{where}.v_max", *limits.V_MAX_RANGE)
        if "obstacle" in e:
            kw["obstacle"] = fields.obstacle(e["obstacle"], f"{where}.obstacle")
        events.append(Event(type=kind, time=t, **kw))
    return tuple(sorted(events, key=lambda ev: ev.time))


def validate_events(scenario, source: str = "scenario") -> None:
    """Layout checks that need the whole scenario: an appearing obstacle must not cover a goal."""
    from simplan.geometry import ObstacleField

    for i, e in enumerate(scenario.events):
        if e.type != "obstacle":
            continue
        clearance = ObstacleField((e.obstacle,)).sdf(scenario.goals)
        j = int(np.argmin(clearance))
        if clearance[j] <= scenario.robot_radius:
            raise UserError(
                f"{source}: events[{i}].obstacle covers robots[{j}].goal (clearance {clearance[j]:.3f} m "
                f"≤ robot_radius {scenario.robot_radius} m)"
            )
