"""Prioritised planning with space-time A* (Erdmann & Lozano-Pérez 1987; Silver 2005, "Cooperative
pathfinding"): the classic decoupled multi-robot baseline.

Robots are planned one at a time in a priority order (default: longest straight-line distance first;
`order="index"`: scenario order). Each robot runs A* over (grid cell, time step) states on the occupancy
grid inflated by robot radius + `inflate_margin`: 8-connected moves (as in planners/data/astar.py, no
corner cutting) or a wait, one per step of dt = resolution / v_max. Move cost = distance in cells
(1 or √2), a wait costs 1 (a step of time); the heuristic is the exact static distance to the goal from
one backward Dijkstra (GridGraph), so A* is informed and consistent.

Every planned robot goes into a reservation table: boolean arrays over (t, row, col) with its disc
rasterised at its exact world waypoint at each integer step (cell centres) and at each half step (on a
half-cell lattice: the midpoint of any move lies on it). A move of a lower-priority robot is legal when
neither its end cell nor its midpoint is reserved, i.e. its centre stays ≥ R from every higher-priority
robot at t, t + ½ and t + 1. Both move linearly, so their squared distance is a convex quadratic in time;
R = √(D² + e²/16) (e the largest relative displacement in one step) makes the separation ≥ D = 2·radius
+ `margin` along the whole segment, not only at the samples: vertex, swap and edge conflicts all caught.
After its last waypoint a robot stays at its goal forever, so its disc stays reserved from then on.

Start and goal waypoints are the exact scenario points, not cell centres: steps that leave the exact
start, wait on it, enter or rest on the exact goal are checked in closed form against every higher-
priority segment instead of the table. A robot may only arrive when its goal stays clear for ever after.
Once every higher-priority robot has arrived the world is static, so time is clamped there in the closed
set: the search space is finite and an unreachable goal is proven so, not searched up to the horizon.

All robots share one clock (the grid dt) and are padded to the same length by waiting at their goals.
The raw grid plan stops and turns instantly at v_max, which the timing layer (a_max, j_max) can only
follow by slowing the whole team ~4x. So the team's waypoints get a moving average over `smooth` steps
(same kernel for every robot, on the shared clock; starts and goals stay exact): executed durations
halve. The smoothed plan is kept only if it still keeps 2·radius + margin/2 between robots and
radius + inflate_margin/2 from obstacles (checked exactly between waypoints), else a shorter window,
else the raw plan. Diagonal moves (√2·v_max) are left for the timing layer to slow down.

Known incompleteness: prioritised planning is not complete. A higher-priority robot ignores lower ones, so
it may park on or cross a lower robot's start while that one is still there, or block its only corridor;
the lower robot then finds no path within `max_steps` (or `max_expansions`). It is not a crash: that robot
waits at its start until every higher-priority robot has arrived, then follows its independent shortest
path (possibly colliding), and is listed in info["failed_robots"]. Robots placed closer than D at their
starts (or goals) fail in the same way.
"""

from __future__ import annotations

import heapq
import math
import time
from functools import partial

import numpy as np

from planners.base import number_option
from planners.data.astar import SQRT2, GridGraph, inflated_free
from planners.data.worlds import truncated_sdf_grid
from simplan.errors import UserError
from simplan.geometry import SdfGrid
from simplan.plan import Plan, min_obstacle_clearance, min_pairwise_distance, segment_distances
from simplan.scenario import Scenario

_ORDERS = ("distance", "index")
_GRID_MARGIN = 1.0  # m of free grid around starts, goals and obstacles: room to step aside
_START, _CELL, _GOAL = 0, 1, 2  # where a search node's robot is: exact start, a cell centre, exact goal
# (d_row, d_col, cost in cells); the wait move first
_MOVES = ((0, 0, 1.0),) + tuple(
    (dr, dc, SQRT2 if dr and dc else 1.0) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc
)


def _cell_of(sdf: SdfGrid, point) -> tuple[int, int]:
    r, c = sdf.world_to_cell(np.asarray(point, float))
    h, w = sdf.values.shape
    return int(np.clip(r, 0, h - 1)), int(np.clip(c, 0, w - 1))


