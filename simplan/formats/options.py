"""Command-line options for grid maps, shared by `simplan run / plan / execute` (the CLI stays thin).

    simplan run MAP.map --scen FILE.scen --agents N [--cell C]
    simplan execute MAP.map --scen FILE.scen SOLUTION.txt [--step-seconds S]   (N from the solution)
A scenario argument of the one-token form MAP.map@SCEN.scen:N[:cell=C] works everywhere too (bench).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from simplan.errors import UserError
from simplan.limits import ROBOTS_MAX, short
from simplan.option_types import option_int, option_number

SOLUTION_SUFFIXES = (".txt", ".csv", ".yaml", ".yml", ".log", ".out", ".sol")


def add_map_args(p: argparse.ArgumentParser, solution: bool = False) -> None:
    g = p.add_argument_group("grid maps (MovingAI .map/.scen)")
    g.add_argument("--scen", default=None, help="MovingAI .scen file of the .map given as the scenario")
    g.add_argument(
        "--agents",
        type=option_int(1, ROBOTS_MAX),
        default=None,
        help="use the first N tasks of --scen (default: all"
        + (", or as many as the solution has paths)" if solution else ")"),
    )
    g.add_argument(
        "--cell",
        type=option_number,
        default=None,
        help="metres per grid cell (default: √2·(2·robot_radius + 0.1 m) rounded up to 5 cm = 1.0 m; "
        "at least 2·(robot_radius + 0.05 m) = 0.7 m)",
    )
    if solution:
        g.add_argument(
            "--step-seconds",
            type=option_number,
            default=None,
            help="grid solution: seconds per time step (default: cell / v_max)",
        )


def scenario_from_args(args, agents: int | None = None):
    """The scenario named on the command line: a builtin, a YAML file, a map spec, or MAP.map --scen."""
    from simplan.loaders import load_scenario

    spec = str(args.scenario)
    if args.scen is None:
        if spec.lower().endswith(".map"):
            raise UserError(f"{short(spec)}: a grid map needs its tasks: add --scen FILE.scen [--agents N]")
        if args.agents is not None or args.cell is not None:
            raise UserError("--agents and --cell go with a MAP.map scenario and --scen FILE.scen")
        return load_scenario(spec)
    if not spec.lower().endswith(".map"):
        raise UserError(f"--scen goes with a MovingAI .map scenario, got {short(spec)}")
    from simplan.formats.gridworld import load_map_scenario

    return load_map_scenario(
        spec, args.scen, args.agents if args.agents is not None else agents, cell=args.cell
    )


def is_solution_file(path: str) -> bool:
    return Path(path).suffix.lower() in SOLUTION_SUFFIXES


def scenario_and_solution_plan(args):
    """For `simplan execute SCENARIO SOLUTION`: the scenario and the grid solution as a Plan."""
    from simplan.formats.gridworld import grid_problem_of
    from simplan.formats.solution import check_solution, read_solution_paths, solution_plan

    raw = read_solution_paths(args.plan)
    if len(raw) > ROBOTS_MAX and args.agents is None:  # said of the file, not of an --agents never given
        raise UserError(f"{short(args.plan)}: {len(raw)} agents' paths, at most {ROBOTS_MAX} robots in one scenario")
    scenario = scenario_from_args(args, agents=len(raw))
    grid, tasks = grid_problem_of(scenario)
    solution = check_solution(raw, grid, tasks, str(args.plan))
    step_s = (
        args.step_seconds if args.step_seconds is not None else scenario.grid.cell / scenario.limits.v_max
    )
    return scenario, solution_plan(solution, scenario.grid, step_s)
