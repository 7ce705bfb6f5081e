"""MovingAI maps and scenarios, exact box merging, the axis convention, and grid solutions (no physics)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from simplan.cli import main
from simplan.errors import UserError
from simplan.formats.gridworld import (
    blocked_cells_of,
    blocked_rectangles,
    default_cell_size,
    grid_problem_of,
    load_map_problem,
    load_map_scenario,
    map_scenario_to_files,
)
from simplan.formats.movingai import GridMap, read_map, read_scen
from simplan.formats.solution import (
    check_solution,
    format_solution,
    grid_conflicts,
    read_solution_paths,
    solution_plan,
)
from simplan.loaders import load_scenario
from simplan.scenario import Scenario

DATA = Path(__file__).parent / "data" / "movingai"
MAPS = ["room-32-32-4", "warehouse-10-20-10-2-1", "random-32-32-10", "empty-16-16"]


def _write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def _cover(rects, shape) -> np.ndarray:
    """How many rectangles cover each cell."""
    count = np.zeros(shape, int)
    for r, c, nr, nc in rects:
        count[r : r + nr, c : c + nc] += 1
    return count


@settings(max_examples=150, deadline=None)
@given(arrays(bool, st.tuples(st.integers(1, 14), st.integers(1, 14))))
def test_rectangles_cover_exactly_the_blocked_cells(blocked):
    rects = blocked_rectangles(blocked)
    count = _cover(rects, blocked.shape)
    assert np.array_equal(count > 0, blocked)  # union == blocked cells
    assert count.max(initial=0) <= 1  # disjoint, so no cell is counted twice
    assert all(nr >= 1 and nc >= 1 for _, _, nr, nc in rects)


@pytest.mark.parametrize("name", MAPS + ["Berlin_1_256"])
def test_real_maps_merge_exactly_and_round_trip_through_the_scenario(name):
    grid = read_map(DATA / f"{name}.map")
    rects = blocked_rectangles(grid.blocked)
    count = _cover(rects, grid.blocked.shape)
    assert np.array_equal(count > 0, grid.blocked) and count.max(initial=0) <= 1
    # The scenario's boxes (cells + the border ring) rasterise back to exactly the map's blocked cells.
    first = read_scen(next(DATA.glob(f"{name}-random-1.scen")), grid, limit=2) if name != "Berlin_1_256" else None
    if first:
        s = load_map_scenario(DATA / f"{name}.map", DATA / f"{name}-random-1.scen", 2)
        assert np.array_equal(blocked_cells_of(s), grid.blocked)


def test_real_map_sizes_and_box_counts():
    sizes = {m: read_map(DATA / f"{m}.map").blocked.shape for m in MAPS}
    assert sizes == {
        "room-32-32-4": (32, 32),
        "warehouse-10-20-10-2-1": (63, 161),
        "random-32-32-10": (32, 32),
        "empty-16-16": (16, 16),
    }
    room = load_map_scenario(DATA / "room-32-32-4.map", DATA / "room-32-32-4-random-1.scen", 4)
    ware = load_map_scenario(DATA / "warehouse-10-20-10-2-1.map", DATA / "warehouse-10-20-10-2-1-random-1.scen", 4)
    empty = load_map_scenario(DATA / "empty-16-16.map", DATA / "empty-16-16-random-1.scen", 4)
    assert len(room.obstacles) <= 200
    # 200 separate shelves need 200 boxes; the border ring (merged with the map's own T border) 4 more
    assert len(ware.obstacles) == 204
    assert len(empty.obstacles) == 4  # only the border walls


def test_axis_convention_on_an_asymmetric_map(tmp_path):
    # 3 columns × 2 rows; only the top-right cell (x=2, y=0) is blocked.
    m = _write(tmp_path, "asym.map", "type octile\nheight 2\nwidth 3\nmap\n..@\n...\n")
    sc = _write(tmp_path, "asym.scen", "version 1\n0\tasym.map\t3\t2\t0\t0\t2\t1\t3\n")
    s = load_map_scenario(m, sc, cell=2.0)
    # x = column (east), y = row from the top; world y points north: row 0 has the LARGER y.
    assert s.starts[0].tolist() == [1.0, 3.0]  # cell (0, 0): top-left
    assert s.goals[0].tolist() == [5.0, 1.0]  # cell (2, 1): bottom-right
    f = s.obstacle_field
    assert f.sdf(np.array([5.0, 3.0])) < 0  # the blocked cell (2, 0) is top-right in metres too
    assert f.sdf(np.array([5.0, 1.0])) == pytest.approx(1.0)  # below it, free, 1 m to its edge
    assert f.sdf(np.array([1.0, 1.0])) == pytest.approx(1.0)  # free, the border wall 1 m away
    assert f.sdf(np.array([-0.5, 1.0])) < 0  # west border wall
    assert f.sdf(np.array([3.0, 4.5])) < 0  # north border wall
    assert s.grid.cells(s.goals).tolist() == [[2, 1]]


def test_real_scen_task_lands_on_its_cell_centre():
    s = load_scenario(f"{DATA}/room-32-32-4.map@{DATA}/room-32-32-4-random-1.scen:3")
    # first task of room-32-32-4-random-1.scen: start (21, 14), goal (9, 0)
    assert s.starts[0].tolist() == [21.5, 32 - 14 - 0.5]
    assert s.goals[0].tolist() == [9.5, 32 - 0 - 0.5]
    assert s.n_robots == 3 and s.name == "room-32-32-4@room-32-32-4-random-1:3"
    g = s.to_dict()["grid"]
    assert g["cell_m"] == 1.0 and g["map"] == "room-32-32-4.map" and g["agents"] == 3


def test_cell_size_default_is_recorded_and_checked():
    assert default_cell_size(0.3) == pytest.approx(1.0)
    assert default_cell_size(0.5) == pytest.approx(1.6)  # √2·1.1 = 1.556 → 1.60
    s = load_scenario(f"{DATA}/empty-16-16.map@{DATA}/empty-16-16-random-1.scen:2:cell=1.5")
    assert s.grid.cell == 1.5 and s.to_dict()["grid"]["cell_m"] == 1.5
    with pytest.raises(UserError, match="the smallest that works is 0.7 m"):
        load_map_scenario(DATA / "empty-16-16.map", DATA / "empty-16-16-random-1.scen", 2, cell=0.6)


def test_saved_grid_scenario_reloads_with_its_frame(tmp_path):
    s = load_map_scenario(DATA / "random-32-32-10.map", DATA / "random-32-32-10-random-1.scen", 3)
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(s.to_dict(), sort_keys=False))
    back = load_scenario(tmp_path / "s.yaml")
    assert back.grid == s.grid
    assert np.array_equal(blocked_cells_of(back), read_map(DATA / "random-32-32-10.map").blocked)


def test_scenario_written_back_as_movingai_files(tmp_path):
    grid, tasks, s = load_map_problem(DATA / "room-32-32-4.map", DATA / "room-32-32-4-random-1.scen", 5)
    map_text, scen_text = map_scenario_to_files(s)
    m = _write(tmp_path, "room-32-32-4.map", map_text)
    sc = _write(tmp_path, "out.scen", scen_text)
    again = read_map(m)
    assert np.array_equal(again.blocked, grid.blocked)
    assert [(t.start, t.goal) for t in read_scen(sc, again)] == [(t.start, t.goal) for t in tasks]


# ---------------------------------------------------------------- bad files: exit 2, one line, line:column

GOOD_MAP = "type octile\nheight 2\nwidth 3\nmap\n..@\n...\n"


@pytest.mark.parametrize(
    "map_text, scen_text, agents, message",
    [
        ("type octile\nheight 2\nwidht 3\nmap\n..@\n...\n", None, 1, "m.map:3:1: expected 'width N'"),
        ("type octile\nheight 2\nwidth 3\nmap\n..@\n....\n", None, 1, "m.map:6:4: row has 4 cells, width is 3"),
        ("type octile\nheight 2\nwidth 3\nmap\n..@\n.x.\n", None, 1, "m.map:6:2: unknown map character 'x'"),
        ("type octile\nheight 3\nwidth 3\nmap\n..@\n...\n", None, 1, "height 3 but only 2 map rows"),
        ("type octile\nheight 99999\nwidth 3\nmap\n", None, 1, "height 99999 is outside 1..4096"),
        (GOOD_MAP, "version 1\n0\tother.map\t3\t2\t0\t0\t1\t1\t1\n", 1, "s.scen:2:3: task names map 'other.map'"),
        (GOOD_MAP, "version 1\n0\tm.map\t3\t2\t0\t0\t2\t0\t1\n", 1, "s.scen:2:17: goal (2,0) is a blocked cell"),
        (GOOD_MAP, "version 1\n0\tm.map\t3\t2\t5\t0\t1\t1\t1\n", 1, "s.scen:2:13: start (5,0) is off the 3 × 2 map"),
        (GOOD_MAP, "version 1\n0\tm.map\t4\t2\t0\t0\t1\t1\t1\n", 1, "task says the map is 4 × 2"),
        (GOOD_MAP, "version 1\n0\tm.map\t3\t2\t0\t0\t1\t1\t1\n", 2, "--agents 2: s.scen has only 1 tasks"),
        (GOOD_MAP, "version 2\n", 1, "s.scen:1:1: expected 'version 1'"),
    ],
)
def test_bad_map_and_scen_files_exit_2_with_one_line(tmp_path, capsys, map_text, scen_text, agents, message):
    m = _write(tmp_path, "m.map", map_text)
    sc = _write(tmp_path, "s.scen", scen_text or "version 1\n0\tm.map\t3\t2\t0\t0\t1\t1\t1\n")
    code = main(["plan", str(m), "--scen", str(sc), "--agents", str(agents), "--planner", "straight",
                 "-o", str(tmp_path / "p.npz")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and err.count("\n") == 1, err


def test_map_needs_its_scen(tmp_path, capsys):
    assert main(["plan", str(DATA / "empty-16-16.map"), "-o", str(tmp_path / "p.npz")]) == 2
    assert "add --scen" in capsys.readouterr().err


# ---------------------------------------------------------------- grid solutions

CORRIDOR = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"
CORRIDOR_SCEN = "version 1\n0\tc.map\t4\t3\t0\t0\t3\t0\t3\n0\tc.map\t4\t3\t0\t2\t2\t2\t2\n"
GOOD_PATHS = [[(0, 0), (1, 0), (2, 0), (3, 0)], [(0, 2), (1, 2), (2, 2)]]  # agent 1 shorter: then waits


def _problem(tmp_path):
    return load_map_problem(_write(tmp_path, "c.map", CORRIDOR), _write(tmp_path, "c.scen", CORRIDOR_SCEN))


def _as_text(paths):
    return "".join(f"Agent {i}:" + "".join(f"({x},{y})->" for x, y in p) + "\n" for i, p in enumerate(paths))


def _as_csv(paths):
    return "agent,x,y,t\n" + "".join(
        f"{i}," + ",".join(f"{x},{y},{t}" for t, (x, y) in enumerate(p)) + "\n" for i, p in enumerate(paths)
    )


def _as_yaml(paths):
    lines = ["schedule:"]
    for i, p in enumerate(paths):
        lines.append(f"  agent{i}:")
        lines += [f"    - {{x: {x}, y: {y}, t: {t}}}" for t, (x, y) in enumerate(p)]
    return "\n".join(lines) + "\n"


def _as_lacam(paths):
    steps = max(len(p) for p in paths)
    full = [p + [p[-1]] * (steps - len(p)) for p in paths]
    rows = [f"{t}:" + "".join(f"({p[t][0]},{p[t][1]})," for p in full) for t in range(steps)]
    return "agents=2\nmap_file=c.map\nsolution=\n" + "\n".join(rows) + "\n"


@pytest.mark.parametrize(
    "name, make", [("s.txt", _as_text), ("s.csv", _as_csv), ("s.yaml", _as_yaml), ("lacam.txt", _as_lacam)]
)
def test_every_solution_format_reads_to_the_same_plan(tmp_path, name, make):
    grid, tasks, s = _problem(tmp_path)
    sol = check_solution(read_solution_paths(_write(tmp_path, name, make(GOOD_PATHS))), grid, tasks, name)
    assert sol.makespan == 3
    cells = sol.padded_cells()
    assert cells[1].tolist() == [[0, 2], [1, 2], [2, 2], [2, 2]]  # held at its last cell
    plan = solution_plan(sol, s.grid, step_s=0.5)
    assert plan.dt == 0.5 and plan.positions.shape == (2, 4, 2)
    assert np.allclose(plan.positions[:, 0], s.starts)
    info = plan.info["grid_solution"]
    assert info["makespan_steps"] == 3 and info["sum_of_costs_steps"] == 5
    if name != "lacam.txt":  # LaCAM's log has every agent at every step, nobody is padded
        assert info["padded_agents"] == [1]
    assert info["conflicts"]["vertex"] == 0 and info["conflicts"]["swap"] == 0


def test_plan_written_back_as_a_grid_solution(tmp_path):
    grid, tasks, s = _problem(tmp_path)
    sol = check_solution(read_solution_paths(_write(tmp_path, "a.txt", _as_text(GOOD_PATHS))), grid, tasks, "a")
    text = format_solution(solution_plan(sol, s.grid, 1.0), s.grid)
    again = check_solution(read_solution_paths(_write(tmp_path, "b.txt", text)), grid, tasks, "b")
    assert np.array_equal(again.padded_cells(), sol.padded_cells())


def test_conflicts_are_counted():
    cells = np.array([[[0, 0], [1, 0], [2, 0]], [[2, 0], [1, 0], [0, 0]], [[5, 5], [5, 5], [5, 5]]])
    c = grid_conflicts(cells)
    assert c["vertex"] == 1 and c["first_vertex"][0] == {"agents": [0, 1], "step": 1, "cell": [1, 0]}
    swap = np.array([[[0, 0], [1, 0]], [[1, 0], [0, 0]]])
    assert grid_conflicts(swap)["swap"] == 1


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("j.txt", "Agent 0:(0,0)->(2,0)->(3,0)\nAgent 1:(0,2)->(1,2)->(2,2)\n",
         "agent 0 (line 1, column 16): moves from (0, 0) to (2, 0) at step 1; a grid step goes to one of the 4"),
        ("d.txt", "Agent 0:(0,0)->(1,0)->(2,0)->(3,0)\nAgent 1:(0,2)->(1,1)\n",
         "agent 1 (line 2, column 16): (1,1) at step 1 is a blocked cell"),
        ("s.txt", "Agent 0:(1,0)->(2,0)->(3,0)\nAgent 1:(0,2)->(1,2)->(2,2)\n",
         "agent 0 (line 1, column 9): starts at (1, 0), its task's start is (0, 0)"),
        ("e.txt", "Agent 0:(0,0)->(1,0)\nAgent 1:(0,2)->(1,2)->(2,2)\n",
         "agent 0 (line 1, column 16): ends at (1, 0), its task's goal is (3, 0)"),
        ("n.txt", "Agent 0:(0,0)->(1,0)->(2,0)->(3,0)\n", "1 agent paths for 2 tasks"),
        ("g.txt", "Agent 0:(0,0)->(1,0)->(2,0)->(3,0)\nAgent 1:(0,2)->(1,2)=>(2,2)\n",
         "g.txt:2:21: expected '->' or end of line"),
        ("t.csv", "0,0,0,0,1,0,1,3,0,1\n1,0,2,0,3,2,3\n", "agent 0 (line 1, field 8): time 1 does not increase"),
        ("o.yaml", "- [[0, 0, 0], [-1, 0, 1]]\n- [[0, 2, 0]]\n", "agent 0 (agent 0 point 1): (-1,0) at step 1 is off the map"),
    ],
)  # fmt: skip
def test_bad_solutions_exit_2_naming_line_and_column(tmp_path, capsys, name, text, message):
    _problem(tmp_path)
    code = main(["execute", str(tmp_path / "c.map"), "--scen", str(tmp_path / "c.scen"), "--agents", "2",
                 str(_write(tmp_path, name, text)), "--out", str(tmp_path / "out")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()


def test_csv_time_gaps_are_waits(tmp_path):
    grid, tasks, _ = _problem(tmp_path)
    csv = "0,0,0,0,1,0,3,2,0,4,3,0,5\n1,0,2,0,1,2,1,2,2,2\n"
    sol = check_solution(read_solution_paths(_write(tmp_path, "w.csv", csv)), grid, tasks, "w.csv")
    assert sol.paths[0].tolist() == [[0, 0], [0, 0], [0, 0], [1, 0], [2, 0], [3, 0]]


def test_grid_problem_recovered_from_the_scenario(tmp_path):
    grid, tasks, s = _problem(tmp_path)
    g2, t2 = grid_problem_of(s)
    assert np.array_equal(g2.blocked, grid.blocked) and [(t.start, t.goal) for t in t2] == [
        (t.start, t.goal) for t in tasks
    ]
    with pytest.raises(UserError, match="not a grid map scenario"):
        grid_problem_of(Scenario("x", np.zeros((1, 2)), np.ones((1, 2))))
    assert isinstance(grid, GridMap)
