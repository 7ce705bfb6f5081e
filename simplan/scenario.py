"""Scenarios: who starts where, who goes where, what is in the way, how fast robots may move.

A scenario comes from a YAML file (loaded with `yaml.safe_load`) or from a builtin name. Every field is
validated here, with one-line errors that name the field, so later stages can trust their input.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

import numpy as np

from simplan import fields, limits
from simplan.errors import UserError
from simplan.events import parse_events, validate_events
from simplan.geometry import Box, Circle, Obstacle, ObstacleField, closest_pair
from simplan.grid_frame import GridFrame
from simplan.limits import short


@dataclass(frozen=True)
class Limits:
    """Kinematic limits every robot obeys (2D norms): speed, acceleration, jerk."""

    v_max: float = 1.0  # m/s, 2D speed
    a_max: float = 2.0  # m/s², 2D norm
    j_max: float = 10.0  # m/s³, 2D norm

    def to_dict(self) -> dict:
        """The YAML `limits:` mapping."""
        return {"v_max": self.v_max, "a_max": self.a_max, "j_max": self.j_max}


@dataclass(frozen=True, eq=False)
class Scenario:
    """Who starts where, who goes where, what is in the way, how fast robots may move (and events)."""

    name: str
    starts: np.ndarray  # (N, 2) metres
    goals: np.ndarray  # (N, 2) metres
    robot_radius: float = 0.3
    obstacles: tuple[Obstacle, ...] = ()
    limits: Limits = field(default_factory=Limits)
    events: tuple = ()  # simplan.events.Event, sorted by time (optional `events:` list)
    grid: GridFrame | None = None  # where the grid lies, when the scenario came from a grid map

    @property
    def n_robots(self) -> int:
        """Number of robots N."""
        return len(self.starts)

    @cached_property
    def obstacle_field(self) -> ObstacleField:
        return ObstacleField(self.obstacles)

    def bounds(self, margin: float = 1.0) -> tuple[tuple[float, float], tuple[float, float]]:
        """Axis-aligned box around starts, goals and obstacles, grown by `margin` metres."""
        pts = [self.starts, self.goals]
        for o in self.obstacles:
            ext = o.radius if isinstance(o, Circle) else 0.5 * math.hypot(*o.size)
            c = np.asarray(o.center)
            pts.append(np.stack([c - ext, c + ext]))
        allp = np.concatenate(pts, axis=0)
        lo, hi = allp.min(axis=0) - margin, allp.max(axis=0) + margin
        return (float(lo[0]), float(lo[1])), (float(hi[0]), float(hi[1]))

    def to_dict(self) -> dict:
        """The scenario in the YAML schema (what `save` writes; `load_scenario` reads it back)."""
        return {
            "name": self.name,
            "robot_radius": self.robot_radius,
            "robots": [
                {"start": [float(s[0]), float(s[1])], "goal": [float(g[0]), float(g[1])]}
                for s, g in zip(self.starts, self.goals)
            ],
            "obstacles": [o.to_dict() for o in self.obstacles],
            "limits": self.limits.to_dict(),
            **({"events": [e.to_dict() for e in self.events]} if self.events else {}),
            **({"grid": self.grid.to_dict()} if self.grid is not None else {}),
        }


# ---------------------------------------------------------------- parsing and validation

_TOP_KEYS = {"name", "robot_radius", "robots", "obstacles", "limits", "events", "grid"}
_ROBOT_KEYS = {"start", "goal"}
_LIMIT_RANGES = {"v_max": limits.V_MAX_RANGE, "a_max": limits.A_MAX_RANGE, "j_max": limits.J_MAX_RANGE}


def scenario_from_dict(data, source: str = "scenario") -> Scenario:
    """Build and validate a Scenario from the YAML schema (docs/ARCHITECTURE.md; bounds: simplan.limits)."""
    data = fields.mapping(data, source, _TOP_KEYS)
    default_name = "".join(c if c.isprintable() else "_" for c in Path(source).stem)[: limits.NAME_MAX]
    name = fields.text(data.get("name", default_name or "scenario"), f"{source}: name", limits.NAME_MAX)
    radius = fields.number(
        data.get("robot_radius", 0.3), f"{source}: robot_radius", limits.RADIUS_MIN, limits.RADIUS_MAX
    )
    robots = data.get("robots")
    if not isinstance(robots, list) or not 1 <= len(robots) <= limits.ROBOTS_MAX:
        got = f"{len(robots)} robots" if isinstance(robots, list) else type(robots).__name__
        raise UserError(f"{source}: robots: expected a list of 1..{limits.ROBOTS_MAX} robots, got {got}")
    starts, goals = [], []
    for i, r in enumerate(robots):
        where = f"{source}: robots[{i}]"
        fields.mapping(r, where, _ROBOT_KEYS)
        for key in ("start", "goal"):
            if key not in r:
                raise UserError(f"{where}: missing '{key}'")
        starts.append(fields.point(r["start"], f"{where}.start"))
        goals.append(fields.point(r["goal"], f"{where}.goal"))
    obstacles = fields.optional_list(data.get("obstacles"), f"{source}: obstacles", limits.OBSTACLES_MAX)
    obstacles = tuple(fields.obstacle(o, f"{source}: obstacles[{i}]") for i, o in enumerate(obstacles))
    lim = data.get("limits")
    lim = {} if lim is None else fields.mapping(lim, f"{source}: limits", set(_LIMIT_RANGES))
    limits_ = Limits(**{k: fields.number(v, f"{source}: limits.{k}", *_LIMIT_RANGES[k]) for k, v in lim.items()})
    scenario = Scenario(
        name=name,
        starts=np.array(starts, float),
        goals=np.array(goals, float),
        robot_radius=radius,
        obstacles=obstacles,
        limits=limits_,
        events=parse_events(data.get("events"), source, len(starts)),
        grid=_grid_frame(data.get("grid"), source),
    )
    validate_arena(scenario, source)
    validate_layout(scenario, source)
    validate_events(scenario, source)
    return scenario


def _grid_frame(value, source: str):
    if value is None:
        return None
    return GridFrame.from_dict(value, f"{source}: grid")


def validate_arena(s: Scenario, source: str = "scenario") -> None:
    """Starts, goals and every obstacle (appearing ones too) fit in a box of side limits.ARENA_MAX."""
    appearing = tuple(e.obstacle for e in s.events if e.type == "obstacle")
    (x0, y0), (x1, y1) = replace(s, obstacles=s.obstacles + appearing).bounds(margin=0.0)
    side = max(x1 - x0, y1 - y0)
    if side > limits.ARENA_MAX:
        raise UserError(
            f"{source}: the scene spans {side:.0f} m; at most {limits.ARENA_MAX:.0f} m "
            "(grid planners allocate side² cells; split the scene or scale it down)"
        )


def validate_layout(s: Scenario, source: str = "scenario") -> None:
    """Starts (and goals) pairwise ≥ 2·radius apart; none inside or touching an obstacle."""
    for label, pts in (("start", s.starts), ("goal", s.goals)):
        if len(pts) > 1:
            i, j, d = closest_pair(pts)
            if d < 2 * s.robot_radius:
                raise UserError(
                    f"{source}: robots[{i}].{label} and robots[{j}].{label} are {d:.3f} m apart, "
                    f"closer than 2·robot_radius = {2 * s.robot_radius:.3f} m"
                )
        if s.obstacles:
            clearance = s.obstacle_field.sdf(pts)
            i = int(np.argmin(clearance))
            if clearance[i] <= s.robot_radius:
                raise UserError(
                    f"{source}: robots[{i}].{label} {pts[i].tolist()} is inside or touching an obstacle "
                    f"(clearance {clearance[i]:.3f} m ≤ robot_radius {s.robot_radius} m)"
                )


# ---------------------------------------------------------------- builtins


def swap_radius(n: int) -> float:
    """Circle radius of swap-N: 3 m up to 8 robots, 4 m up to 16, then 1.25 m of arc per robot."""
    if n <= 8:
        return 3.0
    if n <= 16:
        return 4.0
    return n * 1.25 / (2 * math.pi)


def circle_swap(n: int, radius: float, name: str, obstacles: tuple[Obstacle, ...] = ()) -> Scenario:
    """N robots evenly on a circle, each going to the antipodal point."""
    ang = 2 * math.pi * np.arange(n) / n
    starts = radius * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return Scenario(name=name, starts=starts, goals=-starts, obstacles=obstacles)


def _multimodal() -> Scenario:
    """One robot, several obstacles between start and goal: many homotopy classes to choose from."""
    obstacles = (
        Circle((0.0, 0.0), 0.9),
        Circle((-1.6, 1.5), 0.6),
        Circle((1.6, -1.5), 0.6),
        Box((0.0, 2.6), (1.4, 0.6), 0.3),
        Box((0.0, -2.6), (1.4, 0.6), -0.3),
    )
    return Scenario(
        name="multimodal-1",
        starts=np.array([[-3.0, 0.0]]),
        goals=np.array([[3.0, 0.0]]),
        obstacles=obstacles,
    )


_BUILTINS = {
    "obstacle-swap-4": lambda: circle_swap(4, 3.0, "obstacle-swap-4", (Circle((0.0, 0.0), 1.0),)),
    "obstacle-swap-6": lambda: circle_swap(6, 3.0, "obstacle-swap-6", (Circle((0.0, 0.0), 1.0),)),
    "multimodal-1": _multimodal,
}
_SWAP = re.compile(r"^swap-(\d{1,12})$")  # digit counts bounded: int() of a huge string is slow
_FIELD = re.compile(r"^field-(\d{1,12})-s(\d{1,12})$")


def random_field(n: int, seed: int) -> Scenario:
    """field-N-sS: N robots with random starts and goals among 3–6 random obstacles in a 10 m square.

    Deterministic in (N, S); draws are rejected until the layout passes validation (bounded tries).
    """
    rng = np.random.default_rng([n, seed])
    half = 5.0
    for _ in range(200):
        obstacles = []
        for _ in range(int(rng.integers(3, 7))):
            c = tuple(float(v) for v in rng.uniform(-3.0, 3.0, 2))
            if rng.random() < 0.5:
                obstacles.append(Circle(c, float(rng.uniform(0.3, 0.8))))
            else:
                size = tuple(float(v) for v in rng.uniform(0.4, 1.4, 2))
                obstacles.append(Box(c, size, float(rng.uniform(-np.pi, np.pi))))
        f = ObstacleField(obstacles)
        pts = []
        for _ in range(2000):
            if len(pts) == 2 * n:
                break
            p = rng.uniform(-half, half, 2)
            if f.sdf(p) > 0.6 and all(np.linalg.norm(p - q) > 1.0 for q in pts):
                pts.append(p)
        if len(pts) < 2 * n:
            continue
        starts, goals = np.array(pts[:n]), np.array(pts[n:])
        if np.linalg.norm(goals - starts, axis=1).min() < 3.0:
            continue
        return Scenario(name=f"field-{n}-s{seed}", starts=starts, goals=goals, obstacles=tuple(obstacles))
    raise UserError(f"field-{n}-s{seed}: no valid layout found; use fewer robots")


def builtin_names() -> list[str]:
    """Names shown by `simplan scenarios`; swap-N works for any N ≥ 2 (a few are listed)."""
    return [f"swap-{n}" for n in (2, 4, 6, 8, 10, 16, 32)] + sorted(_BUILTINS) + ["field-6-s0"]


def builtin(name: str) -> Scenario:
    m = _SWAP.match(name)
    if m:
        n = int(m.group(1))
        if not 2 <= n <= limits.ROBOTS_MAX:
            raise UserError(f"scenario '{name}': swap-N needs N ≥ 2 and at most {limits.ROBOTS_MAX} robots")
        return circle_swap(n, swap_radius(n), name)
    m = _FIELD.match(name)
    if m:
        n = int(m.group(1))
        if not 1 <= n <= 12:
            raise UserError(f"scenario '{name}': field-N-sS takes 1 ≤ N ≤ 12 robots")
        seed = int(m.group(2))
        if seed > limits.SEED_MAX:
            raise UserError(f"scenario '{name}': field seed must be in 0..{limits.SEED_MAX}")
        return random_field(n, seed)
    if name in _BUILTINS:
        return _BUILTINS[name]()
    raise UserError(
        f"unknown scenario {short(name)} (builtins: swap-N for N ≥ 2, field-N-sSEED, {', '.join(sorted(_BUILTINS))}; "
        "or a path to a .yaml file)"
    )