class Grid:
    """The inflated occupancy grid with a blocked border ring (no bounds checks in the search)."""

    def __init__(self, sdf: SdfGrid, free: np.ndarray):
        self.sdf, self.res = sdf, sdf.resolution
        h, w = free.shape
        self.shape, self.hp, self.wp = (h, w), h + 2, w + 2
        pad = np.zeros((self.hp, self.wp), bool)
        pad[1:-1, 1:-1] = free
        self.free = free
        self.ok = pad.ravel().tolist()
        # world (x, y) of padded cell (0, 0): one cell below and left of the sdf grid's origin
        self.origin = (sdf.origin[0] - self.res, sdf.origin[1] - self.res)
        rows, cols = np.divmod(np.arange(self.hp * self.wp), self.wp)
        self.centres = np.stack([self.origin[0] + cols * self.res, self.origin[1] + rows * self.res], 1)
        # a cell's index on the half-cell lattice (2·hp × 2·wp): a move's midpoint is dbl[u] + the move's
        # lattice offset, whatever the move
        self.dbl = (2 * rows * 2 * self.wp + 2 * cols).tolist()

    def index(self, cell) -> int:
        """Padded flat index of an (unpadded) (row, col) cell."""
        return (int(cell[0]) + 1) * self.wp + int(cell[1]) + 1


