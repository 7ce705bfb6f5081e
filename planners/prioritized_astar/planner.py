"""Prioritised planning with space-time A* (Erdmann & Lozano-Pérez 1987; Silver 2005, "Cooperative
pathfinding"): the classic decoupled multi-robot baseline.

Robots are planned one at a time in a priority order (default: longest straight-line distance first;
`order="index"`: scenario order). Each runs a space-time A* (search.py) on the occupancy grid inflated
by robot radius + `inflate_margin`, one step of dt = resolution / v_max per move or wait, against a
reservation table (reservation.py) of the robots planned before it. All robots share one clock (the grid
dt) and are padded to the same length by waiting at their goals; the team's plan is then smoothed where
the clearances allow (smoothing.py).

Known incompleteness: prioritised planning is not complete. A higher-priority robot ignores lower ones, so
it may park on or cross a lower robot's start while that one is still there, or block its only corridor;
the lower robot then finds no path within `max_steps` (or `max_expansions`). It is not a crash: that robot
waits at its start until every higher-priority robot has arrived, then follows its independent shortest
path (possibly colliding), and is listed in info["failed_robots"]. Robots placed closer than D at their
starts (or goals) fail in the same way.
"""

from __future__ import annotations

import math
import time
from functools import partial

import numpy as np

from planners.base import number_option, reject_options
from planners.data.astar import SQRT2, GridGraph, inflated_free
from planners.data.worlds import truncated_sdf_grid
from simplan.errors import UserError
from simplan.feasibility import MARGINS
from simplan.plan import Plan, min_pairwise_distance
from simplan.scenario import Scenario

from .reservation import Grid, ReservationTable, cell_of
from .search import SpaceTimeSearch
from .smoothing import fallback_path, smoothed

_ORDERS = ("distance", "index")
_GRID_MARGIN = 1.0  # m of free grid around starts, goals and obstacles: room to step aside


class PrioritizedAStarPlanner:
    """Options: `order` ("distance" | "index"), `resolution` (m, 0.2), `margin` (m of inter-robot
    separation beyond 2·radius, 0.1), `inflate_margin` (m of obstacle clearance beyond the radius, 0.1),
    `max_steps` (arrival step limit per robot; default 4× the longest independent path + 20),
    `max_expansions` (per robot, 300000), `smooth` (moving-average window in steps, 3; 1 = raw grid plan)."""

    name = "prioritized-astar"

    def __init__(
        self,
        order: str | None = None,
        resolution=None,
        margin=None,
        inflate_margin=None,
        max_steps=None,
        max_expansions=None,
        smooth=None,
        **options,
    ):
        accepted = ("order", "resolution", "margin", "inflate_margin", "max_steps", "max_expansions", "smooth")
        reject_options(self.name, options, accepted)
        self.order = "distance" if order is None else str(order).strip().lower()
        if self.order not in _ORDERS:
            raise UserError(f"planner '{self.name}': option 'order' must be one of {_ORDERS}, got {order!r}")
        opt = partial(number_option, self.name)
        self.resolution = opt("resolution", resolution, 0.2, 0.01, 2.0)
        self.margin = opt("margin", margin, MARGINS.baseline_robot, 0.0)
        self.inflate_margin = opt("inflate_margin", inflate_margin, MARGINS.baseline_obstacle, 0.0)
        self.max_steps = opt("max_steps", max_steps, None, 1, integer=True)
        self.max_expansions = opt("max_expansions", max_expansions, 300_000, 1, integer=True)
        self.smooth = opt("smooth", smooth, 3, 1, integer=True)

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        # deterministic: no randomness at all; no use for a prior
        t_begin = time.perf_counter()
        r, res = scenario.robot_radius, self.resolution
        n = scenario.n_robots
        lower, upper = scenario.bounds(margin=_GRID_MARGIN)
        inflate = r + self.inflate_margin
        sdf = truncated_sdf_grid(scenario.obstacle_field, lower, upper, res, cap=inflate + res)
        free = inflated_free(sdf.values, inflate)
        start_cells = [cell_of(sdf, p) for p in scenario.starts]
        goal_cells = [cell_of(sdf, p) for p in scenario.goals]
        for c in start_cells + goal_cells:
            free[c] = True  # the exact point is validated clear; its cell centre is ≤ res/√2 from it
        grid = Grid(sdf, free)
        graph = GridGraph(free)

        # independent shortest paths: the heuristic (backward Dijkstra from each goal) and the fallback
        heuristics, independent = [], []
        for i in range(n):
            dist, pred = graph.search(goal_cells[i])
            heuristics.append(np.pad(dist, 1, constant_values=np.inf).ravel().tolist())
            cells = graph.path(dist, pred, start_cells[i])  # goal → start
            independent.append(None if cells is None else cells[::-1])
        longest = max((len(c) for c in independent if c is not None), default=2)
        max_steps = self.max_steps or 4 * longest + 20

        straight = np.linalg.norm(scenario.goals - scenario.starts, axis=1)
        order = list(range(n)) if self.order == "index" else sorted(range(n), key=lambda i: -straight[i])
        separation = 2 * r + self.margin
        # largest relative displacement in one step: a diagonal move between cell centres against a
        # reserved step that may also join exact points (≤ res/√2 off their cells) at both ends
        step = SQRT2 * res + 2 * SQRT2 * res
        table = ReservationTable(grid, math.sqrt(separation**2 + step**2 / 16), capacity=max_steps + 2)

        paths: list[np.ndarray | None] = [None] * n
        failed, expanded, wall = [], {}, {}
        for i in order:
            t0 = time.perf_counter()
            ctx = SpaceTimeSearch(
                grid, table, scenario.starts[i], scenario.goals[i], start_cells[i], goal_cells[i]
            )
            path, expanded[i] = ctx.run(heuristics[i], separation, max_steps, self.max_expansions)
            if path is None:
                failed.append(i)
                path = fallback_path(scenario, i, grid, independent[i], table.last_move())
            paths[i] = path
            table.reserve(path)
            wall[i] = time.perf_counter() - t0

        length = max(len(p) for p in paths)
        raw = np.stack([np.concatenate([p, np.repeat(p[-1:], length - len(p), 0)]) for p in paths])
        arrival = [int(len(p) - 1) for p in paths]
        dt = res / scenario.limits.v_max
        positions, window = smoothed(raw, scenario, self.smooth, self.margin, self.inflate_margin)
        dmin = min_pairwise_distance(positions)[0]
        info = {
            "planner": self.name,
            "order": self.order,
            "priority": [int(i) for i in order],
            "resolution_m": res,
            "grid_dt_s": dt,
            "separation_m": separation,
            "max_steps": max_steps,
            "failed_robots": sorted(failed),
            "arrival_steps": arrival,
            "grid_makespan_s": max(arrival) * dt,
            "smooth_window": window,
            "expanded_nodes": [int(expanded[i]) for i in range(n)],
            "expanded_total": int(sum(expanded.values())),
            "robot_wall_s": [round(wall[i], 4) for i in range(n)],
            "wall_s": round(time.perf_counter() - t_begin, 4),
            "min_robot_distance_m": float(dmin) if math.isfinite(dmin) else None,
        }
        return Plan(positions=positions, dt=dt, info=info)
