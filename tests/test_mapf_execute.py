"""Grid solutions validated in MuJoCo: a colliding one is caught, correct ones pass, departure is reported."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from simplan.cli import main
from simplan.formats.gridworld import load_map_problem
from simplan.formats.solution import check_solution, format_solution, grid_conflicts
from simplan.registry import make_planner

DATA = Path(__file__).parent / "data" / "movingai"

LINE = "type octile\nheight 1\nwidth 5\nmap\n.....\n"
LINE_SCEN = "version 1\n0\tline.map\t5\t1\t0\t0\t4\t0\t4\n0\tline.map\t5\t1\t4\t0\t0\t0\t4\n"


def _write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _report(out: Path) -> dict:
    return json.loads((out / "report.json").read_text())


def test_hand_made_colliding_solution_is_caught(tmp_path):
    m, s = _write(tmp_path, "line.map", LINE), _write(tmp_path, "line.scen", LINE_SCEN)
    # Both agents drive straight through each other in a one-cell-wide corridor: a vertex conflict
    # at step 2 in cell (2, 0). Each path alone is legal, so only the agents' interaction is wrong.
    sol = _write(
        tmp_path, "head-on.txt", "Agent 0:(0,0)->(1,0)->(2,0)->(3,0)->(4,0)\nAgent 1:(4,0)->(3,0)->(2,0)->(1,0)->(0,0)\n"
    )
    out = tmp_path / "out"
    assert main(["execute", str(m), "--scen", str(s), str(sol), "--out", str(out)]) == 1
    rep = _report(out)
    assert rep["success"] is False
    assert rep["execution"]["robot_robot_contacts"] >= 1
    conflicts = rep["plan"]["planner_info"]["grid_solution"]["conflicts"]
    assert conflicts["vertex"] == 1 and conflicts["first_vertex"][0]["cell"] == [2, 0]


def test_hand_made_correct_solution_passes_with_a_departure_report(tmp_path):
    corridor = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"
    scen = "version 1\n0\tc.map\t4\t3\t0\t0\t3\t2\t5\n0\tc.map\t4\t3\t3\t2\t0\t0\t5\n"
    m, s = _write(tmp_path, "c.map", corridor), _write(tmp_path, "c.scen", scen)
    # Two agents trade corners of a ring, one each way round: no cell shared at any step.
    sol = _write(
        tmp_path,
        "ring.txt",
        "Agent 0:(0,0)->(1,0)->(2,0)->(3,0)->(3,1)->(3,2)\nAgent 1:(3,2)->(2,2)->(1,2)->(0,2)->(0,1)->(0,0)\n",
    )
    out = tmp_path / "out"
    args = ["execute", str(m), "--scen", str(s), str(sol), "--step-seconds", "1.5", "--out", str(out)]
    assert main(args + ["--timing", "team"]) == 0  # the one-clock behaviour the lag checks below describe
    rep = _report(out)
    ex = rep["execution"]
    assert rep["success"] and ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0
    dep = ex["grid_departure"]
    assert dep["step_seconds"] == 1.5 and dep["grid_makespan_s"] == 7.5
    assert [a["moves"] for a in dep["agents"]] == [5, 5]
    assert dep["agents_never_reaching_a_cell"] == []
    # Robots with limits are late on a grid schedule that turns instantly; one team clock keeps them
    # on each other's timing, so the lag difference stays small while the lag itself grows.
    assert dep["max_lag_s"] > 0.5
    assert dep["max_lag_difference_s"] < 0.25
    assert rep["scenario_spec"]["grid"]["cell_m"] == 1.0


def test_prioritized_solution_on_a_real_map_executes(tmp_path):
    grid, tasks, scenario = load_map_problem(DATA / "room-32-32-4.map", DATA / "room-32-32-4-random-1.scen", 4)
    plan = make_planner("grid-prioritized").plan(scenario)
    cells = plan.arrays["grid_cells"]
    assert grid_conflicts(cells)["vertex"] == 0 and grid_conflicts(cells)["swap"] == 0
    text = format_solution(plan, scenario.grid)
    sol_path = _write(tmp_path, "room4.txt", text)
    from simplan.formats.solution import read_solution_paths

    check_solution(read_solution_paths(sol_path), grid, tasks, "room4.txt")  # a valid solution file
    out = tmp_path / "out"
    spec = f"{DATA}/room-32-32-4.map@{DATA}/room-32-32-4-random-1.scen:4"
    assert main(["execute", spec, str(sol_path), "--out", str(out)]) == 0
    ex = _report(out)["execution"]
    assert all(ex["reached"]) and ex["robot_robot_contacts"] == 0 and ex["robot_obstacle_contacts"] == 0
    assert len(ex["grid_departure"]["agents"]) == 4
    assert np.isfinite(ex["grid_departure"]["max_lag_s"])
