"""What physics reported: contact episodes and the Execution (report.json's `execution` section)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Contact:
    """One contact episode between two bodies."""

    time_s: float
    a: str
    b: str
    depth_m: float
    position: tuple[float, float]
    end_s: float | None = None  # None while still touching

    @property
    def robot_robot(self) -> bool:
        return self.b.startswith("robot")

    def to_dict(self) -> dict:
        return {"time_s": round(self.time_s, 4), "a": self.a, "b": self.b, "depth_m": self.depth_m}


@dataclass
class Execution:
    """What really happened in physics; `to_dict()` is report.json's `execution` section."""

    contacts: list[Contact]
    min_robot_distance_m: float | None
    min_obstacle_clearance_m: float | None  # centre to obstacle surface; contact below robot_radius
    max_tracking_error_m: float
    goal_error_m: list[float]
    reached: list[bool]
    goal_tolerance: float
    sim_seconds: float
    wall_seconds: float
    physics_dt: float
    control_dt: float
    times: np.ndarray = field(repr=False)  # (K,) control instants
    positions: np.ndarray = field(repr=False)  # (N, K, 2) executed positions at those instants
    # (N, K, 2) the reference each robot tracked at those instants (NaN while there was none)
    reference_positions: np.ndarray | None = field(default=None, repr=False)
    events: list = field(default_factory=list)  # what the scenario's events did (EventRunner.log)
    safety_filter: dict | None = None  # the safety filter's config and interventions, when it was on
    physics: dict = field(default_factory=lambda: {"stable": True})  # MuJoCo instability, if any

    @property
    def robot_robot_contacts(self) -> int:
        """Contact episodes between two robots."""
        return sum(c.robot_robot for c in self.contacts)

    @property
    def robot_obstacle_contacts(self) -> int:
        """Contact episodes between a robot and an obstacle."""
        return sum(not c.robot_robot for c in self.contacts)

    def settle_times(self, goals: np.ndarray) -> np.ndarray:
        """(N,) when each robot came within the goal tolerance of its goal for good (inf: it did not)."""
        return settle_times(self.times, self.positions, goals, self.goal_tolerance)

    def to_dict(self) -> dict:
        """report.json's `execution` section."""
        return {
            "robot_robot_contacts": self.robot_robot_contacts,
            "robot_obstacle_contacts": self.robot_obstacle_contacts,
            "contacts": [c.to_dict() for c in self.contacts],
            "min_robot_distance_m": self.min_robot_distance_m,
            "min_obstacle_clearance_m": self.min_obstacle_clearance_m,
            "max_tracking_error_m": self.max_tracking_error_m,
            "goal_error_m": self.goal_error_m,
            "reached": self.reached,
            "goal_tolerance_m": self.goal_tolerance,
            "sim_seconds": self.sim_seconds,
            "wall_seconds": self.wall_seconds,
            "real_time_factor": self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else None,
            "physics_dt": self.physics_dt,
            "control_dt": self.control_dt,
            "physics": self.physics,
            **({"events": self.events} if self.events else {}),
            **({"safety_filter": self.safety_filter} if self.safety_filter is not None else {}),
        }


def settle_times(times: np.ndarray, positions: np.ndarray, goals: np.ndarray, tol: float) -> np.ndarray:
    """(N,) first time of `times` (K,) after which each robot of `positions` (N, K, 2) stays within tol
    of its goal (inf if it is not there at the end)."""
    far = np.linalg.norm(positions - np.asarray(goals)[:, None], axis=-1) > tol  # (N, K)
    out = np.full(len(goals), np.inf)
    for i, row in enumerate(far):
        if not row[-1]:
            last = np.flatnonzero(row)
            out[i] = times[last[-1] + 1] if len(last) else times[0]
    return out
