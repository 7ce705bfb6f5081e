"""A new user's own inputs (QA pass of 2026-12-24, docs/qa.md): each case here failed before its fix —
a traceback, a run that never ended, or a bench that silently reported one scenario's results twice."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import simplan
from simplan.cli import main

LONG = "x" * 300  # one file name longer than any file system allows (255 bytes)


def _error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("simplan: error: "), err
    return err[0]


def _swap2(folder: Path, name: str = "s.yaml", head_on: bool = False) -> Path:
    goal_y = 0 if head_on else 2
    spec = {"robots": [{"start": [-3, 0], "goal": [3, 0]}, {"start": [3, goal_y], "goal": [-3, goal_y]}]}
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(spec))
    return path


def _grid_files(folder: Path, rows: list[str], tasks: list[tuple[int, int, int, int]], name: str = "m"):
    h, w = len(rows), len(rows[0])
    (folder / f"{name}.map").write_text(f"type octile\nheight {h}\nwidth {w}\nmap\n" + "\n".join(rows) + "\n")
    lines = ["version 1"] + [f"0\t{name}.map\t{w}\t{h}\t{sx}\t{sy}\t{gx}\t{gy}\t0" for sx, sy, gx, gy in tasks]
    (folder / f"{name}.scen").write_text("\n".join(lines) + "\n")
    return folder / f"{name}.map", folder / f"{name}.scen"


@pytest.mark.parametrize(
    "argv",
    [
        ["run", f"{LONG}.yaml", "--planner", "straight"],
        ["run", LONG, "--planner", "straight"],
        ["run", f"{LONG}.map@a.scen:2"],
        ["execute", "swap-2", f"{LONG}.npz"],
        ["execute", "swap-2", f"{LONG}.txt"],
        ["plan", "swap-2", "--planner", "straight", "-o", f"{LONG}.npz"],
        ["run", "swap-2", "--planner", "straight", "--out", LONG],
        ["run", "swap-2", "--planner", "straight", "--out", f"o/{LONG}/x"],
        ["run", "swap-2", "--planner", "straight", "--video", f"{LONG}.mp4"],
        ["run", "swap-2", "--planner", "straight", "--plot", f"{LONG}.png"],
        ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--out", LONG],
    ],
)
def test_a_file_name_too_long_for_the_file_system_is_one_line(tmp_path, monkeypatch, capsys, argv):
    """Each used to end in `OSError: [Errno 36] File name too long` (exit 1), --video and --plot only
    after the whole run; now exit 2 before any work, and nothing is written."""
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert "at most 255" in _error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_the_python_api_raises_user_error_for_a_too_long_name():
    with pytest.raises(simplan.UserError, match="at most 255"):
        simplan.load_scenario(f"{LONG}.yaml")


def test_a_cell_larger_than_a_plan_step_is_refused_before_planning(tmp_path, capsys):
    """`--cell 1e6` on empty-16-16 used to plan for over 10 minutes (ORCA prior over 16,000 km, 2.8 GB)."""
    m = Path(__file__).parent / "data" / "movingai"
    argv = ["run", str(m / "empty-16-16.map"), "--scen", str(m / "empty-16-16-random-1.scen"), "--agents", "2"]
    assert main([*argv, "--cell", "1e6", "--out", str(tmp_path / "o")]) == 2
    assert "--cell 1e+06: at most 50 m" in _error_line(capsys)


def test_a_goal_beyond_the_longest_execution_is_refused_before_planning(tmp_path, capsys):
    """200 cells of 20 m: 3980 m to go at 1 m/s is more than the 3600 s any execution may last."""
    map_path, scen = _grid_files(tmp_path, ["." * 200], [(0, 0, 199, 0)])
    argv = ["run", str(map_path), "--scen", str(scen), "--cell", "20", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "3980 m from its goal" in _error_line(capsys)


def test_a_map_of_too_many_boxes_is_refused_in_one_line(tmp_path, capsys):
    """A 330 × 330 checkerboard (109 kB) merges into 54,000 boxes: MuJoCo ran out of its arena at 87,000
    (ValueError traceback) and 51,000 took 23 s of CPU and 0.8 GB; the merge itself is cut short."""
    from simplan.formats.gridworld import blocked_rectangles

    n = 330
    rows = ["".join("@" if (r + c) % 2 and r > 1 else "." for c in range(n)) for r in range(n)]
    map_path, scen = _grid_files(tmp_path, rows, [(0, 0, 5, 0)])
    argv = ["run", str(map_path), "--scen", str(scen), "--planner", "straight", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "more than 50000 boxes" in _error_line(capsys)
    assert not (tmp_path / "o").exists()
    blocked = np.add.outer(np.arange(n), np.arange(n)) % 2 == 1
    assert len(blocked_rectangles(blocked, limit=100)) == 101


def test_a_plan_that_simplan_wrote_for_a_wide_map_executes(tmp_path, capsys):
    """A 600-cell-wide map at 1 m cells reaches 600 m: `plan -o p.npz` wrote a plan that `execute` then
    refused ('a waypoint lies 596 m from the origin; at most 500 m')."""
    map_path, scen = _grid_files(tmp_path, ["." * 600] * 3, [(590, 0, 595, 0), (590, 2, 595, 2)])
    grid = [str(map_path), "--scen", str(scen)]
    plan = tmp_path / "p.npz"
    assert main(["plan", *grid, "--planner", "grid-prioritized", "-o", str(plan)]) == 0
    assert main(["execute", *grid, str(plan), "--out", str(tmp_path / "run")]) == 0
    assert json.loads((tmp_path / "run" / "report.json").read_text())["success"] is True
    capsys.readouterr()
    far = tmp_path / "far.npz"  # still bounded: farther than the map reaches is refused
    np.savez(far, positions=np.load(plan)["positions"] + [700.0, 0.0], dt=1.0)
    assert main(["execute", *grid, str(far), "--out", str(tmp_path / "run2")]) == 2
    assert "at most" in _error_line(capsys)


def test_bench_refuses_two_scenarios_that_would_share_cell_files(tmp_path, capsys):
    """'d/s.yaml' and 'd_s.yaml' had the same cell file: the second overwrote the first, and the table
    showed one scenario's results on both rows (exit 0)."""
    a, b = _swap2(tmp_path / "d"), _swap2(tmp_path, "d_s.yaml", head_on=True)
    out = tmp_path / "bench"
    argv = ["bench", "--scenarios", f"{a},{b}", "--planners", "straight", "--seeds", "0", "--out", str(out)]
    assert main(argv) == 2
    assert "give the same cell file names" in _error_line(capsys)
    assert not out.exists()


