"""One robot's space-time A* against the reservation table of the robots planned before it.

A* runs over (grid cell, time step) states on the inflated occupancy grid: 8-connected moves (as in
planners/data/astar.py, no corner cutting) or a wait, one per step. Move cost = distance in cells (1 or
√2), a wait costs 1 (a step of time); the heuristic is the exact static distance to the goal from one
backward Dijkstra (GridGraph), so A* is informed and consistent.

Start and goal waypoints are the exact scenario points, not cell centres: steps that leave the exact
start, wait on it, enter or rest on the exact goal are checked in closed form against every higher-
priority segment instead of the table. A robot may only arrive when its goal stays clear for ever after.
Once every higher-priority robot has arrived the world is static, so time is clamped there in the closed
set: the search space is finite and an unreachable goal is proven so, not searched up to the horizon.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from simplan.plan import segment_distances

from .reservation import Grid, ReservationTable

_START, _CELL, _GOAL = 0, 1, 2  # where a search node's robot is: exact start, a cell centre, exact goal


class ExactChecks:
    """Closed-form separation checks for steps that touch the exact start or goal, against the reserved
    robots' trajectories (which rest from step `static` on)."""

    def __init__(self, table: ReservationTable, separation: float):
        self.static = static = table.last_move()  # from here on, reserved robots rest: checks repeat
        self.separation = separation
        length = static + 2
        self.others = table.padded(length) if table.paths else np.zeros((0, length, 2))

    def clear(self, p0, p1, t: int) -> bool:
        """Moving p0 → p1 over steps t → t + 1 keeps `separation` from every reserved robot."""
        if not len(self.others):
            return True
        t = min(t, self.static)
        d = segment_distances(p0, p1, self.others[:, t], self.others[:, t + 1])
        return bool(d.min() >= self.separation)

    def resting_clear(self, p) -> np.ndarray:
        """[t]: staying at p over t → t + 1 is clear, t = 0..static (constant after)."""
        if not len(self.others):
            return np.ones(self.static + 1, bool)
        d = segment_distances(p, p, self.others[:, :-1], self.others[:, 1:])  # (M, static + 1)
        return d.min(axis=0) >= self.separation


class SpaceTimeSearch:
    """One robot from its exact start to its exact goal through the cells the table leaves free."""

    def __init__(self, grid: Grid, table: ReservationTable, start, goal, start_cell, goal_cell):
        self.grid, self.table = grid, table
        self.start, self.goal = np.asarray(start, float), np.asarray(goal, float)
        self.s, self.g = grid.index(start_cell), grid.index(goal_cell)

    failure: str | None = None  # why run() returned None: one of FAILURES

    def run(self, h, separation, max_steps, max_expansions, deadline=math.inf):
        """(T, 2) world waypoints from the exact start to the exact goal, or None (then `failure` says
        why); and expansions. `deadline`: a time.process_time() value (CPU s) after which it gives up."""
        if not math.isfinite(h[self.s]):
            self.failure = "no path on the map"
            return None, 0
        exact = ExactChecks(self.table, separation)
        self.table.grow(exact.static + 2)
        # the earliest step from which resting on the exact goal stays clear for ever
        goal_ok = exact.resting_clear(self.goal)
        if not goal_ok[-1]:
            self.failure = "goal taken by a higher-priority robot"
            return None, 0
        bad = np.flatnonzero(~goal_ok)
        goal_from = int(bad[-1]) + 1 if len(bad) else 0
        start_wait_ok = exact.resting_clear(self.start).tolist()
        limits = (max_steps, max_expansions, deadline)
        return self._astar(h, exact, goal_from, start_wait_ok, limits)

    def _astar(self, h, exact: ExactChecks, goal_from, start_wait_ok, limits):
        # hot loop: flat lists and byte strings instead of numpy indexing, locals instead of attributes
        grid, table, static, clear = self.grid, self.table, exact.static, exact.clear
        dbl, centres, moves_of = grid.dbl, grid.centres, grid.moves
        hw, he = grid.hp * grid.wp, 4 * grid.hp * grid.wp
        vtab, etab = table.vertex_bytes, table.edge_bytes  # rows ≤ static + 1 exist: run() grew the table
        max_steps, max_expansions, deadline = limits
        goal_u = self.g
        closed: dict[int, tuple] = {}
        best: dict[int, float] = {}
        heap = [(h[self.s], 0.0, 0, 0, self.s, _START, None)]  # (f, -g, tiebreak, t, cell, kind, parent)
        pushes = expansions = 0
        horizon_hit = False
        while heap:
            _, neg_g, _, t, u, kind, parent = heapq.heappop(heap)
            tc = t if t < static else static
            key = "goal" if kind == _GOAL else (-(tc + 1) if kind == _START else tc * hw + u)
            if key in closed:
                continue
            closed[key] = (parent, u, kind)
            if kind == _GOAL:
                return self._waypoints(closed, key), expansions
            expansions += 1
            if expansions > max_expansions:
                self.failure = "max_expansions"
                return None, expansions
            if not expansions & 1023 and time.process_time() > deadline:
                self.failure = "time_limit"
                return None, expansions
            nt = t + 1
            if nt > max_steps:
                horizon_hit = True
                continue
            g = -neg_g
            here = self.start if kind == _START else centres[u]
            vbase = (nt if nt <= static + 1 else static + 1) * hw
            ebase = tc * he + dbl[u]
            for v, cost, eoff in moves_of[u]:
                ng = g + cost
                hv = h[v]
                if hv == math.inf:
                    continue  # cut off from the goal for good
                if v == goal_u and nt >= goal_from and clear(here, self.goal, t):
                    pushes += 1  # arrival: the robot rests on the exact goal from nt on
                    heapq.heappush(heap, (round(ng, 6), -ng, pushes, nt, v, _GOAL, key))
                    continue
                if kind == _START and v == u:
                    if not start_wait_ok[tc]:
                        continue
                    nkind, nkey = _START, -((nt if nt < static else static) + 1)
                else:
                    if vtab[vbase + v]:
                        continue
                    if kind == _START:
                        if not clear(here, centres[v], t):
                            continue
                    elif etab[ebase + eoff]:
                        continue
                    nkind, nkey = _CELL, (nt if nt < static else static) * hw + v
                if nkey in closed or ng >= best.get(nkey, math.inf):
                    continue
                best[nkey] = ng
                pushes += 1
                # f rounded so float noise does not hide ties, which then go deeper first (as in astar.py)
                heapq.heappush(heap, (round(ng + hv, 6), -ng, pushes, nt, v, nkind, key))
        self.failure = "max_steps" if horizon_hit else "boxed in (every reachable state searched)"
        return None, expansions

    def _waypoints(self, closed: dict, key) -> np.ndarray:
        out = []
        while key is not None:
            parent, u, kind = closed[key]
            out.append(self.start if kind == _START else self.goal if kind == _GOAL else self.grid.centres[u])
            key = parent
        return np.array(out[::-1], float)