class ReservationTable:
    """Where higher-priority robots are, in space-time: per step t, the cells (and half-cell lattice
    points, at t + ½) whose centre lies closer than `radius` to a reserved robot."""

    def __init__(self, grid: Grid, radius: float, capacity: int = 64):
        self.grid, self.radius = grid, float(radius)
        self.vertex = np.zeros((capacity, grid.hp, grid.wp), bool)  # [t]: positions at t
        self.edge = np.zeros((capacity, 2 * grid.hp, 2 * grid.wp), bool)  # [t]: positions at t + ½
        self.paths: list[np.ndarray] = []  # reserved world trajectories, each (T_i, 2)

    @property
    def capacity(self) -> int:
        return self.vertex.shape[0]

    def last_move(self) -> int:
        """Step from which every reserved robot rests at its last waypoint (the world is static)."""
        return max((len(p) - 1 for p in self.paths), default=0)

    def grow(self, capacity: int) -> None:
        """Extend the time axis; every reserved robot rests in the added steps (copy of the last one)."""
        extra = capacity - self.capacity
        if extra > 0:
            self.vertex = np.concatenate([self.vertex, np.repeat(self.vertex[-1:], extra, 0)])
            self.edge = np.concatenate([self.edge, np.repeat(self.edge[-1:], extra, 0)])

    def padded(self, length: int) -> np.ndarray:
        """(M, length, 2) reserved trajectories, each resting at its end."""
        return np.stack([np.concatenate([p, np.repeat(p[-1:], length - len(p), 0)]) for p in self.paths])

    def reserve(self, path: np.ndarray) -> None:
        path = np.asarray(path, float)
        if len(path) + 1 > self.capacity:  # the last step must have every robot at rest
            self.grow(max(len(path) + 1, 2 * self.capacity))
        self.paths.append(path)
        full = np.concatenate([path, np.repeat(path[-1:], self.capacity + 1 - len(path), 0)])
        self._stamp(self.vertex, full[: self.capacity], self.grid.res)
        self._stamp(self.edge, 0.5 * (full[:-1] + full[1:]), 0.5 * self.grid.res)

    def _stamp(self, table: np.ndarray, points: np.ndarray, spacing: float) -> None:
        """Mark, for every t, the lattice points of table[t] within `radius` of points[t] (all t at once)."""
        k = int(math.ceil(self.radius / spacing)) + 1
        off = np.arange(-k, k + 1)
        ox, oy = self.grid.origin
        ci = np.rint((points - (ox, oy)) / spacing).astype(int)  # (T, 2) nearest (col, row)
        rows = ci[:, 1, None, None] + off[None, :, None]
        cols = ci[:, 0, None, None] + off[None, None, :]
        dx = ox + cols * spacing - points[:, 0, None, None]
        dy = oy + rows * spacing - points[:, 1, None, None]
        hit = (dx * dx + dy * dy < self.radius**2) & (rows >= 0) & (cols >= 0)
        hit &= (rows < table.shape[1]) & (cols < table.shape[2])
        t, rows, cols = np.broadcast_arrays(np.arange(len(points))[:, None, None], rows, cols)
        table[t[hit], rows[hit], cols[hit]] = True

    def vertex_blocked(self, t: int, cell) -> bool:
        """Is (unpadded) cell (row, col) too close to a reserved robot at step t?"""
        return bool(self.vertex[min(t, self.capacity - 1), int(cell[0]) + 1, int(cell[1]) + 1])

    def move_blocked(self, t: int, cell, to) -> bool:
        """Is the move cell → to over steps t → t + 1 too close to a reserved robot (at t + ½ or t + 1)?"""
        t = min(t, self.capacity - 2)
        mid = (int(cell[0]) + int(to[0]) + 2, int(cell[1]) + int(to[1]) + 2)
        return bool(self.edge[t][mid]) or self.vertex_blocked(t + 1, to)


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
        given = [k for k, v in options.items() if v is not None]
        if given:
            raise UserError(
                f"planner '{self.name}' takes no option '{given[0]}' (options: order, resolution, margin, "
                "inflate_margin, max_steps, max_expansions, smooth)"
            )
        self.order = "distance" if order is None else str(order).strip().lower()
        if self.order not in _ORDERS:
            raise UserError(f"planner '{self.name}': option 'order' must be one of {_ORDERS}, got {order!r}")
        opt = partial(number_option, self.name)
        self.resolution = opt("resolution", resolution, 0.2, 0.01, 2.0)
        self.margin = opt("margin", margin, 0.1, 0.0)
        self.inflate_margin = opt("inflate_margin", inflate_margin, 0.1, 0.0)
        self.max_steps = opt("max_steps", max_steps, None, 1, integer=True)
        self.max_expansions = opt("max_expansions", max_expansions, 300_000, 1, integer=True)
        self.smooth = opt("smooth", smooth, 3, 1, integer=True)

    def plan(self, scenario: Scenario, seed: int = 0) -> Plan:  # deterministic: no randomness at all
        t_begin = time.perf_counter()
        r, res = scenario.robot_radius, self.resolution
        n = scenario.n_robots
        lower, upper = scenario.bounds(margin=_GRID_MARGIN)
        inflate = r + self.inflate_margin
        sdf = truncated_sdf_grid(scenario.obstacle_field, lower, upper, res, cap=inflate + res)
        free = inflated_free(sdf.values, inflate)
        start_cells = [_cell_of(sdf, p) for p in scenario.starts]
        goal_cells = [_cell_of(sdf, p) for p in scenario.goals]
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
            ctx = _Search(grid, table, scenario.starts[i], scenario.goals[i], start_cells[i], goal_cells[i])
            path, expanded[i] = ctx.run(heuristics[i], separation, max_steps, self.max_expansions)
            if path is None:
                failed.append(i)
                path = self._fallback(scenario, i, grid, independent[i], table.last_move())
            paths[i] = path
            table.reserve(path)
            wall[i] = time.perf_counter() - t0

        length = max(len(p) for p in paths)
        raw = np.stack([np.concatenate([p, np.repeat(p[-1:], length - len(p), 0)]) for p in paths])
        arrival = [int(len(p) - 1) for p in paths]
        dt = res / scenario.limits.v_max
        positions, window = self._smoothed(raw, scenario)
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

    def _smoothed(self, raw: np.ndarray, scenario: Scenario) -> tuple[np.ndarray, int]:
        """The widest moving average (≤ `smooth` steps) that keeps the clearances; (plan, window)."""
        r, field = scenario.robot_radius, scenario.obstacle_field
        raw_d = min_pairwise_distance(raw)[0]
        raw_c = min_obstacle_clearance(raw, field)
        # never worse than the raw plan, where a failed robot already broke the margins
        need_d = min(2 * r + 0.5 * self.margin, raw_d)
        need_c = min(r + 0.5 * self.inflate_margin, raw_c)
        for w in range(self.smooth, 1, -1):
            # full convolution over start/goal padding: index 0 is the start, the last the goal, exactly
            pad = np.concatenate([np.repeat(raw[:, :1], w - 1, 1), raw, np.repeat(raw[:, -1:], w - 1, 1)], 1)
            win = np.lib.stride_tricks.sliding_window_view(pad, w, axis=1)  # (N, T + w - 1, 2, w)
            # mean as offset from the window's first point: a robot at rest stays exactly where it is
            cand = win[..., 0] + (win - win[..., :1]).mean(-1)
            if min_pairwise_distance(cand)[0] >= need_d and min_obstacle_clearance(cand, field) >= need_c:
                return cand, w
        return raw, 1

    @staticmethod
    def _fallback(scenario: Scenario, i: int, grid: Grid, cells, wait: int) -> np.ndarray:
        """Wait at the start until every higher-priority robot has arrived, then the independent path
        (a straight line when even that does not exist), one cell per step."""
        s, g = scenario.starts[i], scenario.goals[i]
        if cells is None:
            k = max(1, math.ceil(np.linalg.norm(g - s) / grid.res))
            route = np.linspace(s, g, k + 1)
        else:
            route = grid.sdf.cell_to_world(cells)
            route[0], route[-1] = s, g
            if len(route) == 1:
                route = np.stack([s, g])
        return np.concatenate([np.repeat(s[None], wait, 0), route])


