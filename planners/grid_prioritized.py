"""grid-prioritized: the textbook MAPF baseline on a grid map — prioritized planning with space-time A*.

Only for scenarios read from a MovingAI map (they carry `scenario.grid`). Agents are planned one at a
time in index order, 4-connected moves or waits, one cell per step, around the cells earlier agents
reserve: no two agents in one cell at one step, no two trading cells in one step, nobody through an
earlier agent's goal once it has arrived, and nobody parking where a later-planned path still passes.
Following (entering a cell its occupant leaves in the same step) is allowed, as in CBS/LaCAM; the
default cell size keeps a right-angle follow 2r + 0.1 m apart (simplan.formats.gridworld).

Incomplete by nature (a bad order can wall an agent in): an agent with no path within the horizon
raises a UserError naming it. The plan is the grid solution on cell centres, `step_s` seconds a step
(default cell / v_max), so it is exactly what `simplan execute` would get from a solver's file.
"""

from __future__ import annotations

import heapq
from collections import deque

import numpy as np

from planners.base import number_option, reject_options
from simplan.errors import UserError
from simplan.formats.gridworld import grid_problem_of
from simplan.formats.solution import GridSolution, solution_plan
from simplan.limits import GRID_SEARCH_STATES_MAX
from simplan.plan import Plan
from simplan.scenario import Scenario

_MOVES = ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))


class GridPrioritizedPlanner:
    name = "grid-prioritized"
    grid_solutions = True  # cell centres, one cell per step (simplan.protocol)

    def __init__(self, step_s=None, horizon=None, **options):
        reject_options(self.name, options, ("step_s", "horizon"))
        self.step_s = number_option(self.name, "step_s", step_s, None, 1e-3, 60.0)
        self.horizon = number_option(self.name, "horizon", horizon, None, 1, 100_000, integer=True)

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        """Deterministic (index order); `seed` and the closed loop's `prior` are not used."""
        frame = scenario.grid
        if frame is None:
            raise UserError(f"planner '{self.name}' needs a grid map scenario (MAP.map --scen FILE.scen)")
        grid, tasks = grid_problem_of(scenario)  # cells on the map and free, or a one-line UserError
        blocked = grid.blocked
        starts, goals = [t.start for t in tasks], [t.goal for t in tasks]
        horizon = self.horizon or 4 * (frame.width + frame.height) + 2 * len(starts)
        vertex: set[tuple[int, int, int]] = set()  # (x, y, t) taken
        edge: set[tuple[int, int, int, int, int]] = set()  # (x0, y0, x1, y1, t): a move in step t-1 → t
        parked: dict[tuple[int, int], int] = {}  # goal cell → step from which its agent stays there
        last_use: dict[tuple[int, int], int] = {}  # cell → last step any planned path occupies it
        paths = []
        for i, (s, g) in enumerate(zip(starts, goals)):
            path = _space_time_astar(blocked, s, g, vertex, edge, parked, last_use, horizon, i)
            if path is None:
                raise UserError(
                    f"grid-prioritized: no path for agent {i} within {horizon} steps around agents 0..{i - 1} "
                    "(prioritized planning is incomplete)"
                )
            for t, c in enumerate(path):
                vertex.add((*c, t))
                last_use[c] = max(last_use.get(c, -1), t)
                if t:
                    edge.add((*c, *path[t - 1], t))  # the reverse move is the swap
            parked[g] = len(path) - 1
            paths.append(np.asarray(path, int))
        solution = GridSolution(paths=tuple(paths), source="grid-prioritized")
        step_s = self.step_s or frame.cell / scenario.limits.v_max
        plan = solution_plan(solution, frame, step_s)
        plan.info["planner"] = self.name
        return plan


def _distances(blocked: np.ndarray, goal: tuple[int, int]) -> np.ndarray:
    """BFS steps to `goal` from every cell (inf where unreachable): the exact heuristic."""
    h, w = blocked.shape
    dist = np.full((h, w), np.inf)
    dist[goal[1], goal[0]] = 0
    queue = deque([goal])
    while queue:
        x, y = queue.popleft()
        for dx, dy in _MOVES[1:]:
            nx, ny = x + dx, y + dy
            if 0 <= nx < w and 0 <= ny < h and not blocked[ny, nx] and dist[ny, nx] == np.inf:
                dist[ny, nx] = dist[y, x] + 1
                queue.append((nx, ny))
    return dist


def _space_time_astar(blocked, start, goal, vertex, edge, parked, last_use, horizon, agent=0):
    h, w = blocked.shape
    dist = _distances(blocked, goal)
    if dist[start[1], start[0]] == np.inf:
        return None
    earliest_rest = last_use.get(goal, -1)  # may only stay at the goal after every other use of it

    def free(c, t):
        if (*c, t) in vertex:
            return False
        arrived = parked.get(c)
        return arrived is None or t < arrived

    open_ = [(dist[start[1], start[0]], 0, start, None)]
    came: dict[tuple, tuple | None] = {}
    while open_:
        f, t, c, parent = heapq.heappop(open_)
        if (c, t) in came:
            continue
        came[(c, t)] = parent
        if len(came) > GRID_SEARCH_STATES_MAX:
            raise UserError(
                f"grid-prioritized: the search for agent {agent} gave up after {GRID_SEARCH_STATES_MAX:,} "
                f"(cell, step) states (an earlier agent may park on its only way; prioritized planning is incomplete)"
            )
        if c == goal and t > earliest_rest:
            path, node = [], (c, t)
            while node is not None:
                path.append(node[0])
                node = came[node]
            return path[::-1]
        if t >= horizon:
            continue
        for dx, dy in _MOVES:
            n = (c[0] + dx, c[1] + dy)
            if not (0 <= n[0] < w and 0 <= n[1] < h) or blocked[n[1], n[0]]:
                continue
            if not free(n, t + 1) or (*c, *n, t + 1) in edge or (n, t + 1) in came:
                continue
            heapq.heappush(open_, (t + 1 + dist[n[1], n[0]], t + 1, n, (c, t)))
    return None
