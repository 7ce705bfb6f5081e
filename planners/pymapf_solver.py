"""pymapf: a MAPF solver from the package registry (LaCAM by default; PIBT, CBS, weighted CBS,
prioritized, LNS) on a grid map scenario — the optional `simplan[mapf]` extra.

The solver's grid paths go through exactly the checks a solution file gets (`simplan execute`): each
path starts on its task's start, ends on its goal, moves to a 4-neighbour or waits on free cells;
vertex and swap conflicts are counted in the plan's info (0 on the shipped maps, tests/test_mapf_solver.py),
and physics has the last word. pymapf's cells are (row, column); simplan's (x, y) = (column, row).
"""

from __future__ import annotations

import time

from planners.base import number_option, reject_options
from simplan.errors import UserError
from simplan.formats.gridworld import grid_problem_of
from simplan.formats.solution import ParsedPath, check_solution, solution_plan
from simplan.limits import short
from simplan.plan import Plan
from simplan.scenario import Scenario

ALGORITHMS = ("lacam", "pibt", "cbs", "wcbs", "prioritized", "lns")


class PymapfPlanner:
    name = "pymapf"
    grid_solutions = True  # cell centres, one cell per step (simplan.protocol)

    def __init__(self, algorithm=None, step_s=None, **options):
        reject_options(self.name, options, ("algorithm", "step_s"))
        self.algorithm = str(algorithm or "lacam")
        if self.algorithm not in ALGORITHMS:
            raise UserError(
                f"planner 'pymapf': algorithm must be one of {', '.join(ALGORITHMS)}, got {short(self.algorithm)}"
            )
        self.step_s = number_option(self.name, "step_s", step_s, None, 1e-3, 10.0)

    def plan(self, scenario: Scenario, seed: int = 0, prior=None) -> Plan:
        """`seed` and the closed loop's `prior` are not used (pymapf's solvers are deterministic)."""
        try:
            import pymapf
        except ImportError:
            raise UserError(
                "planner 'pymapf' needs the optional extra: pip install 'simplan[mapf]'"
            ) from None
        grid, tasks = grid_problem_of(scenario)
        agents = [pymapf.Agent(f"a{i}", start=t.start[::-1], goal=t.goal[::-1]) for i, t in enumerate(tasks)]
        problem = pymapf.MAPFProblem(pymapf.GridMap(grid.blocked.astype(int).tolist()), agents)
        t0 = time.perf_counter()
        found = pymapf.solve(problem, self.algorithm)
        wall = time.perf_counter() - t0
        if found is None:
            raise UserError(f"pymapf {self.algorithm}: no solution for {len(tasks)} agents ({wall:.1f} s)")
        raw = []
        for i in range(len(tasks)):
            cells = [(int(c), int(r)) for r, c in found.paths[f"a{i}"]]
            raw.append(
                ParsedPath(
                    cells=cells, times=list(range(len(cells))), where=[f"step {t}" for t in range(len(cells))]
                )
            )
        solution = check_solution(raw, grid, tasks, f"pymapf {self.algorithm}")
        plan = solution_plan(
            solution, scenario.grid, self.step_s or scenario.grid.cell / scenario.limits.v_max
        )
        plan.info["planner"] = f"pymapf:{self.algorithm}"
        plan.info["solver_wall_s"] = wall
        return plan
