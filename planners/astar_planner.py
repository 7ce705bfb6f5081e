"""The training-data pipeline as a planner: grid A* + trajectory optimisation, each robot on its own.

It ignores the other robots (swaps collide, like `straight`), but it goes around obstacles with the same
clearance and smoothness as the training data: a baseline, and a way to look at what the model learns.
Each robot gets `horizon` waypoints, evenly spaced by arc length; dt is chosen so the longest path is
driven at v_max. A robot whose goal is unreachable on the inflated grid gets its straight line, and
the plan's info says so.
"""

from __future__ import annotations

import math

import numpy as np

from planners.base import reject_options
from planners.data.astar import astar, inflated_free
from planners.data.trajopt import TrajoptConfig, arc_length, clearance, optimize, resample
from planners.data.worlds import truncated_sdf_grid
from simplan.errors import UserError
from simplan.feasibility import MARGINS
from simplan.plan import Plan
from simplan.scenario import Scenario


class AStarPlanner:
    name = "astar"

    def __init__(
        self,
        horizon: int = 60,
        resolution: float = 0.05,
        inflate_margin: float = MARGINS.baseline_obstacle,
        **options,
    ):
        reject_options(self.name, options, ("horizon", "resolution", "inflate_margin"))
        if int(horizon) < 2 or resolution <= 0 or inflate_margin < 0:
            raise UserError("planner 'astar': horizon must be ≥ 2, resolution > 0, inflate_margin ≥ 0")
        self.horizon, self.resolution, self.inflate_margin = int(horizon), float(resolution), inflate_margin
        self.trajopt = TrajoptConfig()

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        # deterministic: no randomness at all; no use for a prior
        field = scenario.obstacle_field
        r = scenario.robot_radius
        lower, upper = scenario.bounds(margin=2.0)
        grid = truncated_sdf_grid(field, lower, upper, self.resolution, cap=1.0)
        free = inflated_free(grid.values, r + self.inflate_margin)
        paths, unreachable = [], []
        for i, (s, g) in enumerate(zip(scenario.starts, scenario.goals)):
            cs, cg = (tuple(int(v) for v in grid.world_to_cell(p)) for p in (s, g))
            f = free.copy()
            f[cs] = f[cg] = True  # a start closer than the margin still gets out (checked exactly below)
            cells = astar(f, cs, cg)
            if cells is None:
                unreachable.append(i)
                paths.append(np.linspace(s, g, self.horizon))
                continue
            path = grid.cell_to_world(cells)
            path[0], path[-1] = s, g
            traj = resample(optimize(path, grid, r, self.trajopt, self.horizon), self.horizon)
            if clearance(traj, field) < r:  # the optimiser only sees waypoints: keep the grid path then
                traj = resample(path, self.horizon)
            paths.append(traj)
        positions = np.stack(paths)
        longest = max(arc_length(p) for p in positions)
        dt = max(longest / scenario.limits.v_max / (self.horizon - 1), 1e-3)
        info = {
            "planner": self.name,
            "unreachable_robots": unreachable,
            "min_obstacle_clearance_m": min(clearance(p, field) for p in positions),
        }
        if not math.isfinite(info["min_obstacle_clearance_m"]):
            info["min_obstacle_clearance_m"] = None
        return Plan(positions=positions, dt=dt, info=info)