def test_bench_of_a_scenario_under_a_long_path_keeps_its_cells(tmp_path):
    """A scenario 260 characters deep used to crash the bench after its first cell (ENAMETOOLONG)."""
    from simplan.bench import CELL_KEY_MAX

    deep = tmp_path.joinpath(*[f"folder_with_a_long_name_{i}" for i in range(10)])
    scenario = _swap2(deep)
    assert len(str(scenario)) > 260
    out = tmp_path / "bench"
    argv = ["bench", "--scenarios", str(scenario), "--planners", "straight", "--seeds", "0,1", "--workers", "1"]
    assert main([*argv, "--out", str(out)]) == 0
    cells = sorted((out / "cells").glob("*.json"))
    assert len(cells) == 2 and all(len(c.stem) <= CELL_KEY_MAX for c in cells)
    assert {json.loads(c.read_text())["seed"] for c in cells} == {0, 1}


def test_outputs_get_the_mode_of_the_users_umask(tmp_path):
    """Run folders were 0700 and staged files (plan -o, --video, --plot) 0600 — the private modes of
    mkdtemp/mkstemp — so a colleague could not read them; now what mkdir/open give at the umask."""
    import os
    import stat

    old = os.umask(0o022)
    try:
        out, plan, scene = tmp_path / "run", tmp_path / "p.npz", str(_swap2(tmp_path))
        assert main(["run", scene, "--planner", "straight", "--out", str(out), "--plot", str(tmp_path / "r.png")]) == 0
        assert main(["plan", scene, "--planner", "straight", "-o", str(plan)]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o755
    for f in (plan, tmp_path / "r.png", out / "report.json"):
        assert stat.S_IMODE(f.stat().st_mode) == 0o644, f


def test_the_default_animation_path_never_takes_the_scenario_name_as_a_path(tmp_path):
    """Run.animate() without a path wrote `<tmp>/<scenario name>.mp4`: a name '../…' left the temporary
    folder, and 'a/b' was refused (its folder does not exist)."""
    spec = {"name": f"../../{tmp_path.name}/escaped", "robots": [{"start": [-1, 0], "goal": [1, 0]}]}
    run = simplan.run(spec, "straight", progress=False)
    anim = run.animate(fps=2)
    assert anim.path.name.endswith("escaped.mp4") and anim.path.parent.name.startswith("simplan-")
    assert anim.path.is_file() and not (tmp_path / "escaped.mp4").exists()


@pytest.mark.parametrize(
    "variant, message",
    [
        ("diffusion:steps=abc", "option 'steps' must be a number"),  # ValueError traceback, exit 1
        ("diffusion:steps=5,steps=6", "option 'steps' given twice"),  # the last one won silently
        ("diffusion:pin_goal=maybe", "option 'pin_goal' must be true or false"),  # bool('maybe') ran
        ("diffusion:method=bogus", "option 'method' must be ddim or ddpm"),  # failed every cell, exit 0
        ("diffusion:device=bogus", "option 'device' must be a torch device"),  # RuntimeError traceback
        ("diffusion:cost=x", "option 'cost' must be a CostConfig"),  # failed every cell, exit 0
    ],
)
def test_bench_refuses_a_bad_diffusion_option_in_one_line(tmp_path, capsys, variant, message):
    argv = ["bench", "--scenarios", "swap-2", "--planners", variant, "--seeds", "0", "--out", str(tmp_path / "b")]
    assert main(argv) == 2
    assert message in _error_line(capsys)
    assert not (tmp_path / "b").exists()


def test_pin_goal_no_means_no():
    """`diffusion:pin_goal=no` (or false, 0, off) was bool('no') = True: the opposite of what was asked."""
    from simplan.registry import make_planner

    assert [make_planner("diffusion", pin_goal=v).config.pin_goal for v in ("no", "false", "0", "off", False)] == [False] * 5
    assert make_planner("diffusion", pin_goal="yes", preset="paper").config.pin_goal is True
    assert make_planner("orca", roadmap="off").roadmap is False


@pytest.mark.parametrize(
    "text, message",
    [
        ("[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),  # RecursionError traceback, exit 1
        ("- &p [[8, 13, 0], [7, 13, 1]]\n- *p\n", "aliases"),  # aliases multiplied paths (5 GB, 30 s)
        ("schedule:\n  agent0: [[8, 13, 0]]\n  agent0: [[2, 15, 0]]\n", "duplicate key"),  # kept the last
    ],
)
def test_a_yaml_grid_solution_is_read_like_a_scenario_file(tmp_path, capsys, text, message):
    """Solution YAML was read with plain yaml.safe_load: a 2.4 MB file of 200 references to one
    150,000-point path took 30 s and 5.2 GB before the 5 M-cell check refused it."""
    m = Path(__file__).parent / "data" / "movingai"
    solution = tmp_path / "s.yaml"
    solution.write_text(text)
    argv = ["execute", str(m / "empty-16-16.map"), "--scen", str(m / "empty-16-16-random-1.scen"), str(solution)]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    assert message in _error_line(capsys)


@pytest.mark.parametrize("name", ["<x>\nsecond line", "y" * 5000])
def test_a_bad_scenario_name_in_python_gives_a_one_line_bounded_error(name):
    """The name prefixed every message raw: a newline split UserError over two lines, and a 5000-character
    name made a 5000-character message (docs/api.md: the same one-line message as the CLI's)."""
    for make in (lambda: simplan.make_scenario([[0, 0]], [[1, 1]], name=name),
                 lambda: simplan.load_scenario({"name": name, "robots": [{"start": [0, 0], "goal": [1, 1]}]})):  # fmt: skip
        with pytest.raises(simplan.UserError) as e:
            make()
        assert "\n" not in str(e.value) and len(str(e.value)) <= 500


def test_an_unknown_timing_is_refused_before_planning(tmp_path):
    """simplan.run(..., timing='bogus') planned (and printed the plan's verdict) before refusing it."""
    class Planner:
        called = False

        def plan(self, scenario, seed=0):
            Planner.called = True
            raise AssertionError("planned before the timing was checked")

    with pytest.raises(simplan.UserError, match="unknown timing 'bogus'"):
        simplan.run("swap-2", Planner(), timing="bogus", progress=False)
    assert not Planner.called
    with pytest.raises(simplan.UserError, match="unknown timing"):
        simplan.execute("swap-2", simplan.make_plan("swap-2", "straight"), timing=None, progress=False)


@pytest.fixture(scope="module")
def parallel_run():
    scenario = simplan.make_scenario([[-3, 0], [-3, 2]], [[3, 0], [3, 2]], name="parallel")
    return simplan.run(scenario, "straight", progress=False)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda run, d: run.plot(d / "a.png", dpi=100_000), "plot dpi 100000: use 10 to 600"),  # std::bad_alloc
        (lambda run, d: run.plot(d / "a.png", dpi=0), "plot dpi 0"),  # ValueError
        (lambda run, d: run.plot(d / "a.png", dpi=float("nan")), "plot dpi nan"),  # ValueError
        (lambda run, d: run.animate(d / "a.gif", size_px=100_000), "use 64 to 1920"),  # std::bad_alloc
        (lambda run, d: run.animate(d / "a.gif", size_px=float("nan")), "use 64 to 1920"),  # ValueError
        (lambda run, d: run.animate(d / "a.avi"), "use a .mp4 or .gif"),  # named '.a.tmp-….avi', the temp file
        (lambda run, d: run.save(d / "out", if_taken="overwrite"), "if_taken must be"),  # ran as 'refuse'
    ],
)
def test_run_outputs_refuse_bad_arguments_in_one_line(parallel_run, tmp_path, call, message):
    with pytest.raises(simplan.UserError) as e:
        call(parallel_run, tmp_path)
    assert message in str(e.value) and "\n" not in str(e.value) and ".tmp-" not in str(e.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["$\\undefined$", "$$", "a $x^2$ b"])
