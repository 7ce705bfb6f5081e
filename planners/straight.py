"""Straight lines at constant speed: the simplest plan, and the perfect test of contact reporting.

Every robot moves along its start→goal segment at constant speed; all arrive together, the longest
segment at v_max. It ignores other robots and obstacles, so swaps collide head-on.
"""

from __future__ import annotations

import math

import numpy as np

from planners.base import reject_options
from simplan.plan import Plan
from simplan.prior import straight_line
from simplan.scenario import Scenario


class StraightPlanner:
    name = "straight"

    def __init__(self, dt: float = 0.1, **options):
        reject_options(self.name, options)
        self.dt = dt

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        dist = np.linalg.norm(scenario.goals - scenario.starts, axis=1)
        seconds = max(dist.max() / scenario.limits.v_max, self.dt)
        t = max(2, math.ceil(seconds / self.dt - 1e-9) + 1)
        positions = straight_line(scenario.starts, scenario.goals, t)
        return Plan(positions=positions, dt=self.dt, info={"planner": self.name})