class _Search:
    """One robot's space-time A* against the reservation table of the robots planned before it."""

    def __init__(self, grid: Grid, table: ReservationTable, start, goal, start_cell, goal_cell):
        self.grid, self.table = grid, table
        self.start, self.goal = np.asarray(start, float), np.asarray(goal, float)
        self.s, self.g = grid.index(start_cell), grid.index(goal_cell)

    def run(self, h: list, separation: float, max_steps: int, max_expansions: int):
        """(T, 2) world waypoints from the exact start to the exact goal, or None; and expansions."""
        grid, table = self.grid, self.table
        if not math.isfinite(h[self.s]):
            return None, 0
        static = table.last_move()  # from here on, reserved robots rest: every check is the same
        table.grow(static + 2)
        length = static + 2
        others = table.padded(length) if table.paths else np.zeros((0, length, 2))

        def clear(p0, p1, t: int) -> bool:
            """Exact: moving p0 → p1 over steps t → t + 1 keeps `separation` from every reserved robot."""
            if not len(others):
                return True
            t = min(t, static)
            return bool(segment_distances(p0, p1, others[:, t], others[:, t + 1]).min() >= separation)

        def resting_clear(p) -> np.ndarray:
            """[t]: staying at p over t → t + 1 is clear, t = 0..static (constant after)."""
            if not len(others):
                return np.ones(static + 1, bool)
            d = segment_distances(p, p, others[:, :-1], others[:, 1:])  # (M, static + 1)
            return d.min(axis=0) >= separation

        # the earliest step from which resting on the exact goal stays clear for ever
        goal_ok = resting_clear(self.goal)
        if not goal_ok[-1]:
            return None, 0
        bad = np.flatnonzero(~goal_ok)
        goal_from = int(bad[-1]) + 1 if len(bad) else 0
        start_wait_ok = resting_clear(self.start).tolist()

        ok, dbl, centres = grid.ok, grid.dbl, grid.centres
        hw, he = grid.hp * grid.wp, 4 * grid.hp * grid.wp
        vtab = table.vertex[: static + 2].tobytes()
        etab = table.edge[: static + 1].tobytes()
        moves = [
            (
                dr * grid.wp + dc,
                cost,
                dr * grid.wp if dr and dc else 0,
                dc if dr and dc else 0,
                dr * 2 * grid.wp + dc,
            )
            for dr, dc, cost in _MOVES
        ]
        goal_u = self.g
        closed: dict[int, tuple] = {}
        best: dict[int, float] = {}
        heap = [(h[self.s], 0.0, 0, 0, self.s, _START, None)]  # (f, -g, tiebreak, t, cell, kind, parent)
        pushes = expansions = 0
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
                break
            nt = t + 1
            if nt > max_steps:
                continue
            g = -neg_g
            here = self.start if kind == _START else centres[u]
            vbase = (nt if nt <= static + 1 else static + 1) * hw
            ebase = tc * he + dbl[u]
            for off, cost, side_r, side_c, eoff in moves:
                v = u + off
                if not ok[v] or (side_r and not (ok[u + side_r] and ok[u + side_c])):
                    continue
                ng = g + cost
                hv = h[v]
                if hv == math.inf:
                    continue  # cut off from the goal for good
                if v == goal_u and nt >= goal_from and clear(here, self.goal, t):
                    pushes += 1  # arrival: the robot rests on the exact goal from nt on
                    heapq.heappush(heap, (round(ng, 6), -ng, pushes, nt, v, _GOAL, key))
                    continue
                if kind == _START and off == 0:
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
        return None, expansions

    def _waypoints(self, closed: dict, key) -> np.ndarray:
        out = []
        while key is not None:
            parent, u, kind = closed[key]
            out.append(self.start if kind == _START else self.goal if kind == _GOAL else self.grid.centres[u])
            key = parent
        return np.array(out[::-1], float)