def test_a_scenario_name_is_never_mathtext_in_the_run_picture(tmp_path, name):
    """The picture's title passed the name to matplotlib as mathtext: '$\\undefined$' and '$$' raised
    (ParseException, exit 1) after the whole run, '$x^2$' was drawn as math."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump({"name": name, "robots": [{"start": [-3, 0], "goal": [3, 0]}]}))
    assert main(["run", str(scenario), "--planner", "straight", "--out", str(tmp_path / "o")]) == 0
    run = simplan.run(str(scenario), "straight", progress=False)
    title = run.figure()._suptitle
    assert title.get_text().startswith(name) and title.get_parse_math() is False


def test_a_bench_label_is_never_mathtext_in_the_plots(tmp_path):
    """A variant label '$$' (LABEL=NAME) made write_plots raise ParseException after every cell had run."""
    out = tmp_path / "b"
    argv = ["bench", "--scenarios", "swap-2,swap-3", "--planners", "$$=straight", "--seeds", "0", "--workers", "1"]
    assert main([*argv, "--out", str(out)]) == 0
    assert (out / "bench.html").is_file()


def test_a_grid_map_named_with_control_characters_gives_a_printable_scenario_name(tmp_path, capsys):
    """The scenario name of a map is its file's stem: '\\x1b[31mred\\x07.map' printed an ANSI escape and
    a bell to the terminal and stored them in report.json (a YAML name with them is refused)."""
    name = "\x1b[31mred\x07"
    map_path, scen = _grid_files(tmp_path, ["...."] * 2, [(0, 0, 3, 0)], name=name)
    assert main(["run", str(map_path), "--scen", str(scen), "--planner", "grid-prioritized", "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["scenario"].isprintable() and "red" in report["scenario"]


# ---- second pass (docs/qa.md, "Fourteenth session"): the first pass's leftovers and what a new user found

MOVINGAI = Path(__file__).parent / "data" / "movingai"
ROOM = [str(MOVINGAI / "room-32-32-4.map"), "--scen", str(MOVINGAI / "room-32-32-4-random-1.scen")]


def test_a_cell_too_small_for_the_plan_check_names_the_cell_and_the_smallest_that_works(tmp_path, capsys):
    """`--cell 0.61` (> 2r) passed the cell check, then failed on the starts' obstacle margin ('robot 3 starts
    0.305 m from an obstacle …') without a word about --cell; and 0.7 m, the smallest cell that keeps the
    check's clearance r + 0.05 m beside a wall, was refused by float rounding (0.350 m < 0.350 m)."""
    argv = ["run", *ROOM, "--agents", "4", "--planner", "grid-prioritized", "--out", str(tmp_path / "o")]
    assert main([*argv, "--cell", "0.61"]) == 2
    line = _error_line(capsys)
    assert "--cell 0.61: too small, the smallest that works is 0.7 m" in line
    assert not (tmp_path / "o").exists()
    plan = tmp_path / "p.npz"
    assert main(["plan", *ROOM, "--agents", "4", "--planner", "grid-prioritized", "--cell", "0.7", "-o", str(plan)]) == 0
    assert plan.is_file()


def test_a_grid_solution_from_a_continuous_planner_is_refused_before_planning(tmp_path, monkeypatch, capsys):
    """`plan MAP.map … -o sol.txt --planner straight` planned first, then refused the plan as not grid-aligned."""
    from planners.straight import StraightPlanner

    def never(self, scenario, seed=0, prior=None):
        raise AssertionError("planned before the output was checked")

    monkeypatch.setattr(StraightPlanner, "plan", never)
    out = tmp_path / "sol.txt"
    assert main(["plan", *ROOM, "--agents", "2", "--planner", "straight", "-o", str(out)]) == 2
    assert "planner 'straight' does not plan on cell centres" in _error_line(capsys)
    assert not out.exists()
    assert main(["plan", *ROOM, "--agents", "2", "--planner", "grid-prioritized", "-o", str(out)]) == 0
    assert out.read_text().startswith("Agent 0:")


def test_a_grid_planner_in_the_closed_loop_says_why_it_cannot_replan(tmp_path, capsys):
    """`run MAP.map --scen … --planner grid-prioritized --closed-loop` said the planner 'needs a grid map
    scenario' though one was given: the loop's replanning problems are the robots' off-cell states."""
    argv = ["run", *ROOM, "--agents", "3", "--planner", "grid-prioritized", "--closed-loop", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    line = _error_line(capsys)
    assert "cannot replan from the robots' simulated states" in line and "needs a grid map" not in line
    assert not (tmp_path / "o").exists()
    with pytest.raises(simplan.UserError, match="plans on grid cells"):
        simplan.run(simplan.load_scenario(f"{ROOM[0]}@{ROOM[2]}:2"), "pymapf", closed_loop=True, progress=False)


X200 = "x" * 200


@pytest.mark.parametrize(
    "argv",
    [
        ["run", f"{X200}.map"],  # quoted whole (cut at 500 by one_line): docs/qa.md's cosmetic item
        ["run", f"{X200}.map@a.scen"],
        ["run", f"{MOVINGAI / 'empty-16-16.map'}@{MOVINGAI / 'empty-16-16-random-1.scen'}:2:cell=1.{'1.' * 100}"],
        ["run", f"{X200}.yaml", "--scen", "a.scen"],
        ["run", "swap-2", "--planner", X200],
        ["bench", "--scenarios", "swap-2", "--planners", X200, "--seeds", "0"],
        ["run", "swap-2", "--planner", f"straight:{X200}=1"],
        ["run", "swap-2", "--planner", f"diffusion:steps={X200}"],
        ["run", "swap-2", "--planner", f"diffusion:pin_goal={X200}"],
        ["run", "swap-2", "--planner", f"prioritized-astar:order={X200}"],
        ["run", "swap-2", "--planner", f"pymapf:algorithm={X200}"],
        ["run", "swap-2", "--planner", "diffusion", "--prior", X200],
        ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--executor", "ray", "--address", X200],
        ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--executor", X200],
        [X200],
        ["run", *ROOM, "--agents", X200],  # argparse's type=int / float quoted the whole argument
        ["run", *ROOM, "--cell", X200],
        ["execute", *ROOM, "s.txt", "--step-seconds", X200],
        ["run", f"{X200}.map", "--scen", "a.scen"],  # map file not found: …
        ["run", "swap-2", "--planner", "diffusion", "--preset", X200],
        ["run", "swap-2", "--planner", "diffusion", "--weights", f"{X200}.safetensors"],
    ],
)
def test_a_value_quoted_in_an_error_is_cut_at_the_contracts_60_characters(tmp_path, capsys, argv):
    """docs/input-contract.md: quoted values ≤ 60 characters (limits.short); these quoted the whole value."""
    assert main([*argv, "--out", str(tmp_path / "o")] if argv[0] in ("run", "bench") else argv) == 2
    line = _error_line(capsys)
    assert "x" * 60 not in line and "1." * 40 not in line and "…" in line, line
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("flag, name", [("--plot", "run.png"), ("--video", "v.gif")])
def test_a_plot_or_video_inside_the_run_folder_is_refused_before_the_run(tmp_path, capsys, flag, name):
    """`--out o --plot o/run.png` (o an empty folder) ran the whole execution, wrote o/, then exit 2:
    'o/run.png exists' (the folder's own picture), no --plot; `--video o/v.gif` sent the results to o-2."""
    out = tmp_path / "o"
    out.mkdir()
    argv = ["run", str(_swap2(tmp_path)), "--planner", "straight", "--out", str(out), flag, str(out / name)]
    assert main([*argv, "--video-renderer", "matplotlib"]) == 2
    assert "inside the run folder" in _error_line(capsys)
    assert list(out.iterdir()) == [] and not (tmp_path / "o-2").exists()


def test_a_grid_problem_already_solved_plans_and_executes(tmp_path, capsys):
    """Every agent's start its goal (allowed in a .scen, and in YAML, where it runs): grid-prioritized,
    pymapf and a one-cell solution file made a one-waypoint plan, refused as 'expected shape (N, T≥2, 2)'."""
    map_path, scen = _grid_files(tmp_path, ["...."] * 2, [(0, 0, 0, 0), (3, 1, 3, 1)])
    grid = [str(map_path), "--scen", str(scen)]
    assert main(["run", *grid, "--planner", "grid-prioritized", "--out", str(tmp_path / "a")]) == 0
    solution = tmp_path / "s.txt"
    solution.write_text("Agent 0:(0,0)->\nAgent 1:(3,1)->\n")
    assert main(["execute", *grid, str(solution), "--out", str(tmp_path / "b")]) == 0
    assert json.loads((tmp_path / "b" / "report.json").read_text())["success"] is True


@pytest.mark.parametrize("planner", ["grid-prioritized", "pymapf"])
@pytest.mark.parametrize(
    "start, goal, message",
    [
        ([10.5, 0.5], [2.5, 0.5], "robot 0's start cell (10,0) is off the 4 × 1 map"),  # IndexError / ValueError
        ([0.5, 0.5], [2.5, 5.5], "robot 0's goal cell (2,-5) is off the 4 × 1 map"),  # IndexError / ValueError
        ([-2.5, 0.5], [2.5, 0.5], "robot 0's start cell (-3,0) is off"),  # 'no path' (a negative index wraps)
        ([0, 0], [3, 0], "not all at cell centres"),  # grid-prioritized: AttributeError on None.tolist()
    ],
)
def test_a_saved_grid_scenario_with_robots_moved_off_the_map_is_one_line(tmp_path, capsys, planner, start, goal, message):
    """A scenario YAML keeps its grid frame (`grid:`); robots moved off the map or off the cell centres made
    the grid planners index the map with them: tracebacks (exit 1), or a wrapped index."""
    spec = {"robots": [{"start": start, "goal": goal}],
            "grid": {"map": "m.map", "width_cells": 4, "height_cells": 1, "cell_m": 1}}  # fmt: skip
    scenario = tmp_path / "g.yaml"
    scenario.write_text(yaml.safe_dump(spec))
    assert main(["run", str(scenario), "--planner", planner, "--out", str(tmp_path / "o")]) == 2
    assert message in _error_line(capsys)


def test_bench_refuses_a_scenario_listed_twice(tmp_path, capsys):
    """`--scenarios s.yaml,s.yaml --seeds 0` ran one cell and tabled it as 'seeds 2' (2 cells), exit 0;
    a seed or a planner listed twice was already refused."""
    scenario = str(_swap2(tmp_path))
    out = tmp_path / "bench"
    argv = ["bench", "--scenarios", f"{scenario},{scenario}", "--planners", "straight", "--seeds", "0"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "is listed twice" in _error_line(capsys)
    assert not out.exists()


def test_a_plan_files_planner_name_reaches_the_terminal_printable(tmp_path, capsys):
    """info.planner of a plan file was the run's label as is: '\\x1b[31mred\\x07\\nline2' printed an ANSI
    escape, a bell and a second line, and report.json stored them (a grid map's name is made printable)."""
    positions = np.stack([np.linspace([-3, 0], [3, 0], 20), np.linspace([3, 2], [-3, 2], 20)])
    plan = tmp_path / "p.npz"
    np.savez(plan, positions=positions, dt=0.5, info=json.dumps({"planner": "\x1b[31mred\x07\nline2"}))
    assert main(["execute", str(_swap2(tmp_path)), str(plan), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out and "red__line2" in out
    assert json.loads((tmp_path / "o" / "report.json").read_text())["planner"] == "_[31mred__line2"


def test_a_scen_file_of_more_tasks_than_robots_allowed_is_refused(tmp_path, capsys):
    """Without --agents every task became a robot: 300 tasks on a 64 × 64 map ran past the 256-robot bound
    every YAML scenario keeps (grid-prioritized: simulated, then > 9 minutes of CPU and 5 GB, killed)."""
    tasks = [(x, y, x, y) for y in range(20) for x in range(20)][:300]  # distinct cells, each at its goal
    map_path, scen = _grid_files(tmp_path, ["." * 20] * 20, tasks)
    plan = tmp_path / "p.npz"
    assert main(["plan", str(map_path), "--scen", str(scen), "--planner", "straight", "-o", str(plan)]) == 2
    assert "more than 256 tasks" in _error_line(capsys) and not plan.exists()
    assert main(["plan", str(map_path), "--scen", str(scen), "--agents", "300", "--planner", "straight", "-o", str(plan)]) == 2
    assert "--agents: must be in 1..256" in _error_line(capsys)
    solution = tmp_path / "s.txt"
    solution.write_text("".join(f"Agent {i}:({i % 20},{i // 20})->\n" for i in range(300)))
    assert main(["execute", str(map_path), "--scen", str(scen), str(solution), "--out", str(tmp_path / "o")]) == 2
    assert "300 agents' paths, at most 256 robots" in _error_line(capsys)


def test_grid_prioritized_search_is_bounded_when_an_earlier_agent_parks_in_the_only_door(tmp_path, capsys, monkeypatch):
    """Agent 0 parks in the one door of a wall, agent 1 must pass it: agent 1's space-time A* expanded every
    cell of its side × every step to the horizon — 100 × 100 cells: 4 M states, 87 s and 0.98 GB before
    'no path'; 200 × 200 would be ~32 M states (~8 GB). Now at most limits.GRID_SEARCH_STATES_MAX (2 M:
    44 s, 0.52 GB on the 100 × 100 map); here the bound is lowered to keep the test fast."""
    import planners.grid_prioritized as gp

    n = 20
    rows = ["".join("@" if x == n // 2 and y != n // 2 else "." for x in range(n)) for y in range(n)]
    map_path, scen = _grid_files(tmp_path, rows, [(n // 2 + 1, n // 2, n // 2, n // 2), (0, 0, n - 1, n - 1)])
    monkeypatch.setattr(gp, "GRID_SEARCH_STATES_MAX", 1000)
    plan = tmp_path / "p.npz"
    assert main(["plan", str(map_path), "--scen", str(scen), "--planner", "grid-prioritized", "-o", str(plan)]) == 2
    assert "search for agent 1 gave up after 1,000 (cell, step) states" in _error_line(capsys)


def test_plan_output_with_an_upper_case_suffix_holds_the_plan(tmp_path):
    """`plan -o p.NPZ` (and a grid solution `-o s.TXT`) passed the suffix check, said '→ p.NPZ', exit 0 —
    and left p.NPZ empty: np.savez appended '.npz' to the temporary name (a stray '.p.tmp-….NPZ.npz' beside
    it), and '.TXT' was taken for a plan, not a solution."""
    plan = tmp_path / "p.NPZ"
    assert main(["plan", str(_swap2(tmp_path)), "--planner", "straight", "-o", str(plan)]) == 0
    from simplan.plan import load_plan

    assert load_plan(plan).n_robots == 2
    solution = tmp_path / "s.TXT"
    assert main(["plan", *ROOM, "--agents", "2", "--planner", "grid-prioritized", "-o", str(solution)]) == 0
    assert solution.read_text().startswith("Agent 0:")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.NPZ", "s.TXT", "s.yaml"]


def test_a_map_file_with_an_upper_case_suffix_is_read_like_a_yaml_one(tmp_path, capsys):
    """`run B.MAP --scen B.SCEN` said '--scen goes with a MovingAI .map scenario, got B.MAP', and
    `B.MAP@B.SCEN:1` was an 'unknown scenario', though `S.YAML` runs."""
    map_path, scen = _grid_files(tmp_path, ["...."] * 2, [(0, 0, 3, 1)], name="B")
    upper_map, upper_scen = map_path.rename(tmp_path / "B.MAP"), scen.rename(tmp_path / "B.SCEN")
    upper_scen.write_text(upper_scen.read_text().replace("B.map", "B.MAP"))
    out = tmp_path / "o"
    assert main(["run", str(upper_map), "--scen", str(upper_scen), "--planner", "grid-prioritized", "--out", str(out)]) == 0
    assert main(["plan", f"{upper_map}@{upper_scen}:1", "--planner", "grid-prioritized", "-o", str(tmp_path / "p.npz")]) == 0


def test_bench_refuses_a_sweep_of_too_many_variants_before_making_them(tmp_path, capsys):
    """`--planners 'orca:a=1|…|100,b=…,c=…,d=…'` (a 1.6 kB argument) made 10⁸ variants before any check:
    7.9 GB in 98 s of CPU (killed); 3 such keys (10⁶) were still unchecked after 97 s."""
    sweep = "|".join(str(i) for i in range(1, 101))
    argv = ["bench", "--scenarios", "swap-2", "--planners", f"orca:a={sweep},b={sweep},c={sweep},d={sweep}"]
    assert main([*argv, "--seeds", "0", "--out", str(tmp_path / "b")]) == 2
    assert "make 100,000,000 variants; at most 1,000" in _error_line(capsys)
    many = ";".join(f"v{i}=straight" for i in range(1001))
    assert main(["bench", "--scenarios", "swap-2", "--planners", many, "--seeds", "0", "--out", str(tmp_path / "b")]) == 2
    assert "more than 1,000 variants" in _error_line(capsys)
    assert not (tmp_path / "b").exists()


def test_bench_refuses_more_cells_than_its_bound_before_listing_them(tmp_path, capsys):
    """1000 variants × 10,000 seeds (each within its own bound) listed 10 M cell paths before the first cell."""
    sweep = "|".join(str(i) for i in range(1, 1001))
    argv = ["bench", "--scenarios", "swap-2", "--planners", f"grid-prioritized:horizon={sweep}", "--seeds", "0-9999"]
    assert main([*argv, "--out", str(tmp_path / "b")]) == 2
    assert "= 10,000,000 cells; at most 100,000" in _error_line(capsys)
    assert not (tmp_path / "b").exists()


# ---------------------------------------------------------------- third pass (fifteenth session, qa3)


def _scenario2():
    return simplan.make_scenario([[-3, 0], [3, 2]], [[3, 0], [-3, 2]])


def _positions2(t: int = 10) -> np.ndarray:
    return np.linspace([[-3, 0], [3, 2]], [[3, 0], [-3, 2]], t).transpose(1, 0, 2)


def _with(t: int = 10, **at) -> np.ndarray:
    p = _positions2(t)
    for key, value in at.items():  # w5=(x, y): robot 0's waypoint 5
        p[0, int(key[1:])] = value
    return p


@pytest.mark.parametrize(
    "positions, dt, message",
    [
        (_positions2(), 1e6, "plan: dt must be in [0.001, 10] s, got 1000000.0"),
        (_positions2(), 1e-9, "plan: dt must be in [0.001, 10] s, got 1e-09"),
        (_with(w5=(1e300, 0)), 0.5, "plan: a waypoint lies 1e+300 m from the origin; at most 500 m"),
        (_with(w5=(300, 0)), 0.5, "plan: robot 0 jumps 300 m between waypoints 4 and 5; at most 50 m"),
    ],
)
def test_a_plan_made_in_code_is_held_to_a_plan_files_bounds(positions, dt, message):
    """`simplan.execute(scenario, simplan.Plan(positions, dt=1e6))` — the same plan as a file is refused
    by load_plan — grew timing arrays until the kernel killed the process (24 GB RSS, 56 s); dt = 1e-9
    ran. Now execute, time_plan and a user's planner object meet the bounds a plan file meets."""
    scenario, plan = _scenario2(), simplan.Plan(positions, dt)
    with pytest.raises(simplan.UserError) as e:
        simplan.execute(scenario, plan, progress=False)
    assert str(e.value) == message
    with pytest.raises(simplan.UserError, match="plan: "):
        simplan.time_plan(plan, scenario)

    class Mine:  # a user's own planner, through simplan.run
        def plan(self, scenario, seed=0):
            return simplan.Plan(positions, dt)

    with pytest.raises(simplan.UserError, match="plan: "):
        simplan.run(scenario, Mine(), progress=False)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: simplan.Plan("abc", 0.5), "plan positions: expected real numbers (N, T, 2), got 'abc'"),
        (lambda: simplan.Plan(_positions2(), True), "plan dt: must be a finite number > 0, got True"),
        (lambda: simplan.Plan(_positions2(), 0.5, info=5), "plan info: expected a dict of the planner's facts, got int"),
    ],
)
def test_a_plan_of_the_wrong_types_is_one_user_error(make, message):
    """Plan("abc", 0.5) was numpy's ValueError, info=5 an AttributeError at execute, dt=True a 1 s plan."""
    with pytest.raises(simplan.UserError) as e:
        make()
    assert str(e.value) == message


def test_a_plans_info_with_nan_gives_a_report_that_is_json(tmp_path):
    """Python's json writes NaN and Infinity; a plan file from such a tool put them into report.json as
    they are (not JSON: a strict parser, a browser's JSON.parse, refuse the whole report). Now null."""
    plan = tmp_path / "p.npz"
    np.savez(plan, positions=_positions2(40), dt=0.25, info=np.array('{"planner": "theirs", "cost": NaN, "w": Infinity}'))
    out = tmp_path / "o"
    assert main(["execute", str(_swap2(tmp_path)), str(plan), "--out", str(out)]) == 0

    def refuse(name):
        raise ValueError(name)

    report = json.loads((out / "report.json").read_text(), parse_constant=refuse)
    assert report["plan"]["planner_info"] == {"planner": "theirs", "cost": None, "w": None}


def test_a_plan_for_another_scenario_is_said_before_it_runs(tmp_path, capsys):
    """A plan starting 20 m from the scenario's starts ran silently and ended 'goals reached 0/2'."""
    plan = tmp_path / "p.npz"
    np.savez(plan, positions=_positions2(40) + [20, 0], dt=0.25)
    assert main(["execute", str(_swap2(tmp_path)), str(plan), "--out", str(tmp_path / "o")]) == 1
    assert "warning: the plan starts 20 m from robot 0's start (2 of 2 robots off)" in capsys.readouterr().err


@pytest.fixture(scope="module")
def straight_run():
    return simplan.run(_scenario2(), "straight", progress=False)


def test_run_methods_refuse_values_of_the_wrong_type(straight_run, tmp_path, monkeypatch):
    """run.save(None) wrote a run folder named 'None'; run.plot(5) and run.animate(fps="20") were TypeErrors."""
    monkeypatch.chdir(tmp_path)
    for call, message in [
        (lambda: straight_run.save(None), "save: expected a file or folder name, got None"),
        (lambda: straight_run.plot(5), "output: expected a file or folder name, got 5"),
        (lambda: straight_run.animate("a.gif", fps="20"), "animation fps '20': use 1 to 120"),
    ]:
        with pytest.raises(simplan.UserError) as e:
            call()
        assert str(e.value) == message
    assert list(tmp_path.iterdir()) == []


def test_make_scenario_refuses_wrong_types_by_field_and_takes_numpy_numbers():
    """limits=5, events=5, obstacles=5 were dict()'s and list()'s TypeErrors; robot_radius=np.float32(0.3)
    (a value computed with numpy) was refused as 'expected a number'."""
    s, g = [[-3, 0], [3, 2]], [[3, 0], [-3, 2]]
    for kwargs, message in [
        ({"limits": 5}, "custom: limits: expected a mapping, got int"),
        ({"limits": "fast"}, "custom: limits: expected a mapping, got str"),
        ({"events": 5}, "custom: events: expected a list (or leave it out), got int"),
        ({"obstacles": 5}, "custom: obstacles: expected a list (or leave it out), got int"),
    ]:
        with pytest.raises(simplan.UserError) as e:
            simplan.make_scenario(s, g, **kwargs)
        assert str(e.value) == message
    scenario = simplan.make_scenario(
        s, g, robot_radius=np.float32(0.25), limits={"v_max": np.float32(0.5)},
        obstacles=[{"type": "circle", "center": np.array([0.0, 6.0]), "radius": np.float64(0.5)}],
    )  # fmt: skip
    assert (scenario.robot_radius, scenario.limits.v_max, scenario.obstacles[0].center) == (0.25, 0.5, (0.0, 6.0))


def test_yes_no_arguments_of_the_api_refuse_strings():
    """bool("no") is True: simplan.execute(..., safety_filter="no") ran the safety filter."""
    scenario = _scenario2()
    plan = simplan.Plan(_positions2(40), 0.25)
    with pytest.raises(simplan.UserError, match="^safety_filter: expected True or False, got 'no'$"):
        simplan.execute(scenario, plan, safety_filter="no", progress=False)
    with pytest.raises(simplan.UserError, match="^closed_loop: expected True or False, got 'yes'$"):
        simplan.run(scenario, "straight", closed_loop="yes")


def test_an_out_folder_that_is_a_symbolic_link(tmp_path, capsys):
    """--out LINK to an empty folder sent the results to LINK-2 with 'LINK changed during the run' (rename(2)
    replaces no link); a link to a missing folder the same, after the whole run. Now the results go into
    the folder the link names, and a dangling link is refused before the run."""
    scenario = str(_swap2(tmp_path))
    (tmp_path / "e").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "e")
    assert main(["run", scenario, "--planner", "straight", "--out", str(tmp_path / "link")]) == 0
    assert "changed during the run" not in capsys.readouterr().err
    assert (tmp_path / "e" / "report.json").is_file() and not (tmp_path / "link-2").exists()
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    assert main(["run", scenario, "--planner", "straight", "--out", str(tmp_path / "dangling")]) == 2
    assert "--out" in _error_line(capsys) and not (tmp_path / "nowhere").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling", "e", "link", "s.yaml"]


def test_ray_addresses_that_are_not_urls_and_ray_address_in_the_environment(tmp_path, capsys, monkeypatch):
    """`--address 'ray://[::1'` was urlsplit's ValueError traceback; with RAY_ADDRESS set (and no
    --address) every error named '--address None' — for a closed port "num_cpus must not be provided"."""
    ray = pytest.importorskip("ray")
    if ray.is_initialized():
        pytest.skip("a Ray instance is already up in this process: no address is used")
    argv = ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--executor", "ray",
            "--out", str(tmp_path / "b")]  # fmt: skip
    assert main([*argv, "--address", "ray://[::1"]) == 2
    assert "--address 'ray://[::1': expected HOST:PORT, ray://HOST:PORT or auto" in _error_line(capsys)
    monkeypatch.setenv("RAY_ADDRESS", "localhost:1")
    assert main(argv) == 2
    assert "RAY_ADDRESS 'localhost:1': no Ray cluster answers there" in _error_line(capsys)


def test_a_resumed_bench_refuses_cells_of_a_scenario_file_that_changed(tmp_path, capsys):
    """A bench rerun after its YAML scenario was edited kept the old cells: the table showed the old
    scenario's results under the file's name, exit 0."""
    scenario = _swap2(tmp_path)
    argv = ["bench", "--scenarios", str(scenario), "--planners", "straight", "--seeds", "0", "--out", str(tmp_path / "b")]
    assert main(argv) == 0
    assert main(argv) == 0  # unchanged: resumes
    capsys.readouterr()
    scenario.write_text(scenario.read_text().replace("- -3\n  - 2", "- -3\n  - 1.5"))
    assert main(argv) == 2
    assert "its 'robots' differs from what the cell" in _error_line(capsys)


def test_a_yaml_mistake_says_where_it_is(tmp_path, capsys):
    """A scenario indented with tabs said only "not valid YAML ('while scanning for the next token')"."""
    path = tmp_path / "t.yaml"
    path.write_text("robots:\n  - start: [0, 0]\n\tgoal: [1, 1]\n")
    assert main(["run", str(path), "--planner", "straight"]) == 2
    line = _error_line(capsys)
    assert "line 3, column 1: not valid YAML (found character '\\t' that cannot start any token" in line
    assert "YAML indents with spaces, not tabs" in line


def test_grid_files_with_a_utf8_byte_order_mark_are_read(tmp_path):
    """Windows editors and Excel's "CSV UTF-8" start a file with a byte-order mark: a .map, .scen or
    solution with one was 'not an ASCII map file (byte 0)', though a YAML scenario with one runs."""
    bom = b"\xef\xbb\xbf"
    map_path, scen = _grid_files(tmp_path, ["...."] * 2, [(0, 0, 3, 1)])
    for path in (map_path, scen):
        path.write_bytes(bom + path.read_bytes().replace(b"\n", b"\r\n"))
    solution = tmp_path / "sol.csv"
    solution.write_bytes(bom + b"agent,x0,y0,t0\r\n0,0,0,0,1,0,1,2,0,2,3,0,3,3,1,4\r\n")
    assert main(["execute", str(map_path), "--scen", str(scen), str(solution), "--out", str(tmp_path / "o")]) == 0


def test_bench_refuses_a_folder_of_the_users_own_files(tmp_path, capsys):
    """`bench --out mydocs`, a folder holding the user's results.md, results.csv and bench.html, replaced
    all three with the bench's tables, exit 0. A folder that is not a bench's (no bench.json, no cells/)
    and holds files is now refused; an empty one, a new one and a bench's own resume as before."""
    mine = tmp_path / "mydocs"
    mine.mkdir()
    (mine / "results.md").write_text("my notes\n")
    argv = ["bench", "--scenarios", "swap-2", "--planners", "straight", "--seeds", "0", "--out"]
    assert main([*argv, str(mine)]) == 2
    assert "holds files that are not a bench's ('results.md')" in _error_line(capsys)
    assert sorted(p.name for p in mine.iterdir()) == ["results.md"] and (mine / "results.md").read_text() == "my notes\n"
    assert main([*argv, str(tmp_path / "b")]) == 0 and main([*argv, str(tmp_path / "b")]) == 0


def test_an_array_in_a_user_planners_info_is_saved(tmp_path):
    """A user's planner object (or an entry-point plugin) with a numpy array in its plan's info ran, then
    `run.save()` — and `simplan run` writing its folder — died in save_plan (`json.dumps(default=float)`:
    'only 0-dimensional arrays can be converted'), after the whole run, nothing written."""

    class Mine:
        def plan(self, scenario, seed=0):
            return simplan.Plan(_positions2(40), 0.25, info={"costs": np.arange(3.0)})

    out = simplan.run(_scenario2(), Mine(), progress=False).save(tmp_path / "o")
    from simplan.plan import load_plan

    assert load_plan(out / "plan.npz").info == {"costs": [0.0, 1.0, 2.0]}


def test_a_gl_backend_that_cannot_render_is_found_before_the_run(tmp_path):
    """MUJOCO_GL=egl with PYOPENGL_PLATFORM=osmesa (left from another tool): the run planned, then died at
    its first frame, 'cannot render video (ImportError …)', exit 2 and nothing written; PYOPENGL_PLATFORM=osmesa
    alone passed the EGL probe (which replaced it) and failed the same way. Now the user's backend is probed
    first, in the environment the run renders in: `--video-renderer auto` draws with matplotlib, `gl` is
    refused before the run."""
    import os
    import subprocess
    import sys

    import imageio.v3 as iio

    scenario = _swap2(tmp_path)
    env = {**os.environ, "MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "osmesa", "PYTHONPATH": str(Path(__file__).parents[1])}

    def simplan_cli(*args):
        return subprocess.run([sys.executable, "-m", "simplan.cli", "run", str(scenario), "--planner", "straight", *args],
                              cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)  # fmt: skip

    r = simplan_cli("--out", "o", "--video", "v.mp4", "--video-renderer", "gl")
    assert r.returncode == 2 and "MUJOCO_GL=egl is set but cannot render here with PYOPENGL_PLATFORM=osmesa" in r.stderr
    assert not (tmp_path / "o").exists() and not (tmp_path / "v.mp4").exists()
    r = simplan_cli("--out", "o", "--video", "v.mp4")
    assert r.returncode == 0, r.stderr[-500:]
    assert "MUJOCO_GL=egl cannot render here; drawing the video with matplotlib" in r.stderr
    assert iio.imread(tmp_path / "v.mp4", index=None).shape[0] > 50


def test_time_plan_options_and_page_names_are_checked(straight_run, tmp_path, monkeypatch):
    """simplan.time_plan(plan, s, bogus=1) was Python's TypeError and control_dt=1e-9 asked for 10⁹ samples
    a plan second; run.page("p.png") wrote an HTML page under a picture's name."""
    monkeypatch.chdir(tmp_path)
    scenario, plan = _scenario2(), simplan.Plan(_positions2(40), 0.25)
    for kwargs, message in [
        ({"bogus": 1}, "time_plan: unknown option 'bogus' (options: control_dt, "),
        ({"control_dt": 1e-9}, "time_plan: control_dt: must be in [0.001, 1], got 1e-09"),
    ]:
        with pytest.raises(simplan.UserError) as e:
            simplan.time_plan(plan, scenario, **kwargs)
        assert str(e.value).startswith(message)
    with pytest.raises(simplan.UserError, match=r"^page p\.png: use a \.html file name$"):
        straight_run.page("p.png")
    assert not Path("p.png").exists()


def test_a_scenario_named_in_cjk_draws_its_picture_without_warnings(tmp_path):
    """A scenario named '机器人' printed two lines of matplotlib's 'UserWarning: Glyph 26426 … missing from
    font(s) DejaVu Sans' on stderr on every run (run.png and the page's picture)."""
    import warnings

    scenario = simplan.make_scenario([[-3, 0], [3, 2]], [[3, 0], [-3, 2]], name="机器人 ☃")
    run = simplan.run(scenario, "straight", progress=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run.plot(tmp_path / "p.png")
    assert [str(w.message) for w in caught if "Glyph" in str(w.message)] == []


def test_a_bar_in_a_scenario_file_name_keeps_the_results_table_in_its_columns(tmp_path):
    """`bench --scenarios 'a|b.yaml'` wrote the row `| a|b.yaml | …`: 12 columns under an 11-column header."""
    import re

    scenario = _swap2(tmp_path, "a|b.yaml")
    assert main(["bench", "--scenarios", str(scenario), "--planners", "straight", "--seeds", "0", "--out", str(tmp_path / "b")]) == 0
    table = [line for line in (tmp_path / "b" / "results.md").read_text().splitlines() if line.startswith("|")]
    assert {len(re.split(r"(?<!\\)\|", line)) for line in table} == {13}  # 11 columns between 12 bars


def test_a_saved_grid_frames_cell_is_bounded_like_the_cell_option(tmp_path, capsys):
    """A saved grid scenario's `cell_m: 1e-300` was read, then said `robot 0's start cell
    (-9223372036854775808,-9223372036854775808) is off the 4 × 1 map` (a float's overflow into an int)."""
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump({"robots": [{"start": [0.5, 0.5], "goal": [3.5, 0.5]}],
                                    "grid": {"map": "m.map", "width_cells": 4, "height_cells": 1, "cell_m": 1e-300}}))  # fmt: skip
    assert main(["run", str(path), "--planner", "grid-prioritized", "--out", str(tmp_path / "o")]) == 2
    assert "grid.cell_m: expected a number in [0.02, 50], got 1e-300" in _error_line(capsys)


def test_a_scen_made_on_windows_names_its_map_by_a_windows_path(tmp_path):
    """A .scen line naming `C:\\maps\\m.map` was 'task names map 'C:\\\\maps\\\\m.map', not 'm.map'' (a
    POSIX Path keeps backslashes in the name); `maps/m.map` was read."""
    map_path, scen = _grid_files(tmp_path, ["...."] * 2, [(0, 0, 3, 1)])
    scen.write_text(scen.read_text().replace("\tm.map\t", "\tC:\\maps\\m.map\t"))
    assert main(["run", str(map_path), "--scen", str(scen), "--planner", "grid-prioritized", "--out", str(tmp_path / "o")]) == 0


def test_closed_loop_arguments_out_of_range_or_of_the_wrong_type_are_one_user_error():
    """simplan.run(..., closed_loop=True, time_limit=1e9) was `TypeError: unsupported format string passed
    to NoneType.__format__` (fields.number formatted a missing lower bound); log=5 a TypeError at the first
    replan, after planning."""
    scenario = _scenario2()
    with pytest.raises(simplan.UserError, match=r"^time_limit: must be ≤ 3600 and > 0, got 1000000000\.0$"):
        simplan.run(scenario, "straight", closed_loop=True, time_limit=1e9, progress=False)
    with pytest.raises(simplan.UserError, match=r"^log: expected a function of one line \(or None\), got 5$"):
        simplan.run(scenario, "straight", closed_loop=True, log=5, progress=False)


def test_a_plans_extra_arrays_are_never_pickled(tmp_path):
    """save_plan says "never pickles", but a Plan's `arrays={"x": [{"a": 1}]}` (a user's planner's
    diagnostics) was written as a pickled object array into plan.npz."""
    import zipfile

    with pytest.raises(simplan.UserError, match="^plan arrays: 'x' must name a numpy array without objects"):
        simplan.Plan(_positions2(), 0.5, arrays={"x": [{"a": 1}]})
    from simplan.plan import save_plan

    save_plan(simplan.Plan(_positions2(), 0.5, arrays={"costs": [1.0, 2.0]}), tmp_path / "p.npz")
    with zipfile.ZipFile(tmp_path / "p.npz") as zf:
        assert all(b"'descr': '|O'" not in zf.read(name)[:128] for name in zf.namelist())
