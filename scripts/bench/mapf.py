"""MAPF formats benchmark: map import speed and box counts, and a 50-agent grid solution validated in
physics (issue #16 targets: 256 × 256 import ≤ 1 s, ≤ 200 boxes for room and warehouse maps, a
50-agent solution file validated in ≤ 1 min on 2 cores).

    PYTHONPATH=$PWD python scripts/bench/mapf.py --out docs/mapf/bench.json
    PYTHONPATH=$PWD python scripts/bench/mapf.py --table runs/bench-mapf,runs/bench-mapf-16,runs/bench-mapf-pymapf --out docs/mapf/bench

The table's cells come from three `simplan bench` runs on the shipped maps (M=tests/data/movingai; S4 and
S16 are the four maps' `$M/NAME.map@$M/NAME-random-1.scen:4` and `:16` specs, comma-separated):
    simplan bench --scenarios "$S4" --seeds 0 --timeout 300 --out runs/bench-mapf \
        --planners "grid-prioritized;prioritized-astar;orca-bias;orca;astar;straight;cost-only;diffusion:preset=fast"
    simplan bench --scenarios "$S16" --seeds 0 --timeout 300 --out runs/bench-mapf-16 \
        --planners "grid-prioritized;prioritized-astar;orca-bias;orca;straight"
    simplan bench --scenarios "$S4,$S16" --planners pymapf --seeds 0 --timeout 300 --out runs/bench-mapf-pymapf

Wall and CPU (process) seconds are both recorded: the machine may be shared, and CPU time is what the
run itself cost. The 50-agent solutions come from the grid-prioritized planner (space-time A*, index
order), written as `Agent i:(x,y)->…` text and read back through `simplan execute` like a solver's file.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

from stopwatch import timed  # this folder's helper

from simplan.machine import machine_line
from simplan.startup import start

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "movingai"
MAPS = ["room-32-32-4", "warehouse-10-20-10-2-1", "random-32-32-10", "empty-16-16", "Berlin_1_256"]


def import_map(name: str):
    """read the .map, merge its cells into boxes, build the Scenario (2 tasks: the first and last free
    cells, so every map, with or without a shipped .scen, is imported the same way)."""
    import numpy as np

    from simplan.formats.gridworld import grid_scenario
    from simplan.formats.movingai import Task, read_map

    grid = read_map(DATA / f"{name}.map")
    free = np.argwhere(~grid.blocked)
    (r0, c0), (r1, c1) = free[0], free[-1]
    tasks = [Task((int(c0), int(r0)), (int(c1), int(r1))), Task((int(c1), int(r1)), (int(c0), int(r0)))]
    return grid, grid_scenario(grid, tasks)


def bench_imports(repeats: int) -> list[dict]:
    rows = []
    for name in MAPS:
        (grid, scenario), wall, cpu = timed(lambda name=name: import_map(name), repeats)
        rows.append({
            "map": name, "width": grid.width, "height": grid.height, "blocked_cells": int(grid.blocked.sum()),
            "boxes": len(scenario.obstacles), "import_wall_s": wall, "import_cpu_s": cpu,
        })  # fmt: skip
        print(f"{name:24s} {grid.width}×{grid.height}: {rows[-1]['boxes']} boxes, {wall * 1000:.0f} ms")
    return rows


def bench_solution(name: str, agents: int) -> dict:
    """Plan a grid solution, write it as a solver would, validate it with `simplan execute`."""
    from simplan.cli import main
    from simplan.formats.gridworld import load_map_scenario
    from simplan.formats.solution import format_solution
    from simplan.registry import make_planner

    scen = DATA / f"{name}-random-1.scen"
    scenario = load_map_scenario(DATA / f"{name}.map", scen, agents)
    t = time.perf_counter()
    plan = make_planner("grid-prioritized").plan(scenario)
    plan_s = time.perf_counter() - t
    with tempfile.TemporaryDirectory() as tmp:
        sol = Path(tmp) / f"{name}-{agents}.txt"
        sol.write_text(format_solution(plan, scenario.grid))
        out = Path(tmp) / "out"
        argv = ["execute", str(DATA / f"{name}.map"), "--scen", str(scen), str(sol), "--out", str(out)]
        code, wall, cpu = timed(lambda: main(argv), 1)
        rep = json.loads((out / "report.json").read_text())
    ex, dep = rep["execution"], rep["execution"]["grid_departure"]
    row = {
        "map": name, "agents": agents, "exit": code, "success": rep["success"],
        "validate_wall_s": wall, "validate_cpu_s": cpu, "grid_plan_wall_s": plan_s,
        "makespan_steps": rep["plan"]["planner_info"]["grid_solution"]["makespan_steps"],
        "grid_makespan_s": dep["grid_makespan_s"], "executed_s": ex["sim_seconds"],
        "stretch": rep["timing"]["stretch"], "contacts": ex["robot_robot_contacts"] + ex["robot_obstacle_contacts"],
        "reached": sum(ex["reached"]), "executed_min_distance_m": ex["min_robot_distance_m"],
        "max_lag_s": dep.get("max_lag_s"), "max_lag_difference_s": dep.get("max_lag_difference_s"),
    }  # fmt: skip
    print(f"{name} × {agents}: exit {code}, validated in {wall:.1f} s wall / {cpu:.1f} s CPU, {row}")
    return row


def write_table(bench_dirs: list[Path], out_dir: Path) -> None:
    """results.md/csv from every finished `simplan bench` cell in bench_dirs (map paths shortened)."""
    from simplan.bench import load_cell, row_from_report, write_tables

    rows = []
    for path in sorted(p for d in bench_dirs for p in (d / "cells").glob("*.json")):
        rep = load_cell(path)
        if rep is not None:
            rep["scenario"] = rep["scenario"].replace(str(DATA.relative_to(ROOT)) + "/", "")
            rows.append(row_from_report(rep))
    rows.sort(key=lambda r: (r["scenario"].split(":")[0], int(r["scenario"].rsplit(":", 1)[1]), r["planner"]))
    out_dir.mkdir(parents=True, exist_ok=True)
    write_tables(rows, out_dir, title="simplan bench on MovingAI maps (first tasks of each random-1.scen)")
    print((out_dir / "results.md").read_text())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="write the measurements as JSON here")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--agents", type=int, default=50)
    ap.add_argument("--maps", default="room-32-32-4,random-32-32-10", help="maps for the solution check")
    ap.add_argument("--table", default=None, help="`simplan bench --out` folders (comma-separated): their table → --out")
    args = ap.parse_args()
    start()
    if args.table:
        write_table([Path(p) for p in args.table.split(",")], Path(args.out or "docs/mapf/bench"))
        return 0
    print(machine_line())
    result = {
        "machine": machine_line() + " (may be shared with other work: compare CPU seconds)",
        "imports": bench_imports(args.repeats),
        "solutions": [bench_solution(m, args.agents) for m in args.maps.split(",") if m],
    }
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
